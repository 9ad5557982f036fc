/* refmodel.h: a second, independent implementation of MODEL.md in double
 * precision, written from the document's text (not from kernels/model.h),
 * for the tests that check the engine's renderer and fits against it. */
#ifndef SV_REFMODEL_H
#define SV_REFMODEL_H

#include <math.h>
#include <string.h>

typedef struct { double x, y, z; } v3;
static v3 mk(double x, double y, double z) { v3 v = {x, y, z}; return v; }
static double dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 add(v3 a, v3 b) { return mk(a.x + b.x, a.y + b.y, a.z + b.z); }
static v3 mul(v3 a, double s) { return mk(a.x * s, a.y * s, a.z * s); }
static v3 unit(v3 a) { return mul(a, 1 / sqrt(dot(a, a))); }
static v3 cross(v3 a, v3 b) { return mk(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }

static double lambda(const char *dist, v3 v, v3 t, v3 b, v3 n, double ax, double ay)
{
    double vn = dot(v, n), vt = dot(v, t), vb = dot(v, b);
    double a2 = (vt * vt * ax * ax + vb * vb * ay * ay) / (vn * vn);
    if (!strcmp(dist, "ggx"))
        return (-1 + sqrt(1 + a2)) / 2;
    if (a2 == 0)
        return 0;
    double m = 1 / sqrt(a2);
    return m < 1.6 ? (1 - 1.259 * m + 0.396 * m * m) / (3.535 * m + 2.181 * m * m) : 0;
}

/* max(0, n.i) f(i, o) for o = +z: what a pixel measures (E folded into kd, ks). */
static double brdf_times_cos(const char *dist, v3 i, v3 n, v3 t, v3 b, double ax, double ay,
                             double p, double kd, double ks)
{
    v3 o = mk(0, 0, 1), h = unit(add(i, o));
    double ni = dot(n, i), no = dot(n, o), hn = dot(h, n);
    double x = (pow(dot(h, t) / ax, 2) + pow(dot(h, b) / ay, 2)) / (hn * hn), D;
    double base = M_PI * ax * ay * pow(hn, 4);
    if (ni <= 0)
        return 0;
    if (!strcmp(dist, "ggx"))
        D = 1 / (base * (1 + x) * (1 + x));
    else if (!strcmp(dist, "beckmann"))
        D = exp(-x) / base;
    else
        D = exp(-pow(x, p)) / (base * tgamma(1 + 1 / p));
    double G = 1 / (1 + lambda(dist, i, t, b, n, ax, ay) + lambda(dist, o, t, b, n, ax, ay));
    return ni * (kd / M_PI + ks * D * G / (4 * ni * no));
}

/* The tangent frame of MODEL.md from phi_a and the normal. */
static void ref_frame(double phi_a, v3 n, v3 *t, v3 *b)
{
    v3 t0 = mk(cos(phi_a), sin(phi_a), 0);
    *t = unit(add(t0, mul(n, -dot(t0, n))));
    *b = cross(n, *t);
}

#endif
