/*
 * libgcc68k.c - 68000-safe replacements for the libgcc helpers the node
 * firmware calls, and for the memory functions gcc emits on its own
 * (struct copies and clears).
 *
 * Why not Debian's libgcc: it is built for the 68020 (__divsi3 uses bsr.l,
 * __muldi3 uses the 64-bit mulu.l), which a 68000 cannot execute. The
 * firmware links with -nostdlib, so a helper missing here is a link error,
 * never a silent fall-back to 68020 code.
 *
 * The only hardware arithmetic a 68000 has is mulu.w/muls.w (16x16->32)
 * and divu.w/divs.w (32/16 -> 16-bit quotient and remainder). Everything
 * below is built from those, from 32-bit adds and shifts, and from the
 * 64-bit add/subtract/compare sequences gcc expands inline (addx/subx).
 * 64-bit shifts are inline at -O2; at -Os gcc calls __ashldi3 for a
 * variable count, also from udivmod64 below, which is why the shift
 * helpers here are written on 32-bit halves. __mulsi3 is in mulsi3.S: in
 * C it would be compiled into a call to itself.
 *
 * Rules that keep this file from calling itself:
 *  - no 32-bit `*` (it would call __mulsi3), no `/` or `%` on 32 or 64
 *    bits;
 *  - no __builtin_clz and friends (they become __clzsi2 calls);
 *  - the memory functions are built without loop-pattern recognition,
 *    which would turn their byte loops into calls to memcpy/memset.
 * build.mk checks the object has no undefined symbols.
 *
 * Division by zero: the divu.w paths trap (the 68000's zero-divide
 * exception, SIGFPE under Linux), like a hardware divide would; C leaves
 * it undefined. INT_MIN / -1 returns INT_MIN (also undefined in C).
 */
#include <stddef.h>
#include <stdint.h>

int32_t __divsi3(int32_t a, int32_t b);
int32_t __modsi3(int32_t a, int32_t b);
/* every case; mulsi3.S's __udivsi3 and __umodsi3 take 16-bit divisors
 * themselves and call these for the rest */
uint32_t __gt_udivsi3_c(uint32_t a, uint32_t b);
uint32_t __gt_umodsi3_c(uint32_t a, uint32_t b);
/* The 64-bit unsigned division for a divisor of 33 bits or more:
 * mulsi3.S's __udivdi3, __umoddi3, __divdi3 and __moddi3 take the
 * narrower divisors themselves and call this for the rest. */
uint64_t __gt_udivmod64(uint64_t n, uint64_t d, uint64_t *rem);
int64_t __ashldi3(int64_t a, int n);
int64_t __ashrdi3(int64_t a, int n);
int64_t __lshrdi3(int64_t a, int n);
void *memcpy(void *restrict dst, const void *restrict src, size_t n);
void *memmove(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);
int memcmp(const void *a, const void *b, size_t n);

/* ---------------------------------------------------------------- */
/* building blocks                                                  */

/* divu.w: 32-bit n / 16-bit d, quotient in the low word, remainder in
 * the high word. The caller guarantees the quotient fits 16 bits
 * (n < d << 16); otherwise the 68000 sets V and leaves n unchanged. */
static inline uint32_t divu16(uint32_t n, uint16_t d) {
  __asm__("divu.w %1,%0" : "+d"(n) : "dm"(d) : "cc");
  return n;
}

/* 32/32 unsigned division, quotient returned, remainder in *rem. */
static uint32_t udivmod32(uint32_t n, uint32_t d, uint32_t *rem) {
  if (d <= 0xffffu) {
    /* Divisor fits divu.w. One divide when the quotient fits 16 bits;
     * otherwise long division in two 16-bit digits: the first remainder
     * is < d, so the second quotient digit fits 16 bits too. */
    uint32_t hi = n >> 16, qh = 0, x;
    if (hi >= d) {
      x = divu16(hi, (uint16_t)d);
      qh = x & 0xffffu;
      n = (x & 0xffff0000u) | (n & 0xffffu); /* remainder:low word */
    }
    x = divu16(n, (uint16_t)d);
    *rem = x >> 16;
    return (qh << 16) | (x & 0xffffu);
  }
  if (n < d) {
    *rem = n;
    return 0;
  }
  /* d >= 2^16, so the quotient is < 2^16 and the top half of n is < d:
   * start the restoring (shift-subtract) division with it and shift in
   * only the 16 low bits. The shifted remainder never exceeds the prefix
   * of n it stands for, so it cannot overflow 32 bits. */
  {
    uint32_t r = n >> 16, lo = n << 16, q = 0;
    for (int i = 0; i < 16; i++) {
      r = (r << 1) | (lo >> 31);
      lo <<= 1;
      q <<= 1;
      if (r >= d) {
        r -= d;
        q |= 1;
      }
    }
    *rem = r;
    return q;
  }
}

/* 64/64 unsigned division, quotient returned, remainder in *rem. */
uint64_t __gt_udivmod64(uint64_t n, uint64_t d, uint64_t *rem) {
  if (n < d) {
    *rem = n;
    return 0;
  }
  /* A divisor of 33 bits or more (mulsi3.S takes the others): restoring
   * division, one quotient bit per step, over the bit positions the
   * quotient can occupy (the difference of the operand lengths), not all
   * 64. Correct for any divisor but 0. */
  {
    /* d's top bit brought up to n's (n >= d here): d << shift <= n and
     * n < d << (shift + 1) */
    unsigned shift = 0;
    while (!(d >> 63) && (d << 1) <= n) {
      d <<= 1;
      shift++;
    }
    uint64_t q = 0;
    for (unsigned i = 0; i <= shift; i++) {
      q <<= 1;
      if (n >= d) {
        n -= d;
        q |= 1;
      }
      d >>= 1;
    }
    *rem = n;
    return q;
  }
}

/* ---------------------------------------------------------------- */
/* 32-bit division                                                  */

uint32_t __gt_udivsi3_c(uint32_t a, uint32_t b) {
  uint32_t r;
  return udivmod32(a, b, &r);
}

uint32_t __gt_umodsi3_c(uint32_t a, uint32_t b) {
  uint32_t r;
  udivmod32(a, b, &r);
  return r;
}

/* C99 truncates toward zero: divide the magnitudes, then the quotient is
 * negative when the signs differ and the remainder takes the sign of the
 * dividend. 0u - (uint32_t)INT32_MIN is 2^31, the right magnitude. */
int32_t __divsi3(int32_t a, int32_t b) {
  uint32_t ua = a < 0 ? 0u - (uint32_t)a : (uint32_t)a;
  uint32_t ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b;
  uint32_t r, q = udivmod32(ua, ub, &r);
  return (int32_t)((a < 0) != (b < 0) ? 0u - q : q);
}

int32_t __modsi3(int32_t a, int32_t b) {
  uint32_t ua = a < 0 ? 0u - (uint32_t)a : (uint32_t)a;
  uint32_t ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b;
  uint32_t r;
  udivmod32(ua, ub, &r);
  return (int32_t)(a < 0 ? 0u - r : r);
}

/* ---------------------------------------------------------------- */
/* 64-bit multiply and division                                     */

/* __muldi3 is in gt_fx68k.S, with the kernels' products. */

/* ---------------------------------------------------------------- */
/* 64-bit shifts. The firmware's own code gets them inline from gcc 12
 * (at -O2 and -Os alike, today), but -Os calls __ashldi3 for variable
 * counts (udivmod64 does), and another compiler version or option could
 * call the others; unused ones are dropped by --gc-sections. Written on
 * 32-bit halves so they cannot compile into calls to themselves. Counts
 * outside 0..63 are undefined in C; they are masked to 0..63 here. */

int64_t __ashldi3(int64_t a, int n) {
  uint32_t lo = (uint32_t)a, hi = (uint32_t)((uint64_t)a >> 32);
  n &= 63;
  if (n >= 32) {
    hi = lo << (n - 32);
    lo = 0;
  } else if (n > 0) {
    hi = (hi << n) | (lo >> (32 - n));
    lo <<= n;
  }
  return (int64_t)(((uint64_t)hi << 32) | lo);
}

int64_t __lshrdi3(int64_t a, int n) {
  uint32_t lo = (uint32_t)a, hi = (uint32_t)((uint64_t)a >> 32);
  n &= 63;
  if (n >= 32) {
    lo = hi >> (n - 32);
    hi = 0;
  } else if (n > 0) {
    lo = (lo >> n) | (hi << (32 - n));
    hi >>= n;
  }
  return (int64_t)(((uint64_t)hi << 32) | lo);
}

int64_t __ashrdi3(int64_t a, int n) {
  uint32_t lo = (uint32_t)a, hi = (uint32_t)((uint64_t)a >> 32);
  uint32_t sign = 0u - (hi >> 31); /* 0 or all ones */
  n &= 63;
  if (n >= 32) {
    /* an arithmetic shift of a negative value is the complement of the
     * logical shift of its complement: no implementation-defined >> */
    lo = sign ^ ((sign ^ hi) >> (n - 32));
    hi = sign;
  } else if (n > 0) {
    lo = (lo >> n) | (hi << (32 - n));
    hi = sign ^ ((sign ^ hi) >> n);
  }
  return (int64_t)(((uint64_t)hi << 32) | lo);
}

/* ---------------------------------------------------------------- */
/* memory functions                                                 */

/* Word and long accesses must be at even addresses on a 68000 (an odd
 * one is an address error; qemu-user does not emulate that, so the tests
 * would not notice). The long-word loops therefore run only when both
 * pointers have the same parity, after at most one byte aligns them. */

/* may_alias: the long-word copies read and write objects of any type. */
typedef uint32_t __attribute__((may_alias)) gt_u32_alias;

#define GT_NO_LIBCALL __attribute__((optimize("no-tree-loop-distribute-patterns")))

/* The forward copy of memcpy and memmove, in one copy of the code: each
 * chunk is read before any write can reach it, so it is also safe for an
 * overlap whose destination starts at or below its source. */
GT_NO_LIBCALL __attribute__((noinline)) static void *copy_forward(void *dst, const void *src,
                                                                  size_t n) {
  unsigned char *d = dst;
  const unsigned char *s = src;
  if (n >= 8 && (((uintptr_t)d ^ (uintptr_t)s) & 1) == 0) {
    if ((uintptr_t)d & 1) {
      *d++ = *s++;
      n--;
    }
    {
      gt_u32_alias *dl = (gt_u32_alias *)(void *)d;
      const gt_u32_alias *sl = (const gt_u32_alias *)(const void *)s;
      for (size_t k = n >> 2; k > 0; k--)
        *dl++ = *sl++;
      d = (unsigned char *)dl;
      s = (const unsigned char *)sl;
      n &= 3;
    }
  }
  while (n--)
    *d++ = *s++;
  return dst;
}

void *memcpy(void *restrict dst, const void *restrict src, size_t n) {
  return copy_forward(dst, src, n);
}

GT_NO_LIBCALL void *memmove(void *dst, const void *src, size_t n) {
  unsigned char *d = dst;
  const unsigned char *s = src;
  if ((uintptr_t)d <= (uintptr_t)s || (uintptr_t)d >= (uintptr_t)s + n)
    return copy_forward(dst, src, n);
  /* Overlap with the destination above the source: copy from the end. */
  d += n;
  s += n;
  if (n >= 8 && (((uintptr_t)d ^ (uintptr_t)s) & 1) == 0) {
    if ((uintptr_t)d & 1) {
      *--d = *--s;
      n--;
    }
    {
      gt_u32_alias *dl = (gt_u32_alias *)(void *)d;
      const gt_u32_alias *sl = (const gt_u32_alias *)(const void *)s;
      for (size_t k = n >> 2; k > 0; k--)
        *--dl = *--sl;
      d = (unsigned char *)dl;
      s = (const unsigned char *)sl;
      n &= 3;
    }
  }
  while (n--)
    *--d = *--s;
  return dst;
}

GT_NO_LIBCALL void *memset(void *dst, int c, size_t n) {
  unsigned char *d = dst;
  unsigned char b = (unsigned char)c;
  if (n >= 8) {
    uint32_t w = b;
    w |= w << 8;
    w |= w << 16;
    if ((uintptr_t)d & 1) {
      *d++ = b;
      n--;
    }
    {
      gt_u32_alias *dl = (gt_u32_alias *)(void *)d;
      for (size_t k = n >> 2; k > 0; k--)
        *dl++ = w;
      d = (unsigned char *)dl;
      n &= 3;
    }
  }
  while (n--)
    *d++ = b;
  return dst;
}

GT_NO_LIBCALL int memcmp(const void *a, const void *b, size_t n) {
  const unsigned char *p = a, *q = b;
  for (; n > 0; n--, p++, q++)
    if (*p != *q)
      return *p < *q ? -1 : 1;
  return 0;
}
