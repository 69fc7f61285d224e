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

/* What the node has done, finer than the wire's counters (which count
 * what reached a result): every plan computed, retried or dropped, the
 * tests by kind, the bytes moved. Never sent; the in-process array's clock
 * (sim/gt_timing.h) charges each step by how these moved, and the
 * cycle-exact harness (tests/m68k) fits its 68000 costs to them. Counted
 * from gt_node_init, kept over RESET (they only ever grow). */
typedef struct {
  uint32_t steps;        /* gt_node_step calls */
  uint32_t host_msgs;    /* host messages handled (taken off the host line) */
  uint32_t host_bytes;   /* their bytes */
  uint32_t answers;      /* messages sent to the host */
  uint32_t answer_bytes; /* their bytes */
  uint32_t records;      /* set-up records handled, from the host or a link */
  uint32_t record_bytes; /* their bytes */
  uint32_t records_on;   /* set-up records handed on to a neighbour */
  uint32_t stored;       /* surfaces stored */
  uint32_t indexed;      /* surfaces indexed at SETUP_END (sort or octree) */
  uint32_t rx_packets;   /* ray and return packets decoded from links */
  uint32_t tx_packets;   /* ray and return packets encoded onto links */
  uint32_t self_packets; /* packets put in the node's own queue */
  uint32_t ray_plans;    /* rays processed (the search and shading), not shadow */
  uint32_t shadow_plans; /* shadow rays processed */
  uint32_t forwards;     /* rays handed on without a search (toward origin, edge) */
  uint32_t tests_sphere; /* intersection tests by kind */
  uint32_t tests_polygon;
  uint32_t poly_verts; /* vertices of the polygons tested */
  uint32_t tests_cone;
  uint32_t oct_cells;     /* octree leaves walked */
  uint32_t hits;          /* hits shaded */
  uint32_t children;      /* rays and returns a hit created */
  uint32_t return_plans;  /* return packets routed (each try) */
  uint32_t absorbed;      /* return packets added into a pixel */
  uint32_t eye_rays;      /* primary rays generated */
  uint32_t plan_checks;   /* plans checked for room on their outputs */
  uint32_t plans_blocked; /* ... and found an output full */
  uint32_t pixels_sent;   /* pixels read back */
  /* what the cycle-exact fit (bench/m68k/fit_costs.py) needed besides: */
  uint32_t escapes;     /* returns of rays that left the array or reached their light */
  uint32_t box_tests;   /* surface-box overlap tests: set-up storage and the octree build */
  uint32_t box_polys;   /* ... the polygons among them */
  uint32_t box_tris;    /* ... and those polygons' fan triangles */
  uint32_t selfq_moves; /* own-queue entries moved up when one before them was taken */
  uint32_t fan_tests;   /* polygon tests that met the plane in front (the fan test ran) */
  uint32_t fan_verts;   /* ... and their vertices */
  uint32_t wait_checks; /* waiting plans checked for room */
  uint32_t scanned;     /* waiting packets looked at for one that may move */
  uint32_t wait_moves;  /* places moved up when a packet before them left */
  uint32_t
      wait_memo; /* ... passed over: their plan found no room since room last came free there */
  uint32_t wait_rescans; /* wait checks that found room at the output waited for */
  uint32_t wait_finds;   /* plan-table entries compared to find a blocked plan's entry */
  uint32_t area_points;  /* points of area lights drawn (where a shadow ray is planned, and at
                            every node it passes, to know how far its light is) */
  uint32_t lobe_draws;   /* reflected and refracted rays spread over a lobe */
  uint32_t motion_times; /* rays' instants computed (once a ray, at its first moving surface) */
  uint32_t moving_tests; /* tests of moving surfaces (the surface moved to the ray's instant) */
  uint32_t moving_verts; /* ... the vertices of the moving polygons among them */
} gt_node_work;
const gt_node_work *gt_node_work_of(const gt_node *n);

/* Mailbox classes for a recursion limit (the sim configures link mailboxes
 * with the same classes as the nodes). */
unsigned gt_node_class_count(unsigned max_depth);

/* Cells of an array whose volumes (grown by GT_STORE_MARGIN) a surface's
 * bounding box touches; set-up records are sent by the host to the lo
 * corner and spread from there. */
void gt_surface_cells(const gt_surface *s, const uint8_t dims[3], uint8_t lo[3], uint8_t hi[3]);

#endif
