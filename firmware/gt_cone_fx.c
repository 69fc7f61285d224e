/*
 * gt_cone_fx.c - the open cone and cylinder in the fixed-point build
 * (GT_OPT_CONES): intersection, normal and bounding box. Formats and the
 * error bound: docs/fixed-point.md, section 6.5. The reference build's
 * cone (gt_cone_ref.c) is another algorithm: double needs none of the
 * scaling that keeps these products within 64 bits.
 */
#include "gt_geom.h"
#include "gt_kernel.h"

#if !GT_REFERENCE && GT_OPT_CONES

/* The cone is c rho = c rb + s a: rho is the distance from the axis, a the
 * distance along it from the base, and (c, s) the unit direction of the
 * generatrix in the (a, rho) plane (c = h / l, s = (ra - rb) / l, l the
 * slant length). Squared, G = c^2 rho^2 - (c rb + s a)^2 = 0: with c and s
 * at most 1, every term stays within the cube's size, even for flat cones. */
#define ONE30 ((int64_t)1 << 30)

/* The cone code keeps its values in 32 bits and widens only in k_mul and
 * these helpers. Shifts are arithmetic (floor), as everywhere in the
 * firmware. */
/* x cross w (exact), and x . v */
GT_NOINLINE static int64_t cross_dot(const int32_t x[3], const int32_t w[3], const int32_t v[3],
                                     int64_t cr[3]) {
  for (int i = 0; i < 3; i++) {
    int j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;
    cr[i] = k_mul(x[j], w[k]) - k_mul(x[k], w[j]);
  }
  return k_dot3(x, v);
}

GT_NOINLINE static void narrow(const int64_t v[3], int sh, int32_t out[3]) {
  for (int i = 0; i < 3; i++) {
    int64_t x = v[i];
#if GT_HOST_FAST
    x >>= sh;
#else
    for (int b = sh; b; b--) /* a 64-bit shift by a count is a library call */
      x >>= 1;
#endif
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
  gt_fx_normalize(v, ONE30, W);
  v[0] = k_dot3(H, W);
  v[1] = k_mul(gt_cone_apex_radius(s) - s->radius, 1 << 30);
  v[2] = 0;
  gt_fx_normalize(v, ONE30, cs);
  for (int a = 0; a < 3; a++) {
    cw[a] = (int32_t)(k_mul(cs[0], W[a]) >> 30);
    sw[a] = (int32_t)(k_mul(cs[1], W[a]) >> 30);
  }
  cw[3] = cs[0];
  sw[3] = cs[1];
  return k_dot3(H, H);
}

/* trunc(n / floor(dv / 2^18)), the root of C / Q or Q / A in units,
 * wherever it can count (gt_fx_t_in_range: above 0, at most GT_T_MAX);
 * where it cannot, another value that does not count either: -1 for a
 * root of n and a divisor of opposite signs (at most 0), 2^32 - 1 for one at
 * least that, 2^40 for a divisor 0 (a root 0 is 0, which does not count).
 * The kernel tries a root only if it counts, so both orders of two such
 * roots give the same answer. The magnitudes' quotient by 64 / 32-bit
 * divisions (gt_fx_udiv_sat), not the general 64-bit one. */
GT_NOINLINE static int64_t cone_root(int64_t n, int64_t dv) {
  dv >>= 18;
  if (!dv)
    return (int64_t)1 << 40;
  if ((n < 0) != (dv < 0))
    return -1;
  return gt_fx_udiv_sat(n < 0 ? 0u - (uint64_t)n : (uint64_t)n,
                        dv < 0 ? 0u - (uint64_t)dv : (uint64_t)dv);
}

#if GT_CONE_REACH
/* The host's early miss: the same answers as the kernel below, without
 * its frame and roots for most cones a ray passes far from. A point the
 * kernel accepts lies within 3 units (and its rounding, far below a unit)
 * of the cone between its rims, and gt_point_at's points lie within
 * sqrt(3) of the ray's line o + t d / 2^14. So if that line passes
 * farther than rmax + 16 from the cone's axis, or farther than R + 16
 * from the axis's midpoint M (R the radius of the sphere about M through
 * both rims; M rounded down, which moves it by under a unit), the kernel
 * accepts no point. Exact integers: 64 bits for a direction of about
 * unit length (anything longer, from no node, takes the full kernel), 128
 * for the two comparisons; (R + 16)^2 <= 9/8 R^2 + 2304 for want of a
 * root. */
/* The early miss from what it needs of the cone, H = apex - base, |H|^2,
 * the midpoint M of the axis (rounded down), rmax and the bound for R^2,
 * which gt_cone_frame keeps too */
typedef struct {
  int64_t hx, hy, hz, hh, cx, cy, cz, mx, my, mz;
  uint64_t reach, far;
} cone_reach;

static void reach_of(const gt_surface *s, cone_reach *c) {
  int64_t rb = s->radius, ra = gt_cone_apex_radius(s), rmax = rb > ra ? rb : ra;
  int64_t cx = s->center[0], cy = s->center[1], cz = s->center[2];
  int64_t ax = gt_cone_apex(s, 0), ay = gt_cone_apex(s, 1), az = gt_cone_apex(s, 2);
  c->hx = ax - cx;
  c->hy = ay - cy;
  c->hz = az - cz;
  c->hh = c->hx * c->hx + c->hy * c->hy + c->hz * c->hz;
  c->cx = cx;
  c->cy = cy;
  c->cz = cz;
  c->mx = (cx + ax) >> 1;
  c->my = (cy + ay) >> 1;
  c->mz = (cz + az) >> 1;
  c->reach = (uint64_t)((rmax + 16) * (rmax + 16));
  uint64_t r2 = (uint64_t)((c->hh + 3) / 4 + rmax * rmax); /* >= R^2 */
  c->far = r2 + r2 / 8 + 2305;
}

static inline int out_of_reach(const gt_ray *r, int64_t hx, int64_t hy, int64_t hz, int64_t cx,
                               int64_t cy, int64_t cz, int64_t mx0, int64_t my0, int64_t mz0,
                               uint64_t reach, uint64_t far) {
  typedef unsigned __int128 u128;
  /* written out by component: the loops with rotating indices do not
   * unroll at -O2 and cost three times the arithmetic */
  int64_t ox = r->origin[0], oy = r->origin[1], oz = r->origin[2];
  int64_t dx = r->dir[0], dy = r->dir[1], dz = r->dir[2];
  int64_t dd = dx * dx + dy * dy + dz * dz;
  if (dd > ((int64_t)1 << 29)) /* |d| > 2^14.5: the bounds below need less */
    return 0;
  int64_t qx = cx - ox, qy = cy - oy, qz = cz - oz; /* base - origin */
  int64_t nx = dy * hz - dz * hy, ny = dz * hx - dx * hz, nz = dx * hy - dy * hx; /* d x H */
  int64_t qn = qx * nx + qy * ny + qz * nz;                                       /* < 2^48.1 */
  uint64_t nn = (uint64_t)(nx * nx) + (uint64_t)(ny * ny) + (uint64_t)(nz * nz);  /* < 2^62.6 */
  uint64_t aq = (uint64_t)(qn < 0 ? -qn : qn);
  /* |q . n| / |n|: the distance between the two lines (none if parallel);
   * it rules out most rays (four in five on SPD rings-7), so the second
   * test waits for it */
  if ((u128)aq * aq > (u128)reach * nn)
    return 1;
  /* |m x d| / |d|: the midpoint's distance from the ray's line */
  int64_t mx = mx0 - ox, my = my0 - oy, mz = mz0 - oz;
  int64_t ex = my * dz - mz * dy, ey = mz * dx - mx * dz, ez = mx * dy - my * dx; /* M x d */
  uint64_t mm = (uint64_t)(ex * ex) + (uint64_t)(ey * ey) + (uint64_t)(ez * ez);  /* < 2^62.6 */
  return (u128)mm > (u128)far * (uint64_t)dd;
}

static int cone_out_of_reach(const gt_ray *r, const gt_surface *s) {
  cone_reach c;
  reach_of(s, &c);
  return out_of_reach(r, c.hx, c.hy, c.hz, c.cx, c.cy, c.cz, c.mx, c.my, c.mz, c.reach, c.far);
}

void gt_cone_frame_of(const gt_surface *s, gt_cone_frame *f) {
  f->hh = cone_frame(s, f->H, f->W, f->cw, f->sw);
  int32_t rb = s->radius, ra = gt_cone_apex_radius(s);
  f->sl = (int32_t)gt_isqrt64((uint64_t)(f->hh + k_mul(ra - rb, ra - rb)) << 20); /* as below */
  cone_reach c;
  reach_of(s, &c);
  for (int a = 0; a < 3; a++)
    f->mid[a] = (int32_t)(a == 0 ? c.mx : a == 1 ? c.my : c.mz);
  f->reach = c.reach;
  f->far = c.far;
}

static int cone_kernel(const gt_ray *r, const gt_surface *s, const gt_cone_frame *f, gt_tval tmin,
                       gt_tval *t);

int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  return !cone_out_of_reach(r, s) && gt_hit_cone_full(r, s, tmin, t);
}

int gt_hit_cone_framed(const gt_ray *r, const gt_surface *s, const gt_cone_frame *f, gt_tval tmin,
                       gt_tval *t) {
  return !out_of_reach(r, f->H[0], f->H[1], f->H[2], s->center[0], s->center[1], s->center[2],
                       f->mid[0], f->mid[1], f->mid[2], f->reach, f->far) &&
         cone_kernel(r, s, f, tmin, t);
}

int gt_hit_cone_full(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  gt_cone_frame f;
  gt_cone_frame_of(s, &f);
  return cone_kernel(r, s, &f, tmin, t);
}

/* The kernel from the cone's frame (the host computes a stored cone's
 * frame once, at set-up: gt_node.c) */
static int cone_kernel(const gt_ray *r, const gt_surface *s, const gt_cone_frame *f, gt_tval tmin,
                       gt_tval *t) {
  const int32_t *W = f->W, *cw = f->cw, *sw = f->sw;
  int32_t q[3], d[3], U[3], V[3];
  int64_t w64[3], Z[6], x[2];
  int32_t rb = s->radius, ra = gt_cone_apex_radius(s);
  int64_t hh = f->hh;
#else
#if GT_M68K_KERNELS
/* The 68000's early miss (the host's, out_of_reach above, needs 128-bit
 * products and kept frames): a sphere about the axis's midpoint M (rounded
 * down: under a unit off) of radius b = ceil(|H|_1 / 2) + rmax + 7, at
 * least R + 6 (R = sqrt(|H|^2 / 4 + rmax^2), the frustum's farthest point
 * from the exact midpoint). The kernel accepts only points within 3 units
 * (and 2^-8) of the frustum, and gt_point_at's points lie within sqrt(3)
 * of the ray's line, so a line that passes farther than b from M, or
 * starts outside and moves away, holds no point the kernel accepts:
 * gt_sphere_disc's exact test (two mulu.w for most such rays, its 16-bit
 * miss test) refuses it without the cone's frame (two normalisations and
 * 64-bit divisions: about 88,000 cycles a test, the clock fit's mean before
 * this test, docs/fixed-point.md 4.1). */
static int cone_sphere_miss(const gt_ray *r, const gt_surface *s) {
  gt_surface ball;
  uint32_t h1 = 0, ra = gt_cone_apex_radius(s), rb = s->radius;
  for (int a = 0; a < 3; a++) {
    uint32_t ap = gt_cone_apex(s, a), c = s->center[a];
    ball.center[a] = (gt_coord)((ap + c) >> 1);
    h1 += ap > c ? ap - c : c - ap;
  }
  uint32_t b = (h1 + 1) / 2 + (ra > rb ? ra : rb) + 7;
  if (b > 65535)
    return 0;
  ball.radius = (gt_coord)b;
  int32_t out[2];
  int64_t disc;
  return !gt_sphere_disc(r, &ball, out, &disc);
}
#endif
int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
#if GT_M68K_KERNELS
  if (cone_sphere_miss(r, s))
    return 0;
#endif
  int32_t H[3], W[3], cw[4], sw[4], q[3], d[3], U[3], V[3];
  int64_t w64[3], Z[6], x[2];
  int32_t rb = s->radius, ra = gt_cone_apex_radius(s);
  int64_t hh = cone_frame(s, H, W, cw, sw);
#endif
  for (int a = 0; a < 3; a++) {
    q[a] = (int32_t)r->origin[a] - s->center[a]; /* |q| < 113512 */
    d[a] = r->dir[a];
  }
  /* The radial parts times c (x cW) and the axial parts times s (. sW):
   * c U (Q12 units) and s a at the origin, c V (Q30 per unit of t) and
   * sa = s ad; R = c rb + s a (Q12). */
  int32_t R = (int32_t)((k_mul(cw[3], rb) + cross_dot(q, cw, sw, w64)) >> 18);
  narrow(w64, 18, U);
  int32_t sa = (int32_t)(cross_dot(d, cw, sw, w64) >> 14);
  narrow(w64, 14, V);
  /* G(t) = |cU + t cV|^2 - (R + t sa)^2 = A t^2 + 2 B t + C, exactly for
   * these rounded inputs; B^2 - A C = |X|^2 - |Y|^2 with X = R cV - sa cU,
   * Y = cU x cV (docs/fixed-point.md), all Q42 (in Z). */
  int64_t B = cross_dot(U, V, V, Z + 3) - k_mul(R, sa); /* Q42 */
  int64_t A = k_dot3(V, V) - k_mul(sa, sa);             /* Q60 */
  int64_t C = k_dot3(U, U) - k_mul(R, R);               /* Q24 */
  int64_t m = 0;                                        /* the top bit of the largest |Z_i| */
  for (int a = 0; a < 6; a++) {
    if (a < 3)
      Z[a] = k_mul(R, V[a]) - k_mul(sa, U[a]);
    m |= Z[a] < 0 ? -Z[a] : Z[a];
  }
  int k = 0;
  for (; m >= ONE30; m >>= 1)
    k++;
  narrow(Z, k, U); /* below 2^30 now */
  narrow(Z + 3, k, V);
  int64_t disc = k_dot3(U, U) - k_dot3(V, V);
  if (disc < 0)
    return 0;
  int64_t sq = (int64_t)gt_isqrt64((uint64_t)disc) << k; /* Q42 */
  /* the roots C / Q and Q / A, Q = -(B + sign(B) sqrt(disc)): no
   * cancellation in either, and A = 0 (a ray along a generatrix) only
   * loses the far one */
  int64_t Q = B < 0 ? sq - B : -(B + sq);
  for (int i = 0; i < 2; i++)
    x[i] = cone_root(i ? Q : C, i ? A : Q);
  int o = x[1] < x[0]; /* try the nearer root first */
  /* the slant length l = sqrt(h^2 + (ra - rb)^2), Q10: only once a root
   * is in range (its square root costs as much as the roots) */
#if GT_CONE_REACH
  int32_t sl = f->sl; /* the slant length, kept with the frame */
#else
  int32_t sl = -1;
#endif
  for (int i = 0; i < 2; i++) {
    int64_t tt = x[i ^ o];
    if (!k_t_ok(tt, tmin))
      continue;
    if (sl < 0)
      sl = (int32_t)gt_isqrt64((uint64_t)(hh + k_mul(ra - rb, ra - rb)) << 20);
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
    int32_t rho = (int32_t)gt_isqrt64((uint64_t)k_dot3(U, U)) - (rb << 10);
    int64_t u = k_mul(cw[3], ax) + k_mul(sw[3], rho),
            e = k_mul(cw[3], rho) - k_mul(sw[3], ax); /* Q40 */
    if (u < 0 || u > k_mul(sl, 1 << 30) || (uint64_t)(e + ((int64_t)3 << 40)) > ((uint64_t)6 << 40))
      continue;
    *t = (gt_tval)tt;
    return 1;
  }
  return 0;
}

/* Outward: the gradient of G, c^2 rad - (c rb + s a) s W, with
 * c^2 rad = -(q x cW) x cW; Q13 units (the point is within 2^17.5 of the
 * base). */
void gt_cone_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  int64_t v[3];
  int32_t q[3], H[3], W[3], cw[4], sw[4], u[3];
  for (int a = 0; a < 3; a++)
    q[a] = p[a] - s->center[a];
  cone_frame(s, H, W, cw, sw);
  int32_t R = (int32_t)((k_mul(cw[3], s->radius) + cross_dot(q, cw, sw, v)) >> 17);
  narrow(v, 17, u);
  cross_dot(u, cw, sw, v);
  for (int a = 0; a < 3; a++)
    v[a] = -v[a] - k_mul(R, sw[a]); /* Q43 */
  if (!gt_fx_unit(v, n)) {          /* the tip of a cone */
    n[0] = 0;
    n[1] = 0;
    n[2] = GT_DIR_ONE;
  }
}

/* Bounding box of a cone: the box of its two end discs, each of half-width
 * r sqrt(1 - H_a^2 / hh) along axis a, rounded up (conservative). */
void gt_cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
  int32_t H[3];
  for (int a = 0; a < 3; a++)
    H[a] = (int32_t)gt_cone_apex(s, a) - s->center[a];
  int64_t hh = k_dot3(H, H);
  for (int a = 0; a < 3; a++) {
    /* the half-width of a unit disc, Q14, rounded up: (floor(sqrt(x)) +
     * 1)^2 > x; hh > 0 (base != apex, gt_wire.h) */
    uint32_t w = gt_isqrt64((uint64_t)((hh - k_mul(H[a], H[a])) * (1 << 28) / hh)) + 1;
    gt_pos eb = (gt_pos)((s->radius * w + 16383) >> 14);
    gt_pos ea = (gt_pos)((gt_cone_apex_radius(s) * w + 16383) >> 14);
    gt_pos b = s->center[a], p = gt_cone_apex(s, a);
    mn[a] = b - eb < p - ea ? b - eb : p - ea;
    mx[a] = b + eb > p + ea ? b + eb : p + ea;
  }
}

#endif
