/*
 * gt_map.c - mapping an NFF scene into array space (docs/architecture.md,
 * "Array space"): the camera's right, down and forward axes become x, y, z;
 * the scene's bounding box, scaled uniformly, fills the cube
 * [0, 65536)^3 with a 1/32 margin; the eye keeps its place.
 */
#include "gt_map.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_errors.h"
#include "gt_pack.h"
#include "gt_vec3.h"

#define PAD (1.0 / 32.0)
#define PI 3.14159265358979323846
#define FORWARD_LEN 268435456.0 /* 2^28: length of the camera's forward vector */
#define WIDE_LIMIT 1073741824.0 /* |light|, |eye| below 2^30 array units */

static double clampd(double x, double lo, double hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

#if GT_REFERENCE
static gt_coord to_coord(double x) {
  return clampd(x, 0, GT_CUBE);
}
static gt_coef to_coef(double x) {
  return x < 0 ? 0 : x;
}
static gt_dirc to_dir(double x) {
  return x;
}
static gt_wpos to_wpos(double x) {
  return x;
}
static gt_cam to_cam(double x, double unit) {
  return x / unit;
}
#else
static gt_coord to_coord(double x) {
  return (gt_coord)lround(clampd(x, 0, GT_CUBE - 1));
}
static gt_coef to_coef(double x) {
  return (gt_coef)lround(clampd(x * 32768.0, 0, 65535));
}
static gt_dirc to_dir(double x) {
  return (gt_dirc)lround(clampd(x * 16384.0, -16384, 16384));
}
static gt_wpos to_wpos(double x) {
  return (gt_wpos)lround(x);
}
static gt_cam to_cam(double x, double unit) {
  (void)unit;
  return (gt_cam)lround(x);
}
#endif

static int unit3(double v[3]) {
  double l = gt_vec3_len(v);
  if (!(l > 0))
    return 0;
  for (int i = 0; i < 3; i++)
    v[i] /= l;
  return 1;
}

void gt_map_free(gt_mapped_scene *m) {
  free(m->surf);
  free(m->verts);
  free(m->mat);
  memset(m, 0, sizeof *m);
}

/* A cone radius in array units: like a sphere's, at least one unit unless
 * it is 0 (a pointed end). */
static gt_coord cone_radius(double r) {
#if GT_REFERENCE
  return r;
#else
  return (gt_coord)(r > 0 ? lround(clampd(r, 1, GT_CUBE - 1)) : 0);
#endif
}

/* The camera frame (x = right, y = down, z = forward, the eye at the
 * origin) and, once the scene's extent is known, the uniform scale and
 * the shift that put its bounding box in the middle of the cube. */
typedef struct {
  double r[3], d[3], f[3];
  const double *from;
  double scale, shift[3];
} array_frame;

/* p in the camera frame */
static void rot(const array_frame *fr, const double p[3], double out[3]) {
  double rel[3];
  gt_vec3_sub(p, fr->from, rel);
  out[0] = gt_vec3_dot(rel, fr->r);
  out[1] = gt_vec3_dot(rel, fr->d);
  out[2] = gt_vec3_dot(rel, fr->f);
}

/* p in array space */
static void to_array(const array_frame *fr, const double p[3], double out[3]) {
  double q[3];
  rot(fr, p, q);
  for (int a = 0; a < 3; a++)
    out[a] = q[a] * fr->scale + fr->shift[a];
}

/* A cone in array space. If its ends round to the same point (an axis
 * under a unit long), the apex moves one unit along the axis's largest
 * component (the base, backwards, at the cube's edge): the cone keeps a
 * direction and stays within a unit of the scene's. */
static void map_cone(const gt_nff_surface *s, gt_surface *t, const array_frame *fr) {
  double e[2][3];
  gt_coord base[3], apex[3];
  to_array(fr, s->base, e[0]);
  to_array(fr, s->apex, e[1]);
  for (int a = 0; a < 3; a++) {
    base[a] = to_coord(e[0][a]);
    apex[a] = to_coord(e[1][a]);
  }
  if (base[0] == apex[0] && base[1] == apex[1] && base[2] == apex[2]) {
    int m = 0;
    for (int a = 1; a < 3; a++)
      if (fabs(e[1][a] - e[0][a]) > fabs(e[1][m] - e[0][m]))
        m = a;
    int up = e[1][m] >= e[0][m];
    if (up ? apex[m] < GT_CUBE - 1 : apex[m] > 0)
      apex[m] = (gt_coord)(apex[m] + (up ? 1 : -1));
    else
      base[m] = (gt_coord)(base[m] + (up ? -1 : 1));
  }
  t->kind = GT_SURF_CONE;
  for (int a = 0; a < 3; a++)
    t->center[a] = base[a];
  t->radius = cone_radius(s->base_radius * fr->scale);
  gt_cone_set_apex(t, apex, cone_radius(s->apex_radius * fr->scale));
}

/* The camera frame of the scene's view, and the checks on the scene as a
 * whole. */
static int camera_frame(const gt_nff_scene *sc, const char *path, array_frame *fr, char *err,
                        size_t errcap) {
  double up[3];
  memset(fr, 0, sizeof *fr);
  fr->from = sc->from;
  gt_vec3_sub(sc->at, sc->from, fr->f);
  if (!unit3(fr->f)) {
    snprintf(err, errcap, "%s: view 'from' and 'at' are the same point", path);
    return GT_EINVAL;
  }
  gt_vec3_cross(fr->f, sc->up, fr->r);
  if (!unit3(fr->r)) {
    snprintf(err, errcap, "%s: view 'up' is parallel to the view direction", path);
    return GT_EINVAL;
  }
  gt_vec3_cross(fr->r, fr->f, up);
  for (int i = 0; i < 3; i++)
    fr->d[i] = -up[i];
  if (sc->nsurfaces == 0) {
    snprintf(err, errcap, "%s: the scene has no surfaces", path);
    return GT_EINVAL;
  }
  if ((unsigned long)sc->nsurfaces > GT_SURFACE_ID_MAX) {
    snprintf(err, errcap, "%s: %d surfaces: at most %lu", path, sc->nsurfaces,
             (unsigned long)GT_SURFACE_ID_MAX);
    return GT_EINVAL;
  }
  return GT_OK;
}

/* Grow the box [lo, hi] by one surface, in the camera frame; count the
 * vertex slots a polygon needs. */
static void bound_surface(const array_frame *fr, const gt_nff_surface *s, double lo[3],
                          double hi[3], size_t *verts) {
  double q[3];
  if (s->kind == GT_NFF_SPHERE) {
    rot(fr, s->center, q);
    for (int a = 0; a < 3; a++) {
      lo[a] = fmin(lo[a], q[a] - s->radius);
      hi[a] = fmax(hi[a], q[a] + s->radius);
    }
  } else if (s->kind == GT_NFF_CONE) {
    /* the box of the two end discs: half-width r sqrt(1 - w_a^2) */
    double qb[3], qa[3], w[3];
    rot(fr, s->base, qb);
    rot(fr, s->apex, qa);
    gt_vec3_sub(qa, qb, w);
    unit3(w);
    for (int a = 0; a < 3; a++) {
      double wf = sqrt(fmax(0, 1 - w[a] * w[a]));
      lo[a] = fmin(lo[a], fmin(qb[a] - s->base_radius * wf, qa[a] - s->apex_radius * wf));
      hi[a] = fmax(hi[a], fmax(qb[a] + s->base_radius * wf, qa[a] + s->apex_radius * wf));
    }
  } else {
    /* a smooth triangle keeps its 3 vertex normals after its vertices */
    *verts += (size_t)s->nverts + (s->normals && s->nverts == GT_SMOOTH_VERTS ? 3 : 0);
    for (int k = 0; k < s->nverts; k++) {
      rot(fr, s->verts[k], q);
      for (int a = 0; a < 3; a++) {
        lo[a] = fmin(lo[a], q[a]);
        hi[a] = fmax(hi[a], q[a]);
      }
    }
  }
}

static int moves(const gt_nff_surface *s) {
  return s->motion[0] != 0 || s->motion[1] != 0 || s->motion[2] != 0;
}

/* A moving surface's box grows by its box moved by its motion (in the
 * camera frame: a rotation of the displacement), so that every place it
 * takes over the shutter lies in the cube; it needs one more vertex slot
 * (gt_types.h, GT_SURF_MOVING). */
static void bound_moving(const array_frame *fr, const gt_nff_surface *s, double lo[3], double hi[3],
                         size_t *verts) {
  double slo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, shi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  bound_surface(fr, s, slo, shi, verts);
  double d[3] = {gt_vec3_dot(s->motion, fr->r), gt_vec3_dot(s->motion, fr->d),
                 gt_vec3_dot(s->motion, fr->f)};
  for (int a = 0; a < 3; a++) {
    lo[a] = fmin(lo[a], fmin(slo[a], slo[a] + d[a]));
    hi[a] = fmax(hi[a], fmax(shi[a], shi[a] + d[a]));
  }
  (*verts)++;
}

/* The scale and shift that fit the scene's box into the cube, and the
 * vertex slots its polygons need. */
static int fit_scene(const gt_nff_scene *sc, const char *path, array_frame *fr, size_t *verts,
                     char *err, size_t errcap) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  *verts = 0;
  for (int i = 0; i < sc->nsurfaces; i++) {
    if (moves(&sc->surfaces[i]))
      bound_moving(fr, &sc->surfaces[i], lo, hi, verts);
    else
      bound_surface(fr, &sc->surfaces[i], lo, hi, verts);
  }
  double extent = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
  if (!(extent > 0) || !isfinite(extent)) {
    snprintf(err, errcap, "%s: the scene has no extent", path);
    return GT_EINVAL;
  }
  fr->scale = GT_CUBE * (1 - 2 * PAD) / extent;
  for (int a = 0; a < 3; a++) /* centre each axis in the cube */
    fr->shift[a] = GT_CUBE * 0.5 - fr->scale * (lo[a] + hi[a]) * 0.5;
  return GT_OK;
}

static void map_sphere(const gt_nff_surface *s, gt_surface *t, const array_frame *fr) {
  double c[3];
  to_array(fr, s->center, c);
  t->kind = GT_SURF_SPHERE;
  for (int a = 0; a < 3; a++)
    t->center[a] = to_coord(c[a]);
  double rad = s->radius * fr->scale;
#if GT_REFERENCE
  t->radius = rad;
#else
  t->radius = (gt_coord)lround(clampd(rad, 1, GT_CUBE - 1));
#endif
}

/* A 'pp' triangle's vertex normals turned into the array frame (a
 * rotation; the uniform scale leaves directions alone). */
static void map_vertex_normals(const gt_nff_surface *s, gt_surface *t, const array_frame *fr) {
  t->flags = GT_SURF_SMOOTH;
  gt_dirc(*vn)[3] = gt_vnormal_slots(t->verts);
  for (int k = 0; k < GT_SMOOTH_VERTS; k++) {
    double q[3] = {gt_vec3_dot(s->normals[k], fr->r), gt_vec3_dot(s->normals[k], fr->d),
                   gt_vec3_dot(s->normals[k], fr->f)};
    unit3(q); /* the loader refuses zero normals */
    for (int a = 0; a < 3; a++)
      vn[k][a] = to_dir(q[a]);
    if (!vn[k][0] && !vn[k][1] && !vn[k][2])
      vn[k][2] = 1;
  }
}

/* Polygon vertices (already in array space, av) into the surface: the
 * normal by Newell's method, robust for any planar polygon, then the
 * rounded vertices and the plane offset. GT_EINVAL if it has no area. */
static int set_polygon_plane(gt_surface *t, const double (*av)[3], int nv) {
  double nrm[3] = {0, 0, 0};
  for (int k = 0; k < nv; k++) {
    const double *a = av[k], *b = av[(k + 1) % nv];
    nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
    nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
    nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  if (!unit3(nrm))
    return GT_EINVAL;
  for (int a = 0; a < 3; a++)
    t->normal[a] = to_dir(nrm[a]);
  double off = 0;
  for (int k = 0; k < nv; k++) {
    for (int a = 0; a < 3; a++)
      t->verts[k][a] = to_coord(av[k][a]);
    for (int a = 0; a < 3; a++)
      off += (double)t->normal[a] * (double)t->verts[k][a];
  }
  off /= nv;
#if GT_REFERENCE
  t->offset = off;
#else
  t->offset = (int32_t)llround(off);
#endif
  gt_polygon_axes(t);
  return GT_OK;
}

/* A polygon or patch, its vertices from m->verts[*vused]; counts the
 * patches of more than 3 vertices, which are shaded flat. */
static int map_polygon(const gt_nff_surface *s, gt_surface *t, const array_frame *fr,
                       gt_mapped_scene *m, size_t *vused, unsigned *flat_patches, const char *path,
                       char *err, size_t errcap) {
  double(*av)[3] = malloc((size_t)s->nverts * sizeof *av);
  if (!av) {
    snprintf(err, errcap, "out of memory");
    return GT_ENOMEM;
  }
  for (int k = 0; k < s->nverts; k++)
    to_array(fr, s->verts[k], av[k]);
  t->kind = GT_SURF_POLYGON;
  t->nverts = (uint8_t)s->nverts;
  t->verts = &m->verts[*vused];
  if (set_polygon_plane(t, (const double(*)[3])av, s->nverts) != GT_OK) {
    snprintf(err, errcap, "%s:%d: polygon has no area", path, s->line);
    free(av);
    return GT_EINVAL;
  }
  *vused += (size_t)s->nverts;
  if (s->normals && s->nverts == GT_SMOOTH_VERTS) {
    map_vertex_normals(s, t, fr);
    *vused += GT_SMOOTH_VERTS;
  } else if (s->normals) {
    (*flat_patches)++;
  }
  free(av);
  return GT_OK;
}

/* Every surface, in NFF order: surface i gets id i. */
static int map_surfaces(const gt_nff_scene *sc, const char *path, const array_frame *fr,
                        size_t total_verts, gt_mapped_scene *m, char *err, size_t errcap) {
  m->nsurf = (unsigned)sc->nsurfaces;
  m->surf = calloc(m->nsurf, sizeof *m->surf);
  m->verts = calloc(total_verts ? total_verts : 1, sizeof *m->verts);
  m->nmat = (unsigned)sc->nmaterials;
  m->mat = calloc(m->nmat ? m->nmat : 1, sizeof *m->mat);
  if (!m->surf || !m->verts || !m->mat) {
    snprintf(err, errcap, "out of memory mapping %u surfaces", m->nsurf);
    return GT_ENOMEM;
  }
  size_t vused = 0;
  unsigned flat_patches = 0;
  for (unsigned i = 0; i < m->nsurf; i++) {
    const gt_nff_surface *s = &sc->surfaces[i];
    gt_surface *t = &m->surf[i];
    t->id = i;
    t->material = (uint8_t)s->material;
    int rc = GT_OK;
    if (s->kind == GT_NFF_SPHERE)
      map_sphere(s, t, fr);
    else if (s->kind == GT_NFF_CONE)
      map_cone(s, t, fr);
    else
      rc = map_polygon(s, t, fr, m, &vused, &flat_patches, path, err, errcap);
    if (rc != GT_OK)
      return rc;
    if (moves(s)) { /* the slot of its end point (map_motion), after its vertices */
      if (t->kind != GT_SURF_POLYGON)
        t->verts = &m->verts[vused];
      vused++;
    }
  }
  if (flat_patches) /* smooth shading interpolates over triangles only */
    fprintf(stderr,
            "gridtrace: warning: %s: %u polygon patches with more than 3 vertices are shaded "
            "flat\n",
            path, flat_patches);
  return GT_OK;
}

static void map_materials(const gt_nff_scene *sc, gt_mapped_scene *m) {
  for (unsigned i = 0; i < m->nmat; i++) {
    const gt_nff_material *s = &sc->materials[i];
    gt_material *t = &m->mat[i];
    for (int c = 0; c < 3; c++)
      t->color[c] = to_coef(s->color[c]);
    t->kd = to_coef(s->kd);
    t->ks = to_coef(s->ks);
    t->t = to_coef(s->t);
    t->shine = (uint16_t)lround(clampd(s->shine, 0, 65535));
#if GT_OPT_DISTRIBUTED
    t->gloss = (uint16_t)s->gloss; /* integers 0..65535 (the loader's check) */
    t->translucency = (uint16_t)s->translucency;
#endif
#if GT_REFERENCE
    t->ior = s->ior;
#else
    t->ior = (uint16_t)lround(clampd(s->ior * 4096.0, 1, 65535));
#endif
  }
}

/* Motion blur (docs/sampling.md, "Motion blur"): a moving surface keeps
 * its material and takes the end point of its motion, where its reference
 * point is at t = 1, in the vertex slot map_surfaces kept for it; it
 * travels in a MOTION record around its own (gt_pack_surface), at most
 * GT_RECORD_MAX bytes, so a moving polygon has at most
 * MOVING_POLY_MAX_VERTS vertices. A motion that rounds to no array unit
 * leaves the surface still. */
#define MOVING_POLY_MAX_VERTS 252
#if GT_REFERENCE /* gt_pack.c's host-native records */
#define MOVING_POLY_BYTES                                                                          \
  (2u + 3u * sizeof(gt_coord) + sizeof(gt_surface) + MOVING_POLY_MAX_VERTS * sizeof(gt_coord[3]))
#else
#define MOVING_POLY_BYTES (GT_MOTION_HEAD_BYTES + 16u + 6u * MOVING_POLY_MAX_VERTS)
#endif
typedef char moving_polygon_record_fits[MOVING_POLY_BYTES <= GT_RECORD_MAX ? 1 : -1];
static int map_motion(const gt_nff_scene *sc, const char *path, const array_frame *fr,
                      gt_mapped_scene *m, char *err, size_t errcap) {
  for (unsigned i = 0; sc->nmoving && i < m->nsurf; i++) {
    const gt_nff_surface *s = &sc->surfaces[i];
    gt_surface *t = &m->surf[i];
    if (!moves(s))
      continue;
    double d[3] = {gt_vec3_dot(s->motion, fr->r) * fr->scale,
                   gt_vec3_dot(s->motion, fr->d) * fr->scale,
                   gt_vec3_dot(s->motion, fr->f) * fr->scale};
    if (!lround(d[0]) && !lround(d[1]) && !lround(d[2])) {
      if (t->kind != GT_SURF_POLYGON)
        t->verts = NULL;
      continue;
    }
    if (t->kind == GT_SURF_POLYGON && t->nverts > MOVING_POLY_MAX_VERTS) {
      snprintf(err, errcap, "%s:%d: a moving polygon has at most %d vertices, this one %d", path,
               s->line, MOVING_POLY_MAX_VERTS, s->nverts);
      return GT_EINVAL;
    }
    const gt_coord *ref = gt_surface_ref_point(t);
    gt_coord *end = t->verts[gt_surface_motion_slot(t)];
    for (int a = 0; a < 3; a++) {
      double e = (double)ref[a] + (double)to_wpos(d[a]);
      if (!(e >= 0 && e <= (GT_REFERENCE ? GT_CUBE : GT_CUBE - 1))) { /* the fit prevents it */
        snprintf(err, errcap, "%s:%d: the motion takes the surface out of the array's cube", path,
                 s->line);
        return GT_EINVAL;
      }
      end[a] = (gt_coord)e;
    }
    t->flags |= GT_SURF_MOVING;
    m->nmoving++;
  }
  return GT_OK;
}

/* An area light's shape and size (docs/sampling.md, "Area lights"): the
 * radius and the edges in array units, each within GT_AREA_EDGE_MAX (half
 * the cube's width: the nodes place its points with 16-bit products), and
 * at least one array unit (a smaller one is a point, and is one). */
static int map_area_light(const gt_nff_light *L, unsigned i, const char *path,
                          const array_frame *fr, gt_mapped_scene *m, char *err, size_t errcap) {
#if GT_OPT_DISTRIBUTED
  gt_light *t = &m->light[i];
  memset(t->edge, 0, sizeof t->edge);
  t->shape = GT_LIGHT_POINT;
  if (L->shape == GT_NFF_POINT_LIGHT)
    return GT_OK;
  double e[2][3] = {{L->radius * fr->scale, 0, 0}, {0, 0, 0}}, big = 0, len[2] = {0, 0};
  if (L->shape == GT_NFF_PARALLELOGRAM_LIGHT)
    for (int k = 0; k < 2; k++) { /* directions: turned into the camera frame and scaled */
      e[k][0] = gt_vec3_dot(L->edge[k], fr->r) * fr->scale;
      e[k][1] = gt_vec3_dot(L->edge[k], fr->d) * fr->scale;
      e[k][2] = gt_vec3_dot(L->edge[k], fr->f) * fr->scale;
    }
  for (int k = 0; k < 2; k++)
    for (int a = 0; a < 3; a++) {
      big = fmax(big, fabs(e[k][a]));
      len[k] += e[k][a] * e[k][a];
      t->edge[k][a] = (gt_wpos)lround(e[k][a]);
    }
  if (big > GT_AREA_EDGE_MAX) {
    snprintf(err, errcap,
             "%s: light %u is too large for the array's fixed point (%s %.3g scene units; at "
             "most %.3g)",
             path, i + 1, L->shape == GT_NFF_SPHERE_LIGHT ? "radius" : "an edge component",
             big / fr->scale, GT_AREA_EDGE_MAX / fr->scale);
    return GT_EINVAL;
  }
  if (len[0] < 1 || (L->shape == GT_NFF_PARALLELOGRAM_LIGHT && len[1] < 1))
    return GT_OK; /* below an array unit: the point it is at this scale */
  t->shape = L->shape == GT_NFF_SPHERE_LIGHT ? GT_LIGHT_SPHERE : GT_LIGHT_PARALLELOGRAM;
  for (int k = 0; k < 2; k++) /* a rounded edge of 0 would make the record invalid */
    if (t->shape == GT_LIGHT_PARALLELOGRAM && !t->edge[k][0] && !t->edge[k][1] && !t->edge[k][2])
      t->edge[k][0] = 1;
  (void)m;
  return GT_OK;
#else
  (void)i;
  (void)fr;
  (void)m;
  if (L->shape == GT_NFF_POINT_LIGHT)
    return GT_OK;
  snprintf(err, errcap, "%s: this build has no area lights (GT_OPT_DISTRIBUTED=0)", path);
  return GT_EINVAL;
#endif
}

/* SPD convention: each of L lights has intensity 1/sqrt(L). */
static int map_lights(const gt_nff_scene *sc, const char *path, const array_frame *fr,
                      gt_mapped_scene *m, char *err, size_t errcap) {
  m->nlights = (unsigned)sc->nlights;
  double li = sc->nlights ? 1.0 / sqrt((double)sc->nlights) : 0;
  for (unsigned i = 0; i < m->nlights; i++) {
    double p[3];
    to_array(fr, sc->lights[i].pos, p);
    for (int a = 0; a < 3; a++) {
      if (!(fabs(p[a]) < WIDE_LIMIT)) {
        snprintf(err, errcap, "%s: light %u is too far from the scene (%.3g cube widths)", path,
                 i + 1, fabs(p[a]) / GT_CUBE);
        return GT_EINVAL;
      }
      m->light[i].pos[a] = to_wpos(p[a]);
      m->light[i].color[a] = to_coef(sc->lights[i].color[a] * li);
    }
    int rc = map_area_light(&sc->lights[i], i, path, fr, m, err, errcap);
    if (rc != GT_OK)
      return rc;
  }
  return GT_OK;
}

/* The eye, the eye rays and the background. Eye ray (i, j): forward +
 * (2i+1-W) right + (2j+1-H) down, where right and down are half a pixel
 * on an image plane at distance 1, and the field of view spans the image
 * width (square pixels). */
static int map_camera(const gt_nff_scene *sc, const char *path, const array_frame *fr,
                      unsigned width, unsigned height, gt_mapped_scene *m, char *err,
                      size_t errcap) {
  for (int a = 0; a < 3; a++) {
    double eye = fr->shift[a]; /* the eye is the origin of the camera frame */
    if (!(fabs(eye) < WIDE_LIMIT)) {
      snprintf(err, errcap, "%s: the eye is too far from the scene (%.3g cube widths)", path,
               fabs(eye) / GT_CUBE);
      return GT_EINVAL;
    }
    m->cam.eye[a] = to_wpos(eye);
  }
  double half = tan(sc->angle * 0.5 * PI / 180.0) / width;
  m->cam.width = (uint16_t)width;
  m->cam.height = (uint16_t)height;
  for (int a = 0; a < 3; a++) {
    m->cam.forward[a] = to_cam(a == 2 ? FORWARD_LEN : 0, FORWARD_LEN);
    m->cam.right[a] = to_cam(a == 0 ? FORWARD_LEN * half : 0, FORWARD_LEN);
    m->cam.down[a] = to_cam(a == 1 ? FORWARD_LEN * half : 0, FORWARD_LEN);
    m->background[a] = to_coef(sc->background[a]);
  }
  return GT_OK;
}

/* Cook, Porter and Carpenter's thin lens (docs/sampling.md, "Depth of
 * field"): diameter F / n for focal length F (mm; a scene unit is a metre)
 * and f-number n, focused on the plane `focus` scene units ahead of the eye
 * (0: the view's 'at'). A lens point (x, y) of the unit disc moves the ray's
 * origin by lens_radius (x, y) and its direction, whose forward part is
 * FORWARD_LEN, by -lens_slope (x, y), so that every ray of a pixel meets the
 * centre ray on the focal plane: lens_slope = lens_radius FORWARD_LEN /
 * focus, in array units. */
int gt_map_lens(const gt_nff_scene *sc, double fnumber, double focal_mm, double focus,
                gt_mapped_scene *m, char *err, size_t errcap) {
  double view[3], f = focal_mm / 1000.0;
  gt_vec3_sub(sc->at, sc->from, view);
  double p = focus > 0 ? focus : gt_vec3_len(view);
  double ra = f / fnumber / 2 * m->scale, pa = p * m->scale;
  if (!(p > f)) {
    snprintf(err, errcap,
             "--focus %g: the plane in focus must lie beyond the focal length (%g scene units)", p,
             f);
    return GT_EINVAL;
  }
  if (!(ra >= 1)) {
    snprintf(err, errcap,
             "--aperture %g: a lens of radius %.3g scene units is less than one array unit (%.3g "
             "scene units): open the aperture (a smaller f-number) or lengthen --focal-length",
             fnumber, f / fnumber / 2, 1 / m->scale);
    return GT_EINVAL;
  }
  double slope = ra * FORWARD_LEN / pa;
  if (!(ra <= GT_LENS_RADIUS_MAX) || !(slope <= GT_LENS_SLOPE_MAX)) {
    snprintf(err, errcap,
             "--aperture %g: a lens of radius %.3g scene units focused at %g is too large for the "
             "array (at most %g scene units, and focused farther than 1/4 of its radius)",
             fnumber, f / fnumber / 2, p, GT_LENS_RADIUS_MAX / m->scale);
    return GT_EINVAL;
  }
  m->cam.lens_radius = to_wpos(ra);
  m->cam.lens_slope = to_cam(slope, FORWARD_LEN);
  return GT_OK;
}

/* Perlin's fog into array space (docs/sampling.md, "Fog"): the density
 * per array unit times log2(e) in units of 2^-32, and for a layer its base
 * and thickness as heights along the view's 'up' in array units (the
 * frame is a rotation and a uniform scale, so heights map linearly). */
static int map_fog(const gt_nff_scene *sc, const char *path, const array_frame *fr,
                   gt_mapped_scene *m, char *err, size_t errcap) {
  gt_fog_rec *f = &m->fog;
  memset(f, 0, sizeof *f);
  if (!(m->has_fog = sc->has_fog))
    return GT_OK;
  double k = sc->fog_density / fr->scale * 1.4426950408889634 * 4294967296.0;
  if (!(k >= 0.5 && k < 2147483647.0)) {
    snprintf(err, errcap,
             "%s: fog density %g is too %s for the array's fixed point (%.3g to %.3g per scene "
             "unit here)",
             path, sc->fog_density, k < 0.5 ? "thin" : "dense",
             0.5 * fr->scale / (1.4426950408889634 * 4294967296.0),
             2147483647.0 * fr->scale / (1.4426950408889634 * 4294967296.0));
    return GT_EINVAL;
  }
  f->density = (uint32_t)lround(k);
  for (int c = 0; c < 3; c++)
    f->color[c] = (uint16_t)to_coef(sc->fog_color[c]);
  if (!(sc->fog_thickness > 0))
    return GT_OK;
  double up[3], zero[3] = {0, 0, 0}, a0[3], a1[3], u[3], l = gt_vec3_len(sc->up);
  for (int a = 0; a < 3; a++)
    up[a] = sc->up[a] / l;
  to_array(fr, zero, a0);
  to_array(fr, up, a1);
  for (int a = 0; a < 3; a++)
    u[a] = (a1[a] - a0[a]) / fr->scale; /* a unit vector: the frame is a rotation */
  double base = sc->fog_base * fr->scale + gt_vec3_dot(a0, u), w = sc->fog_thickness * fr->scale;
  if (!(fabs(base) < WIDE_LIMIT) || !(w >= 1 && w <= GT_FOG_THICKNESS_MAX)) {
    snprintf(err, errcap,
             "%s: fog base %g and thickness %g do not fit the array (the thickness must be %.3g "
             "to %.3g scene units here)",
             path, sc->fog_base, sc->fog_thickness, 1 / fr->scale,
             GT_FOG_THICKNESS_MAX / fr->scale);
    return GT_EINVAL;
  }
  f->base = (int32_t)lround(base);
  f->thickness = (uint32_t)lround(w);
  for (int a = 0; a < 3; a++)
    f->up[a] = (int16_t)lround(clampd(u[a] * 16384.0, -16384, 16384));
  return GT_OK;
}

int gt_map_scene(const gt_nff_scene *sc, const char *path, unsigned width, unsigned height,
                 double ambient, gt_mapped_scene *m, char *err, size_t errcap) {
  array_frame fr;
  size_t total_verts;
  memset(m, 0, sizeof *m);
  int rc = camera_frame(sc, path, &fr, err, errcap);
  if (rc == GT_OK)
    rc = fit_scene(sc, path, &fr, &total_verts, err, errcap);
  if (rc != GT_OK)
    return rc;
  m->scale = fr.scale;
  rc = map_surfaces(sc, path, &fr, total_verts, m, err, errcap);
  if (rc == GT_OK) {
    map_materials(sc, m);
    rc = map_motion(sc, path, &fr, m, err, errcap);
  }
  if (rc == GT_OK)
    rc = map_lights(sc, path, &fr, m, err, errcap);
  if (rc == GT_OK)
    rc = map_camera(sc, path, &fr, width, height, m, err, errcap);
  if (rc == GT_OK)
    rc = map_fog(sc, path, &fr, m, err, errcap);
  if (rc != GT_OK) {
    gt_map_free(m);
    return rc;
  }
  m->ambient = to_coef(ambient);
  return GT_OK;
}
