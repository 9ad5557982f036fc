/* lm_solve.h: the fits' linear algebra (lm.cl): Cholesky, the damped
 * step with its bounds held, the covariance of the unknowns for the
 * standard errors, and the linear fit of kd and ks at a fixed lobe.  A
 * part of lm.cl, included there only, after lm_normal.h. */
#ifndef SV_LM_SOLVE_H
#define SV_LM_SOLVE_H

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

#endif
