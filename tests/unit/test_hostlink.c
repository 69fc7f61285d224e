/*
 * test_hostlink.c - the host line's link layer (protocol/gt_hostlink.c)
 * against the shared vectors in protocol/vectors/hostlink.hex (format:
 * docs/protocol.md, "Host link"; protocol/python/test_gthostlink.py checks
 * the same file against the Python twin), then two links back to back
 * through in-memory queues: every length arrives once and in order,
 * retransmission exactly at the timeout (time is an argument: no sleeps),
 * lost acknowledgements, sequence errors, sessions, too-long messages, and
 * a seeded random-fault line.
 *
 * Runs from the repository root (tests/run.sh does), so the vector file is
 * opened by relative path.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gt_frame.h"
#include "gt_hostlink.h"
#include "gt_rle.h"
#include "gt_test.h"
#include "gt_wire.h"

#include "gt_vectors.h"

#define VEC_FILE "protocol/vectors/hostlink.hex"
#define MAX_BLOB 4096
#define DEFAULT_RXCAP 256u
#define PREAMBLE_MSG 0x08u

/* ---- a line end: what a link writes is queued, never fed back from
 * inside the call (the link layer is not re-entrant, and neither is a
 * UART) ---- */

typedef struct {
  uint8_t b[1u << 16];
  size_t n;
} wire;

static void wire_write(void *ctx, const uint8_t *bytes, size_t n) {
  wire *w = ctx;
  if (w->n + n > sizeof w->b) {
    fprintf(stderr, "test wire overflow\n");
    abort();
  }
  memcpy(w->b + w->n, bytes, n);
  w->n += n;
}

/* ---- the vector file ---- */

enum { V_DATA, V_MSG, V_ACK, V_RLE, V_RX };
static const char *const records[] = {"data", "msg", "ack", "rle", "rx", NULL};
static const char *const hex_keys[] = {"hex", "data", "payload", "msg", "rgb", "reply", NULL};
static const gt_vec_format hostlink_format = {records, hex_keys, MAX_BLOB};

typedef gt_vec vec_t;
typedef gt_vec_ints ival;
typedef gt_vec_bytes blob;

/* This file's integer keys each hold one value, and err= is only EINVAL. */
static const char *one_value_each(const vec_t *v) {
  for (int i = 0; i < v->ni; i++)
    if (v->iv[i].n != 1)
      return gt_test_fmt("bad value for %s", v->iv[i].key);
  return v->err == GT_ESHORT ? gt_test_fmt("unknown error ESHORT") : NULL;
}

#define find_i gt_vec_find_i

static long long get_i(const vec_t *v, const char *key, long long dflt) {
  const ival *f = find_i(v, key);
  return f ? f->v[0] : dflt;
}

#define find_b gt_vec_find_b

static const blob empty_blob = {"", NULL, 0};

static const blob *get_b(const vec_t *v, const char *key) {
  const blob *b = find_b(v, key);
  return b ? b : &empty_blob;
}

static int same_bytes(const uint8_t *a, size_t na, const uint8_t *b, size_t nb) {
  return na == nb && (na == 0 || memcmp(a, b, na) == 0);
}

#define hex_of gt_vec_hex

/* ---- building frames by hand for the tests' own use ---- */

static size_t make_frame(const uint8_t *p, size_t n, uint8_t *out) {
  int len = gt_frame_encode(p, n, out, GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX));
  return len > 0 ? (size_t)len : 0;
}

/* The ACK of fragment seq; of a SYN fragment (syn set) with the nonce. */
static size_t ack_frame(uint8_t seq, int syn, unsigned nonce, uint8_t *out) {
  uint8_t p[4] = {GT_HL_ACK, seq, 0, 0};
  if (!syn)
    return make_frame(p, 2, out);
  p[0] |= GT_HL_F_SYN;
  gt_put_u16(p + 2, (uint16_t)nonce);
  return make_frame(p, 4, out);
}

static size_t syn_frame(uint8_t seq, uint16_t nonce, const uint8_t *d, size_t n, uint8_t *out) {
  uint8_t p[GT_HL_PAYLOAD_MAX];
  p[0] = GT_HL_DATA | GT_HL_F_SYN;
  p[1] = seq;
  gt_put_u16(p + 2, nonce);
  memcpy(p + 4, d, n);
  return make_frame(p, 4 + n, out);
}

/* ---- receiver and sender in a vector's state ---- */

static uint8_t rxbuf[4096], txbuf[4096], rxbuf2[4096], txbuf2[4096];
static wire w1, w2;

/* An initiator whose next fragment is numbered seq, SYN with nonce if
 * syn (only a fresh session's first fragment, seq 0, can be). */
static const char *sender_at(gt_hl *hl, unsigned seq, int syn, unsigned nonce) {
  uint8_t f[16], one = PREAMBLE_MSG;
  gt_hl_init(hl, GT_HL_INITIATOR, rxbuf, 256, txbuf, 2048, 50, wire_write, &w1);
  if (syn) {
    if (seq != 0)
      return gt_test_fmt("a SYN fragment is always number 0");
    gt_hl_connect(hl, (uint16_t)nonce);
    w1.n = 0;
    return NULL;
  }
  gt_hl_connect(hl, 0);
  /* open the session: the SYN fragment, acknowledged with its nonce */
  if (gt_hl_send(hl, &one, 1, 0) != GT_OK)
    return gt_test_fmt("sender_at: send refused");
  gt_hl_feed(hl, f, ack_frame(0, 1, 0, f), 0);
  if (!gt_hl_can_send(hl))
    return gt_test_fmt("sender_at: SYN ack not taken");
  while (hl->tx_seq != seq) {
    if (gt_hl_send(hl, &one, 1, 0) != GT_OK)
      return gt_test_fmt("sender_at: send refused");
    gt_hl_feed(hl, f, ack_frame(hl->tx_seq, 0, 0, f), 0);
    if (!gt_hl_can_send(hl))
      return gt_test_fmt("sender_at: ack not taken");
  }
  w1.n = 0;
  return NULL;
}

/* A responder that has taken a one-byte SYN message numbered seq - 1. */
static void responder_after(gt_hl *hl, size_t rx_cap, unsigned expect, unsigned nonce, wire *w) {
  uint8_t f[16], one = PREAMBLE_MSG;
  gt_hl_init(hl, GT_HL_RESPONDER, rxbuf2, rx_cap, txbuf2, 256, 50, wire_write, w);
  gt_hl_feed(hl, f, syn_frame((uint8_t)(expect - 1u), (uint16_t)nonce, &one, 1, f), 0);
  gt_hl_take(hl);
  w->n = 0;
}

static void stats_array(const gt_hl_stats *s, uint32_t out[GT_HL_STATS_FIELDS]) {
  uint32_t v[GT_HL_STATS_FIELDS] = {s->frames_in,  s->bad_frames, s->bad_header, s->out_of_seq,
                                    s->duplicates, s->too_long,   s->frames_out, s->retransmits,
                                    s->bytes_in,   s->bytes_out};
  memcpy(out, v, sizeof v);
}

static const char *const stat_names[GT_HL_STATS_FIELDS] = {
    "frames_in", "bad_frames", "bad_header",  "out_of_seq", "duplicates",
    "too_long",  "frames_out", "retransmits", "bytes_in",   "bytes_out"};

/* ---- one check per record ---- */

typedef struct {
  int data, msg, ack, rle_ok, rle_bad, rx;
  int data_syn, data_more, data_seq255, data_64, msg_3frags;
  unsigned rx_counters; /* bit i: some rx vector moves stats field i */
} coverage;
static coverage cov;

static const char *check_data(const vec_t *v) {
  const ival *syn_f = find_i(v, "syn"), *more_f = find_i(v, "more"), *seq_f = find_i(v, "seq");
  const ival *nonce_f = find_i(v, "nonce");
  const blob *d = find_b(v, "data"), *pay = find_b(v, "payload"), *fr = get_b(v, "hex");
  if (!syn_f || !more_f || !seq_f || !d || !pay || v->ni != 3 + (nonce_f != NULL) || v->nb != 3)
    return gt_test_fmt("data needs syn more seq [nonce] data payload hex");
  int syn = (int)syn_f->v[0], more = (int)more_f->v[0];
  unsigned seq = (unsigned)seq_f->v[0], nonce = nonce_f ? (unsigned)nonce_f->v[0] : 0;
  if ((nonce_f != NULL) != (syn != 0) || seq > 255 || nonce > 65535 || d->n > GT_HL_FRAG_MAX ||
      (more && d->n != GT_HL_FRAG_MAX))
    return gt_test_fmt("inconsistent fields");
  cov.data++;
  cov.data_syn += syn;
  cov.data_more += more;
  cov.data_seq255 += seq == 255;
  cov.data_64 += d->n == GT_HL_FRAG_MAX;
  /* the header, built from the layout */
  uint8_t p[GT_HL_PAYLOAD_MAX], f[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  size_t h = syn ? 4 : 2;
  p[0] = (uint8_t)(GT_HL_DATA | (syn ? GT_HL_F_SYN : 0u) | (more ? GT_HL_F_MORE : 0u));
  p[1] = (uint8_t)seq;
  if (syn)
    gt_put_u16(p + 2, (uint16_t)nonce);
  memcpy(p + h, d->b, d->n);
  if (!same_bytes(p, h + d->n, pay->b, pay->n))
    return gt_test_fmt("payload: the layout gives %s", hex_of(p, h + d->n));
  size_t n = make_frame(pay->b, pay->n, f);
  if (!same_bytes(f, n, fr->b, fr->n))
    return gt_test_fmt("frame: gt_frame_encode gave %s", hex_of(f, n));
  if (n > GT_HL_FRAME_MAX)
    return gt_test_fmt("frame of %zu bytes > GT_HL_FRAME_MAX", n);
  /* the sender writes exactly this frame first */
  gt_hl tx;
  const char *m = sender_at(&tx, seq, syn, nonce);
  if (m)
    return m;
  uint8_t msg[GT_HL_FRAG_MAX + 1];
  memcpy(msg, d->b, d->n);
  msg[d->n] = 0;
  if (gt_hl_send(&tx, msg, d->n + (more ? 1u : 0u), 0) != GT_OK)
    return gt_test_fmt("send refused");
  if (!same_bytes(w1.b, w1.n, fr->b, fr->n))
    return gt_test_fmt("sender wrote %s", hex_of(w1.b, w1.n));
  /* and a receiver expecting it takes it in */
  gt_hl rx;
  if (syn)
    gt_hl_init(&rx, GT_HL_RESPONDER, rxbuf2, 256, txbuf2, 256, 50, wire_write, &w2);
  else
    responder_after(&rx, 256, seq, 0x1234, &w2);
  w2.n = 0;
  gt_hl_feed(&rx, fr->b, fr->n, 0);
  n = ack_frame((uint8_t)seq, syn, nonce, f);
  if (more) {
    if (gt_hl_peek(&rx) != 0 || !same_bytes(w2.b, w2.n, f, n))
      return gt_test_fmt("receiver: MORE fragment not acknowledged at once");
  } else {
    if (gt_hl_peek(&rx) != (int)d->n || !same_bytes(rx.rx, d->n, d->b, d->n) || w2.n != 0)
      return gt_test_fmt("receiver: peek %d, wrote %zu bytes", gt_hl_peek(&rx), w2.n);
    gt_hl_take(&rx);
    if (!same_bytes(w2.b, w2.n, f, n))
      return gt_test_fmt("receiver: take wrote %s", hex_of(w2.b, w2.n));
  }
  if (rx.st.bad_frames || rx.st.bad_header || rx.st.out_of_seq)
    return gt_test_fmt("receiver counted an error");
  return NULL;
}

static const char *check_msg(const vec_t *v) {
  const ival *seq_f = find_i(v, "seq"), *nonce_f = find_i(v, "nonce");
  const blob *msg = find_b(v, "msg"), *fr = get_b(v, "hex");
  if (!seq_f || !msg || v->ni != 1 + (nonce_f != NULL) || v->nb != 2 || seq_f->v[0] > 255)
    return gt_test_fmt("msg needs seq [nonce] msg hex");
  unsigned seq = (unsigned)seq_f->v[0];
  size_t nfrag = (msg->n + GT_HL_FRAG_MAX - 1) / GT_HL_FRAG_MAX;
  cov.msg++;
  cov.msg_3frags += nfrag >= 3;
  gt_hl tx;
  const char *m = sender_at(&tx, seq, nonce_f != NULL, nonce_f ? (unsigned)nonce_f->v[0] : 0);
  if (m)
    return m;
  if (gt_hl_send(&tx, msg->b, msg->n, 0) != GT_OK)
    return gt_test_fmt("send refused");
  uint8_t f[16];
  for (size_t k = 0; k < nfrag; k++) {
    if (gt_hl_can_send(&tx))
      return gt_test_fmt("done after %zu of %zu fragments", k, nfrag);
    gt_hl_feed(
        &tx, f,
        ack_frame((uint8_t)(seq + k), k == 0 && nonce_f, nonce_f ? (unsigned)nonce_f->v[0] : 0, f),
        0);
  }
  if (!gt_hl_can_send(&tx))
    return gt_test_fmt("not done after %zu acknowledgements", nfrag);
  if (!same_bytes(w1.b, w1.n, fr->b, fr->n))
    return gt_test_fmt("sender wrote %s", hex_of(w1.b, w1.n));
  gt_hl rx;
  if (nonce_f)
    gt_hl_init(&rx, GT_HL_RESPONDER, rxbuf2, 2048, txbuf2, 256, 50, wire_write, &w2);
  else
    responder_after(&rx, 2048, seq, 0x1234, &w2);
  gt_hl_feed(&rx, fr->b, fr->n, 0);
  if (gt_hl_peek(&rx) != (int)msg->n || !same_bytes(rx.rx, msg->n, msg->b, msg->n))
    return gt_test_fmt("receiver: peek %d", gt_hl_peek(&rx));
  return NULL;
}

static const char *check_held(const vec_t *v, unsigned seq, int syn, unsigned nonce);

static const char *check_ack(const vec_t *v) {
  const ival *seq_f = find_i(v, "seq"), *nonce_f = find_i(v, "nonce"), *held_f = find_i(v, "held");
  const blob *pay = find_b(v, "payload"), *fr = get_b(v, "hex");
  if (!seq_f || !pay || v->ni != 1 + (nonce_f != NULL) + (held_f != NULL) || v->nb != 2 ||
      seq_f->v[0] < 0 || seq_f->v[0] > 255 ||
      (nonce_f && (nonce_f->v[0] < 0 || nonce_f->v[0] > 65535)) || (held_f && held_f->v[0] != 1))
    return gt_test_fmt("ack needs seq [nonce] [held=1] payload hex");
  unsigned seq = (unsigned)seq_f->v[0], nonce = nonce_f ? (unsigned)nonce_f->v[0] : 0;
  int syn = nonce_f != NULL, held = held_f != NULL;
  uint8_t p[4] = {(uint8_t)(GT_HL_ACK | (syn ? GT_HL_F_SYN : 0u) | (held ? GT_HL_F_HELD : 0u)),
                  (uint8_t)seq, 0, 0},
          f[16];
  gt_put_u16(p + 2, (uint16_t)nonce);
  size_t pn = syn ? 4 : 2;
  cov.ack++;
  if (!same_bytes(p, pn, pay->b, pay->n))
    return gt_test_fmt("payload");
  size_t n = make_frame(p, pn, f);
  if (!same_bytes(f, n, fr->b, fr->n) || n != (syn ? GT_HL_ACK_FRAME_MAX : GT_HL_ACK_FRAME_BYTES))
    return gt_test_fmt("frame: gt_frame_encode gave %s", hex_of(f, n));
  if (held)
    return check_held(v, seq, syn, nonce);
  /* a receiver taking a message whose last fragment is seq writes it: a
   * SYN fragment to a fresh responder, a plain one in a session */
  gt_hl rx, tx;
  uint8_t one = PREAMBLE_MSG, g[16];
  if (syn) {
    gt_hl_init(&rx, GT_HL_RESPONDER, rxbuf2, 256, txbuf2, 256, 50, wire_write, &w2);
    w2.n = 0;
    gt_hl_feed(&rx, g, syn_frame((uint8_t)seq, (uint16_t)nonce, &one, 1, g), 0);
  } else {
    responder_after(&rx, 256, seq, 0x1234, &w2);
    w2.n = 0;
    uint8_t d[3] = {GT_HL_DATA, (uint8_t)seq, one};
    gt_hl_feed(&rx, g, make_frame(d, 3, g), 0);
  }
  gt_hl_take(&rx);
  if (!same_bytes(w2.b, w2.n, fr->b, fr->n))
    return gt_test_fmt("take wrote %s", hex_of(w2.b, w2.n));
  /* a sender waiting on seq is released by it (a SYN is always number 0) */
  if (syn && seq != 0)
    return gt_test_fmt("a SYN fragment's ACK has seq 0");
  const char *m = sender_at(&tx, seq, syn, nonce);
  if (m)
    return m;
  gt_hl_send(&tx, &one, 1, 0);
  gt_hl_feed(&tx, fr->b, fr->n, 0);
  if (!gt_hl_can_send(&tx) || gt_hl_timeout(&tx, 0) != -1)
    return gt_test_fmt("sender not released");
  /* and the other kind of ACK for the same seq does not release it */
  m = sender_at(&tx, seq, syn, nonce);
  if (m)
    return m;
  gt_hl_send(&tx, &one, 1, 0);
  gt_hl_feed(&tx, g, ack_frame((uint8_t)seq, !syn, syn ? 0 : nonce ^ 1u, g), 0);
  if (gt_hl_can_send(&tx))
    return gt_test_fmt("released by an ACK of the other kind");
  return NULL;
}

/* A HELD answer: a receiver holding the message whose last fragment is
 * seq writes it when that fragment comes again; a sender waiting on seq is
 * not released by it, and repeats only after GT_HL_HELD_FACTOR timeouts. */
static const char *check_held(const vec_t *v, unsigned seq, int syn, unsigned nonce) {
  const blob *fr = get_b(v, "hex");
  gt_hl rx, tx;
  uint8_t one = PREAMBLE_MSG, g[16];
  size_t gn;
  if (syn) {
    gt_hl_init(&rx, GT_HL_RESPONDER, rxbuf2, 256, txbuf2, 256, 50, wire_write, &w2);
    gn = syn_frame((uint8_t)seq, (uint16_t)nonce, &one, 1, g);
  } else {
    responder_after(&rx, 256, seq, 0x1234, &w2);
    uint8_t d[3] = {GT_HL_DATA, (uint8_t)seq, one};
    gn = make_frame(d, 3, g);
  }
  gt_hl_feed(&rx, g, gn, 0);
  w2.n = 0;
  gt_hl_feed(&rx, g, gn, 0); /* again, while the message is held */
  if (!same_bytes(w2.b, w2.n, fr->b, fr->n))
    return gt_test_fmt("held receiver wrote %s", hex_of(w2.b, w2.n));
  if (syn && seq != 0)
    return gt_test_fmt("a SYN fragment is number 0");
  const char *m = sender_at(&tx, seq, syn, nonce);
  if (m)
    return m;
  gt_hl_send(&tx, &one, 1, 0);
  gt_hl_feed(&tx, fr->b, fr->n, 0);
  if (gt_hl_can_send(&tx))
    return gt_test_fmt("released by HELD");
  if (gt_hl_timeout(&tx, 0) != (long)(50u * GT_HL_HELD_FACTOR))
    return gt_test_fmt("after HELD the repeat is due in %ld ms", gt_hl_timeout(&tx, 0));
  size_t before = w1.n;
  gt_hl_poll(&tx, 50u * GT_HL_HELD_FACTOR - 1u);
  if (w1.n != before)
    return gt_test_fmt("repeated before %u timeouts", GT_HL_HELD_FACTOR);
  gt_hl_poll(&tx, 50u * GT_HL_HELD_FACTOR);
  if (w1.n == before ||
      gt_hl_timeout(&tx, 50u * GT_HL_HELD_FACTOR) != (long)(50u * GT_HL_HELD_FACTOR))
    return gt_test_fmt("no repeat after %u timeouts", GT_HL_HELD_FACTOR);
  return NULL;
}

static const char *check_rle(const vec_t *v) {
  const ival *count_f = find_i(v, "count");
  const blob *rgb = find_b(v, "rgb"), *coded = get_b(v, "hex");
  static uint8_t out[4 * MAX_BLOB], px[4 * MAX_BLOB];
  if (!count_f || v->ni != 1 || count_f->v[0] < 0 || count_f->v[0] > MAX_BLOB / 3 ||
      (rgb != NULL) == (v->err != GT_OK))
    return gt_test_fmt("rle needs count and rgb, or count and err");
  unsigned count = (unsigned)count_f->v[0];
  if (v->err != GT_OK) {
    cov.rle_bad++;
    int rc = gt_rle_decode(coded->b, coded->n, px, count);
    return rc == GT_EINVAL ? NULL : gt_test_fmt("decode gave %d, expected GT_EINVAL", rc);
  }
  cov.rle_ok++;
  if (rgb->n != 3u * count)
    return gt_test_fmt("rgb is not count pixels");
  int n = gt_rle_encode(rgb->b, count, out, sizeof out);
  if (n < 0 || !same_bytes(out, (size_t)n, coded->b, coded->n))
    return gt_test_fmt("encode gave %s", n < 0 ? "an error" : hex_of(out, (size_t)n));
  if ((size_t)n > GT_RLE_MAX_BYTES(count))
    return gt_test_fmt("%d bytes > GT_RLE_MAX_BYTES", n);
  if (gt_rle_decode(coded->b, coded->n, px, count) != GT_OK ||
      !same_bytes(px, 3u * count, rgb->b, rgb->n))
    return gt_test_fmt("decode");
  if (count && gt_rle_decode(coded->b, coded->n, px, count - 1) != GT_EINVAL)
    return gt_test_fmt("decode for count - 1 accepted");
  if (gt_rle_decode(coded->b, coded->n, px, count + 1) != GT_EINVAL)
    return gt_test_fmt("decode for count + 1 accepted");
  if (coded->n && gt_rle_decode(coded->b, coded->n - 1, px, count) != GT_EINVAL)
    return gt_test_fmt("decode of the bytes less the last accepted");
  if (coded->n && gt_rle_encode(rgb->b, count, out, coded->n - 1) != GT_ESHORT)
    return gt_test_fmt("encode with one byte too little room");
  if (gt_rle_encode(rgb->b, count, out, coded->n) != (int)coded->n)
    return gt_test_fmt("encode with exact room");
  return NULL;
}

static const char *check_rx(const vec_t *v) {
  long long role = get_i(v, "role", -1), state = get_i(v, "state", -1);
  long long nonce = get_i(v, "nonce", -1), expect = get_i(v, "expect", -1);
  long long rxcap = get_i(v, "rxcap", DEFAULT_RXCAP), peek = get_i(v, "peek", 0);
  const blob *fed = get_b(v, "hex"), *want_msg = find_b(v, "msg"), *reply = get_b(v, "reply");
  if ((role != 0 && role != 1) || (state != 0 && state != 1) || nonce < 0 || nonce > 65535 ||
      (state == 1) != (expect >= 0) || expect > 256 || rxcap < 1 ||
      rxcap > (long long)sizeof rxbuf2)
    return gt_test_fmt("rx needs role, state, nonce, expect when in a session");
  int known = 3 + (expect >= 0) + (find_i(v, "rxcap") != NULL) + (find_i(v, "peek") != NULL);
  uint32_t want[GT_HL_STATS_FIELDS] = {0}, before[GT_HL_STATS_FIELDS], after[GT_HL_STATS_FIELDS];
  for (unsigned i = 0; i < GT_HL_STATS_FIELDS; i++) {
    const ival *f = find_i(v, stat_names[i]);
    if (f && i < 8) {
      want[i] = (uint32_t)f->v[0];
      known++;
      if (f->v[0])
        cov.rx_counters |= 1u << i;
    }
  }
  if (known != v->ni)
    return gt_test_fmt("unknown field");
  if (want_msg)
    peek = (long long)want_msg->n;
  want[8] = (uint32_t)fed->n;
  want[9] = (uint32_t)reply->n;
  cov.rx++;

  gt_hl hl;
  uint8_t f[16], one = PREAMBLE_MSG;
  gt_hl_init(&hl, (int)role, rxbuf2, (size_t)rxcap, txbuf2, 256, 50, wire_write, &w2);
  if (role == GT_HL_INITIATOR)
    gt_hl_connect(&hl, (uint16_t)nonce);
  if (state) {
    gt_hl_feed(&hl, f, syn_frame((uint8_t)(expect - 1), (uint16_t)nonce, &one, 1, f), 0);
    if (gt_hl_peek(&hl) != 1 || hl.rx[0] != one)
      return gt_test_fmt("preamble not delivered");
    gt_hl_take(&hl);
  }
  w2.n = 0;
  stats_array(&hl.st, before);
  gt_hl_feed(&hl, fed->b, fed->n, 0);
  int got = gt_hl_peek(&hl);
  if (got != peek)
    return gt_test_fmt("peek gave %d, expected %lld", got, peek);
  if (want_msg && !same_bytes(hl.rx, (size_t)got, want_msg->b, want_msg->n))
    return gt_test_fmt("delivered %s", hex_of(hl.rx, (size_t)got));
  if (got != 0) {
    gt_hl_take(&hl);
    if (gt_hl_peek(&hl) != 0)
      return gt_test_fmt("still there after take");
  }
  if (!same_bytes(w2.b, w2.n, reply->b, reply->n))
    return gt_test_fmt("wrote %s", hex_of(w2.b, w2.n));
  stats_array(&hl.st, after);
  for (unsigned i = 0; i < GT_HL_STATS_FIELDS; i++)
    if (after[i] - before[i] != want[i])
      return gt_test_fmt("%s grew by %u, expected %u", stat_names[i], after[i] - before[i],
                         want[i]);
  return NULL;
}

static vec_t vec;

static const char *check_vector(vec_t *v) {
  const char *why = one_value_each(v);
  return why                 ? why
         : v->kind == V_DATA ? check_data(v)
         : v->kind == V_MSG  ? check_msg(v)
         : v->kind == V_ACK  ? check_ack(v)
         : v->kind == V_RLE  ? check_rle(v)
                             : check_rx(v);
}

static void test_vectors(void) {
  int count;
  const char *why = gt_vec_check_file(VEC_FILE, &hostlink_format, &vec, check_vector, &count);
  GT_CHECK(!why, "%s", why);
  GT_CHECK(count > 0, "no vectors");
  printf("# %d host-line vectors: %d data, %d msg, %d ack, %d rle (%d invalid), %d rx\n", count,
         cov.data, cov.msg, cov.ack, cov.rle_ok + cov.rle_bad, cov.rle_bad, cov.rx);
}

/* The vector set keeps covering what the documentation promises. */
static void test_vector_coverage(void) {
  GT_CHECK(cov.data_syn && cov.data_more && cov.data_seq255 && cov.data_64, "data vectors");
  GT_CHECK(cov.msg_3frags, "no message of three fragments");
  GT_CHECK(cov.ack >= 3, "%d ack vectors", cov.ack);
  GT_CHECK(cov.rle_ok >= 10 && cov.rle_bad >= 8, "rle vectors %d / %d", cov.rle_ok, cov.rle_bad);
  GT_CHECK((cov.rx_counters & 0x7F) == 0x7F, "rx vectors move counters %x", cov.rx_counters);
}

/* ---- two links back to back ---- */

typedef struct {
  gt_hl host, node;
  wire to_node, to_host; /* what host and node wrote, not yet delivered */
  uint8_t host_rx[2048], host_tx[2048], node_rx[2048], node_tx[2048];
} pair;

static pair P;

static void pair_init(size_t rx_cap, uint32_t rto, uint16_t nonce) {
  memset(&P, 0, sizeof P);
  gt_hl_init(&P.host, GT_HL_INITIATOR, P.host_rx, rx_cap, P.host_tx, sizeof P.host_tx, rto,
             wire_write, &P.to_node);
  gt_hl_init(&P.node, GT_HL_RESPONDER, P.node_rx, rx_cap, P.node_tx, sizeof P.node_tx, rto,
             wire_write, &P.to_host);
  gt_hl_connect(&P.host, nonce);
}

/* A line fault: transforms the bytes in place, returns the new length. */
typedef size_t (*fault_fn)(uint8_t *b, size_t n);

/* Move what each side wrote to the other; 1 if anything moved. */
static int pair_deliver(uint32_t now, fault_fn fault) {
  static uint8_t b[sizeof P.to_node.b];
  int moved = 0;
  for (int dir = 0; dir < 2; dir++) {
    wire *w = dir ? &P.to_host : &P.to_node;
    gt_hl *dst = dir ? &P.host : &P.node;
    size_t n = w->n;
    memcpy(b, w->b, n);
    w->n = 0;
    if (fault)
      n = fault(b, n);
    if (n) {
      gt_hl_feed(dst, b, n, now);
      moved = 1;
    }
  }
  return moved;
}

static void drop_pending(wire *w) {
  w->n = 0;
}

static uint8_t pat[2048], got_buf[2048];

static void fill(uint8_t *b, size_t n, unsigned seed) {
  for (size_t i = 0; i < n; i++)
    b[i] = (uint8_t)(seed * 131u + i * 7u + (i >> 8));
}

/* Messages of every length 1..2000, host to node, each answered by the
 * node with its reverse: each arrives once, whole and in order. */
static void test_lengths_once_in_order(void) {
  pair_init(2048, 50, 0x5A5A);
  for (size_t len = 1; len <= 2000; len++) {
    fill(pat, len, (unsigned)len);
    GT_CHECK(gt_hl_send(&P.host, pat, len, 0) == GT_OK, "send %zu", len);
    int delivered = 0;
    while (pair_deliver(0, NULL)) {
      int n = gt_hl_peek(&P.node);
      if (n) {
        GT_CHECK(n == (int)len && memcmp(P.node.rx, pat, len) == 0, "message %zu: %d", len, n);
        delivered++;
        for (size_t i = 0; i < len; i++)
          got_buf[i] = P.node.rx[len - 1 - i];
        gt_hl_take(&P.node);
        GT_CHECK(gt_hl_send(&P.node, got_buf, len, 0) == GT_OK, "answer %zu", len);
      }
      n = gt_hl_peek(&P.host);
      if (n) {
        GT_CHECK(n == (int)len && P.host.rx[0] == pat[len - 1] && P.host.rx[len - 1] == pat[0],
                 "answer %zu", len);
        delivered++;
        gt_hl_take(&P.host);
      }
    }
    GT_CHECK(delivered == 2, "message %zu delivered %d times", len, delivered);
    GT_CHECK(gt_hl_can_send(&P.host) && gt_hl_can_send(&P.node), "not idle after %zu", len);
  }
  GT_CHECK(P.host.st.retransmits == 0 && P.node.st.duplicates == 0 && P.host.st.out_of_seq == 0,
           "a clean line needed repairs");
}

static void test_send_refusals(void) {
  pair_init(2048, 50, 1);
  GT_CHECK(gt_hl_send(&P.host, pat, 0, 0) == GT_EINVAL, "empty message");
  GT_CHECK(gt_hl_send(&P.host, pat, sizeof P.host_tx + 1, 0) == GT_EINVAL, "longer than tx_cap");
  GT_CHECK(P.host.st.frames_out == 0, "a refused send wrote");
  GT_CHECK(gt_hl_send(&P.host, pat, 100, 0) == GT_OK, "first");
  GT_CHECK(!gt_hl_can_send(&P.host) && gt_hl_send(&P.host, pat, 1, 0) == GT_EFULL, "second");
}

/* No retransmission before the timeout, exactly one at it; time is the
 * argument, so nothing sleeps. */
static void test_retransmit_at_rto(void) {
  pair_init(2048, 50, 7);
  GT_CHECK(gt_hl_timeout(&P.host, 1000) == -1, "idle timeout");
  gt_hl_send(&P.host, pat, 10, 1000);
  drop_pending(&P.to_node); /* lost */
  for (uint32_t t = 1000; t < 1050; t++) {
    gt_hl_poll(&P.host, t);
    GT_CHECK(P.host.st.retransmits == 0, "retransmitted at %u", t);
    GT_CHECK(gt_hl_timeout(&P.host, t) == (long)(1050 - t), "timeout at %u", t);
  }
  gt_hl_poll(&P.host, 1050);
  GT_CHECK(P.host.st.retransmits == 1 && P.host.st.frames_out == 2, "one retransmission at rto");
  GT_CHECK(gt_hl_timeout(&P.host, 1050) == 50 && gt_hl_timeout(&P.host, 1200) == 0, "re-armed");
  gt_hl_poll(&P.host, 1099);
  GT_CHECK(P.host.st.retransmits == 1, "early second");
  gt_hl_poll(&P.host, 1100);
  GT_CHECK(P.host.st.retransmits == 2 && P.host.tx_tries == 3, "second at 2 rto");
  /* the repeat is the same frame, and it gets the message through */
  GT_CHECK(P.to_node.n == 2 * P.host.txframe_len, "repeats are the same frame");
  pair_deliver(1100, NULL);
  GT_CHECK(gt_hl_peek(&P.node) == 10 && P.node.st.duplicates == 1, "delivered once");
  gt_hl_take(&P.node);
  pair_deliver(1100, NULL);
  GT_CHECK(gt_hl_can_send(&P.host) && gt_hl_timeout(&P.host, 1100) == -1, "acknowledged");
  /* a clock that wraps */
  uint32_t t0 = 0xFFFFFFF0u;
  gt_hl_send(&P.host, pat, 1, t0);
  drop_pending(&P.to_node);
  gt_hl_poll(&P.host, t0 + 49u);
  GT_CHECK(P.host.st.retransmits == 2, "wrapped clock: early");
  gt_hl_poll(&P.host, t0 + 50u);
  GT_CHECK(P.host.st.retransmits == 3, "wrapped clock: at rto");
}

/* Deliver one direction only: what the host wrote to the node, or back. */
static void host_to_node(uint32_t now) {
  size_t n = P.to_node.n;
  P.to_node.n = 0;
  gt_hl_feed(&P.node, P.to_node.b, n, now);
}

static void node_to_host(uint32_t now) {
  size_t n = P.to_host.n;
  P.to_host.n = 0;
  gt_hl_feed(&P.host, P.to_host.b, n, now);
}

/* A lost ACK: the sender repeats, the receiver acknowledges again and
 * does not deliver twice; a repeat of a message not yet taken is not
 * acknowledged (the acknowledgement waits for the take). */
static void test_lost_ack(void) {
  pair_init(2048, 50, 9);
  fill(pat, 100, 1);
  gt_hl_send(&P.host, pat, 100, 0); /* two fragments */
  host_to_node(0);                  /* fragment 0 in, its ACK written */
  /* fragment 0 opens the session: its ACK carries the nonce */
  GT_CHECK(P.to_host.n == GT_HL_ACK_FRAME_MAX, "MORE fragment acknowledged at once");
  drop_pending(&P.to_host); /* ... and lost */
  gt_hl_poll(&P.host, 50);
  host_to_node(50);
  GT_CHECK(P.node.st.duplicates == 1 && P.to_host.n == GT_HL_ACK_FRAME_MAX, "re-acked");
  node_to_host(50); /* ACK in, fragment 1 out */
  host_to_node(50); /* fragment 1 in: held, not acknowledged */
  GT_CHECK(gt_hl_peek(&P.node) == 100 && P.to_host.n == 0, "held");
  gt_hl_poll(&P.host, 100);
  host_to_node(100);
  /* a repeat before the take is answered HELD, not acknowledged */
  GT_CHECK(P.node.st.duplicates == 2 && P.to_host.n == GT_HL_ACK_FRAME_BYTES &&
               (P.to_host.b[1] & GT_HL_F_HELD),
           "repeat before take answered HELD");
  node_to_host(100);
  GT_CHECK(!gt_hl_can_send(&P.host) && P.host.tx_held &&
               gt_hl_timeout(&P.host, 100) == (long)(50u * GT_HL_HELD_FACTOR),
           "HELD: the host waits longer, still not done");
  GT_CHECK(gt_hl_peek(&P.node) == 100 && memcmp(P.node.rx, pat, 100) == 0, "message intact");
  gt_hl_take(&P.node);
  drop_pending(&P.to_host); /* the ACK of the take is lost too */
  gt_hl_poll(&P.host, 499);
  GT_CHECK(P.to_node.n == 0, "repeated before the HELD wait was over");
  gt_hl_poll(&P.host, 500); /* 100 + 8 x 50 */
  host_to_node(500);
  GT_CHECK(gt_hl_peek(&P.node) == 0 && P.node.st.duplicates == 3 &&
               P.to_host.n == GT_HL_ACK_FRAME_BYTES && !(P.to_host.b[1] & GT_HL_F_HELD),
           "taken message re-acked, not delivered again");
  node_to_host(500);
  GT_CHECK(gt_hl_can_send(&P.host) && P.host.st.retransmits == 3, "done");
  GT_CHECK(P.node.st.out_of_seq == 0 && P.node.st.bad_header == 0, "no errors counted");
}

/* Frames out of sequence are counted and change nothing. */
static void test_out_of_sequence(void) {
  pair_init(2048, 50, 11);
  gt_hl_send(&P.host, pat, 1, 0);
  pair_deliver(0, NULL);
  gt_hl_take(&P.node);
  pair_deliver(0, NULL);
  uint8_t p[3] = {GT_HL_DATA, 5, 0x42}, f[16];
  for (int k = 0; k < 3; k++) {
    p[1] = (uint8_t)(k == 0 ? 5 : k == 1 ? 0 : 200);
    gt_hl_feed(&P.node, f, make_frame(p, 3, f), 0);
  }
  GT_CHECK(P.node.st.out_of_seq == 3 && P.node.rx_expect == 1 && gt_hl_peek(&P.node) == 0 &&
               P.to_host.n == 0,
           "out_of_seq %u", P.node.st.out_of_seq);
  gt_hl_send(&P.host, pat, 1, 0); /* the next one still goes through */
  pair_deliver(0, NULL);
  GT_CHECK(gt_hl_peek(&P.node) == 1, "next message");
  /* an ACK for a fragment not in flight changes nothing */
  gt_hl_send(&P.node, pat, 1, 0);
  gt_hl_feed(&P.node, f, ack_frame(9, 0, 0, f), 0);
  GT_CHECK(!gt_hl_can_send(&P.node), "stray ACK acknowledged a fragment");
}

/* A new SYN nonce restarts the responder: what it was sending is dropped
 * and its next answer opens the new session. A repeated SYN is a
 * duplicate. The initiator ignores a SYN of another session. */
static void test_sessions(void) {
  pair_init(2048, 50, 100);
  uint8_t one = 0x0b, f[128];
  gt_hl_send(&P.host, &one, 1, 0);
  pair_deliver(0, NULL);
  GT_CHECK(P.node.rx_nonce == 100 && gt_hl_peek(&P.node) == 1, "first session");
  gt_hl_take(&P.node);
  pair_deliver(0, NULL);
  /* the ACK is lost once more: the repeated SYN is a duplicate */
  size_t n = syn_frame(0, 100, &one, 1, f);
  gt_hl_feed(&P.node, f, n, 0);
  GT_CHECK(P.node.st.duplicates == 1 && P.node.rx_expect == 1 && gt_hl_peek(&P.node) == 0,
           "repeated SYN");
  pair_deliver(0, NULL);
  /* the node starts a long answer; the host restarts before reading it */
  gt_hl_send(&P.node, pat, 300, 0);
  size_t stale_n = P.to_host.n;
  memcpy(f, P.to_host.b, stale_n < sizeof f ? stale_n : sizeof f);
  drop_pending(&P.to_host);
  gt_hl_connect(&P.host, 101);
  gt_hl_send(&P.host, &one, 1, 10);
  pair_deliver(10, NULL);
  GT_CHECK(P.node.rx_nonce == 101 && gt_hl_peek(&P.node) == 1 && gt_hl_can_send(&P.node),
           "restarted, old answer dropped");
  gt_hl_take(&P.node);
  pair_deliver(10, NULL);
  /* the old answer's first fragment arrives late: a SYN of nonce 100 */
  gt_hl_feed(&P.host, f, stale_n < sizeof f ? stale_n : sizeof f, 10);
  GT_CHECK(P.host.st.out_of_seq == 1 && gt_hl_peek(&P.host) == 0, "stale SYN ignored");
  uint8_t ans = 0x86;
  gt_hl_send(&P.node, &ans, 1, 10);
  GT_CHECK(P.node.txframe_len > 4 && (P.to_host.b[1] & GT_HL_F_SYN), "answer opens with SYN");
  pair_deliver(10, NULL);
  GT_CHECK(gt_hl_peek(&P.host) == 1 && P.host.rx[0] == 0x86, "answer of the new session");
  gt_hl_take(&P.host);
  pair_deliver(10, NULL);
  GT_CHECK(gt_hl_can_send(&P.node), "answer acknowledged");
}

/* A message longer than the receive buffer: dropped whole, counted, and
 * announced by gt_hl_peek as GT_ESHORT; the next message is fine. */
static void test_too_long(void) {
  pair_init(100, 50, 12);
  fill(pat, 300, 3);
  gt_hl_send(&P.host, pat, 300, 0);
  while (pair_deliver(0, NULL))
    ;
  GT_CHECK(gt_hl_peek(&P.node) == GT_ESHORT && P.node.st.too_long == 1, "peek %d",
           gt_hl_peek(&P.node));
  gt_hl_take(&P.node);
  while (pair_deliver(0, NULL))
    ;
  GT_CHECK(gt_hl_can_send(&P.host), "the sender is released");
  gt_hl_send(&P.host, pat, 100, 0);
  while (pair_deliver(0, NULL))
    ;
  GT_CHECK(gt_hl_peek(&P.node) == 100 && memcmp(P.node.rx, pat, 100) == 0, "exactly rx_cap");
}

/* ---- a seeded noisy line ---- */

static double fault_rate;
static unsigned long long faults;

static size_t random_fault(uint8_t *b, size_t n) {
  size_t o = 0;
  for (size_t i = 0; i < n; i++) {
    double r = gt_test_uniform(0, 1);
    if (r < fault_rate / 2) {
      faults++;
      continue; /* dropped */
    }
    uint8_t x = b[i];
    if (r < fault_rate) {
      faults++;
      x ^= (uint8_t)(1u << (gt_test_rand64() % 8)); /* a flipped bit */
    }
    b[o++] = x;
  }
  return o;
}

#define NOISY_MESSAGES 200
static uint8_t noisy_msgs[NOISY_MESSAGES][400];
static size_t noisy_len[NOISY_MESSAGES];

static void noisy_run(double rate) {
  fault_rate = rate;
  faults = 0;
  gt_test_rng_state = 0x1234567ull + (unsigned long long)(rate * 1e4);
  pair_init(2048, 30, 0xBEEF);
  for (int i = 0; i < NOISY_MESSAGES; i++) {
    noisy_len[i] = 1 + gt_test_rand64() % 400;
    for (size_t k = 0; k < noisy_len[i]; k++)
      noisy_msgs[i][k] = (uint8_t)gt_test_rand64();
  }
  int sent = 0, at_node = 0, answered = 0, at_host = 0;
  uint32_t now = 0;
  while (at_host < NOISY_MESSAGES && now < 100000000u) {
    if (sent < NOISY_MESSAGES && gt_hl_can_send(&P.host)) {
      gt_hl_send(&P.host, noisy_msgs[sent], noisy_len[sent], now);
      sent++;
    }
    pair_deliver(now, random_fault);
    int n = gt_hl_peek(&P.node);
    if (n) {
      GT_CHECK(at_node < sent && n == (int)noisy_len[at_node] &&
                   memcmp(P.node.rx, noisy_msgs[at_node], (size_t)n) == 0,
               "%.0f%%: message %d arrived wrong or twice (%d bytes)", rate * 100, at_node, n);
      at_node++;
      gt_hl_take(&P.node);
    }
    /* the node answers each message with it reversed, one at a time */
    if (answered < at_node && gt_hl_can_send(&P.node)) {
      size_t len = noisy_len[answered];
      for (size_t k = 0; k < len; k++)
        got_buf[k] = noisy_msgs[answered][len - 1 - k];
      gt_hl_send(&P.node, got_buf, len, now);
      answered++;
    }
    n = gt_hl_peek(&P.host);
    if (n) {
      size_t len = noisy_len[at_host];
      int ok = n == (int)len;
      for (size_t k = 0; ok && k < len; k++)
        ok = P.host.rx[k] == noisy_msgs[at_host][len - 1 - k];
      GT_CHECK(ok, "%.0f%%: answer %d arrived wrong or twice", rate * 100, at_host);
      at_host++;
      gt_hl_take(&P.host);
    }
    now += 5;
    gt_hl_poll(&P.host, now);
    gt_hl_poll(&P.node, now);
  }
  GT_CHECK(at_node == NOISY_MESSAGES && at_host == NOISY_MESSAGES, "%.0f%%: %d / %d arrived",
           rate * 100, at_node, at_host);
  const gt_hl_stats *h = &P.host.st, *d = &P.node.st;
  /* the line really was noisy, and the layer really had to recover */
  GT_CHECK(faults > 0 && h->retransmits + d->retransmits > 0 && h->bad_frames + d->bad_frames > 0,
           "%.0f%%: %llu faults, %u retransmissions, %u bad frames: the noise did not happen",
           rate * 100, faults, h->retransmits + d->retransmits, h->bad_frames + d->bad_frames);
  unsigned frags = 0;
  for (int i = 0; i < NOISY_MESSAGES; i++)
    frags += 2u * (unsigned)((noisy_len[i] + GT_HL_FRAG_MAX - 1) / GT_HL_FRAG_MAX);
  printf("# %.0f%% of bytes damaged (%llu): %d messages each way in %u fragments, %u "
         "retransmissions (%.2f per fragment), %u bad frames, %u duplicates, %u bytes on the "
         "line, %.1f s of simulated time\n",
         rate * 100, faults, NOISY_MESSAGES, frags, h->retransmits + d->retransmits,
         (double)(h->retransmits + d->retransmits) / frags, h->bad_frames + d->bad_frames,
         h->duplicates + d->duplicates, h->bytes_out + d->bytes_out, now / 1000.0);
}

static void test_noisy_line_1_percent(void) {
  noisy_run(0.01);
}

static void test_noisy_line_5_percent(void) {
  noisy_run(0.05);
}

int main(void) {
  GT_RUN(test_vectors);
  GT_RUN(test_vector_coverage);
  GT_RUN(test_lengths_once_in_order);
  GT_RUN(test_send_refusals);
  GT_RUN(test_retransmit_at_rto);
  GT_RUN(test_lost_ack);
  GT_RUN(test_out_of_sequence);
  GT_RUN(test_sessions);
  GT_RUN(test_too_long);
  GT_RUN(test_noisy_line_1_percent);
  GT_RUN(test_noisy_line_5_percent);
  GT_TEST_EXIT();
}
