/*
 * gt_map.h - an NFF scene in array space, in the build's scalar types
 * (fixed point, or double in the reference build).
 */
#ifndef GT_MAP_H
#define GT_MAP_H

#include <stddef.h>
#include "gt_types.h"
#include "nff.h"

typedef struct gt_mapped_scene_s {
  gt_surface *surf; /* surface i has id i and comes from NFF surface i */
  gt_coord (*verts)[3];
  gt_material *mat;
  gt_light light[GT_MAX_LIGHTS];
  gt_camera cam;
  gt_coef ambient, background[3];
  unsigned nsurf, nmat, nlights;
  double scale; /* array units per scene unit */
  int has_fog;  /* the scene's 'fog' line, in array units (docs/sampling.md, "Fog") */
  gt_fog_rec fog;
  /* motion blur (docs/sampling.md, "Motion blur"): the surfaces that move
   * (GT_SURF_MOVING, each with its end point after its vertices) */
  unsigned nmoving;
} gt_mapped_scene;

/* GT_OK; or GT_EINVAL (the scene cannot be mapped: no surfaces, no
 * extent, a degenerate view or polygon, a light or the eye too far) or
 * GT_ENOMEM, with the message in err. */
int gt_map_scene(const gt_nff_scene *sc, const char *path, unsigned width, unsigned height,
                 double ambient, gt_mapped_scene *m, char *err, size_t errcap);
void gt_map_free(gt_mapped_scene *m);
/* --aperture, --focal-length, --focus: the thin lens into m->cam (after
 * gt_map_scene). GT_OK, or GT_EINVAL with the message in err (the focus
 * within the focal length, a lens below one array unit or too large). */
int gt_map_lens(const gt_nff_scene *sc, double fnumber, double focal_mm, double focus,
                gt_mapped_scene *m, char *err, size_t errcap);

#include "gt_render.h"
int gt_render_mapped(const gt_mapped_scene *ms, const char *scene_path, const gt_render_opts *o,
                     gt_render_result *res, char *err, size_t errcap);

#endif
