/*
 * gt_isqrt.c - bit-by-bit integer square root.
 *
 * The root is built one bit at a time, from the top. With `bit` = 4^k
 * (handling root bit k) and y the root bits found so far (all above bit k),
 * the loop keeps
 *     root == y * 2^(2k+2)   and   rem == x - (y * 2^(k+1))^2,
 * so trying root bit k means comparing rem with (2*y*2^(k+1) + 2^k) * 2^k
 * == root + bit. At the end (k == -1) root == y == floor(sqrt(x)) and
 * rem == x - y^2. root < 2^(k+17) for the 32-bit version (2^(k+33) for the
 * 64-bit one), so root + bit never overflows.
 */
#include "gt_isqrt.h"

uint16_t gt_isqrt32(uint32_t x) {
  uint32_t rem = x, root = 0, bit = (uint32_t)1 << 30;

  while (bit > rem) /* skip the leading zero bit pairs of x */
    bit >>= 2;
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return (uint16_t)root;
}

#if GT_HOST_FAST
/* Newton's method from above: from any r >= floor(sqrt(x)), the step
 * r' = floor((r + floor(x / r)) / 2) never goes below floor(sqrt(x)) and
 * goes down until it gets there, so the first step that does not go down
 * leaves r == floor(sqrt(x)). The start, one step from 2^c >= sqrt(x)
 * (x < 2^(2c)), needs no divide, and is within 25% of the root. */
uint32_t gt_isqrt64(uint64_t x) {
  if (x < 2)
    return (uint32_t)x;
  unsigned c = (65u - (unsigned)__builtin_clzll(x)) / 2u;
  uint64_t r = (((uint64_t)1 << c) + (x >> c)) >> 1;
  for (;;) {
    uint64_t y = (r + x / r) >> 1;
    if (y >= r)
      return (uint32_t)r;
    r = y;
  }
}

uint32_t gt_isqrt64_bitwise(uint64_t x) {
#else
uint32_t gt_isqrt64(uint64_t x) {
#endif
  uint64_t rem = x, root = 0, bit = (uint64_t)1 << 62;

  while (bit > rem)
    bit >>= 2;
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return (uint32_t)root;
}
