#!/usr/bin/env python3
"""The 68000 node's deepest stack use, measured on the real node images.

  tests/m68k/stack_peak.py SCENE ARRAY SIZE [--min-spare BYTES] [-- RENDER-ARGS...]

Every node of the cycle-exact array (bench/m68k/musashi_array.py: the
board images, build/board) starts with its whole stack (__stack_bottom ..
__stack_top) filled with 0xA5; after the render (set-up, tracing,
read-back) the deepest byte no longer 0xA5 is each node's peak. Prints one
PASS/FAIL line: FAIL if the read-back messages differ from the simulator's
or a node left less than --min-spare bytes of its stack untouched (the
image's stack is M68K_STACK_SIZE, firmware/port/m68k/build.mk). A stack
that overflowed would run into the statics below it silently, so the
margin is the design's, and this is what checks it."""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench", "m68k"))
import musashi_array as ma  # noqa: E402

FILL = 0xA5


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("array")
    ap.add_argument("size")
    ap.add_argument("--min-spare", type=int, default=0)
    ap.add_argument("--name", default="stack_peak")
    ap.add_argument("--work")
    a = ap.parse_args(argv)
    arrays = []
    init = ma.Array.__init__

    def filled(self, *args, **kw):
        init(self, *args, **kw)
        for node in self.nodes:
            lo, hi = node.sym["__stack_bottom"], node.sym["__stack_top"]
            self.mem.w_block(lo, bytes([FILL]) * (hi - lo))
        arrays.append(self)

    ma.Array.__init__ = filled
    res = ma.run_case(scene=a.scene, array=a.array, size=a.size, steps=False, extra_args=extra,
                      work=a.work)
    arr = arrays[0]
    peaks = []
    size = 0
    for node in arr.nodes:
        lo, hi = node.sym["__stack_bottom"], node.sym["__stack_top"]
        size = hi - lo
        data = arr.mem.r_block(lo, size)
        peaks.append(size - (len(data) - len(data.lstrip(bytes([FILL])))))
    deepest = max(peaks)
    what = "%s %s %s: deepest stack use %d of %d bytes (per node %s)" % (
        os.path.relpath(a.scene, ROOT), a.array, a.size, deepest, size, peaks)
    if not res["image"]["same_pixels_messages"]:
        print("FAIL %s: the nodes' read-back differs from the simulator's; %s" % (a.name, what))
    elif size - deepest < a.min_spare:
        print("FAIL %s: %s, less than %d bytes spare" % (a.name, what, a.min_spare))
    else:
        print("PASS %s (%s, at least %d spare)" % (a.name, what, a.min_spare))


if __name__ == "__main__":
    main()
