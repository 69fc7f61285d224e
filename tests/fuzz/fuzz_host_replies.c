/*
 * fuzz_host_replies.c - the host's parsing of what nodes answer
 * (host/gt_render.c: IDENTIFY after RESET, STATUS in the status waves,
 * COUNTERS, PIXELS and PIXELS_END in the read-back, ERROR and anything
 * unexpected). The parsing is static inside gt_render, so the harness
 * drives a whole render of a one-sphere scene on a 1x1 array over a host
 * line (GT_TRANSPORT_LINES, as a serial port would be) whose far end is a
 * fake node: a responder gt_hl that answers each host message with
 * replies taken from the input.
 *
 * Input: reply records, each a u16 big-endian header and that many bytes:
 * bits 13-0 the length, bit 15 set: sent right after the record before it
 * (the rest of a PIXELS read-back), clear: sent once the next host message
 * has arrived. Length 0 is silence (the answer of the set-up messages). A
 * render trace's node-0.from, paired with its node-0.to, converts to this
 * form (tests/fuzz/make_seeds.py). When the records run out the fake line
 * reports an error, which ends the render.
 *
 * The render must end with GT_OK or one of the GT_E* codes gt_render
 * documents (GT_EFAIL, GT_EINVAL, GT_ENOMEM) and, unless it succeeded, a
 * message; a sanitizer build sees any read or write out of bounds.
 */
#include <string.h>
#include <unistd.h>
#include "fuzz_util.h"
#include "gt_config.h"
#include "gt_hostlink.h"
#include "gt_render.h"
#include "gt_array_open.h"
#include "nff.h"

/* make_seeds.py renders this same scene for the seed traces */
static const char scene_nff[] = "v\n"
                                "from 0 0 -5\n"
                                "at 0 0 0\n"
                                "up 0 1 0\n"
                                "angle 40\n"
                                "hither 0\n"
                                "resolution 8 8\n"
                                "b 0.1 0.1 0.2\n"
                                "l 2 3 -4\n"
                                "f 0.9 0.3 0.2 0.8 0.2 10 0 1\n"
                                "s 0 0 0 1\n";
#define IMG 8

#define QMAX 256

typedef struct {
  fuzz_in in;
  gt_hl hl;
  uint8_t rx[4096], tx[1u << 14];
  uint8_t out[1u << 16]; /* bytes the fake node wrote, not yet delivered */
  size_t outlen;
  const uint8_t *q[QMAX]; /* replies waiting to go: pointers into the input */
  size_t qlen[QMAX];
  unsigned qhead, qtail;
  uint32_t now;
  unsigned idle;
} fake_node;

static fake_node fk;

static void node_write(void *ctx, const uint8_t *b, size_t n) {
  fake_node *f = ctx;
  if (f->outlen + n > sizeof f->out)
    return; /* lost on the line: the link layer sends it again */
  memcpy(f->out + f->outlen, b, n);
  f->outlen += n;
}

/* Queue the next record and the ones chained to it. */
static void next_replies(fake_node *f) {
  int first = 1;
  while (f->in.n >= 2) {
    uint16_t h = (uint16_t)(f->in.p[0] << 8 | f->in.p[1]);
    if (!first && !(h & 0x8000u))
      break;
    fuzz_u16(&f->in);
    first = 0;
    size_t n;
    const uint8_t *b = fuzz_bytes(&f->in, h & 0x3FFFu, &n);
    if (n && f->qtail - f->qhead < QMAX) {
      f->q[f->qtail % QMAX] = b;
      f->qlen[f->qtail % QMAX] = n;
      f->qtail++;
    }
  }
}

static int fl_write(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  fake_node *f = ctx;
  (void)line;
  gt_hl_feed(&f->hl, bytes, n, f->now);
  return 0;
}

static int fl_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  fake_node *f = ctx;
  (void)timeout_ms;
  f->now += 5;
  gt_hl_poll(&f->hl, f->now);
  if (gt_hl_peek(&f->hl) != 0) {
    gt_hl_take(&f->hl);
    next_replies(f);
  }
  while (f->qhead != f->qtail && gt_hl_can_send(&f->hl)) {
    unsigned i = f->qhead++ % QMAX;
    gt_hl_send(&f->hl, f->q[i], f->qlen[i], f->now);
  }
  if (f->outlen) {
    size_t n = f->outlen;
    f->outlen = 0;
    f->idle = 0;
    deliver(dctx, 0, f->out, n);
    return 1;
  }
  /* nothing to say for a while, and no more replies: end the render
   * (a real host would wait for its line timeout) */
  if (++f->idle > 4 && f->in.n < 2)
    return -1;
  if (f->idle > 64)
    return -1;
  return 0;
}

/* NULL: the host then does not pace its status waves as it does for a
 * slow line, which would cost a tenth of a second per wave */
static const char *fl_name(void *ctx, unsigned line) {
  (void)ctx;
  (void)line;
  return NULL;
}

static const char *fl_error(void *ctx) {
  (void)ctx;
  return "fuzz: the fake node has no more replies";
}

static void fl_close(void *ctx) {
  (void)ctx;
}

static const gt_nff_scene *scene(void) {
  static gt_nff_scene s;
  static int loaded;
  if (!loaded) {
    char path[] = "/tmp/gtfuzz-scene-XXXXXX", err[256];
    int fd = mkstemp(path);
    FUZZ_CHECK(fd >= 0);
    FUZZ_CHECK(write(fd, scene_nff, sizeof scene_nff - 1) == (ssize_t)(sizeof scene_nff - 1));
    close(fd);
    FUZZ_CHECK(gt_nff_load(path, &s, err, sizeof err) == 0);
    unlink(path);
    loaded = 1;
  }
  return &s;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  memset(&fk.in, 0, sizeof fk.in);
  fk.in.p = data;
  fk.in.n = size;
  fk.outlen = 0;
  fk.qhead = fk.qtail = 0;
  fk.now = 0;
  fk.idle = 0;
  gt_hl_init(&fk.hl, GT_HL_RESPONDER, fk.rx, sizeof fk.rx, fk.tx, sizeof fk.tx, 50, node_write,
             &fk);
  static gt_line_ops ops;
  ops.nlines = 1;
  ops.write = fl_write;
  ops.poll = fl_poll;
  ops.name = fl_name;
  ops.error = fl_error;
  ops.close = fl_close;
  ops.ctx = &fk;
  ops.rto_ms = 50;

  gt_render_opts o;
  memset(&o, 0, sizeof o);
  o.dims[0] = o.dims[1] = o.dims[2] = 1;
  o.width = o.height = IMG;
  o.node_ram = GT_NODE_RAM_DEFAULT;
  o.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  o.max_depth = GT_MAX_DEPTH_DEFAULT;
  o.ambient = 0.1;
  o.transport = GT_TRANSPORT_LINES;
  o.lines = &ops;
  gt_render_result res;
  char err[1024];
  err[0] = 0;
  int rc = gt_render(scene(), "fuzz.nff", &o, &res, err, sizeof err);
  /* FUZZ_DEBUG=1: how each input ended, for checking that seeds get far */
  if (getenv("FUZZ_DEBUG"))
    fprintf(stderr, "render: code %d%s%s\n", rc, err[0] ? ": " : "", err);
  FUZZ_CHECK(rc == GT_OK || rc == GT_EFAIL || rc == GT_EINVAL || rc == GT_ENOMEM);
  FUZZ_CHECK(memchr(err, 0, sizeof err) != NULL);
  if (rc == GT_OK)
    FUZZ_CHECK(res.frame_complete == 1 && res.rgb != NULL && res.nodes == 1);
  else
    FUZZ_CHECK(err[0] != '\0');
  gt_render_result_free(&res);
  return 0;
}
