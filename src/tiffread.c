/* tiffread.c: TIFF through libtiff, a band of rows (one strip, or one row
 * of tiles) decoded at a time into interleaved samples, handed out a row
 * at a time (tiffread.h says which layouts). */
#include "tiffread.h"
#include "tiffview.h"
#include "imgsize.h"
#include "msg.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <tiffio.h>

struct sv_tiff_reader {
    TIFF *tif;
    char *path;
    char err[256];          /* libtiff's last error on this handle */
    int width, height, channels, bits;
    int spp;                /* samples a pixel in the file: channels, and one extra */
    int alpha;              /* the extra sample is opacity (else: unspecified, skipped) */
    int planes, tiled, white_zero, is_float;
    int sb;                 /* bytes of one sample: 1, 2 or 4 */
    uint32_t band_rows;     /* rows of a strip, or of a row of tiles */
    uint32_t tile_w;
    unsigned char *band;    /* band_rows x width x spp samples, interleaved */
    unsigned char *piece;   /* one strip or tile as libtiff decodes it */
    tmsize_t piece_size;
    long band_index;        /* the band held in band[]; -1: none */
    int row;
    uint8_t *opaque;
};

/* libtiff's errors are kept for our message; its warnings (unknown tags,
 * private fields) say nothing a user of this tool can act on */
static int on_error(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    sv_tiff_reader *r = user;
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    return 1;
}

static int on_warning(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    return 1;
}

/* 1: a layout this reader takes; 0: one left to OpenCV; -1: refused */
static int take_layout(sv_tiff_reader *r, const char *path)
{
    TIFF *tif = r->tif;
    uint32_t w = 0, h = 0;
    uint16_t spp = 1, bps = 1, fmt = SAMPLEFORMAT_UINT, photo, planar = PLANARCONFIG_CONTIG, comp = 1;
    if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h) ||
        !TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photo))
        return 0;
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
    TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
    TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &comp);
    int colour = photo == PHOTOMETRIC_RGB ? 3 : photo == PHOTOMETRIC_MINISBLACK || photo == PHOTOMETRIC_MINISWHITE ? 1 : 0;
    if (!colour || spp < colour || spp > colour + 1)
        return 0;
    if (fmt == SAMPLEFORMAT_INT)
        return sv_error("'%s': signed integer samples are not supported: use 8- or 16-bit unsigned or "
                        "float images", path);
    if (!(fmt == SAMPLEFORMAT_UINT && (bps == 8 || bps == 16)) && !(fmt == SAMPLEFORMAT_IEEEFP && bps == 32))
        return 0;
    if (fmt == SAMPLEFORMAT_IEEEFP && photo == PHOTOMETRIC_MINISWHITE)
        return sv_error("'%s': float samples with white at zero (PhotometricInterpretation 0) have no "
                        "agreed meaning: write black at zero", path);
    if (!TIFFIsCODECConfigured(comp))
        return sv_error("'%s': compression %u, which this libtiff does not decode", path, (unsigned)comp);
    if (w == 0 || h == 0 || w > SV_IMAGE_MAX_SIDE || h > SV_IMAGE_MAX_SIDE)
        return sv_error("'%s': %ux%u is not a size this tool reads (1 to %d a side)", path, (unsigned)w,
                        (unsigned)h, SV_IMAGE_MAX_SIDE);
    r->width = (int)w;
    r->height = (int)h;
    r->channels = colour;
    r->spp = spp;
    r->alpha = spp > colour;
    /* the extra sample is opacity unless ExtraSamples calls it unspecified
     * data (0; TIFF 6.0, section 18), which is skipped. Without the tag it
     * is taken as alpha, as libtiff's own RGBA reader takes it */
    uint16_t nextra = 0, *extra = NULL;
    if (r->alpha && TIFFGetField(tif, TIFFTAG_EXTRASAMPLES, &nextra, &extra) && nextra >= 1 && extra &&
        extra[0] == EXTRASAMPLE_UNSPECIFIED)
        r->alpha = 0;
    r->planes = planar == PLANARCONFIG_SEPARATE && spp > 1;
    r->white_zero = photo == PHOTOMETRIC_MINISWHITE;
    r->is_float = fmt == SAMPLEFORMAT_IEEEFP;
    r->bits = r->is_float ? 32 : bps;
    r->sb = bps / 8;
    r->tiled = TIFFIsTiled(tif);
    if (r->tiled) {
        uint32_t tw = 0, tl = 0;
        if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw) || !TIFFGetField(tif, TIFFTAG_TILELENGTH, &tl) || !tw || !tl)
            return sv_error("'%s': damaged TIFF (tiles without a size)", path);
        /* tiles come in multiples of 16 (TIFF 6.0, section 15): one larger
         * than the image so rounded is a damaged header, not a layout */
        if (tw > ((w + 15) & ~15u) || tl > ((h + 15) & ~15u))
            return sv_error("'%s': damaged TIFF (%ux%u tiles on a %ux%u image)", path, (unsigned)tw,
                            (unsigned)tl, (unsigned)w, (unsigned)h);
        r->tile_w = tw;
        r->band_rows = tl;
        r->piece_size = TIFFTileSize(tif);
    } else {
        uint32_t rps = h;
        TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rps);
        r->band_rows = rps == 0 || rps > h ? h : rps;
        r->piece_size = TIFFStripSize(tif);
    }
    if (r->piece_size <= 0)
        return sv_error("'%s': damaged TIFF (no strip or tile size)", path);
    /* a decompression bomb, or a damaged header: none, PackBits, LZW and
     * Deflate pack samples no tighter than 1:1, 64:1, ~2600:1 and ~1032:1,
     * so with those a strip or tile that claims more than 4096 times the
     * file is refused before it is allocated (ZSTD, LZMA and the like can
     * pack a constant image tighter: not checked) */
    struct stat st;
    int bounded = comp == COMPRESSION_NONE || comp == COMPRESSION_PACKBITS || comp == COMPRESSION_LZW ||
                  comp == COMPRESSION_ADOBE_DEFLATE || comp == COMPRESSION_DEFLATE;
    if (bounded && stat(path, &st) == 0 && (double)r->piece_size > 4096.0 * (double)st.st_size + 65536.0)
        return sv_error("'%s': damaged TIFF (a %s of %lld bytes, more than a %lld-byte file can hold)", path,
                        r->tiled ? "tile" : "strip", (long long)r->piece_size, (long long)st.st_size);
    return 1;
}

int sv_tiff_open(const char *path, int dir, uint64_t ifd, int wide, sv_tiff_reader **out)
{
    sv_tiff_reader *r = calloc(1, sizeof *r);
    TIFFOpenOptions *opts = NULL;
    int rc = -1;
    *out = NULL;
    if (!r || !(r->path = strdup(path)) || !(opts = TIFFOpenOptionsAlloc())) {
        sv_error("out of memory");
        goto done;
    }
    r->band_index = -1;
    TIFFOpenOptionsSetErrorHandlerExtR(opts, on_error, r);
    TIFFOpenOptionsSetWarningHandlerExtR(opts, on_warning, r);
    /* "m": no memory map. libtiff maps a file it reads by default, and the
     * pages of every image touched stay in the resident set all run: 370
     * MiB beside the PNG twin's 691 on 8 images of 4096 x 2048 */
    /* a page whose directory is known is opened as the view's first image
     * (tiffview.h: TIFFSetDirectory walks the chain, once per page) */
    if (dir > 0 && ifd) {
        errno = 0;
        if (!(r->tif = sv_tiff_view_open(path, ifd, wide, opts))) {
            sv_error("'%s': its image file directory %d does not read: %s", path, dir,
                     r->err[0] ? r->err : errno ? strerror(errno) : "(no reason given)");
            goto done;
        }
    } else if (!(r->tif = TIFFOpenExt(path, "rm", opts))) {
        sv_error("'%s': not a TIFF libtiff can read: %s", path, r->err[0] ? r->err : "(no reason given)");
        goto done;
    }
    if (dir > 0 && !ifd && !TIFFSetDirectory(r->tif, (tdir_t)dir)) {
        sv_error("'%s': its image file directory %d does not read: %s", path, dir,
                 r->err[0] ? r->err : "(no reason given)");
        goto done;
    }
    int took = take_layout(r, path);
    if (took <= 0) {
        rc = took < 0 ? -1 : 1;
        goto done;
    }
    /* a tile may reach below the image: the band holds its rows inside */
    uint32_t band_rows = r->band_rows < (uint32_t)r->height ? r->band_rows : (uint32_t)r->height;
    size_t band = (size_t)band_rows * r->width * r->spp * r->sb;
    if (!(r->band = malloc(band)) || !(r->piece = malloc((size_t)r->piece_size)) ||
        (r->alpha && !(r->opaque = malloc((size_t)r->width)))) {
        sv_error("'%s': out of memory for a band of %u rows (%zu bytes)", path, (unsigned)r->band_rows, band);
        goto done;
    }
    *out = r;
    r = NULL;
    rc = 0;
done:
    if (opts)
        TIFFOpenOptionsFree(opts);
    sv_tiff_close(r);
    return rc;
}

/* libtiff's reason for a failed read, as our message */
static int read_failed(const sv_tiff_reader *r, const char *what, uint32_t index)
{
    return sv_error("'%s': cannot decode %s %u: %s", r->path, what, (unsigned)index,
                    r->err[0] ? r->err : "(no reason given)");
}

/* Decodes the band holding row y into band[], samples interleaved.
 * libtiff hands samples out in the host's byte order. */
static int fill_band(sv_tiff_reader *r, int y)
{
    long b = y / (long)r->band_rows;
    uint32_t y0 = (uint32_t)b * r->band_rows, rows = r->band_rows;
    size_t sb = (size_t)r->sb, px = (size_t)r->spp * sb, w = (size_t)r->width;
    int nplanes = r->planes ? r->spp : 1;
    size_t per_px = r->planes ? sb : px;   /* bytes of a pixel in one strip or tile */
    if (y0 + rows > (uint32_t)r->height)
        rows = (uint32_t)r->height - y0;
    r->band_index = -1;
    r->err[0] = '\0';
    for (int s = 0; s < nplanes; s++) {
        uint32_t tw = r->tiled ? r->tile_w : (uint32_t)w;
        for (uint32_t x0 = 0; x0 < w; x0 += tw) {
            uint32_t index = r->tiled ? TIFFComputeTile(r->tif, x0, y0, 0, (uint16_t)s)
                                      : TIFFComputeStrip(r->tif, y0, (uint16_t)s);
            tmsize_t need = (tmsize_t)((size_t)(r->tiled ? r->band_rows : rows) * tw * per_px);
            tmsize_t got = r->tiled ? TIFFReadEncodedTile(r->tif, index, r->piece, r->piece_size)
                                    : TIFFReadEncodedStrip(r->tif, index, r->piece, r->piece_size);
            if (got < 0)
                return read_failed(r, r->tiled ? "tile" : "strip", index);
            if (got < need)
                return sv_error("'%s': truncated: %s %u holds %ld of its %ld bytes", r->path,
                                r->tiled ? "tile" : "strip", (unsigned)index, (long)got, (long)need);
            uint32_t cols = x0 + tw > w ? (uint32_t)w - x0 : tw;
            for (uint32_t i = 0; i < rows; i++) {
                const unsigned char *src = r->piece + (size_t)i * tw * per_px;
                unsigned char *dst = r->band + ((size_t)i * w + x0) * px + (size_t)s * sb;
                if (!r->planes) {
                    memcpy(dst, src, cols * px);
                    continue;
                }
                for (uint32_t c = 0; c < cols; c++)
                    memcpy(dst + c * px, src + c * sb, sb);
            }
        }
    }
    r->band_index = b;
    return 0;
}

/* The band's row for the next read, decoding its band first if need be */
static const unsigned char *next_row(sv_tiff_reader *r)
{
    if (r->row >= r->height) {
        sv_error("'%s': read past the last row", r->path);
        return NULL;
    }
    if (r->row / (long)r->band_rows != r->band_index && fill_band(r, r->row))
        return NULL;
    size_t within = (size_t)(r->row - r->band_index * (long)r->band_rows);
    return r->band + within * r->width * r->spp * r->sb;
}

int sv_tiff_read_row(sv_tiff_reader *r, uint16_t *row)
{
    if (r->is_float)
        return sv_error("'%s': a float image has no integer codes", r->path);
    const unsigned char *src = next_row(r);
    if (!src)
        return -1;
    unsigned top = r->bits == 16 ? 65535u : 255u;
    for (int x = 0; x < r->width; x++)
        for (int c = 0; c < r->spp; c++) {
            size_t i = (size_t)x * r->spp + c;
            unsigned v;
            if (r->sb == 2) {
                uint16_t u;
                memcpy(&u, src + 2 * i, 2);
                v = u;
            } else {
                v = src[i];
            }
            if (c < r->channels)
                row[(size_t)x * r->channels + c] = (uint16_t)(r->white_zero ? top - v : v);
            else if (r->alpha)
                r->opaque[x] = v >= top;
        }
    r->row++;
    return 0;
}

int sv_tiff_read_row_float(sv_tiff_reader *r, float *row)
{
    if (!r->is_float)
        return sv_error("'%s': not a float image", r->path);
    const unsigned char *src = next_row(r);
    if (!src)
        return -1;
    for (int x = 0; x < r->width; x++)
        for (int c = 0; c < r->spp; c++) {
            float v;
            memcpy(&v, src + 4 * ((size_t)x * r->spp + c), 4);
            if (c < r->channels)
                row[(size_t)x * r->channels + c] = v;
            else if (r->alpha)
                r->opaque[x] = v >= 1.0f;
        }
    r->row++;
    return 0;
}

void sv_tiff_dims(const sv_tiff_reader *r, int *width, int *height, int *channels, int *bits)
{
    *width = r->width;
    *height = r->height;
    *channels = r->channels;
    *bits = r->bits;
}

const uint8_t *sv_tiff_opacity(const sv_tiff_reader *r)
{
    return r->opaque;
}

size_t sv_tiff_held_bytes(const sv_tiff_reader *r)
{
    uint32_t band_rows = r->band_rows < (uint32_t)r->height ? r->band_rows : (uint32_t)r->height;
    return (size_t)band_rows * r->width * r->spp * r->sb + (size_t)r->piece_size +
           (r->opaque ? (size_t)r->width : 0);
}

void sv_tiff_close(sv_tiff_reader *r)
{
    if (!r)
        return;
    if (r->tif)
        TIFFClose(r->tif);
    free(r->band);
    free(r->piece);
    free(r->opaque);
    free(r->path);
    free(r);
}
