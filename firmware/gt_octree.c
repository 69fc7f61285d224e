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
 * a node's tree): a prefix of the path is a path too. The box and point
 * are in locals, and each child is picked without a branch. */
const gt_oct_cell *gt_oct_leaf_along(const gt_octree *t, gt_oct_path *path, const gt_pos p[3],
                                     gt_pos lo[3], gt_pos hi[3]) {
  const gt_pos q0 = p[0] < t->lo[0] ? t->lo[0] : (p[0] >= t->hi[0] ? t->hi[0] - 1 : p[0]);
  const gt_pos q1 = p[1] < t->lo[1] ? t->lo[1] : (p[1] >= t->hi[1] ? t->hi[1] - 1 : p[1]);
  const gt_pos q2 = p[2] < t->lo[2] ? t->lo[2] : (p[2] >= t->hi[2] ? t->hi[2] - 1 : p[2]);
  unsigned k = path->len;
  if (k == 0) {
    path->cell[0] = (const gt_oct_cell *)(const void *)t->base;
    for (int a = 0; a < 3; a++) {
      path->lo[0][a] = t->lo[a];
      path->hi[0][a] = t->hi[a];
    }
    k = 1;
  }
  for (; k > 1; k--) { /* the root holds every clamped point */
    const gt_pos *cl = path->lo[k - 1], *ch = path->hi[k - 1];
    if (q0 >= cl[0] && q0 < ch[0] && q1 >= cl[1] && q1 < ch[1] && q2 >= cl[2] && q2 < ch[2])
      break;
  }
  const uint8_t *base = t->base;
  const gt_oct_cell *c = path->cell[k - 1];
  gt_pos l0 = path->lo[k - 1][0], l1 = path->lo[k - 1][1], l2 = path->lo[k - 1][2];
  gt_pos h0 = path->hi[k - 1][0], h1 = path->hi[k - 1][1], h2 = path->hi[k - 1][2];
  unsigned mask;
  while ((mask = c->mask) != 0) {
    unsigned ci = 0, j = 0;
    if (mask & 1u) {
      gt_pos m = mid_of(l0, h0);
      unsigned up = q0 >= m;
      l0 = up ? m : l0;
      h0 = up ? h0 : m;
      ci |= up;
      j = 1;
    }
    if (mask & 2u) {
      gt_pos m = mid_of(l1, h1);
      unsigned up = q1 >= m;
      l1 = up ? m : l1;
      h1 = up ? h1 : m;
      ci |= up << j;
      j++;
    }
    if (mask & 4u) {
      gt_pos m = mid_of(l2, h2);
      unsigned up = q2 >= m;
      l2 = up ? m : l2;
      h2 = up ? h2 : m;
      ci |= up << j;
    }
    c = (const gt_oct_cell *)(const void *)(base + c->first) + ci;
    if (k <= GT_OCT_DEPTH) {
      path->cell[k] = c;
      path->lo[k][0] = l0;
      path->lo[k][1] = l1;
      path->lo[k][2] = l2;
      path->hi[k][0] = h0;
      path->hi[k][1] = h1;
      path->hi[k][2] = h2;
      k++;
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

int gt_oct_walk_next(const gt_octree *o, const gt_ray *r, gt_tval texit, gt_tval limit,
                     gt_oct_walk *w) {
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
