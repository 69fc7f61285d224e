/*
 * gt_octree.c - the node's octree (gt_octree.h): build, point location and
 * the leaf walk.
 * The same code in both builds (gt_pos is int32 or double). Only with
 * GT_OPT_OCTREE (gt_opt.h).
 */
#include "gt_octree.h"
#include "gt_geom.h"

#if GT_OPT_OCTREE

typedef struct {
  uint8_t *mem;
  uint32_t cap, fin, scr, peak;
  int fail;
  gt_oct_get get;
  void *ctx;
  unsigned max_depth;
} builder;

static void note_peak(builder *b) {
  uint32_t used = b->fin + (b->cap - b->scr);
  if (used > b->peak)
    b->peak = used;
}

/* Tree memory from the bottom, 4-byte aligned: an offset into mem. */
static uint32_t take_fin(builder *b, uint32_t bytes) {
  uint32_t off = (b->fin + 3u) & ~3u;
  if (b->fail || off > b->scr || bytes > b->scr - off) {
    b->fail = 1;
    return 0;
  }
  b->fin = off + bytes;
  note_peak(b);
  return off;
}

/* Scratch list of count u16 from the top; release by restoring b->scr. */
static uint16_t *push_list(builder *b, uint32_t count) {
  uint32_t bytes = (count * 2u + 3u) & ~3u;
  if (b->fail || b->scr < b->fin || bytes > b->scr - b->fin) {
    b->fail = 1;
    return 0;
  }
  b->scr -= bytes;
  note_peak(b);
  return (uint16_t *)(void *)(b->mem + b->scr);
}

static gt_pos mid_of(gt_pos lo, gt_pos hi) {
  return lo + (hi - lo) / 2;
}

/* Box of child ci of a cell split along mask. */
static void child_box(const gt_pos lo[3], const gt_pos hi[3], unsigned mask, unsigned ci,
                      gt_pos clo[3], gt_pos chi[3]) {
  unsigned j = 0;
  for (int a = 0; a < 3; a++) {
    clo[a] = lo[a];
    chi[a] = hi[a];
    if (!(mask & (1u << a)))
      continue;
    gt_pos m = mid_of(lo[a], hi[a]);
    if (ci & (1u << j))
      clo[a] = m;
    else
      chi[a] = m;
    j++;
  }
}

static int meets(const builder *b, uint16_t idx, const gt_pos lo[3], const gt_pos hi[3]) {
  gt_pos glo[3], ghi[3];
  for (int a = 0; a < 3; a++) {
    glo[a] = lo[a] - GT_STORE_MARGIN;
    ghi[a] = hi[a] + GT_STORE_MARGIN;
  }
  gt_surface buf;
  return gt_surface_box_overlap(b->get(b->ctx, idx, &buf), glo, ghi);
}

static void build(builder *b, uint32_t cell_off, const gt_pos lo[3], const gt_pos hi[3],
                  unsigned depth, const uint16_t *list, uint32_t cnt) {
  unsigned mask = 0;
  if (cnt > GT_OCT_LEAF && depth < b->max_depth) {
    gt_pos longest = 0;
    for (int a = 0; a < 3; a++)
      if (hi[a] - lo[a] > longest)
        longest = hi[a] - lo[a];
    for (int a = 0; a < 3; a++)
      if (hi[a] - lo[a] >= GT_OCT_MIN_CELL && 2 * (hi[a] - lo[a]) >= longest)
        mask |= 1u << a;
  }
  unsigned nch = mask ? 1u << ((mask & 1u) + ((mask >> 1) & 1u) + ((mask >> 2) & 1u)) : 0;
  if (mask) { /* split only if some child lists fewer surfaces */
    int useful = 0;
    for (unsigned ci = 0; ci < nch && !useful; ci++) {
      gt_pos clo[3], chi[3];
      child_box(lo, hi, mask, ci, clo, chi);
      for (uint32_t k = 0; k < cnt && !useful; k++)
        useful = !meets(b, list[k], clo, chi);
    }
    if (!useful)
      mask = 0;
  }
  if (!mask) {
    uint32_t off = take_fin(b, cnt * 2u);
    if (b->fail)
      return;
    uint16_t *refs = (uint16_t *)(void *)(b->mem + off);
    for (uint32_t k = 0; k < cnt; k++)
      refs[k] = list[k];
    gt_oct_cell *c = (gt_oct_cell *)(void *)(b->mem + cell_off);
    c->first = off;
    c->count = (uint16_t)cnt;
    c->mask = 0;
    c->pad = 0;
    return;
  }
  uint32_t kids = take_fin(b, nch * (uint32_t)sizeof(gt_oct_cell));
  if (b->fail)
    return;
  gt_oct_cell *c = (gt_oct_cell *)(void *)(b->mem + cell_off);
  c->first = kids;
  c->count = 0;
  c->mask = (uint8_t)mask;
  c->pad = 0;
  for (unsigned ci = 0; ci < nch && !b->fail; ci++) {
    gt_pos clo[3], chi[3];
    child_box(lo, hi, mask, ci, clo, chi);
    uint32_t saved = b->scr;
    uint16_t *sub = push_list(b, cnt);
    if (!sub)
      return;
    uint32_t m = 0;
    for (uint32_t k = 0; k < cnt; k++)
      if (meets(b, list[k], clo, chi))
        sub[m++] = list[k];
    build(b, kids + ci * (uint32_t)sizeof(gt_oct_cell), clo, chi, depth + 1, sub, m);
    b->scr = saved;
  }
}

int gt_oct_build(gt_octree *t, uint8_t *mem, uint32_t cap, gt_oct_get get, void *ctx, uint32_t n,
                 const gt_pos lo[3], const gt_pos hi[3], unsigned max_depth) {
  builder b;
  b.max_depth = max_depth;
  b.mem = mem;
  b.cap = cap & ~3u;
  b.fin = 0;
  b.scr = b.cap;
  b.peak = 0;
  b.fail = n > 0xFFFFu;
  b.get = get;
  b.ctx = ctx;
  uint32_t root = take_fin(&b, (uint32_t)sizeof(gt_oct_cell));
  uint16_t *all = push_list(&b, n);
  if (all) {
    for (uint32_t k = 0; k < n; k++)
      all[k] = (uint16_t)k;
    build(&b, root, lo, hi, 0, all, n);
  }
  t->base = mem;
  for (int a = 0; a < 3; a++) {
    t->lo[a] = lo[a];
    t->hi[a] = hi[a];
  }
  t->bytes = b.fin;
  t->peak = b.peak;
  return b.fail ? GT_ENOMEM : GT_OK;
}

#if GT_HOST_FAST
/* The descent of gt_oct_leaf (below) with p clamped into the root box takes the same way (a
 * coordinate below the box goes to the lower child at every split, as the
 * box's lowest one does, and one above it to the upper: cells are at
 * least GT_OCT_MIN_CELL long where they split), and a cell's half-open box
 * holds the clamped point exactly when that descent passes through the
 * cell; so the descent may start at the deepest cell on the path that
 * holds it. The path keeps the top GT_OCT_DEPTH + 1 cells (all of them in
 * a node's tree): a prefix of the path is a path too. */
#if defined(__GNUC__)
#define WALK_INLINE static inline __attribute__((always_inline))
#else
#define WALK_INLINE static inline
#endif
#if GT_REFERENCE
#define WALK_MID mid_of
#define WALK_PICK(up, m, lo, hi)                                                                   \
  do {                                                                                             \
    (lo) = (up) ? (m) : (lo);                                                                      \
    (hi) = (up) ? (hi) : (m);                                                                      \
  } while (0)
#else
/* mid_of for lo <= hi */
#define WALK_MID(lo, hi) ((lo) + (gt_pos)((uint32_t)((hi) - (lo)) >> 1))
/* the half of [lo, hi) split at m that the point is in (up: the upper),
 * by masks: which half is a coin toss, a branch would miss half the time */
#define WALK_PICK(up, m, lo, hi)                                                                   \
  do {                                                                                             \
    int32_t ones_ = -(int32_t)(up);                                                                \
    (lo) ^= ((lo) ^ (m)) & ones_;                                                                  \
    (hi) = (m) ^ (((m) ^ (hi)) & ones_);                                                           \
  } while (0)
#endif

/* The path's first k levels, the root's made if k = 0 */
WALK_INLINE unsigned path_start(const gt_octree *t, gt_oct_path *path) {
  if (path->len == 0) {
    path->level[0].cell = (const gt_oct_cell *)(const void *)t->base;
    for (int a = 0; a < 3; a++) {
      path->level[0].lo[a] = t->lo[a];
      path->level[0].hi[a] = t->hi[a];
    }
    path->len = 1;
  }
  return path->len;
}

/* The deepest of the path's first k levels that holds the point q (in
 * the root box) */
WALK_INLINE unsigned path_holding(const gt_oct_path *path, unsigned k, gt_pos q0, gt_pos q1,
                                  gt_pos q2) {
  for (const gt_oct_level *v = &path->level[k - 1]; k > 1; k--, v--) /* the root holds q */
#if GT_REFERENCE
    if (q0 >= v->lo[0] && q0 < v->hi[0] && q1 >= v->lo[1] && q1 < v->hi[1] && q2 >= v->lo[2] &&
        q2 < v->hi[2])
      break;
#else
    /* one test: every difference (within 2^18 of 0) is >= 0 */
    if (((q0 - v->lo[0]) | (v->hi[0] - 1 - q0) | (q1 - v->lo[1]) | (v->hi[1] - 1 - q1) |
         (q2 - v->lo[2]) | (v->hi[2] - 1 - q2)) >= 0)
      break;
#endif
  return k;
}

/* From level k - 1 of the path, whose cell holds q, down to the leaf that
 * holds q: the path is extended to it, and the leaf and its box
 * returned. Each child is picked without a branch. */
WALK_INLINE const gt_oct_cell *descend(const gt_octree *t, gt_oct_path *path, unsigned k, gt_pos q0,
                                       gt_pos q1, gt_pos q2, gt_pos lo[3], gt_pos hi[3]) {
  /* the child's index packs the split axes' bits in order: [mask][bits] */
  static const uint8_t packed[8][8] = {{0, 0, 0, 0, 0, 0, 0, 0}, {0, 1, 0, 1, 0, 1, 0, 1},
                                       {0, 0, 1, 1, 0, 0, 1, 1}, {0, 1, 2, 3, 0, 1, 2, 3},
                                       {0, 0, 0, 0, 1, 1, 1, 1}, {0, 1, 0, 1, 2, 3, 2, 3},
                                       {0, 0, 1, 1, 2, 2, 3, 3}, {0, 1, 2, 3, 4, 5, 6, 7}};
  const gt_oct_level *v = &path->level[k - 1];
  const uint8_t *base = t->base;
  const gt_oct_cell *c = v->cell;
  gt_pos l0 = v->lo[0], l1 = v->lo[1], l2 = v->lo[2];
  gt_pos h0 = v->hi[0], h1 = v->hi[1], h2 = v->hi[2];
  unsigned mask;
  while ((mask = c->mask) != 0) {
    /* an axis that is not split is "split" at its lower end, where the
     * point (in the box) is always above, so its bounds stay */
    gt_pos m0 = mask & 1u ? WALK_MID(l0, h0) : l0;
    gt_pos m1 = mask & 2u ? WALK_MID(l1, h1) : l1;
    gt_pos m2 = mask & 4u ? WALK_MID(l2, h2) : l2;
    unsigned u0 = q0 >= m0, u1 = q1 >= m1, u2 = q2 >= m2;
    WALK_PICK(u0, m0, l0, h0);
    WALK_PICK(u1, m1, l1, h1);
    WALK_PICK(u2, m2, l2, h2);
    c = (const gt_oct_cell *)(const void *)(base + c->first) +
        packed[mask][(u0 | u1 << 1 | u2 << 2) & mask];
    if (k <= GT_OCT_DEPTH) {
      gt_oct_level *n = &path->level[k++];
      n->cell = c;
      n->lo[0] = l0;
      n->lo[1] = l1;
      n->lo[2] = l2;
      n->hi[0] = h0;
      n->hi[1] = h1;
      n->hi[2] = h2;
    }
  }
  path->len = k;
  lo[0] = l0;
  lo[1] = l1;
  lo[2] = l2;
  hi[0] = h0;
  hi[1] = h1;
  hi[2] = h2;
  return c;
}

static inline gt_pos clamp_into(gt_pos v, gt_pos lo, gt_pos hi) {
  return v < lo ? lo : (v >= hi ? hi - 1 : v);
}

const gt_oct_cell *gt_oct_leaf_along(const gt_octree *t, gt_oct_path *path, const gt_pos p[3],
                                     gt_pos lo[3], gt_pos hi[3]) {
  gt_pos q0 = clamp_into(p[0], t->lo[0], t->hi[0]), q1 = clamp_into(p[1], t->lo[1], t->hi[1]),
         q2 = clamp_into(p[2], t->lo[2], t->hi[2]);
  unsigned k = path_holding(path, path_start(t, path), q0, q1, q2);
  return descend(t, path, k, q0, q1, q2, lo, hi);
}
#endif

const gt_oct_cell *gt_oct_leaf(const gt_octree *t, const gt_pos p[3], gt_pos lo[3], gt_pos hi[3]) {
  const gt_oct_cell *c = (const gt_oct_cell *)(const void *)t->base;
  for (int a = 0; a < 3; a++) {
    lo[a] = t->lo[a];
    hi[a] = t->hi[a];
  }
  while (c->mask) {
    unsigned ci = 0, j = 0;
    for (int a = 0; a < 3; a++) {
      if (!(c->mask & (1u << a)))
        continue;
      gt_pos m = mid_of(lo[a], hi[a]);
      if (p[a] >= m) {
        ci |= 1u << j;
        lo[a] = m;
      } else {
        hi[a] = m;
      }
      j++;
    }
    c = (const gt_oct_cell *)(const void *)(t->base + c->first) + ci;
  }
  return c;
}

#if GT_OCT_FAST_WALK
#define WALK_NEVER 0x7FFFFFFFu /* gt_box_exit's "never leaves" (GT_K_NEVER) */

/* Per axis, for this ray: the walk's exit from a leaf is the smallest t
 * at which the point o + floor(t d / 2^14) is past the leaf's face the ray
 * heads for (gt_box_exit): with dist the face's distance from o (hi - o
 * moving up, o - lo moving down), t = ceil(dist 2^14 / |d|) up and
 * floor(dist 2^14 / |d|) + 1 = floor((dist 2^14 + |d|) / |d|) down, and 0
 * once the point is past (dist <= 0 up, < 0 down). The division of a
 * numerator below 2^32 by |d| >= 2 is a multiply by m = ceil(2^64 / |d|)
 * and the top 64 bits of the product: exact (Lemire, Kaser and Kurz,
 * "Faster remainder by direct computation", 2019); |d| = 1 takes the
 * numerator itself, d = 0 never leaves. */
static void walk_ray(const gt_octree *o, const gt_ray *r, gt_oct_walk *w) {
  int inside = 1;
  for (int a = 0; a < 3; a++) {
    int32_t d = r->dir[a];
    uint32_t e = (uint32_t)(d < 0 ? -d : d);
    w->recip[a] = e >= 2 ? UINT64_MAX / e + 1u : 0;
    w->ones[a] = e == 1 ? UINT32_MAX : 0;
    w->never[a] = d == 0 ? WALK_NEVER : 0;
    w->round[a] = d > 0 ? e - 1u : e;
    w->least[a] = d > 0 ? 1 : 0; /* the smallest dist not yet past */
    int64_t td = (int64_t)w->t * d;
    gt_pos p = r->origin[a] + (gt_pos)(td >> 14); /* gt_point_at, as below */
    inside &= p >= o->lo[a] && p < o->hi[a];
  }
  w->exact = (uint8_t)inside;
  w->recip_ready = 1;
}

static inline uint32_t exit_on(const gt_oct_walk *w, int a, int32_t dist) {
  uint32_t num = ((uint32_t)dist << 14) + w->round[a];
  uint32_t t = (uint32_t)(((unsigned __int128)w->recip[a] * num) >> 64) + (num & w->ones[a]);
  return (t & -(uint32_t)(dist >= w->least[a])) | w->never[a]; /* a mask: gcc would branch */
}

/* A tree whose root box is a cube of side 2^S at multiples of 2^S (a node
 * of an array of 1, 2, 4 ... nodes per axis: the whole scene's cube on
 * one node): build splits a cell on every axis or none (its sides are
 * equal), so the cell at depth j is a cube of side 2^(S - j) at multiples
 * of it (mid_of halves it exactly). Then the point's bit S - j - 1 on
 * each axis picks the child, and the cells of the path that hold a point
 * are those above the depth at which it parts from the leaf: a cell of
 * side 2^s holds it on axis a exactly when they agree above bit s, so the
 * highest bit b in which the point differs from the leaf's corner keeps
 * the S - b cells of side above 2^b, on every axis at once, without a
 * climb. The descent keeps only the cells (no boxes). Same leaves as
 * gt_oct_leaf_along. */
static unsigned cube_root(const gt_octree *o) {
  uint32_t side = (uint32_t)(o->hi[0] - o->lo[0]);
  if (side == 0 || (side & (side - 1)) || (uint32_t)(o->hi[1] - o->lo[1]) != side ||
      (uint32_t)(o->hi[2] - o->lo[2]) != side)
    return 0;
  for (int a = 0; a < 3; a++)
    if (o->lo[a] < 0 || ((uint32_t)o->lo[a] & (side - 1)))
      return 0;
  return (unsigned)__builtin_ctz(side);
}

/* The path cut to the cells that hold q (in the root box) on axis a */
WALK_INLINE unsigned keep_cube(const gt_oct_walk *w, int a, gt_pos q, unsigned k) {
  uint32_t diff = (uint32_t)q ^ (uint32_t)w->lo[a];
  unsigned j = w->cube_sh - (31u - (unsigned)__builtin_clz(diff | 1u));
  return diff >= w->leaf_side && j < k ? j : k;
}

/* The walk leaves the cube form (never, with build's trees): the path from
 * the root in gt_oct_leaf_along's form */
const gt_oct_cell *gt_oct_leave_cube(const gt_octree *o, gt_oct_walk *w, gt_pos q0, gt_pos q1,
                                     gt_pos q2) {
  gt_pos q[3] = {q0, q1, q2};
  w->cube_sh = 0;
  w->path.len = 0;
  w->exact = 0;
  return gt_oct_leaf_along(o, &w->path, q, w->lo, w->hi);
}

int gt_oct_walk_first_cube(const gt_octree *o, const gt_pos p[3], gt_oct_walk *w) {
  w->cube_sh = (uint8_t)(w->in_cube ? cube_root(o) : 0);
  if (!w->cube_sh)
    return 0;
  gt_pos q0 = clamp_into(p[0], o->lo[0], o->hi[0]), q1 = clamp_into(p[1], o->lo[1], o->hi[1]),
         q2 = clamp_into(p[2], o->lo[2], o->hi[2]);
  w->path.level[0].cell = (const gt_oct_cell *)(const void *)o->base;
  w->leaf = gt_oct_descend_cube(o, w, 1, q0, q1, q2);
  if (!w->leaf)
    w->leaf = gt_oct_leave_cube(o, w, q0, q1, q2);
  return 1;
}

/* The host's walk: the exit (as gt_box_exit's, with the ray's divisions
 * turned into multiplies once per ray), the point there (gt_point_at) and
 * the next leaf (gt_oct_leaf_along) in one function: the same exit, point
 * and leaf, with no division and no call.
 *
 * While the leaf holds the ray's point at w->t itself (not clamped: 'exact'),
 * the point p at the exit differs from it in the box only on the axes
 * through which the ray leaves (on any other, P is monotone and has not
 * reached the face it heads for), and so does every cell on the path
 * (each holds the leaf): the deepest cell holding p is the deepest one
 * that holds it on those axes. If that is none, p has left the root box,
 * and the walk goes on as gt_oct_leaf_along does, with p clamped. */
static int walk_next_fast(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                          gt_oct_walk *w) {
  if (!w->recip_ready)
    walk_ray(o, r, w);
  int32_t o0 = r->origin[0], o1 = r->origin[1], o2 = r->origin[2];
  int32_t d0 = r->dir[0], d1 = r->dir[1], d2 = r->dir[2];
  uint32_t t0 = exit_on(w, 0, d0 > 0 ? w->hi[0] - o0 : o0 - w->lo[0]);
  uint32_t t1 = exit_on(w, 1, d1 > 0 ? w->hi[1] - o1 : o1 - w->lo[1]);
  uint32_t t2 = exit_on(w, 2, d2 > 0 ? w->hi[2] - o2 : o2 - w->lo[2]);
  uint32_t tout = t0 < t1 ? t0 : t1;
  tout = t2 < tout ? t2 : tout;
  if ((gt_tval)tout <= w->t) {
    w->stalled = 1;
    return 0;
  }
  if ((gt_tval)tout >= texit || (gt_tval)tout > limit)
    return 0;
  w->t = (gt_tval)tout;
  /* gt_point_at (>> of a negative floors in gcc, as floor_q14 does) */
  gt_pos p0 = o0 + (gt_pos)(((int64_t)tout * d0) >> 14);
  gt_pos p1 = o1 + (gt_pos)(((int64_t)tout * d1) >> 14);
  gt_pos p2 = o2 + (gt_pos)(((int64_t)tout * d2) >> 14);
  if (w->cube_sh) {
    gt_pos q0 = clamp_into(p0, o->lo[0], o->hi[0]), q1 = clamp_into(p1, o->lo[1], o->hi[1]),
           q2 = clamp_into(p2, o->lo[2], o->hi[2]);
    unsigned k = keep_cube(w, 0, q0, w->path.len);
    k = keep_cube(w, 1, q1, k);
    k = keep_cube(w, 2, q2, k);
    w->leaf = gt_oct_descend_cube(o, w, k, q0, q1, q2);
    if (!w->leaf)
      w->leaf = gt_oct_leave_cube(o, w, q0, q1, q2);
    return 1;
  }
  gt_oct_path *path = &w->path;
  unsigned k = path->len;
  if (w->exact) {
    const gt_oct_level *v = &path->level[k - 1];
    unsigned exits = (t0 == tout) | (t1 == tout) << 1 | (t2 == tout) << 2;
    int in_root;
    if (exits == 1u || exits == 2u || exits == 4u) { /* through a face */
      int a = exits == 1u ? 0 : exits == 2u ? 1 : 2;
      gt_pos pa = a == 0 ? p0 : a == 1 ? p1 : p2;
      if (r->dir[a] > 0) {
        for (; k > 1 && v->hi[a] <= pa; k--)
          v--;
        in_root = pa < o->hi[a];
      } else {
        for (; k > 1 && v->lo[a] > pa; k--)
          v--;
        in_root = pa >= o->lo[a];
      }
    } else { /* through an edge or a corner */
      in_root = p0 >= o->lo[0] && p0 < o->hi[0] && p1 >= o->lo[1] && p1 < o->hi[1] &&
                p2 >= o->lo[2] && p2 < o->hi[2];
      if (in_root)
        k = path_holding(path, k, p0, p1, p2);
    }
    if (in_root) {
      w->leaf = descend(o, path, k, p0, p1, p2, w->lo, w->hi);
      return 1;
    }
  }
  gt_pos q0 = clamp_into(p0, o->lo[0], o->hi[0]), q1 = clamp_into(p1, o->lo[1], o->hi[1]),
         q2 = clamp_into(p2, o->lo[2], o->hi[2]);
  w->exact = q0 == p0 && q1 == p1 && q2 == p2;
  k = path_holding(path, k, q0, q1, q2);
  w->leaf = descend(o, path, k, q0, q1, q2, w->lo, w->hi);
  return 1;
}
#endif

#if GT_OCT_FAST_WALK
int gt_oct_walk_next_other(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                           gt_oct_walk *w) {
  if (w->cube_sh && !w->recip_ready) {
    walk_ray(o, r, w);
    w->cube_fast = w->exact;
    for (int a = 0; a < 3; a++)
      w->cube_fast &= r->dir[a] != 0 && r->dir[a] != 1 && r->dir[a] != -1;
    if (w->cube_fast)
      return gt_oct_walk_next(o, r, texit, limit, w);
  }
  if (w->cube_sh && w->cube_fast) { /* left the root box: gt_oct_walk_next's step could not */
    w->exact = w->cube_fast = 0;
    return walk_next_fast(o, r, texit, limit, w);
  }
#else
int gt_oct_walk_next(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                     gt_oct_walk *w) {
#endif
#if GT_OCT_FAST_WALK
  if (w->in_cube)
    return walk_next_fast(o, r, texit, limit, w);
#endif
  gt_tval tout = gt_box_exit(r, w->lo, w->hi);
  if (tout <= w->t) {
    w->stalled = 1;
    return 0;
  }
  if (tout >= texit || tout > limit)
    return 0;
  gt_pos p[3];
  gt_point_at(r, tout, p);
  w->t = tout;
#if GT_HOST_FAST
  w->leaf = gt_oct_leaf_along(o, &w->path, p, w->lo, w->hi);
#else
  w->leaf = gt_oct_leaf(o, p, w->lo, w->hi);
#endif
  return 1;
}

#endif
