/* fuzz_ppm: the streamed PPM/PGM reader on arbitrary bytes: open, then every
 * row the header declares (it refuses absurd sizes itself). */
#include "fuzz_common.h"
#include "../src/ppmio.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ppm");
    sv_ppm_reader *r = sv_ppm_open(path);
    if (r) {
        int w, h, ch, bits;
        sv_ppm_dims(r, &w, &h, &ch, &bits);
        uint16_t *row = malloc(sizeof *row * (size_t)w * (size_t)ch);
        for (int y = 0; row && y < h; y++)
            if (sv_ppm_read_row(r, row))
                break;
        free(row);
        sv_ppm_close(r);
    }
    unlink(path);
    return 0;
}
