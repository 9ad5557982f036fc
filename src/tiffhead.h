/* tiffhead.h: what a TIFF file's first image (or a page of it) declares,
 * read from its header.
 * OpenCV's TIFF decoder turns some layouts into fewer samples or bits than
 * the file stores, without a word (a gray image with alpha comes back as
 * 8-bit gray, the alpha gone; 16-bit planes are misread). imgread.c reads
 * it once as a TIFF opens: it refuses previews and raw data from it, keeps
 * the pages for fit.c's warning, and hands it to cvio.cpp, which refuses
 * the layouts OpenCV misreads; in every build. */
#ifndef SV_TIFFHEAD_H
#define SV_TIFFHEAD_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int samples;   /* samples a pixel */
    int bits;      /* bits of the first sample */
    int planar;    /* 1: samples interleaved; 2: each in a plane of its own */
    int photometric; /* 0 WhiteIsZero, 1 BlackIsZero, 2 RGB, ...; -1 absent */
    int extra;     /* ExtraSamples' first value: 0 unspecified data, 1 associated
                    * alpha, 2 unassociated alpha; -1 absent */
    int reduced;   /* the first image is a reduced-resolution one (a preview:
                    * NewSubfileType bit 0, as a DNG's first directory) */
    int pages;     /* full-resolution images chained, the first included
                    * (0 to 1024 directories looked at) */
    int dir;       /* the described image's place in the chain of
                    * directories, thumbnails counted (libtiff's
                    * TIFFSetDirectory); -1: the file has no such page */
    uint64_t ifd;  /* its directory's offset in the file */
    int wide;      /* BigTIFF */
} sv_tiff_layout;

/* 1 with an image's layout (the TIFF defaults, 1 sample of 1 bit,
 * interleaved, where the tags are absent; no photometric, -1) when PATH is
 * a TIFF or BigTIFF whose first directory reads; 0 otherwise (not a TIFF,
 * a damaged header: the decoder then has its say). The image: PAGE < 0,
 * the first directory's, whatever it is; PAGE >= 0, the PAGE-th
 * full-resolution one, thumbnails skipped (dir -1, the other fields the
 * defaults, where the file has fewer: pages says how many). */
int sv_tiff_read_layout(const char *path, int page, sv_tiff_layout *layout);

/* The chain of the last file read is kept (tiffhead.c), known by the
 * file's device, inode, size and times; this drops it, for a caller that
 * rewrites one file within a tick of its file system's clock (the fuzzers). */
void sv_tiff_layout_forget(void);

#ifdef __cplusplus
}
#endif

#endif
