/* cli.h: the svbrdf command line's parts (main.c dispatches to the
 * commands; cli.c holds what their parsing shares).  Each sv_cmd_* takes
 * main's argc, argv (argv[1] the command) and returns the exit status:
 * 0, 1 for a run that failed (or a check that found what it looks for),
 * 2 for a usage error (docs/svbrdf.1.in, EXIT STATUS). */
#ifndef SV_CLI_H
#define SV_CLI_H

#include "config.h"

/* svbrdf --version's lines, on stdout */
void sv_cli_version(void);
/* --help, --version and --quiet, which every command takes: 1 when A is
 * one of them, with *FINISHED set when the command is to end there
 * (status 0; --help prints USAGE) */
int sv_cli_shared_option(const char *a, const char *usage, int *finished);
/* --set V taken into SETS (*N of them so far, at most SV_MAX_SETS): 0, or
 * 2 (the exit status) after a message naming CMD */
int sv_cli_add_set(const char *cmd, const char **sets, int *n, const char *v);
/* ARG refused by CMD ("" for the tool itself) as WHAT ("unknown option",
 * "unexpected argument", "unknown command"), naming the option or command
 * of USAGE that it likely misspells, then USAGE, on stderr: 2, the exit
 * status of a usage error */
int sv_cli_refuse(const char *cmd, const char *what, const char *arg, const char *usage);

/* "svbrdf CMD: " and the last error (src/msg.h) on stderr; 1, the exit
 * status of a command that failed on its input or its work. */
int sv_cli_failed(const char *cmd);
/* CONFIG and the overrides of a command that runs a configuration (fit,
 * synth, inspect, align, compare): the configuration's path, or NULL
 * after help or an error was printed (*STATUS set) */
const char *sv_cli_run_args(int argc, char **argv, const char *cmd, const char *usage,
                            sv_overrides *ov, int *status);

int sv_cmd_devices(int argc, char **argv);   /* cmd_devices.c */
int sv_cmd_fit(int argc, char **argv);       /* cmd_run.c */
int sv_cmd_inspect(int argc, char **argv);
int sv_cmd_align(int argc, char **argv);
int sv_cmd_compare(int argc, char **argv);
int sv_cmd_synth(int argc, char **argv);
int sv_cmd_render(int argc, char **argv);    /* cmd_maps.c */
int sv_cmd_export(int argc, char **argv);
int sv_cmd_report(int argc, char **argv);
int sv_cmd_rig(int argc, char **argv);       /* cmd_rig.c */

#endif
