/* gltf_check FILE.gltf MAPS_DIR: decodes the material of an exported glTF
 * by the glTF specification's own formulas and compares every pixel with
 * the maps it came from (their EXR files):
 *   alpha_y = roughness^2, alpha_x = mix(alpha_y, 1, strength^2)
 *     (KHR_materials_anisotropy), within 1% relative;
 *   phi_a = atan2(direction.y, direction.x) mod pi, within 0.5 degrees
 *     (where alpha_x / alpha_y >= 1.05: an isotropic pixel has no axis);
 *   F0 = specular colour (KHR_materials_ior with ior 0, KHR_materials_specular),
 *     ks = F0 / s, kd = base colour (1 - F0) / s with s the asset's
 *     radiance_scale, within 1% of the largest channel (unclipped pixels);
 *   the normal, (2 rgb - 1) normalised, within 0.1 degrees.
 * The textures are found through the document (material -> texture ->
 * image uri), not by their file names.  Prints the worst errors; exit 1
 * when any bound is missed. */
#include "../src/exrio.h"
#include "../src/pngio.h"
#include "testutil.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct { int w, h; uint16_t *px; } tex;

static double srgb_decode(double v)
{
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

/* A relative URI reference's file name: %XX decoded (RFC 3986), as glTF
 * loaders resolve it. */
static void uri_path(const char *dir, const char *uri, char *out, size_t n)
{
    size_t k = (size_t)snprintf(out, n, "%s/", dir);
    for (; *uri && k + 1 < n; uri++) {
        unsigned v;
        if (uri[0] == '%' && sscanf(uri + 1, "%2x", &v) == 1) {
            out[k++] = (char)v;
            uri += 2;
        } else {
            out[k++] = *uri;
        }
    }
    out[k] = '\0';
}

static int load_tex(const char *dir, cJSON *doc, cJSON *ref, tex *t)
{
    char path[4096];
    int idx = cJSON_GetObjectItem(ref, "index")->valueint, ch, bits;
    cJSON *texture = cJSON_GetArrayItem(cJSON_GetObjectItem(doc, "textures"), idx);
    int src = cJSON_GetObjectItem(texture, "source")->valueint;
    cJSON *img = cJSON_GetArrayItem(cJSON_GetObjectItem(doc, "images"), src);
    sv_png_reader *r;
    uri_path(dir, cJSON_GetObjectItem(img, "uri")->valuestring, path, sizeof path);
    if (!(r = sv_png_open(path))) {
        printf("FAIL: cannot read %s\n", path);
        return -1;
    }
    sv_png_dims(r, &t->w, &t->h, &ch, &bits);
    if (ch != 3 || bits != 16) {
        printf("FAIL: %s: %d channels of %d bits, expected 16-bit RGB\n", path, ch, bits);
        sv_png_close(r);
        return -1;
    }
    t->px = malloc(sizeof(uint16_t) * 3 * t->w * t->h);
    for (int y = 0; y < t->h; y++)
        if (sv_png_read_row(r, t->px + (size_t)3 * t->w * y)) {
            printf("FAIL: %s: row %d\n", path, y);
            sv_png_close(r);
            return -1;
        }
    sv_png_close(r);
    return 0;
}

static double at(const tex *t, size_t p, int c) { return t->px[3 * p + c] / 65535.0; }

static int load_map(const char *dir, const char *name, sv_exr_image *m)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    if (sv_exr_read(path, m)) {
        printf("FAIL: cannot read %s\n", path);
        return -1;
    }
    return 0;
}

static double val(const sv_exr_image *m, size_t p, int c)
{
    return m->data[p * m->nch + sv_exr_component(m, m->nch == 1 ? 0 : c)];
}

int main(int argc, char **argv)
{
    char dir[4096], *text, *slash;
    cJSON *doc, *mat, *pbr, *ext, *asset;
    tex base, mr, nrm, an, spec;
    sv_exr_image kd = {0}, ks = {0}, ax = {0}, ay = {0}, pa = {0}, n = {0};
    double s, worst_ax = 0, worst_ay = 0, worst_pa = 0, worst_kd = 0, worst_ks = 0, worst_n = 0;
    long checked_pa = 0, checked_k = 0;
    if (argc != 3)
        return 2;
    snprintf(dir, sizeof dir, "%s", argv[1]);
    if ((slash = strrchr(dir, '/')))
        *slash = '\0';
    else
        strcpy(dir, ".");
    if (!(text = test_slurp(argv[1])) || !(doc = cJSON_Parse(text))) {
        printf("FAIL: %s missing or not JSON\n", argv[1]);
        return 1;
    }
    mat = cJSON_GetArrayItem(cJSON_GetObjectItem(doc, "materials"), 0);
    pbr = cJSON_GetObjectItem(mat, "pbrMetallicRoughness");
    ext = cJSON_GetObjectItem(mat, "extensions");
    asset = cJSON_GetObjectItem(doc, "asset");
    s = cJSON_GetObjectItem(cJSON_GetObjectItem(asset, "extras"), "radiance_scale")->valuedouble;
    if (cJSON_GetObjectItem(pbr, "metallicFactor")->valuedouble != 0 ||
        cJSON_GetObjectItem(cJSON_GetObjectItem(ext, "KHR_materials_ior"), "ior")->valuedouble != 0) {
        printf("FAIL: expected metallicFactor 0 and ior 0\n");
        return 1;
    }
    if (load_tex(dir, doc, cJSON_GetObjectItem(pbr, "baseColorTexture"), &base) ||
        load_tex(dir, doc, cJSON_GetObjectItem(pbr, "metallicRoughnessTexture"), &mr) ||
        load_tex(dir, doc, cJSON_GetObjectItem(mat, "normalTexture"), &nrm) ||
        load_tex(dir, doc, cJSON_GetObjectItem(cJSON_GetObjectItem(ext, "KHR_materials_anisotropy"), "anisotropyTexture"), &an) ||
        load_tex(dir, doc, cJSON_GetObjectItem(cJSON_GetObjectItem(ext, "KHR_materials_specular"), "specularColorTexture"), &spec) ||
        load_map(argv[2], "kd", &kd) || load_map(argv[2], "ks", &ks) || load_map(argv[2], "alpha_x", &ax) ||
        load_map(argv[2], "alpha_y", &ay) || load_map(argv[2], "phi_a", &pa) || load_map(argv[2], "normal", &n))
        return 1;
    if (base.w != kd.width || base.h != kd.height) {
        printf("FAIL: textures %dx%d, maps %dx%d\n", base.w, base.h, kd.width, kd.height);
        return 1;
    }
    for (size_t p = 0; p < (size_t)kd.width * kd.height; p++) {
        double r = at(&mr, p, 1), str = at(&an, p, 2);
        double dx = 2 * at(&an, p, 0) - 1, dy = 2 * at(&an, p, 1) - 1;
        double a_y = r * r, a_x = a_y + (1 - a_y) * str * str;
        double tx = val(&ax, p, 0), ty = val(&ay, p, 0);
        worst_ax = fmax(worst_ax, fabs(a_x / tx - 1));
        worst_ay = fmax(worst_ay, fabs(a_y / ty - 1));
        if (tx / ty >= 1.05) {
            double d = fmod(fabs(atan2(dy, dx) - val(&pa, p, 0)), M_PI);
            worst_pa = fmax(worst_pa, fmin(d, M_PI - d) * 180 / M_PI);
            checked_pa++;
        }
        {
            double v[3], len, dot = 0;
            for (int c = 0; c < 3; c++)
                v[c] = 2 * at(&nrm, p, c) - 1;
            len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            for (int c = 0; c < 3; c++)
                dot += v[c] / len * val(&n, p, c);
            worst_n = fmax(worst_n, acos(fmin(1, dot)) * 180 / M_PI);
        }
        {
            double most = 0, ekd = 0, eks = 0;
            int clipped = 0;
            for (int c = 0; c < 3; c++) {
                double f0 = srgb_decode(at(&spec, p, c)), bc = srgb_decode(at(&base, p, c));
                double dkd = bc * (1 - f0) / s, dks = f0 / s;
                clipped |= at(&spec, p, c) >= 1 || at(&base, p, c) >= 1;
                most = fmax(most, fmax(val(&kd, p, c), val(&ks, p, c)));
                ekd = fmax(ekd, fabs(dkd - val(&kd, p, c)));
                eks = fmax(eks, fabs(dks - val(&ks, p, c)));
            }
            if (!clipped && most > 0) {
                worst_kd = fmax(worst_kd, ekd / most);
                worst_ks = fmax(worst_ks, eks / most);
                checked_k++;
            }
        }
    }
    printf("decoded by glTF's formulas, worst over %dx%d pixels: alpha_x %.3g%%, alpha_y %.3g%%, "
           "phi_a %.3g deg (%ld anisotropic pixels), normal %.3g deg, kd %.3g%%, ks %.3g%% "
           "(%ld unclipped pixels; radiance scale %.4g)\n", kd.width, kd.height, 100 * worst_ax,
           100 * worst_ay, worst_pa, checked_pa, worst_n, 100 * worst_kd, 100 * worst_ks, checked_k, s);
    if (worst_ax > 0.01 || worst_ay > 0.01 || worst_pa > 0.5 || worst_n > 0.1 || worst_kd > 0.01 ||
        worst_ks > 0.01 || checked_k < (long)kd.width * kd.height / 2 || checked_pa == 0) {
        printf("FAIL: a decoded value is outside its bound (or too few pixels were checked)\n");
        return 1;
    }
    printf("PASS\n");
    return 0;
}
