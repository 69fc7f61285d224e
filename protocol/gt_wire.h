/*
 * gt_wire.h - every byte that crosses a link between nodes, or carries
 * the scene from the host into the array.
 *
 * Plain C99, no allocation, no platform knowledge. All multi-byte fields
 * are big-endian (the 68000's order) and are built with shifts, never by
 * copying structs. docs/protocol.md documents every field and lists the
 * test vectors (protocol/vectors/, one .hex file per group) that
 * tests/unit/test_wire.c and protocol/python both reproduce.
 *
 * Error convention (whole tree): functions return int, 0 on success and a
 * negative GT_E* code on failure.
 */
#ifndef GT_WIRE_H
#define GT_WIRE_H

#include <stddef.h>
#include <stdint.h>

/* ---- error codes (shared by firmware, protocol, sim and host) ---- */
enum {
  GT_OK = 0,
  GT_EINVAL = -1, /* malformed bytes, out-of-range field, invalid configuration */
  GT_ESHORT = -2, /* buffer too small / truncated input */
  GT_ENOMEM = -3, /* out of memory: a node's arena, or the host's own */
  GT_EFULL = -4,  /* mailbox has no room (not an error: retry later) */
  GT_ESTATE = -5, /* message not valid in the current state */
  /* a feature the node's firmware was built without (firmware/gt_opt.h) */
  GT_ENOTSUP = -6,
  GT_ESYS = -7,  /* host only: a system call failed (pipe, fork, exec, a device) */
  GT_EFAIL = -8, /* host only: a file, process, line, node or library call failed */
};

/* Big-endian field access, shared by every codec in the tree. */
void gt_put_u16(uint8_t *p, uint16_t v);
void gt_put_u32(uint8_t *p, uint32_t v);
uint16_t gt_get_u16(const uint8_t *p);
uint32_t gt_get_u32(const uint8_t *p);

/* ---- packet type: top two bits of byte 0 of every link packet ---- */
enum {
  GT_PKT_RAY = 1,    /* 20-byte ray packet */
  GT_PKT_RETURN = 2, /* 10-byte return packet */
  GT_PKT_SETUP = 3,  /* scene set-up record (variable length) */
};

/* ray kinds (2 bits) */
enum {
  GT_RAY_PRIMARY = 0,
  GT_RAY_SHADOW = 1,
  GT_RAY_REFLECTED = 2,
  GT_RAY_REFRACTED = 3,
};

/* ray routing state (2 bits) */
enum {
  GT_ROUTE_TRACE = 0,     /* the ray is in (or entering) the receiving node's volume */
  GT_ROUTE_TO_ORIGIN = 1, /* primary ray on its way from the pixel's home node
                             to the node whose volume holds its origin */
  GT_ROUTE_TRANSIT = 2,   /* the ray crossed a volume edge or corner; the
                             receiving node is only a hop on the way */
};

#define GT_RAY_PACKET_BYTES 20
#define GT_RETURN_PACKET_BYTES 10
#define GT_PIXEL_MAX 4096 /* pixel coordinates are 12-bit */
#define GT_DIR_ONE 16384  /* direction components are Q1.14 */
#define GT_RET_ONE 4096   /* return intensities: 1.0 == 4096 (Q4.12) */
#define GT_MAX_LIGHTS 16  /* light index is 4 bits */
#define GT_MAX_DEPTH 15   /* depth is 4 bits */

/* Decoded ray packet (fixed-point build). */
typedef struct {
  uint8_t kind;         /* GT_RAY_* */
  uint8_t depth;        /* 1 for eye rays; children are parent + 1 */
  uint8_t light;        /* shadow rays: index of the light they aim at */
  uint8_t route;        /* GT_ROUTE_* */
  uint16_t px, py;      /* home pixel, each < GT_PIXEL_MAX */
  uint16_t origin[3];   /* where the ray starts, array units (cube = 65536) */
  int16_t dir[3];       /* unit direction, Q1.14, each in [-16384, 16384], not all 0 */
  uint8_t intensity[3]; /* weight (traced rays) or carried light (shadow
                           rays), 255 == 1.0 */
} gt_ray_packet;

/* Decoded return packet. */
typedef struct {
  uint16_t px, py;       /* home pixel */
  uint16_t intensity[3]; /* light to add into the pixel, GT_RET_ONE == 1.0 */
} gt_return_packet;

/* Returns the packet type (GT_PKT_*) from byte 0 of an encoded packet:
 * GT_ESHORT if len is 0, GT_EINVAL for type 0. Looks at byte 0 only, so a
 * known type says nothing about whether the rest of the packet is valid. */
int gt_wire_packet_type(const uint8_t *buf, size_t len);

/* Every encoder returns the number of bytes written (> 0) or a negative
 * GT_E* code: GT_EINVAL if a field is out of range (the same checks the
 * decoder makes), GT_ESHORT if cap is too small (set-up records only: the
 * ray and return encoders write a fixed-size array and take no cap). The
 * fields are checked before cap, so a bad field is GT_EINVAL even when cap
 * is also too small; a failed encode writes nothing.
 * Every decoder returns GT_OK or a negative code and never reads past len.
 * It checks the length first: shorter than the packet is GT_ESHORT (it may
 * still be arriving), longer (fixed-size packets) is GT_EINVAL, whatever
 * the bytes hold. A failed decode leaves its output untouched.
 * NULL pointers give GT_EINVAL. */
int gt_ray_encode(const gt_ray_packet *ray, uint8_t out[GT_RAY_PACKET_BYTES]);
/* Decode; len must be GT_RAY_PACKET_BYTES (shorter: GT_ESHORT, longer:
 * GT_EINVAL). Rejects (GT_EINVAL) wrong type bits, a nonzero spare field,
 * route 3, direction components outside [-16384,16384], the zero
 * direction. Pixel >= 4096 is impossible in 12 bits so not checked. The
 * encoder also rejects kind > 3, depth > 15, light > 15 and px or py >=
 * 4096. */
int gt_ray_decode(const uint8_t *buf, size_t len, gt_ray_packet *ray);

/* The encoder rejects px or py >= 4096; the decoder rejects wrong type
 * bits or nonzero bits 5-0 of byte 0. */
int gt_return_encode(const gt_return_packet *ret, uint8_t out[GT_RETURN_PACKET_BYTES]);
int gt_return_decode(const uint8_t *buf, size_t len, gt_return_packet *ret);

/* ---- scene set-up records ----
 * Byte 0: type GT_PKT_SETUP in bits 7-6, record kind in bits 5-0. Each
 * decoder rejects (GT_EINVAL) other type bits or a kind other than its
 * own. */
enum {
  GT_SETUP_SPHERE = 1,
  GT_SETUP_POLYGON = 2,
  GT_SETUP_MATERIAL = 3,
  GT_SETUP_LIGHT = 4,
  GT_SETUP_CAMERA = 5,
  GT_SETUP_CONE = 6,
  GT_SETUP_PATCH = 7,
  GT_SETUP_LENS_CAMERA = 8,    /* a camera with a thin lens (gt_camera_rec) */
  GT_SETUP_FOG = 9,            /* Perlin's fog or layered mist (gt_fog_rec) */
  GT_SETUP_MOTION = 10,        /* a surface that moves over the shutter (gt_motion_rec) */
  GT_SETUP_AREA_LIGHT = 12,    /* a spherical or parallelogram light (gt_light_rec) */
  GT_SETUP_LOBE_MATERIAL = 13, /* a material with gloss or translucency (gt_material_rec) */
};

#define GT_POLY_MAX_VERTS 255
#define GT_SURFACE_ID_MAX 0xFFFFFFu /* surface ids are 24-bit */
#define GT_MAX_MATERIALS 256

typedef struct {
  uint32_t id;        /* global surface id, < 2^24 (the encoder rejects
                         larger); ties between equal hits go to the lower id */
  uint8_t material;   /* index into the material table */
  uint16_t center[3]; /* array units */
  uint16_t radius;    /* array units, > 0 */
} gt_sphere_rec;      /* wire: 1+3+1+6+2 = 13 bytes */

typedef struct {
  uint32_t id;        /* < 2^24, as for spheres */
  uint8_t material;   /* index into the material table */
  uint16_t end[2][4]; /* [0] the base, [1] the apex: x, y, z and radius,
                         array units; base != apex (the axis has a length),
                         and not both radii 0 (it could never be hit) */
} gt_cone_rec;        /* wire: 1+3+1+8+8 = 21 bytes; open (no end caps) */
#define GT_CONE_BASE 0
#define GT_CONE_APEX 1
#define GT_CONE_RADIUS 3 /* end[k][GT_CONE_RADIUS] */

typedef struct {
  uint32_t id;
  uint8_t material;
  uint8_t nverts;       /* 3..255 */
  int16_t normal[3];    /* unit plane normal, Q1.14, each in
                           [-16384,16384], not all 0 */
  int32_t offset;       /* plane: normal . p == offset, in array units * 2^14 */
  uint16_t (*verts)[3]; /* nverts vertices in array units; a caller-owned
                           array (decode fills it, up to maxverts) */
} gt_polygon_rec;       /* wire: 16 + 6*nverts bytes */

/* A smooth-shaded triangle (NFF 'pp'): a polygon record of 3 vertices
 * without the vertex count, plus a unit normal per vertex. */
#define GT_PATCH_VERTS 3
typedef struct {
  uint32_t id;           /* < 2^24, as for spheres */
  uint8_t material;      /* index into the material table */
  int16_t normal[3];     /* unit plane normal, Q1.14, as for polygons */
  int32_t offset;        /* plane offset, as for polygons */
  uint16_t verts[3][3];  /* array units */
  int16_t vnormal[3][3]; /* unit vertex normals, Q1.14, each component in
                            [-16384,16384], none the zero vector */
} gt_patch_rec;          /* wire: 1+3+1+6+4+18+18 = 51 bytes */

typedef struct {
  uint8_t index;
  uint16_t color[3];  /* Q1.15 unsigned: 32768 == 1.0 (any u16 accepted) */
  uint16_t kd, ks, t; /* diffuse, specular, transmission, Q1.15 */
  uint16_t shine;     /* Phong exponent, integer */
  uint16_t ior;       /* index of refraction, Q4.12 (4096 == 1.0), > 0 */
  /* Cook's gloss and translucency (docs/sampling.md, "Gloss and
   * translucency"): the Phong exponents of the lobes that reflected and
   * refracted rays are spread over, 0 for a mirror and clear glass. Both 0:
   * the 18-byte record as before; else the lobe record (kind
   * GT_SETUP_LOBE_MATERIAL), 22 bytes, the two exponents appended. */
  uint16_t gloss, translucency;
} gt_material_rec; /* wire: 1+1+6+6+2+2 = 18 bytes, or 22 with the lobes */

/* Light shapes: a point (the 20-byte LIGHT record) or an area light
 * (the 45-byte AREA_LIGHT record), whose shadow rays each aim at a point
 * of it (docs/sampling.md, "Area lights"). */
enum { GT_LIGHT_POINT = 0, GT_LIGHT_SPHERE = 1, GT_LIGHT_PARALLELOGRAM = 2 };
/* |edge component| and sphere radius: below 2^15 array units (half the
 * cube's width), so that a node places a point of the light with 16 x
 * 16-bit products */
#define GT_AREA_EDGE_MAX 32767

typedef struct {
  uint8_t index;     /* < GT_MAX_LIGHTS */
  int32_t pos[3];    /* array units; may lie outside the cube; a sphere's
                        centre, a parallelogram's corner */
  uint16_t color[3]; /* Q1.15 */
  uint8_t shape;     /* GT_LIGHT_*: 0 for the point light's record */
  /* a sphere: edge[0] = (radius, 0, 0), radius 1..GT_AREA_EDGE_MAX, and
   * edge[1] = 0; a parallelogram: pos + u edge[0] + v edge[1], u, v in
   * [0, 1], neither edge 0, components within +-GT_AREA_EDGE_MAX */
  int32_t edge[2][3];
} gt_light_rec; /* wire: 1+1+12+6 = 20 bytes; an area light 1+1+1+12+6+24 = 45 */

typedef struct {
  uint16_t width, height; /* 1..4096 */
  int32_t eye[3];         /* array units; may lie outside the cube */
  /* eye ray through pixel (i, j) has direction
   *   forward + (2i + 1 - width) * right + (2j + 1 - height) * down
   * (unnormalised; the node normalises it to Q1.14). */
  int32_t forward[3], right[3], down[3];
  /* Depth of field (docs/protocol.md, "The lens"): 0 and 0 for a pinhole
   * camera, whose record is 53 bytes as before; a thin lens appends both
   * (61 bytes, kind GT_SETUP_LENS_CAMERA). lens_radius (array units, 1..2^24) is the lens disc's
   * radius in the plane of the array's x and y axes through the eye;
   * lens_slope (0..2^30, the units of forward, whose length is 2^28 on the
   * host's cameras) is lens_radius * |forward| / focus: what a lens point
   * (x, y) in [-1, 1] takes off the eye ray's direction so that every lens
   * point looks at the same point of the focal plane. The lens record has
   * its own kind (GT_SETUP_LENS_CAMERA), so that each kind keeps one
   * length and a record one byte short is still arriving (GT_ESHORT). */
  int32_t lens_radius, lens_slope;
} gt_camera_rec; /* wire: 1+2+2+12*4 = 53 bytes, or 61 with the lens */

/* Perlin's fog (docs/sampling.md, "Fog"): the atmosphere the camera looks
 * through, sent in a CAMERA host message after the camera record. A ray
 * segment of length L (array units) keeps 2^-(D/2^16) of its light, D the
 * segment's optical depth times log2(e) in Q16: D = L density / 2^16 for
 * constant fog (thickness 0), and with a layer the same over the mean
 * relative density of the segment (1 below base, falling linearly to 0 at
 * base + thickness, heights h = p . up / 2^14 in array units). */
typedef struct {
  uint16_t color[3];  /* Q1.15, the fog's light */
  uint32_t density;   /* 1..2^31 - 1: sigma log2(e), 2^-32 per array unit */
  int32_t base;       /* the layer's top of full density, array units of height, |.| < 2^30 */
  uint32_t thickness; /* 0: constant fog; else 1..2^17 array units of height */
  int16_t up[3];      /* Q1.14 unit vector of height (for a layer) */
} gt_fog_rec;         /* wire: 1+6+4+4+4+6 = 25 bytes */

/* Motion blur (docs/sampling.md, "Motion blur"): a surface record that
 * moves over the shutter, wrapped: the point its reference point (a
 * sphere's centre, a cone's base, a polygon's or patch's first vertex)
 * reaches at t = 1, then the surface's own record as it is at t = 0. At
 * instant t in [0, 1) the surface has moved t times the difference,
 * linearly. Only moving surfaces are wrapped: a scene without motion sends
 * no such record. */
typedef struct {
  uint16_t end[3];    /* array units */
  const uint8_t *rec; /* the surface's record (decode: inside buf) */
  size_t rec_len;
} gt_motion_rec; /* wire: 1+6 = 7 bytes, then the record */

/* 16 + 6*nverts; 0 for nverts > GT_POLY_MAX_VERTS, which cannot be sent. */
size_t gt_polygon_rec_bytes(unsigned nverts);

int gt_sphere_encode(const gt_sphere_rec *s, uint8_t *out, size_t cap);
int gt_sphere_decode(const uint8_t *buf, size_t len, gt_sphere_rec *s);
int gt_polygon_encode(const gt_polygon_rec *p, uint8_t *out, size_t cap);
/* Decode into p; p->verts must point at room for maxverts vertices.
 * Returns GT_OK; GT_ESHORT if len < 16 or len < 16 + 6*nverts; GT_EINVAL
 * for a bad header byte, nverts < 3, len > 16 + 6*nverts, nverts >
 * maxverts, or a normal component outside [-16384,16384] or the zero
 * normal (checked in that order). The encoder rejects id >= 2^24, nverts
 * < 3, a bad normal and a NULL verts. */
int gt_polygon_decode(const uint8_t *buf, size_t len, gt_polygon_rec *p, unsigned maxverts);
int gt_material_encode(const gt_material_rec *m, uint8_t *out, size_t cap);
int gt_material_decode(const uint8_t *buf, size_t len, gt_material_rec *m);
int gt_light_encode(const gt_light_rec *l, uint8_t *out, size_t cap);
int gt_light_decode(const uint8_t *buf, size_t len, gt_light_rec *l);
int gt_camera_encode(const gt_camera_rec *c, uint8_t *out, size_t cap);
int gt_camera_decode(const uint8_t *buf, size_t len, gt_camera_rec *c);
/* Both reject (GT_EINVAL) density 0 or >= 2^31, thickness > 2^17, a base
 * outside (-2^30, 2^30) (heights are 32-bit on the node), and for
 * a layer an up with a component outside [-16384, 16384] or the zero
 * vector (a constant fog's base and up are carried, and not used). */
int gt_fog_encode(const gt_fog_rec *f, uint8_t *out, size_t cap);
int gt_fog_decode(const uint8_t *buf, size_t len, gt_fog_rec *f);
/* Both reject (GT_EINVAL) a record inside that is not a sphere, polygon,
 * cone or patch by its byte 0 (its own decoder judges the rest), and a
 * NULL record; the decoder gives GT_ESHORT below 8 bytes. */
int gt_motion_encode(const gt_motion_rec *m, uint8_t *out, size_t cap);
int gt_motion_decode(const uint8_t *buf, size_t len, gt_motion_rec *m);
/* The decoder rejects (GT_EINVAL) base == apex and two zero radii; the
 * encoder also id >= 2^24. */
int gt_cone_encode(const gt_cone_rec *c, uint8_t *out, size_t cap);
int gt_cone_decode(const uint8_t *buf, size_t len, gt_cone_rec *c);
/* Both reject (GT_EINVAL) a plane or vertex normal with a component outside
 * [-16384,16384] or the zero vector; the encoder also id >= 2^24. */
int gt_patch_encode(const gt_patch_rec *p, uint8_t *out, size_t cap);
int gt_patch_decode(const uint8_t *buf, size_t len, gt_patch_rec *p);

/* Record sizes on the wire (fixed kinds). */
#define GT_SPHERE_REC_BYTES 13
#define GT_MATERIAL_REC_BYTES 18
#define GT_LIGHT_REC_BYTES 20
#define GT_AREA_LIGHT_REC_BYTES 45
#define GT_LOBE_MATERIAL_REC_BYTES 22
#define GT_CAMERA_REC_BYTES 53
#define GT_CAMERA_LENS_REC_BYTES 61  /* with lens_radius and lens_slope */
#define GT_LENS_RADIUS_MAX 16777216  /* 2^24 array units: 256 cube widths */
#define GT_LENS_SLOPE_MAX 1073741824 /* 2^30 */
#define GT_FOG_REC_BYTES 25
#define GT_FOG_THICKNESS_MAX 131072u /* 2^17 array units: two cube widths */
#define GT_MOTION_HEAD_BYTES 7       /* before the surface's record */
#define GT_CONE_REC_BYTES 21
#define GT_PATCH_REC_BYTES 51

#endif
