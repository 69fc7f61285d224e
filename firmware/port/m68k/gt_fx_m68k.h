/*
 * gt_fx_m68k.h - the 68000's 16 x 16 -> 32-bit products and 32 / 16-bit
 * division for the kernels (firmware/gt_kernel_fx.h includes it when
 * GT_M68K_KERNELS is 1): one mulu.w, muls.w or divu.w each. In assembly
 * because gcc -Os turns the C forms into __mulsi3 and __udivsi3 calls
 * wherever it loses sight of the operands' 16 bits.
 */
#ifndef GT_FX_M68K_H
#define GT_FX_M68K_H

#include <stdint.h>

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

/* n / d for a quotient known to fit 16 bits: one divu.w (the 68000's
 * 32 / 16 division; gcc calls __udivsi3 for the C form). */
static inline uint32_t k_divu16(uint32_t n, uint16_t d) {
  __asm__("divu.w %1,%0" : "+d"(n) : "dm"(d) : "cc");
  return n & 0xffffu;
}

#endif
