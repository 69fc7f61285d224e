/*
 * gt_procs.c - the backplane for node processes: every node runs as its
 * own process (build/gridtrace-node natively, or the 68000 image under
 * qemu-m68k-static -cpu m68000), speaking frames (protocol/gt_frame.h) on
 * its stdin and stdout. The backplane carries link packets to the
 * neighbour, passes RELEASE frames back to the sender, keeps its own
 * account of every mailbox (so a node that overfills one is caught and
 * named), and is the host's end of every node's host line (gt_hostend.h),
 * or, for `gridtrace array`, hands those lines' bytes to someone else.
 *
 * It never blocks on a write: output to each node is buffered and written
 * as the pipe accepts it, so node and backplane cannot wedge each other.
 */
#define _POSIX_C_SOURCE 200809L
#include "gt_procs.h"
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "gt_frame.h"
#include "gt_hostend.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_remote.h"
#include "gt_route.h"
#include "gt_wire.h"

/* The host's retransmission timeout on a pipe: only lost bytes would need
 * it, and a pipe loses none, so it is long enough never to fire on a busy
 * machine. */
#define PIPE_RTO_MS 1000u

struct gt_procs;

typedef struct {
  struct gt_procs *b;
  unsigned id;
  pid_t pid;
  int to_fd, from_fd;
  uint8_t *out;
  size_t out_len, out_cap;
  gt_frame_decoder dec;
  uint8_t decbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  gt_hostend *he;               /* the host's end of the node's host line */
  gt_mailbox_acct in[GT_LINKS]; /* the backplane's account of each mailbox into the node */
  uint8_t cell[3];
  int dead;
} proc_node;

struct gt_procs {
  uint8_t dims[3];
  unsigned n;
  proc_node *nodes;
  char err[512];
  int failed;
  uint64_t frames;
  uint32_t line_timeout_ms;
  gt_procs_bytes_fn host_bytes; /* set: host lines go out through it */
  void *host_ctx;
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
  if (gt_bytes_reserve(&p->out, &p->out_cap, p->out_len + need, 65536) < 0) {
    fail(b, id, "out of memory buffering its input");
    return -1;
  }
  int len = gt_frame_encode(payload, n, p->out + p->out_len, p->out_cap - p->out_len);
  if (len < 0) {
    fail(b, id, "frame too long");
    return -1;
  }
  p->out_len += (size_t)len;
  return 0;
}

/* Host-line bytes for node id, in channel-6 frames. */
static int queue_host_bytes(gt_procs *b, unsigned id, const uint8_t *bytes, size_t n) {
  uint8_t f[GT_FRAME_PAYLOAD_MAX];
  while (n) {
    size_t k = n < GT_HOST_CHUNK_MAX ? n : GT_HOST_CHUNK_MAX;
    f[0] = GT_CHAN_HOST;
    f[1] = GT_FK_HOST_BYTES;
    memcpy(f + 2, bytes, k);
    if (queue_out(b, id, f, k + 2) < 0)
      return -1;
    bytes += k;
    n -= k;
  }
  return 0;
}

static void hostend_write(void *ctx, const uint8_t *bytes, size_t n) {
  proc_node *p = ctx;
  queue_host_bytes(p->b, p->id, bytes, n);
}

/* A frame from node id. */
static void route(gt_procs *b, unsigned id, const uint8_t *f, int n) {
  proc_node *p = &b->nodes[id];
  b->frames++;
  unsigned chan = f[0], kind = f[1];
  if (chan == GT_CHAN_HOST) {
    if (kind == GT_FK_HOST_BYTES) {
      if (b->host_bytes)
        b->host_bytes(b->host_ctx, id, f + 2, (size_t)n - 2);
      else
        gt_hostend_feed(p->he, f + 2, (size_t)n - 2, gt_now_ms());
    } else {
      fail(b, id, "sent a malformed host-link frame");
    }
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

gt_procs *gt_procs_create(const uint8_t dims[3], const char *const *argv_prefix, uint32_t node_ram,
                          uint32_t mailbox, unsigned max_depth, char *err, size_t errcap) {
  gt_procs *b = calloc(1, sizeof *b);
  if (!b) {
    snprintf(err, errcap, "out of memory");
    return NULL;
  }
  memcpy(b->dims, dims, 3);
  b->n = gt_route_node_count(dims);
  b->line_timeout_ms = GT_PROCS_LINE_TIMEOUT_MS;
  b->nodes = calloc(b->n, sizeof *b->nodes);
  if (!b->nodes) {
    free(b);
    snprintf(err, errcap, "out of memory");
    return NULL;
  }
  signal(SIGPIPE, SIG_IGN);
  unsigned nclasses = gt_node_class_count(max_depth);
  int prefix = 0;
  while (argv_prefix[prefix])
    prefix++;
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    gt_route_cell(dims, id, p->cell);
    p->to_fd = p->from_fd = -1;
    p->b = b;
    p->id = id;
    gt_frame_decoder_init(&p->dec, p->decbuf, sizeof p->decbuf);
    p->he = gt_hostend_create(PIPE_RTO_MS, hostend_write, p,
                              (uint16_t)(0x4754u + id + (unsigned)getpid()));
    if (!p->he) {
      snprintf(err, errcap, "out of memory");
      gt_procs_destroy(b);
      return NULL;
    }
    unsigned mask = gt_route_link_mask(dims, p->cell);
    for (int l = 0; l < GT_LINKS; l++)
      gt_mb_init(&p->in[l], mailbox, nclasses, NULL, GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER);
    int in[2], out[2];
    if (pipe(in) || pipe(out)) {
      snprintf(err, errcap, "cannot create pipes: %s", strerror(errno));
      gt_procs_destroy(b);
      return NULL;
    }
    char a_ram[16], a_mb[16], a_depth[8], a_mask[8];
    snprintf(a_ram, sizeof a_ram, "%lu", (unsigned long)node_ram);
    snprintf(a_mb, sizeof a_mb, "%lu", (unsigned long)mailbox);
    snprintf(a_depth, sizeof a_depth, "%u", max_depth);
    snprintf(a_mask, sizeof a_mask, "%u", mask);
    pid_t pid = fork();
    if (pid == 0) {
      dup2(in[0], 0);
      dup2(out[1], 1);
      for (int fd = 3; fd < 1024; fd++)
        close(fd);
      const char *args[16];
      int k = 0;
      for (; k < prefix && k < 10; k++)
        args[k] = argv_prefix[k];
      args[k++] = a_ram;
      args[k++] = a_mb;
      args[k++] = a_depth;
      args[k++] = a_mask;
      args[k] = NULL;
      execvp(args[0], (char *const *)args);
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    if (pid < 0) {
      close(in[1]);
      close(out[0]);
      snprintf(err, errcap, "cannot start node %u: %s", id, strerror(errno));
      gt_procs_destroy(b);
      return NULL;
    }
    p->pid = pid;
    p->to_fd = in[1];
    p->from_fd = out[0];
    fcntl(p->to_fd, F_SETFL, O_NONBLOCK);
    fcntl(p->from_fd, F_SETFL, O_NONBLOCK);
  }
  return b;
}

void gt_procs_destroy(gt_procs *b) {
  if (!b)
    return;
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    if (p->to_fd >= 0)
      close(p->to_fd); /* end of input: the node powers off */
    if (p->from_fd >= 0)
      close(p->from_fd);
  }
  for (unsigned id = 0; id < b->n; id++) {
    proc_node *p = &b->nodes[id];
    /* a node exits when its input closes; give it a moment, then kill it
     * (SIGKILL: a stopped or hung node ignores anything gentler) */
    for (int tries = 0; p->pid > 0 && tries < 50; tries++) {
      if (waitpid(p->pid, NULL, WNOHANG) != 0) {
        p->pid = 0;
        break;
      }
      struct timespec ts = {0, 2000000};
      nanosleep(&ts, NULL);
    }
    if (p->pid > 0) {
      kill(p->pid, SIGKILL);
      waitpid(p->pid, NULL, 0);
    }
    gt_hostend_destroy(p->he);
    free(p->out);
  }
  free(b->nodes);
  free(b);
}

int gt_procs_host_send(gt_procs *b, unsigned id, const uint8_t *msg, size_t len) {
  if (id >= b->n || b->host_bytes)
    return GT_EINVAL;
  return gt_hostend_send(b->nodes[id].he, msg, len, gt_now_ms());
}

int gt_procs_host_recv(gt_procs *b, unsigned id, uint8_t *buf, size_t cap) {
  if (id >= b->n || b->host_bytes)
    return GT_EINVAL;
  return gt_hostend_recv(b->nodes[id].he, buf, cap);
}

void gt_procs_set_host_bytes(gt_procs *b, gt_procs_bytes_fn fn, void *ctx) {
  b->host_bytes = fn;
  b->host_ctx = ctx;
}

int gt_procs_host_bytes_in(gt_procs *b, unsigned id, const uint8_t *bytes, size_t n) {
  if (id >= b->n)
    return GT_EINVAL;
  return queue_host_bytes(b, id, bytes, n) < 0 ? GT_ENOMEM : GT_OK;
}

void gt_procs_watch(gt_procs *b, const int *fds, unsigned nfds, void (*ready)(void *, unsigned),
                    void *ctx) {
  b->watch_fds = fds;
  b->nwatch = nfds;
  b->watch_ready = ready;
  b->watch_ctx = ctx;
}

void gt_procs_set_line_timeout(gt_procs *b, uint32_t ms) {
  b->line_timeout_ms = ms;
}

const gt_hl_stats *gt_procs_line_stats(const gt_procs *b, unsigned id) {
  return b->host_bytes ? NULL : gt_hostend_stats(b->nodes[id].he);
}

/* Retransmit what is due; fail on a node whose line has gone silent. */
static int tick_lines(gt_procs *b) {
  int wait = 5;
  if (b->host_bytes)
    return wait;
  uint32_t now = gt_now_ms();
  for (unsigned id = 0; id < b->n && !b->failed; id++) {
    gt_hostend *he = b->nodes[id].he;
    uint32_t waited = gt_hostend_tick(he, now, &wait);
    if (waited > b->line_timeout_ms) {
      char what[160];
      snprintf(what, sizeof what,
               "stopped answering on its host line: no acknowledgement for %.1f s "
               "(%lu retransmissions)",
               waited / 1000.0, (unsigned long)gt_hostend_stats(he)->retransmits);
      fail(b, id, what);
    }
  }
  return wait;
}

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

uint64_t gt_procs_run(gt_procs *b, unsigned rounds, int *failed) {
  struct pollfd *pf = malloc((2 * b->n + b->nwatch) * sizeof *pf);
  uint64_t before = b->frames;
  if (!pf) {
    *failed = 1;
    return 0;
  }
  for (unsigned r = 0; r < rounds && !b->failed; r++) {
    int wait = tick_lines(b);
    flush_all(b); /* host messages queued since the last round */
    unsigned k = 0;
    for (unsigned id = 0; id < b->n; id++) {
      proc_node *p = &b->nodes[id];
      pf[k].fd = p->dead ? -1 : p->from_fd;
      pf[k].events = POLLIN;
      pf[k].revents = 0;
      k++;
      pf[k].fd = p->out_len ? p->to_fd : -1;
      pf[k].events = POLLOUT;
      pf[k].revents = 0;
      k++;
    }
    for (unsigned i = 0; i < b->nwatch; i++, k++) {
      pf[k].fd = b->watch_fds[i];
      pf[k].events = POLLIN;
      pf[k].revents = 0;
    }
    /* wait for the nodes; the wait only paces the loop, it decides nothing */
    int ready = poll(pf, k, wait);
    if (ready < 0 && errno != EINTR) {
      snprintf(b->err, sizeof b->err, "poll: %s", strerror(errno));
      b->failed = 1;
      break;
    }
    if (ready == 0 && wait >= 5)
      break; /* nothing moved for a while: let the host look (its waves decide) */
    if (ready <= 0)
      continue;
    for (unsigned i = 0; i < b->nwatch; i++)
      if (pf[2 * b->n + i].revents)
        b->watch_ready(b->watch_ctx, i);
    for (unsigned id = 0; id < b->n && !b->failed; id++) {
      proc_node *p = &b->nodes[id];
      if (pf[2 * id].revents & (POLLIN | POLLHUP | POLLERR)) {
        uint8_t buf[4096];
        ssize_t got = read(p->from_fd, buf, sizeof buf);
        if (got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR)) {
          int status = 0;
          char what[128];
          p->dead = 1;
          waitpid(p->pid, &status, 0);
          p->pid = 0;
          snprintf(what, sizeof what, "stopped (exit status %d%s)",
                   WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                   WIFSIGNALED(status) ? ", killed by a signal" : "");
          fail(b, id, what);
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
    flush_all(b);
  }
  free(pf);
  *failed = b->failed;
  return b->frames - before;
}

const char *gt_procs_error(const gt_procs *b) {
  return b->err;
}

uint32_t gt_procs_mailbox_peak(const gt_procs *b, unsigned id) {
  uint32_t peak = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (b->nodes[id].in[l].peak > peak)
      peak = b->nodes[id].in[l].peak;
  return peak;
}
