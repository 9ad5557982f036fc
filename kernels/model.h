/* model.h: the reflectance model of docs/model.md (MODEL.md), written once
 * for the kernels and the host.  Frame: +x = increasing column, +y = up on
 * screen (decreasing row), +z = towards the camera; azimuths counter-clockwise
 * from +x.  Every function is pure.
 *
 * The number type sv_f is float, except in lm.cl, which defines SV_F as a
 * vector of floats (or double, SV_DOUBLE) before including this file, and
 * synth.cl in double (SV_DOUBLE): one pixel per lane
 * (lm.cl, "Lanes").  So the text is written once for both: every choice
 * that depends on the data is a ?: on a comparison (which a vector
 * evaluates lane by lane), never an if; sv_m is the matching mask type. */
#ifndef SV_MODEL_H
#define SV_MODEL_H

#include "sv_port.h"
#include "params.h"

#ifndef SV_F
#define SV_F float
#endif
#ifndef SV_M
#define SV_M int
#endif
typedef SV_F sv_f;
typedef SV_M sv_m;

typedef struct { sv_f x, y, z; } sv_vec3;

SV_FN sv_vec3 sv_v3(sv_f x, sv_f y, sv_f z) { sv_vec3 v; v.x = x; v.y = y; v.z = z; return v; }
SV_FN sv_f sv_dot(sv_vec3 a, sv_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SV_FN sv_vec3 sv_scale(sv_vec3 a, sv_f s) { return sv_v3(a.x * s, a.y * s, a.z * s); }
SV_FN sv_vec3 sv_sub(sv_vec3 a, sv_vec3 b) { return sv_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
SV_FN sv_vec3 sv_add(sv_vec3 a, sv_vec3 b) { return sv_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
SV_FN sv_vec3 sv_cross(sv_vec3 a, sv_vec3 b)
{
    return sv_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
SV_FN sv_vec3 sv_normalize(sv_vec3 a) { return sv_scale(a, 1.0f / sqrt(sv_dot(a, a))); }

/* A light near the sample (light_distance; docs/model.md, "A near light"):
 * the ring's direction l puts the light at d l, d its distance from the
 * rig's axis in pixels; the pixel whose centre lies at (px, py) from the
 * axis (pixels, +y up) sees it along this direction. */
SV_FN sv_vec3 sv_near_dir(sv_vec3 l, sv_f d, sv_f px, sv_f py)
{
    return sv_normalize(sv_v3(d * l.x - px, d * l.y - py, d * l.z));
}

/* A camera near the sample (camera_distance; docs/model.md, "A near
 * camera"): its centre of projection stands dc pixels above the point
 * (cx, cy) of the sample's plane; the pixel whose centre lies at (px, py)
 * (the same frame, pixels, +y up) is seen along this direction. */
SV_FN sv_vec3 sv_near_view(sv_f dc, sv_f cx, sv_f cy, sv_f px, sv_f py)
{
    return sv_normalize(sv_v3(cx - px, cy - py, dc));
}

/* Unit vector from elevation theta (from +z) and azimuth phi. */
SV_FN sv_vec3 sv_dir(sv_f theta, sv_f phi)
{
    sv_f st = sin(theta);
    return sv_v3(st * cos(phi), st * sin(phi), cos(theta));
}

/* Shading frame: n from (theta_n, phi_n); t is the flat axis at phi_a
 * projected onto the tangent plane; b = n x t. */
typedef struct { sv_vec3 n, t, b; } sv_frame;

SV_FN sv_frame sv_make_frame(sv_f phi_a, sv_f theta_n, sv_f phi_n)
{
    sv_frame f;
    sv_vec3 t0 = sv_v3(cos(phi_a), sin(phi_a), (sv_f)0.0f);
    f.n = sv_dir(theta_n, phi_n);
    f.t = sv_normalize(sv_sub(t0, sv_scale(f.n, sv_dot(t0, f.n))));
    f.b = sv_cross(f.n, f.t);
    return f;
}

/* The same frame from the normal's slopes: n = (gx, gy, 1) / |(gx, gy, 1)|;
 * ca, sa: the cosine and sine of phi_a. */
SV_FN sv_frame sv_make_frame_slopes_cs(sv_f ca, sv_f sa, sv_f gx, sv_f gy)
{
    sv_frame f;
    sv_vec3 t0 = sv_v3(ca, sa, (sv_f)0.0f);
    f.n = sv_normalize(sv_v3(gx, gy, (sv_f)1.0f));
    f.t = sv_normalize(sv_sub(t0, sv_scale(f.n, sv_dot(t0, f.n))));
    f.b = sv_cross(f.n, f.t);
    return f;
}

SV_FN sv_frame sv_make_frame_slopes(sv_f phi_a, sv_f gx, sv_f gy)
{
    return sv_make_frame_slopes_cs(cos(phi_a), sin(phi_a), gx, gy);
}

/* exppow's normalisation 1 / Gamma(1 + 1/p) (1 for the other
 * distributions): constant per pixel, so loops compute it once. */
SV_FN sv_f sv_ndf_norm(int dist, sv_f p)
{
    if (dist == SV_DIST_EXPPOW)
        return 1.0f / tgamma(1.0f + 1.0f / p);
    return (sv_f)1.0f;
}

/* Microfacet distribution D(h), normalised so that  int D(h) (h.n) dw = 1;
 * inv_gamma = sv_ndf_norm(dist, p). */
SV_FN sv_f sv_ndf_n(int dist, sv_frame f, sv_vec3 h, sv_f ax, sv_f ay, sv_f p, sv_f inv_gamma)
{
    sv_f hn = sv_dot(h, f.n);
    sv_f ht = sv_dot(h, f.t) / ax;
    sv_f hb = sv_dot(h, f.b) / ay;
    sv_f hn2 = hn * hn;
    sv_f x = (ht * ht + hb * hb) / hn2;
    sv_f norm = SV_PI * ax * ay * hn2 * hn2;
    sv_f d;
    if (dist == SV_DIST_GGX) {
        sv_f q = 1.0f + x;
        d = 1.0f / (norm * q * q);
    } else if (dist == SV_DIST_BECKMANN) {
        d = exp(-x) / norm;
    } else {
        d = exp(-pow(x, p)) * inv_gamma / norm;
    }
    return hn > 0.0f ? d : (sv_f)0.0f;
}

SV_FN sv_f sv_ndf(int dist, sv_frame f, sv_vec3 h, sv_f ax, sv_f ay, sv_f p)
{
    return sv_ndf_n(dist, f, h, ax, ay, p, sv_ndf_norm(dist, p));
}

/* Smith Lambda for direction v (height-correlated G uses it). */
SV_FN sv_f sv_smith_lambda(int dist, sv_frame f, sv_vec3 v, sv_f ax, sv_f ay)
{
    sv_f vn = sv_dot(v, f.n);
    sv_f vt = sv_dot(v, f.t) * ax;
    sv_f vb = sv_dot(v, f.b) * ay;
    sv_f a2 = (vt * vt + vb * vb) / (vn * vn);
    if (dist == SV_DIST_GGX)
        return 0.5f * (-1.0f + sqrt(1.0f + a2));
    /* beckmann, and exppow as its approximation: none where a2 = 0 or m >= 1.6 */
    {
        sv_f m = 1.0f / sqrt(a2);
        sv_f r = (1.0f - 1.259f * m + 0.396f * m * m) / (3.535f * m + 2.181f * m * m);
        return a2 > 0.0f && m < 1.6f ? r : (sv_f)0.0f;
    }
}

/* What one pixel measures for light i and view o, split into the weights of
 * the linear unknowns:  I_c = wd * kd_c + ws * ks_c  (MODEL.md, "What a pixel
 * measures", with E folded into kd and ks). */
typedef struct { sv_f wd, ws; } sv_weights;

/* As sv_shade_n, with the view's Lambda given: it is the same for every
 * light, so loops over the lights compute it once (sv_smith_lambda(dist, f,
 * o, ax, ay)). */
SV_FN sv_weights sv_shade_nl(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, sv_f ax, sv_f ay,
                             sv_f p, sv_f inv_gamma, sv_f lam_o)
{
    sv_weights w;
    sv_f ni = sv_dot(f.n, i);
    sv_f no = sv_dot(f.n, o);
    sv_vec3 h = sv_normalize(sv_add(i, o));
    sv_f d = sv_ndf_n(dist, f, h, ax, ay, p, inv_gamma);
    sv_f g = 1.0f / (1.0f + sv_smith_lambda(dist, f, i, ax, ay) + lam_o);
    sv_m lit = ni > 0.0f && no > 0.0f;
    w.wd = lit ? ni / SV_PI : (sv_f)0.0f;
    w.ws = lit ? d * g / (4.0f * no) : (sv_f)0.0f;   /* = max(0, n.i) * D G / (4 (n.i)(n.o)) */
    return w;
}

SV_FN sv_weights sv_shade_n(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, sv_f ax, sv_f ay,
                            sv_f p, sv_f inv_gamma)
{
    return sv_shade_nl(dist, f, i, o, ax, ay, p, inv_gamma, sv_smith_lambda(dist, f, o, ax, ay));
}

SV_FN sv_weights sv_shade(int dist, sv_frame f, sv_vec3 i, sv_vec3 o, sv_f ax, sv_f ay, sv_f p)
{
    return sv_shade_n(dist, f, i, o, ax, ay, p, sv_ndf_norm(dist, p));
}

/* What the lobe's weight is made of, from x = (h.t / alpha_x)^2 +
 * (h.b / alpha_y)^2 over (h.n)^2 and the light's a2 (Smith): D = e / (pi
 * alpha_x alpha_y (h.n)^4 d), and the light's Lambda.  sv_shade_lobe and
 * sv_flat_ws share it. */
SV_FN void sv_lobe_terms(int dist, sv_f x, sv_f a2, sv_f p, sv_f ig, sv_f *e, sv_f *d, sv_f *lam)
{
    if (dist == SV_DIST_GGX) {
        sv_f q = 1.0f + x;
        *e = 1.0f;
        *d = q * q;
        *lam = 0.5f * (-1.0f + sqrt(1.0f + a2));
    } else {
        sv_f m = 1.0f / sqrt(a2);
        sv_f r = (1.0f - 1.259f * m + 0.396f * m * m) / (3.535f * m + 2.181f * m * m);
        *lam = a2 > 0.0f && m < 1.6f ? r : (sv_f)0.0f;
        *e = dist == SV_DIST_BECKMANN ? exp(-x) : exp(-pow(x, p)) * ig;
        *d = 1.0f;
    }
}

/* The same weights for the view o = +z (or sv_make_lobe_view's),
 * arranged for a loop over the lights at one lobe: what depends on the
 * lobe alone is computed once (sv_make_lobe), and the light's half vector
 * h = (i + o) / |i + o| comes
 * with the light, so that a light costs three divisions and one square
 * root instead of eight and two (the fit evaluates this millions of times
 * a second; sv_shade_nl is the reference, and the two agree to float
 * rounding: tests/test_jacobian.c). */
typedef struct {
    sv_frame f;
    sv_vec3 o;     /* the view: +z, or sv_make_lobe_view's */
    sv_f ax, ay, iax, iay, p, ig, lam_o, no;
    sv_f k;        /* 4 pi alpha_x alpha_y n.o: ws = D' G / k with D' = pi alpha_x alpha_y D */
} sv_lobe;

/* The lobe seen from o, a unit vector (a camera near the sample:
 * camera_distance, docs/model.md "A near camera"); its lights' half
 * vectors are then (i + o) / |i + o|. */
SV_FN sv_lobe sv_make_lobe_view(int dist, sv_frame f, sv_vec3 o, sv_f ax, sv_f ay, sv_f p)
{
    sv_lobe lb;
    lb.f = f;
    lb.o = o;
    lb.ax = ax;
    lb.ay = ay;
    lb.iax = 1.0f / ax;
    lb.iay = 1.0f / ay;
    lb.p = p;
    lb.ig = sv_ndf_norm(dist, p);
    lb.lam_o = sv_smith_lambda(dist, f, o, ax, ay);
    lb.no = sv_dot(f.n, o);
    lb.k = 4.0f * SV_PI * ax * ay * lb.no;
    return lb;
}

/* MODEL.md's view, +z (n.o = n.z: a dot product with 0, 0, 1 is exact). */
SV_FN sv_lobe sv_make_lobe(int dist, sv_frame f, sv_f ax, sv_f ay, sv_f p)
{
    return sv_make_lobe_view(dist, f, sv_v3((sv_f)0.0f, (sv_f)0.0f, (sv_f)1.0f), ax, ay, p);
}

/* The half vector (hx, hy, hz) of light (ix, iy, iz) with o = +z, in
 * plain floats: the same for every pixel, so a loop over the lights
 * computes it once per light, not once per lane. */
/* 1 / |i + o| for light (ix, iy, iz), o = +z. */
SV_FN float sv_half_len(float ix, float iy, float iz)
{
    return 1.0f / sqrt(ix * ix + iy * iy + (iz + 1.0f) * (iz + 1.0f));
}

SV_FN void sv_half_z(float ix, float iy, float iz, float *hx, float *hy, float *hz)
{
    float hl = sv_half_len(ix, iy, iz);
    *hx = ix * hl;
    *hy = iy * hl;
    *hz = (iz + 1.0f) * hl;
}

#ifdef __OPENCL_VERSION__
/* A kernel's light, lights[k] = (ix, iy, iz, ring), as its direction and
 * half vector. */
SV_FN void sv_light_vectors(float4 l, sv_vec3 *i, sv_vec3 *h)
{
    float hx, hy, hz;
    sv_half_z(l.x, l.y, l.z, &hx, &hy, &hz);
    *i = sv_v3((sv_f)l.x, (sv_f)l.y, (sv_f)l.z);
    *h = sv_v3((sv_f)hx, (sv_f)hy, (sv_f)hz);
}
#endif

SV_FN sv_weights sv_shade_lobe(int dist, const sv_lobe *lb, sv_vec3 i, sv_vec3 h)
{
    sv_weights w;
    sv_f ni = sv_dot(lb->f.n, i);
    sv_f hn = sv_dot(h, lb->f.n), ht = sv_dot(h, lb->f.t) * lb->iax, hb = sv_dot(h, lb->f.b) * lb->iay;
    sv_f it = sv_dot(i, lb->f.t) * lb->ax, ib = sv_dot(i, lb->f.b) * lb->ay;
    sv_f hn2 = hn * hn;
    sv_f x = (ht * ht + hb * hb) / hn2;
    sv_f a2 = (it * it + ib * ib) / (ni * ni);
    /* D = e / (pi alpha_x alpha_y hn^4 d) */
    sv_f lam, e, d;
    sv_lobe_terms(dist, x, a2, lb->p, lb->ig, &e, &d, &lam);
    sv_m lit = ni > 0.0f && lb->no > 0.0f;
    w.wd = lit ? ni * (1.0f / SV_PI) : (sv_f)0.0f;
    w.ws = lit && hn > 0.0f ? e / (lb->k * hn2 * hn2 * d * (1.0f + lam + lb->lam_o)) : (sv_f)0.0f;
    return w;
}

/* sv_shade_lobe's ws for the flat normal n = o = +z, which the Fourier
 * estimate's shape search prices for a hundred lobes a pixel: n.i and n.h
 * are then the light's own iz and hz (plain floats, the same for every
 * pixel), the frame is t = (cos phi_a, sin phi_a, 0), b = (-sin phi_a,
 * cos phi_a, 0), and the view's Lambda is 0, so a light costs one
 * division and one square root (tests/test_jacobian.c checks it against
 * sv_shade_lobe). */
typedef struct { sv_f c, s, ax, ay, iax, iay, p, ig, k; } sv_flat_lobe;

/* ca, sa: cos and sin of phi_a */
SV_FN sv_flat_lobe sv_make_flat_lobe(int dist, sv_f ca, sv_f sa, sv_f ax, sv_f ay, sv_f p)
{
    sv_flat_lobe lb;
    lb.c = ca;
    lb.s = sa;
    lb.ax = ax;
    lb.ay = ay;
    lb.iax = 1.0f / ax;
    lb.iay = 1.0f / ay;
    lb.p = p;
    lb.ig = sv_ndf_norm(dist, p);
    lb.k = 4.0f * SV_PI * ax * ay;
    return lb;
}

SV_FN sv_f sv_flat_ws(int dist, const sv_flat_lobe *lb, float ix, float iy, float iz, float hx,
                      float hy, float hz)
{
    float ihz2 = 1.0f / (hz * hz), iiz2 = 1.0f / (iz * iz);
    sv_f ht = (hx * lb->c + hy * lb->s) * lb->iax, hb = (hy * lb->c - hx * lb->s) * lb->iay;
    sv_f it = (ix * lb->c + iy * lb->s) * lb->ax, ib = (iy * lb->c - ix * lb->s) * lb->ay;
    sv_f x = (ht * ht + hb * hb) * ihz2;
    sv_f a2 = (it * it + ib * ib) * iiz2;
    sv_f lam, e, d;
    sv_lobe_terms(dist, x, a2, lb->p, lb->ig, &e, &d, &lam);
    return iz > 0.0f && hz > 0.0f ? e / (lb->k * (hz * hz) * (hz * hz) * d * (1.0f + lam)) : (sv_f)0.0f;
}

/* Canonical form (MODEL.md): alpha_x >= alpha_y and alpha_x lies along
 * phi_a.  When the pair is the wrong way round, the tangent moves to b and
 * the new phi_a is the azimuth of t0' ~ b - (b_z / n_z) n.  Returns the new
 * phi_a in [0, pi) and swaps *ax, *ay when needed. */
SV_FN sv_f sv_canonicalize(sv_f *ax, sv_f *ay, sv_f phi_a, sv_f theta_n, sv_f phi_n)
{
    sv_frame f = sv_make_frame(phi_a, theta_n, phi_n);
    sv_vec3 t0 = sv_sub(f.b, sv_scale(f.n, f.b.z / f.n.z));
    sv_m swap = *ay > *ax;
    sv_f a = *ax, b = *ay;
    sv_f pa = swap ? atan2(t0.y, t0.x) : phi_a;
    *ax = swap ? b : a;
    *ay = swap ? a : b;
    pa = fmod(pa, (sv_f)SV_PI);
    pa = pa < 0.0f ? pa + SV_PI : pa;
    pa = pa >= SV_PI ? pa - SV_PI : pa;
    return pa;
}

#endif
