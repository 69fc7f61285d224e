/*
 * gt_analyze.h - the paper's analysis (Cleary et al., sections 4 and 5):
 * the empty, wall and cylinder scenes in the geometry of Table III, a lean
 * counting mode that scales to 10,000 processors, and the Table III
 * formulae. docs/analysis.md.
 */
#ifndef GT_ANALYZE_H
#define GT_ANALYZE_H

#include <stddef.h>
#include <stdint.h>
#include "gt_map.h"

enum { GT_ASCENE_EMPTY = 1, GT_ASCENE_WALL = 2, GT_ASCENE_CYLINDER = 3 };

/* The paper's scene in array space: the unit cube, the eye on its axis at
 * distance d (cube widths) in front of the front face, the w x h pixels
 * evenly covering the front face. Surfaces are perfect mirrors, there are
 * no lights and the background is black, so a ray's work ends when it
 * leaves the cube. GT_OK, or GT_EINVAL (d out of range) or GT_ENOMEM with
 * the message in err. */
int gt_analysis_scene(int which, unsigned w, unsigned h, double d, gt_mapped_scene *m, char *err,
                      size_t errcap);

typedef struct {
  unsigned nodes;
  uint64_t *ray_passes;    /* per node */
  uint64_t *return_passes; /* per node */
  uint64_t t_p, t_r, rays, total_passes;
} gt_count_result;

/* Count the work the array does for the scene, the way the paper counts
 * it, without running the array: every ray (and its descendants, and any
 * return packets) is followed through the volumes with the node's own
 * kernels and routing rules, one pass per processor. The per-node counts
 * equal those of the simulated array (tested). GT_OK, or GT_ENOMEM. */
int gt_count_passes(const gt_mapped_scene *m, const uint8_t dims[3], unsigned max_depth,
                    gt_count_result *res);
void gt_count_free(gt_count_result *res);

/* Table III (d = 1) and the paper's general-d square-array result. */
double gt_table3_tp(int cubic, double n_procs, double rays, double d);
void gt_table3_tr(int cubic, double n_procs, double *lo, double *hi);

/* Figure 2: T_P against N, simulated points over the Table III curves,
 * as a PNG at path; t_time, if not NULL, a second set of points (the
 * clock's frame times, in T_P's units). GT_OK, or with a message in err
 * GT_ENOMEM or GT_EFAIL (the plot cannot be drawn or written). */
int gt_analyze_plot(const char *path, int cubic, const double *n_procs, const double *t_p,
                    const double *t_time, unsigned count, double rays, double d, const char *scene,
                    char *err, size_t errcap);

/* gridtrace analyze ... (argv[1] == "analyze") */
int gt_cmd_analyze(int argc, char **argv);

#endif
