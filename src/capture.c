/* capture.c: band-by-band reading of all capture images in lockstep. */
#include "capture.h"
#include "calibrate.h"
#include "exif.h"
#include "geometry.h"
#include "nearlight.h"
#include "srgb.h"
#include "msg.h"
#include "../kernels/flags.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double sv_linearize(int code, int transfer, int black, int maxcode)
{
    if (transfer == SV_TRANSFER_SRGB)
        return sv_srgb_decode((double)code / maxcode) - sv_srgb_decode((double)black / maxcode);
    return (double)(code - black) / maxcode;
}

/* The mask image: any gray or RGB image the readers take, of the inputs'
 * size; its first channel 0 marks background (0 or below in a float image,
 * a matte from a compositor), and so does a pixel that is not fully opaque
 * where it has alpha (an editor's cut-out). */
static int open_mask(sv_capture *cap, const sv_fit_config *cfg)
{
    int w, h, ch, bits;
    if (!(cap->mask = sv_image_open(cfg->mask)))
        return sv_error_prefix("mask: ");
    sv_image_dims(cap->mask, &w, &h, &ch, &bits);
    if (w != cap->width || h != cap->height)
        return sv_error("mask: '%s' is %dx%d, the inputs are %dx%d", cfg->mask, w, h, cap->width,
                        cap->height);
    if (!(cap->mask_path = strdup(cfg->mask)) ||
        (bits == 32 ? !(cap->mask_frow = malloc(sizeof(float) * (size_t)w * ch))
                    : !(cap->mask_row = malloc(sizeof(uint16_t) * (size_t)w * ch))))
        return sv_error("out of memory");
    cap->mask_channels = ch;
    return 0;
}

/* Whether the mask's pixel x of the row last read is background. */
static int mask_background(const sv_capture *cap, int x, int y)
{
    size_t at = (size_t)x * cap->mask_channels;
    if (!sv_image_opaque(cap->mask, x))
        return 1;
    if (!cap->mask_frow)
        return cap->mask_row[at] == 0;
    float v = cap->mask_frow[at];
    if (!isfinite(v))
        return sv_error("mask: '%s' holds %s at column %d, row %d", cap->mask_path,
                        isnan(v) ? "NaN" : "an infinity", x, y);
    return v <= 0.0f;
}

/* Reads the mask's next row; marks the background pixels of band row y. */
int sv_capture_mask_row(sv_capture *cap, int y, uint8_t *mask, size_t npix)
{
    if (!cap->mask)
        return 0;
    if (cap->mask_frow ? sv_image_read_row_float(cap->mask, cap->mask_frow)
                       : sv_image_read_row(cap->mask, cap->mask_row))
        return sv_error_prefix("mask: ");
    int row = cap->mask_next++;
    if (!mask)
        return 0;   /* a row above the region */
    for (int x = 0; x < cap->roi.width; x++) {
        int bg = mask_background(cap, cap->roi.x + x, row);
        if (bg < 0)
            return -1;
        if (!bg)
            continue;
        for (int k = 0; k < cap->nimages; k++)
            mask[(size_t)k * npix + (size_t)y * cap->roi.width + x] |= SV_MASK_BACKGROUND;
    }
    return 0;
}

/* Each image's exposure, which its linear values are divided by: the
 * configuration's, or with "exif" the light each photo's recorded settings
 * let in relative to the first photograph's (time x sensitivity / f-number^2, over
 * the settings both record); else 1. Times its light scale, where measured. */
static int set_exposure(sv_capture *cap, const sv_fit_config *cfg)
{
    if (!(cap->inv_exposure = malloc(sizeof(float) * (size_t)cap->nimages)))
        return sv_error("out of memory");
    for (int k = 0; k < cap->nimages; k++)
        cap->inv_exposure[k] = cfg->exposure ? (float)(1.0 / cfg->exposure[k]) : 1.0f;
    const int k0 = sv_first_input(cfg);
    static const char ctx[] = "exposure \"exif\"", hint[] = "give \"exposure\" as numbers";
    sv_exif_exposure first, e;
    char name0[32];
    snprintf(name0, sizeof name0, "inputs[%d]", k0);
    if (cfg->exposure_exif && sv_exif_read_named(cfg->inputs[k0], name0, ctx, hint, &first))
        return -1;   /* the reference's settings, read once */
    for (int k = 0; cfg->exposure_exif && k < cap->nimages; k++) {
        char name[32];
        double rel;
        if (!cfg->inputs[k] || k == k0)
            continue;   /* a missing shot; the reference */
        snprintf(name, sizeof name, "inputs[%d]", k);
        if (sv_exif_read_named(cfg->inputs[k], name, ctx, hint, &e) ||
            sv_exif_ratio(cfg->inputs[k], name, &e, cfg->inputs[k0], name0, &first, ctx, &rel))
            return -1;
        cap->inv_exposure[k] = (float)(1.0 / rel);
    }
    for (int k = 0; cap->light_scale && k < cap->nimages; k++)
        cap->inv_exposure[k] = (float)(cap->inv_exposure[k] / cap->light_scale[k]);
    return 0;
}

/* light_distance: each image's ring direction, the distance in pixels and
 * the point it is measured from (light_row). */
static int near_lights(sv_capture *cap, const sv_fit_config *cfg)
{
    if (sv_near_centre(cfg->light_centre, cap->width, cap->height, cap->near_c))
        return -1;
    if (!(cap->near_l = malloc(sizeof(double) * 3 * (size_t)cfg->ninputs)))
        return sv_error("out of memory");
    cap->near_d = cfg->light_distance * cap->width;
    for (int k = 0; k < cfg->ninputs; k++) {
        int j, r = sv_image_ring(cfg->rings, cfg->nrings, k, &j);
        sv_ring_light(&cfg->rings[r], j, cap->near_l + 3 * (size_t)k);
    }
    return 0;
}

/* calibration.white.per_image: each image's light, measured on the white
 * patch by a capture of its own, read before this one opens its images
 * (never twice as many files open), is divided out with its exposure
 * (set_exposure), so every reader of the capture sees the same light in
 * every image. */
static int measure_light_scales(sv_capture *cap, const sv_fit_config *cfg)
{
    const size_t n = (size_t)cfg->ninputs;
    int channels;
    if (cfg->calibration.mode != SV_CALIB_WHITE || !cfg->calibration.per_image)
        return 0;
    if (!(cap->light_scale = malloc(sizeof(double) * n)) ||
        !(cap->patch_vw = calloc(3 * n, sizeof(double))) || !(cap->patch_ww = calloc(3 * n, sizeof(double))))
        return sv_error("out of memory");
    return sv_patch_sums(cfg, &cap->flat, &channels, cap->patch_vw, cap->patch_ww) ||
                   sv_light_scales(cfg, channels, cap->patch_vw, cap->patch_ww, cap->light_scale)
               ? -1
               : 0;
}

/* Bracket b's exposure of light k over its input's, from both photos'
 * EXIF settings: below 1, as a bracket's must be. */
static int bracket_exif(const sv_fit_config *cfg, int b, int k, double *e)
{
    sv_exif_exposure in, br;
    char a[96], c[96], ctx[48], bname[48], iname[32];
    const char *path = cfg->brackets[b].inputs[k];
    snprintf(ctx, sizeof ctx, "brackets[%d].exposure \"exif\"", b);
    snprintf(bname, sizeof bname, "brackets[%d].inputs[%d]", b, k);
    snprintf(iname, sizeof iname, "inputs[%d]", k);
    static const char hint[] = "give the exposure as a number";
    if (sv_exif_read_named(cfg->inputs[k], iname, ctx, hint, &in) || sv_exif_read_named(path, bname, ctx, hint, &br) ||
        sv_exif_ratio(path, bname, &br, cfg->inputs[k], iname, &in, ctx, e))
        return -1;
    if (!(*e < 1))
        return sv_error("%s: %s '%s' (%s) is exposed %.3g times as long as %s (%s): a bracket is shorter than its "
                        "input (give the longest exposure as inputs)", ctx, bname, path,
                        sv_exif_describe(&br, a, sizeof a), *e, iname, sv_exif_describe(&in, c, sizeof c));
    return 0;
}

/* The brackets' images, each like the inputs' (inputs[k0]); a light whose
 * shot is missing opens none. */
static int open_brackets(sv_capture *cap, const sv_fit_config *cfg, int k0)
{
    const int n = cap->nimages;
    if (cap->bits == 32)
        return sv_error("brackets: '%s' holds float values, which have no saturated code to fill in: "
                        "merge the exposures into the float images, or give them as 16-bit codes",
                        cfg->inputs[k0]);
    const size_t row = (size_t)cap->width * (size_t)cap->channels;
    if (!(cap->bracket_images = calloc((size_t)cfg->nbrackets * n, sizeof *cap->bracket_images)) ||
        !(cap->bracket_scale = calloc((size_t)cfg->nbrackets * n, sizeof *cap->bracket_scale)) ||
        !(cap->bracket_row = malloc(sizeof(uint16_t) * row)) || !(cap->bracket_best = malloc(sizeof(float) * row)))
        return sv_error("out of memory");
    cap->nbrackets = cfg->nbrackets;
    for (int b = 0; b < cfg->nbrackets; b++) {
        for (int k = 0; k < n; k++) {
            const char *path = cfg->brackets[b].inputs[k];
            sv_image **im = &cap->bracket_images[(size_t)b * n + k];
            int w, h, ch, bits;
            if (!path || !cfg->inputs[k])
                continue;   /* no bracket for this light, or no photograph to fill in */
            if (!(*im = sv_image_open(path)))
                return sv_error_prefix("brackets[%d].inputs[%d]: ", b, k);
            sv_image_dims(*im, &w, &h, &ch, &bits);
            if (w != cap->width || h != cap->height || ch != cap->channels || bits != cap->bits)
                return sv_error("brackets[%d].inputs[%d]: '%s' is %dx%d %s %d-bit, the inputs %dx%d %s "
                                "%d-bit (inputs[%d], '%s')", b, k, path, w, h, ch == 1 ? "gray" : "RGB", bits,
                                cap->width, cap->height, cap->channels == 1 ? "gray" : "RGB", cap->bits, k0,
                                cfg->inputs[k0]);
            double e = cfg->brackets[b].exposure;
            if (e == SV_BRACKET_EXIF && bracket_exif(cfg, b, k, &e))
                return -1;
            cap->bracket_scale[(size_t)b * n + k] = (float)(1.0 / e);
        }
    }
    return 0;
}

sv_capture *sv_capture_open(const sv_fit_config *cfg)
{
    return sv_capture_open_with_field(cfg, NULL);
}

sv_capture *sv_capture_open_with_field(const sv_fit_config *cfg, const sv_flat_field *field)
{
    sv_capture *cap = calloc(1, sizeof *cap);
    if (!cap) {
        sv_error("out of memory");
        return NULL;
    }
    cap->nimages = cfg->ninputs;
    cap->key = cfg->inputs_key ? cfg->inputs_key : "inputs";
    cap->inv_irradiance[0] = cap->inv_irradiance[1] = cap->inv_irradiance[2] = 1.0f;
    /* the card's images and the patch are read before this capture opens
     * its own (never twice as many files open); the field first, which the
     * patch is seen through */
    if ((field && field->coef ? sv_flat_field_copy(&cap->flat, field)
                              : cfg->flat_field.n ? sv_flat_field_measure(cfg, &cap->flat) : 0) ||
        measure_light_scales(cap, cfg))
        goto fail;
    if (!(cap->images = calloc((size_t)cfg->ninputs, sizeof *cap->images))) {
        sv_error("out of memory");
        goto fail;
    }
    const int k0 = sv_first_input(cfg);   /* the others are compared with it */
    for (int k = 0; k < cfg->ninputs; k++) {
        int w, h, ch, bits;
        if (!cfg->inputs[k])
            continue;   /* a missing shot: its samples masked (decode_values) */
        if (!(cap->images[k] = sv_image_open(cfg->inputs[k]))) {
            sv_error_prefix("%s[%d]: ", cap->key, k);
            goto fail;
        }
        sv_image_dims(cap->images[k], &w, &h, &ch, &bits);
        if (k == k0) {
            cap->width = w;
            cap->height = h;
            cap->channels = ch;
            cap->bits = bits;
            continue;
        }
        if (w != cap->width || h != cap->height) {
            sv_error("%s[%d]: %dx%d, expected %dx%d (the size of %s[%d], '%s'); file '%s'",
                     cap->key, k, w, h, cap->width, cap->height, cap->key, k0, cfg->inputs[k0], cfg->inputs[k]);
            goto fail;
        }
        if (bits != cap->bits) {
            sv_error("%s[%d]: %d-bit, expected %d-bit like %s[%d]; file '%s'", cap->key, k, bits,
                     cap->bits, cap->key, k0, cfg->inputs[k]);
            goto fail;
        }
        if (ch != cap->channels) {
            sv_error("%s[%d]: %s, expected %s like %s[%d]; file '%s'", cap->key, k,
                     ch == 1 ? "gray" : "RGB", cap->channels == 1 ? "gray" : "RGB", cap->key, k0,
                     cfg->inputs[k]);
            goto fail;
        }
    }
    if (cfg->nbrackets && open_brackets(cap, cfg, k0))
        goto fail;
    if (cfg->mask && open_mask(cap, cfg))
        goto fail;
    for (int k = 0; k < cap->nimages; k++)
        cap->whole_bytes += cap->images[k] ? sv_image_whole_bytes(cap->images[k]) : 0;
    for (int i = 0; i < cap->nbrackets * cap->nimages; i++)
        cap->whole_bytes += cap->bracket_images[i] ? sv_image_whole_bytes(cap->bracket_images[i]) : 0;
    if (cap->mask)
        cap->whole_bytes += sv_image_whole_bytes(cap->mask);
    cap->roi = cfg->roi;
    if (cap->roi.width == 0) {
        cap->roi.x = cap->roi.y = 0;
        cap->roi.width = cap->width;
        cap->roi.height = cap->height;
    }
    if ((long)cap->roi.x + cap->roi.width > cap->width ||
        (long)cap->roi.y + cap->roi.height > cap->height) {
        sv_error("roi: x %d, y %d, %dx%d lies outside the %dx%d images", cap->roi.x, cap->roi.y,
                 cap->roi.width, cap->roi.height, cap->width, cap->height);
        goto fail;
    }
    cap->inputs = cfg->inputs;
    cap->lit = calloc((size_t)cap->nimages, sizeof *cap->lit);
    cap->unsaturated = calloc((size_t)cap->nimages, sizeof *cap->unsaturated);
    cap->opaque = calloc((size_t)cap->nimages, sizeof *cap->opaque);
    cap->value_sum = calloc((size_t)cap->nimages, sizeof *cap->value_sum);
    cap->largest = calloc((size_t)cap->nimages, sizeof *cap->largest);
    cap->vrow = malloc(sizeof(float) * (size_t)cap->width * (size_t)cap->channels);
    cap->brow = malloc((size_t)cap->width);
    if (cap->flat.coef && (cap->flat.width != cap->width || cap->flat.height != cap->height)) {
        sv_error("flat_field: the card's images are %dx%d, the inputs %dx%d", cap->flat.width,
                 cap->flat.height, cap->width, cap->height);
        goto fail;
    }
    if (cfg->light_distance > 0 && near_lights(cap, cfg))
        goto fail;
    if ((cap->flat.coef || cap->near_l) && !(cap->flat_row = malloc(sizeof(float) * (size_t)cap->width))) {
        sv_error("out of memory");
        goto fail;
    }
    if (!cap->lit || !cap->unsaturated || !cap->opaque || !cap->value_sum || !cap->largest || !cap->vrow ||
        !cap->brow) {
        sv_error("out of memory");
        goto fail;
    }
    if (cap->bits == 32) {
        /* float images hold linear values already: no codes to map */
        if (cfg->black_level || cfg->saturation_level >= 0 || cfg->transfer != SV_TRANSFER_LINEAR) {
            sv_error("inputs: '%s' holds float values, which are linear and have no black or "
                     "saturation code: leave out black_level, saturation_level and transfer (a "
                     "clip's value is masked by saturation_value)",
                     cfg->inputs[k0]);
            goto fail;
        }
        cap->saturation_value = cfg->saturation_value > 0 ? (float)cfg->saturation_value : INFINITY;
        cap->frow = malloc(sizeof(float) * (size_t)cap->width * (size_t)cap->channels);
        cap->float_clip = calloc((size_t)cap->channels, sizeof *cap->float_clip);
        for (int c = 0; cap->float_clip && c < cap->channels; c++)
            if (sv_float_clip_init(&cap->float_clip[c]))
                goto fail;
        if (!cap->frow || !cap->float_clip) {
            sv_error("out of memory");
            goto fail;
        }
        if (set_exposure(cap, cfg))
            goto fail;
        return cap;
    }
    if (cfg->saturation_value > 0) {
        sv_error("saturation_value: %g is for float images; '%s' holds %d-bit codes, whose clip "
                 "saturation_level masks", cfg->saturation_value, cfg->inputs[k0], cap->bits);
        goto fail;
    }
    cap->maxcode = (1 << cap->bits) - 1;
    cap->black = cfg->black_level;
    cap->saturation = cfg->saturation_level < 0 ? cap->maxcode : cfg->saturation_level;
    if (cap->black >= cap->maxcode) {
        sv_error("black_level: %d is not below the largest %d-bit code %d", cap->black, cap->bits,
                 cap->maxcode);
        goto fail;
    }
    if (cap->saturation > cap->maxcode) {
        sv_error("saturation_level: %d is above the largest %d-bit code %d", cap->saturation,
                 cap->bits, cap->maxcode);
        goto fail;
    }
    cap->lut = malloc(sizeof(float) * ((size_t)cap->maxcode + 1));
    cap->row = malloc(sizeof(uint16_t) * (size_t)cap->width * (size_t)cap->channels);
    cap->code_hist = calloc((size_t)cap->channels * ((size_t)cap->maxcode + 1), sizeof *cap->code_hist);
    if (!cap->lut || !cap->row || !cap->code_hist) {
        sv_error("out of memory");
        goto fail;
    }
    for (int c = 0; c <= cap->maxcode; c++)
        cap->lut[c] = (float)sv_linearize(c, cfg->transfer, cap->black, cap->maxcode);
    if (set_exposure(cap, cfg))
        goto fail;
    return cap;
fail:
    sv_capture_close(cap);
    return NULL;
}

/* Once the region's last row is read: an image with no sample above the
 * black level, or none below saturation, holds nothing to fit. */
int sv_capture_check_exposure(const sv_capture *cap, int done)
{
    if (!done)
        return 0;
    for (int k = 0; k < cap->nimages; k++) {
        if (!cap->images[k])
            continue;   /* a missing shot holds nothing, by the configuration's word */
        if (cap->lit[k] == 0 && cap->unsaturated[k] > 0)
            return sv_error("%s[%d]: '%s': every sample is at or below the black level "
                            "(a dark frame: did the light fire? If it did not, give the shot as null, "
                            "a missing shot: docs/inputs.md)", cap->key, k, cap->inputs[k]);
        if (cap->unsaturated[k] == 0)
            return sv_error("%s[%d]: '%s': every sample is saturated (overexposed, or "
                            "transparent where the image has alpha)", cap->key, k, cap->inputs[k]);
    }
    return 0;
}

int sv_capture_plateau(const sv_capture *cap, int c, sv_plateau *p)
{
    if (c < 0 || c >= cap->channels)
        return 0;
    if (cap->float_clip)
        return sv_float_clip_plateau(&cap->float_clip[c], cap->saturation_value, p);
    if (!cap->code_hist)
        return 0;
    return sv_clip_plateau(cap->code_hist + (size_t)c * (cap->maxcode + 1), cap->maxcode, cap->black,
                           cap->saturation, p);
}

/* Image k's row just decoded (its codes still in cap->row): each sample
 * the input saturates takes the longest of its brackets that holds it
 * above black and below saturation, in the input's units (over the
 * bracket's exposure); counted then as the input's own samples are.  Every
 * bracket's row is read, to keep its stream in step. */
static int fill_from_brackets(sv_capture *cap, int k, int row_in, int x0, int x1, float *values,
                              uint8_t *bits)
{
    const int w = cap->width, nch = cap->channels;
    const int well = cap->black + (cap->saturation - cap->black) / 16;
    float *best = cap->bracket_best;   /* the smallest scale (the longest exposure) so far */
    if (!cap->nbrackets)
        return 0;
    memset(best, 0, sizeof(float) * (size_t)w * nch);
    for (int b = 0; b < cap->nbrackets; b++) {
        sv_image *im = cap->bracket_images[(size_t)b * cap->nimages + k];
        const float scale = cap->bracket_scale[(size_t)b * cap->nimages + k];
        if (!im)
            continue;
        if (sv_image_read_row(im, cap->bracket_row))
            return sv_error_prefix("brackets[%d].inputs[%d]: ", b, k);
        for (int x = 0; x < w; x++) {
            if (!sv_image_opaque(cap->images[k], x) || !sv_image_opaque(im, x))
                continue;
            const int counted = row_in && x >= x0 && x < x1;
            for (int c = 0; c < nch; c++) {
                size_t i = (size_t)x * nch + c;
                int code = cap->bracket_row[i] > cap->maxcode ? cap->maxcode : cap->bracket_row[i];
                if (counted && code >= well && code < cap->saturation && cap->row[i] < cap->saturation) {
                    /* both hold it, the bracket well above its black and
                     * quantisation: its exposure can be checked here */
                    cap->bracket_in[b] += cap->lut[cap->row[i] > cap->maxcode ? cap->maxcode : cap->row[i]];
                    cap->bracket_out[b] += cap->lut[code] * scale;
                    cap->bracket_n[b]++;
                }
                if (cap->row[i] < cap->saturation || code <= cap->black || code >= cap->saturation ||
                    (best[i] > 0 && best[i] <= scale))
                    continue;   /* not saturated, of no use here, or a longer bracket has it */
                values[i] = cap->lut[code] * scale;
                best[i] = scale;
            }
        }
    }
    for (int x = 0; x < w; x++) {
        const int counted = row_in && x >= x0 && x < x1;
        for (int c = 0; c < nch; c++) {
            size_t i = (size_t)x * nch + c;
            if (best[i] == 0)
                continue;
            bits[x] &= (uint8_t)~(1u << c);
            cap->unsaturated[k] += counted;
            cap->lit[k] += counted;
            cap->value_sum[k] += counted ? values[i] : 0.0;
            cap->filled += counted;
        }
    }
    return 0;
}

static int decode_values(sv_capture *cap, int k, int y, float *values, uint8_t *bits)
{
    const int w = cap->width, nch = cap->channels;
    /* what is counted (the exposure check, the clip check, inspect's
     * figures) is the region's: the row is decoded whole all the same */
    const int row_in = y >= cap->roi.y && y < cap->roi.y + cap->roi.height;
    const int x0 = cap->roi.x, x1 = cap->roi.x + cap->roi.width;
    if (!cap->images[k]) {   /* a missing shot: no sample, every channel masked */
        memset(values, 0, sizeof(float) * (size_t)w * nch);
        memset(bits, ((1 << nch) - 1) | SV_MASK_MISSING, (size_t)w);
        return 0;
    }
    if (cap->frow) {
        if (sv_image_read_row_float(cap->images[k], cap->frow))
            return sv_error_prefix("%s[%d]: ", cap->key, k);
        for (int x = 0; x < w; x++) {
            /* a pixel not fully opaque (A < 1) is no measurement: masked */
            int opaque = sv_image_opaque(cap->images[k], x);
            int counted = opaque && row_in && x >= x0 && x < x1;
            uint8_t m = opaque ? 0 : (uint8_t)((1u << nch) - 1);
            for (int c = 0; c < nch; c++) {
                float v = cap->frow[(size_t)x * nch + c];
                if (!isfinite(v))
                    return sv_error("%s[%d]: '%s' holds %s at column %d, row %d, channel %d", cap->key, k,
                                    cap->inputs[k], isnan(v) ? "NaN" : "an infinity", x, y, c);
                int unsat = v < cap->saturation_value;
                if (!unsat)
                    m |= (uint8_t)(1u << c);
                values[(size_t)x * nch + c] = v;
                cap->lit[k] += counted && v > 0.0f && unsat;
                cap->unsaturated[k] += counted && unsat;
                if (counted) {
                    sv_float_clip_add(&cap->float_clip[c], v);
                    cap->opaque[k]++;
                    cap->value_sum[k] += unsat ? v : 0.0;
                    cap->largest[k] = v > cap->largest[k] ? v : cap->largest[k];
                }
            }
            bits[x] = m;
        }
        return 0;
    }
    if (sv_image_read_row(cap->images[k], cap->row))
        return sv_error_prefix("%s[%d]: ", cap->key, k);
    for (int x = 0; x < w; x++) {
        /* a pixel not fully opaque is no measurement: masked, and counted
         * neither lit nor unsaturated (an image transparent everywhere
         * holds nothing to fit) */
        int opaque = sv_image_opaque(cap->images[k], x);
        int counted = opaque && row_in && x >= x0 && x < x1;
        uint8_t m = opaque ? 0 : (uint8_t)((1u << nch) - 1);
        for (int c = 0; c < nch; c++) {
            int code = cap->row[(size_t)x * nch + c];
            if (code > cap->maxcode)
                code = cap->maxcode;
            if (code >= cap->saturation || code < cap->black)
                m |= (uint8_t)(1u << c);
            cap->lit[k] += counted && code > cap->black && code < cap->saturation;
            cap->unsaturated[k] += counted && code < cap->saturation;
            cap->code_hist[(size_t)c * (cap->maxcode + 1) + code] += counted;
            if (counted) {
                cap->opaque[k]++;
                cap->value_sum[k] += code < cap->saturation && code >= cap->black ? cap->lut[code] : 0.0;
                cap->largest[k] = code > cap->largest[k] ? code : cap->largest[k];
            }
            values[(size_t)x * nch + c] = cap->lut[code];
        }
        bits[x] = m;
    }
    return fill_from_brackets(cap, k, row_in, x0, x1, values, bits);
}

int sv_capture_divides_light(const sv_capture *cap)
{
    return (cap->flat.coef || cap->near_l) && !cap->field_held;
}

void sv_capture_light_row(const sv_capture *cap, int k, int y, float *g)
{
    if (cap->flat.coef)
        sv_flat_field_row(&cap->flat, k, y, g);
    if (!cap->near_l)
        return;
    const double *l = cap->near_l + 3 * (size_t)k;
    for (int x = 0; x < cap->width; x++) {
        double i[3], fall = sv_near_light(l, cap->near_d, cap->near_c, x, y, i);
        g[x] = cap->flat.coef ? (float)(g[x] * (l[2] / i[2])) : (float)fall;
    }
}

int sv_capture_decode_row(sv_capture *cap, int k, int y, float *values, uint8_t *bits)
{
    if (decode_values(cap, k, y, values, bits))
        return -1;
    /* the light even over the sample; an aligned capture's after the warp,
     * at the sample's point (src/warpread.c) */
    if (sv_capture_divides_light(cap) && !cap->warps) {
        const int nch = cap->channels;
        sv_capture_light_row(cap, k, y, cap->flat_row);
        for (int x = 0; x < cap->width; x++)
            for (int c = 0; c < nch; c++)
                values[(size_t)x * nch + c] /= cap->flat_row[x];
    }
    return 0;
}

/* Rows straight from the images: each decoded whole (sv_capture_decode_row),
 * the region's columns kept, exposure and calibration applied. */
static int read_band_direct(sv_capture *cap, int rows, float *samples, uint8_t *mask)
{
    const int w = cap->roi.width, nch = cap->channels;
    const size_t npix = (size_t)rows * (size_t)w;
    for (int y = 0; y < rows; y++) {
        for (int k = 0; k < cap->nimages; k++) {
            if (sv_capture_decode_row(cap, k, cap->next_row, cap->vrow, cap->brow))
                return -1;
            const float *src = cap->vrow + (size_t)cap->roi.x * nch;
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                for (int c = 0; c < nch; c++)
                    samples[((size_t)k * nch + c) * npix + p] =
                        src[(size_t)x * nch + c] * cap->inv_exposure[k] * cap->inv_irradiance[c];
                mask[(size_t)k * npix + p] = cap->brow[cap->roi.x + x];
            }
        }
        if (sv_capture_mask_row(cap, y, mask, npix))
            return -1;
        cap->next_row++;
    }
    return sv_capture_check_exposure(cap, cap->next_row >= cap->roi.y + cap->roi.height);
}

int sv_capture_read_band(sv_capture *cap, int rows, float *samples, uint8_t *mask)
{
    if (cap->warps)
        return sv_warped_read_band(cap, rows, samples, mask);
    /* rows above the region of interest are decoded and dropped (streams
     * only go forward) */
    while (cap->next_row < cap->roi.y) {
        for (int k = 0; k < cap->nimages; k++)
            if (cap->images[k] && (cap->frow ? sv_image_read_row_float(cap->images[k], cap->frow)
                                             : sv_image_read_row(cap->images[k], cap->row)))
                return sv_error_prefix("%s[%d]: ", cap->key, k);
        for (int i = 0; i < cap->nbrackets * cap->nimages; i++)
            if (cap->bracket_images[i] && sv_image_read_row(cap->bracket_images[i], cap->bracket_row))
                return sv_error_prefix("brackets[%d].inputs[%d]: ", i / cap->nimages, i % cap->nimages);
        if (sv_capture_mask_row(cap, 0, NULL, 0))
            return -1;
        cap->next_row++;
    }
    if (cap->next_row + rows > cap->roi.y + cap->roi.height)
        return sv_error("band of %d rows runs past the region of interest", rows);
    return read_band_direct(cap, rows, samples, mask);
}

void sv_capture_close(sv_capture *cap)
{
    if (!cap)
        return;
    for (int k = 0; cap->images && k < cap->nimages; k++)
        sv_image_close(cap->images[k]);
    free(cap->images);
    for (int i = 0; cap->bracket_images && i < cap->nbrackets * cap->nimages; i++)
        sv_image_close(cap->bracket_images[i]);
    free(cap->bracket_images);
    free(cap->bracket_scale);
    free(cap->bracket_row);
    free(cap->bracket_best);
    free(cap->lut);
    free(cap->inv_exposure);
    free(cap->light_scale);
    free(cap->patch_vw);
    free(cap->patch_ww);
    sv_flat_field_free(&cap->flat);
    free(cap->flat_row);
    free(cap->near_l);
    free(cap->row);
    free(cap->frow);
    free(cap->lit);
    free(cap->unsaturated);
    free(cap->opaque);
    free(cap->value_sum);
    free(cap->largest);
    free(cap->code_hist);
    for (int c = 0; cap->float_clip && c < cap->channels; c++)
        sv_float_clip_free(&cap->float_clip[c]);
    free(cap->float_clip);
    free(cap->vrow);
    free(cap->brow);
    sv_row_windows_free(cap);
    free(cap->own_warps);
    sv_image_close(cap->mask);
    free(cap->mask_row);
    free(cap->mask_frow);
    free(cap->mask_path);
    free(cap);
}
