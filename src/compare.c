/* compare.c: map-by-map differences between two fits of one capture. */
#include "compare.h"
#include "exrio.h"
#include "msg.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { DIFF_RELATIVE, DIFF_AXIS, DIFF_VECTOR, DIFF_EXACT };

/* How a map's values are compared, and how close is the same answer: the
 * two devices round differently (exp, pow, sin in float), so a search that
 * is nearly tied can end a step apart; the tolerance is what a user would
 * call the same map (docs/compare.md). */
static void tolerance(const char *name, int *kind, double *tol)
{
    *kind = DIFF_RELATIVE;
    *tol = 1e-3;
    if (!strcmp(name, "phi_a")) {
        *kind = DIFF_AXIS;
        *tol = 0.1;           /* degrees */
    } else if (!strcmp(name, "normal")) {
        *kind = DIFF_VECTOR;
        *tol = 0.1;           /* degrees */
    } else if (!strcmp(name, "flags")) {
        *kind = DIFF_EXACT;
        *tol = 0;
    } else if (!strncmp(name, "sigma_", 6) || !strcmp(name, "residual")) {
        *tol = 1e-2;
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* 1: within tolerance for every map; 0: one map is not; -1: error. */
static int compare_one(const char *a_path, const char *b_path, const char *name, double max_outside)
{
    sv_exr_image a, b;
    int kind, rc = -1;
    double tol;
    if (sv_exr_read(a_path, &a))
        return -1;
    if (sv_exr_read(b_path, &b)) {
        sv_exr_image_free(&a);
        return -1;
    }
    tolerance(name, &kind, &tol);
    const size_t np = (size_t)a.width * a.height;
    double *d = NULL;
    if (a.width != b.width || a.height != b.height || a.nch != b.nch) {
        sv_error("'%s' and '%s' differ in size or channels", a_path, b_path);
        goto done;
    }
    int per = kind == DIFF_VECTOR ? 1 : a.nch;
    if (!(d = malloc(sizeof *d * np * per))) {
        sv_error("out of memory");
        goto done;
    }
    size_t n = 0, outside = 0;
    for (size_t p = 0; p < np; p++) {
        if (kind == DIFF_VECTOR) {
            double dot = 0, na = 0, nb = 0;
            for (int c = 0; c < 3; c++) {
                double u = a.data[p * 3 + c], v = b.data[p * 3 + c];
                dot += u * v;
                na += u * u;
                nb += v * v;
            }
            double cs = na > 0 && nb > 0 ? dot / sqrt(na * nb) : 1;
            d[n] = acos(fmin(fmax(cs, -1.0), 1.0)) * 180.0 / M_PI;
            outside += d[n++] > tol;
            continue;
        }
        for (int c = 0; c < a.nch; c++) {
            double u = a.data[p * a.nch + c], v = b.data[p * a.nch + c];
            double e;
            if (kind == DIFF_AXIS) {
                e = fmod(fabs(u - v), M_PI);
                e = fmin(e, M_PI - e) * 180.0 / M_PI;
                outside += e > tol;
            } else if (kind == DIFF_EXACT) {
                e = fabs(u - v);
                outside += e != 0;
            } else {
                e = fabs(u - v) / fmax(fmax(fabs(u), fabs(v)), 1e-6);
                outside += e > tol;
            }
            d[n++] = e;
        }
    }
    qsort(d, n, sizeof *d, cmp_double);
    double frac = n ? (double)outside / n : 0;
    printf("compare: %-14s median %-10.3g p99 %-10.3g max %-10.3g outside %s %g: %.4f%s\n", name,
           d[n / 2], d[(size_t)(0.99 * (n - 1))], d[n - 1],
           kind == DIFF_AXIS || kind == DIFF_VECTOR ? "deg" : kind == DIFF_EXACT ? "exact" : "rel",
           tol, frac, frac > max_outside ? "  (too many)" : "");
    rc = frac <= max_outside;
done:
    free(d);
    sv_exr_image_free(&a);
    sv_exr_image_free(&b);
    return rc;
}

int sv_compare_maps(const char *dir_a, const char *dir_b, double max_outside)
{
    DIR *d = opendir(dir_a);
    int all = 1, maps = 0;
    if (!d)
        return sv_error("cannot open '%s'", dir_a);
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        char a[4096], b[4096], name[256];
        if (len < 5 || strcmp(e->d_name + len - 4, ".exr") || len - 4 >= sizeof name)
            continue;
        memcpy(name, e->d_name, len - 4);
        name[len - 4] = '\0';
        snprintf(a, sizeof a, "%s/%s", dir_a, e->d_name);
        snprintf(b, sizeof b, "%s/%s", dir_b, e->d_name);
        int r = compare_one(a, b, name, max_outside);
        if (r < 0) {
            closedir(d);
            return -1;
        }
        all &= r;
        maps++;
    }
    closedir(d);
    if (!maps)
        return sv_error("no OpenEXR maps in '%s'", dir_a);
    return all ? 0 : 1;
}
