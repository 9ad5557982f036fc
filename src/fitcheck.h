/* fitcheck.h: what svbrdf fit checks of a capture before any work
 * (fitcheck.c).  sv_fit_check_samples refuses (-1, with a message); the
 * others warn or hint and go on. */
#ifndef SV_FITCHECK_H
#define SV_FITCHECK_H

#include "capture.h"
#include "config.h"

/* Whether each pixel's NCH channels of every image outnumber the model's
 * unknowns: 0, or -1 (a warning only for a short one-ring capture) */
int sv_fit_check_samples(const sv_fit_config *cfg, int nch);
/* every light at one elevation: what that leaves free, and how to fix it */
void sv_fit_hint_one_elevation(const sv_fit_config *cfg);
/* a PNG tagged with another encoding than the configuration's transfer */
void sv_fit_check_transfer(const sv_fit_config *cfg, const sv_capture *cap);
/* photos whose EXIF settings differ while "exposure" does not say so */
void sv_fit_check_exif(const sv_fit_config *cfg);
/* inputs that hold more than one full-resolution page */
void sv_fit_check_pages(const sv_fit_config *cfg, const sv_capture *cap);

#endif
