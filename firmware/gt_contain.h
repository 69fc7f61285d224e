/*
 * gt_contain.h - point-in-polygon by Berlin's triangle fan (SIGGRAPH '85
 * notes, "Efficiency considerations in image synthesis"): P is inside the
 * polygon P0..Pn-1 iff it lies in an odd number of the triangles
 * (P0, Pi, Pi+1), i = 1..n-2. Exact integer arithmetic, 16x16->32
 * multiplies only. docs/fixed-point.md has the ranges, the tie rule
 * and the argument for why the parity is right.
 */
#ifndef GT_CONTAIN_H
#define GT_CONTAIN_H

#include <stddef.h>
#include <stdint.h>
#include "gt_config.h"

/*
 * verts: n vertices of a planar polygon, 3-D points in array units.
 * axis_u, axis_v: the two axes (0, 1, 2; distinct) of the projection plane
 * the caller picked (the polygon's dominant plane); the third coordinate is
 * ignored. (pu, pv): the point, in the same projection.
 *
 * All coordinates are halved (>> 1, to 0..32767) first. The answer is the
 * even-odd rule (so for simple polygons, plain containment; self-
 * intersecting polygons work too, with the even-odd answer). A point on an
 * edge or vertex is decided as the point (pu + e, pv - e*e) for an
 * infinitesimal e > 0 (the top-left rule, v axis pointing up): points on the
 * left and top boundary of a shape are in, on the right and bottom are out,
 * so polygons that share edges never both claim a point nor leave a crack.
 * Repeated vertices and collinear runs are fine.
 *
 * Returns 1 inside, 0 outside; 0 also if n < 3, verts is NULL or the axes
 * are out of range or equal.
 */
int gt_fan_contains(const uint16_t (*verts)[3], unsigned n, int axis_u, int axis_v, uint16_t pu,
                    uint16_t pv);

#if GT_HOST_FAST
/* The host's form of gt_fan_contains for a triangle (n = 3, valid axes),
 * the same answer: the same edge functions, the tie rule and the choice of
 * orientation by masks (whether a point is in is a coin toss to the branch
 * predictor), inline in the polygon kernel. */
static inline int gt_edge_in_fast(int32_t e, int32_t du, int32_t dv) {
  return (e > 0) | ((e == 0) & ((dv < 0) | ((dv == 0) & (du < 0))));
}
static inline int gt_tri_contains(const uint16_t (*verts)[3], int axis_u, int axis_v, uint16_t pu,
                                  uint16_t pv) {
  int32_t au = verts[0][axis_u] >> 1, av = verts[0][axis_v] >> 1;
  int32_t ru = (int16_t)((pu >> 1) - au), rv = (int16_t)((pv >> 1) - av);
  int32_t bu = (int16_t)((verts[1][axis_u] >> 1) - au),
          bv = (int16_t)((verts[1][axis_v] >> 1) - av);
  int32_t cu = (int16_t)((verts[2][axis_u] >> 1) - au),
          cv = (int16_t)((verts[2][axis_v] >> 1) - av);
  int32_t eb = bu * rv - bv * ru, ec = cu * rv - cv * ru;
  int32_t du = (int16_t)(cu - bu), dv = (int16_t)(cv - bv);
  int32_t f = du * (int16_t)(rv - bv) - dv * (int16_t)(ru - bu);
  uint32_t area = (uint32_t)eb + (uint32_t)f - (uint32_t)ec;
  int ccw =
      gt_edge_in_fast(eb, bu, bv) & gt_edge_in_fast(f, du, dv) & gt_edge_in_fast(-ec, -cu, -cv);
  int cw =
      gt_edge_in_fast(ec, cu, cv) & gt_edge_in_fast(-f, -du, -dv) & gt_edge_in_fast(-eb, -bu, -bv);
  return area != 0 && (area & 0x80000000u ? cw : ccw);
}
#endif

#endif
