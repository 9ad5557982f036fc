/* tiffread.h: TIFF read row by row through libtiff, as PNG is through
 * libpng: one strip (or one row of tiles) in memory at a time, where
 * OpenCV's decoder holds the whole image.  It takes the layouts of
 * photographs and of raw converters' output: gray or RGB, with or without
 * an alpha sample, 8- or 16-bit unsigned or 32-bit float samples,
 * interleaved or in planes, in strips or tiles, any compression libtiff
 * decodes, black or white at zero.  Other layouts (palette, YCbCr, CMYK,
 * bilevel, half or double floats, ...) it leaves to OpenCV. */
#ifndef SV_TIFFREAD_H
#define SV_TIFFREAD_H

#include <stddef.h>
#include <stdint.h>

typedef struct sv_tiff_reader sv_tiff_reader;

/* Opens the image of directory DIR (0: the first; a page's place in the
 * chain, src/tiffhead.h), whose directory starts at byte IFD of the file,
 * a BigTIFF where WIDE (sv_tiff_layout's ifd and wide; IFD 0: found by
 * walking the chain to DIR, as libtiff's TIFFSetDirectory does). 0 with *out open; 1 when the image's layout is
 * one this reader leaves to OpenCV (*out NULL, no message); -1 with a
 * message when the file is damaged or holds what no reader here takes
 * (signed samples). */
int sv_tiff_open(const char *path, int dir, uint64_t ifd, int wide, sv_tiff_reader **out);
/* bits: 8 or 16 (codes, sv_tiff_read_row) or 32 (float values,
 * sv_tiff_read_row_float); channels: 1 or 3, the alpha not counted. */
void sv_tiff_dims(const sv_tiff_reader *r, int *width, int *height, int *channels, int *bits);
int sv_tiff_read_row(sv_tiff_reader *r, uint16_t *row);
int sv_tiff_read_row_float(sv_tiff_reader *r, float *row);
/* The row last read: 1 where the alpha is full (maxval; 1 for floats);
 * NULL without alpha. */
const uint8_t *sv_tiff_opacity(const sv_tiff_reader *r);
/* Bytes held all run: the decoded strip or row of tiles and its buffers
 * (the whole image where the file is one strip). */
size_t sv_tiff_held_bytes(const sv_tiff_reader *r);
void sv_tiff_close(sv_tiff_reader *r);

#endif
