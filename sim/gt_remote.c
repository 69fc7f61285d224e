/*
 * gt_remote.c - the host's side of an array reached only through host
 * lines (see gt_remote.h).
 */
#include "gt_remote.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_hostend.h"
#include "gt_wire.h"

typedef struct {
  struct gt_remote *r;
  unsigned id;
} line_ref;

struct gt_remote {
  gt_line_ops *lines;
  unsigned n;
  gt_hostend **he;
  line_ref *refs;
  uint32_t line_timeout_ms;
  int failed;
  uint64_t chunks;
  char err[512];
};

static void line_write(void *ctx, const uint8_t *bytes, size_t n) {
  line_ref *ref = ctx;
  gt_remote *r = ref->r;
  if (r->failed)
    return;
  if (r->lines->write(r->lines->ctx, ref->id, bytes, n) < 0) {
    r->failed = 1;
    snprintf(r->err, sizeof r->err, "%s: %s", r->lines->name(r->lines->ctx, ref->id),
             r->lines->error(r->lines->ctx));
  }
}

gt_remote *gt_remote_create(gt_line_ops *lines, uint32_t line_timeout_ms, char *err,
                            size_t errcap) {
  gt_remote *r = calloc(1, sizeof *r);
  if (!r) {
    snprintf(err, errcap, "out of memory");
    lines->close(lines->ctx);
    return NULL;
  }
  r->lines = lines;
  r->n = lines->nlines;
  r->line_timeout_ms = line_timeout_ms;
  r->he = calloc(r->n, sizeof *r->he);
  r->refs = calloc(r->n, sizeof *r->refs);
  /* a nonce that differs from run to run, so a node drops what was left
   * of an earlier session (it only has to differ from the last one) */
  uint16_t nonce = (uint16_t)(gt_now_ms() * 2654435761u >> 16);
  for (unsigned i = 0; r->he && r->refs && i < r->n; i++) {
    r->refs[i].r = r;
    r->refs[i].id = i;
    r->he[i] = gt_hostend_create(lines->rto_ms, line_write, &r->refs[i], (uint16_t)(nonce + i));
    if (!r->he[i])
      break;
  }
  if (!r->he || !r->refs || (r->n && !r->he[r->n - 1])) {
    snprintf(err, errcap, "out of memory");
    gt_remote_destroy(r);
    return NULL;
  }
  return r;
}

void gt_remote_destroy(gt_remote *r) {
  if (!r)
    return;
  for (unsigned i = 0; r->he && i < r->n; i++)
    gt_hostend_destroy(r->he[i]);
  free(r->he);
  free(r->refs);
  r->lines->close(r->lines->ctx);
  free(r);
}

int gt_remote_host_send(gt_remote *r, unsigned id, const uint8_t *msg, size_t len) {
  if (id >= r->n)
    return GT_EINVAL;
  return gt_hostend_send(r->he[id], msg, len, gt_now_ms());
}

int gt_remote_host_recv(gt_remote *r, unsigned id, uint8_t *buf, size_t cap) {
  if (id >= r->n)
    return GT_EINVAL;
  return gt_hostend_recv(r->he[id], buf, cap);
}

static void deliver(void *dctx, unsigned line, const uint8_t *bytes, size_t n) {
  gt_remote *r = dctx;
  if (line < r->n)
    gt_hostend_feed(r->he[line], bytes, n, gt_now_ms());
  r->chunks++;
}

uint64_t gt_remote_run(gt_remote *r, unsigned rounds, int *failed) {
  uint64_t before = r->chunks;
  for (unsigned k = 0; k < rounds && !r->failed; k++) {
    uint32_t now = gt_now_ms();
    int wait = 5;
    for (unsigned i = 0; i < r->n && !r->failed; i++) {
      uint32_t waited = gt_hostend_tick(r->he[i], now, &wait);
      if (waited > r->line_timeout_ms) {
        r->failed = 1;
        snprintf(r->err, sizeof r->err,
                 "node %u on %s stopped answering: no acknowledgement for %.1f s "
                 "(%lu retransmissions)",
                 i, r->lines->name(r->lines->ctx, i), waited / 1000.0,
                 (unsigned long)gt_hostend_stats(r->he[i])->retransmits);
        break;
      }
    }
    if (r->failed)
      break;
    int got = r->lines->poll(r->lines->ctx, wait, deliver, r);
    if (got < 0) {
      r->failed = 1;
      snprintf(r->err, sizeof r->err, "%s", r->lines->error(r->lines->ctx));
      break;
    }
    if (got == 0 && wait >= 5)
      break; /* nothing moved for a while: let the host look */
  }
  *failed = r->failed;
  return r->chunks - before;
}

const char *gt_remote_error(const gt_remote *r) {
  return r->err;
}

const char *gt_remote_line_name(const gt_remote *r, unsigned id) {
  return id < r->n ? r->lines->name(r->lines->ctx, id) : NULL;
}

const gt_hl_stats *gt_remote_line_stats(const gt_remote *r, unsigned id) {
  return id < r->n ? gt_hostend_stats(r->he[id]) : NULL;
}

int gt_bytes_reserve(uint8_t **buf, size_t *cap, size_t need, size_t first) {
  if (need <= *cap)
    return 0;
  size_t ncap = *cap ? *cap * 2 : first;
  while (ncap < need)
    ncap *= 2;
  uint8_t *nb = realloc(*buf, ncap);
  if (!nb)
    return -1;
  *buf = nb;
  *cap = ncap;
  return 0;
}
