/* report.c: `svbrdf report`: one JSON document describing the maps (their
 * planes, decimated and coded in 16 bits, statistics and histograms at full
 * resolution, flag fractions, and chosen pixels with their measured samples
 * and fitted signal), put into the HTML templates of html/ (report.html and
 * viewer.html), which draw everything in the browser.  The fitted curves
 * are evaluated here with kernels/model.h, the fit's own model code. */
#include "report.h"
#include "capture.h"
#include "warpload.h"
#include "clrt.h"
#include "config.h"
#include "fsutil.h"
#include "geometry.h"
#include "mapsread.h"
#include "msg.h"
#include "nearlight.h"
#include "../kernels/flags.h"
#include "../kernels/model.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define HIST_BINS 64
#define CURVE_POINTS 180

/* ---- coding ---------------------------------------------------------------- */

static char *base64(const uint8_t *in, size_t n)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(4 * ((n + 2) / 3) + 1), *o = out;
    if (!out)
        return NULL;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16 | (i + 1 < n ? (uint32_t)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        *o++ = tab[v >> 18 & 63];
        *o++ = tab[v >> 12 & 63];
        *o++ = i + 1 < n ? tab[v >> 6 & 63] : '=';
        *o++ = i + 2 < n ? tab[v & 63] : '=';
    }
    *o = '\0';
    return out;
}

/* One quantity over the pixels of the maps. */
typedef struct {
    const char *name, *unit;
    int plane;          /* parameter plane, or -1 for a derived value */
    int derived;        /* DER_* */
} quantity;

enum { DER_NONE, DER_ANISO, DER_SPEC, DER_THN_DEG, DER_PHIA_DEG, DER_FLAGS };

static double value_of(const sv_maps_data *m, const quantity *q, size_t p)
{
    const size_t np = (size_t)m->width * m->height;
    const float *P = m->params;
    switch (q->derived) {
    case DER_ANISO: return P[SV_P_AY * np + p] > 0 ? P[SV_P_AX * np + p] / P[SV_P_AY * np + p] : 1;
    case DER_SPEC: return 0.5 * (P[SV_P_AX * np + p] + P[SV_P_AY * np + p]);
    case DER_THN_DEG: return P[SV_P_THN * np + p] * 180 / M_PI;
    case DER_PHIA_DEG: return P[SV_P_PHIA * np + p] * 180 / M_PI;
    case DER_FLAGS: return m->flags ? m->flags[p] & 0xffff : 0;
    default: return P[q->plane * np + p];
    }
}

/* A standard error of 1000 means "unknown" (docs/maps.md). */
static int unknown(const quantity *q, double v)
{
    return q->plane >= SV_P_SIG_PHIA && v >= 1000;
}

static int is_background(const sv_maps_data *m, size_t p)
{
    return m->flags && (m->flags[p] & SV_FLAG_BACKGROUND);
}

/* The decimated plane of q as little-endian 32-bit floats, base64: exact
 * (a 16-bit coding between a plane's extremes loses the common values when
 * a few outliers, such as ks of a lobe no light sees, stretch the range);
 * NaN marks an unknown standard error. */
static cJSON *plane_json(const sv_maps_data *m, const quantity *q, int step, int vw, int vh)
{
    const size_t nv = (size_t)vw * vh;
    uint8_t *bytes = malloc(4 * nv);
    char *text;
    cJSON *o;
    if (!bytes)
        return NULL;
    for (int y = 0; y < vh; y++)
        for (int x = 0; x < vw; x++) {
            double v = value_of(m, q, (size_t)y * step * m->width + (size_t)x * step);
            float f = unknown(q, v) ? NAN : isfinite(v) ? (float)v : 0.0f;
            uint32_t u;
            size_t i = (size_t)y * vw + x;
            memcpy(&u, &f, 4);
            for (int k = 0; k < 4; k++)
                bytes[4 * i + k] = (uint8_t)(u >> (8 * k));
        }
    text = base64(bytes, 4 * nv);
    free(bytes);
    if (!text)
        return NULL;
    o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "encoding", "float32le-base64");
    cJSON_AddStringToObject(o, "data", text);
    free(text);
    return o;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Statistics of q over the pixels that are not background, and a histogram
 * between its 0.5th and 99.5th percentiles. */
static cJSON *stats_json(const sv_maps_data *m, const quantity *q, double *buf)
{
    const size_t np = (size_t)m->width * m->height;
    size_t n = 0;
    double sum = 0, lo, hi;
    int counts[HIST_BINS] = {0};
    cJSON *o = cJSON_CreateObject(), *h;
    for (size_t p = 0; p < np; p++) {
        double v = value_of(m, q, p);
        if (!is_background(m, p) && isfinite(v) && !unknown(q, v)) {
            buf[n++] = v;
            sum += v;
        }
    }
    cJSON_AddStringToObject(o, "name", q->name);
    cJSON_AddStringToObject(o, "unit", q->unit);
    cJSON_AddNumberToObject(o, "pixels", (double)n);
    if (!n)
        return o;
    qsort(buf, n, sizeof *buf, cmp_double);
#define PCT(f) buf[(size_t)((f) * (double)(n - 1) + 0.5)]
    cJSON_AddNumberToObject(o, "mean", sum / (double)n);
    cJSON_AddNumberToObject(o, "min", buf[0]);
    cJSON_AddNumberToObject(o, "p5", PCT(0.05));
    cJSON_AddNumberToObject(o, "median", PCT(0.5));
    cJSON_AddNumberToObject(o, "p95", PCT(0.95));
    cJSON_AddNumberToObject(o, "max", buf[n - 1]);
    lo = PCT(0.005);
    hi = PCT(0.995);
#undef PCT
    if (!(hi > lo))
        hi = lo + 1e-6 * fmax(1, fabs(lo));
    for (size_t i = 0; i < n; i++) {
        int b = (int)((buf[i] - lo) / (hi - lo) * HIST_BINS);
        if (b >= 0 && b <= HIST_BINS)
            counts[b == HIST_BINS ? HIST_BINS - 1 : b]++;
    }
    h = cJSON_AddObjectToObject(o, "histogram");
    cJSON_AddNumberToObject(h, "lo", lo);
    cJSON_AddNumberToObject(h, "hi", hi);
    cJSON_AddItemToObject(h, "counts", cJSON_CreateIntArray(counts, HIST_BINS));
    return o;
}

/* ---- chosen pixels ----------------------------------------------------------- */

typedef struct { double key; size_t p; } ranked;

static int cmp_ranked(const void *a, const void *b)
{
    return cmp_double(&((const ranked *)a)->key, &((const ranked *)b)->key);
}

/* By default a spread over the residual: the pixels at its 1st, 25th, 50th,
 * 75th, 95th percentiles and the worst, among those with signal. */
static int choose_pixels(const sv_report_opts *o, const sv_maps_data *m, size_t *chosen)
{
    static const double at[] = {0.01, 0.25, 0.5, 0.75, 0.95, 1.0};
    const size_t np = (size_t)m->width * m->height;
    ranked *r;
    size_t n = 0;
    int k = 0;
    if (o->npixels) {
        for (int i = 0; i < o->npixels; i++) {
            if (o->pixels[i][0] < 0 || o->pixels[i][0] >= m->width || o->pixels[i][1] < 0 ||
                o->pixels[i][1] >= m->height)
                return sv_error("--pixel %d,%d is outside the %dx%d maps", o->pixels[i][0], o->pixels[i][1],
                                m->width, m->height);
            chosen[i] = (size_t)o->pixels[i][1] * m->width + o->pixels[i][0];
        }
        return o->npixels;
    }
    if (!(r = malloc(sizeof *r * np)))
        return sv_error("out of memory");
    for (size_t p = 0; p < np; p++)
        if (!m->flags || !(m->flags[p] & (SV_FLAG_BACKGROUND | SV_FLAG_NO_SIGNAL))) {
            r[n].key = m->has_residual ? m->params[SV_P_RESID * np + p] : (double)p;
            r[n++].p = p;
        }
    qsort(r, n, sizeof *r, cmp_ranked);
    for (size_t i = 0; n && i < sizeof at / sizeof at[0]; i++) {
        size_t p = r[(size_t)(at[i] * (double)(n - 1) + 0.5)].p;
        if (!k || chosen[k - 1] != p)
            chosen[k++] = p;
    }
    free(r);
    return k;
}

/* The measured samples of the chosen pixels: the capture is streamed once,
 * band by band, and only their values are kept: samples[(i * K + k) * 3 + c],
 * NAN where masked. */
static int read_samples(const sv_report_opts *o, const sv_maps_data *m, const size_t *chosen, int nc,
                        sv_fit_config *cfg, float **out, int *at)
{
    sv_capture *cap = NULL;
    float *band = NULL, *s = NULL;
    uint8_t *mask = NULL;
    int rc = -1, K, nch, w;
    const int rows = 32;
    if (sv_fit_config_load_sets(o->capture, o->sets, o->nsets, cfg))
        return -1;
    if (!(cap = sv_capture_open(cfg)) || sv_capture_warps_from(cap, cfg, o->maps_dir, rows))
        goto done;
    K = cap->nimages;
    nch = cap->channels;
    w = cap->roi.width;
    at[0] = cap->roi.x;   /* where the maps lie in the images: near lights (pixel_json) */
    at[1] = cap->roi.y;
    at[2] = cap->width;
    at[3] = cap->height;
    if (w != m->width || cap->roi.height != m->height || nch != m->channels) {
        sv_error("the capture's region is %dx%d with %d channel(s), the maps %dx%d with %d", w,
                 cap->roi.height, nch, m->width, m->height, m->channels);
        goto done;
    }
    band = malloc(sizeof(float) * K * nch * rows * w);
    mask = malloc((size_t)K * rows * w);
    s = malloc(sizeof(float) * nc * K * 3);
    if (!band || !mask || !s) {
        sv_error("out of memory");
        goto done;
    }
    for (int y0 = 0; y0 < m->height; y0 += rows) {
        int nr = m->height - y0 < rows ? m->height - y0 : rows;
        size_t npix = (size_t)nr * w;
        if (sv_capture_read_band(cap, nr, band, mask))
            goto done;
        for (int i = 0; i < nc; i++) {
            long y = (long)(chosen[i] / m->width), x = (long)(chosen[i] % m->width);
            if (y < y0 || y >= y0 + nr)
                continue;
            size_t p = (size_t)(y - y0) * w + x;
            for (int k = 0; k < K; k++)
                for (int c = 0; c < 3; c++)
                    s[((size_t)i * K + k) * 3 + c] =
                        c >= nch || (mask[(size_t)k * npix + p] & (1u << c)) ? NAN
                                                                            : band[((size_t)k * nch + c) * npix + p];
        }
    }
    *out = s;
    s = NULL;
    rc = 0;
done:
    if (rc)
        sv_fit_config_free(cfg);
    sv_capture_close(cap);
    free(band);
    free(mask);
    free(s);
    return rc;
}

static cJSON *values_json(const double *v, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int c = 0; c < n; c++)
        cJSON_AddItemToArray(a, isfinite(v[c]) ? cJSON_CreateNumber(v[c]) : cJSON_CreateNull());
    return a;
}

/* The fitted signal of a pixel (frame f, roughnesses, kd, ks) under the
 * light from direction i, viewed along o (+z, or a near camera's view of
 * the pixel), per channel. */
static void signal_at(const sv_maps_data *m, sv_frame f, sv_vec3 i, sv_vec3 o, float ax, float ay, float pe,
                      const double *kd, const double *ks, double *v)
{
    sv_weights w = sv_shade(m->distribution, f, i, o, ax, ay, pe);
    for (int c = 0; c < m->channels; c++)
        v[c] = w.wd * kd[c] + w.ws * ks[c];
}

/* One chosen pixel: its parameters, and per ring the fitted signal over the
 * whole circle of light azimuths and the measured samples (with the fit at
 * each sample's own light: near lights as the pixel sees them, at: the
 * maps' place in the images and the images' size, read_samples). */
static cJSON *pixel_json(const sv_maps_data *m, size_t p, const sv_fit_config *cfg, const float *samples,
                         const int *at)
{
    const size_t np = (size_t)m->width * m->height;
    const float *P = m->params;
    float ax = P[SV_P_AX * np + p], ay = P[SV_P_AY * np + p], pe = P[SV_P_P * np + p];
    sv_frame f = sv_make_frame(P[SV_P_PHIA * np + p], P[SV_P_THN * np + p], P[SV_P_PHIN * np + p]);
    double kd[3], ks[3];
    cJSON *j = cJSON_CreateObject(), *rings;
    int nch = m->channels, first = 0;
    for (int c = 0; c < 3; c++) {
        kd[c] = P[(SV_P_KD + c) * np + p];
        ks[c] = P[(SV_P_KS + c) * np + p];
    }
    cJSON_AddNumberToObject(j, "x", (double)(p % m->width));
    cJSON_AddNumberToObject(j, "y", (double)(p / m->width));
    cJSON_AddNumberToObject(j, "flags", m->flags ? m->flags[p] : 0);
    if (m->has_residual)
        cJSON_AddNumberToObject(j, "residual", P[SV_P_RESID * np + p]);
    cJSON_AddItemToObject(j, "kd", values_json(kd, nch));
    cJSON_AddItemToObject(j, "ks", values_json(ks, nch));
    cJSON_AddNumberToObject(j, "alpha_x", ax);
    cJSON_AddNumberToObject(j, "alpha_y", ay);
    cJSON_AddNumberToObject(j, "p", pe);
    cJSON_AddNumberToObject(j, "phi_a_deg", P[SV_P_PHIA * np + p] * 180 / M_PI);
    cJSON_AddNumberToObject(j, "theta_n_deg", P[SV_P_THN * np + p] * 180 / M_PI);
    cJSON_AddNumberToObject(j, "phi_n_deg", P[SV_P_PHIN * np + p] * 180 / M_PI);
    double axis[2] = {0, 0};   /* near lights' axis (checked as the capture opened) */
    if (cfg && cfg->light_distance > 0)
        sv_near_centre(cfg->light_centre, at[2], at[3], axis);
    sv_vec3 o = sv_v3(0, 0, 1);   /* the pixel's view: a near camera's, curve and samples alike */
    if (cfg && cfg->camera_distance > 0) {
        double ov[3];
        sv_camera_view(cfg->camera_distance * at[2], at[2], at[3], at[0] + (int)(p % m->width),
                       at[1] + (int)(p / m->width), ov);
        o = sv_v3((float)ov[0], (float)ov[1], (float)ov[2]);
    }
    rings = cJSON_AddArrayToObject(j, "rings");
    for (int r = 0; cfg && r < cfg->nrings; r++) {
        const sv_ring *ring = &cfg->rings[r];
        cJSON *rj = cJSON_CreateObject(), *curve = cJSON_AddArrayToObject(rj, "curve");
        cJSON *meas = cJSON_AddArrayToObject(rj, "samples");
        cJSON_AddNumberToObject(rj, "theta_i_deg", ring->theta_i * 180 / M_PI);
        cJSON_AddBoolToObject(rj, "own_elevations", ring->elevated);
        for (int k = 0; k < CURVE_POINTS; k++) {
            double phi = 2 * M_PI * k / CURVE_POINTS, v[3];
            cJSON *pt = cJSON_CreateObject();
            signal_at(m, f, sv_dir((float)ring->theta_i, (float)phi), o, ax, ay, pe, kd, ks, v);
            cJSON_AddNumberToObject(pt, "phi_deg", phi * 180 / M_PI);
            cJSON_AddItemToObject(pt, "v", values_json(v, nch));
            cJSON_AddItemToArray(curve, pt);
        }
        for (int k = 0; samples && k < ring->n; k++) {
            double v[3], fit[3], phi = fmod(sv_ring_azimuth(ring, k), 2 * M_PI);
            double theta = sv_ring_elevation(ring, k);
            cJSON *pt = cJSON_CreateObject();
            for (int c = 0; c < nch; c++)
                v[c] = samples[((size_t)first + k) * 3 + c];
            /* the model at the sample's own light: off the curve where the
             * ring gives each light's elevation */
            sv_vec3 i = sv_dir((float)theta, (float)phi);
            if (cfg->light_distance > 0) {
                double l[3], d[3];
                sv_ring_light(ring, k, l);
                sv_near_light(l, cfg->light_distance * at[2], axis, at[0] + (int)(p % m->width),
                              at[1] + (int)(p / m->width), d);
                i = sv_v3((float)d[0], (float)d[1], (float)d[2]);
            }
            signal_at(m, f, i, o, ax, ay, pe, kd, ks, fit);
            cJSON_AddNumberToObject(pt, "phi_deg", (phi < 0 ? phi + 2 * M_PI : phi) * 180 / M_PI);
            if (ring->elevated)
                cJSON_AddNumberToObject(pt, "theta_i_deg", theta * 180 / M_PI);
            cJSON_AddItemToObject(pt, "v", values_json(v, nch));
            cJSON_AddItemToObject(pt, "fit", values_json(fit, nch));
            if (!cfg->inputs[first + k])   /* a missing shot: no sample, not a masked one */
                cJSON_AddTrueToObject(pt, "missing");
            cJSON_AddItemToArray(meas, pt);
        }
        first += ring->n;
        cJSON_AddItemToArray(rings, rj);
    }
    return j;
}

/* ---- the document and the templates -------------------------------------------- */

static const quantity quantities[] = {
    {"kd_r", "image units", SV_P_KD, DER_NONE},     {"kd_g", "image units", SV_P_KD + 1, DER_NONE},
    {"kd_b", "image units", SV_P_KD + 2, DER_NONE}, {"ks_r", "image units", SV_P_KS, DER_NONE},
    {"ks_g", "image units", SV_P_KS + 1, DER_NONE}, {"ks_b", "image units", SV_P_KS + 2, DER_NONE},
    {"alpha_x", "1", SV_P_AX, DER_NONE},            {"alpha_y", "1", SV_P_AY, DER_NONE},
    {"p", "1", SV_P_P, DER_NONE},                   {"phi_a", "radians", SV_P_PHIA, DER_NONE},
    {"theta_n", "radians", SV_P_THN, DER_NONE},     {"phi_n", "radians", SV_P_PHIN, DER_NONE},
    {"residual", "1", SV_P_RESID, DER_NONE},        {"sigma_phi_a", "radians", SV_P_SIG_PHIA, DER_NONE},
    {"sigma_alpha_x", "1", SV_P_SIG_AX, DER_NONE},  {"sigma_alpha_y", "1", SV_P_SIG_AY, DER_NONE},
    {"sigma_normal", "radians", SV_P_SIG_N, DER_NONE}, {"sigma_relight", "1", SV_P_SIG_RELIGHT, DER_NONE},
    {"flags", "bits", -1, DER_FLAGS},
};

static const quantity stat_quantities[] = {
    {"kd (R or Y)", "image units", SV_P_KD, DER_NONE}, {"kd G", "image units", SV_P_KD + 1, DER_NONE},
    {"kd B", "image units", SV_P_KD + 2, DER_NONE},    {"ks (R or Y)", "image units", SV_P_KS, DER_NONE},
    {"ks G", "image units", SV_P_KS + 1, DER_NONE},    {"ks B", "image units", SV_P_KS + 2, DER_NONE},
    {"alpha_x", "1", SV_P_AX, DER_NONE},               {"alpha_y", "1", SV_P_AY, DER_NONE},
    {"p", "1", SV_P_P, DER_NONE},                      {"phi_a", "degrees", -1, DER_PHIA_DEG},
    {"theta_n", "degrees", -1, DER_THN_DEG},           {"anisotropy", "1", -1, DER_ANISO},
    {"specularity", "1", -1, DER_SPEC},                {"residual", "1", SV_P_RESID, DER_NONE},
    {"sigma_phi_a", "radians", SV_P_SIG_PHIA, DER_NONE}, {"sigma_alpha_x", "1", SV_P_SIG_AX, DER_NONE},
    {"sigma_alpha_y", "1", SV_P_SIG_AY, DER_NONE},     {"sigma_normal", "radians", SV_P_SIG_N, DER_NONE},
    {"sigma_relight", "1", SV_P_SIG_RELIGHT, DER_NONE},
};

/* Whether quantity q is there to show: colour channels of a gray capture,
 * p without exppow, fit-only maps without a fit are left out. */
static int present(const sv_maps_data *m, const quantity *q)
{
    int pl = q->plane;
    if ((pl == SV_P_KD + 1 || pl == SV_P_KD + 2 || pl == SV_P_KS + 1 || pl == SV_P_KS + 2) && m->channels == 1)
        return 0;
    if (pl == SV_P_P)
        return m->distribution == SV_DIST_EXPPOW;
    if (pl == SV_P_RESID)
        return m->has_residual;
    if (pl >= SV_P_SIG_PHIA)
        return m->has_sigma;
    if (q->derived == DER_FLAGS)
        return m->flags != NULL;
    return 1;
}

static cJSON *document(const sv_report_opts *o, const sv_maps_data *m, const cJSON *manifest,
                       const size_t *chosen, int nc, const sv_fit_config *cfg, const float *samples,
                       const int *at)
{
    static const char *dist_names[] = {"ggx", "beckmann", "exppow"};
    const size_t np = (size_t)m->width * m->height;
    int longer = m->width > m->height ? m->width : m->height;
    int step = (longer + o->max_side - 1) / o->max_side, vw, vh;
    cJSON *doc = cJSON_CreateObject(), *planes, *stats, *pix, *flags, *ff;
    double *buf = malloc(sizeof(double) * np);
    if (!buf) {
        cJSON_Delete(doc);
        return NULL;
    }
    step = step < 1 ? 1 : step;
    vw = (m->width + step - 1) / step;
    vh = (m->height + step - 1) / step;
    cJSON_AddStringToObject(doc, "generator", "svbrdf " PACKAGE_VERSION);
    cJSON_AddStringToObject(doc, "maps", o->maps_dir);
    cJSON_AddStringToObject(doc, "stage", cJSON_GetStringValue(cJSON_GetObjectItem(manifest, "stage")));
    cJSON_AddStringToObject(doc, "distribution", dist_names[m->distribution]);
    cJSON_AddNumberToObject(doc, "width", m->width);
    cJSON_AddNumberToObject(doc, "height", m->height);
    cJSON_AddNumberToObject(doc, "channels", m->channels);
    cJSON_AddItemToObject(doc, "irradiance", cJSON_CreateDoubleArray(m->irradiance, 3));
    cJSON_AddNumberToObject(doc, "step", step);
    cJSON_AddNumberToObject(doc, "view_width", vw);
    cJSON_AddNumberToObject(doc, "view_height", vh);
    planes = cJSON_AddObjectToObject(doc, "planes");
    for (size_t i = 0; i < sizeof quantities / sizeof quantities[0]; i++) {
        const quantity *q = &quantities[i];
        /* the viewer's parameters are always there; the rest when present */
        if ((q->plane >= 0 && q->plane < SV_P_RESID) || present(m, q)) {
            cJSON *pj = plane_json(m, q, step, vw, vh);
            if (!pj)
                goto oom;
            cJSON_AddItemToObject(planes, q->name, pj);
        }
    }
    stats = cJSON_AddArrayToObject(doc, "stats");
    for (size_t i = 0; i < sizeof stat_quantities / sizeof stat_quantities[0]; i++)
        if (present(m, &stat_quantities[i]))
            cJSON_AddItemToArray(stats, stats_json(m, &stat_quantities[i], buf));
    flags = cJSON_AddArrayToObject(doc, "flags");
    cJSON_ArrayForEach(ff, cJSON_GetObjectItem(manifest, "flags")) {
        int bit = (int)cJSON_GetNumberValue(cJSON_GetObjectItem(ff, "bit"));
        size_t n = 0;
        cJSON *fj = cJSON_CreateObject();
        for (size_t p = 0; m->flags && p < np; p++)
            n += (m->flags[p] & (uint32_t)bit) != 0;
        cJSON_AddStringToObject(fj, "name", ff->string);
        cJSON_AddNumberToObject(fj, "bit", bit);
        cJSON_AddStringToObject(fj, "meaning", cJSON_GetStringValue(cJSON_GetObjectItem(ff, "meaning")));
        cJSON_AddNumberToObject(fj, "fraction", (double)n / (double)np);
        cJSON_AddItemToArray(flags, fj);
    }
    pix = cJSON_AddArrayToObject(doc, "pixels");
    for (int i = 0; i < nc; i++)
        cJSON_AddItemToArray(pix, pixel_json(m, chosen[i], cfg,
                                             samples ? samples + (size_t)i * cfg->ninputs * 3 : NULL, at));
    cJSON_AddBoolToObject(doc, "has_samples", samples != NULL);
    free(buf);
    return doc;
oom:
    free(buf);
    cJSON_Delete(doc);
    return NULL;
}

/* html/ beside kernels/ (in the source tree and when installed). */
static const char *html_dir(char *buf, size_t n)
{
    const char *env = getenv("SVBRDF_HTML_DIR");
    if (env && env[0])
        return env;
    snprintf(buf, n, "%s/../html", sv_kernel_dir());
    return buf;
}

static const char marker[] = "/*@SVBRDF_DATA@*/null";

/* The template `name` with the data in place of its marker, written to
 * out_dir/name. */
static int fill_template(const char *name, const char *data, const char *out_dir)
{
    char dir[PATH_MAX], path[PATH_MAX + 64], *tpl, *at, *out;
    size_t tl, dl = strlen(data), ml = strlen(marker);
    int rc;
    snprintf(path, sizeof path, "%s/%s", html_dir(dir, sizeof dir), name);
    if (!(tpl = sv_read_file(path, &tl)))
        return sv_error_prefix("template: ");
    if (!(at = strstr(tpl, marker))) {
        free(tpl);
        return sv_error("template '%s' has no data marker %s", path, marker);
    }
    if (!(out = malloc(tl - ml + dl + 1))) {
        free(tpl);
        return sv_error("out of memory");
    }
    memcpy(out, tpl, (size_t)(at - tpl));
    memcpy(out + (at - tpl), data, dl);
    strcpy(out + (at - tpl) + dl, at + ml);
    rc = sv_write_file_atomic(sv_join(path, sizeof path, out_dir, name), out);
    free(out);
    free(tpl);
    return rc;
}

/* JSON inside <script>: "</" must not appear in it. */
static char *script_safe(const char *json)
{
    size_t n = strlen(json), extra = 0;
    char *out, *o;
    for (const char *s = json; (s = strstr(s, "</")); s++)
        extra++;
    if (!(o = out = malloc(n + extra + 1)))
        return NULL;
    for (const char *s = json; *s; s++) {
        *o++ = *s;
        if (s[0] == '<' && s[1] == '/')
            *o++ = '\\';
    }
    *o = '\0';
    return out;
}

int sv_run_report(const sv_report_opts *o)
{
    sv_maps_data m;
    sv_fit_config cfg;
    char path[PATH_MAX], *text = NULL, *json = NULL, *safe = NULL;
    cJSON *manifest = NULL, *doc = NULL;
    size_t chosen[SV_REPORT_MAX_PIXELS];
    float *samples = NULL;
    int nc, rc = -1, have_cfg = 0, at[4] = {0, 0, 0, 0};
    const char *out_dir = o->out_dir ? o->out_dir : o->maps_dir;
    if (o->max_side < 16)
        return sv_error("--max-side must be at least 16");
    if (sv_maps_load(o->maps_dir, &m))
        return -1;
    if (!(text = sv_read_file(sv_join(path, sizeof path, o->maps_dir, "maps.json"), NULL)) ||
        !(manifest = cJSON_Parse(text))) {
        if (text)
            sv_error("'%s': not JSON", path);
        goto done;
    }
    if ((nc = choose_pixels(o, &m, chosen)) < 0)
        goto done;
    if (o->capture) {
        if (read_samples(o, &m, chosen, nc, &cfg, &samples, at)) {
            sv_error_prefix("--capture '%s': ", o->capture);
            goto done;
        }
        have_cfg = 1;
    }
    if (sv_make_output_dir(out_dir))
        goto done;
    if (!(doc = document(o, &m, manifest, chosen, nc, have_cfg ? &cfg : NULL, samples, at)) ||
        !(json = cJSON_PrintUnformatted(doc)) || !(safe = script_safe(json))) {
        sv_error("out of memory for the report's data");
        goto done;
    }
    if (fill_template("report.html", safe, out_dir) || fill_template("viewer.html", safe, out_dir))
        goto done;
    char shown[PATH_MAX];   /* as fit's "maps written to" names the folder */
    sv_shown_path(shown, sizeof shown, out_dir);
    sv_info("report: %s/report.html and %s/viewer.html (%dx%d maps, %d chosen pixel(s)%s)\n", shown, shown,
            m.width, m.height, nc, samples ? " with their samples" : ", no capture: fitted curves only");
    rc = 0;
done:
    if (have_cfg)
        sv_fit_config_free(&cfg);
    free(samples);
    free(safe);
    free(json);
    free(text);
    cJSON_Delete(doc);
    cJSON_Delete(manifest);
    sv_maps_data_free(&m);
    return rc;
}
