/*
 * fuzz_scene.h - what fuzz_nff.c and fuzz_obj.c share: a private scratch
 * directory (the loaders take a path, so each input is written to a file
 * first), and the checks on a loader's answer. A load either succeeds with
 * a scene inside the limits nff.h promises, or fails with a one-line
 * message that names the file; anything else (no message, a scene out of
 * its limits, a crash, a leak) is a finding.
 */
#ifndef GT_FUZZ_SCENE_H
#define GT_FUZZ_SCENE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "fuzz_util.h"
#include "nff.h"

static char fuzz_dir[64];

static void fuzz_dir_remove(void) {
  /* the harness writes only these names */
  static const char *const names[] = {"in.nff", "in.obj", "in.mtl", "b.mtl"};
  char p[128];
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    snprintf(p, sizeof p, "%s/%s", fuzz_dir, names[i]);
    unlink(p);
  }
  rmdir(fuzz_dir);
}

/* The scratch directory, made once per process in /tmp. */
static const char *fuzz_scratch(void) {
  if (!fuzz_dir[0]) {
    snprintf(fuzz_dir, sizeof fuzz_dir, "/tmp/gtfuzz-XXXXXX");
    FUZZ_CHECK(mkdtemp(fuzz_dir) != NULL);
    atexit(fuzz_dir_remove);
  }
  return fuzz_dir;
}

/* Write n bytes to dir/name; the path is left in path. */
static void fuzz_write(const char *name, const uint8_t *b, size_t n, char *path, size_t cap) {
  snprintf(path, cap, "%s/%s", fuzz_scratch(), name);
  FILE *f = fopen(path, "wb");
  FUZZ_CHECK(f != NULL);
  FUZZ_CHECK(fwrite(b, 1, n, f) == n);
  FUZZ_CHECK(fclose(f) == 0);
}

static int finite3(const double v[3]) {
  for (int k = 0; k < 3; k++)
    if (!(v[k] - v[k] == 0)) /* false for NaN and the infinities */
      return 0;
  return 1;
}

/* The answer of a loader. any_path: the message may name a file outside
 * the scratch directory (an OBJ's mtllib may name any file). */
static void fuzz_check_load(int rc, const gt_nff_scene *s, const char *err, int any_path) {
  if (rc != 0) {
    FUZZ_CHECK(rc == -1);
    /* a message, on one line, naming the file: "PATH:LINE: what" or
     * "PATH: what" */
    FUZZ_CHECK(err[0] != '\0');
    FUZZ_CHECK(strchr(err, '\n') == NULL);
    FUZZ_CHECK(strstr(err, ": ") != NULL);
    FUZZ_CHECK(any_path || strncmp(err, fuzz_dir, strlen(fuzz_dir)) == 0);
    /* and everything freed: the scene is zeroed */
    FUZZ_CHECK(s->surfaces == NULL && s->nsurfaces == 0 && s->pool == NULL);
    return;
  }
  FUZZ_CHECK(s->has_view == 1);
  FUZZ_CHECK(s->res[0] >= 1 && s->res[0] <= 4096 && s->res[1] >= 1 && s->res[1] <= 4096);
  FUZZ_CHECK(s->angle > 0 && s->angle < 180);
  FUZZ_CHECK(s->nlights >= 0 && s->nlights <= GT_NFF_MAX_LIGHTS);
  FUZZ_CHECK((s->lights == NULL) == (s->nlights == 0));
  FUZZ_CHECK(s->nmaterials >= 0 && s->nmaterials <= GT_NFF_MAX_MATERIALS);
  FUZZ_CHECK(s->nsurfaces >= 0 && (s->surfaces == NULL) == (s->nsurfaces == 0));
  FUZZ_CHECK(finite3(s->from) && finite3(s->at) && finite3(s->up));
  for (int i = 0; i < s->nlights; i++)
    FUZZ_CHECK(finite3(s->lights[i].pos) && finite3(s->lights[i].color));
  for (int i = 0; i < s->nsurfaces; i++) {
    const gt_nff_surface *f = &s->surfaces[i];
    FUZZ_CHECK(f->material >= 0 && f->material < s->nmaterials);
    switch (f->kind) {
    case GT_NFF_SPHERE:
      FUZZ_CHECK(f->radius > 0 && finite3(f->center));
      break;
    case GT_NFF_POLYGON:
      FUZZ_CHECK(f->nverts >= 3 && f->nverts <= GT_NFF_MAX_VERTS && f->verts != NULL);
      for (int k = 0; k < f->nverts; k++) {
        FUZZ_CHECK(finite3(f->verts[k]));
        if (f->normals)
          FUZZ_CHECK(finite3(f->normals[k]) &&
                     (f->normals[k][0] != 0 || f->normals[k][1] != 0 || f->normals[k][2] != 0));
      }
      break;
    case GT_NFF_CONE:
      FUZZ_CHECK(f->base_radius >= 0 && f->apex_radius >= 0);
      FUZZ_CHECK(f->base_radius > 0 || f->apex_radius > 0);
      FUZZ_CHECK(finite3(f->base) && finite3(f->apex));
      break;
    default:
      FUZZ_CHECK(!"surface of an unknown kind");
    }
  }
}

#endif
