/*
 * gt_test.h - the project's minimal unit-test harness.
 *
 * Each test binary defines test functions and lists them in main() with
 * GT_RUN(fn). A test fails on the first GT_CHECK that does not hold. Each
 * case prints one line, "PASS name" or "FAIL name: why", which
 * tests/run.sh counts; the binary exits non-zero if any case failed.
 */
#ifndef GT_TEST_H
#define GT_TEST_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static int gt_test_failed_cases;
static int gt_test_current_failed;
static const char *gt_test_current_name;

#define GT_CHECK(cond, ...)                                                                        \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      if (!gt_test_current_failed) {                                                               \
        printf("FAIL %s: %s:%d: ", gt_test_current_name, __FILE__, __LINE__);                      \
        printf(__VA_ARGS__);                                                                       \
        printf("\n");                                                                              \
      }                                                                                            \
      gt_test_current_failed = 1;                                                                  \
      return;                                                                                      \
    }                                                                                              \
  } while (0)

#define GT_RUN(fn)                                                                                 \
  do {                                                                                             \
    gt_test_current_name = #fn;                                                                    \
    gt_test_current_failed = 0;                                                                    \
    fn();                                                                                          \
    if (gt_test_current_failed)                                                                    \
      gt_test_failed_cases++;                                                                      \
    else                                                                                           \
      printf("PASS %s\n", #fn);                                                                    \
    fflush(stdout);                                                                                \
  } while (0)

#define GT_TEST_EXIT() return gt_test_failed_cases ? 1 : 0

/* A failure message formatted into gt_test_why, for helpers that check
 * on a test's behalf and hand the reason back up to a GT_CHECK (which can
 * only return from the test function itself). */
static char gt_test_why[1024];
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
static inline const char *
gt_test_fmt(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(gt_test_why, sizeof gt_test_why, fmt, ap);
  va_end(ap);
  return gt_test_why;
}

/* Deterministic PRNG for test inputs (xorshift64*), so failures replay. */
static unsigned long long gt_test_rng_state = 0x9E3779B97F4A7C15ull;
static inline unsigned long long gt_test_rand64(void) {
  unsigned long long x = gt_test_rng_state;
  x ^= x >> 12;
  x ^= x << 25;
  x ^= x >> 27;
  gt_test_rng_state = x;
  return x * 0x2545F4914F6CDD1Dull;
}
/* uniform double in [lo, hi) */
static inline double gt_test_uniform(double lo, double hi) {
  return lo + (hi - lo) * (double)(gt_test_rand64() >> 11) * (1.0 / 9007199254740992.0);
}

#endif
