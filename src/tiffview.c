/* tiffview.c: libtiff's client procedures over a file whose header's
 * first-directory offset (bytes 4-7, or 8-15 in BigTIFF) reads as another
 * directory's (tiffview.h). */
#include "tiffview.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct {
    int fd;
    uint64_t pos;
    unsigned char head[16];   /* the header as libtiff is to read it */
    int head_len;             /* 8, or 16 for BigTIFF */
} view;

static tmsize_t view_read(thandle_t h, void *buf, tmsize_t n)
{
    view *v = h;
    if (n < 0)
        return -1;
    ssize_t got = pread(v->fd, buf, (size_t)n, (off_t)v->pos);
    if (got < 0)
        return -1;
    for (ssize_t k = 0; k < got && v->pos + (uint64_t)k < (uint64_t)v->head_len; k++)
        ((unsigned char *)buf)[k] = v->head[v->pos + k];
    v->pos += (uint64_t)got;
    return got;
}

static tmsize_t view_write(thandle_t h, void *buf, tmsize_t n)
{
    (void)h, (void)buf, (void)n;
    errno = EBADF;   /* opened to read */
    return -1;
}

static toff_t view_size(thandle_t h)
{
    struct stat st;
    return fstat(((view *)h)->fd, &st) == 0 ? (toff_t)st.st_size : 0;
}

static toff_t view_seek(thandle_t h, toff_t off, int whence)
{
    view *v = h;
    uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? v->pos : view_size(h);
    if (whence != SEEK_SET && whence != SEEK_CUR && whence != SEEK_END)
        return (toff_t)-1;
    v->pos = base + off;
    return v->pos;
}

static int view_close(thandle_t h)
{
    view *v = h;
    int rc = close(v->fd);
    free(v);
    return rc;
}

static int view_map(thandle_t h, void **base, toff_t *size)
{
    (void)h, (void)base, (void)size;
    return 0;   /* read, never mapped: as "rm" (tiffread.c says why) */
}

static void view_unmap(thandle_t h, void *base, toff_t size)
{
    (void)h, (void)base, (void)size;
}

TIFF *sv_tiff_view_open(const char *path, uint64_t ifd, int wide, TIFFOpenOptions *opts)
{
    view *v = calloc(1, sizeof *v);
    if (!v) {
        errno = ENOMEM;
        return NULL;
    }
    v->head_len = wide ? 16 : 8;
    if ((v->fd = open(path, O_RDONLY | O_CLOEXEC)) < 0) {
        free(v);
        return NULL;
    }
    if (pread(v->fd, v->head, (size_t)v->head_len, 0) != v->head_len || (v->head[0] != 'I' && v->head[0] != 'M') ||
        (!wide && ifd > 0xffffffffu)) {
        close(v->fd);
        free(v);
        errno = EINVAL;
        return NULL;
    }
    /* the offset in the file's byte order, where the header holds it */
    int big = v->head[0] == 'M', at = wide ? 8 : 4, len = wide ? 8 : 4;
    for (int k = 0; k < len; k++)
        v->head[at + (big ? len - 1 - k : k)] = (unsigned char)(ifd >> (8 * k));
    TIFF *tif = TIFFClientOpenExt(path, "r", v, view_read, view_write, view_seek, view_close, view_size,
                                  view_map, view_unmap, opts);
    if (!tif)   /* libtiff closes a handle it failed to open only in TIFFOpen */
        view_close(v);
    return tif;
}
