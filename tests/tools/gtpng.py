"""Reads the 8-bit RGB PNG files the tool writes, with the standard library
only (zlib), so the integration tests can look at pixels:

    w, h, px = read_rgb(path)   # px[y][x] == (r, g, b)

Non-interlaced 8-bit RGB (colour type 2) only, which is all gt_write_png
writes; anything else raises ValueError.
"""

import struct
import zlib

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def read_rgb(path):
    data = open(path, "rb").read()
    if data[:8] != SIGNATURE:
        raise ValueError("%s: not a PNG" % path)
    pos, idat, hdr = 8, [], None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        if zlib.crc32(kind + body) != struct.unpack(">I", data[pos + 8 + length : pos + 12 + length])[0]:
            raise ValueError("%s: bad CRC in %r" % (path, kind))
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + length
    if hdr is None:
        raise ValueError("%s: no IHDR" % path)
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype != 2 or interlace != 0:
        raise ValueError("%s: not 8-bit RGB (depth %d, colour type %d)" % (path, depth, ctype))
    raw = zlib.decompress(b"".join(idat))
    stride, bpp = 3 * w, 3
    if len(raw) != h * (stride + 1):
        raise ValueError("%s: %d bytes of image data for %dx%d" % (path, len(raw), w, h))
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                line[i] = (line[i] + _paeth(a, b, c)) & 255
            elif f != 0:
                raise ValueError("%s: filter %d" % (path, f))
        rows.append([tuple(line[3 * x : 3 * x + 3]) for x in range(w)])
        prev = line
    return w, h, rows
