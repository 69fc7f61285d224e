/*
 * gt_filter.c - the prenormalised filter table (gt_filter.h).
 */
#include "gt_filter.h"
#include <math.h>
#include "gt_sample.h"

static double mitchell(double x) {
  const double b = 1.0 / 3, c = 1.0 / 3;
  x = fabs(x);
  if (x < 1)
    return ((12 - 9 * b - 6 * c) * x * x * x + (-18 + 12 * b + 6 * c) * x * x + (6 - 2 * b)) / 6;
  if (x < 2)
    return ((-b - 6 * c) * x * x * x + (6 * b + 30 * c) * x * x + (-12 * b - 48 * c) * x +
            (8 * b + 24 * c)) /
           6;
  return 0;
}

double gt_filter_value(int filter, double x) {
  double a = fabs(x);
  switch (filter) {
  case GT_FILTER_BOX:
    return a < 0.5 ? 1 : 0;
  case GT_FILTER_TENT:
    return a < 1 ? 1 - a : 0;
  case GT_FILTER_GAUSSIAN:
    return a < 1.5 ? exp(-2 * a * a) - exp(-2 * 1.5 * 1.5) : 0;
  case GT_FILTER_MITCHELL:
    return mitchell(a);
  default:
    return 0;
  }
}

unsigned gt_filter_table(int filter, unsigned k, int16_t *weight) {
  if (filter < 0 || filter >= GT_FILTERS || k < 1 || k > GT_SAMPLE_K_MAX)
    return 0;
  unsigned r = gt_filter_radius((unsigned)filter), taps = 2 * r + 1, n = k * taps;
  double f[GT_FILTER_TABLE_MAX], total = 0;
  for (unsigned e = 0; e < n; e++) {
    unsigned i = e / taps;
    int d = (int)(e % taps) - (int)r;
    double c = (i + 0.5) / k - 0.5;
    f[e] = gt_filter_value(filter, c - d);
  }
  /* a mirror pair (e, n-1-e) takes the mean of its two, so rounding never
   * tells them apart */
  for (unsigned e = 0; e < n; e++)
    total += f[e];
  long base[GT_FILTER_TABLE_MAX], sum = 0;
  double frac[GT_FILTER_TABLE_MAX];
  for (unsigned e = 0; e < n; e++) {
    double v = (f[e] + f[n - 1 - e]) / 2 * GT_FILTER_ONE / total;
    base[e] = (long)floor(v);
    frac[e] = v - (double)base[e];
    sum += base[e];
  }
  long rem = GT_FILTER_ONE - sum; /* >= 0; odd only with a middle entry (n odd) */
  if (rem % 2) {
    base[n / 2]++;
    rem--;
  }
  while (rem > 0) { /* the pair with the largest remainder gets one each */
    unsigned best = 0;
    for (unsigned e = 1; e < (n + 1) / 2; e++)
      if (frac[e] > frac[best] && !(n % 2 && e == n / 2))
        best = e;
    if (n % 2 && best == n / 2)
      break; /* cannot happen: rem < the pairs' count */
    base[best]++;
    base[n - 1 - best]++;
    frac[best] = -1;
    rem -= 2;
  }
  for (unsigned e = 0; e < n; e++)
    weight[e] = (int16_t)base[e];
  return n;
}
