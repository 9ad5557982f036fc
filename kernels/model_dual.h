/* model_dual.h: the model of model.h (MODEL.md) with exact derivatives with
 * respect to a pixel's nonlinear unknowns, for the Levenberg-Marquardt fit.
 *
 * Nonlinear unknowns q (the order of sv_dual.d[]):
 *   SV_Q_LAX  log alpha_x        SV_Q_LAY  log alpha_y
 *   SV_Q_PHIA phi_a              SV_Q_GX, SV_Q_GY  the normal's slopes:
 *                                  n = (gx, gy, 1) / sqrt(1 + gx^2 + gy^2)
 *   SV_Q_LP   log p (exppow only)
 * Slopes instead of (theta_n, phi_n) keep the Jacobian regular at theta_n = 0,
 * logs keep the roughness positive and its steps relative.  The linear
 * unknowns kd, ks stay outside: I_c = wd kd_c + ws ks_c. */
#ifndef SV_MODEL_DUAL_H
#define SV_MODEL_DUAL_H

#include "dual.h"

#define SV_Q_LAX 0
#define SV_Q_LAY 1
#define SV_Q_PHIA 2
#define SV_Q_GX 3
#define SV_Q_GY 4
#define SV_Q_LP 5

/* Everything that depends on the pixel but not on the light. */
typedef struct {
    sv_dvec3 n, t, b;
    sv_dual ax, ay, p, inv_gamma, lam_o, on;
    sv_dual inv_ax, inv_ay;   /* 1 / alpha: the lobe divides by them at every light */
} sv_dpix;

SV_FN sv_dual d_lambda(int dist, sv_dual vt, sv_dual vb, sv_dual vn, sv_dual ax, sv_dual ay)
{
    sv_dual a2 = d_div(d_add(d_sq(d_mul(vt, ax)), d_sq(d_mul(vb, ay))), d_sq(vn));
    if (dist == SV_DIST_GGX)
        return d_scale(d_addc(d_sqrt(d_addc(a2, 1)), -1), (sv_real)0.5);
    /* none where a2 = 0 or m >= 1.6 */
    {
        sv_dual m = d_inv(d_sqrt(a2));
        sv_dual m2 = d_mul(m, m);
        sv_dual num = d_add(d_addc(d_scale(m, (sv_real)-1.259), 1), d_scale(m2, (sv_real)0.396));
        sv_dual den = d_add(d_scale(m, (sv_real)3.535), d_scale(m2, (sv_real)2.181));
        return d_sel(a2.v > 0 && m.v < (sv_real)1.6, d_div(num, den), d_const(0));
    }
}

/* q[SV_NQ]: the unknowns above (q[SV_Q_LP] is read only for exppow). */
SV_FN sv_dpix sv_dpix_make(int dist, const sv_real *q)
{
    sv_dpix px;
    sv_dual phia = d_var(q[SV_Q_PHIA], SV_Q_PHIA);
    sv_dvec3 t0 = dv_make(d_cos(phia), d_sin(phia), d_const(0));
    px.n = dv_normalize(dv_make(d_var(q[SV_Q_GX], SV_Q_GX), d_var(q[SV_Q_GY], SV_Q_GY), d_const(1)));
    px.t = dv_normalize(dv_sub(t0, dv_scale(px.n, dv_dot(t0, px.n))));
    px.b = dv_cross(px.n, px.t);
    px.ax = d_exp(d_var(q[SV_Q_LAX], SV_Q_LAX));
    px.ay = d_exp(d_var(q[SV_Q_LAY], SV_Q_LAY));
#if SV_NQ > 5
    if (dist == SV_DIST_EXPPOW) {
        px.p = d_exp(d_var(q[SV_Q_LP], SV_Q_LP));
        sv_dual z = d_addc(d_inv(px.p), 1);
        sv_real g = tgamma(z.v);
        px.inv_gamma = d_inv(d_chain(z, g, g * sv_digamma(z.v)));
    } else
#endif
    {
        px.p = d_const(1);
        px.inv_gamma = d_const(1);
    }
    px.inv_ax = d_inv(px.ax);
    px.inv_ay = d_inv(px.ay);
    px.on = px.n.z;   /* o = (0, 0, 1) */
    px.lam_o = d_lambda(dist, px.t.z, px.b.z, px.on, px.ax, px.ay);
    return px;
}

typedef struct { sv_dual wd, ws; } sv_dweights;

/* The weights of kd and ks for light direction (ix, iy, iz), o = +z. */
SV_FN sv_dweights sv_dshade(int dist, const sv_dpix *px, sv_real ix, sv_real iy, sv_real iz)
{
    sv_dweights w;
    sv_dual ni = dv_dotc(px->n, ix, iy, iz);
    sv_rmask lit = ni.v > 0 && px->on.v > 0;
    {
        /* h = (i + o) hl with o = +z, so v.h = (v.i + v_z) hl: three dot
         * products with the light serve the half vector and the masking */
        sv_real hz = iz + 1;
        sv_real hl = 1 / sqrt(ix * ix + iy * iy + hz * hz);
        sv_dual ti = dv_dotc(px->t, ix, iy, iz), bi = dv_dotc(px->b, ix, iy, iz);
        sv_dual hn = d_scale(d_add(ni, px->n.z), hl);
        sv_dual ht = d_mul(d_scale(d_add(ti, px->t.z), hl), px->inv_ax);
        sv_dual hb = d_mul(d_scale(d_add(bi, px->b.z), hl), px->inv_ay);
        sv_dual hn2 = d_sq(hn);
        sv_dual x = d_div(d_add(d_sq(ht), d_sq(hb)), hn2);
        sv_dual norm = d_mul(d_mul(d_scale(px->ax, SV_PI), px->ay), d_sq(hn2));
        sv_dual D;
        if (dist == SV_DIST_GGX) {
            D = d_inv(d_mul(norm, d_sq(d_addc(x, 1))));
        } else if (dist == SV_DIST_BECKMANN) {
            D = d_div(d_exp(d_scale(x, -1)), norm);
        } else {
            x.v = fmax(x.v, (sv_real)1e-20);
            sv_dual xp = d_exp(d_mul(px->p, d_log(x)));
            D = d_mul(d_div(d_exp(d_scale(xp, -1)), norm), px->inv_gamma);
        }
        sv_dual lam_i = d_lambda(dist, ti, bi, ni, px->ax, px->ay);
        sv_dual G = d_inv(d_addc(d_add(lam_i, px->lam_o), 1));
        w.ws = d_sel(lit, d_div(d_mul(D, G), d_scale(px->on, 4)), d_const(0));
        w.wd = d_sel(lit, d_scale(ni, 1 / SV_PI), d_const(0));
    }
    return w;
}

#endif
