/* cliphint.c: the warning of a clip left unmasked (cliphint.h). */
#include "cliphint.h"
#include "msg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The fewest digits that read back as f, so that a value the user copies
 * into saturation_value masks exactly the samples at f. */
static const char *shortest_float(char *buf, size_t n, float f)
{
    for (int digits = 6; digits < 9; digits++) {
        snprintf(buf, n, "%.*g", digits, f);
        if ((float)strtod(buf, NULL) == f)
            return buf;
    }
    snprintf(buf, n, "%.9g", f);
    return buf;
}

int sv_clip_warn(const char *file, const sv_capture *cap, int rows_read, int rows, int progress_shown)
{
    static const char *const rgb[3] = {"channel R: ", "channel G: ", "channel B: "};
    const int floats = cap->float_clip != NULL;
    double lowest = -1;
    for (int c = 0; c < cap->channels; c++) {
        sv_plateau p;
        char at[64], above[48], level[64];
        if (!sv_capture_plateau(cap, c, &p))
            continue;
        if (floats) {
            char v[32];
            snprintf(at, sizeof at, "the value %s", shortest_float(v, sizeof v, (float)p.value));
            snprintf(above, sizeof above, "near any other value above 0");
            if (isfinite(cap->saturation_value))
                snprintf(level, sizeof level, " below saturation_value %s",
                         shortest_float(v, sizeof v, cap->saturation_value));
            else
                snprintf(level, sizeof level, ", and no saturation_value set");
        } else {
            snprintf(at, sizeof at, "code %d", p.code);
            snprintf(above, sizeof above, "at any other code above black");
            snprintf(level, sizeof level, " below saturation_level %d", cap->saturation);
        }
        if (lowest < 0 && progress_shown)
            fputc('\n', stderr);   /* the progress line ends first */
        sv_warn("%s: %s%ld samples (%.2g%%%s) sit at %s, the largest read, and at most %ld %s: "
                "highlights clipped there (a sensor's or a converter's white level%s) are "
                "taken as data\n",
                file, cap->channels == 3 ? rgb[c] : "", p.count, 100.0 * p.count / p.total,
                rows_read < rows ? " of those read so far" : "", at, p.most, above, level);
        double v = floats ? p.value : p.code;
        lowest = lowest < 0 || v < lowest ? v : lowest;
    }
    char v[32];
    if (lowest >= 0 && floats)
        sv_warn("%s: \"saturation_value\": %s masks them (docs/inputs.md, \"Masking\")\n", file,
                shortest_float(v, sizeof v, (float)lowest));
    else if (lowest >= 0)
        sv_warn("%s: \"saturation_level\": %d masks them (docs/inputs.md, \"Masking\")\n", file,
                (int)lowest);
    return lowest >= 0;
}
