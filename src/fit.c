/* fit.c: `svbrdf fit`: the capture streamed band by band through the DFT and
 * Fourier-estimate kernels, then the Levenberg-Marquardt stages, into the
 * output maps; the checks before the work are in fitcheck.c, the summary's
 * quantiles and hints in fitsummary.c. */
#include "pipeline.h"
#include "fitcheck.h"
#include "fitsummary.h"
#include "align.h"
#include "calibrate.h"
#include "capture.h"
#include "checkpoint.h"
#include "interrupt.h"
#include "outlock.h"
#include "brackethint.h"
#include "cliphint.h"
#include "clrt.h"
#include "fitdev.h"
#include "fitshare.h"
#include "fsutil.h"
#include "geometry.h"
#include "hash.h"
#include "maps.h"
#include "mpisplit.h"
#include "msg.h"
#include "nearlight.h"
#include "postwrite.h"
#include "progress.h"
#include "prefetch.h"
#include "../kernels/flags.h"
#include "../kernels/params.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

/* Memory a band needs per pixel, host and device together (PoCL's device
 * memory is host memory): samples, mask, parameters (twice on the host: the
 * band being written and the band being fitted; twice on the device: the
 * estimates are kept), flags, spectra; with fit.outliers the model at
 * every sample (on both), the refitted pixels' samples, mask, parameters
 * and flags (fitdev.h). */
static size_t bytes_per_pixel(const sv_fit_config *cfg, const sv_geometry *g, int nch)
{
    const size_t planes = sizeof(float) * g->nimages * nch;
    size_t host = planes + g->nimages + 2 * (sizeof(float) * SV_P_COUNT + 4);
    size_t dev = planes + g->nimages + 2 * sizeof(float) * SV_P_COUNT + 4 +
                 2 * sizeof(float) * g->nharmonics * nch;
    if (cfg->fit.outliers > 0) {
        host += 2 * planes + g->nimages + 2 + sizeof(float) * SV_P_COUNT + 4 + sizeof(int);
        dev += planes;
    }
    return host + dev;
}

/* What the program holds whatever the band: OpenCL and OpenCV runtimes,
 * compiled kernels (measured about 140 MiB with PoCL). */
#define SV_FIXED_MEMORY_MB 160.0

/* Rows per band: as many as memory_limit_mb allows (and the device's
 * largest allocation), at most tile.rows when it is given. */
static int band_rows(const sv_fit_config *cfg, const sv_cl *cl, const sv_geometry *g, int nch,
                     int w, int h, size_t whole_bytes)
{
    /* the reader fills a second band of samples and mask meanwhile */
    double per_row = (double)bytes_per_pixel(cfg, g, nch) * w +
                     ((double)sizeof(float) * g->nimages * nch + g->nimages) * w +
                     (double)g->nimages * w * nch * 2 /* reader rows */ + 64.0 * w * 4 /* map rows */;
    double budget = (cfg->memory_limit_mb - SV_FIXED_MEMORY_MB) * 1048576.0;
    /* images decoded whole (OpenEXR, interlaced PNG, OpenCV's formats;
     * a TIFF's strips, whole where it is one) stay in memory all run: the bands take what they leave, but at
     * least a quarter of the budget, with a warning when that exceeds the
     * limit (refusing would stop runs that fit the machine, if not the
     * limit) */
    if (whole_bytes > 0 && budget > 0) {
        double left = budget - (double)whole_bytes;
        if (left < budget / 4) {
            sv_warn("%s: the input images decoded whole (OpenEXR, interlaced PNG, TIFF in one strip "
                    "or formats OpenCV reads) take %.0f MiB, and memory_limit_mb %.0f leaves %.0f "
                    "beside the runtime: the run may take more; raise memory_limit_mb, or give PNG "
                    "(non-interlaced), PPM or TIFF in strips or tiles, which are streamed "
                    "(docs/inputs.md, \"Streaming\")\n",
                    cfg->file, (double)whole_bytes / 1048576.0, cfg->memory_limit_mb,
                    budget / 1048576.0);
            left = budget / 4;
        }
        budget = left;
    }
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

/* Waits for the band being written, if any: *waited gets the time the fit
 * waited, *own the write's own time (0 before the first band). */
static int wait_writer(sv_postwrite *pw, double *waited, double *own)
{
    double t = sv_now();
    int rc = sv_postwrite_wait(pw);
    *waited += sv_now() - t;
    *own += pw->task.seconds;
    return rc;
}

/* Names the run for --resume: the configuration's text, the band height,
 * the region's size, the devices and the stages. */
static void run_key(const sv_fit_config *cfg, const sv_fit_device *devs, int ndev, int band, int w,
                    int h, char *out, size_t n)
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
    snprintf(extra, sizeof extra, "|band %d|%dx%d|estimate %d", band, w, h, cfg->fit.estimate_only);
    hash = sv_fnv1a(hash, extra, strlen(extra));
    for (int k = 0; k < cfg->nsets; k++) {   /* --set changes the run as the file does */
        hash = sv_fnv1a(hash, "|set ", 5);
        hash = sv_fnv1a(hash, cfg->sets[k], strlen(cfg->sets[k]));
    }
    for (int k = 0; k < ndev; k++) {
        snprintf(extra, sizeof extra, "|%s|%s", devs[k].cl->info.name, devs[k].cl->info.driver);
        hash = sv_fnv1a(hash, extra, strlen(extra));
    }
    /* a recentred pass (fit.one_ring_rule.recentre) names its centre,
     * which --resume reads back (sv_checkpoint_kept_alpha) */
    if (cfg->fit.recentred_from > 0)
        snprintf(out, n, "%016llx alpha=%.9g", (unsigned long long)hash, cfg->fit.prior_alpha);
    else
        snprintf(out, n, "%016llx", (unsigned long long)hash);
}

/* Opens the selected devices (several: docs/fit.md, "Several devices"). */
static int open_devices(const sv_device_sel *sel, sv_fit_device *devs, int ndev)
{
    for (int k = 0; k < ndev; k++)
        if (!(devs[k].cl = sv_cl_open(&sel[k])))
            return ndev > 1 ? sv_error_prefix("device %d of %d: ", k + 1, ndev) : -1;
    return 0;
}

/* After a first pass: where the pixels the capture determines centre far
 * from the one-ring rule's alpha and fit.one_ring_rule.recentre lets the
 * rule move that way, that centre, to fit every pixel again at; else 0. */
static double rule_recentre_pick(const sv_fit_config *cfg, const sv_fit_tally *t)
{
    const double centre = sv_fit_rule_recentre(cfg, t);
    const int way = cfg->fit.recentre;
    return centre > 0 && (way == SV_RECENTRE_BOTH || (way == SV_RECENTRE_ROUGHER && centre > cfg->fit.prior_alpha))
               ? centre : 0;
}

/* Says what the first pass found: the refit at NEXT (> 0), or where the
 * determined pixels centre (the hint where that is far). */
static void rule_recentre_say(const sv_fit_config *cfg, const sv_fit_tally *t, double next)
{
    const double alpha = cfg->fit.prior_alpha;
    const double share = t->pixels > 0 ? 100.0 * (double)t->determined / (double)t->pixels : 0;
    if (next > 0)
        sv_info("fit: the %.1f%% of the pixels whose roughness this capture determines have a mean roughness "
                "sqrt(alpha_x alpha_y) of %.3g (geometric mean), %.1f times the one-ring rule's %.3g that "
                "the others were pulled towards: every pixel is fitted again with the rule centred on %.3g "
                "(fit.one_ring_rule.recentre \"%s\"), and its maps replace these\n", share, next,
                next / alpha, alpha, next, sv_recentre_names[cfg->fit.recentre]);
    else if (sv_fit_rule_recentre(cfg, t) > 0)
        sv_fit_rule_hint(cfg, t);
    else if (cfg->fit.recentre != SV_RECENTRE_NEVER && t->determined >= 100 && t->determined >= t->pixels / 20)
        sv_info("fit: the %.1f%% of the pixels whose roughness this capture determines have a mean roughness "
                "of %.3g, within a factor 1.5 of the one-ring rule's %.3g: the rule stays centred there\n",
                share, sv_fit_tally_centre(t), alpha);
}

/* What a pass leaves for the next (fit.one_ring_rule.recentre): the
 * centre to refit at (0: none), and whether the pass only found that an
 * interrupted run had reached its refit, which resumes (nothing fitted). */
typedef struct {
    double recentre;
    int refit_kept;
    sv_warp *warps;   /* the images' registration ("align"): estimated by the first pass,
                       * reused by the refit, freed by sv_run_fit */
} fit_pass_out;

/* One pass over the capture, into the output folder; *lockp, the folder's
 * lock, is taken by the first pass and released by the caller. */
static int fit_pass(const sv_fit_config *cfg, sv_outlock **lockp, fit_pass_out *po)
{
    sv_capture *cap = NULL;
    sv_geometry geo = {0};
    sv_fit_device devs[SV_MAX_DEVICES] = {{0}};
    sv_share_stats share[SV_MAX_DEVICES] = {{0}};
    int ndev = cfg->ndevices > 0 ? cfg->ndevices : 1, chunk = 0;
    const sv_device_sel *sel = cfg->ndevices > 0 ? cfg->devices : &cfg->device;
    /* under mpirun: rank 0 alone writes; each rank takes one device of the
     * list in turn and fits the bands b with b mod size = rank */
    const int me = sv_mpi_world.rank, ranks = sv_mpi_world.size, root = me == 0;
    /* a recentred second pass (fit.one_ring_rule.recentre): the first said
     * and did what is the same for both */
    const int refit = cfg->fit.recentred_from > 0;
    sv_maps *maps = NULL;
    sv_checkpoint *ck = NULL;
    int reused = 0, clip_said = 0, clip_next = 0, bracket_said = 0;
    float *samples[2] = {NULL, NULL}, *params_buf[2] = {NULL, NULL};
    sv_fit_tally tally = {0};   /* rank 0's: every band's pixels, for the closing summary */
    uint8_t *mask[2] = {NULL, NULL};
    sv_prefetch pf = {0};
    sv_postwrite pw = {0};
    int cur = 0, out = 0;   /* cur: the samples being fitted; out: the parameters being filled */
    uint32_t *flags_buf[2] = {NULL, NULL};
    int rc = -1, band, w, h, nch, tile;
    long long total, done = 0;   /* a huge capture's pixel count passes 2^31 */
    size_t maxpix;
    long ks_capped = 0;
    double irradiance[3] = {1, 1, 1};
    sv_warp *warps = po->warps;   /* po's: a refit's come from the first pass */
    double *wmat = NULL;
    /* t_write: the fit's waits for the writer; t_writer: the writes' own time */
    double t0, t_read = 0, t_wait = 0, t_dev = 0, t_write = 0, t_writer = 0, t, t_stage[ST_COUNT] = {0};
    sv_progress prog;

    /* everything that can be wrong with the input is found before any work */
    if (!(cap = sv_capture_open(cfg))) {
        sv_error_prefix("%s: ", cfg->file);
        return -1;
    }
    w = cap->roi.width;
    h = cap->roi.height;
    nch = cap->channels;
    total = (long long)w * h;
    if (sv_fit_check_samples(cfg, nch))
        goto done;
    sv_fit_check_transfer(cfg, cap);
    sv_fit_check_exif(cfg);
    sv_fit_check_pages(cfg, cap);
    if (ranks > 1) {
        if (cfg->resume) {
            sv_error("--resume: not under mpirun (resume the run as one process)");
            goto done;
        }
        sel += me % ndev;
        ndev = 1;
    }
    /* a dry run proves the folder could be made and written, and makes nothing */
    if ((root && (cfg->dry_run ? sv_check_output_dir(cfg->output.folder) : sv_make_output_dir(cfg->output.folder))) ||
        sv_geometry_build(cfg->rings, cfg->nrings, &geo) ||
        open_devices(sel, devs, ndev) || (band = band_rows(cfg, devs[0].cl, &geo, nch, w, h, cap->whole_bytes)) < 0 ||
        (ranks > 1 && sv_mpi_min_int(&band)))   /* every rank cuts the same bands */
        goto done;
    /* no other run may write the folder (nor its dry run find it held);
     * taken once every rank has its device, so that a rank that has none
     * stops the run before the folder holds anything */
    if (root && !*lockp && (cfg->dry_run ? sv_outlock_check(cfg->output.folder)
                                         : !(*lockp = sv_outlock_take(cfg->output.folder, "svbrdf fit"))))
        goto done;
    char text[256];   /* the flat field's and the light scales' summaries */
    if (cap->flat.coef)
        sv_info("fit: flat field from the card's images, divided out: %s\n",
                sv_flat_field_describe(&cap->flat, text, sizeof text));
    if (cap->near_l)
        sv_info("fit: lights %g image widths from %s: the full fit "
                "sees each at its own direction from each pixel; %s%s\n", cfg->light_distance,
                sv_near_centre_text(cfg->light_centre, 1, text, sizeof text),
                cap->flat.coef ? "the field's cosine of that direction taken back out"
                               : "their inverse square divided out",
                cfg->fit.estimate_only ? " (the Fourier estimates, all --estimate-only writes, take "
                                         "the rings' directions)" : "");
    if (cfg->camera_distance > 0)
        sv_info("fit: the camera %g image widths over the images' centre (camera_distance): the full fit "
                "sees each pixel from its own view%s\n", cfg->camera_distance,
                cfg->fit.estimate_only ? " (the Fourier estimates, all --estimate-only writes, take the "
                                         "view +z)" : "");
    if (cfg->calibration.mode) {
        if (sv_calibrate(cfg, cap, irradiance))
            goto done;
        for (int c = 0; c < 3; c++)
            cap->inv_irradiance[c] = (float)(1.0 / irradiance[c]);
        sv_info("fit: calibration: irradiance %.6g %.6g %.6g (%s): kd and ks are absolute\n",
                irradiance[0], irradiance[1], irradiance[2],
                cfg->calibration.mode == SV_CALIB_WHITE ? "from the white patch" : "given");
        if (cap->light_scale)
            sv_info("fit: calibration: each image's light divided out (per_image): %s\n",
                    sv_light_scale_describe(cap, text, sizeof text));
    }
    if (cfg->align.enabled && cfg->dry_run) {
        sv_info("fit: dry run: the images would be registered first (\"align\", a pass over them; "
                "`svbrdf align` runs it alone)\n");
    } else if (cfg->align.enabled) {
        /* register first (a pass over the images of its own), then every
         * band is resampled through the warps */
        char path[PATH_MAX], *text;
        if ((!warps && !(warps = po->warps = calloc((size_t)cfg->ninputs, sizeof *warps))) ||
            !(wmat = malloc(sizeof(double) * 9 * cfg->ninputs))) {
            sv_error("out of memory");
            goto done;
        }
        if (refit)   /* the first pass's, on the same images */
            sv_info("fit: the images registered as the first pass registered them (warps.json)\n");
        else if (sv_align_estimate(cfg, &cap->flat, warps))
            goto done;
        for (int k = 0; k < cfg->ninputs; k++)
            memcpy(wmat + 9 * k, warps[k].w, sizeof(double) * 9);
        if (sv_capture_set_warps(cap, wmat, band) || !(text = sv_align_json(cfg, warps)))
            goto done;
        int failed = root && sv_write_file_atomic(sv_join(path, sizeof path, cfg->output.folder,
                                                          "warps.json"), text);
        free(text);
        if (failed)
            goto done;
    }
    maxpix = (size_t)band * (size_t)w;
    for (int b = 0; b < 2; b++) {   /* the band being fitted, and the next being read */
        samples[b] = malloc(sizeof(float) * geo.nimages * nch * maxpix);
        mask[b] = malloc((size_t)geo.nimages * maxpix);
    }
    for (int b = 0; b < 2; b++) {   /* the band being fitted, and the last being written */
        params_buf[b] = malloc(sizeof(float) * SV_P_COUNT * maxpix);
        flags_buf[b] = malloc(sizeof(uint32_t) * maxpix);
    }
    if (!samples[0] || !samples[1] || !mask[0] || !mask[1] || !params_buf[0] || !params_buf[1] ||
        !flags_buf[0] || !flags_buf[1]) {
        sv_error("out of memory for a band of %d rows of %d pixels", band, w);
        goto done;
    }
    tile = (int)maxpix;
    if (ndev > 1) {
        /* shared bands go in chunks: several per device per band, so that
         * a fast device can take more */
        chunk = (int)(maxpix / (4 * (size_t)ndev));
        chunk = chunk < 64 ? 64 : chunk > 65536 ? 65536 : chunk;
        tile = chunk;
    }
    for (int k = 0; k < ndev; k++) {
        int t_k = tile;
        if (sv_fitdev_open(&devs[k], cfg, &geo, nch, cap->width, cap->height))
            goto done;
        while (sv_fitdev_tile(&devs[k], cfg, &geo, nch, (size_t)t_k)) {
            /* not even the first tile's buffers: try smaller tiles now */
            if (!sv_cl_is_out_of_memory(devs[k].cl->last_error) || t_k <= 256)
                goto done;
            sv_info("fit: the device ran out of memory with tiles of %d pixels (%s); retrying with %d\n",
                    t_k, sv_error_message(), t_k / 2);
            t_k /= 2;
            devs[k].cl->last_error = CL_SUCCESS;
            sv_fitdev_release_tile(&devs[k]);
        }
        if (ndev > 1 && t_k < chunk)   /* every device must take a whole chunk */
            chunk = t_k;
        if (ndev == 1)
            tile = t_k;
    }
    /* how the inputs are read: a misread transfer or depth shows here first */
    char codes[48];
    if (cap->bits == 32)
        snprintf(codes, sizeof codes, "%s float", nch == 3 ? "RGB" : "gray");
    else
        snprintf(codes, sizeof codes, "%s %d-bit %s", nch == 3 ? "RGB" : "gray", cap->bits,
                 sv_transfer_names[cfg->transfer]);
    sv_info("fit: %dx%d pixels, %d images (%s) in %d ring%s, %s, %d-row bands, on '%s' (%s), "
            "%d pixel%s per work-item%s\n", w, h, geo.nimages, codes, geo.nrings, geo.nrings > 1 ? "s" : "",
            sv_distribution_names[cfg->distribution], band, devs[0].cl->info.name,
            devs[0].cl->info.platform_name, devs[0].lanes, devs[0].lanes > 1 ? "s" : "",
            cfg->fit.double_precision ? ", in double precision" : "");
    if (cfg->nbrackets) {
        char list[160] = "";
        for (int b = 0; b < cfg->nbrackets; b++) {
            char e[32];
            size_t used = strlen(list);
            snprintf(list + used, sizeof list - used, "%s%s", b ? ", " : "",
                     sv_bracket_exposure_text(cfg, b, e, sizeof e));
        }
        sv_info("fit: %d bracket%s of shorter exposure%s (over the inputs': %s) fill%s in the samples the "
                "inputs saturate (docs/inputs.md, \"Exposure brackets\")\n", cfg->nbrackets,
                cfg->nbrackets == 1 ? "" : "s", cfg->nbrackets == 1 ? "" : "s", list,
                cfg->nbrackets == 1 ? "s" : "");
    }
    /* what the configuration was read with, before any work (a refit's
     * first pass said it) */
    if (cfg->nsets > 0 && !refit) {
        char list[1024];
        size_t used = 0;
        list[0] = '\0';
        for (int k = 0; k < cfg->nsets && used < sizeof list; k++) {
            int n = snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", cfg->sets[k]);
            used += n > 0 ? (size_t)n : 0;
        }
        sv_info("fit: %s read with %d --set: %s\n", cfg->file, cfg->nsets, list);
    }
    if (!refit)
        sv_fit_hint_one_elevation(cfg);
    if (ranks > 1)
        sv_info("fit: %d processes (mpirun): band b is fitted by rank b mod %d, each on its own device; "
                "rank 0 writes (its own figures below)\n", ranks, ranks);
    for (int k = 1; k < ndev; k++)
        sv_info("fit: and on '%s' (%s), %d pixel%s per work-item: the devices share each band in "
                "chunks of %d pixels\n", devs[k].cl->info.name, devs[k].cl->info.platform_name,
                devs[k].lanes, devs[k].lanes > 1 ? "s" : "", chunk);
    for (int k = 0; k < ndev; k++) {
        if (devs[k].step_budget > 0 && devs[k].loop_limit > 0)
            sv_info("fit: '%s' ends a work-item's loops after %d iterations: its LM kernels run %d "
                    "steps a launch and go on in the next (docs/fit.md, \"Loop limits\")\n",
                    devs[k].cl->info.name, devs[k].loop_limit, devs[k].step_budget);
        else if (devs[k].step_budget > 0)
            sv_info("fit: on '%s' the LM kernels run %d steps a launch (fit.step_budget) and go on "
                    "in the next\n", devs[k].cl->info.name, devs[k].step_budget);
    }
    if (cfg->dry_run) {
        int nbands = (h + band - 1) / band;
        sv_info("fit: dry run: the configuration, the %d inputs' headers%s, the output folder, the "
                "device%s and the kernels are in order; %d band%s of %d rows (memory_limit_mb %.0f) "
                "would be fitted%s into %s. Nothing fitted, nothing written (the samples themselves: "
                "`svbrdf inspect`)\n", geo.nimages, cfg->nbrackets ? " and their brackets'" : "",
                ndev > 1 ? "s" : "", nbands, nbands == 1 ? "" : "s", band, cfg->memory_limit_mb,
                cfg->fit.estimate_only ? " (Fourier estimates only)" : "", cfg->output.folder);
        if (cfg->fit.recentre != SV_RECENTRE_NEVER && !cfg->fit.estimate_only)
            sv_info("fit: dry run: where the first pass finds this material's roughness a factor 1.5 or "
                    "more %s the one-ring rule's %.3g, every pixel is fitted again centred there "
                    "(fit.one_ring_rule.recentre \"%s\")\n",
                    cfg->fit.recentre == SV_RECENTRE_BOTH ? "from" : "above", cfg->fit.prior_alpha,
                    sv_recentre_names[cfg->fit.recentre]);
        rc = 0;
        goto done;
    }
    char key[96];
    run_key(cfg, devs, ndev, band, w, h, key, sizeof key);
    if (root && cfg->resume && cfg->fit.recentre != SV_RECENTRE_NEVER && !refit &&
        (po->recentre = sv_checkpoint_kept_alpha(cfg->output.folder, key)) > 0) {
        /* interrupted in its refit: this pass was done; the refit resumes */
        sv_info("fit: --resume: the interrupted run had fitted its first pass and was fitting every "
                "pixel again with the one-ring rule centred on %.3g: it goes on there\n", po->recentre);
        po->refit_kept = 1;
        rc = 0;
        goto done;
    }
    {
        sv_maps_spec spec = {cfg->output.folder, w, h, nch, cfg->distribution, cfg->output.formats,
                             cfg->fit.estimate_only ? "fourier-estimate" : "fit", 1, cfg->file,
                             cap->roi.x, cap->roi.y, cfg->calibration.mode ? "absolute" : "image",
                             {irradiance[0], irradiance[1], irradiance[2]}, !cfg->fit.estimate_only,
                             warps ? "warps.json" : NULL, (const char *const *)cfg->sets, cfg->nsets,
                             cap->light_scale, cap->light_scale ? cap->nimages : 0,
                             (const char *const *)cfg->inputs, cfg->ninputs,
                             cfg->fit.estimate_only ? 0 : cfg->fit.prior_weight > 0 ? cfg->fit.prior_alpha : 0,
                             cfg->fit.prior_weight, cfg->fit.recentre, cfg->fit.recentred_from};
        if (root && !(maps = sv_maps_create(&spec)))
            goto done;
    }
    if (root && !(ck = sv_checkpoint_open(cfg->output.folder, key, cfg->resume)))
        goto done;
    t0 = sv_now();
    sv_progress_begin(&prog);
    /* under mpirun a run is resumed as one process, and compare resumes
     * none: no hint */
    if (root && ranks == 1 && !cfg->unresumable) {
        char kept[PATH_MAX + 16];
        snprintf(kept, sizeof kept, "%s/.svbrdf-bands", cfg->output.folder);
        sv_interrupt_arm(kept, (h + band - 1) / band, sv_progress_on_screen(&prog),
                         *lockp ? sv_outlock_file(*lockp) : NULL);
    }
    if (sv_prefetch_start(&pf, cap, h < band ? h : band, samples[0], mask[0]))
        goto done;
    for (int y0 = 0; y0 < h; y0 += band) {
        int rows = h - y0 < band ? h - y0 : band, npix = rows * w;
        float *params = params_buf[out];
        uint32_t *flags = flags_buf[out];
        t = sv_now();
        if (sv_prefetch_wait(&pf))   /* this band's rows */
            goto done;
        t_wait += sv_now() - t;
        t_read += pf.task.seconds;
        /* between two reads, the counts are still; looked at some 64 times
         * a run (a scan of the counts each, 65536 codes or 2^19 float bins a
         * channel), not after every band of a capture cut into thousands */
        if (root && !clip_said && (y0 + rows >= clip_next || y0 + rows >= h)) {
            clip_said = sv_clip_warn(cfg->file, cap, y0 + rows, h, sv_progress_on_screen(&prog));
            clip_next = y0 + rows + (h + 63) / 64;
        }
        if (root && cap->nbrackets && !bracket_said)   /* a count a bracket: no scan */
            bracket_said = sv_bracket_warn(cfg->file, cfg, cap, sv_progress_on_screen(&prog));
        if (y0 + band < h &&   /* the next band's, while the device works */
            sv_prefetch_start(&pf, cap, h - y0 - band < band ? h - y0 - band : band,
                              samples[cur ^ 1], mask[cur ^ 1]))
            goto done;
        const int bi = y0 / band, owner = bi % ranks;
        const sv_band_at at = {cap->roi.x, cap->roi.y + y0, w, 0};
        t = sv_now();
        if (owner != me) {
            /* another rank's band: rank 0 receives it, the others go on */
            if (root && sv_mpi_recv_band(bi, owner, params, (size_t)SV_P_COUNT * npix, flags, (size_t)npix))
                goto done;
        } else if (cfg->resume && sv_checkpoint_has(ck, y0 / band, npix)) {
            /* done before the interruption: the stored values, bit for bit */
            if (sv_checkpoint_load(ck, y0 / band, npix, params, flags))
                goto done;
            reused++;
        } else if ((ndev == 1 ? sv_fitdev_band_tiled(&devs[0], cfg, &geo, npix, nch, at, samples[cur],
                                                     mask[cur], params, flags, &tile, t_stage)
                              : sv_fit_band_shared(devs, ndev, cfg, &geo, npix, nch, at, samples[cur],
                                                   mask[cur], params, flags, chunk, share)) ||
                   (!root && sv_mpi_send_band(bi, params, (size_t)SV_P_COUNT * npix, flags, (size_t)npix))) {
            goto done;
        }
        if (root && sv_checkpoint_save(ck, y0 / band, npix, params, flags))
            goto done;
        sv_interrupt_bands(bi + 1);
        t_dev += sv_now() - t;
        if (!root) {   /* the other ranks write nothing */
            cur ^= 1;
            continue;
        }
        sv_fit_tally_band(&tally, params, flags, (size_t)npix);
        for (int p = 0; p < npix; p++) {
            int capped = 0;
            for (int c = 0; c < nch; c++)
                capped |= params[(SV_P_KS + c) * npix + p] >= cfg->fit.ks_max * exp(-SV_KS_AT_MAX_LOG);   /* lm.cl's at_bound */
            ks_capped += capped;
        }
        /* the last band's write ends, and this one's begins while the
         * device fits the next */
        if (wait_writer(&pw, &t_write, &t_writer) ||
            sv_postwrite_start(&pw, maps, rows, params, flags))
            goto done;
        done += npix;
        sv_progress_update(&prog, refit ? "fit: second pass, band" : "fit: band", y0 / band + 1, (h + band - 1) / band, done, total, "pixels", "px/s");
        cur ^= 1;
        out ^= 1;
    }
    if (wait_writer(&pw, &t_write, &t_writer))
        goto done;
    rc = root ? sv_maps_finish(maps) : 0;
    maps = NULL;
    if (rc == 0 && root) {
        sv_interrupt_disarm();   /* the bands go: a stop now keeps none */
        /* but for a refit's: until its own replace them, they let a run
         * stopped between the passes resume the first whole */
        po->recentre = refit || cfg->fit.estimate_only ? 0 : rule_recentre_pick(cfg, &tally);
        if (po->recentre > 0)
            sv_checkpoint_close(ck);
        else
            sv_checkpoint_remove(ck);
        ck = NULL;
        if (reused)
            sv_info("fit: resumed: %d band%s from the interrupted run\n", reused,
                    reused > 1 ? "s" : "");
        if (cap->nbrackets) {
            long read = 0;
            for (int k = 0; k < cap->nimages; k++)
                read += cap->opaque[k];
            sv_info("fit: brackets: %ld samples saturated in the inputs taken from shorter exposures "
                    "(%.2f%% of the samples read)\n", cap->filled, read ? 100.0 * cap->filled / read : 0.0);
        }
        static const char *const names[SV_FLAG_COUNT] = {
            "masked", "isotropic", "no_signal", "at_bound", "not_converged", "ill_determined",
            "estimate_only", "too_few_samples", "background", "relight_uncertain", "outliers"};
        double el = sv_now() - t0;
        struct rusage ru;
        sv_info("fit: %lld pixels in %.2f s (%.0f px/s): read %.2f s (waited for %.2f s of it: the "
                "rest overlapped the device), device %.2f s, write %.2f s (waited for %.2f s of it)\n",
                total, el, el > 0 ? total / el : 0.0, t_read, t_wait, t_dev, t_writer, t_write);
        if (ndev > 1) {
            sv_info("fit: shared among %d devices:", ndev);
            for (int k = 0; k < ndev; k++) {
                sv_info(" '%s' %.1f%%", devs[k].cl->info.name, 100.0 * share[k].pixels / (double)total);
                for (int st = 0; st < ST_COUNT; st++)
                    t_stage[st] += share[k].t_stage[st];
            }
            sv_info(" of the pixels\n");
        }
        sv_info("fit: device time per stage%s:", ndev > 1 ? " (summed over the devices)" : "");
        for (int st = 0; st < ST_COUNT; st++)
            if (t_stage[st] > 0)
                sv_info(" %s %.2f s (%.0f px/s)", sv_stage_names[st], t_stage[st], total / t_stage[st]);
        sv_info("\n");
        getrusage(RUSAGE_SELF, &ru);
        sv_info("fit: peak memory %.0f MiB (memory_limit_mb %.0f)\n", ru.ru_maxrss / 1024.0,
                cfg->memory_limit_mb);
        sv_info("fit: median relative residual %.3g; flagged:", sv_res_median(tally.hist, total));
        for (int b = 0; b < SV_FLAG_COUNT; b++)
            if (tally.nflag[b])
                sv_info(" %s %.1f%%", names[b], 100.0 * tally.nflag[b] / total);
        sv_info("\n");
        sv_fit_retry_hint(cfg, tally.hist, total);
        if (refit || cfg->fit.estimate_only)
            sv_fit_rule_hint(cfg, &tally);
        else
            rule_recentre_say(cfg, &tally, po->recentre);
        sv_fit_saturation_hint(cap);
        sv_fit_ks_max_hint(cfg, ks_capped, total);
        char shown[PATH_MAX];
        sv_shown_path(shown, sizeof shown, cfg->output.folder);
        if (po->recentre <= 0)   /* else the refit's are */
            printf("maps written to %s (manifest %s/maps.json)\n", shown, shown);
    }
done:
    if (pf.task.running || pw.task.running) {   /* a failure while a band was being read or written */
        char keep[2048];
        snprintf(keep, sizeof keep, "%s", sv_error_message());
        sv_prefetch_wait(&pf);
        sv_postwrite_wait(&pw);
        sv_error("%s", keep);
    }
    sv_interrupt_disarm();
    sv_checkpoint_close(ck);   /* kept on failure: --resume continues from it */
    sv_maps_abort(maps);
    for (int k = 0; k < ndev; k++)
        sv_fitdev_release(&devs[k]);
    sv_capture_close(cap);
    free(wmat);
    sv_geometry_free(&geo);
    for (int b = 0; b < 2; b++) {
        free(samples[b]);
        free(mask[b]);
    }
    for (int b = 0; b < 2; b++) {
        free(params_buf[b]);
        free(flags_buf[b]);
    }
    if (rc && ranks > 1)
        sv_error_prefix("rank %d of %d: ", me, ranks);
    return rc;
}

int sv_run_fit(const sv_fit_config *cfg)
{
    sv_outlock *lock = NULL;   /* rank 0's: the folder is this run's alone, through both passes */
    fit_pass_out po = {0, 0, NULL};
    int rc = fit_pass(cfg, &lock, &po);
    if (rc == 0 && cfg->fit.recentre != SV_RECENTRE_NEVER && !cfg->dry_run && !cfg->fit.estimate_only) {
        if (sv_mpi_world.size > 1) {   /* rank 0 counted the pixels: every rank refits, or none */
            int code = sv_mpi_world.rank == 0 ? (int)lround(po.recentre * 1e6) : INT_MAX;
            rc = sv_mpi_min_int(&code);
            po.recentre = code / 1e6;
        }
        if (rc == 0 && po.recentre > 0) {
            sv_fit_config again = *cfg;   /* shallow: cfg keeps what it points to */
            again.fit.recentred_from = cfg->fit.prior_alpha;
            again.fit.prior_alpha = po.recentre;
            again.resume = po.refit_kept;
            fit_pass_out last = {0, 0, po.warps};
            rc = fit_pass(&again, &lock, &last);
        }
    }
    sv_outlock_release(lock);   /* after the .partial files are gone */
    free(po.warps);
    return rc;
}
