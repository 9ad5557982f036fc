/* alignlight.h: the light made even over the reduced copies that
 * alignment registers.  A lamp a few sample widths away lights one side of
 * the sample more than the other, and differently in every image: ECC,
 * which allows one gain and one offset per image, then matches the light's
 * slope instead of the texture (it fails on tests/test_align.sh's scene
 * with lamps 3 widths away).  Each reduced copy is divided by what a white
 * card shows under its light: the flat field where one is measured, else
 * the near light's inverse square and cosine (docs/model.md, "A near
 * light"). */
#ifndef SV_ALIGNLIGHT_H
#define SV_ALIGNLIGHT_H

#include "config.h"
#include "flatfield.h"
#include "reduce.h"

/* Image k's copy r (of w x h images) divided by its light over the centre's;
 * field: the measured flat field, or NULL / without coefficients.  Nothing
 * to do (returns 0 untouched) without light_distance or a field; -1 with a
 * message where light_centre lies outside the images or memory is short. */
int sv_align_even_light(const sv_fit_config *cfg, const sv_flat_field *field, int k, int w, int h,
                        sv_reduced *r);

#endif
