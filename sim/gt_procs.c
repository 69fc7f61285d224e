/*
 * gt_procs.c - the backplane for node processes: every node runs as its
 * own process (build/gridtrace-node natively, or the 68000 image under
 * qemu-m68k-static -cpu m68000), speaking frames (protocol/gt_frame.h) on
 * its stdin and stdout. The backplane carries link packets to the
 * neighbour, passes RELEASE frames back to the sender, keeps its own
 * account of every mailbox (so a node that overfills one is caught and
 * named), and queues the host-link messages, one at a time per node.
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
#include <unistd.h>
#include "gt_frame.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_wire.h"

typedef struct hmsg {
  struct hmsg *next;
  size_t len;
  uint8_t bytes[];
} hmsg;

typedef struct {
  pid_t pid;
  int to_fd, from_fd;
  uint8_t *out;
  size_t out_len, out_cap;
  gt_frame_decoder dec;
  uint8_t decbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  hmsg *to_head, *to_tail;   /* host messages waiting to go to the node */
  int host_in_flight;        /* one host message at a time */
  hmsg *from_head, *from_tail;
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
};

static unsigned node_id(const gt_procs *b, const uint8_t c[3]) {
  return c[0] + b->dims[0] * (c[1] + b->dims[1] * (unsigned)c[2]);
}

static int neighbour(const gt_procs *b, unsigned id, int link, unsigned *out) {
  uint8_t c[3];
  memcpy(c, b->nodes[id].cell, 3);
  int a = link / 2, v = c[a] + (link & 1 ? 1 : -1);
  if (v < 0 || v >= b->dims[a])
    return 0;
  c[a] = (uint8_t)v;
  *out = node_id(b, c);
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
  if (p->out_len + need > p->out_cap) {
    size_t cap = p->out_cap ? p->out_cap * 2 : 65536;
    while (cap < p->out_len + need)
      cap *= 2;
    uint8_t *nb = realloc(p->out, cap);
    if (!nb) {
      fail(b, id, "out of memory buffering its input");
      return -1;
    }
    p->out = nb;
    p->out_cap = cap;
  }
  int len = gt_frame_encode(payload, n, p->out + p->out_len, p->out_cap - p->out_len);
  if (len < 0) {
    fail(b, id, "frame too long");
    return -1;
  }
  p->out_len += (size_t)len;
  return 0;
}

static void send_next_host(gt_procs *b, unsigned id) {
  proc_node *p = &b->nodes[id];
  if (p->host_in_flight || !p->to_head)
    return;
  hmsg *m = p->to_head;
  uint8_t f[GT_FRAME_PAYLOAD_MAX];
  f[0] = GT_CHAN_HOST;
  f[1] = GT_FK_HOST;
  memcpy(f + 2, m->bytes, m->len);
  if (queue_out(b, id, f, m->len + 2) == 0) {
    p->host_in_flight = 1;
    p->to_head = m->next;
    if (!p->to_head)
      p->to_tail = NULL;
    free(m);
  }
}

static hmsg *new_msg(const uint8_t *bytes, size_t len) {
  hmsg *m = malloc(sizeof *m + len);
  if (m) {
    m->next = NULL;
    m->len = len;
    memcpy(m->bytes, bytes, len);
  }
  return m;
}

/* A frame from node id. */
static void route(gt_procs *b, unsigned id, const uint8_t *f, int n) {
  proc_node *p = &b->nodes[id];
  b->frames++;
  unsigned chan = f[0], kind = f[1];
  if (chan == GT_CHAN_HOST) {
    if (kind == GT_FK_HOST) {
      hmsg *m = new_msg(f + 2, (size_t)n - 2);
      if (!m) {
        fail(b, id, "out of memory");
        return;
      }
      if (p->from_tail)
        p->from_tail->next = m;
      else
        p->from_head = m;
      p->from_tail = m;
    } else if (kind == GT_FK_HOST_TAKEN && p->host_in_flight) {
      p->host_in_flight = 0;
      send_next_host(b, id);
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
  int back = (int)chan ^ 1; /* the same link seen from the neighbour */
  uint8_t g[GT_FRAME_PAYLOAD_MAX];
  memcpy(g, f, (size_t)n);
  g[0] = (uint8_t)back;
  if (kind == GT_FK_PACKET && n > (int)GT_FK_PACKET_HEADER) {
    unsigned len = (unsigned)n - GT_FK_PACKET_HEADER;
    if (f[3] > 1 || gt_mb_admit_as(&b->nodes[nb].in[back], f[2], len, f[3]) != GT_OK) {
      snprintf(what, sizeof what, "overfilled the 4 KB mailbox into node %u on link %u", nb,
               chan);
      fail(b, id, what);
      return;
    }
    queue_out(b, nb, g, (size_t)n);
  } else if (kind == GT_FK_RELEASE && n == 6) {
    /* id took a packet from its mailbox on link chan; nb filled it */
    gt_mb_release(&p->in[chan], f[2], gt_get_u16(f + 4), f[3]);
    queue_out(b, nb, g, (size_t)n);
  } else {
    snprintf(what, sizeof what, "sent a malformed frame (kind %u, %d bytes)", kind, n);
    fail(b, id, what);
  }
}

gt_procs *gt_procs_create(const uint8_t dims[3], const char *const *argv_prefix,
                          uint32_t node_ram, uint32_t mailbox, unsigned max_depth, char *err,
                          size_t errcap) {
  gt_procs *b = calloc(1, sizeof *b);
  if (!b) {
    snprintf(err, errcap, "out of memory");
    return NULL;
  }
  memcpy(b->dims, dims, 3);
  b->n = (unsigned)dims[0] * dims[1] * dims[2];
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
    p->cell[0] = (uint8_t)(id % dims[0]);
    p->cell[1] = (uint8_t)(id / dims[0] % dims[1]);
    p->cell[2] = (uint8_t)(id / dims[0] / dims[1]);
    p->to_fd = p->from_fd = -1;
    gt_frame_decoder_init(&p->dec, p->decbuf, sizeof p->decbuf);
    unsigned mask = 0, dummy;
    for (int l = 0; l < GT_LINKS; l++) {
      gt_mb_init(&p->in[l], mailbox, nclasses, NULL, GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER);
      if (neighbour(b, id, l, &dummy))
        mask |= 1u << l;
    }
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
    if (p->pid > 0 && waitpid(p->pid, NULL, WNOHANG) == 0) {
      kill(p->pid, SIGTERM);
      waitpid(p->pid, NULL, 0);
    }
    for (hmsg *m = p->to_head, *nx; m; m = nx) {
      nx = m->next;
      free(m);
    }
    for (hmsg *m = p->from_head, *nx; m; m = nx) {
      nx = m->next;
      free(m);
    }
    free(p->out);
  }
  free(b->nodes);
  free(b);
}

int gt_procs_host_send(gt_procs *b, unsigned id, const uint8_t *msg, size_t len) {
  if (id >= b->n || len + 2 > GT_FRAME_PAYLOAD_MAX)
    return GT_EINVAL;
  hmsg *m = new_msg(msg, len);
  if (!m)
    return GT_ENOMEM;
  proc_node *p = &b->nodes[id];
  if (p->to_tail)
    p->to_tail->next = m;
  else
    p->to_head = m;
  p->to_tail = m;
  send_next_host(b, id);
  return GT_OK;
}

int gt_procs_host_recv(gt_procs *b, unsigned id, uint8_t *buf, size_t cap) {
  proc_node *p = &b->nodes[id];
  hmsg *m = p->from_head;
  if (!m)
    return 0;
  if (m->len > cap)
    return GT_ESHORT;
  memcpy(buf, m->bytes, m->len);
  int len = (int)m->len;
  p->from_head = m->next;
  if (!p->from_head)
    p->from_tail = NULL;
  free(m);
  return len;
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
  struct pollfd *pf = malloc(2 * b->n * sizeof *pf);
  uint64_t before = b->frames;
  if (!pf) {
    *failed = 1;
    return 0;
  }
  for (unsigned r = 0; r < rounds && !b->failed; r++) {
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
    /* wait for the nodes; the wait only paces the loop, it decides nothing */
    int ready = poll(pf, k, 5);
    if (ready < 0 && errno != EINTR) {
      snprintf(b->err, sizeof b->err, "poll: %s", strerror(errno));
      b->failed = 1;
      break;
    }
    if (ready == 0)
      break; /* nothing moved for a while: let the host look (its waves decide) */
    if (ready < 0)
      continue;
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
          if (n > 0 && n >= 2)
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

const char *gt_procs_error(const gt_procs *b) { return b->err; }

uint32_t gt_procs_mailbox_peak(const gt_procs *b, unsigned id) {
  uint32_t peak = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (b->nodes[id].in[l].peak > peak)
      peak = b->nodes[id].in[l].peak;
  return peak;
}
