/*
 * gt_fx_m68k.h - the 68000's 16 x 16 -> 32-bit products and 32 / 16-bit
 * division for the kernels (firmware/gt_kernel_fx.h's k_mulu16, k_muls16
 * and k_divu16): one mulu.w, muls.w or divu.w each. In assembly because gcc -Os turns the C forms
 * into
 * __mulsi3 calls wherever it loses sight of the operands' 16 bits (the
 * sphere test had one in its loop). build.mk force-includes this file
 * (-include) in every 68000 compilation, so the portable firmware names
 * no port header.
 */
#ifndef GT_FX_M68K_H
#define GT_FX_M68K_H

#include <stdint.h>

#define GT_PORT_MUL16 1

static inline uint32_t k_mulu16(uint16_t a, uint16_t b) {
  uint32_t p = a;
  __asm__("mulu.w %1,%0" : "+d"(p) : "dm"(b) : "cc");
  return p;
}

static inline int32_t k_muls16(int16_t a, int16_t b) {
  int32_t p = a;
  __asm__("muls.w %1,%0" : "+d"(p) : "dm"(b) : "cc");
  return p;
}

/* floor(n / d) for a quotient below 2^16 (the caller's bound): one
 * divu.w, where gcc would call __udivsi3 */
#define GT_PORT_DIV16 1
static inline uint16_t k_divu16(uint32_t n, uint16_t d) {
  uint32_t q = n;
  __asm__("divu.w %1,%0" : "+d"(q) : "dm"(d) : "cc");
  return (uint16_t)q;
}

#endif
