/*
 * gt_opts_min.h - the minimal 68000 image (build/m68k-min/
 * gridtrace-node-min.elf, -DGT_OPT_FILE='"gt_opts_min.h"'): every optional
 * feature of gt_opt.h out. It renders spheres and flat polygons, tests
 * every surface a node stores, and refuses cones, smooth patches, sampling, the lens, fog, area
 * lights, lobes and motion; the host learns that from IDENTIFY. A new option adds its line here.
 */
#ifndef GT_OPTS_MIN_H
#define GT_OPTS_MIN_H

#define GT_OPT_OCTREE 0
#define GT_OPT_CONES 0
#define GT_OPT_SMOOTH 0
#define GT_OPT_EXACT_OVERLAP 0
#define GT_OPT_WAIT_RECORDS 0
#define GT_OPT_SAMPLES 0
#define GT_OPT_DOF 0
#define GT_OPT_FOG 0
#define GT_OPT_DISTRIBUTED 0
#define GT_OPT_MOTION 0

#endif
