"""make_tiff.py LAYOUT IN.png OUT.tif: IN's samples written as an
uncompressed TIFF (TIFF 6.0, sections 2-8 and 15 for tiles) with struct
alone, so that the layouts OpenCV cannot write, or misreads, can be made
for the tests.  LAYOUT:

  le             little-endian ("II"), samples interleaved, strips of 5 rows
                 (the last one shorter)
  be             big-endian ("MM"), interleaved, one strip
  planar         little-endian, each channel in a plane of its own
                 (PlanarConfiguration 2), strips of 5 rows
  bigtiff        BigTIFF (version 43: 8-byte offsets), little-endian,
                 interleaved, strips of 5 rows
  two_pages      little-endian, strips of 5 rows, then a second image (the
                 first's complement) chained after it: a reader that takes
                 the first page gets back IN's codes
  thumbnail_after  the le layout, then a 4 x 4 gray preview chained after it,
                 marked reduced-resolution (NewSubfileType 1), as cameras
                 add thumbnails
  preview_first  that preview first and IN after it, as a DNG begins: a
                 reader that takes the first page gets the preview
  unspecified_extra  an RGB IN with a fourth sample of 0 marked unspecified
                 data (ExtraSamples 0), not alpha: a reader that honours the
                 tag skips it, one that takes it as alpha masks every pixel
  tiled          little-endian, interleaved, 16 x 16 tiles (those at the
                 right and bottom edges partly outside the image)
  planar_tiled   tiles, each channel in a plane of its own
  gray_alpha     a gray IN with an opaque alpha sample added (2 samples a
                 pixel, ExtraSamples 2: unassociated alpha)
  white_is_zero  a gray IN stored as its complement, PhotometricInterpretation
                 0 (white at zero): the same image, encoded the other way
  cfa            a gray IN marked as a camera's raw mosaic
                 (PhotometricInterpretation 32803, colour filter array)
  palette        an 8-bit gray IN as palette indices with a gray colour map
                 (PhotometricInterpretation 3)

Each layout holds IN's image exactly: a reader that honours the tags gets
back IN's codes.

make_tiff.py stack OUT.tif IN.png... [--thumbnails | --thumbnails-before]
[--iso ISO,ISO,...] [--big-endian] [--bigtiff]:
every IN as one page of a multi-page TIFF (a stack, as ImageJ saves one),
little-endian, strips of 5 rows, in the order given. --thumbnails: a 4 x 4
gray preview (NewSubfileType 1) chained after every page, which a reader
counting pages must skip; --thumbnails-before: one before every page (the
same bytes in all, pages at other places in the chain). --iso: each page with an EXIF directory of its
own (1/60 s, f/8 and that ISO), pointed at by the page's ExifIFD tag.
--big-endian: "MM" in place of "II"; --bigtiff: BigTIFF (8-byte offsets;
not with --iso)."""
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

SHORT, LONG, LONG8 = 3, 4, 16
TAG = {'NewSubfileType': 254, 'ImageWidth': 256, 'ImageLength': 257, 'BitsPerSample': 258, 'Compression': 259,
       'PhotometricInterpretation': 262, 'StripOffsets': 273, 'SamplesPerPixel': 277,
       'RowsPerStrip': 278, 'StripByteCounts': 279, 'PlanarConfiguration': 284, 'ColorMap': 320,
       'TileWidth': 322, 'TileLength': 323, 'TileOffsets': 324, 'TileByteCounts': 325,
       'ExtraSamples': 338, 'ExifIFD': 34665}
RATIONAL = 5


def exif_ifd(at, e, iso):
    """An EXIF directory placed at offset AT: ExposureTime 1/60 s and
    FNumber 8 (RATIONALs after it), PhotographicSensitivity ISO."""
    rationals = at + 2 + 3 * 12 + 4
    return (struct.pack(e + 'H', 3) + struct.pack(e + 'HHII', 33434, RATIONAL, 1, rationals) +
            struct.pack(e + 'HHII', 33437, RATIONAL, 1, rationals + 8) +
            struct.pack(e + 'HHIHH', 34855, SHORT, 1, iso, 0) + struct.pack(e + 'I', 0) +
            struct.pack(e + 'II', 1, 60) + struct.pack(e + 'II', 80, 10))


def pieces(width, height, samples, pixels, planar, rows_per_strip, tile):
    """The strips or tiles, each a list of samples, in the order section 2
    (strips) and 15 (tiles) number them: plane by plane when planar."""
    planes = [pixels[s::samples] for s in range(samples)] if planar else [pixels]
    per = 1 if planar else samples
    out = []
    for plane in planes:
        if tile:
            for ty in range(0, height, tile):
                for tx in range(0, width, tile):
                    t = []
                    for y in range(ty, ty + tile):
                        for x in range(tx, tx + tile):
                            inside = x < width and y < height
                            at = (y * width + x) * per
                            t.extend(plane[at:at + per] if inside else [0] * per)
                    out.append(t)
        else:
            for y0 in range(0, height, rows_per_strip):
                y1 = min(height, y0 + rows_per_strip)
                out.append(plane[y0 * width * per:y1 * width * per])
    return out


def directory(width, height, bits, samples, pixels, photometric, e, extra=None, planar=False,
              rows_per_strip=None, tile=None, colormap=None, preview=False, iso=None):
    """One image's entries {tag name: (type, values)} and its strips or tiles
    as bytes; the offsets entry holds zeros until the file is laid out.
    PREVIEW: marked a reduced-resolution image (NewSubfileType 1). ISO: an
    EXIF directory of its own (exif_ifd), laid out after the pieces."""
    fmt = 'B' if bits == 8 else 'H'
    rows_per_strip = rows_per_strip or height
    data = [struct.pack(e + fmt * len(p), *p) for p in pieces(width, height, samples, pixels, planar,
                                                               rows_per_strip, tile)]
    entries = {  # tag: (type, values); written sorted by tag, as section 2 asks
        'ImageWidth': (LONG, [width]), 'ImageLength': (LONG, [height]),
        'BitsPerSample': (SHORT, [bits] * samples), 'Compression': (SHORT, [1]),
        'PhotometricInterpretation': (SHORT, [photometric]), 'SamplesPerPixel': (SHORT, [samples]),
        'PlanarConfiguration': (SHORT, [2 if planar else 1])}
    offsets_tag, counts_tag = ('TileOffsets', 'TileByteCounts') if tile else ('StripOffsets', 'StripByteCounts')
    if tile:
        entries['TileWidth'] = (LONG, [tile])
        entries['TileLength'] = (LONG, [tile])
    else:
        entries['RowsPerStrip'] = (LONG, [rows_per_strip])
    entries[offsets_tag] = (LONG, [0] * len(data))
    entries[counts_tag] = (LONG, [len(d) for d in data])
    if extra is not None:
        entries['ExtraSamples'] = (SHORT, [extra])
    if colormap is not None:
        entries['ColorMap'] = (SHORT, colormap)
    if preview:
        entries['NewSubfileType'] = (LONG, [1])
    if iso is not None:
        entries['ExifIFD'] = (LONG, [0])
        entries['_iso'] = iso   # not a tag: the EXIF directory's setting
    return entries, offsets_tag, data


def tiff_file(images, big=False, wide=False):
    """The file's bytes: IMAGES, each (entries, offsets tag, pieces) from
    directory(), chained in order. WIDE: BigTIFF (version 43, 8-byte counts
    and offsets, 20-byte entries, the offsets as LONG8) where else classic
    TIFF (version 42, 12-byte entries)."""
    e = '>' if big else '<'
    count_fmt, off_fmt, esize, field = ('Q', 'Q', 20, 8) if wide else ('H', 'I', 12, 4)
    head = (b'MM' if big else b'II') + (struct.pack(e + 'HHHQ', 43, 8, 0, 0) if wide else struct.pack(e + 'HI', 42, 0))
    out = bytearray(head)
    link = len(head) - (8 if wide else 4)   # where the next directory's offset goes
    for entries, offsets_tag, data in images:
        if wide:
            entries[offsets_tag] = (LONG8, entries[offsets_tag][1])
        names = sorted((n for n in entries if n in TAG), key=lambda n: TAG[n])
        width = {SHORT: 2, LONG: 4, LONG8: 8}
        size = {n: width[entries[n][0]] * len(entries[n][1]) for n in names}
        ifd = len(out)
        struct.pack_into(e + off_fmt, out, link, ifd)
        # the directory, its long values after it, then its pieces
        at = ifd + struct.calcsize(count_fmt) + esize * len(names) + struct.calcsize(off_fmt)
        value_at = {}
        for n in names:
            if size[n] > field:
                value_at[n] = at
                at += size[n]
        starts = []
        for d in data:
            starts.append(at)
            at += len(d)
        entries[offsets_tag] = (entries[offsets_tag][0], starts)
        exif = b''
        if '_iso' in entries:
            at += at % 2   # directories begin on a word boundary
            entries['ExifIFD'] = (LONG, [at])
            exif = exif_ifd(at, e, entries['_iso'])
        out += struct.pack(e + count_fmt, len(names))
        tail = bytearray()
        for n in names:
            typ, vals = entries[n]
            packed = struct.pack(e + {SHORT: 'H', LONG: 'I', LONG8: 'Q'}[typ] * len(vals), *vals)
            out += struct.pack(e + 'HH' + ('Q' if wide else 'I'), TAG[n], typ, len(vals))
            if len(packed) > field:
                out += struct.pack(e + off_fmt, value_at[n])
                tail += packed
            else:
                out += packed.ljust(field, b'\0')
        link = len(out)
        out += struct.pack(e + off_fmt, 0) + tail + b''.join(data)
        if exif:
            out += b'\0' * (entries['ExifIFD'][1][0] - len(out)) + exif
    return bytes(out)


def encode(width, height, bits, samples, pixels, photometric, big=False, wide=False, **kw):
    """A one-image file's bytes; PIXELS: every sample, interleaved, row after row."""
    e = '>' if big else '<'
    return tiff_file([directory(width, height, bits, samples, pixels, photometric, e, **kw)], big, wide)


def stack(args):
    """make_tiff.py stack OUT.tif IN.png... [--thumbnails | --thumbnails-before] [--iso LIST]"""
    thumbnails = '--thumbnails' in args
    before = '--thumbnails-before' in args
    big, wide = '--big-endian' in args, '--bigtiff' in args
    args = [a for a in args if a not in ('--thumbnails', '--thumbnails-before', '--big-endian', '--bigtiff')]
    isos = None
    if '--iso' in args:
        i = args.index('--iso')
        isos = [int(v) for v in args[i + 1].split(',')]
        del args[i:i + 2]
    if len(args) < 2 or (isos and (len(isos) != len(args) - 1 or wide)):
        sys.exit(__doc__)
    e = '>' if big else '<'
    images = []
    for k, src in enumerate(args[1:]):
        w, h, ch, bits, rows = read(src)
        flat = [v for r in rows for v in r]
        if before:
            images.append(directory(4, 4, 8, 1, [128] * 16, 1, e, preview=True))
        images.append(directory(w, h, bits, ch, flat, 2 if ch >= 3 else 1, e, rows_per_strip=5,
                                extra=2 if ch in (2, 4) else None, iso=isos[k] if isos else None))
        if thumbnails:
            images.append(directory(4, 4, 8, 1, [128] * 16, 1, e, preview=True))
    with open(args[0], 'wb') as f:
        f.write(tiff_file(images, big, wide))


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == 'stack':
        return stack(sys.argv[2:])
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    layout, src, dst = sys.argv[1:]
    w, h, ch, bits, rows = read(src)
    top = (1 << bits) - 1
    flat = [v for r in rows for v in r]
    photometric = 2 if ch >= 3 else 1
    extra = 2 if ch in (2, 4) else None
    plain = dict(extra=extra)
    if layout == 'le':
        data = encode(w, h, bits, ch, flat, photometric, rows_per_strip=5, **plain)
    elif layout == 'be':
        data = encode(w, h, bits, ch, flat, photometric, big=True, **plain)
    elif layout == 'planar':
        data = encode(w, h, bits, ch, flat, photometric, planar=True, rows_per_strip=5, **plain)
    elif layout == 'bigtiff':
        data = encode(w, h, bits, ch, flat, photometric, wide=True, rows_per_strip=5, **plain)
    elif layout == 'two_pages':
        first = directory(w, h, bits, ch, flat, photometric, '<', rows_per_strip=5, **plain)
        second = directory(w, h, bits, ch, [top - v for v in flat], photometric, '<', **plain)
        data = tiff_file([first, second])
    elif layout in ('thumbnail_after', 'preview_first'):
        # a 4 x 4 gray preview, marked reduced-resolution, after or before IN
        image = directory(w, h, bits, ch, flat, photometric, '<', rows_per_strip=5, **plain)
        thumb = directory(4, 4, 8, 1, [128] * 16, 1, '<', preview=True)
        data = tiff_file([image, thumb] if layout == 'thumbnail_after' else [thumb, image])
    elif layout == 'unspecified_extra':
        if ch != 3:
            sys.exit(f'make_tiff: {src}: unspecified_extra needs an RGB PNG')
        # a fourth sample of 0 everywhere: read as alpha, every pixel transparent
        data = encode(w, h, bits, 4, [s for i in range(0, len(flat), 3) for s in flat[i:i + 3] + [0]],
                      2, extra=0, rows_per_strip=5)
    elif layout == 'tiled':
        data = encode(w, h, bits, ch, flat, photometric, tile=16, **plain)
    elif layout == 'planar_tiled':
        data = encode(w, h, bits, ch, flat, photometric, planar=True, tile=16, **plain)
    elif layout in ('gray_alpha', 'white_is_zero', 'palette', 'cfa'):
        if ch != 1:
            sys.exit(f'make_tiff: {src}: {layout} needs a gray PNG')
        if layout == 'gray_alpha':
            data = encode(w, h, bits, 2, [s for v in flat for s in (v, top)], 1, extra=2)
        elif layout == 'white_is_zero':
            data = encode(w, h, bits, 1, [top - v for v in flat], 0)
        elif layout == 'cfa':
            data = encode(w, h, bits, 1, flat, 32803)
        else:
            if bits != 8:
                sys.exit(f'make_tiff: {src}: palette needs an 8-bit PNG')
            ramp = [v * 257 for v in range(256)]   # red, green, blue: 16-bit entries
            data = encode(w, h, 8, 1, flat, 3, colormap=ramp * 3)
    else:
        sys.exit(f'make_tiff: unknown layout {layout!r}\n' + __doc__)
    with open(dst, 'wb') as f:
        f.write(data)


if __name__ == '__main__':
    main()
