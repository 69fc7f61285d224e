"""Tests for gthostlink, the Python twin of the host line.

Checks the shared vectors in protocol/vectors/hostlink.hex (format:
docs/protocol.md, "Host link"; tests/unit/test_hostlink.c checks the same
file against the C), then two links back to back through in-memory
queues (ordering, timeouts, lost acknowledgements, sessions, random
faults), the run-length code, the host-message codecs, and that the
listing of hostlink.hex in docs/protocol.md is a verbatim copy of it.

    python3 -m pytest -q protocol/python
    python3 protocol/python/test_gthostlink.py --write-doc   # refresh the listing
"""

from __future__ import annotations

import dataclasses
import random
import struct
from pathlib import Path

import pytest

import gtframe
import gthostlink as hl
import gtvectors
from gtvectors import read_vectors, split_line, split_values

HERE = Path(__file__).resolve().parent
VEC_FILE = HERE.parent / "vectors" / "hostlink.hex"
DOC = HERE.parent.parent / "docs" / "protocol.md"

RECORDS = ("data", "msg", "ack", "rle", "rx")
HEX_KEYS = ("hex", "data", "payload", "msg", "rgb", "reply")
COUNTERS = tuple(n for n in hl.STATS_FIELDS if n not in ("bytes_in", "bytes_out"))
DEFAULT_RXCAP = 256
PREAMBLE_MSG = b"\x08"


# ---- the vector file ----


@dataclasses.dataclass
class Vector:
    line: int
    rec: str
    name: str
    ints: dict[str, int]
    blobs: dict[str, bytes]
    err: str | None

    @property
    def id(self) -> str:
        return f"{self.rec}:{self.name}"


def parse_line(lineno: int, line: str) -> Vector | None:
    where = f"hostlink.hex:{lineno}"
    split = split_line(where, line, RECORDS)
    if split is None:
        return None
    rec, name, values = split
    lists, blobs, err = split_values(where, values, HEX_KEYS, errors=("EINVAL",))
    for key, value in lists.items():
        if len(value) != 1:  # this file's integer keys hold one value each
            raise ValueError(f"{where}: bad value {key}={values[key]}")
    if "hex" not in blobs:
        raise ValueError(f"{where}: no hex=")
    ints = {key: value[0] for key, value in lists.items()}
    return Vector(lineno, rec, name, ints, blobs, err)


def parse_file() -> list[Vector]:
    return read_vectors(VEC_FILE, parse_line)


ALL = parse_file()


def of(rec: str) -> list[Vector]:
    return [v for v in ALL if v.rec == rec]


# keys each record may carry: (required ints, optional ints, required blobs, optional blobs)
KEYS = {
    "data": ({"syn", "more", "seq"}, {"nonce"}, {"data", "payload", "hex"}, set()),
    "msg": ({"seq"}, {"nonce"}, {"msg", "hex"}, set()),
    "ack": ({"seq"}, {"nonce", "held"}, {"payload", "hex"}, set()),
    "rle": ({"count"}, set(), {"hex"}, {"rgb"}),
    "rx": ({"role", "state", "nonce"}, {"expect", "rxcap", "peek", *COUNTERS},
           {"hex"}, {"msg", "reply"}),
}


def test_vector_ids_unique():
    ids = [v.id for v in ALL]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("v", ALL, ids=lambda v: v.id)
def test_vector_keys(v: Vector):
    need_i, may_i, need_b, may_b = KEYS[v.rec]
    assert need_i <= v.ints.keys() <= need_i | may_i, sorted(v.ints)
    assert need_b <= v.blobs.keys() <= need_b | may_b, sorted(v.blobs)
    if v.rec == "data":
        assert ("nonce" in v.ints) == bool(v.ints["syn"])
    if v.rec == "rle":
        assert ("rgb" in v.blobs) != (v.err is not None)
    else:
        assert v.err is None
    if v.rec == "rx":
        assert ("expect" in v.ints) == bool(v.ints["state"])
        assert not ("msg" in v.blobs and "peek" in v.ints)


def test_vector_coverage():
    """The vectors keep covering what docs/protocol.md promises."""
    data = of("data")
    assert any(v.ints["syn"] for v in data) and any(v.ints["more"] for v in data)
    assert any(v.ints["seq"] == 255 for v in data) and any(len(v.blobs["data"]) == 64 for v in data)
    assert any(len(v.blobs["msg"]) > 2 * hl.FRAG_MAX for v in of("msg"))
    assert len(of("ack")) >= 3
    rle = of("rle")
    assert sum(v.err is None for v in rle) >= 10 and sum(v.err is not None for v in rle) >= 8
    moved = {k for v in of("rx") for k in v.ints if k in COUNTERS}
    assert moved >= {"frames_in", "bad_frames", "bad_header", "out_of_seq", "duplicates",
                     "too_long", "frames_out"}


# ---- helpers: a link whose output is collected, and the preamble ----


class Wire:
    """What a link writes, kept (never fed back from inside the call)."""

    def __init__(self):
        self.bytes = bytearray()

    def __call__(self, b: bytes) -> None:
        self.bytes += b

    def take(self) -> bytes:
        out = bytes(self.bytes)
        self.bytes.clear()
        return out


def frames_of(b: bytes) -> list[bytes]:
    """Split written bytes into whole frames (each with its 0x00)."""
    out, start = [], 0
    for i, x in enumerate(b):
        if x == 0:
            out.append(b[start:i + 1])
            start = i + 1
    assert start == len(b), "written bytes end inside a frame"
    return out


def ack_for(seq: int, nonce: int | None = None) -> bytes:
    """The ACK of fragment seq; of a SYN fragment, with its nonce."""
    if nonce is None:
        return gtframe.encode(bytes([hl.ACK, seq & 0xFF]))
    return gtframe.encode(bytes([hl.ACK | hl.F_SYN, seq & 0xFF, nonce >> 8, nonce & 0xFF]))


def syn_frame(seq: int, nonce: int, data: bytes, more: bool = False) -> bytes:
    flags = hl.DATA | hl.F_SYN | (hl.F_MORE if more else 0)
    return gtframe.encode(bytes([flags, seq & 0xFF]) + struct.pack(">H", nonce) + data)


def receiver(v: Vector) -> tuple[hl.HostLink, Wire]:
    """The rx vector's receiver, in its stated state, its output cleared."""
    w = Wire()
    link = hl.HostLink(v.ints["role"], v.ints.get("rxcap", DEFAULT_RXCAP), 256, 50, w)
    nonce = v.ints["nonce"]
    if link.role == hl.INITIATOR:
        link.connect(nonce)
    if v.ints["state"]:
        link.feed(syn_frame(v.ints["expect"] - 1, nonce, PREAMBLE_MSG), 0)
        assert link.peek() == 1 and link.message() == PREAMBLE_MSG
        link.take()
        assert w.take() == ack_for(v.ints["expect"] - 1, nonce)
    return link, w


def sender_at(seq: int, nonce: int | None) -> tuple[hl.HostLink, Wire]:
    """An initiator whose next fragment is numbered seq, SYN with nonce if
    given (only a fresh session's first fragment, seq 0, can be)."""
    w = Wire()
    link = hl.HostLink(hl.INITIATOR, 256, 2048, 50, w)
    if nonce is not None:
        assert seq == 0
        link.connect(nonce)
        return link, w
    link.connect(0)
    # open the session: the SYN fragment, acknowledged with its nonce
    assert link.send(b"\x08", 0) == hl.OK
    link.feed(ack_for(0, 0), 0)
    assert link.can_send()
    while link.tx_seq != seq:
        assert link.send(b"\x08", 0) == hl.OK
        link.feed(ack_for(link.tx_seq), 0)
        assert link.can_send()
    w.take()
    return link, w


# ---- data, msg, ack vectors ----


@pytest.mark.parametrize("v", of("data"), ids=lambda v: v.id)
def test_data_vector(v: Vector):
    syn, more, seq = v.ints["syn"], v.ints["more"], v.ints["seq"]
    nonce = v.ints.get("nonce")
    data, payload, frame = v.blobs["data"], v.blobs["payload"], v.blobs["hex"]
    flags = hl.DATA | (hl.F_SYN if syn else 0) | (hl.F_MORE if more else 0)
    # the header layout, and the framing of the payload
    assert payload == hl.data_payload(flags, seq, data, nonce)
    assert len(data) <= hl.FRAG_MAX and (not more or len(data) == hl.FRAG_MAX)
    assert gtframe.encode(payload) == frame, gtframe.encode(payload).hex()
    assert gtframe.decode(frame) == payload
    assert len(frame) <= hl.FRAME_MAX
    # the sender writes exactly this frame as its first
    tx, w = sender_at(seq, nonce)
    msg = data + (b"\x00" if more else b"")
    assert tx.send(msg, 0) == hl.OK
    assert w.take() == frame
    # a receiver expecting it takes it in
    rx = hl.HostLink(hl.RESPONDER, 256, 256, 50, Wire())
    if not syn:
        rx.feed(syn_frame((seq - 1) & 0xFF, 0x1234, PREAMBLE_MSG), 0)
        rx.take()
    rx.write.take()
    rx.feed(frame, 0)
    if more:
        assert rx.peek() == 0 and rx.write.take() == ack_for(seq, nonce)
    else:
        assert rx.peek() == len(data) and rx.message() == data and rx.write.take() == b""
        rx.take()
        assert rx.write.take() == ack_for(seq, nonce)
    assert rx.st.frames_in == 1 + (not syn) and rx.st.bad_frames == rx.st.bad_header == 0


@pytest.mark.parametrize("v", of("msg"), ids=lambda v: v.id)
def test_msg_vector(v: Vector):
    seq, nonce, msg = v.ints["seq"], v.ints.get("nonce"), v.blobs["msg"]
    want = frames_of(v.blobs["hex"])
    assert len(want) == (len(msg) + hl.FRAG_MAX - 1) // hl.FRAG_MAX
    tx, w = sender_at(seq, nonce)
    assert tx.send(msg, 0) == hl.OK
    got = []
    for k in range(len(want)):
        got.append(w.take())
        assert not tx.can_send()
        tx.feed(ack_for((seq + k) & 0xFF, nonce if k == 0 else None), 0)
    assert tx.can_send() and w.take() == b""
    assert got == want, [g.hex() for g in got]
    # and a receiver reassembles it
    rx = hl.HostLink(hl.RESPONDER, 2048, 256, 50, Wire())
    if nonce is None:
        rx.feed(syn_frame((seq - 1) & 0xFF, 0x1234, PREAMBLE_MSG), 0)
        rx.take()
    rx.feed(v.blobs["hex"], 0)
    assert rx.peek() == len(msg) and rx.message() == msg


def check_held(seq: int, nonce: int | None, frame: bytes) -> None:
    """A receiver holding the message whose last fragment is seq answers
    its repeat with this HELD frame; a sender waiting on seq is not released
    by it and repeats only after HELD_FACTOR timeouts."""
    rx = hl.HostLink(hl.RESPONDER, 256, 256, 50, Wire())
    if nonce is None:
        rx.feed(syn_frame((seq - 1) & 0xFF, 0x1234, PREAMBLE_MSG), 0)
        rx.take()
        f = gtframe.encode(hl.data_payload(hl.DATA, seq, PREAMBLE_MSG))
    else:
        f = syn_frame(seq, nonce, PREAMBLE_MSG)
    rx.feed(f, 0)
    rx.write.take()
    rx.feed(f, 0)  # again, while held
    assert rx.write.take() == frame
    tx, w = sender_at(seq, nonce)
    tx.send(b"\x0b", 0)
    w.take()
    tx.feed(frame, 0)
    assert not tx.can_send() and tx.timeout(0) == 50 * hl.HELD_FACTOR
    tx.poll(50 * hl.HELD_FACTOR - 1)
    assert w.take() == b""
    tx.poll(50 * hl.HELD_FACTOR)
    assert w.take() != b""


@pytest.mark.parametrize("v", of("ack"), ids=lambda v: v.id)
def test_ack_vector(v: Vector):
    seq, payload, frame = v.ints["seq"], v.blobs["payload"], v.blobs["hex"]
    nonce = v.ints.get("nonce")
    held = v.ints.get("held", 0) == 1
    h = hl.F_HELD if held else 0
    if nonce is None:
        assert payload == bytes([hl.ACK | h, seq])
        assert len(frame) == hl.ACK_FRAME_BYTES
    else:  # the ACK of a SYN fragment carries the session's nonce
        assert payload == bytes([hl.ACK | hl.F_SYN | h, seq, nonce >> 8, nonce & 0xFF])
        assert len(frame) == hl.ACK_FRAME_BYTES + 2 and seq == 0
    assert gtframe.encode(payload) == frame
    assert hl.ack_frame(seq, nonce, held) == frame
    if held:
        check_held(seq, nonce, frame)
        return
    # a receiver taking a message whose last fragment is seq writes it: a SYN
    # fragment to a fresh responder, a plain one inside a session
    rx = hl.HostLink(hl.RESPONDER, 256, 256, 50, Wire())
    if nonce is None:
        rx.feed(syn_frame((seq - 1) & 0xFF, 0x1234, PREAMBLE_MSG), 0)
        rx.take()
        rx.write.take()
        rx.feed(gtframe.encode(hl.data_payload(hl.DATA, seq, PREAMBLE_MSG)), 0)
    else:
        rx.feed(syn_frame(seq, nonce, PREAMBLE_MSG), 0)
    rx.take()
    assert rx.write.take() == frame
    # and a sender waiting on seq is released by it, not by the other kind
    tx, w = sender_at(seq, nonce)
    tx.send(b"\x0b", 0)
    assert not tx.can_send()
    tx.feed(hl.ack_frame(seq, None if nonce is not None else 0x1234), 0)
    assert not tx.can_send()
    tx.feed(frame, 0)
    assert tx.can_send() and tx.timeout(0) == -1


# ---- rle vectors ----


@pytest.mark.parametrize("v", of("rle"), ids=lambda v: v.id)
def test_rle_vector(v: Vector):
    count, coded = v.ints["count"], v.blobs["hex"]
    if v.err:
        with pytest.raises(hl.HostMsgError) as e:
            hl.rle_decode(coded, count)
        assert e.value.code == "EINVAL"
        return
    rgb = v.blobs["rgb"]
    assert len(rgb) == 3 * count
    assert hl.rle_encode(rgb) == coded, hl.rle_encode(rgb).hex()
    assert hl.rle_decode(coded, count) == rgb
    assert len(coded) <= hl.rle_max_bytes(count)
    for other in (count - 1, count + 1):
        if other >= 0:
            with pytest.raises(hl.HostMsgError):
                hl.rle_decode(coded, other)
    if coded:
        with pytest.raises(hl.HostMsgError):
            hl.rle_decode(coded[:-1], count)
        with pytest.raises(hl.HostMsgError) as e:
            hl.rle_encode(rgb, cap=len(coded) - 1)
        assert e.value.code == "ESHORT"
    assert hl.rle_encode(rgb, cap=len(coded)) == coded


# ---- rx vectors ----


@pytest.mark.parametrize("v", of("rx"), ids=lambda v: v.id)
def test_rx_vector(v: Vector):
    link, w = receiver(v)
    before = link.st.as_list()
    fed = v.blobs["hex"]
    link.feed(fed, 0)
    want_msg = v.blobs.get("msg")
    want_peek = len(want_msg) if want_msg is not None else v.ints.get("peek", 0)
    assert link.peek() == want_peek
    if want_msg is not None:
        assert link.message() == want_msg
    if want_peek:
        link.take()
        assert link.peek() == 0
    reply = v.blobs.get("reply", b"")
    assert w.take() == reply
    delta = dict(zip(hl.STATS_FIELDS, (a - b for a, b in zip(link.st.as_list(), before))))
    want = {k: v.ints.get(k, 0) for k in COUNTERS}
    want["bytes_in"] = len(fed)
    want["bytes_out"] = len(reply)
    assert delta == want


# ---- two links back to back ----


class Pair:
    """An initiator and a responder joined by two in-memory queues; bytes
    move only when deliver() is called, so a test decides what is lost."""

    def __init__(self, rx_cap: int = 2048, rto: int = 50, nonce: int = 0x5A5A):
        self.q = {hl.INITIATOR: bytearray(), hl.RESPONDER: bytearray()}
        self.host = hl.HostLink(hl.INITIATOR, rx_cap, 2048, rto,
                                lambda b: self.q[hl.INITIATOR].extend(b))
        self.node = hl.HostLink(hl.RESPONDER, rx_cap, 2048, rto,
                                lambda b: self.q[hl.RESPONDER].extend(b))
        self.host.connect(nonce)

    def deliver(self, now: int, fault=None) -> bool:
        """Move what each side wrote to the other (through fault if given)."""
        moved = False
        for src, dst in ((hl.INITIATOR, self.node), (hl.RESPONDER, self.host)):
            b = bytes(self.q[src])
            self.q[src].clear()
            if fault:
                b = fault(b)
            if b:
                dst.feed(b, now)
                moved = True
        return moved


def take_all(link: hl.HostLink, got: list[bytes]) -> None:
    n = link.peek()
    if n:
        assert n > 0
        got.append(link.message())
        link.take()


def test_back_to_back_lengths_in_order():
    p = Pair()
    rng = random.Random(3)
    sent, got = [], []
    now = 0
    for length in list(range(1, 200)) + [255, 256, 257, 1000, 2000]:
        m = bytes(rng.randrange(256) for _ in range(length))
        assert p.host.send(m, now) == hl.OK
        sent.append(m)
        while p.deliver(now):
            take_all(p.node, got)
        assert p.host.can_send()
    assert got == sent
    assert p.host.st.retransmits == 0 and p.node.st.duplicates == 0


def test_both_directions_and_retransmit_at_rto():
    p = Pair(rto=50)
    assert p.host.send(b"\x0b", 1000) == hl.OK
    p.q[hl.INITIATOR].clear()  # lost
    for t in (1000, 1020, 1049):
        p.host.poll(t)
        assert p.host.st.retransmits == 0 and p.host.timeout(t) == 50 - (t - 1000)
    p.host.poll(1050)
    assert p.host.st.retransmits == 1 and p.host.timeout(1050) == 50
    p.deliver(1050)
    assert p.node.peek() == 1
    p.node.take()
    assert p.node.send(b"\x86reply", 1051) == hl.OK
    p.deliver(1051)
    p.deliver(1051)
    assert p.host.peek() == 6 and p.host.message() == b"\x86reply"
    assert p.host.can_send() and p.host.timeout(1051) == -1


def test_lost_ack_duplicate_reacked_not_redelivered():
    p = Pair()
    got = []
    p.host.send(b"\x08", 0)
    p.deliver(0)
    take_all(p.node, got)
    p.q[hl.RESPONDER].clear()  # the ACK is lost
    p.host.poll(50)
    p.deliver(50)
    take_all(p.node, got)
    assert got == [b"\x08"] and p.node.st.duplicates == 1
    p.deliver(50)
    assert p.host.can_send()


def test_timestamps_wrap():
    p = Pair(rto=50)
    t0 = 0xFFFFFFF0
    p.host.send(b"\x08", t0)
    p.q[hl.INITIATOR].clear()
    p.host.poll((t0 + 49) & 0xFFFFFFFF)
    assert p.host.st.retransmits == 0
    p.host.poll((t0 + 50) & 0xFFFFFFFF)
    assert p.host.st.retransmits == 1


def test_new_nonce_restarts_responder_and_old_frames_are_ignored():
    p = Pair(nonce=1)
    p.host.send(b"\x08", 0)
    p.deliver(0)
    p.node.take()
    p.node.send(b"\x81" + bytes(200), 0)  # a multi-fragment answer
    p.deliver(0)  # the ACK of the request reaches the host; fragment 0 too
    stale = bytes(p.q[hl.RESPONDER])
    # the host restarts before reading the answer: a new session
    p.q[hl.INITIATOR].clear()
    p.host.connect(2)
    p.host.send(b"\x0b", 10)
    p.deliver(10)
    assert p.node.rx_nonce == 2 and p.node.peek() == 1 and p.node.can_send()
    p.host.feed(stale, 10)  # what was left of the old answer
    assert p.host.peek() == 0
    p.node.take()
    p.node.send(b"\x86", 10)
    p.deliver(10)
    p.deliver(10)
    assert p.host.peek() == 1 and p.host.message() == b"\x86"


def random_fault(rng: random.Random, rate: float):
    def fault(b: bytes) -> bytes:
        out = bytearray()
        for x in b:
            r = rng.random()
            if r < rate / 2:
                continue  # dropped
            if r < rate:
                x ^= 1 << rng.randrange(8)  # flipped
            out.append(x)
        return bytes(out)
    return fault


@pytest.mark.parametrize("rate", [0.01, 0.05])
def test_random_faults_exactly_once_in_order(rate):
    rng = random.Random(int(rate * 1000))
    p = Pair(rto=30)
    fault = random_fault(rng, rate)
    sent = [bytes(rng.randrange(256) for _ in range(rng.randint(1, 300))) for _ in range(200)]
    got_node, got_host = [], []
    now, i, echoed = 0, 0, 0
    while len(got_host) < len(sent) and now < 10_000_000:
        if i < len(sent) and p.host.can_send():
            p.host.send(sent[i], now)
            i += 1
        p.deliver(now, fault)
        take_all(p.node, got_node)
        # the node answers every message with it reversed, one at a time
        if echoed < len(got_node) and p.node.can_send():
            p.node.send(got_node[echoed][::-1], now)
            echoed += 1
        take_all(p.host, got_host)
        now += 5
        p.host.poll(now)
        p.node.poll(now)
    assert got_node == sent
    assert got_host == [m[::-1] for m in sent]
    print(f"# {rate:.0%} faults: {p.host.st.retransmits + p.node.st.retransmits} retransmissions")


# ---- the run-length code ----


def test_rle_round_trips():
    rng = random.Random(5)
    palette = [bytes(rng.randrange(256) for _ in range(3)) for _ in range(4)]
    for k in range(2000):
        n = rng.randint(0, 300)
        style = k % 4
        px = []
        while len(px) < n:
            if style == 0:
                px.append(bytes(rng.randrange(256) for _ in range(3)))
            elif style == 1:
                px += [rng.choice(palette)] * rng.randint(1, 140)
            else:
                px.append(rng.choice(palette[:style]))
        rgb = b"".join(px[:n])
        coded = hl.rle_encode(rgb)
        assert len(coded) <= hl.rle_max_bytes(n)
        assert hl.rle_decode(coded, n) == rgb


def test_rle_decode_random_bytes_never_crash():
    rng = random.Random(6)
    for _ in range(3000):
        b = bytes(rng.randrange(256) for _ in range(rng.randint(0, 40)))
        try:
            out = hl.rle_decode(b, rng.randint(0, 64))
        except hl.HostMsgError as e:
            assert e.code == "EINVAL"
        else:
            assert hl.rle_encode(out) is not None


# ---- host messages ----


def test_identify_layout():
    m = bytes.fromhex("86_4754_01_00_04_01_00020000_000186a0_1000_03_0001_0007_020100_040201_05"
                      .replace("_", ""))
    i = hl.decode_identify(m)
    assert i == hl.Identify(1, 0, 4, hl.CPU_M68000, 131072, 100000, 4096, 3, 1, 7, (2, 1, 0),
                            (4, 2, 1), 5)
    assert i.configured and hl.encode_identify(i) == m
    for bad in (m[:-1], m + b"\0", b"\x86GX" + m[3:], b"\x81" + m[1:]):
        with pytest.raises(hl.HostMsgError):
            hl.decode_identify(bad)


def test_status_layout():
    s = hl.Status(1, 2, 3, 4, 5, 6, 7, hl.STATUS_FLAG_CONFIGURED | hl.STATUS_FLAG_STARTED, 9, -5,
                  3, 11)
    m = hl.encode_status(s)
    assert len(m) == hl.STATUS_MSG_BYTES and m[0] == 0x81 and m[29] == 6
    assert m[34:38] == b"\xff\xff\xff\xfb" and m[38] == 3 and m[39:] == b"\0\0\0\x0b"
    assert hl.decode_status(m) == s and s.started


def test_error_link_counters_layout():
    e = hl.decode_error(bytes.fromhex("850a" + "fffffffe"))
    assert e == hl.ErrorMsg(hl.H_PIXELS_REQ, hl.ESHORT)
    assert hl.encode_error(e) == bytes.fromhex("850afffffffe")
    st = hl.Stats(*range(1, 11))
    m = hl.encode_link(st, 42)
    assert m[:2] == bytes([0x87, 11]) and len(m) == 2 + 4 * hl.LINK_FIELDS
    assert hl.decode_link(m) == hl.LinkCounters(st, 42)
    with pytest.raises(hl.HostMsgError):
        hl.decode_link(m[:-1])
    with pytest.raises(hl.HostMsgError):
        hl.decode_link(bytes([0x87, 10]) + bytes(40))  # a field short
    c = hl.decode_counters(hl.encode_counters(list(range(hl.CTR_COUNT))))
    assert c["ray_passes"] == 0 and c["blocked_tries"] == 18


def test_pixels_layout():
    rgb = bytes([0, 0, 0] * 20 + [200, 10, 10] * 9 + [1, 2, 3])
    m = hl.encode_pixels(hl.Pixels(5, 16, rgb))
    assert m[:7] == bytes.fromhex("83_0005_0010_001e".replace("_", ""))
    assert m[7:] == bytes.fromhex("92000000" "87c80a0a" "00010203")  # 20 x 0, 9 x red, 1 literal
    assert hl.decode_pixels(m) == hl.Pixels(5, 16, rgb)
    assert hl.decode_pixels(m).count == 30
    for bad in (m[:6], m[:-1], m[:5] + b"\0\0" + m[7:], m[:5] + b"\0\x41" + m[7:]):
        with pytest.raises(hl.HostMsgError):
            hl.decode_pixels(bad)
    with pytest.raises(hl.HostMsgError):
        hl.encode_pixels(hl.Pixels(0, 0, bytes(3 * 65)))
    assert hl.encode_pixels_end() == b"\x84"
    hl.decode_pixels_end(b"\x84")


def test_requests_and_config():
    for t in hl.REQUESTS:
        assert hl.decode_request(hl.encode_request(t)) == t
        assert hl.decode_message(bytes([t])) == (t, t)
    with pytest.raises(hl.HostMsgError):
        hl.encode_request(hl.H_CONFIG)
    with pytest.raises(hl.HostMsgError):
        hl.decode_request(b"\x08\x00")
    c = hl.Config(3, (1, 0, 0), (2, 2, 1), 16, 16, 5, 1, 2, 3277, (0, 0, 100), 65536)
    m = hl.encode_config(c)
    assert len(m) == hl.CONFIG_MSG_BYTES and m[25:27] == b"\0\0" and m[27] == 0
    assert m[:9] == bytes.fromhex("01_0003_010000_020201".replace("_", ""))
    assert hl.decode_config(m) == c


# ---- the listing in docs/protocol.md ----

LISTING = gtvectors.DocListing(DOC, "hostlink listing", [VEC_FILE], "python3 protocol/python/test_gthostlink.py --write-doc")


def test_doc_listing_matches_vector_file():
    assert LISTING.current(), f"the listing is stale; run: {LISTING.write_cmd}"


if __name__ == "__main__":
    LISTING.main(__file__)
