/*
 * gt_sim.h - the in-process simulator of the board array: n x n (square)
 * or n x n x n (cubic) nodes, each running the node firmware on its own
 * arena, joined by one-way 4 KB mailboxes per direction per link, each
 * with a host link. The simulator is the backplane: it owns the mailboxes
 * and the host-link queues and decides which node runs when. The host
 * drives it through the array interface (gt_array.h).
 */
#ifndef GT_SIM_H
#define GT_SIM_H

#include <stddef.h>
#include <stdint.h>
#include "gt_array.h"

enum {
  GT_SCHEDULE_ROUND_ROBIN = 0, /* nodes in id order, every packet seen at once */
  GT_SCHEDULE_RANDOM = 1,      /* --schedule random: see gt_sim_config.seed */
};

typedef struct {
  uint8_t dims[3];        /* cells per axis; square arrays have dims[2] == 1 */
  uint32_t node_ram;      /* memory budget per node, bytes */
  uint32_t mailbox_bytes; /* per direction per link */
  unsigned max_depth;     /* sets the mailbox classes */
  /* GT_SCHEDULE_RANDOM: each round runs the nodes in a fresh random
   * order, each for a random number of steps (some not at all), and every
   * packet sits in its mailbox for a random number of rounds (0..63, FIFO
   * per mailbox) before the receiver can see it; all drawn from 'seed'.
   * The image must not depend on any of it. */
  int schedule;
  uint64_t seed;
  /* Fault injection (--freeze-node N@R): node freeze_node + 1 (0: none)
   * is never stepped again from round freeze_round on, as a board that
   * hangs: nothing it holds moves, and its mailboxes fill and never
   * drain. For testing what the host says. */
  unsigned freeze_node;
  uint64_t freeze_round;
  /* Threads to run the nodes on (0: one per core). Nothing depends on it:
   * within a window nodes see only what was there at its start. */
  unsigned threads;
  /* GT_TIMING_NONE: every step takes one unit of time; GT_TIMING_68000:
   * what it takes a 10 MHz 68000 (sim/gt_timing.h), the host lines at
   * 'baud'. */
  int timing;
  uint32_t baud;
  /* window length, in the clock's units (0: the default of the timing) */
  uint32_t quantum;
} gt_sim_config;

enum { GT_TIMING_NONE = 0, GT_TIMING_68000 = 1 };

/* Default windows: 8 steps untimed (the old round-robin turn), 20,000
 * cycles (2 ms) on the 68000 clock (docs/timing.md: why, and the error). */
#define GT_SIM_QUANTUM_STEPS 8u
#define GT_SIM_QUANTUM_68000 20000u

/* The array in *out: GT_OK; or, with a message in err, GT_EINVAL (the
 * configuration cannot be built: shape, --node-ram, --mailbox for the
 * packet classes) or GT_ENOMEM (this machine has not the memory for the
 * nodes' arenas and mailboxes). */
int gt_sim_create(const gt_sim_config *cfg, gt_array **out, char *err, size_t errcap);

#endif
