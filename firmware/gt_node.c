/*
 * gt_node.c - the node program.
 *
 * Initiation/termination process: on START clear the pixels and send a
 * ray packet for every pixel this node owns (paced: one whenever the
 * node's own queue has room); on PIXELS_REQ send the pixel sums home.
 * Ray-processing process: take any packet from a neighbour or from self;
 * a return packet goes on toward its home node or is added into its
 * pixel; a ray packet is checked against the surfaces stored here.
 *
 * A packet is only taken when every packet it produces has room where it
 * must go (checked before anything is committed), so a node never holds a
 * packet while waiting: the basis of the deadlock-freedom argument in
 * docs/architecture.md. Frame end is detected by the host from the
 * emitted/consumed counters (four-counter method, same document).
 */
#include "gt_node.h"
#include "gt_geom.h"
#include "gt_hostmsg.h"
#include "gt_kernel.h"
#include "gt_mailbox.h"
#include "gt_octree.h"
#include "gt_pack.h"
#include "gt_rle.h"
#include "gt_route.h"
#include "gt_sample.h"
#include "gt_shade.h"
#include "gt_sort.h"
#include <string.h> /* memmove: queue places move in bulk (the 68000's moves longs) */

#define SELF GT_ROUTE_HERE /* source/destination index of the node itself */
/* A step tries at most this many packets of each input whose outputs are
 * full; the scan of that input resumes after them next step, so every
 * packet is retried in turn without a step recomputing a whole mailbox. */
#define MAX_FAILED_TRIES 4u
/* The initiation process starts a new primary ray only while the node's
 * own queue holds fewer packets than this: rays already in flight come
 * first (source throttling keeps mailboxes from filling needlessly). */
#define SELFQ_LOW_WATER 4u

/* Add v to the node's work counter field (gt_node_work). The counters are
 * the simulator's clock and the cycle-exact fit's (sim/gt_timing.c,
 * bench/m68k/fit_costs.py); a build without them (GT_OPT_WORK_COUNTERS 0:
 * the byte-stream 68000 image, where nothing reads them) spends neither
 * the code nor the cycles. */
#if GT_OPT_WORK_COUNTERS
#define WORK_ADD(n, field, v) ((n)->work.field += (uint32_t)(v))
#else
/* n and v named, not evaluated: no warning for what only counts */
#define WORK_ADD(n, field, v) ((void)(n), (void)sizeof(v))
#endif

/* A flat triangle as the fixed build stores it: 32 bytes, at the top of
 * the arena, in an array (no pointers, no table entry). It is unpacked into
 * a gt_surface, whose vertices point back into the record, to be tested.
 * The reference build stores every surface as a general record. */
#define PACK_TRIANGLES (!GT_REFERENCE)
typedef struct {
  uint16_t id_lo;
  uint8_t id_hi, material;
  gt_dirc normal[3];
  gt_coord verts[3][3];
  int32_t offset;
} packed_tri;
typedef char packed_tri_is_32_bytes[sizeof(packed_tri) == 32 || GT_REFERENCE ? 1 : -1];

/* IDENTIFY's flags: the optional features (gt_opt.h) this image was built
 * without, so the host can refuse a scene that needs one before set-up. */
#define GT_IDENTIFY_LACKS                                                                          \
  ((GT_OPT_OCTREE ? 0u : GT_IDENTIFY_FLAG_NO_OCTREE) |                                             \
   (GT_OPT_CONES ? 0u : GT_IDENTIFY_FLAG_NO_CONES) |                                               \
   (GT_OPT_SMOOTH ? 0u : GT_IDENTIFY_FLAG_NO_SMOOTH) |                                             \
   (SAMPLES_ON ? 0u : GT_IDENTIFY_FLAG_NO_SAMPLES) | (DOF_ON ? 0u : GT_IDENTIFY_FLAG_NO_DOF) |     \
   (FOG_ON ? 0u : GT_IDENTIFY_FLAG_NO_FOG) | (DIST_ON ? 0u : GT_IDENTIFY_FLAG_NO_DISTRIBUTED) |    \
   (MOTION_ON ? 0u : GT_IDENTIFY_FLAG_NO_MOTION))
/* Sampling (GT_OPT_SAMPLES) sums integers: the fixed build only. */
#define SAMPLES_ON (GT_OPT_SAMPLES && !GT_REFERENCE)
/* The lens (GT_OPT_DOF) is the fixed build's gt_eye_ray_at: the fixed build only. */
#define DOF_ON (GT_OPT_DOF && !GT_REFERENCE)
/* Fog (GT_OPT_FOG) is integer shading: the fixed build only. */
#define FOG_ON (GT_OPT_FOG && !GT_REFERENCE)
/* Area lights, gloss, translucency (GT_OPT_DISTRIBUTED): the fixed build only. */
#define DIST_ON (GT_OPT_DISTRIBUTED && !GT_REFERENCE)
/* Motion blur (GT_OPT_MOTION): both builds. */
#define MOTION_ON GT_OPT_MOTION

/* Mailbox classes (docs/architecture.md, "Deadlock freedom"). */
enum { CLS_RETURN = 0, CLS_SETUP = 1, CLS_TO_ORIGIN = 2, CLS_TRACED = 3 };

/* Arena allocations are aligned for the widest field they hold: doubles
 * in the reference build, pointers otherwise (4 bytes on the 68000). */
#if GT_REFERENCE
#define ARENA_ALIGN 8u
#else
#define ARENA_ALIGN ((uint32_t)sizeof(void *) > 4u ? (uint32_t)sizeof(void *) : 4u)
#endif

typedef struct {
  uint8_t is_ret;
  uint8_t in_res;
  uint16_t cls;
  uint32_t chain;
  union {
    gt_ray ray;
    gt_ret ret;
  } u;
} selfq_entry;

/* One packet a step will produce. */
typedef struct {
  int8_t dest; /* link, or SELF */
  uint8_t is_ret;
  uint16_t cls;
  union {
    gt_ray ray;
    gt_ret ret;
  } u;
} out_packet;

/* What a ray's plan counts once it is sent (commit_ray). */
typedef struct {
  uint8_t end;     /* GT_CTR_END_* where the ray ends here, else GT_CTR_COUNT */
  uint8_t primary; /* it is an eye ray (for GT_CTR_EYE_HIT) */
  uint32_t tests, cells, created;
} ray_plan;

/* "Waiting for room" (docs/architecture.md): a packet whose plan found an
 * output full keeps what its plan needs (each output's destination and
 * class) and is tried again only once every one of them has room: the
 * check plan_fits makes, on the mailboxes' accounting alone. So a blocked
 * ray is planned twice at most, not again at every change in the array.
 * The waiting packets' plans repeat (rays of one kind leaving one place),
 * so a plan is kept once, in a small table, and each place of an input
 * holds the number of its plan (one byte, in the input's order): a plan
 * is checked once for all the packets that wait with it, and is not
 * checked again until room comes free at the output where it found none.
 * Table and places lie in the memory the scene left at SETUP_END (so they
 * cost the scene nothing); packets past the places, or whose plan finds
 * the table full, are tried again after any change, as without them. A
 * plan with more outputs keeps the first ones and the one that was full
 * (WAIT_MORE): any of a plan's outputs, in order, need room for the whole
 * to fit, so the shorter plan still says when not to try. */
#define WAIT_OUTS 9u
#define WAIT_MORE 0x80u /* in nout: the plan has more outputs than kept */
/* Plans kept at once, at most: the table takes (nplans + 1) entries of
 * what the scene left, up to a quarter of it; a place without a plan
 * (untried) holds nplans, the entry after them. SPD balls-4 at 512x512 on
 * 10x10 needs more than 64 at once: with 64 the table was full and the
 * packets it could not take were planned again at every change (blocked
 * tries 1.4 -> 6.8 million, its projected frame 6 times longer). */
#define WAIT_PLANS 254u
#define NO_ENTRY 0xFFu /* above any plan's number */
typedef struct {
  /* the room_epoch of the output where it found no room at its last
   * check, and its value then: looking along a queue compares the two */
  const uint32_t *watch;
  uint32_t seen;
  uint16_t refs; /* places waiting with it; 0: a free entry */
  uint8_t fail;  /* the output that had no room at its last check */
  /* the plan, the bytes that say which it is (wait_record compares them) */
  uint8_t nout;              /* outputs kept (| WAIT_MORE) */
  uint8_t last_at;           /* the last output's place in the whole plan */
  uint8_t out[WAIT_OUTS][2]; /* per output of the plan: dest (a link, SELF), class */
} wait_plan;
/* on the 68000 a power of two, so that a place's plan is found with a shift */
typedef char wait_plan_is_32_bytes[sizeof(wait_plan) == 32 || UINTPTR_MAX != 0xFFFFFFFFu ? 1 : -1];

#if GT_REFERENCE
typedef double pixel_sum;
#else
typedef uint32_t pixel_sum;
#endif

struct gt_node {
  gt_port *port;
  uint8_t *arena;
  uint32_t arena_cap, arena_used, arena_needed, arena_peak;
  uint32_t arena_config_mark; /* arena_used after CONFIG: surfaces start here */
  uint8_t overflow, configured, started, indexed, badlink, error_link, internal_error;
  int32_t last_error;

  uint16_t id;
  uint8_t cell[3], dims[3];
  gt_pos own_box[6];     /* the volume's faces, lower then upper (gt_cell_exit_box) */
  uint16_t img_w, img_h; /* the bound of a packet's pixel fields: subpixels when sampled */
  uint16_t pic_w, pic_h; /* the picture (CONFIG's width and height) */
  uint16_t tile_x0, tile_x1, tile_y0, tile_y1;
  uint8_t nclasses;
  uint32_t mailbox_bytes;
  uint32_t throttle_room; /* half a link mailbox's shared room */
  gt_scene_params sp;
  gt_material *materials;
  uint16_t nmaterials;
  gt_light *lights; /* CONFIG's nlights, in the arena */
  gt_camera camera;
  uint8_t has_camera;

  uint32_t surf_first; /* offset of the first stored surface: the records
                          (surface, then its vertices) lie back to back */
  gt_surface **table;  /* the general records, in the order stored */
  uint16_t *zkey;      /* scan order: lowest z of order[k], ascending */
  uint16_t *order;     /* scan order: surface indices (no octree only) */
  uint32_t nsurf;      /* surfaces stored: ngen general, then the triangles */
  uint32_t ngen;
  uint32_t arena_top; /* packed triangles fill [arena_top, arena_cap) */
  uint32_t need_top;  /* bytes the triangles need (also past an overflow) */

  uint8_t accel_none;  /* CONFIG: test every surface (no octree) */
  uint8_t oct_ok;      /* the octree was built */
  uint16_t oct_mark;   /* this ray's mark in oct_marks */
  uint16_t *oct_marks; /* per surface: the last ray that tested it */
  gt_octree oct;

  pixel_sum (*pixels)[3];
  /* npixels: the eye rays to shoot (tile pixels x samples); nbuf: the
   * pixels in the buffer (the tile, and its apron when sampled) */
  uint32_t npixels, next_pixel, nbuf;
  uint32_t pix_mark; /* arena_used before the pixel buffer */
  /* SAMPLING (docs/sampling.md): samples a side (0: one ray through each
   * pixel centre), sampler, filter radius, the 1-D weight table, and the
   * buffer's rectangle in SUMS coordinates: the tile grown by the radius */
  uint8_t sampler, srad; /* samples a side: sp.sk */
  int16_t *stab;
  uint16_t ax0, ay0, aw, ah;

  gt_mailbox_acct selfq_acct;
  uint8_t selfq_res[GT_MB_MAX_CLASSES]; /* its reserved slots per class (the accounting keeps a
                                           pointer) */
  selfq_entry *selfq;
  /* entry i (0 = the oldest) is selfq[selfq_order[i]]: taking one moves
   * the 2-byte numbers of the younger ones up a place, not the entries;
   * selfq_order[selfq_count..] are the free entries */
  uint16_t *selfq_order;
  uint32_t selfq_cap, selfq_count;

  uint8_t discard_input; /* after RESET, until CONFIG: packets of an old frame */
  uint8_t readback;      /* PIXELS_REQ in progress: next segment at readback_y, _x */
  uint16_t readback_y, readback_x;
  uint32_t host_rejects; /* host messages answered with ERROR */
  uint8_t inputs;        /* the inputs that exist: the port's links, and SELF */
#if GT_HOST_FAST
  /* the host walks a list of them (a corner node has 3 of 7; the 68000
   * skips the others, in less code); rr is an index into it */
  uint8_t ninputs, input_list[GT_LINKS + 1];
#endif
  uint8_t rr; /* round-robin start among inputs */
  /* per input: its packets before 'settled' were looked at since room
   * last came free and cannot move until it comes free again (at the
   * output a record waits for; anywhere for a packet without a record) */
  uint32_t settled[GT_LINKS + 1];
  uint8_t *wait[GT_LINKS + 1];       /* per input, per place: its plan, or nplans (none) */
  uint32_t wait_cap[GT_LINKS + 1];   /* places that can hold a plan */
  uint32_t wait_known[GT_LINKS + 1]; /* places whose entry is set */
  wait_plan *plans;                  /* the waiting packets' plans */
  uint8_t nplans;                    /* entries of the table */
  uint8_t plan_ready;                /* n->outs hold the plan of the packet just tried */
  uint8_t fail_out;                  /* the output of that plan that found no room */
  /* per output (link, SELF): how many times room came free there, so a
   * plan refused at an output is not checked until that count moves */
  uint32_t room_epoch[GT_LINKS + 1];
  uint32_t never_free; /* 0: what the entry after the plans watches (it never passes) */
  uint8_t self_shrank; /* a packet left the node's own queue */

  uint32_t emitted, consumed, generated;
  uint32_t ctr[GT_CTR_COUNT];
#if GT_OPT_WORK_COUNTERS
  gt_node_work work;
#endif

  out_packet outs[GT_SHADE_MAX_RAYS + 2];
  unsigned nout;
  gt_coord scratch_verts[GT_POLY_MAX_VERTS][3];
  uint8_t txbuf[GT_PORT_HOST_TX_MAX]; /* the answer being sent */
};
/* The longest answer (a PIXELS segment) fits the port's send buffer. */
typedef char host_answers_fit_txbuf[GT_HM_PIXELS_MAX_BYTES <= GT_PORT_HOST_TX_MAX &&
                                            GT_HM_SUMS_MAX_BYTES <= GT_PORT_HOST_TX_MAX
                                        ? 1
                                        : -1];

/* ---------------- small helpers ---------------- */

/* Entry i of the node's own queue (0 = the oldest). */
static selfq_entry *selfq_at(const gt_node *n, uint32_t i) {
  return &n->selfq[n->selfq_order[i]];
}

static void *node_memset(void *d, int c, uint32_t n) {
  uint8_t *p = d;
  while (n--)
    *p++ = (uint8_t)c;
  return d;
}
static void node_memcpy(void *d, const void *s, uint32_t n) {
  uint8_t *dp = d;
  const uint8_t *sp = s;
  while (n--)
    *dp++ = *sp++;
}

/* Bump allocation from the arena, 4-byte aligned. On exhaustion the node
 * keeps counting what it would have needed, so the host can say how many
 * bytes the node's share of the scene takes. */
static void *arena_alloc(gt_node *n, uint32_t bytes) {
  uint32_t start = (n->arena_used + ARENA_ALIGN - 1u) & ~(ARENA_ALIGN - 1u);
  uint32_t need = start + bytes;
  if (need > n->arena_top || n->overflow) {
    if (!n->overflow)
      n->arena_needed = n->arena_used;
    n->overflow = 1;
    n->arena_needed = ((n->arena_needed + ARENA_ALIGN - 1u) & ~(ARENA_ALIGN - 1u)) + bytes;
    return 0;
  }
  n->arena_used = need;
  n->arena_needed = need;
  if (need + (n->arena_cap - n->arena_top) > n->arena_peak)
    n->arena_peak = need + (n->arena_cap - n->arena_top);
  return n->arena + start;
}

/* An optional allocation (octree marks, the scan order): NULL if it does
 * not fit, without counting it in the node's need. */
static void *arena_try(gt_node *n, uint32_t bytes) {
  uint32_t start = (n->arena_used + ARENA_ALIGN - 1u) & ~(ARENA_ALIGN - 1u);
  if (n->overflow || start > n->arena_top || bytes > n->arena_top - start)
    return 0;
  return arena_alloc(n, bytes);
}

#if PACK_TRIANGLES
/* A packed triangle from the top of the arena (counted on overflow too). */
static packed_tri *tri_alloc(gt_node *n) {
  n->need_top += (uint32_t)sizeof(packed_tri);
  if (n->overflow || n->arena_top - n->arena_used < sizeof(packed_tri)) {
    if (!n->overflow)
      n->arena_needed = n->arena_used;
    n->overflow = 1;
    return 0;
  }
  n->arena_top -= (uint32_t)sizeof(packed_tri);
  if (n->arena_used + (n->arena_cap - n->arena_top) > n->arena_peak)
    n->arena_peak = n->arena_used + (n->arena_cap - n->arena_top);
  return (packed_tri *)(void *)(n->arena + n->arena_top);
}
#endif

/* Surface i: general records first (through the table), then the packed
 * triangles, unpacked into buf. */
static const gt_surface *surf_at(const gt_node *n, uint32_t i, gt_surface *buf) {
  if (i < n->ngen)
    return n->table[i];
#if PACK_TRIANGLES
  const packed_tri *t =
      (const packed_tri *)(const void *)(n->arena + n->arena_cap) - 1 - (i - n->ngen);
  buf->kind = GT_SURF_POLYGON;
  buf->material = t->material;
  buf->nverts = 3;
  buf->flags = 0;
  buf->id = t->id_lo | (uint32_t)t->id_hi << 16;
  for (int a = 0; a < 3; a++)
    buf->normal[a] = t->normal[a];
  buf->offset = t->offset;
  buf->verts = (gt_coord(*)[3])(void *)t->verts;
  gt_polygon_axes(buf);
  return buf;
#else
  (void)buf;
  return 0;
#endif
}

/* Work counters of a surface-box overlap test (each test's cost grows
 * with a polygon's fan triangles). */
static void count_box_test(gt_node *n, const gt_surface *s) {
  WORK_ADD(n, box_tests, 1);
  if (s->kind == GT_SURF_POLYGON) {
    WORK_ADD(n, box_polys, 1);
    WORK_ADD(n, box_tris, s->nverts - 2u);
  }
}

#if GT_OPT_OCTREE
/* The octree build asks for a surface once per overlap test. */
static const gt_surface *oct_get(void *ctx, uint32_t i, gt_surface *buf) {
  const gt_surface *s = surf_at((const gt_node *)ctx, i, buf);
  count_box_test((gt_node *)ctx, s);
  return s;
}
#endif

/* every mailbox's accounting has room for the classes of the deepest rays */
typedef char classes_fit_mailbox[CLS_TRACED + 8u * GT_MAX_DEPTH + 8u == GT_MB_MAX_CLASSES ? 1 : -1];

unsigned gt_node_class_count(unsigned max_depth) {
  return CLS_TRACED + 8u * max_depth + 8u;
}

static unsigned octant(const gt_ray *r) {
  return (r->dir[0] < 0 ? 1u : 0u) | (r->dir[1] < 0 ? 2u : 0u) | (r->dir[2] < 0 ? 4u : 0u);
}

static unsigned ray_class(const gt_node *n, const gt_ray *r) {
  if (r->route == GT_ROUTE_TO_ORIGIN)
    return CLS_TO_ORIGIN;
  if (r->kind == GT_RAY_SHADOW)
    return CLS_TRACED + 8u * n->sp.max_depth + octant(r);
  return CLS_TRACED + 8u * (r->depth - 1u) + octant(r);
}

/* ---------------- output planning ---------------- */

static void plan_ray(gt_node *n, int dest, const gt_ray *r) {
  out_packet *o = &n->outs[n->nout++];
  o->dest = (int8_t)dest;
  o->is_ret = 0;
  o->u.ray = *r;
  o->cls = (uint16_t)ray_class(n, r);
}

/* The next hop of a return packet from this node (SELF at its home).
 * Its home is the node whose tile holds its pixel (gt_route_pixel_home: x
 * and y by the pixel, z = 0), reached x first, then y, then z
 * (gt_route_toward). The tiles are ordered along each axis, so the home's
 * x is below this node's exactly when the pixel is left of this node's
 * column's tile (tile_x0 is the first pixel whose home is at x or past it)
 * and above it exactly when the pixel is at or past tile_x1: the same hop
 * by comparisons, without the two divisions per hop (on the 68000 about
 * 2,400 of a return hop's 15,000 cycles). A sampled return carries its
 * subpixel, k per pixel on each axis: floor(p / k) < T exactly when
 * p < T k. */
static int return_hop(const gt_node *n, const gt_ret *t) {
  unsigned k = 1;
#if SAMPLES_ON
  if (n->sp.sk)
    k = n->sp.sk;
#endif
  unsigned px = t->px, py = t->py;
  if (px < n->tile_x0 * k)
    return gt_route_link(0, 0);
  if (px >= n->tile_x1 * k)
    return gt_route_link(0, 1);
  if (py < n->tile_y0 * k)
    return gt_route_link(1, 0);
  if (py >= n->tile_y1 * k)
    return gt_route_link(1, 1);
  return n->cell[2] ? gt_route_link(2, 0) : SELF;
}

#if SAMPLES_ON
/* A sampled return at its home: its light into every pixel of the
 * filter's footprint around its pixel, weighted by the table entry of its
 * subpixel (Cook's prenormalised table), in the tile and its apron (past
 * the image's edges too: the host reflects those back in). Integer sums,
 * so the order returns arrive in changes nothing. */
static void absorb_sample(gt_node *n, const gt_ret *t) {
  unsigned k = n->sp.sk, r = n->srad, taps = 2u * r + 1u;
  unsigned px = t->px / k, py = t->py / k;
  const int16_t *wx = n->stab + (t->px - px * k) * taps, *wy = n->stab + (t->py - py * k) * taps;
  /* footprint pixel (a, b) is apron pixel (px - tile_x0 + a, py - tile_y0 + b) */
  pixel_sum(*row)[3] = n->pixels + (uint16_t)(py - n->tile_y0) * n->aw + (px - n->tile_x0);
  for (unsigned b = 0; b < taps; b++, row += n->aw)
    for (unsigned a = 0; a < taps; a++) {
      int32_t w = (int32_t)wx[a] * wy[b];
      for (int c = 0; c < 3; c++)
        row[a][c] += (uint32_t)gt_sample_term(w, t->value[c]);
    }
}
#endif

static void plan_return(gt_node *n, const gt_ret *t) {
  out_packet *o = &n->outs[n->nout++];
  o->dest = (int8_t)return_hop(n, t);
  o->is_ret = 1;
  o->u.ret = *t;
  o->cls = CLS_RETURN;
}

/* The first of nout outputs (each a destination, link or SELF, and a
 * class) without room now, or nout if all have room: the outputs to the
 * own queue are admitted together, in order. The last output is the
 * plan's output last_at (a waiting plan that keeps only some outputs: its
 * place in the own queue counts as it will in the whole plan). */
typedef char trial_holds_a_plan[GT_SHADE_MAX_RAYS + 2 <= GT_MB_TRIAL_MAX ? 1 : -1];
static unsigned first_full(gt_node *n, const uint8_t (*out)[2], unsigned nout, unsigned last_at) {
  gt_mb_trial trial;
  trial.shared = 0;
  trial.nres = 0;
  for (unsigned i = 0; i < nout; i++) {
    unsigned d = out[i][0], cls = out[i][1];
    unsigned len = cls == CLS_RETURN ? GT_RET_BYTES : GT_RAY_BYTES;
    if (d == SELF) {
      if (n->selfq_count + (i + 1u == nout ? last_at : i) >= n->selfq_cap ||
          gt_mb_trial_admit(&n->selfq_acct, &trial, cls, len) != GT_OK)
        return i;
    } else if (!gt_port_tx_room(n->port, (int)d, cls, len)) {
      return i;
    }
  }
  return nout;
}

/* first_full's answer for one output, without its trial: room now for a
 * packet of class cls at d (a link, or the own queue with 'before' of its
 * plan's packets there ahead of it). The check of a waiting plan, which is
 * most of a congested node's: first_full's set-up cost it some 1,600
 * cycles. */
static int out_has_room(gt_node *n, unsigned d, unsigned cls, unsigned before) {
  unsigned len = cls == CLS_RETURN ? GT_RET_BYTES : GT_RAY_BYTES;
  if (d == SELF)
    return n->selfq_count + before < n->selfq_cap && gt_mb_can_admit(&n->selfq_acct, cls, len);
  return gt_port_tx_room(n->port, (int)d, cls, len);
}

/* The planned packets' destinations and classes, for first_full. */
static void plan_outputs(const gt_node *n, uint8_t (*out)[2]) {
  for (unsigned i = 0; i < n->nout; i++) {
    out[i][0] = (uint8_t)n->outs[i].dest;
    out[i][1] = (uint8_t)n->outs[i].cls;
  }
}

/* 1 if every planned packet has room now. */
static int plan_fits(gt_node *n) {
  uint8_t out[GT_SHADE_MAX_RAYS + 2][2];
  WORK_ADD(n, plan_checks, 1);
  plan_outputs(n, out);
  unsigned f = first_full(n, (const uint8_t(*)[2])out, n->nout, n->nout - 1u);
  if (f == n->nout)
    return 1;
  WORK_ADD(n, plans_blocked, 1);
  n->fail_out = (uint8_t)f;
  return 0;
}

static void count_created(gt_node *n, const out_packet *o) {
  if (o->is_ret) {
    n->ctr[GT_CTR_RETURNS]++;
    return;
  }
  static const uint8_t kind_ctr[4] = {GT_CTR_PRIMARY, GT_CTR_SHADOW, GT_CTR_REFLECTED,
                                      GT_CTR_REFRACTED};
  n->ctr[kind_ctr[o->u.ray.kind & 3]]++;
#if DIST_ON
  if (o->u.ray.kind == GT_RAY_SHADOW && n->lights[o->u.ray.light].shape != GT_LIGHT_POINT)
    n->ctr[GT_CTR_AREA_SHADOW]++;
  n->ctr[GT_CTR_LOBE_RAYS] += o->u.ray.spread;
#endif
}

/* Send every planned packet; 'created' marks which are new rays/returns
 * (counted by kind) as opposed to a packet handed on. */
static void plan_commit(gt_node *n, uint32_t chain, uint32_t created_mask) {
  for (unsigned i = 0; i < n->nout; i++) {
    const out_packet *o = &n->outs[i];
    unsigned len = o->is_ret ? GT_RET_BYTES : GT_RAY_BYTES;
    if (created_mask & (1u << i))
      count_created(n, o);
    if (o->dest == SELF) {
      selfq_entry *e = selfq_at(n, n->selfq_count++);
      WORK_ADD(n, self_packets, 1);
      gt_mb_admit(&n->selfq_acct, o->cls, len, &e->in_res);
      e->is_ret = o->is_ret;
      e->cls = o->cls;
      e->chain = chain;
      if (o->is_ret)
        e->u.ret = o->u.ret;
      else
        e->u.ray = o->u.ray;
    } else {
      uint8_t buf[GT_RAY_BYTES > GT_RET_BYTES ? GT_RAY_BYTES : GT_RET_BYTES];
      int rc = o->is_ret ? gt_pack_ret(&o->u.ret, buf) : gt_pack_ray(&o->u.ray, buf);
      if (rc > 0)
        rc = gt_port_tx(n->port, o->dest, o->cls, buf, (size_t)rc, chain);
      WORK_ADD(n, tx_packets, 1);
      if (rc < 0) { /* cannot happen: room was checked; never lose it quietly */
        n->last_error = rc;
        n->internal_error = 1;
      }
    }
    n->emitted++;
  }
}

/* ---------------- ray processing ---------------- */

static void end_chain(gt_node *n, uint32_t chain) {
  if (chain > n->ctr[GT_CTR_MAX_CHAIN])
    n->ctr[GT_CTR_MAX_CHAIN] = chain;
}

/* The search for a ray's nearest owned hit (or, for a shadow ray, any hit
 * before its light) among this node's surfaces. */
typedef struct {
  gt_volmap vol;          /* the volumes: who owns a hit point */
  const gt_surface *best; /* points at best_copy */
  gt_surface best_copy;   /* (a packed triangle's unpacked form does not last) */
  gt_tval best_t;
  gt_pos best_p[3];
  uint32_t tests, cells;
  int blocked;
  /* the farthest t a hit can have and still count: for a shadow ray its
   * light's less one; else the nearest hit's so far, and the volume's
   * exit less one (a point at or past the exit lies in the next volume:
   * face_time's crossing, gt_geom.c) where the exit leads to a neighbour
   * (past the array's border the border volume owns every point) */
  gt_tval limit;
#if MOTION_ON
  int32_t time; /* the ray's instant (gt_motion_time), -1 until a moving surface asks */
#endif
#if GT_CONE_REACH
  const gt_cone_frame *frames; /* the stored cones' frames (cone_frames), or none */
  int frames_known;            /* frames is set (at the ray's first cone) */
#endif
} hit_search;

#if GT_CONE_REACH
/* The host keeps the frame of every stored cone (gt_cone_frame: what the
 * kernel would derive from the surface at every test, two normalisations),
 * one per general record, in memory the scene left free at SETUP_END, as
 * the wait records do: at the top of it, above the records (their places
 * and sizes say where they end), until the next CONFIG. Nothing is kept in
 * the node's state (its size is the node's memory need): where the frames
 * lie follows from the layout, and they are there exactly when they fit
 * (every count and image is the same either way). */
static gt_cone_frame *cone_frames(const gt_node *n) {
  uint64_t need = (uint64_t)n->ngen * sizeof(gt_cone_frame);
  if (!n->indexed || n->overflow || !n->table || need == 0 || need > n->arena_top)
    return 0;
  uint32_t base = (n->arena_top - (uint32_t)need) & ~7u, low = n->arena_used;
  if (n->plans) {
    uint32_t end = (uint32_t)((const uint8_t *)(n->plans + n->nplans + 1u) - n->arena);
    low = end > low ? end : low;
  }
  for (unsigned k = 0; k <= GT_LINKS; k++)
    if (n->wait[k]) {
      uint32_t end = (uint32_t)((const uint8_t *)(n->wait[k] + n->wait_cap[k]) - n->arena);
      low = end > low ? end : low;
    }
  return base >= low ? (gt_cone_frame *)(void *)(n->arena + base) : 0;
}

static void keep_cone_frames(gt_node *n) {
  gt_cone_frame *f = cone_frames(n);
  if (f)
    for (uint32_t i = 0; i < n->ngen; i++)
      if (n->table[i]->kind == GT_SURF_CONE)
        gt_cone_frame_of(n->table[i], &f[i]);
}
#define SURFACE_INDEX , uint32_t idx
#define SURFACE_INDEX_OF(i) , (i)
#else
#define SURFACE_INDEX
#define SURFACE_INDEX_OF(i)
#endif

/* Test one surface: a hit counts only if its computed point lies in this
 * node's volume (exact ownership); equal distances go to the lower id.
 * For a shadow ray any real hit before the light blocks it. */
static void try_surface(gt_node *n, const gt_ray *r, const gt_surface *s, int shadow,
                        gt_tval tlight, hit_search *h SURFACE_INDEX) {
  gt_tval t = 0; /* a polygon's kernel sets it once the fan test runs (gt_geom.h) */
  gt_pos p[3];
  h->tests++;
  if (s->kind == GT_SURF_SPHERE) {
    WORK_ADD(n, tests_sphere, 1);
  } else if (s->kind == GT_SURF_POLYGON) {
    WORK_ADD(n, tests_polygon, 1);
    WORK_ADD(n, poly_verts, s->nverts);
  } else {
    WORK_ADD(n, tests_cone, 1);
  }
  const gt_surface *at = s; /* the surface where it is at the ray's instant */
#if MOTION_ON
  gt_surface moved;
  if (s->flags & GT_SURF_MOVING) {
    if (h->time < 0) { /* the ray's instant, from its pixel fields: every ray of the tree's */
      h->time = (int32_t)gt_motion_time(r->px, r->py, n->sp.sk ? n->sp.sk : 1u);
      WORK_ADD(n, motion_times, 1);
    }
    WORK_ADD(n, moving_tests, 1);
    WORK_ADD(n, moving_verts, s->kind == GT_SURF_POLYGON ? s->nverts : 0u);
    gt_surface_at(s, (unsigned)h->time, &moved, n->scratch_verts);
    at = &moved;
  }
#endif
#if GT_CONE_REACH
  if (s->kind == GT_SURF_CONE && !h->frames_known) { /* a ray's first cone */
    h->frames = cone_frames(n);
    h->frames_known = 1;
  }
  int hit = at == s && s->kind == GT_SURF_CONE && h->frames && idx < n->ngen
                ? gt_hit_cone_framed(r, s, &h->frames[idx], GT_T_EPS, &t)
                : gt_hit_surface_within(r, at, GT_T_EPS, h->limit, &t);
#else
  int hit = gt_hit_surface_within(r, at, GT_T_EPS, h->limit, &t);
#endif
  if (s->kind == GT_SURF_POLYGON && t != 0) {
    WORK_ADD(n, fan_tests, 1);
    WORK_ADD(n, fan_verts, s->nverts);
  }
  if (!hit)
    return;
  if (shadow) {
    if (t < tlight)
      h->blocked = 1;
    return;
  }
  if (h->best && (t > h->best_t || (t == h->best_t && s->id > h->best->id)))
    return;
  gt_point_at(r, t, p);
  if (!gt_volmap_holds(&h->vol, n->cell, p))
    return;
  h->best_copy = *s;
  h->best = &h->best_copy;
  h->best_t = t;
  h->limit = t; /* an equal t may still win, by a lower id */
  h->best_p[0] = p[0];
  h->best_p[1] = p[1];
  h->best_p[2] = p[2];
}

/* Space tracing (Kaplan): walk the octree leaves the ray's points pass
 * through inside this volume, in order of t, testing each listed surface
 * once. The leaves partition the volume and P(t) is monotone, so the t
 * at which the ray is in a leaf form an interval and the leaves are met
 * in order; every owned hit point lies in a leaf that lists its surface.
 * So once the best hit so far is nearer than the current leaf's exit, no
 * later leaf can hold a nearer (or equally near) one: the result is the
 * linear scan's, hit for hit (tested: identical images). Returns 0 if
 * the ray's entry point is not in this volume (then the caller scans). */
#if GT_OPT_OCTREE
static int search_octree(gt_node *n, const gt_ray *r, int shadow, gt_tval tlight, gt_tval texit,
                         hit_search *h) {
  gt_tval t = gt_volmap_enter(&h->vol, n->cell, r);
  gt_pos p[3];
  gt_point_at(r, t, p);
  if (!gt_volmap_holds(&h->vol, n->cell, p) || t >= texit)
    return 0;
  if (++n->oct_mark == 0) { /* wrapped: forget every mark */
    for (uint32_t i = 0; i < n->nsurf; i++)
      n->oct_marks[i] = 0;
    n->oct_mark = 1;
  }
  uint16_t mark = n->oct_mark;
  gt_oct_walk w;
  gt_oct_walk_start(&n->oct, t, p, &w);
#if GT_HOST_FAST
  /* the host keeps these in locals: a mark's store could change a leaf's
   * count for all the compiler knows (on the 68000 this costs code) */
  uint16_t *marks = n->oct_marks;
#define MARKS marks
#define LEAF_COUNT count
#else
#define MARKS n->oct_marks
#define LEAF_COUNT w.leaf->count
#endif
  do {
    const uint16_t *refs = gt_oct_refs(&n->oct, w.leaf);
#if GT_HOST_FAST
    uint32_t count = w.leaf->count;
#endif
    h->cells++;
    for (uint32_t k = 0; k < LEAF_COUNT; k++) {
      uint16_t i = refs[k];
      if (MARKS[i] == mark)
        continue;
      MARKS[i] = mark;
      gt_surface buf;
      try_surface(n, r, surf_at(n, i, &buf), shadow, tlight, h SURFACE_INDEX_OF(i));
      if (h->blocked)
        return 1;
    }
  } while (gt_oct_walk_next(&n->oct, r, texit, shadow ? tlight : h->best ? h->best_t : texit, &w));
#undef MARKS
#undef LEAF_COUNT
  return 1;
}
#else
/* Built without the octree (GT_OPT_OCTREE): every ray takes the scan. */
static int search_octree(gt_node *n, const gt_ray *r, int shadow, gt_tval tlight, gt_tval texit,
                         hit_search *h) {
  (void)n;
  (void)r;
  (void)shadow;
  (void)tlight;
  (void)texit;
  (void)h;
  return 0;
}
#endif

#if FOG_ON
/* The fog's light a segment saw, into the return that goes home with it
 * (the ambient return at a hit, the background at an escape: both set
 * their values, 0 where they have none). */
static void add_fog(gt_ret *ret, const gt_rlight fog[3]) {
  for (int c = 0; c < 3; c++)
    ret->value[c] = (gt_rlight)(ret->value[c] + fog[c]);
}
#endif

/* Plan what a ray at this node becomes. Sets *end_counter to the GT_CTR_END_*
 * to count if the ray ends here (or GT_CTR_COUNT if it travels on),
 * *tests to the intersection tests made, *created to the mask of new packets. */
static void process_ray(gt_node *n, gt_ray r, uint32_t *tests, uint32_t *cells,
                        unsigned *end_counter, uint32_t *created) {
  *tests = 0;
  *cells = 0;
  *end_counter = GT_CTR_COUNT;
  *created = 0;

  hit_search h;
  gt_volmap_grid(&h.vol, n->dims);
  gt_volmap_own(&h.vol, n->own_box);
  int hop = gt_route_ray_arrive(&h.vol, n->cell, &r);
  if (hop != SELF) { /* on its way to its origin, or passing an edge */
    WORK_ADD(n, forwards, 1);
    plan_ray(n, hop, &r);
    return;
  }

  /* Check the ray against the surfaces in this volume. A hit counts only
   * if its computed point lies in this node's volume (exact ownership). */
  int shadow = r.kind == GT_RAY_SHADOW;
  gt_tval tlight = 0;
  if (shadow)
    WORK_ADD(n, shadow_plans, 1);
  else
    WORK_ADD(n, ray_plans, 1);
  if (shadow) { /* to its light's point (an area light's: the one it aims at) */
    gt_wpos buf[3];
    const gt_wpos *q = gt_light_point(&n->sp, &r, r.light, r.origin, buf);
#if DIST_ON
    WORK_ADD(n, area_points, q == buf);
#endif
    tlight = gt_distance_to(r.origin, q);
  }
  h.best = 0;
  h.best_t = 0;
  h.best_p[0] = h.best_p[1] = h.best_p[2] = 0;
  h.tests = 0;
  h.cells = 0;
  h.blocked = 0;
#if MOTION_ON
  h.time = -1;
#endif
#if GT_CONE_REACH
  h.frames_known = 0;
#endif
  gt_ray_exit ex;
  gt_route_ray_exit(&h.vol, n->cell, &r, tlight, &ex);
  h.limit = GT_T_MAX;
#if !GT_REFERENCE /* (the reference build's t are real numbers, its exits not exact to the unit)   \
                   */
  if (shadow ? tlight <= GT_T_MAX : ex.hop != GT_ROUTE_OUT && ex.t <= GT_T_MAX) {
    gt_tval end = shadow ? tlight : ex.t;
    h.limit = end > 0 ? end - 1 : 0;
  }
#endif
  if (!n->oct_ok || !search_octree(n, &r, shadow, tlight, ex.t, &h)) {
    int early_out = r.dir[2] > 0 && n->zkey; /* no keys beside an octree */
    for (uint32_t k = 0; k < n->nsurf && !h.blocked; k++) {
      if (early_out && h.best && (gt_pos)n->zkey[k] > h.best_p[2] + GT_STORE_MARGIN)
        break; /* sorted by lowest z: no later surface can be nearer */
      gt_surface buf;
      uint32_t i = n->order ? n->order[k] : k;
      try_surface(n, &r, surf_at(n, i, &buf), shadow, tlight, &h SURFACE_INDEX_OF(i));
    }
  }
  *tests = h.tests;
  *cells = h.cells;
  WORK_ADD(n, oct_cells, h.cells);
  if (h.blocked) {
    *end_counter = GT_CTR_END_BLOCKED;
    return;
  }
#if MOTION_ON
  if (h.best && (h.best->flags & GT_SURF_MOVING)) /* shaded where it is at the ray's instant */
    gt_surface_at(&h.best_copy, (unsigned)h.time, &h.best_copy, n->scratch_verts);
#endif
  const gt_surface *best = h.best;
  gt_pos *best_p = h.best_p;

  if (best) {
    gt_shade_out so;
    WORK_ADD(n, hits, 1);
#if FOG_ON /* through the fog from the ray's origin to its hit */
    gt_rlight fog[3];
    int fogged = gt_fog_through(&n->sp, &r, h.best_t, fog);
#endif
    gt_shade_hit(&n->sp, &r, best, best_p, &so);
    WORK_ADD(n, area_points, so.area_points);
    WORK_ADD(n, lobe_draws, so.lobe_draws);
#if FOG_ON
    if (fogged) {
      so.ret.px = r.px; /* the ambient return's fields, set or not */
      so.ret.py = r.py;
      add_fog(&so.ret, fog);
      so.has_return = 1;
    }
#endif
    WORK_ADD(n, children, so.nrays + (so.has_return ? 1u : 0u));
    if (so.has_return) {
      *created |= 1u << n->nout;
      plan_return(n, &so.ret);
    }
    for (unsigned k = 0; k < so.nrays; k++) {
      *created |= 1u << n->nout;
      plan_ray(n, SELF, &so.rays[k]);
    }
    *end_counter = GT_CTR_END_HIT;
    return;
  }

  if (ex.hop == GT_ROUTE_LIGHT || ex.hop == GT_ROUTE_OUT) {
    /* the light is inside this volume, or the ray leaves the array */
    gt_ret ret;
#if FOG_ON /* through the fog to the cube's face */
    gt_rlight fog[3];
    int fogged = ex.hop == GT_ROUTE_OUT && gt_fog_through(&n->sp, &r, ex.t, fog);
#endif
    int sends = gt_shade_escape(&n->sp, &r, &ret);
#if FOG_ON
    if (fogged) {
      add_fog(&ret, fog);
      sends = 1;
    }
#endif
    if (sends) {
      WORK_ADD(n, escapes, 1);
      *created |= 1u << n->nout;
      plan_return(n, &ret);
    }
    *end_counter = ex.hop == GT_ROUTE_LIGHT ? GT_CTR_END_REACHED
                   : sends                  ? GT_CTR_END_ESCAPED
                                            : GT_CTR_END_LOST;
    return;
  }
  r.route = ex.route;
  plan_ray(n, ex.hop, &r);
}

/* Packet i of input src is gone (every removal passes here): its place
 * lets go of its plan, and the places behind it follow up a place. */
static void input_removed(gt_node *n, unsigned src, uint32_t i) {
  if (i < n->settled[src])
    n->settled[src]--;
  if (i < n->wait_known[src]) {
    uint8_t *w = n->wait[src];
    if (w[i] != n->nplans)
      n->plans[w[i]].refs--;
    WORK_ADD(n, wait_moves, n->wait_known[src] - i - 1u);
#if GT_HOST_FAST
    memmove(w + i, w + i + 1, n->wait_known[src] - i - 1u);
#else
    for (uint32_t k = i + 1; k < n->wait_known[src]; k++)
      w[k - 1] = w[k];
#endif
    n->wait_known[src]--;
  }
}

/* ---------------- trying a packet ---------------- */

/* Send a ray's plan (room was found) and count the pass. */
static void commit_ray(gt_node *n, uint32_t pass, const ray_plan *p) {
  plan_commit(n, pass, p->created);
  n->ctr[GT_CTR_RAY_PASSES]++;
  n->ctr[GT_CTR_INTERSECTION_TESTS] += p->tests;
  n->ctr[GT_CTR_OCT_CELLS] += p->cells;
  if (p->end != GT_CTR_COUNT) {
    n->ctr[p->end]++;
    if (p->end == GT_CTR_END_HIT && p->primary)
      n->ctr[GT_CTR_EYE_HIT]++;
    if (n->nout == 0)
      end_chain(n, pass);
  }
}

/* Try to process a packet (a ray or a return); returns 1 if it was
 * consumed. Its plan stays in n->outs either way. */
static int try_packet(gt_node *n, int is_ret, const gt_ray *ray, const gt_ret *ret,
                      uint32_t chain) {
  n->nout = 0;
  uint32_t pass = chain + 1;
  if (is_ret) {
    WORK_ADD(n, return_plans, 1);
    if (return_hop(n, ret) == SELF) {
#if SAMPLES_ON
      if (n->sp.sk)
        absorb_sample(n, ret);
      else
#endif
      {
        uint32_t idx =
            (uint32_t)(ret->py - n->tile_y0) * (n->tile_x1 - n->tile_x0) + (ret->px - n->tile_x0);
        for (int c = 0; c < 3; c++)
          n->pixels[idx][c] += ret->value[c];
      }
      n->ctr[GT_CTR_ABSORBED]++;
      n->ctr[GT_CTR_RETURN_PASSES]++;
      WORK_ADD(n, absorbed, 1);
      end_chain(n, pass);
      return 1;
    }
    plan_return(n, ret);
    n->plan_ready = 1;
    if (!plan_fits(n)) {
      n->ctr[GT_CTR_BLOCKED_TRIES]++;
      return 0;
    }
    plan_commit(n, pass, 0);
    n->ctr[GT_CTR_RETURN_PASSES]++;
    return 1;
  }
  ray_plan p;
  unsigned end;
  process_ray(n, *ray, &p.tests, &p.cells, &end, &p.created);
  n->plan_ready = 1;
  p.end = (uint8_t)end;
  p.primary = ray->kind == GT_RAY_PRIMARY;
  if (!plan_fits(n)) {
    n->ctr[GT_CTR_BLOCKED_TRIES]++;
    return 0;
  }
  commit_ray(n, pass, &p);
  return 1;
}

static void selfq_remove(gt_node *n, uint32_t i) {
  uint16_t *order = n->selfq_order, slot = order[i];
  selfq_entry *e = &n->selfq[slot];
  gt_mb_release(&n->selfq_acct, e->cls, e->is_ret ? GT_RET_BYTES : GT_RAY_BYTES, e->in_res);
  WORK_ADD(n, selfq_moves, n->selfq_count - i - 1u);
  /* (the 68000's memmove moves two places a long: half the cycles of a
   * loop of words) */
  memmove(order + i, order + i + 1, (n->selfq_count - i - 1u) * sizeof *order);
  order[--n->selfq_count] = slot; /* free again */
  n->self_shrank = 1;
  input_removed(n, SELF, i);
}

/* Packet i of link input src is done with (consumed, or dropped). */
static void link_remove(gt_node *n, unsigned src, uint32_t i) {
  gt_port_rx_remove(n->port, (int)src, i);
  input_removed(n, src, i);
  n->consumed++;
}

/* ---------------- scene set-up ---------------- */

#if !GT_OPT_CONES || !GT_OPT_SMOOTH || !MOTION_ON
static void send_error(gt_node *n, uint8_t type, int rc);
#endif
static void alloc_wait(gt_node *n);

void gt_surface_cells(const gt_surface *s, const uint8_t dims[3], uint8_t lo[3], uint8_t hi[3]) {
  gt_pos mn[3], mx[3];
  gt_volmap vol;
  gt_surface_bounds(s, mn, mx);
  for (int a = 0; a < 3; a++) {
    mn[a] -= GT_STORE_MARGIN;
    mx[a] += GT_STORE_MARGIN;
  }
  gt_volmap_grid(&vol, dims);
  gt_volmap_cells_of_box(&vol, mn, mx, lo, hi);
}

/* This node's volume grown by the storage margin. */
static void cell_box(const gt_node *n, gt_pos lo[3], gt_pos hi[3]) {
  gt_volmap vol;
  gt_volmap_grid(&vol, n->dims);
  gt_volmap_box(&vol, n->cell, lo, hi);
  for (int a = 0; a < 3; a++) {
    lo[a] -= GT_STORE_MARGIN;
    hi[a] += GT_STORE_MARGIN;
  }
}

static uint32_t record_bytes(const gt_surface *s) {
  return (uint32_t)sizeof *s + gt_surface_store_slots(s) * (uint32_t)sizeof s->verts[0];
}

/* Surfaces are stored back to back, each record followed by its vertices;
 * nothing else is allocated during set-up, so build_index can walk them. */
static void store_surface(gt_node *n, const gt_surface *s) {
  n->nsurf++;
#if PACK_TRIANGLES
  if (s->kind == GT_SURF_POLYGON && s->nverts == 3 && !s->flags) { /* not smooth, not moving */
    packed_tri *t = tri_alloc(n);
    if (!t)
      return;
    t->id_lo = (uint16_t)s->id;
    t->id_hi = (uint8_t)(s->id >> 16);
    t->material = s->material;
    for (int a = 0; a < 3; a++) {
      t->normal[a] = s->normal[a];
      for (int k = 0; k < 3; k++)
        t->verts[k][a] = s->verts[k][a];
    }
    t->offset = s->offset;
    return;
  }
#endif
  uint32_t bytes = record_bytes(s);
  gt_surface *st = arena_alloc(n, bytes);
  n->ngen++;
  if (!st)
    return;
  if (n->ngen == 1)
    n->surf_first = (uint32_t)((uint8_t *)st - n->arena);
  *st = *s;
  if (bytes > sizeof *st) {
    st->verts = (gt_coord(*)[3])(void *)(st + 1);
    node_memcpy(st->verts, s->verts, bytes - (uint32_t)sizeof *st);
  }
}

/* A set-up record arrived (from the host: link == SELF, or from a
 * neighbour). Keep it if the surface meets this volume; hand it on so that
 * every node of its cell box gets it exactly once: along +x first, then
 * +y from every node of that row, then +z. Returns 0 if an output is full
 * (try again later), 1 when done. */
static int handle_surface(gt_node *n, const uint8_t *buf, size_t len, int from) {
  gt_surface s;
  int rc = gt_unpack_surface(buf, len, &s, n->scratch_verts, GT_POLY_MAX_VERTS);
  WORK_ADD(n, records, 1);
  WORK_ADD(n, record_bytes, (uint32_t)len);
#if !GT_OPT_CONES || !GT_OPT_SMOOTH || !MOTION_ON
  if (rc == GT_ENOTSUP && from == SELF) { /* a kind this image lacks: tell the host */
    send_error(n, GT_H_SURFACE, rc);
    return 1;
  }
#endif
  if (rc < 0 || s.material >= n->nmaterials) {
    n->last_error = rc < 0 ? rc : GT_EINVAL;
    n->badlink = from != SELF;
    n->error_link = (uint8_t)from;
    return 1;
  }
  uint8_t lo[3], hi[3];
  gt_surface_cells(&s, n->dims, lo, hi);
  int fwd[3];
  fwd[0] = (from == SELF || from == GT_LINK_XM) && n->cell[0] < hi[0];
  fwd[1] = (from == SELF || from == GT_LINK_XM || from == GT_LINK_YM) && n->cell[1] < hi[1];
  fwd[2] = from != GT_LINK_XP && from != GT_LINK_YP && from != GT_LINK_ZP && n->cell[2] < hi[2];
  for (int a = 0; a < 3; a++)
    if (fwd[a] && !gt_port_tx_room(n->port, gt_route_link(a, 1), CLS_SETUP, len))
      return 0;
  gt_pos blo[3], bhi[3];
  cell_box(n, blo, bhi);
  count_box_test(n, &s);
  if (gt_surface_box_overlap(&s, blo, bhi)) {
    store_surface(n, &s);
    WORK_ADD(n, stored, 1);
  }
  for (int a = 0; a < 3; a++)
    if (fwd[a]) {
      gt_port_tx(n->port, gt_route_link(a, 1), CLS_SETUP, buf, len, 0);
      WORK_ADD(n, records_on, 1);
      n->emitted++;
      n->ctr[GT_CTR_SETUP_BYTES] += (uint32_t)len;
    }
  n->ctr[GT_CTR_SETUP_PASSES]++;
  return 1;
}

static uint16_t surface_zmin(const gt_surface *s) {
  gt_pos mn[3], mx[3];
  gt_surface_bounds(s, mn, mx);
  gt_pos z = mn[2];
  if (z < 0)
    z = 0;
  if (z > GT_CUBE - 1)
    z = GT_CUBE - 1;
  return (uint16_t)z;
}

/* Kaplan's space tracing: an octree over this node's volume in the memory
 * the arena has left. If it does not fit, the node keeps testing every
 * surface (the picture is the same either way) and says so in a counter. */
static void build_octree(gt_node *n) {
  n->oct_ok = 0;
  n->ctr[GT_CTR_OCT_FALLBACK] = 0;
  n->ctr[GT_CTR_OCT_BYTES] = 0;
  if (n->accel_none)
    return;
#if !GT_OPT_OCTREE
  /* built without it: the scan, reported as when the octree does not fit */
  n->ctr[GT_CTR_OCT_FALLBACK] = 1;
#else
  uint32_t mark = n->arena_used;
  n->oct_marks = arena_try(n, n->nsurf * (uint32_t)sizeof(uint16_t));
  if (n->oct_marks) {
    uint32_t start = (n->arena_used + 7u) & ~7u, end = n->arena_top;
    gt_pos lo[3], hi[3];
    gt_volmap vol;
    gt_volmap_grid(&vol, n->dims);
    gt_volmap_box(&vol, n->cell, lo, hi);
    /* the deepest tree that fits: each level less roughly halves the
     * lists of big surfaces, which is where the memory goes */
    for (unsigned depth = GT_OCT_DEPTH; depth > 0 && !n->oct_ok && start <= end;
         depth = depth > 6 ? depth - 3 : depth - 1) {
      int rc =
          gt_oct_build(&n->oct, n->arena + start, end - start, oct_get, n, n->nsurf, lo, hi, depth);
      if (start + n->oct.peak + (n->arena_cap - end) > n->arena_peak)
        n->arena_peak = start + n->oct.peak + (n->arena_cap - end);
      if (rc == GT_OK) {
        n->arena_used = start + n->oct.bytes;
        n->oct_ok = 1;
      }
    }
  }
  if (!n->oct_ok) {
    n->arena_used = mark;
    n->ctr[GT_CTR_OCT_FALLBACK] = 1;
    return;
  }
  for (uint32_t i = 0; i < n->nsurf; i++)
    n->oct_marks[i] = 0;
  n->oct_mark = 0;
  n->ctr[GT_CTR_OCT_BYTES] = n->arena_used - mark;
#endif
}

/* The scan order: every surface by lowest z (radix exchange sort on 16-bit
 * keys), so rays running toward the back can stop early. */
static int sort_scan_order(gt_node *n) {
  uint32_t mark = n->arena_used;
  n->zkey = arena_try(n, n->nsurf * (uint32_t)sizeof(uint16_t));
  n->order = n->zkey ? arena_try(n, n->nsurf * (uint32_t)sizeof(uint16_t)) : 0;
  if (!n->zkey || !n->order) { /* no room: the scan takes the stored order */
    n->arena_used = mark;
    n->zkey = 0;
    n->order = 0;
    return 0;
  }
  for (uint32_t i = 0; i < n->nsurf; i++) {
    gt_surface buf;
    n->zkey[i] = surface_zmin(surf_at(n, i, &buf));
    n->order[i] = (uint16_t)i;
  }
  gt_sort_u16(n->zkey, n->order, n->nsurf);
  return 1;
}

static uint32_t gen_id(void *ctx, uint32_t i) {
  return ((gt_node *)ctx)->table[i]->id;
}

static void gen_swap(void *ctx, uint32_t i, uint32_t j) {
  gt_surface **t = ((gt_node *)ctx)->table, *x = t[i];
  t[i] = t[j];
  t[j] = x;
}

#if PACK_TRIANGLES
/* Triangle k of the packed array (surface ngen + k). */
static packed_tri *tri_at(gt_node *n, uint32_t k) {
  return (packed_tri *)(void *)(n->arena + n->arena_cap) - 1 - k;
}

static uint32_t tri_id(void *ctx, uint32_t k) {
  const packed_tri *t = tri_at(ctx, k);
  return t->id_lo | (uint32_t)t->id_hi << 16;
}

static void tri_swap(void *ctx, uint32_t i, uint32_t j) {
  packed_tri *a = tri_at(ctx, i), *b = tri_at(ctx, j), x = *a;
  *a = *b;
  *b = x;
}
#endif

/* Index the stored surfaces: the table of the general records, then the
 * octree, or the scan order if there is none. Both are optional: they take
 * only memory that is left (the need exit 3 reports is the records and the
 * table), and the picture is the same without them. */
static void build_index(gt_node *n) {
  n->indexed = 1;
  WORK_ADD(n, indexed, n->nsurf);
  n->zkey = 0;
  n->order = 0;
  if (n->nsurf == 0)
    return;
  if (n->nsurf > 0xFFFFu) {
    n->overflow = 1;
    return;
  }
  if (n->overflow) { /* count what the table would take, so the reported
                        need is the whole need */
    arena_alloc(n, n->ngen * (uint32_t)sizeof(gt_surface *));
    return;
  }
  n->table = n->ngen ? arena_alloc(n, n->ngen * (uint32_t)sizeof(gt_surface *)) : 0;
  if (n->ngen && !n->table)
    return;
  uint32_t i, off = n->surf_first;
  for (i = 0; i < n->ngen; i++) {
    gt_surface *st = (gt_surface *)(void *)(n->arena + off);
    n->table[i] = st;
    off = (off + record_bytes(st) + ARENA_ALIGN - 1u) & ~(ARENA_ALIGN - 1u);
  }
  /* Surfaces arrive in an order that depends on timing (records from the
   * host and from up to three neighbours interleave), and the order of the
   * scan and of the octree's lists decides how many tests a ray makes
   * before its early out. Sorted by id, every count is the same whatever
   * the schedule, thread count or transport. */
  gt_sort_heap(n, n->ngen, gen_id, gen_swap);
#if PACK_TRIANGLES
  gt_sort_heap(n, n->nsurf - n->ngen, tri_id, tri_swap);
#endif
  build_octree(n);
  if (!n->oct_ok)
    sort_scan_order(n);
}

/* ---------------- host messages ---------------- */

/* Send the answer the codec wrote into txbuf. The codec refuses only a
 * field out of range, which the node never makes: should it, handle_host
 * answers with ERROR and that code rather than send nothing. */
static int send_answer(gt_node *n, int len) {
  if (len < 0)
    return len;
  WORK_ADD(n, answers, 1);
  WORK_ADD(n, answer_bytes, (uint32_t)len);
  gt_port_host_tx(n->port, n->txbuf, (size_t)len);
  return GT_OK;
}

static int send_status(gt_node *n) {
  gt_hm_status s;
  s.emitted = n->emitted;
  s.consumed = n->consumed;
  s.pending = n->started ? n->npixels - n->next_pixel : 0;
  s.generated = n->generated;
  s.arena_peak = n->arena_peak;
  /* the need: the bottom, rounded up as the arena's size is, and the top */
  s.arena_needed = n->overflow ? ((n->arena_needed + 3u) & ~3u) + n->need_top : n->arena_peak;
  s.arena_cap = n->arena_cap;
  s.flags = (uint8_t)((n->overflow ? GT_STATUS_FLAG_OVERFLOW : 0) |
                      (n->configured ? GT_STATUS_FLAG_CONFIGURED : 0) |
                      (n->started ? GT_STATUS_FLAG_STARTED : 0) |
                      (n->badlink ? GT_STATUS_FLAG_BADLINK : 0) |
                      (n->internal_error ? GT_STATUS_FLAG_INTERNAL : 0));
  s.surfaces = n->nsurf;
  s.last_error = n->last_error;
  s.error_link = n->error_link;
  s.selfq_peak = n->selfq_acct.peak;
  return send_answer(n, gt_hm_status_encode(&s, n->txbuf, sizeof n->txbuf));
}

static int send_counters(gt_node *n) {
  gt_hm_counters c;
  node_memcpy(c.value, n->ctr, sizeof c.value);
  return send_answer(n, gt_hm_counters_encode(&c, n->txbuf, sizeof n->txbuf));
}

/* Send the next row segment of the tile as 8-bit RGB, run-length coded
 * (one message per call: a byte line takes one at a time). Returns 1 when
 * PIXELS_END has gone. */
static int send_pixels(gt_node *n) {
  /* the pixel buffer's rectangle: the tile, or (sampled) tile and apron */
  uint32_t bx0 = n->tile_x0, bx1 = n->tile_x1, by0 = n->tile_y0, by1 = n->tile_y1;
  uint32_t per = GT_HM_PIXELS_PER_MSG;
#if SAMPLES_ON
  if (n->sp.sk) {
    bx0 = n->ax0;
    bx1 = bx0 + n->aw;
    by0 = n->ay0;
    by1 = by0 + n->ah;
    per = GT_HM_SUMS_PER_MSG;
  }
#endif
  uint32_t w = bx1 - bx0;
  if (!n->readback) {
    n->readback = 1;
    n->readback_y = (uint16_t)by0;
    n->readback_x = (uint16_t)bx0;
  }
  if (n->readback_y >= by1 || !n->pixels) {
    send_answer(n, gt_hm_pixels_end_encode(n->txbuf, sizeof n->txbuf));
    n->readback = 0;
    return 1;
  }
  uint32_t y = n->readback_y, x0 = n->readback_x;
  uint32_t count = bx1 - x0 < per ? bx1 - x0 : per;
  pixel_sum(*px)[3] = n->pixels + (y - by0) * w + (x0 - bx0);
#if SAMPLES_ON
  if (n->sp.sk) { /* the exact sums: the host adds the overlapping aprons */
    gt_hm_sums m;
    m.sum = px[0];
    m.y = (uint16_t)y;
    m.x0 = (uint16_t)x0;
    m.count = (uint16_t)count;
    send_answer(n, gt_hm_sums_encode(&m, n->txbuf, sizeof n->txbuf));
  } else
#endif
  {
    gt_hm_pixels p;
    for (uint32_t k = 0; k < count; k++)
      for (int c = 0; c < 3; c++)
        p.rgb[3 * k + (uint32_t)c] = gt_pixel_to_u8(px[k][c]);
    p.y = (uint16_t)y;
    p.x0 = (uint16_t)x0;
    p.count = (uint16_t)count;
    send_answer(n, gt_hm_pixels_encode(&p, n->txbuf, sizeof n->txbuf));
  }
  WORK_ADD(n, pixels_sent, count);
  n->readback_x = (uint16_t)(x0 + count);
  if (n->readback_x >= bx1) {
    n->readback_x = (uint16_t)bx0;
    n->readback_y++;
  }
  return 0;
}

static int send_identify(gt_node *n) {
  gt_port_info info;
  gt_hm_identify id;
  gt_port_get_info(n->port, &info);
  id.protocol = GT_PROTOCOL_VERSION;
  id.fw_major = GT_FIRMWARE_MAJOR;
  id.fw_minor = GT_FIRMWARE_MINOR;
  id.cpu = info.cpu;
  id.node_ram = info.node_ram;
  id.arena = n->arena_cap;
  id.mailbox_bytes = (uint16_t)info.mailbox_bytes;
  id.link_mask = info.link_mask;
  id.flags = (uint16_t)((n->configured ? GT_IDENTIFY_FLAG_CONFIGURED : 0u) | GT_IDENTIFY_LACKS);
  id.id = n->configured ? n->id : 0u;
  for (int a = 0; a < 3; a++) {
    id.cell[a] = n->configured ? n->cell[a] : 0u;
    id.dims[a] = n->configured ? n->dims[a] : 0u;
  }
  id.max_depth = info.max_depth;
  return send_answer(n, gt_hm_identify_encode(&id, n->txbuf, sizeof n->txbuf));
}

static int send_link_stats(gt_node *n) {
  gt_hm_link l;
  unsigned k = gt_port_host_stats(n->port, l.value, GT_HM_LINK_HOST_REJECTS);
  while (k < GT_HM_LINK_HOST_REJECTS)
    l.value[k++] = 0;
  l.value[GT_HM_LINK_HOST_REJECTS] = n->host_rejects;
  return send_answer(n, gt_hm_link_encode(&l, n->txbuf, sizeof n->txbuf));
}

/* RESET: start again as just powered up, but drop link packets left over
 * from an interrupted frame until the host configures the node again. */
static int reset_node(gt_node *n) {
  void *arena = n->arena;
  uint32_t cap = n->arena_cap;
  gt_port *port = n->port;
#if GT_OPT_WORK_COUNTERS
  gt_node_work work = n->work;
#endif
  gt_node *fresh = gt_node_init(arena, cap, port); /* the same address as n */
#if GT_OPT_WORK_COUNTERS
  fresh->work = work;
#endif
  fresh->discard_input = 1;
  return send_identify(fresh);
}

#if GT_REFERENCE
static gt_coef coef_from_q15(uint32_t v) {
  return v / 32768.0;
}
#else
static gt_coef coef_from_q15(uint32_t v) {
  return (gt_coef)v;
}
#endif

static int configure(gt_node *n, const uint8_t *m, size_t len) {
  gt_hm_config cfg;
  /* Every field is checked (by the decoder) before any is taken: a refused
   * CONFIG must leave the node as it was, since its memory is laid out for
   * the configuration it has (materials for nmaterials, pixels for its
   * tile). A short CONFIG is refused as EINVAL too, as any other wrong
   * length (docs/protocol.md): the message arrives whole. */
  if (gt_hm_config_decode(m, len, &cfg) != GT_OK)
    return GT_EINVAL;
  /* A place in the array with a neighbour this board has no link to: set-up
   * records and rays bound for that neighbour would wait for ever for room
   * on a link that is not there, and the host's next message behind them. */
  gt_port_info wiring;
  gt_port_get_info(n->port, &wiring);
  if (gt_route_link_mask(cfg.dims, cfg.cell) & ~(unsigned)wiring.link_mask)
    return GT_EINVAL;
  n->id = cfg.id;
  for (int a = 0; a < 3; a++) {
    n->cell[a] = cfg.cell[a];
    n->dims[a] = cfg.dims[a];
    n->own_box[a] = gt_cell_lo(cfg.cell[a], cfg.dims[a]);
    n->own_box[3 + a] = gt_cell_lo(cfg.cell[a] + 1u, cfg.dims[a]);
  }
  n->img_w = n->pic_w = cfg.width;
  n->img_h = n->pic_h = cfg.height;
  n->sp.max_depth = cfg.max_depth;
  n->nmaterials = cfg.nmaterials;
  n->sp.nlights = cfg.nlights;
  n->sp.ambient = coef_from_q15(cfg.ambient);
  for (int c = 0; c < 3; c++)
    n->sp.background[c] = coef_from_q15(cfg.background[c]);
  n->mailbox_bytes = cfg.mailbox_bytes;
  n->accel_none = (cfg.flags & GT_CONFIG_FLAG_NO_ACCEL) != 0;
  n->nclasses = (uint8_t)gt_node_class_count(n->sp.max_depth);
  {
    uint32_t reserved_link = n->nclasses * (GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER);
    uint32_t cap = n->mailbox_bytes * GT_MAILBOX_SCALE;
    n->throttle_room = cap > reserved_link ? (cap - reserved_link) / 2 : 0;
    if (n->throttle_room < GT_RAY_BYTES)
      n->throttle_room = GT_RAY_BYTES;
  }

  /* everything after the fixed state is re-laid out */
  n->arena_used = n->arena_config_mark;
  n->overflow = 0;
  n->surf_first = 0;
  n->ngen = 0;
  n->arena_top = n->arena_cap;
  n->need_top = 0;
  n->order = 0;
  n->nsurf = 0;
  n->table = 0;
  n->zkey = 0;
  n->oct_ok = 0;
  n->indexed = 0;
  n->started = 0;
  n->has_camera = 0; /* a new scene needs its own CAMERA before START */
#if FOG_ON
  n->sp.fog.density = 0; /* and its own fog, if any */
#endif
  n->materials = arena_alloc(n, n->nmaterials * (uint32_t)sizeof(gt_material));
  n->sp.materials = n->materials;
  n->lights = arena_alloc(n, n->sp.nlights * (uint32_t)sizeof(gt_light));
  n->sp.lights = n->lights;

  /* own pixels: front-face nodes own the pixels whose centres lie on their
   * front face (the tile can be empty when the array is wider than the image) */
  n->tile_x0 = (uint16_t)gt_tile_start(n->cell[0], n->img_w, n->dims[0]);
  n->tile_x1 = (uint16_t)gt_tile_start(n->cell[0] + 1u, n->img_w, n->dims[0]);
  n->tile_y0 = (uint16_t)gt_tile_start(n->cell[1], n->img_h, n->dims[1]);
  n->tile_y1 = (uint16_t)gt_tile_start(n->cell[1] + 1u, n->img_h, n->dims[1]);
  n->npixels =
      n->cell[2] == 0 ? (uint32_t)(n->tile_x1 - n->tile_x0) * (n->tile_y1 - n->tile_y0) : 0;
  n->nbuf = n->npixels;
  n->sp.sk = 0; /* one ray per pixel until a SAMPLING says otherwise */

  /* own queue: every class gets reserved room for the most packets of that
   * class one step can create (2 children per depth, one shadow ray per
   * light), plus shared room */
  uint8_t *res = n->selfq_res;
  uint32_t reserved = 0;
  unsigned slot = (GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER);
  for (unsigned c = 0; c < n->nclasses; c++) {
    res[c] = (uint8_t)(c == CLS_SETUP                          ? 0
                       : c < CLS_TRACED                        ? 1
                       : c < CLS_TRACED + 8u * n->sp.max_depth ? 2
                                                               : (cfg.nlights ? cfg.nlights : 1));
    reserved += res[c] * slot;
  }
  uint32_t qbytes = reserved + GT_SELFQ_BYTES * GT_MAILBOX_SCALE;
  n->selfq_cap = qbytes / (GT_RET_BYTES + GT_MAILBOX_SLOT_HEADER);
  if (n->selfq_cap > 0xFFFFu) /* numbered by uint16_t; far more than any limit gives */
    n->selfq_cap = 0xFFFFu;
  n->selfq_count = 0;
  n->selfq = arena_alloc(n, n->selfq_cap * (uint32_t)sizeof(selfq_entry));
  n->selfq_order = arena_alloc(n, n->selfq_cap * (uint32_t)sizeof(uint16_t));
  for (uint32_t k = 0; n->selfq_order && k < n->selfq_cap; k++)
    n->selfq_order[k] = (uint16_t)k;
  for (unsigned k = 0; k <= GT_LINKS; k++) { /* laid out again at SETUP_END */
    n->wait[k] = 0;
    n->wait_cap[k] = n->wait_known[k] = n->settled[k] = 0;
  }
  if (gt_mb_init(&n->selfq_acct, qbytes, n->nclasses, res, slot) != GT_OK) {
    /* not reachable with the limits checked above; if it were, the memory
     * is already re-laid out, so the node must not go on as configured */
    n->configured = 0;
    return GT_EINVAL;
  }
  /* the pixel buffer last, so that SAMPLING can lay it out again */
  n->pix_mark = n->arena_used;
  n->pixels = n->nbuf ? arena_alloc(n, n->nbuf * (uint32_t)sizeof(pixel_sum[3])) : 0;
  n->configured = 1;
  return GT_OK;
}

#if SAMPLES_ON
/* SAMPLING, after the CAMERA and before any surface: the table (over the
 * old pixel buffer, which START clears anyway) and a buffer for the tile
 * and its apron. From here on img_w and img_h count subpixels, the bound
 * of a packet's pixel fields (pic_w and pic_h keep the image's size). A
 * refused message leaves the node as it was. */
static int set_sampling(gt_node *n, const uint8_t *m, size_t len) {
  if (!n->has_camera || n->sp.sk || n->nsurf || n->indexed || n->overflow)
    return GT_ESTATE;
  uint32_t mark = n->arena_used;
  gt_hm_sampling s;
  n->arena_used = n->pix_mark;
  s.weight = arena_try(n, (uint32_t)len); /* room for the table and a little more */
  int rc = s.weight ? gt_hm_sampling_decode(m, len, &s) : GT_ENOMEM;
  if (rc == GT_OK && (n->img_w > n->img_h ? n->img_w : n->img_h) * s.k > GT_PIXEL_MAX)
    rc = GT_EINVAL; /* the subpixels must fit the packets' 12 bits */
  if (rc != GT_OK) {
    n->arena_used = mark;
    return rc;
  }
  unsigned r = gt_filter_radius(s.filter);
  n->stab = s.weight;
  n->sp.sk = s.k;
  n->sampler = s.sampler;
  n->srad = (uint8_t)r;
  /* the apron in SUMS coordinates (image + GT_SUMS_MARGIN), not clipped:
   * the host folds what lies outside the image back in */
  n->ax0 = (uint16_t)(n->tile_x0 + GT_SUMS_MARGIN - r);
  n->ay0 = (uint16_t)(n->tile_y0 + GT_SUMS_MARGIN - r);
  n->aw = (uint16_t)(n->tile_x1 - n->tile_x0 + 2 * r);
  n->ah = (uint16_t)(n->tile_y1 - n->tile_y0 + 2 * r);
  n->nbuf = n->npixels ? (uint32_t)n->aw * n->ah : 0;
  n->npixels *= (uint32_t)s.k * s.k;
  n->img_w = (uint16_t)(n->img_w * s.k);
  n->img_h = (uint16_t)(n->img_h * s.k);
  n->pixels = n->nbuf ? arena_alloc(n, n->nbuf * (uint32_t)sizeof(pixel_sum[3])) : 0;
  return GT_OK;
}
#endif

/* Returns 1 when the message is done, 0 if it must be retried. */
/* Refuse a host message: ERROR with its type (0 when it could not even be
 * read) and the code; counted in LINK's host_rejects. */
static void send_error(gt_node *n, uint8_t type, int rc) {
  gt_hm_error e;
  n->last_error = rc;
  n->host_rejects++;
  e.rejected = type;
  e.code = rc;
  send_answer(n, gt_hm_error_encode(&e, n->txbuf, sizeof n->txbuf));
}

/* Called only when an answer can go at once (gt_node_step checks the
 * room): every message may need one, at least an ERROR. */
static int handle_host(gt_node *n, const uint8_t *m, size_t len) {
  int rc = GT_OK;
  unsigned idx;
  uint8_t request;
  gt_hm_record r = {0, 0, 0};
  int type = gt_hm_type(m, len);
  if (type < 0)
    return 1;
  if (type != GT_H_CONFIG && type != GT_H_STATUS_REQ && type != GT_H_COUNTERS_REQ &&
      type != GT_H_IDENTIFY_REQ && type != GT_H_RESET && type != GT_H_LINK_REQ && !n->configured) {
    rc = GT_ESTATE;
    goto reply;
  }
  /* requests without fields are exactly one byte (the decoder refuses
   * more); the record messages are the type byte and one set-up record */
  if (gt_hm_is_request((unsigned)type) && (rc = gt_hm_request_decode(m, len, &request)) < 0)
    goto reply;
  if (gt_hm_is_record((unsigned)type) && (rc = gt_hm_record_decode(m, len, &r)) < 0)
    goto reply;
  switch (type) {
  case GT_H_CONFIG:
    rc = configure(n, m, len);
    break;
  case GT_H_MATERIAL: {
    gt_material mat;
    rc = gt_unpack_material(r.rec, r.rec_len, &idx, &mat);
    if (rc == GT_OK && idx < n->nmaterials && n->materials)
      n->materials[idx] = mat;
    else if (rc == GT_OK && idx >= n->nmaterials)
      rc = GT_EINVAL;
    break;
  }
  case GT_H_LIGHT: {
    gt_light l;
    rc = gt_unpack_light(r.rec, r.rec_len, &idx, &l);
    if (rc == GT_OK && idx < n->sp.nlights)
      n->lights[idx] = l;
    else if (rc == GT_OK)
      rc = GT_EINVAL;
    break;
  }
  case GT_H_CAMERA:
#if FOG_ON
    /* the fog the camera looks through, after its camera record */
    if (r.rec_len && (r.rec[0] & 0x3Fu) == GT_SETUP_FOG) {
      rc = n->has_camera ? gt_fog_decode(r.rec, r.rec_len, &n->sp.fog) : GT_ESTATE;
      break;
    }
#endif
    rc = gt_unpack_camera(r.rec, r.rec_len, &n->camera);
    if (rc == GT_OK && (n->camera.width != n->img_w || n->camera.height != n->img_h))
      rc = GT_EINVAL;
    n->has_camera = rc == GT_OK;
    break;
  case GT_H_SURFACE:
    /* set-up ended: the index was laid out behind the records, so a record
     * stored now would lie outside the table (and beyond what build_index
     * walks); the host sends every surface before SETUP_END */
    if (n->indexed) {
      rc = GT_ESTATE;
      break;
    }
    if (!handle_surface(n, r.rec, r.rec_len, SELF))
      return 0;
    n->consumed++;
    break;
  case GT_H_SETUP_END:
    /* once per CONFIG: a second one would lay out the index again behind
     * the first and leak its memory, message by message */
    if (n->indexed) {
      rc = GT_ESTATE;
      break;
    }
    build_index(n);
    alloc_wait(n);
#if GT_CONE_REACH
    keep_cone_frames(n);
#endif
    break;
  case GT_H_SAMPLING:
#if SAMPLES_ON
    rc = set_sampling(n, m, len);
#else
    rc = GT_ENOTSUP;
#endif
    break;
  case GT_H_START:
    if (!n->indexed || !n->has_camera || n->overflow) {
      rc = GT_ESTATE;
      break;
    }
    for (uint32_t i = 0; i < n->nbuf; i++)
      n->pixels[i][0] = n->pixels[i][1] = n->pixels[i][2] = 0;
    n->next_pixel = 0;
    n->started = 1;
    break;
  case GT_H_STATUS_REQ:
    rc = send_status(n);
    break;
  case GT_H_COUNTERS_REQ:
    rc = send_counters(n);
    break;
  case GT_H_PIXELS_REQ:
    /* taken at once (so the host hears its ACK now, not after the whole
     * tile); the rest of the read-back goes on in gt_node_step */
    send_pixels(n);
    break;
  case GT_H_IDENTIFY_REQ:
    rc = send_identify(n);
    break;
  case GT_H_LINK_REQ:
    rc = send_link_stats(n);
    break;
  case GT_H_RESET:
    rc = reset_node(n);
    break;
  default:
    rc = GT_EINVAL;
  }
reply:
  if (rc < 0)
    send_error(n, (uint8_t)type, rc);
  return 1;
}

/* ---------------- initiation ---------------- */

static int generate_primary(gt_node *n) {
  uint32_t w = (uint32_t)(n->tile_x1 - n->tile_x0), q = n->next_pixel;
#if SAMPLES_ON
  uint32_t ns = (uint32_t)n->sp.sk * n->sp.sk, s = 0;
  if (ns) { /* pixel after pixel, each one's samples in turn */
    s = q % ns;
    q /= ns;
  }
#endif
  unsigned px = n->tile_x0 + q % w, py = n->tile_y0 + q / w;
  gt_ray r;
  r.kind = GT_RAY_PRIMARY;
  r.depth = 1;
  r.spread = 0;
  r.light = 0;
  r.route = GT_ROUTE_TRACE;
  r.px = (uint16_t)px;
  r.py = (uint16_t)py;
#if GT_REFERENCE
  r.weight[0] = r.weight[1] = r.weight[2] = 1.0;
#else
  r.weight[0] = r.weight[1] = r.weight[2] = 255;
#endif
  n->nout = 0;
  uint32_t created = 1;
  WORK_ADD(n, eye_rays, 1);
  /* the eye ray's point in the pixel, in 1/65536 of a pixel: the centre
   * (exactly gt_eye_ray's ray), or a sample's */
  int32_t ux = 32768, uy = 32768;
#if SAMPLES_ON
  if (ns) {
    /* sample s = j*k + i: the packet carries its subpixel (docs/sampling.md),
     * the eye ray goes through its point of subpixel (i, j) */
    unsigned k = n->sp.sk, i = s % k, j = s / k;
    r.px = (uint16_t)(px * k + i);
    r.py = (uint16_t)(py * k + j);
    uint32_t rnd = gt_rng(px, py, s, 1, GT_RNG_JITTER); /* x: the low 16 bits, y: the high */
    ux = (int32_t)gt_sample_offset(n->sampler, i, k, rnd);
    uy = (int32_t)gt_sample_offset(n->sampler, j, k, rnd >> 16);
  }
#endif
  const int32_t *lens = 0;
#if DOF_ON
  /* depth of field: the sample's own point of the lens (gt_lens_point);
   * an unsampled frame is sample 0 of 1 */
  int32_t lens_xy[2];
  if (n->camera.lens_radius) {
#if SAMPLES_ON
    gt_lens_point(px, py, s, ns ? n->sp.sk : 1u, lens_xy);
#else
    gt_lens_point(px, py, 0, 1, lens_xy);
#endif
    lens = lens_xy;
  }
#endif
#if GT_REFERENCE
  (void)ux;
  (void)uy;
  (void)lens;
  if (!gt_eye_ray(&n->camera, px, py, &r)) {
#else
  if (!gt_eye_ray_at(&n->camera, ((int32_t)(2 * px) - n->pic_w) * 65536 + 2 * ux,
                     ((int32_t)(2 * py) - n->pic_h) * 65536 + 2 * uy, lens, &r)) {
#endif
    gt_ret ret;
    if (gt_shade_escape(&n->sp, &r, &ret))
      plan_return(n, &ret);
    else
      created = 0;
    if (!plan_fits(n))
      return 0;
    n->ctr[GT_CTR_EYE_MISSED]++;
    n->ctr[GT_CTR_PRIMARY]++;
  } else {
    gt_volmap vol;
    gt_volmap_grid(&vol, n->dims);
    gt_route_primary(&vol, n->cell, &r);
    plan_ray(n, SELF, &r);
    if (!plan_fits(n))
      return 0;
  }
  plan_commit(n, 0, created);
  n->next_pixel++;
  n->generated++;
  return 1;
}

/* ---------------- the event loop ---------------- */

/* Source throttling: start a new primary only while every outgoing link
 * has a good part of its shared room free. Only a heuristic for speed: the
 * deadlock argument does not depend on it. */
static int links_have_room(gt_node *n) {
  unsigned wired = gt_route_link_mask(n->dims, n->cell);
  for (int l = 0; l < GT_LINKS; l++)
    if ((wired >> l & 1u) && !gt_port_tx_room(n->port, l, CLS_SETUP, n->throttle_room))
      return 0;
  return 1;
}

gt_node *gt_node_init(void *arena, uint32_t arena_bytes, gt_port *port) {
  if (arena_bytes < sizeof(gt_node) + 64)
    return 0;
  gt_node *n = arena;
  node_memset(n, 0, (uint32_t)sizeof *n);
  n->port = port;
  n->arena = arena;
  /* a multiple of 4, so that the packed triangles at the top are aligned */
  n->arena_cap = arena_bytes & ~3u;
  n->arena_top = n->arena_cap;
  n->arena_used = (uint32_t)sizeof *n;
  n->arena_config_mark = n->arena_used;
  n->arena_peak = n->arena_used;
  gt_port_info info;
  gt_port_get_info(port, &info);
  n->inputs = (uint8_t)(info.link_mask | 1u << SELF);
#if GT_HOST_FAST
  n->ninputs = 0;
  for (unsigned k = 0; k <= GT_LINKS; k++)
    if (n->inputs >> k & 1u)
      n->input_list[n->ninputs++] = (uint8_t)k;
#endif
  return n;
}

/* Try the packet at index i of input src; 1 if it was consumed. */
static int try_input(gt_node *n, unsigned src, uint32_t i) {
  if (src == SELF) {
    selfq_entry *e = selfq_at(n, i);
    if (!try_packet(n, e->is_ret, &e->u.ray, &e->u.ret, e->chain))
      return 0;
    selfq_remove(n, i);
    n->consumed++;
    return 1;
  }
  const uint8_t *bytes;
  size_t len;
  uint32_t chain;
  if (gt_port_rx_peek(n->port, (int)src, i, &bytes, &len, &chain) != GT_OK)
    return 0;
  int type = gt_wire_packet_type(bytes, len);
  int done;
  if (type == GT_PKT_SETUP && !n->indexed) { /* after SETUP_END: bad, as from the host */
    done = handle_surface(n, bytes, len, (int)src);
  } else if ((type == GT_PKT_RAY || type == GT_PKT_RETURN) && n->overflow) {
    /* The scene or the image did not fit (STATUS says so, and the host
     * stops there): this node has no surface table to trace in, and maybe
     * no pixels to add into, so a packet from a neighbour that started
     * anyway is dropped, counted as consumed so the counters still agree. */
    n->last_error = GT_ENOMEM;
    done = 1;
  } else if (type == GT_PKT_RETURN) {
    gt_ret t;
    WORK_ADD(n, rx_packets, 1);
    if (gt_unpack_ret(bytes, len, &t) != GT_OK || t.px >= n->img_w || t.py >= n->img_h)
      goto bad;
    done = try_packet(n, 1, 0, &t, chain);
  } else if (type == GT_PKT_RAY && n->indexed) {
    gt_ray r;
    WORK_ADD(n, rx_packets, 1);
    if (gt_unpack_ray(bytes, len, &r) != GT_OK || r.px >= n->img_w || r.py >= n->img_h ||
        r.depth == 0 || r.depth > n->sp.max_depth ||
        (r.kind == GT_RAY_SHADOW ? r.light >= n->sp.nlights : r.light != 0))
      goto bad;
    done = try_packet(n, 0, &r, 0, chain);
  } else {
    goto bad;
  }
  if (!done)
    return 0;
  link_remove(n, src, i);
  return 1;
bad: /* bytes that are not a valid packet: drop them, remember the link */
  n->badlink = 1;
  n->error_link = (uint8_t)src;
  n->last_error = GT_EINVAL;
  link_remove(n, src, i);
  return 1;
}

/* Waiting plan w found no room at its output f, at this count of frees
 * there. */
static void wait_refused(gt_node *n, wait_plan *w, unsigned f) {
  w->fail = (uint8_t)f;
  w->watch = &n->room_epoch[w->out[f][0]];
  w->seen = *w->watch;
}

/* 1 if every output of waiting plan w has room now; else it notes the
 * first without. */
static int wait_recheck(gt_node *n, wait_plan *w) {
  unsigned kept = w->nout & ~WAIT_MORE;
  unsigned f = first_full(n, (const uint8_t(*)[2])w->out, kept, w->last_at);
  if (f == kept)
    return 1; /* (WAIT_MORE: worth planning again; the plan decides) */
  wait_refused(n, w, f);
  return 0;
}

/* 1 if every output of waiting plan w has room now: plan_fits's check,
 * the output that had none first. */
static int wait_fits(gt_node *n, wait_plan *w) {
  WORK_ADD(n, wait_checks, 1);
  /* most checks end here: the packets waiting at one output outnumber
   * the ones room comes free for */
  unsigned kept = w->nout & ~WAIT_MORE, at = w->fail + 1u == kept ? w->last_at : w->fail;
  if (!out_has_room(n, w->out[w->fail][0], w->out[w->fail][1], at)) {
    w->seen = *w->watch;
    return 0;
  }
  WORK_ADD(n, wait_rescans, 1);
  return wait_recheck(n, w);
}

/* The plan in n->outs (it found an output full) for packet i of input
 * src, if its place can hold one: the table's entry with the same outputs,
 * or a free one (none free: the place stays without, as past the places). */
static void wait_record(gt_node *n, unsigned src, uint32_t i) {
  if (!GT_OPT_WAIT_RECORDS || i >= n->wait_known[src] || !n->plan_ready || n->nout == 0)
    return;
  uint8_t *place = &n->wait[src][i];
  if (*place != n->nplans) {
    n->plans[*place].refs--;
    *place = n->nplans;
  }
  wait_plan p;
  unsigned full = n->fail_out < n->nout ? n->fail_out : 0, kept = n->nout;
  p.nout = (uint8_t)kept;
  if (kept > WAIT_OUTS) {
    kept = WAIT_OUTS;
    p.nout = (uint8_t)(WAIT_OUTS | WAIT_MORE);
  }
  for (unsigned k = 0; k < kept; k++) {
    /* the full output past those kept takes the last place */
    const out_packet *o = &n->outs[k + 1u == kept && full >= kept ? full : k];
    p.out[k][0] = (uint8_t)o->dest;
    p.out[k][1] = (uint8_t)o->cls;
  }
  p.fail = (uint8_t)(full < kept ? full : kept - 1u);
  p.last_at = (uint8_t)(full >= kept ? full : kept - 1u);
  unsigned found = NO_ENTRY, free_entry = NO_ENTRY;
  for (unsigned e = 0; e < n->nplans; e++) {
    const wait_plan *q = &n->plans[e];
    WORK_ADD(n, wait_finds, 1);
    if (!q->refs) {
      if (free_entry == NO_ENTRY)
        free_entry = e;
      continue;
    }
    const uint8_t *a = &q->nout, *b = &p.nout;
    unsigned k = 0, len = 2u + 2u * kept;
    while (k < len && a[k] == b[k])
      k++;
    if (k == len) {
      found = e;
      break;
    }
  }
  if (found == NO_ENTRY) {
    if (free_entry == NO_ENTRY)
      return;
    found = free_entry;
    p.refs = 0;
    n->plans[found] = p;
  }
  wait_plan *w = &n->plans[found];
  w->refs++;
  *place = (uint8_t)found;
  wait_refused(n, w, p.fail); /* the whole plan has just found no room there */
  if ((p.nout & WAIT_MORE) && wait_recheck(n, w)) {
    /* the kept outputs have room (the plan found none at one it does not
     * keep): so the plan says nothing of the packets that share it, and
     * each is tried at the next look, as a packet without a plan */
    w->seen = *w->watch - 1u;
  }
}

/* The plan table and the places for the memory the scene left: as many
 * places per input as it can hold packets (the smallest is a return),
 * scaled down to fit after the table. */
static void alloc_wait(gt_node *n) {
  unsigned links = gt_route_link_mask(n->dims, n->cell);
  uint32_t per_link =
      n->mailbox_bytes * GT_MAILBOX_SCALE / (GT_RET_BYTES + GT_MAILBOX_SLOT_HEADER) + 1u;
  uint32_t want[GT_LINKS + 1], total = 0;
  for (unsigned k = 0; k <= GT_LINKS; k++) {
    n->wait[k] = 0;
    n->wait_cap[k] = n->wait_known[k] = 0;
    want[k] = !GT_OPT_WAIT_RECORDS || n->overflow ? 0
              : k == SELF                         ? n->selfq_cap
              : (links >> k & 1u)                 ? per_link
                                                  : 0;
    total += want[k];
  }
  n->plans = 0;
  n->nplans = 0;
  /* aligned for the plans (a pointer each) */
  uint32_t start = (n->arena_used + ARENA_ALIGN - 1u) & ~(ARENA_ALIGN - 1u);
  uint32_t free = n->arena_top > start ? n->arena_top - start : 0;
  uint32_t entries = free / 4u / (uint32_t)sizeof(wait_plan);
  if (entries > WAIT_PLANS + 1u)
    entries = WAIT_PLANS + 1u;
  if (!total || entries < 2u)
    return;
  n->plans = (wait_plan *)(void *)(n->arena + start);
  n->nplans = (uint8_t)(entries - 1u);
  for (unsigned e = 0; e < n->nplans; e++)
    n->plans[e].refs = 0;
  n->never_free = 0;
  n->plans[n->nplans].watch = &n->never_free;
  n->plans[n->nplans].seen = 1;
  start += entries * (uint32_t)sizeof(wait_plan);
  uint32_t room = n->arena_top - start;
  for (unsigned k = 0; k <= GT_LINKS; k++) {
    uint32_t cap = room >= total ? want[k] : want[k] * room / total; /* room < total: < 2^32 */
    if (!cap)
      continue;
    n->wait[k] = n->arena + start;
    n->wait_cap[k] = cap;
    start += cap;
  }
  /* not counted in arena_used or the peak: memory that was free, lent to
   * the plans until the next CONFIG */
}

/* The first place from i (up to known) whose packet is not passed over:
 * one without a plan (the entry after the plans never passes), or one whose plan's
 * output has had room come free since it found none there. Out of line,
 * so that the 68000 keeps the loop in registers: most of a congested
 * node's queue is passed over here. */
static GT_NOINLINE uint32_t pass_over(const uint8_t *place, const wait_plan *plans, uint32_t i,
                                      uint32_t known) {
  const uint8_t *p = place + i, *end = place + known;
  for (; p != end; p++) {
    const wait_plan *w = &plans[*p];
    if (*w->watch != w->seen)
      break;
  }
  return (uint32_t)(p - place);
}

/* Returns 1 if a packet moved, 0 if there was none, -2 if some waiting
 * packets could not move and others remain untried, -1 if no waiting
 * packet can move until room comes free (the node can only wait for a
 * neighbour).
 *
 * Inputs take turns; within one the oldest packets go first. A packet
 * waiting with a plan is tried only once that plan fits, which is exact;
 * any other packet is tried once after room comes free anywhere (on a
 * link, or a packet leaving the node's own queue), and at most
 * MAX_FAILED_TRIES of those per input and step, so a step does not plan a
 * whole mailbox again. */
static int take_input(gt_node *n) {
  int waiting = 0, untried = 0;
  /* only room unblocks a packet: unless room came free at some output, no
   * waiting plan fits that did not fit before and no packet tried since
   * can move; only new packets need a look */
  unsigned freed =
      (gt_port_changed(n->port) & ~GT_PORT_ARRIVED) | (n->self_shrank ? 1u << SELF : 0u);
  n->self_shrank = 0;
  /* the inputs that hold a packet: the links the port says, and the own
   * queue */
  unsigned ready = gt_port_rx_ready(n->port) | (n->selfq_count ? 1u << SELF : 0u);
#if GT_HOST_FAST
  const uint8_t *inputs = n->input_list;
  unsigned ninputs = n->ninputs;
  if (freed) {
    /* (room comes free only at outputs that exist, which are the inputs) */
    for (unsigned j = 0; j < ninputs; j++) {
      unsigned k = inputs[j];
      n->settled[k] = 0;
      n->room_epoch[k] += freed >> k & 1u;
    }
  }
  for (unsigned j = 0, at = n->rr; j < ninputs; j++, at = at + 1u == ninputs ? 0 : at + 1u) {
    unsigned src = inputs[at];
    if (!(ready >> src & 1u))
      continue;
#define NEXT_RR (at + 1u == ninputs ? 0 : at + 1u)
#else
  if (freed) {
    for (unsigned k = 0; k <= GT_LINKS; k++)
      n->settled[k] = 0;
    for (unsigned k = 0, m = freed; m; k++, m >>= 1)
      n->room_epoch[k] += m & 1u;
  }
  /* the inputs holding a packet, from rr round to rr - 1, by the bits of
   * a mask that stops the scan at the last of them (seven variable
   * shifts and tests a step cost the 68000 some 540 cycles, 2.7% of a
   * frame) */
  for (unsigned pass = 0; pass < 2; pass++)
    for (unsigned src = pass ? 0u : n->rr, m = pass ? ready & ((1u << n->rr) - 1u) : ready >> n->rr;
         m; m >>= 1, src++) {
      if (!(m & 1u))
        continue;                 /* empty, or no link there */
#define NEXT_RR (src == GT_LINKS ? 0 : src + 1u)
#endif
    /* (an empty input's settled is 0: every removal brings it down) */
    uint32_t count = src == SELF ? n->selfq_count : gt_port_rx_count(n->port, (int)src);
    waiting = 1;
    /* places that got a packet since: untried */
    uint32_t upto = count < n->wait_cap[src] ? count : n->wait_cap[src];
    for (uint32_t i = n->wait_known[src]; i < upto; i++)
      n->wait[src][i] = n->nplans;
    if (upto > n->wait_known[src])
      n->wait_known[src] = upto;
    uint32_t fails = 0;
    const uint8_t *place = n->wait[src];
    const wait_plan *plans = n->plans;
    uint32_t known = n->wait_known[src] < count ? n->wait_known[src] : count;
    /* the packets before 'settled' need no look: nothing they wait for
     * has changed (a packet that moved took room, it freed none) */
    for (uint32_t i = n->settled[src]; i < count; n->settled[src] = ++i) {
      /* passed over: the packets whose plan found no room since room last
       * came free where it found none (most of a congested node's queue,
       * hence the tight loop) */
      uint32_t from = i;
      if (GT_OPT_WAIT_RECORDS && i < known)
        i = pass_over(place, plans, i, known);
      WORK_ADD(n, scanned, i - from);
      WORK_ADD(n, wait_memo, i - from);
      if (i == count) {
        n->settled[src] = i;
        break;
      }
      WORK_ADD(n, scanned, 1);
      unsigned pid = i < known ? place[i] : n->nplans;
      if (pid != n->nplans) {
        if (!wait_fits(n, &n->plans[pid]))
          continue;
      } else if (fails == MAX_FAILED_TRIES) {
        n->settled[src] = i;
        untried = 1;
        break; /* the rest next step, its records with them */
      }
      n->plan_ready = 0;
      if (try_input(n, src, i)) {
        n->settled[src] = i;
        n->rr = (uint8_t)NEXT_RR;
        return 1;
      }
      fails++;
      wait_record(n, src, i);
    }
  }
  if (!waiting)
    return 0;
  return untried ? -2 : -1;
#undef NEXT_RR
}

const gt_node_work *gt_node_work_of(const gt_node *n) {
#if GT_OPT_WORK_COUNTERS
  return &n->work;
#else
  static const gt_node_work none; /* nothing counted: every counter 0 */
  (void)n;
  return &none;
#endif
}

int gt_node_step(gt_node *n) {
  int did = 0;
  WORK_ADD(n, steps, 1);
  if (gt_port_host_restarted(n->port))
    n->readback = 0; /* a new host: the read-back it did not ask for is over */
  /* a read-back in progress answers its request first: the next host
   * message waits until PIXELS_END has gone */
  if (n->readback) {
    if (gt_port_host_room(n->port)) {
      send_pixels(n);
      did = 1;
    }
  } else if (gt_port_host_room(n->port)) {
    /* a host message only when an answer could go at once */
    const uint8_t *m;
    int len = gt_port_host_peek(n->port, &m);
    if (len > 0 && handle_host(n, m, (uint32_t)len)) {
      gt_port_host_done(n->port);
      WORK_ADD(n, host_msgs, 1);
      WORK_ADD(n, host_bytes, (uint32_t)len);
      did = 1;
    } else if (len < 0) {
      send_error(n, 0, GT_ESHORT); /* too long for the node: dropped, say so */
    }
  }
  if (!n->configured) {
    if (n->discard_input)
      for (int l = 0; l < GT_LINKS; l++)
        while (gt_port_rx_count(n->port, l)) {
          gt_port_rx_remove(n->port, l, 0);
          input_removed(n, (unsigned)l, 0);
          did = 1;
        }
    return did ? GT_STEP_WORKED : GT_STEP_IDLE;
  }
  int taken = take_input(n);
  if (taken > 0)
    return GT_STEP_WORKED;
  if (n->started && n->next_pixel < n->npixels && n->selfq_count < SELFQ_LOW_WATER &&
      links_have_room(n) && generate_primary(n))
    return GT_STEP_WORKED;
  if (did)
    return GT_STEP_WORKED;
  if (taken == -2)
    return GT_STEP_TRYING;
  return taken == -1 || (n->started && n->next_pixel < n->npixels) ? GT_STEP_BLOCKED : GT_STEP_IDLE;
}
