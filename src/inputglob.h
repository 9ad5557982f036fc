/* inputglob.h: the files a shell-style pattern matches ("raw/IMG_*.TIF"), in
 * name order with runs of digits compared as numbers, so that a camera's
 * IMG_9.TIF comes before IMG_10.TIF (byte order would put it after). For
 * the config's {"glob": PATTERN} form (docs/config.md). */
#ifndef SV_INPUTGLOB_H
#define SV_INPUTGLOB_H

#include <stddef.h>

/* The regular files PATTERN matches (glob(3): *, ?, [...]; no ~ or {}),
 * sorted, into *NAMES (malloc'd, each malloc'd; sv_input_glob_free) and
 * their number into *COUNT, which may be 0. 0, or -1 with a message (a
 * folder that cannot be read, out of memory). */
int sv_input_glob(const char *pattern, char ***names, size_t *count);
void sv_input_glob_free(char **names, size_t count);

/* <0, 0, >0 as A sorts before, with or after B: bytes compared, except that
 * runs of digits compare by their value (then, at equal value, the run
 * with fewer leading zeros first). */
int sv_natural_compare(const char *a, const char *b);

#endif
