/* exrio.h: OpenEXR scanline files through the OpenEXR C API (openexr.h).
 * The writer takes one row at a time and writes under "<path>.partial" until
 * sv_exr_finish renames it.  Scanlines are stored uncompressed: the OpenEXR
 * 3.1.5 core library of Debian 12 wrote corrupt ZIPS chunks for some rows
 * (tests/test_exr_roundtrip checks this on scene data).  The reader loads a whole image as float (for
 * tests and tools; maps are never read back by the fit). */
#ifndef SV_EXRIO_H
#define SV_EXRIO_H

#include <stdint.h>

typedef struct sv_exr_writer sv_exr_writer;

/* Channels are 32-bit float, or 32-bit unsigned when is_uint. Rows are
 * interleaved: width * nch values in the order of names[]. */
sv_exr_writer *sv_exr_create(const char *path, int width, int height, int nch,
                             const char *const *names, int is_uint);
int sv_exr_write_row(sv_exr_writer *w, const void *row);
int sv_exr_finish(sv_exr_writer *w);
void sv_exr_abort(sv_exr_writer *w);

/* Whole image, interleaved float in the file's channel order (alphabetical,
 * as OpenEXR stores them); names[i] is channel i's name.  *data is malloc'ed. */
typedef struct {
    int width, height, nch;
    char names[8][32];
    float *data;
} sv_exr_image;

int sv_exr_read(const char *path, sv_exr_image *img);
/* Index of the channel called name, or -1. */
int sv_exr_channel(const sv_exr_image *img, const char *name);
/* Index of component c (0, 1, 2 = R, G, B) of a three-channel image, or 0
 * for a one-channel image.  (OpenEXR stores channels sorted by name: B G R.) */
int sv_exr_component(const sv_exr_image *img, int c);
void sv_exr_image_free(sv_exr_image *img);

#endif
