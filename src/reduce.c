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

/* The blocks with no opaque pixel take the mean of the others (flat, so
 * they pull no warp); valid is dropped where every block is valid. */
static int fill_invalid(sv_reduced *out, const char *path)
{
    const size_t n = (size_t)out->width * out->height;
    double sum = 0;
    size_t nvalid = 0;
    for (size_t i = 0; i < n; i++)
        if (out->valid[i]) {
            sum += out->data[i];
            nvalid++;
        }
    if (nvalid == n) {
        free(out->valid);
        out->valid = NULL;
        return 0;
    }
    if (nvalid == 0)
        return sv_error("'%s': transparent everywhere: nothing to align", path);
    for (size_t i = 0; i < n; i++)
        if (!out->valid[i])
            out->data[i] = (float)(sum / nvalid);
    return 0;
}

int sv_reduce_image(const char *path, int factor, sv_reduced *out)
{
    sv_image *im = sv_image_open(path);
    int w, h, ch, bits, rc = -1;
    uint16_t *row = NULL;
    float *frow = NULL;
    double *acc = NULL;
    int *count = NULL;   /* samples of opaque pixels in each block of the band */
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
    count = calloc((size_t)out->width, sizeof *count);
    out->data = malloc(sizeof *out->data * (size_t)out->width * out->height);
    out->valid = malloc((size_t)out->width * out->height);
    if (!row || !frow || !acc || !count || !out->data || !out->valid) {
        sv_error("out of memory for a reduced copy of '%s'", path);
        goto done;
    }
    for (int y = 0; y < out->height * factor; y++) {
        if (bits == 32 ? sv_image_read_row_float(im, frow) : sv_image_read_row(im, row)) {
            sv_error_prefix("'%s': ", path);
            goto done;
        }
        /* a pixel not fully opaque is no measurement (docs/inputs.md):
         * whatever colour it holds, it must not draw the warp */
        for (int x = 0; x < out->width * factor; x++) {
            if (!sv_image_opaque(im, x))
                continue;
            for (int c = 0; c < ch; c++)
                acc[x / factor] += bits == 32 ? frow[(size_t)x * ch + c] : row[(size_t)x * ch + c];
            count[x / factor] += ch;
        }
        if ((y + 1) % factor == 0) {
            for (int x = 0; x < out->width; x++) {
                size_t at = (size_t)(y / factor) * out->width + x;
                out->data[at] = count[x] ? (float)(acc[x] / count[x]) : 0.0f;
                out->valid[at] = count[x] > 0;
                acc[x] = 0;
                count[x] = 0;
            }
        }
    }
    if (fill_invalid(out, path))
        goto done;
    rc = 0;
done:
    if (rc)
        sv_reduced_free(out);
    free(row);
    free(frow);
    free(acc);
    free(count);
    sv_image_close(im);
    return rc;
}

void sv_reduced_free(sv_reduced *r)
{
    free(r->data);
    free(r->valid);
    r->data = NULL;
    r->valid = NULL;
}
