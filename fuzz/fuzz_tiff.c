/* fuzz_tiff: TIFF on arbitrary bytes: the header reader that guards
 * OpenCV's decoder (src/tiffhead.c: directories pointing anywhere, counts
 * that run past the end, chains that loop, BigTIFF's 8-byte offsets) and the libtiff reader (src/tiffread.c: open,
 * then every row, through strips, tiles and planes of any declared size). */
#include "fuzz_common.h"
#include "../src/tiffhead.h"
#include "../src/tiffread.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".tif");
    sv_tiff_layout tl;
    sv_tiff_reader *r;
    if (sv_tiff_read_layout(path, &tl) == 1 &&
        (tl.samples < 0 || tl.bits < 0 || tl.planar < 0 || tl.pages < 0 || tl.pages > 1024))
        abort();   /* every field is a SHORT: never negative; at most 1024 directories counted */
    if (sv_tiff_open(path, &r) == 0) {
        int w, h, ch, bits;
        sv_tiff_dims(r, &w, &h, &ch, &bits);
        void *row = malloc((size_t)w * ch * 4);
        for (int y = 0; row && y < h; y++)
            if (bits == 32 ? sv_tiff_read_row_float(r, row) : sv_tiff_read_row(r, row))
                break;
        free(row);
        sv_tiff_close(r);
    }
    unlink(path);
    return 0;
}
