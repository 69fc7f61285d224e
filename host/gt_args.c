/*
 * gt_args.c - command-line values (see gt_args.h).
 */
#include "gt_args.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include "gt_wire.h"

int gt_arg_uint(const char *s, unsigned long lo, unsigned long hi, unsigned long *out) {
  char *end;
  if (!s || *s < '0' || *s > '9')
    return GT_EINVAL;
  errno = 0;
  unsigned long v = strtoul(s, &end, 10);
  if (errno || *end || v < lo || v > hi)
    return GT_EINVAL;
  *out = v;
  return GT_OK;
}

int gt_arg_dims(const char *s, unsigned long hi, unsigned long out[3]) {
  char buf[64];
  int k = 0;
  if (!s || strlen(s) >= sizeof buf || s[0] == 'x' || s[strlen(s) - 1] == 'x' || strstr(s, "xx"))
    return GT_EINVAL;
  strcpy(buf, s);
  for (char *tok = strtok(buf, "x"); tok; tok = strtok(NULL, "x")) {
    if (k == 3 || gt_arg_uint(tok, 1, hi, &out[k]) != GT_OK)
      return GT_EINVAL;
    k++;
  }
  return k >= 2 ? k : GT_EINVAL;
}

const char *gt_arg_split(const char *s, char sep, char *head, size_t cap) {
  const char *at = s ? strchr(s, sep) : NULL;
  if (!at || (size_t)(at - s) >= cap)
    return NULL;
  memcpy(head, s, (size_t)(at - s));
  head[at - s] = 0;
  return at + 1;
}
