/*
 * gt_isqrt.h - exact integer square roots. The portable form is the
 * bit-by-bit (digit-by-digit, base 4) method: shifts, adds, subtracts and
 * compares only, no multiply or divide; the host has Newton's method, the
 * 68000 Zimmermann's on divu.w. docs/fixed-point.md.
 */
#ifndef GT_ISQRT_H
#define GT_ISQRT_H

#include <stdint.h>
#include "gt_config.h"

/* floor(sqrt(x)) for every x, 0 <= result <= 65535 */
uint16_t gt_isqrt32(uint32_t x);

/* floor(sqrt(x)) for every x, 0 <= result <= 4294967295 */
uint32_t gt_isqrt64(uint64_t x);

#if GT_HOST_FAST || GT_M68K_KERNELS
/* The host's gt_isqrt64 is Newton's method (divides are cheap there), the
 * 68000's Zimmermann's on divu.w (firmware/port/m68k/gt_fx68k.S); this
 * is the portable bit-by-bit one, kept so the tests can compare them. */
uint32_t gt_isqrt64_bitwise(uint64_t x);
uint16_t gt_isqrt32_bitwise(uint32_t x);
#endif

#endif
