/*
 * test_sort.c - gt_sort_u16 against qsort: random arrays of every size
 * 0..2000 in several key distributions, all short arrays over a small key
 * alphabet, keys-only and with values; checks order, the multiset of
 * (key, value) pairs, determinism, and that nothing outside the array is
 * touched.
 */
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "gt_sort.h"
#include "gt_test.h"

#define MAXN 2000
#define GUARD 8
#define CANARY 0xA5C3u

static uint16_t in_k[MAXN], in_v[MAXN];
static uint16_t buf_k[MAXN + 2 * GUARD], buf_v[MAXN + 2 * GUARD];
static uint16_t again_k[MAXN], again_v[MAXN];
static uint32_t pairs_a[MAXN], pairs_b[MAXN];
static uint16_t ref_k[MAXN];
static long cases_run;

static int cmp_u16(const void *a, const void *b) {
  uint16_t x = *(const uint16_t *)a, y = *(const uint16_t *)b;
  return (x > y) - (x < y);
}

static int cmp_u32(const void *a, const void *b) {
  uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
  return (x > y) - (x < y);
}

enum {
  D_UNIFORM,  /* all 16-bit keys */
  D_FEW,      /* keys from {0..3}: many duplicates */
  D_EXTREME,  /* keys 0 and 65535 only */
  D_EQUAL,    /* all keys equal */
  D_SORTED,   /* ascending */
  D_REVERSE,  /* descending */
  D_HIGHBITS, /* only the top 3 bits vary */
  D_LOWBITS,  /* only the low 3 bits vary (radix passes see equal tops) */
  D_ORGAN,    /* ascending then descending */
  D_NEARLY,   /* sorted with a few swaps */
  D_COUNT
};

static uint16_t rand16(void) {
  return (uint16_t)(gt_test_rand64() >> 48);
}

static void fill(unsigned n, int dist) {
  unsigned i;
  uint16_t base = rand16();
  for (i = 0; i < n; i++) {
    uint16_t k;
    switch (dist) {
    case D_UNIFORM:
      k = rand16();
      break;
    case D_FEW:
      k = (uint16_t)(gt_test_rand64() >> 62);
      break;
    case D_EXTREME:
      k = (gt_test_rand64() >> 63) ? 65535u : 0u;
      break;
    case D_EQUAL:
      k = base;
      break;
    case D_SORTED:
      k = (uint16_t)(i * 65535ul / (n ? n : 1));
      break;
    case D_REVERSE:
      k = (uint16_t)(65535u - i * 65535ul / (n ? n : 1));
      break;
    case D_HIGHBITS:
      k = (uint16_t)((rand16() & 0xE000u) | (base & 0x1FFFu));
      break;
    case D_LOWBITS:
      k = (uint16_t)((base & 0xFFF8u) | (rand16() & 7u));
      break;
    case D_ORGAN:
      k = (uint16_t)(i < n / 2 ? i * 7u : (n - i) * 7u);
      break;
    default:
      k = (uint16_t)i;
      break;
    }
    in_k[i] = k;
    in_v[i] = rand16();
  }
  if (dist == D_NEARLY && n > 1) {
    for (i = 0; i < 1 + n / 50; i++) {
      unsigned a = (unsigned)(gt_test_rand64() % n), b = (unsigned)(gt_test_rand64() % n);
      uint16_t t = in_k[a];
      in_k[a] = in_k[b];
      in_k[b] = t;
    }
  }
}

/* Sorts in_k/in_v (n pairs) both ways and compares; 0 if all good. */
static const char *check_one(unsigned n) {
  unsigned i;
  uint16_t *k = buf_k + GUARD, *v = buf_v + GUARD;

  cases_run++;
  for (i = 0; i < MAXN + 2 * GUARD; i++)
    buf_k[i] = buf_v[i] = CANARY;
  memcpy(k, in_k, n * sizeof *k);
  memcpy(v, in_v, n * sizeof *v);
  gt_sort_u16(k, v, n);
  for (i = 0; i < GUARD; i++)
    if (buf_k[i] != CANARY || buf_v[i] != CANARY || k[n + i] != CANARY || v[n + i] != CANARY)
      return "wrote outside the array";
  for (i = 1; i < n; i++)
    if (k[i - 1] > k[i])
      return "keys not ascending";
  for (i = 0; i < n; i++) {
    pairs_a[i] = (uint32_t)in_k[i] << 16 | in_v[i];
    pairs_b[i] = (uint32_t)k[i] << 16 | v[i];
  }
  qsort(pairs_a, n, sizeof *pairs_a, cmp_u32);
  qsort(pairs_b, n, sizeof *pairs_b, cmp_u32);
  if (n && memcmp(pairs_a, pairs_b, n * sizeof *pairs_a) != 0)
    return "(key, value) multiset changed";
  /* determinism */
  memcpy(again_k, in_k, n * sizeof *k);
  memcpy(again_v, in_v, n * sizeof *v);
  gt_sort_u16(again_k, again_v, n);
  if (n && (memcmp(again_k, k, n * sizeof *k) || memcmp(again_v, v, n * sizeof *v)))
    return "two runs on the same input differ";
  /* keys only */
  memcpy(ref_k, in_k, n * sizeof *k);
  qsort(ref_k, n, sizeof *ref_k, cmp_u16);
  memcpy(k, in_k, n * sizeof *k);
  gt_sort_u16(k, NULL, n);
  if (n && memcmp(k, ref_k, n * sizeof *k) != 0)
    return "keys-only sort differs from qsort";
  for (i = 0; i < GUARD; i++)
    if (buf_k[i] != CANARY || k[n + i] != CANARY)
      return "keys-only sort wrote outside the array";
  return NULL;
}

static void test_sort_sizes_0_to_2000(void) {
  /* every size: uniform keys, heavy duplicates, and one other distribution
     in rotation (so each distribution sees every tenth size) */
  unsigned n, j;
  for (n = 0; n <= MAXN; n++)
    for (j = 0; j < 3; j++) {
      int d = j == 0 ? D_UNIFORM : j == 1 ? D_FEW : 2 + (int)(n % (D_COUNT - 2));
      const char *why;
      fill(n, d);
      why = check_one(n);
      GT_CHECK(why == NULL, "n=%u dist=%d: %s", n, d, why);
    }
}

static void test_sort_all_distributions(void) {
  /* every distribution at sizes around the switch point and powers of 2 */
  static const unsigned sizes[] = {6,   7,   8,   13,   14,   15,   16,   17,  31,  32,
                                   33,  63,  64,  65,   127,  128,  129,  255, 256, 257,
                                   511, 512, 513, 1023, 1024, 1025, 1999, 2000};
  unsigned s, rep;
  int d;
  for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++)
    for (d = 0; d < D_COUNT; d++)
      for (rep = 0; rep < 4; rep++) {
        const char *why;
        fill(sizes[s], d);
        why = check_one(sizes[s]);
        GT_CHECK(why == NULL, "n=%u dist=%d: %s", sizes[s], d, why);
      }
}

static void test_sort_small_random(void) {
  /* sizes 1..10, many times each, around the insertion/radix switch */
  unsigned n, rep;
  int d;
  for (n = 1; n <= 10; n++)
    for (rep = 0; rep < 2000; rep++)
      for (d = 0; d < D_COUNT; d++) {
        const char *why;
        fill(n, d);
        why = check_one(n);
        GT_CHECK(why == NULL, "n=%u dist=%d rep=%u: %s", n, d, rep, why);
      }
}

static void test_sort_small_exhaustive(void) {
  /* every key sequence of length 1..8 over {0, 1, 32768, 65535} */
  static const uint16_t alpha[4] = {0, 1, 32768u, 65535u};
  unsigned n, code, i;
  for (n = 1; n <= 8; n++)
    for (code = 0; code < (1u << (2 * n)); code++) {
      const char *why;
      for (i = 0; i < n; i++) {
        in_k[i] = alpha[(code >> (2 * i)) & 3u];
        in_v[i] = (uint16_t)i;
      }
      why = check_one(n);
      GT_CHECK(why == NULL, "n=%u code=%u: %s", n, code, why);
    }
}

static void test_sort_permutations_of_7(void) {
  /* all 5040 orders of 7 distinct keys (the smallest radix-sorted size) */
  unsigned idx[7], c[7], i, count = 0;
  static const uint16_t keys7[7] = {0, 3, 4, 255, 256, 40000u, 65535u};
  for (i = 0; i < 7; i++)
    idx[i] = i, c[i] = 0;
  /* Heap's algorithm, iterative */
  i = 0;
  for (;;) {
    unsigned j;
    const char *why;
    for (j = 0; j < 7; j++) {
      in_k[j] = keys7[idx[j]];
      in_v[j] = (uint16_t)j;
    }
    why = check_one(7);
    count++;
    GT_CHECK(why == NULL, "permutation %u: %s", count, why);
    while (i < 7 && c[i] >= i) {
      c[i] = 0;
      i++;
    }
    if (i >= 7)
      break;
    {
      unsigned a = (i % 2 == 0) ? 0 : c[i], t = idx[a];
      idx[a] = idx[i];
      idx[i] = t;
    }
    c[i]++;
    i = 0;
  }
  GT_CHECK(count == 5040, "generated %u permutations", count);
}

static void test_sort_large_and_null(void) {
  /* one large array (beyond MAXN) and the trivial/NULL cases */
  static uint16_t big[100000], ref[100000];
  unsigned i, n = 100000;
  uint16_t one = 7;
  for (i = 0; i < n; i++)
    ref[i] = big[i] = (uint16_t)(rand16() & (i & 1 ? 0xFFFFu : 0x00F0u));
  qsort(ref, n, sizeof *ref, cmp_u16);
  gt_sort_u16(big, NULL, n);
  GT_CHECK(memcmp(big, ref, sizeof big) == 0, "100000 keys differ from qsort");
  gt_sort_u16(NULL, NULL, 5); /* must not crash */
  gt_sort_u16(&one, NULL, 0);
  gt_sort_u16(&one, NULL, 1);
  GT_CHECK(one == 7, "n <= 1 changed the key");
}

int main(void) {
  clock_t t0 = clock();
  GT_RUN(test_sort_sizes_0_to_2000);
  GT_RUN(test_sort_all_distributions);
  GT_RUN(test_sort_small_random);
  GT_RUN(test_sort_small_exhaustive);
  GT_RUN(test_sort_permutations_of_7);
  GT_RUN(test_sort_large_and_null);
  fprintf(stderr, "test_sort: %ld arrays checked, %.2f s\n", cases_run,
          (double)(clock() - t0) / CLOCKS_PER_SEC);
  GT_TEST_EXIT();
}
