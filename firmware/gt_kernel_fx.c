/*
 * gt_kernel_fx.c - the fixed-point arithmetic that several kernel files
 * call (gt_kernel_fx.h): one copy of each in the image. Formats and error
 * bounds: docs/fixed-point.md.
 *
 * A call into another file costs a little more than one within it: gcc
 * then saves the registers a callee it cannot see might clobber (measured:
 * the cone kernel is 88 bytes larger than when these helpers shared its
 * file). Helpers used by one file only stay static in gt_kernel_fx.h.
 */
#include "gt_kernel.h"

#if !GT_REFERENCE

/* inline on the host (gt_kernel_fx.h); in assembly on the 68000
 * (firmware/port/m68k/gt_fx68k.S) unless GT_M68K_KERNELS is 0 */
#if !GT_HOST_FAST && !GT_M68K_KERNELS
GT_NOINLINE int64_t gt_fx_mul(int32_t a, int32_t b) {
  return (int64_t)a * b;
}

GT_NOINLINE int64_t gt_fx_dot3(const int32_t a[3], const int32_t b[3]) {
  return gt_fx_mul(a[0], b[0]) + gt_fx_mul(a[1], b[1]) + gt_fx_mul(a[2], b[2]);
}
#endif

/* The top bit of m != 0 (gt_fx_normalize, gt_fx_udiv_sat; out of line
 * on the 68000: one copy): on the 68000, which has no bit-scan, a byte and
 * then a bit at a time on 32-bit halves. */
GT_NOINLINE static int top_bit64(uint64_t m) {
#if GT_HOST_FAST
  return 63 - __builtin_clzll(m);
#else
  uint32_t mh = (uint32_t)(m >> 32), x = mh ? mh : (uint32_t)m;
  int top = mh ? 32 : 0;
  while (x >= 0x100u) {
    x >>= 8;
    top += 8;
  }
  while (x > 1u) {
    x >>= 1;
    top++;
  }
  return top;
#endif
}

uint32_t gt_fx_udiv_sat(uint64_t n, uint64_t d) {
  uint32_t dh = (uint32_t)(d >> 32);
  if (!dh)
    return (uint32_t)(n >> 32) >= (uint32_t)d ? 0xFFFFFFFFu : k_udiv64_32(n, (uint32_t)d);
  /* d >= 2^32, shifted right by s (1 to 32) to its top long D >= 2^31:
   * with N = floor(n / 2^s), q' = floor(N / D) is below 2^32, at most
   * q + 2 for q = floor(n / d) (N / D - n / d < n / (d D) < 2^32 / 2^31)
   * and at least q - 1 (n / d - N / D < 2^s / d <= 2^-31); from q' - 2,
   * whose product with d cannot pass n, at most three steps of the
   * remainder bring it to q, for any n (docs/fixed-point.md 6.5) */
  int sh = top_bit64(d) - 31;
  uint32_t q = k_udiv64_32(n >> sh, (uint32_t)(d >> sh));
  q = q > 2 ? q - 2 : 0;
  uint64_t p = (uint64_t)q * d;
  while (n - p >= d) {
    q++;
    p += d;
  }
  return q;
}

/* Each component comes out within 0.5 LSB plus the length's floor error
 * (docs/fixed-point.md). */
int gt_fx_normalize(int64_t v[3], int64_t one, int32_t out[3]) {
  int64_t m = 0; /* the top bit of the largest |v_a|, all the loops below need */
  for (int a = 0; a < 3; a++)
    m |= v[a] < 0 ? -v[a] : v[a];
  if (m == 0)
    return 0;
#if GT_HOST_FAST
  /* the two loops below, each in one step: halving n times rounds toward
   * 0 as one division by 2^n does */
  int top = top_bit64((uint64_t)m);
  if (top > 29) {
    int n = top - 29;
    for (int a = 0; a < 3; a++)
      v[a] = v[a] < 0 ? -(-v[a] >> n) : v[a] >> n;
  } else if (top < 29) {
    int64_t scale = (int64_t)1 << (29 - top);
    for (int a = 0; a < 3; a++)
      v[a] *= scale;
  }
#else
  /* The same with the 68000's tools: one shift of each component (a loop
   * of one-bit 64-bit shifts cost up to 30 rounds of three) */
  int top = top_bit64((uint64_t)m);
  if (top > 29) {
    unsigned sh = (unsigned)(top - 29);
    for (int a = 0; a < 3; a++)
      v[a] = v[a] < 0 ? -(int64_t)((uint64_t)-v[a] >> sh) : (int64_t)((uint64_t)v[a] >> sh);
  } else if (top < 29) {
    unsigned sh = (unsigned)(29 - top);
    for (int a = 0; a < 3; a++) /* |v| < 2^29: a 32-bit shift, the sign kept */
      v[a] = (int64_t)(int32_t)((uint32_t)(int32_t)v[a] << sh);
  }
#endif
  /* |v| < 2^30 now: the squares are 32 x 32 products */
  int32_t w[3] = {(int32_t)v[0], (int32_t)v[1], (int32_t)v[2]};
  int64_t len = (int64_t)gt_isqrt64((uint64_t)gt_fx_dot3(w, w));
  for (int a = 0; a < 3; a++) {
    int32_t aw = w[a] < 0 ? -w[a] : w[a];
    /* len is in [2^29, 2^31) and aw <= len, so the quotient is below
     * 2^31: a 64 / 32-bit division */
    int64_t q = k_udiv64_32((uint64_t)(gt_fx_mul(aw, (int32_t)one) + len / 2), (uint32_t)len);
    if (q > one)
      q = one;
    out[a] = (int32_t)(w[a] < 0 ? -q : q);
  }
  return 1;
}

#if !GT_M68K_KERNELS /* in assembly on the 68000 (firmware/port/m68k/gt_fx68k.S) */
/* Berlin's 16 bits: v rounded to 16-bit magnitudes, its length by a
 * 32-bit root, each component by one 32 / 16-bit division (on the 68000
 * three mulu.w, a gt_isqrt32 and three divu.w, where gt_fx_normalize's
 * 30 bits take 32 x 32 products, a 64-bit root and long divisions).
 * Each component comes out within 1.44 LSB of the exact unit vector's
 * (docs/fixed-point.md, 6.1). */
int gt_fx_unit(int64_t v[3], gt_dirc out[3]) {
  uint64_t mag[3], m = 0;
  for (int a = 0; a < 3; a++) {
    mag[a] = (uint64_t)(v[a] < 0 ? -v[a] : v[a]);
    m |= mag[a];
  }
  if (m == 0)
    return 0;
  uint32_t mh = (uint32_t)(m >> 32);
  int top = top_bit64(m);
  /* w: the largest magnitude in [2^15, 2^16) (rounded to nearest, 2^16
   * taken as 2^16 - 1); S = floor-summed |w|^2 / 4 < 3 2^30 */
  uint16_t w[3];
  uint32_t S = 0;
  for (int a = 0; a < 3; a++) {
    uint32_t u;
    if (top > 15) {
      unsigned sh = (unsigned)top - 15u;
      /* floor((mag + 2^(sh-1)) / 2^sh), as floor(mag / 2^(sh-1)) + 1 halved */
      u = ((mh ? (uint32_t)(mag[a] >> (sh - 1)) : (uint32_t)mag[a] >> (sh - 1)) + 1u) >> 1;
      if (u > 0xFFFFu)
        u = 0xFFFFu;
    } else {
      u = (uint32_t)mag[a] << (15 - top);
    }
    w[a] = (uint16_t)u;
    S += k_mulu16(w[a], w[a]) >> 2;
  }
  /* L = sqrt(S) rounded to nearest (|w| / 2), in [2^14, 56756]: S > r^2
   * + r means S >= (r + 1/2)^2 for integers */
  uint16_t L = gt_isqrt32(S);
  if (k_mulu16(L, L) + L < S)
    L++;
  for (int a = 0; a < 3; a++) {
    /* (w 2^13 + L/2) / L <= 2^14 + 2: one divu.w */
    uint16_t q = k_divu16(((uint32_t)w[a] << 13) + (L >> 1), L);
    if (q > GT_DIR_ONE)
      q = GT_DIR_ONE;
    out[a] = (gt_dirc)(v[a] < 0 ? -(int32_t)q : (int32_t)q);
  }
  return 1;
}
#endif

#if !GT_HOST_FAST /* inline on the host (gt_kernel_fx.h) */
GT_NOINLINE int gt_fx_t_in_range(int64_t t, gt_tval tmin) {
  return (int32_t)(t >> 32) == 0 && (uint32_t)t > (uint32_t)tmin && (uint32_t)t <= GT_T_MAX;
}
#endif

#endif
