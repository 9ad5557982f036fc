/* jsonv.c: strict typed access to JSON run configurations. */
#include "jsonv.h"
#include "msg.h"
#include "spell.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *sv_jpath(char *buf, const char *parent, const char *key)
{
    if (parent && parent[0])
        snprintf(buf, SV_JPATH, "%s.%s", parent, key);
    else
        snprintf(buf, SV_JPATH, "%s", key);
    return buf;
}

const char *sv_jpath_index(char *buf, const char *parent, int i)
{
    snprintf(buf, SV_JPATH, "%s[%d]", parent, i);
    return buf;
}

const char *sv_jtype(const cJSON *v)
{
    if (!v)
        return "nothing";
    if (cJSON_IsNumber(v))
        return "a number";
    if (cJSON_IsString(v))
        return "a string";
    if (cJSON_IsBool(v))
        return "a boolean";
    if (cJSON_IsNull(v))
        return "null";
    if (cJSON_IsArray(v))
        return "an array";
    if (cJSON_IsObject(v))
        return "an object";
    return "an invalid value";
}

int sv_jkeys(const cJSON *obj, const char *path, const char *const *allowed)
{
    const cJSON *it;
    char p[SV_JPATH];
    if (!cJSON_IsObject(obj))
        return sv_error("%s: expected an object, got %s", path[0] ? path : "(top level)",
                        sv_jtype(obj));
    cJSON_ArrayForEach(it, obj) {
        int known = 0;
        const cJSON *other;
        for (int i = 0; allowed[i]; i++)
            if (strcmp(it->string, allowed[i]) == 0)
                known = 1;
        if (!known) {
            char list[1024] = "";
            for (int i = 0; allowed[i]; i++) {
                strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, allowed[i], sizeof list - strlen(list) - 1);
            }
            const char *near = sv_spell_nearest(it->string, allowed);
            if (near)
                return sv_error("%s: unknown key: did you mean \"%s\"? (expected one of: %s)",
                                sv_jpath(p, path, it->string), near, list);
            return sv_error("%s: unknown key (expected one of: %s)", sv_jpath(p, path, it->string),
                            list);
        }
        for (other = obj->child; other != it; other = other->next)
            if (strcmp(other->string, it->string) == 0)
                return sv_error("%s: duplicate key", sv_jpath(p, path, it->string));
    }
    return 0;
}

static int need(const cJSON *v, int ok, const char *path, const char *key, const char *what)
{
    char p[SV_JPATH];
    if (!ok)
        return sv_error("%s: expected %s, got %s", sv_jpath(p, path, key), what, sv_jtype(v));
    return 0;
}

int sv_jnumber(const cJSON *obj, const char *path, const char *key, double def, double lo,
               double hi, double *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    char p[SV_JPATH];
    if (!v) {
        *out = def;
        return 0;
    }
    if (need(v, cJSON_IsNumber(v), path, key, "a number"))
        return -1;
    if (!isfinite(v->valuedouble) || v->valuedouble < lo || v->valuedouble > hi)
        return sv_error("%s: %g is out of range [%g, %g]", sv_jpath(p, path, key), v->valuedouble,
                        lo, hi);
    *out = v->valuedouble;
    return 0;
}

int sv_jint(const cJSON *obj, const char *path, const char *key, int def, int lo, int hi, int *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    char p[SV_JPATH];
    if (!v) {
        *out = def;
        return 0;
    }
    if (need(v, cJSON_IsNumber(v) && v->valuedouble == floor(v->valuedouble), path, key,
             "an integer"))
        return -1;
    if (v->valuedouble < lo || v->valuedouble > hi)
        return sv_error("%s: %g is out of range [%d, %d]", sv_jpath(p, path, key), v->valuedouble,
                        lo, hi);
    *out = (int)v->valuedouble;
    return 0;
}

int sv_jstring(const cJSON *obj, const char *path, const char *key, const char *def, char **out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    const char *s = def;
    char p[SV_JPATH];
    if (v) {
        if (need(v, cJSON_IsString(v), path, key, "a string"))
            return -1;
        s = v->valuestring;
        if (!s[0])
            return sv_error("%s: must not be empty", sv_jpath(p, path, key));
    }
    *out = NULL;
    if (s && !(*out = strdup(s)))
        return sv_error("out of memory");
    return 0;
}

int sv_jenum(const cJSON *obj, const char *path, const char *key, const char *const *names,
             int def, int *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    char p[SV_JPATH], list[512] = "";
    if (!v) {
        *out = def;
        return 0;
    }
    if (need(v, cJSON_IsString(v), path, key, "a string"))
        return -1;
    for (int i = 0; names[i]; i++) {
        if (strcmp(v->valuestring, names[i]) == 0) {
            *out = i;
            return 0;
        }
        strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
        strncat(list, names[i], sizeof list - strlen(list) - 1);
    }
    const char *near = sv_spell_nearest(v->valuestring, names);
    if (near)
        return sv_error("%s: '%s' is not one of: %s (did you mean \"%s\"?)", sv_jpath(p, path, key),
                        v->valuestring, list, near);
    return sv_error("%s: '%s' is not one of: %s", sv_jpath(p, path, key), v->valuestring, list);
}

int sv_jbool(const cJSON *obj, const char *path, const char *key, int def, int *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) {
        *out = def;
        return 0;
    }
    if (need(v, cJSON_IsBool(v), path, key, "true or false"))
        return -1;
    *out = cJSON_IsTrue(v);
    return 0;
}

int sv_jrange(const cJSON *obj, const char *path, const char *key, const double def[2],
              double min, double max, double out[2])
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    char p[SV_JPATH];
    sv_jpath(p, path, key);
    if (!v) {
        out[0] = def[0];
        out[1] = def[1];
        return 0;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2 ||
        !cJSON_IsNumber(cJSON_GetArrayItem(v, 0)) || !cJSON_IsNumber(cJSON_GetArrayItem(v, 1)))
        return sv_error("%s: expected [low, high], two numbers", p);
    out[0] = cJSON_GetArrayItem(v, 0)->valuedouble;
    out[1] = cJSON_GetArrayItem(v, 1)->valuedouble;
    if (out[0] < min || out[1] > max || out[0] > out[1])
        return sv_error("%s: [%g, %g] must satisfy %g <= low <= high <= %g", p, out[0], out[1], min,
                        max);
    return 0;
}

int sv_jload(const char *file, cJSON **out)
{
    FILE *f = fopen(file, "rb");
    char *text = NULL;
    long size;
    const char *end = NULL;
    int rc = -1;
    *out = NULL;
    if (!f) {
        int err = errno;
        char hint[4200];
        return sv_error("%s: cannot open: %s%s", file, strerror(err), sv_spell_open_hint(file, err, hint, sizeof hint));
    }
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        sv_error("%s: cannot read: %s", file, strerror(errno));
        goto done;
    }
    if (size > (1 << 24)) {
        sv_error("%s: %ld bytes is too large for a run configuration", file, size);
        goto done;
    }
    if (!(text = malloc((size_t)size + 1))) {
        sv_error("out of memory");
        goto done;
    }
    if (fread(text, 1, (size_t)size, f) != (size_t)size) {
        sv_error("%s: cannot read: %s", file, strerror(errno));
        goto done;
    }
    text[size] = '\0';
    *out = cJSON_ParseWithOpts(text, &end, 1);
    if (!*out) {
        int line = 1, col = 1;
        const char *at = end ? end : text;
        for (const char *c = text; c < at && *c; c++) {
            if (*c == '\n') {
                line++;
                col = 1;
            } else {
                col++;
            }
        }
        sv_error("%s:%d:%d: not valid JSON", file, line, col);
        goto done;
    }
    rc = 0;
done:
    free(text);
    fclose(f);
    return rc;
}
