/* flagfrac FLAGS.exr X0 X1 BIT (--min F | --max F): of the pixels in
 * columns X0..X1-1 of a flags map (docs/maps.md), the fraction that has
 * flag bit BIT set must be at least (at most) F.  Prints it. */
#include "../src/exrio.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    sv_exr_image img;
    if (argc != 7 || (strcmp(argv[5], "--min") && strcmp(argv[5], "--max"))) {
        fprintf(stderr, "usage: flagfrac FLAGS.exr X0 X1 BIT (--min F | --max F)\n");
        return 2;
    }
    int x0 = atoi(argv[2]), x1 = atoi(argv[3]), bit = atoi(argv[4]);
    int is_min = !strcmp(argv[5], "--min");
    double bound = atof(argv[6]);
    if (sv_exr_read(argv[1], &img) || img.nch != 1)
        return 2;
    long n = 0, set = 0;
    for (int y = 0; y < img.height; y++)
        for (int x = x0; x < x1 && x < img.width; x++) {
            unsigned f = (unsigned)img.data[(size_t)y * img.width + x];
            n++;
            set += (f >> bit) & 1u;
        }
    double frac = n ? (double)set / n : 0.0;
    printf("%s columns %d-%d: flag bit %d on %.4f of %ld pixels (need %s %g)\n", argv[1], x0, x1 - 1,
           bit, frac, n, is_min ? ">=" : "<=", bound);
    sv_exr_image_free(&img);
    return (is_min ? frac >= bound : frac <= bound) ? 0 : 1;
}
