/*
 * gt_filter.h - Cook's prenormalised filter table, computed on the host
 * (it needs exp and real numbers, which the nodes do not have) and sent to
 * every node in SAMPLING (protocol/gt_sample.h, docs/sampling.md).
 */
#ifndef GT_FILTER_H
#define GT_FILTER_H

#include <stdint.h>

/* The filter's value at x pixels from a pixel's centre (separable: the
 * 2-D weight is f(x) f(y)): box 1 on |x| < 1/2; tent 1 - |x| on |x| < 1;
 * Gaussian exp(-2 x^2) (sigma 1/2) less its value at 1.5, on |x| < 1.5;
 * Mitchell-Netravali with B = C = 1/3 on |x| < 2. */
double gt_filter_value(int filter, double x);

/* The 1-D table for k samples a side: weight[i * (2R + 1) + d + R] is
 * f(c_i - d) for subpixel i (centre c_i = (i + 1/2)/k - 1/2) and the pixel
 * d away, scaled so that the k * (2R + 1) entries sum to exactly
 * GT_FILTER_ONE, rounded by largest remainder in mirror pairs so the table
 * stays its own mirror. Returns the number of entries, or 0 for a bad
 * filter or k. */
unsigned gt_filter_table(int filter, unsigned k, int16_t *weight);

#endif
