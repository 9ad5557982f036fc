/* flags.h: the per-pixel flag word written to the `flags` map.
 * Shared by kernels and host; the meaning of each bit is documented in
 * docs/maps.md and listed in maps.json. */
#ifndef SV_FLAGS_H
#define SV_FLAGS_H

#define SV_FLAG_MASKED        (1u << 0)  /* some samples were masked (saturated, below black level, transparent); not a missing shot's */
#define SV_FLAG_ISOTROPIC     (1u << 1)  /* alpha_x/alpha_y < 1.05, or not told from round (below) */
#define SV_FLAG_NO_SIGNAL     (1u << 2)  /* (almost) no light reflected: nothing to fit */
#define SV_FLAG_AT_BOUND      (1u << 3)  /* a parameter sits at a bound of its range */
#define SV_FLAG_NOT_CONVERGED (1u << 4)  /* the iterative fit stopped before converging */
#define SV_FLAG_ILL_DETERMINED (1u << 5) /* the capture does not determine every parameter */
#define SV_FLAG_ESTIMATE_ONLY (1u << 6)  /* values are the Fourier estimates, not a full fit */
#define SV_FLAG_TOO_FEW_SAMPLES (1u << 7) /* fewer valid samples than unknowns in some ring */
#define SV_FLAG_BACKGROUND    (1u << 8)  /* outside the mask image: not fitted, every value 0 */
#define SV_FLAG_RELIGHT_UNCERTAIN (1u << 9) /* sigma_relight > 0.1: relit elsewhere, may be 10% off */
#define SV_FLAG_OUTLIERS      (1u << 10) /* fit.outliers masked samples far off the fit, and fitted it again */
#define SV_FLAG_COUNT 11

/* The isotropic flag's standard errors of phi_a, in radians (kernels/lm_finish.h,
 * finish_pixels; docs/fit.md): above SV_ISO_SIGMA_PHIA the anisotropy the
 * capture sees (its azimuthal second harmonic) is within two standard
 * errors of none; below SV_ISO_SIGMA_PHIA_KNOWN (0.29 deg, about twice
 * issue 3's median phi_a bound at 1% noise) the axis is measured, and a
 * roughness ratio within two standard errors of 1 does not make the lobe
 * round */
#define SV_ISO_SIGMA_PHIA 0.25f
#define SV_ISO_SIGMA_PHIA_KNOWN 0.005f

/* In the per-sample mask bytes (capture.h): the mask image marks the pixel
 * as background, on every image's byte. */
#define SV_MASK_BACKGROUND 0x80
/* A missing shot's samples (docs/inputs.md): masked at every pixel, which
 * says nothing of one pixel, so they do not make a pixel `masked`. */
#define SV_MASK_MISSING 0x40

#endif
