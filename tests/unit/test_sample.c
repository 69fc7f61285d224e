/*
 * test_sample.c - stochastic sampling (docs/sampling.md): the shared
 * vectors in protocol/vectors/sample.hex (written by the Python twin,
 * protocol/python/gtsample.py) against the C side; the prenormalised
 * filter tables, each pixel receiving exactly 1.0 in weights, borders
 * included; and the node's sums of a sampled frame the same in any order.
 */
#include "gt_test.h"
#include "gt_wire.h"
#include "gt_vectors.h"
#include "gt_filter.h"
#include "gt_sample.h"

#define VEC_FILE "protocol/vectors/sample.hex"

static const char *const records[] = {"rng",  "offset",   "subpixel", "term", "reflect",
                                      "q12",  "sampling", "sums",     "lens", "point",
                                      "time", "square",   NULL};
enum {
  R_RNG,
  R_OFFSET,
  R_SUBPIXEL,
  R_TERM,
  R_REFLECT,
  R_Q12,
  R_SAMPLING,
  R_SUMS,
  R_LENS,
  R_POINT,
  R_TIME,
  R_SQUARE,
  R_COUNT
};
static const char *const hex_keys[] = {"hex", NULL};
static const gt_vec_format format = {records, hex_keys, 512};

static long long take(gt_vec *v, const char *key) {
  gt_vec_ints *f = gt_vec_find_i(v, key);
  if (!f || f->n != 1)
    return -1234567;
  f->used = 1;
  return f->v[0];
}

static gt_vec_ints *take_list(gt_vec *v, const char *key) {
  gt_vec_ints *f = gt_vec_find_i(v, key);
  if (f)
    f->used = 1;
  return f;
}

static int counts[R_COUNT]; /* vectors of each kind */

static const char *check_sampling(gt_vec *v, const gt_vec_bytes *hex) {
  int16_t w[GT_FILTER_TABLE_MAX];
  gt_hm_sampling s = {0, 0, 0, w};
  uint8_t *in = gt_heap_exact(hex->b, hex->n);
  int rc = gt_hm_sampling_decode(in, hex->n, &s);
  free(in);
  if (v->err != GT_OK)
    return rc == v->err ? NULL : gt_test_fmt("decode gave %d, want %d", rc, v->err);
  if (rc != GT_OK)
    return gt_test_fmt("decode refused (%d)", rc);
  gt_vec_ints *wl = take_list(v, "weight");
  if (s.k != take(v, "k") || s.sampler != take(v, "sampler") || s.filter != take(v, "filter") ||
      !wl)
    return "fields differ";
  for (unsigned e = 0; e < wl->n; e++)
    if (w[e] != wl->v[e])
      return gt_test_fmt("weight %u differs", e);
  uint8_t out[600];
  int len = gt_hm_sampling_encode(&s, out, sizeof out);
  if (len != (int)hex->n || memcmp(out, hex->b, hex->n))
    return "encoding differs";
  if (gt_hm_sampling_encode(&s, out, hex->n - 1) != GT_ESHORT)
    return "encoder took a short buffer";
  /* the filter of the host gives this very table */
  int16_t mine[GT_FILTER_TABLE_MAX];
  if (gt_filter_table(s.filter, s.k, mine) != wl->n || memcmp(mine, w, wl->n * sizeof w[0]))
    return "gt_filter_table gives another table";
  return NULL;
}

static const char *check_sums(gt_vec *v, const gt_vec_bytes *hex) {
  uint32_t sum[3 * GT_HM_SUMS_PER_MSG];
  gt_hm_sums s = {0, 0, 0, sum};
  uint8_t *in = gt_heap_exact(hex->b, hex->n);
  int rc = gt_hm_sums_decode(in, hex->n, &s);
  free(in);
  if (v->err != GT_OK)
    return rc == v->err ? NULL : gt_test_fmt("decode gave %d, want %d", rc, v->err);
  gt_vec_ints *sl = take_list(v, "sum");
  if (rc != GT_OK || s.y != take(v, "y") || s.x0 != take(v, "x0") || !sl || 3u * s.count != sl->n)
    return gt_test_fmt("decode %d or fields differ", rc);
  for (unsigned e = 0; e < sl->n; e++)
    if (sum[e] != (uint32_t)sl->v[e])
      return gt_test_fmt("sum %u differs", e);
  uint8_t out[GT_HM_SUMS_MAX_BYTES];
  int len = gt_hm_sums_encode(&s, out, sizeof out);
  if (len != (int)hex->n || memcmp(out, hex->b, hex->n))
    return "encoding differs";
  return NULL;
}

static const char *check_vector(gt_vec *v) {
  counts[v->kind]++;
  const gt_vec_bytes *hex = gt_vec_find_b(v, "hex");
  long long got = 0, want = 0;
  switch (v->kind) {
  case R_RNG: {
    long long px = take(v, "px"), py = take(v, "py"), s = take(v, "sample"), d = take(v, "depth"),
              p = take(v, "purpose");
    got = gt_rng((unsigned)px, (unsigned)py, (unsigned)s, (unsigned)d, (unsigned)p);
    want = take(v, "value");
    break;
  }
  case R_OFFSET: {
    long long sa = take(v, "sampler"), i = take(v, "i"), k = take(v, "k"), r = take(v, "r");
    got = gt_sample_offset((unsigned)sa, (unsigned)i, (unsigned)k, (uint32_t)r);
    want = take(v, "value");
    break;
  }
  case R_LENS: {
    long long px = take(v, "px"), py = take(v, "py"), s = take(v, "s"), k = take(v, "k");
    int32_t xy[2];
    gt_lens_point((unsigned)px, (unsigned)py, (unsigned)s, (unsigned)k, xy);
    if (xy[0] != take(v, "x") || xy[1] != take(v, "y"))
      return gt_test_fmt("lens point (%ld, %ld)", (long)xy[0], (long)xy[1]);
    break;
  }
  case R_TIME: {
    long long sx = take(v, "sx"), sy = take(v, "sy"), k = take(v, "k");
    got = gt_motion_time((unsigned)sx, (unsigned)sy, (unsigned)k);
    want = take(v, "value");
    break;
  }
  case R_SQUARE: {
    long long x = take(v, "x"), y = take(v, "y");
    got = gt_magic_square((unsigned)x, (unsigned)y);
    want = take(v, "value");
    break;
  }
  case R_POINT: {
    long long px = take(v, "px"), py = take(v, "py"), s = take(v, "s"), k = take(v, "k");
    long long d = take(v, "depth"), p = take(v, "purpose"), ix = take(v, "index");
    long long disc = take(v, "disc");
    int32_t xy[2];
    gt_sample_point((unsigned)px, (unsigned)py, (unsigned)s, (unsigned)k, (unsigned)d, (unsigned)p,
                    (unsigned)ix, (int)disc, xy);
    if (xy[0] != take(v, "x") || xy[1] != take(v, "y"))
      return gt_test_fmt("sample point (%ld, %ld)", (long)xy[0], (long)xy[1]);
    break;
  }
  case R_SUBPIXEL: {
    /* what generate_primary writes and absorb_sample reads back */
    long long px = take(v, "px"), py = take(v, "py"), s = take(v, "s"), k = take(v, "k");
    long long sx = take(v, "sx"), sy = take(v, "sy");
    if (px * k + s % k != sx || py * k + s / k != sy)
      return "subpixel differs";
    if (sx / k != px || sy / k != py || (sy % k) * k + sx % k != s)
      return "subpixel does not give back its sample";
    break;
  }
  case R_TERM: {
    long long w = take(v, "w"), val = take(v, "value");
    got = gt_sample_term((int32_t)w, (uint16_t)val);
    want = take(v, "term");
    break;
  }
  case R_REFLECT: {
    long long x = take(v, "x"), n = take(v, "n");
    got = gt_sample_reflect((int)x, (unsigned)n);
    want = take(v, "value");
    break;
  }
  case R_Q12: {
    long long s = take(v, "sum");
    got = gt_sum_to_q12((uint32_t)s);
    want = take(v, "value");
    break;
  }
  case R_SAMPLING:
    if (!hex)
      return "no hex";
    {
      const char *why = check_sampling(v, hex);
      if (why)
        return why;
    }
    break;
  default:
    if (!hex)
      return "no hex";
    {
      const char *why = check_sums(v, hex);
      if (why)
        return why;
    }
  }
  if (got != want)
    return gt_test_fmt("got %lld, want %lld", got, want);
  const char *unused = gt_vec_unused(v);
  return unused && v->err == GT_OK ? gt_test_fmt("key %s not checked", unused) : NULL;
}

static void test_vectors(void) {
  static gt_vec vec;
  int count;
  const char *why = gt_vec_check_file(VEC_FILE, &format, &vec, check_vector, &count);
  GT_CHECK(why == NULL, "%s", why);
  for (int r = 0; r < R_COUNT; r++)
    GT_CHECK(counts[r] > 0, "no %s vectors", records[r]);
  printf("# %d sampling vectors\n", count);
}

/* Every filter and k: the table sums to GT_FILTER_ONE and is its own
 * mirror; and on small images (narrower than the footprint too) every
 * pixel receives weights summing to exactly GT_FILTER_ONE^2, the sum the
 * node's accumulation (absorb_sample) makes, reflected at the edges. */
static void test_tables_sum_to_one_per_pixel(void) {
  static const unsigned ks[] = {1, 2, 3, 4, 5, 8, 16, 32};
  static const unsigned sizes[][2] = {{1, 1}, {2, 3}, {5, 4}, {7, 7}, {3, 1}};
  for (int f = 0; f < GT_FILTERS; f++)
    for (unsigned ki = 0; ki < sizeof ks / sizeof ks[0]; ki++) {
      unsigned k = ks[ki], r = gt_filter_radius((unsigned)f), taps = 2 * r + 1;
      int16_t w[GT_FILTER_TABLE_MAX];
      unsigned n = gt_filter_table(f, k, w);
      GT_CHECK(n == k * taps, "filter %d k %u: %u entries", f, k, n);
      long total = 0;
      for (unsigned e = 0; e < n; e++) {
        total += w[e];
        GT_CHECK(w[e] == w[n - 1 - e], "filter %d k %u: entry %u not mirrored", f, k, e);
      }
      GT_CHECK(total == GT_FILTER_ONE, "filter %d k %u: sum %ld", f, k, total);
      for (unsigned si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        unsigned iw = sizes[si][0], ih = sizes[si][1];
        int64_t acc[7][7] = {{0}};
        for (unsigned py = 0; py < ih; py++)
          for (unsigned px = 0; px < iw; px++)
            for (unsigned j = 0; j < k; j++)
              for (unsigned i = 0; i < k; i++)
                for (unsigned b = 0; b < taps; b++)
                  for (unsigned a = 0; a < taps; a++)
                    acc[gt_sample_reflect((int)(py + b) - (int)r, ih)]
                       [gt_sample_reflect((int)(px + a) - (int)r, iw)] +=
                        (int32_t)w[i * taps + a] * w[j * taps + b];
        for (unsigned y = 0; y < ih; y++)
          for (unsigned x = 0; x < iw; x++)
            GT_CHECK(acc[y][x] == (int64_t)GT_FILTER_ONE * GT_FILTER_ONE,
                     "filter %d k %u image %ux%u: pixel (%u,%u) gets %lld", f, k, iw, ih, x, y,
                     (long long)acc[y][x]);
      }
    }
  GT_CHECK(gt_filter_table(GT_FILTERS, 4, NULL) == 0, "a bad filter gives a table");
  GT_CHECK(gt_filter_table(GT_FILTER_BOX, 33, NULL) == 0, "k 33 gives a table");
}

/* A return's light 1.0 spread with weight 1.0 (a box, one sample) is
 * exactly 2^20, and 2^20 turns back into Q4.12 4096: the unsampled frame's
 * value, which --samples 1 --sampler regular reproduces bit for bit. */
static void test_units(void) {
  int32_t one = GT_FILTER_ONE * GT_FILTER_ONE;
  GT_CHECK(gt_sample_term(one, GT_RET_ONE) == 1 << GT_SUM_ONE_SHIFT, "1.0 x 1.0");
  for (uint32_t v = 0; v < 65536; v += 97)
    GT_CHECK(gt_sum_to_q12((uint32_t)gt_sample_term(one, (uint16_t)v)) == v, "value %u", v);
  GT_CHECK(gt_sum_to_q12((uint32_t)-5) == 0, "a negative sum is black");
}

/* The sums of many weighted returns, added in two different orders and
 * split between two "nodes" differently: the same totals (the argument
 * for bit-identical images over shapes and schedules). */
static void test_sums_order_free(void) {
  int16_t w[GT_FILTER_TABLE_MAX];
  unsigned n = gt_filter_table(GT_FILTER_MITCHELL, 4, w);
  GT_CHECK(n == 20, "mitchell k 4");
  uint32_t a = 0, b = 0, c1 = 0, c2 = 0;
  for (unsigned t = 0; t < 1000; t++) {
    uint32_t r = gt_rng(t, 0, t, 1, 5);
    int32_t wt = (int32_t)w[r % n] * w[(r >> 8) % n];
    uint16_t val = (uint16_t)(r >> 16);
    a += (uint32_t)gt_sample_term(wt, val);
    if (t % 3)
      c1 += (uint32_t)gt_sample_term(wt, val);
    else
      c2 += (uint32_t)gt_sample_term(wt, val);
  }
  for (unsigned t = 1000; t-- > 0;) {
    uint32_t r = gt_rng(t, 0, t, 1, 5);
    b += (uint32_t)gt_sample_term((int32_t)w[r % n] * w[(r >> 8) % n], (uint16_t)(r >> 16));
  }
  GT_CHECK(a == b && a == c1 + c2, "order changes the sum: %u %u %u", a, b, c1 + c2);
}

/* Motion blur's instants (docs/sampling.md, "Motion blur"): Franklin's
 * square is magic; every instant lies in [0, 1) in the stratum of its
 * cell; with one sample per pixel every 8 x 8 block of pixels takes all 64
 * strata; with 4 x 4 samples each pixel's instants fall 4 in each quarter
 * of the shutter; with 8 x 8 each pixel takes all 64. */
static void test_motion_time(void) {
  unsigned seen[64] = {0}, quarter[4] = {0};
  for (unsigned y = 0; y < 8; y++) {
    unsigned row = 0, col = 0;
    for (unsigned x = 0; x < 8; x++) {
      unsigned m = gt_magic_square(x, y);
      GT_CHECK(m >= 1 && m <= 64, "square (%u, %u) = %u", x, y, m);
      seen[m - 1]++;
      row += m;
      col += gt_magic_square(y, x);
    }
    GT_CHECK(row == 260 && col == 260, "row or column %u sums to %u, %u", y, row, col);
  }
  for (unsigned m = 0; m < 64; m++)
    GT_CHECK(seen[m] == 1, "%u appears %u times", m + 1, seen[m]);
  for (unsigned n = 0; n < 200000; n++) {
    uint32_t r = gt_rng(n, 7, n, 3, 9);
    unsigned k = 1u + r % 32u, sx = (r >> 5) & 4095u, sy = (r >> 17) & 4095u;
    unsigned t = gt_motion_time(sx, sy, k);
    unsigned m = gt_magic_square(gt_square_index(sx, k), gt_square_index(sy, k));
    GT_CHECK(t < 65536 && (m - 1) * 1024 <= t && t < m * 1024, "t %u outside stratum %u", t, m);
    quarter[(t & 1023u) >> 8]++;
  }
  for (unsigned q = 0; q < 4; q++) /* the jitter uniform within the stratum */
    GT_CHECK(quarter[q] > 48000 && quarter[q] < 52000, "jitter quarter %u: %u", q, quarter[q]);
  for (unsigned b = 0; b < 3; b++) {
    unsigned mask[2] = {0, 0};
    for (unsigned y = 0; y < 8; y++)
      for (unsigned x = 0; x < 8; x++) {
        unsigned c = gt_motion_time(8 * (37 * b) + x, 8 * (11 * b) + y, 1) >> 10;
        mask[c / 32] |= 1u << (c % 32);
      }
    GT_CHECK(mask[0] == 0xFFFFFFFFu && mask[1] == 0xFFFFFFFFu, "8 x 8 pixels miss a stratum");
  }
  for (unsigned p = 0; p < 50; p++) {
    unsigned px = p * 7u % 1024u, py = p * 13u % 1024u, q[4] = {0, 0, 0, 0}, all[2] = {0, 0};
    for (unsigned j = 0; j < 4; j++)
      for (unsigned i = 0; i < 4; i++)
        q[gt_motion_time(4 * px + i, 4 * py + j, 4) >> 14]++;
    GT_CHECK(q[0] == 4 && q[1] == 4 && q[2] == 4 && q[3] == 4, "pixel %u: %u %u %u %u", p, q[0],
             q[1], q[2], q[3]);
    for (unsigned j = 0; j < 8; j++)
      for (unsigned i = 0; i < 8; i++) {
        unsigned c = gt_motion_time(8 * px + i, 8 * py + j, 8) >> 10;
        all[c / 32] |= 1u << (c % 32);
      }
    GT_CHECK(all[0] == 0xFFFFFFFFu && all[1] == 0xFFFFFFFFu, "64 samples miss a stratum");
  }
}

/* The encoders refuse what the decoders refuse. */
static void test_encoders_refuse(void) {
  int16_t w[GT_FILTER_TABLE_MAX];
  uint8_t out[600];
  gt_filter_table(GT_FILTER_TENT, 4, w);
  gt_hm_sampling s = {4, GT_SAMPLER_JITTERED, GT_FILTER_TENT, w};
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == 28, "tent k 4 is 28 bytes");
  s.sampler = GT_SAMPLER_RANDOM;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "random with tent");
  s.sampler = 3;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "sampler 3");
  s.sampler = GT_SAMPLER_REGULAR;
  s.k = 0;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "k 0");
  s.k = 4;
  w[0]++;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "a table not mirrored");
  w[11]++;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "a table summing to 2050");
  s.weight = NULL;
  GT_CHECK(gt_hm_sampling_encode(&s, out, sizeof out) == GT_EINVAL, "no table");
  uint32_t sum[3 * GT_HM_SUMS_PER_MSG] = {0};
  gt_hm_sums m = {4095, 4080, 17, sum};
  GT_CHECK(gt_hm_sums_encode(&m, out, sizeof out) == GT_EINVAL, "17 pixels");
  m.count = 16;
  GT_CHECK(gt_hm_sums_encode(&m, out, sizeof out) == GT_HM_SUMS_MAX_BYTES, "16 pixels");
  GT_CHECK(gt_hm_sums_encode(&m, out, GT_HM_SUMS_MAX_BYTES - 1) == GT_ESHORT, "short buffer");
  m.x0 = 4084; /* 4084 + 16 = 4100: the last SUMS column is 4099 */
  GT_CHECK(gt_hm_sums_encode(&m, out, sizeof out) == GT_HM_SUMS_MAX_BYTES, "up to 4100");
  m.x0 = 4085;
  GT_CHECK(gt_hm_sums_encode(&m, out, sizeof out) == GT_EINVAL, "past column 4099");
  m.x0 = 0;
  m.y = 4100;
  GT_CHECK(gt_hm_sums_encode(&m, out, sizeof out) == GT_EINVAL, "row 4100");
}

int main(void) {
  GT_RUN(test_vectors);
  GT_RUN(test_tables_sum_to_one_per_pixel);
  GT_RUN(test_units);
  GT_RUN(test_sums_order_free);
  GT_RUN(test_encoders_refuse);
  GT_RUN(test_motion_time);
  GT_TEST_EXIT();
}
