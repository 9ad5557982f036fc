/* synth_check DIR: the images `svbrdf synth` wrote into DIR match, code for
 * code, an independent evaluation of MODEL.md from the ground-truth maps in
 * DIR/truth.  The model is written again here, in double, from MODEL.md's
 * text (not from kernels/model.h), so a mistake in either shows. Geometry,
 * distribution, transfer and black level come from DIR/fit.json.
 * Tolerance: 2 codes (float rounding on the device, then quantisation). */
#include "../src/exrio.h"
#include "../src/pngio.h"
#include "refmodel.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double srgb_enc(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055; }
static double srgb_dec(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }

static int load(const char *dir, const char *name, sv_exr_image *img)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/truth/%s.exr", dir, name);
    return sv_exr_read(path, img);
}

int main(int argc, char **argv)
{
    char path[4096], *text;
    FILE *f;
    long size;
    cJSON *cfg, *rings, *ring;
    sv_exr_image kd, ks, ax, ay, pa, nrm, pp = {0};
    const char *dist, *pattern;
    int srgb, black, k = 0, worst = 0, bad = 0, has_p;
    long checked = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: synth_check DIR\n");
        return 2;
    }
    snprintf(path, sizeof path, "%s/fit.json", argv[1]);
    if (!(f = fopen(path, "rb")))
        return 2;
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = calloc(1, (size_t)size + 1);
    if (fread(text, 1, (size_t)size, f) != (size_t)size)
        return 2;
    fclose(f);
    cfg = cJSON_Parse(text);
    dist = cJSON_GetObjectItem(cfg, "distribution")->valuestring;
    srgb = !strcmp(cJSON_GetObjectItem(cfg, "transfer")->valuestring, "srgb");
    black = cJSON_GetObjectItem(cfg, "black_level")->valueint;
    pattern = cJSON_GetObjectItem(cJSON_GetObjectItem(cfg, "inputs"), "pattern")->valuestring;
    rings = cJSON_GetObjectItem(cfg, "rings");
    has_p = !strcmp(dist, "exppow");
    if (load(argv[1], "kd", &kd) || load(argv[1], "ks", &ks) || load(argv[1], "alpha_x", &ax) ||
        load(argv[1], "alpha_y", &ay) || load(argv[1], "phi_a", &pa) || load(argv[1], "normal", &nrm) ||
        (has_p && load(argv[1], "p", &pp))) {
        fprintf(stderr, "synth_check: cannot read the truth maps\n");
        return 2;
    }
    cJSON_ArrayForEach(ring, rings) {
        double ti = cJSON_GetObjectItem(ring, "theta_i")->valuedouble * M_PI / 180;
        double phi0 = cJSON_GetObjectItem(ring, "phi0")->valuedouble * M_PI / 180;
        int n = cJSON_GetObjectItem(ring, "n")->valueint;
        int sense = cJSON_GetObjectItem(ring, "sense")->valueint;
        for (int j = 0; j < n; j++, k++) {
            char name[256], file[4096];
            double phi = phi0 + sense * 2 * M_PI * j / n;
            v3 i = mk(sin(ti) * cos(phi), sin(ti) * sin(phi), cos(ti));
            sv_png_reader *r;
            int w, h, ch, bits;
            uint16_t *row;
            snprintf(name, sizeof name, pattern, k);
            snprintf(file, sizeof file, "%s/%s", argv[1], name);
            if (!(r = sv_png_open(file))) {
                fprintf(stderr, "synth_check: cannot open %s\n", file);
                return 2;
            }
            sv_png_dims(r, &w, &h, &ch, &bits);
            row = malloc(sizeof(uint16_t) * w * ch);
            double maxcode = (1 << bits) - 1;
            for (int y = 0; y < h; y++) {
                sv_png_read_row(r, row);
                for (int x = 0; x < w; x++) {
                    size_t p = (size_t)y * w + x;
                    v3 nn = unit(mk(nrm.data[3 * p + sv_exr_component(&nrm, 0)], nrm.data[3 * p + sv_exr_component(&nrm, 1)],
                                     nrm.data[3 * p + sv_exr_component(&nrm, 2)]));
                    v3 t, b;
                    ref_frame(pa.data[p], nn, &t, &b);
                    for (int c = 0; c < ch; c++) {
                        double v = brdf_times_cos(dist, i, nn, t, b, ax.data[p], ay.data[p],
                                                  has_p ? pp.data[p] : 1, kd.data[p * kd.nch + sv_exr_component(&kd, c)],
                                                  ks.data[p * ks.nch + sv_exr_component(&ks, c)]);
                        double code = srgb ? maxcode * srgb_enc(v + srgb_dec(black / maxcode))
                                           : v * maxcode + black;
                        long e = lround(code > maxcode ? maxcode : code);
                        int d = abs((int)(e - row[(size_t)x * ch + c]));
                        if (d > worst)
                            worst = d;
                        bad += d > 2;
                        checked++;
                    }
                }
            }
            free(row);
            sv_png_close(r);
        }
    }
    printf("synth_check %s: %s, %ld codes compared, worst difference %d codes, %d over 2\n",
           argv[1], dist, checked, worst, bad);
    return bad ? 1 : 0;
}
