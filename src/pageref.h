/* pageref.h: a capture input that is one page of a multi-page TIFF (a
 * stack, as ImageJ/Fiji and many capture rigs save one), named
 * "stack.tif[page=N]": the form libvips uses. N counts from 0 and counts
 * full-resolution images only, so thumbnails chained between the pages
 * are skipped. The config's {"stack": FILE} form writes these names
 * (docs/inputs.md, "TIFF stacks"); every reader of an input takes them. */
#ifndef SV_PAGEREF_H
#define SV_PAGEREF_H

#include <stddef.h>

/* Largest page a name may hold (the directories tiffhead.c follows). */
#define SV_PAGE_MAX 1023

/* Splits REF into the file's name (PATH, SIZE bytes) and its page
 * (*PAGE), or *PAGE = -1 where REF names no page (PATH is REF then). A
 * name ending in "]" whose last "[page=" opens that bracket is always read
 * as a page reference. 0, or -1 with a message (a malformed or too large
 * page, a name too long). */
int sv_page_ref_split(const char *ref, char *path, size_t size, int *page);

/* "PATH[page=N]", malloc'd; NULL with a message. */
char *sv_page_ref_make(const char *path, int page);

#endif
