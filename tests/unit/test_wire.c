/*
 * test_wire.c - the link wire codec (protocol/gt_wire.c) against the
 * shared test vectors, the .hex files in protocol/vectors (format:
 * docs/protocol.md; protocol/python/test_gtwire.py checks the same files
 * against the Python twin), plus randomised round trips, bit flips and
 * random byte strings.
 *
 * Runs from the repository root (tests/run.sh does), so the vector files
 * are opened by relative path.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gt_test.h"
#include "gt_wire.h"

#include "gt_vectors.h"

#define VEC_DIR "protocol/vectors/"
#define MAX_BYTES (16 + 6 * GT_POLY_MAX_VERTS + 16)
#define RANDOM_ROUNDS 100000

/* ---- record kinds as the vector files name them ---- */
enum {
  R_TYPE,
  R_RAY,
  R_RETURN,
  R_SPHERE,
  R_POLYGON,
  R_MATERIAL,
  R_LIGHT,
  R_CAMERA,
  R_CONE,
  R_PATCH,
  R_FOG,
  R_MOTION,
  R_COUNT
};
static const char *const rec_names[R_COUNT + 1] = {
    "type",   "ray",  "return", "sphere", "polygon", "material", "light",
    "camera", "cone", "patch",  "fog",    "motion",  NULL};
static const int rec_pkt_type[R_COUNT] = {0,
                                          GT_PKT_RAY,
                                          GT_PKT_RETURN,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP,
                                          GT_PKT_SETUP};

typedef union {
  gt_ray_packet ray;
  gt_return_packet ret;
  gt_sphere_rec sph;
  gt_polygon_rec poly;
  gt_material_rec mat;
  gt_light_rec light;
  gt_camera_rec cam;
  gt_cone_rec cone;
  gt_patch_rec patch;
  gt_fog_rec fog;
  gt_motion_rec motion;
} any_rec;

static const char *err_name(int rc) {
  switch (rc) {
  case GT_OK:
    return "OK";
  case GT_EINVAL:
    return "EINVAL";
  case GT_ESHORT:
    return "ESHORT";
  case GT_ENOMEM:
    return "ENOMEM";
  case GT_EFULL:
    return "EFULL";
  case GT_ESTATE:
    return "ESTATE";
  default:
    return rc > 0 ? "a byte count" : "an unknown code";
  }
}

/* ---- codec dispatch by record kind ---- */

static int decode_exact(int kind, const uint8_t *b, size_t n, any_rec *r, unsigned maxverts) {
  switch (kind) {
  case R_RAY:
    return gt_ray_decode(b, n, &r->ray);
  case R_RETURN:
    return gt_return_decode(b, n, &r->ret);
  case R_SPHERE:
    return gt_sphere_decode(b, n, &r->sph);
  case R_POLYGON:
    return gt_polygon_decode(b, n, &r->poly, maxverts);
  case R_MATERIAL:
    return gt_material_decode(b, n, &r->mat);
  case R_LIGHT:
    return gt_light_decode(b, n, &r->light);
  case R_CAMERA:
    return gt_camera_decode(b, n, &r->cam);
  case R_CONE:
    return gt_cone_decode(b, n, &r->cone);
  case R_PATCH:
    return gt_patch_decode(b, n, &r->patch);
  case R_FOG:
    return gt_fog_decode(b, n, &r->fog);
  case R_MOTION:
    return gt_motion_decode(b, n, &r->motion);
  default:
    return gt_wire_packet_type(b, n);
  }
}

/* Decoders get a heap copy of exactly n bytes (gt_heap_exact). A decoded
 * motion points at the record it wraps inside the copy: kept here. */
static uint8_t motion_inner[MAX_BYTES];
static int decode_rec(int kind, const uint8_t *b, size_t n, any_rec *r, unsigned maxverts) {
  uint8_t *copy = gt_heap_exact(b, n);
  int rc;
  if (copy == NULL)
    return GT_ENOMEM;
  rc = decode_exact(kind, copy, n, r, maxverts);
  if (rc == GT_OK && kind == R_MOTION) {
    memcpy(motion_inner, r->motion.rec, r->motion.rec_len);
    r->motion.rec = motion_inner;
  }
  free(copy);
  return rc;
}

/* The ray and return encoders write a fixed-size array and take no cap. */
static int encode_exact(int kind, const any_rec *r, uint8_t *out, size_t cap) {
  switch (kind) {
  case R_RAY:
    return cap < GT_RAY_PACKET_BYTES ? GT_ESHORT : gt_ray_encode(&r->ray, out);
  case R_RETURN:
    return cap < GT_RETURN_PACKET_BYTES ? GT_ESHORT : gt_return_encode(&r->ret, out);
  case R_SPHERE:
    return gt_sphere_encode(&r->sph, out, cap);
  case R_POLYGON:
    return gt_polygon_encode(&r->poly, out, cap);
  case R_MATERIAL:
    return gt_material_encode(&r->mat, out, cap);
  case R_LIGHT:
    return gt_light_encode(&r->light, out, cap);
  case R_CAMERA:
    return gt_camera_encode(&r->cam, out, cap);
  case R_CONE:
    return gt_cone_encode(&r->cone, out, cap);
  case R_PATCH:
    return gt_patch_encode(&r->patch, out, cap);
  case R_FOG:
    return gt_fog_encode(&r->fog, out, cap);
  case R_MOTION:
    return gt_motion_encode(&r->motion, out, cap);
  default:
    return GT_EINVAL;
  }
}

/* Likewise the encoder writes into exactly cap bytes of heap. */
static int encode_rec(int kind, const any_rec *r, uint8_t *out, size_t cap) {
  uint8_t *tmp = gt_heap_exact(out, cap);
  int rc;
  if (tmp == NULL)
    return GT_ENOMEM;
  rc = encode_exact(kind, r, tmp, cap);
  gt_heap_return(tmp, out, cap);
  return rc;
}

static int same3_u16(const uint16_t *a, const uint16_t *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}
static int same3_s16(const int16_t *a, const int16_t *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}
static int same3_s32(const int32_t *a, const int32_t *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* Field by field: the structs have padding, so memcmp would compare junk. */
static int rec_equal(int kind, const any_rec *a, const any_rec *b) {
  unsigned i;
  switch (kind) {
  case R_RAY:
    return a->ray.kind == b->ray.kind && a->ray.depth == b->ray.depth &&
           a->ray.light == b->ray.light && a->ray.route == b->ray.route && a->ray.px == b->ray.px &&
           a->ray.py == b->ray.py && same3_u16(a->ray.origin, b->ray.origin) &&
           same3_s16(a->ray.dir, b->ray.dir) && a->ray.intensity[0] == b->ray.intensity[0] &&
           a->ray.intensity[1] == b->ray.intensity[1] && a->ray.intensity[2] == b->ray.intensity[2];
  case R_RETURN:
    return a->ret.px == b->ret.px && a->ret.py == b->ret.py &&
           same3_u16(a->ret.intensity, b->ret.intensity);
  case R_SPHERE:
    return a->sph.id == b->sph.id && a->sph.material == b->sph.material &&
           same3_u16(a->sph.center, b->sph.center) && a->sph.radius == b->sph.radius;
  case R_POLYGON:
    if (a->poly.id != b->poly.id || a->poly.material != b->poly.material ||
        a->poly.nverts != b->poly.nverts || !same3_s16(a->poly.normal, b->poly.normal) ||
        a->poly.offset != b->poly.offset)
      return 0;
    for (i = 0; i < a->poly.nverts; i++)
      if (!same3_u16(a->poly.verts[i], b->poly.verts[i]))
        return 0;
    return 1;
  case R_MATERIAL:
    return a->mat.index == b->mat.index && same3_u16(a->mat.color, b->mat.color) &&
           a->mat.kd == b->mat.kd && a->mat.ks == b->mat.ks && a->mat.t == b->mat.t &&
           a->mat.shine == b->mat.shine && a->mat.ior == b->mat.ior &&
           a->mat.gloss == b->mat.gloss && a->mat.translucency == b->mat.translucency;
  case R_LIGHT:
    return a->light.index == b->light.index && same3_s32(a->light.pos, b->light.pos) &&
           same3_u16(a->light.color, b->light.color) && a->light.shape == b->light.shape &&
           same3_s32(a->light.edge[0], b->light.edge[0]) &&
           same3_s32(a->light.edge[1], b->light.edge[1]);
  case R_CAMERA:
    return a->cam.width == b->cam.width && a->cam.height == b->cam.height &&
           same3_s32(a->cam.eye, b->cam.eye) && same3_s32(a->cam.forward, b->cam.forward) &&
           same3_s32(a->cam.right, b->cam.right) && same3_s32(a->cam.down, b->cam.down) &&
           a->cam.lens_radius == b->cam.lens_radius && a->cam.lens_slope == b->cam.lens_slope;
  case R_CONE:
    for (i = 0; i < 8; i++)
      if (a->cone.end[i / 4][i % 4] != b->cone.end[i / 4][i % 4])
        return 0;
    return a->cone.id == b->cone.id && a->cone.material == b->cone.material;
  case R_PATCH:
    for (i = 0; i < GT_PATCH_VERTS; i++)
      if (!same3_u16(a->patch.verts[i], b->patch.verts[i]) ||
          !same3_s16(a->patch.vnormal[i], b->patch.vnormal[i]))
        return 0;
    return a->patch.id == b->patch.id && a->patch.material == b->patch.material &&
           same3_s16(a->patch.normal, b->patch.normal) && a->patch.offset == b->patch.offset;
  case R_FOG:
    return same3_u16(a->fog.color, b->fog.color) && a->fog.density == b->fog.density &&
           a->fog.base == b->fog.base && a->fog.thickness == b->fog.thickness &&
           same3_s16(a->fog.up, b->fog.up);
  case R_MOTION:
    return same3_u16(a->motion.end, b->motion.end) && a->motion.rec_len == b->motion.rec_len &&
           memcmp(a->motion.rec, b->motion.rec, a->motion.rec_len) == 0;
  default:
    return 0;
  }
}

/* Decode into an output filled with a pattern, so a rejected decode can be
 * checked to have left it untouched (gt_wire.h promises that). Polygon
 * vertices all go to one array, so the pattern (which includes the verts
 * pointer) is the same for every sentinel. */
typedef struct {
  any_rec rec;
} sentinel_out;
static uint16_t sentinel_verts[GT_POLY_MAX_VERTS][3];

static void sentinel_fill(sentinel_out *s) {
  memset(s, 0xA5, sizeof *s);
  memset(sentinel_verts, 0xA5, sizeof sentinel_verts);
  s->rec.poly.verts = sentinel_verts;
}

static int sentinel_intact(const sentinel_out *s) {
  static sentinel_out ref;
  const uint8_t *vb = (const uint8_t *)sentinel_verts;
  size_t i;
  memset(&ref, 0xA5, sizeof ref);
  ref.rec.poly.verts = sentinel_verts;
  for (i = 0; i < sizeof sentinel_verts; i++)
    if (vb[i] != 0xA5)
      return 0;
  return memcmp(s, &ref, sizeof ref) == 0;
}

#define to_hex gt_vec_hex

/* ---- vector file parsing ---- */

typedef gt_vec vec_t;
static const char *const hex_keys[] = {"hex", NULL};
static const gt_vec_format wire_format = {rec_names, hex_keys, MAX_BYTES};

static vec_t vec;
/* The hex= bytes of the vector being checked. */
static const gt_vec_bytes *vec_hex;

/* Fetch field key as exactly n values in [lo, hi]; NULL if missing. */
static const long long *field(vec_t *v, const char *key, int n, long long lo, long long hi,
                              const char **msg) {
  gt_vec_ints *f = gt_vec_find_i(v, key);
  int k;
  if (f == NULL) {
    *msg = gt_test_fmt("missing field %s", key);
    return NULL;
  }
  f->used = 1;
  if ((int)f->n != n) {
    *msg = gt_test_fmt("%s needs %d values, has %u", key, n, f->n);
    return NULL;
  }
  for (k = 0; k < n; k++)
    if (f->v[k] < lo || f->v[k] > hi) {
      *msg = gt_test_fmt("%s value out of range: %lld", key, f->v[k]);
      return NULL;
    }
  return f->v;
}

/* The helpers below bail out of the calling function on the first bad
 * field, leaving the message in msg. */
#define GET1(dst, key, ...)                                                                        \
  do {                                                                                             \
    const long long *q_ = field(v, key, 1, __VA_ARGS__, &msg);                                     \
    if (q_ == NULL)                                                                                \
      return msg;                                                                                  \
    (dst) = q_[0];                                                                                 \
  } while (0)
#define GET3(dst, key, ...)                                                                        \
  do {                                                                                             \
    const long long *q_ = field(v, key, 3, __VA_ARGS__, &msg);                                     \
    if (q_ == NULL)                                                                                \
      return msg;                                                                                  \
    (dst)[0] = q_[0];                                                                              \
    (dst)[1] = q_[1];                                                                              \
    (dst)[2] = q_[2];                                                                              \
  } while (0)

/* Field ranges here are the C types' ranges, not the codec's rules: a
 * vector may state any representable value and the codec must judge it. */
#define U8 0, 255
#define U16 0, 65535
#define S16 -32768, 32767
#define S32 (-2147483647LL - 1), 2147483647LL

/* Build the struct a valid vector describes. */
static const char *fields_to_rec(vec_t *v, any_rec *r, uint16_t (*verts)[3]) {
  const char *msg;
  int i;
  memset(r, 0, sizeof *r);
  switch (v->kind) {
  case R_RAY:
    GET1(r->ray.kind, "kind", U8);
    GET1(r->ray.depth, "depth", U8);
    GET1(r->ray.light, "light", U8);
    GET1(r->ray.route, "route", U8);
    GET1(r->ray.px, "px", U16);
    GET1(r->ray.py, "py", U16);
    GET3(r->ray.origin, "origin", U16);
    GET3(r->ray.dir, "dir", S16);
    GET3(r->ray.intensity, "intensity", U8);
    break;
  case R_RETURN:
    GET1(r->ret.px, "px", U16);
    GET1(r->ret.py, "py", U16);
    GET3(r->ret.intensity, "intensity", U16);
    break;
  case R_SPHERE:
    GET1(r->sph.id, "id", 0, 0xFFFFFFFFLL);
    GET1(r->sph.material, "material", U8);
    GET3(r->sph.center, "center", U16);
    GET1(r->sph.radius, "radius", U16);
    break;
  case R_POLYGON: {
    const long long *q;
    GET1(r->poly.id, "id", 0, 0xFFFFFFFFLL);
    GET1(r->poly.material, "material", U8);
    GET1(r->poly.nverts, "nverts", U8);
    GET3(r->poly.normal, "normal", S16);
    GET1(r->poly.offset, "offset", S32);
    q = field(v, "verts", 3 * r->poly.nverts, U16, &msg);
    if (q == NULL)
      return msg;
    for (i = 0; i < 3 * r->poly.nverts; i++)
      verts[i / 3][i % 3] = (uint16_t)q[i];
    r->poly.verts = verts;
    break;
  }
  case R_MATERIAL:
    GET1(r->mat.index, "index", U8);
    GET3(r->mat.color, "color", U16);
    GET1(r->mat.kd, "kd", U16);
    GET1(r->mat.ks, "ks", U16);
    GET1(r->mat.t, "t", U16);
    GET1(r->mat.shine, "shine", U16);
    GET1(r->mat.ior, "ior", U16);
    if (gt_vec_find_i(v, "gloss")) { /* a lobe material */
      GET1(r->mat.gloss, "gloss", U16);
      GET1(r->mat.translucency, "translucency", U16);
    }
    break;
  case R_LIGHT:
    GET1(r->light.index, "index", U8);
    GET3(r->light.pos, "pos", S32);
    GET3(r->light.color, "color", U16);
    if (gt_vec_find_i(v, "shape")) { /* an area light */
      GET1(r->light.shape, "shape", U8);
      GET3(r->light.edge[0], "edge_u", S32);
      GET3(r->light.edge[1], "edge_v", S32);
    }
    break;
  case R_CAMERA:
    GET1(r->cam.width, "width", U16);
    GET1(r->cam.height, "height", U16);
    GET3(r->cam.eye, "eye", S32);
    GET3(r->cam.forward, "forward", S32);
    GET3(r->cam.right, "right", S32);
    GET3(r->cam.down, "down", S32);
    r->cam.lens_radius = r->cam.lens_slope = 0; /* a pinhole unless the vector has a lens */
    if (gt_vec_find_i(v, "lens_radius")) {
      GET1(r->cam.lens_radius, "lens_radius", S32);
      GET1(r->cam.lens_slope, "lens_slope", S32);
    }
    break;
  case R_CONE:
    GET1(r->cone.id, "id", 0, 0xFFFFFFFFLL);
    GET1(r->cone.material, "material", U8);
    GET3(r->cone.end[GT_CONE_BASE], "base", U16);
    GET1(r->cone.end[GT_CONE_BASE][GT_CONE_RADIUS], "base_radius", U16);
    GET3(r->cone.end[GT_CONE_APEX], "apex", U16);
    GET1(r->cone.end[GT_CONE_APEX][GT_CONE_RADIUS], "apex_radius", U16);
    break;
  case R_PATCH: {
    const long long *q, *qn;
    GET1(r->patch.id, "id", 0, 0xFFFFFFFFLL);
    GET1(r->patch.material, "material", U8);
    GET3(r->patch.normal, "normal", S16);
    GET1(r->patch.offset, "offset", S32);
    q = field(v, "verts", 9, U16, &msg);
    if (q == NULL)
      return msg;
    qn = field(v, "vnormals", 9, S16, &msg);
    if (qn == NULL)
      return msg;
    for (i = 0; i < 9; i++) {
      r->patch.verts[i / 3][i % 3] = (uint16_t)q[i];
      r->patch.vnormal[i / 3][i % 3] = (int16_t)qn[i];
    }
    break;
  }
  case R_FOG:
    GET3(r->fog.color, "color", U16);
    GET1(r->fog.density, "density", 0, 0xFFFFFFFFLL);
    GET1(r->fog.base, "base", S32);
    GET1(r->fog.thickness, "thickness", 0, 0xFFFFFFFFLL);
    GET3(r->fog.up, "up", S16);
    break;
  case R_MOTION: { /* the record it wraps is the tail of its bytes */
    const gt_vec_bytes *hex = gt_vec_find_b(v, "hex");
    GET3(r->motion.end, "end", U16);
    r->motion.rec = hex->b + GT_MOTION_HEAD_BYTES;
    r->motion.rec_len = hex->n - GT_MOTION_HEAD_BYTES;
    break;
  }
  default:
    return gt_test_fmt("this record kind has no fields");
  }
  return NULL;
}

static const char *unused_field(vec_t *v) {
  const char *key = gt_vec_unused(v);
  return key ? gt_test_fmt("unknown field %s for %s", key, rec_names[v->kind]) : NULL;
}

/* What the vectors covered, for the coverage checks. */
typedef struct {
  int valid[R_COUNT], invalid[R_COUNT];
  int ray_kinds, ray_routes; /* bit masks */
  int ray_max_pixel, ray_dir_pos_one, ray_dir_neg_one, ray_dir_negative;
} coverage;
static coverage cov;

static void note_coverage(const vec_t *v, const any_rec *r) {
  int i;
  if (v->err != GT_OK) {
    cov.invalid[v->kind]++;
    return;
  }
  cov.valid[v->kind]++;
  if (v->kind != R_RAY)
    return;
  cov.ray_kinds |= 1 << r->ray.kind;
  cov.ray_routes |= 1 << r->ray.route;
  cov.ray_max_pixel |= r->ray.px == GT_PIXEL_MAX - 1 && r->ray.py == GT_PIXEL_MAX - 1;
  for (i = 0; i < 3; i++) {
    cov.ray_dir_pos_one |= r->ray.dir[i] == GT_DIR_ONE;
    cov.ray_dir_neg_one |= r->ray.dir[i] == -GT_DIR_ONE;
    cov.ray_dir_negative |= r->ray.dir[i] < 0;
  }
}

static uint16_t exp_verts[GT_POLY_MAX_VERTS][3];

/* A valid vector: decodes to its fields, encodes back to its bytes, and
 * the length rules hold around it. */
static const char *check_valid(vec_t *v) {
  static any_rec exp;
  static sentinel_out got;
  static uint8_t out[MAX_BYTES + 1], ext[MAX_BYTES + 1];
  const char *msg;
  unsigned maxverts = GT_POLY_MAX_VERTS;
  int rc;

  if (v->kind == R_TYPE) {
    long long t;
    GET1(t, "type", 0, 255);
    if ((msg = unused_field(v)) != NULL)
      return msg;
    rc = gt_wire_packet_type(vec_hex->b, vec_hex->n);
    if (rc != t)
      return gt_test_fmt("packet type %d (%s), expected %lld", rc, err_name(rc), t);
    return NULL;
  }
  if ((msg = fields_to_rec(v, &exp, exp_verts)) != NULL)
    return msg;
  if (v->kind == R_POLYGON) {
    long long mv = GT_POLY_MAX_VERTS;
    if (gt_vec_find_i(v, "maxverts"))
      GET1(mv, "maxverts", 0, 65535);
    maxverts = (unsigned)mv;
  }
  if ((msg = unused_field(v)) != NULL)
    return msg;
  note_coverage(v, &exp);

  rc = gt_wire_packet_type(vec_hex->b, vec_hex->n);
  if (rc != rec_pkt_type[v->kind])
    return gt_test_fmt("packet type is %d (%s), not that of a %s", rc, err_name(rc),
                       rec_names[v->kind]);

  sentinel_fill(&got);
  rc = decode_rec(v->kind, vec_hex->b, vec_hex->n, &got.rec, maxverts);
  if (rc != GT_OK)
    return gt_test_fmt("decode gave %s", err_name(rc));
  if (!rec_equal(v->kind, &got.rec, &exp))
    return gt_test_fmt("decoded fields differ from the stated ones");

  memset(out, 0xEE, sizeof out);
  rc = encode_rec(v->kind, &exp, out, vec_hex->n);
  if (rc != (int)vec_hex->n)
    return gt_test_fmt("encode returned %d (%s), not the vector's length %zu", rc, err_name(rc),
                       vec_hex->n);
  if (memcmp(out, vec_hex->b, vec_hex->n) != 0)
    return gt_test_fmt("encode gave %s", to_hex(out, vec_hex->n));
  if (out[vec_hex->n] != 0xEE)
    return gt_test_fmt("encode wrote past its length");

  /* One byte of room short: every encoder with a cap must refuse and
   * write nothing. */
  if (v->kind != R_RAY && v->kind != R_RETURN) {
    memset(out, 0xEE, sizeof out);
    rc = encode_rec(v->kind, &exp, out, vec_hex->n - 1);
    if (rc != GT_ESHORT || out[0] != 0xEE)
      return gt_test_fmt("encode with cap len-1 gave %s", err_name(rc));
  }

  /* One byte short is still arriving (ESHORT); one byte long is a framing
   * error (EINVAL). A motion's length is the record's it wraps: that
   * record's decoder judges it (the node's, gt_unpack_surface). */
  if (v->kind == R_MOTION)
    return NULL;
  sentinel_fill(&got);
  rc = decode_rec(v->kind, vec_hex->b, vec_hex->n - 1, &got.rec, maxverts);
  if (rc != GT_ESHORT || !sentinel_intact(&got))
    return gt_test_fmt("decode of len-1 gave %s", err_name(rc));
  memcpy(ext, vec_hex->b, vec_hex->n);
  ext[vec_hex->n] = 0;
  rc = decode_rec(v->kind, ext, vec_hex->n + 1, &got.rec, maxverts);
  if (rc != GT_EINVAL || !sentinel_intact(&got))
    return gt_test_fmt("decode of len+1 gave %s", err_name(rc));

  if (v->kind == R_POLYGON) {
    sentinel_fill(&got);
    rc = gt_polygon_decode(vec_hex->b, vec_hex->n, &got.rec.poly, exp.poly.nverts);
    if (rc != GT_OK)
      return gt_test_fmt("decode with maxverts == nverts gave %s", err_name(rc));
    sentinel_fill(&got);
    rc = gt_polygon_decode(vec_hex->b, vec_hex->n, &got.rec.poly, exp.poly.nverts - 1u);
    if (rc != GT_EINVAL || !sentinel_intact(&got))
      return gt_test_fmt("decode with maxverts == nverts-1 gave %s", err_name(rc));
  }
  return NULL;
}

/* An invalid vector: the decoder rejects it with the stated code and
 * leaves its output alone. */
static const char *check_invalid(vec_t *v) {
  static sentinel_out got;
  const char *msg;
  long long mv = GT_POLY_MAX_VERTS;
  int rc;
  if (v->kind == R_POLYGON && gt_vec_find_i(v, "maxverts"))
    GET1(mv, "maxverts", 0, 65535);
  if ((msg = unused_field(v)) != NULL)
    return msg;
  note_coverage(v, NULL);
  sentinel_fill(&got);
  rc = decode_rec(v->kind, vec_hex->b, vec_hex->n, &got.rec, (unsigned)mv);
  if (rc != v->err)
    return gt_test_fmt("decode gave %s, expected %s", err_name(rc), err_name(v->err));
  if (!sentinel_intact(&got))
    return gt_test_fmt("rejected decode wrote its output");
  return NULL;
}

static const char *check_vector(vec_t *v) {
  vec_hex = gt_vec_find_b(v, "hex");
  return vec_hex == NULL ? "no hex=" : v->err == GT_OK ? check_valid(v) : check_invalid(v);
}

/* Check every vector in one file; *count gets the number checked. */
static const char *run_file(const char *name, int *count) {
  static char path[256];
  snprintf(path, sizeof path, VEC_DIR "%s", name);
  return gt_vec_check_file(path, &wire_format, &vec, check_vector, count);
}

/* The files both this test and protocol/python/test_gtwire.py check; the
 * Python test also fails if the directory holds a file not listed here. */
#define VECTOR_FILE_TEST(fn, file)                                                                 \
  static void fn(void) {                                                                           \
    int n;                                                                                         \
    const char *m = run_file(file, &n);                                                            \
    GT_CHECK(m == NULL, "%s", m);                                                                  \
    GT_CHECK(n > 0, "%s has no vectors", file);                                                    \
  }
VECTOR_FILE_TEST(test_vectors_type, "type.hex")
VECTOR_FILE_TEST(test_vectors_ray, "ray.hex")
VECTOR_FILE_TEST(test_vectors_return, "return.hex")
VECTOR_FILE_TEST(test_vectors_setup, "setup.hex")
VECTOR_FILE_TEST(test_vectors_invalid, "invalid.hex")

/* The vector set keeps covering what the protocol documentation promises. */
static void test_vector_coverage(void) {
  int k;
  GT_CHECK(cov.valid[R_RAY] >= 6, "%d valid ray vectors", cov.valid[R_RAY]);
  GT_CHECK(cov.ray_kinds == 0xF, "ray kinds covered: mask %x", (unsigned)cov.ray_kinds);
  GT_CHECK(cov.ray_routes == 0x7, "ray routes covered: mask %x", (unsigned)cov.ray_routes);
  GT_CHECK(cov.ray_max_pixel, "no ray at pixel (4095, 4095)");
  GT_CHECK(cov.ray_dir_pos_one && cov.ray_dir_neg_one, "no ray with a +-16384 component");
  GT_CHECK(cov.ray_dir_negative, "no ray with a negative direction");
  GT_CHECK(cov.valid[R_RETURN] >= 3, "%d valid return vectors", cov.valid[R_RETURN]);
  for (k = R_SPHERE; k < R_COUNT; k++)
    GT_CHECK(cov.valid[k] >= 2, "%d valid %s vectors", cov.valid[k], rec_names[k]);
  for (k = R_RAY; k < R_COUNT; k++)
    GT_CHECK(cov.invalid[k] >= 2, "%d invalid %s vectors", cov.invalid[k], rec_names[k]);
}

/* ---- randomised tests ---- */

static unsigned rnd(unsigned n) {
  return (unsigned)(gt_test_rand64() % n);
}

/* Mostly uniform, sometimes an end of the range: the edges are where
 * shift-and-mask codecs break. */
static long long rnd_range(long long lo, long long hi) {
  unsigned r = rnd(8);
  if (r == 0)
    return lo;
  if (r == 1)
    return hi;
  return lo + (long long)(gt_test_rand64() % (unsigned long long)(hi - lo + 1));
}

static void rnd_q14_vec(int16_t v[3]) {
  int i;
  for (i = 0; i < 3; i++)
    v[i] = (int16_t)rnd_range(-GT_DIR_ONE, GT_DIR_ONE);
  if (v[0] == 0 && v[1] == 0 && v[2] == 0)
    v[rnd(3)] = rnd(2) ? 1 : -1;
}

static void rnd_rec(int kind, any_rec *r, uint16_t (*verts)[3]) {
  int i;
  unsigned n;
  memset(r, 0, sizeof *r);
  switch (kind) {
  case R_RAY:
    r->ray.kind = (uint8_t)rnd(4);
    r->ray.depth = (uint8_t)rnd_range(0, GT_MAX_DEPTH);
    r->ray.light = (uint8_t)rnd_range(0, GT_MAX_LIGHTS - 1);
    r->ray.route = (uint8_t)rnd(3);
    r->ray.px = (uint16_t)rnd_range(0, GT_PIXEL_MAX - 1);
    r->ray.py = (uint16_t)rnd_range(0, GT_PIXEL_MAX - 1);
    for (i = 0; i < 3; i++) {
      r->ray.origin[i] = (uint16_t)rnd_range(0, 65535);
      r->ray.intensity[i] = (uint8_t)rnd_range(0, 255);
    }
    rnd_q14_vec(r->ray.dir);
    break;
  case R_RETURN:
    r->ret.px = (uint16_t)rnd_range(0, GT_PIXEL_MAX - 1);
    r->ret.py = (uint16_t)rnd_range(0, GT_PIXEL_MAX - 1);
    for (i = 0; i < 3; i++)
      r->ret.intensity[i] = (uint16_t)rnd_range(0, 65535);
    break;
  case R_SPHERE:
    r->sph.id = (uint32_t)rnd_range(0, GT_SURFACE_ID_MAX);
    r->sph.material = (uint8_t)rnd_range(0, 255);
    for (i = 0; i < 3; i++)
      r->sph.center[i] = (uint16_t)rnd_range(0, 65535);
    r->sph.radius = (uint16_t)rnd_range(1, 65535);
    break;
  case R_POLYGON:
    r->poly.id = (uint32_t)rnd_range(0, GT_SURFACE_ID_MAX);
    r->poly.material = (uint8_t)rnd_range(0, 255);
    /* mostly small polygons, which is what scenes hold */
    n = rnd(4) == 0 ? (unsigned)rnd_range(3, GT_POLY_MAX_VERTS) : (unsigned)rnd_range(3, 8);
    r->poly.nverts = (uint8_t)n;
    rnd_q14_vec(r->poly.normal);
    r->poly.offset = (int32_t)rnd_range(S32);
    for (i = 0; i < (int)(3 * n); i++)
      verts[i / 3][i % 3] = (uint16_t)rnd_range(0, 65535);
    r->poly.verts = verts;
    break;
  case R_MATERIAL:
    r->mat.index = (uint8_t)rnd_range(0, 255);
    for (i = 0; i < 3; i++)
      r->mat.color[i] = (uint16_t)rnd_range(0, 65535);
    r->mat.kd = (uint16_t)rnd_range(0, 65535);
    r->mat.ks = (uint16_t)rnd_range(0, 65535);
    r->mat.t = (uint16_t)rnd_range(0, 65535);
    r->mat.shine = (uint16_t)rnd_range(0, 65535);
    r->mat.ior = (uint16_t)rnd_range(1, 65535);
    if (rnd_range(0, 1)) { /* a lobe material half the time */
      r->mat.gloss = (uint16_t)rnd_range(0, 65535);
      r->mat.translucency = (uint16_t)rnd_range(r->mat.gloss ? 0 : 1, 65535);
    }
    break;
  case R_LIGHT:
    r->light.index = (uint8_t)rnd_range(0, GT_MAX_LIGHTS - 1);
    for (i = 0; i < 3; i++) {
      r->light.pos[i] = (int32_t)rnd_range(S32);
      r->light.color[i] = (uint16_t)rnd_range(0, 65535);
    }
    r->light.shape = (uint8_t)rnd_range(GT_LIGHT_POINT, GT_LIGHT_PARALLELOGRAM);
    if (r->light.shape == GT_LIGHT_SPHERE)
      r->light.edge[0][0] = (int32_t)rnd_range(1, GT_AREA_EDGE_MAX);
    else if (r->light.shape == GT_LIGHT_PARALLELOGRAM)
      for (i = 0; i < 6; i++) /* neither edge 0: its x at least 1 */
        r->light.edge[i / 3][i % 3] =
            (int32_t)rnd_range(i % 3 ? -GT_AREA_EDGE_MAX : 1, GT_AREA_EDGE_MAX);
    break;
  case R_CAMERA:
    r->cam.width = (uint16_t)rnd_range(1, GT_PIXEL_MAX);
    r->cam.height = (uint16_t)rnd_range(1, GT_PIXEL_MAX);
    for (i = 0; i < 3; i++) {
      r->cam.eye[i] = (int32_t)rnd_range(S32);
      r->cam.forward[i] = (int32_t)rnd_range(S32);
      r->cam.right[i] = (int32_t)rnd_range(S32);
      r->cam.down[i] = (int32_t)rnd_range(S32);
    }
    r->cam.lens_radius = r->cam.lens_slope = 0;
    if (rnd(2)) { /* half of them with a lens */
      r->cam.lens_radius = (int32_t)rnd_range(1, GT_LENS_RADIUS_MAX);
      r->cam.lens_slope = (int32_t)rnd_range(0, GT_LENS_SLOPE_MAX);
    }
    break;
  case R_CONE:
    r->cone.id = (uint32_t)rnd_range(0, GT_SURFACE_ID_MAX);
    r->cone.material = (uint8_t)rnd_range(0, 255);
    for (i = 0; i < 8; i++)
      r->cone.end[i / 4][i % 4] = (uint16_t)rnd_range(0, 65535);
    if (!memcmp(r->cone.end[0], r->cone.end[1], 3 * sizeof(uint16_t)))
      r->cone.end[GT_CONE_APEX][0] ^= 1; /* an axis */
    if (r->cone.end[0][GT_CONE_RADIUS] == 0 && r->cone.end[1][GT_CONE_RADIUS] == 0)
      r->cone.end[1][GT_CONE_RADIUS] = 1; /* a radius */
    break;
  case R_PATCH:
    r->patch.id = (uint32_t)rnd_range(0, GT_SURFACE_ID_MAX);
    r->patch.material = (uint8_t)rnd_range(0, 255);
    rnd_q14_vec(r->patch.normal);
    r->patch.offset = (int32_t)rnd_range(S32);
    for (i = 0; i < GT_PATCH_VERTS; i++) {
      int k;
      for (k = 0; k < 3; k++)
        r->patch.verts[i][k] = (uint16_t)rnd_range(0, 65535);
      rnd_q14_vec(r->patch.vnormal[i]);
    }
    break;
  case R_FOG:
    for (i = 0; i < 3; i++)
      r->fog.color[i] = (uint16_t)rnd_range(0, 65535);
    r->fog.density = (uint32_t)rnd_range(1, 0x7FFFFFFF);
    r->fog.base = (int32_t)rnd_range(-0x3FFFFFFF, 0x3FFFFFFF);
    r->fog.thickness = rnd(2) ? 0u : (uint32_t)rnd_range(1, GT_FOG_THICKNESS_MAX);
    rnd_q14_vec(r->fog.up);
    break;
  case R_MOTION: { /* around a random sphere */
    static uint8_t inner[GT_SPHERE_REC_BYTES];
    any_rec sph;
    rnd_rec(R_SPHERE, &sph, NULL);
    for (i = 0; i < 3; i++)
      r->motion.end[i] = (uint16_t)rnd_range(0, 65535);
    r->motion.rec = inner;
    r->motion.rec_len = (size_t)gt_sphere_encode(&sph.sph, inner, sizeof inner);
    break;
  }
  default:
    break;
  }
}

static size_t rec_size(int kind, const any_rec *r) {
  switch (kind) {
  case R_RAY:
    return GT_RAY_PACKET_BYTES;
  case R_RETURN:
    return GT_RETURN_PACKET_BYTES;
  case R_SPHERE:
    return GT_SPHERE_REC_BYTES;
  case R_POLYGON:
    return gt_polygon_rec_bytes(r->poly.nverts);
  case R_MATERIAL:
    return r->mat.gloss || r->mat.translucency ? GT_LOBE_MATERIAL_REC_BYTES : GT_MATERIAL_REC_BYTES;
  case R_LIGHT:
    return r->light.shape ? GT_AREA_LIGHT_REC_BYTES : GT_LIGHT_REC_BYTES;
  case R_CAMERA:
    return r->cam.lens_radius ? GT_CAMERA_LENS_REC_BYTES : GT_CAMERA_REC_BYTES;
  case R_CONE:
    return GT_CONE_REC_BYTES;
  case R_PATCH:
    return GT_PATCH_REC_BYTES;
  case R_FOG:
    return GT_FOG_REC_BYTES;
  case R_MOTION:
    return GT_MOTION_HEAD_BYTES + r->motion.rec_len;
  default:
    return 0;
  }
}

static uint16_t rnd_verts[GT_POLY_MAX_VERTS][3];

/* decode(encode(x)) == x and encode(decode(b)) == b for one record. */
static const char *round_trip(int kind, const any_rec *r) {
  static sentinel_out got;
  static uint8_t a[MAX_BYTES], b[MAX_BYTES];
  size_t n = rec_size(kind, r);
  int rc = encode_rec(kind, r, a, sizeof a);
  if (rc != (int)n)
    return gt_test_fmt("%s encode returned %d (%s)", rec_names[kind], rc, err_name(rc));
  if (gt_wire_packet_type(a, n) != rec_pkt_type[kind])
    return gt_test_fmt("%s encodes with the wrong type bits", rec_names[kind]);
  sentinel_fill(&got);
  rc = decode_rec(kind, a, n, &got.rec, GT_POLY_MAX_VERTS);
  if (rc != GT_OK)
    return gt_test_fmt("%s decode of %s gave %s", rec_names[kind], to_hex(a, n), err_name(rc));
  if (!rec_equal(kind, &got.rec, r))
    return gt_test_fmt("%s decode(encode(x)) != x for %s", rec_names[kind], to_hex(a, n));
  rc = encode_rec(kind, &got.rec, b, sizeof b);
  if (rc != (int)n || memcmp(a, b, n) != 0)
    return gt_test_fmt("%s re-encode differs for %s", rec_names[kind], to_hex(a, n));
  return NULL;
}

static void test_random_round_trip(void) {
  static any_rec r;
  int i, kind;
  const char *m;
  for (i = 0; i < RANDOM_ROUNDS; i++) {
    /* every round: one ray, one return and one set-up record (the
     * kinds in turn) */
    rnd_rec(R_RAY, &r, rnd_verts);
    m = round_trip(R_RAY, &r);
    GT_CHECK(m == NULL, "round %d: %s", i, m);
    rnd_rec(R_RETURN, &r, rnd_verts);
    m = round_trip(R_RETURN, &r);
    GT_CHECK(m == NULL, "round %d: %s", i, m);
    kind = R_SPHERE + i % (R_COUNT - R_SPHERE);
    rnd_rec(kind, &r, rnd_verts);
    m = round_trip(kind, &r);
    GT_CHECK(m == NULL, "round %d: %s", i, m);
  }
}

/* A single-bit error in a ray header must be caught or give a different
 * ray, never an identical-looking one (and never a crash). Every byte is
 * flipped, not only the two header bytes, since the check is cheap. */
static void test_ray_bit_flips(void) {
  static any_rec orig, got, pattern;
  uint8_t enc[GT_RAY_PACKET_BYTES], again[GT_RAY_PACKET_BYTES];
  int i, bit, rc;
  long header_rejects = 0, header_accepts = 0;
  memset(&pattern, 0xA5, sizeof pattern);
  for (i = 0; i < RANDOM_ROUNDS; i++) {
    rnd_rec(R_RAY, &orig, NULL);
    GT_CHECK(gt_ray_encode(&orig.ray, enc) == GT_RAY_PACKET_BYTES, "encode failed");
    for (bit = 0; bit < 8 * GT_RAY_PACKET_BYTES; bit++) {
      enc[bit / 8] ^= (uint8_t)(1u << (bit % 8));
      /* a ray-sized sentinel: 16M decodes make the full one too slow */
      memcpy(&got.ray, &pattern.ray, sizeof got.ray);
      rc = gt_ray_decode(enc, sizeof enc, &got.ray);
      if (rc == GT_OK) {
        GT_CHECK(!rec_equal(R_RAY, &got, &orig), "flip of bit %d decodes to the same ray", bit);
        GT_CHECK(gt_ray_encode(&got.ray, again) == GT_RAY_PACKET_BYTES &&
                     memcmp(again, enc, sizeof enc) == 0,
                 "flipped packet %s does not re-encode to itself", to_hex(enc, sizeof enc));
        header_accepts += bit < 16;
      } else {
        GT_CHECK(rc == GT_EINVAL, "flip of bit %d gave %s", bit, err_name(rc));
        GT_CHECK(memcmp(&got.ray, &pattern.ray, sizeof got.ray) == 0,
                 "rejected flip wrote the output");
        header_rejects += bit < 16;
      }
      enc[bit / 8] ^= (uint8_t)(1u << (bit % 8));
    }
  }
  /* Both outcomes must actually occur, or the test is not testing much. */
  GT_CHECK(header_rejects > 0 && header_accepts > 0, "header flips: %ld rejected, %ld accepted",
           header_rejects, header_accepts);
}

/* Random byte strings of about the right length: never a crash, never a
 * write on rejection, and anything accepted is canonical (re-encodes to
 * exactly the same bytes). */
static void test_random_bytes(void) {
  static sentinel_out got;
  static uint8_t buf[MAX_BYTES], again[MAX_BYTES];
  static const uint8_t headers[R_COUNT] = {0,    0x40, 0x80, 0xC1, 0xC2, 0xC3,
                                           0xC4, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA};
  int i, kind, rc;
  long accepted[R_COUNT] = {0};
  for (i = 0; i < RANDOM_ROUNDS; i++) {
    for (kind = R_RAY; kind < R_COUNT; kind++) {
      size_t n, j, base;
      unsigned nv = 0;
      if (kind == R_POLYGON) {
        nv = rnd(8);
        base = 16 + 6 * (size_t)nv;
      } else {
        any_rec dummy;
        memset(&dummy, 0, sizeof dummy);
        base = rec_size(kind, &dummy);
      }
      n = base + rnd(5) - 2u; /* base-2 .. base+2 (base >= 10) */
      for (j = 0; j < n; j++)
        buf[j] = (uint8_t)gt_test_rand64();
      /* Bias towards inputs that get past the header checks. */
      if (rnd(4) != 0) {
        if (kind == R_RAY)
          buf[0] = (uint8_t)(0x40 | (buf[0] & 0x3F)), buf[1] &= 0xFC;
        else
          buf[0] = headers[kind];
        if (kind == R_POLYGON)
          buf[5] = (uint8_t)nv;
        if (kind == R_RAY)
          for (j = 11; j < 17; j += 2) /* dir high bytes within +-1.0 */
            buf[j] = (uint8_t)(rnd(2) ? buf[j] & 0x3F : buf[j] | 0xC0);
        if (kind == R_CAMERA)
          buf[1] &= 0x0F, buf[3] &= 0x0F;
        if (kind == R_LIGHT)
          buf[1] &= 0x0F;
        if (kind == R_POLYGON)
          for (j = 6; j < 12 && j < n; j += 2)
            buf[j] = (uint8_t)(rnd(2) ? buf[j] & 0x3F : buf[j] | 0xC0);
        if (kind == R_FOG && n >= GT_FOG_REC_BYTES) { /* thickness < 2^16, half of them 0 */
          buf[15] = buf[16] = 0;
          if (rnd(2))
            buf[17] = buf[18] = 0;
        }
        if (kind == R_MOTION && n > GT_MOTION_HEAD_BYTES) /* around a sphere's header */
          buf[GT_MOTION_HEAD_BYTES] = 0xC1;
        if (kind == R_PATCH) /* plane and vertex normals within +-1.0 */
          for (j = 5; j < n; j += 2)
            if (j < 11 || j >= 33)
              buf[j] = (uint8_t)(rnd(2) ? buf[j] & 0x3F : buf[j] | 0xC0);
      }
      sentinel_fill(&got);
      rc = decode_rec(kind, buf, n, &got.rec, GT_POLY_MAX_VERTS);
      if (rc == GT_OK) {
        accepted[kind]++;
        GT_CHECK(n == rec_size(kind, &got.rec), "%s accepted %d bytes", rec_names[kind], (int)n);
        rc = encode_rec(kind, &got.rec, again, sizeof again);
        GT_CHECK(rc == (int)n && memcmp(again, buf, n) == 0, "%s %s is not canonical",
                 rec_names[kind], to_hex(buf, n));
      } else {
        GT_CHECK(rc == GT_EINVAL || rc == GT_ESHORT, "%s gave %s", rec_names[kind], err_name(rc));
        GT_CHECK(sentinel_intact(&got), "%s rejected %s but wrote the output", rec_names[kind],
                 to_hex(buf, n));
      }
    }
  }
  for (kind = R_RAY; kind < R_COUNT; kind++)
    GT_CHECK(accepted[kind] > 0, "no random %s was ever accepted", rec_names[kind]);
}

/* ---- encoder range checks (the decoder's rules, applied on the way out) ----
 */

static int enc_rc(int kind, const any_rec *r) {
  static uint8_t out[MAX_BYTES];
  int i, rc;
  memset(out, 0xEE, sizeof out);
  rc = encode_rec(kind, r, out, sizeof out);
  /* a refused encode writes nothing */
  for (i = 0; rc < 0 && i < MAX_BYTES; i++)
    if (out[i] != 0xEE)
      return 99;
  return rc;
}

static void test_encode_rejects(void) {
  static any_rec base, r;
  static uint16_t verts[GT_POLY_MAX_VERTS][3];
  int k;

  rnd_rec(R_RAY, &base, NULL);
#define RAY_BAD(stmt)                                                                              \
  do {                                                                                             \
    r = base;                                                                                      \
    stmt;                                                                                          \
    GT_CHECK(enc_rc(R_RAY, &r) == GT_EINVAL, "ray encoder accepted %s", #stmt);                    \
  } while (0)
  RAY_BAD(r.ray.kind = 4);
  RAY_BAD(r.ray.depth = 16);
  RAY_BAD(r.ray.light = 16);
  RAY_BAD(r.ray.route = 3);
  RAY_BAD(r.ray.px = 4096);
  RAY_BAD(r.ray.py = 4096);
  RAY_BAD(r.ray.px = 65535);
  for (k = 0; k < 3; k++) {
    RAY_BAD(r.ray.dir[k] = 16385);
    RAY_BAD(r.ray.dir[k] = -16385);
    RAY_BAD(r.ray.dir[k] = INT16_MIN);
    RAY_BAD(r.ray.dir[k] = INT16_MAX);
  }
  RAY_BAD(r.ray.dir[0] = r.ray.dir[1] = r.ray.dir[2] = 0);
  GT_CHECK(gt_ray_encode(NULL, (uint8_t[GT_RAY_PACKET_BYTES]){0}) == GT_EINVAL, "NULL ray");

  rnd_rec(R_RETURN, &base, NULL);
  r = base;
  r.ret.px = 4096;
  GT_CHECK(enc_rc(R_RETURN, &r) == GT_EINVAL, "return px 4096");
  r = base;
  r.ret.py = 4096;
  GT_CHECK(enc_rc(R_RETURN, &r) == GT_EINVAL, "return py 4096");

  rnd_rec(R_SPHERE, &base, NULL);
  r = base;
  r.sph.radius = 0;
  GT_CHECK(enc_rc(R_SPHERE, &r) == GT_EINVAL, "sphere radius 0");
  r = base;
  r.sph.id = GT_SURFACE_ID_MAX + 1;
  GT_CHECK(enc_rc(R_SPHERE, &r) == GT_EINVAL, "sphere id 2^24");

  rnd_rec(R_POLYGON, &base, verts);
  for (k = 0; k < 3; k++) {
    r = base;
    r.poly.nverts = (uint8_t)k;
    GT_CHECK(enc_rc(R_POLYGON, &r) == GT_EINVAL, "polygon nverts %d", k);
  }
  r = base;
  r.poly.id = GT_SURFACE_ID_MAX + 1;
  GT_CHECK(enc_rc(R_POLYGON, &r) == GT_EINVAL, "polygon id 2^24");
  r = base;
  r.poly.verts = NULL;
  GT_CHECK(enc_rc(R_POLYGON, &r) == GT_EINVAL, "polygon without verts");
  r = base;
  r.poly.normal[0] = r.poly.normal[1] = r.poly.normal[2] = 0;
  GT_CHECK(enc_rc(R_POLYGON, &r) == GT_EINVAL, "polygon zero normal");
  r = base;
  r.poly.normal[1] = -16385;
  GT_CHECK(enc_rc(R_POLYGON, &r) == GT_EINVAL, "polygon normal -16385");

  rnd_rec(R_MATERIAL, &base, NULL);
  r = base;
  r.mat.ior = 0;
  GT_CHECK(enc_rc(R_MATERIAL, &r) == GT_EINVAL, "material ior 0");

  rnd_rec(R_LIGHT, &base, NULL);
  r = base;
  r.light.index = 16;
  GT_CHECK(enc_rc(R_LIGHT, &r) == GT_EINVAL, "light index 16");

  rnd_rec(R_CAMERA, &base, NULL);
  r = base;
  r.cam.width = 0;
  GT_CHECK(enc_rc(R_CAMERA, &r) == GT_EINVAL, "camera width 0");
  r = base;
  r.cam.height = 4097;
  GT_CHECK(enc_rc(R_CAMERA, &r) == GT_EINVAL, "camera height 4097");

  rnd_rec(R_CONE, &base, NULL);
  r = base;
  memcpy(r.cone.end[GT_CONE_APEX], r.cone.end[GT_CONE_BASE], 3 * sizeof(uint16_t));
  GT_CHECK(enc_rc(R_CONE, &r) == GT_EINVAL, "cone with base == apex");
  r = base;
  r.cone.end[0][GT_CONE_RADIUS] = r.cone.end[1][GT_CONE_RADIUS] = 0;
  GT_CHECK(enc_rc(R_CONE, &r) == GT_EINVAL, "cone with both radii 0");
  r = base;
  r.cone.id = GT_SURFACE_ID_MAX + 1;
  GT_CHECK(enc_rc(R_CONE, &r) == GT_EINVAL, "cone id 2^24");
  GT_CHECK(gt_cone_decode(NULL, 21, &r.cone) == GT_EINVAL, "NULL cone buffer");

  rnd_rec(R_PATCH, &base, NULL);
  for (k = 0; k < 3; k++) {
    r = base;
    r.patch.vnormal[k][0] = r.patch.vnormal[k][1] = r.patch.vnormal[k][2] = 0;
    GT_CHECK(enc_rc(R_PATCH, &r) == GT_EINVAL, "patch vertex normal %d zero", k);
    r = base;
    r.patch.vnormal[k][k] = 16385;
    GT_CHECK(enc_rc(R_PATCH, &r) == GT_EINVAL, "patch vertex normal %d component 16385", k);
  }
  r = base;
  r.patch.normal[2] = -16385;
  GT_CHECK(enc_rc(R_PATCH, &r) == GT_EINVAL, "patch plane normal -16385");
  r = base;
  r.patch.id = GT_SURFACE_ID_MAX + 1;
  GT_CHECK(enc_rc(R_PATCH, &r) == GT_EINVAL, "patch id 2^24");
  GT_CHECK(gt_patch_decode(NULL, 51, &r.patch) == GT_EINVAL, "NULL patch buffer");

  rnd_rec(R_MOTION, &base, NULL);
  {
    static const uint8_t material[GT_MATERIAL_REC_BYTES] = {0xC3, 0, 0, 0, 0, 0, 0, 0, 0,
                                                            0,    0, 0, 0, 0, 0, 0, 0, 1};
    uint8_t wrapped[64];
    r = base;
    r.motion.rec = material;
    r.motion.rec_len = sizeof material;
    GT_CHECK(enc_rc(R_MOTION, &r) == GT_EINVAL, "a motion around a material");
    r = base;
    GT_CHECK(gt_motion_encode(&r.motion, wrapped, sizeof wrapped) > 0, "a motion around a sphere");
    r.motion.rec = wrapped; /* around a motion */
    r.motion.rec_len = GT_MOTION_HEAD_BYTES + base.motion.rec_len;
    GT_CHECK(enc_rc(R_MOTION, &r) == GT_EINVAL, "a motion around a motion");
    r.motion.rec = NULL;
    GT_CHECK(enc_rc(R_MOTION, &r) == GT_EINVAL, "a motion around nothing");
  }
  GT_CHECK(gt_motion_decode(NULL, 14, &r.motion) == GT_EINVAL, "NULL motion buffer");

  /* A bad field is reported as such even when the buffer is also small. */
  r = base;
  r.cam.width = 0;
  GT_CHECK(gt_camera_encode(&r.cam, (uint8_t[1]){0}, 1) == GT_EINVAL, "EINVAL before ESHORT");
}

static void test_misc_api(void) {
  static const uint8_t ray_hdr[1] = {0x40};
  gt_ray_packet ray;
  gt_polygon_rec poly;
  GT_CHECK(gt_polygon_rec_bytes(3) == 34, "3 verts: %zu", gt_polygon_rec_bytes(3));
  GT_CHECK(gt_polygon_rec_bytes(GT_POLY_MAX_VERTS) == 16 + 6 * 255, "255 verts");
  GT_CHECK(gt_polygon_rec_bytes(GT_POLY_MAX_VERTS + 1) == 0, "256 verts is not sendable");
  GT_CHECK(gt_wire_packet_type(NULL, 0) == GT_ESHORT, "len 0 is ESHORT even without a buffer");
  GT_CHECK(gt_wire_packet_type(NULL, 1) == GT_EINVAL, "NULL buffer");
  GT_CHECK(gt_ray_decode(NULL, 20, &ray) == GT_EINVAL, "NULL ray buffer");
  GT_CHECK(gt_ray_decode(ray_hdr, 1, NULL) == GT_EINVAL, "NULL ray output");
  poly.verts = NULL;
  {
    /* a valid triangle, decoded without room for its vertices */
    static const uint8_t tri[34] = {0xC2, 0, 0, 1, 2, 3, 0, 0, 0, 0, 0x40, 0};
    GT_CHECK(gt_polygon_decode(tri, sizeof tri, &poly, 3) == GT_EINVAL, "NULL verts");
  }
}

int main(void) {
  GT_RUN(test_vectors_type);
  GT_RUN(test_vectors_ray);
  GT_RUN(test_vectors_return);
  GT_RUN(test_vectors_setup);
  GT_RUN(test_vectors_invalid);
  GT_RUN(test_vector_coverage);
  GT_RUN(test_random_round_trip);
  GT_RUN(test_ray_bit_flips);
  GT_RUN(test_random_bytes);
  GT_RUN(test_encode_rejects);
  GT_RUN(test_misc_api);
  GT_TEST_EXIT();
}
