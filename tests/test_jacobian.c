/* test_jacobian: the analytic derivatives of the fit's model
 * (kernels/model_dual.h, the code the LM kernels run) equal central finite
 * differences, for every distribution, at random pixels with tilted normals
 * and many light directions, seen along +z (MODEL.md's view) and, on every
 * other trial, along a view up to 35 degrees off it (a near camera,
 * sv_dpix_make_view); and its value equals kernels/model.h's. Built
 * with sv_real = double so the finite differences are meaningful.  And
 * model.h's sv_shade_lobe (the fit's trial costs and linear fits) equals
 * its reference sv_shade to float rounding, for +z and for such views
 * (sv_make_lobe_view), and sv_flat_ws (the
 * estimate's shape search) equals sv_shade_lobe at n = z. */
#define SV_REAL double
#define SV_NQ 6
#include "../kernels/model_dual.h"
#include "../kernels/model.h"

#include <stdio.h>

static double rnd(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

int main(void)
{
    static const char *names[] = {"ggx", "beckmann", "exppow"};
    static const char *qn[] = {"log alpha_x", "log alpha_y", "phi_a", "gx", "gy", "log p"};
    unsigned seed = 42;
    int fail = 0;
    for (int dist = 0; dist < 3; dist++) {
        double worst[6] = {0}, worst_value = 0;
        int nq = dist == SV_DIST_EXPPOW ? 6 : 5;
        for (int trial = 0; trial < 300; trial++) {
            double q[6];
            q[SV_Q_LAX] = log(0.03 + 0.9 * rnd(&seed));
            q[SV_Q_LAY] = log(0.03 + 0.9 * rnd(&seed));
            q[SV_Q_PHIA] = 3.2 * rnd(&seed);
            q[SV_Q_GX] = 0.5 * (rnd(&seed) - 0.5);
            q[SV_Q_GY] = 0.5 * (rnd(&seed) - 0.5);
            q[SV_Q_LP] = log(0.3 + 2.5 * rnd(&seed));
            double ti = 0.3 + 0.9 * rnd(&seed), pi_ = 6.283 * rnd(&seed);
            double ix = sin(ti) * cos(pi_), iy = sin(ti) * sin(pi_), iz = cos(ti);
            /* the view: +z, or on odd trials up to 35 degrees off it */
            const int view = trial % 2;
            double to = view ? 0.61 * rnd(&seed) : 0, po = 6.283 * rnd(&seed);
            double o[3] = {sin(to) * cos(po), sin(to) * sin(po), cos(to)};
            double sx = ix + o[0], sy = iy + o[1], sz = iz + o[2];
            double hl = 1 / sqrt(sx * sx + sy * sy + sz * sz);   /* 1 / |i + o| */
            sv_dpix px = view ? sv_dpix_make_view(dist, q, o[0], o[1], o[2]) : sv_dpix_make(dist, q);
            sv_dweights w = sv_dshade(dist, &px, ix, iy, iz, hl);
            if (w.ws.v <= 0)
                continue;
            /* value against model.h (float) */
            {
                double gl = sqrt(1 + q[3] * q[3] + q[4] * q[4]);
                float tn = (float)acos(1 / gl), pn = (float)atan2(q[4], q[3]);
                sv_frame f = sv_make_frame((float)q[2], tn, pn);
                sv_weights wf = sv_shade(dist, f, sv_v3((float)ix, (float)iy, (float)iz),
                                         sv_v3((float)o[0], (float)o[1], (float)o[2]),
                                         (float)exp(q[0]), (float)exp(q[1]),
                                         dist == SV_DIST_EXPPOW ? (float)exp(q[5]) : 1.0f);
                /* relative, except where float underflows (exp(-x) below 1e-30) */
                double e = fabs(wf.ws - w.ws.v) / (w.ws.v + 1e-30) + fabs(wf.wd - w.wd.v) / w.wd.v;
                if (w.ws.v < 1e-30)
                    e = fabs(wf.wd - w.wd.v) / w.wd.v;
                if (e > worst_value)
                    worst_value = e;
            }
            for (int j = 0; j < nq; j++) {
                double h = 1e-6, qp[6], qm[6];
                for (int k = 0; k < 6; k++)
                    qp[k] = qm[k] = q[k];
                qp[j] += h;
                qm[j] -= h;
                sv_dpix pp = view ? sv_dpix_make_view(dist, qp, o[0], o[1], o[2]) : sv_dpix_make(dist, qp);
                sv_dpix pm = view ? sv_dpix_make_view(dist, qm, o[0], o[1], o[2]) : sv_dpix_make(dist, qm);
                sv_dweights wp = sv_dshade(dist, &pp, ix, iy, iz, hl), wm = sv_dshade(dist, &pm, ix, iy, iz, hl);
                double fds = (wp.ws.v - wm.ws.v) / (2 * h), fdd = (wp.wd.v - wm.wd.v) / (2 * h);
                /* relative to the function's own size: derivatives can vanish */
                double es = fabs(fds - w.ws.d[j]) / (fabs(w.ws.v) + 1e-12);
                double ed = fabs(fdd - w.wd.d[j]) / (fabs(w.wd.v) + 1e-12);
                if (es > worst[j])
                    worst[j] = es;
                if (ed > worst[j])
                    worst[j] = ed;
            }
        }
        printf("%-8s value vs model.h: worst relative difference %.2e\n", names[dist], worst_value);
        if (worst_value > 1e-4)
            fail = 1;
        for (int j = 0; j < nq; j++) {
            printf("%-8s d/d %-12s: worst |analytic - finite difference| / |value| = %.2e\n", names[dist],
                   qn[j], worst[j]);
            if (worst[j] > 1e-4)
                fail = 1;
        }
    }
    for (int dist = 0; dist < 3; dist++) {
        double worst = 0;
        for (int trial = 0; trial < 3000; trial++) {
            float pa = (float)(3.2 * rnd(&seed)), tn = (float)(0.26 * rnd(&seed)),
                  pn = (float)(6.283 * rnd(&seed));
            float ax = (float)(0.03 + 0.97 * rnd(&seed)), ay = (float)(0.03 + 0.97 * rnd(&seed));
            float pe = dist == SV_DIST_EXPPOW ? (float)(0.3 + 2.5 * rnd(&seed)) : 1.0f;
            double ti = 1.4 * rnd(&seed), pi_ = 6.283 * rnd(&seed);
            sv_vec3 i = sv_v3((float)(sin(ti) * cos(pi_)), (float)(sin(ti) * sin(pi_)), (float)cos(ti)), h;
            sv_frame f = sv_make_frame(pa, tn, pn);
            /* odd trials: a view up to 35 degrees off +z, its own half vectors */
            double to = trial % 2 ? 0.61 * rnd(&seed) : 0, po = 6.283 * rnd(&seed);
            sv_vec3 o = sv_v3((float)(sin(to) * cos(po)), (float)(sin(to) * sin(po)), (float)cos(to));
            sv_lobe lb = trial % 2 ? sv_make_lobe_view(dist, f, o, ax, ay, pe) : sv_make_lobe(dist, f, ax, ay, pe);
            if (trial % 2)
                h = sv_normalize(sv_add(i, o));
            else
                sv_half_z(i.x, i.y, i.z, &h.x, &h.y, &h.z);
            sv_weights r = sv_shade(dist, f, i, o, ax, ay, pe), w = sv_shade_lobe(dist, &lb, i, h);
            /* relative, where float does not underflow */
            double e = fabs(w.wd - r.wd) / (fabs(r.wd) + 1e-30);
            if (r.ws > 1e-30)
                e += fabs(w.ws - r.ws) / r.ws;
            else if (w.ws > 1e-28)
                e += 1;
            if (e > worst)
                worst = e;
        }
        printf("%-8s sv_shade_lobe vs sv_shade: worst relative difference %.2e\n", names[dist], worst);
        if (worst > 1e-4)
            fail = 1;
    }
    /* the estimate's flat-normal weight against sv_shade_lobe at n = z */
    for (int dist = 0; dist < 3; dist++) {
        double worst = 0;
        int compared = 0;
        for (int trial = 0; trial < 3000; trial++) {
            float pa = (float)(3.2 * rnd(&seed));
            float ax = (float)(0.03 + 0.97 * rnd(&seed)), ay = (float)(0.03 + 0.97 * rnd(&seed));
            float pe = dist == SV_DIST_EXPPOW ? (float)(0.3 + 2.5 * rnd(&seed)) : 1.0f;
            double ti = 1.4 * rnd(&seed), pi_ = 6.283 * rnd(&seed);
            sv_vec3 i = sv_v3((float)(sin(ti) * cos(pi_)), (float)(sin(ti) * sin(pi_)), (float)cos(ti)), h;
            sv_lobe lb = sv_make_lobe(dist, sv_make_frame(pa, 0.0f, 0.0f), ax, ay, pe);
            sv_flat_lobe fl = sv_make_flat_lobe(dist, cosf(pa), sinf(pa), ax, ay, pe);
            sv_half_z(i.x, i.y, i.z, &h.x, &h.y, &h.z);
            float r = sv_shade_lobe(dist, &lb, i, h).ws;
            float w = sv_flat_ws(dist, &fl, i.x, i.y, i.z, h.x, h.y, h.z);
            double e = r > 1e-30f ? fabs(w - r) / r : (w > 1e-28f ? 1.0 : 0.0);
            compared += r > 1e-30f;
            if (e > worst)
                worst = e;
        }
        printf("%-8s sv_flat_ws vs sv_shade_lobe (n = z): worst relative difference %.2e over %d lights\n",
               names[dist], worst, compared);
        if (worst > 1e-4 || compared < 1000)
            fail = 1;
    }
    printf(fail ? "FAIL\n" : "ok\n");
    return fail;
}
