/* fuzz_exr: the OpenEXR reader (OpenEXR's C library under our checks) on
 * arbitrary bytes. */
#include "fuzz_common.h"
#include "../src/exrio.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".exr");
    sv_exr_image img;
    if (sv_exr_read(path, &img) == 0)
        sv_exr_image_free(&img);
    unlink(path);
    return 0;
}
