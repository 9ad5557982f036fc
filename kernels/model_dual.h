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
    sv_dual to, bo;   /* t.o and b.o (on: n.o): the view's share of each half vector */
    sv_dual inv_ax, inv_ay;   /* 1 / alpha: the lobe divides by them at every light */
    sv_real inv_on, q4, inv_norm;   /* 1 / n.o, 1 / (4 n.o), 1 / (pi alpha_x alpha_y) */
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

/* The pixel's frame and lobe from q (sv_dpix_make and sv_dpix_make_view
 * add the view). */
SV_FN sv_dpix sv_dpix_frame(int dist, const sv_real *q)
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
    px.inv_norm = (px.inv_ax.v * px.inv_ay.v) * (sv_real)(1 / SV_PI);
    return px;
}

/* The view's terms, once px.on, px.to and px.bo hold n.o, t.o and b.o. */
SV_FN void sv_dpix_view_terms(int dist, sv_dpix *px)
{
    px->inv_on = 1 / px->on.v;
    px->q4 = px->inv_on * (sv_real)0.25;
    px->lam_o = d_lambda(dist, px->to, px->bo, px->on, px->ax, px->ay);
}

/* q[SV_NQ]: the unknowns above (q[SV_Q_LP] is read only for exppow); the
 * view o = (0, 0, 1), MODEL.md's. */
SV_FN sv_dpix sv_dpix_make(int dist, const sv_real *q)
{
    sv_dpix px = sv_dpix_frame(dist, q);
    px.on = px.n.z;   /* o = (0, 0, 1) */
    px.to = px.t.z;
    px.bo = px.b.z;
    sv_dpix_view_terms(dist, &px);
    return px;
}

/* The same for the view (ox, oy, oz), a unit vector: a camera near the
 * sample sees each pixel from its own (camera_distance; docs/model.md, "A
 * near camera"). */
SV_FN sv_dual dv_dot_c(sv_dvec3 a, sv_real x, sv_real y, sv_real z)
{
    return d_add(d_add(d_scale(a.x, x), d_scale(a.y, y)), d_scale(a.z, z));
}

SV_FN sv_dpix sv_dpix_make_view(int dist, const sv_real *q, sv_real ox, sv_real oy, sv_real oz)
{
    sv_dpix px = sv_dpix_frame(dist, q);
    px.on = dv_dot_c(px.n, ox, oy, oz);
    px.to = dv_dot_c(px.t, ox, oy, oz);
    px.bo = dv_dot_c(px.b, ox, oy, oz);
    sv_dpix_view_terms(dist, &px);
    return px;
}

typedef struct { sv_dual wd, ws; } sv_dweights;

/* Smith Lambda as a function of a2 (d_lambda's), and its derivative by a2
 * in *dl. */
SV_FN sv_real sv_lambda_a2(int dist, sv_real a2, sv_real *dl)
{
    if (dist == SV_DIST_GGX) {
        sv_real s = sqrt(a2 + 1);
        *dl = (sv_real)0.25 / s;
        return (s - 1) * (sv_real)0.5;
    }
    {
        sv_real m = 1 / sqrt(a2), m2 = m * m;
        sv_real num = (m * (sv_real)-1.259 + 1) + m2 * (sv_real)0.396;
        sv_real den = m * (sv_real)3.535 + m2 * (sv_real)2.181;
        sv_real dnum = (sv_real)-1.259 + (sv_real)0.792 * m, dden = (sv_real)3.535 + (sv_real)4.362 * m;
        sv_rmask on = a2 > 0 && m < (sv_real)1.6;
        /* dm/da2 = -m^3 / 2 */
        *dl = on ? (dnum * den - num * dden) / (den * den) * ((sv_real)-0.5 * m2 * m) : (sv_real)0;
        return on ? num * (1 / den) : (sv_real)0;
    }
}

/* The weights of kd and ks for light direction (ix, iy, iz) and px's view
 * o (+z, or sv_dpix_make_view's), with their derivatives by q; hl = 1 /
 * |i + o| (for o = +z the same for every pixel, so a kernel computes it
 * once per light).  The pixel's frame, roughness and view term come
 * with derivatives (sv_dpix, dual numbers); this light's part is written
 * out by hand, backwards: the derivatives of ws by the handful of numbers it
 * is made of (n.i, t.i, b.i, the frame's z components, the roughness, the
 * view's Lambda, exppow's p), then through the pixel's duals to q.  That
 * is a third of the work of carrying five derivatives through every step
 * (tests/test_jacobian.c checks it against finite differences). */
SV_FN sv_dweights sv_dshade(int dist, const sv_dpix *px, sv_real ix, sv_real iy, sv_real iz,
                            sv_real hl)
{
    sv_dweights w;
    const sv_dvec3 *n = &px->n, *t = &px->t, *b = &px->b;
    sv_real ni = (n->x.v * ix + n->y.v * iy) + n->z.v * iz;
    sv_real ti = (t->x.v * ix + t->y.v * iy) + t->z.v * iz;
    sv_real bi = (b->x.v * ix + b->y.v * iy) + b->z.v * iz;
    sv_real ax = px->ax.v, ay = px->ay.v, iax = px->inv_ax.v, iay = px->inv_ay.v, on = px->on.v;
    sv_rmask lit = ni > 0 && on > 0;
    /* h = (i + o) hl, so v.h = (v.i + v.o) hl: three dot products with the
     * light serve the half vector and the masking (v.o is the pixel's).
     * Divisions are few (reciprocals of hn, ni, 1 + x and G, the pixel's
     * own in sv_dpix): a vector division costs a dozen multiplications. */
    sv_real hn = (ni + on) * hl, ihn = 1 / hn, ihn2 = ihn * ihn;
    sv_real ht = ((ti + px->to.v) * hl) * iax;
    sv_real hb = ((bi + px->bo.v) * hl) * iay;
    sv_real x = (ht * ht + hb * hb) * ihn2;
    sv_real inorm = px->inv_norm * (ihn2 * ihn2);   /* 1 / (pi alpha_x alpha_y hn^4) */
    /* D and its derivatives by x and norm (and exppow's p, 1/Gamma) */
    sv_real D, dD_x, dD_p = 0, dD_ig = 0;
    if (dist == SV_DIST_GGX) {
        sv_real ix1 = 1 / (x + 1);
        D = inorm * (ix1 * ix1);
        dD_x = -2 * D * ix1;
    } else if (dist == SV_DIST_BECKMANN) {
        D = exp(x * -1) * inorm;
        dD_x = -D;
    } else {
        sv_real xc = fmax(x, (sv_real)1e-20), lx = log(xc), p = px->p.v;
        sv_real xp = exp(p * lx), d0 = exp(xp * -1) * inorm;
        D = d0 * px->inv_gamma.v;
        dD_x = -D * p * xp / xc;
        dD_p = -D * xp * lx;
        dD_ig = d0;
    }
    sv_real ini = 1 / ni, inv_ni2 = ini * ini;
    sv_real tax = ti * ax, bay = bi * ay;
    sv_real a2 = (tax * tax + bay * bay) * inv_ni2;
    sv_real dl, lam = sv_lambda_a2(dist, a2, &dl);
    sv_real G = 1 / ((lam + px->lam_o.v) + 1);
    sv_real q4 = px->q4;
    sv_real ws = (D * G) * q4;

    /* backwards: g_u = d ws / d u */
    sv_real gD = G * q4;
    sv_real g_lam = -(D * q4) * G * G;      /* the light's Lambda and the view's */
    sv_real g_a2 = g_lam * dl;
    sv_real g_ti = g_a2 * 2 * tax * ax * inv_ni2, g_bi = g_a2 * 2 * bay * ay * inv_ni2;
    sv_real g_ax = g_a2 * 2 * tax * ti * inv_ni2, g_ay = g_a2 * 2 * bay * bi * inv_ni2;
    sv_real g_ni = -g_a2 * 2 * a2 * ini;
    sv_real g_x = gD * dD_x, g_dn = -gD * D;  /* g_dn = d ws / d norm times norm */
    sv_real g_hn = (4 * g_dn - g_x * 2 * x) * ihn;
    sv_real g_ht = g_x * 2 * ht * ihn2, g_hb = g_x * 2 * hb * ihn2;
    g_ax += (g_dn - g_ht * ht) * iax;
    g_ay += (g_dn - g_hb * hb) * iay;
    sv_real g_tz = g_ht * hl * iax, g_bz = g_hb * hl * iay;
    g_ti += g_tz;
    g_bi += g_bz;
    g_ni += g_hn * hl;
    sv_real g_nz = g_hn * hl - ws * px->inv_on;   /* by n.o: the half vector and 1 / (4 n.o) */
    sv_real g_p = gD * dD_p, g_ig = gD * dD_ig;

    /* then to q through the pixel's derivatives */
    w.ws.v = lit ? ws : (sv_real)0;
    w.wd.v = lit ? ni * (1 / SV_PI) : (sv_real)0;
    /* Only the terms that can differ from zero: n depends on the slopes
     * alone, t and b on them and phi_a, each roughness on its own log, the
     * view's Lambda on all but p, p and 1/Gamma on log p.  Writing the
     * zeros out would cost their multiplications, which a compiler may not
     * drop (0 * x is not 0 for an infinite x). */
    SV_UNROLL for (int j = 0; j < SV_NQ; j++) {
        const int on_n = j == SV_Q_GX || j == SV_Q_GY, on_tb = on_n || j == SV_Q_PHIA;
        sv_real d = 0, dni = 0;
        if (j != SV_Q_LP)
            d = g_lam * px->lam_o.d[j];
        if (on_n) {
            dni = (n->x.d[j] * ix + n->y.d[j] * iy) + n->z.d[j] * iz;
            d += g_ni * dni + g_nz * px->on.d[j];
        }
        if (on_tb) {
            sv_real dti = (t->x.d[j] * ix + t->y.d[j] * iy) + t->z.d[j] * iz;
            sv_real dbi = (b->x.d[j] * ix + b->y.d[j] * iy) + b->z.d[j] * iz;
            d += g_ti * dti + g_bi * dbi + g_tz * px->to.d[j] + g_bz * px->bo.d[j];
        }
        if (j == SV_Q_LAX)
            d += g_ax * px->ax.d[j];
        if (j == SV_Q_LAY)
            d += g_ay * px->ay.d[j];
        if (dist == SV_DIST_EXPPOW && j == SV_Q_LP)
            d = g_p * px->p.d[j] + g_ig * px->inv_gamma.d[j];
        w.ws.d[j] = lit ? d : (sv_real)0;
        w.wd.d[j] = on_n && lit ? dni * (1 / SV_PI) : (sv_real)0;
    }
    return w;
}

#endif
