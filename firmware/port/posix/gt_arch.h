/*
 * gt_arch.h - what the byte-stream port (firmware/port/stream) needs to
 * know about a hosted POSIX platform at compile time (the native node
 * program, build/gridtrace-node); the 68000's is firmware/port/m68k/gt_arch.h.
 */
#ifndef GT_ARCH_H
#define GT_ARCH_H

#include "gt_hostmsg.h"

/* The processor IDENTIFY reports: whatever runs the host. */
#define GT_ARCH_CPU GT_CPU_HOST

/* The incoming link mailboxes are ordinary statics: a process has no
 * dual-ported memory and no budget to keep them out of. */
#define GT_ARCH_DPRAM

#endif
