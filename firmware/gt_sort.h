/*
 * gt_sort.h - sorting (key, value) pairs of 16-bit quantities on a node.
 *
 * Berlin (SIGGRAPH '85 notes, "Efficiency considerations in image
 * synthesis"): lists of fewer than 7 items get a simple sort; 16-bit keys
 * get a radix exchange sort (Knuth, TAOCP vol. 3, 5.2.2), which is O(n)
 * per key bit and needs no bucket memory. docs/fixed-point.md.
 *
 * Integer only, no allocation, no libc, no recursion.
 */
#ifndef GT_SORT_H
#define GT_SORT_H

#include <stddef.h>
#include <stdint.h>

/* Below this many items a (sub)list is insertion-sorted (Berlin's "7"). */
#define GT_SORT_SMALL 7

/*
 * Sorts the pairs (keys[i], vals[i]), i < n, ascending by key, in place.
 * vals may be NULL (keys only). Not stable, but deterministic: the same
 * input always gives the same output order. Uses a fixed 16-entry stack
 * (160 bytes on the 68000 with 32-bit ints) and no other memory.
 */
void gt_sort_u16(uint16_t *keys, uint16_t *vals, unsigned n);

/*
 * Sorts n items ascending by a 32-bit key, in place, through the caller's
 * key and swap functions (heapsort: O(n log n), no memory, no recursion).
 * Items whose keys are all different end in one order whatever order they
 * started in.
 */
typedef uint32_t (*gt_sort_key_fn)(void *ctx, uint32_t i);
typedef void (*gt_sort_swap_fn)(void *ctx, uint32_t i, uint32_t j);
void gt_sort_heap(void *ctx, uint32_t n, gt_sort_key_fn key, gt_sort_swap_fn swap);

#endif
