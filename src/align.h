/* align.h: registration of every capture image to a reference image
 * (docs/inputs.md, "Alignment"): OpenCV's ECC (findTransformECC) on reduced
 * gray copies made while the images stream, with the motion model of the
 * configuration; the warps come back at full resolution.
 *
 * A warp W (3x3, row-major) maps a point of the reference image to the
 * same point of the other image, in pixels with pixel (x, y) covering
 * [x, x+1) x [y, y+1) (centre x + 0.5, y + 0.5): image(W p) = reference(p). */
#ifndef SV_ALIGN_H
#define SV_ALIGN_H

#include "config.h"
#include "flatfield.h"

typedef struct {
    double w[9];
    double cc;       /* ECC's correlation coefficient at the end, 1 for the reference */
    int aligned;     /* 0: failed, used as it is (on_failure "skip") */
} sv_warp;

/* warps[cfg->ninputs]; prints a line per image unless quiet.  Fails, naming
 * the image, when one does not converge and on_failure is "stop".  The
 * images are registered with their light made even (alignlight.h): field
 * is the measured flat field, or NULL where there is none. */
int sv_align_estimate(const sv_fit_config *cfg, const sv_flat_field *field, sv_warp *warps);
/* The warps as JSON (cJSON, malloc'ed text): what `svbrdf align` writes and
 * maps.json holds. */
char *sv_align_json(const sv_fit_config *cfg, const sv_warp *warps);

/* The ECC step itself (ecc.cpp, OpenCV): template and image reduced,
 * warp in/out in their pixel-centre coordinates (OpenCV's); valid (1 where
 * both hold a measurement, NULL: everywhere) keeps ECC to those pixels. */
int sv_ecc(const float *templ, const float *image, const unsigned char *valid, int width,
           int height, int model, int iterations, double epsilon, double warp[9], double *cc);

#endif
