/*
 * gt_shade.c - shading at an intercept, fixed point and reference.
 * Formats: weights u8 (255 == 1), material coefficients Q1.15, unit
 * vectors Q1.14, returns Q4.12 (docs/fixed-point.md).
 */
#include "gt_shade.h"
#include "gt_geom.h"
#include "gt_isqrt.h"

#define GT_IOR_MIN 1024 /* 0.25 in Q4.12 */

static void child_base(const gt_ray *r, const gt_pos p[3], gt_ray *c, uint8_t kind) {
  c->kind = kind;
  c->depth = (uint8_t)(r->depth + 1);
  c->light = 0;
  c->route = GT_ROUTE_TRACE;
  c->px = r->px;
  c->py = r->py;
  gt_coord_from_pos(p, c->origin);
}

#if !GT_REFERENCE
int gt_normalize_wide(int64_t x, int64_t y, int64_t z, gt_dirc out[3]);

static int32_t dot14(const gt_dirc a[3], const gt_dirc b[3]) { /* Q28 */
  return (int32_t)a[0] * b[0] + (int32_t)a[1] * b[1] + (int32_t)a[2] * b[2];
}

/* x^n for x in Q1.14 [0, 1], by squaring: every product is 16x16 -> 32. */
static int32_t pow14(int32_t x, unsigned n) {
  int32_t acc = GT_DIR_ONE;
  while (n) {
    if (n & 1u)
      acc = (acc * x) >> 14;
    n >>= 1;
    if (n)
      x = (x * x) >> 14;
  }
  return acc;
}

static uint8_t scale_weight(uint8_t w, uint32_t k) { /* w * k, k Q1.15 (may exceed 1) */
  uint32_t v = ((uint32_t)w * k + 16384u) >> 15;
  return (uint8_t)(v > 255 ? 255 : v);
}

void gt_shade_hit(const gt_scene_params *sp, const gt_ray *r, const gt_surface *s,
                  const gt_pos p[3], gt_shade_out *out) {
  const gt_material *m = &sp->materials[s->material];
  gt_dirc n[3];
  gt_surface_normal(s, p, n);
  int32_t dn = dot14(r->dir, n); /* d.N, Q28 */
  int entering = dn <= 0;
  if (!entering) { /* face the normal toward the incoming ray: d.N <= 0 */
    n[0] = (gt_dirc)-n[0];
    n[1] = (gt_dirc)-n[1];
    n[2] = (gt_dirc)-n[2];
    dn = -dn;
  }
  gt_dirc ns[3]; /* smooth triangle: the interpolated normal, if it faces the ray */
  if (gt_smooth_normal(s, p, n, ns)) {
    int32_t dns = dot14(r->dir, ns);
    if (dns < 0) {
      n[0] = ns[0];
      n[1] = ns[1];
      n[2] = ns[2];
      dn = dns;
    }
  }
  out->has_return = 0;
  out->nrays = 0;

  /* ambient share of the diffuse reflection goes home at once */
  int any = 0;
  for (int c = 0; c < 3; c++) {
    uint32_t x = (uint32_t)r->weight[c] * m->color[c];
    x = (uint32_t)(((uint64_t)x * m->kd) >> 15);
    x = (uint32_t)(((uint64_t)x * sp->ambient) >> 15);
    uint32_t v = (x + 1020u) / 2040u; /* / (255 * 32768 / 4096) */
    out->ret.value[c] = (gt_rlight)(v > 0xFFFF ? 0xFFFF : v);
    any |= v != 0;
  }
  if (any) {
    out->has_return = 1;
    out->ret.px = r->px;
    out->ret.py = r->py;
  }

  gt_coord o[3];
  gt_coord_from_pos(p, o);
  int32_t nv = (-dn) >> 14; /* N.V with V = -d, Q1.14, >= 0 */
  for (unsigned l = 0; l < sp->nlights; l++) {
    gt_dirc L[3];
    if (!gt_direction_to(o, sp->lights[l].pos, L))
      continue;
    int32_t ndotl = dot14(n, L) >> 14;
    if (ndotl <= 0)
      continue; /* surface faces away: no shadow ray */
    int32_t diffuse = (int32_t)(((int64_t)m->kd * ndotl) >> 14); /* Q1.15 */
    int32_t spec = 0;
    if (m->ks && m->shine) {
      int32_t lv = -(dot14(L, r->dir) >> 14);
      int32_t rv = ((2 * ndotl * nv) >> 14) - lv; /* R.V, Phong */
      if (rv > 0) {
        if (rv > GT_DIR_ONE)
          rv = GT_DIR_ONE;
        spec = (int32_t)(((int64_t)m->ks * pow14(rv, m->shine)) >> 14);
      }
    }
    gt_ray *sh = &out->rays[out->nrays];
    for (int c = 0; c < 3; c++) {
      uint32_t term =
          (uint32_t)(((uint64_t)m->color[c] * (uint32_t)diffuse) >> 15) + (uint32_t)spec;
      uint32_t x = (uint32_t)(((uint64_t)sp->lights[l].color[c] * term) >> 15);
      uint32_t y = ((uint32_t)r->weight[c] * x + 16384u) >> 15;
      sh->weight[c] = (uint8_t)(y > 255 ? 255 : y);
    }
    /* shot even if it carries nothing (SPD: every light the surface faces) */
    child_base(r, p, sh, GT_RAY_SHADOW);
    sh->depth = r->depth;
    sh->light = (uint8_t)l;
    sh->dir[0] = L[0];
    sh->dir[1] = L[1];
    sh->dir[2] = L[2];
    out->nrays++;
  }

  /* SPD conventions (docs/architecture.md, "SPD statistics"): below the
   * depth limit every hit on a reflecting or transmitting surface spawns a
   * reflected ray and every hit on a transmitter a refracted one, whatever
   * their weight (no adaptive cut-off); total internal reflection turns
   * the refracted share into the one reflected ray. */
  if (r->depth >= sp->max_depth)
    return;
  if (!m->ks && !m->t)
    return;
  int64_t v[3];
  uint32_t kr = m->ks; /* reflected share, Q1.15 */
  int refract = 0;
  if (m->t) {
    /* an index below 1/4 would overflow eta^2 * sin^2; none is physical */
    int64_t ior = m->ior < GT_IOR_MIN ? GT_IOR_MIN : m->ior;
    int64_t eta = entering ? (4096 * 4096 + ior / 2) / ior : ior; /* Q4.12 */
    int64_t cosi = (int64_t)(-dn) >> 14;                          /* -d.N >= 0: N faces the ray */
    int64_t sin2 = ((int64_t)1 << 28) - cosi * cosi;              /* Q28 */
    int64_t k = ((int64_t)1 << 28) - ((eta * eta * sin2) >> 24);  /* Q28 */
    if (k < 0) {                                                  /* total internal reflection */
      kr += m->t;
    } else {
      int64_t sk = (int64_t)gt_isqrt64((uint64_t)k); /* Q14 */
      int64_t coef = ((eta * cosi) >> 12) - sk;      /* Q14 */
      for (int a = 0; a < 3; a++)
        v[a] = eta * r->dir[a] * 4 + coef * n[a]; /* Q28 */
      refract = 1;
    }
  }
  {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++)
      c->weight[k] = scale_weight(r->weight[k], kr);
    /* R = d - 2 (d.N) N, in Q1.42 before renormalising */
    int64_t rv[3];
    for (int a = 0; a < 3; a++)
      rv[a] = (int64_t)r->dir[a] * ((int64_t)1 << 28) - 2 * (int64_t)dn * n[a];
    child_base(r, p, c, GT_RAY_REFLECTED);
    if (gt_normalize_wide(rv[0], rv[1], rv[2], c->dir))
      out->nrays++;
  }
  if (refract) {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++)
      c->weight[k] = scale_weight(r->weight[k], m->t);
    child_base(r, p, c, GT_RAY_REFRACTED);
    if (gt_normalize_wide(v[0], v[1], v[2], c->dir))
      out->nrays++;
  }
}

int gt_shade_escape(const gt_scene_params *sp, const gt_ray *r, gt_ret *ret) {
  int any = 0;
  ret->px = r->px;
  ret->py = r->py;
  for (int c = 0; c < 3; c++) {
    uint32_t v;
    if (r->kind == GT_RAY_SHADOW)
      v = ((uint32_t)r->weight[c] * GT_RET_ONE + 127u) / 255u;
    else
      v = ((uint32_t)r->weight[c] * sp->background[c] + 1020u) / 2040u;
    ret->value[c] = (gt_rlight)v;
    any |= v != 0;
  }
  return any;
}

uint8_t gt_pixel_to_u8(uint32_t sum) {
  uint32_t v = (uint32_t)(((uint64_t)sum * 255u + GT_RET_ONE / 2) / GT_RET_ONE);
  return (uint8_t)(v > 255 ? 255 : v);
}

#else /* ---------------- reference ---------------- */
#include <math.h>
int gt_normalize_real(double x, double y, double z, gt_dirc out[3]);

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void gt_shade_hit(const gt_scene_params *sp, const gt_ray *r, const gt_surface *s,
                  const gt_pos p[3], gt_shade_out *out) {
  const gt_material *m = &sp->materials[s->material];
  double n[3];
  gt_surface_normal(s, p, n);
  double dn = dot3(r->dir, n);
  int entering = dn <= 0;
  if (!entering) {
    n[0] = -n[0];
    n[1] = -n[1];
    n[2] = -n[2];
    dn = -dn;
  }
  double ns[3];
  if (gt_smooth_normal(s, p, n, ns)) {
    double dns = dot3(r->dir, ns);
    if (dns < 0) {
      n[0] = ns[0];
      n[1] = ns[1];
      n[2] = ns[2];
      dn = dns;
    }
  }
  out->has_return = 0;
  out->nrays = 0;
  int any = 0;
  for (int c = 0; c < 3; c++) {
    out->ret.value[c] = r->weight[c] * m->color[c] * m->kd * sp->ambient;
    any |= out->ret.value[c] > 0;
  }
  if (any) {
    out->has_return = 1;
    out->ret.px = r->px;
    out->ret.py = r->py;
  }
  gt_coord o[3];
  gt_coord_from_pos(p, o);
  double nv = fabs(dn);
  for (unsigned l = 0; l < sp->nlights; l++) {
    double L[3];
    if (!gt_direction_to(o, sp->lights[l].pos, L))
      continue;
    double ndotl = dot3(n, L);
    if (ndotl <= 0)
      continue;
    double diffuse = m->kd * ndotl, spec = 0;
    if (m->ks > 0 && m->shine) {
      double rv = 2 * ndotl * nv + dot3(L, r->dir);
      if (rv > 0)
        spec = m->ks * pow(rv > 1 ? 1 : rv, m->shine);
    }
    gt_ray *sh = &out->rays[out->nrays];
    for (int c = 0; c < 3; c++) {
      double w = r->weight[c] * sp->lights[l].color[c] * (m->color[c] * diffuse + spec);
      sh->weight[c] = w > 1 ? 1 : w;
    }
    child_base(r, p, sh, GT_RAY_SHADOW);
    sh->depth = r->depth;
    sh->light = (uint8_t)l;
    sh->dir[0] = L[0];
    sh->dir[1] = L[1];
    sh->dir[2] = L[2];
    out->nrays++;
  }
  if (r->depth >= sp->max_depth)
    return;
  if (!(m->ks > 0) && !(m->t > 0))
    return;
  double kr = m->ks, v[3];
  int refract = 0;
  if (m->t > 0) {
    double eta = entering ? 1.0 / m->ior : m->ior;
    double cosi = -dot3(r->dir, n);
    double k2 = 1 - eta * eta * (1 - cosi * cosi);
    if (k2 < 0) {
      kr += m->t;
    } else {
      double coef = eta * cosi - sqrt(k2);
      for (int a = 0; a < 3; a++)
        v[a] = eta * r->dir[a] + coef * n[a];
      refract = 1;
    }
  }
  {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++) {
      double w = r->weight[k] * kr;
      c->weight[k] = w > 1 ? 1 : w;
    }
    double rv[3];
    for (int a = 0; a < 3; a++)
      rv[a] = r->dir[a] - 2 * dn * n[a];
    child_base(r, p, c, GT_RAY_REFLECTED);
    if (gt_normalize_real(rv[0], rv[1], rv[2], c->dir))
      out->nrays++;
  }
  if (refract) {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++)
      c->weight[k] = r->weight[k] * m->t;
    child_base(r, p, c, GT_RAY_REFRACTED);
    if (gt_normalize_real(v[0], v[1], v[2], c->dir))
      out->nrays++;
  }
}

int gt_shade_escape(const gt_scene_params *sp, const gt_ray *r, gt_ret *ret) {
  int any = 0;
  ret->px = r->px;
  ret->py = r->py;
  for (int c = 0; c < 3; c++) {
    ret->value[c] = r->kind == GT_RAY_SHADOW ? r->weight[c] : r->weight[c] * sp->background[c];
    any |= ret->value[c] > 0;
  }
  return any;
}

uint8_t gt_pixel_to_u8(double sum) {
  double v = floor(sum * 255 + 0.5);
  return (uint8_t)(v > 255 ? 255 : (v < 0 ? 0 : v));
}
#endif
