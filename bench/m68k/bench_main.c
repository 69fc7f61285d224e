/*
 * bench_main.c - the 68000 cycle benchmark image (bench/m68k/run_bench.py
 * drives it under machine68k, a Musashi core).
 *
 * Freestanding: crt0.S, the arithmetic helpers (libgcc68k.c, mulsi3.S)
 * and m68k.ld come from firmware/port/m68k, so the kernels are timed with
 * exactly the code the node links. There is no operating system: the
 * driver runs crt0 once (it clears .bss and calls main, which returns at
 * once), then calls bench_setup, bench_node_setup and bench_run directly,
 * each with a return address that points at an A-line trap, and reads the
 * cycles Musashi counted from the call to the trap.
 *
 * Inputs come from the driver through bench_tape (int32 words, fixed
 * seeds in run_bench.py); bench68k.h gives the layout. bench_setup turns
 * them into the firmware's own structures (gt_ray, gt_surface, packets)
 * and into the float kernels' structures, runs every kernel once on
 * every input and leaves the answers in bench_res for the driver to
 * check (fixed point against float against a double-precision answer).
 *
 * Timing (bench_run): a kernel runs k times in one loop over its inputs;
 * the same loop around an empty function of the same signature is timed
 * too, and the driver divides the difference by k. So a cost is the
 * kernel's own cycles from its first instruction to its rts, without the
 * loop, the argument pushes or the jsr.
 *
 * The node benchmark is a whole gt_node (gt_node_init, configured and
 * loaded through its host link exactly as the host does it) over a fake
 * in-memory port: packets arrive from an array, sent packets are copied
 * into a per-link buffer and counted. A timed node step is one
 * gt_node_step call, i.e. everything the firmware does for one packet:
 * polling its inputs, decoding, the surface tests, the volume exit,
 * shading and planning, encoding and handing the result to the port.
 */
#include <stddef.h>
#include <stdint.h>

#include "bench68k.h"
#include "gt_geom.h"
#include "gt_hostmsg.h"
#include "gt_isqrt.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_wire.h"
#include "softfloat68k.h"

/* noipa: the timed loops and the empty kernels must stay real calls
 * through a function pointer. Without it gcc may clone a loop for the
 * one kernel it is called with, inline the kernel into it, or see that
 * the empty kernel returns 0 and drop the call, and the subtraction would
 * no longer compare like with like. */
#define NOIPA __attribute__((noipa))

int main(int argc, char **argv);
int32_t bench_setup(void);
int32_t bench_node_setup(void);
uint32_t bench_run(uint32_t c, uint32_t group, uint32_t first, uint32_t count, uint32_t k);

/* ---- shared with the driver (found by symbol name) ---- */
int32_t bench_tape[BENCH_TAPE_WORDS];
int32_t bench_res[BENCH_NGROUPS][BENCH_M][BENCH_RES_WORDS];
int32_t bench_group_count[BENCH_NGROUPS];
uint32_t bench_stats[BENCH_S_WORDS];
uint8_t bench_hostmsg[512];

/* ---- tape reading ---- */
static const int32_t *tp, *tp_end;
static int tape_bad;

static int32_t rd(void) {
  if (tp >= tp_end) {
    tape_bad = 1;
    return 0;
  }
  return *tp++;
}

/* ---- kernel inputs in the firmware's and the float kernels' forms ---- */
#define NGEOM (BENCH_G_EXIT + 1) /* the groups with rays (and surfaces) */
#define VPOOL 3072

static gt_ray k_ray[NGEOM][BENCH_M];
static gt_surface k_surf[NGEOM][BENCH_M];
static bf_ray f_ray[NGEOM][BENCH_M];
static bf_surf f_surf[NGEOM][BENCH_M];
static gt_coord k_vpool[VPOOL][3];
static float f_vpool[VPOOL][3];
static unsigned vpool_used;

static uint8_t exit_dims[3], exit_cell[3];
/* the cell's faces, as a node keeps its own from CONFIG (gt_cell_exit_box) */
static gt_pos exit_box[6];
static gt_ray_packet w_pkt[BENCH_M];
static uint8_t w_bytes[BENCH_M][GT_RAY_PACKET_BYTES];
static uint64_t q_val[BENCH_M];
static gt_camera eye_cam;
static uint16_t eye_px[BENCH_M][2];
static float sf_a[BENCH_M], sf_b[BENCH_M];
static int64_t di_ma[BENCH_M], di_mb[BENCH_M], di_n[BENCH_M], di_d[BENCH_M];

static float float_from_bits(uint32_t u) {
  union {
    uint32_t u;
    float f;
  } b;
  b.u = u;
  return b.f;
}

static uint32_t bits_from_float(float f) {
  union {
    uint32_t u;
    float f;
  } b;
  b.f = f;
  return b.u;
}

/* A traced ray as the firmware holds it, and the same ray for the float
 * kernels (origin in array units, direction = Q1.14 / 16384). */
static void read_ray(gt_ray *r, bf_ray *fr) {
  r->kind = GT_RAY_PRIMARY;
  r->depth = 1;
  r->light = 0;
  r->route = GT_ROUTE_TRACE;
  r->px = 0;
  r->py = 0;
  for (int a = 0; a < 3; a++)
    r->origin[a] = (gt_coord)rd();
  for (int a = 0; a < 3; a++)
    r->dir[a] = (gt_dirc)rd();
  for (int a = 0; a < 3; a++)
    r->weight[a] = 255;
  for (int a = 0; a < 3; a++) {
    fr->o[a] = (float)r->origin[a];
    fr->d[a] = (float)r->dir[a] / 16384.0f;
  }
}

static int read_sphere(gt_surface *s, bf_surf *fs) {
  s->kind = GT_SURF_SPHERE;
  s->material = 0;
  s->nverts = 0;
  s->id = 1;
  for (int a = 0; a < 3; a++)
    s->center[a] = (gt_coord)rd();
  s->radius = (gt_coord)rd();
  s->verts = 0;
  for (int a = 0; a < 3; a++)
    fs->c[a] = (float)s->center[a];
  fs->r = (float)s->radius;
  fs->verts = 0;
  return 0;
}

static int read_polygon(gt_surface *s, bf_surf *fs) {
  s->kind = GT_SURF_POLYGON;
  s->material = 0;
  s->id = 1;
  for (int a = 0; a < 3; a++)
    s->normal[a] = (gt_dirc)rd();
  s->offset = rd();
  unsigned n = (unsigned)rd();
  if (n < 3 || n > BENCH_MAXV || vpool_used + n > VPOOL)
    return -1;
  s->nverts = (uint8_t)n;
  s->verts = &k_vpool[vpool_used];
  fs->verts = (const float(*)[3])f_vpool[vpool_used];
  for (unsigned k = 0; k < n; k++)
    for (int a = 0; a < 3; a++) {
      k_vpool[vpool_used + k][a] = (gt_coord)rd();
      f_vpool[vpool_used + k][a] = (float)k_vpool[vpool_used + k][a];
    }
  vpool_used += n;
  gt_polygon_axes(s); /* the dominant plane, as gt_unpack_surface sets it */
  for (int a = 0; a < 3; a++)
    fs->n[a] = (float)s->normal[a] / 16384.0f;
  fs->offset = (float)s->offset / 16384.0f;
  fs->nverts = s->nverts;
  fs->axis_u = s->axis_u;
  fs->axis_v = s->axis_v;
  return 0;
}

static int32_t pack_step(const int8_t st[3]) {
  return (int32_t)((uint8_t)st[0] | ((uint32_t)(uint8_t)st[1] << 8) |
                   ((uint32_t)(uint8_t)st[2] << 16));
}

/* Read the kernel tape, build every input, run every kernel once on it
 * and record the answers. Returns 0, or a negative code for a bad tape. */
int32_t bench_setup(void) {
  tp = bench_tape;
  tp_end = bench_tape + BENCH_TAPE_WORDS;
  tape_bad = 0;
  vpool_used = 0;
  if (rd() != BENCH_TAPE_MAGIC)
    return -1;
  for (int a = 0; a < 3; a++)
    exit_dims[a] = (uint8_t)rd();
  for (int a = 0; a < 3; a++)
    exit_cell[a] = (uint8_t)rd();
  for (int a = 0; a < 3; a++) {
    exit_box[a] = gt_cell_lo(exit_cell[a], exit_dims[a]);
    exit_box[3 + a] = gt_cell_lo(exit_cell[a] + 1u, exit_dims[a]);
  }
  eye_cam.width = (uint16_t)rd();
  eye_cam.height = (uint16_t)rd();
  for (int a = 0; a < 3; a++)
    eye_cam.eye[a] = rd();
  for (int a = 0; a < 3; a++)
    eye_cam.forward[a] = rd();
  for (int a = 0; a < 3; a++)
    eye_cam.right[a] = rd();
  for (int a = 0; a < 3; a++)
    eye_cam.down[a] = rd();

  for (int g = 0; g < BENCH_NGROUPS; g++) {
    int32_t m = rd();
    if (m < 0 || m > BENCH_M)
      return -2;
    bench_group_count[g] = m;
    for (int32_t j = 0; j < m; j++) {
      int32_t *res = bench_res[g][j];
      if (g <= BENCH_G_SPH_BEHIND || (g >= BENCH_G_TRI_HIT && g < BENCH_G_EXIT)) {
        gt_ray *r = &k_ray[g][j];
        gt_surface *s = &k_surf[g][j];
        bf_ray *fr = &f_ray[g][j];
        bf_surf *fs = &f_surf[g][j];
        gt_tval t = 0;
        float ft = 0.0f;
        int hit, fhit;
        read_ray(r, fr);
        if (g <= BENCH_G_SPH_BEHIND) {
          read_sphere(s, fs);
          hit = gt_hit_sphere(r, s, GT_T_EPS, &t);
          fhit = bf_hit_sphere(fr, fs, (float)GT_T_EPS, &ft);
        } else {
          if (read_polygon(s, fs) < 0)
            return -3;
          hit = gt_hit_polygon(r, s, GT_T_EPS, &t);
          fhit = bf_hit_polygon(fr, fs, (float)GT_T_EPS, &ft);
        }
        res[0] = hit;
        res[1] = hit ? t : 0;
        res[2] = fhit;
        res[3] = fhit ? (int32_t)bits_from_float(ft) : 0;
      } else if (g == BENCH_G_EXIT) {
        int8_t step[3];
        read_ray(&k_ray[g][j], &f_ray[g][j]);
        res[0] = gt_cell_exit(&k_ray[g][j], exit_dims, exit_cell, step);
        res[1] = pack_step(step);
        int8_t step_box[3]; /* the node's form gives the same */
        if (gt_cell_exit_box(&k_ray[g][j], exit_box, step_box) != res[0] ||
            pack_step(step_box) != res[1])
          res[1] = -1;
      } else if (g == BENCH_G_WIRE) {
        gt_ray_packet *p = &w_pkt[j], back;
        p->kind = (uint8_t)rd();
        p->depth = (uint8_t)rd();
        p->light = (uint8_t)rd();
        p->route = (uint8_t)rd();
        p->px = (uint16_t)rd();
        p->py = (uint16_t)rd();
        for (int a = 0; a < 3; a++)
          p->origin[a] = (uint16_t)rd();
        for (int a = 0; a < 3; a++)
          p->dir[a] = (int16_t)rd();
        for (int a = 0; a < 3; a++)
          p->intensity[a] = (uint8_t)rd();
        res[0] = gt_ray_encode(p, w_bytes[j]);
        res[1] = gt_ray_decode(w_bytes[j], GT_RAY_PACKET_BYTES, &back);
        /* round trip: every field back as it went in */
        res[2] = back.kind == p->kind && back.depth == p->depth && back.light == p->light &&
                 back.route == p->route && back.px == p->px && back.py == p->py;
        for (int a = 0; a < 3; a++)
          res[2] &= back.origin[a] == p->origin[a] && back.dir[a] == p->dir[a] &&
                    back.intensity[a] == p->intensity[a];
        res[3] = (int32_t)gt_get_u32(w_bytes[j]);
      } else if (g == BENCH_G_ISQRT) {
        uint32_t hi = (uint32_t)rd(), lo = (uint32_t)rd();
        q_val[j] = ((uint64_t)hi << 32) | lo;
        res[0] = (int32_t)gt_isqrt64(q_val[j]);
      } else if (g == BENCH_G_EYE) {
        gt_ray r;
        eye_px[j][0] = (uint16_t)rd();
        eye_px[j][1] = (uint16_t)rd();
        res[0] = gt_eye_ray(&eye_cam, eye_px[j][0], eye_px[j][1], &r);
        res[1] = (int32_t)(((uint32_t)(uint16_t)r.dir[0] << 16) | (uint16_t)r.dir[1]);
        res[2] = r.dir[2];
        res[3] = (int32_t)(((uint32_t)r.origin[0] << 16) | r.origin[1]);
      } else if (g == BENCH_G_SF) {
        sf_a[j] = float_from_bits((uint32_t)rd());
        sf_b[j] = float_from_bits((uint32_t)rd());
        res[0] = (int32_t)bits_from_float(sf_a[j] * sf_b[j]);
      } else if (g == BENCH_G_DI) {
        di_ma[j] = rd();
        di_mb[j] = rd();
        uint32_t hi = (uint32_t)rd(), lo = (uint32_t)rd();
        di_n[j] = (int64_t)(((uint64_t)hi << 32) | lo);
        di_d[j] = rd();
        int64_t p = di_ma[j] * di_mb[j], q = di_n[j] / di_d[j];
        res[0] = (int32_t)(uint32_t)((uint64_t)p >> 32);
        res[1] = (int32_t)(uint32_t)p;
        res[2] = (int32_t)(uint32_t)((uint64_t)q >> 32);
        res[3] = (int32_t)(uint32_t)q;
      }
      if (tape_bad)
        return -4;
    }
  }
  return 0;
}

/* ---------------- timed loops ----------------
 * Each walks its inputs with a pointer (no index multiply) and cycles
 * back to the first after `count`; the kernel is called through the
 * pointer fn, which is either the real kernel or its empty twin. */

/* the kernels as the node's search calls them (gt_hit_*_within), with
 * no bound nearer than GT_T_MAX */
typedef int (*hit_fn)(const gt_ray *, const gt_surface *, gt_tval, gt_tval, gt_tval *);
typedef int (*fhit_fn)(const bf_ray *, const bf_surf *, float, float *);

NOIPA static int nop_hit(const gt_ray *r, const gt_surface *s, gt_tval tmin, gt_tval tmax,
                         gt_tval *t) {
  (void)r, (void)s, (void)tmin, (void)tmax, (void)t;
  return 0;
}

NOIPA static uint32_t loop_hit(hit_fn fn, const gt_ray *rays, const gt_surface *surfs,
                               uint32_t count, uint32_t k, gt_tval tmax) {
  const gt_ray *r = rays, *rend = rays + count;
  const gt_surface *s = surfs;
  uint32_t hits = 0;
  gt_tval t;
  while (k--) {
    hits += (uint32_t)fn(r, s, GT_T_EPS, tmax, &t);
    r++;
    s++;
    if (r == rend) {
      r = rays;
      s = surfs;
    }
  }
  return hits;
}

NOIPA static int nop_fhit(const bf_ray *r, const bf_surf *s, float tmin, float *t) {
  (void)r, (void)s, (void)tmin, (void)t;
  return 0;
}

NOIPA static uint32_t loop_fhit(fhit_fn fn, const bf_ray *rays, const bf_surf *surfs,
                                uint32_t count, uint32_t k) {
  const bf_ray *r = rays, *rend = rays + count;
  const bf_surf *s = surfs;
  uint32_t hits = 0;
  float t;
  while (k--) {
    hits += (uint32_t)fn(r, s, 16.0f, &t);
    r++;
    s++;
    if (r == rend) {
      r = rays;
      s = surfs;
    }
  }
  return hits;
}

typedef gt_tval (*exit_fn)(const gt_ray *, const gt_pos *, int8_t *);

NOIPA static gt_tval nop_exit(const gt_ray *r, const gt_pos *box, int8_t *st) {
  (void)r, (void)box, (void)st;
  return 0;
}

NOIPA static uint32_t loop_exit(exit_fn fn, const gt_ray *rays, uint32_t count, uint32_t k) {
  const gt_ray *r = rays, *rend = rays + count;
  uint32_t sum = 0;
  int8_t step[3];
  while (k--) {
    sum += (uint32_t)fn(r, exit_box, step);
    if (++r == rend)
      r = rays;
  }
  return sum;
}

typedef int (*enc_fn)(const gt_ray_packet *, uint8_t *);
typedef int (*dec_fn)(const uint8_t *, size_t, gt_ray_packet *);

NOIPA static int nop_encode(const gt_ray_packet *p, uint8_t *out) {
  (void)p, (void)out;
  return 0;
}

NOIPA static int nop_decode(const uint8_t *buf, size_t len, gt_ray_packet *p) {
  (void)buf, (void)len, (void)p;
  return 0;
}

NOIPA static uint32_t loop_encode(enc_fn fn, const gt_ray_packet *pk, uint32_t count, uint32_t k) {
  const gt_ray_packet *p = pk, *pend = pk + count;
  uint8_t out[GT_RAY_PACKET_BYTES];
  uint32_t sum = 0;
  while (k--) {
    sum += (uint32_t)fn(p, out);
    if (++p == pend)
      p = pk;
  }
  return sum;
}

NOIPA static uint32_t loop_decode(dec_fn fn, const uint8_t (*bytes)[GT_RAY_PACKET_BYTES],
                                  uint32_t count, uint32_t k) {
  const uint8_t(*b)[GT_RAY_PACKET_BYTES] = bytes, (*bend)[GT_RAY_PACKET_BYTES] = bytes + count;
  gt_ray_packet p;
  uint32_t sum = 0;
  while (k--) {
    sum += (uint32_t)fn(*b, GT_RAY_PACKET_BYTES, &p);
    if (++b == bend)
      b = bytes;
  }
  return sum;
}

typedef uint32_t (*isqrt_fn)(uint64_t);

NOIPA static uint32_t nop_isqrt(uint64_t x) {
  (void)x;
  return 0;
}

NOIPA static uint32_t loop_isqrt(isqrt_fn fn, const uint64_t *v, uint32_t count, uint32_t k) {
  const uint64_t *p = v, *pend = v + count;
  uint32_t sum = 0;
  while (k--) {
    sum += fn(*p);
    if (++p == pend)
      p = v;
  }
  return sum;
}

typedef int (*eye_fn)(const gt_camera *, unsigned, unsigned, gt_ray *);

NOIPA static int nop_eye(const gt_camera *c, unsigned i, unsigned j, gt_ray *r) {
  (void)c, (void)i, (void)j, (void)r;
  return 0;
}

NOIPA static uint32_t loop_eye(eye_fn fn, const uint16_t (*px)[2], uint32_t count, uint32_t k) {
  const uint16_t(*p)[2] = px, (*pend)[2] = px + count;
  gt_ray r;
  uint32_t sum = 0;
  while (k--) {
    sum += (uint32_t)fn(&eye_cam, (*p)[0], (*p)[1], &r);
    if (++p == pend)
      p = px;
  }
  return sum;
}

typedef float (*sf2_fn)(float, float);
typedef float (*sf1_fn)(float);
typedef int (*sfcmp_fn)(float, float);

NOIPA static float nop_sf2(float a, float b) {
  (void)b;
  return a;
}

NOIPA static float nop_sf1(float a) {
  return a;
}

NOIPA static int nop_sfcmp(float a, float b) {
  (void)a, (void)b;
  return 0;
}

/* The float operands are passed and returned as bit patterns: with
 * -msoft-float that is all a float argument is, and `acc` keeps the
 * calls live without any float operation of the loop's own. */
NOIPA static uint32_t loop_sf2(sf2_fn fn, const float *a, const float *b, uint32_t count,
                               uint32_t k) {
  const float *p = a, *q = b, *pend = a + count;
  uint32_t acc = 0;
  while (k--) {
    acc ^= bits_from_float(fn(*p, *q));
    p++;
    q++;
    if (p == pend) {
      p = a;
      q = b;
    }
  }
  return acc;
}

NOIPA static uint32_t loop_sf1(sf1_fn fn, const float *a, uint32_t count, uint32_t k) {
  const float *p = a, *pend = a + count;
  uint32_t acc = 0;
  while (k--) {
    acc ^= bits_from_float(fn(*p));
    if (++p == pend)
      p = a;
  }
  return acc;
}

NOIPA static uint32_t loop_sfcmp(sfcmp_fn fn, const float *a, const float *b, uint32_t count,
                                 uint32_t k) {
  const float *p = a, *q = b, *pend = a + count;
  uint32_t acc = 0;
  while (k--) {
    acc += (uint32_t)fn(*p, *q);
    p++;
    q++;
    if (p == pend) {
      p = a;
      q = b;
    }
  }
  return acc;
}

/* the firmware's 64-bit helpers (firmware/port/m68k/libgcc68k.c) */
int64_t __muldi3(int64_t a, int64_t b);
int64_t __divdi3(int64_t a, int64_t b);
typedef int64_t (*di_fn)(int64_t, int64_t);

NOIPA static int64_t nop_di(int64_t a, int64_t b) {
  (void)b;
  return a;
}

NOIPA static uint32_t loop_di(di_fn fn, const int64_t *a, const int64_t *b, uint32_t count,
                              uint32_t k) {
  const int64_t *p = a, *q = b, *pend = a + count;
  uint32_t acc = 0;
  while (k--) {
    acc ^= (uint32_t)fn(*p, *q);
    p++;
    q++;
    if (p == pend) {
      p = a;
      q = b;
    }
  }
  return acc;
}

/* ---------------- the node and its fake port ---------------- */

/* The arena the board would give the node: its RAM minus the image
 * reserve (firmware/gt_config.h), as the simulator does. */
static uint8_t node_arena[GT_NODE_RAM_DEFAULT - GT_IMAGE_RESERVE] __attribute__((aligned(4)));
static gt_node *node;

static uint8_t pkt_pool[BENCH_NODE_MAXPKT][GT_RAY_PACKET_BYTES];
static uint8_t pkt_len[BENCH_NODE_MAXPKT];
static uint32_t npkt;

#define HOSTQ_BYTES 8192
static uint8_t hostq[HOSTQ_BYTES]; /* queued host messages: u16 length, bytes */

/* The packets of a run wait in one incoming mailbox; they are served
 * from a slice of pkt_pool whose length is a power of two, so moving to
 * the next one is an AND (a wrap-around test would cost a different
 * number of cycles on the step that wraps). */
struct gt_port {
  int link;                /* the link the queued packets arrive on (GT_LINKS: none) */
  uint32_t pending;        /* packets still waiting there */
  uint32_t first, mask;    /* served from pkt_pool[first .. first + mask], cycling */
  uint32_t next;           /* offset of the oldest waiting packet in that slice */
  uint32_t hq_len, hq_pos; /* host messages waiting in hostq */
  uint8_t txbuf[GT_LINKS][GT_RAY_PACKET_BYTES]; /* last packet sent on each link */
};

static gt_port port;

uint32_t bench_node_backlog;

/* The mailbox shows the packet to serve and at most bench_node_backlog
 * behind it, refilled as it is drained: every step of a run, the first
 * and a single timed one included, sees the same queue. (The node's
 * bookkeeping of waiting packets costs in proportion to the queue: with
 * all of a run's packets visible at once, a step of a long run cost 7%
 * more than one of a short run.) */
static uint32_t rx_visible(const gt_port *p) {
  return p->pending < bench_node_backlog + 1u ? p->pending : bench_node_backlog + 1u;
}

unsigned gt_port_rx_count(gt_port *p, int link) {
  return link == p->link ? rx_visible(p) : 0u;
}

unsigned gt_port_rx_ready(gt_port *p) {
  return (unsigned)p->link < GT_LINKS && rx_visible(p) ? 1u << p->link : 0u;
}

int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain) {
  if (link != p->link || i >= rx_visible(p))
    return GT_EINVAL;
  uint32_t j = (p->next + i) & p->mask;
  *bytes = pkt_pool[p->first + j];
  *len = pkt_len[p->first + j];
  *chain = 0;
  return GT_OK;
}

void gt_port_rx_remove(gt_port *p, int link, unsigned i) {
  if (link != p->link || p->pending == 0)
    return;
  if (i != 0) /* the pool slice cycles, so only "the oldest" is modelled */
    bench_stats[BENCH_S_RX_ODD]++;
  p->pending--;
  p->next = (p->next + 1) & p->mask;
}

int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len) {
  (void)p, (void)link, (void)cls, (void)len;
  return 1; /* the neighbours always have room: only this node is timed */
}

/* A mailbox write: copy the packet into the link's buffer, as a board
 * port copies it into the dual-ported RAM, and count it. */
int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain) {
  (void)cls, (void)chain;
  if (link < 0 || link >= GT_LINKS || len == 0)
    return GT_EINVAL;
  int type = bytes[0] >> 6;
  if (type == GT_PKT_SETUP) {
    bench_stats[BENCH_S_TX_SETUP]++;
    return GT_OK;
  }
  if (len > GT_RAY_PACKET_BYTES)
    return GT_EINVAL;
  uint8_t *d = p->txbuf[link];
  for (size_t i = 0; i < len; i++)
    d[i] = bytes[i];
  bench_stats[(type == GT_PKT_RAY ? BENCH_S_TX_RAY : BENCH_S_TX_RET) + (unsigned)link]++;
  return GT_OK;
}

unsigned gt_port_changed(gt_port *p) {
  (void)p;
  return 0; /* every packet is there before the run: nothing "arrives" */
}

/* Host messages are read in place from hostq, one at a time, as a port's
 * link layer hands them over (gt_port.h). */
int gt_port_host_peek(gt_port *p, const uint8_t **msg) {
  if (p->hq_pos >= p->hq_len)
    return 0;
  uint32_t len = ((uint32_t)hostq[p->hq_pos] << 8) | hostq[p->hq_pos + 1];
  *msg = hostq + p->hq_pos + 2;
  return (int)len;
}

void gt_port_host_done(gt_port *p) {
  if (p->hq_pos >= p->hq_len)
    return;
  uint32_t len = ((uint32_t)hostq[p->hq_pos] << 8) | hostq[p->hq_pos + 1];
  p->hq_pos += 2 + len;
}

int gt_port_host_restarted(gt_port *p) {
  (void)p;
  return 0;
}

int gt_port_host_room(gt_port *p) {
  (void)p;
  return 1; /* answers go to bench_hostmsg at once */
}

void gt_port_get_info(gt_port *p, gt_port_info *info) {
  (void)p;
  info->node_ram = GT_NODE_RAM_DEFAULT;
  info->mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  info->link_mask = 0x3f;
  info->cpu = GT_CPU_M68000;
  info->max_depth = GT_MAX_DEPTH_DEFAULT;
}

unsigned gt_port_host_stats(gt_port *p, uint32_t *out, unsigned cap) {
  (void)p, (void)out, (void)cap;
  return 0;
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  (void)p;
  if (gt_hm_type(msg, len) == GT_H_ERROR)
    bench_stats[BENCH_S_HOST_ERRORS]++;
  size_t n = len < sizeof bench_hostmsg ? len : sizeof bench_hostmsg;
  for (size_t i = 0; i < n; i++)
    bench_hostmsg[i] = msg[i];
  bench_stats[BENCH_S_HOST_LEN] = (uint32_t)len;
  return GT_OK;
}

/* Queue one host message; returns its payload pointer (after the type
 * byte's position is fixed by the caller) or NULL if the queue is full. */
static uint8_t *hostq_add(uint32_t len) {
  if (port.hq_len + 2 + len > HOSTQ_BYTES)
    return 0;
  uint8_t *m = hostq + port.hq_len;
  m[0] = (uint8_t)(len >> 8);
  m[1] = (uint8_t)len;
  port.hq_len += 2 + len;
  return m + 2;
}

static uint8_t scratch[GT_RECORD_MAX + 8];

/* Records start from all-zero copies, so a field the firmware adds later
 * (and this file does not know) is 0 rather than stack garbage. */
static const gt_surface zero_surface;
static const gt_material zero_material;
static const gt_light zero_light;
static const gt_ray zero_ray;
static const gt_hm_config zero_config;

/* Queue a message the codec wrote into scratch (its length, or its
 * refusal). */
static int hostq_put(int len) {
  uint8_t *m = len > 0 ? hostq_add((uint32_t)len) : 0;
  if (!m)
    return -1;
  for (int i = 0; i < len; i++)
    m[i] = scratch[i];
  return 0;
}

/* Queue a set-up record message (MATERIAL, LIGHT, SURFACE) whose record
 * gt_pack_* wrote into scratch (its length, or its refusal). */
static int hostq_record(unsigned type, int rec_len) {
  if (rec_len <= 0)
    return -1;
  uint32_t len = GT_HM_RECORD_HEADER_BYTES + (uint32_t)rec_len;
  uint8_t *m = hostq_add(len);
  return m && gt_hm_record_encode(type, scratch, (size_t)rec_len, m, len) == (int)len ? 0 : -1;
}

static int node_run_host_queue(void) {
  uint32_t steps = 0;
  while (port.hq_pos < port.hq_len || steps == 0) {
    int rc = gt_node_step(node);
    steps++;
    if (rc == GT_STEP_IDLE && port.hq_pos >= port.hq_len)
      break;
    if (steps > 100000u)
      return -1;
  }
  /* let anything the set-up left in the node's own queue settle */
  while (gt_node_step(node) != GT_STEP_IDLE && steps < 200000u)
    steps++;
  bench_stats[BENCH_S_SETUP_STEPS] += steps;
  return 0;
}

/* Read a node configuration from the tape, configure and load a fresh
 * node through its host link (CONFIG, MATERIAL, LIGHT, SURFACE records,
 * SETUP_END: what host/gt_render.c sends), and build the packets of the
 * timed runs. Returns the number of packets, or a negative code. */
int32_t bench_node_setup(void) {
  tp = bench_tape;
  tp_end = bench_tape + BENCH_TAPE_WORDS;
  tape_bad = 0;
  for (unsigned i = 0; i < BENCH_S_WORDS; i++)
    bench_stats[i] = 0;
  port.link = -1;
  port.pending = 0;
  port.hq_len = 0;
  port.hq_pos = 0;
  if (rd() != BENCH_NODE_TAPE_MAGIC)
    return -1;
  node = gt_node_init(node_arena, sizeof node_arena, &port);
  if (!node)
    return -2;

  gt_hm_config cfg = zero_config;
  for (int a = 0; a < 3; a++)
    cfg.cell[a] = (uint8_t)rd();
  for (int a = 0; a < 3; a++)
    cfg.dims[a] = (uint8_t)rd();
  cfg.width = (uint16_t)rd();
  cfg.height = (uint16_t)rd();
  cfg.max_depth = (uint8_t)rd();
  cfg.ambient = (uint16_t)rd();
  for (int c = 0; c < 3; c++)
    cfg.background[c] = (uint16_t)rd();
  uint32_t nmat = (uint32_t)rd();
  if (nmat == 0 || nmat > BENCH_NODE_MAXMAT)
    return -3;
  gt_material mats[BENCH_NODE_MAXMAT];
  for (uint32_t i = 0; i < nmat; i++) {
    mats[i] = zero_material;
    for (int c = 0; c < 3; c++)
      mats[i].color[c] = (gt_coef)rd();
    mats[i].kd = (gt_coef)rd();
    mats[i].ks = (gt_coef)rd();
    mats[i].t = (gt_coef)rd();
    mats[i].shine = (uint16_t)rd();
    mats[i].ior = (uint16_t)rd();
  }
  uint32_t nl = (uint32_t)rd();
  if (nl > GT_MAX_LIGHTS)
    return -4;
  gt_light lights[GT_MAX_LIGHTS];
  for (uint32_t i = 0; i < nl; i++) {
    lights[i] = zero_light;
    for (int a = 0; a < 3; a++)
      lights[i].pos[a] = rd();
    for (int c = 0; c < 3; c++)
      lights[i].color[c] = (gt_coef)rd();
  }
  cfg.nlights = (uint8_t)nl;
  cfg.nmaterials = (uint16_t)nmat;
  cfg.mailbox_bytes = 4096; /* the Calgary board's 4 KB mailbox */
  /* no octree: these benchmarks price a pass that tests every surface */
  cfg.flags = GT_CONFIG_FLAG_NO_ACCEL;
  if (hostq_put(gt_hm_config_encode(&cfg, scratch, sizeof scratch)) < 0)
    return -5;
  for (uint32_t i = 0; i < nmat; i++)
    if (hostq_record(GT_H_MATERIAL, gt_pack_material(i, &mats[i], scratch, sizeof scratch)) < 0)
      return -6;
  for (uint32_t i = 0; i < nl; i++)
    if (hostq_record(GT_H_LIGHT, gt_pack_light(i, &lights[i], scratch, sizeof scratch)) < 0)
      return -7;
  uint32_t nsurf = (uint32_t)rd();
  if (nsurf > BENCH_NODE_MAXSURF)
    return -8;
  for (uint32_t i = 0; i < nsurf; i++) {
    gt_surface s = zero_surface;
    gt_coord verts[BENCH_NODE_MAXV][3];
    s.kind = (uint8_t)rd();
    s.material = (uint8_t)rd();
    s.id = (uint32_t)rd();
    s.verts = 0;
    s.nverts = 0;
    if (s.kind == GT_SURF_SPHERE) {
      for (int a = 0; a < 3; a++)
        s.center[a] = (gt_coord)rd();
      s.radius = (gt_coord)rd();
    } else {
      for (int a = 0; a < 3; a++)
        s.normal[a] = (gt_dirc)rd();
      s.offset = rd();
      uint32_t n = (uint32_t)rd();
      if (n < 3 || n > BENCH_NODE_MAXV)
        return -9;
      s.nverts = (uint8_t)n;
      for (uint32_t k = 0; k < n; k++)
        for (int a = 0; a < 3; a++)
          verts[k][a] = (gt_coord)rd();
      s.verts = verts;
    }
    if (hostq_record(GT_H_SURFACE, gt_pack_surface(&s, scratch, sizeof scratch)) < 0)
      return -10;
  }
  if (hostq_put(gt_hm_request_encode(GT_H_SETUP_END, scratch, sizeof scratch)) < 0)
    return -11;

  npkt = (uint32_t)rd();
  if (npkt > BENCH_NODE_MAXPKT)
    return -12;
  for (uint32_t i = 0; i < npkt; i++) {
    int type = rd(), len;
    if (type == GT_PKT_RAY) {
      gt_ray r = zero_ray;
      r.kind = (uint8_t)rd();
      r.depth = (uint8_t)rd();
      r.light = (uint8_t)rd();
      r.route = (uint8_t)rd();
      r.px = (uint16_t)rd();
      r.py = (uint16_t)rd();
      for (int a = 0; a < 3; a++)
        r.origin[a] = (gt_coord)rd();
      for (int a = 0; a < 3; a++)
        r.dir[a] = (gt_dirc)rd();
      for (int a = 0; a < 3; a++)
        r.weight[a] = (gt_weight)rd();
      len = gt_pack_ray(&r, pkt_pool[i]);
    } else {
      gt_ret t;
      t.px = (uint16_t)rd();
      t.py = (uint16_t)rd();
      for (int c = 0; c < 3; c++)
        t.value[c] = (gt_rlight)rd();
      len = gt_pack_ret(&t, pkt_pool[i]);
    }
    if (len <= 0)
      return -13;
    pkt_len[i] = (uint8_t)len;
  }
  if (tape_bad)
    return -14;
  if (node_run_host_queue() < 0)
    return -15;
  return (int32_t)npkt;
}

typedef int (*step_fn)(gt_node *);

NOIPA static int nop_step(gt_node *n) {
  (void)n;
  return 0;
}

/* bench_node_backlog (above, set by the driver): packets left waiting
 * behind the k a run serves, so that every step, the last of a run and a
 * single timed step included, serves a node with a queue. */

NOIPA static uint32_t loop_step(step_fn fn, int link, uint32_t first, uint32_t count, uint32_t k) {
  port.link = link;
  port.first = first;
  port.mask = count - 1;
  port.next = 0;
  port.pending = k + bench_node_backlog;
  int last = 0;
  while (k--)
    last = fn(node);
  bench_stats[BENCH_S_LAST_STEP] = (uint32_t)last;
  uint32_t left = port.pending - bench_node_backlog;
  port.pending = 0;
  return left;
}

static uint32_t sf_check(uint32_t op, uint32_t n) {
  int32_t *t = bench_tape;
  if (n > BENCH_TAPE_WORDS / 2)
    return 1;
  for (uint32_t i = 0; i < n; i++, t += 2) {
    float a = float_from_bits((uint32_t)t[0]), b = float_from_bits((uint32_t)t[1]), r = 0.0f;
    uint32_t out = 0;
    switch (op) {
    case BENCH_SF_ADD:
      r = a + b;
      break;
    case BENCH_SF_SUB:
      r = a - b;
      break;
    case BENCH_SF_MUL:
      r = a * b;
      break;
    case BENCH_SF_DIV:
      r = a / b;
      break;
    case BENCH_SF_SQRT:
      r = sqrtf(a);
      break;
    case BENCH_SF_CMP:
      out = (uint32_t)(a < b) | (uint32_t)(a <= b) << 1 | (uint32_t)(a > b) << 2 |
            (uint32_t)(a >= b) << 3 | (uint32_t)(a == b) << 4 | (uint32_t)(a != b) << 5;
      break;
    case BENCH_SF_I2F:
      r = (float)t[0];
      break;
    case BENCH_SF_F2I:
      out = (uint32_t)(int32_t)a;
      break;
    default:
      return 2;
    }
    if (op != BENCH_SF_CMP && op != BENCH_SF_F2I)
      out = bits_from_float(r);
    t[0] = (int32_t)out;
  }
  return 0;
}

/* A node step and its empty twin take exactly the same path up to the
 * call (one range test, one table load): a hit is timed as a single step,
 * so its cost is cycles(step, k = 1) - cycles(empty, k = 1) and must not
 * include a difference in dispatch. The kernel loops need no such care:
 * the driver times them at two loop lengths and takes the slope. */
static step_fn const step_fns[2] = {nop_step, gt_node_step};

uint32_t bench_run(uint32_t c, uint32_t group, uint32_t first, uint32_t count, uint32_t k) {
  uint32_t g = group < NGEOM ? group : 0;
  if (c - BENCH_C_NOP_STEP < 2u) {
    /* group: the link the packets wait on; GT_LINKS = none (idle steps) */
    if (!node || count == 0 || (count & (count - 1)) != 0 || first + count > npkt ||
        group > GT_LINKS)
      return 0xFFFFFFFFu;
    return loop_step(step_fns[c - BENCH_C_NOP_STEP], (int)group, first, count, k);
  }
  if (count == 0 ||
      ((c < BENCH_C_NOP_STEP || c == BENCH_C_FIX_POLYGON_NEAR) && first + count > BENCH_M))
    return 0xFFFFFFFFu;
  switch (c) {
  case BENCH_C_NOP_HIT:
    return loop_hit(nop_hit, &k_ray[g][first], &k_surf[g][first], count, k, GT_T_MAX);
  case BENCH_C_FIX_SPHERE:
    return loop_hit(gt_hit_sphere_within, &k_ray[g][first], &k_surf[g][first], count, k, GT_T_MAX);
  case BENCH_C_FIX_POLYGON:
    return loop_hit(gt_hit_polygon_within, &k_ray[g][first], &k_surf[g][first], count, k, GT_T_MAX);
  case BENCH_C_FIX_POLYGON_NEAR:
    return loop_hit(gt_hit_polygon_within, &k_ray[g][first], &k_surf[g][first], count, k,
                    GT_T_EPS + 1);
  case BENCH_C_NOP_FHIT:
    return loop_fhit(nop_fhit, &f_ray[g][first], &f_surf[g][first], count, k);
  case BENCH_C_FLT_SPHERE:
    return loop_fhit(bf_hit_sphere, &f_ray[g][first], &f_surf[g][first], count, k);
  case BENCH_C_FLT_POLYGON:
    return loop_fhit(bf_hit_polygon, &f_ray[g][first], &f_surf[g][first], count, k);
  case BENCH_C_NOP_EXIT:
    return loop_exit(nop_exit, &k_ray[BENCH_G_EXIT][first], count, k);
  case BENCH_C_EXIT:
    return loop_exit(gt_cell_exit_box, &k_ray[BENCH_G_EXIT][first], count, k);
  case BENCH_C_NOP_ENCODE:
    return loop_encode(nop_encode, &w_pkt[first], count, k);
  case BENCH_C_ENCODE:
    return loop_encode(gt_ray_encode, &w_pkt[first], count, k);
  case BENCH_C_NOP_DECODE:
    return loop_decode(nop_decode, &w_bytes[first], count, k);
  case BENCH_C_DECODE:
    return loop_decode(gt_ray_decode, &w_bytes[first], count, k);
  case BENCH_C_NOP_ISQRT:
    return loop_isqrt(nop_isqrt, &q_val[first], count, k);
  case BENCH_C_ISQRT64:
    return loop_isqrt(gt_isqrt64, &q_val[first], count, k);
  case BENCH_C_NOP_EYE:
    return loop_eye(nop_eye, &eye_px[first], count, k);
  case BENCH_C_EYE:
    return loop_eye(gt_eye_ray, &eye_px[first], count, k);
  case BENCH_C_NOP_SF2:
    return loop_sf2(nop_sf2, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_SF_ADD:
    return loop_sf2(__addsf3, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_SF_MUL:
    return loop_sf2(__mulsf3, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_SF_DIV:
    return loop_sf2(__divsf3, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_NOP_SF1:
    return loop_sf1(nop_sf1, &sf_a[first], count, k);
  case BENCH_C_SF_SQRT:
    return loop_sf1(sqrtf, &sf_a[first], count, k);
  case BENCH_C_NOP_SFCMP:
    return loop_sfcmp(nop_sfcmp, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_SF_LT:
    return loop_sfcmp(__ltsf2, &sf_a[first], &sf_b[first], count, k);
  case BENCH_C_NOP_DI:
    return loop_di(nop_di, &di_ma[first], &di_mb[first], count, k);
  case BENCH_C_MULDI3:
    return loop_di(__muldi3, &di_ma[first], &di_mb[first], count, k);
  case BENCH_C_DIVDI3:
    return loop_di(__divdi3, &di_n[first], &di_d[first], count, k);
  case BENCH_C_NODE_DRAIN: {
    uint32_t steps = 0;
    if (!node)
      return 0xFFFFFFFFu;
    while (steps < 100000u && gt_node_step(node) != GT_STEP_IDLE)
      steps++;
    return steps;
  }
  case BENCH_C_NODE_HOST: {
    uint8_t *m;
    if (!node)
      return 0xFFFFFFFFu;
    port.hq_len = port.hq_pos = 0;
    m = hostq_add(GT_HM_REQUEST_BYTES);
    if (gt_hm_request_encode(group, m, GT_HM_REQUEST_BYTES) < 0)
      return 0xFFFFFFFFu; /* group is not a request */
    bench_stats[BENCH_S_HOST_LEN] = 0;
    gt_node_step(node);
    return bench_stats[BENCH_S_HOST_LEN];
  }
  case BENCH_C_SF_CHECK:
    return sf_check(group, count);
  default:
    return 0xFFFFFFFFu;
  }
}

int main(int argc, char **argv) {
  (void)argc, (void)argv;
  return 0; /* crt0 has cleared .bss; the driver calls the rest */
}
