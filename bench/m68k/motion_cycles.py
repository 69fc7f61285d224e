#!/usr/bin/env python3
"""motion_cycles.py - what a moving surface's test costs on the 68000
(docs/sampling.md, "Motion blur"): Musashi counts the cycles of the node's
own -Os code (the benchmark image, built with the motion functions kept)
for the parts of a test of a moving sphere and a moving triangle, against
the test of a still surface where the moving one is at that instant:

  gt_motion_time   the ray's instant (once per ray that meets a moving surface)
  gt_surface_at    the surface moved to that instant (every moving test)
  gt_hit_sphere / gt_hit_polygon   the kernel, on the moved or the still surface

    bash bench/m68k/motion_cycles.sh     # builds the image, then runs this on it

Each figure is the mean over 64 rays and instants; a call's cycles run
from the function's first instruction to its rts (no argument pushes).
"""

import random
import struct
import sys

sys.path.insert(0, "bench/m68k")
import run_bench as rb  # noqa: E402

base = sys.argv[1] if len(sys.argv) > 1 else "build/bench68k/bench-Os"
img = rb.Image(base + ".bin", base + ".sym")
mem = img.mem
area = img.sym["bench_tape"]  # scratch: the structures below live in the tape's words
RAY, STILL, MOVING, MOVED, VBUF, TOUT, VERTS = (area + o for o in (0, 64, 128, 192, 256, 512, 640))


def put(addr, fmt, *vals):
    mem.w_block(addr, struct.pack(">" + fmt, *vals))


def ray(o, d):  # gt_ray: kind depth light route, px py, origin[3], dir[3], weight[3]
    put(RAY, "4B2H3H3h3Bx", 0, 1, 0, 0, 5, 7, *o, *d, 255, 255, 255)


def surface(addr, kind, flags, center=(0, 0, 0), radius=0, normal=(0, 0, 0), offset=0, nverts=0,
            verts=0, axes=(0, 1)):
    put(addr, "6BI3HH3hiI", kind, 0, nverts, axes[0], axes[1], flags, 1, *center, radius, *normal,
        offset, verts)


def unit(v):
    n = sum(x * x for x in v) ** 0.5
    return tuple(round(16384 * x / n) for x in v)


def mean(xs):
    return sum(xs) / len(xs)


rnd = random.Random(17)
fixed = {"time": [], "at_sphere": [], "hit_sphere_still": [], "hit_sphere_moved": [],
         "at_tri": [], "hit_tri_still": [], "hit_tri_moved": []}
for n in range(64):
    # a sphere radius 3000 at z 40000 moving 6000 along x; a ray from below
    c, d = (30000, 32768, 40000), (6000, 0, 0)
    t = rnd.randrange(65536)
    dx = t * d[0] >> 16
    surface(STILL, 1, 0, center=(c[0] + dx, c[1], c[2]), radius=3000)  # where the moved one is
    put(VERTS, "3H", c[0] + d[0], c[1], c[2])  # the end point's slot
    surface(MOVING, 1, 2, center=c, radius=3000, verts=VERTS)
    aim = (c[0] + dx + rnd.randint(-2000, 2000), c[1] + rnd.randint(-2000, 2000), c[2])
    o = (aim[0] + rnd.randint(-3000, 3000), aim[1] + rnd.randint(-3000, 3000), 1000)
    ray(o, unit([aim[a] - o[a] for a in range(3)]))
    fixed["time"].append(img.call("gt_motion_time", 100 + n, 37 + 3 * n, 4)[1])
    fixed["hit_sphere_still"].append(img.call("gt_hit_sphere", RAY, STILL, 16, TOUT)[1])
    fixed["at_sphere"].append(img.call("gt_surface_at", MOVING, t, MOVED, VBUF)[1])
    fixed["hit_sphere_moved"].append(img.call("gt_hit_sphere", RAY, MOVED, 16, TOUT)[1])
    # a triangle in the plane z = 40000 (normal +z), moving 6000 along x
    v = [(26000, 30000, 40000), (36000, 30000, 40000), (30000, 38000, 40000)]
    off = 16384 * 40000
    put(VERTS + 64, "9H", *[x + (dx if a == 0 else 0) for p in v for a, x in enumerate(p)])
    surface(STILL, 2, 0, normal=(0, 0, 16384), offset=off, nverts=3, verts=VERTS + 64)
    put(VERTS, "9H", *[x for p in v for x in p])
    put(VERTS + 18, "3H", v[0][0] + d[0], v[0][1], v[0][2])
    surface(MOVING, 2, 2, normal=(0, 0, 16384), offset=off, nverts=3, verts=VERTS)
    fixed["hit_tri_still"].append(img.call("gt_hit_polygon", RAY, STILL, 16, TOUT)[1])
    fixed["at_tri"].append(img.call("gt_surface_at", MOVING, t, MOVED, VBUF)[1])
    fixed["hit_tri_moved"].append(img.call("gt_hit_polygon", RAY, MOVED, 16, TOUT)[1])

m = {k: mean(v) for k, v in fixed.items()}
print("68000 cycles (Musashi, -Os), mean of 64:")
print("  gt_motion_time (once per ray)          %7.0f" % m["time"])
print("  sphere:   gt_hit_sphere still %7.0f, moved %7.0f; gt_surface_at %5.0f: a moving test %+5.0f"
      % (m["hit_sphere_still"], m["hit_sphere_moved"], m["at_sphere"],
         m["hit_sphere_moved"] + m["at_sphere"] - m["hit_sphere_still"]))
print("  triangle: gt_hit_polygon still %6.0f, moved %7.0f; gt_surface_at %5.0f: a moving test %+5.0f"
      % (m["hit_tri_still"], m["hit_tri_moved"], m["at_tri"],
         m["hit_tri_moved"] + m["at_tri"] - m["hit_tri_still"]))
