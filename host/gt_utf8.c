/* gt_utf8.c - see gt_utf8.h */
#include "gt_utf8.h"

int gt_utf8_sequence(const unsigned char *s, int *bad) {
  unsigned char c = s[0], lo = 0x80, hi = 0xBF;
  int n;
  if (c < 0x80)
    return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    lo = c == 0xE0 ? 0xA0 : 0x80;
    hi = c == 0xED ? 0x9F : 0xBF;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    lo = c == 0xF0 ? 0x90 : 0x80;
    hi = c == 0xF4 ? 0x8F : 0xBF;
  } else {
    *bad = 1;
    return 0;
  }
  for (int i = 1; i < n; i++) {
    unsigned char min = i == 1 ? lo : 0x80, max = i == 1 ? hi : 0xBF;
    if (s[i] < min || s[i] > max) {
      *bad = i;
      return 0;
    }
  }
  return n;
}
