/* model.h: the reflectance model of docs/model.md (MODEL.md), written once
 * for the kernels and the host.  Frame: +x = increasing column, +y = up on
 * screen (decreasing row), +z = towards the camera; azimuths counter-clockwise
 * from +x.  Every function is pure and float. */
#ifndef SV_MODEL_H
#define SV_MODEL_H

#include "sv_port.h"
#include "params.h"

typedef struct { float x, y, z; } sv_vec3;

SV_FN sv_vec3 sv_v3(float x, float y, float z) { sv_vec3 v; v.x = x; v.y = y; v.z = z; return v; }
SV_FN float sv_dot(sv_vec3 a, sv_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SV_FN sv_vec3 sv_scale(sv_vec3 a, float s) { return sv_v3(a.x * s, a.y * s, a.z * s); }
SV_FN sv_vec3 sv_sub(sv_vec3 a, sv_vec3 b) { return sv_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
SV_FN sv_vec3 sv_add(sv_vec3 a, sv_vec3 b) { return sv_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
SV_FN sv_vec3 sv_cross(sv_vec3 a, sv_vec3 b)
{
    return sv_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
SV_FN sv_vec3 sv_normalize(sv_vec3 a) { return sv_scale(a, 1.0f / sqrt(sv_dot(a, a))); }

/* Unit vector from elevation theta (from +z) and azimuth phi. */
SV_FN sv_vec3 sv_dir(float theta, float phi)
{
    float st = sin(theta);
    return sv_v3(st * cos(phi), st * sin(phi), cos(theta));
}

/* Shading frame: n from (theta_n, phi_n); t is the flat axis at phi_a
 * projected onto the tangent plane; b = n x t. */
typedef struct { sv_vec3 n, t, b; } sv_frame;

SV_FN sv_frame sv_make_frame(float phi_a, float theta_n, float phi_n)
{
    sv_frame f;
    sv_vec3 t0 = sv_v3(cos(phi_a), sin(phi_a), 0.0f);
    f.n = sv_dir(theta_n, phi_n);
    f.t = sv_normalize(sv_sub(t0, sv_scale(f.n, sv_dot(t0, f.n))));
    f.b = sv_cross(f.n, f.t);
    return f;
}

/* The same frame from the normal's slopes: n = (gx, gy, 1) / |(gx, gy, 1)|. */
SV_FN sv_frame sv_make_frame_slopes(float phi_a, float gx, float gy)
{
    sv_frame f;
    sv_vec3 t0 = sv_v3(cos(phi_a), sin(phi_a), 0.0f);
    f.n = sv_normalize(sv_v3(gx, gy, 1.0f));
    f.t = sv_normalize(sv_sub(t0, sv_scale(f.n, sv_dot(t0, f.n))));
    f.b = sv_cross(f.n, f.t);
    return f;
}

/* exppow's normalisation 1 / Gamma(1 + 1/p) (1 for the other
 * distributions): constant per pixel, so loops compute it once. */
SV_FN float sv_ndf_norm(int dist, float p)
{
    return dist == SV_DIST_EXPPOW ? 1.0f / tgamma(1.0f + 1.0f / p) : 1.0f;
}

/* Microfacet distribution D(h), normalised so that  int D(h) (h.n) dw = 1;
 * inv_gamma = sv_ndf_norm(dist, p). */
SV_FN float sv_ndf_n(int dist, sv_frame f, sv_vec3 h, float ax, float ay, float p, float inv_gamma)
{
    float hn = sv_dot(h, f.n);
    float ht = sv_dot(h, f.t) / ax;
    float hb = sv_dot(h, f.b) / ay;
    float hn2 = hn * hn;
    float x = (ht * ht + hb * hb) / hn2;
    float norm = SV_PI * ax * ay * hn2 * hn2;
    if (hn <= 0.0f)
        return 0.0f;
    if (dist == SV_DIST_GGX) {
        float q = 1.0f + x;
        return 1.0f / (norm * q * q);
    }
    if (dist == SV_DIST_BECKMANN)
        return exp(-x) / norm;
    return exp(-pow(x, p)) * inv_gamma / norm;
}

SV_FN float sv_ndf(int dist, sv_frame f, sv_vec3 h, float ax, float ay, float p)
{
    return sv_ndf_n(dist, f, h, ax, ay, p, sv_ndf_norm(dist, p));
}

/* Smith Lambda for direction v (height-correlated G uses it). */
SV_FN float sv_smith_lambda(int dist, sv_frame f, sv_vec3 v, float ax, float ay)
{
    float vn = sv_dot(v, f.n);
    float vt = sv_dot(v, f.t) * ax;
    float vb = sv_dot(v, f.b) * ay;
    float a2 = (vt * vt + vb * vb) / (vn * vn);
    if (dist == SV_DIST_GGX)
        return 0.5f * (-1.0f + sqrt(1.0f + a2));
    /* beckmann, and exppow as its approximation */
    if (a2 <= 0.0f)
        return 0.0f;
    {
        float m = 1.0f / sqrt(a2);
        if (m >= 1.6f)
            return 0.0f;
        return (1.0f - 1.259f * m + 0.396f * m * m) / (3.535f * m + 2.181f * m * m);
    }
}

/* What one pixel measures for light i and view o, split into the weights of
 * the linear unknowns:  I_c = wd * kd_c + ws * ks_c  (MODEL.md, "What a pixel
 * measures", with E folded into kd and ks). */
typedef struct { float wd, ws; } sv_weights;

/* As sv_shade_n, with the view's Lambda given: it is the same for every
 * light, so loops over the lights compute it once (sv_smith_lambda(dist, f,
 * o, ax, ay)). */
SV_FN sv_weights sv_shade_nl(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, float ax, float ay,
                             float p, float inv_gamma, float lam_o)
{
    sv_weights w;
    float ni = sv_dot(f.n, i);
    float no = sv_dot(f.n, o);
    w.wd = 0.0f;
    w.ws = 0.0f;
    if (ni > 0.0f && no > 0.0f) {
        sv_vec3 h = sv_normalize(sv_add(i, o));
        float d = sv_ndf_n(dist, f, h, ax, ay, p, inv_gamma);
        float g = 1.0f / (1.0f + sv_smith_lambda(dist, f, i, ax, ay) + lam_o);
        w.wd = ni / SV_PI;
        w.ws = d * g / (4.0f * no);   /* = max(0, n.i) * D G / (4 (n.i)(n.o)) */
    }
    return w;
}

SV_FN sv_weights sv_shade_n(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, float ax, float ay,
                            float p, float inv_gamma)
{
    return sv_shade_nl(dist, f, i, o, ax, ay, p, inv_gamma, sv_smith_lambda(dist, f, o, ax, ay));
}

SV_FN sv_weights sv_shade(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, float ax, float ay, float p)
{
    return sv_shade_n(dist, f, i, o, ax, ay, p, sv_ndf_norm(dist, p));
}

/* Canonical form (MODEL.md): alpha_x >= alpha_y and alpha_x lies along
 * phi_a.  When the pair is the wrong way round, the tangent moves to b and
 * the new phi_a is the azimuth of t0' ~ b - (b_z / n_z) n.  Returns the new
 * phi_a in [0, pi) and swaps *ax, *ay when needed. */
SV_FN float sv_canonicalize(float *ax, float *ay, float phi_a, float theta_n, float phi_n)
{
    float pa = phi_a;
    if (*ay > *ax) {
        sv_frame f = sv_make_frame(phi_a, theta_n, phi_n);
        sv_vec3 t0 = sv_sub(f.b, sv_scale(f.n, f.b.z / f.n.z));
        float tmp = *ax;
        *ax = *ay;
        *ay = tmp;
        pa = atan2(t0.y, t0.x);
    }
    pa = fmod(pa, SV_PI);
    if (pa < 0.0f)
        pa += SV_PI;
    if (pa >= SV_PI)
        pa -= SV_PI;
    return pa;
}

#endif
