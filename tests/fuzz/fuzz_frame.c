/*
 * fuzz_frame.c - the byte-stream framing (protocol/gt_frame.h) on
 * arbitrary bytes: a decoder with a buffer of the size the input's first
 * byte picks (the host link's, the largest, or a small one that overflows)
 * is fed the rest. Every payload it accepts must be a sane length, and
 * must come back unchanged from gt_frame_encode (and gt_frame_encode2 with
 * any split) through a fresh decoder, in exactly one frame. With the
 * full buffer, the byte-by-byte decoder (gt_frame_rx_byte) must agree with
 * it on every byte: the same frames, the same payloads, the same refusals.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_frame.h"
#include "gt_hostlink.h"
#include "gt_wire.h"

#define FULL_CAP GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)

static uint8_t decbuf[FULL_CAP];

/* Encode payload, check the frame's shape, decode it again. */
static void round_trip(const uint8_t *payload, size_t n, size_t split) {
  static uint8_t frame[FULL_CAP], frame2[FULL_CAP], back[FULL_CAP];
  int len = gt_frame_encode(payload, n, frame, GT_FRAME_ENCODED_MAX(n));
  FUZZ_CHECK(len > 0 && (size_t)len <= GT_FRAME_ENCODED_MAX(n));
  /* one frame, one delimiter, at the end */
  FUZZ_CHECK(frame[len - 1] == 0);
  FUZZ_CHECK(memchr(frame, 0, (size_t)len - 1) == NULL);
  /* the two-part encoder gives the same bytes wherever the payload is cut */
  int len2 = gt_frame_encode2(payload, split, payload + split, n - split, frame2, sizeof frame2);
  FUZZ_CHECK(len2 == len && memcmp(frame, frame2, (size_t)len) == 0);
  /* a cap one short of the worst case is refused before anything is written */
  FUZZ_CHECK(gt_frame_encode(payload, n, frame2, GT_FRAME_ENCODED_MAX(n) - 1) == GT_ESHORT);

  gt_frame_decoder d;
  gt_frame_decoder_init(&d, back, sizeof back);
  for (int i = 0; i < len; i++) {
    int r = gt_frame_feed(&d, frame[i]);
    if (i < len - 1) {
      FUZZ_CHECK(r == 0);
    } else {
      FUZZ_CHECK(r == (int)n);
      FUZZ_CHECK(memcmp(d.buf, payload, n) == 0);
    }
  }
  FUZZ_CHECK(d.frames_ok == 1 && d.frames_bad == 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  uint8_t sel = fuzz_u8(&in);
  size_t cap = sel < 128 ? FULL_CAP : sel < 192 ? GT_HL_FRAME_MAX : (size_t)(sel - 191);
  gt_frame_decoder d;
  gt_frame_decoder_init(&d, decbuf, cap);
  uint32_t good = 0, bad = 0;
  static uint8_t payload[FULL_CAP], streamed[GT_FRAME_PAYLOAD_MAX];
  gt_frame_rx rx;
  gt_frame_rx_init(&rx);
  size_t nstreamed = 0;
  for (size_t i = 0; i < in.n; i++) {
    int r = gt_frame_feed(&d, in.p[i]);
    FUZZ_CHECK(d.len <= d.cap);
    if (cap == FULL_CAP) {
      uint8_t b;
      int e = gt_frame_rx_byte(&rx, in.p[i], &b);
      if (e == GT_FRAME_BYTE) {
        FUZZ_CHECK(nstreamed < sizeof streamed && rx.n == nstreamed + 1);
        streamed[nstreamed++] = b;
        e = 0;
      }
      FUZZ_CHECK(r > 0 ? e == GT_FRAME_END && rx.n == (uint32_t)r && nstreamed == (size_t)r &&
                             memcmp(streamed, d.buf, (size_t)r) == 0
                       : e == r);
      if (r != 0)
        nstreamed = 0;
    }
    if (r == 0)
      continue;
    if (r < 0) {
      FUZZ_CHECK(r == GT_EINVAL);
      FUZZ_CHECK(in.p[i] == 0);
      bad++;
      continue;
    }
    FUZZ_CHECK(in.p[i] == 0);
    FUZZ_CHECK((size_t)r <= GT_FRAME_PAYLOAD_MAX);
    FUZZ_CHECK((size_t)r + 2 <= cap); /* the payload and its CRC came through the buffer */
    FUZZ_CHECK(d.len == 0);
    good++;
    memcpy(payload, d.buf, (size_t)r);
    round_trip(payload, (size_t)r, (size_t)r * sel / 255u);
  }
  FUZZ_CHECK(d.frames_ok == good && d.frames_bad == bad);
  FUZZ_CHECK(cap != FULL_CAP || (rx.frames_ok == good && rx.frames_bad == bad));
  return 0;
}
