#!/usr/bin/env python3
"""run_bench.py - 68000 cycle counts of the node's kernels (make bench-68k).

Loads the benchmark images that bench/m68k/bench.mk built (one per
optimisation level) into machine68k, a Python binding of the Musashi 68000
core, which counts real MC68000 clock cycles per instruction (including the
data-dependent MULU/MULS times). Builds nothing itself.

For every kernel it prints a line `<kernel> <variant>: <n> cycles` and it
writes bench/results/cycles-68000.md: the table, how it was measured, and
the per-event costs of a ray pass through a node for a frame-time
projection.

Measurement: the image is called like a subroutine, with a return address
that holds an A-line trap; Musashi stops there and reports the cycles run.
A kernel runs in a loop over its inputs, k1 and k2 calls, and the same two
loops around an empty function with the same signature are timed too:
(C(k2) - C(k1) - E(k2) + E(k1)) / (k2 - k1) is the kernel's cost per call,
every constant (call, dispatch, loop entry and exit) and the loop's own
cost cancelled. Each input is also timed alone for the min..max, and the
mean of those must equal the loop's mean, a check that nothing else
leaks into the difference.

Every input comes from random.Random with fixed seeds, so runs repeat
exactly; every answer is checked (fixed point against soft float against
a double-precision answer; node runs against the node's own counters).
"""

import argparse
import json
import math
import os
import random
import re
import struct
import sys

try:
    from machine68k import CPUType, Machine, Register
except ImportError:  # pragma: no cover - reported to the user
    sys.exit("run_bench.py: machine68k is not installed: python3 -m pip install machine68k")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "protocol", "python"))
import gthostlink as hl  # noqa: E402  (the host-message codec)
CLOCK_HZ = 10_000_000  # the Calgary node's 10 MHz 68000
RAM_KB = 512

# Low memory layout of the machine (below the image at 0x10000):
VEC_STUBS = 0x400  # vector v points at VEC_STUBS + 2 v: an A-line "fault" trap
DONE_ADDR = 0x600  # return address of every call: an A-line "done" trap
BOOT_SP = 0x800    # crt0's first stack: argc = 0, argv[0] = NULL


def parse_defines(path, prefix):
    """#define PREFIX_NAME <int> lines of a header -> {NAME: value}."""
    out = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"#define\s+%s(\w+)\s+(-?\d+)\b" % prefix, line)
            if m:
                out[m.group(1)] = int(m.group(2))
    return out


def parse_enum(path, first):
    """Names of the C enum that starts with `first`, in order (plain
    sequential enums only)."""
    text = open(path).read()
    m = re.search(r"enum\s*\{([^}]*\b%s\b[^}]*)\}" % first, text)
    if not m:
        raise RuntimeError("%s: no enum with %s" % (path, first))
    body = re.sub(r"/\*.*?\*/", "", m.group(1), flags=re.S)
    names = [n.strip().split("=")[0].strip() for n in body.split(",")]
    return [n for n in names if n]


B = parse_defines(os.path.join(HERE, "bench68k.h"), "BENCH_")
CTR_NAMES = parse_enum(os.path.join(ROOT, "protocol", "gt_hostmsg.h"), "GT_CTR_RAY_PASSES")
CTR = {n[len("GT_CTR_"):]: i for i, n in enumerate(CTR_NAMES) if n != "GT_CTR_COUNT"}
HMSG = {}
for line in open(os.path.join(ROOT, "protocol", "gt_hostmsg.h")):
    m = re.match(r"\s*GT_H_(\w+)\s*=\s*(0x[0-9A-Fa-f]+|\d+)", line)
    if m:
        HMSG[m.group(1)] = int(m.group(2), 0)
CFG = parse_defines(os.path.join(ROOT, "firmware", "gt_config.h"), "GT_")
GT_CUBE = 65536
T_EPS = CFG["T_EPS"]
LINK_XM, LINK_XP = 0, 1
GT_LINKS = 6  # firmware/gt_port.h: six links; bench_run takes 6 as "no link"


class Fault(RuntimeError):
    pass


# ---------------------------------------------------------------- machine


class Image:
    """One benchmark image in its own Musashi machine."""

    def __init__(self, binpath, sympath):
        self.sym = {}
        self.size = {}
        for line in open(sympath):
            parts = line.split()
            if len(parts) == 4:
                self.sym[parts[3]] = int(parts[0], 16)
                self.size[parts[3]] = int(parts[1], 16)
            elif len(parts) == 3:
                self.sym[parts[2]] = int(parts[0], 16)
        self.image = open(binpath, "rb").read()
        self.base = self.sym["__image_start"]
        if self.sym["__image_end"] > RAM_KB * 1024:
            raise RuntimeError("%s ends at %#x, beyond the %d KB RAM" % (binpath, self.sym["__image_end"], RAM_KB))
        self.m = Machine(CPUType.M68000, RAM_KB)
        self.mem, self.cpu = self.m.mem, self.m.cpu
        self.done = self.m.create_execute_end("done")
        self.exited = self.m.create_execute_end("exit")
        self.done_tid = self.m.traps.alloc(lambda op, pc: self.done)
        self.fault_tid = self.m.traps.alloc(self._fault)
        self.mem.set_invalid_func(self._invalid)
        # vectors: 0 initial SSP, 1 initial PC, every other one a fault stub
        self.mem.w32(0, BOOT_SP)
        self.mem.w32(4, self.sym["_start"])
        for v in range(2, 256):
            self.mem.w32(4 * v, VEC_STUBS + 2 * v)
            self.mem.w16(VEC_STUBS + 2 * v, 0xA000 | self.fault_tid)
        self.mem.w16(DONE_ADDR, 0xA000 | self.done_tid)
        self.mem.w_block(self.base, self.image)
        self.cpu.pulse_reset()
        # crt0: clears .bss, sets the image's stack, main() returns, exit_group
        # (trap #0) lands on the fault stub of vector 32, which ends the run.
        self.exit_status = None
        self._run()
        if self.exit_status != 0:
            raise RuntimeError("crt0/main did not exit with 0")
        self.stack_bottom = self.sym["__stack_bottom"]
        self.stack_top = self.sym["__stack_top"]
        self.mem.clear_block(self.stack_bottom, self.stack_top - self.stack_bottom - 256, 0xA5)
        self.align_check = False

    def where(self, pc):
        """pc as function+offset, for error messages."""
        best = None
        for n, a in self.sym.items():
            if self.size.get(n) and a <= pc < a + self.size[n]:
                best = "%s+%#x" % (n, pc - a)
        return best or "%#x" % pc

    def _invalid(self, mode, width, addr):
        raise Fault("access outside RAM: %s width %d at %#x, in %s" % (mode, width, addr,
                                                                      self.where(self.cpu.r_reg(Register.PPC))))

    def _fault(self, opcode, pc):
        vec = (pc - VEC_STUBS) // 2
        sp = self.cpu.r_sp()
        if vec == 32:  # trap #0: crt0's exit_group
            self.exit_status = self.cpu.r_reg(Register.D1)
            return self.exited
        # 68000 group 1/2 exception frame: SR (word), PC (long)
        stacked_pc = self.mem.r32(sp + 2)
        names = {2: "bus error", 3: "address error", 4: "illegal instruction (not a 68000 opcode?)",
                 5: "zero divide", 6: "CHK", 7: "TRAPV", 8: "privilege", 10: "line 1010", 11: "line 1111"}
        raise Fault("exception %d (%s) at pc %#x (%s)" % (vec, names.get(vec, "?"), stacked_pc, self.where(stacked_pc)))

    def _trace(self, mode, width, addr, val):
        if width > 0 and addr & 1:
            raise Fault("odd-address %s %s (a 68000 address error) at %#x, in %s"
                        % ("word" if width == 1 else "long", "store" if mode == "W" else "load", addr,
                           self.where(self.cpu.r_reg(Register.PPC))))

    def _run(self):
        total = 0
        while True:
            er = self.m.execute(400_000_000)
            total += er.cycles
            if er.result is self.done or er.result is self.exited:
                return total
            if er.result is not None:
                raise Fault("run ended: %s" % er.result)
            if total > 20_000_000_000:
                raise Fault("runaway: %d cycles without returning" % total)

    def call(self, name, *args):
        """Call a C function of the image; returns (d0, cycles)."""
        sp = self.stack_top - 64
        self.mem.w32(sp, DONE_ADDR)
        for i, a in enumerate(args):
            self.mem.w32(sp + 4 + 4 * i, a & 0xFFFFFFFF)
        self.cpu.w_sp(sp)
        self.cpu.w_pc(self.sym[name])
        if self.align_check:
            self.mem.set_trace_func(self._trace)
            self.mem.set_trace_mode(True)
        try:
            cycles = self._run()
        finally:
            if self.align_check:
                self.mem.set_trace_mode(False)
        return self.cpu.r_reg(Register.D0), cycles

    def profile(self, name, *args):
        """Run a call one instruction at a time; cycles per function (each
        function's own instructions, not its callees'). Slow: for a few
        steps only."""
        if not hasattr(self, "_fnaddr"):
            fns = sorted((a, n) for n, a in self.sym.items() if self.size.get(n) and a < self.sym["__image_end"])
            self._fnaddr = [a for a, _ in fns]
            self._fnname = [n for _, n in fns]
        sp = self.stack_top - 64
        self.mem.w32(sp, DONE_ADDR)
        for i, a in enumerate(args):
            self.mem.w32(sp + 4 + 4 * i, a & 0xFFFFFFFF)
        self.cpu.w_sp(sp)
        self.cpu.w_pc(self.sym[name])
        out = {}
        import bisect
        while True:
            pc = self.cpu.r_pc()
            er = self.m.execute(1)
            fn = self._fnname[bisect.bisect_right(self._fnaddr, pc) - 1]
            out[fn] = out.get(fn, 0) + er.cycles
            if er.result is self.done:
                return out
            if er.result is not None:
                raise Fault("profile run ended: %s" % er.result)

    def stack_used(self):
        data = self.mem.r_block(self.stack_bottom, self.stack_top - self.stack_bottom)
        untouched = len(data) - len(data.lstrip(b"\xa5"))
        return self.stack_top - self.stack_bottom - untouched

    def write_words(self, name, words):
        base = self.sym[name]
        if 4 * len(words) > self.size.get(name, 1 << 30):
            raise RuntimeError("%s: %d words do not fit" % (name, len(words)))
        self.mem.w_block(base, struct.pack(">%di" % len(words), *[w if w < 2**31 else w - 2**32 for w in words]))

    def read_words(self, name, n, offset=0, signed=True):
        data = self.mem.r_block(self.sym[name] + 4 * offset, 4 * n)
        return list(struct.unpack(">%d%s" % (n, "i" if signed else "I"), data))

    def read_bytes(self, name, n):
        return self.mem.r_block(self.sym[name], n)


# ---------------------------------------------------------------- geometry helpers


def f32(x):
    """Round a double to the nearest float (IEEE single), as bits."""
    try:
        return struct.unpack(">I", struct.pack(">f", x))[0]
    except OverflowError:
        return 0xFF800000 if x < 0 else 0x7F800000


def bits_f(u):
    return struct.unpack(">f", struct.pack(">I", u & 0xFFFFFFFF))[0]


def to_dir(v):
    """A direction as the firmware stores it: round(16384 v/|v|) per component."""
    n = math.sqrt(sum(c * c for c in v))
    return [max(-16384, min(16384, int(round(16384 * c / n)))) for c in v]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def scale(a, s):
    return [x * s for x in a]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def rand_unit(rng):
    while True:
        v = [rng.uniform(-1, 1) for _ in range(3)]
        n = dot(v, v)
        if 0.01 < n <= 1:
            return norm(v)


def basis(nrm):
    """Two unit vectors perpendicular to nrm and to each other."""
    t = [1, 0, 0] if abs(nrm[0]) < 0.9 else [0, 1, 0]
    u = norm(cross(nrm, t))
    return u, cross(nrm, u)


def polygon_record(verts):
    """The host's polygon record (host/gt_map.c): Newell normal in Q1.14,
    offset = round(mean of n_q . v_q) over the stored vertices."""
    n = [0.0, 0.0, 0.0]
    k = len(verts)
    for i in range(k):
        a, b = verts[i], verts[(i + 1) % k]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    nq = to_dir(n)
    off = sum(dot(nq, v) for v in verts) / k
    return nq, int(round(off))


def axes_of(nq):
    """gt_polygon_axes: drop the axis of the largest |normal| component."""
    drop = 0
    for a in (1, 2):
        if abs(nq[a]) > abs(nq[drop]):
            drop = a
    return (1 if drop == 0 else 0), (1 if drop == 2 else 2)


def sphere_t(o, d, c, r):
    """Nearest root > T_EPS of |o + t d - c| = r (d the stored direction / 2^14), or None."""
    dd = [x / 16384.0 for x in d]
    oc = sub(o, c)
    a = dot(dd, dd)
    b = dot(oc, dd)
    cc = dot(oc, oc) - r * r
    disc = b * b - a * cc
    if disc < 0:
        return None, disc, cc, b
    sq = math.sqrt(disc)
    for t in ((-b - sq) / a, (-b + sq) / a):
        if t > T_EPS:
            return t, disc, cc, b
    return None, disc, cc, b


def inside_even_odd(pts, p):
    """Even-odd point in polygon (2D), and the distance to the nearest edge."""
    ins = False
    dmin = float("inf")
    n = len(pts)
    for i in range(n):
        (x1, y1), (x2, y2) = pts[i], pts[(i + 1) % n]
        if (y1 > p[1]) != (y2 > p[1]):
            xc = x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1)
            if p[0] < xc:
                ins = not ins
        ex, ey = x2 - x1, y2 - y1
        L = ex * ex + ey * ey
        t = max(0.0, min(1.0, ((p[0] - x1) * ex + (p[1] - y1) * ey) / L)) if L else 0.0
        dmin = min(dmin, math.hypot(p[0] - (x1 + t * ex), p[1] - (y1 + t * ey)))
    return ins, dmin


def polygon_t(o, d, nq, off, verts):
    """Exact ray-plane distance for the stored plane, whether the point is
    inside (even-odd in the dominant plane) and its distance to the edge."""
    dd = [x / 16384.0 for x in d]
    den = dot(nq, dd) / 16384.0
    if den == 0:
        return None, False, 0
    t = (off / 16384.0 - dot(nq, o) / 16384.0) / den
    au, av = axes_of(nq)
    p = add(o, scale(dd, t))
    ins, dist = inside_even_odd([(v[au], v[av]) for v in verts], (p[au], p[av]))
    return t, ins, dist


def quantize(p):
    return [int(round(x)) for x in p]


def in_cube(p, margin=0):
    return all(margin <= x <= 65535 - margin for x in p)


# ---------------------------------------------------------------- kernel inputs


def gen_sphere_case(rng, kind):
    """A sphere and a ray: 'hit' aims inside 0.85 r, 'miss' aims 1.15..2 r
    off the centre (negative discriminant), 'behind' points away."""
    while True:
        c = [rng.randint(9000, 56000) for _ in range(3)]
        r = rng.randint(500, 6000)
        o = quantize(add(c, scale(rand_unit(rng), rng.uniform(r + 2000, r + 40000))))
        if not in_cube(o):
            continue
        toc = norm(sub(c, o))
        u, v = basis(toc)
        ang = rng.uniform(0, 2 * math.pi)
        if kind == "hit":
            rad = r * math.sqrt(rng.uniform(0, 1)) * 0.85
        else:
            rad = r * rng.uniform(1.15, 2.0)
        q = add(c, add(scale(u, rad * math.cos(ang)), scale(v, rad * math.sin(ang))))
        target = q if kind != "behind" else add(o, sub(o, q))
        d = to_dir(sub(target, o))
        t, disc, cc, b = sphere_t(o, d, c, r)
        if kind == "hit" and t is None:
            continue
        if kind == "miss" and (disc >= 0 or b > 0):
            continue
        if kind == "behind" and not (cc > 0 and b > 0):
            continue
        return o, d, c, r


def gen_polygon_case(rng, n, kind):
    """A convex polygon with n vertices (radius 1500..8000, angles jittered)
    in a random plane and a ray from 3000..25000 units away aimed well
    inside it ('hit'), at its plane well outside it ('miss'), or away from
    its plane ('behind')."""
    while True:
        c = [rng.randint(10000, 55000) for _ in range(3)]
        nrm = rand_unit(rng)
        u, v = basis(nrm)
        R = rng.uniform(1500, 8000)
        base = rng.uniform(0, 2 * math.pi)
        angs = sorted(base + 2 * math.pi * (i + rng.uniform(-0.25, 0.25)) / n for i in range(n))
        verts = [quantize(add(c, add(scale(u, R * math.cos(a)), scale(v, R * math.sin(a))))) for a in angs]
        if not all(in_cube(x) for x in verts):
            continue
        nq, off = polygon_record(verts)
        # aim point in the plane (centre-relative, in units of R)
        ang = rng.uniform(0, 2 * math.pi)
        if kind == "hit":
            rad = R * math.cos(math.pi / n) * 0.5 * math.sqrt(rng.uniform(0, 1))
        else:
            rad = R * rng.uniform(1.3, 2.5)
        q = add(c, add(scale(u, rad * math.cos(ang)), scale(v, rad * math.sin(ang))))
        side = 1 if rng.random() < 0.5 else -1
        o = quantize(add(q, scale(norm(add(scale(nrm, side * rng.uniform(0.4, 1.0)), scale(rand_unit(rng), 0.5))),
                                  rng.uniform(3000, 25000))))
        if not in_cube(o):
            continue
        target = q if kind != "behind" else add(o, sub(o, q))
        d = to_dir(sub(target, o))
        t, ins, dist = polygon_t(o, d, nq, off, verts)
        if kind == "hit" and not (t is not None and t > T_EPS + 50 and ins and dist > 50):
            continue
        if kind == "miss" and not (t is not None and t > T_EPS + 50 and not ins and dist > 50):
            continue
        if kind == "behind" and not (t is not None and t < -50):
            continue
        return o, d, nq, off, verts


def rand_exit_ray(rng, dims, cell):
    lo = [-(-k * GT_CUBE // n) for k, n in zip(cell, dims)]
    hi = [-(-(k + 1) * GT_CUBE // n) - 1 for k, n in zip(cell, dims)]
    o = [rng.randint(l, h) for l, h in zip(lo, hi)]
    return o, to_dir(rand_unit(rng))


def gen_kernel_tape(rng):
    M = B["M"]
    exit_dims, exit_cell = [10, 10, 1], [4, 4, 0]
    # a camera like the demo's: 256x256, 38 degrees, looking along +z
    half = 2 ** 28 * math.tan(math.radians(19)) / 256
    cam = [256, 256, 32768, 32768, -90000, 0, 0, 2 ** 28, int(round(half)), 0, 0, 0, int(round(half)), 0]
    words = [B["TAPE_MAGIC"]] + exit_dims + exit_cell + cam
    groups = {}

    def put(g, recs, flatten):
        assert len(recs) <= M
        groups[g] = recs
        words.append(len(recs))
        for rec in recs:
            words.extend(flatten(rec))

    sph = lambda r: list(r[0]) + list(r[1]) + list(r[2]) + [r[3]]
    poly = lambda r: list(r[0]) + list(r[1]) + list(r[2]) + [r[3], len(r[4])] + [x for v in r[4] for x in v]
    for g, kind in ((B["G_SPH_HIT"], "hit"), (B["G_SPH_MISS"], "miss"), (B["G_SPH_BEHIND"], "behind")):
        put(g, [gen_sphere_case(rng, kind) for _ in range(M)], sph)
    for g, kind in ((B["G_TRI_HIT"], "hit"), (B["G_TRI_MISS"], "miss"), (B["G_PLANE_BEHIND"], "behind")):
        put(g, [gen_polygon_case(rng, 3, kind) for _ in range(M)], poly)
    for n in range(B["G_NGON_FIRST_N"], B["G_NGON_LAST_N"] + 1):
        put(B["G_NGON"] + n - B["G_NGON_FIRST_N"], [gen_polygon_case(rng, n, "hit") for _ in range(M)], poly)
    put(B["G_EXIT"], [rand_exit_ray(rng, exit_dims, exit_cell) for _ in range(M)], lambda r: r[0] + r[1])

    def wire():
        return [rng.randint(0, 3), rng.randint(1, 15), rng.randint(0, 15), rng.randint(0, 2),
                rng.randint(0, 4095), rng.randint(0, 4095)] + [rng.randint(0, 65535) for _ in range(3)] + \
            to_dir(rand_unit(rng)) + [rng.randint(0, 255) for _ in range(3)]
    put(B["G_WIRE"], [wire() for _ in range(M)], lambda r: r)

    def isq():  # discriminant-like values: 40..62 significant bits
        return rng.getrandbits(rng.randint(40, 62))
    put(B["G_ISQRT"], [isq() for _ in range(M)], lambda x: [x >> 32, x & 0xFFFFFFFF])
    put(B["G_EYE"], [(rng.randint(0, 255), rng.randint(0, 255)) for _ in range(M)], lambda p: list(p))

    def sfv():  # a > 0 (sqrt), b either sign: magnitudes 1e-2 .. 1e5
        a = f32(10 ** rng.uniform(-2, 5))
        b = f32((1 if rng.random() < 0.5 else -1) * 10 ** rng.uniform(-2, 5))
        return a, b
    put(B["G_SF"], [sfv() for _ in range(M)], lambda p: list(p))

    def div():  # as in gt_hit_sphere: bd (17 x 15 bits) and (-bd - sq) 2^14 / a
        ma, mb = rng.randint(-65535, 65535), rng.randint(-16384, 16384)
        n = rng.randint(-(2 ** 47), 2 ** 47)
        d = 2 ** 28 + rng.randint(-28400, 28400)
        return ma, mb, (n >> 32) & 0xFFFFFFFF, n & 0xFFFFFFFF, d
    put(B["G_DI"], [div() for _ in range(M)], lambda r: list(r))
    return words, groups, (exit_dims, exit_cell, cam)


# ---------------------------------------------------------------- node inputs

DEMO_MATERIALS = [  # scenes/demo.nff: colour, kd, ks, shine, t, ior
    ("floor (light)", (0.85, 0.85, 0.8), 0.8, 0.1, 10, 0, 1.0),
    ("floor (dark)", (0.25, 0.3, 0.45), 0.8, 0.1, 10, 0, 1.0),
    ("red diffuse", (0.9, 0.25, 0.15), 0.75, 0.25, 30, 0, 1.0),
    ("mirror", (0.9, 0.9, 0.9), 0.1, 0.85, 80, 0, 1.0),
    ("glass", (0.95, 0.97, 1.0), 0.05, 0.15, 100, 0.85, 1.5),
]
NODE_CELL, NODE_DIMS = [4, 4, 0], [10, 10, 1]
LIGHTS = [((-400000, 20000, 30000), (1.0, 1.0, 1.0)), ((-300000, 45000, 50000), (0.9, 0.85, 0.8))]


def q15(x):
    return max(0, min(65535, int(round(x * 32768))))


def cell_lo(k, n):
    return -(-k * GT_CUBE // n)


def pixel_home(p, n, cells):
    return (2 * p + 1) * cells // (2 * n)


class NodeScene:
    """Surfaces of one kind inside the node's volume, and packets."""

    def __init__(self, rng, kind, nsurf):
        self.kind, self.n = kind, nsurf
        self.lo = [cell_lo(k, n) for k, n in zip(NODE_CELL, NODE_DIMS)]
        self.hi = [cell_lo(k + 1, n) - 1 for k, n in zip(NODE_CELL, NODE_DIMS)]
        self.surfs = []
        for i in range(nsurf):
            c = [rng.randint(self.lo[0] + 600, self.hi[0] - 600), rng.randint(self.lo[1] + 600, self.hi[1] - 600),
                 rng.randint(2000, 63500)]
            if kind == "sphere":
                self.surfs.append(("sphere", 2 + i % 3, i + 1, c, rng.randint(150, 500)))
            else:
                nv = 3 if kind == "triangle" else 4
                nrm = norm(add(rand_unit(rng), [-1.5, 0, 0]))  # facing -x, so rays from -x see the lit side
                u, v = basis(nrm)
                R = rng.uniform(300, 800)
                a0 = rng.uniform(0, 2 * math.pi)
                verts = [quantize(add(c, add(scale(u, R * math.cos(a0 + 2 * math.pi * k / nv)),
                                             scale(v, R * math.sin(a0 + 2 * math.pi * k / nv))))) for k in range(nv)]
                nq, off = polygon_record(verts)
                self.surfs.append(("polygon", i % 2, i + 1, nq, off, verts))

    def first_hit(self, o, d):
        best = None
        for s in self.surfs:
            if s[0] == "sphere":
                t = sphere_t(o, d, s[3], s[4])[0]
                if t is not None:
                    best = min(best or (t, s), (t, s), key=lambda x: x[0])
            else:
                t, ins, dist = polygon_t(o, d, s[3], s[4], s[5])
                if t is not None and t > T_EPS and ins:
                    best = min(best or (t, s), (t, s), key=lambda x: x[0])
        return best

    def near_any(self, o, d, margin):
        """True if the ray passes within margin of any surface (so that no
        rounding can make it a hit)."""
        dd = [x / 16384.0 for x in d]
        for s in self.surfs:
            if s[0] == "sphere":
                oc = sub(s[3], o)
                t = dot(oc, dd) / dot(dd, dd)
                if t > 0 and math.sqrt(max(0, dot(oc, oc) - t * t * dot(dd, dd))) < s[4] + margin:
                    return True
            else:
                t, ins, dist = polygon_t(o, d, s[3], s[4], s[5])
                if t is not None and t > -margin and (ins or dist < margin):
                    return True
        return False

    def trace_rays(self, rng, count):
        """Primary rays entering through the -x face, leaving through +x, no hit."""
        out = []
        while len(out) < count:
            o = [self.lo[0], rng.randint(self.lo[1] + 800, self.hi[1] - 800), rng.randint(1000, 64500)]
            d = to_dir([1, rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08)])
            if self.near_any(o, d, 20):
                continue
            out.append(("ray", 0, 1, 0, 0, 10, 10, o, d, (255, 255, 255)))
        return out

    def shadow_rays(self, rng, count):
        """Shadow rays toward light 0 (far out at -x), entering through +x, unblocked."""
        out = []
        L = LIGHTS[0][0]
        while len(out) < count:
            o = [self.hi[0], rng.randint(self.lo[1] + 800, self.hi[1] - 800), rng.randint(1000, 64500)]
            d = to_dir(sub(L, o))
            if self.near_any(o, d, 20):
                continue
            out.append(("ray", 1, 1, 0, 0, 10, 10, o, d, (200, 180, 160)))
        return out

    def hit_rays(self, rng, count):
        """Primary rays from the -x face whose first hit is a surface of this
        node, well inside it and inside the node's volume."""
        out = []
        tries = 0
        while len(out) < count and tries < 20000:
            tries += 1
            s = self.surfs[len(out) % len(self.surfs)] if len(out) < len(self.surfs) else rng.choice(self.surfs)
            if s[0] == "sphere":
                c, r = s[3], s[4]
                o = [self.lo[0], min(self.hi[1], max(self.lo[1], c[1] + rng.randint(-2000, 2000))),
                     min(65000, max(500, c[2] + rng.randint(-2000, 2000)))]
                u, v = basis(norm(sub(c, o)))
                a, rad = rng.uniform(0, 2 * math.pi), 0.6 * r * math.sqrt(rng.random())
                target = add(c, add(scale(u, rad * math.cos(a)), scale(v, rad * math.sin(a))))
            else:
                verts = s[5]
                w = [rng.uniform(0.2, 1) for _ in verts]
                target = [sum(wi * vv[a] for wi, vv in zip(w, verts)) / sum(w) for a in range(3)]
                o = [self.lo[0], min(self.hi[1], max(self.lo[1], int(target[1]) + rng.randint(-2000, 2000))),
                     min(65000, max(500, int(target[2]) + rng.randint(-2000, 2000)))]
            d = to_dir(sub(target, o))
            best = self.first_hit(o, d)
            if not best or best[1] is not s:
                continue
            p = add(o, scale([x / 16384.0 for x in d], best[0]))
            if not all(self.lo[a] + 50 <= p[a] <= self.hi[a] - 50 for a in range(2)):
                continue
            if s[0] == "polygon":  # well inside, so the fixed-point test agrees
                t, ins, dist = polygon_t(o, d, s[3], s[4], s[5])
                if dist < 30:
                    continue
            out.append(("ray", 0, 1, 0, 0, 10, 10, o, d, (255, 255, 255), s))
        return out

    def returns(self, rng, count, home):
        out = []
        for _ in range(count):
            if home:
                px, py = rng.randint(103, 127), rng.randint(103, 127)  # home (4, 4): this node
                assert pixel_home(px, 256, 10) == 4 and pixel_home(py, 256, 10) == 4
            else:
                px, py = rng.randint(0, 25), rng.randint(0, 25)  # home (0, 0): forwarded
            out.append(("ret", px, py, [rng.randint(0, 8191) for _ in range(3)]))
        return out

    def tape(self, packets):
        w = [B["NODE_TAPE_MAGIC"]] + NODE_CELL + NODE_DIMS + [256, 256, 5, q15(0.1)] + \
            [q15(x) for x in (0.25, 0.35, 0.55)]
        w.append(len(DEMO_MATERIALS))
        for name, col, kd, ks, shine, t, ior in DEMO_MATERIALS:
            w += [q15(x) for x in col] + [q15(kd), q15(ks), q15(t), shine, int(round(ior * 4096))]
        w.append(len(LIGHTS))
        for pos, col in LIGHTS:
            w += list(pos) + [q15(x) for x in col]
        w.append(len(self.surfs))
        for s in self.surfs:
            if s[0] == "sphere":
                w += [1, s[1], s[2]] + s[3] + [s[4]]
            else:
                w += [2, s[1], s[2]] + s[3] + [s[4], len(s[5])] + [x for v in s[5] for x in v]
        w.append(len(packets))
        for p in packets:
            if p[0] == "ray":
                w += [1] + list(p[1:7]) + list(p[7]) + list(p[8]) + list(p[9])
            else:
                w += [2, p[1], p[2]] + list(p[3])
        return w


# ---------------------------------------------------------------- measurement

REPS = 8      # passes over the inputs in a mean loop
REPS_ONE = 2  # extra calls when each input is timed alone


def slope(img, case, nop, group, first, count, k1, k2):
    """Cycles per call of `case` minus its empty twin, from loops of k1 and
    k2 calls: the difference of the two loop lengths cancels every
    constant (call, dispatch in bench_run, loop entry and exit) and the
    empty twin cancels the loop's own cost per iteration."""
    d0, c2 = img.call("bench_run", case, group, first, count, k2)
    _, c1 = img.call("bench_run", case, group, first, count, k1)
    _, n2 = img.call("bench_run", nop, group, first, count, k2)
    _, n1 = img.call("bench_run", nop, group, first, count, k1)
    return ((c2 - c1) - (n2 - n1)) / (k2 - k1), d0


def timed(img, case, nop, group, count, reps=REPS, first=0, each=True):
    """Mean, min and max cycles per call of `case` over `count` inputs."""
    k = count * reps
    mean, d0 = slope(img, case, nop, group, first, count, count, count + k)
    per = []
    if each:
        for j in range(first, first + count):
            per.append(slope(img, case, nop, group, j, 1, 1, 1 + REPS_ONE)[0])
        if abs(sum(per) / len(per) - mean) > 0.01:
            raise RuntimeError("case %d: loop mean %.2f but mean of single inputs %.2f" % (case, mean, sum(per) / len(per)))
    return {"mean": mean, "min": min(per) if per else mean, "max": max(per) if per else mean, "d0": d0,
            "k": count + k, "n": count}


def check_alignment(img, case, group, count):
    """One pass of a case with every data access traced: a 68000 raises an
    address error on an odd word or long access, Musashi (as built in
    machine68k) does not, so look for them."""
    img.align_check = True
    try:
        img.call("bench_run", case, group, 0, count, count)
    finally:
        img.align_check = False


def counters(img):
    n, _ = img.call("bench_run", B["C_NODE_HOST"], HMSG["COUNTERS_REQ"], 0, 1, 0)
    data = img.read_bytes("bench_hostmsg", n)
    if hl.message_type(data) != HMSG["COUNTERS"]:
        raise RuntimeError("no COUNTERS reply")
    vals = list(hl.decode_counters(data).values())
    return {name: vals[i] for name, i in CTR.items()}


def status_nsurf(img):
    n, _ = img.call("bench_run", B["C_NODE_HOST"], HMSG["STATUS_REQ"], 0, 1, 0)
    data = img.read_bytes("bench_hostmsg", n)
    if hl.message_type(data) != HMSG["STATUS"]:
        raise RuntimeError("no STATUS reply")
    s = hl.decode_status(data)
    return s.surfaces, s.flags


def stats(img):
    return img.read_words("bench_stats", B["S_WORDS"], signed=False)


def ctr_delta(a, b):
    return {k: b[k] - a[k] for k in a if k != "MAX_CHAIN"}


def run_node_events(img, scene, rng_seed, log, profile=False):
    """Configure a node with `scene`, then time each kind of event."""
    rng = random.Random(rng_seed)
    n_each = 16  # a power of two: the fake port's slices wrap with an AND
    trace = scene.trace_rays(rng, n_each)
    shadow = scene.shadow_rays(rng, n_each)
    hits = scene.hit_rays(rng, 12)
    ret_fwd = scene.returns(rng, n_each, home=False)
    ret_abs = scene.returns(rng, n_each, home=True)
    packets = trace + shadow + hits + ret_fwd + ret_abs
    slices = {}
    pos = 0
    for name, lst in (("trace", trace), ("shadow", shadow), ("hit", hits), ("ret_fwd", ret_fwd), ("ret_abs", ret_abs)):
        slices[name] = (pos, len(lst))
        pos += len(lst)
    words = scene.tape(packets)
    img.write_words("bench_tape", words)
    rc, _ = img.call("bench_node_setup")
    img.write_words("bench_node_backlog", [4])
    if rc != len(packets):
        raise RuntimeError("bench_node_setup: %d" % (rc - 2**32 if rc >= 2**31 else rc))
    st = stats(img)
    if st[B["S_HOST_ERRORS"]]:
        raise RuntimeError("the node reported %d host errors during set-up" % st[B["S_HOST_ERRORS"]])
    nsurf, flags = status_nsurf(img)
    if nsurf != scene.n or flags & 1:
        raise RuntimeError("node stored %d surfaces (want %d), flags %#x" % (nsurf, scene.n, flags))
    res = {}
    S, K = B["C_NODE_STEP"], B["C_NOP_STEP"]

    def loop_event(name, link, want):
        first, count = slices[name]
        # One untimed step first: the node polls its inputs round-robin from
        # the one after the last that delivered, so every timed step starts
        # in the steady state of a stream of packets on this link (the six
        # other inputs are probed, found empty, before this one).
        img.call("bench_run", S, link, first, 1, 1)
        before_st, before = stats(img), counters(img)
        r = timed(img, S, K, link, count, reps=4, first=first, each=False)
        after_st, after = stats(img), counters(img)
        if r["d0"] != 0:
            raise RuntimeError("%s: %d packets were not taken" % (name, r["d0"]))
        dc = ctr_delta(before, after)
        r["k"] = count + (count + 4 * count)  # the two loops of slope()
        for key, val in want(r["k"]).items():
            if dc[key] != val:
                raise RuntimeError("%s (%s %d): counter %s moved by %d, expected %d"
                                   % (name, scene.kind, scene.n, key, dc[key], val))
        r["tests_per_pass"] = dc["INTERSECTION_TESTS"] / r["k"]
        r["tx"] = [a - b for a, b in zip(after_st, before_st)]
        # each packet alone, for min..max; and the single-step method the
        # hits use (one step minus one empty step) must give the same
        per = []
        for j in range(first, first + count):
            per.append(slope(img, S, K, link, j, 1, 1, 3)[0])
        _, c1 = img.call("bench_run", S, link, first, 1, 1)
        _, c0 = img.call("bench_run", K, link, first, 1, 1)
        if c1 - c0 != per[0]:
            raise RuntimeError("%s: one timed step %d, slope %.1f: the dispatch is not equal" % (name, c1 - c0, per[0]))
        if abs(sum(per) / len(per) - r["mean"]) > 0.01:
            raise RuntimeError("%s: loop mean %.2f, mean of single packets %.2f" % (name, r["mean"], sum(per) / len(per)))
        r["min"], r["max"] = min(per), max(per)
        res[name] = r

    k_tx = lambda link: B["S_TX_RAY"] + link
    loop_event("trace", LINK_XM, lambda k: {"RAY_PASSES": k, "INTERSECTION_TESTS": k * scene.n, "END_HIT": 0,
                                            "RETURN_PASSES": 0})
    if res["trace"]["tx"][k_tx(LINK_XP)] != res["trace"]["k"]:
        raise RuntimeError("trace rays did not all leave through +x")
    loop_event("shadow", LINK_XP, lambda k: {"RAY_PASSES": k, "INTERSECTION_TESTS": k * scene.n,
                                             "END_BLOCKED": 0, "END_REACHED": 0})
    if res["shadow"]["tx"][k_tx(LINK_XM)] != res["shadow"]["k"]:
        raise RuntimeError("shadow rays did not all leave through -x")
    loop_event("ret_fwd", LINK_XP, lambda k: {"RETURN_PASSES": k, "ABSORBED": 0, "RAY_PASSES": 0})
    if res["ret_fwd"]["tx"][B["S_TX_RET"] + LINK_XM] != res["ret_fwd"]["k"]:
        raise RuntimeError("returns were not all forwarded through -x")
    loop_event("ret_abs", LINK_XP, lambda k: {"RETURN_PASSES": k, "ABSORBED": k, "RAY_PASSES": 0})

    # Hits: a hit puts its children (shadow, reflected, refracted rays) in
    # the node's own queue, which the next steps would serve, so each hit
    # is one timed gt_node_step call of its own; the children are then
    # drained by untimed steps before the next hit.
    first, count = slices["hit"]
    _, c0 = img.call("bench_run", K, LINK_XM, first, 1, 1)
    hit_rows = []
    warm = slices["trace"][0]
    for j in range(first, first + count):
        img.call("bench_run", S, LINK_XM, warm, 1, 1)  # steady-state polling, as for the passes
        before = counters(img)
        _, c1 = img.call("bench_run", S, LINK_XM, j, 1, 1)
        mid = counters(img)
        img.call("bench_run", B["C_NODE_DRAIN"], 0, 0, 1, 0)
        dc = ctr_delta(before, mid)
        if dc["RAY_PASSES"] != 1 or dc["END_HIT"] != 1:
            raise RuntimeError("hit ray %d (%s %d) did not end at a hit: %s" % (j, scene.kind, scene.n, dc))
        created = {k: dc[k] for k in ("SHADOW", "REFLECTED", "REFRACTED", "RETURNS")}
        surf = packets[j][10]
        hit_rows.append({"cycles": c1 - c0, "tests": dc["INTERSECTION_TESTS"], "material": surf[1],
                         "created": created})
    res["hit"] = hit_rows
    # where the cycles of one step go (after a warm step, as for the timing)
    res["profile"] = {}
    if profile:
        for name, link in (("trace", LINK_XM), ("ret_fwd", LINK_XP), ("hit", LINK_XM)):
            first = slices[name][0]
            img.call("bench_run", S, link, slices["trace"][0] if name == "hit" else first, 1, 1)
            prof = img.profile("bench_run", S, link, first, 1, 1)
            base = img.profile("bench_run", K, link, first, 1, 1)
            for fn in ("bench_run", "loop_step"):  # the loop around the step
                prof[fn] = prof.get(fn, 0) - base.get(fn, 0)
            res["profile"][name] = {fn: c for fn, c in prof.items() if c > 0}
            img.call("bench_run", B["C_NODE_DRAIN"], 0, 0, 1, 0)
    # an idle step: nothing waiting anywhere (host link and 7 inputs polled)
    res["idle"] = timed(img, S, K, GT_LINKS, 1, reps=4, first=0, each=False)
    # one traced step of each kind: no odd-address word or long access
    img.align_check = True
    try:
        for name, link in (("trace", LINK_XM), ("shadow", LINK_XP), ("ret_fwd", LINK_XP), ("ret_abs", LINK_XP),
                           ("hit", LINK_XM)):
            img.call("bench_run", S, link, slices[name][0], 1, 1)
            img.call("bench_run", B["C_NODE_DRAIN"], 0, 0, 1, 0)
    finally:
        img.align_check = False
    return res


def fit_line(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    a = my - b * mx
    resid = max(abs(a + b * x - y) for x, y in zip(xs, ys))
    return a, b, resid


# ---------------------------------------------------------------- soft-float check on the target


def sf_expected(op, a, b):
    fa, fb = bits_f(a), bits_f(b)
    nan = float("nan")
    if op == B["SF_ADD"]:
        r = fa + fb
    elif op == B["SF_SUB"]:
        r = fa - fb
    elif op == B["SF_MUL"]:
        r = fa * fb
    elif op == B["SF_DIV"]:
        if fb == 0:
            r = nan if (fa == 0 or math.isnan(fa)) else math.copysign(math.inf, fa) * math.copysign(1, fb)
        else:
            r = fa / fb
    elif op == B["SF_SQRT"]:
        r = fa if (fa == 0 or math.isnan(fa)) else (math.sqrt(fa) if fa > 0 else nan)
    elif op == B["SF_I2F"]:
        return f32(float(a - 2**32 if a >= 2**31 else a))
    elif op == B["SF_F2I"]:
        return int(fa) & 0xFFFFFFFF
    else:
        return (int(fa < fb) | int(fa <= fb) << 1 | int(fa > fb) << 2 | int(fa >= fb) << 3 |
                int(fa == fb) << 4 | int(fa != fb) << 5)
    # IEEE double has 53 >= 2*24 + 2 bits, so the double result rounded
    # to single is the correctly rounded single result for + - * / sqrt.
    return f32(r)


def check_softfloat_on_target(img, rng, n=4000):
    """The 68000 build of softfloat68k.c against Python's IEEE doubles
    rounded to single: catches anything the host test cannot (the m68k
    compiler, calling convention, 68000 code)."""
    total = 0
    specials = [0, 0x80000000, 1, 0x007FFFFF, 0x00800000, 0x3F800000, 0xBF800000, 0x7F7FFFFF, 0x7F800000,
                0xFF800000, 0x7FC00000, 0x00400000, 0x4B800000]
    for op in (B["SF_ADD"], B["SF_SUB"], B["SF_MUL"], B["SF_DIV"], B["SF_SQRT"], B["SF_CMP"], B["SF_I2F"],
               B["SF_F2I"]):
        pairs = [(a, b) for a in specials for b in specials]
        while len(pairs) < n:
            if op == B["SF_F2I"]:
                e = rng.randint(100, 157)
                pairs.append(((rng.getrandbits(1) << 31) | (e << 23) | rng.getrandbits(23), 0))
            elif op == B["SF_I2F"]:
                pairs.append((rng.getrandbits(rng.randint(1, 32)), 0))
            elif rng.random() < 0.5:
                pairs.append((rng.getrandbits(32), rng.getrandbits(32)))
            else:
                e = rng.randint(1, 254)
                a = (rng.getrandbits(1) << 31) | (e << 23) | rng.getrandbits(23)
                e2 = max(1, min(254, e + rng.randint(-30, 30)))
                b = (rng.getrandbits(1) << 31) | (e2 << 23) | rng.getrandbits(23)
                pairs.append((a, b))
        if op == B["SF_F2I"]:
            pairs = [(a, b) for a, b in pairs if not math.isnan(bits_f(a)) and abs(bits_f(a)) < 2**31]
        img.write_words("bench_tape", [x for p in pairs for x in p])
        rc, _ = img.call("bench_run", B["C_SF_CHECK"], op, 0, len(pairs), 0)
        if rc != 0:
            raise RuntimeError("sf_check %d: %d" % (op, rc))
        got = img.read_words("bench_tape", 2 * len(pairs), signed=False)[0::2]
        for (a, b), g in zip(pairs, got):
            want = sf_expected(op, a, b)
            if op in (B["SF_ADD"], B["SF_SUB"], B["SF_MUL"], B["SF_DIV"], B["SF_SQRT"]) and \
                    math.isnan(bits_f(want)):
                ok = math.isnan(bits_f(g))
            else:
                ok = g == want
            if not ok:
                raise RuntimeError("68000 soft float op %d on %08x %08x: got %08x, want %08x" % (op, a, b, g, want))
        total += len(pairs)
    return total


# ---------------------------------------------------------------- the kernel benchmark


def kernel_results(img, groups, hdr):
    """Read bench_setup's answers and compare them with each other and with
    the double-precision answers."""
    M = B["M"]
    out = {}
    res = img.read_words("bench_res", B["NGROUPS"] * M * B["RES_WORDS"])
    get = lambda g, j: res[(g * M + j) * B["RES_WORDS"]:(g * M + j + 1) * B["RES_WORDS"]]
    geo = [B["G_SPH_HIT"], B["G_SPH_MISS"], B["G_SPH_BEHIND"], B["G_TRI_HIT"], B["G_TRI_MISS"], B["G_PLANE_BEHIND"]]
    geo += [B["G_NGON"] + i for i in range(B["G_NGON_LAST_N"] - B["G_NGON_FIRST_N"] + 1)]
    for g in geo:
        st = {"n": 0, "hits_fix": 0, "hits_flt": 0, "disagree": 0, "max_dt": 0.0, "max_rel": 0.0,
              "max_err_fix": 0.0, "max_err_flt": 0.0}
        for j, rec in enumerate(groups[g]):
            hit, t, fhit, ft = get(g, j)
            ft = bits_f(ft)
            if len(rec) == 4:
                exact = sphere_t(*rec)[0]
            else:
                exact, ins, _ = polygon_t(rec[0], rec[1], rec[2], rec[3], rec[4])
                exact = exact if (exact is not None and exact > T_EPS and ins) else None
            st["n"] += 1
            st["hits_fix"] += hit
            st["hits_flt"] += fhit
            if bool(hit) != bool(fhit) or bool(hit) != (exact is not None):
                st["disagree"] += 1
                continue
            if hit:
                st["max_dt"] = max(st["max_dt"], abs(t - ft))
                st["max_rel"] = max(st["max_rel"], abs(t - ft) / max(1.0, exact))
                st["max_err_fix"] = max(st["max_err_fix"], abs(t - exact))
                st["max_err_flt"] = max(st["max_err_flt"], abs(ft - exact))
        out[g] = st
        if st["disagree"]:
            raise RuntimeError("group %d: fixed point, float and the exact answer disagree on %d of %d hit/miss"
                               % (g, st["disagree"], st["n"]))
        # The float kernel rounds every step to 24 bits, the fixed one is
        # exact up to the square root and the final division; both must be
        # within a few units (and a few 1e-5 of t) of the exact root.
        if st["max_dt"] > 4 + 1e-4 * 65536 * 2:
            raise RuntimeError("group %d: fixed and float t differ by %.2f" % (g, st["max_dt"]))
    # exit, wire, isqrt, eye: plain checks against Python
    dims, cell, cam = hdr
    for j, (o, d) in enumerate(groups[B["G_EXIT"]]):
        t = get(B["G_EXIT"], j)[0]
        # t is the smallest t >= 0 at which o + floor(t d / 2^14) is past the cell
        best = None
        for a in range(3):
            if d[a] > 0:
                b = cell_lo(cell[a] + 1, dims[a])
                ta = 0 if o[a] >= b else -(-((b - o[a]) << 14) // d[a])
            elif d[a] < 0:
                b = cell_lo(cell[a], dims[a])
                ta = 0 if o[a] < b else (((o[a] - b) << 14) // (-d[a])) + 1
            else:
                continue
            best = ta if best is None else min(best, ta)
        if t != min(best, 0x7FFFFFFF):
            raise RuntimeError("gt_cell_exit %d: %d, expected %d" % (j, t, best))
    for j in range(len(groups[B["G_WIRE"]])):
        enc, dec, same, _ = get(B["G_WIRE"], j)
        if enc != 20 or dec != 0 or same != 1:
            raise RuntimeError("ray packet %d: encode %d decode %d round trip %d" % (j, enc, dec, same))
    for j, x in enumerate(groups[B["G_ISQRT"]]):
        if get(B["G_ISQRT"], j)[0] & 0xFFFFFFFF != math.isqrt(x):
            raise RuntimeError("gt_isqrt64(%d) wrong" % x)
    for j in range(len(groups[B["G_EYE"]])):
        if get(B["G_EYE"], j)[0] != 1:
            raise RuntimeError("eye ray %d missed the cube" % j)
    for j, (a, b) in enumerate(groups[B["G_SF"]]):
        if get(B["G_SF"], j)[0] & 0xFFFFFFFF != f32(bits_f(a) * bits_f(b)):
            raise RuntimeError("soft-float product %d wrong" % j)
    for j, (ma, mb, hi, lo, d) in enumerate(groups[B["G_DI"]]):
        r = [x & 0xFFFFFFFF for x in get(B["G_DI"], j)]
        p = (ma * mb) & (2**64 - 1)
        n = ((hi << 32) | lo)
        n = n - 2**64 if n >= 2**63 else n
        q = abs(n) // d * (1 if n >= 0 else -1) & (2**64 - 1)
        if r != [p >> 32, p & 0xFFFFFFFF, q >> 32, q & 0xFFFFFFFF]:
            raise RuntimeError("__muldi3/__divdi3 record %d wrong" % j)
    return out


KERNEL_ROWS = [
    # (key, label, fixed case, fixed nop, float case, float nop, group)
    ("sph_hit", "ray-sphere (hit)", "FIX_SPHERE", "NOP_HIT", "FLT_SPHERE", "NOP_FHIT", "G_SPH_HIT"),
    ("sph_miss", "ray-sphere (miss, disc < 0)", "FIX_SPHERE", "NOP_HIT", "FLT_SPHERE", "NOP_FHIT", "G_SPH_MISS"),
    ("sph_behind", "ray-sphere (miss, moving away)", "FIX_SPHERE", "NOP_HIT", "FLT_SPHERE", "NOP_FHIT", "G_SPH_BEHIND"),
    ("tri_hit", "ray-polygon, triangle (hit)", "FIX_POLYGON", "NOP_HIT", "FLT_POLYGON", "NOP_FHIT", "G_TRI_HIT"),
    ("tri_miss", "ray-polygon, triangle (plane hit, outside)", "FIX_POLYGON", "NOP_HIT", "FLT_POLYGON", "NOP_FHIT",
     "G_TRI_MISS"),
    ("plane_behind", "ray-polygon (plane behind the ray)", "FIX_POLYGON", "NOP_HIT", "FLT_POLYGON", "NOP_FHIT",
     "G_PLANE_BEHIND"),
]
OTHER_ROWS = [
    ("tri_beyond", "ray-polygon, triangle (plane beyond the search's bound: refused by one product)",
     "FIX_POLYGON_NEAR", "NOP_HIT", "G_TRI_HIT"),
    ("exit", "volume exit (gt_cell_exit_box, the node's faces kept)", "EXIT", "NOP_EXIT", "G_EXIT"),
    ("encode", "ray packet encode (gt_ray_encode)", "ENCODE", "NOP_ENCODE", "G_WIRE"),
    ("decode", "ray packet decode (gt_ray_decode)", "DECODE", "NOP_DECODE", "G_WIRE"),
    ("isqrt", "gt_isqrt64 (40..62-bit operand)", "ISQRT64", "NOP_ISQRT", "G_ISQRT"),
    ("eye", "eye ray (gt_eye_ray, 256x256 camera)", "EYE", "NOP_EYE", "G_EYE"),
    ("muldi3", "__muldi3 (17 x 15-bit, as in oc.d)", "MULDI3", "NOP_DI", "G_DI"),
    ("divdi3", "__divdi3 (48 / 29-bit, as in t0)", "DIVDI3", "NOP_DI", "G_DI"),
    ("sf_add", "soft float: add (__addsf3)", "SF_ADD", "NOP_SF2", "G_SF"),
    ("sf_mul", "soft float: multiply (__mulsf3)", "SF_MUL", "NOP_SF2", "G_SF"),
    ("sf_div", "soft float: divide (__divsf3)", "SF_DIV", "NOP_SF2", "G_SF"),
    ("sf_sqrt", "soft float: sqrtf", "SF_SQRT", "NOP_SF1", "G_SF"),
    ("sf_lt", "soft float: compare (__ltsf2)", "SF_LT", "NOP_SFCMP", "G_SF"),
]


def bench_kernels(img, groups, log):
    M = B["M"]
    r = {}
    for key, label, fc, fn, lc, ln, g in KERNEL_ROWS:
        fx = timed(img, B["C_" + fc], B["C_" + fn], B[g], M)
        fl = timed(img, B["C_" + lc], B["C_" + ln], B[g], M)
        r[key] = (label, fx, fl)
    ngon = []
    for n in range(B["G_NGON_FIRST_N"], B["G_NGON_LAST_N"] + 1):
        g = B["G_NGON"] + n - B["G_NGON_FIRST_N"]
        fx = timed(img, B["C_FIX_POLYGON"], B["C_NOP_HIT"], g, M)
        fl = timed(img, B["C_FLT_POLYGON"], B["C_NOP_FHIT"], g, M)
        ngon.append((n, fx, fl))
    r["ngon"] = ngon
    for key, label, c, nop, g in OTHER_ROWS:
        r[key] = (label, timed(img, B["C_" + c], B["C_" + nop], B[g], M), None)
    # sanity of the loops' return values: hits counted by the timed loops
    for key in ("sph_hit", "tri_hit"):
        if r[key][1]["d0"] != r[key][1]["k"] or r[key][2]["d0"] != r[key][2]["k"]:
            raise RuntimeError("%s: not every timed call hit" % key)
    for key in ("sph_miss", "sph_behind", "tri_miss", "plane_behind"):
        if r[key][1]["d0"] != 0 or r[key][2]["d0"] != 0:
            raise RuntimeError("%s: a timed miss hit" % key)
    if r["tri_beyond"][1]["d0"] != 0:
        raise RuntimeError("tri_beyond: a hit past the bound")
    return r


def alignment_pass(img):
    M = B["M"]
    for c, g in (("FIX_SPHERE", "G_SPH_HIT"), ("FLT_SPHERE", "G_SPH_HIT"), ("FIX_POLYGON", "G_TRI_HIT"),
                 ("FLT_POLYGON", "G_TRI_HIT"), ("EXIT", "G_EXIT"), ("ENCODE", "G_WIRE"), ("DECODE", "G_WIRE"),
                 ("ISQRT64", "G_ISQRT"), ("EYE", "G_EYE"), ("SF_DIV", "G_SF"), ("SF_SQRT", "G_SF"),
                 ("DIVDI3", "G_DI")):
        check_alignment(img, B["C_" + c], B[g], M)
    check_alignment(img, B["C_FIX_POLYGON"], B["G_NGON_LAST_N"] - B["G_NGON_FIRST_N"] + B["G_NGON"], M)


# ---------------------------------------------------------------- report

def us(c):
    return c / (CLOCK_HZ / 1e6)


def fmt(c):
    return "%.0f" % c


def rng_txt(r):
    return "%s (%s..%s)" % (fmt(r["mean"]), fmt(r["min"]), fmt(r["max"]))


def node_models(node):
    """Per-event costs from the node runs: a + b N fits for the passes."""
    out = {}
    for kind in ("sphere", "triangle", "quad"):
        for ev in ("trace", "shadow"):
            ns = sorted(node[kind])
            ys = [node[kind][n][ev]["mean"] for n in ns]
            out[(kind, ev)] = fit_line(ns, ys) + (ns, ys)
    ret = {}
    for ev in ("ret_fwd", "ret_abs"):
        vals = [node[k][n][ev]["mean"] for k in node for n in node[k]]
        ret[ev] = (sum(vals) / len(vals), min(vals), max(vals))
    out["ret"] = ret
    # a hit's extra cost over a no-hit pass with the same number of tests
    extra = {}
    for kind in node:
        for n in node[kind]:
            a, b = out[(kind, "trace")][0], out[(kind, "trace")][1]
            for h in node[kind][n]["hit"]:
                mat = DEMO_MATERIALS[h["material"]][0]
                extra.setdefault((kind, mat), []).append(h["cycles"] - (a + b * h["tests"]))
    out["hit_extra"] = extra
    return out


def projection(stats_path, model, kern):
    st = json.load(open(stats_path))
    a_lo = min(model[(k, "trace")][0] for k in ("sphere", "triangle", "quad"))
    a_hi = max(model[(k, "trace")][0] for k in ("sphere", "triangle", "quad"))
    b_sph = model[("sphere", "trace")][1]
    b_quad = model[("quad", "trace")][1]
    c_ret = model["ret"]["ret_fwd"][0]
    extras = [x for v in model["hit_extra"].values() for x in v]
    h = sum(extras) / len(extras)
    total_hits = st["ray_ends"]["hit"]
    total_tests = sum(n["intersection_tests"] for n in st["nodes"]) or 1
    rows = []
    for nd in st["nodes"]:
        hits = total_hits * nd["intersection_tests"] / total_tests
        lo = nd["ray_passes"] * a_lo + nd["intersection_tests"] * min(b_sph, b_quad) + \
            nd["return_passes"] * c_ret + hits * h
        hi = nd["ray_passes"] * a_hi + nd["intersection_tests"] * max(b_sph, b_quad) + \
            nd["return_passes"] * c_ret + hits * h
        rows.append((hi, lo, nd, hits))
    rows.sort(key=lambda x: -x[0])
    return st, rows, (a_lo, a_hi, b_sph, b_quad, c_ret, h)


def write_report(path, args, runs, sf_checks, align_ok):
    main_opt = args.opts[0]
    R = runs[main_opt]
    kern = R["kern"]
    L = []
    w = L.append
    w("# 68000 cycle counts of the node kernels")
    w("")
    w("Generated by `make bench-68k` (bench/m68k/run_bench.py); every number below was measured by that run.")
    w("Cycles are MC68000 clock cycles counted by Musashi (machine68k %s); microseconds are at the Calgary"
      % args.m68k_version)
    w("node's 10 MHz. \"mean (min..max)\" is over %d different inputs per row (fixed seeds). Source tree: %s."
      % (B["M"], args.source))
    w("")
    w("## Kernels: fixed point against soft float (-%s)" % main_opt)
    w("")
    w("| kernel | fixed cycles | soft-float cycles | float / fixed | fixed us | soft-float us |")
    w("|---|---|---|---|---|---|")
    for key, *_ in KERNEL_ROWS:
        label, fx, fl = kern[key]
        w("| %s | %s | %s | %.2f | %.0f | %.0f |" % (label, rng_txt(fx), rng_txt(fl), fl["mean"] / fx["mean"],
                                                   us(fx["mean"]), us(fl["mean"])))
    ng = kern["ngon"]
    fa, fb, fres = fit_line([n - 2 for n, _, _ in ng], [f["mean"] for _, f, _ in ng])
    la, lb, lres = fit_line([n - 2 for n, _, _ in ng], [f["mean"] for _, _, f in ng])
    w("| ray-polygon, per vertex (slope b of a + b (n - 2), n = 3..12, hit) | %.0f | %.0f | %.2f | %.1f | %.1f |"
      % (fb, lb, lb / fb, us(fb), us(lb)))
    w("| ray-polygon without the fan's triangles (a of that fit) | %.0f | %.0f | %.2f | %.0f | %.0f |"
      % (fa, la, la / fa, us(fa), us(la)))
    w("")
    w("Ray-polygon against the number of vertices n (point inside; the fan test has no early exit, inside")
    w("or out, and tests n - 2 triangles): the least-squares fit a + b (n - 2) is off by at most %.0f"
      % fres)
    w("(fixed) and %.0f (float) cycles. a is the plane intersection, the point on the ray and the fan's set-up." % lres)
    w("")
    w("| n | " + " | ".join(str(n) for n, _, _ in ng) + " |")
    w("|---|" + "---|" * len(ng))
    w("| fixed | " + " | ".join(fmt(f["mean"]) for _, f, _ in ng) + " |")
    w("| soft float | " + " | ".join(fmt(f["mean"]) for _, _, f in ng) + " |")
    w("| float / fixed | " + " | ".join("%.2f" % (l["mean"] / f["mean"]) for _, f, l in ng) + " |")
    w("")
    w("Other kernels and helpers (no float twin):")
    w("")
    w("| kernel | cycles | us |")
    w("|---|---|---|")
    for key, *_ in OTHER_ROWS:
        label, r, _ = kern[key]
        w("| %s | %s | %.1f |" % (label, rng_txt(r), us(r["mean"])))
    w("")
    if len(args.opts) > 1:
        w("### The same kernels at each optimisation level")
        w("")
        w("firmware/port/m68k/build.mk builds the node image with -Os; the issue asked for -O2.")
        w("")
        w("| kernel | " + " | ".join("fixed -%s | soft float -%s" % (o, o) for o in args.opts) + " |")
        w("|---|" + "---|---|" * len(args.opts))
        for key, *_ in KERNEL_ROWS:
            cells = []
            for o in args.opts:
                _, fx, fl = runs[o]["kern"][key]
                cells += [fmt(fx["mean"]), fmt(fl["mean"])]
            w("| %s | %s |" % (kern[key][0], " | ".join(cells)))
        cells = []
        for o in args.opts:
            ng_ = runs[o]["kern"]["ngon"]
            xs = [n - 2 for n, _, _ in ng_]
            cells += ["%.0f" % fit_line(xs, [f["mean"] for _, f, _ in ng_])[1],
                      "%.0f" % fit_line(xs, [f["mean"] for _, _, f in ng_])[1]]
        w("| ray-polygon, per vertex | %s |" % " | ".join(cells))
        for key, *_ in OTHER_ROWS:
            cells = []
            for o in args.opts:
                cells += [fmt(runs[o]["kern"][key][1]["mean"]), ""]
            w("| %s | %s |" % (kern[key][0], " | ".join(cells)))
        w("")
    # ratios
    w("## The fixed-point speed-up over soft float")
    w("")
    for o in args.opts:
        k = runs[o]["kern"]
        parts = []
        for key in ("sph_hit", "sph_miss", "tri_hit", "tri_miss"):
            parts.append("%s %.2f" % (k[key][0], k[key][2]["mean"] / k[key][1]["mean"]))
        ng = k["ngon"]
        b1 = fit_line([n - 2 for n, _, _ in ng], [f["mean"] for _, f, _ in ng])[1]
        b2 = fit_line([n - 2 for n, _, _ in ng], [f["mean"] for _, _, f in ng])[1]
        parts.append("per polygon vertex %.2f" % (b2 / b1))
        w("- -%s: float / fixed = %s." % (o, "; ".join(parts)))
    w("")
    w("Berlin (SIGGRAPH '85 course notes) measured 32-bit fixed point at about 2x and 16-bit at about 6x")
    w("floating point on an IBM PC, whose floating point was the 8087 coprocessor. Here the float side is")
    w("software on the 68000 itself, which has no FPU, so the comparison is a different one: the node's")
    w("ray-sphere kernel is the 32/64-bit kind (int64 products, `__muldi3`, `__divdi3`, `gt_isqrt64`), while")
    w("the polygon containment fan is Berlin's 16-bit kind (one `muls.w` per product); the per-vertex row")
    w("isolates that 16-bit part.")
    w("")
    # node
    w("## A ray pass through a node (whole gt_node_step, -%s)" % main_opt)
    w("")
    w("A real `gt_node` (gt_node_init, then CONFIG, the five materials of scenes/demo.nff, two lights,")
    w("the surfaces and SETUP_END through its host link, as host/gt_render.c sends them) at cell (4,4,0) of")
    w("a 10x10 array, over an in-memory port: packets wait in its -x or +x mailbox, a sent packet is copied")
    w("into a per-link buffer (as into dual-ported RAM) and counted. One step = one `gt_node_step` call:")
    w("polling the host link and the seven inputs, decoding, the surface tests, the volume exit,")
    w("planning, encoding and handing the packet to the port. Every run is checked against the node's")
    w("own COUNTERS (passes, intersection tests, ends) and the port's packet counts.")
    w("")
    node = R["node"]
    model = R["model"]
    w("| event | surfaces | N = 1 | N = 10 | N = 50 | fit a + b N: a | b (per test) |")
    w("|---|---|---|---|---|---|---|")
    for ev, evl in (("trace", "ray pass, no hit (eye/reflected ray, exits to a neighbour)"),
                    ("shadow", "shadow ray pass, not blocked (exits to a neighbour)")):
        for kind in ("sphere", "triangle", "quad"):
            a, b, res, ns, ys = model[(kind, ev)]
            w("| %s | %ss | %s | %.0f | %.0f |" % (evl, kind, " | ".join(rng_txt(node[kind][n][ev]) for n in ns),
                                                   a, b))
    for ev, evl in (("ret_fwd", "return pass, handed on toward its home node"),
                    ("ret_abs", "return pass, added into a pixel here")):
        m_, lo, hi = model["ret"][ev]
        w("| %s | any | %.0f (all configurations: %.0f..%.0f) | | | | |" % (evl, m_, lo, hi))
    w("")
    w("A hit with shading (one gt_node_step; children go to the node's own queue and are then served by")
    w("further, untimed steps). \"extra\" = the step's cycles minus a no-hit pass with the same number of")
    w("tests (a + b tests from the table above), i.e. the hit's own test result, the hit point, its")
    w("ownership check, `gt_shade_hit` (normal, two lights, shadow rays, reflection/refraction) and")
    w("planning the children:")
    w("")
    w("Hits from the configurations with N = 1, 10 and 50 surfaces together, so the step cycles spread")
    w("with N; the extra does not:")
    w("")
    w("| surface | material | hits timed | step cycles mean (min..max) | extra mean (min..max) | rays created per hit |")
    w("|---|---|---|---|---|---|")
    hit_groups = {}
    for kind in node:
        for n in node[kind]:
            for h in node[kind][n]["hit"]:
                hit_groups.setdefault((kind, DEMO_MATERIALS[h["material"]][0]), []).append(h)
    for (kind, mat), hs in sorted(hit_groups.items()):
        cyc = [h["cycles"] for h in hs]
        ex = model["hit_extra"][(kind, mat)]
        made = {}
        for h in hs:
            for key, v in h["created"].items():
                made[key] = made.get(key, 0) + v
        made_txt = ", ".join("%s %.1f" % (key.lower(), v / len(hs)) for key, v in made.items() if v)
        w("| %s | %s | %d | %.0f (%d..%d) | %.0f (%.0f..%.0f) | %s |" % (
            kind, mat, len(hs), sum(cyc) / len(cyc), min(cyc), max(cyc), sum(ex) / len(ex), min(ex), max(ex),
            made_txt))
    w("")
    idle = [node[k][n]["idle"]["mean"] for k in node for n in node[k]]
    w("An idle step (nothing waiting: the host link and all seven inputs polled) costs %.0f cycles. Every"
      % (sum(idle) / len(idle)))
    w("pass above is timed in the steady state of a stream of packets on one link: the round-robin scan")
    w("starts after that link, so each step first probes the six other inputs and finds them empty.")
    w("")
    w("Where the cycles of one step go (10 surfaces; each function's own cycles, callees counted")
    w("separately; one step traced instruction by instruction):")
    w("")
    for kind in ("sphere", "quad"):
        prof = node[kind][10]["profile"]
        for ev, evl in (("trace", "ray pass, no hit"), ("ret_fwd", "return pass, handed on"),
                        ("hit", "ray pass with a hit and shading")):
            if ev not in prof or (kind == "quad" and ev != "hit"):
                continue
            p_ = prof[ev]
            tot = sum(p_.values())
            top = sorted(p_.items(), key=lambda x: -x[1])[:9]
            w("- %s, %ss (%d cycles): %s." % (evl, kind, tot, ", ".join(
                "`%s` %d (%.0f%%)" % (fn, c, 100.0 * c / tot) for fn, c in top)))
    w("")
    # per-event costs
    w("## Per-event costs for a frame-time projection")
    w("")
    w("Busiest node's time ~ ray_passes x A + intersection_tests x B + return_passes x C + hits x H, with")
    w("the per-node counts of `gridtrace render ... --stats s.json` (nodes[].ray_passes, return_passes,")
    w("intersection_tests; hits per node are not in the stats, only ray_ends.hit for the frame):")
    w("")
    w("| cost | meaning | " + " | ".join("-" + o for o in args.opts) + " |")
    w("|---|---|" + "---|" * len(args.opts))

    def per_opt(fn):
        return " | ".join(fn(runs[o]["model"]) for o in args.opts)
    w("| A | one ray pass, no hit, without its tests (intercept; spheres / triangles / quads) | %s |"
      % per_opt(lambda m: " / ".join("%.0f" % m[(k, "trace")][0] for k in ("sphere", "triangle", "quad"))))
    w("| A(shadow) | the same for a shadow ray (adds `gt_distance_to`) | %s |"
      % per_opt(lambda m: " / ".join("%.0f" % m[(k, "shadow")][0] for k in ("sphere", "triangle", "quad"))))
    w("| B | one intersection test in a pass (slope; sphere / triangle / quad) | %s |"
      % per_opt(lambda m: " / ".join("%.0f" % m[(k, "trace")][1] for k in ("sphere", "triangle", "quad"))))
    w("| C | one return pass (handed on / absorbed) | %s |"
      % per_opt(lambda m: "%.0f / %.0f" % (m["ret"]["ret_fwd"][0], m["ret"]["ret_abs"][0])))

    def hx(m, pred):
        v = [x for (k, mat), xs in m["hit_extra"].items() if pred(k, mat) for x in xs]
        return sum(v) / len(v)
    w("| H | extra for a hit with shading, 2 lights (floor polygons / red / mirror / glass spheres) | %s |"
      % per_opt(lambda m: " / ".join("%.0f" % hx(m, p) for p in (
          lambda k, mat: k != "sphere", lambda k, mat: mat == "red diffuse", lambda k, mat: mat == "mirror",
          lambda k, mat: mat == "glass"))))
    w("")
    w("The no-hit passes are rays that cross the whole volume with every surface ahead of them, so each")
    w("sphere test computes the full discriminant (the dearer miss; a surface behind the ray costs the")
    w("\"moving away\" row of the kernel table instead). B includes the loop around the tests in")
    w("process_ray; A includes the polling of all inputs, decoding, `gt_cell_exit`, routing, planning,")
    w("encoding and the port's copy. Link transfer time, the host line and idle waiting are not included.")
    w("")
    if args.stats:
        proj = {o: projection(args.stats, runs[o]["model"], runs[o]["kern"]) for o in args.opts}
        st = proj[main_opt][0]
        w("## Projection for %s (%s array, %dx%d image)" % (st.get("scene", args.stats), st["array"]["shape"],
                                                          st["image"]["width"], st["image"]["height"]))
        w("")
        w("Per node: ray_passes x A + intersection_tests x B + return_passes x C + hits x H, with A from the")
        w("cheapest to the dearest intercept, B from the cheaper to the dearer of the sphere and quad slopes")
        w("(which surfaces a node holds is not in the stats), C for a return handed on, H the mean of all hits")
        w("above, and the node's hits estimated as the frame's %d hits shared in proportion to its" %
          st["ray_ends"]["hit"])
        w("intersection tests. The frame takes about as long as its busiest node (the paper's T_P: nodes")
        w("work in parallel; link transfers, the host line and waiting for neighbours are not counted):")
        w("")
        w("| node (x,y,z) | ray passes | return passes | tests | est. hits | " +
          " | ".join("seconds at 10 MHz, -%s" % o for o in args.opts) + " |")
        w("|---|---|---|---|---|" + "---|" * len(args.opts))
        order = [r[2]["id"] for r in proj[main_opt][1][:5]]
        for nid in order:
            row = {o: next(r for r in proj[o][1] if r[2]["id"] == nid) for o in args.opts}
            hi_, lo_, nd, hits = row[main_opt]
            w("| %d (%d,%d,%d) | %d | %d | %d | %.0f | %s |" % (
                nd["id"], nd["x"], nd["y"], nd["z"], nd["ray_passes"], nd["return_passes"],
                nd["intersection_tests"], hits,
                " | ".join("%.0f .. %.0f" % (row[o][1] / CLOCK_HZ, row[o][0] / CLOCK_HZ) for o in args.opts)))
        w("")
        for o in args.opts:
            a_lo, a_hi, b_sph, b_quad, c_ret, h = proj[o][2]
            w("- -%s: A = %.0f..%.0f, B = %.0f..%.0f, C = %.0f, H = %.0f cycles." %
              (o, a_lo, a_hi, min(b_sph, b_quad), max(b_sph, b_quad), c_ret, h))
        w("")
    # checks
    w("## Checks made by this run")
    w("")
    for o in args.opts:
        k = runs[o]["agree"]
        parts = []
        for g, name in ((B["G_SPH_HIT"], "sphere hits"), (B["G_TRI_HIT"], "triangle hits")):
            s = k[g]
            parts.append("%s: max |t_fixed - t_float| %.2f, max |t - exact| fixed %.2f, float %.2f units" % (
                name, s["max_dt"], s["max_err_fix"], s["max_err_flt"]))
        ngs = [k[B["G_NGON"] + i] for i in range(B["G_NGON_LAST_N"] - B["G_NGON_FIRST_N"] + 1)]
        parts.append("n-gon hits: max |t_fixed - t_float| %.2f" % max(s["max_dt"] for s in ngs))
        w("- -%s: fixed point, soft float and a double-precision answer agree on hit/miss for every one of the"
          " %d ray-surface inputs; %s." % (o, sum(s["n"] for s in k.values()), "; ".join(parts)))
    w("- Volume exit, packet round trip, isqrt64, eye rays, `__muldi3`/`__divdi3` results checked against Python.")
    w("- Soft float on the host: %s (bench/m68k/test_softfloat.c)." % args.softfloat_test)
    w("- Soft float on the 68000: %d operations of the 68000 build compared with IEEE single results (%s)."
      % (sf_checks, ", ".join(args.opts)))
    w("- 68000 instructions only: tests/m68k/check_68000.sh (or bench.mk's scan) passed on every image, and")
    w("  Musashi ran as an MC68000 with every exception vector trapped: no illegal instruction, no access")
    w("  outside RAM. One traced pass of each kernel and one traced step of each node event saw no")
    w("  odd-address word or long access (an address error on a 68000; Musashi does not raise it)%s." %
      ("" if align_ok else " (NOT RUN)"))
    w("- Stack: deepest use %s of %d bytes." % (", ".join("%d (-%s)" % (runs[o]["stack"], o) for o in args.opts),
                                               args.stack))
    w("- Every loop mean equals the mean of the same inputs timed one by one (to 0.01 cycle).")
    w("")
    w("## Odd addresses: a finding about the m68k-linux-gnu compiler")
    w("")
    w("Debian's m68k-linux-gnu-gcc follows the Linux m68k ABI (68020 and later), under which unaligned")
    w("word and long accesses are allowed; `-mstrict-align` is accepted and has no effect. Built with")
    w("the firmware's own flags, gcc 12 merges the byte-by-byte big-endian field code of protocol/gt_wire.c")
    w("into single `move.w`/`move.l` at odd addresses, e.g. `put_u24(out + 2, ...)` in gt_ray_encode")
    w("becomes a word store to out + 3, and gt_get_u16/gt_get_u32 and the decoders become word/long")
    w("loads wherever the field is at an odd offset. A real 68000 takes an address error there; QEMU and")
    w("Musashi do not. This benchmark found them with its traced pass and builds with `%s`" % args.align_cflags)
    w("(store merging) everywhere and `%s` (the bswap/load-merging pass) for protocol/gt_wire.c;" % args.wire_cflags)
    w("-fno-expensive-optimizations is not used everywhere because it also stops gcc from using")
    w("`muls.w`/`mulu.w` for 16x16 products (gt_contain.c then calls `__mulsi3`).")
    w("")
    w("## Method")
    w("")
    w("- Compiler: %s; flags `%s -<level>`: firmware/port/m68k/build.mk's M68K_CFLAGS with the level" %
      (args.cc_version, args.cflags))
    w("  varied and `%s` added, and `%s` for protocol/gt_wire.c only (see \"Odd addresses\" below);" %
      (args.align_cflags, args.wire_cflags))
    w("  linked with firmware/port/m68k/m68k.ld, crt0.S, mulsi3.S and libgcc68k.c (-nostdlib), `objcopy -O binary`.")
    w("- Emulator: machine68k %s (Musashi), `Machine(CPUType.M68000, %d)`. Musashi's 68000 timing: per" %
      (args.m68k_version, RAM_KB))
    w("  instruction and addressing mode, MULU/MULS 38 + 2 per one bit (MULS: per 01/10 pair) of the source,")
    w("  shifts 2 per bit; DIVU/DIVS always at their worst case (140/158 + EA), which the real chip only")
    w("  reaches for some operands, so divisions are upper bounds. No wait states, no DRAM refresh.")
    w("- Driving: vectors at 0/4 (SSP, PC = _start); crt0 clears .bss and calls an empty main; then each")
    w("  measurement is a call of `bench_run(case, group, first, count, k)` with the return address on an")
    w("  A-line trap (`m.traps.alloc`), and the cycles are those of `m.execute` up to the trap.")
    w("- Loop: the kernel is called through a function pointer in a loop over the %d inputs of its row," % B["M"])
    w("  k1 = %d and k2 = %d calls; the same two loops around an empty function of the same signature" %
      (B["M"], B["M"] * (1 + REPS)))
    w("  give the loop's own cost: cycles per call = (C(k2) - C(k1) - E(k2) + E(k1)) / (k2 - k1), i.e. the")
    w("  kernel from its first instruction to its rts, with every constant (call, dispatch) cancelled.")
    w("  min..max: each input alone, loops of 1 and %d calls." % (1 + REPS_ONE))
    w("- Node: the same with 16 and 80 steps per event kind (16 packets). A hit is one step timed alone")
    w("  (its children would be served by the following steps) minus one empty step; the dispatch of the")
    w("  two is the same instruction for instruction (checked on the passes: equal to the cycle). Every")
    w("  step sees the packet it serves and 4 more waiting behind it, refilled as they are served, so the")
    w("  node's bookkeeping of waiting packets costs the same in every step, as in a node with a queue.")
    w("- Inputs (Python `random.Random`, fixed seeds): spheres of radius 500..6000 with rays from 2000..40000")
    w("  units aimed inside 0.85 r (hits), 1.15..2 r off the centre (misses), or away; convex polygons of")
    w("  radius 1500..8000 in random planes, rays aimed well inside (hits), at the plane well outside,")
    w("  or away from it. Directions are rounded to Q1.14 as the firmware stores them. The float kernels")
    w("  get the same rays and surfaces converted to float (origin, direction / 16384, offset / 16384).")
    w("- Soft float: bench/m68k/softfloat68k.c (ours: Debian's m68k libgcc is built for the 68020: its")
    w("  `__ltsf2`/`__cmpsf2` family calls with bsr.l, `__floatsisf`/`__fixsfsi` use bfextu/extb.l, and")
    w("  even `__addsf3`'s main path reads the rounding mode from `_fpCCR` through the GOT with a 68020")
    w("  (bd,An) addressing mode). Checked: host test bit-exact against hardware float, and the 68000")
    w("  build against Python's IEEE results. IEEE single,")
    w("  round to nearest-even, subnormals included; 16x16 `mulu.w` products for the multiply, a 26-step")
    w("  restoring loop for the divide and a 26-step digit loop for sqrtf.")
    w("")
    with open(path, "w") as f:
        f.write("\n".join(L))


# ---------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build/bench68k")
    ap.add_argument("--opts", default="O2 Os")
    ap.add_argument("--out", default="bench/results/cycles-68000.md")
    ap.add_argument("--cc-version", default="m68k-linux-gnu-gcc")
    ap.add_argument("--cflags", default="")
    ap.add_argument("--align-cflags", default="-fno-store-merging")
    ap.add_argument("--wire-cflags", default="-fno-expensive-optimizations")
    ap.add_argument("--stack", type=int, default=8192)
    ap.add_argument("--softfloat-test", default="(not run)")
    ap.add_argument("--source", default="unknown", help="the tree measured (git describe)")
    ap.add_argument("--stats", default=None, help="gridtrace --stats JSON for a frame projection")
    args = ap.parse_args()
    args.opts = args.opts.split()
    try:
        from importlib.metadata import version
        args.m68k_version = version("machine68k")
    except Exception:
        args.m68k_version = "(unknown version)"

    runs = {}
    sf_checks = 0
    align_ok = False
    log = lambda s: print(s, flush=True)
    for opt in args.opts:
        img = Image(os.path.join(args.build, "bench-%s.bin" % opt), os.path.join(args.build, "bench-%s.sym" % opt))
        rng = random.Random(68000)
        words, groups, hdr = gen_kernel_tape(rng)
        img.write_words("bench_tape", words)
        rc, _ = img.call("bench_setup")
        if rc != 0:
            raise RuntimeError("bench_setup: %d" % (rc - 2**32))
        agree = kernel_results(img, groups, hdr)
        sf_checks += check_softfloat_on_target(img, random.Random(1985))
        img.write_words("bench_tape", words)  # the check overwrote the tape; the kernels' copies are intact
        alignment_pass(img)
        align_ok = True
        kern = bench_kernels(img, groups, log)
        for key, *_ in KERNEL_ROWS:
            label, fx, fl = kern[key]
            log("%s fixed -%s: %.0f cycles" % (label, opt, fx["mean"]))
            log("%s soft-float -%s: %.0f cycles (float/fixed %.2f)" % (label, opt, fl["mean"],
                                                                     fl["mean"] / fx["mean"]))
        for n, fx, fl in kern["ngon"]:
            log("ray-polygon (%d vertices, hit) fixed -%s: %.0f cycles" % (n, opt, fx["mean"]))
            log("ray-polygon (%d vertices, hit) soft-float -%s: %.0f cycles" % (n, opt, fl["mean"]))
        fb = fit_line([n for n, _, _ in kern["ngon"]], [f["mean"] for _, f, _ in kern["ngon"]])[1]
        lb = fit_line([n for n, _, _ in kern["ngon"]], [f["mean"] for _, _, f in kern["ngon"]])[1]
        log("ray-polygon per vertex fixed -%s: %.0f cycles" % (opt, fb))
        log("ray-polygon per vertex soft-float -%s: %.0f cycles (float/fixed %.2f)" % (opt, lb, lb / fb))
        for key, *_ in OTHER_ROWS:
            log("%s -%s: %.0f cycles" % (kern[key][0], opt, kern[key][1]["mean"]))
        node = {}
        seed = 4000
        for kind in ("sphere", "triangle", "quad"):
            node[kind] = {}
            for n in (1, 10, 50):
                seed += 1
                scene = NodeScene(random.Random(seed), kind, n)
                node[kind][n] = run_node_events(img, scene, seed + 100, log, profile=(n == 10))
                r = node[kind][n]
                log("node pass, %d %ss, no hit -%s: %.0f cycles" % (n, kind, opt, r["trace"]["mean"]))
                log("node pass, %d %ss, shadow ray -%s: %.0f cycles" % (n, kind, opt, r["shadow"]["mean"]))
                hc = [h["cycles"] for h in r["hit"]]
                log("node pass, %d %ss, hit with shading -%s: %.0f cycles" % (n, kind, opt, sum(hc) / len(hc)))
        log("node return pass, handed on -%s: %.0f cycles" % (opt, node["sphere"][1]["ret_fwd"]["mean"]))
        log("node return pass, absorbed -%s: %.0f cycles" % (opt, node["sphere"][1]["ret_abs"]["mean"]))
        model = node_models(node)
        for kind in ("sphere", "triangle", "quad"):
            a, b = model[(kind, "trace")][:2]
            log("node pass fit (%ss) -%s: %.0f + %.0f N cycles" % (kind, opt, a, b))
        stack = img.stack_used()
        if stack > args.stack - 512:
            raise RuntimeError("stack: %d of %d bytes used" % (stack, args.stack))
        runs[opt] = {"kern": kern, "node": node, "model": model, "agree": agree, "stack": stack}
    write_report(args.out, args, runs, sf_checks, align_ok)
    log("wrote %s" % args.out)


if __name__ == "__main__":
    try:
        main()
    except (Fault, RuntimeError) as e:
        sys.exit("run_bench.py: FAIL: %s" % e)
