/*
 * gt_random.h - splitmix64, a small seeded random stream for the host
 * side: the random schedule of the in-process array and the fault
 * injection of `gridtrace array`. Any seed gives a full-quality stream
 * and the same seed the same stream on every machine, so a test that
 * draws from it is repeatable. Not for the node firmware (it needs none).
 */
#ifndef GT_RANDOM_H
#define GT_RANDOM_H

#include <stdint.h>

/* The next number of the stream whose state is *state. */
uint64_t gt_splitmix64(uint64_t *state);

#endif
