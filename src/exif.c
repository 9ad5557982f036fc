/* exif.c: ExposureTime, FNumber and PhotographicSensitivity from a JPEG's
 * APP1 "Exif" segment, a PNG's eXIf chunk or a TIFF's EXIF directory
 * (EXIF 2.3, section 4.6: a TIFF structure whose IFD0 points at the EXIF
 * IFD with tag 34665). */
#include "exif.h"
#include "msg.h"
#include "pageref.h"
#include "tiffhead.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

enum {
    TAG_EXIF_IFD = 34665, TAG_EXPOSURE_TIME = 33434, TAG_FNUMBER = 33437, TAG_ISO = 34855,
    TYPE_SHORT = 3, TYPE_LONG = 4, TYPE_RATIONAL = 5
};

/* a TIFF structure inside FILE at BASE (0 for a TIFF file; the APP1
 * payload for a JPEG), offsets in it relative to BASE */
typedef struct {
    FILE *f;
    long base;
    int big;
} tiff_block;

static unsigned get16(const unsigned char *p, int big)
{
    return big ? (unsigned)p[0] << 8 | p[1] : (unsigned)p[1] << 8 | p[0];
}

static uint32_t get32(const unsigned char *p, int big)
{
    return big ? (uint32_t)get16(p, 1) << 16 | get16(p + 2, 1) : (uint32_t)get16(p + 2, 0) << 16 | get16(p, 0);
}

static int read_at(const tiff_block *t, uint32_t offset, unsigned char *buf, size_t n)
{
    return offset > 0x7fffffffu - (uint32_t)t->base || fseek(t->f, t->base + (long)offset, SEEK_SET) != 0 ||
           fread(buf, 1, n, t->f) != n;
}

/* a RATIONAL at OFFSET as a number; 0 when unreadable or undefined */
static double rational(const tiff_block *t, uint32_t offset)
{
    unsigned char v[8];
    if (read_at(t, offset, v, 8))
        return 0;
    uint32_t num = get32(v, t->big), den = get32(v + 4, t->big);
    return den ? (double)num / den : 0;
}

/* The entries of the directory at IFD: the three settings into OUT, and
 * the EXIF directory's offset into *EXIF (when EXIF is not NULL). */
static void read_ifd(const tiff_block *t, uint32_t ifd, sv_exif_exposure *out, uint32_t *exif)
{
    unsigned char cnt[2], e[12];
    if (read_at(t, ifd, cnt, 2))
        return;
    unsigned n = get16(cnt, t->big);
    for (unsigned i = 0; i < n; i++) {
        if (read_at(t, ifd + 2 + 12 * i, e, 12))
            return;
        unsigned tag = get16(e, t->big), type = get16(e + 2, t->big);
        if (get32(e + 4, t->big) == 0)
            continue;
        if (tag == TAG_EXIF_IFD && exif && (type == TYPE_LONG || type == 13 /* IFD */))
            *exif = get32(e + 8, t->big);
        else if (tag == TAG_EXPOSURE_TIME && type == TYPE_RATIONAL)
            out->time = rational(t, get32(e + 8, t->big));
        else if (tag == TAG_FNUMBER && type == TYPE_RATIONAL)
            out->fnumber = rational(t, get32(e + 8, t->big));
        else if (tag == TAG_ISO && type == TYPE_SHORT)
            out->iso = get16(e + 8, t->big);
        else if (tag == TAG_ISO && type == TYPE_LONG)
            out->iso = get32(e + 8, t->big);
    }
}

/* the TIFF structure at T->base: the directory at START (0: IFD0), then
 * the EXIF directory it names */
static int read_block(tiff_block *t, uint32_t start, sv_exif_exposure *out)
{
    unsigned char head[8];
    uint32_t exif = 0;
    if (read_at(t, 0, head, 8))
        return 0;
    if (head[0] == 'I' && head[1] == 'I')
        t->big = 0;
    else if (head[0] == 'M' && head[1] == 'M')
        t->big = 1;
    else
        return 0;
    if (get16(head + 2, t->big) != 42)
        return 0;
    read_ifd(t, start ? start : get32(head + 4, t->big), out, &exif);
    if (exif)
        read_ifd(t, exif, out, NULL);
    return out->time > 0 || out->fnumber > 0 || out->iso > 0;
}

/* a JPEG's APP1 "Exif\0\0" segment: the offset of its TIFF structure, or
 * -1. Markers are walked from SOI up to the start of the scan. */
static long jpeg_exif_base(FILE *f)
{
    unsigned char m[4], id[6];
    long at = 2;
    for (int segments = 0; segments < 64; segments++) {
        if (fseek(f, at, SEEK_SET) != 0 || fread(m, 1, 4, f) != 4 || m[0] != 0xFF)
            return -1;
        unsigned len = (unsigned)m[2] << 8 | m[3];
        if (m[1] == 0xDA || m[1] == 0xD9 || len < 2)   /* start of scan, end of image */
            return -1;
        if (m[1] == 0xE1 && len >= 8 && fread(id, 1, 6, f) == 6 && memcmp(id, "Exif\0\0", 6) == 0)
            return at + 10;
        at += 2 + (long)len;
    }
    return -1;
}

/* a PNG's eXIf chunk (PNG, third edition, section 11.3.6; first in the
 * PNG extensions 1.5.0): the offset of its data, a TIFF structure, or -1.
 * Chunks are walked from IHDR to IEND: writers put it before the image
 * data, but the extensions allowed it after. */
static long png_exif_base(FILE *f)
{
    unsigned char c[8];
    long at = 8;
    for (;;) {
        if (fseek(f, at, SEEK_SET) != 0 || fread(c, 1, 8, f) != 8)
            return -1;
        uint32_t len = get32(c, 1);
        if (len > 0x7fffffffu || at > 0x7fffffffL - 12 - (long)len)
            return -1;
        if (memcmp(c + 4, "eXIf", 4) == 0)
            return at + 8;
        if (memcmp(c + 4, "IEND", 4) == 0)
            return -1;
        at += 12 + (long)len;
    }
}

int sv_exif_read_exposure(const char *ref, sv_exif_exposure *out)
{
    unsigned char sig[8];
    char path[4096];
    tiff_block t = {NULL, 0, 0};
    uint32_t start = 0;
    int found = 0, page;
    memset(out, 0, sizeof *out);
    if (sv_page_ref_split(ref, path, sizeof path, &page))
        return 0;
    if (page >= 0) {   /* a stack's page: its own directory names its EXIF one */
        sv_tiff_layout tl;
        if (sv_tiff_read_layout(path, page, &tl) != 1 || tl.dir < 0 || tl.wide || tl.ifd > 0xffffffffu)
            return 0;
        start = (uint32_t)tl.ifd;
    }
    if (!(t.f = fopen(path, "rb")))
        return 0;
    size_t n = fread(sig, 1, 8, t.f);
    if (n >= 4) {
        if (sig[0] == 0xFF && sig[1] == 0xD8 && sig[2] == 0xFF)
            t.base = jpeg_exif_base(t.f);
        else if (n == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0)
            t.base = png_exif_base(t.f);
        else if (!((sig[0] == 'I' && sig[1] == 'I') || (sig[0] == 'M' && sig[1] == 'M')))
            t.base = -1;
        if (t.base >= 0 && (!start || t.base == 0))
            found = read_block(&t, start, out);
    }
    fclose(t.f);
    if (!found)
        memset(out, 0, sizeof *out);
    return found;
}

double sv_exif_relative(const sv_exif_exposure *a, const sv_exif_exposure *b)
{
    double r = 1;
    int shared = 0;
    if (a->time > 0 && b->time > 0) {
        r *= a->time / b->time;
        shared = 1;
    }
    if (a->iso > 0 && b->iso > 0) {
        r *= a->iso / b->iso;
        shared = 1;
    }
    if (a->fnumber > 0 && b->fnumber > 0) {
        r *= (b->fnumber * b->fnumber) / (a->fnumber * a->fnumber);
        shared = 1;
    }
    return shared ? r : 0;
}

int sv_exif_read_named(const char *path, const char *name, const char *context, const char *hint,
                       sv_exif_exposure *e)
{
    if (!sv_exif_read_exposure(path, e))
        return sv_error("%s: %s '%s' records no exposure settings (EXIF ExposureTime, FNumber, ISO): %s", context,
                        name, path, hint);
    return 0;
}

int sv_exif_ratio(const char *a, const char *a_name, const sv_exif_exposure *ea, const char *b, const char *b_name,
                  const sv_exif_exposure *eb, const char *context, double *rel)
{
    char da[96], db[96];
    *rel = sv_exif_relative(ea, eb);
    if (!(*rel > 0))
        return sv_error("%s: %s '%s' records %s and %s '%s' %s: no setting in common to compare", context, a_name,
                        a, sv_exif_describe(ea, da, sizeof da), b_name, b, sv_exif_describe(eb, db, sizeof db));
    return 0;
}

const char *sv_exif_describe(const sv_exif_exposure *e, char *buf, int size)
{
    int n = 0;
    buf[0] = '\0';
    if (e->time > 0 && e->time < 1 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), "1/%.4g s", 1.0 / e->time);
    else if (e->time > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), "%.4g s", e->time);
    if (e->fnumber > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), "%sf/%.3g", n ? ", " : "", e->fnumber);
    if (e->iso > 0 && n < size)
        snprintf(buf + n, (size_t)(size - n), "%sISO %.0f", n ? ", " : "", e->iso);
    return buf;
}
