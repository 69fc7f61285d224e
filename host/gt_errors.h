/*
 * gt_errors.h - the one error convention of gridtrace, and where it ends.
 *
 * Library code (protocol/, firmware/, sim/, host/ below the commands)
 * returns GT_OK or a negative GT_E* code (protocol/gt_wire.h) and, where
 * a person will read it, a message in a caller's buffer. Only the command
 * layer turns a code into the process's exit status, with gt_exit_status.
 */
#ifndef GT_ERRORS_H
#define GT_ERRORS_H

#include "gt_wire.h"

/* Exit statuses of the gridtrace tool. */
enum { GT_EXIT_OK = 0, GT_EXIT_FAIL = 1, GT_EXIT_INPUT = 2, GT_EXIT_MEMORY = 3 };

/* GT_OK: 0. GT_EINVAL (invalid input: a scene, an option, a configuration
 * that cannot be built): 2. GT_ENOMEM (out of memory, a node's or this
 * machine's): 3. Anything else (GT_ESYS: a system call failed; a line or
 * a node failed; a state that should not happen): 1. */
int gt_exit_status(int rc);

#endif
