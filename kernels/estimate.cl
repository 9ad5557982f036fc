/* estimate.cl: the Fourier estimates of MODEL.md "The fit", steps 2-4, as
 * starting values for the Levenberg-Marquardt kernels and as the maps of an
 * estimate-only run.
 *
 *  - phi_a = beta_2 / 2 (mod pi) and phi_n = beta_1, from the luminance-
 *    weighted sum over channels and rings of c_2 and c_1;
 *  - the lobe's shape (alpha_x, alpha_y) by a coarse-to-fine search over
 *    (log alpha_y, log alpha_x/alpha_y), comparing the even harmonics
 *    c_2k (k >= 1) with those of the flat-normal model sampled at the
 *    capture's own azimuths (so aliasing is the same in model and data);
 *    ks per channel is linear and solved in closed form for each candidate;
 *  - kd and theta_n from c_0 and c_1 after subtracting the chosen specular
 *    model's own c_0 and c_1.
 * One work-item per pixel; uniform loops so PoCL can vectorise across
 * work-items. */
#include "model.h"
#include "flags.h"
#include "capture.h"
#include "linfit.h"

#define SPEC(m, c) spectra[((h0 + (m)) * SV_NCH + (c)) * npix + p]

/* Flat-normal specular weights of ring r at the candidate shape. */
SV_FN void ring_weights(__global const float4 *lights, int k0, int n, sv_frame f,
                         float ax, float ay, float pe, float *ws)
{
    sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
    float ig = sv_ndf_norm(SV_DIST, pe);
    for (int j = 0; j < n; j++) {
        float4 l = lights[k0 + j];
        sv_weights w = sv_shade_n(SV_DIST, f, sv_v3(l.x, l.y, l.z), o, ax, ay, pe, ig);
        ws[j] = w.ws;
    }
}

/* Score of one candidate shape: sum_c max(<M, C_c>, 0)^2 / |M|^2 over the
 * even harmonics m >= 2 of every ring; num and den give ks_c = num_c / den. */
SV_FN float shape_score(__global const float2 *spectra, __global const float4 *lights,
                         __global const int4 *rings, __global const float2 *twiddle,
                         int nrings, int npix, int p, sv_frame f,
                         float ax, float ay, float pe, float *num, float *den)
{
    float ws[SV_MAX_RING_N];
    float d = 0.0f, score = 0.0f;
    for (int c = 0; c < SV_NCH; c++)
        num[c] = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        ring_weights(lights, k0, n, f, ax, ay, pe, ws);
        for (int m = 2; m <= n / 2; m += 2) {
            float mre = 0.0f, mim = 0.0f;
            for (int j = 0; j < n; j++) {
                float2 w = twiddle[toff + m * n + j];
                mre += ws[j] * w.x;
                mim += ws[j] * w.y;
            }
            d += mre * mre + mim * mim;
            for (int c = 0; c < SV_NCH; c++) {
                float2 cm = SPEC(m, c);
                num[c] += mre * cm.x + mim * cm.y;
            }
        }
    }
    *den = d;
    for (int c = 0; c < SV_NCH; c++) {
        float q = fmax(num[c], 0.0f);
        score += d > 0.0f ? q * q / d : 0.0f;
    }
    return score;
}

/* Full model at a given normal: kd_c and ks_c by linear least squares
 * (linfit.h); returns the sum of squared residuals. */
SV_FN float tilt_fit(__global const float *samples, __global const uchar *mask,
                     __global const float4 *lights, int nimages, int npix, int p,
                     float phi_a, float theta_n, float phi_n, float ax, float ay, float pe,
                     float *kd, float *ks)
{
    return sv_linear_kdks(samples, mask, npix, p, lights, nimages,
                          sv_make_frame(phi_a, theta_n, phi_n), ax, ay, pe, kd, ks);
}

/* Prices the normal's elevation th and keeps it (with its kd, ks) when it
 * beats *best. */
SV_FN void try_tilt(__global const float *samples, __global const uchar *mask,
                    __global const float4 *lights, int nimages, int npix, int p, float phi_a,
                    float th, float phi_n, float ax, float ay, float pe, float *best,
                    float *theta_n, float *kd, float *ks)
{
    float kdt[SV_NCH], kst[SV_NCH];
    float cst = tilt_fit(samples, mask, lights, nimages, npix, p, phi_a, th, phi_n, ax, ay, pe,
                         kdt, kst);
    if (cst < *best) {
        *best = cst;
        *theta_n = th;
        for (int c = 0; c < SV_NCH; c++) {
            kd[c] = kdt[c];
            ks[c] = kst[c];
        }
    }
}

__kernel void sv_estimate(__global const float *samples,
                          __global const uchar *mask,
                          __global const float4 *lights,
                          __global const int4 *rings,
                          __global const float2 *twiddle,
                          __global const float2 *spectra,
                          int nrings, int nimages, int npix,
                          float alpha_min, float theta_max, float p_start,
                          __global float *params,
                          __global uint *flags)
{
    int p = get_global_id(0);
    if (p >= npix)
        return;
    if (mask[p] & SV_MASK_BACKGROUND) {
        /* not fitted: every value 0, the normal straight up (the LM
         * kernels leave the pixel as it is) */
        for (int j = 0; j < SV_P_COUNT; j++)
            params[j * npix + p] = 0.0f;
        flags[p] = SV_FLAG_BACKGROUND;
        return;
    }
    uint flag = SV_FLAG_ESTIMATE_ONLY;
    if (nrings == 1)
        flag |= SV_FLAG_ILL_DETERMINED;

    /* Step 2: phases of c_2 and c_1. */
    float c2re = 0.0f, c2im = 0.0f, c1re = 0.0f, c1im = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int h0 = rings[r].w;
        for (int c = 0; c < SV_NCH; c++) {
            float2 s1 = SPEC(1, c), s2 = SPEC(2, c);
            c1re += SV_LUMA(c) * s1.x;
            c1im += SV_LUMA(c) * s1.y;
            c2re += SV_LUMA(c) * s2.x;
            c2im += SV_LUMA(c) * s2.y;
        }
    }
    float phi_a = 0.5f * atan2(c2im, c2re);
    if (phi_a < 0.0f)
        phi_a += SV_PI;
    float phi_n = atan2(c1im, c1re);
    if (phi_n < 0.0f)
        phi_n += 2.0f * SV_PI;

    /* Step 3: lobe shape, coarse grid then two local refinements. */
    sv_frame flat = sv_make_frame(phi_a, 0.0f, 0.0f);
    float num[SV_NCH], den;
    float la_lo = log(alpha_min);
    float step_a = -la_lo / 11.0f;            /* 12 values of alpha_y in [alpha_min, 1] */
    float step_r = log(8.0f) / 7.0f;          /* 8 values of alpha_x/alpha_y in [1, 8] */
    float best = -1.0f, best_la = la_lo, best_lr = 0.0f;
    for (int ja = 0; ja < 12; ja++) {
        for (int jr = 0; jr < 8; jr++) {
            float la = la_lo + step_a * (float)ja;
            float lr = step_r * (float)jr;
            float ay = exp(la), ax = fmin(exp(la + lr), 1.0f);
            float s = shape_score(spectra, lights, rings, twiddle, nrings, npix, p, flat,
                                  ax, ay, p_start, num, &den);
            if (s > best) {
                best = s;
                best_la = la;
                best_lr = lr;
            }
        }
    }
    for (int round = 0; round < 2; round++) {
        step_a *= 0.5f;
        step_r *= 0.5f;
        float cla = best_la, clr = best_lr;
        for (int da = -1; da <= 1; da++) {
            for (int dr = -1; dr <= 1; dr++) {
                float la = clamp(cla + step_a * (float)da, la_lo, 0.0f);
                float lr = fmax(clr + step_r * (float)dr, 0.0f);
                float ay = exp(la), ax = fmin(exp(la + lr), 1.0f);
                float s = shape_score(spectra, lights, rings, twiddle, nrings, npix, p, flat,
                                      ax, ay, p_start, num, &den);
                if (s > best) {
                    best = s;
                    best_la = la;
                    best_lr = lr;
                }
            }
        }
    }
    float ay = exp(best_la), ax = fmin(exp(best_la + best_lr), 1.0f);
    shape_score(spectra, lights, rings, twiddle, nrings, npix, p, flat, ax, ay, p_start, num, &den);
    float ks[SV_NCH];
    for (int c = 0; c < SV_NCH; c++)
        ks[c] = den > 0.0f ? fmax(num[c], 0.0f) / den : 0.0f;
    if (best_la <= la_lo + 1e-6f || ax >= 1.0f)
        flag |= SV_FLAG_AT_BOUND;

    /* Step 4: diffuse and tilt from c_0 and c_1 minus the specular model's. */
    float a[SV_NCH], b[SV_NCH], gg = 0.0f, hh = 0.0f;
    for (int c = 0; c < SV_NCH; c++) {
        a[c] = 0.0f;
        b[c] = 0.0f;
    }
    float cphi = cos(phi_n), sphi = sin(phi_n);
    for (int r = 0; r < nrings; r++) {
        float ws[SV_MAX_RING_N];
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        ring_weights(lights, k0, n, flat, ax, ay, p_start, ws);
        float m0 = 0.0f, m1re = 0.0f, m1im = 0.0f;
        for (int j = 0; j < n; j++) {
            float2 w = twiddle[toff + n + j];
            m0 += ws[j];
            m1re += ws[j] * w.x;
            m1im += ws[j] * w.y;
        }
        float ct = lights[k0].z, st = sqrt(fmax(1.0f - ct * ct, 0.0f));
        float g = (float)n * ct / SV_PI, h = (float)n * st / (2.0f * SV_PI);
        gg += g * g;
        hh += h * h;
        for (int c = 0; c < SV_NCH; c++) {
            float2 s0 = SPEC(0, c), s1 = SPEC(1, c);
            a[c] += (s0.x - ks[c] * m0) * g;
            b[c] += ((s1.x - ks[c] * m1re) * cphi + (s1.y - ks[c] * m1im) * sphi) * h;
        }
    }
    float la = 0.0f, lb = 0.0f;
    for (int c = 0; c < SV_NCH; c++) {
        a[c] /= gg;
        b[c] = hh > 0.0f ? b[c] / hh : 0.0f;
        la += SV_LUMA(c) * a[c];
        lb += SV_LUMA(c) * b[c];
    }
    /* theta_n from c_1 is biased where the tilted lobe itself has a c_1, so
     * it is one candidate among a few elevations; the full model's residual
     * (kd, ks linear at each) picks, and two bisections refine. */
    float th_c1 = fmin(atan2(fmax(lb, 0.0f), fmax(la, 1e-12f)), theta_max);
    float kd[SV_NCH];
    float theta_n = th_c1;
    float best_cost = tilt_fit(samples, mask, lights, nimages, npix, p, phi_a, th_c1, phi_n,
                               ax, ay, p_start, kd, ks);
    for (int j = 0; j <= 8; j++)
        try_tilt(samples, mask, lights, nimages, npix, p, phi_a, theta_max * (float)j / 8.0f,
                 phi_n, ax, ay, p_start, &best_cost, &theta_n, kd, ks);
    for (float step = theta_max / 16.0f; step > theta_max / 70.0f; step *= 0.5f) {
        float c0 = theta_n;
        for (int sgn = -1; sgn <= 1; sgn += 2)
            try_tilt(samples, mask, lights, nimages, npix, p, phi_a,
                     clamp(c0 + (float)sgn * step, 0.0f, theta_max), phi_n, ax, ay, p_start,
                     &best_cost, &theta_n, kd, ks);
    }
    if (theta_n >= theta_max * 0.999f && theta_max > 0.0f)
        flag |= SV_FLAG_AT_BOUND;

    /* Residual of the full model at the estimates, over the valid samples. */
    int count, masked;
    float mean = sv_pixel_mean(samples, mask, nimages, npix, p, &count, &masked);
    if (masked)
        flag |= SV_FLAG_MASKED;
    float resid = mean > 0.0f ? sqrt(best_cost / (float)count) / mean : 0.0f;
    if (mean < 1e-6f)
        flag |= SV_FLAG_NO_SIGNAL;
    if (ax < 1.05f * ay)
        flag |= SV_FLAG_ISOTROPIC;

    for (int c = 0; c < 3; c++) {
        int cc = c < SV_NCH ? c : SV_NCH - 1;
        params[(SV_P_KD + c) * npix + p] = kd[cc];
        params[(SV_P_KS + c) * npix + p] = ks[cc];
    }
    params[SV_P_AX * npix + p] = ax;
    params[SV_P_AY * npix + p] = ay;
    params[SV_P_P * npix + p] = p_start;
    params[SV_P_PHIA * npix + p] = phi_a;
    params[SV_P_THN * npix + p] = theta_n;
    params[SV_P_PHIN * npix + p] = phi_n;
    params[SV_P_RESID * npix + p] = resid;
    for (int j = SV_P_SIG_PHIA; j < SV_P_COUNT; j++)
        params[j * npix + p] = 0.0f;
    flags[p] = flag;
}
