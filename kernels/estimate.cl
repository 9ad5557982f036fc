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
 * Every pixel takes the same steps, so a work-item takes SV_LANES
 * neighbouring pixels, one per lane of a float vector (lanes.h), and every
 * choice is a select. */
#include "lanes.h"
#include "model.h"
#include "flags.h"
#include "capture.h"
#include "linfit.h"

/* c_m of channel c for the lanes' pixels (ring of first harmonic h0) */
SV_FN void spec(__global const float2 *spectra, int npix, vi pv, int h0, int m, int c, vf *re, vf *im)
{
    gather_f2(spectra, ((h0 + m) * SV_NCH + c) * npix, pv, re, im);
}

/* Flat-normal specular weights of ring r at the candidate shape, its axis
 * at phi_a (ca, sa: the cosine and sine, computed once a pixel). */
SV_FN void ring_weights(__global const float4 *lights, int k0, int n, vf ca, vf sa,
                         vf ax, vf ay, vf pe, vf *ws)
{
    sv_flat_lobe lb = sv_make_flat_lobe(SV_DIST, ca, sa, ax, ay, pe);
    for (int j = 0; j < n; j++) {
        float4 l = lights[k0 + j];
        float hx, hy, hz;
        sv_half_z(l.x, l.y, l.z, &hx, &hy, &hz);
        ws[j] = sv_flat_ws(SV_DIST, &lb, l.x, l.y, l.z, hx, hy, hz);
    }
}

/* Score of one candidate shape: sum_c max(<M, C_c>, 0)^2 / |M|^2 over the
 * even harmonics m >= 2 of every ring; num and den give ks_c = num_c / den. */
SV_FN vf shape_score(__global const float2 *spectra, __global const float4 *lights,
                      __global const int4 *rings, __global const float2 *twiddle,
                      int nrings, int npix, vi pv, vf ca, vf sa,
                      vf ax, vf ay, vf pe, vf *num, vf *den)
{
    vf ws[SV_MAX_RING_N];
    vf d = 0.0f, score = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        num[c] = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        ring_weights(lights, k0, n, ca, sa, ax, ay, pe, ws);
        for (int m = 2; m <= n / 2; m += 2) {
            vf mre = 0.0f, mim = 0.0f;
            for (int j = 0; j < n; j++) {
                float2 w = twiddle[toff + m * n + j];
                mre += ws[j] * w.x;
                mim += ws[j] * w.y;
            }
            d += mre * mre + mim * mim;
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                vf cre, cim;
                spec(spectra, npix, pv, h0, m, c, &cre, &cim);
                num[c] += mre * cre + mim * cim;
            }
        }
    }
    *den = d;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        vf q = fmax(num[c], (vf)0.0f);
        score += d > 0.0f ? q * q / d : (vf)0.0f;
    }
    return score;
}

/* Prices the normal's elevation th with the full model, kd_c and ks_c by
 * linear least squares (linfit.h), and keeps it (with its kd, ks) in the
 * lanes where it beats *best. */
SV_FN void try_tilt(__global const float *samples, __global const uchar *mask,
                    __global const float4 *lights, int nimages, int npix, vi pv, vf phi_a,
                    vf th, vf phi_n, vf ax, vf ay, vf pe, vf *best,
                    vf *theta_n, vf *kd, vf *ks)
{
    vf kdt[SV_NCH], kst[SV_NCH];
    vf cst = sv_linear_kdks(SV_PIXEL_PASS, lights, nimages, sv_make_frame(phi_a, th, phi_n), ax, ay,
                            pe, kdt, kst);
    vi better = cst < *best;
    *best = better ? cst : *best;
    *theta_n = better ? th : *theta_n;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        kd[c] = better ? kdt[c] : kd[c];
        ks[c] = better ? kst[c] : ks[c];
    }
}

/* The lanes' shape search keeps the candidate (la, lr), with its sums
 * num, den, where s beats best. */
SV_FN void keep_shape(vf s, vf la, vf lr, const vf *num, vf den, vf *best, vf *best_la,
                      vf *best_lr, vf *bnum, vf *bden)
{
    vi better = s > *best;
    *best = better ? s : *best;
    *best_la = better ? la : *best_la;
    *best_lr = better ? lr : *best_lr;
    *bden = better ? den : *bden;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        bnum[c] = better ? num[c] : bnum[c];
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
                          __global uint *flags,
                          int one_ring)
{
    int p0 = get_global_id(0) * SV_LANES;
    if (p0 >= npix)
        return;
    vi pv;
    for (int l = 0; l < SV_LANES; l++)
        LI(pv, l) = min(p0 + l, npix - 1);   /* lanes past the end repeat the last pixel */

    /* Step 2: phases of c_2 and c_1. */
    vf c2re = 0.0f, c2im = 0.0f, c1re = 0.0f, c1im = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int h0 = rings[r].w;
        SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
            vf s1re, s1im, s2re, s2im;
            spec(spectra, npix, pv, h0, 1, c, &s1re, &s1im);
            spec(spectra, npix, pv, h0, 2, c, &s2re, &s2im);
            c1re += SV_LUMA(c) * s1re;
            c1im += SV_LUMA(c) * s1im;
            c2re += SV_LUMA(c) * s2re;
            c2im += SV_LUMA(c) * s2im;
        }
    }
    vf phi_a = 0.5f * atan2(c2im, c2re);
    phi_a = phi_a < 0.0f ? phi_a + SV_PI : phi_a;
    vf phi_n = atan2(c1im, c1re);
    phi_n = phi_n < 0.0f ? phi_n + 2.0f * SV_PI : phi_n;

    /* Step 3: lobe shape, coarse grid then two local refinements. */
    vf ca = cos(phi_a), sa = sin(phi_a);
    vf num[SV_NCH], den, pe = (vf)p_start;
    float la_lo = log(alpha_min);
    float step_a = -la_lo / 11.0f;            /* 12 values of alpha_y in [alpha_min, 1] */
    float step_r = log(8.0f) / 7.0f;          /* 8 values of alpha_x/alpha_y in [1, 8] */
    vf best = -1.0f, best_la = la_lo, best_lr = 0.0f;
    vf bnum[SV_NCH], bden = 0.0f;   /* the best candidate's sums, for ks */
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        bnum[c] = 0.0f;
    for (int ja = 0; ja < 12; ja++) {
        for (int jr = 0; jr < 8; jr++) {
            float la = la_lo + step_a * (float)ja;
            float lr = step_r * (float)jr;
            /* alpha_x is clamped to 1: once there, the larger ratios give
             * the same lobe, and the same score cannot beat it */
            if (jr > 0 && exp(la + step_r * (float)(jr - 1)) >= 1.0f)
                continue;
            vf ay = (vf)exp(la), ax = (vf)fmin(exp(la + lr), 1.0f);
            vf s = shape_score(spectra, lights, rings, twiddle, nrings, npix, pv, ca, sa, ax, ay, pe,
                               num, &den);
            keep_shape(s, (vf)la, (vf)lr, num, den, &best, &best_la, &best_lr, bnum, &bden);
        }
    }
    for (int round = 0; round < 2; round++) {
        step_a *= 0.5f;
        step_r *= 0.5f;
        vf cla = best_la, clr = best_lr;
        for (int da = -1; da <= 1; da++) {
            for (int dr = -1; dr <= 1; dr++) {
                if (da == 0 && dr == 0)   /* the best so far: priced */
                    continue;
                vf la = clamp(cla + step_a * (float)da, (vf)la_lo, (vf)0.0f);
                vf lr = fmax(clr + step_r * (float)dr, (vf)0.0f);
                vf ay = exp(la), ax = fmin(exp(la + lr), (vf)1.0f);
                vf s = shape_score(spectra, lights, rings, twiddle, nrings, npix, pv, ca, sa, ax, ay,
                                   pe, num, &den);
                keep_shape(s, la, lr, num, den, &best, &best_la, &best_lr, bnum, &bden);
            }
        }
    }
    vf ay = exp(best_la), ax = fmin(exp(best_la + best_lr), (vf)1.0f);
    den = bden;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        num[c] = bnum[c];
    vf ks[SV_NCH];
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        ks[c] = den > 0.0f ? fmax(num[c], (vf)0.0f) / den : (vf)0.0f;

    /* Step 4: diffuse and tilt from c_0 and c_1 minus the specular model's. */
    vf a[SV_NCH], b[SV_NCH];
    float gg = 0.0f, hh = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        a[c] = 0.0f;
        b[c] = 0.0f;
    }
    vf cphi = cos(phi_n), sphi = sin(phi_n);
    for (int r = 0; r < nrings; r++) {
        vf ws[SV_MAX_RING_N];
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        ring_weights(lights, k0, n, ca, sa, ax, ay, pe, ws);
        vf m0 = 0.0f, m1re = 0.0f, m1im = 0.0f;
        for (int j = 0; j < n; j++) {
            float2 w = twiddle[toff + n + j];
            m0 += ws[j];
            m1re += ws[j] * w.x;
            m1im += ws[j] * w.y;
        }
        /* a flat diffuse pixel's c_0 and a small tilt's c_1, per unit kd
         * and tilt: sums over the ring's lights of cos and sin theta_i
         * (each light's own, where the ring gives its elevations) */
        float sc = 0.0f, ss = 0.0f;
        for (int j = 0; j < n; j++) {
            float cz = lights[k0 + j].z;
            sc += cz;
            ss += sqrt(fmax(1.0f - cz * cz, 0.0f));
        }
        float g = sc / SV_PI, h = ss / (2.0f * SV_PI);
        gg += g * g;
        hh += h * h;
        SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
            vf s0re, s0im, s1re, s1im;
            spec(spectra, npix, pv, h0, 0, c, &s0re, &s0im);
            spec(spectra, npix, pv, h0, 1, c, &s1re, &s1im);
            a[c] += (s0re - ks[c] * m0) * g;
            b[c] += ((s1re - ks[c] * m1re) * cphi + (s1im - ks[c] * m1im) * sphi) * h;
        }
    }
    vf la = 0.0f, lb = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        a[c] /= gg;
        b[c] = hh > 0.0f ? b[c] / hh : (vf)0.0f;
        la += SV_LUMA(c) * a[c];
        lb += SV_LUMA(c) * b[c];
    }
    /* theta_n from c_1 is biased where the tilted lobe itself has a c_1, so
     * it is one candidate among a few elevations; the full model's residual
     * (kd, ks linear at each) picks, and two bisections refine. */
    vf th_c1 = fmin(atan2(fmax(lb, (vf)0.0f), fmax(la, (vf)1e-12f)), (vf)theta_max);
    vf kd[SV_NCH];
    vf theta_n = th_c1;
    vf best_cost = sv_linear_kdks(SV_PIXEL_PASS, lights, nimages, sv_make_frame(phi_a, th_c1, phi_n),
                                  ax, ay, pe, kd, ks);
    for (int j = 0; j <= 8; j++)
        try_tilt(samples, mask, lights, nimages, npix, pv, phi_a, (vf)(theta_max * (float)j / 8.0f),
                 phi_n, ax, ay, pe, &best_cost, &theta_n, kd, ks);
    for (float step = theta_max / 16.0f; step > theta_max / 70.0f; step *= 0.5f) {
        vf c0 = theta_n;
        for (int sgn = -1; sgn <= 1; sgn += 2)
            try_tilt(samples, mask, lights, nimages, npix, pv, phi_a,
                     clamp(c0 + (float)sgn * step, (vf)0.0f, (vf)theta_max), phi_n, ax, ay, pe,
                     &best_cost, &theta_n, kd, ks);
    }

    for (int l = 0; l < SV_LANES && p0 + l < npix; l++) {
        int p = p0 + l;
        if (mask[p] & SV_MASK_BACKGROUND) {
            /* not fitted: every value 0, the normal straight up (the LM
             * kernels leave the pixel as it is) */
            for (int j = 0; j < SV_P_COUNT; j++)
                params[j * npix + p] = 0.0f;
            flags[p] = SV_FLAG_BACKGROUND;
            continue;
        }
        uint flag = SV_FLAG_ESTIMATE_ONLY;
        float lax = LF(ax, l), lay = LF(ay, l), tn = LF(theta_n, l);
        if (one_ring)   /* every light at one elevation: the (ks, alpha) ridge */
            flag |= SV_FLAG_ILL_DETERMINED;
        if (LF(best_la, l) <= la_lo + 1e-6f || lax >= 1.0f)
            flag |= SV_FLAG_AT_BOUND;
        if (tn >= theta_max * 0.999f && theta_max > 0.0f)
            flag |= SV_FLAG_AT_BOUND;
        /* residual of the full model at the estimates, over the valid samples */
        int count, masked;
        float mean = sv_pixel_mean(samples, mask, nimages, npix, p, &count, &masked);
        if (masked)
            flag |= SV_FLAG_MASKED;
        float resid = mean > 0.0f ? sqrt(LF(best_cost, l) / (float)count) / mean : 0.0f;
        if (mean < 1e-6f)
            flag |= SV_FLAG_NO_SIGNAL;
        if (lax < 1.05f * lay)
            flag |= SV_FLAG_ISOTROPIC;
        for (int c = 0; c < 3; c++) {
            int cc = c < SV_NCH ? c : SV_NCH - 1;
            params[(SV_P_KD + c) * npix + p] = LF(kd[cc], l);
            params[(SV_P_KS + c) * npix + p] = LF(ks[cc], l);
        }
        params[SV_P_AX * npix + p] = lax;
        params[SV_P_AY * npix + p] = lay;
        params[SV_P_P * npix + p] = p_start;
        params[SV_P_PHIA * npix + p] = LF(phi_a, l);
        params[SV_P_THN * npix + p] = tn;
        params[SV_P_PHIN * npix + p] = LF(phi_n, l);
        params[SV_P_RESID * npix + p] = resid;
        for (int j = SV_P_SIG_PHIA; j < SV_P_COUNT; j++)
            params[j * npix + p] = 0.0f;
        flags[p] = flag;
    }
}
