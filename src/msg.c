/* msg.c: per-thread error message and progress output. */
#include "msg.h"

#include <stdio.h>
#include <string.h>

static _Thread_local char message[2048];
int sv_quiet = 0;

int sv_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    return -1;
}

int sv_error_prefix(const char *fmt, ...)
{
    char prefix[1024], old[sizeof message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, message, sizeof old);
    snprintf(message, sizeof message, "%s%s", prefix, old);
    return -1;
}

const char *sv_error_message(void) { return message[0] ? message : "unknown error"; }
void sv_error_clear(void) { message[0] = '\0'; }

void sv_info(const char *fmt, ...)
{
    va_list ap;
    if (sv_quiet)
        return;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}

void sv_warn(const char *fmt, ...)
{
    va_list ap;
    fputs("svbrdf: warning: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}
