/*
 * float_kernels.c - gt_hit_sphere and gt_hit_polygon (firmware/gt_geom.c,
 * firmware/gt_contain.c) rewritten on C float, step for step, so that
 * the 68000 cycle counts of the two compare arithmetic only: the same
 * quadratic with a = |d|^2 (not assumed 1), the same two roots and
 * limits, the same ray-plane distance, the same point of the ray, and
 * the same triangle-fan containment with its top-left tie rule (without
 * the halving, which only the 16-bit integer version needs).
 *
 * Compiled with -m68000 -msoft-float: every float operation below is a
 * call into bench/m68k/softfloat68k.c. The constants carry the f suffix:
 * a double anywhere would pull in double-precision helpers.
 */
#include "bench68k.h"
#include "softfloat68k.h" /* sqrtf */

#define BF_T_MAX 1048576.0f /* GT_T_MAX = 2^20 */

int bf_hit_sphere(const bf_ray *r, const bf_surf *s, float tmin, float *t) {
  float oc[3], bd = 0.0f, cc, a = 0.0f;
  for (int i = 0; i < 3; i++) {
    oc[i] = r->o[i] - s->c[i];
    bd += oc[i] * r->d[i];
    a += r->d[i] * r->d[i];
  }
  cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - s->r * s->r;
  if (cc > 0.0f && bd > 0.0f)
    return 0; /* origin outside and moving away */
  float disc = bd * bd - a * cc;
  if (disc < 0.0f)
    return 0;
  float sq = sqrtf(disc);
  float t0 = (-bd - sq) / a;
  if (t0 > tmin && t0 <= BF_T_MAX) {
    *t = t0;
    return 1;
  }
  float t1 = (-bd + sq) / a;
  if (t1 > tmin && t1 <= BF_T_MAX) {
    *t = t1;
    return 1;
  }
  return 0;
}

/* gt_contain.c's gt_edge_in */
static int bf_edge_in(float e, float du, float dv) {
  if (e != 0.0f)
    return e > 0.0f;
  return dv < 0.0f || (dv == 0.0f && du < 0.0f);
}

/* gt_fan_contains on floats: P0 is the fan apex; each triangle (P0, Pi,
 * Pi+1) is oriented by the sign of its area and tested with the three
 * edge functions; an odd count of containing triangles means inside. */
static int bf_fan_contains(const float (*v)[3], unsigned n, int au, int av, float pu, float pv) {
  float ax = v[0][au], ay = v[0][av];
  float ru = pu - ax, rv = pv - ay;
  float bu = v[1][au] - ax, bv = v[1][av] - ay;
  float eb = bu * rv - bv * ru;
  int odd = 0, in;
  for (unsigned i = 2; i < n; i++) {
    float cu = v[i][au] - ax, cv = v[i][av] - ay;
    float ec = cu * rv - cv * ru;
    float du = cu - bu, dv = cv - bv;
    float f = du * (rv - bv) - dv * (ru - bu);
    float area = eb + f - ec;
    if (area != 0.0f) {
      if (area > 0.0f)
        in = bf_edge_in(eb, bu, bv) && bf_edge_in(f, du, dv) && bf_edge_in(-ec, -cu, -cv);
      else
        in = bf_edge_in(ec, cu, cv) && bf_edge_in(-f, -du, -dv) && bf_edge_in(-eb, -bu, -bv);
      odd ^= in;
    }
    eb = ec;
    bu = cu;
    bv = cv;
  }
  return odd;
}

int bf_hit_polygon(const bf_ray *r, const bf_surf *s, float tmin, float *t) {
  float den = s->n[0] * r->d[0] + s->n[1] * r->d[1] + s->n[2] * r->d[2];
  if (den == 0.0f)
    return 0;
  float no = s->n[0] * r->o[0] + s->n[1] * r->o[1] + s->n[2] * r->o[2];
  float tt = (s->offset - no) / den;
  if (tt <= tmin || tt > BF_T_MAX)
    return 0;
  float p[3];
  for (int a = 0; a < 3; a++) /* gt_point_at */
    p[a] = r->o[a] + tt * r->d[a];
  if (!bf_fan_contains(s->verts, s->nverts, s->axis_u, s->axis_v, p[s->axis_u], p[s->axis_v]))
    return 0;
  *t = tt;
  return 1;
}
