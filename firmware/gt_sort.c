/*
 * gt_sort.c - insertion sort for short lists, radix exchange sort
 * (MSB-first binary partition on the key bits) for longer ones.
 * See gt_sort.h and docs/fixed-point.md.
 */
#include "gt_sort.h"

/* Sorts keys[lo..hi) (and vals alongside) by straight insertion. */
static void gt_sort_insert(uint16_t *keys, uint16_t *vals, unsigned lo, unsigned hi) {
  unsigned i, j;
  for (i = lo + 1; i < hi; i++) {
    uint16_t k = keys[i];
    j = i;
    if (vals != NULL) {
      uint16_t v = vals[i];
      while (j > lo && keys[j - 1] > k) {
        keys[j] = keys[j - 1];
        vals[j] = vals[j - 1];
        j--;
      }
      keys[j] = k;
      vals[j] = v;
    } else {
      while (j > lo && keys[j - 1] > k) {
        keys[j] = keys[j - 1];
        j--;
      }
      keys[j] = k;
    }
  }
}

/*
 * Partitions keys[lo..hi) so that the keys with (key & mask) == 0 come
 * first; returns the index of the first key with the bit set (Knuth's
 * radix exchange step: scan from both ends, exchange misplaced pairs).
 */
static unsigned gt_sort_split(uint16_t *keys, uint16_t *vals, unsigned lo, unsigned hi,
                              uint16_t mask) {
  unsigned i = lo, j = hi;
  for (;;) {
    while (i < j && (keys[i] & mask) == 0)
      i++;
    while (i < j && (keys[j - 1] & mask) != 0)
      j--;
    if (i >= j)
      return i;
    /* keys[i] has the bit, keys[j - 1] has not, so i < j - 1 */
    j--;
    {
      uint16_t t = keys[i];
      keys[i] = keys[j];
      keys[j] = t;
    }
    if (vals != NULL) {
      uint16_t t = vals[i];
      vals[i] = vals[j];
      vals[j] = t;
    }
    i++;
  }
}

void gt_sort_u16(uint16_t *keys, uint16_t *vals, unsigned n) {
  /*
   * Pending partitions. Every entry is pushed with the mask of the next bit
   * to split on, and the masks on the stack strictly decrease from bottom to
   * top (an entry is pushed only while working below every entry under it),
   * so at most the 15 masks 0x4000..0x0001 can be on it at once.
   */
  struct {
    unsigned lo, hi;
    uint16_t mask;
  } stack[16];
  unsigned sp = 0;
  unsigned lo = 0, hi = n, mid;
  uint16_t mask = 0x8000u;

  if (keys == NULL || n < 2)
    return;
  for (;;) {
    if (hi - lo < GT_SORT_SMALL) {
      gt_sort_insert(keys, vals, lo, hi);
    } else {
      mid = gt_sort_split(keys, vals, lo, hi, mask);
      mask >>= 1;
      if (mask != 0) { /* else both halves hold one key value each: done */
        if (hi - mid > 1) {
          stack[sp].lo = mid;
          stack[sp].hi = hi;
          stack[sp].mask = mask;
          sp++;
        }
        if (mid - lo > 1) {
          hi = mid;
          continue;
        }
      }
    }
    if (sp == 0)
      return;
    sp--;
    lo = stack[sp].lo;
    hi = stack[sp].hi;
    mask = stack[sp].mask;
  }
}

static void sift_down(void *ctx, uint32_t root, uint32_t n, gt_sort_key_fn key,
                      gt_sort_swap_fn swap) {
  for (;;) {
    uint32_t child = 2u * root + 1u;
    if (child >= n)
      return;
    if (child + 1u < n && key(ctx, child + 1u) > key(ctx, child))
      child++;
    if (key(ctx, root) >= key(ctx, child))
      return;
    swap(ctx, root, child);
    root = child;
  }
}

void gt_sort_heap(void *ctx, uint32_t n, gt_sort_key_fn key, gt_sort_swap_fn swap) {
  if (n < 2)
    return;
  for (uint32_t i = n / 2u; i-- > 0;)
    sift_down(ctx, i, n, key, swap);
  for (uint32_t end = n - 1u; end > 0; end--) {
    swap(ctx, 0, end);
    sift_down(ctx, 0, end, key, swap);
  }
}
