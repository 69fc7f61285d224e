/*
 * gt_procs.h - the backplane for node processes (see gt_procs.c).
 */
#ifndef GT_PROCS_H
#define GT_PROCS_H

#include <stddef.h>
#include <stdint.h>
#include "gt_hostlink.h"

typedef struct gt_procs gt_procs;

/* Start one process per node: argv_prefix (NULL-terminated, e.g.
 * {"qemu-m68k-static", "-cpu", "m68000", "node.elf", NULL}) followed by
 * node RAM, mailbox bytes, max depth and the node's link mask. */
gt_procs *gt_procs_create(const uint8_t dims[3], const char *const *argv_prefix, uint32_t node_ram,
                          uint32_t mailbox, unsigned max_depth, char *err, size_t errcap);
void gt_procs_destroy(gt_procs *b);
int gt_procs_host_send(gt_procs *b, unsigned id, const uint8_t *msg, size_t len);
int gt_procs_host_recv(gt_procs *b, unsigned id, uint8_t *buf, size_t cap);
/* Carry frames for up to 'rounds' poll rounds; returns frames routed.
 * *failed is set (and gt_procs_error says why) if a node broke a rule,
 * sent corrupted bytes or stopped. */
uint64_t gt_procs_run(gt_procs *b, unsigned rounds, int *failed);
const char *gt_procs_error(const gt_procs *b);
uint32_t gt_procs_mailbox_peak(const gt_procs *b, unsigned id);

/* A node whose host line acknowledges nothing for this long has stopped
 * answering: the run fails and names it. */
#define GT_PROCS_LINE_TIMEOUT_MS 20000u
void gt_procs_set_line_timeout(gt_procs *b, uint32_t ms);
/* Counters of the host's end of node id's host line (NULL when the lines
 * are handed out with gt_procs_set_host_bytes). */
const gt_hl_stats *gt_procs_line_stats(const gt_procs *b, unsigned id);

/* For `gridtrace array`: instead of ending the host lines here, hand every
 * byte a node writes on its host line to fn, and take the bytes for it
 * from gt_procs_host_bytes_in. host_send/recv are then refused. */
typedef void (*gt_procs_bytes_fn)(void *ctx, unsigned id, const uint8_t *bytes, size_t n);
void gt_procs_set_host_bytes(gt_procs *b, gt_procs_bytes_fn fn, void *ctx);
int gt_procs_host_bytes_in(gt_procs *b, unsigned id, const uint8_t *bytes, size_t n);
/* Also wait on these descriptors in gt_procs_run, calling ready(ctx, i)
 * when fds[i] is readable (the array server's pseudo-terminals). */
void gt_procs_watch(gt_procs *b, const int *fds, unsigned nfds, void (*ready)(void *, unsigned),
                    void *ctx);

#endif
