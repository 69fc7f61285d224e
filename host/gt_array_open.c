/*
 * gt_array_open.c - the array backends by transport (see gt_array_open.h).
 */
#include "gt_array_open.h"
#include <stdio.h>
#include <string.h>
#include "gt_procs.h"
#include "gt_remote.h"
#include "gt_sim.h"
#include "gt_wire.h"

static int open_sim(const gt_array_config *cfg, gt_array **out, char *err, size_t errcap) {
  gt_sim_config sc = {.node_ram = cfg->node_ram,
                      .mailbox_bytes = cfg->mailbox_bytes,
                      .max_depth = cfg->max_depth,
                      .schedule = cfg->schedule,
                      .seed = cfg->seed,
                      .freeze_node = cfg->freeze_node,
                      .freeze_round = cfg->freeze_round,
                      .threads = cfg->threads,
                      .timing = cfg->timing,
                      .baud = cfg->baud,
                      .quantum = cfg->quantum};
  memcpy(sc.dims, cfg->dims, 3);
  return gt_sim_create(&sc, out, err, errcap);
}

/* The node processes' backplane, its pipes ended by the host's side of
 * the host-line protocol as serial lines are. */
static int open_procs(const gt_array_config *cfg, gt_array **out, char *err, size_t errcap) {
  gt_procs *b;
  int rc = gt_procs_create(cfg->dims, cfg->node_argv, cfg->node_ram, cfg->mailbox_bytes,
                           cfg->max_depth, &b, err, errcap);
  if (rc != GT_OK)
    return rc;
  return gt_remote_open(gt_procs_lines(b), cfg->dims, cfg->line_timeout_ms, out, err, errcap);
}

static int open_lines(const gt_array_config *cfg, gt_array **out, char *err, size_t errcap) {
  unsigned n = (unsigned)cfg->dims[0] * cfg->dims[1] * cfg->dims[2];
  int rc = gt_array_check_shape(cfg->dims, cfg->node_ram, err, errcap);
  if (rc == GT_OK && (!cfg->lines || cfg->lines->nlines != n)) {
    snprintf(err, errcap, "%u host lines for an array of %u nodes: give one per node",
             cfg->lines ? cfg->lines->nlines : 0u, n);
    rc = GT_EINVAL;
  }
  if (rc != GT_OK) {
    if (cfg->lines)
      cfg->lines->close(cfg->lines->ctx);
    return rc;
  }
  return gt_remote_open(cfg->lines, cfg->dims, cfg->line_timeout_ms, out, err, errcap);
}

int gt_array_open(const gt_array_config *cfg, gt_array **out, char *err, size_t errcap) {
  *out = NULL;
  if (cfg->transport != GT_TRANSPORT_SIM && cfg->schedule != GT_SCHEDULE_ROUND_ROBIN) {
    /* node processes and boards run on their own clocks: nothing to choose */
    snprintf(err, errcap,
             "--schedule random: only the in-process array (--transport sim) "
             "has a schedule to randomise");
    if (cfg->lines)
      cfg->lines->close(cfg->lines->ctx);
    return GT_EINVAL;
  }
  switch (cfg->transport) {
  case GT_TRANSPORT_SIM:
    return open_sim(cfg, out, err, errcap);
  case GT_TRANSPORT_PROCS:
    return open_procs(cfg, out, err, errcap);
  case GT_TRANSPORT_LINES:
    return open_lines(cfg, out, err, errcap);
  default:
    snprintf(err, errcap, "transport %d: no such transport", cfg->transport);
    if (cfg->lines)
      cfg->lines->close(cfg->lines->ctx);
    return GT_EINVAL;
  }
}
