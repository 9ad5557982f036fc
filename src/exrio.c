/* exrio.c: OpenEXR scanline writing (streamed) and reading (whole). */
#include "exrio.h"
#include "fsutil.h"
#include "imgsize.h"
#include "msg.h"

#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct sv_exr_writer {
    exr_context_t ctx;
    char *path, *partial;
    int width, height, nch, row, is_uint;
    char names[8][32];
};

static int exr_fail(const char *path, const char *what, exr_result_t rc)
{
    return sv_error("'%s': %s: %s", path, what, exr_get_default_error_message(rc));
}

sv_exr_writer *sv_exr_create(const char *path, int width, int height, int nch,
                             const char *const *names, int is_uint)
{
    sv_exr_writer *w = calloc(1, sizeof *w);
    exr_result_t rc;
    if (!w || nch < 1 || nch > 8) {
        free(w);
        sv_error("'%s': cannot create an EXR writer with %d channels", path, nch);
        return NULL;
    }
    w->width = width;
    w->height = height;
    w->nch = nch;
    w->is_uint = is_uint;
    if (!(w->path = strdup(path))) {
        sv_error("out of memory for '%s'", path);
        goto fail;
    }
    if (!(w->partial = sv_partial_path(path)))
        goto fail; /* it said why */
    for (int c = 0; c < nch; c++)
        snprintf(w->names[c], sizeof w->names[c], "%s", names[c]);
    rc = exr_start_write(&w->ctx, w->partial, EXR_WRITE_FILE_DIRECTLY, NULL);
    if (rc != EXR_ERR_SUCCESS) {
        exr_fail(w->partial, "cannot create", rc);
        w->ctx = NULL;
        goto fail;
    }
    {
        int part;
        rc = exr_add_part(w->ctx, "maps", EXR_STORAGE_SCANLINE, &part);
        if (rc == EXR_ERR_SUCCESS)
            rc = exr_initialize_required_attr_simple(w->ctx, 0, width, height,
                                                     EXR_COMPRESSION_NONE);
        for (int c = 0; c < nch && rc == EXR_ERR_SUCCESS; c++)
            rc = exr_add_channel(w->ctx, 0, names[c], is_uint ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT,
                                 EXR_PERCEPTUALLY_LINEAR, 1, 1);
        if (rc == EXR_ERR_SUCCESS)
            rc = exr_write_header(w->ctx);
        if (rc != EXR_ERR_SUCCESS) {
            exr_fail(w->partial, "cannot write the header", rc);
            goto fail;
        }
    }
    return w;
fail:
    sv_exr_abort(w);
    return NULL;
}

int sv_exr_write_row(sv_exr_writer *w, const void *row)
{
    exr_chunk_info_t cinfo;
    exr_encode_pipeline_t enc;
    exr_result_t rc;
    if (w->row >= w->height)
        return sv_error("'%s': write past the last row", w->path);
    rc = exr_write_scanline_chunk_info(w->ctx, 0, w->row, &cinfo);
    if (rc != EXR_ERR_SUCCESS)
        return exr_fail(w->partial, "chunk info", rc);
    memset(&enc, 0, sizeof enc);
    rc = exr_encoding_initialize(w->ctx, 0, &cinfo, &enc);
    if (rc != EXR_ERR_SUCCESS)
        return exr_fail(w->partial, "encoding", rc);
    for (int i = 0; i < enc.channel_count; i++) {
        exr_coding_channel_info_t *ch = &enc.channels[i];
        int c = 0;
        while (c < w->nch && strcmp(ch->channel_name, w->names[c]) != 0)
            c++;
        ch->user_pixel_stride = 4 * w->nch;
        ch->user_line_stride = 4 * w->nch * w->width;
        ch->user_bytes_per_element = 4;
        ch->user_data_type = w->is_uint ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
        ch->encode_from_ptr = (const uint8_t *)row + 4 * c;
    }
    rc = exr_encoding_choose_default_routines(w->ctx, 0, &enc);
    if (rc == EXR_ERR_SUCCESS)
        rc = exr_encoding_run(w->ctx, 0, &enc);
    exr_encoding_destroy(w->ctx, &enc);
    if (rc != EXR_ERR_SUCCESS)
        return exr_fail(w->partial, "cannot write a row", rc);
    w->row++;
    return 0;
}

int sv_exr_finish(sv_exr_writer *w)
{
    exr_result_t rc;
    int out = 0;
    if (w->row != w->height) {
        sv_error("'%s': %d of %d rows written", w->path, w->row, w->height);
        sv_exr_abort(w);
        return -1;
    }
    rc = exr_finish(&w->ctx);
    w->ctx = NULL;
    if (rc != EXR_ERR_SUCCESS) {
        exr_fail(w->partial, "cannot complete", rc);
        sv_exr_abort(w);
        return -1;
    }
    out = sv_commit_partial(w->partial, w->path);
    free(w->path);
    free(w->partial);
    free(w);
    return out;
}

void sv_exr_abort(sv_exr_writer *w)
{
    if (!w)
        return;
    if (w->ctx)
        exr_finish(&w->ctx);
    if (w->partial)
        unlink(w->partial);
    free(w->path);
    free(w->partial);
    free(w);
}

int sv_exr_read(const char *path, sv_exr_image *img)
{
    exr_context_t ctx = NULL;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chl;
    int32_t lines;
    exr_result_t rc;
    int is_uint[8] = {0};
    memset(img, 0, sizeof *img);
    rc = exr_start_read(&ctx, path, NULL);
    if (rc != EXR_ERR_SUCCESS)
        return exr_fail(path, "cannot open", rc);
    if ((rc = exr_get_data_window(ctx, 0, &dw)) != EXR_ERR_SUCCESS ||
        (rc = exr_get_channels(ctx, 0, &chl)) != EXR_ERR_SUCCESS ||
        (rc = exr_get_scanlines_per_chunk(ctx, 0, &lines)) != EXR_ERR_SUCCESS) {
        exr_fail(path, "cannot read the header", rc);
        goto fail;
    }
    {
        /* in 64 bits: a hostile header's window must not overflow, and a
         * whole-image reader refuses what it could not hold (the limit the
         * PNG reader has) */
        int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
        exr_storage_t st;
        if (w <= 0 || h <= 0 || w > SV_IMAGE_MAX_SIDE || h > SV_IMAGE_MAX_SIDE) {
            sv_error("'%s': a data window of %lld x %lld pixels is not supported (at most %d a side)",
                     path, (long long)w, (long long)h, SV_IMAGE_MAX_SIDE);
            goto fail;
        }
        if (exr_get_storage(ctx, 0, &st) != EXR_ERR_SUCCESS || st != EXR_STORAGE_SCANLINE) {
            sv_error("'%s': only scanline OpenEXR images are read (not tiled or deep ones)", path);
            goto fail;
        }
        img->width = (int)w;
        img->height = (int)h;
        /* a decompression bomb: no OpenEXR compression packs half-float
         * samples tighter than deflate's ~1032:1, so a header that claims
         * more is refused before anything is allocated */
        struct stat sb;
        if (stat(path, &sb) == 0 &&
            (double)w * (double)h * chl->num_channels * 2.0 > 1100.0 * (double)sb.st_size + 65536.0) {
            sv_error("'%s': the header claims %lld x %lld pixels, more than a %lld-byte file can hold",
                     path, (long long)w, (long long)h, (long long)sb.st_size);
            goto fail;
        }
    }
    img->nch = chl->num_channels;
    if (img->nch > 8 || img->nch < 1) {
        sv_error("'%s': unsupported layout (%d channels)", path, img->nch);
        goto fail;
    }
    for (int c = 0; c < img->nch; c++) {
        if (chl->entries[c].x_sampling != 1 || chl->entries[c].y_sampling != 1) {
            sv_error("'%s': channel '%s' is subsampled, which is not supported", path,
                     chl->entries[c].name.str);
            goto fail;
        }
        snprintf(img->names[c], sizeof img->names[c], "%s", chl->entries[c].name.str);
        is_uint[c] = chl->entries[c].pixel_type == EXR_PIXEL_UINT;
    }
    /* zeroed: a channel the chunks leave unwritten reads 0, never stale memory */
    img->data = calloc((size_t)img->width * (size_t)img->height * (size_t)img->nch, sizeof(float));
    if (!img->data) {
        sv_error("out of memory for '%s'", path);
        goto fail;
    }
    for (int y = dw.min.y; y <= dw.max.y; y += lines) {
        exr_chunk_info_t cinfo;
        exr_decode_pipeline_t dec;
        memset(&dec, 0, sizeof dec);
        rc = exr_read_scanline_chunk_info(ctx, 0, y, &cinfo);
        if (rc == EXR_ERR_SUCCESS)
            rc = exr_decoding_initialize(ctx, 0, &cinfo, &dec);
        if (rc != EXR_ERR_SUCCESS) {
            exr_fail(path, "cannot read a chunk", rc);
            goto fail;
        }
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            size_t row0 = (size_t)(cinfo.start_y - dw.min.y);
            ch->user_pixel_stride = 4 * img->nch;
            ch->user_line_stride = 4 * img->nch * img->width;
            ch->user_bytes_per_element = 4;
            ch->user_data_type = is_uint[c] ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
            ch->decode_to_ptr = (uint8_t *)(img->data + row0 * (size_t)img->width * img->nch + c);
        }
        rc = exr_decoding_choose_default_routines(ctx, 0, &dec);
        if (rc == EXR_ERR_SUCCESS)
            rc = exr_decoding_run(ctx, 0, &dec);
        exr_decoding_destroy(ctx, &dec);
        if (rc != EXR_ERR_SUCCESS) {
            exr_fail(path, "cannot decode a chunk", rc);
            goto fail;
        }
    }
    /* unsigned channels come back as floats too */
    for (int c = 0; c < img->nch; c++)
        if (is_uint[c])
            for (size_t i = (size_t)c; i < (size_t)img->width * img->height * img->nch; i += img->nch) {
                uint32_t u;
                memcpy(&u, &img->data[i], sizeof u);
                img->data[i] = (float)u;
            }
    exr_finish(&ctx);
    return 0;
fail:
    exr_finish(&ctx);
    sv_exr_image_free(img);
    return -1;
}

int sv_exr_channel(const sv_exr_image *img, const char *name)
{
    for (int c = 0; c < img->nch; c++)
        if (!strcmp(img->names[c], name))
            return c;
    return -1;
}

int sv_exr_component(const sv_exr_image *img, int c)
{
    static const char *const rgb[3] = {"R", "G", "B"};
    int i;
    if (img->nch == 1)
        return 0;
    i = sv_exr_channel(img, rgb[c]);
    return i < 0 ? c : i;
}

void sv_exr_image_free(sv_exr_image *img)
{
    free(img->data);
    memset(img, 0, sizeof *img);
}
