/* scenes.h: procedural ground truth for synthetic captures (docs/synth.md).
 * A scene gives every pixel a canonical parameter set (alpha_x >= alpha_y);
 * a band of rows is made on demand, so a capture of any size streams. */
#ifndef SV_SCENES_H
#define SV_SCENES_H

#include "config.h"

/* Fills params[j * rows * width + p] (kernels/params.h) for rows y0 .. y0+rows-1. */
void sv_scene_band(const sv_synth_config *cfg, int y0, int rows, float *params);

#endif
