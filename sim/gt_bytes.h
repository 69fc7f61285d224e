/*
 * gt_bytes.h - a growable byte buffer, for the output queues that hold
 * what a line or pipe has not taken yet (serial lines, node pipes).
 */
#ifndef GT_BYTES_H
#define GT_BYTES_H

#include <stddef.h>
#include <stdint.h>

/* Room for 'need' bytes in a growable buffer (*buf of *cap bytes, doubled
 * from 'first' as needed): GT_OK, or GT_ENOMEM if memory ran out (the
 * buffer is then as it was). */
int gt_bytes_reserve(uint8_t **buf, size_t *cap, size_t need, size_t first);

#endif
