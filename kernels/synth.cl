/* synth.cl: renders a synthetic capture from per-pixel ground truth with the
 * model of MODEL.md: one work-item per pixel computes all N images, so the
 * noise can be relative to the pixel's own mean signal (per channel).
 * Noise: v += relative * mean_c * g1 + sqrt(shot * max(v, 0)) * g2, with g1, g2
 * standard normals from rng.h keyed on (seed, absolute pixel index, image,
 * channel): the capture does not depend on band sizes or the device. */
/* SV_DOUBLE (synth's "precision": "double", on devices with cl_khr_fp64):
 * the model in double, so that a noise-free capture is the model to the
 * rounding of its float32 images rather than to float arithmetic, which for
 * the sharpest lobes is 1e-5 of the peak (docs/synth.md). */
#ifdef SV_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define SV_F double
#endif
#include "model.h"
#include "rng.h"
#include "capture.h"

__kernel void sv_synth(__global const float *params,
                       __global const float4 *lights,
                       int nimages, int npix,
                       uint pixel_base, uint seed,
                       float relative, float shot,
                       __global float *out, int4 at, float4 near, float4 cam, float8 lw)
{
    int p = get_global_id(0);
    if (p >= npix)
        return;
    /* near lights (near.x: their distance in pixels; near.yz: the rig's
     * axis, light_centre, x right and y down): pixel p sees each along its
     * own direction (model.h sv_near_dir); a near camera (cam.x: its
     * height in pixels over cam.yz, the images' centre) sees pixel p along
     * its own (sv_near_view); at: where the band lies (lm_starts.h
     * lane_position).  lw (2x3, row-major in s0-s5): the sample's point
     * that the pixel shows, where the lights are (synth "misalign": the
     * camera moved, the lamps stood still; else the identity) */
    int q = at.w + p;
    sv_f u = (sv_f)(at.x + q % at.z) + 0.5f, v = (sv_f)(at.y + q / at.z) + 0.5f;
    sv_f px = lw.s0 * u + lw.s1 * v + lw.s2 - near.y, py = near.z - (lw.s3 * u + lw.s4 * v + lw.s5);
    sv_f kd[SV_NCH], ks[SV_NCH], mean[SV_NCH];
    for (int c = 0; c < SV_NCH; c++) {
        kd[c] = params[(SV_P_KD + c) * npix + p];
        ks[c] = params[(SV_P_KS + c) * npix + p];
        mean[c] = 0.0f;
    }
    sv_f ax = params[SV_P_AX * npix + p], ay = params[SV_P_AY * npix + p];
    sv_f pe = params[SV_P_P * npix + p];
    sv_frame f = sv_make_frame(params[SV_P_PHIA * npix + p], params[SV_P_THN * npix + p],
                               params[SV_P_PHIN * npix + p]);
    sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
    if (cam.x > 0.0f)
        o = sv_near_view((sv_f)cam.x, 0.0f, 0.0f, u - cam.y, cam.z - v);
    sv_f ig = sv_ndf_norm(SV_DIST, pe);
    for (int k = 0; k < nimages; k++) {
        float4 l = lights[k];
        sv_vec3 i = sv_v3(l.x, l.y, l.z);
        if (near.x > 0.0f)
            i = sv_near_dir(i, (sv_f)near.x, px, py);
        sv_weights w = sv_shade_n(SV_DIST, f, i, o, ax, ay, pe, ig);
        for (int c = 0; c < SV_NCH; c++) {
            sv_f v = w.wd * kd[c] + w.ws * ks[c];
            out[(k * SV_NCH + c) * npix + p] = (float)v;
            mean[c] += v;
        }
    }
    if (relative > 0.0f || shot > 0.0f) {
        uint pix = pixel_base + (uint)p;
        for (int k = 0; k < nimages; k++) {
            for (int c = 0; c < SV_NCH; c++) {
                uint stream = (uint)(k * 4 + c);
                sv_f v = out[(k * SV_NCH + c) * npix + p];
                float g1 = sv_gauss(seed, pix, 2u * stream);
                float g2 = sv_gauss(seed, pix, 2u * stream + 1u);
                v += relative * (mean[c] / (float)nimages) * g1 + sqrt(shot * fmax(v, (sv_f)0.0f)) * g2;
                out[(k * SV_NCH + c) * npix + p] = (float)v;
            }
        }
    }
}
