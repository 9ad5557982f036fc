/* mapsread.c: maps back into parameter planes. */
#include "mapsread.h"
#include "config.h"
#include "exrio.h"
#include "fsutil.h"
#include "msg.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int load_map(const char *dir, const char *name, int nch, const sv_maps_data *m,
                    sv_exr_image *img)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    if (sv_exr_read(path, img))
        return -1;
    if ((m->width && (img->width != m->width || img->height != m->height)) ||
        (nch && img->nch != nch))
        return sv_error("'%s': %dx%d with %d channel(s), expected %dx%d with %d", path, img->width,
                        img->height, img->nch, m->width, m->height, nch);
    return 0;
}

/* A map the folder may lack: 0 with img left empty when its file is not there. */
static int load_optional(const char *dir, const char *name, int nch, const sv_maps_data *m,
                         sv_exr_image *img)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    if (access(path, F_OK) != 0)
        return 0;
    return load_map(dir, name, nch, m, img);
}

/* Residual, standard errors and flags, where the folder has them. */
static int load_fit_maps(const char *dir, sv_maps_data *m)
{
    static const struct { const char *name; int plane; } sig[] = {
        {"sigma_phi_a", SV_P_SIG_PHIA}, {"sigma_alpha_x", SV_P_SIG_AX}, {"sigma_alpha_y", SV_P_SIG_AY},
        {"sigma_normal", SV_P_SIG_N}, {"sigma_p", SV_P_SIG_P}, {"sigma_relight", SV_P_SIG_RELIGHT}};
    const size_t np = (size_t)m->width * m->height;
    sv_exr_image img = {0};
    int rc = -1;
    if (load_optional(dir, "residual", 1, m, &img))
        return -1;
    if ((m->has_residual = img.data != NULL))
        memcpy(m->params + SV_P_RESID * np, img.data, sizeof(float) * np);
    sv_exr_image_free(&img);
    for (size_t i = 0; i < sizeof sig / sizeof sig[0]; i++) {
        if (load_optional(dir, sig[i].name, 1, m, &img))
            return -1;
        if (img.data) {
            memcpy(m->params + sig[i].plane * np, img.data, sizeof(float) * np);
            m->has_sigma = 1;
        }
        sv_exr_image_free(&img);
    }
    static const struct { const char *name; int plane; } rgb_sig[] = {{"sigma_ks", SV_P_SIG_KS},
                                                                       {"sigma_kd", SV_P_SIG_KD}};
    for (size_t i = 0; i < sizeof rgb_sig / sizeof rgb_sig[0]; i++) {
        if (load_optional(dir, rgb_sig[i].name, m->channels, m, &img))
            return -1;
        for (size_t p = 0; img.data && p < np; p++)
            for (int c = 0; c < 3; c++)
                m->params[(rgb_sig[i].plane + c) * np + p] =
                    img.data[p * img.nch + sv_exr_component(&img, m->channels == 3 ? c : 0)];
        sv_exr_image_free(&img);
    }
    if (load_optional(dir, "flags", 1, m, &img))
        return -1;
    if (img.data) {
        /* the reader gives the uint32 words as float values (exact below 2^24) */
        if ((m->flags = malloc(sizeof(uint32_t) * np)))
            for (size_t p = 0; p < np; p++)
                m->flags[p] = (uint32_t)img.data[p];
        else
            sv_error("out of memory");
    }
    rc = img.data && !m->flags ? -1 : 0;
    sv_exr_image_free(&img);
    return rc;
}

int sv_maps_load(const char *dir, sv_maps_data *m)
{
    char path[4096], *text = NULL;
    cJSON *man = NULL;
    sv_exr_image kd = {0}, ks = {0}, ax = {0}, ay = {0}, pa = {0}, n = {0}, pe = {0};
    int rc = -1;
    memset(m, 0, sizeof *m);
    struct stat st;
    if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode))   /* a configuration, or one map, given for the folder */
        return sv_error("maps: '%s' is a file: give the folder of maps a fit wrote (its output.folder, "
                        "which holds maps.json)", dir);
    snprintf(path, sizeof path, "%s/maps.json", dir);
    if (!(text = sv_read_file(path, NULL)))
        return sv_error_prefix("maps: ");
    const cJSON *model, *dist;
    if (!(man = cJSON_Parse(text)) || !(model = cJSON_GetObjectItem(man, "model")) ||
        !(dist = cJSON_GetObjectItem(model, "distribution")) || !cJSON_IsString(dist)) {
        sv_error("'%s': not a maps.json of svbrdf (no model.distribution)", path);
        goto done;
    }
    m->distribution = -1;
    for (int i = 0; sv_distribution_names[i]; i++)
        if (!strcmp(sv_distribution_names[i], dist->valuestring))
            m->distribution = i;
    if (m->distribution < 0) {
        sv_error("'%s': unknown distribution '%s'", path, dist->valuestring);
        goto done;
    }
    m->irradiance[0] = m->irradiance[1] = m->irradiance[2] = 1.0;
    {
        const cJSON *e = cJSON_GetObjectItem(model, "irradiance");
        for (int c = 0; c < 3 && cJSON_IsArray(e) && cJSON_GetArraySize(e) == 3; c++)
            m->irradiance[c] = cJSON_GetArrayItem(e, c)->valuedouble;
    }
    if (load_map(dir, "kd", 0, m, &kd))
        goto done;
    m->width = kd.width;
    m->height = kd.height;
    m->channels = kd.nch == 3 ? 3 : 1;
    if (load_map(dir, "ks", kd.nch, m, &ks) || load_map(dir, "alpha_x", 1, m, &ax) ||
        load_map(dir, "alpha_y", 1, m, &ay) || load_map(dir, "phi_a", 1, m, &pa) ||
        load_map(dir, "normal", 3, m, &n) ||
        (m->distribution == SV_DIST_EXPPOW && load_map(dir, "p", 1, m, &pe)))
        goto done;
    const size_t np = (size_t)m->width * m->height;
    if (!(m->params = calloc(SV_P_COUNT * np, sizeof(float)))) {
        sv_error("out of memory for maps of %dx%d", m->width, m->height);
        goto done;
    }
    for (size_t p = 0; p < np; p++) {
        float *P = m->params;
        for (int c = 0; c < 3; c++) {
            int cc = m->channels == 3 ? c : 0;
            P[(SV_P_KD + c) * np + p] = kd.data[p * kd.nch + sv_exr_component(&kd, cc)];
            P[(SV_P_KS + c) * np + p] = ks.data[p * ks.nch + sv_exr_component(&ks, cc)];
        }
        /* the normal's x, y, z are stored as R, G, B (docs/maps.md) */
        float nx = n.data[3 * p + sv_exr_component(&n, 0)], ny = n.data[3 * p + sv_exr_component(&n, 1)];
        float nz = n.data[3 * p + sv_exr_component(&n, 2)];
        P[SV_P_AX * np + p] = ax.data[p];
        P[SV_P_AY * np + p] = ay.data[p];
        P[SV_P_PHIA * np + p] = pa.data[p];
        P[SV_P_THN * np + p] = acosf(fminf(fmaxf(nz, -1.0f), 1.0f));
        P[SV_P_PHIN * np + p] = atan2f(ny, nx);
        P[SV_P_P * np + p] = pe.data ? pe.data[p] : 1.0f;
    }
    if (load_fit_maps(dir, m))
        goto done;
    rc = 0;
done:
    if (rc)
        sv_maps_data_free(m);
    cJSON_Delete(man);
    free(text);
    sv_exr_image_free(&kd);
    sv_exr_image_free(&ks);
    sv_exr_image_free(&ax);
    sv_exr_image_free(&ay);
    sv_exr_image_free(&pa);
    sv_exr_image_free(&n);
    sv_exr_image_free(&pe);
    return rc;
}

void sv_maps_data_free(sv_maps_data *m)
{
    free(m->params);
    m->params = NULL;
    free(m->flags);
    m->flags = NULL;
}
