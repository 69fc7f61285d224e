/*
 * gt_types.h - what a node works on: rays, returns, surfaces, materials,
 * lights and the camera, in the build's scalar types (gt_num.h).
 */
#ifndef GT_TYPES_H
#define GT_TYPES_H

#include <stdint.h>
#include "gt_num.h"
#include "gt_opt.h"
#include "gt_wire.h"

typedef struct {
  uint8_t kind;  /* GT_RAY_* */
  uint8_t depth; /* eye ray == 1 */
  uint8_t light; /* shadow rays: target light */
  uint8_t route; /* GT_ROUTE_* */
  uint16_t px, py;
  gt_coord origin[3];
  gt_dirc dir[3];
  gt_weight weight[3];
  /* made here by spreading over a gloss or translucency lobe (counted as
   * GT_CTR_LOBE_RAYS where it is made; not in the packet: in the padding) */
  uint8_t spread;
} gt_ray;

typedef struct {
  uint16_t px, py;
  gt_rlight value[3];
} gt_ret;

typedef struct {
  gt_coef color[3];
  gt_coef kd, ks, t;
  uint16_t shine;
#if GT_REFERENCE
  double ior;
#else
  uint16_t ior;   /* Q4.12 */
#endif
#if GT_OPT_DISTRIBUTED
  uint16_t gloss, translucency; /* Phong exponents of the lobes; 0: mirror, clear */
#endif
} gt_material;

typedef struct {
  gt_wpos pos[3]; /* a point light's position, a sphere's centre, a parallelogram's corner */
  gt_coef color[3];
#if GT_OPT_DISTRIBUTED
  uint8_t shape;      /* GT_LIGHT_* (gt_wire.h) */
  gt_wpos edge[2][3]; /* gt_light_rec's: a sphere's radius in edge[0][0] */
#endif
} gt_light;

typedef struct {
  uint16_t width, height;
  gt_wpos eye[3];
  gt_cam forward[3], right[3], down[3];
  /* a thin lens (GT_OPT_DOF; gt_camera_rec): 0, 0 for a pinhole */
  gt_wpos lens_radius;
  gt_cam lens_slope;
} gt_camera;

enum { GT_SURF_SPHERE = 1, GT_SURF_POLYGON = 2, GT_SURF_CONE = 3 };

/* Surfaces as stored in a node's arena. The record is 32 bytes on the
 * 68000 and must stay so (the image has no room to grow), so a cone
 * reuses fields it has no other use for: center and radius are its base
 * centre and base radius, normal[a] holds apex[a] - GT_CONE_BIAS (exact in
 * the fixed build's s16) and offset its apex radius. Read and write them
 * only through gt_cone_apex, gt_cone_apex_radius and gt_cone_set_apex. A
 * cone is open (no end caps); base != apex, and not both radii are 0. */
typedef struct {
  uint8_t kind; /* GT_SURF_* */
  uint8_t material;
  uint8_t nverts;         /* polygon */
  uint8_t axis_u, axis_v; /* polygon: dominant-plane axes for containment */
  uint8_t flags;          /* GT_SURF_SMOOTH, GT_SURF_MOVING (in the padding: the record stays
                             32 bytes) */
  uint32_t id;
  gt_coord center[3]; /* sphere; cone: base centre */
  gt_coord radius;    /* sphere; cone: base radius (may be 0) */
  gt_dirc normal[3];  /* polygon plane normal; cone: apex - GT_CONE_BIAS */
#if GT_REFERENCE
  double offset;
#else
  int32_t offset; /* polygon: normal . p, array units * 2^14; cone: apex radius */
#endif
  gt_coord (*verts)[3]; /* polygon vertices, in the arena after the record;
                           a smooth triangle's 3 vertex normals follow them */
} gt_surface;

/* A triangle shaded with interpolated vertex normals (NFF 'pp'). */
#define GT_SURF_SMOOTH 1u
#define GT_SMOOTH_VERTS 3

/* The vertex normals of a smooth triangle: unit, Q1.14 in the fixed build,
 * stored in the vertex array's slots 3..5 (a gt_dirc is the size of a
 * gt_coord in both builds). */
typedef char gt_vnormal_slot_check[sizeof(gt_dirc) == sizeof(gt_coord) ? 1 : -1];
static inline const gt_dirc (*gt_surface_vnormals(const gt_surface *s))[3] {
  return (const gt_dirc(*)[3])(const void *)(s->verts + GT_SMOOTH_VERTS);
}
static inline gt_dirc (*gt_vnormal_slots(gt_coord (*verts)[3]))[3] {
  return (gt_dirc(*)[3])(void *)(verts + GT_SMOOTH_VERTS);
}
/* Vertex-array entries a polygon occupies in a node's store. */
static inline unsigned gt_surface_vert_slots(const gt_surface *s) {
  return s->nverts + ((s->flags & GT_SURF_SMOOTH) ? GT_SMOOTH_VERTS : 0u);
}

/* A surface that moves over the shutter (motion blur, GT_OPT_MOTION;
 * docs/sampling.md, "Motion blur"): its record holds, in one more vertex
 * slot after its vertex slots (a sphere's or a cone's verts point at that
 * slot alone: they have no vertices), the place its reference point (a
 * sphere's centre, a cone's base, a polygon's first vertex) reaches at
 * t = 1, a point of the cube as every position of the surface is. So any
 * code that has the record (or a copy) finds the motion without the node's
 * tables, and the record stays 32 bytes. */
#define GT_SURF_MOVING 2u
static inline const gt_coord *gt_surface_ref_point(const gt_surface *s) {
  return s->kind == GT_SURF_POLYGON ? s->verts[0] : s->center;
}
/* The end point's slot: after the vertex slots (a sphere and a cone have
 * none: nverts 0). */
static inline unsigned gt_surface_motion_slot(const gt_surface *s) {
  return gt_surface_vert_slots(s);
}
/* Vertex-array entries a surface's record carries after it. */
static inline unsigned gt_surface_store_slots(const gt_surface *s) {
  return gt_surface_vert_slots(s) + ((s->flags & GT_SURF_MOVING) ? 1u : 0u);
}

#define GT_CONE_BIAS 32768

static inline gt_coord gt_cone_apex(const gt_surface *s, int a) {
  return (gt_coord)(s->normal[a] + GT_CONE_BIAS);
}
static inline gt_coord gt_cone_apex_radius(const gt_surface *s) {
  return (gt_coord)s->offset;
}
static inline void gt_cone_set_apex(gt_surface *s, const gt_coord apex[3], gt_coord apex_radius) {
  for (int a = 0; a < 3; a++)
    s->normal[a] = (gt_dirc)(apex[a] - GT_CONE_BIAS);
  s->offset = apex_radius;
  s->nverts = 0;
  s->flags = 0;
  s->verts = 0;
}

#endif
