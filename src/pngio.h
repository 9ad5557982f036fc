/* pngio.h: libpng read and write, one row at a time (never a whole image).
 * Readers take 8- and 16-bit gray or RGB, with or without alpha, not
 * interlaced; rows come back as native uint16 codes of the colour channels
 * (a pixel not fully opaque reads as the largest code: masked).  Writers write under "<path>.partial" and rename to
 * <path> on sv_png_finish, so a file under its final name is always whole. */
#ifndef SV_PNGIO_H
#define SV_PNGIO_H

#include <stdint.h>

typedef struct sv_png_reader sv_png_reader;
typedef struct sv_png_writer sv_png_writer;

sv_png_reader *sv_png_open(const char *path);
void sv_png_dims(const sv_png_reader *r, int *width, int *height, int *channels, int *bits);
/* Next row: width * channels codes. */
int sv_png_read_row(sv_png_reader *r, uint16_t *row);
/* The code that the colour channels of a pixel not fully opaque read as
 * (default: the largest code). */
void sv_png_set_transparent(sv_png_reader *r, int code);
void sv_png_close(sv_png_reader *r);

sv_png_writer *sv_png_create(const char *path, int width, int height, int channels, int bits);
int sv_png_write_row(sv_png_writer *w, const uint16_t *row);
/* Completes the file and renames it; fails if rows are missing. Frees w. */
int sv_png_finish(sv_png_writer *w);
/* Removes the partial file. Frees w; NULL is fine. */
void sv_png_abort(sv_png_writer *w);

#endif
