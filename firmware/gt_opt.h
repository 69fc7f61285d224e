/*
 * gt_opt.h - the node firmware's optional features, in the style of
 * lwIP's opt.h: every option has a default here, and a build changes it
 * without touching this file, either
 *   - with -DGT_OPT_FILE='"my_opts.h"': that file is included first (the
 *     minimal 68000 image uses firmware/gt_opts_min.h), or
 *   - with a gt_opts_local.h on the include path (kept out of git), which
 *     then applies to every build (firmware, simulator, host), or
 *   - with -DGT_OPT_X=0 for one option.
 *
 * Why options: on the 68000 every byte of code and static data comes out
 * of the node's 128 KB, and what the image does not take is the scene
 * arena. docs/architecture.md ("Firmware options") has each option's cost
 * in bytes, measured by tests/m68k/feature_sizes.sh, and what a node
 * without it does. A node reports the features it lacks in IDENTIFY
 * (flags, gt_hostmsg.h), so the host refuses a scene the array cannot
 * render, naming the node and the feature, before sending any of it.
 *
 * Every option is 0 (out) or 1 (in); the defaults are the full firmware,
 * which is what the simulator models and the tests check. The costs below
 * are 68000 bytes (-Os), from the table in docs/architecture.md.
 *
 * Adding a feature (distributed ray tracing, adaptive volumes, ...):
 *  1. its switch below: #ifndef GT_OPT_X / #define GT_OPT_X 0 or 1 /
 *     #endif, with a comment saying what it costs, why the default, and
 *     what a node without it does when asked for it (refuse with
 *     GT_ENOTSUP and an IDENTIFY bit, or fall back visibly in --stats:
 *     never a silent drop);
 *  2. its line in the sanity section (0 or 1; what it depends on);
 *  3. if a scene or a request can need it: a GT_IDENTIFY_FLAG_NO_X bit
 *     (gt_hostmsg.h), set by the node (gt_node.c, GT_IDENTIFY_LACKS) and
 *     checked by the host (host/gt_render.c, check_features);
 *  4. GT_OPT_X 0 in gt_opts_min.h, its name in tests/m68k/feature_sizes.sh,
 *     and its row in the table of docs/architecture.md.
 * Reserved for the features to come (not implemented; do not define yet):
 * GT_OPT_ADAPTIVE (volumes that move with the load).
 */
#ifndef GT_OPT_H
#define GT_OPT_H

#if defined(GT_OPT_FILE)
#include GT_OPT_FILE
#elif defined(__has_include)
#if __has_include("gt_opts_local.h")
#include "gt_opts_local.h"
#endif
#endif

/* GT_OPT_OCTREE: Kaplan's space tracing inside a node (gt_octree.c, the
 * node's leaf walk, gt_box_exit). Costs 2.5 KB of code. In by
 * default: it cuts the intersection tests per ray by orders of magnitude
 * on scenes with many surfaces per node (docs/architecture.md, "Space
 * tracing"), and takes only arena memory the scene leaves. A node without
 * it tests every surface in the z-sorted scan order, exactly as when its
 * octree does not fit: the same picture, more tests, and it counts as a
 * node without octree in --stats (accel.nodes_without_octree). */
#ifndef GT_OPT_OCTREE
#define GT_OPT_OCTREE 1
#endif

/* GT_OPT_CONES: open cones and cylinders (NFF 'c'; gt_cone_fx.c, the cone
 * record's decoder). Costs 2.8 KB of code. In by default: SPD's
 * tree, rings and shells are made of them. A node without them refuses a
 * cone record (GT_ENOTSUP) and says so in IDENTIFY; the host refuses the
 * scene before set-up. */
#ifndef GT_OPT_CONES
#define GT_OPT_CONES 1
#endif

/* GT_OPT_SMOOTH: smooth triangle patches (NFF 'pp': vertex normals
 * interpolated across the triangle, gt_smooth_normal, the patch record's
 * decoder). Costs 1.1 KB of code. In by default: SPD's teapot and
 * meshes with normals. A node without them refuses a patch record
 * (GT_ENOTSUP) and says so in IDENTIFY; the host refuses the scene. */
#ifndef GT_OPT_SMOOTH
#define GT_OPT_SMOOTH 1
#endif

/* GT_OPT_EXACT_OVERLAP: the exact separating-axis test of a polygon
 * against a node's grown volume at set-up (and an octree leaf's box).
 * Costs 1.1 KB of code. In by default: it keeps a polygon only
 * where it really passes, which is what the simulator and its memory
 * figures (exit 3, --node-ram) assume. Without it a polygon is kept
 * wherever its bounding box meets the volume: the same picture, more
 * surfaces stored (docs/architecture.md, "Picture set-up"). Nothing to
 * refuse, so no IDENTIFY bit: --stats shows the extra stored surfaces. */
#ifndef GT_OPT_EXACT_OVERLAP
#define GT_OPT_EXACT_OVERLAP 1
#endif

/* GT_OPT_WAIT_RECORDS: a packet whose plan found an output full keeps a
 * record of the outputs its plan needs and is tried again only once they
 * all have room, not at every change in the array (gt_node.c, "Waiting for
 * room"). Costs about 0.5 KB of code; the records take only the arena the
 * scene left at SETUP_END (16 bytes per packet an input can hold). In by
 * default: on a busy array a blocked ray was planned (searched and shaded)
 * again many times over. Without it every blocked packet is planned again
 * after each change: the same picture and counts, more time. */
#ifndef GT_OPT_WAIT_RECORDS
#define GT_OPT_WAIT_RECORDS 1
#endif

/* GT_OPT_SAMPLES: Cook's stochastic sampling (--samples, --sampler,
 * --filter; docs/sampling.md): several jittered eye rays per pixel, their
 * returns weighted by the prenormalised filter table into the node's tile
 * and apron, read back as exact sums (SUMS). Costs the bytes in the table
 * of docs/architecture.md. In by default: it is what issue 17 adds, and
 * a frame with one sample per pixel is the same as without it. A node
 * without it refuses SAMPLING (GT_ENOTSUP) and says so in IDENTIFY; the
 * host refuses --samples before set-up, naming the node. The reference
 * build (doubles) has no sampling either. */
#ifndef GT_OPT_SAMPLES
#define GT_OPT_SAMPLES 1
#endif

/* GT_OPT_DOF: depth of field, Cook, Porter and Carpenter's thin lens
 * (--aperture, --focal-length, --focus; docs/sampling.md, "Depth of
 * field"): each eye ray leaves its own point of the lens, drawn from the
 * counter-based generator (gt_rng, GT_RNG_LENS), towards the point of the
 * focal plane the ray through the lens centre meets. Costs the bytes in
 * the table of docs/architecture.md. In by default. A node without it
 * refuses a camera record with a lens (GT_ENOTSUP) and says so in
 * IDENTIFY; the host refuses --aperture before set-up, naming the node.
 * The reference build (doubles) has no lens either (the host refuses). */
#ifndef GT_OPT_DOF
#define GT_OPT_DOF 1
#endif

/* GT_OPT_FOG: Perlin's fog and layered mist (NFF 'fog', docs/sampling.md,
 * "Fog"): every traced ray keeps 2^-D of its light over each segment, D the
 * segment's optical depth integrated analytically (constant density, or
 * a layer whose density falls linearly with height), and the rest sees
 * the fog's colour. Costs the bytes in the table of docs/architecture.md.
 * In by default. A node without it refuses a fog record (GT_ENOTSUP) and
 * says so in IDENTIFY; the host refuses a scene with fog before set-up,
 * naming the node. The reference build has no fog (the host refuses). */
#ifndef GT_OPT_FOG
#define GT_OPT_FOG 1
#endif

/* GT_OPT_DISTRIBUTED: Cook, Porter and Carpenter's distributed shading
 * (docs/sampling.md, "Area lights", "Gloss and translucency"): area
 * lights (NFF 'ls' spheres and 'lr' parallelograms), each shadow ray aimed
 * at its own point of the light, so that penumbras come out of the
 * samples; gloss and translucency (NFF 'gloss', 'translucency'), reflected
 * and refracted rays spread over a Phong lobe about the mirror and the
 * refracted direction. The points and directions come from the
 * counter-based generator (gt_rng, GT_RNG_LIGHT and GT_RNG_LOBE), so any
 * node draws the same ones. Costs the bytes in the table of
 * docs/architecture.md. In by default. A node without it refuses an area
 * light and a lobe material (GT_ENOTSUP) and says so in IDENTIFY; the host
 * refuses such a scene before set-up, naming the node. The reference
 * build (doubles) has neither (the host refuses). Motion blur, the rest of
 * distributed ray tracing, is its own option; depth of field is
 * GT_OPT_DOF. */
#ifndef GT_OPT_DISTRIBUTED
#define GT_OPT_DISTRIBUTED 1
#endif

/* GT_OPT_MOTION: motion blur (NFF 'motion', docs/sampling.md, "Motion
 * blur"): a moving surface (its MOTION record) is tested at the ray's
 * instant of the shutter, from Cook's jittered magic square
 * (gt_motion_time, GT_RNG_TIME), and stored wherever its swept box
 * reaches. Costs the bytes in the table of docs/architecture.md. In by
 * default. A node without it refuses a MOTION record (GT_ENOTSUP) and
 * says so in IDENTIFY; the host refuses a scene with motion before
 * set-up, naming the node. The reference build has it too. */
#ifndef GT_OPT_MOTION
#define GT_OPT_MOTION 1
#endif

/* GT_OPT_WORK_COUNTERS: the node's work counters (gt_node_work,
 * firmware/gt_node.h: tests, vertices, queue moves, ...), which the
 * simulator's 68000 clock charges and the cycle-exact fit reads from the
 * board images (bench/m68k/fit_costs.py). Not a feature: nothing a node
 * sends depends on them. In by default (the simulator and the host need
 * them); the byte-stream 68000 images (firmware/port/m68k/build.mk) leave
 * them out, since nothing there reads them: 340 bytes of code and 188 of
 * arena, and some 20 cycles a count (docs/architecture.md, "The 68000
 * image's room"). gt_node_work_of then gives counters that stay 0. */
#ifndef GT_OPT_WORK_COUNTERS
#define GT_OPT_WORK_COUNTERS 1
#endif

/* ---- sanity: a misspelt or half-set option is a build error ---- */
#if GT_OPT_OCTREE != 0 && GT_OPT_OCTREE != 1
#error "GT_OPT_OCTREE must be 0 or 1"
#endif
#if GT_OPT_CONES != 0 && GT_OPT_CONES != 1
#error "GT_OPT_CONES must be 0 or 1"
#endif
#if GT_OPT_SMOOTH != 0 && GT_OPT_SMOOTH != 1
#error "GT_OPT_SMOOTH must be 0 or 1"
#endif
#if GT_OPT_EXACT_OVERLAP != 0 && GT_OPT_EXACT_OVERLAP != 1
#error "GT_OPT_EXACT_OVERLAP must be 0 or 1"
#endif
#if GT_OPT_WAIT_RECORDS != 0 && GT_OPT_WAIT_RECORDS != 1
#error "GT_OPT_WAIT_RECORDS must be 0 or 1"
#endif
#if GT_OPT_SAMPLES != 0 && GT_OPT_SAMPLES != 1
#error "GT_OPT_SAMPLES must be 0 or 1"
#endif
#if GT_OPT_DOF != 0 && GT_OPT_DOF != 1
#error "GT_OPT_DOF must be 0 or 1"
#endif
#if GT_OPT_FOG != 0 && GT_OPT_FOG != 1
#error "GT_OPT_FOG must be 0 or 1"
#endif
#if GT_OPT_DISTRIBUTED != 0 && GT_OPT_DISTRIBUTED != 1
#error "GT_OPT_DISTRIBUTED must be 0 or 1"
#endif
#if GT_OPT_MOTION != 0 && GT_OPT_MOTION != 1
#error "GT_OPT_MOTION must be 0 or 1"
#endif
#if GT_OPT_WORK_COUNTERS != 0 && GT_OPT_WORK_COUNTERS != 1
#error "GT_OPT_WORK_COUNTERS must be 0 or 1"
#endif
/* A feature that needs another says so here, e.g.
 *   #if GT_OPT_X && !GT_OPT_Y
 *   #error "GT_OPT_X needs GT_OPT_Y"
 *   #endif
 * (the eleven above are independent: any combination builds and renders).
 * The reserved names mean nothing yet: a build that sets one expects a
 * feature this firmware does not have. */
#if defined(GT_OPT_ADAPTIVE)
#error "GT_OPT_ADAPTIVE is reserved: this firmware has no such feature"
#endif

#endif
