/*
 * gt_sim.c - the in-process array (a backend of gt_array.h) and its port
 * (gt_port.h) for the node firmware. Scheduling is a fixed round-robin,
 * so runs are repeatable, or (--schedule random) random node order, turn
 * lengths and mailbox delays from a seed; the image depends on neither
 * (docs/architecture.md).
 */
#include "gt_sim.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_random.h"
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

typedef struct gt_sim gt_sim;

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
  gt_array base; /* first: the host holds a gt_sim as its gt_array */
  gt_sim_config cfg;
  unsigned nnodes;
  uint32_t arena_bytes; /* per node */
  gt_port *ports;
  mailbox *boxes; /* 6 per node: boxes[id*6 + link] is the mailbox INTO id from 'link' */
  /* GT_SCHEDULE_RANDOM */
  uint64_t rng, round;
  uint64_t hidden;                /* entries not yet visible, in all mailboxes */
  uint64_t delayed, delay_rounds; /* sim_schedule_stats */
  unsigned *order;                /* this round's node order */
};

static const gt_array_ops sim_ops;

/* ---------------- creating the array ---------------- */

/* What the configuration asks of the firmware and of an arena. */
static int check_config(const gt_sim_config *cfg, uint32_t *arena_bytes, char *err, size_t errcap) {
  int rc = gt_array_check_shape(cfg->dims, cfg->node_ram, err, errcap);
  if (rc != GT_OK)
    return rc;
  /* the reference build's doubles take 8 times the bytes (its packets are
   * host structures, not the wire's fixed-point fields) */
  uint64_t bytes = (uint64_t)(cfg->node_ram - GT_IMAGE_RESERVE) * (GT_REFERENCE ? 8u : 1u);
  if (bytes > UINT32_MAX) {
    snprintf(err, errcap, "--node-ram %lu: the reference build's arenas would exceed 4 GB",
             (unsigned long)cfg->node_ram);
    return GT_EINVAL;
  }
  *arena_bytes = (uint32_t)bytes;
  return GT_OK;
}

static int alloc_tables(gt_sim *sim) {
  unsigned n = sim->nnodes;
  sim->ports = calloc(n, sizeof *sim->ports);
  sim->boxes = calloc((size_t)n * GT_LINKS, sizeof *sim->boxes);
  sim->order = calloc(n, sizeof *sim->order);
  if (!sim->ports || !sim->boxes || !sim->order)
    return GT_ENOMEM;
  for (unsigned id = 0; id < n; id++)
    sim->order[id] = id;
  return GT_OK;
}

static int init_mailboxes(gt_sim *sim, char *err, size_t errcap) {
  const gt_sim_config *cfg = &sim->cfg;
  unsigned nclasses = gt_node_class_count(cfg->max_depth);
  for (unsigned i = 0; i < sim->nnodes * GT_LINKS; i++)
    if (gt_mb_init(&sim->boxes[i].acct, cfg->mailbox_bytes * GT_MAILBOX_SCALE, nclasses, NULL,
                   GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER) != GT_OK) {
      snprintf(err, errcap, "--mailbox %lu: too small for the %u packet classes of --max-depth %u",
               (unsigned long)cfg->mailbox_bytes, nclasses, cfg->max_depth);
      return GT_EINVAL;
    }
  return GT_OK;
}

/* Each port's links: its own mailboxes in, its neighbours' out. */
static void wire_links(gt_sim *sim) {
  for (unsigned id = 0; id < sim->nnodes; id++) {
    gt_port *p = &sim->ports[id];
    uint8_t c[3];
    p->sim = sim;
    p->id = id;
    gt_array_node_cell(&sim->base, id, c);
    for (int l = 0; l < GT_LINKS; l++) {
      uint8_t nc[3];
      if (!gt_route_neighbour(sim->cfg.dims, c, l, nc))
        continue;
      unsigned nid = gt_array_node_id(&sim->base, nc);
      /* the neighbour across link l reaches us through its opposite link */
      p->in[l] = &sim->boxes[id * GT_LINKS + l];
      p->out[l] = &sim->boxes[nid * GT_LINKS + gt_route_opposite(l)];
    }
  }
}

/* An arena for every node, and the firmware started in it. */
static int start_nodes(gt_sim *sim, char *err, size_t errcap) {
  for (unsigned id = 0; id < sim->nnodes; id++) {
    gt_port *p = &sim->ports[id];
    p->arena = malloc(sim->arena_bytes);
    if (!p->arena)
      return GT_ENOMEM;
    p->node = gt_node_init(p->arena, sim->arena_bytes, p);
    if (!p->node) {
      snprintf(err, errcap, "--node-ram %lu: too small for the node's own state",
               (unsigned long)sim->cfg.node_ram);
      return GT_EINVAL;
    }
  }
  return GT_OK;
}

static void sim_destroy(gt_array *a);

int gt_sim_create(const gt_sim_config *cfg, gt_array **out, char *err, size_t errcap) {
  uint32_t arena_bytes;
  int rc = check_config(cfg, &arena_bytes, err, errcap);
  if (rc != GT_OK)
    return rc;
  gt_sim *sim = calloc(1, sizeof *sim);
  if (!sim) {
    snprintf(err, errcap, "out of memory");
    return GT_ENOMEM;
  }
  sim->cfg = *cfg;
  sim->nnodes = (unsigned)cfg->dims[0] * cfg->dims[1] * cfg->dims[2];
  sim->arena_bytes = arena_bytes;
  sim->rng = cfg->seed;
  gt_array_init(&sim->base, &sim_ops, sim->nnodes, cfg->dims);
  if ((rc = alloc_tables(sim)) == GT_OK && (rc = init_mailboxes(sim, err, errcap)) == GT_OK) {
    wire_links(sim);
    rc = start_nodes(sim, err, errcap);
  }
  if (rc == GT_ENOMEM)
    snprintf(err, errcap, "out of memory creating %u nodes of %lu bytes of arena each", sim->nnodes,
             (unsigned long)arena_bytes);
  if (rc != GT_OK) {
    sim_destroy(&sim->base);
    return rc;
  }
  *out = &sim->base;
  return GT_OK;
}

static void free_queue(host_queue *q) {
  for (host_msg *m = q->head, *nx; m; m = nx) {
    nx = m->next;
    free(m);
  }
  q->head = q->tail = NULL;
}

static void sim_destroy(gt_array *a) {
  gt_sim *sim = (gt_sim *)a;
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

/* ---------------- the host's side ---------------- */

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

static int sim_host_send(gt_array *a, unsigned id, const uint8_t *msg, size_t len) {
  return queue_push(&((gt_sim *)a)->ports[id].to_node, msg, len);
}

static int sim_host_recv(gt_array *a, unsigned id, uint8_t *buf, size_t cap) {
  return queue_pop(&((gt_sim *)a)->ports[id].to_host, buf, cap);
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
    unsigned j = (unsigned)(gt_splitmix64(&sim->rng) % k), t = sim->order[k - 1];
    sim->order[k - 1] = sim->order[j];
    sim->order[j] = t;
  }
}

static uint64_t sim_run(gt_array *a, unsigned rounds) {
  gt_sim *sim = (gt_sim *)a;
  uint64_t work = 0;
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
        steps = 1 + (int)(gt_splitmix64(&sim->rng) % (2 * STEPS_PER_TURN));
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

static uint32_t sim_mailbox_peak(const gt_array *a, unsigned id) {
  const gt_sim *sim = (const gt_sim *)a;
  uint32_t peak = 0;
  for (int l = 0; l < GT_LINKS; l++) {
    const mailbox *mb = &sim->boxes[id * GT_LINKS + l];
    if (mb->acct.peak > peak)
      peak = mb->acct.peak;
  }
  return peak / GT_MAILBOX_SCALE;
}

static void sim_schedule_stats(const gt_array *a, uint64_t *delayed, uint64_t *rounds) {
  const gt_sim *sim = (const gt_sim *)a;
  *delayed = sim->delayed;
  *rounds = sim->delay_rounds;
}

static uint64_t sim_mailbox_into(const gt_array *a, unsigned id, uint32_t per_link[6]) {
  const gt_sim *sim = (const gt_sim *)a;
  uint64_t total = 0;
  for (int l = 0; l < GT_LINKS; l++) {
    per_link[l] = sim->boxes[id * GT_LINKS + l].acct.used / GT_MAILBOX_SCALE;
    total += per_link[l];
  }
  return total;
}

/* every node is stepped in every round: a run that moves nothing is a
 * stall (stall_is_exact); host messages pass whole (no line_stats) */
static const gt_array_ops sim_ops = {
    .host_send = sim_host_send,
    .host_recv = sim_host_recv,
    .run = sim_run,
    .mailbox_peak = sim_mailbox_peak,
    .mailbox_into = sim_mailbox_into,
    .schedule_stats = sim_schedule_stats,
    .destroy = sim_destroy,
    .stall_is_exact = 1,
};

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
    uint64_t r = gt_splitmix64(&sim->rng);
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
