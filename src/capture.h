/* capture.h: the N images of a capture, advanced together band by band.
 * Opening checks every image's header against the first (size, channels,
 * bit depth) and the region of interest, so bad input stops the run before
 * any work.  A band comes out linearised (docs/inputs.md) in the layout of
 * kernels/capture.h, with a per-sample mask of saturated and below-black
 * samples. */
#ifndef SV_CAPTURE_H
#define SV_CAPTURE_H

#include <stdint.h>

#include "config.h"
#include "imgread.h"

typedef struct {
    int nimages;
    int width, height, channels, bits;   /* of the source images; 32: float */
    sv_roi roi;                          /* resolved: width and height set */
    int maxcode, black, saturation;
    float *lut;                          /* code -> linear value */
    float *inv_exposure;                 /* per image: 1 / exposure */
    float inv_irradiance[3];             /* per channel: 1 / irradiance (calibration), else 1 */
    sv_image **images;
    uint16_t *row;
    float *frow;                         /* float (32-bit) images: a row of values */
    char *const *inputs;                 /* their paths, for messages */
    int next_row;                        /* next source row every reader is at */
    long *lit, *unsaturated;             /* per image: samples above black, below saturation */
    sv_image *mask;                      /* the mask image, or NULL */
    char *mask_path;
    uint16_t *mask_row;
    int mask_channels;
} sv_capture;

sv_capture *sv_capture_open(const sv_fit_config *cfg);
/* Reads the next `rows` rows of the region of interest into
 * samples[(k * channels + c) * npix + p] and mask[k * npix + p], npix = rows * roi.width.
 * With the last band read, an image whose every sample in the region was at
 * or below the black level, or saturated, fails the read (a frame whose
 * light did not fire, or a wrong exposure), naming the file. */
int sv_capture_read_band(sv_capture *cap, int rows, float *samples, uint8_t *mask);
void sv_capture_close(sv_capture *cap);

/* Linear value of a code (exposed for tests): transfer, black level, max code. */
double sv_linearize(int code, int transfer, int black, int maxcode);

#endif
