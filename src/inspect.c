/* inspect.c: `svbrdf inspect` (inspect.h).  The capture is read band by
 * band as the fit reads it (the region of interest, masks and exposures;
 * registration is not applied: the images are judged as stored), the
 * samples dropped, and the capture's own counts reported (of every opaque
 * sample of the region: the mask image's background is not left out). */
#include "inspect.h"
#include "calibrate.h"
#include "capture.h"
#include "brackethint.h"
#include "cliphint.h"
#include "clipcheck.h"
#include "geometry.h"
#include "msg.h"
#include "nearlight.h"
#include "progress.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { BAND_BYTES = 64 << 20 };   /* the samples of a band: read and dropped */

typedef struct {
    double mean, saturated, dark, transparent, largest;
    int ring;
    double theta_deg, phi_deg;   /* the light's direction, as the configuration gives it */
} image_stats;

static image_stats stats_of(const sv_fit_config *cfg, const sv_capture *cap, int k, long per_image)
{
    image_stats s;
    int j, r = sv_image_ring(cfg->rings, cfg->nrings, k, &j);
    double phi = fmod(sv_ring_azimuth(&cfg->rings[r], j) * 180.0 / M_PI, 360.0);
    s.ring = r;
    s.theta_deg = sv_ring_elevation(&cfg->rings[r], j) * 180.0 / M_PI;
    s.phi_deg = phi < 0 ? phi + 360.0 : phi;
    long op = cap->opaque[k];
    s.mean = cap->unsaturated[k] > 0 ? cap->value_sum[k] / cap->unsaturated[k] * cap->inv_exposure[k] : 0.0;
    s.saturated = op > 0 ? (double)(op - cap->unsaturated[k]) / op : 0.0;
    s.dark = op > 0 ? (double)(cap->unsaturated[k] - cap->lit[k]) / op : 0.0;
    s.transparent = per_image > 0 ? 1.0 - (double)op / per_image : 0.0;
    s.largest = cap->largest[k];
    return s;
}

static void print_table(const sv_fit_config *cfg, const sv_capture *cap, long per_image, int rows_read)
{
    const int floats = cap->bits == 32;
    printf("inspect: %s: %d images, a region of %dx%d, %s %s%s; %d of its %d rows read\n",
           cfg->file, cap->nimages, cap->roi.width, cap->roi.height, cap->channels == 3 ? "RGB" : "gray",
           floats ? "float" : cap->bits == 16 ? "16-bit" : "8-bit",
           floats ? "" : cfg->transfer == SV_TRANSFER_SRGB ? " sRGB" : " linear", rows_read, cap->roi.height);
    char from[96];
    if (cfg->light_distance > 0)
        printf("inspect: lights %g image widths from %s; the means below "
               "are of the images as stored, their fall-off left in\n", cfg->light_distance,
               sv_near_centre_text(cfg->light_centre, 1, from, sizeof from));
    if (cfg->camera_distance > 0)
        printf("inspect: the camera %g image widths over the images' centre (camera_distance)\n",
               cfg->camera_distance);
    if (floats && cfg->saturation_value > 0)
        printf("inspect: saturated: at or above saturation_value %g; dark: at or below 0\n", cfg->saturation_value);
    else if (floats)
        printf("inspect: saturated: nothing (no saturation_value set); dark: at or below 0\n");
    else
        printf("inspect: saturated: codes at or above %d; dark: at or below black_level %d\n", cap->saturation,
               cap->black);
    if (cap->nbrackets)
        printf("inspect: %d bracket%s in the inputs' saturated samples: %ld of them, so saturated "
               "below counts what no bracket holds, and mean takes the brackets' values\n", cap->nbrackets,
               cap->nbrackets == 1 ? " fills" : "s fill", cap->filled);
    for (int b = 0; b < cap->nbrackets; b++) {
        double r;
        long n;
        char e[32];
        sv_bracket_exposure_text(cfg, b, e, sizeof e);
        if (sv_bracket_ratio(cap, b, &r, &n))
            printf("inspect: brackets[%d] (exposure %s): the inputs read %.4g times its values over its "
                   "exposure, on the %ld samples both hold (1 where the exposure is right)\n", b, e, r, n);
        else
            printf("inspect: brackets[%d] (exposure %s): too few samples that both hold (%ld) to check its "
                   "exposure\n", b, e, n);
    }
    printf("%6s %5s %11s %10s %10s %10s %12s %10s  %s\n", "image", "ring", "azimuth", "mean", "saturated", "dark",
           "transparent", floats ? "largest" : "max code", "file");
    double lo = -1, hi = 0;
    for (int k = 0; k < cap->nimages; k++) {
        image_stats s = stats_of(cfg, cap, k, per_image);
        if (!cap->inputs[k]) {   /* a missing shot: its light, no photograph */
            printf("%6d %5d %7.2f deg %10s  (missing: null in the inputs)\n", k, s.ring, s.phi_deg, "-");
            continue;
        }
        printf("%6d %5d %7.2f deg %10.4g %9.2f%% %9.2f%% %11.2f%% %10.6g  %s\n", k, s.ring, s.phi_deg, s.mean,
               100 * s.saturated, 100 * s.dark, 100 * s.transparent, s.largest, cap->inputs[k]);
        lo = lo < 0 || s.mean < lo ? s.mean : lo;
        hi = s.mean > hi ? s.mean : hi;
    }
    /* a ring of a matte material holds one level; a shiny one's highlight
     * raises the images it passes through: the spread is for the user to judge */
    printf("inspect: mean (exposure%s applied, saturated samples left out) from %.4g to %.4g",
           cap->light_scale ? " and light scale" : "", lo, hi);
    if (lo > 0)
        printf(" (%.3g:1)", hi / lo);
    printf("\n");
    char text[256];
    if (cap->flat.coef)   /* divided out in fit; the figures above are of the images as stored */
        printf("inspect: flat field from the card's images (not applied above): %s\n",
               sv_flat_field_describe(&cap->flat, text, sizeof text));
    if (cap->light_scale)
        printf("inspect: light scale on the white patch (calibration.white.per_image, divided out): %s\n",
               sv_light_scale_describe(cap, text, sizeof text));
}

static int print_json(const sv_fit_config *cfg, const sv_capture *cap, long per_image, int rows_read,
                      const char *refusal)
{
    cJSON *root = cJSON_CreateObject(), *imgs, *clips;
    char *text = NULL;
    if (!root)
        return sv_error("out of memory");
    cJSON_AddStringToObject(root, "config", cfg->file);
    cJSON_AddNumberToObject(root, "width", cap->width);
    cJSON_AddNumberToObject(root, "height", cap->height);
    cJSON *roi = cJSON_AddObjectToObject(root, "region");
    if (roi) {
        cJSON_AddNumberToObject(roi, "x", cap->roi.x);
        cJSON_AddNumberToObject(roi, "y", cap->roi.y);
        cJSON_AddNumberToObject(roi, "width", cap->roi.width);
        cJSON_AddNumberToObject(roi, "height", cap->roi.height);
    }
    cJSON_AddNumberToObject(root, "channels", cap->channels);
    cJSON_AddNumberToObject(root, "bits", cap->bits);
    cJSON_AddNumberToObject(root, "rows_read", rows_read);
    if (cfg->light_distance > 0)   /* the images' means are as stored: the fall-off left in */
        cJSON_AddNumberToObject(root, "light_distance", cfg->light_distance);
    if (cfg->camera_distance > 0)
        cJSON_AddNumberToObject(root, "camera_distance", cfg->camera_distance);
    if (cfg->light_distance > 0)   /* the axis they stand around, given or the images' centre */
        cJSON_AddItemToObject(root, "light_centre", cJSON_CreateDoubleArray(cap->near_c, 2));
    if (cap->bits == 32) {
        if (cfg->saturation_value > 0)
            cJSON_AddNumberToObject(root, "saturation_value", cfg->saturation_value);
        else
            cJSON_AddNullToObject(root, "saturation_value");
    } else {
        cJSON_AddNumberToObject(root, "black_level", cap->black);
        cJSON_AddNumberToObject(root, "saturation_level", cap->saturation);
        if (cap->nbrackets) {
            cJSON_AddNumberToObject(root, "brackets", cap->nbrackets);
            cJSON_AddNumberToObject(root, "bracket_filled", (double)cap->filled);
            cJSON *ratios = cJSON_AddArrayToObject(root, "bracket_ratio");
            for (int b = 0; ratios && b < cap->nbrackets; b++) {
                double r;
                long n;
                cJSON_AddItemToArray(ratios, sv_bracket_ratio(cap, b, &r, &n) ? cJSON_CreateNumber(r)
                                                                              : cJSON_CreateNull());
            }
        }
    }
    imgs = cJSON_AddArrayToObject(root, "inputs");
    for (int k = 0; imgs && k < cap->nimages; k++) {
        image_stats s = stats_of(cfg, cap, k, per_image);
        cJSON *o = cJSON_CreateObject();
        if (!o)
            break;
        cJSON_AddItemToArray(imgs, o);
        if (cap->inputs[k])
            cJSON_AddStringToObject(o, "file", cap->inputs[k]);
        else
            cJSON_AddNullToObject(o, "file");
        cJSON_AddNumberToObject(o, "ring", s.ring);
        cJSON_AddNumberToObject(o, "theta_i", s.theta_deg);
        cJSON_AddNumberToObject(o, "phi", s.phi_deg);
        if (!cap->inputs[k])
            continue;   /* a missing shot: where its light was, nothing read */
        double light = cap->light_scale ? cap->light_scale[k] : 1.0;
        cJSON_AddNumberToObject(o, "exposure", 1.0 / (cap->inv_exposure[k] * light));
        if (cap->light_scale)
            cJSON_AddNumberToObject(o, "light_scale", light);
        cJSON_AddNumberToObject(o, "mean", s.mean);
        cJSON_AddNumberToObject(o, "saturated", s.saturated);
        cJSON_AddNumberToObject(o, "dark", s.dark);
        cJSON_AddNumberToObject(o, "transparent", s.transparent);
        cJSON_AddNumberToObject(o, cap->bits == 32 ? "largest" : "max_code", s.largest);
    }
    if (cap->flat.coef) {   /* the fields' range over the region (docs/inputs.md, "Flat field") */
        cJSON *ff = cJSON_AddObjectToObject(root, "flat_field");
        cJSON_AddNumberToObject(ff, "degree", cap->flat.degree);
        cJSON_AddNumberToObject(ff, "least", cap->flat.lo);
        cJSON_AddNumberToObject(ff, "least_image", cap->flat.lo_image);
        cJSON_AddNumberToObject(ff, "largest", cap->flat.hi);
        cJSON_AddNumberToObject(ff, "largest_image", cap->flat.hi_image);
    }
    clips = cJSON_AddArrayToObject(root, "clips");
    for (int c = 0; clips && c < cap->channels; c++) {
        sv_plateau p;
        cJSON *o;
        if (!sv_capture_plateau(cap, c, &p) || !(o = cJSON_CreateObject()))
            continue;
        cJSON_AddItemToArray(clips, o);
        static const char *const rgb[3] = {"R", "G", "B"};
        cJSON_AddStringToObject(o, "channel", cap->channels == 3 ? rgb[c] : "Y");
        cJSON_AddNumberToObject(o, cap->bits == 32 ? "value" : "code", cap->bits == 32 ? p.value : p.code);
        cJSON_AddNumberToObject(o, "samples", (double)p.count);
        cJSON_AddNumberToObject(o, "fraction", p.total > 0 ? (double)p.count / p.total : 0.0);
    }
    if (refusal)
        cJSON_AddStringToObject(root, "refused", refusal);
    else
        cJSON_AddNullToObject(root, "refused");
    text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text)
        return sv_error("out of memory");
    printf("%s\n", text);
    free(text);
    return 0;
}

int sv_run_inspect(const sv_fit_config *cfg, int as_json)
{
    sv_capture *cap = sv_capture_open(cfg);
    float *samples = NULL;
    uint8_t *mask = NULL;
    int rc = -1, rows_read = 0, band;
    char refusal[1024] = "";
    if (!cap)
        return sv_error_prefix("%s: ", cfg->file);
    cap->field_held = 1;   /* the counts are of the images as stored (and taken before the field) */
    const int w = cap->roi.width, h = cap->roi.height;
    const size_t per_row = (size_t)w * cap->nimages * cap->channels * sizeof(float);
    band = per_row > 0 && BAND_BYTES / per_row < (size_t)h ? (int)(BAND_BYTES / per_row) : h;
    band = band < 1 ? 1 : band;
    samples = malloc(per_row * band);
    mask = malloc((size_t)w * cap->nimages * band);
    if (!samples || !mask) {
        sv_error("out of memory for a band of %d rows of %d pixels", band, w);
        goto done;
    }
    if (cfg->align.enabled && !as_json)
        sv_info("inspect: the images are judged as stored (\"align\" registers them in fit)\n");
    sv_progress prog;
    sv_progress_begin(&prog);
    for (int y0 = 0; y0 < h; y0 += band) {
        int rows = h - y0 < band ? h - y0 : band;
        if (sv_capture_read_band(cap, rows, samples, mask)) {
            /* the exposure check comes with the last row: the counts are
             * whole, so the table is printed before the refusal */
            if (cap->next_row < cap->roi.y + h)
                goto done;
            snprintf(refusal, sizeof refusal, "%s", sv_error_message());
        }
        rows_read = y0 + rows;
        sv_progress_update(&prog, "inspect: band", y0 / band + 1, (h + band - 1) / band, rows_read, h, "rows",
                           "rows/s");
    }
    const long per_image = (long)rows_read * w * cap->channels;
    if (as_json) {
        if (print_json(cfg, cap, per_image, rows_read, refusal[0] ? refusal : NULL))
            goto done;
    } else {
        print_table(cfg, cap, per_image, rows_read);
    }
    fflush(stdout);
    sv_clip_warn(cfg->file, cap, rows_read, h, 0);
    sv_bracket_warn(cfg->file, cfg, cap, 0);
    if (refusal[0]) {
        sv_error("%s: %s", cfg->file, refusal);
        goto done;
    }
    rc = 0;
done:
    if (rc && !refusal[0])
        sv_error_prefix("%s: ", cfg->file);
    free(samples);
    free(mask);
    sv_capture_close(cap);
    return rc;
}
