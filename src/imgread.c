/* imgread.c: picks the reader for a capture image from its contents. */
#include "imgread.h"
#include "exrio.h"
#include "msg.h"
#include "spell.h"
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

typedef struct sv_image_ops sv_image_ops;

struct sv_image {
    const sv_image_ops *ops;  /* the reader the file's contents chose */
    void *r;              /* its state: sv_png_reader, sv_ppm_reader, sv_tiff_reader,
                           * sv_cv_image; OpenEXR's is the four fields below */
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

/* One reader's part: row IM->row into ROW, IM->opaque set to its opacity
 * (NULL: opaque). codes NULL: a float reader; values NULL: one of codes;
 * held NULL: nothing beyond a row. */
struct sv_image_ops {
    int (*codes)(sv_image *im, uint16_t *row);
    int (*values)(sv_image *im, float *row);
    size_t (*held)(const sv_image *im);
    void (*close)(sv_image *im);
};

static int png_codes(sv_image *im, uint16_t *row)
{
    if (sv_png_read_row(im->r, row))
        return -1;
    im->opaque = sv_png_opacity(im->r);
    return 0;
}
static size_t png_held(const sv_image *im) { return sv_png_whole_bytes(im->r); }
static void png_close(sv_image *im) { sv_png_close(im->r); }
static const sv_image_ops png_ops = {png_codes, NULL, png_held, png_close};

static int ppm_codes(sv_image *im, uint16_t *row)
{
    if (sv_ppm_read_row(im->r, row))
        return -1;
    im->opaque = sv_ppm_opacity(im->r);
    return 0;
}
static void ppm_close(sv_image *im) { sv_ppm_close(im->r); }
static const sv_image_ops ppm_ops = {ppm_codes, NULL, NULL, ppm_close};

/* OpenEXR: decoded whole when opened, rows copied out in R, G, B order */
static int exr_values(sv_image *im, float *row)
{
    const float *src = im->exr.data + (size_t)im->row * im->width * im->exr.nch;
    for (int x = 0; x < im->width; x++) {
        for (int c = 0; c < im->channels; c++)
            row[(size_t)x * im->channels + c] = src[(size_t)x * im->exr.nch + im->comp[c]];
        if (im->exr_opaque)
            im->exr_opaque[x] = src[(size_t)x * im->exr.nch + im->acomp] >= 1.0f;
    }
    im->opaque = im->exr_opaque;
    return 0;
}
static size_t exr_held(const sv_image *im)
{
    return (size_t)im->width * im->height * (size_t)im->exr.nch * sizeof(float) +
           (im->exr_opaque ? (size_t)im->width : 0);
}
static void exr_close(sv_image *im)
{
    sv_exr_image_free(&im->exr);
    free(im->exr_opaque);
}
static const sv_image_ops exr_ops = {NULL, exr_values, exr_held, exr_close};

#ifdef HAVE_LIBTIFF
static int tiff_codes(sv_image *im, uint16_t *row)
{
    if (sv_tiff_read_row(im->r, row))
        return -1;
    im->opaque = sv_tiff_opacity(im->r);
    return 0;
}
static int tiff_values(sv_image *im, float *row)
{
    if (sv_tiff_read_row_float(im->r, row))
        return -1;
    im->opaque = sv_tiff_opacity(im->r);
    return 0;
}
static size_t tiff_held(const sv_image *im) { return sv_tiff_held_bytes(im->r); }
static void tiff_close(sv_image *im) { sv_tiff_close(im->r); }
/* a float TIFF's rows are values, any other's codes */
static const sv_image_ops tiff_code_ops = {tiff_codes, NULL, tiff_held, tiff_close};
static const sv_image_ops tiff_value_ops = {NULL, tiff_values, tiff_held, tiff_close};
#endif

#ifdef HAVE_OPENCV
static int cv_codes(sv_image *im, uint16_t *row)
{
    if (sv_cv_read_row(im->r, im->row, row))
        return -1;
    im->opaque = sv_cv_opacity(im->r, im->row);
    return 0;
}
static int cv_values(sv_image *im, float *row)
{
    if (sv_cv_read_row_float(im->r, im->row, row))
        return -1;
    im->opaque = sv_cv_opacity(im->r, im->row);
    return 0;
}
static size_t cv_held(const sv_image *im) { return sv_cv_bytes(im->r); }
static void cv_close(sv_image *im) { sv_cv_close(im->r); }
static const sv_image_ops cv_code_ops = {cv_codes, NULL, cv_held, cv_close};
static const sv_image_ops cv_value_ops = {NULL, cv_values, cv_held, cv_close};
#endif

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
        int err = errno;
        char hint[4200];
        sv_error("cannot open '%s': %s%s", path, strerror(err), sv_spell_open_hint(path, err, hint, sizeof hint));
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
        if (!(im->r = sv_png_open(path)))
            goto fail;
        im->ops = &png_ops;
        sv_png_dims(im->r, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
    if (kind == KIND_EXR) {
        im->ops = &exr_ops;   /* from here on: what it holds is freed by exr_close */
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
        if (!(im->r = sv_ppm_open(path)))
            goto fail;
        im->ops = &ppm_ops;
        sv_ppm_dims(im->r, &im->width, &im->height, &im->channels, &im->bits);
        return im;
    }
    sv_tiff_layout tl;
    int tiff_read = 0;
    if (kind == KIND_TIFF && check_tiff_header(path, page, &tl, &tiff_read))
        goto fail;
    im->pages = tiff_read ? tl.pages : 1;
#ifdef HAVE_LIBTIFF
    if (kind == KIND_TIFF) {
        sv_tiff_reader *t = NULL;
        int rc = sv_tiff_open(path, tiff_read ? tl.dir : 0, tiff_read ? tl.ifd : 0, tl.wide, &t);
        if (rc < 0)
            goto fail;
        if (rc == 0) {
            im->r = t;
            sv_tiff_dims(t, &im->width, &im->height, &im->channels, &im->bits);
            im->ops = im->bits == 32 ? &tiff_value_ops : &tiff_code_ops;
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
    if (!(im->r = sv_cv_open(path, tiff_read ? &tl : NULL, &im->width, &im->height, &im->channels, &im->bits)))
        goto fail;
    im->ops = im->bits == 32 ? &cv_value_ops : &cv_code_ops;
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

/* The row counter (OpenCV's and OpenEXR's readers index rows by it) and the
 * last row are the dispatcher's; the rest is the reader's. */
int sv_image_read_row_float(sv_image *im, float *row)
{
    if (!im->ops->values)
        return sv_error("not a float image");
    if (im->row >= im->height)
        return sv_error("read past the last row (%d)", im->height);
    if (im->ops->values(im, row))
        return -1;
    im->row++;
    return 0;
}

int sv_image_read_row(sv_image *im, uint16_t *row)
{
    if (!im->ops->codes)
        return sv_error("a float image has no integer codes");
    if (im->row >= im->height)
        return sv_error("read past the last row (%d)", im->height);
    if (im->ops->codes(im, row))
        return -1;
    im->row++;
    return 0;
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
    return im->ops->held ? im->ops->held(im) : 0;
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
    return im->ops == &png_ops ? sv_png_declares(im->r, chunk) : SV_PNG_DECLARES_NOTHING;
}

void sv_image_close(sv_image *im)
{
    if (!im)
        return;
    if (im->ops)
        im->ops->close(im);
    free(im);
}
