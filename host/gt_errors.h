/*
 * gt_errors.h - the one error convention of the host tool.
 *
 * Library code in host/ (and sim/, protocol/, firmware/) returns GT_OK or
 * a negative GT_E* code (protocol/gt_wire.h) and, where it can, a
 * one-line message in the caller's err buffer; it never returns a process
 * exit status and never exits. Only the command layer (host/main.c and
 * the gt_cmd_* functions) turns a code into the exit status of the
 * gridtrace tool with gt_exit_status; gridtrace(1) documents the
 * statuses.
 */
#ifndef GT_ERRORS_H
#define GT_ERRORS_H

#include "gt_wire.h"

/* Exit statuses of the gridtrace tool. */
enum {
  GT_EXIT_OK = 0,     /* success */
  GT_EXIT_FAIL = 1,   /* a failure: a file, process, line, node or library call */
  GT_EXIT_INPUT = 2,  /* invalid input: an option, a value, a scene file */
  GT_EXIT_MEMORY = 3, /* out of memory: the nodes' (the scene does not fit) or the host's */
};

/* The exit status for a GT_E* code: 0 for GT_OK, 3 for GT_ENOMEM, 2 for
 * the codes of invalid input (GT_EINVAL), 1 for every other code (GT_ESYS:
 * a system call failed; GT_EFAIL: a file, line, node or library failed; a
 * state that should not happen). */
int gt_exit_status(int gt_rc);

#endif
