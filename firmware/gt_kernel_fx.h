/*
 * gt_kernel_fx.h - the kernels' scalar arithmetic in the fixed-point build
 * (included by gt_kernel.h only). Formats, ranges and error bounds:
 * docs/fixed-point.md. gt_kernel_ref.h has the same names in double.
 */
#ifndef GT_KERNEL_FX_H
#define GT_KERNEL_FX_H

#include <stdint.h>
#include "gt_contain.h"
#include "gt_isqrt.h"

typedef int32_t gt_kint;
typedef int64_t gt_wide;
typedef int32_t gt_kdot;    /* Q28 */
typedef int32_t gt_kcos;    /* Q1.14 */
typedef int32_t gt_klevel;  /* Q1.15 */
typedef uint32_t gt_kshare; /* Q1.15 */

/* A time that never comes (what no boundary crossing exceeds), and one
 * above every time a slab of the cube can give. */
#define GT_K_NEVER ((gt_wide)0x7FFFFFFF)
#define GT_K_WIDE_MAX INT64_MAX
#define GT_K_DIR_ONE GT_DIR_ONE

/* ---- shared by several kernel files: one copy in the image (gt_kernel_fx.c) ---- */

/* 32 x 32 -> 64-bit products: a library call on the 68000 either way, so
 * one call site each; one instruction on the host, so inline there. */
#if GT_HOST_FAST
static inline int64_t gt_fx_mul(int32_t a, int32_t b) {
  return (int64_t)a * b;
}
static inline int64_t gt_fx_dot3(const int32_t a[3], const int32_t b[3]) {
  return gt_fx_mul(a[0], b[0]) + gt_fx_mul(a[1], b[1]) + gt_fx_mul(a[2], b[2]);
}
#else
int64_t gt_fx_mul(int32_t a, int32_t b);
int64_t gt_fx_dot3(const int32_t a[3], const int32_t b[3]);
#endif
/* Scale v (in place) so its largest component lies in [2^29, 2^30), then
 * divide by its length: a unit vector in units of 1/one (2^14: Q1.14
 * directions; 2^30: the cone kernel's axes). 0 if v is 0. */
int gt_fx_normalize(int64_t v[3], int64_t one, int32_t out[3]);
/* A Q1.14 unit direction of v by 16-bit arithmetic (within 1.44 LSB, not
 * gt_fx_normalize's 0.5); 0 if v is 0. */
int gt_fx_unit(int64_t v[3], gt_dirc out[3]);
/* tmin < t <= GT_T_MAX (tmin < GT_T_MAX): a hit the kernels report */
#if GT_HOST_FAST
static inline int gt_fx_t_in_range(int64_t t, gt_tval tmin) {
  return (int32_t)(t >> 32) == 0 && (uint32_t)t > (uint32_t)tmin && (uint32_t)t <= GT_T_MAX;
}
#else
int gt_fx_t_in_range(int64_t t, gt_tval tmin);
#endif

/* 16 x 16 -> 32-bit products, each one mulu.w or muls.w on the 68000. A
 * port may supply them (GT_PORT_MUL16): the 68000's build force-includes
 * firmware/port/m68k/gt_fx_m68k.h (build.mk), whose inline assembly keeps
 * gcc -Os from turning some of these C forms into __mulsi3 calls. */
#ifndef GT_PORT_MUL16
static inline uint32_t k_mulu16(uint16_t a, uint16_t b) {
  return (uint32_t)a * b;
}
static inline int32_t k_muls16(int16_t a, int16_t b) {
  return (int32_t)a * b;
}
#endif
/* floor(n / d) where the caller bounds the quotient below 2^16: the
 * 68000's divu.w (GT_PORT_DIV16) */
#ifndef GT_PORT_DIV16
static inline uint16_t k_divu16(uint32_t n, uint16_t d) {
  return (uint16_t)(n / d);
}
#endif

/* floor(n / d) for a 16-bit divisor d > 0, any quotient: on the 68000 one
 * divu.w, or two when the quotient needs more than 16 bits
 * (GT_PORT_DIV32_16: firmware/port/m68k/gt_fx_m68k.h), in line where gcc
 * would call __udivsi3 */
#ifndef GT_PORT_DIV32_16
static inline uint32_t k_divu32_u16(uint32_t n, uint16_t d) {
  return n / d;
}
#endif

/* floor(n / d) for a quotient the caller bounds below 2^32 (n < d 2^32,
 * d > 0): the 64 / 32-bit division a 32-bit processor does in one
 * instruction (the 68020's divu.l), where the C operator would take the
 * general 64-bit path; on the 68000 two quotient digits of Knuth's
 * algorithm D, a divu.w and two or three mulu.w each (gt_udiv64_32,
 * firmware/port/m68k/mulsi3.S) */
#if GT_M68K_KERNELS
uint32_t gt_udiv64_32(uint64_t n, uint32_t d);
#define k_udiv64_32(n, d) gt_udiv64_32((n), (d))
#else
static inline uint32_t k_udiv64_32(uint64_t n, uint32_t d) {
  return (uint32_t)(n / d);
}
#endif
/* min(floor(n / d), 2^32 - 1), d > 0, any 64-bit n and d: by
 * k_udiv64_32 alone (gt_kernel_fx.c), for a quotient that counts only
 * when it is small (a cone's root) */
uint32_t gt_fx_udiv_sat(uint64_t n, uint64_t d);

static inline gt_wide k_mul(gt_kint a, gt_kint b) {
  return gt_fx_mul(a, b);
}
static inline gt_wide k_dot3(const gt_kint a[3], const gt_kint b[3]) {
  return gt_fx_dot3(a, b);
}
static inline int k_unit(gt_wide v[3], gt_dirc out[3]) { /* scales v */
  return gt_fx_unit(v, out);
}
static inline int k_t_ok(gt_wide t, gt_tval tmin) {
  return gt_fx_t_in_range(t, tmin);
}

/* ---- points, cells and crossing times (gt_geom.c) ---- */

/* floor(a / 2^14) for signed 64-bit a, without relying on >> of negatives */
GT_NOINLINE_HELPER static int64_t floor_q14(int64_t a) {
#if GT_HOST_FAST
  return a >> 14; /* gcc's >> of a negative floors (GT_HOST_FAST is gcc only) */
#else
  return a >= 0 ? (a >> 14) : -((-a + 16383) >> 14);
#endif
}

/* o + floor(t * d / 2^14): monotone in t */
static inline gt_pos k_advance(gt_coord o, gt_tval t, gt_dirc d) {
  return (gt_pos)((int64_t)o + floor_q14((int64_t)t * d));
}

static inline uint8_t k_cell_index(gt_pos p, unsigned n) {
  int32_t v = p < 0 ? 0 : (p > GT_CUBE - 1 ? GT_CUBE - 1 : p);
  return (uint8_t)(k_mulu16((uint16_t)v, (uint16_t)n) >> 16); /* v < 2^16, n < 2^8 */
}

static inline gt_pos k_cell_lo(unsigned k, unsigned n) {
  return (gt_pos)(((uint32_t)k * GT_CUBE + n - 1) / n);
}

/* The smallest t >= 0 at which the coordinate from o is past boundary b
 * moving up (d > 0: o + floor(t d / 2^14) >= b) or down (d < 0: < b),
 * exactly; 0 if it is past already. Up: ceil((b - o) 2^14 / d); down:
 * floor((o - b) 2^14 / -d) + 1. The general form, in 64 bits, for the
 * eye's entry into the cube (an eye anywhere in 32 bits) and a box face
 * outside the cube; a stored origin and a face in the cube take
 * gt_geom.c's 32-bit face_time. One copy, out of line. */
/* floor(n / d), d in [1, 65535]: on the 68000 a divu.w per 16-bit digit
 * of n (gt_udiv64_16, gt_fx68k.S), not __udivdi3's general path */
#if GT_M68K_KERNELS
uint64_t gt_udiv64_16(uint64_t n, uint32_t d);
#define k_udiv64_u16(n, d) gt_udiv64_16((n), (d))
#else
static inline uint64_t k_udiv64_u16(uint64_t n, uint16_t d) {
  return n / d;
}
#endif
GT_NOINLINE_HELPER static int64_t cross_time(int64_t o, int32_t d, int64_t b) {
  int64_t dist = d > 0 ? b - o : o - b;
  if (d > 0 ? dist <= 0 : dist < 0)
    return 0;
  /* |d| <= 2^15: a direction's component (a ray's Q1.14, 16 bits) */
  uint32_t ad = (uint32_t)(d > 0 ? d : -d), up = d > 0 ? ad - 1u : 0u;
  return (int64_t)k_udiv64_u16((uint64_t)(dist << 14) + up, (uint16_t)ad) + (d < 0);
}
/* (The reference build's k_cross_up, k_cross_down, k_nonneg, k_leaf_exit
 * and k_transit_entry have no fixed-point twins: the fixed build's exits
 * and entries call face_time and cross_time themselves, and are exact:
 * the point at that t is in the next leaf or cell, with nothing to add.) */

static inline gt_tval k_tval(gt_wide t) {
  return t > GT_K_NEVER ? (gt_tval)GT_K_NEVER : (gt_tval)t;
}

/* A stored coordinate: the nearest one in the cube. */
GT_NOINLINE_HELPER static uint16_t clamp_coord(gt_pos v) {
  return (uint16_t)(v < 0 ? 0 : (v > GT_CUBE - 1 ? GT_CUBE - 1 : v));
}
static inline gt_coord k_coord(gt_pos p) {
  return clamp_coord(p);
}

/* The eye ray's entry point into the cube: eye + floor(tin * d / 2^14),
 * clamped (first to 32 bits, then into the cube). */
static inline gt_coord k_entry_coord(gt_wpos eye, gt_wide tin, gt_dirc d) {
  int64_t p = (int64_t)eye + floor_q14(tin * d);
  return clamp_coord((gt_pos)(p < -1 ? -1 : (p > GT_CUBE ? GT_CUBE : p)));
}

/* 2 i + 1 - n: pixel i's offset from the image centre, in half pixels */
static inline gt_kint k_pixel_offset(unsigned i, unsigned n) {
  return (gt_kint)(2 * (int64_t)i + 1 - n);
}

/* ---- roots and distances ---- */

static inline gt_wide k_sqrt(gt_wide x) {
  return (int64_t)gt_isqrt64((uint64_t)x);
}
static inline gt_tval k_distance(gt_wide sq) {
  return k_tval((int64_t)gt_isqrt64((uint64_t)sq));
}

/* Sphere: |d|^2 (Q28, about 2^28: d is not exactly unit), and the root
 * x / a in array units. Each d_a is a Q1.14 component (|d_a| <= 2^14):
 * three muls.w, below 2^30 in all. */
static inline gt_wide k_dir_norm2(const gt_kint d[3]) {
  return k_muls16((int16_t)d[0], (int16_t)d[0]) + k_muls16((int16_t)d[1], (int16_t)d[1]) +
         k_muls16((int16_t)d[2], (int16_t)d[2]);
}
/* oc . d, oc = origin - centre (|oc_a| < 2^16) and d Q1.14 (|d_a| <= 2^14):
 * each product one mulu.w of the magnitudes, below 2^30; the sum, and every
 * partial sum, is at most |oc| |d| < 65535 sqrt(3) (2^14 + 1) < 2^31, so it
 * is exact in 32 bits (the same value as the 64-bit dot product). */
static inline gt_wide k_sphere_bd(const gt_kint oc[3], const gt_kint d[3]) {
  int32_t s = 0;
  for (int a = 0; a < 3; a++) {
    int32_t p = (int32_t)k_mulu16((uint16_t)(oc[a] < 0 ? -oc[a] : oc[a]),
                                  (uint16_t)(d[a] < 0 ? -d[a] : d[a]));
    s += (oc[a] < 0) != (d[a] < 0) ? -p : p;
  }
  return s;
}
/* |oc|^2 - r^2: each square a mulu.w (|oc_a|, r < 2^16), summed in 64 bits */
static inline gt_wide k_sphere_cc(const gt_kint oc[3], gt_coord radius) {
  uint64_t s = 0;
  for (int a = 0; a < 3; a++) {
    uint16_t m = (uint16_t)(oc[a] < 0 ? -oc[a] : oc[a]);
    s += k_mulu16(m, m);
  }
  return (int64_t)s - (int64_t)k_mulu16(radius, radius);
}
#if GT_M68K_KERNELS
/* trunc(x 2^14 / a) in assembly (firmware/port/m68k/gt_fx68k.S): for a
 * unit direction's a, 2^28 + e with |e| < 2^16, by multiplies and one
 * remainder, no 64-bit division */
int64_t gt_sphere_root(int64_t x, uint32_t a);
static inline gt_wide k_root(gt_wide x, gt_wide a) { /* a = |d|^2 < 3 2^30 */
  return gt_sphere_root(x, (uint32_t)a);
}
#else
static inline gt_wide k_root(gt_wide x, gt_wide a) {
  return (x * GT_DIR_ONE) / a;
}
#endif

/* Polygon: N.d (Q28, |N.d| <= 2^28 + rounding: 32 bits), N.o (array
 * units * 2^14) and the plane's t = num / den in array units. */
static inline gt_kdot k_plane_den(const gt_dirc n[3], const gt_dirc d[3]) {
  return (int32_t)n[0] * d[0] + (int32_t)n[1] * d[1] + (int32_t)n[2] * d[2];
}
/* |n_a| <= 2^14 and o_a < 2^16: each product one mulu.w of the
 * magnitudes; the sum, and every partial sum, is at most |n| |o| <
 * (2^14 + 1) 65535 sqrt(3) < 2^31: exact in 32 bits. */
static inline gt_wide k_dot_coord(const gt_dirc n[3], const gt_coord o[3]) {
  int32_t s = 0;
  for (int a = 0; a < 3; a++) {
    int32_t p = (int32_t)k_mulu16((uint16_t)(n[a] < 0 ? -n[a] : n[a]), o[a]);
    s += n[a] < 0 ? -p : p;
  }
  return s;
}
static inline gt_wide k_plane_t(gt_wide num, gt_kdot den) {
  return (num * GT_DIR_ONE) / den;
}

/* Motion blur (gt_surface_at; docs/fixed-point.md, 6.2c): the displacement
 * at instant t (Q16, in [0, 1)) of a point that moves from r to e over
 * the shutter: floor(t (e - r) / 2^16), as the point's place floor((r
 * (2^16 - t) + e t) / 2^16) less r, in two mulu.w (the sum is below 2^32),
 * so the moved surface lies between its ends. */
static inline gt_pos k_motion_step(unsigned t, gt_coord r, gt_coord e) {
  return (gt_pos)((k_mulu16(r, (uint16_t)(65535u - t)) + k_mulu16(e, (uint16_t)t) + r) >> 16) - r;
}
/* A plane's offset (N . p, units 2^-14) moved by d: each N_a d_a below
 * 2^30, the sum taken modulo 2^32, which is exact because the moved
 * plane's offset itself fits (it passes through the cube). */
static inline int32_t k_plane_moved(int32_t off, const gt_dirc n[3], const gt_pos d[3]) {
  uint32_t o = (uint32_t)off;
#if defined(__mc68000__)
#pragma GCC unroll 1 /* three calls of __mulsi3 in a loop: shorter than in a row */
#endif
  for (int a = 0; a < 3; a++)
    o += (uint32_t)((int32_t)n[a] * d[a]);
  return (int32_t)o;
}
/* Berlin's fan test in exact integers (gt_contain.h), on the point
 * clamped into the cube. */
static inline int k_in_polygon(const gt_surface *s, const gt_pos p[3]) {
#if GT_HOST_FAST
  if (s->nverts == 3 && s->axis_u <= 2 && s->axis_v <= 2 && s->axis_u != s->axis_v && s->verts)
    return gt_tri_contains((const uint16_t(*)[3])s->verts, s->axis_u, s->axis_v,
                           clamp_coord(p[s->axis_u]), clamp_coord(p[s->axis_v]));
#endif
  return gt_fan_contains((const uint16_t(*)[3])s->verts, s->nverts, s->axis_u, s->axis_v,
                         clamp_coord(p[s->axis_u]), clamp_coord(p[s->axis_v]));
}

/* ---- smooth normals ---- */

/* Barycentric weights: m is the OR of the clamped weights (0 iff they all
 * are); shifted together below 2^15 so that each weight times a Q1.14
 * component is a 32-bit product. */
static inline gt_wide k_accum(gt_wide m, gt_wide w) {
  return m | w;
}
static inline void k_fit_weights(gt_wide w[3], gt_wide m) {
  while (m >= ((int64_t)1 << 15)) {
    for (int k = 0; k < 3; k++)
      w[k] >>= 1;
    m >>= 1;
  }
}
static inline gt_wide k_blend(const gt_wide w[3], const gt_dirc (*vn)[3], int a) {
  return (int64_t)(k_muls16((int16_t)w[0], vn[0][a]) + k_muls16((int16_t)w[1], vn[1][a]) +
                   k_muls16((int16_t)w[2], vn[2][a])); /* w_k < 2^15 */
}
static inline gt_kdot k_dir_dot(const gt_dirc a[3], const gt_dirc b[3]) {
  return (int32_t)a[0] * b[0] + (int32_t)a[1] * b[1] + (int32_t)a[2] * b[2];
}

/* ---- the exact overlap test of set-up ---- */

/* A triangle's normal as a separating axis: the exact cross product,
 * halved until it fits 30 bits (still an axis, projected exactly). */
static inline void k_fit_axis(gt_wide nn[3], gt_kint w[3]) {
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
}

/* 1 if axis w separates triangle t from the box [lo, hi]: their
 * projections, taken from t[0], are disjoint intervals. Exact integer
 * arithmetic: |w_a| < 2^30, vertex differences < 2^17, box coordinates
 * less t[0] < 2^18, so every sum stays below 2^50. */
static inline int k_axis_separates(const gt_coord *const t[3], const gt_kint w[3],
                                   const gt_pos lo[3], const gt_pos hi[3]) {
  int64_t pmin = 0, pmax = 0, bmin = 0, bmax = 0;
  for (int i = 1; i < 3; i++) {
    int32_t d[3];
    for (int a = 0; a < 3; a++)
      d[a] = (int32_t)t[i][a] - t[0][a];
    int64_t q = k_dot3(d, w);
    if (q < pmin)
      pmin = q;
    if (q > pmax)
      pmax = q;
  }
  for (int a = 0; a < 3; a++) {
    int64_t x = k_mul(lo[a] - t[0][a], w[a]), y = k_mul(hi[a] - t[0][a], w[a]);
    bmin += x < y ? x : y;
    bmax += x < y ? y : x;
  }
  return pmax < bmin || bmax < pmin;
}

/* ---- shading (gt_shade.c): weights u8 (255 == 1), coefficients Q1.15,
 * unit vectors Q1.14, returns Q4.12 ---- */

#define GT_IOR_MIN 1024 /* 0.25 in Q4.12 */

static inline gt_kcos k_cos(gt_kdot x) {
  return x >> 14;
}
/* N.V with V = -d, for d.N <= 0 */
static inline gt_kcos k_cos_facing(gt_kdot dn) {
  return (-dn) >> 14;
}

/* floor(a k / 2^15) for a < 2^31 and a 16-bit k, exactly, by two mulu.w:
 * with a = ah 2^16 + al, a k / 2^15 = 2 ah k + al k / 2^15 (no 64-bit
 * product, which is a __muldi3 call on the 68000) */
static inline uint32_t k_mul_q15(uint32_t a, uint16_t k) {
  return (k_mulu16((uint16_t)(a >> 16), k) << 1) + (k_mulu16((uint16_t)a, k) >> 15);
}
/* w a for a u8 w and a < 2^24 (below 2^32), by two mulu.w */
static inline uint32_t k_mul_u8(gt_weight w, uint32_t a) {
  return k_mulu16(w, (uint16_t)a) + (k_mulu16(w, (uint16_t)(a >> 16)) << 16);
}

/* The ambient share of the diffuse reflection: w * color * kd * ambient,
 * from u8 * Q1.15^3 to Q4.12 (/ (255 * 32768 / 4096)); x stays below
 * 2^26. */
static inline gt_rlight k_ambient(gt_weight w, gt_coef color, gt_coef kd, gt_coef ambient) {
  uint32_t x = k_mulu16(w, color);
  x = k_mul_q15(x, kd);
  x = k_mul_q15(x, ambient);
  uint32_t v = (x + 1020u) / 2040u;
  return (gt_rlight)(v > 0xFFFF ? 0xFFFF : v);
}

/* kd (N.L) for N.L > 0 (the only case shaded), below 2^31: one mulu.w */
static inline gt_klevel k_diffuse(gt_coef kd, gt_kcos ndotl) {
  return (int32_t)(k_mulu16(kd, (uint16_t)ndotl) >> 14);
}

/* x^n for x in Q1.14 [-1, 1], by squaring: every product is 16x16 -> 32
 * (|acc|, |x| <= 2^14), one muls.w. */
static inline int32_t pow14(int32_t x, unsigned n) {
  int32_t acc = GT_DIR_ONE;
  while (n) {
    if (n & 1u)
      acc = k_muls16((int16_t)acc, (int16_t)x) >> 14;
    n >>= 1;
    if (n)
      x = k_muls16((int16_t)x, (int16_t)x) >> 14;
  }
  return acc;
}

/* R.V (Phong): 2 (N.L) (N.V) - L.V, with L.V = -(L.d) */
static inline gt_kcos k_phong_cos(gt_kcos ndotl, gt_kcos nv, const gt_dirc L[3],
                                  const gt_dirc d[3]) {
  int32_t lv = -(k_dir_dot(L, d) >> 14);
  return ((2 * k_muls16((int16_t)ndotl, (int16_t)nv)) >> 14) - lv; /* |N.L|, |N.V| < 2^15 */
}
static inline gt_klevel k_specular(gt_coef ks, gt_kcos rv, uint16_t shine) {
  if (rv > GT_DIR_ONE) /* called for R.V > 0 only: pow14 in [0, 2^14] */
    rv = GT_DIR_ONE;
  return (int32_t)(k_mulu16(ks, (uint16_t)pow14(rv, shine)) >> 14);
}

/* What a shadow ray carries: w * light * (color * diffuse + spec); diffuse
 * and spec are in [0, 2^17), term below 2^18, x below 2^19. */
static inline gt_weight k_shadow_weight(gt_weight w, gt_coef light, gt_coef color,
                                        gt_klevel diffuse, gt_klevel spec) {
  uint32_t term = k_mul_q15((uint32_t)diffuse, color) + (uint32_t)spec;
  uint32_t x = k_mul_q15(term, light);
  uint32_t y = (k_mul_u8(w, x) + 16384u) >> 15;
  return (uint8_t)(y > 255 ? 255 : y);
}

static inline gt_weight k_weight_scaled(gt_weight w, gt_kshare k) { /* w * k, k Q1.15 < 2^17 */
  uint32_t v = (k_mul_u8(w, k) + 16384u) >> 15;
  return (uint8_t)(v > 255 ? 255 : v);
}
static inline gt_weight k_weight_refracted(gt_weight w, gt_coef t) {
  return k_weight_scaled(w, t);
}

/* Snell's law: the refracted direction v (Q28, not unit) of d at normal n
 * (faced toward the ray: d.N = dn <= 0, Q28). Returns 0 under total
 * internal reflection. An index below 1/4 would overflow eta^2 * sin^2;
 * none is physical. */
static inline int k_refraction(uint16_t material_ior, int entering, gt_kdot dn, const gt_dirc d[3],
                               const gt_dirc n[3], gt_wide v[3]) {
  uint32_t ior = material_ior < GT_IOR_MIN ? GT_IOR_MIN : material_ior;
  /* 1 / ior rounded, Q4.12: a 32-bit division by a 16-bit ior (one or
   * two divu.w), not the 64-bit one int64_t operands would make */
  int64_t eta = entering ? (4096u * 4096u + ior / 2u) / ior : ior;
  int64_t cosi = (int64_t)(-dn) >> 14;                         /* -d.N >= 0 */
  int64_t sin2 = ((int64_t)1 << 28) - cosi * cosi;             /* Q28 */
  int64_t k = ((int64_t)1 << 28) - ((eta * eta * sin2) >> 24); /* Q28 */
  if (k < 0)
    return 0;
  int64_t sk = (int64_t)gt_isqrt64((uint64_t)k); /* Q14 */
  int64_t coef = ((eta * cosi) >> 12) - sk;      /* Q14 */
  for (int a = 0; a < 3; a++)
    v[a] = eta * d[a] * 4 + coef * n[a]; /* Q28 */
  return 1;
}

/* R = d - 2 (d.N) N, in Q1.42 before renormalising */
static inline gt_wide k_reflect(gt_dirc d, gt_kdot dn, gt_dirc n) {
  return (int64_t)d * ((int64_t)1 << 28) - 2 * (int64_t)dn * n;
}

/* Light a ray brings home when it leaves: a shadow ray's weight (u8 to
 * Q4.12), or the background times the weight. */
static inline gt_rlight k_carried_light(gt_weight w) {
  return (gt_rlight)(((uint32_t)w * GT_RET_ONE + 127u) / 255u);
}
static inline gt_rlight k_background(gt_weight w, gt_coef background) {
  return (gt_rlight)(((uint32_t)w * background + 1020u) / 2040u);
}

static inline uint8_t k_pixel_u8(gt_pixel_sum sum) {
  uint32_t v = (uint32_t)(((uint64_t)sum * 255u + GT_RET_ONE / 2) / GT_RET_ONE);
  return (uint8_t)(v > 255 ? 255 : v);
}

#endif
