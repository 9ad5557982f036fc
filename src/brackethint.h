/* brackethint.h: whether each exposure bracket's images read as their
 * inputs do once its exposure is divided out, on the samples both hold
 * well inside their range (capture.c counts them as it fills): a bracket
 * given the wrong exposure fills the highlights that much too bright or
 * too dark, which no other check would show.  fit looks as the bands are
 * read and says it once; inspect prints each bracket's figure. */
#ifndef SV_BRACKETHINT_H
#define SV_BRACKETHINT_H

#include "capture.h"

/* Bracket b's inputs over its scaled values, summed over the samples both
 * hold (1 where its exposure is right), and how many there were.  0 where
 * fewer than SV_BRACKET_MIN_SAMPLES: too few to judge. */
#define SV_BRACKET_MIN_SAMPLES 1000
int sv_bracket_ratio(const sv_capture *cap, int b, double *ratio, long *n);

/* Warns (stderr) of each bracket whose ratio is off 1 by more than
 * SV_BRACKET_TOLERANCE, naming the exposure it measures; FILE names the
 * configuration; progress_shown (a progress line on the terminal:
 * sv_progress_on_screen) is ended first.  1 when it warned. */
#define SV_BRACKET_TOLERANCE 0.02
int sv_bracket_warn(const char *file, const sv_fit_config *cfg, const sv_capture *cap, int progress_shown);

/* Bracket b's exposure as the configuration gives it, into BUF: "0.25", or
 * "from EXIF". */
const char *sv_bracket_exposure_text(const sv_fit_config *cfg, int b, char *buf, size_t n);

#endif
