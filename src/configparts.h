/* configparts.h: what the fit's (config.c) and synth's (synthconfig.c)
 * configuration parsers share; not part of config.h's interface.  Each
 * returns 0, or -1 with a message naming the JSON path that is wrong;
 * each definition's comment says more. */
#ifndef SV_CONFIGPARTS_H
#define SV_CONFIGPARTS_H

#include "config.h"

#include <cjson/cJSON.h>
#include <math.h>

#define DEG (M_PI / 180.0)

/* PATH relative to DIR (the configuration's folder) unless absolute:
 * a new string, or NULL out of memory */
char *sv_cfg_join_path(const char *dir, const char *path);

/* FILE parsed into *ROOT, with copies of its name and its folder */
int sv_cfg_load_root(const char *file, cJSON **root, char **file_out, char **dir_out);
/* OV's --set applied to ROOT before any check; copies kept in *SETS
 * (*NSETS of them) where SETS is not NULL */
int sv_cfg_apply_sets(const sv_overrides *ov, cJSON *root, char ***sets, int *nsets);

/* ROOT, read as COMMAND's ("fit" or "synth") configuration, is the other
 * command's (a synth configuration has "scene" and no "inputs", a fit
 * configuration "inputs"): -1 with a message naming the command to run,
 * before the first unknown key would be named instead; else 0 */
int sv_cfg_other_command(const cJSON *root, const char *command);

/* "device": one selection, or up to MAX of them (*N); --device's text */
int sv_cfg_parse_device(const cJSON *root, sv_device_sel *sels, int max, int *n);
int sv_cfg_parse_device_list(const char *text, sv_device_sel *sels, int max, int *n);
/* "rings", each with its azimuths and elevations */
int sv_cfg_parse_rings(const cJSON *root, sv_ring *rings, int *nrings);
/* "output" (folder DEF under DIR, or --out's CLI_OUT; IS_FIT: "report" too) */
int sv_cfg_parse_output(const cJSON *root, const char *dir, const char *def, const char *cli_out,
                        int is_fit, sv_output *out);
/* "tile.rows", or --tile's CLI_ROWS where not 0; DEF where neither */
int sv_cfg_parse_tile(const cJSON *root, int cli_rows, int def, int *rows);
/* "light_distance", "camera_distance" (image widths; 0: distant) and
 * "light_centre" (NaN: the images' centre; UNUSED: why it would not be
 * used, warned of) */
int sv_cfg_parse_light_distance(const cJSON *root, double *d);
int sv_cfg_parse_camera_distance(const cJSON *root, double *d);
int sv_cfg_parse_light_centre(const cJSON *root, const char *unused, double c[2]);

/* fit.precision and synth's precision: index 1 is double */
extern const char *const sv_cfg_precisions[];

/* A list of images as a configuration names them (inputs, flat_field.inputs):
 * resolved paths, and how a stack gave them (1, 2 where "count" or "first"
 * chose its pages). Owned by the configuration whether or not the parse
 * succeeded. */
typedef struct {
    char **names;
    int n, stack;
} sv_image_list;

/* IN (the value of KEY, not NULL) as files, {pattern, count, first},
 * {glob} or {stack} under DIR; a stack's pages default to the rings' TOTAL
 * (imagelist.c) */
int sv_cfg_parse_image_list(const cJSON *in, const char *key, int total, const char *dir, sv_image_list *out);

#endif
