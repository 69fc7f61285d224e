/*
 * test_plot.c - the charts (host/gt_plot.h), by their pixels: the canvas
 * and its PNG (read back with libpng); the colour map's luminance order;
 * heatmap cells one colour each, that of their node's value, laid out in
 * order, square and cubic, either way up; the colour bar row by row, its
 * ticks at round values, its labels; text present and anti-aliased; a
 * log-log figure's decade spacing, whole-decade padding, markers where the
 * mapping says, the legend box where the layout says with its samples and
 * labels, skipping of values <= 0; absurd input safe.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gt_plot.h"
#include "gt_test.h"
#include "gt_wire.h"

#define BG 0x102030u
#define FG 0xF0E0D0u
#define WHITE 0xFFFFFFu

static long luma(uint32_t c) {
  return 2126L * (long)(c >> 16 & 255) + 7152L * (long)(c >> 8 & 255) + 722L * (long)(c & 255);
}

static int is_grey(uint32_t c) {
  int r = (int)(c >> 16 & 255), g = (int)(c >> 8 & 255), b = (int)(c & 255);
  return abs(r - g) <= 2 && abs(g - b) <= 2;
}

/* Pixels in the box [x0, x1] x [y0, y1] that differ from bg. */
static long changed_in(const gt_canvas *c, uint32_t bg, int x0, int y0, int x1, int y1) {
  long n = 0;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      uint32_t p = gt_get_pixel(c, x, y);
      if (p != GT_NO_PIXEL && p != bg)
        n++;
    }
  return n;
}

/* Distinct grey levels strictly between black and white in a box: text
 * drawn with anti-aliasing has many, a 1-bit font none. */
static int grey_levels(const gt_canvas *c, int x0, int y0, int x1, int y1) {
  unsigned char seen[256] = {0};
  int n = 0;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      uint32_t p = gt_get_pixel(c, x, y);
      if (p == GT_NO_PIXEL || !is_grey(p))
        continue;
      int v = (int)(p & 255);
      if (v > 20 && v < 235 && !seen[v]) {
        seen[v] = 1;
        n++;
      }
    }
  return n;
}

/* Bounding box of the pixels that differ from bg in a box; 0 if none. */
static long ink_box(const gt_canvas *c, uint32_t bg, int x0, int y0, int x1, int y1, int *bx0,
                    int *by0, int *bx1, int *by1) {
  long n = 0;
  *bx0 = *by0 = INT_MAX;
  *bx1 = *by1 = INT_MIN;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      uint32_t p = gt_get_pixel(c, x, y);
      if (p == GT_NO_PIXEL || p == bg)
        continue;
      n++;
      *bx0 = x < *bx0 ? x : *bx0;
      *by0 = y < *by0 ? y : *by0;
      *bx1 = x > *bx1 ? x : *bx1;
      *by1 = y > *by1 ? y : *by1;
    }
  return n;
}

/* The columns x0..x1 with ink (not bg) in rows y0..y1, split into runs
 * separated by at least 3 empty columns: the first/last run's box. */
static int ink_run(const gt_canvas *c, uint32_t bg, int x0, int y0, int x1, int y1, int last,
                   int *bx0, int *by0, int *bx1, int *by1) {
  int runs = 0, start = -1, end = -1, gap = 0, found0 = -1, found1 = -1;
  for (int x = x0; x <= x1 + 3; x++) {
    int ink = x <= x1 && changed_in(c, bg, x, y0, x, y1) > 0;
    if (ink) {
      if (start < 0)
        start = x;
      end = x;
      gap = 0;
    } else if (start >= 0 && ++gap >= 3) {
      runs++;
      if (found0 < 0 || last)
        found0 = start, found1 = end;
      start = -1;
      if (!last)
        break;
    }
  }
  if (found0 < 0)
    return 0;
  ink_box(c, bg, found0, y0, found1, y1, bx0, by0, bx1, by1);
  return runs;
}

static int same_pixels(const gt_canvas *a, const gt_canvas *b) {
  if (a->w != b->w || a->h != b->h)
    return 0;
  for (int y = 0; y < (int)a->h; y++)
    for (int x = 0; x < (int)a->w; x++)
      if (gt_get_pixel(a, x, y) != gt_get_pixel(b, x, y))
        return 0;
  return 1;
}

/* ---- canvas ---- */

static void test_canvas_and_png(void) {
  gt_canvas c;
  GT_CHECK(gt_canvas_init(&c, 7, 5, BG) == 0, "init failed");
  GT_CHECK(c.w == 7 && c.h == 5 && c.px, "fields");
  GT_CHECK(changed_in(&c, BG, 0, 0, 6, 4) == 0, "not filled with bg");
  GT_CHECK(gt_get_pixel(&c, -1, 0) == GT_NO_PIXEL && gt_get_pixel(&c, 7, 0) == GT_NO_PIXEL &&
               gt_get_pixel(&c, 0, 5) == GT_NO_PIXEL,
           "outside reads");
  c.px[4 * 7 + 6] = 0xFF000000u | FG; /* cairo may set the unused top byte */
  GT_CHECK(gt_get_pixel(&c, 6, 4) == FG, "top byte not ignored");
  c.px[2] = 0x00ABCDEFu;
  char path[] = "/tmp/test_plot_XXXXXX", png[64], err[256];
  GT_CHECK(mkdtemp(path) != NULL, "mkdtemp");
  snprintf(png, sizeof png, "%s/c.png", path);
  GT_CHECK(gt_canvas_write_png(&c, png, err, sizeof err) == 0, "write: %s", err);
  png_image img;
  memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  GT_CHECK(png_image_begin_read_from_file(&img, png), "read back: %s", img.message);
  GT_CHECK(img.width == 7 && img.height == 5, "PNG is %ux%u", img.width, img.height);
  img.format = PNG_FORMAT_RGB;
  unsigned char rgb[7 * 5 * 3];
  GT_CHECK(PNG_IMAGE_SIZE(img) == sizeof rgb && png_image_finish_read(&img, NULL, rgb, 0, NULL),
           "decode");
  for (int i = 0; i < 35; i++) {
    uint32_t want = gt_get_pixel(&c, i % 7, i / 7);
    uint32_t got = (uint32_t)rgb[3 * i] << 16 | (uint32_t)rgb[3 * i + 1] << 8 | rgb[3 * i + 2];
    GT_CHECK(got == want, "PNG pixel %d is %06x, canvas %06x", i, got, want);
  }
  unlink(png);
  rmdir(path);
  gt_canvas_free(&c);
  GT_CHECK(c.px == NULL && c.w == 0 && c.h == 0, "free did not reset");
  gt_canvas_free(&c);
  GT_CHECK(gt_canvas_write_png(&c, "/nonexistent/x.png", err, sizeof err) == GT_EINVAL,
           "empty canvas");
  GT_CHECK(gt_canvas_init(&c, 0, 5, BG) == GT_EINVAL && c.px == NULL, "zero width accepted");
  GT_CHECK(gt_canvas_init(&c, GT_CANVAS_MAX + 1, 1, BG) == GT_EINVAL && c.px == NULL, "too wide");
  GT_CHECK(gt_plot_figure(&c, NULL) == GT_EINVAL, "figure on an empty canvas");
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

/* Cells, layout and colour bar of a heatmap drawn with gt_heatmap_oriented
 * (..., y_down); values increase with the node index. */
static const char *check_heatmap(unsigned nx, unsigned ny, unsigned nz, const gt_canvas *c,
                                 const double *v, int y_down) {
  gt_heatmap_layout L;
  if (gt_heatmap_layout_compute(c->w, c->h, nx, ny, nz, &L) != 0)
    return "layout";
  L.y_down = y_down;
  if (L.cell < 2)
    return gt_test_fmt("cells of %d px", L.cell);
  unsigned n = nx * ny * (nz ? nz : 1);
  double vmin = v[0], vmax = v[0];
  for (unsigned i = 1; i < n; i++)
    vmin = v[i] < vmin ? v[i] : vmin, vmax = v[i] > vmax ? v[i] : vmax;
  long prev = -1;
  for (unsigned i = 0; i < n; i++) {
    unsigned x = i % nx, y = i / nx % ny, z = i / nx / ny;
    int px, py, side;
    gt_heatmap_cell_rect(&L, x, y, z, &px, &py, &side);
    if (side != L.cell || px < 0 || py < 0 || px + side > (int)c->w || py + side > (int)c->h)
      return gt_test_fmt("cell %u outside the canvas", i);
    uint32_t col;
    if (!cell_uniform(c, px, py, side, &col))
      return gt_test_fmt("cell %u is not one colour", i);
    if (col != gt_colormap((v[i] - vmin) / (vmax - vmin)))
      return gt_test_fmt("cell %u is %06x, want %06x", i, col,
                         gt_colormap((v[i] - vmin) / (vmax - vmin)));
    /* cell centre sample: luminance grows with the value (the node index here) */
    long l = luma(gt_get_pixel(c, px + side / 2, py + side / 2));
    if (l <= prev)
      return gt_test_fmt("cell %u (value %g) not brighter than the one before", i, v[i]);
    prev = l;
    /* layout: x to the right, y upwards (downwards with y_down), slices in order */
    if (x > 0) {
      int qx, qy;
      gt_heatmap_cell_rect(&L, x - 1, y, z, &qx, &qy, NULL);
      if (qx + side != px || qy != py)
        return "cells of a row are not adjacent";
    }
    if (y > 0) {
      int qx, qy;
      gt_heatmap_cell_rect(&L, x, y - 1, z, &qx, &qy, NULL);
      if (qx != px || (y_down ? qy + side != py : qy != py + side))
        return y_down ? "y does not grow downwards" : "y does not grow upwards";
    }
  }
  /* slices do not overlap each other or the colour bar */
  for (unsigned z = 0; z < (nz ? nz : 1); z++) {
    int ax, ay, bx, by, side;
    gt_heatmap_cell_rect(&L, 0, y_down ? 0 : ny - 1, z, &ax, &ay, &side);
    gt_heatmap_cell_rect(&L, nx - 1, y_down ? ny - 1 : 0, z, &bx, &by, NULL);
    if (bx + side >= L.bar_x)
      return gt_test_fmt("slice %u overlaps the colour bar", z);
    for (unsigned o = 0; o < z; o++) {
      int cx, cy, dx, dy;
      gt_heatmap_cell_rect(&L, 0, y_down ? 0 : ny - 1, o, &cx, &cy, NULL);
      gt_heatmap_cell_rect(&L, nx - 1, y_down ? ny - 1 : 0, o, &dx, &dy, NULL);
      if (!(bx + side <= cx || dx + side <= ax || by + side <= cy || dy + side <= ay))
        return gt_test_fmt("slices %u and %u overlap", o, z);
    }
  }
  /* the colour bar, row by row: the max colour at the top, the min at the
   * bottom, each row one colour of the ramp, luminance falling downwards */
  if (L.bar_x + L.bar_w > (int)c->w || L.bar_y + L.bar_h > (int)c->h || L.bar_h < 60 || L.bar_w < 4)
    return "bar outside the canvas, or too small";
  for (int j = 0; j < L.bar_h; j++) {
    uint32_t want = gt_colormap((double)(L.bar_h - 1 - j) / (L.bar_h - 1)), col;
    if (!cell_uniform(c, L.bar_x, L.bar_y + j, 1, &col) || col != want)
      return gt_test_fmt("bar row %d is %06x, want %06x", j, col, want);
    for (int i = 1; i < L.bar_w; i++)
      if (gt_get_pixel(c, L.bar_x + i, L.bar_y + j) != want)
        return gt_test_fmt("bar row %d is not one colour", j);
  }
  /* its scale: ticks and anti-aliased labels right of the bar */
  int lx0, ly0, lx1, ly1;
  if (ink_box(c, WHITE, L.bar_x + L.bar_w + 1, L.bar_y, (int)c->w - 1, L.bar_y + L.bar_h - 1, &lx0,
              &ly0, &lx1, &ly1) < 40)
    return "no colour bar labels";
  if (lx0 > L.tick_x || ly1 - ly0 < L.bar_h / 3)
    return gt_test_fmt("colour bar labels at %d..%d x %d..%d", lx0, lx1, ly0, ly1);
  if (grey_levels(c, L.tick_x, L.bar_y, (int)c->w - 1, L.bar_y + L.bar_h - 1) < 10)
    return "colour bar labels are not anti-aliased";
  return NULL;
}

/* Rows of the bar's tick marks: the column just right of the bar is dark
 * there and white elsewhere. */
static int bar_ticks(const gt_canvas *c, const gt_heatmap_layout *L, int *rows, int cap) {
  int n = 0;
  for (int j = L->bar_y; j < L->bar_y + L->bar_h && n < cap; j++)
    if (luma(gt_get_pixel(c, L->bar_x + L->bar_w + 2, j)) < 255L * 10000 / 2)
      rows[n++] = j;
  return n;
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
  const char *why = check_heatmap(6, 4, 1, &c, v, 0);
  GT_CHECK(!why, "%s", why);
  /* the title: above the grid, centred, anti-aliased */
  int tx0, ty0, tx1, ty1;
  GT_CHECK(ink_box(&c, WHITE, 0, 0, (int)c.w - 1, L.grid_y - 3, &tx0, &ty0, &tx1, &ty1) > 20 &&
               abs((tx0 + tx1) - (int)c.w) < 8,
           "title not centred above the grid: %d..%d of %u", tx0, tx1, c.w);
  GT_CHECK(grey_levels(&c, 0, 0, (int)c.w - 1, L.grid_y - 3) >= 10, "title not anti-aliased");
  /* the value label, reading upwards: taller than wide, right of the ticks */
  GT_CHECK(ink_run(&c, WHITE, L.tick_x, L.bar_y, (int)c.w - 1, L.bar_y + L.bar_h - 1, 1, &tx0, &ty0,
                   &tx1, &ty1) == 2 &&
               ty1 - ty0 > 2 * (tx1 - tx0),
           "no upright value label after the tick labels: %d..%d x %d..%d", tx0, tx1, ty0, ty1);
  /* row and column indices, left of and below the grid */
  GT_CHECK(changed_in(&c, WHITE, 0, L.grid_y, L.grid_x - 3, L.grid_y + 4 * L.cell) > 40,
           "no row indices");
  GT_CHECK(changed_in(&c, WHITE, L.grid_x, L.grid_y + 4 * L.cell + 2, L.grid_x + 6 * L.cell,
                      (int)c.h - 1) > 40,
           "no column indices");
  /* bar ticks at round values: 100..169 in steps of 10 (or 20) */
  int rows[64], nt = bar_ticks(&c, &L, rows, 64);
  GT_CHECK(nt >= 3, "%d bar ticks", nt);
  for (int i = 0; i < nt; i++) {
    double val = 169.0 - (rows[i] - L.bar_y) * 69.0 / (L.bar_h - 1);
    double px_per_unit = (L.bar_h - 1) / 69.0;
    GT_CHECK(fabs(val - 10.0 * floor(val / 10.0 + 0.5)) * px_per_unit <= 1.0,
             "bar tick at row %d is value %g, not a multiple of 10", rows[i], val);
  }
  /* deterministic, and nz = 0 means 1 */
  gt_canvas d = {0, 0, NULL};
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 0, "load", "rays") == 0 && same_pixels(&c, &d),
           "not deterministic");
  /* into an existing canvas, whatever it held */
  gt_canvas_fill(&d, 0x123456);
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, "load", "rays") == 0 && same_pixels(&c, &d),
           "redraw differs");
  gt_canvas_free(&d);
  /* either way up: y_down puts row y = 0 at the top */
  GT_CHECK(gt_heatmap_oriented(&d, v, 6, 4, 1, "load", "rays", 1) == 0, "y_down");
  why = check_heatmap(6, 4, 1, &d, v, 1);
  GT_CHECK(!why, "y_down: %s", why);
  gt_canvas_free(&d);
  /* a caller-chosen size, in the smaller letters */
  d.w = 300;
  d.h = 200;
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, NULL, NULL) == 0 && d.w == 300 && d.h == 200, "300x200");
  GT_CHECK(gt_heatmap_layout_compute(300, 200, 6, 4, 1, &L) == 0 && L.font_px < 14, "small font");
  why = check_heatmap(6, 4, 1, &d, v, 0);
  GT_CHECK(!why, "300x200: %s", why);
  gt_canvas_free(&d);
  d.w = 30;
  d.h = 20;
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, NULL, NULL) == GT_EINVAL && d.px == NULL,
           "too small accepted");
  /* equal values: all the middle colour, one tick at the bar's middle;
   * non-finite: no-data grey */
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
  nt = bar_ticks(&d, &L, rows, 64);
  GT_CHECK(nt == 1 && abs(2 * (rows[0] - L.bar_y) - (L.bar_h - 1)) <= 2,
           "flat bar: %d ticks, first at row %d of %d", nt, nt ? rows[0] - L.bar_y : -1, L.bar_h);
  gt_canvas_free(&d);
  /* a title too wide for its letters is drawn smaller, not cut off */
  const char *longt = "a title of sixty characters, far too wide at the usual size, and more";
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, longt, "rays") == 0 &&
               gt_heatmap_layout_compute(d.w, d.h, 6, 4, 1, &L) == 0,
           "long title");
  GT_CHECK(ink_box(&d, WHITE, 0, 0, (int)d.w - 1, L.grid_y - 3, &tx0, &ty0, &tx1, &ty1) > 0 &&
               tx0 > 0 && tx1 < (int)d.w - 1 && ty0 > 0,
           "title cut off: %d..%d of %u", tx0, tx1, d.w);
  gt_canvas_free(&d);
  /* a title with control characters and bytes that are not UTF-8 (a scene
   * file name can be anything): drawn, with a replacement character */
  GT_CHECK(gt_heatmap(&d, v, 6, 4, 1, "bad\t\x01\xff\xc3 name\n", "r\x80ys") == 0,
           "title with bad bytes refused");
  GT_CHECK(ink_box(&d, WHITE, 0, 0, (int)d.w - 1, L.grid_y - 3, &tx0, &ty0, &tx1, &ty1) > 100,
           "title with bad bytes not drawn");
  gt_canvas_free(&d);
  GT_CHECK(gt_heatmap(&d, NULL, 2, 2, 1, NULL, NULL) == GT_EINVAL, "NULL values accepted");
  GT_CHECK(gt_heatmap(&d, e, 0, 2, 1, NULL, NULL) == GT_EINVAL, "nx = 0 accepted");
  GT_CHECK(gt_heatmap_size(100000, 1, 1, &w, &h) == GT_EINVAL, "huge array accepted");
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
  const char *why = check_heatmap(5, 3, 6, &c, v, 0);
  GT_CHECK(!why, "%s", why);
  /* each slice has its "z = k" label above it */
  for (unsigned z = 0; z < 6; z++) {
    int px, py, side;
    gt_heatmap_cell_rect(&L, 0, 2, z, &px, &py, &side);
    GT_CHECK(changed_in(&c, WHITE, px, py - (int)(1.6 * L.font_px), px + 5 * side - 1, py - 3) > 20,
             "no label above slice %u", z);
  }
  gt_canvas_free(&c);
  static double u[4 * 4 * 4];
  for (int i = 0; i < 64; i++)
    u[i] = i;
  GT_CHECK(gt_heatmap(&c, u, 4, 4, 4, "4x4x4", "load") == 0, "4x4x4 failed");
  GT_CHECK(gt_heatmap_layout_compute(c.w, c.h, 4, 4, 4, &L) == 0 && L.rows == 1 && L.cols == 4,
           "4 slices are not side by side");
  why = check_heatmap(4, 4, 4, &c, u, 0);
  GT_CHECK(!why, "%s", why);
  gt_canvas_free(&c);
}

/* ---- figures ---- */

static void test_figure_log_decades(void) {
  const double x[] = {1, 10, 100}, y[] = {3, 30, 300};
  gt_series s = {"pts", x, y, 3, 0xC02020, 0, GT_MARK_SQUARE, 0, 12};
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
  /* a marker is drawn where the mapping says: its colour fills the pixels
   * round the point */
  const double *pp[3] = {&p1, &p10, &p100}, *qq[3] = {&q1, &q10, &q100};
  for (int i = 0; i < 3; i++) {
    int px = (int)floor(*pp[i] + 0.5), py = (int)floor(*qq[i] + 0.5);
    for (int dy = -3; dy <= 3; dy++)
      for (int dx = -3; dx <= 3; dx++)
        GT_CHECK(gt_get_pixel(&c, px + dx, py + dy) == 0xC02020, "no marker at point %d (%d,%d)", i,
                 px + dx, py + dy);
  }
  GT_CHECK(gt_plot_map(&L, 0, 1, &p1, NULL) == GT_EINVAL &&
               gt_plot_map(&L, 1, -2, NULL, NULL) == GT_EINVAL &&
               gt_plot_map(&L, NAN, 1, NULL, NULL) == GT_EINVAL,
           "non-positive values mapped on log axes");
  /* the frame of the plot area is drawn on its bounds */
  GT_CHECK(gt_get_pixel(&c, L.x0, (L.y0 + L.y1) / 2) == 0 &&
               gt_get_pixel(&c, L.x1, (L.y0 + L.y1) / 2) == 0 &&
               gt_get_pixel(&c, (L.x0 + L.x1) / 2, L.y0) == 0 &&
               gt_get_pixel(&c, (L.x0 + L.x1) / 2, L.y1) == 0,
           "frame");
  /* ticks outside the frame at every decade, with labels below and left */
  for (int k = 0; k <= 2; k++) {
    int px = (int)floor(L.x0 + k * decade + 0.5);
    GT_CHECK(gt_get_pixel(&c, px, L.y1 + 3) == 0, "no x tick at decade %d", k);
    GT_CHECK(changed_in(&c, WHITE, px - 12, L.y1 + 6, px + 12, L.y1 + 40) > 20,
             "no x label at decade %d", k);
  }
  for (int k = 0; k <= 3; k++) {
    int py = (int)floor(L.y1 - k * vdec + 0.5);
    GT_CHECK(gt_get_pixel(&c, L.x0 - 3, py) == 0, "no y tick at decade %d", k);
    GT_CHECK(changed_in(&c, WHITE, L.x0 - 50, py - 8, L.x0 - 7, py + 8) > 20,
             "no y label at decade %d", k);
  }
  /* the axis labels: x centred below the tick labels, y upright at the left */
  int bx0, by0, bx1, by1;
  GT_CHECK(ink_box(&c, WHITE, L.x0, L.y1 + 40, L.x1, 599, &bx0, &by0, &bx1, &by1) > 10 &&
               abs((bx0 + bx1) - (L.x0 + L.x1)) < 10,
           "x label");
  GT_CHECK(ink_run(&c, WHITE, 0, L.y0, L.x0 - 1, L.y1, 0, &bx0, &by0, &bx1, &by1) == 1 &&
               by1 - by0 > 2 * (bx1 - bx0) && bx1 < L.x0 - 30,
           "y label not upright left of the tick labels: %d..%d x %d..%d", bx0, bx1, by0, by1);
  /* the legend: where the layout says, in a corner away from the points,
   * edged, with the marker sample and an anti-aliased label */
  GT_CHECK(L.legend_w > 40 && L.legend_h > 10 && L.legend_x > L.x0 &&
               L.legend_x + L.legend_w < L.x1 && L.legend_y > L.y0 &&
               L.legend_y + L.legend_h < L.y1,
           "legend box %d,%d %dx%d", L.legend_x, L.legend_y, L.legend_w, L.legend_h);
  for (int i = 0; i < 3; i++) {
    double px = *pp[i], py = *qq[i];
    GT_CHECK(px + 6 < L.legend_x || px - 6 > L.legend_x + L.legend_w || py + 6 < L.legend_y ||
                 py - 6 > L.legend_y + L.legend_h,
             "legend hides point %d", i);
  }
  uint32_t edge = gt_get_pixel(&c, L.legend_x + L.legend_w / 2, L.legend_y);
  GT_CHECK(is_grey(edge) && edge != WHITE && edge == gt_get_pixel(&c, L.legend_x, L.legend_y + 2) &&
               edge == gt_get_pixel(&c, L.legend_x + L.legend_w - 1, L.legend_y + 2) &&
               edge == gt_get_pixel(&c, L.legend_x + 2, L.legend_y + L.legend_h - 1),
           "legend edge");
  long sample = 0;
  for (int yy = L.legend_y + 1; yy < L.legend_y + L.legend_h - 1; yy++)
    for (int xx = L.legend_x + 1; xx < L.legend_x + L.legend_w - 1; xx++)
      sample += gt_get_pixel(&c, xx, yy) == 0xC02020;
  GT_CHECK(sample >= 64, "no marker sample in the legend (%ld px)", sample); /* 12 px square */
  GT_CHECK(grey_levels(&c, L.legend_x + 1, L.legend_y + 1, L.legend_x + L.legend_w - 2,
                       L.legend_y + L.legend_h - 2) >= 10,
           "legend label missing or not anti-aliased");
  /* the title above the plot, anti-aliased */
  GT_CHECK(ink_box(&c, WHITE, 0, 0, 799, L.y0 - 12, &bx0, &by0, &bx1, &by1) > 50 &&
               grey_levels(&c, 0, 0, 799, L.y0 - 12) >= 10,
           "title");
  /* deterministic, whatever the canvas held */
  gt_canvas d;
  GT_CHECK(gt_canvas_init(&d, 800, 600, 0x777777) == 0, "init");
  GT_CHECK(gt_plot_figure(&d, &f) == 0 && same_pixels(&c, &d), "not deterministic");
  /* a long title shrinks to fit */
  f.title = "T_P against N, eye distance 1, R = 65536 rays, and then some more, and more still";
  GT_CHECK(gt_plot_figure(&d, &f) == 0 && gt_figure_layout_compute(&d, &f, &L) == 0, "long title");
  GT_CHECK(ink_box(&d, WHITE, 0, 0, 799, L.y0 - 12, &bx0, &by0, &bx1, &by1) > 0 && bx0 > 0 &&
               bx1 < 799,
           "figure title cut off: %d..%d", bx0, bx1);
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

/* The colour, exactly, on the pixel of (x, y) or a neighbour: an
 * anti-aliased line of width 2 covers a pixel wholly within 1 px of it. */
static int near(const gt_canvas *c, double x, double y, uint32_t rgb) {
  int px = (int)floor(x + 0.5), py = (int)floor(y + 0.5);
  for (int dy = -1; dy <= 1; dy++)
    for (int dx = -1; dx <= 1; dx++)
      if (gt_get_pixel(c, px + dx, py + dy) == rgb)
        return 1;
  return 0;
}

static void test_figure_lines_and_legend(void) {
  /* two lines and a point series, as Figure 2 has */
  double cx[50], sq[50], cu[50];
  for (int i = 0; i < 50; i++) {
    cx[i] = pow(10000.0, i / 49.0);
    sq[i] = 1.0 / sqrt(cx[i]);
    cu[i] = 1.0 / pow(cx[i], 1.0 / 3.0);
  }
  const double px[] = {4, 100, 2500}, py[] = {0.5, 0.1, 0.02};
  gt_series s[3] = {{"square", cx, sq, 50, 0x1f77b4, 1, 0, 0, 0},
                    {"cubic", cx, cu, 50, 0xd62728, 1, 0, 0, 0},
                    {"simulated", px, py, 3, 0x1f77b4, 0, GT_MARK_CIRCLE, 0, 0}};
  gt_figure f = {"T_P", "N", "T_P / R", 1, 1, s, 3, 0, 0, 0, 0};
  gt_canvas c;
  gt_figure_layout L;
  GT_CHECK(gt_canvas_init(&c, 800, 600, 0) == 0 && gt_plot_figure(&c, &f) == 0 &&
               gt_figure_layout_compute(&c, &f, &L) == 0,
           "plot");
  /* the curves: their colour at every sample point inside the plot */
  for (int i = 1; i < 49; i++) {
    double ax, ay, bx, by;
    gt_plot_map(&L, cx[i], sq[i], &ax, &ay);
    gt_plot_map(&L, cx[i], cu[i], &bx, &by);
    int inside_legend = ax >= L.legend_x - 3 && ax <= L.legend_x + L.legend_w + 3 &&
                        ay >= L.legend_y - 3 && ay <= L.legend_y + L.legend_h + 3;
    GT_CHECK(inside_legend || near(&c, ax, ay, 0x1f77b4), "square curve missing at sample %d", i);
    inside_legend = bx >= L.legend_x - 3 && bx <= L.legend_x + L.legend_w + 3 &&
                    by >= L.legend_y - 3 && by <= L.legend_y + L.legend_h + 3;
    GT_CHECK(inside_legend || near(&c, bx, by, 0xd62728), "cubic curve missing at sample %d", i);
  }
  /* the legend has three rows: two line samples and one marker, in order */
  int seen_blue = 0, seen_red = 0, row_of_blue = -1, row_of_red = -1;
  for (int y = L.legend_y + 1; y < L.legend_y + L.legend_h - 1; y++) {
    uint32_t p = gt_get_pixel(&c, L.legend_x + 12, y);
    if (p == 0x1f77b4 && !seen_blue)
      seen_blue = 1, row_of_blue = y;
    if (p == 0xd62728 && !seen_red)
      seen_red = 1, row_of_red = y;
  }
  GT_CHECK(seen_blue && seen_red && row_of_blue < row_of_red, "legend line samples");
  long marker_px = 0;
  for (int y = row_of_red + 8; y < L.legend_y + L.legend_h - 1; y++)
    for (int x = L.legend_x + 1; x < L.legend_x + 50; x++)
      marker_px += gt_get_pixel(&c, x, y) == 0x1f77b4;
  GT_CHECK(marker_px >= 30, "legend marker sample: %ld px", marker_px);
  /* lines stay inside the plot area: nothing of theirs left of the frame */
  for (int y = 0; y < 600; y++)
    for (int x = 0; x < L.x0 - 1; x++) {
      uint32_t p = gt_get_pixel(&c, x, y);
      GT_CHECK(!((p >> 16 & 255) > (p & 255) + 60) && !((p & 255) > (p >> 16 & 255) + 60),
               "coloured pixel (%d,%d) outside the plot area", x, y);
    }
  gt_canvas_free(&c);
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
  GT_CHECK(L.legend_w == 0 && L.legend_h == 0, "legend without labels");
  double ax, ay, bx, by, cx, cy;
  gt_plot_map(&L, 1, 1, &ax, &ay);
  gt_plot_map(&L, 10, 10, &bx, &by);
  gt_plot_map(&L, 100, 100, &cx, &cy);
  GT_CHECK(gt_get_pixel(&c, (int)floor((ax + bx) / 2 + 0.5), (int)floor((ay + by) / 2 + 0.5)) ==
               0x20A040,
           "segment 1-10 missing");
  long green = 0;
  for (int t = 1; t < 20; t++) {
    double qx = bx + (cx - bx) * t / 20.0, qy = by + (cy - by) * t / 20.0;
    uint32_t p = gt_get_pixel(&c, (int)floor(qx + 0.5), (int)floor(qy + 0.5));
    green += (p >> 8 & 255) > (p >> 16 & 255) + 40;
  }
  GT_CHECK(green == 0, "line drawn across a skipped point (%ld samples)", green);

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
  /* every marker shape draws something at its point, and they differ */
  static uint32_t shapes[GT_MARK_PLUS + 1][15 * 15];
  for (int shape = GT_MARK_CIRCLE; shape <= GT_MARK_PLUS; shape++) {
    sm.marker = shape;
    sm.marker_size = 13;
    GT_CHECK(gt_plot_figure(&c, &fm) == 0, "shape %d", shape);
    gt_plot_map(&L, 9.2, 2, &px, &py);
    int x0 = (int)floor(px + 0.5) - 7, y0 = (int)floor(py + 0.5) - 7;
    long n = 0;
    for (int i = 0; i < 15 * 15; i++) {
      shapes[shape][i] = gt_get_pixel(&c, x0 + i % 15, y0 + i / 15);
      n += shapes[shape][i] == 0x000080;
    }
    GT_CHECK(n >= 9, "shape %d: %ld px", shape, n);
    for (int o = GT_MARK_CIRCLE; o < shape; o++)
      GT_CHECK(memcmp(shapes[o], shapes[shape], sizeof shapes[o]) != 0,
               "shapes %d and %d are the same", o, shape);
  }
  gt_canvas_free(&c);
  gt_canvas_free(&d);
}

/* A canvas whose pixels sit between guard words. */
#define GUARD 64
#define GUARD_WORD 0x5A5A5A5Au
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
  GT_CHECK(gt_plot_figure(&c, &fb) == GT_EINVAL, "series with NULL x accepted");
  GT_CHECK(gt_plot_figure(NULL, &empty) == GT_EINVAL && gt_plot_figure(&c, NULL) == GT_EINVAL,
           "NULL args");
  gt_series ok = {NULL, x, y, 2, 0x800000, 1, GT_MARK_CROSS, 0, 0};
  gt_figure fixed = {NULL, NULL, NULL, 0, 0, &ok, 1, -10, 10, 5, 6}; /* points far outside */
  GT_CHECK(gt_plot_figure(&c, &fixed) == 0 && gt_figure_layout_compute(&c, &fixed, &L) == 0,
           "fixed ranges");
  GT_CHECK(L.xmin == -10 && L.xmax == 10 && L.ymin == 5 && L.ymax == 6, "fixed range not used");
  for (int yy = 0; yy < (int)c.h; yy++)
    for (int xx = 0; xx < (int)c.w; xx++) {
      uint32_t p = gt_get_pixel(&c, xx, yy);
      GT_CHECK((p >> 16 & 255) <= (p >> 8 & 255) + 8, "series outside its range was drawn");
    }
  gt_series same = {"same", x, x, 1, 0x800000, 0, 0, 0, 0}; /* one point: range from it */
  gt_figure f1 = {NULL, NULL, NULL, 0, 1, &same, 1, 0, 0, 0, 0};
  GT_CHECK(gt_plot_figure(&c, &f1) == 0 && gt_figure_layout_compute(&c, &f1, &L) == 0, "1 pt");
  GT_CHECK(L.xmin < 1.0 && L.xmax > 1.0 && L.ymin == 1.0 && L.ymax == 10.0, "single point range");
  gt_canvas_free(&c);
  GT_CHECK(gt_canvas_init(&c, 30, 30, 0) == 0, "init");
  GT_CHECK(gt_plot_figure(&c, &f1) == GT_EINVAL, "tiny canvas accepted");
  gt_canvas_free(&c);
  /* absurd data and huge values: drawn, and nothing outside the pixels */
  enum { W = 320, H = 240 };
  uint32_t *block = malloc((W * H + 2 * GUARD) * sizeof *block);
  GT_CHECK(block != NULL, "malloc");
  for (int i = 0; i < W * H + 2 * GUARD; i++)
    block[i] = GUARD_WORD;
  gt_canvas g = {W, H, block + GUARD};
  const double hx[] = {1e-300, 1e300, 5, DBL_MAX}, hy[] = {DBL_MAX, 1e-300, 7, 1};
  gt_series hs = {"huge", hx, hy, 4, 0x008000, 1, GT_MARK_TRIANGLE, 5, 25};
  gt_figure hf = {"huge", "x", "y", 1, 1, &hs, 1, 0, 0, 0, 0};
  int rc_log = gt_plot_figure(&g, &hf);
  hf.logx = hf.logy = 0;
  gt_plot_figure(&g, &hf); /* may refuse, must not crash */
  hf.xmin = 2, hf.xmax = 3, hf.ymin = 6.9, hf.ymax = 7.1;
  int rc_fixed = gt_plot_figure(&g, &hf);
  int intact = 1;
  for (int i = 0; i < GUARD; i++)
    intact &= block[i] == GUARD_WORD && block[GUARD + W * H + i] == GUARD_WORD;
  free(block);
  GT_CHECK(rc_log == 0, "log axes over 600 decades");
  GT_CHECK(rc_fixed == 0, "fixed linear range");
  GT_CHECK(intact, "figure wrote outside the canvas");
}

int main(void) {
  GT_RUN(test_canvas_and_png);
  GT_RUN(test_colormap);
  GT_RUN(test_heatmap_square);
  GT_RUN(test_heatmap_cubic);
  GT_RUN(test_figure_log_decades);
  GT_RUN(test_figure_lines_and_legend);
  GT_RUN(test_figure_log_skips_nonpositive);
  GT_RUN(test_figure_edge_cases);
  GT_TEST_EXIT();
}
