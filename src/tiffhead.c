/* tiffhead.c: a TIFF's first directory (or a page's), only as far as
 * samples, bits and planes and the photometric interpretation, whether it
 * is a preview, and how many full-resolution images the file chains (TIFF 6.0, section 2: header, image file
 * directory, entries; BigTIFF: the same with 8-byte counts and offsets). */
#include "tiffhead.h"

#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

enum { TAG_NEW_SUBFILE_TYPE = 254, TAG_SUBFILE_TYPE = 255, TAG_BITS_PER_SAMPLE = 258, TAG_PHOTOMETRIC = 262, TAG_SAMPLES_PER_PIXEL = 277, TAG_PLANAR_CONFIGURATION = 284, TAG_EXTRA_SAMPLES = 338,
       TYPE_SHORT = 3, TYPE_LONG = 4 };

/* directories followed before the count stops (a damaged chain may loop) */
enum { MAX_PAGES = 1024 };

static unsigned get16(const unsigned char *p, int big)
{
    return big ? (unsigned)p[0] << 8 | p[1] : (unsigned)p[1] << 8 | p[0];
}

static uint32_t get32(const unsigned char *p, int big)
{
    return big ? (uint32_t)get16(p, 1) << 16 | get16(p + 2, 1) : (uint32_t)get16(p + 2, 0) << 16 | get16(p, 0);
}

static uint64_t get64(const unsigned char *p, int big)
{
    return big ? (uint64_t)get32(p, 1) << 32 | get32(p + 4, 1) : (uint64_t)get32(p + 4, 0) << 32 | get32(p, 0);
}

/* reads N bytes at OFFSET; 0 on success */
static int read_at(FILE *f, uint64_t offset, unsigned char *buf, size_t n)
{
    return offset > (uint64_t)LONG_MAX || fseek(f, (long)offset, SEEK_SET) != 0 || fread(buf, 1, n, f) != n;
}

/* the byte order and offset width a file's header names */
typedef struct {
    int big;      /* "MM": most significant byte first */
    int wide;     /* BigTIFF: 8-byte counts and offsets, 20-byte entries */
} order;

/* an entry's value field and its count, at ENTRY (12 or 20 bytes) */
static uint64_t entry_count(const unsigned char *e, order o)
{
    return o.wide ? get64(e + 4, o.big) : get32(e + 4, o.big);
}

static const unsigned char *entry_value(const unsigned char *e, order o)
{
    return e + (o.wide ? 12 : 8);
}

static uint64_t get_offset(const unsigned char *p, order o)
{
    return o.wide ? get64(p, o.big) : get32(p, o.big);
}

/* The first of an entry's COUNT shorts, whose value field is VAL: the
 * shorts that fit sit in the field (2, or 4 in BigTIFF); more, at the
 * offset it holds. 0 on success. */
static int first_short(FILE *f, order o, const unsigned char *val, uint64_t count, int *out)
{
    unsigned char v[2];
    if (count * 2 <= (o.wide ? 8u : 4u)) {
        *out = (int)get16(val, o.big);
        return 0;
    }
    if (read_at(f, get_offset(val, o), v, 2))
        return -1;
    *out = (int)get16(v, o.big);
    return 0;
}

/* The directory at IFD: its tags into LAYOUT where LAYOUT is not NULL,
 * whether it is a reduced-resolution image (a preview or thumbnail:
 * NewSubfileType bit 0, or SubfileType 2) into *REDUCED, and the next
 * directory's offset (0: none) into *NEXT. 0 on success. */
static int read_dir(FILE *f, order o, uint64_t ifd, sv_tiff_layout *layout, int *reduced, uint64_t *next)
{
    unsigned char cnt[8], v[8];
    size_t esize = o.wide ? 20 : 12, csize = o.wide ? 8 : 2, osize = o.wide ? 8 : 4;
    if (read_at(f, ifd, cnt, csize))
        return -1;
    uint64_t n = o.wide ? get64(cnt, o.big) : get16(cnt, o.big);
    if (n > 65535)
        return -1;
    /* the entries in one read: a stack's pages each walk the whole chain */
    unsigned char *entries = malloc(n ? (size_t)n * esize : 1);
    if (!entries || (n && read_at(f, ifd + csize, entries, (size_t)n * esize))) {
        free(entries);
        return -1;
    }
    *reduced = 0;
    int rc = 0;
    for (uint64_t i = 0; i < n && rc == 0; i++) {
        const unsigned char *e = entries + esize * i;
        unsigned tag = get16(e, o.big), type = get16(e + 2, o.big);
        uint64_t count = entry_count(e, o);
        const unsigned char *val = entry_value(e, o);
        if (count == 0)
            continue;
        if (tag == TAG_NEW_SUBFILE_TYPE && type == TYPE_LONG)
            *reduced |= get32(val, o.big) & 1;
        else if (tag == TAG_SUBFILE_TYPE && type == TYPE_SHORT)
            *reduced |= get16(val, o.big) == 2;
        if (!layout || type != TYPE_SHORT)
            continue;
        if (tag == TAG_SAMPLES_PER_PIXEL)
            layout->samples = (int)get16(val, o.big);
        else if (tag == TAG_PHOTOMETRIC)
            layout->photometric = (int)get16(val, o.big);
        else if (tag == TAG_PLANAR_CONFIGURATION)
            layout->planar = (int)get16(val, o.big);
        else if (tag == TAG_EXTRA_SAMPLES)   /* the first extra sample's meaning */
            rc = first_short(f, o, val, count, &layout->extra);
        else if (tag == TAG_BITS_PER_SAMPLE)   /* the first sample's */
            rc = first_short(f, o, val, count, &layout->bits);
    }
    free(entries);
    if (rc)
        return -1;
    /* a chain cut short ends here: the directory itself was read */
    *next = read_at(f, ifd + csize + esize * n, v, osize) ? 0 : get_offset(v, o);
    return 0;
}

/* the TIFF defaults of the tags read_dir reads */
static void layout_defaults(sv_tiff_layout *l)
{
    l->samples = 1;
    l->bits = 1;
    l->planar = 1;
    l->photometric = -1;
    l->extra = -1;
    l->reduced = 0;
}

/* The chain from IFD followed to count the full-resolution images, up to
 * MAX_PAGES directories, and the wanted image's tags into LAYOUT (PAGE <
 * 0: the first directory; else the PAGE-th full-resolution one). A
 * directory that cannot be read, or one met before (a loop), ends the
 * count. 0 on success (the first directory read). */
static int read_chain(FILE *f, order o, uint64_t ifd, int page, sv_tiff_layout *layout)
{
    uint64_t seen[MAX_PAGES], next;
    sv_tiff_layout here;
    int reduced;
    layout->pages = 0;
    layout->dir = -1;
    for (int dirs = 0; dirs < MAX_PAGES; dirs++) {
        for (int k = 0; k < dirs; k++)
            if (seen[k] == ifd)
                return 0;
        seen[dirs] = ifd;
        layout_defaults(&here);
        if (read_dir(f, o, ifd, &here, &reduced, &next))
            return dirs ? 0 : -1;
        here.reduced = reduced;
        if (page < 0 ? dirs == 0 : !reduced && layout->pages == page) {
            here.pages = layout->pages;
            here.dir = dirs;
            here.ifd = ifd;
            here.wide = o.wide;
            *layout = here;
        }
        layout->pages += !reduced;
        if (next == 0)
            break;
        ifd = next;
    }
    return 0;
}

int sv_tiff_read_layout(const char *path, int page, sv_tiff_layout *layout)
{
    unsigned char head[16];
    FILE *f = fopen(path, "rb");
    order o = { 0, 0 };
    int ok = 0;
    if (!f)
        return 0;
    layout_defaults(layout);
    layout->pages = 1;
    layout->dir = -1;
    layout->ifd = 0;
    if (read_at(f, 0, head, 8))
        goto done;
    if (head[0] == 'I' && head[1] == 'I')
        o.big = 0;
    else if (head[0] == 'M' && head[1] == 'M')
        o.big = 1;
    else
        goto done;
    unsigned version = get16(head + 2, o.big);
    uint64_t ifd;
    if (version == 42) {
        ifd = get32(head + 4, o.big);
    } else if (version == 43) {
        /* BigTIFF: offset size 8, a zero, then the first directory's offset */
        o.wide = 1;
        if (get16(head + 4, o.big) != 8 || get16(head + 6, o.big) != 0 || read_at(f, 8, head + 8, 8))
            goto done;
        ifd = get64(head + 8, o.big);
    } else {
        goto done;
    }
    layout->wide = o.wide;
    if (read_chain(f, o, ifd, page, layout))
        goto done;
    ok = 1;
done:
    fclose(f);
    return ok;
}
