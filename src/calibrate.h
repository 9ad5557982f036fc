/* calibrate.h: the irradiance that makes kd and ks absolute (docs/inputs.md,
 * "Calibration"): given in the configuration, or measured on a white patch
 * of known albedo, flat and diffuse, whose every valid sample is
 * v = albedo E (n.l) / pi with n = z; with "per_image", each image's light
 * measured on the patch too, and divided out (a flash that fires a little
 * brighter or dimmer each time). */
#ifndef SV_CALIBRATE_H
#define SV_CALIBRATE_H

#include "capture.h"
#include "config.h"

/* The patch is read by a capture of its own (the rows down to it are
 * decoded once more); at most this many pixels. */
#define SV_CALIB_MAX_PIXELS (1 << 20)

/* Least-squares sums over the patch's valid samples, exposure applied, per
 * image k and channel c < *channels (the images'): vw[3k + c] = sum v w_k,
 * ww[3k + c] = sum w_k^2, w_k = albedo cos(theta_k) / pi (image k's own
 * irradiance is vw / ww), seen through the capture's flat field (field).
 * 0, or -1 with a message naming the key. */
int sv_patch_sums(const sv_fit_config *cfg, const sv_flat_field *field, int *channels, double *vw,
                  double *ww);

/* Each image's light relative to the images' mean, from the sums:
 * scale[k] = E_k / mean E, E_k = sum over channels of vw / ww. -1 with a
 * message naming the image where its patch holds no valid sample or no
 * light. */
int sv_light_scales(const sv_fit_config *cfg, int channels, const double *vw, const double *ww,
                    double *scale);

/* "from 0.9138 (inputs[16]) to 1.0614 (inputs[8]) of the images' mean":
 * the capture's smallest and largest light scale (it has them), into buf. */
const char *sv_light_scale_describe(const sv_capture *cap, char *buf, size_t n);

/* E[c] for the capture's channels (the last one's copied to the rest): the
 * given irradiance, or the least squares over the patch of every image,
 * its samples divided by the image's light scale where the capture has
 * them (the sums it holds are used, not read again). 0, or -1 with a
 * message naming the key. */
int sv_calibrate(const sv_fit_config *cfg, const sv_capture *cap, double E[3]);

#endif
