"""make_tiff.py LAYOUT IN.png OUT.tif: IN's samples written as an
uncompressed TIFF (TIFF 6.0, sections 2-8 and 15 for tiles) with struct
alone, so that the layouts OpenCV cannot write, or misreads, can be made
for the tests.  LAYOUT:

  le             little-endian ("II"), samples interleaved, strips of 5 rows
                 (the last one shorter)
  be             big-endian ("MM"), interleaved, one strip
  planar         little-endian, each channel in a plane of its own
                 (PlanarConfiguration 2), strips of 5 rows
  tiled          little-endian, interleaved, 16 x 16 tiles (those at the
                 right and bottom edges partly outside the image)
  planar_tiled   tiles, each channel in a plane of its own
  gray_alpha     a gray IN with an opaque alpha sample added (2 samples a
                 pixel, ExtraSamples 2: unassociated alpha)
  white_is_zero  a gray IN stored as its complement, PhotometricInterpretation
                 0 (white at zero): the same image, encoded the other way
  palette        an 8-bit gray IN as palette indices with a gray colour map
                 (PhotometricInterpretation 3)

Each layout holds IN's image exactly: a reader that honours the tags gets
back IN's codes."""
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

SHORT, LONG = 3, 4
TAG = {'ImageWidth': 256, 'ImageLength': 257, 'BitsPerSample': 258, 'Compression': 259,
       'PhotometricInterpretation': 262, 'StripOffsets': 273, 'SamplesPerPixel': 277,
       'RowsPerStrip': 278, 'StripByteCounts': 279, 'PlanarConfiguration': 284, 'ColorMap': 320,
       'TileWidth': 322, 'TileLength': 323, 'TileOffsets': 324, 'TileByteCounts': 325,
       'ExtraSamples': 338}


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


def encode(width, height, bits, samples, pixels, photometric, big=False, extra=None, planar=False,
           rows_per_strip=None, tile=None, colormap=None):
    """The TIFF file's bytes; PIXELS: every sample, interleaved, row after row."""
    e = '>' if big else '<'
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
    names = sorted(entries, key=lambda n: TAG[n])
    size = {n: (2 if entries[n][0] == SHORT else 4) * len(entries[n][1]) for n in names}
    # values longer than 4 bytes go after the directory, then the pieces
    at = 8 + 2 + 12 * len(names) + 4
    value_at = {}
    for n in names:
        if size[n] > 4:
            value_at[n] = at
            at += size[n]
    starts = []
    for d in data:
        starts.append(at)
        at += len(d)
    entries[offsets_tag] = (LONG, starts)
    out = bytearray((b'MM' if big else b'II') + struct.pack(e + 'HI', 42, 8) + struct.pack(e + 'H', len(names)))
    tail = bytearray()
    for n in names:
        typ, vals = entries[n]
        packed = struct.pack(e + ('H' if typ == SHORT else 'I') * len(vals), *vals)
        if len(packed) > 4:
            out += struct.pack(e + 'HHII', TAG[n], typ, len(vals), value_at[n])
            tail += packed
        else:
            out += struct.pack(e + 'HHI', TAG[n], typ, len(vals)) + packed.ljust(4, b'\0')
    out += struct.pack(e + 'I', 0) + tail
    return bytes(out + b''.join(data))


def main():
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
    elif layout == 'tiled':
        data = encode(w, h, bits, ch, flat, photometric, tile=16, **plain)
    elif layout == 'planar_tiled':
        data = encode(w, h, bits, ch, flat, photometric, planar=True, tile=16, **plain)
    elif layout in ('gray_alpha', 'white_is_zero', 'palette'):
        if ch != 1:
            sys.exit(f'make_tiff: {src}: {layout} needs a gray PNG')
        if layout == 'gray_alpha':
            data = encode(w, h, bits, 2, [s for v in flat for s in (v, top)], 1, extra=2)
        elif layout == 'white_is_zero':
            data = encode(w, h, bits, 1, [top - v for v in flat], 0)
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
