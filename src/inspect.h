/* inspect.h: `svbrdf inspect`: one pass over a capture's images, as the fit
 * reads them, and what it found per image (exposure, saturated and dark
 * samples, the largest code) and per channel (a clip left unmasked), before
 * a long fit is spent on a capture that is wrong.  No device, nothing
 * written. */
#ifndef SV_INSPECT_H
#define SV_INSPECT_H

#include "config.h"

/* Prints the table (or, with as_json, one JSON object) on stdout.  Returns
 * 0, or -1 with the message set where the fit would refuse the capture (a
 * dark or saturated frame: the table is printed first) or an image cannot
 * be read. */
int sv_run_inspect(const sv_fit_config *cfg, int as_json);

#endif
