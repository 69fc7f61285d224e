/*
 * gt_timing.h - the boards' clock: what a node's step costs on a 10 MHz
 * 68000, and what a message costs on its RS-232 host line.
 *
 * A step is charged by how the node's work counters (gt_node_work,
 * firmware/gt_node.h) moved during it: cycles = sum over the counters of
 * (their increase) x (cycles per unit). The table of cycles per unit is
 * measured on the real 68000 image, not guessed: `make bench-68k` runs the
 * node image under Musashi and fits it (sim/gt_cost_68000.c, generated and
 * checked in, so the simulator needs no emulator). Everything here is
 * integer arithmetic: the clock is the same on every machine.
 */
#ifndef GT_TIMING_H
#define GT_TIMING_H

#include <stddef.h>
#include <stdint.h>
#include "gt_node.h"

/* gt_node_work is all uint32_t counters, in this order. */
#define GT_WORK_FIELDS (sizeof(gt_node_work) / sizeof(uint32_t))

typedef struct {
  const char *source; /* how the numbers were made (for --stats) */
  uint32_t hz;        /* the node's clock */
  /* cycles per unit of each gt_node_work counter, in its field order;
   * [0] (steps) is what every gt_node_step costs (polling the host line
   * and the inputs) */
  uint32_t per[GT_WORK_FIELDS];
} gt_cost_table;

/* The Calgary board: an MC68000 at 10 MHz (sim/gt_cost_68000.c). */
extern const gt_cost_table gt_cost_68000;

/* The counters as an array, for the field order above. */
void gt_work_values(const gt_node_work *w, uint32_t out[GT_WORK_FIELDS]);
/* Their names, as in --stats ("tests_sphere", ...). */
const char *gt_work_field_name(unsigned i);

/* Cycles of the work between two readings of one node's counters. */
uint64_t gt_timing_step(const gt_cost_table *t, const gt_node_work *before,
                        const gt_node_work *after);

/* The paper's host line: RS-232 at 9600 baud, 10 bits a byte (start, 8
 * data, stop). docs/timing.md says why this rate. */
#define GT_TIMING_BAUD_DEFAULT 9600u

/* Bytes a host message of len bytes puts on the line: the host-line
 * protocol's fragments (gt_hostlink.h), each framed (gt_frame.h). */
uint64_t gt_timing_line_bytes(size_t len);
/* Node cycles (at t->hz) for 'bytes' bytes at 'baud'. */
uint64_t gt_timing_line_cycles(const gt_cost_table *t, uint32_t baud, uint64_t bytes);

#endif
