/*
 * gt_kernel.h - the scalar arithmetic the kernels are written in, private
 * to the kernel sources (gt_geom.c, gt_shade.c, gt_cone_fx.c,
 * gt_cone_ref.c, gt_kernel_fx.c).
 *
 * One source, two builds: gt_geom.c and gt_shade.c hold each kernel's
 * control flow once; every step whose arithmetic differs between the
 * fixed-point firmware and the double-precision reference is a helper
 * with the same name and meaning in both, defined in gt_kernel_fx.h
 * (formats: docs/fixed-point.md) or gt_kernel_ref.h. Each fixed-point
 * helper is the expression the fixed kernels have always computed, so the
 * firmware's results are bit for bit what they were; each reference helper
 * likewise. Where the two builds do not share an algorithm (the cone
 * kernel), each build has its own file.
 *
 * The types (integers in the fixed build, double in the reference):
 *   gt_kint   a small exact quantity: coordinate differences, edges, a
 *             pixel offset (int32_t)
 *   gt_wide   a product or a time before it is clamped to gt_tval (int64_t)
 *   gt_kdot   the dot product of two unit vectors (int32_t, Q28)
 *   gt_kcos   a cosine (int32_t, Q1.14)
 *   gt_klevel a diffuse or specular level (int32_t, Q1.15)
 *   gt_kshare the reflected share of a ray's weight (uint32_t, Q1.15,
 *             may exceed 1)
 */
#ifndef GT_KERNEL_H
#define GT_KERNEL_H

#include "gt_types.h"

/* A call is much shorter than an inlined 64-bit multiply or divide on the
 * 68000 (the image has no room to spare). */
#if defined(__GNUC__) && !GT_HOST_FAST
#define GT_NOINLINE __attribute__((noinline))
/* The same for a helper defined in a header: a kernel file that does not
 * use it (there is one copy per file that does) is not warned about it. */
#define GT_NOINLINE_HELPER __attribute__((noinline, unused))
#elif defined(__GNUC__) /* the host: the compiler chooses (the same results) */
#define GT_NOINLINE
#define GT_NOINLINE_HELPER __attribute__((unused))
#else
#define GT_NOINLINE
#define GT_NOINLINE_HELPER
#endif

#if GT_REFERENCE
#include "gt_kernel_ref.h"
#else
#include "gt_kernel_fx.h"
#endif

/* The cone kernel's parts that gt_geom.c dispatches to (gt_cone_fx.c,
 * gt_cone_ref.c; only with GT_OPT_CONES). gt_cone_normal: the outward unit
 * normal at p. gt_cone_bounds: the box of the two end discs. */
void gt_cone_normal(const gt_surface *s, const gt_pos p[3], gt_dirc n[3]);
void gt_cone_bounds(const gt_surface *s, gt_pos mn[3], gt_pos mx[3]);

#endif
