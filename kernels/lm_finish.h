/* lm_finish.h: the end of a pixel's full fit (lm.cl): the standard
 * errors, sigma_relight, the flags and the canonical form, written to the
 * pixel.  A part of lm.cl, included there only, after lm_starts.h. */
#ifndef SV_LM_FINISH_H
#define SV_LM_FINISH_H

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
            params[(SV_P_SIG_KD + c) * npix + p] =
                LI(singular, l) ? big : fmin(sqrt(LF(var[IKD(cc)], l)), (sf)big);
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

#endif
