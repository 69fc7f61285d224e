/*
 * gt_route.h - where a packet goes next: the array's topology and the
 * routing of ray and return packets, as pure functions (no state, no
 * allocation, freestanding; the same in the fixed and reference builds).
 *
 * One module decides every route, and everything that models the array
 * asks it: the node program, the lean pass counter (host/gt_analyze.c),
 * the simulated array and the node processes' backplane (sim/), and the
 * host (host/gt_render.c, the stats). So a packet's path cannot differ
 * between the array and its models.
 *
 * Three layers:
 *  - topology: the dims[0] x dims[1] x dims[2] mesh without wrap-around;
 *    node ids, links, neighbours, link masks, the dimension-order hop, and
 *    which front-face node a pixel belongs to;
 *  - the volume map (gt_volmap): which cell holds a point, where a ray
 *    enters and leaves a cell, a cell's bounding box. It is the only
 *    caller of the volume kernels (gt_cell_of, gt_cell_enter, gt_cell_exit
 *    in gt_geom.c) outside gt_geom.c, so that volumes that are no longer
 *    a uniform grid change this module and those kernels only;
 *  - routing: the next hop of a ray packet (on arrival, and when it leaves
 *    a cell without a hit) and of a return packet.
 * Design and argument: docs/architecture.md, "Routing".
 */
#ifndef GT_ROUTE_H
#define GT_ROUTE_H

#include <stdint.h>
#include "gt_port.h"
#include "gt_types.h"

/* A hop is a link (GT_LINK_XM ... GT_LINK_ZP, gt_port.h: link 2a goes
 * toward -a, 2a + 1 toward +a, and the neighbour sees link l as l ^ 1),
 * or one of these: */
enum {
  GT_ROUTE_HERE = GT_LINKS, /* no hop: the packet is where it must be */
  GT_ROUTE_OUT,             /* a ray leaving the array here (it ends) */
  GT_ROUTE_LIGHT,           /* a shadow ray whose light lies in this cell (it ends) */
};

/* The link from a cell toward -axis (up = 0) or +axis (up = 1). */
static inline int gt_route_link(int axis, int up) {
  return 2 * axis + (up ? 1 : 0);
}
/* The same link seen from the neighbour at its other end. */
static inline int gt_route_opposite(int link) {
  return link ^ 1;
}
static inline int gt_route_same(const uint8_t a[3], const uint8_t b[3]) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* ---------------- topology ---------------- */

/* Nodes of the array, and node id <-> cell: id = x + dims[0] * (y +
 * dims[1] * z), x fastest (the order of --port and of the stats). */
unsigned gt_route_node_count(const uint8_t dims[3]);
unsigned gt_route_id(const uint8_t dims[3], const uint8_t cell[3]);
void gt_route_cell(const uint8_t dims[3], unsigned id, uint8_t cell[3]);

/* The cell across 'link' from 'cell': returns 1 and sets nb if the link is
 * wired (the neighbour is inside the array); otherwise returns 0 and sets
 * nb = cell (so GT_ROUTE_HERE "arrives" where it started). */
int gt_route_neighbour(const uint8_t dims[3], const uint8_t cell[3], int link, uint8_t nb[3]);

/* Bit l set: link l of the cell is wired (what a board's IDENTIFY must
 * report for its place in the array). */
unsigned gt_route_link_mask(const uint8_t dims[3], const uint8_t cell[3]);

/* The first hop from 'from' toward 'to' in dimension order x, y, z, or
 * GT_ROUTE_HERE when they are the same cell. On a mesh without
 * wrap-around these routes never form a cycle (docs/architecture.md,
 * "Deadlock freedom"), and take the Manhattan number of hops. */
int gt_route_toward(const uint8_t from[3], const uint8_t to[3]);

/* The front-face node that owns pixel (px, py) of a w x h image
 * (gt_pixel_home on x and y, z = 0). */
void gt_route_pixel_home(const uint8_t dims[3], unsigned w, unsigned h, unsigned px, unsigned py,
                         uint8_t home[3]);

/* The next hop of a return packet at 'cell': toward its pixel's home, or
 * GT_ROUTE_HERE if this is the home (add it into the pixel). */
int gt_route_return(const uint8_t dims[3], unsigned w, unsigned h, const uint8_t cell[3],
                    const gt_ret *t);

/* ---------------- the volume map ---------------- */

/* The volumes of the array's cells. Today the uniform grid of dims: cell
 * k of n along an axis holds [ceil(k * 65536 / n), ceil((k + 1) * 65536
 * / n)). A map is a view of its owner's data (the node's configured dims),
 * cheap to pass and never copied; a map of moving volumes would refer to
 * their corners in the same way. dims is also the mesh of the topology. */
typedef struct {
  const uint8_t *dims; /* cells per axis */
  const gt_pos *own;   /* the faces of the caller's own cell (gt_cell_exit_box), or NULL */
} gt_volmap;

static inline void gt_volmap_grid(gt_volmap *m, const uint8_t dims[3]) {
  m->dims = dims;
  m->own = 0;
}
/* ... whose caller passes its own cell to gt_route_ray_exit, with that
 * cell's faces (lower, then upper) kept */
static inline void gt_volmap_own(gt_volmap *m, const gt_pos box[6]) {
  m->own = box;
}

/* The cell whose volume holds point p (points outside the cube: the
 * nearest cell at the border); 1 if that is 'cell' (the ownership rule). */
void gt_volmap_cell_of(const gt_volmap *m, const gt_pos p[3], uint8_t cell[3]);
int gt_volmap_holds(const gt_volmap *m, const uint8_t cell[3], const gt_pos p[3]);

/* The cell's bounding box [lo, hi) (for the grid: the volume itself). */
void gt_volmap_box(const gt_volmap *m, const uint8_t cell[3], gt_pos lo[3], gt_pos hi[3]);

/* A box of cells [lo, hi] (inclusive) holding every cell whose volume
 * meets the box of points [mn, mx]: where a set-up record spreads. */
void gt_volmap_cells_of_box(const gt_volmap *m, const gt_pos mn[3], const gt_pos mx[3],
                            uint8_t lo[3], uint8_t hi[3]);

/* The smallest t at which ray r's point lies in the cell's slab on every
 * axis (the largest per-axis entry): where the ray enters the volume, if
 * it does. */
gt_tval gt_volmap_enter(const gt_volmap *m, const uint8_t cell[3], const gt_ray *r);

/* ---------------- routing rays ---------------- */

/* A new eye ray at its pixel's home cell: route GT_ROUTE_TRACE if its
 * origin lies in that cell's volume, else GT_ROUTE_TO_ORIGIN (sets r->route). */
void gt_route_primary(const gt_volmap *m, const uint8_t cell[3], gt_ray *r);

/* A ray packet has arrived at 'cell'. A ray on its way to its origin's
 * cell (TO_ORIGIN) or passing an edge or corner (TRANSIT) goes on: the
 * link is returned and r->route set for the next cell (TRANSIT until the
 * hop that reaches the cell the ray really went to, then TRACE). Returns
 * GT_ROUTE_HERE, with r->route = GT_ROUTE_TRACE, if the ray is to be
 * traced in this cell. */
int gt_route_ray_arrive(const gt_volmap *m, const uint8_t cell[3], gt_ray *r);

/* Where a ray traced in a cell leaves it, and where it goes if nothing
 * here stops it. */
typedef struct {
  gt_tval t;     /* the smallest t at which the ray's point is outside the cell */
  uint8_t hop;   /* a link; GT_ROUTE_OUT; or GT_ROUTE_LIGHT */
  uint8_t route; /* with a link: the packet's route, TRACE through a face,
                    TRANSIT through an edge or a corner (first hop x, y, z) */
} gt_ray_exit;

/* The exit of ray r from 'cell'. A shadow ray whose light (at distance
 * tlight; ignored for other rays) comes before the exit ends here
 * (GT_ROUTE_LIGHT); a ray that leaves the array, or never leaves the cell,
 * ends too (GT_ROUTE_OUT). */
void gt_route_ray_exit(const gt_volmap *m, const uint8_t cell[3], const gt_ray *r, gt_tval tlight,
                       gt_ray_exit *x);

#endif
