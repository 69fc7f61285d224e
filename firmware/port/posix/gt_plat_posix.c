/*
 * gt_plat_posix.c - the byte-stream port's platform on a hosted POSIX
 * system: the node process's stdin and stdout are its streams. Used by
 * build/gridtrace-node, the native twin of the 68000 node program.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>
#include "gt_plat.h"

long gt_plat_read(void *buf, unsigned long n) {
  ssize_t r;
  do
    r = read(0, buf, n);
  while (r < 0 && errno == EINTR);
  return (long)r;
}

int gt_plat_poll_input(long timeout_ms) {
  struct pollfd p = {0, POLLIN, 0};
  int r;
  do
    r = poll(&p, 1, (int)timeout_ms);
  while (r < 0 && errno == EINTR);
  if (r < 0)
    return -1;
  if (r == 0)
    return 0;
  return (p.revents & (POLLIN | POLLHUP)) ? 1 : -1;
}

long gt_plat_write(const void *buf, unsigned long n) {
  const char *p = buf;
  unsigned long done = 0;
  while (done < n) {
    ssize_t w = write(1, p + done, n - done);
    if (w < 0 && errno == EINTR)
      continue;
    if (w <= 0)
      return -1;
    done += (unsigned long)w;
  }
  return (long)n;
}

void gt_plat_exit(int code) {
  exit(code);
}

uint32_t gt_plat_now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}
