/*
 * gt_plat.h - what the byte-stream port needs from the machine it runs on:
 * one input stream (the node's links and host line, multiplexed in frames)
 * and one output stream. Implemented for a hosted POSIX process
 * (port/posix) and for a bare 68000 under Linux user-mode emulation
 * (port/m68k: raw system calls, no libc).
 */
#ifndef GT_PLAT_H
#define GT_PLAT_H

/* Read up to n bytes from the input stream, blocking until at least one is
 * there. Returns the count, 0 at end of input, < 0 on error. */
long gt_plat_read(void *buf, unsigned long n);
/* 1 if input is waiting; with wait set, block until it is. 0 if not,
 * < 0 on error or when the input has closed. */
int gt_plat_poll_input(int wait);
/* Write all n bytes. Returns n, or < 0 on error. */
long gt_plat_write(const void *buf, unsigned long n);
void gt_plat_exit(int code);

#endif
