/* calibrate.c: the irradiance from a white patch. */
#include "calibrate.h"
#include "capture.h"
#include "msg.h"

#include <math.h>
#include <stdlib.h>

int sv_calibrate(const sv_fit_config *cfg, const sv_geometry *geo, int channels, double E[3])
{
    const sv_roi *r = &cfg->calibration.white;
    sv_fit_config patch = *cfg;   /* the same inputs, cropped to the patch, no mask */
    sv_capture *cap = NULL;
    float *samples = NULL;
    uint8_t *mask = NULL;
    int rc = -1;
    if (cfg->calibration.mode == SV_CALIB_IRRADIANCE) {
        for (int c = 0; c < 3; c++)
            E[c] = cfg->calibration.irradiance[c];
        return 0;
    }
    if ((long)r->width * r->height > SV_CALIB_MAX_PIXELS)
        return sv_error("calibration.white: a patch of %dx%d pixels is larger than needed "
                        "(at most %d pixels)", r->width, r->height, SV_CALIB_MAX_PIXELS);
    patch.roi = *r;
    patch.mask = NULL;
    if (!(cap = sv_capture_open(&patch))) {
        sv_error_prefix("calibration.white: ");
        return -1;
    }
    const size_t npix = (size_t)r->width * r->height;
    samples = malloc(sizeof(float) * geo->nimages * channels * npix);
    mask = malloc((size_t)geo->nimages * npix);
    if (!samples || !mask) {
        sv_error("out of memory for the white patch");
        goto done;
    }
    if (sv_capture_read_band(cap, r->height, samples, mask)) {
        sv_error_prefix("calibration.white: ");
        goto done;
    }
    for (int c = 0; c < channels; c++) {
        /* least squares over the valid samples: E = sum v w / sum w^2 */
        double vw = 0, ww = 0;
        for (int k = 0; k < geo->nimages; k++) {
            double w = cfg->calibration.albedo * fmax(geo->lights[4 * k + 2], 0.0) / M_PI;
            for (size_t p = 0; p < npix; p++) {
                if ((mask[(size_t)k * npix + p] >> c) & 1)
                    continue;
                vw += samples[((size_t)k * channels + c) * npix + p] * w;
                ww += w * w;
            }
        }
        E[c] = ww > 0 ? vw / ww : 0;
        if (!(E[c] > 0)) {
            sv_error("calibration.white: the patch at x %d, y %d (%dx%d) reflects no light in "
                     "channel %d", r->x, r->y, r->width, r->height, c);
            goto done;
        }
    }
    for (int c = channels; c < 3; c++)
        E[c] = E[channels - 1];
    rc = 0;
done:
    free(samples);
    free(mask);
    sv_capture_close(cap);
    return rc;
}
