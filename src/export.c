/* export.c: `svbrdf export --gltf`: a glTF 2.0 quad carrying the maps.
 *
 * The quad lies in the material frame of docs/model.md (+x = increasing
 * column, +y = up the image, +z = towards the camera), so glTF's world axes
 * are the material's; its tangent is +x and its bitangent +y, which makes
 * the normal map and the anisotropy direction texture the material-frame
 * values without any flip.  The mapping of each parameter, and what it
 * loses, is in docs/export.md. */
#include "export.h"
#include "fsutil.h"
#include "mapsread.h"
#include "msg.h"
#include "pngio.h"
#include "srgb.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

sv_gltf_aniso sv_gltf_anisotropy(double alpha_x, double alpha_y, double phi_a)
{
    /* KHR_materials_anisotropy: alpha_b = roughness^2 and
     * alpha_t = mix(roughness^2, 1, strength^2), alpha_t along the direction */
    sv_gltf_aniso g;
    double ay = alpha_y < 0 ? 0 : alpha_y > 1 ? 1 : alpha_y;
    double ax = alpha_x < ay ? ay : alpha_x > 1 ? 1 : alpha_x;
    g.roughness = sqrt(ay);
    g.strength = ay < 1 ? sqrt((ax - ay) / (1 - ay)) : 0;
    g.dir_x = cos(phi_a);
    g.dir_y = sin(phi_a);
    return g;
}

static double clamp01(double v, long *clipped)
{
    if (v < 0 || v > 1) {
        (*clipped)++;
        return v < 0 ? 0 : 1;
    }
    return v;
}

enum { TEX_BASE, TEX_MR, TEX_NORMAL, TEX_ANISO, TEX_SPEC, TEX_COUNT };

static const struct {
    const char *suffix, *name;
    int srgb;
} textures[TEX_COUNT] = {
    {"_basecolor.png", "base colour: kd / (1 - ks), sRGB", 1},
    {"_metallic_roughness.png", "G: roughness = sqrt(alpha_y), B: metallic 0", 0},
    {"_normal.png", "normal, (n + 1) / 2, +y up", 0},
    {"_anisotropy.png", "RG: (cos phi_a, sin phi_a), B: anisotropy strength", 0},
    {"_specular.png", "specular colour F0 = ks, sRGB", 1},
};

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* The radiance scale s (docs/export.md): glTF's F0 and base colour live in
 * [0, 1], and they hold s ks and s kd / (1 - s ks), so s (kd + ks) <= 1 is
 * needed.  Image-unit maps often exceed it (the light's irradiance is folded
 * in); s is set so that 99.9% of the pixels fit, and the rest clip. */
static int radiance_scale(const sv_maps_data *m, double *scale)
{
    const size_t np = (size_t)m->width * m->height;
    float *v = malloc(sizeof(float) * np);
    size_t n = 0;
    if (!v)
        return sv_error("out of memory");
    for (size_t p = 0; p < np; p++) {
        float most = 0;
        for (int c = 0; c < 3; c++)
            most = fmaxf(most, m->params[(SV_P_KD + c) * np + p] + m->params[(SV_P_KS + c) * np + p]);
        if (most > 0 && isfinite(most))
            v[n++] = most;
    }
    qsort(v, n, sizeof *v, cmp_float);
    *scale = n && v[(size_t)(0.999 * (n - 1))] > 1 ? 1.0 / v[(size_t)(0.999 * (n - 1))] : 1.0;
    free(v);
    return 0;
}

/* Texture t's three linear values at pixel p (before any sRGB coding), for
 * maps times the radiance scale s. */
static void texel(int t, const sv_maps_data *m, double s, size_t p, double out[3], long *clipped)
{
    const size_t np = (size_t)m->width * m->height;
    const float *P = m->params;
    double thn = P[SV_P_THN * np + p], phn = P[SV_P_PHIN * np + p];
    sv_gltf_aniso g = sv_gltf_anisotropy(P[SV_P_AX * np + p], P[SV_P_AY * np + p], P[SV_P_PHIA * np + p]);
    for (int c = 0; c < 3; c++) {
        double ks = s * P[(SV_P_KS + c) * np + p], kd = s * P[(SV_P_KD + c) * np + p];
        switch (t) {
        case TEX_BASE:
            /* glTF's diffuse is weighted by 1 - F, F ~ F0 = ks near the
             * normal: the base colour undoes that weight */
            out[c] = clamp01(ks < 1 ? kd / (1 - ks) : 1, clipped);
            break;
        case TEX_SPEC:
            out[c] = clamp01(ks, clipped);
            break;
        case TEX_MR:
            out[c] = c == 1 ? g.roughness : 0;
            break;
        case TEX_NORMAL:
            out[c] = 0.5 * ((c == 0 ? sin(thn) * cos(phn) : c == 1 ? sin(thn) * sin(phn) : cos(thn)) + 1);
            break;
        default:
            out[c] = c == 0 ? 0.5 * (g.dir_x + 1) : c == 1 ? 0.5 * (g.dir_y + 1) : g.strength;
        }
    }
}

static int write_texture(int t, const sv_maps_data *m, double s, const char *path, long *clipped)
{
    sv_png_writer *png = sv_png_create(path, m->width, m->height, 3, 16);
    uint16_t *row = malloc(sizeof(uint16_t) * 3 * m->width);
    int rc = -1;
    if (!png || !row) {
        if (png)
            sv_error("out of memory");
        goto done;
    }
    for (int y = 0; y < m->height; y++) {
        for (int x = 0; x < m->width; x++) {
            double v[3];
            texel(t, m, s, (size_t)y * m->width + x, v, clipped);
            for (int c = 0; c < 3; c++)
                row[3 * x + c] = (uint16_t)lrint(65535.0 * (textures[t].srgb ? sv_srgb_encode(v[c]) : v[c]));
        }
        if (sv_png_write_row(png, row))
            goto done;
    }
    rc = sv_png_finish(png);
    png = NULL;
done:
    sv_png_abort(png);
    free(row);
    return rc;
}

/* The quad: positions, normals, tangents, texture coordinates, indices. */
typedef struct {
    float pos[4][3], nrm[4][3], tan[4][4], uv[4][2];
    uint16_t idx[6];
} quad;

static void make_quad(quad *q, double w, double h)
{
    static const float corner[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};  /* TL, TR, BR, BL */
    static const uint16_t idx[6] = {0, 3, 2, 0, 2, 1};   /* counter-clockwise seen from +z */
    for (int k = 0; k < 4; k++) {
        q->pos[k][0] = (float)(0.5 * w * corner[k][0]);
        q->pos[k][1] = (float)(0.5 * h * corner[k][1]);
        q->pos[k][2] = 0;
        q->nrm[k][0] = q->nrm[k][1] = 0;
        q->nrm[k][2] = 1;
        q->tan[k][0] = 1;
        q->tan[k][1] = q->tan[k][2] = 0;
        q->tan[k][3] = 1;          /* bitangent = normal x tangent = +y */
        q->uv[k][0] = corner[k][0] > 0 ? 1.0f : 0.0f;   /* uv (0, 0) is the top-left pixel */
        q->uv[k][1] = corner[k][1] > 0 ? 0.0f : 1.0f;
    }
    memcpy(q->idx, idx, sizeof idx);
}

static cJSON *add_view(cJSON *views, size_t offset, size_t len, int target)
{
    cJSON *v = cJSON_CreateObject();
    cJSON_AddNumberToObject(v, "buffer", 0);
    cJSON_AddNumberToObject(v, "byteOffset", (double)offset);
    cJSON_AddNumberToObject(v, "byteLength", (double)len);
    cJSON_AddNumberToObject(v, "target", target);
    cJSON_AddItemToArray(views, v);
    return v;
}

static cJSON *add_accessor(cJSON *acc, int view, int ctype, int count, const char *type)
{
    cJSON *a = cJSON_CreateObject();
    cJSON_AddNumberToObject(a, "bufferView", view);
    cJSON_AddNumberToObject(a, "componentType", ctype);
    cJSON_AddNumberToObject(a, "count", count);
    cJSON_AddStringToObject(a, "type", type);
    cJSON_AddItemToArray(acc, a);
    return a;
}

static cJSON *tex_ref(int index)
{
    cJSON *t = cJSON_CreateObject();
    cJSON_AddNumberToObject(t, "index", index);
    return t;
}

static cJSON *vec3(double a, double b, double c)
{
    const double v[3] = {a, b, c};
    return cJSON_CreateDoubleArray(v, 3);
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* A file name as a relative URI reference (RFC 3986): every byte but the
 * unreserved letters, digits and "-._~" percent-encoded, so that a space,
 * a '#' or a '?' (which a browser's loader would take for a fragment or a
 * query) or UTF-8 names the same file in every loader. */
static const char *uri_of(const char *name, char *out, size_t n)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t k = 0;
    for (const unsigned char *c = (const unsigned char *)name; *c && k + 4 <= n; c++) {
        if ((*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || strchr("-._~", *c)) {
            out[k++] = (char)*c;
        } else {
            out[k++] = '%';
            out[k++] = hex[*c >> 4];
            out[k++] = hex[*c & 15];
        }
    }
    out[k] = '\0';
    return out;
}

static cJSON *gltf_document(const sv_export_opts *o, const sv_maps_data *m, double scale,
                            const char *stem, const quad *q, const long clipped[TEX_COUNT])
{
    static const char *dist_names[] = {"ggx", "beckmann", "exppow"};
    char name[PATH_MAX], uri[3 * PATH_MAX];
    cJSON *doc = cJSON_CreateObject(), *asset = cJSON_AddObjectToObject(doc, "asset");
    cJSON *used = cJSON_AddArrayToObject(doc, "extensionsUsed"), *extras, *clip;
    cJSON *scenes = cJSON_AddArrayToObject(doc, "scenes"), *scene = cJSON_CreateObject();
    cJSON *nodes = cJSON_AddArrayToObject(doc, "nodes"), *node = cJSON_CreateObject();
    cJSON *meshes = cJSON_AddArrayToObject(doc, "meshes"), *mesh = cJSON_CreateObject();
    cJSON *prims, *prim = cJSON_CreateObject(), *attr;
    cJSON *mats = cJSON_AddArrayToObject(doc, "materials"), *mat = cJSON_CreateObject();
    cJSON *pbr, *ext, *e;
    cJSON *texs = cJSON_AddArrayToObject(doc, "textures"), *imgs = cJSON_AddArrayToObject(doc, "images");
    cJSON *samplers = cJSON_AddArrayToObject(doc, "samplers"), *smp = cJSON_CreateObject();
    cJSON *bufs = cJSON_AddArrayToObject(doc, "buffers"), *buf = cJSON_CreateObject();
    cJSON *views = cJSON_AddArrayToObject(doc, "bufferViews"), *acc = cJSON_AddArrayToObject(doc, "accessors");
    const char *ext_names[] = {"KHR_materials_anisotropy", "KHR_materials_specular", "KHR_materials_ior"};

    cJSON_AddStringToObject(asset, "version", "2.0");
    cJSON_AddStringToObject(asset, "generator", "svbrdf " PACKAGE_VERSION);
    extras = cJSON_AddObjectToObject(asset, "extras");
    cJSON_AddStringToObject(extras, "maps", o->maps_dir);
    cJSON_AddStringToObject(extras, "distribution", dist_names[m->distribution]);
    cJSON_AddStringToObject(extras, "mapping", "docs/export.md");
    cJSON_AddNumberToObject(extras, "radiance_scale", scale);
    cJSON_AddStringToObject(extras, "radiance_scale_meaning",
                            "the material holds the maps' kd and ks times this; a light of irradiance "
                            "1 / radiance_scale renders what the maps render under irradiance 1");
    clip = cJSON_AddObjectToObject(extras, "clipped_values");
    cJSON_AddNumberToObject(clip, "base_color", (double)clipped[TEX_BASE]);
    cJSON_AddNumberToObject(clip, "specular_color", (double)clipped[TEX_SPEC]);
    for (int i = 0; i < 3; i++)
        cJSON_AddItemToArray(used, cJSON_CreateString(ext_names[i]));

    cJSON_AddNumberToObject(doc, "scene", 0);
    cJSON_AddItemToObject(scene, "nodes", cJSON_CreateIntArray((const int[]){0}, 1));
    cJSON_AddItemToArray(scenes, scene);
    cJSON_AddStringToObject(node, "name", "svbrdf material sample");
    cJSON_AddNumberToObject(node, "mesh", 0);
    cJSON_AddItemToArray(nodes, node);

    prims = cJSON_AddArrayToObject(mesh, "primitives");
    attr = cJSON_AddObjectToObject(prim, "attributes");
    cJSON_AddNumberToObject(attr, "POSITION", 0);
    cJSON_AddNumberToObject(attr, "NORMAL", 1);
    cJSON_AddNumberToObject(attr, "TANGENT", 2);
    cJSON_AddNumberToObject(attr, "TEXCOORD_0", 3);
    cJSON_AddNumberToObject(prim, "indices", 4);
    cJSON_AddNumberToObject(prim, "material", 0);
    cJSON_AddItemToArray(prims, prim);
    cJSON_AddItemToArray(meshes, mesh);

    cJSON_AddStringToObject(mat, "name", "svbrdf");
    pbr = cJSON_AddObjectToObject(mat, "pbrMetallicRoughness");
    cJSON_AddItemToObject(pbr, "baseColorTexture", tex_ref(TEX_BASE));
    cJSON_AddNumberToObject(pbr, "metallicFactor", 0);
    cJSON_AddNumberToObject(pbr, "roughnessFactor", 1);
    cJSON_AddItemToObject(pbr, "metallicRoughnessTexture", tex_ref(TEX_MR));
    cJSON_AddItemToObject(mat, "normalTexture", tex_ref(TEX_NORMAL));
    ext = cJSON_AddObjectToObject(mat, "extensions");
    e = cJSON_AddObjectToObject(ext, "KHR_materials_anisotropy");
    cJSON_AddNumberToObject(e, "anisotropyStrength", 1);
    cJSON_AddNumberToObject(e, "anisotropyRotation", 0);
    cJSON_AddItemToObject(e, "anisotropyTexture", tex_ref(TEX_ANISO));
    e = cJSON_AddObjectToObject(ext, "KHR_materials_specular");
    cJSON_AddNumberToObject(e, "specularFactor", 1);
    cJSON_AddItemToObject(e, "specularColorFactor", vec3(1, 1, 1));
    cJSON_AddItemToObject(e, "specularColorTexture", tex_ref(TEX_SPEC));
    /* ior 0 makes ((ior - 1) / (ior + 1))^2 = 1, so F0 is the specular colour itself */
    e = cJSON_AddObjectToObject(ext, "KHR_materials_ior");
    cJSON_AddNumberToObject(e, "ior", 0);
    cJSON_AddItemToArray(mats, mat);

    cJSON_AddNumberToObject(smp, "magFilter", 9729);   /* LINEAR */
    cJSON_AddNumberToObject(smp, "minFilter", 9729);
    cJSON_AddNumberToObject(smp, "wrapS", 33071);      /* CLAMP_TO_EDGE */
    cJSON_AddNumberToObject(smp, "wrapT", 33071);
    cJSON_AddItemToArray(samplers, smp);
    for (int t = 0; t < TEX_COUNT; t++) {
        cJSON *tex = cJSON_CreateObject(), *img = cJSON_CreateObject();
        cJSON_AddNumberToObject(tex, "sampler", 0);
        cJSON_AddNumberToObject(tex, "source", t);
        cJSON_AddItemToArray(texs, tex);
        snprintf(name, sizeof name, "%s%s", base_name(stem), textures[t].suffix);
        cJSON_AddStringToObject(img, "uri", uri_of(name, uri, sizeof uri));
        cJSON_AddStringToObject(img, "mimeType", "image/png");
        cJSON_AddStringToObject(img, "name", textures[t].name);
        cJSON_AddItemToArray(imgs, img);
    }

    snprintf(name, sizeof name, "%s.bin", base_name(stem));
    cJSON_AddStringToObject(buf, "uri", uri_of(name, uri, sizeof uri));
    cJSON_AddNumberToObject(buf, "byteLength", (double)sizeof *q);
    cJSON_AddItemToArray(bufs, buf);
    add_view(views, offsetof(quad, pos), sizeof q->pos, 34962);   /* ARRAY_BUFFER */
    add_view(views, offsetof(quad, nrm), sizeof q->nrm, 34962);
    add_view(views, offsetof(quad, tan), sizeof q->tan, 34962);
    add_view(views, offsetof(quad, uv), sizeof q->uv, 34962);
    add_view(views, offsetof(quad, idx), sizeof q->idx, 34963);   /* ELEMENT_ARRAY_BUFFER */
    e = add_accessor(acc, 0, 5126, 4, "VEC3");                    /* FLOAT */
    cJSON_AddItemToObject(e, "min", vec3(q->pos[0][0], q->pos[2][1], 0));
    cJSON_AddItemToObject(e, "max", vec3(q->pos[2][0], q->pos[0][1], 0));
    add_accessor(acc, 1, 5126, 4, "VEC3");
    add_accessor(acc, 2, 5126, 4, "VEC4");
    add_accessor(acc, 3, 5126, 4, "VEC2");
    add_accessor(acc, 4, 5123, 6, "SCALAR");                      /* UNSIGNED_SHORT */
    return doc;
}

int sv_run_export(const sv_export_opts *o)
{
    sv_maps_data m;
    char stem[PATH_MAX], path[PATH_MAX + 64];
    long clipped[TEX_COUNT] = {0};
    int written = 0, rc = -1;
    double scale = 1;
    size_t len = strlen(o->gltf);
    char *text = NULL;
    cJSON *doc = NULL;
    quad q;
    if (len < 6 || strcmp(o->gltf + len - 5, ".gltf") || len - 5 >= sizeof stem)
        return sv_error("--gltf '%s': the file name must end in .gltf", o->gltf);
    if (!(o->size > 0))
        return sv_error("--size must be above 0 (metres)");
    memcpy(stem, o->gltf, len - 5);
    stem[len - 5] = '\0';
    if (sv_maps_load(o->maps_dir, &m))
        return -1;
    if (o->scale > 0)
        scale = o->scale;
    else if (radiance_scale(&m, &scale))
        goto done;
    for (; written < TEX_COUNT; written++) {
        snprintf(path, sizeof path, "%s%s", stem, textures[written].suffix);
        if (write_texture(written, &m, scale, path, &clipped[written]))
            goto done;
    }
    {
        int longer = m.width > m.height ? m.width : m.height;
        make_quad(&q, o->size * m.width / longer, o->size * m.height / longer);
    }
    snprintf(path, sizeof path, "%s.bin", stem);
    if (sv_write_bytes_atomic(path, &q, sizeof q))
        goto done;
    written++;
    doc = gltf_document(o, &m, scale, stem, &q, clipped);
    if (!doc || !(text = cJSON_Print(doc))) {
        sv_error("out of memory for the glTF document");
        goto done;
    }
    if (sv_write_file_atomic(o->gltf, text))
        goto done;
    sv_info("export: %s (%dx%d maps, a quad of %.3g m), radiance scale %.6g: %ld base-colour and "
            "%ld specular values clipped to [0, 1]\n", o->gltf, m.width, m.height, o->size, scale,
            clipped[TEX_BASE], clipped[TEX_SPEC]);
    rc = 0;
done:
    /* a failed export leaves nothing behind: the textures written so far go too */
    for (int t = 0; rc && t < written; t++) {
        if (t < TEX_COUNT)
            snprintf(path, sizeof path, "%s%s", stem, textures[t].suffix);
        else
            snprintf(path, sizeof path, "%s.bin", stem);
        unlink(path);
    }
    free(text);
    cJSON_Delete(doc);
    sv_maps_data_free(&m);
    return rc;
}
