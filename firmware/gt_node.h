/*
 * gt_node.h - the node program: Cleary et al.'s two processes
 * (initiation/termination, and ray processing) plus scene set-up, over
 * the port layer (gt_port.h). No allocation: all state lives in the arena
 * the port hands to gt_node_init.
 */
#ifndef GT_NODE_H
#define GT_NODE_H

#include <stdint.h>
#include "gt_port.h"
#include "gt_types.h"

typedef struct gt_node gt_node;

/* Firmware version reported by IDENTIFY (beside GT_PROTOCOL_VERSION). */
#define GT_FIRMWARE_MAJOR 0u
#define GT_FIRMWARE_MINOR 4u
/* The release, as `gridtrace --version` prints it: the firmware version
 * (tests/unit/test_cli.c checks that the two agree). */
#define GT_VERSION "0.4"

/* Lay the node's state out at the start of arena. Returns NULL if the
 * arena cannot even hold the state (then nothing else can run). */
gt_node *gt_node_init(void *arena, uint32_t arena_bytes, gt_port *port);

/* One turn of the event loop: at most one host message and one packet
 * (or one new primary ray). Returns what happened: */
enum {
  GT_STEP_IDLE = 0,    /* nothing to do until something arrives */
  GT_STEP_WORKED = 1,  /* handled a message or moved a packet */
  GT_STEP_BLOCKED = 2, /* has packets, none can move until something arrives or leaves */
  GT_STEP_TRYING = 3,  /* some packets could not move; others are still to be tried */
};
int gt_node_step(gt_node *n);

/* Mailbox classes for a recursion limit (the sim configures link mailboxes
 * with the same classes as the nodes). */
unsigned gt_node_class_count(unsigned max_depth);

/* Cells of an array whose volumes (grown by GT_STORE_MARGIN) a surface's
 * bounding box touches; set-up records are sent by the host to the lo
 * corner and spread from there. */
void gt_surface_cells(const gt_surface *s, const uint8_t dims[3], uint8_t lo[3], uint8_t hi[3]);

#endif
