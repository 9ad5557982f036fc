/* image_rows IMAGE: what the capture reader (src/imgread.c, every format)
 * hands out for IMAGE, as text: "W H CHANNELS BITS", then one line a row:
 * the codes, channels interleaved, then "|" and one digit a pixel, 1 where
 * sv_image_opaque says opaque.  For tests/test_png_layouts.sh, which
 * compares it with what tests/make_png_layouts.py meant to write.
 * image_rows --whole-bytes IMAGE: only the bytes the reader holds at once
 * (sv_image_whole_bytes: a band for a streamed format, the image for one
 * decoded whole), so a test can tell a streamed read from a whole one. */
#include "../src/imgread.h"
#include "../src/msg.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    sv_image *im;
    int w, h, ch, bits, rc = 0, whole = argc == 3 && strcmp(argv[1], "--whole-bytes") == 0;
    if (argc != 2 && !whole) {
        fprintf(stderr, "usage: image_rows [--whole-bytes] IMAGE\n");
        return 2;
    }
    if (!(im = sv_image_open(argv[argc - 1]))) {
        fprintf(stderr, "image_rows: %s\n", sv_error_message());
        return 1;
    }
    if (whole) {
        printf("%zu\n", sv_image_whole_bytes(im));
        sv_image_close(im);
        return 0;
    }
    sv_image_dims(im, &w, &h, &ch, &bits);
    uint16_t *row = malloc(sizeof *row * (size_t)w * (size_t)ch);
    if (!row || bits == 32) {
        fprintf(stderr, "image_rows: %s\n", row ? "float images are not dumped" : "out of memory");
        free(row);
        sv_image_close(im);
        return 1;
    }
    printf("%d %d %d %d\n", w, h, ch, bits);
    for (int y = 0; y < h && !rc; y++) {
        if (sv_image_read_row(im, row)) {
            fprintf(stderr, "image_rows: row %d: %s\n", y, sv_error_message());
            rc = 1;
            break;
        }
        for (int i = 0; i < w * ch; i++)
            printf("%s%u", i ? " " : "", row[i]);
        printf(" |");
        for (int x = 0; x < w; x++)
            printf("%d", sv_image_opaque(im, x));
        printf("\n");
    }
    free(row);
    sv_image_close(im);
    return rc;
}
