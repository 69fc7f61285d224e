/* Unit tests of the mailbox space accounting (protocol/gt_mailbox.c): the
 * reserved room per class is what the deadlock-freedom argument rests on. */
#include <string.h>
#include "gt_mailbox.h"
#include "gt_test.h"
#include "gt_wire.h"

#define SLOT (GT_RAY_PACKET_BYTES + GT_MAILBOX_SLOT_HEADER)

static void test_init_rejects_too_many_reservations(void) {
  gt_mailbox_acct mb;
  /* 10 classes x 22 bytes = 220 reserved: 241 bytes leave < one slot shared */
  GT_CHECK(gt_mb_init(&mb, 241, 10, NULL, SLOT) == GT_EINVAL, "should not fit");
  GT_CHECK(gt_mb_init(&mb, 242, 10, NULL, SLOT) == GT_OK, "exactly one shared slot fits");
  GT_CHECK(mb.shared_cap == 22, "shared room %u", (unsigned)mb.shared_cap);
  GT_CHECK(gt_mb_init(&mb, 4096, GT_MB_MAX_CLASSES + 1, NULL, SLOT) == GT_EINVAL,
           "too many classes accepted");
}

static void test_shared_then_reserved(void) {
  gt_mailbox_acct mb;
  uint8_t where[64];
  GT_CHECK(gt_mb_init(&mb, 4096, 4, NULL, SLOT) == GT_OK, "init");
  /* class 0 takes its reserved slot first, then shared room */
  GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &where[0]) == GT_OK && where[0] == 1,
           "first packet of a class goes to its reserved slot");
  unsigned n = 1;
  while (gt_mb_can_admit(&mb, 0, GT_RAY_PACKET_BYTES)) {
    GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &where[n % 64]) == GT_OK, "admit");
    GT_CHECK(where[n % 64] == 0, "later packets go to shared room");
    n++;
  }
  /* 4096 - 4*22 = 4008 shared bytes = 182 slots, plus the reserved one */
  GT_CHECK(n == 183, "class 0 got %u packets, expected 183", n);
  GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &where[0]) == GT_EFULL, "must be full");
  /* every other class still has its reserved slot */
  for (unsigned c = 1; c < 4; c++) {
    uint8_t w;
    GT_CHECK(gt_mb_can_admit(&mb, c, GT_RETURN_PACKET_BYTES), "class %u starved", c);
    GT_CHECK(gt_mb_admit(&mb, c, GT_RETURN_PACKET_BYTES, &w) == GT_OK && w == 1, "reserved");
    GT_CHECK(!gt_mb_can_admit(&mb, c, GT_RETURN_PACKET_BYTES), "second one must not fit");
  }
  GT_CHECK(mb.used == 183 * SLOT + 3 * (GT_RETURN_PACKET_BYTES + GT_MAILBOX_SLOT_HEADER), "used %u",
           (unsigned)mb.used);
  GT_CHECK(mb.peak == mb.used, "peak");
  /* releasing a shared packet makes room for any class */
  gt_mb_release(&mb, 0, GT_RAY_PACKET_BYTES, 0);
  GT_CHECK(gt_mb_can_admit(&mb, 2, GT_RAY_PACKET_BYTES), "freed shared room usable by class 2");
  GT_CHECK(mb.peak > mb.used, "peak kept");
}

static void test_multiple_reserved_slots(void) {
  gt_mailbox_acct mb;
  uint8_t res[3] = {2, 0, 5};
  uint8_t w;
  GT_CHECK(gt_mb_init(&mb, 7 * SLOT + SLOT, 3, res, SLOT) == GT_OK, "init");
  GT_CHECK(mb.shared_cap == SLOT, "shared %u", (unsigned)mb.shared_cap);
  /* fill the shared slot with class 1, which has no reservation */
  GT_CHECK(gt_mb_admit(&mb, 1, GT_RAY_PACKET_BYTES, &w) == GT_OK && w == 0, "shared");
  GT_CHECK(!gt_mb_can_admit(&mb, 1, GT_RAY_PACKET_BYTES), "class 1 now full");
  for (int i = 0; i < 5; i++)
    GT_CHECK(gt_mb_admit(&mb, 2, GT_RAY_PACKET_BYTES, &w) == GT_OK && w == 1, "class 2 #%d", i);
  GT_CHECK(!gt_mb_can_admit(&mb, 2, GT_RAY_PACKET_BYTES), "class 2 has 5 slots only");
  GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &w) == GT_OK && w == 1, "class 0 a");
  GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &w) == GT_OK && w == 1, "class 0 b");
  GT_CHECK(gt_mb_admit(&mb, 0, GT_RAY_PACKET_BYTES, &w) == GT_EFULL, "class 0 c must fail");
  /* a packet larger than a reserved slot can only use shared room */
  gt_mb_release(&mb, 0, GT_RAY_PACKET_BYTES, 1);
  GT_CHECK(!gt_mb_can_admit(&mb, 0, SLOT), "oversize packet must not use a reserved slot");
}

/* gt_mb_admit_as: the receiver's account follows where the sender says it
 * put the packet, and refuses (naming an overfilled mailbox) when that
 * room is full even if the other room has space. */
static void test_admit_as(void) {
  gt_mailbox_acct snd, rcv;
  GT_CHECK(gt_mb_init(&snd, 4 * SLOT + 2 * SLOT, 4, NULL, SLOT) == GT_OK, "init");
  GT_CHECK(gt_mb_init(&rcv, 4 * SLOT + 2 * SLOT, 4, NULL, SLOT) == GT_OK, "init");
  uint8_t w;
  unsigned k = 0;
  while (gt_mb_admit(&snd, 1, GT_RAY_PACKET_BYTES, &w) == GT_OK) {
    GT_CHECK(gt_mb_admit_as(&rcv, 1, GT_RAY_PACKET_BYTES, w) == GT_OK, "mirror %u", k);
    k++;
  }
  GT_CHECK(k == 3 && rcv.used == snd.used && rcv.shared_used == snd.shared_used &&
               rcv.res_used[1] == 1,
           "mirror: %u packets, used %u/%u", k, (unsigned)rcv.used, (unsigned)snd.used);
  /* class 1's reserved slot is taken: claiming it again is an overfill,
   * although class 2's slot and nothing else is free */
  GT_CHECK(gt_mb_admit_as(&rcv, 1, GT_RAY_PACKET_BYTES, 1) == GT_EFULL, "reserved overfill");
  GT_CHECK(gt_mb_admit_as(&rcv, 1, GT_RAY_PACKET_BYTES, 0) == GT_EFULL, "shared overfill");
  GT_CHECK(gt_mb_admit_as(&rcv, 2, GT_RAY_PACKET_BYTES, 1) == GT_OK, "class 2 reserved");
  GT_CHECK(gt_mb_admit_as(&rcv, GT_MB_MAX_CLASSES, GT_RAY_PACKET_BYTES, 1) == GT_EFULL,
           "unknown class in reserve");
  gt_mb_release(&rcv, 1, GT_RAY_PACKET_BYTES, 0);
  GT_CHECK(gt_mb_admit_as(&rcv, 3, GT_RAY_PACKET_BYTES, 0) == GT_OK, "freed shared room");
}

/* A release that matches no room in use (its fields come from a RELEASE
 * frame) is refused and changes nothing. Found by tests/fuzz/fuzz_mailbox. */
static void test_release_refuses_what_is_not_in(void) {
  gt_mailbox_acct mb;
  GT_CHECK(gt_mb_init(&mb, 4 * SLOT + 2 * SLOT, 4, NULL, SLOT) == GT_OK, "init");
  GT_CHECK(gt_mb_release(&mb, 1, GT_RAY_PACKET_BYTES, 1) == GT_EINVAL, "empty reserved slot");
  GT_CHECK(gt_mb_release(&mb, 1, GT_RAY_PACKET_BYTES, 0) == GT_EINVAL, "empty shared room");
  uint8_t r = 9;
  GT_CHECK(gt_mb_admit(&mb, 1, GT_RAY_PACKET_BYTES, &r) == GT_OK && r == 1, "reserved");
  GT_CHECK(gt_mb_release(&mb, 200, GT_RAY_PACKET_BYTES, 1) == GT_EINVAL, "class out of range");
  GT_CHECK(gt_mb_release(&mb, 2, GT_RAY_PACKET_BYTES, 1) == GT_EINVAL, "other class's slot");
  GT_CHECK(gt_mb_release(&mb, 1, SLOT, 1) == GT_EINVAL, "larger than a reserved slot");
  GT_CHECK(gt_mb_release(&mb, 1, 0xFFFFFFFFu, 1) == GT_EINVAL, "length wraps");
  GT_CHECK(mb.used == SLOT && mb.res_used[1] == 1 && mb.shared_used == 0, "unchanged");
  GT_CHECK(gt_mb_release(&mb, 1, GT_RAY_PACKET_BYTES, 1) == GT_OK, "the true release");
  GT_CHECK(mb.used == 0 && mb.res_used[1] == 0, "empty again");
}

/* A trial decides each packet as gt_mb_admit would on a copy of the
 * accounting with the packets before it admitted: random accountings
 * (some classes with several reserved slots, some of them and of the
 * shared room in use) and random sequences of up to GT_MB_TRIAL_MAX packets
 * of rays and returns, checked packet by packet. */
static void test_trial_matches_admit_on_a_copy(void) {
  unsigned decided = 0, refused = 0;
  for (unsigned round = 0; round < 20000; round++) {
    uint8_t res[8];
    unsigned nclasses = 1 + (unsigned)(gt_test_rand64() % 8);
    for (unsigned c = 0; c < nclasses; c++)
      res[c] = (uint8_t)(gt_test_rand64() % 3);
    gt_mailbox_acct mb;
    GT_CHECK(gt_mb_init(&mb, 40u * SLOT, nclasses, res, SLOT) == GT_OK, "init");
    /* fill it part way */
    unsigned fill = (unsigned)(gt_test_rand64() % 50);
    for (unsigned k = 0; k < fill; k++) {
      uint8_t w;
      unsigned cls = (unsigned)(gt_test_rand64() % nclasses);
      (void)gt_mb_admit(&mb, cls, k & 1 ? GT_RETURN_PACKET_BYTES : GT_RAY_PACKET_BYTES, &w);
    }
    gt_mailbox_acct copy = mb, before = mb;
    gt_mb_trial t = {0, 0, {0}};
    unsigned n = 1 + (unsigned)(gt_test_rand64() % GT_MB_TRIAL_MAX);
    for (unsigned k = 0; k < n; k++) {
      /* now and then a class past nclasses: it has no reserve */
      unsigned cls = (unsigned)(gt_test_rand64() % (nclasses + 1));
      unsigned len = gt_test_rand64() & 1 ? GT_RETURN_PACKET_BYTES : GT_RAY_PACKET_BYTES;
      uint8_t w;
      int want = gt_mb_admit(&copy, cls, len, &w);
      int got = gt_mb_trial_admit(&mb, &t, cls, len);
      GT_CHECK(got == want, "round %u packet %u: trial %d, admit %d", round, k, got, want);
      decided++;
      if (want != GT_OK) {
        refused++;
        break; /* a plan stops at its first packet without room */
      }
    }
    GT_CHECK(memcmp(&mb, &before, sizeof mb) == 0, "round %u: a trial changed the accounting",
             round);
  }
  /* both outcomes were exercised */
  GT_CHECK(refused > 1000 && decided - refused > 10000, "decided %u refused %u", decided, refused);
}

int main(void) {
  GT_RUN(test_init_rejects_too_many_reservations);
  GT_RUN(test_shared_then_reserved);
  GT_RUN(test_multiple_reserved_slots);
  GT_RUN(test_admit_as);
  GT_RUN(test_release_refuses_what_is_not_in);
  GT_RUN(test_trial_matches_admit_on_a_copy);
  GT_TEST_EXIT();
}
