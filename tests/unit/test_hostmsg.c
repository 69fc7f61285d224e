/*
 * test_hostmsg.c - the host-message codec (protocol/gt_hostmsg.c) against
 * the shared vectors in protocol/vectors/hostmsg.hex (format: the file's
 * head and docs/protocol.md; protocol/python/test_gthostmsg.py checks the
 * same file against the Python twin), plus randomised round trips and
 * random byte strings.
 *
 * Runs from the repository root (tests/run.sh does), so the vector file
 * is opened by relative path.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gt_hostmsg.h"
#include "gt_test.h"
#include "gt_vectors.h"

#define VEC_FILE "protocol/vectors/hostmsg.hex"
#define MAX_BYTES 512
#define RANDOM_ROUNDS 20000

/* ---- message kinds as the vector file names them ---- */
enum {
  K_TYPE,
  K_REQUEST,
  K_PIXELS_END,
  K_CONFIG,
  K_MATERIAL,
  K_LIGHT,
  K_CAMERA,
  K_SURFACE,
  K_STATUS,
  K_COUNTERS,
  K_LINK,
  K_PIXELS,
  K_ERROR,
  K_IDENTIFY,
  K_COUNT
};
static const char *const kind_names[K_COUNT + 1] = {
    "type",   "request",  "pixels_end", "config", "material", "light",    "camera", "surface",
    "status", "counters", "link",       "pixels", "error",    "identify", NULL};

typedef union {
  uint8_t type;
  gt_hm_config config;
  gt_material_rec material;
  gt_light_rec light;
  gt_camera_rec camera;
  gt_hm_surface surface;
  gt_hm_status status;
  gt_hm_counters counters;
  gt_hm_link link;
  gt_hm_pixels pixels;
  gt_hm_error error;
  gt_hm_identify identify;
} any_msg;

/* ---- the fields each kind's vectors give, and where they lie in its
 * struct (written for this test from gt_hostmsg.h, apart from the
 * codec's own layout tables) ---- */
typedef struct {
  const char *key;
  size_t at;      /* offsetof */
  unsigned width; /* member bytes: 1, 2, 4 */
  unsigned count; /* values in the vector (an array member) */
  int is_signed;  /* int32_t member */
} tfield;
#define TF(type, key, m, w, n)                                                                     \
  { key, offsetof(type, m), w, n, 0 }
#define TS(type, key, m)                                                                           \
  { key, offsetof(type, m), 4, 1, 1 }

static const tfield config_tf[] = {TF(gt_hm_config, "id", id, 2, 1),
                                   TF(gt_hm_config, "cell", cell, 1, 3),
                                   TF(gt_hm_config, "dims", dims, 1, 3),
                                   TF(gt_hm_config, "width", width, 2, 1),
                                   TF(gt_hm_config, "height", height, 2, 1),
                                   TF(gt_hm_config, "max_depth", max_depth, 1, 1),
                                   TF(gt_hm_config, "nlights", nlights, 1, 1),
                                   TF(gt_hm_config, "nmaterials", nmaterials, 2, 1),
                                   TF(gt_hm_config, "ambient", ambient, 2, 1),
                                   TF(gt_hm_config, "background", background, 2, 3),
                                   TF(gt_hm_config, "mailbox", mailbox_bytes, 4, 1),
                                   TF(gt_hm_config, "flags", flags, 1, 1),
                                   {NULL, 0, 0, 0, 0}};
static const tfield status_tf[] = {TF(gt_hm_status, "emitted", emitted, 4, 1),
                                   TF(gt_hm_status, "consumed", consumed, 4, 1),
                                   TF(gt_hm_status, "pending", pending, 4, 1),
                                   TF(gt_hm_status, "generated", generated, 4, 1),
                                   TF(gt_hm_status, "arena_peak", arena_peak, 4, 1),
                                   TF(gt_hm_status, "arena_needed", arena_needed, 4, 1),
                                   TF(gt_hm_status, "arena_cap", arena_cap, 4, 1),
                                   TF(gt_hm_status, "flags", flags, 1, 1),
                                   TF(gt_hm_status, "surfaces", surfaces, 4, 1),
                                   TS(gt_hm_status, "last_error", last_error),
                                   TF(gt_hm_status, "error_link", error_link, 1, 1),
                                   TF(gt_hm_status, "selfq_peak", selfq_peak, 4, 1),
                                   {NULL, 0, 0, 0, 0}};
static const tfield counters_tf[] = {TF(gt_hm_counters, "values", value, 4, GT_CTR_COUNT),
                                     {NULL, 0, 0, 0, 0}};
static const tfield link_tf[] = {TF(gt_hm_link, "values", value, 4, GT_HM_LINK_FIELDS),
                                 {NULL, 0, 0, 0, 0}};
static const tfield pixels_tf[] = {TF(gt_hm_pixels, "y", y, 2, 1),
                                   TF(gt_hm_pixels, "x0", x0, 2, 1),
                                   TF(gt_hm_pixels, "count", count, 2, 1),
                                   {NULL, 0, 0, 0, 0}};
static const tfield error_tf[] = {
    TF(gt_hm_error, "rejected", rejected, 1, 1), TS(gt_hm_error, "code", code), {NULL, 0, 0, 0, 0}};
static const tfield identify_tf[] = {TF(gt_hm_identify, "protocol", protocol, 1, 1),
                                     TF(gt_hm_identify, "fw_major", fw_major, 1, 1),
                                     TF(gt_hm_identify, "fw_minor", fw_minor, 1, 1),
                                     TF(gt_hm_identify, "cpu", cpu, 1, 1),
                                     TF(gt_hm_identify, "node_ram", node_ram, 4, 1),
                                     TF(gt_hm_identify, "arena", arena, 4, 1),
                                     TF(gt_hm_identify, "mailbox", mailbox_bytes, 2, 1),
                                     TF(gt_hm_identify, "link_mask", link_mask, 1, 1),
                                     TF(gt_hm_identify, "flags", flags, 2, 1),
                                     TF(gt_hm_identify, "id", id, 2, 1),
                                     TF(gt_hm_identify, "cell", cell, 1, 3),
                                     TF(gt_hm_identify, "dims", dims, 1, 3),
                                     TF(gt_hm_identify, "max_depth", max_depth, 1, 1),
                                     {NULL, 0, 0, 0, 0}};
static const tfield request_tf[] = {{"type", 0, 1, 1, 0}, {NULL, 0, 0, 0, 0}};
static const tfield no_tf[] = {{NULL, 0, 0, 0, 0}};

static const tfield *fields_of(int kind) {
  switch (kind) {
  case K_TYPE:
  case K_REQUEST:
    return request_tf;
  case K_CONFIG:
    return config_tf;
  case K_STATUS:
    return status_tf;
  case K_COUNTERS:
    return counters_tf;
  case K_LINK:
    return link_tf;
  case K_PIXELS:
    return pixels_tf;
  case K_ERROR:
    return error_tf;
  case K_IDENTIFY:
    return identify_tf;
  default:
    return no_tf;
  }
}

static int is_record_kind(int kind) {
  return kind >= K_MATERIAL && kind <= K_SURFACE;
}

static uint32_t member_get(const void *s, const tfield *f, unsigned k) {
  const uint8_t *p = (const uint8_t *)s + f->at + k * f->width;
  uint8_t u8;
  uint16_t u16;
  uint32_t u32;
  switch (f->width) {
  case 1:
    memcpy(&u8, p, 1);
    return u8;
  case 2:
    memcpy(&u16, p, 2);
    return u16;
  default:
    memcpy(&u32, p, 4);
    return u32;
  }
}

static void member_set(void *s, const tfield *f, unsigned k, uint32_t v) {
  uint8_t *p = (uint8_t *)s + f->at + k * f->width;
  uint8_t u8 = (uint8_t)v;
  uint16_t u16 = (uint16_t)v;
  switch (f->width) {
  case 1:
    memcpy(p, &u8, 1);
    break;
  case 2:
    memcpy(p, &u16, 2);
    break;
  default:
    memcpy(p, &v, 4);
  }
}

/* ---- codec dispatch ---- */

static uint16_t verts[GT_POLY_MAX_VERTS][3];

static int decode_exact(int kind, const uint8_t *b, size_t n, any_msg *m, unsigned maxverts) {
  switch (kind) {
  case K_TYPE: {
    int t = gt_hm_type(b, n);
    if (t >= 0)
      m->type = (uint8_t)t;
    return t < 0 ? t : GT_OK;
  }
  case K_REQUEST:
    return gt_hm_request_decode(b, n, &m->type);
  case K_PIXELS_END:
    return gt_hm_pixels_end_decode(b, n);
  case K_CONFIG:
    return gt_hm_config_decode(b, n, &m->config);
  case K_MATERIAL:
    return gt_hm_material_decode(b, n, &m->material);
  case K_LIGHT:
    return gt_hm_light_decode(b, n, &m->light);
  case K_CAMERA:
    return gt_hm_camera_decode(b, n, &m->camera);
  case K_SURFACE:
    return gt_hm_surface_decode(b, n, &m->surface, verts, maxverts);
  case K_STATUS:
    return gt_hm_status_decode(b, n, &m->status);
  case K_COUNTERS:
    return gt_hm_counters_decode(b, n, &m->counters);
  case K_LINK:
    return gt_hm_link_decode(b, n, &m->link);
  case K_PIXELS:
    return gt_hm_pixels_decode(b, n, &m->pixels);
  case K_ERROR:
    return gt_hm_error_decode(b, n, &m->error);
  case K_IDENTIFY:
    return gt_hm_identify_decode(b, n, &m->identify);
  default:
    return GT_EINVAL;
  }
}

/* Decoders get a heap copy of exactly n bytes (gt_heap_exact). */
static int decode_msg(int kind, const uint8_t *b, size_t n, any_msg *m, unsigned maxverts) {
  uint8_t *copy = gt_heap_exact(b, n);
  if (!copy)
    return GT_ENOMEM;
  int rc = decode_exact(kind, copy, n, m, maxverts);
  free(copy);
  return rc;
}

static int encode_exact(int kind, const any_msg *m, uint8_t *out, size_t cap) {
  switch (kind) {
  case K_REQUEST:
    return gt_hm_request_encode(m->type, out, cap);
  case K_PIXELS_END:
    return gt_hm_pixels_end_encode(out, cap);
  case K_CONFIG:
    return gt_hm_config_encode(&m->config, out, cap);
  case K_MATERIAL:
    return gt_hm_material_encode(&m->material, out, cap);
  case K_LIGHT:
    return gt_hm_light_encode(&m->light, out, cap);
  case K_CAMERA:
    return gt_hm_camera_encode(&m->camera, out, cap);
  case K_SURFACE:
    return gt_hm_surface_encode(&m->surface, out, cap);
  case K_STATUS:
    return gt_hm_status_encode(&m->status, out, cap);
  case K_COUNTERS:
    return gt_hm_counters_encode(&m->counters, out, cap);
  case K_LINK:
    return gt_hm_link_encode(&m->link, out, cap);
  case K_PIXELS:
    return gt_hm_pixels_encode(&m->pixels, out, cap);
  case K_ERROR:
    return gt_hm_error_encode(&m->error, out, cap);
  case K_IDENTIFY:
    return gt_hm_identify_encode(&m->identify, out, cap);
  default:
    return GT_EINVAL;
  }
}

/* The encoder writes into exactly cap bytes of heap. */
static int encode_msg(int kind, const any_msg *m, uint8_t *out, size_t cap) {
  uint8_t *tmp = gt_heap_exact(out, cap);
  if (!tmp)
    return GT_ENOMEM;
  int rc = encode_exact(kind, m, tmp, cap);
  gt_heap_return(tmp, out, cap);
  return rc;
}

/* The room an encoder asks for: the message, and for PIXELS the longest
 * code of its count pixels. */
static size_t room_for(int kind, const any_msg *m, size_t len) {
  return kind == K_PIXELS ? GT_HM_PIXELS_HEADER_BYTES + GT_RLE_MAX_BYTES(m->pixels.count) : len;
}

/* The wire record of a record message's struct, re-encoded: how two of
 * them are compared (test_wire.c checks the record codec field by field). */
static int record_bytes(int kind, const any_msg *m, uint8_t *out, size_t cap) {
  uint8_t msg[MAX_BYTES];
  gt_hm_record r;
  int n = encode_exact(kind, m, msg, sizeof msg);
  if (n < 0)
    return n;
  if (gt_hm_record_decode(msg, (size_t)n, &r) != GT_OK || r.rec_len == 0 || r.rec_len > cap)
    return GT_EINVAL;
  memcpy(out, r.rec, r.rec_len);
  return (int)r.rec_len;
}

static int same_msg(int kind, const any_msg *a, const any_msg *b) {
  if (is_record_kind(kind)) {
    uint8_t ra[MAX_BYTES], rb[MAX_BYTES];
    int na = record_bytes(kind, a, ra, sizeof ra), nb = record_bytes(kind, b, rb, sizeof rb);
    return na > 0 && na == nb && memcmp(ra, rb, (size_t)na) == 0;
  }
  for (const tfield *f = fields_of(kind); f->key; f++)
    for (unsigned k = 0; k < f->count; k++)
      if (member_get(a, f, k) != member_get(b, f, k))
        return 0;
  if (kind == K_PIXELS)
    return memcmp(a->pixels.rgb, b->pixels.rgb, 3u * a->pixels.count) == 0;
  return 1;
}

/* ---- the vector file ---- */

typedef gt_vec vec_t;
typedef gt_vec_ints ival;
static const char *const hex_keys[] = {"hex", "rec", "rgb", NULL};
static const gt_vec_format hostmsg_format = {kind_names, hex_keys, MAX_BYTES};

#define find_i gt_vec_find_i

/* The vector's hex value key, or no bytes. */
static const gt_vec_bytes *bytes_of(const vec_t *v, const char *key) {
  static const uint8_t nothing[1];
  static const gt_vec_bytes none = {"", nothing, 0};
  const gt_vec_bytes *b = gt_vec_find_b(v, key);
  return b ? b : &none;
}

static unsigned maxverts_of(vec_t *v) {
  ival *f = find_i(v, "maxverts");
  if (f)
    f->used = 1;
  return f ? (unsigned)f->v[0] : GT_POLY_MAX_VERTS;
}

/* The struct the vector's fields describe (every field of the kind given,
 * each in range of its member, and no others). */
static const char *fields_to_msg(vec_t *v, any_msg *m) {
  const gt_vec_bytes *rgb = gt_vec_find_b(v, "rgb");
  memset(m, 0, sizeof *m);
  for (const tfield *f = fields_of(v->kind); f->key; f++) {
    ival *iv = find_i(v, f->key);
    if (!iv)
      return gt_test_fmt("no %s", f->key);
    iv->used = 1;
    if (iv->n != f->count)
      return gt_test_fmt("%s: %u values, expected %u", f->key, iv->n, f->count);
    for (unsigned k = 0; k < f->count; k++) {
      long long x = iv->v[k];
      long long lo = f->is_signed ? -2147483648LL : 0;
      long long hi = f->is_signed ? 2147483647LL : (long long)((1ULL << (8 * f->width)) - 1);
      if (x < lo || x > hi)
        return gt_test_fmt("%s=%lld does not fit its member", f->key, x);
      member_set(m, f, k, (uint32_t)x);
    }
  }
  if (v->kind == K_PIXELS) {
    if (!rgb || rgb->n > sizeof m->pixels.rgb || rgb->n != 3u * m->pixels.count)
      return gt_test_fmt("rgb= must hold count pixels (at most %u)", GT_HM_PIXELS_PER_MSG);
    memcpy(m->pixels.rgb, rgb->b, rgb->n);
  }
  return NULL;
}

static int has_fields(vec_t *v) {
  for (int i = 0; i < v->ni; i++)
    if (strcmp(v->iv[i].key, "maxverts") != 0)
      return 1;
  return gt_vec_find_b(v, "rgb") != NULL;
}

static const char *unused_key(vec_t *v) {
  const char *key = gt_vec_unused(v);
  return key ? gt_test_fmt("unknown field %s", key) : NULL;
}

/* The struct of a record message: its rec= decoded by the record codec. */
static const char *record_to_msg(vec_t *v, any_msg *m, unsigned maxverts) {
  const uint8_t *rec = bytes_of(v, "rec")->b;
  size_t nrec = bytes_of(v, "rec")->n;
  int rc;
  memset(m, 0, sizeof *m);
  switch (v->kind) {
  case K_MATERIAL:
    rc = gt_material_decode(rec, nrec, &m->material);
    break;
  case K_LIGHT:
    rc = gt_light_decode(rec, nrec, &m->light);
    break;
  case K_CAMERA:
    rc = gt_camera_decode(rec, nrec, &m->camera);
    break;
  default: {
    uint8_t msg[MAX_BYTES + GT_HM_RECORD_HEADER_BYTES];
    int n = gt_hm_record_encode(GT_H_SURFACE, rec, nrec, msg, sizeof msg);
    rc = n < 0 ? n : gt_hm_surface_decode(msg, (size_t)n, &m->surface, verts, maxverts);
  }
  }
  return rc == GT_OK ? NULL : gt_test_fmt("rec= is not a valid record (%d)", rc);
}

static const int record_type[K_COUNT] = {[K_MATERIAL] = GT_H_MATERIAL,
                                         [K_LIGHT] = GT_H_LIGHT,
                                         [K_CAMERA] = GT_H_CAMERA,
                                         [K_SURFACE] = GT_H_SURFACE};

#define to_hex gt_vec_hex

/* A decode that must fail with want and leave its output untouched. */
static const char *refused(int kind, const uint8_t *b, size_t n, int want, unsigned maxverts,
                           const char *what) {
  any_msg m, ref;
  memset(&m, 0xA5, sizeof m);
  memset(&ref, 0xA5, sizeof ref);
  int rc = decode_msg(kind, b, n, &m, maxverts);
  if (rc != want)
    return gt_test_fmt("%s: %s decoder gave %d, expected %d", what, kind_names[kind], rc, want);
  if (memcmp(&m, &ref, sizeof m) != 0)
    return gt_test_fmt("%s: the refused decode wrote its output", what);
  return NULL;
}

typedef struct {
  int valid[K_COUNT], invalid[K_COUNT], encoder_refusals;
  unsigned requests; /* bit t - GT_H_SETUP_END: a vector of request t */
} coverage;
static coverage cov;

/* Valid: decode, encode both ways, the length checks, no other decoder
 * takes the bytes. */
static const char *check_valid(vec_t *v) {
  const gt_vec_bytes *hexb = gt_vec_find_b(v, "hex");
  const uint8_t *hex = bytes_of(v, "hex")->b;
  size_t nhex = bytes_of(v, "hex")->n;
  const uint8_t *rec = bytes_of(v, "rec")->b;
  size_t nrec = bytes_of(v, "rec")->n;
  any_msg want, got;
  const char *why;
  unsigned maxverts = v->kind == K_SURFACE ? maxverts_of(v) : GT_POLY_MAX_VERTS;
  if (!hexb)
    return "a valid vector needs hex=";
  if (v->kind == K_TYPE) {
    ival *t = find_i(v, "type");
    if (!t || t->n != 1)
      return "no type";
    t->used = 1;
    if ((why = unused_key(v)))
      return why;
    int rc = gt_hm_type(hex, nhex);
    if (rc != t->v[0])
      return gt_test_fmt("gt_hm_type gave %d", rc);
    cov.valid[K_TYPE]++;
    return NULL;
  }
  if (is_record_kind(v->kind)) {
    if (!gt_vec_find_b(v, "rec"))
      return "a record message needs rec=";
    why = record_to_msg(v, &want, maxverts);
  } else {
    why = fields_to_msg(v, &want);
  }
  if (why || (why = unused_key(v)))
    return why;
  int rc = decode_msg(v->kind, hex, nhex, &got, maxverts);
  if (rc != GT_OK)
    return gt_test_fmt("decode gave %d", rc);
  if (!same_msg(v->kind, &got, &want))
    return "decoded to other fields";
  /* encode into exactly the room it needs, and one byte less */
  size_t need = room_for(v->kind, &want, nhex);
  uint8_t out[MAX_BYTES + 200], ref[sizeof out];
  memset(out, 0x5A, sizeof out);
  rc = encode_msg(v->kind, &want, out, need);
  if (rc < 0 || (size_t)rc != nhex || memcmp(out, hex, nhex) != 0)
    return gt_test_fmt("encode gave %d: %s", rc, to_hex(out, rc > 0 ? (size_t)rc : 0));
  memset(out, 0x5A, sizeof out);
  memcpy(ref, out, sizeof ref);
  rc = encode_msg(v->kind, &want, out, need - 1);
  if (rc != GT_ESHORT || memcmp(out, ref, sizeof out) != 0)
    return gt_test_fmt("encode with one byte too little room gave %d (or wrote)", rc);
  /* one byte less: short (PIXELS: the code then holds too few pixels) */
  if ((why = refused(v->kind, hex, nhex - 1, v->kind == K_PIXELS ? GT_EINVAL : GT_ESHORT, maxverts,
                     "less its last byte")))
    return why;
  uint8_t longer[MAX_BYTES + 1];
  memcpy(longer, hex, nhex);
  longer[nhex] = 0;
  if ((why = refused(v->kind, longer, nhex + 1, GT_EINVAL, maxverts, "plus a zero byte")))
    return why;
  /* no other message's decoder takes these bytes */
  for (int k = K_REQUEST; k < K_COUNT; k++)
    if (k != v->kind && (why = refused(k, hex, nhex, GT_EINVAL, maxverts, "another kind")))
      return why;
  if (v->kind == K_REQUEST) {
    cov.requests |= 1u << (want.type - GT_H_SETUP_END);
    if (!gt_hm_is_request(want.type) || gt_hm_is_record(want.type))
      return "gt_hm_is_request / gt_hm_is_record";
  }
  if (is_record_kind(v->kind)) {
    gt_hm_record r;
    unsigned type = (unsigned)record_type[v->kind];
    if (gt_hm_record_decode(hex, nhex, &r) != GT_OK || r.type != type || r.rec_len != nrec ||
        memcmp(r.rec, rec, nrec) != 0 || !gt_hm_is_record(type))
      return "gt_hm_record_decode";
    memset(out, 0x5A, sizeof out);
    rc = gt_hm_record_encode(type, rec, nrec, out, nhex);
    if (rc != (int)nhex || memcmp(out, hex, nhex) != 0)
      return gt_test_fmt("gt_hm_record_encode gave %d", rc);
    memset(out, 0x5A, sizeof out);
    if (gt_hm_record_encode(type, rec, nrec, out, nhex - 1) != GT_ESHORT ||
        memcmp(out, ref, sizeof out) != 0)
      return "gt_hm_record_encode with too little room";
  }
  cov.valid[v->kind]++;
  return NULL;
}

/* Invalid: the decoder refuses the bytes, the encoder the fields. */
static const char *check_invalid(vec_t *v) {
  const gt_vec_bytes *hexb = gt_vec_find_b(v, "hex");
  const uint8_t *hex = bytes_of(v, "hex")->b;
  size_t nhex = bytes_of(v, "hex")->n;
  unsigned maxverts = v->kind == K_SURFACE ? maxverts_of(v) : GT_POLY_MAX_VERTS;
  const char *why;
  if (!hexb && !has_fields(v))
    return "an invalid vector needs hex= or fields";
  if (v->kind == K_TYPE) {
    if (has_fields(v) || (why = unused_key(v)))
      return "type: err= vectors give no fields";
    int rc = gt_hm_type(hex, nhex);
    if (rc != v->err)
      return gt_test_fmt("gt_hm_type gave %d", rc);
    cov.invalid[K_TYPE]++;
    return NULL;
  }
  if (hexb && (why = refused(v->kind, hex, nhex, v->err, maxverts, "the bytes")))
    return why;
  if (has_fields(v)) {
    any_msg m;
    uint8_t out[MAX_BYTES + 200], ref[sizeof out];
    if (v->err != GT_EINVAL)
      return "refused fields are EINVAL";
    if ((why = fields_to_msg(v, &m)) || (why = unused_key(v)))
      return why;
    memset(out, 0x5A, sizeof out);
    memcpy(ref, out, sizeof ref);
    int rc = encode_msg(v->kind, &m, out, sizeof out);
    if (rc != GT_EINVAL || memcmp(out, ref, sizeof out) != 0)
      return gt_test_fmt("the encoder gave %d for the fields (or wrote)", rc);
    cov.encoder_refusals++;
  } else if ((why = unused_key(v))) {
    return why;
  }
  cov.invalid[v->kind]++;
  return NULL;
}

static vec_t vec;
static int invalid_vectors;

static const char *check_vector(vec_t *v) {
  invalid_vectors += v->err != GT_OK;
  return v->err == GT_OK ? check_valid(v) : check_invalid(v);
}

static void test_vectors(void) {
  int count;
  const char *why = gt_vec_check_file(VEC_FILE, &hostmsg_format, &vec, check_vector, &count);
  GT_CHECK(!why, "%s", why);
  GT_CHECK(count > 0, "no vectors");
  printf("# %d host-message vectors: %d valid, %d invalid (%d encoder refusals)\n", count,
         count - invalid_vectors, invalid_vectors, cov.encoder_refusals);
}

/* Every message has valid and invalid vectors, every request its own. */
static void test_vector_coverage(void) {
  for (int k = 0; k < K_COUNT; k++) {
    GT_CHECK(cov.valid[k] >= (k == K_PIXELS_END ? 1 : 2), "%d valid %s vectors", cov.valid[k],
             kind_names[k]);
    GT_CHECK(cov.invalid[k] >= 1, "no invalid %s vector", kind_names[k]);
  }
  GT_CHECK(cov.requests == 0xFFu, "requests covered: %02x", cov.requests);
  GT_CHECK(cov.encoder_refusals >= 10, "%d encoder refusals", cov.encoder_refusals);
}

/* ---- random messages ---- */

static uint32_t rnd(uint32_t lo, uint32_t hi) {
  return lo + (uint32_t)(gt_test_rand64() % ((uint64_t)hi - lo + 1));
}

/* A random valid message of kind (not a record message). */
static void random_msg(int kind, any_msg *m) {
  memset(m, 0, sizeof *m);
  for (const tfield *f = fields_of(kind); f->key; f++)
    for (unsigned k = 0; k < f->count; k++)
      member_set(m, f, k, (uint32_t)gt_test_rand64());
  switch (kind) {
  case K_REQUEST:
    m->type = (uint8_t)rnd(GT_H_SETUP_END, GT_H_LINK_REQ);
    break;
  case K_CONFIG: {
    gt_hm_config *c = &m->config;
    for (int a = 0; a < 3; a++) {
      c->dims[a] = (uint8_t)rnd(1, 255);
      c->cell[a] = (uint8_t)rnd(0, c->dims[a] - 1u);
    }
    c->width = (uint16_t)rnd(c->dims[0], GT_PIXEL_MAX);
    c->height = (uint16_t)rnd(c->dims[1], GT_PIXEL_MAX);
    c->max_depth = (uint8_t)rnd(1, GT_MAX_DEPTH);
    c->nlights = (uint8_t)rnd(0, GT_MAX_LIGHTS);
    c->nmaterials = (uint16_t)rnd(1, GT_MAX_MATERIALS);
    c->mailbox_bytes = rnd(1, GT_HM_MAILBOX_MAX);
    c->flags = (uint8_t)rnd(0, 1);
    break;
  }
  case K_STATUS:
    m->status.flags &= GT_STATUS_FLAGS_ALL;
    m->status.last_error = -(int32_t)rnd(0, 0x7FFFFFFF);
    m->status.error_link = (uint8_t)rnd(0, GT_HM_LINK_HOST);
    break;
  case K_PIXELS:
    m->pixels.count = (uint16_t)rnd(1, GT_HM_PIXELS_PER_MSG);
    for (unsigned i = 0; i < 3u * m->pixels.count; i++) /* few colours: runs and literals */
      m->pixels.rgb[i] = (uint8_t)(rnd(0, 2) * 100);
    break;
  case K_ERROR:
    m->error.code = -(int32_t)rnd(1, 0x7FFFFFFF);
    break;
  case K_IDENTIFY:
    m->identify.link_mask &= GT_HM_LINK_MASK_ALL;
    m->identify.flags &= GT_IDENTIFY_FLAGS_ALL;
    break;
  default:
    break;
  }
}

static const int random_kinds[] = {K_REQUEST, K_PIXELS_END, K_CONFIG, K_STATUS,  K_COUNTERS,
                                   K_LINK,    K_PIXELS,     K_ERROR,  K_IDENTIFY};
#define N_RANDOM_KINDS (int)(sizeof random_kinds / sizeof random_kinds[0])

static void test_random_round_trip(void) {
  for (int round = 0; round < RANDOM_ROUNDS; round++) {
    int kind = random_kinds[round % N_RANDOM_KINDS];
    any_msg m, back;
    uint8_t out[MAX_BYTES];
    random_msg(kind, &m);
    int n = encode_msg(kind, &m, out, sizeof out);
    GT_CHECK(n > 0, "%s: encode gave %d", kind_names[kind], n);
    int rc = decode_msg(kind, out, (size_t)n, &back, GT_POLY_MAX_VERTS);
    GT_CHECK(rc == GT_OK && same_msg(kind, &m, &back), "%s: %s does not decode back (%d)",
             kind_names[kind], to_hex(out, (size_t)n), rc);
  }
}

/* Random bytes after a type byte: refused, or decoded into a message that
 * encodes back to the same bytes (PIXELS: to a code of the same pixels,
 * since the decoder also takes codes the canonical encoder would not write). */
static void test_random_bytes(void) {
  for (int round = 0; round < 4 * RANDOM_ROUNDS; round++) {
    int kind = random_kinds[round % N_RANDOM_KINDS];
    uint8_t in[MAX_BYTES], out[MAX_BYTES];
    any_msg m, back;
    static const uint8_t types[] = {GT_H_SETUP_END, GT_H_PIXELS_END, GT_H_CONFIG,
                                    GT_H_STATUS,    GT_H_COUNTERS,   GT_H_LINK,
                                    GT_H_PIXELS,    GT_H_ERROR,      GT_H_IDENTIFY};
    /* mostly the length of the kind's own messages */
    static const size_t sizes[] = {GT_HM_REQUEST_BYTES,
                                   GT_HM_PIXELS_END_BYTES,
                                   GT_HM_CONFIG_BYTES,
                                   GT_HM_STATUS_BYTES,
                                   GT_HM_COUNTERS_BYTES,
                                   GT_HM_LINK_BYTES,
                                   0,
                                   GT_HM_ERROR_BYTES,
                                   GT_HM_IDENTIFY_BYTES};
    size_t n = sizes[round % N_RANDOM_KINDS] && rnd(0, 1) ? sizes[round % N_RANDOM_KINDS]
                                                          : rnd(0, GT_HM_PIXELS_MAX_BYTES);
    for (size_t i = 0; i < n; i++)
      in[i] = (uint8_t)gt_test_rand64();
    if (n && rnd(0, 3)) /* mostly the kind's own type */
      in[0] = types[round % N_RANDOM_KINDS];
    if (n > 1 && (kind == K_COUNTERS || kind == K_LINK) && rnd(0, 1)) { /* a plausible count */
      in[1] = kind == K_COUNTERS ? GT_CTR_COUNT : GT_HM_LINK_FIELDS;
      n = 2 + 4u * in[1] - rnd(0, 1);
      for (size_t i = 2; i < n; i++)
        in[i] = (uint8_t)gt_test_rand64();
    }
    if (decode_msg(kind, in, n, &m, GT_POLY_MAX_VERTS) != GT_OK)
      continue;
    int k = encode_msg(kind, &m, out, sizeof out);
    GT_CHECK(k > 0, "%s: %s decodes but does not encode (%d)", kind_names[kind], to_hex(in, n), k);
    if (kind == K_PIXELS) {
      GT_CHECK(decode_msg(kind, out, (size_t)k, &back, GT_POLY_MAX_VERTS) == GT_OK &&
                   same_msg(kind, &m, &back),
               "pixels: %s re-encodes to other pixels", to_hex(in, n));
    } else {
      GT_CHECK((size_t)k == n && memcmp(in, out, n) == 0, "%s: %s re-encodes as %s",
               kind_names[kind], to_hex(in, n), to_hex(out, (size_t)k));
    }
  }
}

/* NULL pointers and types the generic codecs refuse. */
static void test_api_edges(void) {
  uint8_t b[GT_HM_CONFIG_BYTES] = {GT_H_CONFIG};
  gt_hm_config c;
  gt_hm_record r;
  memset(&c, 0, sizeof c);
  GT_CHECK(gt_hm_config_encode(NULL, b, sizeof b) == GT_EINVAL, "NULL config");
  GT_CHECK(gt_hm_config_decode(b, sizeof b, NULL) == GT_EINVAL, "NULL output");
  GT_CHECK(gt_hm_config_decode(NULL, 5, &c) == GT_EINVAL, "NULL bytes");
  GT_CHECK(gt_hm_type(NULL, 1) == GT_EINVAL && gt_hm_type(NULL, 0) == GT_ESHORT, "gt_hm_type");
  GT_CHECK(gt_hm_request_encode(GT_H_CONFIG, b, sizeof b) == GT_EINVAL, "CONFIG is no request");
  GT_CHECK(gt_hm_request_encode(GT_H_PIXELS_END, b, sizeof b) == GT_EINVAL, "PIXELS_END either");
  GT_CHECK(gt_hm_request_encode(GT_H_START, b, 0) == GT_ESHORT, "no room");
  GT_CHECK(gt_hm_record_encode(GT_H_CONFIG, b, 1, b, sizeof b) == GT_EINVAL, "not a record");
  GT_CHECK(gt_hm_record_encode(GT_H_SURFACE, b, 0, b, sizeof b) == GT_EINVAL, "empty record");
  GT_CHECK(gt_hm_record_decode(b, 0, &r) == GT_ESHORT, "empty record message");
  uint8_t lone = GT_H_SURFACE;
  GT_CHECK(gt_hm_record_decode(&lone, 1, &r) == GT_OK && r.rec_len == 0 && r.type == GT_H_SURFACE,
           "a record message of no record: the record decoder's to refuse");
  gt_hm_surface s;
  memset(&s, 0, sizeof s);
  s.kind = GT_SETUP_MATERIAL;
  GT_CHECK(gt_hm_surface_encode(&s, b, sizeof b) == GT_EINVAL, "a material is no surface");
  gt_hm_pixels p;
  memset(&p, 0, sizeof p);
  p.count = GT_HM_PIXELS_PER_MSG + 1; /* more than the struct holds: no vector can say it */
  GT_CHECK(gt_hm_pixels_encode(&p, b, sizeof b) == GT_EINVAL, "65 pixels");
  /* the largest answer fits the size gt_hostmsg.h names */
  GT_CHECK(GT_HM_PIXELS_MAX_BYTES == 200 && GT_HM_COUNTERS_BYTES == 102 && GT_HM_LINK_BYTES == 46,
           "named sizes");
}

int main(void) {
  GT_RUN(test_vectors);
  GT_RUN(test_vector_coverage);
  GT_RUN(test_random_round_trip);
  GT_RUN(test_random_bytes);
  GT_RUN(test_api_edges);
  GT_TEST_EXIT();
}
