/* gt_plot.c - see gt_plot.h */
#include "gt_plot.h"
#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_output.h"
#include "gt_utf8.h"
#include "gt_wire.h"

/* Named, not "sans-serif", so the charts do not change with the machine's
 * default font; deps installs fonts-dejavu-core. */
#define FONT_FAMILY "DejaVu Sans"
#define HALF_TURN 3.14159265358979323846

#define COL_BLACK 0x000000u
#define COL_TEXT 0x202020u
#define COL_FRAME 0x404040u
#define COL_GRID 0xDADADAu
#define COL_GRID_MINOR 0xF0F0F0u
#define COL_LEGEND_EDGE 0xB0B0B0u
#define COL_WHITE 0xFFFFFFu

/* ---- canvas ---- */

static int canvas_ok(const gt_canvas *c) {
  return c && c->px && c->w > 0 && c->h > 0 && c->w <= GT_CANVAS_MAX && c->h <= GT_CANVAS_MAX;
}

int gt_canvas_init(gt_canvas *c, unsigned w, unsigned h, uint32_t bg_rgb) {
  if (!c)
    return GT_EINVAL;
  c->w = c->h = 0;
  c->px = NULL;
  /* cairo's RGB24 rows are 4 * w bytes (its stride alignment is 4 bytes) */
  if (w == 0 || h == 0 || w > GT_CANVAS_MAX || h > GT_CANVAS_MAX ||
      cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, (int)w) != (int)(4 * w))
    return GT_EINVAL;
  c->px = malloc((size_t)w * h * sizeof *c->px);
  if (!c->px)
    return GT_ENOMEM;
  c->w = w;
  c->h = h;
  gt_canvas_fill(c, bg_rgb);
  return GT_OK;
}

void gt_canvas_free(gt_canvas *c) {
  if (!c)
    return;
  free(c->px);
  c->px = NULL;
  c->w = c->h = 0;
}

void gt_canvas_fill(gt_canvas *c, uint32_t rgb) {
  if (!canvas_ok(c))
    return;
  size_t n = (size_t)c->w * c->h;
  for (size_t i = 0; i < n; i++)
    c->px[i] = rgb & 0xFFFFFFu;
}

uint32_t gt_get_pixel(const gt_canvas *c, int x, int y) {
  if (!canvas_ok(c) || x < 0 || y < 0 || (unsigned)x >= c->w || (unsigned)y >= c->h)
    return GT_NO_PIXEL;
  return c->px[(size_t)y * c->w + (size_t)x] & 0xFFFFFFu; /* cairo leaves the top byte undefined */
}

int gt_canvas_write_png(const gt_canvas *c, const char *path, char *err, size_t errcap) {
  if (!canvas_ok(c)) {
    snprintf(err, errcap, "%s: empty canvas", path);
    return GT_EINVAL;
  }
  size_t n = (size_t)c->w * c->h;
  uint8_t *rgb = malloc(n * 3);
  if (!rgb) {
    snprintf(err, errcap, "%s: out of memory", path);
    return GT_ENOMEM;
  }
  for (size_t i = 0; i < n; i++) {
    rgb[3 * i] = (uint8_t)(c->px[i] >> 16);
    rgb[3 * i + 1] = (uint8_t)(c->px[i] >> 8);
    rgb[3 * i + 2] = (uint8_t)c->px[i];
  }
  int rc = gt_write_png(path, rgb, c->w, c->h, err, errcap);
  free(rgb);
  return rc;
}

/* ---- cairo ---- */

typedef struct {
  cairo_surface_t *surface;
  cairo_t *cr;
} painter;

static void painter_close(painter *p) {
  if (p->cr)
    cairo_destroy(p->cr);
  if (p->surface) {
    cairo_surface_flush(p->surface);
    cairo_surface_destroy(p->surface);
  }
  p->cr = NULL;
  p->surface = NULL;
}

/* A context on the canvas's pixels, or (c NULL) on a 1 x 1 scratch surface
 * for measuring text. Font options are set here, not left to fontconfig's
 * configuration, so that the pixels do not depend on the machine. */
static int painter_open(painter *p, gt_canvas *c) {
  p->surface = c ? cairo_image_surface_create_for_data((unsigned char *)c->px, CAIRO_FORMAT_RGB24,
                                                       (int)c->w, (int)c->h, (int)(4 * c->w))
                 : cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
  p->cr = NULL;
  if (cairo_surface_status(p->surface) != CAIRO_STATUS_SUCCESS) {
    painter_close(p);
    return GT_EFAIL;
  }
  p->cr = cairo_create(p->surface);
  cairo_font_options_t *fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_SLIGHT);
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_ON);
  cairo_set_font_options(p->cr, fo);
  cairo_font_options_destroy(fo);
  if (cairo_status(p->cr) != CAIRO_STATUS_SUCCESS) {
    painter_close(p);
    return GT_EFAIL;
  }
  return GT_OK;
}

/* The drawing had no error (cairo errors are sticky on the context). */
static int painter_ok(const painter *p) {
  return cairo_status(p->cr) == CAIRO_STATUS_SUCCESS;
}

static void set_rgb(cairo_t *cr, uint32_t rgb) {
  cairo_set_source_rgb(cr, (rgb >> 16 & 255) / 255.0, (rgb >> 8 & 255) / 255.0,
                       (rgb & 255) / 255.0);
}

/* Whole pixels: columns x .. x+w-1, rows y .. y+h-1, exactly rgb. */
static void fill_px(cairo_t *cr, double x, double y, double w, double h, uint32_t rgb) {
  if (w <= 0 || h <= 0)
    return;
  cairo_rectangle(cr, x, y, w, h);
  set_rgb(cr, rgb);
  cairo_fill(cr);
}

/* The 1 px outline round the pixels x .. x+w-1, y .. y+h-1. */
static void frame_px(cairo_t *cr, double x, double y, double w, double h, uint32_t rgb) {
  cairo_rectangle(cr, x + 0.5, y + 0.5, w - 1, h - 1);
  cairo_set_line_width(cr, 1.0);
  set_rgb(cr, rgb);
  cairo_stroke(cr);
}

/* ---- text ---- */

static void set_font(cairo_t *cr, double size, int bold) {
  cairo_select_font_face(cr, FONT_FAMILY, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

static int has_text(const char *s) {
  return s && *s;
}

/* s as cairo accepts it: well-formed UTF-8 kept, each control character
 * and each ill-formed sequence (a Latin-1 file name, say) shown as U+FFFD,
 * since cairo refuses the whole string for one bad byte. Free it; NULL if
 * out of memory. */
static char *drawable(const char *s) {
  const unsigned char *p = (const unsigned char *)s;
  char *out = malloc(3 * strlen(s) + 1), *o = out;
  if (!out)
    return NULL;
  while (*p) {
    int bad = 0, n = gt_utf8_sequence(p, &bad);
    if (n == 0 || *p < 0x20 || *p == 0x7F) {
      memcpy(o, "\xef\xbf\xbd", 3);
      o += 3;
      p += n == 0 ? bad : 1;
    } else {
      memcpy(o, p, (size_t)n);
      o += n;
      p += n;
    }
  }
  *o = 0;
  return out;
}

static double text_w(cairo_t *cr, const char *s) {
  cairo_text_extents_t e;
  char *t = drawable(s);
  if (!t)
    return 0;
  cairo_text_extents(cr, t, &e);
  free(t);
  return e.x_advance;
}

static void show_text(cairo_t *cr, const char *s) {
  char *t = drawable(s);
  if (t)
    cairo_show_text(cr, t);
  free(t);
}

/* Height of a digit above the baseline in the current font: text is
 * centred on the middle of its digits, which is where a tick points. */
static double digit_h(cairo_t *cr) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, "0", &e);
  return -e.y_bearing;
}

enum { ALIGN_LEFT, ALIGN_CENTRE, ALIGN_RIGHT };

static double align_x(double x, double w, int align) {
  return align == ALIGN_CENTRE ? x - w / 2 : align == ALIGN_RIGHT ? x - w : x;
}

/* s with the middle of its digits at height y. */
static void text_at(cairo_t *cr, double x, double y, const char *s, int align, uint32_t rgb) {
  cairo_move_to(cr, align_x(x, text_w(cr, s), align), y + digit_h(cr) / 2);
  set_rgb(cr, rgb);
  show_text(cr, s);
}

/* The same turned a quarter anticlockwise, read upwards, centred on (x, y). */
static void text_up(cairo_t *cr, double x, double y, const char *s, uint32_t rgb) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -HALF_TURN / 2);
  text_at(cr, 0, 0, s, ALIGN_CENTRE, rgb);
  cairo_restore(cr);
}

/* The size at which s fits in avail px: want, or smaller (not under 6 px). */
static double fit_size(cairo_t *cr, const char *s, double want, double avail, int bold) {
  set_font(cr, want, bold);
  double w = text_w(cr, s);
  double size = w > avail && w > 0 ? want * avail / w : want;
  return size < 6.0 ? 6.0 : size;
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
  char *e = strchr(tmp, 'e'); /* "1.5e+08" -> "1.5e8", "2e-05" -> "2e-5" */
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

static double nice_step(double raw) {
  if (!(raw > 0.0) || !isfinite(raw))
    return 1.0;
  double mag = pow(10.0, floor(log10(raw)));
  double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* Decade labels: "10" with the exponent raised in smaller letters. */
#define SUP_SCALE 0.7 /* exponent size */
#define SUP_RISE 0.6  /* its baseline above the base's, in digit heights */

static void exponent_text(char *buf, size_t cap, long long k) {
  /* U+2212 MINUS SIGN: a hyphen is too short beside digits */
  snprintf(buf, cap, "%s%lld", k < 0 ? "\xe2\x88\x92" : "", k < 0 ? -k : k);
}

static double decade_w(cairo_t *cr, long long k, double size) {
  char e[32];
  exponent_text(e, sizeof e, k);
  set_font(cr, size, 0);
  double w = text_w(cr, "10");
  set_font(cr, size * SUP_SCALE, 0);
  w += text_w(cr, e);
  set_font(cr, size, 0);
  return w;
}

/* "10^k" with the middle of "10" at height y. */
static void decade_at(cairo_t *cr, double x, double y, long long k, int align, double size) {
  char e[32];
  exponent_text(e, sizeof e, k);
  double w = decade_w(cr, k, size), dh = digit_h(cr);
  double x0 = align_x(x, w, align), base = y + dh / 2;
  set_rgb(cr, COL_TEXT);
  cairo_move_to(cr, x0, base);
  cairo_show_text(cr, "10");
  double x1 = x0 + text_w(cr, "10");
  set_font(cr, size * SUP_SCALE, 0);
  cairo_move_to(cr, x1, base - SUP_RISE * dh);
  cairo_show_text(cr, e);
  set_font(cr, size, 0);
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
    return GT_EINVAL;
  a->kmin = (long long)kmin;
  a->kmax = (long long)kmax;
  return GT_OK;
}

/* The label of a linear axis' tick k. */
static void tick_text(char *buf, size_t cap, const axis *a, long long k) {
  double v = (double)k * a->step;
  if (k == 0)
    snprintf(buf, cap, "0");
  else if (fmax(fabs(a->umin), fabs(a->umax)) >= 1e7 || a->step < 1e-4)
    fmt_num(buf, cap, v);
  else
    snprintf(buf, cap, "%.*f", a->step >= 1.0 ? 0 : (int)ceil(-log10(a->step) - 1e-9), v);
}

static double tick_w(cairo_t *cr, const axis *a, long long k, double size) {
  if (a->log)
    return decade_w(cr, k, size);
  char buf[64];
  tick_text(buf, sizeof buf, a, k);
  return text_w(cr, buf);
}

static void tick_at(cairo_t *cr, double x, double y, const axis *a, long long k, int align,
                    double size) {
  if (a->log) {
    decade_at(cr, x, y, k, align, size);
    return;
  }
  char buf[64];
  tick_text(buf, sizeof buf, a, k);
  text_at(cr, x, y, buf, align, COL_TEXT);
}

static int point_ok(int logx, int logy, double x, double y) {
  return isfinite(x) && isfinite(y) && (!logx || x > 0.0) && (!logy || y > 0.0);
}

typedef struct {
  gt_figure_layout L;
  axis ax, ay;
  double fs, label_fs, title_fs; /* tick labels, axis labels, title */
  double dh, pad, tick;          /* digit height of the tick labels; spacing; tick length */
  double line_w, mark_sz;
  double xlab_top;     /* height of an x tick label above its digits' middle */
  double legend_row_h; /* set by legend_place */
} fig_ctx;

static void legend_place(cairo_t *cr, const gt_figure *f, fig_ctx *g);

/* The range of the drawable points (in log10 on a log axis), *have 0 if
 * there is none. GT_EINVAL for a series with points and no x or y. */
static int fig_data_range(const gt_figure *f, int *have, double range[4]) {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  *have = 0;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *s = &f->series[i];
    if (s->n > 0 && (!s->x || !s->y))
      return GT_EINVAL;
    for (unsigned j = 0; j < s->n; j++) {
      if (!point_ok(f->logx, f->logy, s->x[j], s->y[j]))
        continue;
      double u = f->logx ? log10(s->x[j]) : s->x[j], v = f->logy ? log10(s->y[j]) : s->y[j];
      if (!*have || u < xmin)
        xmin = u;
      if (!*have || u > xmax)
        xmax = u;
      if (!*have || v < ymin)
        ymin = v;
      if (!*have || v > ymax)
        ymax = v;
      *have = 1;
    }
  }
  range[0] = xmin;
  range[1] = xmax;
  range[2] = ymin;
  range[3] = ymax;
  return GT_OK;
}

/* Font sizes, spacing, line widths and marker sizes in proportion to the
 * canvas, 800 x 600 being the reference. */
static void fig_sizes(unsigned w, unsigned h, fig_ctx *g) {
  double k = fmin(w / 800.0, h / 600.0);
  k = k < 0.6 ? 0.6 : k > 4.0 ? 4.0 : k;
  g->fs = 14.0 * k;
  g->label_fs = 15.0 * k;
  g->title_fs = 17.0 * k;
  g->pad = 5.0 * k;
  g->tick = 6.0 * k;
  g->line_w = fmax(1.0, round(2.0 * k));
  g->mark_sz = fmax(5.0, round(10.0 * k));
}

/* The plot area: the canvas less what the tick labels, axis labels and
 * title measure. GT_EINVAL when under 20 x 20 px is left. */
static int fig_plot_area(cairo_t *cr, unsigned w, unsigned h, const gt_figure *f, fig_ctx *g) {
  set_font(cr, g->fs, 0);
  g->dh = digit_h(cr);
  /* a decade label's exponent rises above its digits */
  g->xlab_top = g->ax.log ? g->dh * (SUP_RISE + SUP_SCALE - 0.5) : g->dh / 2;
  double ylw = 0, xlw = 0;
  for (long long t = g->ay.kmin; t <= g->ay.kmax; t++)
    ylw = fmax(ylw, tick_w(cr, &g->ay, t, g->fs));
  for (long long t = g->ax.kmin; t <= g->ax.kmax; t++)
    xlw = fmax(xlw, tick_w(cr, &g->ax, t, g->fs));
  set_font(cr, g->label_fs, 0);
  double label_h = digit_h(cr) * 1.45; /* with descenders */
  set_font(cr, g->title_fs, 1);
  double title_h = digit_h(cr) * 1.45;

  double left = g->pad + (has_text(f->ylabel) ? label_h + g->pad : 0) + ylw + g->pad + g->tick;
  double bottom = g->tick + g->pad + g->xlab_top + g->dh / 2 + g->pad +
                  (has_text(f->xlabel) ? label_h + g->pad : 0);
  double top = g->pad + (has_text(f->title) ? title_h + 2 * g->pad : g->dh);
  double right = 2 * g->pad + xlw / 2;

  gt_figure_layout *L = &g->L;
  L->x0 = (int)ceil(left);
  L->x1 = (int)w - 1 - (int)ceil(right);
  L->y0 = (int)ceil(top);
  L->y1 = (int)h - 1 - (int)ceil(bottom);
  if (L->x1 - L->x0 < 19 || L->y1 - L->y0 < 19)
    return GT_EINVAL;
  return GT_OK;
}

static int fig_prepare(cairo_t *cr, unsigned w, unsigned h, const gt_figure *f, fig_ctx *g) {
  if (!f || w == 0 || h == 0 || w > GT_CANVAS_MAX || h > GT_CANVAS_MAX ||
      (f->nseries > 0 && !f->series))
    return GT_EINVAL;
  int have;
  double r[4];
  if (fig_data_range(f, &have, r) != GT_OK)
    return GT_EINVAL;
  if (axis_setup(&g->ax, f->logx != 0, have, r[0], r[1], f->xmin, f->xmax) != GT_OK ||
      axis_setup(&g->ay, f->logy != 0, have, r[2], r[3], f->ymin, f->ymax) != GT_OK)
    return GT_EINVAL;
  fig_sizes(w, h, g);
  if (fig_plot_area(cr, w, h, f, g) != GT_OK)
    return GT_EINVAL;
  gt_figure_layout *L = &g->L;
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
  L->font_px = g->fs;
  legend_place(cr, f, g);
  return GT_OK;
}

int gt_figure_layout_compute(const gt_canvas *c, const gt_figure *f, gt_figure_layout *L) {
  fig_ctx g;
  painter p;
  if (!c || !L)
    return GT_EINVAL;
  int rc = painter_open(&p, NULL);
  if (rc != GT_OK)
    return rc;
  rc = fig_prepare(p.cr, c->w, c->h, f, &g);
  painter_close(&p);
  if (rc == GT_OK)
    *L = g.L;
  return rc;
}

static double map_u(const gt_figure_layout *L, double u) {
  return L->x0 + (u - L->umin) / (L->umax - L->umin) * (L->x1 - L->x0);
}

static double map_v(const gt_figure_layout *L, double v) {
  return L->y1 - (v - L->vmin) / (L->vmax - L->vmin) * (L->y1 - L->y0);
}

int gt_plot_map(const gt_figure_layout *L, double x, double y, double *px, double *py) {
  if (!L || !point_ok(L->logx, L->logy, x, y))
    return GT_EINVAL;
  double u = map_u(L, L->logx ? log10(x) : x), v = map_v(L, L->logy ? log10(y) : y);
  if (px)
    *px = u;
  if (py)
    *py = v;
  return GT_OK;
}

static int series_marker(const gt_series *s) {
  if (s->marker > GT_MARK_NONE && s->marker <= GT_MARK_PLUS)
    return s->marker;
  return s->is_line ? GT_MARK_NONE : GT_MARK_CIRCLE;
}

static double series_line_w(const gt_series *s, const fig_ctx *g) {
  return s->line_width > 0 ? (s->line_width > 64 ? 64 : s->line_width) : g->line_w;
}

static double series_mark_sz(const gt_series *s, const fig_ctx *g) {
  return s->marker_size > 0 ? (s->marker_size > 64 ? 64 : s->marker_size) : g->mark_sz;
}

/* A filled marker of side size centred on pixel-centre coordinates (x, y). */
static void marker_at(cairo_t *cr, double x, double y, int shape, double size, uint32_t rgb) {
  double r = size / 2, cx = x + 0.5, cy = y + 0.5, t = fmax(1.0, size / 4);
  cairo_new_path(cr);
  switch (shape) {
  case GT_MARK_CIRCLE:
    cairo_arc(cr, cx, cy, r, 0, 2 * HALF_TURN);
    break;
  case GT_MARK_SQUARE:
    cairo_rectangle(cr, cx - r * 0.9, cy - r * 0.9, 1.8 * r, 1.8 * r);
    break;
  case GT_MARK_TRIANGLE:
    cairo_move_to(cr, cx, cy - r);
    cairo_line_to(cr, cx + r, cy + r * 0.8);
    cairo_line_to(cr, cx - r, cy + r * 0.8);
    cairo_close_path(cr);
    break;
  case GT_MARK_DIAMOND:
    cairo_move_to(cr, cx, cy - r);
    cairo_line_to(cr, cx + r, cy);
    cairo_line_to(cr, cx, cy + r);
    cairo_line_to(cr, cx - r, cy);
    cairo_close_path(cr);
    break;
  case GT_MARK_CROSS:
  case GT_MARK_PLUS: {
    double q = shape == GT_MARK_CROSS ? r * 0.85 : r;
    cairo_set_line_width(cr, t);
    set_rgb(cr, rgb);
    if (shape == GT_MARK_CROSS) {
      cairo_move_to(cr, cx - q, cy - q);
      cairo_line_to(cr, cx + q, cy + q);
      cairo_move_to(cr, cx - q, cy + q);
      cairo_line_to(cr, cx + q, cy - q);
    } else {
      cairo_move_to(cr, cx - q, cy);
      cairo_line_to(cr, cx + q, cy);
      cairo_move_to(cr, cx, cy - q);
      cairo_line_to(cr, cx, cy + q);
    }
    cairo_stroke(cr);
    return;
  }
  default:
    return;
  }
  set_rgb(cr, rgb);
  cairo_fill(cr);
}

/* Clips segment a-b to the box [x0, x1] x [y0, y1] (Liang-Barsky) in
 * double precision, so that cairo's fixed-point coordinates never see a
 * far-away end: 0 if nothing of it is inside. Each clipped end is computed
 * from the nearer end, which keeps it accurate when the other is far. */
static int clip_segment(double *ax, double *ay, double *bx, double *by, double x0, double y0,
                        double x1, double y1) {
  double dx = *bx - *ax, dy = *by - *ay, t0 = 0.0, t1 = 1.0;
  double p[4] = {-dx, dx, -dy, dy}, q[4] = {*ax - x0, x1 - *ax, *ay - y0, y1 - *ay};
  for (int i = 0; i < 4; i++) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0)
        return 0;
      continue;
    }
    double r = q[i] / p[i];
    if (p[i] < 0.0 ? r > t1 : r < t0)
      return 0;
    if (p[i] < 0.0 && r > t0)
      t0 = r;
    if (p[i] > 0.0 && r < t1)
      t1 = r;
  }
  if (!isfinite(dx) || !isfinite(dy))
    return 0;
  double nax = *ax + t0 * dx, nay = *ay + t0 * dy;
  double nbx = *bx - (1.0 - t1) * dx, nby = *by - (1.0 - t1) * dy;
  *ax = nax, *ay = nay, *bx = nbx, *by = nby;
  return 1;
}

/* How many of the figure's points and line samples fall inside a box. */
static long legend_cover(const gt_figure *f, const fig_ctx *g, double bx, double by, double bw,
                         double bh) {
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
      int ok = gt_plot_map(L, s->x[j], s->y[j], &px, &py) == GT_OK;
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

/* The legend's rows: label, sample line and marker of each labelled series. */
typedef struct {
  double lpad, sample_w, row_h;
} legend_metrics;

static void legend_metrics_for(const fig_ctx *g, legend_metrics *lm) {
  lm->lpad = g->pad * 1.6;
  lm->sample_w = 2.6 * g->fs;
  lm->row_h = 1.5 * g->fs;
}

/* The legend box (in L): in the corner of the plot area that hides the
 * fewest points; none when no series has a label. */
static void legend_place(cairo_t *cr, const gt_figure *f, fig_ctx *g) {
  gt_figure_layout *L = &g->L;
  legend_metrics lm;
  legend_metrics_for(g, &lm);
  int n = 0;
  double maxlw = 0, msz = g->mark_sz;
  set_font(cr, g->fs, 0);
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    if (!has_text(sr->label))
      continue;
    maxlw = fmax(maxlw, text_w(cr, sr->label));
    msz = fmax(msz, series_mark_sz(sr, g));
    n++;
  }
  L->legend_x = L->legend_y = L->legend_w = L->legend_h = 0;
  if (n == 0)
    return;
  lm.row_h = fmax(lm.row_h, msz + g->pad);
  g->legend_row_h = lm.row_h;
  double bw = round(lm.lpad + lm.sample_w + lm.lpad + maxlw + lm.lpad);
  double bh = round(lm.lpad + n * lm.row_h + lm.lpad), m = 2 * g->pad;
  double cx[4] = {L->x1 - m - bw + 1, L->x0 + m, L->x1 - m - bw + 1, L->x0 + m};
  double cy[4] = {L->y0 + m, L->y0 + m, L->y1 - m - bh + 1, L->y1 - m - bh + 1};
  int best = 0;
  long best_n = -1;
  for (int i = 0; i < 4; i++) {
    long cover = legend_cover(f, g, round(cx[i]), round(cy[i]), bw, bh);
    if (best_n < 0 || cover < best_n) {
      best_n = cover;
      best = i;
    }
  }
  L->legend_x = (int)round(cx[best]);
  L->legend_y = (int)round(cy[best]);
  L->legend_w = (int)bw;
  L->legend_h = (int)bh;
}

static void draw_legend(cairo_t *cr, const gt_figure *f, const fig_ctx *g) {
  const gt_figure_layout *L = &g->L;
  if (L->legend_w == 0)
    return;
  legend_metrics lm;
  legend_metrics_for(g, &lm);
  lm.row_h = g->legend_row_h;
  double bx = L->legend_x, by = L->legend_y;
  fill_px(cr, bx, by, L->legend_w, L->legend_h, COL_WHITE);
  frame_px(cr, bx, by, L->legend_w, L->legend_h, COL_LEGEND_EDGE);
  set_font(cr, g->fs, 0);
  int row = 0;
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    if (!has_text(sr->label))
      continue;
    double yc = by + lm.lpad + row * lm.row_h + lm.row_h / 2 - 0.5, xs = bx + lm.lpad;
    if (sr->is_line) {
      cairo_move_to(cr, xs + 0.5, yc + 0.5);
      cairo_line_to(cr, xs + lm.sample_w + 0.5, yc + 0.5);
      cairo_set_line_width(cr, series_line_w(sr, g));
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
      set_rgb(cr, sr->rgb);
      cairo_stroke(cr);
    }
    int mk = series_marker(sr);
    if (mk != GT_MARK_NONE)
      marker_at(cr, xs + lm.sample_w / 2, yc, mk, series_mark_sz(sr, g), sr->rgb);
    text_at(cr, xs + lm.sample_w + lm.lpad, yc + 0.5, sr->label, ALIGN_LEFT, COL_TEXT);
    row++;
  }
}

/* Gridlines (pass 0) or ticks and labels (pass 1) of one axis. */
static void draw_axis(cairo_t *cr, const fig_ctx *g, int vertical, int pass) {
  const gt_figure_layout *L = &g->L;
  const axis *a = vertical ? &g->ax : &g->ay;
  int len = vertical ? L->x1 - L->x0 : L->y1 - L->y0;
  double spacing = a->step / (a->umax - a->umin) * len, need = 0;
  set_font(cr, g->fs, 0);
  for (long long k = a->kmin; k <= a->kmax; k++)
    need = fmax(need, vertical ? tick_w(cr, a, k, g->fs) + 2 * g->pad : 2.2 * g->dh);
  double every = spacing > 0 ? ceil(need / spacing) : 1;
  long long stride = every < 1 ? 1 : every > 1e6 ? 1000000 : (long long)every;
  cairo_set_line_width(cr, 1.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  /* whole pixels, so that 1 px lines are crisp */
#define AXIS_LINE(p, from, to, rgb)                                                                \
  do {                                                                                             \
    double q_ = round(p) + 0.5;                                                                    \
    if (vertical) {                                                                                \
      cairo_move_to(cr, q_, (from));                                                               \
      cairo_line_to(cr, q_, (to));                                                                 \
    } else {                                                                                       \
      cairo_move_to(cr, (from), q_);                                                               \
      cairo_line_to(cr, (to), q_);                                                                 \
    }                                                                                              \
    set_rgb(cr, rgb);                                                                              \
    cairo_stroke(cr);                                                                              \
  } while (0)
  double lo = vertical ? L->y0 + 1 : L->x0 + 1, hi = vertical ? L->y1 : L->x1;
  double out0 = vertical ? L->y1 + 1 : L->x0, tl = g->tick;
  if (a->log && spacing >= 30.0) { /* minor ticks at 2..9 x 10^k */
    for (double d = floor(a->umin); d < a->umax; d += 1.0)
      for (int m = 2; m <= 9; m++) {
        double u = d + log10((double)m);
        if (u < a->umin || u > a->umax)
          continue;
        double p = vertical ? map_u(L, u) : map_v(L, u);
        if (pass == 0)
          AXIS_LINE(p, lo, hi, COL_GRID_MINOR);
        else if (vertical)
          AXIS_LINE(p, out0, out0 + tl / 2, COL_BLACK);
        else
          AXIS_LINE(p, out0 - tl / 2, out0, COL_BLACK);
      }
  }
  for (long long k = a->kmin; k <= a->kmax; k++) {
    int labelled = ((k % stride) + stride) % stride == 0;
    if (!labelled && spacing < 4.0)
      continue;
    double p = vertical ? map_u(L, a->log ? (double)k : (double)k * a->step)
                        : map_v(L, a->log ? (double)k : (double)k * a->step);
    if (pass == 0) {
      AXIS_LINE(p, lo, hi, COL_GRID);
      continue;
    }
    if (vertical)
      AXIS_LINE(p, out0, out0 + tl, COL_BLACK);
    else
      AXIS_LINE(p, out0 - tl, out0, COL_BLACK);
    if (!labelled)
      continue;
    if (vertical)
      tick_at(cr, round(p) + 0.5, L->y1 + 1 + tl + g->pad + g->xlab_top, a, k, ALIGN_CENTRE, g->fs);
    else
      tick_at(cr, L->x0 - tl - g->pad, round(p) + 0.5, a, k, ALIGN_RIGHT, g->fs);
  }
#undef AXIS_LINE
}

static void draw_series(cairo_t *cr, const gt_figure *f, const fig_ctx *g) {
  const gt_figure_layout *L = &g->L;
  double m = 64; /* clip box margin: beyond any line width */
  cairo_save(cr);
  cairo_rectangle(cr, L->x0, L->y0, L->x1 - L->x0 + 1, L->y1 - L->y0 + 1);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (unsigned i = 0; i < f->nseries; i++) { /* lines, then markers on top */
    const gt_series *sr = &f->series[i];
    if (!sr->is_line)
      continue;
    double px0 = 0, py0 = 0, lastx = NAN, lasty = NAN;
    int prev = 0;
    cairo_new_path(cr);
    for (unsigned j = 0; j < sr->n; j++) {
      double px = 0, py = 0;
      int ok = gt_plot_map(L, sr->x[j], sr->y[j], &px, &py) == 0;
      double ax = px0, ay = py0, bx = px, by = py;
      if (ok && prev &&
          clip_segment(&ax, &ay, &bx, &by, L->x0 - m, L->y0 - m, L->x1 + m, L->y1 + m)) {
        if (ax != lastx || ay != lasty) /* a new piece: the polyline broke or was clipped */
          cairo_move_to(cr, ax + 0.5, ay + 0.5);
        cairo_line_to(cr, bx + 0.5, by + 0.5);
        lastx = bx;
        lasty = by;
      }
      prev = ok;
      px0 = px;
      py0 = py;
    }
    cairo_set_line_width(cr, series_line_w(sr, g));
    set_rgb(cr, sr->rgb);
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  for (unsigned i = 0; i < f->nseries; i++) {
    const gt_series *sr = &f->series[i];
    int mk = series_marker(sr);
    if (mk == GT_MARK_NONE)
      continue;
    for (unsigned j = 0; j < sr->n; j++) {
      double px, py; /* a marker whose centre is in the plot area, drawn whole */
      if (gt_plot_map(L, sr->x[j], sr->y[j], &px, &py) != GT_OK || !(px > L->x0 - 0.5) ||
          !(px < L->x1 + 0.5) || !(py > L->y0 - 0.5) || !(py < L->y1 + 0.5))
        continue;
      marker_at(cr, px, py, mk, series_mark_sz(sr, g), sr->rgb);
    }
  }
}

int gt_plot_figure(gt_canvas *c, const gt_figure *f) {
  fig_ctx g;
  painter p;
  if (!canvas_ok(c) || !f)
    return GT_EINVAL;
  int rc = painter_open(&p, c);
  if (rc != GT_OK)
    return rc;
  cairo_t *cr = p.cr;
  rc = fig_prepare(cr, c->w, c->h, f, &g);
  if (rc != GT_OK) {
    painter_close(&p);
    return rc;
  }
  const gt_figure_layout *L = &g.L;
  gt_canvas_fill(c, COL_WHITE);
  cairo_surface_mark_dirty(p.surface);

  draw_axis(cr, &g, 1, 0);
  draw_axis(cr, &g, 0, 0);
  frame_px(cr, L->x0, L->y0, L->x1 - L->x0 + 1, L->y1 - L->y0 + 1, COL_BLACK);
  draw_axis(cr, &g, 1, 1);
  draw_axis(cr, &g, 0, 1);
  draw_series(cr, f, &g);
  draw_legend(cr, f, &g);

  double mid_x = (L->x0 + L->x1 + 1) / 2.0;
  if (has_text(f->title)) {
    double avail = c->w - 2 * g.pad, size = fit_size(cr, f->title, g.title_fs, avail, 1);
    set_font(cr, size, 1);
    double tw = text_w(cr, f->title), tx = mid_x - tw / 2;
    tx = tx + tw > c->w - g.pad ? c->w - g.pad - tw : tx; /* over the plot, inside the canvas */
    tx = tx < g.pad ? (tw > avail ? (c->w - tw) / 2 : g.pad) : tx;
    set_font(cr, g.title_fs, 1);
    double title_mid = g.pad + digit_h(cr) * 0.75;
    set_font(cr, size, 1);
    text_at(cr, tx, title_mid, f->title, ALIGN_LEFT, COL_BLACK);
  }
  set_font(cr, g.label_fs, 0);
  double lh = digit_h(cr);
  if (has_text(f->xlabel))
    text_at(cr, mid_x, c->h - g.pad - lh * 0.95, f->xlabel, ALIGN_CENTRE, COL_TEXT);
  if (has_text(f->ylabel))
    text_up(cr, g.pad + lh * 0.75, (L->y0 + L->y1 + 1) / 2.0, f->ylabel, COL_TEXT);
  int ok = painter_ok(&p);
  painter_close(&p);
  return ok ? GT_OK : GT_EFAIL;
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

/* ---- heatmap ---- */

/* The widest colour bar label fmt_num() writes, reserved beside the bar. */
#define HM_BAR_LABEL "-8.888e-88"

typedef struct {
  double fs, title_fs, pad, dh;
  int cols, rows;
  int left, top, bottom, zlab_h, xlab_h, gap_x, gap_y;
  int bar_gap, bar_w, tick, barlw, minbar;
  long long fixed_w, fixed_h, bar_need_h;
} hm_metrics;

static void hm_metrics_for(cairo_t *cr, double fs, unsigned ny, unsigned nz, hm_metrics *m) {
  char buf[32];
  m->fs = fs;
  m->title_fs = fs * 17.0 / 14.0;
  m->pad = round(fs * 0.35);
  set_font(cr, fs, 0);
  m->dh = digit_h(cr);
  m->cols = nz < 4 ? (int)nz : 4;
  m->rows = (int)((nz + (unsigned)m->cols - 1) / (unsigned)m->cols);
  snprintf(buf, sizeof buf, "%u", ny - 1);
  double lab_h = ceil(fs * 1.2); /* a line of text */
  /* "y", a gap, the widest row index, 2 pad + 1 to the grid's frame */
  m->left = (int)ceil(2 * m->pad + text_w(cr, "y") + 3 * m->pad + text_w(cr, buf) + 2 * m->pad + 1);
  m->top = (int)ceil(m->pad + m->title_fs * 1.2 + 2 * m->pad);
  m->bottom = (int)ceil(m->pad + lab_h + m->pad);
  m->zlab_h = nz > 1 ? (int)(lab_h + m->pad) : 0;
  m->xlab_h = (int)(m->pad + lab_h);
  m->gap_x = (int)round(2.5 * fs);
  m->gap_y = (int)round(1.2 * fs);
  m->bar_gap = (int)round(1.8 * fs);
  m->bar_w = (int)round(1.5 * fs);
  m->tick = (int)round(0.4 * fs);
  m->barlw = (int)ceil(text_w(cr, HM_BAR_LABEL));
  m->minbar = (int)(6 * lab_h);
  long long right =
      m->bar_gap + m->bar_w + m->tick + m->pad + m->barlw + 2 * m->pad + (long long)lab_h + m->pad;
  m->fixed_w = m->left + (long long)(m->cols - 1) * m->gap_x + right;
  m->fixed_h = m->top + (long long)m->rows * (m->zlab_h + m->xlab_h) +
               (long long)(m->rows - 1) * m->gap_y + m->bottom;
  m->bar_need_h = m->top + m->zlab_h + m->minbar + m->xlab_h + m->bottom;
}

static long long hm_used_w(const hm_metrics *m, unsigned nx, long long cell) {
  return m->fixed_w + cell * m->cols * (long long)nx;
}

static long long hm_used_h(const hm_metrics *m, unsigned ny, long long cell) {
  long long h = m->fixed_h + cell * m->rows * (long long)ny;
  return h > m->bar_need_h ? h : m->bar_need_h;
}

static int hm_shape_ok(unsigned nx, unsigned ny, unsigned nz) {
  return nx > 0 && ny > 0 && nx <= GT_CANVAS_MAX && ny <= GT_CANVAS_MAX && nz <= GT_CANVAS_MAX;
}

static int hm_layout(cairo_t *cr, unsigned w, unsigned h, unsigned nx, unsigned ny, unsigned nz,
                     gt_heatmap_layout *L, hm_metrics *m) {
  if (!L || w == 0 || h == 0 || w > GT_CANVAS_MAX || h > GT_CANVAS_MAX || !hm_shape_ok(nx, ny, nz))
    return GT_EINVAL;
  if (nz == 0)
    nz = 1;
  L->y_down = 0;
  hm_metrics_for(cr, w >= 400 && h >= 300 ? 14.0 : 10.0, ny, nz, m);
  long long cw = ((long long)w - m->fixed_w) / (m->cols * (long long)nx);
  long long ch = ((long long)h - m->fixed_h) / (m->rows * (long long)ny);
  long long cell = cw < ch ? cw : ch;
  if (cell < 2 || (long long)h < m->bar_need_h)
    return GT_EINVAL;
  long long off_x = ((long long)w - hm_used_w(m, nx, cell)) / 2;
  long long off_y = ((long long)h - hm_used_h(m, ny, cell)) / 2;
  L->nx = nx;
  L->ny = ny;
  L->nz = nz;
  L->cell = (int)cell;
  L->cols = m->cols;
  L->rows = m->rows;
  L->grid_x = (int)(off_x + m->left);
  L->grid_y = (int)(off_y + m->top + m->zlab_h);
  L->pitch_x = (int)(nx * cell + m->gap_x);
  L->pitch_y = (int)(m->zlab_h + ny * cell + m->xlab_h + m->gap_y);
  L->bar_x =
      (int)(L->grid_x + m->cols * (long long)nx * cell + (m->cols - 1) * m->gap_x + m->bar_gap);
  L->bar_y = L->grid_y;
  L->bar_w = m->bar_w;
  long long bh = (long long)(m->rows - 1) * L->pitch_y + ny * cell;
  L->bar_h = (int)(bh > m->minbar ? bh : m->minbar);
  L->tick_x = L->bar_x + L->bar_w + m->tick + m->pad;
  L->font_px = m->fs;
  return GT_OK;
}

int gt_heatmap_layout_compute(unsigned w, unsigned h, unsigned nx, unsigned ny, unsigned nz,
                              gt_heatmap_layout *L) {
  painter p;
  hm_metrics m;
  int rc = painter_open(&p, NULL);
  if (rc != GT_OK)
    return rc;
  rc = hm_layout(p.cr, w, h, nx, ny, nz, L, &m);
  painter_close(&p);
  return rc;
}

int gt_heatmap_size(unsigned nx, unsigned ny, unsigned nz, unsigned *w, unsigned *h) {
  if (!w || !h || !hm_shape_ok(nx, ny, nz))
    return GT_EINVAL;
  if (nz == 0)
    nz = 1;
  painter p;
  hm_metrics m;
  int rc = painter_open(&p, NULL);
  if (rc != GT_OK)
    return rc;
  hm_metrics_for(p.cr, 14.0, ny, nz, &m);
  painter_close(&p);
  long long sx = m.cols * (long long)nx, sy = m.rows * (long long)ny;
  long long cell = 480 / (sx > sy ? sx : sy);
  if (cell < 4)
    cell = 4;
  long long fit_w = ((long long)GT_CANVAS_MAX - m.fixed_w) / sx;
  long long fit_h = ((long long)GT_CANVAS_MAX - m.fixed_h) / sy;
  cell = cell < fit_w ? cell : fit_w;
  cell = cell < fit_h ? cell : fit_h;
  if (cell < 2)
    return GT_EINVAL;
  long long uw = hm_used_w(&m, nx, cell), uh = hm_used_h(&m, ny, cell);
  *w = (unsigned)(uw > 400 ? uw : 400);
  *h = (unsigned)(uh > 300 ? uh : 300);
  return GT_OK;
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
static unsigned index_stride(int cell, double need) {
  unsigned st = 1;
  for (int i = 0; (double)st * cell < need && st < 100000000u; i++)
    st = (i % 3 == 1) ? st / 2 * 5 : st * 2;
  return st;
}

/* Ticks and labels of the colour bar, at multiples of a 1/2/5 x 10^k step
 * between vmin and vmax (about five of them); the one value when all are
 * equal, at the middle of the bar, whose colour they all have. Returns
 * the width of the widest label. */
static double draw_bar_scale(cairo_t *cr, const gt_heatmap_layout *L, const hm_metrics *m, int have,
                             double vmin, double vmax) {
  char buf[64];
  double x_tick = L->bar_x + L->bar_w, top = L->bar_y + 0.5, span_px = L->bar_h - 1, widest = 0;
  cairo_set_line_width(cr, 1.0);
  set_font(cr, m->fs, 0);
  if (!have || !(vmax > vmin)) {
    double y = round(top + span_px / 2) + 0.5;
    cairo_move_to(cr, x_tick, y);
    cairo_line_to(cr, x_tick + m->tick, y);
    set_rgb(cr, COL_FRAME);
    cairo_stroke(cr);
    if (have)
      fmt_num(buf, sizeof buf, vmin);
    else
      snprintf(buf, sizeof buf, "no data");
    text_at(cr, L->tick_x, y, buf, ALIGN_LEFT, COL_TEXT);
    return text_w(cr, buf);
  }
  /* labels at least 1.4 lines apart */
  double step = nice_step((vmax - vmin) / 5.0);
  while ((vmax - vmin) / step > 1 && step / (vmax - vmin) * span_px < 1.4 * m->fs)
    step = nice_step(step * 1.6);
  for (double k = ceil(vmin / step - 1e-9); k * step <= vmax * (1 + 1e-12); k++) {
    double v = k * step;
    if (fabs(v) < step * 1e-9)
      v = 0.0;
    double y = round(top + (vmax - v) / (vmax - vmin) * span_px) + 0.5;
    cairo_move_to(cr, x_tick, y);
    cairo_line_to(cr, x_tick + m->tick, y);
    set_rgb(cr, COL_FRAME);
    cairo_stroke(cr);
    fmt_num(buf, sizeof buf, v);
    text_at(cr, L->tick_x, y, buf, ALIGN_LEFT, COL_TEXT);
    widest = fmax(widest, text_w(cr, buf));
  }
  return widest;
}

int gt_heatmap(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
               const char *title, const char *value_label) {
  return gt_heatmap_oriented(c, values, nx, ny, nz, title, value_label, 0);
}

/* The cells and labels of slice z. */
static void draw_slice(cairo_t *cr, const gt_heatmap_layout *L, const hm_metrics *m,
                       const double *values, unsigned z, double vmin, double half_span) {
  unsigned nx = L->nx, ny = L->ny;
  int cs = L->cell, gx, gy, side;
  char buf[64];
  gt_heatmap_cell_rect(L, 0, L->y_down ? 0 : ny - 1, z, &gx, &gy, &side);
  for (unsigned y = 0; y < ny; y++)
    for (unsigned x = 0; x < nx; x++) {
      double v = values[x + (size_t)nx * (y + (size_t)ny * z)];
      uint32_t col = GT_HEATMAP_NODATA;
      if (isfinite(v))
        col = gt_colormap(half_span > 0.0 ? (v * 0.5 - vmin * 0.5) / half_span : 0.5);
      int px, py;
      gt_heatmap_cell_rect(L, x, y, z, &px, &py, &side);
      fill_px(cr, px, py, side, side, col);
    }
  double grid_w = (double)nx * cs, grid_h = (double)ny * cs;
  frame_px(cr, gx - 1, gy - 1, grid_w + 2, grid_h + 2, COL_FRAME);
  set_font(cr, m->fs, 0);
  if (L->nz > 1) {
    snprintf(buf, sizeof buf, "z = %u", z);
    text_at(cr, gx + grid_w / 2, gy - m->zlab_h / 2.0 - 1, buf, ALIGN_CENTRE, COL_TEXT);
  }
  snprintf(buf, sizeof buf, "%u", nx - 1);
  unsigned xst = index_stride(cs, text_w(cr, buf) + 2 * m->pad);
  unsigned yst = index_stride(cs, 1.6 * m->dh);
  for (unsigned x = 0; x < nx; x += xst) {
    snprintf(buf, sizeof buf, "%u", x);
    text_at(cr, gx + (double)x * cs + cs / 2.0, gy + grid_h + m->xlab_h / 2.0 + 1, buf,
            ALIGN_CENTRE, COL_TEXT);
  }
  if (z % (unsigned)L->cols == 0)
    for (unsigned y = 0; y < ny; y += yst) {
      snprintf(buf, sizeof buf, "%u", y);
      text_at(cr, gx - 1 - 2 * m->pad, gy + (double)(L->y_down ? y : ny - 1 - y) * cs + cs / 2.0,
              buf, ALIGN_RIGHT, COL_TEXT);
    }
}

/* The canvas to draw on: c as given, or allocated (*allocated set) at
 * c->w x c->h or, with no size, at gt_heatmap_size()'s. */
static int hm_canvas(gt_canvas *c, unsigned nx, unsigned ny, unsigned nz, int *allocated) {
  int rc;
  *allocated = 0;
  if (!c->px) {
    unsigned w = c->w, h = c->h;
    if ((w == 0 || h == 0) && (rc = gt_heatmap_size(nx, ny, nz, &w, &h)) != GT_OK)
      return rc;
    if ((rc = gt_canvas_init(c, w, h, COL_WHITE)) != GT_OK)
      return rc;
    *allocated = 1;
  }
  return GT_OK;
}

/* The smallest and largest finite value; 0 if there is none. */
static int hm_range(const double *values, size_t n, double *vmin, double *vmax) {
  int have = 0;
  *vmin = *vmax = 0;
  for (size_t i = 0; i < n; i++) {
    double v = values[i];
    if (!isfinite(v))
      continue;
    if (!have || v < *vmin)
      *vmin = v;
    if (!have || v > *vmax)
      *vmax = v;
    have = 1;
  }
  return have;
}

/* The axis names "x" below the slices and "y" left of them. */
static void hm_axis_names(cairo_t *cr, const gt_heatmap_layout *L, const hm_metrics *m) {
  double block_w = (double)L->cols * L->nx * L->cell + (double)(L->cols - 1) * m->gap_x;
  double block_bottom = L->grid_y + (double)(L->rows - 1) * L->pitch_y + (double)L->ny * L->cell;
  set_font(cr, m->fs, 0);
  text_at(cr, L->grid_x + block_w / 2, block_bottom + m->xlab_h + m->pad + m->dh / 2 + 1, "x",
          ALIGN_CENTRE, COL_TEXT);
  text_at(cr, L->grid_x - m->left + 2 * m->pad, (L->grid_y + block_bottom) / 2, "y", ALIGN_LEFT,
          COL_TEXT);
}

/* The colour bar with its scale and value_label. */
static void hm_colour_bar(cairo_t *cr, const gt_heatmap_layout *L, const hm_metrics *m, int have,
                          double vmin, double vmax, const char *value_label) {
  /* max at the top row, min at the bottom, one colour a row */
  for (int j = 0; j < L->bar_h; j++) {
    double t = L->bar_h > 1 ? (double)(L->bar_h - 1 - j) / (L->bar_h - 1) : 1.0;
    fill_px(cr, L->bar_x, (double)L->bar_y + j, L->bar_w, 1, gt_colormap(t));
  }
  frame_px(cr, L->bar_x - 1, L->bar_y - 1, L->bar_w + 2, L->bar_h + 2, COL_FRAME);
  double label_w = fmin(draw_bar_scale(cr, L, m, have, vmin, vmax), m->barlw);
  if (has_text(value_label)) {
    set_font(cr, m->fs, 0);
    text_up(cr, L->tick_x + label_w + 2 * m->pad + m->fs * 0.6, L->bar_y + L->bar_h / 2.0,
            value_label, COL_TEXT);
  }
}

/* The title, centred above, smaller if it would not fit the width. */
static void hm_title(cairo_t *cr, const gt_canvas *c, const gt_heatmap_layout *L,
                     const hm_metrics *m, const char *title) {
  double size = fit_size(cr, title, m->title_fs, c->w - 2 * m->pad, 1);
  set_font(cr, m->title_fs, 1);
  double mid = L->grid_y - m->zlab_h - m->top + m->pad + digit_h(cr) * 0.75;
  set_font(cr, size, 1);
  text_at(cr, c->w / 2.0, mid, title, ALIGN_CENTRE, COL_BLACK);
}

int gt_heatmap_oriented(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
                        const char *title, const char *value_label, int y_down) {
  if (!c || !values || nx == 0 || ny == 0)
    return GT_EINVAL;
  if (nz == 0)
    nz = 1;
  int allocated, rc = hm_canvas(c, nx, ny, nz, &allocated);
  if (rc != GT_OK)
    return rc;
  painter p;
  gt_heatmap_layout L;
  hm_metrics m;
  rc = canvas_ok(c) ? painter_open(&p, c) : GT_EINVAL;
  if (rc != GT_OK) {
    if (allocated)
      gt_canvas_free(c);
    return rc;
  }
  rc = hm_layout(p.cr, c->w, c->h, nx, ny, nz, &L, &m);
  if (rc != GT_OK) {
    painter_close(&p);
    if (allocated)
      gt_canvas_free(c);
    return rc;
  }
  cairo_t *cr = p.cr;
  L.y_down = y_down != 0;
  gt_canvas_fill(c, COL_WHITE);
  cairo_surface_mark_dirty(p.surface);
  double vmin, vmax;
  int have = hm_range(values, (size_t)nx * ny * nz, &vmin, &vmax);
  /* halves, so that the span of two huge values of opposite sign is finite */
  double half_span = vmax * 0.5 - vmin * 0.5;
  for (unsigned z = 0; z < nz; z++)
    draw_slice(cr, &L, &m, values, z, vmin, half_span);
  hm_axis_names(cr, &L, &m);
  hm_colour_bar(cr, &L, &m, have, vmin, vmax, value_label);
  if (has_text(title))
    hm_title(cr, c, &L, &m, title);
  int ok = painter_ok(&p);
  painter_close(&p);
  if (!ok && allocated)
    gt_canvas_free(c);
  return ok ? GT_OK : GT_EFAIL;
}

/* ---- timeline: node states against time ---- */

#define TL_BUSY 0x2CA02Cu    /* green */
#define TL_BLOCKED 0xD62728u /* red */
#define TL_IDLE 0xE8E8E8u    /* light grey */

/* The colour of a bucket: the states' colours mixed by their shares. */
static uint32_t tl_colour(const uint32_t s[3]) {
  double total = (double)s[0] + s[1] + s[2];
  if (total <= 0)
    return COL_WHITE;
  const uint32_t col[3] = {TL_BUSY, TL_BLOCKED, TL_IDLE};
  double rgb[3] = {0, 0, 0};
  for (int k = 0; k < 3; k++)
    for (int ch = 0; ch < 3; ch++)
      rgb[ch] += (double)s[k] / total * (double)(col[k] >> (16 - 8 * ch) & 255u);
  uint32_t out = 0;
  for (int ch = 0; ch < 3; ch++)
    out = out << 8 | (uint32_t)(rgb[ch] + 0.5);
  return out;
}

int gt_timeline(gt_canvas *c, unsigned nodes, unsigned buckets, const uint32_t (*state)[3],
                double seconds_per_bucket, const char *title) {
  if (!c || !state || nodes == 0 || buckets == 0 || !(seconds_per_bucket > 0))
    return GT_EINVAL;
  const int left = 64, right = 24, top = 44, bottom = 64;
  int row = nodes <= 60 ? 8 : nodes <= 150 ? 4 : nodes <= 600 ? 1 : 0;
  int plot_h = row ? (int)nodes * row : 600;
  int plot_w = 900;
  int rc = gt_canvas_init(c, (unsigned)(left + plot_w + right), (unsigned)(top + plot_h + bottom),
                          COL_WHITE);
  if (rc != GT_OK)
    return rc;
  painter p;
  if ((rc = painter_open(&p, c)) != GT_OK) {
    gt_canvas_free(c);
    return rc;
  }
  cairo_t *cr = p.cr;
  /* each pixel column and row sums the buckets and nodes that fall in it */
  for (int y = 0; y < plot_h; y++) {
    unsigned n0 = (unsigned)((uint64_t)y * nodes / (unsigned)plot_h);
    unsigned n1 = (unsigned)((uint64_t)(y + 1) * nodes / (unsigned)plot_h);
    if (n1 <= n0)
      n1 = n0 + 1;
    for (int x = 0; x < plot_w; x++) {
      unsigned b0 = (unsigned)((uint64_t)x * buckets / (unsigned)plot_w);
      unsigned b1 = (unsigned)((uint64_t)(x + 1) * buckets / (unsigned)plot_w);
      if (b1 <= b0)
        b1 = b0 + 1;
      uint32_t s[3] = {0, 0, 0};
      uint64_t acc[3] = {0, 0, 0};
      for (unsigned n = n0; n < n1 && n < nodes; n++)
        for (unsigned b = b0; b < b1 && b < buckets; b++)
          for (int k = 0; k < 3; k++)
            acc[k] += state[(size_t)n * buckets + b][k];
      uint64_t mx = acc[0] > acc[1] ? acc[0] : acc[1];
      mx = mx > acc[2] ? mx : acc[2];
      unsigned shift = 0;
      while ((mx >> shift) > UINT32_MAX)
        shift++;
      for (int k = 0; k < 3; k++)
        s[k] = (uint32_t)(acc[k] >> shift);
      fill_px(cr, left + x, top + y, 1, 1, tl_colour(s));
    }
  }
  frame_px(cr, left - 1, top - 1, plot_w + 2, plot_h + 2, COL_FRAME);
  set_font(cr, 12, 0);
  /* time axis: five ticks */
  double total_s = seconds_per_bucket * buckets;
  for (int k = 0; k <= 5; k++) {
    char lab[32];
    double t = total_s * k / 5;
    snprintf(lab, sizeof lab, t >= 100 ? "%.0f" : t >= 10 ? "%.1f" : "%.2f", t);
    int x = left + plot_w * k / 5;
    fill_px(cr, x, top + plot_h + 1, 1, 5, COL_FRAME);
    text_at(cr, x, top + plot_h + 14, lab, ALIGN_CENTRE, COL_TEXT);
  }
  text_at(cr, left + plot_w / 2.0, top + plot_h + 32, "projected time, s (10 MHz 68000s)",
          ALIGN_CENTRE, COL_TEXT);
  char lab[32];
  text_at(cr, left - 6, top + 4, "0", ALIGN_RIGHT, COL_TEXT);
  snprintf(lab, sizeof lab, "%u", nodes - 1);
  text_at(cr, left - 6, top + plot_h - 4, lab, ALIGN_RIGHT, COL_TEXT);
  text_up(cr, left - 30, top + plot_h / 2.0, "node", COL_TEXT);
  /* legend */
  const char *names[3] = {"busy", "blocked (full mailbox)", "idle"};
  const uint32_t cols[3] = {TL_BUSY, TL_BLOCKED, TL_IDLE};
  double lx = left;
  for (int k = 0; k < 3; k++) {
    fill_px(cr, lx, top + plot_h + 44, 12, 12, cols[k]);
    frame_px(cr, lx, top + plot_h + 44, 12, 12, COL_LEGEND_EDGE);
    text_at(cr, lx + 16, top + plot_h + 50, names[k], ALIGN_LEFT, COL_TEXT);
    lx += 16 + text_w(cr, names[k]) + 24;
  }
  if (has_text(title)) {
    set_font(cr, 14, 1);
    text_at(cr, left, 20, title, ALIGN_LEFT, COL_TEXT);
  }
  int ok = painter_ok(&p);
  painter_close(&p);
  if (!ok) {
    gt_canvas_free(c);
    return GT_EFAIL;
  }
  return GT_OK;
}
