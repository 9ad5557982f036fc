/* calibrate.c: the irradiance from a white patch, over all images and per image. */
#include "calibrate.h"
#include "capture.h"
#include "geometry.h"
#include "nearlight.h"
#include "msg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* albedo cos(theta_k) / pi of image k's light: what the patch reflects of E */
static double patch_weight(const sv_fit_config *cfg, int k)
{
    int j, r = sv_image_ring(cfg->rings, cfg->nrings, k, &j);
    return cfg->calibration.albedo * fmax(cos(sv_ring_elevation(&cfg->rings[r], j)), 0.0) / M_PI;
}

/* The same at the patch's pixel p for a near light, the elevation the
 * pixel sees it at (docs/model.md, "A near light"; the capture cap has
 * divided its inverse square out). */
static double near_weight(const sv_fit_config *cfg, const sv_capture *cap, int k, size_t p)
{
    const sv_roi *w = &cfg->calibration.white;
    double i[3];
    sv_near_light(cap->near_l + 3 * (size_t)k, cap->near_d, cap->near_c, w->x + (int)(p % (size_t)w->width),
                  w->y + (int)(p / (size_t)w->width), i);
    return cfg->calibration.albedo * fmax(i[2], 0.0) / M_PI;
}

int sv_patch_sums(const sv_fit_config *cfg, const sv_flat_field *field, int *nch, double *vw,
                  double *ww)
{
    const sv_roi *r = &cfg->calibration.white;
    sv_fit_config patch = *cfg;   /* the same inputs, cropped to the patch, no mask, as stored */
    sv_capture *cap = NULL;
    float *samples = NULL;
    uint8_t *mask = NULL;
    int rc = -1;
    if ((long)r->width * r->height > SV_CALIB_MAX_PIXELS)
        return sv_error("calibration.white: a patch of %dx%d pixels is larger than needed "
                        "(at most %d pixels)", r->width, r->height, SV_CALIB_MAX_PIXELS);
    patch.roi = *r;
    patch.mask = NULL;
    patch.calibration.per_image = 0;   /* its own light scales are what is measured here */
    patch.flat_field.n = 0;            /* the whole capture's field, not one of the patch */
    if (!(cap = sv_capture_open_with_field(&patch, field)))
        return sv_error_prefix("calibration.white: ");
    const int channels = *nch = cap->channels;
    const size_t npix = (size_t)r->width * r->height;
    samples = malloc(sizeof(float) * cfg->ninputs * channels * npix);
    mask = malloc((size_t)cfg->ninputs * npix);
    if (!samples || !mask) {
        sv_error("out of memory for the white patch");
        goto done;
    }
    if (sv_capture_read_band(cap, r->height, samples, mask)) {
        sv_error_prefix("calibration.white: ");
        goto done;
    }
    for (int k = 0; k < cfg->ninputs; k++) {
        double w = patch_weight(cfg, k);
        for (int c = 0; c < channels; c++) {
            double s = 0, sn = 0, wn = 0;
            long n = 0;
            for (size_t p = 0; p < npix; p++) {
                if ((mask[(size_t)k * npix + p] >> c) & 1)
                    continue;
                double v = samples[((size_t)k * channels + c) * npix + p];
                s += v;
                n++;
                if (cap->near_l) {   /* each pixel its own weight */
                    double wp = near_weight(cfg, cap, k, p);
                    sn += v * wp;
                    wn += wp * wp;
                }
            }
            vw[3 * k + c] = cap->near_l ? sn : s * w;
            ww[3 * k + c] = cap->near_l ? wn : (double)n * w * w;
        }
    }
    rc = 0;
done:
    free(samples);
    free(mask);
    sv_capture_close(cap);
    return rc;
}

int sv_light_scales(const sv_fit_config *cfg, int channels, const double *vw, const double *ww,
                    double *scale)
{
    const sv_roi *r = &cfg->calibration.white;
    double mean = 0;
    const int present = sv_photographs(cfg);
    for (int k = 0; k < cfg->ninputs; k++) {
        double e = 0;
        if (!cfg->inputs[k]) {   /* a missing shot: no light to measure, none to divide */
            scale[k] = 0;
            continue;
        }
        for (int c = 0; c < channels; c++) {
            if (!(ww[3 * k + c] > 0))
                return sv_error("calibration.white.per_image: inputs[%d] '%s': the white patch at x "
                                "%d, y %d (%dx%d) holds no valid sample in channel %d (saturated, "
                                "dark, or the light below the horizon)", k, cfg->inputs[k], r->x,
                                r->y, r->width, r->height, c);
            e += vw[3 * k + c] / ww[3 * k + c];
        }
        if (!(e > 0))
            return sv_error("calibration.white.per_image: inputs[%d] '%s': the white patch at x %d, "
                            "y %d (%dx%d) reflects no light", k, cfg->inputs[k], r->x, r->y,
                            r->width, r->height);
        scale[k] = e;
        mean += e / present;
    }
    for (int k = 0; k < cfg->ninputs; k++)
        scale[k] = cfg->inputs[k] ? scale[k] / mean : 1.0;
    return 0;
}

/* the least and largest scale, over the photographs (INPUTS[k] not NULL) */
static void extremes(char *const *inputs, int n, const double *scale, int *lo, int *hi)
{
    *lo = *hi = 0;
    while (*lo < n - 1 && !inputs[*lo])
        *lo = *hi = *lo + 1;
    for (int k = *lo + 1; k < n; k++) {
        if (!inputs[k])
            continue;
        *lo = scale[k] < scale[*lo] ? k : *lo;
        *hi = scale[k] > scale[*hi] ? k : *hi;
    }
}

/* Without per_image, the sums tell whether it was needed: a light whose
 * strength changes from image to image leaves that change in the data,
 * fitted as reflectance. Judged on patches of at least UNEVEN_SAMPLES valid
 * samples an image and channel, where the noise moves a scale far less
 * than UNEVEN_SPREAD (5% noise: 0.16%). */
enum { UNEVEN_SAMPLES = 1000 };
#define UNEVEN_SPREAD 0.02
static void warn_uneven_light(const sv_fit_config *cfg, int channels, const double *vw, const double *ww)
{
    double *scale = malloc(sizeof(double) * cfg->ninputs);
    int lo = 0, hi = 0, ok = scale != NULL;
    for (int k = 0; ok && k < cfg->ninputs; k++) {
        double w = patch_weight(cfg, k);
        if (!cfg->inputs[k])
            continue;
        for (int c = 0; c < channels; c++)
            ok = ok && w > 0 && ww[3 * k + c] / (w * w) >= UNEVEN_SAMPLES;
    }
    if (ok && !sv_light_scales(cfg, channels, vw, ww, scale)) {
        extremes(cfg->inputs, cfg->ninputs, scale, &lo, &hi);
        if (scale[hi] - scale[lo] > UNEVEN_SPREAD)
            sv_warn("calibration.white: the light on the patch changes from image to image, from "
                    "%.4f (inputs[%d]) to %.4f (inputs[%d]) of its mean, and the fit would take "
                    "that for the material: \"per_image\": true divides each image's own out "
                    "(docs/inputs.md, \"Calibration\")\n", scale[lo], lo, scale[hi], hi);
    }
    sv_error_clear();   /* a patch sv_light_scales refuses is no warning's business */
    free(scale);
}

const char *sv_light_scale_describe(const sv_capture *cap, char *buf, size_t n)
{
    int lo, hi;
    extremes(cap->inputs, cap->nimages, cap->light_scale, &lo, &hi);
    snprintf(buf, n, "from %.4f (inputs[%d]) to %.4f (inputs[%d]) of the images' mean",
             cap->light_scale[lo], lo, cap->light_scale[hi], hi);
    return buf;
}

int sv_calibrate(const sv_fit_config *cfg, const sv_capture *cap, double E[3])
{
    const sv_roi *r = &cfg->calibration.white;
    int channels = cap->channels;
    const int n = cfg->ninputs;
    double *vw = cap->patch_vw, *ww = cap->patch_ww, *own = NULL;
    int rc = -1;
    if (cfg->calibration.mode == SV_CALIB_IRRADIANCE) {
        for (int c = 0; c < 3; c++)
            E[c] = cfg->calibration.irradiance[c];
        return 0;
    }
    if (!vw) {   /* no light scales: the sums are read here */
        if (!(own = calloc(6 * (size_t)n, sizeof *own)))
            return sv_error("out of memory for the white patch");
        vw = own;
        ww = own + 3 * (size_t)n;
        if (sv_patch_sums(cfg, &cap->flat, &channels, vw, ww))
            goto done;
    }
    for (int c = 0; c < channels; c++) {
        /* least squares over the valid samples, each divided by its image's
         * light scale: E = sum (v / s_k) w / sum w^2 */
        double num = 0, den = 0;
        for (int k = 0; k < n; k++) {
            num += vw[3 * k + c] / (cap->light_scale ? cap->light_scale[k] : 1.0);
            den += ww[3 * k + c];
        }
        E[c] = den > 0 ? num / den : 0;
        if (!(E[c] > 0)) {
            sv_error("calibration.white: the patch at x %d, y %d (%dx%d) reflects no light in "
                     "channel %d", r->x, r->y, r->width, r->height, c);
            goto done;
        }
    }
    for (int c = channels; c < 3; c++)
        E[c] = E[channels - 1];
    if (own)
        warn_uneven_light(cfg, channels, vw, ww);
    rc = 0;
done:
    free(own);
    return rc;
}
