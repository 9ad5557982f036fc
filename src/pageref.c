/* pageref.c: "file.tif[page=N]" names, split and made. */
#include "pageref.h"
#include "msg.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char suffix[] = "[page=";

int sv_page_ref_split(const char *ref, char *path, size_t size, int *page)
{
    const char *open = NULL;
    /* the last "[page=" in the name: a folder may hold brackets too */
    for (const char *s = strstr(ref, suffix); s; s = strstr(s + 1, suffix))
        open = s;
    *page = -1;
    size_t len = strlen(ref);
    /* a page reference ends the name: "[page=" elsewhere is part of a name */
    if (open && (len == 0 || ref[len - 1] != ']'))
        open = NULL;
    if (!open) {
        if (strlen(ref) >= size)
            return sv_error("'%s': name too long", ref);
        memcpy(path, ref, strlen(ref) + 1);
        return 0;
    }
    const char *digits = open + sizeof suffix - 1, *d = digits;
    long n = 0;
    while (*d >= '0' && *d <= '9' && n <= SV_PAGE_MAX)
        n = n * 10 + (*d++ - '0');
    if (d == digits || *d != ']' || d[1] != '\0' || n > SV_PAGE_MAX)
        return sv_error("'%s': a page is named as NAME[page=N], N a whole number from 0 to %d, at the "
                        "end of the name", ref, SV_PAGE_MAX);
    if ((size_t)(open - ref) >= size)
        return sv_error("'%s': name too long", ref);
    if (open == ref)
        return sv_error("'%s': no file name before [page=N]", ref);
    memcpy(path, ref, (size_t)(open - ref));
    path[open - ref] = '\0';
    *page = (int)n;
    return 0;
}

char *sv_page_ref_make(const char *path, int page)
{
    size_t n = strlen(path) + sizeof suffix + 16;
    char *s = malloc(n);
    if (!s) {
        sv_error("out of memory");
        return NULL;
    }
    snprintf(s, n, "%s%s%d]", path, suffix, page);
    return s;
}
