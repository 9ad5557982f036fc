/* jsonv.h: strict, typed reads from a cJSON tree.  Every error names the JSON
 * path of the offending value ("rings[1].theta_i: ...").  Absent keys take
 * the default; present keys must have the right type and range. */
#ifndef SV_JSONV_H
#define SV_JSONV_H

#include <cjson/cJSON.h>

#define SV_JPATH 256

/* "parent.key" (or "key" at the root) into buf. */
const char *sv_jpath(char *buf, const char *parent, const char *key);
/* "parent[i]" into buf. */
const char *sv_jpath_index(char *buf, const char *parent, int i);
/* What a JSON value is, for messages: "a string", "an array", ... */
const char *sv_jtype(const cJSON *v);

/* obj must be an object whose keys are all in the NULL-terminated list. */
int sv_jkeys(const cJSON *obj, const char *path, const char *const *allowed);

int sv_jnumber(const cJSON *obj, const char *path, const char *key, double def,
               double lo, double hi, double *out);
int sv_jint(const cJSON *obj, const char *path, const char *key, int def, int lo, int hi,
            int *out);
/* A string; *out is malloc'ed (or a copy of def, or NULL when def is NULL). */
int sv_jstring(const cJSON *obj, const char *path, const char *key, const char *def, char **out);
/* One of names[] (NULL-terminated); *out is its index. */
int sv_jenum(const cJSON *obj, const char *path, const char *key, const char *const *names,
             int def, int *out);
int sv_jbool(const cJSON *obj, const char *path, const char *key, int def, int *out);
/* A [lo, hi] pair of numbers within [min, max] with lo <= hi. */
int sv_jrange(const cJSON *obj, const char *path, const char *key, const double def[2],
              double min, double max, double out[2]);

/* Parses a whole file; errors give the line and column. *out is owned by the
 * caller (cJSON_Delete). */
int sv_jload(const char *file, cJSON **out);

#endif
