/* flatfield.h: a light that is not even over the sample (a lamp near it, a
 * flash's cone, the lens's vignetting), measured on photographs of a flat
 * white card under each light of the capture (docs/inputs.md, "Flat
 * field"): per image a smooth field, a polynomial in the image coordinates
 * fitted to its card's luminance, scaled to 1 at the images' centre (the
 * rig's axis, which every light of a ring lights alike). capture.c divides
 * each image's samples by its field as it decodes them (an aligned
 * capture's after the warp, warpread.c), so every reader of the capture
 * sees an even light; alignment evens its reduced copies by it too
 * (alignlight.h). */
#ifndef SV_FLATFIELD_H
#define SV_FLATFIELD_H

#include "config.h"

#include <stddef.h>

enum { SV_FLAT_MAX_TERMS = (SV_FLAT_MAX_DEGREE + 1) * (SV_FLAT_MAX_DEGREE + 2) / 2 };

typedef struct {
    int degree, nterms, nimages;
    int width, height;     /* of the images: u = 2 (x + 0.5) / width - 1, v likewise */
    double *coef;          /* nimages x nterms: of u^i v^j, i + j <= degree, by total degree */
    double axis[2];        /* where each field is 1: the rig's axis, pixels */
    double axis_given[2];  /* light_centre as configured (NaN: the images' centre), for messages */
    double lo, hi;         /* the fields' least and largest value over the region */
    int lo_image, hi_image;
} sv_flat_field;

/* Reads cfg->flat_field's images (linearised as the capture is, no mask,
 * exposure or registration), down to the last row of flat_field.region
 * (the whole image where not given: it must hold the images' centre), and
 * fits each image's field over the region. 0, or -1 with a message naming
 * the key and the image (too few valid samples, a field that falls near 0
 * in the fit's roi: not a card under that light). */
int sv_flat_field_measure(const sv_fit_config *cfg, sv_flat_field *ff);
int sv_flat_field_copy(sv_flat_field *dst, const sv_flat_field *src);
/* g[x] = image k's field at column x of row y, for every x < width. */
void sv_flat_field_row(const sv_flat_field *ff, int k, int y, float *g);
void sv_flat_field_free(sv_flat_field *ff);
/* "degree 3: the light over the region from 0.7173 (inputs[16]) to 1.4465
 * (inputs[16]) of that at the images' centre", into buf. */
const char *sv_flat_field_describe(const sv_flat_field *ff, char *buf, size_t n);

#endif
