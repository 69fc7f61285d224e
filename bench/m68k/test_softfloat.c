/*
 * test_softfloat.c - host-side test of bench/m68k/softfloat68k.c.
 *
 * The 68000 soft-float routines are plain C, so the same source compiled
 * natively (-DSF68K_HOST: sf68k_* names) can be held against the host's
 * hardware float, which is IEEE-754 single precision with round to
 * nearest-even (x86-64 SSE, no flush-to-zero). Every result is compared
 * bit for bit; where the host gives a NaN, any NaN is accepted (NaN
 * payloads and signs are not specified by IEEE).
 *
 * Inputs (fixed seed, so every run is the same), per operation:
 *  - every pair of a list of special values (zeros, subnormal and normal
 *    boundaries, 1, the largest finite value, infinities, NaNs);
 *  - uniformly random bit patterns (all exponents, subnormals, NaNs);
 *  - random pairs with nearby exponents (cancellation and alignment in
 *    add/sub, near-ties, products and quotients close to the overflow
 *    and underflow thresholds);
 *  - random "ray tracer" values (magnitudes 1e-3 .. 1e6).
 * The run prints one line per operation with the number of cases, and
 * exits non-zero on the first mismatch (after printing it).
 *
 * Build: cc -std=c99 -O2 -fno-math-errno -DSF68K_HOST -Ibench/m68k \
 *           bench/m68k/test_softfloat.c bench/m68k/softfloat68k.c -lm
 * (bench/m68k/bench.mk does this).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "softfloat68k.h"

#define RANDOM_CASES 200000 /* per operation and kind; the brief asks for >= 10^5 */

static uint64_t rng_state = 0x5eed68000ull;

static uint64_t rnd64(void) { /* splitmix64 */
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

static uint32_t rnd32(void) {
  return (uint32_t)(rnd64() >> 32);
}

static uint32_t bits(float f) {
  uint32_t u;
  memcpy(&u, &f, 4);
  return u;
}

static float flt(uint32_t u) {
  float f;
  memcpy(&f, &u, 4);
  return f;
}

static const uint32_t specials[] = {
    0x00000000u, 0x80000000u, 0x00000001u, 0x80000001u, 0x00000002u, 0x007FFFFFu, 0x807FFFFFu,
    0x00800000u, 0x80800000u, 0x00800001u, 0x00FFFFFFu, 0x01000000u, 0x33800000u, 0x34000000u,
    0x3F7FFFFFu, 0x3F800000u, 0xBF800000u, 0x3F800001u, 0x3FFFFFFFu, 0x40000000u, 0x4B000000u,
    0x4B7FFFFFu, 0x4B800000u, 0x4EFFFFFFu, 0x4F000000u, 0xCF000000u, 0xCF000001u, 0x4F800000u,
    0x7F000000u, 0x7F7FFFFFu, 0xFF7FFFFFu, 0x7F800000u, 0xFF800000u, 0x7FC00000u, 0xFFC00000u,
    0x7F800001u, 0x7FBFFFFFu, 0x00400000u, 0x1F800000u, 0x5F800000u, 0x20000000u, 0x60000000u};
#define NSPECIAL (sizeof specials / sizeof specials[0])

/* a random float near 2^e (e unbiased), random sign and fraction */
static uint32_t near_exp(int e) {
  int be = e + 127;
  if (be < 0)
    be = 0;
  if (be > 254)
    be = 254;
  return (rnd32() & 0x807FFFFFu) | ((uint32_t)be << 23);
}

/* a "ray tracer" value: magnitude 1e-3 .. 1e6, random sign */
static uint32_t scene_value(void) {
  int e = (int)(rnd32() % 31u) - 10; /* 2^-10 .. 2^20 */
  return near_exp(e);
}

enum { OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_SQRT, OP_CMP, OP_COUNT };
static const char *const op_name[OP_COUNT] = {"add", "sub", "mul", "div", "sqrt", "compare"};

static long failures;

static int same_result(uint32_t want, uint32_t got) {
  if (isnan(flt(want)))
    return isnan(flt(got));
  return want == got;
}

static void report(const char *what, uint32_t a, uint32_t b, uint32_t want, uint32_t got) {
  if (failures++ < 10)
    fprintf(stderr, "FAIL %s a=%08x b=%08x: host %08x, soft-float %08x\n", what, (unsigned)a,
            (unsigned)b, (unsigned)want, (unsigned)got);
}

static void check_pair(int op, uint32_t a, uint32_t b) {
  float fa = flt(a), fb = flt(b);
  uint32_t want, got;
  switch (op) {
  case OP_ADD:
    want = bits(fa + fb);
    got = bits(sf68k_addsf3(fa, fb));
    break;
  case OP_SUB:
    want = bits(fa - fb);
    got = bits(sf68k_subsf3(fa, fb));
    break;
  case OP_MUL:
    want = bits(fa * fb);
    got = bits(sf68k_mulsf3(fa, fb));
    break;
  case OP_DIV:
    want = bits(fa / fb);
    got = bits(sf68k_divsf3(fa, fb));
    break;
  case OP_SQRT:
    want = bits(sqrtf(fa));
    got = bits(sf68k_sqrtf(fa));
    break;
  default: {
    /* each libcall's sign convention against the C operator */
    int ok = (sf68k_eqsf2(fa, fb) == 0) == (fa == fb) && (sf68k_nesf2(fa, fb) != 0) == (fa != fb) &&
             (sf68k_ltsf2(fa, fb) < 0) == (fa < fb) && (sf68k_lesf2(fa, fb) <= 0) == (fa <= fb) &&
             (sf68k_gtsf2(fa, fb) > 0) == (fa > fb) && (sf68k_gesf2(fa, fb) >= 0) == (fa >= fb) &&
             (sf68k_unordsf2(fa, fb) != 0) == (isnan(fa) || isnan(fb));
    if (!ok)
      report("compare", a, b, 1, 0);
    return;
  }
  }
  if (!same_result(want, got))
    report(op_name[op], a, b, want, got);
}

static long run_op(int op) {
  long n = 0;
  for (unsigned i = 0; i < NSPECIAL; i++)
    for (unsigned j = 0; j < NSPECIAL; j++, n++)
      check_pair(op, specials[i], specials[j]);
  for (long i = 0; i < RANDOM_CASES; i++, n++) /* any bit pattern */
    check_pair(op, rnd32(), rnd32());
  for (long i = 0; i < RANDOM_CASES; i++, n++) { /* nearby exponents */
    int e = (int)(rnd32() % 300u) - 150;
    int d = (int)(rnd32() % 61u) - 30;
    uint32_t a = near_exp(e), b = near_exp(e + d);
    if (rnd32() & 1u) /* sometimes b differs from a in a few low bits only */
      b = (a & 0xFFFFFF00u) | (rnd32() & 0xFFu);
    check_pair(op, a, b);
  }
  for (long i = 0; i < RANDOM_CASES; i++, n++) { /* near overflow/underflow of products */
    int e = (int)(rnd32() % 2u) ? 64 + (int)(rnd32() % 10u) : -64 - (int)(rnd32() % 30u);
    uint32_t a = near_exp(e), b = near_exp(op == OP_DIV ? -e : e);
    check_pair(op, a, b);
  }
  for (long i = 0; i < RANDOM_CASES; i++, n++)
    check_pair(op, scene_value(), scene_value());
  return n;
}

static long run_conversions(void) {
  long n = 0;
  static const int32_t ints[] = {0,          1,           -1,        2,         3,
                                 16777215,   16777216,    16777217,  -16777217, 33554431,
                                 2147483647, -2147483647, INT32_MIN, 65535,     -65536};
  for (unsigned i = 0; i < sizeof ints / sizeof ints[0]; i++, n++) {
    uint32_t want = bits((float)ints[i]), got = bits(sf68k_floatsisf(ints[i]));
    if (want != got)
      report("floatsisf", (uint32_t)ints[i], 0, want, got);
  }
  for (long i = 0; i < RANDOM_CASES; i++, n += 2) {
    uint32_t u = rnd32() >> (rnd32() % 32u);
    int32_t s = (int32_t)(rnd32() >> (rnd32() % 32u));
    uint32_t want = bits((float)s), got = bits(sf68k_floatsisf(s));
    if (want != got)
      report("floatsisf", (uint32_t)s, 0, want, got);
    want = bits((float)u);
    got = bits(sf68k_floatunsisf(u));
    if (want != got)
      report("floatunsisf", u, 0, want, got);
  }
  for (long i = 0; i < RANDOM_CASES; i++, n++) {
    /* in range only: out of range is undefined in C (we saturate) */
    uint32_t a = near_exp((int)(rnd32() % 40u) - 8);
    float f = flt(a);
    if (f > -2147483648.0f && f < 2147483648.0f) {
      int32_t want = (int32_t)f, got = sf68k_fixsfsi(f);
      if (want != got)
        report("fixsfsi", a, 0, (uint32_t)want, (uint32_t)got);
    }
    if (f >= 0.0f && f < 4294967296.0f) {
      uint32_t want = (uint32_t)f, got = sf68k_fixunssfsi(f);
      if (want != got)
        report("fixunssfsi", a, 0, want, got);
    }
  }
  return n;
}

int main(void) {
  long total = 0;
  for (int op = 0; op < OP_COUNT; op++) {
    long n = run_op(op);
    total += n;
    printf("test_softfloat: %-8s %ld cases\n", op_name[op], n);
  }
  long n = run_conversions();
  total += n;
  printf("test_softfloat: %-8s %ld cases\n", "convert", n);
  if (failures) {
    printf("FAIL test_softfloat: %ld mismatches in %ld cases\n", failures, total);
    return 1;
  }
  printf("PASS test_softfloat: %ld cases, all bit-identical to the host's float\n", total);
  return 0;
}
