/*
 * gt_fx_m68k.h - the 68000's 16 x 16 -> 32-bit products and 32 / 16-bit
 * divisions for the kernels (firmware/gt_kernel_fx.h's k_mulu16, k_muls16,
 * k_divu16 and k_divu32_u16): one mulu.w, muls.w or divu.w each, two
 * divu.w for a 32-bit quotient. In assembly because gcc -Os turns the C forms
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

/* floor(n / d) for a 16-bit d and any quotient: one divu.w when n's high
 * half is below d (the quotient fits 16 bits), else two, the first
 * remainder carried into the second (it is below d, so that digit fits
 * too) */
#define GT_PORT_DIV32_16 1
static inline uint32_t k_divu32_u16(uint32_t n, uint16_t d) {
  uint32_t hi = n >> 16;
  if (hi < d)
    return k_divu16(n, d);
  __asm__("divu.w %1,%0" : "+d"(hi) : "dm"(d) : "cc"); /* r1 : q1 */
  uint32_t lo = (hi & 0xffff0000u) | (n & 0xffffu);
  __asm__("divu.w %1,%0" : "+d"(lo) : "dm"(d) : "cc"); /* r0 : q0 */
  return (hi << 16) | (lo & 0xffffu);
}

#endif
