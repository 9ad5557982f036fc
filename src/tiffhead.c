/* tiffhead.c: a TIFF's first directory, only as far as samples, bits and
 * planes and the photometric interpretation (TIFF 6.0, section 2: header, image file directory, entries). */
#include "tiffhead.h"

#include <stdint.h>
#include <stdio.h>

enum { TAG_BITS_PER_SAMPLE = 258, TAG_PHOTOMETRIC = 262, TAG_SAMPLES_PER_PIXEL = 277, TAG_PLANAR_CONFIGURATION = 284, TYPE_SHORT = 3 };

static unsigned get16(const unsigned char *p, int big)
{
    return big ? (unsigned)p[0] << 8 | p[1] : (unsigned)p[1] << 8 | p[0];
}

static uint32_t get32(const unsigned char *p, int big)
{
    return big ? (uint32_t)get16(p, 1) << 16 | get16(p + 2, 1) : (uint32_t)get16(p + 2, 0) << 16 | get16(p, 0);
}

/* reads N bytes at OFFSET; 0 on success */
static int read_at(FILE *f, long offset, unsigned char *buf, size_t n)
{
    return fseek(f, offset, SEEK_SET) != 0 || fread(buf, 1, n, f) != n;
}

int sv_tiff_read_layout(const char *path, sv_tiff_layout *layout)
{
    unsigned char head[8], e[12], v[2];
    FILE *f = fopen(path, "rb");
    int big, ok = 0;
    if (!f)
        return 0;
    layout->samples = 1;
    layout->bits = 1;
    layout->planar = 1;
    layout->photometric = -1;
    if (read_at(f, 0, head, 8))
        goto done;
    if (head[0] == 'I' && head[1] == 'I')
        big = 0;
    else if (head[0] == 'M' && head[1] == 'M')
        big = 1;
    else
        goto done;
    if (get16(head + 2, big) != 42)   /* 43 is BigTIFF: not read here */
        goto done;
    long ifd = (long)get32(head + 4, big);
    unsigned char cnt[2];
    if (read_at(f, ifd, cnt, 2))
        goto done;
    unsigned n = get16(cnt, big);
    for (unsigned i = 0; i < n; i++) {
        if (read_at(f, ifd + 2 + 12 * (long)i, e, 12))
            goto done;
        unsigned tag = get16(e, big), type = get16(e + 2, big);
        uint32_t count = get32(e + 4, big);
        if (type != TYPE_SHORT || count == 0)
            continue;
        if (tag == TAG_SAMPLES_PER_PIXEL) {
            layout->samples = (int)get16(e + 8, big);
        } else if (tag == TAG_PHOTOMETRIC) {
            layout->photometric = (int)get16(e + 8, big);
        } else if (tag == TAG_PLANAR_CONFIGURATION) {
            layout->planar = (int)get16(e + 8, big);
        } else if (tag == TAG_BITS_PER_SAMPLE) {
            /* up to two shorts sit in the entry; more, at its offset */
            if (count <= 2)
                layout->bits = (int)get16(e + 8, big);
            else if (read_at(f, (long)get32(e + 8, big), v, 2))
                goto done;
            else
                layout->bits = (int)get16(v, big);
        }
    }
    ok = 1;
done:
    fclose(f);
    return ok;
}
