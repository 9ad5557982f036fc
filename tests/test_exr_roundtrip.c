/* test_exr_roundtrip: maps written row by row to OpenEXR read back exactly,
 * float and uint32 channels, on the rows of a real scene (values at a bound
 * of their range included: the rows that Debian 12's OpenEXR 3.1.5 ZIPS
 * encoder corrupted), and nothing exists under the final name before the
 * writer finishes. */
#include "testutil.h"
#include "../src/config.h"
#include "../src/exrio.h"
#include "../src/msg.h"
#include "../src/scenes.h"
#include "../kernels/params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int main(void)
{
    sv_synth_config cfg;
    const int W = 128, H = 64;
    size_t np = (size_t)W * H;
    float *params = malloc(sizeof(float) * SV_P_COUNT * np), *rgb = malloc(sizeof(float) * 3 * W);
    uint32_t *u = malloc(sizeof(uint32_t) * W);
    const char *y[] = {"Y"}, *c3[] = {"R", "G", "B"};
    sv_exr_image a, b, f;
    int bad = 0;
    memset(&cfg, 0, sizeof cfg);
    cfg.scene = SV_SCENE_POPULATION;
    cfg.width = W;
    cfg.height = H;
    cfg.channels = 3;
    cfg.nrings = 1;
    cfg.rings[0].theta_i = M_PI / 4;
    cfg.rings[0].n = 20;
    cfg.rings[0].sense = 1;
    cfg.population.alpha_y[0] = 0.05;
    cfg.population.alpha_y[1] = 0.5;
    cfg.population.anisotropy[0] = 1.25;
    cfg.population.anisotropy[1] = 4;
    cfg.population.peak_ratio[0] = 1;
    cfg.population.peak_ratio[1] = 10;
    cfg.seed = 1;
    cfg.exppow_p = 1;
    sv_scene_band(&cfg, 0, H, NULL, params);
    test_workdir("test_exr_roundtrip");
    unlink("ax.exr");
    unlink("kd.exr");
    unlink("flags.exr");

    sv_exr_writer *w1 = sv_exr_create("ax.exr", W, H, 1, y, 0);
    sv_exr_writer *w3 = sv_exr_create("kd.exr", W, H, 3, c3, 0);
    sv_exr_writer *wu = sv_exr_create("flags.exr", W, H, 1, y, 1);
    if (!w1 || !w3 || !wu) {
        printf("FAIL: create: %s\n", sv_error_message());
        return 1;
    }
    for (int r = 0; r < H; r++) {
        for (int x = 0; x < W; x++) {
            for (int c = 0; c < 3; c++)
                rgb[3 * x + c] = params[(SV_P_KD + c) * np + (size_t)r * W + x];
            u[x] = (uint32_t)(r * W + x) * 97u + 0x10000u;   /* < 2^24: exact as float */
        }
        if (sv_exr_write_row(w1, params + SV_P_AX * np + (size_t)r * W) || sv_exr_write_row(w3, rgb) ||
            sv_exr_write_row(wu, u)) {
            printf("FAIL: write: %s\n", sv_error_message());
            return 1;
        }
    }
    if (access("ax.exr", F_OK) == 0) {
        printf("FAIL: ax.exr exists before the writer finished\n");
        bad++;
    }
    if (sv_exr_finish(w1) || sv_exr_finish(w3) || sv_exr_finish(wu) || sv_exr_read("ax.exr", &a) ||
        sv_exr_read("kd.exr", &b) || sv_exr_read("flags.exr", &f)) {
        printf("FAIL: %s\n", sv_error_message());
        return 1;
    }
    for (size_t p = 0; p < np; p++) {
        bad += a.data[p] != params[SV_P_AX * np + p];
        for (int c = 0; c < 3; c++)
            bad += b.data[3 * p + (size_t)sv_exr_component(&b, c)] != params[(SV_P_KD + c) * np + p];
    }
    /* uint32 channels come back as floats, exact below 2^24 */
    for (size_t p = 0; p < np; p++)
        bad += (uint32_t)f.data[p] != (uint32_t)p * 97u + 0x10000u;
    printf("%s: %d mismatching values over %zu pixels\n", bad ? "FAIL" : "ok", bad, np);
    sv_exr_image_free(&a);
    sv_exr_image_free(&b);
    sv_exr_image_free(&f);
    free(params);
    free(rgb);
    free(u);
    return bad ? 1 : 0;
}
