/*
 * gt_errors.c - GT_E* codes to exit statuses (see gt_errors.h).
 */
#include "gt_errors.h"

int gt_exit_status(int gt_rc) {
  switch (gt_rc) {
  case GT_OK:
    return GT_EXIT_OK;
  case GT_ENOMEM:
    return GT_EXIT_MEMORY;
  case GT_EINVAL:
    return GT_EXIT_INPUT;
  default:
    return GT_EXIT_FAIL;
  }
}
