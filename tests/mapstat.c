/* mapstat: compares a fitted map with the ground truth and checks the error
 * distribution against bounds.
 *
 *   mapstat MODE FITTED.exr TRUTH.exr [--channel C]
 *           [--frac-within T F] [--median-max M] [--p95-max M]
 *
 * MODE: angle-pi   error of an axis angle in radians, modulo pi, reported in degrees
 *       relative   |fitted - truth| / |truth|
 *       absolute   |fitted - truth|
 *       normal     angle between two unit-vector maps (R, G, B = x, y, z), degrees
 * --scale S multiplies the fitted values first.
 * --mirror, --turn DEG (angle-pi and normal modes): the fitted axis or
 *       normal mirrored in the x axis (azimuth -> -azimuth), then turned by
 *       DEG about z (counter-clockwise), before comparing: to undo a
 *       capture described with the light turning the wrong way, or from a
 *       phi0 -DEG off (docs/capture.md).
 *       sigma      |fitted - truth| / sigma, with --sigma SIGMA.exr (read at --channel
 *                  where it has several: sigma_ks); --coverage K LO HI
 *                  requires the fraction of pixels within K sigma to lie in [LO, HI]
 * --where MAP.exr LO HI keeps only the pixels whose value in MAP (its first
 *       channel) lies in [LO, HI): say the true alpha_y, to see how the
 *       standard errors hold for sharp and for broad lobes.
 * Prints median, p95, p99, worst and the fraction within T; exits 1 when a
 * bound is not met, so a test fails on it. */
#include "../src/exrio.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    sv_exr_image fit, truth;
    const char *mode, *channel = NULL;
    double frac_t = -1, frac_min = 0, median_max = -1, p95_max = -1;
    double cov_k = -1, cov_lo = 0, cov_hi = 1, scale = 1, turn = 0;
    int mirror = 0;
    const char *sigma_file = NULL, *where_file = NULL;
    double where_lo = 0, where_hi = 0;
    sv_exr_image sig = {0}, where = {0};
    double *err;
    size_t n = 0, within = 0;
    int fail = 0, cf, ct, cs;
    if (argc < 4) {
        fprintf(stderr, "usage: mapstat MODE FITTED.exr TRUTH.exr [options]\n");
        return 2;
    }
    mode = argv[1];
    for (int i = 4; i < argc; i++) {
        if (!strcmp(argv[i], "--channel") && i + 1 < argc)
            channel = argv[++i];
        else if (!strcmp(argv[i], "--frac-within") && i + 2 < argc) {
            frac_t = atof(argv[++i]);
            frac_min = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--scale") && i + 1 < argc) {
            scale = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--turn") && i + 1 < argc) {
            turn = atof(argv[++i]) * M_PI / 180.0;
        } else if (!strcmp(argv[i], "--mirror")) {
            mirror = 1;
        } else if (!strcmp(argv[i], "--sigma") && i + 1 < argc) {
            sigma_file = argv[++i];
        } else if (!strcmp(argv[i], "--coverage") && i + 3 < argc) {
            cov_k = atof(argv[++i]);
            cov_lo = atof(argv[++i]);
            cov_hi = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--where") && i + 3 < argc) {
            where_file = argv[++i];
            where_lo = atof(argv[++i]);
            where_hi = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--median-max") && i + 1 < argc)
            median_max = atof(argv[++i]);
        else if (!strcmp(argv[i], "--p95-max") && i + 1 < argc)
            p95_max = atof(argv[++i]);
        else {
            fprintf(stderr, "mapstat: unknown argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (sv_exr_read(argv[2], &fit) || sv_exr_read(argv[3], &truth)) {
        fprintf(stderr, "mapstat: cannot read the maps\n");
        return 2;
    }
    if (sigma_file && sv_exr_read(sigma_file, &sig)) {
        fprintf(stderr, "mapstat: cannot read %s\n", sigma_file);
        return 2;
    }
    if (where_file && sv_exr_read(where_file, &where)) {
        fprintf(stderr, "mapstat: cannot read %s\n", where_file);
        return 2;
    }
    if (sigma_file && (sig.width != fit.width || sig.height != fit.height)) {
        fprintf(stderr, "mapstat: %s is not the maps' size\n", sigma_file);
        return 2;
    }
    if (where_file && (where.width != fit.width || where.height != fit.height)) {
        fprintf(stderr, "mapstat: %s is not the maps' size\n", where_file);
        return 2;
    }
    if (!strcmp(mode, "sigma") && (!sigma_file || cov_k < 0)) {
        fprintf(stderr, "mapstat: sigma mode needs --sigma and --coverage\n");
        return 2;
    }
    if (fit.width != truth.width || fit.height != truth.height) {
        fprintf(stderr, "mapstat: sizes differ\n");
        return 2;
    }
    if (!strcmp(mode, "normal") && (fit.nch != 3 || truth.nch != 3)) {
        fprintf(stderr, "mapstat: normal mode needs three-channel maps\n");
        return 2;
    }
    cf = channel ? sv_exr_channel(&fit, channel) : 0;
    ct = channel ? sv_exr_channel(&truth, channel) : 0;
    /* a standard error of several channels (sigma_ks) is read at the
     * same channel; one of one channel serves them all */
    cs = sigma_file && channel && sig.nch > 1 ? sv_exr_channel(&sig, channel) : 0;
    if (cf < 0 || ct < 0 || cs < 0) {
        fprintf(stderr, "mapstat: no channel %s\n", channel);
        return 2;
    }
    err = malloc(sizeof(double) * (size_t)fit.width * fit.height);
    for (size_t p = 0; p < (size_t)fit.width * fit.height; p++) {
        double a = scale * fit.data[p * fit.nch + cf], b = truth.data[p * truth.nch + ct], e;
        if (where_file && !(where.data[p * where.nch] >= where_lo && where.data[p * where.nch] < where_hi))
            continue;
        if (!strcmp(mode, "normal")) {
            double d = 0, v[3];
            for (int c = 0; c < 3; c++)
                v[c] = fit.data[p * 3 + sv_exr_component(&fit, c)];
            if (mirror)
                v[1] = -v[1];
            double x = v[0] * cos(turn) - v[1] * sin(turn), y = v[0] * sin(turn) + v[1] * cos(turn);
            v[0] = x;
            v[1] = y;
            for (int c = 0; c < 3; c++)
                d += v[c] * truth.data[p * 3 + sv_exr_component(&truth, c)];
            e = acos(d > 1 ? 1 : d < -1 ? -1 : d) * 180.0 / M_PI;
        } else if (!strcmp(mode, "angle-pi")) {
            a = (mirror ? -a : a) + turn;
            e = fmod(fabs(a - b), M_PI);
            if (e > M_PI / 2)
                e = M_PI - e;
            e *= 180.0 / M_PI;
        } else if (!strcmp(mode, "sigma")) {
            e = fabs(a - b) / sig.data[p * sig.nch + cs];
        } else if (!strcmp(mode, "relative")) {
            e = fabs(a - b) / fabs(b);
        } else {
            e = fabs(a - b);
        }
        if (!isfinite(e))
            e = INFINITY;
        err[n++] = e;
        if (frac_t >= 0 && e <= frac_t)
            within++;
    }
    if (n == 0) {
        fprintf(stderr, "mapstat: no pixel left to measure\n");
        return 2;
    }
    qsort(err, n, sizeof *err, cmp);
    printf("%s %s: n %zu median %.4g p95 %.4g p99 %.4g worst %.4g", mode, argv[2], n, err[n / 2],
           err[(size_t)(0.95 * (n - 1))], err[(size_t)(0.99 * (n - 1))], err[n - 1]);
    if (frac_t >= 0)
        printf(" within %g: %.4f (need >= %g)", frac_t, (double)within / n, frac_min);
    printf("\n");
    if (frac_t >= 0 && (double)within / n < frac_min)
        fail = 1;
    if (median_max >= 0 && err[n / 2] > median_max) {
        printf("FAIL: median %.4g > %g\n", err[n / 2], median_max);
        fail = 1;
    }
    if (p95_max >= 0 && err[(size_t)(0.95 * (n - 1))] > p95_max) {
        printf("FAIL: p95 > %g\n", p95_max);
        fail = 1;
    }
    if (cov_k >= 0) {
        size_t in = 0;
        for (size_t i = 0; i < n; i++)
            in += err[i] <= cov_k;
        printf("within %g sigma: %.4f (need %g to %g)\n", cov_k, (double)in / n, cov_lo, cov_hi);
        if ((double)in / n < cov_lo || (double)in / n > cov_hi) {
            printf("FAIL: coverage outside [%g, %g]\n", cov_lo, cov_hi);
            fail = 1;
        }
    }
    if (fail && frac_t >= 0 && (double)within / n < frac_min)
        printf("FAIL: fraction within %g is %.4f < %g\n", frac_t, (double)within / n, frac_min);
    free(err);
    sv_exr_image_free(&fit);
    sv_exr_image_free(&truth);
    sv_exr_image_free(&sig);
    sv_exr_image_free(&where);
    return fail;
}
