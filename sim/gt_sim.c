/*
 * gt_sim.c - the in-process array (a backend of gt_array.h) and its port
 * (gt_port.h) for the node firmware: an event-driven simulation in windows
 * of time, on one or more threads, with a clock per node.
 *
 * Time. Every node has its own clock. A step costs what the node's work
 * counters say (sim/gt_timing.h: 68000 cycles) or, untimed, one unit. A
 * packet a step sends arrives when that step ends; a node with nothing to
 * do, or only packets whose outputs are full, is not stepped again until
 * something arrives or room is released (it waits, idle or blocked, and its
 * clock jumps to the moment of that event).
 *
 * Windows. The array runs in windows [T, T + quantum): in a window every
 * node whose clock is inside it steps until its clock leaves it, seeing only
 * what had reached it by the window's start; what it sends, and the room it
 * releases, are handed over at the window's end (the barrier) with their
 * times. So within a window nodes are independent: they run on any number
 * of threads in any order and the result, clocks included, is the same.
 * Windows where nothing can happen are skipped.
 *
 * --schedule random keeps its meaning (docs/robustness.md): each node runs
 * a random number of steps per window and every packet is held a random
 * number of windows on the wire, from per-node streams of one seed.
 */
#include "gt_sim.h"
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_random.h"
#include "gt_route.h"
#include "gt_timing.h"
#include "gt_wire.h"

#define INLINE_BYTES 96
#define NEVER UINT64_MAX
/* random schedule: at most this many steps per node per window */
#define RANDOM_MAX_STEPS 16
/* timeline: buckets per node before they are merged in pairs */
#define TIMELINE_BUCKETS 1024u

typedef struct {
  uint8_t inline_bytes[INLINE_BYTES];
  uint8_t *heap;   /* the bytes when there are more than INLINE_BYTES */
  uint64_t arrive; /* the receiver's time from which it is there */
  uint32_t len, chain;
  uint16_t cls;
  uint8_t in_res;
} mail_entry;

typedef struct {
  uint64_t at;
  uint32_t len;
  uint16_t cls;
  uint8_t in_res;
} release_rec;

/* Entries e[head, head + count) of an array of cap: a packet leaving from
 * near either end moves only the entries on that side (mailboxes hold a
 * hundred packets and more, and most leave from near the front). */
typedef struct {
  mail_entry *e;
  uint32_t head, count, cap;
} entry_list;

static mail_entry *entry_at(const entry_list *l, uint32_t k) {
  return &l->e[l->head + k];
}

static uint8_t *entry_bytes(mail_entry *e) {
  return e->heap ? e->heap : e->inline_bytes;
}

/* One direction of one link. The receiver owns 'in' (entries it can see,
 * [0, visible) having arrived by its clock) and 'releases' (room it gave
 * back this window); the sender owns 'acct' (room as it knows it) and
 * 'sent' (this window's packets). The barrier moves 'sent' to 'in' and
 * applies 'releases' to 'acct'. Arrival times never decrease along a link,
 * so it stays FIFO. */
typedef struct {
  gt_mailbox_acct acct;
  entry_list in, sent;
  uint32_t visible;
  release_rec *releases;
  uint32_t nreleases, releases_cap;
  uint64_t last_arrive; /* the sender's: the latest arrival it stamped */
  uint64_t packets, bytes;
  uint64_t fill_area, fill_t; /* bytes held x time, up to fill_t */
} mailbox;

typedef struct host_msg {
  struct host_msg *next;
  uint64_t arrive;
  size_t len;
  uint8_t bytes[];
} host_msg;

typedef struct {
  host_msg *head, *tail;
  uint64_t line_free; /* when the line has sent what it holds */
  uint64_t bytes, busy;
} host_queue;

enum { RUNNING = 0, WAIT_IDLE = 1, WAIT_BLOCKED = 2 };

typedef struct gt_sim gt_sim;

struct gt_port {
  gt_sim *sim;
  unsigned id;
  mailbox *in[GT_LINKS]; /* NULL at the array's edge */
  mailbox *out[GT_LINKS];
  host_queue to_node, to_host;
  gt_node *node;
  uint8_t *arena;
  unsigned changed; /* GT_PORT_* bits, see gt_port_changed */
  /* the clock */
  uint64_t clock;
  int state;     /* RUNNING, or waiting (since its clock) */
  uint64_t wake; /* earliest event that ends the wait (NEVER: none known) */
  uint64_t busy, blocked, idle, steps;
  uint64_t rng;                 /* random schedule */
  uint32_t step_sent[GT_LINKS]; /* sent[].count before this step (links in step_links) */
  /* bit l: out[l] got a packet in this step (step_sent[l] is set), so that
   * stamping the step reads only the links it sent on */
  uint8_t step_links;
  /* bit l: in[l] may hold packets not visible yet (every mailbox with
   * visible < in.count has its bit), so that a step looks only there */
  uint8_t hidden;
  host_msg *step_reply; /* first reply of this step */
  uint64_t worked;      /* steps that moved something, this window */
  uint32_t load;        /* how much it did in its last window (node_load), for the order */
  int trying;           /* last step returned GT_STEP_TRYING */
  uint32_t (*timeline)[3];
};

struct gt_sim {
  gt_array base; /* first: the host holds a gt_sim as its gt_array */
  gt_sim_config cfg;
  unsigned nnodes;
  uint32_t arena_bytes; /* per node */
  gt_port *ports;
  mailbox *boxes; /* 6 per node: boxes[id*6 + link] is the mailbox INTO id from 'link' */
  const gt_cost_table *cost;
  uint64_t quantum;
  uint64_t now;    /* the start of the next window: the host's time */
  uint64_t window; /* windows run */
  uint64_t delayed, delay_rounds;
  uint64_t next; /* the time of the next event (next_event), NEVER if none */
  /* per node, what choosing a window reads (kept by note_event): its next
   * event (its clock when running, its wake when waiting) and when its
   * first message to the host is off the line (NEVER: none), so that the
   * choice reads two small arrays, not every port */
  uint64_t *ev, *host_ev;
  /* threads */
  unsigned nthreads;
  pthread_t *workers;
  unsigned *run_list; /* this window's nodes */
  unsigned nrun;
  uint64_t window_end;
  atomic_uint next_job;
  atomic_uint phase;    /* bumped to start a window; workers run it */
  atomic_uint finished; /* workers done with the current phase */
  atomic_uint sleepers; /* workers asleep on 'go' (or about to be) */
  atomic_int quit;
  pthread_mutex_t lock; /* workers that stopped spinning sleep on 'go' */
  pthread_cond_t go;
  /* timeline */
  uint64_t tl_bucket;
  int tl_on;
};

static const gt_array_ops sim_ops;
static uint64_t next_event(const gt_sim *sim);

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
  sim->run_list = calloc(n, sizeof *sim->run_list);
  sim->ev = calloc(n, sizeof *sim->ev);
  sim->host_ev = malloc(n * sizeof *sim->host_ev);
  if (!sim->ports || !sim->boxes || !sim->run_list || !sim->ev || !sim->host_ev)
    return GT_ENOMEM;
  for (unsigned id = 0; id < n; id++)
    sim->host_ev[id] = NEVER; /* every node starts running at 0: ev 0 */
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
    p->wake = NEVER;
    /* one stream per node, so that no draw depends on which thread ran it */
    p->rng = sim->cfg.seed ^ (0x9e3779b97f4a7c15ull * (id + 1u));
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

static void *worker_main(void *arg);

static int start_threads(gt_sim *sim) {
  unsigned want = sim->cfg.threads;
  if (want == 0) {
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    want = cores > 0 ? (unsigned)cores : 1u;
  }
  if (want > sim->nnodes)
    want = sim->nnodes;
  if (want > 64)
    want = 64;
  sim->nthreads = want ? want : 1u;
  if (sim->nthreads == 1)
    return GT_OK;
  sim->workers = calloc(sim->nthreads - 1, sizeof *sim->workers);
  if (!sim->workers)
    return GT_ENOMEM;
  pthread_mutex_init(&sim->lock, NULL);
  pthread_cond_init(&sim->go, NULL);
  for (unsigned t = 0; t + 1 < sim->nthreads; t++)
    if (pthread_create(&sim->workers[t], NULL, worker_main, sim) != 0) {
      sim->nthreads = t + 1; /* run on the ones that started */
      break;
    }
  return GT_OK;
}

static void sim_destroy(gt_array *a);
static void start_phase(gt_sim *sim);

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
  if (sim->cfg.timing == GT_TIMING_68000 && !sim->cfg.baud)
    sim->cfg.baud = GT_TIMING_BAUD_DEFAULT;
  sim->cost = cfg->timing == GT_TIMING_68000 ? &gt_cost_68000 : NULL;
  sim->quantum = cfg->quantum                     ? cfg->quantum
                 : cfg->timing == GT_TIMING_68000 ? GT_SIM_QUANTUM_68000
                                                  : GT_SIM_QUANTUM_STEPS;
  sim->nnodes = (unsigned)cfg->dims[0] * cfg->dims[1] * cfg->dims[2];
  sim->arena_bytes = arena_bytes;
  gt_array_init(&sim->base, &sim_ops, sim->nnodes, cfg->dims);
  sim->next = 0; /* every node takes a first step at time 0 */
  if ((rc = alloc_tables(sim)) == GT_OK && (rc = init_mailboxes(sim, err, errcap)) == GT_OK) {
    wire_links(sim);
    if ((rc = start_nodes(sim, err, errcap)) == GT_OK)
      rc = start_threads(sim);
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

/* Entry k leaves the list (its bytes freed). */
static void entry_remove(entry_list *l, uint32_t k) {
  free(entry_at(l, k)->heap);
  if (k < l->count / 2) {
    memmove(entry_at(l, 1), entry_at(l, 0), k * sizeof *l->e);
    l->head++;
  } else {
    memmove(entry_at(l, k), entry_at(l, k + 1), (l->count - k - 1) * sizeof *l->e);
  }
  if (--l->count == 0)
    l->head = 0;
}

static void free_queue(host_queue *q) {
  for (host_msg *m = q->head, *nx; m; m = nx) {
    nx = m->next;
    free(m);
  }
  q->head = q->tail = NULL;
}

static void free_entries(entry_list *l) {
  for (uint32_t k = 0; k < l->count; k++)
    free(entry_at(l, k)->heap);
  free(l->e);
}

static void sim_destroy(gt_array *a) {
  gt_sim *sim = (gt_sim *)a;
  if (sim->workers) {
    atomic_store(&sim->quit, 1);
    start_phase(sim);
    for (unsigned t = 0; t + 1 < sim->nthreads; t++)
      pthread_join(sim->workers[t], NULL);
    free(sim->workers);
  }
  for (unsigned id = 0; sim->ports && id < sim->nnodes; id++) {
    free(sim->ports[id].arena);
    free(sim->ports[id].timeline);
    free_queue(&sim->ports[id].to_node);
    free_queue(&sim->ports[id].to_host);
  }
  for (unsigned i = 0; sim->boxes && i < sim->nnodes * GT_LINKS; i++) {
    free_entries(&sim->boxes[i].in);
    free_entries(&sim->boxes[i].sent);
    free(sim->boxes[i].releases);
  }
  free(sim->ports);
  free(sim->boxes);
  free(sim->run_list);
  free(sim->ev);
  free(sim->host_ev);
  free(sim);
}

/* ---------------- the host's side ---------------- */

/* A message of len bytes put on host line q at time 'at': when it has
 * arrived (the line sends one message after the other; at once untimed). */
static uint64_t line_send(gt_sim *sim, host_queue *q, size_t len, uint64_t at) {
  if (!sim->cost)
    return at;
  uint64_t bytes = gt_timing_line_bytes(len);
  uint64_t cycles = gt_timing_line_cycles(sim->cost, sim->cfg.baud, bytes);
  q->line_free = (at > q->line_free ? at : q->line_free) + cycles;
  q->bytes += bytes;
  q->busy += cycles;
  return q->line_free;
}

/* A copy of a message, not queued yet (NULL: out of memory). */
static host_msg *msg_new(const uint8_t *msg, size_t len) {
  host_msg *m = malloc(sizeof *m + len);
  if (m) {
    m->next = NULL;
    m->len = len;
    memcpy(m->bytes, msg, len);
  }
  return m;
}

/* A message onto a host line at time 'at': it arrives when the line has
 * sent it (at once when untimed). */
static int queue_push(gt_sim *sim, host_queue *q, const uint8_t *msg, size_t len, uint64_t at) {
  host_msg *m = msg_new(msg, len);
  if (!m)
    return GT_ENOMEM;
  m->arrive = line_send(sim, q, len, at);
  if (q->tail)
    q->tail->next = m;
  else
    q->head = m;
  q->tail = m;
  return GT_OK;
}

static void queue_drop_head(host_queue *q) {
  host_msg *m = q->head;
  q->head = m->next;
  if (!q->head)
    q->tail = NULL;
  free(m);
}

/* p's entries in sim->ev and sim->host_ev, after its state changed. */
/* The node --freeze-node hangs, plus 1 (0: none, or not yet): from its
 * window on it neither runs nor counts as an event. */
static unsigned frozen_node(const gt_sim *sim) {
  return sim->window >= sim->cfg.freeze_round ? sim->cfg.freeze_node : 0;
}

static void note_event(gt_port *p) {
  p->sim->ev[p->id] = p->state == RUNNING ? p->clock : p->wake;
}

static void note_host(gt_port *p) {
  p->sim->host_ev[p->id] = p->to_host.head ? p->to_host.head->arrive : NEVER;
}

static int sim_host_send(gt_array *a, unsigned id, const uint8_t *msg, size_t len) {
  gt_sim *sim = (gt_sim *)a;
  gt_port *p = &sim->ports[id];
  int rc = queue_push(sim, &p->to_node, msg, len, sim->now);
  if (rc == GT_OK && p->state != RUNNING && p->to_node.tail->arrive < p->wake) {
    p->wake = p->to_node.tail->arrive;
    note_event(p);
  }
  /* The host's message may be the next event. It can only have moved node
   * id's event earlier, and sim->next is exact here (a window ends by
   * computing it; between windows only the host's sends and receives move
   * events, and both keep it so): the minimum with that one node's event is
   * next_event's answer without its walk over every node, which made
   * set-up and every wave of STATUS requests quadratic in the nodes (46% of
   * a 100x100 array's run). */
  if (rc == GT_OK) {
    if (id + 1 != frozen_node(sim) && sim->ev[id] < sim->next)
      sim->next = sim->ev[id];
#ifdef GT_SIM_CHECK_NEXT
    if (sim->next != next_event(sim))
      abort();
#endif
  }
  return rc;
}

static int sim_host_recv(gt_array *a, unsigned id, uint8_t *buf, size_t cap) {
  gt_sim *sim = (gt_sim *)a;
  host_queue *q = &sim->ports[id].to_host;
  host_msg *m = q->head;
  if (!m || m->arrive > sim->now) /* still on the line */
    return 0;
  int len = m->len > cap ? GT_ESHORT : (int)m->len; /* too long: dropped */
  if (len > 0)
    memcpy(buf, m->bytes, m->len);
  queue_drop_head(q);
  note_host(&sim->ports[id]);
  /* the message behind it may still be on the line: an event to come */
  if (q->head && q->head->arrive > sim->now && q->head->arrive < sim->next)
    sim->next = q->head->arrive;
  return len;
}

/* ---------------- the timeline ---------------- */

/* Add [from, to) of state s (0 busy, 1 blocked, 2 idle) to p's buckets,
 * merging them in pairs when time runs past the last one. */
static void timeline_add(gt_port *p, int s, uint64_t from, uint64_t to) {
  gt_sim *sim = p->sim;
  while (from < to) {
    uint64_t b = from / sim->tl_bucket;
    if (b >= TIMELINE_BUCKETS)
      return; /* merged by the barrier before the next window */
    uint64_t end = (b + 1) * sim->tl_bucket;
    if (end > to)
      end = to;
    uint64_t add = end - from;
    p->timeline[b][s] =
        add + p->timeline[b][s] > UINT32_MAX ? UINT32_MAX : p->timeline[b][s] + (uint32_t)add;
    from = end;
  }
}

/* Before a window that could reach past the last bucket: halve the
 * resolution of every node's timeline (same on any thread count). */
static void timeline_fit(gt_sim *sim, uint64_t until) {
  while (until / sim->tl_bucket >= TIMELINE_BUCKETS) {
    for (unsigned id = 0; id < sim->nnodes; id++) {
      uint32_t(*t)[3] = sim->ports[id].timeline;
      for (unsigned b = 0; b < TIMELINE_BUCKETS / 2; b++)
        for (int s = 0; s < 3; s++) {
          uint64_t v = (uint64_t)t[2 * b][s] + t[2 * b + 1][s];
          t[b][s] = v > UINT32_MAX ? UINT32_MAX : (uint32_t)v;
        }
      memset(t[TIMELINE_BUCKETS / 2], 0, sizeof(t[0]) * (TIMELINE_BUCKETS / 2));
    }
    sim->tl_bucket *= 2;
  }
}

/* ---------------- one node in one window ---------------- */

/* Room for one more entry at the end. */
static int entry_room(entry_list *l) {
  if (l->head + l->count == l->cap) {
    if (l->head > 0 && l->head >= l->cap / 2) { /* half of it free at the front: close up */
      memmove(l->e, l->e + l->head, l->count * sizeof *l->e);
      l->head = 0;
    } else {
      uint32_t ncap = l->cap ? l->cap * 2 : 16;
      mail_entry *ne = realloc(l->e, ncap * sizeof *ne);
      if (!ne)
        return GT_ENOMEM;
      l->e = ne;
      l->cap = ncap;
    }
  }
  return GT_OK;
}

static int entry_push(entry_list *l, const uint8_t *bytes, size_t len, uint32_t chain, unsigned cls,
                      uint8_t in_res) {
  if (entry_room(l) != GT_OK)
    return GT_ENOMEM;
  mail_entry *e = entry_at(l, l->count);
  e->heap = NULL;
  if (len > INLINE_BYTES && !(e->heap = malloc(len)))
    return GT_ENOMEM;
  memcpy(entry_bytes(e), bytes, len);
  e->len = (uint32_t)len;
  e->chain = chain;
  e->cls = (uint16_t)cls;
  e->in_res = in_res;
  e->arrive = 0;
  l->count++;
  return GT_OK;
}

/* What has reached p by its clock becomes visible. */
static void refresh_visible(gt_port *p) {
  for (unsigned bits = p->hidden; bits; bits &= bits - 1u) {
    int l = __builtin_ctz(bits);
    mailbox *mb = p->in[l];
    uint32_t was = mb->visible;
    while (mb->visible < mb->in.count && entry_at(&mb->in, mb->visible)->arrive <= p->clock)
      mb->visible++;
    if (mb->visible != was)
      p->changed |= GT_PORT_ARRIVED;
    if (mb->visible == mb->in.count)
      p->hidden &= (uint8_t) ~(1u << l);
  }
}

/* The first time after p's clock at which something already on its way
 * to p arrives (NEVER: nothing is). */
static uint64_t next_arrival(const gt_port *p) {
  uint64_t t = NEVER;
  for (unsigned bits = p->hidden; bits; bits &= bits - 1u) {
    const mailbox *mb = p->in[__builtin_ctz(bits)];
    if (mb->visible < mb->in.count && entry_at(&mb->in, mb->visible)->arrive < t)
      t = entry_at(&mb->in, mb->visible)->arrive;
  }
  if (p->to_node.head && p->to_node.head->arrive < t)
    t = p->to_node.head->arrive;
  return t;
}

static void end_wait(gt_port *p, uint64_t at) {
  if (at > p->clock) {
    uint64_t waited = at - p->clock;
    if (p->state == WAIT_BLOCKED)
      p->blocked += waited;
    else
      p->idle += waited;
    if (p->timeline)
      timeline_add(p, p->state == WAIT_BLOCKED ? 1 : 2, p->clock, at);
    p->clock = at;
  }
  p->state = RUNNING;
  p->wake = NEVER;
}

/* Stamp what the step just made with the time it ended. */
static void stamp_step(gt_port *p) {
  gt_sim *sim = p->sim;
  for (unsigned bits = p->step_links; bits; bits &= bits - 1u) {
    int l = __builtin_ctz(bits);
    mailbox *mb = p->out[l];
    for (uint32_t k = p->step_sent[l]; k < mb->sent.count; k++) {
      mail_entry *e = entry_at(&mb->sent, k);
      uint64_t at = p->clock;
      if (sim->cfg.schedule == GT_SCHEDULE_RANDOM) {
        /* on the wire for 0..3 windows, one packet in four for up to 63 */
        uint64_t r = gt_splitmix64(&p->rng);
        uint64_t windows = (r & 3) ? (r >> 8) % 4 : (r >> 8) % 64;
        at += windows * sim->quantum;
        if (windows) {
          __atomic_fetch_add(&sim->delayed, 1, __ATOMIC_RELAXED);
          __atomic_fetch_add(&sim->delay_rounds, windows, __ATOMIC_RELAXED);
        }
      }
      if (mb->last_arrive > at)
        at = mb->last_arrive; /* never before the packet sent ahead of it */
      e->arrive = at;
      mb->last_arrive = at;
    }
  }
  for (host_msg *m = p->step_reply; m; m = m->next) {
    /* queued with the step's start; the line starts after the step */
    if (sim->cost)
      m->arrive = line_send(sim, &p->to_host, m->len, p->clock);
  }
  p->step_reply = NULL;
}

/* Run node p through the window ending at 'end'. */
static void run_steps(gt_port *p, uint64_t end);
/* A deterministic measure of a node's work, for handing the heaviest node
 * of a window out first: the intersection tests, leaves and packets its
 * steps made, a hit's shading as 16 of them. */
static uint32_t node_load(const gt_node_work *w) {
  return w->tests_sphere + w->tests_polygon + w->tests_cone + w->oct_cells + w->rx_packets +
         w->tx_packets + w->self_packets + 16u * w->hits;
}

static void run_node(gt_port *p, uint64_t end) {
  if (p->sim->nthreads == 1) { /* one thread: the order of a window's nodes costs nothing */
    run_steps(p, end);
  } else {
    uint32_t before = node_load(gt_node_work_of(p->node));
    run_steps(p, end);
    p->load = node_load(gt_node_work_of(p->node)) - before;
  }
  note_event(p);
  note_host(p);
}

static void run_steps(gt_port *p, uint64_t end) {
  gt_sim *sim = p->sim;
  int random = sim->cfg.schedule == GT_SCHEDULE_RANDOM;
  int budget = random ? 1 + (int)(gt_splitmix64(&p->rng) % RANDOM_MAX_STEPS) : -1;
  p->worked = 0;
  for (;;) {
    if (p->state != RUNNING) {
      if (p->wake >= end)
        return;
      end_wait(p, p->wake);
    }
    if (p->clock >= end || budget == 0)
      return;
    refresh_visible(p);
    p->step_links = 0;
    gt_node_work before;
    if (sim->cost)
      before = *gt_node_work_of(p->node);
    int st = gt_node_step(p->node);
    uint64_t cost = sim->cost ? gt_timing_step(sim->cost, &before, gt_node_work_of(p->node)) : 1u;
    if (cost == 0)
      cost = 1; /* time always moves */
    if (p->timeline)
      timeline_add(p, 0, p->clock, p->clock + cost);
    p->clock += cost;
    p->busy += cost;
    p->steps++;
    if (budget > 0)
      budget--;
    stamp_step(p);
    p->trying = st == GT_STEP_TRYING;
    if (st == GT_STEP_WORKED) {
      p->worked++;
      continue;
    }
    if (st == GT_STEP_TRYING)
      continue;
    /* nothing it can do until something happens: wait for the first thing
     * already on its way, or for the barrier to bring news */
    p->state = st == GT_STEP_BLOCKED ? WAIT_BLOCKED : WAIT_IDLE;
    p->wake = next_arrival(p);
  }
}

/* ---------------- threads ---------------- */

static void run_jobs(gt_sim *sim) {
  for (;;) {
    unsigned k = atomic_fetch_add(&sim->next_job, 1);
    if (k >= sim->nrun)
      return;
    run_node(&sim->ports[sim->run_list[k]], sim->window_end);
  }
}

/* A worker spins for the next window (they follow each other closely
 * while a frame runs: the host's thread settles the mailboxes in between,
 * tens of microseconds), then sleeps until the host's thread wakes it, so
 * that an array between frames takes no CPU. Waking a sleeper is a futex
 * call and, on a virtual machine, often far longer than a window: it is
 * worth spinning through any gap a frame makes. */
#define SPIN_BEFORE_SLEEP_NS 2000000u

static inline void cpu_relax(void) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

static uint64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void wait_for_phase(gt_sim *sim, unsigned seen) {
  uint64_t t0 = 0;
  for (unsigned spins = 1; atomic_load(&sim->phase) == seen; spins++) {
    cpu_relax();
    /* Yield now and then: on a machine with more runnable threads than
     * cores the host's thread may be waiting for this very core to settle
     * the window, and a pure spin would hold it off for the whole 2 ms
     * (measured: a 1 s frame took 13 to 21 s under a load of 3 on 2
     * cores). Alone on its core, sched_yield returns at once. */
    if (spins % 64u == 0)
      sched_yield();
    if (spins % 1024u)
      continue;
    uint64_t t = now_ns();
    if (!t0)
      t0 = t;
    else if (t - t0 > SPIN_BEFORE_SLEEP_NS)
      break;
  }
  if (atomic_load(&sim->phase) != seen)
    return;
  /* Sleep. 'sleepers' goes up before the phase is looked at again and the
   * host's thread bumps the phase before it looks at 'sleepers' (both
   * sequentially consistent), so one of the two sees the other: either
   * this worker sees the new phase, or the host's thread broadcasts. */
  pthread_mutex_lock(&sim->lock);
  atomic_fetch_add(&sim->sleepers, 1);
  while (atomic_load(&sim->phase) == seen)
    pthread_cond_wait(&sim->go, &sim->lock);
  atomic_fetch_sub(&sim->sleepers, 1);
  pthread_mutex_unlock(&sim->lock);
}

static void *worker_main(void *arg) {
  gt_sim *sim = arg;
  unsigned seen = 0;
  for (;;) {
    wait_for_phase(sim, seen);
    seen = atomic_load(&sim->phase);
    if (atomic_load(&sim->quit))
      return NULL;
    run_jobs(sim);
    atomic_fetch_add(&sim->finished, 1);
  }
}

/* Start a phase on the workers: those spinning see it at once; only if one
 * sleeps is the futex call made. */
static void start_phase(gt_sim *sim) {
  atomic_fetch_add(&sim->phase, 1);
  if (atomic_load(&sim->sleepers)) {
    pthread_mutex_lock(&sim->lock);
    pthread_cond_broadcast(&sim->go);
    pthread_mutex_unlock(&sim->lock);
  }
}

/* Worth waking the workers for: a window with fewer nodes to run than this
 * runs on the host's thread alone (the result is the same either way):
 * handing a window out costs a few microseconds, a step about one. */
#define PARALLEL_MIN_NODES 32u

static void run_window(gt_sim *sim) {
  atomic_store(&sim->next_job, 0);
  if (sim->nthreads == 1 || sim->nrun < PARALLEL_MIN_NODES) {
    run_jobs(sim);
    return;
  }
  atomic_store(&sim->finished, 0);
  start_phase(sim);
  run_jobs(sim);
  for (unsigned spins = 0; atomic_load(&sim->finished) < sim->nthreads - 1;)
    if (++spins > 2000)
      sched_yield();
    else
      cpu_relax();
}

/* ---------------- the barrier ---------------- */

static void wake_at(gt_port *p, unsigned what, uint64_t t) {
  p->changed |= what;
  if (p->state != RUNNING && t < p->wake) {
    p->wake = t;
    note_event(p);
  }
}

/* Hand over what crossed one mailbox in the window. */
static void settle_mailbox(gt_sim *sim, mailbox *mb, gt_port *receiver, gt_port *sender) {
  /* the bytes it held up to now, as the barrier sees them */
  mb->fill_area += (uint64_t)(mb->acct.used / GT_MAILBOX_SCALE) * (sim->window_end - mb->fill_t);
  mb->fill_t = sim->window_end;
  if (mb->sent.count) {
    for (uint32_t k = 0; k < mb->sent.count; k++) {
      mail_entry *e = entry_at(&mb->sent, k);
      if (entry_room(&mb->in) != GT_OK) {
        /* out of host memory: keep the rest where they are, try next window */
        mb->sent.head += k;
        mb->sent.count -= k;
        return;
      }
      *entry_at(&mb->in, mb->in.count++) = *e; /* its bytes go with it */
      receiver->hidden |= (uint8_t)(1u << (mb - sim->boxes) % GT_LINKS);
      wake_at(receiver, GT_PORT_ARRIVED, e->arrive);
    }
    mb->sent.head = mb->sent.count = 0;
  }
  for (uint32_t k = 0; k < mb->nreleases; k++) {
    release_rec *r = &mb->releases[k];
    gt_mb_release(&mb->acct, r->cls, r->len, r->in_res);
    /* the sender reaches this mailbox through the opposite of the link
     * the receiver has it on */
    wake_at(sender, GT_PORT_ROOM(gt_route_opposite((int)((mb - sim->boxes) % GT_LINKS))), r->at);
  }
  mb->nreleases = 0;
}

static void settle(gt_sim *sim) {
  for (unsigned k = 0; k < sim->nrun; k++) {
    gt_port *p = &sim->ports[sim->run_list[k]];
    for (int l = 0; l < GT_LINKS; l++) {
      if (p->out[l] && (p->out[l]->sent.count || p->out[l]->nreleases)) {
        mailbox *mb = p->out[l];
        gt_port *rx = &sim->ports[(mb - sim->boxes) / GT_LINKS];
        settle_mailbox(sim, mb, rx, p);
      }
      if (p->in[l] && (p->in[l]->sent.count || p->in[l]->nreleases)) {
        mailbox *mb = p->in[l];
        gt_port *tx = &sim->ports[(p->out[l] - sim->boxes) / GT_LINKS];
        settle_mailbox(sim, mb, p, tx);
      }
    }
  }
}

/* The time of the next thing that can happen: a running node's clock, a
 * waiting one's wake, a message on a host line. */
static uint64_t next_event(const gt_sim *sim) {
  uint64_t t = NEVER;
  const uint64_t *ev = sim->ev, *host_ev = sim->host_ev;
  unsigned frozen = frozen_node(sim);
  for (unsigned id = 0; id < sim->nnodes; id++) {
    if (id + 1 == frozen)
      continue;
    if (ev[id] < t)
      t = ev[id];
    if (host_ev[id] < t && host_ev[id] > sim->now)
      t = host_ev[id];
  }
  return t;
}

/* One window: pick the nodes that can run in it, run them, settle.
 * Returns the steps that moved something (and the host messages that
 * reached the host). */
static uint64_t one_window(gt_sim *sim, int *any_trying) {
  uint64_t t = sim->next;
  if (t == NEVER)
    return 0;
  uint64_t start = t > sim->now ? t - t % sim->quantum : sim->now;
  uint64_t end = start + sim->quantum;
  if (sim->tl_on)
    timeline_fit(sim, end + 64u * sim->quantum);
  sim->nrun = 0;
  unsigned frozen = frozen_node(sim);
  for (unsigned id = 0; id < sim->nnodes; id++)
    if (sim->ev[id] < end && id + 1 != frozen) /* frozen: hung, see gt_sim_config */
      sim->run_list[sim->nrun++] = id;
  sim->window_end = end;
  if (sim->nthreads > 1 && sim->nrun >= PARALLEL_MIN_NODES) {
    /* the node that worked most in its last window goes first: a window
     * waits for its slowest thread, and one heavy node taken last would
     * leave the other threads nothing to do beside it (the order changes
     * nothing else: within a window nodes see only its start) */
    unsigned heavy = 0;
    for (unsigned k = 1; k < sim->nrun; k++)
      if (sim->ports[sim->run_list[k]].load > sim->ports[sim->run_list[heavy]].load)
        heavy = k;
    unsigned first = sim->run_list[0];
    sim->run_list[0] = sim->run_list[heavy];
    sim->run_list[heavy] = first;
  }
  run_window(sim);
  uint64_t work = 0;
  *any_trying = 0;
  for (unsigned k = 0; k < sim->nrun; k++) {
    gt_port *p = &sim->ports[sim->run_list[k]];
    work += p->worked;
    *any_trying |= p->trying && p->state == RUNNING;
  }
  settle(sim);
  /* replies that reach the host within the window count as movement */
  for (unsigned id = 0; id < sim->nnodes; id++) {
    uint64_t h = sim->host_ev[id];
    if (h >= sim->now && h < end && h > 0 && h != NEVER)
      work++;
  }
  sim->now = end;
  sim->window++;
  sim->next = next_event(sim);
  return work;
}

static uint64_t sim_run(gt_array *a, unsigned rounds) {
  gt_sim *sim = (gt_sim *)a;
  uint64_t work = 0;
  /* Past the windows asked for, keep going while nothing has moved yet but
   * some node still has untried packets: a return of 0 then means every
   * node waits with nothing on its way to it, so the host's stall
   * diagnostic is exact. */
  int trying = 0;
  for (unsigned r = 0;; r++) {
    int pending = trying || sim->next != NEVER;
    if (!pending || (r >= rounds && work))
      break;
    work += one_window(sim, &trying);
  }
  return work;
}

/* ---------------- what the host can ask ---------------- */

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

static int sim_clock(const gt_array *a, gt_array_clock *out) {
  const gt_sim *sim = (const gt_sim *)a;
  out->timed = sim->cost != NULL;
  out->hz = sim->cost ? sim->cost->hz : 0;
  out->baud = sim->cost ? sim->cfg.baud : 0;
  out->quantum = (uint32_t)sim->quantum;
  out->threads = sim->nthreads;
  out->now = sim->now;
  out->windows = sim->window;
  out->source = sim->cost ? sim->cost->source : "one unit per step";
  return 1;
}

static int sim_node_time(const gt_array *a, unsigned id, gt_array_node_time *out) {
  const gt_sim *sim = (const gt_sim *)a;
  const gt_port *p = &sim->ports[id];
  memset(out, 0, sizeof *out);
  out->busy = p->busy;
  out->blocked = p->blocked;
  out->idle = p->idle;
  /* a wait still going on counts up to the array's time */
  if (p->state != RUNNING && sim->now > p->clock)
    *(p->state == WAIT_BLOCKED ? &out->blocked : &out->idle) += sim->now - p->clock;
  out->steps = p->steps;
  for (int l = 0; l < GT_LINKS; l++)
    if (p->out[l]) {
      out->link[l].packets = p->out[l]->packets;
      out->link[l].bytes = p->out[l]->bytes;
      out->link[l].fill_area =
          p->out[l]->fill_area +
          (uint64_t)(p->out[l]->acct.used / GT_MAILBOX_SCALE) * (sim->now - p->out[l]->fill_t);
    }
  out->line_to_node_bytes = p->to_node.bytes;
  out->line_to_host_bytes = p->to_host.bytes;
  out->line_to_node_busy = p->to_node.busy;
  out->line_to_host_busy = p->to_host.busy;
  return 1;
}

static int sim_timeline_start(gt_array *a) {
  gt_sim *sim = (gt_sim *)a;
  for (unsigned id = 0; id < sim->nnodes; id++) {
    gt_port *p = &sim->ports[id];
    if (!p->timeline && !(p->timeline = calloc(TIMELINE_BUCKETS, sizeof *p->timeline)))
      return GT_ENOMEM;
  }
  sim->tl_bucket = sim->quantum;
  sim->tl_on = 1;
  return GT_OK;
}

static int sim_timeline(const gt_array *a, unsigned id, gt_array_timeline *out) {
  const gt_sim *sim = (const gt_sim *)a;
  const gt_port *p = &sim->ports[id];
  if (!p->timeline)
    return 0;
  out->bucket_len = sim->tl_bucket;
  out->buckets = (unsigned)((sim->now + sim->tl_bucket - 1) / sim->tl_bucket);
  if (out->buckets > TIMELINE_BUCKETS)
    out->buckets = TIMELINE_BUCKETS;
  out->state = (const uint32_t(*)[3])p->timeline;
  return 1;
}

/* every node that can run is run in every window: a run that moves
 * nothing is a stall (stall_is_exact); host messages pass whole (no
 * line_stats) */
static const gt_array_ops sim_ops = {
    .host_send = sim_host_send,
    .host_recv = sim_host_recv,
    .run = sim_run,
    .mailbox_peak = sim_mailbox_peak,
    .mailbox_into = sim_mailbox_into,
    .schedule_stats = sim_schedule_stats,
    .clock = sim_clock,
    .node_time = sim_node_time,
    .timeline_start = sim_timeline_start,
    .timeline = sim_timeline,
    .destroy = sim_destroy,
    .stall_is_exact = 1,
};

/* ---------------- the port, as the node firmware sees it ---------------- */

unsigned gt_port_rx_count(gt_port *p, int link) {
  return p->in[link] ? p->in[link]->visible : 0;
}

unsigned gt_port_rx_ready(gt_port *p) {
  unsigned m = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (p->in[l] && p->in[l]->visible)
      m |= 1u << l;
  return m;
}

int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain) {
  mailbox *mb = p->in[link];
  if (!mb || i >= mb->visible)
    return GT_EINVAL;
  mail_entry *e = entry_at(&mb->in, i);
  *bytes = entry_bytes(e);
  *len = e->len;
  *chain = e->chain;
  return GT_OK;
}

void gt_port_rx_remove(gt_port *p, int link, unsigned i) {
  mailbox *mb = p->in[link];
  if (!mb || i >= mb->visible)
    return;
  mail_entry *e = entry_at(&mb->in, i);
  /* the room goes back to the sender at the barrier, stamped with the
   * time this step started (the step's cost is not known yet; the barrier
   * is later than that anyway) */
  if (mb->nreleases == mb->releases_cap) {
    uint32_t ncap = mb->releases_cap ? mb->releases_cap * 2 : 16;
    release_rec *nr = realloc(mb->releases, ncap * sizeof *nr);
    if (!nr)
      return; /* stays: the node tries again (out of host memory) */
    mb->releases = nr;
    mb->releases_cap = ncap;
  }
  release_rec *r = &mb->releases[mb->nreleases++];
  r->at = p->clock;
  r->cls = e->cls;
  r->len = e->len;
  r->in_res = e->in_res;
  entry_remove(&mb->in, i);
  mb->visible--;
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
  uint8_t in_res;
  if (gt_mb_admit(&mb->acct, cls, (unsigned)len, &in_res) != GT_OK)
    return GT_EFULL;
  if (!(p->step_links >> link & 1u)) { /* the step's first packet on this link */
    p->step_links |= (uint8_t)(1u << link);
    p->step_sent[link] = mb->sent.count;
  }
  if (entry_push(&mb->sent, bytes, len, chain, cls, in_res) != GT_OK) {
    gt_mb_release(&mb->acct, cls, (unsigned)len, in_res);
    return GT_ENOMEM;
  }
  mb->packets++;
  mb->bytes += len;
  return GT_OK;
}

unsigned gt_port_changed(gt_port *p) {
  unsigned c = p->changed;
  p->changed = 0;
  return c;
}

int gt_port_host_peek(gt_port *p, const uint8_t **msg) {
  host_msg *m = p->to_node.head;
  if (!m || m->arrive > p->clock)
    return 0;
  *msg = m->bytes;
  return (int)m->len;
}

int gt_port_host_restarted(gt_port *p) {
  (void)p;
  return 0; /* one session: messages pass whole */
}

void gt_port_host_done(gt_port *p) {
  if (p->to_node.head && p->to_node.head->arrive <= p->clock)
    queue_drop_head(&p->to_node);
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  host_queue *q = &p->to_host;
  host_msg *m = msg_new(msg, len);
  if (!m)
    return GT_ENOMEM;
  m->arrive = NEVER; /* stamped when the step ends (stamp_step) */
  if (!p->sim->cost)
    m->arrive = 0;
  if (q->tail)
    q->tail->next = m;
  else
    q->head = m;
  q->tail = m;
  if (!p->step_reply)
    p->step_reply = m;
  return GT_OK;
}

int gt_port_host_room(gt_port *p) {
  (void)p;
  return 1; /* the line's time is charged to the message, not the node */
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
