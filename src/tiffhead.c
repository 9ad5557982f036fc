/* tiffhead.c: a TIFF's first directory (or a page's), only as far as
 * samples, bits and planes and the photometric interpretation, whether it
 * is a preview, and how many full-resolution images the file chains (TIFF 6.0, section 2: header, image file
 * directory, entries; BigTIFF: the same with 8-byte counts and offsets). */
#include "tiffhead.h"

#include <limits.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>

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

/* The last file whose chain was walked, every directory's tags and place
 * kept: a stack's every page, each page's EXIF and the configuration's
 * checks ask of the same file, and a walk for each would read
 * directories in the square of the pages (with libtiff's own walks, 4.8 s
 * for the dry run of a 512-page stack with thumbnails, bench/stack.sh). Known by the file's
 * identity (device, inode, size, modification and change times), so a
 * file replaced or rewritten is walked again; sv_tiff_layout_forget()
 * drops it for callers that rewrite a file faster than its clock ticks.
 * Static, not allocated: nothing to release. */
typedef struct {
    uint64_t ifd;
    sv_tiff_layout tags;   /* samples .. reduced */
} dir_info;

static struct {
    int valid;
    dev_t dev;
    ino_t ino;
    off_t size;
    struct timespec mtime, ctime;
    int wide;
    int ndirs;
    dir_info dirs[MAX_PAGES];
} chain;
static pthread_mutex_t chain_lock = PTHREAD_MUTEX_INITIALIZER;

void sv_tiff_layout_forget(void)
{
    pthread_mutex_lock(&chain_lock);
    chain.valid = 0;
    pthread_mutex_unlock(&chain_lock);
}

static int same_file(const struct stat *st)
{
    return chain.valid && chain.dev == st->st_dev && chain.ino == st->st_ino && chain.size == st->st_size &&
           chain.mtime.tv_sec == st->st_mtim.tv_sec && chain.mtime.tv_nsec == st->st_mtim.tv_nsec &&
           chain.ctime.tv_sec == st->st_ctim.tv_sec && chain.ctime.tv_nsec == st->st_ctim.tv_nsec;
}

/* The chain from IFD followed into CHAIN, up to MAX_PAGES directories. A
 * directory that cannot be read, or one met before (a loop), ends it.
 * 0 on success (the first directory read). */
static int walk_chain(FILE *f, order o, uint64_t ifd)
{
    uint64_t next;
    int reduced;
    chain.ndirs = 0;
    chain.wide = o.wide;
    for (int dirs = 0; dirs < MAX_PAGES; dirs++) {
        for (int k = 0; k < dirs; k++)
            if (chain.dirs[k].ifd == ifd)
                return 0;
        dir_info *d = &chain.dirs[dirs];
        layout_defaults(&d->tags);
        if (read_dir(f, o, ifd, &d->tags, &reduced, &next))
            return dirs ? 0 : -1;
        d->tags.reduced = reduced;
        d->ifd = ifd;
        chain.ndirs = dirs + 1;
        if (next == 0)
            break;
        ifd = next;
    }
    return 0;
}

/* The full-resolution images CHAIN counts, and the wanted image's tags
 * into LAYOUT (PAGE < 0: the first directory; else the PAGE-th
 * full-resolution one; dir -1 where there is none) */
static void answer(int page, sv_tiff_layout *layout)
{
    int pages = 0, found = -1;
    for (int k = 0; k < chain.ndirs; k++) {
        int reduced = chain.dirs[k].tags.reduced;
        if (found < 0 && (page < 0 ? k == 0 : !reduced && pages == page))
            found = k;
        pages += !reduced;
    }
    layout_defaults(layout);
    layout->dir = -1;
    layout->ifd = 0;
    if (found >= 0) {
        *layout = chain.dirs[found].tags;
        layout->dir = found;
        layout->ifd = chain.dirs[found].ifd;
    }
    layout->pages = pages;
    layout->wide = chain.wide;
}

/* the chain of the TIFF or BigTIFF open as F walked into CHAIN: 0, or -1
 * where F is none or its first directory does not read */
static int read_file(FILE *f)
{
    unsigned char head[16];
    order o = { 0, 0 };
    if (read_at(f, 0, head, 8))
        return -1;
    if (head[0] == 'I' && head[1] == 'I')
        o.big = 0;
    else if (head[0] == 'M' && head[1] == 'M')
        o.big = 1;
    else
        return -1;
    unsigned version = get16(head + 2, o.big);
    uint64_t ifd;
    if (version == 42) {
        ifd = get32(head + 4, o.big);
    } else if (version == 43) {
        /* BigTIFF: offset size 8, a zero, then the first directory's offset */
        o.wide = 1;
        if (get16(head + 4, o.big) != 8 || get16(head + 6, o.big) != 0 || read_at(f, 8, head + 8, 8))
            return -1;
        ifd = get64(head + 8, o.big);
    } else {
        return -1;
    }
    return walk_chain(f, o, ifd);
}

int sv_tiff_read_layout(const char *path, int page, sv_tiff_layout *layout)
{
    struct stat st;
    int ok = 0;
    FILE *f = fopen(path, "rb");
    layout_defaults(layout);
    layout->pages = 1;
    layout->dir = -1;
    layout->ifd = 0;
    layout->wide = 0;
    if (!f)
        return 0;
    int known = fstat(fileno(f), &st) == 0;   /* without it, walked and not kept */
    pthread_mutex_lock(&chain_lock);
    if (known && same_file(&st)) {
        ok = 1;
    } else {
        chain.valid = 0;
        if (read_file(f) == 0) {
            ok = 1;
            chain.valid = known;
            chain.dev = st.st_dev;
            chain.ino = st.st_ino;
            chain.size = st.st_size;
            chain.mtime = st.st_mtim;
            chain.ctime = st.st_ctim;
        }
    }
    if (ok)
        answer(page, layout);
    pthread_mutex_unlock(&chain_lock);
    fclose(f);
    return ok;
}
