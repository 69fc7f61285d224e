/*
 * gt_hostlink.c - fragments, sequence numbers, acknowledgement and
 * retransmission on a node's host line (see gt_hostlink.h and
 * docs/protocol.md, "Host link").
 */
#include "gt_hostlink.h"
#include "gt_wire.h"

static void copy_bytes(uint8_t *d, const uint8_t *s, size_t n) {
  while (n--)
    *d++ = *s++;
}

static void emit(gt_hl *hl, const uint8_t *bytes, size_t n) {
  hl->st.frames_out++;
  hl->st.bytes_out += (uint32_t)n;
  hl->write(hl->ctx, bytes, n);
}

/* Acknowledge fragment seq. The acknowledgement of a SYN fragment carries
 * the session's nonce too: an old ACK still on the line when a host opens
 * a new session must not pass for the ACK of its SYN. */
static void send_ack(gt_hl *hl, uint8_t seq, uint8_t data_flags, int held) {
  uint8_t p[4] = {(uint8_t)(GT_HL_ACK | (held ? GT_HL_F_HELD : 0u)), seq, 0, 0},
          f[GT_HL_ACK_FRAME_MAX + 2];
  size_t n = 2;
  if (data_flags & GT_HL_F_SYN) {
    p[0] |= GT_HL_F_SYN;
    gt_put_u16(p + 2, hl->rx_nonce);
    n = 4;
  }
  int len = gt_frame_encode(p, n, f, sizeof f);
  if (len > 0)
    emit(hl, f, (size_t)len);
}

void gt_hl_init(gt_hl *hl, int role, uint8_t *rx, size_t rx_cap, uint8_t *tx, size_t tx_cap,
                uint32_t rto_ms, gt_hl_write_fn write, void *ctx) {
  uint8_t *z = (uint8_t *)hl;
  for (size_t i = 0; i < sizeof *hl; i++)
    z[i] = 0;
  gt_frame_rx_init(&hl->dec);
  hl->role = (uint8_t)role;
  hl->rx = rx;
  hl->rx_cap = rx_cap;
  hl->tx = tx;
  hl->tx_cap = tx_cap;
  hl->rto = rto_ms;
  hl->write = write;
  hl->ctx = ctx;
  /* an initiator always opens with a SYN, even before gt_hl_connect */
  hl->tx_syn_next = role == GT_HL_INITIATOR;
}

/* No message being received. */
static void rx_clear(gt_hl *hl) {
  hl->rx_ready = 0;
  hl->rx_dropping = 0;
  hl->rx_len = 0;
}

/* Both directions start over in the session of this nonce: nothing
 * received, nothing being sent, the next fragment out is number 0 and SYN. */
static void new_session(gt_hl *hl, uint16_t nonce) {
  rx_clear(hl);
  hl->rx_nonce = nonce;
  hl->tx_nonce = nonce;
  hl->tx_busy = 0;
  hl->tx_waiting = 0;
  hl->tx_seq = 0;
  hl->tx_syn_next = 1;
}

void gt_hl_connect(gt_hl *hl, uint16_t nonce) {
  new_session(hl, nonce);
  hl->rx_synced = 0; /* until the node's SYN with our nonce */
}

/* Encode and send the next fragment of the message being sent. */
/* Message bytes in the fragment at tx_off. */
static size_t frag_len(const gt_hl *hl) {
  size_t left = hl->tx_len - hl->tx_off;
  return left < GT_HL_FRAG_MAX ? left : GT_HL_FRAG_MAX;
}

static void send_fragment(gt_hl *hl, uint32_t now) {
  uint8_t p[GT_HL_PAYLOAD_MAX];
  size_t left = hl->tx_len - hl->tx_off, d = frag_len(hl);
  size_t h = 2;
  p[0] =
      (uint8_t)(GT_HL_DATA | (d < left ? GT_HL_F_MORE : 0u) | (hl->tx_syn_next ? GT_HL_F_SYN : 0u));
  p[1] = hl->tx_seq;
  if (hl->tx_syn_next) {
    gt_put_u16(p + 2, hl->tx_nonce);
    h = 4;
  }
  copy_bytes(p + h, hl->tx + hl->tx_off, d);
  int len = gt_frame_encode(p, h + d, hl->txframe, sizeof hl->txframe);
  if (len < 0)
    return; /* cannot happen: the sizes above fit the frame */
  hl->txframe_len = (size_t)len;
  hl->tx_waiting = 1;
  hl->tx_held = 0;
  hl->tx_sent_at = now;
  hl->tx_tries = 1;
  emit(hl, hl->txframe, hl->txframe_len);
}

/* syn: the ACK carries SYN and nonce. A SYN fragment needs an ACK with its
 * nonce, any other fragment a plain one. */
static void on_ack(gt_hl *hl, uint8_t seq, int syn, int held, uint16_t nonce, uint32_t now) {
  if (!hl->tx_waiting || seq != hl->tx_seq)
    return; /* a late repeat of an acknowledgement already seen */
  if (hl->tx_syn_next ? !syn || nonce != hl->tx_nonce : syn)
    return; /* of an earlier session */
  if (held) {
    hl->tx_held = 1; /* arrived, not yet taken: ask again only now and then */
    return;
  }
  hl->tx_off += frag_len(hl);
  hl->tx_waiting = 0;
  hl->tx_seq++;
  hl->tx_syn_next = 0;
  if (hl->tx_off < hl->tx_len)
    send_fragment(hl, now);
  else
    hl->tx_busy = 0;
}

/* Start over as the responder of a new session. */
static void restart(gt_hl *hl, uint16_t nonce, uint8_t seq) {
  hl->sessions++;
  new_session(hl, nonce);
  hl->rx_synced = 1; /* the SYN fragment being taken in opens it */
  hl->rx_expect = seq;
}

static void on_data(gt_hl *hl, const uint8_t *p, size_t n) {
  uint8_t flags = p[0], seq = p[1];
  size_t h = flags & GT_HL_F_SYN ? 4u : 2u;
  if (n <= h || n > h + GT_HL_FRAG_MAX) {
    hl->st.bad_header++;
    return;
  }
  int repeat = hl->rx_synced && seq == (uint8_t)(hl->rx_expect - 1u) && flags == hl->rx_last_flags;
  if (flags & GT_HL_F_SYN) {
    uint16_t nonce = gt_get_u16(p + 2);
    int same = hl->rx_synced && nonce == hl->rx_nonce;
    repeat = repeat && same;
    if (!repeat) {
      if (hl->role == GT_HL_RESPONDER && !same)
        restart(hl, nonce, seq);
      else if (hl->role == GT_HL_INITIATOR && !hl->rx_synced && nonce == hl->rx_nonce) {
        hl->rx_synced = 1;
        hl->rx_expect = seq;
      } else {
        hl->st.out_of_seq++; /* a stale session, or a SYN in mid-session */
        return;
      }
    }
  }
  if (repeat) {
    hl->st.duplicates++;
    /* the last fragment of a message not yet taken is acknowledged on
     * take; until then the answer is HELD */
    send_ack(hl, seq, flags, hl->rx_ready && !(flags & GT_HL_F_MORE));
    return;
  }
  if (!hl->rx_synced || seq != hl->rx_expect) {
    hl->st.out_of_seq++;
    return;
  }
  if (hl->rx_ready)
    return; /* the receiver still holds the last message: the peer will retry */
  size_t d = n - h;
  if (hl->rx_len + d > hl->rx_cap)
    hl->rx_dropping = 1;
  if (!hl->rx_dropping) {
    copy_bytes(hl->rx + hl->rx_len, p + h, d);
    hl->rx_len += d;
  }
  hl->rx_expect++;
  hl->rx_last_flags = flags;
  if (flags & GT_HL_F_MORE) {
    send_ack(hl, seq, flags, 0);
    return;
  }
  hl->rx_ready = 1;
  if (hl->rx_dropping)
    hl->st.too_long++;
}

static void on_frame(gt_hl *hl, const uint8_t *p, size_t n, uint32_t now) {
  hl->st.frames_in++;
  if (n < 2 || (p[0] & ~(GT_HL_KIND_MASK | GT_HL_F_SYN | GT_HL_F_MORE)) != 0) {
    hl->st.bad_header++;
    return;
  }
  uint8_t ack = (uint8_t)(p[0] & ~GT_HL_F_HELD);
  int held = (p[0] & GT_HL_F_HELD) != 0;
  if (ack == GT_HL_ACK && n == 2)
    on_ack(hl, p[1], 0, held, 0, now);
  else if (ack == (GT_HL_ACK | GT_HL_F_SYN) && n == 4)
    on_ack(hl, p[1], 1, held, gt_get_u16(p + 2), now);
  else if ((p[0] & GT_HL_KIND_MASK) == GT_HL_DATA)
    on_data(hl, p, n);
  else
    hl->st.bad_header++;
}

void gt_hl_feed(gt_hl *hl, const uint8_t *bytes, size_t n, uint32_t now) {
  hl->st.bytes_in += (uint32_t)n;
  for (size_t i = 0; i < n; i++) {
    uint8_t b;
    int r = gt_frame_rx_byte(&hl->dec, bytes[i], &b);
    if (r == GT_FRAME_BYTE && hl->dec.n <= sizeof hl->decbuf)
      hl->decbuf[hl->dec.n - 1u] = b;
    else if (r == GT_FRAME_END && hl->dec.n <= sizeof hl->decbuf)
      on_frame(hl, hl->decbuf, hl->dec.n, now);
    else if (r < 0 || r == GT_FRAME_END) /* damaged, or longer than any fragment */
      hl->st.bad_frames++;
  }
}

int gt_hl_peek(const gt_hl *hl) {
  if (!hl->rx_ready)
    return 0;
  return hl->rx_dropping ? GT_ESHORT : (int)hl->rx_len;
}

void gt_hl_take(gt_hl *hl) {
  if (!hl->rx_ready)
    return;
  rx_clear(hl);
  send_ack(hl, (uint8_t)(hl->rx_expect - 1u), hl->rx_last_flags, 0);
}

int gt_hl_can_send(const gt_hl *hl) {
  return !hl->tx_busy;
}

int gt_hl_send(gt_hl *hl, const uint8_t *msg, size_t len, uint32_t now) {
  if (hl->tx_busy)
    return GT_EFULL;
  if (len == 0 || len > hl->tx_cap)
    return GT_EINVAL;
  copy_bytes(hl->tx, msg, len);
  hl->tx_len = len;
  hl->tx_off = 0;
  hl->tx_busy = 1;
  send_fragment(hl, now);
  return GT_OK;
}

/* How long the fragment in flight waits before it goes again. */
static uint32_t repeat_after(const gt_hl *hl) {
  return hl->tx_held ? hl->rto * GT_HL_HELD_FACTOR : hl->rto;
}

void gt_hl_poll(gt_hl *hl, uint32_t now) {
  if (!hl->tx_waiting || now - hl->tx_sent_at < repeat_after(hl))
    return;
  hl->tx_sent_at = now;
  hl->tx_tries++;
  hl->st.retransmits++;
  emit(hl, hl->txframe, hl->txframe_len);
}

long gt_hl_timeout(const gt_hl *hl, uint32_t now) {
  if (!hl->tx_waiting)
    return -1;
  uint32_t elapsed = now - hl->tx_sent_at, wait = repeat_after(hl);
  return elapsed >= wait ? 0 : (long)(wait - elapsed);
}
