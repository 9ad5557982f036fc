/* msg.h: error messages.  A failing function returns -1 (or NULL) and leaves
 * one message that names what failed; callers may prefix context to it
 * ("inputs[3]: " ...).  The message is per thread, never shared. */
#ifndef SV_MSG_H
#define SV_MSG_H

#include <stdarg.h>

#if defined(__GNUC__)
#define SV_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SV_PRINTF(a, b)
#endif

/* Sets the message; always returns -1 so that `return sv_error(...)` works. */
int sv_error(const char *fmt, ...) SV_PRINTF(1, 2);
/* Puts "prefix" before the current message; returns -1. */
int sv_error_prefix(const char *fmt, ...) SV_PRINTF(1, 2);
const char *sv_error_message(void);
void sv_error_clear(void);

/* Informational lines go to stderr unless quiet. */
extern int sv_quiet;
void sv_info(const char *fmt, ...) SV_PRINTF(1, 2);
void sv_warn(const char *fmt, ...) SV_PRINTF(1, 2);

#endif
