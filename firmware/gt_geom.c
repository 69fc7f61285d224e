/*
 * gt_geom.c - ray geometry kernels, fixed point (firmware) and double
 * (reference). See gt_geom.h for the contracts and docs/fixed-point.md for
 * formats, ranges and error bounds.
 */
#include "gt_geom.h"
#include "gt_contain.h"
#include "gt_isqrt.h"

unsigned gt_pixel_home(unsigned p, unsigned n, unsigned cells) {
  return (unsigned)(((uint32_t)(2u * p + 1u) * cells) / (2u * (uint32_t)n));
}

unsigned gt_tile_start(unsigned k, unsigned n, unsigned cells) {
  uint32_t num = 2u * (uint32_t)n * k; /* smallest p with (2p+1) cells >= 2 n k */
  if (num <= cells)
    return 0;
  return (unsigned)((num - cells + 2u * cells - 1u) / (2u * cells));
}

#if !GT_REFERENCE
/* ====================== fixed-point build ====================== */

#define T_INFINITE 0x7FFFFFFF

/* floor(a / 2^14) for signed 64-bit a, without relying on >> of negatives */
static int64_t floor_q14(int64_t a) {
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

static gt_tval clamp_t(int64_t t) {
  return t > T_INFINITE ? T_INFINITE : (gt_tval)t;
}

gt_tval gt_cell_exit(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3],
                     int8_t step[3]) {
  int64_t ta[3];
  int64_t best = T_INFINITE;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    if (d > 0)
      ta[a] = t_at_least(r->origin[a], d, gt_cell_lo(cell[a] + 1u, dims[a]));
    else if (d < 0)
      ta[a] = t_below(r->origin[a], d, gt_cell_lo(cell[a], dims[a]));
    else
      ta[a] = T_INFINITE;
    if (ta[a] < best)
      best = ta[a];
  }
  for (int a = 0; a < 3; a++)
    step[a] = (int8_t)(ta[a] == best && best != T_INFINITE ? (r->dir[a] > 0 ? 1 : -1) : 0);
  return clamp_t(best);
}

gt_tval gt_cell_enter(const gt_ray *r, const uint8_t dims[3], const uint8_t cell[3]) {
  int64_t best = 0;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    int64_t s = 0;
    if (d > 0)
      s = t_at_least(r->origin[a], d, gt_cell_lo(cell[a], dims[a]));
    else if (d < 0)
      s = t_below(r->origin[a], d, gt_cell_lo(cell[a] + 1u, dims[a]));
    if (s > best)
      best = s;
  }
  return clamp_t(best);
}

/* Scale v so its largest component lies in [2^29, 2^30), then divide by
 * its length: the result is a Q1.14 unit vector with each component within
 * 0.5 LSB plus the length's floor error (docs/fixed-point.md). */
static int normalize_wide(int64_t v0, int64_t v1, int64_t v2, gt_dirc out[3]) {
  int64_t v[3] = {v0, v1, v2};
  int64_t m = 0;
  for (int a = 0; a < 3; a++) {
    int64_t x = v[a] < 0 ? -v[a] : v[a];
    if (x > m)
      m = x;
  }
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
  uint64_t sq = (uint64_t)(v[0] * v[0]) + (uint64_t)(v[1] * v[1]) + (uint64_t)(v[2] * v[2]);
  int64_t len = (int64_t)gt_isqrt64(sq);
  for (int a = 0; a < 3; a++) {
    int64_t num = v[a] * GT_DIR_ONE;
    int64_t q = num >= 0 ? (num + len / 2) / len : -((-num + len / 2) / len);
    if (q > GT_DIR_ONE)
      q = GT_DIR_ONE;
    if (q < -GT_DIR_ONE)
      q = -GT_DIR_ONE;
    out[a] = (gt_dirc)q;
  }
  return 1;
}

int gt_hit_sphere(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  int64_t oc[3], bd = 0, cc, a = 0;
  for (int i = 0; i < 3; i++) {
    oc[i] = (int64_t)r->origin[i] - s->center[i];
    bd += oc[i] * r->dir[i];             /* array units * 2^14 */
    a += (int64_t)r->dir[i] * r->dir[i]; /* |d|^2 in Q28, ~2^28 */
  }
  cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - (int64_t)s->radius * s->radius;
  if (cc > 0 && bd > 0)
    return 0; /* origin outside and moving away */
  /* Solve a t^2 + 2 bd t + cc = 0 with a = |d|^2 exactly (not assumed 1):
   * |oc| < 2^17 so |bd| < 2^31 and bd^2, a*cc < 2^62; the discriminant is
   * exact and only its square root and the final division round. */
  int64_t disc = bd * bd - a * cc; /* units^2 * 2^28 */
  if (disc < 0)
    return 0;
  int64_t sq = (int64_t)gt_isqrt64((uint64_t)disc); /* units * 2^14 */
  int64_t t0 = ((-bd - sq) * GT_DIR_ONE) / a;
  if (t0 > tmin && t0 <= GT_T_MAX) {
    *t = (gt_tval)t0;
    return 1;
  }
  int64_t t1 = ((-bd + sq) * GT_DIR_ONE) / a;
  if (t1 > tmin && t1 <= GT_T_MAX) {
    *t = (gt_tval)t1;
    return 1;
  }
  return 0;
}

static uint16_t clamp_coord(gt_pos v) {
  return (uint16_t)(v < 0 ? 0 : (v > GT_CUBE - 1 ? GT_CUBE - 1 : v));
}

int gt_hit_polygon(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval *t) {
  int32_t den = (int32_t)s->normal[0] * r->dir[0] + (int32_t)s->normal[1] * r->dir[1] +
                (int32_t)s->normal[2] * r->dir[2]; /* Q28, |den| <= 2^28 + rounding */
  if (den == 0)
    return 0;
  int64_t no = (int64_t)s->normal[0] * r->origin[0] + (int64_t)s->normal[1] * r->origin[1] +
               (int64_t)s->normal[2] * r->origin[2];
  int64_t num = (int64_t)s->offset - no; /* units * 2^14 */
  int64_t tt = (num * GT_DIR_ONE) / den;
  if (tt <= tmin || tt > GT_T_MAX)
    return 0;
  gt_pos p[3];
  gt_point_at(r, (gt_tval)tt, p);
  if (!gt_fan_contains((const uint16_t(*)[3])s->verts, s->nverts, s->axis_u, s->axis_v,
                       clamp_coord(p[s->axis_u]), clamp_coord(p[s->axis_v])))
    return 0;
  *t = (gt_tval)tt;
  return 1;
}

void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  if (s->kind == GT_SURF_SPHERE) {
    if (!normalize_wide((int64_t)p[0] - s->center[0], (int64_t)p[1] - s->center[1],
                        (int64_t)p[2] - s->center[2], n)) {
      n[0] = 0;
      n[1] = 0;
      n[2] = GT_DIR_ONE;
    }
  } else {
    n[0] = s->normal[0];
    n[1] = s->normal[1];
    n[2] = s->normal[2];
  }
}

int gt_eye_ray(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  int64_t ki = 2 * (int64_t)i + 1 - c->width, kj = 2 * (int64_t)j + 1 - c->height;
  int64_t v[3];
  for (int a = 0; a < 3; a++)
    v[a] = (int64_t)c->forward[a] + ki * c->right[a] + kj * c->down[a];
  if (!normalize_wide(v[0], v[1], v[2], r->dir))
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
    if (d > 0) {
      e = t_at_least(o, d, 0);
      x = t_at_least(o, d, GT_CUBE);
    } else {
      e = t_below(o, d, GT_CUBE);
      x = t_below(o, d, 0);
    }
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
  int64_t d2 = 0;
  for (int a = 0; a < 3; a++) {
    int64_t c = s->center[a], d = 0;
    if (c < lo[a])
      d = lo[a] - c;
    else if (c > hi[a])
      d = c - hi[a];
    d2 += d * d;
  }
  return d2 <= (int64_t)s->radius * s->radius;
}

int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  for (int a = 0; a < 3; a++) {
    int32_t mn = GT_CUBE, mx = -1;
    for (unsigned k = 0; k < s->nverts; k++) {
      if (s->verts[k][a] < mn)
        mn = s->verts[k][a];
      if (s->verts[k][a] > mx)
        mx = s->verts[k][a];
    }
    if (mx < lo[a] || mn > hi[a])
      return 0;
  }
  /* the plane must pass through the box: corners on both sides */
  int neg = 0, pos = 0;
  for (int k = 0; k < 8; k++) {
    int64_t e = -(int64_t)s->offset;
    for (int a = 0; a < 3; a++)
      e += (int64_t)s->normal[a] * ((k >> a) & 1 ? hi[a] : lo[a]);
    if (e <= 0)
      neg = 1;
    if (e >= 0)
      pos = 1;
  }
  return neg && pos;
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
  return normalize_wide((int64_t)q[0] - o[0], (int64_t)q[1] - o[1], (int64_t)q[2] - o[2], d);
}

int gt_normalize_wide(int64_t x, int64_t y, int64_t z, gt_dirc out[3]);
int gt_normalize_wide(int64_t x, int64_t y, int64_t z, gt_dirc out[3]) {
  return normalize_wide(x, y, z, out);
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
  return best;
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

void gt_surface_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  if (s->kind == GT_SURF_SPHERE) {
    if (!normalize_real(p[0] - s->center[0], p[1] - s->center[1], p[2] - s->center[2], n)) {
      n[0] = 0;
      n[1] = 0;
      n[2] = 1;
    }
  } else {
    n[0] = s->normal[0];
    n[1] = s->normal[1];
    n[2] = s->normal[2];
  }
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

int gt_polygon_box_overlap(const gt_surface *s, const gt_pos lo[3], const gt_pos hi[3]) {
  for (int a = 0; a < 3; a++) {
    double mn = HUGE_VAL, mx = -HUGE_VAL;
    for (unsigned k = 0; k < s->nverts; k++) {
      if (s->verts[k][a] < mn)
        mn = s->verts[k][a];
      if (s->verts[k][a] > mx)
        mx = s->verts[k][a];
    }
    if (mx < lo[a] || mn > hi[a])
      return 0;
  }
  int neg = 0, pos = 0;
  for (int k = 0; k < 8; k++) {
    double e = -s->offset;
    for (int a = 0; a < 3; a++)
      e += s->normal[a] * ((k >> a) & 1 ? hi[a] : lo[a]);
    if (e <= 0)
      neg = 1;
    if (e >= 0)
      pos = 1;
  }
  return neg && pos;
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
