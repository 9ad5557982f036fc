/* capture.h: the N images of a capture, advanced together band by band.
 * Opening checks every image's header against the first (size, channels,
 * bit depth) and the region of interest, so bad input stops the run before
 * any work.  A band comes out linearised (docs/inputs.md) in the layout of
 * kernels/capture.h, with a per-sample mask of saturated and below-black
 * samples. */
#ifndef SV_CAPTURE_H
#define SV_CAPTURE_H

#include <stddef.h>
#include <stdint.h>

#include "clipcheck.h"
#include "config.h"
#include "flatfield.h"
#include "imgread.h"

typedef struct {
    int nimages;
    size_t whole_bytes;                  /* of the images held whole (sv_image_whole_bytes) */
    int width, height, channels, bits;   /* of the source images; 32: float */
    sv_roi roi;                          /* resolved: width and height set */
    int maxcode, black, saturation;
    float *lut;                          /* code -> linear value */
    float *inv_exposure;                 /* per image: 1 / (exposure x light scale) */
    double *light_scale;                 /* calibration.white.per_image: per image, its light over
                                          * the images' mean, on the white patch; else NULL */
    double *patch_vw, *patch_ww;         /* and the patch's sums it came from (calibrate.h) */
    sv_flat_field flat;                  /* flat_field: each image's light over the sample
                                          * (coef NULL: none), divided out as rows are decoded */
    float *flat_row;                     /* a row of one image's light over the centre's, whole
                                          * width: the field's, the near light's, or both */
    double near_d;                       /* light_distance in pixels; 0: distant lights */
    double near_c[2];                    /* the rig's axis they stand around (light_centre), pixels */
    double *near_l;                      /* near lights: 3 per image, its ring's direction */
    int field_held;                      /* set by a reader that keeps only the counts
                                          * (inspect): the field is not divided out */
    float inv_irradiance[3];             /* per channel: 1 / irradiance (calibration), else 1 */
    sv_image **images;
    int nbrackets;                       /* exposure brackets (config.h) */
    sv_image **bracket_images;           /* [b * nimages + k]; NULL: none for that light */
    float *bracket_scale;                /* [b * nimages + k]: 1 / its exposure over its input's */
    uint16_t *bracket_row;               /* a row of a bracket's codes */
    float *bracket_best;                 /* per sample of a row: the scale it was filled at, 0: not */
    long filled;                         /* counted samples saturated in the inputs and
                                          * taken from a bracket */
    double bracket_in[SV_MAX_BRACKETS];  /* per bracket, over the counted samples both hold well
                                          * inside their range: the inputs' values, */
    double bracket_out[SV_MAX_BRACKETS]; /* the bracket's over its exposure, */
    long bracket_n[SV_MAX_BRACKETS];     /* and how many (brackethint.h) */
    uint16_t *row;
    float *frow;                         /* float (32-bit) images: a row of values */
    char *const *inputs;                 /* their paths, for messages */
    const char *key;                     /* and the key naming them: "inputs", "flat_field.inputs" */
    int next_row;                        /* next source row every reader is at */
    long *lit, *unsaturated;             /* per image: samples above black, below saturation */
    long *opaque;                        /* per image: samples of opaque pixels */
    double *value_sum;                   /* per image: their linear values, saturated ones left out */
    double *largest;                     /* per image: the largest code (float images: value) */
    long *code_hist;                     /* [c * (maxcode + 1) + code]: the counted samples (the
                                          * region's opaque ones) by code (sv_capture_plateau);
                                          * NULL for float images */
    sv_float_clip *float_clip;           /* float images: the same, per channel */
    float saturation_value;              /* float images: masked at or above it (INFINITY: none) */
    float *vrow;                         /* a decoded row, whole width: linear values */
    uint8_t *brow;                       /* and its per-sample mask bits */
    sv_image *mask;                      /* the mask image, or NULL */
    char *mask_path;
    uint16_t *mask_row;                  /* its row: codes, or (a float mask) */
    float *mask_frow;                    /* values */
    int mask_channels;
    /* alignment (src/warpread.c): per image its warp and a window of
     * decoded rows (linear values and mask bits, the full width) */
    const double *warps;                 /* 9 per image, or NULL */
    double *own_warps;                   /* the warps where the capture holds them itself
                                          * (read back, warpload.h), freed on close */
    struct sv_row_window *windows;
    int mask_next;                       /* next row of the mask image */
} sv_capture;

sv_capture *sv_capture_open(const sv_fit_config *cfg);
/* The same with the flat field given (copied; NULL or one without
 * coefficients: measured where cfg has flat_field, else none): a capture
 * of part of the images (the white patch) sees the light as the whole does. */
sv_capture *sv_capture_open_with_field(const sv_fit_config *cfg, const sv_flat_field *field);
/* Reads the next `rows` rows of the region of interest into
 * samples[(k * channels + c) * npix + p] and mask[k * npix + p], npix = rows * roi.width.
 * With the last band read, an image whose every sample in the region was at
 * or below the black level, or saturated, fails the read (a frame whose
 * light did not fire, or a wrong exposure), naming the file. */
int sv_capture_read_band(sv_capture *cap, int rows, float *samples, uint8_t *mask);
void sv_capture_close(sv_capture *cap);

/* Image k's light on row y (whole width) over the centre's, what the row's
 * values are divided by (docs/model.md, "A near light"): the card's field
 * (flat_field), which is the light as it falls on a flat card, with the
 * cosine of a near light's elevation at each pixel taken back out (the
 * fit's model has it), or the near light's inverse square alone.  The
 * light stood by the sample: row y is the reference's, where the images
 * are aligned. */
void sv_capture_light_row(const sv_capture *cap, int k, int y, float *g);

/* 1 where the values are divided by a light (a flat field or a near
 * light) that this reader must divide out: a reader that keeps only the
 * counts (field_held) leaves them as read. */
int sv_capture_divides_light(const sv_capture *cap);

/* Registers the images by warps (align.h's convention: image pixel = W *
 * reference pixel; 9 per image, kept by the caller): every band is then
 * resampled (Catmull-Rom bicubic) from each image at the warped positions; samples
 * that fall outside an image, or next to a masked one, are masked. */
int sv_capture_set_warps(sv_capture *cap, const double *warps, int band_rows);

/* For src/warpread.c: the next row of image k, whole width, as linear
 * values (before exposure) and per-sample mask bits; counts, of the samples
 * inside the region of interest, the lit, saturated and opaque ones, sums
 * their values and keeps the largest (what `svbrdf inspect` prints).
 * Without warps the light is divided out here (sv_capture_light_row). */
int sv_capture_decode_row(sv_capture *cap, int k, int y, float *values, uint8_t *bits);
int sv_warped_read_band(sv_capture *cap, int rows, float *samples, uint8_t *mask);
int sv_capture_mask_row(sv_capture *cap, int y, uint8_t *mask, size_t npix);
int sv_capture_check_exposure(const sv_capture *cap, int done);
/* Whether channel c's samples read so far pile up at a code below
 * saturation_level (clipcheck.h): 1 and *p filled where they do. */
int sv_capture_plateau(const sv_capture *cap, int c, sv_plateau *p);
void sv_row_windows_free(sv_capture *cap);

/* Linear value of a code (exposed for tests): transfer, black level, max code. */
double sv_linearize(int code, int transfer, int black, int maxcode);

#endif
