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

typedef struct gt_sim gt_sim;

typedef struct {
  uint8_t dims[3];        /* cells per axis; square arrays have dims[2] == 1 */
  uint32_t node_ram;      /* memory budget per node, bytes */
  uint32_t mailbox_bytes; /* per direction per link */
  unsigned max_depth;     /* sets the mailbox classes */
} gt_sim_config;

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

/* Let every node run: up to 'rounds' rounds in which each node takes up to
 * a few steps; stops early when every node is idle. Returns the number of
 * steps that moved something (0 after many rounds with packets waiting
 * means no packet could move: a stall). */
uint64_t gt_sim_run(gt_sim *sim, unsigned rounds);

/* Peak bytes ever held by any mailbox into node id. */
uint32_t gt_sim_mailbox_peak(const gt_sim *sim, unsigned id);
/* Bytes in all link mailboxes right now (0 when the array is drained). */
uint64_t gt_sim_mailbox_bytes(const gt_sim *sim);

#endif
