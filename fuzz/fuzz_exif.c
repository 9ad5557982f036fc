/* fuzz_exif: the EXIF exposure reader (src/exif.c) on arbitrary bytes: a
 * JPEG's markers walked to its APP1 segment, or a TIFF's directories, with
 * offsets pointing anywhere, for the file and for its second page (a
 * stack's, src/pageref.h); what it reports must be numbers it could
 * describe. */
#include "fuzz_common.h"
#include "../src/exif.h"
#include "../src/tiffhead.h"

#include <math.h>

static void check(const char *ref)
{
    sv_exif_exposure e;
    char text[96];
    if (sv_exif_read_exposure(ref, &e)) {
        if (!(e.time >= 0) || !(e.fnumber >= 0) || !(e.iso >= 0) || !isfinite(e.time) || !isfinite(e.fnumber))
            abort();   /* a RATIONAL with a zero denominator is "not recorded", never inf or NaN */
        sv_exif_describe(&e, text, sizeof text);
        (void)sv_exif_relative(&e, &e);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".jpg");
    char page[4200];
    check(path);
    snprintf(page, sizeof page, "%s[page=1]", path);
    check(page);
    unlink(path);
    sv_tiff_layout_forget();   /* the next input may have this one's inode, size and times */
    return 0;
}
