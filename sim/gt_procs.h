/*
 * gt_procs.h - the backplane for node processes (see gt_procs.c). It
 * carries the links between the nodes; each node's host line leaves it
 * as a byte line (gt_lineops.h), to be ended by the host's side of the
 * host-line protocol (host/gt_remote.c, the node-process array backend)
 * or passed on to a pseudo-terminal (`gridtrace array`).
 */
#ifndef GT_PROCS_H
#define GT_PROCS_H

#include <stddef.h>
#include <stdint.h>
#include "gt_lineops.h"

typedef struct gt_procs gt_procs;

/* Start one process per node: argv_prefix (NULL-terminated, e.g.
 * {"qemu-m68k-static", "-cpu", "m68000", "node.elf", NULL}) followed by
 * node RAM, mailbox bytes, max depth and the node's link mask. The
 * backplane in *out: GT_OK; or, with a message in err, GT_EINVAL (a
 * configuration no node process can take), GT_ENOMEM, or GT_ESYS (pipes,
 * fork, or the node program could not be run). */
int gt_procs_create(const uint8_t dims[3], const char *const *argv_prefix, uint32_t node_ram,
                    uint32_t mailbox, unsigned max_depth, gt_procs **out, char *err, size_t errcap);
/* The nodes' host lines, line i for node i. Their poll carries the
 * frames between the nodes too, so polling them runs the backplane; a
 * node that breaks a rule, sends corrupted bytes or stops fails the poll
 * (error() names it). Closing them destroys the backplane and stops the
 * processes. */
gt_line_ops *gt_procs_lines(gt_procs *b);
/* Also wait on these descriptors in poll, calling ready(ctx, i) when
 * fds[i] is readable (the array server's pseudo-terminals). GT_OK or
 * GT_ENOMEM. */
int gt_procs_watch(gt_procs *b, const int *fds, unsigned nfds, void (*ready)(void *, unsigned),
                   void *ctx);

#endif
