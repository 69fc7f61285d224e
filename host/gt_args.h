/*
 * gt_args.h - command-line values shared by the gridtrace subcommands, so
 * every command accepts and refuses the same spellings.
 */
#ifndef GT_ARGS_H
#define GT_ARGS_H

#include <stddef.h>

/* A whole decimal integer in [lo, hi] (no sign, no spaces, no suffix):
 * GT_OK, or GT_EINVAL with *out untouched. */
int gt_arg_uint(const char *s, unsigned long lo, unsigned long hi, unsigned long *out);
/* "AxB" or "AxBxC", every part in [1, hi]: the number of parts (2 or 3),
 * or GT_EINVAL. */
int gt_arg_dims(const char *s, unsigned long hi, unsigned long out[3]);

/* "HEAD<sep>TAIL": copies HEAD into head (cap bytes, terminated) and
 * returns TAIL, or NULL if s has no sep or HEAD does not fit. */
const char *gt_arg_split(const char *s, char sep, char *head, size_t cap);

#endif
