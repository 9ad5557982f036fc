/* fitshare.h: one band fitted by several devices at once (docs/fit.md,
 * "Several devices").  The band is cut into chunks of pixels; one thread
 * per device takes the next chunk whenever it is free, so a fast device
 * takes more.  The kernels are per pixel, so the results do not depend on
 * which device took which chunk, bit for bit when the devices are of one
 * implementation. */
#ifndef SV_FITSHARE_H
#define SV_FITSHARE_H

#include "fitdev.h"

typedef struct {
    long long pixels;              /* taken by the device so far */
    double t_stage[ST_COUNT];      /* its time per stage */
} sv_share_stats;

/* Every device must have buffers for tiles of at least chunk pixels. On a
 * failure the message names the device. */
int sv_fit_band_shared(sv_fit_device *devs, int ndev, const sv_fit_config *cfg, const sv_geometry *g,
                       int npix, int nch, sv_band_at at, const float *samples, const uint8_t *mask,
                       float *params, uint32_t *flags, int chunk, sv_share_stats *stats);

#endif
