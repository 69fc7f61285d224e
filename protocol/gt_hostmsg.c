/*
 * gt_hostmsg.c - the host-message codec declared in gt_hostmsg.h;
 * docs/protocol.md ("Host messages") has the byte tables this file
 * implements.
 *
 * Compiled into the node firmware as gt_wire.c is (no libc, no floating
 * point, every multi-byte field built byte by byte in big-endian order,
 * never by copying a struct). The node links only the encoders of its
 * answers and the decoders of what the host sends; the rest costs its
 * image nothing (--gc-sections).
 *
 * The fixed-size messages are described by layout tables: each lists the
 * message's fields in wire order, with where each lies in the message's
 * struct, so one loop writes every message and one reads it (an
 * encoder per message would cost the 68000 image about 10 bytes per
 * field; a table entry costs 3).
 *
 * Every decoder checks, in this order: an empty message (GT_ESHORT), the
 * type byte (GT_EINVAL), the length (short GT_ESHORT, long GT_EINVAL),
 * then the fields (GT_EINVAL); it decodes into a copy and writes its
 * output only when all hold. Every encoder checks the fields, then cap,
 * then writes.
 */
#include "gt_hostmsg.h"
#include "gt_hostlink.h"
#include "gt_rle.h"

/* C99 has no _Static_assert: a negative array size stops the build. */
#define GT_STATIC_ASSERT(cond, name) typedef char gt_hm_static_assert_##name[(cond) ? 1 : -1]

/* ---- byte layouts ---- */

/* Byte 0 is the type; the fields follow (IDENTIFY: after a 2-byte magic;
 * COUNTERS and LINK: after a count byte). */
enum { L_TYPE = 0, L_BODY = 1, L_MAGIC = L_BODY, L_COUNT = L_BODY };
GT_STATIC_ASSERT(L_BODY == GT_HM_RECORD_HEADER_BYTES, record_header);

/* A field: where it lies in the message's struct, its width there and on
 * the wire (FW(member bytes, wire bytes): 1, 2 or 4; a uint32_t may travel
 * as a u16), and how many lie in a row (an array member). */
typedef struct {
  uint8_t at;
  uint8_t width; /* member bytes << 4 | wire bytes */
  uint8_t count;
} field;
#define FW(member, wire) ((member) << 4 | (wire))
#define SCALAR(type, m)                                                                            \
  { offsetof(type, m), FW(sizeof(((type *)0)->m), sizeof(((type *)0)->m)), 1 }
#define ARRAY(type, m)                                                                             \
  {                                                                                                \
    offsetof(type, m), FW(sizeof(((type *)0)->m[0]), sizeof(((type *)0)->m[0])),                   \
        sizeof(((type *)0)->m) / sizeof(((type *)0)->m[0])                                         \
  }

/* A fixed-size message: its type, its length, where its fields start. */
typedef struct {
  uint8_t type, bytes, start, nfields;
  const field *f;
} layout;

static const field config_fields[] = {
    SCALAR(gt_hm_config, id),
    ARRAY(gt_hm_config, cell),
    ARRAY(gt_hm_config, dims),
    SCALAR(gt_hm_config, width),
    SCALAR(gt_hm_config, height),
    SCALAR(gt_hm_config, max_depth),
    SCALAR(gt_hm_config, nlights),
    SCALAR(gt_hm_config, nmaterials),
    SCALAR(gt_hm_config, ambient),
    ARRAY(gt_hm_config, background),
    {offsetof(gt_hm_config, mailbox_bytes), FW(4, 2), 1}, /* 65536 travels as 0 */
    SCALAR(gt_hm_config, flags),
};
static const field status_fields[] = {
    SCALAR(gt_hm_status, emitted),    SCALAR(gt_hm_status, consumed),
    SCALAR(gt_hm_status, pending),    SCALAR(gt_hm_status, generated),
    SCALAR(gt_hm_status, arena_peak), SCALAR(gt_hm_status, arena_needed),
    SCALAR(gt_hm_status, arena_cap),  SCALAR(gt_hm_status, flags),
    SCALAR(gt_hm_status, surfaces),   SCALAR(gt_hm_status, last_error),
    SCALAR(gt_hm_status, error_link), SCALAR(gt_hm_status, selfq_peak),
};
static const field identify_fields[] = {
    SCALAR(gt_hm_identify, protocol),      SCALAR(gt_hm_identify, fw_major),
    SCALAR(gt_hm_identify, fw_minor),      SCALAR(gt_hm_identify, cpu),
    SCALAR(gt_hm_identify, node_ram),      SCALAR(gt_hm_identify, arena),
    SCALAR(gt_hm_identify, mailbox_bytes), SCALAR(gt_hm_identify, link_mask),
    SCALAR(gt_hm_identify, flags),         SCALAR(gt_hm_identify, id),
    ARRAY(gt_hm_identify, cell),           ARRAY(gt_hm_identify, dims),
    SCALAR(gt_hm_identify, max_depth),
};
static const field error_fields[] = {SCALAR(gt_hm_error, rejected), SCALAR(gt_hm_error, code)};
static const field pixels_fields[] = {SCALAR(gt_hm_pixels, y), SCALAR(gt_hm_pixels, x0),
                                      SCALAR(gt_hm_pixels, count)};
static const field counters_fields[] = {ARRAY(gt_hm_counters, value)};
static const field link_fields[] = {ARRAY(gt_hm_link, value)};

#define LAYOUT(type, bytes, start, fields)                                                         \
  { type, bytes, start, sizeof fields / sizeof fields[0], fields }
static const layout config_layout = LAYOUT(GT_H_CONFIG, GT_HM_CONFIG_BYTES, L_BODY, config_fields);
static const layout status_layout = LAYOUT(GT_H_STATUS, GT_HM_STATUS_BYTES, L_BODY, status_fields);
static const layout identify_layout =
    LAYOUT(GT_H_IDENTIFY, GT_HM_IDENTIFY_BYTES, L_MAGIC + 2, identify_fields);
static const layout error_layout = LAYOUT(GT_H_ERROR, GT_HM_ERROR_BYTES, L_BODY, error_fields);
/* PIXELS: the header; the coded pixels follow it */
static const layout pixels_layout =
    LAYOUT(GT_H_PIXELS, GT_HM_PIXELS_HEADER_BYTES, L_BODY, pixels_fields);
static const layout counters_layout =
    LAYOUT(GT_H_COUNTERS, GT_HM_COUNTERS_BYTES, L_COUNT + 1, counters_fields);
static const layout link_layout = LAYOUT(GT_H_LINK, GT_HM_LINK_BYTES, L_COUNT + 1, link_fields);
/* LINK carries the gt_hl_stats fields, then host_rejects. */
GT_STATIC_ASSERT(GT_HM_LINK_HOST_REJECTS == GT_HL_STATS_FIELDS, link_fields);

/* Write (or read) the fields of a layout from (into) the struct s. The
 * bytes of a field go one at a time, most significant first (a loop whose
 * length is the field's width: gcc cannot merge it into one unaligned
 * word access, which a 68000 would fault on; see bench/m68k/bench.mk). */
static void put_fields(const layout *l, const void *s, uint8_t *out) {
  out += l->start;
  for (const field *f = l->f; f < l->f + l->nfields; f++) {
    unsigned mw = f->width >> 4, ww = f->width & 15u;
    const uint8_t *p = (const uint8_t *)s + f->at;
    for (unsigned k = f->count; k; k--, p += mw, out += ww) {
      uint32_t v = mw == 1 ? *p : mw == 2 ? *(const uint16_t *)p : *(const uint32_t *)p;
      for (unsigned b = ww; b;) {
        out[--b] = (uint8_t)v;
        v >>= 8;
      }
    }
  }
}

static void get_fields(const layout *l, const uint8_t *in, void *s) {
  in += l->start;
  for (const field *f = l->f; f < l->f + l->nfields; f++) {
    unsigned mw = f->width >> 4, ww = f->width & 15u;
    uint8_t *p = (uint8_t *)s + f->at;
    for (unsigned k = f->count; k; k--, p += mw) {
      uint32_t v = 0;
      for (unsigned b = ww; b; b--)
        v = v << 8 | *in++;
      if (mw == 1)
        *p = (uint8_t)v;
      else if (mw == 2)
        *(uint16_t *)p = (uint16_t)v;
      else
        *(uint32_t *)p = v;
    }
  }
}

/* ---- shared checks ---- */

/* An encoder whose fields are valid: room for want bytes? */
static int room(const uint8_t *out, size_t cap, size_t want) {
  if (out == NULL)
    return GT_EINVAL;
  return cap < want ? GT_ESHORT : GT_OK;
}

/* A decoder's first checks: type, then the exact length. */
static int fixed(const uint8_t *msg, size_t len, unsigned type, size_t want, const void *dst) {
  if (len == 0)
    return GT_ESHORT;
  if (msg == NULL || dst == NULL || msg[L_TYPE] != type)
    return GT_EINVAL;
  if (len < want)
    return GT_ESHORT;
  return len > want ? GT_EINVAL : GT_OK;
}

/* A message of layout l from the struct s (whose fields are valid). */
static int encode_fixed(const layout *l, const void *s, uint8_t *out, size_t cap) {
  int rc = room(out, cap, l->bytes);
  if (rc < 0)
    return rc;
  out[L_TYPE] = l->type;
  put_fields(l, s, out);
  return l->bytes;
}

/* A message of layout l into the struct s, not yet checked. */
static int decode_fixed(const layout *l, const uint8_t *msg, size_t len, void *s) {
  int rc = fixed(msg, len, l->type, l->bytes, s);
  if (rc < 0)
    return rc;
  get_fields(l, msg, s);
  return GT_OK;
}

int gt_hm_type(const uint8_t *msg, size_t len) {
  if (len == 0)
    return GT_ESHORT;
  return msg == NULL ? GT_EINVAL : msg[L_TYPE];
}

/* ---- the one-byte messages ---- */

/* The eight requests are numbered in a row. */
GT_STATIC_ASSERT(GT_H_LINK_REQ - GT_H_SETUP_END == 7 && GT_H_START == GT_H_SETUP_END + 1 &&
                     GT_H_RESET == GT_H_LINK_REQ - 1,
                 requests_in_a_row);

int gt_hm_is_request(unsigned type) {
  return type >= GT_H_SETUP_END && type <= GT_H_LINK_REQ;
}

static int bare_encode(unsigned type, uint8_t *out, size_t cap) {
  int rc = room(out, cap, GT_HM_REQUEST_BYTES);
  if (rc < 0)
    return rc;
  out[L_TYPE] = (uint8_t)type;
  return GT_HM_REQUEST_BYTES;
}

int gt_hm_request_encode(unsigned type, uint8_t *out, size_t cap) {
  return gt_hm_is_request(type) ? bare_encode(type, out, cap) : GT_EINVAL;
}

int gt_hm_request_decode(const uint8_t *msg, size_t len, uint8_t *type) {
  if (len == 0)
    return GT_ESHORT;
  if (msg == NULL || type == NULL || !gt_hm_is_request(msg[L_TYPE]) || len != GT_HM_REQUEST_BYTES)
    return GT_EINVAL;
  *type = msg[L_TYPE];
  return GT_OK;
}

int gt_hm_pixels_end_encode(uint8_t *out, size_t cap) {
  return bare_encode(GT_H_PIXELS_END, out, cap);
}

int gt_hm_pixels_end_decode(const uint8_t *msg, size_t len) {
  return fixed(msg, len, GT_H_PIXELS_END, GT_HM_PIXELS_END_BYTES, msg);
}

/* ---- CONFIG ---- */

static int config_ok(const gt_hm_config *c) {
  for (int a = 0; a < 3; a++)
    if (c->dims[a] == 0 || c->cell[a] >= c->dims[a])
      return 0;
  /* every column and row of nodes owns at least one pixel column and row */
  return c->width >= 1 && c->height >= 1 && c->width <= GT_PIXEL_MAX && c->height <= GT_PIXEL_MAX &&
         c->max_depth >= 1 && c->max_depth <= GT_MAX_DEPTH && c->nlights <= GT_MAX_LIGHTS &&
         c->nmaterials >= 1 && c->nmaterials <= GT_MAX_MATERIALS && c->dims[0] <= c->width &&
         c->dims[1] <= c->height && c->mailbox_bytes >= 1 &&
         c->mailbox_bytes <= GT_HM_MAILBOX_MAX && (c->flags & ~GT_CONFIG_FLAG_NO_ACCEL) == 0;
}

int gt_hm_config_encode(const gt_hm_config *c, uint8_t *out, size_t cap) {
  if (c == NULL || !config_ok(c))
    return GT_EINVAL;
  return encode_fixed(&config_layout, c, out, cap);
}

int gt_hm_config_decode(const uint8_t *msg, size_t len, gt_hm_config *c) {
  gt_hm_config t;
  int rc = decode_fixed(&config_layout, msg, len, c ? &t : NULL);
  if (rc < 0)
    return rc;
  if (t.mailbox_bytes == 0)
    t.mailbox_bytes = GT_HM_MAILBOX_MAX;
  if (!config_ok(&t))
    return GT_EINVAL;
  *c = t;
  return GT_OK;
}

/* ---- record messages ---- */

GT_STATIC_ASSERT(GT_H_SURFACE - GT_H_MATERIAL == 3, records_in_a_row);

int gt_hm_is_record(unsigned type) {
  return type >= GT_H_MATERIAL && type <= GT_H_SURFACE;
}

int gt_hm_record_encode(unsigned type, const uint8_t *rec, size_t rec_len, uint8_t *out,
                        size_t cap) {
  if (!gt_hm_is_record(type) || rec == NULL || rec_len == 0 || rec_len > 0xFFFFu)
    return GT_EINVAL;
  int rc = room(out, cap, L_BODY + rec_len);
  if (rc < 0)
    return rc;
  out[L_TYPE] = (uint8_t)type;
  for (size_t i = 0; i < rec_len; i++)
    out[L_BODY + i] = rec[i];
  return (int)(L_BODY + rec_len);
}

int gt_hm_record_decode(const uint8_t *msg, size_t len, gt_hm_record *r) {
  if (len == 0)
    return GT_ESHORT;
  if (msg == NULL || r == NULL || !gt_hm_is_record(msg[L_TYPE]))
    return GT_EINVAL;
  r->type = msg[L_TYPE];
  r->rec = msg + L_BODY;
  r->rec_len = len - L_BODY;
  return GT_OK;
}

/* A record encoder's result (rc bytes written after the type byte, or its
 * refusal) as the message's. The encoder ran with out + 1, or with no room
 * at all when cap is 0, so it made its field checks either way. */
static int record_done(unsigned type, int rc, uint8_t *out) {
  if (rc < 0)
    return rc;
  out[L_TYPE] = (uint8_t)type;
  return rc + L_BODY;
}
#define RECORD_ENCODE(type, fn, rec, out, cap)                                                     \
  do {                                                                                             \
    uint8_t none_;                                                                                 \
    if ((out) == NULL)                                                                             \
      return GT_EINVAL;                                                                            \
    return record_done(                                                                            \
        (type), (cap) ? fn((rec), (out) + L_BODY, (cap)-L_BODY) : fn((rec), &none_, 0), (out));    \
  } while (0)

/* The record of a message of the given type, for its decoder. */
static int record_of(const uint8_t *msg, size_t len, unsigned type, gt_hm_record *r) {
  int rc = gt_hm_record_decode(msg, len, r);
  if (rc < 0)
    return rc;
  return r->type == type ? GT_OK : GT_EINVAL;
}

int gt_hm_material_encode(const gt_material_rec *m, uint8_t *out, size_t cap) {
  RECORD_ENCODE(GT_H_MATERIAL, gt_material_encode, m, out, cap);
}

int gt_hm_material_decode(const uint8_t *msg, size_t len, gt_material_rec *m) {
  gt_hm_record r;
  int rc = record_of(msg, len, GT_H_MATERIAL, &r);
  return rc < 0 ? rc : gt_material_decode(r.rec, r.rec_len, m);
}

int gt_hm_light_encode(const gt_light_rec *l, uint8_t *out, size_t cap) {
  RECORD_ENCODE(GT_H_LIGHT, gt_light_encode, l, out, cap);
}

int gt_hm_light_decode(const uint8_t *msg, size_t len, gt_light_rec *l) {
  gt_hm_record r;
  int rc = record_of(msg, len, GT_H_LIGHT, &r);
  return rc < 0 ? rc : gt_light_decode(r.rec, r.rec_len, l);
}

int gt_hm_camera_encode(const gt_camera_rec *c, uint8_t *out, size_t cap) {
  RECORD_ENCODE(GT_H_CAMERA, gt_camera_encode, c, out, cap);
}

int gt_hm_camera_decode(const uint8_t *msg, size_t len, gt_camera_rec *c) {
  gt_hm_record r;
  int rc = record_of(msg, len, GT_H_CAMERA, &r);
  return rc < 0 ? rc : gt_camera_decode(r.rec, r.rec_len, c);
}

static int surface_encode_rec(const gt_hm_surface *s, uint8_t *out, size_t cap) {
  switch (s->kind) {
  case GT_SETUP_SPHERE:
    return gt_sphere_encode(&s->u.sphere, out, cap);
  case GT_SETUP_POLYGON:
    return gt_polygon_encode(&s->u.polygon, out, cap);
  case GT_SETUP_CONE:
    return gt_cone_encode(&s->u.cone, out, cap);
  case GT_SETUP_PATCH:
    return gt_patch_encode(&s->u.patch, out, cap);
  default:
    return GT_EINVAL;
  }
}

int gt_hm_surface_encode(const gt_hm_surface *s, uint8_t *out, size_t cap) {
  if (s == NULL)
    return GT_EINVAL;
  RECORD_ENCODE(GT_H_SURFACE, surface_encode_rec, s, out, cap);
}

int gt_hm_surface_decode(const uint8_t *msg, size_t len, gt_hm_surface *s, uint16_t (*verts)[3],
                         unsigned maxverts) {
  gt_hm_record r;
  int rc = record_of(msg, len, GT_H_SURFACE, &r);
  if (rc < 0)
    return rc;
  if (s == NULL)
    return GT_EINVAL;
  if (r.rec_len == 0)
    return GT_ESHORT;
  /* the record decoders check the type bits; the kind picks the decoder */
  unsigned kind = r.rec[0] & 0x3Fu;
  switch (kind) {
  case GT_SETUP_SPHERE:
    rc = gt_sphere_decode(r.rec, r.rec_len, &s->u.sphere);
    break;
  case GT_SETUP_POLYGON: {
    gt_polygon_rec p;
    p.verts = verts;
    rc = gt_polygon_decode(r.rec, r.rec_len, &p, maxverts);
    if (rc == GT_OK)
      s->u.polygon = p;
    break;
  }
  case GT_SETUP_CONE:
    rc = gt_cone_decode(r.rec, r.rec_len, &s->u.cone);
    break;
  case GT_SETUP_PATCH:
    rc = gt_patch_decode(r.rec, r.rec_len, &s->u.patch);
    break;
  default:
    return GT_EINVAL;
  }
  if (rc == GT_OK)
    s->kind = (uint8_t)kind;
  return rc;
}

/* ---- STATUS ---- */

static int status_ok(const gt_hm_status *s) {
  return (s->flags & ~GT_STATUS_FLAGS_ALL) == 0 && s->last_error <= 0 &&
         s->error_link <= GT_HM_LINK_HOST;
}

int gt_hm_status_encode(const gt_hm_status *s, uint8_t *out, size_t cap) {
  if (s == NULL || !status_ok(s))
    return GT_EINVAL;
  return encode_fixed(&status_layout, s, out, cap);
}

int gt_hm_status_decode(const uint8_t *msg, size_t len, gt_hm_status *s) {
  gt_hm_status t;
  int rc = decode_fixed(&status_layout, msg, len, s ? &t : NULL);
  if (rc < 0)
    return rc;
  if (!status_ok(&t))
    return GT_EINVAL;
  *s = t;
  return GT_OK;
}

/* ---- COUNTERS and LINK: a count byte, then that many u32 ---- */

static int list_encode(const layout *l, const void *s, uint8_t *out, size_t cap) {
  int rc = s == NULL ? GT_EINVAL : encode_fixed(l, s, out, cap);
  if (rc > 0)
    out[L_COUNT] = l->f[0].count;
  return rc;
}

/* The count byte gives the length (shorter: GT_ESHORT, longer: GT_EINVAL);
 * then only the layout's own count is accepted. */
static int list_decode(const layout *l, const uint8_t *msg, size_t len, void *s) {
  if (len == 0)
    return GT_ESHORT;
  if (msg == NULL || s == NULL || msg[L_TYPE] != l->type)
    return GT_EINVAL;
  if (len <= L_COUNT)
    return GT_ESHORT;
  size_t want = l->start + 4u * (size_t)msg[L_COUNT];
  if (len != want)
    return len < want ? GT_ESHORT : GT_EINVAL;
  if (msg[L_COUNT] != l->f[0].count)
    return GT_EINVAL;
  get_fields(l, msg, s);
  return GT_OK;
}

int gt_hm_counters_encode(const gt_hm_counters *c, uint8_t *out, size_t cap) {
  return list_encode(&counters_layout, c, out, cap);
}

int gt_hm_counters_decode(const uint8_t *msg, size_t len, gt_hm_counters *c) {
  return list_decode(&counters_layout, msg, len, c);
}

int gt_hm_link_encode(const gt_hm_link *l, uint8_t *out, size_t cap) {
  return list_encode(&link_layout, l, out, cap);
}

int gt_hm_link_decode(const uint8_t *msg, size_t len, gt_hm_link *l) {
  return list_decode(&link_layout, msg, len, l);
}

/* ---- PIXELS ---- */

int gt_hm_pixels_encode(const gt_hm_pixels *p, uint8_t *out, size_t cap) {
  if (p == NULL || p->count == 0 || p->count > GT_HM_PIXELS_PER_MSG)
    return GT_EINVAL;
  /* room for the longest code of count pixels, so the code cannot fail
   * halfway and leave a part written */
  int rc = room(out, cap, GT_HM_PIXELS_HEADER_BYTES + GT_RLE_MAX_BYTES(p->count));
  if (rc < 0)
    return rc;
  int n = gt_rle_encode(p->rgb, p->count, out + GT_HM_PIXELS_HEADER_BYTES,
                        cap - GT_HM_PIXELS_HEADER_BYTES);
  if (n < 0)
    return n; /* not reached: the room was checked */
  encode_fixed(&pixels_layout, p, out, cap);
  return (int)GT_HM_PIXELS_HEADER_BYTES + n;
}

int gt_hm_pixels_decode(const uint8_t *msg, size_t len, gt_hm_pixels *p) {
  gt_hm_pixels t;
  if (len == 0)
    return GT_ESHORT;
  if (msg == NULL || p == NULL || msg[L_TYPE] != GT_H_PIXELS)
    return GT_EINVAL;
  if (len < GT_HM_PIXELS_HEADER_BYTES)
    return GT_ESHORT;
  get_fields(&pixels_layout, msg, &t);
  if (t.count == 0 || t.count > GT_HM_PIXELS_PER_MSG ||
      gt_rle_decode(msg + GT_HM_PIXELS_HEADER_BYTES, len - GT_HM_PIXELS_HEADER_BYTES, t.rgb,
                    t.count) != GT_OK)
    return GT_EINVAL;
  *p = t;
  return GT_OK;
}

/* ---- ERROR ---- */

int gt_hm_error_encode(const gt_hm_error *e, uint8_t *out, size_t cap) {
  if (e == NULL || e->code >= 0)
    return GT_EINVAL;
  return encode_fixed(&error_layout, e, out, cap);
}

int gt_hm_error_decode(const uint8_t *msg, size_t len, gt_hm_error *e) {
  gt_hm_error t;
  int rc = decode_fixed(&error_layout, msg, len, e ? &t : NULL);
  if (rc < 0)
    return rc;
  if (t.code >= 0)
    return GT_EINVAL;
  *e = t;
  return GT_OK;
}

/* ---- IDENTIFY ---- */

static const uint8_t magic[2] = {'G', 'T'};

static int identify_ok(const gt_hm_identify *i) {
  return (i->link_mask & ~GT_HM_LINK_MASK_ALL) == 0 && (i->flags & ~GT_IDENTIFY_FLAGS_ALL) == 0;
}

int gt_hm_identify_encode(const gt_hm_identify *i, uint8_t *out, size_t cap) {
  if (i == NULL || !identify_ok(i))
    return GT_EINVAL;
  int rc = encode_fixed(&identify_layout, i, out, cap);
  if (rc > 0) {
    out[L_MAGIC] = magic[0];
    out[L_MAGIC + 1] = magic[1];
  }
  return rc;
}

int gt_hm_identify_decode(const uint8_t *msg, size_t len, gt_hm_identify *i) {
  gt_hm_identify t;
  int rc = decode_fixed(&identify_layout, msg, len, i ? &t : NULL);
  if (rc < 0)
    return rc;
  if (msg[L_MAGIC] != magic[0] || msg[L_MAGIC + 1] != magic[1] || !identify_ok(&t))
    return GT_EINVAL;
  *i = t;
  return GT_OK;
}
