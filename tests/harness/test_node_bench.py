"""A node on the bench: one gridtrace node behind a pseudo-terminal
(`gridtrace array --array 1x1 --transport pty`, the native node program and,
where QEMU and the 68000 image are present, the 68000 firmware under
qemu-m68k), driven over its host line with pyserial and the Python twin of
the link layer, as a bench engineer would drive a board on a serial port.

1. it identifies itself;
2. it renders a tiny scene from the host messages `gridtrace render`
   sent the simulator (--trace-host), and reads back the same PIXELS bytes;
3. it survives damaged frames (bit flips, truncation, garbage, oversize,
   wrong sequence number, unknown flags, repeats, a too-long message): its
   LINK counters show each one, the process lives on, the next good
   request is served;
4. a read-back cut short by a new host session;
5. the same render on a line that damages 1% of the bytes.

Runs in `make test` (tests/run.sh runs pytest here); skipped, saying why,
only while build/gridtrace has no `array` command.
"""

from __future__ import annotations

import os
import random
import struct
import subprocess
import time

import pytest

import gtbench
import gtwire
from gtbench import hl

MISSING = gtbench.array_command_missing()
pytestmark = pytest.mark.skipif(MISSING is not None, reason=str(MISSING))

QEMU_MISSING = gtbench.qemu_missing()
VARIANTS = [
    pytest.param(False, id="native"),
    pytest.param(True, id="m68k-qemu",
                 marks=pytest.mark.skipif(QEMU_MISSING is not None, reason=str(QEMU_MISSING))),
]

NODE_RAM = 131072  # a Calgary board

TINY_NFF = "# one sphere on a plane, two materials, one light\n" + gtbench.bench_scene(
    "s 0 0 0.6 0.6\n")

ANSWER = gtbench.ANSWER
ERROR_COUNTERS = ("bad_frames", "bad_header", "out_of_seq", "duplicates", "too_long")


@pytest.fixture(scope="module", params=VARIANTS)
def array(request):
    srv = gtbench.ArrayServer(qemu=request.param)
    srv.qemu = request.param
    srv.pids = srv.node_pids()
    assert srv.pids, f"no node process under {srv.argv}"
    yield srv
    srv.stop_checked()


@pytest.fixture
def line(array):
    ln = gtbench.NodeLine(array.ptys[0])
    yield ln
    ln.close()
    # the node process that started the module is the one still running
    assert array.alive(), f"the array server stopped: {array.stderr()}"
    assert array.node_pids() == array.pids, "the node process died or was restarted"


def test_identify(array, line):
    m = line.request(hl.encode_request(hl.H_IDENTIFY_REQ), hl.H_IDENTIFY)
    i = hl.decode_identify(m)  # the exact length, the magic 'G' 'T'
    assert len(m) == hl.IDENTIFY_MSG_BYTES
    assert i.protocol == hl.PROTOCOL_VERSION
    assert i.cpu == (hl.CPU_M68000 if array.qemu else hl.CPU_HOST)
    assert i.node_ram == NODE_RAM
    assert i.link_mask == 0  # a 1x1 array: no neighbours
    assert 0 < i.arena < NODE_RAM and 1 <= i.max_depth <= 15
    line.settle()


# ---- 2. a frame, replayed from the simulator's host messages ----


def render_trace(tmp_path):
    """Render the tiny scene in the simulator, keeping its host messages."""
    return gtbench.render_trace(tmp_path, TINY_NFF)


def replay_frame(line, to_node, from_node):
    """Set-up and START as the trace has them, the frame to its end, then
    the read-back: returns (PIXELS messages, counters of the waves)."""
    start = next(k for k, m in enumerate(to_node) if hl.message_type(m) == hl.H_START)
    waiting = []  # answer types due, in order
    surfaces = 0
    for m in to_node[:start + 1]:
        line.send(m)
        t = hl.message_type(m)
        surfaces += t == hl.H_SURFACE
        if t in ANSWER:
            waiting.append(ANSWER[t])
        # keep the answers flowing while the host queue fills
        line.pump(0)
        while waiting and (got := line.he.recv()) is not None:
            assert hl.message_type(got) == waiting[0], \
                f"expected 0x{waiting[0]:02x}, got {got.hex()}"
            waiting.pop(0)
    while waiting:
        got = line.recv()
        assert hl.message_type(got) == waiting.pop(0), f"unexpected answer {got.hex()}"
    line.settle()
    assert line.he.recv() is None  # no ERROR for anything of the set-up

    # frame end, the four-counter way (docs/architecture.md, "Frame end"):
    # consumed in one wave equals emitted in the next (the SURFACE messages
    # the host sent count as emitted: the node counts them consumed), and
    # no primary rays are left to start
    prev, waves, t0 = None, 0, time.monotonic()
    while True:
        s = line.status()
        waves += 1
        assert s.started, f"START did not start the frame: {s}"
        assert not s.flags & (hl.STATUS_FLAG_OVERFLOW | hl.STATUS_FLAG_INTERNAL), s
        if prev is not None and s.pending == 0 and prev.consumed == s.emitted + surfaces:
            break
        prev = s
        assert time.monotonic() - t0 < 30, f"frame not done after {waves} waves: {s}"
        time.sleep(0.01)

    line.send(hl.encode_request(hl.H_PIXELS_REQ))
    pixels = []
    while True:
        m = line.recv()
        if hl.message_type(m) == hl.H_PIXELS_END:
            hl.decode_pixels_end(m)
            break
        assert hl.message_type(m) == hl.H_PIXELS, f"read-back: {m.hex()}"
        hl.decode_pixels(m)  # well formed: header, count, run-length code
        if len(pixels) == 1:
            # the node took PIXELS_REQ at once: its ACK came before the
            # tile, so a long read-back on a noisy line never looks like a
            # silent node to the host
            assert line.he.idle(), "PIXELS_REQ still unacknowledged during the read-back"
        pixels.append(m)
    line.settle()
    return pixels, waves


def traced_pixels(from_node):
    k = next(k for k, m in enumerate(from_node) if hl.message_type(m) == hl.H_PIXELS_END)
    return [m for m in from_node[:k] if hl.message_type(m) == hl.H_PIXELS]


def test_render_frame_pixels_match_simulator(array, line, tmp_path):
    to_node, from_node = render_trace(tmp_path)
    want = traced_pixels(from_node)
    assert len(want) == 16  # one 16-pixel segment per row
    got, waves = replay_frame(line, to_node, from_node)
    assert len(got) == len(want)
    for k, (g, w) in enumerate(zip(got, want)):
        assert g == w, f"PIXELS {k}: node {g.hex()} simulator {w.hex()}"
    print(f"# {len(got)} PIXELS messages, {sum(map(len, got))} bytes, identical; "
          f"frame end after {waves} STATUS waves")


# ---- 3. damaged frames; 4. sessions ----


def flip_bit(frame: bytes, rng: random.Random) -> bytes:
    """One bit flipped inside the frame, never making a 0x00 (that would cut
    it in two) and never touching the final delimiter."""
    f = bytearray(frame)
    while True:
        i, bit = rng.randrange(len(f) - 1), 1 << rng.randrange(8)
        if f[i] ^ bit:
            f[i] ^= bit
            return bytes(f)


def predicted_bad_frames(b: bytes) -> int:
    """How many bad frames the node's decoder (72 bytes, as gt_hl's) sees in b."""
    d = hl.FrameDecoder(hl.FRAME_MAX)
    results = [d.feed(x) for x in b]
    assert not any(r > 0 for r in results), "the garbage holds a valid frame: pick another seed"
    return sum(r < 0 for r in results)


def damage_cases(line, rng):
    """(name, bytes to write raw, counters they must move by exactly that)."""
    status_req = hl.encode_request(hl.H_STATUS_REQ)
    good = line.data_frame(status_req)
    garbage = bytes(rng.randrange(256) for _ in range(3000)) + b"\0"
    return [
        ("bit flip", flip_bit(good, rng), {"bad_frames": 1}),
        ("bit flip in the CRC", good[:-2] + bytes([good[-2] ^ 0x40 or 1]) + b"\0",
         {"bad_frames": 1}),
        ("truncated", good[:-3] + b"\0", {"bad_frames": 1}),
        ("garbage, 3 KB", garbage, {"bad_frames": predicted_bad_frames(garbage)}),
        ("oversize, 320 bytes with no 0x00", bytes([0x5A]) * 320 + b"\0", {"bad_frames": 1}),
        ("wrong sequence number", line.data_frame(status_req, seq=line.next_seq() + 5),
         {"out_of_seq": 1}),
        ("old sequence number", line.data_frame(status_req, seq=line.next_seq() - 3),
         {"out_of_seq": 1}),
        ("unknown flags byte 0x11", line.data_frame(status_req, flags=0x11), {"bad_header": 1}),
        ("flags byte 0xc1", line.data_frame(status_req, flags=0xC1), {"bad_header": 1}),
        ("kind 3", line.data_frame(status_req, flags=0x03), {"bad_header": 1}),
        ("empty DATA", hl.gtframe.encode(bytes([hl.DATA, line.next_seq()])), {"bad_header": 1}),
        ("65 bytes of data", line.data_frame(bytes(65)), {"bad_header": 1}),
        ("stray ACK", hl.ack_frame(line.next_seq() + 100), {}),
        ("repeat of the last fragment", line.he.hl.txframe, {"duplicates": 1}),
    ]


def link_delta(before: hl.LinkCounters, after: hl.LinkCounters) -> dict[str, int]:
    d = {k: getattr(after.stats, k) - getattr(before.stats, k) for k in hl.STATS_FIELDS}
    d["host_rejects"] = after.host_rejects - before.host_rejects
    return d


def test_damaged_frames_counted_and_survived(array, line):
    line.identify()  # the session is open: the node expects our next seq
    cases = len(damage_cases(line, random.Random(20)))
    assert cases >= 14
    for k in range(cases):
        before = line.link()
        # built after that request: they depend on the next seq and the last frame
        name, raw, want = damage_cases(line, random.Random(100 + k))[k]
        line.write_raw(raw)
        after = line.link()
        d = link_delta(before, after)
        for c in ERROR_COUNTERS + ("host_rejects",):
            assert d[c] == want.get(c, 0), f"{name}: {c} moved by {d[c]}, expected " \
                                           f"{want.get(c, 0)} (all: {d})"
        assert d["frames_in"] >= 1  # the LINK_REQ at least
        assert array.alive() and array.node_pids() == array.pids, f"{name}: the node died"
        # the next good request is served
        if k % 2:
            assert line.identify().node_ram == NODE_RAM
        else:
            assert line.status().arena_cap > 0
        print(f"# {name}: {', '.join(f'{c} +{v}' for c, v in want.items()) or 'nothing'}")
    line.settle()


def test_too_long_message_refused(array, line):
    """Longer than the node can take (1554 bytes): dropped by the link
    layer, answered with ERROR type 0 GT_ESHORT, and counted."""
    line.identify()
    before = line.link()
    line.send(hl.encode_record(hl.H_SURFACE, bytes(1600)))
    e = hl.decode_error(line.recv())
    assert e == hl.ErrorMsg(0, hl.ESHORT)
    d = link_delta(before, line.link())
    assert d["too_long"] == 1 and d["host_rejects"] == 1, d
    assert d["bad_frames"] == d["bad_header"] == d["out_of_seq"] == 0, d
    assert line.status().last_error == hl.ESHORT


def test_new_session_ignores_the_old_one(array, line):
    """A second host session on the same open line (a new nonce), started
    while the node is still repeating its answer to the first: the node
    starts over at the SYN, and the host ignores the old session's frames."""
    line.send(hl.encode_request(hl.H_IDENTIFY_REQ))
    time.sleep(0.2)  # the answer goes unread: the node repeats it every 50 ms
    second = gtbench.NodeLine(line.path, ser=line.ser)
    assert second.nonce != line.nonce
    assert second.identify().node_ram == NODE_RAM
    assert second.he.stats.out_of_seq >= 1  # the first session's IDENTIFY, and its repeats
    assert second.link().stats.retransmits >= 1
    second.settle()


def test_read_back_interrupted_by_a_new_session(array, line, tmp_path):
    """A host that restarts in the middle of a read-back: the new session
    ends the old request (the node drops the read-back and the answer that
    was in flight), so the first thing the new host hears is the answer to
    its own request; and a fresh PIXELS_REQ then reads the whole tile."""
    to_node, from_node = render_trace(tmp_path)
    replay_frame(line, to_node, from_node)
    line.send(hl.encode_request(hl.H_PIXELS_REQ))
    first = [line.recv(), line.recv()]
    assert [hl.message_type(m) for m in first] == [hl.H_PIXELS] * 2
    second = gtbench.NodeLine(line.path, ser=line.ser)
    second.send(hl.encode_request(hl.H_IDENTIFY_REQ))
    assert hl.message_type(second.recv()) == hl.H_IDENTIFY
    second.send(hl.encode_request(hl.H_PIXELS_REQ))
    rest = []
    while not rest or hl.message_type(rest[-1]) != hl.H_PIXELS_END:
        rest.append(second.recv())
        assert len(rest) <= 64
    want = traced_pixels(from_node)
    assert first == want[:2] and rest[:-1] == want
    second.settle()


def test_setup_ends_once(array, line, tmp_path):
    """SETUP_END twice: the second is refused with ERROR GT_ESTATE and costs
    no memory (each used to lay the index out again), START needs a CAMERA
    after every CONFIG, and the frame still runs afterwards."""
    to_node, from_node = render_trace(tmp_path)
    end = next(k for k, m in enumerate(to_node) if hl.message_type(m) == hl.H_SETUP_END)
    for m in to_node[:end + 1]:
        if hl.message_type(m) in ANSWER:
            line.request(m, ANSWER[hl.message_type(m)])
        else:
            line.send(m)
    first = line.status()
    assert first.flags & hl.STATUS_FLAG_CONFIGURED and not first.flags & hl.STATUS_FLAG_OVERFLOW
    e = hl.decode_error(line.request(to_node[end], hl.H_ERROR))
    assert e.code == hl.ESTATE, e
    assert line.status().arena_peak == first.arena_peak
    # the same CONFIG again, with no CAMERA after it: START is refused
    config = next(m for m in to_node if hl.message_type(m) == hl.H_CONFIG)
    line.send(config)
    line.request(to_node[end], None)
    e = hl.decode_error(line.request(hl.encode_request(hl.H_START), hl.H_ERROR))
    assert e.code == hl.ESTATE, e
    got, _ = replay_frame(line, to_node, from_node)
    assert got == traced_pixels(from_node)


# ---- 5. a noisy line ----


@pytest.mark.parametrize("rate", [0.01])
def test_render_on_noisy_line(rate, tmp_path):
    """The frame of test 2 through an array server that damages or drops 1%
    of the bytes on the host line each way: the pixels still match."""
    srv = gtbench.ArrayServer(fault_rate=rate, seed=11)
    try:
        ln = gtbench.NodeLine(srv.ptys[0], rto_ms=100, timeout=20)
        to_node, from_node = render_trace(tmp_path)
        got, _ = replay_frame(ln, to_node, from_node)
        assert got == traced_pixels(from_node)
        node = ln.link()
        st = ln.he.stats
        print(f"# {rate:.0%} faults: host retransmitted {st.retransmits}, node "
              f"{node.stats.retransmits}; bad frames host {st.bad_frames} node "
              f"{node.stats.bad_frames}; {st.bytes_out} bytes out, {st.bytes_in} in")
        # the faults happened, and the link layer had to recover from them
        assert st.bad_frames + node.stats.bad_frames > 0, "no damaged frame: no faults injected"
        assert st.retransmits + node.stats.retransmits > 0
        ln.close()
        assert srv.alive()
    finally:
        srv.stop()


# ---- 6. garbage on every host line, then a normal frame ----


def garbage(rng: random.Random, total: int) -> bytes:
    """About 'total' bytes of what a broken or hostile host might send: raw
    random bytes; frames with a good CRC around random payloads (they pass
    the framing and reach the link layer); and whole sessions (a SYN with a
    random nonce, then in-sequence DATA fragments) carrying random host
    messages, most of them with a real message type, so they pass the link
    layer too and reach the node's message handling. Sessions are short
    because a node answers a bad message with ERROR and then waits for that
    to be acknowledged (which garbage never does) before it takes another:
    the next SYN ends that wait."""
    out = bytearray()
    types = list(range(hl.H_CONFIG, hl.H_LINK_REQ + 1)) + [0x00, hl.H_STATUS, hl.H_PIXELS, 0xFF]
    while len(out) < total:
        kind = rng.randrange(3)
        if kind == 0:
            out += bytes(rng.randrange(256) for _ in range(rng.randrange(1, 600)))
        elif kind == 1:
            for _ in range(rng.randrange(1, 20)):
                n = rng.randrange(1, hl.PAYLOAD_MAX + 1)
                out += hl.gtframe.encode(bytes(rng.randrange(256) for _ in range(n)))
        else:
            seq, nonce = rng.randrange(256), rng.randrange(1, 0x10000)
            first = True
            for _ in range(rng.choice((1, 1, 1, 2, 5))):
                msg = bytes([rng.choice(types)]) + bytes(
                    rng.randrange(256) for _ in range(rng.choice((0, 1, 2, 7, 27, 40, 120))))
                for k in range(0, len(msg), hl.FRAG_MAX):
                    more = k + hl.FRAG_MAX < len(msg)
                    flags = hl.DATA | (hl.F_SYN if first else 0) | (hl.F_MORE if more else 0)
                    out += hl.gtframe.encode(hl.data_payload(
                        flags, seq, msg[k:k + hl.FRAG_MAX], nonce if first else None))
                    seq, first = (seq + 1) & 0xFF, False
    return bytes(out)


@pytest.mark.parametrize("qemu", VARIANTS)
def test_garbage_then_frame_bit_identical(qemu, tmp_path):
    """Tens of kilobytes of garbage on each of the four host lines of a 2x2
    array, then `gridtrace render --transport serial` through the same
    lines: no node dies, and the picture is the simulator's, bit for bit."""
    scene = tmp_path / "tiny.nff"
    scene.write_text(TINY_NFF)
    want = tmp_path / "sim.png"
    r = subprocess.run([str(gtbench.GRIDTRACE), "render", str(scene), "-o", str(want), "--array",
                        "2x2", "--size", "32x32", "--quiet"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    srv = gtbench.ArrayServer(dims="2x2", qemu=qemu)
    try:
        pids = srv.node_pids()
        assert len(pids) == 4
        sent = []
        for node, path in enumerate(srv.ptys):
            junk = garbage(random.Random(4000 + node), 48 * 1024)
            ser = gtbench.serial.Serial(path, gtbench.BAUD, timeout=0, write_timeout=10)
            for k in range(0, len(junk), 512):
                ser.write(junk[k:k + 512])
                ser.read(ser.in_waiting or 1)  # the node's answers: read, not kept
            ser.close()
            sent.append(len(junk))
        # what the nodes saw: a fresh session asks each for its counters
        bad, good, rejects = [], [], []
        for path in srv.ptys:
            ln = gtbench.NodeLine(path, timeout=60)
            c = ln.link()
            bad.append(c.stats.bad_frames)
            good.append(c.stats.frames_in)
            rejects.append(c.host_rejects)
            ln.close()
        assert srv.node_pids() == pids, "a node died or was restarted by the garbage"
        # the garbage reached every layer: the framing (damaged frames), the
        # link layer (frames with a good CRC) and the message handling
        # (messages the node refused with ERROR)
        assert all(b > 0 for b in bad), f"a node saw no damaged frame: {bad}"
        assert all(g > 100 for g in good), f"too few good frames in the garbage: {good}"
        assert sum(rejects) > 0, f"no garbage message reached the nodes: {rejects}"
        got = tmp_path / "serial.png"
        r = subprocess.run([str(gtbench.GRIDTRACE), "render", str(scene), "-o", str(got),
                            "--array", "2x2", "--size", "32x32", "--quiet", "--transport",
                            "serial", "--port", ",".join(srv.ptys)],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        assert got.read_bytes() == want.read_bytes(), "the picture after the garbage differs"
        assert srv.node_pids() == pids
        print(f"# {sum(sent)} bytes of garbage on 4 lines ({sent}); per node: bad frames "
              f"{bad}, good frames {good}, messages refused {rejects}; then a 32x32 frame, "
              f"bit-identical")
    finally:
        srv.stop()


# ---- 7. garbage on the links of a node process, then a normal frame ----


class BackplaneLine:
    """A node program run directly, with this test as its backplane: the
    pyserial-like object NodeLine needs (fileno, read, in_waiting, write,
    flush, close), carrying host-line bytes in channel-6 frames on the
    node's stdin and stdout, and throwing away whatever else it sends
    (RELEASEs, packets for neighbours)."""

    def __init__(self, argv: list[str]):
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     cwd=gtbench.ROOT)
        os.set_blocking(self.proc.stdout.fileno(), False)
        self.dec = gtbench.gtframe.Decoder()
        self.other_frames = 0
        self.in_waiting = 0

    def fileno(self) -> int:
        return self.proc.stdout.fileno()

    def read(self, n: int) -> bytes:
        try:
            raw = os.read(self.fileno(), 65536)
        except BlockingIOError:
            return b""
        host = bytearray()
        for f in self.dec.feed(raw):
            if len(f) >= 2 and f[0] == gtbench.gtframe.CHAN_HOST and \
                    f[1] == gtbench.gtframe.FK_HOST_BYTES:
                host += f[2:]
            else:
                self.other_frames += 1
        return bytes(host)

    def write(self, b: bytes) -> None:
        step = gtbench.gtframe.HOST_CHUNK_MAX
        for k in range(0, len(b), step):
            self.write_raw(gtbench.gtframe.encode(
                bytes([gtbench.gtframe.CHAN_HOST, gtbench.gtframe.FK_HOST_BYTES]) + b[k:k + step]))

    def write_raw(self, b: bytes) -> None:
        self.proc.stdin.write(b)
        self.proc.stdin.flush()

    def flush(self) -> None:
        pass

    def close(self) -> int:
        self.proc.stdin.close()  # the node powers off when its input closes
        rc = self.proc.wait(timeout=30)
        self.proc.stdout.close()
        return rc


def random_ray(rng: random.Random) -> bytes:
    """A well-formed ray packet with random fields: anywhere in the array,
    any direction, kind and route; mostly what the node accepts (a pixel of
    its 16x16 image, depth 1..5, light 0, the one light), sometimes not."""
    while True:
        try:
            return gtwire.ray_encode(gtwire.RayPacket(
                kind=rng.randrange(4), depth=rng.choice((1, 2, 3, 4, 5) * 3 + (0, 9)),
                light=0 if rng.randrange(10) else rng.randrange(16), route=rng.randrange(3),
                px=rng.randrange(17), py=rng.randrange(17),
                origin=tuple(rng.randrange(0x10000) for _ in range(3)),
                dir=tuple(rng.randrange(-16384, 16385) for _ in range(3)),
                intensity=tuple(rng.randrange(256) for _ in range(3))))
        except gtwire.GtWireError:
            continue  # a direction of all zeros, say


def link_garbage(rng: random.Random, total: int) -> bytes:
    """About 'total' bytes of backplane frames as a broken neighbour or
    backplane might send: packets on every channel with random class and
    reserve bytes, half of them well-formed ray or return packets with
    random fields, so the node decodes and traces them (or refuses them for
    what they say);
    RELEASEs with random fields; unknown kinds; host-line chunks of random
    bytes; and raw random bytes between frames."""
    fg = gtbench.gtframe
    out = bytearray()
    while len(out) < total:
        chan, kind = rng.randrange(8), rng.choice((fg.FK_PACKET,) * 6 + (fg.FK_RELEASE, 0, 9))
        if kind == fg.FK_PACKET:
            shape = rng.randrange(4)
            if shape == 0:
                body = random_ray(rng)
            elif shape == 1:
                body = gtwire.return_encode(gtwire.ReturnPacket(
                    px=rng.randrange(24), py=rng.randrange(24),
                    intensity=tuple(rng.randrange(0x10000) for _ in range(3))))
            else:
                body = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80)))
            payload = bytes([chan, kind, rng.randrange(256), rng.randrange(3)]) + \
                bytes(rng.randrange(256) for _ in range(4)) + body
        elif kind == fg.FK_RELEASE:
            payload = bytes([chan, kind, rng.randrange(256), rng.randrange(3)]) + \
                struct.pack(">H", rng.randrange(0x10000))
        elif chan == fg.CHAN_HOST:
            payload = bytes([chan, fg.FK_HOST_BYTES]) + bytes(rng.randrange(256) for _ in
                                                              range(rng.randrange(1, 200)))
        else:
            payload = bytes([chan, kind]) + bytes(rng.randrange(256) for _ in range(6))
        out += fg.encode(payload)
        if rng.randrange(8) == 0:
            out += bytes(rng.randrange(256) for _ in range(rng.randrange(1, 100)))
    return bytes(out)


@pytest.mark.parametrize("qemu", VARIANTS)
def test_link_garbage_then_frame_bit_identical(qemu, tmp_path):
    """A node process wired on all six links gets a frame, then 64 KB of
    garbage on its links and host channel (rays and returns with random
    contents among it, which it traces), then the same frame again: it is
    still running, and both frames' pixels are the simulator's."""
    prog = ["qemu-m68k-static", "-cpu", "m68000", str(gtbench.M68K_ELF)] if qemu else \
        [str(gtbench.GRIDTRACE.parent / "gridtrace-node")]
    bp = BackplaneLine(prog + [str(NODE_RAM), "4096", "5", "63"])
    try:
        line = gtbench.NodeLine("backplane", ser=bp, timeout=60)
        to_node, from_node = render_trace(tmp_path)
        want = traced_pixels(from_node)
        got, _ = replay_frame(line, to_node, from_node)
        assert got == want, "the first frame differs"
        before = line.status()
        counters = lambda: hl.decode_counters(line.request(hl.encode_request(hl.H_COUNTERS_REQ),
                                                           hl.H_COUNTERS))
        ctr0 = counters()
        rng = random.Random(77 if qemu else 76)
        junk = link_garbage(rng, 64 * 1024)
        for k in range(0, len(junk), 1024):
            bp.write_raw(junk[k:k + 1024])
            bp.read(0)  # what the node sends meanwhile: read, not kept
            assert bp.proc.poll() is None, f"the node died after {k} bytes of garbage"
        line = gtbench.NodeLine("backplane", ser=bp, timeout=60)  # a new session
        line.drain()
        after = line.status()
        ctr = {k: v - ctr0[k] for k, v in counters().items()}
        # the garbage got in: the node took link packets (and traced the
        # ones that decoded), and it said which link sent bad ones
        assert after.consumed > before.consumed + 100, (before, after)
        assert after.last_error != 0, after
        assert ctr["ray_passes"] > 50 and ctr["return_passes"] > 50, ctr
        got, _ = replay_frame(line, to_node, from_node)
        assert got == want, "the frame after the garbage differs"
        c = line.link()
        print(f"# {len(junk)} bytes of link garbage: {after.consumed - before.consumed} packets "
              f"taken ({ctr['ray_passes']} ray passes, {ctr['return_passes']} return passes, "
              f"{ctr['intersection_tests']} intersection tests), last error {after.last_error} on link {after.error_link}; line counters "
              f"after the second frame {c.stats}; {bp.other_frames} link frames from the node "
              f"thrown away")
    finally:
        rc = bp.close()
    assert rc == 0, f"the node program exited with status {rc}"
