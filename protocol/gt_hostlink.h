/*
 * gt_hostlink.h - the data-link layer of a node's host line (the slow
 * RS-232 line of the Calgary boards): host messages (protocol/gt_hostmsg.h)
 * cut into small fragments, each sent in its own frame (protocol/gt_frame.h:
 * COBS, CRC-16, 0x00 delimiter) with a sequence number, acknowledged by the
 * receiver and sent again by the sender when no acknowledgement comes in
 * time. docs/protocol.md ("Host link") gives the layouts and test vectors;
 * protocol/python/gthostlink.py is the Python twin.
 *
 * Why fragments of 64 bytes: a noisy line corrupts frames in proportion to
 * their length. At one fault per hundred bytes a 2 KB frame would almost
 * never arrive whole; a 70-byte one does half the time.
 *
 * Why stop-and-wait (one fragment in flight per direction): it needs no
 * window buffers on a node with 128 KB, and on a line where the host waits
 * for each node's answer anyway it costs only the acknowledgement's few
 * bytes of turnaround.
 *
 * Why a constant retransmission timeout, not one that backs off: a
 * dedicated line has no congestion to back off from, and a repeat costs
 * only line time. Measured in tests/unit/test_hostlink.c's noisy-line
 * model, doubling the timeout after each repeat (up to 8x) made 200
 * messages take 2.8 times as long at 1% damaged bytes and 7.5 times at 5%;
 * the few needless repeats a busy host causes are cheaper.
 *
 * Time is an input (every call that may send takes `now`, a millisecond
 * clock that may wrap), so retransmission is tested without sleeping. The
 * layer allocates nothing: the caller gives it its message buffers.
 */
#ifndef GT_HOSTLINK_H
#define GT_HOSTLINK_H

#include <stddef.h>
#include <stdint.h>
#include "gt_frame.h"

/* Message bytes per DATA frame. */
#define GT_HL_FRAG_MAX 64u
/* Flags byte (byte 0 of every frame's payload): bits 1-0 the kind, bit 2
 * SYN (first fragment of a session: a 16-bit nonce follows the sequence
 * number; an ACK of that fragment carries SYN and the nonce too), bit 3 MORE (more fragments of
 * this message follow). The other bits must be 0. */
enum { GT_HL_DATA = 1, GT_HL_ACK = 2 };
#define GT_HL_KIND_MASK 0x03u
#define GT_HL_F_SYN 0x04u
#define GT_HL_F_MORE 0x08u
/* On an ACK the MORE bit means HELD: "I have your last fragment, but I am
 * still holding the message before it" (the receiver acknowledges a
 * message only when it takes it). The sender then repeats that fragment
 * only every GT_HL_HELD_FACTOR timeouts, instead of every timeout, until
 * the real ACK comes. */
#define GT_HL_F_HELD GT_HL_F_MORE
#define GT_HL_HELD_FACTOR 8u
/* flags, seq, nonce (SYN only), data */
#define GT_HL_HEADER_MAX 4u
#define GT_HL_PAYLOAD_MAX (GT_HL_HEADER_MAX + GT_HL_FRAG_MAX)
#define GT_HL_FRAME_MAX GT_FRAME_ENCODED_MAX(GT_HL_PAYLOAD_MAX)
/* The longest payload the receiver keeps: what a frame of GT_HL_FRAME_MAX
 * encoded bytes decodes to (so longer fragments are refused by their
 * header check, bad_header, as they always were, not by the framing). */
#define GT_HL_DECODED_MAX (GT_HL_FRAME_MAX - 3u)
#define GT_HL_ACK_FRAME_BYTES 6u /* COBS code, flags, seq, CRC x 2, 0x00 */
#define GT_HL_ACK_FRAME_MAX 8u   /* the ACK of a SYN fragment: + nonce u16 */

/* Who opens a session: the host (initiator) starts it with a SYN; the node
 * (responder) takes any new SYN as a fresh start, drops what it was
 * sending, and marks its own next frame SYN with the same nonce. */
enum { GT_HL_INITIATOR = 0, GT_HL_RESPONDER = 1 };

typedef void (*gt_hl_write_fn)(void *ctx, const uint8_t *bytes, size_t n);

typedef struct {
  uint32_t frames_in;   /* good frames received */
  uint32_t bad_frames;  /* CRC, COBS or length failures, oversize frames included */
  uint32_t bad_header;  /* good CRC but unknown kind or flags, or wrong length */
  uint32_t out_of_seq;  /* DATA neither expected nor a repeat of the last one */
  uint32_t duplicates;  /* DATA already accepted (our ACK was lost): acknowledged again */
  uint32_t too_long;    /* messages longer than the receive buffer: dropped */
  uint32_t frames_out;  /* frames sent: DATA, ACK, repeats */
  uint32_t retransmits; /* DATA frames sent again after the timeout */
  uint32_t bytes_in, bytes_out;
} gt_hl_stats;
#define GT_HL_STATS_FIELDS 10u

typedef struct {
  /* receiving */
  gt_frame_rx dec;
  uint8_t decbuf[GT_HL_DECODED_MAX];
  uint8_t *rx;   /* reassembly buffer (caller's) */
  size_t rx_cap; /* its size: the longest message accepted */
  size_t rx_len;
  uint8_t rx_ready;    /* a whole message waits for gt_hl_take */
  uint8_t rx_dropping; /* the message being received is too long */
  uint8_t rx_synced;   /* rx_expect is valid (a SYN was accepted) */
  uint8_t rx_expect;   /* next sequence number */
  uint8_t rx_last_flags;
  uint16_t rx_nonce; /* of the session (responder: the peer's; initiator: ours) */
  /* sending */
  uint8_t *tx; /* message being sent (caller's buffer) */
  size_t tx_cap, tx_len, tx_off;
  uint8_t txframe[GT_HL_FRAME_MAX]; /* the fragment in flight, encoded */
  size_t txframe_len;
  uint8_t tx_busy;     /* a message is being sent */
  uint8_t tx_waiting;  /* a fragment is in flight, not yet acknowledged */
  uint8_t tx_seq;      /* the in-flight or next fragment's number */
  uint8_t tx_syn_next; /* the next fragment opens the session */
  uint8_t tx_held;     /* the receiver said HELD for the fragment in flight */
  uint16_t tx_nonce;
  uint32_t tx_sent_at; /* when the in-flight fragment was last sent */
  uint32_t tx_tries;   /* times it has been sent */
  uint32_t rto;        /* retransmission timeout, ms */
  uint8_t role;
  uint32_t sessions; /* responder: sessions started (so the node can tell) */
  gt_hl_write_fn write;
  void *ctx;
  gt_hl_stats st;
} gt_hl;

void gt_hl_init(gt_hl *hl, int role, uint8_t *rx, size_t rx_cap, uint8_t *tx, size_t tx_cap,
                uint32_t rto_ms, gt_hl_write_fn write, void *ctx);
/* Initiator: open a session. The next message sent carries SYN and this
 * nonce; frames of any earlier session are ignored from now on. */
void gt_hl_connect(gt_hl *hl, uint16_t nonce);

/* Feed received bytes. Acknowledgements, and the next fragment of a
 * message whose fragment was acknowledged, are written from inside. */
void gt_hl_feed(gt_hl *hl, const uint8_t *bytes, size_t n, uint32_t now);
/* A whole message has arrived: returns its length (the bytes are at
 * hl->rx until the call after gt_hl_take), 0 if none, GT_ESHORT if the
 * message that arrived was too long and was dropped. */
int gt_hl_peek(const gt_hl *hl);
/* Done with the message: acknowledges it, so the peer may send the next. */
void gt_hl_take(gt_hl *hl);

/* 1 if a new message may be sent now (the last one is fully acknowledged). */
int gt_hl_can_send(const gt_hl *hl);
/* Send a message (copied into the tx buffer): GT_OK, GT_EFULL while the
 * previous one is still going, GT_EINVAL if empty or longer than tx_cap. */
int gt_hl_send(gt_hl *hl, const uint8_t *msg, size_t len, uint32_t now);
/* Retransmit the in-flight fragment if its timeout has passed. */
void gt_hl_poll(gt_hl *hl, uint32_t now);
/* Milliseconds until gt_hl_poll has something to do (0: now), or -1 when
 * nothing is in flight: how long a caller may sleep. */
long gt_hl_timeout(const gt_hl *hl, uint32_t now);

#endif
