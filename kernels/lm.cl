/* lm.cl: the per-pixel Levenberg-Marquardt fits of MODEL.md "The fit",
 * steps 3-6, one work-item per pixel, all channels jointly (shared geometry
 * and roughness, per-channel kd and ks):
 *
 *   sv_lm_spectral  ks, alpha_x, alpha_y, phi_a (p) on the even harmonics
 *                   c_2k, k >= 1, of every ring, the model sampled at the
 *                   capture's own azimuths (the same aliasing as the data);
 *                   the normal is z in the first loop, the current one after;
 *   sv_lm_diffuse   kd and the normal on c_0 and c_1, the specular model's own
 *                   c_0, c_1 included;
 *   sv_lm_full      everything on every valid sample of every ring, from the
 *                   current values and, in the first loop, from more starts
 *                   (see sv_lm_full); then the one-ring rule, the standard
 *                   errors, the flags and the canonical form.
 *
 * Unknowns x: kd[SV_NCH], log ks[SV_NCH], q[SV_NQ] (model_dual.h: log alpha_x,
 * log alpha_y, phi_a, normal slopes gx, gy, [log p]).  Residuals are divided
 * by the pixel's mean signal (harmonics also by the ring's N) so that costs
 * are relative.  Trial steps are priced with model.h (no derivatives);
 * accepted ones rebuild J^T J and J^T e from model_dual.h (exact
 * derivatives).  Bounds are kept by projection after each step, and an
 * unknown on a bound that the descent would push out is held (docs/fit.md). */
#include "params.h"
#include "flags.h"
#include "capture.h"
#if SV_DIST == SV_DIST_EXPPOW
#define SV_NQ 6
#else
#define SV_NQ 5
#endif
#include "model.h"
#include "model_dual.h"
#include "linfit.h"

#define NP (2 * SV_NCH + SV_NQ)
#define IKD(c) (c)
#define IKS(c) (SV_NCH + (c))   /* holds log ks: keeps the one-ring ridge straight */
#define KS(x, c) exp((x)[IKS(c)])
#define LKS_MIN (-18.0f)
#define IQ(j) (2 * SV_NCH + (j))
#define HMAX (SV_MAX_RING_N / 4 + 1)
/* Iterations a one-ring ridge start gets before it must be below the best
 * cost so far to go on (docs/fit.md, "Starts"). */
#define RIDGE_ITER 10

#define MODE_SPECTRAL 0
#define MODE_DIFFUSE 1
#define MODE_FULL 2

/* What every kernel takes, and what every helper takes (the pixel added). */
#define LM_KARGS __global const float *samples, __global const uchar *mask, \
    __global const float4 *lights, __global const int4 *rings, __global const float2 *twiddle, \
    __global const float2 *spectra, int nrings, int nimages, int npix, __global const float *cfg
#define LM_ARGS LM_KARGS, int p
#define LM_PASS samples, mask, lights, rings, twiddle, spectra, nrings, nimages, npix, cfg, p

SV_FN int is_active(int mode, int i)
{
    if (mode == MODE_FULL)
        return 1;
    if (i < SV_NCH)                               /* kd */
        return mode == MODE_DIFFUSE;
    if (i < 2 * SV_NCH)                           /* ks */
        return mode == MODE_SPECTRAL;
    i -= 2 * SV_NCH;
    if (i == SV_Q_GX || i == SV_Q_GY)
        return mode == MODE_DIFFUSE;
    return mode == MODE_SPECTRAL;                 /* alphas, phi_a, p */
}

/* The pixel's scale: residuals are divided by it, so costs are relative. */
SV_FN float pixel_scale(__global const float *samples, __global const uchar *mask, int nimages,
                        int npix, int p)
{
    int count, masked;
    return fmax(sv_pixel_mean(samples, mask, nimages, npix, p, &count, &masked), 1e-6f);
}

SV_FN void load_x(__global const float *params, int npix, int p, float *x)
{
    float tn = params[SV_P_THN * npix + p], pn = params[SV_P_PHIN * npix + p];
    float g = tan(tn);
    for (int c = 0; c < SV_NCH; c++) {
        x[IKD(c)] = params[(SV_P_KD + c) * npix + p];
        x[IKS(c)] = log(fmax(params[(SV_P_KS + c) * npix + p], 1e-8f));
    }
    x[IQ(SV_Q_LAX)] = log(fmax(params[SV_P_AX * npix + p], 1e-4f));
    x[IQ(SV_Q_LAY)] = log(fmax(params[SV_P_AY * npix + p], 1e-4f));
    x[IQ(SV_Q_PHIA)] = params[SV_P_PHIA * npix + p];
    x[IQ(SV_Q_GX)] = g * cos(pn);
    x[IQ(SV_Q_GY)] = g * sin(pn);
#if SV_NQ > 5
    x[IQ(SV_Q_LP)] = log(fmax(params[SV_P_P * npix + p], 0.2f));
#endif
}

/* Writes x back (the staged fits hand raw values on; sv_lm_full writes the
 * canonical form). */
SV_FN void store_x(__global float *params, int npix, int p, const float *x)
{
    float gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)];
    float pn = atan2(gy, gx);
    for (int c = 0; c < 3; c++) {
        int cc = c < SV_NCH ? c : SV_NCH - 1;
        params[(SV_P_KD + c) * npix + p] = x[IKD(cc)];
        params[(SV_P_KS + c) * npix + p] = KS(x, cc);
    }
    params[SV_P_AX * npix + p] = exp(x[IQ(SV_Q_LAX)]);
    params[SV_P_AY * npix + p] = exp(x[IQ(SV_Q_LAY)]);
    params[SV_P_PHIA * npix + p] = x[IQ(SV_Q_PHIA)];
    params[SV_P_THN * npix + p] = atan(sqrt(gx * gx + gy * gy));
    params[SV_P_PHIN * npix + p] = pn < 0.0f ? pn + 2.0f * SV_PI : pn;
#if SV_NQ > 5
    params[SV_P_P * npix + p] = exp(x[IQ(SV_Q_LP)]);
#else
    params[SV_P_P * npix + p] = 1.0f;
#endif
}

/* Keeps x inside the bounds of MODEL.md. */
SV_FN void project(float *x, __global const float *cfg)
{
    float lmin = log(cfg[SV_S_ALPHA_MIN]);
    float gmax = tan(cfg[SV_S_THETA_MAX]);
    for (int c = 0; c < SV_NCH; c++) {
        x[IKD(c)] = fmax(x[IKD(c)], 0.0f);
        x[IKS(c)] = clamp(x[IKS(c)], LKS_MIN, 5.0f);
    }
    x[IQ(SV_Q_LAX)] = clamp(x[IQ(SV_Q_LAX)], lmin, 0.0f);
    x[IQ(SV_Q_LAY)] = clamp(x[IQ(SV_Q_LAY)], lmin, 0.0f);
#if SV_NQ > 5
    x[IQ(SV_Q_LP)] = clamp(x[IQ(SV_Q_LP)], log(0.2f), log(3.0f));
#endif
    {
        float g = sqrt(x[IQ(SV_Q_GX)] * x[IQ(SV_Q_GX)] + x[IQ(SV_Q_GY)] * x[IQ(SV_Q_GY)]);
        if (g > gmax) {
            x[IQ(SV_Q_GX)] *= gmax / g;
            x[IQ(SV_Q_GY)] *= gmax / g;
        }
    }
}

SV_FN float x_p(const float *x)
{
#if SV_NQ > 5
    return exp(x[IQ(SV_Q_LP)]);
#else
    return 1.0f;
#endif
}

/* The one-ring rule (docs/fit.md): a prior on the log mean roughness of
 * weight pw (0: none). */
SV_FN float prior_residual(const float *x, float pw, __global const float *cfg)
{
    return pw * (0.5f * (x[IQ(SV_Q_LAX)] + x[IQ(SV_Q_LAY)]) - cfg[SV_S_PRIOR_LA]);
}

/* ---- costs (model.h, no derivatives) ------------------------------------ */

SV_FN float cost_full(const float *x, LM_ARGS, float inv, int *rows)
{
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    float ax = exp(x[IQ(SV_Q_LAX)]), ay = exp(x[IQ(SV_Q_LAY)]), pe = x_p(x);
    sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
    float ig = sv_ndf_norm(SV_DIST, pe), lam_o = sv_smith_lambda(SV_DIST, f, o, ax, ay);
    float cost = 0.0f;
    int n = 0;
    for (int k = 0; k < nimages; k++) {
        float4 l = lights[k];
        sv_weights w = sv_shade_nl(SV_DIST, f, sv_v3(l.x, l.y, l.z), o, ax, ay, pe, ig, lam_o);
        uchar mk = mask[k * npix + p];
        for (int c = 0; c < SV_NCH; c++) {
            float e = (w.wd * x[IKD(c)] + w.ws * KS(x, c) - samples[(k * SV_NCH + c) * npix + p]) * inv;
            int ok = ((mk >> c) & 1) == 0;
            cost += ok ? e * e : 0.0f;
            n += ok;
        }
    }
    *rows = n;
    return cost;
}

SV_FN float relative_rms(const float *x, LM_ARGS, float inv)
{
    int rows;
    float c = cost_full(x, LM_PASS, inv, &rows);
    return sqrt(c / (float)max(rows, 1));
}

/* The prior's weight for this pixel: the configured strength times the
 * pixel's relative RMS residual at the data-only fit, so that the prior
 * counts as much as one residual of the noise's size per factor e of mean
 * roughness, and vanishes on noise-free data (where it would only bias). */
SV_FN float prior_weight(const float *x, LM_ARGS, float inv)
{
    return cfg[SV_S_PRIOR_W] > 0.0f ? cfg[SV_S_PRIOR_W] * relative_rms(x, LM_PASS, inv) : 0.0f;
}

/* Harmonic modes: m = 2, 4, ... (spectral) or m = 0, 1 (diffuse). */
SV_FN int first_m(int mode) { return mode == MODE_SPECTRAL ? 2 : 0; }
SV_FN int step_m(int mode) { return mode == MODE_SPECTRAL ? 2 : 1; }
SV_FN int last_m(int mode, int n) { return mode == MODE_SPECTRAL ? n / 2 : 1; }

SV_FN float cost_harmonic(int mode, const float *x, LM_ARGS, float inv)
{
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    float ax = exp(x[IQ(SV_Q_LAX)]), ay = exp(x[IQ(SV_Q_LAY)]), pe = x_p(x);
    sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
    float ig = sv_ndf_norm(SV_DIST, pe), lam_o = sv_smith_lambda(SV_DIST, f, o, ax, ay);
    float cost = 0.0f;
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        float wdr[HMAX], wdi[HMAX], wsr[HMAX], wsi[HMAX];
        float s = inv / (float)n;
        for (int h = 0; h < HMAX; h++)
            wdr[h] = wdi[h] = wsr[h] = wsi[h] = 0.0f;
        for (int j = 0; j < n; j++) {
            float4 l = lights[k0 + j];
            sv_weights w = sv_shade_nl(SV_DIST, f, sv_v3(l.x, l.y, l.z), o, ax, ay, pe, ig, lam_o);
            for (int m = first_m(mode), h = 0; m <= last_m(mode, n); m += step_m(mode), h++) {
                float2 t = twiddle[toff + m * n + j];
                wdr[h] += w.wd * t.x;
                wdi[h] += w.wd * t.y;
                wsr[h] += w.ws * t.x;
                wsi[h] += w.ws * t.y;
            }
        }
        for (int m = first_m(mode), h = 0; m <= last_m(mode, n); m += step_m(mode), h++) {
            for (int c = 0; c < SV_NCH; c++) {
                float2 cm = spectra[((h0 + m) * SV_NCH + c) * npix + p];
                float er = (x[IKD(c)] * wdr[h] + KS(x, c) * wsr[h] - cm.x) * s;
                float ei = (x[IKD(c)] * wdi[h] + KS(x, c) * wsi[h] - cm.y) * s;
                cost += er * er + ei * ei;
            }
        }
    }
    return cost;
}

SV_FN float lm_cost(int mode, const float *x, LM_ARGS, float inv, float pw)
{
    int rows;
    float cost = mode == MODE_FULL ? cost_full(x, LM_PASS, inv, &rows)
                                   : cost_harmonic(mode, x, LM_PASS, inv);
    if (pw > 0.0f && mode != MODE_DIFFUSE) {
        float e = prior_residual(x, pw, cfg);
        cost += e * e;
    }
    return cost;
}

/* ---- normal equations (model_dual.h, exact derivatives) ------------------ */

/* One residual row e with derivatives jd (kd_c), js (ks_c), jq (q): adds its
 * outer product to the upper triangle of A and e J to g. */
/* The normal equations J^T J, J^T e have a block structure: kd_c and ks_c
 * meet only their own channel and the shared unknowns q.  The blocks are
 * accumulated in fixed places (which the compiler keeps in registers, where
 * index lists into A would go through memory) and go into A once. */
typedef struct {
    float aqq[SV_NQ][SV_NQ], gq[SV_NQ];
    float add[SV_NCH], ads[SV_NCH], ass[SV_NCH], gd[SV_NCH], gs[SV_NCH];
    float adq[SV_NCH][SV_NQ], asq[SV_NCH][SV_NQ];
} normal_acc;

SV_FN void acc_zero(normal_acc *n)
{
    for (int a = 0; a < SV_NQ; a++) {
        n->gq[a] = 0.0f;
        for (int b = 0; b < SV_NQ; b++)
            n->aqq[a][b] = 0.0f;
    }
    for (int c = 0; c < SV_NCH; c++) {
        n->add[c] = n->ads[c] = n->ass[c] = n->gd[c] = n->gs[c] = 0.0f;
        for (int a = 0; a < SV_NQ; a++)
            n->adq[c][a] = n->asq[c][a] = 0.0f;
    }
}

/* One residual e of channel c, with its derivatives by kd_c, log ks_c, q. */
SV_FN void acc_row(normal_acc *n, int c, float e, float jd, float js, const sv_real *jq)
{
    n->gd[c] += jd * e;
    n->gs[c] += js * e;
    n->add[c] += jd * jd;
    n->ads[c] += jd * js;
    n->ass[c] += js * js;
    for (int a = 0; a < SV_NQ; a++) {
        n->gq[a] += jq[a] * e;
        n->adq[c][a] += jd * jq[a];
        n->asq[c][a] += js * jq[a];
        for (int b = a; b < SV_NQ; b++)
            n->aqq[a][b] += jq[a] * jq[b];
    }
}

/* Adds the blocks to A (upper triangle, row-major NP x NP) and g. */
SV_FN void acc_store(const normal_acc *n, float *A, float *g)
{
    for (int c = 0; c < SV_NCH; c++) {
        g[IKD(c)] += n->gd[c];
        g[IKS(c)] += n->gs[c];
        A[IKD(c) * NP + IKD(c)] += n->add[c];
        A[IKD(c) * NP + IKS(c)] += n->ads[c];
        A[IKS(c) * NP + IKS(c)] += n->ass[c];
        for (int a = 0; a < SV_NQ; a++) {
            A[IKD(c) * NP + IQ(a)] += n->adq[c][a];
            A[IKS(c) * NP + IQ(a)] += n->asq[c][a];
        }
    }
    for (int a = 0; a < SV_NQ; a++) {
        g[IQ(a)] += n->gq[a];
        for (int b = a; b < SV_NQ; b++)
            A[IQ(a) * NP + IQ(b)] += n->aqq[a][b];
    }
}

SV_FN void q_of(const float *x, sv_real *q)
{
    for (int j = 0; j < SV_NQ; j++)
        q[j] = x[IQ(j)];
}

SV_FN void normal_full(const float *x, LM_ARGS, float inv, float *A, float *g)
{
    sv_real q[SV_NQ], jq[SV_NQ];
    sv_dpix px;
    normal_acc n;
    acc_zero(&n);
    q_of(x, q);
    px = sv_dpix_make(SV_DIST, q);
    for (int k = 0; k < nimages; k++) {
        float4 l = lights[k];
        sv_dweights w = sv_dshade(SV_DIST, &px, l.x, l.y, l.z);
        uchar mk = mask[k * npix + p];
        for (int c = 0; c < SV_NCH; c++) {
            if ((mk >> c) & 1)
                continue;
            float ks = KS(x, c);
            float e = (w.wd.v * x[IKD(c)] + w.ws.v * ks - samples[(k * SV_NCH + c) * npix + p]) * inv;
            for (int j = 0; j < SV_NQ; j++)
                jq[j] = (x[IKD(c)] * w.wd.d[j] + ks * w.ws.d[j]) * inv;
            acc_row(&n, c, e, w.wd.v * inv, w.ws.v * ks * inv, jq);
        }
    }
    acc_store(&n, A, g);
}

SV_FN void normal_harmonic(int mode, const float *x, LM_ARGS, float inv, float *A, float *g)
{
    sv_real q[SV_NQ], jq[SV_NQ];
    sv_dpix px;
    normal_acc acc;
    acc_zero(&acc);
    q_of(x, q);
    px = sv_dpix_make(SV_DIST, q);
    for (int r = 0; r < nrings; r++) {
        int4 ring = rings[r];
        int n = ring.x, k0 = ring.y, toff = ring.z, h0 = ring.w;
        sv_dual wdr[HMAX], wdi[HMAX], wsr[HMAX], wsi[HMAX];
        float s = inv / (float)n;
        for (int h = 0; h < HMAX; h++)
            wdr[h] = wdi[h] = wsr[h] = wsi[h] = d_const(0);
        for (int j = 0; j < n; j++) {
            float4 l = lights[k0 + j];
            sv_dweights w = sv_dshade(SV_DIST, &px, l.x, l.y, l.z);
            for (int m = first_m(mode), h = 0; m <= last_m(mode, n); m += step_m(mode), h++) {
                float2 t = twiddle[toff + m * n + j];
                wdr[h] = d_add(wdr[h], d_scale(w.wd, t.x));
                wdi[h] = d_add(wdi[h], d_scale(w.wd, t.y));
                wsr[h] = d_add(wsr[h], d_scale(w.ws, t.x));
                wsi[h] = d_add(wsi[h], d_scale(w.ws, t.y));
            }
        }
        for (int m = first_m(mode), h = 0; m <= last_m(mode, n); m += step_m(mode), h++) {
            for (int c = 0; c < SV_NCH; c++) {
                float2 cm = spectra[((h0 + m) * SV_NCH + c) * npix + p];
                float kd = x[IKD(c)], ks = KS(x, c);
                float er = (kd * wdr[h].v + ks * wsr[h].v - cm.x) * s;
                float ei = (kd * wdi[h].v + ks * wsi[h].v - cm.y) * s;
                for (int j = 0; j < SV_NQ; j++)
                    jq[j] = (kd * wdr[h].d[j] + ks * wsr[h].d[j]) * s;
                acc_row(&acc, c, er, wdr[h].v * s, wsr[h].v * ks * s, jq);
                for (int j = 0; j < SV_NQ; j++)
                    jq[j] = (kd * wdi[h].d[j] + ks * wsi[h].d[j]) * s;
                acc_row(&acc, c, ei, wdi[h].v * s, wsi[h].v * ks * s, jq);
            }
        }
    }
    acc_store(&acc, A, g);
}

SV_FN void lm_normal(int mode, const float *x, LM_ARGS, float inv, float pw, float *A, float *g)
{
    for (int i = 0; i < NP * NP; i++)
        A[i] = 0.0f;
    for (int i = 0; i < NP; i++)
        g[i] = 0.0f;
    if (mode == MODE_FULL)
        normal_full(x, LM_PASS, inv, A, g);
    else
        normal_harmonic(mode, x, LM_PASS, inv, A, g);
    if (pw > 0.0f && mode != MODE_DIFFUSE) {
        float w = pw, e = prior_residual(x, pw, cfg);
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
 * (row-major NP x NP); the factor L goes to the lower triangle. */
SV_FN int cholesky(float *M)
{
    for (int j = 0; j < NP; j++) {
        float d = M[j * NP + j];
        for (int k = 0; k < j; k++)
            d -= M[j * NP + k] * M[j * NP + k];
        if (!(d > 0.0f))
            return -1;
        d = sqrt(d);
        M[j * NP + j] = d;
        for (int i = j + 1; i < NP; i++) {
            float s = M[j * NP + i];   /* upper triangle holds A[j][i] */
            for (int k = 0; k < j; k++)
                s -= M[i * NP + k] * M[j * NP + k];
            M[i * NP + j] = s / d;
        }
    }
    return 0;
}

SV_FN void cholesky_solve(const float *L, float *b)
{
    for (int i = 0; i < NP; i++) {
        float s = b[i];
        for (int k = 0; k < i; k++)
            s -= L[i * NP + k] * b[k];
        b[i] = s / L[i * NP + i];
    }
    for (int i = NP - 1; i >= 0; i--) {
        float s = b[i];
        for (int k = i + 1; k < NP; k++)
            s -= L[k * NP + i] * b[k];
        b[i] = s / L[i * NP + i];
    }
}

/* Unknown i sits on a bound and the descent direction (-g) points out of
 * the box: it stays where it is for this step (a projected step would only
 * stall there). */
SV_FN int frozen(int i, const float *x, const float *g, __global const float *cfg)
{
    const float eps = 1e-5f;
    float lo, hi;
    if (i < SV_NCH) {
        lo = 0.0f;
        hi = 1e30f;
    } else if (i < 2 * SV_NCH) {
        lo = LKS_MIN;
        hi = 5.0f;
    } else if (i == IQ(SV_Q_LAX) || i == IQ(SV_Q_LAY)) {
        lo = log(cfg[SV_S_ALPHA_MIN]);
        hi = 0.0f;
#if SV_NQ > 5
    } else if (i == IQ(SV_Q_LP)) {
        lo = log(0.2f);
        hi = log(3.0f);
#endif
    } else if (i == IQ(SV_Q_GX) || i == IQ(SV_Q_GY)) {
        float gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)], gmax = tan(cfg[SV_S_THETA_MAX]);
        /* on the cone of theta_max, with -g pointing outwards */
        return gx * gx + gy * gy >= gmax * gmax * (1.0f - 1e-4f) &&
               -(g[IQ(SV_Q_GX)] * gx + g[IQ(SV_Q_GY)] * gy) > 0.0f;
    } else {
        return 0;
    }
    return (x[i] <= lo + eps && g[i] > 0.0f) || (x[i] >= hi - eps && g[i] < 0.0f);
}

/* Solves (A + lambda diag(A)) d = -g on the mode's active unknowns, in
 * Jacobi-scaled form (unit diagonal) so that float Cholesky copes with
 * unknowns of very different scales. */
SV_FN int damped_step(int mode, const float *x, const float *A, const float *g, float lambda,
                      __global const float *cfg, float *d)
{
    float M[NP * NP], sc[NP];
    int act[NP];
    float trace = 0.0f;
    for (int i = 0; i < NP; i++) {
        act[i] = is_active(mode, i) && !frozen(i, x, g, cfg);
        trace += act[i] ? A[i * NP + i] : 0.0f;
    }
    trace = fmax(trace / (float)NP, 1e-30f);
    for (int i = 0; i < NP; i++)
        sc[i] = act[i] ? 1.0f / sqrt(A[i * NP + i] + 1e-6f * trace) : 0.0f;
    for (int i = 0; i < NP; i++) {
        for (int j = i; j < NP; j++)
            M[i * NP + j] = act[i] && act[j] ? A[i * NP + j] * sc[i] * sc[j] : (i == j ? 1.0f : 0.0f);
        if (act[i])
            M[i * NP + i] += lambda;   /* diag(A) is 1 after scaling (near enough) */
        d[i] = -g[i] * sc[i];
    }
    if (cholesky(M))
        return -1;
    cholesky_solve(M, d);
    for (int i = 0; i < NP; i++)
        d[i] *= sc[i];
    return 0;
}

/* Runs LM from x (updated in place); returns the final cost.  *converged is
 * 0 when the iteration limit ended it. */
SV_FN float lm_run_n(int mode, float *x, LM_ARGS, float inv, float pw, int *converged, int max_iter)
{
    float A[NP * NP], g[NP], d[NP], xt[NP];
    const float tol = cfg[SV_S_TOL];
    /* an accepted step gaining less than this ends the run: the full fit
     * needs its minimum, the staged fits (which only start it) do not, and
     * on one ring they would crawl along the ridge to the iteration limit */
    const float stop = mode == MODE_FULL ? 0.1f * tol : cfg[SV_S_STAGED_TOL];
    float lambda = 1e-3f, nu = 2.0f;
    float cost;
    project(x, cfg);
    cost = lm_cost(mode, x, LM_PASS, inv, pw);
    lm_normal(mode, x, LM_PASS, inv, pw, A, g);
    *converged = 0;
    for (int it = 0; it < max_iter; it++) {
        if (damped_step(mode, x, A, g, lambda, cfg, d)) {
            lambda *= 10.0f;
            continue;
        }
        /* decrease the linear model predicts for the free step */
        float pred = 0.0f;
        for (int i = 0; i < NP; i++) {
            float ad = 0.0f;
            for (int j = 0; j < NP; j++)
                ad += (i <= j ? A[i * NP + j] : A[j * NP + i]) * d[j];
            pred -= 2.0f * d[i] * g[i] + d[i] * ad;
        }
        for (int i = 0; i < NP; i++)
            xt[i] = x[i] + d[i];
        project(xt, cfg);
        if (pred <= tol * cost && lambda < 1e-2f) {
            *converged = 1;   /* a near-Gauss-Newton step promises nothing more: a minimum */
            break;
        }
        float ct = lm_cost(mode, xt, LM_PASS, inv, pw);
        if (ct < cost) {
            float rho = fmin((cost - ct) / pred, 1.0f), t = 2.0f * rho - 1.0f;
            for (int i = 0; i < NP; i++)
                x[i] = xt[i];
            float rel = (cost - ct) / fmax(cost, 1e-30f);
            cost = ct;
            lambda *= fmax(1.0f / 3.0f, 1.0f - t * t * t);
            lambda = fmax(lambda, 1e-9f);
            nu = 2.0f;
            if (rel < stop || cost < 1e-14f) {
                *converged = 1;
                break;
            }
            lm_normal(mode, x, LM_PASS, inv, pw, A, g);
        } else {
            lambda *= nu;
            nu *= 2.0f;
            if (lambda > 1e7f) {
                *converged = 1;   /* no step along the damped gradient helps: a minimum */
                break;
            }
        }
    }
    return cost;
}

SV_FN float lm_run(int mode, float *x, LM_ARGS, float inv, float pw, int *converged)
{
    return lm_run_n(mode, x, LM_PASS, inv, pw, converged, (int)cfg[SV_S_MAX_ITER]);
}

/* ---- kernels --------------------------------------------------------------- */

__kernel void sv_lm_spectral(LM_KARGS, int use_normal, __global float *params)
{
    float x[NP];
    int conv;
    int p = get_global_id(0);
    if (p >= npix || (mask[p] & SV_MASK_BACKGROUND))
        return;
    load_x(params, npix, p, x);
    float gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)];
    float inv = 1.0f / pixel_scale(samples, mask, nimages, npix, p);
    if (!use_normal)
        x[IQ(SV_Q_GX)] = x[IQ(SV_Q_GY)] = 0.0f;   /* MODEL.md step 3: n = z */
    lm_run(MODE_SPECTRAL, x, LM_PASS, inv, 0.0f, &conv);
    x[IQ(SV_Q_GX)] = gx;
    x[IQ(SV_Q_GY)] = gy;
    store_x(params, npix, p, x);
}

__kernel void sv_lm_diffuse(LM_KARGS, __global float *params)
{
    float x[NP];
    int conv;
    int p = get_global_id(0);
    if (p >= npix || (mask[p] & SV_MASK_BACKGROUND))
        return;
    load_x(params, npix, p, x);
    lm_run(MODE_DIFFUSE, x, LM_PASS, 1.0f / pixel_scale(samples, mask, nimages, npix, p), 0.0f, &conv);
    store_x(params, npix, p, x);
}

/* Standard errors from the data alone (no prior): Cov = s^2 (J^T J)^-1 with
 * s^2 = cost / (rows - unknowns); var[] gets the diagonal, *cov_gxy the
 * slopes' covariance.  Returns 1 where J^T J is singular. */
SV_FN int covariance(const float *x, LM_ARGS, float inv, float *var, float *cov_gxy,
                     float *cov_lxy, int *rows, float *data_cost)
{
    float A[NP * NP], g[NP], M[NP * NP], sc[NP];
    int singular = 0;
    *data_cost = cost_full(x, LM_PASS, inv, rows);
    lm_normal(MODE_FULL, x, LM_PASS, inv, 0.0f, A, g);
    float s2 = *data_cost / (float)max(*rows - NP, 1);
    *cov_gxy = *cov_lxy = 0.0f;
    /* (J^T J)^-1 in Jacobi-scaled form: unit diagonal keeps float Cholesky
     * meaningful when unknowns differ by orders of magnitude */
    for (int i = 0; i < NP; i++)
        sc[i] = A[i * NP + i] > 0.0f ? 1.0f / sqrt(A[i * NP + i]) : 0.0f;
    for (int i = 0; i < NP; i++)
        for (int j = i; j < NP; j++)
            M[i * NP + j] = i == j ? 1.0f + 1e-7f : A[i * NP + j] * sc[i] * sc[j];
    for (int i = 0; i < NP; i++)
        singular |= sc[i] == 0.0f;
    if (singular || cholesky(M))
        return 1;
    for (int i = 0; i < NP; i++) {
        float e[NP];
        for (int k = 0; k < NP; k++)
            e[k] = k == i ? 1.0f : 0.0f;
        cholesky_solve(M, e);
        var[i] = fmax(e[i], 0.0f) * sc[i] * sc[i] * s2;
        if (i == IQ(SV_Q_GX))
            *cov_gxy = e[IQ(SV_Q_GY)] * sc[IQ(SV_Q_GX)] * sc[IQ(SV_Q_GY)] * s2;
        if (i == IQ(SV_Q_LAX))
            *cov_lxy = e[IQ(SV_Q_LAY)] * sc[IQ(SV_Q_LAX)] * sc[IQ(SV_Q_LAY)] * s2;
    }
    return 0;
}

/* kd and ks of every channel that fit the data best for the geometry and
 * lobe in x (linfit.h), written into x; returns the relative cost. */
SV_FN float linear_fit(float *x, LM_ARGS, float inv)
{
    float kd[SV_NCH], ks[SV_NCH];
    sv_frame f = sv_make_frame_slopes(x[IQ(SV_Q_PHIA)], x[IQ(SV_Q_GX)], x[IQ(SV_Q_GY)]);
    float cost = sv_linear_kdks(samples, mask, lights, nimages, npix, p, f, exp(x[IQ(SV_Q_LAX)]),
                                exp(x[IQ(SV_Q_LAY)]), x_p(x), kd, ks);
    for (int c = 0; c < SV_NCH; c++) {
        x[IKD(c)] = kd[c];
        x[IKS(c)] = log(fmax(ks[c], exp(LKS_MIN)));
    }
    return cost * inv * inv;
}

/* The last resort of a doubtful pixel: the best points of a coarse grid
 * over the lobe's axis (every 15 degrees), both roughnesses (0.05 to 1)
 * and the normal (upright, and tilted by a third and two thirds of
 * theta_max in eight directions), kd and ks fitted linearly at each.  A few
 * thousand cheap evaluations, paid only where every other start ended with
 * a residual above the retry level.  Returns in gq[k] the q of the
 * GRID_KEEP best points, best first (the linear kd, ks are refitted when
 * a start is made from one). */
#define GRID_KEEP 3
SV_FN void grid_search(const float *x, LM_ARGS, float inv, float gq[GRID_KEEP][SV_NQ])
{
    const float al[6] = {0.05f, 0.1f, 0.2f, 0.4f, 0.7f, 1.0f};
    float xt[NP], gc[GRID_KEEP];
    float gmax = tan(cfg[SV_S_THETA_MAX]);
    for (int i = 0; i < NP; i++)
        xt[i] = x[i];
#if SV_NQ > 5
    xt[IQ(SV_Q_LP)] = 0.0f;   /* the grid at p = 1: the fit's p may sit in a wrong basin */
#endif
    for (int k = 0; k < GRID_KEEP; k++) {
        gc[k] = INFINITY;
        for (int j = 0; j < SV_NQ; j++)
            gq[k][j] = x[IQ(j)];
    }
    for (int nd = 0; nd < 17; nd++) {
        float g = nd == 0 ? 0.0f : (nd <= 8 ? gmax / 3.0f : 2.0f * gmax / 3.0f);
        float az = 0.25f * SV_PI * (float)(nd % 8);
        xt[IQ(SV_Q_GX)] = g * cos(az);
        xt[IQ(SV_Q_GY)] = g * sin(az);
        for (int a = 0; a < 12; a++) {
            xt[IQ(SV_Q_PHIA)] = (float)a * SV_PI / 12.0f;
            for (int ix = 0; ix < 6; ix++) {
                for (int iy = 0; iy <= ix; iy++) {
                    xt[IQ(SV_Q_LAX)] = log(fmax(al[ix], cfg[SV_S_ALPHA_MIN]));
                    xt[IQ(SV_Q_LAY)] = log(fmax(al[iy], cfg[SV_S_ALPHA_MIN]));
                    float c = linear_fit(xt, LM_PASS, inv);
                    int k = GRID_KEEP;
                    while (k > 0 && c < gc[k - 1])
                        k--;
                    if (k == GRID_KEEP)
                        continue;
                    for (int m = GRID_KEEP - 1; m > k; m--) {
                        gc[m] = gc[m - 1];
                        for (int j = 0; j < SV_NQ; j++)
                            gq[m][j] = gq[m - 1][j];
                    }
                    gc[k] = c;
                    for (int j = 0; j < SV_NQ; j++)
                        gq[k][j] = xt[IQ(j)];
                }
            }
        }
    }
}

/* The starts of the full fit, in the order they are tried (docs/fit.md,
 * "Starts").  Each is one LM run from its own xs; they all go through one
 * call of lm_run_n in sv_lm_full, because compilers that inline every call
 * (Mesa's rusticl, GPU compilers) would otherwise build a copy of the whole
 * solver per start. */
#define S_PRIMARY 0                 /* the staged values, in place */
#define S_TURN 1                    /* doubtful: phi_a + 90 degrees */
#define S_EST 2                     /*           the raw Fourier estimate */
#define S_TILT 3                    /* still doubtful: 3 lobes x 9 normals */
#define S_PEXP (S_TILT + 27)        /* still doubtful, exppow: p = 0.5, 1, 2 */
#define S_GRID (S_PEXP + 3)         /* still doubtful: the grid's best points */
#define S_RIDGE (S_GRID + GRID_KEEP)/* one ring: 4x rougher, 4x sharper (trial) */
#define S_RULE (S_RIDGE + 2)        /* the one-ring rule, in place */
#define S_END (S_RULE + 1)

/* The first start from s on that applies to this pixel, set up in xs;
 * returns its number, or S_END.  x is the best so far, x0 the staged values;
 * the "doubtful" tests are made once, where a block of starts begins.
 * *trial > 0: the start gets that many iterations first and goes on only
 * when below the best cost by then.  *in_place: the result replaces x
 * whatever its cost.  *pws: the prior's weight for this run.  Written as
 * straight-line tests, with no break, continue or early return: Mesa's
 * rusticl (22.3) lost work-items in a loop of that kind (docs/compare.md). */
SV_FN int plan_start(int s, int more_starts, const float *x, const float *x0,
                     __global const float *estimate, float *xs, float *xb,
                     float gq[GRID_KEEP][SV_NQ], int *trial, int *in_place, float *pws,
                     LM_ARGS, float inv)
{
    int refit = 0;
    *trial = 0;
    *in_place = 0;
    *pws = 0.0f;   /* the starts compete on the data alone */

    /* which start applies: a block whose test fails is skipped (exppow's
     * only to the grid's test, which then fails too: the same x) */
    int block = s == S_TURN || s == S_TILT || s == S_PEXP || s == S_GRID;
    int sure = !(more_starts && block && relative_rms(x, LM_PASS, inv) > cfg[SV_S_RETRY]);
    if (s > S_PRIMARY && s < S_RIDGE && !more_starts)
        s = S_RIDGE;
    if ((s == S_TURN || s == S_TILT) && sure)
        s = S_RIDGE;
#if SV_NQ > 5
    if (s == S_PEXP && sure)
        s = S_GRID;
#else
    if (s == S_PEXP)
        s = S_GRID;
#endif
    if (s == S_GRID && sure)
        s = S_RIDGE;
    if (s >= S_RIDGE && s < S_RULE && (nrings != 1 || !more_starts))
        s = S_RULE;
    float pw = s == S_RULE ? prior_weight(x, LM_PASS, inv) : 0.0f;
    if (s == S_RULE && pw <= 0.0f)
        s = S_END;

    if (s == S_PRIMARY || s == S_RULE) {
        for (int i = 0; i < NP; i++)
            xs[i] = x[i];
        *pws = pw;
        *in_place = 1;
    } else if (s == S_TURN) {
        for (int i = 0; i < NP; i++)
            xs[i] = x0[i];
        xs[IQ(SV_Q_PHIA)] += 0.5f * SV_PI;
    } else if (s == S_EST) {
        load_x(estimate, npix, p, xs);
    } else if (s < S_PEXP) {
        /* tilted normals, with the best lobe so far and with the
         * estimate's (a wrong normal can bend the lobe out of shape) */
        int lobe = (s - S_TILT) / 9, dir = (s - S_TILT) % 9;
        float gl = tan((lobe == 2 ? 0.8f : 0.5f) * cfg[SV_S_THETA_MAX]);
        if (lobe)
            load_x(estimate, npix, p, xs);
        else
            for (int i = 0; i < NP; i++)
                xs[i] = x[i];
        xs[IQ(SV_Q_GX)] = dir < 8 ? gl * cos(0.25f * SV_PI * (float)dir) : 0.0f;
        xs[IQ(SV_Q_GY)] = dir < 8 ? gl * sin(0.25f * SV_PI * (float)dir) : 0.0f;
    } else if (s < S_GRID) {
#if SV_NQ > 5
        /* exppow: the shape exponent can take a start to a basin of its
         * own; the best lobe so far with p = 0.5, 1 and 2 */
        if (s == S_PEXP)
            for (int i = 0; i < NP; i++)
                xb[i] = x[i];
        for (int i = 0; i < NP; i++)
            xs[i] = xb[i];
        xs[IQ(SV_Q_LP)] = log(s == S_PEXP ? 0.5f : (s == S_PEXP + 1 ? 1.0f : 2.0f));
        refit = 1;
#endif
    } else if (s < S_RIDGE) {
        if (s == S_GRID)
            grid_search(x, LM_PASS, inv, gq);
        for (int i = 0; i < NP; i++)
            xs[i] = x[i];
        for (int j = 0; j < SV_NQ; j++)
            xs[IQ(j)] = gq[s - S_GRID][j];
        refit = 1;
    } else if (s < S_RULE) {
        /* One ring leaves a ridge along which the cost is nearly flat and
         * LM crawls: also start from the lobe four times rougher and four
         * times sharper, with kd and ks refitted linearly there (which puts
         * the start on the ridge, so LM has less to crawl), and keep the
         * lowest cost: the data's own minimum on the ridge is found rather
         * than the end the Fourier start happened to pick.  A start that
         * cannot win is dropped early. */
        for (int i = 0; i < NP; i++)
            xs[i] = x[i];
        xs[IQ(SV_Q_LAX)] += (s == S_RIDGE ? -1.0f : 1.0f) * log(4.0f);
        xs[IQ(SV_Q_LAY)] += (s == S_RIDGE ? -1.0f : 1.0f) * log(4.0f);
        project(xs, cfg);
        refit = 1;
        *trial = RIDGE_ITER;
    }
    if (refit)
        linear_fit(xs, LM_PASS, inv);
    return s;
}

/* The full fit from the staged values.  With more_starts (the first loop):
 * where its relative RMS residual is above the retry level (a cheap sign of
 * a wrong basin), also from the same with the lobe's long axis turned by 90
 * degrees and from the Fourier estimate, then, if still doubtful, from
 * tilted normals with two lobes, exppow's shapes and a coarse grid; on
 * one-ring captures always from the lobe four times rougher and sharper.
 * The lowest cost on the data wins; then the one-ring rule, the standard
 * errors and the flags. */
__kernel void sv_lm_full(LM_KARGS, int more_starts, __global const float *estimate,
                         __global float *params, __global uint *flags)
{
    float x[NP], x0[NP], xs[NP], xb[NP], gq[GRID_KEEP][SV_NQ];
    float cost = INFINITY, pws = 0.0f;
    int conv = 0, rows, trial = 0, in_place = 0;
    int p = get_global_id(0);
    if (p >= npix || (mask[p] & SV_MASK_BACKGROUND))
        return;
    float inv = 1.0f / pixel_scale(samples, mask, nimages, npix, p);
    load_x(params, npix, p, x);
    for (int i = 0; i < NP; i++)
        x0[i] = x[i];
    /* plan: a new start is due; else the trial start in xs goes on */
    for (int s = S_PRIMARY, plan = 1; s < S_END;) {
        if (plan)
            s = plan_start(s, more_starts, x, x0, estimate, xs, xb, gq, &trial, &in_place, &pws,
                           LM_PASS, inv);
        if (s < S_END) {
            /* the one call of the solver (see S_PRIMARY) */
            int c;
            float cs = lm_run_n(MODE_FULL, xs, LM_PASS, inv, pws, &c,
                                trial > 0 && plan ? trial : (int)cfg[SV_S_MAX_ITER]);
            if (trial > 0 && plan && cs < cost && !c) {
                plan = 0;   /* a trial start below the best: on to convergence */
            } else {
                plan = 1;
                if (in_place || cs < cost) {
                    cost = cs;
                    conv = c;
                    for (int i = 0; i < NP; i++)
                        x[i] = xs[i];
                }
                s++;
            }
        }
    }

    float var[NP], cov_gxy, cov_lxy, data_cost;
    int singular = covariance(x, LM_PASS, inv, var, &cov_gxy, &cov_lxy, &rows, &data_cost);
    const float big = 1e3f;   /* "unknown", finite so that maps stay finite */
    float ax = exp(x[IQ(SV_Q_LAX)]), ay = exp(x[IQ(SV_Q_LAY)]);
    float gx = x[IQ(SV_Q_GX)], gy = x[IQ(SV_Q_GY)], g2 = gx * gx + gy * gy;
    float sig_ax = singular ? big : fmin(ax * sqrt(var[IQ(SV_Q_LAX)]), big);
    float sig_ay = singular ? big : fmin(ay * sqrt(var[IQ(SV_Q_LAY)]), big);
    float sig_phia = singular ? big : fmin(sqrt(var[IQ(SV_Q_PHIA)]), big);
    float sig_n = big, sig_p = 0.0f;
    if (!singular) {
        /* radial and tangential parts of the slope's covariance */
        float gl = sqrt(g2), ux = gl > 0.0f ? gx / gl : 1.0f, uy = gl > 0.0f ? gy / gl : 0.0f;
        float vxx = var[IQ(SV_Q_GX)], vyy = var[IQ(SV_Q_GY)];
        float vr = ux * ux * vxx + 2.0f * ux * uy * cov_gxy + uy * uy * vyy;
        float vt = uy * uy * vxx - 2.0f * ux * uy * cov_gxy + ux * ux * vyy;
        sig_n = fmin(sqrt(fmax(vr, 0.0f) / ((1.0f + g2) * (1.0f + g2)) + fmax(vt, 0.0f) / (1.0f + g2)), big);
#if SV_NQ > 5
        sig_p = fmin(x_p(x) * sqrt(var[IQ(SV_Q_LP)]), big);
#endif
    }

    /* flags */
    uint flag = flags[p] & (SV_FLAG_MASKED | SV_FLAG_NO_SIGNAL);
    float lmin = log(cfg[SV_S_ALPHA_MIN]), gmax = tan(cfg[SV_S_THETA_MAX]);
    if (!conv)
        flag |= SV_FLAG_NOT_CONVERGED;
    if (x[IQ(SV_Q_LAX)] <= lmin + 1e-4f || x[IQ(SV_Q_LAY)] <= lmin + 1e-4f ||
        x[IQ(SV_Q_LAX)] >= -1e-4f || x[IQ(SV_Q_LAY)] >= -1e-4f || g2 >= gmax * gmax * 0.999f)
        flag |= SV_FLAG_AT_BOUND;
    if (singular || fmax(sig_ax / ax, sig_ay / ay) > 0.1f)
        flag |= SV_FLAG_ILL_DETERMINED;
    if (rows < NP)
        flag |= SV_FLAG_TOO_FEW_SAMPLES;

    store_x(params, npix, p, x);
    /* canonical form: alpha_x >= alpha_y along phi_a (exact tangent rule) */
    {
        float cax = ax, cay = ay;
        float tn = params[SV_P_THN * npix + p], pn = params[SV_P_PHIN * npix + p];
        float pa = sv_canonicalize(&cax, &cay, x[IQ(SV_Q_PHIA)], tn, pn);
        if (cax != ax) {
            float t = sig_ax;
            sig_ax = sig_ay;
            sig_ay = t;
        }
        params[SV_P_AX * npix + p] = cax;
        params[SV_P_AY * npix + p] = cay;
        params[SV_P_PHIA * npix + p] = pa;
        /* isotropic: the lobe is round within 5%, or its anisotropy
         * log(alpha_x / alpha_y) is within two standard errors of none
         * (the capture cannot tell it from a round lobe) */
        float sd_lr = singular ? 1e3f
                               : sqrt(fmax(var[IQ(SV_Q_LAX)] + var[IQ(SV_Q_LAY)] - 2.0f * cov_lxy, 0.0f));
        if (cax < 1.05f * cay || log(cax / cay) < 2.0f * sd_lr)
            flag |= SV_FLAG_ISOTROPIC;
    }
    params[SV_P_RESID * npix + p] = sqrt(data_cost / (float)max(rows, 1));
    params[SV_P_SIG_PHIA * npix + p] = sig_phia;
    params[SV_P_SIG_AX * npix + p] = sig_ax;
    params[SV_P_SIG_AY * npix + p] = sig_ay;
    for (int c = 0; c < 3; c++) {
        int cc = c < SV_NCH ? c : SV_NCH - 1;
        params[(SV_P_SIG_KS + c) * npix + p] =
            singular ? big : fmin(KS(x, cc) * sqrt(var[IKS(cc)]), big);
    }
    params[SV_P_SIG_N * npix + p] = sig_n;
    params[SV_P_SIG_P * npix + p] = sig_p;
    flags[p] = flag;
}
