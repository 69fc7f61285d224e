"""gthostlink - Python twin of a node's host line.

Three layers, each the twin of its C reference, byte for byte and counter
for counter:

* HostLink: the data-link layer, protocol/gt_hostlink.c. Messages cut
  into fragments of at most 64 bytes, one per frame (gtframe: COBS,
  CRC-16/CCITT-FALSE, 0x00), with a flags byte and a sequence number;
  stop-and-wait, the last fragment acknowledged only when the receiver
  takes the message; retransmission driven by a `now` argument (ms, wraps
  at 2**32) so tests need no sleeps. The same state variables, the same
  checks in the same order, the same gt_hl_stats counters.
* rle_encode / rle_decode: protocol/gt_rle.c, the run-length code of the
  PIXELS read-back (the encoder is canonical: the same bytes as the C).
* encoders and decoders of the host messages, protocol/gt_hostmsg.c: the
  same checks in the same order (protocol/vectors/hostmsg.hex is checked
  against both by test_gthostmsg.py and tests/unit/test_hostmsg.c).

HostEnd is the twin of sim/gt_hostend.c: the host's end of one line (an
initiator HostLink with queues), what a bench harness drives.

The link layer mirrors the C API: methods return the C codes (OK, EFULL,
EINVAL, ESHORT as the negative ints of gt_wire.h), because for it they are
flow control, not failures. The message codecs raise HostMsgError whose
.code is 'EINVAL' or 'ESHORT', as gtwire does. docs/protocol.md ("Host
link") has the layouts; protocol/vectors/hostlink.hex the vectors both
this module and tests/unit/test_hostlink.c reproduce.

Python 3.11, standard library only.
"""

from __future__ import annotations

import dataclasses
import struct
from dataclasses import dataclass
from typing import Callable

import gtframe
import gtwire

# ---- gt_wire.h codes ----
OK = 0
EINVAL = -1
ESHORT = -2
EFULL = -4
ESTATE = -5  # message not valid in the node's current state
ENOTSUP = -6  # a feature the node was built without (firmware/gt_opt.h)

# ---- gt_hostlink.h ----
FRAG_MAX = 64  # message bytes per DATA frame
DATA, ACK = 1, 2
KIND_MASK = 0x03
F_SYN = 0x04  # first fragment of a session: a u16 nonce follows seq
F_MORE = 0x08  # more fragments of this message follow
F_HELD = F_MORE  # on an ACK: the fragment arrived, the message is not yet taken
HELD_FACTOR = 8  # after HELD the sender repeats only every HELD_FACTOR timeouts
HEADER_MAX = 4  # flags, seq, nonce (SYN only)
PAYLOAD_MAX = HEADER_MAX + FRAG_MAX


def frame_encoded_max(n: int) -> int:
    """GT_FRAME_ENCODED_MAX: worst-case frame bytes for an n-byte payload."""
    return n + 2 + (n + 2) // 254 + 2


FRAME_MAX = frame_encoded_max(PAYLOAD_MAX)
ACK_FRAME_BYTES = 6  # COBS code, flags, seq, CRC x 2, 0x00
INITIATOR, RESPONDER = 0, 1

_U32 = 0xFFFFFFFF


@dataclass
class Stats:
    """gt_hl_stats, in its field order (the order LINK reports them in)."""

    frames_in: int = 0  # good frames received
    bad_frames: int = 0  # CRC, COBS or length failures, oversize frames included
    bad_header: int = 0  # good CRC but unknown kind or flags, or wrong length
    out_of_seq: int = 0  # DATA neither expected nor a repeat of the last one
    duplicates: int = 0  # DATA already accepted (our ACK was lost): acknowledged again
    too_long: int = 0  # messages longer than the receive buffer: dropped
    frames_out: int = 0  # frames sent: DATA, ACK, repeats
    retransmits: int = 0  # DATA frames sent again after the timeout
    bytes_in: int = 0
    bytes_out: int = 0

    def as_list(self) -> list[int]:
        return [getattr(self, f.name) for f in dataclasses.fields(self)]


STATS_FIELDS = tuple(f.name for f in dataclasses.fields(Stats))
assert len(STATS_FIELDS) == 10  # GT_HL_STATS_FIELDS


class FrameDecoder:
    """gt_frame_decoder: bytes in, whole payloads out, in a buffer of cap
    bytes (a frame longer than that is dropped, not grown into: a node has
    no memory to spare, and the twin must count oversize frames the same)."""

    def __init__(self, cap: int):
        self.cap = cap
        self.buf = bytearray()
        self.overflow = False
        self.payload = b""
        self.frames_ok = 0
        self.frames_bad = 0

    def feed(self, byte: int) -> int:
        """gt_frame_feed: the payload length (> 0, payload in .payload) when
        a good frame ends with this byte, 0 when more are needed, EINVAL
        when a bad frame ended here and was dropped."""
        if byte != 0:
            if len(self.buf) < self.cap:
                self.buf.append(byte)
            else:
                self.overflow = True
            return 0
        data, bad = bytes(self.buf), self.overflow
        self.buf.clear()
        self.overflow = False
        if not data and not bad:
            return 0  # empty frame: idle fill between frames
        try:
            if bad:
                raise gtframe.FrameError("oversize frame")
            self.payload = gtframe.decode(data)
        except gtframe.FrameError:
            self.frames_bad += 1
            return EINVAL
        self.frames_ok += 1
        return len(self.payload)


def _frame(payload: bytes) -> bytes:
    return gtframe.encode(payload)


def ack_frame(seq: int, nonce: int | None = None, held: bool = False) -> bytes:
    """The frame acknowledging fragment seq: 6 bytes, or 8 with the nonce
    when the fragment was a SYN (an old ACK must not pass for it); held:
    HELD, the fragment arrived but its message is not yet taken."""
    h = F_HELD if held else 0
    if nonce is None:
        return _frame(bytes([ACK | h, seq & 0xFF]))
    return _frame(bytes([ACK | F_SYN | h, seq & 0xFF, (nonce >> 8) & 0xFF, nonce & 0xFF]))


def data_payload(flags: int, seq: int, data: bytes, nonce: int | None = None) -> bytes:
    """A DATA frame's payload: flags, seq, [nonce u16 when SYN], data."""
    head = bytes([flags & 0xFF, seq & 0xFF])
    if flags & F_SYN:
        head += struct.pack(">H", nonce & 0xFFFF)
    return head + bytes(data)


class HostLink:
    """gt_hl: one end of a host line (see the module docstring).

    write(bytes) puts bytes on the line; it is called from inside feed,
    take, send and poll, and must not call back into this object (buffer
    the bytes, as a UART would)."""

    def __init__(self, role: int, rx_cap: int, tx_cap: int, rto_ms: int,
                 write: Callable[[bytes], None]):
        # receiving
        self.dec = FrameDecoder(FRAME_MAX)
        self.rx = bytearray(rx_cap)
        self.rx_cap = rx_cap
        self.rx_len = 0
        self.rx_ready = 0  # a whole message waits for take()
        self.rx_dropping = 0  # the message being received is too long
        self.rx_synced = 0  # rx_expect is valid (a SYN was accepted)
        self.rx_expect = 0  # next sequence number
        self.rx_last_flags = 0
        self.rx_nonce = 0  # of the session (responder: the peer's; initiator: ours)
        # sending
        self.tx = bytearray(tx_cap)
        self.tx_cap = tx_cap
        self.tx_len = 0
        self.tx_off = 0
        self.txframe = b""  # the fragment in flight, encoded
        self.tx_busy = 0  # a message is being sent
        self.tx_waiting = 0  # a fragment is in flight, not yet acknowledged
        self.tx_seq = 0  # the in-flight or next fragment's number
        self.tx_syn_next = 1 if role == INITIATOR else 0  # the next fragment opens the session
        self.tx_held = 0  # the receiver said HELD for the fragment in flight
        self.tx_nonce = 0
        self.tx_sent_at = 0  # when the in-flight fragment was last sent
        self.tx_tries = 0  # times it has been sent
        self.rto = rto_ms & _U32
        self.role = role
        self.write = write
        self.st = Stats()

    # ---- session ----

    def connect(self, nonce: int) -> None:
        """Initiator: open a session. The next message sent carries SYN and
        this nonce; frames of any earlier session are ignored from now on."""
        self._new_session(nonce & 0xFFFF)
        self.rx_synced = 0  # until the node's SYN with our nonce

    def _rx_clear(self) -> None:
        self.rx_ready = 0
        self.rx_dropping = 0
        self.rx_len = 0

    def _new_session(self, nonce: int) -> None:
        """Both directions start over in the session of this nonce: nothing
        received, nothing being sent, the next fragment out is 0 and SYN."""
        self._rx_clear()
        self.rx_nonce = nonce
        self.tx_nonce = nonce
        self.tx_busy = 0
        self.tx_waiting = 0
        self.tx_seq = 0
        self.tx_syn_next = 1

    def _restart(self, nonce: int, seq: int) -> None:
        """Start over as the responder of a new session."""
        self._new_session(nonce)
        self.rx_synced = 1
        self.rx_expect = seq

    # ---- output ----

    def _emit(self, frame: bytes) -> None:
        self.st.frames_out = (self.st.frames_out + 1) & _U32
        self.st.bytes_out = (self.st.bytes_out + len(frame)) & _U32
        self.write(frame)

    def _send_ack(self, seq: int, data_flags: int, held: bool = False) -> None:
        self._emit(ack_frame(seq, self.rx_nonce if data_flags & F_SYN else None, held))

    def _send_fragment(self, now: int) -> None:
        left = self.tx_len - self.tx_off
        d = min(left, FRAG_MAX)
        flags = DATA | (F_MORE if d < left else 0) | (F_SYN if self.tx_syn_next else 0)
        data = bytes(self.tx[self.tx_off:self.tx_off + d])
        self.txframe = _frame(data_payload(flags, self.tx_seq, data, self.tx_nonce))
        self.tx_waiting = 1
        self.tx_held = 0
        self.tx_sent_at = now & _U32
        self.tx_tries = 1
        self._emit(self.txframe)

    # ---- input ----

    def _on_ack(self, seq: int, syn: bool, held: bool, nonce: int, now: int) -> None:
        if not self.tx_waiting or seq != self.tx_seq:
            return  # a late repeat of an acknowledgement already seen
        if (not syn or nonce != self.tx_nonce) if self.tx_syn_next else syn:
            return  # of an earlier session
        if held:
            self.tx_held = 1  # arrived, not yet taken: ask again only now and then
            return
        self.tx_off += min(self.tx_len - self.tx_off, FRAG_MAX)
        self.tx_waiting = 0
        self.tx_seq = (self.tx_seq + 1) & 0xFF
        self.tx_syn_next = 0
        if self.tx_off < self.tx_len:
            self._send_fragment(now)
        else:
            self.tx_busy = 0

    def _on_data(self, p: bytes) -> None:
        flags, seq = p[0], p[1]
        n = len(p)
        h = 4 if flags & F_SYN else 2
        if n <= h or n > h + FRAG_MAX:
            self.st.bad_header += 1
            return
        repeat = (self.rx_synced and seq == (self.rx_expect - 1) & 0xFF
                  and flags == self.rx_last_flags)
        if flags & F_SYN:
            nonce = (p[2] << 8) | p[3]
            same = self.rx_synced and nonce == self.rx_nonce
            repeat = repeat and same
            if not repeat:
                if self.role == RESPONDER and not same:
                    self._restart(nonce, seq)
                elif self.role == INITIATOR and not self.rx_synced and nonce == self.rx_nonce:
                    self.rx_synced = 1
                    self.rx_expect = seq
                else:
                    self.st.out_of_seq += 1  # a stale session, or a SYN in mid-session
                    return
        if repeat:
            self.st.duplicates += 1
            # the last fragment of a message not yet taken is acknowledged on take
            self._send_ack(seq, flags, bool(self.rx_ready and not (flags & F_MORE)))
            return
        if not self.rx_synced or seq != self.rx_expect:
            self.st.out_of_seq += 1
            return
        if self.rx_ready:
            return  # the receiver still holds the last message: the peer will retry
        d = n - h
        if self.rx_len + d > self.rx_cap:
            self.rx_dropping = 1
        if not self.rx_dropping:
            self.rx[self.rx_len:self.rx_len + d] = p[h:]
            self.rx_len += d
        self.rx_expect = (self.rx_expect + 1) & 0xFF
        self.rx_last_flags = flags
        if flags & F_MORE:
            self._send_ack(seq, flags)
            return
        self.rx_ready = 1
        if self.rx_dropping:
            self.st.too_long += 1

    def _on_frame(self, p: bytes, now: int) -> None:
        self.st.frames_in += 1
        if len(p) < 2 or (p[0] & ~(KIND_MASK | F_SYN | F_MORE) & 0xFF) != 0:
            self.st.bad_header += 1
            return
        ack, held = p[0] & ~F_HELD & 0xFF, bool(p[0] & F_HELD)
        if ack == ACK and len(p) == 2:
            self._on_ack(p[1], False, held, 0, now)
        elif ack == ACK | F_SYN and len(p) == 4:
            self._on_ack(p[1], True, held, (p[2] << 8) | p[3], now)
        elif (p[0] & KIND_MASK) == DATA:
            self._on_data(p)
        else:
            self.st.bad_header += 1

    # ---- the API of gt_hostlink.h ----

    def feed(self, data: bytes, now: int) -> None:
        """Feed received bytes. Acknowledgements, and the next fragment of a
        message whose fragment was acknowledged, are written from inside."""
        self.st.bytes_in = (self.st.bytes_in + len(data)) & _U32
        for b in data:
            r = self.dec.feed(b)
            if r > 0:
                self._on_frame(self.dec.payload, now)
            elif r < 0:
                self.st.bad_frames += 1

    def peek(self) -> int:
        """A whole message has arrived: its length (message() gives it), 0
        if none, ESHORT if it was too long and was dropped."""
        if not self.rx_ready:
            return 0
        return ESHORT if self.rx_dropping else self.rx_len

    def message(self) -> bytes:
        """The message peek() announced (b"" if none or dropped)."""
        return bytes(self.rx[:self.rx_len]) if self.peek() > 0 else b""

    def take(self) -> None:
        """Done with the message: acknowledges it, so the peer may send the next."""
        if not self.rx_ready:
            return
        self._rx_clear()
        self._send_ack((self.rx_expect - 1) & 0xFF, self.rx_last_flags)

    def can_send(self) -> bool:
        return not self.tx_busy

    def send(self, msg: bytes, now: int) -> int:
        """OK, EFULL while the previous message is still going, EINVAL if
        msg is empty or longer than tx_cap."""
        if self.tx_busy:
            return EFULL
        if len(msg) == 0 or len(msg) > self.tx_cap:
            return EINVAL
        self.tx[:len(msg)] = msg
        self.tx_len = len(msg)
        self.tx_off = 0
        self.tx_busy = 1
        self._send_fragment(now)
        return OK

    def poll(self, now: int) -> None:
        """Retransmit the in-flight fragment if its timeout has passed."""
        now &= _U32
        if not self.tx_waiting or (now - self.tx_sent_at) & _U32 < self._repeat_after():
            return
        self.tx_sent_at = now
        self.tx_tries += 1
        self.st.retransmits += 1
        self._emit(self.txframe)

    def timeout(self, now: int) -> int:
        """ms until poll has something to do (0: now), -1 if nothing is in flight."""
        if not self.tx_waiting:
            return -1
        elapsed = (now - self.tx_sent_at) & _U32
        wait = self._repeat_after()
        return 0 if elapsed >= wait else wait - elapsed

    def _repeat_after(self) -> int:
        """How long the fragment in flight waits before it goes again."""
        return self.rto * HELD_FACTOR if self.tx_held else self.rto


class HostEnd:
    """sim/gt_hostend.c: the host's end of one line. An initiator HostLink
    with a queue of messages to send (each starts when the one before is
    fully acknowledged) and a queue of messages that arrived (taken from
    the link at once, so the node is never held up by the host)."""

    RX_CAP = gtframe.PAYLOAD_MAX  # the host takes any message a node can send
    TX_CAP = gtframe.PAYLOAD_MAX

    def __init__(self, rto_ms: int, write: Callable[[bytes], None], nonce: int):
        self.hl = HostLink(INITIATOR, self.RX_CAP, self.TX_CAP, rto_ms, write)
        self.hl.connect(nonce)
        self.out: list[bytes] = []
        self.inbox: list[bytes] = []
        self.dropped = 0  # messages too long for RX_CAP (peek said ESHORT)
        self.first_sent = 0
        self._was_waiting = 0
        self._last_seq = 0

    def _track(self, now: int) -> None:
        hl = self.hl
        if hl.tx_waiting and (not self._was_waiting or hl.tx_seq != self._last_seq):
            self.first_sent = now & _U32
        self._was_waiting = hl.tx_waiting
        self._last_seq = hl.tx_seq

    def _start_next(self, now: int) -> None:
        while self.out and self.hl.can_send():
            self.hl.send(self.out.pop(0), now)

    def send(self, msg: bytes, now: int) -> int:
        if len(msg) == 0 or len(msg) > self.TX_CAP:
            return EINVAL
        self.out.append(bytes(msg))
        self._start_next(now)
        self._track(now)
        return OK

    def recv(self) -> bytes | None:
        return self.inbox.pop(0) if self.inbox else None

    def feed(self, data: bytes, now: int) -> None:
        for b in data:
            self.hl.feed(bytes([b]), now)
            n = self.hl.peek()
            if n > 0:
                self.inbox.append(self.hl.message())
            elif n < 0:
                self.dropped += 1
            if n != 0:
                self.hl.take()
            self._track(now)
        self._start_next(now)
        self._track(now)

    def poll(self, now: int) -> None:
        self.hl.poll(now)
        self._start_next(now)
        self._track(now)

    def timeout(self, now: int) -> int:
        return self.hl.timeout(now)

    def idle(self) -> bool:
        """Nothing queued and nothing in flight."""
        return not self.out and self.hl.can_send()

    def waiting_ms(self, now: int) -> int:
        """How long the fragment in flight has waited for its acknowledgement
        since first sent (0 if none): the host gives up on a silent node."""
        return (now - self.first_sent) & _U32 if self.hl.tx_waiting else 0

    @property
    def stats(self) -> Stats:
        return self.hl.st


# ---------------------------------------------------------------------------
# Run-length coding of 8-bit RGB pixels (protocol/gt_rle.c)
# ---------------------------------------------------------------------------


class HostMsgError(ValueError):
    """Bytes a host-message or RLE codec refuses; .code is 'EINVAL' or 'ESHORT'."""

    def __init__(self, code: str, message: str):
        super().__init__(f"{code}: {message}")
        self.code = code


def _einval(message: str) -> HostMsgError:
    return HostMsgError("EINVAL", message)


def _eshort(message: str) -> HostMsgError:
    return HostMsgError("ESHORT", message)


def rle_max_bytes(count: int) -> int:
    """GT_RLE_MAX_BYTES: what rle_encode may need for count pixels."""
    return 3 * count + (count + 127) // 128


RLE_RUN_MAX = 129  # c >= 128: one pixel repeated c - 126 times (2..129)
RLE_LIT_MAX = 128  # c < 128: c + 1 literal pixels


def rle_encode(rgb: bytes, cap: int | None = None) -> bytes:
    """gt_rle_encode of len(rgb) // 3 pixels. Runs of two or more equal
    pixels become repeats; literals stop before the next pair. cap, as the
    C's output room: ESHORT when the next run or literal would not fit."""
    if len(rgb) % 3:
        raise _einval(f"{len(rgb)} bytes are not whole RGB pixels")
    count = len(rgb) // 3
    px = [bytes(rgb[3 * i:3 * i + 3]) for i in range(count)]
    out = bytearray()
    room = cap if cap is not None else rle_max_bytes(count)
    i = 0
    while i < count:
        run = 1
        while i + run < count and run < RLE_RUN_MAX and px[i] == px[i + run]:
            run += 1
        if run >= 2:
            if len(out) + 4 > room:
                raise _eshort(f"no room for a run at pixel {i}")
            out.append(run + 126)
            out += px[i]
            i += run
            continue
        lit = 1
        while (i + lit < count and lit < RLE_LIT_MAX
               and not (i + lit + 1 < count and px[i + lit] == px[i + lit + 1])):
            lit += 1
        if len(out) + 1 + 3 * lit > room:
            raise _eshort(f"no room for {lit} literals at pixel {i}")
        out.append(lit - 1)
        for k in range(lit):
            out += px[i + k]
        i += lit
    return bytes(out)


def rle_decode(data: bytes, count: int) -> bytes:
    """gt_rle_decode: exactly count pixels (3 * count bytes) or EINVAL if
    the bytes hold more or fewer pixels or end inside a run or literal."""
    out = bytearray()
    o = 0
    done = 0
    n = len(data)
    while o < n:
        c = data[o]
        o += 1
        if c < 128:
            lit = c + 1
            if done + lit > count or o + 3 * lit > n:
                raise _einval(f"literal of {lit} at byte {o - 1}: too many pixels or truncated")
            out += data[o:o + 3 * lit]
            o += 3 * lit
            done += lit
        else:
            run = c - 126
            if done + run > count or o + 3 > n:
                raise _einval(f"run of {run} at byte {o - 1}: too many pixels or truncated")
            out += data[o:o + 3] * run
            o += 3
            done += run
    if done != count:
        raise _einval(f"{done} pixels, expected {count}")
    return bytes(out)


# ---------------------------------------------------------------------------
# Host messages (protocol/gt_hostmsg.h and gt_hostmsg.c: the same checks in
# the same order, so both refuse the same bytes with the same code)
# ---------------------------------------------------------------------------

# host -> node
H_CONFIG = 0x01
H_MATERIAL = 0x02
H_LIGHT = 0x03
H_CAMERA = 0x04
H_SURFACE = 0x05
H_SETUP_END = 0x06
H_START = 0x07
H_STATUS_REQ = 0x08
H_COUNTERS_REQ = 0x09
H_PIXELS_REQ = 0x0A
H_IDENTIFY_REQ = 0x0B
H_RESET = 0x0C
H_LINK_REQ = 0x0D
# node -> host
H_STATUS = 0x81
H_COUNTERS = 0x82
H_PIXELS = 0x83
H_PIXELS_END = 0x84
H_ERROR = 0x85
H_IDENTIFY = 0x86
H_LINK = 0x87

# messages that are their type byte alone
REQUESTS = (H_SETUP_END, H_START, H_STATUS_REQ, H_COUNTERS_REQ, H_PIXELS_REQ,
            H_IDENTIFY_REQ, H_RESET, H_LINK_REQ)
# messages that are their type byte and one scene set-up record (gtwire)
RECORDS = (H_MATERIAL, H_LIGHT, H_CAMERA, H_SURFACE)

PROTOCOL_VERSION = 1
CPU_HOST, CPU_M68000 = 0, 1

REQUEST_BYTES = 1
CONFIG_MSG_BYTES = 28
STATUS_MSG_BYTES = 43
IDENTIFY_MSG_BYTES = 29
ERROR_MSG_BYTES = 6
LINK_FIELDS = 11  # the 10 Stats fields, then host messages rejected with ERROR
CTR_COUNT = 25
PIXELS_PER_MSG = 64
PIXELS_HEADER = 7
MAILBOX_MAX = 65536  # mailbox bytes travel as u16, 65536 as 0
LINK_HOST = 6  # STATUS error_link of a bad record from the host (0..5: the links)
LINK_MASK_ALL = 0x3F
# IDENTIFY flags (gt_hostmsg.h, 16 bits): bit 0 configured; bits 1-7 the optional
# features the node's image was built without (none on a full image)
IDENTIFY_FLAG_CONFIGURED = 1
IDENTIFY_FLAG_NO_OCTREE = 2
IDENTIFY_FLAG_NO_CONES = 4
IDENTIFY_FLAG_NO_SMOOTH = 8
IDENTIFY_FLAG_NO_SAMPLES = 16  # built without GT_OPT_SAMPLES (docs/sampling.md)
IDENTIFY_FLAG_NO_DOF = 32  # built without GT_OPT_DOF: refuses a camera with a lens
IDENTIFY_FLAG_NO_FOG = 64  # built without GT_OPT_FOG: refuses a fog record
# built without GT_OPT_DISTRIBUTED: refuses area lights and lobe materials
IDENTIFY_FLAG_NO_DISTRIBUTED = 128
IDENTIFY_FLAG_NO_MOTION = 256  # built without GT_OPT_MOTION: refuses a MOTION record
IDENTIFY_FLAGS_LACKS = (IDENTIFY_FLAG_NO_OCTREE | IDENTIFY_FLAG_NO_CONES | IDENTIFY_FLAG_NO_SMOOTH
                        | IDENTIFY_FLAG_NO_SAMPLES | IDENTIFY_FLAG_NO_DOF | IDENTIFY_FLAG_NO_FOG
                        | IDENTIFY_FLAG_NO_DISTRIBUTED | IDENTIFY_FLAG_NO_MOTION)
IDENTIFY_FLAGS_ALL = IDENTIFY_FLAG_CONFIGURED | IDENTIFY_FLAGS_LACKS

STATUS_FLAG_OVERFLOW = 1
STATUS_FLAG_CONFIGURED = 2
STATUS_FLAG_STARTED = 4
STATUS_FLAG_BADLINK = 8
STATUS_FLAG_INTERNAL = 16
STATUS_FLAGS_ALL = 31

COUNTER_NAMES = (
    "ray_passes", "return_passes", "intersection_tests",
    "primary", "shadow", "reflected", "refracted", "returns",
    "end_hit", "end_escaped", "end_lost", "end_blocked", "end_reached",
    "eye_missed", "absorbed", "max_chain", "setup_passes", "setup_bytes", "blocked_tries",
    "eye_hit", "oct_cells", "oct_bytes", "oct_fallback", "area_shadow", "lobe_rays",
)
assert len(COUNTER_NAMES) == CTR_COUNT


def message_type(m: bytes) -> int:
    """gt_hm_type: byte 0, whatever it holds; ESHORT for an empty message."""
    if len(m) == 0:
        raise _eshort("empty message")
    return m[0]


def _check_type(m: bytes, want: int, length: int | None = None) -> None:
    if len(m) == 0:
        raise _eshort("empty message")
    if m[0] != want:
        raise _einval(f"type 0x{m[0]:02x}, expected 0x{want:02x}")
    if length is not None:
        if len(m) < length:
            raise _eshort(f"{len(m)} bytes, expected {length}")
        if len(m) > length:
            raise _einval(f"{len(m)} bytes, expected {length}")


def _pack(fmt: struct.Struct, *values) -> bytes:
    try:
        return fmt.pack(*values)
    except struct.error as e:
        raise _einval(str(e)) from None


def encode_request(mtype: int) -> bytes:
    """A message that is its type byte alone (STATUS_REQ, START, RESET...)."""
    if mtype not in REQUESTS:
        raise _einval(f"0x{mtype:02x} is not a one-byte request")
    return bytes([mtype])


def decode_request(m: bytes) -> int:
    if len(m) == 0:
        raise _eshort("empty message")
    if m[0] not in REQUESTS:
        raise _einval(f"0x{m[0]:02x} is not a one-byte request")
    if len(m) != REQUEST_BYTES:
        raise _einval(f"request 0x{m[0]:02x} of {len(m)} bytes")
    return m[0]


@dataclass(frozen=True)
class Config:
    """CONFIG (28 bytes with the type)."""

    id: int
    cell: tuple[int, int, int]  # each < dims
    dims: tuple[int, int, int]  # each 1..255
    width: int  # 1..4096, and at least dims x
    height: int  # 1..4096, and at least dims y
    max_depth: int  # 1..15
    nlights: int  # 0..16
    nmaterials: int  # 1..256
    ambient: int  # Q1.15
    background: tuple[int, int, int]  # Q1.15
    mailbox: int  # bytes, 1..65536; 65536 travels as 0
    flags: int = 0  # bit 0 CONFIG_FLAG_NO_ACCEL: no octree, test every surface


CONFIG_FLAG_NO_ACCEL = 1
_CONFIG = struct.Struct(">BH3B3BHHBBHH3HHB")
assert _CONFIG.size == CONFIG_MSG_BYTES


def _config_ok(c: Config) -> bool:
    return (all(1 <= d and 0 <= x < d for x, d in zip(c.cell, c.dims))
            and 1 <= c.width <= 4096 and 1 <= c.height <= 4096
            and 1 <= c.max_depth <= 15 and 0 <= c.nlights <= 16
            and 1 <= c.nmaterials <= 256
            and c.dims[0] <= c.width and c.dims[1] <= c.height
            and 1 <= c.mailbox <= MAILBOX_MAX and not c.flags & ~CONFIG_FLAG_NO_ACCEL)


def encode_config(c: Config) -> bytes:
    if not _config_ok(c):
        raise _einval(f"CONFIG field out of range: {c}")
    return _pack(_CONFIG, H_CONFIG, c.id, *c.cell, *c.dims, c.width, c.height, c.max_depth,
                 c.nlights, c.nmaterials, c.ambient, *c.background, c.mailbox & 0xFFFF, c.flags)


def decode_config(m: bytes) -> Config:
    _check_type(m, H_CONFIG, CONFIG_MSG_BYTES)
    v = _CONFIG.unpack(m)
    c = Config(v[1], v[2:5], v[5:8], v[8], v[9], v[10], v[11], v[12], v[13], v[14:17],
               v[17] or MAILBOX_MAX, v[18])
    if not _config_ok(c):
        raise _einval(f"CONFIG field out of range: {c}")
    return c


# ---- MATERIAL, LIGHT, CAMERA, SURFACE: the type byte and one set-up record ----


def encode_record(mtype: int, rec: bytes) -> bytes:
    """A record message around record bytes as they are (gt_hm_record_encode)."""
    if mtype not in RECORDS or len(rec) == 0:
        raise _einval(f"0x{mtype:02x} with {len(rec)} record bytes is not a record message")
    return bytes([mtype]) + bytes(rec)


def decode_record(m: bytes) -> tuple[int, bytes]:
    """(type, record bytes) of a record message; the bytes are gtwire's to judge."""
    if len(m) == 0:
        raise _eshort("empty message")
    if m[0] not in RECORDS:
        raise _einval(f"0x{m[0]:02x} is not a record message")
    return m[0], bytes(m[1:])


def _record_of(m: bytes, mtype: int) -> bytes:
    t, rec = decode_record(m)
    if t != mtype:
        raise _einval(f"type 0x{t:02x}, expected 0x{mtype:02x}")
    return rec


def encode_material(rec: gtwire.MaterialRec) -> bytes:
    return bytes([H_MATERIAL]) + gtwire.material_encode(rec)


def decode_material(m: bytes) -> gtwire.MaterialRec:
    return gtwire.material_decode(_record_of(m, H_MATERIAL))


def encode_light(rec: gtwire.LightRec) -> bytes:
    return bytes([H_LIGHT]) + gtwire.light_encode(rec)


def decode_light(m: bytes) -> gtwire.LightRec:
    return gtwire.light_decode(_record_of(m, H_LIGHT))


def encode_camera(rec) -> bytes:
    """CAMERA around a camera record, or the fog the camera looks through
    (a FogRec, sent after the camera: docs/sampling.md, "Fog")."""
    if isinstance(rec, gtwire.FogRec):
        return bytes([H_CAMERA]) + gtwire.fog_encode(rec)
    return bytes([H_CAMERA]) + gtwire.camera_encode(rec)


def decode_camera(m: bytes):
    rec = _record_of(m, H_CAMERA)
    if rec and rec[0] & 0x3F == gtwire.SETUP_FOG:
        return gtwire.fog_decode(rec)
    return gtwire.camera_decode(rec)


_SURFACE_CODECS = {
    gtwire.SphereRec: gtwire.sphere_encode,
    gtwire.PolygonRec: gtwire.polygon_encode,
    gtwire.ConeRec: gtwire.cone_encode,
    gtwire.PatchRec: gtwire.patch_encode,
}


def encode_surface(rec) -> bytes:
    """SURFACE around a sphere, polygon, cone or patch record."""
    if type(rec) not in _SURFACE_CODECS:
        raise _einval(f"{type(rec).__name__} is not a surface record")
    return bytes([H_SURFACE]) + _SURFACE_CODECS[type(rec)](rec)


def decode_surface(m: bytes, maxverts: int = gtwire.POLY_MAX_VERTS):
    rec = _record_of(m, H_SURFACE)
    if len(rec) == 0:
        raise _eshort("SURFACE without a record")
    kind = rec[0] & 0x3F
    if kind == gtwire.SETUP_SPHERE:
        return gtwire.sphere_decode(rec)
    if kind == gtwire.SETUP_POLYGON:
        return gtwire.polygon_decode(rec, maxverts)
    if kind == gtwire.SETUP_CONE:
        return gtwire.cone_decode(rec)
    if kind == gtwire.SETUP_PATCH:
        return gtwire.patch_decode(rec)
    raise _einval(f"record kind {kind} is not a surface")


@dataclass(frozen=True)
class Identify:
    """IDENTIFY (28 bytes with the type): the answer to IDENTIFY_REQ and RESET."""

    protocol: int
    fw_major: int
    fw_minor: int
    cpu: int  # CPU_HOST or CPU_M68000 (others are passed on)
    node_ram: int
    arena: int
    mailbox: int
    link_mask: int  # bit l: link l (-x,+x,-y,+y,-z,+z) is wired; bits 6, 7 zero
    flags: int  # IDENTIFY_FLAG_*: configured, and the features the image lacks
    id: int  # id, cell and dims are zeros until configured
    cell: tuple[int, int, int]
    dims: tuple[int, int, int]
    max_depth: int  # the ray depth the board's link mailboxes are divided for

    @property
    def configured(self) -> bool:
        return bool(self.flags & IDENTIFY_FLAG_CONFIGURED)


_IDENTIFY = struct.Struct(">B2sBBBBIIHBHH3B3BB")
assert _IDENTIFY.size == IDENTIFY_MSG_BYTES


def _identify_ok(i: Identify) -> bool:
    return not i.link_mask & ~LINK_MASK_ALL and not i.flags & ~IDENTIFY_FLAGS_ALL


def encode_identify(i: Identify) -> bytes:
    if not _identify_ok(i):
        raise _einval(f"IDENTIFY link mask or flags: {i}")
    return _pack(_IDENTIFY, H_IDENTIFY, b"GT", i.protocol, i.fw_major, i.fw_minor, i.cpu,
                 i.node_ram, i.arena, i.mailbox, i.link_mask, i.flags, i.id, *i.cell, *i.dims,
                 i.max_depth)


def decode_identify(m: bytes) -> Identify:
    _check_type(m, H_IDENTIFY, IDENTIFY_MSG_BYTES)
    v = _IDENTIFY.unpack(m)
    if v[1] != b"GT":
        raise _einval(f"magic {v[1]!r}, not a gridtrace node")
    i = Identify(v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12:15],
                 v[15:18], v[18])
    if not _identify_ok(i):
        raise _einval(f"IDENTIFY link mask or flags: {i}")
    return i


@dataclass(frozen=True)
class Status:
    """STATUS (43 bytes with the type)."""

    emitted: int
    consumed: int
    pending: int  # primary rays still to start
    generated: int
    arena_peak: int
    arena_needed: int
    arena_cap: int
    flags: int  # STATUS_FLAG_*; other bits zero
    surfaces: int
    last_error: int  # a GT_E* code (signed), 0 if none: never positive
    error_link: int  # 0..5: the link the bad bytes came from; LINK_HOST: the host
    selfq_peak: int

    @property
    def started(self) -> bool:
        return bool(self.flags & STATUS_FLAG_STARTED)


_STATUS = struct.Struct(">BIIIIIIIBIiBI")
assert _STATUS.size == STATUS_MSG_BYTES


def _status_ok(s: Status) -> bool:
    return not s.flags & ~STATUS_FLAGS_ALL and s.last_error <= 0 and s.error_link <= LINK_HOST


def encode_status(s: Status) -> bytes:
    if not _status_ok(s):
        raise _einval(f"STATUS flags, last error or error link: {s}")
    return _pack(_STATUS, H_STATUS, *dataclasses.astuple(s))


def decode_status(m: bytes) -> Status:
    _check_type(m, H_STATUS, STATUS_MSG_BYTES)
    s = Status(*_STATUS.unpack(m)[1:])
    if not _status_ok(s):
        raise _einval(f"STATUS flags, last error or error link: {s}")
    return s


def _encode_u32s(mtype: int, values: list[int], count: int) -> bytes:
    if len(values) != count:
        raise _einval(f"{len(values)} values, expected {count}")
    return _pack(struct.Struct(f">BB{count}I"), mtype, count, *values)


def _decode_u32s(m: bytes, mtype: int, count: int) -> list[int]:
    """count u8 then count u32: the length the count byte gives (shorter:
    ESHORT, longer: EINVAL), then only the expected count is accepted (a node
    that reports other fields speaks another protocol)."""
    _check_type(m, mtype)
    if len(m) < 2:
        raise _eshort("no count")
    _check_type(m, mtype, 2 + 4 * m[1])
    if m[1] != count:
        raise _einval(f"{m[1]} values, expected {count}")
    return list(struct.unpack(f">{m[1]}I", m[2:]))


def encode_counters(values: list[int]) -> bytes:
    """COUNTERS: count u8 (CTR_COUNT), then that many u32 in GT_CTR_* order."""
    return _encode_u32s(H_COUNTERS, list(values), CTR_COUNT)


def decode_counters(m: bytes) -> dict[str, int]:
    """COUNTERS as {name: value}, in COUNTER_NAMES order."""
    return dict(zip(COUNTER_NAMES, _decode_u32s(m, H_COUNTERS, CTR_COUNT)))


@dataclass(frozen=True)
class LinkCounters:
    """LINK: the node's end of its host line (Stats) and host_rejects."""

    stats: Stats
    host_rejects: int  # host messages the node answered with ERROR


def encode_link(stats: Stats, host_rejects: int) -> bytes:
    return _encode_u32s(H_LINK, stats.as_list() + [host_rejects], LINK_FIELDS)


def decode_link(m: bytes) -> LinkCounters:
    """LINK: count u8 (LINK_FIELDS) then that many u32."""
    v = _decode_u32s(m, H_LINK, LINK_FIELDS)
    return LinkCounters(Stats(*v[:10]), v[10])


@dataclass(frozen=True)
class ErrorMsg:
    """ERROR: the type of the message the node rejected and its GT_E* code,
    which is negative (type 0 when the message was too long to read)."""

    rejected: int
    code: int


_ERROR = struct.Struct(">BBi")


def encode_error(e: ErrorMsg) -> bytes:
    if e.code >= 0:
        raise _einval(f"ERROR code {e.code}: not a GT_E* code")
    return _pack(_ERROR, H_ERROR, e.rejected, e.code)


def decode_error(m: bytes) -> ErrorMsg:
    _check_type(m, H_ERROR, ERROR_MSG_BYTES)
    _, t, code = _ERROR.unpack(m)
    if code >= 0:
        raise _einval(f"ERROR code {code}: not a GT_E* code")
    return ErrorMsg(t, code)


@dataclass(frozen=True)
class Pixels:
    """PIXELS: count pixels of row y from column x0 rightwards, 8-bit RGB."""

    y: int
    x0: int
    rgb: bytes  # 3 * count bytes

    @property
    def count(self) -> int:
        return len(self.rgb) // 3


def encode_pixels(p: Pixels) -> bytes:
    count = len(p.rgb) // 3
    if len(p.rgb) % 3 or not 1 <= count <= PIXELS_PER_MSG:
        raise _einval(f"{len(p.rgb)} bytes: 1..{PIXELS_PER_MSG} RGB pixels per message")
    return _pack(struct.Struct(">BHHH"), H_PIXELS, p.y, p.x0, count) + rle_encode(p.rgb)


def decode_pixels(m: bytes) -> Pixels:
    """As the host reads them: count 1..64 and RLE data for exactly count
    pixels (the image bounds are the caller's to check)."""
    _check_type(m, H_PIXELS)
    if len(m) < PIXELS_HEADER:
        raise _eshort(f"{len(m)} bytes, header is {PIXELS_HEADER}")
    _, y, x0, count = struct.unpack(">BHHH", m[:PIXELS_HEADER])
    if not 1 <= count <= PIXELS_PER_MSG:
        raise _einval(f"count {count}")
    return Pixels(y, x0, rle_decode(m[PIXELS_HEADER:], count))


def encode_pixels_end() -> bytes:
    return bytes([H_PIXELS_END])


def decode_pixels_end(m: bytes) -> None:
    _check_type(m, H_PIXELS_END, REQUEST_BYTES)


_DECODERS = {
    H_CONFIG: decode_config,
    H_MATERIAL: decode_material,
    H_LIGHT: decode_light,
    H_CAMERA: decode_camera,
    H_SURFACE: decode_surface,
    H_STATUS: decode_status,
    H_COUNTERS: decode_counters,
    H_PIXELS: decode_pixels,
    H_PIXELS_END: decode_pixels_end,
    H_ERROR: decode_error,
    H_IDENTIFY: decode_identify,
    H_LINK: decode_link,
}


def decode_message(m: bytes):
    """Decode any host message: returns (type, decoded) where decoded is the
    type for one-byte requests and the wire record (gtwire) for
    MATERIAL/LIGHT/CAMERA/SURFACE. Raises HostMsgError, or gtwire's
    GtWireError for a bad record; both carry .code."""
    t = message_type(m)
    if t in REQUESTS:
        return t, decode_request(m)
    if t in _DECODERS:
        return t, _DECODERS[t](m)
    raise _einval(f"unknown message type 0x{t:02x}")
