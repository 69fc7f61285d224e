/*
 * gt_hostend.c - the host's end of a node's host line (see gt_hostend.h).
 */
#include "gt_hostend.h"
#include <stdlib.h>
#include <string.h>
#include "gt_frame.h"
#include "gt_wire.h"

typedef struct msg {
  struct msg *next;
  size_t len;
  uint8_t bytes[];
} msg;

struct gt_hostend {
  gt_hl hl;
  uint8_t rx[GT_FRAME_PAYLOAD_MAX];
  uint8_t tx[GT_FRAME_PAYLOAD_MAX];
  msg *out_head, *out_tail; /* waiting to be sent */
  msg *in_head, *in_tail;   /* arrived */
  uint32_t first_sent;      /* when the fragment in flight was first sent */
  uint8_t was_waiting, last_seq;
};

static msg *new_msg(const uint8_t *b, size_t n) {
  msg *m = malloc(sizeof *m + n);
  if (m) {
    m->next = NULL;
    m->len = n;
    memcpy(m->bytes, b, n);
  }
  return m;
}

static void push(msg **head, msg **tail, msg *m) {
  if (*tail)
    (*tail)->next = m;
  else
    *head = m;
  *tail = m;
}

static void free_list(msg *m) {
  while (m) {
    msg *nx = m->next;
    free(m);
    m = nx;
  }
}

gt_hostend *gt_hostend_create(uint32_t rto_ms, gt_hl_write_fn write, void *ctx, uint16_t nonce) {
  gt_hostend *h = calloc(1, sizeof *h);
  if (!h)
    return NULL;
  gt_hl_init(&h->hl, GT_HL_INITIATOR, h->rx, sizeof h->rx, h->tx, sizeof h->tx, rto_ms, write, ctx);
  gt_hl_connect(&h->hl, nonce);
  return h;
}

void gt_hostend_destroy(gt_hostend *h) {
  if (!h)
    return;
  free_list(h->out_head);
  free_list(h->in_head);
  free(h);
}

/* Note when a new fragment goes out, for gt_hostend_waiting_ms. */
static void track(gt_hostend *h, uint32_t now) {
  if (h->hl.tx_waiting && (!h->was_waiting || h->hl.tx_seq != h->last_seq))
    h->first_sent = now;
  h->was_waiting = h->hl.tx_waiting;
  h->last_seq = h->hl.tx_seq;
}

static void start_next(gt_hostend *h, uint32_t now) {
  while (h->out_head && gt_hl_can_send(&h->hl)) {
    msg *m = h->out_head;
    h->out_head = m->next;
    if (!h->out_head)
      h->out_tail = NULL;
    gt_hl_send(&h->hl, m->bytes, m->len, now);
    free(m);
  }
}

int gt_hostend_send(gt_hostend *h, const uint8_t *b, size_t len, uint32_t now) {
  if (len == 0 || len > sizeof h->tx)
    return GT_EINVAL;
  msg *m = new_msg(b, len);
  if (!m)
    return GT_ENOMEM;
  push(&h->out_head, &h->out_tail, m);
  start_next(h, now);
  track(h, now);
  return GT_OK;
}

int gt_hostend_recv(gt_hostend *h, uint8_t *buf, size_t cap) {
  msg *m = h->in_head;
  if (!m)
    return 0;
  if (m->len > cap)
    return GT_ESHORT;
  memcpy(buf, m->bytes, m->len);
  int len = (int)m->len;
  h->in_head = m->next;
  if (!h->in_head)
    h->in_tail = NULL;
  free(m);
  return len;
}

void gt_hostend_feed(gt_hostend *h, const uint8_t *bytes, size_t n, uint32_t now) {
  for (size_t i = 0; i < n; i++) {
    gt_hl_feed(&h->hl, bytes + i, 1, now);
    int len = gt_hl_peek(&h->hl);
    if (len > 0) {
      msg *m = new_msg(h->hl.rx, (size_t)len);
      if (!m)
        return; /* not taken: the node sends it again */
      push(&h->in_head, &h->in_tail, m);
    }
    if (len != 0)
      gt_hl_take(&h->hl);
  }
  /* one fragment is in flight at a time, so noting the new one once per
   * chunk is enough */
  start_next(h, now);
  track(h, now);
}

uint32_t gt_hostend_tick(gt_hostend *h, uint32_t now, int *wait_ms) {
  gt_hostend_poll(h, now);
  long t = gt_hostend_timeout(h, now);
  if (t >= 0 && t < *wait_ms)
    *wait_ms = (int)t;
  return gt_hostend_waiting_ms(h, now);
}

void gt_hostend_poll(gt_hostend *h, uint32_t now) {
  gt_hl_poll(&h->hl, now);
  start_next(h, now);
  track(h, now);
}

long gt_hostend_timeout(const gt_hostend *h, uint32_t now) {
  return gt_hl_timeout(&h->hl, now);
}

uint32_t gt_hostend_waiting_ms(const gt_hostend *h, uint32_t now) {
  return h->hl.tx_waiting ? now - h->first_sent : 0;
}

const gt_hl_stats *gt_hostend_stats(const gt_hostend *h) {
  return &h->hl.st;
}
