/*
 * test_preview.c - OSMesa id rendering against the ray tracer's primary
 * visibility (gt_preview.h) on small generated scenes, and the comparison
 * and tessellation rules.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "gt_map.h"
#include "gt_preview.h"
#include "gt_render.h"
#include "gt_test.h"
#include "nff.h"

static char dir[] = "/tmp/gt_test_preview_XXXXXX";

typedef struct {
  gt_nff_scene sc;
  gt_mapped_scene m;
  uint32_t *traced, *raster;
  gt_crosscheck_stats st;
  int ok;
} run;

/* Write text to a scene file, load it, map it at w x h, render both id maps. */
static void render_both(const char *name, const char *text, unsigned w, unsigned h, run *r) {
  char path[256], err[512];
  memset(r, 0, sizeof *r);
  snprintf(path, sizeof path, "%s/%s.nff", dir, name);
  FILE *f = fopen(path, "w");
  if (!f)
    return;
  fputs(text, f);
  fclose(f);
  if (gt_nff_load(path, &r->sc, err, sizeof err) != 0) {
    printf("  %s\n", err);
    return;
  }
  if (gt_map_scene(&r->sc, path, w, h, 0.1, &r->m, err, sizeof err) != GT_OK) {
    printf("  %s\n", err);
    return;
  }
  r->traced = calloc((size_t)w * h, sizeof *r->traced);
  r->raster = calloc((size_t)w * h, sizeof *r->raster);
  if (!r->traced || !r->raster || gt_trace_ids(&r->m, r->traced, err, sizeof err) != 0 ||
      gt_preview_render(&r->m, GT_PREVIEW_IDS, NULL, r->raster, err, sizeof err) != 0) {
    printf("  %s\n", err);
    return;
  }
  gt_compare_ids(r->traced, r->raster, w, h, &r->st);
  r->ok = 1;
}

static void run_free(run *r) {
  free(r->traced);
  free(r->raster);
  gt_map_free(&r->m);
  gt_nff_free(&r->sc);
}

static void compare_counts(void) {
  /* a 4x4 map with one 2x2 object; the other map misses one of its pixels */
  uint32_t a[16] = {0, 0, 0, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0};
  uint32_t b[16];
  memcpy(b, a, sizeof b);
  gt_crosscheck_stats st;
  gt_compare_ids(a, b, 4, 4, &st);
  GT_CHECK(st.pixels == 16 && st.agree == 16 && st.agree_fraction == 1.0, "identical maps");
  /* the object's 4 pixels and its 8 4-neighbours are silhouette pixels */
  GT_CHECK(st.silhouette == 12 && st.interior == 4, "silhouette %lu interior %lu", st.silhouette,
           st.interior);
  b[5] = 0;
  gt_compare_ids(a, b, 4, 4, &st);
  GT_CHECK(st.agree == 15 && fabs(st.agree_fraction - 15.0 / 16) < 1e-12, "agree %lu", st.agree);
  GT_CHECK(st.silhouette_agree == st.silhouette - 1 && st.interior_agree == st.interior,
           "the miss is a silhouette pixel");
  uint32_t one = 7, two = 7;
  gt_compare_ids(&one, &two, 1, 1, &st);
  GT_CHECK(st.silhouette == 0 && st.silhouette_agree_fraction == 1.0,
           "no silhouette pixels: fraction 1");
}

static void segments_rule(void) {
  GT_CHECK(gt_preview_segments(0) == 12 && gt_preview_segments(-1) == 12, "minimum 12");
  GT_CHECK(gt_preview_segments(1e9) == GT_PREVIEW_MAX_SEGMENTS, "capped");
  unsigned prev = 0;
  for (double r = 0.5; r < 1e5; r *= 1.3) {
    unsigned n = gt_preview_segments(r);
    GT_CHECK(n >= prev && n % 4 == 0, "monotone, multiple of 4 (r %g: %u)", r, n);
    double e = (3.14159265358979 / n) * (3.14159265358979 / n) / 4 * r;
    GT_CHECK(n == GT_PREVIEW_MAX_SEGMENTS || e <= GT_PREVIEW_OUTLINE_ERR * 1.0001,
             "r %g px: %u segments leave %g px", r, n, e);
    prev = n;
  }
}

/* One sphere, centred and off-centre, in a non-square image. */
static void single_sphere(void) {
  run r;
  render_both("sphere",
              "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n"
              "f 1 1 1 1 0 1 0 1\ns 0 0 0 1.5\ns 3 2 1.2 0.6\n",
              96, 64, &r);
  GT_CHECK(r.ok, "render failed");
  GT_CHECK(r.st.agree_fraction >= 0.995 && r.st.interior_agree_fraction == 1.0,
           "agree %.4f interior %.4f", r.st.agree_fraction, r.st.interior_agree_fraction);
  /* centre of the image is the big sphere (id 0 -> 1) in both maps */
  GT_CHECK(r.raster[32 * 96 + 48] == 1 && r.traced[32 * 96 + 48] == 1, "centre pixel");
  /* row 0 is the top: the small sphere (z up 1.2, x right 3) is upper right */
  unsigned up = 0, down = 0;
  for (unsigned j = 0; j < 64; j++)
    for (unsigned i = 48; i < 96; i++)
      if (r.raster[j * 96 + i] == 2) {
        if (j < 32)
          up++;
        else
          down++;
      }
  GT_CHECK(up > 0 && down == 0, "small sphere above the centre: %u above, %u below", up, down);
  run_free(&r);
}

/* A pentagram (self-intersecting: its centre is outside by the even-odd
 * rule) and a concave U behind it: the stencil path. */
static void concave_polygons(void) {
  run r;
  render_both("star",
              "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n"
              "f 1 1 1 1 0 1 0 1\n"
              "p 5\n0 0 3\n1.76 0 -2.43\n-2.85 0 0.93\n2.85 0 0.93\n-1.76 0 -2.43\n"
              "p 8\n-3 1 -3\n3 1 -3\n3 1 3\n2 1 3\n2 1 -2\n-2 1 -2\n-2 1 3\n-3 1 3\n",
              128, 128, &r);
  GT_CHECK(r.ok, "render failed");
  GT_CHECK(r.st.agree_fraction >= 0.995 && r.st.interior_agree_fraction == 1.0,
           "agree %.4f interior %.4f", r.st.agree_fraction, r.st.interior_agree_fraction);
  /* the star's centre is not the star: the U's hole (background) shows */
  uint32_t c = r.raster[64 * 128 + 64];
  GT_CHECK(c == 0 && r.traced[64 * 128 + 64] == 0, "centre %u / %u, want background", c,
           r.traced[64 * 128 + 64]);
  /* the star's top point (z = 2.5) is the star */
  unsigned j = (unsigned)(64 - 2.5 / (10 * tan(20 * 3.14159265358979 / 180)) * 64);
  GT_CHECK(r.raster[j * 128 + 64] == 1, "top point: %u", r.raster[j * 128 + 64]);
  run_free(&r);
}

/* The eye inside a sphere, with objects inside it too. */
static void eye_inside(void) {
  run r;
  render_both("inside",
              "v\nfrom 0 0 0\nat 0 1 0\nup 0 0 1\nangle 60\nhither 0.1\nresolution 8 8\n"
              "f 1 0 0 1 0 1 0 1\ns 0 0 0 10\nf 0 1 0 1 0 1 0 1\ns 1 5 0 1\ns -2 4 1 0.7\n"
              "p 3\n-3 6 -3\n3 6 -3\n0 6 3\n",
              96, 96, &r);
  GT_CHECK(r.ok, "render failed");
  GT_CHECK(r.st.agree_fraction >= 0.99 && r.st.interior_agree_fraction >= 0.999,
           "agree %.4f interior %.4f", r.st.agree_fraction, r.st.interior_agree_fraction);
  unsigned bg = 0;
  for (size_t k = 0; k < 96 * 96; k++)
    bg += r.raster[k] == 0;
  GT_CHECK(bg == 0, "%u background pixels inside a sphere", bg);
  run_free(&r);
}

/* 20 x 20 spheres: ids above 255 use more than one byte of the colour. */
static void many_ids(void) {
  static char text[40000];
  size_t n = (size_t)snprintf(text, sizeof text,
                              "v\nfrom 0 -40 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\n"
                              "resolution 8 8\nf 1 1 1 1 0 1 0 1\n");
  for (int a = 0; a < 20; a++)
    for (int b = 0; b < 20; b++)
      n += (size_t)snprintf(text + n, sizeof text - n, "s %g 0 %g 0.6\n", (a - 9.5) * 1.4,
                            (b - 9.5) * 1.4);
  run r;
  render_both("many", text, 160, 160, &r);
  GT_CHECK(r.ok, "render failed");
  GT_CHECK(r.st.agree_fraction >= 0.99, "agree %.4f", r.st.agree_fraction);
  uint32_t top = 0;
  for (size_t k = 0; k < 160 * 160; k++)
    if (r.raster[k] > top)
      top = r.raster[k];
  GT_CHECK(top == 400, "highest id + 1 seen: %u", top);
  run_free(&r);
}

/* Open cones: a cylinder side-on, a pointed cone seen down its axis
 * through its open base (its inside shows), a flat cone (annulus-like, h
 * 0.2, radii 1.2 and 0.4) face-on, whose hole shows the background. */
static void cones(void) {
  run r;
  render_both("cones",
              "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n"
              "f 1 1 1 1 0 1 0 1\nc 0 0 -2 1 0 0 2 1\nc 3 -1 0 0.8 3 1 0 0\n"
              "c -3 0 0 1.2 -3 0.2 0 0.4\n",
              128, 96, &r);
  GT_CHECK(r.ok, "render failed");
  GT_CHECK(r.st.agree_fraction >= 0.99 && r.st.interior_agree_fraction == 1.0,
           "agree %.4f interior %.4f", r.st.agree_fraction, r.st.interior_agree_fraction);
  /* x = tan(20 deg) * 10 at the image's edge: pixel 64 + 64 x / 3.64 */
  static const struct {
    unsigned i, j;
    uint32_t id;
  } want[] = {{64, 48, 1}, {117, 48, 2}, {11, 48, 0}, {25, 48, 3}, {64, 5, 0}};
  for (unsigned k = 0; k < sizeof want / sizeof want[0]; k++) {
    size_t at = want[k].j * 128 + want[k].i;
    GT_CHECK(r.raster[at] == want[k].id && r.traced[at] == want[k].id,
             "pixel (%u, %u): raster %u, traced %u, want %u", want[k].i, want[k].j, r.raster[at],
             r.traced[at], want[k].id);
  }
  run_free(&r);
}

/* The shaded preview: background where nothing is, lit colour elsewhere. */
static void shaded(void) {
  run r;
  render_both("shaded",
              "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n"
              "b 0 0 1\nl 0 -10 0\nf 1 0 0 1 0 1 0 1\ns 0 0 0 2\n",
              32, 32, &r);
  GT_CHECK(r.ok, "render failed");
  uint8_t rgb[32 * 32 * 3];
  char err[256];
  GT_CHECK(gt_preview_render(&r.m, GT_PREVIEW_SHADED, rgb, NULL, err, sizeof err) == 0, "%s", err);
  const uint8_t *corner = rgb, *centre = &rgb[(16 * 32 + 16) * 3];
  GT_CHECK(corner[0] == 0 && corner[1] == 0 && corner[2] == 255, "corner %u %u %u", corner[0],
           corner[1], corner[2]);
  GT_CHECK(centre[0] > 200 && centre[1] == 0 && centre[2] == 0, "centre %u %u %u", centre[0],
           centre[1], centre[2]);
  run_free(&r);
}

int main(void) {
  if (!mkdtemp(dir)) {
    printf("FAIL test_preview: cannot create a temporary directory\n");
    return 1;
  }
  GT_RUN(compare_counts);
  GT_RUN(segments_rule);
  GT_RUN(single_sphere);
  GT_RUN(concave_polygons);
  GT_RUN(eye_inside);
  GT_RUN(many_ids);
  GT_RUN(cones);
  GT_RUN(shaded);
  char cmd[512];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0)
    printf("  could not remove %s\n", dir);
  GT_TEST_EXIT();
}
