/* cli.c: what every svbrdf command's argument parsing shares (cli.h):
 * --help, --version and --quiet, --set, and the arguments of the commands
 * that run a configuration (fit, synth, inspect, align, compare). */
#include "cli.h"
#include "clrt.h"
#include "config.h"
#include "msg.h"
#include "progress.h"
#include "spell.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sv_cli_version(void)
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
int sv_cli_shared_option(const char *a, const char *usage, int *finished)
{
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
        fputs(usage, stdout);
        return *finished = 1;
    }
    if (!strcmp(a, "--version")) {
        sv_cli_version();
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
int sv_cli_add_set(const char *cmd, const char **sets, int *n, const char *v)
{
    if (*n == SV_MAX_SETS) {
        fprintf(stderr, "svbrdf %s: more than %d --set\n", cmd, SV_MAX_SETS);
        return 2;
    }
    sets[(*n)++] = v;
    return 0;
}

int sv_cli_failed(const char *cmd)
{
    fprintf(stderr, "svbrdf %s: %s\n", cmd, sv_error_message());
    return 1;
}

int sv_cli_refuse(const char *cmd, const char *what, const char *arg, const char *usage)
{
    char near[80] = "";
    if (arg[0] == '-') {   /* the command's options, and those every command takes */
        size_t n = strlen(usage) + 32;
        char *text = malloc(n);
        if (text) {
            snprintf(text, n, "%s --help --version --quiet", usage);
            sv_spell_option(arg, text, near, sizeof near);
            free(text);
        }
    } else if (!cmd[0] || !strcmp(cmd, "help")) {   /* a command: the words that start usage's lines of commands */
        char words[16][24];
        const char *choices[17];
        int k = 0;
        for (const char *l = usage; l && k < 16; l = strchr(l, '\n'), l = l ? l + 1 : NULL)
            if (sscanf(l, "  %23[a-z] ", words[k]) == 1 && l[2] != ' ')
                choices[k] = words[k], k++;
        choices[k] = NULL;
        const char *c = sv_spell_nearest(arg, choices);
        if (c)
            snprintf(near, sizeof near, "%s", c);
    }
    fprintf(stderr, "svbrdf%s%s: %s '%s'", cmd[0] ? " " : "", cmd, what, arg);
    if (near[0] && !strcmp(near, arg))   /* an option of the command's, refused where it ends the line */
        fprintf(stderr, " (it needs a value)");
    else if (near[0])
        fprintf(stderr, " (did you mean %s?)", near);
    fprintf(stderr, "\n%s", usage);
    return 2;
}

/* Common parsing of CONFIG and the overrides. Returns the config path or
 * NULL after printing help or an error (*status set). */
const char *sv_cli_run_args(int argc, char **argv, const char *cmd, const char *usage,
                            sv_overrides *ov, int *status)
{
    const char *config = NULL;
    memset(ov, 0, sizeof *ov);
    *status = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        int finished = 0;
        if (sv_cli_shared_option(a, usage, &finished)) {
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
        if (!strcmp(a, "--dry-run") && (!strcmp(cmd, "fit") || !strcmp(cmd, "synth"))) {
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
                if ((*status = sv_cli_add_set(cmd, ov->sets, &ov->nsets, argv[++i])))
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
            *status = sv_cli_refuse(cmd, "unknown option", a, usage);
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
