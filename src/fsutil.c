/* fsutil.c: output folders and whole-or-nothing small files. */
#include "fsutil.h"
#include "msg.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *sv_join(char *buf, size_t n, const char *dir, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
    return buf;
}

int sv_make_output_dir(const char *dir)
{
    char path[PATH_MAX], probe[PATH_MAX + 32];
    FILE *f;
    if (strlen(dir) >= sizeof path)
        return sv_error("output folder name is too long");
    snprintf(path, sizeof path, "%s", dir);
    for (char *c = path + 1; *c; c++) {
        if (*c != '/')
            continue;
        *c = '\0';
        if (mkdir(path, 0755) != 0 && errno != EEXIST)
            return sv_error("cannot create output folder '%s': %s", path, strerror(errno));
        *c = '/';
    }
    if (mkdir(path, 0755) != 0 && errno != EEXIST)
        return sv_error("cannot create output folder '%s': %s", path, strerror(errno));
    snprintf(probe, sizeof probe, "%s/.svbrdf-probe-%ld", path, (long)getpid());
    if (!(f = fopen(probe, "wb")))
        return sv_error("output folder '%s' is not writable: %s", path, strerror(errno));
    fclose(f);
    unlink(probe);
    return 0;
}

char *sv_partial_path(const char *path)
{
    size_t n = strlen(path) + sizeof ".partial";
    char *partial = malloc(n);
    if (!partial) {
        sv_error("out of memory for the name of '%s'", path);
        return NULL;
    }
    snprintf(partial, n, "%s.partial", path);
    return partial;
}

int sv_commit_partial(const char *partial, const char *path)
{
    if (rename(partial, path) == 0)
        return 0;
    int e = errno;
    unlink(partial);
    return sv_error("cannot rename '%s' to '%s': %s", partial, path, strerror(e));
}

int sv_write_file_atomic(const char *path, const char *text)
{
    return sv_write_bytes_atomic(path, text, strlen(text));
}

int sv_write_bytes_atomic(const char *path, const void *data, size_t n)
{
    char *tmp = sv_partial_path(path);
    FILE *f;
    int ok, rc;
    if (!tmp)
        return -1;
    if (!(f = fopen(tmp, "wb"))) {
        rc = sv_error("cannot create '%s': %s", tmp, strerror(errno));
    } else {
        ok = fwrite(data, 1, n, f) == n;
        ok &= fflush(f) == 0;
        ok &= fclose(f) == 0;
        if (ok) {
            rc = sv_commit_partial(tmp, path);
        } else {
            int e = errno;
            unlink(tmp);
            rc = sv_error("cannot write '%s': %s", tmp, strerror(e));
        }
    }
    free(tmp);
    return rc;
}

char *sv_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long n;
    if (!f) {
        sv_error("cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && n < (1L << 26) &&
        fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)n + 1)) &&
        fread(text, 1, (size_t)n, f) == (size_t)n) {
        text[n] = '\0';
        if (len)
            *len = (size_t)n;
    } else {
        free(text);
        text = NULL;
        sv_error("cannot read '%s'", path);
    }
    fclose(f);
    return text;
}
