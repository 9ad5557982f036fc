/* cfgset.c: `--set PATH=VALUE` applied to a parsed configuration
 * (cfgset.h). The configuration's own checks run afterwards on the
 * result, so a value set here is checked as one written in the file. */
#include "cfgset.h"
#include "msg.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One step of a path: a key, or (is_index) an index into an array. */
typedef struct {
    char key[128];
    int is_index;
    long index;
} step;

enum { MAX_STEPS = 16 };

/* PATH (LEN bytes) into at most MAX_STEPS steps; their number, or -1 */
static int split_path(const char *set, const char *path, size_t len, step *steps)
{
    int n = 0;
    size_t i = 0;
    while (i < len) {
        if (n == MAX_STEPS)
            return sv_error("--set '%s': a path of more than %d steps", set, MAX_STEPS);
        step *s = &steps[n];
        memset(s, 0, sizeof *s);
        if (path[i] == '[') {
            char *end;
            if (n == 0 || !isdigit((unsigned char)path[i + 1]))
                return sv_error("--set '%s': an index is written KEY[N], N a whole number", set);
            s->is_index = 1;
            s->index = strtol(path + i + 1, &end, 10);
            if ((size_t)(end - path) >= len || *end != ']' || s->index > 100000)
                return sv_error("--set '%s': an index is written KEY[N], N a whole number", set);
            i = (size_t)(end - path) + 1;
        } else {
            size_t k = i;
            while (k < len && path[k] != '.' && path[k] != '[')
                k++;
            if (k == i || k - i >= sizeof s->key)
                return sv_error("--set '%s': %s", set, k == i ? "an empty key in the path" : "a key too long");
            memcpy(s->key, path + i, k - i);
            i = k;
        }
        n++;
        if (i < len && path[i] == '.') {
            if (++i == len)
                return sv_error("--set '%s': an empty key in the path", set);
        }
    }
    if (n == 0)
        return sv_error("--set '%s': no key before '='", set);
    return n;
}

/* The path's first K steps, as written, for messages */
static const char *path_prefix(const step *steps, int k, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < k && used < size; i++) {
        int w = steps[i].is_index ? snprintf(buf + used, size - used, "[%ld]", steps[i].index)
                                  : snprintf(buf + used, size - used, "%s%s", i ? "." : "", steps[i].key);
        used += w > 0 ? (size_t)w : 0;
    }
    return buf;
}

/* Puts ITEM at the last step under PARENT (owning ITEM either way). */
static int place(const char *set, cJSON *parent, const step *steps, int n, cJSON *item)
{
    char where[512];
    const step *last = &steps[n - 1];
    if (!last->is_index) {
        if (cJSON_GetObjectItemCaseSensitive(parent, last->key))
            cJSON_ReplaceItemInObjectCaseSensitive(parent, last->key, item);
        else
            cJSON_AddItemToObject(parent, last->key, item);
        return 0;
    }
    int size = cJSON_GetArraySize(parent);
    if (last->index < size) {
        cJSON_ReplaceItemInArray(parent, (int)last->index, item);
        return 0;
    }
    if (last->index == size) {
        cJSON_AddItemToArray(parent, item);
        return 0;
    }
    cJSON_Delete(item);
    return sv_error("--set '%s': %s holds %d item%s: an index up to %d (%d appends)", set,
                    path_prefix(steps, n - 1, where, sizeof where), size, size == 1 ? "" : "s", size, size);
}

static int apply_one(cJSON *root, const char *set)
{
    step steps[MAX_STEPS];
    char where[512];
    const char *eq = strchr(set, '=');
    if (!eq)
        return sv_error("--set '%s': written PATH=VALUE (fit.loops=3, rings[1].theta_i=60)", set);
    int n = split_path(set, set, (size_t)(eq - set), steps);
    if (n < 0)
        return -1;
    cJSON *cur = root;
    for (int i = 0; i < n - 1; i++) {
        const step *s = &steps[i];
        cJSON *next;
        if (s->is_index) {
            if (!cJSON_IsArray(cur))
                return sv_error("--set '%s': %s is not an array", set, path_prefix(steps, i, where, sizeof where));
            if (s->index >= cJSON_GetArraySize(cur))
                return sv_error("--set '%s': %s holds %d item%s", set, path_prefix(steps, i, where, sizeof where),
                                cJSON_GetArraySize(cur), cJSON_GetArraySize(cur) == 1 ? "" : "s");
            next = cJSON_GetArrayItem(cur, (int)s->index);
        } else {
            if (!cJSON_IsObject(cur))
                return sv_error("--set '%s': %s is not an object", set, path_prefix(steps, i, where, sizeof where));
            next = cJSON_GetObjectItemCaseSensitive(cur, s->key);
            /* a missing object on the way is made: fit.loops without "fit" */
            if (!next && !steps[i + 1].is_index && !(next = cJSON_AddObjectToObject(cur, s->key)))
                return sv_error("out of memory");
            if (!next)
                return sv_error("--set '%s': the configuration has no %s", set,
                                path_prefix(steps, i + 1, where, sizeof where));
        }
        cur = next;
    }
    const step *last = &steps[n - 1];
    if (last->is_index ? !cJSON_IsArray(cur) : !cJSON_IsObject(cur))
        return sv_error("--set '%s': %s is not an%s", set, n > 1 ? path_prefix(steps, n - 1, where, sizeof where) : "the configuration",
                        last->is_index ? " array" : " object");
    /* the value: JSON where it parses as JSON, else the text as a string */
    const char *text = eq + 1, *end = NULL;
    cJSON *item = *text ? cJSON_ParseWithOpts(text, &end, 1) : NULL;
    if (!item && !(item = cJSON_CreateString(text)))
        return sv_error("out of memory");
    return place(set, cur, steps, n, item);
}

int sv_cfgset_apply(cJSON *root, const char *const *sets, int n)
{
    for (int i = 0; i < n; i++)
        if (apply_one(root, sets[i]))
            return -1;
    return 0;
}
