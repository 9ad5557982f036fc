#!/usr/bin/env python3
"""png_compare.py A.png B.png MAX_CODES: two 16-bit PNGs (non-interlaced,
gray or RGB, read here with zlib alone) must have the same size and differ
by at most MAX_CODES in every sample; prints the worst difference."""
import struct
import sys
import zlib


def read(path):
    d = open(path, 'rb').read()
    i, idat = 8, b''
    while i < len(d):
        n = struct.unpack('>I', d[i:i + 4])[0]
        kind = d[i + 4:i + 8]
        if kind == b'IHDR':
            w, h, bits, ctype = struct.unpack('>IIBB', d[i + 8:i + 18])
        elif kind == b'IDAT':
            idat += d[i + 8:i + 8 + n]
        i += 12 + n
    ch = {0: 1, 2: 3}[ctype]
    bpp = ch * bits // 8
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    stride = w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b, c = prev[x], prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(struct.unpack('>%dH' % (stride // 2), bytes(line)) if bits == 16 else tuple(line))
        prev = line
    return w, h, rows


(wa, ha, a), (wb, hb, b) = read(sys.argv[1]), read(sys.argv[2])
if (wa, ha) != (wb, hb):
    print(f'sizes differ: {wa}x{ha} and {wb}x{hb}')
    sys.exit(1)
worst = max(abs(p - q) for ra, rb in zip(a, b) for p, q in zip(ra, rb))
print(f'{sys.argv[1]} vs {sys.argv[2]}: worst difference {worst} codes (need <= {sys.argv[3]})')
sys.exit(0 if worst <= int(sys.argv[3]) else 1)
