/*
 * gt_cone_ref.c - the open cone and cylinder in the double-precision
 * reference build (GT_OPT_CONES): the same cone as gt_cone_fx.c, solved
 * directly.
 */
#include <math.h>
#include "gt_geom.h"
#include "gt_kernel.h"

#if GT_REFERENCE && GT_OPT_CONES

/* The cone c rho = c rb + s a (gt_cone_fx.c), with the unit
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

void gt_cone_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]) {
  double W[3], cs[2], q[3], qw = 0, v[3];
  cone_frame(s, W, cs);
  for (int a = 0; a < 3; a++) {
    q[a] = p[a] - s->center[a];
    qw += q[a] * W[a];
  }
  double sr = cs[1] * (cs[0] * s->radius + cs[1] * qw);
  for (int a = 0; a < 3; a++)
    v[a] = cs[0] * cs[0] * (q[a] - qw * W[a]) - sr * W[a];
  if (!k_unit(v, n)) /* the tip: the axis */
    k_unit(W, n);
}

void gt_cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]) {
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

#endif
