/* flagfrac FLAGS.exr X0 X1 BIT (--min F | --max F) [--where MAP.exr LO HI]:
 * of the pixels in columns X0..X1-1 of a flags map (docs/maps.md), the
 * fraction that has flag bit BIT set must be at least (at most) F.  With
 * --where, only the pixels where the largest channel of MAP lies in
 * [LO, HI) count (say ks at fit.ks_max); none counting is a failure, so a
 * check cannot pass on an empty set.  Prints the fraction. */
#include "../src/exrio.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage(void)
{
    fprintf(stderr, "usage: flagfrac FLAGS.exr X0 X1 BIT (--min F | --max F) [--where MAP.exr LO HI]\n");
    return 2;
}

int main(int argc, char **argv)
{
    sv_exr_image img, where = {0};
    if ((argc != 7 && argc != 11) || (strcmp(argv[5], "--min") && strcmp(argv[5], "--max")) ||
        (argc == 11 && strcmp(argv[7], "--where")))
        return usage();
    int x0 = atoi(argv[2]), x1 = atoi(argv[3]), bit = atoi(argv[4]);
    int is_min = !strcmp(argv[5], "--min");
    double bound = atof(argv[6]), lo = 0, hi = 0;
    if (sv_exr_read(argv[1], &img) || img.nch != 1)
        return 2;
    if (argc == 11) {
        lo = atof(argv[9]);
        hi = atof(argv[10]);
        if (sv_exr_read(argv[8], &where) || where.width != img.width || where.height != img.height) {
            fprintf(stderr, "flagfrac: %s: unreadable or not the size of %s\n", argv[8], argv[1]);
            return 2;
        }
    }
    long n = 0, set = 0;
    for (int y = 0; y < img.height; y++)
        for (int x = x0; x < x1 && x < img.width; x++) {
            size_t p = (size_t)y * img.width + x;
            if (where.data) {
                float m = where.data[p * where.nch];
                for (int c = 1; c < where.nch; c++)
                    m = where.data[p * where.nch + c] > m ? where.data[p * where.nch + c] : m;
                if (!(m >= lo && m < hi))
                    continue;
            }
            unsigned f = (unsigned)img.data[p];
            n++;
            set += (f >> bit) & 1u;
        }
    double frac = n ? (double)set / n : 0.0;
    printf("%s columns %d-%d%s%s: flag bit %d on %.4f of %ld pixels (need %s %g)\n", argv[1], x0, x1 - 1,
           where.data ? ", where in range: " : "", where.data ? argv[8] : "", bit, frac, n,
           is_min ? ">=" : "<=", bound);
    sv_exr_image_free(&img);
    if (where.data)
        sv_exr_image_free(&where);
    return n > 0 && (is_min ? frac >= bound : frac <= bound) ? 0 : 1;
}
