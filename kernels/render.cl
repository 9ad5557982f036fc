/* render.cl: the maps rendered under one light and one view, with the model
 * of MODEL.md (model.h, the code the fit runs): one work-item per pixel.
 * light and view are unit directions in the material frame (docs/model.md),
 * the light's irradiance 1: out[c * npix + p] is what a capture in the
 * maps' units would record. */
#include "model.h"
#include "capture.h"

__kernel void sv_render(__global const float *params, int npix, float4 light, float4 view,
                        __global float *out)
{
    int p = get_global_id(0);
    if (p >= npix)
        return;
    float ax = params[SV_P_AX * npix + p], ay = params[SV_P_AY * npix + p];
    float pe = params[SV_P_P * npix + p];
    sv_frame f = sv_make_frame(params[SV_P_PHIA * npix + p], params[SV_P_THN * npix + p],
                               params[SV_P_PHIN * npix + p]);
    sv_weights w = sv_shade_n(SV_DIST, f, sv_v3(light.x, light.y, light.z),
                              sv_v3(view.x, view.y, view.z), fmax(ax, 1e-4f), fmax(ay, 1e-4f), pe,
                              sv_ndf_norm(SV_DIST, pe));
    for (int c = 0; c < SV_NCH; c++) {
        float v = w.wd * params[(SV_P_KD + c) * npix + p] + w.ws * params[(SV_P_KS + c) * npix + p];
        out[c * npix + p] = isfinite(v) ? v : 0.0f;
    }
}
