/* imgread.c: picks the reader for a capture image from its contents. */
#include "imgread.h"
#include "msg.h"
#include "pngio.h"
#include "ppmio.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct sv_image {
    sv_png_reader *png;
    sv_ppm_reader *ppm;
    sv_cv_image *cv;
    int width, height, channels, bits, row;
};

enum { KIND_OTHER = 0, KIND_PNG, KIND_PPM };

/* What the file is, from its first bytes (not its name); -1 if unreadable. */
static int file_kind(const char *path)
{
    unsigned char sig[8] = {0};
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f)
        return -1;
    n = fread(sig, 1, 8, f);
    fclose(f);
    if (n == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0)
        return KIND_PNG;
    if (n >= 3 && sig[0] == 'P' && (sig[1] == '5' || sig[1] == '6') && isspace(sig[2]))
        return KIND_PPM;
    return KIND_OTHER;
}

sv_image *sv_image_open(const char *path)
{
    sv_image *im;
    int kind = file_kind(path);
    if (kind < 0) {
        sv_error("cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    if (!(im = calloc(1, sizeof *im))) {
        sv_error("out of memory");
        return NULL;
    }
    if (kind == KIND_PNG) {
        if (!(im->png = sv_png_open(path)))
            goto fail;
        sv_png_dims(im->png, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
    if (kind == KIND_PPM) {
        if (!(im->ppm = sv_ppm_open(path)))
            goto fail;
        sv_ppm_dims(im->ppm, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
#ifdef HAVE_OPENCV
    if (!(im->cv = sv_cv_open(path, &im->width, &im->height, &im->channels, &im->bits)))
        goto fail;
    return im;
#else
    sv_error("'%s' is neither PNG nor PPM/PGM, and this build reads no other format "
             "(configured --without-opencv)", path);
#endif
fail:
    free(im);
    return NULL;
}

void sv_image_dims(const sv_image *im, int *width, int *height, int *channels, int *bits)
{
    *width = im->width;
    *height = im->height;
    *channels = im->channels;
    *bits = im->bits;
}

int sv_image_read_row(sv_image *im, uint16_t *row)
{
    if (im->png)
        return sv_png_read_row(im->png, row);
    if (im->ppm)
        return sv_ppm_read_row(im->ppm, row);
#ifdef HAVE_OPENCV
    return sv_cv_read_row(im->cv, im->row++, row);
#else
    return sv_error("no reader");
#endif
}

void sv_image_close(sv_image *im)
{
    if (!im)
        return;
    sv_png_close(im->png);
    sv_ppm_close(im->ppm);
#ifdef HAVE_OPENCV
    sv_cv_close(im->cv);
#endif
    free(im);
}
