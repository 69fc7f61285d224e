/*
 * gt_plat_m68k.c - the platform interface of the byte-stream port
 * (firmware/port/gt_plat.h) for a 68000 running as a Linux user-mode
 * process (qemu-m68k-static -cpu m68000): raw system calls, no libc.
 *
 * Linux m68k system call convention: number in %d0, arguments in
 * %d1-%d5, `trap #0`, result (or -errno) in %d0. The kernel (and
 * qemu-user) preserves every other register.
 */
#include <stdint.h>
#include "gt_plat.h"

/* m68k system call numbers (asm/unistd_32.h): not the i386 ones. */
enum {
  GT_NR_READ = 3,
  GT_NR_WRITE = 4,
  GT_NR_POLL = 168,
  GT_NR_CLOCK_GETTIME = 260, /* 265 on i386 */
  GT_NR_EXIT_GROUP = 247,    /* 252 on i386, not here */
  GT_EINTR = 4
};

/* struct pollfd as the m68k kernel lays it out: int, short, short. */
struct gt_pollfd {
  int32_t fd;
  int16_t events, revents;
};
enum { GT_POLLIN = 0x001, GT_POLLHUP = 0x010 };

static long gt_syscall3(long nr, long a, long b, long c) {
  register long d0 __asm__("d0") = nr;
  register long d1 __asm__("d1") = a;
  register long d2 __asm__("d2") = b;
  register long d3 __asm__("d3") = c;
  /* "memory": read() writes the buffer behind the compiler's back and
   * write() must see every store made before it. */
  __asm__ volatile("trap #0" : "+d"(d0) : "d"(d1), "d"(d2), "d"(d3) : "memory", "cc");
  return d0;
}

long gt_plat_read(void *buf, unsigned long n) {
  long r;
  /* The port installs no signal handlers, so EINTR should not happen;
   * retrying costs nothing and keeps a stray signal from looking like a
   * broken link. */
  do
    r = gt_syscall3(GT_NR_READ, 0, (long)buf, (long)n);
  while (r == -GT_EINTR);
  return r;
}

/* Same answers as the POSIX twin (port/posix): a hang-up counts as
 * readable, so the read that follows returns 0 and reports the end of
 * input; POLLERR/POLLNVAL alone are errors. */
int gt_plat_poll_input(long timeout_ms) {
  struct gt_pollfd p = {0, GT_POLLIN, 0};
  long r;
  do
    r = gt_syscall3(GT_NR_POLL, (long)&p, 1, timeout_ms);
  while (r == -GT_EINTR);
  if (r < 0)
    return -1;
  if (r == 0)
    return 0;
  return (p.revents & (GT_POLLIN | GT_POLLHUP)) ? 1 : -1;
}

long gt_plat_write(const void *buf, unsigned long n) {
  const char *p = buf;
  unsigned long left = n;
  while (left > 0) {
    long r = gt_syscall3(GT_NR_WRITE, 1, (long)p, (long)left);
    if (r == -GT_EINTR)
      continue;
    if (r < 0)
      return r;
    if (r == 0)
      return -5; /* -EIO: a pipe that accepts nothing would otherwise spin */
    p += r;
    left -= (unsigned long)r;
  }
  return (long)n;
}

void gt_plat_exit(int code) {
  for (;;) /* exit_group does not return; loop in case it ever fails */
    gt_syscall3(GT_NR_EXIT_GROUP, code, 0, 0);
}

/* clock_gettime(CLOCK_MONOTONIC): the m68k struct timespec is two 32-bit
 * longs. ms = s * 1000 + ns / 10^6, by shifts and the __mulsi3/__udivsi3
 * helpers the image already has. */
uint32_t gt_plat_now_ms(void) {
  int32_t ts[2] = {0, 0};
  gt_syscall3(GT_NR_CLOCK_GETTIME, 1, (long)ts, 0);
  return (uint32_t)ts[0] * 1000u + (uint32_t)ts[1] / 1000000u;
}
