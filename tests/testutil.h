/* testutil.h: the C tests run in their own folder under $WORKDIR (the build
 * tree, set by the test harness), never in the source tree. */
#ifndef SV_TESTUTIL_H
#define SV_TESTUTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static inline void test_workdir(const char *name)
{
    const char *base = getenv("WORKDIR");
    char path[4096];
    if (!base)
        base = "tests/work";
    mkdir(base, 0755);
    snprintf(path, sizeof path, "%s/%s", base, name);
    mkdir(path, 0755);
    if (chdir(path) != 0) {
        perror(path);
        exit(99);
    }
}

/* A whole small file as a string (malloc'ed), or NULL. */
static inline char *test_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    char *t;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    t = calloc(1, (size_t)n + 1);
    if (t && fread(t, 1, (size_t)n, f) != (size_t)n) {
        free(t);
        t = NULL;
    }
    fclose(f);
    return t;
}

#endif
