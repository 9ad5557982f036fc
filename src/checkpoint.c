/* checkpoint.c: band files for resumable fits. */
#include "checkpoint.h"
#include "fsutil.h"
#include "msg.h"
#include "../kernels/params.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct sv_checkpoint {
    char dir[PATH_MAX];
};

static const char magic[8] = "SVBAND1";

static void band_path(const sv_checkpoint *c, int band, char *out, size_t n)
{
    snprintf(out, n, "%s/band_%06d.bin", c->dir, band);
}

static void clear_dir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[PATH_MAX + 300];
    if (!d)
        return;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            unlink(path);
        }
    closedir(d);
}

sv_checkpoint *sv_checkpoint_open(const char *outdir, const char *key, int resume)
{
    sv_checkpoint *c = calloc(1, sizeof *c);
    char kpath[PATH_MAX + 16], old[128] = "";
    FILE *f;
    if (!c) {
        sv_error("out of memory");
        return NULL;
    }
    snprintf(c->dir, sizeof c->dir, "%s/.svbrdf-bands", outdir);
    snprintf(kpath, sizeof kpath, "%s/run.key", c->dir);
    if (resume) {
        if (!(f = fopen(kpath, "r")) || !fgets(old, sizeof old, f)) {
            if (f)
                fclose(f);
            sv_error("--resume: nothing to resume in %s (no interrupted run there)", outdir);
            free(c);
            return NULL;
        }
        fclose(f);
        old[strcspn(old, "\n")] = '\0';
        if (strcmp(old, key) != 0) {
            sv_error("--resume: the interrupted run in %s had another configuration, band height, "
                     "image size or device; run without --resume to start afresh", outdir);
            free(c);
            return NULL;
        }
        return c;
    }
    if (mkdir(c->dir, 0755) != 0 && errno != EEXIST) {
        sv_error("cannot create %s: %s", c->dir, strerror(errno));
        free(c);
        return NULL;
    }
    clear_dir(c->dir);
    /* fclose runs whether or not the write failed: the stream has one
     * release path */
    if (!(f = fopen(kpath, "w"))) {
        sv_error("cannot write %s: %s", kpath, strerror(errno));
        free(c);
        return NULL;
    }
    int wrote = fprintf(f, "%s\n", key) >= 0;
    if (fclose(f) != 0 || !wrote) {
        sv_error("cannot write %s: %s", kpath, strerror(errno));
        free(c);
        return NULL;
    }
    return c;
}

double sv_checkpoint_kept_alpha(const char *outdir, const char *key)
{
    char kpath[PATH_MAX + 32], old[128] = "";
    size_t n = strlen(key);
    FILE *f;
    snprintf(kpath, sizeof kpath, "%s/.svbrdf-bands/run.key", outdir);
    if (!(f = fopen(kpath, "r")))
        return 0;
    int got = fgets(old, sizeof old, f) != NULL;
    fclose(f);
    if (!got || strncmp(old, key, n) != 0 || strncmp(old + n, " alpha=", 7) != 0)
        return 0;
    double a = strtod(old + n + 7, NULL);
    return a > 0 && a <= 1 ? a : 0;
}

static long expected_size(int npix)
{
    return (long)sizeof magic + 8 + (long)npix * (SV_P_COUNT * 4 + 4);
}

int sv_checkpoint_has(const sv_checkpoint *c, int band, int npix)
{
    char path[PATH_MAX + 32];
    struct stat st;
    band_path(c, band, path, sizeof path);
    return stat(path, &st) == 0 && st.st_size == expected_size(npix);
}

int sv_checkpoint_load(const sv_checkpoint *c, int band, int npix, float *params, uint32_t *flags)
{
    char path[PATH_MAX + 32], m[8];
    int32_t head[2];
    FILE *f;
    size_t n = (size_t)npix;
    int ok;
    band_path(c, band, path, sizeof path);
    if (!(f = fopen(path, "rb")))
        return sv_error("cannot open %s: %s", path, strerror(errno));
    ok = fread(m, 1, 8, f) == 8 && !memcmp(m, magic, 8) && fread(head, 4, 2, f) == 2 &&
         head[0] == band && head[1] == npix &&
         fread(params, sizeof(float), SV_P_COUNT * n, f) == SV_P_COUNT * n &&
         fread(flags, sizeof(uint32_t), n, f) == n;
    fclose(f);
    return ok ? 0 : sv_error("%s is not a whole band file", path);
}

int sv_checkpoint_save(const sv_checkpoint *c, int band, int npix, const float *params,
                       const uint32_t *flags)
{
    char path[PATH_MAX + 32], *tmp;
    int32_t head[2] = {band, npix};
    size_t n = (size_t)npix;
    FILE *f;
    int ok;
    band_path(c, band, path, sizeof path);
    if (!(f = sv_open_partial(path, &tmp)))
        return -1;
    ok = fwrite(magic, 1, 8, f) == 8 && fwrite(head, 4, 2, f) == 2 &&
         fwrite(params, sizeof(float), SV_P_COUNT * n, f) == SV_P_COUNT * n &&
         fwrite(flags, sizeof(uint32_t), n, f) == n;
    return sv_close_partial(f, ok, tmp, path);
}

void sv_checkpoint_remove(sv_checkpoint *c)
{
    char kpath[PATH_MAX + 16];
    if (!c)
        return;
    clear_dir(c->dir);
    snprintf(kpath, sizeof kpath, "%s/run.key", c->dir);
    unlink(kpath);
    rmdir(c->dir);
    free(c);
}

void sv_checkpoint_close(sv_checkpoint *c)
{
    free(c);
}
