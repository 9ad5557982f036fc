/* warpload.h: an aligned fit's warps read back from the warps.json beside
 * its maps, so that what reads the capture again to compare the maps with
 * it (render --capture, report --capture) sees each pixel's samples where
 * the fit saw them, not where the moved camera put them. */
#ifndef SV_WARPLOAD_H
#define SV_WARPLOAD_H

#include "capture.h"
#include "config.h"

/* Where cfg has "align": reads MAPS_DIR/warps.json (align.h's format, one
 * warp per input) and registers cap's images by them for bands of up to
 * band_rows rows (the capture keeps them and frees them on close).
 * Nothing to do without "align".  -1 with a message naming the file where
 * it is missing, not JSON, or holds another number of images than cfg's
 * inputs. */
int sv_capture_warps_from(sv_capture *cap, const sv_fit_config *cfg, const char *maps_dir, int band_rows);

#endif
