/*
 * gt_mailbox.h - space accounting of a one-way mailbox (a 4 KB dual-ported
 * memory on the Calgary boards), shared by sender and receiver.
 *
 * A mailbox holds an unordered set of packets; the receiver may take any
 * of them (on hardware: a slotted mailbox, each slot with a full flag).
 * Each packet belongs to a class (gt_mb_class). Every class owns reserved
 * room for res_slots[c] packets of up to reserve_bytes each; the rest of
 * the capacity is shared. A packet enters its class's reserved room if
 * that has space, else the shared room, else the mailbox is full for it.
 * The reserved rooms are the "escape channels" of the deadlock-freedom
 * argument in docs/architecture.md.
 */
#ifndef GT_MAILBOX_H
#define GT_MAILBOX_H

#include <stdint.h>

/* The most classes a mailbox has: a node's at the deepest ray depth
 * (gt_node_class_count(GT_MAX_DEPTH) = 3 + 8 * 15 + 8; gt_node.c checks). */
#define GT_MB_MAX_CLASSES 131
/* Each mailbox entry costs its packet bytes plus this slot header
 * (length and class) in the mailbox's memory. */
#define GT_MAILBOX_SLOT_HEADER 2u

typedef struct {
  uint32_t capacity;   /* bytes */
  uint32_t shared_cap; /* capacity minus all reserved room */
  uint32_t shared_used;
  uint32_t used, peak;    /* bytes in use (slot headers included), high mark */
  uint16_t reserve_bytes; /* room per reserved slot */
  uint16_t nclasses;
  /* reserved slots per class: the caller's nclasses bytes, which must
   * stay as they are while the mailbox is used; NULL: one slot each (a
   * link's mailbox: no copy of 131 ones in every node's statics) */
  const uint8_t *res_slots;
  uint8_t res_used[GT_MB_MAX_CLASSES];
} gt_mailbox_acct;

/* Reserved slots of class cls (0 past the classes). */
unsigned gt_mb_res_slots(const gt_mailbox_acct *mb, unsigned cls);

/* res_slots == NULL gives every class one reserved slot; else it is kept
 * (not copied) and must outlive the accounting. Returns GT_OK or
 * GT_EINVAL if the reserved room does not leave space for one more packet
 * of reserve_bytes. */
int gt_mb_init(gt_mailbox_acct *mb, uint32_t capacity, unsigned nclasses, const uint8_t *res_slots,
               unsigned reserve_bytes);
/* 1 if a packet of cls and len bytes (slot header added here) fits now. */
int gt_mb_can_admit(const gt_mailbox_acct *mb, unsigned cls, unsigned len);
/* Take room; *in_reserve tells release() where it came from. GT_EFULL if no room. */
int gt_mb_admit(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t *in_reserve);
/* Take room in the region the sender chose (in_reserve as it decided); a
 * checker that sees releases earlier than the sender uses this. GT_EFULL
 * if that region has no room. */
int gt_mb_admit_as(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t in_reserve);
/* Whether several packets would fit together, without taking their room:
 * a trial (zeroed to start) remembers the room the packets tried so far
 * would take, so gt_mb_trial_admit decides each one as gt_mb_admit would
 * after those before it. Cheaper than a trial copy of the accounting (its
 * per-class arrays are 2 x GT_MB_MAX_CLASSES bytes), which a node on a
 * 68000 would make for every plan it checks. At most GT_MB_TRIAL_MAX
 * packets in a reserved slot; past that GT_EINVAL. */
#define GT_MB_TRIAL_MAX 24
typedef struct {
  uint32_t shared;                  /* bytes taken from the shared room */
  uint8_t nres;                     /* packets given a reserved slot */
  uint8_t res_cls[GT_MB_TRIAL_MAX]; /* their classes */
} gt_mb_trial;
int gt_mb_trial_admit(const gt_mailbox_acct *mb, gt_mb_trial *t, unsigned cls, unsigned len);
/* Give back the room of a packet the receiver took: GT_OK, or GT_EINVAL
 * (and nothing changes) for a release that matches no room in use: a class
 * out of range, a reserved packet larger than a reserved slot or with no
 * slot of its class in use, more bytes than are in use. Its fields may come
 * from outside (a RELEASE frame on a byte-stream link), so it must not
 * trust them. */
int gt_mb_release(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t in_reserve);

#endif
