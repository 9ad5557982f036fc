/* test_ndf_norm: each microfacet distribution of kernels/model.h (the code
 * the kernels run) integrates to 1,  int D(h) (h.n) dw = 1,  over the
 * hemisphere within 0.5%, for several (alpha_x, alpha_y, p) and tilted
 * shading frames.  The integral is a midpoint rule in (u = tan theta, phi)
 * with u stretched around the lobe's width, accumulated in double. */
#include "../kernels/model.h"

#include <stdio.h>

static double integrate(int dist, float ax, float ay, float p, float phi_a, float tn, float pn)
{
    sv_frame f = sv_make_frame(phi_a, tn, pn);
    sv_vec3 n = f.n, t = f.t, b = f.b;
    const int NW = 4000, NP = 720;
    double sum = 0;
    double amax = ax > ay ? ax : ay;
    for (int i = 0; i < NW; i++) {
        /* u = amax * w / (1 - w), w in (0, 1): dense where the lobe is */
        double w = (i + 0.5) / NW, u = amax * w / (1 - w), du = amax / ((1 - w) * (1 - w)) / NW;
        double th = atan(u), dth = du / (1 + u * u);
        for (int j = 0; j < NP; j++) {
            double ph = (j + 0.5) * 2 * M_PI / NP;
            double st = sin(th), ct = cos(th);
            /* h in the shading frame (t, b, n) */
            sv_vec3 h = sv_add(sv_add(sv_scale(t, (float)(st * cos(ph))), sv_scale(b, (float)(st * sin(ph)))),
                               sv_scale(n, (float)ct));
            double d = sv_ndf(dist, f, h, ax, ay, p);
            sum += d * ct * st * dth * (2 * M_PI / NP);
        }
    }
    return sum;
}

int main(void)
{
    static const char *names[] = {"ggx", "beckmann", "exppow"};
    static const float cases[][3] = {{0.05f, 0.05f, 1.0f}, {0.2f, 0.05f, 0.5f}, {0.5f, 0.125f, 2.0f},
                                     {1.0f, 0.3f, 1.5f}, {0.3f, 0.3f, 0.3f}, {0.8f, 0.2f, 3.0f}};
    int fail = 0;
    for (int dist = 0; dist < 3; dist++) {
        for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
            float ax = cases[c][0], ay = cases[c][1], p = dist == 2 ? cases[c][2] : 1.0f;
            float tilt = c % 2 ? 0.2f : 0.0f;
            double v = integrate(dist, ax, ay, p, 0.7f, tilt, 1.1f);
            int ok = fabs(v - 1) <= 0.005;
            printf("%-8s ax %.3f ay %.3f p %.2f tilt %.2f: integral %.5f %s\n", names[dist], ax, ay, p,
                   tilt, v, ok ? "ok" : "FAIL (> 0.5% off)");
            fail |= !ok;
        }
    }
    return fail;
}
