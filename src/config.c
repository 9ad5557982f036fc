/* config.c: JSON run configurations -> typed structs (docs/config.md). */
#include "config.h"
#include "cfgset.h"
#include "jsonv.h"
#include "inputglob.h"
#include "msg.h"
#include "nearlight.h"
#include "pageref.h"
#include "tiffhead.h"
#include "../kernels/params.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

const char *const sv_distribution_names[] = {"ggx", "beckmann", "exppow", NULL};
const char *const sv_scene_names[] = {"uniform", "stripes", "disc", "tilted", "population",
                                       "extremes", "texture", NULL};
const char *const sv_transfer_names[] = {"linear", "srgb", NULL};
const char *const sv_motion_names[] = {"translation", "euclidean", "affine", "homography", NULL};

#define DEG (M_PI / 180.0)

static char *join_path(const char *dir, const char *path)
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
static int parse_device(const cJSON *root, sv_device_sel *sels, int max, int *n)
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
static int parse_device_list(const char *text, sv_device_sel *sels, int max, int *n)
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

static int parse_rings(const cJSON *root, sv_ring *rings, int *nrings)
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

static int parse_output(const cJSON *root, const char *dir, const char *def, const char *cli_out,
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
        out->folder = join_path(dir, folder);
        free(folder);
    }
    return out->folder ? 0 : sv_error("out of memory");
}

/* tile.rows; def 0 means "chosen from the memory limit" (fit). */
static int parse_tile(const cJSON *root, int cli_rows, int def, int *rows)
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

/* A list of images as a configuration names them (inputs, flat_field.inputs):
 * resolved paths, and how a stack gave them (1, 2 where "count" or "first"
 * chose its pages). Owned by the configuration whether or not the parse
 * succeeded. */
typedef struct {
    char **names;
    int n, stack;
} image_list;

/* A printf pattern with exactly one integer conversion ("img_%02d.png"). */
static int check_pattern(const char *pat, const char *key)
{
    int conversions = 0;
    for (const char *c = pat; *c; c++) {
        if (*c != '%')
            continue;
        c++;
        if (*c == '%')
            continue;
        if (*c == '0')
            c++;
        while (isdigit((unsigned char)*c))
            c++;
        if (*c != 'd' && *c != 'i' && *c != 'u')
            return sv_error("%s.pattern: '%s' must hold one integer conversion such as %%02d "
                            "and no other %% directive", key, pat);
        conversions++;
    }
    if (conversions != 1)
        return sv_error("%s.pattern: '%s' has %d integer conversions, expected exactly one", key,
                        pat, conversions);
    return 0;
}

/* {"stack": FILE, "count", "first"}: pages first .. first + count - 1 of a
 * multi-page TIFF as the photographs; COUNT defaults to TOTAL (the rings'
 * images less the missing). */
static int parse_stack(const cJSON *in, const char *key, int total, const char *dir, image_list *out)
{
    char *stack = NULL, *path = NULL;
    int count, first;
    if (sv_jint(in, key, "count", total, 1, SV_MAX_IMAGES, &count) ||
        sv_jint(in, key, "first", 0, 0, SV_PAGE_MAX, &first) ||
        sv_jstring(in, key, "stack", NULL, &stack))
        return -1;
    if (!stack[0]) {
        free(stack);
        return sv_error("%s.stack: expected a file name, got an empty string", key);
    }
    if (first + count - 1 > SV_PAGE_MAX) {
        free(stack);
        return sv_error("%s: pages %d to %d: a stack's pages are read up to page %d", key, first,
                        first + count - 1, SV_PAGE_MAX);
    }
    path = join_path(dir, stack);
    free(stack);
    out->stack = cJSON_GetObjectItemCaseSensitive(in, "count") || cJSON_GetObjectItemCaseSensitive(in, "first")
                     ? 2 : 1;
    out->n = count;
    if (!path || !(out->names = calloc((size_t)count, sizeof *out->names))) {
        free(path);
        return sv_error("out of memory");
    }
    for (int i = 0; i < count; i++)
        if (!(out->names[i] = sv_page_ref_make(path, first + i))) {
            free(path);
            return -1;
        }
    free(path);
    return 0;
}

/* {"glob": PATTERN}: every file it matches, in natural name order
 * (src/inputglob.h); WANT of them: the rings' TOTAL less the missing. */
static int parse_glob(const cJSON *in, const char *key, int total, int want, const char *dir,
                      image_list *out)
{
    char *pattern = NULL, *path = NULL, **names = NULL;
    size_t n = 0;
    int rc = -1;
    if (cJSON_GetObjectItemCaseSensitive(in, "count") || cJSON_GetObjectItemCaseSensitive(in, "first"))
        return sv_error("%s: a \"glob\" takes no \"count\" or \"first\": it takes every file it "
                        "matches, in name order", key);
    if (sv_jstring(in, key, "glob", NULL, &pattern))
        return -1;
    if (!pattern[0]) {
        sv_error("%s.glob: expected a pattern such as \"photos/*.tif\", got an empty string", key);
        goto done;
    }
    if (!(path = join_path(dir, pattern))) {
        sv_error("out of memory");
        goto done;
    }
    if (sv_input_glob(path, &names, &n)) {
        sv_error_prefix("%s.glob: ", key);
        goto done;
    }
    if (n == 0) {
        sv_error("%s.glob: '%s' matches no file", key, path);
        goto done;
    }
    if (n != (size_t)want) {
        sv_error("%s.glob: '%s' matches %zu file%s (from '%s' to '%s' in name order), but the rings "
                 "hold %d (sum of rings[].n%s): narrow the pattern, or list the files", key, path, n,
                 n == 1 ? "" : "s", names[0], names[n - 1], want, want < total ? ", less the missing" : "");
        goto done;
    }
    out->names = names;
    out->n = (int)n;
    names = NULL;
    rc = 0;
done:
    sv_input_glob_free(names, n);
    free(path);
    free(pattern);
    return rc;
}

/* "missing": [k, ...] in an object form of KEY: the rings' images (0
 * based, ring by ring) with no photograph, set in MISSING; their count, or
 * -1. */
static int parse_missing(const cJSON *in, const char *key, uint8_t *missing)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(in, "missing"), *it;
    char p[SV_JPATH];
    int n = 0, i = 0;
    if (!m)
        return 0;
    if (!cJSON_IsArray(m))
        return sv_error("%s.missing: expected an array of image indices, got %s", key, sv_jtype(m));
    cJSON_ArrayForEach(it, m) {
        snprintf(p, sizeof p, "%s.missing[%d]", key, i++);
        if (!cJSON_IsNumber(it) || !(it->valuedouble >= 0 && it->valuedouble < SV_MAX_IMAGES) ||
            it->valuedouble != (double)(int)it->valuedouble)   /* range first: no cast out of int's */
            return cJSON_IsNumber(it) ? sv_error("%s: expected an image index 0 to %d, got %g", p,
                                                 SV_MAX_IMAGES - 1, it->valuedouble)
                                      : sv_error("%s: expected an image index 0 to %d, got %s", p,
                                                 SV_MAX_IMAGES - 1, sv_jtype(it));
        if (missing[it->valueint])
            return sv_error("%s: image %d is named twice", p, it->valueint);
        missing[it->valueint] = 1;
        n++;
    }
    return n;
}

/* A missing index at or beyond SLOTS (what WHAT names, "the rings hold"):
 * -1 with a message naming the first, else 0. */
static int missing_beyond(const char *key, const uint8_t *missing, int slots, const char *what)
{
    for (int i = slots; i < SV_MAX_IMAGES; i++)
        if (missing[i])
            return sv_error("%s.missing: image %d, but %s %d (0 to %d)", key, i, what, slots, slots - 1);
    return 0;
}

/* OUT's names, those of the shots that exist, moved to their slots: the
 * NMISSING slots of MISSING left NULL. */
static int spread_over_slots(const char *key, const uint8_t *missing, int nmissing, image_list *out)
{
    int slots = out->n + nmissing, j = 0;
    if (slots > SV_MAX_IMAGES)
        return sv_error("%s: %d images and %d missing, more than a capture's %d", key, out->n, nmissing,
                        SV_MAX_IMAGES);
    if (missing_beyond(key, missing, slots, "the rings hold"))
        return -1;
    if (nmissing == 0)
        return 0;
    char **names = calloc((size_t)slots, sizeof *names);
    if (!names)
        return sv_error("out of memory");
    for (int i = 0; i < slots; i++)
        names[i] = missing[i] ? NULL : out->names[j++];
    free(out->names);
    out->names = names;
    out->n = slots;
    return 0;
}

/* A list of files, {pattern, count, first}, {glob} or {stack} under KEY
 * (in: its value, not NULL); a stack's pages default to the rings' TOTAL. */
static int parse_image_list(const cJSON *in, const char *key, int total, const char *dir, image_list *out)
{
    static const char *const keys[] = {"pattern", "stack", "glob", "count", "first", "step", "missing", NULL};
    char p[SV_JPATH];
    if (cJSON_IsArray(in)) {
        const cJSON *it;
        int i = 0;
        out->n = cJSON_GetArraySize(in);
        if (out->n < 1 || out->n > SV_MAX_IMAGES)
            return sv_error("%s: %d files, expected 1 to %d", key, out->n, SV_MAX_IMAGES);
        if (!(out->names = calloc((size_t)out->n, sizeof *out->names)))
            return sv_error("out of memory");
        cJSON_ArrayForEach(it, in) {
            sv_jpath_index(p, key, i);
            if (cJSON_IsNull(it)) {   /* a shot not taken, or not to be used */
                out->names[i++] = NULL;
                continue;
            }
            if (!cJSON_IsString(it) || !it->valuestring[0])
                return sv_error("%s: expected a file name, or null for a missing shot, got %s", p,
                                sv_jtype(it));
            if (!(out->names[i++] = join_path(dir, it->valuestring)))
                return sv_error("out of memory");
        }
        return 0;
    }
    if (cJSON_IsObject(in)) {
        char *pattern = NULL;
        int count, first, step;
        if (sv_jkeys(in, key, keys))
            return -1;
        int has_stack = cJSON_GetObjectItemCaseSensitive(in, "stack") != NULL;
        int has_glob = cJSON_GetObjectItemCaseSensitive(in, "glob") != NULL;
        if (has_stack + has_glob + (cJSON_GetObjectItemCaseSensitive(in, "pattern") != NULL) != 1)
            return sv_error("%s: an object names the images by a \"pattern\" (with \"count\"), a "
                            "\"glob\", or as the pages of a TIFF \"stack\": one of the three", key);
        uint8_t missing[SV_MAX_IMAGES] = {0};
        int nmissing = parse_missing(in, key, missing);
        if (nmissing < 0)
            return -1;
        if ((has_stack || has_glob) && cJSON_GetObjectItemCaseSensitive(in, "step"))
            return sv_error("%s.step: for a \"pattern\" only (a glob takes every file it matches, a "
                            "stack every page)", key);
        if (has_stack || has_glob) {
            /* the files or pages name the shots that exist, in order */
            if (nmissing >= total)
                return sv_error("%s.missing: %d of the rings' %d images, leaving none to read", key,
                                nmissing, total);
            if ((has_stack ? parse_stack(in, key, total - nmissing, dir, out)
                           : parse_glob(in, key, total, total - nmissing, dir, out)) ||
                spread_over_slots(key, missing, nmissing, out))
                return -1;
            return 0;
        }
        if (!cJSON_GetObjectItemCaseSensitive(in, "count"))
            return sv_error("%s: a pattern needs both \"pattern\" and \"count\"", key);
        if (sv_jint(in, key, "count", 0, 1, SV_MAX_IMAGES, &count) ||
            sv_jint(in, key, "first", 0, 0, 1000000, &first) ||
            sv_jint(in, key, "step", 1, 1, 1000, &step) ||
            sv_jstring(in, key, "pattern", NULL, &pattern))
            return -1;
        if (check_pattern(pattern, key)) {
            free(pattern);
            return -1;
        }
        out->n = count;
        if (!(out->names = calloc((size_t)count, sizeof *out->names))) {
            free(pattern);
            return sv_error("out of memory");
        }
        if (missing_beyond(key, missing, count, "the pattern names")) {
            free(pattern);
            return -1;
        }
        for (int i = 0; i < count; i++) {
            char name[4096];
            if (missing[i])
                continue;   /* named by the pattern, never read */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
            snprintf(name, sizeof name, pattern, first + i * step);
#pragma GCC diagnostic pop
            if (!(out->names[i] = join_path(dir, name))) {
                free(pattern);
                return sv_error("out of memory");
            }
        }
        free(pattern);
        return 0;
    }
    return sv_error("%s: expected an array of file names or an object {pattern, count}, {glob} or "
                    "{stack}, got %s", key, sv_jtype(in));
}

static int parse_roi(const cJSON *obj, const char *key, const char *path, sv_roi *roi);

/* "flat_field": {"inputs": <as inputs>, "degree": 3, "region": {...}}: a white card under
 * each light (docs/inputs.md, "Flat field") */
static int parse_flat_field(const cJSON *root, int total, sv_fit_config *cfg)
{
    static const char *const keys[] = {"inputs", "degree", "region", NULL};
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(root, "flat_field"), *in;
    image_list l = {NULL, 0, 0};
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
    int rc = parse_image_list(in, "flat_field.inputs", total, cfg->dir, &l);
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
        image_list l = {NULL, 0, 0};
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
        int rc = parse_image_list(in, p, total, cfg->dir, &l);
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
    image_list l = {NULL, 0, 0};
    if (!in)
        return sv_error("inputs: missing (a list of image files, {pattern, count}, {glob} or {stack})");
    int rc = parse_image_list(in, "inputs", total, cfg->dir, &l);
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
    if (!(cfg->mask = join_path(cfg->dir, m->valuestring)))
        return sv_error("out of memory");
    return 0;
}

/* fit.precision and synth's precision: 1 is double (docs/fit.md, "Precision") */
static const char *const precisions[] = {"single", "double", NULL};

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
static int parse_light_distance(const cJSON *root, double *d)
{
    return parse_distance(root, "light_distance", 1, "puts the lights over the sample", "the distant light", d);
}

/* camera_distance: a view wider than 90 degrees across is no capture's. */
static int parse_camera_distance(const cJSON *root, double *d)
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
static int parse_light_centre(const cJSON *root, const char *unused, double c[2])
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

static int parse_fit(const cJSON *root, int one_ring, sv_fit_settings *fs)
{
    static const char *const keys[] = {"stages", "loops", "max_iterations", "tolerance",
                                       "staged_tolerance", "second_start", "retry_residual",
                                       "retry_correlation",
                                       "one_ring_rule", "lanes", "step_budget", "ks_max", "precision", "outliers",
                                       NULL};
    static const char *const stages[] = {"full", "estimate", NULL};
    static const char *const rkeys[] = {"prior", "alpha", "weight", NULL};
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
        sv_jenum(f, "fit", "precision", precisions, 0, &prec) ||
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
        sv_jnumber(r, "fit.one_ring_rule", "alpha", 0.2, 0.01, 1, &fs->prior_alpha) ||
        sv_jnumber(r, "fit.one_ring_rule", "weight", 1, 0, 100, &fs->prior_weight))
        return -1;
    /* the rule fixes what one ring, or several at one elevation, leave
     * free; rings at several elevations need none */
    if (prior == 1 || !one_ring)
        fs->prior_weight = 0;
    return 0;
}

static int load_root(const char *file, cJSON **root, char **file_out, char **dir_out)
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
static int apply_sets(const sv_overrides *ov, cJSON *root, char ***sets, int *nsets)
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
    if (load_root(file, &root, &cfg->file, &cfg->dir))
        return -1; /* the message names the file already */
    if (apply_sets(ov, root, &cfg->sets, &cfg->nsets) || sv_jkeys(root, "", keys) ||
        parse_rings(root, cfg->rings, &cfg->nrings))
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
        sv_jnumber(root, "", "theta_max", 20, 0, 60, &deg) || parse_device(root, cfg->devices, SV_MAX_DEVICES, &cfg->ndevices) ||
        parse_tile(root, ov ? ov->tile_rows : 0, 0, &cfg->tile_rows) ||
        sv_jnumber(root, "", "memory_limit_mb", 2048, 64, 1048576, &cfg->memory_limit_mb) ||
        sv_jnumber(root, "", "device_memory_limit_mb", 0, 0, 1048576, &cfg->device_memory_limit_mb) ||
        parse_output(root, cfg->dir, "maps", ov ? ov->out : NULL, 1, &cfg->output) ||
        parse_light_distance(root, &cfg->light_distance) ||
        parse_light_centre(root, cfg->light_distance > 0 || cfg->flat_field.n ? NULL :
                           "the lights are distant (light_distance 0) and no flat_field is given",
                           cfg->light_centre) ||
        parse_camera_distance(root, &cfg->camera_distance) ||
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
    if (ov && ov->device && parse_device_list(ov->device, cfg->devices, SV_MAX_DEVICES, &cfg->ndevices)) {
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
    if (load_root(file, &root, &cfg->file, &cfg->dir))
        return -1; /* the message names the file already */
    if (apply_sets(ov, root, NULL, NULL) || sv_jkeys(root, "", keys) ||
        sv_jenum(root, "", "scene", sv_scene_names, SV_SCENE_DISC, &cfg->scene) ||
        sv_jint(root, "", "width", 256, 1, 1 << 16, &cfg->width) ||
        sv_jint(root, "", "height", 256, 1, 1 << 16, &cfg->height) ||
        sv_jint(root, "", "channels", 3, 1, 3, &cfg->channels) ||
        sv_jint(root, "", "bit_depth", 16, 8, 32, &cfg->bit_depth) ||
        sv_jenum(root, "", "precision", precisions, 0, &prec) ||
        parse_rings(root, cfg->rings, &cfg->nrings) || parse_light_scale(root, cfg) ||
        sv_jenum(root, "", "distribution", sv_distribution_names, SV_DIST_GGX, &cfg->distribution) ||
        sv_jnumber(root, "", "p", 1.0, 0.2, 3.0, &cfg->exppow_p) ||
        parse_noise(root, &cfg->noise_relative, &cfg->noise_shot) ||
        sv_jint(root, "", "seed", 1, 0, 0x7fffffff, &seed) ||
        sv_jenum(root, "", "transfer", sv_transfer_names, SV_TRANSFER_LINEAR, &cfg->transfer) ||
        sv_jint(root, "", "black_level", 0, 0, 65534, &cfg->black_level) ||
        parse_population(root, &cfg->population) || parse_device(root, &cfg->device, 1, &one) ||
        parse_tile(root, ov ? ov->tile_rows : 0, 64, &cfg->tile_rows) ||
        parse_output(root, cfg->dir, "capture", ov ? ov->out : NULL, 0, &cfg->output) ||
        sv_jstring(root, "", "prefix", "capture", &cfg->prefix) || parse_synth_light(root, cfg) ||
        parse_light_distance(root, &cfg->light_distance) ||
        parse_light_centre(root, cfg->light_distance > 0 ? NULL : "the lights are distant (light_distance 0)",
                           cfg->light_centre) ||
        parse_camera_distance(root, &cfg->camera_distance) ||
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
    if (ov && ov->device && parse_device_list(ov->device, &cfg->device, 1, &one)) {
        sv_error_prefix("--device: ");
        goto done;
    }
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
