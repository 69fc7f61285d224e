"""gtwire - Python twin of the link wire codec (protocol/gt_wire.c).

Same byte layouts, same checks, same check order, so the host tools and
tests can build and read exactly the bytes the firmware does. The layouts
are documented in docs/protocol.md; protocol/vectors/*.hex holds the test
vectors both this module and the C codec must reproduce.

Errors raise GtWireError whose .code is the C error name without its GT_
prefix: 'EINVAL' (malformed bytes or out-of-range field) or 'ESHORT'
(truncated input). Encoders return bytes and never need 'ESHORT': there is
no caller-supplied buffer to be too small.

Python 3.11, standard library only.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

# ---- constants mirroring gt_wire.h ----
PKT_RAY = 1
PKT_RETURN = 2
PKT_SETUP = 3

RAY_PRIMARY = 0
RAY_SHADOW = 1
RAY_REFLECTED = 2
RAY_REFRACTED = 3

ROUTE_TRACE = 0
ROUTE_TO_ORIGIN = 1
ROUTE_TRANSIT = 2

SETUP_SPHERE = 1
SETUP_POLYGON = 2
SETUP_MATERIAL = 3
SETUP_LIGHT = 4
SETUP_CAMERA = 5
SETUP_CONE = 6
SETUP_PATCH = 7
SETUP_LENS_CAMERA = 8  # a camera with a thin lens: 61 bytes
SETUP_FOG = 9  # Perlin's fog or layered mist: 25 bytes
SETUP_MOTION = 10  # a moving surface: its end point, then its record at rest
SETUP_AREA_LIGHT = 12  # a spherical or parallelogram light: 45 bytes
SETUP_LOBE_MATERIAL = 13  # a material with gloss or translucency lobes: 22 bytes

RAY_PACKET_BYTES = 20
RETURN_PACKET_BYTES = 10
SPHERE_REC_BYTES = 13
MATERIAL_REC_BYTES = 18
LIGHT_REC_BYTES = 20
AREA_LIGHT_REC_BYTES = 45
LOBE_MATERIAL_REC_BYTES = 22
LIGHT_POINT, LIGHT_SPHERE, LIGHT_PARALLELOGRAM = 0, 1, 2
AREA_EDGE_MAX = 32767  # |edge component|, sphere radius: array units
CAMERA_REC_BYTES = 53
CAMERA_LENS_REC_BYTES = 61  # with lens_radius and lens_slope (depth of field)
LENS_RADIUS_MAX = 1 << 24  # array units
LENS_SLOPE_MAX = 1 << 30
FOG_REC_BYTES = 25
FOG_THICKNESS_MAX = 1 << 17  # array units
MOTION_HEAD_BYTES = 7  # before the surface's record
CONE_REC_BYTES = 21
PATCH_REC_BYTES = 51
PATCH_VERTS = 3
POLY_HEAD_BYTES = 16  # polygon record before its vertices
POLY_VERT_BYTES = 6

PIXEL_MAX = 4096  # pixel coordinates are 12-bit
DIR_ONE = 16384  # Q1.14
RET_ONE = 4096  # Q4.12
MAX_LIGHTS = 16
MAX_DEPTH = 15
POLY_MAX_VERTS = 255
SURFACE_ID_MAX = 0xFFFFFF
MAX_MATERIALS = 256


class GtWireError(ValueError):
    """A packet or record the codec refuses; .code is 'EINVAL' or 'ESHORT'."""

    def __init__(self, code: str, message: str):
        super().__init__(f"{code}: {message}")
        self.code = code


def _einval(message: str) -> GtWireError:
    return GtWireError("EINVAL", message)


def _eshort(message: str) -> GtWireError:
    return GtWireError("ESHORT", message)


Vec3 = tuple[int, int, int]


@dataclass(frozen=True)
class RayPacket:
    kind: int  # RAY_*
    depth: int  # 1 for eye rays; children are parent + 1
    light: int  # shadow rays: index of the light they aim at
    route: int  # ROUTE_*
    px: int  # home pixel, each < PIXEL_MAX
    py: int
    origin: Vec3  # array units (unit cube = 65536)
    dir: Vec3  # Q1.14, each in [-16384, 16384], not all 0
    intensity: Vec3  # u8, 255 == 1.0


@dataclass(frozen=True)
class ReturnPacket:
    px: int
    py: int
    intensity: Vec3  # Q4.12, RET_ONE == 1.0


@dataclass(frozen=True)
class SphereRec:
    id: int  # < 2^24
    material: int
    center: Vec3  # array units
    radius: int  # array units, > 0


@dataclass(frozen=True)
class ConeRec:
    """An open cone or cylinder (no end caps)."""

    id: int  # < 2^24
    material: int
    base: Vec3  # array units
    base_radius: int  # array units
    apex: Vec3  # array units, != base
    apex_radius: int  # array units; not both radii 0


@dataclass(frozen=True)
class PatchRec:
    """A smooth-shaded triangle (NFF 'pp'): plane, 3 vertices, 3 vertex normals."""

    id: int  # < 2^24
    material: int
    normal: Vec3  # Q1.14 unit plane normal
    offset: int  # normal . p == offset, array units * 2^14
    verts: tuple[Vec3, Vec3, Vec3]  # array units
    vnormals: tuple[Vec3, Vec3, Vec3]  # Q1.14 unit vertex normals


@dataclass(frozen=True)
class PolygonRec:
    id: int
    material: int
    normal: Vec3  # Q1.14 unit plane normal
    offset: int  # normal . p == offset, array units * 2^14
    verts: tuple[Vec3, ...]  # 3..255 vertices, array units

    @property
    def nverts(self) -> int:
        # Derived rather than stored so it cannot disagree with verts.
        return len(self.verts)


@dataclass(frozen=True)
class MaterialRec:
    index: int
    color: Vec3  # Q1.15
    kd: int  # Q1.15
    ks: int  # Q1.15
    t: int  # Q1.15
    shine: int  # Phong exponent
    ior: int  # Q4.12, > 0
    gloss: int = 0  # Phong exponent of the reflection lobe (0: a mirror)
    translucency: int = 0  # of the transmission lobe (0: clear)


@dataclass(frozen=True)
class LightRec:
    index: int  # < MAX_LIGHTS
    pos: Vec3  # s32 array units (a sphere's centre, a parallelogram's corner)
    color: Vec3  # Q1.15
    shape: int = LIGHT_POINT
    # a sphere: ((radius, 0, 0), (0, 0, 0)); a parallelogram: its two edges
    edges: tuple = ((0, 0, 0), (0, 0, 0))


@dataclass(frozen=True)
class CameraRec:
    width: int  # 1..4096
    height: int
    eye: Vec3  # s32 array units
    forward: Vec3
    right: Vec3
    down: Vec3
    # a thin lens (docs/protocol.md, "The lens"); 0, 0: a pinhole, 53 bytes
    lens_radius: int = 0  # array units, 1..2^24
    lens_slope: int = 0  # lens_radius * |forward| / focus, 0..2^30


@dataclass(frozen=True)
class FogRec:
    # Perlin's fog (docs/sampling.md, "Fog"), sent in a CAMERA host message
    color: Vec3  # Q1.15
    density: int  # 1..2^31-1: sigma log2(e) in 2^-32 per array unit
    base: int = 0  # s32 array units of height (a layer's)
    thickness: int = 0  # 0: constant fog; else 1..2^17 array units
    up: Vec3 = (0, 0, 0)  # Q1.14 (a layer's; carried and not used for constant fog)


@dataclass(frozen=True)
class MotionRec:
    # motion blur (docs/sampling.md, "Motion blur"): a surface that moves,
    # the point its reference point reaches at t = 1 (a sphere's centre, a
    # cone's base, a polygon's or patch's first vertex), then its record at
    # rest (judged by that record's own decoder)
    end: Vec3  # array units
    rec: bytes


# ---- field checks (encoders apply the decoders' rules on the way out) ----


def _int(name: str, v: object, lo: int, hi: int) -> int:
    if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
        raise _einval(f"{name}={v!r} not in [{lo}, {hi}]")
    return v


def _vec3(name: str, v: object, lo: int, hi: int) -> Vec3:
    if not isinstance(v, (tuple, list)) or len(v) != 3:
        raise _einval(f"{name} must have 3 components, got {v!r}")
    return (_int(name, v[0], lo, hi), _int(name, v[1], lo, hi), _int(name, v[2], lo, hi))


def _q14_vec(name: str, v: Vec3) -> None:
    if any(c < -DIR_ONE or c > DIR_ONE for c in v):
        raise _einval(f"{name} {v} has a component outside [-16384, 16384]")
    if v == (0, 0, 0):
        raise _einval(f"{name} is the zero vector")


U8 = (0, 0xFF)
U16 = (0, 0xFFFF)
S16 = (-0x8000, 0x7FFF)
S32 = (-0x80000000, 0x7FFFFFFF)


def _fixed_len(buf: bytes, want: int, what: str) -> None:
    # Short may be a packet still arriving; long is a framing error.
    if len(buf) < want:
        raise _eshort(f"{what} needs {want} bytes, got {len(buf)}")
    if len(buf) > want:
        raise _einval(f"{what} is {want} bytes, got {len(buf)}")


def _setup_header(kind: int) -> int:
    return (PKT_SETUP << 6) | kind


def _check_setup_header(buf: bytes, kind: int, what: str) -> None:
    if buf[0] != _setup_header(kind):
        raise _einval(f"{what} header byte is {buf[0]:#04x}, not {_setup_header(kind):#04x}")


# ---- packet type ----


def packet_type(buf: bytes) -> int:
    """PKT_* from byte 0; says nothing about the rest of the packet."""
    if len(buf) == 0:
        raise _eshort("empty packet")
    t = buf[0] >> 6
    if t not in (PKT_RAY, PKT_RETURN, PKT_SETUP):
        raise _einval("packet type 0")
    return t


# ---- ray packet ----


def ray_encode(ray: RayPacket) -> bytes:
    kind = _int("kind", ray.kind, 0, RAY_REFRACTED)
    depth = _int("depth", ray.depth, 0, MAX_DEPTH)
    light = _int("light", ray.light, 0, MAX_LIGHTS - 1)
    route = _int("route", ray.route, 0, ROUTE_TRANSIT)
    px = _int("px", ray.px, 0, PIXEL_MAX - 1)
    py = _int("py", ray.py, 0, PIXEL_MAX - 1)
    origin = _vec3("origin", ray.origin, *U16)
    d = _vec3("dir", ray.dir, *S16)
    _q14_vec("dir", d)
    intensity = _vec3("intensity", ray.intensity, *U8)
    return (
        bytes(((PKT_RAY << 6) | (kind << 4) | depth, (light << 4) | (route << 2)))
        + ((px << 12) | py).to_bytes(3, "big")
        + struct.pack(">3H3h3B", *origin, *d, *intensity)
    )


def ray_decode(buf: bytes) -> RayPacket:
    buf = bytes(buf)
    _fixed_len(buf, RAY_PACKET_BYTES, "ray packet")
    if buf[0] >> 6 != PKT_RAY:
        raise _einval("not a ray packet")
    if buf[1] & 0x03:
        raise _einval("ray spare bits set")
    route = (buf[1] >> 2) & 0x03
    if route > ROUTE_TRANSIT:
        raise _einval("ray route 3")
    pixel = int.from_bytes(buf[2:5], "big")
    vals = struct.unpack_from(">3H3h3B", buf, 5)
    d = vals[3:6]
    _q14_vec("dir", d)
    return RayPacket(
        kind=(buf[0] >> 4) & 0x03,
        depth=buf[0] & 0x0F,
        light=buf[1] >> 4,
        route=route,
        px=pixel >> 12,
        py=pixel & 0xFFF,
        origin=vals[0:3],
        dir=d,
        intensity=vals[6:9],
    )


# ---- return packet ----


def return_encode(ret: ReturnPacket) -> bytes:
    px = _int("px", ret.px, 0, PIXEL_MAX - 1)
    py = _int("py", ret.py, 0, PIXEL_MAX - 1)
    intensity = _vec3("intensity", ret.intensity, *U16)
    return (
        bytes((PKT_RETURN << 6,))
        + ((px << 12) | py).to_bytes(3, "big")
        + struct.pack(">3H", *intensity)
    )


def return_decode(buf: bytes) -> ReturnPacket:
    buf = bytes(buf)
    _fixed_len(buf, RETURN_PACKET_BYTES, "return packet")
    if buf[0] != PKT_RETURN << 6:
        raise _einval(f"return header byte is {buf[0]:#04x}, not 0x80")
    pixel = int.from_bytes(buf[1:4], "big")
    return ReturnPacket(
        px=pixel >> 12, py=pixel & 0xFFF, intensity=struct.unpack_from(">3H", buf, 4)
    )


# ---- set-up records ----


def sphere_encode(s: SphereRec) -> bytes:
    sid = _int("id", s.id, 0, SURFACE_ID_MAX)
    material = _int("material", s.material, *U8)
    center = _vec3("center", s.center, *U16)
    radius = _int("radius", s.radius, 1, 0xFFFF)
    return (
        bytes((_setup_header(SETUP_SPHERE),))
        + sid.to_bytes(3, "big")
        + struct.pack(">B3HH", material, *center, radius)
    )


def sphere_decode(buf: bytes) -> SphereRec:
    buf = bytes(buf)
    _fixed_len(buf, SPHERE_REC_BYTES, "sphere record")
    _check_setup_header(buf, SETUP_SPHERE, "sphere")
    material, cx, cy, cz, radius = struct.unpack_from(">B3HH", buf, 4)
    if radius == 0:
        raise _einval("sphere radius 0")
    return SphereRec(
        id=int.from_bytes(buf[1:4], "big"), material=material, center=(cx, cy, cz), radius=radius
    )


def polygon_rec_bytes(nverts: int) -> int:
    """16 + 6*nverts; 0 if nverts cannot be sent (> 255), as in C."""
    if nverts > POLY_MAX_VERTS:
        return 0
    return POLY_HEAD_BYTES + POLY_VERT_BYTES * nverts


def polygon_encode(p: PolygonRec) -> bytes:
    sid = _int("id", p.id, 0, SURFACE_ID_MAX)
    material = _int("material", p.material, *U8)
    if not isinstance(p.verts, (tuple, list)):
        raise _einval("verts must be a sequence of (x, y, z)")
    n = _int("nverts", len(p.verts), 3, POLY_MAX_VERTS)
    normal = _vec3("normal", p.normal, *S16)
    _q14_vec("normal", normal)
    offset = _int("offset", p.offset, *S32)
    flat = [c for v in p.verts for c in _vec3("vertex", v, *U16)]
    return (
        bytes((_setup_header(SETUP_POLYGON),))
        + sid.to_bytes(3, "big")
        + struct.pack(">BB3hi", material, n, *normal, offset)
        + struct.pack(f">{3 * n}H", *flat)
    )


def polygon_decode(buf: bytes, maxverts: int = POLY_MAX_VERTS) -> PolygonRec:
    buf = bytes(buf)
    # The fixed part must be there before nverts can say how long it is.
    if len(buf) < POLY_HEAD_BYTES:
        raise _eshort(f"polygon record needs at least {POLY_HEAD_BYTES} bytes, got {len(buf)}")
    _check_setup_header(buf, SETUP_POLYGON, "polygon")
    n = buf[5]
    if n < 3:
        raise _einval(f"polygon with {n} vertices")
    need = polygon_rec_bytes(n)
    if len(buf) < need:
        raise _eshort(f"polygon with {n} vertices needs {need} bytes, got {len(buf)}")
    if len(buf) > need:
        raise _einval(f"polygon with {n} vertices is {need} bytes, got {len(buf)}")
    if n > maxverts:
        raise _einval(f"polygon has {n} vertices, room for {maxverts}")
    material, _, nx, ny, nz, offset = struct.unpack_from(">BB3hi", buf, 4)
    _q14_vec("normal", (nx, ny, nz))
    flat = struct.unpack_from(f">{3 * n}H", buf, POLY_HEAD_BYTES)
    return PolygonRec(
        id=int.from_bytes(buf[1:4], "big"),
        material=material,
        normal=(nx, ny, nz),
        offset=offset,
        verts=tuple(flat[i : i + 3] for i in range(0, 3 * n, 3)),
    )


def material_encode(m: MaterialRec) -> bytes:
    index = _int("index", m.index, *U8)
    color = _vec3("color", m.color, *U16)
    # The Q1.15 fields accept any u16; only ior 0 is refused.
    kd, ks, t, shine = (_int(k, getattr(m, k), *U16) for k in ("kd", "ks", "t", "shine"))
    ior = _int("ior", m.ior, 1, 0xFFFF)
    gloss = _int("gloss", m.gloss, *U16)
    translucency = _int("translucency", m.translucency, *U16)
    lobes = gloss or translucency
    out = bytes((_setup_header(SETUP_LOBE_MATERIAL if lobes else SETUP_MATERIAL), index)) + \
        struct.pack(">3H5H", *color, kd, ks, t, shine, ior)
    return out + struct.pack(">2H", gloss, translucency) if lobes else out


def material_decode(buf: bytes) -> MaterialRec:
    buf = bytes(buf)
    # kind SETUP_MATERIAL: 18 bytes; SETUP_LOBE_MATERIAL: the lobes appended, 22
    lobes = len(buf) > 0 and buf[0] == _setup_header(SETUP_LOBE_MATERIAL)
    _fixed_len(buf, LOBE_MATERIAL_REC_BYTES if lobes else MATERIAL_REC_BYTES, "material record")
    if not lobes:
        _check_setup_header(buf, SETUP_MATERIAL, "material")
    r, g, b, kd, ks, t, shine, ior = struct.unpack_from(">3H5H", buf, 2)
    if ior == 0:
        raise _einval("material ior 0")
    gloss = translucency = 0
    if lobes:
        gloss, translucency = struct.unpack_from(">2H", buf, MATERIAL_REC_BYTES)
        if not gloss and not translucency:
            raise _einval("a lobe material without lobes")
    return MaterialRec(index=buf[1], color=(r, g, b), kd=kd, ks=ks, t=t, shine=shine, ior=ior,
                       gloss=gloss, translucency=translucency)


def _light_edges_ok(shape: int, edges) -> None:
    for e in edges:
        for v in e:
            _int("light edge", v, -AREA_EDGE_MAX, AREA_EDGE_MAX)
    if shape == LIGHT_SPHERE:
        if not (edges[0][0] > 0 and edges[0][1:] == (0, 0) and edges[1] == (0, 0, 0)):
            raise _einval("sphere light: edges must be (radius > 0, 0, 0) and 0")
    elif shape == LIGHT_PARALLELOGRAM:
        if edges[0] == (0, 0, 0) or edges[1] == (0, 0, 0):
            raise _einval("parallelogram light: an edge is 0")
    else:
        raise _einval(f"light shape {shape}")


def light_encode(light: LightRec) -> bytes:
    index = _int("index", light.index, 0, MAX_LIGHTS - 1)
    pos = _vec3("pos", light.pos, *S32)
    color = _vec3("color", light.color, *U16)
    if light.shape == LIGHT_POINT:
        return bytes((_setup_header(SETUP_LIGHT), index)) + struct.pack(">3i3H", *pos, *color)
    edges = tuple(tuple(e) for e in light.edges)
    _light_edges_ok(light.shape, edges)
    return bytes((_setup_header(SETUP_AREA_LIGHT), index, light.shape)) + struct.pack(
        ">3i3H6i", *pos, *color, *edges[0], *edges[1])


def light_decode(buf: bytes) -> LightRec:
    buf = bytes(buf)
    # kind SETUP_LIGHT: a point, 20 bytes; SETUP_AREA_LIGHT: a shape and its edges, 45
    area = len(buf) > 0 and buf[0] == _setup_header(SETUP_AREA_LIGHT)
    _fixed_len(buf, AREA_LIGHT_REC_BYTES if area else LIGHT_REC_BYTES, "light record")
    if not area:
        _check_setup_header(buf, SETUP_LIGHT, "light")
    if buf[1] >= MAX_LIGHTS:
        raise _einval(f"light index {buf[1]}")
    if not area:
        vals = struct.unpack_from(">3i3H", buf, 2)
        return LightRec(index=buf[1], pos=vals[0:3], color=vals[3:6])
    vals = struct.unpack_from(">3i3H6i", buf, 3)
    edges = (tuple(vals[6:9]), tuple(vals[9:12]))
    _light_edges_ok(buf[2], edges)
    return LightRec(index=buf[1], pos=vals[0:3], color=vals[3:6], shape=buf[2], edges=edges)


def _lens_ok(radius: int, slope: int) -> None:
    if radius == 0 and slope == 0:
        return
    _int("lens_radius", radius, 1, LENS_RADIUS_MAX)
    _int("lens_slope", slope, 0, LENS_SLOPE_MAX)


def camera_encode(c: CameraRec) -> bytes:
    width = _int("width", c.width, 1, PIXEL_MAX)
    height = _int("height", c.height, 1, PIXEL_MAX)
    vecs = [_vec3(k, getattr(c, k), *S32) for k in ("eye", "forward", "right", "down")]
    _lens_ok(c.lens_radius, c.lens_slope)
    flat = (x for v in vecs for x in v)
    kind = SETUP_LENS_CAMERA if c.lens_radius else SETUP_CAMERA
    out = bytes((_setup_header(kind),)) + struct.pack(">HH12i", width, height, *flat)
    if c.lens_radius:
        out += struct.pack(">2i", c.lens_radius, c.lens_slope)
    return out


def camera_decode(buf: bytes) -> CameraRec:
    buf = bytes(buf)
    # kind SETUP_CAMERA: a pinhole, 53 bytes; SETUP_LENS_CAMERA: a lens, 61
    lens = len(buf) > 0 and buf[0] == _setup_header(SETUP_LENS_CAMERA)
    _fixed_len(buf, CAMERA_LENS_REC_BYTES if lens else CAMERA_REC_BYTES, "camera record")
    if not lens:
        _check_setup_header(buf, SETUP_CAMERA, "camera")
    vals = struct.unpack_from(">HH12i", buf, 1)
    width, height = vals[0], vals[1]
    if not 1 <= width <= PIXEL_MAX or not 1 <= height <= PIXEL_MAX:
        raise _einval(f"camera image {width}x{height}")
    radius = slope = 0
    if lens:
        radius, slope = struct.unpack_from(">2i", buf, CAMERA_REC_BYTES)
        if radius == 0:
            raise _einval("camera lens_radius=0 in a lens record")
        _lens_ok(radius, slope)
    return CameraRec(
        width=width,
        height=height,
        eye=vals[2:5],
        forward=vals[5:8],
        right=vals[8:11],
        down=vals[11:14],
        lens_radius=radius,
        lens_slope=slope,
    )


def _fog_fields_ok(density: int, thickness: int, up: Vec3) -> None:
    _int("density", density, 1, (1 << 31) - 1)
    _int("thickness", thickness, 0, FOG_THICKNESS_MAX)
    if thickness:
        _q14_vec("fog up", up)


def fog_encode(f: FogRec) -> bytes:
    color = _vec3("color", f.color, 0, 65535)
    up = _vec3("up", f.up, -32768, 32767)
    _int("base", f.base, -(1 << 30) + 1, (1 << 30) - 1)
    _fog_fields_ok(f.density, f.thickness, up)
    return bytes((_setup_header(SETUP_FOG),)) + struct.pack(
        ">3HIiI3h", *color, f.density, f.base, f.thickness, *up)


def fog_decode(buf: bytes) -> FogRec:
    buf = bytes(buf)
    _fixed_len(buf, FOG_REC_BYTES, "fog record")
    _check_setup_header(buf, SETUP_FOG, "fog")
    v = struct.unpack_from(">3HIiI3h", buf, 1)
    _int("base", v[4], -(1 << 30) + 1, (1 << 30) - 1)
    _fog_fields_ok(v[3], v[5], v[6:9])
    return FogRec(color=v[0:3], density=v[3], base=v[4], thickness=v[5], up=v[6:9])


_MOVABLE = {_setup_header(k) for k in (SETUP_SPHERE, SETUP_POLYGON, SETUP_CONE, SETUP_PATCH)}


def motion_encode(m: MotionRec) -> bytes:
    end = _vec3("end", m.end, 0, 65535)
    rec = bytes(m.rec)
    if not rec or rec[0] not in _MOVABLE:
        raise _einval("a motion wraps a sphere, polygon, cone or patch record")
    return bytes((_setup_header(SETUP_MOTION),)) + struct.pack(">3H", *end) + rec


def motion_decode(buf: bytes) -> MotionRec:
    buf = bytes(buf)
    if len(buf) < MOTION_HEAD_BYTES + 1:
        raise _eshort(f"motion record of {len(buf)} bytes")
    _check_setup_header(buf, SETUP_MOTION, "motion")
    if buf[MOTION_HEAD_BYTES] not in _MOVABLE:
        raise _einval("a motion wraps a sphere, polygon, cone or patch record")
    return MotionRec(end=struct.unpack_from(">3H", buf, 1), rec=buf[MOTION_HEAD_BYTES:])


def _cone_fields_ok(base: Vec3, base_radius: int, apex: Vec3, apex_radius: int) -> None:
    # The degenerate cones could never be hit: scene errors, like radius 0.
    if base == apex:
        raise _einval("cone base and apex are the same point")
    if base_radius == 0 and apex_radius == 0:
        raise _einval("cone radii both 0")


def cone_encode(c: ConeRec) -> bytes:
    sid = _int("id", c.id, 0, SURFACE_ID_MAX)
    material = _int("material", c.material, *U8)
    base = _vec3("base", c.base, *U16)
    base_radius = _int("base_radius", c.base_radius, *U16)
    apex = _vec3("apex", c.apex, *U16)
    apex_radius = _int("apex_radius", c.apex_radius, *U16)
    _cone_fields_ok(base, base_radius, apex, apex_radius)
    return (
        bytes((_setup_header(SETUP_CONE),))
        + sid.to_bytes(3, "big")
        + struct.pack(">B8H", material, *base, base_radius, *apex, apex_radius)
    )


def cone_decode(buf: bytes) -> ConeRec:
    buf = bytes(buf)
    _fixed_len(buf, CONE_REC_BYTES, "cone record")
    _check_setup_header(buf, SETUP_CONE, "cone")
    material, bx, by, bz, rb, ax, ay, az, ra = struct.unpack_from(">B8H", buf, 4)
    _cone_fields_ok((bx, by, bz), rb, (ax, ay, az), ra)
    return ConeRec(
        id=int.from_bytes(buf[1:4], "big"),
        material=material,
        base=(bx, by, bz),
        base_radius=rb,
        apex=(ax, ay, az),
        apex_radius=ra,
    )


def _patch_triple(name: str, v, lo: int, hi: int) -> list[int]:
    if not isinstance(v, (tuple, list)) or len(v) != PATCH_VERTS:
        raise _einval(f"{name} must be {PATCH_VERTS} (x, y, z) triples")
    return [c for x in v for c in _vec3(name, x, lo, hi)]


def patch_encode(p: PatchRec) -> bytes:
    sid = _int("id", p.id, 0, SURFACE_ID_MAX)
    material = _int("material", p.material, *U8)
    normal = _vec3("normal", p.normal, *S16)
    offset = _int("offset", p.offset, *S32)
    verts = _patch_triple("verts", p.verts, *U16)
    vnormals = _patch_triple("vnormals", p.vnormals, *S16)
    # the same check order as the C encoder: the plane normal, then each vertex normal
    _q14_vec("normal", normal)
    for i in range(PATCH_VERTS):
        _q14_vec(f"vertex normal {i}", tuple(vnormals[3 * i : 3 * i + 3]))
    return (
        bytes((_setup_header(SETUP_PATCH),))
        + sid.to_bytes(3, "big")
        + struct.pack(">B3hi", material, *normal, offset)
        + struct.pack(">9H", *verts)
        + struct.pack(">9h", *vnormals)
    )


def patch_decode(buf: bytes) -> PatchRec:
    buf = bytes(buf)
    _fixed_len(buf, PATCH_REC_BYTES, "patch record")
    _check_setup_header(buf, SETUP_PATCH, "patch")
    material, nx, ny, nz, offset = struct.unpack_from(">B3hi", buf, 4)
    _q14_vec("normal", (nx, ny, nz))
    verts = struct.unpack_from(">9H", buf, 15)
    vn = struct.unpack_from(">9h", buf, 33)
    for i in range(PATCH_VERTS):
        _q14_vec(f"vertex normal {i}", vn[3 * i : 3 * i + 3])
    return PatchRec(
        id=int.from_bytes(buf[1:4], "big"),
        material=material,
        normal=(nx, ny, nz),
        offset=offset,
        verts=tuple(tuple(verts[i : i + 3]) for i in range(0, 9, 3)),
        vnormals=tuple(tuple(vn[i : i + 3]) for i in range(0, 9, 3)),
    )
