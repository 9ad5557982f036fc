/* lm_normal.h: the normal equations J^T J, J^T e of the fits (lm.cl),
 * from model_dual.h's exact derivatives, by blocks (per-channel kd, ks
 * against the shared unknowns), for the full and the harmonic fits.  A
 * part of lm.cl, included there only, after lm_costs.h. */
#ifndef SV_LM_NORMAL_H
#define SV_LM_NORMAL_H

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

#endif
