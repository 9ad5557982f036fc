/* imgread.h: one capture image, read row by row whatever its format.
 * PNG is streamed through libpng and binary PPM/PGM by our own reader; with
 * OpenCV (configure default) other
 * formats that cv::imread reads (TIFF, PPM/PGM, JPEG, ...) are loaded whole
 * and served by rows (float ones, a raw converter's linear TIFF, as float
 * rows of bit depth 32, like OpenEXR's).  Codes are 8 or 16 bit, 1 or 3 channels; alpha is
 * kept apart (sv_image_opaque).  OpenEXR
 * images (float; channels R, G, B or Y, with or without A) are read by our
 * own reader, whole, and served by rows as linear values: their bit depth
 * reads 32. */
#ifndef SV_IMGREAD_H
#define SV_IMGREAD_H

#include <stddef.h>
#include <stdint.h>

#include "tiffhead.h"

typedef struct sv_image sv_image;

/* REF: a file's name, or "FILE[page=N]" for page N of a multi-page TIFF
 * (src/pageref.h). */
sv_image *sv_image_open(const char *ref);
void sv_image_dims(const sv_image *im, int *width, int *height, int *channels, int *bits);
int sv_image_read_row(sv_image *im, uint16_t *row);
/* The next row of a float (32-bit) image, channels interleaved R, G, B. */
int sv_image_read_row_float(sv_image *im, float *row);
/* Whether pixel x of the row last read (integer or float) is fully opaque:
 * 1 unless the image has alpha and it is below its largest code there (PNG,
 * OpenCV's four channels) or below 1 (OpenEXR's A). Colour codes are handed
 * out as stored whatever the opacity: what a pixel not opaque means (masked
 * sample, background) is the caller's. */
int sv_image_opaque(const sv_image *im, int x);
/* What the image holds in memory at once beyond a row: the whole decoded
 * image for OpenEXR, the formats OpenCV reads and an interlaced PNG; a
 * TIFF's strip or row of tiles (the whole image where it is one strip);
 * 0 for those streamed by rows (PNG, PPM/PGM/PAM). */
size_t sv_image_whole_bytes(const sv_image *im);
/* The encoding a PNG's chunks name (SV_PNG_DECLARES_*, src/pngio.h) and
 * the chunk in words; for a JPEG, sRGB (the format's use);
 * SV_PNG_DECLARES_NOTHING for every other format. */
int sv_image_declares(const sv_image *im, const char **chunk);
/* How many full-resolution images the file chains: a TIFF's pages beyond
 * its thumbnails (src/tiffhead.c); 1 for every other format. */
int sv_image_pages(const sv_image *im);
/* The page its name asked for ("[page=N]"), or -1. */
int sv_image_page(const sv_image *im);
void sv_image_close(sv_image *im);

/* The OpenCV side (cvio.cpp), present when HAVE_OPENCV. */
typedef struct sv_cv_image sv_cv_image;
/* TL: the TIFF header's layout when PATH is a TIFF whose header read
 * (src/tiffhead.c), for the layouts OpenCV misreads; else NULL. */
sv_cv_image *sv_cv_open(const char *path, const sv_tiff_layout *tl, int *width, int *height, int *channels,
                        int *bits);
int sv_cv_read_row(sv_cv_image *im, int y, uint16_t *row);
int sv_cv_read_row_float(sv_cv_image *im, int y, float *row);
/* The decoded image's bytes in memory. */
size_t sv_cv_bytes(const sv_cv_image *im);
/* Row y's opacity, 1 per pixel where fully opaque; NULL without alpha. */
const uint8_t *sv_cv_opacity(const sv_cv_image *im, int y);
void sv_cv_close(sv_cv_image *im);

#endif
