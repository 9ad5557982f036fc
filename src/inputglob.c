/* inputglob.c: a pattern's files, in natural name order. */
#include "inputglob.h"
#include "msg.h"

#include <errno.h>
#include <glob.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

int sv_natural_compare(const char *a, const char *b)
{
    while (*a && *b) {
        if (is_digit(*a) && is_digit(*b)) {
            const char *a0 = a, *b0 = b, *ae, *be;
            while (*a == '0')
                a++;
            while (*b == '0')
                b++;
            for (ae = a; is_digit(*ae); ae++)
                ;
            for (be = b; is_digit(*be); be++)
                ;
            /* without leading zeros, the longer run is the larger number */
            if (ae - a != be - b)
                return ae - a < be - b ? -1 : 1;
            int c = memcmp(a, b, (size_t)(ae - a));
            if (c)
                return c;
            if (a - a0 != b - b0)
                return a - a0 < b - b0 ? -1 : 1;
            a = ae;
            b = be;
            continue;
        }
        if (*a != *b)
            return (unsigned char)*a < (unsigned char)*b ? -1 : 1;
        a++;
        b++;
    }
    return (unsigned char)*a - (unsigned char)*b;
}

static int by_name(const void *x, const void *y)
{
    return sv_natural_compare(*(char *const *)x, *(char *const *)y);
}

/* glob(3)'s error callback: a folder on the way that cannot be read */
static int on_error(const char *path, int err)
{
    sv_error("'%s': %s", path, strerror(err));
    return 1;
}

int sv_input_glob(const char *pattern, char ***names, size_t *count)
{
    glob_t g;
    *names = NULL;
    *count = 0;
    int rc = glob(pattern, GLOB_ERR | GLOB_NOSORT, on_error, &g);
    if (rc == GLOB_NOMATCH) {
        globfree(&g);
        return 0;
    }
    if (rc == GLOB_ABORTED) {
        globfree(&g);
        return sv_error_prefix("pattern '%s': ", pattern);
    }
    if (rc != 0) {
        globfree(&g);
        return sv_error("pattern '%s': out of memory", pattern);
    }
    char **out = calloc(g.gl_pathc ? g.gl_pathc : 1, sizeof *out);
    size_t n = 0;
    if (!out) {
        globfree(&g);
        return sv_error("out of memory");
    }
    for (size_t i = 0; i < g.gl_pathc; i++) {
        struct stat st;
        /* folders matched by the pattern are no photographs */
        if (stat(g.gl_pathv[i], &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (!(out[n] = strdup(g.gl_pathv[i]))) {
            globfree(&g);
            sv_input_glob_free(out, n);
            return sv_error("out of memory");
        }
        n++;
    }
    globfree(&g);
    qsort(out, n, sizeof *out, by_name);
    *names = out;
    *count = n;
    return 0;
}

void sv_input_glob_free(char **names, size_t count)
{
    for (size_t i = 0; names && i < count; i++)
        free(names[i]);
    free(names);
}
