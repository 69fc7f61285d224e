/*
 * test_contain.c - gt_fan_contains (Berlin's triangle fan) against two
 * references on the same halved (>> 1) coordinates:
 *
 *  - ref_double: the classic even-odd crossing test (W. R. Franklin's
 *    pnpoly) in double precision. Exact for points off the polygon's edges
 *    (products < 2^31 are exact in a double; the one division is off the
 *    true crossing by far more than its rounding error unless the point is
 *    on the edge). Points exactly on an edge (found with exact integer
 *    arithmetic) are skipped against it and counted.
 *  - ref_perturbed: an exact integer even-odd test of the point moved to
 *    (u + e, v - e^2), e -> 0+, which is what the fan's top-left tie rule
 *    is documented to compute (docs/fixed-point.md). It is compared
 *    on every point, edges and vertices included.
 *
 * Polygons: convex (sorted angles round a centre), star-shaped (random radii
 * at sorted angles), simple (random points untangled by 2-opt), self-
 * intersecting (random points), and tiny lattice polygons full of repeated
 * and collinear vertices; in random dominant planes (random dropped-axis
 * coordinates, both orders of the two kept axes), at random fan starting
 * vertex and orientation. Then the tie cases: points on fan diagonals of
 * convex and concave polygons, and meshes of polygons sharing edges (2x2
 * squares, jittered quad grids, a convex polygon cut along a chord), where
 * every point of the union's interior must be claimed exactly once.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "gt_contain.h"
#include "gt_test.h"

#define MAXV 64

/* A polygon in halved coordinates (0..32767) plus its 3-D lifting. */
typedef struct {
  int n;
  int32_t u[MAXV], v[MAXV];
  uint16_t xyz[MAXV][3];
  int au, av; /* axes passed to the firmware */
} poly;

static long points_total, points_on_edge;

static uint32_t rnd(uint32_t m) {
  return (uint32_t)(gt_test_rand64() % m);
}
static int32_t rnd_range(int32_t lo, int32_t hi) { /* [lo, hi] */
  return lo + (int32_t)rnd((uint32_t)(hi - lo + 1));
}

/* Lift halved (u, v) to array units: 2*c + a random low bit, random third
   coordinate, random choice of plane and axis order. */
static void lift(poly *p) {
  int drop = (int)rnd(3), i;
  int a = (drop + 1) % 3, b = (drop + 2) % 3;
  if (rnd(2)) {
    int t = a;
    a = b;
    b = t;
  }
  p->au = a;
  p->av = b;
  for (i = 0; i < p->n; i++) {
    p->xyz[i][a] = (uint16_t)(2 * p->u[i] + (int32_t)rnd(2));
    p->xyz[i][b] = (uint16_t)(2 * p->v[i] + (int32_t)rnd(2));
    p->xyz[i][drop] = (uint16_t)rnd(65536);
  }
}

/* Random cyclic rotation and maybe reversal of the vertex order (changes
   the fan's apex and every triangle's orientation, not the polygon). */
static void reorder(poly *p) {
  int32_t u[MAXV], v[MAXV];
  int n = p->n, s = (int)rnd((uint32_t)n), rev = (int)rnd(2), i;
  for (i = 0; i < n; i++) {
    int j = rev ? (s - i + n) % n : (s + i) % n;
    u[i] = p->u[j];
    v[i] = p->v[j];
  }
  memcpy(p->u, u, sizeof u);
  memcpy(p->v, v, sizeof v);
}

static int fan(const poly *p, int32_t qu, int32_t qv) {
  /* the point in array units: 2*q + a random low bit, which the halving
     must discard */
  uint16_t pu = (uint16_t)(2 * qu + (int32_t)rnd(2));
  uint16_t pv = (uint16_t)(2 * qv + (int32_t)rnd(2));
  return gt_fan_contains((const uint16_t(*)[3])p->xyz, (unsigned)p->n, p->au, p->av, pu, pv);
}

static int ref_double(const poly *p, double px, double py) {
  int i, j, c = 0;
  for (i = 0, j = p->n - 1; i < p->n; j = i++) {
    double xi = p->u[i], yi = p->v[i], xj = p->u[j], yj = p->v[j];
    if (((yi > py) != (yj > py)) && (px < (xj - xi) * (py - yi) / (yj - yi) + xi))
      c = !c;
  }
  return c;
}

/* exact: is (qu, qv) on the closed segment of any polygon edge? */
static int on_edge(const poly *p, int32_t qu, int32_t qv) {
  int i, j;
  for (i = 0, j = p->n - 1; i < p->n; j = i++) {
    int64_t cr = (int64_t)(p->u[i] - p->u[j]) * (qv - p->v[j]) -
                 (int64_t)(p->v[i] - p->v[j]) * (qu - p->u[j]);
    if (cr == 0 && qu >= (p->u[i] < p->u[j] ? p->u[i] : p->u[j]) &&
        qu <= (p->u[i] > p->u[j] ? p->u[i] : p->u[j]) &&
        qv >= (p->v[i] < p->v[j] ? p->v[i] : p->v[j]) &&
        qv <= (p->v[i] > p->v[j] ? p->v[i] : p->v[j]))
      return 1;
  }
  return 0;
}

/* exact even-odd test of the point (qu + e, qv - e^2), e -> 0+: a ray to +u
   at height qv - e^2 passes no vertex, crosses edge (j, i) iff exactly one
   end has v >= qv, and the crossing is right of the point iff it is right
   of (qu, qv) itself (if it is at (qu, qv), the point has moved right of
   it). */
static int ref_perturbed(const poly *p, int32_t qu, int32_t qv) {
  int i, j, c = 0;
  for (i = 0, j = p->n - 1; i < p->n; j = i++) {
    int64_t dy, num;
    if ((p->v[i] >= qv) == (p->v[j] >= qv))
      continue;
    dy = p->v[j] - p->v[i];
    num = (int64_t)(p->u[i] - qu) * dy + (int64_t)(p->u[j] - p->u[i]) * (qv - p->v[i]);
    if ((num > 0 && dy > 0) || (num < 0 && dy < 0))
      c = !c;
  }
  return c;
}

/* ---- polygon generators (halved coordinates) ---- */

static void gen_radial(poly *p, int n, int star) {
  double ang[MAXV];
  int32_t r = rnd_range(20, 16000);
  int32_t cu = rnd_range(r, 32767 - r), cv = rnd_range(r, 32767 - r);
  int i, j;
  for (i = 0; i < n; i++)
    ang[i] = gt_test_uniform(0, 6.283185307179586);
  for (i = 1; i < n; i++) /* insertion sort */
    for (j = i; j > 0 && ang[j - 1] > ang[j]; j--) {
      double t = ang[j];
      ang[j] = ang[j - 1];
      ang[j - 1] = t;
    }
  p->n = n;
  for (i = 0; i < n; i++) {
    double rr = star ? gt_test_uniform(0.05, 1.0) * r : r;
    p->u[i] = (int32_t)lround(cu + rr * cos(ang[i]));
    p->v[i] = (int32_t)lround(cv + rr * sin(ang[i]));
  }
}

static int64_t orient(int32_t au, int32_t av, int32_t bu, int32_t bv, int32_t cu, int32_t cv) {
  return (int64_t)(bu - au) * (cv - av) - (int64_t)(bv - av) * (cu - au);
}

/* n random points in a random box, no three collinear */
static void gen_points(poly *p, int n) {
  int32_t w = rnd_range(n + 8, 32767), h = rnd_range(n + 8, 32767);
  int32_t ou = rnd_range(0, 32767 - w), ov = rnd_range(0, 32767 - h);
  int i, a, b;
  p->n = n;
  for (i = 0; i < n; i++) {
    int bad;
    do {
      p->u[i] = ou + rnd_range(0, w);
      p->v[i] = ov + rnd_range(0, h);
      bad = 0;
      for (a = 0; a < i && !bad; a++)
        for (b = a + 1; b <= i && !bad; b++)
          if (b == i ? (p->u[a] == p->u[i] && p->v[a] == p->v[i])
                     : orient(p->u[a], p->v[a], p->u[b], p->v[b], p->u[i], p->v[i]) == 0)
            bad = 1;
    } while (bad);
  }
}

static int proper_cross(const poly *p, int a, int b, int c, int d) {
  int64_t o1 = orient(p->u[a], p->v[a], p->u[b], p->v[b], p->u[c], p->v[c]);
  int64_t o2 = orient(p->u[a], p->v[a], p->u[b], p->v[b], p->u[d], p->v[d]);
  int64_t o3 = orient(p->u[c], p->v[c], p->u[d], p->v[d], p->u[a], p->v[a]);
  int64_t o4 = orient(p->u[c], p->v[c], p->u[d], p->v[d], p->u[b], p->v[b]);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

/* random points made simple by 2-opt: reversing the run between two
   crossing edges strictly shortens the polygon, so this ends */
static void gen_simple(poly *p, int n) {
  int changed, i, j;
  gen_points(p, n);
  do {
    changed = 0;
    for (i = 0; i < n; i++)
      for (j = i + 2; j < n; j++) {
        if (i == 0 && j == n - 1)
          continue;
        if (proper_cross(p, i, i + 1, j, (j + 1) % n)) {
          int a = i + 1, b = j;
          while (a < b) {
            int32_t t = p->u[a];
            p->u[a] = p->u[b];
            p->u[b] = t;
            t = p->v[a];
            p->v[a] = p->v[b];
            p->v[b] = t;
            a++, b--;
          }
          changed = 1;
        }
      }
  } while (changed);
}

/* vertices on the lattice k*Z^2 in a small box: repeats, collinear runs,
   zero-area fan triangles */
static void gen_tiny(poly *p, int n, int32_t k, int32_t cells) {
  int32_t ou = rnd_range(0, 32767 - k * cells), ov = rnd_range(0, 32767 - k * cells);
  int i;
  p->n = n;
  for (i = 0; i < n; i++) {
    p->u[i] = ou + k * rnd_range(0, cells);
    p->v[i] = ov + k * rnd_range(0, cells);
  }
}

/* strictly convex hull (monotone chain) of points on the lattice k*Z^2 */
static void gen_hull(poly *p, int npts, int32_t k, int32_t cells) {
  int32_t pu[MAXV], pv[MAXV], hu[2 * MAXV], hv[2 * MAXV];
  int32_t ou = rnd_range(0, 32767 - k * cells), ov = rnd_range(0, 32767 - k * cells);
  int i, j, h = 0, lo;
  do {
    for (i = 0; i < npts; i++) {
      pu[i] = ou + k * rnd_range(0, cells);
      pv[i] = ov + k * rnd_range(0, cells);
    }
    for (i = 1; i < npts; i++) /* sort by (u, v) */
      for (j = i; j > 0 && (pu[j - 1] > pu[j] || (pu[j - 1] == pu[j] && pv[j - 1] > pv[j])); j--) {
        int32_t t = pu[j];
        pu[j] = pu[j - 1];
        pu[j - 1] = t;
        t = pv[j];
        pv[j] = pv[j - 1];
        pv[j - 1] = t;
      }
    h = 0;
    for (i = 0; i < npts; i++) {
      while (h >= 2 && orient(hu[h - 2], hv[h - 2], hu[h - 1], hv[h - 1], pu[i], pv[i]) <= 0)
        h--;
      hu[h] = pu[i], hv[h] = pv[i], h++;
    }
    lo = h + 1;
    for (i = npts - 2; i >= 0; i--) {
      while (h >= lo && orient(hu[h - 2], hv[h - 2], hu[h - 1], hv[h - 1], pu[i], pv[i]) <= 0)
        h--;
      hu[h] = pu[i], hv[h] = pv[i], h++;
    }
    h--; /* the last point repeats the first */
  } while (h < 3);
  p->n = h;
  for (i = 0; i < h; i++)
    p->u[i] = hu[i], p->v[i] = hv[i];
}

/* ---- comparison drivers ---- */

typedef struct {
  long pts, on_edge, bad_double, bad_perturbed, inside;
} tally;

/* compare at halved point q: both references; returns 0 if fine */
static int compare_at(const poly *p, int32_t qu, int32_t qv, tally *t) {
  int got = fan(p, qu, qv), e = on_edge(p, qu, qv);
  t->pts++;
  t->inside += got;
  if (got != ref_perturbed(p, qu, qv)) {
    t->bad_perturbed++;
    return 1;
  }
  if (e) {
    t->on_edge++;
    return 0;
  }
  if (got != ref_double(p, qu, qv)) {
    t->bad_double++;
    return 1;
  }
  return 0;
}

/* random points over the polygon's bounding box grown by 10% */
static int random_points(const poly *p, int count, tally *t) {
  int32_t lu = 32767, hu = 0, lv = 32767, hv = 0, mu, mv;
  int i, bad = 0;
  for (i = 0; i < p->n; i++) {
    lu = p->u[i] < lu ? p->u[i] : lu;
    hu = p->u[i] > hu ? p->u[i] : hu;
    lv = p->v[i] < lv ? p->v[i] : lv;
    hv = p->v[i] > hv ? p->v[i] : hv;
  }
  mu = (hu - lu) / 10 + 1;
  mv = (hv - lv) / 10 + 1;
  lu = lu - mu < 0 ? 0 : lu - mu;
  lv = lv - mv < 0 ? 0 : lv - mv;
  hu = hu + mu > 32767 ? 32767 : hu + mu;
  hv = hv + mv > 32767 ? 32767 : hv + mv;
  for (i = 0; i < count; i++)
    bad += compare_at(p, rnd_range(lu, hu), rnd_range(lv, hv), t);
  return bad;
}

enum { K_CONVEX, K_STAR, K_SIMPLE, K_COMPLEX, K_KINDS };
static const char *const kind_name[K_KINDS] = {"convex", "star", "simple", "self-intersecting"};

static void make(poly *p, int kind, int n) {
  switch (kind) {
  case K_CONVEX:
    gen_radial(p, n, 0);
    break;
  case K_STAR:
    gen_radial(p, n, 1);
    break;
  case K_SIMPLE:
    gen_simple(p, n);
    break;
  default:
    gen_points(p, n);
    break;
  }
  reorder(p);
  lift(p);
}

static void test_contain_random_polygons(void) {
  /* 4 kinds x 1600 polygons x 200 points = 1.28e6 points */
  int kind, k;
  tally all = {0, 0, 0, 0, 0};
  for (kind = 0; kind < K_KINDS; kind++) {
    tally t = {0, 0, 0, 0, 0};
    for (k = 0; k < 1600; k++) {
      poly p;
      make(&p, kind, 3 + k % 38); /* 3..40 vertices */
      GT_CHECK(random_points(&p, 200, &t) == 0,
               "%s polygon %d (n=%d): %ld disagree with double, %ld with "
               "perturbed reference",
               kind_name[kind], k, p.n, t.bad_double, t.bad_perturbed);
    }
    fprintf(stderr, "  %-17s %ld points, %.1f%% inside, %ld on an edge\n", kind_name[kind], t.pts,
            100.0 * (double)t.inside / (double)t.pts, t.on_edge);
    all.pts += t.pts;
    all.on_edge += t.on_edge;
  }
  points_total += all.pts;
  points_on_edge += all.on_edge;
  fprintf(stderr, "  random points: %ld, on an edge (skipped vs double): %ld = %.5f%%\n", all.pts,
          all.on_edge, 100.0 * (double)all.on_edge / (double)all.pts);
  GT_CHECK(all.pts >= 1000000, "only %ld points", all.pts);
  GT_CHECK(all.on_edge * 1000 < all.pts, "%ld of %ld points on an edge", all.on_edge, all.pts);
}

static void test_contain_tiny_lattice_polygons(void) {
  /* every lattice point around small polygons with vertices on a coarse
     lattice: vertices, edges, repeated vertices, collinear runs and zero-area
     fan triangles, all compared with the exact perturbed reference */
  int k, kind;
  tally t = {0, 0, 0, 0, 0};
  for (k = 0; k < 3000; k++) {
    poly p;
    int32_t step = 1 + (int32_t)rnd(3), cells = 2 + (int32_t)rnd(5), lu, lv, qu, qv, i;
    kind = k % 3;
    if (kind == 0)
      gen_tiny(&p, 3 + (int)rnd(10), step, cells);
    else if (kind == 1)
      gen_hull(&p, 3 + (int)rnd(12), step, cells);
    else { /* a convex polygon with a vertex repeated and midpoints added */
      gen_hull(&p, 3 + (int)rnd(12), 2 * step, cells);
      for (i = p.n - 1; i >= 0 && p.n < MAXV - 2; i--)
        if (rnd(2)) { /* insert a repeat or an edge midpoint after i */
          int j = (i + 1) % p.n, m, repeat = (int)rnd(2);
          /* the vertices are on an even lattice: the midpoint is exact */
          int32_t nu = repeat ? p.u[i] : (p.u[i] + p.u[j]) / 2;
          int32_t nv = repeat ? p.v[i] : (p.v[i] + p.v[j]) / 2;
          for (m = p.n; m > i + 1; m--)
            p.u[m] = p.u[m - 1], p.v[m] = p.v[m - 1];
          p.u[i + 1] = nu, p.v[i + 1] = nv;
          p.n++;
        }
    }
    reorder(&p);
    lift(&p);
    lu = p.u[0], lv = p.v[0];
    for (i = 1; i < p.n; i++) {
      lu = p.u[i] < lu ? p.u[i] : lu;
      lv = p.v[i] < lv ? p.v[i] : lv;
    }
    for (qu = lu - 1; qu <= lu + step * cells + 1; qu++)
      for (qv = lv - 1; qv <= lv + step * cells + 1; qv++)
        if (qu >= 0 && qv >= 0 && qu <= 32767 && qv <= 32767)
          GT_CHECK(compare_at(&p, qu, qv, &t) == 0,
                   "tiny polygon %d (n=%d) at (%ld, %ld): fan %d, perturbed %d, "
                   "double %d, on edge %d",
                   k, p.n, (long)qu, (long)qv, fan(&p, qu, qv), ref_perturbed(&p, qu, qv),
                   ref_double(&p, qu, qv), on_edge(&p, qu, qv));
  }
  points_total += t.pts;
  fprintf(stderr, "  tiny lattice polygons: %ld points, %ld on an edge\n", t.pts, t.on_edge);
}

static int gcd32(int32_t a, int32_t b) {
  a = a < 0 ? -a : a;
  b = b < 0 ? -b : b;
  while (b) {
    int32_t t = a % b;
    a = b;
    b = t;
  }
  return (int)a;
}

/* every lattice point strictly inside every diagonal (i, j) */
static int diagonal_points(const poly *p, int convex, tally *t, int *fails) {
  int i, j, s, bad = 0;
  for (i = 0; i < p->n; i++)
    for (j = i + 2; j < p->n; j++) {
      int32_t du = p->u[j] - p->u[i], dv = p->v[j] - p->v[i];
      int g;
      if (i == 0 && j == p->n - 1)
        continue; /* an edge */
      g = gcd32(du, dv);
      for (s = 1; s < g; s++) {
        int32_t qu = p->u[i] + du / g * s, qv = p->v[i] + dv / g * s;
        if (convex) {
          t->pts++;
          if (fan(p, qu, qv) != 1)
            bad++;
        } else {
          bad += compare_at(p, qu, qv, t);
        }
      }
    }
  *fails += bad;
  return bad;
}

static void test_contain_convex_diagonals(void) {
  /* a point on any diagonal of a strictly convex polygon, in particular on
     the fan diagonals P0-Pi, is inside */
  int k, fails = 0;
  tally t = {0, 0, 0, 0, 0};
  for (k = 0; k < 4000; k++) {
    poly p;
    gen_hull(&p, 4 + (int)rnd(30), 1 + (int32_t)rnd(8) * 2, 2 + (int32_t)rnd(200));
    if (p.n < 4)
      continue;
    reorder(&p);
    lift(&p);
    GT_CHECK(diagonal_points(&p, 1, &t, &fails) == 0,
             "convex polygon %d (n=%d): a diagonal point is outside", k, p.n);
  }
  points_total += t.pts;
  fprintf(stderr, "  convex diagonals: %ld points on diagonals\n", t.pts);
  GT_CHECK(t.pts > 100000, "only %ld diagonal points", t.pts);
}

static void test_contain_concave_diagonals(void) {
  /* points on the fan diagonals of concave and self-intersecting polygons,
     where a diagonal may run outside the polygon or cross its edges: the
     triangles on both sides decide them as their neighbourhood is */
  int k, fails = 0;
  tally t = {0, 0, 0, 0, 0};
  for (k = 0; k < 1200; k++) {
    poly p;
    int i, kind = k % 3;
    int32_t step = 2 + 2 * (int32_t)rnd(6);
    make(&p, kind == 0 ? K_STAR : kind == 1 ? K_SIMPLE : K_COMPLEX, 4 + (int)rnd(20));
    for (i = 0; i < p.n; i++) { /* snap to a coarse lattice */
      p.u[i] = p.u[i] / step * step;
      p.v[i] = p.v[i] / step * step;
    }
    lift(&p);
    GT_CHECK(diagonal_points(&p, 0, &t, &fails) == 0,
             "polygon %d (n=%d): %ld disagree with double, %ld with perturbed", k, p.n,
             t.bad_double, t.bad_perturbed);
  }
  points_total += t.pts;
  fprintf(stderr, "  concave diagonals: %ld points on diagonals, %ld on an edge\n", t.pts,
          t.on_edge);
  GT_CHECK(t.pts > 100000, "only %ld diagonal points", t.pts);
}

/* ---- meshes: cells sharing edges claim each point exactly once ---- */

/* count of cells claiming q, and the exact answer for the union outline */
static int mesh_check(poly *cells, int ncells, const poly *outline, int32_t lu, int32_t lv,
                      int32_t hu, int32_t hv, long *npts, long *ninterior) {
  int32_t qu, qv;
  int c;
  for (qu = lu - 1; qu <= hu + 1; qu++)
    for (qv = lv - 1; qv <= hv + 1; qv++) {
      int count = 0, want;
      if (qu < 0 || qv < 0 || qu > 32767 || qv > 32767)
        continue;
      for (c = 0; c < ncells; c++)
        count += fan(&cells[c], qu, qv);
      want = ref_perturbed(outline, qu, qv);
      (*npts)++;
      if (ref_double(outline, qu, qv) && !on_edge(outline, qu, qv)) {
        (*ninterior)++;
        if (count != 1)
          return 1; /* interior point claimed 0 or 2+ times */
      }
      if (count != want)
        return 2;
    }
  return 0;
}

static void set_quad(poly *p, int32_t u0, int32_t v0, int32_t u1, int32_t v1, int32_t u2,
                     int32_t v2, int32_t u3, int32_t v3) {
  p->n = 4;
  p->u[0] = u0, p->v[0] = v0, p->u[1] = u1, p->v[1] = v1;
  p->u[2] = u2, p->v[2] = v2, p->u[3] = u3, p->v[3] = v3;
  reorder(p);
  lift(p);
}

static void test_contain_square_mesh(void) {
  /* 2x2 squares (and rectangles) sharing edges; every integer point of the
     union's interior is counted by exactly one square, boundary points by
     the top-left rule, outside points by none. One mesh spans the whole
     coordinate range (largest edge functions). */
  int k, r;
  long npts = 0, ninterior = 0;
  for (k = 0; k < 1500; k++) {
    poly cells[4], outline;
    int32_t s = 1 + (int32_t)rnd(12), a = s, b = s, u0, v0, lu, lv, hu, hv;
    int32_t us[3], vs[3];
    int i, j, c = 0;
    if (k % 3 == 1)
      a = 1 + (int32_t)rnd(12), b = 1 + (int32_t)rnd(12); /* rectangles */
    u0 = rnd_range(0, 32767 - 2 * 12);
    v0 = rnd_range(0, 32767 - 2 * 12);
    if (k % 3 == 2)
      u0 = k & 4 ? 0 : 32767 - 2 * a, v0 = k & 8 ? 0 : 32767 - 2 * b;
    us[0] = u0, us[1] = u0 + a, us[2] = u0 + 2 * a;
    vs[0] = v0, vs[1] = v0 + b, vs[2] = v0 + 2 * b;
    if (k % 3 == 1) /* unequal columns and rows */
      us[2] = us[1] + 1 + (int32_t)rnd(12), vs[2] = vs[1] + 1 + (int32_t)rnd(12);
    for (i = 0; i < 2; i++)
      for (j = 0; j < 2; j++)
        set_quad(&cells[c++], us[i], vs[j], us[i + 1], vs[j], us[i + 1], vs[j + 1], us[i],
                 vs[j + 1]);
    outline.n = 4;
    outline.u[0] = us[0], outline.v[0] = vs[0], outline.u[1] = us[2], outline.v[1] = vs[0];
    outline.u[2] = us[2], outline.v[2] = vs[2], outline.u[3] = us[0], outline.v[3] = vs[2];
    lu = us[0], lv = vs[0], hu = us[2], hv = vs[2];
    r = mesh_check(cells, 4, &outline, lu, lv, hu, hv, &npts, &ninterior);
    GT_CHECK(r == 0, "mesh %d (%ld..%ld x %ld..%ld): %s", k, (long)lu, (long)hu, (long)lv, (long)hv,
             r == 1 ? "an interior point is claimed 0 or 2+ times"
                    : "a point's count differs from the top-left rule");
  }
  {
    /* the full range: 2x2 squares of side 16383 from 0 to 32766, sampled */
    poly cells[4], outline;
    int i, j, c = 0, n;
    int32_t e[3] = {0, 16383, 32766};
    for (i = 0; i < 2; i++)
      for (j = 0; j < 2; j++)
        set_quad(&cells[c++], e[i], e[j], e[i + 1], e[j], e[i + 1], e[j + 1], e[i], e[j + 1]);
    outline.n = 4;
    outline.u[0] = 0, outline.v[0] = 0, outline.u[1] = 32766, outline.v[1] = 0;
    outline.u[2] = 32766, outline.v[2] = 32766, outline.u[3] = 0, outline.v[3] = 32766;
    for (n = 0; n < 100000; n++) {
      /* a third of the points on the shared lines or the outline */
      int32_t qu = rnd_range(0, 32767), qv = rnd_range(0, 32767), count = 0;
      if (n % 3 == 1)
        qu = e[rnd(3)] + rnd_range(-1, 1);
      if (n % 3 == 2)
        qv = e[rnd(3)] + rnd_range(-1, 1);
      qu = qu < 0 ? 0 : qu > 32767 ? 32767 : qu;
      qv = qv < 0 ? 0 : qv > 32767 ? 32767 : qv;
      for (c = 0; c < 4; c++)
        count += fan(&cells[c], qu, qv);
      npts++;
      GT_CHECK(count == ref_perturbed(&outline, qu, qv),
               "full-range mesh at (%ld, %ld): claimed %ld times", (long)qu, (long)qv, (long)count);
    }
  }
  points_total += npts;
  fprintf(stderr, "  square meshes: %ld points, %ld strictly interior\n", npts, ninterior);
}

static void test_contain_quad_grid_mesh(void) {
  /* 3x3 grids of jittered quads (shared slanted edges), and a convex
     polygon cut along a chord into two polygons */
  int k, r;
  long npts = 0, ninterior = 0;
  for (k = 0; k < 400; k++) {
    enum { G = 3 };
    int32_t gu[G + 1][G + 1], gv[G + 1][G + 1], S = 8 + (int32_t)rnd(8), jit = S / 4;
    int32_t ou = rnd_range(S, 32767 - (G + 1) * S), ov = rnd_range(S, 32767 - (G + 1) * S);
    poly cells[G * G], outline;
    int i, j, c = 0;
    for (i = 0; i <= G; i++)
      for (j = 0; j <= G; j++) {
        gu[i][j] = ou + i * S + rnd_range(-jit, jit);
        gv[i][j] = ov + j * S + rnd_range(-jit, jit);
      }
    for (i = 0; i < G; i++)
      for (j = 0; j < G; j++)
        set_quad(&cells[c++], gu[i][j], gv[i][j], gu[i + 1][j], gv[i + 1][j], gu[i + 1][j + 1],
                 gv[i + 1][j + 1], gu[i][j + 1], gv[i][j + 1]);
    outline.n = 0;
    for (i = 0; i < G; i++) /* bottom, right, top, left */
      outline.u[outline.n] = gu[i][0], outline.v[outline.n++] = gv[i][0];
    for (j = 0; j < G; j++)
      outline.u[outline.n] = gu[G][j], outline.v[outline.n++] = gv[G][j];
    for (i = G; i > 0; i--)
      outline.u[outline.n] = gu[i][G], outline.v[outline.n++] = gv[i][G];
    for (j = G; j > 0; j--)
      outline.u[outline.n] = gu[0][j], outline.v[outline.n++] = gv[0][j];
    r = mesh_check(cells, G * G, &outline, ou - S, ov - S, ou + (G + 1) * S, ov + (G + 1) * S,
                   &npts, &ninterior);
    GT_CHECK(r == 0, "quad grid %d: %s", k,
             r == 1 ? "an interior point is claimed 0 or 2+ times"
                    : "a point's count differs from the top-left rule");
  }
  for (k = 0; k < 1500; k++) {
    poly whole, parts[2];
    int a, b, i, m;
    int32_t lu = 32767, lv = 32767, hu = 0, hv = 0;
    gen_hull(&whole, 5 + (int)rnd(20), 1 + (int32_t)rnd(4), 4 + (int32_t)rnd(30));
    if (whole.n < 4)
      continue;
    a = (int)rnd((uint32_t)whole.n);
    b = (a + 2 + (int)rnd((uint32_t)whole.n - 3)) % whole.n;
    for (m = 0; m < 2; m++) { /* a..b and b..a, both including the chord */
      int from = m ? b : a, to = m ? a : b;
      parts[m].n = 0;
      for (i = from;; i = (i + 1) % whole.n) {
        parts[m].u[parts[m].n] = whole.u[i];
        parts[m].v[parts[m].n++] = whole.v[i];
        if (i == to)
          break;
      }
      reorder(&parts[m]);
      lift(&parts[m]);
    }
    for (i = 0; i < whole.n; i++) {
      lu = whole.u[i] < lu ? whole.u[i] : lu;
      lv = whole.v[i] < lv ? whole.v[i] : lv;
      hu = whole.u[i] > hu ? whole.u[i] : hu;
      hv = whole.v[i] > hv ? whole.v[i] : hv;
    }
    r = mesh_check(parts, 2, &whole, lu, lv, hu, hv, &npts, &ninterior);
    GT_CHECK(r == 0, "chord split %d (n=%d, chord %d-%d): %s", k, whole.n, a, b,
             r == 1 ? "an interior point is claimed 0 or 2+ times"
                    : "a point's count differs from the top-left rule");
  }
  points_total += npts;
  fprintf(stderr, "  quad grids and chord splits: %ld points, %ld strictly interior\n", npts,
          ninterior);
}

static void test_contain_extremes_and_args(void) {
  /* the corners of the coordinate range (largest edge functions), and the
     argument checks */
  static const uint16_t big[4][3] = {
      {0, 0, 9}, {65535u, 0, 9}, {65535u, 65535u, 9}, {0, 65535u, 9}};
  static const uint16_t tri[3][3] = {{0, 0, 0}, {65535u, 0, 0}, {0, 65535u, 0}};
  static const uint16_t sliver[3][3] = {{0, 0, 0}, {65535u, 65534u, 0}, {65535u, 65535u, 0}};
  int i;
  /* top-left rule: P is taken as (u + e, v - e^2) */
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 0, 0) == 0, "bottom-left corner is out");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 1, 1) == 0, "(1, 1) halves to that corner");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 0, 65535u) == 1, "top-left corner is in");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 65535u, 65535u) == 0, "top-right corner is out");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 65535u, 0) == 0, "bottom-right corner is out");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 0, 100) == 1, "left edge is in");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 100, 65535u) == 1, "top edge is in");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 65535u, 100) == 0, "right edge is out");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 100, 0) == 0, "bottom edge is out");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 100, 2) == 1, "just above the bottom edge");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 65533u, 100) == 1, "just left of the right edge");
  GT_CHECK(gt_fan_contains(big, 4, 0, 1, 32768u, 32768u) == 1, "centre, on the diagonal");
  GT_CHECK(gt_fan_contains(big, 4, 1, 0, 32768u, 32768u) == 1, "centre, swapped axes");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 32766u, 32768u) == 0,
           "(16383, 16384) on the hypotenuse, which faces right/up: out");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 32766u, 32766u) == 1, "just inside the hypotenuse");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 32768u, 32768u) == 0, "just outside the hypotenuse");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 0, 0) == 0, "right-angle corner (bottom-left): out");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 0, 65535u) == 0,
           "top vertex: out (moved right by e, it crosses the hypotenuse)");
  GT_CHECK(gt_fan_contains(tri, 3, 0, 1, 0, 65533u) == 1, "left edge below the top vertex: in");
  GT_CHECK(gt_fan_contains(sliver, 3, 0, 1, 65535u, 65534u) == 0,
           "a sliver whose two far vertices halve to the same point: zero area");
  for (i = 0; i < 100000; i++) { /* random points against the big shapes */
    poly p;
    int32_t qu = rnd_range(0, 32767), qv = rnd_range(0, 32767);
    int j, tr = (int)rnd(3);
    const uint16_t(*src)[3] = tr == 0 ? big : tr == 1 ? tri : sliver;
    p.n = tr == 0 ? 4 : 3;
    for (j = 0; j < p.n; j++)
      p.u[j] = src[j][0] >> 1, p.v[j] = src[j][1] >> 1;
    GT_CHECK(gt_fan_contains(src, (unsigned)p.n, 0, 1, (uint16_t)(2 * qu), (uint16_t)(2 * qv)) ==
                 ref_perturbed(&p, qu, qv),
             "shape %d at (%ld, %ld)", tr, (long)qu, (long)qv);
  }
  GT_CHECK(gt_fan_contains(big, 2, 0, 1, 100, 100) == 0, "n = 2");
  GT_CHECK(gt_fan_contains(big, 0, 0, 1, 100, 100) == 0, "n = 0");
  GT_CHECK(gt_fan_contains(NULL, 4, 0, 1, 100, 100) == 0, "NULL");
  GT_CHECK(gt_fan_contains(big, 4, 1, 1, 100, 100) == 0, "equal axes");
  GT_CHECK(gt_fan_contains(big, 4, 0, 3, 100, 100) == 0, "axis 3");
  GT_CHECK(gt_fan_contains(big, 4, -1, 1, 100, 100) == 0, "axis -1");
  GT_CHECK(gt_fan_contains(big, 4, 0, 2, 100, 18) == 0,
           "x-z projection of a polygon in a z plane: zero area, nothing inside");
}

#if GT_HOST_FAST
/* The host's triangle form (gt_tri_contains, in the polygon kernel) against
 * gt_fan_contains: tiny lattice triangles (degenerate, collinear, points
 * on edges and vertices: every tie) and triangles anywhere in the cube,
 * both axis orders. */
static void test_contain_triangle_form(void) {
  long cases = 0, in = 0, differ = 0;
  for (long i = 0; i < 4000000; i++) {
    int lattice = i % 2 == 0;
    uint32_t span = lattice ? 8 : 65536,
             scale = lattice ? 1 + (uint32_t)(gt_test_rand64() % 4000) : 1;
    uint16_t v[3][3];
    for (int k = 0; k < 3; k++)
      for (int a = 0; a < 3; a++) {
        uint32_t x = (uint32_t)(gt_test_rand64() % span) * scale;
        v[k][a] = (uint16_t)(x > 65535 ? 65535 : x);
      }
    int au = (int)(gt_test_rand64() % 3), av = (au + 1 + (int)(gt_test_rand64() % 2)) % 3;
    uint32_t pu = (uint32_t)(gt_test_rand64() % span) * scale,
             pv = (uint32_t)(gt_test_rand64() % span) * scale;
    uint16_t qu = (uint16_t)(pu > 65535 ? 65535 : pu), qv = (uint16_t)(pv > 65535 ? 65535 : pv);
    int want = gt_fan_contains((const uint16_t(*)[3])v, 3, au, av, qu, qv);
    int got = gt_tri_contains((const uint16_t(*)[3])v, au, av, qu, qv);
    cases++;
    in += want;
    if (got != want && !differ++)
      GT_CHECK(0, "triangle (%u %u %u) (%u %u %u) (%u %u %u), axes %d %d, point %u %u: %d, fan %d",
               v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2], v[2][0], v[2][1], v[2][2], au,
               av, qu, qv, got, want);
  }
  fprintf(stderr, "test_contain: triangle form: %ld cases, %ld in, %ld differ\n", cases, in,
          differ);
  GT_CHECK(differ == 0, "%ld cases differ from the fan", differ);
  GT_CHECK(in > cases / 20 && in < cases - cases / 20, "one answer only (%ld of %ld in)", in,
           cases);
}
#endif

int main(void) {
  clock_t t0 = clock();
  GT_RUN(test_contain_random_polygons);
  GT_RUN(test_contain_tiny_lattice_polygons);
  GT_RUN(test_contain_convex_diagonals);
  GT_RUN(test_contain_concave_diagonals);
  GT_RUN(test_contain_square_mesh);
  GT_RUN(test_contain_quad_grid_mesh);
  GT_RUN(test_contain_extremes_and_args);
#if GT_HOST_FAST
  GT_RUN(test_contain_triangle_form);
#endif
  fprintf(stderr, "test_contain: %ld points, %.2f s\n", points_total,
          (double)(clock() - t0) / CLOCKS_PER_SEC);
  GT_TEST_EXIT();
}
