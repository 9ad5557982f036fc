/* main.c: the svbrdf command line: the commands' dispatch, svbrdf help,
 * and MPI's start and end.  Each command's arguments are parsed in
 * cmd_run.c (fit, inspect, align, compare, synth), cmd_maps.c (render,
 * export, report), cmd_rig.c (rig) and cmd_devices.c (devices), with what
 * they share in cli.c. */
#include "cli.h"
#include "mpisplit.h"
#include "msg.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    "`svbrdf COMMAND --help` (or `svbrdf help COMMAND`) describes each command;\n"
    "docs/config.md every config key.\n";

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

/* Every command, by the name that runs it. */
static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
} commands[] = {
    {"devices", sv_cmd_devices}, {"fit", sv_cmd_fit},         {"synth", sv_cmd_synth},
    {"align", sv_cmd_align},     {"inspect", sv_cmd_inspect}, {"render", sv_cmd_render},
    {"compare", sv_cmd_compare}, {"export", sv_cmd_export},   {"report", sv_cmd_report},
    {"rig", sv_cmd_rig},
};

static int (*find_command(const char *name))(int, char **)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(commands[i].name, name))
            return commands[i].run;
    return NULL;
}

/* svbrdf help [COMMAND]: the tool's usage, or COMMAND's own --help, as
 * git's and many tools' "help" word gives it */
static int run_help(int argc, char **argv)
{
    int (*run)(int, char **);
    if (argc < 3) {
        fputs(usage_main, stdout);
        return 0;
    }
    if (argc > 3) {
        fprintf(stderr, "svbrdf help: one command expected, got '%s' and '%s'\n%s", argv[2], argv[3],
                usage_main);
        return 2;
    }
    if (!(run = find_command(argv[2])))
        return sv_cli_refuse("help", "unknown command", argv[2], usage_main);
    char *args[] = {argv[0], argv[2], "--help", NULL};
    return run(3, args);
}

static int run_command(int argc, char **argv)
{
    int (*run)(int, char **);
    if (argc < 2) {
        fputs(usage_main, stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(usage_main, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "help"))
        return run_help(argc, argv);
    if (!strcmp(argv[1], "--version")) {
        sv_cli_version();
        return 0;
    }
    if ((run = find_command(argv[1])))
        return run(argc, argv);
    return sv_cli_refuse("", "unknown command", argv[1], usage_main);
}
