/*
 * test_geom.c - the fixed-point geometry and shading kernels (gt_geom.c,
 * gt_shade.c, firmware build) against exact integer or double/long double
 * computations on the same quantised inputs. docs/fixed-point.md states
 * every bound asserted here, derives it, and lists the measured maxima that
 * this binary prints to stderr ("test_geom: ..." lines).
 *
 * Exact contracts (no error allowed):
 *  - gt_point_at is origin + floor(t*d/2^14), monotone in t, and moves at
 *    most one unit per axis per unit of t;
 *  - gt_cell_lo / gt_cell_of agree; along the walk of a ray through the
 *    cells, gt_cell_exit returns the first t at which the computed point
 *    is past the cell, with exactly the stepped axes stepped, and
 *    gt_cell_enter of the next cell (or of any side cell of an edge or
 *    corner crossing) returns that same t;
 *  - gt_hit_polygon's t is trunc((offset - n.o) * 2^14 / (n.d));
 *  - gt_distance_to is floor(sqrt(|q - o|^2));
 *  - gt_eye_ray from outside the cube enters iff some integer t >= 0 puts
 *    eye + floor(t*d/2^14) in [0, 65535]^3, at the point of the smallest.
 * Error bounds (derived in docs/fixed-point.md, checked per case):
 *  - gt_hit_sphere: t is within [-1.05, +0.05] units of the exact root (the
 *    discriminant is exact; only the square root and the division round;
 *    r^2 is given 1.2e-4 units^2 of slack for long double rounding);
 *    hit/miss agree outside that band; the hit point lies within 2.8 units
 *    of the surface;
 *  - gt_hit_polygon: hit/miss agree more than 3*sqrt(2) units from an edge;
 *    the computed hit point lies within 5.3e-5 |x - c| + 3.6 units of the
 *    true (unquantised) plane;
 *  - gt_hit_cone: t is within [-1.05, +0.05] of the exact root of the cones
 *    with radii changed by up to 2^-8 units (the kernel's roundings),
 *    taken by the kernel's rules; hit/miss agree outside the tangency, rim,
 *    other-nappe and tmin bands; every hit point lies within 3 + 2^-8
 *    units of the frustum;
 *  - normalisation (gt_direction_to, gt_eye_ray): every component within
 *    1.4333 LSB of 16384 * the exact unit vector;
 *  - gt_eye_ray: entry point within 2 units per axis of the real entry of
 *    the stored direction, within 2 + 1.05 t 7.93e-5 (1 + 1/cos) of the
 *    exact direction's; hit/miss agree outside a band of that size;
 *  - gt_shade_hit: weights and directions within the per-case bounds below.
 *
 * Inputs are random with the harness's fixed seed, so every failure
 * replays; each FAIL line carries the first violation's inputs.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gt_contain.h"
#include "gt_geom.h"
#include "gt_octree.h"
#include "gt_pack.h"
#include "gt_shade.h"
#include "gt_test.h"

typedef __int128 i128;

#define LSB (1.0 / 16384.0)
#define T_INF 0x7FFFFFFF
/* |n_q/2^14 - n| for a rounded unit vector: sqrt(3) * 0.5 LSB, plus the
 * normaliser's 1e-4 LSB */
#define DIR_ERR (0.8661 * LSB)

/* ---------------------------------------------------------------- helpers */

static uint32_t rnd(uint32_t m) {
  return (uint32_t)(gt_test_rand64() % m);
}
static int32_t rnd_range(int32_t lo, int32_t hi) { /* [lo, hi] */
  return (int32_t)(lo + (int64_t)(gt_test_rand64() % (uint64_t)((int64_t)hi - lo + 1)));
}

static double dot3d(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double len3d(const double a[3]) {
  return sqrt(dot3d(a, a));
}
static void unit3d(double a[3]) {
  double l = len3d(a);
  a[0] /= l;
  a[1] /= l;
  a[2] /= l;
}
static void cross3d(const double a[3], const double b[3], double o[3]) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}

static void rand_unit(double u[3]) {
  double l2;
  do {
    for (int a = 0; a < 3; a++)
      u[a] = gt_test_uniform(-1, 1);
    l2 = dot3d(u, u);
  } while (l2 > 1 || l2 < 1e-4);
  unit3d(u);
}

/* Q1.14 rounding of a double unit vector, as the host does it */
static void dir_round(const double u[3], gt_dirc d[3]) {
  for (int a = 0; a < 3; a++)
    d[a] = (gt_dirc)lround(u[a] * 16384.0);
}

/* stored direction as a double unit vector */
static void dir_unit(const gt_dirc d[3], double D[3]) {
  for (int a = 0; a < 3; a++)
    D[a] = d[a];
  unit3d(D);
}

static double dir_len(const gt_dirc d[3]) { /* |d| / 2^14 */
  return sqrt((double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2]) * LSB;
}

/* A random Q1.14 unit direction of one of several kinds: rounded random
 * unit vector, gt_direction_to between random points, one zero component,
 * axis-aligned, nearly axis-aligned (tiny components). */
static void rand_dir(gt_dirc d[3]) {
  double u[3];
  unsigned k = rnd(10);
  if (k < 4) {
    rand_unit(u);
    dir_round(u, d);
  } else if (k < 7) {
    gt_coord o[3];
    gt_wpos q[3];
    do {
      for (int a = 0; a < 3; a++) {
        o[a] = (gt_coord)rnd(65536);
        q[a] = rnd(4) ? (gt_wpos)rnd(65536) : rnd_range(-(1 << 24), 1 << 24);
      }
    } while (!gt_direction_to(o, q, d));
  } else if (k == 7) {
    int z = (int)rnd(3);
    do {
      rand_unit(u);
      u[z] = 0;
    } while (len3d(u) < 1e-3);
    unit3d(u);
    dir_round(u, d);
  } else if (k == 8) {
    int a = (int)rnd(3);
    d[0] = d[1] = d[2] = 0;
    d[a] = (gt_dirc)(rnd(2) ? 16384 : -16384);
  } else {
    int a = (int)rnd(3);
    for (int b = 0; b < 3; b++)
      u[b] = b == a ? (rnd(2) ? 1.0 : -1.0) : gt_test_uniform(-4, 4) * LSB;
    unit3d(u);
    dir_round(u, d);
  }
}

static void ray_init(gt_ray *r, const gt_coord o[3], const gt_dirc d[3]) {
  memset(r, 0, sizeof *r);
  r->kind = GT_RAY_PRIMARY;
  r->depth = 1;
  r->route = GT_ROUTE_TRACE;
  for (int a = 0; a < 3; a++) {
    r->origin[a] = o[a];
    r->dir[a] = d[a];
    r->weight[a] = 255;
  }
}

static void rand_origin(gt_coord o[3]) {
  for (int a = 0; a < 3; a++)
    o[a] = (gt_coord)rnd(65536);
}

static int64_t floor_div(int64_t a, int64_t b) { /* b > 0 */
  int64_t q = a / b;
  if (a % b != 0 && a < 0)
    q--;
  return q;
}

/* ----------------------------------------------------------- gt_point_at */

/* t range over which origin + floor(t*d/2^14) fits gt_pos (int32) for
 * every origin and |d| <= 2^14: |t| + 1 + 65535 <= 2^31 - 1. Beyond it
 * gt_point_at overflows (docs/fixed-point.md, "Known defects"). */
#define T_SAFE (0x7FFFFFFF - 65536 - 1)

/* gt_box_exit is the smallest t >= 0 at which gt_point_at's point is past
 * the box on some axis (>= hi moving up, < lo moving down): checked at t
 * and t - 1 for boxes in the cube (the octree's leaves; the host has a
 * 32-bit form for them) and boxes reaching out of it. */
static int past_box(const gt_ray *r, gt_tval t, const gt_pos lo[3], const gt_pos hi[3]) {
  gt_pos p[3];
  gt_point_at(r, t, p);
  for (int a = 0; a < 3; a++)
    if ((r->dir[a] > 0 && p[a] >= hi[a]) || (r->dir[a] < 0 && p[a] < lo[a]))
      return 1;
  return 0;
}

static void test_box_exit(void) {
  long cases = 0, bad = 0, zero = 0;
  for (long i = 0; i < 400000; i++) {
    gt_coord o[3];
    gt_dirc d[3];
    gt_pos lo[3], hi[3];
    gt_ray r;
    rand_origin(o);
    rand_dir(d);
    if (rnd(8) == 0)
      d[rnd(3)] = 0;
    ray_init(&r, o, d);
    int outside = rnd(10) == 0;
    for (int a = 0; a < 3; a++) {
      int32_t x = rnd_range(0, 65536), y = rnd_range(0, 65536);
      if (rnd(4) == 0) /* a box about the origin, as a leaf the ray is in */
        x = o[a] - rnd_range(0, 3000), y = o[a] + 1 + rnd_range(0, 3000);
      lo[a] = x < y ? x : y;
      hi[a] = x < y ? y : x + 1;
      if (outside && a == 0)
        lo[a] -= 70000, hi[a] += 70000;
      lo[a] = lo[a] < -200000 ? -200000 : lo[a];
    }
    gt_tval t = gt_box_exit(&r, lo, hi);
    cases++;
    zero += t == 0;
    int ok = t >= 0 && (t == 0x7FFFFFFF ||
                        (past_box(&r, t, lo, hi) && (t == 0 || !past_box(&r, t - 1, lo, hi))));
    if (!ok && !bad++)
      GT_CHECK(0, "ray %u %u %u dir %d %d %d, box %ld..%ld %ld..%ld %ld..%ld: t %ld", o[0], o[1],
               o[2], d[0], d[1], d[2], (long)lo[0], (long)hi[0], (long)lo[1], (long)hi[1],
               (long)lo[2], (long)hi[2], (long)t);
  }
  fprintf(stderr, "test_geom: box_exit: %ld cases (%ld already past), %ld wrong\n", cases, zero,
          bad);
  GT_CHECK(bad == 0, "%ld box exits wrong", bad);
}

static void test_point_at(void) {
  const long N = 400000;
  long bad = 0, badmono = 0, badstep = 0;
  char why[256] = "";
  for (long i = 0; i < N; i++) {
    gt_coord o[3];
    gt_dirc d[3];
    gt_ray r;
    rand_origin(o);
    if (rnd(2))
      rand_dir(d);
    else
      for (int a = 0; a < 3; a++)
        d[a] = (gt_dirc)rnd_range(-16384, 16384);
    ray_init(&r, o, d);
    gt_tval t;
    switch (rnd(4)) {
    case 0:
      t = rnd_range(0, 1 << 17);
      break;
    case 1:
      t = rnd_range(0, 1 << 10);
      break;
    case 2:
      t = rnd_range(0, T_SAFE);
      break;
    default:
      t = rnd_range(-T_SAFE, T_SAFE);
      break;
    }
    gt_pos p[3], p2[3], p1[3];
    gt_point_at(&r, t, p);
    for (int a = 0; a < 3; a++) {
      int64_t prod = (int64_t)t * d[a];
      int64_t want = o[a] + floor_div(prod, 16384);
      long double wl = o[a] + floorl((long double)prod / 16384.0L);
      if (p[a] != want || (long double)want != wl) {
        if (!bad++)
          snprintf(why, sizeof why, "o=%u d=%d t=%ld: got %ld want %lld", o[a], d[a], (long)t,
                   (long)p[a], (long long)want);
      }
    }
    /* monotone: a random second t >= t */
    gt_tval t2 = t + (gt_tval)rnd((uint32_t)(T_SAFE - (t > 0 ? t : 0)) + 1u);
    if (rnd(2))
      t2 = t + (gt_tval)rnd(1000);
    if (t2 > T_SAFE)
      t2 = T_SAFE;
    gt_point_at(&r, t2, p2);
    for (int a = 0; a < 3; a++) {
      int ok = d[a] > 0 ? p2[a] >= p[a] : d[a] < 0 ? p2[a] <= p[a] : p2[a] == p[a];
      if (!ok && !badmono++)
        snprintf(why, sizeof why, "not monotone: d=%d t=%ld t2=%ld p=%ld p2=%ld", d[a], (long)t,
                 (long)t2, (long)p[a], (long)p2[a]);
    }
    /* one unit of t moves a point by 0 or sign(d) on every axis */
    if (t < T_SAFE) {
      gt_point_at(&r, t + 1, p1);
      for (int a = 0; a < 3; a++) {
        gt_pos s = p1[a] - p[a], sg = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
        if (s != 0 && s != sg && !badstep++)
          snprintf(why, sizeof why, "step %ld at t=%ld d=%d", (long)s, (long)t, d[a]);
      }
    }
  }
  fprintf(stderr,
          "test_geom: point_at: %ld points x 3 axes: %ld differ from o+floor(t*d/2^14) "
          "(bound 0); %ld monotonicity and %ld unit-step violations (bound 0)\n",
          N, bad, badmono, badstep);
  GT_CHECK(bad == 0 && badmono == 0 && badstep == 0, "%s", why);
}

/* --------------------------------------------------------------- cells */

static int same3(const uint8_t a[3], const uint8_t b[3]) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

static void test_cell_lo_of(void) {
  long checks = 0;
  for (unsigned n = 1; n <= 255; n++) {
    uint8_t dims[3] = {(uint8_t)n, (uint8_t)n, (uint8_t)n}, c[3];
    for (unsigned k = 0; k <= n; k++) {
      gt_pos lo = gt_cell_lo(k, n);
      int64_t want = ((int64_t)k * 65536 + n - 1) / n; /* ceil(k*65536/n) */
      GT_CHECK(lo == want, "cell_lo(%u,%u)=%ld want %lld", k, n, (long)lo, (long long)want);
      if (k < n) {
        gt_pos p[3] = {lo, lo, lo};
        gt_cell_of(dims, p, c);
        GT_CHECK(c[0] == k && c[1] == k && c[2] == k, "cell_of(lo(%u,%u)) = %u", k, n, c[0]);
      }
      if (k > 0) {
        gt_pos p[3] = {lo - 1, lo - 1, lo - 1};
        gt_cell_of(dims, p, c);
        GT_CHECK(c[0] == k - 1, "cell_of(lo(%u,%u)-1) = %u", k, n, c[0]);
      }
      checks++;
    }
    gt_pos far[3] = {-5, 65536, 1 << 30};
    gt_cell_of(dims, far, c);
    GT_CHECK(c[0] == 0 && c[1] == n - 1 && c[2] == n - 1, "clamping, n=%u", n);
  }
  fprintf(stderr, "test_geom: cell_lo/cell_of: all %ld (k, n) boundaries for n = 1..255 exact\n",
          checks);
}

/* Unclamped cell index of a coordinate (-1 below the cube, n above). */
static int ucell(gt_pos v, unsigned n) {
  return (int)floor_div((int64_t)v * n, 65536);
}

static long walk_violations, walk_exits, walk_multi, walk_side_checks;
static char walk_why[320];

static void walk_fail(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                      const char *what, long t) {
  if (!walk_violations++)
    snprintf(walk_why, sizeof walk_why,
             "%s: o=(%u,%u,%u) d=(%d,%d,%d) dims=(%u,%u,%u) cell=(%u,%u,%u) t=%ld", what,
             r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1], r->dir[2], dims[0],
             dims[1], dims[2], cell[0], cell[1], cell[2], t);
}

/* Walk ray r from the cell of its origin until it leaves the cube, checking
 * the exact contracts at every exit. */
static void walk(const gt_ray *r, const uint8_t dims[3]) {
  uint8_t cell[3], c[3];
  gt_pos o[3] = {r->origin[0], r->origin[1], r->origin[2]}, p[3];
  gt_cell_of(dims, o, cell);
  if (gt_cell_enter(r, dims, cell) != 0)
    walk_fail(r, dims, cell, "enter(origin cell) != 0", gt_cell_enter(r, dims, cell));
  unsigned maxsteps = dims[0] + dims[1] + dims[2];
  for (unsigned steps = 0;; steps++) {
    int8_t step[3];
    gt_tval t = gt_cell_exit(r, dims, cell, step);
    int nstep = (step[0] != 0) + (step[1] != 0) + (step[2] != 0);
    walk_exits++;
    if (nstep == 0 || t < 1 || t >= T_INF) {
      walk_fail(r, dims, cell, "no step / bad exit t", t);
      return;
    }
    if (nstep > 1)
      walk_multi++;
    gt_point_at(r, t - 1, p);
    gt_cell_of(dims, p, c);
    if (!same3(c, cell))
      walk_fail(r, dims, cell, "cell_of(point_at(t_exit-1)) != cell", t);
    gt_point_at(r, t, p);
    int leaves = 0;
    uint8_t next[3];
    for (int a = 0; a < 3; a++) {
      int nc = cell[a] + step[a];
      if (step[a] != 0 && (step[a] > 0) != (r->dir[a] > 0))
        walk_fail(r, dims, cell, "step against the direction", t);
      if (ucell(p[a], dims[a]) != nc)
        walk_fail(r, dims, cell, "point_at(t_exit) not in cell+step", t);
      if (nc < 0 || nc >= dims[a])
        leaves = 1;
      next[a] = (uint8_t)nc;
    }
    if (leaves)
      return;
    gt_cell_of(dims, p, c);
    if (!same3(c, next))
      walk_fail(r, dims, cell, "cell_of(point_at(t_exit)) != cell+step", t);
    gt_tval te = gt_cell_enter(r, dims, next);
    if (te != t)
      walk_fail(r, dims, cell, "cell_enter(next) != t_exit", te);
    if (nstep > 1) { /* transit: every side cell must find the same t, point, cell */
      for (unsigned mask = 1; mask < 7; mask++) {
        uint8_t side[3];
        int proper = 0, sub = 1;
        for (int a = 0; a < 3; a++) {
          int in = (mask >> a) & 1;
          if (in && !step[a])
            sub = 0;
          if (!in && step[a])
            proper = 1;
          side[a] = (uint8_t)(in ? next[a] : cell[a]);
        }
        if (!sub || !proper)
          continue;
        gt_tval ts = gt_cell_enter(r, dims, side);
        gt_pos q[3];
        gt_point_at(r, ts, q);
        gt_cell_of(dims, q, c);
        walk_side_checks++;
        if (ts != t || !same3(c, next))
          walk_fail(r, dims, side, "transit: cell_of(point_at(enter(side))) != next", ts);
      }
    }
    for (int a = 0; a < 3; a++)
      cell[a] = next[a];
    if (steps > maxsteps) {
      walk_fail(r, dims, cell, "too many steps", t);
      return;
    }
  }
}

static void rand_dims(uint8_t dims[3]) {
  for (int a = 0; a < 3; a++)
    dims[a] = (uint8_t)(1 + rnd(12));
}

static void test_cell_walk(void) {
  const long N = 150000;
  walk_violations = walk_exits = walk_multi = walk_side_checks = 0;
  for (long i = 0; i < N; i++) {
    gt_coord o[3];
    gt_dirc d[3];
    uint8_t dims[3];
    gt_ray r;
    rand_origin(o);
    rand_dir(d);
    rand_dims(dims);
    if (rnd(8) == 0) /* origins on cell boundaries */
      for (int a = 0; a < 3; a++) {
        gt_pos lo = gt_cell_lo(rnd(dims[a] + 1u), dims[a]) - (gt_pos)rnd(2);
        o[a] = (gt_coord)(lo < 0 ? 0 : lo > 65535 ? 65535 : lo);
      }
    ray_init(&r, o, d);
    walk(&r, dims);
  }
  long exits = walk_exits, multi = walk_multi;

  /* Rays built to cross an edge or a corner exactly: on 2 or 3 axes the
   * floor of the point crosses a cell boundary at the same t0. */
  const long M = 60000;
  long built = 0;
  for (long i = 0; i < M; i++) {
    uint8_t dims[3];
    gt_dirc d[3];
    gt_coord o[3];
    gt_ray r;
    rand_dims(dims);
    for (int a = 0; a < 3; a++)
      if (dims[a] < 2)
        dims[a] = 2;
    unsigned mask = rnd(2) ? 7u : (unsigned[]){3u, 5u, 6u}[rnd(3)];
    int ok = 0;
    for (int tries = 0; tries < 50 && !ok; tries++) {
      rand_dir(d);
      int nz = 1;
      for (int a = 0; a < 3; a++)
        if (((mask >> a) & 1) && d[a] == 0)
          nz = 0;
      if (!nz)
        continue;
      for (int k = 0; k < 200 && !ok; k++) {
        int64_t t0 = rnd_range(1, 70000);
        ok = 1;
        for (int a = 0; a < 3 && ok; a++) {
          if (!((mask >> a) & 1)) {
            o[a] = (gt_coord)rnd(65536);
            continue;
          }
          int64_t f1 = floor_div(t0 * d[a], 16384), f0 = floor_div((t0 - 1) * d[a], 16384);
          if (f1 == f0) {
            ok = 0;
            break;
          }
          int64_t b = gt_cell_lo(1 + rnd(dims[a] - 1u), dims[a]);
          int64_t oa = d[a] > 0 ? b - f1 : b - 1 - f1;
          if (oa < 0 || oa > 65535)
            ok = 0;
          else
            o[a] = (gt_coord)oa;
        }
      }
    }
    if (!ok)
      continue;
    built++;
    ray_init(&r, o, d);
    walk(&r, dims);
  }
  fprintf(stderr,
          "test_geom: cell walk: %ld random rays, %ld exits (%ld through an edge/corner); "
          "%ld edge/corner rays, %ld exits (%ld through an edge/corner); %ld side-cell "
          "transit checks; %ld violations (bound 0)\n",
          N, exits, multi, built, walk_exits - exits, walk_multi - multi, walk_side_checks,
          walk_violations);
  GT_CHECK(walk_violations == 0, "%s", walk_why);
  GT_CHECK(walk_multi - multi > built / 2, "only %ld edge/corner exits from %ld built rays",
           walk_multi - multi, built);
}

/* -------------------------------------------------------------- spheres */

/* Exact roots of  A t^2 + 2^15 B t + 2^28 Cp = 0  (the kernel's quadratic:
 * A = |d|^2, B = oc.d, Cp = |oc|^2 - r^2 (+ perturbation)), in array units
 * of t along the stored direction d. Returns 0 if there is no real root. */
static int sph_roots(int64_t A, int64_t B, long double Cp, long double *tlo, long double *thi) {
  long double disc = (long double)B * B - (long double)A * Cp;
  if (disc < 0)
    return 0;
  long double s = sqrtl(disc);
  *tlo = 16384.0L * (-(long double)B - s) / A;
  *thi = 16384.0L * (-(long double)B + s) / A;
  return 1;
}

/* What a kernel that solved the quadratic for Cp would return: 0 miss,
 * 1 near root, 2 far root (> tmin); ambiguous (-1) when a root lies within
 * the rounding margin of tmin. */
static int sph_branch(int64_t A, int64_t B, int64_t C, long double Cp, long tmin, long double *t) {
  long double lo, hi;
  if (C > 0 && B > 0)
    return 0;
  if (!sph_roots(A, B, Cp, &lo, &hi))
    return 0;
  if (fabsl(lo - tmin - 0.5L) < 0.7L || fabsl(hi - tmin - 0.5L) < 0.7L)
    return -1;
  if (lo > tmin) {
    *t = lo;
    return 1;
  }
  if (hi > tmin) {
    *t = hi;
    return 2;
  }
  return 0;
}

typedef struct {
  long cases, hits, misses, skipped, bad_t, bad_hitmiss, bad_surface, cases64, skipped64;
  double max_t, max_t_unit, max_t_well, max_surface, max_ratio;
  char why[400];
} sph_stats;

/* Check one ray against one sphere. The answer must be that of the exact
 * quadratic for some r'^2 within dC of r^2 (a band that only absorbs the
 * reference's own rounding), with t in [-1.05, +0.05] of that root. */
static void sph_case(const gt_ray *r, const gt_surface *s, long tmin, sph_stats *st) {
  int64_t A = 0, B = 0, C = 0;
  for (int a = 0; a < 3; a++) {
    int64_t oc = (int64_t)r->origin[a] - s->center[a];
    A += (int64_t)r->dir[a] * r->dir[a];
    B += oc * r->dir[a];
    C += oc * oc;
  }
  C -= (int64_t)s->radius * s->radius;
  /* The kernel's discriminant bd^2 - a cc is exact; floor(sqrt) and the
   * truncating division move t by less than 2^14/a + 1 units. dC = 2^15/a
   * = 1.2e-4 units^2 is slack for the long double reference only. A kernel
   * that truncates bd to bd/2^7 would need |oc|/64 units^2 here, one that
   * truncates a to a >> 14 up to 6.1e-5 |oc|^2: both fail this case. */
  long double dC = 32768.0L / A;
  gt_tval t = 0;
  int hit = gt_hit_sphere(r, s, (gt_tval)tmin, &t);
  long double t1, t2, t0 = 0;
  int b1 = sph_branch(A, B, C, C - dC, tmin, &t1);
  int b2 = sph_branch(A, B, C, C + dC, tmin, &t2);
  int b0 = sph_branch(A, B, C, C, tmin, &t0);
  st->cases++;
  st->cases64 += s->radius >= 64;
  if (b1 < 0 || b2 < 0 || b1 != b2) {
    st->skipped++;
    st->skipped64 += s->radius >= 64;
    return;
  }
  if (b1 == 0) {
    st->misses++;
    if (hit && !st->bad_hitmiss++)
      snprintf(st->why, sizeof st->why,
               "hit t=%ld where every r^2 within %.1f misses: o=(%u,%u,%u) d=(%d,%d,%d) "
               "c=(%u,%u,%u) r=%u",
               (long)t, (double)dC, r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1],
               r->dir[2], s->center[0], s->center[1], s->center[2], s->radius);
    return;
  }
  st->hits++;
  if (!hit) {
    if (!st->bad_hitmiss++)
      snprintf(st->why, sizeof st->why,
               "miss where every r^2 within %.1f hits (t=%.2Lf): o=(%u,%u,%u) d=(%d,%d,%d) "
               "c=(%u,%u,%u) r=%u",
               (double)dC, t0, r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1],
               r->dir[2], s->center[0], s->center[1], s->center[2], s->radius);
    return;
  }
  /* the root is monotone in Cp: near root increases, far root decreases */
  long double lo = b1 == 1 ? t1 : t2, hi = b1 == 1 ? t2 : t1;
  if (lo > hi) {
    long double x = lo;
    lo = hi;
    hi = x;
  }
  lo -= 1.05L;
  hi += 0.05L;
  double err = b0 > 0 ? fabs((double)(t - t0)) : 0;
  double allowed = (double)(hi - lo);
  if (err > st->max_t)
    st->max_t = err;
  if (allowed > 0 && err / allowed > st->max_ratio)
    st->max_ratio = err / allowed;
  if (b0 > 0) {
    double h2 = ((double)B * B - (double)A * C) / A; /* half chord^2, units^2 */
    double rr = s->radius;
    if (h2 >= rr * rr / 4 && err > st->max_t_well)
      st->max_t_well = err;
    double tu = (double)t0 * dir_len(r->dir); /* t along the unit direction */
    if (fabs(t - tu) > st->max_t_unit)
      st->max_t_unit = fabs(t - tu);
  }
  if (t < lo || t > hi) {
    if (!st->bad_t++)
      snprintf(st->why, sizeof st->why,
               "t=%ld outside [%.2Lf, %.2Lf] (exact %.2Lf): o=(%u,%u,%u) d=(%d,%d,%d) "
               "c=(%u,%u,%u) r=%u",
               (long)t, lo, hi, t0, r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1],
               r->dir[2], s->center[0], s->center[1], s->center[2], s->radius);
  }
  /* the computed point lies on a sphere of r'^2 in [r^2 - dC, r^2 + dC] */
  gt_pos p[3];
  gt_point_at(r, t, p);
  double q2 = 0, rr = s->radius;
  for (int a = 0; a < 3; a++)
    q2 += ((double)p[a] - s->center[a]) * ((double)p[a] - s->center[a]);
  double dist = fabs(sqrt(q2) - rr);
  double sb = fmax(sqrt(rr * rr + (double)dC) - rr, rr - sqrt(fmax(0, rr * rr - (double)dC))) +
              1.06 + 1.733;
  if (dist > st->max_surface)
    st->max_surface = dist;
  if (dist > sb && !st->bad_surface++)
    snprintf(st->why, sizeof st->why,
             "hit point %.1f units from the surface (bound %.1f): o=(%u,%u,%u) d=(%d,%d,%d) "
             "c=(%u,%u,%u) r=%u t=%ld",
             dist, sb, r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1], r->dir[2],
             s->center[0], s->center[1], s->center[2], s->radius, (long)t);
}

static void rand_sphere(gt_surface *s) {
  memset(s, 0, sizeof *s);
  s->kind = GT_SURF_SPHERE;
  int r = (int)lround(exp(gt_test_uniform(0, log(20000.0))));
  if (r < 1)
    r = 1;
  for (int a = 0; a < 3; a++)
    s->center[a] = (gt_coord)rnd_range(r, 65535 - r);
  s->radius = (gt_coord)r;
}

/* a ray aimed near (or at random past) sphere s; origin outside or inside */
static void sphere_ray(const gt_surface *s, gt_ray *r) {
  gt_coord o[3];
  gt_dirc d[3];
  double rr = s->radius;
  do {
    if (rnd(5) == 0) { /* inside */
      double u[3];
      rand_unit(u);
      double k = rr * gt_test_uniform(0, 1);
      for (int a = 0; a < 3; a++)
        o[a] = (gt_coord)lround(fmin(65535, fmax(0, s->center[a] + k * u[a])));
    } else {
      rand_origin(o);
    }
  } while (o[0] == s->center[0] && o[1] == s->center[1] && o[2] == s->center[2]);
  if (rnd(8) == 0) {
    rand_dir(d);
  } else {
    double u[3], v[3];
    rand_unit(u);
    double k = rr * (rnd(4) ? 1.2 * sqrt(gt_test_uniform(0, 1)) : gt_test_uniform(0.9, 1.1));
    for (int a = 0; a < 3; a++)
      v[a] = s->center[a] + k * u[a] - o[a];
    if (len3d(v) < 1)
      v[0] += 1;
    if (rnd(2)) {
      gt_wpos q[3];
      for (int a = 0; a < 3; a++)
        q[a] = (gt_wpos)lround(o[a] + v[a] * 64);
      if (!gt_direction_to(o, q, d))
        rand_dir(d);
    } else {
      unit3d(v);
      dir_round(v, d);
    }
  }
  ray_init(r, o, d);
}

static void sph_report(const char *name, const sph_stats *st) {
  fprintf(stderr,
          "test_geom: %s: %ld cases, %ld hits, %ld misses, %ld within the tangency/tmin band "
          "(%.3f%%; %.3f%% of those with r >= 64); max |t - exact| %.2f (well-conditioned, "
          "half-chord >= r/2: %.2f), max |t "
          "- t_unit-dir| %.2f, max |t - exact| / allowed %.3f, max |dist(p) - r| %.2f; "
          "violations: t %ld, hit/miss %ld, surface %ld\n",
          name, st->cases, st->hits, st->misses, st->skipped,
          100.0 * st->skipped / (double)st->cases, 100.0 * st->skipped64 / (double)st->cases64,
          st->max_t, st->max_t_well, st->max_t_unit, st->max_ratio, st->max_surface, st->bad_t,
          st->bad_hitmiss, st->bad_surface);
}

/* Spheres of radius 1..20000 (log-uniform) inside the cube; rays from
 * inside and outside, aimed at the sphere, at its silhouette, or anywhere. */
static void test_sphere(void) {
  sph_stats st;
  memset(&st, 0, sizeof st);
  for (long i = 0; i < 300000; i++) {
    gt_surface s;
    gt_ray r;
    rand_sphere(&s);
    sphere_ray(&s, &r);
    sph_case(&r, &s, GT_T_EPS, &st);
  }
  sph_report("hit_sphere", &st);
  GT_CHECK(st.bad_t == 0 && st.bad_hitmiss == 0 && st.bad_surface == 0,
           "%ld t, %ld hit/miss, %ld surface violations; first: %s", st.bad_t, st.bad_hitmiss,
           st.bad_surface, st.why);
  GT_CHECK(st.skipped * 100 < st.cases, "%ld of %ld cases in the ambiguous band", st.skipped,
           st.cases);
  GT_CHECK(st.hits > st.cases / 4 && st.misses > st.cases / 10, "too few hits or misses");
}

/* ------------------------------------------------------------- polygons */

typedef struct {
  gt_surface s;
  gt_coord v[4][3];
  double dv[4][3]; /* unquantised vertices */
  double N[3];     /* true unit normal */
  double c[3];     /* centroid of the unquantised vertices */
  double R;        /* largest vertex distance from c */
} test_poly;

/* A random planar triangle or quad (convex, or star-shaped and possibly
 * concave), quantised the way host/gt_map.c (map_scene) does it. */
static void rand_poly(test_poly *P) {
  for (;;) {
    double N[3], U[3], V[3], tmp[3], C[3];
    rand_unit(N);
    rand_unit(tmp);
    cross3d(N, tmp, U);
    if (len3d(U) < 0.1)
      continue;
    unit3d(U);
    cross3d(N, U, V);
    double R = exp(gt_test_uniform(log(64.0), log(30000.0)));
    for (int a = 0; a < 3; a++)
      C[a] = gt_test_uniform(64 + R, 65471 - R);
    if (C[0] < 0 || C[1] < 0 || C[2] < 0 || R > 32000)
      continue;
    int n = rnd(2) ? 3 : 4, star = rnd(2);
    double ang[4];
    for (int k = 0; k < n; k++)
      ang[k] = gt_test_uniform(0, 2 * 3.14159265358979);
    for (int k = 1; k < n; k++) /* sort */
      for (int j = k; j > 0 && ang[j] < ang[j - 1]; j--) {
        double x = ang[j];
        ang[j] = ang[j - 1];
        ang[j - 1] = x;
      }
    int okgap = 1;
    for (int k = 0; k < n; k++) {
      double g = (k + 1 < n ? ang[k + 1] : ang[0] + 2 * 3.14159265358979) - ang[k];
      if (g < 0.3 || g > 3.0)
        okgap = 0;
    }
    if (!okgap)
      continue;
    memset(P, 0, sizeof *P);
    for (int k = 0; k < n; k++) {
      double rho = R * (star ? gt_test_uniform(0.3, 1.0) : 1.0);
      for (int a = 0; a < 3; a++)
        P->dv[k][a] = C[a] + rho * (cos(ang[k]) * U[a] + sin(ang[k]) * V[a]);
    }
    /* as map_scene: Newell normal of the unquantised vertices, Q1.14 */
    double nrm[3] = {0, 0, 0};
    for (int k = 0; k < n; k++) {
      const double *a = P->dv[k], *b = P->dv[(k + 1) % n];
      nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
      nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
      nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    if (!(len3d(nrm) > 0))
      continue;
    unit3d(nrm);
    gt_surface *s = &P->s;
    s->kind = GT_SURF_POLYGON;
    s->nverts = (uint8_t)n;
    s->verts = P->v;
    double off = 0;
    for (int a = 0; a < 3; a++)
      s->normal[a] = (gt_dirc)lround(nrm[a] * 16384.0);
    for (int k = 0; k < n; k++) {
      for (int a = 0; a < 3; a++)
        P->v[k][a] = (gt_coord)lround(fmin(65535, fmax(0, P->dv[k][a])));
      for (int a = 0; a < 3; a++)
        off += (double)s->normal[a] * (double)P->v[k][a];
    }
    s->offset = (int32_t)llround(off / n);
    gt_polygon_axes(s);
    for (int a = 0; a < 3; a++) {
      P->N[a] = nrm[a];
      P->c[a] = 0;
      for (int k = 0; k < n; k++)
        P->c[a] += P->dv[k][a] / n;
    }
    P->R = 0;
    for (int k = 0; k < n; k++) {
      double e[3] = {P->dv[k][0] - P->c[0], P->dv[k][1] - P->c[1], P->dv[k][2] - P->c[2]};
      if (len3d(e) > P->R)
        P->R = len3d(e);
    }
    return;
  }
}

/* even-odd crossing test and distance to the nearest edge, in the
 * projection on axes (u, v), of the quantised vertices */
static int poly_inside(const test_poly *P, double pu, double pv, double *dmin) {
  int u = P->s.axis_u, v = P->s.axis_v, n = P->s.nverts, in = 0;
  *dmin = HUGE_VAL;
  for (int i = 0, j = n - 1; i < n; j = i++) {
    double ui = P->v[i][u], vi = P->v[i][v], uj = P->v[j][u], vj = P->v[j][v];
    if ((vi > pv) != (vj > pv) && pu < (uj - ui) * (pv - vi) / (vj - vi) + ui)
      in = !in;
    double eu = uj - ui, ev = vj - vi, l2 = eu * eu + ev * ev;
    double k = l2 > 0 ? ((pu - ui) * eu + (pv - vi) * ev) / l2 : 0;
    k = k < 0 ? 0 : k > 1 ? 1 : k;
    double du = pu - (ui + k * eu), dv = pv - (vi + k * ev), dd = sqrt(du * du + dv * dv);
    if (dd < *dmin)
      *dmin = dd;
  }
  return in;
}

#define EDGE_MARGIN 4.25 /* 3*sqrt(2): t truncation + point floor + halving */

static void test_polygon(void) {
  const long N = 300000;
  long cases = 0, hits = 0, misses = 0, skipped = 0, bad_t = 0, bad_hm = 0, bad_plane = 0,
       bad_tu = 0, far_t = 0;
  double max_t = 0, max_tu = 0, max_tu_cube = 0, max_plane = 0, max_plane_ratio = 0,
         max_dis_edge = 0;
  char why[400] = "";
  for (long i = 0; i < N; i++) {
    test_poly P;
    gt_ray r;
    gt_coord o[3];
    gt_dirc d[3];
    rand_poly(&P);
    rand_origin(o);
    if (rnd(10) == 0) {
      rand_dir(d);
    } else {
      double u[3], w[3], v[3], tmp[3];
      rand_unit(tmp);
      cross3d(P.N, tmp, u);
      unit3d(u);
      double k = P.R * sqrt(gt_test_uniform(0, 1));
      for (int a = 0; a < 3; a++)
        w[a] = P.c[a] + k * u[a] - o[a];
      if (len3d(w) < 1)
        w[0] += 1;
      for (int a = 0; a < 3; a++)
        v[a] = w[a];
      unit3d(v);
      dir_round(v, d);
    }
    ray_init(&r, o, d);
    const gt_surface *s = &P.s;
    gt_tval t = 0;
    int hit = gt_hit_polygon(&r, s, GT_T_EPS, &t);
    cases++;
    int64_t den = 0, no = 0;
    for (int a = 0; a < 3; a++) {
      den += (int64_t)s->normal[a] * d[a];
      no += (int64_t)s->normal[a] * o[a];
    }
    if (den == 0) {
      if (hit && !bad_hm++)
        snprintf(why, sizeof why, "hit with n.d == 0");
      misses++;
      continue;
    }
    int64_t num = (int64_t)s->offset - no;
    int64_t tt = (num * 16384) / den; /* C division: truncation toward zero */
    long double treal = (long double)num * 16384.0L / den;
    if (hit && t != tt) {
      if (!bad_t++)
        snprintf(why, sizeof why, "t=%ld, trunc((off - n.o) 2^14 / n.d) = %lld", (long)t,
                 (long long)tt);
      continue;
    }
    if (hit) {
      double e = fabs((double)(t - treal));
      if (e > max_t)
        max_t = e;
    }
    if (tt > T_SAFE && tt < T_INF) { /* point_at overflows: not comparable */
      far_t++;
      continue;
    }
    /* expected hit/miss: exact point on the same ray, double containment */
    double pu = (double)(o[s->axis_u] + treal * d[s->axis_u] * LSB);
    double pv = (double)(o[s->axis_v] + treal * d[s->axis_v] * LSB);
    double dmin;
    int in = poly_inside(&P, pu, pv, &dmin);
    int inrange = treal > GT_T_EPS && treal < T_INF;
    int want = inrange && in;
    if (fabsl(treal - GT_T_EPS - 0.5L) < 1.0L) {
      skipped++;
      continue;
    }
    if (want != hit && inrange && dmin > max_dis_edge)
      max_dis_edge = dmin;
    if (inrange && dmin <= EDGE_MARGIN) {
      skipped++;
      continue;
    }
    if (want != hit) {
      if (!bad_hm++)
        snprintf(why, sizeof why,
                 "%s, %.2f units from an edge: o=(%u,%u,%u) d=(%d,%d,%d) t=%.2Lf n=(%d,%d,%d) "
                 "off=%ld",
                 hit ? "hit, want miss" : "miss, want hit", dmin, o[0], o[1], o[2], d[0], d[1],
                 d[2], treal, s->normal[0], s->normal[1], s->normal[2], (long)s->offset);
      continue;
    }
    if (!hit) {
      misses++;
      continue;
    }
    hits++;
    /* t along the unit direction, rounded normal: |t - t_u| <= 1 + t ||d|-1| */
    double tu = (double)treal * dir_len(d);
    double etu = fabs(t - tu), btu = 1.0 + tu * 5.3e-5;
    if (etu > max_tu)
      max_tu = etu;
    if (tu < 113512 && etu > max_tu_cube)
      max_tu_cube = etu;
    if (etu > btu && !bad_tu++)
      snprintf(why, sizeof why, "|t - t_unit| = %.2f > %.2f", etu, btu);
    /* the computed point against the true (unquantised) plane */
    gt_pos p[3];
    gt_point_at(&r, t, p);
    double xc[3], ep = 0;
    for (int a = 0; a < 3; a++) {
      xc[a] = p[a] - P.c[a];
      ep += P.N[a] * xc[a];
    }
    ep = fabs(ep);
    double bp = DIR_ERR * len3d(xc) + 0.8661 + 0.5 * LSB + dir_len(d) + 1.7321;
    if (ep > max_plane)
      max_plane = ep;
    if (ep / bp > max_plane_ratio)
      max_plane_ratio = ep / bp;
    if (ep > bp && !bad_plane++)
      snprintf(why, sizeof why, "point %.2f units off the true plane (bound %.2f)", ep, bp);
  }
  fprintf(stderr,
          "test_geom: hit_polygon: %ld cases, %ld hits, %ld misses, %ld within %.2f units of "
          "an edge or at tmin (%.3f%%), %ld with t beyond the point_at range; t == "
          "trunc(exact) in every hit (max |t - exact| %.3f, bound 1); max |t - t_unit-dir| "
          "%.2f (inside the cube %.2f; bound 1 + 5.3e-5 t); max distance of the hit point "
          "from the true plane %.2f units (max ratio to its bound %.3f); largest edge "
          "distance of a hit/miss disagreement %.2f (bound %.2f); violations: t %ld, "
          "hit/miss %ld, t_unit %ld, plane %ld\n",
          cases, hits, misses, skipped, EDGE_MARGIN, 100.0 * skipped / cases, far_t, max_t, max_tu,
          max_tu_cube, max_plane, max_plane_ratio, max_dis_edge, EDGE_MARGIN, bad_t, bad_hm, bad_tu,
          bad_plane);
  GT_CHECK(bad_t == 0 && bad_hm == 0 && bad_plane == 0 && bad_tu == 0, "%s", why);
  GT_CHECK(skipped * 20 < cases, "%ld of %ld skipped", skipped, cases);
  GT_CHECK(hits > cases / 5 && misses > cases / 10, "too few hits (%ld) or misses (%ld)", hits,
           misses);
}

/* ---------------------------------------------------------------- cones */

/* The exact answer for a cone: the stored end points and radii (radii
 * changed by dr), the stored direction d (t in units of d/2^14), long
 * double. The cone is c rho = c rb + s a (a along the axis from the base,
 * rho from it; (c, s) the unit direction of the generatrix); the kernel
 * solves its square, G = c^2 rho^2 - (c rb + s a)^2, and takes the nearest
 * root whose point lies between the rims (along the generatrix,
 * l u = c a + s (rho - rb) in [0, l]) and within 3 units of the cone
 * (e = c rho - (c rb + s a): 0 on the cone, 2 c rho on the other nappe of
 * the square, which the kernel takes where it is that close: near the
 * narrow end of a flat cone). */
typedef struct {
  long double H[3], W[3], h, rb, ra, l, c, s;
} cone_ref;

static void cone_ref_init(const gt_surface *s, long double dr, cone_ref *k) {
  k->h = 0;
  for (int a = 0; a < 3; a++) {
    k->H[a] = (long double)gt_cone_apex(s, a) - s->center[a];
    k->h += k->H[a] * k->H[a];
  }
  k->h = sqrtl(k->h);
  for (int a = 0; a < 3; a++)
    k->W[a] = k->H[a] / k->h;
  /* the surface offset by dr along its normal: e = c (rho - rb) - s a
   * moved by dr, the same slope, so both radii (a pointed end's too)
   * move by dr / c */
  long double rb = s->radius, ra = gt_cone_apex_radius(s);
  k->l = sqrtl(k->h * k->h + (ra - rb) * (ra - rb));
  k->c = k->h / k->l;
  k->s = (ra - rb) / k->l;
  k->rb = rb + dr / k->c;
  k->ra = ra + dr / k->c;
}

/* axial position and distance from the axis of point q (relative to the
 * base) */
static void cone_ref_frame(const cone_ref *k, const long double q[3], long double *a,
                           long double *rho) {
  long double qq = 0;
  *a = 0;
  for (int i = 0; i < 3; i++) {
    *a += q[i] * k->W[i];
    qq += q[i] * q[i];
  }
  *rho = sqrtl(fmaxl(0, qq - *a * *a));
}

/* Distances (along the surface) within which the kernel's acceptance of a
 * root may go either way: its tests are on the computed point, within 2.8
 * units of the root's. */
#define CONE_RIM 4.0L    /* from a rim */
#define CONE_NAPPE 3.0L  /* e = 3: the kernel's limit for the other nappe */
#define CONE_POINT 2.79L /* 1.05 (t) + sqrt(3) (floor) */

/* 0 miss, 1 hit (*t, *which: the root's index, nearer first, plus 2 on
 * the other nappe), -1 when a root before the first one taken is
 * ambiguous (a rim, the other nappe's limit, tmin). */
static int cone_ref_hit(const gt_ray *r, const gt_surface *s, const cone_ref *k, long tmin,
                        long double *t, int *which) {
  long double q[3], d[3], qa, qr, da = 0, uu = 0, uv = 0, vv = 0;
  for (int a = 0; a < 3; a++) {
    q[a] = (long double)r->origin[a] - s->center[a];
    d[a] = r->dir[a] / 16384.0L;
    da += d[a] * k->W[a];
  }
  cone_ref_frame(k, q, &qa, &qr);
  for (int a = 0; a < 3; a++) {
    long double u = q[a] - qa * k->W[a], v = d[a] - da * k->W[a];
    uu += u * u;
    uv += u * v;
    vv += v * v;
  }
  long double R = k->c * k->rb + k->s * qa, sa = k->s * da, c2 = k->c * k->c;
  long double A = c2 * vv - sa * sa, B = c2 * uv - R * sa, C = c2 * uu - R * R;
  long double disc = B * B - A * C;
  if (disc < 0)
    return 0;
  long double sq = sqrtl(disc), Q = -(B + (B < 0 ? -sq : sq)), x[2];
  x[0] = Q != 0 ? C / Q : 1e30L;
  x[1] = A != 0 ? Q / A : 1e30L;
  int o = x[1] < x[0];
  for (int i = 0; i < 2; i++) {
    long double xi = x[i ^ o], p[3], a, rho;
    if (!(xi < GT_T_MAX + 1))
      continue;
    for (int m = 0; m < 3; m++)
      p[m] = q[m] + xi * d[m];
    cone_ref_frame(k, p, &a, &rho);
    long double u = k->c * a + k->s * (rho - k->rb), e = k->c * (rho - k->rb) - k->s * a;
    int rim =
        u < -CONE_RIM || u > k->l + CONE_RIM ? 0 : (u > CONE_RIM && u < k->l - CONE_RIM ? 1 : -1);
    int near =
        fabsl(e) > CONE_NAPPE + CONE_POINT ? 0 : (fabsl(e) < CONE_NAPPE - CONE_POINT ? 1 : -1);
    int ok = rim < 0 || near < 0 ? -1 : rim && near;
    if (ok && fabsl(xi - tmin - 0.5L) < 1.0L)
      return -1;
    if (ok && xi <= tmin)
      continue;
    if (ok < 0)
      return -1;
    if (ok) {
      *t = xi;
      *which = i | (e > 1 ? 2 : 0); /* 2: the other nappe */
      return 1;
    }
  }
  return 0;
}

/* distance of q from the frustum (the segment (0, rb)-(h, ra) of the
 * (a, rho) half-plane) */
static long double cone_ref_dist(const cone_ref *k, const long double q[3]) {
  long double a, rho;
  cone_ref_frame(k, q, &a, &rho);
  long double ex = k->h, ey = k->ra - k->rb, px = a, py = rho - k->rb;
  long double u = (px * ex + py * ey) / (ex * ex + ey * ey);
  u = u < 0 ? 0 : (u > 1 ? 1 : u);
  return hypotl(px - u * ex, py - u * ey);
}

/* Everything the cone kernel perturbs, as an offset of the surface along
 * its normal (the rounding of the axis, of c and s, of c U and R to 2^-12
 * units, of c V and s ad to 2^-30 per unit of t, and the discriminant's
 * relative 2^-29: under 2^-9 units in all, docs/fixed-point.md, 6.5). An
 * offset, not an equal change of the radii: that moves a flat cone's
 * surface by only c times as much, and a pointed end's not at all, and
 * was once this band, too narrow for those cones (about one case in
 * 300,000 failed on 3,000,000 cones). */
#define CONE_EPS (1.0L / 512)

/* The kernel accepts a point within 3 units of the cone between its rims
 * (tests rounded in Q10: 3 + 2^-8), so every hit point is that close. */
#define CONE_DIST (3.0 + 1.0 / 256)

typedef struct {
  long cases, hits, misses, skipped, bad_t, bad_hm, bad_dist, flat, hits_flat, other_nappe;
  double max_t, max_dist, max_ratio, max_t_unit;
  char why[400];
} cone_stats;

static void cone_fail(cone_stats *st, long *ctr, const char *what, const gt_ray *r,
                      const gt_surface *s, double a, double b) {
  if ((*ctr)++ || st->bad_t + st->bad_hm + st->bad_dist > 1)
    return;
  snprintf(st->why, sizeof st->why,
           "%s (%.3f, %.3f): o=(%u,%u,%u) d=(%d,%d,%d) base=(%u,%u,%u) rb=%u "
           "apex=(%u,%u,%u) ra=%u",
           what, a, b, r->origin[0], r->origin[1], r->origin[2], r->dir[0], r->dir[1], r->dir[2],
           s->center[0], s->center[1], s->center[2], s->radius, gt_cone_apex(s, 0),
           gt_cone_apex(s, 1), gt_cone_apex(s, 2), gt_cone_apex_radius(s));
}

static void cone_case(const gt_ray *r, const gt_surface *s, cone_stats *st) {
  cone_ref k0, klo, khi;
  cone_ref_init(s, 0, &k0);
  cone_ref_init(s, -CONE_EPS, &klo);
  cone_ref_init(s, CONE_EPS, &khi);
  long double t0 = 0, tl = 0, th = 0;
  int w0 = 0, wl = 0, wh = 0;
  int b0 = cone_ref_hit(r, s, &k0, GT_T_EPS, &t0, &w0);
  int bl = cone_ref_hit(r, s, &klo, GT_T_EPS, &tl, &wl);
  int bh = cone_ref_hit(r, s, &khi, GT_T_EPS, &th, &wh);
  gt_tval t = 0;
  int hit = gt_hit_cone(r, s, GT_T_EPS, &t);
  int flat = fabsl(k0.s) > k0.c;
  st->cases++;
  st->flat += flat;
  if (hit) { /* every hit, ambiguous or not, lies on the cone */
    gt_pos p[3];
    long double q[3];
    gt_point_at(r, t, p);
    for (int a = 0; a < 3; a++)
      q[a] = (long double)p[a] - s->center[a];
    double dist = (double)cone_ref_dist(&k0, q);
    if (dist > st->max_dist)
      st->max_dist = dist;
    if (dist > CONE_DIST)
      cone_fail(st, &st->bad_dist, "hit point off the cone by", r, s, dist, (double)t);
  }
  /* ambiguous: a root near tmin, a rim or the other nappe's limit, or a
   * cone within eps answers differently */
  if (b0 < 0 || bl < 0 || bh < 0 || bl != bh || bl != b0 || wl != wh || wl != w0) {
    st->skipped++;
    return;
  }
  if (!b0) {
    st->misses++;
    if (hit)
      cone_fail(st, &st->bad_hm, "hit where every cone within eps misses, t", r, s, (double)t, 0);
    return;
  }
  st->hits++;
  st->hits_flat += flat;
  st->other_nappe += w0 >> 1;
  if (!hit) {
    cone_fail(st, &st->bad_hm, "miss where every cone within eps hits, t", r, s, (double)t0, 0);
    return;
  }
  long double lo = fminl(tl, th) - 1.05L, hi = fmaxl(tl, th) + 0.05L;
  double err = fabs((double)(t - t0));
  if (err > st->max_t)
    st->max_t = err;
  if (hi - lo > 0 && err / (double)(hi - lo) > st->max_ratio)
    st->max_ratio = err / (double)(hi - lo);
  double tu = (double)t0 * dir_len(r->dir);
  if (fabs(t - tu) > st->max_t_unit)
    st->max_t_unit = fabs(t - tu);
  if (t < lo || t > hi)
    cone_fail(st, &st->bad_t, "t outside the band of the cones within eps", r, s, (double)t,
              (double)t0);
}

/* A cone of radii 1..20000 (log-uniform; a quarter cylinders, a fifth
 * pointed), its axis anywhere in the cube or short (down to flat cones of
 * h = 1), and a ray aimed near its surface, through it, or anywhere. */
static void rand_cone(gt_surface *s) {
  memset(s, 0, sizeof *s);
  s->kind = GT_SURF_CONE;
  int rb = (int)lround(exp(gt_test_uniform(0, log(20000.0)))), ra;
  unsigned k = rnd(20);
  ra = k < 5 ? rb : (k < 9 ? 0 : (int)lround(exp(gt_test_uniform(0, log(20000.0)))));
  if (rnd(2) && k < 9 && k >= 5) { /* the point at the base */
    ra = rb;
    rb = 0;
  }
  int m = rb > ra ? rb : ra;
  gt_coord A[3];
  do {
    for (int a = 0; a < 3; a++) {
      s->center[a] = (gt_coord)rnd_range(m, 65535 - m);
      int v = rnd(3) ? rnd_range(m, 65535 - m) : s->center[a] + rnd_range(-100, 100);
      A[a] = (gt_coord)(v < m ? m : (v > 65535 - m ? 65535 - m : v));
    }
  } while (A[0] == s->center[0] && A[1] == s->center[1] && A[2] == s->center[2]);
  s->radius = (gt_coord)rb;
  gt_cone_set_apex(s, A, (gt_coord)ra);
}

static void cone_ray(const gt_surface *s, gt_ray *r) {
  double B[3], H[3], W[3], E1[3], E2[3], tmp[3] = {1, 0, 0};
  for (int a = 0; a < 3; a++) {
    B[a] = s->center[a];
    H[a] = (double)gt_cone_apex(s, a) - B[a];
    W[a] = H[a];
  }
  unit3d(W);
  if (fabs(W[0]) > 0.6) {
    tmp[0] = 0;
    tmp[1] = 1;
  }
  cross3d(W, tmp, E1);
  unit3d(E1);
  cross3d(W, E1, E2);
  gt_coord o[3];
  gt_dirc d[3];
  double f = gt_test_uniform(-0.1, 1.1), ang = gt_test_uniform(0, 6.283185307179586);
  double rr = s->radius + ((double)gt_cone_apex_radius(s) - s->radius) * f;
  if (rnd(5) == 0) { /* from inside */
    for (int a = 0; a < 3; a++)
      o[a] = (gt_coord)lround(fmin(
          65535, fmax(0, B[a] + f * H[a] + rr * gt_test_uniform(0, 0.9) * (cos(ang) * E1[a]))));
  } else {
    rand_origin(o);
  }
  if (rnd(8) == 0) {
    rand_dir(d);
  } else {
    double v[3], g = gt_test_uniform(0, 6.283185307179586), rk = rr * gt_test_uniform(0.8, 1.2);
    for (int a = 0; a < 3; a++)
      v[a] = B[a] + f * H[a] + rk * (cos(g) * E1[a] + sin(g) * E2[a]) - o[a];
    if (len3d(v) < 1)
      v[0] += 1;
    unit3d(v);
    dir_round(v, d);
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
      d[2] = 1;
  }
  ray_init(r, o, d);
}

static void test_cone(void) {
  cone_stats st;
  memset(&st, 0, sizeof st);
  for (long i = 0; i < 300000; i++) {
    gt_surface s;
    gt_ray r;
    rand_cone(&s);
    cone_ray(&s, &r);
    cone_case(&r, &s, &st);
  }
  fprintf(stderr,
          "test_geom: hit_cone: %ld cases (%ld flatter than 45 degrees), %ld hits (%ld flat, %ld "
          "on the other nappe), "
          "%ld misses, %ld in the tangency/rim/nappe/tmin band (%.2f%%); max |t - exact| %.2f, "
          "max |t - exact| / allowed %.3f, max |t - t_unit-dir| %.2f, max distance of a hit "
          "point from the cone %.3f (bound %.3f); violations: t %ld, hit/miss %ld, distance "
          "%ld\n",
          st.cases, st.flat, st.hits, st.hits_flat, st.other_nappe, st.misses, st.skipped,
          100.0 * st.skipped / st.cases, st.max_t, st.max_ratio, st.max_t_unit, st.max_dist,
          CONE_DIST, st.bad_t, st.bad_hm, st.bad_dist);
  GT_CHECK(st.bad_t == 0 && st.bad_hm == 0 && st.bad_dist == 0,
           "%ld t, %ld hit/miss, %ld distance violations; first: %s", st.bad_t, st.bad_hm,
           st.bad_dist, st.why);
  GT_CHECK(st.skipped * 50 < st.cases, "%ld of %ld cases in the ambiguous band", st.skipped,
           st.cases);
  GT_CHECK(st.hits > st.cases / 4 && st.misses > st.cases / 10 && st.hits_flat > st.hits / 20,
           "too few hits (%ld, %ld flat) or misses (%ld)", st.hits, st.hits_flat, st.misses);
}

#if GT_CONE_REACH
/* The host's gt_hit_cone skips the kernel for a ray whose line passes far
 * from the cone; its answers must be the full kernel's, hit for hit and t
 * for t. The rays: those of test_cone, and rays grazing the cone's
 * reach, aimed at a point -8 to +40 units outside the cone's surface
 * (between and beyond the rims), where the skip's margin is decided. */
static void graze_ray(const gt_surface *s, gt_ray *r) {
  double B[3], H[3], W[3], E1[3], E2[3], tmp[3] = {1, 0, 0}, v[3];
  for (int a = 0; a < 3; a++) {
    B[a] = s->center[a];
    H[a] = (double)gt_cone_apex(s, a) - B[a];
    W[a] = H[a];
  }
  unit3d(W);
  if (fabs(W[0]) > 0.6) {
    tmp[0] = 0;
    tmp[1] = 1;
  }
  cross3d(W, tmp, E1);
  unit3d(E1);
  cross3d(W, E1, E2);
  double f = gt_test_uniform(-0.05, 1.05), g = gt_test_uniform(0, 6.283185307179586);
  double rr = s->radius + ((double)gt_cone_apex_radius(s) - s->radius) * f;
  double rk = rr + gt_test_uniform(-8, 40);
  gt_coord o[3];
  gt_dirc d[3];
  rand_origin(o);
  for (int a = 0; a < 3; a++)
    v[a] = B[a] + f * H[a] + rk * (cos(g) * E1[a] + sin(g) * E2[a]) - o[a];
  if (len3d(v) < 1)
    v[0] += 1;
  unit3d(v);
  dir_round(v, d);
  if (d[0] == 0 && d[1] == 0 && d[2] == 0)
    d[2] = 1;
  ray_init(r, o, d);
}

static void test_cone_reach(void) {
  long cases = 0, hits = 0, grazing_hits = 0, bad = 0;
  for (long i = 0; i < 1000000; i++) {
    gt_surface s;
    gt_ray r;
    rand_cone(&s);
    int graze = i & 1;
    if (graze)
      graze_ray(&s, &r);
    else
      cone_ray(&s, &r);
    gt_tval tmin = rnd(4) ? GT_T_EPS : (gt_tval)rnd(70000);
    gt_tval t = -1, tf = -1, tc = -1;
    gt_cone_frame f;
    gt_cone_frame_of(&s, &f);
    int h = gt_hit_cone(&r, &s, tmin, &t), hf = gt_hit_cone_full(&r, &s, tmin, &tf);
    int hc = gt_hit_cone_framed(&r, &s, &f, tmin, &tc);
    cases++;
    hits += hf;
    grazing_hits += hf && graze;
    if (h != hf || (hf && t != tf) || hc != hf || (hf && tc != tf)) {
      if (!bad++)
        GT_CHECK(0,
                 "cone (%u %u %u r %u, apex %u %u %u r %u), ray %u %u %u dir %d %d %d: %d t %ld, "
                 "from its frame %d t %ld, full kernel %d t %ld",
                 s.center[0], s.center[1], s.center[2], s.radius, gt_cone_apex(&s, 0),
                 gt_cone_apex(&s, 1), gt_cone_apex(&s, 2), gt_cone_apex_radius(&s), r.origin[0],
                 r.origin[1], r.origin[2], r.dir[0], r.dir[1], r.dir[2], h, (long)t, hc, (long)tc,
                 hf, (long)tf);
    }
  }
  fprintf(stderr, "test_geom: cone reach: %ld cases, %ld hits (%ld grazing), %ld differ\n", cases,
          hits, grazing_hits, bad);
  GT_CHECK(bad == 0, "%ld cases differ from the full kernel", bad);
  GT_CHECK(hits > cases / 10 && grazing_hits > cases / 100, "too few hits (%ld, %ld grazing)", hits,
           grazing_hits);
}
#endif

/* gt_hit_polygon's range test (the host decides it by multiplies before
 * dividing) against its definition: trunc((offset - n.o) 2^14 / n.d) in
 * (tmin, GT_T_MAX], *t set only then, the fan test on the point there; on
 * planes placed so that t falls on either side of tmin and of GT_T_MAX, in
 * front of the ray and behind it, for several tmin. */
/* A random polygon and ray, and the plane's N.d and N.o, exactly (its
 * offset is the caller's, to put the plane where the test wants it). */
static void rand_poly_ray(test_poly *P, gt_ray *r, int64_t *den, int64_t *no) {
  gt_coord o[3];
  gt_dirc d[3];
  rand_poly(P);
  rand_origin(o);
  rand_dir(d);
  ray_init(r, o, d);
  *den = *no = 0;
  for (int a = 0; a < 3; a++) {
    *den += (int64_t)P->s.normal[a] * d[a];
    *no += (int64_t)P->s.normal[a] * o[a];
  }
}

static void test_polygon_t_range(void) {
  long cases = 0, in_range = 0, edges = 0, bad = 0;
  for (long i = 0; i < 400000; i++) {
    test_poly P;
    gt_ray r;
    int64_t den, no;
    rand_poly_ray(&P, &r, &den, &no);
    gt_surface *s = &P.s;
    const gt_coord *o = r.origin;
    const gt_dirc *d = r.dir;
    gt_tval tmin = rnd(3) ? GT_T_EPS : rnd(2) ? 0 : (gt_tval)rnd(70000);
    int64_t want_t = rnd(4) == 0   ? rnd_range(-3000000, 3000000)
                     : rnd(2) == 0 ? (int64_t)tmin + rnd_range(-2, 2)
                                   : (int64_t)GT_T_MAX + rnd_range(-2, 2);
    int64_t off = no + want_t * den / 16384 + rnd_range(-3, 3);
    if (off < INT32_MIN || off > INT32_MAX)
      continue;
    s->offset = (int32_t)off;
    gt_tval t = -7, want = -7;
    int hit = gt_hit_polygon(&r, s, tmin, &t), want_hit = 0;
    if (den != 0) {
      int64_t tt = ((s->offset - no) * 16384) / den;
      edges += tt == tmin || tt == tmin + 1 || tt == GT_T_MAX || tt == GT_T_MAX + 1;
      if (tt > tmin && tt <= GT_T_MAX) {
        gt_pos p[3];
        want = (gt_tval)tt;
        gt_point_at(&r, want, p);
        uint16_t pu = (uint16_t)(p[s->axis_u] < 0       ? 0
                                 : p[s->axis_u] > 65535 ? 65535
                                                        : p[s->axis_u]);
        uint16_t pv = (uint16_t)(p[s->axis_v] < 0       ? 0
                                 : p[s->axis_v] > 65535 ? 65535
                                                        : p[s->axis_v]);
        want_hit = gt_fan_contains((const uint16_t(*)[3])s->verts, s->nverts, s->axis_u, s->axis_v,
                                   pu, pv);
        in_range++;
      }
    }
    cases++;
    if ((hit != want_hit || t != want) && !bad++)
      GT_CHECK(
          0, "ray %u %u %u dir %d %d %d, n %d %d %d offset %ld, tmin %ld: %d t %ld, want %d t %ld",
          o[0], o[1], o[2], d[0], d[1], d[2], s->normal[0], s->normal[1], s->normal[2],
          (long)s->offset, (long)tmin, hit, (long)t, want_hit, (long)want);
  }
  fprintf(stderr,
          "test_geom: polygon t range: %ld cases, %ld in range, %ld at a bound of it, %ld differ\n",
          cases, in_range, edges, bad);
  GT_CHECK(bad == 0, "%ld cases differ from the definition", bad);
  GT_CHECK(in_range > cases / 10 && edges > cases / 20,
           "too few cases in range (%ld) or at its bounds (%ld)", in_range, edges);
}

/* The kernels with the search's bound (gt_hit_*_within, which the node
 * calls with the nearest hit so far, the volume's exit or the light)
 * against the kernels without one: a hit exactly when the unbounded
 * kernel's hit has t <= tmax, at the same t; with tmax drawn about that t
 * (either side of it by up to 2), anywhere below GT_T_MAX, and at it. */
static void test_hit_within(void) {
  long cases = 0, hits = 0, cut = 0, at_edge = 0, bad = 0;
  for (long i = 0; i < 400000; i++) {
    gt_surface sph;
    test_poly P;
    gt_ray r;
    const gt_surface *s;
    if (i & 1) {
      rand_sphere(&sph);
      sphere_ray(&sph, &r);
      s = &sph;
    } else {
      int64_t den, no;
      rand_poly_ray(&P, &r, &den, &no);
      int64_t off = no + (int64_t)rnd_range(-20000, 200000) * den / 16384;
      if (off < INT32_MIN || off > INT32_MAX)
        continue;
      P.s.offset = (int32_t)off;
      s = &P.s;
    }
    gt_tval t0 = 0, t1 = 0;
    int h0 = gt_hit_surface(&r, s, GT_T_EPS, &t0);
    gt_tval tmax = rnd(3) == 0    ? GT_T_MAX
                   : rnd(2) && h0 ? t0 + rnd_range(-2, 2)
                                  : (gt_tval)rnd(GT_T_MAX);
    if (tmax > GT_T_MAX)
      tmax = GT_T_MAX;
    int h1 = gt_hit_surface_within(&r, s, GT_T_EPS, tmax, &t1), want = h0 && t0 <= tmax;
    cases++;
    hits += want;
    cut += h0 && !want;
    at_edge += h0 && (t0 == tmax || t0 == tmax + 1);
    if ((h1 != want || (want && t1 != t0)) && !bad++)
      GT_CHECK(0, "%s, ray %u %u %u dir %d %d %d, tmax %ld: %d t %ld, unbounded %d t %ld",
               s->kind == GT_SURF_SPHERE ? "sphere" : "polygon", r.origin[0], r.origin[1],
               r.origin[2], r.dir[0], r.dir[1], r.dir[2], (long)tmax, h1, (long)t1, h0, (long)t0);
  }
  fprintf(stderr,
          "test_geom: hit within a bound: %ld cases, %ld hits, %ld cut off, %ld at the "
          "bound, %ld differ\n",
          cases, hits, cut, at_edge, bad);
  GT_CHECK(bad == 0, "%ld cases differ from the unbounded kernel", bad);
  GT_CHECK(hits > cases / 20 && cut > cases / 20 && at_edge > cases / 50,
           "too few hits (%ld), cut-offs (%ld) or cases at the bound (%ld)", hits, cut, at_edge);
}

#if GT_BOX_FAST
/* The host's polygon-box test (gt_polygon_box_overlap) against the
 * 68000's (gt_polygon_box_overlap_portable), which the octree's lists
 * depend on answer for answer: on lattice polygons and boxes, where
 * vertices on the box, edges through its corners and projections that
 * just touch are common, and on large spread-out ones. */
static void test_box_overlap_forms(void) {
  long cases = 0, met = 0, differ = 0;
  static gt_coord verts[6][3];
  for (long i = 0; i < 2000000; i++) {
    int lattice = i % 4 != 0;
    int32_t span = lattice ? 12 : 65535, scale = lattice ? (int32_t)(1 + rnd(3000)) : 1;
    gt_pos lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
      int32_t x = rnd_range(0, span), y = rnd_range(0, span);
      lo[a] = (x < y ? x : y) * scale - (lattice ? 0 : GT_STORE_MARGIN);
      hi[a] = (x < y ? y : x) * scale;
    }
    int n = rnd(4) ? 3 : 4 + (int)rnd(3);
    for (int k = 0; k < n; k++)
      for (int a = 0; a < 3; a++) {
        int32_t v = rnd_range(0, span) * scale;
        verts[k][a] = (gt_coord)(v > 65535 ? 65535 : v);
      }
    gt_surface s;
    memset(&s, 0, sizeof s);
    s.kind = GT_SURF_POLYGON;
    s.nverts = (uint8_t)n;
    s.verts = verts;
    int got = gt_polygon_box_overlap(&s, lo, hi),
        want = gt_polygon_box_overlap_portable(&s, lo, hi);
    cases++;
    met += want;
    if (got != want && !differ++)
      GT_CHECK(0,
               "polygon of %d (%u %u %u, %u %u %u, %u %u %u), box %ld..%ld %ld..%ld %ld..%ld: %d, "
               "the 68000's form %d",
               n, verts[0][0], verts[0][1], verts[0][2], verts[1][0], verts[1][1], verts[1][2],
               verts[2][0], verts[2][1], verts[2][2], (long)lo[0], (long)hi[0], (long)lo[1],
               (long)hi[1], (long)lo[2], (long)hi[2], got, want);
  }
  fprintf(stderr, "test_geom: box overlap forms: %ld cases, %ld meet, %ld differ\n", cases, met,
          differ);
  GT_CHECK(differ == 0, "%ld cases differ from the 68000's form", differ);
  GT_CHECK(met > cases / 10 && met < cases - cases / 10, "one answer only (%ld of %ld meet)", met,
           cases);
}
#endif

#if GT_OPT_OCTREE
/* ------------------------------------------------------------ octree walk */

/* The leaf walk (gt_oct_walk_start/next: on the host a fused form that
 * multiplies by reciprocals and climbs the path only along the axes the
 * ray leaves through) against its definition: the leaf holding the point
 * at each exit, found from the root (gt_oct_leaf), with gt_box_exit and
 * gt_point_at; the same leaves, times and stall, step for step. Trees over
 * random spheres in the whole cube (a 1x1 array's node) and in volumes of
 * other array shapes; walks that end at the volume's exit, at a limit, or
 * run on past the volume (clamped points, then a stall). */
#define WALK_SURFS 400
static gt_surface walk_surf[WALK_SURFS];
static uint8_t walk_mem[1u << 22];

static const gt_surface *walk_get(void *ctx, uint32_t i, gt_surface *buf) {
  (void)ctx;
  (void)buf;
  return &walk_surf[i];
}

static void test_oct_walk(void) {
  long walks = 0, steps = 0, beyond = 0, stalls = 0, bad = 0, pow2 = 0, left = 0;
  for (int tree = 0; tree < 41; tree++) {
    gt_pos lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
      unsigned n = tree % 4 == 0 ? 1 : 1 + rnd(10), k = rnd(n);
      lo[a] = gt_cell_lo(k, n);
      hi[a] = gt_cell_lo(k + 1, n);
    }
    gt_octree t;
    if (tree == 40) { /* made by hand: the cube's root split on two axes only (build never does) */
      gt_oct_cell *c = (gt_oct_cell *)(void *)walk_mem;
      memset(c, 0, 5 * sizeof *c);
      c[0].first = sizeof *c;
      c[0].mask = 3;
      t.base = walk_mem;
      for (int a = 0; a < 3; a++) {
        t.lo[a] = lo[a] = 0;
        t.hi[a] = hi[a] = 65536;
      }
      goto walk;
    }
    uint32_t ns = 20 + rnd(WALK_SURFS - 20);
    for (uint32_t i = 0; i < ns; i++) {
      gt_surface *s = &walk_surf[i];
      memset(s, 0, sizeof *s);
      s->kind = GT_SURF_SPHERE;
      s->id = i;
      for (int a = 0; a < 3; a++)
        s->center[a] =
            (gt_coord)rnd_range(lo[a] < 500 ? 0 : lo[a] - 500, hi[a] > 65035 ? 65535 : hi[a] + 500);
      s->radius = (gt_coord)(30 + rnd(rnd(4) ? 800 : 6000));
    }
    GT_CHECK(gt_oct_build(&t, walk_mem, sizeof walk_mem, walk_get, 0, ns, lo, hi, GT_OCT_DEPTH) ==
                 GT_OK,
             "tree %d does not fit", tree);
  walk:
    for (int i = 0; i < 4000; i++) {
      gt_coord o[3];
      gt_dirc d[3];
      gt_ray r;
      for (int a = 0; a < 3; a++)
        o[a] = (gt_coord)rnd_range(lo[a], hi[a] - 1);
      rand_dir(d);
      if (rnd(8) == 0)
        d[rnd(3)] = 0;
      ray_init(&r, o, d);
      gt_tval t0 = rnd(4) ? 0 : (gt_tval)rnd(3000), texit = gt_box_exit(&r, lo, hi);
      gt_pos p[3];
      gt_point_at(&r, t0, p);
      int inside = 1;
      for (int a = 0; a < 3; a++)
        inside &= p[a] >= lo[a] && p[a] < hi[a];
      if (!inside || t0 >= texit)
        continue;
      int past = rnd(4) == 0; /* on past the volume's exit */
      if (past)
        texit = 0x7FFFFFFF;
      gt_tval limit = rnd(4) == 0 ? t0 + (gt_tval)rnd(40000) : texit;
      gt_oct_walk w;
      gt_oct_walk_start(&t, t0, p, &w);
#if GT_OCT_FAST_WALK
      pow2 += w.cube_sh != 0;
#endif
      gt_pos blo[3], bhi[3];
      const gt_oct_cell *leaf = gt_oct_leaf(&t, p, blo, bhi);
      gt_tval tr = t0;
      int ok = 1, more = 1, n = 0;
      walks++;
      while (ok && more && n++ < 100000) {
        ok = w.leaf == leaf && w.t == tr;
        for (int a = 0; a < 3; a++)
          ok &= w.lo[a] == blo[a] && w.hi[a] == bhi[a];
        gt_tval tout = gt_box_exit(&r, blo, bhi);
        int stall = tout <= tr, go = !stall && tout < texit && tout <= limit;
        more = gt_oct_walk_next(&t, &r, texit, limit, &w);
        ok &= more == go && w.stalled == stall;
        if (go) {
          gt_point_at(&r, tout, p);
          for (int a = 0; a < 3; a++)
            beyond += p[a] < lo[a] || p[a] >= hi[a];
          leaf = gt_oct_leaf(&t, p, blo, bhi);
          tr = tout;
          steps++;
        }
        stalls += stall;
      }
#if GT_OCT_FAST_WALK
      left += tree == 40 && w.cube_sh == 0;
#endif
      if (!ok && !bad++)
        GT_CHECK(0, "tree %d: ray %u %u %u dir %d %d %d from t %ld: step %d differs", tree, o[0],
                 o[1], o[2], d[0], d[1], d[2], (long)t0, n);
    }
  }
  fprintf(stderr,
          "test_geom: octree walk: %ld walks (%ld in cubes of side 2^n), %ld steps (%ld points "
          "past the volume), %ld stalls, %ld differ\n",
          walks, pow2, steps, beyond, stalls, bad);
  GT_CHECK(bad == 0, "%ld walks differ from the definition", bad);
#if GT_OCT_FAST_WALK
  GT_CHECK(pow2 > walks / 5 && pow2 < walks - walks / 5, "%ld of %ld walks in cubes of side 2^n",
           pow2, walks);
  GT_CHECK(left > 1000, "%ld walks left the cube's form", left);
#endif
  GT_CHECK(walks > 50000 && steps > 4 * walks && beyond > 1000 && stalls > 1000,
           "too little walked (%ld walks, %ld steps, %ld past, %ld stalls)", walks, steps, beyond,
           stalls);
}
#endif

/* --------------------------------------------- distance_to, direction_to */

/* max over components of |d - 2^14 v/|v|| in LSB */
static double dir_err_lsb(const gt_dirc d[3], const double v[3]) {
  double l = len3d(v), e = 0;
  for (int a = 0; a < 3; a++) {
    double x = fabs(d[a] - 16384.0 * v[a] / l);
    if (x > e)
      e = x;
  }
  return e;
}

/* gt_fx_unit (docs/fixed-point.md 6.1), per component in LSB: 0.4331 from
 * rounding v to 16-bit magnitudes (an angle of at most (sqrt(3)/2) /
 * 2^15), 0.50004 from the rounded length, 0.50004 from the division's
 * rounding; as a vector, |d - 2^14 D| <= 0.4331 + 0.50004 + sqrt(3)
 * 0.50004 */
#define NORM_BOUND 1.4333
#define NORM_VEC 1.7994

static void test_distance_direction(void) {
  const long N = 300000;
  double max_de = 0, max_dir = 0;
  long bad = 0;
  char why[300] = "";
  for (long i = 0; i < N; i++) {
    gt_coord o[3];
    gt_wpos q[3];
    rand_origin(o);
    unsigned kind = rnd(4);
    for (int a = 0; a < 3; a++) {
      if (kind == 0)
        q[a] = (gt_wpos)rnd(65536);
      else if (kind == 1)
        q[a] = o[a] + rnd_range(-3, 3);
      else if (kind == 2)
        q[a] = rnd_range(-(1 << 29) + 1, (1 << 29) - 1) * 2 + (gt_wpos)rnd(2);
      else
        q[a] = rnd_range(-(1 << 20), 1 << 20);
    }
    if (rnd(50) == 0)
      for (int a = 0; a < 3; a++)
        q[a] = o[a];
    int64_t sq = 0;
    double v[3];
    for (int a = 0; a < 3; a++) {
      int64_t x = (int64_t)q[a] - o[a];
      sq += x * x;
      v[a] = (double)x;
    }
    gt_tval dist = gt_distance_to(o, q);
    unsigned __int128 lo = (unsigned __int128)(uint64_t)dist * (uint64_t)dist,
                      hi = (unsigned __int128)((uint64_t)dist + 1) * ((uint64_t)dist + 1);
    if (!(lo <= (unsigned __int128)sq && (unsigned __int128)sq < hi) && !bad++)
      snprintf(why, sizeof why, "distance %ld is not floor(sqrt(%lld))", (long)dist, (long long)sq);
    double de = sqrt((double)sq) - dist;
    if (de > max_de)
      max_de = de;
    gt_dirc d[3];
    int ok = gt_direction_to(o, q, d);
    if (ok != (sq != 0) && !bad++)
      snprintf(why, sizeof why, "direction_to returned %d for |q - o|^2 = %lld", ok, (long long)sq);
    if (ok && sq) {
      double e = dir_err_lsb(d, v);
      if (e > max_dir)
        max_dir = e;
      if (e > NORM_BOUND && !bad++)
        snprintf(why, sizeof why,
                 "direction error %.5f LSB: o=(%u,%u,%u) q=(%ld,%ld,%ld) d=(%d,%d,%d)", e, o[0],
                 o[1], o[2], (long)q[0], (long)q[1], (long)q[2], d[0], d[1], d[2]);
    }
  }
  fprintf(stderr,
          "test_geom: distance_to: %ld cases, always floor(sqrt) exactly, max (exact - "
          "result) %.6f units (bound < 1); direction_to: max component error %.5f LSB "
          "(bound %.4f)\n",
          N, max_de, max_dir, NORM_BOUND);
  GT_CHECK(bad == 0, "%s", why);
}

/* ------------------------------------------------------------- eye rays */

/* slab test of the ray e + t D against the box [lo, hi]^3 (double) */
static int slab(const double e[3], const double D[3], double lo, double hi, double *tin,
                int *axis) {
  double t0 = 0, t1 = HUGE_VAL;
  *axis = -1;
  for (int a = 0; a < 3; a++) {
    if (D[a] == 0) {
      if (e[a] < lo || e[a] > hi)
        return 0;
      continue;
    }
    double ta = (lo - e[a]) / D[a], tb = (hi - e[a]) / D[a];
    if (ta > tb) {
      double x = ta;
      ta = tb;
      tb = x;
    }
    if (ta > t0) {
      t0 = ta;
      *axis = a;
    }
    if (tb < t1)
      t1 = tb;
  }
  *tin = t0;
  return t0 < t1;
}

/* edge: aim the centre pixel (odd width and height) within 2 units of a
 * random point on an edge of the cube, to exercise rays that clip it */
static void rand_camera(gt_camera *c, int inside, int edge) {
  memset(c, 0, sizeof *c);
  double e[3], f[3], right[3], down[3], tmp[3];
  for (;;) {
    int in = 1;
    for (int a = 0; a < 3; a++) {
      if (inside)
        e[a] = rnd(65536);
      else if (rnd(6) == 0)
        e[a] = rnd_range(-(1 << 28), 1 << 28);
      else
        e[a] = rnd_range(-3 * 65536, 4 * 65536);
      if (e[a] < 0 || e[a] > 65535)
        in = 0;
    }
    if (in == inside)
      break;
  }
  if (edge) {
    double q[3];
    int k = (int)rnd(3);
    for (int a = 0; a < 3; a++)
      q[a] =
          (a == k ? gt_test_uniform(0, 65536) : (rnd(2) ? 65536.0 : 0.0)) + gt_test_uniform(-2, 2);
    for (int a = 0; a < 3; a++)
      f[a] = q[a] - e[a];
    unit3d(f);
  } else if (inside || rnd(4) == 0) {
    rand_unit(f);
  } else {
    for (int a = 0; a < 3; a++)
      f[a] = rnd(65536) - e[a];
    unit3d(f);
  }
  rand_unit(tmp);
  cross3d(f, tmp, right);
  unit3d(right);
  cross3d(f, right, down);
  c->width = (uint16_t)(1 + rnd(4096));
  c->height = (uint16_t)(1 + rnd(4096));
  if (edge) {
    c->width |= 1;
    c->height |= 1;
  }
  double th = tan(gt_test_uniform(2.5, 70) * 3.14159265358979 / 180); /* tan(fov/2) */
  if (!inside) { /* image about as wide as the cube seen from the eye */
    double l = 0;
    for (int a = 0; a < 3; a++)
      l += (e[a] - 32768) * (e[a] - 32768);
    th = gt_test_uniform(0.1, 1.5) * 56756 / sqrt(l);
    th = th < 0.0087 ? 0.0087 : th > 3.7 ? 3.7 : th;
  }
  double half = 268435456.0 * th / c->width;
  for (int a = 0; a < 3; a++) {
    c->eye[a] = (gt_wpos)e[a];
    c->forward[a] = (gt_cam)lround(268435456.0 * f[a]);
    c->right[a] = (gt_cam)lround(half * right[a]);
    c->down[a] = (gt_cam)lround(half * down[a]);
  }
}

#define EYE_ANGLE                                                                                  \
  (1.2993 /                                                                                        \
   16382.0) /* rad: the length's error is radial, so 0.4331 + sqrt(3) 0.50004 LSB over |d| */

static int64_t ceil_div(int64_t a, int64_t b) {
  return -floor_div(-a, b);
} /* b > 0 */

/* The exact integer contract of an eye ray from outside the cube: it enters
 * iff some integer t >= 0 puts eye + floor(t*d/2^14) in [0, 65535]^3, and
 * its origin is that point at the smallest such t. Per axis the t with the
 * coordinate in range form an interval [lo, hi] (the floor is monotone). */
static int eye_entry_exact(const gt_wpos e[3], const gt_dirc d[3], gt_coord o[3]) {
  int64_t lo = 0, hi = INT64_MAX;
  for (int a = 0; a < 3; a++) {
    int64_t x = e[a], l, h;
    if (d[a] == 0) {
      if (x < 0 || x > 65535)
        return 0;
      continue;
    }
    if (d[a] > 0) {
      l = ceil_div(-x * 16384, d[a]);
      h = ceil_div((65536 - x) * 16384, d[a]) - 1;
    } else {
      l = floor_div((x - 65536) * 16384, -d[a]) + 1;
      h = floor_div(x * 16384, -d[a]);
    }
    if (l > lo)
      lo = l;
    if (h < hi)
      hi = h;
  }
  if (lo > hi)
    return 0;
  for (int a = 0; a < 3; a++)
    o[a] = (gt_coord)(e[a] + floor_div(lo * d[a], 16384));
  return 1;
}

static void test_eye_ray(void) {
  const long N = 300000;
  long cases = 0, inside = 0, hits = 0, misses = 0, skipped = 0, bad = 0, inexact = 0,
       edge_cases = 0, edge_hits = 0;
  double max_comp = 0, max_angle = 0, max_entry_q = 0, max_entry = 0, max_entry_steep = 0,
         max_entry_near = 0, max_ratio = 0;
  char why[400] = "";
  for (long i = 0; i < N; i++) {
    gt_camera c;
    int in = rnd(5) == 0, edge = !in && rnd(5) == 0;
    rand_camera(&c, in, edge);
    unsigned pi = rnd(c.width), pj = rnd(c.height);
    if (edge) {
      pi = (c.width - 1u) / 2;
      pj = (c.height - 1u) / 2;
    }
    gt_ray r;
    memset(&r, 0, sizeof r);
    int hit = gt_eye_ray(&c, pi, pj, &r);
    cases++;
    double v[3], D[3], Dq[3], e[3];
    double ki = 2.0 * pi + 1 - c.width, kj = 2.0 * pj + 1 - c.height;
    for (int a = 0; a < 3; a++) {
      v[a] = (double)c.forward[a] + ki * c.right[a] + kj * c.down[a];
      e[a] = c.eye[a];
    }
    for (int a = 0; a < 3; a++)
      D[a] = v[a] / len3d(v);
    dir_unit(r.dir, Dq);
    double comp = dir_err_lsb(r.dir, v);
    double ang =
        2 *
        asin(fmin(1, 0.5 * sqrt((Dq[0] - D[0]) * (Dq[0] - D[0]) + (Dq[1] - D[1]) * (Dq[1] - D[1]) +
                                (Dq[2] - D[2]) * (Dq[2] - D[2]))));
    if (comp > max_comp)
      max_comp = comp;
    if (ang > max_angle)
      max_angle = ang;
    if ((comp > NORM_BOUND || ang > EYE_ANGLE) && !bad++)
      snprintf(why, sizeof why, "direction error %.4f LSB, %.3g rad", comp, ang);
    if (in) {
      inside++;
      if ((!hit || r.origin[0] != c.eye[0] || r.origin[1] != c.eye[1] || r.origin[2] != c.eye[2]) &&
          !bad++)
        snprintf(why, sizeof why, "eye inside: hit %d origin (%u,%u,%u)", hit, r.origin[0],
                 r.origin[1], r.origin[2]);
      continue;
    }
    /* the exact integer contract on the stored direction */
    gt_coord ox[3];
    int hx = eye_entry_exact(c.eye, r.dir, ox);
    if (hx != hit ||
        (hit && (ox[0] != r.origin[0] || ox[1] != r.origin[1] || ox[2] != r.origin[2]))) {
      if (!inexact++)
        snprintf(why, sizeof why,
                 "not the exact integer entry: hit %d (%u,%u,%u), want %d (%u,%u,%u): eye "
                 "(%ld,%ld,%ld) d=(%d,%d,%d)",
                 hit, r.origin[0], r.origin[1], r.origin[2], hx, ox[0], ox[1], ox[2],
                 (long)c.eye[0], (long)c.eye[1], (long)c.eye[2], r.dir[0], r.dir[1], r.dir[2]);
    }
    if (edge) { /* clipping rays: only the exact contract applies */
      edge_cases++;
      edge_hits += hit;
      continue;
    }
    /* exact entry of the stored direction, in reals: per axis within 2 units */
    double tq, td;
    int aq, ad;
    int hq_in = slab(e, Dq, 2, 65534, &tq, &aq);
    int hq_out = slab(e, Dq, -2, 65538, &tq, &aq);
    double el = 0;
    for (int a = 0; a < 3; a++)
      el = fmax(el, fabs(e[a] - 32768));
    double m = 2 + 1.01 * EYE_ANGLE * (sqrt(3.0) * el + 56756);
    int hd_in = slab(e, D, m, 65536 - m, &td, &ad);
    int hd_out = slab(e, D, -m, 65536 + m, &td, &ad);
    if (hq_in != hq_out) { /* within 2 units of an edge of the cube (same dir) */
      skipped++;
      continue;
    }
    if (hit != hq_in && !bad++)
      snprintf(why, sizeof why, "stored dir: hit %d, want %d: eye (%ld,%ld,%ld) d=(%d,%d,%d)", hit,
               hq_in, (long)c.eye[0], (long)c.eye[1], (long)c.eye[2], r.dir[0], r.dir[1], r.dir[2]);
    if (hd_in == hd_out && hit != hd_in && !bad++)
      snprintf(why, sizeof why, "exact dir: hit %d, want %d", hit, hd_in);
    if (!hit) {
      misses++;
      continue;
    }
    hits++;
    slab(e, Dq, 0, 65536, &tq, &aq);
    double eq = 0;
    for (int a = 0; a < 3; a++)
      eq = fmax(eq, fabs(r.origin[a] - (e[a] + tq * Dq[a])));
    if (eq > max_entry_q)
      max_entry_q = eq;
    if (eq > 2 && !bad++)
      snprintf(why, sizeof why, "entry %.2f units from the stored direction's", eq);
    if (!slab(e, D, 0, 65536, &td, &ad) || ad != aq || ad < 0)
      continue; /* entry face differs: near an edge */
    double ed = 0;
    for (int a = 0; a < 3; a++)
      ed = fmax(ed, fabs(r.origin[a] - (e[a] + td * D[a])));
    double cosi = fabs(D[ad]);
    double bd = 2 + 1.05 * td * EYE_ANGLE * (1 + 1 / cosi);
    if (ed > max_entry)
      max_entry = ed;
    if (cosi >= 0.5 && ed > max_entry_steep)
      max_entry_steep = ed;
    if (cosi >= 0.5 && td <= 4 * 65536.0 && ed > max_entry_near)
      max_entry_near = ed;
    if (ed / bd > max_ratio)
      max_ratio = ed / bd;
    if (ed > bd && !bad++)
      snprintf(why, sizeof why, "entry %.2f units from exact (bound %.2f)", ed, bd);
  }
  fprintf(stderr,
          "test_geom: eye_ray: %ld cameras (%ld eyes inside), %ld hits, %ld misses, %ld "
          "within 2 units of a cube edge; %ld rays aimed at an edge (%ld enter); %ld differ "
          "from the exact integer entry (bound 0); direction: max component error %.5f LSB (bound "
          "%.4f), max angle %.3g rad (bound %.3g); entry point: max %.2f units per axis from "
          "the stored direction's exact entry (bound 2), max %.2f from the exact direction's "
          "(%.2f where |cos| >= 0.5, %.2f where also t <= 4 cube edges; max ratio to 2 + "
          "t*angle*(1+1/cos): %.3f)\n",
          cases, inside, hits, misses, skipped, edge_cases, edge_hits, inexact, max_comp,
          NORM_BOUND, max_angle, EYE_ANGLE, max_entry_q, max_entry, max_entry_steep, max_entry_near,
          max_ratio);
  GT_CHECK(bad == 0 && inexact == 0, "%s", why);
  GT_CHECK(skipped * 100 < cases, "%ld skipped", skipped);
}

/* -------------------------------------------------------------- shading */

/* Per-case error model (docs/fixed-point.md, gt_shade_hit):
 *  N.L, N.V, L.V each carry two unit vectors (NORM_VEC, 1.80 LSB each) and
 *  a >> 14 truncation (1 LSB): 4.6 LSB = 2.81e-4;
 *  R.V = 2 (N.L)(N.V) - L.V: 2 (2.81e-4 + 2.81e-4) + 1 LSB + 2.81e-4 =
 *  1.466e-3. */
#define D_DOT 2.81e-4
#define D_RV 1.466e-3

static long sh_bad;
static char sh_why[400];
static void sh_fail(const char *fmt, double a, double b) {
  if (!sh_bad++)
    snprintf(sh_why, sizeof sh_why, fmt, a, b);
}

static void test_shade(void) {
  const long N = 150000;
  long cases = 0, skip_grazing = 0, lights_cmp = 0, lights_skip = 0, refl = 0, refr = 0, tir = 0,
       refr_skip = 0, amb = 0;
  double max_w = 0, max_w_diffuse = 0, max_w_low = 0, max_w_ratio = 0, max_refl = 0, max_refr = 0,
         max_refr_far = 0, max_refr_ratio = 0, max_sw = 0, max_amb = 0;
  sh_bad = 0;
  for (long i = 0; i < N; i++) {
    /* sphere, a point on it, a ray from a random origin to the point */
    gt_surface s;
    memset(&s, 0, sizeof s);
    s.kind = GT_SURF_SPHERE;
    int rad = rnd_range(300, 20000);
    for (int a = 0; a < 3; a++)
      s.center[a] = (gt_coord)rnd_range(rad + 2, 65533 - rad);
    s.radius = (gt_coord)rad;
    double u[3];
    rand_unit(u);
    gt_pos p[3];
    for (int a = 0; a < 3; a++)
      p[a] = (gt_pos)lround(s.center[a] + rad * u[a]);
    gt_coord o[3];
    int from_inside = rnd(4) == 0;
    double w[3];
    do {
      if (from_inside) {
        double k = gt_test_uniform(0, rad * 0.95), q[3];
        rand_unit(q);
        for (int a = 0; a < 3; a++)
          o[a] = (gt_coord)lround(s.center[a] + k * q[a]);
      } else {
        rand_origin(o);
      }
      for (int a = 0; a < 3; a++)
        w[a] = (double)p[a] - o[a];
    } while (len3d(w) < 50);
    unit3d(w);
    gt_dirc d[3];
    dir_round(w, d);
    gt_ray r;
    ray_init(&r, o, d);
    r.depth = (uint8_t)(1 + rnd(4));
    for (int c = 0; c < 3; c++)
      r.weight[c] = (gt_weight)rnd_range(1, 255);

    gt_material m;
    memset(&m, 0, sizeof m);
    for (int c = 0; c < 3; c++)
      m.color[c] = (gt_coef)rnd(32769);
    m.kd = (gt_coef)rnd(32769);
    m.ks = rnd(4) == 0 ? 0 : (gt_coef)rnd(32769);
    m.t = rnd(3) == 0 ? 0 : (gt_coef)rnd(32769);
    unsigned sk = rnd(8);
    m.shine = (uint16_t)(sk == 0 ? 0 : sk < 5 ? rnd_range(1, 20) : rnd_range(20, 200));
    m.ior = (uint16_t)rnd_range(4096, 4096 * 5 / 2);
    gt_light lights[4];
    memset(lights, 0, sizeof lights); /* point lights */
    unsigned nl = 1 + rnd(4);
    for (unsigned l = 0; l < nl; l++) {
      for (int a = 0; a < 3; a++) {
        lights[l].pos[a] = rnd(2) ? (gt_wpos)rnd(65536) : rnd_range(-(1 << 22), 1 << 22);
        lights[l].color[a] = (gt_coef)rnd(32769);
      }
    }
    gt_scene_params sp;
    memset(&sp, 0, sizeof sp);
    sp.materials = &m;
    sp.lights = lights;
    sp.nlights = nl;
    sp.ambient = (gt_coef)rnd(32769);
    sp.max_depth = 5;
    gt_shade_out out;
    memset(&out, 0, sizeof out);
    gt_shade_hit(&sp, &r, &s, p, &out);
    cases++;

    /* double: the same formulas on the same quantised inputs */
    double n[3], D[3];
    for (int a = 0; a < 3; a++)
      n[a] = (double)p[a] - s.center[a];
    unit3d(n);
    dir_unit(d, D);
    double dn = dot3d(D, n);
    if (fabs(dn) < 1e-3) {
      skip_grazing++;
      continue;
    }
    int entering = dn <= 0;
    if (!entering) {
      for (int a = 0; a < 3; a++)
        n[a] = -n[a];
      dn = -dn;
    }
    double nv = -dn, kd = m.kd / 32768.0, ks = m.ks / 32768.0;
    /* ambient return, Q4.12 */
    for (int c = 0; c < 3; c++) {
      double want = r.weight[c] / 255.0 * m.color[c] / 32768.0 * kd * sp.ambient / 32768.0 * 4096;
      double e = fabs(out.ret.value[c] - want);
      amb++;
      if (e > max_amb)
        max_amb = e;
      if (e > 0.51)
        sh_fail("ambient return off by %.3f (want %.3f)", e, want);
    }
    unsigned nsh = 0;
    while (nsh < out.nrays && out.rays[nsh].kind == GT_RAY_SHADOW)
      nsh++;
    for (unsigned l = 0; l < nl; l++) {
      double L[3];
      for (int a = 0; a < 3; a++)
        L[a] = (double)lights[l].pos[a] - p[a];
      if (len3d(L) == 0)
        continue;
      unit3d(L);
      double ndotl = dot3d(n, L);
      const gt_ray *shr = 0;
      for (unsigned k = 0; k < nsh; k++)
        if (out.rays[k].light == l)
          shr = &out.rays[k];
      if (fabs(ndotl) < 5e-4) {
        lights_skip++;
        continue;
      }
      lights_cmp++;
      if ((ndotl > 0) != (shr != 0)) /* SPD: one per light the surface faces, even if dark */
        sh_fail("shadow ray %s (N.L %.4f)", shr ? 1 : 0, ndotl);
      double diffuse = kd * ndotl, spec = 0, sens = 0;
      double rv = 2 * ndotl * nv + dot3d(L, D);
      if (ndotl > 0 && m.ks && m.shine) {
        if (rv > 0)
          spec = ks * pow(rv > 1 ? 1 : rv, m.shine);
        double x = fmin(1, rv + D_RV);
        if (x > 0) /* |d(x^n)| over the rv error interval, plus pow14's truncations */
          sens = m.shine * pow(x, m.shine - 1) * D_RV + m.shine * 6.2e-5 * pow(x, m.shine / 2.0);
      }
      for (int c = 0; c < 3; c++) {
        double lc = lights[l].color[c] / 32768.0, col = m.color[c] / 32768.0;
        double want = 0;
        if (ndotl > 0) {
          want = r.weight[c] * lc * (col * diffuse + spec);
          if (want > 255)
            want = 255;
        }
        double got = shr ? shr->weight[c] : 0;
        double e = fabs(got - want);
        double bound = 0.6 + r.weight[c] * lc * (col * kd * D_DOT + ks * sens);
        if (e > max_w)
          max_w = e;
        if ((!m.ks || !m.shine) && e > max_w_diffuse)
          max_w_diffuse = e;
        if (m.shine <= 20 && e > max_w_low)
          max_w_low = e;
        if (e / bound > max_w_ratio)
          max_w_ratio = e / bound;
        if (e > bound)
          sh_fail("shadow weight off by %.2f LSB (bound %.2f)", e, bound);
      }
      if (shr) {
        double e = dir_err_lsb(shr->dir, L);
        if (e > NORM_BOUND)
          sh_fail("shadow direction off by %.4f LSB (bound %.4f)", e, NORM_BOUND);
      }
    }
    unsigned idx = nsh;
    double Rf[3];
    for (int a = 0; a < 3; a++)
      Rf[a] = D[a] - 2 * dn * n[a];
    double rbound = NORM_BOUND + 2 * NORM_VEC * (1 + fabs(dn)) + 0.01;
    /* SPD conventions: a reflecting or transmitting surface always spawns
     * one reflected ray (weight w*Ks, plus w*T under total internal
     * reflection), a transmitter also a refracted ray unless TIR, however
     * small the weights (no adaptive cut-off). */
    double ior = m.ior / 4096.0, eta = entering ? 1.0 / ior : ior;
    double cosi = -dn, sin2 = 1 - cosi * cosi, k2 = 1 - eta * eta * sin2;
    if (m.t && fabs(k2) < 3e-3) {
      refr_skip++;
      continue;
    }
    int is_tir = m.t && k2 < 0;
    unsigned want_rays = nsh + (m.ks || m.t ? 1u : 0u) + (m.t && !is_tir ? 1u : 0u);
    if (out.nrays != want_rays) {
      sh_fail("%.0f rays, want %.0f", out.nrays, want_rays);
      continue;
    }
    if (m.ks || m.t) {
      unsigned kr = m.ks + (is_tir ? m.t : 0u), want[3];
      for (int c = 0; c < 3; c++) {
        want[c] = ((unsigned)r.weight[c] * kr + 16384u) >> 15;
        if (want[c] > 255)
          want[c] = 255;
        double ew = fabs(want[c] - fmin(255, r.weight[c] * (kr / 32768.0)));
        if (ew > max_sw)
          max_sw = ew;
      }
      const gt_ray *rr = &out.rays[idx];
      if (rr->kind != GT_RAY_REFLECTED) {
        sh_fail("ray %.0f is not the reflected ray (kind %.0f)", idx, rr->kind);
        continue;
      }
      for (int c = 0; c < 3; c++)
        if (rr->weight[c] != want[c])
          sh_fail("reflected weight %.0f, want %.0f", rr->weight[c], want[c]);
      double e = dir_err_lsb(rr->dir, Rf);
      if (is_tir)
        tir++;
      else
        refl++;
      if (e > max_refl)
        max_refl = e;
      if (e > rbound)
        sh_fail("reflected direction off by %.3f LSB (bound %.3f)", e, rbound);
      idx++;
    }
    if (m.t && !is_tir) {
      unsigned want[3];
      for (int c = 0; c < 3; c++) {
        want[c] = ((unsigned)r.weight[c] * m.t + 16384u) >> 15;
        double ew = fabs(want[c] - r.weight[c] * (m.t / 32768.0));
        if (ew > max_sw)
          max_sw = ew;
      }
      const gt_ray *tr = &out.rays[idx];
      for (int c = 0; c < 3; c++)
        if (tr->weight[c] != want[c])
          sh_fail("refracted weight %.0f, want %.0f", tr->weight[c], want[c]);
      double deta = entering ? 0.5 / 4096 : 0; /* eta = round(2^24/ior) in Q4.12 */
      refr++;
      if (tr->kind != GT_RAY_REFRACTED)
        sh_fail("refraction expected (k = %.4f), kind %.0f", k2, tr->kind);
      double skd = sqrt(k2), coef = eta * cosi - skd, T[3];
      for (int a = 0; a < 3; a++)
        T[a] = eta * D[a] + coef * n[a];
      double e = dir_err_lsb(tr->dir, T);
      double sn = sqrt(sin2);
      double bound = NORM_BOUND + 16384.0 *
                                      ((sn + eta * sin2 / skd) * deta +
                                       (eta + eta * eta * cosi / skd) * 1.67e-4 + 1.23e-4 +
                                       (fabs(coef) + eta) * (NORM_VEC / 16384.0)) /
                                      len3d(T);
      if (e > max_refr)
        max_refr = e;
      if (k2 >= 0.1 && e > max_refr_far)
        max_refr_far = e;
      if (e / bound > max_refr_ratio)
        max_refr_ratio = e / bound;
      if (e > bound)
        sh_fail("refracted direction off by %.3f LSB (bound %.3f)", e, bound);
    }
  }
  fprintf(stderr,
          "test_geom: shade_hit: %ld hits (%ld grazing |d.N| < 1e-3 skipped); ambient return: "
          "max error %.3f Q4.12 LSB (bound 0.51); %ld light samples (%ld with |N.L| < 5e-4 "
          "skipped): max shadow-weight error %.2f u8 LSB (diffuse only %.2f, shine <= 20 "
          "%.2f; max ratio to the per-case bound %.3f); child weights exact round(w*k), max "
          "%.3f LSB from w*k; reflected (TIR merged into it): %ld+%ld, max direction error %.3f "
          "LSB (bound "
          "1.43 + 3.60(1+|d.N|) <= 8.64); refracted: %ld (%ld within 3e-3 of the critical "
          "angle skipped), max direction error %.2f LSB (%.2f where k >= 0.1; max ratio to "
          "the per-case bound %.3f)\n",
          cases, skip_grazing, max_amb, lights_cmp, lights_skip, max_w, max_w_diffuse, max_w_low,
          max_w_ratio, max_sw, refl, tir, max_refl, refr, refr_skip, max_refr, max_refr_far,
          max_refr_ratio);
  GT_CHECK(sh_bad == 0, "%ld violations; first: %s", sh_bad, sh_why);
  GT_CHECK(skip_grazing * 100 < cases && lights_skip * 100 < lights_cmp && refr_skip * 20 < refr,
           "too many skipped");
}

/* ------------------------------------------------- surface-box overlap */

/* Reference for polygon-box overlap by a different method: clip the
 * polygon against the six planes of the box grown by g (Sutherland-Hodgman,
 * double) and see whether anything is left. */
static int clip_overlap(double (*v)[3], int n, const double lo[3], const double hi[3], double g) {
  double a[300][3], b[300][3];
  int na = n;
  memcpy(a, v, (size_t)n * sizeof a[0]);
  for (int ax = 0; ax < 3 && na > 0; ax++) {
    for (int side = 0; side < 2 && na > 0; side++) {
      double lim = side ? hi[ax] + g : lo[ax] - g;
      int nb = 0;
      for (int i = 0; i < na; i++) {
        const double *p = a[i], *q = a[(i + 1) % na];
        double dp = side ? lim - p[ax] : p[ax] - lim, dq = side ? lim - q[ax] : q[ax] - lim;
        if (dp >= 0)
          memcpy(b[nb++], p, sizeof b[0]);
        if ((dp >= 0) != (dq >= 0)) {
          double t = dp / (dp - dq);
          for (int k = 0; k < 3; k++)
            b[nb][k] = p[k] + t * (q[k] - p[k]);
          nb++;
        }
      }
      na = nb;
      memcpy(a, b, (size_t)nb * sizeof a[0]);
    }
  }
  return na > 0;
}

static void test_box_overlap(void) {
  const long N = 400000;
  long tri = 0, convex = 0, touch = 0, in_band = 0, old_kept = 0, new_rejected_old_kept = 0,
       unsound = 0, incomplete = 0, sph = 0, sph_bad = 0;
  char why[300] = "";
  static gt_coord verts[8][3];
  for (long i = 0; i < N; i++) {
    /* a box: a cell of a random array grown by the storage margin */
    unsigned nc = 1 + rnd(12);
    gt_pos lo[3], hi[3];
    double dlo[3], dhi[3], c[3];
    for (int a = 0; a < 3; a++) {
      unsigned k = rnd(nc);
      lo[a] = gt_cell_lo(k, nc) - GT_STORE_MARGIN;
      hi[a] = gt_cell_lo(k + 1, nc) + GT_STORE_MARGIN;
      dlo[a] = lo[a];
      dhi[a] = hi[a];
      c[a] = gt_test_uniform(dlo[a] - 3000, dhi[a] + 3000);
    }
    /* a triangle or a convex polygon (regular, in a random plane) near the box */
    gt_surface s;
    memset(&s, 0, sizeof s);
    s.kind = GT_SURF_POLYGON;
    double size = exp(gt_test_uniform(log(2.0), log(40000.0))), dv[8][3];
    int n = rnd(3) ? 3 : 4 + (int)rnd(5);
    double u[3], w[3], nrm[3];
    rand_unit(nrm);
    rand_unit(u);
    /* u, w: an orthonormal pair in the plane */
    double ud = dot3d(u, nrm);
    for (int a = 0; a < 3; a++)
      u[a] -= ud * nrm[a];
    unit3d(u);
    w[0] = nrm[1] * u[2] - nrm[2] * u[1];
    w[1] = nrm[2] * u[0] - nrm[0] * u[2];
    w[2] = nrm[0] * u[1] - nrm[1] * u[0];
    double ph = gt_test_uniform(0, 6.283185307179586);
    for (int k = 0; k < n; k++) {
      double ang = n == 3 ? gt_test_uniform(0, 6.283185307179586) : ph + 6.283185307179586 * k / n;
      double rr = n == 3 ? size * gt_test_uniform(0.1, 1) : size;
      for (int a = 0; a < 3; a++) {
        double x = c[a] + rr * (cos(ang) * u[a] + sin(ang) * w[a]);
        verts[k][a] = (gt_coord)lround(x < 0 ? 0 : x > 65535 ? 65535 : x);
        dv[k][a] = verts[k][a];
      }
    }
    if (n == 3) { /* random triangle: keep it counter-clockwise-agnostic */
      tri++;
    } else {
      convex++;
    }
    s.nverts = (uint8_t)n;
    s.verts = verts;
    int got = gt_polygon_box_overlap(&s, lo, hi);
    /* the polygon is the union of its fan triangles (each planar, though
     * the rounded vertices of a larger polygon may not be coplanar) */
    int must = 0, may = 0;
    for (int k = 1; k + 1 < n; k++) {
      double ft[3][3];
      memcpy(ft[0], dv[0], sizeof ft[0]);
      memcpy(ft[1], dv[k], sizeof ft[0]);
      memcpy(ft[2], dv[k + 1], sizeof ft[0]);
      must |= clip_overlap(ft, 3, dlo, dhi, -1e-6); /* meets the box itself */
      may |= clip_overlap(ft, 3, dlo, dhi, 1.0);    /* comes within 1 unit */
    }
    if (may && !must)
      in_band++;
    if (must && !got) {
      if (!unsound++)
        snprintf(why, sizeof why, "polygon meeting its box rejected (n=%d, case %ld)", n, i);
    }
    if (!may && got) {
      if (!incomplete++)
        snprintf(why, sizeof why, "polygon more than 1 unit from its box kept (n=%d, case %ld)", n,
                 i);
    }
    touch += must;
    /* the test this replaces: bounding boxes and the corners on both sides of the plane */
    {
      gt_pos mn[3], mx[3];
      gt_surface_bounds(&s, mn, mx);
      int old = 1;
      for (int a = 0; a < 3; a++)
        if (mx[a] < lo[a] || mn[a] > hi[a])
          old = 0;
      if (old) {
        /* the exact Newell plane through the vertices */
        double pn[3] = {0, 0, 0}, off = 0;
        for (int k = 0; k < n; k++) {
          const double *p = dv[k], *q = dv[(k + 1) % n];
          pn[0] += (p[1] - q[1]) * (p[2] + q[2]);
          pn[1] += (p[2] - q[2]) * (p[0] + q[0]);
          pn[2] += (p[0] - q[0]) * (p[1] + q[1]);
        }
        for (int k = 0; k < n; k++)
          off += dot3d(pn, dv[k]) / n;
        int neg = 0, pos = 0;
        for (int k = 0; k < 8; k++) {
          double e = -off;
          for (int a = 0; a < 3; a++)
            e += pn[a] * ((k >> a) & 1 ? dhi[a] : dlo[a]);
          neg |= e <= 0;
          pos |= e >= 0;
        }
        old = neg && pos;
      }
      old_kept += old;
      new_rejected_old_kept += old && !got;
    }

    /* sphere-box: exact distance test, against the double distance */
    gt_surface sp;
    memset(&sp, 0, sizeof sp);
    sp.kind = GT_SURF_SPHERE;
    sp.radius = (gt_coord)rnd_range(1, 20000);
    for (int a = 0; a < 3; a++)
      sp.center[a] = (gt_coord)lround(fmin(65535, fmax(0, c[a])));
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
      double d = sp.center[a] < dlo[a]   ? dlo[a] - sp.center[a]
                 : sp.center[a] > dhi[a] ? sp.center[a] - dhi[a]
                                         : 0;
      d2 += d * d; /* integers below 2^36: exact in double */
    }
    sph++;
    if (gt_sphere_box_overlap(&sp, lo, hi) != (d2 <= (double)sp.radius * sp.radius)) {
      if (!sph_bad++ && !why[0])
        snprintf(why, sizeof why, "sphere-box differs from the exact distance (case %ld)", i);
    }
  }
  fprintf(stderr,
          "test_geom: box overlap: %ld triangles + %ld convex polygons, %ld meet their box, %ld "
          "within 1 unit only (either answer allowed); %ld rejected though meeting the box "
          "(bound 0), %ld kept though more than 1 unit away (bound 0); the old bounding-box + "
          "plane test kept %ld, of which the exact test rejects %ld; spheres: %ld, %ld differ "
          "from the exact distance (bound 0)\n",
          tri, convex, touch, in_band, unsound, incomplete, old_kept, new_rejected_old_kept, sph,
          sph_bad);
  GT_CHECK(unsound == 0 && incomplete == 0 && sph_bad == 0, "%s", why);
  GT_CHECK(touch > N / 10 && new_rejected_old_kept > N / 100, "too few telling cases");
}

#if GT_OPT_FOG && !GT_REFERENCE
/* Perlin's fog (gt_fog_through, docs/fixed-point.md 6.2b) against the
 * double integral: a weight of 255 keeps 255 2^-(density/2^32 * integral of
 * the relative density along the segment), within 3 levels; and what it
 * loses is the fog's light (the background formula over the lost weight). */
static void test_fog(void) {
  enum { N = 200000 };
  int worst = 0, layered = 0, near_level = 0, telling = 0;
  double worst_ratio = 0;
  for (int i = 0; i < N; i++) {
    gt_scene_params sp;
    memset(&sp, 0, sizeof sp);
    gt_fog_rec *f = &sp.fog;
    f->color[0] = 32768, f->color[1] = 16384, f->color[2] = 65535;
    f->density = (uint32_t)rnd_range(1, 0x7FFFFFFF) >> rnd(24);
    if (!f->density)
      f->density = 1;
    double up[3];
    int layer = rnd(3) != 0;
    if (layer) {
      rand_unit(up);
      gt_dirc u[3];
      dir_round(up, u);
      for (int a = 0; a < 3; a++)
        f->up[a] = u[a];
      dir_unit(u, up);
      f->thickness = (uint32_t)rnd_range(2000, (int32_t)GT_FOG_THICKNESS_MAX);
      f->base = rnd_range(-40000, 100000);
    }
    gt_ray r;
    memset(&r, 0, sizeof r);
    r.kind = GT_RAY_REFLECTED;
    for (int a = 0; a < 3; a++)
      r.origin[a] = (gt_coord)rnd(65536);
    rand_dir(r.dir);
    r.weight[0] = r.weight[1] = r.weight[2] = 255;
    int32_t len = rnd_range(1, 110000);
    gt_rlight add[3];
    gt_fog_through(&sp, &r, len, add);
    /* the reference: the relative density along the stored direction */
    double D[3], h0 = 0, du = 0, integral = 0;
    dir_unit(r.dir, D);
    for (int a = 0; a < 3; a++) {
      h0 += (double)r.origin[a] * (layer ? up[a] : 0);
      du += D[a] * (layer ? up[a] : 0);
    }
    h0 -= f->base;
    if (!layer) {
      integral = len;
    } else {
      const int steps = 2000;
      for (int k = 0; k < steps; k++) {
        double x = h0 + du * len * (k + 0.5) / steps;
        integral += (x <= 0 ? 1 : x >= f->thickness ? 0 : 1 - x / f->thickness) * len / steps;
      }
      layered++;
      near_level += fabs(du * len) < 64;
    }
    double k = (double)f->density / 4294967296.0; /* log2 units per array unit */
    double want = 255 * pow(2, -k * integral);
    /* the bound: 1.5 levels of rounding (t in Q8, the weight's), and the
     * fog's equivalent length to within 3 array units and 0.3 % (the
     * heights' floors, F's 1/16 units, the mean density's Q14) */
    double bound = 1.5 + want * 0.6931 * k * (3 + 0.003 * integral);
    double err = fabs(r.weight[0] - want);
    if (err / bound > worst_ratio)
      worst_ratio = err / bound;
    if (err > worst)
      worst = (int)lround(err);
    telling += want > 20 && want < 235;
    if (err > bound) {
      printf("fog case: origin %u %u %u dir %d %d %d up %d %d %d base %d w %u h0 %.2f du %.6f\n",
             r.origin[0], r.origin[1], r.origin[2], r.dir[0], r.dir[1], r.dir[2], f->up[0],
             f->up[1], f->up[2], (int)f->base, (unsigned)f->thickness, h0, du);
    }
    GT_CHECK(err <= bound, "fog: kept %d, want %.2f (bound %.2f; density %u, layer %d, len %d)",
             r.weight[0], want, bound, (unsigned)f->density, layer, (int)len);
    /* k_background of the lost weight: (w c + 1020) / 2040, Q4.12 */
    GT_CHECK(add[0] == ((255u - r.weight[0]) * f->color[0] + 1020u) / 2040u &&
                 add[2] == ((255u - r.weight[2]) * f->color[2] + 1020u) / 2040u,
             "fog: the lost weight's light");
    if (err > bound)
      break;
  }
  GT_CHECK(layered > N / 2 && near_level > 10 && telling > N / 10,
           "too few telling cases (%d layered, %d near level, %d telling)", layered, near_level,
           telling);
  printf("test_fog: %d segments (%d layered, %d near level): worst error %d levels of 255, "
         "worst ratio to the bound %.3f\n",
         N, layered, near_level, worst, worst_ratio);
}
#endif

#if GT_OPT_MOTION
/* A ray from anywhere aimed near point c moved by d (a polygon's centroid
 * where it is at the ray's instant). */
static void rand_ray_at(gt_ray *r, const double c[3], const gt_pos d[3]) {
  gt_coord o[3];
  gt_dirc dir[3];
  double v[3];
  rand_origin(o);
  for (int a = 0; a < 3; a++)
    v[a] = c[a] + d[a] + gt_test_uniform(-2000, 2000) - o[a];
  if (len3d(v) < 1)
    v[0] += 1;
  unit3d(v);
  dir_round(v, dir);
  if (!dir[0] && !dir[1] && !dir[2])
    dir[2] = 1;
  ray_init(r, o, dir);
}

/* Motion blur (gt_surface_at; docs/sampling.md, "Motion blur"): a moving
 * sphere, polygon or cone at instant t is the surface moved by
 * floor(t D / 2^16) on each axis, between its two ends; its box
 * (gt_surface_bounds) holds every place it takes; and a ray against it
 * gives the answer of the ray with its origin moved back against the
 * surface at rest, the same hit and the same t (for the rays whose moved
 * origin and hit points stay in the cube, as in a scene). But for one
 * thing: Berlin's fan test halves coordinates (gt_contain.h), so where a
 * polygon moves an odd number of units along an axis of its projection a
 * point within half a unit of an edge may fall the other way: the same t,
 * a rare other answer (counted; exact for even displacements). */
static void test_motion(void) {
  long cases = 0, compared = 0, hits = 0, bad_move = 0, bad_box = 0, bad_hit = 0, odd = 0,
       odd_other = 0;
  char why[400] = "";
  for (long i = 0; i < 300000; i++) {
    gt_surface rest, moving, at;
    test_poly P;
    gt_coord verts[8][3], end[1][3], vbuf[8][3];
    unsigned kind = (unsigned)rnd(3);
    if (kind == 0) {
      rand_sphere(&rest);
    } else if (kind == 1) {
      rand_poly(&P);
      rest = P.s;
      memcpy(verts, P.v, sizeof P.v);
      rest.verts = verts;
    } else {
      rand_cone(&rest);
    }
    gt_pos mn[3], mx[3], D[3];
    gt_surface_bounds(&rest, mn, mx);
    const gt_coord *ref = gt_surface_ref_point(&rest);
    for (int a = 0; a < 3; a++) { /* the ends inside the cube */
      int32_t lo = -mn[a] > -65535 ? -mn[a] : -65535, hi = 65535 - mx[a];
      D[a] = lo > hi ? 0 : rnd(4) == 0 ? 0 : rnd_range(lo, hi);
    }
    moving = rest;
    moving.flags |= GT_SURF_MOVING;
    gt_coord *slot = kind == 1 ? verts[rest.nverts] : end[0];
    if (kind != 1)
      moving.verts = end;
    for (int a = 0; a < 3; a++)
      slot[a] = (gt_coord)(ref[a] + D[a]);
    unsigned t = rnd(8) == 0 ? (rnd(2) ? 0u : 65535u) : rnd(65536);
    gt_surface_at(&moving, t, &at, vbuf);
    cases++;
    gt_pos d[3], bmn[3], bmx[3], amn[3], amx[3];
    for (int a = 0; a < 3; a++) /* floor(t D / 2^16) */
      d[a] = (gt_pos)(((int64_t)t * D[a] - (D[a] < 0 ? 65535 : 0)) / 65536);
    int ok = at.flags == moving.flags && at.id == rest.id && at.radius == rest.radius;
    for (int a = 0; a < 3; a++) {
      ok &= (gt_pos)gt_surface_ref_point(&at)[a] == ref[a] + d[a];
      if (kind == 2)
        ok &= (gt_pos)gt_cone_apex(&at, a) == (gt_pos)gt_cone_apex(&rest, a) + d[a];
      else if (kind == 1)
        ok &= at.normal[a] == rest.normal[a];
    }
    if (kind == 1) {
      int64_t off = rest.offset;
      for (int a = 0; a < 3; a++)
        off += (int64_t)rest.normal[a] * d[a];
      ok &= at.offset == off;
      for (unsigned k = 0; k < rest.nverts; k++)
        for (int a = 0; a < 3; a++)
          ok &= (gt_pos)at.verts[k][a] == (gt_pos)rest.verts[k][a] + d[a];
    }
    if (!ok && !bad_move++)
      snprintf(why, sizeof why, "kind %u moved wrongly at t %u by (%ld, %ld, %ld)", kind, t,
               (long)d[0], (long)d[1], (long)d[2]);
    gt_surface still = at; /* the moved copy's own box (its flag still says moving) */
    still.flags &= (uint8_t)~GT_SURF_MOVING;
    gt_surface_bounds(&moving, bmn, bmx);
    gt_surface_bounds(&still, amn, amx);
    for (int a = 0; a < 3; a++)
      if ((amn[a] < bmn[a] || amx[a] > bmx[a]) && !bad_box++)
        snprintf(why, sizeof why, "kind %u at t %u outside its swept box on axis %d", kind, t, a);
    gt_ray r, back;
    if (kind == 0)
      sphere_ray(&at, &r);
    else if (kind == 2)
      cone_ray(&at, &r);
    else
      rand_ray_at(&r, P.c, d);
    back = r;
    int in = 1;
    for (int a = 0; a < 3; a++) {
      gt_pos o = (gt_pos)r.origin[a] - d[a];
      in &= o >= 0 && o <= 65535;
      back.origin[a] = (gt_coord)o;
    }
    if (!in)
      continue;
    gt_tval t1 = 0, t2 = 0;
    int h1 = gt_hit_surface(&r, &at, GT_T_EPS, &t1),
        h2 = gt_hit_surface(&back, &rest, GT_T_EPS, &t2);
    if (h1) {
      gt_pos p[3];
      gt_point_at(&r, t1, p);
      for (int a = 0; a < 3; a++)
        in &= p[a] >= 0 && p[a] <= 65535 && p[a] - d[a] >= 0 && p[a] - d[a] <= 65535;
      if (!in)
        continue;
    }
    compared++;
    hits += h1;
    if (kind == 1 && ((d[rest.axis_u] | d[rest.axis_v]) & 1)) { /* the halving's edge case */
      odd++;
      if (h1 != h2 && t1 == t2) {
        odd_other++;
        continue;
      }
    }
    if ((h1 != h2 || (h1 && t1 != t2)) && !bad_hit++)
      snprintf(why, sizeof why, "kind %u: moved %d t %ld, origin moved back %d t %ld", kind, h1,
               (long)t1, h2, (long)t2);
  }
  printf("  motion: %ld moved surfaces, %ld rays compared with the origin moved back (%ld hits); "
         "%ld of %ld rays at polygons moved an odd number of units answered otherwise\n",
         cases, compared, hits, odd_other, odd);
  GT_CHECK(bad_move == 0 && bad_box == 0 && bad_hit == 0,
           "%ld moved wrongly, %ld outside the swept box, %ld other answers: %s", bad_move, bad_box,
           bad_hit, why);
  GT_CHECK(compared > cases / 2 && hits > compared / 10, "%ld compared, %ld hits", compared, hits);
  GT_CHECK(odd > 10000 && odd_other * 1000 < odd, "%ld of %ld odd moves answered otherwise",
           odd_other, odd);
}
#endif

#if GT_OPT_MOTION
/* A moving surface's MOTION record (gt_pack_surface, gt_unpack_surface):
 * packed and unpacked, the same surface with its end point in the slot
 * after its vertices; a record one byte short or long refused as its own
 * record's decoder refuses it; no room for the end point, or a MOTION
 * around a MOTION, refused. */
static void test_motion_records(void) {
  static gt_coord verts[GT_POLY_MAX_VERTS][3], got_verts[GT_POLY_MAX_VERTS][3];
  static uint8_t buf[GT_RECORD_MAX + 64], nest[GT_RECORD_MAX + 64];
  long bad = 0;
  char why[200] = "";
  for (int i = 0; i < 3000; i++) {
    gt_surface s, got;
    test_poly P;
    unsigned kind = (unsigned)(i % 3);
    if (kind == 0) {
      rand_sphere(&s);
    } else if (kind == 1) {
      rand_poly(&P);
      s = P.s;
      memcpy(verts, P.v, sizeof P.v);
      s.verts = verts;
    } else {
      rand_cone(&s);
    }
    s.id = (uint32_t)i;
    s.material = (uint8_t)i;
    if (kind != 1)
      s.verts = verts;
    gt_coord *end = s.verts[gt_surface_motion_slot(&s)];
    for (int a = 0; a < 3; a++)
      end[a] = (gt_coord)rnd(65536);
    s.flags |= GT_SURF_MOVING;
    int n = gt_pack_surface(&s, buf, sizeof buf);
    int rc = n > 0 ? gt_unpack_surface(buf, (size_t)n, &got, got_verts, GT_POLY_MAX_VERTS) : n;
    int ok = rc == GT_OK && buf[0] == 0xCA && got.kind == s.kind && got.flags == s.flags &&
             got.id == s.id && got.material == s.material;
    for (int a = 0; ok && a < 3; a++)
      ok = got.verts[gt_surface_motion_slot(&got)][a] == end[a] &&
           gt_surface_ref_point(&got)[a] == gt_surface_ref_point(&s)[a];
    ok = ok &&
         gt_unpack_surface(buf, (size_t)n - 1, &got, got_verts, GT_POLY_MAX_VERTS) == GT_ESHORT;
    buf[n] = 0;
    ok = ok &&
         gt_unpack_surface(buf, (size_t)n + 1, &got, got_verts, GT_POLY_MAX_VERTS) == GT_EINVAL;
    /* no slot left for the end point: a polygon of nverts in room for nverts, or no room */
    ok = ok &&
         gt_unpack_surface(buf, (size_t)n, &got, got_verts, kind == 1 ? s.nverts : 0) == GT_EINVAL;
    memcpy(nest, buf, GT_MOTION_HEAD_BYTES);
    memcpy(nest + GT_MOTION_HEAD_BYTES, buf, (size_t)n);
    ok = ok && gt_unpack_surface(nest, (size_t)n + GT_MOTION_HEAD_BYTES, &got, got_verts,
                                 GT_POLY_MAX_VERTS) == GT_EINVAL;
    if (!ok && !bad++)
      snprintf(why, sizeof why, "kind %u: pack %d, unpack %d", kind, n, rc);
  }
  GT_CHECK(bad == 0, "%ld records wrong: %s", bad, why);
}
#endif

#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
/* A shadow ray of pixel (px, py), sample s of k x k, at depth d. */
static void sample_ray(gt_ray *r, const gt_coord o[3], unsigned px, unsigned py, unsigned s,
                       unsigned k, unsigned d) {
  gt_dirc up[3] = {0, 0, GT_DIR_ONE};
  ray_init(r, o, up);
  r->kind = GT_RAY_SHADOW;
  r->depth = (uint8_t)d;
  r->px = (uint16_t)(k > 1 ? px * k + s % k : px);
  r->py = (uint16_t)(k > 1 ? py * k + s / k : py);
}

/* gt_light_point's point copied into q (for a point light it returns the
 * light's own position) */
static void light_point(const gt_scene_params *sp, const gt_ray *r, unsigned l, const gt_coord o[3],
                        gt_wpos q[3]) {
  const gt_wpos *p = gt_light_point(sp, r, l, o, q);
  for (int a = 0; a < 3; a++)
    q[a] = p[a];
}

/* Area lights (docs/sampling.md, "Area lights"): a parallelogram's points
 * lie on it, one in each of the k x k strata of a pixel's samples, and
 * average to its centre; a sphere's lie on the disc through its centre
 * facing the point they are seen from, within its radius, uniformly
 * (mean |q - c|^2 = R^2 / 2); a point light's is its position; the same
 * ray gives the same point every time. */
static void test_area_light_points(void) {
  gt_light L[3];
  memset(L, 0, sizeof L);
  int32_t corner[3] = {20000, 30000, 70000}, e0[3] = {8000, 0, 2000}, e1[3] = {0, 6000, -1000};
  for (int a = 0; a < 3; a++) {
    L[0].pos[a] = 1000 * (a + 1);
    L[1].pos[a] = corner[a];
    L[1].edge[0][a] = e0[a];
    L[1].edge[1][a] = e1[a];
    L[2].pos[a] = 40000 - 5000 * a;
  }
  L[1].shape = GT_LIGHT_PARALLELOGRAM;
  L[2].shape = GT_LIGHT_SPHERE;
  L[2].edge[0][0] = 3000;
  gt_scene_params sp;
  memset(&sp, 0, sizeof sp);
  sp.lights = L;
  sp.nlights = 3;
  gt_coord o[3] = {12000, 50000, 9000};
  gt_wpos q[3];
  gt_ray r;
  sample_ray(&r, o, 3, 4, 0, 1, 1);
  GT_CHECK(gt_light_point(&sp, &r, 0, o, q) == L[0].pos, "a point light's own position");
  light_point(&sp, &r, 0, o, q);
  GT_CHECK(q[0] == 1000 && q[1] == 2000 && q[2] == 3000, "a point light is its position");

  /* the parallelogram: solve q = corner + u e0 + v e1 for (u, v) */
  double E0[3] = {e0[0], e0[1], e0[2]}, E1[3] = {e1[0], e1[1], e1[2]};
  double g00 = dot3d(E0, E0), g01 = dot3d(E0, E1), g11 = dot3d(E1, E1), det = g00 * g11 - g01 * g01;
  for (unsigned k = 1; k <= 8; k *= 2) {
    sp.sk = (uint8_t)(k > 1 ? k : 0);
    double su = 0, sv = 0;
    unsigned n = 0;
    for (unsigned px = 0; px < 4096 / (k * k); px++) {
      unsigned cells[64] = {0};
      for (unsigned s = 0; s < k * k; s++) {
        sample_ray(&r, o, px, 7, s, k, 2);
        light_point(&sp, &r, 1, o, q);
        gt_wpos again[3];
        light_point(&sp, &r, 1, o, again);
        GT_CHECK(again[0] == q[0] && again[1] == q[1] && again[2] == q[2], "the same point");
        double d[3] = {(double)q[0] - corner[0], (double)q[1] - corner[1],
                       (double)q[2] - corner[2]};
        double b0 = dot3d(d, E0), b1 = dot3d(d, E1);
        double u = (g11 * b0 - g01 * b1) / det, v = (g00 * b1 - g01 * b0) / det;
        /* off the light, array units: each of the two products floors
         * (under 1 unit each) and u, v keep 15 bits (e / 2^16 each, under
         * 0.15 units here): docs/fixed-point.md, 6.2c */
        double off = 0;
        for (int a = 0; a < 3; a++)
          off = fmax(off, fabs(corner[a] + u * E0[a] + v * E1[a] - q[a]));
        GT_CHECK(off < 2.3 && u > -1e-3 && u < 1 + 1e-3 && v > -1e-3 && v < 1 + 1e-3,
                 "k %u pixel %u sample %u: u %g v %g, %g off the light", k, px, s, u, v, off);
        unsigned cu = (unsigned)fmax(0, fmin(k - 1, floor(u * k))),
                 cv = (unsigned)fmax(0, fmin(k - 1, floor(v * k)));
        cells[cv * k + cu]++;
        su += u;
        sv += v;
        n++;
      }
      for (unsigned c = 0; c < k * k; c++) /* within an array unit of a stratum's edge: rounding */
        GT_CHECK(cells[c] <= 2, "k %u pixel %u: stratum %u holds %u samples", k, px, c, cells[c]);
    }
    /* 4096 points: 0.0045 is the standard error of an unstratified mean */
    GT_CHECK(fabs(su / n - 0.5) < 0.02 && fabs(sv / n - 0.5) < 0.02, "k %u: mean (%g, %g)", k,
             su / n, sv / n);
  }

  /* the sphere, seen from random points */
  sp.sk = 4;
  double sum_r2 = 0, sum_w = 0, worst_plane = 0, worst_r = 0;
  unsigned n = 0;
  for (unsigned px = 0; px < 400; px++) {
    gt_coord from[3];
    rand_origin(from);
    double w[3];
    for (int a = 0; a < 3; a++)
      w[a] = (double)L[2].pos[a] - from[a];
    unit3d(w);
    for (unsigned s = 0; s < 16; s++) {
      sample_ray(&r, from, px, 1, s, 4, 1);
      light_point(&sp, &r, 2, from, q);
      double d[3] = {(double)q[0] - L[2].pos[0], (double)q[1] - L[2].pos[1],
                     (double)q[2] - L[2].pos[2]};
      double along = dot3d(d, w), r2 = dot3d(d, d) - along * along;
      worst_plane = fmax(worst_plane, fabs(along));
      worst_r = fmax(worst_r, sqrt(dot3d(d, d)));
      sum_r2 += r2 / (3000.0 * 3000.0);
      sum_w += along;
      n++;
    }
  }
  GT_CHECK(worst_plane < 3000 * 0.002 + 2, "the disc faces the point: %g off its plane",
           worst_plane);
  GT_CHECK(worst_r < 3000 + 3, "within the radius: %g", worst_r);
  GT_CHECK(fabs(sum_r2 / n - 0.5) < 0.02, "uniform over the disc: mean r^2 %g R^2", sum_r2 / n);
}

/* Gloss and translucency (docs/sampling.md, "Gloss and translucency"): a
 * ray meeting a sphere's top straight down is reflected up and, with an
 * index of 1, goes on down; spread over a lobe of exponent n the mean
 * cosine to that axis is (n + 1)/(n + 2) (cos^n over the solid angle),
 * every reflected ray stays above the surface and every refracted one
 * below, and exponent 0 leaves the mirror direction exactly. */
static void test_lobes(void) {
  gt_surface sph;
  memset(&sph, 0, sizeof sph);
  sph.kind = GT_SURF_SPHERE;
  sph.center[0] = sph.center[1] = 30000;
  sph.center[2] = 20000;
  sph.radius = 10000;
  gt_pos p[3] = {30000, 30000, 30000};
  gt_coord o[3] = {30000, 30000, 60000};
  gt_dirc down[3] = {0, 0, -GT_DIR_ONE};
  gt_material m;
  memset(&m, 0, sizeof m);
  m.ks = 16384;
  m.t = 16384;
  m.ior = 4096;
  gt_scene_params sp;
  memset(&sp, 0, sizeof sp);
  sp.materials = &m;
  sp.max_depth = 5;
  sp.sk = 4;
  static const unsigned exps[] = {0, 2, 10, 60, 400};
  for (unsigned e = 0; e < sizeof exps / sizeof exps[0]; e++) {
    m.gloss = m.translucency = (uint16_t)exps[e];
    double sum[2] = {0, 0};
    unsigned n = 0, spread = 0;
    for (unsigned px = 0; px < 500; px++)
      for (unsigned s = 0; s < 16; s++) {
        gt_ray r;
        ray_init(&r, o, down);
        r.px = (uint16_t)(px * 4 + s % 4);
        r.py = (uint16_t)(9 * 4 + s / 4);
        gt_shade_out out;
        gt_shade_hit(&sp, &r, &sph, p, &out);
        GT_CHECK(out.nrays == 2, "a reflected and a refracted ray, got %u", out.nrays);
        for (unsigned i = 0; i < out.nrays; i++) {
          const gt_ray *c = &out.rays[i];
          int refl = c->kind == GT_RAY_REFLECTED;
          double D[3];
          dir_unit(c->dir, D);
          double cz = refl ? D[2] : -D[2];
          if (exps[e] == 0)
            GT_CHECK(c->dir[0] == 0 && c->dir[1] == 0 && c->dir[2] == (refl ? 1 : -1) * GT_DIR_ONE,
                     "exponent 0: the mirror and the straight-on direction");
          GT_CHECK(cz >= -1e-3, "exponent %u: a %s ray through the surface (%g)", exps[e],
                   refl ? "reflected" : "refracted", cz);
          sum[refl] += cz;
          spread += c->spread;
        }
        n++;
      }
    GT_CHECK(spread == (exps[e] ? 2 * n : 0), "exponent %u: %u rays spread of %u", exps[e], spread,
             2 * n);
    if (exps[e] == 0)
      continue;
    /* a lobe folded back at the surface: only exponent 2 reaches it much */
    double want = (exps[e] + 1.0) / (exps[e] + 2.0), tol = exps[e] <= 2 ? 0.03 : 0.004;
    for (int k = 0; k < 2; k++)
      GT_CHECK(fabs(sum[k] / n - want) < tol, "exponent %u, %s: mean cosine %.4f, want %.4f",
               exps[e], k ? "reflected" : "refracted", sum[k] / n, want);
  }
}
#endif

int main(void) {
  GT_RUN(test_point_at);
  GT_RUN(test_cell_lo_of);
  GT_RUN(test_cell_walk);
  GT_RUN(test_sphere);
  GT_RUN(test_polygon);
  GT_RUN(test_cone);
  GT_RUN(test_distance_direction);
  GT_RUN(test_eye_ray);
  GT_RUN(test_box_overlap);
  GT_RUN(test_shade);
  /* last, so that the tests above draw the random inputs they always have */
  GT_RUN(test_box_exit);
#if GT_CONE_REACH
  GT_RUN(test_cone_reach);
#endif
#if GT_OPT_OCTREE
  GT_RUN(test_oct_walk);
#endif
  GT_RUN(test_polygon_t_range);
#if GT_BOX_FAST
  GT_RUN(test_box_overlap_forms);
#endif
#if GT_OPT_MOTION
  GT_RUN(test_motion);
  GT_RUN(test_motion_records);
#endif
#if GT_OPT_FOG && !GT_REFERENCE
  GT_RUN(test_fog);
#endif
#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
  GT_RUN(test_area_light_points);
  GT_RUN(test_lobes);
#endif
  /* last: its draws would change the inputs of every test after it */
  GT_RUN(test_hit_within);
  GT_TEST_EXIT();
}
