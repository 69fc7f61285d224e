/*
 * fuzz_hostlink.c - the host-line link layer (protocol/gt_hostlink.h).
 *
 * Mode 1 (input byte 0 even): one end, initiator or responder, is fed
 * arbitrary bytes by a script read from the input: feed, advance the
 * clock, poll, peek, take, send, connect. After every step the state must
 * hold together: a message no longer than the receive buffer, send offsets
 * within the message, every frame written a well-formed frame of the
 * link's sizes, the timeout within the repeat interval.
 *
 * Mode 2 (byte 0 odd): an initiator and a responder joined by a channel
 * that keeps order but loses and repeats whole frames, as the script
 * says. Every message either end takes must be the next one the other
 * sent: exactly once, in order, byte for byte.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_hostlink.h"
#include "gt_wire.h"

#define RX_CAP 300
#define TX_CAP 300
#define RTO 50u
#define QMAX 64 /* messages a test sends per direction */

/* What an end wrote: frames, whole (the link writes one frame per call). */
typedef struct {
  uint8_t bytes[8192];
  size_t len;
  size_t frames;
} wire_out;

static void on_write(void *ctx, const uint8_t *b, size_t n) {
  wire_out *w = ctx;
  /* every write is exactly one frame: at most the link's largest, ending
   * in the delimiter and holding no other, carrying a payload the link
   * layer itself would accept */
  FUZZ_CHECK(n >= GT_HL_ACK_FRAME_BYTES && n <= GT_HL_FRAME_MAX);
  FUZZ_CHECK(b[n - 1] == 0 && memchr(b, 0, n - 1) == NULL);
  uint8_t dbuf[GT_HL_FRAME_MAX];
  gt_frame_decoder d;
  gt_frame_decoder_init(&d, dbuf, sizeof dbuf);
  int r = 0;
  for (size_t i = 0; i < n; i++)
    r = gt_frame_feed(&d, b[i]);
  FUZZ_CHECK(r >= 2 && (size_t)r <= GT_HL_PAYLOAD_MAX);
  if (w->len + n > sizeof w->bytes)
    w->len = 0; /* mode 1 does not read it back: keep only the newest */
  memcpy(w->bytes + w->len, b, n);
  w->len += n;
  w->frames++;
}

static void check_state(const gt_hl *hl, uint32_t now) {
  FUZZ_CHECK(hl->rx_len <= hl->rx_cap);
  FUZZ_CHECK(hl->tx_off <= hl->tx_len && hl->tx_len <= hl->tx_cap);
  FUZZ_CHECK(hl->txframe_len <= sizeof hl->txframe);
  int pk = gt_hl_peek(hl);
  FUZZ_CHECK(pk == 0 || pk == GT_ESHORT || (pk > 0 && (size_t)pk <= hl->rx_cap));
  FUZZ_CHECK((pk != 0) == (hl->rx_ready != 0));
  long t = gt_hl_timeout(hl, now);
  FUZZ_CHECK(t >= -1 && t <= (long)(RTO * GT_HL_HELD_FACTOR));
  FUZZ_CHECK((t == -1) == !hl->tx_waiting);
  FUZZ_CHECK(!hl->tx_waiting || hl->tx_busy);
  FUZZ_CHECK(gt_hl_can_send(hl) == !hl->tx_busy);
}

static void one_end(fuzz_in *in, int role) {
  static uint8_t rx[RX_CAP], tx[TX_CAP];
  static wire_out out;
  out.len = out.frames = 0;
  gt_hl hl;
  /* a small receive buffer now and then, so too-long messages happen */
  size_t rx_cap = fuzz_u8(in) & 1 ? RX_CAP : 70;
  gt_hl_init(&hl, role, rx, rx_cap, tx, TX_CAP, RTO, on_write, &out);
  uint32_t now = fuzz_u16(in) * 65536u; /* the clock may be near its wrap */
  while (in->n) {
    uint8_t op = fuzz_u8(in);
    size_t n;
    const uint8_t *b;
    switch (op % 8) {
    case 0:
    case 1: /* bytes off the line */
      b = fuzz_bytes(in, fuzz_u8(in), &n);
      gt_hl_feed(&hl, b, n, now);
      break;
    case 2:
      now += fuzz_u8(in);
      break;
    case 3:
      now += RTO * (uint32_t)(1 + (op >> 3));
      gt_hl_poll(&hl, now);
      break;
    case 4:
      gt_hl_take(&hl);
      break;
    case 5: { /* send a message of the length asked for */
      size_t want = (size_t)fuzz_u8(in) * 2u;
      int busy = !gt_hl_can_send(&hl);
      b = fuzz_bytes(in, want, &n);
      int r = gt_hl_send(&hl, b, n, now);
      if (busy)
        FUZZ_CHECK(r == GT_EFULL);
      else if (n == 0 || n > TX_CAP)
        FUZZ_CHECK(r == GT_EINVAL);
      else
        FUZZ_CHECK(r == GT_OK && hl.tx_busy && hl.tx_waiting);
      break;
    }
    case 6:
      if (role == GT_HL_INITIATOR)
        gt_hl_connect(&hl, fuzz_u16(in));
      break;
    default:
      gt_hl_poll(&hl, now);
      break;
    }
    check_state(&hl, now);
  }
}

/* ---- mode 2: two ends over a lossy channel ---- */

typedef struct {
  uint8_t msg[QMAX][TX_CAP];
  size_t len[QMAX];
  unsigned sent, got;
} msg_log;

static void deliver(fuzz_in *in, wire_out *w, gt_hl *to, uint32_t now, int clean) {
  /* walk the frames on the wire: each may be lost, pass, or pass twice */
  size_t start = 0;
  for (size_t i = 0; i < w->len; i++) {
    if (w->bytes[i] != 0)
      continue;
    /* once the script has ended, or its steps are used up, the line is
     * clean: the bytes left of a long script must not go on losing frames
     * in the phase that checks that everything arrives */
    uint8_t fate = !clean && in->n ? fuzz_u8(in) % 4u : 1u;
    if (fate != 0) /* 0: lost */
      gt_hl_feed(to, w->bytes + start, i + 1 - start, now);
    if (fate == 3)
      gt_hl_feed(to, w->bytes + start, i + 1 - start, now);
    start = i + 1;
  }
  w->len = 0;
}

static void take_checked(gt_hl *hl, msg_log *from) {
  int pk = gt_hl_peek(hl);
  if (pk == 0)
    return;
  FUZZ_CHECK(pk > 0); /* both buffers hold the longest message sent */
  FUZZ_CHECK(from->got < from->sent);
  FUZZ_CHECK((size_t)pk == from->len[from->got]);
  FUZZ_CHECK(memcmp(hl->rx, from->msg[from->got], (size_t)pk) == 0);
  from->got++;
  gt_hl_take(hl);
}

static void try_send(fuzz_in *in, gt_hl *hl, msg_log *log, uint32_t now) {
  size_t n;
  const uint8_t *b = fuzz_bytes(in, 1u + fuzz_u8(in), &n);
  if (n == 0 || log->sent == QMAX || !gt_hl_can_send(hl))
    return;
  FUZZ_CHECK(gt_hl_send(hl, b, n, now) == GT_OK);
  memcpy(log->msg[log->sent], b, n);
  log->len[log->sent++] = n;
}

static void two_ends(fuzz_in *in) {
  static uint8_t arx[RX_CAP], atx[TX_CAP], brx[RX_CAP], btx[TX_CAP];
  static wire_out aw, bw;
  static msg_log alog, blog; /* what a and b sent */
  aw.len = bw.len = 0;
  alog.sent = alog.got = blog.sent = blog.got = 0;
  gt_hl a, b;
  gt_hl_init(&a, GT_HL_INITIATOR, arx, RX_CAP, atx, TX_CAP, RTO, on_write, &aw);
  gt_hl_init(&b, GT_HL_RESPONDER, brx, RX_CAP, btx, TX_CAP, RTO, on_write, &bw);
  uint32_t now = fuzz_u16(in) * 65536u;
  gt_hl_connect(&a, fuzz_u16(in));
  /* the responder answers only once the initiator has spoken: as a node
   * does, it sends replies, never first */
  int b_may_send = 0;
  for (unsigned steps = 0; in->n && steps < 2000; steps++) {
    uint8_t op = fuzz_u8(in);
    switch (op % 6) {
    case 0:
      try_send(in, &a, &alog, now);
      break;
    case 1:
      if (b_may_send)
        try_send(in, &b, &blog, now);
      break;
    case 2:
      deliver(in, &aw, &b, now, 0);
      break;
    case 3:
      deliver(in, &bw, &a, now, 0);
      break;
    case 4:
      now += RTO * (uint32_t)(1 + (op >> 5));
      gt_hl_poll(&a, now);
      gt_hl_poll(&b, now);
      break;
    default:
      if (gt_hl_peek(&b) > 0)
        b_may_send = 1;
      take_checked(&b, &alog);
      take_checked(&a, &blog);
      break;
    }
    check_state(&a, now);
    check_state(&b, now);
  }
  /* then a clean line and patient ends: everything sent must arrive */
  for (int k = 0; k < 64 && (alog.got < alog.sent || blog.got < blog.sent); k++) {
    deliver(in, &aw, &b, now, 1);
    deliver(in, &bw, &a, now, 1);
    take_checked(&b, &alog);
    take_checked(&a, &blog);
    now += RTO * GT_HL_HELD_FACTOR + 1u;
    gt_hl_poll(&a, now);
    gt_hl_poll(&b, now);
    check_state(&a, now);
    check_state(&b, now);
  }
  FUZZ_CHECK(alog.got == alog.sent && blog.got == blog.sent);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  uint8_t mode = fuzz_u8(&in);
  if (mode & 1)
    two_ends(&in);
  else
    one_end(&in, (mode >> 1) & 1 ? GT_HL_RESPONDER : GT_HL_INITIATOR);
  return 0;
}
