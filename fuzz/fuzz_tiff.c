/* fuzz_tiff: the TIFF header reader that guards OpenCV's decoder
 * (src/tiffhead.c) on arbitrary bytes: directories pointing anywhere,
 * counts that run past the end. */
#include "fuzz_common.h"
#include "../src/tiffhead.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".tif");
    sv_tiff_layout tl;
    if (sv_tiff_read_layout(path, &tl) == 1 && (tl.samples < 0 || tl.bits < 0 || tl.planar < 0))
        abort();   /* every field is a SHORT: never negative */
    unlink(path);
    return 0;
}
