/*
 * gt_analyze.c - the paper's analysis: scenes, lean counting, Table III.
 *
 * The lean counter follows each ray exactly as the nodes would (the same
 * kernels: gt_eye_ray, gt_hit_*, gt_shade_*; the node's own routing,
 * gt_route.h: dimension order, transit hops at edges and corners, the
 * ownership of hit points; the same storage test deciding which node can
 * see a surface; the node's octree and leaf walk, gt_octree.h, to find
 * hits), but keeps only one counter per node. Because each node's count is a property of
 * the rays and not of the order in which nodes run, the counts equal those of the simulated array
 * (tests/integration/test_analyze.sh checks node by node).
 */
#include "gt_analyze.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_config.h"
#include "gt_geom.h"
#include "gt_node.h"
#include "gt_octree.h"
#include "gt_opt.h"
#include "gt_pack.h"
#include "gt_route.h"
#include "gt_shade.h"

#define PI 3.14159265358979323846
#define FORWARD_LEN 268435456.0

#if GT_REFERENCE
static gt_coord coord(double x) {
  return x;
}
static gt_coef coef(double x) {
  return x;
}
static gt_dirc dirc(double x) {
  return x;
}
static gt_cam cam(double x) {
  return x / FORWARD_LEN;
}
#else
static gt_coord coord(double x) {
  return (gt_coord)lround(x < 0 ? 0 : (x > 65535 ? 65535 : x));
}
static gt_coef coef(double x) {
  return (gt_coef)lround(x * 32768.0 > 65535 ? 65535 : x * 32768.0);
}
static gt_dirc dirc(double x) {
  return (gt_dirc)lround(x * 16384.0);
}
static gt_cam cam(double x) {
  return (gt_cam)lround(x);
}
#endif

static void set_polygon(gt_surface *s, uint32_t id, gt_coord (*verts)[3], const double v[][3],
                        unsigned nv, const double normal[3]) {
  s->kind = GT_SURF_POLYGON;
  s->id = id;
  s->material = 0;
  s->nverts = (uint8_t)nv;
  s->verts = verts;
  double off = 0;
  for (int a = 0; a < 3; a++)
    s->normal[a] = dirc(normal[a]);
  for (unsigned k = 0; k < nv; k++)
    for (int a = 0; a < 3; a++) {
      verts[k][a] = coord(v[k][a]);
      off += (double)s->normal[a] * (double)verts[k][a];
    }
#if GT_REFERENCE
  s->offset = off / nv;
#else
  s->offset = (int32_t)llround(off / nv);
#endif
  gt_polygon_axes(s);
}

int gt_analysis_scene(int which, unsigned w, unsigned h, double d, gt_mapped_scene *m, char *err,
                      size_t errcap) {
  memset(m, 0, sizeof *m);
  if (!(d > 0 && d < 16000)) {
    snprintf(err, errcap, "--eye-distance %g: must be > 0 and < 16000", d);
    return GT_EINVAL;
  }
  unsigned nsurf = which == GT_ASCENE_WALL ? 1 : which == GT_ASCENE_CYLINDER ? 10 : 0;
  m->surf = calloc(nsurf ? nsurf : 1, sizeof *m->surf);
  m->verts = calloc(nsurf ? 4 * nsurf : 1, sizeof *m->verts);
  m->mat = calloc(1, sizeof *m->mat);
  if (!m->surf || !m->verts || !m->mat) {
    gt_map_free(m);
    snprintf(err, errcap, "out of memory");
    return GT_ENOMEM;
  }
  m->nsurf = nsurf;
  m->nmat = 1;
  /* a perfect mirror: no diffuse light, so no return packets */
  for (int c = 0; c < 3; c++)
    m->mat[0].color[c] = coef(1.0);
  m->mat[0].kd = coef(0);
  m->mat[0].ks = coef(1.0);
  m->mat[0].t = coef(0);
  m->mat[0].shine = 0;
#if GT_REFERENCE
  m->mat[0].ior = 1.0;
#else
  m->mat[0].ior = 4096;
#endif
  if (which == GT_ASCENE_WALL) { /* the whole back face, one cell deep */
    double z = GT_CUBE - 32.0,
           v[4][3] = {{0, 0, z}, {65535, 0, z}, {65535, 65535, z}, {0, 65535, z}};
    double n[3] = {0, 0, -1};
    set_polygon(&m->surf[0], 0, &m->verts[0], v, 4, n);
  } else if (which == GT_ASCENE_CYLINDER) { /* ten polygons round the y axis */
    double r = 0.25 * GT_CUBE, c = 0.5 * GT_CUBE, y0 = 0.1 * GT_CUBE, y1 = 0.9 * GT_CUBE;
    for (unsigned k = 0; k < 10; k++) {
      double a0 = 2 * PI * k / 10, a1 = 2 * PI * (k + 1) / 10, am = (a0 + a1) / 2;
      double v[4][3] = {{c + r * cos(a0), y0, c + r * sin(a0)},
                        {c + r * cos(a1), y0, c + r * sin(a1)},
                        {c + r * cos(a1), y1, c + r * sin(a1)},
                        {c + r * cos(a0), y1, c + r * sin(a0)}};
      double n[3] = {cos(am), 0, sin(am)};
      set_polygon(&m->surf[k], k, &m->verts[4 * k], v, 4, n);
    }
  }
  /* eye on the axis, d in front; pixel (i, j) is seen through the centre
   * ((2i+1)/2w, (2j+1)/2h) of the front face */
  m->cam.width = (uint16_t)w;
  m->cam.height = (uint16_t)h;
#if GT_REFERENCE
  m->cam.eye[0] = m->cam.eye[1] = GT_CUBE / 2.0;
  m->cam.eye[2] = -d * GT_CUBE;
#else
  m->cam.eye[0] = m->cam.eye[1] = GT_CUBE / 2;
  m->cam.eye[2] = (int32_t)lround(-d * GT_CUBE);
#endif
  for (int a = 0; a < 3; a++) {
    m->cam.forward[a] = cam(a == 2 ? FORWARD_LEN : 0);
    m->cam.right[a] = cam(a == 0 ? FORWARD_LEN / (2.0 * w * d) : 0);
    m->cam.down[a] = cam(a == 1 ? FORWARD_LEN / (2.0 * h * d) : 0);
    m->background[a] = coef(0);
  }
  m->ambient = coef(0);
  m->scale = GT_CUBE;
  return GT_OK;
}

/* ---------------- lean counting ---------------- */

typedef struct {
  gt_ray ray;
  uint8_t cell[3];
  uint32_t chain; /* processors passed before this one */
  uint8_t is_ret;
  gt_ret ret;
} pending;

/* What one node stores (the node's storage test), and the node's octree
 * over it, built the first time a ray is traced there. */
typedef struct {
  uint32_t first, count; /* its surfaces: store_ix[first .. first + count) */
  uint32_t reach;        /* the first 'reach' of them come within the storage
                            margin of the volume's faces (or pass them) */
  uint8_t oct_state;     /* OCT_UNBUILT, OCT_OK or OCT_NONE (the node scans) */
  gt_octree oct;
} node_store;

enum { OCT_UNBUILT, OCT_OK, OCT_NONE };

typedef struct {
  const gt_mapped_scene *m;
  uint8_t dims[3];
  gt_volmap vol; /* of dims */
  gt_scene_params sp;
  gt_count_result *res;
  pending *stack;
  size_t depth, cap;
  node_store *store; /* per node */
  uint32_t *store_ix;
  uint32_t *mark; /* per scene surface: the last search that tested it */
  uint32_t mark_now;
  double (*reach_box)[6]; /* per scene surface: its bounds grown by the margin */
} counter;

static int push(counter *c, const pending *p) {
  if (c->depth == c->cap) {
    size_t ncap = c->cap ? 2 * c->cap : 64;
    pending *ns = realloc(c->stack, ncap * sizeof *ns);
    if (!ns)
      return GT_ENOMEM;
    c->stack = ns;
    c->cap = ncap;
  }
  c->stack[c->depth++] = *p;
  return GT_OK;
}

static void end_chain(counter *c, uint32_t chain) {
  if (chain > c->res->t_r)
    c->res->t_r = chain;
}

/* Does the node at cell store surface s? The node's own storage test. */
static int stores(const counter *c, const uint8_t cell[3], const gt_surface *s) {
  gt_pos lo[3], hi[3];
  gt_volmap_box(&c->vol, cell, lo, hi);
  for (int a = 0; a < 3; a++) {
    lo[a] -= GT_STORE_MARGIN;
    hi[a] += GT_STORE_MARGIN;
  }
  return gt_surface_box_overlap(s, lo, hi);
}

/* A new return packet at 'from' goes where the node sends it: one hop
 * toward its home, or into the node's own queue at its home. */
static int send_return(counter *c, const gt_ret *t, const uint8_t from[3], uint32_t chain) {
  pending p;
  memset(&p, 0, sizeof p);
  p.is_ret = 1;
  p.ret = *t;
  p.chain = chain;
  gt_route_neighbour(c->dims, from,
                     gt_route_return(c->dims, c->m->cam.width, c->m->cam.height, from, t), p.cell);
  return push(c, &p);
}

/* A return packet's pass at its cell: home (the chain ends) or one hop on. */
static int step_return(counter *c, const pending *p, uint32_t pass) {
  int hop = gt_route_return(c->dims, c->m->cam.width, c->m->cam.height, p->cell, &p->ret);
  if (hop == GT_ROUTE_HERE) {
    end_chain(c, pass);
    return GT_OK;
  }
  pending q;
  memset(&q, 0, sizeof q);
  q.chain = pass;
  q.is_ret = 1;
  q.ret = p->ret;
  gt_route_neighbour(c->dims, p->cell, hop, q.cell);
  return push(c, &q);
}

/* Every surface stored by the nodes, node by node, as set-up stores it: a
 * record is handed to the cells of its bounds grown by the margin
 * (gt_surface_cells; half-open cells, so a surface exactly the margin away
 * from a volume's upper face does not reach that node), and a node keeps
 * it if it meets the node's grown box (the storage test). A surface whose
 * grown bounds lie inside the volume can be hit only at points inside it
 * (a computed hit point lies within the margin of the surface); the
 * others, which may be hit outside, come first in the list. */
typedef struct {
  uint32_t node, surf;
  uint8_t reach;
} store_pair;

static int pair_order(const void *a, const void *b) {
  const store_pair *x = a, *y = b;
  if (x->node != y->node)
    return x->node < y->node ? -1 : 1;
  if (x->reach != y->reach)
    return x->reach > y->reach ? -1 : 1;
  return x->surf < y->surf ? -1 : x->surf > y->surf;
}

static int build_stores(counter *c) {
  const gt_mapped_scene *m = c->m;
  unsigned nodes = gt_route_node_count(c->dims);
  store_pair *pairs = NULL;
  size_t np = 0, pcap = 0;
  c->store = calloc(nodes, sizeof *c->store);
  c->mark = calloc(m->nsurf ? m->nsurf : 1, sizeof *c->mark);
  c->reach_box = malloc((m->nsurf ? m->nsurf : 1) * sizeof *c->reach_box);
  if (!c->store || !c->mark || !c->reach_box)
    return GT_ENOMEM;
  for (uint32_t i = 0; i < m->nsurf; i++) {
    const gt_surface *s = &m->surf[i];
    gt_pos mn[3], mx[3];
    uint8_t clo[3], chi[3], cell[3];
    gt_surface_cells(s, c->dims, clo, chi);
    gt_surface_bounds(s, mn, mx);
    for (int a = 0; a < 3; a++) {
      mn[a] -= GT_STORE_MARGIN;
      mx[a] += GT_STORE_MARGIN;
      c->reach_box[i][a] = (double)mn[a];
      c->reach_box[i][3 + a] = (double)mx[a];
    }
    for (cell[2] = clo[2]; cell[2] <= chi[2]; cell[2]++)
      for (cell[1] = clo[1]; cell[1] <= chi[1]; cell[1]++)
        for (cell[0] = clo[0]; cell[0] <= chi[0]; cell[0]++) {
          if (!stores(c, cell, s))
            continue;
          if (np == pcap) {
            size_t ncap = pcap ? 2 * pcap : 1024;
            store_pair *q = realloc(pairs, ncap * sizeof *q);
            if (!q) {
              free(pairs);
              return GT_ENOMEM;
            }
            pairs = q;
            pcap = ncap;
          }
          gt_pos lo[3], hi[3];
          gt_volmap_box(&c->vol, cell, lo, hi);
          uint8_t reach = 0;
          for (int a = 0; a < 3; a++)
            reach |= mn[a] < lo[a] || mx[a] >= hi[a];
          pairs[np].node = gt_route_id(c->dims, cell);
          pairs[np].surf = i;
          pairs[np].reach = reach;
          np++;
        }
  }
  if (np) /* an empty scene has no pairs (and pairs may be NULL) */
    qsort(pairs, np, sizeof *pairs, pair_order);
  c->store_ix = malloc((np ? np : 1) * sizeof *c->store_ix);
  if (!c->store_ix) {
    free(pairs);
    return GT_ENOMEM;
  }
  for (size_t k = 0; k < np; k++) {
    node_store *ns = &c->store[pairs[k].node];
    if (!ns->count)
      ns->first = (uint32_t)k;
    ns->count++;
    ns->reach += pairs[k].reach;
    c->store_ix[k] = pairs[k].surf;
  }
  free(pairs);
  return GT_OK;
}

static void free_stores(counter *c, unsigned nodes) {
  if (c->store)
    for (unsigned id = 0; id < nodes; id++)
      if (c->store[id].oct_state == OCT_OK)
        free(c->store[id].oct.base);
  free(c->store);
  free(c->store_ix);
  free(c->mark);
  free(c->reach_box);
  c->store = NULL;
  c->store_ix = c->mark = NULL;
  c->reach_box = NULL;
}

#if GT_OPT_OCTREE
typedef struct {
  const gt_mapped_scene *m;
  const uint32_t *ix;
} oct_source;

static const gt_surface *oct_get(void *ctx, uint32_t i, gt_surface *buf) {
  const oct_source *src = ctx;
  (void)buf;
  return &src->m->surf[src->ix[i]];
}
#endif

/* The node's octree over its volume, built as the node builds it: the
 * deepest tree that fits, trying shallower ones as the node does. The
 * memory allowed (a few hundred bytes a surface, as much as deep trees over
 * triangles take) only bounds the time spent building trees over crowded
 * cells; the hits found do not depend on the tree's shape. Without an
 * octree the node's surfaces are scanned. */
#define OCT_BYTES_PER_SURFACE 256u

static node_store *node_at(counter *c, const uint8_t cell[3]) {
  node_store *ns = &c->store[gt_route_id(c->dims, cell)];
  if (ns->oct_state != OCT_UNBUILT)
    return ns;
  ns->oct_state = OCT_NONE;
#if GT_OPT_OCTREE
  if (ns->count == 0 || ns->count > 0xFFFFu)
    return ns;
  gt_pos lo[3], hi[3];
  gt_volmap_box(&c->vol, cell, lo, hi);
  oct_source src = {c->m, c->store_ix + ns->first};
  uint32_t cap = 4096u + OCT_BYTES_PER_SURFACE * ns->count;
  uint8_t *mem = malloc(cap);
  if (!mem)
    return ns;
  for (unsigned depth = GT_OCT_DEPTH; depth > 0; depth = depth > 6 ? depth - 3 : depth - 1)
    if (gt_oct_build(&ns->oct, mem, cap, oct_get, &src, ns->count, lo, hi, depth) == GT_OK) {
      uint8_t *fit = realloc(mem, ns->oct.bytes); /* offsets from base: relocatable */
      ns->oct.base = fit ? fit : mem;
      ns->oct_state = OCT_OK;
      return ns;
    }
  free(mem);
#endif
  return ns;
}

/* The search for a ray's nearest owned hit, or whether a shadow ray is
 * blocked, among the surfaces of one node. */
typedef struct {
  const gt_surface *best;
  gt_tval best_t;
  gt_pos best_p[3];
  int blocked;
} lean_search;

/* Test surface i as a node that tests every surface it stores does: a hit
 * counts only if its computed point lies in the volume; equal distances go
 * to the lower id; for a shadow ray any hit before the light blocks it. */
static void try_surface(counter *c, const uint8_t cell[3], const gt_ray *r, uint32_t i,
                        gt_tval tlight, lean_search *h) {
  const gt_surface *s = &c->m->surf[i];
  gt_tval t;
  gt_pos pt[3];
  c->mark[i] = c->mark_now;
  if (!gt_hit_surface(r, s, GT_T_EPS, &t))
    return;
  if (r->kind == GT_RAY_SHADOW) {
    if (t < tlight)
      h->blocked = 1;
    return;
  }
  if (h->best && (t > h->best_t || (t == h->best_t && s->id > h->best->id)))
    return;
  gt_point_at(r, t, pt);
  if (!gt_volmap_holds(&c->vol, cell, pt))
    return;
  h->best = s;
  h->best_t = t;
  memcpy(h->best_p, pt, sizeof pt);
}

/* The node's own leaf walk (gt_oct_walk_*, as search_octree in gt_node.c
 * makes it): 1 if it ran to its end, 0 if the ray's entry point is not in
 * the volume or the walk stalled (then the caller scans). */
static int walk_octree(counter *c, const node_store *ns, const uint8_t cell[3], const gt_ray *r,
                       gt_tval tlight, gt_tval texit, lean_search *h) {
#if GT_OPT_OCTREE
  if (ns->oct_state != OCT_OK)
    return 0;
  gt_tval t = gt_volmap_enter(&c->vol, cell, r);
  gt_pos p[3];
  gt_point_at(r, t, p);
  if (!gt_volmap_holds(&c->vol, cell, p) || t >= texit)
    return 0;
  int shadow = r->kind == GT_RAY_SHADOW;
  const uint32_t *ix = c->store_ix + ns->first;
  gt_oct_walk w;
  gt_oct_walk_start(&ns->oct, t, p, &w);
  do {
    const uint16_t *refs = gt_oct_refs(&ns->oct, w.leaf);
    for (uint32_t k = 0; k < w.leaf->count; k++) {
      uint32_t i = ix[refs[k]];
      if (c->mark[i] == c->mark_now)
        continue;
      try_surface(c, cell, r, i, tlight, h);
      if (h->blocked)
        return 1;
    }
  } while (gt_oct_walk_next(&ns->oct, r, texit, shadow ? tlight : h->best ? h->best_t : texit, &w));
  return !w.stalled;
#else
  (void)c;
  (void)ns;
  (void)cell;
  (void)r;
  (void)tlight;
  (void)texit;
  (void)h;
  return 0;
#endif
}

/* Can ray r's point at some t in [0, tmax] lie in the box? Conservative:
 * the box is taken two units wider than the fixed point's floor (one unit)
 * and rounding here can move a point. A shadow ray that fails this cannot
 * hit the surface before its light, since a computed hit point lies within
 * the margin of its surface. */
static int segment_meets_box(const gt_ray *r, gt_tval tmax, const double box[6]) {
  double t0 = 0, t1 = (double)tmax;
  for (int a = 0; a < 3; a++) {
    double o = (double)r->origin[a], lo = box[a] - 2, hi = box[3 + a] + 2;
#if GT_REFERENCE
    double d = r->dir[a];
#else
    double d = r->dir[a] / 16384.0;
#endif
    if (d == 0) {
      if (o < lo || o > hi)
        return 0;
      continue;
    }
    double ta = (lo - o) / d, tb = (hi - o) / d;
    if (ta > tb) {
      double x = ta;
      ta = tb;
      tb = x;
    }
    if (ta > t0)
      t0 = ta;
    if (tb < t1)
      t1 = tb;
    if (t0 > t1)
      return 0;
  }
  return 1;
}

/* The surface ray r meets first inside the node at cell, among those the
 * node stores (ties to the lower id), with its point in best_p; NULL if
 * none. A shadow ray looks for any surface before the light (tlight) and
 * sets *blocked instead.
 *
 * The count models a node that tests every surface it stores; it finds
 * the same as one walking its octree (the walk sees every owned hit), but
 * also a shadow ray's hit outside its volume. So the walk runs first, as
 * on the node, and an unblocked shadow ray is then tried against the
 * stored surfaces that may be hit outside the volume (those reaching
 * within the margin of its faces) whose grown bounds it passes before its
 * light: a surface inside the volume can be hit only at points inside,
 * which the walk has seen. */
static const gt_surface *nearest_hit(counter *c, const uint8_t cell[3], const gt_ray *r,
                                     gt_tval tlight, gt_tval texit, gt_pos best_p[3],
                                     int *blocked) {
  node_store *ns = node_at(c, cell);
  lean_search h;
  memset(&h, 0, sizeof h);
  if (++c->mark_now == 0) { /* wrapped: forget every mark */
    if (c->m->nsurf)        /* an empty scene has no marks */
      memset(c->mark, 0, c->m->nsurf * sizeof *c->mark);
    c->mark_now = 1;
  }
  const uint32_t *ix = c->store_ix + ns->first;
  uint32_t scan = ns->count; /* how many of the node's list to scan after the walk */
  if (walk_octree(c, ns, cell, r, tlight, texit, &h))
    scan = r->kind == GT_RAY_SHADOW ? ns->reach : 0;
  int shadow = r->kind == GT_RAY_SHADOW;
  for (uint32_t k = 0; k < scan && !h.blocked; k++)
    if (c->mark[ix[k]] != c->mark_now &&
        (!shadow || segment_meets_box(r, tlight, c->reach_box[ix[k]])))
      try_surface(c, cell, r, ix[k], tlight, &h);
  *blocked = h.blocked;
  if (h.best)
    memcpy(best_p, h.best_p, sizeof h.best_p);
  return h.blocked ? NULL : h.best;
}

/* Shading a hit at cell: its return packet and its new rays, which start
 * in the same node; a hit that makes neither ends the chain. */
static int shade_hit(counter *c, const uint8_t cell[3], const gt_ray *r, const gt_surface *hit,
                     const gt_pos at[3], uint32_t pass) {
  gt_shade_out so;
  gt_shade_hit(&c->sp, r, hit, at, &so);
  if (so.has_return && send_return(c, &so.ret, cell, pass))
    return GT_ENOMEM;
  pending q;
  memset(&q, 0, sizeof q);
  q.chain = pass;
  for (unsigned k = 0; k < so.nrays; k++) {
    q.ray = so.rays[k];
    memcpy(q.cell, cell, 3);
    if (push(c, &q))
      return GT_ENOMEM;
  }
  if (!so.has_return && so.nrays == 0)
    end_chain(c, pass);
  return GT_OK;
}

/* A ray that hit nothing in the node at cell: out of the array or to its
 * light (the background or the light's colour goes home), or on to the
 * neighbour it leaves toward. */
static int ray_leaves(counter *c, const uint8_t cell[3], const gt_ray *r, const gt_ray_exit *x,
                      uint32_t pass) {
  if (x->hop == GT_ROUTE_LIGHT || x->hop == GT_ROUTE_OUT) {
    gt_ret ret;
    if (gt_shade_escape(&c->sp, r, &ret))
      return send_return(c, &ret, cell, pass);
    end_chain(c, pass);
    return GT_OK;
  }
  pending q;
  memset(&q, 0, sizeof q);
  q.chain = pass;
  q.ray = *r;
  q.ray.route = x->route;
  gt_route_neighbour(c->dims, cell, x->hop, q.cell);
  return push(c, &q);
}

/* One pass of the top pending packet at its node, as the node makes it
 * (process_ray/try_packet): GT_OK, or GT_ENOMEM. */
static int step(counter *c) {
  pending p = c->stack[--c->depth];
  unsigned id = gt_route_id(c->dims, p.cell);
  uint32_t pass = p.chain + 1;
  if (p.is_ret) {
    c->res->return_passes[id]++;
    return step_return(c, &p, pass);
  }
  c->res->ray_passes[id]++;
  gt_ray r = p.ray;
  int hop = gt_route_ray_arrive(&c->vol, p.cell, &r);
  if (hop != GT_ROUTE_HERE) {
    pending q;
    memset(&q, 0, sizeof q);
    q.chain = pass;
    q.ray = r;
    gt_route_neighbour(c->dims, p.cell, hop, q.cell);
    return push(c, &q);
  }
  gt_tval tlight = r.kind == GT_RAY_SHADOW ? gt_distance_to(r.origin, c->m->light[r.light].pos) : 0;
  gt_ray_exit ex;
  gt_route_ray_exit(&c->vol, p.cell, &r, tlight, &ex);
  gt_pos at[3] = {0, 0, 0};
  int blocked;
  const gt_surface *hit = nearest_hit(c, p.cell, &r, tlight, ex.t, at, &blocked);
  if (blocked) {
    end_chain(c, pass);
    return GT_OK;
  }
  if (hit)
    return shade_hit(c, p.cell, &r, hit, at, pass);
  return ray_leaves(c, p.cell, &r, &ex, pass);
}

int gt_count_passes(const gt_mapped_scene *m, const uint8_t dims[3], unsigned max_depth,
                    gt_count_result *res) {
  counter c;
  memset(&c, 0, sizeof c);
  memset(res, 0, sizeof *res);
  memcpy(c.dims, dims, 3);
  gt_volmap_grid(&c.vol, c.dims);
  c.m = m;
  c.res = res;
  c.sp.materials = m->mat;
  c.sp.lights = m->light;
  c.sp.nlights = m->nlights;
  c.sp.ambient = m->ambient;
  memcpy(c.sp.background, m->background, sizeof c.sp.background);
  c.sp.max_depth = max_depth;
  res->nodes = gt_route_node_count(dims);
  res->ray_passes = calloc(res->nodes, sizeof *res->ray_passes);
  res->return_passes = calloc(res->nodes, sizeof *res->return_passes);
  if (!res->ray_passes || !res->return_passes || build_stores(&c) != GT_OK)
    goto oom;
  for (unsigned j = 0; j < m->cam.height; j++)
    for (unsigned i = 0; i < m->cam.width; i++) {
      pending p;
      memset(&p, 0, sizeof p);
      gt_ray *r = &p.ray;
      r->kind = GT_RAY_PRIMARY;
      r->depth = 1;
      r->px = (uint16_t)i;
      r->py = (uint16_t)j;
#if GT_REFERENCE
      r->weight[0] = r->weight[1] = r->weight[2] = 1.0;
#else
      r->weight[0] = r->weight[1] = r->weight[2] = 255;
#endif
      gt_route_pixel_home(dims, m->cam.width, m->cam.height, i, j, p.cell);
      res->rays++;
      if (!gt_eye_ray(&m->cam, i, j, r)) {
        gt_ret t;
        if (gt_shade_escape(&c.sp, r, &t) && send_return(&c, &t, p.cell, 0))
          goto oom;
      } else {
        gt_route_primary(&c.vol, p.cell, r);
        if (push(&c, &p))
          goto oom;
      }
      while (c.depth)
        if (step(&c))
          goto oom;
    }
  for (unsigned id = 0; id < res->nodes; id++) {
    uint64_t v = res->ray_passes[id] + res->return_passes[id];
    res->total_passes += v;
    if (v > res->t_p)
      res->t_p = v;
  }
  free(c.stack);
  free_stores(&c, res->nodes);
  return GT_OK;
oom:
  free(c.stack);
  free_stores(&c, res->nodes);
  gt_count_free(res);
  return GT_ENOMEM;
}

void gt_count_free(gt_count_result *res) {
  free(res->ray_passes);
  free(res->return_passes);
  res->ray_passes = res->return_passes = NULL;
}

/* ---------------- Table III ---------------- */

double gt_table3_tp(int cubic, double n, double rays, double d) {
  if (!cubic) { /* the paper's general-d result for the square array */
    double f = (1 + 2 * d) / ((1 + d) * (1 + d));
    return rays * ((1 - f) / n + 0.5 * f / sqrt(n));
  }
  if (d != 1)
    return NAN; /* the paper gives the cubic result for d = 1 only */
  double q = pow(n, -1.0 / 3.0);
  return rays * pow(n, -2.0 / 3.0) * (1 + (0.5 - q) * (2 + q) / ((1 + q) * (1 + q)));
}

void gt_table3_tr(int cubic, double n, double *lo, double *hi) {
  if (cubic) {
    *lo = 1.5 * cbrt(n) - 1;
    *hi = 1.5 * cbrt(n) + 0.5;
  } else {
    *lo = 0.5 * sqrt(n);
    *hi = 0.5 * sqrt(n) + 1.5;
  }
}

/* ---------------- gridtrace analyze ---------------- */

#include <errno.h>
#include <unistd.h>
#include "gt_args.h"
#include "gt_cli.h"
#include "gt_lines.h"
#include "gt_output.h"
#include "gt_sim.h"

#define MAX_NS 64
/* --verify's node memory unless --node-ram is given: any scene's share fits */
#define VERIFY_NODE_RAM (1u << 22)

typedef struct {
  const char *topology, *scene, *csv, *plot;
  unsigned ns[MAX_NS], nn, w, h, max_depth;
  double d;
  int verify, cubic;
  /* --timing 68000: the in-process array with its clock, for each n */
  int timed;
  unsigned long baud, node_ram, threads; /* 0: not given */
} analyze_args;

static int parse_wxh(const char *s, unsigned *w, unsigned *h) {
  char *end;
  if (!s || *s < '0' || *s > '9')
    return -1;
  errno = 0;
  unsigned long a = strtoul(s, &end, 10);
  if (errno || *end != 'x' || end[1] < '0' || end[1] > '9')
    return -1;
  unsigned long b = strtoul(end + 1, &end, 10);
  if (errno || *end || a < 1 || b < 1 || a > GT_PIXEL_MAX || b > GT_PIXEL_MAX)
    return -1;
  *w = (unsigned)a;
  *h = (unsigned)b;
  return 0;
}

/* --n 2,4,10,...: each 1..255, at most MAX_NS of them */
static int take_n_list(const gt_cli *c, analyze_args *a) {
  const char *v = c->value, *p = v;
  a->nn = 0;
  while (*p) {
    char *end;
    errno = 0;
    unsigned long x = strtoul(p, &end, 10);
    if (end == p || errno || x < 1 || x > 255 || (*end && *end != ',') || a->nn == MAX_NS)
      return gt_cli_error(c->cmd,
                          "--n '%s': expected a comma-separated list of 1..255 (at most 64)", v);
    a->ns[a->nn++] = (unsigned)x;
    p = *end ? end + 1 : end;
    if (*end && !*p)
      return gt_cli_error(c->cmd, "--n '%s': trailing comma", v);
  }
  if (!a->nn)
    return gt_cli_error(c->cmd, "--n '%s': empty list", v);
  return 0;
}

/* The in-process array that --timing and --verify run, as render reads
 * the same options. */
static int take_array_option(const gt_cli *c, int key, analyze_args *a) {
  const char *v = c->value;
  switch (key) {
  case GT_OPT_TIMING:
    if (strcmp(v, "none") && strcmp(v, "68000"))
      return gt_cli_error(c->cmd, "--timing '%s': expected none or 68000", v);
    a->timed = !strcmp(v, "68000");
    return 0;
  case GT_OPT_BAUD:
    if (gt_arg_uint(v, 1, 4000000, &a->baud) || !gt_lines_baud_ok(a->baud))
      return gt_cli_error(c->cmd, "--baud '%s': expected a serial rate such as 9600", v);
    return 0;
  case GT_OPT_NODE_RAM:
    if (gt_arg_uint(v, GT_IMAGE_RESERVE + 8192 + 1, 0x7FFFFFFFul, &a->node_ram))
      return gt_cli_error(c->cmd, "--node-ram '%s': expected a byte count above %u", v,
                          GT_IMAGE_RESERVE + 8192);
    return 0;
  default: /* GT_OPT_THREADS */
    if (gt_arg_uint(v, 1, 64, &a->threads))
      return gt_cli_error(c->cmd, "--threads '%s': expected 1..64", v);
    return 0;
  }
}

static int take_analyze_option(gt_cli *c, int key, void *ctx) {
  analyze_args *a = ctx;
  const char *v = c->value;
  char *end;
  if (key == GT_OPT_VERIFY) {
    a->verify = 1;
    return 0;
  }
  if (key == GT_CLI_OPERAND)
    return gt_cli_error(c->cmd, "unexpected argument '%s'", v);
  if (!v)
    return gt_cli_error(c->cmd, "%s needs a value", c->opt);
  switch (key) {
  case GT_OPT_TOPOLOGY:
    if (strcmp(v, "square") && strcmp(v, "cubic"))
      return gt_cli_error(c->cmd, "--topology '%s': expected square or cubic", v);
    a->topology = v;
    return 0;
  case GT_OPT_SCENE:
    a->scene = v;
    return 0;
  case GT_OPT_N:
    return take_n_list(c, a);
  case GT_OPT_RAYS:
    if (parse_wxh(v, &a->w, &a->h))
      return gt_cli_error(c->cmd, "--rays '%s': expected WxH, each 1..4096", v);
    return 0;
  case GT_OPT_EYE_DISTANCE:
    a->d = strtod(v, &end);
    if (*end || !(a->d > 0 && a->d < 16000))
      return gt_cli_error(c->cmd, "--eye-distance '%s': expected a number > 0 and < 16000", v);
    return 0;
  case GT_OPT_MAX_DEPTH: {
    unsigned long x = strtoul(v, &end, 10);
    if (*end || x < 1 || x > GT_MAX_DEPTH)
      return gt_cli_error(c->cmd, "--max-depth '%s': expected 1..15", v);
    a->max_depth = (unsigned)x;
    return 0;
  }
  case GT_OPT_CSV:
    a->csv = v;
    return 0;
  case GT_OPT_PLOT:
    a->plot = v;
    return 0;
  default:
    return take_array_option(c, key, a);
  }
}

static int parse_analyze_args(int argc, char **argv, analyze_args *a) {
  memset(a, 0, sizeof *a);
  a->max_depth = GT_MAX_DEPTH_DEFAULT;
  a->d = 1.0;
  int rc = gt_cli_parse(&gt_cli_analyze, argc, argv, take_analyze_option, a);
  if (rc != GT_CLI_RUN)
    return rc;
  if (!a->topology || !a->scene || !a->nn || !a->w)
    return gt_cli_error(&gt_cli_analyze, "--topology, --scene, --n and --rays are required");
  a->cubic = !strcmp(a->topology, "cubic");
  for (unsigned k = 0; k < a->nn; k++)
    if (a->cubic && (unsigned long)a->ns[k] * a->ns[k] * a->ns[k] > 65535)
      return gt_cli_error(&gt_cli_analyze,
                          "--n %u: a cubic array of more than 65535 nodes (n > 40)", a->ns[k]);
  if (a->baud && !a->timed)
    return gt_cli_error(&gt_cli_analyze, "--baud is for --timing 68000");
  if ((a->node_ram || a->threads) && !a->timed && !a->verify)
    return gt_cli_error(&gt_cli_analyze, "--%s is for --timing 68000 or --verify",
                        a->node_ram ? "node-ram" : "threads");
  /* the array needs a pixel per node row and column (the lean count does
   * not); said before the first row rather than after it */
  for (unsigned k = 0; a->timed && k < a->nn; k++)
    if (a->ns[k] > a->w || a->ns[k] > a->h)
      return gt_cli_error(&gt_cli_analyze,
                          "--rays %ux%u: the array of --n %u needs at least one pixel per node row "
                          "and column (--timing)",
                          a->w, a->h, a->ns[k]);
  return GT_CLI_RUN;
}

/* The paper's scene by name, or an NFF file (nff then holds it). */
static int load_analysis_scene(const analyze_args *a, gt_mapped_scene *m, gt_nff_scene *nff) {
  char err[1024];
  memset(nff, 0, sizeof *nff);
  int which = !strcmp(a->scene, "empty")      ? GT_ASCENE_EMPTY
              : !strcmp(a->scene, "wall")     ? GT_ASCENE_WALL
              : !strcmp(a->scene, "cylinder") ? GT_ASCENE_CYLINDER
                                              : 0;
  int rc;
  if (which) {
    rc = gt_analysis_scene(which, a->w, a->h, a->d, m, err, sizeof err);
  } else {
    rc = gt_nff_load(a->scene, nff, err, sizeof err);
    if (rc == GT_OK)
      rc = gt_map_scene(nff, a->scene, a->w, a->h, 0.1, m, err, sizeof err);
  }
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    gt_nff_free(nff);
  }
  return gt_exit_status(rc);
}

/* The in-process array of dims as --verify and --timing run it: the lean
 * count's scene, rays and depth, render's mailboxes. */
static void array_opts(const analyze_args *a, const uint8_t dims[3], uint32_t node_ram,
                       gt_render_opts *o) {
  memset(o, 0, sizeof *o);
  memcpy(o->dims, dims, 3);
  o->cubic = a->cubic;
  o->width = a->w;
  o->height = a->h;
  o->node_ram = a->node_ram ? (uint32_t)a->node_ram : node_ram;
  o->mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  o->max_depth = a->max_depth;
  o->threads = (unsigned)a->threads;
}

/* --verify: the simulated array's counts for n, node by node, against the
 * lean count. */
static int verify_counts(const analyze_args *a, const gt_mapped_scene *m, const uint8_t dims[3],
                         unsigned n, const gt_count_result *cr) {
  gt_render_opts o;
  gt_render_result rr;
  char err[1024];
  array_opts(a, dims, VERIFY_NODE_RAM, &o);
  /* the lean count models a node that tests every surface it stores
   * (nearest_hit walks the octree and adds what only the scan sees): a
   * node's octree sees the same hits, but a shadow ray may then be
   * stopped one node later (by the node whose volume holds the hit) */
  o.accel_none = 1;
  int rc = gt_render_mapped(m, a->scene, &o, &rr, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: verify n=%u: %s\n", n, err);
    return gt_exit_status(rc);
  }
  unsigned bad = 0;
  for (unsigned id = 0; id < cr->nodes; id++)
    if (rr.node[id][GT_NODE_RAY_PASSES] != cr->ray_passes[id] ||
        rr.node[id][GT_NODE_RETURN_PASSES] != cr->return_passes[id]) {
      if (bad++ < 3)
        fprintf(stderr, "gridtrace: verify n=%u node %u: array %llu+%llu passes, lean %llu+%llu\n",
                n, id, (unsigned long long)rr.node[id][GT_NODE_RAY_PASSES],
                (unsigned long long)rr.node[id][GT_NODE_RETURN_PASSES],
                (unsigned long long)cr->ray_passes[id], (unsigned long long)cr->return_passes[id]);
    }
  if (rr.t_r != cr->t_r) {
    fprintf(stderr, "gridtrace: verify n=%u: T_R array %llu, lean %llu\n", n,
            (unsigned long long)rr.t_r, (unsigned long long)cr->t_r);
    bad++;
  }
  printf("  verify n=%u: %s (simulated array vs lean count, %u nodes)\n", n,
         bad ? "MISMATCH" : "identical", cr->nodes);
  gt_render_result_free(&rr);
  return bad ? GT_EXIT_FAIL : GT_EXIT_OK;
}

/* --timing: one frame of the in-process array on the clock, in its
 * units (68000 cycles at 10 MHz). */
typedef struct {
  uint64_t setup, trace, readback, frame; /* the phases of docs/timing.md */
  uint64_t busiest_busy;                  /* the busiest node's busy cycles while tracing */
  uint64_t t_p;                           /* the array's own T_P (nodes with their octree) */
  uint32_t hz;
} frame_time;

/* The frame as `gridtrace render SCENE --size WxH --array dims --timing
 * 68000` runs it (with --node-ram, --baud, --threads as given): the nodes
 * keep their octree, as on the boards, so the pass counts may differ from
 * the lean count's in where a shadow ray stops (the array's T_P is
 * reported beside it). */
static int time_frame(const analyze_args *a, const gt_mapped_scene *m, const uint8_t dims[3],
                      frame_time *ft) {
  gt_render_opts o;
  gt_render_result rr;
  char err[1024];
  array_opts(a, dims, GT_NODE_RAM_DEFAULT, &o);
  o.timing = GT_TIMING_68000;
  o.sim_baud = (uint32_t)a->baud;
  int rc = gt_render_mapped(m, a->scene, &o, &rr, err, sizeof err);
  if (rc == GT_OK && !(rr.has_clock && rr.clock.timed && rr.clock.hz)) {
    snprintf(err, sizeof err, "the in-process array kept no clock");
    gt_render_result_free(&rr);
    rc = GT_EFAIL;
  }
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: timing %ux%u%s%.0u: %s\n", dims[0], dims[1], a->cubic ? "x" : "",
            a->cubic ? dims[2] : 0, err);
    return gt_exit_status(rc);
  }
  memset(ft, 0, sizeof *ft);
  ft->setup = rr.clock_setup_end;
  ft->trace = rr.clock_frame_end - rr.clock_setup_end;
  ft->readback = rr.clock_readback_end - rr.clock_frame_end;
  ft->frame = rr.clock_readback_end;
  for (unsigned id = 0; id < rr.nodes; id++)
    if (rr.node_time_frame[id].busy > ft->busiest_busy)
      ft->busiest_busy = rr.node_time_frame[id].busy;
  ft->t_p = rr.t_p;
  ft->hz = rr.clock.hz;
  gt_render_result_free(&rr);
  return GT_EXIT_OK;
}

/* --timing: the 1x1 array's T_P and frame, what the speed-ups divide. */
typedef struct {
  uint64_t t_p;
  frame_time ft;
} uniprocessor;

static double ratio(uint64_t num, uint64_t den) {
  return den ? (double)num / (double)den : 0.0;
}

/* One row of the table: the lean count for n, on stdout and as a CSV line
 * into csv; T_P into *t_p for the plot; with --timing (one non-NULL) the
 * frame's time into *trace_out and the speed-ups over one. */
static int count_row(const analyze_args *a, const gt_mapped_scene *m, unsigned n,
                     const uniprocessor *one, FILE *csv, double *nprocs_out, double *t_p,
                     double *trace_out) {
  uint8_t dims[3] = {(uint8_t)n, (uint8_t)n, (uint8_t)(a->cubic ? n : 1)};
  double nprocs = (double)dims[0] * dims[1] * dims[2];
  gt_count_result cr;
  frame_time ft;
  int rc;
  memset(&ft, 0, sizeof ft);
  if (gt_count_passes(m, dims, a->max_depth, &cr) != GT_OK) {
    fprintf(stderr, "gridtrace: out of memory counting %g nodes\n", nprocs);
    return GT_EXIT_MEMORY;
  }
  if (one && n == 1) {
    ft = one->ft; /* run already, for the speed-ups */
  } else if (one && (rc = time_frame(a, m, dims, &ft)) != GT_EXIT_OK) {
    gt_count_free(&cr);
    return rc;
  }
  unsigned busiest = 0;
  for (unsigned id = 0; id < cr.nodes; id++)
    if (cr.ray_passes[id] + cr.return_passes[id] >
        cr.ray_passes[busiest] + cr.return_passes[busiest])
      busiest = id;
  double tp3 = gt_table3_tp(a->cubic, nprocs, (double)cr.rays, a->d), lo, hi;
  gt_table3_tr(a->cubic, nprocs, &lo, &hi);
  fprintf(csv, "%s,%u,%.0f,%llu,%llu,%llu,%.3f,%.3f,%.3f,%llu,%u", a->topology, n, nprocs,
          (unsigned long long)cr.rays, (unsigned long long)cr.t_p, (unsigned long long)cr.t_r, tp3,
          lo, hi, (unsigned long long)cr.total_passes, busiest);
  printf("%-7s %4u %7.0f %9llu %10llu %6llu %12.1f %6.1f..%-6.1f", a->topology, n, nprocs,
         (unsigned long long)cr.rays, (unsigned long long)cr.t_p, (unsigned long long)cr.t_r, tp3,
         lo, hi);
  if (one) {
    double hz = ft.hz, tp_up = ratio(one->t_p, cr.t_p), trace_up = ratio(one->ft.trace, ft.trace),
           frame_up = ratio(one->ft.frame, ft.frame);
    fprintf(csv, ",%.3f,%llu,%llu,%llu,%llu,%llu,%llu,%.3f,%.3f,%.3f,%.3f", tp_up,
            (unsigned long long)ft.t_p, (unsigned long long)ft.setup, (unsigned long long)ft.trace,
            (unsigned long long)ft.readback, (unsigned long long)ft.frame,
            (unsigned long long)ft.busiest_busy, ft.trace / hz, ft.frame / hz, trace_up, frame_up);
    printf(" %10.2f %10.1f %8.2f %10.1f %8.2f", tp_up, ft.trace / hz, trace_up, ft.frame / hz,
           frame_up);
    *trace_out = (double)ft.trace;
  }
  fputc('\n', csv);
  putchar('\n');
  *nprocs_out = nprocs;
  *t_p = (double)cr.t_p;
  rc = a->verify ? verify_counts(a, m, dims, n, &cr) : GT_EXIT_OK;
  gt_count_free(&cr);
  return rc;
}

/* The CSV text into path, through a temporary file. */
static int write_csv(const char *path, const char *text, size_t len) {
  char tmp[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "w");
  if (!f || fwrite(text, 1, len, f) != len || fclose(f) != 0 || rename(tmp, path)) {
    fprintf(stderr, "gridtrace: %s: cannot write: %s\n", path, strerror(errno));
    unlink(tmp);
    return GT_EXIT_FAIL;
  }
  return GT_EXIT_OK;
}

/* --timing: the 1x1 array, whose T_P and frame time the speed-ups of
 * every row divide; said on stdout when 1 is not one of the rows. */
static int time_uniprocessor(const analyze_args *a, const gt_mapped_scene *m, uniprocessor *one) {
  static const uint8_t dims[3] = {1, 1, 1};
  gt_count_result cr;
  if (gt_count_passes(m, dims, a->max_depth, &cr) != GT_OK) {
    fprintf(stderr, "gridtrace: out of memory counting 1 node\n");
    return GT_EXIT_MEMORY;
  }
  one->t_p = cr.t_p;
  gt_count_free(&cr);
  int rc = time_frame(a, m, dims, &one->ft);
  if (rc != GT_EXIT_OK)
    return rc;
  int listed = 0;
  for (unsigned k = 0; k < a->nn; k++)
    listed |= a->ns[k] == 1;
  if (!listed)
    printf("1x1 (for the speed-ups): T_P %llu, T trace %.1f s, T frame %.1f s\n",
           (unsigned long long)one->t_p, one->ft.trace / (double)one->ft.hz,
           one->ft.frame / (double)one->ft.hz);
  return GT_EXIT_OK;
}

int gt_cmd_analyze(int argc, char **argv) {
  analyze_args a;
  int rc = parse_analyze_args(argc, argv, &a);
  if (rc != GT_CLI_RUN)
    return rc;
  { /* before the counting, which can take minutes */
    const char *paths[] = {a.csv, a.plot};
    static const char *const names[] = {"--csv", "--plot"};
    char err[1024];
    if ((rc = gt_output_probe_all(paths, names, 2, err, sizeof err)) != GT_OK) {
      fprintf(stderr, "gridtrace: %s\n", err);
      return gt_exit_status(rc);
    }
  }
  gt_mapped_scene m;
  gt_nff_scene nff;
  if ((rc = load_analysis_scene(&a, &m, &nff)) != GT_EXIT_OK)
    return rc;
  uniprocessor one;
  if (a.timed && (rc = time_uniprocessor(&a, &m, &one)) != GT_EXIT_OK) {
    gt_map_free(&m);
    gt_nff_free(&nff);
    return rc;
  }
  /* results kept for the CSV and the plot */
  double xs[MAX_NS], tps[MAX_NS], traces[MAX_NS];
  char *csvtext = NULL;
  size_t csvlen = 0;
  FILE *mem = open_memstream(&csvtext, &csvlen);
  if (!mem) {
    gt_map_free(&m);
    gt_nff_free(&nff);
    fprintf(stderr, "gridtrace: out of memory\n");
    return GT_EXIT_MEMORY;
  }
  fprintf(mem, "topology,n,N,rays,t_p,t_r,t_p_table3,t_r_table3_lo,t_r_table3_hi,total_passes,"
               "busiest_node");
  /* --timing appends its columns: the old ones keep their places */
  if (a.timed)
    fprintf(mem, ",t_p_speedup,array_t_p,setup_cycles,trace_cycles,readback_cycles,frame_cycles,"
                 "busiest_busy_cycles,trace_seconds,frame_seconds,trace_speedup,frame_speedup");
  fputc('\n', mem);
  printf("%-7s %4s %7s %9s %10s %6s %12s %14s", "topology", "n", "N", "rays", "T_P", "T_R",
         "T_P Table3", "T_R Table3");
  if (a.timed)
    printf(" %10s %10s %8s %10s %8s", "T_P(1)/T_P", "T trace s", "T(1)/T", "T frame s", "T(1)/T");
  putchar('\n');
  for (unsigned k = 0; k < a.nn && rc == GT_EXIT_OK; k++)
    rc = count_row(&a, &m, a.ns[k], a.timed ? &one : NULL, mem, &xs[k], &tps[k], &traces[k]);
  fclose(mem);
  if (rc == GT_EXIT_OK && a.csv)
    rc = write_csv(a.csv, csvtext, csvlen);
  if (rc == GT_EXIT_OK && a.plot) {
    char err[1024];
    /* the clock's points in T_P's units: T(NxN) / T(1x1) x T_P(1), so both
     * start together at N = 1 */
    for (unsigned k = 0; a.timed && k < a.nn; k++)
      traces[k] = traces[k] / (double)one.ft.trace * (double)one.t_p;
    int prc = gt_analyze_plot(a.plot, a.cubic, xs, tps, a.timed ? traces : NULL, a.nn,
                              (double)a.w * a.h, a.d, a.scene, err, sizeof err);
    if (prc != GT_OK) {
      fprintf(stderr, "gridtrace: %s\n", err);
      unlink(a.csv ? a.csv : "");
      rc = gt_exit_status(prc);
    }
  }
  free(csvtext);
  gt_map_free(&m);
  gt_nff_free(&nff);
  return rc;
}

/* ---------------- Figure 2 ---------------- */

#include "gt_plot.h"

#define CURVE_POINTS 120

int gt_analyze_plot(const char *path, int cubic, const double *n_procs, const double *t_p,
                    const double *t_time, unsigned count, double rays, double d, const char *scene,
                    char *err, size_t errcap) {
  /* T_P relative to a uniprocessor (whose T_P is R), as in the paper */
  double nmax = 1;
  for (unsigned k = 0; k < count; k++)
    if (n_procs[k] > nmax)
      nmax = n_procs[k];
  nmax *= 2;
  double cx[CURVE_POINTS], sq[CURVE_POINTS], cu[CURVE_POINTS], px[64], py[64], ty[64];
  for (unsigned i = 0; i < CURVE_POINTS; i++) {
    cx[i] = pow(nmax, (double)i / (CURVE_POINTS - 1));
    sq[i] = gt_table3_tp(0, cx[i], 1.0, d);
    cu[i] = gt_table3_tp(1, cx[i], 1.0, d);
  }
  for (unsigned k = 0; k < count && k < 64; k++) {
    px[k] = n_procs[k];
    py[k] = t_p[k] / rays;
    ty[k] = t_time ? t_time[k] / rays : 0;
  }
  char label[160], title[200];
  snprintf(label, sizeof label, "simulated %s array, %s scene", cubic ? "cubic" : "square", scene);
  snprintf(title, sizeof title, "T_P against N, eye distance %g, R = %.0f rays", d, rays);
  gt_series s[4];
  unsigned ns = 0;
  memset(s, 0, sizeof s);
  s[ns].label = "square, Table III";
  s[ns].x = cx;
  s[ns].y = sq;
  s[ns].n = CURVE_POINTS;
  s[ns].rgb = 0x1f77b4;
  s[ns].is_line = 1;
  ns++;
  if (d == 1) { /* the paper gives the cubic formula for d = 1 only */
    s[ns].label = "cubic, Table III";
    s[ns].x = cx;
    s[ns].y = cu;
    s[ns].n = CURVE_POINTS;
    s[ns].rgb = 0xd62728;
    s[ns].is_line = 1;
    ns++;
  }
  s[ns].label = label;
  s[ns].x = px;
  s[ns].y = py;
  s[ns].n = count < 64 ? count : 64;
  s[ns].rgb = cubic ? 0xd62728 : 0x1f77b4;
  s[ns].marker = cubic ? GT_MARK_SQUARE : GT_MARK_CIRCLE;
  ns++;
  if (t_time) {
    s[ns].label = "trace time on the clock, T(1x1) drawn at T_P(1)";
    s[ns].x = px;
    s[ns].y = ty;
    s[ns].n = count < 64 ? count : 64;
    s[ns].rgb = 0x2ca02c;
    s[ns].marker = GT_MARK_TRIANGLE;
    ns++;
  }
  gt_figure f;
  memset(&f, 0, sizeof f);
  f.title = title;
  f.xlabel = "N, processors";
  f.ylabel = "T_P / R (uniprocessor = 1)";
  f.logx = f.logy = 1;
  f.series = s;
  f.nseries = ns;
  gt_canvas c;
  int rc = gt_canvas_init(&c, 800, 600, 0xFFFFFF);
  if (rc != GT_OK) {
    snprintf(err, errcap, "%s: out of memory for the plot", path);
    return rc;
  }
  rc = gt_plot_figure(&c, &f);
  if (rc == GT_OK) {
    rc = gt_canvas_write_png(&c, path, err, errcap);
  } else {
    snprintf(err, errcap, "%s: cannot draw the plot", path);
    /* the numbers are the count's, not the user's: not invalid input */
    rc = GT_EFAIL;
  }
  gt_canvas_free(&c);
  return rc;
}
