/* Byte-stream framing (protocol/gt_frame.c): COBS + CRC-16, resync at 0x00. */
#include <stdio.h>
#include <string.h>
#include "gt_frame.h"
#include "gt_test.h"
#include "gt_wire.h"

static uint8_t enc[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
static uint8_t decbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];

/* Feed bytes; return the last payload length reported (or 0 / error). */
static int feed_all(gt_frame_decoder *d, const uint8_t *b, size_t n, uint8_t *out, int *frames) {
  int last = 0;
  for (size_t i = 0; i < n; i++) {
    int r = gt_frame_feed(d, b[i]);
    if (r > 0) {
      memcpy(out, d->buf, (size_t)r);
      (*frames)++;
      last = r;
    } else if (r < 0) {
      last = r;
    }
  }
  return last;
}

static void test_crc_check_value(void) {
  /* the standard check value of CRC-16/CCITT-FALSE */
  GT_CHECK(gt_crc16((const uint8_t *)"123456789", 9) == 0x29B1, "crc %04x",
           gt_crc16((const uint8_t *)"123456789", 9));
}

static void test_vectors(void) {
  /* payload 11 22 00 33: crc computed, COBS of 11 22 00 33 c1 c2, then 00 */
  const uint8_t p[] = {0x11, 0x22, 0x00, 0x33};
  int n = gt_frame_encode(p, sizeof p, enc, sizeof enc);
  uint16_t crc = gt_crc16(p, sizeof p);
  GT_CHECK(n == 8, "length %d", n);
  GT_CHECK(enc[0] == 3 && enc[1] == 0x11 && enc[2] == 0x22, "first block");
  GT_CHECK(enc[3] == 4 && enc[4] == 0x33 && enc[5] == (crc >> 8) && enc[6] == (crc & 0xFF) &&
               enc[7] == 0,
           "second block");
  for (int i = 0; i < n - 1; i++)
    GT_CHECK(enc[i] != 0, "zero inside the frame at %d", i);
}

/* The vectors listed in docs/protocol.md ("Byte-stream framing"). */
static void test_doc_vectors(void) {
  static const struct {
    const char *payload, *frame;
    unsigned crc;
  } v[] = {{"11220033", "0311220433074500", 0x0745},
           {"0604", "050604f72d00", 0xf72d},
           {"01020000000a", "0301020101040aae7900", 0xae79},
           {"00", "0103e1f000", 0xe1f0}};
  for (unsigned k = 0; k < sizeof v / sizeof v[0]; k++) {
    uint8_t p[32], want[64];
    size_t n = strlen(v[k].payload) / 2, m = strlen(v[k].frame) / 2;
    for (size_t i = 0; i < n; i++)
      sscanf(v[k].payload + 2 * i, "%2hhx", &p[i]);
    for (size_t i = 0; i < m; i++)
      sscanf(v[k].frame + 2 * i, "%2hhx", &want[i]);
    GT_CHECK(gt_crc16(p, n) == v[k].crc, "vector %u crc", k);
    int len = gt_frame_encode(p, n, enc, sizeof enc);
    GT_CHECK(len == (int)m && memcmp(enc, want, m) == 0, "vector %u frame", k);
    gt_frame_decoder d;
    gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
    int r = 0;
    for (size_t i = 0; i < m; i++)
      r = gt_frame_feed(&d, want[i]);
    GT_CHECK(r == (int)n && memcmp(d.buf, p, n) == 0, "vector %u decode", k);
  }
}

static void test_round_trip_random(void) {
  gt_frame_decoder d;
  uint8_t p[GT_FRAME_PAYLOAD_MAX], out[GT_FRAME_PAYLOAD_MAX];
  gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
  for (int k = 0; k < 20000; k++) {
    size_t n = 1 + gt_test_rand64() % (k % 10 == 0 ? GT_FRAME_PAYLOAD_MAX : 40);
    int zeros = (int)(gt_test_rand64() % 3);
    for (size_t i = 0; i < n; i++)
      p[i] = zeros == 0   ? 0
             : zeros == 1 ? (uint8_t)(1 + gt_test_rand64() % 255)
                          : (uint8_t)gt_test_rand64();
    int len = gt_frame_encode(p, n, enc, sizeof enc);
    GT_CHECK(len > 0 && (size_t)len <= GT_FRAME_ENCODED_MAX(n), "encode %zu -> %d", n, len);
    int frames = 0;
    int r = feed_all(&d, enc, (size_t)len, out, &frames);
    GT_CHECK(r == (int)n && frames == 1 && memcmp(out, p, n) == 0, "round trip of %zu bytes", n);
  }
  GT_CHECK(gt_frame_encode(p, GT_FRAME_PAYLOAD_MAX + 1, enc, sizeof enc) == GT_EINVAL, "too long");
  GT_CHECK(gt_frame_encode(p, 10, enc, 5) == GT_ESHORT, "no room");
}

static void test_corruption_detected(void) {
  gt_frame_decoder d;
  uint8_t p[64], out[GT_FRAME_PAYLOAD_MAX];
  gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
  int accepted_wrong = 0;
  for (int k = 0; k < 20000; k++) {
    size_t n = 1 + gt_test_rand64() % 60;
    for (size_t i = 0; i < n; i++)
      p[i] = (uint8_t)gt_test_rand64();
    int len = gt_frame_encode(p, n, enc, sizeof enc);
    size_t at = gt_test_rand64() % (size_t)(len - 1);
    enc[at] ^= (uint8_t)(1u << (gt_test_rand64() % 8));
    int frames = 0;
    feed_all(&d, enc, (size_t)len, out, &frames);
    /* a flipped bit that makes a 0x00 splits the frame: both parts must fail */
    if (frames && (frames != 1 || memcmp(out, p, n) != 0))
      accepted_wrong++;
    gt_frame_feed(&d, 0); /* resync */
  }
  /* CRC-16 lets through about 1 in 65536 of random damage */
  GT_CHECK(accepted_wrong <= 2, "%d corrupted frames accepted", accepted_wrong);
}

static void test_resync_after_garbage(void) {
  gt_frame_decoder d;
  uint8_t out[GT_FRAME_PAYLOAD_MAX], junk[5000];
  const uint8_t p[] = {1, 2, 3, 0, 0, 4};
  gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
  for (size_t i = 0; i < sizeof junk; i++)
    junk[i] = (uint8_t)(gt_test_rand64() | 1); /* no delimiter: one oversize frame */
  int frames = 0;
  feed_all(&d, junk, sizeof junk, out, &frames);
  gt_frame_feed(&d, 0);
  int len = gt_frame_encode(p, sizeof p, enc, sizeof enc);
  int r = feed_all(&d, enc, (size_t)len, out, &frames);
  GT_CHECK(frames == 1 && r == (int)sizeof p && memcmp(out, p, sizeof p) == 0,
           "frame after garbage: r=%d frames=%d", r, frames);
  GT_CHECK(d.frames_bad >= 1, "garbage counted as a bad frame");
}

/* What gt_frame_encode_through hands on, collected. */
static uint8_t through[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
static size_t through_len, through_pieces, through_largest;
static void collect(void *ctx, const uint8_t *b, size_t n) {
  (void)ctx;
  memcpy(through + through_len, b, n);
  through_len += n;
  through_pieces++;
  if (n > through_largest)
    through_largest = n;
}

/* Encoding through a small buffer gives the frame gt_frame_encode gives,
 * in pieces no larger than the buffer. */
static void test_encode_through_small_buffer(void) {
  uint8_t p[GT_FRAME_PAYLOAD_MAX], buf[320];
  for (int k = 0; k < 5000; k++) {
    size_t n = 1 + gt_test_rand64() % (k % 5 == 0 ? GT_FRAME_PAYLOAD_MAX : 300);
    int zeros = (int)(gt_test_rand64() % 3);
    for (size_t i = 0; i < n; i++)
      p[i] = zeros == 0   ? (uint8_t)(gt_test_rand64() % 4 == 0 ? 0 : 7)
             : zeros == 1 ? (uint8_t)(1 + gt_test_rand64() % 255)
                          : (uint8_t)gt_test_rand64();
    size_t cap = GT_FRAME_THROUGH_MIN + gt_test_rand64() % (sizeof buf - GT_FRAME_THROUGH_MIN + 1);
    size_t split = gt_test_rand64() % (n + 1); /* head || body */
    int len = gt_frame_encode(p, n, enc, sizeof enc);
    through_len = through_pieces = through_largest = 0;
    int r = gt_frame_encode_through(p, split, p + split, n - split, buf, cap, collect, 0);
    GT_CHECK(r == len && through_len == (size_t)len && memcmp(through, enc, (size_t)len) == 0,
             "%zu bytes through %zu: %d against %d", n, cap, r, len);
    GT_CHECK(through_largest <= cap, "a piece of %zu bytes from a buffer of %zu", through_largest,
             cap);
    GT_CHECK((size_t)len <= cap || through_pieces > 1, "one piece of %d bytes", len);
  }
  through_len = through_pieces = 0;
  GT_CHECK(gt_frame_encode_through(p, 10, 0, 0, buf, GT_FRAME_THROUGH_MIN - 1, collect, 0) ==
                   GT_ESHORT &&
               through_pieces == 0,
           "a buffer below the minimum is refused, nothing sent");
  GT_CHECK(gt_frame_encode_through(p, GT_FRAME_PAYLOAD_MAX + 1, 0, 0, buf, sizeof buf, collect,
                                   0) == GT_EINVAL &&
               through_pieces == 0,
           "too long");
}

/* The byte-by-byte decoder accepts and refuses exactly what the buffered
 * one does, over streams of good, damaged, cut and oversize frames. */
static void test_rx_agrees_with_feed(void) {
  static uint8_t stream[1 << 16], got[GT_FRAME_PAYLOAD_MAX];
  uint8_t p[GT_FRAME_PAYLOAD_MAX + 40];
  gt_frame_decoder d;
  gt_frame_rx rx;
  gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
  gt_frame_rx_init(&rx);
  unsigned good = 0, bad = 0;
  for (int round = 0; round < 300; round++) {
    size_t len = 0;
    while (len < sizeof stream - 3000) {
      size_t n = 1 + gt_test_rand64() % (gt_test_rand64() % 8 == 0 ? GT_FRAME_PAYLOAD_MAX : 60);
      for (size_t i = 0; i < n; i++)
        p[i] = gt_test_rand64() % 5 == 0 ? 0 : (uint8_t)gt_test_rand64();
      int e = gt_frame_encode(p, n, stream + len, sizeof stream - len);
      unsigned what = (unsigned)(gt_test_rand64() % 8);
      if (what == 0) /* a flipped bit */
        stream[len + gt_test_rand64() % (size_t)e] ^= (uint8_t)(1u << (gt_test_rand64() % 8));
      else if (what == 1) /* cut short */
        e = (int)(1 + gt_test_rand64() % (size_t)e);
      else if (what == 2) /* idle fill */
        stream[len + (size_t)e++] = 0;
      else if (what == 3) /* junk without a delimiter */
        for (size_t i = 0; i < 2100 && e < 2900; i++)
          stream[len + (size_t)e++] = (uint8_t)(gt_test_rand64() | 1);
      len += (size_t)e;
    }
    stream[len++] = 0;
    size_t have = 0;
    for (size_t i = 0; i < len; i++) {
      int a = gt_frame_feed(&d, stream[i]);
      uint8_t b;
      int r = gt_frame_rx_byte(&rx, stream[i], &b);
      if (r == GT_FRAME_BYTE) {
        got[have++] = b;
        r = 0;
      }
      if (a > 0) {
        GT_CHECK(r == GT_FRAME_END && rx.n == (uint32_t)a && have == (size_t)a &&
                     memcmp(got, d.buf, (size_t)a) == 0,
                 "round %d byte %zu: a good frame of %d bytes, the byte decoder says %d (%u)",
                 round, i, a, r, (unsigned)rx.n);
        good++;
      } else {
        GT_CHECK(r == a, "round %d byte %zu: %d against %d", round, i, r, a);
        bad += a < 0;
      }
      if (a != 0)
        have = 0;
    }
  }
  GT_CHECK(d.frames_ok == rx.frames_ok && d.frames_bad == rx.frames_bad, "counters");
  GT_CHECK(good > 1000 && bad > 300, "the streams had both: %u good, %u bad", good, bad);
}

int main(void) {
  GT_RUN(test_crc_check_value);
  GT_RUN(test_vectors);
  GT_RUN(test_doc_vectors);
  GT_RUN(test_round_trip_random);
  GT_RUN(test_corruption_detected);
  GT_RUN(test_resync_after_garbage);
  GT_RUN(test_encode_through_small_buffer);
  GT_RUN(test_rx_agrees_with_feed);
  GT_TEST_EXIT();
}
