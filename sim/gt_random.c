/*
 * gt_random.c - splitmix64 (see gt_random.h): Steele, Lea and Flood's
 * SplitMix generator, a Weyl sequence through David Stafford's Mix13
 * finaliser.
 */
#include "gt_random.h"

uint64_t gt_splitmix64(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
