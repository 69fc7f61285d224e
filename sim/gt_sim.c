/*
 * gt_sim.c - the in-process array and its port (gt_port.h) for the node
 * firmware. Scheduling is a fixed round-robin, so runs are repeatable, or
 * (--schedule random) random node order, turn lengths and mailbox delays
 * from a seed; the image depends on neither (docs/architecture.md).
 */
#include "gt_sim.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_procs.h"
#include "gt_remote.h"
#include "gt_route.h"
#include "gt_wire.h"

#define INLINE_BYTES 96
#define STEPS_PER_TURN 8

typedef struct {
  uint8_t inline_bytes[INLINE_BYTES];
  uint8_t *bytes;
  uint64_t visible_at; /* the round from which the receiver sees it */
  uint32_t len, chain;
  uint16_t cls;
  uint8_t in_res;
} mail_entry;

/* Entries [0, visible) are what the receiver sees; the rest are still on
 * the wire (random schedule only). Arrival rounds never decrease along the
 * mailbox, so the hidden ones are always a tail: a link stays FIFO. */
typedef struct {
  gt_mailbox_acct acct;
  mail_entry *e;
  uint32_t count, cap, visible;
} mailbox;

typedef struct host_msg {
  struct host_msg *next;
  size_t len;
  uint8_t bytes[];
} host_msg;

typedef struct {
  host_msg *head, *tail;
} host_queue;

struct gt_port {
  gt_sim *sim;
  unsigned id;
  mailbox *in[GT_LINKS]; /* NULL at the array's edge */
  mailbox *out[GT_LINKS];
  host_queue to_node, to_host;
  gt_node *node;
  uint8_t *arena;
  int changed; /* see gt_port_changed */
};

struct gt_sim {
  gt_sim_config cfg;
  gt_procs *procs;   /* GT_TRANSPORT_PROCS */
  gt_remote *remote; /* GT_TRANSPORT_LINES */
  FILE **trace;      /* --trace-host: per node, to and from */
  int failed;
  unsigned nnodes;
  gt_port *ports;
  mailbox *boxes; /* 6 per node: boxes[id*6 + link] is the mailbox INTO id from 'link' */
  /* GT_SCHEDULE_RANDOM */
  uint64_t rng, round;
  uint64_t hidden;                /* entries not yet visible, in all mailboxes */
  uint64_t delayed, delay_rounds; /* gt_sim_schedule_stats */
  unsigned *order;                /* this round's node order */
};

uint64_t gt_sim_random(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

unsigned gt_sim_node_count(const gt_sim *sim) {
  return sim->nnodes;
}

void gt_sim_node_cell(const gt_sim *sim, unsigned id, uint8_t cell[3]) {
  gt_route_cell(sim->cfg.dims, id, cell);
}

unsigned gt_sim_node_id(const gt_sim *sim, const uint8_t cell[3]) {
  return gt_route_id(sim->cfg.dims, cell);
}

gt_sim *gt_sim_create(const gt_sim_config *cfg, char *err, size_t errcap) {
  uint64_t n = (uint64_t)cfg->dims[0] * cfg->dims[1] * cfg->dims[2];
  if (n == 0 || n > 65535) {
    snprintf(err, errcap, "array of %llu nodes: must be 1..65535", (unsigned long long)n);
    return NULL;
  }
  if (cfg->node_ram <= GT_IMAGE_RESERVE + 8192) {
    snprintf(err, errcap, "--node-ram %lu: must exceed the %u-byte firmware image reserve by 8 KB",
             (unsigned long)cfg->node_ram, GT_IMAGE_RESERVE);
    return NULL;
  }
  gt_sim *sim = calloc(1, sizeof *sim);
  if (!sim) {
    snprintf(err, errcap, "out of memory");
    return NULL;
  }
  sim->cfg = *cfg;
  sim->nnodes = (unsigned)n;
  if (cfg->schedule != GT_SCHEDULE_ROUND_ROBIN && cfg->transport != GT_TRANSPORT_SIM) {
    /* node processes and boards run on their own clocks: nothing to choose */
    snprintf(err, errcap,
             "--schedule random: only the in-process array (--transport sim) "
             "has a schedule to randomise");
    if (cfg->lines)
      cfg->lines->close(cfg->lines->ctx);
    free(sim);
    return NULL;
  }
  if (cfg->transport == GT_TRANSPORT_LINES) {
    if (!cfg->lines || cfg->lines->nlines != n) {
      snprintf(err, errcap, "%u host lines for an array of %u nodes: give one per node",
               cfg->lines ? cfg->lines->nlines : 0u, (unsigned)n);
      if (cfg->lines)
        cfg->lines->close(cfg->lines->ctx);
      free(sim);
      return NULL;
    }
    sim->remote = gt_remote_create(
        cfg->lines, cfg->line_timeout_ms ? cfg->line_timeout_ms : GT_PROCS_LINE_TIMEOUT_MS, err,
        errcap);
    if (!sim->remote) {
      free(sim);
      return NULL;
    }
    return sim;
  }
  if (cfg->transport == GT_TRANSPORT_PROCS) {
    if (cfg->mailbox_bytes > GT_MAILBOX_BYTES_DEFAULT) {
      snprintf(err, errcap, "--mailbox %lu: node processes have %u-byte mailboxes at most",
               (unsigned long)cfg->mailbox_bytes, GT_MAILBOX_BYTES_DEFAULT);
      free(sim);
      return NULL;
    }
    if (cfg->node_ram > GT_NODE_RAM_DEFAULT) {
      /* a node process has a board's memory, no more: it cannot take the
       * budget and keep less, or the host would misreport what it had */
      snprintf(err, errcap,
               "--node-ram %lu: node processes have %u bytes at most (a board's memory)",
               (unsigned long)cfg->node_ram, GT_NODE_RAM_DEFAULT);
      free(sim);
      return NULL;
    }
    sim->procs = gt_procs_create(cfg->dims, cfg->node_argv, cfg->node_ram, cfg->mailbox_bytes,
                                 cfg->max_depth, err, errcap);
    if (!sim->procs) {
      free(sim);
      return NULL;
    }
    if (cfg->line_timeout_ms)
      gt_procs_set_line_timeout(sim->procs, cfg->line_timeout_ms);
    return sim;
  }
  sim->ports = calloc(n, sizeof *sim->ports);
  sim->boxes = calloc(n * GT_LINKS, sizeof *sim->boxes);
  sim->order = calloc(n, sizeof *sim->order);
  sim->rng = cfg->seed;
  uint32_t arena_bytes = (cfg->node_ram - GT_IMAGE_RESERVE) * (GT_REFERENCE ? 8u : 1u);
  if (!sim->ports || !sim->boxes || !sim->order)
    goto oom;
  for (unsigned id = 0; id < n; id++)
    sim->order[id] = id;
  unsigned nclasses = gt_node_class_count(cfg->max_depth);
  for (unsigned id = 0; id < n; id++) {
    for (int l = 0; l < GT_LINKS; l++) {
      mailbox *mb = &sim->boxes[id * GT_LINKS + l];
      if (gt_mb_init(&mb->acct, cfg->mailbox_bytes * GT_MAILBOX_SCALE, nclasses, NULL,
                     GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER) != GT_OK) {
        snprintf(err, errcap,
                 "--mailbox %lu: too small for the %u packet classes of --max-depth %u",
                 (unsigned long)cfg->mailbox_bytes, nclasses, cfg->max_depth);
        gt_sim_destroy(sim);
        return NULL;
      }
    }
  }
  for (unsigned id = 0; id < n; id++) {
    gt_port *p = &sim->ports[id];
    uint8_t c[3];
    p->sim = sim;
    p->id = id;
    gt_sim_node_cell(sim, id, c);
    for (int l = 0; l < GT_LINKS; l++) {
      uint8_t nc[3];
      if (!gt_route_neighbour(cfg->dims, c, l, nc))
        continue;
      unsigned nid = gt_route_id(cfg->dims, nc);
      /* the neighbour across link l reaches us through its opposite link */
      p->in[l] = &sim->boxes[id * GT_LINKS + l];
      p->out[l] = &sim->boxes[nid * GT_LINKS + gt_route_opposite(l)];
    }
    p->arena = malloc(arena_bytes);
    if (!p->arena)
      goto oom;
    p->node = gt_node_init(p->arena, arena_bytes, p);
    if (!p->node) {
      snprintf(err, errcap, "--node-ram %lu: too small for the node's own state",
               (unsigned long)cfg->node_ram);
      gt_sim_destroy(sim);
      return NULL;
    }
  }
  return sim;
oom:
  snprintf(err, errcap, "out of memory creating %llu nodes", (unsigned long long)n);
  gt_sim_destroy(sim);
  return NULL;
}

static void free_queue(host_queue *q) {
  for (host_msg *m = q->head, *nx; m; m = nx) {
    nx = m->next;
    free(m);
  }
  q->head = q->tail = NULL;
}

void gt_sim_destroy(gt_sim *sim) {
  if (!sim)
    return;
  for (unsigned i = 0; sim->trace && i < 2 * sim->nnodes; i++)
    if (sim->trace[i])
      fclose(sim->trace[i]);
  free(sim->trace);
  gt_procs_destroy(sim->procs);
  gt_remote_destroy(sim->remote);
  for (unsigned id = 0; sim->ports && id < sim->nnodes; id++) {
    free(sim->ports[id].arena);
    free_queue(&sim->ports[id].to_node);
    free_queue(&sim->ports[id].to_host);
  }
  for (unsigned i = 0; sim->boxes && i < sim->nnodes * GT_LINKS; i++) {
    mailbox *mb = &sim->boxes[i];
    for (uint32_t k = 0; k < mb->count; k++)
      if (mb->e[k].bytes != mb->e[k].inline_bytes)
        free(mb->e[k].bytes);
    free(mb->e);
  }
  free(sim->ports);
  free(sim->boxes);
  free(sim->order);
  free(sim);
}

static int queue_push(host_queue *q, const uint8_t *msg, size_t len) {
  host_msg *m = malloc(sizeof *m + len);
  if (!m)
    return GT_ENOMEM;
  m->next = NULL;
  m->len = len;
  memcpy(m->bytes, msg, len);
  if (q->tail)
    q->tail->next = m;
  else
    q->head = m;
  q->tail = m;
  return GT_OK;
}

static int queue_pop(host_queue *q, uint8_t *buf, size_t cap) {
  host_msg *m = q->head;
  if (!m)
    return 0;
  int len = m->len > cap ? GT_ESHORT : (int)m->len; /* too long: dropped */
  if (len > 0)
    memcpy(buf, m->bytes, m->len);
  q->head = m->next;
  if (!q->head)
    q->tail = NULL;
  free(m);
  return len;
}

static void trace_msg(gt_sim *sim, unsigned id, int from, const uint8_t *msg, int len) {
  if (!sim->trace || len <= 0)
    return;
  FILE *f = sim->trace[2 * id + (unsigned)from];
  uint8_t h[2] = {(uint8_t)(len >> 8), (uint8_t)len};
  fwrite(h, 1, 2, f);
  fwrite(msg, 1, (size_t)len, f);
}

int gt_sim_trace(gt_sim *sim, const char *dir, char *err, size_t errcap) {
  if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
    snprintf(err, errcap, "--trace-host %s: cannot create the directory: %s", dir, strerror(errno));
    return -1;
  }
  sim->trace = calloc(2 * (size_t)sim->nnodes, sizeof *sim->trace);
  if (!sim->trace) {
    snprintf(err, errcap, "out of memory");
    return -1;
  }
  for (unsigned i = 0; i < 2 * sim->nnodes; i++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/node-%u.%s", dir, i / 2, i & 1 ? "from" : "to");
    sim->trace[i] = fopen(path, "wb");
    if (!sim->trace[i]) {
      snprintf(err, errcap, "--trace-host: cannot write %s: %s", path, strerror(errno));
      return -1;
    }
  }
  return 0;
}

static int host_send(gt_sim *sim, unsigned id, const uint8_t *msg, size_t len);
static int host_recv(gt_sim *sim, unsigned id, uint8_t *buf, size_t cap);

int gt_sim_host_send(gt_sim *sim, unsigned id, const uint8_t *msg, size_t len) {
  int rc = host_send(sim, id, msg, len);
  if (rc >= 0)
    trace_msg(sim, id, 0, msg, (int)len);
  return rc;
}

int gt_sim_host_recv(gt_sim *sim, unsigned id, uint8_t *buf, size_t cap) {
  int len = host_recv(sim, id, buf, cap);
  trace_msg(sim, id, 1, buf, len);
  return len;
}

static int host_send(gt_sim *sim, unsigned id, const uint8_t *msg, size_t len) {
  if (id >= sim->nnodes)
    return GT_EINVAL;
  if (sim->procs)
    return gt_procs_host_send(sim->procs, id, msg, len);
  if (sim->remote)
    return gt_remote_host_send(sim->remote, id, msg, len);
  return queue_push(&sim->ports[id].to_node, msg, len);
}

static int host_recv(gt_sim *sim, unsigned id, uint8_t *buf, size_t cap) {
  if (id >= sim->nnodes)
    return GT_EINVAL;
  if (sim->procs)
    return gt_procs_host_recv(sim->procs, id, buf, cap);
  if (sim->remote)
    return gt_remote_host_recv(sim->remote, id, buf, cap);
  return queue_pop(&sim->ports[id].to_host, buf, cap);
}

/* The start of a round of the random schedule: the packets whose delay
 * is over arrive (and wake their receiver), and the nodes get a new order
 * (Fisher-Yates). */
static void random_round(gt_sim *sim) {
  for (unsigned i = 0; sim->hidden && i < sim->nnodes * GT_LINKS; i++) {
    mailbox *mb = &sim->boxes[i];
    uint32_t was = mb->visible;
    while (mb->visible < mb->count && mb->e[mb->visible].visible_at <= sim->round)
      mb->visible++;
    if (mb->visible != was) {
      sim->hidden -= mb->visible - was;
      sim->ports[i / GT_LINKS].changed = 1;
    }
  }
  for (unsigned k = sim->nnodes; k > 1; k--) {
    unsigned j = (unsigned)(gt_sim_random(&sim->rng) % k), t = sim->order[k - 1];
    sim->order[k - 1] = sim->order[j];
    sim->order[j] = t;
  }
}

uint64_t gt_sim_run(gt_sim *sim, unsigned rounds) {
  uint64_t work = 0;
  if (sim->procs)
    return sim->failed ? 0 : gt_procs_run(sim->procs, rounds, &sim->failed);
  if (sim->remote)
    return sim->failed ? 0 : gt_remote_run(sim->remote, rounds, &sim->failed);
  /* Past the rounds asked for, keep going while nothing has moved yet but
   * some node still has untried packets: a return of 0 then means every
   * node is idle or has tried every waiting packet since anything last
   * changed, so the host's stall diagnostic is exact even when one queue
   * holds more packets than the rounds can try (4 per step). */
  int busy = 0;
  int random = sim->cfg.schedule == GT_SCHEDULE_RANDOM;
  for (unsigned r = 0; r < rounds || (work == 0 && busy); r++) {
    uint64_t round_work = 0;
    busy = 0;
    sim->round++;
    if (random)
      random_round(sim);
    for (unsigned k = 0; k < sim->nnodes; k++) {
      unsigned id = sim->order[k];
      int steps = STEPS_PER_TURN;
      if (id + 1 == sim->cfg.freeze_node && sim->round >= sim->cfg.freeze_round)
        continue; /* hung: see gt_sim_config */
      /* at least one step, so that a round in which nothing moved still
       * tried every node: the stall diagnostic stays exact */
      if (random)
        steps = 1 + (int)(gt_sim_random(&sim->rng) % (2 * STEPS_PER_TURN));
      for (int s = 0; s < steps; s++) {
        int st = gt_node_step(sim->ports[id].node);
        if (st != GT_STEP_WORKED) {
          busy |= st == GT_STEP_TRYING;
          break;
        }
        round_work++;
      }
    }
    /* packets still on the wire arrive in a later round */
    busy |= sim->hidden != 0;
    work += round_work;
    if (!round_work && !busy)
      break;
  }
  return work;
}

int gt_sim_failed(gt_sim *sim, char *err, size_t errcap) {
  if (sim->failed && err)
    snprintf(err, errcap, "%s",
             sim->remote ? gt_remote_error(sim->remote) : gt_procs_error(sim->procs));
  return sim->failed;
}

int gt_sim_stall_is_exact(const gt_sim *sim) {
  return !sim->procs && !sim->remote;
}

int gt_sim_line_stats(const gt_sim *sim, unsigned id, gt_hl_stats *out) {
  const gt_hl_stats *st = NULL;
  if (sim->procs)
    st = gt_procs_line_stats(sim->procs, id);
  else if (sim->remote)
    st = gt_remote_line_stats(sim->remote, id);
  if (st)
    *out = *st;
  return st != NULL;
}

const char *gt_sim_line_name(const gt_sim *sim, unsigned id) {
  return sim->remote ? gt_remote_line_name(sim->remote, id) : NULL;
}

uint32_t gt_sim_mailbox_peak(const gt_sim *sim, unsigned id) {
  uint32_t peak = 0;
  if (sim->procs)
    return gt_procs_mailbox_peak(sim->procs, id);
  if (sim->remote)
    return 0; /* inside the boards: not seen from the host lines */
  for (int l = 0; l < GT_LINKS; l++) {
    const mailbox *mb = &sim->boxes[id * GT_LINKS + l];
    if (mb->acct.peak > peak)
      peak = mb->acct.peak;
  }
  return peak / GT_MAILBOX_SCALE;
}

void gt_sim_schedule_stats(const gt_sim *sim, uint64_t *delayed, uint64_t *rounds) {
  *delayed = sim->delayed;
  *rounds = sim->delay_rounds;
}

uint64_t gt_sim_mailbox_into(const gt_sim *sim, unsigned id, uint32_t per_link[6]) {
  uint64_t total = 0;
  for (int l = 0; l < GT_LINKS; l++) {
    uint32_t b = 0;
    if (!sim->procs && !sim->remote && id < sim->nnodes)
      b = sim->boxes[id * GT_LINKS + l].acct.used / GT_MAILBOX_SCALE;
    per_link[l] = b;
    total += b;
  }
  return total;
}

uint64_t gt_sim_mailbox_bytes(const gt_sim *sim) {
  uint64_t b = 0;
  if (sim->procs || sim->remote)
    return 0;
  for (unsigned i = 0; i < sim->nnodes * GT_LINKS; i++)
    b += sim->boxes[i].acct.used;
  return b;
}

/* ---------------- the port, as the node firmware sees it ---------------- */

unsigned gt_port_rx_count(gt_port *p, int link) {
  return p->in[link] ? p->in[link]->visible : 0;
}

int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain) {
  mailbox *mb = p->in[link];
  if (!mb || i >= mb->visible)
    return GT_EINVAL;
  *bytes = mb->e[i].bytes;
  *len = mb->e[i].len;
  *chain = mb->e[i].chain;
  return GT_OK;
}

/* The node across link from p has something new to look at. Its port is
 * the one whose mailboxes p->out[link] belongs to. */
static void wake_neighbour(gt_port *p, int link) {
  p->sim->ports[(p->out[link] - p->sim->boxes) / GT_LINKS].changed = 1;
}

void gt_port_rx_remove(gt_port *p, int link, unsigned i) {
  mailbox *mb = p->in[link];
  if (!mb || i >= mb->visible)
    return;
  mail_entry *e = &mb->e[i];
  gt_mb_release(&mb->acct, e->cls, e->len, e->in_res);
  wake_neighbour(p, link); /* the one that fills this mailbox may now find room */
  if (e->bytes != e->inline_bytes)
    free(e->bytes);
  memmove(&mb->e[i], &mb->e[i + 1], (mb->count - i - 1) * sizeof *e);
  mb->count--;
  mb->visible--;
  for (uint32_t k = i; k < mb->count; k++)
    if (mb->e[k].len <= INLINE_BYTES)
      mb->e[k].bytes = mb->e[k].inline_bytes;
}

int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len) {
  mailbox *mb = p->out[link];
  return mb && gt_mb_can_admit(&mb->acct, cls, (unsigned)len);
}

int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain) {
  mailbox *mb = p->out[link];
  if (!mb)
    return GT_EINVAL;
  if (mb->count == mb->cap) {
    uint32_t ncap = mb->cap ? mb->cap * 2 : 16;
    mail_entry *ne = realloc(mb->e, ncap * sizeof *ne);
    if (!ne)
      return GT_ENOMEM;
    mb->e = ne;
    mb->cap = ncap;
    for (uint32_t k = 0; k < mb->count; k++)
      if (mb->e[k].len <= INLINE_BYTES)
        mb->e[k].bytes = mb->e[k].inline_bytes;
  }
  mail_entry *e = &mb->e[mb->count];
  uint8_t in_res;
  if (gt_mb_admit(&mb->acct, cls, (unsigned)len, &in_res) != GT_OK)
    return GT_EFULL;
  if (len <= INLINE_BYTES) {
    e->bytes = e->inline_bytes;
  } else {
    e->bytes = malloc(len);
    if (!e->bytes) {
      gt_mb_release(&mb->acct, cls, (unsigned)len, in_res);
      return GT_ENOMEM;
    }
  }
  memcpy(e->bytes, bytes, len);
  e->len = (uint32_t)len;
  e->chain = chain;
  e->cls = (uint16_t)cls;
  e->in_res = in_res;
  mb->count++;
  gt_sim *sim = p->sim;
  if (sim->cfg.schedule == GT_SCHEDULE_RANDOM) {
    /* on the wire for 0..3 rounds, one packet in four for up to 63, and
     * never before the packet sent ahead of it on this link */
    uint64_t r = gt_sim_random(&sim->rng);
    uint64_t at = sim->round + ((r & 3) ? (r >> 8) % 4 : (r >> 8) % 64);
    if (mb->count > 1 && mb->e[mb->count - 2].visible_at > at)
      at = mb->e[mb->count - 2].visible_at;
    e->visible_at = at;
    if (at <= sim->round && mb->visible == mb->count - 1) {
      mb->visible++;
    } else {
      sim->hidden++;
      sim->delayed++;
      sim->delay_rounds += at - sim->round;
    }
  } else {
    e->visible_at = 0;
    mb->visible++;
  }
  wake_neighbour(p, link); /* the receiver */
  return GT_OK;
}

int gt_port_changed(gt_port *p) {
  int c = p->changed;
  p->changed = 0;
  return c;
}

int gt_port_host_peek(gt_port *p, const uint8_t **msg) {
  host_msg *m = p->to_node.head;
  if (!m)
    return 0;
  *msg = m->bytes;
  return (int)m->len;
}

int gt_port_host_restarted(gt_port *p) {
  (void)p;
  return 0; /* one session: messages pass whole */
}

void gt_port_host_done(gt_port *p) {
  host_msg *m = p->to_node.head;
  if (!m)
    return;
  p->to_node.head = m->next;
  if (!p->to_node.head)
    p->to_node.tail = NULL;
  free(m);
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  return queue_push(&p->to_host, msg, len);
}

int gt_port_host_room(gt_port *p) {
  (void)p;
  return 1; /* messages pass whole: the queue to the host has no limit */
}

void gt_port_get_info(gt_port *p, gt_port_info *info) {
  info->node_ram = p->sim->cfg.node_ram;
  info->mailbox_bytes = p->sim->cfg.mailbox_bytes;
  info->link_mask = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (p->out[l])
      info->link_mask |= (uint8_t)(1u << l);
  info->cpu = GT_CPU_HOST;
  info->max_depth = (uint8_t)p->sim->cfg.max_depth;
}

unsigned gt_port_host_stats(gt_port *p, uint32_t *out, unsigned cap) {
  (void)p;
  (void)out;
  (void)cap;
  return 0;
}
