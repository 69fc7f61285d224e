/* gt_mailbox.c - see gt_mailbox.h */
#include "gt_mailbox.h"
#include "gt_wire.h"

int gt_mb_init(gt_mailbox_acct *mb, uint32_t capacity, unsigned nclasses, const uint8_t *res_slots,
               unsigned reserve_bytes) {
  uint32_t reserved = 0;
  if (nclasses > GT_MB_MAX_CLASSES)
    return GT_EINVAL;
  mb->capacity = capacity;
  mb->shared_used = 0;
  mb->used = 0;
  mb->peak = 0;
  mb->reserve_bytes = (uint16_t)reserve_bytes;
  mb->nclasses = (uint16_t)nclasses;
  mb->res_slots = res_slots;
  for (unsigned c = 0; c < GT_MB_MAX_CLASSES; c++) {
    mb->res_used[c] = 0;
    reserved += (uint32_t)gt_mb_res_slots(mb, c) * reserve_bytes;
  }
  if (reserved + reserve_bytes > capacity)
    return GT_EINVAL;
  mb->shared_cap = capacity - reserved;
  return GT_OK;
}

unsigned gt_mb_res_slots(const gt_mailbox_acct *mb, unsigned cls) {
  return cls >= mb->nclasses ? 0u : mb->res_slots ? mb->res_slots[cls] : 1u;
}

/* Room for need bytes in class cls's reserved slots, or in the shared part. */
/* A reserved slot of cls free with 'taken' more of them in use. */
static int reserve_fits_after(const gt_mailbox_acct *mb, unsigned cls, unsigned need,
                              unsigned taken) {
  /* on every try of every packet: the slots looked up here, not through
   * gt_mb_res_slots (a call on the 68000 cost 3 % of a frame) */
  if (cls >= mb->nclasses || need > mb->reserve_bytes)
    return 0;
  return mb->res_used[cls] + taken < (mb->res_slots ? mb->res_slots[cls] : 1u);
}

static int reserve_fits(const gt_mailbox_acct *mb, unsigned cls, unsigned need) {
  return reserve_fits_after(mb, cls, need, 0);
}

static int shared_fits(const gt_mailbox_acct *mb, unsigned need) {
  return mb->shared_used + need <= mb->shared_cap;
}

int gt_mb_can_admit(const gt_mailbox_acct *mb, unsigned cls, unsigned len) {
  unsigned need = len + GT_MAILBOX_SLOT_HEADER;
  return reserve_fits(mb, cls, need) || shared_fits(mb, need);
}

int gt_mb_admit(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t *in_reserve) {
  uint8_t r = reserve_fits(mb, cls, len + GT_MAILBOX_SLOT_HEADER) ? 1u : 0u;
  int rc = gt_mb_admit_as(mb, cls, len, r);
  if (rc == GT_OK)
    *in_reserve = r;
  return rc;
}

int gt_mb_trial_admit(const gt_mailbox_acct *mb, gt_mb_trial *t, unsigned cls, unsigned len) {
  unsigned need = len + GT_MAILBOX_SLOT_HEADER, taken = 0;
  for (unsigned k = 0; k < t->nres; k++)
    taken += t->res_cls[k] == cls;
  if (reserve_fits_after(mb, cls, need, taken)) { /* the trial's own counted */
    if (t->nres == GT_MB_TRIAL_MAX)
      return GT_EINVAL;
    t->res_cls[t->nres++] = (uint8_t)cls;
    return GT_OK;
  }
  if (mb->shared_used + t->shared + need > mb->shared_cap)
    return GT_EFULL;
  t->shared += need;
  return GT_OK;
}

int gt_mb_admit_as(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t in_reserve) {
  unsigned need = len + GT_MAILBOX_SLOT_HEADER;
  if (in_reserve) {
    if (!reserve_fits(mb, cls, need))
      return GT_EFULL;
    mb->res_used[cls]++;
  } else {
    if (!shared_fits(mb, need))
      return GT_EFULL;
    mb->shared_used += need;
  }
  mb->used += need;
  if (mb->used > mb->peak)
    mb->peak = mb->used;
  return GT_OK;
}

int gt_mb_release(gt_mailbox_acct *mb, unsigned cls, unsigned len, uint8_t in_reserve) {
  /* lengths are 16-bit on every link; the bound keeps need from wrapping */
  if (len > 0xFFFFu)
    return GT_EINVAL;
  unsigned need = len + GT_MAILBOX_SLOT_HEADER;
  if (need > mb->used)
    return GT_EINVAL;
  if (in_reserve) {
    if (cls >= mb->nclasses || mb->res_used[cls] == 0 || need > mb->reserve_bytes)
      return GT_EINVAL;
    mb->res_used[cls]--;
  } else {
    if (need > mb->shared_used)
      return GT_EINVAL;
    mb->shared_used -= need;
  }
  mb->used -= need;
  return GT_OK;
}
