/*
 * gt_hostmsg.h - messages on a node's host link (the slow RS-232 line of
 * the Calgary design): configuration, scene set-up, frame start, status,
 * counters and pixel read-back. Byte 0 is the message type; fields are
 * big-endian. docs/protocol.md ("Host messages") gives the layouts. On a
 * byte line (a node process, a serial port) the messages travel in the
 * fragments of protocol/gt_hostlink.h; in the in-process simulator each
 * message arrives whole.
 */
#ifndef GT_HOSTMSG_H
#define GT_HOSTMSG_H

enum {
  /* host -> node */
  GT_H_CONFIG = 0x01,    /* id, position, array shape, image, limits */
  GT_H_MATERIAL = 0x02,  /* + material record */
  GT_H_LIGHT = 0x03,     /* + light record */
  GT_H_CAMERA = 0x04,    /* + camera record */
  GT_H_SURFACE = 0x05,   /* + sphere or polygon record, handed on through the array */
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

/* Protocol and firmware versions reported by IDENTIFY. */
#define GT_PROTOCOL_VERSION 1u
#define GT_FIRMWARE_MAJOR 0u
#define GT_FIRMWARE_MINOR 4u
/* CPU codes in IDENTIFY. */
enum { GT_CPU_HOST = 0, GT_CPU_M68000 = 1 };

/* IDENTIFY payload after the type byte (27 bytes): 'G' 'T', protocol
 * version u8, firmware major u8, minor u8, cpu u8, node RAM u32, arena
 * u32, mailbox bytes u16, link mask u8 (bit l: link l is wired), flags u8
 * (GT_IDENTIFY_*), id u16, cell x,y,z u8, dims x,y,z u8 (zeros until
 * configured), max depth u8 (the recursion limit the board's link
 * mailboxes are divided for: CONFIG must ask for the same). */
#define GT_IDENTIFY_MSG_BYTES 28
/* IDENTIFY flags. Bits 1-3: optional features (firmware/gt_opt.h) this
 * image was built without; a full image (every image before the options)
 * sets none of them, so the bits say what is missing. */
#define GT_IDENTIFY_CONFIGURED 1u
#define GT_IDENTIFY_NO_OCTREE 2u /* tests every surface (as with --accel none) */
#define GT_IDENTIFY_NO_CONES 4u  /* refuses cone records (GT_ENOTSUP) */
#define GT_IDENTIFY_NO_SMOOTH 8u /* refuses smooth-patch records (GT_ENOTSUP) */

/* LINK payload: count u8, then that many u32: the node's gt_hl_stats in
 * field order, then host messages it rejected with ERROR. */
#define GT_LINK_FIELDS 11u

/* PIXELS (after the type byte): y u16, x0 u16, count u16 (1..64), then the
 * count pixels from (x0, y) rightwards as 8-bit R,G,B run-length coded:
 * a control byte c < 128 is followed by c + 1 literal pixels, c >= 128 by
 * one pixel repeated c - 126 times (2..129). protocol/gt_rle.h:
 * gt_rle_encode / gt_rle_decode. */
#define GT_PIXELS_PER_MSG 64u
#define GT_PIXELS_HEADER 7u

/* CONFIG payload after the type byte (fixed build; 27 bytes):
 *  id u16, cell x,y,z u8, dims x,y,z u8, image width u16, height u16,
 *  max_depth u8, nlights u8, nmaterials u16, ambient Q1.15 u16,
 *  background r,g,b Q1.15 u16, mailbox bytes u16 (0 means 65536),
 *  flags u8 (bit 0: no octree, test every surface; other bits 0). */
#define GT_CONFIG_FLAG_NO_ACCEL 1u
#define GT_CONFIG_MSG_BYTES 28

/* STATUS payload (43 bytes): emitted u32, consumed u32, pending u32
 * (primary rays still to start), generated u32, arena_used u32,
 * arena_needed u32, arena_cap u32, flags u8 (bit 0 arena overflow, bit 1
 * configured, bit 2 frame started, bit 3 bad input from a link, bit 4 internal error), surfaces
 * u32, last_error i32, error_link u8, selfq_peak u32. */
#define GT_STATUS_FLAG_OVERFLOW 1u
#define GT_STATUS_FLAG_CONFIGURED 2u
#define GT_STATUS_FLAG_STARTED 4u
#define GT_STATUS_FLAG_BADLINK 8u
#define GT_STATUS_FLAG_INTERNAL 16u /* a packet could not be sent after room was checked */

/* Per-node counters reported by COUNTERS: count u8 then that many u32. */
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
  GT_CTR_COUNT
};

#endif
