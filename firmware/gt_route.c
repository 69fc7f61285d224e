/*
 * gt_route.c - topology, the volume map and packet routing (gt_route.h).
 */
#include "gt_route.h"
#include "gt_geom.h"

/* ---------------- topology ---------------- */

unsigned gt_route_node_count(const uint8_t dims[3]) {
  return (unsigned)dims[0] * dims[1] * dims[2];
}

unsigned gt_route_id(const uint8_t dims[3], const uint8_t cell[3]) {
  return cell[0] + dims[0] * (cell[1] + dims[1] * (unsigned)cell[2]);
}

void gt_route_cell(const uint8_t dims[3], unsigned id, uint8_t cell[3]) {
  cell[0] = (uint8_t)(id % dims[0]);
  cell[1] = (uint8_t)(id / dims[0] % dims[1]);
  cell[2] = (uint8_t)(id / dims[0] / dims[1]);
}

/* A cell has a -a neighbour unless it is the first along a, and a +a
 * neighbour unless it is the last. */
static int wired(const uint8_t dims[3], const uint8_t cell[3], int link) {
  int a = link / 2;
  return link & 1 ? cell[a] + 1 < dims[a] : cell[a] > 0;
}

unsigned gt_route_link_mask(const uint8_t dims[3], const uint8_t cell[3]) {
  unsigned mask = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (wired(dims, cell, l))
      mask |= 1u << l;
  return mask;
}

/* The cell one step across 'link', which must be wired. */
static void step_across(const uint8_t cell[3], int link, uint8_t nb[3]) {
  nb[0] = cell[0];
  nb[1] = cell[1];
  nb[2] = cell[2];
  nb[link / 2] = (uint8_t)(cell[link / 2] + (link & 1 ? 1 : -1));
}

int gt_route_neighbour(const uint8_t dims[3], const uint8_t cell[3], int link, uint8_t nb[3]) {
  if (link >= 0 && link < GT_LINKS && wired(dims, cell, link)) {
    step_across(cell, link, nb);
    return 1;
  }
  nb[0] = cell[0];
  nb[1] = cell[1];
  nb[2] = cell[2];
  return 0;
}

int gt_route_toward(const uint8_t from[3], const uint8_t to[3]) {
  for (int a = 0; a < 3; a++) {
    if (to[a] > from[a])
      return gt_route_link(a, 1);
    if (to[a] < from[a])
      return gt_route_link(a, 0);
  }
  return GT_ROUTE_HERE;
}

void gt_route_pixel_home(const uint8_t dims[3], unsigned w, unsigned h, unsigned px, unsigned py,
                         uint8_t home[3]) {
  home[0] = (uint8_t)gt_pixel_home(px, w, dims[0]);
  home[1] = (uint8_t)gt_pixel_home(py, h, dims[1]);
  home[2] = 0;
}

int gt_route_return(const uint8_t dims[3], unsigned w, unsigned h, const uint8_t cell[3],
                    const gt_ret *t) {
  uint8_t home[3];
  gt_route_pixel_home(dims, w, h, t->px, t->py, home);
  return gt_route_toward(cell, home);
}

/* ---------------- the volume map: a uniform grid ---------------- */

void gt_volmap_cell_of(const gt_volmap *m, const gt_pos p[3], uint8_t cell[3]) {
  gt_cell_of(m->dims, p, cell);
}

int gt_volmap_holds(const gt_volmap *m, const uint8_t cell[3], const gt_pos p[3]) {
  uint8_t c[3];
  gt_cell_of(m->dims, p, c);
  return gt_route_same(c, cell);
}

void gt_volmap_box(const gt_volmap *m, const uint8_t cell[3], gt_pos lo[3], gt_pos hi[3]) {
  for (int a = 0; a < 3; a++) {
    lo[a] = gt_cell_lo(cell[a], m->dims[a]);
    hi[a] = gt_cell_lo(cell[a] + 1u, m->dims[a]);
  }
}

/* Cells are boxes ordered along each axis, so the cells of the two corners
 * bound every cell the box meets. */
void gt_volmap_cells_of_box(const gt_volmap *m, const gt_pos mn[3], const gt_pos mx[3],
                            uint8_t lo[3], uint8_t hi[3]) {
  gt_cell_of(m->dims, mn, lo);
  gt_cell_of(m->dims, mx, hi);
}

gt_tval gt_volmap_enter(const gt_volmap *m, const uint8_t cell[3], const gt_ray *r) {
  return gt_cell_enter(r, m->dims, cell);
}

/* ---------------- routing rays ---------------- */

/* A new eye ray is routed as one arriving on its way to its origin. */
void gt_route_primary(const gt_volmap *m, const uint8_t cell[3], gt_ray *r) {
  r->route = GT_ROUTE_TO_ORIGIN;
  (void)gt_route_ray_arrive(m, cell, r);
}

int gt_route_ray_arrive(const gt_volmap *m, const uint8_t cell[3], gt_ray *r) {
  if (r->route == GT_ROUTE_TO_ORIGIN || r->route == GT_ROUTE_TRANSIT) {
    /* the cell the ray is bound for: its origin's, or, after an edge or
     * corner, the one it really went to: the cell of its point at the time
     * it enters this cell's slabs on every axis (docs/architecture.md,
     * "Leaving a volume") */
    gt_pos p[3] = {r->origin[0], r->origin[1], r->origin[2]};
    uint8_t target[3];
    if (r->route == GT_ROUTE_TRANSIT)
      gt_point_at(r, gt_cell_enter(r, m->dims, cell), p);
    gt_cell_of(m->dims, p, target);
    if (!gt_route_same(target, cell)) {
      int link = gt_route_toward(cell, target); /* wired: target is in the array */
      if (r->route == GT_ROUTE_TRANSIT) {
        uint8_t next[3];
        step_across(cell, link, next);
        r->route = gt_route_same(next, target) ? GT_ROUTE_TRACE : GT_ROUTE_TRANSIT;
      }
      return link;
    }
  }
  r->route = GT_ROUTE_TRACE;
  return GT_ROUTE_HERE;
}

void gt_route_ray_exit(const gt_volmap *m, const uint8_t cell[3], const gt_ray *r, gt_tval tlight,
                       gt_ray_exit *x) {
  int8_t step[3];
  int axes = 0, leaves = 0;
#if !GT_REFERENCE
  gt_pos box[6];
  const gt_pos *faces = m->own;
  if (!faces) {
    gt_volmap_box(m, cell, box, box + 3);
    faces = box;
  }
  x->t = gt_cell_exit_box(r, faces, step);
#else
  x->t = gt_cell_exit(r, m->dims, cell, step);
#endif
  x->route = GT_ROUTE_TRACE;
  if (r->kind == GT_RAY_SHADOW && tlight < x->t) {
    x->hop = GT_ROUTE_LIGHT;
    return;
  }
  /* the axes it crosses at the exit: one is a face (the next cell is a
   * neighbour), two or three an edge or corner (a diagonal cell, reached
   * through the in-between neighbours, x first) */
  x->hop = GT_ROUTE_OUT;
  for (int a = 2; a >= 0; a--) {
    if (!step[a])
      continue;
    int c = cell[a] + step[a];
    if (c < 0 || c >= m->dims[a])
      leaves = 1;
    axes++;
    x->hop = (uint8_t)gt_route_link(a, step[a] > 0);
  }
  if (leaves || axes == 0) {
    x->hop = GT_ROUTE_OUT;
    return;
  }
  x->route = axes == 1 ? GT_ROUTE_TRACE : GT_ROUTE_TRANSIT;
}
