"""make_tiff.py LAYOUT IN.png OUT.tif: IN's samples written as an
uncompressed baseline TIFF (TIFF 6.0, sections 2-8) with struct alone, so
that the layouts OpenCV cannot write, or misreads, can be made for the
tests.  LAYOUT:

  le             little-endian ("II"), samples interleaved, one strip
  be             the same, big-endian ("MM")
  planar         little-endian, each channel in a plane of its own
                 (PlanarConfiguration 2: one strip a plane)
  gray_alpha     a gray IN with an opaque alpha sample added (2 samples a
                 pixel, ExtraSamples 2: unassociated alpha)
  white_is_zero  a gray IN stored as its complement, PhotometricInterpretation
                 0 (white at zero): the same image, encoded the other way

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
       'RowsPerStrip': 278, 'StripByteCounts': 279, 'PlanarConfiguration': 284, 'ExtraSamples': 338}


def encode(width, height, bits, samples, planes, photometric, big=False, extra=None):
    """The TIFF file's bytes.  PLANES: one list of samples (interleaved,
    row after row) per strip."""
    e = '>' if big else '<'
    fmt = 'B' if bits == 8 else 'H'
    strips = [struct.pack(e + fmt * len(p), *p) for p in planes]
    entries = {  # tag: (type, values); sorted by tag as section 2 asks
        'ImageWidth': (LONG, [width]), 'ImageLength': (LONG, [height]),
        'BitsPerSample': (SHORT, [bits] * samples), 'Compression': (SHORT, [1]),
        'PhotometricInterpretation': (SHORT, [photometric]), 'StripOffsets': (LONG, None),
        'SamplesPerPixel': (SHORT, [samples]), 'RowsPerStrip': (LONG, [height]),
        'StripByteCounts': (LONG, [len(s) for s in strips]),
        'PlanarConfiguration': (SHORT, [2 if len(planes) > 1 else 1])}
    if extra is not None:
        entries['ExtraSamples'] = (SHORT, [extra])
    names = sorted(entries, key=lambda n: TAG[n])
    ifd_size = 2 + 12 * len(names) + 4
    # values longer than 4 bytes go after the directory, then the strips
    tail_at = 8 + ifd_size
    tail = bytearray()
    offsets = {}
    for n in names:
        typ, vals = entries[n]
        if n == 'StripOffsets':
            vals = [0] * len(strips)
        size = (2 if typ == SHORT else 4) * len(vals)
        if size > 4:
            offsets[n] = tail_at + len(tail)
            tail += b'\0' * size
    data_at = tail_at + len(tail)
    starts, at = [], data_at
    for s in strips:
        starts.append(at)
        at += len(s)
    entries['StripOffsets'] = (LONG, starts)
    tail = bytearray()
    out = bytearray((b'MM' if big else b'II') + struct.pack(e + 'HI', 42, 8) + struct.pack(e + 'H', len(names)))
    for n in names:
        typ, vals = entries[n]
        packed = struct.pack(e + ('H' if typ == SHORT else 'I') * len(vals), *vals)
        if len(packed) > 4:
            out += struct.pack(e + 'HHII', TAG[n], typ, len(vals), offsets[n])
            tail += packed
        else:
            out += struct.pack(e + 'HHI', TAG[n], typ, len(vals)) + packed.ljust(4, b'\0')
    out += struct.pack(e + 'I', 0) + tail
    assert len(out) == data_at
    return bytes(out + b''.join(strips))


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    layout, src, dst = sys.argv[1:]
    w, h, ch, bits, rows = read(src)
    top = (1 << bits) - 1
    flat = [v for r in rows for v in r]
    photometric = 2 if ch >= 3 else 1
    extra = 2 if ch in (2, 4) else None
    if layout in ('le', 'be'):
        data = encode(w, h, bits, ch, [flat], photometric, big=layout == 'be', extra=extra)
    elif layout == 'planar':
        data = encode(w, h, bits, ch, [flat[c::ch] for c in range(ch)], photometric, extra=extra)
    elif layout == 'gray_alpha':
        if ch != 1:
            sys.exit(f'make_tiff: {src}: gray_alpha needs a gray PNG')
        data = encode(w, h, bits, 2, [[s for v in flat for s in (v, top)]], 1, extra=2)
    elif layout == 'white_is_zero':
        if ch != 1:
            sys.exit(f'make_tiff: {src}: white_is_zero needs a gray PNG')
        data = encode(w, h, bits, 1, [[top - v for v in flat]], 0)
    else:
        sys.exit(f'make_tiff: unknown layout {layout!r}\n' + __doc__)
    with open(dst, 'wb') as f:
        f.write(data)


if __name__ == '__main__':
    main()
