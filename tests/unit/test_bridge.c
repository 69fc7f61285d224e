/* USB and HID bridge framing (host/gt_bridge.c, docs/bridge.md).
 *
 * The loopback here tests the framing only: host-link frames are packed
 * into bulk packets and HID reports by the same functions the bridge lines
 * use, and unpacked again, with no device and no pretend device in
 * between. The open tests run against the real libusb and hidapi and
 * expect no bridge to be plugged in. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_bridge.h"
#include "gt_frame.h"
#include "gt_hostlink.h"
#include "gt_test.h"
#include "gt_wire.h"

#define NLINES 255u
#define STREAM_MAX 40000u
#define FRAMES_PER_CHANNEL 24
static const unsigned chans[] = {0, 1, 4, 6, 130, 254};
#define NCHANS (sizeof chans / sizeof chans[0])

/* What each channel sent (frames back to back) and the payloads in it. */
typedef struct {
  uint8_t bytes[STREAM_MAX];
  size_t len;
  uint8_t payload[FRAMES_PER_CHANNEL][GT_FRAME_PAYLOAD_MAX];
  size_t plen[FRAMES_PER_CHANNEL];
} stream;
static stream tx[NCHANS];

/* What arrived per channel, over all 255 channels. */
typedef struct {
  uint8_t *bytes[NLINES];
  size_t len[NLINES];
  unsigned calls;
  int overflow;
} sink;

static void sink_reset(sink *s) {
  for (unsigned i = 0; i < NLINES; i++) {
    if (!s->bytes[i])
      s->bytes[i] = malloc(STREAM_MAX);
    s->len[i] = 0;
  }
  s->calls = 0;
  s->overflow = 0;
}

static void sink_deliver(void *dctx, unsigned line, const uint8_t *bytes, size_t n) {
  sink *s = dctx;
  s->calls++;
  if (line >= NLINES || s->len[line] + n > STREAM_MAX) {
    s->overflow = 1;
    return;
  }
  memcpy(s->bytes[line] + s->len[line], bytes, n);
  s->len[line] += n;
}

/* Host-link frames as a node or the host would send them: DATA (the first
 * with SYN and a nonce) carrying message bytes with zeros in them, an ACK
 * now and then, and one long frame so that records split at 255. */
static void make_streams(void) {
  static uint8_t enc[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  for (unsigned c = 0; c < NCHANS; c++) {
    stream *s = &tx[c];
    s->len = 0;
    for (int f = 0; f < FRAMES_PER_CHANNEL; f++) {
      uint8_t *p = s->payload[f];
      size_t n = 0;
      if (f % 5 == 4) {
        p[n++] = GT_HL_ACK;
        p[n++] = (uint8_t)f;
      } else {
        p[n++] = (uint8_t)(GT_HL_DATA | (f == 0 ? GT_HL_F_SYN : 0) | (f % 3 ? GT_HL_F_MORE : 0));
        p[n++] = (uint8_t)f;
        if (f == 0) {
          p[n++] = 0x12;
          p[n++] = (uint8_t)c;
        }
        size_t data = f == 7 ? 700 : 1 + gt_test_rand64() % GT_HL_FRAG_MAX;
        for (size_t i = 0; i < data; i++)
          p[n++] = gt_test_rand64() % 4 == 0 ? 0 : (uint8_t)gt_test_rand64();
      }
      s->plen[f] = n;
      int len = gt_frame_encode(p, n, enc, sizeof enc);
      if (len > 0 && s->len + (size_t)len <= STREAM_MAX) {
        memcpy(s->bytes + s->len, enc, (size_t)len);
        s->len += (size_t)len;
      }
    }
  }
}

/* Odd chunk sizes, as writes from the host-link layer and reads from a
 * UART on the bridge would cut the streams. */
static size_t next_chunk(size_t left) {
  static const size_t sizes[] = {1, 2, 3, 5, 7, 13, 61, 62, 63, 64, 65, 127, 255, 256, 301};
  size_t k = sizes[gt_test_rand64() % (sizeof sizes / sizeof sizes[0])];
  return k < left ? k : left;
}

/* Check that every channel got exactly what was sent and that the frames
 * decode to the payloads. */
static int check_sink(const sink *s, char *why, size_t cap) {
  static uint8_t decbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  if (s->overflow) {
    snprintf(why, cap, "delivery on a bad channel or too long");
    return 0;
  }
  for (unsigned i = 0; i < NLINES; i++) {
    const stream *t = NULL;
    for (unsigned c = 0; c < NCHANS; c++)
      if (chans[c] == i)
        t = &tx[c];
    size_t want = t ? t->len : 0;
    if (s->len[i] != want || (want && memcmp(s->bytes[i], t->bytes, want) != 0)) {
      snprintf(why, cap, "channel %u: %zu bytes arrived, %zu sent%s", i, s->len[i], want,
               s->len[i] == want ? " (different)" : "");
      return 0;
    }
    if (!t)
      continue;
    gt_frame_decoder d;
    gt_frame_decoder_init(&d, decbuf, sizeof decbuf);
    int f = 0;
    for (size_t k = 0; k < s->len[i]; k++) {
      int r = gt_frame_feed(&d, s->bytes[i][k]);
      if (r < 0 || (r > 0 && (f >= FRAMES_PER_CHANNEL || (size_t)r != t->plen[f] ||
                              memcmp(d.buf, t->payload[f], (size_t)r) != 0))) {
        snprintf(why, cap, "channel %u: frame %d does not decode to what was sent (r=%d)", i, f, r);
        return 0;
      }
      f += r > 0;
    }
    if (f != FRAMES_PER_CHANNEL) {
      snprintf(why, cap, "channel %u: %d frames decoded of %d", i, f, FRAMES_PER_CHANNEL);
      return 0;
    }
  }
  return 1;
}

static sink rx;

static void test_usb_loopback(void) {
  static const size_t mps_list[] = {8, 64, 512, 1024};
  static uint8_t xfers[6000][GT_BRIDGE_USB_XFER_MAX];
  static size_t xlen[6000];
  make_streams();
  for (unsigned m = 0; m < sizeof mps_list / sizeof mps_list[0]; m++) {
    size_t mps = mps_list[m], nx = 0, used = 0, off[NCHANS] = {0};
    sink_reset(&rx);
    size_t total = 0;
    for (unsigned c = 0; c < NCHANS; c++)
      total += tx[c].len;
    /* interleave the channels' streams in odd chunks into one packet run */
    while (total) {
      unsigned c = (unsigned)(gt_test_rand64() % NCHANS);
      size_t n = next_chunk(tx[c].len - off[c]);
      const uint8_t *p = tx[c].bytes + off[c];
      off[c] += n;
      total -= n;
      while (n) {
        int t = gt_bridge_pack_usb(xfers[nx], mps, &used, chans[c], p, n);
        GT_CHECK(t >= 0 && used <= mps, "pack: %d, used %zu of %zu", t, used, mps);
        p += t;
        n -= (size_t)t;
        if (n) { /* full: the next packet */
          GT_CHECK(t > 0 || mps - used < 3, "packet with room left took nothing");
          xlen[nx++] = used;
          used = 0;
          GT_CHECK(nx < 6000, "too many packets");
        }
      }
    }
    if (used)
      xlen[nx++] = used;
    size_t records = 0;
    for (size_t k = 0; k < nx; k++) {
      int r = gt_bridge_unpack_usb(xfers[k], xlen[k], NLINES, sink_deliver, &rx);
      GT_CHECK(r > 0, "packet %zu of %zu bytes (mps %zu): %d", k, xlen[k], mps, r);
      records += (size_t)r;
    }
    GT_CHECK(rx.calls == records, "%u deliveries for %zu records", rx.calls, records);
    char why[200];
    GT_CHECK(check_sink(&rx, why, sizeof why), "mps %zu: %s", mps, why);
  }
}

static void test_hid_loopback(void) {
  static uint8_t reports[20000][GT_BRIDGE_HID_REPORT];
  size_t nr = 0, off[NCHANS] = {0}, total = 0;
  make_streams();
  sink_reset(&rx);
  for (unsigned c = 0; c < NCHANS; c++)
    total += tx[c].len;
  memset(reports[0], 0, GT_BRIDGE_HID_REPORT);
  while (total) {
    unsigned c = (unsigned)(gt_test_rand64() % NCHANS);
    size_t n = next_chunk(tx[c].len - off[c]);
    const uint8_t *p = tx[c].bytes + off[c];
    off[c] += n;
    total -= n;
    while (n) {
      int t = gt_bridge_pack_hid(reports[nr], chans[c], p, n);
      GT_CHECK(t >= 0 && reports[nr][1] <= GT_BRIDGE_HID_DATA_MAX, "pack: %d", t);
      p += t;
      n -= (size_t)t;
      if (n) { /* full, or another channel's: the next report */
        GT_CHECK(++nr < 20000, "too many reports");
        memset(reports[nr], 0xEE, GT_BRIDGE_HID_REPORT); /* pack must clear it */
        reports[nr][1] = 0;
      }
    }
  }
  nr++;
  for (size_t k = 0; k < nr; k++) {
    int r = gt_bridge_unpack_hid(reports[k], GT_BRIDGE_HID_REPORT, NLINES, sink_deliver, &rx);
    GT_CHECK(r == 1, "report %zu: %d", k, r);
  }
  char why[200];
  GT_CHECK(check_sink(&rx, why, sizeof why), "%s", why);
}

static int unhex(const char *h, uint8_t *out) {
  int n = 0;
  for (; h[0] && h[1]; h += 2)
    sscanf(h, "%2hhx", &out[n++]);
  return n;
}

/* The worked example in docs/bridge.md: channel 0 acknowledges fragment 5,
 * channel 3 opens a session (nonce 0x1234) with a STATUS_REQ message. */
static void test_doc_example(void) {
  uint8_t ack[] = {GT_HL_ACK, 0x05}, data[] = {GT_HL_DATA | GT_HL_F_SYN, 0x00, 0x12, 0x34, 0x08};
  uint8_t f0[16], f3[16], want[128], x[64];
  int n0 = gt_frame_encode(ack, sizeof ack, f0, sizeof f0);
  int n3 = gt_frame_encode(data, sizeof data, f3, sizeof f3);
  int w = unhex("0502052bc800", want);
  GT_CHECK(n0 == w && memcmp(f0, want, (size_t)w) == 0, "ACK frame");
  w = unhex("020506123408570100", want);
  GT_CHECK(n3 == w && memcmp(f3, want, (size_t)w) == 0, "DATA frame");
  size_t used = 0;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 0, f0, (size_t)n0) == n0, "pack ch 0");
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 3, f3, (size_t)n3) == n3, "pack ch 3");
  w = unhex("0006"
            "0502052bc800"
            "0309"
            "020506123408570100",
            want);
  GT_CHECK(used == (size_t)w && memcmp(x, want, used) == 0, "USB packet");
  memset(x, 0, sizeof x);
  GT_CHECK(gt_bridge_pack_hid(x, 3, f3, (size_t)n3) == n3, "pack HID");
  memset(want, 0, sizeof want);
  unhex("0309020506123408570100", want);
  GT_CHECK(memcmp(x, want, GT_BRIDGE_HID_REPORT) == 0, "HID report");
}

static void count_only(void *dctx, unsigned line, const uint8_t *bytes, size_t n) {
  (void)line;
  (void)bytes;
  *(size_t *)dctx += n;
}

static void test_usb_malformed(void) {
  static const struct {
    const char *hex;
    unsigned nlines;
    int want;
  } v[] = {
      {"", 4, 0},                   /* a zero-length packet: nothing */
      {"0001aa", 4, 1},             /* one byte on channel 0 */
      {"0001aa0302bbcc", 4, 2},     /* two records */
      {"0000", 4, GT_EINVAL},       /* length 0 */
      {"0105010203", 4, GT_EINVAL}, /* runs past the end */
      {"0001aa02", 4, GT_EINVAL},   /* a header cut off after a good record */
      {"0401aa", 4, GT_EINVAL},     /* channel == nlines */
      {"0301aa", 4, 1},             /* the last line */
      {"ff01aa", 255, GT_EINVAL},   /* control channel */
      {"ff01aa", 256, GT_EINVAL},   /* control channel, whatever nlines says */
      {"fe01aa", 255, 1},           /* channel 254 */
      {"0001aa0000", 4, GT_EINVAL}, /* a zero record after a good one */
      {"0002aa", 4, GT_EINVAL},     /* one byte short */
  };
  for (unsigned k = 0; k < sizeof v / sizeof v[0]; k++) {
    uint8_t x[32];
    int n = unhex(v[k].hex, x);
    size_t got = 0;
    int r = gt_bridge_unpack_usb(x, (size_t)n, v[k].nlines, count_only, &got);
    GT_CHECK(r == v[k].want, "%s (nlines %u): %d, want %d", v[k].hex, v[k].nlines, r, v[k].want);
    GT_CHECK(r >= 0 || got == 0, "%s: malformed packet delivered %zu bytes", v[k].hex, got);
    GT_CHECK(gt_bridge_unpack_usb(x, (size_t)n, v[k].nlines, NULL, NULL) == r, "check only");
  }
  /* packing: bad arguments, a full packet, records at most 255 bytes */
  uint8_t x[GT_BRIDGE_USB_XFER_MAX], big[600] = {1};
  size_t used = 0;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 255, big, 1) == GT_EINVAL, "channel 255");
  GT_CHECK(gt_bridge_pack_usb(x, 2, &used, 0, big, 1) == GT_EINVAL, "cap 2");
  GT_CHECK(gt_bridge_pack_usb(x, GT_BRIDGE_USB_XFER_MAX + 1, &used, 0, big, 1) == GT_EINVAL,
           "cap too big");
  used = 65;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 0, big, 1) == GT_EINVAL, "used > cap");
  used = 62;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 0, big, 1) == 0 && used == 62, "2 bytes left: full");
  used = 61;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 9, big, 10) == 1 && used == 64 && x[61] == 9 &&
               x[62] == 1,
           "3 bytes left: a one-byte record");
  used = 0;
  GT_CHECK(gt_bridge_pack_usb(x, 1024, &used, 2, big, 600) == 600 && used == 606, "600 bytes");
  GT_CHECK(x[1] == 255 && x[258] == 255 && x[515] == 90, "records of 255, 255, 90");
  used = 0;
  GT_CHECK(gt_bridge_pack_usb(x, 64, &used, 2, big, 0) == 0 && used == 0, "nothing to pack");
}

static void test_hid_malformed(void) {
  uint8_t r[GT_BRIDGE_HID_REPORT + 1];
  size_t got = 0;
  memset(r, 0, sizeof r);
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == 0 && got == 0, "idle report");
  GT_CHECK(gt_bridge_unpack_hid(r, 1, 4, count_only, &got) == GT_EINVAL, "1 byte");
  GT_CHECK(gt_bridge_unpack_hid(r, 65, 4, count_only, &got) == GT_EINVAL, "65 bytes");
  r[0] = 3;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == GT_EINVAL, "idle with channel");
  r[1] = 2;
  r[2] = 0xAA;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == 1 && got == 2, "channel 3");
  GT_CHECK(gt_bridge_unpack_hid(r, 4, 4, count_only, &got) == 1 && got == 4, "short report");
  GT_CHECK(gt_bridge_unpack_hid(r, 3, 4, count_only, &got) == GT_EINVAL, "length past n");
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 3, count_only, &got) == GT_EINVAL, "channel == nlines");
  r[0] = 255;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 255, count_only, &got) == GT_EINVAL, "control channel");
  r[0] = 0;
  r[1] = 63;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == GT_EINVAL, "length 63");
  r[1] = 62;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == 1 && got == 66, "length 62");
  r[1] = 2;
  r[40] = 1;
  GT_CHECK(gt_bridge_unpack_hid(r, 64, 4, count_only, &got) == GT_EINVAL, "nonzero padding");
  GT_CHECK(got == 66, "malformed reports delivered nothing");
  /* packing */
  uint8_t b[100] = {7};
  memset(r, 0x55, sizeof r);
  r[1] = 0;
  GT_CHECK(gt_bridge_pack_hid(r, 255, b, 1) == GT_EINVAL, "pack channel 255");
  GT_CHECK(gt_bridge_pack_hid(r, 5, b, 0) == 0 && r[0] == 0 && r[63] == 0, "idle report made");
  GT_CHECK(gt_bridge_pack_hid(r, 5, b, 100) == 62 && r[0] == 5 && r[1] == 62, "62 of 100");
  GT_CHECK(gt_bridge_pack_hid(r, 5, b, 1) == 0, "full");
  memset(r, 0, sizeof r);
  GT_CHECK(gt_bridge_pack_hid(r, 5, b, 10) == 10 && gt_bridge_pack_hid(r, 6, b, 1) == 0,
           "another channel's report takes nothing");
  GT_CHECK(gt_bridge_pack_hid(r, 5, b, 60) == 52 && r[1] == 62, "same channel fills it");
}

static void test_parse_vidpid(void) {
  uint16_t v = 1, p = 2;
  GT_CHECK(gt_parse_vidpid("1209:6502", &v, &p) == GT_OK && v == 0x1209 && p == 0x6502, "good");
  GT_CHECK(gt_parse_vidpid("ABcd:ef01", &v, &p) == GT_OK && v == 0xABCD && p == 0xEF01, "case");
  GT_CHECK(gt_parse_vidpid("0000:ffff", &v, &p) == GT_OK && v == 0 && p == 0xFFFF, "edges");
  static const char *bad[] = {"",           "1209",        "1209:",     "1209:650",   "1209:65020",
                              "12090:6502", "0x1209:6502", "1209-6502", " 1209:6502", "1209:6502 ",
                              "12g9:6502",  "1209:6502\n", "1209::502", "+209:6502",  "1209:-502"};
  v = 1;
  p = 2;
  for (unsigned k = 0; k < sizeof bad / sizeof bad[0]; k++)
    GT_CHECK(gt_parse_vidpid(bad[k], &v, &p) == GT_EINVAL && v == 1 && p == 2, "'%s' accepted",
             bad[k]);
  GT_CHECK(gt_parse_vidpid(NULL, &v, &p) == GT_EINVAL, "NULL");
}

/* The code an absent device's open must return for the message it gave:
 * GT_EINVAL when the library looked and found no such device, GT_ESYS
 * when it could not look (libusb or hidapi did not start). */
static int absent_code(const char *err) {
  return strstr(err, "could not start") || strstr(err, "listing USB devices failed") ? GT_ESYS
                                                                                     : GT_EINVAL;
}

/* With no bridge plugged in, opening fails and says which device. */
static void test_open_absent(void) {
  char err[300] = "";
  gt_line_ops *l = (gt_line_ops *)&err; /* must be set to NULL on failure */
  int rc = gt_bridge_open_usb(0x1209, 0x6502, 4, &l, err, sizeof err);
  if (rc == GT_OK) { /* a real bridge is here: the absent case cannot be tested */
    printf("  note: USB 1209:6502 is present; absent-device case not checked\n");
    l->close(l->ctx);
  } else {
    GT_CHECK(strstr(err, "1209:6502") != NULL, "USB message: %s", err);
    GT_CHECK(rc == absent_code(err) && !l, "USB absent: code %d, lines %p: %s", rc, (void *)l, err);
    printf("  usb: %s\n", err);
  }
  err[0] = 0;
  l = (gt_line_ops *)&err;
  rc = gt_bridge_open_hid(0x1209, 0x6502, 4, &l, err, sizeof err);
  if (rc == GT_OK) {
    printf("  note: HID 1209:6502 is present; absent-device case not checked\n");
    l->close(l->ctx);
  } else {
    GT_CHECK(strstr(err, "1209:6502") != NULL, "HID message: %s", err);
    GT_CHECK(rc == absent_code(err) && !l, "HID absent: code %d, lines %p: %s", rc, (void *)l, err);
    printf("  hid: %s\n", err);
  }
  err[0] = 0;
  l = (gt_line_ops *)&err;
  GT_CHECK(gt_bridge_open_usb(0x1209, 0xbeef, 0, &l, err, sizeof err) == GT_EINVAL && !l &&
               strstr(err, "1209:beef"),
           "0 lines: %s", err);
  l = (gt_line_ops *)&err;
  GT_CHECK(gt_bridge_open_hid(0x1209, 0x6502, 256, &l, err, sizeof err) == GT_EINVAL && !l &&
               strstr(err, "1209:6502"),
           "256 lines: %s", err);
  GT_CHECK(gt_bridge_open_usb(0x1209, 0x6502, 4, &l, NULL, 0) < 0 && !l, "no err buffer");
  GT_CHECK(gt_bridge_open_hid(0x1209, 0x6502, 4, &l, NULL, 0) < 0 && !l, "no err buffer");
  GT_CHECK(gt_bridge_get_stats(NULL) == NULL, "stats of nothing");
}

int main(void) {
  GT_RUN(test_usb_loopback);
  GT_RUN(test_hid_loopback);
  GT_RUN(test_doc_example);
  GT_RUN(test_usb_malformed);
  GT_RUN(test_hid_malformed);
  GT_RUN(test_parse_vidpid);
  GT_RUN(test_open_absent);
  GT_TEST_EXIT();
}
