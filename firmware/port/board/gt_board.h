/*
 * gt_board.h - the board port: the node firmware on a 68000 board whose
 * links and host line are dual-ported memory (DPRAM) shared with a
 * backplane, the way the Calgary boards' mailboxes were. The one board
 * that exists is emulated: bench/m68k/musashi_array.py runs every node's
 * image cycle by cycle on Musashi and plays the backplane (docs/timing.md,
 * "The cycle-exact array").
 *
 * The node's CPU does everything a board's CPU would: it reads packets
 * where they lie in its incoming mailboxes, copies each packet it sends
 * into the outgoing mailbox, keeps the room accounting of the mailboxes it
 * fills and applies the releases its neighbours report. The backplane does
 * what the hardware would: it moves bytes from one board's memory to its
 * neighbour's, keeps the order of an incoming mailbox (a slot is taken by
 * one call, GT_BOARD_SVC_REMOVE) and carries the host line's messages.
 *
 * The port calls the backplane through one A-line instruction
 * (GT_BOARD_TRAP), a service number in %d0 and arguments in %d1, %d2.
 * Everything the backplane does for a node step becomes visible to the
 * other nodes when that step ends (GT_BOARD_SVC_STEP).
 */
#ifndef GT_BOARD_H
#define GT_BOARD_H

#include <stdint.h>

/* The A-line opcode of the backplane call: the first trap the backplane
 * allocates (machine68k numbers them from 0), which it checks. */
#define GT_BOARD_TRAP 0xA000u

enum {
  GT_BOARD_SVC_BOOT = 1,   /* the port is up: the backplane fills in the configuration */
  GT_BOARD_SVC_READY = 2,  /* gt_node_init is done: %d1 = address of the node's gt_node_work */
  GT_BOARD_SVC_STEP = 3,   /* a gt_node_step ended: %d1 = what it returned (GT_STEP_*) */
  GT_BOARD_SVC_REMOVE = 4, /* take entry %d2 out of the incoming mailbox of link %d1 */
  GT_BOARD_SVC_FAULT = 5   /* the port cannot go on: %d1 = GT_BOARD_FAULT_* */
};

enum {
  GT_BOARD_FAULT_CONFIG = 1,  /* the backplane's configuration is out of range */
  GT_BOARD_FAULT_INIT = 2,    /* gt_node_init failed */
  GT_BOARD_FAULT_TX_FULL = 3, /* a step sent more than the outgoing area holds */
  GT_BOARD_FAULT_RELEASE = 4  /* a release that matches no room in use */
};

#define GT_BOARD_MAGIC 0x47544231u /* "GTB1": the backplane has configured the board */

/* Sizes of the DPRAM areas. */
#define GT_BOARD_HOST_IN_MAX 1568u  /* the longest host message: a set-up record and more */
#define GT_BOARD_RELEASES 2048u     /* releases waiting to be applied */
#define GT_BOARD_TX_BYTES 12288u    /* packets one step sends */
#define GT_BOARD_INBOX_ENTRIES 344u /* a 4 KB mailbox of return packets */
#define GT_BOARD_INBOX_BYTES 4096u  /* the packet bytes of one incoming mailbox */
#define GT_BOARD_TX_HEADER 12u      /* link, cls, in_res, 0, len u16, 0 u16, chain u32 */

/* A release: the neighbour across link took a packet this node sent. */
typedef struct {
  uint8_t link, cls, in_res, unused;
  uint16_t len, unused2;
} gt_board_release;

/* An entry of an incoming mailbox: its bytes at bytes[off], len of them. */
typedef struct {
  uint16_t off, len;
  uint32_t chain;
} gt_board_entry;

typedef struct {
  uint32_t count; /* entries [0, count) are the packets waiting, oldest first */
  gt_board_entry e[GT_BOARD_INBOX_ENTRIES];
  uint8_t bytes[GT_BOARD_INBOX_BYTES];
} gt_board_inbox;

/* The node's dual-ported memory. Written by the node: host_in_len (to 0),
 * host_out, host_out_len, rel_count (to 0), tx, tx_count, tx_used,
 * changed (to 0). Everything else is the backplane's. */
typedef struct {
  uint32_t magic;
  uint32_t node_ram, mailbox_bytes, max_depth, link_mask;
  uint32_t changed;      /* GT_PORT_* bits: what arrived, where room was released */
  uint32_t host_in_len;  /* the host message waiting in host_in; 0: none */
  uint32_t host_out_len; /* the answer in host_out, until the backplane takes it */
  uint32_t host_busy;    /* 1 while the line still sends the answer before */
  uint32_t rel_count;    /* releases waiting in rel */
  uint32_t tx_count;     /* packets in tx, sent during this step */
  uint32_t tx_used;      /* their bytes, headers included */
  uint8_t host_in[GT_BOARD_HOST_IN_MAX];
  uint8_t host_out[256];
  gt_board_release rel[GT_BOARD_RELEASES];
  uint8_t tx[GT_BOARD_TX_BYTES];
  gt_board_inbox in[6];
} gt_board_dpram;

/* Where the fields are, for the backplane: gt_board_layout[GT_BOARD_L_*]
 * (a table in the image, so the backplane never assumes a struct layout). */
enum {
  GT_BOARD_L_SIZE,
  GT_BOARD_L_MAGIC,
  GT_BOARD_L_NODE_RAM,
  GT_BOARD_L_MAILBOX_BYTES,
  GT_BOARD_L_MAX_DEPTH,
  GT_BOARD_L_LINK_MASK,
  GT_BOARD_L_CHANGED,
  GT_BOARD_L_HOST_IN_LEN,
  GT_BOARD_L_HOST_OUT_LEN,
  GT_BOARD_L_HOST_BUSY,
  GT_BOARD_L_REL_COUNT,
  GT_BOARD_L_TX_COUNT,
  GT_BOARD_L_TX_USED,
  GT_BOARD_L_HOST_IN,
  GT_BOARD_L_HOST_OUT,
  GT_BOARD_L_REL,
  GT_BOARD_L_TX,
  GT_BOARD_L_IN,
  GT_BOARD_L_INBOX_SIZE,
  GT_BOARD_L_INBOX_E,
  GT_BOARD_L_INBOX_BYTES,
  GT_BOARD_L_ENTRY_SIZE,
  GT_BOARD_L_RELEASE_SIZE,
  GT_BOARD_L_COUNT
};

#endif
