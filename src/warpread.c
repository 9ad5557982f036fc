/* warpread.c: bands of an aligned capture.  Each image keeps a window of
 * its decoded rows (a ring of `capacity` rows, the full width): the rows
 * that the current band, warped into that image, touches.  The readers still
 * only go forward, so memory is the window, not the image. */
#include "capture.h"
#include "msg.h"
#include "../kernels/flags.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sv_row_window {
    float *values;     /* capacity rows of width * channels */
    uint8_t *bits;     /* capacity rows of width */
    int capacity;
    int next;          /* next source row to decode */
};

/* Where reference pixel centre (x + 0.5, y + 0.5) falls in image k, in that
 * image's sample coordinates (sample i at i + 0.5 -> i). */
static void warp_point(const double *W, double x, double y, double *qx, double *qy)
{
    double px = x + 0.5, py = y + 0.5;
    double d = W[6] * px + W[7] * py + W[8];
    *qx = (W[0] * px + W[1] * py + W[2]) / d - 0.5;
    *qy = (W[3] * px + W[4] * py + W[5]) / d - 0.5;
}

/* The source rows [*lo, *hi] that reference rows y0 .. y0 + rows - 1 (of the
 * region of interest's columns) need in image k. */
static void rows_needed(const sv_capture *cap, const double *W, int y0, int rows, int *lo, int *hi)
{
    double ymin = INFINITY, ymax = -INFINITY;
    const double xs[3] = {cap->roi.x, cap->roi.x + 0.5 * cap->roi.width, cap->roi.x + cap->roi.width - 1};
    const double ys[2] = {y0, y0 + rows - 1};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++) {
            double qx, qy;
            warp_point(W, xs[i], ys[j], &qx, &qy);
            ymin = fmin(ymin, qy);
            ymax = fmax(ymax, qy);
        }
    *lo = (int)floor(ymin) - 1;   /* the four rows of the bicubic taps */
    *hi = (int)floor(ymax) + 2;
    if (*lo < 0)
        *lo = 0;
    if (*hi > cap->height - 1)
        *hi = cap->height - 1;
}

/* Catmull-Rom weights of the taps at -1, 0, 1, 2 for an offset t in [0, 1). */
static void catmull_rom(float t, float w[4])
{
    float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
    w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
    w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
    w[3] = 0.5f * (t3 - t2);
}

int sv_capture_set_warps(sv_capture *cap, const double *warps, int band_rows)
{
    cap->warps = warps;
    if (!(cap->windows = calloc((size_t)cap->nimages, sizeof *cap->windows)))
        return sv_error("out of memory");
    for (int k = 0; k < cap->nimages; k++) {
        struct sv_row_window *win = &cap->windows[k];
        int span = 0;
        /* the widest window any band needs (for affine warps, every band's) */
        for (int y0 = cap->roi.y; y0 < cap->roi.y + cap->roi.height; y0 += band_rows) {
            int lo, hi, rows = cap->roi.y + cap->roi.height - y0 < band_rows
                                   ? cap->roi.y + cap->roi.height - y0 : band_rows;
            rows_needed(cap, warps + 9 * k, y0, rows, &lo, &hi);
            if (hi - lo + 1 > span)
                span = hi - lo + 1;
        }
        win->capacity = span + 2;
        win->values = malloc(sizeof(float) * (size_t)win->capacity * cap->width * cap->channels);
        win->bits = malloc((size_t)win->capacity * cap->width);
        if (!win->values || !win->bits)
            return sv_error("out of memory for the alignment window of inputs[%d] (%d rows)", k,
                            win->capacity);
    }
    return 0;
}

void sv_row_windows_free(sv_capture *cap)
{
    for (int k = 0; cap->windows && k < cap->nimages; k++) {
        free(cap->windows[k].values);
        free(cap->windows[k].bits);
    }
    free(cap->windows);
    cap->windows = NULL;
}

int sv_warped_read_band(sv_capture *cap, int rows, float *samples, uint8_t *mask)
{
    const int w = cap->roi.width, nch = cap->channels, W = cap->width;
    const size_t npix = (size_t)rows * (size_t)w;
    const int y0 = cap->next_row < cap->roi.y ? cap->roi.y : cap->next_row;
    if (y0 + rows > cap->roi.y + cap->roi.height)
        return sv_error("band of %d rows runs past the region of interest", rows);
    while (cap->mask && cap->mask_next < y0)   /* the mask is the reference's: not warped */
        if (sv_capture_mask_row(cap, 0, NULL, 0))
            return -1;
    for (int k = 0; k < cap->nimages; k++) {
        struct sv_row_window *win = &cap->windows[k];
        const double *Wk = cap->warps + 9 * k;
        int lo, hi;
        rows_needed(cap, Wk, y0, rows, &lo, &hi);
        if (hi - lo + 1 > win->capacity)
            return sv_error("inputs[%d]: the warp needs %d rows at once, more than planned (%d)", k,
                            hi - lo + 1, win->capacity);
        while (win->next <= hi) {   /* decode forward; old rows fall out of the ring */
            int slot = win->next % win->capacity;
            if (sv_capture_decode_row(cap, k, win->next, win->values + (size_t)slot * W * nch,
                                      win->bits + (size_t)slot * W))
                return -1;
            win->next++;
        }
        /* the light is divided out at the sample's point, the reference's
         * pixel: the lamps stood by the sample while the camera moved */
        const int lit = sv_capture_divides_light(cap);
        for (int y = 0; y < rows; y++) {
            if (lit)
                sv_capture_light_row(cap, k, y0 + y, cap->flat_row);
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                double qx, qy;
                warp_point(Wk, cap->roi.x + x, y0 + y, &qx, &qy);
                int ix = (int)floor(qx), iy = (int)floor(qy);
                uint8_t m = 0;
                if (ix < 1 || iy < 1 || ix + 2 >= W || iy + 2 >= cap->height ||
                    iy - 1 < win->next - win->capacity) {
                    /* outside the image (or the window): no sample */
                    for (int c = 0; c < nch; c++)
                        samples[((size_t)k * nch + c) * npix + p] = 0.0f;
                    mask[(size_t)k * npix + p] = (uint8_t)((1u << nch) - 1u);
                    continue;
                }
                /* Catmull-Rom bicubic: bilinear would damp a fine texture by
                 * up to a fifth at half-pixel offsets, and differently in
                 * every image, which the fit would read as reflectance */
                float wx[4], wy[4];
                catmull_rom((float)(qx - ix), wx);
                catmull_rom((float)(qy - iy), wy);
                float acc[3] = {0.0f, 0.0f, 0.0f};
                for (int j = 0; j < 4; j++) {
                    int slot = (iy - 1 + j) % win->capacity;
                    const float *r = win->values + (size_t)slot * W * nch;
                    const uint8_t *b = win->bits + (size_t)slot * W;
                    for (int i = 0; i < 4; i++) {
                        int xx = ix - 1 + i;
                        m |= b[xx];   /* next to a masked sample: masked */
                        for (int c = 0; c < nch; c++)
                            acc[c] += wy[j] * wx[i] * r[(size_t)xx * nch + c];
                    }
                }
                const float g = lit ? cap->flat_row[cap->roi.x + x] : 1.0f;
                for (int c = 0; c < nch; c++)
                    samples[((size_t)k * nch + c) * npix + p] =
                        acc[c] / g * cap->inv_exposure[k] * cap->inv_irradiance[c];
                mask[(size_t)k * npix + p] = m;
            }
        }
    }
    for (int y = 0; y < rows; y++)
        if (sv_capture_mask_row(cap, y, mask, npix))
            return -1;
    cap->next_row = y0 + rows;
    return sv_capture_check_exposure(cap, cap->next_row >= cap->roi.y + cap->roi.height);
}
