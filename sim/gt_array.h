/*
 * gt_array.h - an array of nodes as the host sees it, whatever carries
 * it: one operations table, three backends.
 *
 *   in-process       sim/gt_sim.c      every node in this process, run
 *                                      round-robin; host messages pass whole
 *   node processes   sim/gt_procs.c    a process per node on a backplane of
 *                    + host/gt_remote.c pipes; the host's end of each host
 *                                      line runs over the backplane's pipes
 *   host lines       host/gt_remote.c  boards reached only through their host
 *                    over host/gt_lines.c, host/gt_bridge.c (serial, USB, HID)
 *
 * host/gt_array_open.h opens one by transport. The host only calls the
 * gt_array_* functions below; a backend fills a gt_array_ops and embeds a
 * gt_array as the first member of its own state (gt_array_init).
 *
 * The table lives in sim/, the lowest layer that implements it, so the
 * in-process array implements it directly; the backends that need the
 * host's end of the host-line protocol are in host/.
 */
#ifndef GT_ARRAY_H
#define GT_ARRAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "gt_hostlink.h"

typedef struct gt_array gt_array;

/* The array's clock (the in-process array: sim/gt_timing.h). */
typedef struct {
  int timed;          /* 1: 68000 cycles at hz; 0: one unit per step */
  uint32_t hz;        /* clock units per second (0 untimed) */
  uint32_t baud;      /* host lines (0: messages pass at once) */
  uint32_t quantum;   /* window length, in clock units */
  unsigned threads;   /* threads the nodes ran on */
  uint64_t now;       /* the array's time */
  uint64_t windows;   /* windows run (barriers) */
  const char *source; /* where the costs come from */
} gt_array_clock;

/* One node's time and traffic, from the array's clock. */
typedef struct {
  uint64_t busy, blocked, idle; /* clock units */
  uint64_t steps;
  struct {
    uint64_t packets, bytes; /* sent out on the link */
    uint64_t fill_area;      /* sum over time of the bytes its mailbox held x time */
  } link[6];
  uint64_t line_to_node_bytes, line_to_host_bytes; /* on its host line, framed */
  uint64_t line_to_node_busy, line_to_host_busy;   /* clock units the line was sending */
} gt_array_node_time;

/* A node's state over time, for --timeline: per bucket of bucket_len
 * clock units, the busy, blocked and idle units. */
typedef struct {
  unsigned buckets;
  uint64_t bucket_len;
  const uint32_t (*state)[3]; /* [bucket][busy, blocked, idle] */
} gt_array_timeline;

/* Entries marked optional may be NULL: the gt_array_* call then gives the
 * answer stated there. Node ids are checked before a backend is called. */
typedef struct {
  /* Queue a host message for node id: GT_OK or a negative GT_E* code. */
  int (*host_send)(gt_array *a, unsigned id, const uint8_t *msg, size_t len);
  /* The next message from node id: its length, 0 if none is waiting, or
   * GT_ESHORT if cap is too small. */
  int (*host_recv)(gt_array *a, unsigned id, uint8_t *buf, size_t cap);
  /* Let the array work for up to 'rounds' rounds; returns how much moved. */
  uint64_t (*run)(gt_array *a, unsigned rounds);
  /* Optional (never fails): the message once the array has failed (a node
   * broke a rule, stopped, went silent, a line broke), else NULL. */
  const char *(*failure)(const gt_array *a);
  /* Optional (0): counters of the host's end of node id's host line into
   * *out, 1; or 0 when host messages pass whole. */
  int (*line_stats)(const gt_array *a, unsigned id, gt_hl_stats *out);
  /* Optional (NULL): the line node id is reached on ("/dev/pts/4"). */
  const char *(*line_name)(const gt_array *a, unsigned id);
  /* Optional (0): peak bytes ever held by any mailbox into node id. */
  uint32_t (*mailbox_peak)(const gt_array *a, unsigned id);
  /* Optional (0, all zero): bytes waiting now in the mailboxes into node
   * id, per link; the total. */
  uint64_t (*mailbox_into)(const gt_array *a, unsigned id, uint32_t per_link[6]);
  /* Optional (0, 0): packets held back by a random schedule, and the
   * rounds they waited in all. */
  void (*schedule_stats)(const gt_array *a, uint64_t *delayed, uint64_t *rounds);
  /* Optional (0): the array's clock into *out, 1; 0 where there is none. */
  int (*clock)(const gt_array *a, gt_array_clock *out);
  /* Optional (0): node id's time and traffic into *out, 1. */
  int (*node_time)(const gt_array *a, unsigned id, gt_array_node_time *out);
  /* Optional (0): start recording node states for a timeline (call before
   * the frame): GT_OK or GT_ENOMEM. */
  int (*timeline_start)(gt_array *a);
  /* Optional (0): node id's recorded states, 1. */
  int (*timeline)(const gt_array *a, unsigned id, gt_array_timeline *out);
  /* Free the backend's state (the gt_array is part of it). */
  void (*destroy)(gt_array *a);
  /* 1 if a run that moved nothing proves a stall: every node was given
   * its turn (in-process). 0 where nodes run on their own clocks and may
   * just be slow. */
  int stall_is_exact;
} gt_array_ops;

struct gt_array {
  const gt_array_ops *ops;
  unsigned nnodes;
  uint8_t dims[3]; /* cells per axis; all 0 for lines of no known shape */
  FILE **trace;    /* gt_array_trace: per node, to and from */
};

/* For backends: a over nnodes nodes; dims NULL when the lines are not
 * known to form an array (`gridtrace nodes`). */
void gt_array_init(gt_array *a, const gt_array_ops *ops, unsigned nnodes, const uint8_t dims[3]);

/* GT_OK, or GT_EINVAL with a message: the array of dims has 1..65535
 * nodes, each with more memory than the firmware image reserve plus 8 KB.
 * What every backend asks of its configuration. */
int gt_array_check_shape(const uint8_t dims[3], uint32_t node_ram, char *err, size_t errcap);

unsigned gt_array_node_count(const gt_array *a);
void gt_array_node_cell(const gt_array *a, unsigned id, uint8_t cell[3]);
unsigned gt_array_node_id(const gt_array *a, const uint8_t cell[3]);

int gt_array_host_send(gt_array *a, unsigned id, const uint8_t *msg, size_t len);
int gt_array_host_recv(gt_array *a, unsigned id, uint8_t *buf, size_t cap);
uint64_t gt_array_run(gt_array *a, unsigned rounds);
/* Non-zero once the array has failed, with the message in err. */
int gt_array_failed(const gt_array *a, char *err, size_t errcap);
int gt_array_stall_is_exact(const gt_array *a);
int gt_array_line_stats(const gt_array *a, unsigned id, gt_hl_stats *out);
const char *gt_array_line_name(const gt_array *a, unsigned id);
uint32_t gt_array_mailbox_peak(const gt_array *a, unsigned id);
uint64_t gt_array_mailbox_into(const gt_array *a, unsigned id, uint32_t per_link[6]);
void gt_array_schedule_stats(const gt_array *a, uint64_t *delayed, uint64_t *rounds);
/* 1 with *out filled if the array keeps a clock, else 0. */
int gt_array_clock_of(const gt_array *a, gt_array_clock *out);
int gt_array_node_time_of(const gt_array *a, unsigned id, gt_array_node_time *out);
/* GT_OK, GT_ENOTSUP (no clock) or GT_ENOMEM. */
int gt_array_timeline_start(gt_array *a);
int gt_array_timeline_of(const gt_array *a, unsigned id, gt_array_timeline *out);

/* Write every host message from now on to dir/node-ID.to (host to node)
 * and dir/node-ID.from (node to host), each as a u16 big-endian length
 * and the bytes: what a bench engineer replays over a serial line. GT_OK,
 * GT_ESYS (the directory or a file cannot be made) or GT_ENOMEM, with a
 * message. */
int gt_array_trace(gt_array *a, const char *dir, char *err, size_t errcap);
void gt_array_destroy(gt_array *a);

#endif
