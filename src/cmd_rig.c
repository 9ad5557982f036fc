/* cmd_rig.c: svbrdf rig, the lights' directions from a pin's shadow (its
 * --help text and arguments). */
#include "cli.h"
#include "config.h"
#include "msg.h"
#include "rig.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_rig[] =
    "usage: svbrdf rig CONFIG --pin U V [--height H] [--radius IN OUT] [--tolerance DEG]\n"
    "                  [--set PATH=VALUE]... [--quiet]\n"
    "\n"
    "Measures, in every photograph of the capture of the fit configuration CONFIG,\n"
    "the shadow of an upright pin standing at pixel (U, V) (column, row; row 0 at\n"
    "the top): the light's azimuth from its direction and, with the pin's height,\n"
    "the light's elevation from its length. Each ring's phi0, sense and theta_i\n"
    "are fitted to those and compared with the configuration's, which the fit\n"
    "itself cannot check (docs/capture.md); where the ring gives each light's\n"
    "\"azimuths\" or \"elevations\", each light is compared with its own. Where\n"
    "lights stand off their steps or their ring's elevation, the measured ones\n"
    "are printed, ready for the ring's \"azimuths\" and \"elevations\". With the\n"
    "configuration's light_distance, each light seen from the pin is turned into\n"
    "its direction from the rig's axis (light_centre, by default the images'\n"
    "centre), which the rings give; with the height too, the axis is measured\n"
    "as the point each ring's lights circle, and a light_centre suggested where\n"
    "it is not the one taken. Prints a line a ring on stdout; exits 0 when\n"
    "every ring agrees, 1 when one does not.\n"
    "\n"
    "  --pin U V         the pin's base, pixels\n"
    "  --height H        the pin's height, in pixels of the image (its length in\n"
    "                    mm times the pixels per mm); without it, no elevation\n"
    "  --radius IN OUT   the ring of pixels around the base whose darkest azimuth\n"
    "                    is the shadow's (default 5 15): IN beyond the pin's top\n"
    "  --tolerance DEG   how far phi0, theta_i, each light's step and each light's\n"
    "                    elevation may be off (default 3)\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced, as for fit\n"
    "  --quiet           no line a photograph on stderr\n";

static int parse_number(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return *end || end == s || !isfinite(*out) ? -1 : 0;
}

int sv_cmd_rig(int argc, char **argv)
{
    sv_rig_opts o = {NULL, -1, -1, 0, 5, 15, 3, NULL, 0};
    const char *sets[SV_MAX_SETS];
    int pin = 0, nsets = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage_rig, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--pin") && i + 2 < argc) {
            if (parse_number(argv[i + 1], &o.u) || parse_number(argv[i + 2], &o.v)) {
                fprintf(stderr, "svbrdf rig: --pin needs two numbers U V, not '%s %s'\n", argv[i + 1], argv[i + 2]);
                return 2;
            }
            i += 2;
            pin = 1;
        } else if (!strcmp(a, "--height") && i + 1 < argc) {
            if (parse_number(argv[++i], &o.height) || o.height <= 0) {
                fprintf(stderr, "svbrdf rig: --height needs a length in pixels above 0, not '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(a, "--radius") && i + 2 < argc) {
            if (parse_number(argv[i + 1], &o.r_in) || parse_number(argv[i + 2], &o.r_out) || o.r_in < 1 ||
                o.r_out < o.r_in + 2 || o.r_out > 10000) {
                fprintf(stderr, "svbrdf rig: --radius needs IN OUT in pixels, 1 <= IN, IN + 2 <= OUT <= 10000, "
                        "not '%s %s'\n", argv[i + 1], argv[i + 2]);
                return 2;
            }
            i += 2;
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (sv_cli_add_set("rig", sets, &nsets, argv[++i]))
                return 2;
        } else if (!strcmp(a, "--tolerance") && i + 1 < argc) {
            if (parse_number(argv[++i], &o.tolerance) || o.tolerance <= 0 || o.tolerance > 90) {
                fprintf(stderr, "svbrdf rig: --tolerance needs degrees in (0, 90], not '%s'\n", argv[i]);
                return 2;
            }
        } else if (a[0] == '-' || o.config) {
            return sv_cli_refuse("rig", "unexpected argument", a, usage_rig);
        } else {
            o.config = a;
        }
    }
    if (!o.config || !pin) {
        fprintf(stderr, "svbrdf rig: give CONFIG and --pin U V\n%s", usage_rig);
        return 2;
    }
    o.sets = sets;
    o.nsets = nsets;
    int rc = sv_run_rig(&o);
    if (rc < 0)
        return sv_cli_failed("rig");
    if (rc > 0)
        fprintf(stderr, "svbrdf rig: %s: the rings disagree with the pin's shadows (the lines above): fix "
                "phi0, sense or theta_i (docs/capture.md)\n", o.config);
    return rc;
}
