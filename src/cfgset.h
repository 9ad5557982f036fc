/* cfgset.h: `--set PATH=VALUE` on the command line, a key of the run
 * configuration given or replaced before it is read (docs/config.md,
 * "Overriding keys"), so that a script can vary one setting without
 * writing a configuration for each run. */
#ifndef SV_CFGSET_H
#define SV_CFGSET_H

#include <cjson/cJSON.h>

/* Applies each of SETS (N strings "PATH=VALUE") to ROOT in order. PATH:
 * keys joined by '.', each optionally followed by [INDEX]s
 * ("fit.loops", "rings[1].theta_i", "output.formats[0]"); objects on the
 * way are made where missing, an index must be inside its array or one
 * past its end (which appends). VALUE: JSON ("3", "[\"exr\"]", "true",
 * "\"x\""), or else taken as a string ("beckmann", "out/run2"). 0, or -1
 * with a message naming the setting. */
int sv_cfgset_apply(cJSON *root, const char *const *sets, int n);

#endif
