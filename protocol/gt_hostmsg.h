/*
 * gt_hostmsg.h - messages on a node's host link (the slow RS-232 line of
 * the Calgary design): configuration, scene set-up, frame start, status,
 * counters and pixel read-back, and their codec (gt_hostmsg.c).
 *
 * Byte 0 is the message type; fields are big-endian. docs/protocol.md
 * ("Host messages") gives the layouts, protocol/vectors/hostmsg.hex the
 * vectors that tests/unit/test_hostmsg.c and the Python twin
 * (protocol/python/gthostlink.py) both reproduce. On a byte line (a node
 * process, a serial port) the messages travel in the fragments of
 * protocol/gt_hostlink.h; in the in-process simulator each message
 * arrives whole.
 *
 * The codec follows gt_wire.h: encoders return the message length or a
 * negative GT_E* code (GT_EINVAL for a field out of range, checked first,
 * then GT_ESHORT when cap is too small; a failed encode writes nothing);
 * decoders return GT_OK or a code (GT_ESHORT for an empty or short
 * message, GT_EINVAL for a wrong type, a long message or a bad field; a
 * failed decode leaves its output untouched). The encoder makes the
 * decoder's checks, so whatever one writes the other reads back. Plain
 * C99, no allocation.
 */
#ifndef GT_HOSTMSG_H
#define GT_HOSTMSG_H

#include <stddef.h>
#include <stdint.h>
#include "gt_rle.h"
#include "gt_wire.h"

enum {
  /* host -> node */
  GT_H_CONFIG = 0x01,    /* id, position, array shape, image, limits */
  GT_H_MATERIAL = 0x02,  /* + material record */
  GT_H_LIGHT = 0x03,     /* + light record */
  GT_H_CAMERA = 0x04,    /* + camera record */
  GT_H_SURFACE = 0x05,   /* + sphere or polygon record (or a moving one's MOTION record), handed
                            on through the array */
  GT_H_SETUP_END = 0x06, /* all surfaces sent: build the node's index */
  GT_H_START = 0x07,     /* start a frame */
  GT_H_STATUS_REQ = 0x08,
  GT_H_COUNTERS_REQ = 0x09,
  GT_H_PIXELS_REQ = 0x0A,
  GT_H_IDENTIFY_REQ = 0x0B, /* who are you: answered by IDENTIFY */
  GT_H_RESET = 0x0C,        /* forget the scene and the frame; answered by IDENTIFY */
  GT_H_LINK_REQ = 0x0D,     /* host-line counters: answered by LINK */
  /* node -> host */
  GT_H_STATUS = 0x81,
  GT_H_COUNTERS = 0x82,
  GT_H_PIXELS = 0x83, /* one row segment of the node's tile */
  GT_H_PIXELS_END = 0x84,
  GT_H_ERROR = 0x85,
  GT_H_IDENTIFY = 0x86,
  GT_H_LINK = 0x87,
};

/* The type of a message: byte 0 whatever it holds (a node names even an
 * unknown type in its ERROR), or GT_ESHORT for an empty message. */
int gt_hm_type(const uint8_t *msg, size_t len);

/* ---- requests: SETUP_END, START, STATUS_REQ, COUNTERS_REQ, PIXELS_REQ,
 * IDENTIFY_REQ, RESET, LINK_REQ are the type byte alone; so is PIXELS_END.
 * Bytes after the type would be fields a later protocol defines, which a
 * node must not ignore: the decoder refuses them (GT_EINVAL). */
#define GT_HM_REQUEST_BYTES 1
/* 1 if type is one of the eight requests. */
int gt_hm_is_request(unsigned type);
/* Encode rejects (GT_EINVAL) a type that is not a request; decode also
 * and sets *type. */
int gt_hm_request_encode(unsigned type, uint8_t *out, size_t cap);
int gt_hm_request_decode(const uint8_t *msg, size_t len, uint8_t *type);
#define GT_HM_PIXELS_END_BYTES 1
int gt_hm_pixels_end_encode(uint8_t *out, size_t cap);
int gt_hm_pixels_end_decode(const uint8_t *msg, size_t len);

/* ---- CONFIG (28 bytes): the node's place and the frame's limits ---- */
#define GT_HM_CONFIG_BYTES 28
#define GT_CONFIG_FLAG_NO_ACCEL 1u /* no octree: the node tests every surface */
#define GT_HM_MAILBOX_MAX 65536u   /* mailbox bytes travel as u16, 65536 as 0 */
typedef struct {
  uint16_t id;            /* node number */
  uint8_t cell[3];        /* the node's place in the array, each < dims */
  uint8_t dims[3];        /* the array's shape, each 1..255 */
  uint16_t width, height; /* image, 1..4096, and at least dims x, y */
  uint8_t max_depth;      /* 1..GT_MAX_DEPTH */
  uint8_t nlights;        /* 0..GT_MAX_LIGHTS */
  uint16_t nmaterials;    /* 1..GT_MAX_MATERIALS */
  uint16_t ambient;       /* Q1.15 */
  uint16_t background[3]; /* Q1.15 */
  uint32_t mailbox_bytes; /* 1..GT_HM_MAILBOX_MAX */
  uint8_t flags;          /* GT_CONFIG_FLAG_*; other bits 0 */
} gt_hm_config;
int gt_hm_config_encode(const gt_hm_config *c, uint8_t *out, size_t cap);
int gt_hm_config_decode(const uint8_t *msg, size_t len, gt_hm_config *c);

/* ---- MATERIAL, LIGHT, CAMERA, SURFACE: the type byte, then one scene
 * set-up record (gt_wire.h). The envelope carries the record's bytes as
 * they are, so it serves both builds: the fixed build's records are the
 * wire records, the reference build's the host structures of
 * firmware/gt_pack.h. */
#define GT_HM_RECORD_HEADER_BYTES 1 /* the type byte before the record */
typedef struct {
  uint8_t type;       /* GT_H_MATERIAL, _LIGHT, _CAMERA or _SURFACE */
  const uint8_t *rec; /* the record's bytes (inside the message) */
  size_t rec_len;     /* may be 0: the record decoder says GT_ESHORT */
} gt_hm_record;
/* 1 if type is one of the four record messages. */
int gt_hm_is_record(unsigned type);
/* Copy rec_len bytes of record after the type byte; GT_EINVAL for another
 * type or rec_len 0. */
int gt_hm_record_encode(unsigned type, const uint8_t *rec, size_t rec_len, uint8_t *out,
                        size_t cap);
/* Rejects (GT_EINVAL) a type that is not a record message; the record's
 * bytes are the record decoder's to judge. */
int gt_hm_record_decode(const uint8_t *msg, size_t len, gt_hm_record *r);

/* The same messages holding the fixed build's wire records: encoded and
 * decoded by the record codec of gt_wire.h, whose errors they return. */
int gt_hm_material_encode(const gt_material_rec *m, uint8_t *out, size_t cap);
int gt_hm_material_decode(const uint8_t *msg, size_t len, gt_material_rec *m);
int gt_hm_light_encode(const gt_light_rec *l, uint8_t *out, size_t cap);
int gt_hm_light_decode(const uint8_t *msg, size_t len, gt_light_rec *l);
int gt_hm_camera_encode(const gt_camera_rec *c, uint8_t *out, size_t cap);
int gt_hm_camera_decode(const uint8_t *msg, size_t len, gt_camera_rec *c);
/* SURFACE: a sphere, polygon, cone or patch record, told apart by the
 * record's kind (GT_SETUP_*). */
typedef struct {
  uint8_t kind; /* GT_SETUP_SPHERE, _POLYGON, _CONE or _PATCH */
  union {
    gt_sphere_rec sphere;
    gt_polygon_rec polygon;
    gt_cone_rec cone;
    gt_patch_rec patch;
  } u;
} gt_hm_surface;
int gt_hm_surface_encode(const gt_hm_surface *s, uint8_t *out, size_t cap);
/* A polygon's vertices go to verts (room for maxverts), and
 * s->u.polygon.verts points there. Another record kind is GT_EINVAL. */
int gt_hm_surface_decode(const uint8_t *msg, size_t len, gt_hm_surface *s, uint16_t (*verts)[3],
                         unsigned maxverts);

/* ---- STATUS (43 bytes): the host's view of a node during set-up and the
 * frame (the frame-end waves of docs/architecture.md) ---- */
#define GT_HM_STATUS_BYTES 43
#define GT_STATUS_FLAG_OVERFLOW 1u
#define GT_STATUS_FLAG_CONFIGURED 2u
#define GT_STATUS_FLAG_STARTED 4u
#define GT_STATUS_FLAG_BADLINK 8u
#define GT_STATUS_FLAG_INTERNAL 16u /* a packet could not be sent after room was checked */
#define GT_STATUS_FLAGS_ALL 31u
/* error_link: the link of the bad bytes, 0..5 = -x, +x, -y, +y, -z, +z, or
 * GT_HM_LINK_HOST when the bad record came from the host. */
#define GT_HM_LINK_HOST 6u
typedef struct {
  uint32_t emitted;      /* packets put into any mailbox, the own queue included */
  uint32_t consumed;     /* packets taken, SURFACE messages included */
  uint32_t pending;      /* primary rays still to start */
  uint32_t generated;    /* primary rays started */
  uint32_t arena_peak;   /* bytes */
  uint32_t arena_needed; /* bytes (the peak unless the arena overflowed) */
  uint32_t arena_cap;    /* bytes */
  uint8_t flags;         /* GT_STATUS_FLAG_*; other bits 0 */
  uint32_t surfaces;     /* stored */
  int32_t last_error;    /* a GT_E* code, 0 if none (never positive) */
  uint8_t error_link;    /* 0..GT_HM_LINK_HOST */
  uint32_t selfq_peak;   /* own-queue peak, bytes */
} gt_hm_status;
int gt_hm_status_encode(const gt_hm_status *s, uint8_t *out, size_t cap);
int gt_hm_status_decode(const uint8_t *msg, size_t len, gt_hm_status *s);

/* ---- COUNTERS: count u8 (GT_CTR_COUNT), then that many u32 ---- */
enum {
  GT_CTR_RAY_PASSES,
  GT_CTR_RETURN_PASSES,
  GT_CTR_INTERSECTION_TESTS,
  GT_CTR_PRIMARY, /* rays created, by kind */
  GT_CTR_SHADOW,
  GT_CTR_REFLECTED,
  GT_CTR_REFRACTED,
  GT_CTR_RETURNS,       /* return packets created */
  GT_CTR_END_HIT,       /* ray ended at an intercept */
  GT_CTR_END_ESCAPED,   /* ray left the scene and sent light home */
  GT_CTR_END_LOST,      /* ray left the scene with nothing to send (forgotten) */
  GT_CTR_END_BLOCKED,   /* shadow ray stopped by a surface */
  GT_CTR_END_REACHED,   /* shadow ray reached its light inside the scene */
  GT_CTR_EYE_MISSED,    /* eye ray that missed the scene cube: background at once */
  GT_CTR_ABSORBED,      /* return packets added into a pixel here */
  GT_CTR_MAX_CHAIN,     /* longest ray chain that ended here (processors passed) */
  GT_CTR_SETUP_PASSES,  /* set-up records handled */
  GT_CTR_SETUP_BYTES,   /* set-up bytes handed on to neighbours */
  GT_CTR_BLOCKED_TRIES, /* packets skipped because an output was full */
  GT_CTR_EYE_HIT,       /* eye rays whose nearest hit is here (SPD "eye hit rays") */
  GT_CTR_OCT_CELLS,     /* octree leaves visited by rays */
  GT_CTR_OCT_BYTES,     /* bytes of this node's octree (and its per-surface marks) */
  GT_CTR_OCT_FALLBACK,  /* 1 if the node has no octree (it did not fit the arena, or the image
                           has none: GT_OPT_OCTREE); it tests every surface */
  GT_CTR_AREA_SHADOW,   /* shadow rays aimed at a point of an area light (GT_OPT_DISTRIBUTED) */
  GT_CTR_LOBE_RAYS,     /* reflected and refracted rays spread over a gloss or translucency lobe */
  GT_CTR_COUNT
};
#define GT_HM_COUNTERS_BYTES (2 + 4 * GT_CTR_COUNT)
typedef struct {
  uint32_t value[GT_CTR_COUNT]; /* in GT_CTR_* order */
} gt_hm_counters;
/* The decoder takes the length the count byte gives (shorter: GT_ESHORT,
 * longer: GT_EINVAL), then refuses a count other than GT_CTR_COUNT: a node
 * with other counters speaks another protocol. */
int gt_hm_counters_encode(const gt_hm_counters *c, uint8_t *out, size_t cap);
int gt_hm_counters_decode(const uint8_t *msg, size_t len, gt_hm_counters *c);

/* ---- PIXELS: y u16, x0 u16, count u16 (1..64), then the count pixels
 * from (x0, y) rightwards as 8-bit R,G,B, run-length coded (gt_rle.h) ---- */
#define GT_HM_PIXELS_PER_MSG 64u
#define GT_HM_PIXELS_HEADER_BYTES 7u
#define GT_HM_PIXELS_MAX_BYTES (GT_HM_PIXELS_HEADER_BYTES + GT_RLE_MAX_BYTES(GT_HM_PIXELS_PER_MSG))
typedef struct {
  uint16_t y, x0;
  uint16_t count;                        /* 1..GT_HM_PIXELS_PER_MSG */
  uint8_t rgb[3 * GT_HM_PIXELS_PER_MSG]; /* the first 3 * count bytes */
} gt_hm_pixels;
/* The decoder refuses (GT_EINVAL) a count outside 1..64 and coded pixels
 * that are not exactly count (gt_rle_decode); the image bounds are the
 * caller's to check. */
int gt_hm_pixels_encode(const gt_hm_pixels *p, uint8_t *out, size_t cap);
int gt_hm_pixels_decode(const uint8_t *msg, size_t len, gt_hm_pixels *p);

/* ---- ERROR (6 bytes): the type of the refused message (0 if it was too
 * long to read) and the GT_E* code, which is negative ---- */
#define GT_HM_ERROR_BYTES 6
typedef struct {
  uint8_t rejected;
  int32_t code;
} gt_hm_error;
int gt_hm_error_encode(const gt_hm_error *e, uint8_t *out, size_t cap);
int gt_hm_error_decode(const uint8_t *msg, size_t len, gt_hm_error *e);

/* ---- IDENTIFY (28 bytes): the answer to IDENTIFY_REQ and RESET ---- */
#define GT_HM_IDENTIFY_BYTES 29
/* Protocol version reported by IDENTIFY. */
#define GT_PROTOCOL_VERSION 1u
/* CPU codes in IDENTIFY. */
enum { GT_CPU_HOST = 0, GT_CPU_M68000 = 1 };
#define GT_IDENTIFY_FLAG_CONFIGURED 1u
/* Bits 1-15 (16 bits since the eighth feature): optional features (firmware/gt_opt.h) the node's
 * image was built without; a full image sets none of them, so the bits say what is missing and
 * every full image's IDENTIFY is as before the options. */
#define GT_IDENTIFY_FLAG_NO_OCTREE 2u   /* tests every surface (as with --accel none) */
#define GT_IDENTIFY_FLAG_NO_CONES 4u    /* refuses cone records (GT_ENOTSUP) */
#define GT_IDENTIFY_FLAG_NO_SMOOTH 8u   /* refuses smooth-patch records (GT_ENOTSUP) */
#define GT_IDENTIFY_FLAG_NO_SAMPLES 16u /* refuses SAMPLING (GT_ENOTSUP): one ray per pixel */
#define GT_IDENTIFY_FLAG_NO_DOF 32u     /* refuses a camera with a lens (GT_ENOTSUP): a pinhole */
#define GT_IDENTIFY_FLAG_NO_FOG 64u     /* refuses a fog record (GT_ENOTSUP): clear air */
/* refuses area lights and lobe materials (GT_ENOTSUP): point lights, mirrors, clear glass */
#define GT_IDENTIFY_FLAG_NO_DISTRIBUTED 128u
#define GT_IDENTIFY_FLAG_NO_MOTION 256u /* refuses a MOTION record (GT_ENOTSUP): no motion blur */
#define GT_IDENTIFY_FLAGS_LACKS                                                                    \
  (GT_IDENTIFY_FLAG_NO_OCTREE | GT_IDENTIFY_FLAG_NO_CONES | GT_IDENTIFY_FLAG_NO_SMOOTH |           \
   GT_IDENTIFY_FLAG_NO_SAMPLES | GT_IDENTIFY_FLAG_NO_DOF | GT_IDENTIFY_FLAG_NO_FOG |               \
   GT_IDENTIFY_FLAG_NO_DISTRIBUTED | GT_IDENTIFY_FLAG_NO_MOTION)
#define GT_IDENTIFY_FLAGS_ALL (GT_IDENTIFY_FLAG_CONFIGURED | GT_IDENTIFY_FLAGS_LACKS)
#define GT_HM_LINK_MASK_ALL 0x3Fu /* bit l: link l (-x, +x, -y, +y, -z, +z) is wired */
typedef struct {
  uint8_t protocol; /* GT_PROTOCOL_VERSION of the node */
  uint8_t fw_major, fw_minor;
  uint8_t cpu;            /* GT_CPU_* (others are passed on: a host may not know them) */
  uint32_t node_ram;      /* bytes */
  uint32_t arena;         /* bytes the node program may use */
  uint16_t mailbox_bytes; /* one-way link mailbox */
  uint8_t link_mask;      /* within GT_HM_LINK_MASK_ALL */
  uint16_t flags;         /* GT_IDENTIFY_FLAG_* (within GT_IDENTIFY_FLAGS_ALL) */
  uint16_t id;            /* id, cell and dims: zeros until configured */
  uint8_t cell[3], dims[3];
  uint8_t max_depth; /* the ray depth the link mailboxes are divided for */
} gt_hm_identify;
/* Both check the magic 'G' 'T' (the encoder writes it), the link mask and
 * the flags. */
int gt_hm_identify_encode(const gt_hm_identify *i, uint8_t *out, size_t cap);
int gt_hm_identify_decode(const uint8_t *msg, size_t len, gt_hm_identify *i);

/* ---- LINK: count u8 (GT_HM_LINK_FIELDS), then that many u32: the node's
 * gt_hl_stats (gt_hostlink.h) in field order, then the host messages it
 * refused with ERROR ---- */
enum {
  GT_HM_LINK_FRAMES_IN,
  GT_HM_LINK_BAD_FRAMES,
  GT_HM_LINK_BAD_HEADER,
  GT_HM_LINK_OUT_OF_SEQ,
  GT_HM_LINK_DUPLICATES,
  GT_HM_LINK_TOO_LONG,
  GT_HM_LINK_FRAMES_OUT,
  GT_HM_LINK_RETRANSMITS,
  GT_HM_LINK_BYTES_IN,
  GT_HM_LINK_BYTES_OUT,
  GT_HM_LINK_HOST_REJECTS,
  GT_HM_LINK_FIELDS
};
#define GT_HM_LINK_BYTES (2 + 4 * GT_HM_LINK_FIELDS)
typedef struct {
  uint32_t value[GT_HM_LINK_FIELDS]; /* in GT_HM_LINK_* order */
} gt_hm_link;
/* As COUNTERS: the count must be GT_HM_LINK_FIELDS. */
int gt_hm_link_encode(const gt_hm_link *l, uint8_t *out, size_t cap);
int gt_hm_link_decode(const uint8_t *msg, size_t len, gt_hm_link *l);

#endif
