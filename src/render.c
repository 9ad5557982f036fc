/* render.c: `svbrdf render`: maps rendered on the OpenCL device with the
 * fit's own model code (kernels/render.cl, kernels/synth.cl). */
#include "render.h"
#include "synthkernel.h"
#include "warpload.h"
#include "capture.h"
#include "clrt.h"
#include "exrio.h"
#include "fsutil.h"
#include "geometry.h"
#include "mapsread.h"
#include "msg.h"
#include "pipeline.h"
#include "pngio.h"
#include "srgb.h"
#include "../kernels/model.h"
#include "../kernels/params.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

/* The parameter planes of rows y0 .. y0 + rows - 1, packed as a band. */
static void band_params(const sv_maps_data *m, int y0, int rows, float *out)
{
    const size_t np = (size_t)m->width * m->height, nb = (size_t)rows * m->width;
    for (int j = 0; j < SV_P_COUNT; j++)
        memcpy(out + j * nb, m->params + j * np + (size_t)y0 * m->width, sizeof(float) * nb);
}

/* One light, one view: a 16-bit PNG, written row by row. */
static int render_light(const sv_render_opts *o, const sv_maps_data *m, sv_cl *cl)
{
    char opts[128];
    cl_program prog = NULL;
    cl_kernel k = NULL;
    cl_mem d_params = NULL, d_out = NULL;
    sv_png_writer *png = NULL;
    const size_t np = (size_t)m->width * m->height;
    float *out = NULL;
    uint16_t *row = NULL;
    int rc = -1, nch = m->channels;
    sv_vec3 l = sv_dir((float)(o->light[0] * DEG), (float)(o->light[1] * DEG));
    sv_vec3 v = sv_dir((float)(o->view[0] * DEG), (float)(o->view[1] * DEG));
    cl_float4 L = {{l.x, l.y, l.z, 0}}, V = {{v.x, v.y, v.z, 0}};
    int npix = (int)np;
    if (!(prog = sv_cl_program(cl, "render.cl", sv_kernel_options(opts, sizeof opts, nch, m->distribution))) ||
        !(k = sv_cl_kernel(prog, "sv_render")) ||
        !(d_params = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * SV_P_COUNT * np, "parameters")) ||
        !(d_out = sv_cl_buffer(cl, CL_MEM_WRITE_ONLY, sizeof(float) * nch * np, "image")) ||
        sv_cl_write(cl, d_params, sizeof(float) * SV_P_COUNT * np, m->params, "parameters") ||
        sv_cl_arg(k, 0, sizeof d_params, &d_params, "sv_render") ||
        sv_cl_arg(k, 1, sizeof npix, &npix, "sv_render") || sv_cl_arg(k, 2, sizeof L, &L, "sv_render") ||
        sv_cl_arg(k, 3, sizeof V, &V, "sv_render") || sv_cl_arg(k, 4, sizeof d_out, &d_out, "sv_render") ||
        sv_cl_run(cl, k, np, "sv_render"))
        goto done;
    if (!(out = malloc(sizeof(float) * nch * np)) || !(row = malloc(sizeof(uint16_t) * nch * m->width))) {
        sv_error("out of memory");
        goto done;
    }
    if (sv_cl_read(cl, d_out, sizeof(float) * nch * np, out, "image") ||
        !(png = sv_png_create(o->out, m->width, m->height, nch, 16)))
        goto done;
    for (int y = 0; y < m->height; y++) {
        for (int x = 0; x < m->width; x++)
            for (int c = 0; c < nch; c++) {
                double val = out[c * np + (size_t)y * m->width + x] * o->scale * m->irradiance[c];
                val = val < 0 ? 0 : val > 1 ? 1 : val;
                row[x * nch + c] = (uint16_t)lrint(65535.0 * (o->srgb ? sv_srgb_encode(val) : val));
            }
        if (sv_png_write_row(png, row))
            goto done;
    }
    rc = sv_png_finish(png);
    png = NULL;
    if (rc == 0)
        printf("rendered %s (light theta %g phi %g, view theta %g phi %g)\n", o->out, o->light[0],
               o->light[1], o->view[0], o->view[1]);
done:
    sv_png_abort(png);
    free(out);
    free(row);
    SV_CL_RELEASE_MEM(d_params);
    SV_CL_RELEASE_MEM(d_out);
    SV_CL_RELEASE_KERNEL(k);
    SV_CL_RELEASE_PROGRAM(prog);
    return rc;
}

/* Every light of a capture, view along +z, against its photographs: per
 * image the PSNR (full scale 1) and the RMS error relative to the photo's
 * mean; per pixel the relative RMS error over every image (render_error.exr). */
static int render_capture(const sv_render_opts *o, const sv_maps_data *m, sv_cl *cl)
{
    sv_fit_config cfg;
    sv_capture *cap = NULL;
    sv_geometry geo = {0};
    char opts[128], path[PATH_MAX];
    cl_program prog = NULL;
    cl_kernel k = NULL;
    cl_mem d_params = NULL, d_lights = NULL, d_out = NULL;
    sv_exr_writer *err = NULL;
    float *params = NULL, *values = NULL, *samples = NULL, *erow = NULL;
    uint8_t *mask = NULL;
    double *sse = NULL, *sum = NULL;
    long *count = NULL;
    char *text = NULL;
    int rc = -1, nch, K, w, h;
    const int band = 32;
    if (sv_fit_config_load_sets(o->capture, o->sets, o->nsets, &cfg))
        return -1;
    if (!(cap = sv_capture_open(&cfg)) || sv_capture_warps_from(cap, &cfg, o->maps_dir, band) ||
        sv_geometry_build(cfg.rings, cfg.nrings, &geo))
        goto done;
    w = cap->roi.width;
    h = cap->roi.height;
    nch = cap->channels;
    K = geo.nimages;
    if (w != m->width || h != m->height || nch != m->channels) {
        sv_error("the maps are %dx%d with %d channel(s), the capture's region %dx%d with %d", m->width,
                 m->height, m->channels, w, h, nch);
        goto done;
    }
    const size_t nb = (size_t)band * w;
    params = malloc(sizeof(float) * SV_P_COUNT * nb);
    values = malloc(sizeof(float) * K * nch * nb);
    samples = malloc(sizeof(float) * K * nch * nb);
    mask = malloc((size_t)K * nb);
    erow = malloc(sizeof(float) * w);
    sse = calloc((size_t)K, sizeof *sse);
    sum = calloc((size_t)K, sizeof *sum);
    count = calloc((size_t)K, sizeof *count);
    if (!params || !values || !samples || !mask || !erow || !sse || !sum || !count) {
        sv_error("out of memory");
        goto done;
    }
    if (sv_make_output_dir(o->out) ||
        !(prog = sv_cl_program(cl, "synth.cl", sv_kernel_options(opts, sizeof opts, nch, m->distribution))) ||
        !(k = sv_cl_kernel(prog, "sv_synth")) ||
        !(d_params = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * SV_P_COUNT * nb, "parameters")) ||
        !(d_lights = sv_cl_buffer(cl, CL_MEM_READ_ONLY, sizeof(float) * 4 * K, "lights")) ||
        !(d_out = sv_cl_buffer(cl, CL_MEM_WRITE_ONLY, sizeof(float) * K * nch * nb, "images")) ||
        sv_cl_write(cl, d_lights, sizeof(float) * 4 * K, geo.lights, "lights") ||
        !(err = sv_exr_create(sv_join(path, sizeof path, o->out, "render_error.exr"), w, h, 1,
                              (const char *const[]){"Y"}, 0)))
        goto done;
    for (int y0 = 0; y0 < h; y0 += band) {
        int rows = h - y0 < band ? h - y0 : band, npix = rows * w;
        /* where the band lies in the images, for near lights (synth.cl) */
        const sv_synth_args a = {
            d_params, d_lights, d_out, K, npix, 0, 0, 0.0f, 0.0f,   /* no noise */
            {{cap->roi.x, cap->roi.y + y0, w, 0}},
            {{(float)cap->near_d, (float)cap->near_c[0], (float)cap->near_c[1], 0}},
            {{(float)(cfg.camera_distance * cap->width), 0.5f * (float)cap->width,
              0.5f * (float)cap->height, 0}},   /* a near camera, over the images' centre */
            SV_SYNTH_LW_IDENTITY};
        band_params(m, y0, rows, params);
        if (sv_capture_read_band(cap, rows, samples, mask) ||
            sv_cl_write(cl, d_params, sizeof(float) * SV_P_COUNT * npix, params, "parameters") ||
            sv_synth_run(cl, k, &a) ||
            sv_cl_read(cl, d_out, sizeof(float) * K * nch * npix, values, "images"))
            goto done;
        for (int y = 0; y < rows; y++) {
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                double e2 = 0, s = 0;
                int n = 0;
                for (int i = 0; i < K; i++)
                    for (int c = 0; c < nch; c++) {
                        if ((mask[(size_t)i * npix + p] >> c) & 1)
                            continue;
                        double f = values[((size_t)i * nch + c) * npix + p] * m->irradiance[c];
                        double t = samples[((size_t)i * nch + c) * npix + p];
                        sse[i] += (f - t) * (f - t);
                        sum[i] += fabs(t);
                        count[i]++;
                        e2 += (f - t) * (f - t);
                        s += fabs(t);
                        n++;
                    }
                erow[x] = n && s > 0 ? (float)(sqrt(e2 / n) / (s / n)) : 0.0f;
            }
            if (sv_exr_write_row(err, erow))
                goto done;
        }
    }
    if (sv_exr_finish(err))
        goto done;
    err = NULL;
    {
        cJSON *root = cJSON_CreateObject(), *arr = cJSON_AddArrayToObject(root, "images");
        double worst = INFINITY, all_sse = 0;
        long all_n = 0;
        cJSON_AddStringToObject(root, "maps", o->maps_dir);
        cJSON_AddStringToObject(root, "capture", o->capture);
        cJSON_AddStringToObject(root, "psnr", "10 log10(1 / MSE), values in full-scale units, masked samples left out");
        for (int i = 0; i < K; i++) {
            double mse = count[i] ? sse[i] / count[i] : 0, psnr = mse > 0 ? 10 * log10(1 / mse) : 999;
            double relrms = count[i] && sum[i] > 0 ? sqrt(mse) / (sum[i] / count[i]) : 0;
            cJSON *e = cJSON_CreateObject();
            if (!cfg.inputs[i]) {   /* a missing shot: nothing to compare */
                cJSON_AddNullToObject(e, "file");
                cJSON_AddItemToArray(arr, e);
                continue;
            }
            cJSON_AddStringToObject(e, "file", cfg.inputs[i]);
            cJSON_AddNumberToObject(e, "psnr_db", psnr);
            cJSON_AddNumberToObject(e, "relative_rms", relrms);
            cJSON_AddItemToArray(arr, e);
            sv_info("render: inputs[%d]: PSNR %.2f dB, relative RMS %.3g\n", i, psnr, relrms);
            worst = fmin(worst, psnr);
            all_sse += sse[i];
            all_n += count[i];
        }
        double all = all_n && all_sse > 0 ? 10 * log10(all_n / all_sse) : 999;
        cJSON_AddNumberToObject(root, "psnr_db", all);
        cJSON_AddNumberToObject(root, "worst_psnr_db", worst);
        text = cJSON_Print(root);
        cJSON_Delete(root);
        if (!text || sv_write_file_atomic(sv_join(path, sizeof path, o->out, "render_report.json"), text))
            goto done;
        printf("render: %d images: PSNR %.2f dB overall, worst %.2f dB; report %s, error map %s/render_error.exr\n",
               K, all, worst, path, o->out);
    }
    rc = 0;
done:
    sv_exr_abort(err);
    free(text);
    free(params);
    free(values);
    free(samples);
    free(mask);
    free(erow);
    free(sse);
    free(sum);
    free(count);
    SV_CL_RELEASE_MEM(d_params);
    SV_CL_RELEASE_MEM(d_lights);
    SV_CL_RELEASE_MEM(d_out);
    SV_CL_RELEASE_KERNEL(k);
    SV_CL_RELEASE_PROGRAM(prog);
    sv_capture_close(cap);
    sv_geometry_free(&geo);
    sv_fit_config_free(&cfg);
    return rc;
}

int sv_run_render(const sv_render_opts *o)
{
    sv_maps_data m;
    sv_cl *cl = NULL;
    int rc = -1;
    if (sv_maps_load(o->maps_dir, &m))
        return -1;
    if ((cl = sv_cl_open(&o->device)))
        rc = o->capture ? render_capture(o, &m, cl) : render_light(o, &m, cl);
    sv_cl_close(cl);
    sv_maps_data_free(&m);
    return rc;
}
