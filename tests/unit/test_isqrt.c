/*
 * test_isqrt.c - gt_isqrt32 / gt_isqrt64 are the exact floor of the square
 * root: every x < 2^20, every perfect square r^2 with its neighbours r^2 - 1
 * and r^2 + 1 for all 16-bit r (32-bit) and for random and extreme 32-bit r
 * (64-bit), the ends of the ranges, and 10^6 random inputs of each width
 * with log-uniform magnitudes; on the host, the Newton form against the
 * 68000's bit-by-bit one on 2 * 10^7 more. The check r^2 <= x < (r + 1)^2 is done in
 * unsigned __int128 so it cannot overflow.
 */
#include <stdint.h>
#include <time.h>

#include "gt_isqrt.h"
#include "gt_test.h"

typedef unsigned __int128 u128;

static long checks;

/* the routines under test, counted */
static uint16_t sq32(uint32_t x) {
  checks++;
  return gt_isqrt32(x);
}

static uint32_t sq64(uint64_t x) {
  checks++;
  return gt_isqrt64(x);
}

static int ok32(uint32_t x, uint16_t r) {
  uint64_t lo = (uint64_t)r * r, hi = ((uint64_t)r + 1) * ((uint64_t)r + 1);
  return lo <= x && x < hi;
}

static int ok64(uint64_t x, uint32_t r) {
  u128 lo = (u128)r * r, hi = ((u128)r + 1) * ((u128)r + 1);
  return lo <= x && x < hi;
}

/* random value with a random number of significant bits (0..bits) */
static uint64_t rand_bits(unsigned bits) {
  unsigned b = (unsigned)(gt_test_rand64() % (bits + 1));
  uint64_t x = gt_test_rand64();
  return b == 0 ? 0 : b >= 64 ? x : x & (((uint64_t)1 << b) - 1);
}

static void test_isqrt32_small_exhaustive(void) {
  uint32_t x;
  for (x = 0; x < (1u << 20); x++)
    GT_CHECK(ok32(x, sq32(x)), "x=%lu r=%u", (unsigned long)x, (unsigned)sq32(x));
}

static void test_isqrt64_small_exhaustive(void) {
  uint64_t x;
  for (x = 0; x < (1u << 20); x++)
    GT_CHECK(ok64(x, sq64(x)), "x=%llu", (unsigned long long)x);
}

static void test_isqrt32_squares(void) {
  uint32_t r;
  for (r = 0; r <= 65535u; r++) {
    uint32_t s = r * r;
    GT_CHECK(sq32(s) == r, "isqrt32(%lu^2)", (unsigned long)r);
    if (r > 0)
      GT_CHECK(sq32(s - 1) == r - 1, "isqrt32(%lu^2 - 1)", (unsigned long)r);
    if (s < 0xFFFFFFFFu)
      GT_CHECK(ok32(s + 1, sq32(s + 1)), "isqrt32(%lu^2 + 1)", (unsigned long)r);
  }
  GT_CHECK(sq32(0xFFFFFFFFu) == 65535u, "isqrt32(2^32 - 1)");
  GT_CHECK(sq32(0xFFFE0001u) == 65535u, "isqrt32(65535^2)");
  GT_CHECK(sq32(0xFFFE0000u) == 65534u, "isqrt32(65535^2 - 1)");
  GT_CHECK(sq32(0x80000000u) == 46340u, "isqrt32(2^31)");
  GT_CHECK(sq32(0x40000000u) == 32768u, "isqrt32(2^30)");
}

static void test_isqrt64_squares(void) {
  int i;
  static const uint32_t fixed[] = {0,           1,           2,           3,
                                   65535u,      65536u,      65537u,      0x7FFFFFFFu,
                                   0x80000000u, 0xB504F333u, 0xFFFFFFFEu, 0xFFFFFFFFu};
  for (i = 0; i < 300000; i++) {
    uint32_t r;
    uint64_t s;
    if (i < (int)(sizeof fixed / sizeof fixed[0]))
      r = fixed[i];
    else if (i < 100000)
      r = 0xFFFFFFFFu - (uint32_t)i; /* the top of the range */
    else
      r = (uint32_t)rand_bits(32);
    s = (uint64_t)r * r;
    GT_CHECK(sq64(s) == r, "isqrt64(%lu^2)", (unsigned long)r);
    if (r > 0)
      GT_CHECK(sq64(s - 1) == r - 1, "isqrt64(%lu^2 - 1)", (unsigned long)r);
    if (s < UINT64_MAX)
      GT_CHECK(ok64(s + 1, sq64(s + 1)), "isqrt64(%lu^2 + 1)", (unsigned long)r);
  }
  GT_CHECK(sq64(UINT64_MAX) == 0xFFFFFFFFu, "isqrt64(2^64 - 1)");
  GT_CHECK(sq64(0xFFFFFFFE00000001ull) == 0xFFFFFFFFu, "isqrt64((2^32-1)^2)");
  GT_CHECK(sq64(0xFFFFFFFE00000000ull) == 0xFFFFFFFEu, "isqrt64((2^32-1)^2 - 1)");
  GT_CHECK(sq64((uint64_t)1 << 63) == 3037000499u, "isqrt64(2^63)");
  GT_CHECK(sq64((uint64_t)1 << 62) == 2147483648u, "isqrt64(2^62)");
  /* 64-bit inputs that fit 32 bits agree with the 32-bit routine */
  for (i = 0; i < 100000; i++) {
    uint32_t x = (uint32_t)rand_bits(32);
    GT_CHECK(sq64(x) == sq32(x), "isqrt64(%lu) != isqrt32", (unsigned long)x);
  }
}

static void test_isqrt32_random(void) {
  int i;
  for (i = 0; i < 1000000; i++) {
    /* half full-width, half log-uniform magnitude */
    uint32_t x = (uint32_t)(i & 1 ? gt_test_rand64() >> 32 : rand_bits(32));
    GT_CHECK(ok32(x, sq32(x)), "x=%lu r=%u", (unsigned long)x, (unsigned)sq32(x));
  }
}

static void test_isqrt64_random(void) {
  int i;
  for (i = 0; i < 1000000; i++) {
    uint64_t x = i & 1 ? gt_test_rand64() : rand_bits(64);
    if (i < 64)
      x = UINT64_MAX >> i; /* 2^64 - 1, 2^63 - 1, ... */
    GT_CHECK(ok64(x, sq64(x)), "x=%llu r=%lu", (unsigned long long)x, (unsigned long)sq64(x));
  }
}

#if GT_HOST_FAST
/* The host's gt_isqrt64 (Newton) returns what the 68000's bit-by-bit one
 * does: every x < 2^22, the squares and their neighbours at every width,
 * each power of two and its neighbours, and 4 * 10^6 random inputs. */
static void test_isqrt64_host_matches_bitwise(void) {
  uint64_t x;
  int i;
  for (x = 0; x < (1u << 22); x++)
    GT_CHECK(sq64(x) == gt_isqrt64_bitwise(x), "x=%llu", (unsigned long long)x);
  for (i = 0; i < 64; i++) {
    uint64_t p = (uint64_t)1 << i;
    GT_CHECK(sq64(p) == gt_isqrt64_bitwise(p), "2^%d", i);
    GT_CHECK(sq64(p - 1) == gt_isqrt64_bitwise(p - 1), "2^%d - 1", i);
    GT_CHECK(sq64(p + 1) == gt_isqrt64_bitwise(p + 1), "2^%d + 1", i);
  }
  for (i = 0; i < 4000000; i++) {
    uint32_t r = (uint32_t)rand_bits(32);
    uint64_t s = (uint64_t)r * r, y = i & 1 ? gt_test_rand64() : rand_bits(64);
    GT_CHECK(sq64(y) == gt_isqrt64_bitwise(y), "x=%llu", (unsigned long long)y);
    GT_CHECK(sq64(s) == gt_isqrt64_bitwise(s), "%lu^2", (unsigned long)r);
    if (r > 0)
      GT_CHECK(sq64(s - 1) == gt_isqrt64_bitwise(s - 1), "%lu^2 - 1", (unsigned long)r);
    GT_CHECK(sq64(s + 1) == gt_isqrt64_bitwise(s + 1), "%lu^2 + 1", (unsigned long)r);
  }
}

/* The host's gt_isqrt32 (through its Newton gt_isqrt64) returns what the
 * portable bit-by-bit one does: every x < 2^22, every square r^2 and its
 * neighbours r^2 - 1 and r^2 + 2r (the largest value with root r), and
 * 10^6 random inputs. */
static void test_isqrt32_host_matches_bitwise(void) {
  uint32_t x;
  int i;
  for (x = 0; x < (1u << 22); x++)
    GT_CHECK(gt_isqrt32(x) == gt_isqrt32_bitwise(x), "x=%lu", (unsigned long)x);
  for (x = 1; x < 65536u; x++) {
    uint32_t s = x * x;
    GT_CHECK(gt_isqrt32(s) == gt_isqrt32_bitwise(s), "%lu^2", (unsigned long)x);
    GT_CHECK(gt_isqrt32(s - 1) == gt_isqrt32_bitwise(s - 1), "%lu^2 - 1", (unsigned long)x);
    GT_CHECK(gt_isqrt32(s + 2 * x) == gt_isqrt32_bitwise(s + 2 * x), "%lu^2 + 2r",
             (unsigned long)x);
  }
  for (i = 0; i < 1000000; i++) {
    x = (uint32_t)rand_bits(32);
    GT_CHECK(gt_isqrt32(x) == gt_isqrt32_bitwise(x), "x=%lu", (unsigned long)x);
  }
}
#endif

int main(void) {
  clock_t t0 = clock();
  GT_RUN(test_isqrt32_small_exhaustive);
  GT_RUN(test_isqrt64_small_exhaustive);
  GT_RUN(test_isqrt32_squares);
  GT_RUN(test_isqrt64_squares);
  GT_RUN(test_isqrt32_random);
  GT_RUN(test_isqrt64_random);
#if GT_HOST_FAST
  GT_RUN(test_isqrt64_host_matches_bitwise);
  GT_RUN(test_isqrt32_host_matches_bitwise);
#endif
  fprintf(stderr, "test_isqrt: %ld checked roots, %.2f s\n", checks,
          (double)(clock() - t0) / CLOCKS_PER_SEC);
  GT_TEST_EXIT();
}
