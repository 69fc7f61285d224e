/*
 * test_rle.c - run-length coding of 8-bit RGB pixel rows (protocol/gt_rle.c),
 * the PIXELS read-back of the host line: exact bytes for hand-made rows,
 * round trips of random and structured rows with the encoding checked to
 * be the canonical one (the Python twin must produce the same bytes, so
 * "decodes back" is not enough), and the decoder against an independent
 * model on every input of up to two bytes and on random ones.
 * protocol/vectors/hostlink.hex holds more exact cases, checked by
 * test_hostlink.c and protocol/python/test_gthostlink.py.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "gt_rle.h"
#include "gt_test.h"
#include "gt_wire.h"

#define MAXPX 700

static uint8_t rgb[3 * MAXPX], out[GT_RLE_MAX_BYTES(MAXPX) + 16], back[3 * MAXPX + 16];

static void set_px(uint8_t *p, unsigned i, uint8_t r, uint8_t g, uint8_t b) {
  p[3 * i] = r;
  p[3 * i + 1] = g;
  p[3 * i + 2] = b;
}

static int px_eq(const uint8_t *p, unsigned i, unsigned j) {
  return memcmp(p + 3 * i, p + 3 * j, 3) == 0;
}

/* Pixels given as one letter each ('a'..'z' distinct colours). */
static unsigned row_of(const char *s) {
  unsigned n = 0;
  for (; *s; s++, n++)
    set_px(rgb, n, (uint8_t)(*s * 3), (uint8_t)(*s ^ 0x55), (uint8_t)(255 - *s));
  return n;
}

/* The control bytes of row's encoding, as hex (pixels left out: a
 * control byte says how many follow). */
static int check_bytes(const char *row, const char *want_hex, char *why_s, size_t cap) {
  unsigned n = row_of(row);
  int len = gt_rle_encode(rgb, n, out, sizeof out);
  char got[64];
  size_t k = 0;
  got[0] = 0;
  for (int o = 0; o < len;) {
    unsigned c = out[o];
    k += (size_t)snprintf(got + k, sizeof got - k, "%02x", c);
    o += 1 + 3 * (c < 128 ? (int)c + 1 : 1);
  }
  if (len < 0 || strcmp(got, want_hex) != 0) {
    snprintf(why_s, cap, "row %s: control bytes %s, expected %s", row, got, want_hex);
    return 0;
  }
  return 1;
}

/* Hand-made rows: the control bytes of the canonical encoding (a literal
 * of k pixels is k - 1; a run of k is k + 126). */
static void test_exact_control_bytes(void) {
  static const struct {
    const char *row, *ctl;
  } c[] = {
      {"a", "00"},          {"ab", "01"},
      {"aa", "80"},         {"aaa", "81"},
      {"aab", "8000"},      {"abb", "0080"},
      {"abbc", "008000"},   {"abcc", "0180"},
      {"aabcc", "800080"},  {"abab", "03"},
      {"aabb", "8080"},     {"abcdeeeeef", "038300"},
      {"aaaaaaaaaa", "88"}, {"abbbbbbbbbbb", "0089"},
  };
  char why_s[512];
  for (unsigned k = 0; k < sizeof c / sizeof c[0]; k++)
    GT_CHECK(check_bytes(c[k].row, c[k].ctl, why_s, sizeof why_s), "%s", why_s);
}

/* Whole encodings, pixels included, worked out by hand. */
static void test_exact_bytes(void) {
  uint8_t p[3 * 300];
  /* 20 black, 9 red, one (1,2,3): 92 000000, 87 c80a0a, 00 010203 */
  for (unsigned i = 0; i < 30; i++)
    set_px(p, i,
           i < 20   ? 0
           : i < 29 ? 200
                    : 1,
           i < 20   ? 0
           : i < 29 ? 10
                    : 2,
           i < 20   ? 0
           : i < 29 ? 10
                    : 3);
  const uint8_t want1[] = {0x92, 0, 0, 0, 0x87, 0xc8, 0x0a, 0x0a, 0x00, 1, 2, 3};
  int n = gt_rle_encode(p, 30, out, sizeof out);
  GT_CHECK(n == (int)sizeof want1 && memcmp(out, want1, sizeof want1) == 0, "row 1: %d bytes", n);
  /* 300 white: runs of 129, 129, then 42: ff ff 2a + 126 = a8 */
  memset(p, 0xff, sizeof p);
  const uint8_t want2[] = {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xa8, 0xff, 0xff, 0xff};
  n = gt_rle_encode(p, 300, out, sizeof out);
  GT_CHECK(n == (int)sizeof want2 && memcmp(out, want2, sizeof want2) == 0, "row 2: %d bytes", n);
  /* 130 white: 129 then one left over, a literal: ff ffffff 00 ffffff */
  const uint8_t want3[] = {0xff, 0xff, 0xff, 0xff, 0x00, 0xff, 0xff, 0xff};
  n = gt_rle_encode(p, 130, out, sizeof out);
  GT_CHECK(n == (int)sizeof want3 && memcmp(out, want3, sizeof want3) == 0, "row 3: %d bytes", n);
  /* nothing */
  GT_CHECK(gt_rle_encode(p, 0, out, 0) == 0, "empty row");
  GT_CHECK(gt_rle_decode(out, 0, back, 0) == GT_OK, "empty decode");
}

/* Tokens of an encoding: checks it is the canonical one for rgb, i.e.
 * what a greedy encoder taking maximal runs (up to 129) and literals that
 * stop before the next pair (up to 128) writes. */
static const char *canonical(const uint8_t *code, int len, const uint8_t *px, unsigned count) {
  unsigned at = 0;
  int prev_kind = -1; /* 0 literal, 1 run */
  unsigned prev_len = 0;
  for (int o = 0; o < len;) {
    unsigned c = code[o++];
    if (c < 128) {
      unsigned lit = c + 1;
      for (unsigned k = 0; k + 1 < lit; k++)
        if (px_eq(px, at + k, at + k + 1))
          return "a literal holds a pair";
      if (at + lit < count && px_eq(px, at + lit - 1, at + lit))
        return "a literal ends where a pair starts";
      if (prev_kind == 0 && prev_len != 128)
        return "two literals in a row, the first short";
      if (prev_kind == 1 && prev_len != 129 && at && px_eq(px, at - 1, at))
        return "a literal continues a short run";
      o += 3 * (int)lit;
      at += lit;
      prev_kind = 0;
      prev_len = lit;
    } else {
      unsigned run = c - 126;
      if (at && px_eq(px, at - 1, at) && !(prev_kind == 1 && prev_len == 129))
        return "a run continues something shorter than 129";
      if (run < 129 && at + run < count && px_eq(px, at, at + run))
        return "a run stops short";
      o += 3;
      at += run;
      prev_kind = 1;
      prev_len = run;
    }
  }
  return at == count ? NULL : "wrong pixel count";
}

static unsigned make_row(unsigned style, unsigned n) {
  uint8_t pal[4][3];
  for (int k = 0; k < 4; k++)
    for (int c = 0; c < 3; c++)
      pal[k][c] = (uint8_t)gt_test_rand64();
  for (unsigned i = 0; i < n;) {
    unsigned k = (unsigned)(gt_test_rand64() % 4), len = 1;
    switch (style) {
    case 0: /* noise */
      set_px(rgb, i, (uint8_t)gt_test_rand64(), (uint8_t)gt_test_rand64(),
             (uint8_t)gt_test_rand64());
      break;
    case 1: /* long runs, as a rendered background */
      len = 1 + (unsigned)(gt_test_rand64() % 300);
      break;
    case 2: /* two colours: pairs and singles everywhere */
      k &= 1;
      break;
    default: /* short runs of four colours */
      len = 1 + (unsigned)(gt_test_rand64() % 4);
    }
    for (unsigned j = 0; j < len && i < n; j++, i++)
      if (style != 0)
        set_px(rgb, i, pal[k][0], pal[k][1], pal[k][2]);
    if (style == 0)
      i++;
  }
  return n;
}

static void test_round_trips(void) {
  for (int round = 0; round < 20000; round++) {
    unsigned n = (unsigned)(gt_test_rand64() % (round % 10 ? 70 : MAXPX + 1));
    make_row((unsigned)round % 4, n);
    int len = gt_rle_encode(rgb, n, out, sizeof out);
    GT_CHECK(len >= 0 && (size_t)len <= GT_RLE_MAX_BYTES(n), "row %d: %d bytes for %u", round, len,
             n);
    const char *bad = canonical(out, len, rgb, n);
    GT_CHECK(!bad, "row %d (style %d, %u pixels): %s", round, round % 4, n, bad);
    memset(back, 0xAA, sizeof back);
    GT_CHECK(gt_rle_decode(out, (size_t)len, back, n) == GT_OK && memcmp(back, rgb, 3 * n) == 0,
             "row %d: no round trip", round);
    GT_CHECK(back[3 * n] == 0xAA, "row %d: decode wrote past count", round);
    /* too little room is GT_ESHORT, never an overrun */
    if (len > 0) {
      size_t cap = (size_t)(gt_test_rand64() % (unsigned)len);
      out[cap] = 0x5A;
      GT_CHECK(gt_rle_encode(rgb, n, out, cap) == GT_ESHORT, "row %d: cap %zu", round, cap);
      GT_CHECK(out[cap] == 0x5A, "row %d: wrote past cap %zu", round, cap);
    }
  }
}

/* The worst rows for size: every pixel differs from its neighbours, and
 * single pixels between pairs. GT_RLE_MAX_BYTES must hold them. */
static void test_worst_case_size(void) {
  for (unsigned n = 1; n <= MAXPX; n++) {
    for (unsigned i = 0; i < n; i++)
      set_px(rgb, i, (uint8_t)i, (uint8_t)(i >> 8), 7);
    int len = gt_rle_encode(rgb, n, out, GT_RLE_MAX_BYTES(n));
    GT_CHECK(len == (int)GT_RLE_MAX_BYTES(n), "all different, %u pixels: %d bytes", n, len);
    for (unsigned i = 0; i < n; i++) { /* a b b c d d ... */
      unsigned colour = 2 * (i / 3) + (i % 3 != 0);
      set_px(rgb, i, (uint8_t)colour, (uint8_t)(colour >> 8), 2);
    }
    len = gt_rle_encode(rgb, n, out, GT_RLE_MAX_BYTES(n));
    GT_CHECK(len > 0 && len <= (int)GT_RLE_MAX_BYTES(n), "singles between pairs, %u", n);
  }
  /* the largest PIXELS message: 64 pixels, 193 bytes + the 7-byte header */
  GT_CHECK(GT_RLE_MAX_BYTES(64) == 193, "GT_RLE_MAX_BYTES(64) = %u", GT_RLE_MAX_BYTES(64));
}

/* An independent model of the decoder's verdict: walk the control bytes
 * and count pixels and bytes; valid iff every token is whole and the
 * pixels total exactly count. */
static int model_valid(const uint8_t *b, size_t n, unsigned count) {
  size_t o = 0;
  unsigned long total = 0;
  while (o < n) {
    unsigned c = b[o];
    size_t need = c < 128 ? 1 + 3 * (size_t)(c + 1) : 4;
    if (o + need > n)
      return 0;
    total += c < 128 ? c + 1 : c - 126;
    if (total > count)
      return 0;
    o += need;
  }
  return total == count;
}

/* Every input of up to two bytes, for counts 0..130; then random inputs. */
static void test_malformed_rejected(void) {
  uint8_t b[64];
  for (unsigned count = 0; count <= 130; count++) {
    GT_CHECK(gt_rle_decode(b, 0, back, count) == (count == 0 ? GT_OK : GT_EINVAL), "empty, %u",
             count);
    for (unsigned x = 0; x < 65536 + 256; x++) {
      size_t n = x < 256 ? 1 : 2;
      b[0] = (uint8_t)(x < 256 ? x : (x - 256) >> 8);
      b[1] = (uint8_t)(x - 256);
      int rc = gt_rle_decode(b, n, back, count);
      GT_CHECK(rc == (model_valid(b, n, count) ? GT_OK : GT_EINVAL), "%zu bytes %02x%02x, %u: %d",
               n, b[0], b[1], count, rc);
      GT_CHECK(rc != GT_OK, "two bytes cannot hold a pixel");
    }
  }
  int accepted = 0;
  for (int round = 0; round < 200000; round++) {
    size_t n = (size_t)(gt_test_rand64() % sizeof b);
    unsigned count = (unsigned)(gt_test_rand64() % 200);
    for (size_t i = 0; i < n; i++) {
      uint64_t r = gt_test_rand64();
      /* control bytes that keep inputs near valid more often */
      b[i] = (uint8_t)(r % 3 == 0 ? (r >> 8) % 4 : r % 3 == 1 ? 128 + (r >> 8) % 4 : r >> 16);
    }
    memset(back, 0xAA, sizeof back);
    int rc = gt_rle_decode(b, n, back, count);
    int want = model_valid(b, n, count);
    GT_CHECK(rc == (want ? GT_OK : GT_EINVAL), "round %d: %d, model %d", round, rc, want);
    GT_CHECK(back[3 * count] == 0xAA, "round %d: wrote past count", round);
    accepted += want;
  }
  GT_CHECK(accepted > 50, "the random inputs were hardly ever valid (%d)", accepted);
  /* near misses: a valid encoding with one byte changed, dropped or added */
  for (int round = 0; round < 20000; round++) {
    unsigned n = (unsigned)(gt_test_rand64() % 40);
    make_row((unsigned)round % 4, n);
    int len = gt_rle_encode(rgb, n, out, sizeof out);
    size_t at = len ? (size_t)(gt_test_rand64() % (unsigned)len) : 0, m = (size_t)len;
    switch (round % 3) {
    case 0:
      if (m)
        out[at] ^= (uint8_t)(1u << (gt_test_rand64() % 8));
      break;
    case 1:
      if (m)
        memmove(out + at, out + at + 1, --m - at);
      break;
    default:
      memmove(out + at + 1, out + at, m - at);
      out[at] = (uint8_t)gt_test_rand64();
      m++;
    }
    int rc = gt_rle_decode(out, m, back, n);
    GT_CHECK(rc == (model_valid(out, m, n) ? GT_OK : GT_EINVAL), "near miss %d: %d", round, rc);
  }
  /* a few by name */
  const struct {
    const char *hex;
    unsigned count;
  } bad[] = {{"000a141e", 0},   {"00", 1},       {"010a141e0000", 2}, {"800a14", 2},
             {"80", 2},         {"810a141e", 2}, {"800a141e", 3},     {"000a141e00000000", 1},
             {"ff0a141e", 128}, {"7f", 128}};
  for (unsigned k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    size_t n = strlen(bad[k].hex) / 2;
    for (size_t i = 0; i < n; i++)
      sscanf(bad[k].hex + 2 * i, "%2hhx", &b[i]);
    GT_CHECK(gt_rle_decode(b, n, back, bad[k].count) == GT_EINVAL, "%s for %u accepted", bad[k].hex,
             bad[k].count);
  }
}

int main(void) {
  GT_RUN(test_exact_control_bytes);
  GT_RUN(test_exact_bytes);
  GT_RUN(test_round_trips);
  GT_RUN(test_worst_case_size);
  GT_RUN(test_malformed_rejected);
  GT_TEST_EXIT();
}
