/* fitdev.c: one OpenCL device's side of the fit (fitdev.h). */
#include "fitdev.h"
#include "msg.h"
#include "nearlight.h"
#include "outliers.h"
#include "pipeline.h"
#include "synthkernel.h"
#include "../kernels/flags.h"
#include "../kernels/params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const sv_stage_names[ST_COUNT] = {"dft", "estimate", "spectral", "diffuse", "full", "outliers"};

/* The buffers sized by the tile (the rest are small and kept). */
void sv_fitdev_release_tile(sv_fit_device *d)
{
    SV_CL_RELEASE_MEM(d->samples);
    SV_CL_RELEASE_MEM(d->mask);
    SV_CL_RELEASE_MEM(d->spectra);
    SV_CL_RELEASE_MEM(d->params);
    SV_CL_RELEASE_MEM(d->flags);
    SV_CL_RELEASE_MEM(d->estimate);
    SV_CL_RELEASE_MEM(d->state);
    SV_CL_RELEASE_MEM(d->model);
    free(d->h_model);
    free(d->h_params);
    free(d->h_scratch);
    free(d->h_mask);
    free(d->h_marked);
    free(d->h_pack);
    free(d->h_idx);
    free(d->h_flags);
    d->h_model = d->h_params = d->h_scratch = d->h_pack = NULL;
    d->h_mask = d->h_marked = NULL;
    d->h_idx = NULL;
    d->h_flags = NULL;
}

void sv_fitdev_release(sv_fit_device *d)
{
    sv_fitdev_release_tile(d);   /* the tile's buffers have one release path */
    SV_CL_RELEASE_MEM(d->lights);
    SV_CL_RELEASE_MEM(d->rings);
    SV_CL_RELEASE_MEM(d->twiddle);
    SV_CL_RELEASE_MEM(d->settings);
    SV_CL_RELEASE_MEM(d->queue);
    SV_CL_RELEASE_KERNEL(d->k_dft);
    SV_CL_RELEASE_KERNEL(d->k_est);
    SV_CL_RELEASE_KERNEL(d->k_spec);
    SV_CL_RELEASE_KERNEL(d->k_diff);
    SV_CL_RELEASE_KERNEL(d->k_full);
    SV_CL_RELEASE_KERNEL(d->k_synth);
    SV_CL_RELEASE_PROGRAM(d->p_synth);
    SV_CL_RELEASE_PROGRAM(d->p_dft);
    SV_CL_RELEASE_PROGRAM(d->p_est);
    SV_CL_RELEASE_PROGRAM(d->p_spec);
    SV_CL_RELEASE_PROGRAM(d->p_diff);
    SV_CL_RELEASE_PROGRAM(d->p_full);
    sv_cl_close(d->cl);
    d->cl = NULL;
}

/* Device memory a tile of npix pixels takes. */
static size_t device_bytes(const sv_fit_config *cfg, const sv_geometry *g, int channels, size_t npix)
{
    size_t per = sizeof(float) * g->nimages * channels + g->nimages +
                 sizeof(float) * 2 * g->nharmonics * channels + sizeof(float) * SV_P_COUNT +
                 sizeof(cl_uint) + (cfg->fit.estimate_only ? 0 : sizeof(float) * SV_P_COUNT) +
                 (cfg->fit.outliers > 0 ? sizeof(float) * g->nimages * channels : 0);   /* the model */
    return per * npix;
}

/* Work-items of an LM kernel: they share a queue of the tile's pixels
 * (kernels/lm.cl), so one per pixel on a device of one lane (a GPU's
 * work-items are its lanes), and on a CPU enough work-groups of 64 to keep
 * every compute unit busy until the queue is empty (a CPU runs the
 * work-items of a group one after the other, and the first takes nearly
 * every pixel it is given time for).  A multiple of 64, the largest local
 * size sv_cl_run uses, so that the launch has exactly these work-items
 * (each has a place in the saved state, run_lm). */
static size_t lm_items(const sv_fit_device *d, int npix)
{
    size_t cu = d->cl->info.compute_units > 0 ? d->cl->info.compute_units : 1;
    size_t groups = (size_t)npix / ((size_t)64 * d->lanes) + 1;
    if (d->lanes == 1)
        return ((size_t)npix + 63) / 64 * 64;
    return 64 * (groups < 4 * cu ? groups : 4 * cu);
}

/* The buffers for tiles of maxpix pixels.  With device_memory_limit_mb set,
 * a set of buffers above it fails as the device itself would (so that the
 * retry with smaller tiles can be exercised and a shared device spared). */
int sv_fitdev_tile(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g,
                           int channels, size_t maxpix)
{
    size_t items = lm_items(d, (int)maxpix);   /* each saves its state (run_lm) */
    size_t need = device_bytes(cfg, g, channels, maxpix) + (d->step_budget > 0 ? items * d->state_bytes : 0);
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
                                      "estimates"))) ||
        (!cfg->fit.estimate_only && d->step_budget > 0 &&
         !(d->state = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE, items * d->state_bytes,
                                   "LM kernels' saved state"))))
        return -1;
    if (cfg->fit.outliers > 0) {
        const size_t planes = (size_t)g->nimages * channels;
        if (!(d->model = sv_cl_buffer(d->cl, CL_MEM_WRITE_ONLY, sizeof(float) * planes * maxpix,
                                      "the fit's model at every sample (fit.outliers)")))
            return -1;
        if (!(d->h_model = malloc(sizeof(float) * planes * maxpix)) ||
            !(d->h_params = malloc(sizeof(float) * SV_P_COUNT * maxpix)) ||
            !(d->h_scratch = malloc(sizeof(float) * planes)) ||
            !(d->h_mask = malloc((size_t)g->nimages * maxpix)) || !(d->h_marked = malloc(maxpix)) ||
            !(d->h_pack = malloc(sizeof(float) * planes * maxpix)) ||
            !(d->h_idx = malloc(sizeof(int) * maxpix)) ||
            !(d->h_flags = malloc(sizeof(uint32_t) * maxpix)))
            return sv_error("out of memory for fit.outliers' buffers of %zu pixels", maxpix);
    }
    return 0;
}

/* Pixels per work-item of the LM kernels (kernels/lanes.h): the config's
 * fit.lanes, or the device's preferred float vector width (a CPU's SIMD
 * registers; 1 on GPUs and on llvmpipe, which spread work-items over their
 * lanes themselves): 16 on an AVX-512 CPU, where a Zen 5 EPYC fits 1.2-1.55
 * times faster with 16 than with 8 (bench/README.md; an AVX-512 Xeon's
 * microbenchmark, bench/simd.sh, timed 16 and 8 alike).  In double at most
 * 4: lanes.h has no wider vectors of doubles. */
static int lm_lanes(const sv_fit_config *cfg, const sv_cl_device_info *info)
{
    int w = (int)info->float_width, cap = cfg->fit.double_precision ? 4 : 16;
    if (cfg->fit.lanes > 0)
        return cfg->fit.lanes;
    return w >= cap ? cap : (w >= 8 ? 8 : (w >= 4 ? 4 : 1));
}

/* Some devices end a work-item's loops once they have run a number of
 * iterations together: llvmpipe (Mesa's gallivm) after 65535, a guard
 * against shaders that hang, which cut the LM kernels' fits short and left
 * pixels unwritten.  The probe finds the limit (a loop of PROBE_N
 * iterations that stops early); there each launch of an LM kernel runs a
 * budget of steps, saves its work-items' state, and the host launches it
 * again until every pixel is done (fit_lm).  The budget allows
 * loops_per_step(nimages) iterations a step: measured on llvmpipe with 20
 * images, 24 steps a launch gave PoCL's maps and 32 did not (so steps
 * take up to 2,000-2,700 iterations), and the model's loops grow with the
 * images; this bound is 1.7 times that. */
#define PROBE_N (1 << 17)
static int loops_per_step(int nimages)
{
    return 2048 + 128 * nimages;
}

static int probe_loops(sv_fit_device *d, int nimages, int asked)
{
    cl_kernel k = sv_cl_kernel(d->p_full, "sv_lm_probe");
    cl_mem out = k ? sv_cl_buffer(d->cl, CL_MEM_WRITE_ONLY, 2 * sizeof(cl_int), "loop probe") : NULL;
    int n = PROBE_N, r[2] = {0, 0}, rc = -1;
    if (out && !sv_cl_arg(k, 0, sizeof(cl_mem), &out, "sv_lm_probe") &&
        !sv_cl_arg(k, 1, sizeof n, &n, "sv_lm_probe") && !sv_cl_run(d->cl, k, 1, "sv_lm_probe") &&
        !sv_cl_read(d->cl, out, sizeof r, r, "loop probe")) {
        d->state_bytes = (size_t)r[0];
        d->loop_limit = r[1] < n ? r[1] : 0;
        int per = loops_per_step(nimages);
        d->step_budget = r[1] < n ? (r[1] / per > 1 ? r[1] / per : 1) : 0;
        if (asked > 0 && (d->step_budget == 0 || asked < d->step_budget))
            d->step_budget = asked;   /* fit.step_budget: shorter launches */
        rc = 0;
    }
    SV_CL_RELEASE_MEM(out);
    SV_CL_RELEASE_KERNEL(k);
    return rc;
}

/* Programs, kernels and the small buffers (the tile's come from
 * sv_fitdev_tile). */
int sv_fitdev_open(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g,
                           int channels, int width, int height)
{
    char opts[128], lane_opts[176], mode_opts[3][200];
    int largest = 0;
    sv_kernel_options(opts, sizeof opts, channels, cfg->distribution);
    for (int r = 0; r < cfg->nrings; r++)
        largest = cfg->rings[r].n > largest ? cfg->rings[r].n : largest;
    if (largest > SV_MAX_RING_N)   /* the kernels' per-ring arrays, made to measure */
        snprintf(opts + strlen(opts), sizeof opts - strlen(opts), " -DSV_MAX_RING_N=%d", largest);
    if (cfg->fit.double_precision && sv_cl_need_double(d->cl, "fit.precision"))
        return -1;
    d->lanes = lm_lanes(cfg, &d->cl->info);
    snprintf(lane_opts, sizeof lane_opts, "%s -DSV_LANES=%d%s", opts, d->lanes,
             cfg->fit.double_precision ? " -DSV_DOUBLE" : "");
    if (!(d->p_dft = sv_cl_program(d->cl, "dft.cl", opts)) ||
        !(d->k_dft = sv_cl_kernel(d->p_dft, "sv_dft")) ||
        !(d->p_est = sv_cl_program(d->cl, "estimate.cl", lane_opts)) ||
        !(d->k_est = sv_cl_kernel(d->p_est, "sv_estimate")))
        return -1;
    /* lm.cl's mode a constant in each program (lm.cl, SV_LM_MODE) */
    for (int m = 0; m < 3; m++)
        snprintf(mode_opts[m], sizeof mode_opts[m], "%s -DSV_LM_MODE=%d", lane_opts, m);
    if (!cfg->fit.estimate_only &&
        (!(d->p_spec = sv_cl_program(d->cl, "lm.cl", mode_opts[0])) ||
         !(d->k_spec = sv_cl_kernel(d->p_spec, "sv_lm_spectral")) ||
         !(d->p_diff = sv_cl_program(d->cl, "lm.cl", mode_opts[1])) ||
         !(d->k_diff = sv_cl_kernel(d->p_diff, "sv_lm_diffuse")) ||
         !(d->p_full = sv_cl_program(d->cl, "lm.cl", mode_opts[2])) ||
         !(d->k_full = sv_cl_kernel(d->p_full, "sv_lm_full")) || probe_loops(d, g->nimages, cfg->fit.step_budget)))
        return -1;
    if (cfg->fit.outliers > 0 &&
        (!(d->p_synth = sv_cl_program(d->cl, "synth.cl", opts)) ||
         !(d->k_synth = sv_cl_kernel(d->p_synth, "sv_synth"))))
        return -1;
    if (!(d->lights = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 4 * g->nimages, "lights")) ||
        !(d->rings = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(int) * 4 * g->nrings, "rings")) ||
        !(d->twiddle = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * 2 * g->ntwiddle, "twiddles")) ||
        !(d->settings = sv_cl_buffer(d->cl, CL_MEM_READ_ONLY, sizeof(float) * SV_S_COUNT, "settings")) ||
        !(d->queue = sv_cl_buffer(d->cl, CL_MEM_READ_WRITE, 3 * sizeof(cl_int), "pixel queue")))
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
        s[SV_S_RETRY_CORR] = (float)cfg->fit.retry_correlation;
        s[SV_S_STAGED_TOL] = (float)cfg->fit.staged_tolerance;
        s[SV_S_LOG_ALPHA_MIN] = logf(s[SV_S_ALPHA_MIN]);
        s[SV_S_TAN_THETA_MAX] = tanf(s[SV_S_THETA_MAX]);
        s[SV_S_STEP_BUDGET] = (float)d->step_budget;
        s[SV_S_LOG_KS_MAX] = (float)log(cfg->fit.ks_max);
        s[SV_S_ONE_RING] = sv_one_ring(cfg->rings, cfg->nrings) ? 1.0f : 0.0f;
        double c[2];   /* the rig's axis (checked as the capture opened) */
        if (sv_near_centre(cfg->light_centre, width, height, c))
            return -1;
        s[SV_S_NEAR_D] = (float)(cfg->light_distance * width);   /* image widths to pixels */
        s[SV_S_CENTRE_X] = (float)c[0];
        s[SV_S_CENTRE_Y] = (float)c[1];
        s[SV_S_CAM_D] = (float)(cfg->camera_distance * width);   /* over the images' centre */
        s[SV_S_CAM_X] = (float)(0.5 * width - c[0]);              /* that centre from the axis, +y up */
        s[SV_S_CAM_Y] = (float)(c[1] - 0.5 * height);
        if (sv_cl_write(d->cl, d->settings, sizeof s, s, "settings"))
            return -1;
        /* synth.cl's (fit.outliers): the camera over the images' centre */
        d->near = (cl_float4){{s[SV_S_NEAR_D], (float)c[0], (float)c[1], 0}};
        d->cam = (cl_float4){{s[SV_S_CAM_D], (float)(0.5 * width), (float)(0.5 * height), 0}};
    }
    return sv_cl_write(d->cl, d->lights, sizeof(float) * 4 * g->nimages, g->lights, "lights") ||
           sv_cl_write(d->cl, d->rings, sizeof(int) * 4 * g->nrings, g->rings, "rings") ||
           sv_cl_write(d->cl, d->twiddle, sizeof(float) * 2 * g->ntwiddle, g->twiddle, "twiddles");
}

static int fit_dft(sv_fit_device *d, const sv_geometry *g, int npix)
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

static int fit_estimate(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix)
{
    cl_kernel k = d->k_est;
    int nr = g->nrings, ni = g->nimages;
    int one = sv_one_elevation(cfg->rings, cfg->nrings);   /* the estimates' ill_determined */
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
           sv_cl_arg(k, 14, sizeof one, &one, "sv_estimate") ||
           sv_cl_run(d->cl, k, ((size_t)npix + d->lanes - 1) / d->lanes, "sv_estimate") ? -1 : 0;
}

/* The arguments every LM kernel shares (lm.cl, LM_KARGS), then its own. */
static int lm_args(sv_fit_device *d, cl_kernel k, const sv_geometry *g, int npix, sv_band_at at,
                   const char *name)
{
    int nr = g->nrings, ni = g->nimages;
    cl_int4 a = {{at.x, at.y, at.width, at.col}};
    return sv_cl_arg(k, 0, sizeof(cl_mem), &d->samples, name) ||
           sv_cl_arg(k, 1, sizeof(cl_mem), &d->mask, name) ||
           sv_cl_arg(k, 2, sizeof(cl_mem), &d->lights, name) ||
           sv_cl_arg(k, 3, sizeof(cl_mem), &d->rings, name) ||
           sv_cl_arg(k, 4, sizeof(cl_mem), &d->twiddle, name) ||
           sv_cl_arg(k, 5, sizeof(cl_mem), &d->spectra, name) ||
           sv_cl_arg(k, 6, sizeof nr, &nr, name) || sv_cl_arg(k, 7, sizeof ni, &ni, name) ||
           sv_cl_arg(k, 8, sizeof npix, &npix, name) ||
           sv_cl_arg(k, 9, sizeof(cl_mem), &d->settings, name) ||
           sv_cl_arg(k, 10, sizeof a, &a, name) ? -1 : 0;
}

/* An LM kernel over the tile: its queue of pixels back to the first
 * (kernels/lm.cl), one launch, and where the device limits loops
 * (probe_loops) more launches, each going on from the saved state, until
 * no work-item has pixels left.  The state buffer is the last argument. */
static int run_lm(sv_fit_device *d, cl_kernel k, cl_uint state_arg, size_t items, const char *name)
{
    cl_int q[3] = {0, 0, 0};   /* next pixel, resume, work left */
    cl_mem state = d->state ? d->state : d->queue;   /* not read without a budget */
    if (sv_cl_arg(k, state_arg, sizeof(cl_mem), &state, name) ||
        sv_cl_write(d->cl, d->queue, sizeof q, q, "pixel queue") || sv_cl_run(d->cl, k, items, name))
        return -1;
    while (d->step_budget > 0) {
        if (sv_cl_read(d->cl, d->queue, sizeof q, q, "pixel queue"))
            return -1;
        if (!q[2])
            break;
        q[1] = 1;
        q[2] = 0;
        if (sv_cl_write(d->cl, d->queue, sizeof q, q, "pixel queue") || sv_cl_run(d->cl, k, items, name))
            return -1;
    }
    return 0;
}

/* The current parameters into the estimates' buffer, which the full fit
 * reads as a start (what: for the message). */
static int keep_params(sv_fit_device *d, int npix, const char *what)
{
    cl_int err = clEnqueueCopyBuffer(d->cl->queue, d->params, d->estimate, 0, 0,
                                     sizeof(float) * SV_P_COUNT * (size_t)npix, 0, NULL, NULL);
    return err == CL_SUCCESS ? 0 : sv_error("copy of %s: %s", what, sv_cl_strerror(err));
}

/* Steps 3-6 of MODEL.md: `loops` rounds of spectral, diffuse, full fits. */
static int fit_lm(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                  sv_band_at at, double *t_stage)
{
    /* keep the Fourier estimates: one of the full fit's starts */
    if (keep_params(d, npix, "the estimates"))
        return -1;
    size_t items = lm_items(d, npix);
    for (int loop = 0; loop < cfg->fit.loops; loop++) {
        /* the full fit's option bits: the extra starts of doubtful pixels
         * in the first loop; in later ones, the previous loop's fit
         * competes with the primary run */
        int use_normal = loop > 0;
        int option = (loop == 0 && cfg->fit.second_start ? SV_FULL_MORE_STARTS : 0) |
                     (loop > 0 ? SV_FULL_LATER_LOOP : 0) |
                     (loop == cfg->fit.loops - 1 ? SV_FULL_LAST_LOOP : 0);
        double t = sv_now();
        if (lm_args(d, d->k_spec, g, npix, at, "sv_lm_spectral") ||
            sv_cl_arg(d->k_spec, 11, sizeof use_normal, &use_normal, "sv_lm_spectral") ||
            sv_cl_arg(d->k_spec, 12, sizeof(cl_mem), &d->params, "sv_lm_spectral") ||
            sv_cl_arg(d->k_spec, 13, sizeof(cl_mem), &d->queue, "sv_lm_spectral") ||
            run_lm(d, d->k_spec, 14, items, "sv_lm_spectral"))
            return -1;
        t_stage[ST_SPEC] += sv_now() - t;
        t = sv_now();
        if (lm_args(d, d->k_diff, g, npix, at, "sv_lm_diffuse") ||
            sv_cl_arg(d->k_diff, 11, sizeof(cl_mem), &d->params, "sv_lm_diffuse") ||
            sv_cl_arg(d->k_diff, 12, sizeof(cl_mem), &d->queue, "sv_lm_diffuse") ||
            run_lm(d, d->k_diff, 13, items, "sv_lm_diffuse"))
            return -1;
        t_stage[ST_DIFF] += sv_now() - t;
        t = sv_now();
        if (lm_args(d, d->k_full, g, npix, at, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 11, sizeof option, &option, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 12, sizeof(cl_mem), &d->estimate, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 13, sizeof(cl_mem), &d->params, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 14, sizeof(cl_mem), &d->flags, "sv_lm_full") ||
            sv_cl_arg(d->k_full, 15, sizeof(cl_mem), &d->queue, "sv_lm_full") ||
            run_lm(d, d->k_full, 16, items, "sv_lm_full"))
            return -1;
        /* the next loop's start from this loop's fit (the estimates are
         * a start of the first loop only) */
        if (loop + 1 < cfg->fit.loops && keep_params(d, npix, "a loop's fit"))
            return -1;
        t_stage[ST_FULL] += sv_now() - t;
    }
    return 0;
}

/* The fit of n pixels on the device rendered at every sample into
 * d->h_model (synth.cl, the LM kernels' own model, no noise). */
static int render_fit(sv_fit_device *d, const sv_geometry *g, int n, int nch, sv_band_at at)
{
    const sv_synth_args a = {d->params, d->lights, d->model, g->nimages, n, 0, 0, 0.0f, 0.0f,   /* no noise */
                             {{at.x, at.y, at.width, at.col}}, d->near, d->cam, SV_SYNTH_LW_IDENTITY};
    return sv_synth_run(d->cl, d->k_synth, &a) ||
           sv_cl_read(d->cl, d->model, sizeof(float) * (size_t)g->nimages * nch * n, d->h_model,
                      "the fit's model") ? -1 : 0;
}

/* Pixels j < n of a set (planes of n) whose keep[j] is set moved to the
 * front, in order, in place (a pixel only moves down): samples, mask bytes
 * and their place in the tile, idx.  Returns how many. */
static int pack_pixels(float *samples, uint8_t *mask, int *idx, const uint8_t *keep, int n, int planes,
                       int nimg)
{
    int m = 0;
    for (int j = 0; j < n; j++)
        if (keep[j])
            idx[m++] = idx[j];
    for (int q = 0; q < planes; q++) {
        int i = 0;
        for (int j = 0; j < n; j++)
            if (keep[j])
                samples[(size_t)q * m + i++] = samples[(size_t)q * n + j];
    }
    for (int k = 0; k < nimg; k++) {
        int i = 0;
        for (int j = 0; j < n; j++)
            if (keep[j])
                mask[(size_t)k * m + i++] = mask[(size_t)k * n + j];
    }
    return m;
}

/* fit.outliers (docs/fit.md, "Outliers"): the samples far off the fit of
 * n pixels are masked (outliers.h), and the pixels that had any are fitted
 * again from the start (DFT, estimates, every loop) on what is left, up to
 * SV_OUTLIER_ROUNDS times while a round finds more.  They are fitted by
 * themselves, packed, where no pixel's place in the images matters (no
 * near light or camera); else the whole tile again.  The pixels that had
 * none keep their results bit for bit, those that had some carry the flag
 * `outliers`.  params and flags hold the fit on entry, in the layout the
 * device holds them. */
static int fit_outliers(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int n, int nch,
                        sv_band_at at, const float *samples, const uint8_t *mask, float *params,
                        uint32_t *flags, double *t_stage)
{
    const double t = sv_now();
    const int ni = g->nimages, planes = ni * nch;
    const int placed = cfg->light_distance > 0 || cfg->camera_distance > 0;
    double inner[ST_COUNT] = {0};   /* the refits' stages: counted as the outliers' time */
    int cur = n;                    /* the set on the device: cur pixels, d->h_idx their places */
    memcpy(d->h_pack, samples, sizeof(float) * (size_t)planes * n);
    memcpy(d->h_mask, mask, (size_t)ni * n);
    for (int p = 0; p < n; p++)
        d->h_idx[p] = p;
    for (int round = 0; round < SV_OUTLIER_ROUNDS; round++) {
        if (render_fit(d, g, cur, nch, at))
            return -1;
        if (sv_outliers_mask(d->h_pack, d->h_model, d->h_mask, ni, nch, cur, cfg->fit.outliers, d->h_marked,
                             d->h_scratch) == 0)
            break;
        int fitted = cur;
        if (!placed)
            fitted = cur = pack_pixels(d->h_pack, d->h_mask, d->h_idx, d->h_marked, cur, planes, ni);
        if (sv_fitdev_band(d, cfg, g, fitted, nch, at, d->h_pack, d->h_mask, inner) ||
            sv_cl_read(d->cl, d->params, sizeof(float) * SV_P_COUNT * (size_t)fitted, d->h_params,
                       "parameters") ||
            sv_cl_read(d->cl, d->flags, sizeof(uint32_t) * (size_t)fitted, d->h_flags, "flags"))
            return -1;
        for (int j = 0; j < fitted; j++) {
            int p = d->h_idx[j];
            if (placed && !d->h_marked[j] && !(flags[p] & SV_FLAG_OUTLIERS))
                continue;   /* the whole tile again: only the pixels with outliers change */
            for (int q = 0; q < SV_P_COUNT; q++)
                params[(size_t)q * n + p] = d->h_params[(size_t)q * fitted + j];
            /* `masked` stays the capture's (saturated, dark, transparent samples) */
            flags[p] = (d->h_flags[j] & ~SV_FLAG_MASKED) | (flags[p] & SV_FLAG_MASKED) | SV_FLAG_OUTLIERS;
        }
    }
    t_stage[ST_OUTLIERS] += sv_now() - t;
    return 0;
}

/* One band on the device: upload, DFT, estimate, LM stages (timed). */
int sv_fitdev_band(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                    int nch, sv_band_at at, const float *samples, const uint8_t *mask, double *t_stage)
{
    double t;
    if (sv_cl_write(d->cl, d->samples, sizeof(float) * g->nimages * nch * (size_t)npix, samples,
                    "samples") ||
        sv_cl_write(d->cl, d->mask, (size_t)g->nimages * npix, mask, "mask"))
        return -1;
    t = sv_now();
    if (fit_dft(d, g, npix))
        return -1;
    t_stage[ST_DFT] += sv_now() - t;
    t = sv_now();
    if (fit_estimate(d, cfg, g, npix))
        return -1;
    t_stage[ST_EST] += sv_now() - t;
    return cfg->fit.estimate_only ? 0 : fit_lm(d, cfg, g, npix, at, t_stage);
}

int sv_tile_scratch_alloc(sv_tile_scratch *t, const sv_geometry *g, int nch, int cap)
{
    memset(t, 0, sizeof *t);
    t->cap = cap;
    if (!(t->samples = malloc(sizeof(float) * g->nimages * nch * (size_t)cap)) ||
        !(t->mask = malloc((size_t)g->nimages * cap)) ||
        !(t->params = malloc(sizeof(float) * SV_P_COUNT * (size_t)cap)) ||
        !(t->flags = malloc(sizeof(uint32_t) * (size_t)cap))) {
        sv_tile_scratch_free(t);
        return sv_error("out of memory for a tile of %d pixels", cap);
    }
    return 0;
}

void sv_tile_scratch_free(sv_tile_scratch *t)
{
    free(t->samples);
    free(t->mask);
    free(t->params);
    free(t->flags);
    memset(t, 0, sizeof *t);
}

int sv_fitdev_chunk(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int nch, int npix,
                    sv_band_at at, int p0, int n, const float *samples, const uint8_t *mask, float *params,
                    uint32_t *flags, sv_tile_scratch *t, double *t_stage)
{
    /* the chunk's first pixel: p0 pixels into the band */
    sv_band_at own = {at.x, at.y + (at.col + p0) / at.width, at.width, (at.col + p0) % at.width};
    const int planes = g->nimages * nch, whole = n == npix;
    const float *s = samples;
    const uint8_t *m = mask;
    if (!whole) {   /* pack the chunk's pixels, plane by plane */
        for (int k = 0; k < planes; k++)
            memcpy(t->samples + (size_t)k * n, samples + (size_t)k * npix + p0, sizeof(float) * n);
        for (int k = 0; k < g->nimages; k++)
            memcpy(t->mask + (size_t)k * n, mask + (size_t)k * npix + p0, (size_t)n);
        s = t->samples;
        m = t->mask;
    }
    float *pout = whole ? params : t->params;
    uint32_t *fout = whole ? flags : t->flags;
    if (sv_fitdev_band(d, cfg, g, n, nch, own, s, m, t_stage) ||
        sv_cl_read(d->cl, d->params, sizeof(float) * SV_P_COUNT * (size_t)n, pout, "parameters") ||
        sv_cl_read(d->cl, d->flags, sizeof(uint32_t) * (size_t)n, fout, "flags") ||
        (cfg->fit.outliers > 0 && fit_outliers(d, cfg, g, n, nch, own, s, m, pout, fout, t_stage)))
        return -1;
    if (!whole) {   /* and the results back at their place */
        for (int j = 0; j < SV_P_COUNT; j++)
            memcpy(params + (size_t)j * npix + p0, t->params + (size_t)j * n, sizeof(float) * n);
        memcpy(flags + p0, t->flags, sizeof(uint32_t) * n);
    }
    return 0;
}

/* A band through the device in tiles of *tile pixels: one tile when the
 * band fits, else planes packed per tile (the kernels are per pixel, so
 * the results are the same bit for bit whatever the tiling).  When the
 * device runs out of memory the buffers are made again for half the
 * pixels, it is said, and the band starts over; *tile keeps the size that
 * worked for the next bands. */
int sv_fitdev_band_tiled(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                          int nch, sv_band_at at, const float *samples, const uint8_t *mask, float *params,
                          uint32_t *flags, int *tile, double *t_stage)
{
    sv_tile_scratch t = {0};
    int rc = -1;
    for (;;) {
        int failed = 0;
        if (*tile < npix && !t.samples && sv_tile_scratch_alloc(&t, g, nch, *tile))
            goto done;
        for (int p0 = 0; p0 < npix && !failed; p0 += *tile) {
            int n = npix - p0 < *tile ? npix - p0 : *tile;
            failed = sv_fitdev_chunk(d, cfg, g, nch, npix, at, p0, n, samples, mask, params, flags, &t,
                                     t_stage) != 0;
        }
        if (!failed)
            break;
        if (!sv_cl_is_out_of_memory(d->cl->last_error) || *tile <= 256)
            goto done;
        sv_info("fit: the device ran out of memory with tiles of %d pixels (%s); "
                "retrying with %d\n", *tile, sv_error_message(), *tile / 2);
        *tile /= 2;
        d->cl->last_error = CL_SUCCESS;
        sv_tile_scratch_free(&t);
        sv_fitdev_release_tile(d);
        if (sv_fitdev_tile(d, cfg, g, nch, (size_t)*tile)) {
            if (sv_cl_is_out_of_memory(d->cl->last_error) && *tile > 256)
                continue;   /* the buffers themselves: halve again */
            goto done;
        }
    }
    rc = 0;
done:
    sv_tile_scratch_free(&t);
    return rc;
}

