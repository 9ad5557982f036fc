/* test_canonical: MODEL.md's canonical form.  Swapping alpha_x and alpha_y
 * with the exact tangent rule of sv_canonicalize (the new phi_a is the
 * azimuth of b - (b_z / n_z) n) leaves the BRDF unchanged for every light,
 * also with tilted normals; the naive phi_a + pi/2 does not at 15 degrees of
 * tilt, which shows the check can tell the two apart. */
#include "../kernels/model.h"

#include <stdio.h>
#include <stdlib.h>

static float rnd(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (float)(*s >> 8) / 16777216.0f;
}

int main(void)
{
    unsigned seed = 7;
    double worst_exact = 0, worst_naive = 0;
    int fail = 0;
    for (int trial = 0; trial < 200; trial++) {
        float ay = 0.1f + 0.4f * rnd(&seed), ax = ay / (1.5f + 2.0f * rnd(&seed)); /* ax < ay */
        float pa = SV_PI * rnd(&seed), tn = (15.0f * SV_PI / 180.0f) * rnd(&seed),
              pn = 2 * SV_PI * rnd(&seed);
        float cax = ax, cay = ay;
        float cpa = sv_canonicalize(&cax, &cay, pa, tn, pn);
        sv_frame f0 = sv_make_frame(pa, tn, pn), f1 = sv_make_frame(cpa, tn, pn),
                 f2 = sv_make_frame(pa + 0.5f * SV_PI, tn, pn);
        if (!(cax >= cay) || cpa < 0 || cpa >= SV_PI)
            fail = 1;
        for (int l = 0; l < 24; l++) {
            sv_vec3 i = sv_dir((20.0f + 2.0f * l) * SV_PI / 180.0f, 2 * SV_PI * rnd(&seed));
            sv_vec3 o = sv_v3(0, 0, 1);
            sv_weights w0 = sv_shade(SV_DIST_GGX, f0, i, o, ax, ay, 1);
            sv_weights w1 = sv_shade(SV_DIST_GGX, f1, i, o, cax, cay, 1);
            sv_weights w2 = sv_shade(SV_DIST_GGX, f2, i, o, cax, cay, 1);
            double e1 = fabs(w1.ws - w0.ws) / w0.ws, e2 = fabs(w2.ws - w0.ws) / w0.ws;
            if (e1 > worst_exact)
                worst_exact = e1;
            if (tn > 0.2f && e2 > worst_naive)
                worst_naive = e2;
        }
    }
    printf("exact rule: worst relative BRDF change %.2e (must be < 1e-4)\n", worst_exact);
    printf("naive phi_a + pi/2 at > 11 deg tilt: worst %.2e (must be > 1e-3)\n", worst_naive);
    if (worst_exact >= 1e-4 || worst_naive <= 1e-3)
        fail = 1;
    return fail;
}
