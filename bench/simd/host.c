/* bench/simd/host.c: runs bench/simd/cost.cl with W = 1, 4, 8, 16 pixels
 * per work-item on one OpenCL device and prints the time per pixel and
 * cost evaluation, and whether every W gives the same costs as W = 1.
 *   simd_host KERNEL.cl [PLATFORM [DEVICE [REPS]]]                         */
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define NPIX (1 << 16)
#define NIMG 20

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int fail(const char *what, cl_int err)
{
    fprintf(stderr, "simd_host: %s failed (OpenCL error %d)\n", what, (int)err);
    return 1;
}

int main(int argc, char **argv)
{
    static char src[1 << 16];
    static float samples[NPIX * NIMG], par[NPIX * 7], lights[4 * NIMG], out[NPIX], ref[NPIX];
    const int widths[] = {1, 4, 8, 16};
    int plat = argc > 2 ? atoi(argv[2]) : 0, dev = argc > 3 ? atoi(argv[3]) : 0;
    int reps = argc > 4 ? atoi(argv[4]) : 50, npix = NPIX, nimg = NIMG;
    cl_platform_id pl[8];
    cl_device_id dv[8];
    cl_uint np = 0, nd = 0;
    cl_int err;
    char name[256];
    FILE *f;
    size_t n;

    if (argc < 2 || !(f = fopen(argv[1], "r"))) {
        fprintf(stderr, "usage: simd_host KERNEL.cl [PLATFORM [DEVICE [REPS]]]\n");
        return 2;
    }
    n = fread(src, 1, sizeof src - 1, f);
    src[n] = '\0';
    fclose(f);
    if ((err = clGetPlatformIDs(8, pl, &np)) || plat >= (int)np)
        return fail("platform", err);
    if ((err = clGetDeviceIDs(pl[plat], CL_DEVICE_TYPE_ALL, 8, dv, &nd)) || dev >= (int)nd)
        return fail("device", err);
    clGetDeviceInfo(dv[dev], CL_DEVICE_NAME, sizeof name, name, NULL);
    cl_context ctx = clCreateContext(NULL, 1, &dv[dev], NULL, NULL, &err);
    if (err)
        return fail("context", err);
    cl_command_queue q = clCreateCommandQueue(ctx, dv[dev], 0, &err);
    if (err)
        return fail("queue", err);

    /* a population like the fit's: alpha_y 0.05-0.25, alpha_x up to 0.5, tilts to 3 deg */
    srand(1);
    for (int i = 0; i < npix * nimg; i++)
        samples[i] = rand() / (float)RAND_MAX;
    for (int i = 0; i < npix; i++) {
        par[i] = 3.0f * rand() / (float)RAND_MAX;
        par[npix + i] = 0.1f * (rand() / (float)RAND_MAX - 0.5f);
        par[2 * npix + i] = 0.1f * (rand() / (float)RAND_MAX - 0.5f);
        par[3 * npix + i] = 0.1f + 0.4f * rand() / (float)RAND_MAX;
        par[4 * npix + i] = 0.05f + 0.2f * rand() / (float)RAND_MAX;
        par[5 * npix + i] = 0.3f;
        par[6 * npix + i] = -1.0f;
    }
    for (int i = 0; i < nimg; i++) {
        float ph = 6.2831853f * i / nimg;
        lights[4 * i] = 0.70710678f * cosf(ph);
        lights[4 * i + 1] = 0.70710678f * sinf(ph);
        lights[4 * i + 2] = 0.70710678f;
        lights[4 * i + 3] = 0.0f;
    }
    cl_int e1, e2, e3;
    cl_mem bs = clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof samples, samples, &e1);
    cl_mem bl = clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof lights, lights, &e2);
    cl_mem bp = clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof par, par, &e3);
    cl_mem bo = clCreateBuffer(ctx, CL_MEM_WRITE_ONLY, sizeof out, NULL, &err);
    if (e1 || e2 || e3 || err)
        return fail("buffers (samples, lights, parameters, costs)", e1 ? e1 : e2 ? e2 : e3 ? e3 : err);

    double t1 = 0.0;
    printf("simd: %s, %d pixels x %d lights x %d evaluations\n", name, npix, nimg, reps);
    for (unsigned wi = 0; wi < sizeof widths / sizeof widths[0]; wi++) {
        char opts[64];
        const char *s = src;
        int w = widths[wi];
        snprintf(opts, sizeof opts, "-cl-std=CL1.2 -DW=%d", w);
        cl_program prog = clCreateProgramWithSource(ctx, 1, &s, NULL, &err);
        if (err || (err = clBuildProgram(prog, 1, &dv[dev], opts, NULL, NULL)))
            return fail("build", err);
        cl_kernel k = clCreateKernel(prog, "cost", &err);
        if (err)
            return fail("kernel", err);
        clSetKernelArg(k, 0, sizeof bs, &bs);
        clSetKernelArg(k, 1, sizeof bl, &bl);
        clSetKernelArg(k, 2, sizeof bp, &bp);
        clSetKernelArg(k, 3, sizeof bo, &bo);
        clSetKernelArg(k, 4, sizeof npix, &npix);
        clSetKernelArg(k, 5, sizeof nimg, &nimg);
        clSetKernelArg(k, 6, sizeof reps, &reps);
        size_t global = npix / w;
        double best = 1e30;
        for (int run = 0; run < 3; run++) {   /* the first run warms the threads and the code */
            double t0 = now();
            if ((err = clEnqueueNDRangeKernel(q, k, 1, NULL, &global, NULL, 0, NULL, NULL)) ||
                (err = clFinish(q)))
                return fail("run", err);
            if (run > 0 && now() - t0 < best)
                best = now() - t0;
        }
        if ((err = clEnqueueReadBuffer(q, bo, CL_TRUE, 0, sizeof out, out, 0, NULL, NULL)))
            return fail("read", err);
        double worst = 0.0;
        for (int i = 0; i < npix; i++) {
            if (w == 1)
                ref[i] = out[i];
            double d = fabs(out[i] - ref[i]) / fmax(fabs(ref[i]), 1e-30);
            worst = d > worst ? d : worst;
        }
        if (w == 1)
            t1 = best;
        printf("simd: W = %2d: %.2f ns per pixel and evaluation (%.1fx W = 1), costs within %.1e of W = 1\n",
               w, best * 1e9 / npix / reps, t1 / best, worst);
        clReleaseKernel(k);
        clReleaseProgram(prog);
    }
    clReleaseMemObject(bs);
    clReleaseMemObject(bl);
    clReleaseMemObject(bp);
    clReleaseMemObject(bo);
    clReleaseCommandQueue(q);
    clReleaseContext(ctx);
    return 0;
}
