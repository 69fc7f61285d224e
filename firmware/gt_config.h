/*
 * gt_config.h - every build-time option of the node firmware, with its
 * default and the reason for it. Run-time settings (array shape, node RAM,
 * max depth) come from the host in the CONFIG message and are checked
 * against the limits here.
 */
#ifndef GT_CONFIG_H
#define GT_CONFIG_H

/* GT_REFERENCE: 0 = fixed-point node build (the firmware), 1 = the same
 * algorithm on double precision (the reference renderer). Any other value
 * is a build error, so a misspelled switch cannot silently test nothing. */
#ifndef GT_REFERENCE
#define GT_REFERENCE 0
#endif
#if GT_REFERENCE != 0 && GT_REFERENCE != 1
#error "GT_REFERENCE must be 0 or 1"
#endif

/* GT_HOST_FAST: 1 when the firmware sources are compiled for the host
 * (simulator, native node, host tools), 0 for the 68000. The host build
 * then takes faster forms of a few routines, each giving the same result
 * bit for bit (the integer square root by Newton's method, shifts by a
 * count in place of one-bit loops, helpers inlined); the 68000 image keeps
 * its small code, byte for byte. -DGT_HOST_FAST=0 builds the host with
 * the 68000's forms (to compare the two). */
#ifndef GT_HOST_FAST
#if defined(__m68k__) || !defined(__GNUC__)
#define GT_HOST_FAST 0
#else
#define GT_HOST_FAST 1
#endif
#endif
#if GT_HOST_FAST != 0 && GT_HOST_FAST != 1
#error "GT_HOST_FAST must be 0 or 1"
#endif

/* GT_M68K_KERNELS: 1 when the firmware is compiled for the 68000, whose
 * port (firmware/port/m68k) then supplies the hottest arithmetic in forms
 * shaped for its instruction set, in assembly (gt_fx68k.S): gt_fx_mul,
 * gt_fx_dot3, gt_isqrt64 by Zimmermann's method on divu.w and mulu.w, and
 * gt_point_at on 16 x 16 products.
 * The C forms here stay the portable reference; the two
 * give the same results bit for bit (tests/integration/
 * test_m68k_helpers.sh, 10^6 random cases each under qemu-m68k).
 * -DGT_M68K_KERNELS=0 builds the 68000 image with the C forms. */
#ifndef GT_M68K_KERNELS
#if defined(__m68k__)
#define GT_M68K_KERNELS 1
#else
#define GT_M68K_KERNELS 0
#endif
#endif
#if GT_M68K_KERNELS != 0 && GT_M68K_KERNELS != 1
#error "GT_M68K_KERNELS must be 0 or 1"
#endif

/* The optional features (octree, cones, smooth patches, ...). */
#include "gt_opt.h"

/* Node memory budget: the Calgary boards had 128 KB. */
#define GT_NODE_RAM_DEFAULT 131072u
/* Part of the budget taken by the firmware image, its static data and its
 * stack; the rest is the node's arena. Measured on the 68000 build (-Os,
 * `make size`, with the host-line protocol and every feature of
 * gt_opt.h: docs/architecture.md, "The 68000 image's room"; qemu's page
 * padding lies outside the 128 KB). 49 KB since issue 14's third stage,
 * which took 1 KB of every node's arena (81,920 -> 80,896 bytes) for the
 * code of the cone's early miss and the kernels after it; 48 KB before.
 * The simulator reserves the same, so a scene fits the simulated node
 * exactly when it fits the board. The minimal image (gt_opts_min.h) keeps
 * this reserve too. */
#define GT_IMAGE_RESERVE 50176u
/* One-way mailbox per direction per link: 4 KB dual-ported RAM. */
#define GT_MAILBOX_BYTES_DEFAULT 4096u
/* The node's own queue (packets a node sends to itself: children of a hit,
 * primary rays, returns generated at home) lives in its arena. */
#define GT_SELFQ_BYTES 4096u

/* Ray parameter below which a hit is ignored: keeps a spawned ray from
 * hitting the surface it starts on. Origins are quantised to 1 array unit
 * (2^-16 of the scene) so the surface can lie up to sqrt(3) units away;
 * 16 units leaves room for the hit-distance error (docs/fixed-point.md). */
#define GT_T_EPS 16
/* A node stores every surface that comes within this many array units of
 * its volume. Hit points are owned by the node whose volume holds the
 * computed point, which can lie a few units off the true surface; the
 * margin guarantees that node stores the surface (docs/architecture.md). */
#define GT_STORE_MARGIN 64

/* Hits farther than this along a ray are ignored: every point of the cube
 * is within sqrt(3) * 65536 < 2^17 units of any ray origin in it, and the
 * limit keeps origin + t * dir inside 32 bits. */
#define GT_T_MAX (1 << 20)

/* Default recursion limit (SPD uses 5); the eye ray has depth 1. */
#define GT_MAX_DEPTH_DEFAULT 5

#endif
