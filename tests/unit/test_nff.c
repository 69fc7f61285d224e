/*
 * test_nff.c - tests for the NFF loader (host/nff.c).
 *
 * Run from the repository root (tests/run.sh does): fixtures are found as
 * tests/nff_bad/ and tests/nff_good/. The SPD scenes are read from
 * $GT_SPD_DIR, default /work/shared/scenes/spd.
 *
 * Each .nff file in tests/nff_bad/ starts with two comment lines
 *   # expect-line: N
 *   # expect: some text
 * and must fail to load with a message that starts "tests/nff_bad/NAME:N: "
 * and contains "some text". The binary fixtures were written with printf,
 * e.g. printf '...\n\0\0\0\0s 0 0 0 1\n' > tests/nff_bad/binary_nul.nff.
 */
/* mkstemp, fdopen, fork, dirent: POSIX; the Makefile defines this too. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include "gt_test.h"
#include "nff.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#define BAD_DIR "tests/nff_bad"
#define GOOD_DIR "tests/nff_good"
#define TEST_PI 3.14159265358979323846 /* M_PI is not in strict C99 */

#if defined(__GNUC__)
#define TEST_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define TEST_PRINTF(a, b)
#endif

static const char *gt_nff_test_spd_dir(void) {
  const char *d = getenv("GT_SPD_DIR");
  return d && *d ? d : "/work/shared/scenes/spd";
}

/* ---- helpers ---- */

static int gt_nff_test_has_suffix(const char *s, const char *suf) {
  size_t n = strlen(s), m = strlen(suf);
  return n >= m && strcmp(s + n - m, suf) == 0;
}

static int gt_nff_test_cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Sorted list of the *.nff names in dir (so failures replay in the same
   order); returns the count, or -1 if dir cannot be read. */
static int gt_nff_test_list_nff(const char *dir, char ***names_out) {
  DIR *d = opendir(dir);
  struct dirent *e;
  char **names = NULL;
  int n = 0, cap = 0;
  *names_out = NULL;
  if (!d)
    return -1;
  while ((e = readdir(d)) != NULL) {
    if (!gt_nff_test_has_suffix(e->d_name, ".nff"))
      continue;
    if (n == cap) {
      char **nn;
      cap = cap ? cap * 2 : 32;
      nn = realloc(names, (size_t)cap * sizeof *nn);
      if (!nn)
        abort();
      names = nn;
    }
    names[n] = malloc(strlen(e->d_name) + 1);
    if (!names[n])
      abort();
    strcpy(names[n++], e->d_name);
  }
  closedir(d);
  if (n)
    qsort(names, (size_t)n, sizeof *names, gt_nff_test_cmp_str);
  *names_out = names;
  return n;
}

static void gt_nff_test_free_names(char **names, int n) {
  int i;
  for (i = 0; i < n; i++)
    free(names[i]);
  free(names);
}

static int gt_nff_test_scene_is_zero(const gt_nff_scene *s) {
  return s->surfaces == NULL && s->nsurfaces == 0 && s->lights == NULL && s->nlights == 0 &&
         s->materials == NULL && s->nmaterials == 0 && s->pool == NULL && s->has_view == 0;
}

/* Checks that err is "PATH:LINE: something" on one line and returns LINE,
   or -1 if the message is not of that form. */
static int gt_nff_test_msg_line(const char *err, const char *path) {
  size_t n = strlen(path);
  const char *p;
  int line = 0, digits = 0;
  if (strncmp(err, path, n) != 0 || err[n] != ':')
    return -1;
  for (p = err + n + 1; *p >= '0' && *p <= '9'; p++, digits++)
    line = line * 10 + (*p - '0');
  if (!digits || p[0] != ':' || p[1] != ' ' || p[2] == '\0')
    return -1;
  for (; *p; p++)
    if ((unsigned char)*p < 0x20 || (unsigned char)*p > 0x7e)
      return -1;
  return line;
}

/* Writes data to a fresh temporary file; path receives its name. */
static int gt_nff_test_write_tmp(char *path, size_t cap, const void *data, size_t len) {
  const char *dir = getenv("TMPDIR");
  FILE *f;
  int fd;
  snprintf(path, cap, "%s/gt_nff_test_XXXXXX", dir && *dir ? dir : "/tmp");
  fd = mkstemp(path);
  if (fd < 0)
    return -1;
  f = fdopen(fd, "wb");
  if (!f) {
    close(fd);
    unlink(path);
    return -1;
  }
  if (fwrite(data, 1, len, f) != len) {
    fclose(f);
    unlink(path);
    return -1;
  }
  return fclose(f) == 0 ? 0 : -1;
}

static char *gt_nff_test_read_all(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  char *buf = NULL;
  size_t n = 0, cap = 0, got;
  if (!f)
    return NULL;
  do {
    if (cap - n < 65536) {
      char *nb;
      cap = cap ? cap * 2 : 65536;
      nb = realloc(buf, cap);
      if (!nb)
        abort();
      buf = nb;
    }
    got = fread(buf + n, 1, cap - n, f);
    n += got;
  } while (got > 0);
  fclose(f);
  *len = n;
  return buf;
}

/* A growable string for building generated scenes. */
typedef struct {
  char *s;
  size_t n, cap;
} gt_nff_test_buf;

static void gt_nff_test_sb_add(gt_nff_test_buf *b, const char *fmt, ...) TEST_PRINTF(2, 3);

static void gt_nff_test_sb_addn(gt_nff_test_buf *b, const char *s, size_t len) {
  if (b->n + len + 1 > b->cap) {
    size_t ncap = b->cap ? b->cap : 256;
    char *ns;
    while (ncap < b->n + len + 1)
      ncap *= 2;
    ns = realloc(b->s, ncap);
    if (!ns)
      abort();
    b->s = ns;
    b->cap = ncap;
  }
  memcpy(b->s + b->n, s, len);
  b->n += len;
  b->s[b->n] = '\0';
}

static void gt_nff_test_sb_add(gt_nff_test_buf *b, const char *fmt, ...) {
  char tmp[512];
  va_list ap;
  int k;
  va_start(ap, fmt);
  k = vsnprintf(tmp, sizeof tmp, fmt, ap);
  va_end(ap);
  if (k < 0 || (size_t)k >= sizeof tmp)
    abort();
  gt_nff_test_sb_addn(b, tmp, (size_t)k);
}

static void gt_nff_test_sb_repeat(gt_nff_test_buf *b, char c, size_t count) {
  char chunk[4096];
  memset(chunk, c, sizeof chunk);
  while (count) {
    size_t k = count < sizeof chunk ? count : sizeof chunk;
    gt_nff_test_sb_addn(b, chunk, k);
    count -= k;
  }
}

/* The view block plus one material, 8 lines, as in the bad fixtures. */
static void gt_nff_test_sb_preamble(gt_nff_test_buf *b) {
  gt_nff_test_sb_add(b, "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither "
                        "0.1\nresolution 64 64\n");
  gt_nff_test_sb_add(b, "f 1 1 1 1 0 0 0 1\n");
}

/* Loads text from a temporary file; returns gt_nff_load's result. */
static int gt_nff_test_load_text(const char *text, size_t len, gt_nff_scene *sc, char *err,
                                 size_t errcap, char *path, size_t pathcap) {
  int rc;
  if (gt_nff_test_write_tmp(path, pathcap, text, len) != 0) {
    snprintf(err, errcap, "cannot write a temporary file: %s", strerror(errno));
    return -2;
  }
  rc = gt_nff_load(path, sc, err, errcap);
  unlink(path);
  return rc;
}

/* ---- SPD scenes ---- */

typedef struct {
  const char *name;
  int spheres, polygons, patches, cones, lights, materials; /* when it loads */
  int fail_line;        /* > 0: the file must fail at this line */
  const char *fail_msg; /* with this text */
  int skipped;          /* zero-area 'pp' patches the loader drops */
} gt_nff_test_spd;

/* Counts are the number of lines starting with s, p, pp, c and l in each
   file (grep -c '^c ' and so on); materials are the distinct 'f' value
   tuples. teapot-1 contains four zero-area 'pp' triangles at the spout tip
   (lines 163-175), which the loader drops (with a warning each): 52 of its
   56 patches remain. */
static const gt_nff_test_spd gt_nff_test_spd_table[] = {
    {"balls-1.nff", 10, 1, 0, 0, 3, 2, 0, NULL, 0},
    {"balls-2.nff", 91, 1, 0, 0, 3, 2, 0, NULL, 0},
    {"balls-3.nff", 820, 1, 0, 0, 3, 2, 0, NULL, 0},
    {"balls-4.nff", 7381, 1, 0, 0, 3, 2, 0, NULL, 0},
    {"gears-1.nff", 0, 147, 0, 0, 5, 2, 0, NULL, 0},
    {"gears-2.nff", 0, 1169, 0, 0, 5, 8, 0, NULL, 0},
    {"gears-4.nff", 0, 9345, 0, 0, 5, 63, 0, NULL, 0},
    {"jacks-1.nff", 6, 0, 0, 3, 1, 1, 0, NULL, 0},
    {"lattice-1.nff", 8, 0, 0, 12, 6, 4, 0, NULL, 0},
    {"lattice-12.nff", 2197, 0, 0, 6084, 6, 4, 0, NULL, 0},
    {"mount-1.nff", 4, 8, 0, 0, 1, 2, 0, NULL, 0},
    {"mount-2.nff", 4, 32, 0, 0, 1, 2, 0, NULL, 0},
    {"mount-6.nff", 4, 8192, 0, 0, 1, 2, 0, NULL, 0},
    {"rings-1.nff", 30, 1, 0, 30, 3, 7, 0, NULL, 0},
    {"rings-2.nff", 150, 1, 0, 150, 3, 7, 0, NULL, 0},
    {"rings-7.nff", 4200, 1, 0, 4200, 3, 7, 0, NULL, 0},
    {"shells-1.nff", 361, 0, 0, 0, 1, 1, 0, NULL, 0},
    {"shells-5.nff", 5761, 0, 0, 0, 1, 1, 0, NULL, 0},
    {"sombrero-1.nff", 0, 1922, 0, 0, 1, 1, 0, NULL, 0},
    {"teapot-1.nff", 0, 1, 52, 0, 2, 3, 0, NULL, 4},
    {"teapot-2.nff", 0, 4, 240, 0, 2, 3, 0, NULL, 0},
    {"teapot-6.nff", 0, 36, 2256, 0, 2, 3, 0, NULL, 0},
    {"teapot-12.nff", 0, 144, 9120, 0, 2, 3, 0, NULL, 0},
    {"tetra-1.nff", 0, 4, 0, 0, 1, 1, 0, NULL, 0},
    {"tetra-2.nff", 0, 16, 0, 0, 1, 1, 0, NULL, 0},
    {"tetra-3.nff", 0, 64, 0, 0, 1, 1, 0, NULL, 0},
    {"tetra-4.nff", 0, 256, 0, 0, 1, 1, 0, NULL, 0},
    {"tetra-5.nff", 0, 1024, 0, 0, 1, 1, 0, NULL, 0},
    {"tetra-6.nff", 0, 4096, 0, 0, 1, 1, 0, NULL, 0},
    {"tree-1.nff", 3, 1, 0, 3, 7, 2, 0, NULL, 0},
    {"tree-11.nff", 4095, 1, 0, 4095, 7, 2, 0, NULL, 0},
    {"tree-2.nff", 7, 1, 0, 7, 7, 2, 0, NULL, 0},
};
#define GT_NFF_TEST_SPD_N ((int)(sizeof gt_nff_test_spd_table / sizeof gt_nff_test_spd_table[0]))

/* Checks one SPD file against its table row; returns NULL or a reason
   (in why). */
static const char *gt_nff_test_check_spd(const gt_nff_test_spd *e, char *why, size_t whycap) {
  char path[1024], err[512];
  gt_nff_scene sc;
  const char *res = NULL;
  int rc, i, ns = 0, np = 0, npp = 0, nc = 0, prev_line = 0;

  snprintf(path, sizeof path, "%s/%s", gt_nff_test_spd_dir(), e->name);
  rc = gt_nff_load(path, &sc, err, sizeof err);
  if (e->fail_line) {
    char want[1200];
    if (rc != -1) {
      gt_nff_free(&sc);
      snprintf(why, whycap, "%s loaded, expected line %d: %s", e->name, e->fail_line, e->fail_msg);
      return why;
    }
    snprintf(want, sizeof want, "%s:%d: %s", path, e->fail_line, e->fail_msg);
    if (strncmp(err, want, strlen(want)) != 0 || !gt_nff_test_scene_is_zero(&sc)) {
      snprintf(why, whycap, "%s: got \"%.400s\", expected \"%.400s\"", e->name, err, want);
      return why;
    }
    return NULL;
  }
  if (rc != 0) {
    snprintf(why, whycap, "%s: %s", e->name, err);
    return why;
  }
  for (i = 0; i < sc.nsurfaces && !res; i++) {
    const gt_nff_surface *s = &sc.surfaces[i];
    if (s->material < 0 || s->material >= sc.nmaterials || s->line <= prev_line) {
      snprintf(why, whycap, "%s: surface %d has material %d, line %d", e->name, i, s->material,
               s->line);
      res = why;
    } else if (s->kind == GT_NFF_SPHERE) {
      ns++;
      if (!(s->radius > 0) || s->verts || s->normals) {
        snprintf(why, whycap, "%s: bad sphere at line %d", e->name, s->line);
        res = why;
      }
    } else if (s->kind == GT_NFF_POLYGON) {
      if (s->nverts < 3 || s->nverts > GT_NFF_MAX_VERTS || !s->verts ||
          !isfinite(s->verts[s->nverts - 1][2])) {
        snprintf(why, whycap, "%s: bad polygon at line %d", e->name, s->line);
        res = why;
      }
      if (s->normals)
        npp++;
      else
        np++;
    } else if (s->kind == GT_NFF_CONE) {
      nc++;
      if (!(s->base_radius >= 0 && s->apex_radius >= 0 &&
            (s->base_radius > 0 || s->apex_radius > 0)) ||
          (s->base[0] == s->apex[0] && s->base[1] == s->apex[1] && s->base[2] == s->apex[2]) ||
          !isfinite(s->apex[2]) || s->verts || s->normals) {
        snprintf(why, whycap, "%s: bad cone at line %d", e->name, s->line);
        res = why;
      }
    } else {
      snprintf(why, whycap, "%s: surface %d has kind %d", e->name, i, s->kind);
      res = why;
    }
    prev_line = s->line;
  }
  if (!res && (ns != e->spheres || np != e->polygons || npp != e->patches || nc != e->cones ||
               sc.nlights != e->lights || sc.nmaterials != e->materials || !sc.has_view ||
               sc.nskipped != e->skipped)) {
    snprintf(why, whycap,
             "%s: got %d s, %d p, %d pp, %d c, %d lights, %d materials, %d skipped; expected "
             "%d, %d, %d, %d, %d, %d, %d",
             e->name, ns, np, npp, nc, sc.nlights, sc.nmaterials, sc.nskipped, e->spheres,
             e->polygons, e->patches, e->cones, e->lights, e->materials, e->skipped);
    res = why;
  }
  gt_nff_free(&sc);
  return res;
}

static void test_nff_spd_files_listed(void) {
  char **names;
  int n = gt_nff_test_list_nff(gt_nff_test_spd_dir(), &names), i, j, missing = 0;
  GT_CHECK(n >= 0, "cannot read %s (set GT_SPD_DIR)", gt_nff_test_spd_dir());
  for (i = 0; i < n; i++) {
    for (j = 0; j < GT_NFF_TEST_SPD_N && strcmp(gt_nff_test_spd_table[j].name, names[i]) != 0; j++)
      ;
    if (j == GT_NFF_TEST_SPD_N) {
      printf("  %s/%s has no row in gt_nff_test_spd_table\n", gt_nff_test_spd_dir(), names[i]);
      missing++;
    }
  }
  gt_nff_test_free_names(names, n);
  GT_CHECK(n == GT_NFF_TEST_SPD_N && missing == 0, "%d files, %d in the table, %d unlisted", n,
           GT_NFF_TEST_SPD_N, missing);
}

static void test_nff_spd_counts(void) {
  char why[1400];
  int i, bad = 0, loaded = 0;
  for (i = 0; i < GT_NFF_TEST_SPD_N; i++) {
    if (gt_nff_test_spd_table[i].fail_line)
      continue;
    loaded++;
    if (gt_nff_test_check_spd(&gt_nff_test_spd_table[i], why, sizeof why)) {
      printf("  %s\n", why);
      bad++;
    }
  }
  GT_CHECK(bad == 0, "%d of %d SPD files wrong", bad, loaded);
}

static void test_nff_spd_rejected(void) {
  char why[1400];
  int i, bad = 0;
  for (i = 0; i < GT_NFF_TEST_SPD_N; i++) {
    if (!gt_nff_test_spd_table[i].fail_line)
      continue;
    if (gt_nff_test_check_spd(&gt_nff_test_spd_table[i], why, sizeof why)) {
      printf("  %s\n", why);
      bad++;
    }
  }
  GT_CHECK(bad == 0, "%d SPD files not rejected as expected", bad);
}

static int gt_nff_test_near(double a, double b) {
  return fabs(a - b) <= 1e-12 * (1 + fabs(b));
}

static int gt_nff_test_near3(const double *a, double x, double y, double z) {
  return gt_nff_test_near(a[0], x) && gt_nff_test_near(a[1], y) && gt_nff_test_near(a[2], z);
}

/* Every field of balls-1.nff against the text of the file. */
static void test_nff_spd_balls1_values(void) {
  char path[1024], err[512];
  gt_nff_scene sc;
  const gt_nff_material *m;
  const gt_nff_surface *s;
  snprintf(path, sizeof path, "%s/balls-1.nff", gt_nff_test_spd_dir());
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  if (!(gt_nff_test_near3(sc.background, 0.078, 0.361, 0.753) &&
        gt_nff_test_near3(sc.from, 2.1, 1.3, 1.7) && gt_nff_test_near3(sc.at, 0, 0, 0) &&
        gt_nff_test_near3(sc.up, 0, 0, 1) && sc.angle == 45 && gt_nff_test_near(sc.hither, 0.01) &&
        sc.res[0] == 512 && sc.res[1] == 512 && sc.has_view)) {
    gt_nff_free(&sc);
    GT_CHECK(0, "view or background wrong");
  }
  if (!(sc.nlights == 3 && gt_nff_test_near3(sc.lights[0].pos, 4, 3, 2) &&
        gt_nff_test_near3(sc.lights[2].pos, -3, 1, 5) &&
        gt_nff_test_near3(sc.lights[1].color, 1, 1, 1))) {
    gt_nff_free(&sc);
    GT_CHECK(0, "lights wrong");
  }
  m = &sc.materials[0];
  if (!(sc.nmaterials == 2 && gt_nff_test_near3(m->color, 1, 0.75, 0.33) && m->kd == 0.8 &&
        m->ks == 0 && m->shine == 100000 && m->t == 0 && m->ior == 1 &&
        gt_nff_test_near(sc.materials[1].shine, 3.0827))) {
    gt_nff_free(&sc);
    GT_CHECK(0, "materials wrong");
  }
  s = &sc.surfaces[0];
  if (!(sc.nsurfaces == 11 && s->kind == GT_NFF_POLYGON && s->line == 13 && s->nverts == 4 &&
        s->material == 0 && !s->normals && gt_nff_test_near3(s->verts[0], 12, 12, -0.5) &&
        gt_nff_test_near3(s->verts[3], 12, -12, -0.5))) {
    gt_nff_free(&sc);
    GT_CHECK(0, "floor polygon wrong");
  }
  s = &sc.surfaces[1];
  if (!(s->kind == GT_NFF_SPHERE && s->line == 19 && s->material == 1 &&
        gt_nff_test_near3(s->center, 0, 0, 0) && s->radius == 0.5 && sc.surfaces[10].line == 28 &&
        gt_nff_test_near3(sc.surfaces[10].center, 0.471405, -0.471405, 1.11022e-16))) {
    gt_nff_free(&sc);
    GT_CHECK(0, "spheres wrong");
  }
  gt_nff_free(&sc);
  GT_CHECK(gt_nff_test_scene_is_zero(&sc), "gt_nff_free did not zero the scene");
  gt_nff_free(&sc); /* twice is allowed */
}

/* Polygon patches keep their normals, in vertex order. */
static void test_nff_spd_teapot2_patch(void) {
  char path[1024], err[512];
  gt_nff_scene sc;
  const gt_nff_surface *s = NULL, *last;
  int i, ok;
  snprintf(path, sizeof path, "%s/teapot-2.nff", gt_nff_test_spd_dir());
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  for (i = 0; i < sc.nsurfaces && !s; i++)
    if (sc.surfaces[i].normals)
      s = &sc.surfaces[i];
  last = &sc.surfaces[sc.nsurfaces - 1];
  ok = s && s->line == 34 && s->nverts == 3 && s->material == 2 &&
       gt_nff_test_near3(s->verts[0], 1.4, 0, 2.4) &&
       gt_nff_test_near3(s->normals[0], -0.902861, 0, -0.429934) &&
       gt_nff_test_near3(s->normals[1], -0.637936, 0.637936, -0.431366) &&
       gt_nff_test_near3(s->verts[2], 0.996219, -0.996219, 2.49844) &&
       gt_nff_test_near3(s->normals[2], 1.4538e-15, -1.67359e-15, 1) && last->normals &&
       gt_nff_test_near3(last->verts[2], 0.911906, -0.911906, 0.046875) &&
       gt_nff_test_near3(last->normals[2], 0.0996006, -0.0996006, -0.99003);
  gt_nff_free(&sc);
  GT_CHECK(ok, "patch vertices or normals wrong");
}

/* Cones keep both ends and radii as written: a cylinder in jacks-1, a
   tapering cone with exponent notation in tree-1. */
static void test_nff_spd_cone_values(void) {
  char path[1024], err[512];
  gt_nff_scene sc;
  const gt_nff_surface *s;
  int ok;
  snprintf(path, sizeof path, "%s/jacks-1.nff", gt_nff_test_spd_dir());
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  s = &sc.surfaces[0];
  ok = sc.nsurfaces == 9 && s->kind == GT_NFF_CONE && s->line == 11 && s->material == 0 &&
       gt_nff_test_near3(s->base, -0.704769, -0.128258, -0.222149) && s->base_radius == 0.075 &&
       gt_nff_test_near3(s->apex, 0.704769, 0.128258, 0.222149) && s->apex_radius == 0.075 &&
       sc.surfaces[2].kind == GT_NFF_CONE && sc.surfaces[2].line == 13 &&
       sc.surfaces[3].kind == GT_NFF_SPHERE;
  gt_nff_free(&sc);
  GT_CHECK(ok, "jacks-1 cones wrong");
  snprintf(path, sizeof path, "%s/tree-1.nff", gt_nff_test_spd_dir());
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  s = &sc.surfaces[1];
  ok = s->kind == GT_NFF_CONE && s->line == 23 && s->material == 1 &&
       gt_nff_test_near3(s->base, 0, 0, 0) && s->base_radius == 0.15 &&
       gt_nff_test_near3(s->apex, 0, 0, 1) && s->apex_radius == 0.1005 &&
       sc.surfaces[3].line == 25 &&
       gt_nff_test_near3(sc.surfaces[3].apex, 0.417812, -2.55836e-17, 1.49793) &&
       sc.surfaces[3].apex_radius == 0.067335;
  gt_nff_free(&sc);
  GT_CHECK(ok, "tree-1 cones wrong");
}

/* ---- fixtures ---- */

/* Checks one bad fixture; returns 0 or 1 (and prints why). */
static int gt_nff_test_check_bad_fixture(const char *name) {
  char path[512], line1[256], line2[512], err[1024];
  const char *want;
  FILE *f;
  gt_nff_scene sc;
  int want_line, got_line, rc;
  size_t n;

  snprintf(path, sizeof path, "%s/%s", BAD_DIR, name);
  f = fopen(path, "rb");
  if (!f) {
    printf("  %s: cannot open\n", path);
    return 1;
  }
  if (!fgets(line1, sizeof line1, f) || !fgets(line2, sizeof line2, f) ||
      sscanf(line1, "# expect-line: %d", &want_line) != 1 ||
      strncmp(line2, "# expect: ", 10) != 0) {
    fclose(f);
    printf("  %s: missing '# expect-line: N' / '# expect: text' header\n", path);
    return 1;
  }
  fclose(f);
  want = line2 + 10;
  n = strlen(want);
  while (n && (line2[10 + n - 1] == '\n' || line2[10 + n - 1] == '\r'))
    line2[10 + --n] = '\0';
  if (!n) {
    printf("  %s: empty '# expect:' text\n", path);
    return 1;
  }

  memset(err, 'X', sizeof err);
  rc = gt_nff_load(path, &sc, err, sizeof err);
  if (rc != -1) {
    if (rc == 0)
      gt_nff_free(&sc);
    printf("  %s: loaded (rc %d), expected an error at line %d\n", path, rc, want_line);
    return 1;
  }
  if (!memchr(err, '\0', sizeof err)) {
    printf("  %s: message not NUL-terminated\n", path);
    return 1;
  }
  got_line = gt_nff_test_msg_line(err, path);
  if (got_line != want_line || !strstr(err, want)) {
    printf("  %s: got \"%s\"; expected line %d and \"%s\"\n", path, err, want_line, want);
    return 1;
  }
  if (!gt_nff_test_scene_is_zero(&sc)) {
    printf("  %s: scene not cleared after the error\n", path);
    return 1;
  }
  return 0;
}

static void test_nff_bad_fixtures(void) {
  char **names;
  int n = gt_nff_test_list_nff(BAD_DIR, &names), i, bad = 0;
  GT_CHECK(n >= 0, "cannot read %s (run from the repository root)", BAD_DIR);
  for (i = 0; i < n; i++)
    bad += gt_nff_test_check_bad_fixture(names[i]);
  gt_nff_test_free_names(names, n);
  GT_CHECK(n >= 20, "only %d bad fixtures", n);
  GT_CHECK(bad == 0, "%d of %d bad fixtures wrong", bad, n);
}

static void test_nff_good_features(void) {
  const char *path = GOOD_DIR "/features.nff";
  char err[512];
  gt_nff_scene sc;
  const gt_nff_surface *s;
  int ok;
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  s = sc.surfaces;
  ok = gt_nff_test_near3(sc.background, 0.1, 0.2, 0.3) && gt_nff_test_near3(sc.from, 0, -10, 2) &&
       sc.angle == 40 && sc.hither == 0 && sc.res[0] == 320 && sc.res[1] == 200 &&
       sc.nlights == 3 && gt_nff_test_near3(sc.lights[0].color, 1, 1, 1) &&
       gt_nff_test_near3(sc.lights[1].pos, -1, -2, 3) &&
       gt_nff_test_near3(sc.lights[1].color, 0.5, 0.25, 1) &&
       gt_nff_test_near3(sc.lights[2].pos, 4, 5, 6) &&
       gt_nff_test_near3(sc.lights[2].color, 1, 0, 0) && sc.nmaterials == 2 &&
       sc.materials[1].t == 0.9 && sc.materials[1].ior == 1.5 && sc.nsurfaces == 7;
  if (ok)
    ok = s[0].kind == GT_NFF_SPHERE && s[0].line == 18 && s[0].material == 0 && s[1].line == 19 &&
         gt_nff_test_near3(s[1].center, 1, 1, 1) && s[1].radius == 0.5 &&
         /* line 21 repeats line 17's values in other spellings */
         s[2].kind == GT_NFF_POLYGON && s[2].line == 22 && s[2].material == 0 && s[2].nverts == 4 &&
         gt_nff_test_near3(s[2].verts[2], 1, 1, 0) &&
         /* non-convex L shape */
         s[3].line == 24 && s[3].material == 1 && s[3].nverts == 6 &&
         gt_nff_test_near3(s[3].verts[5], 0, 2, 1) && !s[3].normals && s[4].line == 31 &&
         s[4].normals && gt_nff_test_near3(s[4].normals[2], 0, 0.1, 1) &&
         gt_nff_test_near3(s[4].verts[1], 1, 0, 2) &&
         /* "+1 -0 1e-999 2#comment": underflow reads as 0 */
         s[5].line == 35 && s[5].center[0] == 1 && s[5].center[1] == 0 && s[5].center[2] == 0 &&
         s[5].radius == 2 &&
         /* vertices around comments and a blank line, file ends without
            a newline */
         s[6].line == 36 && s[6].nverts == 3 && gt_nff_test_near3(s[6].verts[2], 0, 0, 1);
  gt_nff_free(&sc);
  GT_CHECK(ok, "features.nff read wrong");
}

static void test_nff_good_degenerate_patch(void) {
  const char *path = GOOD_DIR "/degenerate_patch.nff";
  char err[512];
  gt_nff_scene sc;
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  int ok = sc.nsurfaces == 1 && sc.nskipped == 1 && sc.surfaces[0].line == 15 &&
           sc.surfaces[0].normals && gt_nff_test_near3(sc.surfaces[0].normals[1], 0, 0.2, 1);
  int n = sc.nsurfaces, skipped = sc.nskipped;
  gt_nff_free(&sc);
  GT_CHECK(ok, "degenerate_patch.nff: %d surfaces, %d skipped", n, skipped);
}

static void test_nff_good_cones(void) {
  const char *path = GOOD_DIR "/cones.nff";
  char err[512];
  gt_nff_scene sc;
  const gt_nff_surface *s;
  int ok, i;
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  s = sc.surfaces;
  ok = sc.nsurfaces == 4 && sc.nmaterials == 1;
  for (i = 0; ok && i < 4; i++)
    ok = s[i].kind == GT_NFF_CONE && s[i].material == 0 && !s[i].verts && !s[i].normals;
  if (ok)
    ok = s[0].line == 12 && gt_nff_test_near3(s[0].base, 0, 0, 0) && s[0].base_radius == 1 &&
         gt_nff_test_near3(s[0].apex, 0, 2, 0) && s[0].apex_radius == 0.5 && s[1].line == 16 &&
         gt_nff_test_near3(s[1].base, 1, 0, 0) && gt_nff_test_near3(s[1].apex, 1, 0, 3) &&
         s[1].base_radius == 0.25 && s[1].apex_radius == 0.25 && s[2].line == 19 &&
         s[2].base_radius == 0 && gt_nff_test_near3(s[2].apex, -1, 1, 0) && s[2].apex_radius == 2 &&
         s[3].line == 24 && s[3].base_radius == 1.5 && s[3].apex_radius == 0 &&
         gt_nff_test_near3(s[3].apex, 0, 0, -2);
  gt_nff_free(&sc);
  GT_CHECK(ok, "cones.nff read wrong");
}

static void test_nff_good_limits(void) {
  const char *path = GOOD_DIR "/limits.nff";
  char err[512];
  gt_nff_scene sc;
  const gt_nff_surface *p;
  int ok;
  GT_CHECK(gt_nff_load(path, &sc, err, sizeof err) == 0, "%s", err);
  p = &sc.surfaces[sc.nsurfaces - 1];
  ok = sc.nlights == GT_NFF_MAX_LIGHTS && sc.nmaterials == GT_NFF_MAX_MATERIALS &&
       sc.nsurfaces == 257 && sc.res[0] == 4096 && sc.res[1] == 1 && sc.angle == 179.9 &&
       sc.surfaces[255].material == 255 && sc.surfaces[255].line == 537 &&
       gt_nff_test_near(sc.materials[255].color[0], 1) && p->kind == GT_NFF_POLYGON &&
       p->line == 539 && p->nverts == GT_NFF_MAX_VERTS && p->material == 0 &&
       gt_nff_test_near3(p->verts[0], 1, 0, 0) &&
       fabs(p->verts[254][0] - cos(2 * TEST_PI * 254 / 255)) < 1e-15;
  gt_nff_free(&sc);
  GT_CHECK(ok, "limits.nff read wrong");
}

/* ---- generated inputs ---- */

static void test_nff_too_many_materials(void) {
  gt_nff_test_buf b = {NULL, 0, 0};
  char path[512], err[512];
  gt_nff_scene sc;
  int i, rc;
  gt_nff_test_sb_preamble(&b); /* one material, lines 1-8 */
  for (i = 1; i <= GT_NFF_MAX_MATERIALS; i++)
    gt_nff_test_sb_add(&b, "f 0 0 %d 1 0 0 0 1\n", i); /* the 256th new one is at line 264 */
  rc = gt_nff_test_load_text(b.s, b.n, &sc, err, sizeof err, path, sizeof path);
  free(b.s);
  if (rc == 0)
    gt_nff_free(&sc);
  GT_CHECK(rc == -1, "loaded 257 materials (rc %d: %s)", rc, err);
  GT_CHECK(gt_nff_test_msg_line(err, path) == 264 && strstr(err, "too many materials"), "%s", err);
}

/* 'motion DX DY DZ' (docs/sampling.md, "Motion blur"): every surface
 * after it takes the motion, of any kind, until the next 'motion' line;
 * 'motion 0 0 0' ends it; the materials are not multiplied by the loader
 * (the host's mapping gives each moving pair its slot). */
static void test_nff_motion(void) {
  gt_nff_test_buf b = {NULL, 0, 0};
  char path[512], err[512];
  gt_nff_scene sc;
  gt_nff_test_sb_preamble(&b);
  gt_nff_test_sb_add(&b, "s 0 0 0 1\nmotion 1.5 -2 0.25\ns 1 0 0 1\nc 0 0 0 1 0 1 0 0.5\n"
                         "pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"
                         "motion 0 0 3\np 3\n0 0 0\n1 0 0\n0 1 0\nmotion 0 0 0\ns 2 0 0 1\n");
  int rc = gt_nff_test_load_text(b.s, b.n, &sc, err, sizeof err, path, sizeof path);
  free(b.s);
  GT_CHECK(rc == 0, "%s", err);
  if (rc != 0)
    return;
  const gt_nff_surface *s = sc.surfaces;
  int ok = sc.nsurfaces == 6 && sc.nmoving == 4 && sc.nmaterials == 1 &&
           gt_nff_test_near3(s[0].motion, 0, 0, 0) &&
           gt_nff_test_near3(s[1].motion, 1.5, -2, 0.25) && s[2].kind == GT_NFF_CONE &&
           gt_nff_test_near3(s[2].motion, 1.5, -2, 0.25) && s[3].normals &&
           gt_nff_test_near3(s[3].motion, 1.5, -2, 0.25) &&
           gt_nff_test_near3(s[4].motion, 0, 0, 3) && gt_nff_test_near3(s[5].motion, 0, 0, 0);
  gt_nff_free(&sc);
  GT_CHECK(ok, "the motions read wrong");
}

static void test_nff_io_errors(void) {
  char err[512], small[16];
  gt_nff_scene sc;
  const char *missing = BAD_DIR "/no-such-file.nff";
  char want[600];

  snprintf(want, sizeof want, "%s: cannot open: %s", missing, strerror(ENOENT));
  GT_CHECK(gt_nff_load(missing, &sc, err, sizeof err) == -1, "missing file loaded");
  GT_CHECK(strcmp(err, want) == 0, "got \"%s\"", err);
  GT_CHECK(gt_nff_test_scene_is_zero(&sc), "scene not zeroed");

  snprintf(want, sizeof want, "%s: cannot open: %s", BAD_DIR, strerror(EISDIR));
  GT_CHECK(gt_nff_load(BAD_DIR, &sc, err, sizeof err) == -1, "directory loaded");
  GT_CHECK(strcmp(err, want) == 0, "got \"%s\"", err);

  /* a short buffer is truncated but always terminated, and not overrun */
  memset(small, 'X', sizeof small);
  GT_CHECK(gt_nff_load(BAD_DIR "/bad_number.nff", &sc, small, 10) == -1, "loaded");
  GT_CHECK(memcmp(small, "tests/nff", 9) == 0 && small[9] == '\0' && small[10] == 'X',
           "short buffer handled wrong");

  /* no buffer at all */
  GT_CHECK(gt_nff_load(BAD_DIR "/bad_number.nff", &sc, NULL, 0) == -1, "loaded");
  GT_CHECK(gt_nff_load(NULL, &sc, err, sizeof err) == -1, "NULL path loaded");
  GT_CHECK(gt_nff_load(missing, NULL, err, sizeof err) == -1, "NULL scene loaded");
}

static void test_nff_empty_and_eof_lines(void) {
  char path[512], err[512];
  gt_nff_scene sc;
  int rc;
  static const char trunc_nl[] = "v\nfrom 0 0 5\nat 0 0 0\n\n\n";
  static const char trunc_nonl[] = "v\nfrom 0 0 5\nat 0 0";

  rc = gt_nff_test_load_text("", 0, &sc, err, sizeof err, path, sizeof path);
  GT_CHECK(rc == -1 && gt_nff_test_msg_line(err, path) == 0 && strstr(err, "no view ('v') block"),
           "%s", err);
  /* EOF errors blame the last line of the file (here the last empty line) */
  rc =
      gt_nff_test_load_text(trunc_nl, sizeof trunc_nl - 1, &sc, err, sizeof err, path, sizeof path);
  GT_CHECK(rc == -1 && gt_nff_test_msg_line(err, path) == 5 &&
               strstr(err, "in view started at line 1 (expected 'up')"),
           "%s", err);
  rc = gt_nff_test_load_text(trunc_nonl, sizeof trunc_nonl - 1, &sc, err, sizeof err, path,
                             sizeof path);
  GT_CHECK(rc == -1 && gt_nff_test_msg_line(err, path) == 3 &&
               strstr(err, "unexpected end of file in view started at line 1 "
                           "(expected at z)"),
           "%s", err);
}

/* Lines of any length: megabytes of whitespace, a huge comment, a long but
   legal number, and a token over the limit. */
static void test_nff_long_lines(void) {
  gt_nff_test_buf b = {NULL, 0, 0};
  char path[512], err[512];
  gt_nff_scene sc;
  int rc, ok;

  gt_nff_test_sb_preamble(&b);
  gt_nff_test_sb_add(&b, "s");
  gt_nff_test_sb_repeat(&b, ' ', 3000000);
  gt_nff_test_sb_add(&b, "0 0 0 1\n# ");
  gt_nff_test_sb_repeat(&b, 'c', 2000000);
  gt_nff_test_sb_add(&b, "\ns 0.");
  gt_nff_test_sb_repeat(&b, '0', 60000); /* 60002-byte token, under the 64 KiB limit */
  gt_nff_test_sb_add(&b, "1 0 0 2\np 3 0 0 0");
  gt_nff_test_sb_repeat(&b, '\t', 100000);
  gt_nff_test_sb_add(&b, "1 0 0 0 1 0\n");
  rc = gt_nff_test_load_text(b.s, b.n, &sc, err, sizeof err, path, sizeof path);
  GT_CHECK(rc == 0, "%s", err);
  ok = sc.nsurfaces == 3 && sc.surfaces[0].line == 9 && sc.surfaces[0].radius == 1 &&
       sc.surfaces[1].line == 11 && sc.surfaces[1].radius == 2 && sc.surfaces[1].center[0] == 0 &&
       sc.surfaces[2].line == 12;
  gt_nff_free(&sc);
  GT_CHECK(ok, "long lines read wrong");

  b.n = 0;
  gt_nff_test_sb_preamble(&b);
  gt_nff_test_sb_add(&b, "s 0 0 0 1\n\ns 1");
  gt_nff_test_sb_repeat(&b, '0', 70000);
  gt_nff_test_sb_add(&b, " 0 0 1\n");
  rc = gt_nff_test_load_text(b.s, b.n, &sc, err, sizeof err, path, sizeof path);
  free(b.s);
  GT_CHECK(rc == -1 && gt_nff_test_msg_line(err, path) == 11 && strstr(err, "token longer than"),
           "%s", err);
}

/* Allocation failure: a child process loads a scene of 100000 spheres
   (about 7 MB of surfaces) with its address space capped a couple of MB
   above what it already uses, and must get "out of memory", not a crash.
   Skipped under valgrind and ASan, which need the address space themselves
   (the check still passes, with a note). */
static void test_nff_out_of_memory(void) {
  gt_nff_test_buf b = {NULL, 0, 0};
  char path[512];
  const char *pre = getenv("LD_PRELOAD");
  pid_t pid;
  int i, status;
  FILE *f;
  long pages = 0;
#if defined(__SANITIZE_ADDRESS__)
  printf("  skipped: built with AddressSanitizer\n");
  return;
#endif
  if (pre && strstr(pre, "vgpreload")) {
    printf("  skipped: running under valgrind\n");
    return;
  }
  f = fopen("/proc/self/statm", "r");
  if (!f || fscanf(f, "%ld", &pages) != 1 || pages <= 0) {
    if (f)
      fclose(f);
    printf("  skipped: no /proc/self/statm\n");
    return;
  }
  fclose(f);
  gt_nff_test_sb_preamble(&b);
  for (i = 0; i < 100000; i++)
    gt_nff_test_sb_add(&b, "s %d 0 0 1\n", i);
  i = gt_nff_test_write_tmp(path, sizeof path, b.s, b.n);
  free(b.s);
  GT_CHECK(i == 0, "cannot write a temporary file");
  fflush(stdout);
  pid = fork();
  if (pid == 0) {
    char err[512];
    gt_nff_scene sc;
    struct rlimit rl;
    int rc;
    /* re-read: the scene text allocated above is freed, not unmapped */
    f = fopen("/proc/self/statm", "r");
    if (!f || fscanf(f, "%ld", &pages) != 1)
      _exit(3);
    fclose(f);
    rl.rlim_cur = rl.rlim_max = (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE) + (2u << 20);
    if (setrlimit(RLIMIT_AS, &rl) != 0)
      _exit(3);
    rc = gt_nff_load(path, &sc, err, sizeof err);
    if (rc == 0) {
      gt_nff_free(&sc);
      _exit(2);
    }
    _exit(gt_nff_test_msg_line(err, path) > 0 && strstr(err, "out of memory") &&
                  gt_nff_test_scene_is_zero(&sc)
              ? 0
              : 1);
  }
  GT_CHECK(pid > 0, "fork failed");
  waitpid(pid, &status, 0);
  unlink(path);
  GT_CHECK(WIFEXITED(status), "the loader crashed when memory ran out (status %d)", status);
  GT_CHECK(WEXITSTATUS(status) != 2, "the scene loaded despite the memory limit");
  GT_CHECK(WEXITSTATUS(status) == 0, "no \"PATH:LINE: out of memory\" message (exit %d)",
           WEXITSTATUS(status));
}

/* Random corruption of real scenes: every outcome must be a clean load or
   a well-formed "PATH:LINE: ..." error with LINE inside the file (run this
   under valgrind to catch what the assertions cannot). */
static void test_nff_fuzz(void) {
  static const char *files[] = {"balls-1.nff", "tetra-1.nff", "mount-1.nff", "gears-1.nff"};
  static const char interesting[] = "0123456789 \n\t#-+.eE\0\xff\x01pfslvc";
  char path[512], err[512], src[1024];
  int iter, bad = 0, loads = 0, fails = 0;
  size_t fi;
  for (fi = 0; fi < sizeof files / sizeof files[0]; fi++) {
    size_t len, cut;
    char *orig, *buf;
    snprintf(src, sizeof src, "%s/%s", gt_nff_test_spd_dir(), files[fi]);
    orig = gt_nff_test_read_all(src, &len);
    GT_CHECK(orig != NULL, "cannot read %s", src);
    buf = malloc(len + 64);
    GT_CHECK(buf != NULL, "out of memory");
    /* every prefix of the small files, every 97th of the big one */
    for (cut = 0; cut <= len; cut += len > 4096 ? 97 : 1) {
      gt_nff_scene sc;
      int rc = gt_nff_test_load_text(orig, cut, &sc, err, sizeof err, path, sizeof path);
      if (rc == 0) {
        gt_nff_free(&sc);
        loads++;
      } else if (rc != -1 || gt_nff_test_msg_line(err, path) < 0) {
        printf("  %s cut at %zu: rc %d \"%s\"\n", files[fi], cut, rc, err);
        bad++;
      } else {
        fails++;
      }
    }
    for (iter = 0; iter < 400; iter++) {
      gt_nff_scene sc;
      size_t n = len, k, j;
      int rc, nmut = 1 + (int)(gt_test_rand64() % 4), mline, flines = 1;
      memcpy(buf, orig, len);
      for (k = 0; k < (size_t)nmut; k++) {
        size_t at = (size_t)(gt_test_rand64() % n);
        switch (gt_test_rand64() % 4) {
        case 0:
          buf[at] = interesting[gt_test_rand64() % (sizeof interesting - 1)];
          break;
        case 1:
          buf[at] = (char)(gt_test_rand64() & 0xff);
          break;
        case 2: /* delete a short run */
          j = 1 + (size_t)(gt_test_rand64() % 8);
          if (at + j > n)
            j = n - at;
          memmove(buf + at, buf + at + j, n - at - j);
          n -= j;
          if (n == 0)
            n = 1, buf[0] = ' ';
          break;
        default: /* truncate */
          n = at + 1;
          break;
        }
      }
      for (j = 0; j < n; j++)
        flines += buf[j] == '\n';
      rc = gt_nff_test_load_text(buf, n, &sc, err, sizeof err, path, sizeof path);
      mline = rc == -1 ? gt_nff_test_msg_line(err, path) : 0;
      if (rc == 0) {
        gt_nff_free(&sc);
        loads++;
      } else if (rc != -1 || mline < 0 || mline > flines) {
        printf("  %s mutation %d: rc %d \"%s\"\n", files[fi], iter, rc, err);
        bad++;
      } else {
        fails++;
      }
    }
    free(buf);
    free(orig);
  }
  GT_CHECK(bad == 0, "%d malformed outcomes (%d loads, %d errors)", bad, loads, fails);
  GT_CHECK(fails > 0 && loads > 0, "fuzzing did not exercise both outcomes");
}

/* The loader reads the common number tokens without strtod: to the very
 * same double (bit for bit, signed zeros too), and only those. */
static void test_nff_plain_decimal(void) {
  long fast = 0, other = 0, bad = 0;
  char tok[40];
  for (long i = 0; i < 3000000; i++) {
    size_t n = 0;
    unsigned r = (unsigned)gt_test_rand64();
    if (r % 3 == 0)
      tok[n++] = r % 2 ? '-' : '+';
    int len = 1 + (int)(gt_test_rand64() % 18), dot = (int)(gt_test_rand64() % (len + 2)) - 1;
    for (int k = 0; k < len; k++) {
      if (k == dot)
        tok[n++] = '.';
      uint64_t x = gt_test_rand64() % 40;
      tok[n++] = x < 36    ? (char)('0' + x % 10)
                 : x == 36 ? '.'
                 : x == 37 ? 'e'
                 : x == 38 ? '1'
                           : '0';
    }
    tok[n] = '\0';
    double got = 12345.0, want;
    char *end;
    int ok = gt_nff_plain_decimal(tok, &got);
    want = strtod(tok, &end);
    if (ok) {
      fast++;
      if (*end != '\0' || memcmp(&got, &want, sizeof got) != 0)
        if (!bad++)
          GT_CHECK(0, "%s: %.17g, strtod %.17g", tok, got, want);
    } else {
      other++;
      if (got != 12345.0 && !bad++)
        GT_CHECK(0, "%s: not taken, but the result was written", tok);
    }
  }
  static const char *const taken[] = {
      "0",        "-0",     "+7", "1.", ".5", "-.5", "123456789012345", "0.00000000000001",
      "-3.14159", "1000000"};
  static const char *const left[] = {
      "1e5", "1234567890123456", "0x10", "-", ".", "1.2.3", "nan", "inf", "+-1", ""};
  for (size_t k = 0; k < sizeof taken / sizeof *taken; k++) {
    double v;
    GT_CHECK(gt_nff_plain_decimal(taken[k], &v) && v == strtod(taken[k], NULL), "%s not read",
             taken[k]);
  }
  for (size_t k = 0; k < sizeof left / sizeof *left; k++) {
    double v;
    GT_CHECK(!gt_nff_plain_decimal(left[k], &v), "%s read", left[k]);
  }
  fprintf(stderr, "test_nff: plain decimals: %ld read without strtod, %ld left to it, %ld wrong\n",
          fast, other, bad);
  GT_CHECK(bad == 0, "%ld tokens read wrong", bad);
  GT_CHECK(fast > 500000 && other > 500000, "too few of either kind (%ld, %ld)", fast, other);
}

int main(void) {
  GT_RUN(test_nff_spd_files_listed);
  GT_RUN(test_nff_spd_counts);
  GT_RUN(test_nff_spd_rejected);
  GT_RUN(test_nff_spd_balls1_values);
  GT_RUN(test_nff_spd_teapot2_patch);
  GT_RUN(test_nff_spd_cone_values);
  GT_RUN(test_nff_bad_fixtures);
  GT_RUN(test_nff_good_features);
  GT_RUN(test_nff_good_limits);
  GT_RUN(test_nff_good_cones);
  GT_RUN(test_nff_good_degenerate_patch);
  GT_RUN(test_nff_too_many_materials);
  GT_RUN(test_nff_motion);
  GT_RUN(test_nff_io_errors);
  GT_RUN(test_nff_empty_and_eof_lines);
  GT_RUN(test_nff_long_lines);
  GT_RUN(test_nff_out_of_memory);
  GT_RUN(test_nff_fuzz);
  GT_RUN(test_nff_plain_decimal);
  GT_TEST_EXIT();
}
