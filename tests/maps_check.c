/* maps_check DIR: the manifest DIR/maps.json describes the files beside it
 * exactly: every map lists at least one file, every .exr and .png in DIR is
 * listed, once; every listed file exists and has the stated size and channels;
 * every png16-linear file decodes, by the manifest's own formula
 * value = lo + (hi - lo) * code / 65535, to its EXR twin (clamped to
 * [lo, hi]) within half a code step; flags agree between EXR and PNG; the
 * normal map's EXR holds unit vectors; and no value is NaN or infinite. */
#include "../src/exrio.h"
#include "testutil.h"
#include "../src/pngio.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fails;

#define MAX_LISTED 256

/* Every map file in DIR (.exr, .png) is one of the manifest's entries,
 * and no entry is listed twice: a reader that finds the maps through
 * maps.json (as docs/maps.md tells it to) then finds all of them. */
static void check_listing(const char *dir, char listed[][64], int nlisted)
{
    DIR *d = opendir(dir);
    for (int i = 0; i < nlisted; i++)
        for (int j = 0; j < i; j++)
            if (!strcmp(listed[i], listed[j])) {
                printf("FAIL: %s is listed twice\n", listed[i]);
                fails++;
            }
    if (!d) {
        printf("FAIL: cannot list %s\n", dir);
        fails++;
        return;
    }
    for (struct dirent *e; (e = readdir(d));) {
        size_t n = strlen(e->d_name);
        int found = 0;
        if (n < 4 || (strcmp(e->d_name + n - 4, ".exr") && strcmp(e->d_name + n - 4, ".png")))
            continue;
        for (int i = 0; i < nlisted && !found; i++)
            found = !strcmp(listed[i], e->d_name);
        if (!found) {
            printf("FAIL: %s is in %s but not in its maps.json\n", e->d_name, dir);
            fails++;
        }
    }
    closedir(d);
}


int main(int argc, char **argv)
{
    char path[4096], *text;
    cJSON *root, *maps, *m;
    int W, H, nmaps = 0, nlisted = 0;
    static char listed[MAX_LISTED][64];
    if (argc != 2)
        return 2;
    snprintf(path, sizeof path, "%s/maps.json", argv[1]);
    if (!(text = test_slurp(path)) || !(root = cJSON_Parse(text))) {
        printf("FAIL: %s missing or not JSON\n", path);
        return 1;
    }
    W = cJSON_GetObjectItem(root, "width")->valueint;
    H = cJSON_GetObjectItem(root, "height")->valueint;
    maps = cJSON_GetObjectItem(root, "maps");
    cJSON_ArrayForEach(m, maps) {
        const char *name = cJSON_GetObjectItem(m, "name")->valuestring;
        int comps = cJSON_GetObjectItem(m, "components")->valueint;
        cJSON *files = cJSON_GetObjectItem(m, "files"), *f;
        sv_exr_image exr = {0};
        int have_exr = 0;
        nmaps++;
        if (cJSON_GetArraySize(files) < 1) {
            printf("FAIL: map %s lists no file\n", name);
            fails++;
        }
        cJSON_ArrayForEach(f, files) {
            const char *file = cJSON_GetObjectItem(f, "file")->valuestring;
            const char *enc = cJSON_GetObjectItem(f, "encoding")->valuestring;
            if (nlisted < MAX_LISTED)
                snprintf(listed[nlisted++], sizeof listed[0], "%s", file);
            snprintf(path, sizeof path, "%s/%s", argv[1], file);
            if (!strncmp(enc, "exr", 3)) {
                if (sv_exr_read(path, &exr) || exr.width != W || exr.height != H || exr.nch != comps) {
                    printf("FAIL: %s: unreadable or wrong size/channels\n", file);
                    fails++;
                    continue;
                }
                have_exr = 1;
                for (size_t i = 0; i < (size_t)W * H * comps; i++)
                    if (!isfinite(exr.data[i])) {
                        printf("FAIL: %s holds a non-finite value\n", file);
                        fails++;
                        break;
                    }
                if (!strcmp(name, "normal"))
                    for (size_t p = 0; p < (size_t)W * H; p++) {
                        double l = hypot(hypot(exr.data[3 * p], exr.data[3 * p + 1]), exr.data[3 * p + 2]);
                        if (fabs(l - 1) > 1e-5) {
                            printf("FAIL: normal.exr pixel %zu has length %g\n", p, l);
                            fails++;
                            break;
                        }
                    }
            } else {
                sv_png_reader *r = sv_png_open(path);
                int w, h, ch, bits, worst_bad = 0;
                uint16_t *row;
                if (!r) {
                    printf("FAIL: %s unreadable\n", file);
                    fails++;
                    continue;
                }
                sv_png_dims(r, &w, &h, &ch, &bits);
                if (w != W || h != H || ch != cJSON_GetObjectItem(f, "channels")->valueint) {
                    printf("FAIL: %s: size or channels differ from the manifest\n", file);
                    fails++;
                }
                row = malloc(sizeof(uint16_t) * w * ch);
                for (int y = 0; y < h; y++) {
                    sv_png_read_row(r, row);
                    if (!have_exr || !strcmp(enc, "png8-picture"))
                        continue;
                    for (int x = 0; x < w; x++)
                        for (int c = 0; c < ch; c++) {
                            double v = exr.data[((size_t)y * w + x) * exr.nch + sv_exr_component(&exr, c)];
                            if (!strcmp(enc, "png16-raw")) {
                                worst_bad |= row[x * ch + c] != ((unsigned)v & 0xffff);
                                continue;
                            }
                            double lo = cJSON_GetObjectItem(f, "lo")->valuedouble;
                            double hi = cJSON_GetObjectItem(f, "hi")->valuedouble;
                            double dec = lo + (hi - lo) * row[x * ch + c] / 65535.0;
                            double want = v < lo ? lo : v > hi ? hi : v;
                            worst_bad |= fabs(dec - want) > 0.5 * (hi - lo) / 65535.0 * 1.001;
                        }
                }
                if (worst_bad) {
                    printf("FAIL: %s does not decode to %s's EXR values\n", file, name);
                    fails++;
                }
                free(row);
                sv_png_close(r);
            }
        }
        sv_exr_image_free(&exr);
    }
    check_listing(argv[1], listed, nlisted);
    printf("%s: %d maps, %d files checked in %s\n", fails ? "FAIL" : "ok", nmaps, nlisted, argv[1]);
    cJSON_Delete(root);
    free(text);
    return fails ? 1 : 0;
}
