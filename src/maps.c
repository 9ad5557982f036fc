/* maps.c: per-parameter map files and the maps.json manifest. */
#include "maps.h"
#include "config.h"
#include "exrio.h"
#include "fitsummary.h"
#include "fsutil.h"
#include "msg.h"
#include "pngio.h"
#include "../kernels/flags.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { M_KD, M_KS, M_AX, M_AY, M_P, M_PHIA, M_NORMAL, M_ANISO, M_SPEC, M_RESID, M_FLAGS,
       M_DIRECTION, M_SIG_PHIA, M_SIG_AX, M_SIG_AY, M_SIG_KS, M_SIG_N, M_SIG_P,
       M_SIG_RELIGHT, M_SIG_KD, M_COUNT };

typedef struct {
    const char *name, *quantity, *units;
    int rgb;            /* 1: one channel per capture channel (kd, ks); 3: a vector */
    double lo, hi;      /* PNG scale: value = lo + (hi - lo) * code / 65535 */
    int has_exr, png_kind;  /* png_kind: 0 none, 1 scaled 16-bit, 2 raw 16-bit, 3 8-bit RGB picture */
} map_def;

static const map_def defs[M_COUNT] = {
    [M_KD] = {"kd", "diffuse albedo kd (light irradiance folded in unless calibrated)", "reflectance", 1, 0, 1, 1, 1},
    [M_KS] = {"ks", "specular reflectance ks (Fresnel and irradiance folded in)", "reflectance", 1, 0, 1, 1, 1},
    [M_AX] = {"alpha_x", "roughness along the anisotropy axis phi_a (alpha_x >= alpha_y)", "1", 0, 0, 1, 1, 1},
    [M_AY] = {"alpha_y", "roughness across the anisotropy axis", "1", 0, 0, 1, 1, 1},
    [M_P] = {"p", "exppow shape exponent p, D ~ exp(-x^p)", "1", 0, 0, 3, 1, 1},
    [M_PHIA] = {"phi_a", "anisotropy axis azimuth: the direction the highlight stretches, counter-clockwise from +x", "radians", 0, 0, M_PI, 1, 1},
    [M_NORMAL] = {"normal", "shading normal (x, y, z) in the material frame, +y up", "unit vector", 3, -1, 1, 1, 1},
    [M_ANISO] = {"anisotropy", "alpha_x / alpha_y", "1", 0, 1, 10, 1, 1},
    [M_SPEC] = {"specularity", "(alpha_x + alpha_y) / 2", "1", 0, 0, 1, 1, 1},
    [M_RESID] = {"residual", "RMS of the model's residual over the valid samples, relative to the mean signal", "1", 0, 0, 1, 1, 1},
    [M_FLAGS] = {"flags", "flag word, bits listed under \"flags\"", "bits", 0, 0, 65535, 1, 2},
    [M_DIRECTION] = {"direction", "picture of phi_a: hue = 2 phi_a, brightness = min(1, (anisotropy - 1) / 3)", "picture", 3, 0, 255, 0, 3},
    [M_SIG_PHIA] = {"sigma_phi_a", "standard error of phi_a", "radians", 0, 0, M_PI / 2, 1, 1},
    [M_SIG_AX] = {"sigma_alpha_x", "standard error of alpha_x", "1", 0, 0, 1, 1, 1},
    [M_SIG_AY] = {"sigma_alpha_y", "standard error of alpha_y", "1", 0, 0, 1, 1, 1},
    [M_SIG_KS] = {"sigma_ks", "standard error of ks", "reflectance", 1, 0, 1, 1, 1},
    [M_SIG_N] = {"sigma_normal", "standard error of the normal's direction", "radians", 0, 0, M_PI / 2, 1, 1},
    [M_SIG_P] = {"sigma_p", "standard error of p (exppow)", "1", 0, 0, 3, 1, 1},
    [M_SIG_KD] = {"sigma_kd", "standard error of kd", "reflectance", 1, 0, 1, 1, 1},
    [M_SIG_RELIGHT] = {"sigma_relight", "standard error of the pixel's rendering under 48 other lights (polar angles 15, 30, 60, 75 degrees, 12 azimuths each, view +z), RMS over the lights and channels, relative to the rendering's mean", "1", 0, 0, 1, 1, 1},
};

typedef struct {
    int def, nch, enabled;
    sv_exr_writer *exr;
    sv_png_writer *png;
    char exr_file[64], png_file[64];
    long clipped;
} map_out;

struct sv_maps {
    sv_maps_spec spec;
    char *folder, *source, *stage, *units, *alignment;
    map_out out[M_COUNT];
    float *frow;
    uint16_t *irow;
    int rows_done;
    /* a fit's maps (flags given): what the manifest's "summary" says,
     * counted as the bands are written, as for the fit's closing lines */
    sv_fit_tally tally;
};

static void map_value(int id, const float *params, const uint32_t *flags, size_t npix, size_t p,
                      int c, float *out)
{
#define P(j) params[(size_t)(j) * npix + p]
    switch (id) {
    case M_KD: *out = P(SV_P_KD + c); break;
    case M_KS: *out = P(SV_P_KS + c); break;
    case M_AX: *out = P(SV_P_AX); break;
    case M_AY: *out = P(SV_P_AY); break;
    case M_P: *out = P(SV_P_P); break;
    case M_PHIA: *out = P(SV_P_PHIA); break;
    case M_NORMAL: {
        float th = P(SV_P_THN), ph = P(SV_P_PHIN);
        *out = c == 0 ? sinf(th) * cosf(ph) : c == 1 ? sinf(th) * sinf(ph) : cosf(th);
        break;
    }
    case M_ANISO: *out = P(SV_P_AY) > 0 ? P(SV_P_AX) / P(SV_P_AY) : 1.0f; break;
    case M_SPEC: *out = 0.5f * (P(SV_P_AX) + P(SV_P_AY)); break;
    case M_RESID: *out = P(SV_P_RESID); break;
    case M_FLAGS: *out = flags ? (float)flags[p] : 0.0f; break;
    case M_SIG_PHIA: *out = P(SV_P_SIG_PHIA); break;
    case M_SIG_AX: *out = P(SV_P_SIG_AX); break;
    case M_SIG_AY: *out = P(SV_P_SIG_AY); break;
    case M_SIG_KS: *out = P(SV_P_SIG_KS + c); break;
    case M_SIG_N: *out = P(SV_P_SIG_N); break;
    case M_SIG_P: *out = P(SV_P_SIG_P); break;
    case M_SIG_RELIGHT: *out = P(SV_P_SIG_RELIGHT); break;
    case M_SIG_KD: *out = P(SV_P_SIG_KD + c); break;
    default: *out = 0.0f;
    }
#undef P
}

/* The direction picture: HSV with hue from 2 phi_a (phi_a and phi_a + pi are one axis). */
static void direction_rgb(const float *params, size_t npix, size_t p, uint16_t rgb[3])
{
    float h = params[SV_P_PHIA * npix + p] / (float)M_PI;
    float ax = params[SV_P_AX * npix + p], ay = params[SV_P_AY * npix + p];
    float v = ay > 0 ? (ax / ay - 1.0f) / 3.0f : 0.0f;
    float f, q, t, r, g, b;
    int i;
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    h = (h - floorf(h)) * 6.0f;
    i = (int)h % 6;
    f = h - floorf(h);
    q = v * (1 - f);
    t = v * f;
    switch (i) {
    case 0: r = v; g = t; b = 0; break;
    case 1: r = q; g = v; b = 0; break;
    case 2: r = 0; g = v; b = t; break;
    case 3: r = 0; g = q; b = v; break;
    case 4: r = t; g = 0; b = v; break;
    default: r = v; g = 0; b = q; break;
    }
    rgb[0] = (uint16_t)lrintf(r * 255);
    rgb[1] = (uint16_t)lrintf(g * 255);
    rgb[2] = (uint16_t)lrintf(b * 255);
}

static const char *const rgb_names[] = {"R", "G", "B"};
static const char *const y_name[] = {"Y"};

sv_maps *sv_maps_create(const sv_maps_spec *spec)
{
    sv_maps *m = calloc(1, sizeof *m);
    char path[PATH_MAX];
    size_t w = (size_t)spec->width;
    if (!m) {
        sv_error("out of memory");
        return NULL;
    }
    m->spec = *spec;
    m->folder = strdup(spec->folder);
    m->source = strdup(spec->source ? spec->source : "");
    m->stage = strdup(spec->stage);
    m->units = strdup(spec->units ? spec->units : "image");
    m->alignment = spec->alignment ? strdup(spec->alignment) : NULL;
    m->frow = malloc(sizeof(float) * w * 3);
    m->irow = malloc(sizeof(uint16_t) * w * 3);
    if (!m->folder || !m->source || !m->stage || !m->units || !m->frow || !m->irow) {
        sv_error("out of memory");
        goto fail;
    }
    for (int id = 0; id < M_COUNT; id++) {
        map_out *o = &m->out[id];
        const map_def *d = &defs[id];
        o->def = id;
        o->nch = d->rgb == 1 ? spec->channels : d->rgb == 3 ? 3 : 1;
        o->enabled = 1;
        if (id == M_P && spec->distribution != SV_DIST_EXPPOW)
            o->enabled = 0;
        if ((id == M_RESID || id == M_FLAGS) && !spec->fit_outputs)
            o->enabled = 0;
        if (id >= M_SIG_PHIA && !spec->uncertainty)
            o->enabled = 0;
        if (id == M_SIG_P && spec->distribution != SV_DIST_EXPPOW)
            o->enabled = 0;
        if (!o->enabled)
            continue;
        if (d->has_exr && (spec->formats & SV_FORMAT_EXR)) {
            snprintf(o->exr_file, sizeof o->exr_file, "%s.exr", d->name);
            o->exr = sv_exr_create(sv_join(path, sizeof path, spec->folder, o->exr_file),
                                   spec->width, spec->height, o->nch,
                                   o->nch == 1 ? y_name : rgb_names, id == M_FLAGS);
            if (!o->exr)
                goto fail;
        }
        if (d->png_kind && ((spec->formats & SV_FORMAT_PNG) || d->png_kind == 3)) {
            snprintf(o->png_file, sizeof o->png_file, "%s.png", d->name);
            o->png = sv_png_create(sv_join(path, sizeof path, spec->folder, o->png_file),
                                   spec->width, spec->height, o->nch, d->png_kind == 3 ? 8 : 16);
            if (!o->png)
                goto fail;
        }
    }
    return m;
fail:
    sv_maps_abort(m);
    return NULL;
}

int sv_maps_write_band(sv_maps *m, int rows, const float *params, const uint32_t *flags)
{
    const int w = m->spec.width;
    const size_t npix = (size_t)rows * (size_t)w;
    if (flags)
        sv_fit_tally_band(&m->tally, params, flags, npix);
    for (int id = 0; id < M_COUNT; id++) {
        map_out *o = &m->out[id];
        const map_def *d = &defs[id];
        if (!o->enabled)
            continue;
        for (int y = 0; y < rows; y++) {
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                if (id == M_DIRECTION) {
                    direction_rgb(params, npix, p, &m->irow[(size_t)x * 3]);
                    continue;
                }
                for (int c = 0; c < o->nch; c++) {
                    float v;
                    size_t i = (size_t)x * o->nch + c;
                    map_value(id, params, flags, npix, p, c, &v);
                    if (!isfinite(v))
                        v = 0.0f;   /* never write NaN or inf; the flags say why */
                    if (id == M_FLAGS) {
                        uint32_t u = flags ? flags[p] : 0;
                        memcpy(&m->frow[i], &u, sizeof u);
                        m->irow[i] = (uint16_t)(u & 0xffff);
                        continue;
                    }
                    m->frow[i] = v;
                    {
                        double t = (v - d->lo) / (d->hi - d->lo);
                        if (t < 0 || t > 1) {
                            o->clipped++;
                            t = t < 0 ? 0 : 1;
                        }
                        m->irow[i] = (uint16_t)lrint(t * 65535.0);
                    }
                }
            }
            if (o->exr && sv_exr_write_row(o->exr, m->frow))
                return -1;
            if (o->png && sv_png_write_row(o->png, m->irow))
                return -1;
        }
    }
    m->rows_done += rows;
    return 0;
}

static int has_missing(const sv_maps_spec *spec)
{
    for (int k = 0; k < spec->ninputs; k++)
        if (!spec->inputs[k])
            return 1;
    return 0;
}

static cJSON *manifest(const sv_maps *m)
{
    static const struct { unsigned bit; const char *name, *meaning; } fl[] = {
        {SV_FLAG_MASKED, "masked", "some samples were masked (saturated, below the black level, transparent) and left out; a missing shot's (\"missing\") are left out everywhere and do not set it"},
        {SV_FLAG_ISOTROPIC, "isotropic", "alpha_x / alpha_y < 1.05, or the capture cannot tell the lobe from a round one (sigma_phi_a > 0.25 rad, or log(alpha_x / alpha_y) within 2 standard errors of 0 and sigma_phi_a > 0.005 rad): phi_a is not to be trusted"},
        {SV_FLAG_NO_SIGNAL, "no_signal", "almost no light reflected: values are not meaningful"},
        {SV_FLAG_AT_BOUND, "at_bound", "a parameter sits at a bound of its range"},
        {SV_FLAG_NOT_CONVERGED, "not_converged", "the iterative fit stopped before converging"},
        {SV_FLAG_ILL_DETERMINED, "ill_determined", "the capture does not determine every parameter: sigma_alpha / alpha > 0.1, or no channel's ks known within a factor e, after a fit (one ring: ks, alpha_x, alpha_y lie on a one-parameter family); every one-ring pixel in estimate-only maps"},
        {SV_FLAG_ESTIMATE_ONLY, "estimate_only", "values are Fourier estimates, not a full fit"},
        {SV_FLAG_TOO_FEW_SAMPLES, "too_few_samples", "fewer valid samples than unknowns"},
        {SV_FLAG_BACKGROUND, "background", "outside the mask image: not fitted, every value 0"},
        {SV_FLAG_RELIGHT_UNCERTAIN, "relight_uncertain", "sigma_relight > 0.1: under lights the capture did not have, the maps may render this pixel more than 10% wrong (one ring: most sharp lobes)"},
        {SV_FLAG_OUTLIERS, "outliers", "fit.outliers: some photographs' samples of the pixel lay many times its noise off its fit (a shadow, dust, a stray reflection), were left out, and the pixel was fitted again without them"},
    };
    cJSON *root = cJSON_CreateObject(), *model, *maps, *flags, *roi;
    cJSON_AddStringToObject(root, "format", "svbrdf-maps");
    cJSON_AddNumberToObject(root, "version", 1);
    cJSON_AddStringToObject(root, "stage", m->stage);
    cJSON_AddNumberToObject(root, "width", m->spec.width);
    cJSON_AddNumberToObject(root, "height", m->spec.height);
    cJSON_AddStringToObject(root, "source", m->source);
    /* the defaults of keys the source leaves out are this version's */
    cJSON_AddStringToObject(root, "software", "svbrdf " PACKAGE_VERSION);
    if (m->spec.noverrides > 0) {   /* the source as read: its file and these */
        cJSON *ov = cJSON_AddArrayToObject(root, "overrides");
        for (int i = 0; i < m->spec.noverrides; i++)
            cJSON_AddItemToArray(ov, cJSON_CreateString(m->spec.overrides[i]));
    }
    roi = cJSON_AddObjectToObject(root, "origin");
    cJSON_AddNumberToObject(roi, "x", m->spec.roi_x);
    cJSON_AddNumberToObject(roi, "y", m->spec.roi_y);
    model = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(model, "distribution", sv_distribution_names[m->spec.distribution]);
    cJSON_AddStringToObject(model, "brdf", "f(i,o) = kd/pi + ks D(h) G(i,o) / (4 (n.i)(n.o)), F = 1");
    cJSON_AddStringToObject(model, "masking", "height-correlated Smith, G = 1 / (1 + Lambda(i) + Lambda(o))");
    cJSON_AddStringToObject(model, "frame", "+x = increasing column, +y = decreasing row (up on screen), +z = towards the camera; azimuths counter-clockwise from +x; row 0 at the top");
    cJSON_AddStringToObject(model, "tangent", "t0 = (cos phi_a, sin phi_a, 0), t = normalize(t0 - (t0.n) n), b = n x t; alpha_x along t");
    cJSON_AddStringToObject(model, "units", !strcmp(m->units, "image")
        ? "image: kd and ks are in linearised pixel values / largest code (after black level), light irradiance folded in"
        : "absolute: kd is the diffuse albedo and ks the specular scale, the light's irradiance divided out");
    if (strcmp(m->units, "image")) {
        cJSON *e = cJSON_AddArrayToObject(model, "irradiance");
        for (int c = 0; c < 3; c++)
            cJSON_AddItemToArray(e, cJSON_CreateNumber(m->spec.irradiance[c]));
    }
    if (m->spec.nlight > 0)
        cJSON_AddItemToObject(model, "light_scale", cJSON_CreateDoubleArray(m->spec.light_scale, m->spec.nlight));
    cJSON_AddStringToObject(model, "reference", "docs/model.md");
    if (m->spec.rule_alpha > 0) {   /* what fixed the roughness one elevation leaves free */
        cJSON *rule = cJSON_AddObjectToObject(root, "one_ring_rule");
        cJSON_AddNumberToObject(rule, "alpha", m->spec.rule_alpha);
        cJSON_AddNumberToObject(rule, "weight", m->spec.rule_weight);
        cJSON_AddStringToObject(rule, "recentre", sv_recentre_names[m->spec.rule_recentre]);
        if (m->spec.rule_from > 0)
            cJSON_AddNumberToObject(rule, "recentred_from", m->spec.rule_from);
        else
            cJSON_AddNullToObject(rule, "recentred_from");
    }
    if (has_missing(&m->spec)) {   /* the shots whose samples are left out at every pixel */
        cJSON *miss = cJSON_AddArrayToObject(root, "missing");
        for (int k = 0; k < m->spec.ninputs; k++)
            if (!m->spec.inputs[k])
                cJSON_AddItemToArray(miss, cJSON_CreateNumber(k));
    }
    if (m->alignment)   /* per image: the warp, its correlation, whether it converged */
        cJSON_AddStringToObject(root, "alignment", m->alignment);
    flags = cJSON_AddObjectToObject(root, "flags");
    for (size_t i = 0; i < sizeof fl / sizeof fl[0]; i++) {
        cJSON *f = cJSON_AddObjectToObject(flags, fl[i].name);
        cJSON_AddNumberToObject(f, "bit", (double)fl[i].bit);
        cJSON_AddStringToObject(f, "meaning", fl[i].meaning);
    }
    if (m->tally.pixels > 0) {   /* a fit: its pixels, their median residual, the pixels each flag marks */
        cJSON *sum = cJSON_AddObjectToObject(root, "summary"), *by;
        char digits[32];   /* a figure to the 3 digits the closing lines print */
        cJSON_AddNumberToObject(sum, "pixels", (double)m->tally.pixels);
        /* to the 3 digits the fit's summary line gives: the histogram's
         * bins are 2.3% wide */
        snprintf(digits, sizeof digits, "%.3g", sv_res_median(m->tally.hist, (long)m->tally.pixels));
        cJSON_AddNumberToObject(sum, "median_residual", strtod(digits, NULL));
        by = cJSON_AddObjectToObject(sum, "flagged");
        for (size_t i = 0; i < sizeof fl / sizeof fl[0]; i++) {
            int b = 0;
            while (b < SV_FLAG_COUNT - 1 && (1u << b) != fl[i].bit)
                b++;
            cJSON_AddNumberToObject(by, fl[i].name, (double)m->tally.nflag[b]);
        }
        /* the pixels whose roughness the capture determines, and where it
         * lies: the centre the one-ring rule's hint names (fitsummary.h) */
        cJSON *det = cJSON_AddObjectToObject(sum, "determined");
        cJSON_AddNumberToObject(det, "pixels", (double)m->tally.determined);
        if (m->tally.determined > 0) {
            snprintf(digits, sizeof digits, "%.3g", sv_fit_tally_centre(&m->tally));
            cJSON_AddNumberToObject(det, "mean_roughness", strtod(digits, NULL));
        } else {
            cJSON_AddNullToObject(det, "mean_roughness");
        }
    }
    maps = cJSON_AddArrayToObject(root, "maps");
    for (int id = 0; id < M_COUNT; id++) {
        const map_out *o = &m->out[id];
        const map_def *d = &defs[id];
        cJSON *e, *files, *f, *ch;
        if (!o->enabled)
            continue;
        e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "name", d->name);
        cJSON_AddStringToObject(e, "quantity", d->quantity);
        cJSON_AddStringToObject(e, "units", d->units);
        cJSON_AddNumberToObject(e, "components", o->nch);
        files = cJSON_AddArrayToObject(e, "files");
        /* by the file names: the writers are closed (NULL) by the time
         * the manifest is written */
        if (o->exr_file[0]) {
            f = cJSON_CreateObject();
            cJSON_AddStringToObject(f, "file", o->exr_file);
            cJSON_AddStringToObject(f, "encoding", id == M_FLAGS ? "exr-uint32" : "exr-float32");
            ch = cJSON_AddArrayToObject(f, "channels");
            for (int c = 0; c < o->nch; c++)
                cJSON_AddItemToArray(ch, cJSON_CreateString(o->nch == 1 ? "Y" : rgb_names[c]));
            if (id == M_NORMAL)
                cJSON_AddStringToObject(f, "note", "R, G, B hold x, y, z");
            cJSON_AddItemToArray(files, f);
        }
        if (o->png_file[0]) {
            f = cJSON_CreateObject();
            cJSON_AddStringToObject(f, "file", o->png_file);
            if (d->png_kind == 3) {
                cJSON_AddStringToObject(f, "encoding", "png8-picture");
            } else if (d->png_kind == 2) {
                cJSON_AddStringToObject(f, "encoding", "png16-raw");
                cJSON_AddStringToObject(f, "decode", "value = code (low 16 bits of the flag word)");
            } else {
                cJSON_AddStringToObject(f, "encoding", "png16-linear");
                cJSON_AddStringToObject(f, "decode", "value = lo + (hi - lo) * code / 65535");
                cJSON_AddNumberToObject(f, "lo", d->lo);
                cJSON_AddNumberToObject(f, "hi", d->hi);
                cJSON_AddNumberToObject(f, "clipped_values", (double)o->clipped);
            }
            cJSON_AddNumberToObject(f, "channels", o->nch);
            cJSON_AddItemToArray(files, f);
        }
        cJSON_AddItemToArray(maps, e);
    }
    return root;
}

int sv_maps_finish(sv_maps *m)
{
    char path[PATH_MAX];
    int rc = 0;
    cJSON *root;
    char *text;
    if (m->rows_done != m->spec.height) {
        sv_error("maps: %d of %d rows written", m->rows_done, m->spec.height);
        sv_maps_abort(m);
        return -1;
    }
    for (int id = 0; id < M_COUNT && rc == 0; id++) {
        map_out *o = &m->out[id];
        if (o->exr) {
            rc = sv_exr_finish(o->exr);
            o->exr = NULL;
        }
        if (o->png && rc == 0) {
            rc = sv_png_finish(o->png);
            o->png = NULL;
        }
    }
    if (rc) {
        sv_maps_abort(m);
        return -1;
    }
    root = manifest(m);
    text = root ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!text) {
        sv_maps_abort(m);
        return sv_error("out of memory for maps.json");
    }
    rc = sv_write_file_atomic(sv_join(path, sizeof path, m->folder, "maps.json"), text);
    free(text);
    sv_maps_abort(m); /* nothing partial is left: this only frees */
    return rc;
}

void sv_maps_abort(sv_maps *m)
{
    if (!m)
        return;
    for (int id = 0; id < M_COUNT; id++) {
        sv_exr_abort(m->out[id].exr);
        sv_png_abort(m->out[id].png);
    }
    free(m->folder);
    free(m->source);
    free(m->stage);
    free(m->units);
    free(m->alignment);
    free(m->frow);
    free(m->irow);
    free(m);
}
