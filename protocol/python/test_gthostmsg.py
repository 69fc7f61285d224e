"""Tests for the host-message codec of gthostlink, the Python twin of
protocol/gt_hostmsg.c.

Checks every vector of protocol/vectors/hostmsg.hex (format: the file's
head and docs/protocol.md, "Host messages"; tests/unit/test_hostmsg.c
checks the same file against the C) in both directions, that no other
message's decoder takes a valid message's bytes, and that the listing of
hostmsg.hex in docs/protocol.md is a verbatim copy of it.

    python3 -m pytest -q protocol/python
    python3 protocol/python/test_gthostmsg.py --write-doc   # refresh the listing
"""

from __future__ import annotations

import dataclasses
import random
from pathlib import Path

import pytest

import gthostlink as hl
import gtwire
import gtvectors
from gtvectors import read_vectors, split_line, split_values

HERE = Path(__file__).resolve().parent
VEC_FILE = HERE.parent / "vectors" / "hostmsg.hex"
DOC = HERE.parent.parent / "docs" / "protocol.md"

RECORDS = ("type", "request", "pixels_end", "config", "material", "light", "camera", "surface",
           "status", "counters", "link", "pixels", "error", "identify")
HEX_KEYS = ("hex", "rec", "rgb")
ERRORS = (hl.HostMsgError, gtwire.GtWireError)

# the fields each record's vectors give (all of them, and no others)
FIELDS = {
    "type": ("type",),
    "request": ("type",),
    "pixels_end": (),
    "config": tuple(f.name for f in dataclasses.fields(hl.Config)),
    "status": tuple(f.name for f in dataclasses.fields(hl.Status)),
    "identify": tuple(f.name for f in dataclasses.fields(hl.Identify)),
    "error": ("rejected", "code"),
    "counters": ("values",),
    "link": ("values",),
    "pixels": ("y", "x0", "count"),
}
RECORD_TYPES = {"material": hl.H_MATERIAL, "light": hl.H_LIGHT, "camera": hl.H_CAMERA,
                "surface": hl.H_SURFACE}
TRIPLES = {"cell", "dims", "background"}


@dataclasses.dataclass
class Vector:
    line: int
    rec: str
    name: str
    ints: dict[str, list[int]]
    blobs: dict[str, bytes]
    err: str | None

    @property
    def id(self) -> str:
        return f"{self.rec}:{self.name}"

    @property
    def maxverts(self) -> int:
        return self.ints.get("maxverts", [gtwire.POLY_MAX_VERTS])[0]

    def fields(self) -> dict[str, list[int]]:
        return {k: v for k, v in self.ints.items() if k != "maxverts"}


def parse_line(lineno: int, line: str) -> Vector | None:
    where = f"hostmsg.hex:{lineno}"
    split = split_line(where, line, RECORDS)
    if split is None:
        return None
    rec, name, values = split
    ints, blobs, err = split_values(where, values, HEX_KEYS)
    return Vector(lineno, rec, name, ints, blobs, err)


def parse_file() -> list[Vector]:
    return read_vectors(VEC_FILE, parse_line)


ALL = parse_file()
VALID = [v for v in ALL if v.err is None]
INVALID = [v for v in ALL if v.err is not None]


# ---- the codec of each record, as (decode, encode) on Python values ----


def _decode_link(m: bytes) -> list[int]:
    lk = hl.decode_link(m)
    return lk.stats.as_list() + [lk.host_rejects]


def _encode_link(values: list[int]) -> bytes:
    if len(values) != hl.LINK_FIELDS:
        raise hl.HostMsgError("EINVAL", f"{len(values)} values")
    return hl.encode_link(hl.Stats(*values[:10]), values[10])


CODECS = {
    "request": (hl.decode_request, hl.encode_request),
    "pixels_end": (hl.decode_pixels_end, lambda _: hl.encode_pixels_end()),
    "config": (hl.decode_config, hl.encode_config),
    "material": (hl.decode_material, hl.encode_material),
    "light": (hl.decode_light, hl.encode_light),
    "camera": (hl.decode_camera, hl.encode_camera),
    "surface": (hl.decode_surface, hl.encode_surface),
    "status": (hl.decode_status, hl.encode_status),
    "counters": (lambda m: list(hl.decode_counters(m).values()), hl.encode_counters),
    "link": (_decode_link, _encode_link),
    "pixels": (hl.decode_pixels, hl.encode_pixels),
    "error": (hl.decode_error, hl.encode_error),
    "identify": (hl.decode_identify, hl.encode_identify),
}


def decode(rec: str, m: bytes, maxverts: int = gtwire.POLY_MAX_VERTS):
    if rec == "surface":
        return hl.decode_surface(m, maxverts)
    return CODECS[rec][0](m)


def expected(v: Vector):
    """The Python value the vector's fields (or rec=) describe."""
    f = v.fields()
    if v.rec in RECORD_TYPES:
        assert not f and "rec" in v.blobs, "a record message gives rec= only"
        return hl.decode_surface(bytes([hl.H_SURFACE]) + v.blobs["rec"], v.maxverts) \
            if v.rec == "surface" else getattr(gtwire, f"{v.rec}_decode")(v.blobs["rec"])
    assert set(f) == set(FIELDS[v.rec]), sorted(f)
    one = {k: (tuple(x) if k in TRIPLES else x[0]) for k, x in f.items()}
    if v.rec == "request":
        return one["type"]
    if v.rec == "pixels_end":
        return None
    if v.rec in ("counters", "link"):
        return f["values"]
    if v.rec == "pixels":
        rgb = v.blobs.get("rgb", b"")
        assert 3 * one["count"] == len(rgb), "count and rgb= disagree"
        return hl.Pixels(one["y"], one["x0"], rgb)
    cls = {"config": hl.Config, "status": hl.Status, "identify": hl.Identify,
           "error": hl.ErrorMsg}[v.rec]
    return cls(**one)


def encode(rec: str, value) -> bytes:
    return CODECS[rec][1](value)


def refused(rec: str, m: bytes, want: str, maxverts: int = gtwire.POLY_MAX_VERTS) -> None:
    with pytest.raises(ERRORS) as e:
        if rec == "type":
            hl.message_type(m)
        else:
            decode(rec, m, maxverts)
    assert e.value.code == want, f"{rec} decoder: {e.value}"


# ---- the vector file ----


def test_vector_ids_unique():
    ids = [v.id for v in ALL]
    assert len(ids) == len(set(ids))


def test_vector_coverage():
    """Every message has valid and invalid vectors, every request its own."""
    for rec in RECORDS:
        assert sum(v.rec == rec for v in VALID) >= (1 if rec == "pixels_end" else 2), rec
        assert any(v.rec == rec for v in INVALID), rec
    assert {v.ints["type"][0] for v in VALID if v.rec == "request"} == set(hl.REQUESTS)
    assert sum(bool(v.fields()) for v in INVALID if v.rec != "type") >= 10


@pytest.mark.parametrize("v", VALID, ids=lambda v: v.id)
def test_valid_vector(v: Vector):
    m = v.blobs["hex"]
    if v.rec == "type":
        assert hl.message_type(m) == v.ints["type"][0]
        return
    want = expected(v)
    assert decode(v.rec, m, v.maxverts) == want
    assert encode(v.rec, want) == m, encode(v.rec, want).hex()
    # one byte less is short (PIXELS: the code then holds too few pixels)
    refused(v.rec, m[:-1], "EINVAL" if v.rec == "pixels" else "ESHORT", v.maxverts)
    refused(v.rec, m + b"\0", "EINVAL", v.maxverts)
    for other in CODECS:
        if other != v.rec:
            refused(other, m, "EINVAL", v.maxverts)
    if v.rec in RECORD_TYPES:
        assert hl.decode_record(m) == (RECORD_TYPES[v.rec], v.blobs["rec"])
        assert hl.encode_record(RECORD_TYPES[v.rec], v.blobs["rec"]) == m
    if v.rec == "request":
        assert hl.decode_message(m) == (want, want)
    elif v.rec != "pixels_end":
        assert hl.decode_message(m)[0] == m[0]


@pytest.mark.parametrize("v", INVALID, ids=lambda v: v.id)
def test_invalid_vector(v: Vector):
    assert "hex" in v.blobs or v.fields(), "an invalid vector needs hex= or fields"
    if "hex" in v.blobs:
        refused(v.rec, v.blobs["hex"], v.err, v.maxverts)
    if v.fields():
        assert v.err == "EINVAL"
        with pytest.raises(ERRORS) as e:
            encode(v.rec, expected(v))
        assert e.value.code == "EINVAL"


# ---- what the vectors cannot say ----


def test_lists_and_pixels_of_the_wrong_size():
    for n in (0, hl.CTR_COUNT - 1, hl.CTR_COUNT + 1):
        with pytest.raises(hl.HostMsgError):
            hl.encode_counters([0] * n)
    with pytest.raises(hl.HostMsgError):
        _encode_link([0] * (hl.LINK_FIELDS + 1))
    with pytest.raises(hl.HostMsgError):
        hl.encode_pixels(hl.Pixels(0, 0, bytes(3 * (hl.PIXELS_PER_MSG + 1))))
    with pytest.raises(hl.HostMsgError):
        hl.encode_pixels(hl.Pixels(0, 0, bytes(4)))  # not whole pixels
    with pytest.raises(hl.HostMsgError):
        hl.encode_record(hl.H_CONFIG, b"\xc3")
    with pytest.raises(hl.HostMsgError):
        hl.encode_record(hl.H_SURFACE, b"")
    with pytest.raises(hl.HostMsgError):
        hl.encode_surface(gtwire.MaterialRec(0, (0, 0, 0), 0, 0, 0, 1, 4096))


def test_random_bytes_are_refused_or_canonical():
    """Random bytes behind each type: refused, or decoded into what encodes
    back to the same bytes (PIXELS: to the same pixels)."""
    rng = random.Random(12)
    kinds = [("config", hl.H_CONFIG, hl.CONFIG_MSG_BYTES),
             ("status", hl.H_STATUS, hl.STATUS_MSG_BYTES),
             ("identify", hl.H_IDENTIFY, hl.IDENTIFY_MSG_BYTES),
             ("error", hl.H_ERROR, hl.ERROR_MSG_BYTES),
             ("counters", hl.H_COUNTERS, 2 + 4 * hl.CTR_COUNT),
             ("link", hl.H_LINK, 2 + 4 * hl.LINK_FIELDS),
             ("pixels", hl.H_PIXELS, 0)]
    decoded = 0
    for k in range(6000):
        rec, t, size = kinds[k % len(kinds)]
        n = size if size and rng.random() < 0.7 else rng.randrange(0, 200)
        m = bytearray(rng.randrange(256) for _ in range(n))
        if n and rng.random() < 0.8:
            m[0] = t
        if rec in ("counters", "link") and n > 1:
            m[1] = (size - 2) // 4
        if rec == "config" and n == size:  # often a valid place and shape
            m[6:9] = bytes(rng.randrange(1, 4) for _ in range(3))
            m[3:6] = bytes(rng.randrange(0, d) for d in m[6:9])
        m = bytes(m)
        try:
            value = decode(rec, m)
        except ERRORS:
            continue
        decoded += 1
        if rec == "pixels":
            assert decode(rec, encode(rec, value)) == value, m.hex()
        else:
            assert encode(rec, value) == m, m.hex()
    assert decoded > 500


# ---- the listing in docs/protocol.md ----

LISTING = gtvectors.DocListing(DOC, "hostmsg listing", [VEC_FILE], "python3 protocol/python/test_gthostmsg.py --write-doc")


def test_doc_listing_matches_vector_file():
    assert LISTING.current(), f"the listing is stale; run: {LISTING.write_cmd}"


if __name__ == "__main__":
    LISTING.main(__file__)
