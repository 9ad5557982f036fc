/* lm_costs.h: the Levenberg-Marquardt fits' unknowns and costs (lm.cl):
 * one lane's values in and out of the parameter buffer, the bounds and
 * their projection, the one-ring rule's prior residual, and the costs of
 * the full and the harmonic fits priced with model.h (no derivatives),
 * with the residual's structure that decides on more starts.  A part of
 * lm.cl, included there only: it uses lm.cl's macros (NP, IKD, IKS, IQ,
 * LM_ARGS, IS_MODE) and lanes.h's vector types. */
#ifndef SV_LM_COSTS_H
#define SV_LM_COSTS_H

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

#endif
