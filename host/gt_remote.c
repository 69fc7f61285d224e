/*
 * gt_remote.c - the array backend over host lines (see gt_remote.h): one
 * gt_hostend per line, polled in rounds; a line that breaks or a node
 * that stays silent fails the array.
 */
#include "gt_remote.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_clock.h"
#include "gt_hostend.h"
#include "gt_wire.h"

typedef struct {
  struct gt_remote *r;
  unsigned id;
} line_ref;

typedef struct gt_remote {
  gt_array base; /* first: the host holds a gt_remote as its gt_array */
  gt_line_ops *lines;
  gt_hostend **he;
  line_ref *refs;
  uint32_t line_timeout_ms;
  int failed;
  char err[512];
} gt_remote;

static const gt_array_ops remote_ops;

/* "node 3 (x=1 y=1 z=0, on /dev/pts/4)": the node and where it is, for
 * the messages that name it */
static void node_name(const gt_remote *r, unsigned id, char *out, size_t cap) {
  const char *line = r->lines->name(r->lines->ctx, id);
  uint8_t c[3];
  gt_array_node_cell(&r->base, id, c);
  if (r->base.dims[0])
    snprintf(out, cap, "node %u (x=%u y=%u z=%u%s%s)", id, c[0], c[1], c[2], line ? ", on " : "",
             line ? line : "");
  else
    snprintf(out, cap, "node %u on %s", id, line ? line : "its host line");
}

static void line_write(void *ctx, const uint8_t *bytes, size_t n) {
  line_ref *ref = ctx;
  gt_remote *r = ref->r;
  if (r->failed)
    return;
  if (r->lines->write(r->lines->ctx, ref->id, bytes, n) < 0) {
    const char *name = r->lines->name(r->lines->ctx, ref->id);
    r->failed = 1;
    snprintf(r->err, sizeof r->err, "%s%s%s", name ? name : "", name ? ": " : "",
             r->lines->error(r->lines->ctx));
  }
}

static void remote_destroy(gt_array *a) {
  gt_remote *r = (gt_remote *)a;
  for (unsigned i = 0; r->he && i < r->base.nnodes; i++)
    gt_hostend_destroy(r->he[i]);
  free(r->he);
  free(r->refs);
  r->lines->close(r->lines->ctx);
  free(r);
}

int gt_remote_open(gt_line_ops *lines, const uint8_t dims[3], uint32_t line_timeout_ms,
                   gt_array **out, char *err, size_t errcap) {
  gt_remote *r = calloc(1, sizeof *r);
  if (!r) {
    snprintf(err, errcap, "out of memory");
    lines->close(lines->ctx);
    return GT_ENOMEM;
  }
  unsigned n = lines->nlines;
  gt_array_init(&r->base, &remote_ops, n, dims);
  r->lines = lines;
  r->line_timeout_ms = line_timeout_ms ? line_timeout_ms : GT_LINE_TIMEOUT_MS_DEFAULT;
  r->he = calloc(n, sizeof *r->he);
  r->refs = calloc(n, sizeof *r->refs);
  /* a nonce that differs from run to run, so a node drops what was left
   * of an earlier session (it only has to differ from the last one) */
  uint16_t nonce = (uint16_t)(gt_now_ms() * 2654435761u >> 16);
  for (unsigned i = 0; r->he && r->refs && i < n; i++) {
    r->refs[i].r = r;
    r->refs[i].id = i;
    r->he[i] = gt_hostend_create(lines->rto_ms, line_write, &r->refs[i], (uint16_t)(nonce + i));
    if (!r->he[i])
      break;
  }
  if (!r->he || !r->refs || (n && !r->he[n - 1])) {
    snprintf(err, errcap, "out of memory");
    remote_destroy(&r->base);
    return GT_ENOMEM;
  }
  *out = &r->base;
  return GT_OK;
}

static int remote_host_send(gt_array *a, unsigned id, const uint8_t *msg, size_t len) {
  return gt_hostend_send(((gt_remote *)a)->he[id], msg, len, gt_now_ms());
}

static int remote_host_recv(gt_array *a, unsigned id, uint8_t *buf, size_t cap) {
  return gt_hostend_recv(((gt_remote *)a)->he[id], buf, cap);
}

static void deliver(void *dctx, unsigned line, const uint8_t *bytes, size_t n) {
  gt_remote *r = dctx;
  if (line < r->base.nnodes)
    gt_hostend_feed(r->he[line], bytes, n, gt_now_ms());
}

/* Retransmit what is due on every line, lowering *wait_ms to when a line
 * next needs it; fail on a node whose line has gone silent too long. */
static void tick_lines(gt_remote *r, int *wait_ms) {
  uint32_t now = gt_now_ms();
  for (unsigned i = 0; i < r->base.nnodes && !r->failed; i++) {
    uint32_t waited = gt_hostend_tick(r->he[i], now, wait_ms);
    if (waited > r->line_timeout_ms) {
      char nm[320];
      node_name(r, i, nm, sizeof nm);
      r->failed = 1;
      snprintf(r->err, sizeof r->err,
               "%s: stopped answering on its host line: no acknowledgement for %.1f s "
               "(%lu retransmissions)",
               nm, waited / 1000.0, (unsigned long)gt_hostend_stats(r->he[i])->retransmits);
    }
  }
}

static uint64_t remote_run(gt_array *a, unsigned rounds) {
  gt_remote *r = (gt_remote *)a;
  uint64_t moved = 0;
  for (unsigned k = 0; k < rounds && !r->failed; k++) {
    int wait = 5;
    tick_lines(r, &wait);
    if (r->failed)
      break;
    int got = r->lines->poll(r->lines->ctx, wait, deliver, r);
    if (got < 0) {
      r->failed = 1;
      snprintf(r->err, sizeof r->err, "%s", r->lines->error(r->lines->ctx));
      break;
    }
    moved += (uint64_t)got;
    if (got == 0 && wait >= 5)
      break; /* nothing moved for a while: let the host look (its waves decide) */
  }
  return moved;
}

static const char *remote_failure(const gt_array *a) {
  const gt_remote *r = (const gt_remote *)a;
  return r->failed ? r->err : NULL;
}

static int remote_line_stats(const gt_array *a, unsigned id, gt_hl_stats *out) {
  *out = *gt_hostend_stats(((const gt_remote *)a)->he[id]);
  return 1;
}

static const char *remote_line_name(const gt_array *a, unsigned id) {
  const gt_remote *r = (const gt_remote *)a;
  return r->lines->name(r->lines->ctx, id);
}

/* what the far end of the lines can see of the mailboxes (a backplane);
 * the mailboxes inside boards are not seen from their host lines */
static uint32_t remote_mailbox_peak(const gt_array *a, unsigned id) {
  const gt_remote *r = (const gt_remote *)a;
  return r->lines->mailbox_peak ? r->lines->mailbox_peak(r->lines->ctx, id) : 0;
}

/* nodes run on their own clocks: a run that moved nothing may just be
 * slow, so no stall is exact; the silent-line limit catches a dead one */
static const gt_array_ops remote_ops = {
    .host_send = remote_host_send,
    .host_recv = remote_host_recv,
    .run = remote_run,
    .failure = remote_failure,
    .line_stats = remote_line_stats,
    .line_name = remote_line_name,
    .mailbox_peak = remote_mailbox_peak,
    .destroy = remote_destroy,
    .stall_is_exact = 0,
};
