/* rig.c: a pin's shadow in every photograph of a capture: the light's
 * azimuth from the shadow's direction (the darkest azimuth of a ring of
 * pixels around the pin's base), its elevation from the shadow's length,
 * then each ring's phi0, sense and theta_i fitted to those and compared
 * with the configuration (docs/capture.md, "Checking the ring"). */
#include "rig.h"
#include "config.h"
#include "geometry.h"
#include "imgread.h"
#include "msg.h"
#include "nearlight.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)
enum { BINS = 360, MAX_WIDTH = 60 };   /* degrees */

/* the square of the image around the pin that the measures read, in gray */
typedef struct {
    float *px;
    int x0, y0, w, h;
    int iw, ih;   /* the image's size */
} box;

/* bilinear gray at (x, y) in image pixels (pixel centres at +0.5); NAN
 * outside the box */
static double sample(const box *b, double x, double y)
{
    double fx = x - 0.5 - b->x0, fy = y - 0.5 - b->y0;
    int ix = (int)floor(fx), iy = (int)floor(fy);
    if (ix < 0 || iy < 0 || ix + 1 >= b->w || iy + 1 >= b->h)
        return NAN;
    double ax = fx - ix, ay = fy - iy;
    const float *p = b->px + (size_t)iy * b->w + ix;
    return (1 - ay) * ((1 - ax) * p[0] + ax * p[1]) + ay * ((1 - ax) * p[b->w] + ax * p[b->w + 1]);
}

/* the mean gray along the ray from the base at azimuth PSI (radians,
 * counter-clockwise as displayed: +y is up, so rows go the other way), at
 * radius R, over three samples across it */
static double on_ray(const box *b, double u, double v, double psi, double r)
{
    double c = cos(psi), s = sin(psi), sum = 0;
    int n = 0;
    for (int k = -1; k <= 1; k++) {
        double g = sample(b, u + r * c - k * s, v - r * s - k * c);
        if (isfinite(g)) {
            sum += g;
            n++;
        }
    }
    return n ? sum / n : NAN;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Reads the box of image REF around the base into B, in gray (the mean of
 * the channels' codes or values). */
static int read_box(const char *ref, const sv_rig_opts *o, int half, box *b)
{
    sv_image *im = sv_image_open(ref);
    int w, h, ch, bits, rc = -1;
    uint16_t *row = NULL;
    float *frow = NULL;
    if (!im)
        return -1;
    sv_image_dims(im, &w, &h, &ch, &bits);
    b->iw = w;
    b->ih = h;
    if (o->u < 0 || o->v < 0 || o->u >= w || o->v >= h) {
        sv_error("'%s': the pin's base (%g, %g) is outside the %dx%d image", ref, o->u, o->v, w, h);
        goto done;
    }
    b->x0 = (int)floor(o->u) - half;
    b->y0 = (int)floor(o->v) - half;
    int x1 = b->x0 + 2 * half + 1, y1 = b->y0 + 2 * half + 1;
    b->x0 = b->x0 < 0 ? 0 : b->x0;
    b->y0 = b->y0 < 0 ? 0 : b->y0;
    b->w = (x1 > w ? w : x1) - b->x0;
    b->h = (y1 > h ? h : y1) - b->y0;
    row = malloc(sizeof *row * (size_t)w * ch);
    frow = malloc(sizeof *frow * (size_t)w * ch);
    free(b->px);
    b->px = malloc(sizeof *b->px * (size_t)b->w * b->h);
    if (!row || !frow || !b->px) {
        sv_error("out of memory for the pin's surroundings in '%s'", ref);
        goto done;
    }
    for (int y = 0; y < b->y0 + b->h; y++) {
        if (bits == 32 ? sv_image_read_row_float(im, frow) : sv_image_read_row(im, row)) {
            sv_error_prefix("'%s': ", ref);
            goto done;
        }
        if (y < b->y0)
            continue;
        for (int x = 0; x < b->w; x++) {
            double g = 0;
            for (int c = 0; c < ch; c++) {
                size_t i = (size_t)(b->x0 + x) * ch + c;
                g += bits == 32 ? frow[i] : row[i];
            }
            b->px[(size_t)(y - b->y0) * b->w + x] = (float)(g / ch);
        }
    }
    rc = 0;
done:
    free(row);
    free(frow);
    sv_image_close(im);
    return rc;
}

/* The shadow in B: its azimuth (radians) into *PSI, its angular width
 * (degrees darker than half-way to the median) into *WIDTH and, with a
 * height, its length (pixels, 0 without) into *LEN. */
static int find_shadow(const box *b, const sv_rig_opts *o, const char *ref, double *psi, int *width, double *len)
{
    double prof[BINS], smooth[BINS], sorted[BINS];
    for (int k = 0; k < BINS; k++) {
        double sum = 0;
        int n = 0;
        for (double r = o->r_in; r <= o->r_out; r += 0.5) {
            double g = sample(b, o->u + r * cos(k * DEG), o->v - r * sin(k * DEG));
            if (isfinite(g)) {
                sum += g;
                n++;
            }
        }
        if (!n)
            return sv_error("'%s': the ring of radius %g-%g around the pin leaves the image", ref, o->r_in,
                            o->r_out);
        prof[k] = sum / n;
    }
    int best = 0;
    for (int k = 0; k < BINS; k++) {   /* 5 degrees wide, against the texture */
        smooth[k] = 0;
        for (int j = -2; j <= 2; j++)
            smooth[k] += prof[(k + j + BINS) % BINS] / 5;
        sorted[k] = smooth[k];
        if (smooth[k] < smooth[best])
            best = k;
    }
    qsort(sorted, BINS, sizeof *sorted, cmp_double);
    double median = sorted[BINS / 2], dark = smooth[best];
    /* a shadow of the light is deep (only the ambient light is left); a
     * texture's dips are shallower */
    if (!(median > 0) || median - dark < 0.25 * median)
        return sv_error("'%s': no shadow around the pin at (%g, %g): the darkest azimuth is %.0f%% below "
                        "the median of the ring of radius %g-%g (at least 25%% is needed); check the base "
                        "and the radii", ref, o->u, o->v, median > 0 ? 100 * (median - dark) / median : 0,
                        o->r_in, o->r_out);
    /* the shadow's centre: the darkness-weighted mean azimuth of the bins
     * around the darkest that are darker than half-way to the median (a
     * texture's slope across the shadow moves the darkest bin, not much
     * the centre) */
    double cut = 0.5 * (dark + median), sw = 0, sa = 0;
    int wide = 0;   /* bins darker than CUT, the darkest included */
    for (int dir = -1; dir <= 1; dir += 2)
        for (int j = dir < 0 ? 0 : 1; j < BINS / 2; j++) {
            double g = prof[(best + dir * j + BINS) % BINS];
            if (g >= cut)
                break;
            sw += cut - g;
            sa += (cut - g) * dir * j;
            wide++;
        }
    /* a pin's shadow is a narrow wedge seen from its base; a dark half of
     * the ring is a highlight's pattern or shading, not a shadow */
    if (wide > MAX_WIDTH)
        return sv_error("'%s': no shadow around the pin at (%g, %g): the dark azimuths span %d deg (a "
                        "pin's shadow spans at most %d at radii %g-%g; a thick pin needs larger radii)",
                        ref, o->u, o->v, wide, MAX_WIDTH, o->r_in, o->r_out);
    *psi = fmod((best + (sw > 0 ? sa / sw : 0)) * DEG + 2 * M_PI, 2 * M_PI);
    *width = wide;
    *len = 0;
    if (o->height <= 0)
        return 0;
    /* the length: where the ray climbs back half-way from the shadow's
     * level (its mean over the ring) to the median around the pin */
    double level = 0;
    int n = 0;
    for (double rr = o->r_in; rr <= o->r_out; rr += 0.5) {
        double g = on_ray(b, o->u, o->v, *psi, rr);
        if (isfinite(g)) {
            level += g;
            n++;
        }
    }
    level /= n ? n : 1;
    double half = 0.5 * (level + median), prev = level;
    for (double rr = o->r_in; ; rr += 0.5) {
        double g = on_ray(b, o->u, o->v, *psi, rr);
        if (!isfinite(g))
            return sv_error("'%s': the pin's shadow reaches the image's edge (beyond %.0f pixels)", ref, rr);
        if (g >= half) {
            *len = rr - 0.5 * (g - half) / (g - prev > 0 ? g - prev : 1);
            return 0;
        }
        prev = g;
    }
}

/* Near lights (light_distance; docs/model.md, "A near light"): the
 * shadow gives the light's direction from the pin, at (u, v), which is not
 * its direction from the rig's axis, at C (light_centre, pixels), that the
 * rings give.  The light stands d pixels from C: with the pin's height, on the ray from
 * the pin's top along the measured azimuth *AZ and elevation *EL; without
 * it, on the vertical plane through the base along *AZ, at the ring's
 * elevation THETA.  *AZ and *EL become its direction from C; -1 where no
 * such light is (the pin as far from C as the light). */
static int from_centre(const sv_rig_opts *o, const double c[2], double d, double theta, double *az, double *el)
{
    const double bx = o->u - c[0], by = c[1] - o->v;   /* the base, +y up */
    if (o->height > 0) {
        double s[3] = {sin(*el) * cos(*az), sin(*el) * sin(*az), cos(*el)}, t[3] = {bx, by, o->height};
        double ts = t[0] * s[0] + t[1] * s[1] + t[2] * s[2], tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
        double disc = ts * ts - tt + d * d;
        if (disc < 0)
            return -1;
        double k = -ts + sqrt(disc), l[3] = {t[0] + k * s[0], t[1] + k * s[1], t[2] + k * s[2]};
        *az = fmod(atan2(l[1], l[0]) + 2 * M_PI, 2 * M_PI);
        *el = acos(fmin(1.0, fmax(-1.0, l[2] / d)));
        return 0;
    }
    /* d sin(theta) sin(az - phi) = bx sin(az) - by cos(az): the light's
     * azimuth phi from the centre, the root nearer the shadow's */
    double q = (bx * sin(*az) - by * cos(*az)) / (d * sin(theta));
    if (fabs(q) > 1)
        return -1;
    *az = fmod(*az - asin(q) + 2 * M_PI, 2 * M_PI);
    return 0;
}

/* The circle through the points (x[k], y[k]), k < n, by least squares on
 * x^2 + y^2 + D x + E y + F = 0 (the algebraic fit): its centre and
 * radius; -1 where the points lie on a line. */
static int fit_circle(const double *x, const double *y, int n, double c[2], double *radius)
{
    double A[3][4] = {{0}};   /* the normal equations, right-hand side last */
    for (int k = 0; k < n; k++) {
        const double row[4] = {x[k], y[k], 1.0, -(x[k] * x[k] + y[k] * y[k])};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 4; j++)
                A[i][j] += row[i] * row[j];
    }
    for (int i = 0; i < 3; i++) {   /* Gauss-Jordan; the matrix is symmetric, positive where it can be */
        if (!(fabs(A[i][i]) > 1e-12 * (fabs(A[0][0]) + fabs(A[2][2]))))
            return -1;
        for (int r = 0; r < 3; r++) {
            if (r == i)
                continue;
            double f = A[r][i] / A[i][i];
            for (int j = i; j < 4; j++)
                A[r][j] -= f * A[i][j];
        }
    }
    const double D = A[0][3] / A[0][0], E = A[1][3] / A[1][1], F = A[2][3] / A[2][2];
    c[0] = -0.5 * D;
    c[1] = -0.5 * E;
    double r2 = c[0] * c[0] + c[1] * c[1] - F;
    if (!(r2 > 0))
        return -1;
    *radius = sqrt(r2);
    return 0;
}

/* Where the rig's axis is, from one ring's shadows (light_distance and the
 * pin's height H): seen from the pin's top, light k lies along w_k = (its
 * shadow's length / H) (cos az_k, sin az_k) per unit of height above the
 * top, so at a height lambda above it the lights of a ring, one height
 * all, stand at lambda w_k from the base: a circle about the axis, whose
 * centre and radius are lambda times those of the w_k's circle, and whose
 * lights are d from the axis point: lambda^2 r^2 + (lambda + H)^2 = d^2.
 * AX: the axis, pixels of the images (x right, y down); -1 where the
 * shadows lie on no circle. */
static int ring_axis(const sv_rig_opts *o, const double *wx, const double *wy, int n, double d, double ax[2])
{
    double c[2], r;
    if (fit_circle(wx, wy, n, c, &r))
        return -1;
    const double a = r * r + 1, h = o->height, disc = h * h - a * (h * h - d * d);
    if (!(disc > 0))
        return -1;
    const double lambda = (-h + sqrt(disc)) / a;
    if (!(lambda > 0))
        return -1;
    ax[0] = o->u + lambda * c[0];
    ax[1] = o->v - lambda * c[1];   /* +y up to rows down */
    return 0;
}

/* The rig's axis measured from each ring's shadows (ring_axis), on stdout,
 * against the one the run takes (TAKEN: light_centre or the images'
 * centre); where they are more than a hundredth of the images' width
 * apart, the light_centre that would place it, and 1 returned. Rings
 * whose lights stand at several elevations ("elevations" more than half a
 * degree apart) are no circle at one height: left out. */
static int report_axis(const sv_rig_opts *o, const sv_fit_config *cfg, const double *wx, const double *wy,
                        const double taken[2], int iw)
{
    double sum[2] = {0, 0};
    int used = 0;
    for (int r = 0, first = 0; r < cfg->nrings; first += cfg->rings[r++].n) {
        double ax[2], lo = M_PI, hi = 0;
        for (int j = 0; cfg->rings[r].elevated && j < cfg->rings[r].n; j++) {
            lo = fmin(lo, cfg->rings[r].elevation[j]);
            hi = fmax(hi, cfg->rings[r].elevation[j]);
        }
        if (cfg->rings[r].elevated && hi - lo > 0.5 * DEG) {
            printf("rig: rings[%d]: its lights stand at several elevations, not on one circle: the rig's axis "
                   "is not measured from it\n", r);
            continue;
        }
        if (ring_axis(o, wx + first, wy + first, cfg->rings[r].n, cfg->light_distance * iw, ax)) {
            printf("rig: rings[%d]: its shadows lie on no circle of lights %g image widths from the sample: "
                   "the rig's axis is not measured from it\n", r, cfg->light_distance);
            continue;
        }
        printf("rig: rings[%d]: its lights circle the point (%.1f, %.1f) of the images\n", r, ax[0], ax[1]);
        sum[0] += ax[0];
        sum[1] += ax[1];
        used++;
    }
    if (!used)
        return 0;
    const double x = sum[0] / used, y = sum[1] / used, off = hypot(x - taken[0], y - taken[1]);
    printf("rig: the rig's axis, from the shadows: (%.1f, %.1f) of the images, %.1f px from the one taken, "
           "%s (%g, %g)", x, y, off, isnan(cfg->light_centre[0]) ? "the images' centre" : "light_centre's",
           taken[0], taken[1]);
    if (off > 0.01 * iw) {
        printf(": if it stands there, give \"light_centre\": [%.1f, %.1f]\n", x, y);
        return 1;
    }
    printf("\n");
    return 0;
}

/* the angle A wrapped into (-pi, pi] */
static double wrap(double a)
{
    a = fmod(a, 2 * M_PI);
    return a > M_PI ? a - 2 * M_PI : a <= -M_PI ? a + 2 * M_PI : a;
}

/* One ring's N lights' measured azimuths (AZ, radians): the sense and
 * phi0 that place them best at steps of 360/N, and the largest miss. */
static void fit_ring(const double *az, int n, int *sense, double *phi0, double *miss)
{
    double best = INFINITY;
    for (int s = 1; s >= -1; s -= 2) {
        double sx = 0, sy = 0, worst = 0;
        for (int k = 0; k < n; k++) {
            double d = az[k] - s * 2 * M_PI * k / n;
            sx += cos(d);
            sy += sin(d);
        }
        double p0 = atan2(sy, sx);
        for (int k = 0; k < n; k++)
            worst = fmax(worst, fabs(wrap(az[k] - s * 2 * M_PI * k / n - p0)));
        if (worst < best) {
            best = worst;
            *sense = s;
            *phi0 = p0 < 0 ? p0 + 2 * M_PI : p0;
        }
    }
    *miss = best;
}

/* Ring R's N measured angles V (radians) as its KEY, in degrees, ready to
 * paste; TURN: azimuths, given in [0, 360). */
static void print_measured(int r, const char *key, const double *v, int n, int turn)
{
    printf("rig: rings[%d]: \"%s\": [", r, key);
    for (int j = 0; j < n; j++)
        printf("%s%.1f", j ? ", " : "", turn ? fmod(v[j] / DEG + 360.0, 360.0) : v[j] / DEG);
    printf("]\n");
}

/* What is off in ring R's elevations (EL: each light's from its shadow,
 * THETA their median): the median against theta_i (BAD_MEDIAN), a light
 * SPREAD from it or from its configured elevation (BAD_LIGHT, the farthest
 * image AT), with the measured ones for "elevations" where none are given. */
static void report_elevations(int r, const sv_ring *ring, const double *el, double theta, double spread,
                              int at, int bad_median, int bad_light)
{
    if (bad_median)
        printf("rig: rings[%d]: theta_i is %.1f deg off (is the pin's height right?)\n", r,
               fabs(theta - ring->theta_i) / DEG);
    if (!bad_light)
        return;
    if (ring->elevated) {
        printf("rig: rings[%d]: image %d of the ring is lit from %.1f deg of elevation, %.1f deg from its "
               "configured %.1f\n", r, at, el[at] / DEG, spread / DEG, ring->elevation[at] / DEG);
        return;
    }
    printf("rig: rings[%d]: a light is %.1f deg from the ring's elevation (image %d: %.1f, the median %.1f). If "
           "the lights stood where their shadows say, give them as the ring's \"elevations\" (docs/capture.md):\n",
           r, spread / DEG, at, el[at] / DEG, theta / DEG);
    print_measured(r, "elevations", el, ring->n, 0);
}

int sv_run_rig(const sv_rig_opts *o)
{
    sv_fit_config cfg;
    box b = {0};
    double *az = NULL, *el = NULL, *wx = NULL, *wy = NULL, taken[2] = {0, 0};
    int rc = -1, disagree = 0;
    if (sv_fit_config_load_sets(o->config, o->sets, o->nsets, &cfg))
        return -1;
    /* the box reaches as far as a shadow at the largest elevation allowed */
    int half = (int)ceil(o->r_out) + 2;
    if (o->height > 0)
        half = (int)fmax(half, ceil(o->height * tan(85 * DEG)) + 2);
    if (!(az = malloc(sizeof *az * cfg.ninputs)) || !(el = malloc(sizeof *el * cfg.ninputs)) ||
        !(wx = malloc(sizeof *wx * cfg.ninputs)) || !(wy = malloc(sizeof *wy * cfg.ninputs))) {
        sv_error("out of memory");
        goto done;
    }
    if (cfg.nmissing) {
        sv_error("%s: %d of the shots are missing (null inputs): the rig's check fits every light of a "
                 "ring to its shadow, so it needs the pin photographed under each",
                 o->config, cfg.nmissing);
        goto done;
    }
    for (int k = 0; k < cfg.ninputs; k++) {
        double psi = 0, len = 0;
        int width = 0;
        if (read_box(cfg.inputs[k], o, half, &b) || find_shadow(&b, o, cfg.inputs[k], &psi, &width, &len)) {
            sv_error_prefix("inputs[%d]: ", k);
            goto done;
        }
        az[k] = fmod(psi + M_PI, 2 * M_PI);
        el[k] = o->height > 0 ? atan(len / o->height) : 0;
        if (o->height > 0)
            sv_info("rig: inputs[%d]: shadow at %.1f deg (%d deg wide), %.1f px long: light at azimuth "
                    "%.1f deg, elevation %.1f deg\n", k, psi / DEG, width, len, az[k] / DEG, el[k] / DEG);
        else
            sv_info("rig: inputs[%d]: shadow at %.1f deg (%d deg wide): light at azimuth %.1f deg\n", k,
                    psi / DEG, width, az[k] / DEG);
        if (o->height > 0) {   /* the light per unit of height above the pin's top (ring_axis) */
            wx[k] = len / o->height * cos(az[k]);
            wy[k] = len / o->height * sin(az[k]);
        }
        if (cfg.light_distance > 0) {
            int j, r = sv_image_ring(cfg.rings, cfg.nrings, k, &j);
            char from[96];
            if (sv_near_centre(cfg.light_centre, b.iw, b.ih, taken))   /* the axis the run takes */
                goto done;
            sv_near_centre_text(cfg.light_centre, 1, from, sizeof from);
            if (from_centre(o, taken, cfg.light_distance * b.iw, sv_ring_elevation(&cfg.rings[r], j), &az[k],
                            &el[k])) {
                sv_error("inputs[%d]: the shadow at (%g, %g) points to no light %g image widths from %s", k,
                         o->u, o->v, cfg.light_distance, from);
                goto done;
            }
            if (o->height > 0)
                sv_info("rig: inputs[%d]: %g image widths from %s: azimuth %.1f deg, elevation %.1f "
                        "deg\n", k, cfg.light_distance, from, az[k] / DEG, el[k] / DEG);
            else
                sv_info("rig: inputs[%d]: %g image widths from %s: azimuth %.1f deg\n", k,
                        cfg.light_distance, from, az[k] / DEG);
        }
    }
    for (int r = 0, first = 0; r < cfg.nrings; first += cfg.rings[r++].n) {
        const sv_ring *ring = &cfg.rings[r];
        int sense = 1;
        double phi0 = 0, miss = 0, theta = 0;
        fit_ring(az + first, ring->n, &sense, &phi0, &miss);
        if (o->height > 0) {
            double t[SV_MAX_IMAGES];
            memcpy(t, el + first, sizeof *t * ring->n);
            qsort(t, (size_t)ring->n, sizeof *t, cmp_double);
            theta = t[ring->n / 2];
        }
        /* the elevation: the ring's median against theta_i, and each light
         * against it (or against its own, where "elevations" gives them) */
        int bad_theta = o->height > 0 && !ring->elevated && fabs(theta - ring->theta_i) / DEG > o->tolerance;
        double espread = 0;
        int eat = 0;
        for (int j = 0; o->height > 0 && j < ring->n; j++) {
            double d = fabs(el[first + j] - (ring->elevated ? ring->elevation[j] : theta));
            if (d > espread) {
                espread = d;
                eat = j;
            }
        }
        int bad_elev = espread / DEG > o->tolerance;
        bad_theta |= bad_elev;
        if (ring->measured) {   /* each light's azimuth given: each compared with its shadow */
            double worst = 0;
            int at = 0;
            for (int j = 0; j < ring->n; j++) {
                double d = fabs(wrap(az[first + j] - ring->azimuth[j]));
                if (d > worst) {
                    worst = d;
                    at = j;
                }
            }
            int bad = worst / DEG > o->tolerance;
            printf("rig: rings[%d]: every light within %.1f deg of its configured azimuth (the farthest, "
                   "image %d of the ring: %.1f from its shadow, %.1f configured)", r, worst / DEG, at,
                   fmod(az[first + at] / DEG + 360.0, 360.0), fmod(ring->azimuth[at] / DEG + 720.0, 360.0));
            if (o->height > 0)
                printf("; the shadows say theta_i %.1f (median), the configuration %g", theta / DEG,
                       ring->theta_i / DEG);
            printf(": %s\n", bad || bad_theta ? "DISAGREES" : "agrees");
            report_elevations(r, ring, el + first, theta, espread, eat, bad_theta && !bad_elev, bad_elev);
            disagree |= bad || bad_theta;
            continue;
        }
        double dphi = fabs(wrap(phi0 - ring->phi0)) / DEG;
        int bad_sense = sense != ring->sense, bad_phi = dphi > o->tolerance,
            bad_steps = miss / DEG > o->tolerance;
        printf("rig: rings[%d]: the shadows say phi0 %.1f, sense %d", r, phi0 / DEG, sense);
        if (o->height > 0)
            printf(", theta_i %.1f (median)", theta / DEG);
        printf("; every light within %.1f deg of its step of %.1f; the configuration says phi0 %g, sense %d, "
               "theta_i %g: %s\n", miss / DEG, 360.0 / ring->n, ring->phi0 / DEG, ring->sense,
               ring->theta_i / DEG, bad_sense || bad_phi || bad_steps || bad_theta ? "DISAGREES" : "agrees");
        if (bad_sense)
            printf("rig: rings[%d]: sense: the light turns %s as the images go, the configuration says "
                   "%d (a wrong sense mirrors the maps)\n", r, sense > 0 ? "counter-clockwise" : "clockwise",
                   ring->sense);
        if (bad_phi)
            printf("rig: rings[%d]: phi0 is %.1f deg off (a wrong phi0 turns the maps by as much)\n", r, dphi);
        if (bad_steps) {
            printf("rig: rings[%d]: a light is %.1f deg from its step: are n, the images' order or the pin's "
                   "base right? If the lights stood where their shadows say, give them as the ring's "
                   "\"azimuths\" (in place of phi0 and sense; docs/capture.md):\n", r, miss / DEG);
            print_measured(r, "azimuths", az + first, ring->n, 1);
        }
        report_elevations(r, ring, el + first, theta, espread, eat, bad_theta && !bad_elev, bad_elev);
        disagree |= bad_sense || bad_phi || bad_steps || bad_theta;
    }
    if (o->height > 0 && cfg.light_distance > 0 && report_axis(o, &cfg, wx, wy, taken, b.iw) && disagree)
        printf("rig: near lights seen from an axis taken at the wrong place stand off their steps and "
               "elevations: set light_centre first, then run rig again\n");
    rc = disagree;
done:
    free(b.px);
    free(az);
    free(el);
    free(wx);
    free(wy);
    sv_fit_config_free(&cfg);
    return rc;
}
