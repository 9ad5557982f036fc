/* fuzz_tiff: TIFF on arbitrary bytes: the header reader that guards
 * OpenCV's decoder (src/tiffhead.c: directories pointing anywhere, counts
 * that run past the end, chains that loop, BigTIFF's 8-byte offsets) and the libtiff reader (src/tiffread.c: open,
 * then every row, through strips, tiles and planes of any declared size),
 * for the first image and for the second page of a stack (src/pageref.h). */
#include "fuzz_common.h"
#include "../src/tiffhead.h"
#include "../src/tiffread.h"

static void read_all(const char *path, int dir, uint64_t ifd, int wide)
{
    sv_tiff_reader *r;
    if (sv_tiff_open(path, dir, ifd, wide, &r) == 0) {
        int w, h, ch, bits;
        sv_tiff_dims(r, &w, &h, &ch, &bits);
        void *row = malloc((size_t)w * ch * 4);
        for (int y = 0; row && y < h; y++)
            if (bits == 32 ? sv_tiff_read_row_float(r, row) : sv_tiff_read_row(r, row))
                break;
        free(row);
        sv_tiff_close(r);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".tif");
    sv_tiff_layout tl;
    for (int page = -1; page <= 1; page++)
        if (sv_tiff_read_layout(path, page, &tl) == 1 &&
            (tl.samples < 0 || tl.bits < 0 || tl.planar < 0 || tl.pages < 0 || tl.pages > 1024 ||
             tl.dir >= 1024 || (page >= 0 && tl.dir >= 0 && tl.pages <= page)))
            abort();   /* every field is a SHORT: never negative; at most 1024 directories
                        * counted; a page found is among those counted */
    read_all(path, 0, 0, 0);
    if (sv_tiff_read_layout(path, 1, &tl) == 1 && tl.dir > 0) {
        read_all(path, tl.dir, tl.ifd, tl.wide);
        read_all(path, tl.dir, 0, 0);   /* as libtiff walks the chain */
    }
    unlink(path);
    sv_tiff_layout_forget();   /* the next input may have this one's inode, size and times */
    return 0;
}
