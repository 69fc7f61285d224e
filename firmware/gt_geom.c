/*
 * gt_geom.c - ray geometry kernels, written once for the fixed-point
 * firmware and the double reference over the scalar arithmetic of
 * gt_kernel.h. The cone kernel, whose two builds share no algorithm, is in
 * gt_cone_fx.c and gt_cone_ref.c. Contracts: gt_geom.h; formats, ranges and
 * error bounds: docs/fixed-point.md.
 */
#include <stddef.h>

#include "gt_geom.h"
#include "gt_kernel.h"

unsigned gt_pixel_home(unsigned p, unsigned n, unsigned cells) {
#if GT_HOST_FAST
  if (cells == 1 && p < n) /* one node on the axis: (2p + 1) / 2n < 1, no division */
    return 0;
#endif
  return (unsigned)(((uint32_t)(2u * p + 1u) * cells) / (2u * (uint32_t)n));
}

unsigned gt_tile_start(unsigned k, unsigned n, unsigned cells) {
  uint32_t num = 2u * (uint32_t)n * k; /* smallest p with (2p+1) cells >= 2 n k */
  if (num <= cells)
    return 0;
  return (unsigned)((num - cells + 2u * cells - 1u) / (2u * cells));
}

static int bounds_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]);

/* In assembly on the 68000 (firmware/port/m68k/gt_fx68k.S), which reads
 * the ray's origin and direction at these offsets. */
#if GT_M68K_KERNELS
typedef char gt_point_at_layout[offsetof(gt_ray, origin) == 8 && offsetof(gt_ray, dir) == 14 &&
                                        sizeof(gt_coord) == 2 && sizeof(gt_dirc) == 2
                                    ? 1
                                    : -1];
#else
void gt_point_at(const gt_ray *r, gt_tval t, gt_pos p[3]) {
  for (int a = 0; a < 3; a++)
    p[a] = k_advance(r->origin[a], t, r->dir[a]);
}
#endif

void gt_cell_of(const uint8_t dims[3], const gt_pos p[3], uint8_t cell[3]) {
  for (int a = 0; a < 3; a++)
    cell[a] = k_cell_index(p[a], dims[a]);
}

gt_pos gt_cell_lo(unsigned k, unsigned n) {
  return k_cell_lo(k, n);
}

#if GT_REFERENCE
/* For d != 0: the t at which the ray's coordinate (from o) is past the
 * slab [lo(k), lo(k + 1)) of n (far = 1), or inside it (far = 0): the
 * crossing of the boundary the ray meets, 0 if it is there already. */
GT_NOINLINE static gt_wide slab_t(gt_wide o, gt_kint d, unsigned k, unsigned n, int far) {
  if (d > 0)
    return k_nonneg(k_cross_up(o, d, gt_cell_lo(k + (unsigned)far, n)));
  return k_nonneg(k_cross_down(o, d, gt_cell_lo(k + (unsigned)!far, n)));
}
#endif

#if !GT_REFERENCE
/* The fixed build's: the ray's origin is a stored coordinate (0..65535)
 * and a face b in [0, 65536], so the crossing of k_cross_up/k_cross_down
 * (moving up: ceil((b - o) 2^14 / d); down: floor((o - b) 2^14 / -d) + 1)
 * has a numerator below 2^31 and a divisor of at most 2^14: the same
 * quotient in 32-bit arithmetic (on the 68000 a 16-bit-divisor __udivsi3,
 * where the general form passed 64-bit values through two calls and
 * compared 64-bit times). */
GT_NOINLINE static uint32_t face_time(uint32_t o, int32_t d, uint32_t b) {
  uint32_t num, ad;
  if (d > 0) {
    if (o >= b)
      return 0;
    ad = (uint32_t)d;
    num = ((b - o) << 14) + ad - 1u;
  } else {
    if (o < b)
      return 0;
    ad = (uint32_t)-d;
    num = (o - b) << 14;
  }
  return k_divu32_u16(num, (uint16_t)ad) + (d < 0); /* |d| <= 2^15: a Q1.14 component */
}

gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                     int8_t step[3]) {
  gt_pos box[6];
  for (int a = 0; a < 3; a++) {
    box[a] = gt_cell_lo(cell[a], dims[a]);
    box[3 + a] = gt_cell_lo(cell[a] + 1u, dims[a]);
  }
  return gt_cell_exit_box(r, box, step);
}

gt_tval gt_cell_exit_box(const gt_ray *r, const gt_pos box[6], int8_t step[3]) {
  uint32_t ta[3], best = (uint32_t)GT_K_NEVER;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    uint32_t t = (uint32_t)GT_K_NEVER;
    if (d)
      t = face_time(r->origin[a], d, (uint32_t)box[d > 0 ? 3 + a : a]);
    ta[a] = t;
    if (t < best)
      best = t;
  }
  for (int a = 0; a < 3; a++)
    step[a] =
        (int8_t)(ta[a] == best && best != (uint32_t)GT_K_NEVER ? (r->dir[a] > 0 ? 1 : -1) : 0);
  return (gt_tval)best;
}
#else
gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                     int8_t step[3]) {
  gt_wide ta[3];
  gt_wide best = GT_K_NEVER;
  for (int a = 0; a < 3; a++) {
    gt_kint d = r->dir[a];
    ta[a] = d ? slab_t(r->origin[a], d, cell[a], dims[a], 1) : GT_K_NEVER;
    if (ta[a] < best)
      best = ta[a];
  }
  for (int a = 0; a < 3; a++)
    step[a] = (int8_t)(ta[a] == best && best != GT_K_NEVER ? (r->dir[a] > 0 ? 1 : -1) : 0);
  return k_tval(best);
}
#endif

gt_tval gt_box_exit(const gt_ray *r, const gt_pos lo[3], const gt_pos hi[3]) {
#if !GT_REFERENCE
  /* A face in [0, 65536] (every octree leaf's) by face_time's 32-bit
   * division; any other by the general crossing; the same times. */
  uint32_t best = (uint32_t)GT_K_NEVER;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    if (!d)
      continue;
    gt_pos b = d > 0 ? hi[a] : lo[a];
    uint32_t t = b >= 0 && b <= GT_CUBE ? face_time(r->origin[a], d, (uint32_t)b)
                                        : (uint32_t)k_tval(cross_time(r->origin[a], d, b));
    if (t < best)
      best = t;
  }
  return (gt_tval)best;
#else
  gt_wide best = GT_K_NEVER;
  for (int a = 0; a < 3; a++) {
    gt_kint d = r->dir[a];
    gt_wide ta = d > 0   ? k_cross_up(r->origin[a], d, hi[a])
                 : d < 0 ? k_cross_down(r->origin[a], d, lo[a])
                         : GT_K_NEVER;
    if (ta < best)
      best = ta;
  }
  return k_leaf_exit(best);
#endif
}

gt_tval gt_cell_enter(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3]) {
#if !GT_REFERENCE
  /* the face it enters through on each axis, by face_time (gt_cell_exit) */
  uint32_t best = 0;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    uint32_t s =
        d ? face_time(r->origin[a], d, (uint32_t)gt_cell_lo(cell[a] + (d < 0), dims[a])) : 0;
    if (s > best)
      best = s;
  }
  return (gt_tval)best;
#else
  gt_wide best = 0;
  for (int a = 0; a < 3; a++) {
    gt_kint d = r->dir[a];
    gt_wide s = d ? slab_t(r->origin[a], d, cell[a], dims[a], 0) : 0;
    if (s > best)
      best = s;
  }
  return k_transit_entry(best);
#endif
}

/* Solve a t^2 + 2 bd t + cc = 0 (a = |d|^2, exactly, in the fixed build:
 * |oc| < 2^17, so |bd| < 2^31 and bd^2, a*cc < 2^62; the discriminant is
 * exact and only its square root and the final division round). */
/* (On the 68000 the set-up is gt_sphere_disc, in assembly: gt_geom.h.) */

int gt_hit_sphere_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                         gt_tval *t) {
#if GT_M68K_KERNELS
  int32_t bd_a[2];
  gt_wide disc;
  if (!gt_sphere_disc(r, s, bd_a, &disc))
    return 0;
  gt_wide bd = bd_a[0], a = bd_a[1];
#else
  gt_kint oc[3], d[3];
  for (int i = 0; i < 3; i++) {
    oc[i] = (gt_kint)r->origin[i] - s->center[i];
    d[i] = r->dir[i];
  }
  gt_wide bd = k_sphere_bd(oc, d);
  gt_wide a = k_dir_norm2(d);
  gt_wide cc = k_sphere_cc(oc, s->radius);
  if (cc > 0 && bd > 0)
    return 0; /* origin outside and moving away */
  gt_wide disc = bd * bd - a * cc;
  if (disc < 0)
    return 0;
#endif
#if !GT_REFERENCE
  /* A sphere wholly past the bound, refused before the root and the
   * division: disc = bd^2 - a |oc|^2 + a r^2 <= a r^2 (Cauchy-Schwarz on
   * the integer vectors), so sqrt(disc) <= (2^14 + 2) r while a <=
   * (2^14 + 2)^2, as for any unit direction (docs/fixed-point.md 6.3);
   * the near root's numerator -bd - sq is then at least L = -bd -
   * 16386 r, and L >= (tmax + 1) (2^14 + 5) gives L 2^14 >= (tmax + 1) a:
   * the near root is past tmax, where the loop below returns 0 too. In
   * 32 bits: -bd < 2^31 and 16386 r < 2^30, and the test can hold only
   * while (tmax + 1) 16389 < 2^31. About 60 cycles on the 68000, against
   * the root and the division's 2,400. */
  uint32_t after = (uint32_t)tmax + 1u; /* 0 for tmax = -1: a root >= 0 is past it */
  if (bd < 0 && after < 131000u && (uint32_t)a <= 268500996u &&
      (uint32_t)-bd >= (after << 14) + after * 5u + k_mulu16((uint16_t)s->radius, 16386u))
    return 0;
#endif
  gt_wide sq = k_sqrt(disc);
  for (int k = 0; k < 2; k++) { /* the near root, then the far one */
    gt_wide tt = k_root(k ? sq - bd : -bd - sq, a);
    if (tt > (gt_wide)tmax)
      return 0; /* and the far root is not nearer */
    if (k_t_ok(tt, tmin)) {
      *t = (gt_tval)tt;
      return 1;
    }
  }
  return 0;
}

int gt_hit_polygon_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                          gt_tval *t) {
  gt_kdot den = k_plane_den(s->normal, r->dir);
  if (den == 0)
    return 0;
  gt_wide num = (gt_wide)s->offset - k_dot_coord(s->normal, r->origin);
#if GT_HOST_FAST && !GT_REFERENCE
  /* The host's form: tt = trunc(num 2^14 / den) is in range (k_t_ok: tmin
   * < tt <= GT_T_MAX, and tt <= tmax) exactly when num and den have one
   * sign and (tmin + 1) |den| <= |num 2^14| < (tmax + 1) |den|: decided by
   * multiplies (below 2^51), so the division is made only for a t that
   * counts, not for the planes behind the ray or beyond reach (half the
   * tests). */
  if (tmin >= 0) {
    int64_t nq = num * GT_DIR_ONE;
    uint64_t an = (uint64_t)(nq < 0 ? -nq : nq), ad = (uint64_t)(den < 0 ? -(int64_t)den : den);
    if ((nq < 0) != (den < 0) || an < (uint64_t)(tmin + 1) * ad || an >= (uint64_t)(tmax + 1) * ad)
      return 0;
  }
  gt_wide tt = k_plane_t(num, den);
#elif !GT_REFERENCE
  /* The 68000's short form of that: a plane behind the ray or through its
   * origin (num 0, or num and den of opposite signs) gives tt <= 0 <=
   * tmin, refused without the 64-bit division (half the planes). */
  gt_wide tt;
  if (tmin >= 0) {
    if (num == 0 || (num < 0) != (den < 0))
      return 0;
    /* and one met beyond tmax, tt >= tmax + 1, exactly when |num| 2^14 >=
     * (tmax + 1) |den|: one product (21 x 30 bits) where the division and
     * the fan test would follow (most planes a ray meets lie beyond the
     * volume's exit); then tt is the magnitudes' quotient */
    uint64_t an = (uint64_t)(num < 0 ? -num : num) << 14;
    uint32_t ad = (uint32_t)(den < 0 ? -den : den);
    if (an >= (uint64_t)k_mul((gt_kint)tmax + 1, (gt_kint)ad))
      return 0;
    /* the quotient is below tmax + 1 <= 2^31: a 64 / 32-bit division.
     * (A bound below -1, which the node never passes, makes the product
     * negative and the quotient possibly wrong; but any tt >= 0 is past
     * such a bound and refused below.) */
    tt = (gt_wide)k_udiv64_32(an, ad);
  } else {
    tt = k_plane_t(num, den);
  }
#else
  gt_wide tt = k_plane_t(num, den);
#endif
  if (!k_t_ok(tt, tmin) || tt > (gt_wide)tmax)
    return 0;
  *t = (gt_tval)tt; /* before the fan test: the node's work counters see that it ran */
  gt_pos p[3];
  gt_point_at(r, (gt_tval)tt, p);
  return k_in_polygon(s, p);
}

void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  if (s->kind == GT_SURF_POLYGON) {
    n[0] = s->normal[0];
    n[1] = s->normal[1];
    n[2] = s->normal[2];
    return;
  }
#if GT_OPT_CONES
  if (s->kind == GT_SURF_CONE) {
    gt_cone_normal(s, p, n);
    return;
  }
#endif
  gt_wide v[3];
  for (int a = 0; a < 3; a++)
    v[a] = (gt_wide)(p[a] - s->center[a]);
  if (!k_unit(v, n)) { /* the centre of a sphere */
    n[0] = 0;
    n[1] = 0;
    n[2] = GT_K_DIR_ONE;
  }
}

#if GT_OPT_SMOOTH
/* Barycentric weights of p in the triangle's dominant-plane projection:
 * each a 2D cross product (exact in the fixed build: coordinate
 * differences < 2^18, products < 2^36), clamped at 0 so a point just
 * outside takes the nearest edge's normal. The sum of the three weighted
 * normals is then normalised as any direction (docs/fixed-point.md,
 * "Smooth shading"). */
int gt_smooth_normal(const gt_surface *s, const gt_pos p[3], const gt_dirc facing[3],
                     gt_dirc ns[3]) {
  if (s->kind != GT_SURF_POLYGON || !(s->flags & GT_SURF_SMOOTH) || s->nverts != 3)
    return 0;
  const gt_dirc(*vn)[3] = gt_surface_vnormals(s);
  int u = s->axis_u, v = s->axis_v;
  gt_wide w[3];
  gt_wide sum = 0;
  for (int k = 0; k < 3; k++) {
    const gt_coord *b = s->verts[(k + 1) % 3], *c = s->verts[(k + 2) % 3];
    gt_kint bu = b[u] - p[u], bv = b[v] - p[v], cu = c[u] - p[u], cv = c[v] - p[v];
    w[k] = k_mul(bu, cv) - k_mul(bv, cu);
    sum += w[k];
  }
  if (sum == 0)
    return 0;
  gt_wide m = 0;
  for (int k = 0; k < 3; k++) {
    if (sum < 0)
      w[k] = -w[k];
    if (w[k] < 0)
      w[k] = 0;
    m = k_accum(m, w[k]);
  }
  if (m == 0)
    return 0;
  k_fit_weights(w, m);
  gt_wide n[3];
  for (int a = 0; a < 3; a++)
    n[a] = k_blend(w, vn, a);
  gt_dirc out[3];
  if (!k_unit(n, out))
    return 0;
  gt_kdot side = k_dir_dot(out, facing);
  for (int a = 0; a < 3; a++)
    ns[a] = (gt_dirc)(side < 0 ? -out[a] : out[a]);
  return 1;
}
#endif

/* The eye ray from o along v (unnormalised): its unit direction and
 * where it enters the cube; 0 if it misses the cube. */
static int eye_entry(const gt_wpos o[3], gt_wide v[3], gt_ray *r);

#if GT_REFERENCE
int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  gt_kint ki = k_pixel_offset(i, c->width), kj = k_pixel_offset(j, c->height);
  gt_wide v[3];
  gt_wpos o[3];
  for (int a = 0; a < 3; a++) { /* |ki|, |kj| < 2^13 */
    v[a] = c->forward[a] + k_mul(ki, c->right[a]) + k_mul(kj, c->down[a]);
    o[a] = c->eye[a];
  }
  return eye_entry(o, v, r);
}
#else
/* The pixel centre through gt_eye_ray_at: exactly the products
 * ki * right + kj * down (the sum times 65536, shifted back), in one copy
 * of the code on the 68000. */
int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  return gt_eye_ray_at(c, k_pixel_offset(i, c->width) * 65536, k_pixel_offset(j, c->height) * 65536,
                       0, r);
}

int gt_eye_ray_at(const gt_camera *c, int32_t qi, int32_t qj, const int32_t *lens, gt_ray *r) {
  gt_wide v[3];
  gt_wpos o[3];
  for (int a = 0; a < 3; a++) { /* |qi|, |qj| < 2^29: the products fit 61 bits */
    gt_wide d = k_mul(qi, c->right[a]) + k_mul(qj, c->down[a]);
    o[a] = c->eye[a];
#if GT_OPT_DOF
    /* A thin lens (docs/sampling.md, "Depth of field"): the ray leaves the
     * lens point eye + lens_radius (x, y) and goes to where the ray through
     * the lens centre meets the focal plane, so its direction loses
     * lens_slope (x, y) = lens_radius (x, y) |forward| / focus. The lens
     * lies in the plane of the array's x and y axes, the host's camera
     * right and down. |x|, |y| <= 2^16: the products fit 47 bits. */
    if (lens && a < 2) {
      o[a] += (gt_wpos)(k_mul(lens[a], c->lens_radius) >> 16);
      d -= k_mul(lens[a], c->lens_slope);
    }
#else
    (void)lens;
#endif
    v[a] = c->forward[a] + (d >> 16);
  }
  return eye_entry(o, v, r);
}
#endif

static int eye_entry(const gt_wpos o3[3], gt_wide v[3], gt_ray *r) {
  if (!k_unit(v, r->dir))
    return 0;
  /* the entry into the cube (slab 0 of 1 on every axis): t = 0 when the
   * eye is inside */
  gt_wide tin = 0, tout = GT_K_WIDE_MAX;
  for (int a = 0; a < 3; a++) {
    gt_wide o = o3[a];
    gt_kint d = r->dir[a];
    if (d == 0) {
      if (o < 0 || o >= GT_CUBE)
        return 0;
      continue;
    }
#if !GT_REFERENCE /* the cube's faces are 0 and 2^16: no cell boundary to divide out */
    gt_wide e = cross_time(o, d, d > 0 ? 0 : GT_CUBE), x = cross_time(o, d, d > 0 ? GT_CUBE : 0);
#else
    gt_wide e = slab_t(o, d, 0, 1, 0), x = slab_t(o, d, 0, 1, 1);
#endif
    if (e > tin)
      tin = e;
    if (x < tout)
      tout = x;
  }
  if (tin >= tout)
    return 0;
  for (int a = 0; a < 3; a++)
    r->origin[a] = k_entry_coord(o3[a], tin, r->dir[a]);
  return 1;
}

void gt_coord_from_pos(const gt_pos p[3], gt_coord out[3]) {
  for (int a = 0; a < 3; a++)
    out[a] = k_coord(p[a]);
}

int gt_sphere_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  gt_kint d[3];
  for (int a = 0; a < 3; a++) {
    gt_kint c = s->center[a];
    d[a] = c < lo[a] ? lo[a] - c : (c > hi[a] ? c - hi[a] : 0);
  }
  return k_dot3(d, d) <= k_mul(s->radius, s->radius);
}

#if GT_OPT_EXACT_OVERLAP
/* Separating-axis test of triangle t against the box: its bounding box
 * (the box's three axes), its normal (k_fit_axis), and each edge crossed
 * with each box axis: all the candidate axes, so the answer is exact (in
 * the fixed build but for the normal's halving: a fraction of a unit, only
 * for triangles more than 2^15 units across). */
static int triangle_box_overlap(const gt_coord *const t[3], const gt_pos lo[3],
                                const gt_pos hi[3]) {
  gt_kint e[3][3], w[3];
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
      e[i][a] = (gt_kint)t[i == 2 ? 0 : i + 1][a] - t[i][a];
  }
  gt_wide nn[3];
  for (int a = 0; a < 3; a++) {
    int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
    nn[a] = k_mul(e[0][b], e[1][c]) - k_mul(e[0][c], e[1][b]);
  }
  k_fit_axis(nn, w);
  if ((w[0] != 0 || w[1] != 0 || w[2] != 0) && k_axis_separates(t, w, lo, hi))
    return 0;
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 3; a++) { /* e_i x unit_a */
      int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
      w[a] = 0;
      w[b] = e[i][c];
      w[c] = -e[i][b];
      if ((w[b] != 0 || w[c] != 0) && k_axis_separates(t, w, lo, hi))
        return 0;
    }
  return 1;
}

#if GT_BOX_FAST
/* The host's form of triangle_box_overlap, the same answer: after the
 * bounding box, a vertex in the box is a meeting found without the axes
 * (the triangle holds it: no axis can separate); else the same axes in the same order with the same
 * products, the box coordinates taken from t[0] once, and for an edge axis (two components, the
 * third 0) only the two terms that are not 0. */
static int triangle_box_overlap_fast(const gt_coord *const t[3], const gt_pos lo[3],
                                     const gt_pos hi[3]) {
  int32_t e[3][3], v1[3], v2[3], bl[3], bh[3];
  for (int a = 0; a < 3; a++) {
    int32_t t0 = t[0][a], t1 = t[1][a], t2 = t[2][a];
    int32_t mn = t0 < t1 ? t0 : t1, mx = t0 < t1 ? t1 : t0;
    mn = t2 < mn ? t2 : mn;
    mx = t2 > mx ? t2 : mx;
    if (mx < lo[a] || mn > hi[a])
      return 0;
  }
  for (int i = 0; i < 3; i++)
    if (t[i][0] >= lo[0] && t[i][0] <= hi[0] && t[i][1] >= lo[1] && t[i][1] <= hi[1] &&
        t[i][2] >= lo[2] && t[i][2] <= hi[2])
      return 1;
  for (int a = 0; a < 3; a++) {
    int32_t t0 = t[0][a], t1 = t[1][a], t2 = t[2][a];
    v1[a] = t1 - t0;
    v2[a] = t2 - t0;
    e[0][a] = v1[a];
    e[1][a] = t2 - t1;
    e[2][a] = t0 - t2;
    bl[a] = lo[a] - t0;
    bh[a] = hi[a] - t0;
  }
  gt_wide nn[3];
  gt_kint w[3];
  for (int a = 0; a < 3; a++) {
    int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
    nn[a] = k_mul(e[0][b], e[1][c]) - k_mul(e[0][c], e[1][b]);
  }
  k_fit_axis(nn, w);
  if (w[0] != 0 || w[1] != 0 || w[2] != 0) {
    int64_t p1 = k_dot3(v1, w), p2 = k_dot3(v2, w);
    int64_t pmin = p1 < 0 ? p1 : 0, pmax = p1 > 0 ? p1 : 0, bmin = 0, bmax = 0;
    pmin = p2 < pmin ? p2 : pmin;
    pmax = p2 > pmax ? p2 : pmax;
    for (int a = 0; a < 3; a++) {
      int64_t x = k_mul(bl[a], w[a]), y = k_mul(bh[a], w[a]);
      bmin += x < y ? x : y;
      bmax += x < y ? y : x;
    }
    if (pmax < bmin || bmax < pmin)
      return 0;
  }
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 3; a++) { /* e_i x unit_a: w[a] = 0, w[b] = e_i[c], w[c] = -e_i[b] */
      int b = a == 2 ? 0 : a + 1, c = b == 2 ? 0 : b + 1;
      int32_t wb = e[i][c], wc = -e[i][b];
      if (wb == 0 && wc == 0)
        continue;
      int64_t p1 = k_mul(v1[b], wb) + k_mul(v1[c], wc), p2 = k_mul(v2[b], wb) + k_mul(v2[c], wc);
      int64_t pmin = p1 < 0 ? p1 : 0, pmax = p1 > 0 ? p1 : 0;
      pmin = p2 < pmin ? p2 : pmin;
      pmax = p2 > pmax ? p2 : pmax;
      int64_t xb = k_mul(bl[b], wb), yb = k_mul(bh[b], wb), xc = k_mul(bl[c], wc),
              yc = k_mul(bh[c], wc);
      int64_t bmin = (xb < yb ? xb : yb) + (xc < yc ? xc : yc);
      int64_t bmax = (xb < yb ? yb : xb) + (xc < yc ? yc : xc);
      if (pmax < bmin || bmax < pmin)
        return 0;
    }
  return 1;
}
#endif

/* A polygon meets the box if one of its fan triangles (v0, vi, vi+1)
 * does: exact for triangles and convex polygons (also when rounding has
 * left their vertices slightly off one plane: each fan triangle is
 * planar), conservative for a concave polygon, whose fan covers more than
 * the polygon. Never drops a polygon that meets the box. */
#if GT_BOX_FAST
int gt_polygon_box_overlap_portable(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
#else
int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
#endif
  if (!bounds_overlap(s, lo, hi))
    return 0;
  for (unsigned i = 1; i + 1 < s->nverts; i++) {
    const gt_coord *const t[3] = {s->verts[0], s->verts[i], s->verts[i + 1]};
    if (triangle_box_overlap(t, lo, hi))
      return 1;
  }
  return 0;
}

#if GT_BOX_FAST
/* The host's form: the bounding box without a branch per vertex, then the
 * fan triangles by triangle_box_overlap_fast. */
int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  if (s->nverts == 3) { /* the triangle's own test has its bounding box first */
    const gt_coord *const t[3] = {s->verts[0], s->verts[1], s->verts[2]};
    return triangle_box_overlap_fast(t, lo, hi);
  }
  for (int a = 0; a < 3; a++) {
    int32_t mn = s->verts[0][a], mx = mn;
    for (unsigned k = 1; k < s->nverts; k++) {
      int32_t v = s->verts[k][a];
      mn = v < mn ? v : mn;
      mx = v > mx ? v : mx;
    }
    if (mx < lo[a] || mn > hi[a])
      return 0;
  }
  for (unsigned i = 1; i + 1 < s->nverts; i++) {
    const gt_coord *const t[3] = {s->verts[0], s->verts[i], s->verts[i + 1]};
    if (triangle_box_overlap_fast(t, lo, hi))
      return 1;
  }
  return 0;
}
#endif
#else
/* Without the exact test a polygon is kept wherever its bounding box
 * meets the box: conservative (more surfaces stored, the same picture). */
int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  return bounds_overlap(s, lo, hi);
}
#endif

gt_tval gt_distance_to(const gt_coord o[3], const gt_wpos q[3]) {
  gt_wide sq = 0;
  for (int a = 0; a < 3; a++) {
    gt_wide d = (gt_wide)q[a] - o[a];
    sq += d * d;
  }
  return k_distance(sq);
}

int gt_direction_to(const gt_coord o[3], const gt_wpos q[3], gt_dirc d[3]) {
  gt_wide v[3];
  for (int a = 0; a < 3; a++)
    v[a] = (gt_wide)q[a] - o[a];
  return k_unit(v, d);
}

#if GT_OPT_MOTION
void gt_surface_at(const gt_surface *s, unsigned t, gt_surface *m, gt_coord (*vbuf)[3]) {
  gt_pos d[3];
  gt_coord(*v)[3] = s->verts;
  /* its reference point's displacement at t, toward its end point, which
   * lies after its vertex slots (gt_types.h; a sphere's or cone's verts[0]) */
  unsigned slots = gt_surface_vert_slots(s), nv = s->nverts;
  const gt_coord *ref = gt_surface_ref_point(s);
  for (int a = 0; a < 3; a++)
    d[a] = k_motion_step(t, ref[a], v[slots][a]);
  *m = *s; /* (m may be s); its GT_SURF_MOVING stays: it is only tested and shaded */
  if (m->kind == GT_SURF_POLYGON) {
    /* the vertices moved, a smooth triangle's normals as they were, and
     * the plane by N . d (in the offset's units: exact, and within 32
     * bits since the moved plane passes through the cube) */
    for (unsigned k = 0; k < slots; k++)
      for (int a = 0; a < 3; a++)
        vbuf[k][a] = (gt_coord)(v[k][a] + (k < nv ? d[a] : 0));
    m->verts = vbuf;
    m->offset = k_plane_moved(m->offset, m->normal, d);
    return;
  }
  for (int a = 0; a < 3; a++) {
    m->center[a] = (gt_coord)(m->center[a] + d[a]);
    if (m->kind == GT_SURF_CONE) /* its apex (gt_cone_apex) moves with it */
      m->normal[a] = (gt_dirc)(m->normal[a] + d[a]);
  }
}
#endif

static void still_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
#if GT_OPT_CONES
  if (s->kind == GT_SURF_CONE) {
    gt_cone_bounds(s, mn, mx);
    return;
  }
#endif
  for (int a = 0; a < 3; a++) {
    if (s->kind == GT_SURF_POLYGON) {
      mn[a] = mx[a] = s->verts[0][a];
      for (unsigned k = 1; k < s->nverts; k++) {
        if (s->verts[k][a] < mn[a])
          mn[a] = s->verts[k][a];
        if (s->verts[k][a] > mx[a])
          mx[a] = s->verts[k][a];
      }
    } else { /* a sphere (and, in a build without cones, a cone's base) */
      mn[a] = (gt_pos)s->center[a] - (gt_pos)s->radius;
      mx[a] = (gt_pos)s->center[a] + (gt_pos)s->radius;
    }
  }
}

void gt_surface_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
  still_bounds(s, mn, mx);
#if GT_OPT_MOTION
  if (s->flags & GT_SURF_MOVING) { /* the box swept to its end point (no instant goes past it) */
    const gt_coord *ref = gt_surface_ref_point(s), *end = s->verts[gt_surface_motion_slot(s)];
    for (int a = 0; a < 3; a++) {
      gt_pos d = (gt_pos)end[a] - (gt_pos)ref[a];
      *(d < 0 ? &mn[a] : &mx[a]) += d;
    }
  }
#endif
}

static int bounds_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  gt_pos mn[3], mx[3];
  gt_surface_bounds(s, mn, mx);
  for (int a = 0; a < 3; a++)
    if (mx[a] < lo[a] || mn[a] > hi[a])
      return 0;
  return 1;
}

#if !GT_OPT_CONES
/* A node built without cones never holds one: gt_unpack_surface refuses
 * them (GT_ENOTSUP). Host tools built so (a gt_opts_local.h for every
 * build) see no cone. */
int gt_hit_cone(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  (void)r;
  (void)s;
  (void)tmin;
  (void)t;
  return 0;
}
#endif

/* Indexed by GT_SURF_* - 1 (the decoders make no other kinds). A cone's
 * storage test is the box of its end discs. */
static int (*const box_fns[3])(const gt_surface *, const gt_pos *, const gt_pos *) = {
    gt_sphere_box_overlap, gt_polygon_box_overlap, bounds_overlap};

int gt_surface_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
#if GT_OPT_MOTION
  if (s->flags & GT_SURF_MOVING) /* its swept box: conservative */
    return bounds_overlap(s, lo, hi);
#endif
  return box_fns[s->kind - 1](s, lo, hi);
}

int gt_hit_surface_within(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                          gt_tval *t) {
  if (s->kind == GT_SURF_SPHERE)
    return gt_hit_sphere_within(r, s, tmin, tmax, t);
  if (s->kind == GT_SURF_POLYGON)
    return gt_hit_polygon_within(r, s, tmin, tmax, t);
  return gt_hit_cone(r, s, tmin, t) && *t <= tmax;
}
