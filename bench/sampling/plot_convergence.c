/*
 * plot_convergence.c - the convergence plot of docs/sampling.md from the
 * CSV bench/sampling/convergence.sh writes (sampler,samples,rms lines):
 * RMS error against samples per pixel, log-log, one line per sampler,
 * drawn by the tool's own plot writer (host/gt_plot.c).
 *
 *   build/plot-convergence IN.csv OUT.png "TITLE"
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_plot.h"

#define MAXPTS 16

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: plot-convergence IN.csv OUT.png TITLE\n");
    return 2;
  }
  static const char *const names[] = {"jittered", "regular", "random"};
  static const uint32_t colours[] = {0x1f77b4, 0xd62728, 0x2ca02c};
  static const int marks[] = {GT_MARK_CIRCLE, GT_MARK_SQUARE, GT_MARK_TRIANGLE};
  double x[3][MAXPTS], y[3][MAXPTS];
  unsigned n[3] = {0, 0, 0};
  FILE *f = fopen(argv[1], "r");
  if (!f) {
    perror(argv[1]);
    return 1;
  }
  char line[256], name[64];
  double s, e;
  while (fgets(line, sizeof line, f))
    if (sscanf(line, "%63[^,],%lf,%lf", name, &s, &e) == 3)
      for (int k = 0; k < 3; k++)
        if (!strcmp(name, names[k]) && n[k] < MAXPTS) {
          x[k][n[k]] = s;
          y[k][n[k]++] = e;
        }
  fclose(f);
  gt_series ser[3];
  for (int k = 0; k < 3; k++) {
    memset(&ser[k], 0, sizeof ser[k]);
    ser[k].label = k == 0 ? "jittered (Cook)" : k == 1 ? "regular grid" : "uniform random";
    ser[k].x = x[k];
    ser[k].y = y[k];
    ser[k].n = n[k];
    ser[k].rgb = colours[k];
    ser[k].is_line = 1;
    ser[k].marker = marks[k];
  }
  gt_figure fig;
  memset(&fig, 0, sizeof fig);
  fig.title = argv[3];
  fig.xlabel = "samples per pixel";
  fig.ylabel = "RMS error against the reference (8-bit levels)";
  fig.logx = fig.logy = 1;
  fig.series = ser;
  fig.nseries = 3;
  gt_canvas c;
  char err[256];
  if (gt_canvas_init(&c, 800, 600, 0xFFFFFF) != 0 || gt_plot_figure(&c, &fig) != 0 ||
      gt_canvas_write_png(&c, argv[2], err, sizeof err) != 0) {
    fprintf(stderr, "plot-convergence: cannot draw %s\n", argv[2]);
    gt_canvas_free(&c);
    return 1;
  }
  gt_canvas_free(&c);
  return 0;
}
