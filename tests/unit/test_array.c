/*
 * test_array.c - the array interface (sim/gt_array.h) and its backends as
 * gt_array_open (host/gt_array_open.h) gives them: what every backend
 * answers through the same calls, the optional operations' defaults, the
 * GT_E* code of each way opening fails, and gt_exit_status
 * (host/gt_errors.h) for every code.
 */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gt_array_open.h"
#include "gt_config.h"
#include "gt_errors.h"
#include "gt_hostmsg.h"
#include "gt_lineops.h"
#include "gt_test.h"
#include "gt_wire.h"

static void test_exit_status(void) {
  GT_CHECK(gt_exit_status(GT_OK) == 0, "GT_OK");
  GT_CHECK(gt_exit_status(GT_EINVAL) == 2, "GT_EINVAL: invalid input");
  GT_CHECK(gt_exit_status(GT_ENOMEM) == 3, "GT_ENOMEM: out of memory");
  GT_CHECK(gt_exit_status(GT_ESYS) == 1, "GT_ESYS: failure");
  GT_CHECK(gt_exit_status(GT_ESHORT) == 1 && gt_exit_status(GT_EFULL) == 1 &&
               gt_exit_status(GT_ESTATE) == 1 && gt_exit_status(-99) == 1,
           "the other codes: failure");
}

static gt_array_config config(int transport, unsigned n) {
  gt_array_config c;
  memset(&c, 0, sizeof c);
  c.transport = transport;
  c.dims[0] = c.dims[1] = (uint8_t)n;
  c.dims[2] = 1;
  c.node_ram = GT_NODE_RAM_DEFAULT;
  c.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  c.max_depth = GT_MAX_DEPTH_DEFAULT;
  return c;
}

/* IDENTIFY_REQ to every node, run until each answered; the link mask of
 * each answer must be its place's in the array. NULL or what is wrong. */
static const char *identify_all(gt_array *a) {
  unsigned n = gt_array_node_count(a);
  uint8_t req[GT_HM_REQUEST_BYTES], m[256];
  unsigned answered = 0;
  if (gt_hm_request_encode(GT_H_IDENTIFY_REQ, req, sizeof req) != GT_HM_REQUEST_BYTES)
    return "IDENTIFY_REQ cannot be encoded";
  for (unsigned id = 0; id < n; id++)
    if (gt_array_host_send(a, id, req, sizeof req) != GT_OK)
      return gt_test_fmt("host_send to node %u refused", id);
  for (int k = 0; k < 20000 && answered < n; k++) {
    gt_array_run(a, 1);
    char err[256];
    if (gt_array_failed(a, err, sizeof err))
      return gt_test_fmt("the array failed: %s", err);
    for (unsigned id = 0; id < n; id++) {
      int len = gt_array_host_recv(a, id, m, sizeof m);
      if (len == 0)
        continue;
      gt_hm_identify idn;
      if (gt_hm_identify_decode(m, (size_t)len, &idn) != GT_OK)
        return gt_test_fmt("node %u answered %d bytes of type 0x%02x", id, len, m[0]);
      uint8_t c[3];
      unsigned want = 0;
      gt_array_node_cell(a, id, c);
      for (int l = 0; l < 6; l++) {
        int v = c[l / 2] + (l & 1 ? 1 : -1);
        if (v >= 0 && v < a->dims[l / 2])
          want |= 1u << l;
      }
      if (idn.link_mask != want || gt_array_node_id(a, c) != id)
        return gt_test_fmt("node %u: links 0x%02x, its place has 0x%02x", id, idn.link_mask, want);
      answered++;
    }
  }
  return answered == n ? NULL : gt_test_fmt("%u of %u nodes answered", answered, n);
}

static void test_sim_backend(void) {
  gt_array_config c = config(GT_TRANSPORT_SIM, 3);
  gt_array *a;
  char err[256];
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_OK, "open: %s", err);
  const char *why = identify_all(a);
  uint8_t req = GT_H_STATUS_REQ, buf[8];
  uint32_t per[6] = {1, 1, 1, 1, 1, 1};
  gt_hl_stats ls;
  uint64_t delayed = 9, rounds = 9;
  gt_array_schedule_stats(a, &delayed, &rounds);
  int ok = gt_array_node_count(a) == 9 && gt_array_stall_is_exact(a) &&
           !gt_array_failed(a, err, sizeof err) && !gt_array_line_stats(a, 0, &ls) &&
           !gt_array_line_name(a, 0) && gt_array_mailbox_into(a, 4, per) == 0 && per[5] == 0 &&
           delayed == 0 && rounds == 0;
  int bad_id = gt_array_host_send(a, 9, &req, 1) == GT_EINVAL &&
               gt_array_host_recv(a, 9, buf, sizeof buf) == GT_EINVAL;
  gt_array_destroy(a);
  GT_CHECK(!why, "%s", why);
  GT_CHECK(ok, "the in-process array's answers");
  GT_CHECK(bad_id, "a node id outside the array is GT_EINVAL");
}

static const char *node_program(void) {
  static char path[512];
  const char *b = getenv("GT_BUILD");
  snprintf(path, sizeof path, "%s/gridtrace-node", b ? b : "build");
  return path;
}

/* Node processes: the backplane's pipes ended by the host-line backend. */
static void test_procs_backend(void) {
  gt_array_config c = config(GT_TRANSPORT_PROCS, 2);
  const char *argv[] = {node_program(), NULL};
  c.node_argv = argv;
  gt_array *a;
  char err[256];
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_OK, "open: %s", err);
  const char *why = identify_all(a);
  gt_hl_stats ls;
  int lines = gt_array_line_stats(a, 3, &ls) && ls.bytes_in > 0 && ls.bytes_out > 0;
  int fast = gt_array_line_name(a, 3) == NULL && !gt_array_stall_is_exact(a);
  gt_array_destroy(a);
  GT_CHECK(!why, "%s", why);
  GT_CHECK(lines, "host-line counters of node 3");
  GT_CHECK(fast, "pipes: no line name, no exact stall");
}

static void test_open_errors(void) {
  char err[256];
  gt_array *a = (gt_array *)&err;
  gt_array_config c = config(GT_TRANSPORT_SIM, 2);
  c.node_ram = GT_IMAGE_RESERVE + 8192;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_EINVAL && a == NULL &&
               strstr(err, "--node-ram"),
           "too little --node-ram: %s", err);
  c = config(GT_TRANSPORT_PROCS, 2);
  c.schedule = 1;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_EINVAL && strstr(err, "--schedule"),
           "a random schedule for node processes: %s", err);
  const char *argv[] = {"/nonexistent/gridtrace-node", NULL};
  c = config(GT_TRANSPORT_PROCS, 2);
  c.node_argv = argv;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_ESYS &&
               strstr(err, "cannot run the node program /nonexistent/gridtrace-node"),
           "a node program that is not there: %s", err);
  c.transport = 17;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_EINVAL, "no such transport");
}

/* ---- host lines: a fake set whose far end never answers ---- */

typedef struct {
  gt_line_ops ops;
  int closed;
  int poll_fails;
  size_t written;
} fake_lines;

static int fk_write(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  (void)line;
  (void)bytes;
  ((fake_lines *)ctx)->written += n;
  return 0;
}

static int fk_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  (void)timeout_ms;
  (void)deliver;
  (void)dctx;
  return ((fake_lines *)ctx)->poll_fails ? -1 : 0;
}

static const char *fk_name(void *ctx, unsigned line) {
  (void)ctx;
  return line == 0 ? "fake0" : "fake1";
}

static const char *fk_error(void *ctx) {
  (void)ctx;
  return "fake: the line broke";
}

static void fk_close(void *ctx) {
  ((fake_lines *)ctx)->closed++;
}

static fake_lines fake(unsigned n) {
  fake_lines f;
  memset(&f, 0, sizeof f);
  f.ops.nlines = n;
  f.ops.write = fk_write;
  f.ops.poll = fk_poll;
  f.ops.name = fk_name;
  f.ops.error = fk_error;
  f.ops.close = fk_close;
  f.ops.rto_ms = 1000;
  return f;
}

static void test_lines_backend(void) {
  char err[256];
  gt_array *a;
  /* one line for an array of four: refused, and the lines closed */
  fake_lines f = fake(1);
  f.ops.ctx = &f;
  gt_array_config c = config(GT_TRANSPORT_LINES, 2);
  c.lines = &f.ops;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_EINVAL && f.closed == 1 &&
               strstr(err, "1 host lines for an array of 4 nodes"),
           "wrong number of lines: %s (closed %d)", err, f.closed);

  /* a node that never acknowledges: named after the line timeout */
  f = fake(1);
  f.ops.ctx = &f;
  c = config(GT_TRANSPORT_LINES, 1);
  c.lines = &f.ops;
  c.line_timeout_ms = 1;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_OK, "open: %s", err);
  uint8_t req = GT_H_IDENTIFY_REQ;
  int sent = gt_array_host_send(a, 0, &req, 1) == GT_OK;
  int failed = 0;
  for (int k = 0; k < 200 && !failed; k++) {
    struct timespec ts = {0, 1000000};
    nanosleep(&ts, NULL);
    gt_array_run(a, 1);
    failed = gt_array_failed(a, err, sizeof err);
  }
  int named = gt_array_line_name(a, 0) && !strcmp(gt_array_line_name(a, 0), "fake0") &&
              gt_array_mailbox_peak(a, 0) == 0 && !gt_array_stall_is_exact(a) && f.written > 0;
  gt_array_destroy(a);
  GT_CHECK(failed && strstr(err, "node 0 (x=0 y=0 z=0, on fake0): stopped answering on its host "
                                 "line: no acknowledgement for "),
           "silent node: %s", failed ? err : "not failed");
  GT_CHECK(sent && named && f.closed == 1, "line name, no mailbox peak, closed once");

  /* a line that breaks: its error is the array's */
  f = fake(1);
  f.ops.ctx = &f;
  f.poll_fails = 1;
  c.line_timeout_ms = 0;
  c.lines = &f.ops;
  GT_CHECK(gt_array_open(&c, &a, err, sizeof err) == GT_OK, "open: %s", err);
  gt_array_run(a, 1);
  failed = gt_array_failed(a, err, sizeof err);
  uint64_t after = gt_array_run(a, 1);
  gt_array_destroy(a);
  GT_CHECK(failed && !strcmp(err, "fake: the line broke") && after == 0, "broken line: %s", err);
}

int main(void) {
  GT_RUN(test_exit_status);
  GT_RUN(test_sim_backend);
  GT_RUN(test_procs_backend);
  GT_RUN(test_open_errors);
  GT_RUN(test_lines_backend);
  GT_TEST_EXIT();
}
