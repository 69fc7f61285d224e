/*
 * gt_cmd_array.c - `gridtrace array` (an emulated board array whose host
 * lines are pseudo-terminals) and `gridtrace nodes` (what answers on each
 * serial port).
 *
 * The array server runs one node process per board (the native node
 * program, or with --qemu the 68000 image under qemu-m68k-static) on the
 * backplane of sim/gt_procs.c, which carries the neighbour links with
 * their 4 KB mailboxes. Each node's host line, a byte line of the
 * backplane's (gt_procs_lines), does not end in this process: it is
 * passed byte for byte to the master side of a pty; a client
 * (`gridtrace render --transport serial`, pyserial, a terminal program)
 * opens the slave side as it would a serial port. --fault-rate corrupts
 * and drops bytes on those lines, both ways, from a seeded generator.
 */
#define _XOPEN_SOURCE 600
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>
#include "gt_args.h"
#include "gt_cli.h"
#include "gt_commands.h"
#include "gt_config.h"
#include "gt_errors.h"
#include "gt_frame.h"
#include "gt_clock.h"
#include "gt_hostmsg.h"
#include "gt_lines.h"
#include "gt_procs.h"
#include "gt_remote.h"
#include "gt_render.h"
#include "gt_random.h"
#include "gt_wire.h"

/* "NxN" or "NxNxN": square or cubic */
static int parse_shape(const char *s, uint8_t dims[3]) {
  unsigned long v[3] = {1, 1, 1};
  int k = gt_arg_dims(s, 255, v);
  if (k < 0 || v[0] != v[1] || (k == 3 && v[2] != v[0]))
    return -1;
  for (int a = 0; a < 3; a++)
    dims[a] = (uint8_t)v[a];
  return 0;
}

/* ---------------- faults: splitmix64 (gt_random.h), one stream per line and direction */

typedef struct {
  uint64_t state;
  uint64_t bytes, flipped, dropped;
} fault_stream;

/* Copy n bytes to out, corrupting or dropping each with probability p
 * (half flip one bit, half vanish); returns the bytes kept. */
static size_t apply_faults(fault_stream *f, double p, const uint8_t *in, size_t n, uint8_t *out) {
  size_t k = 0;
  uint64_t threshold = p >= 1.0 ? UINT64_MAX : (uint64_t)(p * 18446744073709551616.0);
  for (size_t i = 0; i < n; i++) {
    f->bytes++;
    uint64_t r = gt_splitmix64(&f->state);
    if (p > 0 && r < threshold) {
      uint64_t what = gt_splitmix64(&f->state);
      if (what & 1) {
        f->dropped++;
        continue;
      }
      f->flipped++;
      out[k++] = (uint8_t)(in[i] ^ (1u << ((what >> 1) & 7u)));
      continue;
    }
    out[k++] = in[i];
  }
  return k;
}

/* ---------------- the array server */

typedef struct {
  gt_line_ops *lines; /* the nodes' host lines, from the backplane */
  unsigned n;
  int *master, *slave;
  char (*path)[64];
  fault_stream *to_host, *to_node;
  double fault_rate;
  uint64_t *overrun; /* bytes for a client that was not reading */
} server;

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig) {
  (void)sig;
  stop_requested = 1;
}

/* bytes a node wrote on its host line: on to its pty */
static void node_bytes(void *ctx, unsigned id, const uint8_t *bytes, size_t n) {
  server *s = ctx;
  uint8_t buf[GT_FRAME_PAYLOAD_MAX];
  size_t k = apply_faults(&s->to_host[id], s->fault_rate, bytes, n, buf);
  size_t off = 0;
  while (off < k) {
    ssize_t w = write(s->master[id], buf + off, k - off);
    if (w > 0) {
      off += (size_t)w;
      continue;
    }
    if (w < 0 && errno == EINTR)
      continue;
    /* the pty is full: nobody reads the line. A UART would overrun and
     * lose the bytes too; the link layer sends them again. */
    s->overrun[id] += k - off;
    break;
  }
}

/* a pty has bytes from the client: on to the node */
static void pty_ready(void *ctx, unsigned id) {
  server *s = ctx;
  uint8_t buf[4096], out[4096];
  ssize_t got = read(s->master[id], buf, sizeof buf);
  if (got <= 0)
    return;
  size_t k = apply_faults(&s->to_node[id], s->fault_rate, buf, (size_t)got, out);
  if (k)
    s->lines->write(s->lines->ctx, id, out, k);
}

static int make_pty(server *s, unsigned id, char *err, size_t errcap) {
  int m = posix_openpt(O_RDWR | O_NOCTTY);
  if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
    snprintf(err, errcap, "cannot create a pseudo-terminal: %s", strerror(errno));
    if (m >= 0)
      close(m);
    return -1;
  }
  const char *name = ptsname(m);
  if (!name || strlen(name) >= sizeof s->path[id]) {
    snprintf(err, errcap, "pseudo-terminal without a usable name");
    close(m);
    return -1;
  }
  strcpy(s->path[id], name);
  /* Hold the slave open ourselves: then a client that closes and reopens
   * the port does not make the master read fail, and the line starts in
   * raw mode for clients that do not set it (our client sets it anyway). */
  int sl = open(name, O_RDWR | O_NOCTTY);
  struct termios t;
  if (sl < 0 || tcgetattr(sl, &t) != 0) {
    snprintf(err, errcap, "cannot open %s: %s", name, strerror(errno));
    close(m);
    if (sl >= 0)
      close(sl);
    return -1;
  }
  cfmakeraw(&t);
  tcsetattr(sl, TCSANOW, &t);
  fcntl(m, F_SETFL, O_NONBLOCK);
  s->master[id] = m;
  s->slave[id] = sl;
  return 0;
}

/* ---------------- gridtrace array: the command line */

typedef struct {
  uint8_t dims[3];
  const char *transport;
  int qemu;
  unsigned long node_ram, mailbox, depth, seed;
  double fault_rate;
} array_args;

static int take_array_option(gt_cli *c, int key, void *ctx) {
  array_args *a = ctx;
  const char *v = c->value ? c->value : "";
  char *end;
  switch (key) {
  case GT_CLI_OPERAND:
    return gt_cli_error(c->cmd, "unexpected argument '%s'", v);
  case GT_OPT_ARRAY:
    if (parse_shape(c->value, a->dims) < 0)
      return gt_cli_error(c->cmd, "--array '%s': expected NxN or NxNxN, each 1..255", v);
    return 0;
  case GT_OPT_TRANSPORT:
    if (strcmp(v, "pty"))
      return gt_cli_error(c->cmd, "--transport '%s': only pty (pseudo-terminals) is served", v);
    a->transport = v;
    return 0;
  case GT_OPT_QEMU:
    a->qemu = 1;
    return 0;
  case GT_OPT_FAULT_RATE:
    a->fault_rate = *v ? strtod(v, &end) : -1;
    if (!*v || *end || !isfinite(a->fault_rate) || a->fault_rate < 0 || a->fault_rate > 0.5)
      return gt_cli_error(c->cmd, "--fault-rate '%s': expected a probability 0..0.5 per byte", v);
    return 0;
  case GT_OPT_SEED:
    if (gt_arg_uint(c->value, 0, ULONG_MAX, &a->seed) < 0)
      return gt_cli_error(c->cmd, "--seed '%s': expected a non-negative integer", v);
    return 0;
  case GT_OPT_NODE_RAM:
    if (gt_arg_uint(c->value, GT_IMAGE_RESERVE + 8192u, GT_NODE_RAM_DEFAULT, &a->node_ram) < 0)
      return gt_cli_error(c->cmd, "--node-ram '%s': expected bytes, up to the 131072 of a board",
                          v);
    return 0;
  case GT_OPT_MAILBOX:
    if (gt_arg_uint(c->value, 256, GT_MAILBOX_BYTES_DEFAULT, &a->mailbox) < 0)
      return gt_cli_error(c->cmd, "--mailbox '%s': expected a byte count 256..4096", v);
    return 0;
  default: /* GT_OPT_MAX_DEPTH */
    if (gt_arg_uint(c->value, 1, GT_MAX_DEPTH, &a->depth) < 0)
      return gt_cli_error(c->cmd, "--max-depth '%s': expected 1..15", v);
    return 0;
  }
}

static int parse_array_args(int argc, char **argv, array_args *a) {
  memset(a, 0, sizeof *a);
  a->node_ram = GT_NODE_RAM_DEFAULT;
  a->mailbox = GT_MAILBOX_BYTES_DEFAULT;
  a->depth = GT_MAX_DEPTH_DEFAULT;
  a->seed = 1;
  int rc = gt_cli_parse(&gt_cli_array, argc, argv, take_array_option, a);
  if (rc != GT_CLI_RUN)
    return rc;
  if (!a->dims[0])
    return gt_cli_error(&gt_cli_array, "needs --array NxN");
  if (!a->transport)
    return gt_cli_error(&gt_cli_array, "needs --transport pty");
  return GT_CLI_RUN;
}

/* ---------------- gridtrace array: serving */

/* The per-line tables of n lines, no pty open yet. */
static int server_alloc(server *s, unsigned n, double fault_rate) {
  memset(s, 0, sizeof *s);
  s->n = n;
  s->fault_rate = fault_rate;
  s->master = calloc(s->n, sizeof *s->master);
  s->slave = calloc(s->n, sizeof *s->slave);
  s->path = calloc(s->n, sizeof *s->path);
  s->to_host = calloc(s->n, sizeof *s->to_host);
  s->to_node = calloc(s->n, sizeof *s->to_node);
  s->overrun = calloc(s->n, sizeof *s->overrun);
  /* no pty open: server_free closes only what is >= 0 */
  for (unsigned id = 0; s->master && s->slave && id < s->n; id++)
    s->master[id] = s->slave[id] = -1;
  if (!s->master || !s->slave || !s->path || !s->to_host || !s->to_node || !s->overrun)
    return GT_ENOMEM;
  return GT_OK;
}

static void server_free(server *s) {
  if (s->lines)
    s->lines->close(s->lines->ctx);
  for (unsigned id = 0; s->master && s->slave && id < s->n; id++) {
    if (s->master[id] >= 0)
      close(s->master[id]);
    if (s->slave[id] >= 0)
      close(s->slave[id]);
  }
  free(s->master);
  free(s->slave);
  free(s->path);
  free(s->to_host);
  free(s->to_node);
  free(s->overrun);
}

/* A pty per line, and the fault streams of both directions from seed. */
static int open_ptys(server *s, unsigned long seed, char *err, size_t errcap) {
  for (unsigned id = 0; id < s->n; id++) {
    uint64_t st = (uint64_t)seed * 0x100000001B3ull + id;
    s->to_host[id].state = gt_splitmix64(&st);
    s->to_node[id].state = gt_splitmix64(&st);
    if (make_pty(s, id, err, errcap) < 0)
      return GT_EFAIL;
  }
  return GT_OK;
}

static void stop_on_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
}

/* The ptys' paths on stdout, one a line in node-id order (what a client
 * reads), then run until a signal or a failure. */
static int serve(server *s, const array_args *a) {
  stop_on_signals();
  for (unsigned id = 0; id < s->n; id++)
    printf("%s\n", s->path[id]);
  fflush(stdout);
  fprintf(stderr,
          "gridtrace array: %ux%u%s%s array of %s nodes serving on %u pseudo-terminals"
          "%s (Ctrl-C or SIGTERM stops it)\n",
          a->dims[0], a->dims[1], a->dims[2] > 1 ? "x" : "", a->dims[2] > 1 ? "3" : "",
          a->qemu ? "68000 (qemu-m68k)" : "native", s->n, a->fault_rate > 0 ? " with faults" : "");
  int failed = 0;
  /* the nodes' host-line bytes go to their ptys (node_bytes); what the
   * clients write comes in through the watched masters (pty_ready) */
  while (!stop_requested && !failed)
    failed = s->lines->poll(s->lines->ctx, 5, node_bytes, s) < 0;
  if (failed) {
    fprintf(stderr, "gridtrace array: %s\n", s->lines->error(s->lines->ctx));
    return GT_EFAIL;
  }
  return GT_OK;
}

static void report_line_traffic(const server *s) {
  uint64_t bytes = 0, flips = 0, drops = 0, over = 0;
  for (unsigned id = 0; id < s->n; id++) {
    bytes += s->to_host[id].bytes + s->to_node[id].bytes;
    flips += s->to_host[id].flipped + s->to_node[id].flipped;
    drops += s->to_host[id].dropped + s->to_node[id].dropped;
    over += s->overrun[id];
  }
  fprintf(stderr,
          "gridtrace array: stopped; %llu host-line bytes carried, %llu corrupted, %llu "
          "dropped by --fault-rate, %llu lost to a client not reading\n",
          (unsigned long long)bytes, (unsigned long long)flips, (unsigned long long)drops,
          (unsigned long long)over);
}

int gt_cmd_array(int argc, char **argv) {
  array_args a;
  int rc = parse_array_args(argc, argv, &a);
  if (rc != GT_CLI_RUN)
    return rc;
  char prog[PATH_MAX], err[1024];
  const char *node_argv[8] = {NULL};
  rc = gt_node_program(a.qemu ? "qemu" : "native", prog, sizeof prog, node_argv, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace array: %s\n", err);
    return gt_exit_status(rc);
  }
  server s;
  rc = server_alloc(&s, (unsigned)a.dims[0] * a.dims[1] * a.dims[2], a.fault_rate);
  if (rc != GT_OK)
    snprintf(err, sizeof err, "out of memory");
  else
    rc = open_ptys(&s, a.seed, err, sizeof err);
  if (rc == GT_OK) {
    gt_procs *b;
    rc = gt_procs_create(a.dims, node_argv, (uint32_t)a.node_ram, (uint32_t)a.mailbox,
                         (unsigned)a.depth, &b, err, sizeof err);
    if (rc == GT_OK) {
      s.lines = gt_procs_lines(b); /* closing the lines ends the backplane */
      if (gt_procs_watch(b, s.master, s.n, pty_ready, &s) != GT_OK) {
        snprintf(err, sizeof err, "out of memory");
        rc = GT_ENOMEM;
      }
    }
  }
  if (rc != GT_OK)
    fprintf(stderr, "gridtrace array: %s\n", err);
  else if ((rc = serve(&s, &a)) == GT_OK)
    report_line_traffic(&s);
  server_free(&s);
  return gt_exit_status(rc);
}

/* ---------------- gridtrace nodes */

static const char *cpu_name(unsigned c) {
  return c == GT_CPU_M68000 ? "68000" : c == GT_CPU_HOST ? "host" : "?";
}

typedef struct {
  const char *ports;
  unsigned long baud, timeout_ms;
} nodes_args;

static int take_nodes_option(gt_cli *c, int key, void *ctx) {
  nodes_args *a = ctx;
  const char *v = c->value ? c->value : "";
  char *end;
  double t;
  switch (key) {
  case GT_CLI_OPERAND:
    return gt_cli_error(c->cmd, "unexpected argument '%s'", v);
  case GT_OPT_PORT:
    if (!*v)
      return gt_cli_error(c->cmd, "--port needs P0,P1,...");
    a->ports = v;
    return 0;
  case GT_OPT_BAUD:
    if (gt_arg_uint(c->value, 1, 4000000, &a->baud) < 0 || !gt_lines_baud_ok(a->baud))
      return gt_cli_error(c->cmd, "--baud '%s': expected a serial rate such as 115200", v);
    return 0;
  default: /* GT_OPT_TIMEOUT */
    t = *v ? strtod(v, &end) : -1;
    if (!*v || *end || !isfinite(t) || t <= 0 || t > 600)
      return gt_cli_error(c->cmd, "--timeout '%s': expected seconds, 0..600", v);
    a->timeout_ms = (unsigned long)(t * 1000);
    return 0;
  }
}

/* What each node answered: got[i] bit 0 its IDENTIFY, bit 1 its LINK. */
typedef struct {
  gt_hm_identify *ident;
  gt_hm_link *link;
  uint8_t *got;
  unsigned answered; /* nodes with both */
} node_answers;

/* IDENTIFY_REQ and LINK_REQ to each of the n nodes. */
static void ask_nodes(gt_array *r, unsigned n) {
  uint8_t req[GT_HM_REQUEST_BYTES], lreq[GT_HM_REQUEST_BYTES];
  int req_len = gt_hm_request_encode(GT_H_IDENTIFY_REQ, req, sizeof req);
  int lreq_len = gt_hm_request_encode(GT_H_LINK_REQ, lreq, sizeof lreq);
  for (unsigned i = 0; i < n && req_len > 0 && lreq_len > 0; i++) {
    gt_array_host_send(r, i, req, (size_t)req_len);
    gt_array_host_send(r, i, lreq, (size_t)lreq_len);
  }
}

/* Run the lines until every node has answered both, timeout_ms has passed
 * or a line failed (1, with the message in err). */
static int collect_answers(gt_array *r, unsigned n, unsigned long timeout_ms, node_answers *ans,
                           char *err, size_t errcap) {
  uint32_t t0 = gt_now_ms();
  int failed = 0;
  uint8_t m[GT_FRAME_PAYLOAD_MAX];
  while (ans->answered < n && !failed && gt_now_ms() - t0 < timeout_ms) {
    gt_array_run(r, 1);
    failed = gt_array_failed(r, err, errcap);
    for (unsigned i = 0; i < n; i++) {
      int len;
      while ((len = gt_array_host_recv(r, i, m, sizeof m)) > 0) {
        if (gt_hm_identify_decode(m, (size_t)len, &ans->ident[i]) == GT_OK) {
          ans->got[i] |= 1;
        } else if (gt_hm_link_decode(m, (size_t)len, &ans->link[i]) == GT_OK) {
          ans->got[i] |= 2;
          if (ans->got[i] == 3)
            ans->answered++;
        }
      }
    }
  }
  return failed;
}

/* The table: one line per port, what its node said or that it did not. */
static void print_answers(gt_array *r, unsigned n, unsigned long timeout_ms,
                          const node_answers *ans) {
  printf("%-16s %-8s %-6s %-9s %-8s %-8s %-7s %-15s %-14s %s\n", "port", "cpu", "fw", "protocol",
         "ram", "arena", "mailbox", "links", "position", "line errors");
  for (unsigned i = 0; i < n; i++) {
    const char *name = gt_array_line_name(r, i);
    if (ans->got[i] != 3) {
      printf("%-16s no answer within %.1f s\n", name, timeout_ms / 1000.0);
      continue;
    }
    const gt_hm_identify *d = &ans->ident[i];
    const uint32_t *lv = ans->link[i].value;
    char links[32], pos[48] = "unconfigured", fw[16];
    gt_link_mask_names(d->link_mask, links, sizeof links);
    if (d->flags & GT_IDENTIFY_FLAG_CONFIGURED)
      snprintf(pos, sizeof pos, "node %u (%u,%u,%u)", d->id, d->cell[0], d->cell[1], d->cell[2]);
    snprintf(fw, sizeof fw, "%u.%u", d->fw_major, d->fw_minor);
    /* the node's own count of bad frames, bad headers, out-of-sequence */
    uint32_t errs =
        lv[GT_HM_LINK_BAD_FRAMES] + lv[GT_HM_LINK_BAD_HEADER] + lv[GT_HM_LINK_OUT_OF_SEQ];
    printf("%-16s %-8s %-6s %-9u %-8lu %-8lu %-7u %-15s %-14s %lu\n", name, cpu_name(d->cpu), fw,
           d->protocol, (unsigned long)d->node_ram, (unsigned long)d->arena, d->mailbox_bytes,
           links, pos, (unsigned long)errs);
  }
}

static void answers_free(node_answers *ans) {
  free(ans->ident);
  free(ans->link);
  free(ans->got);
}

int gt_cmd_nodes(int argc, char **argv) {
  nodes_args a = {NULL, 115200, 2000};
  int rc = gt_cli_parse(&gt_cli_nodes, argc, argv, take_nodes_option, &a);
  if (rc != GT_CLI_RUN)
    return rc;
  if (!a.ports)
    return gt_cli_error(&gt_cli_nodes, "needs --port P0,P1,...");
  char err[1024];
  gt_line_ops *lines;
  rc = gt_lines_open_serial(a.ports, a.baud, &lines, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace nodes: %s\n", err);
    return gt_exit_status(rc);
  }
  unsigned n = lines->nlines;
  gt_array *r;
  rc = gt_remote_open(lines, NULL, (uint32_t)a.timeout_ms + 60000u, &r, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace nodes: %s\n", err);
    return gt_exit_status(rc);
  }
  node_answers ans = {calloc(n, sizeof *ans.ident), calloc(n, sizeof *ans.link), calloc(n, 1), 0};
  if (!ans.ident || !ans.link || !ans.got) {
    fprintf(stderr, "gridtrace nodes: out of memory\n");
    gt_array_destroy(r);
    answers_free(&ans);
    return GT_EXIT_MEMORY;
  }
  ask_nodes(r, n);
  if (collect_answers(r, n, a.timeout_ms, &ans, err, sizeof err))
    fprintf(stderr, "gridtrace nodes: %s\n", err);
  print_answers(r, n, a.timeout_ms, &ans);
  gt_array_destroy(r);
  answers_free(&ans);
  return ans.answered == n ? GT_EXIT_OK : GT_EXIT_FAIL;
}
