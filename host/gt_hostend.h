/*
 * gt_hostend.h - the host's end of one node's host line: the initiator
 * side of the link layer (protocol/gt_hostlink.h) with a queue of messages
 * waiting to go and a queue of messages that arrived. gt_remote.c keeps
 * one per line, whatever carries the line: the pipes of node processes,
 * serial ports, a USB/HID bridge.
 */
#ifndef GT_HOSTEND_H
#define GT_HOSTEND_H

#include <stddef.h>
#include <stdint.h>
#include "gt_hostlink.h"

typedef struct gt_hostend gt_hostend;

/* write(ctx, bytes, n) puts bytes on the line; nonce opens the session. */
gt_hostend *gt_hostend_create(uint32_t rto_ms, gt_hl_write_fn write, void *ctx, uint16_t nonce);
void gt_hostend_destroy(gt_hostend *h);
/* Queue a message (sent when the ones before it are acknowledged). */
int gt_hostend_send(gt_hostend *h, const uint8_t *msg, size_t len, uint32_t now);
/* Next message that arrived: length, 0 if none, GT_ESHORT if cap is too
 * small (the message stays queued). */
int gt_hostend_recv(gt_hostend *h, uint8_t *buf, size_t cap);
void gt_hostend_feed(gt_hostend *h, const uint8_t *bytes, size_t n, uint32_t now);
/* Retransmit if due and start the next queued message. */
void gt_hostend_poll(gt_hostend *h, uint32_t now);
/* ms until gt_hostend_poll has work, -1 if nothing is in flight. */
long gt_hostend_timeout(const gt_hostend *h, uint32_t now);
/* Milliseconds the fragment in flight has waited for its acknowledgement
 * since it was first sent (0 if none): the host gives up on a silent node
 * when this grows too long. */
uint32_t gt_hostend_waiting_ms(const gt_hostend *h, uint32_t now);
const gt_hl_stats *gt_hostend_stats(const gt_hostend *h);
/* What a host loop does for each line every round: retransmit if due,
 * lower *wait_ms to when this line next needs a poll, and return how long
 * its fragment in flight has waited (gt_hostend_waiting_ms) for the
 * caller's silent-node limit. */
uint32_t gt_hostend_tick(gt_hostend *h, uint32_t now, int *wait_ms);
#endif
