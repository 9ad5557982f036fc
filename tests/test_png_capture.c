/* test_png_capture: PNG rows round-trip exactly (8/16 bit, gray/RGB), and a
 * capture band comes out linearised (linear and sRGB transfer, black level),
 * masked where saturated or below black, cropped to the region of interest,
 * in the sample layout of kernels/capture.h. */
#include "testutil.h"
#include "../src/capture.h"
#include "../src/msg.h"
#include "../src/pngio.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int fails;
#define CHECK(cond, ...) do { if (!(cond)) { printf("FAIL: " __VA_ARGS__); printf("\n"); fails++; } } while (0)

static uint16_t code_at(int k, int x, int y, int c, int bits)
{
    /* hashed, so that every image spans the codes (none is a dark frame) */
    unsigned v = ((unsigned)(k * 7919 + x * 131 + y * 977 + c * 31 + 1) * 2654435761u >> 8) % (1u << bits);
    return (uint16_t)v;
}

static void write_png(const char *path, int k, int w, int h, int ch, int bits)
{
    sv_png_writer *wr;
    unlink(path);
    wr = sv_png_create(path, w, h, ch, bits);
    uint16_t row[64];
    CHECK(wr != NULL, "create %s: %s", path, sv_error_message());
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++)
                row[x * ch + c] = code_at(k, x, y, c, bits);
        CHECK(sv_png_write_row(wr, row) == 0, "write row");
    }
    CHECK(access(path, F_OK) != 0, "%s exists under its final name before it is finished", path);
    CHECK(sv_png_finish(wr) == 0, "finish %s", path);
}

static void roundtrip(int ch, int bits)
{
    char path[64];
    int w, h, c, b;
    uint16_t row[64];
    snprintf(path, sizeof path, "rt_%d_%d.png", ch, bits);
    write_png(path, 1, 9, 5, ch, bits);
    sv_png_reader *r = sv_png_open(path);
    CHECK(r != NULL, "open %s", path);
    if (!r)
        return;
    sv_png_dims(r, &w, &h, &c, &b);
    CHECK(w == 9 && h == 5 && c == ch && b == bits, "dims of %s", path);
    for (int y = 0; y < h; y++) {
        CHECK(sv_png_read_row(r, row) == 0, "read row");
        for (int x = 0; x < w; x++)
            for (int cc = 0; cc < ch; cc++)
                CHECK(row[x * ch + cc] == code_at(1, x, y, cc, bits), "%s (%d,%d,%d)", path, x, y, cc);
    }
    CHECK(sv_png_read_row(r, row) != 0, "reading past the end must fail");
    sv_png_close(r);
    printf("ok: %d-channel %d-bit PNG round-trips\n", ch, bits);
}

static void capture_band(int transfer, int black, int sat)
{
    sv_fit_config cfg;
    char *names[8];
    const int W = 11, H = 7, K = 8;
    memset(&cfg, 0, sizeof cfg);
    for (int k = 0; k < K; k++) {
        names[k] = malloc(32);
        snprintf(names[k], 32, "cap_%d.png", k);
        write_png(names[k], k, W, H, 3, 16);
    }
    cfg.ninputs = K;
    cfg.inputs = names;
    cfg.transfer = transfer;
    cfg.black_level = black;
    cfg.saturation_level = sat;
    cfg.roi.x = 2;
    cfg.roi.y = 3;
    cfg.roi.width = 6;
    cfg.roi.height = 4;
    sv_capture *cap = sv_capture_open(&cfg);
    CHECK(cap != NULL, "capture open: %s", sv_error_message());
    if (!cap)
        return;
    float s[8 * 3 * 6 * 2];
    uint8_t m[8 * 6 * 2];
    int masked = 0;
    for (int band = 0; band < 2; band++) {
        const int npix = 2 * 6;
        CHECK(sv_capture_read_band(cap, 2, s, m) == 0, "read band: %s", sv_error_message());
        for (int k = 0; k < K; k++)
            for (int p = 0; p < npix; p++) {
                int x = 2 + p % 6, y = 3 + band * 2 + p / 6;
                for (int c = 0; c < 3; c++) {
                    int code = code_at(k, x, y, c, 16);
                    int sat_c = sat < 0 ? 65535 : sat;
                    int bad = code >= sat_c || code < black;
                    double want = transfer == SV_TRANSFER_SRGB
                                      ? (code / 65535.0 <= 0.04045 ? code / 65535.0 / 12.92 : pow((code / 65535.0 + 0.055) / 1.055, 2.4)) -
                                            (black / 65535.0 <= 0.04045 ? black / 65535.0 / 12.92 : pow((black / 65535.0 + 0.055) / 1.055, 2.4))
                                      : (code - black) / 65535.0;
                    CHECK(((m[k * npix + p] >> c) & 1) == bad, "mask of image %d (%d,%d) ch %d code %d", k, x, y, c, code);
                    CHECK(fabs(s[(k * 3 + c) * npix + p] - want) < 1e-6, "value of image %d (%d,%d) ch %d: %g, want %g", k, x, y, c, s[(k * 3 + c) * npix + p], want);
                    masked += bad;
                }
            }
    }
    CHECK(sv_capture_read_band(cap, 1, s, m) != 0, "reading past the region of interest must fail");
    printf("ok: capture band, transfer %s, black %d, saturation %d: %d samples masked\n",
           transfer ? "srgb" : "linear", black, sat, masked);
    CHECK(black == 0 && sat < 0 ? 1 : masked > 0, "expected some masked samples");
    sv_capture_close(cap);
    for (int k = 0; k < K; k++)
        free(names[k]);
}

int main(void)
{
    test_workdir("test_png_capture");
    roundtrip(1, 8);
    roundtrip(3, 8);
    roundtrip(1, 16);
    roundtrip(3, 16);
    capture_band(SV_TRANSFER_LINEAR, 0, -1);
    capture_band(SV_TRANSFER_LINEAR, 20000, 50000);
    capture_band(SV_TRANSFER_SRGB, 1000, 60000);
    return fails ? 1 : 0;
}
