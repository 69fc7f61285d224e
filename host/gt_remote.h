/*
 * gt_remote.h - an array the host reaches through its nodes' host lines
 * only: the array backend (gt_array.h) for boards on serial ports or a
 * USB/HID bridge, and for node processes, whose backplane hands out its
 * pipes as lines (sim/gt_procs.h). The neighbour links are the array's
 * own business. The host's end of each line is a gt_hostend: the
 * initiator side of the host-line protocol with its message queues.
 *
 * The lines themselves are behind gt_line_ops (sim/gt_lineops.h).
 */
#ifndef GT_REMOTE_H
#define GT_REMOTE_H

#include <stddef.h>
#include <stdint.h>
#include "gt_array.h"
#include "gt_lineops.h"

/* A node whose host line acknowledges nothing for this long has stopped
 * answering: the array fails and names it. */
#define GT_LINE_TIMEOUT_MS_DEFAULT 20000u

/* The array over 'lines', line i to node i, in *out: GT_OK, or GT_ENOMEM
 * with a message. Takes the lines over: they are closed when the array
 * is destroyed, or at once if it cannot be made. dims: the array the
 * lines form (lines->nlines nodes), or NULL for lines of no known shape
 * (`gridtrace nodes`). line_timeout_ms 0: the default. */
int gt_remote_open(gt_line_ops *lines, const uint8_t dims[3], uint32_t line_timeout_ms,
                   gt_array **out, char *err, size_t errcap);

#endif
