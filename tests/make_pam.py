"""make_pam.py [--alpha opaque|hole] [--tuple NAME] IN.png OUT.pam: IN's
samples as a PAM file (Netpbm's pam(5): "P7", WIDTH, HEIGHT, DEPTH, MAXVAL,
TUPLTYPE lines, ENDHDR, then the samples, 16-bit ones big-endian), written
with struct alone for the PPM reader's tests.  TUPLTYPE is GRAYSCALE or RGB
by IN's channels, with _ALPHA and an alpha sample after each pixel's colour
when --alpha is given: maxval everywhere (opaque), or 0 in column 0 and
maxval elsewhere (hole).  --tuple NAME writes NAME instead (none: no
TUPLTYPE line), to make headers the reader must refuse."""
import argparse
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--alpha', choices=('opaque', 'hole'))
    ap.add_argument('--tuple')
    ap.add_argument('src')
    ap.add_argument('dst')
    a = ap.parse_args()
    w, h, ch, bits, rows = read(a.src)
    if ch not in (1, 3):
        sys.exit(f'make_pam: {a.src}: gray or RGB PNGs only')
    top = (1 << bits) - 1
    depth = ch + (a.alpha is not None)
    tuple_type = ('GRAYSCALE' if ch == 1 else 'RGB') + ('_ALPHA' if a.alpha else '')
    if a.tuple is not None:
        tuple_type = None if a.tuple == 'none' else a.tuple
    head = f'P7\n# written by make_pam.py\nWIDTH {w}\nHEIGHT {h}\nDEPTH {depth}\nMAXVAL {top}\n'
    if tuple_type:
        head += f'TUPLTYPE {tuple_type}\n'
    head += 'ENDHDR\n'
    samples = []
    for r in rows:
        for x in range(w):
            samples.extend(r[x * ch:(x + 1) * ch])
            if a.alpha:
                samples.append(0 if a.alpha == 'hole' and x == 0 else top)
    data = struct.pack('>%d%s' % (len(samples), 'H' if bits == 16 else 'B'), *samples)
    with open(a.dst, 'wb') as f:
        f.write(head.encode('ascii') + data)


if __name__ == '__main__':
    main()
