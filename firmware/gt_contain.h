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

#endif
