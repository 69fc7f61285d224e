/*
 * fuzz_mailbox.c - mailbox space accounting (protocol/gt_mailbox.h) under
 * the calls a link makes, including RELEASE frames from outside: the
 * backplane (sim/gt_procs.c) and the node's byte-stream port
 * (firmware/port/stream/gt_stream.c) both hand a RELEASE frame's class,
 * length and region byte straight to gt_mb_release.
 *
 * Input: classes, capacity, reserve size and reserved slots for
 * gt_mb_init, then a script: admit, admit_as, the release of a packet that
 * was admitted, or a release with fields from the input (a RELEASE frame
 * as it arrives). The account must stay within its bounds whatever is
 * released: no region fuller than its room, nothing used beyond capacity,
 * and while only true releases came, used bytes equal to those admitted.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_mailbox.h"
#include "gt_wire.h"

#define MAXP 512

typedef struct {
  unsigned cls, len;
  uint8_t r;
} pkt;

static void check_bounds(const gt_mailbox_acct *mb) {
  FUZZ_CHECK(mb->shared_used <= mb->shared_cap);
  FUZZ_CHECK(mb->used <= mb->capacity);
  FUZZ_CHECK(mb->peak >= mb->used);
  for (unsigned c = 0; c < GT_MB_MAX_CLASSES; c++)
    FUZZ_CHECK(mb->res_used[c] <= gt_mb_res_slots(mb, c));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  unsigned nclasses = fuzz_u8(&in) % (GT_MB_MAX_CLASSES + 1u);
  uint32_t capacity = (uint32_t)fuzz_u16(&in) * 4u;
  unsigned reserve = fuzz_u8(&in);
  uint8_t res[GT_MB_MAX_CLASSES];
  int own_res = fuzz_u8(&in) & 1;
  for (unsigned c = 0; c < GT_MB_MAX_CLASSES; c++)
    res[c] = own_res ? fuzz_u8(&in) % 4u : 1u;
  /* on the heap and alone, so a sanitizer sees a write past the struct */
  gt_mailbox_acct *mb = malloc(sizeof *mb);
  FUZZ_CHECK(mb != NULL);
  if (gt_mb_init(mb, capacity, nclasses, own_res ? res : NULL, reserve) != GT_OK) {
    free(mb);
    return 0;
  }
  static pkt p[MAXP];
  unsigned np = 0;
  uint32_t admitted = 0; /* bytes of the packets in p */
  int honest = 1;        /* only true releases so far */
  while (in.n) {
    uint8_t op = fuzz_u8(&in);
    unsigned cls = fuzz_u8(&in);
    unsigned len = fuzz_u16(&in) % 4096u;
    switch (op % 4) {
    case 0: { /* the sender's own admission */
      uint8_t r = 0;
      int can = gt_mb_can_admit(mb, cls, len);
      int rc = gt_mb_admit(mb, cls, len, &r);
      FUZZ_CHECK((rc == GT_OK) == (can != 0));
      FUZZ_CHECK(rc == GT_OK || rc == GT_EFULL);
      if (rc == GT_OK && np < MAXP) {
        p[np].cls = cls;
        p[np].len = len;
        p[np++].r = r;
        admitted += len + GT_MAILBOX_SLOT_HEADER;
      } else if (rc == GT_OK) {
        honest = 0; /* no room to remember it: stop counting */
      }
      break;
    }
    case 1: { /* the receiver's mirror, region as the sender said */
      uint8_t r = (uint8_t)(op >> 2 & 1u);
      if (gt_mb_admit_as(mb, cls, len, r) == GT_OK) {
        if (np < MAXP) {
          p[np].cls = cls;
          p[np].len = len;
          p[np++].r = r;
          admitted += len + GT_MAILBOX_SLOT_HEADER;
        } else {
          honest = 0;
        }
      }
      break;
    }
    case 2: /* a true release of a packet that is in */
      if (np) {
        unsigned i = cls % np;
        gt_mb_release(mb, p[i].cls, p[i].len, p[i].r);
        admitted -= p[i].len + GT_MAILBOX_SLOT_HEADER;
        p[i] = p[--np];
      }
      break;
    default: /* a RELEASE frame: class, length and region from outside */
      gt_mb_release(mb, cls, len, (uint8_t)(op >> 2));
      honest = 0;
      break;
    }
    check_bounds(mb);
    if (honest)
      FUZZ_CHECK(mb->used == admitted);
  }
  free(mb);
  return 0;
}
