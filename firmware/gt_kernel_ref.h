/*
 * gt_kernel_ref.h - the kernels' scalar arithmetic in the double-precision
 * reference build (included by gt_kernel.h only): the names of
 * gt_kernel_fx.h, with no quantisation. Where floating point cannot be
 * exact (a time exactly on a boundary), the helper says how it steps past.
 */
#ifndef GT_KERNEL_REF_H
#define GT_KERNEL_REF_H

#include <math.h>
#include <stdint.h>

typedef double gt_kint;
typedef double gt_wide;
typedef double gt_kdot;
typedef double gt_kcos;
typedef double gt_klevel;
typedef double gt_kshare;

#define GT_K_NEVER HUGE_VAL
#define GT_K_WIDE_MAX HUGE_VAL
#define GT_K_DIR_ONE 1.0

static inline gt_wide k_mul(gt_kint a, gt_kint b) {
  return a * b;
}
static inline gt_wide k_dot3(const gt_kint a[3], const gt_kint b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline int k_unit(gt_wide v[3], gt_dirc out[3]) {
  double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (len == 0)
    return 0;
  out[0] = v[0] / len;
  out[1] = v[1] / len;
  out[2] = v[2] / len;
  return 1;
}
static inline int k_t_ok(gt_wide t, gt_tval tmin) {
  return t > tmin;
}

/* ---- points, cells and crossing times ---- */

static inline gt_pos k_advance(gt_coord o, gt_tval t, gt_dirc d) {
  return o + t * d;
}

static inline uint8_t k_cell_index(gt_pos p, unsigned n) {
  double c = floor(p * n / GT_CUBE);
  if (c < 0)
    c = 0;
  if (c > n - 1)
    c = n - 1;
  return (uint8_t)c;
}

static inline gt_pos k_cell_lo(unsigned k, unsigned n) {
  return (double)k * GT_CUBE / n;
}

/* The t at which the coordinate from o reaches boundary b, moving up or
 * down (negative if it is past it already). */
static inline gt_wide k_cross_up(gt_wide o, gt_kint d, gt_wide b) {
  return (b - o) / d;
}
static inline gt_wide k_cross_down(gt_wide o, gt_kint d, gt_wide b) {
  return (b - o) / d;
}
static inline gt_wide k_nonneg(gt_wide t) {
  return t < 0 ? 0 : t;
}

static inline gt_tval k_tval(gt_wide t) {
  return t;
}
/* A hair past the boundary, so the point there lies in the next leaf. */
static inline gt_tval k_leaf_exit(gt_wide t) {
  return t < 0 ? 0 : t * (1 + 1e-12) + 1e-9;
}
/* A transit hop takes the cell of the point at this t. Exactly on the
 * boundaries, rounding could put it back in the cell the ray came from,
 * which sends it back again, forever (a ray through a corner, as in a
 * symmetric scene): step 1e-7 units past them. The fixed build's floor
 * arithmetic is exact and needs no such step. */
static inline gt_tval k_transit_entry(gt_wide t) {
  return t > 0 ? t * (1 + 1e-12) + 1e-9 : t;
}

static inline gt_coord k_coord(gt_pos p) {
  return p < 0 ? 0 : (p > GT_CUBE ? GT_CUBE : p);
}

static inline gt_coord k_entry_coord(gt_wpos eye, gt_wide tin, gt_dirc d) {
  return k_coord(eye + tin * d);
}

static inline gt_kint k_pixel_offset(unsigned i, unsigned n) {
  return 2.0 * i + 1 - n;
}

/* ---- roots and distances ---- */

static inline gt_wide k_sqrt(gt_wide x) {
  return sqrt(x);
}
static inline gt_tval k_distance(gt_wide sq) {
  return sqrt(sq);
}

/* Sphere: directions are unit, so the quadratic's leading coefficient is
 * 1 (and multiplying or dividing by it is exact). */
static inline gt_wide k_dir_norm2(const gt_kint d[3]) {
  (void)d;
  return 1;
}
static inline gt_wide k_sphere_bd(const gt_kint oc[3], const gt_kint d[3]) {
  return k_dot3(oc, d);
}
static inline gt_wide k_sphere_cc(const gt_kint oc[3], gt_coord radius) {
  return k_dot3(oc, oc) - k_mul(radius, radius);
}
static inline gt_wide k_root(gt_wide x, gt_wide a) {
  (void)a;
  return x;
}

static inline gt_kdot k_plane_den(const gt_dirc n[3], const gt_dirc d[3]) {
  return n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
}
static inline gt_wide k_dot_coord(const gt_dirc n[3], const gt_coord o[3]) {
  return n[0] * o[0] + n[1] * o[1] + n[2] * o[2];
}
static inline gt_wide k_plane_t(gt_wide num, gt_kdot den) {
  return num / den;
}
/* motion blur: the displacement at instant t (Q16) of a point moving r to e */
static inline gt_pos k_motion_step(unsigned t, gt_coord r, gt_coord e) {
  return t / 65536.0 * (e - r);
}
static inline double k_plane_moved(double off, const gt_dirc n[3], const gt_pos d[3]) {
  return off + n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
}
/* even-odd crossing test in the dominant plane */
static inline int k_in_polygon(const gt_surface *s, const gt_pos p[3]) {
  int u = s->axis_u, v = s->axis_v, inside = 0;
  for (unsigned i = 0, j = s->nverts - 1u; i < s->nverts; j = i++) {
    double ui = s->verts[i][u], vi = s->verts[i][v], uj = s->verts[j][u], vj = s->verts[j][v];
    if ((vi > p[v]) != (vj > p[v]) && p[u] < (uj - ui) * (p[v] - vi) / (vj - vi) + ui)
      inside = !inside;
  }
  return inside;
}

/* ---- smooth normals: m is the sum of the clamped weights ---- */

static inline gt_wide k_accum(gt_wide m, gt_wide w) {
  return m + w;
}
static inline void k_fit_weights(gt_wide w[3], gt_wide m) {
  (void)w;
  (void)m;
}
static inline gt_wide k_blend(const gt_wide w[3], const gt_dirc (*vn)[3], int a) {
  return w[0] * vn[0][a] + w[1] * vn[1][a] + w[2] * vn[2][a];
}
static inline gt_kdot k_dir_dot(const gt_dirc a[3], const gt_dirc b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* ---- the exact overlap test of set-up (vertices are exact) ---- */

static inline void k_fit_axis(gt_wide nn[3], gt_kint w[3]) {
  for (int k = 0; k < 3; k++)
    w[k] = nn[k];
}

static inline int k_axis_separates(const gt_coord *const t[3], const gt_kint w[3],
                                   const gt_pos lo[3], const gt_pos hi[3]) {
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

/* ---- shading ---- */

static inline gt_kcos k_cos(gt_kdot x) {
  return x;
}
static inline gt_kcos k_cos_facing(gt_kdot dn) {
  return fabs(dn);
}

static inline gt_rlight k_ambient(gt_weight w, gt_coef color, gt_coef kd, gt_coef ambient) {
  return w * color * kd * ambient;
}

static inline gt_klevel k_diffuse(gt_coef kd, gt_kcos ndotl) {
  return kd * ndotl;
}

static inline gt_kcos k_phong_cos(gt_kcos ndotl, gt_kcos nv, const gt_dirc L[3],
                                  const gt_dirc d[3]) {
  return 2 * ndotl * nv + k_dir_dot(L, d);
}
static inline gt_klevel k_specular(gt_coef ks, gt_kcos rv, uint16_t shine) {
  return ks * pow(rv > 1 ? 1 : rv, shine);
}

static inline gt_weight k_shadow_weight(gt_weight w, gt_coef light, gt_coef color,
                                        gt_klevel diffuse, gt_klevel spec) {
  double x = w * light * (color * diffuse + spec);
  return x > 1 ? 1 : x;
}

static inline gt_weight k_weight_scaled(gt_weight w, gt_kshare k) {
  double x = w * k;
  return x > 1 ? 1 : x;
}
/* Not clamped, as the reference always has been: a transmission above 1
 * passes on more than the ray's weight. */
static inline gt_weight k_weight_refracted(gt_weight w, gt_coef t) {
  return w * t;
}

static inline int k_refraction(double material_ior, int entering, gt_kdot dn, const gt_dirc d[3],
                               const gt_dirc n[3], gt_wide v[3]) {
  (void)dn;
  double eta = entering ? 1.0 / material_ior : material_ior;
  double cosi = -k_dir_dot(d, n);
  double k2 = 1 - eta * eta * (1 - cosi * cosi);
  if (k2 < 0)
    return 0;
  double coef = eta * cosi - sqrt(k2);
  for (int a = 0; a < 3; a++)
    v[a] = eta * d[a] + coef * n[a];
  return 1;
}

static inline gt_wide k_reflect(gt_dirc d, gt_kdot dn, gt_dirc n) {
  return d - 2 * dn * n;
}

static inline gt_rlight k_carried_light(gt_weight w) {
  return w;
}
static inline gt_rlight k_background(gt_weight w, gt_coef background) {
  return w * background;
}

static inline uint8_t k_pixel_u8(gt_pixel_sum sum) {
  double v = floor(sum * 255 + 0.5);
  return (uint8_t)(v > 255 ? 255 : (v < 0 ? 0 : v));
}

#endif
