/*
 * gt_procs.c - the backplane for node processes: every node runs as its
 * own process (build/gridtrace-node natively, or the 68000 image under
 * qemu-m68k-static -cpu m68000), speaking frames (protocol/gt_frame.h) on
 * its stdin and stdout. The backplane carries link packets to the
 * neighbour, passes RELEASE frames back to the sender, keeps its own
 * account of every mailbox (so a node that overfills one is caught and
 * named), and hands each node's host line out as a byte line
 * (gt_procs_lines): the host's end of the host-line protocol is not here
 * but in whoever polls those lines (host/gt_remote.c for a render, the
 * pseudo-terminals of `gridtrace array`).
 *
 * It never blocks on a write: output to each node is buffered and written
 * as the pipe accepts it, so node and backplane cannot wedge each other.
 */
#define _POSIX_C_SOURCE 200809L
#include "gt_procs.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "gt_array.h"
#include "gt_bytes.h"
#include "gt_config.h"
#include "gt_frame.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_route.h"
#include "gt_wire.h"

/* The host's retransmission timeout on a pipe: only lost bytes would need
 * it, and a pipe loses none, so it is long enough never to fire on a busy
 * machine. */
#define PIPE_RTO_MS 1000u
/* how long nodes get to exit after their input closes (see procs_destroy) */
#define PROC_EXIT_GRACE_MS 5000

struct gt_procs;

typedef struct {
  struct gt_procs *b;
  unsigned id;
  pid_t pid;
  int to_fd, from_fd;
  uint8_t *out;
  size_t out_len, out_cap;
  int exec_fd; /* until the node program runs: closed by exec, or its errno */
  gt_frame_decoder dec;
  uint8_t decbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  gt_mailbox_acct in[GT_LINKS]; /* the backplane's account of each mailbox into the node */
  uint8_t cell[3];
  int dead;
} proc_node;

struct gt_procs {
  gt_line_ops lines; /* the nodes' host lines (gt_procs_lines) */
  uint8_t dims[3];
  unsigned n;
  proc_node *nodes;
  struct pollfd *pf; /* 2 per node, then the watched descriptors */
  char err[512];
  int failed;
  uint64_t frames;
  gt_line_deliver_fn deliver; /* during a poll: where host-line bytes go */
  void *deliver_ctx;
  const int *watch_fds;
  unsigned nwatch;
  void (*watch_ready)(void *ctx, unsigned i);
  void *watch_ctx;
};

static int neighbour(const gt_procs *b, unsigned id, int link, unsigned *out) {
  uint8_t c[3];
  if (!gt_route_neighbour(b->dims, b->nodes[id].cell, link, c))
    return 0;
  *out = gt_route_id(b->dims, c);
  return 1;
}

static void fail(gt_procs *b, unsigned id, const char *what) {
  if (b->failed)
    return;
  b->failed = 1;
  proc_node *p = &b->nodes[id];
  snprintf(b->err, sizeof b->err, "node %u (x=%u y=%u z=%u): %s", id, p->cell[0], p->cell[1],
           p->cell[2], what);
}

static int queue_out(gt_procs *b, unsigned id, const uint8_t *payload, size_t n) {
  proc_node *p = &b->nodes[id];
  size_t need = GT_FRAME_ENCODED_MAX(n);
  if (gt_bytes_reserve(&p->out, &p->out_cap, p->out_len + need, 65536) != GT_OK) {
    fail(b, id, "out of memory buffering its input");
    return GT_ENOMEM;
  }
  int len = gt_frame_encode(payload, n, p->out + p->out_len, p->out_cap - p->out_len);
  if (len < 0) {
    fail(b, id, "frame too long");
    return GT_EINVAL;
  }
  p->out_len += (size_t)len;
  return GT_OK;
}

/* Host-line bytes for node id, in channel-6 frames. */
static int queue_host_bytes(gt_procs *b, unsigned id, const uint8_t *bytes, size_t n) {
  uint8_t f[GT_FRAME_PAYLOAD_MAX];
  while (n) {
    size_t k = n < GT_HOST_CHUNK_MAX ? n : GT_HOST_CHUNK_MAX;
    f[0] = GT_CHAN_HOST;
    f[1] = GT_FK_HOST_BYTES;
    memcpy(f + 2, bytes, k);
    int rc = queue_out(b, id, f, k + 2);
    if (rc < 0)
      return rc;
    bytes += k;
    n -= k;
  }
  return GT_OK;
}

/* A frame from node id. */
static void route(gt_procs *b, unsigned id, const uint8_t *f, int n) {
  proc_node *p = &b->nodes[id];
  b->frames++;
  unsigned chan = f[0], kind = f[1];
  if (chan == GT_CHAN_HOST) {
    if (kind == GT_FK_HOST_BYTES)
      b->deliver(b->deliver_ctx, id, f + 2, (size_t)n - 2);
    else
      fail(b, id, "sent a malformed host-link frame");
    return;
  }
  unsigned nb;
  char what[128];
  if (chan >= GT_LINKS || !neighbour(b, id, (int)chan, &nb)) {
    snprintf(what, sizeof what, "sent a frame on link %u, which has no neighbour", chan);
    fail(b, id, what);
    return;
  }
  int back = gt_route_opposite((int)chan); /* the same link seen from the neighbour */
  uint8_t g[GT_FRAME_PAYLOAD_MAX];
  memcpy(g, f, (size_t)n);
  g[0] = (uint8_t)back;
  if (kind == GT_FK_PACKET && n > (int)GT_FK_PACKET_HEADER) {
    unsigned len = (unsigned)n - GT_FK_PACKET_HEADER;
    if (f[3] > 1 || gt_mb_admit_as(&b->nodes[nb].in[back], f[2], len, f[3]) != GT_OK) {
      snprintf(what, sizeof what, "overfilled the 4 KB mailbox into node %u on link %u", nb, chan);
      fail(b, id, what);
      return;
    }
    queue_out(b, nb, g, (size_t)n);
  } else if (kind == GT_FK_RELEASE && n == 6) {
    /* id took a packet from its mailbox on link chan; nb filled it. A
     * release of room that holds no such packet is a broken rule, as an
     * overfilled mailbox is: passed on, it would wreck nb's accounting. */
    if (gt_mb_release(&p->in[chan], f[2], gt_get_u16(f + 4), f[3]) != GT_OK) {
      snprintf(what, sizeof what,
               "released room on link %u (class %u, %u bytes) that no packet of node %u held", chan,
               f[2], gt_get_u16(f + 4), nb);
      fail(b, id, what);
      return;
    }
    queue_out(b, nb, g, (size_t)n);
  } else {
    snprintf(what, sizeof what, "sent a malformed frame (kind %u, %d bytes)", kind, n);
    fail(b, id, what);
  }
}

/* ---------------- starting the node processes ---------------- */

/* What a node process can take: a board's memory and mailboxes, no more. */
static int check_config(const uint8_t dims[3], uint32_t node_ram, uint32_t mailbox, char *err,
                        size_t errcap) {
  int rc = gt_array_check_shape(dims, node_ram, err, errcap);
  if (rc != GT_OK)
    return rc;
  if (mailbox > GT_MAILBOX_BYTES_DEFAULT) {
    snprintf(err, errcap, "--mailbox %lu: node processes have %u-byte mailboxes at most",
             (unsigned long)mailbox, GT_MAILBOX_BYTES_DEFAULT);
    return GT_EINVAL;
  }
  if (node_ram > GT_NODE_RAM_DEFAULT) {
    /* a node process has a board's memory, no more: it cannot take the
     * budget and keep less, or the host would misreport what it had */
    snprintf(err, errcap, "--node-ram %lu: node processes have %u bytes at most (a board's memory)",
             (unsigned long)node_ram, GT_NODE_RAM_DEFAULT);
    return GT_EINVAL;
  }
  return GT_OK;
}

/* The backplane's side of node id before its process starts; its link
 * mask (the links that have a neighbour) in *mask. */
static void init_node(gt_procs *b, unsigned id, uint32_t mailbox, unsigned nclasses,
                      unsigned *mask) {
  proc_node *p = &b->nodes[id];
  gt_route_cell(b->dims, id, p->cell);
  p->b = b;
  p->id = id;
  gt_frame_decoder_init(&p->dec, p->decbuf, sizeof p->decbuf);
  *mask = gt_route_link_mask(b->dims, p->cell);
  for (int l = 0; l < GT_LINKS; l++)
    gt_mb_init(&p->in[l], mailbox, nclasses, NULL, GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER);
}

/* In the child: stdin and stdout on the pipes, nothing else open but the
 * pipe that reports a failed exec (closed by a successful one). */
static void exec_node(const char *const *args, int in, int out, int exec_fd) {
  dup2(in, 0);
  dup2(out, 1);
  for (int fd = 3; fd < 1024; fd++)
    if (fd != exec_fd)
      close(fd);
  execvp(args[0], (char *const *)args);
  int e = errno;
  ssize_t w = write(exec_fd, &e, sizeof e);
  (void)w;
  _exit(127);
}

/* Fork node id's process: argv_prefix, then its four arguments. */
static int start_node(gt_procs *b, unsigned id, const char *const *argv_prefix,
                      const char *const tail[4], char *err, size_t errcap) {
  proc_node *p = &b->nodes[id];
  const char *args[16];
  int k = 0;
  for (; argv_prefix[k] && k < 10; k++)
    args[k] = argv_prefix[k];
  for (int i = 0; i < 4; i++)
    args[k++] = tail[i];
  args[k] = NULL;
  int fds[6] = {-1, -1, -1, -1, -1, -1}, *in = fds, *out = fds + 2, *ex = fds + 4;
  if (pipe(in) || pipe(out) || pipe(ex)) {
    snprintf(err, errcap, "cannot create pipes: %s", strerror(errno));
    for (int i = 0; i < 6; i++)
      if (fds[i] >= 0)
        close(fds[i]);
    return GT_ESYS;
  }
  fcntl(ex[1], F_SETFD, FD_CLOEXEC);
  pid_t pid = fork();
  if (pid == 0)
    exec_node(args, in[0], out[1], ex[1]);
  close(in[0]);
  close(out[1]);
  close(ex[1]);
  if (pid < 0) {
    close(in[1]);
    close(out[0]);
    close(ex[0]);
    snprintf(err, errcap, "cannot start node %u: %s", id, strerror(errno));
    return GT_ESYS;
  }
  p->pid = pid;
  p->to_fd = in[1];
  p->from_fd = out[0];
  p->exec_fd = ex[0];
  fcntl(p->to_fd, F_SETFL, O_NONBLOCK);
  fcntl(p->from_fd, F_SETFL, O_NONBLOCK);
  return GT_OK;
}

/* Wait until every process runs its program (after all are forked, so
 * they start in parallel): a program that cannot be executed is a system
 * failure now, not a node that stops later. */
static int check_exec(gt_procs *b, const char *prog, char *err, size_t errcap) {
  int rc = GT_OK;
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    int e = 0;
    ssize_t got;
    do
      got = read(p->exec_fd, &e, sizeof e);
    while (got < 0 && errno == EINTR);
    close(p->exec_fd);
    p->exec_fd = -1;
    if (got == (ssize_t)sizeof e && rc == GT_OK) {
      snprintf(err, errcap, "cannot run the node program %s: %s", prog, strerror(e));
      rc = GT_ESYS;
    }
  }
  return rc;
}

static void procs_destroy(gt_procs *b);
static const gt_line_ops procs_lines;

int gt_procs_create(const uint8_t dims[3], const char *const *argv_prefix, uint32_t node_ram,
                    uint32_t mailbox, unsigned max_depth, gt_procs **out, char *err,
                    size_t errcap) {
  int rc = check_config(dims, node_ram, mailbox, err, errcap);
  if (rc != GT_OK)
    return rc;
  gt_procs *b = calloc(1, sizeof *b);
  unsigned n = (unsigned)dims[0] * dims[1] * dims[2];
  if (b) {
    b->nodes = calloc(n, sizeof *b->nodes);
    b->pf = calloc(2 * (size_t)n, sizeof *b->pf);
  }
  if (!b || !b->nodes || !b->pf) {
    if (b) {
      free(b->nodes);
      free(b->pf);
    }
    free(b);
    snprintf(err, errcap, "out of memory");
    return GT_ENOMEM;
  }
  b->lines = procs_lines;
  b->lines.nlines = n;
  b->lines.ctx = b;
  memcpy(b->dims, dims, 3);
  b->n = n;
  for (unsigned id = 0; id < n; id++)
    b->nodes[id].to_fd = b->nodes[id].from_fd = b->nodes[id].exec_fd = -1;
  signal(SIGPIPE, SIG_IGN);
  unsigned nclasses = gt_node_class_count(max_depth);
  char a_ram[16], a_mb[16], a_depth[8], a_mask[8];
  const char *const tail[4] = {a_ram, a_mb, a_depth, a_mask};
  snprintf(a_ram, sizeof a_ram, "%lu", (unsigned long)node_ram);
  snprintf(a_mb, sizeof a_mb, "%lu", (unsigned long)mailbox);
  snprintf(a_depth, sizeof a_depth, "%u", max_depth);
  for (unsigned id = 0; id < n && rc == GT_OK; id++) {
    unsigned mask;
    init_node(b, id, mailbox, nclasses, &mask);
    snprintf(a_mask, sizeof a_mask, "%u", mask);
    rc = start_node(b, id, argv_prefix, tail, err, errcap);
  }
  if (rc == GT_OK)
    rc = check_exec(b, argv_prefix[0], err, errcap);
  if (rc != GT_OK) {
    procs_destroy(b);
    return rc;
  }
  *out = b;
  return GT_OK;
}

static void procs_destroy(gt_procs *b) {
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    if (p->to_fd >= 0)
      close(p->to_fd); /* end of input: the node powers off */
    if (p->from_fd >= 0)
      close(p->from_fd);
    if (p->exec_fd >= 0)
      close(p->exec_fd);
  }
  /* A node exits when its input closes. They exit side by side, so one
   * deadline covers them all; it is long because a sanitizer build runs its
   * leak check at exit, and a node killed in the middle of that leaves a
   * half-written report. A stopped node (SIGSTOP) cannot exit and is killed
   * at once; one still running at the deadline is hung and is killed too
   * (SIGKILL: a stopped or hung node ignores anything gentler). */
  unsigned live = 0;
  for (unsigned id = 0; id < b->n; id++)
    live += b->nodes[id].pid > 0;
  for (int tick = 0; live && tick < PROC_EXIT_GRACE_MS / 2; tick++) {
    for (unsigned id = 0; id < b->n; id++) {
      proc_node *p = &b->nodes[id];
      int status;
      pid_t r = p->pid > 0 ? waitpid(p->pid, &status, WNOHANG | WUNTRACED) : 0;
      if (r == 0)
        continue;
      if (r > 0 && WIFSTOPPED(status)) {
        kill(p->pid, SIGKILL);
        waitpid(p->pid, NULL, 0);
      }
      p->pid = 0;
      live--;
    }
    if (live) {
      struct timespec ts = {0, 2000000};
      nanosleep(&ts, NULL);
    }
  }
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    if (p->pid > 0) {
      kill(p->pid, SIGKILL);
      waitpid(p->pid, NULL, 0);
    }
    free(p->out);
  }
  free(b->nodes);
  free(b->pf);
  free(b);
}

gt_line_ops *gt_procs_lines(gt_procs *b) {
  return &b->lines;
}

int gt_procs_watch(gt_procs *b, const int *fds, unsigned nfds, void (*ready)(void *, unsigned),
                   void *ctx) {
  struct pollfd *pf = realloc(b->pf, (2 * (size_t)b->n + nfds) * sizeof *pf);
  if (!pf)
    return GT_ENOMEM;
  b->pf = pf;
  b->watch_fds = fds;
  b->nwatch = nfds;
  b->watch_ready = ready;
  b->watch_ctx = ctx;
  return GT_OK;
}

/* ---------------- the host lines, and running the backplane ---------------- */

/* Write what each node's pipe will take now (never blocks). */
static void flush_all(gt_procs *b) {
  for (unsigned id = 0; id < b->n && !b->failed; id++) {
    proc_node *p = &b->nodes[id];
    if (!p->out_len || p->dead)
      continue;
    ssize_t w = write(p->to_fd, p->out, p->out_len);
    if (w > 0) {
      memmove(p->out, p->out + w, p->out_len - (size_t)w);
      p->out_len -= (size_t)w;
    } else if (w < 0 && errno != EAGAIN && errno != EINTR) {
      fail(b, id, "its input pipe broke");
    }
  }
}

/* Every node's output (and its input, while bytes wait for it), then the
 * watched descriptors: the number of entries of b->pf to poll. */
static unsigned fill_pollfds(gt_procs *b) {
  unsigned k = 0;
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    b->pf[k].fd = p->dead ? -1 : p->from_fd;
    b->pf[k].events = POLLIN;
    b->pf[k].revents = 0;
    k++;
    b->pf[k].fd = p->out_len ? p->to_fd : -1;
    b->pf[k].events = POLLOUT;
    b->pf[k].revents = 0;
    k++;
  }
  for (unsigned i = 0; i < b->nwatch; i++, k++) {
    b->pf[k].fd = b->watch_fds[i];
    b->pf[k].events = POLLIN;
    b->pf[k].revents = 0;
  }
  return k;
}

/* A node whose output ended has stopped: reap it and say how it ended. */
static void node_stopped(gt_procs *b, unsigned id) {
  proc_node *p = &b->nodes[id];
  int status = 0;
  char what[128];
  p->dead = 1;
  waitpid(p->pid, &status, 0);
  p->pid = 0;
  snprintf(what, sizeof what, "stopped (exit status %d%s)",
           WIFEXITED(status) ? WEXITSTATUS(status) : -1,
           WIFSIGNALED(status) ? ", killed by a signal" : "");
  fail(b, id, what);
}

/* Read what the nodes that poll marked have written, frame by frame. */
static void read_nodes(gt_procs *b) {
  for (unsigned id = 0; id < b->n && !b->failed; id++) {
    proc_node *p = &b->nodes[id];
    if (!(b->pf[2 * id].revents & (POLLIN | POLLHUP | POLLERR)))
      continue;
    uint8_t buf[4096];
    ssize_t got = read(p->from_fd, buf, sizeof buf);
    if (got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR)) {
      node_stopped(b, id);
      break;
    }
    for (ssize_t i = 0; i < got; i++) {
      int n = gt_frame_feed(&p->dec, buf[i]);
      if (n >= 2)
        route(b, id, p->dec.buf, n);
      else if (n < 0 || n == 1)
        fail(b, id, "sent a corrupted frame (CRC or framing)");
    }
  }
}

/* One round of the backplane: what waits goes out, then up to timeout_ms
 * for the nodes (the wait only paces the loop; it decides nothing), and
 * every frame that came is carried on. */
static int procs_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  gt_procs *b = ctx;
  uint64_t before = b->frames;
  b->deliver = deliver;
  b->deliver_ctx = dctx;
  flush_all(b); /* host-line bytes written since the last round */
  int ready = b->failed ? 0 : poll(b->pf, fill_pollfds(b), timeout_ms);
  if (ready < 0 && errno != EINTR) {
    snprintf(b->err, sizeof b->err, "poll: %s", strerror(errno));
    b->failed = 1;
  }
  if (ready > 0 && !b->failed) {
    for (unsigned i = 0; i < b->nwatch; i++)
      if (b->pf[2 * b->n + i].revents)
        b->watch_ready(b->watch_ctx, i);
    read_nodes(b);
    flush_all(b);
  }
  if (b->failed) /* a node or its pipe, or poll itself: the message says which */
    return GT_EFAIL;
  uint64_t moved = b->frames - before;
  /* a pipe that took bytes is progress too, though no frame came: the
   * caller waits again at once rather than handing back to the host */
  if (ready > 0 && moved == 0)
    moved = 1;
  return moved > INT_MAX ? INT_MAX : (int)moved;
}

static int procs_write(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  gt_procs *b = ctx;
  if (line >= b->n)
    return GT_EINVAL;
  if (b->failed)
    return GT_ESTATE;
  return queue_host_bytes(b, line, bytes, n);
}

/* a pipe: nothing a user would call it by, and fast (gt_lineops.h) */
static const char *procs_name(void *ctx, unsigned line) {
  (void)ctx;
  (void)line;
  return NULL;
}

static const char *procs_error(void *ctx) {
  return ((gt_procs *)ctx)->err;
}

static void procs_close(void *ctx) {
  procs_destroy(ctx);
}

static uint32_t procs_mailbox_peak(void *ctx, unsigned line) {
  const gt_procs *b = ctx;
  uint32_t peak = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (b->nodes[line].in[l].peak > peak)
      peak = b->nodes[line].in[l].peak;
  return peak;
}

static const gt_line_ops procs_lines = {
    .write = procs_write,
    .poll = procs_poll,
    .name = procs_name,
    .error = procs_error,
    .close = procs_close,
    .mailbox_peak = procs_mailbox_peak,
    .rto_ms = PIPE_RTO_MS,
};
