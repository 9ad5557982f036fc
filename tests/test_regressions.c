/* test_regressions: every input that once broke a parser (found by `make
 * fuzz`, fuzz/README.md) is fed again to what it broke, in-process, so that
 * the sanitizer build (--enable-sanitizers, make distcheck) sees any memory
 * error it would cause:
 *   config-*.json  both configuration loaders; each must fail here (their
 *                  inputs do not exist) and, failed, own nothing: the
 *                  configuration comes back zeroed (the first find was a
 *                  leak of the resolved input paths on a failed load);
 *   image-*        the image opener and every row it declares (the TIFF
 *                  with a tile 771751952 rows long was allocated whole;
 *                  tests/test_opencv_inputs.sh checks its refusal). */
#include "testutil.h"
#include "../src/config.h"
#include "../src/imgread.h"
#include "../src/msg.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fails, count;
#define CHECK(cond, ...) do { if (!(cond)) { printf("FAIL: " __VA_ARGS__); printf("\n"); fails++; } } while (0)

static int all_zero(const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        if (b[i])
            return 0;
    return 1;
}

static void config_case(const char *path)
{
    sv_fit_config fit;
    sv_synth_config synth;
    CHECK(sv_fit_config_load(path, NULL, &fit) != 0, "%s loads as a fit configuration", path);
    CHECK(all_zero(&fit, sizeof fit), "%s: a failed fit load left memory behind", path);
    CHECK(sv_synth_config_load(path, NULL, &synth) != 0, "%s loads as a synth configuration", path);
    CHECK(all_zero(&synth, sizeof synth), "%s: a failed synth load left memory behind", path);
}

static void image_case(const char *path)
{
    sv_image *im = sv_image_open(path);
    if (!im)
        return;   /* refused: what it should do; a crash would have stopped us */
    int w, h, ch, bits;
    sv_image_dims(im, &w, &h, &ch, &bits);
    if (bits == 32) {
        float *row = malloc(sizeof *row * (size_t)w * ch);
        for (int y = 0; row && y < h && !sv_image_read_row_float(im, row); y++)
            ;
        free(row);
    } else {
        uint16_t *row = malloc(sizeof *row * (size_t)w * ch);
        for (int y = 0; row && y < h && !sv_image_read_row(im, row); y++)
            ;
        free(row);
    }
    sv_image_close(im);
}

int main(void)
{
    const char *src = getenv("SRCDIR");
    char dir[4096], path[8192];
    snprintf(dir, sizeof dir, "%s/tests/regressions", src ? src : ".");
    test_workdir("test_regressions");
    DIR *d = opendir(dir);
    CHECK(d != NULL, "cannot open %s", dir);
    for (struct dirent *e; d && (e = readdir(d));) {
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (!strncmp(e->d_name, "config-", 7)) {
            config_case(path);
            count++;
        } else if (!strncmp(e->d_name, "image-", 6)) {
            image_case(path);
            count++;
        }
    }
    if (d)
        closedir(d);
    CHECK(count > 0, "no regression inputs in %s", dir);
    printf("test_regressions: %d input(s)\n", count);
    if (fails)
        printf("test_regressions: %d failure(s)\n", fails);
    else
        printf("test_regressions: all checks passed\n");
    return fails ? 1 : 0;
}
