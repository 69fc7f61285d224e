"""Byte-stream framing, the Python twin of protocol/gt_frame.c.

A frame is COBS(payload || crc16_be(payload)) followed by one 0x00; the CRC
is CRC-16/CCITT-FALSE. docs/protocol.md ("Byte-stream framing") has the
layout and the vectors that tests/unit/test_frame.c and test_gtframe.py
both reproduce.
"""

PAYLOAD_MAX = 2048

# Frames between a node process and its backplane: payload byte 0 is the
# channel (0..5 a link, 6 the host line), byte 1 the kind (gt_frame.h).
CHAN_HOST = 6
FK_PACKET, FK_RELEASE = 1, 2
# Bytes of the node's host line (channel 6 only): the host line is a byte
# stream of its own, carrying the link layer of gthostlink.py. (Kinds 3
# HOST and 4 HOST_TAKEN, whole messages with one outstanding, are retired.)
FK_HOST_BYTES = 3
# Host-line bytes per frame after the two-byte header (GT_HOST_CHUNK_MAX).
HOST_CHUNK_MAX = 256


class FrameError(ValueError):
    """A frame that fails its CRC, its COBS structure or its length."""


def crc16(data: bytes) -> int:
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


def encode(payload: bytes) -> bytes:
    if not 1 <= len(payload) <= PAYLOAD_MAX:
        raise FrameError("payload of %d bytes: must be 1..%d" % (len(payload), PAYLOAD_MAX))
    crc = crc16(payload)
    data = bytes(payload) + bytes([crc >> 8, crc & 0xFF])
    out = bytearray([0])
    code_at, code = 0, 1
    for b in data:
        if b == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
        else:
            out.append(b)
            code += 1
            if code == 0xFF:
                out[code_at] = code
                code_at, code = len(out), 1
                out.append(0)
    out[code_at] = code
    out.append(0)
    return bytes(out)


def _cobs_decode(b: bytes) -> bytes:
    out = bytearray()
    i = 0
    while i < len(b):
        code = b[i]
        i += 1
        if code == 0 or i + code - 1 > len(b):
            raise FrameError("bad COBS block")
        out += b[i:i + code - 1]
        i += code - 1
        if code != 0xFF and i < len(b):
            out.append(0)
    return bytes(out)


def decode(frame: bytes) -> bytes:
    """Decode one whole frame (with or without its final 0x00)."""
    if frame.endswith(b"\0"):
        frame = frame[:-1]
    if b"\0" in frame:
        raise FrameError("0x00 inside a frame")
    data = _cobs_decode(frame)
    if len(data) < 3 or len(data) - 2 > PAYLOAD_MAX:
        raise FrameError("frame length %d" % len(data))
    payload, crc = data[:-2], (data[-2] << 8) | data[-1]
    if crc16(payload) != crc:
        raise FrameError("CRC mismatch")
    return payload


class Decoder:
    """Feed bytes as they come; get whole payloads back, bad frames counted."""

    def __init__(self):
        self.buf = bytearray()
        self.bad = 0

    def feed(self, data: bytes):
        out = []
        for b in data:
            if b != 0:
                self.buf.append(b)
                continue
            if not self.buf:
                continue
            try:
                out.append(decode(bytes(self.buf)))
            except FrameError:
                self.bad += 1
            self.buf.clear()
        return out
