/*
 * gt_geom.h - ray geometry kernels: where a ray is at distance t, which
 * node's volume holds a point, where a ray leaves a volume, ray-sphere and
 * ray-polygon intersection, eye rays. Fixed point in the firmware build,
 * double in the reference build (formats and error bounds:
 * docs/fixed-point.md).
 */
#ifndef GT_GEOM_H
#define GT_GEOM_H

#include <stddef.h> /* offsetof */
#include <stdint.h>
#include "gt_types.h"

/* The point of ray r at distance t. Fixed point: origin + floor(t*dir/2^14),
 * which is monotone in t on every axis: the property that makes volume
 * ownership of hits exact (docs/architecture.md). */
void gt_point_at(const gt_ray *r, gt_tval t, gt_pos p[3]);

/* Volume (cell) of the array that holds point p; points outside the cube
 * are clamped to the nearest edge cell. dims = cells per axis. */
void gt_cell_of(const uint8_t dims[3], const gt_pos p[3], uint8_t cell[3]);

/* First coordinate that belongs to cell k of n along an axis. */
gt_pos gt_cell_lo(unsigned k, unsigned n);

/* Smallest t >= 0 at which ray r is past the volume 'cell' (has left it):
 * step[a] is +1/-1 on the axes through which it leaves at that t, 0
 * elsewhere. */
gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3], int8_t step[3]);
#if !GT_REFERENCE
/* The same for the cell with faces box[0..2] (its lower faces,
 * gt_cell_lo(cell[a], dims[a])) and box[3..5] (gt_cell_lo(cell[a] + 1,
 * dims[a])): a node keeps its own from CONFIG, three divisions fewer per
 * ray than gt_cell_exit. */
gt_tval gt_cell_exit_box(const gt_ray *r, const gt_pos box[6], int8_t step[3]);
#endif

/* Smallest t >= 0 at which ray r's point is past the box [lo, hi) on
 * some axis (coordinate >= hi moving up, < lo moving down), exactly, by
 * the formula of gt_cell_exit: the octree's leaf walk. Very large if the
 * ray never leaves. */
gt_tval gt_box_exit(const gt_ray *r, const gt_pos lo[3], const gt_pos hi[3]);

/* Per-axis entry: the smallest t at which the ray's point lies inside the
 * cell's slab on every axis; used by a transit hop to find where a ray
 * that crossed an edge or a corner really went. */
gt_tval gt_cell_enter(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3]);

/* Nearest intersection with tmin < t <= tmax (tmax at most GT_T_MAX).
 * Return 1 and set *t on a hit. The polygon's also sets *t when it misses
 * a polygon whose plane it meets within the range (after which it tests
 * the point against the fan). A search passes the farthest t that could
 * still count (the nearest hit so far, the volume's exit, the light), so
 * a plane met beyond it costs a product, not a division and a fan test. */
int gt_hit_sphere_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                         gt_tval *t);
int gt_hit_polygon_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                          gt_tval *t);
#if GT_M68K_KERNELS
/* The sphere test's set-up in assembly on the 68000 (firmware/port/m68k/
 * gt_fx68k.S: bd = oc.d and a = |d|^2 into out, the exact discriminant
 * into *disc; 0 for a miss, the origin outside and moving away or disc <
 * 0), which reads the sphere's centre and radius at these offsets. The
 * cone's early miss uses it too (gt_cone_fx.c). */
int gt_sphere_disc(const gt_ray *r, const gt_surface *s, int32_t out[2], int64_t *disc);
typedef char gt_sphere_disc_layout
    [offsetof(gt_surface, center) == 10 && offsetof(gt_surface, radius) == 16 ? 1 : -1];
#endif
/* The same with t > tmin only. */
static inline int gt_hit_sphere(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  return gt_hit_sphere_within(r, s, tmin, GT_T_MAX, t);
}
static inline int gt_hit_polygon(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  return gt_hit_polygon_within(r, s, tmin, GT_T_MAX, t);
}
/* Open cone or cylinder (no caps): the roots of the squared cone, nearer
 * first; a root counts if its computed point lies between the rims and
 * within 3 units of the cone, which every hit point then is. Formats and
 * error bound: docs/fixed-point.md, 6.5. */
int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t);
/* The host's fixed build runs that kernel only where the ray's line passes
 * near the cone (gt_cone_fx.c), with the same answers: gt_hit_cone_full is
 * the whole kernel, kept for the tests to compare. */
#if GT_HOST_FAST && !GT_REFERENCE && GT_OPT_CONES && defined(__SIZEOF_INT128__)
#define GT_CONE_REACH 1
int gt_hit_cone_full(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t);
/* The cone's frame (its axis and generatrix, which the kernel derives from
 * the surface alone, at the cost of two normalisations, and what the early
 * miss derives), and gt_hit_cone from it: the same answers (the host keeps
 * a stored cone's frame). */
typedef struct {
  int64_t hh;
  int32_t H[3], W[3], cw[4], sw[4];
  int32_t sl;          /* the slant length, Q10 */
  int32_t mid[3];      /* the early miss's: the axis's midpoint, */
  uint64_t reach, far; /* (rmax + 16)^2 and the bound on R^2 */
} gt_cone_frame;
void gt_cone_frame_of(const gt_surface *s, gt_cone_frame *f);
int gt_hit_cone_framed(const gt_ray *r, const gt_surface *s, const gt_cone_frame *f, gt_tval tmin,
                       gt_tval *t);
#else
#define GT_CONE_REACH 0
#endif
/* The kernel of s's kind, hits in (tmin, tmax] (a cone's found by its
 * kernel, then refused beyond tmax). */
int gt_hit_surface_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                          gt_tval *t);
static inline int gt_hit_surface(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  return gt_hit_surface_within(r, s, tmin, GT_T_MAX, t);
}

/* Unit normal of surface s at point p (not yet faced toward the ray; for
 * spheres and cones the outward one). */
void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]);

/* Shading normal of a smooth triangle (GT_SURF_SMOOTH) at point p: its
 * vertex normals weighted by p's barycentric coordinates in the dominant
 * plane (clamped to the triangle), unit, turned to the side of 'facing'
 * (the geometric normal faced toward the ray). Returns 0, leaving ns
 * alone, if there is none (not smooth, or no area in projection). */
int gt_smooth_normal(const gt_surface *s, const gt_pos p[3], const gt_dirc facing[3],
                     gt_dirc ns[3]);

/* Eye ray through pixel (i, j). Returns 1 if it enters the cube and sets
 * r->origin to its entry point (or the eye, if the eye is inside) and
 * r->dir; returns 0 if it misses the cube (r->dir is still set). */
int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r);
/* The same through any point of the image plane (fixed build only, for
 * sampling): qi, qj are its offsets from the image centre in half pixels,
 * times 65536 (pixel i's centre is qi = (2i + 1 - width) * 65536, which
 * gives gt_eye_ray's ray exactly). lens: 0 for the lens centre (the
 * pinhole's ray), or the lens point (x, y), each in [-65536, 65536] with
 * x^2 + y^2 <= 2^32, for a camera with a lens (GT_OPT_DOF). */
int gt_eye_ray_at(const gt_camera *c, int32_t qi, int32_t qj, const int32_t *lens, gt_ray *r);

/* Clamp a computed point into the cube, as a stored coordinate. */
void gt_coord_from_pos(const gt_pos p[3], gt_coord out[3]);

/* True if surface s may meet the box [lo, hi] (a node's volume grown by
 * the storage margin): exact for spheres; for polygons a separating-axis
 * test of each fan triangle in exact integers (exact for triangles and
 * convex polygons, conservative for concave ones); for cones the bounding
 * box of the two end discs (conservative). Never false for a surface that
 * meets the box. gt_surface_box_overlap dispatches on the kind. */
int gt_sphere_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);
int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);
/* The host's fixed build tests polygons in a faster form with the same
 * answers (gt_geom.c): gt_polygon_box_overlap_portable is the 68000's,
 * kept for the tests to compare. */
#if GT_HOST_FAST && !GT_REFERENCE && GT_OPT_EXACT_OVERLAP
#define GT_BOX_FAST 1
int gt_polygon_box_overlap_portable(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);
#else
#define GT_BOX_FAST 0
#endif
int gt_surface_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);

/* Axis-aligned bounding box of a surface (for cones, of its end discs,
 * rounded outward in the fixed build); of a moving one (GT_SURF_MOVING),
 * the box swept over the shutter. A moving surface's overlap test
 * (gt_surface_box_overlap) is that box's: conservative. */
void gt_surface_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]);

#if GT_OPT_MOTION
/* Motion blur (docs/sampling.md, "Motion blur"): moving surface s at
 * instant t (Q16, [0, 1)) in *m (m may be s), moved by the displacement
 * of its reference point at t (k_motion_step, floor(t (end - ref) / 2^16)
 * on each axis), its moved vertices (and a smooth triangle's vertex
 * normals) in vbuf, room for its vertex slots; for its kernel and its
 * shading only (its flags still say GT_SURF_MOVING, and a polygon's end
 * point is not in vbuf). Testing a ray against it is testing the ray with
 * its origin moved back against the surface at rest: the kernels work on
 * differences, so the integers are the same (but for the fan test's
 * halving, docs/fixed-point.md 6.2c), the t along the ray too, and the hit
 * point is the real ray's (its owner is the node whose volume holds it). */
void gt_surface_at(const gt_surface *s, unsigned t, gt_surface *m, gt_coord (*vbuf)[3]);
#endif

/* Pixel ownership: pixel p of an image n pixels wide belongs to the
 * front-face node column whose 1/cells slice of the front face holds the
 * pixel's centre, floor((2p + 1) * cells / (2 n)); gt_tile_start(k) is the
 * first pixel of node column k (gt_tile_start(cells) == n). */
unsigned gt_pixel_home(unsigned p, unsigned n, unsigned cells);
unsigned gt_tile_start(unsigned k, unsigned n, unsigned cells);

/* Distance from point p (a ray origin) to a light position. */
gt_tval gt_distance_to(const gt_coord o[3], const gt_wpos q[3]);

/* Unit vector from origin o toward q (0 if o == q). */
int gt_direction_to(const gt_coord o[3], const gt_wpos q[3], gt_dirc d[3]);

#endif
