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

#if GT_HOST_FAST || GT_M68K_KERNELS
/* the reference for the host's and the 68000's own forms */
uint16_t gt_isqrt32_bitwise(uint32_t x) {
#else
uint16_t gt_isqrt32(uint32_t x) {
#endif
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
/* ceil(16 sqrt(i + 1)) for i = 64..255: a root of the top 8 bits of x
 * (shifted left an even number of places), from above, within 1.6% */
static const uint16_t root_start[192] = {
    129, 130, 131, 132, 133, 134, 135, 136, 137, 138, 139, 140, 141, 142, 143, 144, 144, 145,
    146, 147, 148, 149, 150, 151, 151, 152, 153, 154, 155, 156, 156, 157, 158, 159, 160, 160,
    161, 162, 163, 164, 164, 165, 166, 167, 168, 168, 169, 170, 171, 171, 172, 173, 174, 174,
    175, 176, 176, 177, 178, 179, 179, 180, 181, 182, 182, 183, 184, 184, 185, 186, 186, 187,
    188, 188, 189, 190, 190, 191, 192, 192, 193, 194, 194, 195, 196, 196, 197, 198, 198, 199,
    200, 200, 201, 202, 202, 203, 204, 204, 205, 205, 206, 207, 207, 208, 208, 209, 210, 210,
    211, 212, 212, 213, 213, 214, 215, 215, 216, 216, 217, 218, 218, 219, 219, 220, 220, 221,
    222, 222, 223, 223, 224, 224, 225, 226, 226, 227, 227, 228, 228, 229, 230, 230, 231, 231,
    232, 232, 233, 233, 234, 235, 235, 236, 236, 237, 237, 238, 238, 239, 239, 240, 240, 241,
    242, 242, 243, 243, 244, 244, 245, 245, 246, 246, 247, 247, 248, 248, 249, 249, 250, 250,
    251, 251, 252, 252, 253, 253, 254, 254, 255, 255, 256, 256,
};

/* Newton's method: from any r > 0 the step r' = floor((r + floor(x / r)) /
 * 2) gives r' >= floor(sqrt(x)), and from within 1.6% above the root three
 * steps leave r at floor(sqrt(x)) or one above it (the relative error
 * goes 1.6e-2, 1.3e-4, 8.2e-9, 3.4e-17), which the last line mends: the
 * exact floor whatever the start. Divides are cheap on the host. */
uint32_t gt_isqrt64(uint64_t x) {
  if (x < 2)
    return (uint32_t)x;
  unsigned e = (unsigned)__builtin_clzll(x) & ~1u; /* x << e in [2^62, 2^64) */
  uint64_t r = ((uint64_t)root_start[((x << e) >> 56) - 64] << 24) >> (e / 2);
  for (int k = 0; k < 3; k++)
    r = (r + x / r) >> 1;
  while ((unsigned __int128)r * r > x)
    r--;
  return (uint32_t)r;
}

/* The same start, two Newton steps in 32 bits (1.6e-2, 1.3e-4, 8.2e-9 of
 * the root: then floor(sqrt(x)) or one above it), mended: the unit
 * vector's length takes one per direction (gt_fx_unit). */
uint16_t gt_isqrt32(uint32_t x) {
  if (x < 2)
    return (uint16_t)x;
  unsigned e = (unsigned)__builtin_clz(x) & ~1u; /* x << e in [2^30, 2^32) */
  uint32_t r = ((uint32_t)root_start[((x << e) >> 24) - 64] << 8) >> (e / 2);
  for (int k = 0; k < 2; k++)
    r = (r + x / r) >> 1;
  while ((uint64_t)r * r > x)
    r--;
  return (uint16_t)r;
}

#endif
#if GT_HOST_FAST || GT_M68K_KERNELS
/* the reference for the host's and the 68000's own forms */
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
