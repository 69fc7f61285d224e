/*
 * gt_lines.h - host lines on serial ports: one port per node (a physical
 * array cabled one line per board, or the pseudo-terminals of
 * `gridtrace array`), opened raw with termios at a given baud rate.
 */
#ifndef GT_LINES_H
#define GT_LINES_H

#include <stddef.h>
#include "gt_lineops.h"

/* ports: comma-separated paths. NULL with a message naming the port and
 * the problem (missing, not a terminal, unsupported baud rate). */
gt_line_ops *gt_lines_open_serial(const char *ports, unsigned long baud, char *err, size_t errcap);
/* Number of comma-separated entries in a --port list. */
unsigned gt_lines_count(const char *ports);
/* 1 if baud is a rate termios can set. */
int gt_lines_baud_ok(unsigned long baud);

#endif
