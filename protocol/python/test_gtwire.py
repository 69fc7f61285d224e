"""Tests for gtwire, the Python twin of protocol/gt_wire.c.

Checks the shared vectors in protocol/vectors (format: docs/protocol.md;
tests/unit/test_wire.c checks the same files against the C codec), then
randomised round trips, bit flips and random byte strings, and that the
vector listing in docs/protocol.md is a verbatim copy of the files.

    python3 -m pytest -q protocol/python
    python3 protocol/python/test_gtwire.py --write-doc   # refresh the listing
"""

from __future__ import annotations

import dataclasses
import random
import sys
from pathlib import Path

import pytest

import gtwire as gw
import gtvectors
from gtvectors import read_vectors, split_line, split_values

HERE = Path(__file__).resolve().parent
VEC_DIR = HERE.parent / "vectors"
DOC = HERE.parent.parent / "docs" / "protocol.md"

# The same list as tests/unit/test_wire.c; test_vector_files_listed keeps a
# new file from being silently skipped by the C test.
VECTOR_FILES = ("type.hex", "ray.hex", "return.hex", "setup.hex", "invalid.hex")

RECORDS = (
    "type",
    "ray",
    "return",
    "sphere",
    "polygon",
    "material",
    "light",
    "camera",
    "cone",
    "patch",
    "fog",
    "motion",
)
ERRORS = ("EINVAL", "ESHORT")


@dataclasses.dataclass
class Vector:
    file: str
    line: int
    rec: str
    name: str
    fields: dict[str, list[int]]
    err: str | None
    data: bytes

    @property
    def id(self) -> str:
        return f"{Path(self.file).stem}:{self.rec}:{self.name}"


def parse_line(file: str, lineno: int, line: str) -> Vector | None:
    where = f"{file}:{lineno}"
    split = split_line(where, line, RECORDS)
    if split is None:
        return None
    rec, name, values = split
    fields, blobs, err = split_values(where, values, ("hex",), ERRORS)
    if "hex" not in blobs:
        raise ValueError(f"{where}: no hex=")
    return Vector(file, lineno, rec, name, fields, err, blobs["hex"])


def parse_file(path: Path) -> list[Vector]:
    return read_vectors(path, lambda lineno, line: parse_line(path.name, lineno, line))


ALL = [v for f in VECTOR_FILES for v in parse_file(VEC_DIR / f)]
VALID = [v for v in ALL if v.err is None]
INVALID = [v for v in ALL if v.err is not None]


class Fields:
    """Hands out a vector's fields and notices any it did not ask for."""

    def __init__(self, v: Vector):
        self.v = v
        self.left = dict(v.fields)

    def one(self, key: str) -> int:
        vals = self.left.pop(key)
        assert len(vals) == 1, f"{self.v.id}: {key} needs 1 value"
        return vals[0]

    def three(self, key: str) -> tuple[int, int, int]:
        vals = self.left.pop(key)
        assert len(vals) == 3, f"{self.v.id}: {key} needs 3 values"
        return tuple(vals)

    def maybe(self, key: str, default: int) -> int:
        return self.one(key) if key in self.left else default

    def done(self) -> None:
        assert not self.left, f"{self.v.id}: unknown fields {sorted(self.left)}"


def expected(v: Vector):
    """The record a valid vector's fields describe (and its maxverts)."""
    f = Fields(v)
    maxverts = gw.POLY_MAX_VERTS
    if v.rec == "ray":
        rec = gw.RayPacket(
            kind=f.one("kind"),
            depth=f.one("depth"),
            light=f.one("light"),
            route=f.one("route"),
            px=f.one("px"),
            py=f.one("py"),
            origin=f.three("origin"),
            dir=f.three("dir"),
            intensity=f.three("intensity"),
        )
    elif v.rec == "return":
        rec = gw.ReturnPacket(px=f.one("px"), py=f.one("py"), intensity=f.three("intensity"))
    elif v.rec == "sphere":
        rec = gw.SphereRec(
            id=f.one("id"),
            material=f.one("material"),
            center=f.three("center"),
            radius=f.one("radius"),
        )
    elif v.rec == "polygon":
        sid, material, nverts = f.one("id"), f.one("material"), f.one("nverts")
        normal, offset = f.three("normal"), f.one("offset")
        flat = f.left.pop("verts")
        assert len(flat) == 3 * nverts, f"{v.id}: verts needs 3*nverts values"
        verts = tuple(tuple(flat[i : i + 3]) for i in range(0, len(flat), 3))
        rec = gw.PolygonRec(id=sid, material=material, normal=normal, offset=offset, verts=verts)
        maxverts = f.maybe("maxverts", maxverts)
    elif v.rec == "material":
        rec = gw.MaterialRec(
            index=f.one("index"),
            color=f.three("color"),
            kd=f.one("kd"),
            ks=f.one("ks"),
            t=f.one("t"),
            shine=f.one("shine"),
            ior=f.one("ior"),
            gloss=f.maybe("gloss", 0),
            translucency=f.maybe("translucency", 0),
        )
    elif v.rec == "light":
        if "shape" in f.left:
            rec = gw.LightRec(index=f.one("index"), pos=f.three("pos"), color=f.three("color"),
                              shape=f.one("shape"), edges=(f.three("edge_u"), f.three("edge_v")))
        else:
            rec = gw.LightRec(index=f.one("index"), pos=f.three("pos"), color=f.three("color"))
    elif v.rec == "cone":
        rec = gw.ConeRec(
            id=f.one("id"),
            material=f.one("material"),
            base=f.three("base"),
            base_radius=f.one("base_radius"),
            apex=f.three("apex"),
            apex_radius=f.one("apex_radius"),
        )
    elif v.rec == "patch":
        flat, vn = f.left.pop("verts"), f.left.pop("vnormals")
        assert len(flat) == 9 and len(vn) == 9, f"{v.id}: verts and vnormals need 9 values"
        rec = gw.PatchRec(
            id=f.one("id"),
            material=f.one("material"),
            normal=f.three("normal"),
            offset=f.one("offset"),
            verts=tuple(tuple(flat[i : i + 3]) for i in range(0, 9, 3)),
            vnormals=tuple(tuple(vn[i : i + 3]) for i in range(0, 9, 3)),
        )
    elif v.rec == "camera":
        rec = gw.CameraRec(
            width=f.one("width"),
            height=f.one("height"),
            eye=f.three("eye"),
            forward=f.three("forward"),
            right=f.three("right"),
            down=f.three("down"),
            lens_radius=f.maybe("lens_radius", 0),
            lens_slope=f.maybe("lens_slope", 0),
        )
    elif v.rec == "motion":
        rec = gw.MotionRec(end=f.three("end"), rec=v.data[gw.MOTION_HEAD_BYTES:])  # its tail
    elif v.rec == "fog":
        rec = gw.FogRec(
            color=f.three("color"),
            density=f.one("density"),
            base=f.one("base"),
            thickness=f.one("thickness"),
            up=f.three("up"),
        )
    else:
        raise AssertionError(f"{v.id}: {v.rec} has no fields")
    f.done()
    return rec, maxverts


def decode(rec: str, data: bytes, maxverts: int = gw.POLY_MAX_VERTS):
    if rec == "polygon":
        return gw.polygon_decode(data, maxverts)
    return {
        "type": gw.packet_type,
        "ray": gw.ray_decode,
        "return": gw.return_decode,
        "sphere": gw.sphere_decode,
        "material": gw.material_decode,
        "light": gw.light_decode,
        "camera": gw.camera_decode,
        "cone": gw.cone_decode,
        "patch": gw.patch_decode,
        "fog": gw.fog_decode,
        "motion": gw.motion_decode,
    }[rec](data)


ENCODERS = {
    gw.RayPacket: gw.ray_encode,
    gw.ReturnPacket: gw.return_encode,
    gw.SphereRec: gw.sphere_encode,
    gw.PolygonRec: gw.polygon_encode,
    gw.MaterialRec: gw.material_encode,
    gw.LightRec: gw.light_encode,
    gw.CameraRec: gw.camera_encode,
    gw.FogRec: gw.fog_encode,
    gw.MotionRec: gw.motion_encode,
    gw.ConeRec: gw.cone_encode,
    gw.PatchRec: gw.patch_encode,
}

PKT_TYPE = {"ray": gw.PKT_RAY, "return": gw.PKT_RETURN}


def encode(rec) -> bytes:
    return ENCODERS[type(rec)](rec)


def raises(code: str, fn, *args):
    with pytest.raises(gw.GtWireError) as info:
        fn(*args)
    assert info.value.code == code, f"got {info.value.code} ({info.value}), expected {code}"


# ---- the shared vectors ----


def test_vector_files_listed():
    # hostlink.hex belongs to the host line (test_gthostlink.py and
    # tests/unit/test_hostlink.c reproduce it), hostmsg.hex to the host
    # messages (test_gthostmsg.py and tests/unit/test_hostmsg.c), sample.hex
    # to sampling (test_gtsample.py and tests/unit/test_sample.c)
    others = ("hostlink.hex", "hostmsg.hex", "sample.hex")
    assert all((VEC_DIR / name).is_file() for name in others)
    assert sorted(p.name for p in VEC_DIR.glob("*.hex") if p.name not in others) == sorted(
        VECTOR_FILES)


def test_vector_ids_unique():
    ids = [v.id for v in ALL]
    assert len(ids) == len(set(ids))


def test_vector_coverage():
    """The vector set keeps covering what docs/protocol.md promises."""
    count = {r: sum(v.rec == r for v in VALID) for r in RECORDS}
    assert count["ray"] >= 6 and count["return"] >= 3
    for r in ("sphere", "polygon", "material", "light", "camera", "cone", "patch"):
        assert count[r] >= 2, r
    rays = [expected(v)[0] for v in VALID if v.rec == "ray"]
    assert {r.kind for r in rays} == {0, 1, 2, 3}
    assert {r.route for r in rays} == {0, 1, 2}
    assert any((r.px, r.py) == (4095, 4095) for r in rays)
    assert any(gw.DIR_ONE in r.dir for r in rays) and any(-gw.DIR_ONE in r.dir for r in rays)
    assert any(min(r.dir) < 0 for r in rays)
    for r in RECORDS[1:]:
        assert sum(v.rec == r for v in INVALID) >= 2, r


@pytest.mark.parametrize("v", [v for v in VALID if v.rec != "type"], ids=lambda v: v.id)
def test_valid_vector(v: Vector):
    want, maxverts = expected(v)
    assert gw.packet_type(v.data) == PKT_TYPE.get(v.rec, gw.PKT_SETUP)
    assert decode(v.rec, v.data, maxverts) == want
    assert encode(want) == v.data, f"encode gave {encode(want).hex()}"
    if v.rec == "motion":  # its length is the record's it wraps: that record's decoder judges
        assert decode(v.rec, v.data[:-1]).rec == v.data[gw.MOTION_HEAD_BYTES:-1]
        return
    # One byte short is still arriving; one byte long is a framing error.
    raises("ESHORT", decode, v.rec, v.data[:-1], maxverts)
    raises("EINVAL", decode, v.rec, v.data + b"\0", maxverts)
    if v.rec == "polygon":
        assert decode(v.rec, v.data, want.nverts) == want
        raises("EINVAL", decode, v.rec, v.data, want.nverts - 1)


@pytest.mark.parametrize("v", [v for v in VALID if v.rec == "type"], ids=lambda v: v.id)
def test_packet_type_vector(v: Vector):
    f = Fields(v)
    t = f.one("type")
    f.done()
    assert gw.packet_type(v.data) == t


@pytest.mark.parametrize("v", INVALID, ids=lambda v: v.id)
def test_invalid_vector(v: Vector):
    f = Fields(v)
    maxverts = f.maybe("maxverts", gw.POLY_MAX_VERTS) if v.rec == "polygon" else gw.POLY_MAX_VERTS
    f.done()
    raises(v.err, decode, v.rec, v.data, maxverts)


# ---- the doc's vector listing ----

LISTING = gtvectors.DocListing(DOC, "vector listing", [VEC_DIR / name for name in VECTOR_FILES],
                               "python3 protocol/python/test_gtwire.py --write-doc")


def test_doc_listing_matches_vector_files():
    assert LISTING.current(), f"the listing is stale; run: {LISTING.write_cmd}"


# ---- encoder range checks ----

BASE_RAY = gw.RayPacket(0, 1, 0, 1, 128, 96, (32768, 32768, 0), (0, 0, 16384), (255, 255, 255))
BASE_RET = gw.ReturnPacket(1, 2, (3, 4, 5))
BASE_SPHERE = gw.SphereRec(1, 2, (3, 4, 5), 6)
BASE_POLY = gw.PolygonRec(1, 2, (0, 0, 16384), 7, ((1, 2, 3), (4, 5, 6), (7, 8, 9)))
BASE_MAT = gw.MaterialRec(0, (1, 2, 3), 4, 5, 6, 7, 4096)
BASE_LIGHT = gw.LightRec(0, (1, -2, 3), (4, 5, 6))
BASE_CAM = gw.CameraRec(256, 256, (0, 0, 0), (0, 0, 1), (1, 0, 0), (0, 1, 0))
BASE_CONE = gw.ConeRec(1, 2, (3, 4, 5), 6, (7, 8, 9), 0)
BASE_PATCH = gw.PatchRec(
    1, 2, (0, 0, 16384), 5, ((1, 2, 3), (4, 5, 6), (7, 8, 9)), ((0, 0, 1), (0, 1, 0), (1, 0, 0))
)

def bad(orig, **change):
    """(test id, orig with one field made invalid)."""
    (key, value), = change.items()
    shown = repr(value) if len(repr(value)) < 24 else f"<{len(value)} items>"
    rec = dataclasses.replace(orig, **change)
    return pytest.param(rec, id=f"{type(orig).__name__}.{key}={shown}")


BAD = [
    bad(BASE_RAY, kind=4),
    bad(BASE_RAY, depth=16),
    bad(BASE_RAY, light=16),
    bad(BASE_RAY, route=3),
    bad(BASE_RAY, px=4096),
    bad(BASE_RAY, py=4096),
    bad(BASE_RAY, dir=(16385, 0, 0)),
    bad(BASE_RAY, dir=(0, -16385, 0)),
    bad(BASE_RAY, dir=(0, 0, 0)),
    bad(BASE_RAY, origin=(65536, 0, 0)),
    bad(BASE_RAY, intensity=(256, 0, 0)),
    bad(BASE_RAY, intensity=(1, 2)),
    bad(BASE_RET, px=4096),
    bad(BASE_RET, intensity=(-1, 0, 0)),
    bad(BASE_SPHERE, radius=0),
    bad(BASE_SPHERE, id=gw.SURFACE_ID_MAX + 1),
    bad(BASE_POLY, verts=BASE_POLY.verts[:2]),
    bad(BASE_POLY, verts=((0, 0, 0),) * 256),
    bad(BASE_POLY, normal=(0, 0, 0)),
    bad(BASE_POLY, normal=(0, 16385, 0)),
    bad(BASE_POLY, offset=2**31),
    bad(BASE_POLY, id=-1),
    bad(BASE_MAT, ior=0),
    bad(BASE_MAT, kd=65536),
    bad(BASE_LIGHT, index=16),
    bad(BASE_LIGHT, pos=(2**31, 0, 0)),
    bad(BASE_CAM, width=0),
    bad(BASE_CAM, height=4097),
    bad(BASE_CAM, down=(0, 0, -(2**31) - 1)),
    bad(BASE_CONE, apex=(3, 4, 5)),
    bad(BASE_CONE, base_radius=0),
    bad(BASE_CONE, apex_radius=65536),
    bad(BASE_CONE, base=(0, 0, 65536)),
    bad(BASE_CONE, id=gw.SURFACE_ID_MAX + 1),
    bad(BASE_PATCH, vnormals=((0, 0, 1), (0, 0, 0), (1, 0, 0))),
    bad(BASE_PATCH, vnormals=((0, 0, 1), (0, 1, 0), (16385, 0, 0))),
    bad(BASE_PATCH, vnormals=((0, 0, 1), (0, 1, 0))),
    bad(BASE_PATCH, verts=((1, 2, 3), (4, 5, 6), (7, 8, 65536))),
    bad(BASE_PATCH, normal=(0, 0, 0)),
    bad(BASE_PATCH, id=gw.SURFACE_ID_MAX + 1),
]


@pytest.mark.parametrize("rec", BAD)
def test_encoder_rejects(rec):
    raises("EINVAL", encode, rec)


def test_encoder_accepts_bases():
    bases = (
        BASE_RAY,
        BASE_RET,
        BASE_SPHERE,
        BASE_POLY,
        BASE_MAT,
        BASE_LIGHT,
        BASE_CAM,
        BASE_CONE,
        BASE_PATCH,
    )
    for rec in bases:
        assert decode_any(encode(rec)) == rec


def test_polygon_rec_bytes():
    assert gw.polygon_rec_bytes(3) == 34
    assert gw.polygon_rec_bytes(255) == 16 + 6 * 255
    assert gw.polygon_rec_bytes(256) == 0


def test_packet_type_empty():
    raises("ESHORT", gw.packet_type, b"")


# ---- randomised tests ----

SETUP_DECODERS = {
    gw.SETUP_SPHERE: gw.sphere_decode,
    gw.SETUP_POLYGON: gw.polygon_decode,
    gw.SETUP_MATERIAL: gw.material_decode,
    gw.SETUP_LIGHT: gw.light_decode,
    gw.SETUP_CAMERA: gw.camera_decode,
    gw.SETUP_CONE: gw.cone_decode,
    gw.SETUP_PATCH: gw.patch_decode,
    gw.SETUP_LENS_CAMERA: gw.camera_decode,
    gw.SETUP_FOG: gw.fog_decode,
    gw.SETUP_AREA_LIGHT: gw.light_decode,
    gw.SETUP_LOBE_MATERIAL: gw.material_decode,
    gw.SETUP_MOTION: gw.motion_decode,
}


def decode_any(data: bytes):
    t = gw.packet_type(data)
    if t == gw.PKT_RAY:
        return gw.ray_decode(data)
    if t == gw.PKT_RETURN:
        return gw.return_decode(data)
    return SETUP_DECODERS[data[0] & 0x3F](data)


def edge(rng: random.Random, lo: int, hi: int) -> int:
    """Mostly uniform, sometimes an end of the range."""
    r = rng.randrange(8)
    return lo if r == 0 else hi if r == 1 else rng.randint(lo, hi)


def edge3(rng, lo, hi):
    return (edge(rng, lo, hi), edge(rng, lo, hi), edge(rng, lo, hi))


def q14(rng):
    v = edge3(rng, -gw.DIR_ONE, gw.DIR_ONE)
    return v if v != (0, 0, 0) else (0, 1, 0)


def random_records(rng: random.Random):
    s32 = (-(2**31), 2**31 - 1)
    yield gw.RayPacket(
        rng.randrange(4),
        edge(rng, 0, 15),
        edge(rng, 0, 15),
        rng.randrange(3),
        edge(rng, 0, 4095),
        edge(rng, 0, 4095),
        edge3(rng, 0, 65535),
        q14(rng),
        edge3(rng, 0, 255),
    )
    yield gw.ReturnPacket(edge(rng, 0, 4095), edge(rng, 0, 4095), edge3(rng, 0, 65535))
    yield gw.SphereRec(
        edge(rng, 0, gw.SURFACE_ID_MAX),
        edge(rng, 0, 255),
        edge3(rng, 0, 65535),
        edge(rng, 1, 65535),
    )
    n = edge(rng, 3, 255) if rng.randrange(4) == 0 else rng.randint(3, 8)
    yield gw.PolygonRec(
        edge(rng, 0, gw.SURFACE_ID_MAX),
        edge(rng, 0, 255),
        q14(rng),
        edge(rng, *s32),
        tuple(edge3(rng, 0, 65535) for _ in range(n)),
    )
    yield gw.MaterialRec(
        edge(rng, 0, 255),
        edge3(rng, 0, 65535),
        *(edge(rng, 0, 65535) for _ in range(4)),
        edge(rng, 1, 65535),
    )
    yield gw.LightRec(edge(rng, 0, 15), edge3(rng, *s32), edge3(rng, 0, 65535))
    yield gw.CameraRec(
        edge(rng, 1, 4096), edge(rng, 1, 4096), *(edge3(rng, *s32) for _ in range(4))
    )
    base, apex = edge3(rng, 0, 65535), edge3(rng, 0, 65535)
    if base == apex:
        apex = (apex[0] ^ 1, apex[1], apex[2])
    radii = (edge(rng, 0, 65535), edge(rng, 0, 65535))
    if radii == (0, 0):
        radii = (0, 1)
    yield gw.ConeRec(
        edge(rng, 0, gw.SURFACE_ID_MAX), edge(rng, 0, 255), base, radii[0], apex, radii[1]
    )
    yield gw.PatchRec(
        edge(rng, 0, gw.SURFACE_ID_MAX),
        edge(rng, 0, 255),
        q14(rng),
        edge(rng, *s32),
        tuple(edge3(rng, 0, 65535) for _ in range(3)),
        tuple(q14(rng) for _ in range(3)),
    )


def test_random_round_trip():
    rng = random.Random(1983)
    for _ in range(3000):
        for rec in random_records(rng):
            data = encode(rec)
            assert decode_any(data) == rec, data.hex()


def test_ray_bit_flips():
    """A single-bit error is rejected or gives a different ray, never the same."""
    rng = random.Random(42)
    accepted = rejected = 0
    for _ in range(300):
        ray = next(random_records(rng))
        data = bytearray(gw.ray_encode(ray))
        for bit in range(8 * len(data)):
            data[bit // 8] ^= 1 << (bit % 8)
            try:
                got = gw.ray_decode(data)
            except gw.GtWireError as e:
                assert e.code == "EINVAL"
                rejected += bit < 16
            else:
                assert got != ray and gw.ray_encode(got) == data
                accepted += bit < 16
            data[bit // 8] ^= 1 << (bit % 8)
    assert accepted and rejected


def test_random_bytes_are_rejected_or_canonical():
    """Random input never escapes as anything but GtWireError, and anything
    accepted re-encodes to exactly the same bytes."""
    rng = random.Random(7)
    decoders = [
        (gw.ray_decode, 20, 0x40),
        (gw.return_decode, 10, 0x80),
        (gw.sphere_decode, 13, 0xC1),
        (gw.polygon_decode, None, 0xC2),
        (gw.material_decode, 18, 0xC3),
        (gw.light_decode, 20, 0xC4),
        (gw.camera_decode, 53, 0xC5),
        (gw.cone_decode, 21, 0xC6),
        (gw.patch_decode, 51, 0xC7),
    ]
    accepted = dict.fromkeys(range(len(decoders)), 0)
    for _ in range(3000):
        for i, (dec, size, header) in enumerate(decoders):
            nv = rng.randrange(8)
            base = size if size is not None else 16 + 6 * nv
            buf = bytearray(rng.randbytes(base + rng.randint(-2, 2)))
            if rng.randrange(4):
                buf[0] = header if header != 0x40 else 0x40 | (buf[0] & 0x3F)
                if header == 0x40:
                    buf[1] &= 0xFC
                    for j in (11, 13, 15):
                        buf[j] = buf[j] & 0x3F if rng.randrange(2) else buf[j] | 0xC0
                if header == 0xC2:
                    buf[5] = nv
                    for j in (6, 8, 10):
                        buf[j] = buf[j] & 0x3F if rng.randrange(2) else buf[j] | 0xC0
                if header == 0xC7:  # plane and vertex normals within +-1.0
                    for j in (5, 7, 9, *range(33, min(51, len(buf)), 2)):
                        buf[j] = buf[j] & 0x3F if rng.randrange(2) else buf[j] | 0xC0
                if header == 0xC4:
                    buf[1] &= 0x0F
                if header == 0xC5:
                    buf[1] &= 0x0F
                    buf[3] &= 0x0F
            try:
                rec = dec(bytes(buf))
            except gw.GtWireError as e:
                assert e.code in ERRORS
            else:
                accepted[i] += 1
                assert encode(rec) == buf, buf.hex()
    assert all(accepted.values()), accepted


if __name__ == "__main__":
    if sys.argv[1:] == ["--write-doc"]:
        LISTING.write()
    else:
        sys.exit("usage: test_gtwire.py --write-doc   (tests run under pytest)")
