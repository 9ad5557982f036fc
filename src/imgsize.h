/* imgsize.h: the largest width or height the image readers accept (PNG,
 * PPM/PGM, OpenEXR). A header that claims more is refused, by name, before
 * anything is allocated for it: a few bytes can declare a decompression
 * bomb. */
#ifndef SV_IMGSIZE_H
#define SV_IMGSIZE_H

#define SV_IMAGE_MAX_SIDE 262144

#endif
