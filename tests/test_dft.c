/* test_dft: the DFT kernel (kernels/dft.cl, run on the OpenCL device) equals
 * a direct double-precision sum  c_m = sum_k s_k exp(+i m phi_k)  for
 * N in {8, 10, 17, 20, 64}, with rings of either rotation sense and any phi0,
 * and replaces masked samples by the mean of the ring's valid samples. */
#include "../src/clrt.h"
#include "../src/geometry.h"
#include "../src/msg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NPIX 97
#define NCH 3

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

int main(void)
{
    static const int ns[] = {8, 10, 17, 20, 64};
    sv_ring rings[5] = {{0}};   /* even steps: no measured azimuths */
    sv_geometry g;
    sv_device_sel sel = {0};
    sv_cl *cl;
    cl_program prog;
    cl_kernel k;
    cl_mem d_s, d_m, d_t, d_r, d_c;
    float *s;
    unsigned char *mask;
    float *spec;
    unsigned seed = 12345;
    int failures = 0, nr = 5, npix = NPIX;
    double worst = 0;

    for (int r = 0; r < 5; r++) {
        rings[r].n = ns[r];
        rings[r].theta_i = (20.0 + 10 * r) * M_PI / 180;
        rings[r].phi0 = (r * 37.0 - 50) * M_PI / 180;
        rings[r].sense = r % 2 ? -1 : 1;
    }
    if (sv_geometry_build(rings, 5, &g) || !(cl = sv_cl_open(&sel)) ||
        !(prog = sv_cl_program(cl, "dft.cl", "-DSV_NCH=3 -DSV_DIST=0")) ||
        !(k = sv_cl_kernel(prog, "sv_dft"))) {
        fprintf(stderr, "setup: %s\n", sv_error_message());
        return 1;
    }
    printf("device: %s\n", cl->info.name);
    s = malloc(sizeof(float) * g.nimages * NCH * NPIX);
    mask = calloc((size_t)g.nimages * NPIX, 1);
    spec = malloc(sizeof(float) * 2 * g.nharmonics * NCH * NPIX);
    for (size_t i = 0; i < (size_t)g.nimages * NCH * NPIX; i++)
        s[i] = (float)urand(&seed);
    /* pixel 5: sample 3 of ring 0 masked in channel 1; pixel 6: two samples of ring 3 in all channels */
    mask[3 * NPIX + 5] = 2;
    mask[(g.rings[12] + 4) * NPIX + 6] = 7;
    mask[(g.rings[12] + 11) * NPIX + 6] = 7;

    d_s = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * g.nimages * NCH * NPIX, "s");
    d_m = sv_cl_buffer(cl, CL_MEM_READ_ONLY, (size_t)g.nimages * NPIX, "m");
    d_t = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * 2 * g.ntwiddle, "t");
    d_r = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(int) * 4 * g.nrings, "r");
    d_c = sv_cl_buffer(cl, CL_MEM_WRITE_ONLY, sizeof(float) * 2 * g.nharmonics * NCH * NPIX, "c");
    if (!d_s || !d_m || !d_t || !d_r || !d_c ||
        sv_cl_write(cl, d_s, sizeof(float) * g.nimages * NCH * NPIX, s, "s") ||
        sv_cl_write(cl, d_m, (size_t)g.nimages * NPIX, mask, "m") ||
        sv_cl_write(cl, d_t, sizeof(float) * 2 * g.ntwiddle, g.twiddle, "t") ||
        sv_cl_write(cl, d_r, sizeof(int) * 4 * g.nrings, g.rings, "r") ||
        sv_cl_arg(k, 0, sizeof d_s, &d_s, "dft") || sv_cl_arg(k, 1, sizeof d_m, &d_m, "dft") ||
        sv_cl_arg(k, 2, sizeof d_t, &d_t, "dft") || sv_cl_arg(k, 3, sizeof d_r, &d_r, "dft") ||
        sv_cl_arg(k, 4, sizeof nr, &nr, "dft") || sv_cl_arg(k, 5, sizeof npix, &npix, "dft") ||
        sv_cl_arg(k, 6, sizeof d_c, &d_c, "dft") || sv_cl_run(cl, k, NPIX, "dft") ||
        sv_cl_read(cl, d_c, sizeof(float) * 2 * g.nharmonics * NCH * NPIX, spec, "c")) {
        fprintf(stderr, "run: %s\n", sv_error_message());
        return 1;
    }
    for (int r = 0, k0 = 0, h0 = 0; r < 5; k0 += ns[r], h0 += ns[r] / 2 + 1, r++) {
        double ring_worst = 0;
        for (int p = 0; p < NPIX; p++) {
            for (int c = 0; c < NCH; c++) {
                double v[64], sum = 0, scale = 0;
                int valid = 0;
                for (int j = 0; j < ns[r]; j++) {
                    int ok = !((mask[(k0 + j) * NPIX + p] >> c) & 1);
                    v[j] = s[((k0 + j) * NCH + c) * NPIX + p];
                    if (ok) {
                        sum += v[j];
                        valid++;
                    }
                }
                for (int j = 0; j < ns[r]; j++) {
                    if ((mask[(k0 + j) * NPIX + p] >> c) & 1)
                        v[j] = sum / valid;
                    scale += fabs(v[j]);
                }
                for (int m = 0; m <= ns[r] / 2; m++) {
                    double re = 0, im = 0, e;
                    for (int j = 0; j < ns[r]; j++) {
                        /* the light azimuth straight from MODEL.md, not from the tables */
                        double phi = rings[r].phi0 + rings[r].sense * 2 * M_PI * j / ns[r];
                        re += v[j] * cos(m * phi);
                        im += v[j] * sin(m * phi);
                    }
                    size_t at = ((size_t)(h0 + m) * NCH + c) * NPIX + p;
                    e = hypot(spec[2 * at] - re, spec[2 * at + 1] - im) / scale;
                    if (e > ring_worst)
                        ring_worst = e;
                }
            }
        }
        printf("N = %2d (phi0 %+.0f deg, sense %+d): worst |c_m - direct| / sum|s| = %.2e\n", ns[r],
               rings[r].phi0 * 180 / M_PI, rings[r].sense, ring_worst);
        if (ring_worst > 1e-5) {
            printf("FAIL: N = %d exceeds 1e-5\n", ns[r]);
            failures++;
        }
        if (ring_worst > worst)
            worst = ring_worst;
    }
    clReleaseMemObject(d_s);
    clReleaseMemObject(d_m);
    clReleaseMemObject(d_t);
    clReleaseMemObject(d_r);
    clReleaseMemObject(d_c);
    clReleaseKernel(k);
    clReleaseProgram(prog);
    sv_cl_close(cl);
    sv_geometry_free(&g);
    free(s);
    free(mask);
    free(spec);
    return failures ? 1 : 0;
}
