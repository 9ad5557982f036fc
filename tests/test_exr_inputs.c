/* test_exr_inputs: float OpenEXR capture images (what `svbrdf synth` writes
 * with bit_depth 32) are read as linear values, channels R, G, B in that
 * order whatever order the file stores them in, with the exposure applied;
 * a NaN or an infinity stops the read with a message naming the file and
 * the pixel; black_level or sRGB on float inputs, and an EXR with other
 * channels, are refused; an A channel is read as opacity (R, G, B, A and
 * Y, A): a pixel where it is below 1 is masked, the others read as
 * without it. A float mask image (a compositor's matte) marks background
 * where its first channel is 0 or below, or its A below 1; a NaN in it
 * stops the read. */
#include "testutil.h"
#include "../src/capture.h"
#include "../src/exrio.h"
#include "../src/msg.h"
#include "../kernels/flags.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int fails;
#define CHECK(cond, ...) do { if (!(cond)) { printf("FAIL: " __VA_ARGS__); printf("\n"); fails++; } } while (0)

enum { W = 5, H = 4 };

static float value_at(int k, int x, int y, int c) { return 0.001f * (k * 1000 + y * 100 + x * 10 + c); }

/* names in the order R, G, B (or another set; a fourth, A, is 1 but at
 * the pixels transparent() names, where it is 0); bad_x >= 0 puts `bad`
 * there */
static int transparent(int k, int x, int y) { return (k == 1 && x == 2 && y == 1) || (k == 0 && x == 4 && y == 3); }

static void write_exr(const char *path, int k, const char *const *names, int nch, int bad_x, float bad)
{
    float row[W * 4];
    sv_exr_writer *w = sv_exr_create(path, W, H, nch, names, 0);
    CHECK(w != NULL, "create %s: %s", path, sv_error_message());
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++)
            for (int c = 0; c < nch; c++)
                row[x * nch + c] = (y == 2 && x == bad_x && c == 1) ? bad
                                   : strcmp(names[c], "A") ? value_at(k, x, y, c)
                                   : transparent(k, x, y) ? 0.0f : 1.0f;
        CHECK(sv_exr_write_row(w, row) == 0, "write row");
    }
    CHECK(sv_exr_finish(w) == 0, "finish %s", path);
}

/* The matte: Y and A; background at column 0 (Y 0), at (1, 1) (Y below
 * 0) and at (3, 2) (A 0.5); nan_x >= 0 puts a NaN in Y at (nan_x, 3). */
static int matte_background(int x, int y) { return x == 0 || (x == 1 && y == 1) || (x == 3 && y == 2); }

static void write_matte(const char *path, int nan_x)
{
    static const char *const ya[2] = {"Y", "A"};
    float row[W * 2];
    sv_exr_writer *w = sv_exr_create(path, W, H, 2, ya, 0);
    CHECK(w != NULL, "create %s: %s", path, sv_error_message());
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            row[2 * x] = x == nan_x && y == 3 ? NAN : x == 0 ? 0.0f : x == 1 && y == 1 ? -0.5f : 0.7f;
            row[2 * x + 1] = x == 3 && y == 2 ? 0.5f : 1.0f;
        }
        CHECK(sv_exr_write_row(w, row) == 0, "write row");
    }
    CHECK(sv_exr_finish(w) == 0, "finish %s", path);
}

static sv_fit_config config(char **inputs, int n)
{
    sv_fit_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.ninputs = n;
    cfg.inputs = inputs;
    cfg.transfer = SV_TRANSFER_LINEAR;
    cfg.saturation_level = -1;
    return cfg;
}

int main(void)
{
    static const char *const rgb[3] = {"R", "G", "B"}, *const other[3] = {"X", "Y", "Z"};
    char *inputs[2] = {"a.exr", "b.exr"};
    float samples[2 * 3 * W * H];
    uint8_t mask[2 * W * H];
    double exposure[2] = {1.0, 2.0};
    test_workdir("test_exr_inputs");

    write_exr("a.exr", 0, rgb, 3, -1, 0);
    write_exr("b.exr", 1, rgb, 3, -1, 0);
    sv_fit_config cfg = config(inputs, 2);
    cfg.exposure = exposure;
    sv_capture *cap = sv_capture_open(&cfg);
    CHECK(cap != NULL, "open: %s", sv_error_message());
    if (cap) {
        CHECK(cap->bits == 32 && cap->channels == 3, "bits %d channels %d", cap->bits, cap->channels);
        CHECK(sv_capture_read_band(cap, H, samples, mask) == 0, "read: %s", sv_error_message());
        for (int k = 0; k < 2; k++)
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++)
                    for (int c = 0; c < 3; c++) {
                        size_t p = (size_t)y * W + x;
                        float got = samples[((size_t)k * 3 + c) * W * H + p];
                        float want = value_at(k, x, y, c) / (float)exposure[k];
                        CHECK(fabsf(got - want) < 1e-7f, "image %d (%d,%d) channel %d: %g, expected %g",
                              k, x, y, c, got, want);
                        CHECK(mask[(size_t)k * W * H + p] == 0, "mask");
                    }
        sv_capture_close(cap);
    }

    /* with opacity: R, G, B, A and Y, A */
    static const char *const rgba[4] = {"R", "G", "B", "A"}, *const ya[2] = {"Y", "A"};
    for (int t = 0; t < 2; t++) {
        int nch = t ? 1 : 3;
        write_exr("a.exr", 0, t ? ya : rgba, nch + 1, -1, 0);
        write_exr("b.exr", 1, t ? ya : rgba, nch + 1, -1, 0);
        cfg = config(inputs, 2);
        cap = sv_capture_open(&cfg);
        CHECK(cap != NULL, "open %s: %s", t ? "Y, A" : "R, G, B, A", sv_error_message());
        if (!cap)
            continue;
        CHECK(cap->channels == nch, "%s: %d channels", t ? "Y, A" : "R, G, B, A", cap->channels);
        CHECK(sv_capture_read_band(cap, H, samples, mask) == 0, "read: %s", sv_error_message());
        int masked = 0, wrong = 0;
        for (int k = 0; k < 2; k++)
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++) {
                    size_t p = (size_t)y * W + x;
                    uint8_t m = mask[(size_t)k * W * H + p];
                    masked += m != 0;
                    CHECK(m == (transparent(k, x, y) ? (1 << nch) - 1 : 0), "%s: image %d (%d,%d) mask %d",
                          t ? "Y, A" : "R, G, B, A", k, x, y, m);
                    for (int c = 0; c < nch && !transparent(k, x, y); c++)
                        wrong += fabsf(samples[((size_t)k * nch + c) * W * H + p] - value_at(k, x, y, c)) > 1e-7f;
                }
        CHECK(masked == 2 && wrong == 0, "%s: %d masked (expected 2), %d values wrong", t ? "Y, A" : "R, G, B, A",
              masked, wrong);
        printf("%s: the 2 transparent pixels masked, the others read as without A\n", t ? "Y, A" : "R, G, B, A");
        sv_capture_close(cap);
    }
    write_exr("a.exr", 0, rgb, 3, -1, 0);

    /* a NaN and an infinity in inputs[1] */
    for (int t = 0; t < 2; t++) {
        write_exr("b.exr", 1, rgb, 3, 3, t ? INFINITY : NAN);
        cfg = config(inputs, 2);
        cap = sv_capture_open(&cfg);
        CHECK(cap != NULL, "open: %s", sv_error_message());
        if (!cap)
            continue;
        CHECK(sv_capture_read_band(cap, H, samples, mask) != 0, "a %s was read", t ? "inf" : "NaN");
        const char *m = sv_error_message();
        CHECK(strstr(m, "b.exr") && strstr(m, t ? "infinity" : "NaN") && strstr(m, "column 3, row 2"),
              "message: %s", m);
        printf("refused: %s\n", m);
        sv_capture_close(cap);
    }

    /* a float mask image */
    write_exr("b.exr", 1, rgb, 3, -1, 0);
    for (int t = 0; t < 2; t++) {
        write_matte("matte.exr", t ? 2 : -1);
        cfg = config(inputs, 2);
        cfg.mask = "matte.exr";
        cap = sv_capture_open(&cfg);
        CHECK(cap != NULL, "open with a float mask: %s", sv_error_message());
        if (!cap)
            continue;
        int rc = sv_capture_read_band(cap, H, samples, mask);
        if (t) {
            const char *m = sv_error_message();
            CHECK(rc != 0 && strstr(m, "mask: 'matte.exr' holds NaN at column 2, row 3"), "message: %s", m);
            printf("refused: %s\n", m);
        } else {
            int wrong = 0;
            CHECK(rc == 0, "read with a float mask: %s", sv_error_message());
            for (int k = 0; k < 2; k++)
                for (int p = 0; p < W * H; p++)
                    wrong += !!(mask[(size_t)k * W * H + p] & SV_MASK_BACKGROUND) != matte_background(p % W, p / W);
            CHECK(wrong == 0, "float mask: %d samples' background bit wrong", wrong);
            printf("float mask: background where Y <= 0 or A < 1, and only there\n");
        }
        sv_capture_close(cap);
    }

    /* codes-only settings on float inputs */
    write_exr("b.exr", 1, rgb, 3, -1, 0);
    cfg = config(inputs, 2);
    cfg.black_level = 10;
    CHECK(sv_capture_open(&cfg) == NULL && strstr(sv_error_message(), "black_level"),
          "black_level accepted on float inputs: %s", sv_error_message());
    printf("refused: %s\n", sv_error_message());

    /* channels that are not a photograph's */
    write_exr("b.exr", 1, other, 3, -1, 0);
    cfg = config(inputs, 2);
    CHECK(sv_capture_open(&cfg) == NULL && strstr(sv_error_message(), "R, G, B or Y"),
          "X, Y, Z accepted: %s", sv_error_message());
    printf("refused: %s\n", sv_error_message());

    if (fails)
        printf("test_exr_inputs: %d failure(s)\n", fails);
    else
        printf("test_exr_inputs: all checks passed\n");
    return fails ? 1 : 0;
}
