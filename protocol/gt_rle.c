/*
 * gt_rle.c - run-length coding of 8-bit RGB pixels (see gt_rle.h).
 */
#include "gt_rle.h"
#include "gt_wire.h"

static int same(const uint8_t *a, const uint8_t *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

int gt_rle_encode(const uint8_t *rgb, unsigned count, uint8_t *out, size_t cap) {
  size_t o = 0;
  unsigned i = 0;
  while (i < count) {
    unsigned run = 1;
    while (i + run < count && run < 129u && same(rgb + 3u * i, rgb + 3u * (i + run)))
      run++;
    if (run >= 2) {
      if (o + 4 > cap)
        return GT_ESHORT;
      out[o++] = (uint8_t)(run + 126u);
      for (int c = 0; c < 3; c++)
        out[o++] = rgb[3u * i + (unsigned)c];
      i += run;
      continue;
    }
    /* literals: up to the next pair of equal pixels, at most 128 */
    unsigned lit = 1;
    while (i + lit < count && lit < 128u &&
           !(i + lit + 1 < count && same(rgb + 3u * (i + lit), rgb + 3u * (i + lit + 1))))
      lit++;
    if (o + 1 + 3u * lit > cap)
      return GT_ESHORT;
    out[o++] = (uint8_t)(lit - 1u);
    for (unsigned k = 0; k < 3u * lit; k++)
      out[o++] = rgb[3u * i + k];
    i += lit;
  }
  return (int)o;
}

int gt_rle_decode(const uint8_t *in, size_t n, uint8_t *rgb, unsigned count) {
  size_t o = 0;
  unsigned done = 0;
  while (o < n) {
    unsigned c = in[o++];
    if (c < 128u) {
      unsigned lit = c + 1u;
      if (done + lit > count || o + 3u * lit > n)
        return GT_EINVAL;
      for (unsigned k = 0; k < 3u * lit; k++)
        rgb[3u * done + k] = in[o++];
      done += lit;
    } else {
      unsigned run = c - 126u;
      if (done + run > count || o + 3 > n)
        return GT_EINVAL;
      for (unsigned k = 0; k < run; k++)
        for (unsigned ch = 0; ch < 3; ch++)
          rgb[3u * (done + k) + ch] = in[o + ch];
      o += 3;
      done += run;
    }
  }
  return done == count ? GT_OK : GT_EINVAL;
}
