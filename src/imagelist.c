/* imagelist.c: a list of images as a configuration names them (inputs,
 * flat_field.inputs, brackets[].inputs; docs/config.md): files, a printf
 * pattern, a glob or a TIFF stack's pages, with the shots left missing. */
#include "configparts.h"
#include "inputglob.h"
#include "jsonv.h"
#include "msg.h"
#include "pageref.h"

#include <ctype.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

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
static int parse_stack(const cJSON *in, const char *key, int total, const char *dir, sv_image_list *out)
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
    path = sv_cfg_join_path(dir, stack);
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
                      sv_image_list *out)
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
    if (!(path = sv_cfg_join_path(dir, pattern))) {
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
static int spread_over_slots(const char *key, const uint8_t *missing, int nmissing, sv_image_list *out)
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
int sv_cfg_parse_image_list(const cJSON *in, const char *key, int total, const char *dir, sv_image_list *out)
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
            if (!(out->names[i++] = sv_cfg_join_path(dir, it->valuestring)))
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
            if (!(out->names[i] = sv_cfg_join_path(dir, name))) {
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
