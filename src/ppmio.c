/* ppmio.c: streaming reader of binary PPM/PGM (Netpbm's P6/P5) and PAM (P7,
 * with its alpha).  PAM is read here rather than by OpenCV, whose 4.6
 * decoder hands an RGB PAM out in RGB order where its other formats use
 * BGR: the colours came out exchanged. */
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
    int alpha;             /* PAM: an alpha sample follows the colour */
    long maxval;
    unsigned char *buf;
    uint8_t *opaque;       /* the row last read: 1 where alpha is maxval */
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

/* A PAM header after "P7" (Netpbm's pam(5)): lines "WIDTH n", "HEIGHT n",
 * "DEPTH n", "MAXVAL n", "TUPLTYPE name" (repeated ones join), comments,
 * up to "ENDHDR".  Sets the sizes and whether the last sample is alpha. */
static int pam_header(FILE *f, const char *path, long *w, long *h, long *maxval, int *channels,
                      int *alpha)
{
    char line[256], tuple[64] = "";
    long depth = -1;
    int ended = 0;
    *w = *h = *maxval = -1;
    while (!ended && fgets(line, sizeof line, f)) {
        char key[16], *v;
        int comment = line[strspn(line, " \t")] == '#';
        if (!strchr(line, '\n')) {
            int c;
            if (!comment)
                return sv_error("'%s': damaged PAM header (a line longer than %d characters)", path,
                                (int)sizeof line - 2);
            while ((c = fgetc(f)) != '\n' && c != EOF)   /* a long comment: its rest skipped */
                ;
        }
        if (comment || line[strspn(line, " \t\r\n")] == '\0')
            continue;
        if (sscanf(line, " %15s", key) != 1)
            continue;
        v = strstr(line, key) + strlen(key);
        long n = strtol(v, NULL, 10);
        if (strcmp(key, "ENDHDR") == 0)
            ended = 1;
        else if (strcmp(key, "WIDTH") == 0)
            *w = n;
        else if (strcmp(key, "HEIGHT") == 0)
            *h = n;
        else if (strcmp(key, "DEPTH") == 0)
            depth = n;
        else if (strcmp(key, "MAXVAL") == 0)
            *maxval = n;
        else if (strcmp(key, "TUPLTYPE") == 0) {
            char name[48] = "";
            if (sscanf(v, " %47s", name) == 1 && strlen(tuple) + strlen(name) + 2 < sizeof tuple) {
                if (tuple[0])
                    strcat(tuple, " ");
                strcat(tuple, name);
            }
        } else
            return sv_error("'%s': damaged PAM header (unknown line '%s')", path, key);
    }
    if (!ended || *w <= 0 || *h <= 0 || *maxval <= 0 || depth <= 0)
        return sv_error("'%s': damaged PAM header (WIDTH, HEIGHT, DEPTH, MAXVAL and ENDHDR are needed)",
                        path);
    /* the tuple types of photographs; none named: gray or RGB by depth */
    static const struct { const char *name; int depth, alpha; } types[] = {
        {"GRAYSCALE", 1, 0}, {"RGB", 3, 0}, {"GRAYSCALE_ALPHA", 2, 1}, {"RGB_ALPHA", 4, 1},
        {"", 1, 0}, {"", 3, 0}};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (strcmp(tuple, types[i].name) == 0 && depth == types[i].depth) {
            *alpha = types[i].alpha;
            *channels = (int)depth - *alpha;
            return 0;
        }
    return sv_error("'%s': a PAM of depth %ld with tuple type '%s' is not read: GRAYSCALE, RGB, "
                    "GRAYSCALE_ALPHA and RGB_ALPHA are", path, depth, tuple);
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
    if (fread(magic, 1, 2, r->f) != 2 || magic[0] != 'P' ||
        (magic[1] != '5' && magic[1] != '6' && magic[1] != '7')) {
        sv_error("'%s' is not a binary PPM, PGM or PAM file", path);
        goto fail;
    }
    if (magic[1] == '7') {
        if (fgetc(r->f) != '\n' || pam_header(r->f, path, &w, &h, &maxval, &r->channels, &r->alpha))
            goto fail;
    } else {
        w = header_number(r->f);
        h = header_number(r->f);
        maxval = header_number(r->f);
        if (w <= 0 || h <= 0 || maxval <= 0) {
            sv_error("'%s': damaged PPM/PGM header", path);
            goto fail;
        }
        r->channels = magic[1] == '6' ? 3 : 1;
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
    r->maxval = maxval;
    r->bits = maxval == 255 ? 8 : 16;
    if (!(r->buf = malloc((size_t)r->width * (r->channels + r->alpha) * (r->bits / 8))) ||
        (r->alpha && !(r->opaque = malloc((size_t)r->width)))) {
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
    int stride = r->channels + r->alpha;   /* samples a pixel in the file */
    size_t bytes = (size_t)r->width * stride * (r->bits / 8);
    if (r->row >= r->height)
        return sv_error("'%s': read past the last row", r->path);
    if (fread(r->buf, 1, bytes, r->f) != bytes)
        return sv_error("'%s': truncated at row %d of %d", r->path, r->row, r->height);
    for (int x = 0; x < r->width; x++)
        for (int c = 0; c < stride; c++) {
            size_t i = (size_t)x * stride + c;   /* 16-bit samples are big-endian */
            unsigned v = r->bits == 16 ? (unsigned)(r->buf[2 * i] << 8 | r->buf[2 * i + 1]) : r->buf[i];
            if (c < r->channels)
                row[(size_t)x * r->channels + c] = (uint16_t)v;
            else
                r->opaque[x] = v >= r->maxval;
        }
    r->row++;
    return 0;
}

const uint8_t *sv_ppm_opacity(const sv_ppm_reader *r)
{
    return r->opaque;
}

void sv_ppm_close(sv_ppm_reader *r)
{
    if (!r)
        return;
    if (r->f)
        fclose(r->f);
    free(r->buf);
    free(r->opaque);
    free(r->path);
    free(r);
}
