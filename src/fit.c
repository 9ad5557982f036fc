/* fit.c: `svbrdf fit`: the capture streamed band by band through the DFT and
 * Fourier-estimate kernels into the output maps.  (The Levenberg-Marquardt
 * stages plug in after the estimate.) */
#include "pipeline.h"
#include "capture.h"
#include "clrt.h"
#include "fsutil.h"
#include "geometry.h"
#include "maps.h"
#include "msg.h"
#include "../kernels/flags.h"
#include "../kernels/params.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

typedef struct {
    sv_cl *cl;
    cl_program p_dft, p_est;
    cl_kernel k_dft, k_est;
    cl_mem samples, mask, lights, rings, twiddle, spectra, params, flags;
} fit_device;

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
    SV_CL_RELEASE_KERNEL(d->k_dft);
    SV_CL_RELEASE_KERNEL(d->k_est);
    SV_CL_RELEASE_PROGRAM(d->p_dft);
    SV_CL_RELEASE_PROGRAM(d->p_est);
    sv_cl_close(d->cl);
    d->cl = NULL;
}

static int fit_device_open(fit_device *d, const sv_fit_config *cfg, const sv_geometry *g,
                           int channels, size_t maxpix)
{
    char opts[128];
    sv_kernel_options(opts, sizeof opts, channels, cfg->distribution);
    if (!(d->cl = sv_cl_open(&cfg->device)))
        return -1;
    if (!(d->p_dft = sv_cl_program(d->cl, "dft.cl", opts)) ||
        !(d->k_dft = sv_cl_kernel(d->p_dft, "sv_dft")) ||
        !(d->p_est = sv_cl_program(d->cl, "estimate.cl", opts)) ||
        !(d->k_est = sv_cl_kernel(d->p_est, "sv_estimate")))
        return -1;
    if (!(d->samples = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY,
                                    sizeof(float) * g->nimages * channels * maxpix, "samples")) ||
        !(d->mask = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, (size_t)g->nimages * maxpix, "mask")) ||
        !(d->lights = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 4 * g->nimages, "lights")) ||
        !(d->rings = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(int) * 4 * g->nrings, "rings")) ||
        !(d->twiddle = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 2 * g->ntwiddle, "twiddles")) ||
        !(d->spectra = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE,
                                    sizeof(float) * 2 * g->nharmonics * channels * maxpix, "spectra")) ||
        !(d->params = sv_cl_buffer(d->cl, CL_MEM_WRITE_ONLY, sizeof(float) * SV_P_COUNT * maxpix, "parameters")) ||
        !(d->flags = sv_cl_buffer(d->cl, CL_MEM_WRITE_ONLY, sizeof(cl_uint) * maxpix, "flags")))
        return -1;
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

static void progress(int done, int total, double t0)
{
    double el = now() - t0, rate = el > 0 ? done / el : 0;
    if (sv_quiet || !isatty(2))
        return;
    fprintf(stderr, "\rfit: %d/%d pixels (%d%%), %.0f px/s, %.0f s left   ", done, total,
            (int)(100.0 * done / total), rate, rate > 0 ? (total - done) / rate : 0.0);
    if (done == total)
        fputc('\n', stderr);
}

int sv_run_fit(const sv_fit_config *cfg)
{
    sv_capture *cap = NULL;
    sv_geometry geo = {0};
    fit_device dev = {0};
    sv_maps *maps = NULL;
    float *samples = NULL, *params = NULL, *resid = NULL;
    uint8_t *mask = NULL;
    uint32_t *flags = NULL;
    int rc = -1, band, w, h, nch, total, done = 0;
    size_t maxpix;
    long nflag[8] = {0};
    double t0, t_read = 0, t_dev = 0, t_write = 0, t;

    /* everything that can be wrong with the input is found before any work */
    if (!(cap = sv_capture_open(cfg))) {
        sv_error_prefix("%s: ", cfg->file);
        return -1;
    }
    w = cap->roi.width;
    h = cap->roi.height;
    nch = cap->channels;
    total = w * h;
    band = cfg->tile_rows < h ? cfg->tile_rows : h;
    maxpix = (size_t)band * (size_t)w;
    if (sv_make_output_dir(cfg->output.folder) || sv_geometry_build(cfg->rings, cfg->nrings, &geo))
        goto done;
    samples = malloc(sizeof(float) * geo.nimages * nch * maxpix);
    mask = malloc((size_t)geo.nimages * maxpix);
    params = malloc(sizeof(float) * SV_P_COUNT * maxpix);
    flags = malloc(sizeof(uint32_t) * maxpix);
    resid = malloc(sizeof(float) * (size_t)total);
    if (!samples || !mask || !params || !flags || !resid) {
        sv_error("out of memory for a band of %d rows of %d pixels", band, w);
        goto done;
    }
    if (fit_device_open(&dev, cfg, &geo, nch, maxpix))
        goto done;
    sv_info("fit: %dx%d pixels, %d images in %d ring%s, %s, %d-row bands, on '%s' (%s)\n", w, h,
            geo.nimages, geo.nrings, geo.nrings > 1 ? "s" : "",
            sv_distribution_names[cfg->distribution], band, dev.cl->info.name,
            dev.cl->info.platform_name);
    {
        sv_maps_spec spec = {cfg->output.folder, w, h, nch, cfg->distribution, cfg->output.formats,
                             "fourier-estimate", 1, cfg->file, cap->roi.x, cap->roi.y, "image"};
        if (!(maps = sv_maps_create(&spec)))
            goto done;
    }
    t0 = now();
    for (int y0 = 0; y0 < h; y0 += band) {
        int rows = h - y0 < band ? h - y0 : band, npix = rows * w;
        t = now();
        if (sv_capture_read_band(cap, rows, samples, mask))
            goto done;
        t_read += now() - t;
        t = now();
        if (sv_cl_write(dev.cl, dev.samples, sizeof(float) * geo.nimages * nch * (size_t)npix,
                        samples, "samples") ||
            sv_cl_write(dev.cl, dev.mask, (size_t)geo.nimages * npix, mask, "mask") ||
            fit_dft(&dev, &geo, npix) || fit_estimate(&dev, cfg, &geo, npix) ||
            sv_cl_read(dev.cl, dev.params, sizeof(float) * SV_P_COUNT * (size_t)npix, params,
                       "parameters") ||
            sv_cl_read(dev.cl, dev.flags, sizeof(uint32_t) * (size_t)npix, flags, "flags"))
            goto done;
        t_dev += now() - t;
        t = now();
        if (sv_maps_write_band(maps, rows, params, flags))
            goto done;
        t_write += now() - t;
        for (int p = 0; p < npix; p++) {
            resid[done + p] = params[SV_P_RESID * npix + p];
            for (int b = 0; b < 8; b++)
                nflag[b] += (flags[p] >> b) & 1;
        }
        done += npix;
        progress(done, total, t0);
    }
    rc = sv_maps_finish(maps);
    maps = NULL;
    if (rc == 0) {
        static const char *const names[8] = {"masked", "isotropic", "no_signal", "at_bound",
                                             "not_converged", "ill_determined", "estimate_only",
                                             "too_few_samples"};
        double el = now() - t0;
        qsort(resid, (size_t)total, sizeof *resid, cmp_float);
        sv_info("fit: %d pixels in %.2f s (%.0f px/s): read %.2f s, device %.2f s, write %.2f s\n",
                total, el, el > 0 ? total / el : 0.0, t_read, t_dev, t_write);
        sv_info("fit: median relative residual %.4g; flagged:", resid[total / 2]);
        for (int b = 0; b < 8; b++)
            if (nflag[b])
                sv_info(" %s %.1f%%", names[b], 100.0 * nflag[b] / total);
        sv_info("\n");
        char shown[PATH_MAX];
        if (!realpath(cfg->output.folder, shown))
            snprintf(shown, sizeof shown, "%s", cfg->output.folder);
        printf("maps written to %s (manifest %s/maps.json)\n", shown, shown);
    }
done:
    sv_maps_abort(maps);
    fit_device_release(&dev);
    sv_capture_close(cap);
    sv_geometry_free(&geo);
    free(samples);
    free(mask);
    free(params);
    free(flags);
    free(resid);
    return rc;
}
