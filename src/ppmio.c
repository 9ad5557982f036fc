/* ppmio.c: streaming reader of binary PPM/PGM. */
#include "ppmio.h"
#include "imgsize.h"
#include "msg.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct sv_ppm_reader {
    FILE *f;
    char *path;
    int width, height, channels, bits, row;
    unsigned char *buf;
};

/* Next header number, skipping blanks and # comments; -1 when absent. */
static long header_number(FILE *f)
{
    int c;
    long v = 0;
    do {
        c = fgetc(f);
        if (c == '#')
            while (c != '\n' && c != EOF)
                c = fgetc(f);
    } while (c != EOF && isspace(c));
    if (c == EOF || !isdigit(c))
        return -1;
    while (c != EOF && isdigit(c)) {
        v = v * 10 + (c - '0');
        if (v > 1000000000L)
            return -1;
        c = fgetc(f);
    }
    return isspace(c) ? v : -1;   /* exactly one blank ends the header's last number */
}

sv_ppm_reader *sv_ppm_open(const char *path)
{
    sv_ppm_reader *r = calloc(1, sizeof *r);
    char magic[2];
    long w, h, maxval;
    if (!r) {
        sv_error("out of memory");
        return NULL;
    }
    r->path = strdup(path);
    if (!(r->f = fopen(path, "rb"))) {
        sv_error("cannot open '%s': %s", path, strerror(errno));
        goto fail;
    }
    if (fread(magic, 1, 2, r->f) != 2 || magic[0] != 'P' || (magic[1] != '5' && magic[1] != '6')) {
        sv_error("'%s' is not a binary PPM/PGM file", path);
        goto fail;
    }
    w = header_number(r->f);
    h = header_number(r->f);
    maxval = header_number(r->f);
    if (w <= 0 || h <= 0 || maxval <= 0) {
        sv_error("'%s': damaged PPM/PGM header", path);
        goto fail;
    }
    if (w > SV_IMAGE_MAX_SIDE || h > SV_IMAGE_MAX_SIDE) {
        sv_error("'%s': %ldx%ld is larger than this tool reads (%d a side)", path, w, h, SV_IMAGE_MAX_SIDE);
        goto fail;
    }
    if (maxval != 255 && maxval != 65535) {
        sv_error("'%s': maxval %ld is not supported: use 255 (8-bit) or 65535 (16-bit)", path, maxval);
        goto fail;
    }
    r->width = (int)w;
    r->height = (int)h;
    r->channels = magic[1] == '6' ? 3 : 1;
    r->bits = maxval == 255 ? 8 : 16;
    if (!(r->buf = malloc((size_t)r->width * r->channels * (r->bits / 8)))) {
        sv_error("out of memory for a row of '%s'", path);
        goto fail;
    }
    return r;
fail:
    sv_ppm_close(r);
    return NULL;
}

void sv_ppm_dims(const sv_ppm_reader *r, int *width, int *height, int *channels, int *bits)
{
    *width = r->width;
    *height = r->height;
    *channels = r->channels;
    *bits = r->bits;
}

int sv_ppm_read_row(sv_ppm_reader *r, uint16_t *row)
{
    size_t n = (size_t)r->width * r->channels, bytes = n * (r->bits / 8);
    if (r->row >= r->height)
        return sv_error("'%s': read past the last row", r->path);
    if (fread(r->buf, 1, bytes, r->f) != bytes)
        return sv_error("'%s': truncated at row %d of %d", r->path, r->row, r->height);
    for (size_t i = 0; i < n; i++)   /* 16-bit samples are big-endian */
        row[i] = r->bits == 16 ? (uint16_t)(r->buf[2 * i] << 8 | r->buf[2 * i + 1]) : r->buf[i];
    r->row++;
    return 0;
}

void sv_ppm_close(sv_ppm_reader *r)
{
    if (!r)
        return;
    if (r->f)
        fclose(r->f);
    free(r->buf);
    free(r->path);
    free(r);
}
