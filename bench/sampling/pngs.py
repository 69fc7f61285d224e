#!/usr/bin/env python3
"""Small PNG helpers for the sampling pictures and the convergence bench
(docs/sampling.md), with the standard library only (zlib):

  pngs.py montage OUT.png SCALE IN.png...   the inputs side by side, each
                                            enlarged SCALE times (nearest
                                            pixel), 4 px of grey between
  pngs.py rms A.png B.png                   RMS difference in 8-bit levels
"""
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "tools"))
import gtpng  # noqa: E402


def read(path):
    """(width, height, rows of RGB bytes) of a PNG the tool wrote (8-bit
    RGB): tests/tools/gtpng.py reads it."""
    try:
        w, h, px = gtpng.read_rgb(path)
    except (OSError, ValueError) as e:
        raise SystemExit(str(e))
    return w, h, [bytes(v for p in row for v in p) for row in px]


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
