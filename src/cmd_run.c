/* cmd_run.c: the commands that run a configuration: svbrdf fit, inspect,
 * align, compare and synth (their --help texts and arguments). */
#include "cli.h"
#include "align.h"
#include "compare.h"
#include "config.h"
#include "fsutil.h"
#include "inspect.h"
#include "interrupt.h"
#include "msg.h"
#include "pipeline.h"
#include "report.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

int sv_cmd_fit(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc;
    const char *file = sv_cli_run_args(argc, argv, "fit", usage_fit, &ov, &status);
    if (!file)
        return status;
    if (sv_fit_config_load(file, &ov, &cfg))
        return sv_cli_failed("fit");
    rc = sv_run_fit(&cfg);
    if (rc)
        sv_cli_failed("fit");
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

int sv_cmd_inspect(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc;
    const char *file = sv_cli_run_args(argc, argv, "inspect", usage_inspect, &ov, &status);
    if (!file)
        return status;
    if (ov.device || ov.out || ov.tile_rows) {
        fprintf(stderr, "svbrdf inspect: --device, --out and --tile are fit's: inspect reads on the host "
                        "and writes nothing\n%s", usage_inspect);
        return 2;
    }
    if (sv_fit_config_load(file, &ov, &cfg))
        return sv_cli_failed("inspect");
    rc = sv_run_inspect(&cfg, ov.json);
    if (rc)
        sv_cli_failed("inspect");
    sv_fit_config_free(&cfg);
    return rc ? 1 : 0;
}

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

int sv_cmd_align(int argc, char **argv)
{
    sv_overrides ov;
    sv_fit_config cfg;
    int status, rc = 1;
    char path[4096], *text = NULL;
    sv_warp *warps = NULL;
    sv_flat_field field = {0};   /* the light the images are evened by, where measured */
    const char *file = sv_cli_run_args(argc, argv, "align", usage_align, &ov, &status);
    if (!file)
        return status;
    if (sv_fit_config_load(file, &ov, &cfg))
        return sv_cli_failed("align");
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
        char shown[PATH_MAX];   /* as fit's "maps written to" names its folder */
        printf("warps written to %s\n", sv_shown_path(shown, sizeof shown, path));
        rc = 0;
    }
    if (rc)
        sv_cli_failed("align");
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
        sv_cli_failed("compare");
    else
        printf("compare: %s (at most %g of a map's values outside its tolerance)\n",
               rc ? "the maps differ" : "the maps agree", max_outside);
    return rc < 0 ? 1 : rc;
}

int sv_cmd_compare(int argc, char **argv)
{
    const char *config = NULL, *devices = NULL, *out = NULL, *maps[2] = {NULL, NULL};
    double max_outside = 0.01;
    sv_overrides shared = {0};   /* --estimate-only and --set: both fits'; the device differs */
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage_compare, &finished)) {
            if (finished)
                return 0;
        } else if (!strcmp(a, "--estimate-only")) {
            shared.estimate_only = 1;
        } else if (!strcmp(a, "--set") && i + 1 < argc) {
            if (sv_cli_add_set("compare", shared.sets, &shared.nsets, argv[++i]))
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
            return sv_cli_refuse("compare", "unexpected argument", a, usage_compare);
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
        if (sv_fit_config_load(config, &ov, &cfg))
            return sv_cli_failed("compare");
        if (out)
            snprintf(dirs[r], sizeof dirs[r], "%s/%c", out, 'a' + r);
        else
            snprintf(dirs[r], sizeof dirs[r], "%s-compare/%c", cfg.output.folder, 'a' + r);
        free(cfg.output.folder);
        cfg.output.folder = strdup(dirs[r]);
        cfg.unresumable = 1;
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

static const char usage_synth[] =
    "usage: svbrdf synth CONFIG [--device SEL] [--out DIR] [--tile ROWS] [--set PATH=VALUE]...\n"
    "                    [--dry-run] [--progress S] [--quiet]\n"
    "\n"
    "Renders a synthetic capture from a procedural scene (docs/synth.md): the PNG\n"
    "images, the ground-truth maps under truth/, and fit.json to fit it.\n"
    "\n"
    "  --device SEL   device index, type (cpu, gpu, accelerator) or name substring\n"
    "  --out DIR      output folder (relative to the current folder)\n"
    "  --tile ROWS    rows per band\n"
    "  --set PATH=VALUE  a key of CONFIG given or replaced, as JSON or else as a\n"
    "                 string: --set seed=7 --set noise.relative=0.02; repeatable\n"
    "  --dry-run      check the configuration, the output folder, the device and\n"
    "                 its kernels, print what would be written, and stop:\n"
    "                 nothing rendered, nothing written\n"
    "  --progress S   where stderr is not a terminal, a progress line at most\n"
    "                 every S seconds (default 30; 0: none), as for fit\n"
    "  --quiet        no progress on stderr\n";

int sv_cmd_synth(int argc, char **argv)
{
    sv_overrides ov;
    sv_synth_config cfg;
    int status, rc;
    const char *file = sv_cli_run_args(argc, argv, "synth", usage_synth, &ov, &status);
    if (!file)
        return status;
    if (sv_synth_config_load(file, &ov, &cfg))
        return sv_cli_failed("synth");
    rc = sv_run_synth(&cfg);
    if (rc)
        sv_cli_failed("synth");
    if (sv_interrupt_pending())   /* ended as the signal would have ended it, its files removed */
        sv_interrupt_end(sv_interrupt_pending());
    sv_synth_config_free(&cfg);
    return rc ? 1 : 0;
}
