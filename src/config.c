/* config.c: svbrdf fit's JSON run configuration -> sv_fit_config
 * (docs/config.md); the parts synth shares are in configparts.c, image
 * lists in imagelist.c. */
#include "config.h"
#include "configparts.h"
#include "jsonv.h"
#include "msg.h"
#include "tiffhead.h"
#include "../kernels/params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_roi(const cJSON *obj, const char *key, const char *path, sv_roi *roi);

/* "flat_field": {"inputs": <as inputs>, "degree": 3, "region": {...}}: a white card under
 * each light (docs/inputs.md, "Flat field") */
static int parse_flat_field(const cJSON *root, int total, sv_fit_config *cfg)
{
    static const char *const keys[] = {"inputs", "degree", "region", NULL};
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(root, "flat_field"), *in;
    sv_image_list l = {NULL, 0, 0};
    if (!f)
        return 0;
    if (!cJSON_IsObject(f))
        return sv_error("flat_field: expected an object {\"inputs\": ..., \"degree\": 3}, got %s",
                        sv_jtype(f));
    if (sv_jkeys(f, "flat_field", keys) ||
        sv_jint(f, "flat_field", "degree", 3, 0, SV_FLAT_MAX_DEGREE, &cfg->flat_field.degree) ||
        parse_roi(f, "region", "flat_field.region", &cfg->flat_field.region))
        return -1;
    if (!(in = cJSON_GetObjectItemCaseSensitive(f, "inputs")))
        return sv_error("flat_field.inputs: missing (the white card's images, one per input, in "
                        "the inputs' order)");
    int rc = sv_cfg_parse_image_list(in, "flat_field.inputs", total, cfg->dir, &l);
    cfg->flat_field.inputs = l.names;   /* owned, parsed or not */
    cfg->flat_field.n = l.n;
    if (rc == 0 && l.n != total)
        return sv_error("flat_field.inputs: %d image%s, but the rings hold %d (one card image per "
                        "input, lit as it is)", l.n, l.n == 1 ? "" : "s", total);
    return rc;
}

/* "brackets": [{"inputs": <as inputs>, "exposure": 0.25}, ...]: shorter
 * exposures of each photograph, which fill in its saturated samples
 * (docs/inputs.md, "Exposure brackets"); which fills a sample is decided
 * per image, where the exposures are known (capture.c). */
static int parse_brackets(const cJSON *root, int total, sv_fit_config *cfg)
{
    static const char *const keys[] = {"inputs", "exposure", NULL};
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "brackets"), *it;
    char p[48];
    if (!b)
        return 0;
    if (!cJSON_IsArray(b) || cJSON_GetArraySize(b) < 1 || cJSON_GetArraySize(b) > SV_MAX_BRACKETS)
        return sv_error("brackets: expected an array of 1 to %d objects {\"inputs\": ..., \"exposure\": "
                        "0.25}, got %s", SV_MAX_BRACKETS,
                        cJSON_IsArray(b) ? "an array of another size" : sv_jtype(b));
    cJSON_ArrayForEach(it, b) {
        const int i = cfg->nbrackets;
        sv_image_list l = {NULL, 0, 0};
        snprintf(p, sizeof p, "brackets[%d]", i);
        if (!cJSON_IsObject(it))
            return sv_error("%s: expected an object {\"inputs\": ..., \"exposure\": 0.25}, got %s", p,
                            sv_jtype(it));
        const cJSON *e = cJSON_GetObjectItemCaseSensitive(it, "exposure");
        if (sv_jkeys(it, p, keys))
            return -1;
        if (cJSON_IsString(e) && !strcmp(e->valuestring, "exif"))
            cfg->brackets[i].exposure = SV_BRACKET_EXIF;
        else if (e && !cJSON_IsNumber(e))
            return sv_error("%s.exposure: expected a number below 1 or \"exif\", got %s", p, sv_jtype(e));
        else if (sv_jnumber(it, p, "exposure", 0, 1e-6, 1, &cfg->brackets[i].exposure))
            return -1;
        if (cfg->brackets[i].exposure == 0)
            return sv_error("%s.exposure: missing (the bracket's exposure over the inputs' own, below 1, "
                            "or \"exif\")", p);
        if (cfg->brackets[i].exposure != SV_BRACKET_EXIF && !(cfg->brackets[i].exposure < 1))
            return sv_error("%s.exposure: %g: a bracket fills in the samples the inputs saturate, so it "
                            "is shorter than they are (below 1); give the longest exposure as inputs",
                            p, cfg->brackets[i].exposure);
        const cJSON *in = cJSON_GetObjectItemCaseSensitive(it, "inputs");
        if (!in)
            return sv_error("%s.inputs: missing (the bracket's images, one per input, in the inputs' order)", p);
        snprintf(p, sizeof p, "brackets[%d].inputs", i);
        int rc = sv_cfg_parse_image_list(in, p, total, cfg->dir, &l);
        cfg->brackets[i].inputs = l.names;   /* owned, parsed or not */
        cfg->brackets[i].n = l.n;
        cfg->nbrackets++;
        if (rc)
            return -1;
        if (l.n != total)
            return sv_error("%s: %d image%s, but the rings hold %d (one per input, the same light)", p, l.n,
                            l.n == 1 ? "" : "s", total);
        for (int j = 0; j < i && cfg->brackets[i].exposure != SV_BRACKET_EXIF; j++)
            if (cfg->brackets[j].exposure == cfg->brackets[i].exposure)
                return sv_error("brackets[%d].exposure: %g, as brackets[%d]'s: each bracket is an exposure "
                                "of its own", i, cfg->brackets[i].exposure, j);
    }
    return 0;
}

/* inputs, after the rings */
static int parse_inputs(const cJSON *root, int total, sv_fit_config *cfg)
{
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(root, "inputs");
    sv_image_list l = {NULL, 0, 0};
    if (!in)
        return sv_error("inputs: missing (a list of image files, {pattern, count}, {glob} or {stack})");
    int rc = sv_cfg_parse_image_list(in, "inputs", total, cfg->dir, &l);
    cfg->inputs = l.names;   /* the configuration owns what was made, parsed or not */
    cfg->ninputs = l.n;
    cfg->stack = l.stack;
    return rc;
}

/* Missing shots (null inputs): each ring keeps at least SV_MIN_RING_SHOTS
 * photographs, a missing input's card is not read, and a present one's
 * must be there; the alignment's reference is a photograph. */
static int check_missing(sv_fit_config *cfg)
{
    int k0 = 0;
    cfg->nmissing = 0;
    for (int r = 0; r < cfg->nrings; k0 += cfg->rings[r++].n) {
        int gone = 0, first = -1;
        for (int j = 0; j < cfg->rings[r].n; j++)
            if (!cfg->inputs[k0 + j]) {
                gone++;
                first = first < 0 ? k0 + j : first;
            }
        if (cfg->rings[r].n - gone < SV_MIN_RING_SHOTS)
            return sv_error("inputs: ring %d (images %d to %d) has %d of its %d shots missing (the first "
                            "inputs[%d]): a ring needs at least %d photographs", r, k0,
                            k0 + cfg->rings[r].n - 1, gone, cfg->rings[r].n, first, SV_MIN_RING_SHOTS);
        cfg->nmissing += gone;
    }
    for (int k = 0; k < cfg->flat_field.n && k < cfg->ninputs; k++) {
        if (!cfg->inputs[k]) {
            free(cfg->flat_field.inputs[k]);   /* a card for no photograph: not read */
            cfg->flat_field.inputs[k] = NULL;
        } else if (!cfg->flat_field.inputs[k]) {
            return sv_error("flat_field.inputs[%d]: missing, but inputs[%d] is a photograph ('%s'): "
                            "each photograph needs its card", k, k, cfg->inputs[k]);
        }
    }
    if (cfg->align.enabled && !cfg->inputs[cfg->align.reference])
        return sv_error("align.reference: inputs[%d] is missing: the reference must be a photograph",
                        cfg->align.reference);
    return 0;
}

int sv_first_input(const sv_fit_config *cfg)
{
    for (int k = 0; k < cfg->ninputs; k++)
        if (cfg->inputs[k])
            return k;
    return 0;
}

int sv_one_elevation(const sv_ring *rings, int nrings)
{
    double lo = M_PI, hi = 0;
    for (int r = 0; r < nrings; r++)
        for (int j = 0; j < rings[r].n; j++) {
            double t = rings[r].elevated ? rings[r].elevation[j] : rings[r].theta_i;
            lo = t < lo ? t : lo;
            hi = t > hi ? t : hi;
        }
    return hi - lo < 1.0 * DEG;
}

int sv_one_ring(const sv_ring *rings, int nrings)
{
    return nrings == 1 || sv_one_elevation(rings, nrings);
}

int sv_photographs(const sv_fit_config *cfg)
{
    return cfg->ninputs - cfg->nmissing;
}

/* The rings want TOTAL images and the inputs hold another number: one
 * file that is a multi-page TIFF was most likely meant as a stack. */
static int count_mismatch(const sv_fit_config *cfg, int total)
{
    sv_tiff_layout tl;
    if (cfg->ninputs == 1 && !cfg->stack && cfg->inputs[0] && sv_tiff_read_layout(cfg->inputs[0], -1, &tl) == 1 &&
        tl.pages > 1)
        return sv_error("inputs: 1 image, but the rings hold %d (sum of rings[].n); '%s' holds %d pages: "
                        "to read them as the photographs, write \"inputs\": {\"stack\": FILE}", total,
                        cfg->inputs[0], tl.pages);
    return sv_error("inputs: %d image%s, but the rings hold %d (sum of rings[].n)", cfg->ninputs,
                    cfg->ninputs == 1 ? "" : "s", total);
}

/* exposure: one positive number per input (relative exposure: shutter,
 * gain); values of image k are divided by exposure[k]. Or "exif": the
 * photos' own EXIF settings (src/capture.c). */
static int parse_exposure(const cJSON *root, sv_fit_config *cfg)
{
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(root, "exposure"), *it;
    char p[SV_JPATH];
    int i = 0;
    if (!e)
        return 0;
    if (cJSON_IsString(e) && !strcmp(e->valuestring, "exif")) {
        cfg->exposure_exif = 1;   /* read from each photo when the capture opens */
        return 0;
    }
    if (!cJSON_IsArray(e))
        return sv_error("exposure: expected an array of numbers, one per input, or \"exif\", got %s",
                        sv_jtype(e));
    if (cJSON_GetArraySize(e) != cfg->ninputs)
        return sv_error("exposure: %d value%s, expected %d (one per input)", cJSON_GetArraySize(e),
                        cJSON_GetArraySize(e) == 1 ? "" : "s", cfg->ninputs);
    if (!(cfg->exposure = calloc((size_t)cfg->ninputs, sizeof *cfg->exposure)))
        return sv_error("out of memory");
    cJSON_ArrayForEach(it, e) {
        sv_jpath_index(p, "exposure", i);
        if (cJSON_IsNull(it) && !cfg->inputs[i]) {   /* a missing shot's: there is none */
            cfg->exposure[i++] = 1.0;
            continue;
        }
        if (cJSON_IsNull(it))
            return sv_error("%s: null, but inputs[%d] is a photograph ('%s'): give its exposure", p, i,
                            cfg->inputs[i]);
        if (!cJSON_IsNumber(it) || !(it->valuedouble > 0) || it->valuedouble > 1e6)
            return sv_error("%s: expected a number in (0, 1e6], got %s", p,
                            cJSON_IsNumber(it) ? "a number out of range" : sv_jtype(it));
        cfg->exposure[i++] = it->valuedouble;
    }
    return 0;
}

/* A region {x, y, width, height} under KEY of OBJ, named PATH in messages
 * ("roi", "flat_field.region"); absent: width 0. */
static int parse_roi(const cJSON *obj, const char *key, const char *path, sv_roi *roi)
{
    static const char *const keys[] = {"x", "y", "width", "height", NULL};
    const cJSON *r = cJSON_GetObjectItemCaseSensitive(obj, key);
    memset(roi, 0, sizeof *roi);
    if (!r)
        return 0;
    if (sv_jkeys(r, path, keys) || sv_jint(r, path, "x", 0, 0, 1 << 24, &roi->x) ||
        sv_jint(r, path, "y", 0, 0, 1 << 24, &roi->y) ||
        sv_jint(r, path, "width", 0, 1, 1 << 24, &roi->width) ||
        sv_jint(r, path, "height", 0, 1, 1 << 24, &roi->height))
        return -1;
    if (!roi->width || !roi->height)
        return sv_error("%s: needs width and height (and x, y, default 0)", path);
    return 0;
}

/* "calibration": {"white": {x, y, width, height, albedo, per_image}} or
 * {"irradiance": E or [Er, Eg, Eb]} (docs/inputs.md). */
static int parse_calibration(const cJSON *root, sv_fit_config *cfg)
{
    static const char *const keys[] = {"white", "irradiance", NULL};
    static const char *const wkeys[] = {"x", "y", "width", "height", "albedo", "per_image", NULL};
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(root, "calibration"), *w, *e;
    if (!c)
        return 0;
    if (!cJSON_IsObject(c))
        return sv_error("calibration: expected an object with \"white\" or \"irradiance\"");
    if (sv_jkeys(c, "calibration", keys))
        return -1;
    w = cJSON_GetObjectItemCaseSensitive(c, "white");
    e = cJSON_GetObjectItemCaseSensitive(c, "irradiance");
    if (!!w == !!e)
        return sv_error("calibration: give one of \"white\" (a patch of known albedo) or "
                        "\"irradiance\"");
    if (w) {
        sv_roi *r = &cfg->calibration.white;
        if (!cJSON_IsObject(w))
            return sv_error("calibration.white: expected an object {x, y, width, height, albedo}");
        if (sv_jkeys(w, "calibration.white", wkeys) ||
            sv_jint(w, "calibration.white", "x", 0, 0, 1 << 24, &r->x) ||
            sv_jint(w, "calibration.white", "y", 0, 0, 1 << 24, &r->y) ||
            sv_jint(w, "calibration.white", "width", 0, 1, 1 << 24, &r->width) ||
            sv_jint(w, "calibration.white", "height", 0, 1, 1 << 24, &r->height) ||
            sv_jnumber(w, "calibration.white", "albedo", 0, 0.01, 1, &cfg->calibration.albedo) ||
            sv_jbool(w, "calibration.white", "per_image", 0, &cfg->calibration.per_image))
            return -1;
        if (!r->width || !r->height || cfg->calibration.albedo == 0)
            return sv_error("calibration.white: needs width, height and albedo (x, y default 0)");
        cfg->calibration.mode = SV_CALIB_WHITE;
        return 0;
    }
    if (cJSON_IsNumber(e)) {
        for (int i = 0; i < 3; i++)
            cfg->calibration.irradiance[i] = e->valuedouble;
    } else if (cJSON_IsArray(e) && cJSON_GetArraySize(e) == 3) {
        for (int i = 0; i < 3; i++) {
            const cJSON *v = cJSON_GetArrayItem(e, i);
            if (!cJSON_IsNumber(v))
                return sv_error("calibration.irradiance[%d]: expected a number", i);
            cfg->calibration.irradiance[i] = v->valuedouble;
        }
    } else {
        return sv_error("calibration.irradiance: expected a number or three (R, G, B)");
    }
    for (int i = 0; i < 3; i++)
        if (!(cfg->calibration.irradiance[i] > 0) || cfg->calibration.irradiance[i] > 1e9)
            return sv_error("calibration.irradiance: %g is not a positive irradiance",
                            cfg->calibration.irradiance[i]);
    cfg->calibration.mode = SV_CALIB_IRRADIANCE;
    return 0;
}

/* "align": {model, reference, max_side, iterations, epsilon, on_failure,
 * min_correlation, max_motion}
 * (docs/inputs.md, "Alignment"). */
static int parse_align(const cJSON *root, sv_align_settings *a)
{
    static const char *const keys[] = {"model", "reference", "max_side", "iterations", "epsilon",
                                       "on_failure", "min_correlation", "max_motion", NULL};
    static const char *const failures[] = {"stop", "skip", NULL};
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(root, "align");
    memset(a, 0, sizeof *a);
    if (n && !cJSON_IsObject(n))
        return sv_error("align: expected an object (for example {\"model\": \"euclidean\"})");
    if (n && sv_jkeys(n, "align", keys))
        return -1;
    if (sv_jenum(n, "align", "model", sv_motion_names, SV_MOTION_EUCLIDEAN, &a->model) ||
        sv_jint(n, "align", "reference", 0, 0, 4095, &a->reference) ||
        sv_jint(n, "align", "max_side", 1024, 64, 16384, &a->max_side) ||
        sv_jint(n, "align", "iterations", 200, 1, 100000, &a->iterations) ||
        sv_jnumber(n, "align", "epsilon", 1e-6, 0, 1, &a->epsilon) ||
        sv_jenum(n, "align", "on_failure", failures, 0, &a->skip_failures) ||
        sv_jnumber(n, "align", "min_correlation", 0.3, 0, 1, &a->min_correlation) ||
        sv_jnumber(n, "align", "max_motion", 0.1, 0.001, 1, &a->max_motion))
        return -1;
    a->enabled = n != NULL;
    return 0;
}

/* "mask": an image of the inputs' size; pixels where it is 0 are background. */
static int parse_mask(const cJSON *root, sv_fit_config *cfg)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(root, "mask");
    if (!m)
        return 0;
    if (!cJSON_IsString(m) || !m->valuestring[0])
        return sv_error("mask: expected the path of an image");
    if (!(cfg->mask = sv_cfg_join_path(cfg->dir, m->valuestring)))
        return sv_error("out of memory");
    return 0;
}

const char *const sv_recentre_names[] = {"never", "rougher", "both", NULL};

static int parse_fit(const cJSON *root, int one_ring, sv_fit_settings *fs)
{
    static const char *const keys[] = {"stages", "loops", "max_iterations", "tolerance",
                                       "staged_tolerance", "second_start", "retry_residual",
                                       "retry_correlation",
                                       "one_ring_rule", "lanes", "step_budget", "ks_max", "precision", "outliers",
                                       NULL};
    static const char *const stages[] = {"full", "estimate", NULL};
    static const char *const rkeys[] = {"prior", "alpha", "weight", "recentre", NULL};
    static const char *const priors[] = {"roughness", "none", NULL};
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(root, "fit"), *r;
    int st, prior, prec;
    if (f && sv_jkeys(f, "fit", keys))
        return -1;
    if (sv_jenum(f, "fit", "stages", stages, 0, &st) ||
        sv_jint(f, "fit", "loops", 2, 1, 10, &fs->loops) ||
        sv_jint(f, "fit", "max_iterations", 100, 1, 1000, &fs->max_iterations) ||
        sv_jnumber(f, "fit", "tolerance", 1e-6, 1e-12, 1e-2, &fs->tolerance) ||
        sv_jnumber(f, "fit", "staged_tolerance", 1e-4, 1e-12, 1e-1, &fs->staged_tolerance) ||
        sv_jbool(f, "fit", "second_start", 1, &fs->second_start) ||
        sv_jnumber(f, "fit", "retry_residual", 0.02, 0, 10, &fs->retry_residual) ||
        sv_jnumber(f, "fit", "retry_correlation", 0.3, 0, 1, &fs->retry_correlation) ||
        sv_jnumber(f, "fit", "ks_max", exp(5.0), 1, 1e17, &fs->ks_max) ||
        sv_jint(f, "fit", "lanes", 0, 0, 16, &fs->lanes) ||
        sv_jint(f, "fit", "step_budget", 0, 0, 1000000, &fs->step_budget) ||
        sv_jenum(f, "fit", "precision", sv_cfg_precisions, 0, &prec) ||
        sv_jnumber(f, "fit", "outliers", 0, 0, 1000, &fs->outliers))
        return -1;
    if (fs->outliers > 0 && fs->outliers < SV_OUTLIERS_MIN)
        return sv_error("fit.outliers: %g robust standard deviations would mask the noise itself "
                        "(at least %g; 0 switches it off)", fs->outliers, (double)SV_OUTLIERS_MIN);
    if (fs->outliers > 0 && st == 1)
        return sv_error("fit.outliers: outliers are found against the full fit, and fit.stages is "
                        "\"estimate\" (leave one of them out)");
    if (fs->lanes != 0 && fs->lanes != 1 && fs->lanes != 4 && fs->lanes != 8 && fs->lanes != 16)
        return sv_error("fit.lanes: %d is not one of 0 (the device's preferred width), 1, 4, 8, 16",
                        fs->lanes);
    fs->double_precision = prec == 1;
    /* double runs 4 pixels per work-item at most (kernels/lanes.h) */
    if (fs->double_precision && fs->lanes > 4)
        return sv_error("fit.lanes: %d with fit.precision \"double\": double precision runs at most 4 "
                        "pixels per work-item; set lanes to 0, 1 or 4", fs->lanes);
    fs->estimate_only = st == 1;
    r = f ? cJSON_GetObjectItemCaseSensitive(f, "one_ring_rule") : NULL;
    if (r && sv_jkeys(r, "fit.one_ring_rule", rkeys))
        return -1;
    if (sv_jenum(r, "fit.one_ring_rule", "prior", priors, 0, &prior) ||
        sv_jnumber(r, "fit.one_ring_rule", "alpha", 0.35, 0.01, 1, &fs->prior_alpha) ||
        sv_jenum(r, "fit.one_ring_rule", "recentre", sv_recentre_names, SV_RECENTRE_ROUGHER, &fs->recentre) ||
        sv_jnumber(r, "fit.one_ring_rule", "weight", 1, 0, 100, &fs->prior_weight))
        return -1;
    /* the rule fixes what one ring, or several at one elevation, leave
     * free; rings at several elevations need none */
    if (prior == 1 || !one_ring)
        fs->prior_weight = 0;
    if (fs->prior_weight == 0)   /* no rule, nothing to centre */
        fs->recentre = SV_RECENTRE_NEVER;
    fs->recentred_from = 0;
    return 0;
}

int sv_fit_config_load(const char *file, const sv_overrides *ov, sv_fit_config *cfg)
{
    static const char *const keys[] = {"inputs", "brackets", "exposure", "rings", "transfer", "black_level",
                                       "saturation_level", "saturation_value", "roi", "distribution", "alpha_min",
                                       "theta_max", "device", "tile", "memory_limit_mb", "device_memory_limit_mb", "mask", "calibration", "align",
                                       "output", "fit", "flat_field", "light_distance",
                                       "light_centre", "camera_distance", "comment", NULL};
    cJSON *root = NULL;
    int total = 0, rc = -1;
    double deg;
    memset(cfg, 0, sizeof *cfg);
    if (sv_cfg_load_root(file, &root, &cfg->file, &cfg->dir))
        return -1; /* the message names the file already */
    if (sv_cfg_apply_sets(ov, root, &cfg->sets, &cfg->nsets) || sv_cfg_other_command(root, "fit") ||
        sv_jkeys(root, "", keys) ||
        sv_cfg_parse_rings(root, cfg->rings, &cfg->nrings))
        goto done;
    for (int r = 0; r < cfg->nrings; r++)
        total += cfg->rings[r].n;
    if (parse_inputs(root, total, cfg) || parse_brackets(root, total, cfg) || parse_flat_field(root, total, cfg) ||
        parse_exposure(root, cfg) ||
        sv_jenum(root, "", "transfer", sv_transfer_names, SV_TRANSFER_LINEAR, &cfg->transfer) ||
        sv_jint(root, "", "black_level", 0, 0, 65534, &cfg->black_level) ||
        sv_jint(root, "", "saturation_level", -1, 1, 65535, &cfg->saturation_level) ||
        sv_jnumber(root, "", "saturation_value", 0, 1e-30, 1e30, &cfg->saturation_value) ||
        parse_roi(root, "roi", "roi", &cfg->roi) || parse_mask(root, cfg) || parse_calibration(root, cfg) ||
        parse_align(root, &cfg->align) ||
        sv_jenum(root, "", "distribution", sv_distribution_names, SV_DIST_GGX, &cfg->distribution) ||
        sv_jnumber(root, "", "alpha_min", 0.01, 0.001, 0.5, &cfg->alpha_min) ||
        sv_jnumber(root, "", "theta_max", 20, 0, 60, &deg) || sv_cfg_parse_device(root, cfg->devices, SV_MAX_DEVICES, &cfg->ndevices) ||
        sv_cfg_parse_tile(root, ov ? ov->tile_rows : 0, 0, &cfg->tile_rows) ||
        sv_jnumber(root, "", "memory_limit_mb", 2048, 64, 1048576, &cfg->memory_limit_mb) ||
        sv_jnumber(root, "", "device_memory_limit_mb", 0, 0, 1048576, &cfg->device_memory_limit_mb) ||
        sv_cfg_parse_output(root, cfg->dir, "maps", ov ? ov->out : NULL, 1, &cfg->output) ||
        sv_cfg_parse_light_distance(root, &cfg->light_distance) ||
        sv_cfg_parse_light_centre(root, cfg->light_distance > 0 || cfg->flat_field.n ? NULL :
                           "the lights are distant (light_distance 0) and no flat_field is given",
                           cfg->light_centre) ||
        sv_cfg_parse_camera_distance(root, &cfg->camera_distance) ||
        parse_fit(root, sv_one_ring(cfg->rings, cfg->nrings), &cfg->fit))
        goto done;
    cfg->theta_max = deg * DEG;
    if (ov && ov->estimate_only)
        cfg->fit.estimate_only = 1;
    if (ov && ov->resume)
        cfg->resume = 1;
    if (ov && ov->dry_run)
        cfg->dry_run = 1;
    if (cfg->saturation_level >= 0 && cfg->saturation_level <= cfg->black_level) {
        sv_error("saturation_level: %d must be above black_level %d", cfg->saturation_level,
                 cfg->black_level);
        goto done;
    }
    if (total != cfg->ninputs) {
        count_mismatch(cfg, total);
        goto done;
    }
    if (cfg->align.enabled && cfg->align.reference >= cfg->ninputs) {
        sv_error("align.reference: %d, but there are %d images", cfg->align.reference, cfg->ninputs);
        goto done;
    }
    if (check_missing(cfg))
        goto done;
    if (ov && ov->device && sv_cfg_parse_device_list(ov->device, cfg->devices, SV_MAX_DEVICES, &cfg->ndevices)) {
        sv_error_prefix("--device: ");
        goto done;
    }
    cfg->device = cfg->devices[0];
    rc = 0;
done:
    cJSON_Delete(root);
    if (rc) {
        sv_error_prefix("%s: ", file);
        sv_fit_config_free(cfg);   /* a failed load owns nothing */
    }
    return rc;
}

int sv_fit_config_load_sets(const char *file, const char *const *sets, int n, sv_fit_config *cfg)
{
    sv_overrides ov;
    memset(&ov, 0, sizeof ov);
    if (n > SV_MAX_SETS)
        return sv_error("more than %d --set", SV_MAX_SETS);
    for (ov.nsets = 0; ov.nsets < n; ov.nsets++)
        ov.sets[ov.nsets] = sets[ov.nsets];
    return sv_fit_config_load(file, &ov, cfg);
}

void sv_fit_config_free(sv_fit_config *cfg)
{
    for (int i = 0; cfg->inputs && i < cfg->ninputs; i++)
        free(cfg->inputs[i]);
    free(cfg->inputs);
    for (int i = 0; cfg->flat_field.inputs && i < cfg->flat_field.n; i++)
        free(cfg->flat_field.inputs[i]);
    free(cfg->flat_field.inputs);
    for (int b = 0; b < cfg->nbrackets; b++) {
        for (int i = 0; cfg->brackets[b].inputs && i < cfg->brackets[b].n; i++)
            free(cfg->brackets[b].inputs[i]);
        free(cfg->brackets[b].inputs);
    }
    free(cfg->exposure);
    free(cfg->mask);
    free(cfg->file);
    free(cfg->dir);
    for (int i = 0; cfg->sets && i < cfg->nsets; i++)
        free(cfg->sets[i]);
    free(cfg->sets);
    free(cfg->output.folder);
    memset(cfg, 0, sizeof *cfg);
}