/* scenes.c: the synthetic scenes.  Brightness is set per pixel so that the
 * brightest specular sample of the capture is `ratio` times the mean diffuse
 * level and their sum stays near `level` (at most 0.85) of full scale,
 * leaving headroom for noise. */
#include "scenes.h"
#include "geometry.h"
#include "../kernels/model.h"
#include "../kernels/rng.h"

#include <stddef.h>

typedef struct {
    float color[3];     /* diffuse colour, normalised below */
    float tint[3];      /* specular colour */
    float ratio;        /* specular peak / diffuse level (luminance); < 0: no diffuse */
    float level;        /* diffuse level + peak, fraction of full scale */
    float ax, ay, p, phi_a, theta_n, phi_n;
} texel;

static float cmax(const float c[3]) { return fmax(c[0], fmax(c[1], c[2])); }

static float rnd(uint seed, uint pixel, uint stream)
{
    return sv_uniform(sv_hash32(seed ^ sv_hash32(pixel * 16u + stream + 0x51ed27u)));
}

static void set_color(texel *t, float r, float g, float b)
{
    t->color[0] = r;
    t->color[1] = g;
    t->color[2] = b;
    t->tint[0] = t->tint[1] = t->tint[2] = 1.0f;
}

/* The scene at the point (cx, cy) of the reference image, in pixels (pixel
 * (x, y) has its centre at x + 0.5, y + 0.5): continuous, so that images
 * warped by sub-pixel shifts can be rendered (synth "misalign"). */
static texel scene_texel(const sv_synth_config *cfg, float cx, float cy)
{
    texel t;
    const float w = (float)cfg->width, h = (float)cfg->height;
    const float fx = cx / w, fy = cy / h;
    const int x = (int)floor(fmin(fmax(cx, 0.0f), w - 0.5f)), y = (int)floor(fmin(fmax(cy, 0.0f), h - 0.5f));
    set_color(&t, 0.8f, 0.55f, 0.35f);
    t.ratio = 4.0f;
    t.level = 0.85f;
    t.ax = 0.30f;
    t.ay = 0.10f;
    t.p = (float)cfg->exppow_p;
    t.phi_a = 30.0f * SV_PI / 180.0f;
    t.theta_n = 0.0f;
    t.phi_n = 0.0f;
    switch (cfg->scene) {
    case SV_SCENE_STRIPES: {
        /* diagonal stripes of three brushing directions, like the paper's phone case */
        static const float dirs[3] = {15.0f, 75.0f, 135.0f};
        static const float cols[3][3] = {{0.7f, 0.2f, 0.2f}, {0.2f, 0.6f, 0.3f}, {0.25f, 0.3f, 0.8f}};
        int s = (int)((float)(x + y) / (0.125f * (w + h) / 2.0f + 1.0f)) % 3;
        set_color(&t, cols[s][0], cols[s][1], cols[s][2]);
        t.phi_a = dirs[s] * SV_PI / 180.0f;
        t.ax = 0.25f;
        t.ay = 0.07f;
        break;
    }
    case SV_SCENE_DISC: {
        /* a disc brushed in circles, like the paper's amulet: the axis turns
         * with the angle around the centre, roughness grows with the radius */
        float dx = fx - 0.5f, dy = 0.5f - fy;   /* +y up */
        float r = sqrt(dx * dx + dy * dy) / 0.45f;
        if (r < 1.0f) {
            float ang = atan2(dy, dx);
            t.phi_a = ang < 0.0f ? ang + SV_PI : ang;
            if (t.phi_a >= SV_PI)
                t.phi_a -= SV_PI;
            t.ay = 0.05f + 0.20f * r;
            t.ax = fmin(3.0f * t.ay, 1.0f);
            set_color(&t, 0.85f, 0.65f, 0.3f);
            t.ratio = 6.0f;
        } else {
            set_color(&t, 0.5f, 0.5f, 0.55f);
            t.ax = t.ay = 0.4f;
            t.ratio = 0.5f;
        }
        break;
    }
    case SV_SCENE_TILTED: {
        /* normals tilted 5-15 degrees in the central region */
        t.phi_a = 60.0f * SV_PI / 180.0f;
        if (fx > 0.2f && fx < 0.8f && fy > 0.2f && fy < 0.8f) {
            t.theta_n = (5.0f + 10.0f * (fx - 0.2f) / 0.6f) * SV_PI / 180.0f;
            t.phi_n = 2.0f * SV_PI * (fy - 0.2f) / 0.6f;
        }
        break;
    }
    case SV_SCENE_POPULATION: {
        const sv_population *pop = &cfg->population;
        uint pix = (uint)y * (uint)cfg->width + (uint)x, s = cfg->seed * 7919u + 17u;
        float u = rnd(s, pix, 0);
        t.ay = (float)(pop->alpha_y[0] + (pop->alpha_y[1] - pop->alpha_y[0]) * rnd(s, pix, 1));
        t.ax = fmin(t.ay * (float)(pop->anisotropy[0] +
                                   (pop->anisotropy[1] - pop->anisotropy[0]) * rnd(s, pix, 2)),
                    1.0f);
        t.phi_a = SV_PI * rnd(s, pix, 3);
        if (t.phi_a >= SV_PI)
            t.phi_a = 0.0f;
        t.theta_n = (float)pop->tilt_max * rnd(s, pix, 4);
        t.phi_n = 2.0f * SV_PI * rnd(s, pix, 5);
        if (t.phi_n >= 2.0f * SV_PI)
            t.phi_n = 0.0f;
        t.ratio = (float)(pop->peak_ratio[0] + (pop->peak_ratio[1] - pop->peak_ratio[0]) * rnd(s, pix, 6));
        set_color(&t, 0.3f + 0.7f * rnd(s, pix, 7), 0.3f + 0.7f * rnd(s, pix, 8),
                  0.3f + 0.7f * rnd(s, pix, 9));
        for (int c = 0; c < 3; c++)
            t.tint[c] = 0.85f + 0.15f * rnd(s, pix, 10 + (uint)c);
        t.level = 0.45f + 0.4f * u;
        break;
    }
    case SV_SCENE_TEXTURE: {
        /* smooth colour and brushing that vary over the image, mostly
         * diffuse: something to align images on (synth "misalign") */
        float u = 2.0f * SV_PI * fx, v = 2.0f * SV_PI * fy;
        float a = 0.5f + 0.5f * sin(3.0f * u + 1.5f * sin(2.0f * v));
        float b = 0.5f + 0.5f * sin(2.0f * v + 1.2f * cos(3.0f * u));
        set_color(&t, 0.25f + 0.65f * a, 0.3f + 0.5f * b, 0.2f + 0.6f * (1.0f - a) * b);
        t.phi_a = SV_PI * (0.5f + 0.45f * sin(u + v));
        t.level = 0.25f + 0.6f * a * (0.4f + 0.6f * b);   /* brightness varies too */
        {
            /* and a fine grain, band-limited (plane waves of 5 to 12 pixels)
             * so that it can be sampled anywhere: what real materials show
             * and alignment needs beside broad, moving highlights */
            float g = 0.0f;
            for (uint j = 0; j < 12u; j++) {
                float ang = 2.0f * SV_PI * rnd(cfg->seed, 1000003u + j, 0);
                float len = 5.0f + 7.0f * rnd(cfg->seed, 1000003u + j, 1);
                float ph = 2.0f * SV_PI * rnd(cfg->seed, 1000003u + j, 2);
                g += cos(2.0f * SV_PI * (cx * cos(ang) + cy * sin(ang)) / len + ph);
            }
            t.level *= 1.0f + 0.25f * g / sqrt(12.0f);
        }
        t.ratio = 0.5f;
        break;
    }
    case SV_SCENE_EXTREMES: {
        /* eight columns of what a fit must survive, phi_a turning down
         * each column: no light, pure diffuse, pure specular, isotropic,
         * the sharpest lobe, the roughest, the steepest tilt, barely lit */
        int col = (int)(fx * 8.0f);
        t.phi_a = SV_PI * fy;
        if (t.phi_a >= SV_PI)
            t.phi_a = 0.0f;
        switch (col) {
        case 0: t.level = 0.0f; break;
        case 1: t.ratio = 0.0f; break;
        case 2: t.ratio = -1.0f; break;
        case 3: t.ax = t.ay = 0.2f; break;
        case 4: t.ax = 0.3f; t.ay = 0.01f; break;
        case 5: t.ax = t.ay = 1.0f; break;
        case 6: t.theta_n = 19.5f * SV_PI / 180.0f; t.phi_n = 2.0f * SV_PI * fy; break;
        default: t.level = 0.002f; break;
        }
        break;
    }
    default:
        break;
    }
    return t;
}

void sv_scene_band(const sv_synth_config *cfg, int y0, int rows, const double *warp, float *params)
{
    const size_t npix = (size_t)rows * (size_t)cfg->width;
    for (int y = 0; y < rows; y++) {
        for (int x = 0; x < cfg->width; x++) {
            size_t p = (size_t)y * cfg->width + x;
            double px = x + 0.5, py = y0 + y + 0.5;
            if (warp) {   /* this image's pixel shows the reference's point warp(p) */
                double qx = warp[0] * px + warp[1] * py + warp[2];
                double qy = warp[3] * px + warp[4] * py + warp[5];
                px = qx;
                py = qy;
            }
            texel t = scene_texel(cfg, (float)px, (float)py);
            float p_exp = cfg->distribution == SV_DIST_EXPPOW ? t.p : 1.0f;
            /* the brightest specular sample and the mean diffuse weight over
             * every light of the capture, with the pixel's own normal */
            sv_frame f = sv_make_frame(t.phi_a, t.theta_n, t.phi_n);
            sv_vec3 o = sv_v3(0.0f, 0.0f, 1.0f);
            float ws_max = 0.0f, wd_mean = 0.0f;
            int nl = 0;
            for (int r = 0; r < cfg->nrings; r++)
                for (int k = 0; k < cfg->rings[r].n; k++, nl++) {
                    sv_vec3 i = sv_dir((float)sv_ring_elevation(&cfg->rings[r], k),
                                       (float)sv_ring_azimuth(&cfg->rings[r], k));
                    sv_weights w = sv_shade(cfg->distribution, f, i, o, t.ax, t.ay, p_exp);
                    ws_max = fmax(ws_max, w.ws);
                    wd_mean += w.wd;
                }
            wd_mean /= (float)nl;
            float diffuse = t.ratio < 0.0f ? 0.0f : t.level / (1.0f + t.ratio);
            float kd_l = diffuse / wd_mean;
            float ks_l = t.ratio < 0.0f ? t.level / ws_max : t.ratio * diffuse / ws_max;
            if (!(ws_max > 1e-20f))
                ks_l = 0.0f;   /* a lobe no light of the capture sees: nothing to scale */
            float cl = cmax(t.color), tl = cmax(t.tint);
            float ax = t.ax, ay = t.ay;
            float pa = sv_canonicalize(&ax, &ay, t.phi_a, t.theta_n, t.phi_n);
            for (int c = 0; c < 3; c++) {
                int cc = cfg->channels == 1 ? -1 : c;
                params[(SV_P_KD + c) * npix + p] = cc < 0 ? kd_l : kd_l * t.color[c] / cl;
                params[(SV_P_KS + c) * npix + p] = cc < 0 ? ks_l : ks_l * t.tint[c] / tl;
            }
            const sv_roi *wp = &cfg->white_patch;
            int sx = (int)floor(px), sy = (int)floor(py);   /* the scene's pixel */
            if (wp->width && sx >= wp->x && sx < wp->x + wp->width && sy >= wp->y &&
                sy < wp->y + wp->height) {
                /* the white reference: flat, diffuse, of known albedo */
                for (int c = 0; c < 3; c++) {
                    params[(SV_P_KD + c) * npix + p] = (float)cfg->white_albedo;
                    params[(SV_P_KS + c) * npix + p] = 0.0f;
                }
                ax = ay = 0.3f;
                pa = 0.0f;
                t.theta_n = t.phi_n = 0.0f;
            }
            params[SV_P_AX * npix + p] = ax;
            params[SV_P_AY * npix + p] = ay;
            params[SV_P_P * npix + p] = p_exp;
            params[SV_P_PHIA * npix + p] = pa;
            params[SV_P_THN * npix + p] = t.theta_n;
            params[SV_P_PHIN * npix + p] = t.phi_n;
            for (int j = SV_P_RESID; j < SV_P_COUNT; j++)
                params[j * npix + p] = 0.0f;
        }
    }
}
