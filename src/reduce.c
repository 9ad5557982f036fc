/* reduce.c: box-filtered gray copies of capture images, streamed. */
#include "reduce.h"
#include "imgread.h"
#include "msg.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int sv_reduce_factor(int width, int height, int max_side)
{
    int side = width > height ? width : height;
    return side <= max_side ? 1 : (side + max_side - 1) / max_side;
}

int sv_reduce_image(const char *path, int factor, sv_reduced *out)
{
    sv_image *im = sv_image_open(path);
    int w, h, ch, bits, rc = -1;
    uint16_t *row = NULL;
    float *frow = NULL;
    double *acc = NULL;
    memset(out, 0, sizeof *out);
    if (!im)
        return -1;
    sv_image_dims(im, &w, &h, &ch, &bits);
    out->factor = factor;
    out->width = w / factor;
    out->height = h / factor;
    if (out->width < 8 || out->height < 8) {
        sv_error("'%s': %dx%d reduced by %d is too small to align", path, w, h, factor);
        goto done;
    }
    row = malloc(sizeof *row * (size_t)w * ch);
    frow = malloc(sizeof *frow * (size_t)w * ch);
    acc = calloc((size_t)out->width, sizeof *acc);
    out->data = malloc(sizeof *out->data * (size_t)out->width * out->height);
    if (!row || !frow || !acc || !out->data) {
        sv_error("out of memory for a reduced copy of '%s'", path);
        goto done;
    }
    for (int y = 0; y < out->height * factor; y++) {
        if (bits == 32 ? sv_image_read_row_float(im, frow) : sv_image_read_row(im, row)) {
            sv_error_prefix("'%s': ", path);
            goto done;
        }
        for (int x = 0; x < out->width * factor; x++)
            for (int c = 0; c < ch; c++)
                acc[x / factor] += bits == 32 ? frow[(size_t)x * ch + c] : row[(size_t)x * ch + c];
        if ((y + 1) % factor == 0) {
            const double n = (double)factor * factor * ch;
            for (int x = 0; x < out->width; x++) {
                out->data[(size_t)(y / factor) * out->width + x] = (float)(acc[x] / n);
                acc[x] = 0;
            }
        }
    }
    rc = 0;
done:
    if (rc)
        sv_reduced_free(out);
    free(row);
    free(frow);
    free(acc);
    sv_image_close(im);
    return rc;
}

void sv_reduced_free(sv_reduced *r)
{
    free(r->data);
    r->data = NULL;
}
