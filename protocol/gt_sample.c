/*
 * gt_sample.c - the sampling arithmetic every side shares, and the
 * SAMPLING and SUMS host messages (gt_sample.h).
 */
#include "gt_sample.h"
#include "gt_wire.h"

/* On the 68000 a call is shorter than a second inlined copy (the image has
 * no room to spare; firmware/gt_kernel.h does the same for the kernels). */
#if defined(__GNUC__) && defined(__mc68000__)
#define SAMPLE_NOINLINE __attribute__((noinline))
#else
#define SAMPLE_NOINLINE
#endif

unsigned gt_filter_radius(unsigned filter) {
  return (filter + 1u) / 2u; /* box 0, tent 1, Gaussian 1, Mitchell 2 */
}

/* floor(x / 2^s) for any sign: >> of a negative int is implementation-
 * defined in C99, and every compiler of this tree (gcc, clang; m68k and
 * x86) defines it as the arithmetic shift, which is floor (as Python's). */
static int32_t floor_shift(int32_t x, unsigned s) {
  return x >> s;
}

int32_t gt_sample_term(int32_t w, uint16_t value) {
  /* floor((256 A + B) / 2^14) == floor((A + floor(B / 256)) / 64) with
   * A = w * (value >> 8), B = w * (value & 255): |w| <= 2^22 keeps both
   * within 2^30 */
  int32_t a = w * (int32_t)(value >> 8), b = w * (int32_t)(value & 255u);
  return floor_shift(a + floor_shift(b, 8), 6);
}

unsigned gt_sample_reflect(int x, unsigned n) {
  while (x < 0 || x >= (int)n)
    x = x < 0 ? -1 - x : 2 * (int)n - 1 - x;
  return (unsigned)x;
}

uint32_t gt_sum_to_q12(uint32_t sum) {
  int32_t s = (int32_t)sum;
  return s <= 0 ? 0u : ((uint32_t)s + (1u << (GT_SUM_ONE_SHIFT - 13))) >> (GT_SUM_ONE_SHIFT - 12);
}

/* Chris Wellons' "lowbias32" integer hash (a bijection of 32-bit words) */
SAMPLE_NOINLINE static uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

uint32_t gt_rng(unsigned px, unsigned py, unsigned sample, unsigned depth, unsigned purpose) {
  uint32_t key =
      (uint32_t)px | (uint32_t)py << 12 | (uint32_t)depth << 24 | (uint32_t)purpose << 28;
  return mix32(mix32(key + 0x9e3779b9u) ^ (uint32_t)sample);
}

SAMPLE_NOINLINE unsigned gt_sample_offset(unsigned sampler, unsigned i, unsigned k, uint32_t r) {
  r &= 0xFFFFu;
  if (sampler == GT_SAMPLER_RANDOM)
    return (unsigned)r;
  if (sampler == GT_SAMPLER_REGULAR)
    r = 0x8000u;
  return (unsigned)((((uint32_t)i << 16) + r) / k);
}

/* Whether (x, y), each in [-2^16, 2^16), lies inside the unit disc
 * x^2 + y^2 < 2^32: tested at half resolution, where the squares are
 * 16 x 16-bit products (one muls.w each on the 68000) and their sum
 * (< 2^31) fits 32 bits. */
static int in_lens(int32_t x, int32_t y) {
  int16_t hx = (int16_t)(x >> 1), hy = (int16_t)(y >> 1);
  return (uint32_t)((int32_t)hx * hx) + (uint32_t)((int32_t)hy * hy) < 0x40000000u;
}

/* Sample s (of k x k) of pixel (px, py): a point of the unit square
 * [-1, 1)^2 jittered in the lens stratum ((i + j) mod k, (i + 2j) mod k) of
 * its subpixel (i, j) (a bijection of the k x k strata for every k: its
 * matrix has determinant 1, so neither lens axis follows a screen axis),
 * kept if it lies inside the disc (depth 1 of the key); if not, uniform
 * points of the square (depths 2 to 15) until one does, and the centre if none
 * of 14 does (probability 0.215^14, about 5e-10). The strata cover the
 * square once per pixel, the part of a stratum inside the disc keeps its
 * density 1/4 and the rejected share (1 - pi/4) is spread uniformly over
 * the disc (1/pi - 1/4 more): uniform over the disc, and stratified where
 * the strata lie inside it. */
/* The lens's strata: stratum t = j k + i of k x k is the square
 * (a, b) = ((i + j) mod k, (i + 2j) mod k). */
static void stratum(unsigned t, unsigned k, unsigned *a, unsigned *b) {
  unsigned j = t / k;
  *a = t - j * k + j;
  if (*a >= k) /* i + j < 2k */
    *a -= k;
  *b = *a + j; /* (i + 2j) mod k */
  if (*b >= k)
    *b -= k;
}

void gt_lens_point(unsigned px, unsigned py, unsigned s, unsigned k, int32_t xy[2]) {
  unsigned a, b;
  stratum(s, k, &a, &b);
  for (unsigned depth = 1; depth <= 15; depth++) {
    uint32_t r = gt_rng(px, py, s, depth, GT_RNG_LENS);
    xy[0] = 2 * (int32_t)gt_sample_offset(GT_SAMPLER_JITTERED, a, k, r) - 65536;
    xy[1] = 2 * (int32_t)gt_sample_offset(GT_SAMPLER_JITTERED, b, k, r >> 16) - 65536;
    if (in_lens(xy[0], xy[1]))
      return;
    a = b = 0; /* after the first: the whole square */
    k = 1;
  }
  xy[0] = xy[1] = 0;
}

/* Franklin's 8 x 8 magic square (Cook, "Stochastic sampling", figure 7),
 * less one, by its structure: in row y the columns 2j and 2j + 1 hold the
 * row's first two values plus 16 j', with j' = j - 1 (mod 4) in the even
 * rows and -j (mod 4) in the odd ones; the rows' first two values less one
 * are below (16 bytes where the square is 64). */
static const uint8_t franklin_firsts[16] = {3, 12, 13, 2, 4, 11, 10, 5, 6, 9, 8, 7, 1, 14, 15, 0};

static unsigned franklin_less_one(unsigned x, unsigned y) {
  unsigned j = x >> 1;
  return franklin_firsts[(y & 7u) * 2u + (x & 1u)] + 16u * (((y & 1u) ? 0u - j : j - 1u) & 3u);
}

unsigned gt_magic_square(unsigned x, unsigned y) {
  return franklin_less_one(x & 7u, y) + 1u;
}

/* With s = k p + i: floor(8 s / k) = 8 p + floor(8 i / k), so q = floor(8 s
 * / k) gives p = q / 8 and p + floor(8 i / k) = q - 7 p, which is q + p
 * modulo 8: one division. */
SAMPLE_NOINLINE unsigned gt_square_index(unsigned s, unsigned k) {
  unsigned q = 8u * s / k;
  return (q + (q >> 3)) & 7u;
}

SAMPLE_NOINLINE unsigned gt_motion_time(unsigned sx, unsigned sy, unsigned k) {
  return franklin_less_one(gt_square_index(sx, k), gt_square_index(sy, k)) << 10 |
         (gt_rng(sx, sy, 0, 1, GT_RNG_TIME) & 1023u);
}

void gt_sample_point(unsigned px, unsigned py, unsigned s, unsigned k, unsigned depth,
                     unsigned purpose, unsigned index, int disc, int32_t xy[2]) {
  unsigned kk = k * k, t = s, a = 0, b = 0;
  if (kk > 1) {
    /* the pixel's shift of the strata: one number per pixel, depth,
     * purpose and index (sample field 0xFFFF: no sample has it) */
    uint32_t shift = gt_rng(px, py, 0xFFFFu | index << 16, depth, purpose) >> 16;
    t += (unsigned)((shift * kk) >> 16);
    if (t >= kk)
      t -= kk;
    stratum(t, k, &a, &b);
  }
  for (unsigned draw = 0; draw < 15; draw++) {
    uint32_t r = gt_rng(px, py, s | index << 16 | draw << 24, depth, purpose);
    xy[0] = (int32_t)gt_sample_offset(GT_SAMPLER_JITTERED, a, k, r);
    xy[1] = (int32_t)gt_sample_offset(GT_SAMPLER_JITTERED, b, k, r >> 16);
    if (!disc)
      return;
    xy[0] = 2 * xy[0] - 65536;
    xy[1] = 2 * xy[1] - 65536;
    if (in_lens(xy[0], xy[1]))
      return;
    a = b = 0; /* after the first: the whole square */
    k = 1;
  }
  xy[0] = xy[1] = 0;
}

/* ---- SAMPLING ---- */

size_t gt_hm_sampling_bytes(unsigned k, unsigned filter) {
  if (k - 1u >= GT_SAMPLE_K_MAX || filter >= GT_FILTERS)
    return 0;
  return GT_HM_SAMPLING_HEADER_BYTES + 2u * k * (2u * gt_filter_radius(filter) + 1u);
}

static int sampling_ok(const gt_hm_sampling *s) {
  size_t bytes = gt_hm_sampling_bytes(s->k, s->filter);
  if (!bytes || s->sampler >= GT_SAMPLERS || !s->weight ||
      (s->sampler == GT_SAMPLER_RANDOM && s->filter != GT_FILTER_BOX))
    return 0;
  unsigned n = (unsigned)(bytes - GT_HM_SAMPLING_HEADER_BYTES) / 2u;
  int32_t total = 0;
  for (unsigned e = 0; e < n; e++) {
    total += s->weight[e];
    if (s->weight[e] != s->weight[n - 1u - e]) /* (i, d) against (k-1-i, -d) */
      return 0;
  }
  return total == GT_FILTER_ONE;
}

int gt_hm_sampling_encode(const gt_hm_sampling *s, uint8_t *out, size_t cap) {
  if (!s || !out || !sampling_ok(s))
    return GT_EINVAL;
  size_t bytes = gt_hm_sampling_bytes(s->k, s->filter);
  if (cap < bytes)
    return GT_ESHORT;
  out[0] = GT_H_SAMPLING;
  out[1] = s->k;
  out[2] = s->sampler;
  out[3] = s->filter;
  for (size_t e = 0; 4u + 2u * e < bytes; e++)
    gt_put_u16(out + 4 + 2 * e, (uint16_t)s->weight[e]);
  return (int)bytes;
}

int gt_hm_sampling_decode(const uint8_t *msg, size_t len, gt_hm_sampling *s) {
  if (len == 0)
    return GT_ESHORT;
  if (!msg || !s || !s->weight || msg[0] != GT_H_SAMPLING)
    return GT_EINVAL;
  if (len < GT_HM_SAMPLING_HEADER_BYTES)
    return GT_ESHORT;
  size_t bytes = gt_hm_sampling_bytes(msg[1], msg[3]);
  if (!bytes)
    return GT_EINVAL;
  if (len != bytes)
    return len < bytes ? GT_ESHORT : GT_EINVAL;
  /* the checks of sampling_ok in one pass over the wire's table */
  unsigned n = (unsigned)(bytes - GT_HM_SAMPLING_HEADER_BYTES) / 2u;
  int32_t total = 0;
  int mirrored = 1;
  for (unsigned e = 0; e < n; e++) {
    int16_t w = (int16_t)gt_get_u16(msg + 4 + 2 * e);
    s->weight[e] = w;
    total += w;
    if (e >= n / 2u && w != s->weight[n - 1u - e])
      mirrored = 0;
  }
  if (!mirrored || total != GT_FILTER_ONE || msg[2] >= GT_SAMPLERS ||
      (msg[2] == GT_SAMPLER_RANDOM && msg[3] != GT_FILTER_BOX))
    return GT_EINVAL;
  s->k = msg[1];
  s->sampler = msg[2];
  s->filter = msg[3];
  return GT_OK;
}

/* ---- SUMS ---- */

static int sums_ok(const gt_hm_sums *s) {
  return s->sum && s->count >= 1 && s->count <= GT_HM_SUMS_PER_MSG && s->y < GT_SUMS_COORD_MAX &&
         (uint32_t)s->x0 + s->count <= GT_SUMS_COORD_MAX;
}

int gt_hm_sums_encode(const gt_hm_sums *s, uint8_t *out, size_t cap) {
  if (!s || !out || !sums_ok(s))
    return GT_EINVAL;
  size_t bytes = GT_HM_SUMS_HEADER_BYTES + 12u * s->count;
  if (cap < bytes)
    return GT_ESHORT;
  out[0] = GT_H_SUMS;
  gt_put_u16(out + 1, s->y);
  gt_put_u16(out + 3, s->x0);
  gt_put_u16(out + 5, s->count);
  for (unsigned e = 0; e < 3u * s->count; e++)
    gt_put_u32(out + 7 + 4 * e, s->sum[e]);
  return (int)bytes;
}

int gt_hm_sums_decode(const uint8_t *msg, size_t len, gt_hm_sums *s) {
  if (len == 0)
    return GT_ESHORT;
  if (!msg || !s || !s->sum || msg[0] != GT_H_SUMS)
    return GT_EINVAL;
  if (len < GT_HM_SUMS_HEADER_BYTES)
    return GT_ESHORT;
  gt_hm_sums t;
  t.sum = s->sum;
  t.y = gt_get_u16(msg + 1);
  t.x0 = gt_get_u16(msg + 3);
  t.count = gt_get_u16(msg + 5);
  if (!sums_ok(&t))
    return GT_EINVAL;
  size_t bytes = GT_HM_SUMS_HEADER_BYTES + 12u * t.count;
  if (len != bytes)
    return len < bytes ? GT_ESHORT : GT_EINVAL;
  for (unsigned e = 0; e < 3u * t.count; e++)
    t.sum[e] = gt_get_u32(msg + 7 + 4 * e);
  *s = t;
  return GT_OK;
}
