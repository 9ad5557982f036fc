/* tiffview.h: a TIFF opened through libtiff at one of its directories, as
 * if the file's header pointed there. libtiff 4.5 numbers the directory it
 * is sent to (TIFFSetDirectory, TIFFSetSubDirectory) by walking the chain
 * from the first, and a stack opens each of its pages: a 512-page stack
 * with thumbnails read a quarter of a million directory headers before its
 * first band.
 * Through this view the page is the file's first image, read where libtiff
 * opens a file, and nothing else of the file changes. */
#ifndef SV_TIFFVIEW_H
#define SV_TIFFVIEW_H

#include <stdint.h>
#include <tiffio.h>

/* PATH opened read-only with OPTS, its directory at byte IFD (> 0) taken
 * as its first; WIDE: a BigTIFF (8-byte offsets). NULL where the file does
 * not open (errno set) or libtiff refuses it (its error through OPTS'
 * handler). TIFFClose releases everything. */
TIFF *sv_tiff_view_open(const char *path, uint64_t ifd, int wide, TIFFOpenOptions *opts);

#endif
