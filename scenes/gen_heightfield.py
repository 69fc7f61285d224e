#!/usr/bin/env python3
"""Writes a deterministic fractal-ish height field as NFF triangles:

  gen_heightfield.py TRIANGLES OUT.nff [top|oblique]

The grid has n x n quads (n = ceil(sqrt(TRIANGLES / 2))), each cut into two
flat 'p' triangles, so the scene holds 2 n^2 >= TRIANGLES triangles (100,000
asks for 224 x 224 quads: 100,352 triangles). Heights are a fixed sum of
sines (no random numbers), so the same arguments always give the same
file. One light. The camera looks straight down ('top', the default: on a
square array every column then holds about the same share of the field) or
down from one corner ('oblique': the columns along the view hold very
different shares). Used for the 100,000-triangle memory test
(docs/architecture.md, "Memory")."""
import math
import sys


def height(x, y):
    h = 0.0
    amp, freq = 0.25, 1.0
    for k in range(5):
        h += amp * math.sin(freq * (x * 1.7 + 0.3 * k) + 1.3 * k) * math.cos(freq * (y * 1.3 - 0.2 * k))
        amp *= 0.5
        freq *= 2.1
    return h


def main():
    tris, path = int(sys.argv[1]), sys.argv[2]
    view = sys.argv[3] if len(sys.argv) > 3 else "top"
    assert view in ("top", "oblique")
    n = max(1, math.ceil(math.sqrt(tris / 2)))
    pts = [[(2.0 * i / n - 1, 2.0 * j / n - 1, height(2.0 * i / n - 1, 2.0 * j / n - 1))
            for j in range(n + 1)] for i in range(n + 1)]
    out = [f"# height field, {n} x {n} quads, {2 * n * n} triangles (gen_heightfield.py {tris})",
           "v", *(["from 0 0 3.2", "at 0 0 0", "up 0 1 0", "angle 36"] if view == "top" else
                  ["from 2.2 -2.6 2.4", "at 0 0 0", "up 0 0 1", "angle 40"]), "hither 0.01",
           "resolution 256 256", "b 0.3 0.45 0.7", "l 3 -2 6",
           "f 0.55 0.7 0.35 0.9 0 1 0 1"]
    fmt = "%.5f %.5f %.5f"
    for i in range(n):
        for j in range(n):
            a, b, c, d = pts[i][j], pts[i + 1][j], pts[i + 1][j + 1], pts[i][j + 1]
            out += ["p 3", fmt % a, fmt % b, fmt % c, "p 3", fmt % a, fmt % c, fmt % d]
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
