/* brackethint.c: a bracket's exposure checked against its inputs
 * (brackethint.h). */
#include "brackethint.h"
#include "msg.h"

#include <math.h>
#include <stdio.h>

const char *sv_bracket_exposure_text(const sv_fit_config *cfg, int b, char *buf, size_t n)
{
    if (cfg->brackets[b].exposure == SV_BRACKET_EXIF)
        snprintf(buf, n, "from EXIF");
    else
        snprintf(buf, n, "%g", cfg->brackets[b].exposure);
    return buf;
}

int sv_bracket_ratio(const sv_capture *cap, int b, double *ratio, long *n)
{
    *n = cap->bracket_n[b];
    if (*n < SV_BRACKET_MIN_SAMPLES || !(cap->bracket_out[b] > 0))
        return 0;
    *ratio = cap->bracket_in[b] / cap->bracket_out[b];
    return 1;
}

int sv_bracket_warn(const char *file, const sv_fit_config *cfg, const sv_capture *cap, int progress_shown)
{
    int said = 0;
    for (int b = 0; b < cap->nbrackets; b++) {
        double r;
        long n;
        if (!sv_bracket_ratio(cap, b, &r, &n) || fabs(r - 1) <= SV_BRACKET_TOLERANCE)
            continue;
        if (!said && progress_shown)
            fputc('\n', stderr);   /* the progress line ends first */
        char given[64];
        if (cfg->brackets[b].exposure == SV_BRACKET_EXIF)
            snprintf(given, sizeof given, "its EXIF settings' exposures times %.4g", 1.0 / r);
        else
            snprintf(given, sizeof given, "%.4g, not the %g given", cfg->brackets[b].exposure / r,
                     cfg->brackets[b].exposure);
        sv_warn("%s: brackets[%d]: where the inputs and the bracket both hold a sample (%ld of them), "
                "the inputs read %.4g times the bracket's values over its exposure: its exposure is "
                "%s, and the highlights it fills in are that much off (docs/inputs.md, \"Exposure "
                "brackets\")\n", file, b, n, r, given);
        said = 1;
    }
    return said;
}
