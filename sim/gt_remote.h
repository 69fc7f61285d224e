/*
 * gt_remote.h - an array the host reaches only through its nodes' host
 * lines (serial ports, or a USB/HID bridge board that multiplexes them):
 * the neighbour links are the array's own business (real boards, or
 * `gridtrace array`). The host's end of each line is a gt_hostend.
 *
 * The lines themselves are behind gt_line_ops, implemented in host/
 * (gt_lines.c: termios serial ports; gt_bridge.c: libusb and hidapi).
 */
#ifndef GT_REMOTE_H
#define GT_REMOTE_H

#include <stddef.h>
#include <stdint.h>
#include "gt_hostlink.h"

typedef void (*gt_line_deliver_fn)(void *dctx, unsigned line, const uint8_t *bytes, size_t n);

typedef struct gt_line_ops {
  unsigned nlines;
  /* Put bytes on line i (may buffer them; never blocks for long). 0, or
   * < 0 with error() saying what failed. */
  int (*write)(void *ctx, unsigned line, const uint8_t *bytes, size_t n);
  /* Wait up to timeout_ms for input on any line (and flush what write
   * buffered); call deliver once per chunk that arrived. Returns the
   * number of chunks, or < 0 with error() saying what failed. */
  int (*poll)(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx);
  /* What to call line i in messages: "/dev/ttyUSB3", "1209:6502 channel 3". */
  const char *(*name)(void *ctx, unsigned line);
  const char *(*error)(void *ctx);
  void (*close)(void *ctx);
  void *ctx;
  /* Host retransmission timeout for these lines, ms (a few frame times at
   * the line's speed). */
  uint32_t rto_ms;
} gt_line_ops;

typedef struct gt_remote gt_remote;

/* Takes ownership of lines (closed by gt_remote_destroy). */
/* Room for 'need' bytes in a growable buffer (*buf of *cap bytes, doubled
 * from 'first' as needed): 0, or -1 if memory ran out (the buffer is then
 * as it was). For the output queues of host lines and node pipes. */
int gt_bytes_reserve(uint8_t **buf, size_t *cap, size_t need, size_t first);

gt_remote *gt_remote_create(gt_line_ops *lines, uint32_t line_timeout_ms, char *err, size_t errcap);
void gt_remote_destroy(gt_remote *r);
int gt_remote_host_send(gt_remote *r, unsigned id, const uint8_t *msg, size_t len);
int gt_remote_host_recv(gt_remote *r, unsigned id, uint8_t *buf, size_t cap);
/* Move bytes for up to 'rounds' rounds; returns chunks received. *failed
 * is set (gt_remote_error says why) on a line error or a silent node. */
uint64_t gt_remote_run(gt_remote *r, unsigned rounds, int *failed);
const char *gt_remote_error(const gt_remote *r);
const char *gt_remote_line_name(const gt_remote *r, unsigned id);
const gt_hl_stats *gt_remote_line_stats(const gt_remote *r, unsigned id);

#endif
