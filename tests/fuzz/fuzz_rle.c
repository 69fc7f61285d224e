/*
 * fuzz_rle.c - the PIXELS run-length code (protocol/gt_rle.h) both ways.
 * Input: a pixel count (u16, at most 4096: a row), then bytes. As coded
 * bytes they are decoded into a buffer of exactly count pixels (a sanitizer
 * build catches a write past it); what decodes must re-encode within
 * GT_RLE_MAX_BYTES and decode to the same pixels. As raw pixels they are
 * encoded into a buffer of exactly GT_RLE_MAX_BYTES and must decode back
 * unchanged. The encoder's output must be canonical as gt_rle.h says: two
 * equal pixels side by side are always a repeat, never in a literal.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_rle.h"
#include "gt_wire.h"

static void check_canonical(const uint8_t *code, size_t n) {
  size_t o = 0;
  while (o < n) {
    unsigned c = code[o++];
    if (c >= 128u) {
      o += 3;
      continue;
    }
    for (unsigned k = 1; k <= c; k++)
      FUZZ_CHECK(memcmp(code + o + 3u * (k - 1), code + o + 3u * k, 3) != 0);
    o += 3u * (c + 1u);
  }
}

/* Encode count pixels, check the bound and decode them back. */
static void encode_back(const uint8_t *rgb, unsigned count) {
  size_t cap = GT_RLE_MAX_BYTES(count);
  uint8_t *code = malloc(cap ? cap : 1), *back = malloc(count ? 3u * count : 1);
  FUZZ_CHECK(code && back);
  int n = gt_rle_encode(rgb, count, code, cap);
  FUZZ_CHECK(n >= 0 && (size_t)n <= cap);
  FUZZ_CHECK((n == 0) == (count == 0));
  check_canonical(code, (size_t)n);
  FUZZ_CHECK(gt_rle_decode(code, (size_t)n, back, count) == GT_OK);
  FUZZ_CHECK(memcmp(back, rgb, 3u * count) == 0);
  /* one byte short of what it needs must be refused */
  if (n > 0)
    FUZZ_CHECK(gt_rle_encode(rgb, count, code, (size_t)n - 1) == GT_ESHORT);
  free(code);
  free(back);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  unsigned count = fuzz_u16(&in) % 4097u;
  uint8_t *rgb = malloc(count ? 3u * count : 1);
  FUZZ_CHECK(rgb != NULL);
  if (gt_rle_decode(in.p, in.n, rgb, count) == GT_OK)
    encode_back(rgb, count);
  free(rgb);

  /* the rest as raw pixels */
  unsigned raw = (unsigned)(in.n / 3u);
  if (raw > 4096u)
    raw = 4096u;
  encode_back(in.p, raw);
  return 0;
}
