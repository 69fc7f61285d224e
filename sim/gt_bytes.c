/*
 * gt_bytes.c - a growable byte buffer (see gt_bytes.h).
 */
#include "gt_bytes.h"
#include <stdlib.h>
#include "gt_wire.h"

int gt_bytes_reserve(uint8_t **buf, size_t *cap, size_t need, size_t first) {
  if (need <= *cap)
    return GT_OK;
  size_t ncap = *cap ? *cap * 2 : first;
  while (ncap < need)
    ncap *= 2;
  uint8_t *nb = realloc(*buf, ncap);
  if (!nb)
    return GT_ENOMEM;
  *buf = nb;
  *cap = ncap;
  return GT_OK;
}
