/*
 * gt_wire.c - the link wire codec declared in gt_wire.h; docs/protocol.md
 * has the byte tables this file implements.
 *
 * This file is compiled into the node firmware with -mgeneral-regs-only
 * and without libc, so it uses integer arithmetic only, builds every
 * multi-byte field with shifts in big-endian order (copying a struct would
 * bake in the compiler's byte order and padding, which differ between the
 * 68000 and the host), and never assigns whole structs (a large struct
 * copy may be compiled into a memcpy call the firmware does not link).
 *
 * Decoders check the length first, then validate every field straight
 * from the buffer, and only then write the caller's struct: a rejected
 * packet leaves the output untouched, so a node can decode into its live
 * state. Encoders make the decoder's checks before writing anything, so
 * every byte string an encoder produces decodes, and every byte string a
 * decoder accepts re-encodes to the same bytes (tests/unit/test_wire.c
 * checks both directions).
 */
#include "gt_wire.h"

/* C99 has no _Static_assert: a negative array size stops the build. */
#define GT_STATIC_ASSERT(cond, name) typedef char gt_static_assert_##name[(cond) ? 1 : -1]

/* ---- byte layouts ----
 * Each offset is the previous one plus the previous field's width, so the
 * asserts check both that the fields sum to the size gt_wire.h promises
 * and that the offsets are the ones docs/protocol.md lists. */
enum {
  L_RAY_HDR0 = 0,                      /* type, kind, depth */
  L_RAY_HDR1 = L_RAY_HDR0 + 1,         /* light, route, spare */
  L_RAY_PIXEL = L_RAY_HDR1 + 1,        /* (px << 12) | py, 24 bits */
  L_RAY_ORIGIN = L_RAY_PIXEL + 3,      /* 3 x u16 */
  L_RAY_DIR = L_RAY_ORIGIN + 3 * 2,    /* 3 x s16 */
  L_RAY_INTENSITY = L_RAY_DIR + 3 * 2, /* 3 x u8 */
  L_RAY_END = L_RAY_INTENSITY + 3 * 1
};
GT_STATIC_ASSERT(L_RAY_END == GT_RAY_PACKET_BYTES, ray_size);
GT_STATIC_ASSERT(L_RAY_ORIGIN == 5 && L_RAY_DIR == 11 && L_RAY_INTENSITY == 17, ray_offsets);

enum {
  L_RET_HDR = 0,                     /* type; bits 5-0 zero */
  L_RET_PIXEL = L_RET_HDR + 1,       /* (px << 12) | py, 24 bits */
  L_RET_INTENSITY = L_RET_PIXEL + 3, /* 3 x u16 */
  L_RET_END = L_RET_INTENSITY + 3 * 2
};
GT_STATIC_ASSERT(L_RET_END == GT_RETURN_PACKET_BYTES, return_size);
GT_STATIC_ASSERT(L_RET_INTENSITY == 4, return_offsets);

enum {
  L_SPH_HDR = 0,
  L_SPH_ID = L_SPH_HDR + 1,            /* 24 bits */
  L_SPH_MATERIAL = L_SPH_ID + 3,       /* u8 */
  L_SPH_CENTER = L_SPH_MATERIAL + 1,   /* 3 x u16 */
  L_SPH_RADIUS = L_SPH_CENTER + 3 * 2, /* u16 */
  L_SPH_END = L_SPH_RADIUS + 2
};
GT_STATIC_ASSERT(L_SPH_END == GT_SPHERE_REC_BYTES, sphere_size);
GT_STATIC_ASSERT(L_SPH_CENTER == 5 && L_SPH_RADIUS == 11, sphere_offsets);

enum {
  L_POLY_HDR = 0,
  L_POLY_ID = L_POLY_HDR + 1,            /* 24 bits */
  L_POLY_MATERIAL = L_POLY_ID + 3,       /* u8 */
  L_POLY_NVERTS = L_POLY_MATERIAL + 1,   /* u8 */
  L_POLY_NORMAL = L_POLY_NVERTS + 1,     /* 3 x s16 */
  L_POLY_OFFSET = L_POLY_NORMAL + 3 * 2, /* s32 */
  L_POLY_VERTS = L_POLY_OFFSET + 4,      /* nverts x 3 x u16 */
  L_POLY_VERT_BYTES = 3 * 2
};
GT_STATIC_ASSERT(L_POLY_NORMAL == 6 && L_POLY_OFFSET == 12 && L_POLY_VERTS == 16, polygon_offsets);
/* Encoders return int, which is 16 bits on some 68000 compilers: the
 * largest polygon record must still fit. */
GT_STATIC_ASSERT(L_POLY_VERTS + L_POLY_VERT_BYTES * GT_POLY_MAX_VERTS <= 32767,
                 polygon_max_fits_int);
/* nverts is one byte on the wire. */
GT_STATIC_ASSERT(GT_POLY_MAX_VERTS == 255, polygon_nverts_byte);

enum {
  L_PATCH_HDR = 0,
  L_PATCH_ID = L_PATCH_HDR + 1,                 /* 24 bits */
  L_PATCH_MATERIAL = L_PATCH_ID + 3,            /* u8 */
  L_PATCH_NORMAL = L_PATCH_MATERIAL + 1,        /* 3 x s16 */
  L_PATCH_OFFSET = L_PATCH_NORMAL + 3 * 2,      /* s32 */
  L_PATCH_VERTS = L_PATCH_OFFSET + 4,           /* 3 x 3 x u16 */
  L_PATCH_VNORMALS = L_PATCH_VERTS + 3 * 3 * 2, /* 3 x 3 x s16 */
  L_PATCH_END = L_PATCH_VNORMALS + 3 * 3 * 2
};
GT_STATIC_ASSERT(L_PATCH_END == GT_PATCH_REC_BYTES, patch_size);
GT_STATIC_ASSERT(L_PATCH_NORMAL == 5 && L_PATCH_OFFSET == 11 && L_PATCH_VERTS == 15 &&
                     L_PATCH_VNORMALS == 33,
                 patch_offsets);

enum {
  L_MAT_HDR = 0,
  L_MAT_INDEX = L_MAT_HDR + 1,    /* u8 */
  L_MAT_COLOR = L_MAT_INDEX + 1,  /* 3 x u16 */
  L_MAT_KD = L_MAT_COLOR + 3 * 2, /* u16 each from here on */
  L_MAT_KS = L_MAT_KD + 2,
  L_MAT_T = L_MAT_KS + 2,
  L_MAT_SHINE = L_MAT_T + 2,
  L_MAT_IOR = L_MAT_SHINE + 2,
  L_MAT_END = L_MAT_IOR + 2
};
GT_STATIC_ASSERT(L_MAT_END == GT_MATERIAL_REC_BYTES, material_size);
GT_STATIC_ASSERT(L_MAT_KD == 8 && L_MAT_IOR == 16, material_offsets);
/* The material index byte must be able to name every table entry. */
GT_STATIC_ASSERT(GT_MAX_MATERIALS == 256, material_index_byte);

enum {
  L_LIGHT_HDR = 0,
  L_LIGHT_INDEX = L_LIGHT_HDR + 1,     /* u8, < GT_MAX_LIGHTS */
  L_LIGHT_POS = L_LIGHT_INDEX + 1,     /* 3 x s32 */
  L_LIGHT_COLOR = L_LIGHT_POS + 3 * 4, /* 3 x u16 */
  L_LIGHT_END = L_LIGHT_COLOR + 3 * 2
};
GT_STATIC_ASSERT(L_LIGHT_END == GT_LIGHT_REC_BYTES, light_size);
enum {
  L_ALIGHT_SHAPE = L_LIGHT_INDEX + 1,      /* u8, GT_LIGHT_SPHERE or _PARALLELOGRAM */
  L_ALIGHT_POS = L_ALIGHT_SHAPE + 1,       /* 3 x s32 */
  L_ALIGHT_COLOR = L_ALIGHT_POS + 3 * 4,   /* 3 x u16 */
  L_ALIGHT_EDGES = L_ALIGHT_COLOR + 3 * 2, /* 2 x 3 x s32 */
  L_ALIGHT_END = L_ALIGHT_EDGES + 6 * 4
};
GT_STATIC_ASSERT(L_ALIGHT_END == GT_AREA_LIGHT_REC_BYTES, area_light_size);
enum {
  L_MAT_GLOSS = L_MAT_END,
  L_MAT_TRANSLUCENCY = L_MAT_GLOSS + 2,
  L_MAT_LOBE_END = L_MAT_TRANSLUCENCY + 2
};
GT_STATIC_ASSERT(L_MAT_LOBE_END == GT_LOBE_MATERIAL_REC_BYTES, lobe_material_size);
GT_STATIC_ASSERT(L_LIGHT_COLOR == 14, light_offsets);
/* A shadow ray names its light in 4 bits of ray byte 1. */
GT_STATIC_ASSERT(GT_MAX_LIGHTS == 16, light_index_nibble);

enum {
  L_CAM_HDR = 0,
  L_CAM_WIDTH = L_CAM_HDR + 1,         /* u16 */
  L_CAM_HEIGHT = L_CAM_WIDTH + 2,      /* u16 */
  L_CAM_EYE = L_CAM_HEIGHT + 2,        /* 3 x s32 */
  L_CAM_FORWARD = L_CAM_EYE + 3 * 4,   /* 3 x s32 */
  L_CAM_RIGHT = L_CAM_FORWARD + 3 * 4, /* 3 x s32 */
  L_CAM_DOWN = L_CAM_RIGHT + 3 * 4,    /* 3 x s32 */
  L_CAM_END = L_CAM_DOWN + 3 * 4,
  L_CAM_LENS_RADIUS = L_CAM_END,            /* s32, 1..2^24 (the lens record only) */
  L_CAM_LENS_SLOPE = L_CAM_LENS_RADIUS + 4, /* s32, 0..2^30 */
  L_CAM_LENS_END = L_CAM_LENS_SLOPE + 4
};
GT_STATIC_ASSERT(L_CAM_END == GT_CAMERA_REC_BYTES, camera_size);
GT_STATIC_ASSERT(L_CAM_LENS_END == GT_CAMERA_LENS_REC_BYTES, camera_lens_size);
GT_STATIC_ASSERT(L_CAM_EYE == 5 && L_CAM_FORWARD == 17 && L_CAM_RIGHT == 29 && L_CAM_DOWN == 41,
                 camera_offsets);

enum {
  L_FOG_HDR = 0,
  L_FOG_COLOR = L_FOG_HDR + 1,         /* 3 x u16, Q1.15 */
  L_FOG_DENSITY = L_FOG_COLOR + 3 * 2, /* u32 */
  L_FOG_BASE = L_FOG_DENSITY + 4,      /* s32 */
  L_FOG_THICKNESS = L_FOG_BASE + 4,    /* u32 */
  L_FOG_UP = L_FOG_THICKNESS + 4,      /* 3 x s16, Q1.14 */
  L_FOG_END = L_FOG_UP + 3 * 2
};
GT_STATIC_ASSERT(L_FOG_END == GT_FOG_REC_BYTES, fog_size);

enum {
  L_MOT_HDR = 0,
  L_MOT_END = L_MOT_HDR + 1, /* 3 x u16, array units */
  L_MOT_REC = L_MOT_END + 3 * 2
};
GT_STATIC_ASSERT(L_MOT_REC == GT_MOTION_HEAD_BYTES, motion_head);

enum {
  L_CONE_HDR = 0,
  L_CONE_ID = L_CONE_HDR + 1,               /* 24 bits */
  L_CONE_MATERIAL = L_CONE_ID + 3,          /* u8 */
  L_CONE_BASE = L_CONE_MATERIAL + 1,        /* 3 x u16 */
  L_CONE_BASE_RADIUS = L_CONE_BASE + 3 * 2, /* u16 */
  L_CONE_APEX = L_CONE_BASE_RADIUS + 2,     /* 3 x u16 */
  L_CONE_APEX_RADIUS = L_CONE_APEX + 3 * 2, /* u16 */
  L_CONE_END = L_CONE_APEX_RADIUS + 2
};
GT_STATIC_ASSERT(L_CONE_END == GT_CONE_REC_BYTES, cone_size);
GT_STATIC_ASSERT(L_CONE_BASE == 5 && L_CONE_BASE_RADIUS == 11 && L_CONE_APEX == 13 &&
                     L_CONE_APEX_RADIUS == 19,
                 cone_offsets);

/* Pixel coordinates are packed as two 12-bit halves of a 24-bit field. */
GT_STATIC_ASSERT(GT_PIXEL_MAX == 1 << 12, pixel_12_bits);
GT_STATIC_ASSERT(GT_MAX_DEPTH == 15, depth_nibble);

/* ---- big-endian field access ----
 * Bytes are widened to uint32_t before shifting: on the host a uint8_t
 * promotes to (signed) int and 0xff << 24 would overflow it, and some
 * 68000 compilers have a 16-bit int. */
void gt_put_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v >> 8);
  p[1] = (uint8_t)v;
}

static void put_u24(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v >> 16);
  p[1] = (uint8_t)(v >> 8);
  p[2] = (uint8_t)v;
}

void gt_put_u32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v >> 24);
  p[1] = (uint8_t)(v >> 16);
  p[2] = (uint8_t)(v >> 8);
  p[3] = (uint8_t)v;
}

/* Converting a negative value to unsigned is defined (modulo 2^N) in C,
 * so these produce two's complement on any host. */
static void put_s16(uint8_t *p, int16_t v) {
  gt_put_u16(p, (uint16_t)v);
}
static void put_s32(uint8_t *p, int32_t v) {
  gt_put_u32(p, (uint32_t)v);
}

uint16_t gt_get_u16(const uint8_t *p) {
  return (uint16_t)(((uint32_t)p[0] << 8) | (uint32_t)p[1]);
}

static uint32_t get_u24(const uint8_t *p) {
  return ((uint32_t)p[0] << 16) | ((uint32_t)p[1] << 8) | (uint32_t)p[2];
}

uint32_t gt_get_u32(const uint8_t *p) {
  return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | (uint32_t)p[3];
}

/* The reverse conversion (unsigned to signed, out of range) is
 * implementation-defined, so the sign is applied arithmetically. */
static int16_t get_s16(const uint8_t *p) {
  uint16_t u = gt_get_u16(p);
  return (int16_t)((u & 0x8000u) ? (int32_t)u - (int32_t)65536 : (int32_t)u);
}

static int32_t get_s32(const uint8_t *p) {
  uint32_t u = gt_get_u32(p);
  /* ~u < 2^31 when the sign bit is set, so the cast is in range; -x - 1
   * reaches INT32_MIN without overflowing. */
  return (u & 0x80000000u) ? -(int32_t)~u - 1 : (int32_t)u;
}

/* ---- shared checks ---- */

/* A Q1.14 unit vector: each component within +-1.0, and not the zero
 * vector, which has no direction to trace along. The length itself is not
 * checked: rounding makes exact unit length unattainable. */
static int q14_vec_ok(int16_t x, int16_t y, int16_t z) {
  if (x < -GT_DIR_ONE || x > GT_DIR_ONE || y < -GT_DIR_ONE || y > GT_DIR_ONE || z < -GT_DIR_ONE ||
      z > GT_DIR_ONE)
    return 0;
  return x != 0 || y != 0 || z != 0;
}

static int q14_vec_ok_at(const uint8_t *p) {
  return q14_vec_ok(get_s16(p), get_s16(p + 2), get_s16(p + 4));
}

/* Fixed-size decoders: a short buffer may be a packet still arriving
 * (GT_ESHORT), a long one is a framing error (GT_EINVAL). */
static int fixed_len(size_t len, size_t want) {
  if (len < want)
    return GT_ESHORT;
  if (len > want)
    return GT_EINVAL;
  return GT_OK;
}

static uint8_t setup_header(unsigned kind) {
  return (uint8_t)((GT_PKT_SETUP << 6) | kind);
}

static uint32_t pack_pixel(uint16_t px, uint16_t py) {
  return ((uint32_t)px << 12) | (uint32_t)py;
}

/* ---- packet type ---- */

int gt_wire_packet_type(const uint8_t *buf, size_t len) {
  unsigned type;
  if (len == 0)
    return GT_ESHORT;
  if (buf == NULL)
    return GT_EINVAL;
  type = (unsigned)buf[0] >> 6;
  /* Type 0 is never sent, so a zeroed or idle link reads as an error. */
  if (type == GT_PKT_RAY || type == GT_PKT_RETURN || type == GT_PKT_SETUP)
    return (int)type;
  return GT_EINVAL;
}

/* ---- ray packet ---- */

int gt_ray_encode(const gt_ray_packet *ray, uint8_t out[GT_RAY_PACKET_BYTES]) {
  int i;
  if (ray == NULL || out == NULL)
    return GT_EINVAL;
  if (ray->kind > GT_RAY_REFRACTED || ray->depth > GT_MAX_DEPTH || ray->light >= GT_MAX_LIGHTS ||
      ray->route > GT_ROUTE_TRANSIT || ray->px >= GT_PIXEL_MAX || ray->py >= GT_PIXEL_MAX ||
      !q14_vec_ok(ray->dir[0], ray->dir[1], ray->dir[2]))
    return GT_EINVAL;
  out[L_RAY_HDR0] = (uint8_t)((GT_PKT_RAY << 6) | (ray->kind << 4) | ray->depth);
  /* bits 1-0 are spare and always sent as 0 */
  out[L_RAY_HDR1] = (uint8_t)((ray->light << 4) | (ray->route << 2));
  put_u24(out + L_RAY_PIXEL, pack_pixel(ray->px, ray->py));
  for (i = 0; i < 3; i++) {
    gt_put_u16(out + L_RAY_ORIGIN + 2 * i, ray->origin[i]);
    put_s16(out + L_RAY_DIR + 2 * i, ray->dir[i]);
    out[L_RAY_INTENSITY + i] = ray->intensity[i];
  }
  return GT_RAY_PACKET_BYTES;
}

int gt_ray_decode(const uint8_t *buf, size_t len, gt_ray_packet *ray) {
  int i, rc;
  uint32_t pixel;
  if (buf == NULL || ray == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_RAY_PACKET_BYTES)) != GT_OK)
    return rc;
  if (buf[L_RAY_HDR0] >> 6 != GT_PKT_RAY)
    return GT_EINVAL;
  /* The spare bits must be 0 so a future use of them cannot be
   * misread by old firmware. */
  if (buf[L_RAY_HDR1] & 0x03u)
    return GT_EINVAL;
  if (((buf[L_RAY_HDR1] >> 2) & 0x03u) > GT_ROUTE_TRANSIT)
    return GT_EINVAL;
  if (!q14_vec_ok_at(buf + L_RAY_DIR))
    return GT_EINVAL;
  /* Every field is valid; only now touch the caller's struct. kind,
   * depth, light and pixel cannot be out of range: their widths are the
   * limits. */
  ray->kind = (uint8_t)((buf[L_RAY_HDR0] >> 4) & 0x03u);
  ray->depth = (uint8_t)(buf[L_RAY_HDR0] & 0x0Fu);
  ray->light = (uint8_t)(buf[L_RAY_HDR1] >> 4);
  ray->route = (uint8_t)((buf[L_RAY_HDR1] >> 2) & 0x03u);
  pixel = get_u24(buf + L_RAY_PIXEL);
  ray->px = (uint16_t)(pixel >> 12);
  ray->py = (uint16_t)(pixel & 0xFFFu);
  for (i = 0; i < 3; i++) {
    ray->origin[i] = gt_get_u16(buf + L_RAY_ORIGIN + 2 * i);
    ray->dir[i] = get_s16(buf + L_RAY_DIR + 2 * i);
    ray->intensity[i] = buf[L_RAY_INTENSITY + i];
  }
  return GT_OK;
}

/* ---- return packet ---- */

int gt_return_encode(const gt_return_packet *ret, uint8_t out[GT_RETURN_PACKET_BYTES]) {
  int i;
  if (ret == NULL || out == NULL)
    return GT_EINVAL;
  if (ret->px >= GT_PIXEL_MAX || ret->py >= GT_PIXEL_MAX)
    return GT_EINVAL;
  out[L_RET_HDR] = (uint8_t)(GT_PKT_RETURN << 6);
  put_u24(out + L_RET_PIXEL, pack_pixel(ret->px, ret->py));
  for (i = 0; i < 3; i++)
    gt_put_u16(out + L_RET_INTENSITY + 2 * i, ret->intensity[i]);
  return GT_RETURN_PACKET_BYTES;
}

int gt_return_decode(const uint8_t *buf, size_t len, gt_return_packet *ret) {
  int i, rc;
  uint32_t pixel;
  if (buf == NULL || ret == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_RETURN_PACKET_BYTES)) != GT_OK)
    return rc;
  /* Bits 5-0 are unused and must be 0, as with the ray's spare bits. */
  if (buf[L_RET_HDR] != (uint8_t)(GT_PKT_RETURN << 6))
    return GT_EINVAL;
  pixel = get_u24(buf + L_RET_PIXEL);
  ret->px = (uint16_t)(pixel >> 12);
  ret->py = (uint16_t)(pixel & 0xFFFu);
  for (i = 0; i < 3; i++)
    ret->intensity[i] = gt_get_u16(buf + L_RET_INTENSITY + 2 * i);
  return GT_OK;
}

/* ---- set-up records ----
 * Encoders check fields before cap, so a caller probing with a small
 * buffer still learns about a bad record first. */

int gt_sphere_encode(const gt_sphere_rec *s, uint8_t *out, size_t cap) {
  int i;
  if (s == NULL || out == NULL)
    return GT_EINVAL;
  if (s->id > GT_SURFACE_ID_MAX || s->radius == 0)
    return GT_EINVAL;
  if (cap < GT_SPHERE_REC_BYTES)
    return GT_ESHORT;
  out[L_SPH_HDR] = setup_header(GT_SETUP_SPHERE);
  put_u24(out + L_SPH_ID, s->id);
  out[L_SPH_MATERIAL] = s->material;
  for (i = 0; i < 3; i++)
    gt_put_u16(out + L_SPH_CENTER + 2 * i, s->center[i]);
  gt_put_u16(out + L_SPH_RADIUS, s->radius);
  return GT_SPHERE_REC_BYTES;
}

int gt_sphere_decode(const uint8_t *buf, size_t len, gt_sphere_rec *s) {
  int i, rc;
  if (buf == NULL || s == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_SPHERE_REC_BYTES)) != GT_OK)
    return rc;
  if (buf[L_SPH_HDR] != setup_header(GT_SETUP_SPHERE))
    return GT_EINVAL;
  /* A zero radius sphere can never be hit; reject it as a scene error. */
  if (gt_get_u16(buf + L_SPH_RADIUS) == 0)
    return GT_EINVAL;
  s->id = get_u24(buf + L_SPH_ID);
  s->material = buf[L_SPH_MATERIAL];
  for (i = 0; i < 3; i++)
    s->center[i] = gt_get_u16(buf + L_SPH_CENTER + 2 * i);
  s->radius = gt_get_u16(buf + L_SPH_RADIUS);
  return GT_OK;
}

size_t gt_polygon_rec_bytes(unsigned nverts) {
  /* Larger counts cannot be sent (nverts is one byte); 0 rather than a
   * size that could wrap on a 16-bit size_t. */
  if (nverts > GT_POLY_MAX_VERTS)
    return 0;
  return (size_t)L_POLY_VERTS + (size_t)L_POLY_VERT_BYTES * nverts;
}

int gt_polygon_encode(const gt_polygon_rec *p, uint8_t *out, size_t cap) {
  size_t need;
  unsigned i;
  int k;
  if (p == NULL || out == NULL || p->verts == NULL)
    return GT_EINVAL;
  if (p->id > GT_SURFACE_ID_MAX || p->nverts < 3 ||
      !q14_vec_ok(p->normal[0], p->normal[1], p->normal[2]))
    return GT_EINVAL;
  need = gt_polygon_rec_bytes(p->nverts);
  if (cap < need)
    return GT_ESHORT;
  out[L_POLY_HDR] = setup_header(GT_SETUP_POLYGON);
  put_u24(out + L_POLY_ID, p->id);
  out[L_POLY_MATERIAL] = p->material;
  out[L_POLY_NVERTS] = p->nverts;
  for (k = 0; k < 3; k++)
    put_s16(out + L_POLY_NORMAL + 2 * k, p->normal[k]);
  put_s32(out + L_POLY_OFFSET, p->offset);
  for (i = 0; i < p->nverts; i++)
    for (k = 0; k < 3; k++)
      gt_put_u16(out + L_POLY_VERTS + L_POLY_VERT_BYTES * i + 2 * k, p->verts[i][k]);
  return (int)need;
}

int gt_polygon_decode(const uint8_t *buf, size_t len, gt_polygon_rec *p, unsigned maxverts) {
  unsigned n, i;
  size_t need;
  int k;
  if (buf == NULL || p == NULL)
    return GT_EINVAL;
  /* The fixed part must be there before nverts can say how long the
   * record is. */
  if (len < L_POLY_VERTS)
    return GT_ESHORT;
  if (buf[L_POLY_HDR] != setup_header(GT_SETUP_POLYGON))
    return GT_EINVAL;
  n = buf[L_POLY_NVERTS];
  if (n < 3)
    return GT_EINVAL;
  need = gt_polygon_rec_bytes(n);
  if (len < need)
    return GT_ESHORT;
  if (len > need)
    return GT_EINVAL;
  if (n > maxverts || p->verts == NULL)
    return GT_EINVAL;
  if (!q14_vec_ok_at(buf + L_POLY_NORMAL))
    return GT_EINVAL;
  p->id = get_u24(buf + L_POLY_ID);
  p->material = buf[L_POLY_MATERIAL];
  p->nverts = (uint8_t)n;
  for (k = 0; k < 3; k++)
    p->normal[k] = get_s16(buf + L_POLY_NORMAL + 2 * k);
  p->offset = get_s32(buf + L_POLY_OFFSET);
  for (i = 0; i < n; i++)
    for (k = 0; k < 3; k++)
      p->verts[i][k] = gt_get_u16(buf + L_POLY_VERTS + L_POLY_VERT_BYTES * i + 2 * k);
  return GT_OK;
}

int gt_material_encode(const gt_material_rec *m, uint8_t *out, size_t cap) {
  int i;
  if (m == NULL || out == NULL)
    return GT_EINVAL;
  /* The Q1.15 fields accept any u16 (a coefficient may exceed 1.0); an
   * ior of 0 has no physical meaning and is a divisor in refraction. */
  if (m->ior == 0)
    return GT_EINVAL;
  int lobes = m->gloss || m->translucency;
  if (cap < (lobes ? GT_LOBE_MATERIAL_REC_BYTES : GT_MATERIAL_REC_BYTES))
    return GT_ESHORT;
  out[L_MAT_HDR] = setup_header(lobes ? GT_SETUP_LOBE_MATERIAL : GT_SETUP_MATERIAL);
  out[L_MAT_INDEX] = m->index;
  for (i = 0; i < 3; i++)
    gt_put_u16(out + L_MAT_COLOR + 2 * i, m->color[i]);
  gt_put_u16(out + L_MAT_KD, m->kd);
  gt_put_u16(out + L_MAT_KS, m->ks);
  gt_put_u16(out + L_MAT_T, m->t);
  gt_put_u16(out + L_MAT_SHINE, m->shine);
  gt_put_u16(out + L_MAT_IOR, m->ior);
  if (!lobes)
    return GT_MATERIAL_REC_BYTES;
  gt_put_u16(out + L_MAT_GLOSS, m->gloss);
  gt_put_u16(out + L_MAT_TRANSLUCENCY, m->translucency);
  return GT_LOBE_MATERIAL_REC_BYTES;
}

int gt_material_decode(const uint8_t *buf, size_t len, gt_material_rec *m) {
  int i, rc, lobes;
  if (buf == NULL || m == NULL)
    return GT_EINVAL;
  lobes = len > 0 && buf[L_MAT_HDR] == setup_header(GT_SETUP_LOBE_MATERIAL);
  if ((rc = fixed_len(len, lobes ? GT_LOBE_MATERIAL_REC_BYTES : GT_MATERIAL_REC_BYTES)) != GT_OK)
    return rc;
  if (!lobes && buf[L_MAT_HDR] != setup_header(GT_SETUP_MATERIAL))
    return GT_EINVAL;
  if (gt_get_u16(buf + L_MAT_IOR) == 0)
    return GT_EINVAL;
  if (lobes && !gt_get_u16(buf + L_MAT_GLOSS) && !gt_get_u16(buf + L_MAT_TRANSLUCENCY))
    return GT_EINVAL; /* that is the plain record */
  m->gloss = lobes ? gt_get_u16(buf + L_MAT_GLOSS) : 0;
  m->translucency = lobes ? gt_get_u16(buf + L_MAT_TRANSLUCENCY) : 0;
  m->index = buf[L_MAT_INDEX];
  for (i = 0; i < 3; i++)
    m->color[i] = gt_get_u16(buf + L_MAT_COLOR + 2 * i);
  m->kd = gt_get_u16(buf + L_MAT_KD);
  m->ks = gt_get_u16(buf + L_MAT_KS);
  m->t = gt_get_u16(buf + L_MAT_T);
  m->shine = gt_get_u16(buf + L_MAT_SHINE);
  m->ior = gt_get_u16(buf + L_MAT_IOR);
  return GT_OK;
}

/* An area light's shape and edges as the record requires them. */
static int light_edges_ok(uint8_t shape, const int32_t e[2][3]) {
  int a, k, zero[2] = {1, 1};
  for (k = 0; k < 2; k++)
    for (a = 0; a < 3; a++) {
      if (e[k][a] < -GT_AREA_EDGE_MAX || e[k][a] > GT_AREA_EDGE_MAX)
        return 0;
      zero[k] &= e[k][a] == 0;
    }
  if (shape == GT_LIGHT_SPHERE)
    return e[0][0] > 0 && e[0][1] == 0 && e[0][2] == 0 && zero[1];
  return shape == GT_LIGHT_PARALLELOGRAM && !zero[0] && !zero[1];
}

int gt_light_encode(const gt_light_rec *l, uint8_t *out, size_t cap) {
  int i, k;
  if (l == NULL || out == NULL)
    return GT_EINVAL;
  /* Shadow rays carry the light index in 4 bits. */
  if (l->index >= GT_MAX_LIGHTS)
    return GT_EINVAL;
  if (l->shape != GT_LIGHT_POINT && !light_edges_ok(l->shape, l->edge))
    return GT_EINVAL;
  if (cap < (l->shape ? GT_AREA_LIGHT_REC_BYTES : GT_LIGHT_REC_BYTES))
    return GT_ESHORT;
  out[L_LIGHT_INDEX] = l->index;
  if (l->shape == GT_LIGHT_POINT) {
    out[L_LIGHT_HDR] = setup_header(GT_SETUP_LIGHT);
    for (i = 0; i < 3; i++) {
      put_s32(out + L_LIGHT_POS + 4 * i, l->pos[i]);
      gt_put_u16(out + L_LIGHT_COLOR + 2 * i, l->color[i]);
    }
    return GT_LIGHT_REC_BYTES;
  }
  out[L_LIGHT_HDR] = setup_header(GT_SETUP_AREA_LIGHT);
  out[L_ALIGHT_SHAPE] = l->shape;
  for (i = 0; i < 3; i++) {
    put_s32(out + L_ALIGHT_POS + 4 * i, l->pos[i]);
    gt_put_u16(out + L_ALIGHT_COLOR + 2 * i, l->color[i]);
    for (k = 0; k < 2; k++)
      put_s32(out + L_ALIGHT_EDGES + 12 * k + 4 * i, l->edge[k][i]);
  }
  return GT_AREA_LIGHT_REC_BYTES;
}

int gt_light_decode(const uint8_t *buf, size_t len, gt_light_rec *l) {
  int i, k, rc, area;
  size_t pos, color;
  int32_t edge[2][3];
  if (buf == NULL || l == NULL)
    return GT_EINVAL;
  area = len > 0 && buf[L_LIGHT_HDR] == setup_header(GT_SETUP_AREA_LIGHT);
  if ((rc = fixed_len(len, area ? GT_AREA_LIGHT_REC_BYTES : GT_LIGHT_REC_BYTES)) != GT_OK)
    return rc;
  if (!area && buf[L_LIGHT_HDR] != setup_header(GT_SETUP_LIGHT))
    return GT_EINVAL;
  if (buf[L_LIGHT_INDEX] >= GT_MAX_LIGHTS)
    return GT_EINVAL;
  for (k = 0; k < 2; k++)
    for (i = 0; i < 3; i++)
      edge[k][i] = area ? get_s32(buf + L_ALIGHT_EDGES + 12 * k + 4 * i) : 0;
  if (area && !light_edges_ok(buf[L_ALIGHT_SHAPE], edge))
    return GT_EINVAL;
  l->index = buf[L_LIGHT_INDEX];
  l->shape = area ? buf[L_ALIGHT_SHAPE] : GT_LIGHT_POINT;
  pos = area ? L_ALIGHT_POS : L_LIGHT_POS;
  color = area ? L_ALIGHT_COLOR : L_LIGHT_COLOR;
  for (i = 0; i < 3; i++) {
    l->pos[i] = get_s32(buf + pos + 4 * i);
    l->color[i] = gt_get_u16(buf + color + 2 * i);
    for (k = 0; k < 2; k++)
      l->edge[k][i] = edge[k][i];
  }
  return GT_OK;
}

/* Image sizes: at least one pixel, at most what 12-bit pixel coordinates
 * can address. */
static int image_dim_ok(uint16_t v) {
  return v >= 1 && v <= GT_PIXEL_MAX;
}

/* A pinhole has no lens fields; a lens has a radius and a slope in range. */
static int lens_ok(int32_t radius, int32_t slope) {
  if (radius == 0)
    return slope == 0;
  return radius > 0 && radius <= GT_LENS_RADIUS_MAX && slope >= 0 && slope <= GT_LENS_SLOPE_MAX;
}

int gt_camera_encode(const gt_camera_rec *c, uint8_t *out, size_t cap) {
  int i;
  size_t want;
  if (c == NULL || out == NULL)
    return GT_EINVAL;
  if (!image_dim_ok(c->width) || !image_dim_ok(c->height) ||
      !lens_ok(c->lens_radius, c->lens_slope))
    return GT_EINVAL;
  want = c->lens_radius ? GT_CAMERA_LENS_REC_BYTES : GT_CAMERA_REC_BYTES;
  if (cap < want)
    return GT_ESHORT;
  out[L_CAM_HDR] = setup_header(c->lens_radius ? GT_SETUP_LENS_CAMERA : GT_SETUP_CAMERA);
  gt_put_u16(out + L_CAM_WIDTH, c->width);
  gt_put_u16(out + L_CAM_HEIGHT, c->height);
  for (i = 0; i < 3; i++) {
    put_s32(out + L_CAM_EYE + 4 * i, c->eye[i]);
    put_s32(out + L_CAM_FORWARD + 4 * i, c->forward[i]);
    put_s32(out + L_CAM_RIGHT + 4 * i, c->right[i]);
    put_s32(out + L_CAM_DOWN + 4 * i, c->down[i]);
  }
  if (c->lens_radius) {
    put_s32(out + L_CAM_LENS_RADIUS, c->lens_radius);
    put_s32(out + L_CAM_LENS_SLOPE, c->lens_slope);
  }
  return (int)want;
}

/* Kind GT_SETUP_CAMERA: a pinhole, 53 bytes; GT_SETUP_LENS_CAMERA: a thin
 * lens, 61. */
int gt_camera_decode(const uint8_t *buf, size_t len, gt_camera_rec *c) {
  int i, rc, lens;
  int32_t radius, slope;
  if (buf == NULL || c == NULL)
    return GT_EINVAL;
  lens = len > 0 && buf[L_CAM_HDR] == setup_header(GT_SETUP_LENS_CAMERA);
  if ((rc = fixed_len(len, lens ? GT_CAMERA_LENS_REC_BYTES : GT_CAMERA_REC_BYTES)) != GT_OK)
    return rc;
  if (!lens && buf[L_CAM_HDR] != setup_header(GT_SETUP_CAMERA))
    return GT_EINVAL;
  if (!image_dim_ok(gt_get_u16(buf + L_CAM_WIDTH)) || !image_dim_ok(gt_get_u16(buf + L_CAM_HEIGHT)))
    return GT_EINVAL;
  radius = slope = 0;
  if (lens) {
    radius = get_s32(buf + L_CAM_LENS_RADIUS);
    slope = get_s32(buf + L_CAM_LENS_SLOPE);
    if ((uint32_t)radius - 1u >= (uint32_t)GT_LENS_RADIUS_MAX ||
        (uint32_t)slope > (uint32_t)GT_LENS_SLOPE_MAX) /* lens_ok, but for radius 0 */
      return GT_EINVAL;
  }
  c->lens_radius = radius;
  c->lens_slope = slope;
  c->width = gt_get_u16(buf + L_CAM_WIDTH);
  c->height = gt_get_u16(buf + L_CAM_HEIGHT);
  for (i = 0; i < 3; i++) {
    c->eye[i] = get_s32(buf + L_CAM_EYE + 4 * i);
    c->forward[i] = get_s32(buf + L_CAM_FORWARD + 4 * i);
    c->right[i] = get_s32(buf + L_CAM_RIGHT + 4 * i);
    c->down[i] = get_s32(buf + L_CAM_DOWN + 4 * i);
  }
  return GT_OK;
}

/* Checked on the wire bytes, the same for both directions. A constant
 * fog's base and up are carried as given and not used. */
static int fog_fields_ok(const uint8_t *p) {
  uint32_t d = gt_get_u32(p + L_FOG_DENSITY), w = gt_get_u32(p + L_FOG_THICKNESS);
  uint32_t b = gt_get_u32(p + L_FOG_BASE) + 0x3FFFFFFFu; /* |base| < 2^30 */
  return d - 1u < 0x7FFFFFFFu && w <= GT_FOG_THICKNESS_MAX && b < 0x7FFFFFFFu &&
         (!w || q14_vec_ok_at(p + L_FOG_UP));
}

int gt_fog_encode(const gt_fog_rec *f, uint8_t *out, size_t cap) {
  uint8_t tmp[GT_FOG_REC_BYTES];
  int i;
  if (f == NULL || out == NULL)
    return GT_EINVAL;
  tmp[L_FOG_HDR] = setup_header(GT_SETUP_FOG);
  for (i = 0; i < 3; i++) {
    gt_put_u16(tmp + L_FOG_COLOR + 2 * i, f->color[i]);
    put_s16(tmp + L_FOG_UP + 2 * i, f->up[i]);
  }
  gt_put_u32(tmp + L_FOG_DENSITY, f->density);
  put_s32(tmp + L_FOG_BASE, f->base);
  gt_put_u32(tmp + L_FOG_THICKNESS, f->thickness);
  if (!fog_fields_ok(tmp))
    return GT_EINVAL;
  if (cap < GT_FOG_REC_BYTES)
    return GT_ESHORT;
  for (i = 0; i < GT_FOG_REC_BYTES; i++)
    out[i] = tmp[i];
  return GT_FOG_REC_BYTES;
}

int gt_fog_decode(const uint8_t *buf, size_t len, gt_fog_rec *f) {
  int i, rc;
  if (buf == NULL || f == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_FOG_REC_BYTES)) != GT_OK)
    return rc;
  if (buf[L_FOG_HDR] != setup_header(GT_SETUP_FOG) || !fog_fields_ok(buf))
    return GT_EINVAL;
  for (i = 0; i < 3; i++) {
    f->color[i] = gt_get_u16(buf + L_FOG_COLOR + 2 * i);
    f->up[i] = get_s16(buf + L_FOG_UP + 2 * i);
  }
  f->density = gt_get_u32(buf + L_FOG_DENSITY);
  f->base = get_s32(buf + L_FOG_BASE);
  f->thickness = gt_get_u32(buf + L_FOG_THICKNESS);
  return GT_OK;
}

/* The record a motion wraps: a surface's, by its byte 0. */
static int moves_a_surface(const uint8_t *rec) {
  return rec[0] == setup_header(GT_SETUP_SPHERE) || rec[0] == setup_header(GT_SETUP_POLYGON) ||
         rec[0] == setup_header(GT_SETUP_CONE) || rec[0] == setup_header(GT_SETUP_PATCH);
}

int gt_motion_encode(const gt_motion_rec *m, uint8_t *out, size_t cap) {
  size_t i;
  if (m == NULL || out == NULL || m->rec == NULL || m->rec_len == 0 || !moves_a_surface(m->rec))
    return GT_EINVAL;
  if (cap < GT_MOTION_HEAD_BYTES || m->rec_len > cap - GT_MOTION_HEAD_BYTES)
    return GT_ESHORT;
  out[L_MOT_HDR] = setup_header(GT_SETUP_MOTION);
  for (i = 0; i < 3; i++)
    gt_put_u16(out + L_MOT_END + 2 * i, m->end[i]);
  for (i = 0; i < m->rec_len; i++)
    out[L_MOT_REC + i] = m->rec[i];
  return (int)(GT_MOTION_HEAD_BYTES + m->rec_len);
}

int gt_motion_decode(const uint8_t *buf, size_t len, gt_motion_rec *m) {
  int i;
  if (buf == NULL || m == NULL)
    return GT_EINVAL;
  if (len < GT_MOTION_HEAD_BYTES + 1)
    return GT_ESHORT;
  if (buf[L_MOT_HDR] != setup_header(GT_SETUP_MOTION) || !moves_a_surface(buf + L_MOT_REC))
    return GT_EINVAL;
  for (i = 0; i < 3; i++)
    m->end[i] = gt_get_u16(buf + L_MOT_END + 2 * i);
  m->rec = buf + L_MOT_REC;
  m->rec_len = len - GT_MOTION_HEAD_BYTES;
  return GT_OK;
}

/* A cone needs an axis (base != apex) and some radius: the degenerate
 * ones could never be hit, so they are scene errors, like a sphere of
 * radius 0. Checked on the wire bytes, the same for both directions. */
static int cone_fields_ok(const uint8_t *p) {
  int i, same = 1;
  for (i = 0; i < 6; i++)
    same &= p[L_CONE_BASE + i] == p[L_CONE_APEX + i];
  return !same && (p[L_CONE_BASE_RADIUS] | p[L_CONE_BASE_RADIUS + 1] | p[L_CONE_APEX_RADIUS] |
                   p[L_CONE_APEX_RADIUS + 1]) != 0;
}

/* The two ends are x, y, z, radius each, contiguous on the wire. */
GT_STATIC_ASSERT(L_CONE_APEX == L_CONE_BASE + 8 && L_CONE_BASE_RADIUS == L_CONE_BASE + 6,
                 cone_ends);

int gt_cone_encode(const gt_cone_rec *c, uint8_t *out, size_t cap) {
  uint8_t tmp[GT_CONE_REC_BYTES];
  int i;
  if (c == NULL || out == NULL)
    return GT_EINVAL;
  if (c->id > GT_SURFACE_ID_MAX)
    return GT_EINVAL;
  tmp[L_CONE_HDR] = setup_header(GT_SETUP_CONE);
  put_u24(tmp + L_CONE_ID, c->id);
  tmp[L_CONE_MATERIAL] = c->material;
  for (i = 0; i < 8; i++)
    gt_put_u16(tmp + L_CONE_BASE + 2 * i, c->end[i >> 2][i & 3]);
  if (!cone_fields_ok(tmp))
    return GT_EINVAL;
  if (cap < GT_CONE_REC_BYTES)
    return GT_ESHORT;
  for (i = 0; i < GT_CONE_REC_BYTES; i++)
    out[i] = tmp[i];
  return GT_CONE_REC_BYTES;
}

int gt_cone_decode(const uint8_t *buf, size_t len, gt_cone_rec *c) {
  int i, rc;
  if (buf == NULL || c == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_CONE_REC_BYTES)) != GT_OK)
    return rc;
  if (buf[L_CONE_HDR] != setup_header(GT_SETUP_CONE) || !cone_fields_ok(buf))
    return GT_EINVAL;
  c->id = get_u24(buf + L_CONE_ID);
  c->material = buf[L_CONE_MATERIAL];
  for (i = 0; i < 8; i++)
    c->end[i >> 2][i & 3] = gt_get_u16(buf + L_CONE_BASE + 2 * i);
  return GT_OK;
}

/* The plane normal and the three vertex normals, in encoded form. */
static int patch_normals_ok(const uint8_t *b) {
  int i;
  if (!q14_vec_ok_at(b + L_PATCH_NORMAL))
    return 0;
  for (i = 0; i < GT_PATCH_VERTS; i++)
    if (!q14_vec_ok_at(b + L_PATCH_VNORMALS + 6 * i))
      return 0;
  return 1;
}

int gt_patch_encode(const gt_patch_rec *p, uint8_t *out, size_t cap) {
  uint8_t tmp[GT_PATCH_REC_BYTES];
  int i, k;
  if (p == NULL || out == NULL)
    return GT_EINVAL;
  if (p->id > GT_SURFACE_ID_MAX)
    return GT_EINVAL;
  tmp[L_PATCH_HDR] = setup_header(GT_SETUP_PATCH);
  put_u24(tmp + L_PATCH_ID, p->id);
  tmp[L_PATCH_MATERIAL] = p->material;
  for (k = 0; k < 3; k++)
    put_s16(tmp + L_PATCH_NORMAL + 2 * k, p->normal[k]);
  put_s32(tmp + L_PATCH_OFFSET, p->offset);
  for (i = 0; i < GT_PATCH_VERTS; i++)
    for (k = 0; k < 3; k++) {
      gt_put_u16(tmp + L_PATCH_VERTS + 6 * i + 2 * k, p->verts[i][k]);
      put_s16(tmp + L_PATCH_VNORMALS + 6 * i + 2 * k, p->vnormal[i][k]);
    }
  if (!patch_normals_ok(tmp))
    return GT_EINVAL;
  if (cap < GT_PATCH_REC_BYTES)
    return GT_ESHORT;
  for (i = 0; i < GT_PATCH_REC_BYTES; i++)
    out[i] = tmp[i];
  return GT_PATCH_REC_BYTES;
}

int gt_patch_decode(const uint8_t *buf, size_t len, gt_patch_rec *p) {
  int i, k, rc;
  if (buf == NULL || p == NULL)
    return GT_EINVAL;
  if ((rc = fixed_len(len, GT_PATCH_REC_BYTES)) != GT_OK)
    return rc;
  if (buf[L_PATCH_HDR] != setup_header(GT_SETUP_PATCH) || !patch_normals_ok(buf))
    return GT_EINVAL;
  p->id = get_u24(buf + L_PATCH_ID);
  p->material = buf[L_PATCH_MATERIAL];
  for (k = 0; k < 3; k++)
    p->normal[k] = get_s16(buf + L_PATCH_NORMAL + 2 * k);
  p->offset = get_s32(buf + L_PATCH_OFFSET);
  for (i = 0; i < GT_PATCH_VERTS; i++)
    for (k = 0; k < 3; k++) {
      p->verts[i][k] = gt_get_u16(buf + L_PATCH_VERTS + 6 * i + 2 * k);
      p->vnormal[i][k] = get_s16(buf + L_PATCH_VNORMALS + 6 * i + 2 * k);
    }
  return GT_OK;
}
