#!/usr/bin/env python3
"""edge_width.py IMAGE.png: how wide, in pixels, the image's one vertical
edge between dark and bright is, for the distributed-shading tests
(tests/integration/test_distributed.sh): over the middle half of the rows,
the pixels of a row whose green level lies strictly between 15 % and 85 %
of the way from the row's darkest to its brightest, averaged over the rows.
A sharp edge (a point light's shadow, a mirror's reflection, clear glass) is
1 or 2 pixels wide; a penumbra, a glossy reflection and a view through
frosted glass are wider. Prints the width with one decimal."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gtpng  # noqa: E402


def edge_width(path):
    w, h, px = gtpng.read_rgb(path)
    total, rows = 0, 0
    for y in range(h // 4, h - h // 4):
        g = [p[1] for p in px[y]]
        lo, hi = min(g), max(g)
        if hi - lo < 40:  # no edge on this row
            continue
        a, b = lo + 0.15 * (hi - lo), lo + 0.85 * (hi - lo)
        total += sum(1 for v in g if a < v < b)
        rows += 1
    if not rows:
        raise SystemExit("%s: no edge in the middle rows" % path)
    return total / rows


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    print("%.1f" % edge_width(sys.argv[1]))
