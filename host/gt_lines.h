/*
 * gt_lines.h - host lines on serial ports: one port per node (a physical
 * array cabled one line per board, or the pseudo-terminals of
 * `gridtrace array`), opened raw with termios at a given baud rate.
 */
#ifndef GT_LINES_H
#define GT_LINES_H

#include <stddef.h>
#include "gt_lineops.h"

/* ports: comma-separated paths. GT_OK with the lines in *lines, or a
 * GT_E* code with *lines NULL and a message naming the port and the
 * problem: GT_EINVAL for a bad argument (a baud rate termios cannot set,
 * an empty or repeated entry, a path with no serial port: nothing there,
 * not a terminal), GT_ESYS when the system would not give a port that is
 * there (no permission, busy, out of descriptors, cannot set raw mode),
 * GT_ENOMEM. */
int gt_lines_open_serial(const char *ports, unsigned long baud, gt_line_ops **lines, char *err,
                         size_t errcap);
/* Number of comma-separated entries in a --port list. */
unsigned gt_lines_count(const char *ports);
/* 1 if baud is a rate termios can set. */
int gt_lines_baud_ok(unsigned long baud);

#endif
