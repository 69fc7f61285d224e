/*
 * test_helpers.c - checks the 68000 arithmetic helpers and memory
 * functions (firmware/port/m68k/libgcc68k.c, mulsi3.S) against the host.
 *
 * The 68000 has no trustworthy reference for 32/64-bit multiply and
 * divide (the helpers ARE its arithmetic), so one source makes two
 * programs:
 *  - with -DGT_HELPERS_GEN, a host program that writes cases (inputs and
 *    the host's results) to stdout;
 *  - without it, the freestanding 68000 program (crt0 + gt_plat + helpers)
 *    that reads those cases on stdin, recomputes each with the C operators
 *    (which gcc -m68000 compiles into helper calls) and with a direct call
 *    of the helper, and reports mismatches on stdout.
 * tests/integration/test_m68k_helpers.sh connects the two.
 *
 * The memory functions are checked on the target alone: a byte loop is a
 * trustworthy reference for them.
 *
 * Record format (all integers big-endian, written byte by byte so host
 * and target byte order do not matter):
 *   op (1 byte), a (w bytes), b (w bytes; 1 byte for shifts), result (w)
 * with w = 4 for the 32-bit helpers and 8 for the 64-bit ones, and a
 * final record GT_OP_END followed by the 4-byte number of records before
 * it, so a truncated stream cannot pass.
 */
#include <stddef.h>
#include <stdint.h>

enum {
  GT_OP_MUL32 = 1,
  GT_OP_DIVS32,
  GT_OP_DIVU32,
  GT_OP_MODS32,
  GT_OP_MODU32,
  GT_OP_MUL64,
  GT_OP_DIVS64,
  GT_OP_DIVU64,
  GT_OP_MODS64,
  GT_OP_MODU64,
  GT_OP_SHL64,
  GT_OP_LSHR64,
  GT_OP_ASHR64,
  /* the 68000 port's kernels (firmware/port/m68k/gt_fx68k.S), against
   * the host's C reference */
  GT_OP_FXMUL,   /* gt_fx_mul: a, b int32 (sign-extended), (int64_t)a * b */
  GT_OP_FXDOT3,  /* gt_fx_dot3: a = a0:a1, b = b0:b1, c = a2:b2, sum mod 2^64 */
  GT_OP_ISQRT64, /* gt_isqrt64: a = x, b = 0, floor(sqrt(x)) */
  GT_OP_POINTAT, /* gt_point_at: a = t:o0:o1, b = o2:d0:d1:d2 (16 bits each), p0:p1, then p2:0 */
  GT_OP_ISQRT32, /* gt_isqrt32: a = x < 2^32, b = 0, floor(sqrt(x)) */
  GT_OP_SPHERE,  /* gt_sphere_disc: a = o0:o1:o2:d0, b = d1:d2:c0:c1, c = c2:r:0, bd:a, disc or 2^63
                  */
  GT_OP_UNIT,    /* gt_fx_unit: a, b, c = v0, v1, v2 (int64), ret:out0:out1:out2 (16 bits each) */
  GT_OP_ROOT,    /* gt_sphere_root: a = x (int64), b = a (uint32), (x 2^14) / a */
  GT_OP_UDIV16,  /* gt_udiv64_16: a = n, b = d in [1, 65535], n / d */
  GT_OP_DIV3216, /* k_divu32_u16 (gt_fx_m68k.h, in line): a = n < 2^32, b = d in [1, 65535] */
  GT_OP_DIV6432, /* gt_udiv64_32 (mulsi3.S): a = n, b = d < 2^32 with n < d 2^32, n / d */
  GT_OP_DIVSAT,  /* gt_fx_udiv_sat (firmware/gt_kernel_fx.c): a = n, b = d > 0, min(n / d, 2^32 - 1)
                  */
  GT_OP_COUNT,   /* one past the last arithmetic op */
  GT_OP_END = 0xff
};

static int gt_op_width(int op) {
  return op <= GT_OP_MODU32 ? 4 : 8;
}
static int gt_op_is_shift(int op) {
  return op >= GT_OP_SHL64 && op <= GT_OP_ASHR64;
}
/* The hand-written routines get more cases (10^6 by default). */
static int gt_op_is_kernel(int op) {
  return op == GT_OP_MUL64 || op >= GT_OP_FXMUL;
}
/* bytes of a third operand in the record (dot3's last components) */
static int gt_op_extra(int op) {
  return op == GT_OP_FXDOT3 || op == GT_OP_SPHERE || op == GT_OP_UNIT ? 8 : 0;
}
/* bytes of a second result (gt_point_at's third coordinate) */
static int gt_op_extra_out(int op) {
  return op == GT_OP_POINTAT || op == GT_OP_SPHERE ? 8 : 0;
}
/* gt_sphere_disc's "no root" mark: no discriminant is -2^63 */
#define GT_SPHERE_MISS 0x8000000000000000u

#ifdef GT_HELPERS_GEN
/* ============================ host generator ============================ */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static uint64_t gt_rng;
/* the firmware's C form (firmware/gt_kernel_fx.c, linked into this
 * generator), the reference for the 68000's assembly */
int gt_fx_unit(int64_t v[3], int16_t out[3]);

/* splitmix64: fast, every seed gives a full-quality stream */
static uint64_t rnd(void) {
  uint64_t z = (gt_rng += 0x9e3779b97f4a7c15u);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
  return z ^ (z >> 31);
}

/* Values where helpers go wrong: zero, one, the sign boundaries, the
 * 16-bit boundary (where the divu.w fast paths end), the 32-bit boundary
 * (where the 64-bit helpers switch paths), INT32_MIN and INT32_MAX
 * sign-extended (the firmware's 64-bit operands) and powers of two. */
static const uint64_t gt_special[] = {0,
                                      1,
                                      2,
                                      3,
                                      7,
                                      10,
                                      0x7f,
                                      0x80,
                                      0xff,
                                      0x7fff,
                                      0x8000,
                                      0xffff,
                                      0x10000,
                                      0x10001,
                                      0x1ffff,
                                      0x12345678,
                                      0x7fffffff,
                                      0x80000000,
                                      0x80000001,
                                      0xfffffffe,
                                      0xffffffff,
                                      0x100000000,
                                      0x100000001,
                                      0xffffffffffff,
                                      0x7fffffffffffffff,
                                      0x8000000000000000,
                                      0x8000000000000001,
                                      0xfffffffffffffffe,
                                      0xffffffffffffffff,
                                      0xffffffff80000000,
                                      0xffffffff7fffffff,
                                      0xffffffffffff8000,
                                      0xffffffffffff0000,
                                      0xfffffffffffffff0,
                                      0x4000000000000000,
                                      0x0123456789abcdef};
#define GT_NSPECIAL (sizeof gt_special / sizeof gt_special[0])

/* A random value of random magnitude: uniform 64-bit numbers almost
 * never have small quotients or 16-bit divisors, so the bit length is
 * drawn first. Sign-extended 32-bit values are the firmware's usual
 * 64-bit operands ((int64_t)x * y) and get their own share. */
static uint64_t rnd_value(int width) {
  int kind = (int)(rnd() % 16);
  uint64_t v;
  if (kind < 2)
    v = gt_special[rnd() % GT_NSPECIAL];
  else if (kind < 3)
    v = (uint64_t)1 << (rnd() % 64);
  else {
    int bits = 1 + (int)(rnd() % (unsigned)(kind < 6 ? 32 : width * 8));
    v = rnd() >> (64 - bits);
    if (rnd() & 1)
      v = 0u - v;
    if (kind < 6) /* sign-extend from 32 bits */
      v = (uint64_t)(int64_t)(int32_t)(uint32_t)v;
  }
  if (width == 4)
    v &= 0xffffffffu;
  return v;
}

static void put_be(uint64_t v, int n) {
  for (int i = n - 1; i >= 0; i--)
    putchar((int)((v >> (8 * i)) & 0xff));
}

static unsigned long gt_records;

/* Writes one case; returns 0 when the operation is undefined in C
 * (division by zero, MIN / -1) and nothing was written. */
/* floor(sqrt(x)), exactly: a double's root, then mended */
static uint64_t host_isqrt(uint64_t x) {
  uint64_t r = (uint64_t)sqrtl((long double)x);
  while (r > 0 && (unsigned __int128)r * r > x)
    r--;
  while ((unsigned __int128)(r + 1) * (r + 1) <= x)
    r++;
  return r;
}

static int64_t sx32(uint64_t v) {
  return (int64_t)(int32_t)(uint32_t)v;
}

static uint64_t gt_next_c; /* a third operand for the ops that take one (sphere) */

static int emit(int op, uint64_t a, uint64_t b) {
  uint64_t r, r2 = 0, c = gt_next_c; /* c: a third operand; r2: a second result */
  int w = gt_op_width(op);
  uint32_t a32 = (uint32_t)a, b32 = (uint32_t)b;
  switch (op) {
  case GT_OP_MUL32:
    r = (uint32_t)(a32 * b32);
    break;
  case GT_OP_DIVS32:
  case GT_OP_MODS32:
    if (b32 == 0 || (a32 == 0x80000000u && b32 == 0xffffffffu))
      return 0;
    r = (uint32_t)(op == GT_OP_DIVS32 ? (int32_t)a32 / (int32_t)b32 : (int32_t)a32 % (int32_t)b32);
    break;
  case GT_OP_DIVU32:
  case GT_OP_MODU32:
    if (b32 == 0)
      return 0;
    r = op == GT_OP_DIVU32 ? a32 / b32 : a32 % b32;
    break;
  case GT_OP_MUL64:
    r = a * b;
    break;
  case GT_OP_DIVS64:
  case GT_OP_MODS64:
    if (b == 0 || (a == 0x8000000000000000u && b == 0xffffffffffffffffu))
      return 0;
    r = (uint64_t)(op == GT_OP_DIVS64 ? (int64_t)a / (int64_t)b : (int64_t)a % (int64_t)b);
    break;
  case GT_OP_DIVU64:
  case GT_OP_MODU64:
    if (b == 0)
      return 0;
    r = op == GT_OP_DIVU64 ? a / b : a % b;
    break;
  case GT_OP_SHL64:
    r = a << (b & 63);
    break;
  case GT_OP_LSHR64:
    r = a >> (b & 63);
    break;
  case GT_OP_ASHR64: /* gcc's >> on a negative int64_t is arithmetic */
    r = (uint64_t)((int64_t)a >> (b & 63));
    break;
  case GT_OP_FXMUL:
    a = (uint64_t)sx32(a);
    b = (uint64_t)sx32(b);
    r = (uint64_t)((int64_t)a * (int64_t)b);
    break;
  case GT_OP_FXDOT3: /* the third pair drawn here, of the same kind */
    c = (rnd_value(4) << 32) | rnd_value(4);
    r = (uint64_t)(sx32(a >> 32) * sx32(b >> 32)) + (uint64_t)(sx32(a) * sx32(b)) +
        (uint64_t)(sx32(c >> 32) * sx32(c));
    break;
  case GT_OP_POINTAT: {
    /* o + floor(t d / 2^14), exactly, then to 32 bits as the C does */
    int64_t t = sx32(a >> 32);
    uint64_t p[3];
    for (int k = 0; k < 3; k++) {
      int64_t o = (int64_t)(k < 2 ? (a >> (16 * (1 - k))) & 0xffff : b >> 48);
      int64_t d = (int16_t)(b >> (16 * (2 - k)));
      int64_t x = t * d;
      int64_t f = x >= 0 ? x / 16384 : -((-x + 16383) / 16384);
      p[k] = (uint32_t)(o + f);
    }
    r = (p[0] << 32) | p[1];
    r2 = p[2] << 32;
    break;
  }
  case GT_OP_SPHERE: { /* gt_hit_sphere's C: the same sums, in 64 bits */
    int64_t o[3] = {(int64_t)(a >> 48), (int64_t)(a >> 32 & 0xffff), (int64_t)(a >> 16 & 0xffff)};
    int64_t d[3] = {(int16_t)(a & 0xffff), (int16_t)(b >> 48), (int16_t)(b >> 32 & 0xffff)};
    int64_t ce[3] = {(int64_t)(b >> 16 & 0xffff), (int64_t)(b & 0xffff), (int64_t)(c >> 48)};
    int64_t rad = (int64_t)(c >> 32 & 0xffff), bd = 0, aa = 0, cc = -rad * rad;
    for (int k = 0; k < 3; k++) {
      bd += (o[k] - ce[k]) * d[k];
      aa += d[k] * d[k];
      cc += (o[k] - ce[k]) * (o[k] - ce[k]);
    }
    int64_t disc = bd * bd - aa * cc;
    r = ((uint64_t)(uint32_t)bd << 32) | (uint32_t)aa;
    r2 = (cc > 0 && bd > 0) || disc < 0 ? GT_SPHERE_MISS : (uint64_t)disc;
    break;
  }
  case GT_OP_UNIT: { /* the firmware's C (firmware/gt_kernel_fx.c), linked in */
    int64_t v[3] = {(int64_t)a, (int64_t)b, (int64_t)c};
    int16_t o[3] = {0x5a5a, 0x5a5a, 0x5a5a}; /* what a zero vector leaves */
    int ok = gt_fx_unit(v, o);
    r = ((uint64_t)(uint16_t)ok << 48) | ((uint64_t)(uint16_t)o[0] << 32) |
        ((uint64_t)(uint16_t)o[1] << 16) | (uint16_t)o[2];
    break;
  }
  case GT_OP_ROOT:
    r = (uint64_t)(((int64_t)a * 16384) / (int64_t)b);
    break;
  case GT_OP_UDIV16:
    if (b == 0 || b > 0xffff)
      return 0;
    r = a / b;
    break;
  case GT_OP_DIV3216:
    if (b == 0 || b > 0xffff)
      return 0;
    a &= 0xffffffffu;
    r = a / b;
    break;
  case GT_OP_DIV6432: /* only where the quotient fits 32 bits, the routine's promise */
    if (b == 0 || b > 0xffffffffu || (a >> 32) >= b)
      return 0;
    r = a / b;
    break;
  case GT_OP_DIVSAT:
    if (b == 0)
      return 0;
    r = a / b > 0xffffffffu ? 0xffffffffu : a / b;
    break;
  case GT_OP_ISQRT32:
    a &= 0xffffffffu;
    b = 0;
    r = host_isqrt(a);
    break;
  default: /* GT_OP_ISQRT64 */
    b = 0;
    r = host_isqrt(a);
    break;
  }
  putchar(op);
  put_be(a, w);
  put_be(gt_op_is_shift(op) ? (b & 63) : b, gt_op_is_shift(op) ? 1 : w);
  if (gt_op_extra(op))
    put_be(c, gt_op_extra(op));
  put_be(r, w);
  if (gt_op_extra_out(op))
    put_be(r2, gt_op_extra_out(op));
  gt_records++;
  return 1;
}

/* A case for a hand-written kernel: sign-extended 32-bit pairs for the
 * products (dot3: two of its three pairs in a and b), for the root a
 * value of random magnitude or a square r^2, r^2 - 1, r^2 + 2r (the
 * largest value with root r) of a random root. */
static void rnd_kernel_case(int op, uint64_t *a, uint64_t *b) {
  if (op == GT_OP_FXDOT3) {
    *a = (rnd_value(4) << 32) | rnd_value(4);
    *b = (rnd_value(4) << 32) | rnd_value(4);
  } else if (op == GT_OP_SPHERE) {
    /* a ray from anywhere in the cube with a Q1.14 unit direction (rounded
     * as the firmware stores it), a sphere anywhere with any radius, a
     * third of them aimed at: hits, misses, origins inside */
    uint64_t o[3], c3[3], rad = rnd() % 4 ? rnd() % 8000 : rnd() & 0xffff;
    double v[3], n2 = 0;
    for (int k = 0; k < 3; k++) {
      o[k] = rnd() & 0xffff;
      v[k] = (double)(rnd() % 20001) - 10000.0;
      n2 += v[k] * v[k];
    }
    if (n2 < 1)
      v[0] = n2 = 1;
    for (int k = 0; k < 3; k++)
      c3[k] = rnd() % 3
                  ? rnd() & 0xffff
                  : (uint64_t)(int64_t)((double)o[k] + v[k] / sqrt(n2) * (double)(rnd() % 40000)) &
                        0xffff;
    if (rnd() % 4 == 0) {
      /* a sphere the ray grazes: its centre at a distance r (1 + delta),
       * |delta| < 2^-9, from the ray's line, ahead or behind, where the
       * kernel's 16-bit miss test (gt_fx68k.S) must not decide wrongly */
      double e[3] = {0, 0, 0}, p[3], pn = 0, s = (double)(rnd() % 40000) - 8000.0;
      e[rnd() % 3] = 1;
      for (int k = 0; k < 3; k++) {
        p[k] = v[(k + 1) % 3] * e[(k + 2) % 3] - v[(k + 2) % 3] * e[(k + 1) % 3];
        pn += p[k] * p[k];
      }
      if (pn > 0.5) {
        double g = (double)(rad ? rad : 1) * (1.0 + ((double)(rnd() % 2001) - 1000.0) / 512000.0);
        for (int k = 0; k < 3; k++)
          c3[k] =
              (uint64_t)(int64_t)lrint((double)o[k] + v[k] / sqrt(n2) * s + p[k] / sqrt(pn) * g) &
              0xffff;
      }
    }
    uint64_t d[3];
    for (int k = 0; k < 3; k++)
      d[k] = (uint64_t)(int64_t)lrint(v[k] / sqrt(n2) * 16384.0) & 0xffff;
    *a = (o[0] << 48) | (o[1] << 32) | (o[2] << 16) | d[0];
    *b = (d[1] << 48) | (d[2] << 32) | (c3[0] << 16) | c3[1];
    gt_next_c = (c3[2] << 48) | (rad << 32);
  } else if (op == GT_OP_UNIT) {
    /* three components around one magnitude 2^T (T = 0..61), each
     * smaller by a random number of bits or zero, random signs; one case
     * in 16 rounds to 2^16 at the scale (2^17 - 1) 2^j */
    int64_t v[3];
    unsigned T = (unsigned)(rnd() % 62);
    for (int k = 0; k < 3; k++) {
      unsigned bits = (unsigned)(rnd() % 5 == 0 ? 0 : T + 1 - rnd() % (T + 1));
      uint64_t m = bits ? (rnd() & (((uint64_t)1 << bits) - 1)) | ((uint64_t)1 << (bits - 1)) : 0;
      v[k] = rnd() & 1 ? -(int64_t)m : (int64_t)m;
    }
    if (rnd() % 16 == 0) {
      unsigned j = (unsigned)(rnd() % 40);
      v[0] = (int64_t)(((uint64_t)1 << 17) - 1) << j;
      v[1] = (int64_t)(rnd() % 3) << j;
      v[2] = rnd() % 2 ? 0 : -((int64_t)1 << j);
    }
    *a = (uint64_t)v[0];
    *b = (uint64_t)v[1];
    gt_next_c = (uint64_t)v[2];
  } else if (op == GT_OP_ROOT) {
    /* x below 2^32 in magnitude mostly (a root's), up to 2^48 sometimes;
     * a = 2^28 + e: |e| < 2^16 mostly (a unit direction's), the window's
     * edges, and any a from 1 to 2^32 - 1 */
    uint64_t m = rnd() % 8 ? rnd() >> (32 + rnd() % 32) : rnd() >> (16 + rnd() % 48);
    int64_t e = (int64_t)(rnd() % 131071) - 65535, k = (int64_t)(rnd() % 16);
    uint64_t av = k == 0 ? 1 + rnd() % 0xffffffffu : (uint64_t)((1 << 28) + e);
    if (k == 1)
      av = (uint64_t)((1 << 28) + (rnd() & 1 ? 65535 : -65535) + (int64_t)(rnd() % 3) - 1);
    if (k == 2 || k == 3) { /* x 2^14 a multiple of a (e a multiple of 2^14), or next to one */
      av = (uint64_t)((1 << 28) + 16384 * ((int64_t)(rnd() % 7) - 3));
      m = (rnd() % (1u << 18)) * (av >> 14) + rnd() % 3 - 1;
    }
    *a = rnd() & 1 ? (uint64_t) - (int64_t)m : m;
    *b = av;
  } else if (op == GT_OP_UDIV16) {
    /* n of random magnitude (crossing times: below 2^50 mostly); d of
     * random magnitude up to 16 bits, a Q1.14 component's mostly */
    *a = rnd() % 4 ? rnd() >> (14 + rnd() % 50) : rnd_value(8);
    uint64_t k = rnd() % 4;
    *b = k == 0   ? 1 + rnd() % 0xffff
         : k == 1 ? 1 + rnd() % 16384
                  : 1 + (rnd() >> (49 + rnd() % 15));
  } else if (op == GT_OP_DIV3216) {
    /* crossing times' numerators (a distance times 2^14) and any 32-bit
     * value; divisors of random magnitude, a Q1.14 component's mostly */
    *a = rnd() % 2 ? (rnd() % 65537) << 14 : rnd() >> (32 + rnd() % 32);
    *b = rnd() % 2 ? 1 + rnd() % 16384 : 1 + (rnd() >> (48 + rnd() % 16));
  } else if (op == GT_OP_DIV6432 || op == GT_OP_DIVSAT) {
    /* d of random magnitude (below 2^32 for gt_udiv64_32; up to 2^64 for
     * the saturating form, whose wide path is a cone root's, d near 2^42),
     * and n = q d + r for a quotient q of random magnitude (up to 2^32 - 1,
     * or past it for the saturating form) and a remainder r at its ends
     * (0, 1, d - 1) or anywhere: the corrections' boundaries */
    int sat = op == GT_OP_DIVSAT;
    uint64_t d = 1 + (rnd() >> (sat ? rnd() % 64 : 32 + rnd() % 32));
    if (!sat && rnd() % 8 == 0)
      d = rnd() % 2 ? 0xffffffffu - rnd() % 3 : 0xffffu + rnd() % 3;
    uint64_t q = rnd() % 8 == 0 ? 0xffffffffu - rnd() % 2 : rnd() >> (32 + rnd() % 32);
    if (sat && rnd() % 4 == 0)
      q = rnd() >> (rnd() % 64);
    uint64_t k = rnd() % 4, rem = k == 0 ? 0 : k == 1 ? 1 % d : k == 2 ? d - 1 : rnd() % d;
    unsigned __int128 n = (unsigned __int128)q * d + rem;
    *a = n >> 64 ? rnd_value(8) : (uint64_t)n;
    *b = d;
  } else if (op == GT_OP_ISQRT32) {
    /* any 32-bit value, or a square r^2, r^2 - 1, r^2 + 2r of a root below
     * 2^16 (the largest value with root r) */
    uint64_t r = rnd() & 0xffff, k = rnd() % 4;
    *a = k == 0   ? rnd() & 0xffffffffu
         : k == 1 ? r * r
         : k == 2 ? (r ? r * r - 1 : 0)
                  : r * r + 2 * r;
    *b = 0;
  } else if (op == GT_OP_POINTAT) {
    /* distances of the kernels (0..2^20) mostly, any 32-bit value
     * sometimes; coordinates; Q1.14 directions (and the int16 extremes) */
    uint64_t t = rnd() % 4 ? rnd() % ((1u << 20) + 1) : rnd() & 0xffffffffu;
    uint64_t d[3];
    for (int k = 0; k < 3; k++) {
      int64_t v = (int64_t)(rnd() % 32769) - 16384;
      if (rnd() % 64 == 0)
        v = rnd() & 1 ? 32767 : -32768;
      d[k] = (uint64_t)v & 0xffff;
    }
    *a = (t << 32) | (rnd() & 0xffffffffu);
    *b = ((rnd() & 0xffff) << 48) | (d[0] << 32) | (d[1] << 16) | d[2];
  } else if (op == GT_OP_ISQRT64) {
    uint64_t k = rnd() % 4, root = rnd_value(4);
    *a = k == 0 ? rnd_value(8) : root * root;
    if (k == 2 && *a > 0)
      *a -= 1;
    if (k == 3)
      *a += 2 * root;
    *b = 0;
  } else {
    *a = rnd_value(op == GT_OP_FXMUL ? 4 : 8);
    *b = rnd_value(op == GT_OP_FXMUL ? 4 : 8);
  }
}

int main(int argc, char **argv) {
  unsigned long per_op = argc > 1 ? strtoul(argv[1], NULL, 0) : 100000;
  gt_rng = argc > 2 ? strtoull(argv[2], NULL, 0) : 1983;
  unsigned long per_kernel = argc > 3 ? strtoul(argv[3], NULL, 0) : 1000000;
  for (int op = 1; op < GT_OP_COUNT; op++) {
    unsigned long n = 0, want = gt_op_is_kernel(op) ? per_kernel : per_op;
    int w = gt_op_width(op);
    uint64_t mask = w == 4 ? 0xffffffffu : ~(uint64_t)0;
    /* every pair of special values (every count for the shifts), then
     * random cases up to per_op */
    for (size_t i = 0;
         i < (op == GT_OP_SPHERE || op == GT_OP_UNIT || op == GT_OP_ROOT ? 0 : GT_NSPECIAL); i++)
      for (size_t j = 0; j < (gt_op_is_shift(op) ? 64 : GT_NSPECIAL); j++)
        n += (unsigned long)emit(op, gt_special[i] & mask,
                                 gt_op_is_shift(op) ? j : gt_special[j] & mask);
    while (n < want) {
      uint64_t a, b;
      if (gt_op_is_kernel(op)) {
        rnd_kernel_case(op, &a, &b);
      } else {
        a = rnd_value(w);
        b = gt_op_is_shift(op) ? rnd() : rnd_value(w);
      }
      n += (unsigned long)emit(op, a, b);
    }
  }
  putchar(GT_OP_END);
  put_be(gt_records, 4);
  return fflush(stdout) != 0;
}

#else
/* ============================ 68000 program ============================= */

#include "gt_plat.h" /* firmware/port: the platform the stream port uses */

int32_t __divsi3(int32_t a, int32_t b);
int32_t __modsi3(int32_t a, int32_t b);
uint32_t __udivsi3(uint32_t a, uint32_t b);
uint32_t __umodsi3(uint32_t a, uint32_t b);
int32_t __mulsi3(int32_t a, int32_t b);
int64_t __muldi3(int64_t a, int64_t b);
int64_t __divdi3(int64_t a, int64_t b);
int64_t __moddi3(int64_t a, int64_t b);
uint64_t __udivdi3(uint64_t a, uint64_t b);
uint64_t __umoddi3(uint64_t a, uint64_t b);
int64_t __ashldi3(int64_t a, int n);
int64_t __ashrdi3(int64_t a, int n);
int64_t __lshrdi3(int64_t a, int n);
int64_t gt_fx_mul(int32_t a, int32_t b);
int64_t gt_fx_dot3(const int32_t a[3], const int32_t b[3]);
uint32_t gt_isqrt64(uint64_t x);
/* gt_point_at's ray: only origin (at 8) and dir (at 14) are read */
struct gt_test_ray {
  uint8_t kind, depth, light, route;
  uint16_t px, py, origin[3];
  int16_t dir[3];
  uint8_t weight[3];
};
void gt_point_at(const struct gt_test_ray *r, int32_t t, int32_t p[3]);
uint16_t gt_isqrt32(uint32_t x);
int gt_fx_unit(int64_t v[3], int16_t out[3]);
int64_t gt_sphere_root(int64_t x, uint32_t a);
uint64_t gt_udiv64_16(uint64_t n, uint32_t d);
uint32_t gt_udiv64_32(uint64_t n, uint32_t d);
uint32_t gt_fx_udiv_sat(uint64_t n, uint64_t d);
/* gt_sphere_disc's surface: only center (at 10) and radius (at 16) are read */
struct gt_test_surface {
  uint8_t kind, material, nverts, axis_u, axis_v, flags;
  uint32_t id;
  uint16_t center[3], radius;
  int16_t normal[3];
  int32_t offset;
  void *verts;
};
typedef char gt_test_surface_layout[offsetof(struct gt_test_surface, center) == 10 &&
                                            offsetof(struct gt_test_surface, radius) == 16 &&
                                            offsetof(struct gt_test_ray, origin) == 8 &&
                                            offsetof(struct gt_test_ray, dir) == 14
                                        ? 1
                                        : -1];
int gt_sphere_disc(const struct gt_test_ray *r, const struct gt_test_surface *s, int32_t out[2],
                   int64_t *disc);
void *memcpy(void *restrict dst, const void *restrict src, size_t n);
void *memmove(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);
int memcmp(const void *a, const void *b, size_t n);

/* Indexed by op: the helper each op exercises. */
static const char *const gt_op_name[GT_OP_COUNT] = {"",
                                                    "__mulsi3",
                                                    "__divsi3",
                                                    "__udivsi3",
                                                    "__modsi3",
                                                    "__umodsi3",
                                                    "__muldi3",
                                                    "__divdi3",
                                                    "__udivdi3",
                                                    "__moddi3",
                                                    "__umoddi3",
                                                    "__ashldi3",
                                                    "__lshrdi3",
                                                    "__ashrdi3",
                                                    "gt_fx_mul",
                                                    "gt_fx_dot3",
                                                    "gt_isqrt64",
                                                    "gt_point_at",
                                                    "gt_isqrt32",
                                                    "gt_sphere_disc",
                                                    "gt_fx_unit",
                                                    "gt_sphere_root",
                                                    "gt_udiv64_16",
                                                    "k_divu32_u16",
                                                    "gt_udiv64_32",
                                                    "gt_fx_udiv_sat"};

/* ---- output: a line buffer and hex numbers, no libc ---- */
static char gt_out[256];
static unsigned gt_outn;

static void out_flush(void) {
  if (gt_outn > 0)
    gt_plat_write(gt_out, gt_outn);
  gt_outn = 0;
}

static void out_s(const char *s) {
  while (*s) {
    if (gt_outn == sizeof gt_out)
      out_flush();
    gt_out[gt_outn++] = *s++;
  }
}

static void out_hex(uint64_t v, int digits) {
  char t[19];
  t[0] = '0';
  t[1] = 'x';
  for (int i = 0; i < digits; i++)
    t[2 + i] = "0123456789abcdef"[(v >> (4 * (digits - 1 - i))) & 15];
  t[2 + digits] = 0;
  out_s(t);
}

/* Decimal without division: the division helpers are what is on test. */
static void out_u(uint32_t v) {
  static const uint32_t pow10[] = {1000000000u, 100000000u, 10000000u, 1000000u, 100000u,
                                   10000u,      1000u,      100u,      10u,      1u};
  char t[11];
  int n = 0;
  for (int i = 0; i < 10; i++) {
    char d = '0';
    while (v >= pow10[i]) {
      v -= pow10[i];
      d++;
    }
    if (d != '0' || n > 0 || i == 9)
      t[n++] = d;
  }
  t[n] = 0;
  out_s(t);
}

/* ---- input: buffered reads from fd 0 ---- */
static unsigned char gt_in[4096];
static unsigned gt_inpos, gt_inlen;
static int gt_ineof;

static int in_byte(void) {
  if (gt_inpos == gt_inlen) {
    long r = gt_ineof ? 0 : gt_plat_read(gt_in, sizeof gt_in);
    if (r <= 0) {
      gt_ineof = 1;
      return -1;
    }
    gt_inpos = 0;
    gt_inlen = (unsigned)r;
  }
  return gt_in[gt_inpos++];
}

/* Reads n big-endian bytes; returns 0 at a premature end of input. */
static int in_be(int n, uint64_t *v) {
  uint64_t x = 0;
  for (int i = 0; i < n; i++) {
    int c = in_byte();
    if (c < 0)
      return 0;
    x = (x << 8) | (unsigned)c;
  }
  *v = x;
  return 1;
}

/* ---- arithmetic cases ---- */
static uint32_t gt_cases[GT_OP_COUNT], gt_bad[GT_OP_COUNT];
enum { GT_SHOW_BAD = 5 }; /* mismatches printed per helper */

static void report_bad(int op, const char *how, uint64_t a, uint64_t b, uint64_t got,
                       uint64_t want) {
  int d = 2 * gt_op_width(op);
  if (++gt_bad[op] > GT_SHOW_BAD)
    return;
  out_s("BAD ");
  out_s(gt_op_name[op]);
  out_s(how);
  out_s(" a=");
  out_hex(a, d);
  out_s(" b=");
  out_hex(b, gt_op_is_shift(op) ? 2 : d);
  out_s(" got=");
  out_hex(got, d);
  out_s(" want=");
  out_hex(want, d);
  out_s("\n");
}

/* Computes a case twice: with the C operator (what the firmware does; for
 * the 64-bit shifts gcc expands it inline) and with a direct call of the
 * helper. Both must match the host. */
static void run_case(int op, uint64_t a, uint64_t b, uint64_t c, uint64_t want, uint64_t want2) {
  uint32_t a32 = (uint32_t)a, b32 = (uint32_t)b;
  uint64_t op_r, call_r;
  switch (op) {
  case GT_OP_POINTAT: { /* no operator: the call, all three coordinates */
    struct gt_test_ray r = {0, 0, 0, 0, 0, 0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    int32_t p[3];
    r.origin[0] = (uint16_t)(a >> 16);
    r.origin[1] = (uint16_t)a;
    r.origin[2] = (uint16_t)(b >> 48);
    r.dir[0] = (int16_t)(uint16_t)(b >> 32);
    r.dir[1] = (int16_t)(uint16_t)(b >> 16);
    r.dir[2] = (int16_t)(uint16_t)b;
    gt_point_at(&r, (int32_t)(uint32_t)(a >> 32), p);
    op_r = ((uint64_t)(uint32_t)p[0] << 32) | (uint32_t)p[1];
    if (op_r == want && ((uint64_t)(uint32_t)p[2] << 32) != want2)
      op_r = ~want; /* the third coordinate wrong: report the case */
    call_r = op_r;
    break;
  }
  case GT_OP_FXMUL: /* the operator is __muldi3's (checked apart) */
    op_r = (uint64_t)((int64_t)(int32_t)a32 * (int32_t)b32);
    call_r = (uint64_t)gt_fx_mul((int32_t)a32, (int32_t)b32);
    break;
  case GT_OP_FXDOT3: {
    const int32_t x[3] = {(int32_t)(a >> 32), (int32_t)a32, (int32_t)(c >> 32)};
    const int32_t y[3] = {(int32_t)(b >> 32), (int32_t)b32, (int32_t)(uint32_t)c};
    op_r = (uint64_t)((int64_t)x[0] * y[0]) + (uint64_t)((int64_t)x[1] * y[1]) +
           (uint64_t)((int64_t)x[2] * y[2]);
    call_r = (uint64_t)gt_fx_dot3(x, y);
    break;
  }
  case GT_OP_SPHERE: { /* no operator: the call, both results */
    struct gt_test_ray r = {0, 0, 0, 0, 0, 0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    struct gt_test_surface sf = {1, 0, 0, 0, 0, 0, 0, {0, 0, 0}, 0, {0, 0, 0}, 0, 0};
    int32_t out[2];
    int64_t disc = 0;
    r.origin[0] = (uint16_t)(a >> 48);
    r.origin[1] = (uint16_t)(a >> 32);
    r.origin[2] = (uint16_t)(a >> 16);
    r.dir[0] = (int16_t)(uint16_t)a;
    r.dir[1] = (int16_t)(uint16_t)(b >> 48);
    r.dir[2] = (int16_t)(uint16_t)(b >> 32);
    sf.center[0] = (uint16_t)(b >> 16);
    sf.center[1] = (uint16_t)b;
    sf.center[2] = (uint16_t)(c >> 48);
    sf.radius = (uint16_t)(c >> 32);
    int hit = gt_sphere_disc(&r, &sf, out, &disc);
    op_r = ((uint64_t)(uint32_t)out[0] << 32) | (uint32_t)out[1];
    if (op_r == want && (hit ? (uint64_t)disc : GT_SPHERE_MISS) != want2)
      op_r = ~want; /* the discriminant or the miss wrong: report the case */
    call_r = op_r;
    break;
  }
  case GT_OP_ISQRT32: /* no operator: the call alone */
    op_r = call_r = gt_isqrt32(a32);
    break;
  case GT_OP_ROOT: /* the operator: the C form it replaces */
    op_r = (uint64_t)(((int64_t)a * 16384) / (int64_t)b);
    call_r = (uint64_t)gt_sphere_root((int64_t)a, b32);
    break;
  case GT_OP_DIV3216: /* the operator: __udivsi3's */
    op_r = a32 / b32;
    call_r = k_divu32_u16(a32, (uint16_t)b32);
    break;
  case GT_OP_DIV6432: /* the operator: __udivdi3's, which it replaces */
    op_r = a / (uint64_t)b32;
    call_r = gt_udiv64_32(a, b32);
    break;
  case GT_OP_DIVSAT: /* the operator: __udivdi3's, saturated */
    op_r = a / b > 0xffffffffu ? 0xffffffffu : a / b;
    call_r = gt_fx_udiv_sat(a, b);
    break;
  case GT_OP_UDIV16: /* the operator: __udivdi3's 16-bit path */
    op_r = a / (uint64_t)b32;
    call_r = gt_udiv64_16(a, b32);
    break;
  case GT_OP_UNIT: { /* no operator: the call alone */
    int64_t v[3] = {(int64_t)a, (int64_t)b, (int64_t)c};
    int16_t o[3] = {0x5a5a, 0x5a5a, 0x5a5a};
    int ok = gt_fx_unit(v, o);
    op_r = call_r = ((uint64_t)(uint16_t)ok << 48) | ((uint64_t)(uint16_t)o[0] << 32) |
                    ((uint64_t)(uint16_t)o[1] << 16) | (uint16_t)o[2];
    break;
  }
  case GT_OP_ISQRT64: /* no operator: the call alone */
    op_r = call_r = gt_isqrt64(a);
    break;
  case GT_OP_MUL32:
    op_r = (uint32_t)(a32 * b32);
    call_r = (uint32_t)__mulsi3((int32_t)a32, (int32_t)b32);
    break;
  case GT_OP_DIVS32:
    op_r = (uint32_t)((int32_t)a32 / (int32_t)b32);
    call_r = (uint32_t)__divsi3((int32_t)a32, (int32_t)b32);
    break;
  case GT_OP_DIVU32:
    op_r = a32 / b32;
    call_r = __udivsi3(a32, b32);
    break;
  case GT_OP_MODS32:
    op_r = (uint32_t)((int32_t)a32 % (int32_t)b32);
    call_r = (uint32_t)__modsi3((int32_t)a32, (int32_t)b32);
    break;
  case GT_OP_MODU32:
    op_r = a32 % b32;
    call_r = __umodsi3(a32, b32);
    break;
  case GT_OP_MUL64:
    op_r = a * b;
    call_r = (uint64_t)__muldi3((int64_t)a, (int64_t)b);
    break;
  case GT_OP_DIVS64:
    op_r = (uint64_t)((int64_t)a / (int64_t)b);
    call_r = (uint64_t)__divdi3((int64_t)a, (int64_t)b);
    break;
  case GT_OP_DIVU64:
    op_r = a / b;
    call_r = __udivdi3(a, b);
    break;
  case GT_OP_MODS64:
    op_r = (uint64_t)((int64_t)a % (int64_t)b);
    call_r = (uint64_t)__moddi3((int64_t)a, (int64_t)b);
    break;
  case GT_OP_MODU64:
    op_r = a % b;
    call_r = __umoddi3(a, b);
    break;
  case GT_OP_SHL64:
    op_r = a << (b & 63);
    call_r = (uint64_t)__ashldi3((int64_t)a, (int)b);
    break;
  case GT_OP_LSHR64:
    op_r = a >> (b & 63);
    call_r = (uint64_t)__lshrdi3((int64_t)a, (int)b);
    break;
  default:
    op_r = (uint64_t)((int64_t)a >> (b & 63));
    call_r = (uint64_t)__ashrdi3((int64_t)a, (int)b);
    break;
  }
  gt_cases[op]++;
  if (op_r != want)
    report_bad(op, " (operator)", a, b, op_r, want);
  else if (call_r != want)
    report_bad(op, " (call)", a, b, call_r, want);
}

/* Returns the number of records read, or -1 on a malformed stream. */
static long run_stream(void) {
  uint32_t records = 0;
  for (;;) {
    uint64_t a, b, r;
    int op = in_byte();
    if (op == GT_OP_END) {
      if (!in_be(4, &r) || r != records)
        return -1;
      return (long)records;
    }
    if (op < 1 || op >= GT_OP_COUNT)
      return -1;
    int w = gt_op_width(op);
    uint64_t c = 0, r2 = 0;
    if (!in_be(w, &a) || !in_be(gt_op_is_shift(op) ? 1 : w, &b) ||
        (gt_op_extra(op) && !in_be(gt_op_extra(op), &c)) || !in_be(w, &r) ||
        (gt_op_extra_out(op) && !in_be(gt_op_extra_out(op), &r2)))
      return -1;
    run_case(op, a, b, c, r, r2);
    records++;
  }
}

/* One line per helper: "HELPER name cases=N bad=M" (the runner's input). */
static void report(const char *name, uint32_t cases, uint32_t bad) {
  out_s("HELPER ");
  out_s(name);
  out_s(" cases=");
  out_u(cases);
  out_s(" bad=");
  out_u(bad);
  out_s("\n");
}

/* ---- memory functions, checked against byte loops ---- */
static uint32_t gt_x = 2463534242u;

static uint32_t rnd32(void) { /* xorshift32 */
  gt_x ^= gt_x << 13;
  gt_x ^= gt_x >> 17;
  gt_x ^= gt_x << 5;
  return gt_x;
}

/* Mostly short lengths (struct copies), sometimes long ones; the offsets
 * 0..7 cover every parity and long-word alignment of both pointers. */
static size_t rnd_len(void) {
  return (rnd32() & 3) ? rnd32() & 31 : rnd32() % 300;
}

enum { GT_BUF = 320, GT_GUARD = 16, GT_MEMCASES = 100000 };
/* volatile: keeps gcc from recognising the reference loops as memcpy. */
static volatile unsigned char gt_a[GT_BUF + 2 * GT_GUARD], gt_b[GT_BUF + 2 * GT_GUARD];
static unsigned char gt_ref[GT_BUF + 2 * GT_GUARD];

static void fill_random(volatile unsigned char *p, size_t n) {
  for (size_t i = 0; i < n; i++)
    p[i] = (unsigned char)rnd32();
}

static int same_as_ref(volatile const unsigned char *p) {
  for (size_t i = 0; i < sizeof gt_ref; i++)
    if (p[i] != gt_ref[i])
      return 0;
  return 1;
}

static void mem_bad(const char *name, size_t dofs, size_t sofs, size_t n) {
  static unsigned shown;
  if (++shown > 4 * GT_SHOW_BAD)
    return;
  out_s("BAD ");
  out_s(name);
  out_s(" dst+");
  out_u((uint32_t)dofs);
  out_s(" src+");
  out_u((uint32_t)sofs);
  out_s(" n=");
  out_u((uint32_t)n);
  out_s("\n");
}

static uint32_t run_memory(void) {
  uint32_t bad_cpy = 0, bad_move = 0, bad_set = 0, bad_cmp = 0;
  unsigned char *a = (unsigned char *)gt_a, *b = (unsigned char *)gt_b;
  for (uint32_t k = 0; k < GT_MEMCASES; k++) {
    size_t n = rnd_len(), d = GT_GUARD + (rnd32() & 7), s = GT_GUARD + (rnd32() & 7);
    /* memcpy between two buffers; the rest of the destination unchanged */
    fill_random(gt_a, sizeof gt_a);
    fill_random(gt_b, sizeof gt_b);
    for (size_t i = 0; i < sizeof gt_ref; i++)
      gt_ref[i] = gt_b[i];
    for (size_t i = 0; i < n; i++)
      gt_ref[d + i] = gt_a[s + i];
    if (memcpy(b + d, a + s, n) != b + d || !same_as_ref(gt_b)) {
      bad_cpy++;
      mem_bad("memcpy", d, s, n);
    }
    /* memmove within one buffer, overlapping either way */
    size_t md = GT_GUARD + (rnd32() % 64), ms = GT_GUARD + (rnd32() % 64);
    if (n > GT_BUF - 64)
      n = GT_BUF - 64;
    for (size_t i = 0; i < sizeof gt_ref; i++)
      gt_ref[i] = gt_a[i];
    if (md < ms)
      for (size_t i = 0; i < n; i++)
        gt_ref[md + i] = gt_a[ms + i];
    else
      for (size_t i = n; i > 0; i--)
        gt_ref[md + i - 1] = gt_a[ms + i - 1];
    if (memmove(a + md, a + ms, n) != a + md || !same_as_ref(gt_a)) {
      bad_move++;
      mem_bad("memmove", md, ms, n);
    }
    /* memset with values beyond a byte: only the low byte is stored */
    int c = (int)(rnd32() & 0x3ff) - 0x100;
    for (size_t i = 0; i < sizeof gt_ref; i++)
      gt_ref[i] = gt_a[i];
    for (size_t i = 0; i < n; i++)
      gt_ref[d + i] = (unsigned char)c;
    if (memset(a + d, c, n) != a + d || !same_as_ref(gt_a)) {
      bad_set++;
      mem_bad("memset", d, 0, n);
    }
    /* memcmp: equal ranges, then one byte changed at a random place */
    for (size_t i = 0; i < n; i++)
      gt_b[s + i] = gt_a[d + i];
    int want = 0;
    if (n > 0 && (rnd32() & 3)) {
      size_t at = rnd32() % n;
      unsigned char v = (unsigned char)rnd32();
      gt_b[s + at] = v;
      want = gt_a[d + at] < v ? -1 : gt_a[d + at] > v ? 1 : 0;
    }
    int got = memcmp(a + d, b + s, n);
    if ((got < 0 ? -1 : got > 0 ? 1 : 0) != want) {
      bad_cmp++;
      mem_bad("memcmp", d, s, n);
    }
  }
  report("memcpy", GT_MEMCASES, bad_cpy);
  report("memmove", GT_MEMCASES, bad_move);
  report("memset", GT_MEMCASES, bad_set);
  report("memcmp", GT_MEMCASES, bad_cmp);
  return bad_cpy + bad_move + bad_set + bad_cmp;
}

int main(int argc, char **argv) {
  (void)argc;
  (void)argv;
  uint32_t bad = 0;
  long records = run_stream();
  if (records < 0) {
    out_s("ERROR malformed or truncated case stream\n");
    out_flush();
    return 2;
  }
  for (int op = 1; op < GT_OP_COUNT; op++) {
    report(gt_op_name[op], gt_cases[op], gt_bad[op]);
    bad += gt_bad[op];
  }
  bad += run_memory();
  out_s("SUMMARY records=");
  out_u((uint32_t)records);
  out_s(" bad=");
  out_u(bad);
  out_s("\n");
  out_flush();
  return bad != 0;
}
#endif
