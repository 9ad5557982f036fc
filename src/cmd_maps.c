/* cmd_maps.c: the commands that read a maps folder: svbrdf render, export
 * and report (their --help texts and arguments). */
#include "cli.h"
#include "config.h"
#include "export.h"
#include "msg.h"
#include "render.h"
#include "report.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_render[] =
    "usage: svbrdf render MAPS_DIR --light THETA PHI [--view THETA PHI] --out FILE.png\n"
    "                     [--scale S] [--srgb] [--device SEL]\n"
    "       svbrdf render MAPS_DIR --capture CONFIG [--set PATH=VALUE]... --out DIR\n"
    "                     [--device SEL] [--quiet]\n"
    "\n"
    "Renders the maps in MAPS_DIR (with their maps.json) with the model of\n"
    "docs/model.md, on the OpenCL device (docs/render.md).\n"
    "\n"
    "  --light THETA PHI  light direction in degrees (elevation from the normal,\n"
    "                     azimuth counter-clockwise from +x); irradiance 1\n"
    "  --view THETA PHI   view direction (default 0 0: straight down)\n"
    "  --out FILE.png     a 16-bit PNG, linear codes (value x 65535) unless --srgb\n"
    "  --scale S          values times S before coding (default 1)\n"
    "  --capture CONFIG   every image of the capture of the fit configuration\n"
    "                     CONFIG, re-rendered and compared with its photograph:\n"
    "                     PSNR and relative RMS per image on stderr and in\n"
    "                     DIR/render_report.json, the per-pixel relative RMS\n"
    "                     error over all images in DIR/render_error.exr\n"
    "  --set PATH=VALUE   a key of CONFIG given or replaced, as for fit (the\n"
    "                     maps' own are listed in their maps.json, \"overrides\")\n";

static int parse_angles(int argc, char **argv, int *i, double out[2])
{
    char *e1, *e2;
    if (*i + 2 >= argc)
        return -1;
    out[0] = strtod(argv[*i + 1], &e1);
    out[1] = strtod(argv[*i + 2], &e2);
    if (*e1 || *e2 || out[0] < 0 || out[0] >= 90)
        return -1;
    *i += 2;
    return 0;
}

int sv_cmd_render(int argc, char **argv)
{
    sv_render_opts o;
    const char *sets[SV_MAX_SETS];
    int have_light = 0, nsets = 0;
    memset(&o, 0, sizeof o);
    o.scale = 1.0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage_render, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--srgb")) {
            o.srgb = 1;
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (sv_cli_add_set("render", sets, &nsets, argv[++i]))
                return 2;
        } else if (!strcmp(a, "--light") || !strcmp(a, "--view")) {
            if (parse_angles(argc, argv, &i, !strcmp(a, "--light") ? o.light : o.view)) {
                fprintf(stderr, "svbrdf render: %s needs THETA (0 to below 90) and PHI, in degrees\n", a);
                return 2;
            }
            have_light |= !strcmp(a, "--light");
        } else if ((!strcmp(a, "--out") || !strcmp(a, "--capture") || !strcmp(a, "--scale") ||
                    !strcmp(a, "--device")) && i + 1 < argc) {
            const char *v = argv[++i];
            if (!strcmp(a, "--out"))
                o.out = v;
            else if (!strcmp(a, "--capture"))
                o.capture = v;
            else if (!strcmp(a, "--scale"))
                o.scale = atof(v);
            else if (sv_device_sel_parse(v, &o.device)) {
                fprintf(stderr, "svbrdf render: --device: %s\n", sv_error_message());
                return 2;
            }
        } else if (a[0] == '-' || o.maps_dir) {
            return sv_cli_refuse("render", "unexpected argument", a, usage_render);
        } else {
            o.maps_dir = a;
        }
    }
    if (!o.maps_dir || !o.out || (!have_light && !o.capture) || (have_light && o.capture) || !(o.scale > 0)) {
        fprintf(stderr, "svbrdf render: give MAPS_DIR, --out and one of --light or --capture\n%s",
                usage_render);
        return 2;
    }
    o.sets = sets;
    o.nsets = nsets;
    if (nsets && !o.capture) {
        fprintf(stderr, "svbrdf render: --set applies to the configuration of --capture\n%s", usage_render);
        return 2;
    }
    if (sv_run_render(&o))
        return sv_cli_failed("render");
    return 0;
}

static const char usage_export[] =
    "usage: svbrdf export MAPS_DIR --gltf OUT.gltf [--size METRES] [--scale S] [--quiet]\n"
    "\n"
    "Writes the maps in MAPS_DIR as a glTF 2.0 asset: a textured quad (in the\n"
    "material frame, facing +z) whose material carries kd, ks, the roughnesses,\n"
    "phi_a and the normal through the metallic-roughness model and\n"
    "KHR_materials_anisotropy, KHR_materials_specular and KHR_materials_ior.\n"
    "OUT.bin and OUT_*.png (16-bit textures) are written beside OUT.gltf, which\n"
    "comes last.  The mapping and what it loses: docs/export.md.\n"
    "\n"
    "  --gltf OUT.gltf  the glTF file to write\n"
    "  --size METRES    length of the quad's longer side (default 1)\n"
    "  --scale S        the material holds kd and ks times S (default: the largest\n"
    "                   S <= 1 with kd + ks fitting glTF's [0, 1] on 99.9% of pixels)\n";

int sv_cmd_export(int argc, char **argv)
{
    sv_export_opts o;
    memset(&o, 0, sizeof o);
    o.size = 1.0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage_export, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--gltf") && i + 1 < argc) {
            o.gltf = argv[++i];
        } else if ((!strcmp(a, "--size") || !strcmp(a, "--scale")) && i + 1 < argc) {
            char *end;
            double v = strtod(argv[++i], &end);
            if (*end || !(v > 0) || !isfinite(v)) {
                fprintf(stderr, "svbrdf export: %s needs a number above 0, not '%s'\n", a, argv[i]);
                return 2;
            }
            *(!strcmp(a, "--size") ? &o.size : &o.scale) = v;
        } else if (a[0] == '-' || o.maps_dir) {
            return sv_cli_refuse("export", "unexpected argument", a, usage_export);
        } else {
            o.maps_dir = a;
        }
    }
    if (!o.maps_dir || !o.gltf) {
        fprintf(stderr, "svbrdf export: give MAPS_DIR and --gltf OUT.gltf\n%s", usage_export);
        return 2;
    }
    if (sv_run_export(&o))
        return sv_cli_failed("export");
    return 0;
}

static const char usage_report[] =
    "usage: svbrdf report MAPS_DIR [--capture CONFIG [--set PATH=VALUE]...] [--pixel X,Y]...\n"
    "                     [--out DIR] [--max-side N] [--quiet]\n"
    "\n"
    "Writes report.html (the maps, the anisotropy and specularity images, histograms,\n"
    "statistics, flag fractions, the residual and uncertainty maps, and for chosen\n"
    "pixels the polar plot of the measured samples against the fitted signal) and\n"
    "viewer.html (the material relit live, light and view dragged with the mouse),\n"
    "both self-contained files that open offline in a browser (docs/report.md).\n"
    "\n"
    "  --capture CONFIG  the fit configuration of the capture: its samples for the\n"
    "                    polar plots (without it only the fitted signal is drawn)\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced, as for fit\n"
    "  --pixel X,Y       a pixel to plot (column, row of the maps; repeatable, up to 16;\n"
    "                    default: a spread over the residual, from well to badly fitted)\n"
    "  --out DIR         where the two files go (default MAPS_DIR)\n"
    "  --max-side N      the embedded maps are decimated to at most N pixels a side\n"
    "                    (default 512)\n";

int sv_cmd_report(int argc, char **argv)
{
    sv_report_opts o;
    const char *sets[SV_MAX_SETS];
    int nsets = 0;
    memset(&o, 0, sizeof o);
    o.max_side = SV_REPORT_MAX_SIDE;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage_report, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--pixel") && i + 1 < argc) {
            char tail;
            if (o.npixels == SV_REPORT_MAX_PIXELS ||
                sscanf(argv[++i], "%d,%d%c", &o.pixels[o.npixels][0], &o.pixels[o.npixels][1], &tail) != 2) {
                fprintf(stderr, "svbrdf report: --pixel needs X,Y (column, row), at most %d times, not '%s'\n",
                        SV_REPORT_MAX_PIXELS, argv[i]);
                return 2;
            }
            o.npixels++;
        } else if (!strcmp(a, "--max-side") && i + 1 < argc) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 16 || v > 8192) {
                fprintf(stderr, "svbrdf report: --max-side needs a whole number from 16 to 8192, not '%s'\n",
                        argv[i]);
                return 2;
            }
            o.max_side = (int)v;
        } else if ((!strcmp(a, "--capture") || !strcmp(a, "--out")) && i + 1 < argc) {
            *(!strcmp(a, "--capture") ? &o.capture : &o.out_dir) = argv[++i];
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (sv_cli_add_set("report", sets, &nsets, argv[++i]))
                return 2;
        } else if (a[0] == '-' || o.maps_dir) {
            return sv_cli_refuse("report", "unexpected argument", a, usage_report);
        } else {
            o.maps_dir = a;
        }
    }
    if (!o.maps_dir) {
        fprintf(stderr, "svbrdf report: give MAPS_DIR\n%s", usage_report);
        return 2;
    }
    o.sets = sets;
    o.nsets = nsets;
    if (nsets && !o.capture) {
        fprintf(stderr, "svbrdf report: --set applies to the configuration of --capture\n%s", usage_report);
        return 2;
    }
    if (sv_run_report(&o))
        return sv_cli_failed("report");
    return 0;
}
