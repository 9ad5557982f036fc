/* clip_exr IN.exr OUT.exr LEVEL: IN's float image as a converter clipping
 * at LEVEL would write it (every value above LEVEL becomes LEVEL), the
 * channels kept in the file's order; prints how many values were clipped.
 * For tests/test_clipping.sh's float capture. */
#include "../src/exrio.h"

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    sv_exr_image img;
    if (argc != 4) {
        fprintf(stderr, "usage: clip_exr IN.exr OUT.exr LEVEL\n");
        return 2;
    }
    const float level = strtof(argv[3], NULL);
    if (sv_exr_read(argv[1], &img)) {
        fprintf(stderr, "clip_exr: cannot read %s\n", argv[1]);
        return 1;
    }
    const char *names[8];
    for (int c = 0; c < img.nch; c++)
        names[c] = img.names[c];
    sv_exr_writer *w = sv_exr_create(argv[2], img.width, img.height, img.nch, names, 0);
    long clipped = 0;
    int rc = !w;
    for (int y = 0; !rc && y < img.height; y++) {
        float *row = img.data + (size_t)y * img.width * img.nch;
        for (int i = 0; i < img.width * img.nch; i++)
            if (row[i] > level) {
                row[i] = level;
                clipped++;
            }
        rc = sv_exr_write_row(w, row) != 0;
    }
    if (rc) {
        sv_exr_abort(w);
        fprintf(stderr, "clip_exr: cannot write %s\n", argv[2]);
    } else if (sv_exr_finish(w)) {
        fprintf(stderr, "clip_exr: cannot finish %s\n", argv[2]);
        rc = 1;
    } else {
        printf("%ld\n", clipped);
    }
    sv_exr_image_free(&img);
    return rc;
}
