/* ppmio.h: binary PPM (P6), PGM (P5) and PAM (P7: gray or RGB, with or
 * without alpha) read row by row, 8 or 16 bits (maxval 255 or 65535: what
 * raw converters such as dcraw write). */
#ifndef SV_PPMIO_H
#define SV_PPMIO_H

#include <stdint.h>

typedef struct sv_ppm_reader sv_ppm_reader;

/* NULL with a message when the file is not a P5/P6 file we read. */
sv_ppm_reader *sv_ppm_open(const char *path);
void sv_ppm_dims(const sv_ppm_reader *r, int *width, int *height, int *channels, int *bits);
/* The colour samples of the next row (a PAM's alpha left out). */
int sv_ppm_read_row(sv_ppm_reader *r, uint16_t *row);
/* The row last read: 1 where a PAM's alpha is maxval; NULL without alpha. */
const uint8_t *sv_ppm_opacity(const sv_ppm_reader *r);
void sv_ppm_close(sv_ppm_reader *r);

#endif
