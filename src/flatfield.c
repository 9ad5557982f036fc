/* flatfield.c: each image's light over the sample, from a white card (flatfield.h). */
#include "flatfield.h"
#include "capture.h"
#include "imgread.h"
#include "msg.h"
#include "nearlight.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    BAND_BYTES = 64 << 20,   /* the card's samples of a band: read and dropped */
    GRID_SIDE = 256,         /* a field is fitted to about this many samples a side */
    CHECK_SIDE = 17          /* and its extremes looked for on this grid */
};
#define FIELD_LEAST 0.05     /* of the centre's: a field darker than this is not a card's */

static double coord(int x, int size) { return 2.0 * (x + 0.5) / size - 1.0; }

/* The monomials u^i v^j, i + j <= degree, by total degree, then by j. */
static void basis(int degree, double u, double v, double *b)
{
    int t = 0;
    for (int d = 0; d <= degree; d++)
        for (int j = 0; j <= d; j++)
            b[t++] = pow(u, d - j) * pow(v, j);
}

static double field_at(const sv_flat_field *ff, int k, double u, double v)
{
    double b[SV_FLAT_MAX_TERMS], g = 0;
    basis(ff->degree, u, v, b);
    for (int t = 0; t < ff->nterms; t++)
        g += ff->coef[(size_t)k * ff->nterms + t] * b[t];
    return g;
}

void sv_flat_field_row(const sv_flat_field *ff, int k, int y, float *g)
{
    /* a[i] = sum_j c_ij v^j, then Horner in u: degree + 1 products a column */
    double a[SV_FLAT_MAX_DEGREE + 1] = {0}, v = coord(y, ff->height);
    const double *c = ff->coef + (size_t)k * ff->nterms;
    int t = 0;
    for (int d = 0; d <= ff->degree; d++)
        for (int j = 0; j <= d; j++)
            a[d - j] += c[t++] * pow(v, j);
    for (int x = 0; x < ff->width; x++) {
        double u = coord(x, ff->width), s = a[ff->degree];
        for (int i = ff->degree - 1; i >= 0; i--)
            s = s * u + a[i];
        g[x] = (float)s;
    }
}

/* Solves A c = b for a symmetric positive definite A (n x n, overwritten)
 * by Cholesky; -1 where A is not (too few samples for the terms). */
static int solve_spd(double *A, double *b, int n)
{
    for (int j = 0; j < n; j++) {
        double d = A[j * n + j];
        for (int k = 0; k < j; k++)
            d -= A[j * n + k] * A[j * n + k];
        if (!(d > 1e-12 * (A[0] > 0 ? A[0] : 1)))
            return -1;
        A[j * n + j] = sqrt(d);
        for (int i = j + 1; i < n; i++) {
            double s = A[i * n + j];
            for (int k = 0; k < j; k++)
                s -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = s / A[j * n + j];
        }
    }
    for (int i = 0; i < n; i++) {   /* L y = b, then L^T c = y */
        for (int k = 0; k < i; k++)
            b[i] -= A[i * n + k] * b[k];
        b[i] /= A[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++)
            b[i] -= A[k * n + i] * b[k];
        b[i] /= A[i * n + i];
    }
    return 0;
}

/* Image k's least squares from its normal equations, scaled to 1 at the
 * rig's axis (the images' centre, or light_centre: every light of a ring
 * is as far from it, so it receives the same light from each), its
 * extremes over the fit's region of interest (roi) looked for. */
static int solve_image(const sv_fit_config *cfg, sv_flat_field *ff, int k, double *ata, double *atb,
                       const sv_roi *roi)
{
    const int T = ff->nterms;
    double *c = ff->coef + (size_t)k * T, n = ata[0];
    if (n < 4 * T || solve_spd(ata, atb, T))
        return sv_error("flat_field.inputs[%d]: '%s': %.0f valid samples of the card in the region, "
                        "too few to fit a field of degree %d (%d terms)", k, cfg->flat_field.inputs[k],
                        n, ff->degree, T);
    memcpy(c, atb, sizeof(double) * T);
    const double centre = field_at(ff, k, 2.0 * ff->axis[0] / ff->width - 1.0,   /* coord()'s frame */
                                   2.0 * ff->axis[1] / ff->height - 1.0);
    char at[96];
    if (!(centre > 0))
        return sv_error("flat_field.inputs[%d]: '%s': the card reflects no light at %s", k,
                        cfg->flat_field.inputs[k], sv_near_centre_text(ff->axis_given, 0, at, sizeof at));
    for (int t = 0; t < T; t++)
        c[t] /= centre;
    for (int gy = 0; gy < CHECK_SIDE; gy++) {
        for (int gx = 0; gx < CHECK_SIDE; gx++) {
            int x = roi->x + (int)((double)gx / (CHECK_SIDE - 1) * (roi->width - 1));
            int y = roi->y + (int)((double)gy / (CHECK_SIDE - 1) * (roi->height - 1));
            double g = field_at(ff, k, coord(x, ff->width), coord(y, ff->height));
            if (g < FIELD_LEAST)
                return sv_error("flat_field.inputs[%d]: '%s': the field fitted to the card falls to "
                                "%.3g of the axis's at column %d, row %d: the card's image should be "
                                "lit as inputs[%d] is, over the whole region", k,
                                cfg->flat_field.inputs[k], g, x, y, k);
            if (g < ff->lo) {
                ff->lo = g;
                ff->lo_image = k;
            }
            if (g > ff->hi) {
                ff->hi = g;
                ff->hi_image = k;
            }
        }
    }
    return 0;
}

/* The inputs' size from their first image's header, so a card of another
 * size is refused before the pass over the cards, not after it. */
static int same_size(const sv_fit_config *cfg, const sv_capture *cap)
{
    int w, h, ch, bits, k0 = sv_first_input(cfg);
    sv_image *im = sv_image_open(cfg->inputs[k0]);
    if (!im) {
        sv_error_prefix("%s[%d]: ", cfg->inputs_key ? cfg->inputs_key : "inputs", k0);
        return -1;
    }
    sv_image_dims(im, &w, &h, &ch, &bits);
    sv_image_close(im);
    if (w == cap->width && h == cap->height)
        return 0;
    return sv_error("flat_field: the card's images are %dx%d, the inputs %dx%d", cap->width, cap->height,
                    w, h);
}

int sv_flat_field_measure(const sv_fit_config *cfg, sv_flat_field *ff)
{
    sv_fit_config card = *cfg;   /* the card's images, linearised alike, as stored */
    sv_capture *cap = NULL;
    float *samples = NULL;
    uint8_t *mask = NULL;
    double *ata = NULL, *atb = NULL;
    int rc = -1;
    memset(ff, 0, sizeof *ff);
    ff->lo = HUGE_VAL;
    ff->hi = -HUGE_VAL;
    card.inputs = cfg->flat_field.inputs;
    card.inputs_key = "flat_field.inputs";
    card.stack = 0;
    card.flat_field.n = 0;
    card.nbrackets = 0;        /* the card's own exposure */
    card.light_distance = 0;   /* the card shows the light as it falls, near or far */
    card.mask = NULL;
    card.exposure = NULL;
    card.exposure_exif = 0;
    card.calibration.mode = 0;
    card.calibration.per_image = 0;
    card.align.enabled = 0;
    memset(&card.roi, 0, sizeof card.roi);   /* read whole; the card's region kept below */
    if (!(cap = sv_capture_open(&card)) || same_size(cfg, cap))
        goto done;
    const int n = cfg->ninputs, nch = cap->channels, w = cap->width;
    sv_roi reg = cfg->flat_field.region, fit = cfg->roi;
    if (reg.width == 0)
        reg = (sv_roi){0, 0, cap->width, cap->height};
    if (fit.width == 0)
        fit = (sv_roi){0, 0, cap->width, cap->height};
    if ((long)reg.x + reg.width > cap->width || (long)reg.y + reg.height > cap->height) {
        sv_error("flat_field.region: x %d, y %d, %dx%d lies outside the card's %dx%d images", reg.x,
                 reg.y, reg.width, reg.height, cap->width, cap->height);
        goto done;
    }
    if (sv_near_centre(cfg->light_centre, cap->width, cap->height, ff->axis))
        goto done;
    ff->axis_given[0] = cfg->light_centre[0];
    ff->axis_given[1] = cfg->light_centre[1];
    if (reg.x > ff->axis[0] || reg.x + reg.width < ff->axis[0] || reg.y > ff->axis[1] ||
        reg.y + reg.height < ff->axis[1]) {
        char at[96];
        sv_error("flat_field.region: x %d, y %d, %dx%d does not hold %s, where each field is taken as 1 "
                 "(the rig's axis)", reg.x, reg.y, reg.width, reg.height,
                 sv_near_centre_text(ff->axis_given, 0, at, sizeof at));
        goto done;
    }
    ff->degree = cfg->flat_field.degree;
    ff->nterms = (ff->degree + 1) * (ff->degree + 2) / 2;
    ff->nimages = n;
    ff->width = cap->width;
    ff->height = cap->height;
    const int T = ff->nterms, side = reg.width < reg.height ? reg.width : reg.height;
    const int step = side / GRID_SIDE > 1 ? side / GRID_SIDE : 1, h = reg.y + reg.height;
    const size_t per_row = (size_t)w * n * nch * sizeof(float);
    int band = per_row > 0 && BAND_BYTES / per_row < (size_t)h ? (int)(BAND_BYTES / per_row) : h;
    band = band < 1 ? 1 : band;
    ff->coef = calloc((size_t)n * T, sizeof *ff->coef);
    ata = calloc((size_t)n * T * T, sizeof *ata);
    atb = calloc((size_t)n * T, sizeof *atb);
    samples = malloc(per_row * band);
    mask = malloc((size_t)w * n * band);
    if (!ff->coef || !ata || !atb || !samples || !mask) {
        sv_error("out of memory for the flat field");
        goto done;
    }
    for (int y0 = 0; y0 < h; y0 += band) {   /* the rows down to the region's last */
        int rows = h - y0 < band ? h - y0 : band;
        const size_t npix = (size_t)rows * w;
        if (sv_capture_read_band(cap, rows, samples, mask))
            goto done;
        for (int y = 0; y < rows; y++) {
            if (y0 + y < reg.y || (y0 + y - reg.y) % step)
                continue;
            double v = coord(y0 + y, ff->height);
            for (int x = reg.x; x < reg.x + reg.width; x += step) {
                double b[SV_FLAT_MAX_TERMS], u = coord(x, ff->width);
                size_t p = (size_t)y * w + x;
                basis(ff->degree, u, v, b);
                for (int k = 0; k < n; k++) {
                    double lum = 0;
                    if (mask[(size_t)k * npix + p])
                        continue;   /* a channel saturated or dark: not the card's level */
                    for (int c = 0; c < nch; c++)
                        lum += samples[((size_t)k * nch + c) * npix + p];
                    double *A = ata + (size_t)k * T * T, *B = atb + (size_t)k * T;
                    for (int i = 0; i < T; i++) {
                        B[i] += b[i] * lum;
                        for (int j = 0; j <= i; j++)
                            A[i * T + j] += b[i] * b[j];
                    }
                }
            }
        }
    }
    for (int k = 0; k < n; k++) {
        double *A = ata + (size_t)k * T * T;
        if (!cfg->inputs[k]) {   /* a missing shot: no card read, a field of 1 */
            ff->coef[(size_t)k * T] = 1.0;
            continue;
        }
        for (int i = 0; i < T; i++)   /* the upper triangle from the lower */
            for (int j = i + 1; j < T; j++)
                A[i * T + j] = A[j * T + i];
        if (solve_image(cfg, ff, k, A, atb + (size_t)k * T, &fit))
            goto done;
    }
    rc = 0;
done:
    free(samples);
    free(mask);
    free(ata);
    free(atb);
    sv_capture_close(cap);
    if (rc)
        sv_flat_field_free(ff);
    return rc;
}

int sv_flat_field_copy(sv_flat_field *dst, const sv_flat_field *src)
{
    *dst = *src;
    dst->coef = NULL;
    if (!src->coef)
        return 0;
    if (!(dst->coef = malloc(sizeof(double) * (size_t)src->nimages * src->nterms)))
        return sv_error("out of memory");
    memcpy(dst->coef, src->coef, sizeof(double) * (size_t)src->nimages * src->nterms);
    return 0;
}

const char *sv_flat_field_describe(const sv_flat_field *ff, char *buf, size_t n)
{
    char at[96];
    snprintf(buf, n, "degree %d: the light over the region from %.4f (inputs[%d]) to %.4f (inputs[%d]) of "
             "that at %s", ff->degree, ff->lo, ff->lo_image, ff->hi, ff->hi_image,
             sv_near_centre_text(ff->axis_given, 0, at, sizeof at));
    return buf;
}

void sv_flat_field_free(sv_flat_field *ff)
{
    free(ff->coef);
    memset(ff, 0, sizeof *ff);
}
