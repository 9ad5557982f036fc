/* spell.h: the word a user likely meant, for messages that refuse a
 * misspelt configuration key, command or option ("did you mean ...?"). */
#ifndef SV_SPELL_H
#define SV_SPELL_H

#include <stddef.h>

/* The one of CHOICES (NULL-terminated) that WORD likeliest misspells: the
 * nearest within two edits (an insertion, a deletion, a substitution or a
 * swap of neighbours; letters compared without case), one edit for each
 * three of its letters at most, where no other choice is as near; else
 * NULL. */
const char *sv_spell_nearest(const char *word, const char *const *choices);

/* The same among the options (--name) that TEXT (a command's --help)
 * names, copied into OUT (N bytes): OUT, or NULL where none is near. */
const char *sv_spell_option(const char *word, const char *text, char *out, size_t n);

/* The path PATH (not found) likeliest misspells, copied into OUT (N
 * bytes): each folder on its way and its file name as they are where they
 * exist, else the nearest name beside them ("../dmeo/captrue_00.png":
 * "../demo/capture_00.png"). OUT, or NULL where a part has none near, or
 * where the guess differs from PATH only in digits (another photograph of
 * a numbered series, not the one missing). */
const char *sv_spell_file(const char *path, char *out, size_t n);

/* The end of a message that refuses PATH, not opened for the errno ERR:
 * " (did you mean 'GUESS'?)" where ERR is ENOENT and sv_spell_file has a
 * guess, else "", copied into OUT (N bytes); OUT. */
const char *sv_spell_open_hint(const char *path, int err, char *out, size_t n);

#endif
