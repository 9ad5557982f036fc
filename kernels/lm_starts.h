/* lm_starts.h: the lanes of an LM work-item and the starts of each
 * pixel's fit (lm.cl): the lane set and its phases, the grid, ridge and
 * broad starts, plan_start's order of starts, taking a pixel from the
 * shared queue and what follows the end of a run.  A part of lm.cl,
 * included there only, after lm_solve.h. */
#ifndef SV_LM_STARTS_H
#define SV_LM_STARTS_H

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
#define RIDGE_STEPS 3               /* a walk along the ridge: at most this many steps a way */
#define S_RIDGE (S_GRID + GRID_STARTS)  /* one ring: 2x sharper, while it wins; then 2x rougher (trial) */
#define S_RULE (S_RIDGE + 2 * RIDGE_STEPS)   /* the one-ring rule, in place */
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
         * LM crawls: also walk along it from the best lobe, twice sharper
         * while a step wins, then twice rougher (RIDGE_STEPS a way, the
         * walk in run_ended), with kd and ks refitted linearly at each
         * point (which puts the start on the ridge, so LM has less to
         * crawl), and keep the lowest cost: the data's own minimum on the
         * ridge is found rather than the end the Fourier start happened to
         * pick.  Steps of 2 each begin near the minimum where one jump of 4
         * landed far off the ridge, bent by a tilt, and did not win in its
         * trial (docs/fit.md, "A walk along the ridge").  A start that
         * cannot win is dropped early.  S_RULE_AT: the point of the rule's
         * own roughness on the ridge, on the rule's run's cost (its
         * weight), so that the costs compare. */
        float la = 0.5f * (float)(LF(L->x[IQ(SV_Q_LAX)], l) + LF(L->x[IQ(SV_Q_LAY)], l));
        la = s == S_RULE_AT ? cfg[SV_S_PRIOR_LA] : la + (s < S_RIDGE + RIDGE_STEPS ? -1.0f : 1.0f) * log(2.0f);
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
    /* a step of the ridge walk that did not win ends the walk that way */
    if (s >= S_RIDGE && s < S_RULE && !better)
        L->s[l] = s < S_RIDGE + RIDGE_STEPS ? S_RIDGE + RIDGE_STEPS - 1 : S_RULE - 1;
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

#endif
