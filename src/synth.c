/* synth.c: `svbrdf synth`: N 16-bit (or 8-bit) PNGs rendered on the OpenCL
 * device from a procedural scene, the scene's ground-truth maps under
 * truth/, and fit.json, a ready-to-run fit configuration. */
#include "pipeline.h"
#include "clrt.h"
#include "fsutil.h"
#include "geometry.h"
#include "interrupt.h"
#include "maps.h"
#include "msg.h"
#include "nearlight.h"
#include "outlock.h"
#include "../kernels/rng.h"
#include "exrio.h"
#include "pngio.h"
#include "progress.h"
#include "scenes.h"
#include "srgb.h"
#include "synthkernel.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *sv_kernel_options(char *buf, size_t n, int channels, int distribution)
{
    snprintf(buf, n, "-DSV_NCH=%d -DSV_DIST=%d", channels, distribution);
    return buf;
}

static uint16_t quantize(double v, const sv_synth_config *cfg)
{
    if (cfg->bit_depth > 16)
        return 0;   /* float images are not quantised */
    const double maxcode = (double)((1 << cfg->bit_depth) - 1);
    double code;
    if (cfg->transfer == SV_TRANSFER_SRGB) {
        double b = cfg->black_level / maxcode;
        double blin = sv_srgb_decode(b);
        double e = v + blin;
        code = maxcode * sv_srgb_encode(e < 0 ? 0 : e);
    } else {
        code = v * maxcode + cfg->black_level;
    }
    code = floor(code + 0.5);
    return (uint16_t)(code < 0 ? 0 : code > maxcode ? maxcode : code);
}

/* light_distance: image i's light at that many image widths from the
 * rig's axis (light_centre), in its ring's direction; pixel (x, y) then receives
 * (D W)^2 / |L - P|^2 of the light the centre does, and sees it along
 * its own direction, returned in dir (docs/model.md, "A near light"; the
 * kernel renders with that direction).  With misalign's WARP (image i's
 * pixel to the reference's point) P is the sample's point that the pixel
 * shows: the camera moved, the lamps did not. */
static double near_light(const sv_synth_config *cfg, const sv_geometry *geo, int i, int x, int y,
                         const double *warp, double dir[3])
{
    const double l[3] = {geo->lights[4 * i], geo->lights[4 * i + 1], geo->lights[4 * i + 2]};
    if (!(cfg->light_distance > 0)) {
        dir[0] = l[0];
        dir[1] = l[1];
        dir[2] = l[2];
        return 1.0;
    }
    double u = x + 0.5, v = y + 0.5;
    if (warp) {   /* a moved camera's pixel shows the sample's point warp(p): the lamp lights that */
        u = warp[0] * (x + 0.5) + warp[1] * (y + 0.5) + warp[2];
        v = warp[3] * (x + 0.5) + warp[4] * (y + 0.5) + warp[5];
    }
    return sv_near_light_at(l, cfg->light_distance * cfg->width, cfg->axis, u, v, dir);
}

/* flat_field: image i's white card (albedo 0.8, flat, diffuse, no noise)
 * under the same light, near or far, scaled and coloured as the capture's
 * images are: <prefix>_card_<i> beside them, for fit's flat_field. */
static int write_cards(const sv_synth_config *cfg, const sv_geometry *geo, uint16_t *row, float *frow)
{
    const int w = cfg->width, nch = cfg->channels, nimg = geo->nimages;
    static const char *const rgb[3] = {"R", "G", "B"}, *const gray[1] = {"Y"};
    for (int i = 0; i < nimg; i++) {
        char name[160], path[PATH_MAX];
        sv_png_writer *png = NULL;
        sv_exr_writer *exr = NULL;
        snprintf(name, sizeof name, nimg <= 100 ? "%s_card_%02d.%s" : "%s_card_%03d.%s", cfg->prefix, i,
                 cfg->bit_depth == 32 ? "exr" : "png");
        sv_join(path, sizeof path, cfg->output.folder, name);
        if (cfg->bit_depth == 32 ? !(exr = sv_exr_create(path, w, cfg->height, nch, nch == 3 ? rgb : gray, 0))
                                 : !(png = sv_png_create(path, w, cfg->height, nch, cfg->bit_depth)))
            return -1;
        const double level = SV_CARD_ALBEDO / M_PI * (cfg->light_scale ? cfg->light_scale[i] : 1.0);
        for (int y = 0; y < cfg->height; y++) {
            for (int x = 0; x < w; x++) {
                double dir[3], fall = near_light(cfg, geo, i, x, y, NULL, dir);
                double g = level * fmax(dir[2], 0.0) * fall;   /* a flat card: the cosine at the pixel */
                for (int c = 0; c < nch; c++) {
                    double v = g * cfg->irradiance[nch == 1 ? 0 : c];
                    frow[(size_t)x * nch + c] = (float)v;
                    row[(size_t)x * nch + c] = quantize(v, cfg);
                }
            }
            if (exr ? sv_exr_write_row(exr, frow) : sv_png_write_row(png, row)) {
                sv_exr_abort(exr);
                sv_png_abort(png);
                return -1;
            }
        }
        if (exr ? sv_exr_finish(exr) : sv_png_finish(png))
            return -1;
    }
    return 0;
}

/* Bracket b's file of image i (k of nimg): <prefix>_b<b+1>_NN.png; with
 * I < 0 the pattern (NAME holds a printf conversion). */
static void bracket_name(const sv_synth_config *cfg, int b, int i, int nimg, char *name, size_t n)
{
    if (i < 0)
        snprintf(name, n, "%s_b%d_%s.png", cfg->prefix, b + 1, nimg <= 100 ? "%02d" : "%03d");
    else
        snprintf(name, n, nimg <= 100 ? "%s_b%d_%02d.png" : "%s_b%d_%03d.png", cfg->prefix, b + 1, i);
}

static int write_fit_config(const sv_synth_config *cfg)
{
    char path[PATH_MAX], pattern[256];
    cJSON *root = cJSON_CreateObject(), *in, *rings;
    char *text;
    int total = 0, rc;
    for (int r = 0; r < cfg->nrings; r++)
        total += cfg->rings[r].n;
    snprintf(pattern, sizeof pattern, "%s_%s.%s", cfg->prefix, total <= 100 ? "%02d" : "%03d",
             cfg->bit_depth == 32 ? "exr" : "png");
    cJSON_AddStringToObject(root, "comment", "written by svbrdf synth: fits the capture beside it");
    in = cJSON_AddObjectToObject(root, "inputs");
    cJSON_AddStringToObject(in, "pattern", pattern);
    cJSON_AddNumberToObject(in, "count", total);
    if (cfg->flat_field) {   /* the cards beside the images */
        char card[256];
        snprintf(card, sizeof card, "%s_card_%s.%s", cfg->prefix, total <= 100 ? "%02d" : "%03d",
                 cfg->bit_depth == 32 ? "exr" : "png");
        cJSON *ff = cJSON_AddObjectToObject(root, "flat_field"), *ci = cJSON_AddObjectToObject(ff, "inputs");
        cJSON_AddStringToObject(ci, "pattern", card);
        cJSON_AddNumberToObject(ci, "count", total);
    }
    if (cfg->nbrackets) {   /* the shorter exposures beside the images */
        cJSON *br = cJSON_AddArrayToObject(root, "brackets");
        for (int b = 0; b < cfg->nbrackets; b++) {
            char name[256];
            cJSON *o = cJSON_CreateObject(), *bi = cJSON_AddObjectToObject(o, "inputs");
            bracket_name(cfg, b, -1, total, name, sizeof name);
            cJSON_AddStringToObject(bi, "pattern", name);
            cJSON_AddNumberToObject(bi, "count", total);
            cJSON_AddNumberToObject(o, "exposure", cfg->bracket_exposure[b]);
            cJSON_AddItemToArray(br, o);
        }
    }
    if (cfg->light_distance > 0)   /* the lights as near as they were */
        cJSON_AddNumberToObject(root, "light_distance", cfg->light_distance);
    if (cfg->light_distance > 0 && !isnan(cfg->light_centre[0]))   /* around the same point */
        cJSON_AddItemToObject(root, "light_centre", cJSON_CreateDoubleArray(cfg->light_centre, 2));
    if (cfg->camera_distance > 0)   /* the camera as near */
        cJSON_AddNumberToObject(root, "camera_distance", cfg->camera_distance);
    rings = cJSON_AddArrayToObject(root, "rings");
    for (int r = 0; r < cfg->nrings; r++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "theta_i", cfg->rings[r].theta_i * 180.0 / M_PI);
        cJSON_AddNumberToObject(o, "n", cfg->rings[r].n);
        if (cfg->rings[r].elevated) {
            cJSON *a = cJSON_AddArrayToObject(o, "elevations");
            for (int j = 0; j < cfg->rings[r].n; j++)
                cJSON_AddItemToArray(a, cJSON_CreateNumber(cfg->rings[r].elevation[j] * 180.0 / M_PI));
        }
        if (cfg->rings[r].measured) {   /* the capture's own lights, image by image */
            cJSON *a = cJSON_AddArrayToObject(o, "azimuths");
            for (int j = 0; j < cfg->rings[r].n; j++)
                cJSON_AddItemToArray(a, cJSON_CreateNumber(cfg->rings[r].azimuth[j] * 180.0 / M_PI));
        } else {
            cJSON_AddNumberToObject(o, "phi0", cfg->rings[r].phi0 * 180.0 / M_PI);
            cJSON_AddNumberToObject(o, "sense", cfg->rings[r].sense);
        }
        cJSON_AddItemToArray(rings, o);
    }
    if (cfg->bit_depth < 32) {   /* float images have neither */
        cJSON_AddStringToObject(root, "transfer", sv_transfer_names[cfg->transfer]);
        cJSON_AddNumberToObject(root, "black_level", cfg->black_level);
    }
    cJSON_AddStringToObject(root, "distribution", sv_distribution_names[cfg->distribution]);
    {
        /* more starts where a pixel's residual exceeds what the noise
         * explains (a right basin's residual is 0.8-0.9 times the noise,
         * with a spread of 0.1-0.15: 1.3 times is 3-4 spreads above it);
         * without noise, what quantisation explains (16-bit and 8-bit
         * codes relative to a pixel's mean), or float rounding: of the
         * fit's arithmetic, or in double of the float32 images (a right
         * basin's residual is then 1e-7, p90 1.5e-7: docs/fit.md,
         * "Precision") */
        cJSON *fit = cJSON_AddObjectToObject(root, "fit");
        double r = 1.3 * (cfg->noise_relative + sqrt(cfg->noise_shot));
        double floor = cfg->bit_depth < 32 ? 1e-3 : cfg->double_precision ? 3e-7 : 1e-5;
        cJSON_AddNumberToObject(fit, "retry_residual", r > floor ? r : floor);
        if (cfg->double_precision)   /* the device has double: the fit may use it too */
            cJSON_AddStringToObject(fit, "precision", "double");
    }
    cJSON_AddObjectToObject(root, "output");
    cJSON_AddStringToObject(cJSON_GetObjectItem(root, "output"), "folder", "maps");
    text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text)
        return sv_error("out of memory");
    rc = sv_write_file_atomic(sv_join(path, sizeof path, cfg->output.folder, "fit.json"), text);
    free(text);
    return rc;
}

/* synth "misalign": image 0 is the reference; image i > 0 is turned by an
 * angle and shifted, both drawn from the seed: its pixel x shows the
 * reference's point W_i^-1 x, with W_i(x) = R (x - c) + c + t (c the image
 * centre).  inv gets W_i^-1 (what the renderer needs) and fwd W_i (what
 * alignment must find), 2x3 row-major each. */
static void make_warps(const sv_synth_config *cfg, int nimg, double *inv, double *fwd)
{
    const double cx = 0.5 * cfg->width, cy = 0.5 * cfg->height;
    for (int i = 0; i < nimg; i++) {
        double a = 0, tx = 0, ty = 0;
        if (i > 0) {
            uint32_t s = cfg->seed * 2654435761u + 0x9e3779b9u * (uint32_t)i;
            a = cfg->misalign_angle * M_PI / 180.0 * (2.0 * sv_uniform(sv_hash32(s)) - 1.0);
            tx = cfg->misalign_shift * (2.0 * sv_uniform(sv_hash32(s + 1u)) - 1.0);
            ty = cfg->misalign_shift * (2.0 * sv_uniform(sv_hash32(s + 2u)) - 1.0);
        }
        double c = cos(a), sn = sin(a);
        double *f = fwd + 6 * i, *v = inv + 6 * i;
        f[0] = c; f[1] = -sn; f[2] = cx + tx - c * cx + sn * cy;
        f[3] = sn; f[4] = c; f[5] = cy + ty - sn * cx - c * cy;
        /* inverse: x = R^T (p - c - t) + c */
        v[0] = c; v[1] = sn; v[2] = cx - c * (cx + tx) - sn * (cy + ty);
        v[3] = -sn; v[4] = c; v[5] = cy + sn * (cx + tx) - c * (cy + ty);
    }
}

/* truth/warps.json: per image the 2x3 warp from reference to image pixels. */
static int write_warps(const char *truth_dir, const double *fwd, int nimg)
{
    char path[PATH_MAX];
    cJSON *root = cJSON_CreateObject(), *arr;
    char *text;
    int rc;
    cJSON_AddStringToObject(root, "comment",
                            "svbrdf synth misalign: image i pixel = W[i] * (reference pixel, 1); "
                            "pixel (x, y) has its centre at (x + 0.5, y + 0.5)");
    arr = cJSON_AddArrayToObject(root, "warps");
    for (int i = 0; i < nimg; i++) {
        cJSON *m = cJSON_CreateDoubleArray(fwd + 6 * i, 6);
        cJSON_AddItemToArray(arr, m);
    }
    text = cJSON_Print(root);
    cJSON_Delete(root);
    rc = text ? sv_write_file_atomic(sv_join(path, sizeof path, truth_dir, "warps.json"), text)
              : sv_error("out of memory");
    free(text);
    return rc;
}

/* What a run of CFG (NIMG images) would write, for --dry-run: the files
 * and their size before compression, so that a capture too large for its
 * disk is seen before it is half-written. */
static void report_dry_run(const sv_synth_config *cfg, int nimg)
{
    const double sample = cfg->bit_depth / 8.0;   /* bytes: 32 is float32 OpenEXR */
    const double image = (double)cfg->width * cfg->height * cfg->channels * sample;
    const int files = nimg * (1 + cfg->nbrackets) + (cfg->flat_field ? nimg : 0);
    sv_info("synth: dry run: the configuration, the output folder, the device and the kernels are in "
            "order; %d image%s of %dx%d (%s%s%s), at most %.1f MiB before compression, ground truth "
            "in %s/truth and fit.json would be written into %s. Nothing rendered, nothing written\n",
            files, files == 1 ? "" : "s", cfg->width, cfg->height, cfg->bit_depth == 32 ? "EXR" : "PNG",
            cfg->nbrackets ? ", with brackets" : "", cfg->flat_field ? ", with white cards" : "",
            files * image / 1048576.0, cfg->output.folder, cfg->output.folder);
}

/* -1 and the error where a stopping signal came (interrupt.h), after
 * DONE of TOTAL bands */
static int stopped(const char *folder, int done, int total)
{
    int sig = sv_interrupt_pending();
    if (!sig)
        return 0;
    return sv_error("interrupted by %s after %d of %d band%s: its unfinished files are removed, and '%s' "
                    "holds what it held before", sv_interrupt_name(sig), done, total, total == 1 ? "" : "s",
                    folder);
}

int sv_run_synth(const sv_synth_config *cfg)
{
    sv_geometry geo = {0};
    sv_cl *cl = NULL;
    cl_program prog = NULL;
    cl_kernel k = NULL;
    cl_mem d_params = NULL, d_lights = NULL, d_out = NULL;
    sv_png_writer **png = NULL;
    sv_png_writer **bpng = NULL;  /* brackets: [b * nimg + i], image i at bracket b's exposure */
    sv_exr_writer **exr = NULL;   /* bit_depth 32: float images, unquantised */
    sv_maps *truth = NULL;
    sv_outlock *lock = NULL;   /* the folder is this run's alone */
    float *params = NULL, *values = NULL;
    double *warps = NULL, *fwd = NULL;   /* misalign: per image, 6 each */
    uint16_t *row = NULL;
    float *frow = NULL;
    char opts[128], truth_dir[PATH_MAX], path[PATH_MAX];
    const int w = cfg->width, nch = cfg->channels;
    const int band = cfg->tile_rows < cfg->height ? cfg->tile_rows : cfg->height;
    const size_t maxpix = (size_t)band * (size_t)w;
    const int nbands = (cfg->height + band - 1) / band;
    int rc = -1, nimg;

    if (sv_geometry_build(cfg->rings, cfg->nrings, &geo))
        return -1;
    nimg = geo.nimages;
    sv_join(truth_dir, sizeof truth_dir, cfg->output.folder, "truth");
    /* a dry run proves the folders could be made and written, and that no
     * other run holds them, and makes nothing */
    if (cfg->dry_run ? sv_check_output_dir(cfg->output.folder) || sv_check_output_dir(truth_dir) ||
                           sv_outlock_check(cfg->output.folder)
                     : sv_make_output_dir(cfg->output.folder) ||
                           !(lock = sv_outlock_take(cfg->output.folder, "svbrdf synth")) ||
                           sv_make_output_dir(truth_dir))
        goto done;
    if (!(cl = sv_cl_open(&cfg->device)))
        goto done;
    if (cfg->double_precision && sv_cl_need_double(cl, "precision"))
        goto done;
    sv_info("synth: %s scene, %dx%d, %d images, %s, on '%s'%s\n", sv_scene_names[cfg->scene], w,
            cfg->height, nimg, sv_distribution_names[cfg->distribution], cl->info.name,
            cfg->double_precision ? ", in double precision" : "");
    sv_kernel_options(opts, sizeof opts, nch, cfg->distribution);
    if (cfg->double_precision)
        strncat(opts, " -DSV_DOUBLE", sizeof opts - strlen(opts) - 1);
    if (!(prog = sv_cl_program(cl, "synth.cl", opts)) ||
        !(k = sv_cl_kernel(prog, "sv_synth")))
        goto done;
    if (cfg->dry_run) {
        report_dry_run(cfg, nimg);
        rc = 0;
        goto done;
    }
    if (cfg->misalign_shift > 0 || cfg->misalign_angle > 0) {
        warps = malloc(sizeof(double) * 6 * nimg);
        fwd = malloc(sizeof(double) * 6 * nimg);
        if (!warps || !fwd) {
            sv_error("out of memory");
            goto done;
        }
        make_warps(cfg, nimg, warps, fwd);
        if (write_warps(truth_dir, fwd, nimg))
            goto done;
    }
    params = malloc(sizeof(float) * SV_P_COUNT * maxpix);
    values = malloc(sizeof(float) * (size_t)nimg * nch * maxpix);
    row = malloc(sizeof(uint16_t) * (size_t)w * nch);
    frow = malloc(sizeof(float) * (size_t)w * nch);
    png = calloc((size_t)nimg, sizeof *png);
    bpng = calloc((size_t)nimg * (cfg->nbrackets + 1), sizeof *bpng);
    exr = calloc((size_t)nimg, sizeof *exr);
    if (!params || !values || !row || !frow || !png || !bpng || !exr) {
        sv_error("out of memory for a band of %d rows", band);
        goto done;
    }
    if (!(d_params = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * SV_P_COUNT * maxpix, "parameters")) ||
        !(d_lights = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * 4 * (size_t)nimg, "lights")) ||
        !(d_out = sv_cl_buffer(cl, CL_MEM_WRITE_ONLY, sizeof(float) * (size_t)nimg * nch * maxpix, "images")) ||
        sv_cl_write(cl, d_lights, sizeof(float) * 4 * (size_t)nimg, geo.lights, "lights"))
        goto done;
    for (int i = 0; i < nimg; i++) {
        static const char *const rgb[3] = {"R", "G", "B"}, *const gray[1] = {"Y"};
        char name[128];
        snprintf(name, sizeof name, nimg <= 100 ? "%s_%02d.%s" : "%s_%03d.%s", cfg->prefix, i,
                 cfg->bit_depth == 32 ? "exr" : "png");
        sv_join(path, sizeof path, cfg->output.folder, name);
        if (cfg->bit_depth == 32 ? !(exr[i] = sv_exr_create(path, w, cfg->height, nch,
                                                            nch == 3 ? rgb : gray, 0))
                                 : !(png[i] = sv_png_create(path, w, cfg->height, nch, cfg->bit_depth)))
            goto done;
        for (int b = 0; b < cfg->nbrackets; b++) {
            bracket_name(cfg, b, i, nimg, name, sizeof name);
            sv_join(path, sizeof path, cfg->output.folder, name);
            if (!(bpng[(size_t)b * nimg + i] = sv_png_create(path, w, cfg->height, nch, cfg->bit_depth)))
                goto done;
        }
    }
    {
        sv_maps_spec spec = {truth_dir, w, cfg->height, nch, cfg->distribution,
                             cfg->output.formats, "ground-truth", 0, cfg->file, 0, 0,
                             cfg->calibrated ? "absolute" : "image",
                             {cfg->irradiance[0], cfg->irradiance[1], cfg->irradiance[2]}, 0, NULL, NULL, 0, NULL, 0,
                             NULL, 0, 0, 0, 0, 0};
        if (!(truth = sv_maps_create(&spec)))
            goto done;
    }
    sv_progress band_progress;
    sv_progress_begin(&band_progress);
    /* a stop waits for the band, so that the failure path below removes
     * every unfinished file (and the lock) before the process ends */
    sv_interrupt_arm_deferred("synth", sv_progress_on_screen(&band_progress));
    for (int y0 = 0; y0 < cfg->height; y0 += band) {
        if (stopped(cfg->output.folder, y0 / band, nbands))
            goto done;
        int rows = cfg->height - y0 < band ? cfg->height - y0 : band;
        int npix = rows * w;
        sv_synth_args a = {
            d_params, d_lights, d_out, nimg, npix, (cl_uint)y0 * (cl_uint)w, cfg->seed,
            (float)cfg->noise_relative, (float)cfg->noise_shot,
            {{0, y0, w, 0}},   /* the band in the images, for near lights */
            {{(float)(cfg->light_distance * w), (float)cfg->axis[0], (float)cfg->axis[1], 0}},
            {{(float)(cfg->camera_distance * w), 0.5f * (float)w, 0.5f * (float)cfg->height, 0}},
            SV_SYNTH_LW_IDENTITY};
        /* without misalignment one pass renders every image; with it, image
         * i shows the scene through its own warp: a pass per image, of
         * which image i is kept (its noise still relative to the mean of
         * the point's N values) */
        for (int pass = 0; pass < (warps ? nimg : 1); pass++) {
            const double *wp = warps ? warps + 6 * pass : NULL;
            for (int j = 0; wp && j < 6; j++)   /* the lights stand by the sample, not the camera */
                a.lw.s[j] = (float)wp[j];
            sv_scene_band(cfg, y0, rows, wp, params);
            if (sv_cl_write(cl, d_params, sizeof(float) * SV_P_COUNT * (size_t)npix, params, "parameters"))
                goto done;
            /* draw 0: the images; draw 1 + b: bracket b, the same light at
             * its shorter exposure e with a noise draw of its own (seed + 1 +
             * b), as a photograph taken apart from the image has.  The
             * kernel's values are scaled by e after the noise, so its noise
             * is given over e: the relative term keeps its size in codes
             * (the sensor adds it whatever the exposure, as read noise),
             * and the shot term is that of the bracket's own signal e v,
             * whose variance shot e v is e times the image's, not e^2 */
            for (int draw = 0; draw <= cfg->nbrackets; draw++) {
                const float exposure = draw ? (float)cfg->bracket_exposure[draw - 1] : 1.0f;
                a.seed = cfg->seed + (cl_uint)draw;
                a.relative = (float)cfg->noise_relative / exposure;
                a.shot = (float)cfg->noise_shot / exposure;
                if (sv_synth_run(cl, k, &a) ||
                    sv_cl_read(cl, d_out, sizeof(float) * (size_t)nimg * nch * npix, values, "images"))
                    goto done;
                for (int i = warps ? pass : 0; i < (warps ? pass + 1 : nimg); i++) {
                    for (int y = 0; y < rows; y++) {
                        for (int x = 0; x < w; x++) {
                            double dir[3];   /* the kernel's own */
                            for (int c = 0; c < nch; c++) {
                                float v = values[((size_t)i * nch + c) * npix + (size_t)y * w + x] *
                                          (float)(cfg->irradiance[nch == 1 ? 0 : c] *   /* the light's */
                                                  (cfg->light_scale ? cfg->light_scale[i] : 1.0) *
                                                  near_light(cfg, &geo, i, x, y0 + y, warps ? warps + 6 * i : NULL,
                                                             dir));
                                if (draw)
                                    v *= exposure;
                                frow[(size_t)x * nch + c] = v;
                                row[(size_t)x * nch + c] = quantize(v, cfg);
                            }
                        }
                        if (draw ? sv_png_write_row(bpng[(size_t)(draw - 1) * nimg + i], row)
                                 : exr[i] ? sv_exr_write_row(exr[i], frow) : sv_png_write_row(png[i], row))
                            goto done;
                    }
                }
            }
        }
        if (warps)   /* the truth is the reference's */
            sv_scene_band(cfg, y0, rows, NULL, params);
        if (sv_maps_write_band(truth, rows, params, NULL))
            goto done;
        sv_progress_update(&band_progress, "synth: band", y0 / band + 1, nbands,
                           (long long)(y0 + rows) * w, (long long)cfg->height * w, "pixels", "px/s");
    }
    if (stopped(cfg->output.folder, nbands, nbands))   /* nothing renamed yet */
        goto done;
    for (int i = 0; i < nimg; i++) {
        int r = exr[i] ? sv_exr_finish(exr[i]) : sv_png_finish(png[i]);
        png[i] = NULL;
        exr[i] = NULL;
        if (r)
            goto done;
    }
    for (int i = 0; i < nimg * cfg->nbrackets; i++) {
        int r = sv_png_finish(bpng[i]);
        bpng[i] = NULL;
        if (r)
            goto done;
    }
    rc = sv_maps_finish(truth);
    truth = NULL;
    if (rc == 0 && cfg->flat_field)
        rc = write_cards(cfg, &geo, row, frow);
    if (rc == 0)
        rc = write_fit_config(cfg);
    if (rc == 0)
    {
        char shown[PATH_MAX];
        sv_shown_path(shown, sizeof shown, cfg->output.folder);
        sv_info("synth: capture in %s, ground truth in %s/truth, fit config %s/fit.json\n", shown,
                shown, shown);
    }
done:
    for (int i = 0; png && i < nimg; i++)
        sv_png_abort(png[i]);
    for (int i = 0; bpng && i < nimg * cfg->nbrackets; i++)
        sv_png_abort(bpng[i]);
    free(bpng);
    for (int i = 0; exr && i < nimg; i++)
        sv_exr_abort(exr[i]);
    free(png);
    free(exr);
    free(frow);
    sv_maps_abort(truth);
    sv_outlock_release(lock);   /* after the .partial files are gone */
    sv_interrupt_disarm();   /* a stop noted still ends the command (sv_cmd_synth) */
    free(params);
    free(values);
    free(warps);
    free(fwd);
    free(row);
    SV_CL_RELEASE_MEM(d_params);
    SV_CL_RELEASE_MEM(d_lights);
    SV_CL_RELEASE_MEM(d_out);
    SV_CL_RELEASE_KERNEL(k);
    SV_CL_RELEASE_PROGRAM(prog);
    sv_cl_close(cl);
    sv_geometry_free(&geo);
    return rc;
}
