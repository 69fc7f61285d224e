/*
 * gt_shade.h - what happens at an intercept (Cleary et al., ray
 * processing): diffuse light goes home at once as a return packet
 * (ambient term), each light gets a shadow ray carrying the light it would
 * deliver, a specular surface spawns a reflected ray and a transparent one
 * a refracted ray (Snell's law; total internal reflection reflects).
 */
#ifndef GT_SHADE_H
#define GT_SHADE_H

#include "gt_opt.h"
#include "gt_types.h"

typedef struct {
  const gt_material *materials;
  const gt_light *lights;
  unsigned nlights;
  gt_coef ambient;
  gt_coef background[3];
  unsigned max_depth;
  uint8_t sk; /* samples a side of the frame (SAMPLING); 0: one ray per pixel centre */
#if GT_OPT_FOG
  gt_fog_rec fog; /* density 0: no fog (docs/sampling.md, "Fog") */
#endif
} gt_scene_params;

#define GT_SHADE_MAX_RAYS (2 + GT_MAX_LIGHTS)

typedef struct {
  int has_return;
  gt_ret ret;
  unsigned nrays;
  gt_ray rays[GT_SHADE_MAX_RAYS];
  /* the work of distributed shading, for the node's counters: points of
   * area lights drawn, rays spread over a lobe */
  uint8_t area_points, lobe_draws;
} gt_shade_out;

/* Shade the hit of ray r on surface s at distance t (point p). */
void gt_shade_hit(const gt_scene_params *sp, const gt_ray *r, const gt_surface *s,
                  const gt_pos p[3], gt_shade_out *out);

/* Light a ray brings home when it leaves the scene: background for
 * traced rays (returns 0 if none), its carried light for a shadow ray. */
int gt_shade_escape(const gt_scene_params *sp, const gt_ray *r, gt_ret *ret);

#if GT_OPT_FOG && !GT_REFERENCE
/* Perlin's fog over the segment of traced ray r from its origin to len
 * array units along it (its hit, or its exit from the cube): r keeps the
 * share of its weight that crosses, and add[] gets the light of the fog
 * the rest sees (Q4.12), which goes home with the segment's return.
 * Returns whether add[] has any; 0 (and r as it was) without fog and for
 * shadow rays. */
int gt_fog_through(const gt_scene_params *sp, gt_ray *r, gt_tval len, gt_rlight add[3]);
#endif

/* The point of light l that the shadow ray r (or the ray r whose hit plans
 * it) aims at from o: a point light's position, or for an area light the
 * point sample r draws on it (docs/sampling.md, "Area lights"), the same
 * on whichever node asks (the ray's pixel fields, depth and origin say
 * which). Returns the point: the light's own position for a point light
 * (nothing computed: the shadow ray's hot path), else q, filled in. */
#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
void gt_area_light_point(const gt_scene_params *sp, const gt_ray *r, unsigned l,
                         const gt_coord o[3], gt_wpos q[3]);
#endif
#if defined(__GNUC__)
__attribute__((always_inline)) /* the point light's path is the shadow ray's hot path */
#endif
static inline const gt_wpos *
gt_light_point(const gt_scene_params *sp, const gt_ray *r, unsigned l, const gt_coord o[3],
               gt_wpos q[3]) {
#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
  if (sp->lights[l].shape != GT_LIGHT_POINT) {
    gt_area_light_point(sp, r, l, o, q);
    return q;
  }
#endif
  (void)r;
  (void)o;
  (void)q;
  return sp->lights[l].pos;
}

/* Final 8-bit value of an accumulated pixel channel. */
uint8_t gt_pixel_to_u8(gt_pixel_sum sum);

#endif
