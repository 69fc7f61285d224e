/*
 * gt_plat_posix.c - the byte-stream port's platform on a hosted POSIX
 * system: the node process's stdin and stdout are its streams. Used by
 * build/gridtrace-node, the native twin of the 68000 node program.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>
#include "gt_plat.h"

long gt_plat_read(void *buf, unsigned long n) {
  ssize_t r;
  do
    r = read(0, buf, n);
  while (r < 0 && errno == EINTR);
  return (long)r;
}

int gt_plat_poll_input(int wait) {
  struct pollfd p = {0, POLLIN, 0};
  int r;
  do
    r = poll(&p, 1, wait ? -1 : 0);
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

void gt_plat_exit(int code) { exit(code); }
