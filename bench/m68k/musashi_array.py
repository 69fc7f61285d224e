#!/usr/bin/env python3
"""musashi_array.py - the cycle-exact array: every node's real 68000 image
run instruction by instruction on Musashi (machine68k), with a backplane
that carries packets and host messages in time. Ground truth for the
in-process simulator's clock (docs/timing.md, "The cycle-exact array").

    musashi_array.py --scene scenes/demo.nff --array 2x2 --size 32x32 --out run.json
    musashi_array.py --trace DIR --sim-png sim.png --array 2x2 --out run.json

With --scene it first renders the scene on the in-process simulator
(`gridtrace render ... --trace-host DIR`), which records every host
message each node got and sent; it then feeds each emulated node the
messages of that render and checks that the picture it reads back is the
simulator's, bit for bit (the PIXELS messages and the PNG).

The images: build/board/node-K.bin (`make board-images`), the node firmware
with the board port (firmware/port/board/gt_board.h), image K linked at
0x40000 (K + 1). Why one machine: machine68k has one Musashi core and one
memory per process (a second Machine shares both), so all nodes live in
one 24-bit address space, each image in its own 256 KB window, and the
harness switches the CPU's registers between them (get/set_cpu_context,
about 0.5 us).

The model it keeps (the simulator's clock keeps the same, docs/timing.md):
 - A node step is one gt_node_step and the port's work around it, from one
   GT_BOARD_SVC_STEP call to the next; it costs the 68000 cycles Musashi
   counts for it (10 MHz). Its effects (packets sent, packets taken, an
   answer to the host) become visible to the others when it ends.
 - Nodes are run in time order: always the node whose next step starts
   earliest (ties: events first, then the lowest node id), a whole step at
   a time. A step sees what became visible up to its start and nothing
   later, which is exact for this model: every step that ends before
   another starts has already run.
 - A step that returns GT_STEP_IDLE or GT_STEP_BLOCKED is followed by a
   wait (idle or blocked time) until something arrives for the node: a
   packet on a link, room released on a link it sends to, a host message,
   or its host line free again. Any other step is followed at once by the
   next.
 - The host line: RS-232 at --baud, 10 bits a byte, each direction on its
   own. A message of L bytes occupies it for gt_timing_line_bytes(L) bytes
   (its host-link frames); the host sends the messages of a phase back to
   back, and a node sends its next answer only when the line has finished
   the one before (gt_port_host_room).
 - The host's phases are those of the render: configuration and shading,
   surfaces, SETUP_END, START, then COUNTERS_REQ and PIXELS_REQ; where the
   render made a status wave the harness waits until the array is quiet
   (every node waiting, every mailbox and host queue empty) and goes on at
   that time. The frame ends when the array is quiet after START.
"""

import argparse
import hashlib
import heapq
import json
import os
import re
import struct
import subprocess
import sys
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "protocol", "python"))
import gthostlink as hl  # noqa: E402  (host messages, the host link's frame sizes)

try:
    from machine68k import CPUType, Machine, Register
except ImportError:  # pragma: no cover - reported to the user
    sys.exit("musashi_array.py: machine68k is not installed: python3 -m pip install machine68k")

HZ = 10_000_000  # the Calgary node's 10 MHz 68000
BAUD = 9600  # sim/gt_timing.h GT_TIMING_BAUD_DEFAULT
WINDOW = 0x40000  # firmware/port/board/build.mk: image K at WINDOW (K + 1)
VEC_STUBS = 0x400  # vector v points at VEC_STUBS + 2 v: an A-line "fault" trap
BOOT_STACKS = 0x1000  # node K's start-up stack (argc = 0, argv = NULL) at BOOT_STACKS + 0x100 (K + 1)
INF = float("inf")
PHASES = ("setup", "trace", "readback")


def header_text(rel):
    with open(os.path.join(ROOT, rel)) as f:
        return re.sub(r"/\*.*?\*/", "", f.read(), flags=re.S)


def parse_enum(rel, first):
    """{NAME: value} of the C enum of header rel that contains first
    (explicit values or counting on from the one before)."""
    m = re.search(r"enum\s*\{([^}]*\b%s\b[^}]*)\}" % first, header_text(rel))
    if not m:
        raise RuntimeError("%s: no enum with %s" % (rel, first))
    out, v = {}, -1
    for item in m.group(1).split(","):
        item = item.strip()
        if not item:
            continue
        name, _, val = item.partition("=")
        v = int(val.strip().rstrip("u"), 0) if val.strip() else v + 1
        out[name.strip()] = v
    return out


def parse_define(rel, name):
    m = re.search(r"#define\s+%s\s+(0x[0-9A-Fa-f]+|\d+)u?\b" % name, header_text(rel))
    if not m:
        raise RuntimeError("%s: no #define %s" % (rel, name))
    return int(m.group(1), 0)


def work_fields():
    """The gt_node_work counters, in their order (firmware/gt_node.h)."""
    m = re.search(r"typedef struct \{([^}]*)\}\s*gt_node_work;", header_text("firmware/gt_node.h"))
    return re.findall(r"uint32_t\s+(\w+);", m.group(1))


SVC = parse_enum("firmware/port/board/gt_board.h", "GT_BOARD_SVC_BOOT")
LAYOUT = parse_enum("firmware/port/board/gt_board.h", "GT_BOARD_L_SIZE")
FAULTS = {v: k for k, v in parse_enum("firmware/port/board/gt_board.h", "GT_BOARD_FAULT_CONFIG").items()}
BOARD_MAGIC = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_MAGIC")
BOARD_TRAP = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_TRAP")
INBOX_ENTRIES = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_INBOX_ENTRIES")
INBOX_BYTES = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_INBOX_BYTES")
RELEASES = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_RELEASES")
TX_HEADER = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_TX_HEADER")
HOST_IN_MAX = parse_define("firmware/port/board/gt_board.h", "GT_BOARD_HOST_IN_MAX")
STEP = {k[len("GT_STEP_"):]: v for k, v in parse_enum("firmware/gt_node.h", "GT_STEP_IDLE").items()}
STEP_NAME = {v: k.lower() for k, v in STEP.items()}
FIELDS = work_fields()
HOST_TYPES = {v: k[len("GT_H_"):] for k, v in parse_enum("protocol/gt_hostmsg.h", "GT_H_CONFIG").items()}
# the render's waits: where it made a wave the harness waits for quiet
WAVE_TYPES = {hl.H_STATUS_REQ, hl.H_RESET, hl.H_IDENTIFY_REQ, hl.H_LINK_REQ}


def line_bytes(n):
    """sim/gt_timing.c gt_timing_line_bytes: the host-link frames of an
    n-byte message (fragments of GT_HL_FRAG_MAX, each framed)."""
    total = 0
    while True:
        frag = min(n, hl.FRAG_MAX)
        total += hl.frame_encoded_max(frag + hl.HEADER_MAX)
        n -= frag
        if n <= 0:
            return total


def line_cycles(nbytes, baud):
    """sim/gt_timing.c gt_timing_line_cycles: rounded up, a byte has not
    arrived until its stop bit has."""
    return (nbytes * 10 * HZ + baud - 1) // baud


class Fault(RuntimeError):
    pass


# ---------------------------------------------------------------- inputs


def read_messages(path):
    """A --trace-host file: u16 length, then the message, repeated."""
    data = open(path, "rb").read()
    out, i = [], 0
    while i < len(data):
        n = data[i] << 8 | data[i + 1]
        out.append(data[i + 2:i + 2 + n])
        i += 2 + n
    return out


def host_script(trace_dir, nnodes):
    """The render's host messages as the harness sends them: a list of
    (phase name, {node: [messages]}). Each node's messages are cut at the
    render's waves (the same waves went to every node); the waves
    themselves are dropped, and so is every wave and everything else the
    render sent while the frame ran (status waves only)."""
    segs = []
    for k in range(nnodes):
        cur, mine = [], []
        for m in read_messages(os.path.join(trace_dir, "node-%d.to" % k)):
            if m[0] in WAVE_TYPES:
                mine.append(cur)
                cur = []
            else:
                cur.append(m)
        mine.append(cur)
        segs.append(mine)
    if len({len(s) for s in segs}) != 1:
        raise RuntimeError("%s: the nodes got different numbers of waves" % trace_dir)
    phases = []
    for i in range(len(segs[0])):
        part = {k: segs[k][i] for k in range(nnodes) if segs[k][i]}
        if part:
            phases.append(part)
    script, seen = [], set()
    for part in phases:
        types = {m[0] for ms in part.values() for m in ms}
        name = "trace" if hl.H_START in types else "readback" if hl.H_PIXELS_REQ in types else \
            "setup" if "trace" not in seen else None
        if name is None:
            raise RuntimeError("%s: host messages %s during the frame" % (trace_dir, sorted(types)))
        seen.add(name)
        script.append((name, part))
    return script


def png_rgb(path):
    """The pixels of an 8-bit RGB, non-interlaced PNG (what gridtrace
    writes), as bytes, with its width and height."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise RuntimeError("%s: not a PNG" % path)
    i, idat, w = 8, b"", None
    while i < len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if (depth, ctype, interlace) != (8, 2, 0):
                raise RuntimeError("%s: not 8-bit RGB" % path)
        elif kind == b"IDAT":
            idat += body
        i += 12 + n
    raw, stride, out, prev = zlib.decompress(idat), 3 * w, bytearray(), bytearray(3 * w)
    for y in range(h):
        f, row = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = row[x - 3] if x >= 3 else 0
            b, c = prev[x], prev[x - 3] if x >= 3 else 0
            if f == 1:
                row[x] = (row[x] + a) & 255
            elif f == 2:
                row[x] = (row[x] + b) & 255
            elif f == 3:
                row[x] = (row[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[x] = (row[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += row
        prev = row
    return bytes(out), w, h


def write_png(path, rgb, w, h):
    raw = b"".join(b"\x00" + rgb[y * 3 * w:(y + 1) * 3 * w] for y in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


# ---------------------------------------------------------------- the boards


class Inbox:
    """An incoming mailbox: the entries the node sees, in order, and where
    their bytes lie in the DPRAM (the backplane's bookkeeping, as the
    mailbox hardware would keep it)."""

    def __init__(self, addr, lay):
        self.addr = addr
        self.e_addr = addr + lay[LAYOUT["GT_BOARD_L_INBOX_E"]]
        self.b_addr = addr + lay[LAYOUT["GT_BOARD_L_INBOX_BYTES"]]
        self.esize = lay[LAYOUT["GT_BOARD_L_ENTRY_SIZE"]]
        self.entries = []  # [off, bytes, chain, cls, in_res]
        self.end = 0  # bytes used from the start of the area


class Node:
    def __init__(self, k, cell, links, sym):
        self.id, self.cell, self.links, self.sym = k, cell, links, sym
        self.link_mask = sum(1 << l for l in links)
        self.ctx = None
        self.clock = 0  # when its next step starts, or since when it waits
        self.waiting = "idle"  # None while runnable
        self.acc = {p: {"busy": 0, "idle": 0, "blocked": 0} for p in PHASES}
        self.steps = []
        self.host_q = []  # host messages that have arrived and wait for host_in
        self.host_in = None  # the one in host_in now
        self.line_in_free = self.line_out_free = 0
        self.line = {p: {"to_node_bytes": 0, "to_node_cycles": 0, "to_host_bytes": 0,
                         "to_host_cycles": 0, "to_node_msgs": 0, "to_host_msgs": 0} for p in PHASES}
        self.removed = []  # (link, cls, in_res, len) taken during this step
        self.received = []  # what the host got from this node: (time, message)


class Array:
    def __init__(self, dims, image_dir, mailbox, max_depth, baud=BAUD, node_ram=131072, cost=None,
                 profile=0):
        self.dims, self.baud, self.node_ram = dims, baud, node_ram
        # profile: if > 0, run in slices of that many cycles and charge each
        # slice to the function the node is in at its end (a statistical
        # profile of where the frame's cycles go, per function)
        self.profile_slice, self.profile = profile, {}
        self.prof_fns = None
        # cost: cycles per unit of each work counter. Given, a step is
        # charged what the table says of its counters instead of the cycles
        # it took: the simulator's clock, played on the real images.
        self.cost = cost
        self.mailbox, self.max_depth = mailbox, max_depth
        self.phase, self.last_event = "setup", 0
        self.n = dims[0] * dims[1] * dims[2]
        if (self.n + 1) * WINDOW > 1 << 24:
            raise RuntimeError("%d nodes do not fit the 68000's 16 MB in %d KB windows" % (self.n, WINDOW >> 10))
        self.m = Machine(CPUType.M68000, ((self.n + 1) * WINDOW + WINDOW) >> 10)
        self.cpu, self.mem = self.m.cpu, self.m.mem
        self.end = self.m.create_execute_end("end")
        tid = self.m.traps.alloc(self._board_call)
        if 0xA000 | tid != BOARD_TRAP:
            raise RuntimeError("the backplane call got trap %#x, the port uses %#x" % (0xA000 | tid, BOARD_TRAP))
        self.fault_tid = self.m.traps.alloc(self._exception)
        self.mem.set_invalid_func(self._invalid)
        for v in range(256):
            self.mem.w32(4 * v, VEC_STUBS + 2 * v)
            self.mem.w16(VEC_STUBS + 2 * v, 0xA000 | self.fault_tid)
        self.cur = None
        self.events, self.seq, self.runq = [], 0, []
        self.executed = 0
        self.nodes = []
        for k in range(self.n):
            cell = (k % dims[0], k // dims[0] % dims[1], k // (dims[0] * dims[1]))
            links = [l for l in range(6)
                     if 0 <= cell[l // 2] + (1 if l & 1 else -1) < dims[l // 2]]
            sym = self._symbols(os.path.join(image_dir, "node-%d.sym" % k))
            if profile and self.prof_fns is None:
                self.prof_fns = self._functions(os.path.join(image_dir, "node-%d.sym" % k),
                                                sym["__image_start"])
            if sym["__image_start"] != WINDOW * (k + 1):
                raise RuntimeError("node-%d.sym: linked at %#x, not %#x" % (k, sym["__image_start"], WINDOW * (k + 1)))
            self.mem.w_block(sym["__image_start"], open(os.path.join(image_dir, "node-%d.bin" % k), "rb").read())
            self.nodes.append(Node(k, cell, links, sym))
        for node in self.nodes:
            self._boot(node)

    # ---- the machine

    @staticmethod
    def _functions(path, base):
        """(offsets from the image start, names) of the image's sized text
        symbols, sorted: every node's image is the same code at its own
        window, so one table serves all."""
        fns = []
        for line in open(path):
            p = line.split()
            if len(p) == 4 and p[2] in "tTwW":
                fns.append((int(p[0], 16) - base, p[3]))
        fns.sort()
        return [a for a, _ in fns], [n for _, n in fns]

    def _charge(self, node, cycles):
        import bisect
        offs, names = self.prof_fns
        off = self.cpu.r_pc() - node.sym["__image_start"]
        i = bisect.bisect_right(offs, off) - 1
        name = names[i] if i >= 0 else "(outside the image)"
        self.profile[name] = self.profile.get(name, 0) + cycles
        if name == os.environ.get("GT_PROFILE_PCS"):  # one function's hot spots, by address
            pcs = self.profile.setdefault("@pcs", {})
            pcs[off] = pcs.get(off, 0) + cycles

    @staticmethod
    def _symbols(path):
        sym = {}
        for line in open(path):
            p = line.split()
            if len(p) >= 3:
                sym[p[-1]] = int(p[0], 16)
        return sym

    def _invalid(self, mode, width, addr):
        raise Fault("node %s: access outside RAM: %s width %d at %#x, pc %#x" %
                    (self.cur.id if self.cur else "?", mode, width, addr, self.cpu.r_reg(Register.PPC)))

    def _exception(self, opcode, pc):
        self.fault = "node %d: exception %d at pc %#x" % (self.cur.id, (pc - VEC_STUBS) // 2,
                                                         self.mem.r32(self.cpu.r_sp() + 2))
        return self.end

    def _board_call(self, opcode, pc):
        svc = self.cpu.r_reg(Register.D0)
        a, b = self.cpu.r_reg(Register.D1), self.cpu.r_reg(Register.D2)
        node = self.cur
        if svc == SVC["GT_BOARD_SVC_REMOVE"]:
            self._remove(node, a, b)
            return None  # on with the same step
        if svc == SVC["GT_BOARD_SVC_FAULT"]:
            self.fault = "node %d: port fault %s" % (node.id, FAULTS.get(a, a))
        self.call = (svc, a, b)
        return self.end

    def _run(self, node):
        """Run node until its next backplane call that ends a run; returns
        the cycles it took."""
        self.cur, self.call, self.fault = node, None, None
        self.cpu.set_cpu_context(node.ctx)
        cycles = 0
        while self.call is None:
            er = self.m.execute(self.profile_slice or (1 << 30))
            cycles += er.cycles
            if self.profile_slice:
                self._charge(node, er.cycles)
            if self.fault:
                raise Fault(self.fault)
        node.ctx = self.cpu.get_cpu_context()
        self.executed += cycles
        return cycles

    def _boot(self, node):
        boot_sp = BOOT_STACKS + 0x100 * (node.id + 1)
        self.mem.w32(boot_sp, 0)
        self.mem.w32(boot_sp + 4, 0)
        if node.ctx is None and node.id == 0:
            self.mem.w32(0, boot_sp)
            self.mem.w32(4, node.sym["_start"])
            self.cpu.pulse_reset()
            self.mem.w32(0, VEC_STUBS)
            self.mem.w32(4, VEC_STUBS + 2)
        else:
            self.cpu.w_sp(boot_sp)
            self.cpu.w_pc(node.sym["_start"])
            self.cpu.w_sr(0x2700)
        node.ctx = self.cpu.get_cpu_context()
        self._run(node)
        if self.call[0] != SVC["GT_BOARD_SVC_BOOT"]:
            raise Fault("node %d: started with call %s, not BOOT" % (node.id, self.call))
        node.dpram = self.call[1]
        if node.dpram != node.sym["dpram"]:
            raise Fault("node %d: DPRAM at %#x, the symbol says %#x" % (node.id, node.dpram, node.sym["dpram"]))
        lay_addr = node.sym["gt_board_layout"]
        lay = [self.mem.r32(lay_addr + 4 * i) for i in range(LAYOUT["GT_BOARD_L_COUNT"])]
        node.lay = lay
        # the DPRAM fields' addresses (the entries from MAGIC to IN are offsets;
        # the others sizes)
        node.f = {k[len("GT_BOARD_L_"):].lower(): node.dpram + lay[v] for k, v in LAYOUT.items()
                  if LAYOUT["GT_BOARD_L_MAGIC"] <= v <= LAYOUT["GT_BOARD_L_IN"]}
        if lay[LAYOUT["GT_BOARD_L_RELEASE_SIZE"]] != 8:
            raise Fault("node %d: a release is %d bytes, the backplane writes 8" % (
                node.id, lay[LAYOUT["GT_BOARD_L_RELEASE_SIZE"]]))
        self.mem.w32(node.f["node_ram"], self.node_ram)
        self.mem.w32(node.f["mailbox_bytes"], self.mailbox)
        self.mem.w32(node.f["max_depth"], self.max_depth)
        self.mem.w32(node.f["link_mask"], node.link_mask)
        self.mem.w32(node.f["magic"], BOARD_MAGIC)
        node.inbox = {l: Inbox(node.f["in"] + l * lay[LAYOUT["GT_BOARD_L_INBOX_SIZE"]], lay) for l in node.links}
        self._run(node)
        if self.call[0] != SVC["GT_BOARD_SVC_READY"]:
            raise Fault("node %d: call %s after BOOT, not READY" % (node.id, self.call))
        node.work_addr = self.call[1]
        if node.work_addr != self.mem.r32(node.sym["gt_board_work"]):
            raise Fault("node %d: gt_node_work at %#x, gt_board_work says otherwise" % (node.id, node.work_addr))
        node.work = self._work(node)

    def _work(self, node):
        return struct.unpack(">%dI" % len(FIELDS), self.mem.r_block(node.work_addr, 4 * len(FIELDS)))

    # ---- the backplane

    def neighbour(self, node, link):
        c = list(node.cell)
        c[link // 2] += 1 if link & 1 else -1
        return self.nodes[c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])]

    def _post(self, t, kind, node, payload):
        heapq.heappush(self.events, (t, self.seq, kind, node.id, payload))
        self.seq += 1

    def _write_entry(self, box, i):
        off, data, chain, _, _ = box.entries[i]
        self.mem.w_block(box.e_addr + box.esize * i, struct.pack(">HHI", off, len(data), chain))

    def _deliver(self, node, link, data, chain, cls, in_res):
        box = node.inbox[link]
        if len(box.entries) >= INBOX_ENTRIES:
            raise Fault("node %d: more than %d packets in the mailbox of link %d" % (node.id, INBOX_ENTRIES, link))
        if box.end + len(data) > INBOX_BYTES:  # close the gaps the taken packets left
            box.end = 0
            for i, e in enumerate(box.entries):
                e[0] = box.end
                self.mem.w_block(box.b_addr + box.end, e[1])
                self._write_entry(box, i)
                box.end += len(e[1])
            if box.end + len(data) > INBOX_BYTES:
                raise Fault("node %d: mailbox of link %d overflows its %d bytes" % (node.id, link, INBOX_BYTES))
        box.entries.append([box.end, data, chain, cls, in_res])
        self.mem.w_block(box.b_addr + box.end, data)
        box.end += len(data)
        self._write_entry(box, len(box.entries) - 1)
        self.mem.w32(box.addr, len(box.entries))
        # GT_PORT_ARRIVED (firmware/gt_port.h): what gt_port_changed reports
        self.mem.w32(node.f["changed"], self.mem.r32(node.f["changed"]) | 1 << 6)

    def _remove(self, node, link, i):
        box = node.inbox.get(link)
        if box is None or i >= len(box.entries):
            self.fault = "node %d: REMOVE of entry %d of link %d, which holds %d" % (
                node.id, i, link, len(box.entries) if box else 0)
            return
        _, data, _, cls, in_res = box.entries.pop(i)
        for j in range(i, len(box.entries)):
            self._write_entry(box, j)
        self.mem.w32(box.addr, len(box.entries))
        if not box.entries:
            box.end = 0
        node.removed.append((link, cls, in_res, len(data)))

    def _release(self, node, rel):
        n = self.mem.r32(node.f["rel_count"])
        if n >= RELEASES:
            raise Fault("node %d: more than %d releases waiting" % (node.id, RELEASES))
        link, cls, in_res, ln = rel
        self.mem.w_block(node.f["rel"] + 8 * n, struct.pack(">BBBBHH", link, cls, in_res, 0, ln, 0))
        self.mem.w32(node.f["rel_count"], n + 1)
        # GT_PORT_ROOM(link): room came free on this outgoing link
        self.mem.w32(node.f["changed"], self.mem.r32(node.f["changed"]) | 1 << link)

    def _host_in(self, node):
        """The oldest host message that has arrived into host_in, if it is
        free. Returns 1 if one was put there."""
        if node.host_in is None and node.host_q:
            m = node.host_q.pop(0)
            if len(m) > HOST_IN_MAX:
                raise Fault("node %d: a host message of %d bytes, the port holds %d" % (node.id, len(m), HOST_IN_MAX))
            self.mem.w_block(node.f["host_in"], m)
            self.mem.w32(node.f["host_in_len"], len(m))
            node.host_in = m
            return 1
        return 0

    def _wake(self, node, t):
        if node.waiting:
            t = max(t, node.clock)
            node.acc[self.phase][node.waiting] += t - node.clock
            node.clock, node.waiting = t, None
            heapq.heappush(self.runq, (t, node.id))

    def _event(self, ev):
        t, _, kind, k, payload = ev
        node = self.nodes[k]
        if kind == "packet":
            self._deliver(node, *payload)
        elif kind == "release":
            self._release(node, payload)
        elif kind == "host":
            node.host_q.append(payload)
            self._host_in(node)
        elif kind == "line_free":
            self.mem.w32(node.f["host_busy"], 0)
            node.received.append((t, payload))
        self.last_event = max(self.last_event, t)
        self._wake(node, t)

    def _step(self, node):
        start = node.clock
        had = node.host_in
        before = node.work
        cycles = self._run(node)
        if self.call[0] != SVC["GT_BOARD_SVC_STEP"]:
            raise Fault("node %d: call %s, not STEP" % (node.id, self.call))
        status = self.call[1]
        node.work = self._work(node)
        delta = [a - b for a, b in zip(node.work, before)]
        rec = {"t": start, "cycles": cycles, "status": status, "delta": delta}
        if self.cost:
            cycles = rec["charged"] = sum(c * d for c, d in zip(self.cost, delta))
        end = start + cycles
        node.acc[self.phase]["busy"] += cycles
        # the step's effects, visible from its end
        f = node.f
        ntx = self.mem.r32(f["tx_count"])
        if ntx:
            raw = self.mem.r_block(f["tx"], self.mem.r32(f["tx_used"]))
            o = 0
            for _ in range(ntx):
                link, cls, in_res, _, ln, _, chain = struct.unpack(">BBBBHHI", raw[o:o + TX_HEADER])
                data = raw[o + TX_HEADER:o + TX_HEADER + ln]
                o += TX_HEADER + ((ln + 1) & ~1)
                if link not in node.inbox:
                    raise Fault("node %d: sent on unwired link %d" % (node.id, link))
                self._post(end, "packet", self.neighbour(node, link), (link ^ 1, data, chain, cls, in_res))
            self.mem.w32(f["tx_count"], 0)
            self.mem.w32(f["tx_used"], 0)
        for link, cls, in_res, ln in node.removed:
            self._post(end, "release", self.neighbour(node, link), (link ^ 1, cls, in_res, ln))
        node.removed = []
        if had is not None and self.mem.r32(f["host_in_len"]) == 0:
            rec["host"] = HOST_TYPES.get(had[0], had[0])
            node.host_in = None
            if self._host_in(node):
                status = STEP["WORKED"]  # something new to look at
        nout = self.mem.r32(f["host_out_len"])
        if nout:
            msg = self.mem.r_block(f["host_out"], nout)
            self.mem.w32(f["host_out_len"], 0)
            self.mem.w32(f["host_busy"], 1)
            b = line_bytes(nout)
            c = line_cycles(b, self.baud)
            ln = node.line[self.phase]
            ln["to_host_bytes"] += b
            ln["to_host_cycles"] += c
            ln["to_host_msgs"] += 1
            node.line_out_free = max(end, node.line_out_free) + c
            self._post(node.line_out_free, "line_free", node, msg)
            rec["answer"] = HOST_TYPES.get(msg[0], msg[0])
        node.steps.append(rec)
        node.clock = end
        if status in (STEP["IDLE"], STEP["BLOCKED"]):
            node.waiting = "idle" if status == STEP["IDLE"] else "blocked"
        else:
            heapq.heappush(self.runq, (end, node.id))

    def run_until_quiet(self):
        while True:
            te = self.events[0][0] if self.events else INF
            tr = self.runq[0][0] if self.runq else INF
            if te == INF and tr == INF:
                break
            if te <= tr:
                self._event(heapq.heappop(self.events))
            else:
                _, k = heapq.heappop(self.runq)
                self._step(self.nodes[k])
        quiet = max([self.last_event] + [n.clock for n in self.nodes])
        for node in self.nodes:
            left = {l: len(b.entries) for l, b in node.inbox.items() if b.entries}
            if left or node.host_q or node.host_in is not None:
                raise Fault("the array stopped with node %d %s, packets waiting %s, host messages %d" % (
                    node.id, node.waiting, left, len(node.host_q) + (node.host_in is not None)))
            node.acc[self.phase][node.waiting] += quiet - node.clock
            node.clock = quiet
        return quiet

    def send(self, t, node, msgs):
        """The host puts msgs on node's line at time t, back to back."""
        for m in msgs:
            b = line_bytes(len(m))
            c = line_cycles(b, self.baud)
            ln = node.line[self.phase]
            ln["to_node_bytes"] += b
            ln["to_node_cycles"] += c
            ln["to_node_msgs"] += 1
            node.line_in_free = max(t, node.line_in_free) + c
            self._post(node.line_in_free, "host", node, m)

    def render(self, script):
        """Play the host's phases; returns the phase boundaries."""
        t, bounds = 0, []
        self.last_event = 0
        for name, part in script:
            self.phase = name
            for k, msgs in sorted(part.items()):
                self.send(t, self.nodes[k], msgs)
            end = self.run_until_quiet()
            bounds.append((name, t, end))
            t = end
        return bounds


def classify(rec):
    """The kind of event a step was, for the fit's report."""
    d = dict(zip(FIELDS, rec["delta"]))
    if "host" in rec:
        return "host " + rec["host"]
    if d["records"]:
        return "set-up record"
    if d["eye_rays"]:
        return "eye ray"
    if d["ray_plans"]:
        return "ray, hit" if d["hits"] else "ray, miss"
    if d["shadow_plans"]:
        return "shadow ray"
    if d["forwards"]:
        return "forward"
    if d["wait_checks"] and not d["plan_checks"]:
        return "wait records checked"
    if d["absorbed"]:
        return "return absorbed"
    if d["return_plans"]:
        return "return passed on"
    if d["pixels_sent"] or d["answers"]:
        return "read-back answer"
    return "step " + STEP_NAME.get(rec["status"], "?")


def run_case(scene=None, array="2x2", size="32x32", trace=None, sim_png=None, work=None, image_dir=None,
             baud=BAUD, gridtrace=None, steps=True, png_out=None, extra_args=(), cost=None, profile=0):
    """One cycle-exact render; returns the result as a dict (the --out JSON)."""
    dims = tuple(int(x) for x in array.split("x"))
    dims = dims + (1,) * (3 - len(dims)) if len(dims) > 1 else (dims[0], dims[0], dims[0])
    image_dir = image_dir or os.path.join(ROOT, "build", "board")
    if scene:
        work = work or os.path.join(ROOT, "build", "musashi", "%s-%s-%s" % (
            os.path.splitext(os.path.basename(scene))[0], array, size))
        os.makedirs(work, exist_ok=True)
        trace = os.path.join(work, "trace")
        sim_png = os.path.join(work, "sim.png")
        gridtrace = gridtrace or os.path.join(ROOT, "build", "gridtrace")
        subprocess.run([gridtrace, "render", scene, "-o", sim_png, "--array", array, "--size", size,
                        "--trace-host", trace, "--quiet"] + list(extra_args), check=True)
    n = dims[0] * dims[1] * dims[2]
    script = host_script(trace, n)
    cfg = hl.decode_config(next(m for m in script[0][1][0] if m[0] == hl.H_CONFIG))
    wall = time.time()
    arr = Array(dims, image_dir, cfg.mailbox, cfg.max_depth, baud, cost=cost, profile=profile)
    bounds = arr.render(script)
    wall = time.time() - wall
    # the picture, from the PIXELS messages the host got
    w, h = cfg.width, cfg.height
    rgb = bytearray(3 * w * h)
    same_msgs = True
    for node in arr.nodes:
        got = [m for _, m in node.received if m[0] == hl.H_PIXELS]
        want = [m for m in read_messages(os.path.join(trace, "node-%d.from" % node.id)) if m[0] == hl.H_PIXELS]
        same_msgs &= got == want
        for m in got:
            p = hl.decode_pixels(m)
            rgb[3 * (p.y * w + p.x0):3 * (p.y * w + p.x0 + p.count)] = p.rgb
    same_png = None
    if sim_png:
        ref, rw, rh = png_rgb(sim_png)
        same_png = (rw, rh) == (w, h) and ref == bytes(rgb)
    if png_out:
        write_png(png_out, bytes(rgb), w, h)
    b = {name: (t0, t1) for name, t0, t1 in bounds}
    setup_end = b["trace"][0]
    out = {
        "harness": "bench/m68k/musashi_array.py",
        "case": {"scene": scene, "array": array, "size": "%dx%d" % (w, h), "trace": trace},
        "clock": "the cost table" if cost else "Musashi's cycle counts",
        "timing": {"hz": HZ, "baud": baud, "frame_cycles": bounds[-1][2], "setup_cycles": setup_end,
                   "trace_cycles": b["trace"][1] - b["trace"][0],
                   "readback_cycles": b["readback"][1] - b["readback"][0]},
        "phases": [{"name": name, "start": t0, "end": t1} for name, t0, t1 in bounds],
        "image": {"width": w, "height": h, "md5": hashlib.md5(bytes(rgb)).hexdigest(),
                  "same_pixels_messages": same_msgs, "same_as_sim_png": same_png},
        "emulation": {"cycles": arr.executed, "wall_seconds": round(wall, 3),
                      "cycles_per_second": int(arr.executed / wall) if wall > 0 else 0,
                      "steps": sum(len(nd.steps) for nd in arr.nodes)},
        "fields": FIELDS,
        "nodes": [],
    }
    if profile:
        pcs = arr.profile.pop("@pcs", None)
        out["profile"] = {"slice_cycles": profile,
                          "cycles": dict(sorted(arr.profile.items(), key=lambda kv: -kv[1]))}
        if pcs:
            out["profile"]["pcs"] = {"%#x" % (a + 0x10000): c for a, c in sorted(pcs.items())}
    for node in arr.nodes:
        tot = {k: sum(node.acc[p][k] for p in PHASES) for k in ("busy", "idle", "blocked")}
        line = {p: node.line[p] for p in PHASES}
        rec = {"id": node.id, "cell": list(node.cell),
               "busy_cycles": tot["busy"], "blocked_cycles": tot["blocked"], "idle_cycles": tot["idle"],
               "phases": {p: {k + "_cycles": v for k, v in node.acc[p].items()} for p in PHASES},
               "host_line": line, "step_count": len(node.steps),
               "work": dict(zip(FIELDS, node.work))}
        if steps:
            rec["steps"] = [[s["t"], s["cycles"], s["status"], classify(s),
                             [(i, v) for i, v in enumerate(s["delta"]) if v]] for s in node.steps]
        out["nodes"].append(rec)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", help="render this scene on the simulator first (with --trace-host)")
    ap.add_argument("--trace", help="a --trace-host directory of a render done already")
    ap.add_argument("--sim-png", help="that render's picture, to compare with")
    ap.add_argument("--array", default="2x2")
    ap.add_argument("--size", default="32x32")
    ap.add_argument("--baud", type=int, default=BAUD)
    ap.add_argument("--images", help="directory of node-K.bin/.sym (default build/board)")
    ap.add_argument("--gridtrace", help="the tool (default build/gridtrace)")
    ap.add_argument("--work", help="where the simulator's render goes (default build/musashi/CASE)")
    ap.add_argument("--no-steps", action="store_true", help="leave the per-step records out of the JSON")
    ap.add_argument("--png", help="write the picture the harness read back")
    ap.add_argument("--out", help="the JSON (default: stdout)")
    ap.add_argument("--profile", type=int, default=0, metavar="CYCLES",
                    help="sample the running function every CYCLES cycles (statistical; e.g. 997) "
                         "and print where the cycles went")
    a = ap.parse_args()
    if not a.scene and not a.trace:
        ap.error("--scene or --trace")
    res = run_case(a.scene, a.array, a.size, a.trace, a.sim_png, a.work, a.images, a.baud, a.gridtrace,
                   not a.no_steps, a.png, profile=a.profile)
    text = json.dumps(res, separators=(",", ":") if not a.no_steps else (", ", ": "))
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    else:
        print(text)
    t, im, em = res["timing"], res["image"], res["emulation"]
    print("%s %s %s: frame %d cycles (set-up %d, trace %d, read-back %d); picture %s; "
          "%d cycles emulated in %.1f s (%.0f M cycles/s), %d steps" % (
              res["case"]["scene"] or res["case"]["trace"], res["case"]["array"], res["case"]["size"],
              t["frame_cycles"], t["setup_cycles"], t["trace_cycles"], t["readback_cycles"],
              "identical" if im["same_pixels_messages"] and im["same_as_sim_png"] is not False else "DIFFERS",
              em["cycles"], em["wall_seconds"], em["cycles_per_second"] / 1e6, em["steps"]), file=sys.stderr)
    if a.profile:
        prof = res["profile"]["cycles"]
        total = sum(prof.values())
        for name, c in list(prof.items())[:25]:
            print("%-32s %12d %5.1f%%" % (name, c, 100.0 * c / total), file=sys.stderr)
    return 0 if im["same_pixels_messages"] and im["same_as_sim_png"] is not False else 1


if __name__ == "__main__":
    sys.exit(main())
