/*
 * gt_lineops.h - a set of byte lines, one per node, each carrying that
 * node's host line: the bytes of the host-line protocol
 * (protocol/gt_hostlink.h), nothing else. The host's end of the protocol
 * (host/gt_remote.c) runs over any of them:
 *
 *   - serial ports and pseudo-terminals (host/gt_lines.c),
 *   - a USB or HID bridge board multiplexing the lines (host/gt_bridge.c),
 *   - the pipes of the node-process backplane (sim/gt_procs.c),
 *   - a fake node in a test or fuzz harness.
 */
#ifndef GT_LINEOPS_H
#define GT_LINEOPS_H

#include <stddef.h>
#include <stdint.h>

typedef void (*gt_line_deliver_fn)(void *dctx, unsigned line, const uint8_t *bytes, size_t n);

typedef struct gt_line_ops {
  unsigned nlines;
  /* Put bytes on line i (may buffer them; never blocks for long). GT_OK,
   * or a negative GT_E* code with error() saying what failed. */
  int (*write)(void *ctx, unsigned line, const uint8_t *bytes, size_t n);
  /* Wait up to timeout_ms for input on any line (and flush what write
   * buffered); call deliver once per chunk that arrived. Returns how much
   * moved (the chunks delivered; a backplane also counts the frames it
   * carried between nodes), 0 if the wait ran out with nothing to do, or
   * a negative GT_E* code with error() saying what failed (GT_ESYS: a
   * system call; GT_EFAIL: a line or node failed). */
  int (*poll)(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx);
  /* What to call line i in messages: "/dev/ttyUSB3", "1209:6502 channel
   * 3"; NULL for a line nobody would name, a pipe to a node process (the
   * host then also takes the line to be fast: it does not pace its status
   * waves). */
  const char *(*name)(void *ctx, unsigned line);
  const char *(*error)(void *ctx);
  void (*close)(void *ctx);
  /* Peak bytes ever held by a link mailbox into the node on line i, when
   * the far end can see the mailboxes (the backplane can, a serial line
   * to a board cannot: NULL). */
  uint32_t (*mailbox_peak)(void *ctx, unsigned line);
  void *ctx;
  /* Host retransmission timeout for these lines, ms (a few frame times at
   * the line's speed). */
  uint32_t rto_ms;
} gt_line_ops;

#endif
