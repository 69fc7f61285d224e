/*
 * gt_plat.h - what the byte-stream port needs from the machine it runs on:
 * one input stream (the node's links and host line, multiplexed in frames)
 * and one output stream. Implemented for a hosted POSIX process
 * (port/posix) and for a bare 68000 under Linux user-mode emulation
 * (port/m68k: raw system calls, no libc).
 */
#ifndef GT_PLAT_H
#define GT_PLAT_H

#include <stdint.h>

/* Read up to n bytes from the input stream, blocking until at least one is
 * there. Returns the count, 0 at end of input, < 0 on error. */
long gt_plat_read(void *buf, unsigned long n);
/* 1 if input is waiting, waiting up to timeout_ms for it (-1: for as long
 * as it takes). 0 if none came, < 0 on error or when the input has closed. */
int gt_plat_poll_input(long timeout_ms);
/* A millisecond clock (any origin; it may wrap): the host-line layer's
 * retransmission timer. */
uint32_t gt_plat_now_ms(void);
/* Write all n bytes. Returns n, or < 0 on error. */
long gt_plat_write(const void *buf, unsigned long n);
void gt_plat_exit(int code);

#endif
