/* warpload.c: an aligned fit's warps read back (warpload.h). */
#include "warpload.h"
#include "fsutil.h"
#include "msg.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <stdlib.h>

/* The 9 numbers of images[k].warp, or -1 naming what is wrong. */
static int read_warp(const cJSON *e, int k, double *w)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(e, "warp");
    if (!cJSON_IsArray(m) || cJSON_GetArraySize(m) != 9)
        return sv_error("images[%d].warp is not an array of 9 numbers", k);
    for (int i = 0; i < 9; i++) {
        const cJSON *v = cJSON_GetArrayItem(m, i);
        if (!cJSON_IsNumber(v))
            return sv_error("images[%d].warp[%d] is not a number", k, i);
        w[i] = v->valuedouble;
    }
    return 0;
}

int sv_capture_warps_from(sv_capture *cap, const sv_fit_config *cfg, const char *maps_dir, int band_rows)
{
    char path[PATH_MAX];
    char *text = NULL;
    cJSON *root = NULL;
    double *w = NULL;
    int rc = -1;
    if (!cfg->align.enabled)
        return 0;
    sv_join(path, sizeof path, maps_dir, "warps.json");
    if (!(text = sv_read_file(path, NULL))) {
        sv_error_prefix("the configuration aligns its images (\"align\"), and the maps hold no "
                        "warps of the fit's: ");
        goto done;
    }
    if (!(root = cJSON_Parse(text))) {
        sv_error("'%s': not JSON", path);
        goto done;
    }
    const cJSON *images = cJSON_GetObjectItemCaseSensitive(root, "images");
    if (!cJSON_IsArray(images) || cJSON_GetArraySize(images) != cfg->ninputs) {
        sv_error("'%s': %d image(s) in \"images\", the configuration %d inputs", path,
                 cJSON_IsArray(images) ? cJSON_GetArraySize(images) : 0, cfg->ninputs);
        goto done;
    }
    if (!(w = malloc(sizeof(double) * 9 * (size_t)cfg->ninputs))) {
        sv_error("out of memory");
        goto done;
    }
    for (int k = 0; k < cfg->ninputs; k++)
        if (read_warp(cJSON_GetArrayItem(images, k), k, w + 9 * (size_t)k)) {
            sv_error_prefix("'%s': ", path);
            goto done;
        }
    cap->own_warps = w;   /* the capture's from here on, freed when it closes */
    w = NULL;
    rc = sv_capture_set_warps(cap, cap->own_warps, band_rows);
done:
    free(w);
    cJSON_Delete(root);
    free(text);
    return rc;
}
