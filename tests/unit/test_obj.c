/*
 * test_obj.c - tests for the Wavefront OBJ/MTL loader (host/obj.c).
 *
 * Run from the repository root (tests/run.sh does): fixtures are found as
 * tests/obj_good/ and tests/obj_bad/. Each .obj file in tests/obj_bad/
 * starts with three comment lines
 *   # expect-file: NAME      (the .obj itself, or a .mtl it references)
 *   # expect-line: N
 *   # expect: some text
 * and must fail to load with a message that starts "tests/obj_bad/NAME:N: "
 * and contains "some text". The .mtl files there are helpers, not cases.
 * Other inputs (CRLF, long lines, generated meshes, many materials) are
 * written to a temporary directory. Set GT_TEST_NO_TIMING=1 to skip the
 * load-time bound (e.g. under valgrind).
 */
/* mkdtemp, dirent, clock_gettime: POSIX; the Makefile defines this too. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include "gt_test.h"
#include "nff.h"
#include "obj.h"

#include <dirent.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define BAD_DIR "tests/obj_bad"
#define GOOD_DIR "tests/obj_good"
#define TEST_PI 3.14159265358979323846

#if defined(__GNUC__)
#define TEST_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define TEST_PRINTF(a, b)
#endif

/* ---- helpers ---- */

static char gt_obj_test_dir[256];

/* A temporary directory for the whole run, removed at the end. */
static const char *gt_obj_test_tmpdir(void) {
  if (!gt_obj_test_dir[0]) {
    const char *base = getenv("TMPDIR");
    snprintf(gt_obj_test_dir, sizeof gt_obj_test_dir, "%s/gt_obj_XXXXXX",
             base && *base ? base : "/tmp");
    if (!mkdtemp(gt_obj_test_dir)) {
      perror("mkdtemp");
      abort();
    }
  }
  return gt_obj_test_dir;
}

static void gt_obj_test_cleanup(void) {
  DIR *d;
  struct dirent *e;
  char p[512];
  if (!gt_obj_test_dir[0] || !(d = opendir(gt_obj_test_dir)))
    return;
  while ((e = readdir(d)) != NULL) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
      continue;
    snprintf(p, sizeof p, "%s/%s", gt_obj_test_dir, e->d_name);
    remove(p);
  }
  closedir(d);
  rmdir(gt_obj_test_dir);
}

/* Writes n bytes to TMP/name; returns the path in a static buffer (one of
   four, so a few can be live at once). */
static const char *gt_obj_test_write(const char *name, const char *data, size_t n) {
  static char paths[4][512];
  static int next;
  char *p = paths[next++ & 3];
  FILE *f;
  snprintf(p, 512, "%s/%s", gt_obj_test_tmpdir(), name);
  f = fopen(p, "wb");
  if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
    perror(p);
    abort();
  }
  return p;
}

static const char *gt_obj_test_write_str(const char *name, const char *text) {
  return gt_obj_test_write(name, text, strlen(text));
}

/* A growing string for generated files. */
typedef struct {
  char *s;
  size_t n, cap;
} gt_obj_test_buf;

static void gt_obj_test_printf(gt_obj_test_buf *b, const char *fmt, ...) TEST_PRINTF(2, 3);
static void gt_obj_test_printf(gt_obj_test_buf *b, const char *fmt, ...) {
  va_list ap;
  int n;
  for (;;) {
    size_t room = b->cap - b->n;
    va_start(ap, fmt);
    n = vsnprintf(b->s ? b->s + b->n : NULL, room, fmt, ap);
    va_end(ap);
    if (n < 0)
      abort();
    if ((size_t)n < room) {
      b->n += (size_t)n;
      return;
    }
    b->cap = b->cap ? b->cap * 2 : 4096;
    while (b->cap - b->n <= (size_t)n)
      b->cap *= 2;
    b->s = realloc(b->s, b->cap);
    if (!b->s)
      abort();
  }
}

static int gt_obj_test_near(double a, double b) {
  return fabs(a - b) <= 1e-12 * (1 + fabs(b));
}

static int gt_obj_test_vec(const double *v, double x, double y, double z) {
  return v[0] == x && v[1] == y && v[2] == z;
}

static int gt_obj_test_mat(const gt_nff_material *m, double r, double g, double b, double kd,
                           double ks, double shine, double t, double ior) {
  return m->color[0] == r && m->color[1] == g && m->color[2] == b && m->kd == kd && m->ks == ks &&
         m->shine == shine && m->t == t && m->ior == ior;
}

static int gt_obj_test_has_suffix(const char *s, const char *suf) {
  size_t n = strlen(s), m = strlen(suf);
  return n >= m && strcmp(s + n - m, suf) == 0;
}

static int gt_obj_test_cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static int gt_obj_test_zeroed(const gt_nff_scene *s) {
  static const gt_nff_scene zero;
  return memcmp(s, &zero, sizeof zero) == 0;
}

/* ---- good files ---- */

static void test_obj_cube(void) {
  gt_nff_scene s;
  char err[512];
  const double R = sqrt(3.0), dist = R / sin(22.5 * TEST_PI / 180.0);
  int i;
  GT_CHECK(gt_obj_load(GOOD_DIR "/cube.obj", NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 6, "%d surfaces", s.nsurfaces);
  GT_CHECK(s.nmaterials == 3, "%d materials", s.nmaterials);
  for (i = 0; i < 6; i++) {
    GT_CHECK(s.surfaces[i].kind == GT_NFF_POLYGON && s.surfaces[i].nverts == 4 &&
                 s.surfaces[i].normals == NULL,
             "surface %d: kind %d, %d verts", i, s.surfaces[i].kind, s.surfaces[i].nverts);
  }
  /* f 1 4 3 2 at line 15; f 1 5 8 4 at line 24 */
  GT_CHECK(s.surfaces[0].line == 15 && s.surfaces[5].line == 24, "lines %d %d", s.surfaces[0].line,
           s.surfaces[5].line);
  GT_CHECK(gt_obj_test_vec(s.surfaces[0].verts[0], 0, 0, 0) &&
               gt_obj_test_vec(s.surfaces[0].verts[1], 0, 2, 0) &&
               gt_obj_test_vec(s.surfaces[0].verts[2], 2, 2, 0) &&
               gt_obj_test_vec(s.surfaces[0].verts[3], 2, 0, 0),
           "face 1 vertices");
  GT_CHECK(gt_obj_test_vec(s.surfaces[5].verts[2], 0, 2, 2), "face 6 vertex 3");
  /* red and 'red copy' share entry 0; green 1; glass 2 */
  GT_CHECK(s.surfaces[0].material == 0 && s.surfaces[1].material == 0 &&
               s.surfaces[2].material == 0 && s.surfaces[3].material == 0 &&
               s.surfaces[4].material == 1 && s.surfaces[5].material == 2,
           "materials %d %d %d %d %d %d", s.surfaces[0].material, s.surfaces[1].material,
           s.surfaces[2].material, s.surfaces[3].material, s.surfaces[4].material,
           s.surfaces[5].material);
  GT_CHECK(gt_obj_test_mat(&s.materials[0], 0.8, 0.2, 0.2, 1, 0.5, 30, 0, 1.5), "red");
  GT_CHECK(gt_obj_test_mat(&s.materials[1], 0.1, 0.7, 0.2, 1, 0.4, 10, 0.75, 1.33),
           "green: ks %g t %g", s.materials[1].ks, s.materials[1].t);
  GT_CHECK(gt_obj_test_mat(&s.materials[2], 0.1, 0.1, 0.1, 1, 0, 0, 0.9, 1.5), "glass");
  /* framing: centre (1,1,1), radius sqrt(3), 45 degrees, eye on +z */
  GT_CHECK(s.has_view == 1 && s.res[0] == 256 && s.res[1] == 256, "view/res");
  GT_CHECK(gt_obj_test_vec(s.at, 1, 1, 1) && gt_obj_test_vec(s.up, 0, 1, 0), "at/up");
  GT_CHECK(s.from[0] == 1 && s.from[1] == 1 && gt_obj_test_near(s.from[2], 1 + dist),
           "from %g %g %g", s.from[0], s.from[1], s.from[2]);
  GT_CHECK(gt_obj_test_near(s.angle, 45), "angle %.17g", s.angle);
  GT_CHECK(s.hither == 0, "hither");
  GT_CHECK(gt_obj_test_vec(s.background, 0, 0, 0), "background");
  GT_CHECK(s.nlights == 1, "%d lights", s.nlights);
  GT_CHECK(gt_obj_test_near(s.lights[0].pos[0], 1 + 0.5 * dist) &&
               gt_obj_test_near(s.lights[0].pos[1], 1 + 0.5 * dist) &&
               gt_obj_test_near(s.lights[0].pos[2], 1 + dist) &&
               gt_obj_test_vec(s.lights[0].color, 1, 1, 1),
           "light %g %g %g", s.lights[0].pos[0], s.lights[0].pos[1], s.lights[0].pos[2]);
  gt_nff_free(&s);
  GT_CHECK(gt_obj_test_zeroed(&s), "not zeroed after free");
  gt_nff_free(&s); /* twice is safe */
}

static void test_obj_concave_default_material(void) {
  gt_nff_scene s;
  char err[512];
  GT_CHECK(gt_obj_load(GOOD_DIR "/concave.obj", NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 1 && s.surfaces[0].nverts == 6 && s.surfaces[0].normals == NULL,
           "%d surfaces", s.nsurfaces);
  GT_CHECK(gt_obj_test_vec(s.surfaces[0].verts[3], 1, 1, 0), "reflex vertex");
  GT_CHECK(s.nmaterials == 1 && s.surfaces[0].material == 0, "%d materials", s.nmaterials);
  GT_CHECK(gt_obj_test_mat(&s.materials[0], 0.8, 0.8, 0.8, 1, 0, 0, 0, 1), "default grey");
  GT_CHECK(gt_obj_test_vec(s.at, 1.5, 1.5, 0), "at %g %g %g", s.at[0], s.at[1], s.at[2]);
  GT_CHECK(s.surfaces[0].line == 8, "line %d", s.surfaces[0].line);
  gt_nff_free(&s);
}

static void test_obj_negative_indices(void) {
  gt_nff_scene s;
  char err[512];
  GT_CHECK(gt_obj_load(GOOD_DIR "/negative.obj", NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 3, "%d surfaces", s.nsurfaces);
  GT_CHECK(s.surfaces[0].nverts == 4 && gt_obj_test_vec(s.surfaces[0].verts[0], 0, 0, 0) &&
               gt_obj_test_vec(s.surfaces[0].verts[3], 0, 1, 0),
           "quad");
  GT_CHECK(s.surfaces[1].nverts == 3 && gt_obj_test_vec(s.surfaces[1].verts[0], 0, 0, 5) &&
               gt_obj_test_vec(s.surfaces[1].verts[1], 1, 0, 5) &&
               gt_obj_test_vec(s.surfaces[1].verts[2], 0, 1, 5),
           "second triangle");
  /* f 1 -2 -1 after 7 vertices: v1, v6, v7 */
  GT_CHECK(gt_obj_test_vec(s.surfaces[2].verts[0], 0, 0, 0) &&
               gt_obj_test_vec(s.surfaces[2].verts[1], 1, 0, 5) &&
               gt_obj_test_vec(s.surfaces[2].verts[2], 0, 1, 5),
           "mixed absolute/relative");
  gt_nff_free(&s);
}

static void test_obj_vertex_normals(void) {
  gt_nff_scene s;
  char err[512];
  const gt_nff_surface *a, *b;
  GT_CHECK(gt_obj_load(GOOD_DIR "/normals.obj", NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 2, "%d surfaces", s.nsurfaces);
  a = &s.surfaces[0];
  b = &s.surfaces[1];
  GT_CHECK(a->normals && b->normals, "normals missing");
  GT_CHECK(gt_obj_test_vec(a->normals[0], 0, 0, 2) && gt_obj_test_vec(a->normals[1], 0, 0.5, 1) &&
               gt_obj_test_vec(a->normals[2], 1, 0, 1),
           "normals as written");
  GT_CHECK(gt_obj_test_vec(b->verts[1], 1, 1, 0) && gt_obj_test_vec(b->normals[0], 0, 0, 2) &&
               gt_obj_test_vec(b->normals[2], 1, 0, 1),
           "relative normal indices");
  gt_nff_free(&s);
}

static void test_obj_texture_coords(void) {
  gt_nff_scene s;
  char err[512];
  GT_CHECK(gt_obj_load(GOOD_DIR "/quad_vt.obj", NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 2, "%d surfaces", s.nsurfaces);
  GT_CHECK(s.surfaces[0].nverts == 4 && s.surfaces[0].normals == NULL, "quad");
  GT_CHECK(gt_obj_test_vec(s.surfaces[0].verts[3], -1, 1, 0), "w ignored");
  GT_CHECK(s.surfaces[1].nverts == 3 && s.surfaces[1].normals &&
               gt_obj_test_vec(s.surfaces[1].normals[2], 0, 0, 1),
           "v/vt/vn with v//vn");
  gt_nff_free(&s);
}

/* An MTL with Kd 0.8 0.2 0.2 gives exactly what NFF 'f 0.8 0.2 0.2 1 ...'
   gives, and the same triangle the same vertices. */
static void test_obj_matches_nff(void) {
  gt_nff_scene o, n;
  char err[512];
  const char *nff, *obj;
  gt_obj_test_write_str("same.mtl", "newmtl m\nKd 0.8 0.2 0.2\nKs 0.5 0.5 0.5\nNs 30\nd 0.7\n"
                                    "Ni 1.45\n");
  obj = gt_obj_test_write_str("same.obj", "mtllib same.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                          "usemtl m\nf 1 2 3\n");
  nff = gt_obj_test_write_str("same.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\n"
                                          "resolution 256 256\nl 1 1 5\n"
                                          "f 0.8 0.2 0.2 1 0.5 30 0.30000000000000004 1.45\n"
                                          "p 3\n0 0 0\n1 0 0\n0 1 0\n");
  GT_CHECK(gt_obj_load(obj, NULL, &o, err, sizeof err) == 0, "%s", err);
  GT_CHECK(gt_nff_load(nff, &n, err, sizeof err) == 0, "%s", err);
  GT_CHECK(o.nmaterials == 1 && n.nmaterials == 1, "materials");
  GT_CHECK(memcmp(&o.materials[0], &n.materials[0], sizeof o.materials[0]) == 0,
           "material differs: obj t %.17g nff t %.17g", o.materials[0].t, n.materials[0].t);
  GT_CHECK(o.nsurfaces == 1 && n.nsurfaces == 1 && o.surfaces[0].nverts == 3 &&
               memcmp(o.surfaces[0].verts, n.surfaces[0].verts, 3 * sizeof(double[3])) == 0,
           "vertices differ");
  GT_CHECK(o.surfaces[0].kind == n.surfaces[0].kind && o.surfaces[0].material == 0, "kind");
  gt_nff_free(&o);
  gt_nff_free(&n);
}

/* CRLF, tabs, trailing comments, backslash continuation, names with
   spaces, several mtllib files, one read twice, UTF-8 names. */
static void test_obj_syntax(void) {
  gt_nff_scene s;
  char err[512];
  const char *p;
  gt_obj_test_write_str("a.mtl", "newmtl r\r\nKd 1 0 0\r\n");
  gt_obj_test_write_str("b.mtl", "# b\nnewmtl gr\xC3\xBCn \\\n  (copy)\nKd 0 1 0\n");
  p = gt_obj_test_write_str("syntax.obj", "# a comment\r\n"
                                          "mtllib a.mtl\tb.mtl\r\n"
                                          "mtllib a.mtl\r\n"
                                          "o \xC3\xA9l\xC3\xA9ment\r\n"
                                          "v 0 0 0 # origin\r\n"
                                          "v\t1 0 0\r\n"
                                          "v 0 1 0 1\r\n"
                                          "v 1 1 \\\r\n"
                                          "  0\r\n"
                                          "\r\n"
                                          "   \t  \r\n"
                                          "g\r\n"
                                          "s 0\r\n"
                                          "usemtl r\r\n"
                                          "f 1 2 \\\r\n"
                                          "3 # end of the face\r\n"
                                          "usemtl gr\xC3\xBCn    (copy)  \r\n"
                                          "f 2 4 3\r\n"
                                          "usemtl r\r\n"
                                          "f 1 2 4 \\");
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 3 && s.nmaterials == 2, "%d surfaces, %d materials", s.nsurfaces,
           s.nmaterials);
  GT_CHECK(s.surfaces[0].line == 15 && s.surfaces[1].line == 18 && s.surfaces[2].line == 20,
           "lines %d %d %d", s.surfaces[0].line, s.surfaces[1].line, s.surfaces[2].line);
  GT_CHECK(gt_obj_test_vec(s.surfaces[1].verts[1], 1, 1, 0), "continued vertex");
  GT_CHECK(s.surfaces[0].material == 0 && s.surfaces[1].material == 1 &&
               s.surfaces[2].material == 0,
           "material indices");
  GT_CHECK(gt_obj_test_mat(&s.materials[1], 0, 1, 0, 1, 0, 0, 0, 1), "green");
  gt_nff_free(&s);
}

/* Faces before a usemtl use the default grey, after it the named one. */
static void test_obj_default_then_named(void) {
  gt_nff_scene s;
  char err[512];
  const char *p;
  gt_obj_test_write_str("dn.mtl", "newmtl mirror\nKd 0 0 0\nKs 1 0.2 0.9\nNs 0\n");
  p = gt_obj_test_write_str("dn.obj", "mtllib dn.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                                      "usemtl mirror\nf 3 2 1\n");
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nmaterials == 2 && s.surfaces[0].material == 0 && s.surfaces[1].material == 1,
           "materials");
  GT_CHECK(gt_obj_test_mat(&s.materials[0], 0.8, 0.8, 0.8, 1, 0, 0, 0, 1), "grey");
  GT_CHECK(gt_obj_test_mat(&s.materials[1], 0, 0, 0, 1, 1, 0, 0, 1), "mirror: ks = max(Ks)");
  gt_nff_free(&s);
}

/* 255 vertices is the largest face; a face of 256 is a bad fixture. */
static void test_obj_255_vertices(void) {
  gt_obj_test_buf b = {NULL, 0, 0};
  gt_nff_scene s;
  char err[512];
  const char *p;
  int i;
  for (i = 0; i < 255; i++)
    gt_obj_test_printf(&b, "v %.17g %.17g 0\n", cos(2 * TEST_PI * i / 255),
                       sin(2 * TEST_PI * i / 255));
  gt_obj_test_printf(&b, "f");
  for (i = 0; i < 255; i++)
    gt_obj_test_printf(&b, " %d", i + 1);
  gt_obj_test_printf(&b, "\n");
  p = gt_obj_test_write("v255.obj", b.s, b.n);
  free(b.s);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 1 && s.surfaces[0].nverts == 255, "nverts");
  gt_nff_free(&s);
}

/* 256 distinct materials used is the limit; the 257th is an error at its
   usemtl; defined-but-unused materials do not count. */
static void test_obj_material_limit(void) {
  gt_obj_test_buf m = {NULL, 0, 0}, o = {NULL, 0, 0};
  gt_nff_scene s;
  char err[512], want[512];
  const char *p;
  int i;
  for (i = 0; i < 400; i++)
    gt_obj_test_printf(&m, "newmtl m%d\nKd %d 0 0\n", i, i);
  gt_obj_test_write("many.mtl", m.s, m.n);
  gt_obj_test_printf(&o, "mtllib many.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  for (i = 0; i < 256; i++)
    gt_obj_test_printf(&o, "usemtl m%d\nf 1 2 3\n", i);
  gt_obj_test_printf(&o, "usemtl m5\nf 1 2 3\n");
  p = gt_obj_test_write("m256.obj", o.s, o.n);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nmaterials == 256 && s.nsurfaces == 257 && s.surfaces[256].material == 5 &&
               s.materials[255].color[0] == 255,
           "%d materials", s.nmaterials);
  gt_nff_free(&s);
  gt_obj_test_printf(&o, "usemtl m399\nf 1 2 3\n"); /* line 4 + 2 * 257 + 1 */
  p = gt_obj_test_write("m257.obj", o.s, o.n);
  free(m.s);
  free(o.s);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) != 0, "257 materials loaded");
  snprintf(want, sizeof want,
           "%s:519: usemtl 'm399': too many materials (more than 256 distinct ones)", p);
  GT_CHECK(strcmp(err, want) == 0, "got \"%s\"", err);
  GT_CHECK(gt_obj_test_zeroed(&s), "scene not zeroed after a failed load");
}

static void test_obj_options(void) {
  gt_nff_scene s;
  char err[512];
  gt_obj_options opt;
  const char *p = GOOD_DIR "/cube.obj";
  memset(&opt, 0, sizeof opt);
  opt.has_view = 1;
  opt.from[0] = 10, opt.from[1] = 0, opt.from[2] = 0;
  opt.at[0] = 0, opt.at[1] = 0, opt.at[2] = 0;
  opt.up[0] = 0, opt.up[1] = 0, opt.up[2] = 3;
  opt.angle = 30;
  opt.width = 64;
  opt.height = 32;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(gt_obj_test_vec(s.from, 10, 0, 0) && gt_obj_test_vec(s.at, 0, 0, 0) &&
               gt_obj_test_vec(s.up, 0, 0, 3) && s.angle == 30 && s.res[0] == 64 && s.res[1] == 32,
           "view not taken from the options");
  /* right = (at - from) x up = (0,1,0), up' = (0,0,1), |at - from| = 10 */
  GT_CHECK(gt_obj_test_near(s.lights[0].pos[0], 10) && gt_obj_test_near(s.lights[0].pos[1], 5) &&
               gt_obj_test_near(s.lights[0].pos[2], 5),
           "light %g %g %g", s.lights[0].pos[0], s.lights[0].pos[1], s.lights[0].pos[2]);
  gt_nff_free(&s);

  /* a wide image widens the angle so 45 degrees stay vertical */
  opt.has_view = 0;
  opt.width = 200;
  opt.height = 100;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(gt_obj_test_near(s.angle, 2 * atan(2 * tan(22.5 * TEST_PI / 180)) * 180 / TEST_PI),
           "wide angle %g", s.angle);
  gt_nff_free(&s);
  opt.width = 100;
  opt.height = 200;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(gt_obj_test_near(s.angle, 45) && s.res[0] == 100 && s.res[1] == 200, "tall angle %g",
           s.angle);
  gt_nff_free(&s);

  opt.width = 5000;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 &&
               strcmp(err, GOOD_DIR "/cube.obj: image size 5000x200: each side must be 1..4096") ==
                   0,
           "got \"%s\"", err);
  opt.width = 64;
  opt.height = 0;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 && strstr(err, "image size 64x0"),
           "got \"%s\"", err);
  opt.height = 64;
  opt.has_view = 1;
  opt.up[0] = 1, opt.up[2] = 0; /* parallel to at - from */
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 &&
               strcmp(err, GOOD_DIR "/cube.obj: view: 'up' is parallel to the view direction "
                                    "(at - from)") == 0,
           "got \"%s\"", err);
  opt.up[0] = 0, opt.up[1] = 1;
  opt.angle = 180;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 && strstr(err, "view: angle must be"),
           "got \"%s\"", err);
  opt.angle = 40;
  memcpy(opt.at, opt.from, sizeof opt.at);
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 && strstr(err, "the same point"),
           "got \"%s\"", err);
  opt.at[0] = NAN;
  GT_CHECK(gt_obj_load(p, &opt, &s, err, sizeof err) != 0 && strstr(err, "finite"), "got \"%s\"",
           err);
  GT_CHECK(gt_obj_test_zeroed(&s), "scene not zeroed");
}

static void test_obj_io_errors(void) {
  gt_nff_scene s;
  char err[512], want[600];
  const char *p;
  GT_CHECK(gt_obj_load("tests/obj_good/nope.obj", NULL, &s, err, sizeof err) != 0 &&
               strcmp(err, "tests/obj_good/nope.obj: cannot open: No such file or directory") == 0,
           "got \"%s\"", err);
  GT_CHECK(gt_obj_load("tests/obj_good", NULL, &s, err, sizeof err) != 0 &&
               strcmp(err, "tests/obj_good: cannot open: Is a directory") == 0,
           "got \"%s\"", err);
  GT_CHECK(gt_obj_load("tests/obj_good/nope.obj", NULL, &s, NULL, 0) != 0, "NULL err");
  GT_CHECK(gt_obj_load(NULL, NULL, &s, err, sizeof err) != 0, "NULL path");
  GT_CHECK(gt_obj_load(GOOD_DIR "/cube.obj", NULL, NULL, err, sizeof err) != 0, "NULL scene");
  p = gt_obj_test_write_str("empty.obj", "");
  snprintf(want, sizeof want, "%s:0: no faces ('f') in the file", p);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) != 0 && strcmp(err, want) == 0, "got \"%s\"",
           err);
  p = gt_obj_test_write_str("nonl.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0");
  snprintf(want, sizeof want, "%s:3: no faces ('f') in the file", p);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) != 0 && strcmp(err, want) == 0, "got \"%s\"",
           err);
  /* a tiny error buffer is NUL-terminated and truncated */
  memset(err, 'x', sizeof err);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, 8) != 0 && strlen(err) == 7, "truncation");
  /* an mtllib that is a directory */
  p = gt_obj_test_write_str("dirlib.obj", "mtllib .\n");
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) != 0 &&
               strstr(err, ":1: mtllib: cannot "
                           "open '") &&
               strstr(err, "Is a directory"),
           "got \"%s\"", err);
}

/* Lines of any length: a 4 MB comment and a vertex padded to 4 MB. */
static void test_obj_long_lines(void) {
  size_t big = 4u << 20, n = 0;
  char *buf = malloc(3 * big), err[512];
  gt_nff_scene s;
  const char *p;
  GT_CHECK(buf != NULL, "malloc");
  buf[n++] = '#';
  memset(buf + n, 'c', big);
  n += big;
  buf[n++] = '\n';
  memcpy(buf + n, "v 0", 3);
  n += 3;
  memset(buf + n, ' ', big);
  n += big;
  memcpy(buf + n, "0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 27);
  n += 27;
  p = gt_obj_test_write("long.obj", buf, n);
  free(buf);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  GT_CHECK(s.nsurfaces == 1 && s.surfaces[0].line == 5, "line %d", s.surfaces[0].line);
  gt_nff_free(&s);
}

/* Random bytes, random text-like junk and truncated copies of a good file
   never crash; each either loads or fails with "PATH:" first. */
static void test_obj_junk(void) {
  static const char alphabet[] = "vftnsgo0123456789 ./-\\#\n\r\tel+eE";
  char good[4096], buf[4096], err[512];
  FILE *f = fopen(GOOD_DIR "/normals.obj", "rb");
  size_t glen, i, k;
  int trial;
  GT_CHECK(f != NULL, "open");
  glen = fread(good, 1, sizeof good, f);
  fclose(f);
  for (trial = 0; trial < 600; trial++) {
    gt_nff_scene s;
    const char *p;
    size_t n = 1 + (size_t)(gt_test_rand64() % 600);
    int rc;
    if (trial < 200) {
      for (i = 0; i < n; i++)
        buf[i] = (char)(gt_test_rand64() & 0xFF);
    } else if (trial < 400) {
      for (i = 0; i < n; i++)
        buf[i] = alphabet[gt_test_rand64() % (sizeof alphabet - 1)];
    } else {
      n = glen;
      memcpy(buf, good, n);
      k = 1 + (size_t)(gt_test_rand64() % 3);
      while (k--)
        buf[gt_test_rand64() % n] = alphabet[gt_test_rand64() % (sizeof alphabet - 1)];
      if (trial % 2)
        n = (size_t)(gt_test_rand64() % n);
    }
    p = gt_obj_test_write("junk.obj", buf, n);
    err[0] = '\0';
    rc = gt_obj_load(p, NULL, &s, err, sizeof err);
    if (rc == 0) {
      GT_CHECK(s.nsurfaces > 0 && s.has_view, "trial %d: loaded an empty scene", trial);
      gt_nff_free(&s);
    } else {
      GT_CHECK(strncmp(err, p, strlen(p)) == 0 && err[strlen(p)] == ':' && gt_obj_test_zeroed(&s),
               "trial %d: \"%s\"", trial, err);
    }
  }
}

/* A generated 100,000-triangle mesh: a 501 x 101 grid of vertices. */
static void test_obj_100k_triangles(void) {
  enum { NX = 500, NY = 100 };
  gt_obj_test_buf b = {NULL, 0, 0};
  gt_nff_scene s;
  char err[512];
  const char *p;
  struct timespec t0, t1;
  double secs;
  int x, y, ok = 1;
  gt_obj_test_printf(&b, "# grid\n");
  for (y = 0; y <= NY; y++)
    for (x = 0; x <= NX; x++)
      gt_obj_test_printf(&b, "v %d %d %.3f\n", x, y, 0.001 * ((x * 7 + y * 3) % 11));
  for (y = 0; y < NY; y++)
    for (x = 0; x < NX; x++) {
      int a = y * (NX + 1) + x + 1, c = a + NX + 1;
      if ((x + y) % 2)
        gt_obj_test_printf(&b, "f %d %d %d\nf %d %d %d\n", a, a + 1, c + 1, a, c + 1, c);
      else /* relative indices in half the faces */
        gt_obj_test_printf(&b, "f %d %d %d\nf %d %d %d\n", a - (NX + 1) * (NY + 1) - 1,
                           a + 1 - (NX + 1) * (NY + 1) - 1, c + 1, a, c + 1, c);
    }
  p = gt_obj_test_write("big.obj", b.s, b.n);
  free(b.s);
  clock_gettime(CLOCK_MONOTONIC, &t0);
  GT_CHECK(gt_obj_load(p, NULL, &s, err, sizeof err) == 0, "%s", err);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  secs = (double)(t1.tv_sec - t0.tv_sec) + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-9;
  for (x = 0; x < s.nsurfaces; x++)
    ok &= s.surfaces[x].nverts == 3 && s.surfaces[x].material == 0;
  GT_CHECK(s.nsurfaces == 2 * NX * NY && s.nmaterials == 1 && ok, "%d surfaces", s.nsurfaces);
  /* last face: f a c+1 c for x = NX-1, y = NY-1 */
  GT_CHECK(s.surfaces[s.nsurfaces - 1].verts[1][0] == NX &&
               s.surfaces[s.nsurfaces - 1].verts[1][1] == NY,
           "last face");
  GT_CHECK(s.surfaces[s.nsurfaces - 1].line == 1 + (NX + 1) * (NY + 1) + 2 * NX * NY,
           "last line %d", s.surfaces[s.nsurfaces - 1].line);
  GT_CHECK(gt_obj_test_vec(s.at, NX / 2.0, NY / 2.0, 0.005), "at %g %g %g", s.at[0], s.at[1],
           s.at[2]);
  gt_nff_free(&s);
  printf("  100,000 triangles loaded in %.3f s\n", secs);
  if (!getenv("GT_TEST_NO_TIMING"))
    GT_CHECK(secs < 2.0, "took %.2f s", secs);
}

static void test_obj_is_obj_path(void) {
  GT_CHECK(gt_obj_is_obj_path("a/b.obj") && gt_obj_is_obj_path("X.OBJ") &&
               gt_obj_is_obj_path(".obj"),
           "obj names");
  GT_CHECK(!gt_obj_is_obj_path("a.nff") && !gt_obj_is_obj_path("obj") &&
               !gt_obj_is_obj_path("a.obj.nff") && !gt_obj_is_obj_path("") &&
               !gt_obj_is_obj_path(NULL),
           "other names");
}

/* ---- bad fixtures ---- */

/* Checks one fixture; returns 0 if it fails as its header says. */
static int gt_obj_test_bad_one(const char *name) {
  char path[512], efile[256], want_msg[700], line[600], err[1024], prefix[800];
  int want_line = -1, got = 0, rc;
  gt_nff_scene s;
  FILE *f;
  snprintf(path, sizeof path, "%s/%s", BAD_DIR, name);
  f = fopen(path, "rb");
  if (!f) {
    printf("  %s: cannot open\n", path);
    return -1;
  }
  efile[0] = want_msg[0] = '\0';
  while (got < 3 && fgets(line, sizeof line, f)) {
    line[strcspn(line, "\n")] = '\0';
    if (sscanf(line, "# expect-file: %255s", efile) == 1 ||
        sscanf(line, "# expect-line: %d", &want_line) == 1)
      got++;
    else if (strncmp(line, "# expect: ", 10) == 0) {
      snprintf(want_msg, sizeof want_msg, "%s", line + 10);
      got++;
    } else
      break;
  }
  fclose(f);
  if (got != 3 || !efile[0] || want_line < 0 || !want_msg[0]) {
    printf("  %s: missing '# expect-file' / '# expect-line' / '# expect' header\n", path);
    return -1;
  }
  rc = gt_obj_load(path, NULL, &s, err, sizeof err);
  if (rc == 0) {
    gt_nff_free(&s);
    printf("  %s: loaded, expected an error at %s:%d\n", path, efile, want_line);
    return -1;
  }
  snprintf(prefix, sizeof prefix, "%s/%s:%d: ", BAD_DIR, efile, want_line);
  if (strncmp(err, prefix, strlen(prefix)) != 0 || !strstr(err + strlen(prefix), want_msg)) {
    printf("  %s: got \"%s\"; expected \"%s%s\"\n", path, err, prefix, want_msg);
    return -1;
  }
  if (!gt_obj_test_zeroed(&s)) {
    printf("  %s: scene not zeroed after the failed load\n", path);
    return -1;
  }
  return 0;
}

static void test_obj_bad_fixtures(void) {
  DIR *d = opendir(BAD_DIR);
  struct dirent *e;
  char **names = NULL;
  int n = 0, cap = 0, bad = 0, i;
  GT_CHECK(d != NULL, "cannot open %s (run from the repository root)", BAD_DIR);
  while ((e = readdir(d)) != NULL) {
    if (!gt_obj_test_has_suffix(e->d_name, ".obj"))
      continue;
    if (n == cap) {
      cap = cap ? cap * 2 : 64;
      names = realloc(names, (size_t)cap * sizeof *names);
      if (!names)
        abort();
    }
    names[n] = malloc(strlen(e->d_name) + 1);
    if (!names[n])
      abort();
    strcpy(names[n++], e->d_name);
  }
  closedir(d);
  if (n)
    qsort(names, (size_t)n, sizeof *names, gt_obj_test_cmp_str);
  for (i = 0; i < n; i++) {
    bad += gt_obj_test_bad_one(names[i]) != 0;
    free(names[i]);
  }
  free(names);
  printf("  %d bad OBJ fixtures checked\n", n);
  GT_CHECK(n >= 15, "only %d fixtures in %s", n, BAD_DIR);
  GT_CHECK(bad == 0, "%d of %d fixtures not rejected as expected", bad, n);
}

int main(void) {
  GT_RUN(test_obj_cube);
  GT_RUN(test_obj_concave_default_material);
  GT_RUN(test_obj_negative_indices);
  GT_RUN(test_obj_vertex_normals);
  GT_RUN(test_obj_texture_coords);
  GT_RUN(test_obj_matches_nff);
  GT_RUN(test_obj_syntax);
  GT_RUN(test_obj_default_then_named);
  GT_RUN(test_obj_255_vertices);
  GT_RUN(test_obj_material_limit);
  GT_RUN(test_obj_options);
  GT_RUN(test_obj_io_errors);
  GT_RUN(test_obj_long_lines);
  GT_RUN(test_obj_junk);
  GT_RUN(test_obj_100k_triangles);
  GT_RUN(test_obj_is_obj_path);
  GT_RUN(test_obj_bad_fixtures);
  gt_obj_test_cleanup();
  GT_TEST_EXIT();
}
