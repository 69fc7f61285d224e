/*
 * gt_isqrt.h - exact integer square roots by the bit-by-bit (digit-by-digit,
 * base 4) method: shifts, adds, subtracts and compares only, no multiply or
 * divide. docs/fixed-point.md.
 */
#ifndef GT_ISQRT_H
#define GT_ISQRT_H

#include <stdint.h>

/* floor(sqrt(x)) for every x, 0 <= result <= 65535 */
uint16_t gt_isqrt32(uint32_t x);

/* floor(sqrt(x)) for every x, 0 <= result <= 4294967295 */
uint32_t gt_isqrt64(uint64_t x);

#endif
