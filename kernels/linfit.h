/* linfit.h: kd and ks of every channel that fit a pixel's valid samples
 * best for a fixed frame and lobe: the model is linear in them, so the 2x2
 * normal equations per channel, or one term alone where the best pair
 * would be negative (both are kept >= 0).  Used by the Fourier estimate
 * (the normal's tilt) and by the fit's grid and ridge starts. */
#ifndef SV_LINFIT_H
#define SV_LINFIT_H

#include "model.h"
#include "capture.h"

/* Returns the sum of squared residuals, in sample units. */
SV_FN float sv_linear_kdks(__global const float *samples, __global const uchar *mask,
                           __global const float4 *lights, int nimages, int npix, int p,
                           sv_frame f, float ax, float ay, float pe, float *kd, float *ks)
{
    sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
    float ig = sv_ndf_norm(SV_DIST, pe), lam_o = sv_smith_lambda(SV_DIST, f, o, ax, ay);
    float add[SV_NCH], ads[SV_NCH], ass[SV_NCH], bd[SV_NCH], bs[SV_NCH], ss[SV_NCH];
    float cost = 0.0f;
    for (int c = 0; c < SV_NCH; c++)
        add[c] = ads[c] = ass[c] = bd[c] = bs[c] = ss[c] = 0.0f;
    for (int k = 0; k < nimages; k++) {
        float4 l = lights[k];
        sv_weights w = sv_shade_nl(SV_DIST, f, sv_v3(l.x, l.y, l.z), o, ax, ay, pe, ig, lam_o);
        uchar mk = mask[k * npix + p];
        for (int c = 0; c < SV_NCH; c++) {
            float ok = ((mk >> c) & 1) ? 0.0f : 1.0f;
            float s = samples[(k * SV_NCH + c) * npix + p];
            add[c] += ok * w.wd * w.wd;
            ads[c] += ok * w.wd * w.ws;
            ass[c] += ok * w.ws * w.ws;
            bd[c] += ok * w.wd * s;
            bs[c] += ok * w.ws * s;
            ss[c] += ok * s * s;
        }
    }
    for (int c = 0; c < SV_NCH; c++) {
        float det = add[c] * ass[c] - ads[c] * ads[c];
        float d = det > 1e-12f * add[c] * ass[c] ? (ass[c] * bd[c] - ads[c] * bs[c]) / det : -1.0f;
        float e = det > 1e-12f * add[c] * ass[c] ? (add[c] * bs[c] - ads[c] * bd[c]) / det : -1.0f;
        if (d < 0.0f || e < 0.0f) {
            /* the best non-negative pair lies on an edge: one term alone */
            float d1 = add[c] > 0.0f ? fmax(bd[c] / add[c], 0.0f) : 0.0f;
            float e1 = ass[c] > 0.0f ? fmax(bs[c] / ass[c], 0.0f) : 0.0f;
            float c1 = ss[c] - 2.0f * d1 * bd[c] + d1 * d1 * add[c];
            float c2 = ss[c] - 2.0f * e1 * bs[c] + e1 * e1 * ass[c];
            d = c1 <= c2 ? d1 : 0.0f;
            e = c1 <= c2 ? 0.0f : e1;
        }
        kd[c] = d;
        ks[c] = e;
        cost += fmax(ss[c] - 2.0f * (d * bd[c] + e * bs[c]) + d * d * add[c] +
                     2.0f * d * e * ads[c] + e * e * ass[c], 0.0f);
    }
    return cost;
}

#endif
