/* configparts.c: the parts of a run configuration that fit and synth
 * configurations share (docs/config.md): device selections, rings, the
 * output folder, tiles, near lights and camera, the file's own folder, and
 * --set (configparts.h). */
#include "configparts.h"
#include "cfgset.h"
#include "jsonv.h"
#include "msg.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

const char *const sv_distribution_names[] = {"ggx", "beckmann", "exppow", NULL};
const char *const sv_scene_names[] = {"uniform", "stripes", "disc", "tilted", "population",
                                       "extremes", "texture", NULL};
const char *const sv_transfer_names[] = {"linear", "srgb", NULL};
const char *const sv_motion_names[] = {"translation", "euclidean", "affine", "homography", NULL};

char *sv_cfg_join_path(const char *dir, const char *path)
{
    size_t n = strlen(dir) + strlen(path) + 2;
    char *out = malloc(n);
    if (!out)
        return NULL;
    if (path[0] == '/' || !dir[0] || !strcmp(dir, "."))
        snprintf(out, n, "%s", path);
    else
        snprintf(out, n, "%s/%s", dir, path);
    return out;
}

static char *dir_of(const char *file)
{
    const char *slash = strrchr(file, '/');
    char *d;
    if (!slash)
        return strdup(".");
    if (slash == file)
        return strdup("/");
    d = strndup(file, (size_t)(slash - file));
    return d;
}

int sv_device_sel_parse(const char *text, sv_device_sel *sel)
{
    const char *c;
    memset(sel, 0, sizeof *sel);
    if (!text || !text[0])
        return sv_error("empty device selection");
    for (c = text; *c && isdigit((unsigned char)*c); c++)
        ;
    if (!*c) {
        sel->kind = SV_DEVSEL_INDEX;
        sel->index = atoi(text);
        return 0;
    }
    if (strlen(text) >= sizeof sel->text)
        return sv_error("device name '%s' is too long", text);
    if (!strcasecmp(text, "default")) {
        sel->kind = SV_DEVSEL_DEFAULT;
    } else if (!strcasecmp(text, "cpu") || !strcasecmp(text, "gpu") ||
               !strcasecmp(text, "accelerator")) {
        sel->kind = SV_DEVSEL_TYPE;
    } else {
        sel->kind = SV_DEVSEL_NAME;
    }
    snprintf(sel->text, sizeof sel->text, "%s", text);
    return 0;
}

/* One device selection: an index, a string, or an object. */
static int parse_device_value(const cJSON *v, sv_device_sel *sel)
{
    static const char *const keys[] = {"index", "name", "type", NULL};
    static const char *const types[] = {"cpu", "gpu", "accelerator", "default", NULL};
    memset(sel, 0, sizeof *sel);
    if (cJSON_IsNumber(v)) {
        if (v->valuedouble < 0 || v->valuedouble != floor(v->valuedouble))
            return sv_error("device: %g is not a device index (see `svbrdf devices`)",
                            v->valuedouble);
        sel->kind = SV_DEVSEL_INDEX;
        sel->index = (int)v->valuedouble;
        return 0;
    }
    if (cJSON_IsString(v))
        return sv_device_sel_parse(v->valuestring, sel) ? sv_error_prefix("device: ") : 0;
    if (cJSON_IsObject(v)) {
        int n = cJSON_GetArraySize(v), t;
        char *s = NULL;
        if (sv_jkeys(v, "device", keys))
            return -1;
        if (n != 1)
            return sv_error("device: give exactly one of index, name, type");
        if (cJSON_GetObjectItemCaseSensitive(v, "index")) {
            sel->kind = SV_DEVSEL_INDEX;
            return sv_jint(v, "device", "index", 0, 0, 1 << 20, &sel->index);
        }
        if (cJSON_GetObjectItemCaseSensitive(v, "type")) {
            if (sv_jenum(v, "device", "type", types, 3, &t))
                return -1;
            sel->kind = t == 3 ? SV_DEVSEL_DEFAULT : SV_DEVSEL_TYPE;
            snprintf(sel->text, sizeof sel->text, "%s", types[t]);
            return 0;
        }
        if (sv_jstring(v, "device", "name", NULL, &s))
            return -1;
        sel->kind = SV_DEVSEL_NAME;
        snprintf(sel->text, sizeof sel->text, "%s", s);
        free(s);
        return 0;
    }
    return sv_error("device: expected an index, a name or type string, or an object, got %s",
                    sv_jtype(v));
}

/* "device": one selection, or (fit only: max > 1) an array of them, whose
 * devices then share every band's tiles (docs/fit.md, "Several devices"). */
int sv_cfg_parse_device(const cJSON *root, sv_device_sel *sels, int max, int *n)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(root, "device"), *it;
    char p[SV_JPATH];
    int i = 0;
    memset(sels, 0, sizeof *sels);
    *n = 1;
    if (!v)
        return 0;
    if (!cJSON_IsArray(v))
        return parse_device_value(v, sels);
    if (max == 1)
        return sv_error("device: one device, not an array (only a fit shares its work among devices)");
    if (cJSON_GetArraySize(v) < 1 || cJSON_GetArraySize(v) > max)
        return sv_error("device: an array of 1 to %d devices, got %d", max, cJSON_GetArraySize(v));
    cJSON_ArrayForEach(it, v) {
        sv_jpath_index(p, "device", i);
        if (parse_device_value(it, &sels[i]))
            return sv_error_prefix("%s: ", p);
        i++;
    }
    *n = i;
    return 0;
}

/* --device A[,B...]: a comma-separated list of selections (fit), or one. */
int sv_cfg_parse_device_list(const char *text, sv_device_sel *sels, int max, int *n)
{
    char buf[256];
    const char *s = text;
    *n = 0;
    for (;;) {
        const char *comma = strchr(s, ',');
        size_t len = comma ? (size_t)(comma - s) : strlen(s);
        if (*n == max)
            return max == 1 ? sv_error("one device only (a list of devices is for fit)")
                            : sv_error("at most %d devices", max);
        if (len >= sizeof buf)
            return sv_error("device name too long");
        memcpy(buf, s, len);
        buf[len] = '\0';
        if (sv_device_sel_parse(buf, &sels[(*n)++]))
            return -1;
        if (!comma)
            return 0;
        s = comma + 1;
    }
}


/* rings[i].azimuths: each image's light azimuth as measured (svbrdf rig
 * prints them), degrees, instead of phi0 + sense 360 j / n; n of them, no
 * two lights in one direction. */
static int parse_azimuths(const cJSON *ring, const char *p, sv_ring *r)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(ring, "azimuths"), *it;
    char q[SV_JPATH];
    int j = 0;
    r->measured = 0;
    if (!a)
        return 0;
    if (cJSON_GetObjectItemCaseSensitive(ring, "phi0") || cJSON_GetObjectItemCaseSensitive(ring, "sense"))
        return sv_error("%s: \"azimuths\" gives every light's azimuth, so \"phi0\" and \"sense\" would "
                        "not be used: give one or the other", p);
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != r->n)
        return sv_error("%s.azimuths: expected an array of %d numbers (degrees, one per image of the ring), "
                        "got %s", p, r->n,
                        cJSON_IsArray(a) ? "an array of another length" : sv_jtype(a));
    cJSON_ArrayForEach(it, a) {
        snprintf(q, sizeof q, "%s.azimuths[%d]", p, j);
        if (!cJSON_IsNumber(it) || !(it->valuedouble >= -360 && it->valuedouble <= 360))
            return sv_error("%s: expected a number of degrees in [-360, 360], got %s", q,
                            cJSON_IsNumber(it) ? "a number out of range" : sv_jtype(it));
        r->azimuth[j++] = it->valuedouble * DEG;
    }
    for (int k = 0; k < r->n; k++)
        for (int l = k + 1; l < r->n; l++) {
            double d = fabs(remainder(r->azimuth[k] - r->azimuth[l], 2 * M_PI));
            if (d < 0.1 * DEG)
                return sv_error("%s.azimuths: images %d and %d are lit from the same azimuth (%.2f and "
                                "%.2f degrees): a ring's lights turn around it", p, k, l,
                                r->azimuth[k] / DEG, r->azimuth[l] / DEG);
        }
    r->measured = 1;
    return 0;
}

/* rings[i].elevations: each image's light elevation as measured, degrees;
 * n of them. The ring's theta_i, where it is left out, is their mean (the
 * report's curves take it; docs/config.md). */
static int parse_elevations(const cJSON *ring, const char *p, sv_ring *r)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(ring, "elevations"), *it;
    char q[SV_JPATH];
    int j = 0;
    double sum = 0;
    r->elevated = 0;
    if (!a)
        return 0;
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != r->n)
        return sv_error("%s.elevations: expected an array of %d numbers (degrees, one per image of the "
                        "ring), got %s", p, r->n, cJSON_IsArray(a) ? "an array of another length" : sv_jtype(a));
    cJSON_ArrayForEach(it, a) {
        snprintf(q, sizeof q, "%s.elevations[%d]", p, j);
        if (!cJSON_IsNumber(it) || !(it->valuedouble >= 1 && it->valuedouble <= 85))
            return sv_error("%s: expected a number of degrees in [1, 85], got %s", q,
                            cJSON_IsNumber(it) ? "a number out of range" : sv_jtype(it));
        r->elevation[j++] = it->valuedouble * DEG;
        sum += it->valuedouble * DEG;
    }
    if (!cJSON_GetObjectItemCaseSensitive(ring, "theta_i"))
        r->theta_i = sum / r->n;
    r->elevated = 1;
    return 0;
}

int sv_cfg_parse_rings(const cJSON *root, sv_ring *rings, int *nrings)
{
    static const char *const keys[] = {"theta_i", "n", "phi0", "sense", "azimuths", "elevations", NULL};
    const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "rings");
    char p[SV_JPATH];
    int i = 0;
    const cJSON *it;
    if (!arr)
        return sv_error("rings: missing (the light geometry: a list of {theta_i, n, phi0, sense})");
    if (!cJSON_IsArray(arr))
        return sv_error("rings: expected an array, got %s", sv_jtype(arr));
    *nrings = cJSON_GetArraySize(arr);
    if (*nrings < 1 || *nrings > SV_MAX_RINGS)
        return sv_error("rings: %d rings, expected 1 to %d", *nrings, SV_MAX_RINGS);
    cJSON_ArrayForEach(it, arr) {
        double deg;
        sv_ring *r = &rings[i];
        sv_jpath_index(p, "rings", i);
        if (sv_jkeys(it, p, keys))
            return -1;
        int listed = cJSON_GetObjectItemCaseSensitive(it, "elevations") != NULL;
        if (!cJSON_GetObjectItemCaseSensitive(it, "theta_i") && !listed)
            return sv_error("%s.theta_i: missing (light elevation from the normal, degrees)", p);
        if (!cJSON_GetObjectItemCaseSensitive(it, "n"))
            return sv_error("%s.n: missing (number of images in the ring)", p);
        if (sv_jnumber(it, p, "theta_i", 45, 1, 85, &deg))
            return -1;
        r->theta_i = deg * DEG;
        if (sv_jint(it, p, "n", 0, 1, SV_MAX_RING_IMAGES, &r->n))
            return -1;
        if (r->n < SV_MIN_RING_N)
            return sv_error("%s.n: a ring of %d image%s is too few: at least %d are needed (below, "
                            "its second harmonic, which gives the anisotropy axis, is not measured)",
                            p, r->n, r->n == 1 ? "" : "s", SV_MIN_RING_N);
        if (parse_elevations(it, p, r))
            return -1;
        if (sv_jnumber(it, p, "phi0", 0, -360, 360, &deg))
            return -1;
        r->phi0 = deg * DEG;
        if (sv_jint(it, p, "sense", 1, -1, 1, &r->sense))
            return -1;
        if (r->sense == 0)
            return sv_error("%s.sense: must be 1 (counter-clockwise) or -1 (clockwise)", p);
        if (parse_azimuths(it, p, r))
            return -1;
        i++;
    }
    return 0;
}

int sv_cfg_parse_output(const cJSON *root, const char *dir, const char *def, const char *cli_out,
                        int is_fit, sv_output *out)
{
    static const char *const keys[] = {"folder", "formats", NULL};
    static const char *const fit_keys[] = {"folder", "formats", "report", NULL};
    static const char *const fmts[] = {"exr", "png", NULL};
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(root, "output");
    char *folder = NULL;
    out->formats = SV_FORMAT_EXR | SV_FORMAT_PNG;
    if (o) {
        const cJSON *f;
        if (sv_jkeys(o, "output", is_fit ? fit_keys : keys) || sv_jbool(o, "output", "report", 0, &out->report) ||
            sv_jstring(o, "output", "folder", def, &folder))
            return -1;
        f = cJSON_GetObjectItemCaseSensitive(o, "formats");
        if (f) {
            const cJSON *it;
            int i = 0;
            char p[SV_JPATH];
            if (!cJSON_IsArray(f) || cJSON_GetArraySize(f) == 0) {
                free(folder);
                return sv_error("output.formats: expected a non-empty array of \"exr\", \"png\"");
            }
            out->formats = 0;
            cJSON_ArrayForEach(it, f) {
                int k = -1;
                sv_jpath_index(p, "output.formats", i++);
                for (int j = 0; fmts[j] && cJSON_IsString(it); j++)
                    if (!strcmp(it->valuestring, fmts[j]))
                        k = j;
                if (k < 0) {
                    free(folder);
                    return sv_error("%s: expected \"exr\" or \"png\", got %s", p,
                                    cJSON_IsString(it) ? it->valuestring : sv_jtype(it));
                }
                out->formats |= 1 << k;
            }
        }
    } else if (!(folder = strdup(def))) {
        return sv_error("out of memory");
    }
    if (out->report && !(out->formats & SV_FORMAT_EXR)) {
        free(folder);
        return sv_error("output.report: the report reads the maps' EXR files: put \"exr\" in output.formats");
    }
    if (cli_out) {
        free(folder);
        out->folder = strdup(cli_out);
    } else {
        out->folder = sv_cfg_join_path(dir, folder);
        free(folder);
    }
    return out->folder ? 0 : sv_error("out of memory");
}

/* tile.rows; def 0 means "chosen from the memory limit" (fit). */
int sv_cfg_parse_tile(const cJSON *root, int cli_rows, int def, int *rows)
{
    static const char *const keys[] = {"rows", NULL};
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(root, "tile");
    *rows = def;
    if (t && (sv_jkeys(t, "tile", keys) || sv_jint(t, "tile", "rows", def, 1, 65536, rows)))
        return -1;
    if (cli_rows > 0)
        *rows = cli_rows;
    return 0;
}

/* fit.precision and synth's precision: 1 is double (docs/fit.md, "Precision") */
const char *const sv_cfg_precisions[] = {"single", "double", NULL};

/* A distance in image widths, KEY: 0 (MODEL.md's distant light or view,
 * FAR names it), or at least LEAST (nearer, it WHAT). */
static int parse_distance(const cJSON *root, const char *key, double least, const char *what,
                          const char *far, double *d)
{
    if (sv_jnumber(root, "", key, 0, 0, 1e6, d))
        return -1;
    if (*d > 0 && *d < least)
        return sv_error("%s: %g image widths %s: at least %g (or 0, %s)", key, *d, what, least, far);
    return 0;
}

/* light_distance: a light nearer than one image width would stand over
 * the sample. */
int sv_cfg_parse_light_distance(const cJSON *root, double *d)
{
    return parse_distance(root, "light_distance", 1, "puts the lights over the sample", "the distant light", d);
}

/* camera_distance: a view wider than 90 degrees across is no capture's. */
int sv_cfg_parse_camera_distance(const cJSON *root, double *d)
{
    return parse_distance(root, "camera_distance", 0.5, "sees the images over more than 90 degrees",
                          "the distant view", d);
}

/* light_centre: [x, y], where the rig's axis meets the sample, in the
 * images' pixel coordinates (x right, y down from the top-left corner);
 * absent or null: NaN, the images' centre, which needs the images' size
 * (nearlight.h sv_near_centre checks it against them).  Near lights
 * stand around it and a flat field is taken as 1 there; where neither is
 * (UNUSED names what is missing), a warning says it goes unused, so that
 * trying a capture as distant (--set light_distance=0) needs no second
 * change. */
int sv_cfg_parse_light_centre(const cJSON *root, const char *unused, double c[2])
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, "light_centre");
    c[0] = c[1] = NAN;
    if (!a || cJSON_IsNull(a))   /* null too (--set light_centre=null): the images' centre */
        return 0;
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 2) {
        char what[48];
        if (cJSON_IsArray(a))
            snprintf(what, sizeof what, "an array of %d", cJSON_GetArraySize(a));
        else
            snprintf(what, sizeof what, "%s", sv_jtype(a));
        return sv_error("light_centre: expected [x, y], the rig's axis in pixels (x right, y down from the "
                        "images' top-left corner), not %s", what);
    }
    for (int k = 0; k < 2; k++) {
        const cJSON *v = cJSON_GetArrayItem(a, k);
        if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || fabs(v->valuedouble) > 1e7)
            return sv_error("light_centre[%d]: expected a number of pixels, not %s", k, sv_jtype(v));
        c[k] = v->valuedouble;
    }
    if (unused) {
        sv_warn("light_centre: not used: %s\n", unused);
        c[0] = c[1] = NAN;
    }
    return 0;
}

int sv_cfg_other_command(const cJSON *root, const char *command)
{
    int inputs = cJSON_HasObjectItem(root, "inputs"), scene = cJSON_HasObjectItem(root, "scene");
    if (!strcmp(command, "fit") && scene && !inputs)
        return sv_error("a configuration of svbrdf synth (it has \"scene\" and no \"inputs\"): "
                        "`svbrdf synth` renders its capture, and writes the fit.json that fits it");
    if (!strcmp(command, "synth") && inputs && !scene)
        return sv_error("a configuration of svbrdf fit (it has \"inputs\"): `svbrdf fit` fits it; "
                        "svbrdf synth takes a scene (docs/synth.md)");
    return 0;
}

int sv_cfg_load_root(const char *file, cJSON **root, char **file_out, char **dir_out)
{
    if (sv_jload(file, root))
        return -1;
    *file_out = strdup(file);
    *dir_out = dir_of(file);
    return (*file_out && *dir_out) ? 0 : sv_error("out of memory");
}

/* The --set of OV applied to ROOT (src/cfgset.h: the checks that follow
 * see the result), and copies of them kept for the run's key and
 * maps.json where SETS is not NULL */
int sv_cfg_apply_sets(const sv_overrides *ov, cJSON *root, char ***sets, int *nsets)
{
    if (!ov || ov->nsets == 0)
        return 0;
    if (sv_cfgset_apply(root, ov->sets, ov->nsets))
        return -1;
    if (!sets)
        return 0;
    if (!(*sets = calloc((size_t)ov->nsets, sizeof **sets)))
        return sv_error("out of memory");
    for (*nsets = 0; *nsets < ov->nsets; (*nsets)++)
        if (!((*sets)[*nsets] = strdup(ov->sets[*nsets])))
            return sv_error("out of memory");
    return 0;
}
