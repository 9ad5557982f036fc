/* fit.c: `svbrdf fit`: the capture streamed band by band through the DFT and
 * Fourier-estimate kernels into the output maps.  (The Levenberg-Marquardt
 * stages plug in after the estimate.) */
#include "pipeline.h"
#include "align.h"
#include "calibrate.h"
#include "capture.h"
#include "checkpoint.h"
#include "clrt.h"
#include "fsutil.h"
#include "geometry.h"
#include "hash.h"
#include "maps.h"
#include "msg.h"
#include "prefetch.h"
#include "../kernels/flags.h"
#include "../kernels/params.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


typedef struct {
    sv_cl *cl;
    cl_program p_dft, p_est, p_lm;
    cl_kernel k_dft, k_est, k_spec, k_diff, k_full;
    cl_mem samples, mask, lights, rings, twiddle, spectra, params, flags, settings, estimate;
} fit_device;

enum { ST_DFT, ST_EST, ST_SPEC, ST_DIFF, ST_FULL, ST_COUNT };
static const char *const stage_names[ST_COUNT] = {"dft", "estimate", "spectral", "diffuse", "full"};

/* The buffers sized by the tile (the rest are small and kept). */
static void fit_device_release_tile(fit_device *d)
{
    SV_CL_RELEASE_MEM(d->samples);
    SV_CL_RELEASE_MEM(d->mask);
    SV_CL_RELEASE_MEM(d->spectra);
    SV_CL_RELEASE_MEM(d->params);
    SV_CL_RELEASE_MEM(d->flags);
    SV_CL_RELEASE_MEM(d->estimate);
}

static void fit_device_release(fit_device *d)
{
    SV_CL_RELEASE_MEM(d->samples);
    SV_CL_RELEASE_MEM(d->mask);
    SV_CL_RELEASE_MEM(d->lights);
    SV_CL_RELEASE_MEM(d->rings);
    SV_CL_RELEASE_MEM(d->twiddle);
    SV_CL_RELEASE_MEM(d->spectra);
    SV_CL_RELEASE_MEM(d->params);
    SV_CL_RELEASE_MEM(d->flags);
    SV_CL_RELEASE_MEM(d->settings);
    SV_CL_RELEASE_MEM(d->estimate);
    SV_CL_RELEASE_KERNEL(d->k_dft);
    SV_CL_RELEASE_KERNEL(d->k_est);
    SV_CL_RELEASE_KERNEL(d->k_spec);
    SV_CL_RELEASE_KERNEL(d->k_diff);
    SV_CL_RELEASE_KERNEL(d->k_full);
    SV_CL_RELEASE_PROGRAM(d->p_dft);
    SV_CL_RELEASE_PROGRAM(d->p_est);
    SV_CL_RELEASE_PROGRAM(d->p_lm);
    sv_cl_close(d->cl);
    d->cl = NULL;
}

/* Device memory a tile of npix pixels takes. */
static size_t device_bytes(const sv_fit_config *cfg, const sv_geometry *g, int channels, size_t npix)
{
    size_t per = sizeof(float) * g->nimages * channels + g->nimages +
                 sizeof(float) * 2 * g->nharmonics * channels + sizeof(float) * SV_P_COUNT +
                 sizeof(cl_uint) + (cfg->fit.estimate_only ? 0 : sizeof(float) * SV_P_COUNT);
    return per * npix;
}

/* The buffers for tiles of maxpix pixels.  With device_memory_limit_mb set,
 * a set of buffers above it fails as the device itself would (so that the
 * retry with smaller tiles can be exercised and a shared device spared). */
static int fit_device_tile(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g,
                           int channels, size_t maxpix)
{
    size_t need = device_bytes(cfg, g, channels, maxpix);
    if (cfg->device_memory_limit_mb > 0 && need > cfg->device_memory_limit_mb * 1048576.0) {
        d->cl->last_error = CL_MEM_OBJECT_ALLOCATION_FAILURE;
        return sv_error("buffers for %zu pixels (%.2f MiB) exceed device_memory_limit_mb %g: %s",
                        maxpix, need / 1048576.0, cfg->device_memory_limit_mb,
                        sv_cl_strerror(CL_MEM_OBJECT_ALLOCATION_FAILURE));
    }
    if (!(d->samples = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY,
                                    sizeof(float) * g->nimages * channels * maxpix, "samples")) ||
        !(d->mask = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, (size_t)g->nimages * maxpix, "mask")) ||
        !(d->spectra = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE,
                                    sizeof(float) * 2 * g->nharmonics * channels * maxpix, "spectra")) ||
        !(d->params = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE, sizeof(float) * SV_P_COUNT * maxpix, "parameters")) ||
        !(d->flags = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE, sizeof(cl_uint) * maxpix, "flags")) ||
        (!cfg->fit.estimate_only &&
         !(d->estimate = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE, sizeof(float) * SV_P_COUNT * maxpix,
                                      "estimates"))))
        return -1;
    return 0;
}

/* Programs, kernels and the small buffers (the tile's come from
 * fit_device_tile). */
static int fit_device_open(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g,
                           int channels)
{
    char opts[128];
    sv_kernel_options(opts, sizeof opts, channels, cfg->distribution);
    if (!(d->p_dft = sv_cl_program(d->cl, "dft.cl", opts)) ||
        !(d->k_dft = sv_cl_kernel(d->p_dft, "sv_dft")) ||
        !(d->p_est = sv_cl_program(d->cl, "estimate.cl", opts)) ||
        !(d->k_est = sv_cl_kernel(d->p_est, "sv_estimate")))
        return -1;
    if (!cfg->fit.estimate_only &&
        (!(d->p_lm = sv_cl_program(d->cl, "lm.cl", opts)) ||
         !(d->k_spec = sv_cl_kernel(d->p_lm, "sv_lm_spectral")) ||
         !(d->k_diff = sv_cl_kernel(d->p_lm, "sv_lm_diffuse")) ||
         !(d->k_full = sv_cl_kernel(d->p_lm, "sv_lm_full"))))
        return -1;
    if (!(d->lights = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 4 * g->nimages, "lights")) ||
        !(d->rings = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(int) * 4 * g->nrings, "rings")) ||
        !(d->twiddle = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 2 * g->ntwiddle, "twiddles")) ||
        !(d->settings = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * SV_S_COUNT, "settings")))
        return -1;
    {
        float s[SV_S_COUNT];
        s[SV_S_ALPHA_MIN] = (float)cfg->alpha_min;
        s[SV_S_THETA_MAX] = (float)cfg->theta_max;
        s[SV_S_PRIOR_W] = (float)cfg->fit.prior_weight;
        s[SV_S_PRIOR_LA] = (float)log(cfg->fit.prior_alpha);
        s[SV_S_TOL] = (float)cfg->fit.tolerance;
        s[SV_S_MAX_ITER] = (float)cfg->fit.max_iterations;
        s[SV_S_RETRY] = (float)cfg->fit.retry_residual;
        if (sv_cl_write(d->cl, d->settings, sizeof s, s, "settings"))
            return -1;
    }
    return sv_cl_write(d->cl, d->lights, sizeof(float) * 4 * g->nimages, g->lights, "lights") ||
           sv_cl_write(d->cl, d->rings, sizeof(int) * 4 * g->nrings, g->rings, "rings") ||
           sv_cl_write(d->cl, d->twiddle, sizeof(float) * 2 * g->ntwiddle, g->twiddle, "twiddles");
}

static int fit_dft(fit_device *d, const sv_geometry *g, int npix)
{
    cl_kernel k = d->k_dft;
    int nr = g->nrings;
    return sv_cl_arg(k, 0, sizeof(cl_mem), &d->samples, "sv_dft") ||
           sv_cl_arg(k, 1, sizeof(cl_mem), &d->mask, "sv_dft") ||
           sv_cl_arg(k, 2, sizeof(cl_mem), &d->twiddle, "sv_dft") ||
           sv_cl_arg(k, 3, sizeof(cl_mem), &d->rings, "sv_dft") ||
           sv_cl_arg(k, 4, sizeof nr, &nr, "sv_dft") ||
           sv_cl_arg(k, 5, sizeof npix, &npix, "sv_dft") ||
           sv_cl_arg(k, 6, sizeof(cl_mem), &d->spectra, "sv_dft") ||
           sv_cl_run(d->cl, k, (size_t)npix, "sv_dft") ? -1 : 0;
}

static int fit_estimate(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix)
{
    cl_kernel k = d->k_est;
    int nr = g->nrings, ni = g->nimages;
    float amin = (float)cfg->alpha_min, tmax = (float)cfg->theta_max, p0 = 1.0f;
    return sv_cl_arg(k, 0, sizeof(cl_mem), &d->samples, "sv_estimate") ||
           sv_cl_arg(k, 1, sizeof(cl_mem), &d->mask, "sv_estimate") ||
           sv_cl_arg(k, 2, sizeof(cl_mem), &d->lights, "sv_estimate") ||
           sv_cl_arg(k, 3, sizeof(cl_mem), &d->rings, "sv_estimate") ||
           sv_cl_arg(k, 4, sizeof(cl_mem), &d->twiddle, "sv_estimate") ||
           sv_cl_arg(k, 5, sizeof(cl_mem), &d->spectra, "sv_estimate") ||
           sv_cl_arg(k, 6, sizeof nr, &nr, "sv_estimate") ||
           sv_cl_arg(k, 7, sizeof ni, &ni, "sv_estimate") ||
           sv_cl_arg(k, 8, sizeof npix, &npix, "sv_estimate") ||
           sv_cl_arg(k, 9, sizeof amin, &amin, "sv_estimate") ||
           sv_cl_arg(k, 10, sizeof tmax, &tmax, "sv_estimate") ||
           sv_cl_arg(k, 11, sizeof p0, &p0, "sv_estimate") ||
           sv_cl_arg(k, 12, sizeof(cl_mem), &d->params, "sv_estimate") ||
           sv_cl_arg(k, 13, sizeof(cl_mem), &d->flags, "sv_estimate") ||
           sv_cl_run(d->cl, k, (size_t)npix, "sv_estimate") ? -1 : 0;
}

/* The arguments every LM kernel shares (lm.cl, LM_KARGS), then its own. */
static int lm_args(fit_device *d, cl_kernel k, const sv_geometry *g, int npix, const char *name)
{
    int nr = g->nrings, ni = g->nimages;
    return sv_cl_arg(k, 0, sizeof(cl_mem), &d->samples, name) ||
           sv_cl_arg(k, 1, sizeof(cl_mem), &d->mask, name) ||
           sv_cl_arg(k, 2, sizeof(cl_mem), &d->lights, name) ||
           sv_cl_arg(k, 3, sizeof(cl_mem), &d->rings, name) ||
           sv_cl_arg(k, 4, sizeof(cl_mem), &d->twiddle, name) ||
           sv_cl_arg(k, 5, sizeof(cl_mem), &d->spectra, name) ||
           sv_cl_arg(k, 6, sizeof nr, &nr, name) || sv_cl_arg(k, 7, sizeof ni, &ni, name) ||
           sv_cl_arg(k, 8, sizeof npix, &npix, name) ||
           sv_cl_arg(k, 9, sizeof(cl_mem), &d->settings, name) ? -1 : 0;
}

/* Steps 3-6 of MODEL.md: `loops` rounds of spectral, diffuse, full fits. */
static int fit_lm(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                  double *t_stage)
{
    /* keep the Fourier estimates: one of the full fit's starts */
    cl_int err = clEnqueueCopyBuffer(d->cl->queue, d->params, d->estimate, 0, 0,
                                     sizeof(float) * SV_P_COUNT * (size_t)npix, 0, NULL, NULL);
    if (err != CL_SUCCESS)
        return sv_error("copy of the estimates: %s", sv_cl_strerror(err));
    for (int loop = 0; loop < cfg->fit.loops; loop++) {
        int use_normal = loop > 0, first = loop == 0 && cfg->fit.second_start;
        double t = now();
        if (lm_args(d, d->k_spec, g, npix, "sv_lm_spectral") ||
            sv_cl_arg(d->k_spec, 10, sizeof use_normal, &use_normal, "sv_lm_spectral") ||
            sv_cl_arg(d->k_spec, 11, sizeof(cl_mem), &d->params, "sv_lm_spectral") ||
            sv_cl_run(d->cl, d->k_spec, (size_t)npix, "sv_lm_spectral"))
            return -1;
        t_stage[ST_SPEC] += now() - t;
        t = now();
        if (lm_args(d, d->k_diff, g, npix, "sv_lm_diffuse") ||
            sv_cl_arg(d->k_diff, 10, sizeof(cl_mem), &d->params, "sv_lm_diffuse") ||
            sv_cl_run(d->cl, d->k_diff, (size_t)npix, "sv_lm_diffuse"))
            return -1;
        t_stage[ST_DIFF] += now() - t;
        t = now();
        if (lm_args(d, d->k_full, g, npix, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 10, sizeof first, &first, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 11, sizeof(cl_mem), &d->estimate, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 12, sizeof(cl_mem), &d->params, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 13, sizeof(cl_mem), &d->flags, "sv_lm_full") ||
            sv_cl_run(d->cl, d->k_full, (size_t)npix, "sv_lm_full"))
            return -1;
        t_stage[ST_FULL] += now() - t;
    }
    return 0;
}

/* Memory a band needs per pixel, host and device together (PoCL's device
 * memory is host memory): samples, mask, parameters (twice on the device:
 * the estimates are kept), flags, spectra. */
static size_t bytes_per_pixel(const sv_geometry *g, int nch)
{
    size_t host = sizeof(float) * g->nimages * nch + g->nimages + sizeof(float) * SV_P_COUNT + 4;
    size_t dev = sizeof(float) * g->nimages * nch + g->nimages + 2 * sizeof(float) * SV_P_COUNT + 4 +
                 2 * sizeof(float) * g->nharmonics * nch;
    return host + dev;
}

/* What the program holds whatever the band: OpenCL and OpenCV runtimes,
 * compiled kernels (measured about 140 MiB with PoCL). */
#define SV_FIXED_MEMORY_MB 160.0

/* Rows per band: as many as memory_limit_mb allows (and the device's
 * largest allocation), at most tile.rows when it is given. */
static int band_rows(const sv_fit_config *cfg, const sv_cl *cl, const sv_geometry *g, int nch,
                     int w, int h)
{
    /* the reader fills a second band of samples and mask meanwhile */
    double per_row = (double)bytes_per_pixel(g, nch) * w +
                     ((double)sizeof(float) * g->nimages * nch + g->nimages) * w +
                     (double)g->nimages * w * nch * 2 /* reader rows */ + 64.0 * w * 4 /* map rows */;
    double budget = (cfg->memory_limit_mb - SV_FIXED_MEMORY_MB) * 1048576.0;
    double by_alloc = (double)cl->info.max_alloc / ((double)sizeof(float) * g->nimages * nch * w);
    double rows = budget / per_row;
    if (by_alloc < rows)
        rows = by_alloc;
    if (rows < 1)
        return sv_error("memory_limit_mb: %.0f MiB cannot hold one row of %d pixels (%.1f MiB a row "
                        "beside %.0f MiB for the runtime)",
                        cfg->memory_limit_mb, w, per_row / 1048576.0, SV_FIXED_MEMORY_MB);
    if (rows > h)
        rows = h;
    if (cfg->tile_rows > 0 && cfg->tile_rows < rows)
        rows = cfg->tile_rows;
    return (int)rows;
}

/* The median relative residual from a histogram (bounded memory, whatever
 * the image size): 20 bins per decade from 1e-8 to 10. */
#define RES_BINS 180
static int res_bin(float r)
{
    double b = r > 1e-8f ? 20.0 * (log10(r) + 8.0) : 0.0;
    return b < 0 ? 0 : b >= RES_BINS ? RES_BINS - 1 : (int)b;
}

static double res_median(const long *hist, long total)
{
    long acc = 0;
    for (int b = 0; b < RES_BINS; b++) {
        acc += hist[b];
        if (2 * acc >= total)
            return pow(10.0, (b + 0.5) / 20.0 - 8.0);
    }
    return 0;
}

/* Names the run for --resume: the configuration's text, the band height,
 * the region's size, the device and the stages. */
static void run_key(const sv_fit_config *cfg, const sv_cl *cl, int band, int w, int h, char *out,
                    size_t n)
{
    uint64_t hash = SV_FNV_SEED;
    char extra[512], buf[4096];
    FILE *f = fopen(cfg->file, "rb");
    size_t got;
    if (f) {
        while ((got = fread(buf, 1, sizeof buf, f)) > 0)
            hash = sv_fnv1a(hash, buf, got);
        fclose(f);
    }
    snprintf(extra, sizeof extra, "|band %d|%dx%d|%s|%s|estimate %d", band, w, h, cl->info.name,
             cl->info.driver, cfg->fit.estimate_only);
    hash = sv_fnv1a(hash, extra, strlen(extra));
    snprintf(out, n, "%016llx", (unsigned long long)hash);
}

/* One band on the device: upload, DFT, estimate, LM stages (timed). */
static int fit_band(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                    int nch, const float *samples, const uint8_t *mask, double *t_stage)
{
    double t;
    if (sv_cl_write(d->cl, d->samples, sizeof(float) * g->nimages * nch * (size_t)npix, samples,
                    "samples") ||
        sv_cl_write(d->cl, d->mask, (size_t)g->nimages * npix, mask, "mask"))
        return -1;
    t = now();
    if (fit_dft(d, g, npix))
        return -1;
    t_stage[ST_DFT] += now() - t;
    t = now();
    if (fit_estimate(d, cfg, g, npix))
        return -1;
    t_stage[ST_EST] += now() - t;
    return cfg->fit.estimate_only ? 0 : fit_lm(d, cfg, g, npix, t_stage);
}

/* A band through the device in tiles of *tile pixels: one tile when the
 * band fits, else planes packed per tile (the kernels are per pixel, so
 * the results are the same bit for bit whatever the tiling).  When the
 * device runs out of memory the buffers are made again for half the
 * pixels, it is said, and the band starts over; *tile keeps the size that
 * worked for the next bands. */
static int fit_band_tiled(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                          int nch, const float *samples, const uint8_t *mask, float *params,
                          uint32_t *flags, int *tile, double *t_stage)
{
    const int planes = g->nimages * nch;
    float *ts = NULL, *tp = NULL;
    uint8_t *tm = NULL;
    uint32_t *tf = NULL;
    int rc = -1;
    for (;;) {
        int failed = 0;
        for (int p0 = 0; p0 < npix && !failed; p0 += *tile) {
            int n = npix - p0 < *tile ? npix - p0 : *tile;
            const float *s = samples;
            const uint8_t *m = mask;
            if (n < npix) {   /* pack this tile's pixels, plane by plane */
                if (!ts && (!(ts = malloc(sizeof *ts * planes * (size_t)*tile)) ||
                            !(tm = malloc((size_t)g->nimages * *tile)) ||
                            !(tp = malloc(sizeof *tp * SV_P_COUNT * (size_t)*tile)) ||
                            !(tf = malloc(sizeof *tf * (size_t)*tile)))) {
                    sv_error("out of memory for a tile of %d pixels", *tile);
                    goto done;
                }
                for (int k = 0; k < planes; k++)
                    memcpy(ts + (size_t)k * n, samples + (size_t)k * npix + p0, sizeof *ts * n);
                for (int k = 0; k < g->nimages; k++)
                    memcpy(tm + (size_t)k * n, mask + (size_t)k * npix + p0, (size_t)n);
                s = ts;
                m = tm;
            }
            if (fit_band(d, cfg, g, n, nch, s, m, t_stage) ||
                sv_cl_read(d->cl, d->params, sizeof(float) * SV_P_COUNT * (size_t)n,
                           n < npix ? tp : params, "parameters") ||
                sv_cl_read(d->cl, d->flags, sizeof(uint32_t) * (size_t)n, n < npix ? tf : flags,
                           "flags")) {
                failed = 1;
                break;
            }
            if (n < npix) {
                for (int j = 0; j < SV_P_COUNT; j++)
                    memcpy(params + (size_t)j * npix + p0, tp + (size_t)j * n, sizeof *tp * n);
                memcpy(flags + p0, tf, sizeof *tf * n);
            }
        }
        if (!failed)
            break;
        if (!sv_cl_is_out_of_memory(d->cl->last_error) || *tile <= 256)
            goto done;
        sv_info("fit: the device ran out of memory with tiles of %d pixels (%s); "
                "retrying with %d\n", *tile, sv_error_message(), *tile / 2);
        *tile /= 2;
        d->cl->last_error = CL_SUCCESS;
        free(ts);
        free(tm);
        free(tp);
        free(tf);
        ts = tp = NULL;
        tm = NULL;
        tf = NULL;
        fit_device_release_tile(d);
        if (fit_device_tile(d, cfg, g, nch, (size_t)*tile)) {
            if (sv_cl_is_out_of_memory(d->cl->last_error) && *tile > 256)
                continue;   /* the buffers themselves: halve again */
            goto done;
        }
    }
    rc = 0;
done:
    free(ts);
    free(tm);
    free(tp);
    free(tf);
    return rc;
}

/* One line, rewritten in place, on a terminal only. */
static void progress(int band, int nbands, long long done, long long total, double t0)
{
    double el = now() - t0, rate = el > 0 ? done / el : 0;
    if (sv_quiet || !isatty(2))
        return;
    fprintf(stderr, "\rfit: band %d/%d, %lld/%lld pixels (%d%%), %.0f px/s, %.0f s left   ", band,
            nbands, done, total, (int)(100.0 * done / total), rate,
            rate > 0 ? (total - done) / rate : 0.0);
    if (done == total)
        fputc('\n', stderr);
}

int sv_run_fit(const sv_fit_config *cfg)
{
    sv_capture *cap = NULL;
    sv_geometry geo = {0};
    fit_device dev = {0};
    sv_maps *maps = NULL;
    sv_checkpoint *ck = NULL;
    int reused = 0;
    float *samples[2] = {NULL, NULL}, *params = NULL;
    long res_hist[RES_BINS] = {0};
    uint8_t *mask[2] = {NULL, NULL};
    sv_prefetch pf = {0};
    int cur = 0;
    uint32_t *flags = NULL;
    int rc = -1, band, w, h, nch, tile;
    long long total, done = 0;   /* a huge capture's pixel count passes 2^31 */
    size_t maxpix;
    long nflag[SV_FLAG_COUNT] = {0};
    double irradiance[3] = {1, 1, 1};
    sv_warp *warps = NULL;
    double *wmat = NULL;
    double t0, t_read = 0, t_wait = 0, t_dev = 0, t_write = 0, t, t_stage[ST_COUNT] = {0};

    /* everything that can be wrong with the input is found before any work */
    if (!(cap = sv_capture_open(cfg))) {
        sv_error_prefix("%s: ", cfg->file);
        return -1;
    }
    w = cap->roi.width;
    h = cap->roi.height;
    nch = cap->channels;
    total = (long long)w * h;
    if (sv_make_output_dir(cfg->output.folder) || sv_geometry_build(cfg->rings, cfg->nrings, &geo) ||
        !(dev.cl = sv_cl_open(&cfg->device)) ||
        (band = band_rows(cfg, dev.cl, &geo, nch, w, h)) < 0)
        goto done;
    if (cfg->calibration.mode) {
        if (sv_calibrate(cfg, &geo, nch, irradiance))
            goto done;
        for (int c = 0; c < 3; c++)
            cap->inv_irradiance[c] = (float)(1.0 / irradiance[c]);
        sv_info("fit: calibration: irradiance %.6g %.6g %.6g (%s): kd and ks are absolute\n",
                irradiance[0], irradiance[1], irradiance[2],
                cfg->calibration.mode == SV_CALIB_WHITE ? "from the white patch" : "given");
    }
    if (cfg->align.enabled) {
        /* register first (a pass over the images of its own), then every
         * band is resampled through the warps */
        char path[PATH_MAX], *text;
        if (!(warps = calloc((size_t)cfg->ninputs, sizeof *warps)) ||
            !(wmat = malloc(sizeof(double) * 9 * cfg->ninputs))) {
            sv_error("out of memory");
            goto done;
        }
        if (sv_align_estimate(cfg, warps))
            goto done;
        for (int k = 0; k < cfg->ninputs; k++)
            memcpy(wmat + 9 * k, warps[k].w, sizeof(double) * 9);
        if (sv_capture_set_warps(cap, wmat, band) || !(text = sv_align_json(cfg, warps)))
            goto done;
        int failed = sv_write_file_atomic(sv_join(path, sizeof path, cfg->output.folder, "warps.json"),
                                          text);
        free(text);
        if (failed)
            goto done;
    }
    maxpix = (size_t)band * (size_t)w;
    for (int b = 0; b < 2; b++) {   /* the band being fitted, and the next being read */
        samples[b] = malloc(sizeof(float) * geo.nimages * nch * maxpix);
        mask[b] = malloc((size_t)geo.nimages * maxpix);
    }
    params = malloc(sizeof(float) * SV_P_COUNT * maxpix);
    flags = malloc(sizeof(uint32_t) * maxpix);
    if (!samples[0] || !samples[1] || !mask[0] || !mask[1] || !params || !flags) {
        sv_error("out of memory for a band of %d rows of %d pixels", band, w);
        goto done;
    }
    tile = (int)maxpix;
    if (fit_device_open(&dev, cfg, &geo, nch))
        goto done;
    while (fit_device_tile(&dev, cfg, &geo, nch, (size_t)tile)) {
        /* not even the first tile's buffers: try smaller tiles now */
        if (!sv_cl_is_out_of_memory(dev.cl->last_error) || tile <= 256)
            goto done;
        sv_info("fit: the device ran out of memory with tiles of %d pixels (%s); retrying with %d\n",
                tile, sv_error_message(), tile / 2);
        tile /= 2;
        dev.cl->last_error = CL_SUCCESS;
        fit_device_release_tile(&dev);
    }
    sv_info("fit: %dx%d pixels, %d images in %d ring%s, %s, %d-row bands, on '%s' (%s)\n", w, h,
            geo.nimages, geo.nrings, geo.nrings > 1 ? "s" : "",
            sv_distribution_names[cfg->distribution], band, dev.cl->info.name,
            dev.cl->info.platform_name);
    {
        sv_maps_spec spec = {cfg->output.folder, w, h, nch, cfg->distribution, cfg->output.formats,
                             cfg->fit.estimate_only ? "fourier-estimate" : "fit", 1, cfg->file,
                             cap->roi.x, cap->roi.y, cfg->calibration.mode ? "absolute" : "image",
                             {irradiance[0], irradiance[1], irradiance[2]}, !cfg->fit.estimate_only,
                             warps ? "warps.json" : NULL};
        if (!(maps = sv_maps_create(&spec)))
            goto done;
    }
    {
        char key[64];
        run_key(cfg, dev.cl, band, w, h, key, sizeof key);
        if (!(ck = sv_checkpoint_open(cfg->output.folder, key, cfg->resume)))
            goto done;
    }
    t0 = now();
    if (sv_prefetch_start(&pf, cap, h < band ? h : band, samples[0], mask[0]))
        goto done;
    for (int y0 = 0; y0 < h; y0 += band) {
        int rows = h - y0 < band ? h - y0 : band, npix = rows * w;
        t = now();
        if (sv_prefetch_wait(&pf))   /* this band's rows */
            goto done;
        t_wait += now() - t;
        t_read += pf.seconds;
        if (y0 + band < h &&   /* the next band's, while the device works */
            sv_prefetch_start(&pf, cap, h - y0 - band < band ? h - y0 - band : band,
                              samples[cur ^ 1], mask[cur ^ 1]))
            goto done;
        t = now();
        if (cfg->resume && sv_checkpoint_has(ck, y0 / band, npix)) {
            /* done before the interruption: the stored values, bit for bit */
            if (sv_checkpoint_load(ck, y0 / band, npix, params, flags))
                goto done;
            reused++;
        } else if (fit_band_tiled(&dev, cfg, &geo, npix, nch, samples[cur], mask[cur], params, flags,
                                  &tile, t_stage) ||
                   sv_checkpoint_save(ck, y0 / band, npix, params, flags)) {
            goto done;
        }
        t_dev += now() - t;
        t = now();
        if (sv_maps_write_band(maps, rows, params, flags))
            goto done;
        t_write += now() - t;
        for (int p = 0; p < npix; p++) {
            res_hist[res_bin(params[SV_P_RESID * npix + p])]++;
            for (int b = 0; b < SV_FLAG_COUNT; b++)
                nflag[b] += (flags[p] >> b) & 1;
        }
        done += npix;
        progress(y0 / band + 1, (h + band - 1) / band, done, total, t0);
        cur ^= 1;
    }
    rc = sv_maps_finish(maps);
    maps = NULL;
    if (rc == 0) {
        sv_checkpoint_remove(ck);
        ck = NULL;
        if (reused)
            sv_info("fit: resumed: %d band%s from the interrupted run\n", reused,
                    reused > 1 ? "s" : "");
        static const char *const names[SV_FLAG_COUNT] = {
            "masked", "isotropic", "no_signal", "at_bound", "not_converged", "ill_determined",
            "estimate_only", "too_few_samples", "background"};
        double el = now() - t0;
        struct rusage ru;
        sv_info("fit: %lld pixels in %.2f s (%.0f px/s): read %.2f s (waited for %.2f s of it: the "
                "rest overlapped the device), device %.2f s, write %.2f s\n",
                total, el, el > 0 ? total / el : 0.0, t_read, t_wait, t_dev, t_write);
        sv_info("fit: device time per stage:");
        for (int st = 0; st < ST_COUNT; st++)
            if (t_stage[st] > 0)
                sv_info(" %s %.2f s (%.0f px/s)", stage_names[st], t_stage[st], total / t_stage[st]);
        sv_info("\n");
        getrusage(RUSAGE_SELF, &ru);
        sv_info("fit: peak memory %.0f MiB (memory_limit_mb %.0f)\n", ru.ru_maxrss / 1024.0,
                cfg->memory_limit_mb);
        sv_info("fit: median relative residual %.3g; flagged:", res_median(res_hist, total));
        for (int b = 0; b < SV_FLAG_COUNT; b++)
            if (nflag[b])
                sv_info(" %s %.1f%%", names[b], 100.0 * nflag[b] / total);
        sv_info("\n");
        char shown[PATH_MAX];
        if (!realpath(cfg->output.folder, shown))
            snprintf(shown, sizeof shown, "%s", cfg->output.folder);
        printf("maps written to %s (manifest %s/maps.json)\n", shown, shown);
    }
done:
    if (pf.running) {   /* a failure while the next band was being read */
        char keep[2048];
        snprintf(keep, sizeof keep, "%s", sv_error_message());
        sv_prefetch_wait(&pf);
        sv_error("%s", keep);
    }
    sv_checkpoint_close(ck);   /* kept on failure: --resume continues from it */
    sv_maps_abort(maps);
    fit_device_release(&dev);
    sv_capture_close(cap);
    free(warps);
    free(wmat);
    sv_geometry_free(&geo);
    for (int b = 0; b < 2; b++) {
        free(samples[b]);
        free(mask[b]);
    }
    free(params);
    free(flags);
    return rc;
}
