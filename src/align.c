/* align.c: the registration pass (reduced copies, ECC per image, warps at
 * full resolution) and its JSON. */
#include "align.h"
#include "alignlight.h"
#include "imgread.h"
#include "msg.h"
#include "reduce.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 3x3 product c = a b. */
static void mul3(const double *a, const double *b, double *c)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* From a warp between reduced copies (OpenCV: pixel centres at integers) to
 * one between full images (centres at x + 0.5): W = T w T^-1 with
 * T(u) = f u + f / 2, the centre of reduced pixel u's block. */
static void to_full(const double *w, int f, double *out)
{
    const double T[9] = {f, 0, 0.5 * f, 0, f, 0.5 * f, 0, 0, 1};
    const double Ti[9] = {1.0 / f, 0, -0.5, 0, 1.0 / f, -0.5, 0, 0, 1};
    double tmp[9];
    mul3(w, Ti, tmp);
    mul3(T, tmp, out);
    for (int i = 0; i < 9; i++)
        out[i] /= out[8];
}

/* The farthest any corner of a W x H image moves under the full-resolution
 * warp M: a shift and a turn together, for every motion model. */
static double corner_motion(const double *m, int w, int h)
{
    const double xs[2] = {0, w}, ys[2] = {0, h};
    double most = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double x = xs[i], y = ys[j], d = m[6] * x + m[7] * y + m[8];
            double dx = (m[0] * x + m[1] * y + m[2]) / d - x, dy = (m[3] * x + m[4] * y + m[5]) / d - y;
            double r = sqrt(dx * dx + dy * dy);
            if (!(r <= most))   /* NaN too: a degenerate homography */
                most = r;
        }
    return most;
}

int sv_align_estimate(const sv_fit_config *cfg, const sv_flat_field *field, sv_warp *warps)
{
    const sv_align_settings *a = &cfg->align;
    sv_reduced ref = {0}, img = {0};
    unsigned char *valid = NULL;
    int rc = -1, w, h, ch, bits, factor;
    {
        sv_image *probe = sv_image_open(cfg->inputs[a->reference]);
        if (!probe)
            return sv_error_prefix("align: inputs[%d]: ", a->reference);
        sv_image_dims(probe, &w, &h, &ch, &bits);
        sv_image_close(probe);
    }
    factor = sv_reduce_factor(w, h, a->max_side);
    sv_info("align: %s, images reduced by %d (%dx%d), reference inputs[%d]\n",
            sv_motion_names[a->model], factor, w / factor, h / factor, a->reference);
    if (sv_reduce_image(cfg->inputs[a->reference], factor, &ref) ||
        sv_align_even_light(cfg, field, a->reference, w, h, &ref)) {
        sv_error_prefix("align: inputs[%d]: ", a->reference);
        sv_reduced_free(&ref);
        return -1;
    }
    for (int k = 0; k < cfg->ninputs; k++) {
        double small[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        sv_warp *wk = &warps[k];
        memset(wk, 0, sizeof *wk);
        wk->w[0] = wk->w[4] = wk->w[8] = 1;
        if (k == a->reference) {
            wk->cc = 1;
            wk->aligned = 1;
            continue;
        }
        if (!cfg->inputs[k])
            continue;   /* a missing shot: nothing to register */
        if (sv_reduce_image(cfg->inputs[k], factor, &img) ||
            sv_align_even_light(cfg, field, k, w, h, &img)) {
            sv_error_prefix("align: inputs[%d]: ", k);
            goto done;
        }
        /* where both hold a measurement (transparent pixels hold none) */
        if (ref.valid || img.valid) {
            if (!(valid = malloc((size_t)ref.width * ref.height))) {
                sv_error("out of memory");
                goto done;
            }
            for (size_t i = 0; i < (size_t)ref.width * ref.height; i++)
                valid[i] = (!ref.valid || ref.valid[i]) && (!img.valid || img.valid[i]);
        }
        double full[9];
        int failed = sv_ecc(ref.data, img.data, valid, ref.width, ref.height, a->model,
                            a->iterations, a->epsilon, small, &wk->cc);
        free(valid);
        valid = NULL;
        if (!failed && wk->cc < a->min_correlation)   /* converged, but onto nothing */
            failed = sv_error("ECC's correlation %.3f is below align.min_correlation %g: the image "
                              "does not match the reference", wk->cc, a->min_correlation);
        if (!failed) {
            /* A rig shifts a little; a warp that carries the image far has
             * followed what moves between the photos with the light: the
             * highlights of a material with little texture of its own (a
             * brushed disc's turn with the light, and ECC turns the image
             * to match them, at a high correlation) */
            double diag = sqrt((double)w * w + (double)h * h), moved;
            to_full(small, factor, full);
            moved = corner_motion(full, w, h);
            if (!(moved <= a->max_motion * diag))
                failed = sv_error("the warp moves an image corner by %.1f px (%.1f%% of the diagonal), "
                                  "beyond align.max_motion %g: ECC followed what moves between the "
                                  "photos, not the rig (highlights of a material with little texture "
                                  "of its own?); a capture that did not move needs no \"align\"",
                                  moved, 100.0 * moved / diag, a->max_motion);
        }
        if (failed) {
            if (!a->skip_failures) {
                sv_error_prefix("align: inputs[%d] ('%s'): ", k, cfg->inputs[k]);
                goto done;
            }
            sv_warn("align: inputs[%d] ('%s'): %s; used unaligned (on_failure \"skip\")\n", k,
                    cfg->inputs[k], sv_error_message());
        } else {
            memcpy(wk->w, full, sizeof full);
            wk->aligned = 1;
        }
        sv_reduced_free(&img);
        {
            /* how far the image's centre moved, and the turn */
            double cx = 0.5 * w, cy = 0.5 * h, d = wk->w[6] * cx + wk->w[7] * cy + wk->w[8];
            double dx = (wk->w[0] * cx + wk->w[1] * cy + wk->w[2]) / d - cx;
            double dy = (wk->w[3] * cx + wk->w[4] * cy + wk->w[5]) / d - cy;
            sv_info("align: inputs[%d]: centre moved %+.3f %+.3f px, turned %+.4f deg, correlation "
                    "%.4f\n", k, dx, dy, atan2(wk->w[3], wk->w[0]) * 180.0 / M_PI, wk->cc);
        }
    }
    rc = 0;
done:
    sv_reduced_free(&ref);
    sv_reduced_free(&img);
    return rc;
}

#ifndef HAVE_OPENCV
int sv_ecc(const float *templ, const float *image, const unsigned char *valid, int width,
           int height, int model, int iterations, double epsilon, double warp[9], double *cc)
{
    return sv_error("alignment needs OpenCV, and this build has none (configured --without-opencv)");
}
#endif

char *sv_align_json(const sv_fit_config *cfg, const sv_warp *warps)
{
    cJSON *root = cJSON_CreateObject(), *arr;
    char *text;
    cJSON_AddStringToObject(root, "model", sv_motion_names[cfg->align.model]);
    cJSON_AddNumberToObject(root, "reference", cfg->align.reference);
    cJSON_AddStringToObject(root, "convention",
                            "image pixel = W * (reference pixel, 1), 3x3 row-major; pixel (x, y) "
                            "covers [x, x+1) x [y, y+1)");
    arr = cJSON_AddArrayToObject(root, "images");
    for (int k = 0; k < cfg->ninputs; k++) {
        cJSON *e = cJSON_CreateObject();
        if (cfg->inputs[k])
            cJSON_AddStringToObject(e, "file", cfg->inputs[k]);
        else
            cJSON_AddNullToObject(e, "file");   /* a missing shot */
        cJSON_AddItemToObject(e, "warp", cJSON_CreateDoubleArray(warps[k].w, 9));
        cJSON_AddNumberToObject(e, "correlation", warps[k].cc);
        cJSON_AddBoolToObject(e, "aligned", warps[k].aligned);
        cJSON_AddItemToArray(arr, e);
    }
    text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text)
        sv_error("out of memory");
    return text;
}
