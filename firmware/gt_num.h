/*
 * gt_num.h - the node's scalar types. One source, two builds:
 * the fixed-point firmware (formats in docs/fixed-point.md) and the
 * double-precision reference (GT_REFERENCE=1) of the same algorithm.
 *
 * Positions are in "array units" in both builds: the scene's unit cube is
 * [0, 65536)^3, so volume ownership (which node holds a point) is computed
 * by the same formula in both.
 */
#ifndef GT_NUM_H
#define GT_NUM_H

#include <stdint.h>
#include "gt_config.h"

#define GT_CUBE 65536 /* array units per cube edge */

#if GT_REFERENCE
typedef double gt_coord;     /* stored point (vertex, ray origin) */
typedef double gt_pos;       /* computed point, may lie outside the cube */
typedef double gt_dirc;      /* unit-direction component (1.0 == 1.0) */
typedef double gt_tval;      /* distance along a ray, array units */
typedef double gt_weight;    /* ray weight / carried light (1.0 == 1.0) */
typedef double gt_rlight;    /* light in a return packet (1.0 == 1.0) */
typedef double gt_coef;      /* material coefficient (1.0 == 1.0) */
typedef double gt_wpos;      /* wide position (light, eye), array units */
typedef double gt_cam;       /* camera basis component */
typedef double gt_pixel_sum; /* a pixel's accumulated light (1.0 == 1.0) */
#else
typedef uint16_t gt_coord; /* 0..65535 */
typedef int32_t gt_pos;
typedef int16_t gt_dirc;    /* Q1.14 */
typedef int32_t gt_tval;    /* integer array units */
typedef uint8_t gt_weight;  /* 255 == 1.0 */
typedef uint16_t gt_rlight; /* Q4.12, 4096 == 1.0 */
typedef uint16_t gt_coef;   /* Q1.15, 32768 == 1.0 */
typedef int32_t gt_wpos;
typedef int32_t gt_cam;        /* forward has length 2^28 */
typedef uint32_t gt_pixel_sum; /* a pixel's accumulated light, Q4.12 */
#endif

#endif
