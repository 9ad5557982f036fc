/* linfit.h: kd and ks of every channel that fit a pixel's valid samples
 * best for a fixed frame and lobe: the model is linear in them, so the 2x2
 * normal equations per channel, or one term alone where the best pair
 * would be negative (both are kept >= 0).  Used by the Fourier estimate
 * (the normal's tilt) and by the fit's grid and ridge starts. */
#ifndef SV_LINFIT_H
#define SV_LINFIT_H

#include "model.h"
#include "capture.h"

/* A pixel's samples: by default pixel p of the global arrays; lm.cl, whose
 * lanes are several pixels, defines these first (SV_SAMPLE: channel c of
 * image k; SV_MASKBITS: image k's mask byte). */
#ifndef SV_PIXEL_ARGS
#define SV_PIXEL_ARGS __global const float *samples, __global const uchar *mask, int npix, int p
#define SV_PIXEL_PASS samples, mask, npix, p
#define SV_SAMPLE(k, c) samples[((k) * SV_NCH + (c)) * npix + p]
#define SV_MASKBITS(k) ((int)mask[(k) * npix + p])
#endif

/* Returns the sum of squared residuals, in sample units. */
SV_FN sv_f sv_linear_kdks(SV_PIXEL_ARGS, __global const float4 *lights, int nimages,
                          sv_frame f, sv_f ax, sv_f ay, sv_f pe, sv_f *kd, sv_f *ks)
{
    sv_lobe lb = sv_make_lobe(SV_DIST, f, ax, ay, pe);
    sv_f add[SV_NCH], ads[SV_NCH], ass[SV_NCH], bd[SV_NCH], bs[SV_NCH], ss[SV_NCH];
    sv_f cost = 0.0f;
    for (int c = 0; c < SV_NCH; c++)
        add[c] = ads[c] = ass[c] = bd[c] = bs[c] = ss[c] = 0.0f;
    for (int k = 0; k < nimages; k++) {
        sv_vec3 i, h;
        sv_light_vectors(lights[k], &i, &h);
        sv_weights w = sv_shade_lobe(SV_DIST, &lb, i, h);
        sv_m mk = SV_MASKBITS(k);
        for (int c = 0; c < SV_NCH; c++) {
            sv_f ok = ((mk >> c) & 1) != 0 ? (sv_f)0.0f : (sv_f)1.0f;
            sv_f s = SV_SAMPLE(k, c);
            add[c] += ok * w.wd * w.wd;
            ads[c] += ok * w.wd * w.ws;
            ass[c] += ok * w.ws * w.ws;
            bd[c] += ok * w.wd * s;
            bs[c] += ok * w.ws * s;
            ss[c] += ok * s * s;
        }
    }
    for (int c = 0; c < SV_NCH; c++) {
        sv_f det = add[c] * ass[c] - ads[c] * ads[c];
        sv_m solved = det > 1e-12f * add[c] * ass[c];
        sv_f d = solved ? (ass[c] * bd[c] - ads[c] * bs[c]) / det : (sv_f)-1.0f;
        sv_f e = solved ? (add[c] * bs[c] - ads[c] * bd[c]) / det : (sv_f)-1.0f;
        /* where the pair is negative, the best non-negative one lies on an
         * edge: one term alone */
        sv_f d1 = add[c] > 0.0f ? fmax(bd[c] / add[c], (sv_f)0.0f) : (sv_f)0.0f;
        sv_f e1 = ass[c] > 0.0f ? fmax(bs[c] / ass[c], (sv_f)0.0f) : (sv_f)0.0f;
        sv_f c1 = ss[c] - 2.0f * d1 * bd[c] + d1 * d1 * add[c];
        sv_f c2 = ss[c] - 2.0f * e1 * bs[c] + e1 * e1 * ass[c];
        sv_m edge = d < 0.0f || e < 0.0f;
        d = edge ? (c1 <= c2 ? d1 : (sv_f)0.0f) : d;
        e = edge ? (c1 <= c2 ? (sv_f)0.0f : e1) : e;
        kd[c] = d;
        ks[c] = e;
        cost += fmax(ss[c] - 2.0f * (d * bd[c] + e * bs[c]) + d * d * add[c] +
                     2.0f * d * e * ads[c] + e * e * ass[c], (sv_f)0.0f);
    }
    return cost;
}

#endif
