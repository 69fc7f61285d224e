"""The Python framing twin against the documented vectors and itself."""
import random

import pytest

import gtframe

# the vectors of docs/protocol.md ("Byte-stream framing"), also in
# tests/unit/test_frame.c
VECTORS = [
    ("11220033", 0x0745, "0311220433074500"),
    ("0604", 0xF72D, "050604f72d00"),
    ("01020000000a", 0xAE79, "0301020101040aae7900"),
    ("00", 0xE1F0, "0103e1f000"),
]


def test_crc_check_value():
    assert gtframe.crc16(b"123456789") == 0x29B1


@pytest.mark.parametrize("payload,crc,frame", VECTORS)
def test_vectors(payload, crc, frame):
    p = bytes.fromhex(payload)
    assert gtframe.crc16(p) == crc
    assert gtframe.encode(p).hex() == frame
    assert gtframe.decode(bytes.fromhex(frame)) == p


def test_round_trip_and_no_zero_inside():
    rng = random.Random(7)
    for _ in range(2000):
        n = rng.randint(1, 600)
        p = bytes(rng.choice([0, rng.randrange(256)]) for _ in range(n))
        f = gtframe.encode(p)
        assert f[-1] == 0 and 0 not in f[:-1]
        assert gtframe.decode(f) == p


def test_corruption_rejected_and_resync():
    rng = random.Random(11)
    d = gtframe.Decoder()
    wrong = 0
    for _ in range(3000):
        p = bytes(rng.randrange(256) for _ in range(rng.randint(1, 60)))
        f = bytearray(gtframe.encode(p))
        f[rng.randrange(len(f) - 1)] ^= 1 << rng.randrange(8)
        got = d.feed(bytes(f)) + d.feed(b"\0")
        wrong += any(g != p for g in got) or len(got) > 1
    assert wrong <= 1  # CRC-16 passes about 1 in 65536 random corruptions
    good = gtframe.encode(b"hello")
    assert d.feed(b"\x01\x02\x03" + b"\0" + good) == [b"hello"]


def test_limits():
    with pytest.raises(gtframe.FrameError):
        gtframe.encode(b"")
    with pytest.raises(gtframe.FrameError):
        gtframe.encode(bytes(gtframe.PAYLOAD_MAX + 1))
    assert gtframe.decode(gtframe.encode(bytes(gtframe.PAYLOAD_MAX))) == bytes(gtframe.PAYLOAD_MAX)
