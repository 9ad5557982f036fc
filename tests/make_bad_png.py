#!/usr/bin/env python3
"""make_bad_png.py GOOD.png OUTDIR: writes the broken PNGs of
tests/test_bad_captures.sh into OUTDIR (plain Python: zlib and struct):
an interlaced one whose image data end halfway, alpha (RGBA, transparent everywhere), a header declaring 200000 x 200000
16-bit RGB pixels over a few bytes (a decompression bomb), one declaring
300000 x 8 (wider than any reader accepts), GOOD cut in
half (truncated), GOOD with one byte of its image data flipped (bad CRC),
all black and fully saturated 48x32 16-bit RGB images."""
import struct
import sys
import zlib


def chunk(kind, data):
    return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)


def png(w, h, depth, ctype, rows, interlace=0, extra=b''):
    ihdr = struct.pack('>IIBBBBB', w, h, depth, ctype, 0, 0, interlace)
    body = zlib.compress(b''.join(b'\x00' + r for r in rows))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + extra + chunk(b'IDAT', body) +
            chunk(b'IEND', b''))


def main():
    good, out = sys.argv[1], sys.argv[2]
    w, h = 48, 32
    files = {
        'interlaced_short.png': png(w, h, 16, 2, [bytes(6 * w)] * (h // 2), interlace=1),
        'alpha.png': png(w, h, 16, 6, [bytes(8 * w)] * h),
        'bomb.png': png(200000, 200000, 16, 2, [bytes(16)]),
        'wide.png': png(300000, 8, 16, 2, [bytes(16)]),
        'black.png': png(w, h, 16, 2, [bytes(6 * w)] * h),
        'saturated.png': png(w, h, 16, 2, [b'\xff' * (6 * w)] * h),
    }
    data = open(good, 'rb').read()
    files['truncated.png'] = data[:len(data) // 2]
    flipped = bytearray(data)
    flipped[data.index(b'IDAT') + 40] ^= 0xff
    files['crc.png'] = bytes(flipped)
    for name, content in files.items():
        with open(f'{out}/{name}', 'wb') as f:
            f.write(content)


main()
