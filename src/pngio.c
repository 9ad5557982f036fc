/* pngio.c: streaming PNG rows through libpng, with its longjmp errors turned
 * into messages that name the file. */
#include "pngio.h"
#include "imgsize.h"
#include "fsutil.h"
#include "msg.h"

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct sv_png_reader {
    FILE *f;
    png_structp png;
    png_infop info;
    char *path;
    char err[512];
    int width, height, channels, bits, row;
    int alpha;        /* the rows have an alpha channel after the colour ones */
    int interlaced;   /* Adam7: decoded whole on the first read (whole) */
    size_t rowbytes;
    png_bytep buf;    /* the row last read, as libpng hands it out */
    png_bytep whole;  /* an interlaced image, every row */
    uint8_t *opaque;  /* of the row last read, 1 where fully opaque (alpha only) */
    int declares;     /* SV_PNG_DECLARES_*: the encoding its chunks name */
    char declared[48];
};

struct sv_png_writer {
    FILE *f;
    png_structp png;
    png_infop info;
    char *path, *partial;
    char err[512];
    int width, height, channels, bits, row;
    png_bytep buf;
};

static void on_error(png_structp png, png_const_charp msg)
{
    char *err = png_get_error_ptr(png);
    snprintf(err, 512, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* libpng's warnings (e.g. iCCP profiles) are not the user's problem */
}

/* What the file's chunks say of its encoding: an sRGB chunk, or a gAMA
 * near 1/2.2 (sRGB-like) or 1 (linear). Only said, never applied: the
 * configuration's transfer decides (docs/inputs.md). */
static void declared_encoding(sv_png_reader *r)
{
    png_fixed_point g;
    int intent;
    if (png_get_sRGB(r->png, r->info, &intent)) {
        r->declares = SV_PNG_DECLARES_SRGB;
        snprintf(r->declared, sizeof r->declared, "its sRGB chunk");
    } else if (png_get_gAMA_fixed(r->png, r->info, &g)) {
        /* gAMA holds 100000 times the encoding exponent: 45455 for 1/2.2 */
        if (g >= 40000 && g <= 50000)
            r->declares = SV_PNG_DECLARES_SRGB;
        else if (g >= 95000 && g <= 105000)
            r->declares = SV_PNG_DECLARES_LINEAR;
        snprintf(r->declared, sizeof r->declared, "its gAMA chunk, %.5f", g / 100000.0);
    }
}

/* The libpng calls that may longjmp, apart so no local is clobbered.
 * Every layout comes out as 8- or 16-bit gray or RGB with or without alpha:
 * palettes expand to RGB, gray of 1, 2 or 4 bits to 8 bits (scaled, so the
 * largest code stays the largest: a 1-bit mask reads 0 and 255), and a tRNS
 * colour key becomes an alpha channel (its pixels not opaque). */
static int read_header(sv_png_reader *r, const char *path)
{
    if (setjmp(png_jmpbuf(r->png)))
        return sv_error("'%s': %s", path, r->err);
    png_init_io(r->png, r->f);
    png_set_sig_bytes(r->png, 8);
    /* libpng's own limits wide open, so that the header is read and a
     * size beyond ours is refused by name below ("Invalid IHDR data"
     * otherwise), before png_read_update_info allocates a row */
    png_set_user_limits(r->png, 0x7fffffffu, 0x7fffffffu);
    png_read_info(r->png, r->info);
    png_uint_32 w = png_get_image_width(r->png, r->info), h = png_get_image_height(r->png, r->info);
    if (w > SV_IMAGE_MAX_SIDE || h > SV_IMAGE_MAX_SIDE)
        return sv_error("'%s': %ux%u is larger than this tool reads (%d a side)", path, (unsigned)w,
                        (unsigned)h, SV_IMAGE_MAX_SIDE);
    r->width = (int)w;
    r->height = (int)h;
    declared_encoding(r);
    int color = png_get_color_type(r->png, r->info);
    if (color == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(r->png);
    if (color == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(r->png, r->info) < 8)
        png_set_expand_gray_1_2_4_to_8(r->png);
    if (png_get_valid(r->png, r->info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(r->png);
    if (png_get_bit_depth(r->png, r->info) == 16)
        png_set_swap(r->png);   /* PNG is big-endian; hand out native uint16 */
    r->interlaced = png_set_interlace_handling(r->png) > 1;
    png_read_update_info(r->png, r->info);
    /* what the rows hold once transformed */
    color = png_get_color_type(r->png, r->info);
    r->bits = png_get_bit_depth(r->png, r->info);
    r->channels = (color & PNG_COLOR_MASK_COLOR) ? 3 : 1;
    r->alpha = (color & PNG_COLOR_MASK_ALPHA) != 0;
    r->rowbytes = png_get_rowbytes(r->png, r->info);
    return 0;
}

sv_png_reader *sv_png_open(const char *path)
{
    sv_png_reader *r = calloc(1, sizeof *r);
    unsigned char sig[8];
    if (!r) {
        sv_error("out of memory");
        return NULL;
    }
    r->path = strdup(path);
    if (!(r->f = fopen(path, "rb"))) {
        sv_error("cannot open '%s': %s", path, strerror(errno));
        goto fail;
    }
    if (fread(sig, 1, 8, r->f) != 8 || png_sig_cmp(sig, 0, 8)) {
        sv_error("'%s' is not a PNG file", path);
        goto fail;
    }
    r->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, r->err, on_error, on_warning);
    r->info = r->png ? png_create_info_struct(r->png) : NULL;
    if (!r->info) {
        sv_error("out of memory");
        goto fail;
    }
    if (read_header(r, path))
        goto fail;
    if (r->bits != 8 && r->bits != 16) {
        sv_error("'%s': %d-bit PNG is not supported: use 8 or 16 bits", path, r->bits);
        goto fail;
    }
    if (r->rowbytes != (size_t)r->width * (size_t)(r->channels + r->alpha) * (size_t)(r->bits / 8)) {
        sv_error("'%s': rows of %zu bytes, not the %d x %d samples of the header", path, r->rowbytes,
                 r->width, r->channels + r->alpha);
        goto fail;
    }
    if (!(r->buf = malloc(r->rowbytes)) || (r->alpha && !(r->opaque = malloc((size_t)r->width)))) {
        sv_error("out of memory for a row of '%s'", path);
        goto fail;
    }
    return r;
fail:
    sv_png_close(r);
    return NULL;
}

void sv_png_dims(const sv_png_reader *r, int *width, int *height, int *channels, int *bits)
{
    *width = r->width;
    *height = r->height;
    *channels = r->channels;
    *bits = r->bits;
}

/* An interlaced image: its seven passes decoded into r->whole, which then
 * serves the rows (an interlaced row is whole only after the last pass). */
/* Whether libpng's error at r->err means the image data ended early: it
 * says "Read Error" at the end of the file, "Not enough image data" at the
 * end of its compressed data. */
static int ended_early(const sv_png_reader *r)
{
    return feof(r->f) || strstr(r->err, "Not enough image data") != NULL;
}

static int read_whole(sv_png_reader *r)
{
    png_bytep *rows = malloc(sizeof *rows * (size_t)r->height);
    if (!rows || !(r->whole = malloc(r->rowbytes * (size_t)r->height))) {
        free(rows);
        return sv_error("'%s': out of memory: an interlaced PNG is decoded whole (%zu MiB); save "
                        "it non-interlaced to stream it", r->path,
                        (r->rowbytes * (size_t)r->height) >> 20);
    }
    for (int y = 0; y < r->height; y++)
        rows[y] = r->whole + r->rowbytes * (size_t)y;
    if (setjmp(png_jmpbuf(r->png))) {
        free(rows);
        if (ended_early(r))
            return sv_error("'%s': truncated: the interlaced image data end before the last row",
                            r->path);
        return sv_error("'%s': corrupt: %s", r->path, r->err);
    }
    png_read_image(r->png, rows);
    free(rows);
    return 0;
}

int sv_png_read_row(sv_png_reader *r, uint16_t *row)
{
    if (r->row >= r->height)
        return sv_error("'%s': read past the last row", r->path);
    const png_byte *src = r->buf;   /* the row as libpng hands it out */
    if (r->interlaced) {
        if (!r->whole && read_whole(r))
            return -1;
        src = r->whole + r->rowbytes * (size_t)r->row;
    } else {
        if (setjmp(png_jmpbuf(r->png))) {
            if (ended_early(r))
                return sv_error("'%s': truncated: the image data end at row %d of %d", r->path,
                                r->row, r->height);
            return sv_error("'%s': corrupt at row %d: %s", r->path, r->row, r->err);
        }
        png_read_row(r->png, r->buf, NULL);
    }
    r->row++;
    const size_t n = (size_t)r->width * (size_t)r->channels;
    const uint16_t *b16 = (const uint16_t *)src;
    if (!r->alpha) {   /* the codes as they are laid out already */
        if (r->bits == 16)
            memcpy(row, b16, n * 2);
        else
            for (size_t i = 0; i < n; i++)
                row[i] = src[i];
        return 0;
    }
    /* the colour codes as stored; alpha apart, in r->opaque */
    const int stride = r->channels + r->alpha, top = r->bits == 16 ? 65535 : 255;
    for (int x = 0; x < r->width; x++) {
        size_t at = (size_t)x * (size_t)stride;
        for (int c = 0; c < r->channels; c++)
            row[(size_t)x * (size_t)r->channels + (size_t)c] =
                r->bits == 16 ? b16[at + (size_t)c] : src[at + (size_t)c];
        r->opaque[x] = (r->bits == 16 ? b16[at + (size_t)r->channels] : src[at + (size_t)r->channels]) == top;
    }
    return 0;
}

size_t sv_png_whole_bytes(const sv_png_reader *r)
{
    return r->interlaced ? r->rowbytes * (size_t)r->height : 0;
}

int sv_png_declares(const sv_png_reader *r, const char **chunk)
{
    *chunk = r->declared;
    return r->declares;
}

const uint8_t *sv_png_opacity(const sv_png_reader *r)
{
    return r->alpha && r->row > 0 ? r->opaque : NULL;
}

void sv_png_close(sv_png_reader *r)
{
    if (!r)
        return;
    if (r->png)
        png_destroy_read_struct(&r->png, r->info ? &r->info : NULL, NULL);
    if (r->f)
        fclose(r->f);
    free(r->buf);
    free(r->whole);
    free(r->opaque);
    free(r->path);
    free(r);
}

static int write_header(sv_png_writer *w)
{
    if (setjmp(png_jmpbuf(w->png)))
        return sv_error("'%s': %s", w->partial, w->err);
    png_init_io(w->png, w->f);
    png_set_compression_level(w->png, 1);
    png_set_IHDR(w->png, w->info, (png_uint_32)w->width, (png_uint_32)w->height, w->bits,
                 w->channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(w->png, w->info);
    return 0;
}

sv_png_writer *sv_png_create(const char *path, int width, int height, int channels, int bits)
{
    sv_png_writer *w = calloc(1, sizeof *w);
    if (!w) {
        sv_error("out of memory");
        return NULL;
    }
    w->width = width;
    w->height = height;
    w->channels = channels;
    w->bits = bits;
    if (!(w->path = strdup(path))) {
        sv_error("out of memory for '%s'", path);
        goto fail;
    }
    if (!(w->f = sv_open_partial(path, &w->partial)))
        goto fail; /* it said why */
    w->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, w->err, on_error, on_warning);
    w->info = w->png ? png_create_info_struct(w->png) : NULL;
    w->buf = malloc((size_t)width * (size_t)channels * 2);
    if (!w->info || !w->buf) {
        sv_error("out of memory");
        goto fail;
    }
    if (write_header(w))
        goto fail;
    return w;
fail:
    sv_png_abort(w);
    return NULL;
}

int sv_png_write_row(sv_png_writer *w, const uint16_t *row)
{
    size_t n = (size_t)w->width * (size_t)w->channels;
    if (w->row >= w->height)
        return sv_error("'%s': write past the last row", w->path);
    if (w->bits == 16) {
        for (size_t i = 0; i < n; i++) {   /* big-endian, as PNG stores it */
            w->buf[2 * i] = (png_byte)(row[i] >> 8);
            w->buf[2 * i + 1] = (png_byte)(row[i] & 0xff);
        }
    } else {
        for (size_t i = 0; i < n; i++)
            w->buf[i] = (png_byte)(row[i] > 255 ? 255 : row[i]);
    }
    if (setjmp(png_jmpbuf(w->png)))
        return sv_error("'%s': row %d: %s", w->partial, w->row, w->err);
    png_write_row(w->png, w->buf);
    w->row++;
    return 0;
}

int sv_png_finish(sv_png_writer *w)
{
    int rc = 0;
    if (w->row != w->height) {
        sv_error("'%s': %d of %d rows written", w->path, w->row, w->height);
        sv_png_abort(w);
        return -1;
    }
    if (setjmp(png_jmpbuf(w->png))) {
        sv_error("'%s': %s", w->partial, w->err);
        sv_png_abort(w);
        return -1;
    }
    png_write_end(w->png, w->info);
    png_destroy_write_struct(&w->png, &w->info);
    /* on disk before it takes the final name; sv_close_partial closes,
     * renames or removes, and frees the name */
    rc = sv_close_partial(w->f, fflush(w->f) == 0 && fsync(fileno(w->f)) == 0, w->partial, w->path);
    w->f = NULL;
    w->partial = NULL;
    sv_png_abort(w);   /* frees what is left */
    return rc;
}

void sv_png_abort(sv_png_writer *w)
{
    if (!w)
        return;
    if (w->png)
        png_destroy_write_struct(&w->png, w->info ? &w->info : NULL);
    if (w->f)
        fclose(w->f);
    if (w->partial)
        unlink(w->partial);
    free(w->buf);
    free(w->path);
    free(w->partial);
    free(w);
}
