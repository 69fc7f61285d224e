/*
 * gt_clock.c - the host's monotonic clock (see gt_clock.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "gt_clock.h"
#include <time.h>

uint32_t gt_now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}
