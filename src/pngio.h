/* pngio.h: libpng read and write, one row at a time.
 * Readers take every PNG layout: gray or RGB of 8 or 16 bits with or without
 * alpha are streamed by rows; palettes read as 8-bit RGB, gray of 1-4 bits
 * as 8-bit gray, a tRNS colour key as alpha; an interlaced image is decoded
 * whole on the first read (the one case a PNG sits in memory).  Rows come
 * back as native uint16 codes of the colour channels, opacity apart.
 * Writers write under "<path>.partial" and rename to <path> on
 * sv_png_finish, so a file under its final name is always whole. */
#ifndef SV_PNGIO_H
#define SV_PNGIO_H

#include <stddef.h>
#include <stdint.h>

typedef struct sv_png_reader sv_png_reader;
typedef struct sv_png_writer sv_png_writer;

sv_png_reader *sv_png_open(const char *path);
void sv_png_dims(const sv_png_reader *r, int *width, int *height, int *channels, int *bits);
/* Next row: width * channels codes. */
int sv_png_read_row(sv_png_reader *r, uint16_t *row);
/* Of the row last read, 1 per pixel where it is fully opaque (alpha at its
 * largest code), 0 elsewhere; NULL when the image has no alpha. */
const uint8_t *sv_png_opacity(const sv_png_reader *r);
/* What the reader will hold of the image at once beyond a row: an
 * interlaced image's bytes, 0 for one streamed. */
size_t sv_png_whole_bytes(const sv_png_reader *r);
/* The encoding the file's chunks name (sRGB, or gAMA near 1/2.2 or 1),
 * and the chunk in words ("its sRGB chunk"); the rows are not changed. */
enum { SV_PNG_DECLARES_NOTHING = 0, SV_PNG_DECLARES_LINEAR, SV_PNG_DECLARES_SRGB };
int sv_png_declares(const sv_png_reader *r, const char **chunk);
void sv_png_close(sv_png_reader *r);

sv_png_writer *sv_png_create(const char *path, int width, int height, int channels, int bits);
int sv_png_write_row(sv_png_writer *w, const uint16_t *row);
/* Completes the file and renames it; fails if rows are missing. Frees w. */
int sv_png_finish(sv_png_writer *w);
/* Removes the partial file. Frees w; NULL is fine. */
void sv_png_abort(sv_png_writer *w);

#endif
