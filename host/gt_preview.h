/*
 * gt_preview.h - off-screen rasterisation of a mapped scene with OSMesa
 * (`gridtrace preview`), and the primary-visibility cross-check of the ray
 * tracer against it (`gridtrace crosscheck`).
 *
 * Both work in array space on the output of gt_map_scene, so the
 * rasteriser sees exactly the geometry and camera the nodes trace: the same
 * uniform scaling, the same (in the fixed build, quantised) sphere centres,
 * radii and polygon vertices, the same eye and pixel directions.
 *
 * Projection. Eye ray (i, j) runs along F + (2i+1-W) R + (2j+1-H) D
 * (gt_camera). With M = [R D F] and q = P - eye, M^-1 q = s (ki, kj, 1), so
 * P lies on the ray of the continuous pixel position ki = 2x-W, kj = 2y-H:
 * the projection matrix maps q to clip space (|F| ki' / W, |F| kj' / H,
 * depth, |F| s) with (ki', kj') = s (ki, kj). NDC x = ki / W puts GL pixel
 * i's centre (window x = i + 1/2) on ray column i exactly; likewise for
 * rows, with no flip: window row j (row j of the bottom-up OSMesa buffer)
 * is ray-tracer row j (y points down in array space). The depth range runs
 * from half the distance between the eye and the nearest surface (a lower
 * bound from each surface's sphere / plane), but no nearer than 1e-4 of the
 * far plane (depth precision; only an eye practically touching a surface
 * loses anything), to the farthest surface bound.
 *
 * Tessellation. A sphere seen from outside is drawn as its visible cap
 * only, a latitude/longitude grid whose pole points at the eye: the last
 * ring is the silhouette circle, so the projected outline is a regular
 * N-gon around the true outline. The ring is widened by 2 / (1 + cos(pi/N))
 * so the N-gon's edges cut the true circle (outline error within +-
 * (pi/N)^2 / 4 of the projected radius), and N is chosen from the
 * projected radius so that error is at most GT_PREVIEW_OUTLINE_ERR pixels
 * (N in 12..GT_PREVIEW_MAX_SEGMENTS, gt_preview_segments). The rings are
 * as far apart as the segments (2 pi / N), and every other vertex lies at
 * radius r * 2 / (1 + cos(dt/2) cos(df/2)), so the facets cut the sphere
 * instead of lying inside it (half the depth error, which decides where
 * two surfaces that cross appear to meet). A sphere that contains the eye
 * is a full latitude/longitude sphere of 256 segments.
 * Polygons: convex ones are drawn as triangle fans; any other (concave or
 * self-intersecting) with the stencil parity trick: the fan from vertex 0
 * toggles a stencil bit where it passes the depth test, then the fan is
 * drawn again where the bit is set, which fills exactly the points covered
 * an odd number of times (the even-odd rule), the rule the ray tracer's
 * triangle-fan containment test applies (gt_contain.h). No ear clipping,
 * so degenerate and self-intersecting polygons need no special case.
 *
 * Cones (open, no caps): a strip of n planar trapezoids between
 * generatrices, exact along each of them (two generatrices of a cone meet
 * at the apex, of a cylinder are parallel), with both rims widened by
 * 2 / (1 + cos(pi/n)) so the n-gons cut the true circles, and n chosen from
 * the larger projected rim radius as for spheres.
 */
#ifndef GT_PREVIEW_H
#define GT_PREVIEW_H

#include <stddef.h>
#include <stdint.h>
#include "gt_map.h"

/* largest outline error of a tessellated sphere, in pixels (0.05 gives
 * about 0.992 agreement on SPD balls-3 in the reference build, 0.01 0.999) */
#define GT_PREVIEW_OUTLINE_ERR 0.01
/* most segments around a sphere */
#define GT_PREVIEW_MAX_SEGMENTS 1024

enum {
  GT_PREVIEW_SHADED = 0, /* Lambert with the scene's lights and ambient */
  GT_PREVIEW_IDS = 1     /* flat colour = surface id + 1 as 24-bit RGB */
};

/* Rasterise m at m->cam.width x m->cam.height with OSMesa.
 * GT_PREVIEW_SHADED: fills rgb (width*height*3, top row first).
 * GT_PREVIEW_IDS: fills ids (width*height, row j = pixel row j): 0 for the
 * background, else surface id + 1.
 * Returns GT_OK; or with a message in err GT_EFAIL (OSMesa could not
 * create or bind a context, OpenGL failed) or GT_ENOMEM. */
int gt_preview_render(const gt_mapped_scene *m, int mode, uint8_t *rgb, uint32_t *ids, char *err,
                      size_t errcap);

/* The ray tracer's primary visibility: for every pixel, the surface the
 * array would hit first with that pixel's eye ray (gt_eye_ray; every
 * surface tested with gt_hit_surface and tmin = GT_T_EPS,
 * as gt_node.c does for every ray; nearest t, equal t to the lower id).
 * ids as for GT_PREVIEW_IDS. Returns GT_OK, GT_EFAIL (a degenerate
 * camera) or GT_ENOMEM, with a message in err. */
int gt_trace_ids(const gt_mapped_scene *m, uint32_t *ids, char *err, size_t errcap);

typedef struct {
  unsigned long pixels, agree;
  unsigned long silhouette, silhouette_agree; /* silhouette pixels, see below */
  unsigned long interior, interior_agree;     /* all the others */
  double agree_fraction, interior_agree_fraction, silhouette_agree_fraction;
} gt_crosscheck_stats;

/* Compare two id maps of w x h pixels. A silhouette pixel is one whose id
 * differs from that of one of its 4-neighbours in a or in b. A fraction
 * over zero pixels is 1. The tests (tests/integration/test_preview.sh)
 * require agree_fraction >= 0.99 (all pixels, silhouettes included) and
 * interior_agree_fraction >= 0.999. */
void gt_compare_ids(const uint32_t *a, const uint32_t *b, unsigned w, unsigned h,
                    gt_crosscheck_stats *st);

/* Segments around a sphere whose silhouette has a projected radius of
 * radius_px pixels (the tessellation rule above). */
unsigned gt_preview_segments(double radius_px);

#endif
