/* scenes.h: procedural ground truth for synthetic captures (docs/synth.md).
 * A scene gives every pixel a canonical parameter set (alpha_x >= alpha_y);
 * a band of rows is made on demand, so a capture of any size streams. */
#ifndef SV_SCENES_H
#define SV_SCENES_H

#include "config.h"

/* Fills params[j * rows * width + p] (kernels/params.h) for rows y0 .. y0+rows-1.
 * warp (2x3, row-major, or NULL): pixel centre p of the image shows the
 * scene at warp * (p, 1) of the reference image. */
void sv_scene_band(const sv_synth_config *cfg, int y0, int rows, const double *warp, float *params);

#endif
