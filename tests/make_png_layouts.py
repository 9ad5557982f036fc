#!/usr/bin/env python3
"""make_png_layouts.py OUTDIR: writes PNGs in the layouts a capture or mask
may come in besides plain gray/RGB (palettes, 1-4 bit gray, tRNS colour
keys, Adam7 interlacing), each as NAME.png beside NAME.expect: what the
reader must hand out for it, in tests/image_rows's text format.  Encoded
here from the PNG specification with zlib alone (no imaging library), so
the expected codes come from this script's own pixels, not from libpng.

make_png_layouts.py --interlace IN.png OUT.png: rewrites a plain PNG (as
tests/pngread.py reads it) Adam7-interlaced, the same pixels."""
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

# Adam7: (x0, y0, dx, dy) of each of the seven passes
ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2),
         (0, 1, 1, 2)]


def chunk(kind, data):
    return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)


def pack_row(samples, depth):
    """One scanline's samples at DEPTH bits, most significant bits first,
    the last byte padded (PNG 7.2)."""
    if depth == 16:
        return b''.join(struct.pack('>H', v) for v in samples)
    if depth == 8:
        return bytes(samples)
    out, acc, n = bytearray(), 0, 0
    for v in samples:
        acc = (acc << depth) | v
        n += depth
        if n == 8:
            out.append(acc)
            acc, n = 0, 0
    if n:
        out.append(acc << (8 - n))
    return bytes(out)


def png(w, h, depth, ctype, pixels, interlace=False, extra=b''):
    """PIXELS[y][x] is a tuple of the stored samples of pixel (x, y)."""
    lines = []
    passes = ADAM7 if interlace else [(0, 0, 1, 1)]
    for x0, y0, dx, dy in passes:
        xs = range(x0, w, dx)
        if not xs:
            continue  # an empty pass has no scanlines at all
        for y in range(y0, h, dy):
            flat = [s for x in xs for s in pixels[y][x]]
            lines.append(b'\x00' + pack_row(flat, depth))
    ihdr = struct.pack('>IIBBBBB', w, h, depth, ctype, 0, 0, 1 if interlace else 0)
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + extra +
            chunk(b'IDAT', zlib.compress(b''.join(lines))) + chunk(b'IEND', b''))


def expect(w, h, ch, bits, codes, opaque):
    """CODES[y][x]: the colour codes of pixel (x, y) as read; OPAQUE[y][x]."""
    out = ['%d %d %d %d' % (w, h, ch, bits)]
    for y in range(h):
        out.append(' '.join(str(v) for x in range(w) for v in codes[y][x]) + ' |' +
                   ''.join('1' if opaque[y][x] else '0' for x in range(w)))
    return '\n'.join(out) + '\n'


def hashed(x, y, k, top):
    return ((x * 131 + y * 977 + k * 7919 + 1) * 2654435761 >> 8) % (top + 1)


def layouts():
    w, h = 13, 11   # odd, so that every Adam7 pass is partial

    def rows(f):
        return [[f(x, y) for x in range(w)] for y in range(h)]

    all_opaque = rows(lambda x, y: True)
    out = {}
    # 16-bit RGB and 8-bit RGBA, interlaced
    rgb16 = rows(lambda x, y: tuple(hashed(x, y, c, 65535) for c in range(3)))
    out['rgb16_adam7'] = (png(w, h, 16, 2, rgb16, interlace=True),
                          expect(w, h, 3, 16, rgb16, all_opaque))
    rgba8 = rows(lambda x, y: tuple(hashed(x, y, c, 255) for c in range(3)) +
                 ((255 if (x + 2 * y) % 5 else 17),))
    out['rgba8_adam7'] = (png(w, h, 8, 6, rgba8, interlace=True),
                          expect(w, h, 3, 8, rows(lambda x, y: rgba8[y][x][:3]),
                                 rows(lambda x, y: rgba8[y][x][3] == 255)))
    # palettes: 8-bit with a tRNS entry, and 4-bit (two pixels a byte)
    plte = [tuple(hashed(i, 0, c, 255) for c in range(3)) for i in range(40)]
    index8 = rows(lambda x, y: (hashed(x, y, 9, 39),))
    trns = bytes([255, 128, 255, 0])  # entries 1 and 3 not opaque, 4.. opaque
    out['palette8'] = (png(w, h, 8, 3, index8, extra=chunk(b'PLTE', b''.join(bytes(e) for e in plte)) +
                           chunk(b'tRNS', trns)),
                       expect(w, h, 3, 8, rows(lambda x, y: plte[index8[y][x][0]]),
                              rows(lambda x, y: index8[y][x][0] not in (1, 3))))
    index4 = rows(lambda x, y: (hashed(x, y, 5, 15),))
    out['palette4'] = (png(w, h, 4, 3, index4, extra=chunk(b'PLTE', b''.join(bytes(e) for e in plte[:16]))),
                       expect(w, h, 3, 8, rows(lambda x, y: plte[index4[y][x][0]]), all_opaque))
    # gray of 1, 2 and 4 bits: scaled to 8 bits (a 1-bit mask reads 0 and 255)
    for depth, name, interlace in ((1, 'gray1', False), (2, 'gray2', False), (4, 'gray4_adam7', True)):
        top = (1 << depth) - 1
        g = rows(lambda x, y: (hashed(x, y, depth, top),))
        out[name] = (png(w, h, depth, 0, g, interlace=interlace),
                     expect(w, h, 1, 8, rows(lambda x, y: (g[y][x][0] * 255 // top,)), all_opaque))
    # tRNS colour keys: the key's pixels are not opaque, their codes as stored
    g16 = rows(lambda x, y: (4321 if (x * y) % 7 == 3 else hashed(x, y, 3, 65535),))
    out['gray16_key'] = (png(w, h, 16, 0, g16, extra=chunk(b'tRNS', struct.pack('>H', 4321))),
                         expect(w, h, 1, 16, g16, rows(lambda x, y: g16[y][x][0] != 4321)))
    key = (10, 20, 30)
    c8 = rows(lambda x, y: key if (x + y) % 6 == 0 else tuple(hashed(x, y, c, 255) for c in range(3)))
    out['rgb8_key'] = (png(w, h, 8, 2, c8, extra=chunk(b'tRNS', struct.pack('>HHH', *key))),
                       expect(w, h, 3, 8, c8, rows(lambda x, y: c8[y][x] != key)))
    return out


def interlace(src, dst):
    w, h, ch, bits, flat = read(src)
    ctype = {1: 0, 3: 2, 4: 6}[ch]
    pixels = [[tuple(r[x * ch:(x + 1) * ch]) for x in range(w)] for r in flat]
    with open(dst, 'wb') as f:
        f.write(png(w, h, bits, ctype, pixels, interlace=True))


def recode(src, dst, fn):
    """The 16-bit gray or RGB PNG SRC written to DST at its depth, each
    pixel's codes (a tuple) through FN: how a test rewrites a capture as
    another camera or exposure would have stored it."""
    w, h, ch, bits, rows = read(src)
    if bits != 16 or ch not in (1, 3):
        sys.exit(f'{src}: a 16-bit gray or RGB PNG expected')
    pixels = [[fn(tuple(r[x * ch:(x + 1) * ch])) for x in range(w)] for r in rows]
    with open(dst, 'wb') as f:
        f.write(png(w, h, 16, 0 if ch == 1 else 2, pixels))
    return w * h * ch


def main():
    if len(sys.argv) == 4 and sys.argv[1] == '--interlace':
        interlace(sys.argv[2], sys.argv[3])
        return
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    for name, (data, text) in layouts().items():
        with open(os.path.join(sys.argv[1], name + '.png'), 'wb') as f:
            f.write(data)
        with open(os.path.join(sys.argv[1], name + '.expect'), 'w') as f:
            f.write(text)


if __name__ == '__main__':
    main()
