/* relight_check FIT_DIR TRUTH_DIR (--rings FIT_JSON | --relight) [bounds]
 *
 * Renders the fitted maps and the ground-truth maps with the independent
 * model of refmodel.h under a set of lights, view along +z, and measures per
 * pixel the RMS difference relative to the truth's mean signal:
 *   --rings FIT_JSON  the capture's own lights (its "rings")
 *   --relight         lights the capture never had: elevations 15, 30, 60,
 *                     75 degrees, twelve azimuths each
 * Bounds (exit 1 when one is missed):
 *   --median-max M  --p95-max M  --p99-max M
 *   --frac-within T F          at least a fraction F of pixels within T
 *   --flag-coverage T F        of the pixels whose error exceeds T, at least a
 *                              fraction F have sigma_alpha_x / alpha_x > S
 *                              (prints how many of the others have it too)
 *                              (with F > 0 and no pixel beyond T: a failure,
 *                              not a pass over nothing; so for the next one)
 *   --sigma-threshold S        S above (default 0.1, issue 3's figure)
 *   --list-unflagged           prints the badly relit pixels left unflagged
 *   --dump FILE                writes a line per pixel: its relit error, and
 *                              with --relight-flag-coverage its sigma_relight
 *                              and relight_uncertain bit (for analyses)
 *   --relight-flag-coverage T F  of the pixels whose error exceeds T, at least
 *                              a fraction F carry the flag relight_uncertain
 *                              (flags.exr, bit 9); prints how many of the
 *                              others carry it too
 *   --relight-sigma-within LO HI  the fraction of pixels whose error is at
 *                              most 2 sigma_relight (sigma_relight.exr) lies
 *                              in [LO, HI]: the predicted error is honest */
#include "../src/exrio.h"
#include "testutil.h"
#include "refmodel.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>


typedef struct {
    sv_exr_image kd, ks, ax, ay, pa, n, p;
    int has_p;
} mapset;

static int load(const char *dir, const char *name, sv_exr_image *img)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    if (sv_exr_read(path, img)) {
        fprintf(stderr, "relight_check: cannot read %s\n", path);
        return -1;
    }
    return 0;
}

static int load_set(const char *dir, int exppow, mapset *m)
{
    m->has_p = exppow;
    return load(dir, "kd", &m->kd) || load(dir, "ks", &m->ks) || load(dir, "alpha_x", &m->ax) ||
           load(dir, "alpha_y", &m->ay) || load(dir, "phi_a", &m->pa) || load(dir, "normal", &m->n) ||
           (exppow && load(dir, "p", &m->p));
}

static double render(const char *dist, const mapset *m, size_t px, int c, v3 i)
{
    const sv_exr_image *n = &m->n;
    v3 nn = unit(mk(n->data[3 * px + sv_exr_component(n, 0)], n->data[3 * px + sv_exr_component(n, 1)],
                    n->data[3 * px + sv_exr_component(n, 2)]));
    v3 t, b;
    ref_frame(m->pa.data[px], nn, &t, &b);
    return brdf_times_cos(dist, i, nn, t, b, m->ax.data[px], m->ay.data[px],
                          m->has_p ? m->p.data[px] : 1.0, m->kd.data[px * m->kd.nch + sv_exr_component(&m->kd, c)],
                          m->ks.data[px * m->ks.nch + sv_exr_component(&m->ks, c)]);
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    char path[4096], *text;
    cJSON *man;
    const char *dist;
    mapset F, T;
    sv_exr_image sig = {0}, srl = {0}, flg = {0};
    v3 lights[600];
    int nl = 0, fail = 0, has_sig;
    double median_max = -1, p95_max = -1, p99_max = -1, frac_t = -1, frac_min = 0, cov_t = -1, cov_min = 0;
    int list_unflagged = 0;
    const char *dump_path = 0;
    double rcov_t = -1, rcov_min = 0, rsw_lo = -1, rsw_hi = 2, sig_t = 0.1;
    if (argc < 4)
        return 2;
    for (int a = 3; a < argc; a++) {
        if (!strcmp(argv[a], "--relight")) {
            for (int e = 0; e < 4; e++)
                for (int k = 0; k < 12; k++) {
                    double th = (e == 0 ? 15 : e == 1 ? 30 : e == 2 ? 60 : 75) * M_PI / 180, ph = k * M_PI / 6;
                    lights[nl++] = mk(sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
                }
        } else if (!strcmp(argv[a], "--rings") && a + 1 < argc) {
            cJSON *cfg, *r;
            if (!(text = test_slurp(argv[++a])) || !(cfg = cJSON_Parse(text)))
                return 2;
            cJSON_ArrayForEach(r, cJSON_GetObjectItem(cfg, "rings")) {
                double th = cJSON_GetObjectItem(r, "theta_i")->valuedouble * M_PI / 180;
                double p0 = cJSON_GetObjectItem(r, "phi0")->valuedouble * M_PI / 180;
                int n = cJSON_GetObjectItem(r, "n")->valueint, s = cJSON_GetObjectItem(r, "sense")->valueint;
                for (int k = 0; k < n && nl < 600; k++) {
                    double ph = p0 + s * 2 * M_PI * k / n;
                    lights[nl++] = mk(sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
                }
            }
        } else if (!strcmp(argv[a], "--median-max") && a + 1 < argc) {
            median_max = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--p95-max") && a + 1 < argc) {
            p95_max = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--p99-max") && a + 1 < argc) {
            p99_max = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--frac-within") && a + 2 < argc) {
            frac_t = atof(argv[++a]);
            frac_min = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--list-unflagged")) {
            list_unflagged = 1;
        } else if (!strcmp(argv[a], "--dump") && a + 1 < argc) {
            dump_path = argv[++a];
        } else if (!strcmp(argv[a], "--relight-flag-coverage") && a + 2 < argc) {
            rcov_t = atof(argv[++a]);
            rcov_min = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--relight-sigma-within") && a + 2 < argc) {
            rsw_lo = atof(argv[++a]);
            rsw_hi = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--sigma-threshold") && a + 1 < argc) {
            sig_t = atof(argv[++a]);
        } else if (!strcmp(argv[a], "--flag-coverage") && a + 2 < argc) {
            cov_t = atof(argv[++a]);
            cov_min = atof(argv[++a]);
        } else {
            fprintf(stderr, "relight_check: unknown argument %s\n", argv[a]);
            return 2;
        }
    }
    snprintf(path, sizeof path, "%s/maps.json", argv[1]);
    if (!(text = test_slurp(path)) || !(man = cJSON_Parse(text)))
        return 2;
    dist = cJSON_GetObjectItem(cJSON_GetObjectItem(man, "model"), "distribution")->valuestring;
    if (load_set(argv[1], !strcmp(dist, "exppow"), &F) || load_set(argv[2], !strcmp(dist, "exppow"), &T))
        return 2;
    snprintf(path, sizeof path, "%s/sigma_alpha_x.exr", argv[1]);
    has_sig = sv_exr_read(path, &sig) == 0;
    if (rcov_t >= 0 || rsw_lo >= 0) {
        snprintf(path, sizeof path, "%s/sigma_relight.exr", argv[1]);
        if (sv_exr_read(path, &srl)) {
            fprintf(stderr, "relight_check: cannot read %s\n", path);
            return 2;
        }
        snprintf(path, sizeof path, "%s/flags.exr", argv[1]);
        if (sv_exr_read(path, &flg)) {
            fprintf(stderr, "relight_check: cannot read %s\n", path);
            return 2;
        }
    }
    size_t np = (size_t)F.ax.width * F.ax.height;
    int nch = F.kd.nch;
    double *err = malloc(sizeof(double) * np);
    size_t over = 0, over_flagged = 0, within = 0, r_over = 0, r_over_fl = 0, r_under_fl = 0, r_within = 0, under_flagged = 0;
    for (size_t px = 0; px < np; px++) {
        double se = 0, st = 0;
        for (int l = 0; l < nl; l++)
            for (int c = 0; c < nch; c++) {
                double t = render(dist, &T, px, c, lights[l]), f = render(dist, &F, px, c, lights[l]);
                se += (f - t) * (f - t);
                st += fabs(t);
            }
        err[px] = sqrt(se / (nl * nch)) / (st / (nl * nch));
        if (!isfinite(err[px]))
            err[px] = INFINITY;
        within += err[px] <= frac_t;
        if (srl.data) {
            int fl = ((unsigned)flg.data[px] >> 9) & 1u;
            r_within += err[px] <= 2 * srl.data[px];
            if (err[px] > rcov_t) {
                r_over++;
                r_over_fl += fl;
            } else {
                r_under_fl += fl;
            }
        }
        int flagged = has_sig && sig.data[px] / F.ax.data[px] > sig_t;
        if (cov_t >= 0 && err[px] <= cov_t) {
            under_flagged += flagged;
        } else if (cov_t >= 0) {
            over++;
            over_flagged += flagged;
            if (list_unflagged && !flagged)
                printf("unflagged pixel %zu: error %.3g alpha_x %.4g (truth %.4g) alpha_y %.4g (truth %.4g) "
                       "sigma_alpha_x/alpha_x %.3g\n", px, err[px], F.ax.data[px], T.ax.data[px],
                       F.ay.data[px], T.ay.data[px], has_sig ? sig.data[px] / F.ax.data[px] : -1.0);
        }
    }
    if (dump_path) {
        FILE *f = fopen(dump_path, "w");
        if (!f) {
            fprintf(stderr, "relight_check: cannot write %s\n", dump_path);
            return 2;
        }
        for (size_t px = 0; px < np; px++)
            fprintf(f, "%zu %.6g %.6g %u\n", px, err[px], srl.data ? srl.data[px] : -1.0,
                    flg.data ? ((unsigned)flg.data[px] >> 9) & 1u : 0u);
        fclose(f);
    }
    qsort(err, np, sizeof *err, cmp);
    double med = err[np / 2], p95 = err[(size_t)(0.95 * (np - 1))], p99 = err[(size_t)(0.99 * (np - 1))];
    printf("relit %s vs %s, %d lights: relative RMS median %.4g p95 %.4g p99 %.4g worst %.4g", argv[1],
           argv[2], nl, med, p95, p99, err[np - 1]);
    if (frac_t >= 0)
        printf(", within %g: %.4f", frac_t, (double)within / np);
    printf("\n");
    if (cov_t >= 0)
        printf("pixels with error > %g: %zu (%.2f%%), of which flagged by sigma(alpha_x)/alpha_x > %g: %.2f%%; "
               "of the others: %.2f%%\n", cov_t, over, 100.0 * over / np, sig_t,
               over ? 100.0 * over_flagged / over : 100.0, np > over ? 100.0 * under_flagged / (np - over) : 0.0);
    if (rcov_t >= 0)
        printf("pixels with error > %g: %zu, of which flagged relight_uncertain: %.2f%%; of the others: %.2f%%\n",
               rcov_t, r_over, r_over ? 100.0 * r_over_fl / r_over : 100.0,
               np > r_over ? 100.0 * r_under_fl / (np - r_over) : 0.0);
    if (rsw_lo >= 0)
        printf("error within 2 sigma_relight on %.2f%% of the pixels (need %g-%g%%)\n", 100.0 * r_within / np,
               100 * rsw_lo, 100 * rsw_hi);
    /* a coverage bound over no pixel at all would pass by measuring nothing */
    if ((rcov_t >= 0 && rcov_min > 0 && !r_over) || (cov_t >= 0 && cov_min > 0 && !over)) {
        printf("FAIL: no pixel is relit worse than %g: the flag coverage asked measures nothing\n",
               rcov_t >= 0 && !r_over ? rcov_t : cov_t);
        fail = 1;
    }
    if (rcov_t >= 0 && r_over && (double)r_over_fl / r_over < rcov_min) {
        printf("FAIL: only %.2f%% of the pixels relit worse than %g are flagged relight_uncertain (need %g%%)\n",
               100.0 * r_over_fl / r_over, rcov_t, 100 * rcov_min);
        fail = 1;
    }
    if (rsw_lo >= 0 && ((double)r_within / np < rsw_lo || (double)r_within / np > rsw_hi)) {
        printf("FAIL: error within 2 sigma_relight on %.2f%% of the pixels, outside %g-%g%%\n",
               100.0 * r_within / np, 100 * rsw_lo, 100 * rsw_hi);
        fail = 1;
    }
    if (median_max >= 0 && med > median_max) {
        printf("FAIL: median %.4g > %g\n", med, median_max);
        fail = 1;
    }
    if (p95_max >= 0 && p95 > p95_max) {
        printf("FAIL: p95 %.4g > %g\n", p95, p95_max);
        fail = 1;
    }
    if (p99_max >= 0 && p99 > p99_max) {
        printf("FAIL: p99 %.4g > %g\n", p99, p99_max);
        fail = 1;
    }
    if (frac_t >= 0 && (double)within / np < frac_min) {
        printf("FAIL: fraction within %g is %.4f < %g\n", frac_t, (double)within / np, frac_min);
        fail = 1;
    }
    if (cov_t >= 0 && over && (double)over_flagged / over < cov_min) {
        printf("FAIL: only %.2f%% of the badly relit pixels are flagged (need %g%%)\n",
               100.0 * over_flagged / over, 100 * cov_min);
        fail = 1;
    }
    free(err);
    return fail;
}
