/* calibrate.h: the irradiance that makes kd and ks absolute (docs/inputs.md,
 * "Calibration"): given in the configuration, or measured on a white patch
 * of known albedo, flat and diffuse, whose every valid sample is
 * v = albedo E (n.l) / pi with n = z. */
#ifndef SV_CALIBRATE_H
#define SV_CALIBRATE_H

#include "config.h"
#include "geometry.h"

/* The patch is read by a capture of its own (the rows down to it are
 * decoded once more); at most this many pixels. */
#define SV_CALIB_MAX_PIXELS (1 << 20)

/* E[c] for channels c < channels; 0, or -1 with a message naming the key. */
int sv_calibrate(const sv_fit_config *cfg, const sv_geometry *geo, int channels, double E[3]);

#endif
