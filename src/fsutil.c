/* fsutil.c: output folders and whole-or-nothing small files. */
#include "fsutil.h"
#include "msg.h"
#include "spell.h"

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

const char *sv_shown_path(char *buf, size_t n, const char *path)
{
    char full[PATH_MAX];
    snprintf(buf, n, "%s", realpath(path, full) ? full : path);
    return buf;
}

/* PATH, DIR or one of its parents, made where missing: 0, or -1 naming
 * DIR and, where it is no folder, PATH (as --dry-run's
 * sv_check_output_dir says) */
static int make_folder(const char *dir, const char *path)
{
    struct stat st;
    if (mkdir(path, 0755) != 0 && errno != EEXIST)
        return sv_error("cannot create output folder '%s': %s", path, strerror(errno));
    if (stat(path, &st) == 0 && !S_ISDIR(st.st_mode))
        return sv_error("cannot create output folder '%s': '%s' is not a folder", dir, path);
    return 0;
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
        if (make_folder(dir, path))
            return -1;
        *c = '/';
    }
    if (make_folder(dir, path))
        return -1;
    snprintf(probe, sizeof probe, "%s/.svbrdf-probe-%ld", path, (long)getpid());
    if (!(f = fopen(probe, "wb")))
        return sv_error("output folder '%s' is not writable: %s", path, strerror(errno));
    fclose(f);
    unlink(probe);
    return 0;
}

int sv_check_output_dir(const char *dir)
{
    char path[PATH_MAX];
    struct stat st;
    if (strlen(dir) >= sizeof path)
        return sv_error("output folder name is too long");
    snprintf(path, sizeof path, "%s", dir);
    /* the folder, or the nearest of its parents that exists */
    for (;;) {
        if (stat(path, &st) == 0) {
            if (!S_ISDIR(st.st_mode))
                return sv_error("cannot create output folder '%s': '%s' is not a folder", dir, path);
            if (access(path, W_OK | X_OK) != 0)
                return sv_error("output folder '%s' cannot be made or written: '%s': %s", dir, path,
                                strerror(errno));
            return 0;
        }
        /* not there, or below a file: the parent tells */
        if (errno != ENOENT && errno != ENOTDIR)
            return sv_error("cannot create output folder '%s': '%s': %s", dir, path, strerror(errno));
        char *slash = strrchr(path, '/');
        while (slash && slash > path && slash[1] == '\0') {   /* a trailing slash */
            *slash = '\0';
            slash = strrchr(path, '/');
        }
        if (!slash)
            snprintf(path, sizeof path, ".");
        else if (slash == path)
            path[1] = '\0';
        else
            *slash = '\0';
    }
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

FILE *sv_open_partial(const char *path, char **partial)
{
    FILE *f;
    if (!(*partial = sv_partial_path(path)))
        return NULL;
    if (!(f = fopen(*partial, "wb"))) {
        sv_error("cannot create '%s': %s", *partial, strerror(errno));
        free(*partial);
        *partial = NULL;
    }
    return f;
}

int sv_close_partial(FILE *f, int ok, char *partial, const char *path)
{
    int rc;
    ok &= fclose(f) == 0;
    if (ok) {
        rc = sv_commit_partial(partial, path);
    } else {
        int e = errno;   /* the write's, not the unlink's */
        unlink(partial);
        rc = sv_error("cannot write '%s': %s", partial, strerror(e));
    }
    free(partial);
    return rc;
}

int sv_write_bytes_atomic(const char *path, const void *data, size_t n)
{
    char *tmp;
    FILE *f = sv_open_partial(path, &tmp);
    if (!f)
        return -1;
    return sv_close_partial(f, fwrite(data, 1, n, f) == n && fflush(f) == 0, tmp, path);
}

char *sv_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long n;
    if (!f) {
        int err = errno;
        char hint[4200];
        sv_error("cannot open '%s': %s%s", path, strerror(err), sv_spell_open_hint(path, err, hint, sizeof hint));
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
