#!/usr/bin/env python3
"""Small PNG helpers for the sampling pictures and the convergence bench
(docs/sampling.md), with the standard library only (zlib):

  pngs.py montage OUT.png SCALE IN.png...   the inputs side by side, each
                                            enlarged SCALE times (nearest
                                            pixel), 4 px of grey between
  pngs.py rms A.png B.png                   RMS difference in 8-bit levels
"""
import struct
import sys
import zlib


def read(path):
    """(width, height, rows of RGB bytes) of an 8-bit RGB or RGBA PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise SystemExit(f"{path}: only 8-bit RGB(A)")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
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
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        prev = line
        rows.append(bytes(line) if bpp == 3 else bytes(
            v for k in range(w) for v in line[4 * k:4 * k + 3]))
    return w, h, rows


def write(path, w, h, rows):
    raw = b"".join(b"\x00" + r for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(
            ">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    open(path, "wb").write(png)


def montage(out, scale, paths, gap=4):
    imgs = [read(p) for p in paths]
    h = max(i[1] for i in imgs) * scale
    w = sum(i[0] for i in imgs) * scale + gap * (len(imgs) - 1)
    rows = []
    for y in range(h):
        row = bytearray()
        for n, (iw, ih, rr) in enumerate(imgs):
            if n:
                row += bytes([128, 128, 128]) * gap
            src = rr[y // scale] if y // scale < ih else bytes(3 * iw)
            for x in range(iw):
                row += src[3 * x:3 * x + 3] * scale
        rows.append(bytes(row))
    write(out, w, h, rows)


def rms(a, b):
    wa, ha, ra = read(a)
    wb, hb, rb = read(b)
    if (wa, ha) != (wb, hb):
        raise SystemExit("sizes differ")
    s = sum((x - y) ** 2 for r1, r2 in zip(ra, rb) for x, y in zip(r1, r2))
    return (s / (3 * wa * ha)) ** 0.5


if __name__ == "__main__":
    if len(sys.argv) > 4 and sys.argv[1] == "montage":
        montage(sys.argv[2], int(sys.argv[3]), sys.argv[4:])
    elif len(sys.argv) == 4 and sys.argv[1] == "rms":
        print(f"{rms(sys.argv[2], sys.argv[3]):.4f}")
    else:
        raise SystemExit(__doc__)
