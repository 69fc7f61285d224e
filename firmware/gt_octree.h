/*
 * gt_octree.h - Kaplan's space tracing inside one node: an octree over the
 * node's volume, built on the node after set-up in the memory its arena
 * has left, so that a ray visits the few cells it crosses and tests only
 * the surfaces listed there (docs/architecture.md, "Space tracing inside a
 * node").
 *
 * A cell is split in two along each axis at least half as long as its
 * longest (so a 10x10 array's long columns are first cut across z, and
 * cells soon become near cubes); a cell becomes a leaf when it lists at
 * most GT_OCT_LEAF surfaces, when it is shorter than GT_OCT_MIN_CELL on
 * every axis it could split, at depth GT_OCT_DEPTH, or when splitting it
 * would list every one of its surfaces in every child. A leaf lists each
 * surface that meets the leaf's box grown by GT_STORE_MARGIN (the same
 * exact test as set-up), so every owned hit point's surface is listed in
 * the leaf that holds the point.
 *
 * No allocation: the build lays the tree out from the bottom of the given
 * memory and keeps its scratch lists at the top; it fails cleanly if they
 * meet, and the node then keeps testing every surface.
 */
#ifndef GT_OCTREE_H
#define GT_OCTREE_H

#include <stdint.h>
#include "gt_types.h"

#define GT_OCT_LEAF 6
#define GT_OCT_DEPTH 12     /* the deepest tree tried first; shallower ones if it does not fit */
#define GT_OCT_MIN_CELL 512 /* array units; 8 storage margins */

/* A cell of the tree: 8 bytes. mask == 0: a leaf whose 'count' surface
 * indices (u16, into the node's surface table) start 'first' bytes into
 * the tree; otherwise the axes split (bit a = axis a) and the first of
 * 1 << popcount(mask) children, in order of the split axes' bits, is
 * 'first' bytes in. */
typedef struct {
  uint32_t first;
  uint16_t count;
  uint8_t mask;
  uint8_t pad;
} gt_oct_cell;

typedef struct {
  uint8_t *base;       /* the tree; cell 0 at base is the root */
  gt_pos lo[3], hi[3]; /* the root's box: the node's volume [lo, hi) */
  uint32_t bytes;      /* the tree's size */
  uint32_t peak;       /* most memory the build used at once (tree + scratch) */
} gt_octree;

/* Surface i of the node (0 <= i < n): a stored one, or one unpacked into
 * buf. */
typedef const gt_surface *(*gt_oct_get)(void *ctx, uint32_t i, gt_surface *buf);

/* Build over the n surfaces get gives (n < 65536) in mem[0..cap), at most
 * max_depth levels below the root. Returns GT_OK, or GT_ENOMEM if it does
 * not fit (t->peak then says how far it got). */
int gt_oct_build(gt_octree *t, uint8_t *mem, uint32_t cap, gt_oct_get get, void *ctx, uint32_t n,
                 const gt_pos lo[3], const gt_pos hi[3], unsigned max_depth);

/* The leaf holding point p (clamped into the root box) and its box. */
const gt_oct_cell *gt_oct_leaf(const gt_octree *t, const gt_pos p[3], gt_pos lo[3], gt_pos hi[3]);

/* The host's fixed build walks from leaf to leaf in one function
 * (gt_oct_walk_next, gt_octree.c): the same leaves. */
#if GT_HOST_FAST && !GT_REFERENCE && defined(__SIZEOF_INT128__)
#define GT_OCT_FAST_WALK 1
#else
#define GT_OCT_FAST_WALK 0
#endif

#if GT_HOST_FAST
/* The host's leaf walk keeps the path to the last leaf it found: the next
 * point of the walk (just past that leaf) is found by descending from the
 * deepest cell on the path that holds it, not from the root (each level
 * is a dependent load from a tree larger than the first-level cache). The
 * same leaf and box as gt_oct_leaf. len = 0 (a new walk) starts at the
 * root. */
typedef struct {
  const gt_oct_cell *cell;
  gt_pos lo[3], hi[3]; /* its box */
} gt_oct_level;
typedef struct {
  unsigned len; /* cells on the path, the root first */
  gt_oct_level level[GT_OCT_DEPTH + 1];
} gt_oct_path;

const gt_oct_cell *gt_oct_leaf_along(const gt_octree *t, gt_oct_path *path, const gt_pos p[3],
                                     gt_pos lo[3], gt_pos hi[3]);
#endif

static inline const uint16_t *gt_oct_refs(const gt_octree *t, const gt_oct_cell *leaf) {
  return (const uint16_t *)(const void *)(t->base + leaf->first);
}

/* Space tracing (Kaplan): the leaves a ray's points pass through, in order
 * of t. The leaves partition the root box and the ray's point is monotone
 * in t on every axis, so the t at which the point lies in a leaf form an
 * interval [w.t, exit), and the next leaf is the one holding the point at
 * that exit (gt_box_exit is exact). The node's search (gt_node.c) and the
 * lean pass counter (host/gt_analyze.c) both walk with these, so they stop
 * at the same leaf. */
typedef struct gt_oct_walk_s {
  const gt_oct_cell *leaf; /* the current leaf */
  gt_pos lo[3], hi[3];     /* its box */
  gt_tval t;               /* where the ray's point enters it */
  uint8_t stalled;         /* the walk ended at an exit that does not advance
                              (cannot happen with exact exits; never loop) */
#if GT_HOST_FAST
  gt_oct_path path; /* the host finds the next leaf from the last one's path */
#endif
#if GT_OCT_FAST_WALK
  uint8_t cube_sh;     /* S if the root box is a cube of side 2^S at multiples of it, else 0 */
  uint8_t cube_fast;   /* then: exact, and no axis with d = 0 or |d| = 1 (walk_next_cube) */
  uint32_t leaf_side;  /* then the leaf's side (the path keeps only cells) */
  uint8_t in_cube;     /* the root box lies in the cube (as every node's does) */
  uint8_t exact;       /* the leaf holds the ray's point at t itself, unclamped */
  uint8_t recip_ready; /* the fields below are this ray's (gt_octree.c) */
  uint64_t recip[3];   /* per axis: ceil(2^64 / |d|) */
  uint32_t ones[3], never[3], round[3];
  int32_t least[3];
#endif
} gt_oct_walk;

#if GT_OCT_FAST_WALK
struct gt_oct_walk_s;
/* The first leaf of a walk in a tree whose root box is a cube of side 2^S
 * at multiples of it (gt_octree.c); 0 for any other tree. */
int gt_oct_walk_first_cube(const gt_octree *o, const gt_pos p[3], struct gt_oct_walk_s *w);
#endif

/* The walk from t, whose point p the caller has found inside the root box. */
static inline void gt_oct_walk_start(const gt_octree *o, gt_tval t, const gt_pos p[3],
                                     gt_oct_walk *w) {
  w->t = t;
  w->stalled = 0;
#if GT_OCT_FAST_WALK
  w->in_cube = o->lo[0] >= 0 && o->lo[1] >= 0 && o->lo[2] >= 0 && o->hi[0] <= GT_CUBE &&
               o->hi[1] <= GT_CUBE && o->hi[2] <= GT_CUBE;
  w->recip_ready = 0;
  w->cube_fast = 0;
  if (gt_oct_walk_first_cube(o, p, w))
    return;
#endif
#if GT_HOST_FAST
  w->path.len = 0;
  w->leaf = gt_oct_leaf_along(o, &w->path, p, w->lo, w->hi);
#else
  w->leaf = gt_oct_leaf(o, p, w->lo, w->hi);
#endif
}

/* On to the next leaf: returns 0, ending the walk, once the ray leaves the
 * current leaf at or after texit (the volume's exit) or after limit. A
 * search for the nearest hit passes the best hit's t as limit once it has
 * one (a later leaf starts at the exit, so it can hold a hit as near only
 * if the exit is no later: equal distances go to the lower id), a shadow
 * ray its light's distance, any other search texit. */
#if GT_OCT_FAST_WALK
/* The host's walk (gt_octree.c): the cube's common step inline below, the
 * rest out of line. */
int gt_oct_walk_next_other(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                           gt_oct_walk *w);
const gt_oct_cell *gt_oct_leave_cube(const gt_octree *o, gt_oct_walk *w, gt_pos q0, gt_pos q1,
                                     gt_pos q2);

/* From level k - 1 of the path (it holds q, in the root box) down to the
 * leaf that holds q; 0 (the path cut back to k - 1 levels) at a cell that
 * splits on fewer than all axes, which build does not make in a cube */
static inline const gt_oct_cell *gt_oct_descend_cube(const gt_octree *t, gt_oct_walk *w, unsigned k,
                                                     gt_pos q0, gt_pos q1, gt_pos q2) {
  gt_oct_path *path = &w->path;
  const uint8_t *base = t->base;
  const gt_oct_cell *c = path->level[k - 1].cell;
  uint32_t m = 1u << (w->cube_sh - (k - 1)); /* its side */
  unsigned mask;
  while ((mask = c->mask) != 0) {
    if (mask != 7u || k > GT_OCT_DEPTH) {
      path->len = k;
      return 0;
    }
    m >>= 1;
    unsigned ci =
        ((uint32_t)q0 & m ? 1u : 0u) | ((uint32_t)q1 & m ? 2u : 0u) | ((uint32_t)q2 & m ? 4u : 0u);
    c = (const gt_oct_cell *)(const void *)(base + c->first) + ci;
    path->level[k++].cell = c;
  }
  path->len = k;
  w->leaf_side = m;
  w->lo[0] = (gt_pos)((uint32_t)q0 & ~(m - 1u));
  w->lo[1] = (gt_pos)((uint32_t)q1 & ~(m - 1u));
  w->lo[2] = (gt_pos)((uint32_t)q2 & ~(m - 1u));
  w->hi[0] = w->lo[0] + (gt_pos)m;
  w->hi[1] = w->lo[1] + (gt_pos)m;
  w->hi[2] = w->lo[2] + (gt_pos)m;
  return c;
}

/* The cube's step while the leaf holds the ray's point at w->t itself (a
 * node's walk throughout: its exits lie in its volume) and no axis needs
 * the exit's special cases (d = 0, |d| = 1), as walk_next_fast computes
 * it: a face the ray heads for is then never behind the point (dist >= 1
 * moving up: o <= P(t) < lo + side; dist >= 0 moving down), the point at
 * the exit differs from the leaf's corner only on the axes it leaves
 * through, and the highest bit of the three differences at once says how
 * many cells of the path still hold it (none past bit S: it left the
 * root, and the general step takes it from there). Inline in the
 * walk's loop (gt_node.c, gt_analyze.c). */
static inline int gt_oct_walk_next(const gt_octree *o, const gt_ray *r, gt_tval texit,
                                   gt_tval limit, gt_oct_walk *w) {
  typedef unsigned __int128 u128;
  if (!w->cube_fast)
    return gt_oct_walk_next_other(o, r, texit, limit, w);
  int32_t o0 = r->origin[0], o1 = r->origin[1], o2 = r->origin[2];
  int32_t d0 = r->dir[0], d1 = r->dir[1], d2 = r->dir[2];
  int32_t l0 = w->lo[0], l1 = w->lo[1], l2 = w->lo[2], m = (int32_t)w->leaf_side;
  uint32_t n0 = ((uint32_t)(d0 > 0 ? l0 + m - o0 : o0 - l0) << 14) + w->round[0];
  uint32_t n1 = ((uint32_t)(d1 > 0 ? l1 + m - o1 : o1 - l1) << 14) + w->round[1];
  uint32_t n2 = ((uint32_t)(d2 > 0 ? l2 + m - o2 : o2 - l2) << 14) + w->round[2];
  uint32_t t0 = (uint32_t)(((u128)w->recip[0] * n0) >> 64);
  uint32_t t1 = (uint32_t)(((u128)w->recip[1] * n1) >> 64);
  uint32_t t2 = (uint32_t)(((u128)w->recip[2] * n2) >> 64);
  uint32_t tout = t0 < t1 ? t0 : t1;
  tout = t2 < tout ? t2 : tout;
  if ((gt_tval)tout <= w->t) {
    w->stalled = 1;
    return 0;
  }
  if ((gt_tval)tout >= texit || (gt_tval)tout > limit)
    return 0;
  gt_pos p0 = o0 + (gt_pos)(((int64_t)tout * d0) >> 14);
  gt_pos p1 = o1 + (gt_pos)(((int64_t)tout * d1) >> 14);
  gt_pos p2 = o2 + (gt_pos)(((int64_t)tout * d2) >> 14);
  uint32_t diff =
      ((uint32_t)p0 ^ (uint32_t)l0) | ((uint32_t)p1 ^ (uint32_t)l1) | ((uint32_t)p2 ^ (uint32_t)l2);
  unsigned top = 31u - (unsigned)__builtin_clz(diff | 1u);
  if (top >= w->cube_sh) /* out of the root box: the general step, from the same leaf */
    return gt_oct_walk_next_other(o, r, texit, limit, w);
  w->t = (gt_tval)tout;
  unsigned k = w->cube_sh - top, len = w->path.len;
  w->leaf = gt_oct_descend_cube(o, w, k < len ? k : len, p0, p1, p2);
  if (!w->leaf)
    w->leaf = gt_oct_leave_cube(o, w, p0, p1, p2);
  return 1;
}

#else
int gt_oct_walk_next(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                     gt_oct_walk *w);
#endif

#endif
