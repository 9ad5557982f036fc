/* cliphint.h: says where a channel's samples pile up at a code below
 * saturation_level, or a float image's at a value below saturation_value
 * (clipcheck.h): highlights clipped there are taken as data.  fit looks
 * after each band is read and says it once, as soon as it shows, so that a
 * long run on a clipped capture need not end before the user knows; the
 * cure is the configuration's, so the run goes on.  inspect says it after
 * its pass. */
#ifndef SV_CLIPHINT_H
#define SV_CLIPHINT_H

#include "capture.h"

/* Warns (stderr) per channel with a spike, then the setting that masks the
 * lowest; FILE names the configuration.  rows_read < rows says the figures
 * are of the rows read so far; progress_shown (a progress line on the
 * terminal: sv_progress_on_screen) is ended first.
 * Returns 1 when it warned, else 0. */
int sv_clip_warn(const char *file, const sv_capture *cap, int rows_read, int rows, int progress_shown);

#endif
