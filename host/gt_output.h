/*
 * gt_output.h - what the host tool writes: PNG images (libpng) and JSON
 * statistics. Both write to a temporary file next to the target and
 * rename it into place, so a failure never leaves a partial file. Both
 * return GT_OK, or GT_EFAIL with the message in err.
 */
#ifndef GT_OUTPUT_H
#define GT_OUTPUT_H

#include <stddef.h>
#include "gt_render.h"

/* Whether a file can be written at path later, asked before the work that
 * makes it (a frame can take minutes): creates and removes the temporary
 * file the writers use, and refuses a path that is a directory. GT_OK, or
 * GT_EFAIL with the same message the writer would give. */
int gt_output_probe(const char *path, char *err, size_t errcap);
/* gt_output_probe for each of n paths (NULL ones skipped), and a refusal
 * of two outputs at one path (the second would replace the first); names
 * says which option each came from, for the message. */
int gt_output_probe_all(const char *const *paths, const char *const *names, unsigned n, char *err,
                        size_t errcap);
int gt_write_png(const char *path, const uint8_t *rgb, unsigned w, unsigned h, char *err,
                 size_t errcap);
int gt_write_stats(const char *path, const gt_render_result *r, const gt_render_opts *o,
                   const char *scene, char *err, size_t errcap);
/* The short summary printed on stdout after a render. */
void gt_print_summary(const gt_render_result *r, const gt_render_opts *o, double seconds);

#endif
