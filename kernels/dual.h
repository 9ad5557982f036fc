/* dual.h: forward-mode derivatives ("dual numbers") for the fit's Jacobian.
 * A sv_dual carries a value and its partial derivatives with respect to the
 * SV_NQ nonlinear unknowns of a pixel, so the model written once in
 * model_dual.h yields exact analytic derivatives (checked against finite
 * differences in tests/test_jacobian.c).  sv_real is float in the kernels
 * (a vector of floats in lm.cl, one pixel per lane: SV_REAL and SV_RMASK,
 * the mask type of its comparisons); the host test builds it as double.
 * As in model.h, choices that depend on the data are ?: on comparisons. */
#ifndef SV_DUAL_H
#define SV_DUAL_H

/* No function here writes to a parameter passed by value: Mesa's rusticl
 * (22.3) passes structs by reference, so such a write would change the
 * caller's copy (a by-value argument came back as exp of itself). */

#include "sv_port.h"
#include "params.h"

#ifndef SV_REAL
#define SV_REAL float
#endif
#ifndef SV_RMASK
#define SV_RMASK int
#endif
typedef SV_REAL sv_real;
typedef SV_RMASK sv_rmask;

#ifndef SV_NQ
#define SV_NQ 6
#endif

typedef struct { sv_real v; sv_real d[SV_NQ]; } sv_dual;
typedef struct { sv_dual x, y, z; } sv_dvec3;

SV_FN sv_dual d_const(sv_real v)
{
    sv_dual r;
    r.v = v;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = 0;
    return r;
}

SV_FN sv_dual d_var(sv_real v, int which)
{
    sv_dual r = d_const(v);
    r.d[which] = 1;
    return r;
}

SV_FN sv_dual d_add(sv_dual a, sv_dual b)
{
    sv_dual r;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = a.d[j] + b.d[j];
    r.v = a.v + b.v;
    return r;
}

SV_FN sv_dual d_sub(sv_dual a, sv_dual b)
{
    sv_dual r;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = a.d[j] - b.d[j];
    r.v = a.v - b.v;
    return r;
}

SV_FN sv_dual d_mul(sv_dual a, sv_dual b)
{
    sv_dual r;
    r.v = a.v * b.v;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = a.d[j] * b.v + a.v * b.d[j];
    return r;
}

SV_FN sv_dual d_scale(sv_dual a, sv_real s)
{
    sv_dual r;
    r.v = a.v * s;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = a.d[j] * s;
    return r;
}

SV_FN sv_dual d_addc(sv_dual a, sv_real s)
{
    sv_dual r = a;
    r.v += s;
    return r;
}

/* f(a) with f(a.v) = fv and f'(a.v) = dfv */
SV_FN sv_dual d_chain(sv_dual a, sv_real fv, sv_real dfv)
{
    sv_dual r;
    r.v = fv;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = a.d[j] * dfv;
    return r;
}

SV_FN sv_dual d_inv(sv_dual a) { sv_real i = 1 / a.v; return d_chain(a, i, -i * i); }
SV_FN sv_dual d_div(sv_dual a, sv_dual b) { return d_mul(a, d_inv(b)); }
SV_FN sv_dual d_sq(sv_dual a) { return d_chain(a, a.v * a.v, 2 * a.v); }
SV_FN sv_dual d_sqrt(sv_dual a) { sv_real s = sqrt(a.v); return d_chain(a, s, s > 0 ? (sv_real)0.5 / s : (sv_real)0); }
SV_FN sv_dual d_exp(sv_dual a) { sv_real e = exp(a.v); return d_chain(a, e, e); }
SV_FN sv_dual d_sin(sv_dual a) { return d_chain(a, sin(a.v), cos(a.v)); }
SV_FN sv_dual d_cos(sv_dual a) { return d_chain(a, cos(a.v), -sin(a.v)); }

/* m ? a : b, lane by lane */
SV_FN sv_dual d_sel(sv_rmask m, sv_dual a, sv_dual b)
{
    sv_dual r;
    r.v = m ? a.v : b.v;
    SV_UNROLL for (int j = 0; j < SV_NQ; j++)
        r.d[j] = m ? a.d[j] : b.d[j];
    return r;
}

SV_FN sv_dvec3 dv_make(sv_dual x, sv_dual y, sv_dual z)
{
    sv_dvec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}
SV_FN sv_dual dv_dot(sv_dvec3 a, sv_dvec3 b)
{
    return d_add(d_add(d_mul(a.x, b.x), d_mul(a.y, b.y)), d_mul(a.z, b.z));
}
SV_FN sv_dvec3 dv_scale(sv_dvec3 a, sv_dual s) { return dv_make(d_mul(a.x, s), d_mul(a.y, s), d_mul(a.z, s)); }
SV_FN sv_dvec3 dv_sub(sv_dvec3 a, sv_dvec3 b) { return dv_make(d_sub(a.x, b.x), d_sub(a.y, b.y), d_sub(a.z, b.z)); }
SV_FN sv_dvec3 dv_cross(sv_dvec3 a, sv_dvec3 b)
{
    return dv_make(d_sub(d_mul(a.y, b.z), d_mul(a.z, b.y)), d_sub(d_mul(a.z, b.x), d_mul(a.x, b.z)),
                   d_sub(d_mul(a.x, b.y), d_mul(a.y, b.x)));
}
SV_FN sv_dvec3 dv_normalize(sv_dvec3 a) { return dv_scale(a, d_inv(d_sqrt(dv_dot(a, a)))); }

/* digamma for z in [1, 10] (the exppow normalisation's derivative):
 * recurrence up to z >= 6, then the asymptotic series. */
SV_FN sv_real sv_digamma(sv_real z0)
{
    sv_real acc = 0, z = z0;
    for (int k = 0; k < 6; k++) {
        sv_real step = z < 6 ? (sv_real)1 : (sv_real)0;
        acc -= step / z;
        z += step;
    }
    {
        sv_real i = 1 / z, i2 = i * i;
        return acc + log(z) - (sv_real)0.5 * i -
               i2 * ((sv_real)(1.0 / 12) - i2 * ((sv_real)(1.0 / 120) - i2 * (sv_real)(1.0 / 252)));
    }
}

#endif
