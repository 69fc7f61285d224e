/*
 * test_plot.c - the raster plotting library (host/gt_plot.h), pixel by
 * pixel: exact lines, their 8-connectivity and direction independence;
 * clipping (a small canvas equals the crop of a larger one; far-away or
 * non-finite input touches nothing, guard bytes around the pixels stay
 * intact; far end points keep the line in place); the 5x7 font and text
 * width; centred markers; the colour map's luminance order; heatmap cell
 * colours against node values, square and cubic; a log-log figure's decade
 * spacing, whole-decade padding, and skipping of values <= 0.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gt_plot.h"
#include "gt_test.h"

#define BG 0x102030u
#define FG 0xF0E0D0u

static long luma(uint32_t c) {
  return 2126L * (long)(c >> 16 & 255) + 7152L * (long)(c >> 8 & 255) + 722L * (long)(c & 255);
}

/* Pixels that differ from bg, with their bounding box. */
static long changed(const gt_canvas *c, uint32_t bg, int *x0, int *y0, int *x1, int *y1) {
  long n = 0;
  int ax = INT_MAX, ay = INT_MAX, bx = INT_MIN, by = INT_MIN;
  for (int y = 0; y < (int)c->h; y++)
    for (int x = 0; x < (int)c->w; x++)
      if (gt_get_pixel(c, x, y) != bg) {
        n++;
        ax = x < ax ? x : ax;
        ay = y < ay ? y : ay;
        bx = x > bx ? x : bx;
        by = y > by ? y : by;
      }
  if (x0)
    *x0 = ax;
  if (y0)
    *y0 = ay;
  if (x1)
    *x1 = bx;
  if (y1)
    *y1 = by;
  return n;
}

/* A canvas whose pixels sit between guard bytes. */
#define GUARD 256
#define GUARD_BYTE 0x5A
typedef struct {
  gt_canvas c;
  uint8_t *block;
  size_t bytes;
} guarded;

static int guarded_init(guarded *g, unsigned w, unsigned h, uint32_t bg) {
  g->bytes = (size_t)w * h * 3;
  g->block = malloc(g->bytes + 2 * GUARD);
  if (!g->block)
    return -1;
  memset(g->block, GUARD_BYTE, g->bytes + 2 * GUARD);
  g->c.w = w;
  g->c.h = h;
  g->c.rgb = g->block + GUARD;
  gt_canvas_fill(&g->c, bg);
  return 0;
}

static int guards_intact(const guarded *g) {
  for (size_t i = 0; i < GUARD; i++)
    if (g->block[i] != GUARD_BYTE || g->block[GUARD + g->bytes + i] != GUARD_BYTE)
      return 0;
  return 1;
}

static int same_pixels(const gt_canvas *a, const gt_canvas *b) {
  return a->w == b->w && a->h == b->h && memcmp(a->rgb, b->rgb, (size_t)a->w * a->h * 3) == 0;
}

/* ---- canvas ---- */

static void test_canvas_init_free(void) {
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 7, 5, BG) == 0, "init failed");
  GT_CHECK(c.w == 7 && c.h == 5 && c.rgb, "fields");
  GT_CHECK(changed(&c, BG, NULL, NULL, NULL, NULL) == 0, "not filled with bg");
  GT_CHECK(c.rgb[0] == 0x10 && c.rgb[1] == 0x20 && c.rgb[2] == 0x30, "byte order is not R, G, B");
  GT_CHECK(gt_get_pixel(&c, -1, 0) == GT_NO_PIXEL && gt_get_pixel(&c, 7, 0) == GT_NO_PIXEL &&
               gt_get_pixel(&c, 0, 5) == GT_NO_PIXEL,
           "outside reads");
  gt_put_pixel(&c, 7, 0, FG);
  gt_put_pixel(&c, -1, 4, FG);
  GT_CHECK(changed(&c, BG, NULL, NULL, NULL, NULL) == 0, "put outside wrote");
  gt_put_pixel(&c, 6, 4, FG);
  GT_CHECK(gt_get_pixel(&c, 6, 4) == FG && c.rgb[(4 * 7 + 6) * 3] == 0xF0, "put/get");
  gt_canvas_free(&c);
  GT_CHECK(c.rgb == NULL && c.w == 0 && c.h == 0, "free did not reset");
  gt_canvas_free(&c);
  GT_CHECK(gt_canvas_init(&c, 0, 5, BG) == -1 && c.rgb == NULL, "zero width accepted");
  GT_CHECK(gt_canvas_init(&c, GT_CANVAS_MAX + 1, 1, BG) == -1 && c.rgb == NULL, "too wide");
  /* drawing on an empty canvas is a no-op */
  gt_draw_line(&c, 0, 0, 5, 5, FG, 1);
  gt_fill_rect(&c, 0, 0, 5, 5, FG);
  gt_draw_text(&c, 0, 0, "x", FG, 1);
  gt_draw_marker(&c, 1, 1, GT_MARK_SQUARE, 5, FG);
}

/* ---- lines ---- */

static void test_hline_exact(void) {
  gt_canvas c, d;
  GT_CHECK(gt_canvas_init(&c, 20, 12, BG) == 0 && gt_canvas_init(&d, 20, 12, BG) == 0, "init");
  gt_draw_line(&c, 2, 5, 10, 5, FG, 1);
  for (int y = 0; y < 12; y++)
    for (int x = 0; x < 20; x++) {
      uint32_t want = (y == 5 && x >= 2 && x <= 10) ? FG : BG;
      GT_CHECK(gt_get_pixel(&c, x, y) == want, "pixel (%d,%d)", x, y);
    }
  gt_draw_line(&d, 10, 5, 2, 5, FG, 1);
  GT_CHECK(same_pixels(&c, &d), "reversed line differs");
  gt_canvas_fill(&d, BG);
  gt_draw_line(&d, 1.6, 4.6, 10.4, 5.4, FG, 1); /* rounds to the same end pixels */
  GT_CHECK(same_pixels(&c, &d), "end points are not rounded to the nearest pixel");
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 2, 5, 10, 5, FG, 3);
  int x0, y0, x1, y1;
  GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == 9 * 3, "thickness 3 count");
  GT_CHECK(x0 == 2 && x1 == 10 && y0 == 4 && y1 == 6, "thickness 3 box %d,%d..%d,%d", x0, y0, x1,
           y1);
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 2, 5, 10, 5, FG, 2);
  GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == 18 && y0 == 5 && y1 == 6, "thickness 2");
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 3, 1, 3, 8, FG, 1);
  GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == 8 && x0 == 3 && x1 == 3 && y0 == 1 && y1 == 8,
           "vertical line");
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 3, 1, 3, 8, FG, 3);
  GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == 24 && x0 == 2 && x1 == 4, "thick vertical");
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 4, 4, 4, 4, FG, 1);
  GT_CHECK(changed(&c, BG, &x0, &y0, NULL, NULL) == 1 && x0 == 4 && y0 == 4, "zero-length line");
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

static void test_lines_connected(void) {
  enum { W = 64, H = 48 };
  gt_canvas c, d;
  static unsigned char seen[H][W];
  GT_CHECK(gt_canvas_init(&c, W, H, BG) == 0 && gt_canvas_init(&d, W, H, BG) == 0, "init");
  for (int iter = 0; iter < 500; iter++) {
    double ax = gt_test_uniform(0, W - 1), ay = gt_test_uniform(0, H - 1);
    double bx = gt_test_uniform(0, W - 1), by = gt_test_uniform(0, H - 1);
    if (iter == 0)
      ax = 0, ay = 0, bx = W - 1, by = H - 1; /* corner to corner */
    if (iter == 1)
      ax = 5, ay = 40, bx = 45, by = 0; /* exact 45 degrees */
    int ix = (int)floor(ax + 0.5), iy = (int)floor(ay + 0.5);
    int jx = (int)floor(bx + 0.5), jy = (int)floor(by + 0.5);
    gt_canvas_fill(&c, BG);
    gt_draw_line(&c, ax, ay, bx, by, FG, 1);
    int adx = abs(jx - ix), ady = abs(jy - iy);
    long n = changed(&c, BG, NULL, NULL, NULL, NULL);
    GT_CHECK(n == (adx > ady ? adx : ady) + 1, "line %d: %ld pixels, want %d", iter, n,
             (adx > ady ? adx : ady) + 1);
    GT_CHECK(gt_get_pixel(&c, ix, iy) == FG && gt_get_pixel(&c, jx, jy) == FG,
             "line %d: end pixel missing", iter);
    /* flood fill from the start over set pixels, 8-connected */
    memset(seen, 0, sizeof seen);
    int stack[W * H][2], sp = 0;
    long reached = 0;
    stack[sp][0] = ix, stack[sp][1] = iy, sp++;
    seen[iy][ix] = 1;
    while (sp > 0) {
      sp--;
      int x = stack[sp][0], y = stack[sp][1];
      reached++;
      for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
          int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= W || v >= H || seen[v][u] || gt_get_pixel(&c, u, v) != FG)
            continue;
          seen[v][u] = 1;
          stack[sp][0] = u, stack[sp][1] = v, sp++;
        }
    }
    GT_CHECK(reached == n && seen[jy][jx], "line %d is not 8-connected from end to end", iter);
    /* one pixel per step along the major axis: it is a thin line */
    for (int i = 0; i <= (adx > ady ? adx : ady); i++) {
      int cnt = 0;
      for (int j = 0; j < (adx >= ady ? H : W); j++)
        if (adx >= ady ? gt_get_pixel(&c, (ix < jx ? ix : jx) + i, j) == FG
                       : gt_get_pixel(&c, j, (iy < jy ? iy : jy) + i) == FG)
          cnt++;
      GT_CHECK(cnt == 1, "line %d: %d pixels at step %d", iter, cnt, i);
    }
    /* and it is the nearest pixel to the ideal line between the end pixels */
    for (int y = 0; y < H; y++)
      for (int x = 0; x < W; x++) {
        if (gt_get_pixel(&c, x, y) != FG || (ix == jx && iy == jy))
          continue;
        double off = adx >= ady ? y - (iy + (double)(x - ix) * (jy - iy) / (jx - ix))
                                : x - (ix + (double)(y - iy) * (jx - ix) / (jy - iy));
        GT_CHECK(fabs(off) <= 0.5 + 1e-9, "line %d: pixel (%d,%d) is %g off the line", iter, x, y,
                 off);
      }
    gt_canvas_fill(&d, BG);
    gt_draw_line(&d, bx, by, ax, ay, FG, 1);
    GT_CHECK(same_pixels(&c, &d), "line %d depends on its direction", iter);
  }
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

/* Drawing on a small canvas must give exactly the crop of a large one. */
static void test_clip_equals_crop(void) {
  enum { S = 60, OFF = 80, B = 220 };
  guarded small;
  gt_canvas big, crop;
  GT_CHECK(guarded_init(&small, S, S, BG) == 0 && gt_canvas_init(&big, B, B, BG) == 0 &&
               gt_canvas_init(&crop, S, S, BG) == 0,
           "init");
  for (int iter = 0; iter < 400; iter++) {
    gt_canvas_fill(&small.c, BG);
    gt_canvas_fill(&big, BG);
    int kind = iter % 5;
    uint32_t col = 0x010203u * (uint32_t)(iter % 80 + 1);
    if (kind == 0 || kind == 1) {
      double ax = gt_test_uniform(-70, 130), ay = gt_test_uniform(-70, 130);
      double bx = gt_test_uniform(-70, 130), by = gt_test_uniform(-70, 130);
      int t = 1 + iter % 5;
      gt_draw_line(&small.c, ax, ay, bx, by, col, t);
      gt_draw_line(&big, ax + OFF, ay + OFF, bx + OFF, by + OFF, col, t);
    } else if (kind == 2) {
      double x = gt_test_uniform(-30, 90), y = gt_test_uniform(-30, 90);
      int shape = GT_MARK_CIRCLE + iter % 6, size = 1 + iter % 41;
      gt_draw_marker(&small.c, x, y, shape, size, col);
      gt_draw_marker(&big, x + OFF, y + OFF, shape, size, col);
    } else if (kind == 3) {
      int x = (int)gt_test_uniform(-70, 70), y = (int)gt_test_uniform(-30, 70);
      int sc = 1 + iter % 4;
      const char *s = iter % 2 ? "Clip 8 {x}" : "T_P ~ N^-1";
      if (iter % 3 == 0) {
        gt_draw_text_up(&small.c, x, y, s, col, sc);
        gt_draw_text_up(&big, x + OFF, y + OFF, s, col, sc);
      } else {
        gt_draw_text(&small.c, x, y, s, col, sc);
        gt_draw_text(&big, x + OFF, y + OFF, s, col, sc);
      }
    } else {
      int x = (int)gt_test_uniform(-70, 70), y = (int)gt_test_uniform(-70, 70);
      int w = (int)gt_test_uniform(-5, 80), h = (int)gt_test_uniform(-5, 80);
      if (iter % 2) {
        gt_fill_rect(&small.c, x, y, w, h, col);
        gt_fill_rect(&big, x + OFF, y + OFF, w, h, col);
      } else {
        gt_draw_rect(&small.c, x, y, w, h, col);
        gt_draw_rect(&big, x + OFF, y + OFF, w, h, col);
      }
    }
    for (int y = 0; y < S; y++)
      memcpy(crop.rgb + (size_t)y * S * 3, big.rgb + ((size_t)(y + OFF) * B + OFF) * 3, S * 3);
    GT_CHECK(same_pixels(&small.c, &crop), "case %d (kind %d): clipped drawing differs", iter,
             kind);
    GT_CHECK(guards_intact(&small), "case %d wrote outside the canvas", iter);
  }
  free(small.block);
  gt_canvas_free(&big);
  gt_canvas_free(&crop);
}

static void test_far_outside_untouched(void) {
  enum { W = 40, H = 30 };
  guarded g;
  GT_CHECK(guarded_init(&g, W, H, BG) == 0, "init");
  gt_canvas *c = &g.c;
  const double far[][4] = {
      {-1e9, 5, -5e8, 20},                    /* left of the canvas */
      {1e300, 1e300, 1e300, -1e300},          /* x = 1e300 */
      {-1e15, 100, 1e15, 100},                /* a horizontal line below */
      {-1e12, -1e12 + 100, 1e12, 1e12 + 100}, /* y = x + 100 passes below-left */
      {-DBL_MAX, -DBL_MAX, DBL_MAX, -DBL_MAX},
      {-DBL_MAX, -DBL_MAX, -DBL_MAX, DBL_MAX},
      {DBL_MAX, DBL_MAX, -DBL_MAX, DBL_MAX},
      {-DBL_MAX, 1e6, DBL_MAX, 1e6 + 1},
      {-1e300, -50, 1e300, -51},
      {NAN, 0, 10, 10},
      {0, 0, INFINITY, 10},
      {-INFINITY, 5, 5, 5},
      {-40, -100, -40, 100}, /* thick, just left of the canvas */
      {-1e200, -1e200, -1e200 + 1e190, -1e200},
  };
  for (size_t i = 0; i < sizeof far / sizeof far[0]; i++)
    for (int t = 1; t <= 64; t *= 4)
      gt_draw_line(c, far[i][0], far[i][1], far[i][2], far[i][3], FG, t);
  gt_draw_line(c, -40, -100, -40, 100, FG, 1000); /* thickness capped at 64: x -71..-8 */
  gt_fill_rect(c, INT_MIN, INT_MIN, INT_MAX, INT_MAX, FG);
  gt_fill_rect(c, INT_MAX, 0, INT_MAX, 10, FG);
  gt_fill_rect(c, -5, -5, 5, 50, FG);
  gt_fill_rect(c, 0, 0, 0, 10, FG);
  gt_fill_rect(c, 0, 0, -3, 10, FG);
  gt_fill_rect(c, W, 0, 10, 10, FG);
  gt_draw_rect(c, INT_MIN, INT_MIN, INT_MAX, INT_MAX, FG);
  gt_draw_rect(c, -10, -10, 5, 100, FG);
  gt_draw_text(c, INT_MAX - 3, 0, "hello", FG, 3);
  gt_draw_text(c, INT_MIN, 0, "a long string that ends far to the left", FG, 64);
  gt_draw_text(c, -gt_text_width("abc", 2), 5, "abc", FG, 2);
  gt_draw_text(c, 0, -gt_text_height(2), "abc", FG, 2);
  gt_draw_text(c, 0, H, "abc", FG, 2);
  gt_draw_text(c, W + 1, 3, "abc", FG, 1);
  gt_draw_text_up(c, -gt_text_height(2), 0, "abc", FG, 2);
  gt_draw_text_up(c, 0, -gt_text_width("abc", 2), "abc", FG, 2);
  gt_draw_text_up(c, 0, INT_MIN, "abc", FG, 2);
  gt_draw_text_up(c, INT_MAX - 5, 0, "abc", FG, 64);
  gt_draw_text(c, 0, 0, NULL, FG, 1);
  for (int shape = GT_MARK_CIRCLE; shape <= GT_MARK_PLUS; shape++) {
    gt_draw_marker(c, 1e300, 5, shape, 9, FG);
    gt_draw_marker(c, -1e300, -1e300, shape, 9, FG);
    gt_draw_marker(c, NAN, 5, shape, 9, FG);
    gt_draw_marker(c, 5, INFINITY, shape, 9, FG);
    gt_draw_marker(c, -6, 10, shape, 11, FG); /* covers x -11..-1 */
    gt_draw_marker(c, W + 5, 10, shape, 11, FG);
    gt_draw_marker(c, 10, -6.4, shape, 11, FG);
    gt_draw_marker(c, 1e9, 1e9, shape, INT_MAX, FG);
  }
  gt_draw_marker(c, 10, 10, GT_MARK_NONE, 9, FG);
  gt_draw_marker(c, 10, 10, 999, 9, FG);
  GT_CHECK(changed(c, BG, NULL, NULL, NULL, NULL) == 0, "something outside reached the canvas");
  GT_CHECK(guards_intact(&g), "guard bytes overwritten");

  /* partly inside: a diagonal with ends at +-1e300 is exactly x = y */
  gt_draw_line(c, -1e300, -1e300, 1e300, 1e300, FG, 1);
  GT_CHECK(changed(c, BG, NULL, NULL, NULL, NULL) == H, "far diagonal: %ld pixels",
           changed(c, BG, NULL, NULL, NULL, NULL));
  for (int i = 0; i < H; i++)
    GT_CHECK(gt_get_pixel(c, i, i) == FG, "far diagonal misses (%d,%d)", i, i);
  gt_draw_line(c, -DBL_MAX, 7, DBL_MAX, 7, FG, 64);
  gt_draw_marker(c, 20, 15, GT_MARK_CIRCLE, INT_MAX, FG);
  GT_CHECK(changed(c, BG, NULL, NULL, NULL, NULL) == W * H, "huge marker does not cover all");
  GT_CHECK(guards_intact(&g), "guard bytes overwritten");
  free(g.block);
}

/* End points far outside (beyond the exact range) keep the line in place:
 * each column gets the pixel nearest the true line. */
static void test_far_line_accuracy(void) {
  enum { W = 50, H = 40 };
  gt_canvas c, d;
  GT_CHECK(gt_canvas_init(&c, W, H, BG) == 0 && gt_canvas_init(&d, W, H, BG) == 0, "init");
  for (int iter = 0; iter < 300; iter++) {
    double cx = gt_test_uniform(5, W - 5), cy = gt_test_uniform(5, H - 5);
    cx = floor(cx * 64) / 64; /* exact in binary, so the ends below are exact too */
    cy = floor(cy * 64) / 64;
    int dx = 1 + (int)(gt_test_rand64() % 15), dy = (int)(gt_test_rand64() % (unsigned)dx);
    if (gt_test_rand64() & 1)
      dy = -dy;
    int k = 29 + iter % 14; /* ends up to 15 * 2^42 px away, still exact */
    double sc = ldexp(1.0, k);
    int swap = iter & 2; /* half of them steep (y-major) */
    double ux = swap ? dy : dx, uy = swap ? dx : dy;
    gt_canvas_fill(&c, BG);
    gt_draw_line(&c, cx - ux * sc, cy - uy * sc, cx + ux * sc, cy + uy * sc, FG, 1);
    long n = changed(&c, BG, NULL, NULL, NULL, NULL);
    GT_CHECK(n > 0, "far line %d drew nothing", iter);
    for (int i = 0; i < (swap ? H : W); i++) {
      double m = swap ? cx + (i - cy) * ux / uy : cy + (i - cx) * uy / ux;
      double f = m - floor(m);
      int cnt = 0, at = -1;
      for (int j = 0; j < (swap ? W : H); j++)
        if ((swap ? gt_get_pixel(&c, j, i) : gt_get_pixel(&c, i, j)) == FG)
          cnt++, at = j;
      if (m < 0.0 || m > (swap ? W : H) - 1.0 || fabs(f - 0.5) < 1e-3)
        continue;
      GT_CHECK(cnt == 1 && at == (int)floor(m + 0.5), "far line %d step %d: %d px at %d, want %g",
               iter, i, cnt, at, m);
    }
    gt_canvas_fill(&d, BG);
    gt_draw_line(&d, cx + ux * sc, cy + uy * sc, cx - ux * sc, cy - uy * sc, FG, 1);
    GT_CHECK(same_pixels(&c, &d), "far line %d depends on its direction", iter);
  }
  /* one end inside, one far: starts exactly at the near end's pixel */
  gt_canvas_fill(&c, BG);
  gt_draw_line(&c, 10.2, 20.4, 10.2 + ldexp(1.0, 40), 20.4, FG, 1);
  int x0, y0, x1, y1;
  GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == W - 10 && x0 == 10 && x1 == W - 1 && y0 == 20 &&
               y1 == 20,
           "half-far line");
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

/* ---- text ---- */

static void test_text_box_and_width(void) {
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 80, 60, BG) == 0, "init");
  for (int sc = 1; sc <= 4; sc++) {
    gt_canvas_fill(&c, BG);
    gt_draw_text(&c, 3, 4, "8", FG, sc);
    int x0, y0, x1, y1;
    long n = changed(&c, BG, &x0, &y0, &x1, &y1);
    GT_CHECK(n > 0, "'8' drew nothing");
    /* inside its 5x7 box, and touching all four sides of it */
    GT_CHECK(x0 == 3 && y0 == 4 && x1 == 3 + 5 * sc - 1 && y1 == 4 + 7 * sc - 1,
             "scale %d: '8' box %d,%d..%d,%d", sc, x0, y0, x1, y1);
    GT_CHECK(n % (sc * sc) == 0, "scale %d: pixels are not scale x scale blocks", sc);
    GT_CHECK(gt_text_width("8", sc) == 5 * sc && gt_text_height(sc) == 7 * sc, "8 width");
    GT_CHECK(gt_text_width("88", sc) == 11 * sc, "88 width");
    GT_CHECK(gt_text_width("1e3", sc) == 17 * sc, "1e3 width");
    GT_CHECK(gt_text_width("", sc) == 0 && gt_text_width(NULL, sc) == 0, "empty width");
    /* the second glyph starts one advance (6 * scale) later */
    gt_canvas_fill(&c, BG);
    gt_draw_text(&c, 3, 4, "88", FG, sc);
    GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == 2 * n && x1 == 3 + gt_text_width("88", sc) - 1,
             "scale %d: '88'", sc);
    for (int y = 0; y < 60; y++)
      for (int dx = 0; dx < 5 * sc; dx++)
        GT_CHECK(gt_get_pixel(&c, 3 + dx, y) == gt_get_pixel(&c, 3 + 6 * sc + dx, y),
                 "glyphs of '88' differ");
    for (int y = 0; y < 60; y++)
      for (int dx = 0; dx < sc; dx++)
        GT_CHECK(gt_get_pixel(&c, 3 + 5 * sc + dx, y) == BG, "gap column set");
    /* turned text: the same pixels, rotated anticlockwise */
    gt_canvas_fill(&c, BG);
    gt_draw_text_up(&c, 3, 4, "8", FG, sc);
    GT_CHECK(changed(&c, BG, &x0, &y0, &x1, &y1) == n && x0 == 3 && y0 == 4 &&
                 x1 == 3 + 7 * sc - 1 && y1 == 4 + 5 * sc - 1,
             "scale %d: turned '8' box %d,%d..%d,%d", sc, x0, y0, x1, y1);
  }
  GT_CHECK(gt_text_width("x", 0) == 5 && gt_text_width("x", -3) == 5, "scale < 1 is not 1");
  /* "Ab" turned: its first glyph is at the bottom */
  gt_canvas c2;
  GT_CHECK(gt_canvas_init(&c2, 80, 60, BG) == 0, "init");
  gt_canvas_fill(&c, BG);
  gt_draw_text(&c, 0, 0, "Ab", FG, 1);
  gt_draw_text_up(&c2, 0, 0, "Ab", FG, 1);
  int w = gt_text_width("Ab", 1);
  for (int u = 0; u < w; u++)
    for (int v = 0; v < 7; v++)
      GT_CHECK(gt_get_pixel(&c, u, v) == gt_get_pixel(&c2, v, w - 1 - u), "turn at %d,%d", u, v);
  gt_canvas_free(&c);
  gt_canvas_free(&c2);
}

static void test_every_glyph(void) {
  gt_canvas c;
  static uint8_t bits[95][7];
  GT_CHECK(gt_canvas_init(&c, 20, 20, BG) == 0, "init");
  for (int ch = 32; ch <= 126; ch++) {
    char s[2] = {(char)ch, 0};
    gt_canvas_fill(&c, BG);
    gt_draw_text(&c, 5, 6, s, FG, 1);
    int x0, y0, x1, y1;
    long n = changed(&c, BG, &x0, &y0, &x1, &y1);
    if (ch == ' ') {
      GT_CHECK(n == 0, "space is not blank");
    } else {
      GT_CHECK(n > 0, "no glyph for '%c'", ch);
      GT_CHECK(x0 >= 5 && y0 >= 6 && x1 <= 9 && y1 <= 12, "'%c' leaves its 5x7 box", ch);
    }
    for (int r = 0; r < 7; r++) {
      bits[ch - 32][r] = 0;
      for (int col = 0; col < 5; col++)
        if (gt_get_pixel(&c, 5 + col, 6 + r) == FG)
          bits[ch - 32][r] |= (uint8_t)(1u << (4 - col));
    }
    for (int prev = 32; prev < ch; prev++)
      GT_CHECK(memcmp(bits[prev - 32], bits[ch - 32], 7) != 0, "'%c' and '%c' look the same", prev,
               ch);
  }
  /* glyphs that are mirror-symmetric in any 5x7 design are so here */
  for (const char *p = "8AHIMOTUVWXY-+=*^|!\""; *p; p++)
    for (int r = 0; r < 7; r++) {
      unsigned b = bits[*p - 32][r], m = 0;
      for (int col = 0; col < 5; col++)
        m |= (b >> col & 1u) << (4 - col);
      GT_CHECK(m == b, "'%c' is not symmetric in row %d", *p, r);
    }
  /* other bytes draw as '?', one cell each */
  gt_canvas_fill(&c, BG);
  gt_draw_text(&c, 5, 6, "\t", FG, 1);
  for (int r = 0; r < 7; r++)
    for (int col = 0; col < 5; col++)
      GT_CHECK((gt_get_pixel(&c, 5 + col, 6 + r) == FG) == ((bits['?' - 32][r] >> (4 - col)) & 1),
               "tab is not drawn as '?'");
  GT_CHECK(gt_text_width("\t\x80", 1) == 11, "width of other bytes");
  gt_canvas_free(&c);
}

/* ---- markers ---- */

static void test_markers_centred(void) {
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 41, 41, BG) == 0, "init");
  for (int shape = GT_MARK_CIRCLE; shape <= GT_MARK_PLUS; shape++)
    for (int size = 1; size <= 17; size++) {
      static const double at[][2] = {{20, 20}, {20.4, 19.6}, {19.5, 20.49}};
      for (int a = 0; a < 3; a++) {
        gt_canvas_fill(&c, BG);
        gt_draw_marker(&c, at[a][0], at[a][1], shape, size, FG);
        int x0, y0, x1, y1, half = size < 2 ? 0 : size / 2;
        long n = changed(&c, BG, &x0, &y0, &x1, &y1);
        GT_CHECK(n > 0, "shape %d size %d drew nothing", shape, size);
        GT_CHECK(x0 == 20 - half && x1 == 20 + half && y0 == 20 - half && y1 == 20 + half,
                 "shape %d size %d at (%g,%g): box %d,%d..%d,%d", shape, size, at[a][0], at[a][1],
                 x0, y0, x1, y1);
        GT_CHECK(gt_get_pixel(&c, 20, 20) == FG, "centre pixel not set");
        /* mirror-symmetric left-right (all shapes), and up-down except the triangle */
        for (int y = y0; y <= y1; y++)
          for (int x = x0; x <= x1; x++) {
            GT_CHECK(gt_get_pixel(&c, x, y) == gt_get_pixel(&c, 40 - x, y),
                     "shape %d size %d not symmetric", shape, size);
            if (shape != GT_MARK_TRIANGLE)
              GT_CHECK(gt_get_pixel(&c, x, y) == gt_get_pixel(&c, x, 40 - y),
                       "shape %d size %d not symmetric", shape, size);
          }
        if (shape == GT_MARK_SQUARE)
          GT_CHECK(n == (2 * half + 1) * (2 * half + 1), "square not filled");
        if (shape == GT_MARK_TRIANGLE) { /* apex: one pixel on top; full base */
          int top = 0, base = 0;
          for (int x = x0; x <= x1; x++)
            top += gt_get_pixel(&c, x, y0) == FG, base += gt_get_pixel(&c, x, y1) == FG;
          GT_CHECK(top == 1 && base == 2 * half + 1, "triangle size %d: top %d, base %d", size, top,
                   base);
        }
      }
    }
  /* the shapes differ from one another */
  static uint8_t img[GT_MARK_PLUS + 1][11 * 11];
  for (int shape = GT_MARK_CIRCLE; shape <= GT_MARK_PLUS; shape++) {
    gt_canvas_fill(&c, BG);
    gt_draw_marker(&c, 20, 20, shape, 11, FG);
    for (int i = 0; i < 121; i++)
      img[shape][i] = gt_get_pixel(&c, 15 + i % 11, 15 + i / 11) == FG;
    for (int o = GT_MARK_CIRCLE; o < shape; o++)
      GT_CHECK(memcmp(img[o], img[shape], 121) != 0, "shapes %d and %d are the same", o, shape);
  }
  gt_canvas_free(&c);
}

/* ---- colour map ---- */

static void test_colormap(void) {
  uint32_t lo = gt_colormap(0.0), hi = gt_colormap(1.0);
  GT_CHECK(gt_colormap(-1.0) == lo && gt_colormap(-INFINITY) == lo && gt_colormap(NAN) == lo,
           "below 0 / NaN not clamped");
  GT_CHECK(gt_colormap(2.0) == hi && gt_colormap(INFINITY) == hi, "above 1 not clamped");
  GT_CHECK(luma(lo) < 255L * 10000 * 15 / 100, "t = 0 is not dark");
  GT_CHECK(luma(hi) > 255L * 10000 * 80 / 100, "t = 1 is not bright");
  /* strictly increasing over all 256 levels, non-decreasing in between */
  long prev = -1;
  for (int k = 0; k <= 255; k++) {
    long l = luma(gt_colormap(k / 255.0));
    GT_CHECK(l > prev, "luminance falls at level %d", k);
    prev = l;
  }
  prev = -1;
  for (int i = 0; i <= 100000; i++) {
    long l = luma(gt_colormap(i / 100000.0));
    GT_CHECK(l >= prev, "luminance falls at t = %g", i / 100000.0);
    prev = l;
  }
  /* 0 and 1 are the ends: the darkest and brightest colours */
  for (int k = 1; k < 255; k++) {
    long l = luma(gt_colormap(k / 255.0));
    GT_CHECK(l > luma(lo) && l < luma(hi), "level %d beyond the ends", k);
  }
  /* a colour ramp, not grey: the middle is more saturated than the ends' mix */
  uint32_t mid = gt_colormap(0.5);
  int r = (int)(mid >> 16 & 255), g = (int)(mid >> 8 & 255), b = (int)(mid & 255);
  GT_CHECK(abs(r - g) > 30 || abs(g - b) > 30, "middle colour is grey");
}

/* ---- heatmap ---- */

static int cell_uniform(const gt_canvas *c, int px, int py, int side, uint32_t *col) {
  *col = gt_get_pixel(c, px, py);
  for (int y = py; y < py + side; y++)
    for (int x = px; x < px + side; x++)
      if (gt_get_pixel(c, x, y) != *col)
        return 0;
  return 1;
}

static void check_heatmap(unsigned nx, unsigned ny, unsigned nz, const gt_canvas *c,
                          const double *v) {
  gt_heatmap_layout L;
  GT_CHECK(gt_heatmap_layout_compute(c->w, c->h, nx, ny, nz, &L) == 0, "layout");
  GT_CHECK(L.cell >= 2, "cells of %d px", L.cell);
  unsigned n = nx * ny * (nz ? nz : 1);
  double vmin = v[0], vmax = v[0];
  for (unsigned i = 1; i < n; i++)
    vmin = v[i] < vmin ? v[i] : vmin, vmax = v[i] > vmax ? v[i] : vmax;
  long prev = -1;
  for (unsigned i = 0; i < n; i++) {
    unsigned x = i % nx, y = i / nx % ny, z = i / nx / ny;
    int px, py, side;
    gt_heatmap_cell_rect(&L, x, y, z, &px, &py, &side);
    GT_CHECK(side == L.cell && px >= 0 && py >= 0 && px + side <= (int)c->w &&
                 py + side <= (int)c->h,
             "cell %u outside the canvas", i);
    uint32_t col;
    GT_CHECK(cell_uniform(c, px, py, side, &col), "cell %u is not one colour", i);
    GT_CHECK(col == gt_colormap((v[i] - vmin) / (vmax - vmin)), "cell %u colour", i);
    /* cell centre sample: luminance grows with the value (the node index here) */
    long l = luma(gt_get_pixel(c, px + side / 2, py + side / 2));
    GT_CHECK(l > prev, "cell %u (value %g) not brighter than the one before", i, v[i]);
    prev = l;
    /* layout: x to the right, y upwards, slices in order */
    if (x > 0) {
      int qx, qy;
      gt_heatmap_cell_rect(&L, x - 1, y, z, &qx, &qy, NULL);
      GT_CHECK(qx + side == px && qy == py, "cells of a row are not adjacent");
    }
    if (y > 0) {
      int qx, qy;
      gt_heatmap_cell_rect(&L, x, y - 1, z, &qx, &qy, NULL);
      GT_CHECK(qy == py + side && qx == px, "y does not grow upwards");
    }
  }
  /* slices do not overlap each other or the colour bar */
  for (unsigned z = 0; z < (nz ? nz : 1); z++) {
    int ax, ay, bx, by, side;
    gt_heatmap_cell_rect(&L, 0, ny - 1, z, &ax, &ay, &side);
    gt_heatmap_cell_rect(&L, nx - 1, 0, z, &bx, &by, NULL);
    GT_CHECK(bx + side < L.bar_x, "slice %u overlaps the colour bar", z);
    for (unsigned o = 0; o < z; o++) {
      int cx, cy, dx, dy;
      gt_heatmap_cell_rect(&L, 0, ny - 1, o, &cx, &cy, NULL);
      gt_heatmap_cell_rect(&L, nx - 1, 0, o, &dx, &dy, NULL);
      GT_CHECK(bx + side <= cx || dx + side <= ax || by + side <= cy || dy + side <= ay,
               "slices %u and %u overlap", o, z);
    }
  }
  /* the colour bar runs from the max colour at the top to the min at the bottom */
  GT_CHECK(gt_get_pixel(c, L.bar_x + L.bar_w / 2, L.bar_y) == gt_colormap(1.0), "bar top");
  GT_CHECK(gt_get_pixel(c, L.bar_x + L.bar_w / 2, L.bar_y + L.bar_h - 1) == gt_colormap(0.0),
           "bar bottom");
  GT_CHECK(L.bar_x + L.bar_w <= (int)c->w && L.bar_y + L.bar_h <= (int)c->h, "bar outside");
}

static void test_heatmap_square(void) {
  double v[6 * 4];
  for (int i = 0; i < 24; i++)
    v[i] = 100.0 + 3.0 * i;
  gt_canvas c = {0, 0, NULL};
  GT_CHECK(gt_heatmap(&c, v, 6, 4, 1, "load", "rays") == 0, "heatmap failed");
  unsigned w, h;
  GT_CHECK(gt_heatmap_size(6, 4, 1, &w, &h) == 0 && c.w == w && c.h == h,
           "canvas %ux%u, gt_heatmap_size says %ux%u", c.w, c.h, w, h);
  gt_heatmap_layout L;
  GT_CHECK(gt_heatmap_layout_compute(c.w, c.h, 6, 4, 1, &L) == 0 && L.cell == 480 / 6,
           "cell size %d", L.cell);
  check_heatmap(6, 4, 1, &c, v);
  if (gt_test_current_failed)
    return;
  /* deterministic, and nz = 0 means 1 */
  gt_canvas d = {0, 0, NULL};
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 0, "load", "rays") == 0 && same_pixels(&c, &d),
           "not deterministic");
  /* into an existing canvas, whatever it held */
  gt_canvas_fill(&d, 0x123456);
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, "load", "rays") == 0 && same_pixels(&c, &d),
           "redraw differs");
  gt_canvas_free(&d);
  /* a caller-chosen size */
  d.w = 300;
  d.h = 200;
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, NULL, NULL) == 0 && d.w == 300 && d.h == 200, "300x200");
  check_heatmap(6, 4, 1, &d, v);
  gt_canvas_free(&d);
  d.w = 30;
  d.h = 20;
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, NULL, NULL) == -1 && d.rgb == NULL, "too small accepted");
  /* equal values: all the middle colour; non-finite: no-data grey */
  double e[4] = {5, 5, NAN, 5};
  gt_canvas_free(&d);
  GT_CHECK(gt_heatmap(&d, e, 2, 2, 1, "flat", "v") == 0, "flat heatmap");
  GT_CHECK(gt_heatmap_layout_compute(d.w, d.h, 2, 2, 1, &L) == 0, "layout");
  for (unsigned i = 0; i < 4; i++) {
    int px, py, side;
    gt_heatmap_cell_rect(&L, i % 2, i / 2, 0, &px, &py, &side);
    GT_CHECK(gt_get_pixel(&d, px + side / 2, py + side / 2) ==
                 (i == 2 ? GT_HEATMAP_NODATA : gt_colormap(0.5)),
             "flat cell %u", i);
  }
  gt_canvas_free(&d);
  /* a title too wide for its letters is drawn smaller, not cut off */
  const char *longt = "a title of sixty characters, far too wide at the usual size";
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, longt, "rays") == 0 &&
               gt_heatmap_layout_compute(d.w, d.h, 6, 4, 1, &L) == 0,
           "long title");
  int tx0, ty0, tx1, ty1;
  gt_canvas band = d;
  band.h = (unsigned)L.grid_y - 2; /* the rows above the grid and its frame */
  GT_CHECK(changed(&band, 0xFFFFFF, &tx0, &ty0, &tx1, &ty1) > 0 && tx0 > 0 && tx1 < (int)d.w - 1 &&
               ty0 > 0,
           "title cut off: %d..%d of %u", tx0, tx1, d.w);
  gt_canvas_free(&d);
  GT_CHECK(gt_heatmap(&d, NULL, 2, 2, 1, NULL, NULL) == -1, "NULL values accepted");
  GT_CHECK(gt_heatmap(&d, e, 0, 2, 1, NULL, NULL) == -1, "nx = 0 accepted");
  GT_CHECK(gt_heatmap_size(100000, 1, 1, &w, &h) == -1, "huge array accepted");
  gt_canvas_free(&c);
}

static void test_heatmap_cubic(void) {
  static double v[5 * 3 * 6];
  for (int i = 0; i < 90; i++)
    v[i] = i;
  gt_canvas c = {0, 0, NULL};
  GT_CHECK(gt_heatmap(&c, v, 5, 3, 6, "cubic", "tests") == 0, "heatmap failed");
  gt_heatmap_layout L;
  GT_CHECK(gt_heatmap_layout_compute(c.w, c.h, 5, 3, 6, &L) == 0 && L.cols == 4 && L.rows == 2,
           "slice grid %dx%d", L.cols, L.rows);
  check_heatmap(5, 3, 6, &c, v);
  gt_canvas_free(&c);
  static double u[4 * 4 * 4];
  for (int i = 0; i < 64; i++)
    u[i] = i;
  GT_CHECK(gt_heatmap(&c, u, 4, 4, 4, "4x4x4", "load") == 0, "4x4x4 failed");
  GT_CHECK(gt_heatmap_layout_compute(c.w, c.h, 4, 4, 4, &L) == 0 && L.rows == 1 && L.cols == 4,
           "4 slices are not side by side");
  check_heatmap(4, 4, 4, &c, u);
  gt_canvas_free(&c);
}

/* ---- figures ---- */

static void test_figure_log_decades(void) {
  const double x[] = {1, 10, 100}, y[] = {3, 30, 300};
  gt_series s = {"pts", x, y, 3, 0xC02020, 0, GT_MARK_SQUARE, 0, 0};
  gt_figure f = {"T_P against N", "N", "T_P", 1, 1, &s, 1, 0, 0, 0, 0};
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 800, 600, 0) == 0, "init");
  GT_CHECK(gt_plot_figure(&c, &f) == 0, "plot failed");
  gt_figure_layout L;
  GT_CHECK(gt_figure_layout_compute(&c, &f, &L) == 0, "layout");
  GT_CHECK(L.logx && L.logy && L.x0 < L.x1 && L.y0 < L.y1 && L.x0 > 0 && L.y1 < 599, "area");
  /* padded to whole decades: x 1..100, y 1..1000 */
  GT_CHECK(L.xmin == 1.0 && L.xmax == 100.0 && L.ymin == 1.0 && L.ymax == 1000.0,
           "range %g..%g x %g..%g", L.xmin, L.xmax, L.ymin, L.ymax);
  double p1, q1, p10, q10, p100, q100;
  GT_CHECK(gt_plot_map(&L, 1, 3, &p1, &q1) == 0 && gt_plot_map(&L, 10, 30, &p10, &q10) == 0 &&
               gt_plot_map(&L, 100, 300, &p100, &q100) == 0,
           "map");
  double decade = (L.x1 - L.x0) / 2.0;
  GT_CHECK(fabs(p1 - L.x0) < 1e-9 && fabs(p10 - p1 - decade) < 1e-9 &&
               fabs(p100 - p10 - decade) < 1e-9 && fabs(p100 - L.x1) < 1e-9,
           "x = 10 is not one decade right of x = 1: %g %g %g", p1, p10, p100);
  double vdec = (L.y1 - L.y0) / 3.0;
  GT_CHECK(fabs(q1 - q10 - vdec) < 1e-9 && fabs(q10 - q100 - vdec) < 1e-9, "y decades");
  double py1;
  GT_CHECK(gt_plot_map(&L, 1, 1, NULL, &py1) == 0 && fabs(py1 - L.y1) < 1e-9, "y = 1 at bottom");
  /* a marker is drawn where the mapping says */
  const double *pp[3] = {&p1, &p10, &p100}, *qq[3] = {&q1, &q10, &q100};
  for (int i = 0; i < 3; i++) {
    int px = (int)floor(*pp[i] + 0.5), py = (int)floor(*qq[i] + 0.5);
    GT_CHECK(gt_get_pixel(&c, px, py) == 0xC02020 && gt_get_pixel(&c, px + 3, py - 3) == 0xC02020,
             "no marker at point %d (%d,%d)", i, px, py);
  }
  GT_CHECK(gt_plot_map(&L, 0, 1, &p1, NULL) == -1 && gt_plot_map(&L, 1, -2, NULL, NULL) == -1 &&
               gt_plot_map(&L, NAN, 1, NULL, NULL) == -1,
           "non-positive values mapped on log axes");
  /* deterministic, whatever the canvas held */
  gt_canvas d;
  GT_CHECK(gt_canvas_init(&d, 800, 600, 0x777777) == 0, "init");
  GT_CHECK(gt_plot_figure(&d, &f) == 0 && same_pixels(&c, &d), "not deterministic");
  /* a long title shrinks to fit */
  f.title = "T_P against N, eye distance 1, R = 65536 rays, and then some more";
  GT_CHECK(gt_plot_figure(&d, &f) == 0 && gt_figure_layout_compute(&d, &f, &L) == 0, "long title");
  gt_canvas band = d;
  band.h = (unsigned)L.y0 - (unsigned)L.font * 7; /* above the top y tick label */
  int tx0, ty0, tx1, ty1;
  GT_CHECK(changed(&band, 0xFFFFFF, &tx0, &ty0, &tx1, &ty1) > 0 && tx0 > 0 && tx1 < 799,
           "figure title cut off: %d..%d", tx0, tx1);
  f.title = "T_P against N";
  /* the frame of the plot area is drawn on its bounds */
  GT_CHECK(gt_get_pixel(&c, L.x0, (L.y0 + L.y1) / 2) == 0 && gt_get_pixel(&c, L.x1, L.y0 + 3) == 0,
           "frame");
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

static void test_figure_log_skips_nonpositive(void) {
  const double xa[] = {0, 10, -5, 100, 1000}, ya[] = {5, 10, 20, 0, 50};
  const double xb[] = {10, 1000}, yb[] = {10, 50};
  gt_series sa = {"a", xa, ya, 5, 0x2050C0, 0, GT_MARK_CIRCLE, 0, 0};
  gt_series sb = {"a", xb, yb, 2, 0x2050C0, 0, GT_MARK_CIRCLE, 0, 0};
  gt_figure fa = {"skip", "x", "y", 1, 1, &sa, 1, 0, 0, 0, 0};
  gt_figure fb = fa;
  fb.series = &sb;
  gt_canvas c, d;
  GT_CHECK(gt_canvas_init(&c, 640, 480, 0) == 0 && gt_canvas_init(&d, 640, 480, 0) == 0, "init");
  GT_CHECK(gt_plot_figure(&c, &fa) == 0 && gt_plot_figure(&d, &fb) == 0, "plot failed");
  GT_CHECK(same_pixels(&c, &d), "points with x or y <= 0 were not skipped");
  gt_figure_layout L;
  GT_CHECK(gt_figure_layout_compute(&c, &fa, &L) == 0, "layout");
  GT_CHECK(L.xmin == 10.0 && L.xmax == 1000.0 && L.ymin == 10.0 && L.ymax == 100.0,
           "range from skipped points: %g..%g x %g..%g", L.xmin, L.xmax, L.ymin, L.ymax);

  /* a polyline breaks at a skipped point: 1-10 drawn, 10-(0)-100 not */
  const double lx[] = {1, 10, 30, 100}, ly[] = {1, 10, 0, 100};
  gt_series sl = {NULL, lx, ly, 4, 0x20A040, 1, GT_MARK_NONE, 3, 0};
  gt_figure fl = {NULL, NULL, NULL, 1, 1, &sl, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&c, &fl) == 0 && gt_figure_layout_compute(&c, &fl, &L) == 0, "line");
  double ax, ay, bx, by, cx, cy;
  gt_plot_map(&L, 1, 1, &ax, &ay);
  gt_plot_map(&L, 10, 10, &bx, &by);
  gt_plot_map(&L, 100, 100, &cx, &cy);
  GT_CHECK(gt_get_pixel(&c, (int)floor((ax + bx) / 2 + 0.5), (int)floor((ay + by) / 2 + 0.5)) ==
               0x20A040,
           "segment 1-10 missing");
  GT_CHECK(gt_get_pixel(&c, (int)floor((bx + cx) / 2 + 0.5), (int)floor((by + cy) / 2 + 0.5)) !=
               0x20A040,
           "line drawn across a skipped point");

  /* on linear axes zeros are kept: nice range 0..10 around 0.3..9.2 */
  const double mx[] = {0.3, 0, 9.2}, my[] = {0, 1, 2};
  gt_series sm = {"m", mx, my, 3, 0x000080, 0, GT_MARK_DIAMOND, 0, 0};
  gt_figure fm = {"lin", "x", "y", 0, 0, &sm, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&c, &fm) == 0 && gt_figure_layout_compute(&c, &fm, &L) == 0, "linear");
  GT_CHECK(L.xmin == 0.0 && L.xmax == 10.0 && L.ymin == 0.0 && L.ymax == 2.0,
           "linear range %g..%g x %g..%g", L.xmin, L.xmax, L.ymin, L.ymax);
  double px, py;
  GT_CHECK(gt_plot_map(&L, 0, 1, &px, &py) == 0 &&
               gt_get_pixel(&c, (int)floor(px + 0.5), (int)floor(py + 0.5)) == 0x000080,
           "zero skipped on a linear axis");
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

static void test_figure_edge_cases(void) {
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 400, 300, 0) == 0, "init");
  gt_figure empty = {"empty", "x", "y", 1, 0, NULL, 0, 0, 0, 0, 0};
  gt_figure_layout L;
  GT_CHECK(gt_plot_figure(&c, &empty) == 0 && gt_figure_layout_compute(&c, &empty, &L) == 0,
           "figure without series");
  GT_CHECK(L.xmin == 1.0 && L.xmax == 10.0 && L.ymin == 0.0 && L.ymax == 1.0, "default ranges");
  const double x[] = {1, 2}, y[] = {-1, 0};
  gt_series bad = {"bad", NULL, y, 2, 0, 0, 0, 0, 0};
  gt_figure fb = {NULL, NULL, NULL, 0, 0, &bad, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&c, &fb) == -1, "series with NULL x accepted");
  GT_CHECK(gt_plot_figure(NULL, &empty) == -1 && gt_plot_figure(&c, NULL) == -1, "NULL args");
  gt_series ok = {NULL, x, y, 2, 0x800000, 1, GT_MARK_CROSS, 0, 0};
  gt_figure fixed = {NULL, NULL, NULL, 0, 0, &ok, 1, -10, 10, 5, 6}; /* points far outside */
  GT_CHECK(gt_plot_figure(&c, &fixed) == 0 && gt_figure_layout_compute(&c, &fixed, &L) == 0,
           "fixed ranges");
  GT_CHECK(L.xmin == -10 && L.xmax == 10 && L.ymin == 5 && L.ymax == 6, "fixed range not used");
  for (int yy = 0; yy < (int)c.h; yy++)
    for (int xx = 0; xx < (int)c.w; xx++)
      GT_CHECK(gt_get_pixel(&c, xx, yy) != 0x800000, "series outside its range was drawn");
  gt_series same = {"same", x, x, 1, 0x800000, 0, 0, 0, 0}; /* one point: range from it */
  gt_figure f1 = {NULL, NULL, NULL, 0, 1, &same, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&c, &f1) == 0 && gt_figure_layout_compute(&c, &f1, &L) == 0, "1 pt");
  GT_CHECK(L.xmin < 1.0 && L.xmax > 1.0 && L.ymin == 1.0 && L.ymax == 10.0, "single point range");
  gt_canvas_free(&c);
  GT_CHECK(gt_canvas_init(&c, 30, 30, 0) == 0, "init");
  GT_CHECK(gt_plot_figure(&c, &f1) == -1, "tiny canvas accepted");
  gt_canvas_free(&c);
  /* absurd data and huge values stay on the canvas */
  guarded g;
  GT_CHECK(guarded_init(&g, 320, 240, 0) == 0, "init");
  const double hx[] = {1e-300, 1e300, 5, DBL_MAX}, hy[] = {DBL_MAX, 1e-300, 7, 1};
  gt_series hs = {"huge", hx, hy, 4, 0x008000, 1, GT_MARK_TRIANGLE, 5, 25};
  gt_figure hf = {"huge", "x", "y", 1, 1, &hs, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&g.c, &hf) == 0, "log axes over 600 decades");
  hf.logx = hf.logy = 0;
  gt_plot_figure(&g.c, &hf); /* may refuse, must not crash */
  hf.xmin = 2, hf.xmax = 3, hf.ymin = 6.9, hf.ymax = 7.1;
  GT_CHECK(gt_plot_figure(&g.c, &hf) == 0, "fixed linear range");
  GT_CHECK(guards_intact(&g), "figure wrote outside the canvas");
  free(g.block);
}

int main(void) {
  GT_RUN(test_canvas_init_free);
  GT_RUN(test_hline_exact);
  GT_RUN(test_lines_connected);
  GT_RUN(test_clip_equals_crop);
  GT_RUN(test_far_outside_untouched);
  GT_RUN(test_far_line_accuracy);
  GT_RUN(test_text_box_and_width);
  GT_RUN(test_every_glyph);
  GT_RUN(test_markers_centred);
  GT_RUN(test_colormap);
  GT_RUN(test_heatmap_square);
  GT_RUN(test_heatmap_cubic);
  GT_RUN(test_figure_log_decades);
  GT_RUN(test_figure_log_skips_nonpositive);
  GT_RUN(test_figure_edge_cases);
  GT_TEST_EXIT();
}
