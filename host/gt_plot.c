/* gt_plot.c - see gt_plot.h */
#include "gt_plot.h"
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_output.h"

/* ---- canvas ---- */

typedef struct {
  long long x0, y0, x1, y1; /* inclusive */
} clip_rect;

static int canvas_ok(const gt_canvas *c) {
  return c && c->rgb && c->w > 0 && c->h > 0 && c->w <= GT_CANVAS_MAX && c->h <= GT_CANVAS_MAX;
}

static clip_rect canvas_clip(const gt_canvas *c) {
  clip_rect r = {0, 0, (long long)c->w - 1, (long long)c->h - 1};
  return r;
}

static void put(gt_canvas *c, long long x, long long y, uint32_t rgb) {
  uint8_t *p = c->rgb + ((size_t)y * c->w + (size_t)x) * 3;
  p[0] = (uint8_t)(rgb >> 16);
  p[1] = (uint8_t)(rgb >> 8);
  p[2] = (uint8_t)rgb;
}

static void put_clip(gt_canvas *c, const clip_rect *k, long long x, long long y, uint32_t rgb) {
  if (x >= k->x0 && x <= k->x1 && y >= k->y0 && y <= k->y1)
    put(c, x, y, rgb);
}

int gt_canvas_init(gt_canvas *c, unsigned w, unsigned h, uint32_t bg_rgb) {
  if (!c)
    return -1;
  c->w = c->h = 0;
  c->rgb = NULL;
  if (w == 0 || h == 0 || w > GT_CANVAS_MAX || h > GT_CANVAS_MAX)
    return -1;
  c->rgb = malloc((size_t)w * h * 3);
  if (!c->rgb)
    return -1;
  c->w = w;
  c->h = h;
  gt_canvas_fill(c, bg_rgb);
  return 0;
}

void gt_canvas_free(gt_canvas *c) {
  if (!c)
    return;
  free(c->rgb);
  c->rgb = NULL;
  c->w = c->h = 0;
}

void gt_canvas_fill(gt_canvas *c, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  size_t n = (size_t)c->w * c->h;
  uint8_t r = (uint8_t)(rgb >> 16), g = (uint8_t)(rgb >> 8), b = (uint8_t)rgb;
  for (size_t i = 0; i < n; i++) {
    c->rgb[3 * i] = r;
    c->rgb[3 * i + 1] = g;
    c->rgb[3 * i + 2] = b;
  }
}

void gt_put_pixel(gt_canvas *c, int x, int y, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  put_clip(c, &k, x, y, rgb);
}

uint32_t gt_get_pixel(const gt_canvas *c, int x, int y) {
  if (!canvas_ok(c) || x < 0 || y < 0 || (unsigned)x >= c->w || (unsigned)y >= c->h)
    return GT_NO_PIXEL;
  const uint8_t *p = c->rgb + ((size_t)y * c->w + (size_t)x) * 3;
  return (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
}

int gt_canvas_write_png(const gt_canvas *c, const char *path, char *err, size_t errcap) {
  if (!canvas_ok(c)) {
    snprintf(err, errcap, "%s: empty canvas", path);
    return -1;
  }
  return gt_write_png(path, c->rgb, c->w, c->h, err, errcap);
}

/* ---- rectangles ---- */

static void fill_clip(gt_canvas *c, const clip_rect *k, long long x, long long y, long long w,
                      long long h, uint32_t rgb) {
  if (w <= 0 || h <= 0)
    return;
  long long xa = x > k->x0 ? x : k->x0, xb = x + w - 1 < k->x1 ? x + w - 1 : k->x1;
  long long ya = y > k->y0 ? y : k->y0, yb = y + h - 1 < k->y1 ? y + h - 1 : k->y1;
  for (long long j = ya; j <= yb; j++)
    for (long long i = xa; i <= xb; i++)
      put(c, i, j, rgb);
}

void gt_fill_rect(gt_canvas *c, int x, int y, int w, int h, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  fill_clip(c, &k, x, y, w, h, rgb);
}

static void rect_clip(gt_canvas *c, const clip_rect *k, long long x, long long y, long long w,
                      long long h, uint32_t rgb) {
  if (w <= 0 || h <= 0)
    return;
  fill_clip(c, k, x, y, w, 1, rgb);
  fill_clip(c, k, x, y + h - 1, w, 1, rgb);
  fill_clip(c, k, x, y, 1, h, rgb);
  fill_clip(c, k, x + w - 1, y, 1, h, rgb);
}

void gt_draw_rect(gt_canvas *c, int x, int y, int w, int h, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  rect_clip(c, &k, x, y, w, h, rgb);
}

/* ---- lines ---- */

#define LINE_EXACT 268435456.0 /* 2^28: end points within this are used exactly */
#define LINE_NEAR 134217728.0  /* 2^27: holds every canvas with room to spare */

static long long round_px(double v) {
  return (long long)floor(v + 0.5);
}

/* Far end points. Clipping by a line parameter (x0 + u * (x1 - x0)) loses
 * all precision when the ends are ~1e300 apart, so far ends are moved in
 * by bisection instead: a midpoint a/2 + b/2 is rounded relative to its own
 * size, and the points found stay on the segment to a tiny fraction of a
 * pixel near the canvas. */
typedef struct {
  double x, y;
} fpoint;

static int in_box(fpoint p, double r) {
  return fabs(p.x) <= r && fabs(p.y) <= r;
}

static int bbox_meets(fpoint a, fpoint b, double r) {
  return fmin(a.x, b.x) <= r && fmax(a.x, b.x) >= -r && fmin(a.y, b.y) <= r && fmax(a.y, b.y) >= -r;
}

static fpoint midpoint(fpoint a, fpoint b) {
  fpoint m = {a.x * 0.5 + b.x * 0.5, a.y * 0.5 + b.y * 0.5};
  return m;
}

/* A point of segment ab inside the LINE_EXACT box; 0 if ab misses the
 * LINE_NEAR box. While the midpoint is outside the LINE_EXACT box (twice
 * LINE_NEAR), at most one half can meet the LINE_NEAR box. */
static int find_inside(fpoint a, fpoint b, fpoint *q) {
  for (int i = 0; i < 4096; i++) {
    if (in_box(a, LINE_EXACT) || in_box(b, LINE_EXACT)) {
      *q = in_box(a, LINE_EXACT) ? a : b;
      return 1;
    }
    if (!bbox_meets(a, b, LINE_NEAR))
      return 0;
    fpoint m = midpoint(a, b);
    if (in_box(m, LINE_EXACT)) {
      *q = m;
      return 1;
    }
    if (bbox_meets(a, m, LINE_NEAR))
      b = m;
    else
      a = m;
  }
  return 0;
}

/* Moves a towards q (inside the LINE_EXACT box) until it is within 1 px of
 * the box, dropping only a part of the segment that lies outside it. */
static fpoint pull_in(fpoint a, fpoint q) {
  for (int i = 0; i < 4096 && !in_box(a, LINE_EXACT); i++) {
    if (fabs(a.x - q.x) <= 1.0 && fabs(a.y - q.y) <= 1.0)
      break;
    fpoint m = midpoint(a, q);
    if (in_box(m, LINE_EXACT))
      q = m;
    else
      a = m;
  }
  return a;
}

/* Bresenham between integer end points, visiting only the columns (or rows)
 * inside the clip rectangle: pixel i along the major axis is at minor offset
 * round-half-up(i * minor / major), so any step can be computed directly. */
static void line_int(gt_canvas *c, const clip_rect *k, long long x0, long long y0, long long x1,
                     long long y1, uint32_t rgb, int t) {
  long long adx = llabs(x1 - x0), ady = llabs(y1 - y0);
  int lo = -(t - 1) / 2, hi = t / 2;
  if (adx >= ady) {
    if (x0 > x1) {
      long long tx = x0, ty = y0;
      x0 = x1, y0 = y1, x1 = tx, y1 = ty;
    }
    long long sy = y1 >= y0 ? 1 : -1;
    long long xa = x0 > k->x0 ? x0 : k->x0, xb = x1 < k->x1 ? x1 : k->x1;
    for (long long x = xa; x <= xb; x++) {
      long long i = x - x0;
      long long y = adx ? y0 + sy * ((2 * i * ady + adx) / (2 * adx)) : y0;
      for (int o = lo; o <= hi; o++)
        put_clip(c, k, x, y + o, rgb);
    }
  } else {
    if (y0 > y1) {
      long long tx = x0, ty = y0;
      x0 = x1, y0 = y1, x1 = tx, y1 = ty;
    }
    long long sx = x1 >= x0 ? 1 : -1;
    long long ya = y0 > k->y0 ? y0 : k->y0, yb = y1 < k->y1 ? y1 : k->y1;
    for (long long y = ya; y <= yb; y++) {
      long long i = y - y0;
      long long x = x0 + sx * ((2 * i * adx + ady) / (2 * ady));
      for (int o = lo; o <= hi; o++)
        put_clip(c, k, x + o, y, rgb);
    }
  }
}

/* The far case: a and b in double precision (each either a rounded end
 * point or a far one moved in), the pixel nearest the line in each column
 * (or row) on the clip rectangle. */
static void line_dda(gt_canvas *c, const clip_rect *k, fpoint a, fpoint b, uint32_t rgb, int t) {
  int lo = -(t - 1) / 2, hi = t / 2;
  int xmajor = fabs(b.x - a.x) >= fabs(b.y - a.y);
  if (xmajor ? a.x > b.x : a.y > b.y) {
    fpoint tmp = a;
    a = b;
    b = tmp;
  }
  double d = xmajor ? b.x - a.x : b.y - a.y;
  if (!(d > 0.0)) {
    for (int o = lo; o <= hi; o++)
      put_clip(c, k, round_px(a.x), round_px(a.y) + o, rgb);
    return;
  }
  double slope = xmajor ? (b.y - a.y) / d : (b.x - a.x) / d;
  double a_major = xmajor ? a.x : a.y, a_minor = xmajor ? a.y : a.x;
  long long from = round_px(a_major), to = round_px(xmajor ? b.x : b.y);
  long long kmin = xmajor ? k->x0 : k->y0, kmax = xmajor ? k->x1 : k->y1;
  if (from < kmin)
    from = kmin;
  if (to > kmax)
    to = kmax;
  for (long long i = from; i <= to; i++) {
    long long m = round_px(a_minor + ((double)i - a_major) * slope);
    for (int o = lo; o <= hi; o++) {
      if (xmajor)
        put_clip(c, k, i, m + o, rgb);
      else
        put_clip(c, k, m + o, i, rgb);
    }
  }
}

static int clamp_int(int v, int lo, int hi) {
  return v < lo ? lo : v > hi ? hi : v;
}

static void line_clip(gt_canvas *c, const clip_rect *k, double x0, double y0, double x1, double y1,
                      uint32_t rgb, int thickness) {
  if (!isfinite(x0) || !isfinite(y0) || !isfinite(x1) || !isfinite(y1))
    return;
  int t = clamp_int(thickness, 1, 64);
  fpoint a = {x0, y0}, b = {x1, y1};
  if (in_box(a, LINE_EXACT) && in_box(b, LINE_EXACT)) {
    line_int(c, k, round_px(a.x), round_px(a.y), round_px(b.x), round_px(b.y), rgb, t);
    return;
  }
  if (a.x > b.x || (a.x == b.x && a.y > b.y)) { /* same pixels whichever end comes first */
    fpoint tmp = a;
    a = b;
    b = tmp;
  }
  fpoint q;
  if (!find_inside(a, b, &q))
    return;
  if (in_box(a, LINE_EXACT)) {
    a.x = floor(a.x + 0.5);
    a.y = floor(a.y + 0.5);
  } else {
    a = pull_in(a, q);
  }
  if (in_box(b, LINE_EXACT)) {
    b.x = floor(b.x + 0.5);
    b.y = floor(b.y + 0.5);
  } else {
    b = pull_in(b, q);
  }
  line_dda(c, k, a, b, rgb, t);
}

void gt_draw_line(gt_canvas *c, double x0, double y0, double x1, double y1, uint32_t rgb,
                  int thickness) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  line_clip(c, &k, x0, y0, x1, y1, rgb, thickness);
}

/* ---- text ---- */

/* 5x7 glyphs for ASCII 32..126, drawn for this project: one byte per row,
 * top row first, bit 4 the leftmost column. */
static const uint8_t font5x7[95][7] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}, /* ' ' */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}, /* '!' */
    {0x0A, 0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00}, /* '"' */
    {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}, /* '#' */
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04}, /* '$' */
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}, /* '%' */
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D}, /* '&' */
    {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}, /* ''' */
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}, /* '(' */
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}, /* ')' */
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}, /* asterisk */
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}, /* '+' */
    {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}, /* ',' */
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}, /* '-' */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}, /* '.' */
    {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}, /* slash */
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, /* '0' */
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* '1' */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, /* '2' */
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}, /* '3' */
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, /* '4' */
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}, /* '5' */
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, /* '6' */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, /* '7' */
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, /* '8' */
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}, /* '9' */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}, /* ':' */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}, /* ';' */
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}, /* '<' */
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}, /* '=' */
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}, /* '>' */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}, /* '?' */
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E}, /* '@' */
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* 'A' */
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}, /* 'B' */
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, /* 'C' */
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}, /* 'D' */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, /* 'E' */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}, /* 'F' */
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, /* 'G' */
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* 'H' */
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* 'I' */
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}, /* 'J' */
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, /* 'K' */
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}, /* 'L' */
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, /* 'M' */
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}, /* 'N' */
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* 'O' */
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}, /* 'P' */
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, /* 'Q' */
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}, /* 'R' */
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, /* 'S' */
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* 'T' */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* 'U' */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* 'V' */
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, /* 'W' */
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}, /* 'X' */
    {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}, /* 'Y' */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}, /* 'Z' */
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}, /* '[' */
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00}, /* backslash */
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}, /* ']' */
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}, /* '^' */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}, /* '_' */
    {0x08, 0x04, 0x02, 0x00, 0x00, 0x00, 0x00}, /* '`' */
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}, /* 'a' */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}, /* 'b' */
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}, /* 'c' */
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}, /* 'd' */
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}, /* 'e' */
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}, /* 'f' */
    {0x00, 0x00, 0x0F, 0x11, 0x0F, 0x01, 0x0E}, /* 'g' */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}, /* 'h' */
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}, /* 'i' */
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}, /* 'j' */
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}, /* 'k' */
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* 'l' */
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}, /* 'm' */
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}, /* 'n' */
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}, /* 'o' */
    {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}, /* 'p' */
    {0x00, 0x00, 0x0F, 0x11, 0x0F, 0x01, 0x01}, /* 'q' */
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}, /* 'r' */
    {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}, /* 's' */
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}, /* 't' */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}, /* 'u' */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* 'v' */
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}, /* 'w' */
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}, /* 'x' */
    {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}, /* 'y' */
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}, /* 'z' */
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02}, /* '{' */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* '|' */
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08}, /* '}' */
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00}, /* '~' */
};

static int clamp_scale(int scale) {
  return clamp_int(scale, 1, 64);
}

static const uint8_t *glyph(unsigned char ch) {
  if (ch < 32 || ch > 126)
    ch = '?';
  return font5x7[ch - 32];
}

static long long text_width_ll(const char *s, int scale) {
  size_t n = s ? strlen(s) : 0;
  if (n == 0)
    return 0;
  if (n > (size_t)INT_MAX)
    return (long long)INT_MAX * 8;
  return ((long long)n * GT_FONT_ADVANCE - 1) * clamp_scale(scale);
}

int gt_text_width(const char *s, int scale) {
  long long w = text_width_ll(s, scale);
  return w > INT_MAX ? INT_MAX : (int)w;
}

int gt_text_height(int scale) {
  return GT_FONT_H * clamp_scale(scale);
}

/* up = 0: left to right from (x, y). up = 1: turned anticlockwise, so text
 * position (u, v) lands on (x + v, y + width - 1 - u). */
static void text_clip(gt_canvas *c, const clip_rect *k, long long x, long long y, const char *s,
                      uint32_t rgb, int scale, int up) {
  if (!s)
    return;
  int sc = clamp_scale(scale);
  long long adv = (long long)GT_FONT_ADVANCE * sc, gw = (long long)GT_FONT_W * sc;
  long long gh = (long long)GT_FONT_H * sc, width = text_width_ll(s, sc);
  for (size_t i = 0; s[i]; i++) {
    long long u0 = (long long)i * adv;
    if (up) {
      long long bottom = y + width - 1 - u0; /* glyph spans rows bottom-gw+1 .. bottom */
      if (bottom - gw + 1 > k->y1)
        continue;
      if (bottom < k->y0)
        break;
      if (x > k->x1 || x + gh - 1 < k->x0)
        return;
    } else {
      if (x + u0 > k->x1)
        break;
      if (x + u0 + gw - 1 < k->x0)
        continue;
      if (y > k->y1 || y + gh - 1 < k->y0)
        return;
    }
    const uint8_t *g = glyph((unsigned char)s[i]);
    for (int r = 0; r < GT_FONT_H; r++)
      for (int col = 0; col < GT_FONT_W; col++) {
        if (!(g[r] >> (GT_FONT_W - 1 - col) & 1))
          continue;
        long long u = u0 + (long long)col * sc, v = (long long)r * sc;
        if (up)
          fill_clip(c, k, x + v, y + width - u - sc, sc, sc, rgb);
        else
          fill_clip(c, k, x + u, y + v, sc, sc, rgb);
      }
  }
}

void gt_draw_text(gt_canvas *c, int x, int y, const char *s, uint32_t rgb, int scale) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  text_clip(c, &k, x, y, s, rgb, scale, 0);
}

void gt_draw_text_up(gt_canvas *c, int x, int y, const char *s, uint32_t rgb, int scale) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  text_clip(c, &k, x, y, s, rgb, scale, 1);
}

/* ---- markers ---- */

static int in_marker(int shape, long long dx, long long dy, long long half) {
  long long t = half / 4;
  switch (shape) {
  case GT_MARK_CIRCLE:
    return dx * dx + dy * dy <= half * half + half;
  case GT_MARK_SQUARE:
    return 1;
  case GT_MARK_CROSS:
    return llabs(dx - dy) <= t || llabs(dx + dy) <= t;
  case GT_MARK_PLUS:
    return llabs(dx) <= t || llabs(dy) <= t;
  case GT_MARK_TRIANGLE:
    return llabs(dx) <= (dy + half) / 2;
  case GT_MARK_DIAMOND:
    return llabs(dx) + llabs(dy) <= half;
  default:
    return 0;
  }
}

static void marker_clip(gt_canvas *c, const clip_rect *k, double x, double y, int shape, int size,
                        uint32_t rgb) {
  if (!isfinite(x) || !isfinite(y) || shape <= GT_MARK_NONE || shape > GT_MARK_PLUS)
    return;
  long long half = size < 2 ? 0 : (size > 1024 ? 1024 : size) / 2;
  /* reject before converting, so that any double is safe */
  if (x < (double)(k->x0 - half) - 1.0 || x > (double)(k->x1 + half) + 1.0 ||
      y < (double)(k->y0 - half) - 1.0 || y > (double)(k->y1 + half) + 1.0)
    return;
  long long cx = round_px(x), cy = round_px(y);
  long long ya = cy - half > k->y0 ? cy - half : k->y0, yb = cy + half < k->y1 ? cy + half : k->y1;
  long long xa = cx - half > k->x0 ? cx - half : k->x0, xb = cx + half < k->x1 ? cx + half : k->x1;
  for (long long py = ya; py <= yb; py++)
    for (long long px = xa; px <= xb; px++)
      if (in_marker(shape, px - cx, py - cy, half))
        put(c, px, py, rgb);
}

void gt_draw_marker(gt_canvas *c, double x, double y, int shape, int size, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  clip_rect k = canvas_clip(c);
  marker_clip(c, &k, x, y, shape, size, rgb);
}

/* ---- colour map ---- */

/* Control colours at levels 0, 64, 128, 191, 255. Green is the level
 * itself, and red and blue fall by at most one per level, so luminance
 * rises at every level by at least 0.7152 - 0.2126 - 0.0722. */
static const struct {
  int k;
  uint8_t r, g, b;
} cmap_ctl[5] = {
    {0, 68, 0, 86},      /* dark purple */
    {64, 66, 64, 132},   /* indigo */
    {128, 36, 128, 140}, /* teal */
    {191, 86, 191, 100}, /* green */
    {255, 245, 255, 40}, /* yellow */
};

static int lerp_round(int a, int b, int num, int den) {
  int q = (2 * abs(b - a) * num + den) / (2 * den);
  return b >= a ? a + q : a - q;
}

uint32_t gt_colormap(double t) {
  int k = 0;
  if (t >= 1.0)
    k = 255;
  else if (t > 0.0) /* false for NaN */
    k = (int)floor(t * 255.0 + 0.5);
  int j = 0;
  while (j < 3 && k > cmap_ctl[j + 1].k)
    j++;
  int num = k - cmap_ctl[j].k, den = cmap_ctl[j + 1].k - cmap_ctl[j].k;
  int r = lerp_round(cmap_ctl[j].r, cmap_ctl[j + 1].r, num, den);
  int g = lerp_round(cmap_ctl[j].g, cmap_ctl[j + 1].g, num, den);
  int b = lerp_round(cmap_ctl[j].b, cmap_ctl[j + 1].b, num, den);
  return (uint32_t)r << 16 | (uint32_t)g << 8 | (uint32_t)b;
}

/* ---- numbers ---- */

/* Compact: integers as such below 1e7, else 4 significant digits, with an
 * exponent written "1.5e8" / "2e-5" when needed. */
static void fmt_num(char *buf, size_t cap, double v) {
  char tmp[64];
  if (v == 0.0 || !isfinite(v)) {
    snprintf(buf, cap, "%s", v == 0.0 ? "0" : "-");
    return;
  }
  double a = fabs(v);
  if (a < 1e7 && v == floor(v))
    snprintf(tmp, sizeof tmp, "%.0f", v);
  else if (a >= 1e-2 && a < 1e5)
    snprintf(tmp, sizeof tmp, "%.4g", v);
  else
    snprintf(tmp, sizeof tmp, "%.3g", v);
  /* "1.5e+08" -> "1.5e8", "2e-05" -> "2e-5" */
  char *e = strchr(tmp, 'e');
  if (e) {
    char *p = e + 1, *out = e + 1;
    int neg = *p == '-';
    if (*p == '-' || *p == '+')
      p++;
    while (*p == '0' && p[1])
      p++;
    if (neg)
      *out++ = '-';
    memmove(out, p, strlen(p) + 1);
  }
  snprintf(buf, cap, "%s", tmp);
}

static void fmt_decade(char *buf, size_t cap, long long k) {
  static const char *const named[] = {"0.01", "0.1", "1", "10", "100"};
  if (k >= -2 && k <= 2)
    snprintf(buf, cap, "%s", named[k + 2]);
  else
    snprintf(buf, cap, "1e%lld", k);
}

/* ---- figures ---- */

typedef struct {
  int log;
  double umin, umax;    /* range in axis units */
  double step;          /* between major ticks, in axis units (1 decade on log axes) */
  long long kmin, kmax; /* major ticks at k * step */
} axis;

static double snap_int(double u) {
  double r = floor(u + 0.5);
  return fabs(u - r) < 1e-9 ? r : u;
}

static double nice_step(double raw) {
  if (!(raw > 0.0) || !isfinite(raw))
    return 1.0;
  double mag = pow(10.0, floor(log10(raw)));
  double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* dmin/dmax: the data range in axis units (have = 0: no data); fmin/fmax:
 * the figure's fixed range in data units. 0, or -1 if it is unusable. */
static int axis_setup(axis *a, int log, int have, double dmin, double dmax, double fmin_,
                      double fmax_) {
  a->log = log;
  int fixed = isfinite(fmin_) && isfinite(fmax_) && fmin_ < fmax_ && (!log || fmin_ > 0.0);
  double kmin, kmax;
  if (fixed) {
    a->umin = log ? log10(fmin_) : fmin_;
    a->umax = log ? log10(fmax_) : fmax_;
    a->step = log ? 1.0 : nice_step((a->umax - a->umin) / 5.0);
    kmin = ceil(a->umin / a->step - 1e-9);
    kmax = floor(a->umax / a->step + 1e-9);
  } else if (log) {
    double lo = have ? floor(snap_int(dmin)) : 0.0, hi = have ? ceil(snap_int(dmax)) : 1.0;
    if (hi <= lo)
      hi = lo + 1.0;
    a->umin = kmin = lo;
    a->umax = kmax = hi;
    a->step = 1.0;
  } else {
    if (!have) {
      dmin = 0.0;
      dmax = 1.0;
    } else if (!(dmax > dmin)) {
      double d = dmin != 0.0 ? fabs(dmin) * 0.5 : 1.0;
      dmin -= d;
      dmax += d;
    }
    a->step = nice_step((dmax - dmin) / 5.0);
    kmin = floor(dmin / a->step + 1e-9);
    kmax = ceil(dmax / a->step - 1e-9);
    a->umin = kmin * a->step;
    a->umax = kmax * a->step;
  }
  if (!isfinite(a->umin) || !isfinite(a->umax) || !(a->umax > a->umin) ||
      !isfinite(a->umax - a->umin) || !isfinite(kmin) || !isfinite(kmax) || kmax - kmin > 10000.0)
    return -1;
  a->kmin = (long long)kmin;
  a->kmax = (long long)kmax;
  return 0;
}

static void tick_label(char *buf, size_t cap, const axis *a, long long k) {
  if (a->log) {
    fmt_decade(buf, cap, k);
    return;
  }
  double v = (double)k * a->step;
  if (k == 0)
    snprintf(buf, cap, "0");
  else if (fmax(fabs(a->umin), fabs(a->umax)) >= 1e7 || a->step < 1e-4)
    fmt_num(buf, cap, v);
  else
    snprintf(buf, cap, "%.*f", a->step >= 1.0 ? 0 : (int)ceil(-log10(a->step) - 1e-9), v);
}

static int has_text(const char *s) {
  return s && *s;
}

/* The largest scale from want down to 1 at which s fits in avail px (1 if none). */
static int fit_scale(const char *s, int want, long long avail) {
  int sc = want;
  while (sc > 1 && text_width_ll(s, sc) > avail)
    sc--;
  return sc;
}

static int point_ok(int logx, int logy, double x, double y) {
  return isfinite(x) && isfinite(y) && (!logx || x > 0.0) && (!logy || y > 0.0);
}

typedef struct {
  gt_figure_layout L;
  axis ax, ay;
  int th, pad, tick, ts;
  int line_w, mark_sz;
} fig_ctx;

static int fig_prepare(const gt_canvas *c, const gt_figure *f, fig_ctx *g) {
  if (!c || !f || c->w == 0 || c->h == 0 || c->w > GT_CANVAS_MAX || c->h > GT_CANVAS_MAX ||
      (f->nseries > 0 && !f->series))
    return -1;
  int have = 0;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *s = &f->series[i];
    if (s->n > 0 && (!s->x || !s->y))
      return -1;
    for (unsigned j = 0; j < s->n; j++) {
      if (!point_ok(f->logx, f->logy, s->x[j], s->y[j]))
        continue;
      double u = f->logx ? log10(s->x[j]) : s->x[j], v = f->logy ? log10(s->y[j]) : s->y[j];
      if (!have || u < xmin)
        xmin = u;
      if (!have || u > xmax)
        xmax = u;
      if (!have || v < ymin)
        ymin = v;
      if (!have || v > ymax)
        ymax = v;
      have = 1;
    }
  }
  if (axis_setup(&g->ax, f->logx != 0, have, xmin, xmax, f->xmin, f->xmax) != 0 ||
      axis_setup(&g->ay, f->logy != 0, have, ymin, ymax, f->ymin, f->ymax) != 0)
    return -1;

  int s = c->w >= 640 && c->h >= 400 ? 2 : 1;
  g->th = GT_FONT_H * s;
  g->pad = 4 * s;
  g->tick = 4 * s;
  g->ts = s + 1;
  g->line_w = s;
  g->mark_sz = s == 2 ? 11 : 7;

  char buf[64];
  int ylw = 0, xlw = 0;
  for (long long k = g->ay.kmin; k <= g->ay.kmax; k++) {
    tick_label(buf, sizeof buf, &g->ay, k);
    int w = gt_text_width(buf, s);
    ylw = w > ylw ? w : ylw;
  }
  for (long long k = g->ax.kmin; k <= g->ax.kmax; k++) {
    tick_label(buf, sizeof buf, &g->ax, k);
    int w = gt_text_width(buf, s);
    xlw = w > xlw ? w : xlw;
  }
  int left = g->pad + (has_text(f->ylabel) ? g->th + g->pad : 0) + ylw + g->pad + g->tick;
  int bottom = g->tick + g->pad + g->th + (has_text(f->xlabel) ? g->pad + g->th : 0) + g->pad;
  int top = g->pad + (has_text(f->title) ? GT_FONT_H * g->ts + 2 * g->pad : g->th / 2);
  int right = 2 * g->pad + xlw / 2;

  gt_figure_layout *L = &g->L;
  L->x0 = left;
  L->x1 = (int)c->w - 1 - right;
  L->y0 = top;
  L->y1 = (int)c->h - 1 - bottom;
  if (L->x1 - L->x0 < 19 || L->y1 - L->y0 < 19)
    return -1;
  L->logx = g->ax.log;
  L->logy = g->ay.log;
  L->umin = g->ax.umin;
  L->umax = g->ax.umax;
  L->vmin = g->ay.umin;
  L->vmax = g->ay.umax;
  L->xmin = L->logx ? pow(10.0, L->umin) : L->umin;
  L->xmax = L->logx ? pow(10.0, L->umax) : L->umax;
  L->ymin = L->logy ? pow(10.0, L->vmin) : L->vmin;
  L->ymax = L->logy ? pow(10.0, L->vmax) : L->vmax;
  L->font = s;
  return 0;
}

int gt_figure_layout_compute(const gt_canvas *c, const gt_figure *f, gt_figure_layout *L) {
  fig_ctx g;
  if (!L || fig_prepare(c, f, &g) != 0)
    return -1;
  *L = g.L;
  return 0;
}

static double map_u(const gt_figure_layout *L, double u) {
  return L->x0 + (u - L->umin) / (L->umax - L->umin) * (L->x1 - L->x0);
}

static double map_v(const gt_figure_layout *L, double v) {
  return L->y1 - (v - L->vmin) / (L->vmax - L->vmin) * (L->y1 - L->y0);
}

int gt_plot_map(const gt_figure_layout *L, double x, double y, double *px, double *py) {
  if (!L || !point_ok(L->logx, L->logy, x, y))
    return -1;
  double u = map_u(L, L->logx ? log10(x) : x), v = map_v(L, L->logy ? log10(y) : y);
  if (px)
    *px = u;
  if (py)
    *py = v;
  return 0;
}

static int series_marker(const gt_series *s) {
  if (s->marker > GT_MARK_NONE && s->marker <= GT_MARK_PLUS)
    return s->marker;
  return s->is_line ? GT_MARK_NONE : GT_MARK_CIRCLE;
}

static int label_every(double spacing, int need) {
  if (!(spacing > 0.0))
    return 1;
  double n = ceil(need / spacing);
  return n < 1.0 ? 1 : n > 1e6 ? 1000000 : (int)n;
}

static int is_labelled(long long k, int stride) {
  return ((k % stride) + stride) % stride == 0;
}

#define COL_BLACK 0x000000u
#define COL_TEXT 0x202020u
#define COL_FRAME 0x404040u
#define COL_GRID 0xD4D4D4u
#define COL_GRID_MINOR 0xEDEDEDu
#define COL_WHITE 0xFFFFFFu

static void draw_grid_and_ticks(gt_canvas *c, const fig_ctx *g, const clip_rect *ck, int vertical,
                                int pass) {
  const gt_figure_layout *L = &g->L;
  const axis *a = vertical ? &g->ax : &g->ay;
  int len = vertical ? L->x1 - L->x0 : L->y1 - L->y0;
  double span = a->umax - a->umin;
  double spacing = a->step / span * len;
  char buf[64];
  int s = L->font;
  int need = 0;
  for (long long k = a->kmin; k <= a->kmax; k++) {
    tick_label(buf, sizeof buf, a, k);
    int w = vertical ? gt_text_width(buf, s) + 2 * g->pad : g->th + g->pad;
    need = w > need ? w : need;
  }
  int stride = label_every(spacing, need);
  if (a->log && spacing >= 30.0) { /* minor ticks at 2..9 x 10^k */
    for (double d = floor(a->umin); d < a->umax; d += 1.0)
      for (int m = 2; m <= 9; m++) {
        double u = d + log10((double)m);
        if (u < a->umin || u > a->umax)
          continue;
        long long p = round_px(vertical ? map_u(L, u) : map_v(L, u));
        if (pass == 0) {
          if (vertical)
            fill_clip(c, ck, p, L->y0 + 1, 1, L->y1 - L->y0 - 1, COL_GRID_MINOR);
          else
            fill_clip(c, ck, L->x0 + 1, p, L->x1 - L->x0 - 1, 1, COL_GRID_MINOR);
        } else if (vertical) {
          fill_clip(c, ck, p, L->y1 + 1, 1, g->tick / 2, COL_BLACK);
        } else {
          fill_clip(c, ck, L->x0 - g->tick / 2, p, g->tick / 2, 1, COL_BLACK);
        }
      }
  }
  for (long long k = a->kmin; k <= a->kmax; k++) {
    int lab = is_labelled(k, stride);
    if (!lab && spacing < 4.0)
      continue;
    double u = a->log ? (double)k : (double)k * a->step;
    long long p = round_px(vertical ? map_u(L, u) : map_v(L, u));
    if (pass == 0) {
      if (vertical)
        fill_clip(c, ck, p, L->y0 + 1, 1, L->y1 - L->y0 - 1, COL_GRID);
      else
        fill_clip(c, ck, L->x0 + 1, p, L->x1 - L->x0 - 1, 1, COL_GRID);
      continue;
    }
    if (vertical)
      fill_clip(c, ck, p, L->y1 + 1, 1, g->tick, COL_BLACK);
    else
      fill_clip(c, ck, L->x0 - g->tick, p, g->tick, 1, COL_BLACK);
    if (!lab)
      continue;
    tick_label(buf, sizeof buf, a, k);
    int tw = gt_text_width(buf, s);
    if (vertical)
      text_clip(c, ck, p - tw / 2, L->y1 + 1 + g->tick + g->pad, buf, COL_TEXT, s, 0);
    else
      text_clip(c, ck, L->x0 - g->tick - g->pad - tw, p - g->th / 2, buf, COL_TEXT, s, 0);
  }
}

/* How many of the figure's points and line samples fall inside a box. */
static long legend_cover(const gt_figure *f, const fig_ctx *g, long long bx, long long by,
                         long long bw, long long bh) {
  const gt_figure_layout *L = &g->L;
  double m = g->mark_sz / 2.0;
  double xa = bx - m, xb = bx + bw - 1 + m, ya = by - m, yb = by + bh - 1 + m;
  long n = 0;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *s = &f->series[i];
    double px0 = 0, py0 = 0;
    int prev = 0;
    for (unsigned j = 0; j < s->n; j++) {
      double px = 0, py = 0;
      int ok = gt_plot_map(L, s->x[j], s->y[j], &px, &py) == 0;
      if (ok && px >= xa && px <= xb && py >= ya && py <= yb)
        n++;
      if (ok && prev && s->is_line)
        for (int t = 1; t < 10; t++) {
          double qx = px0 + (px - px0) * t / 10.0, qy = py0 + (py - py0) * t / 10.0;
          if (qx >= xa && qx <= xb && qy >= ya && qy <= yb)
            n++;
        }
      prev = ok;
      px0 = px;
      py0 = py;
    }
  }
  return n;
}

static void draw_legend(gt_canvas *c, const gt_figure *f, const fig_ctx *g, const clip_rect *ck) {
  const gt_figure_layout *L = &g->L;
  int s = L->font, n = 0, maxlw = 0, lpad = g->pad, sample_w = 22 * s;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    if (!has_text(sr->label))
      continue;
    int w = gt_text_width(sr->label, s);
    maxlw = w > maxlw ? w : maxlw;
    n++;
  }
  if (n == 0)
    return;
  int msz = g->mark_sz;
  for (unsigned i = 0; i < f->nseries; i++)
    if (has_text(f->series[i].label) && f->series[i].marker_size > msz)
      msz = f->series[i].marker_size > 64 ? 64 : f->series[i].marker_size;
  long long row_h = (g->th > msz ? g->th : msz) + 2 * s;
  long long bw = lpad + sample_w + lpad + (long long)maxlw + lpad, bh = 2 * lpad + n * row_h;
  long long m = 2 * g->pad;
  long long cx[4] = {L->x1 - m - bw + 1, L->x0 + m, L->x1 - m - bw + 1, L->x0 + m};
  long long cy[4] = {L->y0 + m, L->y0 + m, L->y1 - m - bh + 1, L->y1 - m - bh + 1};
  int best = 0;
  long best_n = -1;
  for (int i = 0; i < 4; i++) {
    long cover = legend_cover(f, g, cx[i], cy[i], bw, bh);
    if (best_n < 0 || cover < best_n) {
      best_n = cover;
      best = i;
    }
  }
  long long bx = cx[best], by = cy[best];
  fill_clip(c, ck, bx, by, bw, bh, COL_WHITE);
  rect_clip(c, ck, bx, by, bw, bh, COL_FRAME);
  int row = 0;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    if (!has_text(sr->label))
      continue;
    long long yc = by + lpad + row * row_h + row_h / 2, xs = bx + lpad;
    if (sr->is_line)
      line_clip(c, ck, (double)xs, (double)yc, (double)(xs + sample_w - 1), (double)yc, sr->rgb,
                sr->line_width > 0 ? sr->line_width : g->line_w);
    int mk = series_marker(sr);
    if (mk != GT_MARK_NONE)
      marker_clip(c, ck, (double)(xs + sample_w / 2), (double)yc, mk,
                  sr->marker_size > 0 ? (sr->marker_size > 64 ? 64 : sr->marker_size) : g->mark_sz,
                  sr->rgb);
    text_clip(c, ck, xs + sample_w + lpad, yc - g->th / 2, sr->label, COL_TEXT, s, 0);
    row++;
  }
}

int gt_plot_figure(gt_canvas *c, const gt_figure *f) {
  fig_ctx g;
  if (!canvas_ok(c) || fig_prepare(c, f, &g) != 0)
    return -1;
  const gt_figure_layout *L = &g.L;
  clip_rect ck = canvas_clip(c), plot = {L->x0, L->y0, L->x1, L->y1};
  int s = L->font;
  gt_canvas_fill(c, COL_WHITE);

  draw_grid_and_ticks(c, &g, &ck, 1, 0);
  draw_grid_and_ticks(c, &g, &ck, 0, 0);
  rect_clip(c, &ck, L->x0, L->y0, L->x1 - L->x0 + 1, L->y1 - L->y0 + 1, COL_BLACK);
  draw_grid_and_ticks(c, &g, &ck, 1, 1);
  draw_grid_and_ticks(c, &g, &ck, 0, 1);

  for (unsigned i = 0; i < f->nseries; i++) { /* lines, then markers on top */
    const gt_series *sr = &f->series[i];
    if (!sr->is_line)
      continue;
    int lw = sr->line_width > 0 ? sr->line_width : g.line_w;
    double px0 = 0, py0 = 0;
    int prev = 0;
    for (unsigned j = 0; j < sr->n; j++) {
      double px = 0, py = 0;
      int ok = gt_plot_map(L, sr->x[j], sr->y[j], &px, &py) == 0;
      if (ok && prev)
        line_clip(c, &plot, px0, py0, px, py, sr->rgb, lw);
      prev = ok;
      px0 = px;
      py0 = py;
    }
  }
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    int mk = series_marker(sr);
    if (mk == GT_MARK_NONE)
      continue;
    int ms = sr->marker_size > 0 ? sr->marker_size : g.mark_sz;
    for (unsigned j = 0; j < sr->n; j++) {
      double px, py;
      if (gt_plot_map(L, sr->x[j], sr->y[j], &px, &py) != 0 || !(px > L->x0 - 0.5) ||
          !(px < L->x1 + 0.5) || !(py > L->y0 - 0.5) || !(py < L->y1 + 0.5))
        continue;
      marker_clip(c, &ck, px, py, mk, ms, sr->rgb);
    }
  }

  draw_legend(c, f, &g, &ck);

  if (has_text(f->title)) {
    int ts = fit_scale(f->title, g.ts, (long long)c->w - 2 * g.pad);
    long long tw = text_width_ll(f->title, ts);
    long long tx = (L->x0 + L->x1 + 1) / 2 - tw / 2;
    if (tw > (long long)c->w - 2 * g.pad) /* too wide even in the smallest letters */
      tx = ((long long)c->w - tw) / 2;
    else if (tx < g.pad)
      tx = g.pad;
    else if (tx + tw > (long long)c->w - g.pad)
      tx = (long long)c->w - g.pad - tw;
    text_clip(c, &ck, tx, g.pad + GT_FONT_H * (g.ts - ts) / 2, f->title, COL_BLACK, ts, 0);
  }
  if (has_text(f->xlabel)) {
    long long tw = text_width_ll(f->xlabel, s);
    text_clip(c, &ck, (L->x0 + L->x1 + 1) / 2 - tw / 2, L->y1 + 1 + g.tick + g.pad + g.th + g.pad,
              f->xlabel, COL_TEXT, s, 0);
  }
  if (has_text(f->ylabel)) {
    long long tw = text_width_ll(f->ylabel, s);
    text_clip(c, &ck, g.pad, (L->y0 + L->y1 + 1) / 2 - tw / 2, f->ylabel, COL_TEXT, s, 1);
  }
  return 0;
}

/* ---- heatmap ---- */

#define HM_BAR_CHARS 9 /* room reserved for a colour bar label */

typedef struct {
  int s, th, pad, ts;
  int cols, rows;
  int left, top, bottom, zlab_h, xlab_h, gap_x, gap_y;
  int bar_gap, bar_w, tick, barlw, minbar;
  long long fixed_w, fixed_h, bar_need_h;
} hm_metrics;

static void hm_metrics_for(int s, unsigned ny, unsigned nz, hm_metrics *m) {
  char buf[32];
  m->s = s;
  m->th = GT_FONT_H * s;
  m->pad = 4 * s;
  m->ts = s + 1;
  m->cols = nz < 4 ? (int)nz : 4;
  m->rows = (int)((nz + (unsigned)m->cols - 1) / (unsigned)m->cols);
  snprintf(buf, sizeof buf, "%u", ny - 1);
  m->left = m->pad + GT_FONT_W * s + m->pad + gt_text_width(buf, s) + m->pad;
  m->top = m->pad + GT_FONT_H * m->ts + 2 * m->pad;
  m->bottom = m->pad + m->th + m->pad;
  m->zlab_h = nz > 1 ? m->th + m->pad : 0;
  m->xlab_h = m->pad + m->th;
  m->gap_x = 4 * m->pad;
  m->gap_y = 2 * m->pad;
  m->bar_gap = 3 * m->pad;
  m->bar_w = 10 * s;
  m->tick = 3 * s;
  m->barlw = (GT_FONT_ADVANCE * HM_BAR_CHARS - 1) * s;
  m->minbar = 6 * m->th;
  long long right =
      m->bar_gap + m->bar_w + 1 + m->tick + m->pad + m->barlw + m->pad + m->th + m->pad;
  m->fixed_w = m->left + (long long)(m->cols - 1) * m->gap_x + right;
  m->fixed_h = m->top + (long long)m->rows * (m->zlab_h + m->xlab_h) +
               (long long)(m->rows - 1) * m->gap_y + m->bottom;
  m->bar_need_h = m->top + m->zlab_h + m->minbar + m->th + m->bottom;
}

static long long hm_used_w(const hm_metrics *m, unsigned nx, long long cell) {
  return m->fixed_w + cell * m->cols * (long long)nx;
}

static long long hm_used_h(const hm_metrics *m, unsigned ny, long long cell) {
  long long h = m->fixed_h + cell * m->rows * (long long)ny;
  return h > m->bar_need_h ? h : m->bar_need_h;
}

int gt_heatmap_layout_compute(unsigned w, unsigned h, unsigned nx, unsigned ny, unsigned nz,
                              gt_heatmap_layout *L) {
  if (!L || w == 0 || h == 0 || w > GT_CANVAS_MAX || h > GT_CANVAS_MAX || nx == 0 || ny == 0 ||
      nx > GT_CANVAS_MAX || ny > GT_CANVAS_MAX || nz > GT_CANVAS_MAX)
    return -1;
  if (nz == 0)
    nz = 1;
  L->y_down = 0;
  hm_metrics m;
  hm_metrics_for(w >= 400 && h >= 300 ? 2 : 1, ny, nz, &m);
  long long cw = ((long long)w - m.fixed_w) / (m.cols * (long long)nx);
  long long ch = ((long long)h - m.fixed_h) / (m.rows * (long long)ny);
  long long cell = cw < ch ? cw : ch;
  if (cell < 2 || (long long)h < m.bar_need_h)
    return -1;
  long long off_x = ((long long)w - hm_used_w(&m, nx, cell)) / 2;
  long long off_y = ((long long)h - hm_used_h(&m, ny, cell)) / 2;
  L->nx = nx;
  L->ny = ny;
  L->nz = nz;
  L->cell = (int)cell;
  L->cols = m.cols;
  L->rows = m.rows;
  L->grid_x = (int)(off_x + m.left);
  L->grid_y = (int)(off_y + m.top + m.zlab_h);
  L->pitch_x = (int)(nx * cell + m.gap_x);
  L->pitch_y = (int)(m.zlab_h + ny * cell + m.xlab_h + m.gap_y);
  L->bar_x = (int)(L->grid_x + m.cols * (long long)nx * cell + (m.cols - 1) * m.gap_x + m.bar_gap);
  L->bar_y = L->grid_y;
  L->bar_w = m.bar_w;
  long long bh = (long long)(m.rows - 1) * L->pitch_y + ny * cell;
  L->bar_h = (int)(bh > m.minbar ? bh : m.minbar);
  L->font = m.s;
  return 0;
}

int gt_heatmap_size(unsigned nx, unsigned ny, unsigned nz, unsigned *w, unsigned *h) {
  if (!w || !h || nx == 0 || ny == 0 || nx > GT_CANVAS_MAX || ny > GT_CANVAS_MAX ||
      nz > GT_CANVAS_MAX)
    return -1;
  if (nz == 0)
    nz = 1;
  hm_metrics m;
  hm_metrics_for(2, ny, nz, &m);
  long long sx = m.cols * (long long)nx, sy = m.rows * (long long)ny;
  long long cell = 480 / (sx > sy ? sx : sy);
  if (cell < 4)
    cell = 4;
  long long fit_w = ((long long)GT_CANVAS_MAX - m.fixed_w) / sx;
  long long fit_h = ((long long)GT_CANVAS_MAX - m.fixed_h) / sy;
  cell = cell < fit_w ? cell : fit_w;
  cell = cell < fit_h ? cell : fit_h;
  if (cell < 2)
    return -1;
  long long uw = hm_used_w(&m, nx, cell), uh = hm_used_h(&m, ny, cell);
  *w = (unsigned)(uw > 400 ? uw : 400);
  *h = (unsigned)(uh > 300 ? uh : 300);
  return 0;
}

void gt_heatmap_cell_rect(const gt_heatmap_layout *L, unsigned x, unsigned y, unsigned z, int *px,
                          int *py, int *side) {
  unsigned col = z % (unsigned)L->cols, row = z / (unsigned)L->cols;
  if (px)
    *px = L->grid_x + (int)col * L->pitch_x + (int)x * L->cell;
  if (py)
    *py = L->grid_y + (int)row * L->pitch_y + (int)(L->y_down ? y : L->ny - 1 - y) * L->cell;
  if (side)
    *side = L->cell;
}

/* Smallest of 1, 2, 5, 10, 20, 50, ... with stride * cell >= need. */
static unsigned index_stride(int cell, int need) {
  unsigned st = 1;
  for (int i = 0; (long long)st * cell < need && st < 100000000u; i++)
    st = (i % 3 == 1) ? st / 2 * 5 : st * 2;
  return st;
}

int gt_heatmap(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
               const char *title, const char *value_label) {
  return gt_heatmap_oriented(c, values, nx, ny, nz, title, value_label, 0);
}

int gt_heatmap_oriented(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
                        const char *title, const char *value_label, int y_down) {
  if (!c || !values || nx == 0 || ny == 0)
    return -1;
  if (nz == 0)
    nz = 1;
  gt_heatmap_layout L;
  int allocated = 0;
  if (!c->rgb) {
    unsigned w = c->w, h = c->h;
    if ((w == 0 || h == 0) && gt_heatmap_size(nx, ny, nz, &w, &h) != 0)
      return -1;
    if (gt_canvas_init(c, w, h, COL_WHITE) != 0)
      return -1;
    allocated = 1;
  }
  if (!canvas_ok(c) || gt_heatmap_layout_compute(c->w, c->h, nx, ny, nz, &L) != 0) {
    if (allocated)
      gt_canvas_free(c);
    return -1;
  }
  L.y_down = y_down != 0;
  gt_canvas_fill(c, COL_WHITE);
  clip_rect ck = canvas_clip(c);
  hm_metrics m;
  hm_metrics_for(L.font, ny, nz, &m);
  int s = L.font, cs = L.cell;
  size_t nodes = (size_t)nx * ny * nz;

  int have = 0;
  double vmin = 0, vmax = 0;
  for (size_t i = 0; i < nodes; i++) {
    double v = values[i];
    if (!isfinite(v))
      continue;
    if (!have || v < vmin)
      vmin = v;
    if (!have || v > vmax)
      vmax = v;
    have = 1;
  }
  double half_span = vmax * 0.5 - vmin * 0.5;

  char buf[64];
  long long grid_w = (long long)nx * cs, grid_h = (long long)ny * cs;
  snprintf(buf, sizeof buf, "%u", nx - 1);
  unsigned xst = index_stride(cs, gt_text_width(buf, s) + 2 * m.pad);
  unsigned yst = index_stride(cs, m.th + m.pad);
  for (unsigned z = 0; z < nz; z++) {
    int gx, gy, side;
    gt_heatmap_cell_rect(&L, 0, y_down ? 0 : ny - 1, z, &gx, &gy, &side);
    for (unsigned y = 0; y < ny; y++)
      for (unsigned x = 0; x < nx; x++) {
        double v = values[x + (size_t)nx * (y + (size_t)ny * z)];
        uint32_t col = GT_HEATMAP_NODATA;
        if (isfinite(v))
          col = gt_colormap(half_span > 0.0 ? (v * 0.5 - vmin * 0.5) / half_span : 0.5);
        int px, py;
        gt_heatmap_cell_rect(&L, x, y, z, &px, &py, &side);
        fill_clip(c, &ck, px, py, side, side, col);
      }
    rect_clip(c, &ck, gx - 1, gy - 1, grid_w + 2, grid_h + 2, COL_FRAME);
    if (nz > 1) {
      snprintf(buf, sizeof buf, "z = %u", z);
      long long tw = gt_text_width(buf, s);
      text_clip(c, &ck, gx + grid_w / 2 - tw / 2, gy - m.zlab_h, buf, COL_TEXT, s, 0);
    }
    for (unsigned x = 0; x < nx; x += xst) {
      snprintf(buf, sizeof buf, "%u", x);
      long long tw = gt_text_width(buf, s);
      text_clip(c, &ck, gx + (long long)x * cs + cs / 2 - tw / 2, gy + grid_h + m.pad, buf,
                COL_TEXT, s, 0);
    }
    if (z % (unsigned)L.cols == 0)
      for (unsigned y = 0; y < ny; y += yst) {
        snprintf(buf, sizeof buf, "%u", y);
        long long tw = gt_text_width(buf, s);
        text_clip(c, &ck, gx - m.pad - tw,
                  gy + (long long)(y_down ? y : ny - 1 - y) * cs + cs / 2 - m.th / 2, buf, COL_TEXT,
                  s, 0);
      }
  }
  long long block_w = (long long)L.cols * nx * cs + (long long)(L.cols - 1) * m.gap_x;
  long long block_bottom = L.grid_y + (long long)(L.rows - 1) * L.pitch_y + grid_h;
  text_clip(c, &ck, L.grid_x + block_w / 2 - GT_FONT_W * s / 2, block_bottom + m.xlab_h + m.pad,
            "x", COL_TEXT, s, 0);
  text_clip(c, &ck, L.grid_x - m.left + m.pad, (L.grid_y + block_bottom) / 2 - m.th / 2, "y",
            COL_TEXT, s, 0);

  /* colour bar: max at the top */
  for (int j = 0; j < L.bar_h; j++) {
    double t = L.bar_h > 1 ? (double)(L.bar_h - 1 - j) / (L.bar_h - 1) : 1.0;
    fill_clip(c, &ck, L.bar_x, (long long)L.bar_y + j, L.bar_w, 1, gt_colormap(t));
  }
  rect_clip(c, &ck, L.bar_x - 1, L.bar_y - 1, L.bar_w + 2, L.bar_h + 2, COL_FRAME);
  long long lx = (long long)L.bar_x + L.bar_w + 1 + m.tick + m.pad, lw = 0;
  for (int i = 0; i < 3; i++) {
    long long yy = L.bar_y + (long long)(L.bar_h - 1) * i / 2; /* top, middle, bottom */
    double v = i == 0 ? vmax : i == 1 ? vmin * 0.5 + vmax * 0.5 : vmin;
    if (have)
      fmt_num(buf, sizeof buf, v);
    else
      snprintf(buf, sizeof buf, "-");
    fill_clip(c, &ck, (long long)L.bar_x + L.bar_w + 1, yy, m.tick, 1, COL_FRAME);
    text_clip(c, &ck, lx, yy - m.th / 2, buf, COL_TEXT, s, 0);
    lw = gt_text_width(buf, s) > lw ? gt_text_width(buf, s) : lw;
  }
  if (has_text(value_label)) {
    long long tw = text_width_ll(value_label, s);
    text_clip(c, &ck, lx + (lw < m.barlw ? lw : m.barlw) + 2 * m.pad,
              L.bar_y + L.bar_h / 2 - tw / 2, value_label, COL_TEXT, s, 1);
  }
  if (has_text(title)) {
    int ts = fit_scale(title, m.ts, (long long)c->w - 2 * m.pad);
    long long tw = text_width_ll(title, ts);
    text_clip(c, &ck, ((long long)c->w - tw) / 2,
              L.grid_y - m.zlab_h - m.top + m.pad + GT_FONT_H * (m.ts - ts) / 2, title, COL_BLACK,
              ts, 0);
  }
  return 0;
}
