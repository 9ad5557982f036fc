/* main.c: the svbrdf command line: subcommands devices, synth, fit. */
#include "clrt.h"
#include "config.h"
#include "align.h"
#include "render.h"
#include "compare.h"
#include "export.h"
#include "report.h"
#include "rig.h"
#include "fsutil.h"
#include "inspect.h"
#include "mpisplit.h"
#include "msg.h"
#include "pipeline.h"
#include "progress.h"

#include <math.h>
#include <stdio.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

static void version(void)
{
    printf("svbrdf %s\n", PACKAGE_VERSION);
#ifdef HAVE_LIBTIFF
    const char *tiff = ", TIFF streamed (libtiff)";
#else
    const char *tiff = "";
#endif
#ifdef HAVE_OPENCV
    printf("features: OpenCL, PNG, PPM/PGM/PAM, OpenEXR%s, OpenCV (other input formats)\n", tiff);
#else
    printf("features: OpenCL, PNG, PPM/PGM/PAM, OpenEXR%s; no OpenCV (no other input formats, no alignment)\n",
           tiff);
#endif
    printf("kernels: %s\n", sv_kernel_dir());
#ifdef HAVE_MPI
    printf("MPI: yes (mpirun -np K svbrdf fit splits the bands)\n");
#else
    printf("MPI: no (./configure --with-mpi)\n");
#endif
#ifdef SV_SANITIZERS
    printf("build: AddressSanitizer and UndefinedBehaviorSanitizer (--enable-sanitizers)\n");
#endif
}

/* --help, --version and --quiet, which every command takes: 1 when a is one
 * of them, with *finished set when the command is to end there (status 0). */
static int shared_option(const char *a, const char *usage, int *finished)
{
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
        fputs(usage, stdout);
        return *finished = 1;
    }
    if (!strcmp(a, "--version")) {
        version();
        return *finished = 1;
    }
    if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
        sv_quiet = 1;
        return 1;
    }
    return 0;
}

/* --set V taken into SETS (*N of them so far, at most SV_MAX_SETS): 0, or
 * 2 (the exit status) after a message naming CMD */
static int add_set(const char *cmd, const char **sets, int *n, const char *v)
{
    if (*n == SV_MAX_SETS) {
        fprintf(stderr, "svbrdf %s: more than %d --set\n", cmd, SV_MAX_SETS);
        return 2;
    }
    sets[(*n)++] = v;
    return 0;
}

static const char usage_main[] =
    "usage: svbrdf [--help | --version] COMMAND [ARGS]\n"
    "\n"
    "Turns photographs of a flat material, lit by a light that turns around it,\n"
    "into per-pixel anisotropic reflectance maps (Fichet, Sato & Holzschuch 2016).\n"
    "\n"
    "commands:\n"
    "  devices        list every OpenCL platform and device\n"
    "  synth CONFIG   render a synthetic capture with known ground truth\n"
    "  inspect CONFIG read a capture once and report its exposure and clipping\n"
    "  fit CONFIG     fit a capture and write maps (docs/maps.md)\n"
    "  align CONFIG   register the capture's images to one another and write the warps\n"
    "  render MAPS    render fitted maps under a light and view, or re-render a capture\n"
    "  compare CONFIG fit a capture on two devices and compare the maps\n"
    "  export MAPS    write the maps as a glTF 2.0 asset (docs/export.md)\n"
    "  report MAPS    write report.html and viewer.html beside the maps (docs/report.md)\n"
    "  rig CONFIG     check the rings' phi0, sense and theta_i against a pin's shadow\n"
    "\n"
    "`svbrdf COMMAND --help` describes each command; docs/config.md every config key.\n";

static const char usage_devices[] =
    "usage: svbrdf devices\n"
    "\n"
    "Lists every OpenCL device of every platform with its index (for --device),\n"
    "type, compute units, memory and OpenCL C version, then the platforms that\n"
    "show no device (a driver installed but not enabled, such as Mesa's rusticl\n"
    "without RUSTICL_ENABLE).\n";

static const char usage_fit[] =
    "usage: svbrdf fit CONFIG [--device SEL] [--out DIR] [--tile ROWS] [--set PATH=VALUE]...\n"
    "                  [--estimate-only] [--resume] [--dry-run] [--progress S] [--quiet]\n"
    "\n"
    "Fits the capture described by the JSON run configuration CONFIG (docs/config.md,\n"
    "docs/fit.md) and writes the maps and maps.json into the output folder.\n"
    "\n"
    "  --device SEL      device index, type (cpu, gpu, accelerator) or name substring;\n"
    "                    SEL,SEL,...: several devices sharing every band\n"
    "  --out DIR         output folder (relative to the current folder)\n"
    "  --tile ROWS       rows per band streamed through the device\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced, as JSON or else as a\n"
    "                    string: --set fit.loops=3 --set rings[1].theta_i=60\n"
    "                    --set distribution=beckmann (docs/config.md); repeatable\n"
    "  --estimate-only   stop after the Fourier estimates (fast; no LM refinement)\n"
    "  --resume          finish a run that was interrupted, with the same options;\n"
    "                    the outputs equal those of an uninterrupted run\n"
    "  --dry-run         check the configuration, every input's header, the output\n"
    "                    folder, the device and its kernels, print the plan (bands,\n"
    "                    memory), and stop: nothing is fitted, nothing written\n"
    "  --progress S      where stderr is not a terminal (a log), a progress line\n"
    "                    at most every S seconds (default 30; 0: none); on a\n"
    "                    terminal one line, rewritten after every band\n"
    "  --quiet           no progress or summary on stderr\n";

static const char usage_inspect[] =
    "usage: svbrdf inspect CONFIG [--set PATH=VALUE]... [--json] [--progress S] [--quiet]\n"
    "\n"
    "Reads every image of the capture of the fit configuration CONFIG once, as\n"
    "fit reads it (region, exposures; not registered), and prints per\n"
    "image its ring and light azimuth, its mean linear value, the fractions of\n"
    "saturated, dark and transparent samples and its largest code, then warns\n"
    "of highlights clipped below saturation_level (docs/inputs.md, \"Inspecting\n"
    "a capture\"). No device, nothing written. Exit 1 where fit would refuse\n"
    "the capture (a dark or saturated frame, an unreadable image), after the\n"
    "table.\n"
    "\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced (as for fit)\n"
    "  --json            one JSON object on stdout instead of the table\n"
    "  --progress S      where stderr is not a terminal, a progress line at most\n"
    "                    every S seconds (default 30; 0: none), as for fit\n"
    "  --quiet           no progress on stderr\n";

static const char usage_align[] =
    "usage: svbrdf align CONFIG [--out DIR] [--set PATH=VALUE]... [--quiet]\n"
    "\n"
    "Registers every image of the capture of the fit configuration CONFIG to its\n"
    "reference image with OpenCV's ECC (the \"align\" settings, docs/inputs.md;\n"
    "euclidean by default) and writes warps.json into the output folder: per\n"
    "image the 3x3 warp, the correlation reached and whether it converged.\n"
    "A near lamp's light (flat_field's cards, or light_distance) is made even\n"
    "over the images first, so that ECC matches the texture, not its slope.\n"
    "`svbrdf fit` does the same first when the configuration has \"align\".\n"
    "\n"
    "  --out DIR      output folder (relative to the current folder)\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced (as for fit)\n"
    "  --quiet        no progress on stderr\n";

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

static int cmd_render(int argc, char **argv)
{
    sv_render_opts o;
    const char *sets[SV_MAX_SETS];
    int have_light = 0, nsets = 0;
    memset(&o, 0, sizeof o);
    o.scale = 1.0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage_render, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--srgb")) {
            o.srgb = 1;
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (add_set("render", sets, &nsets, argv[++i]))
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
            fprintf(stderr, "svbrdf render: unexpected argument '%s'\n%s", a, usage_render);
            return 2;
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
    if (sv_run_render(&o)) {
        fprintf(stderr, "svbrdf render: %s\n", sv_error_message());
        return 1;
    }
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

static int cmd_export(int argc, char **argv)
{
    sv_export_opts o;
    memset(&o, 0, sizeof o);
    o.size = 1.0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage_export, &finished)) {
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
            fprintf(stderr, "svbrdf export: unexpected argument '%s'\n%s", a, usage_export);
            return 2;
        } else {
            o.maps_dir = a;
        }
    }
    if (!o.maps_dir || !o.gltf) {
        fprintf(stderr, "svbrdf export: give MAPS_DIR and --gltf OUT.gltf\n%s", usage_export);
        return 2;
    }
    if (sv_run_export(&o)) {
        fprintf(stderr, "svbrdf export: %s\n", sv_error_message());
        return 1;
    }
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

static int cmd_report(int argc, char **argv)
{
    sv_report_opts o;
    const char *sets[SV_MAX_SETS];
    int nsets = 0;
    memset(&o, 0, sizeof o);
    o.max_side = SV_REPORT_MAX_SIDE;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage_report, &finished)) {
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
            if (add_set("report", sets, &nsets, argv[++i]))
                return 2;
        } else if (a[0] == '-' || o.maps_dir) {
            fprintf(stderr, "svbrdf report: unexpected argument '%s'\n%s", a, usage_report);
            return 2;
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
    if (sv_run_report(&o)) {
        fprintf(stderr, "svbrdf report: %s\n", sv_error_message());
        return 1;
    }
    return 0;
}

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

static int cmd_rig(int argc, char **argv)
{
    sv_rig_opts o = {NULL, -1, -1, 0, 5, 15, 3, NULL, 0};
    const char *sets[SV_MAX_SETS];
    int pin = 0, nsets = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage_rig, &finished)) {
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
            if (add_set("rig", sets, &nsets, argv[++i]))
                return 2;
        } else if (!strcmp(a, "--tolerance") && i + 1 < argc) {
            if (parse_number(argv[++i], &o.tolerance) || o.tolerance <= 0 || o.tolerance > 90) {
                fprintf(stderr, "svbrdf rig: --tolerance needs degrees in (0, 90], not '%s'\n", argv[i]);
                return 2;
            }
        } else if (a[0] == '-' || o.config) {
            fprintf(stderr, "svbrdf rig: unexpected argument '%s'\n%s", a, usage_rig);
            return 2;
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
    if (rc < 0) {
        fprintf(stderr, "svbrdf rig: %s\n", sv_error_message());
        return 1;
    }
    if (rc > 0)
        fprintf(stderr, "svbrdf rig: %s: the rings disagree with the pin's shadows (the lines above): fix "
                "phi0, sense or theta_i (docs/capture.md)\n", o.config);
    return rc;
}

static const char usage_synth[] =
    "usage: svbrdf synth CONFIG [--device SEL] [--out DIR] [--tile ROWS] [--set PATH=VALUE]...\n"
    "                    [--progress S] [--quiet]\n"
    "\n"
    "Renders a synthetic capture from a procedural scene (docs/synth.md): the PNG\n"
    "images, the ground-truth maps under truth/, and fit.json to fit it.\n"
    "\n"
    "  --device SEL   device index, type (cpu, gpu, accelerator) or name substring\n"
    "  --out DIR      output folder (relative to the current folder)\n"
    "  --tile ROWS    rows per band\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced, as JSON or else as a\n"
    "                 string: --set seed=7 --set noise.relative=0.02; repeatable\n"
    "  --progress S   where stderr is not a terminal, a progress line at most\n"
    "                 every S seconds (default 30; 0: none), as for fit\n"
    "  --quiet        no progress on stderr\n";

/* Platforms installed without a device to show, on OUT: named, so that a
 * driver left disabled is not taken for a driver missing. */
static void idle_platforms_hint(FILE *out, const char *idle)
{
    if (!idle[0])
        return;
    fprintf(out, "platforms without a device: %s\n", idle);
    if (strstr(idle, "rusticl") && !getenv("RUSTICL_ENABLE"))
        fprintf(out, "   (Mesa's rusticl lists devices only where RUSTICL_ENABLE names its drivers: "
                     "RUSTICL_ENABLE=llvmpipe svbrdf devices)\n");
}

static int cmd_devices(int argc, char **argv)
{
    sv_cl_device_info *list = NULL;
    int n = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage_devices, stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--version")) {
            version();
            return 0;
        }
        fprintf(stderr, "svbrdf devices: unknown argument '%s'\n%s", argv[i], usage_devices);
        return 2;
    }
    if (sv_cl_list(&list, &n)) {
        fprintf(stderr, "svbrdf devices: %s\n", sv_error_message());
        return 1;
    }
    char idle[512];
    sv_cl_idle_platforms(idle, sizeof idle);
    if (n == 0) {
        fprintf(stderr, "svbrdf devices: no OpenCL device found: install an OpenCL driver "
                        "(Debian: pocl-opencl-icd) and check `clinfo -l`\n");
        idle_platforms_hint(stderr, idle);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        const sv_cl_device_info *d = &list[i];
        printf("%d: %s\n", d->index, d->name);
        printf("   platform: %s (%s)\n", d->platform_name, d->platform_version);
        printf("   type: %s, compute units: %u, memory: %.0f MiB (largest allocation %.0f MiB)\n",
               sv_cl_type_name(d->type), d->compute_units, d->global_mem / 1048576.0,
               d->max_alloc / 1048576.0);
        printf("   %s, driver %s, double: %s\n", d->c_version, d->driver,
               d->has_double ? "yes" : "no");
    }
    free(list);
    idle_platforms_hint(stdout, idle);
    return 0;
}

/* Common parsing of CONFIG and the overrides. Returns the config path or
 * NULL after printing help or an error (*status set). */
static const char *parse_run_args(int argc, char **argv, const char *cmd, const char *usage,
                                  sv_overrides *ov, int *status)
{
    const char *config = NULL;
    memset(ov, 0, sizeof *ov);
    *status = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage, &finished)) {
            if (finished)
                return NULL;
            continue;
        }
        if (!strcmp(a, "--estimate-only") && !strcmp(cmd, "fit")) {
            ov->estimate_only = 1;
            continue;
        }
        if (!strcmp(a, "--resume") && !strcmp(cmd, "fit")) {
            ov->resume = 1;
            continue;
        }
        if (!strcmp(a, "--dry-run") && !strcmp(cmd, "fit")) {
            ov->dry_run = 1;
            continue;
        }
        if (!strcmp(a, "--progress") && (!strcmp(cmd, "fit") || !strcmp(cmd, "synth") || !strcmp(cmd, "inspect"))) {
            char *end;
            double s;
            if (i + 1 >= argc) {
                fprintf(stderr, "svbrdf %s: --progress needs a value\n", cmd);
                *status = 2;
                return NULL;
            }
            s = strtod(argv[i + 1], &end);
            if (end == argv[i + 1] || *end || !(s >= 0) || s > 1e6) {
                fprintf(stderr, "svbrdf %s: --progress: '%s' is not a number of seconds in [0, 1e6]\n", cmd,
                        argv[i + 1]);
                *status = 2;
                return NULL;
            }
            sv_progress_every = s;
            i++;
            continue;
        }
        if (!strcmp(a, "--json") && !strcmp(cmd, "inspect")) {
            ov->json = 1;
            continue;
        }
        if (!strcmp(a, "--device") || !strcmp(a, "--out") || !strcmp(a, "--tile") || !strcmp(a, "--set")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "svbrdf %s: %s needs a value\n", cmd, a);
                *status = 2;
                return NULL;
            }
            if (!strcmp(a, "--set")) {
                if ((*status = add_set(cmd, ov->sets, &ov->nsets, argv[++i])))
                    return NULL;
            } else if (!strcmp(a, "--device")) {
                ov->device = argv[++i];
            } else if (!strcmp(a, "--out")) {
                ov->out = argv[++i];
            } else {
                char *end;
                long v = strtol(argv[++i], &end, 10);
                if (*end || v < 1 || v > 65536) {
                    fprintf(stderr, "svbrdf %s: --tile: '%s' is not a number of rows in [1, 65536]\n",
                            cmd, argv[i]);
                    *status = 2;
                    return NULL;
                }
                ov->tile_rows = (int)v;
            }
            continue;
        }
        if (a[0] == '-') {
            fprintf(stderr, "svbrdf %s: unknown option '%s'\n%s", cmd, a, usage);
            *status = 2;
            return NULL;
        }
        if (config) {
            fprintf(stderr, "svbrdf %s: one CONFIG expected, got '%s' and '%s'\n", cmd, config, a);
            *status = 2;
            return NULL;
        }
        config = a;
    }
    if (!config) {
        fprintf(stderr, "svbrdf %s: missing CONFIG\n%s", cmd, usage);
        *status = 2;
    }
    return config;
}

static int cmd_fit(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc;
    const char *file = parse_run_args(argc, argv, "fit", usage_fit, &ov, &status);
    if (!file)
        return status;
    if (sv_fit_config_load(file, &ov, &cfg)) {
        fprintf(stderr, "svbrdf fit: %s\n", sv_error_message());
        return 1;
    }
    rc = sv_run_fit(&cfg);
    if (rc)
        fprintf(stderr, "svbrdf fit: %s\n", sv_error_message());
    if (!rc && cfg.output.report && !cfg.dry_run) {
        /* the report reads the capture again for its chosen pixels' samples */
        sv_report_opts ro;
        memset(&ro, 0, sizeof ro);
        ro.maps_dir = cfg.output.folder;
        ro.capture = file;
        ro.sets = (const char *const *)cfg.sets;   /* the capture as this run read it */
        ro.nsets = cfg.nsets;
        ro.max_side = SV_REPORT_MAX_SIDE;
        if ((rc = sv_run_report(&ro)))
            fprintf(stderr, "svbrdf fit: the maps are complete; the report failed: %s\n", sv_error_message());
    }
    sv_fit_config_free(&cfg);
    return rc ? 1 : 0;
}

static int cmd_inspect(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc;
    const char *file = parse_run_args(argc, argv, "inspect", usage_inspect, &ov, &status);
    if (!file)
        return status;
    if (ov.device || ov.out || ov.tile_rows) {
        fprintf(stderr, "svbrdf inspect: --device, --out and --tile are fit's: inspect reads on the host "
                        "and writes nothing\n%s", usage_inspect);
        return 2;
    }
    if (sv_fit_config_load(file, &ov, &cfg)) {
        fprintf(stderr, "svbrdf inspect: %s\n", sv_error_message());
        return 1;
    }
    rc = sv_run_inspect(&cfg, ov.json);
    if (rc)
        fprintf(stderr, "svbrdf inspect: %s\n", sv_error_message());
    sv_fit_config_free(&cfg);
    return rc ? 1 : 0;
}

static int cmd_align(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc = 1;
    char path[4096], *text = NULL;
    sv_warp *warps = NULL;
    sv_flat_field field = {0};   /* the light the images are evened by, where measured */
    const char *file = parse_run_args(argc, argv, "align", usage_align, &ov, &status);
    if (!file)
        return status;
    if (sv_fit_config_load(file, &ov, &cfg)) {
        fprintf(stderr, "svbrdf align: %s\n", sv_error_message());
        return 1;
    }
    if (!cfg.align.enabled) {   /* the defaults: euclidean to the first photograph */
        cfg.align.enabled = 1;
        cfg.align.reference = sv_first_input(&cfg);
    }
    if (!(warps = calloc((size_t)cfg.ninputs, sizeof *warps))) {
        sv_error("out of memory");
    } else if ((cfg.flat_field.n == 0 || sv_flat_field_measure(&cfg, &field) == 0) &&
               sv_make_output_dir(cfg.output.folder) == 0 && sv_align_estimate(&cfg, &field, warps) == 0 &&
               (text = sv_align_json(&cfg, warps)) &&
               sv_write_file_atomic(sv_join(path, sizeof path, cfg.output.folder, "warps.json"),
                                    text) == 0) {
        printf("warps written to %s\n", path);
        rc = 0;
    }
    if (rc)
        fprintf(stderr, "svbrdf align: %s\n", sv_error_message());
    free(text);
    free(warps);
    sv_flat_field_free(&field);
    sv_fit_config_free(&cfg);
    return rc;
}

static const char usage_compare[] =
    "usage: svbrdf compare CONFIG --devices A,B [--out DIR] [--estimate-only]\n"
    "                      [--set PATH=VALUE]... [--max-outside F] [--quiet]\n"
    "       svbrdf compare --maps DIR_A DIR_B [--max-outside F]\n"
    "\n"
    "Fits the capture of CONFIG on device A and on device B (index, type or\n"
    "name substring, as for --device) into DIR/a and DIR/b (default\n"
    "compare/ beside the maps folder), then compares every map: median, p99\n"
    "and largest difference and the fraction of values outside the tolerance\n"
    "(docs/compare.md).  Exit 0 when no map has more than F (default 0.01)\n"
    "of its values outside, 1 when one has.  With --maps, two folders of maps\n"
    "made elsewhere (say a GPU's and PoCL's) are compared, nothing is fitted.\n"
    "--set PATH=VALUE gives or replaces a key of CONFIG for both fits, as for fit.\n";

/* Compares two folders of maps and says so: exit status 0 agree, 1 differ or error. */
static int compare_report(const char *a, const char *b, double max_outside)
{
    int rc = sv_compare_maps(a, b, max_outside);
    if (rc < 0)
        fprintf(stderr, "svbrdf compare: %s\n", sv_error_message());
    else
        printf("compare: %s (at most %g of a map's values outside its tolerance)\n",
               rc ? "the maps differ" : "the maps agree", max_outside);
    return rc < 0 ? 1 : rc;
}

static int cmd_compare(int argc, char **argv)
{
    const char *config = NULL, *devices = NULL, *out = NULL, *maps[2] = {NULL, NULL};
    double max_outside = 0.01;
    sv_overrides shared = {0};   /* --estimate-only and --set: both fits'; the device differs */
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (shared_option(a, usage_compare, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--estimate-only")) {
            shared.estimate_only = 1;
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (add_set("compare", shared.sets, &shared.nsets, argv[++i]))
                return 2;
        } else if (!strcmp(a, "--maps") && i + 2 < argc) {
            maps[0] = argv[++i];
            maps[1] = argv[++i];
        } else if ((!strcmp(a, "--devices") || !strcmp(a, "--out") || !strcmp(a, "--max-outside")) &&
                   i + 1 < argc) {
            const char *v = argv[++i];
            if (!strcmp(a, "--devices"))
                devices = v;
            else if (!strcmp(a, "--out"))
                out = v;
            else
                max_outside = atof(v);
        } else if (a[0] == '-' || config) {
            fprintf(stderr, "svbrdf compare: unexpected argument '%s'\n%s", a, usage_compare);
            return 2;
        } else {
            config = a;
        }
    }
    if (maps[0] && !config)
        return compare_report(maps[0], maps[1], max_outside);
    const char *comma = devices ? strchr(devices, ',') : NULL;
    if (!config || !comma || comma == devices || !comma[1]) {
        fprintf(stderr, "svbrdf compare: give CONFIG and --devices A,B\n%s", usage_compare);
        return 2;
    }
    char dev[2][256], dirs[2][4096];
    snprintf(dev[0], sizeof dev[0], "%.*s", (int)(comma - devices), devices);
    snprintf(dev[1], sizeof dev[1], "%s", comma + 1);
    for (int r = 0; r < 2; r++) {
        sv_overrides ov = shared;
        sv_fit_config cfg;
        ov.device = dev[r];
        if (sv_fit_config_load(config, &ov, &cfg)) {
            fprintf(stderr, "svbrdf compare: %s\n", sv_error_message());
            return 1;
        }
        if (out)
            snprintf(dirs[r], sizeof dirs[r], "%s/%c", out, 'a' + r);
        else
            snprintf(dirs[r], sizeof dirs[r], "%s-compare/%c", cfg.output.folder, 'a' + r);
        free(cfg.output.folder);
        cfg.output.folder = strdup(dirs[r]);
        sv_info("compare: fit %d on device '%s' into %s\n", r + 1, dev[r], dirs[r]);
        int rc = cfg.output.folder ? sv_run_fit(&cfg) : sv_error("out of memory");
        sv_fit_config_free(&cfg);
        if (rc) {
            fprintf(stderr, "svbrdf compare: device '%s': %s\n", dev[r], sv_error_message());
            return 1;
        }
    }
    return compare_report(dirs[0], dirs[1], max_outside);
}

static int cmd_synth(int argc, char **argv)
{
    sv_overrides ov;
    sv_synth_config cfg;
    int status, rc;
    const char *file = parse_run_args(argc, argv, "synth", usage_synth, &ov, &status);
    if (!file)
        return status;
    if (sv_synth_config_load(file, &ov, &cfg)) {
        fprintf(stderr, "svbrdf synth: %s\n", sv_error_message());
        return 1;
    }
    rc = sv_run_synth(&cfg);
    if (rc)
        fprintf(stderr, "svbrdf synth: %s\n", sv_error_message());
    sv_synth_config_free(&cfg);
    return rc ? 1 : 0;
}

static int run_command(int argc, char **argv);

int main(int argc, char **argv)
{
    sv_mpi mpi;
    int rc;
    /* a file-size limit (ulimit -f) or a quota should fail a write with
     * EFBIG and a message, not kill the run by SIGXFSZ */
    signal(SIGXFSZ, SIG_IGN);
    if (sv_mpi_init(&argc, &argv, &mpi)) {
        fprintf(stderr, "svbrdf: %s\n", sv_error_message());
        return 1;
    }
    if (mpi.size > 1) {
        /* several processes share a fit's bands; any other command would
         * run K times over the same files */
        if (argc < 2 || strcmp(argv[1], "fit")) {
            if (mpi.rank == 0)
                fprintf(stderr, "svbrdf: under mpirun only `svbrdf fit` runs (%d processes)\n", mpi.size);
            sv_mpi_finalize();
            return 2;
        }
        if (mpi.rank > 0)
            sv_quiet = 1;   /* rank 0 reports; the others speak only of errors */
    }
    rc = run_command(argc, argv);
    if (rc && mpi.size > 1)
        sv_mpi_abort(rc);   /* the other ranks would wait for this one forever */
    sv_mpi_finalize();
    return rc;
}

static int run_command(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage_main, stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_main, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        version();
        return 0;
    }
    if (!strcmp(argv[1], "devices"))
        return cmd_devices(argc, argv);
    if (!strcmp(argv[1], "fit"))
        return cmd_fit(argc, argv);
    if (!strcmp(argv[1], "synth"))
        return cmd_synth(argc, argv);
    if (!strcmp(argv[1], "align"))
        return cmd_align(argc, argv);
    if (!strcmp(argv[1], "inspect"))
        return cmd_inspect(argc, argv);
    if (!strcmp(argv[1], "render"))
        return cmd_render(argc, argv);
    if (!strcmp(argv[1], "compare"))
        return cmd_compare(argc, argv);
    if (!strcmp(argv[1], "export"))
        return cmd_export(argc, argv);
    if (!strcmp(argv[1], "report"))
        return cmd_report(argc, argv);
    if (!strcmp(argv[1], "rig"))
        return cmd_rig(argc, argv);
    fprintf(stderr, "svbrdf: unknown command '%s'\n%s", argv[1], usage_main);
    return 2;
}
