/*
 * gt_clock.h - the host's monotonic clock in milliseconds: the time input
 * of the host-line protocol (retransmission, silent-node limits) and of
 * the host's own time-outs. The node firmware has its own clock in its
 * platform layer (firmware/port/gt_plat.h).
 */
#ifndef GT_CLOCK_H
#define GT_CLOCK_H

#include <stdint.h>

/* Milliseconds of a monotonic clock (wraps after 49 days; the link layer
 * only takes differences). */
uint32_t gt_now_ms(void);

#endif
