/* outliers.h: samples that the fit cannot have meant (a shadow of the rig
 * across the sample in one photograph, a speck of dust that moved, a
 * reflection of the lamp's housing): found against the pixel's own fit,
 * masked, and the pixel fitted again (fit.outliers, docs/fit.md
 * "Outliers"). */
#ifndef SV_OUTLIERS_H
#define SV_OUTLIERS_H

#include <stdint.h>

/* A pixel's noise is taken as 1.4826 times the median absolute residual of
 * its valid samples (the standard deviation, for Gaussian noise, that a
 * few outliers do not move), but never below this fraction of the pixel's
 * mean: on a noise-free capture the residuals are rounding, and a sample
 * 1e-5 off would otherwise stand out. */
#define SV_OUTLIER_FLOOR 0.002
/* A pixel whose outliers would be more than this share of its images
 * with valid samples is left as it is: that is a fit that misses, not a few bad
 * photographs. */
#define SV_OUTLIER_MOST 0.25
/* Rounds of finding outliers and fitting again: a fit pulled by a strong
 * outlier can hide a weaker one until it is refitted without the first. */
#define SV_OUTLIER_ROUNDS 2

/* For npix pixels of nimg images of nch channels: samples s and the model
 * m at the pixel's fit, both [(k * nch + c) * npix + p]; mask[k * npix + p]
 * the capture's mask bytes (bit c: sample masked; SV_MASK_BACKGROUND).
 * An image whose valid samples of the pixel have an RMS residual over the
 * channels above `sigmas` times the pixel's noise is an outlier there
 * (over three channels a test √3 times as keen as one sample's, and a
 * shadow or a speck darkens every channel alike): its bits are all set.
 * marked[p] is 1 where the pixel got one, else 0.  scratch: nimg * nch
 * floats.  Returns the samples newly masked. */
long sv_outliers_mask(const float *s, const float *m, uint8_t *mask, int nimg, int nch, int npix,
                      double sigmas, uint8_t *marked, float *scratch);

#endif
