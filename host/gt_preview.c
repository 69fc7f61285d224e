/*
 * gt_preview.c - OSMesa rasterisation of a mapped scene and the ray
 * tracer's primary visibility, for `gridtrace preview` and `gridtrace
 * crosscheck`. Projection, tessellation and polygon filling: gt_preview.h.
 *
 * Legacy OpenGL only (glBegin/glEnd, glLoadMatrixd), no GLU. Vertices are
 * sent relative to the eye, computed in double on the host, so the float
 * pipeline never has to cancel a large translation.
 */
#include "gt_preview.h"
#include <GL/gl.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_errors.h"
#include "gt_geom.h"
#include "gt_vec3.h"

/* OSMesa is loaded when a picture is rasterised, not linked: linked, it
 * (and the LLVM it brings) costs every gridtrace command about 20 ms at
 * start (measured: 18.8 ms of CPU for an empty program linked with it,
 * 0.6 without), a render of a big scene a few percent. The functions used,
 * called through gl_api's pointers under their own names (past gl_load). */
#define GL_FUNCS(X)                                                                                \
  X(OSMesaCreateContextExt);                                                                       \
  X(OSMesaDestroyContext);                                                                         \
  X(OSMesaMakeCurrent);                                                                            \
  X(OSMesaPixelStore);                                                                             \
  X(glBegin);                                                                                      \
  X(glClear);                                                                                      \
  X(glClearColor);                                                                                 \
  X(glClearDepth);                                                                                 \
  X(glClearStencil);                                                                               \
  X(glColor3d);                                                                                    \
  X(glColor3ub);                                                                                   \
  X(glColorMask);                                                                                  \
  X(glDepthFunc);                                                                                  \
  X(glDepthMask);                                                                                  \
  X(glDisable);                                                                                    \
  X(glEnable);                                                                                     \
  X(glEnd);                                                                                        \
  X(glFinish);                                                                                     \
  X(glGetError);                                                                                   \
  X(glGetIntegerv);                                                                                \
  X(glLoadIdentity);                                                                               \
  X(glLoadMatrixd);                                                                                \
  X(glMatrixMode);                                                                                 \
  X(glShadeModel);                                                                                 \
  X(glStencilFunc);                                                                                \
  X(glStencilOp);                                                                                  \
  X(glVertex3d);                                                                                   \
  X(glViewport);
static struct {
#define GL_FIELD(f) __typeof__(&f) f
  GL_FUNCS(GL_FIELD)
#undef GL_FIELD
} gl_api;
static int gl_load(char *err, size_t errcap) {
  static void *lib;
  if (lib)
    return GT_OK;
  void *h = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
  if (!h)
    h = dlopen("libOSMesa.so", RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char *why = dlerror();
    snprintf(err, errcap, "OSMesa: cannot load libOSMesa.so.8 (%s)", why ? why : "not found");
    return GT_EFAIL;
  }
#define LOAD_GL_FUNC(f)                                                                            \
  do {                                                                                             \
    if (!(*(void **)&gl_api.f = dlsym(h, #f))) {                                                   \
      snprintf(err, errcap, "OSMesa: libOSMesa.so.8 has no %s", #f);                               \
      dlclose(h);                                                                                  \
      return GT_EFAIL;                                                                             \
    }                                                                                              \
  } while (0)
  GL_FUNCS(LOAD_GL_FUNC)
#undef LOAD_GL_FUNC
  lib = h;
  return GT_OK;
}

#define GL_CALL(f) (gl_api.f)
#define OSMesaCreateContextExt GL_CALL(OSMesaCreateContextExt)
#define OSMesaDestroyContext GL_CALL(OSMesaDestroyContext)
#define OSMesaMakeCurrent GL_CALL(OSMesaMakeCurrent)
#define OSMesaPixelStore GL_CALL(OSMesaPixelStore)
#define glBegin GL_CALL(glBegin)
#define glClear GL_CALL(glClear)
#define glClearColor GL_CALL(glClearColor)
#define glClearDepth GL_CALL(glClearDepth)
#define glClearStencil GL_CALL(glClearStencil)
#define glColor3d GL_CALL(glColor3d)
#define glColor3ub GL_CALL(glColor3ub)
#define glColorMask GL_CALL(glColorMask)
#define glDepthFunc GL_CALL(glDepthFunc)
#define glDepthMask GL_CALL(glDepthMask)
#define glDisable GL_CALL(glDisable)
#define glEnable GL_CALL(glEnable)
#define glEnd GL_CALL(glEnd)
#define glFinish GL_CALL(glFinish)
#define glGetError GL_CALL(glGetError)
#define glGetIntegerv GL_CALL(glGetIntegerv)
#define glLoadIdentity GL_CALL(glLoadIdentity)
#define glLoadMatrixd GL_CALL(glLoadMatrixd)
#define glMatrixMode GL_CALL(glMatrixMode)
#define glShadeModel GL_CALL(glShadeModel)
#define glStencilFunc GL_CALL(glStencilFunc)
#define glStencilOp GL_CALL(glStencilOp)
#define glVertex3d GL_CALL(glVertex3d)
#define glViewport GL_CALL(glViewport)

#define PI 3.14159265358979323846
/* segments around a sphere that contains the eye (drawn whole) */
#define INSIDE_SEGMENTS 256
/* nearest plane at most this much closer than the far plane (depth precision) */
#define NEAR_MIN_RATIO 1e-4

/* ---- the build's scalar formats, as double ---- */
static double coef_d(gt_coef c) {
#if GT_REFERENCE
  return (double)c;
#else
  return c / 32768.0;
#endif
}

/* The camera as a projection: u = rows * (P - eye), u[2] = depth along the
 * forward axis (array units), pixel direction ki = u[0]/u[2], kj = u[1]/u[2]. */
typedef struct {
  double eye[3];
  double rows[3][3];
  double w, h;
  double px_per_tan; /* pixels per unit of lateral offset at unit depth */
  double depth_norm; /* |rows[2]|: u[2] <= depth_norm * |P - eye| */
} view;

static int setup_view(const gt_camera *c, view *v) {
  double R[3], D[3], F[3];
  for (int a = 0; a < 3; a++) {
    R[a] = (double)c->right[a];
    D[a] = (double)c->down[a];
    F[a] = (double)c->forward[a];
    v->eye[a] = (double)c->eye[a];
  }
  /* inverse of M = [R D F] (columns): rows are (D x F, F x R, R x D) / det */
  double rx[3][3];
  gt_vec3_cross(D, F, rx[0]);
  gt_vec3_cross(F, R, rx[1]);
  gt_vec3_cross(R, D, rx[2]);
  double det = gt_vec3_dot(R, rx[0]);
  double fl = gt_vec3_len(F);
  if (!(fabs(det) > 0) || !(fl > 0))
    return -1;
  for (int r = 0; r < 3; r++)
    for (int a = 0; a < 3; a++)
      v->rows[r][a] = rx[r][a] * fl / det;
  v->w = c->width;
  v->h = c->height;
  v->px_per_tan = fl / (2.0 * gt_vec3_len(R));
  v->depth_norm = gt_vec3_len(v->rows[2]);
  return 0;
}

static void project(const view *v, const double q[3], double u[3]) {
  for (int r = 0; r < 3; r++)
    u[r] = gt_vec3_dot(v->rows[r], q);
}

/* ---- surfaces in double ---- */
static void sphere_of(const gt_surface *s, double c[3], double *r) {
  for (int a = 0; a < 3; a++)
    c[a] = (double)s->center[a];
  *r = (double)s->radius;
}

/* A cone's ends (centre and radius: k = 0 the base, 1 the apex) and a
 * sphere holding it: about the middle of the axis, through both rims. */
static void cone_end(const gt_surface *s, int k, double c[3], double *r) {
  for (int a = 0; a < 3; a++)
    c[a] = k ? (double)gt_cone_apex(s, a) : (double)s->center[a];
  *r = k ? (double)gt_cone_apex_radius(s) : (double)s->radius;
}

static void cone_sphere(const gt_surface *s, double c[3], double *r) {
  double b[3], a[3], rb, ra;
  cone_end(s, 0, b, &rb);
  cone_end(s, 1, a, &ra);
  for (int k = 0; k < 3; k++)
    c[k] = 0.5 * (a[k] + b[k]);
  double h2 = 0;
  for (int k = 0; k < 3; k++)
    h2 += 0.25 * (a[k] - b[k]) * (a[k] - b[k]);
  *r = sqrt(h2 + fmax(ra, rb) * fmax(ra, rb));
}

static void vert_of(const gt_surface *s, unsigned k, double p[3]) {
  for (int a = 0; a < 3; a++)
    p[a] = (double)s->verts[k][a];
}

/* Newell normal of the stored vertices, unit (0 if degenerate) */
static void polygon_normal(const gt_surface *s, double n[3]) {
  n[0] = n[1] = n[2] = 0;
  for (unsigned k = 0; k < s->nverts; k++) {
    double a[3], b[3];
    vert_of(s, k, a);
    vert_of(s, (k + 1) % s->nverts, b);
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  double l = gt_vec3_len(n);
  for (int a = 0; a < 3; a++)
    n[a] = l > 0 ? n[a] / l : 0;
}

/* Depth range [zn, zf] of the scene seen from the eye (gt_preview.h). */
static void depth_range(const gt_mapped_scene *m, const view *v, double *zn, double *zf) {
  double dmin = HUGE_VAL, zmax = -HUGE_VAL;
  for (unsigned i = 0; i < m->nsurf; i++) {
    const gt_surface *s = &m->surf[i];
    double q[3], u[3];
    if (s->kind == GT_SURF_SPHERE || s->kind == GT_SURF_CONE) {
      double c[3], r;
      if (s->kind == GT_SURF_SPHERE)
        sphere_of(s, c, &r);
      else
        cone_sphere(s, c, &r);
      gt_vec3_sub(c, v->eye, q);
      project(v, q, u);
      double d = gt_vec3_len(q) - r;
      dmin = fmin(dmin, d > 0 ? d : 0);
      zmax = fmax(zmax, u[2] + r * v->depth_norm);
    } else {
      double n[3];
      polygon_normal(s, n);
      for (unsigned k = 0; k < s->nverts; k++) {
        vert_of(s, k, q);
        for (int a = 0; a < 3; a++)
          q[a] -= v->eye[a];
        project(v, q, u);
        zmax = fmax(zmax, u[2]);
        if (k == 0)
          dmin = fmin(dmin, fabs(gt_vec3_dot(n, q))); /* distance to the plane */
      }
    }
  }
  if (!(zmax > 0)) { /* everything behind the eye: any valid range */
    *zn = 1;
    *zf = 2;
    return;
  }
  *zf = zmax * 1.001 + 1;
  *zn = 0.5 * dmin * v->depth_norm;
  if (!(*zn >= *zf * NEAR_MIN_RATIO))
    *zn = *zf * NEAR_MIN_RATIO;
}

unsigned gt_preview_segments(double radius_px) {
  /* outline error (pi/N)^2/4 * radius_px <= GT_PREVIEW_OUTLINE_ERR */
  double n = PI * sqrt((radius_px > 0 ? radius_px : 0) / (4.0 * GT_PREVIEW_OUTLINE_ERR));
  if (!(n < GT_PREVIEW_MAX_SEGMENTS))
    return GT_PREVIEW_MAX_SEGMENTS;
  unsigned k = (unsigned)ceil(n);
  k = (k + 3u) & ~3u;
  return k < 12 ? 12 : k;
}

/* ---- drawing ---- */
typedef struct {
  const gt_mapped_scene *m;
  const view *v;
  int mode;
  double ambient;
} painter;

/* Lambert colour of material mat at point p (array space) with unit normal
 * n faced toward the eye: colour * k * (ambient + sum light * max(0, n.L)),
 * k = min(1, kd + ks + t). No shadows, no highlights. */
static void lambert(const painter *pt, unsigned mat, const double p[3], const double n[3]) {
  const gt_mapped_scene *m = pt->m;
  const gt_material *mt = &m->mat[mat < m->nmat ? mat : 0];
  /* mirrors and glass would come out black: draw them as if diffuse */
  double kd = fmin(1.0, coef_d(mt->kd) + coef_d(mt->ks) + coef_d(mt->t));
  double light[3] = {pt->ambient, pt->ambient, pt->ambient};
  for (unsigned l = 0; l < m->nlights; l++) {
    double L[3];
    for (int a = 0; a < 3; a++)
      L[a] = (double)m->light[l].pos[a] - p[a];
    double ll = gt_vec3_len(L);
    if (!(ll > 0))
      continue;
    double nl = gt_vec3_dot(n, L) / ll;
    if (nl <= 0)
      continue;
    for (int c = 0; c < 3; c++)
      light[c] += coef_d(m->light[l].color[c]) * nl;
  }
  double rgb[3];
  for (int c = 0; c < 3; c++) {
    double x = coef_d(mt->color[c]) * kd * light[c];
    rgb[c] = x < 0 ? 0 : (x > 1 ? 1 : x);
  }
  glColor3d(rgb[0], rgb[1], rgb[2]);
}

static void id_colour(uint32_t id) {
  uint32_t k = id + 1u;
  glColor3ub((GLubyte)(k & 0xFF), (GLubyte)((k >> 8) & 0xFF), (GLubyte)((k >> 16) & 0xFF));
}

/* Emit the vertex at array-space point p (normal n for shading). */
static void vertex(const painter *pt, unsigned mat, const double p[3], const double n[3]) {
  if (pt->mode == GT_PREVIEW_SHADED)
    lambert(pt, mat, p, n);
  glVertex3d(p[0] - pt->v->eye[0], p[1] - pt->v->eye[1], p[2] - pt->v->eye[2]);
}

/* point c + r (cos t w + sin t * widen (cos f u + sin f v)) and its unit
 * normal, outward (side 1) or inward (side -1) */
static void sphere_point(const double c[3], double r, const double w[3], const double u[3],
                         const double v[3], double t, double f, double widen, double side,
                         double p[3], double n[3]) {
  double ct = cos(t), st = sin(t) * widen, cf = cos(f), sf = sin(f);
  for (int a = 0; a < 3; a++) {
    double d = ct * w[a] + st * (cf * u[a] + sf * v[a]);
    p[a] = c[a] + r * d;
    n[a] = d * side;
  }
  double l = gt_vec3_len(n);
  for (int a = 0; a < 3; a++)
    n[a] /= l;
}

/* The latitude/longitude grid t in [0, tmax] (pole at t = 0), nseg around,
 * nring rings. Every vertex but the last ring's lies at radius r * grow
 * (grow > 1 puts the facets' chords across the sphere rather than inside
 * it); the last ring keeps its plane and has its radius widened by widen.
 * side = 1: normals outward, -1: inward (the eye is inside). */
static void sphere_grid(const painter *pt, unsigned mat, const double c[3], double r,
                        const double w[3], const double u[3], const double v[3], double tmax,
                        unsigned nseg, unsigned nring, double grow, double widen, double side) {
  double p[3], n[3];
  for (unsigned k = 0; k < nring; k++) {
    double t0 = tmax * k / nring, t1 = tmax * (k + 1) / nring;
    glBegin(GL_TRIANGLE_STRIP);
    for (unsigned j = 0; j <= nseg; j++) {
      double f = 2 * PI * (j % nseg) / nseg;
      sphere_point(c, r * grow, w, u, v, t0, f, 1.0, side, p, n);
      vertex(pt, mat, p, n);
      if (k + 1 == nring) /* keep the plane of the last ring, widen it */
        sphere_point(c, r, w, u, v, t1, f, widen, side, p, n);
      else
        sphere_point(c, r * grow, w, u, v, t1, f, 1.0, side, p, n);
      vertex(pt, mat, p, n);
    }
    glEnd();
  }
}

static void draw_sphere(const painter *pt, const gt_surface *s) {
  const view *vw = pt->v;
  double c[3], r, q[3], w[3], u[3], v[3], uq[3];
  sphere_of(s, c, &r);
  gt_vec3_sub(c, vw->eye, q);
  double d = gt_vec3_len(q);
  if (pt->mode == GT_PREVIEW_IDS)
    id_colour(s->id);
  if (!(d > r * (1 + 1e-9))) { /* the eye is inside: the whole sphere */
    double z[3] = {0, 0, 1}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0};
    unsigned nseg = INSIDE_SEGMENTS;
    double g = 2.0 / (1.0 + cos(PI / nseg) * cos(PI / nseg));
    sphere_grid(pt, s->material, c, r, z, x, y, PI, nseg, nseg / 2, g, 1.0, -1.0);
    return;
  }
  /* pole toward the eye; the visible cap ends at the silhouette */
  for (int a = 0; a < 3; a++)
    w[a] = -q[a] / d;
  double t[3] = {1, 0, 0};
  if (fabs(w[0]) > 0.6) {
    t[0] = 0;
    t[1] = 1;
  }
  gt_vec3_cross(w, t, u);
  double ul = gt_vec3_len(u);
  for (int a = 0; a < 3; a++)
    u[a] /= ul;
  gt_vec3_cross(w, u, v);
  double tmax = acos(r / d);
  /* projected radius: tan of the silhouette's half angle, stretched by up
   * to 1/cos^2 of the angle between the sphere and the view axis */
  project(vw, q, uq);
  double cb = uq[2] / (vw->depth_norm * d);
  if (!(cb > 0.25))
    cb = 0.25;
  double rpx = r / sqrt(d * d - r * r) * vw->px_per_tan / (cb * cb);
  unsigned nseg = gt_preview_segments(rpx);
  unsigned nring = (unsigned)ceil(tmax / (2 * PI / nseg));
  if (nring < 2)
    nring = 2;
  double widen = 2.0 / (1.0 + cos(PI / nseg));
  double dt = tmax / nring, df = 2 * PI / nseg;
  double grow = 2.0 / (1.0 + cos(dt / 2) * cos(df / 2));
  sphere_grid(pt, s->material, c, r, w, u, v, tmax, nseg, nring, grow, widen, 1.0);
}

/* The lateral surface of an open cone: n planar trapezoids between
 * generatrices (two generatrices of a cone meet at its apex, of a cylinder
 * are parallel: either way the strip is exact along each of them, and its
 * depth is exact across each flat trapezoid). Both rims are widened by
 * 2 / (1 + cos(pi/n)) so the n-gons cut the true circles, and n comes from
 * the larger projected radius, as for spheres (gt_preview_segments).
 * Normals (shaded mode) are the cone's, faced toward the eye. */
static void draw_cone(const painter *pt, const gt_surface *s) {
  const view *vw = pt->v;
  double e[2][3], r[2], w[3], u[3], v[3], t[3] = {1, 0, 0}, rpx = 0;
  for (int k = 0; k < 2; k++) {
    cone_end(s, k, e[k], &r[k]);
    double q[3];
    gt_vec3_sub(e[k], vw->eye, q);
    /* the rim's largest projected radius: seen from its nearest point */
    double d = gt_vec3_len(q) - r[k];
    rpx = fmax(rpx, r[k] / fmax(d, 1.0) * vw->px_per_tan);
  }
  gt_vec3_sub(e[1], e[0], w);
  double h = gt_vec3_len(w), l = hypot(h, r[1] - r[0]);
  for (int a = 0; a < 3; a++)
    w[a] /= h;
  if (fabs(w[0]) > 0.6) {
    t[0] = 0;
    t[1] = 1;
  }
  gt_vec3_cross(w, t, u);
  double ul = gt_vec3_len(u);
  for (int a = 0; a < 3; a++)
    u[a] /= ul;
  gt_vec3_cross(w, u, v);
  unsigned nseg = gt_preview_segments(rpx);
  double widen = 2.0 / (1.0 + cos(PI / nseg)), c = h / l, sn = (r[1] - r[0]) / l;
  if (pt->mode == GT_PREVIEW_IDS)
    id_colour(s->id);
  glBegin(GL_TRIANGLE_STRIP);
  for (unsigned j = 0; j <= nseg; j++) {
    double f = 2 * PI * (j % nseg) / nseg, cf = cos(f), sf = sin(f);
    for (int k = 0; k < 2; k++) {
      double p[3], n[3], toward = 0;
      for (int a = 0; a < 3; a++) {
        double rad = cf * u[a] + sf * v[a];
        p[a] = e[k][a] + r[k] * widen * rad;
        n[a] = c * rad - sn * w[a];
        toward += n[a] * (vw->eye[a] - p[a]);
      }
      if (toward < 0)
        for (int a = 0; a < 3; a++)
          n[a] = -n[a];
      vertex(pt, s->material, p, n);
    }
  }
  glEnd();
}

/* Convex (and simple) in the dominant plane: every turn the same way and
 * one full turn in all. */
static int polygon_convex(const gt_surface *s) {
  int iu = s->axis_u, iv = s->axis_v, sign = 0;
  double turn = 0;
  unsigned n = s->nverts;
  for (unsigned k = 0; k < n; k++) {
    const gt_coord *a = s->verts[k], *b = s->verts[(k + 1) % n], *c = s->verts[(k + 2) % n];
    double e0u = (double)b[iu] - (double)a[iu], e0v = (double)b[iv] - (double)a[iv];
    double e1u = (double)c[iu] - (double)b[iu], e1v = (double)c[iv] - (double)b[iv];
    double cr = e0u * e1v - e0v * e1u, dt = e0u * e1u + e0v * e1v;
    if (cr > 0) {
      if (sign < 0)
        return 0;
      sign = 1;
    } else if (cr < 0) {
      if (sign > 0)
        return 0;
      sign = -1;
    }
    if (cr != 0 || dt != 0)
      turn += atan2(cr, dt);
  }
  return sign != 0 && fabs(fabs(turn) - 2 * PI) < 1e-6;
}

static void polygon_fan(const painter *pt, const gt_surface *s, const double n[3]) {
  glBegin(GL_TRIANGLE_FAN);
  for (unsigned k = 0; k < s->nverts; k++) {
    double p[3];
    vert_of(s, k, p);
    vertex(pt, s->material, p, n);
  }
  glEnd();
}

static void draw_polygon(const painter *pt, const gt_surface *s) {
  double n[3], p0[3];
  polygon_normal(s, n);
  vert_of(s, 0, p0);
  double toward = 0;
  for (int a = 0; a < 3; a++)
    toward += n[a] * (pt->v->eye[a] - p0[a]);
  if (toward < 0) /* face the normal toward the eye, as gt_shade_hit does */
    for (int a = 0; a < 3; a++)
      n[a] = -n[a];
  if (pt->mode == GT_PREVIEW_IDS)
    id_colour(s->id);
  if (s->nverts == 3 || polygon_convex(s)) {
    polygon_fan(pt, s, n);
    return;
  }
  /* even-odd fill with the stencil: toggle where the fan passes the depth
   * test, then draw where the count is odd, clearing the stencil as it goes */
  glEnable(GL_STENCIL_TEST);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glDepthMask(GL_FALSE);
  glStencilFunc(GL_ALWAYS, 0, 1);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INVERT);
  polygon_fan(pt, s, n);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glStencilFunc(GL_EQUAL, 1, 1);
  glStencilOp(GL_ZERO, GL_ZERO, GL_ZERO);
  polygon_fan(pt, s, n);
  glDisable(GL_STENCIL_TEST);
}

/* An OSMesa context drawing into buf (W x H, RGBA), current, with the
 * 24-bit depth and the stencil bit the fills need. GT_EFAIL (with the
 * context gone again) when OSMesa cannot give it. */
static int gl_open(uint8_t *buf, unsigned W, unsigned H, OSMesaContext *out, char *err,
                   size_t errcap) {
  if (gl_load(err, errcap) != GT_OK)
    return GT_EFAIL;
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL);
  if (!ctx) {
    snprintf(err, errcap,
             "OSMesa: cannot create an RGBA context with 24-bit depth and 8-bit "
             "stencil");
    return GT_EFAIL;
  }
  if (!OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, (GLsizei)W, (GLsizei)H)) {
    snprintf(err, errcap, "OSMesa: cannot bind a %ux%u buffer", W, H);
    OSMesaDestroyContext(ctx);
    return GT_EFAIL;
  }
  OSMesaPixelStore(OSMESA_Y_UP, 1); /* buffer row 0 = window row 0 = pixel row 0 */
  GLint dbits = 0, sbits = 0;
  glGetIntegerv(GL_DEPTH_BITS, &dbits);
  glGetIntegerv(GL_STENCIL_BITS, &sbits);
  if (dbits < 24 || sbits < 1) {
    snprintf(err, errcap, "OSMesa: got %d depth and %d stencil bits, need 24 and 1", (int)dbits,
             (int)sbits);
    OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
    OSMesaDestroyContext(ctx);
    return GT_EFAIL;
  }
  *out = ctx;
  return GT_OK;
}

/* The ray tracer's camera as OpenGL's projection: pixel (i, j) of the
 * W x H image is the ray through it, depth runs over the scene's range. */
static void gl_camera(const gt_mapped_scene *m, const view *v, unsigned W, unsigned H) {
  double zn, zf;
  depth_range(m, v, &zn, &zf);
  double A = (zf + zn) / (zf - zn), B = -2 * zf * zn / (zf - zn);
  GLdouble P[16]; /* column-major */
  for (int col = 0; col < 3; col++) {
    P[col * 4 + 0] = v->rows[0][col] / v->w;
    P[col * 4 + 1] = v->rows[1][col] / v->h;
    P[col * 4 + 2] = A * v->rows[2][col];
    P[col * 4 + 3] = v->rows[2][col];
  }
  P[12] = 0;
  P[13] = 0;
  P[14] = B;
  P[15] = 0;
  glViewport(0, 0, (GLsizei)W, (GLsizei)H);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(P);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
}

/* Exact, repeatable rasterisation (no lighting, blending, dithering or
 * smoothing; the nearer wins, the first drawn on a tie), and the buffers
 * cleared to the background (black: id 0 in GT_PREVIEW_IDS). */
static void gl_state(const gt_mapped_scene *m, int mode) {
  glDisable(GL_LIGHTING);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DITHER);
  glDisable(GL_MULTISAMPLE);
  glDisable(GL_POLYGON_SMOOTH);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS); /* equal depth: the first drawn, the lower id */
  glShadeModel(mode == GT_PREVIEW_IDS ? GL_FLAT : GL_SMOOTH);
  if (mode == GT_PREVIEW_IDS)
    glClearColor(0, 0, 0, 0);
  else
    glClearColor((GLclampf)coef_d(m->background[0]), (GLclampf)coef_d(m->background[1]),
                 (GLclampf)coef_d(m->background[2]), 1);
  glClearDepth(1.0);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
}

/* Every surface, in id order. */
static void gl_draw_scene(const painter *pt) {
  const gt_mapped_scene *m = pt->m;
  for (unsigned i = 0; i < m->nsurf; i++) {
    const gt_surface *s = &m->surf[i];
    if (s->kind == GT_SURF_SPHERE)
      draw_sphere(pt, s);
    else if (s->kind == GT_SURF_CONE)
      draw_cone(pt, s);
    else
      draw_polygon(pt, s);
  }
}

/* The RGBA buffer as the caller's RGB picture, or as ids (GT_PREVIEW_IDS). */
static void read_pixels(const uint8_t *buf, size_t npixels, int mode, uint8_t *rgb, uint32_t *ids) {
  for (size_t k = 0; k < npixels; k++) {
    const uint8_t *px = &buf[k * 4];
    if (mode == GT_PREVIEW_IDS) {
      ids[k] = (uint32_t)px[0] | (uint32_t)px[1] << 8 | (uint32_t)px[2] << 16;
    } else {
      rgb[k * 3 + 0] = px[0];
      rgb[k * 3 + 1] = px[1];
      rgb[k * 3 + 2] = px[2];
    }
  }
}

int gt_preview_render(const gt_mapped_scene *m, int mode, uint8_t *rgb, uint32_t *ids, char *err,
                      size_t errcap) {
  unsigned W = m->cam.width, H = m->cam.height;
  view v;
  if (setup_view(&m->cam, &v) != 0) {
    snprintf(err, errcap, "preview: degenerate camera");
    return GT_EFAIL;
  }
  uint8_t *buf = malloc((size_t)W * H * 4);
  if (!buf) {
    snprintf(err, errcap, "preview: out of memory for a %ux%u image", W, H);
    return GT_ENOMEM;
  }
  OSMesaContext ctx;
  int rc = gl_open(buf, W, H, &ctx, err, errcap);
  if (rc != GT_OK) {
    free(buf);
    return rc;
  }
  gl_camera(m, &v, W, H);
  gl_state(m, mode);
  painter pt = {m, &v, mode, coef_d(m->ambient)};
  gl_draw_scene(&pt);
  glFinish();
  GLenum e = glGetError();
  OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
  OSMesaDestroyContext(ctx);
  if (e != GL_NO_ERROR) {
    snprintf(err, errcap, "OpenGL error 0x%04x while rasterising", (unsigned)e);
    free(buf);
    return GT_EFAIL;
  }
  read_pixels(buf, (size_t)W * H, mode, rgb, ids);
  free(buf);
  return GT_OK;
}

/* ---- the ray tracer's primary visibility ---- */

/* Pixel box [x0, x1] x [y0, y1] that surely holds the surface's image (its
 * 3-D bounding box projected, grown by 2 pixels); the whole image if the
 * box reaches behind the eye. Returns 0 if the surface is out of view. */
static int pixel_box(const gt_surface *s, const view *v, int box[4]) {
  double lo[3], hi[3];
  gt_pos mn[3], mx[3];
  gt_surface_bounds(s, mn, mx); /* for a cone, its end discs' box */
  for (int a = 0; a < 3; a++) {
    lo[a] = (double)mn[a];
    hi[a] = (double)mx[a];
  }
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  int whole = 0;
  for (int k = 0; k < 8 && !whole; k++) {
    double q[3], u[3];
    for (int a = 0; a < 3; a++)
      q[a] = ((k >> a) & 1 ? hi[a] : lo[a]) - v->eye[a];
    project(v, q, u);
    if (!(u[2] > 1e-6 * gt_vec3_len(q))) {
      whole = 1;
      break;
    }
    /* ki = u0/u2 = 2i + 1 - W */
    double i = (u[0] / u[2] + v->w - 1) * 0.5, j = (u[1] / u[2] + v->h - 1) * 0.5;
    x0 = fmin(x0, i);
    x1 = fmax(x1, i);
    y0 = fmin(y0, j);
    y1 = fmax(y1, j);
  }
  if (whole) {
    box[0] = 0;
    box[1] = (int)v->w - 1;
    box[2] = 0;
    box[3] = (int)v->h - 1;
    return 1;
  }
  x0 = floor(x0) - 2;
  x1 = ceil(x1) + 2;
  y0 = floor(y0) - 2;
  y1 = ceil(y1) + 2;
  if (x1 < 0 || y1 < 0 || x0 > v->w - 1 || y0 > v->h - 1)
    return 0;
  box[0] = x0 < 0 ? 0 : (int)x0;
  box[1] = x1 > v->w - 1 ? (int)v->w - 1 : (int)x1;
  box[2] = y0 < 0 ? 0 : (int)y0;
  box[3] = y1 > v->h - 1 ? (int)v->h - 1 : (int)y1;
  return 1;
}

/* The surfaces binned by screen tile (ts x ts pixels, tw x th of them):
 * tile t's surfaces, ascending, are list[start[t] .. start[t + 1]); box[s]
 * is surface s's pixel box, vis[s] 0 if it is out of view. */
typedef struct {
  unsigned ts, tw, th;
  int (*box)[4];
  char *vis;
  size_t *start;
  uint32_t *list;
} tile_bins;

static void bins_free(tile_bins *b) {
  free(b->box);
  free(b->vis);
  free(b->start);
  free(b->list);
}

/* Each visible surface into every tile its pixel box meets: counted, the
 * counts summed into starts, then filled in id order. GT_ENOMEM (b freed). */
static int bins_build(const gt_mapped_scene *m, const view *v, tile_bins *b) {
  unsigned W = m->cam.width, H = m->cam.height;
  memset(b, 0, sizeof *b);
  b->ts = (size_t)W * H > 65536 ? 16 : 8;
  unsigned ts = b->ts, tw = b->tw = (W + ts - 1) / ts, th = b->th = (H + ts - 1) / ts;
  b->box = malloc((m->nsurf ? m->nsurf : 1) * sizeof *b->box);
  b->vis = malloc(m->nsurf ? m->nsurf : 1);
  b->start = calloc((size_t)tw * th + 1, sizeof *b->start);
  if (!b->box || !b->vis || !b->start)
    goto oom;
  for (unsigned s = 0; s < m->nsurf; s++) {
    b->vis[s] = (char)pixel_box(&m->surf[s], v, b->box[s]);
    if (!b->vis[s])
      continue;
    for (unsigned ty = (unsigned)b->box[s][2] / ts; ty <= (unsigned)b->box[s][3] / ts; ty++)
      for (unsigned tx = (unsigned)b->box[s][0] / ts; tx <= (unsigned)b->box[s][1] / ts; tx++)
        b->start[ty * tw + tx + 1]++;
  }
  for (size_t t = 0; t < (size_t)tw * th; t++)
    b->start[t + 1] += b->start[t];
  size_t total = b->start[(size_t)tw * th];
  b->list = malloc((total ? total : 1) * sizeof *b->list);
  size_t *fill = calloc((size_t)tw * th, sizeof *fill);
  if (!b->list || !fill) {
    free(fill);
    goto oom;
  }
  for (unsigned s = 0; s < m->nsurf; s++) {
    if (!b->vis[s])
      continue;
    for (unsigned ty = (unsigned)b->box[s][2] / ts; ty <= (unsigned)b->box[s][3] / ts; ty++)
      for (unsigned tx = (unsigned)b->box[s][0] / ts; tx <= (unsigned)b->box[s][1] / ts; tx++) {
        size_t t = (size_t)ty * tw + tx;
        b->list[b->start[t] + fill[t]++] = s;
      }
  }
  free(fill);
  return GT_OK;
oom:
  bins_free(b);
  return GT_ENOMEM;
}

/* The id + 1 of the surface the eye ray of pixel (i, j) meets first among
 * its tile's, or 0 (background). */
static uint32_t trace_pixel(const gt_mapped_scene *m, const tile_bins *b, unsigned i, unsigned j) {
  gt_ray r;
  memset(&r, 0, sizeof r);
  if (!gt_eye_ray(&m->cam, i, j, &r))
    return 0; /* misses the cube: background */
  size_t t = (size_t)(j / b->ts) * b->tw + i / b->ts;
  const gt_surface *best = NULL;
  gt_tval best_t = 0;
  for (size_t k = b->start[t]; k < b->start[t + 1]; k++) {
    const gt_surface *s = &m->surf[b->list[k]];
    const int *bx = b->box[b->list[k]];
    if ((int)i < bx[0] || (int)i > bx[1] || (int)j < bx[2] || (int)j > bx[3])
      continue;
    gt_tval th_;
    int hit = gt_hit_surface(&r, s, GT_T_EPS, &th_);
    /* ascending ids: a later surface wins only when strictly nearer */
    if (hit && (!best || th_ < best_t)) {
      best = s;
      best_t = th_;
    }
  }
  return best ? best->id + 1u : 0;
}

int gt_trace_ids(const gt_mapped_scene *m, uint32_t *ids, char *err, size_t errcap) {
  unsigned W = m->cam.width, H = m->cam.height;
  view v;
  if (setup_view(&m->cam, &v) != 0) {
    snprintf(err, errcap, "crosscheck: degenerate camera");
    return GT_EFAIL;
  }
  /* screen tiles, each with the ascending list of surfaces whose pixel box
   * meets it */
  tile_bins b;
  if (bins_build(m, &v, &b) != GT_OK) {
    snprintf(err, errcap, "crosscheck: out of memory binning %u surfaces", m->nsurf);
    return GT_ENOMEM;
  }
  for (unsigned j = 0; j < H; j++)
    for (unsigned i = 0; i < W; i++)
      ids[(size_t)j * W + i] = trace_pixel(m, &b, i, j);
  bins_free(&b);
  return GT_OK;
}

/* ---- comparison ---- */
static int on_edge(const uint32_t *a, unsigned w, unsigned h, unsigned i, unsigned j) {
  uint32_t c = a[(size_t)j * w + i];
  return (i > 0 && a[(size_t)j * w + i - 1] != c) || (i + 1 < w && a[(size_t)j * w + i + 1] != c) ||
         (j > 0 && a[(size_t)(j - 1) * w + i] != c) ||
         (j + 1 < h && a[(size_t)(j + 1) * w + i] != c);
}

static double fraction(unsigned long k, unsigned long n) {
  return n ? (double)k / (double)n : 1.0;
}

void gt_compare_ids(const uint32_t *a, const uint32_t *b, unsigned w, unsigned h,
                    gt_crosscheck_stats *st) {
  memset(st, 0, sizeof *st);
  for (unsigned j = 0; j < h; j++)
    for (unsigned i = 0; i < w; i++) {
      size_t k = (size_t)j * w + i;
      int same = a[k] == b[k];
      st->pixels++;
      st->agree += (unsigned long)same;
      if (on_edge(a, w, h, i, j) || on_edge(b, w, h, i, j)) {
        st->silhouette++;
        st->silhouette_agree += (unsigned long)same;
      } else {
        st->interior++;
        st->interior_agree += (unsigned long)same;
      }
    }
  st->agree_fraction = fraction(st->agree, st->pixels);
  st->interior_agree_fraction = fraction(st->interior_agree, st->interior);
  st->silhouette_agree_fraction = fraction(st->silhouette_agree, st->silhouette);
}
