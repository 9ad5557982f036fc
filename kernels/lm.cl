/* lm.cl: the per-pixel Levenberg-Marquardt fits of MODEL.md "The fit",
 * steps 3-6, all channels jointly (shared geometry and roughness,
 * per-channel kd and ks):
 *
 *   sv_lm_spectral  ks, alpha_x, alpha_y, phi_a (p) on the even harmonics
 *                   c_2k, k >= 1, of every ring, the model sampled at the
 *                   capture's own azimuths (the same aliasing as the data);
 *                   the normal is z in the first loop, the current one after;
 *   sv_lm_diffuse   kd and the normal on c_0 and c_1, the specular model's own
 *                   c_0, c_1 included;
 *   sv_lm_full      everything on every valid sample of every ring, from the
 *                   current values and, in the first loop, from more starts
 *                   (see plan_start); then the one-ring rule, the standard
 *                   errors, the flags and the canonical form.
 *
 * Unknowns x: kd[SV_NCH], log ks[SV_NCH], q[SV_NQ] (model_dual.h: log alpha_x,
 * log alpha_y, phi_a, normal slopes gx, gy, [log p]).  Residuals are divided
 * by the pixel's mean signal (harmonics also by the ring's N) so that costs
 * are relative.  Trial steps are priced with model.h (no derivatives);
 * accepted ones rebuild J^T J and J^T e from model_dual.h (exact
 * derivatives).  Bounds are kept by projection after each step, and an
 * unknown on a bound that the descent would push out is held (docs/fit.md).
 *
 * Lanes (lanes.h): a work-item fits SV_LANES pixels at a time, one per
 * lane, and every number below is a vf.  A lane whose pixel is done takes
 * the next pixel of a queue that all work-items share, so that no lane
 * waits for a slower one (iteration counts differ by a factor of two
 * between neighbouring pixels, and by a hundred for the few pixels that
 * need more starts: bench/README.md).  Each lane goes through the phases
 * below; the solver's arithmetic is the same for every lane, so a pixel
 * gets the same answer whichever lane and work-item take it. */
#include "params.h"
#include "flags.h"
#include "capture.h"
#if SV_DIST == SV_DIST_EXPPOW
#define SV_NQ 6
#else
#define SV_NQ 5
#endif
/* A lane's data, copied into the lane when it takes its pixel where lanes
 * are vectors and the data fit (ys, ym not 0), so that the costs and
 * normal equations read them in one vector load rather than one load per
 * lane from pixels spread over the tile; else read in place.  The full fit
 * keeps its samples and mask bytes (linfit.h's view of a pixel: at most
 * YCAP images), the staged fits its spectra (spec_of: at most YCAP / 2
 * harmonics over the rings). */
#define YCAP 64
#define SV_PIXEL_ARGS __global const float *samples, __global const uchar *mask, int npix, vi pv, \
    const vf *ys, const vi *ym
#define SV_PIXEL_PASS samples, mask, npix, pv, ys, ym
#define SV_SAMPLE(k, c) (ys ? ys[(k) * SV_NCH + (c)] : gather_f(samples, ((k) * SV_NCH + (c)) * npix, pv))
#define SV_MASKBITS(k) (ym ? ym[k] : gather_u8(mask, (k) * npix, pv))
#include "lanes.h"
#include "model.h"
#include "model_dual.h"
#include "linfit.h"

#define NP (2 * SV_NCH + SV_NQ)
#define IKD(c) (c)
#define IKS(c) (SV_NCH + (c))   /* holds log ks: keeps the one-ring ridge straight */
#define LKS_MIN (-18.0f)
#define IQ(j) (2 * SV_NCH + (j))
/* Iterations a one-ring ridge start gets before it must be below the best
 * cost so far to go on (docs/fit.md, "Starts"). */
#define RIDGE_ITER 6
/* Iterations the previous loop's fit gets in a later loop before it must be
 * below the primary run's cost to go on. */
#define PREV_ITER 2
/* Iterations the rule's start at its own roughness gets before it must be
 * below the rule's run to go on. */
#define RULE_AT_ITER 6
/* That start is made where the normal is tilted by less than 2 degrees
 * (this is tan^2): a tilt sweeps the half vector's elevation around the
 * ring, which fixes the roughness; without one the ridge is flat.  (At 5
 * degrees a third of the population's pixels took it, for 25% more
 * instructions, with the same maps on untilted captures.) */
#define RULE_AT_TILT2 0.00122f
/* log 2: lobes fitted less than twice as long as wide try the broad start
 * on one ring (round_trap), with this many iterations before it must be
 * below the best cost to go on (with the start in every loop, 6 put the
 * normal's p95 on a Beckmann capture at 1.72 deg, 12 at 1.59, to
 * convergence 1.58; 12 cost 1-3% of the full fit's time more than 6) */
#define ROUND_TRAP_LOG_ANISO 0.6931472f
#define ROUND_TRAP_ITER 12
/* Pixels a work-item takes from the shared queue at a time: one atomic per
 * SV_LANES pixels, not one a pixel (the cores fought over the counter's
 * cache line: a third of the time of taking a pixel went to the atomic). */
#define QBATCH SV_LANES

#define MODE_SPECTRAL 0
#define MODE_DIFFUSE 1
#define MODE_FULL 2

/* lm.cl is built once for each of its kernels, with -DSV_LM_MODE= the
 * kernel's mode (fitdev.c), so that the mode is a constant everywhere and
 * the other modes' code is never emitted: rusticl (llvmpipe) inlines all
 * that a kernel can reach before it folds constants, and with the mode an
 * argument the spectral and diffuse kernels carried the full fit's code
 * through every pass (building lm.cl there took 8 minutes; docs/fit.md,
 * "Loop limits").  The mode arguments stay, to say which mode a helper
 * works for. */
#ifndef SV_LM_MODE
#error "lm.cl needs -DSV_LM_MODE=0 (spectral), 1 (diffuse) or 2 (full)"
#endif
#define IS_MODE(mode, m) (SV_LM_MODE == (m))

/* What every kernel takes, and what every helper takes (the lanes' pixels
 * added). */
#define LM_KARGS __global const float *samples, __global const uchar *mask, \
    __global const float4 *lights, __global const int4 *rings, __global const float2 *twiddle, \
    __global const float2 *spectra, int nrings, int nimages, int npix, __global const float *cfg, \
    int4 at
/* lp: the lanes' pixel centres from the rig's axis (pixels, +y up) where
 * the lights or the camera are near (SV_S_NEAR_D, SV_S_CAM_D;
 * lane_position), else 0 */
#define LM_ARGS LM_KARGS, vi pv, const vf *ys, const vi *ym, const float4 *hv, const vf *lp
#define LM_KPASS samples, mask, lights, rings, twiddle, spectra, nrings, nimages, npix, cfg, at
#define LM_PASS LM_KPASS, pv, ys, ym, hv, lp

SV_FN int is_active(int mode, int i)
{
    if (IS_MODE(mode, MODE_FULL))
        return 1;
    if (i < SV_NCH)                               /* kd */
        return IS_MODE(mode, MODE_DIFFUSE);
    if (i < 2 * SV_NCH)                           /* ks */
        return IS_MODE(mode, MODE_SPECTRAL);
    i -= 2 * SV_NCH;
    if (i == SV_Q_GX || i == SV_Q_GY)
        return IS_MODE(mode, MODE_DIFFUSE);
    return IS_MODE(mode, MODE_SPECTRAL);                 /* alphas, phi_a, p */
}

/* ---- one lane's values in and out (plain floats) ------------------------- */

/* Lane l of x from the parameter buffer at pixel p (slopes from the angles,
 * logs of the positive unknowns). */
SV_FN void load_lane(__global const float *params, int npix, int p, vf *x, int l)
{
    float tn = params[SV_P_THN * npix + p], pn = params[SV_P_PHIN * npix + p];
    float g = tan(tn);
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        LF(x[IKD(c)], l) = params[(SV_P_KD + c) * npix + p];
        LF(x[IKS(c)], l) = log(fmax(params[(SV_P_KS + c) * npix + p], 1e-8f));
    }
    LF(x[IQ(SV_Q_LAX)], l) = log(fmax(params[SV_P_AX * npix + p], 1e-4f));
    LF(x[IQ(SV_Q_LAY)], l) = log(fmax(params[SV_P_AY * npix + p], 1e-4f));
    LF(x[IQ(SV_Q_PHIA)], l) = params[SV_P_PHIA * npix + p];
    LF(x[IQ(SV_Q_GX)], l) = g * cos(pn);
    LF(x[IQ(SV_Q_GY)], l) = g * sin(pn);
#if SV_NQ > 5
    LF(x[IQ(SV_Q_LP)], l) = log(fmax(params[SV_P_P * npix + p], 0.2f));
#endif
}

/* Writes lane l of x back as it is (the staged fits hand raw values on;
 * sv_lm_full writes the canonical form). */
SV_FN void store_lane(__global float *params, int npix, int p, vf *x, int l)
{
    float gx = LF(x[IQ(SV_Q_GX)], l), gy = LF(x[IQ(SV_Q_GY)], l);
    float pn = atan2(gy, gx);
    for (int c = 0; c < 3; c++) {
        int cc = c < SV_NCH ? c : SV_NCH - 1;
        params[(SV_P_KD + c) * npix + p] = LF(x[IKD(cc)], l);
        params[(SV_P_KS + c) * npix + p] = exp(LF(x[IKS(cc)], l));
    }
    params[SV_P_AX * npix + p] = exp(LF(x[IQ(SV_Q_LAX)], l));
    params[SV_P_AY * npix + p] = exp(LF(x[IQ(SV_Q_LAY)], l));
    params[SV_P_PHIA * npix + p] = LF(x[IQ(SV_Q_PHIA)], l);
    params[SV_P_THN * npix + p] = atan(sqrt(gx * gx + gy * gy));
    params[SV_P_PHIN * npix + p] = pn < 0.0f ? pn + 2.0f * SV_PI : pn;
#if SV_NQ > 5
    params[SV_P_P * npix + p] = exp(LF(x[IQ(SV_Q_LP)], l));
#else
    params[SV_P_P * npix + p] = 1.0f;
#endif
}

SV_FN void copy_lane(vf *to, vf *from, int l)
{
    SV_UNROLL for (int i = 0; i < NP; i++)
        LF(to[i], l) = LF(from[i], l);
}

/* ---- bounds ---------------------------------------------------------------- */

/* The box of MODEL.md for unknown i: 1 with [*lo, *hi] for the unknowns
 * bounded one by one (kd >= 0, log ks, log alpha, log p), 0 for the
 * slopes (a cone, not a box) and phi_a (free).  project(), leaves() and
 * finish_pixels()'s at_bound all read it, so the bounds live here only. */
SV_FN int bound_range(int i, __global const float *cfg, float *lo, float *hi)
{
    if (i < SV_NCH) {
        *lo = 0.0f;
        *hi = 1e30f;   /* kd has no upper bound */
    } else if (i < 2 * SV_NCH) {
        *lo = LKS_MIN;   /* ks >= 0 is the range: e^-18 only keeps log ks finite */
        *hi = cfg[SV_S_LOG_KS_MAX];
    } else if (i == IQ(SV_Q_LAX) || i == IQ(SV_Q_LAY)) {
        *lo = cfg[SV_S_LOG_ALPHA_MIN];
        *hi = 0.0f;
#if SV_NQ > 5
    } else if (i == IQ(SV_Q_LP)) {
        *lo = log(0.2f);
        *hi = log(3.0f);
#endif
    } else {
        return 0;
    }
    return 1;
}

/* Keeps the lanes m of x inside the bounds of MODEL.md, and phi_a (free:
 * the lobe turns with it) within a thousand radians: a vector's sin and
 * cos take a slower path for every lane when one lane's angle is huge, and
 * the other lanes' last bits change (PoCL 3.1), which would make a pixel's
 * fit depend on its neighbours in the vector. */
SV_FN void project(vf *x, vi m, __global const float *cfg)
{
    vf pa = x[IQ(SV_Q_PHIA)];
    vi wild = m && !(fabs(pa) < 1e3f);
    if (ANY(wild))
        x[IQ(SV_Q_PHIA)] = wild ? fmod(pa, (vf)(2.0f * SV_PI)) : pa;
    float gmax = cfg[SV_S_TAN_THETA_MAX];
    SV_UNROLL for (int i = 0; i < NP; i++) {
        float lo, hi;
        if (bound_range(i, cfg, &lo, &hi))
            x[i] = m ? clamp(x[i], (vf)lo, (vf)hi) : x[i];
    }
    {
        vf g = sqrt(x[IQ(SV_Q_GX)] * x[IQ(SV_Q_GX)] + x[IQ(SV_Q_GY)] * x[IQ(SV_Q_GY)]);
        vi out = m && g > gmax;
        x[IQ(SV_Q_GX)] = out ? x[IQ(SV_Q_GX)] * (gmax / g) : x[IQ(SV_Q_GX)];
        x[IQ(SV_Q_GY)] = out ? x[IQ(SV_Q_GY)] * (gmax / g) : x[IQ(SV_Q_GY)];
    }
}

SV_FN vf x_p(const vf *x)
{
#if SV_NQ > 5
    return exp(x[IQ(SV_Q_LP)]);
#else
    return (vf)1.0f;
#endif
}

/* The one-ring rule (docs/fit.md): a prior on the log mean roughness of
 * weight pw (0: none). */
SV_FN vf prior_residual(const vf *x, vf pw, __global const float *cfg)
{
    return pw * (0.5f * (x[IQ(SV_Q_LAX)] + x[IQ(SV_Q_LAY)]) - cfg[SV_S_PRIOR_LA]);
}

/* ---- costs (model.h, no derivatives) ------------------------------------ */

/* The lanes' view where the camera is near (camera_distance; lp, model.h
 * sv_near_view). */
SV_FN sv_vec3 lane_view(const vf *lp, __global const float *cfg)
{
    return sv_near_view((vf)cfg[SV_S_CAM_D], (vf)cfg[SV_S_CAM_X], (vf)cfg[SV_S_CAM_Y], lp[0], lp[1]);
}

/* Whether the lanes see their own view (lp given and the camera near). */
SV_FN int own_view(const vf *lp, __global const float *cfg) { return lp && cfg[SV_S_CAM_D] > 0.0f; }

/* Light k's direction and half vector, and 1 / |i + o| (sv_dshade's hl):
 * for near lights or a near camera (lp) each lane's own: the light's
 * direction where it is near (model.h sv_near_dir), the view o where the
 * camera is (0: +z); else from the lights' table hv (half vector, its
 * length's inverse) where the work-item made one (lm_lanes), else
 * computed. */
SV_FN vf near_vectors(__global const float4 *lights, const vf *lp, const sv_vec3 *o,
                      __global const float *cfg, int k, sv_vec3 *i, sv_vec3 *h)
{
    float4 l = lights[k];
    *i = sv_v3((vf)l.x, (vf)l.y, (vf)l.z);
    if (cfg[SV_S_NEAR_D] > 0.0f)
        *i = sv_near_dir(*i, (vf)cfg[SV_S_NEAR_D], lp[0], lp[1]);
    if (o) {
        sv_vec3 s = sv_add(*i, *o);
        vf sl = 1.0f / sqrt(sv_dot(s, s));
        *h = sv_scale(s, sl);
        return sl;
    }
    vf hl = 1.0f / sqrt(i->x * i->x + i->y * i->y + (i->z + 1.0f) * (i->z + 1.0f));
    *h = sv_v3(i->x * hl, i->y * hl, (i->z + 1.0f) * hl);
    return hl;
}

SV_FN void light_vectors(__global const float4 *lights, const float4 *hv, const vf *lp,
                         const sv_vec3 *o, __global const float *cfg, int k, sv_vec3 *i, sv_vec3 *h)
{
    if (lp) {
        near_vectors(lights, lp, o, cfg, k, i, h);
    } else if (hv) {
        float4 l = lights[k], q = hv[k];
        *i = sv_v3((vf)l.x, (vf)l.y, (vf)l.z);
        *h = sv_v3((vf)q.x, (vf)q.y, (vf)q.z);
    } else {
        sv_light_vectors(lights[k], i, h);
    }
}

SV_FN float light_hl(__global const float4 *lights, const float4 *hv, int k)
{
    float4 l = lights[k];
    return hv ? hv[k].w : sv_half_len(l.x, l.y, l.z);
}

/* The model at x, set up once for every sample (cost_full and
 * residual_structure): the lobe in its frame, seen from the lanes' own
 * view where the camera is near, and ks per channel. */
SV_FN sv_lobe full_model(const vf *x, vf *ks, const vf *lp, __global const float *cfg)
{
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        ks[c] = exp(x[IKS(c)]);
    if (own_view(lp, cfg))
        return sv_make_lobe_view(SV_DIST, f, lane_view(lp, cfg), exp(x[IQ(SV_Q_LAX)]), exp(x[IQ(SV_Q_LAY)]),
                                 x_p(x));
    return sv_make_lobe(SV_DIST, f, exp(x[IQ(SV_Q_LAX)]), exp(x[IQ(SV_Q_LAY)]), x_p(x));
}

/* Image k's residuals per channel, scaled by inv, masked or not; its mask
 * bits returned (bit c set: channel c masked, no residual). The callers
 * drop the masked ones each as it did before the two shared this, so that
 * the compiler contracts the same products and the maps stay the same. */
SV_FN vi full_residuals(const vf *x, const sv_lobe *lb, const vf *ks, LM_ARGS, int k, vf inv, vf *e)
{
    sv_vec3 i, h;
    light_vectors(lights, hv, lp, own_view(lp, cfg) ? &lb->o : 0, cfg, k, &i, &h);
    sv_weights w = sv_shade_lobe(SV_DIST, lb, i, h);
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        e[c] = (w.wd * x[IKD(c)] + w.ws * ks[c] - SV_SAMPLE(k, c)) * inv;
    return SV_MASKBITS(k);
}

SV_FN vf cost_full(const vf *x, LM_ARGS, vf inv)
{
    vf ks[SV_NCH];
    sv_lobe lb = full_model(x, ks, lp, cfg);
    vf cost = 0.0f;
    for (int k = 0; k < nimages; k++) {
        vf e[SV_NCH];
        vi mk = full_residuals(x, &lb, ks, LM_PASS, k, inv, e);
        SV_UNROLL for (int c = 0; c < SV_NCH; c++)
            cost += ((mk >> c) & 1) == 0 ? e[c] * e[c] : (vf)0.0f;
    }
    return cost;
}

/* How much of the residual at x has the model's shape rather than the
 * noise's: the larger of its correlation across channels (the sum over
 * samples and pairs of channels c < c' of e_c e_c') and between
 * neighbouring lights of a ring (e_k e_k+1, the ring closed), each over
 * the sum of e^2.  A wrong basin misfits every channel alike, as a smooth
 * curve around the ring (noise-free captures: median 0.5-0.99); the
 * noise's residual at a minimum is white, its correlations a little
 * negative (median -0.1 to -0.17, p99 0.21-0.25).  docs/fit.md, "Starts". */
SV_FN vf residual_structure(const vf *x, LM_ARGS, vf inv)
{
    vf ks[SV_NCH];
    sv_lobe lb = full_model(x, ks, lp, cfg);
    vf total = 0.0f, cross = 0.0f, lag = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int n = rings[r].x, k0 = rings[r].y;
        vf first[SV_NCH], prev[SV_NCH];
        for (int j = 0; j < n; j++) {
            vf e[SV_NCH];
            vi mk = full_residuals(x, &lb, ks, LM_PASS, k0 + j, inv, e);
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                e[c] = ((mk >> c) & 1) == 0 ? e[c] : (vf)0.0f;   /* masked: no residual */
                total += e[c] * e[c];
                lag += j > 0 ? e[c] * prev[c] : (vf)0.0f;
                first[c] = j == 0 ? e[c] : first[c];
                prev[c] = e[c];
            }
            SV_UNROLL for (int c = 0; c < SV_NCH; c++)
                SV_UNROLL for (int c2 = c + 1; c2 < SV_NCH; c2++)
                    cross += e[c] * e[c2];
        }
        SV_UNROLL for (int c = 0; c < SV_NCH; c++)
            lag += n > 2 ? prev[c] * first[c] : (vf)0.0f;
    }
    return fmax(cross, lag) / fmax(total, (vf)1e-30f);
}

/* Below this relative RMS residual a fit is at its own arithmetic's
 * precision (float: about 1e-5 of a sharp lobe's peak; double: the float32
 * images' rounding, a right basin's 1e-7, docs/fit.md "Precision"), and
 * the residual's structure is the rounding's, which the channels share:
 * it is not measured there. */
#ifdef SV_DOUBLE
#define STRUCT_FLOOR 3e-7f
#else
#define STRUCT_FLOOR 1e-5f
#endif
/* Where the one-ring rule follows, the data-only runs stop at
 * fit.staged_tolerance along the ridge, and what they leave of the
 * residual has the model's shape too: on a noise-free float capture the
 * test then marked most pixels (the full fit 14 times slower); wrong
 * basins leave 1e-3 and more there (docs/fit.md, "Starts"). */
#define STRUCT_FLOOR_RULE 1e-4f
/* Whether the structure test applies to a pixel whose best residual is
 * rms: switched on, below the retry level (above it the pixel is doubtful
 * anyway) and above the floor. */
SV_FN int structure_applies(sf rms, __global const float *cfg)
{
    float floor = cfg[SV_S_ONE_RING] > 0.0f && cfg[SV_S_PRIOR_W] > 0.0f ? STRUCT_FLOOR_RULE : STRUCT_FLOOR;
    return cfg[SV_S_RETRY_CORR] < 1.0f && !(rms > cfg[SV_S_RETRY]) && rms > floor;
}

/* Harmonic modes: m = 2, 4, ... (spectral) or m = 0, 1 (diffuse). */
SV_FN int first_m(int mode) { return IS_MODE(mode, MODE_SPECTRAL) ? 2 : 0; }
SV_FN int step_m(int mode) { return IS_MODE(mode, MODE_SPECTRAL) ? 2 : 1; }
SV_FN int last_m(int mode, int n) { return IS_MODE(mode, MODE_SPECTRAL) ? n / 2 : 1; }

/* Harmonic h (over all rings) of channel c for the lanes' pixels. */
SV_FN void spec_of(__global const float2 *spectra, int npix, vi pv, const vf *ys, int h, int c,
                   vf *re, vf *im)
{
    if (ys) {
        *re = ys[2 * (h * SV_NCH + c)];
        *im = ys[2 * (h * SV_NCH + c) + 1];
    } else {
        gather_f2(spectra, (h * SV_NCH + c) * npix, pv, re, im);
    }
}

SV_FN vf cost_harmonic(int mode, const vf *x, LM_ARGS, vf inv)
{
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    sv_lobe lb = sv_make_lobe(SV_DIST, f, exp(x[IQ(SV_Q_LAX)]), exp(x[IQ(SV_Q_LAY)]), x_p(x));
    vf cost = 0.0f, ks[SV_NCH];
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        ks[c] = exp(x[IKS(c)]);
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        /* the ring's model first, then each harmonic's sums in registers */
        vf wd[SV_MAX_RING_N], ws[SV_MAX_RING_N];
        vf s = inv / (float)n;
        for (int j = 0; j < n; j++) {
            sv_vec3 i, h;
            light_vectors(lights, hv, 0, 0, cfg, k0 + j, &i, &h);   /* the harmonics: the ring's */
            sv_weights w = sv_shade_lobe(SV_DIST, &lb, i, h);
            wd[j] = w.wd;
            ws[j] = w.ws;
        }
        for (int m = first_m(mode); m <= last_m(mode, n); m += step_m(mode)) {
            vf dr = 0.0f, di = 0.0f, sr = 0.0f, si = 0.0f;
            for (int j = 0; j < n; j++) {
                float2 t = twiddle[toff + m * n + j];
                dr += wd[j] * t.x;
                di += wd[j] * t.y;
                sr += ws[j] * t.x;
                si += ws[j] * t.y;
            }
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                vf cr, ci;
                spec_of(spectra, npix, pv, ys, h0 + m, c, &cr, &ci);
                vf er = (x[IKD(c)] * dr + ks[c] * sr - cr) * s;
                vf ei = (x[IKD(c)] * di + ks[c] * si - ci) * s;
                cost += er * er + ei * ei;
            }
        }
    }
    return cost;
}

SV_FN vf lm_cost(int mode, const vf *x, LM_ARGS, vf inv, vf pw)
{
    vf cost = IS_MODE(mode, MODE_FULL) ? cost_full(x, LM_PASS, inv) : cost_harmonic(mode, x, LM_PASS, inv);
    if (!IS_MODE(mode, MODE_DIFFUSE)) {
        vf e = prior_residual(x, pw, cfg);
        cost += pw > 0.0f ? e * e : (vf)0.0f;
    }
    return cost;
}

/* ---- normal equations (model_dual.h, exact derivatives) ------------------ */

/* The normal equations J^T J, J^T e have a block structure: kd_c and ks_c
 * meet only their own channel and the shared unknowns q.  The blocks are
 * accumulated in fixed places (which the compiler keeps in registers, where
 * index lists into A would go through memory) and go into A once. */
typedef struct {
    vf aqq[SV_NQ][SV_NQ], gq[SV_NQ];
    vf add[SV_NCH], ads[SV_NCH], ass[SV_NCH], gd[SV_NCH], gs[SV_NCH];
    vf adq[SV_NCH][SV_NQ], asq[SV_NCH][SV_NQ];
} normal_acc;

SV_FN void acc_zero(normal_acc *n)
{
    SV_UNROLL for (int a = 0; a < SV_NQ; a++) {
        n->gq[a] = 0.0f;
        SV_UNROLL for (int b = 0; b < SV_NQ; b++)
            n->aqq[a][b] = 0.0f;
    }
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        n->add[c] = n->ads[c] = n->ass[c] = n->gd[c] = n->gs[c] = 0.0f;
        SV_UNROLL for (int a = 0; a < SV_NQ; a++)
            n->adq[c][a] = n->asq[c][a] = 0.0f;
    }
}

/* One residual e of channel c, with its derivatives by kd_c, log ks_c, q. */
SV_FN void acc_row(normal_acc *n, int c, vf e, vf jd, vf js, const vf *jq)
{
    n->gd[c] += jd * e;
    n->gs[c] += js * e;
    n->add[c] += jd * jd;
    n->ads[c] += jd * js;
    n->ass[c] += js * js;
    SV_UNROLL for (int a = 0; a < SV_NQ; a++) {
        n->gq[a] += jq[a] * e;
        n->adq[c][a] += jd * jq[a];
        n->asq[c][a] += js * jq[a];
        SV_UNROLL for (int b = a; b < SV_NQ; b++)
            n->aqq[a][b] += jq[a] * jq[b];
    }
}

/* The blocks into A (upper triangle, row-major NP x NP) and g. */
SV_FN void acc_store(const normal_acc *n, vf *A, vf *g)
{
    for (int i = 0; i < NP * NP; i++)
        A[i] = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        g[IKD(c)] = n->gd[c];
        g[IKS(c)] = n->gs[c];
        A[IKD(c) * NP + IKD(c)] = n->add[c];
        A[IKD(c) * NP + IKS(c)] = n->ads[c];
        A[IKS(c) * NP + IKS(c)] = n->ass[c];
        SV_UNROLL for (int a = 0; a < SV_NQ; a++) {
            A[IKD(c) * NP + IQ(a)] = n->adq[c][a];
            A[IKS(c) * NP + IQ(a)] = n->asq[c][a];
        }
    }
    SV_UNROLL for (int a = 0; a < SV_NQ; a++) {
        g[IQ(a)] = n->gq[a];
        SV_UNROLL for (int b = a; b < SV_NQ; b++)
            A[IQ(a) * NP + IQ(b)] = n->aqq[a][b];
    }
}

/* Rows that share a channel-independent model.  A row of channel c is
 * e = kd_c wd + ks_c ws - y_c (a sample, or a harmonic's real or
 * imaginary part, in the residual's units), so its derivatives by q are
 * kd_c dwd + ks_c dws and those by kd_c, log ks_c are wd and ks_c ws:
 * every block of J^T J is a per-pixel combination of a few sums over the
 * row groups alone (wd^2, wd ws, dwd dwd^T, dwd dws^T, dws dws^T, ...),
 * which costs less than half of accumulating the channels' rows one by one
 * (the full fit 8% faster).  wd depends on the normal alone (MODEL.md:
 * kd n.i / pi), so dwd has two entries, by gx and gy. */
#define NQD 2
SV_FN int qd(int a) { return a == 0 ? SV_Q_GX : SV_Q_GY; }

typedef struct {
    vf dd, ds, ss;                      /* wd^2, wd ws, ws^2 */
    vf dD[NQD], sD[NQD], dS[SV_NQ], sS[SV_NQ]; /* wd dwd, ws dwd, wd dws, ws dws */
    vf DD[NQD][NQD], DS[NQD][SV_NQ], SS[SV_NQ][SV_NQ];
    vf eD[SV_NCH], eS[SV_NCH];          /* wd e_c, ws e_c */
    vf gD[NQD], gS[SV_NQ];              /* dwd sum_c kd_c e_c, dws sum_c ks_c e_c */
} row_sums;

SV_FN void sums_zero(row_sums *r)
{
    r->dd = r->ds = r->ss = 0.0f;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++) {
        r->dS[j] = r->sS[j] = r->gS[j] = 0.0f;
        SV_UNROLL for (int k = 0; k < SV_NQ; k++)
            r->SS[j][k] = 0.0f;
    }
    SV_UNROLL for (int a = 0; a < NQD; a++) {
        r->dD[a] = r->sD[a] = r->gD[a] = 0.0f;
        SV_UNROLL for (int b = 0; b < NQD; b++)
            r->DD[a][b] = 0.0f;
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            r->DS[a][j] = 0.0f;
    }
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        r->eD[c] = r->eS[c] = 0.0f;
}

/* One group of rows, one per channel: weights D, S with derivatives dD (by
 * gx, gy) and dS (by q), targets y[c]. */
SV_FN void sums_add(row_sums *r, vf D, const vf *dD, vf S, const vf *dS, const vf *x,
                    const vf *ks, const vf *y)
{
    vf ekd = 0.0f, eks = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        vf e = D * x[IKD(c)] + S * ks[c] - y[c];
        r->eD[c] += D * e;
        r->eS[c] += S * e;
        ekd += x[IKD(c)] * e;
        eks += ks[c] * e;
    }
    r->dd += D * D;
    r->ds += D * S;
    r->ss += S * S;
    SV_UNROLL for (int a = 0; a < NQD; a++) {
        r->dD[a] += D * dD[a];
        r->sD[a] += S * dD[a];
        r->gD[a] += dD[a] * ekd;
        SV_UNROLL for (int b = a; b < NQD; b++)
            r->DD[a][b] += dD[a] * dD[b];
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            r->DS[a][j] += dD[a] * dS[j];
    }
    SV_UNROLL for (int j = 0; j < SV_NQ; j++) {
        r->dS[j] += D * dS[j];
        r->sS[j] += S * dS[j];
        r->gS[j] += dS[j] * eks;
        SV_UNROLL for (int i = j; i < SV_NQ; i++)
            r->SS[j][i] += dS[j] * dS[i];
    }
}

/* The sums into the blocks, with the channels' kd, ks, every row scaled by
 * sc (sc2 = sc^2). */
SV_FN void sums_store(const row_sums *r, const vf *x, const vf *ks, vf sc2, normal_acc *n)
{
    vf wdd = 0.0f, wds = 0.0f, wss = 0.0f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        vf kd = x[IKD(c)], s = ks[c];
        wdd += kd * kd;
        wds += kd * s;
        wss += s * s;
        n->gd[c] += r->eD[c] * sc2;
        n->gs[c] += s * r->eS[c] * sc2;
        n->add[c] += r->dd * sc2;
        n->ads[c] += s * r->ds * sc2;
        n->ass[c] += s * s * r->ss * sc2;
        SV_UNROLL for (int j = 0; j < SV_NQ; j++) {
            vf dj = 0.0f, sj = 0.0f;   /* sum wd dwd_j, sum ws dwd_j */
            SV_UNROLL for (int a = 0; a < NQD; a++) {
                dj = qd(a) == j ? r->dD[a] : dj;
                sj = qd(a) == j ? r->sD[a] : sj;
            }
            n->adq[c][j] += (kd * dj + s * r->dS[j]) * sc2;
            n->asq[c][j] += s * (kd * sj + s * r->sS[j]) * sc2;
        }
    }
    SV_UNROLL for (int j = 0; j < SV_NQ; j++) {
        vf gdj = 0.0f;
        SV_UNROLL for (int a = 0; a < NQD; a++)
            gdj = qd(a) == j ? r->gD[a] : gdj;
        n->gq[j] += (gdj + r->gS[j]) * sc2;
        SV_UNROLL for (int i = j; i < SV_NQ; i++) {
            /* dwd dwd^T, and the cross terms dwd dws^T + dws dwd^T */
            vf dd = 0.0f, ds = 0.0f;
            SV_UNROLL for (int a = 0; a < NQD; a++) {
                SV_UNROLL for (int b = a; b < NQD; b++)
                    dd = ((qd(a) == j && qd(b) == i) || (qd(b) == j && qd(a) == i)) ? r->DD[a][b] : dd;
                ds += qd(a) == j ? r->DS[a][i] : (vf)0.0f;
                ds += qd(a) == i ? r->DS[a][j] : (vf)0.0f;
            }
            n->aqq[j][i] += (wdd * dd + wds * ds + wss * r->SS[j][i]) * sc2;
        }
    }
}

/* What both normal-equation builders start from: the sums at zero, the
 * channels' ks, and the pixel's dual numbers at x, seen from o (0: +z). */
SV_FN sv_dpix normal_start(const vf *x, row_sums *r, vf *ks, const sv_vec3 *o)
{
    sv_real q[SV_NQ];
    sums_zero(r);
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        q[j] = x[IQ(j)];
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        ks[c] = exp(x[IKS(c)]);
    if (o)
        return sv_dpix_make_view(SV_DIST, q, o->x, o->y, o->z);
    return sv_dpix_make(SV_DIST, q);
}

/* The full fit's normal equations: from the shared sums, but for a lane
 * with a masked channel at a light, which takes that light's rows one by
 * one (a masked row is zero). */
SV_FN void normal_full(const vf *x, LM_ARGS, vf inv, normal_acc *n)
{
    sv_real jq[SV_NQ];
    row_sums r;
    vf ks[SV_NCH];
    sv_vec3 ov;   /* a near camera: the lanes' own view */
    const sv_vec3 *o = 0;
    if (own_view(lp, cfg)) {
        ov = lane_view(lp, cfg);
        o = &ov;
    }
    sv_dpix px = normal_start(x, &r, ks, o);
    for (int k = 0; k < nimages; k++) {
        sv_dweights w;
        if (lp) {   /* near lights or camera: each lane's own directions */
            sv_vec3 i, h;
            vf hl = near_vectors(lights, lp, o, cfg, k, &i, &h);
            w = sv_dshade(SV_DIST, &px, i.x, i.y, i.z, hl);
        } else {
            float4 l = lights[k];
            w = sv_dshade(SV_DIST, &px, (vf)l.x, (vf)l.y, (vf)l.z, (vf)light_hl(lights, hv, k));
        }
        vi mk = SV_MASKBITS(k);
        vi own = (mk & ((1 << SV_NCH) - 1)) != 0;   /* a channel of this lane's sample is masked */
        vf D = w.wd.v, S = w.ws.v, dD[NQD], dS[SV_NQ], y[SV_NCH];
        SV_UNROLL for (int a = 0; a < NQD; a++)
            dD[a] = w.wd.d[qd(a)];
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            dS[j] = w.ws.d[j];
        SV_UNROLL for (int c = 0; c < SV_NCH; c++)
            y[c] = SV_SAMPLE(k, c);
        if (ANY(own)) {
            /* the lanes with a masked channel take this light's rows one by
             * one (a masked row is zero), and their part of the sums is
             * zero; the other lanes add nothing to the rows.  Adding a zero
             * leaves a sum as it was, bit for bit, so a lane's normal
             * equations never depend on its neighbours' masks (which lanes
             * share a vector changes from run to run) */
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                vf ok = own && ((mk >> c) & 1) == 0 ? inv : (vf)0.0f;
                vf e = (D * x[IKD(c)] + S * ks[c] - y[c]) * ok;
                SV_UNROLL for (int j = 0; j < SV_NQ; j++)
                    jq[j] = (x[IKD(c)] * w.wd.d[j] + ks[c] * dS[j]) * ok;
                acc_row(n, c, e, D * ok, S * ks[c] * ok, jq);
            }
            vf keep = own ? (vf)0.0f : (vf)1.0f;
            D *= keep;
            S *= keep;
            SV_UNROLL for (int a = 0; a < NQD; a++)
                dD[a] *= keep;
            SV_UNROLL for (int j = 0; j < SV_NQ; j++)
                dS[j] *= keep;
            SV_UNROLL for (int c = 0; c < SV_NCH; c++)
                y[c] *= keep;
        }
        sums_add(&r, D, dD, S, dS, x, ks, y);
    }
    sums_store(&r, x, ks, inv * inv, n);
}

/* The harmonic fits' normal equations: each harmonic's real and imaginary
 * parts are a group of rows (scaled by inv / N per ring, folded in). */
SV_FN void normal_harmonic(int mode, const vf *x, LM_ARGS, vf inv, normal_acc *acc)
{
    row_sums r;
    vf ks[SV_NCH];
    sv_dpix px = normal_start(x, &r, ks, 0);
    for (int r_ = 0; r_ < nrings; r_++) {
        int4 ring = rings[r_];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        /* the ring's model with its derivatives first (wd: value and by gx,
         * gy), then each harmonic's sums in registers */
        vf wd[SV_MAX_RING_N][1 + NQD];
        sv_dual ws[SV_MAX_RING_N];
        vf s = inv / (float)n;
        for (int j = 0; j < n; j++) {
            float4 l = lights[k0 + j];
            sv_dweights w = sv_dshade(SV_DIST, &px, (vf)l.x, (vf)l.y, (vf)l.z,
                                      (vf)light_hl(lights, hv, k0 + j));
            wd[j][0] = w.wd.v;
            SV_UNROLL for (int a = 0; a < NQD; a++)
                wd[j][1 + a] = w.wd.d[qd(a)];
            ws[j] = w.ws;
        }
        for (int m = first_m(mode); m <= last_m(mode, n); m += step_m(mode)) {
            vf hd[2][1 + NQD];
            sv_dual hs[2];
            SV_UNROLL for (int ri = 0; ri < 2; ri++) {
                hs[ri] = d_const((vf)0.0f);
                SV_UNROLL for (int a = 0; a <= NQD; a++)
                    hd[ri][a] = 0.0f;
            }
            for (int j = 0; j < n; j++) {
                float2 t = twiddle[toff + m * n + j];
                SV_UNROLL for (int a = 0; a <= NQD; a++) {
                    hd[0][a] += wd[j][a] * t.x;
                    hd[1][a] += wd[j][a] * t.y;
                }
                hs[0].v += ws[j].v * t.x;
                hs[1].v += ws[j].v * t.y;
                SV_UNROLL for (int q_ = 0; q_ < SV_NQ; q_++) {
                    hs[0].d[q_] += ws[j].d[q_] * t.x;
                    hs[1].d[q_] += ws[j].d[q_] * t.y;
                }
            }
            vf cr[SV_NCH], ci[SV_NCH];
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                spec_of(spectra, npix, pv, ys, h0 + m, c, &cr[c], &ci[c]);
                cr[c] *= s;
                ci[c] *= s;
            }
            SV_UNROLL for (int ri = 0; ri < 2; ri++) {
                vf dD[NQD], dS[SV_NQ];
                SV_UNROLL for (int a = 0; a < NQD; a++)
                    dD[a] = hd[ri][1 + a] * s;
                SV_UNROLL for (int j = 0; j < SV_NQ; j++)
                    dS[j] = hs[ri].d[j] * s;
                sums_add(&r, hd[ri][0] * s, dD, hs[ri].v * s, dS, x, ks, ri ? ci : cr);
            }
        }
    }
    sums_store(&r, x, ks, (vf)1.0f, acc);
}

SV_FN void lm_normal(int mode, const vf *x, LM_ARGS, vf inv, vf pw, vf *A, vf *g)
{
    normal_acc n;
    acc_zero(&n);
    if (IS_MODE(mode, MODE_FULL))
        normal_full(x, LM_PASS, inv, &n);
    else
        normal_harmonic(mode, x, LM_PASS, inv, &n);
    acc_store(&n, A, g);
    if (!IS_MODE(mode, MODE_DIFFUSE)) {
        vf w = pw > 0.0f ? pw : (vf)0.0f, e = prior_residual(x, w, cfg);
        int a = IQ(SV_Q_LAX), b = IQ(SV_Q_LAY);
        g[a] += 0.5f * w * e;
        g[b] += 0.5f * w * e;
        A[a * NP + a] += 0.25f * w * w;
        A[a * NP + b] += 0.25f * w * w;
        A[b * NP + b] += 0.25f * w * w;
    }
}

/* ---- linear algebra ------------------------------------------------------ */

/* In-place Cholesky of the symmetric matrix whose upper triangle is in M
 * (row-major NP x NP); the factor L goes to the lower triangle.  Returns
 * the lanes where M is not positive definite (their factor is garbage). */
SV_FN vi cholesky(vf *M)
{
    vi bad = (vi)0;
    SV_UNROLL for (int j = 0; j < NP; j++) {
        vf d = M[j * NP + j];
        for (int k = 0; k < j; k++)
            d -= M[j * NP + k] * M[j * NP + k];
        bad = bad | !(d > 0.0f);
        d = sqrt(d > 0.0f ? d : (vf)1.0f);
        M[j * NP + j] = d;
        vf id = 1.0f / d;   /* one division a column, not one an element */
        for (int i = j + 1; i < NP; i++) {
            vf s = M[j * NP + i];   /* upper triangle holds A[j][i] */
            for (int k = 0; k < j; k++)
                s -= M[i * NP + k] * M[j * NP + k];
            M[i * NP + j] = s * id;
        }
    }
    return bad;
}

SV_FN void cholesky_solve(const vf *L, vf *b)
{
    vf id[NP];
    SV_UNROLL for (int i = 0; i < NP; i++)
        id[i] = 1.0f / L[i * NP + i];
    SV_UNROLL for (int i = 0; i < NP; i++) {
        vf s = b[i];
        for (int k = 0; k < i; k++)
            s -= L[i * NP + k] * b[k];
        b[i] = s * id[i];
    }
    for (int i = NP - 1; i >= 0; i--) {
        vf s = b[i];
        for (int k = i + 1; k < NP; k++)
            s -= L[k * NP + i] * b[k];
        b[i] = s * id[i];
    }
}

/* Unknown i sits on a bound and the direction v points out of the box. */
SV_FN vi leaves(int i, const vf *x, const vf *v, __global const float *cfg)
{
    const float eps = 1e-5f;
    float lo, hi;
    if (bound_range(i, cfg, &lo, &hi))
        return (x[i] <= lo + eps && v[i] < 0.0f) || (x[i] >= hi - eps && v[i] > 0.0f);
    if (i == IQ(SV_Q_GX) || i == IQ(SV_Q_GY)) {
        vf gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)];
        float gmax = cfg[SV_S_TAN_THETA_MAX];
        /* on the cone of theta_max, with v pointing outwards */
        return gx * gx + gy * gy >= gmax * gmax * (1.0f - 1e-4f) &&
               v[IQ(SV_Q_GX)] * gx + v[IQ(SV_Q_GY)] * gy > 0.0f;
    }
    return (vi)0;
}

/* Solves (A + lambda diag(A)) d = -g on the unknowns act, in Jacobi-scaled
 * form (unit diagonal) so that float Cholesky copes with unknowns of very
 * different scales; d is 0 on the others.  Returns the lanes where it
 * failed. */
SV_FN vi solve_damped(const vi *act, const vf *A, const vf *g, vf lambda, vf *d)
{
    vf M[NP * NP], sc[NP];
    vf trace = 0.0f;
    SV_UNROLL for (int i = 0; i < NP; i++)
        trace += act[i] ? A[i * NP + i] : (vf)0.0f;
    trace = fmax(trace / (float)NP, (vf)1e-30f);
    SV_UNROLL for (int i = 0; i < NP; i++)
        sc[i] = act[i] ? 1.0f / sqrt(A[i * NP + i] + 1e-6f * trace) : (vf)0.0f;
    SV_UNROLL for (int i = 0; i < NP; i++) {
        SV_UNROLL for (int j = i; j < NP; j++)
            M[i * NP + j] = act[i] && act[j] ? A[i * NP + j] * sc[i] * sc[j] : (vf)(i == j ? 1.0f : 0.0f);
        /* diag(A) is 1 after scaling (near enough) */
        M[i * NP + i] += act[i] ? lambda : (vf)0.0f;
        d[i] = -g[i] * sc[i];
    }
    vi bad = cholesky(M);
    cholesky_solve(M, d);
    SV_UNROLL for (int i = 0; i < NP; i++)
        d[i] *= sc[i];
    return bad;
}

/* The damped step on the mode's unknowns.  An unknown on a bound whose
 * descent direction (-g) points out of the box stays where it is for this
 * step (a projected step would only stall there), unless the quadratic
 * model at the step then falls by moving it inwards (the sign of its
 * Lagrange multiplier): it is let go and the step solved again.  At
 * ks = fit.ks_max a lobe seen by its tails wants a larger ks, and at kd = 0
 * a lobe wants less diffuse, yet ks, kd and the roughness moving together,
 * along the one-ring ridge, lower the cost; held, the fit stayed in that
 * corner (docs/fit.md, "The Levenberg-Marquardt solver"). */
SV_FN vi damped_step(int mode, const vf *x, const vf *A, const vf *g, vf lambda,
                     __global const float *cfg, vf *d)
{
    vi act[NP], held[NP], free_[NP], any_let = (vi)0;
    vf v[NP];
    SV_UNROLL for (int i = 0; i < NP; i++)
        v[i] = -g[i];
    SV_UNROLL for (int i = 0; i < NP; i++) {
        act[i] = is_active(mode, i) ? (vi)-1 : (vi)0;
        held[i] = act[i] && leaves(i, x, v, cfg);
        free_[i] = act[i] && !held[i];
    }
    vi bad = solve_damped(free_, A, g, lambda, d);
    /* -(the model's gradient at the step) on the held unknowns (the rows
     * where no lane holds one are skipped: most steps hold none) */
    SV_UNROLL for (int i = 0; i < NP; i++) {
        vf m = g[i];
        if (ANY(held[i]))
            SV_UNROLL for (int j = 0; j < NP; j++)
                m += (i <= j ? A[i * NP + j] : A[j * NP + i]) * d[j];
        v[i] = -m;
    }
    SV_UNROLL for (int i = 0; i < NP; i++) {
        vi let = held[i] && !leaves(i, x, v, cfg);
        free_[i] = free_[i] || let;
        any_let = any_let | let;
    }
    if (ANY(any_let))
        bad = solve_damped(free_, A, g, lambda, d);
    return bad;
}

/* Standard errors from the data alone (no prior), from A = J^T J at the
 * fit: Cov = s^2 A^-1 with s^2 = cost / (rows - unknowns); var[] gets the
 * diagonal, *cov_gxy the slopes' covariance, *cov_lxy the log roughnesses'.
 * N[] (NP x NP, lower triangle) and sc[] get A^-1's factors, A^-1 =
 * S N^T N S with S = diag(sc), and *s2_out gets s^2, for the variance of
 * any linear function of the unknowns (relight_sigma).  Returns the lanes
 * where A is singular. */
SV_FN vi covariance(const vf *A, vf data_cost, vf rows, vf *var, vf *cov_gxy, vf *cov_lxy,
                    vf *N, vf *sc, vf *s2_out)
{
    vf M[NP * NP];
    vi singular = (vi)0;
    vf s2 = data_cost / fmax(rows - (float)NP, (vf)1.0f);
    *s2_out = s2;
    /* A^-1 in Jacobi-scaled form: unit diagonal keeps float Cholesky
     * meaningful when unknowns differ by orders of magnitude */
    SV_UNROLL for (int i = 0; i < NP; i++) {
        sc[i] = A[i * NP + i] > 0.0f ? 1.0f / sqrt(A[i * NP + i]) : (vf)0.0f;
        singular = singular | (sc[i] == 0.0f);
    }
    SV_UNROLL for (int i = 0; i < NP; i++)
        SV_UNROLL for (int j = i; j < NP; j++)
            M[i * NP + j] = i == j ? (vf)(1.0f + 1e-7f) : A[i * NP + j] * sc[i] * sc[j];
    singular = singular | cholesky(M);
    /* A^-1 = L^-T L^-1 with L^-1 from the factor (lower triangle of M,
     * rows below the diagonal; N below is L^-1, upper part unused): one
     * triangular inverse instead of NP solves */
    for (int i = 0; i < NP; i++) {
        N[i * NP + i] = 1.0f / M[i * NP + i];
        for (int j = 0; j < i; j++) {
            vf t = 0.0f;
            for (int k = j; k < i; k++)
                t += M[i * NP + k] * N[k * NP + j];
            N[i * NP + j] = -t * N[i * NP + i];
        }
    }
    for (int i = 0; i < NP; i++) {
        vf d = 0.0f;
        for (int k = i; k < NP; k++)
            d += N[k * NP + i] * N[k * NP + i];
        var[i] = fmax(d, (vf)0.0f) * sc[i] * sc[i] * s2;
    }
    {
        int a = IQ(SV_Q_GX), b = IQ(SV_Q_GY), u = IQ(SV_Q_LAX), v = IQ(SV_Q_LAY);
        vf cg = 0.0f, cl = 0.0f;
        for (int k = b; k < NP; k++)
            cg += N[k * NP + a] * N[k * NP + b];
        for (int k = v; k < NP; k++)
            cl += N[k * NP + u] * N[k * NP + v];
        *cov_gxy = cg * sc[a] * sc[b] * s2;
        *cov_lxy = cl * sc[u] * sc[v] * s2;
    }
    return singular;
}

/* kd and ks of every channel that fit the data best for the geometry and
 * lobe in x (linfit.h), written into the lanes m of x; returns the
 * relative cost. */
SV_FN vf linear_fit(vf *x, vi m, LM_ARGS, vf inv)
{
    vf kd[SV_NCH], ks[SV_NCH];
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    vf cost = sv_linear_kdks(SV_PIXEL_PASS, lights, nimages, f, exp(x[IQ(SV_Q_LAX)]),
                             exp(x[IQ(SV_Q_LAY)]), x_p(x), kd, ks);
    SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
        x[IKD(c)] = m ? kd[c] : x[IKD(c)];
        x[IKS(c)] = m ? log(fmax(ks[c], (vf)exp(LKS_MIN))) : x[IKS(c)];
    }
    return cost * inv * inv;
}

/* ---- the lanes ------------------------------------------------------------ */

/* The spectra's harmonics over all rings (m = 0 .. n/2 of each). */
SV_FN int harmonics(__global const int4 *rings, int nrings)
{
    return rings[nrings - 1].w + rings[nrings - 1].x / 2 + 1;
}

/* Whether the lanes keep their pixel's data in mode (see YCAP): the full
 * fit its samples, the staged fits their spectra, where they fit. */
SV_FN int lanes_keep_data(int mode, int nimages, __global const int4 *rings, int nrings)
{
    return SV_LANES > 1 &&
           (IS_MODE(mode, MODE_FULL) ? nimages <= YCAP : harmonics(rings, nrings) <= YCAP / 2);
}

/* The starts of the full fit, in the order they are tried (docs/fit.md,
 * "Starts"); each is one LM run from the lane's xs. */
#define S_PRIMARY 0                 /* the staged values, in place */
#define S_PREV 1                    /* a later loop: the previous loop's fit (trial) */
#define S_TURN 2                    /* doubtful: phi_a + 90 degrees */
#define S_EST 3                     /*           the raw Fourier estimate */
#define S_TILT 4                    /* still doubtful: 3 lobes x 9 normals */
#define S_PEXP (S_TILT + 27)        /* still doubtful, exppow: p = 0.5, 1, 2 */
#define GRID_KEEP 3                 /* the grid's best points */
#define GRID_SPREAD 2               /* and the best of two more normals (grid_search) */
#define GRID_STARTS (GRID_KEEP + GRID_SPREAD)
#define S_BROAD (S_PEXP + 3)        /* still doubtful: the best lobe broadened to alpha_x = 1 */
#define S_GRID (S_BROAD + 1)        /* still doubtful: the grid's points */
#define S_RIDGE (S_GRID + GRID_STARTS)  /* one ring: 4x rougher, 4x sharper (trial) */
#define S_RULE (S_RIDGE + 2)        /* the one-ring rule, in place */
#define S_RULE_AT (S_RULE + 1)      /* the rule again, from its own roughness on the ridge (trial) */
#define S_END (S_RULE_AT + 1)

/* What a lane is doing.  One round of the loop in lm_lanes: the normal
 * equations for NORMAL_RUN and NORMAL_FIN lanes; the end of NORMAL_FIN
 * lanes' pixels (errors, flags, outputs) and a new pixel for them; one LM
 * step for RUN lanes; the linear kd, ks of REFIT lanes; then one cost for
 * the RUN lanes' trial points and the COST lanes' starts. */
#define P_IDLE 0        /* the queue is empty */
#define P_REFIT 1       /* a start whose kd, ks are fitted first, then COST */
#define P_COST 2        /* the cost at xs, then NORMAL_RUN (or NORMAL_FIN) */
#define P_NORMAL_RUN 3  /* J^T J at xs, then RUN */
#define P_RUN 4         /* LM steps until the run ends */
#define P_NORMAL_FIN 5  /* J^T J at the best x for the standard errors */
#define P_STRUCT 6      /* the primary run's residual measured (residual_structure), then
                           the next start */

/* Every member is saved between launches: a new one goes into
 * LANE_ARRAYS or LANE_SCALARS (lanes_save) as well. */
typedef struct {
    /* vectors, lane = pixel */
    vf x[NP];                       /* best so far (full fit) */
    vf x0[NP];                      /* the staged values */
    vf xs[NP];                      /* the run's point */
    vf xb[NP];                      /* exppow's starts: the best lobe they share */
    vf gq[GRID_STARTS][SV_NQ];      /* the grid's points (grid_search) */
    vf A[NP * NP], g[NP];           /* normal equations at xs */
    vf cost, best, lambda, nu, pw, inv, rows;
    vf stop;                        /* an accepted step gaining less ends the run */
    vf sres;                        /* the best x's residual_structure (P_STRUCT); 2 until
                                       measured */
    vi pv;                          /* the lanes' pixels */
    vf pos[2];                      /* their centres from the rig's axis (lane_position) */
    /* per lane */
    int phase[SV_LANES], fin[SV_LANES];
    int next, end;                  /* the work-item's pixels taken from the queue, not yet handed out */
    int s[SV_LANES], plan[SV_LANES], trial[SV_LANES], in_place[SV_LANES];
    int it[SV_LANES], max_it[SV_LANES], run_conv[SV_LANES], conv[SV_LANES];
    float gx[SV_LANES], gy[SV_LANES];   /* the spectral fit's normal, kept */
    int gdup[SV_LANES];             /* bit k: gq[GRID_KEEP + k] is among the GRID_KEEP best (skipped) */
#if SV_LANES > 1
    vf ys[YCAP * SV_NCH];           /* the lanes' samples or spectra (see YCAP) */
    vi ym[YCAP];
#endif
} lane_set;

/* Lane l's pixel p of the tile: its centre from the rig's axis
 * (light_centre, by default the images' centre), in pixels, +y up (docs/model.md, "A near light"); at = (the first column
 * and the width of the tile's rows, its first pixel's row, and that
 * pixel's place in its row: fitdev.h sv_band_at). */
SV_FN void lane_position(lane_set *L, int l, int p, int4 at, __global const float *cfg)
{
    int q = at.w + p;
    LF(L->pos[0], l) = (float)(at.x + q % at.z) + 0.5f - cfg[SV_S_CENTRE_X];
    LF(L->pos[1], l) = cfg[SV_S_CENTRE_Y] - ((float)(at.y + q / at.z) + 0.5f);
}

/* A new LM run of lane l from its xs. */
SV_FN void begin_run(lane_set *L, int l, int max_it, float pw, int refit, float stop)
{
    LF(L->stop, l) = stop;
    LF(L->lambda, l) = 1e-3f;
    LF(L->nu, l) = 2.0f;
    LF(L->pw, l) = pw;
    L->it[l] = 0;
    L->max_it[l] = max_it;
    L->fin[l] = 0;
    L->phase[l] = refit ? P_REFIT : P_COST;
}

/* The last resort of a doubtful pixel (lane l): the best points of a
 * coarse grid over the lobe's axis (every 15 degrees), both roughnesses
 * (0.05 to 1) and the normal (upright, and tilted by a third and two
 * thirds of theta_max in eight directions), kd and ks fitted linearly at
 * each.  A few thousand cheap evaluations, paid only where every other
 * start ended with a residual above the retry level, SV_LANES points at a
 * time.  Leaves in the lane's gq[k] the q of the GRID_KEEP best points,
 * best first, then the best points of the GRID_SPREAD normals next after
 * the best one's (the best point of each normal, ranked): the best points
 * are often neighbours in one wrong basin, while the right one's best
 * point is on another normal (on a noise-free Beckmann capture, 5 of the 7
 * pixels whose residual stayed above 0.02 reach the truth only from
 * there).  Bit k of gdup says gq[GRID_KEEP + k] is also one of the best,
 * so it is not started twice.  (The linear kd, ks are refitted when a
 * start is made from a point.) */
/* Point cand (cost cm, normal nd) into the ranking of n points (costs c,
 * normals nds, points q; lowest cost first), at most at position last:
 * the points from its place to last move down one, last's is dropped.
 * With last = n - 1 a plain ranking; with last the position of the point
 * of the candidate's own normal, a ranking of one point per normal. */
SV_FN void rank_point(float *c, int *nds, float (*q)[SV_NQ], int last, float cm, int nd, const float *cand)
{
    int k = last + 1;
    while (k > 0 && cm < c[k - 1])
        k--;
    for (int r = last; r > k; r--) {
        c[r] = c[r - 1];
        nds[r] = nds[r - 1];
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            q[r][j] = q[r - 1][j];
    }
    if (k <= last) {
        c[k] = cm;
        nds[k] = nd;
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            q[k][j] = cand[j];
    }
}

SV_FN void grid_search(lane_set *L, int l, LM_KARGS)
{
    const float al[6] = {0.05f, 0.1f, 0.2f, 0.4f, 0.7f, 1.0f};
    /* the grid's values, with the logs, sines and cosines once, not once a
     * point: a doubtful pixel prices 3162 points */
    float ga[6], lga[6], ca[12], sa[12], gxs[17], gys[17];
    float cand[SV_LANES][SV_NQ];
    int cnd[SV_LANES];   /* the candidates' normals */
    /* the best points (cost, normal, q), and the best point of each of
     * the 1 + GRID_SPREAD best normals */
    float gc[GRID_KEEP], gq[GRID_KEEP][SV_NQ], vc[1 + GRID_SPREAD], vq[1 + GRID_SPREAD][SV_NQ];
    int gnd[GRID_KEEP], vnd[1 + GRID_SPREAD];
    float gmax = cfg[SV_S_TAN_THETA_MAX];
    int n = 0;
    vi pv = (vi)LI(L->pv, l);
    vf inv = (vf)LF(L->inv, l);
    for (int i = 0; i < 6; i++) {
        ga[i] = fmax(al[i], cfg[SV_S_ALPHA_MIN]);
        lga[i] = log(ga[i]);
    }
    for (int a = 0; a < 12; a++) {
        ca[a] = cos((float)a * SV_PI / 12.0f);
        sa[a] = sin((float)a * SV_PI / 12.0f);
    }
    for (int nd = 0; nd < 17; nd++) {
        float g = nd == 0 ? 0.0f : (nd <= 8 ? gmax / 3.0f : 2.0f * gmax / 3.0f);
        float az = 0.25f * SV_PI * (float)(nd % 8);
        gxs[nd] = g * cos(az);
        gys[nd] = g * sin(az);
    }
    /* the lane's samples in every lane (the points share its pixel) */
#if SV_LANES > 1
    vf yb[YCAP * SV_NCH];
    vi mb[YCAP];
    const vf *ys = nimages <= YCAP ? yb : 0;
    const vi *ym = nimages <= YCAP ? mb : 0;
    if (ys) {
        for (int k = 0; k < nimages; k++) {
            mb[k] = (vi)LI(L->ym[k], l);
            SV_UNROLL for (int c = 0; c < SV_NCH; c++)
                yb[k * SV_NCH + c] = (vf)LF(L->ys[k * SV_NCH + c], l);
        }
    }
#else
    const vf *ys = 0;
    const vi *ym = 0;
#endif
    SV_UNROLL for (int k = 0; k < GRID_KEEP; k++) {
        gc[k] = INFINITY;
        gnd[k] = -1;
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            gq[k][j] = LF(L->x[IQ(j)], l);
    }
    SV_UNROLL for (int k = 0; k <= GRID_SPREAD; k++) {
        vc[k] = INFINITY;
        vnd[k] = -2 - k;
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            vq[k][j] = LF(L->x[IQ(j)], l);
    }
    vf vca, vsa, vgx, vgy, vax, vay;
    for (int nd = 0; nd < 17; nd++) {
        for (int a = 0; a < 12; a++) {
            for (int ix = 0; ix < 6; ix++) {
                for (int iy = 0; iy <= ix; iy++) {
                    /* a round lobe is the same at every phi_a: once */
                    if (iy == ix && a > 0)
                        continue;
                    /* the next point into lane n; a full set (or the last) is priced */
                    cand[n][SV_Q_LAX] = lga[ix];
                    cand[n][SV_Q_LAY] = lga[iy];
                    cand[n][SV_Q_PHIA] = (float)a * SV_PI / 12.0f;
                    cand[n][SV_Q_GX] = gxs[nd];
                    cand[n][SV_Q_GY] = gys[nd];
                    cnd[n] = nd;
#if SV_NQ > 5
                    cand[n][SV_Q_LP] = 0.0f;   /* the grid at p = 1: the fit's p may sit in a wrong basin */
#endif
                    LF(vca, n) = ca[a];
                    LF(vsa, n) = sa[a];
                    LF(vgx, n) = gxs[nd];
                    LF(vgy, n) = gys[nd];
                    LF(vax, n) = ga[ix];
                    LF(vay, n) = ga[iy];
                    n++;
                    if (n < SV_LANES && !(nd == 16 && a == 11 && ix == 5 && iy == 4))
                        continue;
                    for (int m = n; m < SV_LANES; m++) {   /* a short last set repeats its first */
                        LF(vca, m) = LF(vca, 0);
                        LF(vsa, m) = LF(vsa, 0);
                        LF(vgx, m) = LF(vgx, 0);
                        LF(vgy, m) = LF(vgy, 0);
                        LF(vax, m) = LF(vax, 0);
                        LF(vay, m) = LF(vay, 0);
                    }
                    vf kd[SV_NCH], ks[SV_NCH];
                    vf c = sv_linear_kdks(SV_PIXEL_PASS, lights, nimages,
                                          sv_make_frame_slopes_cs(vca, vsa, vgx, vgy), vax, vay,
                                          (vf)1.0f, kd, ks) * inv * inv;
                    for (int m = 0; m < n; m++) {
                        float cm = LF(c, m);
                        rank_point(gc, gnd, gq, GRID_KEEP - 1, cm, cnd[m], cand[m]);
                        /* one point per normal: the candidate may only
                         * displace its own normal's point, or the last */
                        int last = GRID_SPREAD;
                        for (int r = 0; r <= GRID_SPREAD; r++)
                            last = vnd[r] == cnd[m] ? min(last, r) : last;
                        rank_point(vc, vnd, vq, last, cm, cnd[m], cand[m]);
                    }
                    n = 0;
                }
            }
        }
    }
    /* vq[0] is gq[0]; the next normals' best points follow the best
     * points, unless they are among them */
    SV_UNROLL for (int k = 0; k < GRID_KEEP; k++)
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            LF(L->gq[k][j], l) = gq[k][j];
    L->gdup[l] = 0;
    SV_UNROLL for (int k = 1; k <= GRID_SPREAD; k++) {
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            LF(L->gq[GRID_KEEP + k - 1][j], l) = vq[k][j];
        int dup = 0;
        for (int r = 0; r < GRID_KEEP; r++)
            dup |= gnd[r] == vnd[k] && gc[r] == vc[k];
        L->gdup[l] |= dup << (k - 1);
    }
}

/* Lane l's lobe moved along the one-ring ridge to the rule's mean
 * roughness sqrt(alpha_x alpha_y) = g, keeping what one ring determines
 * of it at the ring's half-vector elevation (MODEL.md, "What one ring can
 * and cannot tell"): with u = 1/alpha_x^2, v = 1/alpha_y^2 and
 * t = tan(theta_i / 2), A = t^2 (u + v) / 2 and B = t^2 (v - u) / 2, ggx
 * keeps r = B / (1 + A), beckmann and exppow keep B; with u v = 1/g^4 each
 * is a quadratic in u.  kd and ks are refitted linearly after. */
SV_FN void ridge_point(vf *x, int l, float la, __global const float4 *lights, int n)
{
    float u0 = exp(-2.0f * (float)LF(x[IQ(SV_Q_LAX)], l)), v0 = exp(-2.0f * (float)LF(x[IQ(SV_Q_LAY)], l));
    float g4 = exp(4.0f * la), u;
#if SV_DIST == SV_DIST_GGX
    /* the ring's mean cos theta_i: its one elevation, or its lights'
     * (rings[].elevations) */
    float cz = 0.0f;
    for (int j = 0; j < n; j++)
        cz += lights[j].z;
    cz = clamp(cz / (float)n, 1e-3f, 1.0f);
    float t2 = (1.0f - cz) / (1.0f + cz);   /* tan^2(theta_i / 2) */
    float r = 0.5f * t2 * (v0 - u0) / (1.0f + 0.5f * t2 * (u0 + v0));
    u = (-r / t2 + sqrt(r * r / (t2 * t2) + (1.0f - r * r) / g4)) / (1.0f + r);
#else
    float c = v0 - u0;
    u = 0.5f * (-c + sqrt(c * c + 4.0f / g4));
#endif
    u = fmax(u, 1e-30f);
    LF(x[IQ(SV_Q_LAX)], l) = -0.5f * log(u);
    LF(x[IQ(SV_Q_LAY)], l) = -0.5f * log(1.0f / (g4 * u));
}

/* Whether lane l's best lobe may sit in one ring's round trap: a rounder,
 * more upright lobe than the truth's broad, stretched, tilted one (at the
 * alpha_x bound) gives one ring nearly the same signal, with a residual
 * within the noise, so no doubt test sees it.  Its best lobe is then less
 * than twice as long as wide; the broad start is tried there on every such
 * pixel of the first loop (with the extra starts: fit.second_start), a
 * few iterations first (docs/fit.md, "Starts"). */
SV_FN int round_trap(lane_set *L, int l, __global const float *cfg)
{
    return cfg[SV_S_ONE_RING] > 0.0f &&
           LF(L->x[IQ(SV_Q_LAX)], l) - LF(L->x[IQ(SV_Q_LAY)], l) < ROUND_TRAP_LOG_ANISO;
}

/* The first start from s on that applies to lane l's pixel, set up in its
 * xs; returns its number, or S_END.  x is the best so far (of cost best),
 * x0 the staged values; the "doubtful" tests are made once, where a block
 * of starts begins.  *trial > 0: the start gets that many iterations first
 * and goes on only when below the best cost by then.  *in_place: the
 * result replaces x whatever its cost.  *pws: the prior's weight for this
 * run.  *refit: kd and ks are fitted linearly before the run.  Written as
 * straight-line tests, with no break, continue or early return (once
 * thought to be why rusticl lost work-items; the cause was llvmpipe's loop
 * limit, docs/fit.md "Loop limits"). */
SV_FN int plan_start(lane_set *L, int l, int s, int option, __global const float *estimate,
                     int *trial, int *in_place, float *pws, int *refit, LM_KARGS)
{
    int p = LI(L->pv, l);
    /* the data's relative RMS residual at the best x (every start but the
     * rule's, which comes last, runs on the data alone) */
    sf rms = sqrt(LF(L->best, l) / fmax(LF(L->rows, l), (sf)1.0f));
    *trial = 0;
    *in_place = 0;
    *refit = 0;
    *pws = 0.0f;   /* the starts compete on the data alone */

    /* which start applies: a doubtful pixel's extra starts go on while its
     * residual stays above the retry level, and end at the first start that
     * brings it below (of the iterations the blocks took when they ran to
     * their end, 73% came after that point) */
    int more_starts = option & SV_FULL_MORE_STARTS, later = option & SV_FULL_LATER_LOOP;
    int doubtful = more_starts && (rms > cfg[SV_S_RETRY] || (structure_applies(rms, cfg) &&
                                                             LF(L->sres, l) > cfg[SV_S_RETRY_CORR]));
    if (s == S_PREV && !later)
        s = S_TURN;
    if (s > S_PREV && s < S_RIDGE && !doubtful)
        s = s <= S_BROAD && more_starts && round_trap(L, l, cfg) ? S_BROAD : S_RIDGE;
    /* a next normal's grid point that is one of the best was started */
    SV_UNROLL for (int k = 0; k < GRID_SPREAD; k++)
        s += s == S_GRID + GRID_KEEP + k && ((L->gdup[l] >> k) & 1);
#if SV_NQ == 5
    if (s >= S_PEXP && s < S_BROAD)   /* exppow's p starts */
        s = S_BROAD;
#endif
    /* the ridge starts look for the data's own minimum along the one-ring
     * ridge.  Where the rule follows and the pixel's residual is noise (at
     * least 0.3 retry_residual, which is 2-3 times the noise, and at least
     * 0.3%, above what 16-bit codes explain), the rule places the fit on
     * the ridge and where they start does not change the maps
     * (tests/test_fit_one_ring.sh: the same figures to their last digits;
     * the full fit takes 15% fewer iterations); noise-free pixels keep them
     * (without them, 0.4% more of the noise-free GGX capture's normals were off by
     * more than 0.1 degree) */
    int rule_decides = cfg[SV_S_PRIOR_W] > 0.0f && rms >= fmax(0.3f * cfg[SV_S_RETRY], 0.003f);
    if (s >= S_RIDGE && s < S_RULE && (cfg[SV_S_ONE_RING] == 0.0f || !more_starts || rule_decides))
        s = S_RULE;
    /* the rule's weight: the configured strength times the pixel's
     * relative RMS residual at the data-only fit, so that the prior counts
     * as much as one residual of the noise's size per factor e of mean
     * roughness, and vanishes on noise-free data (where it would only bias) */
    float pw = s == S_RULE && cfg[SV_S_PRIOR_W] > 0.0f ? cfg[SV_S_PRIOR_W] * rms : 0.0f;
    if (s == S_RULE && pw <= 0.0f)
        s = S_END;
    /* the rule's run crawls along the ridge from where the data-only runs
     * stopped, and on a flat ridge (an untilted normal) it stopped short of
     * the rule's minimum on half the demo's pixels: a start at the rule's
     * own roughness on the ridge competes, on the same cost (data and the
     * prior of the rule's run), where the run ended more than 10% from it
     * over a normal tilted by less than 2 degrees */
    if (s == S_RULE_AT) {
        sf off = fabs(0.5f * (LF(L->x[IQ(SV_Q_LAX)], l) + LF(L->x[IQ(SV_Q_LAY)], l)) - cfg[SV_S_PRIOR_LA]);
        sf gx = LF(L->x[IQ(SV_Q_GX)], l), gy = LF(L->x[IQ(SV_Q_GY)], l);
        if (!(off > 0.1f && gx * gx + gy * gy < RULE_AT_TILT2))
            s = S_END;
    }

    if (s == S_PRIMARY || s == S_RULE) {
        copy_lane(L->xs, L->x, l);
        *pws = pw;
        *in_place = 1;
    } else if (s == S_PREV) {
        /* the staged fits of this loop start from the previous loop's fit
         * and can lead the primary run into a worse basin than that fit's:
         * it competes too (a few iterations, on to the end only where
         * below the primary's cost), so a loop never makes a pixel worse */
        load_lane(estimate, npix, p, L->xs, l);
        *trial = PREV_ITER;
    } else if (s == S_TURN) {
        copy_lane(L->xs, L->x0, l);
        LF(L->xs[IQ(SV_Q_PHIA)], l) += 0.5f * SV_PI;
    } else if (s == S_EST) {
        load_lane(estimate, npix, p, L->xs, l);
    } else if (s < S_PEXP) {
        /* tilted normals, with the best lobe so far and with the
         * estimate's (a wrong normal can bend the lobe out of shape) */
        int lobe = (s - S_TILT) / 9, dir = (s - S_TILT) % 9;
        float gl = tan((lobe == 2 ? 0.8f : 0.5f) * cfg[SV_S_THETA_MAX]);
        if (lobe)
            load_lane(estimate, npix, p, L->xs, l);
        else
            copy_lane(L->xs, L->x, l);
        LF(L->xs[IQ(SV_Q_GX)], l) = dir < 8 ? gl * cos(0.25f * SV_PI * (float)dir) : 0.0f;
        LF(L->xs[IQ(SV_Q_GY)], l) = dir < 8 ? gl * sin(0.25f * SV_PI * (float)dir) : 0.0f;
    } else if (s < S_BROAD) {
#if SV_NQ > 5
        /* exppow: the shape exponent can take a start to a basin of its
         * own; the best lobe so far with p = 0.5, 1 and 2 */
        if (s == S_PEXP)
            copy_lane(L->xb, L->x, l);
        copy_lane(L->xs, L->xb, l);
        LF(L->xs[IQ(SV_Q_LP)], l) = log(s == S_PEXP ? 0.5f : (s == S_PEXP + 1 ? 1.0f : 2.0f));
        *refit = 1;
#endif
    } else if (s == S_BROAD) {
        /* a broad lobe at the alpha_x bound (where the population's
         * roughest lobes lie) is missed from sharper starts, which settle
         * on a rounder lobe with a slightly wrong normal (exppow: a larger
         * p); from the best lobe so far with alpha_x = 1, alpha_y 1.5
         * times broader, p = 1, LM reaches it (docs/fit.md, "Starts") */
        copy_lane(L->xs, L->x, l);
        LF(L->xs[IQ(SV_Q_LAX)], l) = 0.0f;
        LF(L->xs[IQ(SV_Q_LAY)], l) += log(1.5f);
#if SV_NQ > 5
        LF(L->xs[IQ(SV_Q_LP)], l) = 0.0f;
#endif
        project(L->xs, lane_only(l), cfg);
        *refit = 1;
        *trial = doubtful ? 0 : ROUND_TRAP_ITER;
    } else if (s < S_RIDGE) {
        if (s == S_GRID)
            grid_search(L, l, LM_KPASS);
        copy_lane(L->xs, L->x, l);
        SV_UNROLL for (int j = 0; j < SV_NQ; j++)
            LF(L->xs[IQ(j)], l) = LF(L->gq[s - S_GRID][j], l);
        *refit = 1;
    } else if (s < S_RULE || s == S_RULE_AT) {
        /* One ring leaves a ridge along which the cost is nearly flat and
         * LM crawls: also start from the lobe four times rougher and four
         * times sharper, with kd and ks refitted linearly there (which puts
         * the start on the ridge, so LM has less to crawl), and keep the
         * lowest cost: the data's own minimum on the ridge is found rather
         * than the end the Fourier start happened to pick.  A start that
         * cannot win is dropped early.  S_RULE_AT: the point of the rule's
         * own roughness on the ridge, on the rule's run's cost (its
         * weight), so that the costs compare. */
        float la = 0.5f * (float)(LF(L->x[IQ(SV_Q_LAX)], l) + LF(L->x[IQ(SV_Q_LAY)], l));
        la = s == S_RULE_AT ? cfg[SV_S_PRIOR_LA] : la + (s == S_RIDGE ? -1.0f : 1.0f) * log(4.0f);
        copy_lane(L->xs, L->x, l);
        ridge_point(L->xs, l, la, lights, rings[0].x);
        project(L->xs, lane_only(l), cfg);
        *pws = s == S_RULE_AT ? LF(L->pw, l) : 0.0f;
        *refit = 1;
        *trial = s == S_RULE_AT ? RULE_AT_ITER : RIDGE_ITER;
    }
    return s;
}

/* Where an accepted step that gains less than the returned fraction of the
 * cost ends start s's run.  The rule's run, and every run where no rule
 * follows, go on to the minimum (a tenth of fit.tolerance).  Where the
 * one-ring rule follows, the data-only runs before it only pick the basin
 * and the best start, and give the residual that sets the rule's weight:
 * they stop at fit.staged_tolerance, as the staged fits do, rather than
 * crawl along the ridge, and the rule's run, which starts from the best
 * of them, finishes the fit.  A fifth fewer iterations of the full fit on
 * one ring; the accuracy tests' figures within their last digits. */
SV_FN float run_stop(int s, __global const float *cfg)
{
    int rule_follows = cfg[SV_S_ONE_RING] > 0.0f && cfg[SV_S_PRIOR_W] > 0.0f && s < S_RULE;
    return rule_follows ? cfg[SV_S_STAGED_TOL] : 0.1f * cfg[SV_S_TOL];
}

/* Lane l's next start from L->s[l] on, or the end of its fit: the best x
 * is priced on the data alone and its J^T J built (COST, then
 * NORMAL_FIN). */
SV_FN void next_start(lane_set *L, int l, int option, __global const float *estimate, LM_KARGS)
{
    int trial, in_place, refit;
    float pws;
    int s = plan_start(L, l, L->s[l], option, estimate, &trial, &in_place, &pws, &refit, LM_KPASS);
    L->s[l] = s;
    L->trial[l] = trial;
    L->in_place[l] = in_place;
    if (s < S_END) {
        begin_run(L, l, trial > 0 ? trial : (int)cfg[SV_S_MAX_ITER], pws, refit, run_stop(s, cfg));
    } else {
        copy_lane(L->xs, L->x, l);
        LF(L->pw, l) = 0.0f;
        L->phase[l] = P_COST;
        L->fin[l] = 1;
    }
}

/* Lane l takes the next pixel to fit from the queue that every work-item
 * shares (background pixels are left as they are), or goes idle. */
SV_FN void take_pixel(lane_set *L, int l, volatile __global int *queue, int mode, int option,
                      __global const float *estimate, __global float *params, LM_KARGS)
{
    int p;
    do {
        if (L->next >= L->end && L->end < npix) {
            L->next = atomic_add(queue, QBATCH);
            L->end = min(L->next + QBATCH, npix);
        }
        p = L->next < L->end ? L->next++ : npix;
    } while (p < npix && (mask[p] & SV_MASK_BACKGROUND));
    if (p >= npix) {
        L->phase[l] = P_IDLE;
        return;
    }
    int count, masked;
    float mean = sv_pixel_mean(samples, mask, nimages, npix, p, &count, &masked);
    LI(L->pv, l) = p;
    lane_position(L, l, p, at, cfg);
    LF(L->inv, l) = 1.0f / fmax(mean, 1e-6f);   /* residuals relative to the pixel's scale */
    LF(L->rows, l) = (float)count;
#if SV_LANES > 1
    int keep = lanes_keep_data(mode, nimages, rings, nrings);
    if (!IS_MODE(mode, MODE_FULL) && keep) {
        for (int h = 0; h < harmonics(rings, nrings); h++) {
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                float2 v = spectra[(h * SV_NCH + c) * npix + p];
                LF(L->ys[2 * (h * SV_NCH + c)], l) = v.x;
                LF(L->ys[2 * (h * SV_NCH + c) + 1], l) = v.y;
            }
        }
    }
    if (IS_MODE(mode, MODE_FULL) && keep) {
        for (int k = 0; k < nimages; k++) {
            LI(L->ym[k], l) = mask[k * npix + p];
            SV_UNROLL for (int c = 0; c < SV_NCH; c++)
                LF(L->ys[k * SV_NCH + c], l) = samples[(k * SV_NCH + c) * npix + p];
        }
    }
#endif
    load_lane(params, npix, p, L->xs, l);
    if (IS_MODE(mode, MODE_SPECTRAL)) {
        L->gx[l] = LF(L->xs[IQ(SV_Q_GX)], l);
        L->gy[l] = LF(L->xs[IQ(SV_Q_GY)], l);
        if (!option)   /* MODEL.md step 3: n = z */
            LF(L->xs[IQ(SV_Q_GX)], l) = LF(L->xs[IQ(SV_Q_GY)], l) = 0.0f;
    }
    if (!IS_MODE(mode, MODE_FULL)) {
        begin_run(L, l, (int)cfg[SV_S_MAX_ITER], 0.0f, 0, cfg[SV_S_STAGED_TOL]);
        return;
    }
    copy_lane(L->x, L->xs, l);
    copy_lane(L->x0, L->xs, l);
    LF(L->best, l) = INFINITY;
    LF(L->sres, l) = 2.0f;
    L->conv[l] = 0;
    L->s[l] = S_PRIMARY;
    L->plan[l] = 1;
    next_start(L, l, option, estimate, LM_KPASS);
}

/* Lane l's run has ended: the staged fits store their pixel; the full fit
 * keeps the best and plans its next start (a trial start below the best
 * goes on instead, from where it got to). */
SV_FN void run_ended(lane_set *L, int l, volatile __global int *queue, int mode, int option,
                     __global const float *estimate, __global float *params, LM_KARGS)
{
    int p = LI(L->pv, l);
    if (!IS_MODE(mode, MODE_FULL)) {
        if (IS_MODE(mode, MODE_SPECTRAL)) {
            LF(L->xs[IQ(SV_Q_GX)], l) = L->gx[l];
            LF(L->xs[IQ(SV_Q_GY)], l) = L->gy[l];
        }
        store_lane(params, npix, p, L->xs, l);
        take_pixel(L, l, queue, mode, option, estimate, params, LM_KPASS);
        return;
    }
    float cs = LF(L->cost, l);
    int c = L->run_conv[l];
    if (L->trial[l] > 0 && L->plan[l] && cs < LF(L->best, l) && !c) {
        L->plan[l] = 0;   /* a trial start below the best: on to convergence */
        begin_run(L, l, (int)cfg[SV_S_MAX_ITER], LF(L->pw, l), 0, LF(L->stop, l));
        return;
    }
    L->plan[l] = 1;
    int s = L->s[l], better = L->in_place[l] || cs < LF(L->best, l);
    if (better) {
        LF(L->best, l) = cs;
        L->conv[l] = c;
        copy_lane(L->x, L->xs, l);
    }
    L->s[l]++;
    /* where the residual is below the retry level, its structure decides
     * whether the pixel is doubtful: measured after the primary run, and
     * after each extra start that lowered the cost while the best was
     * structured or above the retry level (unmeasured), so the extra
     * starts go on until the best one's residual looks like noise */
    sf rms = sqrt(LF(L->best, l) / fmax(LF(L->rows, l), (sf)1.0f));
    int measure = s == S_PRIMARY ||
                  (better && s > S_PREV && s < S_RIDGE && LF(L->sres, l) > cfg[SV_S_RETRY_CORR]);
    if (measure && (option & SV_FULL_MORE_STARTS) && structure_applies(rms, cfg)) {
        L->phase[l] = P_STRUCT;
        return;
    }
    next_start(L, l, option, estimate, LM_KPASS);
}

/* The standard error of the pixel's rendering under lights the capture
 * need not have had, relative to that rendering's mean: the lights of
 * issue 3's relighting check (polar angles 15, 30, 60 and 75 degrees,
 * twelve azimuths each from +x, view along +z), every channel, the
 * unknowns' covariance s^2 S N^T N S (covariance()) carried through the
 * model's derivatives -- g^T Cov g = |W g|^2 per light and channel, with
 * W = s N S (lower triangular, row-major NP x NP, zeros above).
 * A one-ring capture leaves (ks, alpha_x, alpha_y) on a ridge; this says
 * how much that freedom changes the pixel's appearance elsewhere, which
 * the roughness's own standard error tells only for the roughness. */
__constant float RELIGHT_SIN_POLAR[4] = {0.25881904510f, 0.5f, 0.86602540378f, 0.96592582629f};
__constant float RELIGHT_COS_AZ[12] = {1.0f,  0.86602540378f,  0.5f, 0.0f, -0.5f, -0.86602540378f,
                                       -1.0f, -0.86602540378f, -0.5f, 0.0f, 0.5f,  0.86602540378f};
SV_FN vf relight_sigma(const vf *x, const vf *W)
{
    sv_real q[SV_NQ];
    vf ks[SV_NCH];
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        q[j] = x[IQ(j)];
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        ks[c] = exp(x[IKS(c)]);
    sv_dpix px = sv_dpix_make(SV_DIST, q);
    vf var = 0.0f, sum = 0.0f;
    for (int e = 0; e < 4; e++) {
        /* sin and cos of the polar angles 15, 30, 60, 75 degrees, and of
         * the azimuths k 30 degrees (sin(k 30) = cos((k - 3) 30)): a table
         * instead of 96 sin/cos a pixel */
        float st = RELIGHT_SIN_POLAR[e], ct = RELIGHT_SIN_POLAR[3 - e];
        for (int k = 0; k < 12; k++) {
            float ix = st * RELIGHT_COS_AZ[k], iy = st * RELIGHT_COS_AZ[(k + 9) % 12], iz = ct;
            sv_dweights w = sv_dshade(SV_DIST, &px, (vf)ix, (vf)iy, (vf)iz, (vf)sv_half_len(ix, iy, iz));
            SV_UNROLL for (int c = 0; c < SV_NCH; c++) {
                vf g[NP];
                SV_UNROLL for (int i = 0; i < NP; i++)
                    g[i] = 0.0f;
                g[IKD(c)] = w.wd.v;
                g[IKS(c)] = w.ws.v * ks[c];
                SV_UNROLL for (int j = 0; j < SV_NQ; j++)
                    g[IQ(j)] = x[IKD(c)] * w.wd.d[j] + ks[c] * w.ws.d[j];
                /* the whole square (W's upper triangle is zero): loops of
                 * constant length unroll, a triangle's inner ones did not */
                SV_UNROLL for (int i = 0; i < NP; i++) {
                    vf t = 0.0f;
                    SV_UNROLL for (int k2 = 0; k2 < NP; k2++)
                        t += W[i * NP + k2] * g[k2];
                    var += t * t;
                }
                sum += x[IKD(c)] * w.wd.v + ks[c] * w.ws.v;
            }
        }
    }
    return sqrt(var * (float)(48 * SV_NCH)) / sum;
}

/* sigma_relight costs some 50 evaluations of the model with derivatives:
 * with lanes, finish_pixels runs for all of them whenever one finishes,
 * so each pixel would pay for a whole vector (the full fit 1.7 times as
 * slow at 16 lanes).  Finished lanes leave their x and W here instead, and
 * a whole vector of them is computed at once: when the queue is full, and
 * at the end of a launch for what is left (with one lane, at once).  Its
 * loops over the unknowns are of constant length, so they unroll:
 * llvmpipe ends a work-item's loops after 65535 iterations in all
 * (docs/fit.md, "Loop limits"), and as loops they took some 10,000 a
 * pixel, beyond the step budget's margin (the fit there then lost samples,
 * 10% of the pixels differing from PoCL's). */
#define RQ_W (NP * (NP + 1) / 2)   /* W's lower triangle, packed by rows */
#define RQ_AT(i, j) ((i) * ((i) + 1) / 2 + (j))   /* W[i][j], j <= i, in that packing */
typedef struct {
    int n, p[SV_LANES];
    sf x[SV_LANES][NP], w[SV_LANES][RQ_W];
} relight_queue;

/* sigma_relight and relight_uncertain for the queued pixels. */
SV_FN void relight_flush(relight_queue *q, __global float *params, __global uint *flags, int npix)
{
    if (q->n == 0)
        return;
    vf x[NP], W[NP * NP];
    for (int l = 0; l < SV_LANES; l++) {
        int s = l < q->n ? l : 0;   /* idle lanes repeat the first pixel */
        SV_UNROLL for (int i = 0; i < NP; i++)
            LF(x[i], l) = q->x[s][i];
        SV_UNROLL for (int i = 0; i < NP; i++)
            SV_UNROLL for (int j = 0; j < NP; j++)
                LF(W[i * NP + j], l) = j <= i ? q->w[s][RQ_AT(i, j)] : (sf)0;
    }
    vf rs = relight_sigma(x, W);
    for (int l = 0; l < q->n; l++) {
        float v = LF(rs, l);
        v = v >= 0.0f ? fmin(v, 1e3f) : 1e3f;   /* NaN: unknown */
        params[SV_P_SIG_RELIGHT * npix + q->p[l]] = v;
        if (v > 0.1f)
            flags[q->p[l]] |= SV_FLAG_RELIGHT_UNCERTAIN;
    }
    q->n = 0;
}

/* The end of the full fit for the lanes m (NORMAL_FIN): standard errors,
 * flags and the canonical form of the best x (in xs, with its data cost in
 * cost and J^T J in A), written to the lanes' pixels. */
SV_FN void finish_pixels(lane_set *L, vi m, __global float *params, __global uint *flags,
                         __global const float *cfg, int npix, relight_queue *rq, int relight)
{
    vf var[NP], cov_gxy, cov_lxy, N[NP * NP], sc[NP], s2;
    vf *x = L->xs;
    vi singular = covariance(L->A, L->cost, L->rows, var, &cov_gxy, &cov_lxy, N, sc, &s2);
    const float big = 1e3f;   /* "unknown", finite so that maps stay finite */
    vf ax = exp(x[IQ(SV_Q_LAX)]), ay = exp(x[IQ(SV_Q_LAY)]);
    vf gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)], g2 = gx * gx + gy * gy;
    vf sig_ax = singular ? (vf)big : fmin(ax * sqrt(var[IQ(SV_Q_LAX)]), (vf)big);
    vf sig_ay = singular ? (vf)big : fmin(ay * sqrt(var[IQ(SV_Q_LAY)]), (vf)big);
    vf sig_phia = singular ? (vf)big : fmin(sqrt(var[IQ(SV_Q_PHIA)]), (vf)big);
    vf sig_n, sig_p = 0.0f;
    {
        /* radial and tangential parts of the slope's covariance */
        vf gl = sqrt(g2), ux = gl > 0.0f ? gx / gl : (vf)1.0f, uy = gl > 0.0f ? gy / gl : (vf)0.0f;
        vf vxx = var[IQ(SV_Q_GX)], vyy = var[IQ(SV_Q_GY)];
        vf vr = ux * ux * vxx + 2.0f * ux * uy * cov_gxy + uy * uy * vyy;
        vf vt = uy * uy * vxx - 2.0f * ux * uy * cov_gxy + ux * ux * vyy;
        sig_n = fmin(sqrt(fmax(vr, (vf)0.0f) / ((1.0f + g2) * (1.0f + g2)) + fmax(vt, (vf)0.0f) / (1.0f + g2)), (vf)big);
        sig_n = singular ? (vf)big : sig_n;
#if SV_NQ > 5
        sig_p = singular ? (vf)0.0f : fmin(x_p(x) * sqrt(var[IQ(SV_Q_LP)]), (vf)big);
#endif
    }
    /* the stored normal's angles, and the canonical form: alpha_x >=
     * alpha_y along phi_a (exact tangent rule) */
    vf tn = atan(sqrt(g2)), pn = atan2(gy, gx);
    pn = pn < 0.0f ? pn + 2.0f * SV_PI : pn;
    vf cax = ax, cay = ay;
    vf pa = sv_canonicalize(&cax, &cay, x[IQ(SV_Q_PHIA)], tn, pn);
    vi swapped = cax != ax;
    vf t = sig_ax;
    sig_ax = swapped ? sig_ay : sig_ax;
    sig_ay = swapped ? t : sig_ay;
    /* isotropic: the lobe is round within 5%, or the capture cannot tell
     * it from a round one.  Two tests of the latter (docs/fit.md,
     * "Isotropic"):
     * - the axis is unknown: what the data measure of the anisotropy is the
     *   lobe's second harmonic in azimuth, a cos 2(phi - phi_a), two
     *   components (a cos 2 phi_a, a sin 2 phi_a) of one standard error s,
     *   so sigma(phi_a) = s / (2a), and "a within two standard errors of
     *   none" is sigma(phi_a) > 1/4 rad;
     * - log(alpha_x / alpha_y) is within two standard errors of 0, unless
     *   the axis is known to SV_ISO_SIGMA_PHIA_KNOWN: on one ring that
     *   standard error runs along the (ks, alpha) ridge, which is flat
     *   however well the axis is measured (a 4:1 lobe seen by 12 lights,
     *   its axis known to 0.02 deg, would count as round) */
    vf sd_lr = singular ? (vf)1e3f
                        : sqrt(fmax(var[IQ(SV_Q_LAX)] + var[IQ(SV_Q_LAY)] - 2.0f * cov_lxy, (vf)0.0f));
    vi iso = cax < 1.05f * cay || sig_phia > SV_ISO_SIGMA_PHIA ||
             (log(cax / cay) < 2.0f * sd_lr && sig_phia > SV_ISO_SIGMA_PHIA_KNOWN);
    /* the lobe itself: where no channel's ks is known within a factor e,
     * the lobe may be one that fits the noise (a pure diffuse pixel can
     * take a sharp lobe far from every light, with a huge ks) */
    vf sd_lks = (vf)1e3f;
    SV_UNROLL for (int c = 0; c < SV_NCH; c++)
        sd_lks = fmin(sd_lks, sqrt(fmax(var[IKS(c)], (vf)0.0f)));
    vi no_lobe = singular || !(sd_lks <= 1.0f);
    vf resid = sqrt(L->cost / fmax(L->rows, (vf)1.0f));
    /* W = s N S for sigma_relight (relight_sigma), in the last loop only */
    if (relight) {
        vf s = sqrt(s2);
        SV_UNROLL for (int i = 0; i < NP; i++)
            SV_UNROLL for (int j = 0; j < NP; j++)
                N[i * NP + j] = j <= i ? N[i * NP + j] * s * sc[j] : (vf)0.0f;
    }
    float gmax = cfg[SV_S_TAN_THETA_MAX];
    for (int l = 0; l < SV_LANES; l++) {
        if (!LI(m, l))
            continue;
        int p = LI(L->pv, l);
        uint flag = flags[p] & (SV_FLAG_MASKED | SV_FLAG_NO_SIGNAL);
        if (!L->conv[l])
            flag |= SV_FLAG_NOT_CONVERGED;
        /* at a bound: the roughnesses and p within 1e-4 of either end, ks
         * within 0.1% of fit.ks_max (a lobe seen by its tails that the
         * bound holds back; fit.c's summary counts the same), the normal on
         * the cone; kd at 0 and ks at its floor do not count: they are
         * the range's own ends (no light, no lobe), not limits */
        int at_bound = LF(g2, l) >= gmax * gmax * 0.999f;
        SV_UNROLL for (int i = SV_NCH; i < NP; i++) {
            float lo, hi, xi = LF(x[i], l);
            if (!bound_range(i, cfg, &lo, &hi))
                continue;
            if (i < 2 * SV_NCH)
                at_bound |= xi >= hi - SV_KS_AT_MAX_LOG;
            else
                at_bound |= xi <= lo + 1e-4f || xi >= hi - 1e-4f;
        }
        if (at_bound)
            flag |= SV_FLAG_AT_BOUND;
        if (LI(no_lobe, l) || fmax(LF(sig_ax, l) / LF(ax, l), LF(sig_ay, l) / LF(ay, l)) > 0.1f)
            flag |= SV_FLAG_ILL_DETERMINED;
        if (LF(L->rows, l) < (float)NP)
            flag |= SV_FLAG_TOO_FEW_SAMPLES;
        if (LI(iso, l))
            flag |= SV_FLAG_ISOTROPIC;
        store_lane(params, npix, p, x, l);
        params[SV_P_AX * npix + p] = LF(cax, l);
        params[SV_P_AY * npix + p] = LF(cay, l);
        params[SV_P_PHIA * npix + p] = LF(pa, l);
        params[SV_P_RESID * npix + p] = LF(resid, l);
        params[SV_P_SIG_PHIA * npix + p] = LF(sig_phia, l);
        params[SV_P_SIG_AX * npix + p] = LF(sig_ax, l);
        params[SV_P_SIG_AY * npix + p] = LF(sig_ay, l);
        for (int c = 0; c < 3; c++) {
            int cc = c < SV_NCH ? c : SV_NCH - 1;
            float ks = exp(LF(x[IKS(cc)], l));
            params[(SV_P_SIG_KS + c) * npix + p] =
                LI(singular, l) ? big : fmin(ks * sqrt(LF(var[IKS(cc)], l)), (sf)big);
        }
        params[SV_P_SIG_N * npix + p] = LF(sig_n, l);
        params[SV_P_SIG_P * npix + p] = LF(sig_p, l);
        /* sigma_relight: in the last loop only (earlier loops' maps are
         * starts), queued (relight_queue); unknown where J^T J is
         * singular */
        params[SV_P_SIG_RELIGHT * npix + p] = relight && LI(singular, l) ? big : 0.0f;
        if (relight && LI(singular, l))
            flag |= SV_FLAG_RELIGHT_UNCERTAIN;
        flags[p] = flag;
        if (relight && !LI(singular, l)) {
            int s = rq->n++;
            rq->p[s] = p;
            SV_UNROLL for (int i = 0; i < NP; i++)
                rq->x[s][i] = LF(x[i], l);
            SV_UNROLL for (int i = 0; i < NP; i++)
                SV_UNROLL for (int j = 0; j < NP; j++)
                    if (j <= i)
                        rq->w[s][RQ_AT(i, j)] = LF(N[i * NP + j], l);
            if (rq->n == SV_LANES)
                relight_flush(rq, params, flags, npix);
        }
    }
}

/* A work-item's lanes before its first pixel: every number set, so that
 * idle lanes compute on sane values. */
SV_FN void lanes_clear(lane_set *L)
{
    L->pv = (vi)0;   /* idle lanes read a real pixel, and their results go nowhere */
    L->next = L->end = 0;
    L->cost = L->best = L->lambda = L->nu = L->pw = L->inv = L->rows = L->stop = 0.0f;
    L->sres = 2.0f;
    L->pos[0] = L->pos[1] = 0.0f;
    SV_UNROLL for (int i = 0; i < NP; i++) {
        L->x[i] = L->x0[i] = L->xs[i] = L->xb[i] = L->g[i] = 0.0f;
        SV_UNROLL for (int j = 0; j < NP; j++)
            L->A[i * NP + j] = 0.0f;
    }
#if SV_LANES > 1
    for (int k = 0; k < YCAP; k++) {
        L->ym[k] = (vi)0;
        SV_UNROLL for (int c = 0; c < SV_NCH; c++)
            L->ys[k * SV_NCH + c] = 0.0f;
    }
#endif
}

/* A work-item's lanes to and from the state buffer between launches (see
 * SV_S_STEP_BUDGET), member by member: a whole-struct copy made llvmpipe
 * treat the lane set as one block of memory.  Every member of lane_set
 * that lives across steps is listed here (test_near_light checks pos). */
#define LANE_ARRAYS(X) X(x, NP) X(x0, NP) X(xs, NP) X(xb, NP) X(A, NP * NP) X(g, NP) \
    X(phase, SV_LANES) X(fin, SV_LANES) X(s, SV_LANES) X(plan, SV_LANES) X(trial, SV_LANES) \
    X(in_place, SV_LANES) X(it, SV_LANES) X(max_it, SV_LANES) X(run_conv, SV_LANES) \
    X(conv, SV_LANES) X(gx, SV_LANES) X(gy, SV_LANES) X(gdup, SV_LANES) X(pos, 2)
#define LANE_SCALARS(X) X(cost) X(best) X(lambda) X(nu) X(pw) X(inv) X(rows) X(stop) X(sres) X(pv) \
    X(next) X(end)
#define SAVE_ARRAY(m, n) for (int i = 0; i < (n); i++) G->m[i] = L->m[i];
#define LOAD_ARRAY(m, n) for (int i = 0; i < (n); i++) L->m[i] = G->m[i];
#define SAVE_SCALAR(m) G->m = L->m;
#define LOAD_SCALAR(m) L->m = G->m;
SV_FN void lanes_save(__global lane_set *G, const lane_set *L)
{
    LANE_ARRAYS(SAVE_ARRAY)
    LANE_SCALARS(SAVE_SCALAR)
    for (int k = 0; k < GRID_STARTS; k++)
        SAVE_ARRAY(gq[k], SV_NQ)
#if SV_LANES > 1
    SAVE_ARRAY(ys, YCAP * SV_NCH)
    SAVE_ARRAY(ym, YCAP)
#endif
}

SV_FN void lanes_load(lane_set *L, __global const lane_set *G)
{
    LANE_ARRAYS(LOAD_ARRAY)
    LANE_SCALARS(LOAD_SCALAR)
    for (int k = 0; k < GRID_STARTS; k++)
        LOAD_ARRAY(gq[k], SV_NQ)
#if SV_LANES > 1
    LOAD_ARRAY(ys, YCAP * SV_NCH)
    LOAD_ARRAY(ym, YCAP)
#endif
}

/* Pixels from the queue through the mode's fit, SV_LANES at a time (see
 * the phases above), until the queue is empty.  option: the spectral
 * fit's use of the current normal; the full fit's SV_FULL_ bits (params.h). */
SV_FN void lm_lanes(int mode, LM_KARGS, int option, __global const float *estimate,
                    __global float *params, __global uint *flags, volatile __global int *queue,
                    __global lane_set *state)
{
    lane_set L;
    relight_queue rq;
    rq.n = 0;
    const float tol = cfg[SV_S_TOL];
    /* a step budget (see SV_S_STEP_BUDGET): the work-item goes on from
     * where the previous launch left it */
    const int budget = (int)cfg[SV_S_STEP_BUDGET], resume = budget > 0 && queue[1];
    if (resume)
        lanes_load(&L, state + get_global_id(0));
    else
        lanes_clear(&L);
#if SV_LANES > 1
    /* the lights' half vectors once, not once an evaluation (the same
     * bytes: the same arithmetic) */
    float4 hvt[YCAP];
    for (int k = 0; k < nimages && k < YCAP; k++) {
        float4 l = lights[k];
        float hx, hy, hz;
        sv_half_z(l.x, l.y, l.z, &hx, &hy, &hz);
        hvt[k] = (float4)(hx, hy, hz, sv_half_len(l.x, l.y, l.z));
    }
    const float4 *hv = nimages <= YCAP ? hvt : 0;
    int keep = lanes_keep_data(mode, nimages, rings, nrings);
    const vf *ys = keep ? L.ys : 0;
    const vi *ym = IS_MODE(mode, MODE_FULL) && keep ? L.ym : 0;
#else
    const vf *ys = 0;
    const vi *ym = 0;
    const float4 *hv = 0;
#endif
    /* near lights or a near camera: the full fit's model at each lane's
     * own light directions and view (the staged fits and the starts take
     * the rings' and +z, docs/fit.md) */
    const int near = IS_MODE(mode, MODE_FULL) && (cfg[SV_S_NEAR_D] > 0.0f || cfg[SV_S_CAM_D] > 0.0f);
    if (!resume)
        for (int l = 0; l < SV_LANES; l++)
            take_pixel(&L, l, queue, mode, option, estimate, params, LM_KPASS);
    int live = 1;
    for (int steps = 0;; steps++) {
        live = 0;
        for (int l = 0; l < SV_LANES; l++)
            live |= L.phase[l] != P_IDLE;
        if (!live || (budget > 0 && steps >= budget))
            break;
        vi pv = L.pv;
        vi ph = VI_LOAD(L.phase);
        const vf *lp = near ? L.pos : 0;

        /* normal equations */
        vi mn = ph == P_NORMAL_RUN || ph == P_NORMAL_FIN;
        if (ANY(mn)) {
            vf An[NP * NP], gn[NP];
            lm_normal(mode, L.xs, LM_PASS, L.inv, L.pw, An, gn);
            SV_UNROLL for (int i = 0; i < NP; i++) {
                L.g[i] = mn ? gn[i] : L.g[i];
                SV_UNROLL for (int j = i; j < NP; j++)
                    L.A[i * NP + j] = mn ? An[i * NP + j] : L.A[i * NP + j];
            }
        }
        /* pixels done, and new ones in their lanes */
        vi mf = ph == P_NORMAL_FIN;
        if (IS_MODE(mode, MODE_FULL) && ANY(mf)) {
            finish_pixels(&L, mf, params, flags, cfg, npix, &rq, (option & SV_FULL_LAST_LOOP) != 0);
            for (int l = 0; l < SV_LANES; l++)
                if (L.phase[l] == P_NORMAL_FIN)
                    take_pixel(&L, l, queue, mode, option, estimate, params, LM_KPASS);
        }
        for (int l = 0; l < SV_LANES; l++)
            if (L.phase[l] == P_NORMAL_RUN)
                L.phase[l] = P_RUN;
        pv = L.pv;
        ph = VI_LOAD(L.phase);

        /* one LM step for the running lanes */
        vi mr = ph == P_RUN;
        vf d[NP], xt[NP], pred = 0.0f;
        vi fail = (vi)0;
        SV_UNROLL for (int i = 0; i < NP; i++)
            xt[i] = L.xs[i];
        if (ANY(mr)) {
            fail = damped_step(mode, L.xs, L.A, L.g, L.lambda, cfg, d);
            /* decrease the linear model predicts for the free step */
            SV_UNROLL for (int i = 0; i < NP; i++) {
                vf ad = 0.0f;
                SV_UNROLL for (int j = 0; j < NP; j++)
                    ad += (i <= j ? L.A[i * NP + j] : L.A[j * NP + i]) * d[j];
                pred -= 2.0f * d[i] * L.g[i] + d[i] * ad;
            }
            /* only the lanes with a step move: every lane keeps sane numbers
             * (see project) */
            SV_UNROLL for (int i = 0; i < NP; i++)
                xt[i] = mr && !fail ? L.xs[i] + d[i] : L.xs[i];
            project(xt, mr, cfg);
        }

        /* the best x's residual: structured (a wrong basin's misfit, not
         * the noise) above fit.retry_correlation, the pixel is doubtful */
        vi mt = ph == P_STRUCT;
        if (ANY(mt)) {
            vf st = residual_structure(L.x, LM_PASS, L.inv);
            L.sres = mt ? st : L.sres;
            for (int l = 0; l < SV_LANES; l++)
                if (L.phase[l] == P_STRUCT)
                    next_start(&L, l, option, estimate, LM_KPASS);
            ph = VI_LOAD(L.phase);
        }

        /* starts: kd, ks refitted where asked, then priced where they are */
        vi mq = ph == P_REFIT;
        if (ANY(mq)) {
            linear_fit(L.xs, mq, LM_PASS, L.inv);
            for (int l = 0; l < SV_LANES; l++)
                if (L.phase[l] == P_REFIT)
                    L.phase[l] = P_COST;
        }
        ph = VI_LOAD(L.phase);
        vi mc = ph == P_COST;
        project(L.xs, mc, cfg);
        SV_UNROLL for (int i = 0; i < NP; i++)
            xt[i] = mc ? L.xs[i] : xt[i];
        if (!ANY(mr || mc))
            continue;
        vf ct = lm_cost(mode, xt, LM_PASS, L.inv, L.pw);

        /* the running lanes' step accepted or not, as in every LM */
        vi ok = mr && !fail;
        vi conv = ok && pred <= tol * L.cost && L.lambda < 1e-2f;   /* nothing more promised: a minimum */
        vi accept = ok && !conv && ct < L.cost;
        vi reject = ok && !conv && !(ct < L.cost);
        {
            vf rho = fmin((L.cost - ct) / pred, (vf)1.0f), t = 2.0f * rho - 1.0f;
            vf rel = (L.cost - ct) / fmax(L.cost, (vf)1e-30f);
            vf la = fmax(L.lambda * fmax((vf)(1.0f / 3.0f), 1.0f - t * t * t), (vf)1e-9f);
            vf lr = L.lambda * L.nu;
            conv = conv || (accept && (rel < L.stop || ct < 1e-14f)) ||
                   (reject && lr > 1e7f);   /* no step along the damped gradient helps */
            L.lambda = accept ? la : (reject ? lr : (mr && fail ? L.lambda * 10.0f : L.lambda));
            L.nu = accept ? (vf)2.0f : (reject ? L.nu * 2.0f : L.nu);
            SV_UNROLL for (int i = 0; i < NP; i++)
                L.xs[i] = accept ? xt[i] : L.xs[i];
            L.cost = accept || mc ? ct : L.cost;
        }
        for (int l = 0; l < SV_LANES; l++) {
            if (L.phase[l] == P_COST) {
                L.phase[l] = L.fin[l] ? P_NORMAL_FIN : P_NORMAL_RUN;
            } else if (L.phase[l] == P_RUN) {
                L.it[l]++;
                if (LI(conv, l) || L.it[l] >= L.max_it[l]) {
                    L.run_conv[l] = LI(conv, l) != 0;
                    run_ended(&L, l, queue, mode, option, estimate, params, LM_KPASS);
                } else if (LI(accept, l)) {
                    L.phase[l] = P_NORMAL_RUN;
                }
            }
        }
    }
    if (IS_MODE(mode, MODE_FULL))
        relight_flush(&rq, params, flags, npix);
    if (budget > 0) {
        lanes_save(state + get_global_id(0), &L);
        if (live)
            queue[2] = 1;   /* the host launches the kernel again */
    }
}

/* ---- kernels: queue[0] is 0 at the start, and the pixel of the next
 * lane that asks (atomic_add) after; with a step budget (SV_S_STEP_BUDGET),
 * queue[1] is 1 where a launch goes on from the saved state (state[], one
 * lane_set a work-item), and a launch that left work sets queue[2] */

#if SV_LM_MODE == MODE_SPECTRAL
__kernel void sv_lm_spectral(LM_KARGS, int use_normal, __global float *params,
                             volatile __global int *queue, __global lane_set *state)
{
    lm_lanes(MODE_SPECTRAL, LM_KPASS, use_normal, params, params, 0, queue, state);
}
#elif SV_LM_MODE == MODE_DIFFUSE
__kernel void sv_lm_diffuse(LM_KARGS, __global float *params, volatile __global int *queue,
                            __global lane_set *state)
{
    lm_lanes(MODE_DIFFUSE, LM_KPASS, 0, params, params, 0, queue, state);
}
#else
/* option: SV_FULL_ bits (params.h); estimate: the Fourier estimates in the first loop,
 * the previous loop's fit in later ones */
__kernel void sv_lm_full(LM_KARGS, int option, __global const float *estimate,
                         __global float *params, __global uint *flags, volatile __global int *queue,
                         __global lane_set *state)
{
    lm_lanes(MODE_FULL, LM_KPASS, option, estimate, params, flags, queue, state);
}

/* The bytes a work-item's saved state takes (the host sizes the state
 * buffer with it), and the device's loop limit: out[1] gets the count a
 * loop of n iterations reached (llvmpipe ends every loop of a work-item
 * once all of them together have run 65535 iterations).  Built in the full
 * fit's program only, where the host looks for it. */
__kernel void sv_lm_probe(__global int *out, int n)
{
    int a = 0;
    for (int i = 0; i < n; i++)
        a += 1;
    out[0] = (int)sizeof(lane_set);
    out[1] = a;
}
#endif
