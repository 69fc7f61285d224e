/*
 * gt_shade.c - shading at an intercept, written once for the fixed-point
 * firmware and the double reference over the scalar arithmetic of
 * gt_kernel.h (fixed point: weights u8, 255 == 1; material coefficients
 * Q1.15; unit vectors Q1.14; returns Q4.12: docs/fixed-point.md).
 */
#include "gt_shade.h"
#include "gt_geom.h"
#include "gt_kernel.h"
#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
#include "gt_isqrt.h"
#include "gt_sample.h"
#define DIST_ON 1
#else
#define DIST_ON 0
#endif

#if (GT_OPT_FOG || GT_OPT_DISTRIBUTED) && !GT_REFERENCE
/* 2^(-i/16), i = 0..16, Q15 */
static const uint16_t exp2_neg_q15[17] = {32768, 31379, 30048, 28774, 27554, 26386,
                                          25268, 24196, 23170, 22188, 21247, 20347,
                                          19484, 18658, 17867, 17109, 16384};

/* 2^-(d / 2^16) in Q15 for d >= 0 (0 from d >= 16 2^16): the table's
 * sixteenth steps, interpolated (the fog's transmittance, the lobe's
 * cosine). */
static uint32_t exp2_neg(uint32_t d) {
  if (d >= 16u << 16)
    return 0;
  unsigned i = (unsigned)(d >> 12) & 15u;
  uint16_t fr = (uint16_t)(d & 0xFFF), step = (uint16_t)(exp2_neg_q15[i] - exp2_neg_q15[i + 1]);
  uint32_t v = exp2_neg_q15[i] - ((uint32_t)step * fr >> 12); /* mulu.w */
  return v >> (unsigned)(d >> 16);
}
#endif

#if DIST_ON
/* Distributed shading (Cook, Porter & Carpenter; docs/sampling.md, "Area
 * lights", "Gloss and translucency"; docs/fixed-point.md, 6.2c), fixed
 * point only. */

/* The point ray r's sample draws at r's depth for purpose and index
 * (gt_sample_point): the pixel and sample from the ray's pixel fields
 * (the subpixel, in a sampled frame). */
static GT_NOINLINE void draw_point(const gt_scene_params *sp, const gt_ray *r, unsigned purpose,
                                   unsigned index, int disc, int32_t xy[2]) {
  unsigned k = sp->sk ? sp->sk : 1u, px = r->px / k, py = r->py / k;
  gt_sample_point(px, py, (r->py - py * k) * k + (r->px - px * k), k, r->depth, purpose, index,
                  disc, xy);
}

/* Two unit vectors making with unit w a right-handed orthonormal frame
 * (Q1.14): e1 = w x (the axis w is least along), normalised; e2 = w x e1
 * (unit already, to rounding). */
static void perp_basis(const gt_dirc w[3], gt_dirc e1[3], gt_dirc e2[3]) {
  unsigned m = 0;
  for (unsigned a = 1; a < 3; a++)
    if ((w[a] < 0 ? -w[a] : w[a]) < (w[m] < 0 ? -w[m] : w[m]))
      m = a;
  unsigned a1 = m == 2 ? 0u : m + 1u, a2 = a1 == 2 ? 0u : a1 + 1u;
  gt_wide e[3];
  e[m] = 0;
  e[a1] = w[a2]; /* |w[a1]|^2 + |w[a2]|^2 >= 2/3: never 0 */
  e[a2] = -w[a1];
  if (!k_unit(e, e1)) {
    e1[0] = e1[1] = e1[2] = 0;
    e1[a1] = GT_DIR_ONE;
  }
  for (unsigned a = 0; a < 3; a++) {
    unsigned b = a == 2 ? 0u : a + 1u, c = b == 2 ? 0u : b + 1u;
    e2[a] = (gt_dirc)(((int32_t)w[b] * e1[c] - (int32_t)w[c] * e1[b]) >> 14);
  }
}

/* x e1 + y e2 along axis a in Q15 (1.0 = 2^15), x and y in [-2^16, 2^16)
 * with x^2 + y^2 < 2^32 and e1, e2 orthonormal Q1.14: at most 2^15 in size
 * (Cauchy-Schwarz), from 16 x 16-bit products (muls.w). */
static int32_t disc_offset(const int32_t xy[2], const gt_dirc e1[3], const gt_dirc e2[3],
                           unsigned a) {
  return ((int32_t)(int16_t)(xy[0] >> 2) * e1[a] + (int32_t)(int16_t)(xy[1] >> 2) * e2[a]) >> 13;
}

void gt_area_light_point(const gt_scene_params *sp, const gt_ray *r, unsigned l,
                         const gt_coord o[3], gt_wpos q[3]) {
  const gt_light *L = &sp->lights[l];
  for (int a = 0; a < 3; a++)
    q[a] = L->pos[a];
  int32_t xy[2];
  int disc = L->shape == GT_LIGHT_SPHERE;
  draw_point(sp, r, GT_RNG_LIGHT, l, disc, xy);
  gt_dirc w[3], e1[3], e2[3];
  /* a sphere as seen from o: the disc through its centre facing o (its
   * projected area, Cook, Porter & Carpenter), the point at radius times
   * the unit disc's; o at the centre: the centre */
  if (disc && !gt_direction_to(o, L->pos, w))
    return;
  if (disc)
    perp_basis(w, e1, e2);
  for (unsigned a = 0; a < 3; a++) /* edges and radius below 2^15: 16 x 16-bit products */
    q[a] += disc ? (int32_t)(int16_t)L->edge[0][0] * disc_offset(xy, e1, e2, a) >> 15
                 : ((int32_t)(int16_t)L->edge[0][a] * (int16_t)(xy[0] >> 1) >> 15) +
                       ((int32_t)(int16_t)L->edge[1][a] * (int16_t)(xy[1] >> 1) >> 15);
}

/* log2(1 + i/16) in Q16, i = 0..16 */
static const uint16_t log2_q16[17] = {0,     5732,  11136, 16248, 21098, 25711, 30109, 34312, 38336,
                                      42196, 45904, 49472, 52911, 56229, 59434, 62534, 65535};

/* -log2(x / 2^30) in Q16 for 0 < x < 2^30 */
static uint32_t neg_log2_q30(uint32_t x) {
  unsigned e = 0;
  while (x < 1u << 29) { /* normalise to [2^29, 2^30): x / 2^30 = m 2^-(e + 1), m in [1, 2) */
    x <<= 1;
    e++;
  }
  uint32_t f = (x - (1u << 29)) >> 9; /* m - 1 in Q20 */
  unsigned i = (unsigned)(f >> 16);
  uint32_t fr = f & 0xFFFF, step = (uint32_t)(log2_q16[i + 1] - log2_q16[i]);
  uint32_t lg = log2_q16[i] + (step * fr >> 16); /* log2 m, Q16 */
  return ((uint32_t)(e + 1u) << 16) - lg;
}

/* The direction of a Phong lobe of exponent n about unit axis ax for the
 * unit disc point xy: cos(theta) = u^(1/(n+1)) with u = |xy|^2 uniform in
 * [0, 1), the azimuth that of xy (Cook's specular distribution; a lobe of
 * the Phong model's shape). The vector r cos(theta) ax + sin(theta) (x e1 +
 * y e2), r = |xy|, is the direction times r, normalised here. */
static void lobe_dir(const gt_dirc ax[3], unsigned n, const int32_t xy[2], gt_dirc out[3]) {
  int32_t hx = xy[0] >> 1, hy = xy[1] >> 1;               /* Q15 */
  uint32_t u = (uint32_t)(hx * hx) + (uint32_t)(hy * hy); /* Q30, < 2^30 */
  for (int a = 0; a < 3; a++)
    out[a] = ax[a];
  if (u == 0)
    return;
  uint32_t c = exp2_neg(neg_log2_q30(u) / (n + 1u)); /* Q15 */
  int32_t rc = (int32_t)(gt_isqrt32(u) * c >> 15);   /* r cos(theta), Q15 */
  int32_t sn = gt_isqrt32((1u << 30) - c * c);       /* sin(theta), Q15 */
  gt_dirc e1[3], e2[3];
  perp_basis(ax, e1, e2);
  gt_wide v[3]; /* Q29 each, below 2^30 in size */
  for (unsigned a = 0; a < 3; a++)
    v[a] = rc * ax[a] + (sn * disc_offset(xy, e1, e2, a) >> 1);
  if (!k_unit(v, out))
    for (int a = 0; a < 3; a++)
      out[a] = ax[a];
}

/* Spread a reflected (side 1) or refracted (side -1) ray's direction over
 * the material's lobe: index 0 gloss, 1 translucency. A direction the lobe
 * takes through the surface (to the wrong side of n, which faces the
 * incoming ray) is mirrored back across its plane. */
static void spread(const gt_scene_params *sp, const gt_ray *parent, unsigned exponent,
                   unsigned index, const gt_dirc n[3], int side, gt_ray *c, uint8_t *out_draws) {
  int32_t xy[2];
  draw_point(sp, parent, GT_RNG_LOBE, index, 1, xy);
  lobe_dir(c->dir, exponent, xy, c->dir);
  c->spread = 1;
  out_draws[0]++;
  int32_t dn = k_dir_dot(c->dir, n) >> 14; /* Q14 */
  if (side > 0 ? dn < 0 : dn > 0) {
    gt_wide v[3]; /* d - 2 (d.n) n, Q28 */
    for (int a = 0; a < 3; a++)
      v[a] = c->dir[a] * 16384 - 2 * dn * n[a];
    k_unit(v, c->dir);
  }
}
#endif

static void child_base(const gt_ray *r, const gt_pos p[3], gt_ray *c, uint8_t kind) {
  c->kind = kind;
  c->depth = (uint8_t)(r->depth + 1);
  c->light = 0;
  c->spread = 0;
  c->route = GT_ROUTE_TRACE;
  c->px = r->px;
  c->py = r->py;
  gt_coord_from_pos(p, c->origin);
}

/* The surface normal at p faced toward the incoming ray (d.N <= 0; for a
 * smooth triangle the interpolated one, if that faces the ray too).
 * Returns d.N; *entering is 1 if the geometric normal already faced it. */
static gt_kdot facing_normal(const gt_ray *r, const gt_surface *s, const gt_pos p[3], gt_dirc n[3],
                             int *entering) {
  gt_surface_normal(s, p, n);
  gt_kdot dn = k_dir_dot(r->dir, n);
  *entering = dn <= 0;
  if (!*entering) {
    n[0] = (gt_dirc)-n[0];
    n[1] = (gt_dirc)-n[1];
    n[2] = (gt_dirc)-n[2];
    dn = -dn;
  }
#if GT_OPT_SMOOTH
  gt_dirc ns[3];
  if (gt_smooth_normal(s, p, n, ns)) {
    gt_kdot dns = k_dir_dot(r->dir, ns);
    if (dns < 0) {
      n[0] = ns[0];
      n[1] = ns[1];
      n[2] = ns[2];
      dn = dns;
    }
  }
#endif
  return dn;
}

/* The ambient share of the diffuse reflection goes home at once. */
static void ambient_return(const gt_scene_params *sp, const gt_material *m, const gt_ray *r,
                           gt_shade_out *out) {
  int any = 0;
  for (int c = 0; c < 3; c++) {
    out->ret.value[c] = k_ambient(r->weight[c], m->color[c], m->kd, sp->ambient);
    any |= out->ret.value[c] > 0;
  }
  if (any) {
    out->has_return = 1;
    out->ret.px = r->px;
    out->ret.py = r->py;
  }
}

/* A shadow ray toward every light the surface faces, carrying the diffuse
 * (Lambert) and highlight (Phong) light it would deliver: shot even if it
 * carries nothing (SPD: every light the surface faces). */
static void shadow_rays(const gt_scene_params *sp, const gt_material *m, const gt_ray *r,
                        const gt_pos p[3], const gt_dirc n[3], gt_kdot dn, gt_shade_out *out) {
  gt_coord o[3];
  gt_coord_from_pos(p, o);
  gt_kcos nv = k_cos_facing(dn); /* N.V with V = -d, >= 0 */
  for (unsigned l = 0; l < sp->nlights; l++) {
    gt_dirc L[3];
    gt_wpos buf[3];
    const gt_wpos *q = gt_light_point(sp, r, l, o, buf);
#if DIST_ON
    out->area_points += q == buf;
#endif
    if (!gt_direction_to(o, q, L))
      continue;
    gt_kcos ndotl = k_cos(k_dir_dot(n, L));
    if (ndotl <= 0)
      continue; /* surface faces away: no shadow ray */
    gt_klevel diffuse = k_diffuse(m->kd, ndotl), spec = 0;
    if (m->ks > 0 && m->shine) {
      gt_kcos rv = k_phong_cos(ndotl, nv, L, r->dir);
      if (rv > 0)
        spec = k_specular(m->ks, rv, m->shine);
    }
    gt_ray *sh = &out->rays[out->nrays];
    for (int c = 0; c < 3; c++)
      sh->weight[c] =
          k_shadow_weight(r->weight[c], sp->lights[l].color[c], m->color[c], diffuse, spec);
    child_base(r, p, sh, GT_RAY_SHADOW);
    sh->depth = r->depth;
    sh->light = (uint8_t)l;
    sh->dir[0] = L[0];
    sh->dir[1] = L[1];
    sh->dir[2] = L[2];
    out->nrays++;
  }
}

/* SPD conventions (docs/architecture.md, "SPD statistics"): below the
 * depth limit every hit on a reflecting or transmitting surface spawns a
 * reflected ray and every hit on a transmitter a refracted one, whatever
 * their weight (no adaptive cut-off); total internal reflection turns the
 * refracted share into the one reflected ray. */
static void reflected_and_refracted(const gt_scene_params *sp, const gt_material *m,
                                    const gt_ray *r, const gt_pos p[3], const gt_dirc n[3],
                                    gt_kdot dn, int entering, gt_shade_out *out) {
  (void)sp;
  if (!(m->ks > 0) && !(m->t > 0))
    return;
  gt_wide v[3];
  gt_kshare kr = m->ks; /* reflected share */
  int refract = 0;
  if (m->t > 0) {
    refract = k_refraction(m->ior, entering, dn, r->dir, n, v);
    if (!refract) /* total internal reflection */
      kr += m->t;
  }
  {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++)
      c->weight[k] = k_weight_scaled(r->weight[k], kr);
    gt_wide rv[3];
    for (int a = 0; a < 3; a++)
      rv[a] = k_reflect(r->dir[a], dn, n[a]);
    child_base(r, p, c, GT_RAY_REFLECTED);
    if (k_unit(rv, c->dir)) {
#if DIST_ON
      if (m->gloss)
        spread(sp, r, m->gloss, 0, n, 1, c, &out->lobe_draws);
#endif
      out->nrays++;
    }
  }
  if (refract) {
    gt_ray *c = &out->rays[out->nrays];
    for (int k = 0; k < 3; k++)
      c->weight[k] = k_weight_refracted(r->weight[k], m->t);
    child_base(r, p, c, GT_RAY_REFRACTED);
    if (k_unit(v, c->dir)) {
#if DIST_ON
      if (m->translucency)
        spread(sp, r, m->translucency, 1, n, -1, c, &out->lobe_draws);
#endif
      out->nrays++;
    }
  }
}

#if GT_OPT_FOG && !GT_REFERENCE
/* Perlin's fog (docs/sampling.md, "Fog"; docs/fixed-point.md, 6.2b), in
 * 32-bit products but one: heights and lengths are below 2^17 array units
 * (the cube's diagonal, and GT_FOG_THICKNESS_MAX). */

int gt_fog_through(const gt_scene_params *sp, gt_ray *r, gt_tval len, gt_rlight add[3]) {
  const gt_fog_rec *f = &sp->fog;
  if (!f->density || r->kind == GT_RAY_SHADOW || len <= 0)
    return 0;
  int32_t le = len; /* the length of fog at full density that does as much */
  if (f->thickness) {
    int32_t w = (int32_t)f->thickness, h0 = 0, du = 0;
    for (int a = 0; a < 3; a++) { /* 16 x 16-bit products (muls.w); sums < 3 2^29 */
      h0 += (int32_t)(int16_t)(r->origin[a] >> 1) * f->up[a];
      du += (int32_t)r->dir[a] * f->up[a];
    }
    h0 = (h0 >> 13) - f->base;                        /* the origin's height above the base */
    int32_t dh = (int32_t)(gt_fx_mul(len, du) >> 28); /* the rise over the segment */
    int32_t x0 = dh < 0 ? h0 + dh : h0, x1 = dh < 0 ? h0 : h0 + dh; /* x0 <= x1 */
    int64_t num, den;
    if (x1 - x0 < 4) { /* near level: the density at its middle */
      int32_t x = h0 + dh / 2;
      num = x <= 0 ? 1 : x >= w ? 0 : w - x;
      den = x <= 0 || x >= w ? 1 : w;
    } else {
      /* Perlin's F(x1) - F(x0) over the rise x1 - x0, piece by piece: the
       * heights below the base count whole, those within the layer at
       * the density of their middle (exact: it is linear there), those
       * above nothing; in 2^-14 array units, exact to the floor */
      int32_t lo = x0 > 0 ? x0 : 0, hi = x1 < w ? x1 : w;
      num = x0 < 0 ? (int64_t)((x1 < 0 ? x1 : 0) - x0) << 14 : 0;
      if (hi > lo) /* (hi - lo) (2 w - lo - hi) <= w^2: the quotient is below 2^13 w <= 2^30 */
        num += k_udiv64_32((uint64_t)gt_fx_mul(hi - lo, 2 * w - lo - hi) << 13, (uint32_t)w);
      den = (int64_t)(x1 - x0) << 14;
    }
    /* num <= den: the quotient is at most len. den is below 2^32 for any
     * segment in the cube (len < 2^17, so x1 - x0 < 2^18); a longer one
     * takes the general division */
    le = (int32_t)(den >> 32 ? len * num / den
                             : k_udiv64_32((uint64_t)(len * num), (uint32_t)den)); /* < 2^17 2^31 */
  }
  int64_t d = gt_fx_mul((int32_t)le, (int32_t)f->density) >> 16; /* 2^-(d / 2^16) crosses */
  uint16_t t8 = 0;                                               /* the share that crosses, Q8 */
  if (d < 9 << 16)
    t8 = (uint16_t)((exp2_neg((uint32_t)d) + 64) >> 7);
  int any = 0;
  for (int c = 0; c < 3; c++) {
    gt_weight kept = (gt_weight)(((uint32_t)(uint16_t)r->weight[c] * t8 + 128) >> 8);
    add[c] = k_background((gt_weight)(r->weight[c] - kept), f->color[c]);
    any |= add[c] > 0;
    r->weight[c] = kept;
  }
  return any;
}
#endif

void gt_shade_hit(const gt_scene_params *sp, const gt_ray *r, const gt_surface *s,
                  const gt_pos p[3], gt_shade_out *out) {
  const gt_material *m = &sp->materials[s->material];
  gt_dirc n[3];
  int entering;
  gt_kdot dn = facing_normal(r, s, p, n, &entering);
  out->has_return = 0;
  out->nrays = 0;
  out->area_points = out->lobe_draws = 0;
  ambient_return(sp, m, r, out);

  shadow_rays(sp, m, r, p, n, dn, out);
  if (r->depth < sp->max_depth)
    reflected_and_refracted(sp, m, r, p, n, dn, entering, out);
}

int gt_shade_escape(const gt_scene_params *sp, const gt_ray *r, gt_ret *ret) {
  int any = 0;
  ret->px = r->px;
  ret->py = r->py;
  for (int c = 0; c < 3; c++) {
    ret->value[c] = r->kind == GT_RAY_SHADOW ? k_carried_light(r->weight[c])
                                             : k_background(r->weight[c], sp->background[c]);
    any |= ret->value[c] > 0;
  }
  return any;
}

uint8_t gt_pixel_to_u8(gt_pixel_sum sum) {
  return k_pixel_u8(sum);
}
