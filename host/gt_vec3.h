/*
 * gt_vec3.h - the host's 3-vectors of doubles: the scene loaders (NFF,
 * OBJ), the mapping into array space and the preview share these, so one
 * formula serves all of them and each gives the same bits (each sum is
 * written in one order: x, y, z).
 */
#ifndef GT_VEC3_H
#define GT_VEC3_H

#include <math.h>

static inline void gt_vec3_sub(const double a[3], const double b[3], double o[3]) {
  o[0] = a[0] - b[0];
  o[1] = a[1] - b[1];
  o[2] = a[2] - b[2];
}

static inline double gt_vec3_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* o may not be a or b */
static inline void gt_vec3_cross(const double a[3], const double b[3], double o[3]) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double gt_vec3_len(const double a[3]) {
  return sqrt(gt_vec3_dot(a, a));
}

static inline double gt_vec3_maxabs(const double a[3]) {
  double m = fabs(a[0]);
  if (fabs(a[1]) > m)
    m = fabs(a[1]);
  if (fabs(a[2]) > m)
    m = fabs(a[2]);
  return m;
}

/* a scaled by 1 / max |a_i| into out, so that products of its components
 * can neither overflow nor underflow (a loader's numbers can be anything up
 * to DBL_MAX); 0, and out untouched, for the zero vector or one that is not
 * finite */
static inline int gt_vec3_scaled(const double a[3], double out[3]) {
  double m = gt_vec3_maxabs(a);
  if (!(m > 0) || !isfinite(m))
    return 0;
  out[0] = a[0] / m;
  out[1] = a[1] / m;
  out[2] = a[2] / m;
  return 1;
}

#endif
