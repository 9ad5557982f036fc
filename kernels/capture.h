/* capture.h: how the kernels see a band of a capture.
 *
 *   samples[(k * SV_NCH + c) * npix + p]   linear value of image k, channel c, pixel p
 *   mask[k * npix + p]                     bit c set: sample (k, c) is invalid;
 *                                          SV_MASK_BACKGROUND (every k): pixel not to be fitted;
 *                                          SV_MASK_MISSING: image k is a missing shot
 *   lights[k] = (ix, iy, iz, ring)         unit light direction of image k
 *   rings[r]  = (N, first image, twiddle offset, first harmonic)
 *   twiddle[toff + m * N + j] = exp(+i m phi_j) for image j of the ring
 *   spectra[((h0 + m) * SV_NCH + c) * npix + p] = c_m of ring r, channel c
 *
 * SV_NCH (1 or 3) and SV_DIST come as build options. */
#ifndef SV_CAPTURE_H
#define SV_CAPTURE_H

#include "sv_port.h"

#include "flags.h"   /* SV_MASK_BACKGROUND */

#ifndef SV_NCH
#define SV_NCH 3
#endif
#ifndef SV_DIST
#define SV_DIST SV_DIST_GGX
#endif

/* Luminance weights (Rec. 709) combine channels where one answer serves all. */
#if SV_NCH == 3
#define SV_LUMA(c) ((c) == 0 ? 0.2126f : ((c) == 1 ? 0.7152f : 0.0722f))
#else
#define SV_LUMA(c) 1.0f
#endif

/* Mean |value| of a pixel's valid samples, and how many there are; *any_masked
 * says whether some sample was masked other than a missing shot's (those
 * are masked at every pixel alike). */
SV_FN float sv_pixel_mean(SV_GLOBAL const float *samples, SV_GLOBAL const uchar *mask,
                          int nimages, int npix, int p, int *count, int *any_masked)
{
    float total = 0.0f;
    int n = 0, masked = 0;
    for (int k = 0; k < nimages; k++) {
        uchar mk = mask[k * npix + p];
        for (int c = 0; c < SV_NCH; c++) {
            int ok = ((mk >> c) & 1) == 0;
            total += ok ? fabs(samples[(k * SV_NCH + c) * npix + p]) : 0.0f;
            n += ok;
        }
        masked |= mk != 0 && (mk & SV_MASK_MISSING) == 0;
    }
    *count = n;
    *any_masked = masked;
    return n > 0 ? total / (float)n : 0.0f;
}

#endif
