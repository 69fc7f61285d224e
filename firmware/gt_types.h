/*
 * gt_types.h - what a node works on: rays, returns, surfaces, materials,
 * lights and the camera, in the build's scalar types (gt_num.h).
 */
#ifndef GT_TYPES_H
#define GT_TYPES_H

#include <stdint.h>
#include "gt_num.h"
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
} gt_material;

typedef struct {
  gt_wpos pos[3];
  gt_coef color[3];
} gt_light;

typedef struct {
  uint16_t width, height;
  gt_wpos eye[3];
  gt_cam forward[3], right[3], down[3];
} gt_camera;

enum { GT_SURF_SPHERE = 1, GT_SURF_POLYGON = 2 };

/* Surfaces as stored in a node's arena. */
typedef struct {
  uint8_t kind; /* GT_SURF_* */
  uint8_t material;
  uint8_t nverts;         /* polygon */
  uint8_t axis_u, axis_v; /* polygon: dominant-plane axes for containment */
  uint32_t id;
  gt_coord center[3]; /* sphere */
  gt_coord radius;
  gt_dirc normal[3]; /* polygon plane normal */
#if GT_REFERENCE
  double offset;
#else
  int32_t offset; /* normal . p, array units * 2^14 */
#endif
  gt_coord (*verts)[3]; /* polygon vertices, in the arena after the record */
} gt_surface;

#endif
