/*
 * gt_geom.c - ray geometry kernels, fixed point (firmware) and double
 * (reference). See gt_geom.h for the contracts and docs/fixed-point.md for
 * formats, ranges and error bounds.
 */
#include "gt_geom.h"
#include "gt_contain.h"
#include "gt_isqrt.h"

/* A call is much shorter than an inlined 64-bit multiply or divide on the
 * 68000 (the image has no room to spare). */
#if defined(__GNUC__)
#define GT_NOINLINE __attribute__((noinline))
#else
#define GT_NOINLINE
#endif

unsigned gt_pixel_home(unsigned p, unsigned n, unsigned cells) {
  return (unsigned)(((uint32_t)(2u * p + 1u) * cells) / (2u * (uint32_t)n));
}

unsigned gt_tile_start(unsigned k, unsigned n, unsigned cells) {
  uint32_t num = 2u * (uint32_t)n * k; /* smallest p with (2p+1) cells >= 2 n k */
  if (num <= cells)
    return 0;
  return (unsigned)((num - cells + 2u * cells - 1u) / (2u * cells));
}

static void cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]);
static int bounds_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);

#if !GT_REFERENCE
/* ====================== fixed-point build ====================== */

#define T_INFINITE 0x7FFFFFFF

/* floor(a / 2^14) for signed 64-bit a, without relying on >> of negatives */
GT_NOINLINE static int64_t floor_q14(int64_t a) {
  return a >= 0 ? (a >> 14) : -((-a + 16383) >> 14);
}

void gt_point_at(const gt_ray *r, gt_tval t, gt_pos p[3]) {
  for (int a = 0; a < 3; a++)
    p[a] = (gt_pos)((int64_t)r->origin[a] + floor_q14((int64_t)t * r->dir[a]));
}

void gt_cell_of(const uint8_t dims[3], const gt_pos p[3], uint8_t cell[3]) {
  for (int a = 0; a < 3; a++) {
    int32_t v = p[a] < 0 ? 0 : (p[a] > GT_CUBE - 1 ? GT_CUBE - 1 : p[a]);
    cell[a] = (uint8_t)(((uint32_t)v * dims[a]) >> 16);
  }
}

gt_pos gt_cell_lo(unsigned k, unsigned n) {
  return (gt_pos)(((uint32_t)k * GT_CUBE + n - 1) / n);
}

/* Smallest t >= 0 with o + floor(t*d/2^14) >= b, for d > 0 (exact). */
static int64_t t_at_least(int64_t o, int32_t d, int64_t b) {
  if (o >= b)
    return 0;
  return (((b - o) << 14) + d - 1) / d;
}

/* Smallest t >= 0 with o + floor(t*d/2^14) < b, for d < 0 (exact). */
static int64_t t_below(int64_t o, int32_t d, int64_t b) {
  if (o < b)
    return 0;
  return (((o - b) << 14) / (-d)) + 1;
}

/* For d != 0: the smallest t at which the ray's coordinate (from o) is
 * past the slab [lo(k), lo(k + 1)) of n (far = 1), or inside it (far = 0),
 * exactly: t_at_least or t_below on the boundary the ray meets. */
GT_NOINLINE static int64_t slab_t(int64_t o, int32_t d, unsigned k, unsigned n, int far) {
  if (d > 0)
    return t_at_least(o, d, gt_cell_lo(k + (unsigned)far, n));
  return t_below(o, d, gt_cell_lo(k + (unsigned)!far, n));
}

static gt_tval clamp_t(int64_t t) {
  return t > T_INFINITE ? T_INFINITE : (gt_tval)t;
}

gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                     int8_t step[3]) {
  int64_t ta[3];
  int64_t best = T_INFINITE;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    ta[a] = d ? slab_t(r->origin[a], d, cell[a], dims[a], 1) : T_INFINITE;
    if (ta[a] < best)
      best = ta[a];
  }
  for (int a = 0; a < 3; a++)
    step[a] = (int8_t)(ta[a] == best && best != T_INFINITE ? (r->dir[a] > 0 ? 1 : -1) : 0);
  return clamp_t(best);
}

gt_tval gt_box_exit(const gt_ray *r, const gt_pos lo[3], const gt_pos hi[3]) {
  int64_t best = T_INFINITE;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    int64_t ta = d > 0   ? t_at_least(r->origin[a], d, hi[a])
                 : d < 0 ? t_below(r->origin[a], d, lo[a])
                         : T_INFINITE;
    if (ta < best)
      best = ta;
  }
  return clamp_t(best);
}

gt_tval gt_cell_enter(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3]) {
  int64_t best = 0;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    int64_t s = d ? slab_t(r->origin[a], d, cell[a], dims[a], 0) : 0;
    if (s > best)
      best = s;
  }
  return clamp_t(best);
}

/* 32 x 32 -> 64-bit products: a library call on the 68000 either way, so
 * one call site each (see GT_NOINLINE). */
GT_NOINLINE static int64_t mul(int32_t a, int32_t b) {
  return (int64_t)a * b;
}

GT_NOINLINE static int64_t dot3(const int32_t a[3], const int32_t b[3]) {
  return mul(a[0], b[0]) + mul(a[1], b[1]) + mul(a[2], b[2]);
}

/* Scale v so its largest component lies in [2^29, 2^30), then divide by
 * its length: the result is a unit vector in units of 1/one (one = 2^14:
 * Q1.14 directions; 2^30: the cone kernel's Q30 axes) with each component
 * within 0.5 LSB plus the length's floor error (docs/fixed-point.md). */
static int normalize_q(int64_t v[3], int64_t one, int32_t out[3]) { /* scales v in place */
  int64_t m = 0; /* the top bit of the largest |v_a|, all the loops below need */
  for (int a = 0; a < 3; a++)
    m |= v[a] < 0 ? -v[a] : v[a];
  if (m == 0)
    return 0;
  while (m >= ((int64_t)1 << 30)) {
    for (int a = 0; a < 3; a++)
      v[a] /= 2;
    m /= 2;
  }
  while (m < ((int64_t)1 << 29)) {
    for (int a = 0; a < 3; a++)
      v[a] *= 2;
    m *= 2;
  }
  /* |v| < 2^30 now: the squares are 32 x 32 products */
  int32_t w[3] = {(int32_t)v[0], (int32_t)v[1], (int32_t)v[2]};
  int64_t len = (int64_t)gt_isqrt64((uint64_t)dot3(w, w));
  for (int a = 0; a < 3; a++) {
    int64_t q = (mul(w[a] < 0 ? -w[a] : w[a], (int32_t)one) + len / 2) / len;
    if (q > one)
      q = one;
    out[a] = (int32_t)(w[a] < 0 ? -q : q);
  }
  return 1;
}

static int normalize_wide(int64_t v[3], gt_dirc out[3]) {
  int32_t q[3];
  if (!normalize_q(v, GT_DIR_ONE, q))
    return 0;
  for (int a = 0; a < 3; a++)
    out[a] = (gt_dirc)q[a];
  return 1;
}

/* tmin < t <= GT_T_MAX (tmin < GT_T_MAX): a hit the kernels report */
GT_NOINLINE static int t_in_range(int64_t t, gt_tval tmin) {
  return (int32_t)(t >> 32) == 0 && (uint32_t)t > (uint32_t)tmin && (uint32_t)t <= GT_T_MAX;
}

int gt_hit_sphere(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  int32_t oc[3], d[3];
  for (int i = 0; i < 3; i++) {
    oc[i] = (int32_t)r->origin[i] - s->center[i];
    d[i] = r->dir[i];
  }
  int64_t bd = dot3(oc, d); /* array units * 2^14 */
  int64_t a = dot3(d, d);   /* |d|^2 in Q28, ~2^28 */
  int64_t cc = dot3(oc, oc) - mul(s->radius, s->radius);
  if (cc > 0 && bd > 0)
    return 0; /* origin outside and moving away */
  /* Solve a t^2 + 2 bd t + cc = 0 with a = |d|^2 exactly (not assumed 1):
   * |oc| < 2^17 so |bd| < 2^31 and bd^2, a*cc < 2^62; the discriminant is
   * exact and only its square root and the final division round. */
  int64_t disc = bd * bd - a * cc; /* units^2 * 2^28 */
  if (disc < 0)
    return 0;
  int64_t sq = (int64_t)gt_isqrt64((uint64_t)disc); /* units * 2^14 */
  for (int k = 0; k < 2; k++) {                     /* the near root, then the far one */
    int64_t tt = ((k ? sq - bd : -bd - sq) * GT_DIR_ONE) / a;
    if (t_in_range(tt, tmin)) {
      *t = (gt_tval)tt;
      return 1;
    }
  }
  return 0;
}

GT_NOINLINE static uint16_t clamp_coord(gt_pos v) {
  return (uint16_t)(v < 0 ? 0 : (v > GT_CUBE - 1 ? GT_CUBE - 1 : v));
}

int gt_hit_polygon(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  int32_t den = (int32_t)s->normal[0] * r->dir[0] + (int32_t)s->normal[1] * r->dir[1] +
                (int32_t)s->normal[2] * r->dir[2]; /* Q28, |den| <= 2^28 + rounding */
  if (den == 0)
    return 0;
  int64_t no = mul(s->normal[0], r->origin[0]) + mul(s->normal[1], r->origin[1]) +
               mul(s->normal[2], r->origin[2]);
  int64_t num = (int64_t)s->offset - no; /* units * 2^14 */
  int64_t tt = (num * GT_DIR_ONE) / den;
  if (!t_in_range(tt, tmin))
    return 0;
  gt_pos p[3];
  gt_point_at(r, (gt_tval)tt, p);
  if (!gt_fan_contains((const uint16_t(*)[3])s->verts, s->nverts, s->axis_u, s->axis_v,
                       clamp_coord(p[s->axis_u]), clamp_coord(p[s->axis_v])))
    return 0;
  *t = (gt_tval)tt;
  return 1;
}

/* ---- cones (docs/fixed-point.md, section 6.5) ----
 * The cone is c rho = c rb + s a: rho is the distance from the axis, a the
 * distance along it from the base, and (c, s) the unit direction of the
 * generatrix in the (a, rho) plane (c = h / l, s = (ra - rb) / l, l the
 * slant length). Squared, G = c^2 rho^2 - (c rb + s a)^2 = 0: with c and s
 * at most 1, every term stays within the cube's size, even for flat cones. */
#define ONE30 ((int64_t)1 << 30)

/* The cone code keeps its values in 32 bits and widens only in mul and
 * these helpers. Shifts are arithmetic (floor), as everywhere in the
 * firmware. */
/* x cross w (exact), and x . v */
GT_NOINLINE static int64_t cross_dot(const int32_t x[3], const int32_t w[3], const int32_t v[3],
                                     int64_t cr[3]) {
  for (int i = 0; i < 3; i++) {
    int j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;
    cr[i] = mul(x[j], w[k]) - mul(x[k], w[j]);
  }
  return dot3(x, v);
}

GT_NOINLINE static void narrow(const int64_t v[3], int sh, int32_t out[3]) {
  for (int i = 0; i < 3; i++) {
    int64_t x = v[i];
    for (int b = sh; b; b--)
      x >>= 1;
    out[i] = (int32_t)x;
  }
}

/* H = apex - base; returns |H|^2 (0 if base == apex), and sets the unit
 * axis W, c W and s W, Q30, and c, s in cw[3], sw[3]. */
static int64_t cone_frame(const gt_surface *s, int32_t H[3], int32_t W[3], int32_t cw[4],
                          int32_t sw[4]) {
  int64_t v[3];
  int32_t cs[3];
  for (int a = 0; a < 3; a++) {
    v[a] = H[a] = (int32_t)gt_cone_apex(s, a) - s->center[a];
    W[a] = 0;
  }
  normalize_q(v, ONE30, W);
  v[0] = dot3(H, W);
  v[1] = mul(gt_cone_apex_radius(s) - s->radius, 1 << 30);
  v[2] = 0;
  normalize_q(v, ONE30, cs);
  for (int a = 0; a < 3; a++) {
    cw[a] = (int32_t)(mul(cs[0], W[a]) >> 30);
    sw[a] = (int32_t)(mul(cs[1], W[a]) >> 30);
  }
  cw[3] = cs[0];
  sw[3] = cs[1];
  return dot3(H, H);
}

/* n / floor(dv / 2^18), the root of C / Q or Q / A in units; a huge value
 * if that divisor is 0 */
GT_NOINLINE static int64_t div18(int64_t n, int64_t dv) {
  dv >>= 18;
  return dv ? n / dv : ((int64_t)1 << 40);
}

int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  int32_t H[3], W[3], cw[4], sw[4], q[3], d[3], U[3], V[3];
  int64_t w64[3], Z[6], x[2];
  int32_t rb = s->radius, ra = gt_cone_apex_radius(s);
  int64_t hh = cone_frame(s, H, W, cw, sw);
  for (int a = 0; a < 3; a++) {
    q[a] = (int32_t)r->origin[a] - s->center[a]; /* |q| < 113512 */
    d[a] = r->dir[a];
  }
  /* The radial parts times c (x cW) and the axial parts times s (. sW):
   * c U (Q12 units) and s a at the origin, c V (Q30 per unit of t) and
   * sa = s ad; R = c rb + s a (Q12). */
  int32_t R = (int32_t)((mul(cw[3], rb) + cross_dot(q, cw, sw, w64)) >> 18);
  narrow(w64, 18, U);
  int32_t sa = (int32_t)(cross_dot(d, cw, sw, w64) >> 14);
  narrow(w64, 14, V);
  /* G(t) = |cU + t cV|^2 - (R + t sa)^2 = A t^2 + 2 B t + C, exactly for
   * these rounded inputs; B^2 - A C = |X|^2 - |Y|^2 with X = R cV - sa cU,
   * Y = cU x cV (docs/fixed-point.md), all Q42 (in Z). */
  int64_t B = cross_dot(U, V, V, Z + 3) - mul(R, sa); /* Q42 */
  int64_t A = dot3(V, V) - mul(sa, sa);               /* Q60 */
  int64_t C = dot3(U, U) - mul(R, R);                 /* Q24 */
  int64_t m = 0;                                      /* the top bit of the largest |Z_i| */
  for (int a = 0; a < 6; a++) {
    if (a < 3)
      Z[a] = mul(R, V[a]) - mul(sa, U[a]);
    m |= Z[a] < 0 ? -Z[a] : Z[a];
  }
  int k = 0;
  for (; m >= ONE30; m >>= 1)
    k++;
  narrow(Z, k, U); /* below 2^30 now */
  narrow(Z + 3, k, V);
  int64_t disc = dot3(U, U) - dot3(V, V);
  if (disc < 0)
    return 0;
  int64_t sq = (int64_t)gt_isqrt64((uint64_t)disc) << k; /* Q42 */
  /* the roots C / Q and Q / A, Q = -(B + sign(B) sqrt(disc)): no
   * cancellation in either, and A = 0 (a ray along a generatrix) only
   * loses the far one */
  int64_t Q = B < 0 ? sq - B : -(B + sq);
  for (int i = 0; i < 2; i++)
    x[i] = div18(i ? Q : C, i ? A : Q);
  int o = x[1] < x[0]; /* try the nearer root first */
  /* the slant length l = sqrt(h^2 + (ra - rb)^2), Q10: only once a root
   * is in range (its square root costs as much as the roots) */
  int32_t sl = -1;
  for (int i = 0; i < 2; i++) {
    int64_t tt = x[i ^ o];
    if (!t_in_range(tt, tmin))
      continue;
    if (sl < 0)
      sl = (int32_t)gt_isqrt64((uint64_t)(hh + mul(ra - rb, ra - rb)) << 20);
    /* On the open cone: the computed point's axial position a and
     * distance from the axis rho (Q10 units: |p - base| < 2^20.1 for any t
     * up to GT_T_MAX), turned into the frame of the generatrix: along it,
     * l u = c a + s (rho - rb) lies in [0, l] (the rims, well conditioned
     * however flat the cone), and across it, the signed distance
     * c rho - (c rb + s a) from the cone is at most 3 units (the computed
     * point is within 2.8; the other nappe of the squared cone,
     * c rho = -(c rb + s a), is 2 c rho away). */
    gt_pos p[3];
    gt_point_at(r, (gt_tval)tt, p);
    for (int a = 0; a < 3; a++)
      p[a] -= s->center[a];
    int32_t ax = (int32_t)(cross_dot(p, W, W, w64) >> 20);
    narrow(w64, 20, U);
    int32_t rho = (int32_t)gt_isqrt64((uint64_t)dot3(U, U)) - (rb << 10);
    int64_t u = mul(cw[3], ax) + mul(sw[3], rho), e = mul(cw[3], rho) - mul(sw[3], ax); /* Q40 */
    if (u < 0 || u > mul(sl, 1 << 30) || (uint64_t)(e + ((int64_t)3 << 40)) > ((uint64_t)6 << 40))
      continue;
    *t = (gt_tval)tt;
    return 1;
  }
  return 0;
}

void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  int64_t v[3];
  int32_t q[3];
  if (s->kind == GT_SURF_POLYGON) {
    n[0] = s->normal[0];
    n[1] = s->normal[1];
    n[2] = s->normal[2];
    return;
  }
  for (int a = 0; a < 3; a++)
    v[a] = q[a] = p[a] - s->center[a];
  if (s->kind == GT_SURF_CONE) {
    /* outward: the gradient of G, c^2 rad - (c rb + s a) s W, with
     * c^2 rad = -(q x cW) x cW; Q13 units (the point is within 2^17.5 of
     * the base) */
    int32_t H[3], W[3], cw[4], sw[4], u[3];
    cone_frame(s, H, W, cw, sw);
    int32_t R = (int32_t)((mul(cw[3], s->radius) + cross_dot(q, cw, sw, v)) >> 17);
    narrow(v, 17, u);
    cross_dot(u, cw, sw, v);
    for (int a = 0; a < 3; a++)
      v[a] = -v[a] - mul(R, sw[a]); /* Q43 */
  }
  if (!normalize_wide(v, n)) { /* the centre of a sphere, the tip of a cone */
    n[0] = 0;
    n[1] = 0;
    n[2] = GT_DIR_ONE;
  }
}

/* Barycentric weights of p in the triangle's dominant-plane projection:
 * each an exact 2D cross product (coordinate differences < 2^18, products
 * < 2^36), clamped at 0 so a point just outside takes the nearest edge's
 * normal, then shifted together below 2^15 so each weight times a Q1.14
 * component is a 32-bit product. The sum of the three normals is then
 * normalised as any direction (docs/fixed-point.md, "Smooth shading"). */
int gt_smooth_normal(const gt_surface *s, const gt_pos p[3], const gt_dirc facing[3],
                     gt_dirc ns[3]) {
  if (s->kind != GT_SURF_POLYGON || !(s->flags & GT_SURF_SMOOTH) || s->nverts != 3)
    return 0;
  const gt_dirc(*vn)[3] = gt_surface_vnormals(s);
  int u = s->axis_u, v = s->axis_v;
  int64_t w[3];
  int64_t sum = 0;
  for (int k = 0; k < 3; k++) {
    const gt_coord *b = s->verts[(k + 1) % 3], *c = s->verts[(k + 2) % 3];
    int32_t bu = b[u] - p[u], bv = b[v] - p[v], cu = c[u] - p[u], cv = c[v] - p[v];
    w[k] = mul(bu, cv) - mul(bv, cu);
    sum += w[k];
  }
  if (sum == 0)
    return 0;
  int64_t m = 0;
  for (int k = 0; k < 3; k++) {
    if (sum < 0)
      w[k] = -w[k];
    if (w[k] < 0)
      w[k] = 0;
    m |= w[k];
  }
  if (m == 0)
    return 0;
  while (m >= ((int64_t)1 << 15)) {
    for (int k = 0; k < 3; k++)
      w[k] >>= 1;
    m >>= 1;
  }
  int64_t n[3];
  for (int a = 0; a < 3; a++)
    n[a] =
        (int64_t)((int32_t)w[0] * vn[0][a] + (int32_t)w[1] * vn[1][a] + (int32_t)w[2] * vn[2][a]);
  gt_dirc out[3];
  if (!normalize_wide(n, out))
    return 0;
  int32_t side =
      (int32_t)out[0] * facing[0] + (int32_t)out[1] * facing[1] + (int32_t)out[2] * facing[2];
  for (int a = 0; a < 3; a++)
    ns[a] = (gt_dirc)(side < 0 ? -out[a] : out[a]);
  return 1;
}

int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  int64_t ki = 2 * (int64_t)i + 1 - c->width, kj = 2 * (int64_t)j + 1 - c->height;
  int64_t v[3];
  for (int a = 0; a < 3; a++) /* |ki|, |kj| < 2^13 */
    v[a] = c->forward[a] + mul((int32_t)ki, c->right[a]) + mul((int32_t)kj, c->down[a]);
  if (!normalize_wide(v, r->dir))
    return 0;
  int inside = 1;
  for (int a = 0; a < 3; a++)
    if (c->eye[a] < 0 || c->eye[a] > GT_CUBE - 1)
      inside = 0;
  if (inside) {
    for (int a = 0; a < 3; a++)
      r->origin[a] = (gt_coord)c->eye[a];
    return 1;
  }
  int64_t tin = 0, tout = INT64_MAX;
  for (int a = 0; a < 3; a++) {
    int64_t o = c->eye[a];
    int32_t d = r->dir[a];
    int64_t e, x;
    if (d == 0) {
      if (o < 0 || o > GT_CUBE - 1)
        return 0;
      continue;
    }
    e = slab_t(o, d, 0, 1, 0); /* the cube is slab 0 of 1 */
    x = slab_t(o, d, 0, 1, 1);
    if (e > tin)
      tin = e;
    if (x < tout)
      tout = x;
  }
  if (tin >= tout)
    return 0;
  for (int a = 0; a < 3; a++) {
    int64_t p = (int64_t)c->eye[a] + floor_q14(tin * r->dir[a]);
    r->origin[a] = clamp_coord((gt_pos)(p < -1 ? -1 : (p > GT_CUBE ? GT_CUBE : p)));
  }
  return 1;
}

void gt_coord_from_pos(const gt_pos p[3], gt_coord out[3]) {
  for (int a = 0; a < 3; a++)
    out[a] = clamp_coord(p[a]);
}

int gt_sphere_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  int32_t d[3];
  for (int a = 0; a < 3; a++) {
    int32_t c = s->center[a];
    d[a] = c < lo[a] ? lo[a] - c : (c > hi[a] ? c - hi[a] : 0);
  }
  return dot3(d, d) <= mul(s->radius, s->radius);
}

/* Bounding box of a cone: the box of its two end discs, each of half-width
 * r sqrt(1 - H_a^2 / hh) along axis a, rounded up (conservative). */
static void cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
  int32_t H[3];
  for (int a = 0; a < 3; a++)
    H[a] = (int32_t)gt_cone_apex(s, a) - s->center[a];
  int64_t hh = dot3(H, H);
  for (int a = 0; a < 3; a++) {
    /* the half-width of a unit disc, Q14, rounded up: (floor(sqrt(x)) +
     * 1)^2 > x; hh > 0 (base != apex, gt_wire.h) */
    uint32_t w = gt_isqrt64((uint64_t)((hh - mul(H[a], H[a])) * (1 << 28) / hh)) + 1;
    gt_pos eb = (gt_pos)((s->radius * w + 16383) >> 14);
    gt_pos ea = (gt_pos)((gt_cone_apex_radius(s) * w + 16383) >> 14);
    gt_pos b = s->center[a], p = gt_cone_apex(s, a);
    mn[a] = b - eb < p - ea ? b - eb : p - ea;
    mx[a] = b + eb > p + ea ? b + eb : p + ea;
  }
}

/* 1 if axis w separates triangle t from the box [lo, hi]: their
 * projections, taken from t[0], are disjoint intervals. Exact integer
 * arithmetic: |w_a| < 2^30, vertex differences < 2^17, box coordinates
 * less t[0] < 2^18, so every sum stays below 2^50. */
static int axis_separates(const gt_coord *const t[3], const int32_t w[3], const gt_pos lo[3],
                          const gt_pos hi[3]) {
  int64_t pmin = 0, pmax = 0, bmin = 0, bmax = 0;
  for (int i = 1; i < 3; i++) {
    int32_t d[3];
    for (int a = 0; a < 3; a++)
      d[a] = (int32_t)t[i][a] - t[0][a];
    int64_t q = dot3(d, w);
    if (q < pmin)
      pmin = q;
    if (q > pmax)
      pmax = q;
  }
  for (int a = 0; a < 3; a++) {
    int64_t x = mul(lo[a] - t[0][a], w[a]), y = mul(hi[a] - t[0][a], w[a]);
    bmin += x < y ? x : y;
    bmax += x < y ? y : x;
  }
  return pmax < bmin || bmax < pmin;
}

/* Separating-axis test of triangle t against the box: its bounding box
 * (the box's three axes), its normal (the exact cross product of two
 * edges, halved until it fits 30 bits: still an axis, projected exactly),
 * and each edge crossed with each box axis: all the candidate axes, so
 * the answer is exact but for the halving (a fraction of a unit, only for
 * triangles more than 2^15 units across). */
static int triangle_box_overlap(const gt_coord *const t[3], const gt_pos lo[3],
                                const gt_pos hi[3]) {
  int32_t e[3][3], w[3];
  for (int a = 0; a < 3; a++) {
    gt_pos mn = t[0][a], mx = t[0][a];
    for (int i = 1; i < 3; i++) {
      if (t[i][a] < mn)
        mn = t[i][a];
      if (t[i][a] > mx)
        mx = t[i][a];
    }
    if (mx < lo[a] || mn > hi[a])
      return 0;
    for (int i = 0; i < 3; i++)
      e[i][a] = (int32_t)t[i == 2 ? 0 : i + 1][a] - t[i][a];
  }
  int64_t nn[3];
  for (int a = 0; a < 3; a++) {
    int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
    nn[a] = mul(e[0][b], e[1][c]) - mul(e[0][c], e[1][b]);
  }
  for (;;) {
    int64_t m = 0;
    for (int k = 0; k < 3; k++)
      m |= nn[k] < 0 ? -nn[k] : nn[k];
    if (m < ((int64_t)1 << 30))
      break;
    for (int k = 0; k < 3; k++)
      nn[k] /= 2;
  }
  for (int k = 0; k < 3; k++)
    w[k] = (int32_t)nn[k];
  if ((w[0] | w[1] | w[2]) && axis_separates(t, w, lo, hi))
    return 0;
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 3; a++) { /* e_i x unit_a */
      int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
      w[a] = 0;
      w[b] = e[i][c];
      w[c] = -e[i][b];
      if ((w[b] | w[c]) && axis_separates(t, w, lo, hi))
        return 0;
    }
  return 1;
}

gt_tval gt_distance_to(const gt_coord o[3], const gt_wpos q[3]) {
  uint64_t sq = 0;
  for (int a = 0; a < 3; a++) {
    int64_t d = (int64_t)q[a] - o[a];
    sq += (uint64_t)(d * d);
  }
  return clamp_t((int64_t)gt_isqrt64(sq));
}

int gt_direction_to(const gt_coord o[3], const gt_wpos q[3], gt_dirc d[3]) {
  int64_t v[3];
  for (int a = 0; a < 3; a++)
    v[a] = (int64_t)q[a] - o[a];
  return normalize_wide(v, d);
}

int gt_normalize_wide(int64_t x, int64_t y, int64_t z, gt_dirc out[3]);
int gt_normalize_wide(int64_t x, int64_t y, int64_t z, gt_dirc out[3]) {
  int64_t v[3] = {x, y, z};
  return normalize_wide(v, out);
}

#else
/* ====================== double-precision reference ====================== */
#include <math.h>

void gt_point_at(const gt_ray *r, gt_tval t, gt_pos p[3]) {
  for (int a = 0; a < 3; a++)
    p[a] = r->origin[a] + t * r->dir[a];
}

void gt_cell_of(const uint8_t dims[3], const gt_pos p[3], uint8_t cell[3]) {
  for (int a = 0; a < 3; a++) {
    double c = floor(p[a] * dims[a] / GT_CUBE);
    if (c < 0)
      c = 0;
    if (c > dims[a] - 1)
      c = dims[a] - 1;
    cell[a] = (uint8_t)c;
  }
}

gt_pos gt_cell_lo(unsigned k, unsigned n) {
  return (double)k * GT_CUBE / n;
}

gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                     int8_t step[3]) {
  double ta[3], best = HUGE_VAL;
  for (int a = 0; a < 3; a++) {
    double d = r->dir[a];
    if (d > 0)
      ta[a] = (gt_cell_lo(cell[a] + 1u, dims[a]) - r->origin[a]) / d;
    else if (d < 0)
      ta[a] = (gt_cell_lo(cell[a], dims[a]) - r->origin[a]) / d;
    else
      ta[a] = HUGE_VAL;
    if (ta[a] < 0)
      ta[a] = 0;
    if (ta[a] < best)
      best = ta[a];
  }
  for (int a = 0; a < 3; a++)
    step[a] = (int8_t)(ta[a] == best && best != HUGE_VAL ? (r->dir[a] > 0 ? 1 : -1) : 0);
  return best;
}

gt_tval gt_box_exit(const gt_ray *r, const gt_pos lo[3], const gt_pos hi[3]) {
  double best = HUGE_VAL;
  for (int a = 0; a < 3; a++) {
    double d = r->dir[a];
    double ta = d > 0 ? (hi[a] - r->origin[a]) / d : d < 0 ? (lo[a] - r->origin[a]) / d : HUGE_VAL;
    if (ta < best)
      best = ta;
  }
  /* a hair past the boundary, so the point there lies in the next leaf */
  return best < 0 ? 0 : best * (1 + 1e-12) + 1e-9;
}

gt_tval gt_cell_enter(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3]) {
  double best = 0;
  for (int a = 0; a < 3; a++) {
    double d = r->dir[a], s = 0;
    if (d > 0)
      s = (gt_cell_lo(cell[a], dims[a]) - r->origin[a]) / d;
    else if (d < 0)
      s = (gt_cell_lo(cell[a] + 1u, dims[a]) - r->origin[a]) / d;
    if (s > best)
      best = s;
  }
  /* A transit hop takes the cell of the point at this t. Exactly on the
   * boundaries, rounding could put it back in the cell the ray came from,
   * which sends it back again, forever (a ray through a corner, as in a
   * symmetric scene): step 1e-7 units past them. The fixed build's floor
   * arithmetic is exact and needs no such step. */
  return best > 0 ? best * (1 + 1e-12) + 1e-9 : best;
}

static int normalize_real(double x, double y, double z, gt_dirc out[3]) {
  double len = sqrt(x * x + y * y + z * z);
  if (len == 0)
    return 0;
  out[0] = x / len;
  out[1] = y / len;
  out[2] = z / len;
  return 1;
}

int gt_hit_sphere(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  double oc[3], b = 0, cc;
  for (int i = 0; i < 3; i++) {
    oc[i] = r->origin[i] - s->center[i];
    b += oc[i] * r->dir[i];
  }
  cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - s->radius * s->radius;
  if (cc > 0 && b > 0)
    return 0;
  double disc = b * b - cc;
  if (disc < 0)
    return 0;
  double sq = sqrt(disc);
  if (-b - sq > tmin) {
    *t = -b - sq;
    return 1;
  }
  if (-b + sq > tmin) {
    *t = -b + sq;
    return 1;
  }
  return 0;
}

int gt_hit_polygon(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  double den = s->normal[0] * r->dir[0] + s->normal[1] * r->dir[1] + s->normal[2] * r->dir[2];
  if (den == 0)
    return 0;
  double no =
      s->normal[0] * r->origin[0] + s->normal[1] * r->origin[1] + s->normal[2] * r->origin[2];
  double tt = (s->offset - no) / den;
  if (!(tt > tmin))
    return 0;
  gt_pos p[3];
  gt_point_at(r, tt, p);
  /* even-odd crossing test in the dominant plane */
  int u = s->axis_u, v = s->axis_v, inside = 0;
  for (unsigned i = 0, j = s->nverts - 1u; i < s->nverts; j = i++) {
    double ui = s->verts[i][u], vi = s->verts[i][v], uj = s->verts[j][u], vj = s->verts[j][v];
    if ((vi > p[v]) != (vj > p[v]) && p[u] < (uj - ui) * (p[v] - vi) / (vj - vi) + ui)
      inside = !inside;
  }
  if (!inside)
    return 0;
  *t = tt;
  return 1;
}

/* The cone c rho = c rb + s a (see the fixed-point build), with the unit
 * axis W, the length h and (c, s) exact. */
static double cone_frame(const gt_surface *s, double W[3], double cs[2]) {
  double h = 0;
  for (int a = 0; a < 3; a++) {
    W[a] = gt_cone_apex(s, a) - s->center[a];
    h += W[a] * W[a];
  }
  h = sqrt(h);
  for (int a = 0; a < 3; a++)
    W[a] /= h;
  double l = hypot(h, gt_cone_apex_radius(s) - s->radius);
  cs[0] = h / l;
  cs[1] = (gt_cone_apex_radius(s) - s->radius) / l;
  return h;
}

int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  double W[3], cs[2], q[3], qw = 0, dw = 0;
  double h = cone_frame(s, W, cs);
  for (int a = 0; a < 3; a++) {
    q[a] = r->origin[a] - s->center[a];
    qw += q[a] * W[a];
    dw += r->dir[a] * W[a];
  }
  /* G(t) = c^2 |U + t V|^2 - (R + t s dw)^2, U and V the radial parts */
  double c2 = cs[0] * cs[0], R = cs[0] * s->radius + cs[1] * qw, sa = cs[1] * dw;
  double uu = 0, uv = 0, vv = 0;
  for (int a = 0; a < 3; a++) {
    double u = q[a] - qw * W[a], v = r->dir[a] - dw * W[a];
    uu += u * u;
    uv += u * v;
    vv += v * v;
  }
  double A = c2 * vv - sa * sa, B = c2 * uv - R * sa, C = c2 * uu - R * R;
  double disc = B * B - A * C;
  if (disc < 0)
    return 0;
  double Q = -(B + copysign(sqrt(disc), B)), x[2];
  x[0] = Q != 0 ? C / Q : HUGE_VAL;
  x[1] = A != 0 ? Q / A : HUGE_VAL;
  if (x[1] < x[0]) {
    double tmp = x[0];
    x[0] = x[1];
    x[1] = tmp;
  }
  for (int i = 0; i < 2; i++) {
    if (!(x[i] > tmin) || !(x[i] < HUGE_VAL))
      continue;
    double e = 0;
    for (int a = 0; a < 3; a++)
      e += (r->origin[a] + x[i] * r->dir[a] - s->center[a]) * W[a];
    if (e >= 0 && e <= h) {
      *t = x[i];
      return 1;
    }
  }
  return 0;
}

void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  if (s->kind == GT_SURF_SPHERE) {
    if (!normalize_real(p[0] - s->center[0], p[1] - s->center[1], p[2] - s->center[2], n)) {
      n[0] = 0;
      n[1] = 0;
      n[2] = 1;
    }
  } else if (s->kind == GT_SURF_CONE) {
    double W[3], cs[2], q[3], qw = 0, v[3];
    cone_frame(s, W, cs);
    for (int a = 0; a < 3; a++) {
      q[a] = p[a] - s->center[a];
      qw += q[a] * W[a];
    }
    double sr = cs[1] * (cs[0] * s->radius + cs[1] * qw);
    for (int a = 0; a < 3; a++)
      v[a] = cs[0] * cs[0] * (q[a] - qw * W[a]) - sr * W[a];
    if (!normalize_real(v[0], v[1], v[2], n))
      normalize_real(W[0], W[1], W[2], n);
  } else {
    n[0] = s->normal[0];
    n[1] = s->normal[1];
    n[2] = s->normal[2];
  }
}

int gt_smooth_normal(const gt_surface *s, const gt_pos p[3], const gt_dirc facing[3],
                     gt_dirc ns[3]) {
  if (s->kind != GT_SURF_POLYGON || !(s->flags & GT_SURF_SMOOTH) || s->nverts != 3)
    return 0;
  const gt_dirc(*vn)[3] = gt_surface_vnormals(s);
  int u = s->axis_u, v = s->axis_v;
  double w[3], sum = 0;
  for (int k = 0; k < 3; k++) {
    const gt_coord *b = s->verts[(k + 1) % 3], *c = s->verts[(k + 2) % 3];
    w[k] = (b[u] - p[u]) * (c[v] - p[v]) - (b[v] - p[v]) * (c[u] - p[u]);
    sum += w[k];
  }
  if (sum == 0)
    return 0;
  double m = 0;
  for (int k = 0; k < 3; k++) {
    if (sum < 0)
      w[k] = -w[k];
    if (w[k] < 0)
      w[k] = 0;
    m += w[k];
  }
  if (m == 0)
    return 0;
  double n[3];
  for (int a = 0; a < 3; a++)
    n[a] = w[0] * vn[0][a] + w[1] * vn[1][a] + w[2] * vn[2][a];
  gt_dirc out[3];
  if (!normalize_real(n[0], n[1], n[2], out))
    return 0;
  double side = out[0] * facing[0] + out[1] * facing[1] + out[2] * facing[2];
  for (int a = 0; a < 3; a++)
    ns[a] = side < 0 ? -out[a] : out[a];
  return 1;
}

int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  double ki = 2.0 * i + 1 - c->width, kj = 2.0 * j + 1 - c->height, v[3];
  for (int a = 0; a < 3; a++)
    v[a] = c->forward[a] + ki * c->right[a] + kj * c->down[a];
  if (!normalize_real(v[0], v[1], v[2], r->dir))
    return 0;
  double tin = 0, tout = HUGE_VAL;
  for (int a = 0; a < 3; a++) {
    double o = c->eye[a], d = r->dir[a];
    if (d == 0) {
      if (o < 0 || o >= GT_CUBE)
        return 0;
      continue;
    }
    double t0 = (0 - o) / d, t1 = (GT_CUBE - o) / d;
    if (t0 > t1) {
      double tmp = t0;
      t0 = t1;
      t1 = tmp;
    }
    if (t0 > tin)
      tin = t0;
    if (t1 < tout)
      tout = t1;
  }
  if (tin >= tout)
    return 0;
  for (int a = 0; a < 3; a++) {
    double p = c->eye[a] + tin * r->dir[a];
    r->origin[a] = p < 0 ? 0 : (p > GT_CUBE ? GT_CUBE : p);
  }
  return 1;
}

void gt_coord_from_pos(const gt_pos p[3], gt_coord out[3]) {
  for (int a = 0; a < 3; a++)
    out[a] = p[a] < 0 ? 0 : (p[a] > GT_CUBE ? GT_CUBE : p[a]);
}

int gt_sphere_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  double d2 = 0;
  for (int a = 0; a < 3; a++) {
    double c = s->center[a], d = 0;
    if (c < lo[a])
      d = lo[a] - c;
    else if (c > hi[a])
      d = c - hi[a];
    d2 += d * d;
  }
  return d2 <= s->radius * s->radius;
}

static void cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
  double H[3], hh = 0;
  for (int a = 0; a < 3; a++) {
    H[a] = gt_cone_apex(s, a) - s->center[a];
    hh += H[a] * H[a];
  }
  for (int a = 0; a < 3; a++) {
    double w = hh > 0 ? sqrt(fmax(0, 1 - H[a] * H[a] / hh)) : 1;
    double eb = s->radius * w, ea = gt_cone_apex_radius(s) * w;
    double b = s->center[a], p = gt_cone_apex(s, a);
    mn[a] = fmin(b - eb, p - ea);
    mx[a] = fmax(b + eb, p + ea);
  }
}

/* The same separating-axis test in double (vertices are exact). */
static int axis_separates(const gt_coord *const t[3], const double w[3], const gt_pos lo[3],
                          const gt_pos hi[3]) {
  double pmin = HUGE_VAL, pmax = -HUGE_VAL, bmin = 0, bmax = 0;
  for (int i = 0; i < 3; i++) {
    double q = w[0] * t[i][0] + w[1] * t[i][1] + w[2] * t[i][2];
    pmin = fmin(pmin, q);
    pmax = fmax(pmax, q);
  }
  for (int a = 0; a < 3; a++) {
    double x = w[a] * lo[a], y = w[a] * hi[a];
    bmin += fmin(x, y);
    bmax += fmax(x, y);
  }
  return pmax < bmin || bmax < pmin;
}

static int triangle_box_overlap(const gt_coord *const t[3], const gt_pos lo[3],
                                const gt_pos hi[3]) {
  double e[3][3], w[3], n[3];
  for (int a = 0; a < 3; a++) {
    double mn = fmin(t[0][a], fmin(t[1][a], t[2][a])), mx = fmax(t[0][a], fmax(t[1][a], t[2][a]));
    if (mx < lo[a] || mn > hi[a])
      return 0;
    for (int i = 0; i < 3; i++)
      e[i][a] = t[(i + 1) % 3][a] - t[i][a];
  }
  for (int a = 0; a < 3; a++)
    n[a] = e[0][(a + 1) % 3] * e[1][(a + 2) % 3] - e[0][(a + 2) % 3] * e[1][(a + 1) % 3];
  if ((n[0] != 0 || n[1] != 0 || n[2] != 0) && axis_separates(t, n, lo, hi))
    return 0;
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 3; a++) {
      int b = (a + 1) % 3, c = (b + 1) % 3;
      w[a] = 0;
      w[b] = e[i][c];
      w[c] = -e[i][b];
      if ((w[b] != 0 || w[c] != 0) && axis_separates(t, w, lo, hi))
        return 0;
    }
  return 1;
}

gt_tval gt_distance_to(const gt_coord o[3], const gt_wpos q[3]) {
  double sq = 0;
  for (int a = 0; a < 3; a++)
    sq += (q[a] - o[a]) * (q[a] - o[a]);
  return sqrt(sq);
}

int gt_direction_to(const gt_coord o[3], const gt_wpos q[3], gt_dirc d[3]) {
  return normalize_real(q[0] - o[0], q[1] - o[1], q[2] - o[2], d);
}

int gt_normalize_real(double x, double y, double z, gt_dirc out[3]);
int gt_normalize_real(double x, double y, double z, gt_dirc out[3]) {
  return normalize_real(x, y, z, out);
}
#endif

/* ====================== both builds ====================== */

/* A polygon meets the box if one of its fan triangles (v0, vi, vi+1)
 * does (triangle_box_overlap, one per build): exact for triangles and
 * convex polygons (also when rounding has left their vertices slightly
 * off one plane: each fan triangle is planar), conservative for a concave
 * polygon, whose fan covers more than the polygon. Never drops a polygon
 * that meets the box. */
int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  if (!bounds_overlap(s, lo, hi))
    return 0;
  for (unsigned i = 1; i + 1 < s->nverts; i++) {
    const gt_coord *const t[3] = {s->verts[0], s->verts[i], s->verts[i + 1]};
    if (triangle_box_overlap(t, lo, hi))
      return 1;
  }
  return 0;
}

void gt_surface_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
  if (s->kind == GT_SURF_CONE) {
    cone_bounds(s, mn, mx);
    return;
  }
  for (int a = 0; a < 3; a++) {
    if (s->kind == GT_SURF_SPHERE) {
      mn[a] = (gt_pos)s->center[a] - (gt_pos)s->radius;
      mx[a] = (gt_pos)s->center[a] + (gt_pos)s->radius;
    } else {
      mn[a] = mx[a] = s->verts[0][a];
      for (unsigned k = 1; k < s->nverts; k++) {
        if (s->verts[k][a] < mn[a])
          mn[a] = s->verts[k][a];
        if (s->verts[k][a] > mx[a])
          mx[a] = s->verts[k][a];
      }
    }
  }
}

static int bounds_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  gt_pos mn[3], mx[3];
  gt_surface_bounds(s, mn, mx);
  for (int a = 0; a < 3; a++)
    if (mx[a] < lo[a] || mn[a] > hi[a])
      return 0;
  return 1;
}

/* Indexed by GT_SURF_* - 1 (the decoders make no other kinds). A cone's
 * storage test is the box of its end discs. */
static int (*const box_fns[3])(const gt_surface *, const gt_pos *, const gt_pos *) = {
    gt_sphere_box_overlap, gt_polygon_box_overlap, bounds_overlap};
static int (*const hit_fns[3])(const gt_ray *, const gt_surface *, gt_tval,
                               gt_tval *) = {gt_hit_sphere, gt_hit_polygon, gt_hit_cone};

int gt_surface_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  return box_fns[s->kind - 1](s, lo, hi);
}

int gt_hit_surface(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  return hit_fns[s->kind - 1](r, s, tmin, t);
}
