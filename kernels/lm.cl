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
 * gets the same answer whichever lane and work-item take it.
 *
 * The fit's parts, each a header included below: lm_costs.h (unknowns in
 * and out, bounds, costs), lm_normal.h (J^T J and J^T e), lm_solve.h
 * (Cholesky, the damped step, the covariance), lm_starts.h (the lanes,
 * their phases and each pixel's starts), lm_finish.h (standard errors,
 * flags, the canonical form); this file holds the lanes' loop (lm_lanes)
 * and the kernels. */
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

/* The fit's parts, in the order each needs the ones before it */
#include "lm_costs.h"
#include "lm_normal.h"
#include "lm_solve.h"
#include "lm_starts.h"
#include "lm_finish.h"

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
