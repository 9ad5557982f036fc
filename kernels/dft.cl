/* dft.cl: per-pixel discrete Fourier transform of each ring's samples,
 * c_m = sum_k s_k exp(+i m phi_k) for m = 0 .. N/2 (MODEL.md, "Fourier
 * convention").  For N <= 64 a direct sum over a twiddle table is as fast as
 * an FFT and works for any N, prime ones included.  The table holds the
 * absolute light azimuths, so phases are absolute whatever phi0 and the
 * rotation sense. Masked samples are replaced by the mean of the ring's
 * valid samples of that channel (the estimate flags such pixels). */
#include "params.h"
#include "capture.h"

__kernel void sv_dft(__global const float *samples,
                     __global const uchar *mask,
                     __global const float2 *twiddle,
                     __global const int4 *rings,
                     int nrings, int npix,
                     __global float2 *spectra)
{
    int p = get_global_id(0);
    if (p >= npix || (mask[p] & SV_MASK_BACKGROUND))
        return;
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        for (int c = 0; c < SV_NCH; c++) {
            float s[SV_MAX_RING_N];
            float sum = 0.0f;
            int valid = 0;
            for (int j = 0; j < n; j++) {
                int ok = ((mask[(k0 + j) * npix + p] >> c) & 1) == 0;
                float v = samples[((k0 + j) * SV_NCH + c) * npix + p];
                s[j] = ok ? v : 0.0f;
                sum += s[j];
                valid += ok;
            }
            if (valid < n) {
                float fill = valid > 0 ? sum / (float)valid : 0.0f;
                for (int j = 0; j < n; j++)
                    if ((mask[(k0 + j) * npix + p] >> c) & 1)
                        s[j] = fill;
            }
            for (int m = 0; m <= n / 2; m++) {
                float re = 0.0f, im = 0.0f;
                for (int j = 0; j < n; j++) {
                    float2 w = twiddle[toff + m * n + j];
                    re += s[j] * w.x;
                    im += s[j] * w.y;
                }
                spectra[((h0 + m) * SV_NCH + c) * npix + p] = (float2)(re, im);
            }
        }
    }
}
