/* outliers.c: photographs whose samples of a pixel lie off its fit by
 * many times its noise (outliers.h). */
#include "outliers.h"
#include "../kernels/flags.h"

#include <math.h>
#include <stdlib.h>

static int by_value(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* Image k's RMS residual over its valid channels at pixel p (-1: none valid). */
static double image_rms(const float *s, const float *m, const uint8_t *mask, int k, int nch, int npix, int p)
{
    double e2 = 0;
    int n = 0;
    for (int c = 0; c < nch; c++) {
        size_t i = ((size_t)k * nch + c) * npix + p;
        if ((mask[(size_t)k * npix + p] >> c) & 1)
            continue;
        e2 += (double)(s[i] - m[i]) * (s[i] - m[i]);
        n++;
    }
    return n ? sqrt(e2 / n) : -1.0;
}

long sv_outliers_mask(const float *s, const float *m, uint8_t *mask, int nimg, int nch, int npix,
                      double sigmas, uint8_t *marked, float *scratch)
{
    long total = 0;
    const uint8_t all = (uint8_t)((1u << nch) - 1u);
    for (int p = 0; p < npix; p++) {
        int n = 0, images = 0, over = 0;
        double level = 0;
        marked[p] = 0;
        if (mask[p] & SV_MASK_BACKGROUND)
            continue;
        for (int k = 0; k < nimg; k++) {
            int valid = 0;
            for (int c = 0; c < nch; c++) {
                size_t i = ((size_t)k * nch + c) * npix + p;
                if ((mask[(size_t)k * npix + p] >> c) & 1)
                    continue;
                scratch[n++] = fabsf(s[i] - m[i]);
                level += fabs(s[i]);
                valid = 1;
            }
            images += valid;
        }
        if (n < 4 || !(level > 0))
            continue;
        qsort(scratch, (size_t)n, sizeof *scratch, by_value);
        double median = n % 2 ? scratch[n / 2] : 0.5 * (scratch[n / 2 - 1] + scratch[n / 2]);
        double noise = fmax(1.4826 * median, SV_OUTLIER_FLOOR * level / n), limit = sigmas * noise;
        /* the sorted residuals are spent: scratch[k] now says whether image k is over */
        for (int k = 0; k < nimg; k++) {
            scratch[k] = image_rms(s, m, mask, k, nch, npix, p) > limit;
            over += scratch[k] != 0.0f;
        }
        if (over == 0 || over > SV_OUTLIER_MOST * images)
            continue;
        for (int k = 0; k < nimg; k++) {
            uint8_t *b = &mask[(size_t)k * npix + p];
            if (scratch[k] != 0.0f) {
                for (int c = 0; c < nch; c++)
                    total += !((*b >> c) & 1);
                *b |= all;   /* a shadow or a speck darkens every channel */
            }
        }
        marked[p] = 1;
    }
    return total;
}
