"""make_exif.py IN OUT TIME FNUMBER ISO: IN (a JPEG, a PNG, or a
little-endian classic TIFF) recording the exposure settings (EXIF 2.3: IFD0
points with tag 34665 at the EXIF IFD, which holds ExposureTime and FNumber
as RATIONALs and PhotographicSensitivity as a SHORT). A JPEG gets an APP1
segment after its SOI marker; a PNG an eXIf chunk (PNG, third edition,
11.3.6) right after IHDR; a TIFF gets the EXIF IFD and a copy of its
IFD0 with the pointer added, both after its data, the header pointing at
the copy. TIME: the shutter time in seconds, written as 1/N where it is
below 1 (0.0166 -> 1/60)."""
import struct
import sys
import zlib


def exif_block(time, fnumber, iso):
    """The TIFF structure of the segment, little-endian."""
    t = (1, round(1 / time)) if time < 1 else (round(time * 1000), 1000)
    f = (round(fnumber * 10), 10)
    ifd0 = struct.pack('<H', 1) + struct.pack('<HHII', 34665, 4, 1, 26) + struct.pack('<I', 0)
    exif = (struct.pack('<H', 3) + struct.pack('<HHII', 33434, 5, 1, 68) + struct.pack('<HHII', 33437, 5, 1, 76) +
            struct.pack('<HHIHH', 34855, 3, 1, iso, 0) + struct.pack('<I', 0))
    block = b'II*\x00' + struct.pack('<I', 8) + ifd0 + exif + struct.pack('<II', *t) + struct.pack('<II', *f)
    assert len(b'II*\x00' + struct.pack('<I', 8) + ifd0) == 26 and len(block) == 84
    return block


def tiff_with_exif(data, time, fnumber, iso):
    """A little-endian TIFF's bytes with the EXIF IFD added."""
    if data[:4] != b'II*\x00':
        sys.exit('make_exif: only little-endian classic TIFF is written')
    ifd0 = struct.unpack_from('<I', data, 4)[0]
    n = struct.unpack_from('<H', data, ifd0)[0]
    entries = [data[ifd0 + 2 + 12 * i:ifd0 + 14 + 12 * i] for i in range(n)]
    out = bytearray(data)
    if len(out) % 2:
        out += b'\0'
    # the EXIF IFD: the block's own, its offsets moved to where it lands
    block = exif_block(time, fnumber, iso)
    exif_at = len(out)
    base = exif_at - 26   # the block's offsets count from its header; its EXIF IFD is at 26
    exif = bytearray(block[26:])
    for i in range(2):   # the two RATIONALs' offsets
        at = 2 + 12 * i + 8
        struct.pack_into('<I', exif, at, struct.unpack_from('<I', exif, at)[0] + base)
    out += exif
    entries.append(struct.pack('<HHII', 34665, 4, 1, exif_at))
    entries.sort(key=lambda e: struct.unpack_from('<H', e)[0])
    new_ifd0 = len(out)
    out += struct.pack('<H', len(entries)) + b''.join(entries) + struct.pack('<I', 0)
    struct.pack_into('<I', out, 4, new_ifd0)
    return bytes(out)


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    src, dst, time, fnumber, iso = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    data = open(src, 'rb').read()
    if data[:2] == b'II':
        open(dst, 'wb').write(tiff_with_exif(data, time, fnumber, iso))
        return
    if data[:8] == b'\x89PNG\r\n\x1a\n':
        block = exif_block(time, fnumber, iso)
        chunk = struct.pack('>I', len(block)) + b'eXIf' + block + struct.pack('>I', zlib.crc32(b'eXIf' + block))
        ihdr_end = 8 + 12 + struct.unpack('>I', data[8:12])[0]
        open(dst, 'wb').write(data[:ihdr_end] + chunk + data[ihdr_end:])
        return
    if data[:2] != b'\xff\xd8':
        sys.exit(f'make_exif: {src} is neither a JPEG, a PNG nor a TIFF')
    body = b'Exif\x00\x00' + exif_block(time, fnumber, iso)
    open(dst, 'wb').write(data[:2] + b'\xff\xe1' + struct.pack('>H', len(body) + 2) + body + data[2:])


if __name__ == '__main__':
    main()
