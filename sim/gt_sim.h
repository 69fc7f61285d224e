/*
 * gt_sim.h - the in-process simulator of the board array: n x n (square)
 * or n x n x n (cubic) nodes, each running the node firmware on its own
 * arena, joined by one-way 4 KB mailboxes per direction per link, each
 * with a host link. The simulator is the backplane: it owns the mailboxes
 * and the host-link queues and decides which node runs when.
 */
#ifndef GT_SIM_H
#define GT_SIM_H

#include <stddef.h>
#include <stdint.h>
#include "gt_hostlink.h"
#include "gt_remote.h"

typedef struct gt_sim gt_sim;

enum {
  GT_TRANSPORT_SIM = 0,   /* every node in this process (the default) */
  GT_TRANSPORT_PROCS = 1, /* a process per node: node_argv names the program */
  GT_TRANSPORT_LINES = 2, /* only host lines (serial ports, a bridge): lines */
};

enum {
  GT_SCHEDULE_ROUND_ROBIN = 0, /* nodes in id order, every packet seen at once */
  GT_SCHEDULE_RANDOM = 1,      /* --schedule random: see gt_sim_config.seed */
};

typedef struct {
  int transport;
  const char *const *node_argv; /* GT_TRANSPORT_PROCS: program and leading arguments */
  uint8_t dims[3];              /* cells per axis; square arrays have dims[2] == 1 */
  uint32_t node_ram;            /* memory budget per node, bytes */
  uint32_t mailbox_bytes;       /* per direction per link */
  unsigned max_depth;           /* sets the mailbox classes */
  gt_line_ops *lines;           /* GT_TRANSPORT_LINES: one per node, taken over by the sim */
  uint32_t line_timeout_ms;     /* a node silent this long has failed (0: the default) */
  /* In-process arrays only. GT_SCHEDULE_RANDOM: each round runs the nodes
   * in a fresh random order, each for a random number of steps (some not
   * at all), and every packet sits in its mailbox for a random number of
   * rounds (0..63, FIFO per mailbox) before the receiver can see it; all
   * drawn from 'seed'. The image must not depend on any of it. */
  int schedule;
  uint64_t seed;
  /* Fault injection (in-process arrays, --freeze-node N@R): node
   * freeze_node + 1 (0: none) is never stepped again from round
   * freeze_round on, as a board that hangs: nothing it holds moves, and
   * its mailboxes fill and never drain. For testing what the host says. */
  unsigned freeze_node;
  uint64_t freeze_round;
} gt_sim_config;

/* splitmix64: the next number of the stream kept in *state (any seed
 * gives a full-quality stream). Shared by the random schedule and the
 * fault injection of `gridtrace array`. */
uint64_t gt_sim_random(uint64_t *state);

/* NULL on failure, with a message in err. */
gt_sim *gt_sim_create(const gt_sim_config *cfg, char *err, size_t errcap);
void gt_sim_destroy(gt_sim *sim);
unsigned gt_sim_node_count(const gt_sim *sim);
void gt_sim_node_cell(const gt_sim *sim, unsigned id, uint8_t cell[3]);
unsigned gt_sim_node_id(const gt_sim *sim, const uint8_t cell[3]);

/* Host side of node id's host link. recv returns the message length, 0 if
 * none is waiting, or a negative code if cap is too small. */
int gt_sim_host_send(gt_sim *sim, unsigned id, const uint8_t *msg, size_t len);
int gt_sim_host_recv(gt_sim *sim, unsigned id, uint8_t *buf, size_t cap);

/* Write every host message from now on to dir/node-ID.to (host to node)
 * and dir/node-ID.from (node to host), each as a u16 big-endian length
 * and the bytes: what a bench engineer replays over a serial line. */
int gt_sim_trace(gt_sim *sim, const char *dir, char *err, size_t errcap);

/* Let every node run: up to 'rounds' rounds in which each node takes up to
 * a few steps; stops early when every node is idle. Returns the number of
 * steps that moved something (0 after many rounds with packets waiting
 * means no packet could move: a stall). */
uint64_t gt_sim_run(gt_sim *sim, unsigned rounds);

/* Non-zero once a node process broke a rule or stopped; err says which. */
int gt_sim_failed(gt_sim *sim, char *err, size_t errcap);
/* 1 if a run of gt_sim_run that moved nothing proves a stall (in-process:
 * every node was stepped); 0 for node processes, which may just be slow. */
int gt_sim_stall_is_exact(const gt_sim *sim);

/* Counters of the host's end of node id's host line: 1, or 0 when the
 * host messages pass whole (the in-process simulator). */
int gt_sim_line_stats(const gt_sim *sim, unsigned id, gt_hl_stats *out);
/* The line node id is reached on ("/dev/pts/4"), or NULL. */
const char *gt_sim_line_name(const gt_sim *sim, unsigned id);

/* Peak bytes ever held by any mailbox into node id. */
uint32_t gt_sim_mailbox_peak(const gt_sim *sim, unsigned id);
/* Bytes in all link mailboxes right now (0 when the array is drained). */
uint64_t gt_sim_mailbox_bytes(const gt_sim *sim);
/* --schedule random: packets that had to wait in a mailbox before their
 * receiver could see them, and the rounds they waited in all. */
void gt_sim_schedule_stats(const gt_sim *sim, uint64_t *delayed, uint64_t *rounds);
/* In-process arrays: bytes waiting right now in the mailboxes into node id,
 * per link (0 where there is no neighbour); the total. */
uint64_t gt_sim_mailbox_into(const gt_sim *sim, unsigned id, uint32_t per_link[6]);

#endif
