/*
 * gt_pack.h - turning the node's rays, returns and scene records into the
 * bytes that cross links and the host line, and back.
 *
 * Fixed-point build: the wire formats of protocol/gt_wire.h, byte for byte.
 * Reference build: the same structures in host-native form (the reference
 * never crosses a real wire; its mailboxes are scaled by GT_MAILBOX_SCALE
 * so they hold the same number of packets).
 */
#ifndef GT_PACK_H
#define GT_PACK_H

#include <stddef.h>
#include "gt_types.h"

#if GT_REFERENCE
#define GT_RAY_BYTES ((unsigned)sizeof(gt_ray))
#define GT_RET_BYTES ((unsigned)sizeof(gt_ret) + 1u) /* type byte + struct */
#define GT_MAILBOX_SCALE 5u
#define GT_RECORD_MAX (64u + GT_POLY_MAX_VERTS * 3u * 8u)
#else
#define GT_RAY_BYTES ((unsigned)GT_RAY_PACKET_BYTES)
#define GT_RET_BYTES ((unsigned)GT_RETURN_PACKET_BYTES)
#define GT_MAILBOX_SCALE 1u
#define GT_RECORD_MAX (16u + GT_POLY_MAX_VERTS * 6u)
#endif

int gt_pack_ray(const gt_ray *r, uint8_t *out); /* returns GT_RAY_BYTES or < 0 */
int gt_unpack_ray(const uint8_t *buf, size_t len, gt_ray *r);
int gt_pack_ret(const gt_ret *t, uint8_t *out); /* returns GT_RET_BYTES or < 0 */
int gt_unpack_ret(const uint8_t *buf, size_t len, gt_ret *t);

/* Scene records (sphere or polygon; material; light; camera). Pack
 * returns the byte count or < 0. Unpacking a polygon fills verts (room
 * for maxverts) and sets s->verts to it. A moving surface
 * (GT_SURF_MOVING, motion blur) travels in a MOTION record around its
 * record at rest; unpacked, its end point takes the vertex slot after its
 * vertices (verts[0] for a sphere or a cone, whose verts then point there),
 * so it needs one slot more. */
int gt_pack_surface(const gt_surface *s, uint8_t *out, size_t cap);
int gt_unpack_surface(const uint8_t *buf, size_t len, gt_surface *s, gt_coord (*verts)[3],
                      unsigned maxverts);
int gt_pack_material(unsigned index, const gt_material *m, uint8_t *out, size_t cap);
int gt_unpack_material(const uint8_t *buf, size_t len, unsigned *index, gt_material *m);
int gt_pack_light(unsigned index, const gt_light *l, uint8_t *out, size_t cap);
int gt_unpack_light(const uint8_t *buf, size_t len, unsigned *index, gt_light *l);
int gt_pack_camera(const gt_camera *c, uint8_t *out, size_t cap);
int gt_unpack_camera(const uint8_t *buf, size_t len, gt_camera *c);

/* Dominant-plane axes of a polygon (drop the axis of the largest normal
 * component), used by the containment test. */
void gt_polygon_axes(gt_surface *s);

#endif
