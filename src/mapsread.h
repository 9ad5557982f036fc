/* mapsread.h: a folder of fitted (or ground-truth) maps read back as
 * parameter planes (kernels/params.h) for rendering: maps.json for the
 * distribution, then kd, ks, alpha_x, alpha_y, phi_a, normal (and p for
 * exppow) from their OpenEXR files, whole (docs/render.md); and residual,
 * sigma_* and flags where a fit wrote them. */
#ifndef SV_MAPSREAD_H
#define SV_MAPSREAD_H

#include <stdint.h>

typedef struct {
    int width, height, channels, distribution;
    float *params;     /* SV_P_COUNT planes of width * height */
    double irradiance[3];  /* absolute maps: the irradiance their fit divided out; else 1 */
    /* a fit's further maps, when the folder has them: residual and standard
     * errors in their planes (SV_P_RESID, SV_P_SIG_*), and the flag words */
    int has_residual, has_sigma;
    uint32_t *flags;       /* NULL without flags.exr */
} sv_maps_data;

int sv_maps_load(const char *dir, sv_maps_data *m);
void sv_maps_data_free(sv_maps_data *m);

#endif
