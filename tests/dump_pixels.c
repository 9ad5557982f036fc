/* dump_pixels FIT_JSON FIT_DIR TRUTH_DIR STEP: writes, for every STEP-th
 * pixel, the capture's linearised samples (read by the engine's capture
 * reader), the fitted parameters and the true ones, as text for the
 * independent solver (tests/independent_fit.py):
 *   line 1: "lights K" then K lines "ix iy iz"
 *   then per pixel: "pixel P", "truth kd3 ks3 ax ay phi_a nx ny nz p",
 *   "fit ...same..." (followed by sigma_relight where FIT_DIR has its map),
 *   "samples" + K lines of C values ("nan" where masked). */
#include "../src/capture.h"
#include "../src/config.h"
#include "../src/exrio.h"
#include "../src/geometry.h"
#include "../src/msg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

typedef struct { sv_exr_image kd, ks, ax, ay, pa, n, p, srl; int has_p, has_srl; } maps;

static int load(const char *dir, const char *name, sv_exr_image *img)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    return sv_exr_read(path, img);
}

static int load_maps(const char *dir, maps *m)
{
    char pp[4096];
    snprintf(pp, sizeof pp, "%s/p.exr", dir);
    m->has_p = access(pp, F_OK) == 0 && load(dir, "p", &m->p) == 0;
    snprintf(pp, sizeof pp, "%s/sigma_relight.exr", dir);
    m->has_srl = access(pp, F_OK) == 0 && load(dir, "sigma_relight", &m->srl) == 0;
    return load(dir, "kd", &m->kd) || load(dir, "ks", &m->ks) || load(dir, "alpha_x", &m->ax) ||
           load(dir, "alpha_y", &m->ay) || load(dir, "phi_a", &m->pa) || load(dir, "normal", &m->n);
}

static void print_params(const char *tag, const maps *m, size_t p, int nch)
{
    printf("%s", tag);
    for (int c = 0; c < 3; c++)
        printf(" %.9g", m->kd.data[p * m->kd.nch + sv_exr_component(&m->kd, c < nch ? c : 0)]);
    for (int c = 0; c < 3; c++)
        printf(" %.9g", m->ks.data[p * m->ks.nch + sv_exr_component(&m->ks, c < nch ? c : 0)]);
    printf(" %.9g %.9g %.9g", m->ax.data[p], m->ay.data[p], m->pa.data[p]);
    for (int c = 0; c < 3; c++)
        printf(" %.9g", m->n.data[3 * p + sv_exr_component(&m->n, c)]);
    printf(" %.9g", m->has_p ? m->p.data[p] : 1.0);
    if (m->has_srl)
        printf(" %.9g", m->srl.data[p]);
    printf("\n");
}

int main(int argc, char **argv)
{
    sv_fit_config cfg;
    sv_geometry g;
    sv_capture *cap;
    maps F, T;
    int step;
    if (argc != 5)
        return 2;
    step = atoi(argv[4]);
    if (sv_fit_config_load(argv[1], NULL, &cfg) || !(cap = sv_capture_open(&cfg)) ||
        sv_geometry_build(cfg.rings, cfg.nrings, &g) || load_maps(argv[2], &F) || load_maps(argv[3], &T)) {
        fprintf(stderr, "dump_pixels: %s\n", sv_error_message());
        return 2;
    }
    int w = cap->roi.width, h = cap->roi.height, nch = cap->channels, K = g.nimages;
    float *s = malloc(sizeof(float) * K * nch * w);
    uint8_t *m = malloc((size_t)K * w);
    printf("lights %d channels %d\n", K, nch);
    for (int k = 0; k < K; k++)
        printf("%.9g %.9g %.9g\n", g.lights[4 * k], g.lights[4 * k + 1], g.lights[4 * k + 2]);
    for (int y = 0; y < h; y++) {
        if (sv_capture_read_band(cap, 1, s, m))
            return 2;
        for (int x = 0; x < w; x++) {
            size_t p = (size_t)y * w + x;
            if (p % (size_t)step)
                continue;
            printf("pixel %zu\n", p);
            print_params("truth", &T, p, nch);
            print_params("fit", &F, p, nch);
            printf("samples\n");
            for (int k = 0; k < K; k++) {
                for (int c = 0; c < nch; c++) {
                    if ((m[(size_t)k * w + x] >> c) & 1)
                        printf(" nan");
                    else
                        printf(" %.9g", s[((size_t)k * nch + c) * w + x]);
                }
                printf("\n");
            }
        }
    }
    free(s);
    free(m);
    sv_capture_close(cap);
    sv_geometry_free(&g);
    sv_fit_config_free(&cfg);
    return 0;
}
