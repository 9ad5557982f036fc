/* synthconfig.c: svbrdf synth's JSON configuration -> sv_synth_config
 * (docs/config.md, "svbrdf synth"). */
#include "config.h"
#include "configparts.h"
#include "jsonv.h"
#include "msg.h"
#include "nearlight.h"
#include "../kernels/params.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int parse_population(const cJSON *root, sv_population *pop)
{
    static const char *const keys[] = {"alpha_y", "anisotropy", "tilt_max", "peak_ratio", NULL};
    static const double ay[2] = {0.05, 0.5}, an[2] = {1.25, 4}, pk[2] = {1, 10};
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(root, "population");
    double deg;
    if (p && sv_jkeys(p, "population", keys))
        return -1;
    if (sv_jrange(p, "population", "alpha_y", ay, 0.005, 1, pop->alpha_y) ||
        sv_jrange(p, "population", "anisotropy", an, 1, 20, pop->anisotropy) ||
        sv_jrange(p, "population", "peak_ratio", pk, 0, 100, pop->peak_ratio) ||
        sv_jnumber(p, "population", "tilt_max", 0, 0, 45, &deg))
        return -1;
    pop->tilt_max = deg * DEG;
    return 0;
}

static int parse_noise(const cJSON *root, double *rel, double *shot)
{
    static const char *const keys[] = {"relative", "shot", NULL};
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(root, "noise");
    if (n && sv_jkeys(n, "noise", keys))
        return -1;
    return sv_jnumber(n, "noise", "relative", 0, 0, 1, rel) ||
           sv_jnumber(n, "noise", "shot", 0, 0, 1, shot);
}

/* synth's "irradiance" (number or [R, G, B], default 1) and "white_patch"
 * {x, y, width, height, albedo}: a capture to calibrate against. */
static int parse_synth_light(const cJSON *root, sv_synth_config *cfg)
{
    static const char *const wkeys[] = {"x", "y", "width", "height", "albedo", NULL};
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(root, "irradiance");
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(root, "white_patch");
    for (int c = 0; c < 3; c++)
        cfg->irradiance[c] = 1.0;
    if (e) {
        int n = cJSON_IsArray(e) ? cJSON_GetArraySize(e) : 1;
        if (!(cJSON_IsNumber(e) || (cJSON_IsArray(e) && n == 3)))
            return sv_error("irradiance: expected a number or three (R, G, B)");
        for (int c = 0; c < 3; c++) {
            const cJSON *v = cJSON_IsArray(e) ? cJSON_GetArrayItem(e, c) : e;
            if (!cJSON_IsNumber(v) || !(v->valuedouble > 0) || v->valuedouble > 10)
                return sv_error("irradiance: expected numbers in (0, 10]");
            cfg->irradiance[c] = v->valuedouble;
        }
        cfg->calibrated = 1;
    }
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(root, "misalign");
    static const char *const mkeys[] = {"shift_max", "angle_max", NULL};
    if (m && (!cJSON_IsObject(m) || sv_jkeys(m, "misalign", mkeys) ||
              sv_jnumber(m, "misalign", "shift_max", 0, 0, 64, &cfg->misalign_shift) ||
              sv_jnumber(m, "misalign", "angle_max", 0, 0, 10, &cfg->misalign_angle)))
        return cJSON_IsObject(m) ? -1 : sv_error("misalign: expected an object");
    if (w) {
        sv_roi *r = &cfg->white_patch;
        if (!cJSON_IsObject(w) || sv_jkeys(w, "white_patch", wkeys) ||
            sv_jint(w, "white_patch", "x", 0, 0, 1 << 16, &r->x) ||
            sv_jint(w, "white_patch", "y", 0, 0, 1 << 16, &r->y) ||
            sv_jint(w, "white_patch", "width", 0, 1, 1 << 16, &r->width) ||
            sv_jint(w, "white_patch", "height", 0, 1, 1 << 16, &r->height) ||
            sv_jnumber(w, "white_patch", "albedo", 0.8, 0.01, 1, &cfg->white_albedo))
            return cJSON_IsObject(w) ? -1 : sv_error("white_patch: expected an object");
        if (!r->width || !r->height || r->x + r->width > cfg->width || r->y + r->height > cfg->height)
            return sv_error("white_patch: needs width and height inside the %dx%d image",
                            cfg->width, cfg->height);
        cfg->calibrated = 1;
    }
    return 0;
}

/* synth's "light_scale": one number per image, in (0, 10], each image's
 * light that much stronger (a flash that fires unevenly); the truth stays. */
static int parse_light_scale(const cJSON *root, sv_synth_config *cfg)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, "light_scale");
    int n = 0;
    for (int r = 0; r < cfg->nrings; r++)
        n += cfg->rings[r].n;
    if (!a)
        return 0;
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != n)
        return sv_error("light_scale: expected an array of %d numbers, one per image", n);
    if (!(cfg->light_scale = malloc(sizeof(double) * n)))
        return sv_error("out of memory");
    for (int k = 0; k < n; k++) {
        const cJSON *v = cJSON_GetArrayItem(a, k);
        if (!cJSON_IsNumber(v) || !(v->valuedouble > 0) || v->valuedouble > 10)
            return sv_error("light_scale[%d]: expected a number in (0, 10]", k);
        cfg->light_scale[k] = v->valuedouble;
    }
    return 0;
}

/* synth's "brackets": [0.25, ...], each image also written at those
 * exposures (docs/synth.md), for fit's "brackets". */
static int parse_synth_brackets(const cJSON *root, sv_synth_config *cfg)
{
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "brackets"), *it;
    if (!b)
        return 0;
    if (!cJSON_IsArray(b) || cJSON_GetArraySize(b) < 1 || cJSON_GetArraySize(b) > SV_MAX_BRACKETS)
        return sv_error("brackets: expected an array of 1 to %d exposures below 1, got %s", SV_MAX_BRACKETS,
                        cJSON_IsArray(b) ? "an array of another size" : sv_jtype(b));
    cJSON_ArrayForEach(it, b) {
        const int i = cfg->nbrackets;
        if (!cJSON_IsNumber(it) || !(it->valuedouble >= 1e-6 && it->valuedouble < 1))
            return sv_error("brackets[%d]: expected an exposure in [1e-06, 1) (over the images' own)", i);
        for (int j = 0; j < i; j++)
            if (cfg->bracket_exposure[j] == it->valuedouble)
                return sv_error("brackets[%d]: %g, as brackets[%d]", i, it->valuedouble, j);
        cfg->bracket_exposure[cfg->nbrackets++] = it->valuedouble;
    }
    if (cfg->bit_depth == 32)
        return sv_error("brackets: float images (bit_depth 32) saturate nowhere: brackets are for codes");
    return 0;
}

int sv_synth_config_load(const char *file, const sv_overrides *ov, sv_synth_config *cfg)
{
    static const char *const keys[] = {"scene", "width", "height", "channels", "bit_depth",
                                       "rings", "distribution", "p", "noise", "seed", "transfer",
                                       "black_level", "population", "device", "tile", "output",
                                       "prefix", "irradiance", "white_patch", "misalign",
                                       "comment", "precision", "light_scale", "light_distance",
                                       "light_centre", "camera_distance", "flat_field", "brackets", NULL};
    cJSON *root = NULL;
    int rc = -1, seed, one, prec;
    memset(cfg, 0, sizeof *cfg);
    if (sv_cfg_load_root(file, &root, &cfg->file, &cfg->dir))
        return -1; /* the message names the file already */
    if (sv_cfg_apply_sets(ov, root, NULL, NULL) || sv_cfg_other_command(root, "synth") ||
        sv_jkeys(root, "", keys) ||
        sv_jenum(root, "", "scene", sv_scene_names, SV_SCENE_DISC, &cfg->scene) ||
        sv_jint(root, "", "width", 256, 1, 1 << 16, &cfg->width) ||
        sv_jint(root, "", "height", 256, 1, 1 << 16, &cfg->height) ||
        sv_jint(root, "", "channels", 3, 1, 3, &cfg->channels) ||
        sv_jint(root, "", "bit_depth", 16, 8, 32, &cfg->bit_depth) ||
        sv_jenum(root, "", "precision", sv_cfg_precisions, 0, &prec) ||
        sv_cfg_parse_rings(root, cfg->rings, &cfg->nrings) || parse_light_scale(root, cfg) ||
        sv_jenum(root, "", "distribution", sv_distribution_names, SV_DIST_GGX, &cfg->distribution) ||
        sv_jnumber(root, "", "p", 1.0, 0.2, 3.0, &cfg->exppow_p) ||
        parse_noise(root, &cfg->noise_relative, &cfg->noise_shot) ||
        sv_jint(root, "", "seed", 1, 0, 0x7fffffff, &seed) ||
        sv_jenum(root, "", "transfer", sv_transfer_names, SV_TRANSFER_LINEAR, &cfg->transfer) ||
        sv_jint(root, "", "black_level", 0, 0, 65534, &cfg->black_level) ||
        parse_population(root, &cfg->population) || sv_cfg_parse_device(root, &cfg->device, 1, &one) ||
        sv_cfg_parse_tile(root, ov ? ov->tile_rows : 0, 64, &cfg->tile_rows) ||
        sv_cfg_parse_output(root, cfg->dir, "capture", ov ? ov->out : NULL, 0, &cfg->output) ||
        sv_jstring(root, "", "prefix", "capture", &cfg->prefix) || parse_synth_light(root, cfg) ||
        sv_cfg_parse_light_distance(root, &cfg->light_distance) ||
        sv_cfg_parse_light_centre(root, cfg->light_distance > 0 ? NULL : "the lights are distant (light_distance 0)",
                           cfg->light_centre) ||
        sv_cfg_parse_camera_distance(root, &cfg->camera_distance) ||
        sv_jbool(root, "", "flat_field", 0, &cfg->flat_field) || parse_synth_brackets(root, cfg))
        goto done;
    cfg->seed = (uint32_t)seed;
    cfg->double_precision = prec == 1;
    /* the rig's axis, within the images synth makes */
    if (sv_near_centre(cfg->light_centre, cfg->width, cfg->height, cfg->axis))
        goto done;
    if (cfg->channels == 2) {
        sv_error("channels: 2 is not supported: use 1 (gray) or 3 (RGB)");
        goto done;
    }
    if (cfg->bit_depth != 8 && cfg->bit_depth != 16 && cfg->bit_depth != 32) {
        sv_error("bit_depth: %d is not supported: use 8 or 16 (PNG) or 32 (float OpenEXR)",
                 cfg->bit_depth);
        goto done;
    }
    if (cfg->bit_depth == 32 && (cfg->transfer != SV_TRANSFER_LINEAR || cfg->black_level)) {
        sv_error("bit_depth: 32 (float OpenEXR) images are linear with no black level: "
                 "leave out transfer and black_level");
        goto done;
    }
    if (cfg->bit_depth < 32 && cfg->black_level >= (1 << cfg->bit_depth) - 1) {
        sv_error("black_level: %d leaves no range at %d bits", cfg->black_level, cfg->bit_depth);
        goto done;
    }
    if (strchr(cfg->prefix, '/') || strchr(cfg->prefix, '%')) {
        sv_error("prefix: '%s' must be a plain file name prefix", cfg->prefix);
        goto done;
    }
    if (ov && ov->device && sv_cfg_parse_device_list(ov->device, &cfg->device, 1, &one)) {
        sv_error_prefix("--device: ");
        goto done;
    }
    cfg->dry_run = ov && ov->dry_run;
    rc = 0;
done:
    cJSON_Delete(root);
    if (rc) {
        sv_error_prefix("%s: ", file);
        sv_synth_config_free(cfg);   /* a failed load owns nothing */
    }
    return rc;
}

void sv_synth_config_free(sv_synth_config *cfg)
{
    free(cfg->file);
    free(cfg->dir);
    free(cfg->output.folder);
    free(cfg->prefix);
    free(cfg->light_scale);
    memset(cfg, 0, sizeof *cfg);
}
