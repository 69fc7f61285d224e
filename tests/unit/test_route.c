/*
 * test_route.c - the topology and routing module (firmware/gt_route.c).
 *
 * Exhaustive over small arrays (1x1, 2x3, 3x2, 10x10, 4x4x4, 2x3x4, 5x1x3,
 * 1x7 and a 255-long row):
 *  - node id <-> cell round trips both ways, x fastest;
 *  - the neighbour across link l of the neighbour across l ^ 1 is back,
 *    a wired neighbour is one step along the link's axis and sign, an
 *    unwired link is exactly a border, and non-links are never wired;
 *  - link masks are the wired links (the number of set bits is twice the
 *    number of mesh edges);
 *  - the dimension-order hop reaches every target from every cell in the
 *    Manhattan number of hops over wired links, x first, then y, then z;
 *  - return packets reach their pixel's home (checked in double) likewise.
 * On random rays, against a double-precision check of the ray's point
 * P(t) = origin + floor(t * dir / 2^14): a new eye ray's route and its way
 * to its origin's cell; along each ray's walk through the array, the exit
 * time (P(t - 1) inside the cell, P(t) outside), the hop after a miss
 * (the lowest crossed axis, TRACE through a face, TRANSIT through an edge
 * or corner, OUT when the next cell is outside the array), the transit
 * hops ending in the diagonal cell P(t) lies in, and the shadow ray's
 * LIGHT. Rays aimed exactly at edges and corners make sure transits are
 * exercised.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gt_geom.h"
#include "gt_route.h"
#include "gt_test.h"

static const uint8_t shapes[][3] = {{1, 1, 1},   {2, 3, 1}, {3, 2, 1},  {10, 10, 1},
                                    {4, 4, 4},   {2, 3, 4}, {5, 1, 3},  {1, 7, 1},
                                    {255, 1, 1}, {1, 1, 6}, {16, 16, 1}};
#define NSHAPES (sizeof shapes / sizeof shapes[0])

static uint32_t rnd(uint32_t m) {
  return (uint32_t)(gt_test_rand64() % m);
}

static unsigned count_of(const uint8_t d[3]) {
  return (unsigned)d[0] * d[1] * d[2];
}

/* ------------------------------------------------------------ topology */

static void test_id_cell_round_trip(void) {
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    unsigned n = count_of(d);
    GT_CHECK(gt_route_node_count(d) == n, "node count of %ux%ux%u", d[0], d[1], d[2]);
    for (unsigned id = 0; id < n; id++) {
      uint8_t c[3];
      gt_route_cell(d, id, c);
      GT_CHECK(c[0] < d[0] && c[1] < d[1] && c[2] < d[2], "id %u: cell outside", id);
      GT_CHECK(gt_route_id(d, c) == id, "id %u -> (%u,%u,%u) -> %u", id, c[0], c[1], c[2],
               gt_route_id(d, c));
    }
    unsigned expect = 0; /* x fastest, then y, then z */
    for (unsigned z = 0; z < d[2]; z++)
      for (unsigned y = 0; y < d[1]; y++)
        for (unsigned x = 0; x < d[0]; x++) {
          uint8_t c[3] = {(uint8_t)x, (uint8_t)y, (uint8_t)z}, back[3];
          GT_CHECK(gt_route_id(d, c) == expect, "(%u,%u,%u) has id %u, want %u", x, y, z,
                   gt_route_id(d, c), expect);
          gt_route_cell(d, expect, back);
          GT_CHECK(gt_route_same(back, c), "cell of id %u", expect);
          expect++;
        }
  }
}

static void test_link_numbering(void) {
  GT_CHECK(gt_route_link(0, 0) == GT_LINK_XM && gt_route_link(0, 1) == GT_LINK_XP &&
               gt_route_link(1, 0) == GT_LINK_YM && gt_route_link(1, 1) == GT_LINK_YP &&
               gt_route_link(2, 0) == GT_LINK_ZM && gt_route_link(2, 1) == GT_LINK_ZP,
           "gt_route_link disagrees with gt_port.h's link numbers");
  for (int l = 0; l < GT_LINKS; l++)
    GT_CHECK(gt_route_opposite(l) == (l ^ 1) && gt_route_opposite(gt_route_opposite(l)) == l,
             "opposite of link %d", l);
  GT_CHECK((int)GT_ROUTE_HERE == (int)GT_LINKS && GT_ROUTE_OUT != GT_ROUTE_HERE &&
               GT_ROUTE_LIGHT != GT_ROUTE_OUT && (int)GT_ROUTE_OUT >= (int)GT_LINKS &&
               (int)GT_ROUTE_LIGHT >= (int)GT_LINKS,
           "hop codes overlap the links");
}

static void test_neighbour_symmetry(void) {
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    for (unsigned id = 0; id < count_of(d); id++) {
      uint8_t c[3];
      gt_route_cell(d, id, c);
      for (int l = 0; l < GT_LINKS; l++) {
        uint8_t nb[3], back[3];
        int a = l / 2, wired = gt_route_neighbour(d, c, l, nb);
        int border = (l & 1) ? c[a] == d[a] - 1 : c[a] == 0;
        GT_CHECK(wired == !border, "%ux%ux%u cell %u link %d: wired %d at border %d", d[0], d[1],
                 d[2], id, l, wired, border);
        if (!wired) {
          GT_CHECK(gt_route_same(nb, c), "unwired link %d of cell %u moved", l, id);
          continue;
        }
        for (int b = 0; b < 3; b++)
          GT_CHECK(nb[b] == c[b] + (b == a ? ((l & 1) ? 1 : -1) : 0),
                   "link %d of cell %u: neighbour not one step along axis %d", l, id, a);
        GT_CHECK(gt_route_neighbour(d, nb, l ^ 1, back) && gt_route_same(back, c),
                 "%ux%ux%u cell %u: across %d and back across %d is not home", d[0], d[1], d[2], id,
                 l, l ^ 1);
        GT_CHECK(gt_route_id(d, nb) < count_of(d), "neighbour outside the array");
      }
      int odd[] = {-1, GT_ROUTE_HERE, GT_ROUTE_OUT, GT_ROUTE_LIGHT, 100};
      for (unsigned k = 0; k < sizeof odd / sizeof odd[0]; k++) {
        uint8_t nb[3] = {9, 9, 9};
        GT_CHECK(!gt_route_neighbour(d, c, odd[k], nb) && gt_route_same(nb, c),
                 "hop %d is not a link, yet is wired", odd[k]);
      }
    }
  }
}

static void test_link_masks(void) {
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    unsigned bits = 0;
    for (unsigned id = 0; id < count_of(d); id++) {
      uint8_t c[3], nb[3];
      gt_route_cell(d, id, c);
      unsigned mask = gt_route_link_mask(d, c);
      GT_CHECK(mask < 64, "mask 0x%x has bits past the six links", mask);
      for (int l = 0; l < GT_LINKS; l++)
        GT_CHECK(((mask >> l) & 1u) == (unsigned)gt_route_neighbour(d, c, l, nb),
                 "cell %u: mask 0x%x, link %d", id, mask, l);
      for (int l = 0; l < GT_LINKS; l++)
        bits += (mask >> l) & 1u;
    }
    unsigned edges = (unsigned)(d[0] - 1) * d[1] * d[2] + (unsigned)d[0] * (d[1] - 1) * d[2] +
                     (unsigned)d[0] * d[1] * (d[2] - 1);
    GT_CHECK(bits == 2 * edges, "%ux%ux%u: %u link ends for %u mesh edges", d[0], d[1], d[2], bits,
             edges);
  }
  /* the boards' cabling as IDENTIFY reports it: corners, edges, inside */
  const uint8_t sq[3] = {10, 10, 1}, cu[3] = {4, 4, 4}, one[3] = {1, 1, 1};
  const uint8_t c00[3] = {0, 0, 0}, c90[3] = {9, 0, 0}, c55[3] = {5, 5, 0}, c99[3] = {9, 9, 0};
  const uint8_t i111[3] = {1, 2, 1}, c333[3] = {3, 3, 3};
  GT_CHECK(gt_route_link_mask(one, c00) == 0, "1x1: no links");
  GT_CHECK(gt_route_link_mask(sq, c00) == ((1u << GT_LINK_XP) | (1u << GT_LINK_YP)), "10x10 (0,0)");
  GT_CHECK(gt_route_link_mask(sq, c90) == ((1u << GT_LINK_XM) | (1u << GT_LINK_YP)), "10x10 (9,0)");
  GT_CHECK(gt_route_link_mask(sq, c99) == ((1u << GT_LINK_XM) | (1u << GT_LINK_YM)), "10x10 (9,9)");
  GT_CHECK(gt_route_link_mask(sq, c55) == 15u, "10x10 inside: four links");
  GT_CHECK(gt_route_link_mask(cu, i111) == 63u, "4x4x4 inside: six links");
  GT_CHECK(gt_route_link_mask(cu, c333) ==
               ((1u << GT_LINK_XM) | (1u << GT_LINK_YM) | (1u << GT_LINK_ZM)),
           "4x4x4 far corner");
}

static int manhattan(const uint8_t a[3], const uint8_t b[3]) {
  int m = 0;
  for (int k = 0; k < 3; k++)
    m += a[k] > b[k] ? a[k] - b[k] : b[k] - a[k];
  return m;
}

/* Follow gt_route_toward from 'from' to 'to'; a reason on failure. */
static const char *walk_toward(const uint8_t d[3], const uint8_t from[3], const uint8_t to[3]) {
  uint8_t cur[3] = {from[0], from[1], from[2]};
  int hops = 0, last_axis = 0, dist = manhattan(from, to);
  for (;;) {
    int l = gt_route_toward(cur, to);
    if (l == GT_ROUTE_HERE)
      break;
    uint8_t nb[3];
    if (l < 0 || l >= GT_LINKS || !gt_route_neighbour(d, cur, l, nb))
      return gt_test_fmt("hop %d from (%u,%u,%u) is not a wired link", l, cur[0], cur[1], cur[2]);
    if (l / 2 < last_axis)
      return gt_test_fmt("hop along axis %d after axis %d: not dimension order", l / 2, last_axis);
    last_axis = l / 2;
    if (manhattan(nb, to) != manhattan(cur, to) - 1)
      return "a hop that does not come closer";
    memcpy(cur, nb, 3);
    if (++hops > dist)
      return "more hops than the Manhattan distance";
  }
  if (!gt_route_same(cur, to) || hops != dist)
    return gt_test_fmt("stopped at (%u,%u,%u) after %d hops, distance %d", cur[0], cur[1], cur[2],
                       hops, dist);
  return NULL;
}

static void test_toward_manhattan(void) {
  long pairs = 0;
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    unsigned n = count_of(d);
    for (unsigned i = 0; i < n; i++)
      for (unsigned j = 0; j<n; j += n> 300 ? 7 : 1) {
        uint8_t a[3], b[3];
        gt_route_cell(d, i, a);
        gt_route_cell(d, j, b);
        const char *why = walk_toward(d, a, b);
        GT_CHECK(!why, "%ux%ux%u from %u to %u: %s", d[0], d[1], d[2], i, j, why);
        pairs++;
      }
  }
  fprintf(stderr, "test_route: dimension-order routes of %ld cell pairs\n", pairs);
}

static void test_returns_reach_home(void) {
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    for (int k = 0; k < 40; k++) {
      unsigned w = 1 + rnd(k < 20 ? 40 : 700), h = 1 + rnd(k < 20 ? 40 : 700);
      unsigned px = rnd(w), py = rnd(h), cell_id = rnd(count_of(d));
      uint8_t home[3], cur[3];
      gt_route_pixel_home(d, w, h, px, py, home);
      /* the front-face node whose slice of the face holds the pixel's centre */
      unsigned want_x = (unsigned)floor((2.0 * px + 1) * d[0] / (2.0 * w));
      unsigned want_y = (unsigned)floor((2.0 * py + 1) * d[1] / (2.0 * h));
      GT_CHECK(home[0] == want_x && home[1] == want_y && home[2] == 0,
               "pixel (%u,%u) of %ux%u on %ux%ux%u: home (%u,%u,%u), want (%u,%u,0)", px, py, w, h,
               d[0], d[1], d[2], home[0], home[1], home[2], want_x, want_y);
      gt_ret t = {(uint16_t)px, (uint16_t)py, {0, 0, 0}};
      gt_route_cell(d, cell_id, cur);
      int dist = manhattan(cur, home), hops = 0, l;
      while ((l = gt_route_return(d, w, h, cur, &t)) != GT_ROUTE_HERE) {
        uint8_t nb[3];
        GT_CHECK(gt_route_neighbour(d, cur, l, nb), "return hop %d not wired", l);
        memcpy(cur, nb, 3);
        GT_CHECK(++hops <= dist, "return takes more than %d hops", dist);
      }
      GT_CHECK(gt_route_same(cur, home) && hops == dist, "return absorbed away from home");
    }
  }
}

/* ---------------------------------------------------------- the volumes */

/* The double-precision model: the ray's point and the (unclamped) cell
 * index of a coordinate, both exact in double for these magnitudes. */
static double point_d(const gt_ray *r, int a, double t) {
  return (double)r->origin[a] + floor(t * (double)r->dir[a] / 16384.0);
}
static int cell_d(double v, unsigned n) {
  return (int)floor(v * n / 65536.0);
}
static void cell_of_d(const gt_ray *r, double t, const uint8_t d[3], int c[3]) {
  for (int a = 0; a < 3; a++)
    c[a] = cell_d(point_d(r, a, t), d[a]);
}
static int in_cell_d(const gt_ray *r, double t, const uint8_t d[3], const uint8_t cell[3]) {
  int c[3];
  cell_of_d(r, t, d, c);
  return c[0] == cell[0] && c[1] == cell[1] && c[2] == cell[2];
}

static void test_volmap_grid(void) {
  for (unsigned s = 0; s < NSHAPES; s++) {
    const uint8_t *d = shapes[s];
    gt_volmap vol;
    gt_volmap_grid(&vol, d);
    for (unsigned id = 0; id < count_of(d); id++) {
      uint8_t c[3], got[3];
      gt_pos lo[3], hi[3];
      gt_route_cell(d, id, c);
      gt_volmap_box(&vol, c, lo, hi);
      for (int a = 0; a < 3; a++) {
        /* [ceil(k * 65536 / n), ceil((k + 1) * 65536 / n)) */
        double want_lo = ceil(c[a] * 65536.0 / d[a]), want_hi = ceil((c[a] + 1) * 65536.0 / d[a]);
        GT_CHECK(lo[a] == (gt_pos)want_lo && hi[a] == (gt_pos)want_hi, "box of cell %u axis %d", id,
                 a);
      }
      gt_pos corner[2][3] = {{lo[0], lo[1], lo[2]}, {hi[0] - 1, hi[1] - 1, hi[2] - 1}};
      for (int k = 0; k < 2; k++) {
        gt_volmap_cell_of(&vol, corner[k], got);
        GT_CHECK(gt_route_same(got, c) && gt_volmap_holds(&vol, c, corner[k]),
                 "cell %u does not hold its box corner %d", id, k);
      }
      for (int a = 0; a < 3; a++) { /* just outside, on each side that has a neighbour */
        gt_pos p[3] = {lo[0], lo[1], lo[2]};
        if (c[a] > 0) {
          p[a] = lo[a] - 1;
          GT_CHECK(!gt_volmap_holds(&vol, c, p), "cell %u holds a point below it on %d", id, a);
        }
        if (c[a] + 1 < d[a]) {
          p[a] = hi[a];
          GT_CHECK(!gt_volmap_holds(&vol, c, p), "cell %u holds a point above it on %d", id, a);
        }
      }
    }
    /* a box of points meets exactly the cells between its corners' cells */
    for (int k = 0; k < 200; k++) {
      gt_pos mn[3], mx[3];
      uint8_t lo[3], hi[3];
      for (int a = 0; a < 3; a++) {
        mn[a] = (gt_pos)rnd(70000) - 3000;
        mx[a] = mn[a] + (gt_pos)rnd(30000);
      }
      gt_volmap_cells_of_box(&vol, mn, mx, lo, hi);
      for (int a = 0; a < 3; a++) {
        int clo = cell_d(mn[a], d[a]), chi = cell_d(mx[a], d[a]);
        clo = clo < 0 ? 0 : clo >= d[a] ? d[a] - 1 : clo;
        chi = chi < 0 ? 0 : chi >= d[a] ? d[a] - 1 : chi;
        GT_CHECK(lo[a] == clo && hi[a] == chi, "cells of box axis %d: [%u, %u], want [%d, %d]", a,
                 lo[a], hi[a], clo, chi);
      }
    }
  }
}

/* ----------------------------------------------------------- ray routing */

static void rand_dims(uint8_t d[3]) {
  if (rnd(3) == 0) {
    memcpy(d, shapes[rnd(NSHAPES)], 3);
    return;
  }
  for (int a = 0; a < 3; a++)
    d[a] = (uint8_t)(1 + rnd(rnd(4) ? 12 : 255));
}

static void rand_ray(gt_ray *r) {
  memset(r, 0, sizeof *r);
  r->kind = GT_RAY_REFLECTED;
  r->depth = 2;
  double u[3], l;
  do {
    for (int a = 0; a < 3; a++)
      u[a] = gt_test_uniform(-1, 1);
    l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  } while (l < 0.05 || l > 1);
  for (int a = 0; a < 3; a++) {
    r->origin[a] = (gt_coord)rnd(65536);
    r->dir[a] = (gt_dirc)lround(u[a] / l * 16384.0);
  }
  if (rnd(5) == 0) /* along a face or an axis */
    r->dir[rnd(3)] = 0;
}

static long n_exits, n_faces, n_transits, n_corners, n_outs, n_lights, n_beyond;

/* Ray r has just been routed into 'cell' with route 'route' by a hop from
 * its previous cell (or is new there). Walk it through the array as the
 * nodes would, checking every decision against the double model. */
static const char *walk_ray(const gt_volmap *vol, const uint8_t d[3], gt_ray *r) {
  int oc[3];
  uint8_t cell[3];
  cell_of_d(r, 0, d, oc);
  for (int a = 0; a < 3; a++)
    cell[a] = (uint8_t)oc[a]; /* origins lie in the cube */
  double t_in = 0;
  for (unsigned steps = 0; steps <= 3u * (d[0] + d[1] + d[2]); steps++) {
    if (gt_route_ray_arrive(vol, cell, r) != GT_ROUTE_HERE || r->route != GT_ROUTE_TRACE)
      return "a TRACE ray not traced where it is";
    gt_ray_exit x;
    gt_route_ray_exit(vol, cell, r, 0, &x);
    n_exits++;
    if (!(x.t > t_in) || !in_cell_d(r, x.t - 1, d, cell) || in_cell_d(r, x.t, d, cell))
      return gt_test_fmt("exit t %ld from (%u,%u,%u) entered at %.0f: not the first t outside",
                         (long)x.t, cell[0], cell[1], cell[2], t_in);
    /* the crossed axes: where P(t) is outside the cell, one cell on */
    int c[3], axes = 0, first = -1, leaves = 0;
    cell_of_d(r, x.t, d, c);
    for (int a = 0; a < 3; a++) {
      int step = c[a] - cell[a];
      if (step == 0)
        continue;
      if (step != (r->dir[a] > 0 ? 1 : -1))
        return gt_test_fmt("P(exit) moved %d cells on axis %d", step, a);
      axes++;
      if (first < 0)
        first = gt_route_link(a, step > 0);
      if (c[a] < 0 || c[a] >= d[a])
        leaves = 1;
    }
    if (leaves) {
      n_outs++;
      if (x.hop != GT_ROUTE_OUT)
        return gt_test_fmt("leaves the array, yet hop %u", x.hop);
      return NULL;
    }
    if (x.hop != first || x.route != (axes == 1 ? GT_ROUTE_TRACE : GT_ROUTE_TRANSIT))
      return gt_test_fmt("hop %u route %u, want link %d through %d axes", x.hop, x.route, first,
                         axes);
    /* the search's bound (firmware/gt_node.c, hit_search.limit): where a
     * neighbour follows, no point at or past the exit belongs to this cell
     * by the firmware's own point and ownership, so a hit there may be
     * refused before its kernel divides */
    for (int k = 0; k < 3; k++) {
      gt_tval t = x.t + (k == 0 ? 0 : k == 1 ? (gt_tval)rnd(4) : (gt_tval)rnd(200000));
      gt_pos p[3];
      gt_point_at(r, t, p);
      if (gt_volmap_holds(vol, cell, p))
        return gt_test_fmt("P(%ld), at or past the exit %ld, still held by (%u,%u,%u)", (long)t,
                           (long)x.t, cell[0], cell[1], cell[2]);
      n_beyond++;
    }
    n_faces += axes == 1;
    n_transits += axes == 2;
    n_corners += axes == 3;
    /* hand it on, through the in-between neighbours, to P(t)'s cell */
    r->route = x.route;
    int hop = x.hop, hops = 0;
    uint8_t cur[3] = {cell[0], cell[1], cell[2]};
    while (hop != GT_ROUTE_HERE) {
      uint8_t nb[3];
      if (!gt_route_neighbour(d, cur, hop, nb))
        return gt_test_fmt("hop %d is not wired", hop);
      memcpy(cur, nb, 3);
      /* TRANSIT on every hop but the one into the cell it went to */
      if (r->route != (++hops == axes ? GT_ROUTE_TRACE : GT_ROUTE_TRANSIT))
        return gt_test_fmt("route %u on hop %d of %d", r->route, hops, axes);
      hop = gt_route_ray_arrive(vol, cur, r);
      if (hops > axes)
        return gt_test_fmt("%d hops for a crossing of %d axes", hops, axes);
    }
    if (hops != axes || cur[0] != c[0] || cur[1] != c[1] || cur[2] != c[2])
      return gt_test_fmt("transit ended in (%u,%u,%u) after %d hops, P(exit) in (%d,%d,%d)", cur[0],
                         cur[1], cur[2], hops, c[0], c[1], c[2]);
    if (gt_volmap_enter(vol, cur, r) != x.t)
      return "the next cell's entry is not the previous cell's exit";
    memcpy(cell, cur, 3);
    t_in = x.t;
  }
  return "the walk does not end";
}

static void test_ray_walks(void) {
  n_exits = n_faces = n_transits = n_corners = n_outs = n_beyond = 0;
  for (long i = 0; i < 60000; i++) {
    uint8_t d[3];
    gt_ray r;
    gt_volmap vol;
    rand_dims(d);
    rand_ray(&r);
    gt_volmap_grid(&vol, d);
    r.route = GT_ROUTE_TRACE;
    const char *why = walk_ray(&vol, d, &r);
    GT_CHECK(!why, "ray %ld o=(%u,%u,%u) d=(%d,%d,%d) on %ux%ux%u: %s", i, r.origin[0], r.origin[1],
             r.origin[2], r.dir[0], r.dir[1], r.dir[2], d[0], d[1], d[2], why);
  }
  fprintf(stderr,
          "test_route: random walks: %ld exits (%ld faces, %ld edges, %ld corners, %ld out), %ld "
          "points at or past an exit not held\n",
          n_exits, n_faces, n_transits, n_corners, n_outs, n_beyond);
  GT_CHECK(n_faces > 0 && n_outs > 0, "the walks never crossed a face or left the array");
  GT_CHECK(n_beyond >= 3 * (n_faces + n_transits + n_corners), "the bound's points went unchecked");
}

/* Rays aimed exactly at an edge or a corner of the grid: dir = +-16384 on
 * the crossed axes (one unit per unit of t), the same distance from each
 * boundary, so P(t) crosses them all at the same t. */
static void test_edge_and_corner_crossings(void) {
  n_exits = n_faces = n_transits = n_corners = n_outs = 0;
  for (long i = 0; i < 40000; i++) {
    uint8_t d[3], cell[3];
    gt_ray r;
    gt_volmap vol;
    rand_dims(d);
    gt_volmap_grid(&vol, d);
    memset(&r, 0, sizeof r);
    r.kind = GT_RAY_PRIMARY;
    r.depth = 1;
    gt_pos lo[3], hi[3];
    for (int a = 0; a < 3; a++)
      cell[a] = (uint8_t)rnd(d[a]);
    gt_volmap_box(&vol, cell, lo, hi);
    unsigned crossed = 0;
    while (__builtin_popcount(crossed) < 2)
      crossed = rnd(8);
    gt_pos delta = 1 + (gt_pos)rnd(200);
    for (int a = 0; a < 3; a++) {
      if (hi[a] - lo[a] < delta + 1)
        delta = hi[a] - lo[a] - 1;
    }
    if (delta < 1)
      continue;
    for (int a = 0; a < 3; a++) {
      int up = (int)rnd(2);
      if (crossed >> a & 1) {
        r.dir[a] = (gt_dirc)(up ? 16384 : -16384);
        r.origin[a] = (gt_coord)(up ? hi[a] - delta : lo[a] + delta - 1);
      } else {
        r.dir[a] = 0;
        r.origin[a] = (gt_coord)(lo[a] + (gt_pos)rnd((uint32_t)(hi[a] - lo[a])));
      }
    }
    r.route = GT_ROUTE_TRACE;
    const char *why = walk_ray(&vol, d, &r);
    GT_CHECK(!why, "ray %ld o=(%u,%u,%u) d=(%d,%d,%d) on %ux%ux%u: %s", i, r.origin[0], r.origin[1],
             r.origin[2], r.dir[0], r.dir[1], r.dir[2], d[0], d[1], d[2], why);
  }
  fprintf(stderr,
          "test_route: aimed walks: %ld exits (%ld faces, %ld edges, %ld corners, %ld out)\n",
          n_exits, n_faces, n_transits, n_corners, n_outs);
  GT_CHECK(n_transits > 1000 && n_corners > 1000, "too few edge (%ld) or corner (%ld) crossings",
           n_transits, n_corners);
}

/* A new eye ray starts at its pixel's home and goes to its origin's cell
 * by dimension order, then is traced there. */
static void test_primary_to_origin(void) {
  for (long i = 0; i < 20000; i++) {
    uint8_t d[3], home[3];
    gt_ray r;
    gt_volmap vol;
    rand_dims(d);
    rand_ray(&r);
    r.kind = GT_RAY_PRIMARY;
    gt_volmap_grid(&vol, d);
    gt_route_cell(d, rnd(count_of(d)), home);
    int oc[3];
    cell_of_d(&r, 0, d, oc);
    uint8_t want[3] = {(uint8_t)oc[0], (uint8_t)oc[1], (uint8_t)oc[2]};
    gt_route_primary(&vol, home, &r);
    int here = gt_route_same(home, want);
    GT_CHECK(r.route == (here ? GT_ROUTE_TRACE : GT_ROUTE_TO_ORIGIN), "eye ray %ld: route %u", i,
             r.route);
    uint8_t cur[3] = {home[0], home[1], home[2]};
    int hops = 0, hop;
    if (!here) /* the home node hands it on at once */
      while ((hop = gt_route_ray_arrive(&vol, cur, &r)) != GT_ROUTE_HERE) {
        uint8_t nb[3];
        GT_CHECK(r.route == GT_ROUTE_TO_ORIGIN, "route changed on the way to the origin");
        GT_CHECK(gt_route_neighbour(d, cur, hop, nb), "hop %d not wired", hop);
        memcpy(cur, nb, 3);
        GT_CHECK(++hops <= manhattan(home, want), "the way to the origin is too long");
      }
    GT_CHECK(gt_route_same(cur, want) && hops == manhattan(home, want) && r.route == GT_ROUTE_TRACE,
             "eye ray %ld traced in (%u,%u,%u) after %d hops; origin in (%u,%u,%u)", i, cur[0],
             cur[1], cur[2], hops, want[0], want[1], want[2]);
  }
}

/* A shadow ray ends in the cell that holds its light, before the exit;
 * other rays ignore tlight. */
static void test_shadow_reaches_light(void) {
  n_lights = 0;
  for (long i = 0; i < 20000; i++) {
    uint8_t d[3], cell[3];
    gt_ray r;
    gt_volmap vol;
    rand_dims(d);
    rand_ray(&r);
    gt_volmap_grid(&vol, d);
    int oc[3];
    cell_of_d(&r, 0, d, oc);
    for (int a = 0; a < 3; a++)
      cell[a] = (uint8_t)oc[a];
    gt_ray_exit plain, shadow;
    gt_route_ray_exit(&vol, cell, &r, 0, &plain);
    gt_tval tlight = (gt_tval)rnd(plain.t < 0x7FFF0000 ? (uint32_t)plain.t * 2u + 2u : 1000000u);
    gt_route_ray_exit(&vol, cell, &r, tlight, &shadow);
    GT_CHECK(shadow.t == plain.t && shadow.hop == plain.hop && shadow.route == plain.route,
             "tlight changed a traced ray's exit");
    r.kind = GT_RAY_SHADOW;
    gt_route_ray_exit(&vol, cell, &r, tlight, &shadow);
    int light_here = tlight < plain.t;
    n_lights += light_here;
    GT_CHECK(shadow.t == plain.t, "a shadow ray's exit t differs");
    GT_CHECK(light_here ? shadow.hop == GT_ROUTE_LIGHT
                        : shadow.hop == plain.hop && shadow.route == plain.route,
             "shadow ray: light at %ld, exit %ld, hop %u", (long)tlight, (long)plain.t, shadow.hop);
  }
  GT_CHECK(n_lights > 1000 && n_lights < 19000, "lights in the cell %ld of 20000", n_lights);
}

int main(void) {
  GT_RUN(test_id_cell_round_trip);
  GT_RUN(test_link_numbering);
  GT_RUN(test_neighbour_symmetry);
  GT_RUN(test_link_masks);
  GT_RUN(test_toward_manhattan);
  GT_RUN(test_returns_reach_home);
  GT_RUN(test_volmap_grid);
  GT_RUN(test_ray_walks);
  GT_RUN(test_edge_and_corner_crossings);
  GT_RUN(test_primary_to_origin);
  GT_RUN(test_shadow_reaches_light);
  GT_TEST_EXIT();
}
