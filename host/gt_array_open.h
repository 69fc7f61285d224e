/*
 * gt_array_open.h - open an array by transport: the one place the host
 * chooses a backend (sim/gt_array.h lists them).
 */
#ifndef GT_ARRAY_OPEN_H
#define GT_ARRAY_OPEN_H

#include <stddef.h>
#include <stdint.h>
#include "gt_array.h"
#include "gt_lineops.h"

enum {
  GT_TRANSPORT_SIM = 0,   /* every node in this process (the default) */
  GT_TRANSPORT_PROCS = 1, /* a process per node: node_argv names the program */
  GT_TRANSPORT_LINES = 2, /* only host lines (serial ports, a bridge): lines */
};

typedef struct {
  int transport;
  uint8_t dims[3];              /* cells per axis; square arrays have dims[2] == 1 */
  uint32_t node_ram;            /* memory budget per node, bytes */
  uint32_t mailbox_bytes;       /* per direction per link */
  unsigned max_depth;           /* sets the mailbox classes */
  const char *const *node_argv; /* GT_TRANSPORT_PROCS: program and leading arguments */
  gt_line_ops *lines;           /* GT_TRANSPORT_LINES: one per node, taken over */
  uint32_t line_timeout_ms;     /* host lines: a node silent this long has failed (0: 20 s) */
  /* GT_TRANSPORT_SIM only (gt_sim_config): the schedule, and a node to freeze */
  int schedule;
  uint64_t seed;
  unsigned freeze_node;
  uint64_t freeze_round;
  unsigned threads; /* 0: one per core */
  int timing;       /* GT_TIMING_* (gt_sim.h) */
  uint32_t baud;    /* the modelled host lines (0: the default) */
  uint32_t quantum; /* window length (0: the default) */
} gt_array_config;

/* The array in *out: GT_OK; or, with a message in err, GT_EINVAL (the
 * configuration cannot be built), GT_ENOMEM (not the memory for it), or
 * GT_ESYS (node processes could not be started). GT_TRANSPORT_LINES:
 * cfg->lines is taken over whatever the outcome. gt_exit_status
 * (gt_errors.h) maps the code to the exit status. */
int gt_array_open(const gt_array_config *cfg, gt_array **out, char *err, size_t errcap);

#endif
