/*
 * gt_plot.h - the host tool's charts, drawn with cairo (docs/analysis.md,
 * "Plots and JSON"): line and scatter figures on linear or log axes (the paper's
 * Figure 2: T_P against N) and a load heatmap of the processor array with a
 * colour bar. Text is anti-aliased DejaVu Sans (cairo's text API through
 * fontconfig); lines and markers are anti-aliased; heatmap cells and the
 * colour bar are filled on whole pixels, so their colours are exact.
 * Write the result with gt_canvas_write_png().
 *
 * Conventions
 *  - Colours are 0xRRGGBB.
 *  - Pixel (i, j) is column i, row j; row 0 is the top row.
 *  - Double coordinates name pixel centres: (x, y) is the centre of pixel
 *    (floor(x + 0.5), floor(y + 0.5)).
 *  - Deterministic: the same calls with the same fonts give the same
 *    pixels. No state of this module; cairo and fontconfig are thread-safe.
 *  - Errors are GT_E* codes (protocol/gt_wire.h): GT_EINVAL for arguments
 *    that cannot be drawn, GT_ENOMEM when pixels cannot be allocated,
 *    GT_EFAIL when cairo fails.
 */
#ifndef GT_PLOT_H
#define GT_PLOT_H

#include <stddef.h>
#include <stdint.h>

/* ---- canvas ---- */

/* Pixel (i, j) is px[j * w + i], 0x00RRGGBB in the low 24 bits: cairo's
 * RGB24 image format, so cairo draws on it in place. */
typedef struct {
  unsigned w, h;
  uint32_t *px;
} gt_canvas;

#define GT_CANVAS_MAX 16384u    /* largest width or height */
#define GT_NO_PIXEL 0xFFFFFFFFu /* gt_get_pixel() outside the canvas */

/* GT_OK, or GT_EINVAL (size 0 or above GT_CANVAS_MAX) or GT_ENOMEM; then
 * c->px is NULL and c->w = c->h = 0. */
int gt_canvas_init(gt_canvas *c, unsigned w, unsigned h, uint32_t bg_rgb);
/* Frees the pixels and zeroes *c; a zeroed canvas may be freed again. */
void gt_canvas_free(gt_canvas *c);
void gt_canvas_fill(gt_canvas *c, uint32_t rgb);
uint32_t gt_get_pixel(const gt_canvas *c, int x, int y); /* GT_NO_PIXEL outside */
/* An 8-bit RGB PNG of the canvas through gt_write_png() (written to a
 * temporary file and renamed into place): GT_OK, or with the message in
 * err GT_EINVAL (an empty canvas), GT_ENOMEM or gt_write_png's code. */
int gt_canvas_write_png(const gt_canvas *c, const char *path, char *err, size_t errcap);

/* ---- figures: series on linear or log axes ---- */

/* Filled markers centred on a point, size = the side of the square they
 * fit in. CROSS is a diagonal x, PLUS an upright +, TRIANGLE points up. */
enum {
  GT_MARK_NONE = 0,
  GT_MARK_CIRCLE,
  GT_MARK_SQUARE,
  GT_MARK_CROSS,
  GT_MARK_TRIANGLE,
  GT_MARK_DIAMOND,
  GT_MARK_PLUS
};

typedef struct {
  const char *label;   /* legend text (UTF-8); NULL or "" leaves it out of the legend */
  const double *x, *y; /* n points */
  unsigned n;
  uint32_t rgb;
  int is_line;     /* 1: a polyline through the points in order */
  int marker;      /* GT_MARK_* at each point; GT_MARK_NONE on a point
                      series (is_line 0) means GT_MARK_CIRCLE */
  int line_width;  /* px; 0 = default (2 px on an 800 x 600 canvas) */
  int marker_size; /* px, at most 64; 0 = default (10 px on 800 x 600) */
} gt_series;

typedef struct {
  const char *title, *xlabel, *ylabel; /* each may be NULL */
  int logx, logy;
  const gt_series *series;
  unsigned nseries;
  /* Optional fixed axis ranges, used as given when min < max (and, on a log
   * axis, min > 0); otherwise the range comes from the data. */
  double xmin, xmax, ymin, ymax;
} gt_figure;

/* Where the plot area is and how data maps onto it. */
typedef struct {
  int x0, y0, x1, y1; /* plot area, inclusive pixel bounds: left, top, right, bottom */
  int logx, logy;
  double xmin, xmax, ymin, ymax; /* data values at the left/right, bottom/top edges */
  double umin, umax, vmin, vmax; /* the same in axis units (log10 on log axes) */
  double font_px;                /* size of the tick labels */
  int legend_x, legend_y;        /* the legend box's top-left pixel ... */
  int legend_w, legend_h;        /* ... and size; 0 x 0 without a labelled series */
} gt_figure_layout;

/*
 * Clears the canvas to white and draws the figure: a frame round the plot
 * area with ticks outside it (every decade on a log axis, labelled 10 with
 * a superscript exponent, minor ticks at 2..9 when there is room; 1/2/5 x
 * 10^k steps on a linear axis), gridlines at the ticks, the series (lines
 * clipped to the plot area, then markers on top), a legend box in the
 * corner of the plot area that hides the fewest points, the title above
 * (smaller if it would not fit the width) and the axis labels (the y label
 * reads upwards). Font sizes scale with the canvas: 14 px tick labels on
 * 800 x 600.
 *
 * Ranges come from the data (or the figure's fixed ranges): a log axis is
 * padded out to whole decades, a linear one to whole tick steps. A point
 * is skipped when a coordinate is not finite, or is <= 0 on a log axis; a
 * polyline breaks at a skipped point. With no drawable point the axes
 * show 1..10 (log) or 0..1 (linear). Points far outside the range are
 * safe; lines to them are clipped in double precision before cairo sees
 * them.
 *
 * Returns GT_OK; GT_EINVAL for a NULL canvas or figure, a series with
 * n > 0 and NULL x or y, a canvas too small for a plot area of 20 x 20 px
 * or a data range that overflows a double; GT_EFAIL when cairo fails.
 */
int gt_plot_figure(gt_canvas *c, const gt_figure *f);
/* The layout gt_plot_figure() uses for this canvas size and figure, without
 * drawing. Same return values. */
int gt_figure_layout_compute(const gt_canvas *c, const gt_figure *f, gt_figure_layout *L);
/* Data (x, y) to pixel coordinates (doubles; the pixel is floor(p + 0.5)).
 * GT_OK, or GT_EINVAL when the point would be skipped (not finite, <= 0 on
 * a log axis); points outside the range map outside the plot area. */
int gt_plot_map(const gt_figure_layout *L, double x, double y, double *px, double *py);

/* ---- load heatmap of the processor array ---- */

/* t in [0, 1] -> a viridis-like ramp from dark purple through blue, teal
 * and green to yellow: 256 levels (t is rounded to k / 255), luminance
 * 0.2126 R + 0.7152 G + 0.0722 B strictly increasing with k. t < 0 or NaN
 * gives the t = 0 colour, t > 1 the t = 1 colour. */
uint32_t gt_colormap(double t);

#define GT_HEATMAP_NODATA 0xC0C0C0u /* cells whose value is not finite */

/* Geometry of a heatmap; depends only on the canvas size and array shape. */
typedef struct {
  unsigned nx, ny, nz;
  int cell;                       /* side of a cell, px (>= 2) */
  int cols, rows;                 /* slices per row (min(nz, 4)), rows of slices */
  int grid_x, grid_y;             /* top-left pixel of slice z = 0 */
  int pitch_x, pitch_y;           /* from one slice to the next along a row / down */
  int bar_x, bar_y, bar_w, bar_h; /* the colour bar: max at the top, min at the bottom */
  int tick_x;                     /* first column of the colour bar's tick labels */
  double font_px;                 /* size of the labels */
  int y_down;                     /* rows drawn top to bottom (set by gt_heatmap_oriented) */
} gt_heatmap_layout;

/*
 * Draws the heatmap of values[i] for node i = x + nx * (y + ny * z): one
 * nx x ny grid for a square array (nz = 1; 0 counts as 1), or nz such
 * grids, slice z labelled "z = k", four to a row. x grows to the right and
 * y upwards within a slice. Cells are coloured by gt_colormap((v - min) /
 * (max - min)) over the finite values (0.5 when they are all equal;
 * GT_HEATMAP_NODATA when not finite). The colour bar on the right runs from
 * min (bottom row) to max (top row), one colour a row, with ticks and
 * labels at round values (1, 2 or 5 x 10^k apart) and value_label reading
 * upwards beside them; title above (smaller if it would not fit), axes "x"
 * and "y" with cell indices.
 *
 * Canvas: if c->px is non-NULL the heatmap is drawn into it, cleared to
 * white, with the largest cells that fit. Otherwise the function allocates
 * it: c->w x c->h if both are non-zero, else a size chosen from the array
 * (cells of max(4, 480 / longest side of the slice grid) px, see
 * gt_heatmap_size()); the caller frees it with gt_canvas_free().
 *
 * Returns GT_OK; GT_EINVAL for NULL c or values, nx or ny 0, cells under
 * 2 px in the given size or a canvas above GT_CANVAS_MAX; GT_ENOMEM;
 * GT_EFAIL when cairo fails. An allocated canvas is freed again.
 */
int gt_heatmap(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
               const char *title, const char *value_label);
/* The same with y growing downwards when y_down is set: the orientation of
 * a rendered image, whose rows run down the array's y axis. */
int gt_heatmap_oriented(gt_canvas *c, const double *values, unsigned nx, unsigned ny, unsigned nz,
                        const char *title, const char *value_label, int y_down);
/* The canvas size gt_heatmap() chooses for this shape: GT_OK, or
 * GT_EINVAL for a shape no canvas holds (GT_EFAIL: cairo failed). */
int gt_heatmap_size(unsigned nx, unsigned ny, unsigned nz, unsigned *w, unsigned *h);
/* The layout gt_heatmap() uses on a w x h canvas: GT_OK, or GT_EINVAL
 * when it does not fit (GT_EFAIL: cairo failed). */
int gt_heatmap_layout_compute(unsigned w, unsigned h, unsigned nx, unsigned ny, unsigned nz,
                              gt_heatmap_layout *L);
/* The pixel rectangle (top-left x, y and side) of node (x, y, z)'s cell. */
void gt_heatmap_cell_rect(const gt_heatmap_layout *L, unsigned x, unsigned y, unsigned z, int *px,
                          int *py, int *side);

/*
 * A timeline of an array's nodes: one row per node (node 0 at the top),
 * time to the right, each pixel the mix of the states (busy green, blocked
 * red, idle grey) of the nodes and time buckets it covers, in proportion
 * to their time. state[node * buckets + b] = {busy, blocked, idle} of node
 * in bucket b. Allocates the canvas (free it with gt_canvas_free). GT_OK,
 * GT_EINVAL, GT_ENOMEM or GT_EFAIL.
 */
int gt_timeline(gt_canvas *c, unsigned nodes, unsigned buckets, const uint32_t (*state)[3],
                double seconds_per_bucket, const char *title);

#endif
