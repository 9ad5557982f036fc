"""pngread.py: read(path) -> (width, height, channels, bits, rows) for a
non-interlaced PNG (gray, RGB or RGBA, 8 or 16 bits), with zlib alone, so
the tests need no imaging library; rows are tuples of integer samples."""
import struct
import zlib


def read(path):
    d = open(path, 'rb').read()
    i, idat = 8, b''
    while i < len(d):
        n = struct.unpack('>I', d[i:i + 4])[0]
        kind = d[i + 4:i + 8]
        if kind == b'IHDR':
            w, h, bits, ctype, _, _, interlace = struct.unpack('>IIBBBBB', d[i + 8:i + 21])
        elif kind == b'IDAT':
            idat += d[i + 8:i + 8 + n]
        i += 12 + n
    if interlace or ctype not in (0, 2, 6) or bits not in (8, 16):
        raise ValueError(f'{path}: unsupported PNG (colour type {ctype}, {bits} bits, interlace {interlace})')
    ch = {0: 1, 2: 3, 6: 4}[ctype]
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
    return w, h, ch, bits, rows
