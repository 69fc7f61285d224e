/*
 * gt_array.c - what every array backend shares (see gt_array.h): node ids
 * and cells, the defaults of the optional operations, and the trace of
 * host messages, written here once for all transports.
 */
#include "gt_array.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "gt_config.h"
#include "gt_route.h"
#include "gt_wire.h"

void gt_array_init(gt_array *a, const gt_array_ops *ops, unsigned nnodes, const uint8_t dims[3]) {
  memset(a, 0, sizeof *a);
  a->ops = ops;
  a->nnodes = nnodes;
  if (dims)
    memcpy(a->dims, dims, 3);
}

int gt_array_check_shape(const uint8_t dims[3], uint32_t node_ram, char *err, size_t errcap) {
  uint64_t n = (uint64_t)dims[0] * dims[1] * dims[2];
  if (n == 0 || n > 65535) {
    snprintf(err, errcap, "array of %llu nodes: must be 1..65535", (unsigned long long)n);
    return GT_EINVAL;
  }
  if (node_ram <= GT_IMAGE_RESERVE + 8192) {
    snprintf(err, errcap, "--node-ram %lu: must exceed the %u-byte firmware image reserve by 8 KB",
             (unsigned long)node_ram, GT_IMAGE_RESERVE);
    return GT_EINVAL;
  }
  return GT_OK;
}

unsigned gt_array_node_count(const gt_array *a) {
  return a->nnodes;
}

void gt_array_node_cell(const gt_array *a, unsigned id, uint8_t cell[3]) {
  if (!a->dims[0]) {
    memset(cell, 0, 3); /* lines of no known shape: no place in an array */
    return;
  }
  gt_route_cell(a->dims, id, cell);
}

unsigned gt_array_node_id(const gt_array *a, const uint8_t cell[3]) {
  return gt_route_id(a->dims, cell);
}

static void trace_msg(gt_array *a, unsigned id, int from, const uint8_t *msg, int len) {
  if (!a->trace || len <= 0)
    return;
  FILE *f = a->trace[2 * id + (unsigned)from];
  uint8_t h[2] = {(uint8_t)(len >> 8), (uint8_t)len};
  fwrite(h, 1, 2, f);
  fwrite(msg, 1, (size_t)len, f);
}

int gt_array_host_send(gt_array *a, unsigned id, const uint8_t *msg, size_t len) {
  if (id >= a->nnodes)
    return GT_EINVAL;
  int rc = a->ops->host_send(a, id, msg, len);
  if (rc >= 0)
    trace_msg(a, id, 0, msg, (int)len);
  return rc;
}

int gt_array_host_recv(gt_array *a, unsigned id, uint8_t *buf, size_t cap) {
  if (id >= a->nnodes)
    return GT_EINVAL;
  int len = a->ops->host_recv(a, id, buf, cap);
  trace_msg(a, id, 1, buf, len);
  return len;
}

uint64_t gt_array_run(gt_array *a, unsigned rounds) {
  return gt_array_failed(a, NULL, 0) ? 0 : a->ops->run(a, rounds);
}

int gt_array_failed(const gt_array *a, char *err, size_t errcap) {
  const char *why = a->ops->failure ? a->ops->failure(a) : NULL;
  if (why && err)
    snprintf(err, errcap, "%s", why);
  return why != NULL;
}

int gt_array_stall_is_exact(const gt_array *a) {
  return a->ops->stall_is_exact;
}

int gt_array_line_stats(const gt_array *a, unsigned id, gt_hl_stats *out) {
  return id < a->nnodes && a->ops->line_stats ? a->ops->line_stats(a, id, out) : 0;
}

const char *gt_array_line_name(const gt_array *a, unsigned id) {
  return id < a->nnodes && a->ops->line_name ? a->ops->line_name(a, id) : NULL;
}

uint32_t gt_array_mailbox_peak(const gt_array *a, unsigned id) {
  return id < a->nnodes && a->ops->mailbox_peak ? a->ops->mailbox_peak(a, id) : 0;
}

uint64_t gt_array_mailbox_into(const gt_array *a, unsigned id, uint32_t per_link[6]) {
  if (id < a->nnodes && a->ops->mailbox_into)
    return a->ops->mailbox_into(a, id, per_link);
  memset(per_link, 0, 6 * sizeof *per_link);
  return 0;
}

int gt_array_clock_of(const gt_array *a, gt_array_clock *out) {
  return a->ops->clock ? a->ops->clock(a, out) : 0;
}

int gt_array_node_time_of(const gt_array *a, unsigned id, gt_array_node_time *out) {
  return id < a->nnodes && a->ops->node_time ? a->ops->node_time(a, id, out) : 0;
}

int gt_array_timeline_start(gt_array *a) {
  return a->ops->timeline_start ? a->ops->timeline_start(a) : GT_ENOTSUP;
}

int gt_array_timeline_of(const gt_array *a, unsigned id, gt_array_timeline *out) {
  return id < a->nnodes && a->ops->timeline ? a->ops->timeline(a, id, out) : 0;
}

void gt_array_schedule_stats(const gt_array *a, uint64_t *delayed, uint64_t *rounds) {
  *delayed = *rounds = 0;
  if (a->ops->schedule_stats)
    a->ops->schedule_stats(a, delayed, rounds);
}

int gt_array_trace(gt_array *a, const char *dir, char *err, size_t errcap) {
  if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
    snprintf(err, errcap, "--trace-host %s: cannot create the directory: %s", dir, strerror(errno));
    return GT_ESYS;
  }
  a->trace = calloc(2 * (size_t)a->nnodes, sizeof *a->trace);
  if (!a->trace) {
    snprintf(err, errcap, "out of memory");
    return GT_ENOMEM;
  }
  for (unsigned i = 0; i < 2 * a->nnodes; i++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/node-%u.%s", dir, i / 2, i & 1 ? "from" : "to");
    a->trace[i] = fopen(path, "wb");
    if (!a->trace[i]) {
      snprintf(err, errcap, "--trace-host: cannot write %s: %s", path, strerror(errno));
      return GT_ESYS;
    }
  }
  return GT_OK;
}

void gt_array_destroy(gt_array *a) {
  if (!a)
    return;
  for (unsigned i = 0; a->trace && i < 2 * a->nnodes; i++)
    if (a->trace[i])
      fclose(a->trace[i]);
  free(a->trace);
  a->ops->destroy(a);
}
