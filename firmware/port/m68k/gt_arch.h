/*
 * gt_arch.h - what the byte-stream port (firmware/port/stream) needs to
 * know about the 68000 platform at compile time; each platform directory
 * has its own (firmware/port/posix/gt_arch.h), found through the include
 * path the platform's build gives (build.mk: -Ifirmware/port/m68k).
 */
#ifndef GT_ARCH_H
#define GT_ARCH_H

#include "gt_hostmsg.h"

/* The processor IDENTIFY reports. */
#define GT_ARCH_CPU GT_CPU_M68000

/* Where the incoming link mailboxes live: the board's dual-ported memory,
 * not part of its 128 KB, which m68k.ld places apart (section .dpram) and
 * `make size` reports apart. */
#define GT_ARCH_DPRAM __attribute__((section(".dpram")))

#endif
