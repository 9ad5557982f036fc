/* imgread.c: picks the reader for a capture image from its contents. */
#include "imgread.h"
#include "exrio.h"
#include "msg.h"
#include "pageref.h"
#include "pngio.h"
#include "ppmio.h"
#include "tiffhead.h"
#ifdef HAVE_LIBTIFF
#include "tiffread.h"
#endif

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct sv_image {
    sv_png_reader *png;
    sv_ppm_reader *ppm;
    sv_cv_image *cv;
#ifdef HAVE_LIBTIFF
    sv_tiff_reader *tiff;
#endif
    sv_exr_image exr;     /* float images, whole (exr.data != NULL) */
    int comp[3];          /* exr channel of R, G, B */
    int acomp;            /* exr channel of A, or -1 */
    uint8_t *exr_opaque;  /* the exr row last read: 1 where A >= 1 */
    const uint8_t *opaque; /* the row last read: 1 where opaque; NULL: all are */
    int width, height, channels, bits, row;
    int jpeg;             /* a JPEG: sRGB-encoded by the format's use */
    int pages;            /* a TIFF's full-resolution images; 1 otherwise */
    int page;             /* the page a "[page=N]" name asked for; -1: none */
};

enum { KIND_OTHER = 0, KIND_PNG, KIND_PPM, KIND_EXR, KIND_TIFF, KIND_JPEG };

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
    if (n >= 4 && memcmp(sig, "\x76\x2f\x31\x01", 4) == 0)
        return KIND_EXR;
    /* TIFF 6.0 (version 42) and BigTIFF (43) */
    if (n >= 4 && (memcmp(sig, "II*\0", 4) == 0 || memcmp(sig, "MM\0*", 4) == 0 ||
                   memcmp(sig, "II+\0", 4) == 0 || memcmp(sig, "MM\0+", 4) == 0))
        return KIND_TIFF;
    if (n >= 3 && sig[0] == 'P' && (sig[1] == '5' || sig[1] == '6' || sig[1] == '7') && isspace(sig[2]))
        return KIND_PPM;
    if (n >= 3 && sig[0] == 0xFF && sig[1] == 0xD8 && sig[2] == 0xFF)   /* read by OpenCV */
        return KIND_JPEG;
    return KIND_OTHER;
}

/* An EXR capture image holds R, G, B or Y, nothing else: the channels a
 * photograph has, so that none is guessed. */
static int exr_channels(sv_image *im, const char *path)
{
    const sv_exr_image *e = &im->exr;
    int a = sv_exr_channel(e, "A"), y = sv_exr_channel(e, "Y");
    int r = sv_exr_channel(e, "R"), g = sv_exr_channel(e, "G"), b = sv_exr_channel(e, "B");
    im->acomp = a;
    if (e->nch == 1 + (a >= 0) && y >= 0) {
        im->channels = 1;
        im->comp[0] = im->comp[1] = im->comp[2] = y;
        return 0;
    }
    if (e->nch == 3 + (a >= 0) && r >= 0 && g >= 0 && b >= 0) {
        im->channels = 3;
        im->comp[0] = r;
        im->comp[1] = g;
        im->comp[2] = b;
        return 0;
    }
    return sv_error("'%s': an OpenEXR capture image must hold channels R, G, B or Y alone, or "
                    "with A (it has %d channel%s, the first '%s')", path, e->nch,
                    e->nch == 1 ? "" : "s", e->nch ? e->names[0] : "");
}

/* What a TIFF's directories say before any decoder reads it. A file whose
 * first image is a preview (a DNG, a camera's raw TIFF) would be fitted
 * as that thumbnail, and a camera's raw data (a colour filter array
 * mosaic, or linear raw) is no photograph of the material yet: both
 * refused, naming what to do (OpenCV's own refusal of raw data names
 * neither). PAGE >= 0: that page of a stack (previews are not pages), which
 * must exist. The layout, read once, is kept in TL for OpenCV's checks
 * (cvio.cpp) and the pages for the fit's warning (sv_image_pages);
 * *READ says whether the header read. 0, or -1 refused. */
static int check_tiff_header(const char *path, int page, sv_tiff_layout *tl, int *read)
{
    if (!(*read = sv_tiff_read_layout(path, page, tl) == 1)) {
        if (page >= 0)
            return sv_error("'%s': its TIFF header does not read, so its page %d cannot be found", path,
                            page);
        return 0;
    }
    if (page >= 0 && tl->dir < 0)
        return sv_error("'%s' holds %d full-resolution image%s (pages 0 to %d): it has no page %d", path,
                        tl->pages, tl->pages == 1 ? "" : "s", tl->pages - 1, page);
    if (tl->reduced)
        return sv_error("'%s': its first image is a reduced-resolution preview (NewSubfileType 1), as "
                        "in a DNG or a camera's raw file: develop the raw to a linear 16-bit TIFF or PNG "
                        "first", path);
    if (tl->photometric == 32803 || tl->photometric == 34892)
        return sv_error("'%s': a camera's raw data (PhotometricInterpretation %d, %s), not yet an "
                        "image: develop the raw to a linear 16-bit TIFF or PNG first", path,
                        tl->photometric, tl->photometric == 32803 ? "a colour filter array mosaic" : "linear raw");
    return 0;
}

sv_image *sv_image_open(const char *ref)
{
    sv_image *im;
    char path[4096];
    int page;
    if (sv_page_ref_split(ref, path, sizeof path, &page))
        return NULL;
    int kind = file_kind(path);
    if (kind < 0) {
        sv_error("cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    if (page >= 0 && kind != KIND_TIFF) {
        sv_error("'%s' names page %d of '%s', which is no TIFF: only a TIFF holds pages here", ref, page,
                 path);
        return NULL;
    }
    if (!(im = calloc(1, sizeof *im))) {
        sv_error("out of memory");
        return NULL;
    }
    im->page = page;
    if (kind == KIND_PNG) {
        if (!(im->png = sv_png_open(path)))
            goto fail;
        sv_png_dims(im->png, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
    if (kind == KIND_EXR) {
        if (sv_exr_read(path, &im->exr)) {
            sv_error_prefix("'%s': ", path);
            goto fail;
        }
        if (exr_channels(im, path))
            goto fail;
        im->width = im->exr.width;
        im->height = im->exr.height;
        im->bits = 32;
        if (im->acomp >= 0 && !(im->exr_opaque = malloc((size_t)im->width))) {
            sv_error("out of memory");
            goto fail;
        }
        return im;
    }
    if (kind == KIND_PPM) {
        if (!(im->ppm = sv_ppm_open(path)))
            goto fail;
        sv_ppm_dims(im->ppm, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
    sv_tiff_layout tl;
    int tiff_read = 0;
    if (kind == KIND_TIFF && check_tiff_header(path, page, &tl, &tiff_read))
        goto fail;
    im->pages = tiff_read ? tl.pages : 1;
#ifdef HAVE_LIBTIFF
    if (kind == KIND_TIFF) {
        int rc = sv_tiff_open(path, tiff_read ? tl.dir : 0, tiff_read ? tl.ifd : 0, tl.wide, &im->tiff);
        if (rc < 0)
            goto fail;
        if (rc == 0) {
            sv_tiff_dims(im->tiff, &im->width, &im->height, &im->channels, &im->bits);
            return im;
        }
        /* 1: a layout left to OpenCV (palette, YCbCr, ...), which reads
         * a file's first image only */
        if (page >= 0 && tiff_read && tl.dir > 0) {
            sv_error("'%s': page %d is of a layout only OpenCV reads here (palette, YCbCr, CMYK, bilevel, "
                     "half or double floats), and OpenCV reads a TIFF's first image only: write the "
                     "stack as 8- or 16-bit gray or RGB, or 32-bit float", path, page);
            goto fail;
        }
    }
#else
    if (page >= 0 && tiff_read && tl.dir > 0) {
        sv_error("'%s': reading page %d of a TIFF needs libtiff, and this build has none (configured "
                 "--without-libtiff)", path, page);
        goto fail;
    }
#endif
#ifdef HAVE_OPENCV
    if (!(im->cv = sv_cv_open(path, tiff_read ? &tl : NULL, &im->width, &im->height, &im->channels, &im->bits)))
        goto fail;
    im->jpeg = kind == KIND_JPEG;
    return im;
#else
#ifdef HAVE_LIBTIFF
    if (kind == KIND_TIFF)
        sv_error("'%s': a TIFF of a layout only OpenCV reads here (palette, YCbCr, CMYK, bilevel, half "
                 "or double floats), and this build has no OpenCV (configured --without-opencv)", path);
    else
        sv_error("'%s' is neither PNG, PPM/PGM/PAM, TIFF nor OpenEXR, and this build reads no other "
                 "format (configured --without-opencv)", path);
#else
    sv_error("'%s' is neither PNG, PPM/PGM/PAM nor OpenEXR, and this build reads no other format "
             "(configured --without-opencv)", path);
#endif
#endif
fail:
    sv_image_close(im);
    return NULL;
}

void sv_image_dims(const sv_image *im, int *width, int *height, int *channels, int *bits)
{
    *width = im->width;
    *height = im->height;
    *channels = im->channels;
    *bits = im->bits;
}

int sv_image_read_row_float(sv_image *im, float *row)
{
#ifdef HAVE_LIBTIFF
    if (im->tiff) {
        if (sv_tiff_read_row_float(im->tiff, row))
            return -1;
        im->opaque = sv_tiff_opacity(im->tiff);
        return 0;
    }
#endif
#ifdef HAVE_OPENCV
    if (im->cv && im->bits == 32) {
        if (sv_cv_read_row_float(im->cv, im->row, row))
            return -1;
        im->opaque = sv_cv_opacity(im->cv, im->row++);
        return 0;
    }
#endif
    if (!im->exr.data)
        return sv_error("not a float image");
    if (im->row >= im->height)
        return sv_error("read past the last row (%d)", im->height);
    const float *src = im->exr.data + (size_t)im->row * im->width * im->exr.nch;
    for (int x = 0; x < im->width; x++) {
        for (int c = 0; c < im->channels; c++)
            row[(size_t)x * im->channels + c] = src[(size_t)x * im->exr.nch + im->comp[c]];
        if (im->exr_opaque)
            im->exr_opaque[x] = src[(size_t)x * im->exr.nch + im->acomp] >= 1.0f;
    }
    im->opaque = im->exr_opaque;
    im->row++;
    return 0;
}

int sv_image_read_row(sv_image *im, uint16_t *row)
{
    if (im->exr.data)
        return sv_error("a float image has no integer codes");
    if (im->png) {
        if (sv_png_read_row(im->png, row))
            return -1;
        im->opaque = sv_png_opacity(im->png);
        return 0;
    }
#ifdef HAVE_LIBTIFF
    if (im->tiff) {
        if (sv_tiff_read_row(im->tiff, row))
            return -1;
        im->opaque = sv_tiff_opacity(im->tiff);
        return 0;
    }
#endif
    if (im->ppm) {
        if (sv_ppm_read_row(im->ppm, row))
            return -1;
        im->opaque = sv_ppm_opacity(im->ppm);
        return 0;
    }
#ifdef HAVE_OPENCV
    if (sv_cv_read_row(im->cv, im->row, row))
        return -1;
    im->opaque = sv_cv_opacity(im->cv, im->row++);
    return 0;
#else
    return sv_error("no reader");
#endif
}

int sv_image_pages(const sv_image *im)
{
    return im->pages;
}

int sv_image_page(const sv_image *im)
{
    return im->page;
}

int sv_image_opaque(const sv_image *im, int x)
{
    return !im->opaque || im->opaque[x];
}

size_t sv_image_whole_bytes(const sv_image *im)
{
    if (im->exr.data)
        return (size_t)im->width * im->height * (size_t)im->exr.nch * sizeof(float) +
               (im->exr_opaque ? (size_t)im->width : 0);
    if (im->png)
        return sv_png_whole_bytes(im->png);
#ifdef HAVE_LIBTIFF
    if (im->tiff)
        return sv_tiff_held_bytes(im->tiff);
#endif
#ifdef HAVE_OPENCV
    if (im->cv)
        return sv_cv_bytes(im->cv);
#endif
    return 0;
}

int sv_image_declares(const sv_image *im, const char **chunk)
{
    *chunk = "";
    if (im->jpeg) {
        /* JFIF and EXIF files hold sRGB-encoded codes: no tag is needed
         * to say so, and cameras and phones write them so */
        *chunk = "a JFIF or EXIF JPEG";
        return SV_PNG_DECLARES_SRGB;
    }
    return im->png ? sv_png_declares(im->png, chunk) : SV_PNG_DECLARES_NOTHING;
}

void sv_image_close(sv_image *im)
{
    if (!im)
        return;
    sv_png_close(im->png);
    sv_ppm_close(im->ppm);
#ifdef HAVE_LIBTIFF
    sv_tiff_close(im->tiff);
#endif
    sv_exr_image_free(&im->exr);
    free(im->exr_opaque);
#ifdef HAVE_OPENCV
    sv_cv_close(im->cv);
#endif
    free(im);
}
