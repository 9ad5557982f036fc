/* png2ppm IN.png OUT: writes the PNG's codes as binary PPM (RGB) or PGM
 * (gray), 16-bit samples big-endian (maxval 65535) or 8-bit (255), as a raw
 * converter would, for the PPM reader's tests. */
#include "../src/pngio.h"

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    sv_png_reader *r;
    FILE *f;
    int w, h, ch, bits;
    uint16_t *row;
    if (argc != 3 || !(r = sv_png_open(argv[1])) || !(f = fopen(argv[2], "wb")))
        return 2;
    sv_png_dims(r, &w, &h, &ch, &bits);
    fprintf(f, "P%c\n# written by png2ppm\n%d %d\n%d\n", ch == 3 ? '6' : '5', w, h,
            bits == 16 ? 65535 : 255);
    row = malloc(sizeof(uint16_t) * w * ch);
    for (int y = 0; y < h; y++) {
        if (sv_png_read_row(r, row))
            return 2;
        for (int i = 0; i < w * ch; i++) {
            if (bits == 16)
                fputc(row[i] >> 8, f);
            fputc(row[i] & 0xff, f);
        }
    }
    free(row);
    sv_png_close(r);
    return fclose(f) == 0 ? 0 : 2;
}
