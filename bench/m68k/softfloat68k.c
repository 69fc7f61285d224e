/*
 * softfloat68k.c - IEEE-754 single precision for a plain 68000 (see
 * softfloat68k.h for why and for the semantics).
 *
 * Rules that keep this file 68000-safe and free of recursion when gcc
 * compiles it with -m68000 -msoft-float:
 *  - no float arithmetic or comparison anywhere: floats are only moved
 *    in and out of a union as 32-bit patterns (an operator on a float
 *    here would call the very routine being defined);
 *  - products are 16x16 -> 32 in the form gcc turns into one mulu.w;
 *  - no 32-bit `/`, `%`, or 64-bit arithmetic (those are helper calls);
 *  - no __builtin_clz (a __clzsi2 call): lz32 below is a binary search.
 *
 * Internal form: a value is sig * 2^(e - 156) with a 32-bit sig whose
 * leading one sits at bit 30 for a normal result. Bits 6..0 are round
 * bits (bit 6 is the round bit, bit 0 collects "sticky" ones), bits 29..7
 * the 23 stored fraction bits. With that scaling, packing the sign, e and
 * the rounded sig >> 7 by plain addition makes the leading one carry into
 * the exponent field: a normal number with biased exponent E has e = E-1,
 * and a rounding carry out of the fraction bumps the exponent for free.
 */
#include "softfloat68k.h"

#ifdef SF68K_HOST
#define SF(name) sf68k_##name
#define SF_SQRT sf68k_sqrtf
#else
#define SF(name) __##name
#define SF_SQRT sqrtf
#endif

#define SIGN_BIT 0x80000000u
#define EXP_MASK 0x7F800000u
#define FRAC_MASK 0x007FFFFFu
#define HIDDEN 0x00800000u
#define QUIET 0x00400000u
#define DEFAULT_NAN 0x7FC00000u

/* The helpers below are forced inline: a call on a 68000 (arguments
 * pushed, jsr, movem of the saved registers, rts) costs ~100 cycles, a
 * good part of an operation that is ~1000 cycles in all. */
#define SF_INLINE static inline __attribute__((always_inline))

typedef union {
  float f;
  uint32_t u;
} sf_bits;

SF_INLINE uint32_t bits_of(float f) {
  sf_bits b;
  b.f = f;
  return b.u;
}

SF_INLINE float float_of(uint32_t u) {
  sf_bits b;
  b.u = u;
  return b.f;
}

/* 16x16 -> 32 unsigned: one mulu.w on the 68000. Written as asm there
 * because gcc 12 -m68000 compiles the C form of this, after inlining,
 * into a __mulsi3 call (32x32, three mulu.w and a call). */
#ifdef SF68K_HOST
static uint32_t mul16(uint32_t a, uint32_t b) {
  return (uint32_t)(uint16_t)a * (uint16_t)b;
}
#else
static inline uint32_t mul16(uint32_t a, uint32_t b) {
  uint32_t r = (uint16_t)a;
  __asm__("mulu.w %1,%0" : "+d"(r) : "dm"((uint16_t)b) : "cc");
  return r;
}
#endif

/* Leading zero bits of x != 0. */
SF_INLINE int lz32(uint32_t x) {
  int n = 0;
  if (x < 0x10000u) {
    n += 16;
    x <<= 16;
  }
  if (x < 0x1000000u) {
    n += 8;
    x <<= 8;
  }
  if (x < 0x10000000u) {
    n += 4;
    x <<= 4;
  }
  if (x < 0x40000000u) {
    n += 2;
    x <<= 2;
  }
  if (x < 0x80000000u)
    n += 1;
  return n;
}

/* x >> n with every bit shifted out ORed into bit 0 ("jamming"), so a
 * later rounding still sees that the value was inexact. */
SF_INLINE uint32_t shr_jam(uint32_t x, int n) {
  if (n <= 0)
    return x;
  if (n >= 31)
    return x != 0;
  return (x >> n) | ((x << (32 - n)) != 0);
}

SF_INLINE int is_nan(uint32_t a) {
  return (a & ~SIGN_BIT) > EXP_MASK;
}

/* Round sig * 2^(e - 156) to nearest-even and pack it with sign.
 * sig has its leading one at bit 30 unless the value is subnormal
 * (then e <= 0). */
SF_INLINE uint32_t round_pack(uint32_t sign, int e, uint32_t sig) {
  uint32_t rb;
  if ((unsigned)e >= 0xFDu) {
    if (e > 0xFD || (e == 0xFD && (int32_t)(sig + 0x40u) < 0))
      return sign | EXP_MASK; /* overflow: rounds to infinity */
    if (e < 0) {              /* subnormal: denormalise to e == 0 */
      sig = shr_jam(sig, -e);
      e = 0;
    }
  }
  rb = sig & 0x7Fu;
  sig = (sig + 0x40u) >> 7;
  if (rb == 0x40u) /* exactly half way: clear the low bit (to even) */
    sig &= ~1u;
  if (sig == 0)
    e = 0;
  return sign + ((uint32_t)e << 23) + sig;
}

/* Unpack a finite operand for add/sub: sig with the hidden bit at bit 30
 * (none for a subnormal or zero) and its biased exponent, 1 for
 * subnormals (they share the smallest normal's scale). */
SF_INLINE uint32_t add_sig(uint32_t a, int *e) {
  int ex = (int)((a >> 23) & 0xFFu);
  uint32_t sig = (a & FRAC_MASK) << 7;
  if (ex == 0)
    ex = 1;
  else
    sig |= 0x40000000u;
  *e = ex;
  return sig;
}

/* |a| + |b|, both finite or not, result sign given. */
SF_INLINE uint32_t add_mags(uint32_t a, uint32_t b, uint32_t sign) {
  int ea, eb, e;
  uint32_t ma, mb, sum;
  if ((a & EXP_MASK) == EXP_MASK) {
    if (a & FRAC_MASK)
      return a | QUIET;
    if (is_nan(b))
      return b | QUIET;
    return a; /* inf + x = inf */
  }
  if ((b & EXP_MASK) == EXP_MASK)
    return (b & FRAC_MASK) ? b | QUIET : b;
  ma = add_sig(a, &ea);
  mb = add_sig(b, &eb);
  if (ea < eb) {
    uint32_t t = ma;
    int te = ea;
    ma = mb;
    mb = t;
    ea = eb;
    eb = te;
  }
  mb = shr_jam(mb, ea - eb);
  sum = ma + mb; /* both < 2^31: no overflow of 32 bits */
  e = ea - 1;
  if (sum & 0x80000000u) {
    sum = (sum >> 1) | (sum & 1u);
    e++;
  }
  return round_pack(sign, e, sum);
}

/* |a| - |b| with the sign of a (flipped if |b| > |a|). */
SF_INLINE uint32_t sub_mags(uint32_t a, uint32_t b, uint32_t sign) {
  int ea, eb, e, s;
  uint32_t ma, mb, diff;
  if ((a & EXP_MASK) == EXP_MASK) {
    if (a & FRAC_MASK)
      return a | QUIET;
    if ((b & EXP_MASK) == EXP_MASK)
      return (b & FRAC_MASK) ? b | QUIET : DEFAULT_NAN; /* inf - inf */
    return a;
  }
  if ((b & EXP_MASK) == EXP_MASK)
    return (b & FRAC_MASK) ? b | QUIET : b; /* x - inf: b already has the opposite sign */
  ma = add_sig(a, &ea);
  mb = add_sig(b, &eb);
  if (ea < eb || (ea == eb && ma < mb)) {
    uint32_t t = ma;
    int te = ea;
    ma = mb;
    mb = t;
    ea = eb;
    eb = te;
    sign ^= SIGN_BIT;
  }
  /* Only an exponent gap of 2 or more loses bits (into the sticky bit),
   * and then the difference needs at most one normalising shift, so the
   * sticky bit stays below the round bit. */
  mb = shr_jam(mb, ea - eb);
  diff = ma - mb;
  if (diff == 0)
    return 0; /* x - x = +0 when rounding to nearest */
  e = ea - 1;
  s = lz32(diff) - 1;
  if (s > e) /* would leave the normal range: stay subnormal */
    s = e;
  diff <<= s;
  e -= s;
  return round_pack(sign, e, diff);
}

float SF(addsf3)(float fa, float fb) {
  uint32_t a = bits_of(fa), b = bits_of(fb);
  if ((a ^ b) & SIGN_BIT)
    return float_of(sub_mags(a, b, a & SIGN_BIT));
  return float_of(add_mags(a, b, a & SIGN_BIT));
}

float SF(subsf3)(float fa, float fb) {
  uint32_t a = bits_of(fa), b = bits_of(fb) ^ SIGN_BIT;
  if ((a ^ b) & SIGN_BIT)
    return float_of(sub_mags(a, b, a & SIGN_BIT));
  return float_of(add_mags(a, b, a & SIGN_BIT));
}

float SF(negsf2)(float fa) {
  return float_of(bits_of(fa) ^ SIGN_BIT);
}

/* Significand of a finite nonzero value, normalised to its leading one
 * at bit 23, and k with value = sig * 2^(k - 150). */
SF_INLINE uint32_t norm_sig(uint32_t a, int *k) {
  int ex = (int)((a >> 23) & 0xFFu);
  uint32_t sig = a & FRAC_MASK;
  if (ex == 0) {
    int s = lz32(sig) - 8;
    *k = 1 - s;
    return sig << s;
  }
  *k = ex;
  return sig | HIDDEN;
}

float SF(mulsf3)(float fa, float fb) {
  uint32_t a = bits_of(fa), b = bits_of(fb);
  uint32_t sign = (a ^ b) & SIGN_BIT;
  uint32_t ma, mb, lo, mid, hi, sig;
  int ka, kb, e;
  if (is_nan(a))
    return float_of(a | QUIET);
  if (is_nan(b))
    return float_of(b | QUIET);
  if ((a & EXP_MASK) == EXP_MASK || (b & EXP_MASK) == EXP_MASK) {
    if ((a & ~SIGN_BIT) == 0 || (b & ~SIGN_BIT) == 0)
      return float_of(DEFAULT_NAN); /* inf * 0 */
    return float_of(sign | EXP_MASK);
  }
  if ((a & ~SIGN_BIT) == 0 || (b & ~SIGN_BIT) == 0)
    return float_of(sign);
  ma = norm_sig(a, &ka);
  mb = norm_sig(b, &kb);
  /* 24x24 -> 48-bit product from four 16x16 products (the high parts
   * are 8 bits): P = hi 2^32 + mid 2^16 + lo. sig = floor(P / 2^16) < 2^32
   * with the dropped 16 bits jammed into bit 0. */
  lo = mul16(ma, mb);
  mid = mul16(ma >> 16, mb) + mul16(ma, mb >> 16);
  hi = mul16(ma >> 16, mb >> 16);
  sig = (hi << 16) + mid + (lo >> 16);
  sig |= (lo & 0xFFFFu) != 0;
  /* value = P 2^(ka + kb - 300) = sig 2^(ka + kb - 284) */
  e = ka + kb - 128;
  if (sig & 0x80000000u) {
    sig = (sig >> 1) | (sig & 1u);
    e++;
  }
  return float_of(round_pack(sign, e, sig));
}

float SF(divsf3)(float fa, float fb) {
  uint32_t a = bits_of(fa), b = bits_of(fb);
  uint32_t sign = (a ^ b) & SIGN_BIT;
  uint32_t ma, mb, q = 0, sig;
  int ka, kb, e, i;
  if (is_nan(a))
    return float_of(a | QUIET);
  if (is_nan(b))
    return float_of(b | QUIET);
  if ((a & EXP_MASK) == EXP_MASK)
    return float_of((b & EXP_MASK) == EXP_MASK ? DEFAULT_NAN : sign | EXP_MASK);
  if ((b & EXP_MASK) == EXP_MASK)
    return float_of(sign); /* x / inf = 0 */
  if ((b & ~SIGN_BIT) == 0)
    return float_of((a & ~SIGN_BIT) == 0 ? DEFAULT_NAN : sign | EXP_MASK);
  if ((a & ~SIGN_BIT) == 0)
    return float_of(sign);
  ma = norm_sig(a, &ka);
  mb = norm_sig(b, &kb);
  e = ka - kb + 126;
  if (ma < mb) { /* make the quotient lie in [1, 2) */
    ma <<= 1;
    e--;
  }
  /* Restoring division, 26 quotient bits (24 + round bit + one more);
   * the remainder stands in for the sticky bit. ma < 2 mb < 2^25. */
  for (i = 0; i < 26; i++) {
    q <<= 1;
    if (ma >= mb) {
      ma -= mb;
      q |= 1u;
    }
    ma <<= 1;
  }
  sig = (q << 5) | (ma != 0);
  return float_of(round_pack(sign, e, sig));
}

float SF_SQRT(float fx) {
  uint32_t x = bits_of(fx), m, cur, rem = 0, root = 0, trial, sig;
  int k, kk, i;
  if (is_nan(x))
    return float_of(x | QUIET);
  if ((x & ~SIGN_BIT) == 0)
    return fx; /* sqrt(-0) = -0 */
  if (x & SIGN_BIT)
    return float_of(DEFAULT_NAN);
  if ((x & EXP_MASK) == EXP_MASK)
    return fx; /* sqrt(inf) = inf */
  m = norm_sig(x, &k);
  /* value = m 2^(k-150); make the exponent even, with m in [2^24, 2^26) */
  kk = k - 150;
  if (kk & 1) {
    m <<= 1;
    kk -= 1;
  } else {
    m <<= 2;
    kk -= 2;
  }
  /* Digit-by-digit square root of M = m 2^26 (52 bits, two bits per
   * step, 26 root bits). The remainder stays below 2 root + 1 < 2^27, so
   * everything fits 32 bits. cur holds m's unused bit pairs at its top. */
  cur = m << 6;
  for (i = 0; i < 26; i++) {
    rem = (rem << 2) | (cur >> 30);
    cur <<= 2;
    trial = (root << 2) | 1u;
    if (rem >= trial) {
      rem -= trial;
      root = (root << 1) | 1u;
    } else {
      root <<= 1;
    }
  }
  /* root = floor(sqrt(M)) in [2^25, 2^26); sqrt(value) = root 2^(kk/2 - 13) */
  sig = (root << 5) | (rem != 0);
  return float_of(round_pack(0, kk / 2 + 138, sig));
}

/* -1, 0, +1 for a <, ==, > b; 2 if either is a NaN. */
SF_INLINE int compare(uint32_t a, uint32_t b) {
  int32_t ia, ib;
  if (is_nan(a) || is_nan(b))
    return 2;
  if (((a | b) & ~SIGN_BIT) == 0)
    return 0; /* +0 == -0 */
  /* sign-magnitude to an ordered integer */
  ia = (a & SIGN_BIT) ? -(int32_t)(a & ~SIGN_BIT) : (int32_t)a;
  ib = (b & SIGN_BIT) ? -(int32_t)(b & ~SIGN_BIT) : (int32_t)b;
  return ia < ib ? -1 : ia > ib;
}

/* gcc's contracts: each returns a value whose comparison with 0 gives
 * the C operator's answer, and the unordered case must make that answer
 * false (true for !=). */
int SF(eqsf2)(float a, float b) {
  return compare(bits_of(a), bits_of(b)) != 0;
}
int SF(nesf2)(float a, float b) {
  return compare(bits_of(a), bits_of(b)) != 0;
}
int SF(ltsf2)(float a, float b) { /* < 0 iff a < b */
  int r = compare(bits_of(a), bits_of(b));
  return r == 2 ? 1 : r;
}
int SF(lesf2)(float a, float b) { /* <= 0 iff a <= b */
  int r = compare(bits_of(a), bits_of(b));
  return r == 2 ? 1 : r;
}
int SF(gtsf2)(float a, float b) { /* > 0 iff a > b */
  int r = compare(bits_of(a), bits_of(b));
  return r == 2 ? -1 : r;
}
int SF(gesf2)(float a, float b) { /* >= 0 iff a >= b */
  int r = compare(bits_of(a), bits_of(b));
  return r == 2 ? -1 : r;
}
int SF(unordsf2)(float a, float b) {
  return is_nan(bits_of(a)) || is_nan(bits_of(b));
}

/* u != 0 to float, sign given: u = sig 2^(e-156) after normalising. */
SF_INLINE uint32_t from_u32(uint32_t sign, uint32_t u) {
  int s;
  if (u == 0)
    return sign;
  s = lz32(u);
  if (s == 0)
    return round_pack(sign, 157, (u >> 1) | (u & 1u));
  return round_pack(sign, 157 - s, u << (s - 1));
}

float SF(floatsisf)(int32_t i) {
  if (i < 0)
    return float_of(from_u32(SIGN_BIT, 0u - (uint32_t)i));
  return float_of(from_u32(0, (uint32_t)i));
}

float SF(floatunsisf)(uint32_t u) {
  return float_of(from_u32(0, u));
}

int32_t SF(fixsfsi)(float fa) {
  uint32_t a = bits_of(fa), m;
  int ex = (int)((a >> 23) & 0xFFu);
  if (is_nan(a))
    return 0;
  if (ex < 127)
    return 0;           /* |a| < 1 truncates to 0 */
  if (ex >= 127 + 31) { /* |a| >= 2^31 */
    if (a == 0xCF000000u)
      return INT32_MIN; /* exactly -2^31 */
    return (a & SIGN_BIT) ? INT32_MIN : INT32_MAX;
  }
  m = (a & FRAC_MASK) | HIDDEN;
  m = ex >= 150 ? m << (ex - 150) : m >> (150 - ex);
  return (a & SIGN_BIT) ? -(int32_t)m : (int32_t)m;
}

uint32_t SF(fixunssfsi)(float fa) {
  uint32_t a = bits_of(fa), m;
  int ex = (int)((a >> 23) & 0xFFu);
  if (is_nan(a) || (a & SIGN_BIT) || ex < 127)
    return 0;
  if (ex >= 127 + 32)
    return 0xFFFFFFFFu;
  m = (a & FRAC_MASK) | HIDDEN;
  return ex >= 150 ? m << (ex - 150) : m >> (150 - ex);
}
