/*
 * gt_render.c - the host's side of a frame (see gt_render.h).
 *
 * Array space: the camera's right, down and forward axes become the
 * array's x, y and z; the scene's bounding box, scaled uniformly, fills the
 * cube [0, 65536)^3 with a 1/32 margin; the eye keeps its place relative to
 * the scene (in front of the cube, or inside it). docs/architecture.md.
 */
#include "gt_render.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "gt_hostmsg.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_rle.h"
#include "gt_shade.h"
#include "gt_sim.h"
#include "gt_map.h"

#define ROUNDS_BETWEEN_WAVES 64
#define WAVE_INTERVAL_S 0.1 /* serial lines, bridges: at most ten status waves a second */
#define MSG_MAX (GT_RECORD_MAX + 64)

#if GT_REFERENCE
static double clampd(double x, double lo, double hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}
#endif

/* ---------------- talking to the array ---------------- */

typedef struct {
  uint32_t emitted, consumed, pending, generated, arena_peak, arena_needed, arena_cap;
  uint8_t flags, error_link;
  uint32_t surfaces, selfq_peak;
  int32_t last_error;
  uint8_t lacks; /* from IDENTIFY: GT_IDENTIFY_NO_* (features it was built without) */
} node_status;

typedef struct {
  gt_sim *sim;
  unsigned n;
  uint8_t *buf;
  node_status *st;
  char *err;
  size_t errcap;
  uint32_t *ram; /* per node, from IDENTIFY */
} link_ctx;

static void node_name(const link_ctx *c, unsigned id, char *out, size_t cap) {
  uint8_t cell[3];
  gt_sim_node_cell(c->sim, id, cell);
  const char *line = gt_sim_line_name(c->sim, id);
  snprintf(out, cap, "node %u (x=%u y=%u z=%u%s%s)", id, cell[0], cell[1], cell[2],
           line ? ", on " : "", line ? line : "");
}

static const char *link_names[] = {"-x", "+x", "-y", "+y", "-z", "+z", "host"};

/* Handle a message a node sent outside a reply we wait for. */
static int unexpected(link_ctx *c, unsigned id, const uint8_t *m, int len) {
  char nm[160];
  node_name(c, id, nm, sizeof nm);
  if (len >= 6 && m[0] == GT_H_ERROR)
    snprintf(c->err, c->errcap, "%s rejected host message 0x%02x (error %d%s)", nm, m[1],
             (int)gt_get_u32(m + 2),
             (int32_t)gt_get_u32(m + 2) == GT_ENOTSUP ? ": a feature it was built without" : "");
  else
    snprintf(c->err, c->errcap, "%s sent an unexpected message 0x%02x (%d bytes)", nm,
             len > 0 ? m[0] : 0, len);
  return GT_EXIT_FAIL;
}

/* A wave: send req to every node and wait for each one's answer. take
 * sees every message that arrives: WAVE_SKIP to pass over it (not the
 * answer), GT_EXIT_OK when it is the answer, or an exit code to stop. */
#define WAVE_SKIP (-1)
typedef int (*wave_take_fn)(link_ctx *c, unsigned id, const uint8_t *m, int len, const void *ctx);

/* In the in-process array a node answers a request as soon as it is
 * stepped; if the whole array can move nothing (every node was stepped)
 * and some answer is still missing, those nodes are not running (a hung
 * board: see --freeze-node) and the packets waiting for them never drain.
 * Names the first of them, what is stuck in its mailboxes, and how many
 * more there are. */
static int cannot_answer(link_ctx *c, const char *got) {
  unsigned first = c->n, more = 0;
  for (unsigned id = 0; id < c->n; id++)
    if (!got[id]) {
      if (first == c->n)
        first = id;
      else
        more++;
    }
  char nm[160], stuck[256] = "";
  node_name(c, first, nm, sizeof nm);
  uint32_t per[6];
  uint64_t total = gt_sim_mailbox_into(c->sim, first, per);
  size_t k = 0;
  for (int l = 0; l < 6; l++)
    if (per[l])
      k += (size_t)snprintf(stuck + k, k < sizeof stuck ? sizeof stuck - k : 0, "%s%lu from %s",
                            k ? ", " : "", (unsigned long)per[l], link_names[l]);
  char held[320] = "", others[64] = "";
  if (total)
    snprintf(held, sizeof held, "; its mailboxes hold %llu bytes that cannot drain (%s)",
             (unsigned long long)total, stuck);
  if (more)
    snprintf(others, sizeof others, "; %u more node%s not answering", more, more == 1 ? "" : "s");
  snprintf(c->err, c->errcap,
           "%s does not answer on its host line and nothing else in the array can move%s%s", nm,
           held, others);
  return GT_EXIT_FAIL;
}

static int wave(link_ctx *c, uint8_t req, wave_take_fn take, const void *ctx) {
  unsigned missing = c->n;
  char *got = calloc(c->n, 1);
  if (!got)
    return GT_EXIT_FAIL;
  for (unsigned id = 0; id < c->n; id++)
    gt_sim_host_send(c->sim, id, &req, 1);
  int rc = GT_EXIT_OK;
  while (missing && rc == GT_EXIT_OK) {
    for (unsigned id = 0; id < c->n && rc == GT_EXIT_OK; id++) {
      int len;
      while (!got[id] && rc == GT_EXIT_OK &&
             (len = gt_sim_host_recv(c->sim, id, c->buf, MSG_MAX)) > 0) {
        int r = take(c, id, c->buf, len, ctx);
        if (r == WAVE_SKIP)
          continue;
        rc = r;
        if (rc == GT_EXIT_OK) {
          got[id] = 1;
          missing--;
        }
      }
    }
    if (missing && rc == GT_EXIT_OK) {
      uint64_t work = gt_sim_run(c->sim, 1);
      if (gt_sim_failed(c->sim, c->err, c->errcap))
        rc = GT_EXIT_FAIL;
      else if (work == 0 && gt_sim_stall_is_exact(c->sim))
        rc = cannot_answer(c, got);
    }
  }
  free(got);
  return rc;
}

static int take_status(link_ctx *c, unsigned id, const uint8_t *m, int len, const void *ctx) {
  (void)ctx;
  if (m[0] != GT_H_STATUS || len != 43)
    return unexpected(c, id, m, len);
  node_status *s = &c->st[id];
  const uint8_t *p = m + 1;
  s->emitted = gt_get_u32(p);
  s->consumed = gt_get_u32(p + 4);
  s->pending = gt_get_u32(p + 8);
  s->generated = gt_get_u32(p + 12);
  s->arena_peak = gt_get_u32(p + 16);
  s->arena_needed = gt_get_u32(p + 20);
  s->arena_cap = gt_get_u32(p + 24);
  s->flags = p[28];
  s->surfaces = gt_get_u32(p + 29);
  s->last_error = (int32_t)gt_get_u32(p + 33);
  s->error_link = p[37];
  s->selfq_peak = gt_get_u32(p + 38);
  return GT_EXIT_OK;
}

/* Ask every node for its status and wait for all answers. */
static int status_wave(link_ctx *c) {
  int rc = wave(c, GT_H_STATUS_REQ, take_status, NULL);
  if (rc)
    return rc;
  for (unsigned id = 0; id < c->n; id++)
    if (c->st[id].flags & GT_STATUS_FLAG_INTERNAL) {
      char nm[160];
      node_name(c, id, nm, sizeof nm);
      snprintf(c->err, c->errcap, "%s failed to send a packet it had room for (error %d)", nm,
               (int)c->st[id].last_error);
      return GT_EXIT_FAIL;
    }
  for (unsigned id = 0; id < c->n; id++)
    if (c->st[id].flags & GT_STATUS_FLAG_BADLINK) {
      char nm[160];
      node_name(c, id, nm, sizeof nm);
      snprintf(c->err, c->errcap, "%s received bad bytes on its %s link (error %d%s)", nm,
               link_names[c->st[id].error_link < 7 ? c->st[id].error_link : 6],
               (int)c->st[id].last_error,
               c->st[id].last_error == GT_ENOTSUP ? ": a surface of a kind it was built without"
                                                  : "");
      return GT_EXIT_FAIL;
    }
  return GT_EXIT_OK;
}

static void sums(const link_ctx *c, uint64_t *e, uint64_t *cons, uint64_t *pend) {
  *e = *cons = *pend = 0;
  for (unsigned id = 0; id < c->n; id++) {
    *e += c->st[id].emitted;
    *cons += c->st[id].consumed;
    *pend += c->st[id].pending;
  }
}

static void draw_progress(uint64_t done, uint64_t total, uint64_t in_flight, int final) {
  int width = 40, fill = total ? (int)(done * (uint64_t)width / total) : width;
  char bar[64];
  for (int i = 0; i < width; i++)
    bar[i] = i < fill ? '#' : '.';
  bar[width] = 0;
  fprintf(stderr, "\r[%s] %3d%%  %llu packets in flight   ", bar,
          total ? (int)(done * 100 / total) : 100, (unsigned long long)in_flight);
  if (final)
    fputc('\n', stderr);
  fflush(stderr);
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Four-counter termination detection (Mattern): the activity that started
 * has ended iff the packets consumed by the end of one status wave equal
 * the packets emitted by the end of the next, and no node has primary rays
 * left to start. extra_emitted counts what the host itself put in. */
static int wait_quiet(link_ctx *c, uint64_t extra_emitted, int progress, uint64_t total_pixels,
                      uint64_t *waves) {
  int rc = status_wave(c);
  if (rc)
    return rc;
  uint64_t e1, c1, p1;
  sums(c, &e1, &c1, &p1);
  /* On serial lines (or a bridge) a wave costs every line a STATUS request
   * and answer (about 70 bytes): pace the waves so they take a small part
   * of a slow line, at the price of up to that long in noticing the frame's
   * end. Pipes to node processes are not slow: no pacing there. */
  int lines = gt_sim_line_name(c->sim, 0) != NULL;
  for (;;) {
    uint64_t work = gt_sim_run(c->sim, ROUNDS_BETWEEN_WAVES);
    for (double t = now_seconds(); lines && now_seconds() - t < WAVE_INTERVAL_S;)
      work += gt_sim_run(c->sim, 1);
    if ((rc = status_wave(c)))
      return rc;
    (*waves)++;
    uint64_t e2, c2, p2, gen = 0;
    sums(c, &e2, &c2, &p2);
    for (unsigned id = 0; id < c->n; id++)
      gen += c->st[id].generated;
    if (progress)
      draw_progress(gen, total_pixels, e2 + extra_emitted - c2, 0);
    if (c1 == e2 + extra_emitted && p2 == 0) {
      if (progress)
        draw_progress(total_pixels, total_pixels, 0, 1);
      return GT_EXIT_OK;
    }
    if (gt_sim_failed(c->sim, c->err, c->errcap))
      return GT_EXIT_FAIL;
    if (work == 0 && e1 == e2 && c1 == c2 && p1 == p2 && gt_sim_stall_is_exact(c->sim)) {
      snprintf(c->err, c->errcap,
               "the array stalled with %llu packets in flight and no node able to move "
               "(this is a bug: docs/architecture.md argues it cannot happen)",
               (unsigned long long)(e2 + extra_emitted - c2));
      return GT_EXIT_FAIL;
    }
    e1 = e2;
    c1 = c2;
    p1 = p2;
  }
}

void gt_link_mask_names(unsigned mask, char *out, size_t cap) {
  size_t k = 0;
  out[0] = 0;
  for (int l = 0; l < 6; l++)
    if (mask >> l & 1u)
      k += (size_t)snprintf(out + k, k < cap ? cap - k : 0, "%s%s", k ? "," : "", link_names[l]);
  if (!k)
    snprintf(out, cap, "none");
}

/* The answer to RESET: a gridtrace node of this protocol whose wiring,
 * recursion limit and mailboxes fit its place in this render. Anything
 * else a node sends first (the end of an interrupted session) is skipped. */
static int take_identify(link_ctx *c, unsigned id, const uint8_t *m, int len, const void *ctx) {
  const gt_render_opts *o = ctx;
  if (m[0] != GT_H_IDENTIFY)
    return WAVE_SKIP;
  char nm[160];
  node_name(c, id, nm, sizeof nm);
  if (len != GT_IDENTIFY_MSG_BYTES || m[1] != 'G' || m[2] != 'T') {
    snprintf(c->err, c->errcap, "%s: the answer to RESET is not a gridtrace IDENTIFY", nm);
    return GT_EXIT_FAIL;
  }
  if (m[3] != GT_PROTOCOL_VERSION) {
    snprintf(c->err, c->errcap, "%s speaks host protocol %u, this host %u", nm, m[3],
             GT_PROTOCOL_VERSION);
    return GT_EXIT_FAIL;
  }
  uint8_t cell[3];
  unsigned want = 0;
  gt_sim_node_cell(c->sim, id, cell);
  for (int l = 0; l < 6; l++) {
    int a = l / 2, v = cell[a] + (l & 1 ? 1 : -1);
    if (v >= 0 && v < o->dims[a])
      want |= 1u << l;
  }
  if (m[17] != want) {
    char have_s[32], want_s[32];
    gt_link_mask_names(m[17], have_s, sizeof have_s);
    gt_link_mask_names(want, want_s, sizeof want_s);
    snprintf(c->err, c->errcap,
             "%s answers as a board wired on links %s, but its place in a %ux%ux%u array "
             "has links %s (check the cabling and the order of --port)",
             nm, have_s, o->dims[0], o->dims[1], o->dims[2], want_s);
    return GT_EXIT_INPUT;
  }
  if (m[27] != o->max_depth) {
    snprintf(c->err, c->errcap,
             "%s has its link mailboxes set up for --max-depth %u, but this render asks for %u", nm,
             m[27], o->max_depth);
    return GT_EXIT_INPUT;
  }
  uint32_t mailbox = gt_get_u16(m + 15);
  if (mailbox != o->mailbox_bytes) {
    snprintf(c->err, c->errcap, "%s has %lu-byte link mailboxes, but --mailbox is %lu", nm,
             (unsigned long)mailbox, (unsigned long)o->mailbox_bytes);
    return GT_EXIT_INPUT;
  }
  c->ram[id] = gt_get_u32(m + 7);
  c->st[id].lacks = m[18] & (GT_IDENTIFY_NO_OCTREE | GT_IDENTIFY_NO_CONES | GT_IDENTIFY_NO_SMOOTH);
  return GT_EXIT_OK;
}

/* A node built without a feature (firmware/gt_opt.h; IDENTIFY says which)
 * would refuse the surfaces that need it: refuse the scene before any of
 * it is sent, naming the first node of a surface's cell box (the nodes
 * that read its record) that lacks the feature. A node without the
 * octree needs nothing: it tests every surface, as --stats shows
 * (accel.nodes_without_octree). */
static int check_features(link_ctx *c, const gt_mapped_scene *ms, const uint8_t dims[3],
                          const char *scene_path) {
  for (unsigned i = 0; i < ms->nsurf; i++) {
    const gt_surface *s = &ms->surf[i];
    int cone = s->kind == GT_SURF_CONE;
    if (!cone && !(s->kind == GT_SURF_POLYGON && (s->flags & GT_SURF_SMOOTH)))
      continue;
    uint8_t bit = cone ? GT_IDENTIFY_NO_CONES : GT_IDENTIFY_NO_SMOOTH, lo[3], hi[3], cell[3];
    gt_surface_cells(s, dims, lo, hi);
    for (cell[2] = lo[2]; cell[2] <= hi[2]; cell[2]++)
      for (cell[1] = lo[1]; cell[1] <= hi[1]; cell[1]++)
        for (cell[0] = lo[0]; cell[0] <= hi[0]; cell[0]++) {
          unsigned id = gt_sim_node_id(c->sim, cell);
          if (!(c->st[id].lacks & bit))
            continue;
          char nm[160];
          node_name(c, id, nm, sizeof nm);
          snprintf(c->err, c->errcap,
                   "%s was built without %s (%s=0); %s has them (surface %u reaches that node)", nm,
                   cone ? "cones" : "smooth patches", cone ? "GT_OPT_CONES" : "GT_OPT_SMOOTH",
                   scene_path, i + 1);
          return GT_EXIT_INPUT;
        }
  }
  return GT_EXIT_OK;
}

/* Start of a session: RESET every node and check what answers. */
static int identify_wave(link_ctx *c, const gt_render_opts *o) {
  return wave(c, GT_H_RESET, take_identify, o);
}

/* Host-line bytes so far, both ways, over all nodes (0 without lines). */
static uint64_t line_bytes(gt_sim *sim, unsigned n) {
  uint64_t b = 0;
  gt_hl_stats ls;
  for (unsigned id = 0; id < n && gt_sim_line_stats(sim, id, &ls); id++)
    b += (uint64_t)ls.bytes_in + ls.bytes_out;
  return b;
}

static int check_memory(link_ctx *c) {
  /* name the node that needs the most: with that much every node fits */
  unsigned worst = 0, over = 0;
  uint64_t worst_need = 0;
  for (unsigned id = 0; id < c->n; id++) {
    node_status *s = &c->st[id];
    if (s->flags & GT_STATUS_FLAG_OVERFLOW) {
      uint64_t need = (uint64_t)s->arena_needed / (GT_REFERENCE ? 8u : 1u) + GT_IMAGE_RESERVE;
      over++;
      if (need > worst_need) {
        worst_need = need;
        worst = id;
      }
    }
  }
  if (!over)
    return GT_EXIT_OK;
  char nm[160], more[48] = "";
  node_name(c, worst, nm, sizeof nm);
  if (over > 1)
    snprintf(more, sizeof more, " (%u nodes do not fit)", over);
  /* the memory the node says it has: --node-ram, or a board's own */
  snprintf(c->err, c->errcap,
           "%s needs %llu bytes of memory for its share of the scene (%u surfaces) and "
           "image, but --node-ram is %lu bytes%s",
           nm, (unsigned long long)worst_need, c->st[worst].surfaces, (unsigned long)c->ram[worst],
           more);
  return GT_EXIT_MEMORY;
}

static int send_all(link_ctx *c, const uint8_t *m, size_t len) {
  for (unsigned id = 0; id < c->n; id++)
    if (gt_sim_host_send(c->sim, id, m, len) < 0) {
      snprintf(c->err, c->errcap, "out of memory queueing host messages");
      return GT_EXIT_FAIL;
    }
  return GT_EXIT_OK;
}

int gt_render(const gt_nff_scene *scene, const char *scene_path, const gt_render_opts *o,
              gt_render_result *res, char *err, size_t errcap) {
  gt_mapped_scene ms;
  int rc;
  memset(res, 0, sizeof *res);
  if ((rc = gt_map_scene(scene, scene_path, o->width, o->height, o->ambient, &ms, err, errcap)))
    return rc;
  rc = gt_render_mapped(&ms, scene_path, o, res, err, errcap);
  gt_map_free(&ms);
  return rc;
}

int gt_render_mapped(const gt_mapped_scene *scene_ms, const char *scene_path,
                     const gt_render_opts *o, gt_render_result *res, char *err, size_t errcap) {
  const gt_mapped_scene ms = *scene_ms;
  int rc;
  memset(res, 0, sizeof *res);
  gt_sim_config sc;
  memset(&sc, 0, sizeof sc);
  sc.transport = o->transport;
  sc.node_argv = o->node_argv;
  memcpy(sc.dims, o->dims, 3);
  sc.node_ram = o->node_ram;
  sc.mailbox_bytes = o->mailbox_bytes;
  sc.max_depth = o->max_depth;
  sc.lines = o->lines;
  sc.line_timeout_ms = o->line_timeout_ms;
  sc.schedule = o->schedule;
  sc.seed = o->seed;
  sc.freeze_node = o->freeze_node;
  sc.freeze_round = o->freeze_round;
  gt_sim *sim = gt_sim_create(&sc, err, errcap);
  if (!sim)
    return GT_EXIT_INPUT;
  if (o->trace_dir && gt_sim_trace(sim, o->trace_dir, err, errcap) != 0) {
    gt_sim_destroy(sim);
    return GT_EXIT_FAIL;
  }
  link_ctx c = {sim, gt_sim_node_count(sim), malloc(MSG_MAX), NULL, err, errcap, NULL};
  c.st = calloc(c.n, sizeof *c.st);
  c.ram = calloc(c.n, sizeof *c.ram);
  res->node = calloc(c.n, sizeof *res->node);
  res->rgb = calloc((size_t)o->width * o->height, 3);
  res->nodes = c.n;
  res->width = o->width;
  res->height = o->height;
  uint8_t *m = c.buf;
  uint64_t host_emitted = 0;
  double t0 = now_seconds();
  if (!c.buf || !c.st || !c.ram || !res->node || !res->rgb) {
    snprintf(err, errcap, "out of memory");
    rc = GT_EXIT_FAIL;
    goto out;
  }
  if ((rc = identify_wave(&c, o)) || (rc = check_features(&c, &ms, o->dims, scene_path)))
    goto out;

  /* set-up: configuration, materials, lights, camera to every node */
  for (unsigned id = 0; id < c.n; id++) {
    uint8_t cell[3];
    gt_sim_node_cell(sim, id, cell);
    m[0] = GT_H_CONFIG;
    gt_put_u16(m + 1, (uint16_t)id);
    memcpy(m + 3, cell, 3);
    memcpy(m + 6, o->dims, 3);
    gt_put_u16(m + 9, (uint16_t)o->width);
    gt_put_u16(m + 11, (uint16_t)o->height);
    m[13] = (uint8_t)o->max_depth;
    m[14] = (uint8_t)ms.nlights;
    gt_put_u16(m + 15, (uint16_t)ms.nmat);
#if GT_REFERENCE
    gt_put_u16(m + 17, (uint16_t)(uint32_t)lround(clampd(ms.ambient * 32768.0, 0, 65535)));
    for (int k = 0; k < 3; k++)
      gt_put_u16(m + 19 + 2 * k,
                 (uint16_t)(uint32_t)lround(clampd(ms.background[k] * 32768.0, 0, 65535)));
#else
    gt_put_u16(m + 17, (uint16_t)ms.ambient);
    for (int k = 0; k < 3; k++)
      gt_put_u16(m + 19 + 2 * k, (uint16_t)ms.background[k]);
#endif
    gt_put_u16(m + 25, (uint16_t)o->mailbox_bytes & 0xFFFFu);
    m[27] = o->accel_none ? GT_CONFIG_FLAG_NO_ACCEL : 0;
    gt_sim_host_send(sim, id, m, GT_CONFIG_MSG_BYTES);
  }
  for (unsigned i = 0; i < ms.nmat; i++) {
    m[0] = GT_H_MATERIAL;
    int len = gt_pack_material(i, &ms.mat[i], m + 1, MSG_MAX - 1);
    if (len < 0 || (rc = send_all(&c, m, (size_t)len + 1))) {
      snprintf(err, errcap, "%s: material %u cannot be encoded", scene_path, i + 1);
      rc = GT_EXIT_INPUT;
      goto out;
    }
  }
  for (unsigned i = 0; i < ms.nlights; i++) {
    m[0] = GT_H_LIGHT;
    int len = gt_pack_light(i, &ms.light[i], m + 1, MSG_MAX - 1);
    if (len < 0 || (rc = send_all(&c, m, (size_t)len + 1))) {
      snprintf(err, errcap, "%s: light %u cannot be encoded", scene_path, i + 1);
      rc = GT_EXIT_INPUT;
      goto out;
    }
  }
  m[0] = GT_H_CAMERA;
  {
    int len = gt_pack_camera(&ms.cam, m + 1, MSG_MAX - 1);
    if (len < 0 || (rc = send_all(&c, m, (size_t)len + 1))) {
      snprintf(err, errcap, "%s: camera cannot be encoded", scene_path);
      rc = GT_EXIT_INPUT;
      goto out;
    }
  }
  /* every node configured (a node just reset drops link packets until it
   * is) before any surface is handed from node to node */
  if ((rc = status_wave(&c)))
    goto out;
  /* surfaces: each goes to the first node of its cell box and is handed on
   * from there, node to node (Cleary et al., "Picture set up") */
  for (unsigned i = 0; i < ms.nsurf; i++) {
    uint8_t lo[3], hi[3];
    gt_surface_cells(&ms.surf[i], o->dims, lo, hi);
    m[0] = GT_H_SURFACE;
    int len = gt_pack_surface(&ms.surf[i], m + 1, MSG_MAX - 1);
    if (len < 0) {
      snprintf(err, errcap, "%s: surface %u cannot be encoded (error %d)", scene_path, i + 1, len);
      rc = GT_EXIT_INPUT;
      goto out;
    }
    gt_sim_host_send(sim, gt_sim_node_id(sim, lo), m, (size_t)len + 1);
    host_emitted++;
    /* let the array drain now and then so host queues stay short */
    if ((i & 1023u) == 1023u)
      gt_sim_run(sim, 4);
  }
  if ((rc = wait_quiet(&c, host_emitted, 0, 0, &res->waves)))
    goto out;
  m[0] = GT_H_SETUP_END;
  if ((rc = send_all(&c, m, 1)) || (rc = status_wave(&c)) || (rc = check_memory(&c)))
    goto out;
  res->seconds_setup = now_seconds() - t0;

  /* the frame */
  res->line_bytes_setup = line_bytes(sim, c.n);
  t0 = now_seconds();
  m[0] = GT_H_START;
  if ((rc = send_all(&c, m, 1)))
    goto out;
  res->waves = 0;
  if ((rc = wait_quiet(&c, host_emitted, o->progress, (uint64_t)o->width * o->height, &res->waves)))
    goto out;
  res->frame_complete = 1;
  res->seconds_frame = now_seconds() - t0;
  uint64_t before_readback = line_bytes(sim, c.n);
  res->line_bytes_frame = before_readback - res->line_bytes_setup;

  /* read back counters and pixels */
  m[0] = GT_H_COUNTERS_REQ;
  send_all(&c, m, 1);
  m[0] = GT_H_PIXELS_REQ;
  send_all(&c, m, 1);
  gt_sim_run(sim, 2);
  for (unsigned id = 0; id < c.n; id++) {
    int done_ctr = 0, done_pix = 0, len;
    while (!(done_ctr && done_pix)) {
      len = gt_sim_host_recv(sim, id, m, MSG_MAX);
      if (len == 0) {
        gt_sim_run(sim, 1);
        if (gt_sim_failed(sim, err, errcap)) {
          rc = GT_EXIT_FAIL;
          goto out;
        }
        continue;
      }
      if (m[0] == GT_H_COUNTERS && len >= 2 && m[1] == GT_CTR_COUNT &&
          len == 2 + 4 * GT_CTR_COUNT) {
        uint64_t passes = 0;
        for (unsigned k = 0; k < GT_CTR_COUNT; k++) {
          uint32_t v = gt_get_u32(m + 2 + 4 * k);
          if (k == GT_CTR_MAX_CHAIN) {
            if (v > res->t_r)
              res->t_r = v;
          } else {
            res->totals[k] += v;
          }
          if (k == GT_CTR_RAY_PASSES)
            res->node[id][GT_NODE_RAY_PASSES] = v;
          if (k == GT_CTR_RETURN_PASSES)
            res->node[id][GT_NODE_RETURN_PASSES] = v;
          if (k == GT_CTR_INTERSECTION_TESTS)
            res->node[id][GT_NODE_TESTS] = v;
          if (k == GT_CTR_SETUP_BYTES)
            res->node[id][GT_NODE_SETUP_BYTES] = v;
        }
        passes = res->node[id][GT_NODE_RAY_PASSES] + res->node[id][GT_NODE_RETURN_PASSES];
        if (passes > res->t_p)
          res->t_p = passes;
        done_ctr = 1;
      } else if (m[0] == GT_H_PIXELS && len >= (int)GT_PIXELS_HEADER) {
        unsigned y = gt_get_u16(m + 1), x0 = gt_get_u16(m + 3), cnt = gt_get_u16(m + 5);
        if (y >= o->height || x0 + cnt > o->width || cnt == 0 || cnt > GT_PIXELS_PER_MSG ||
            gt_rle_decode(m + GT_PIXELS_HEADER, (size_t)len - GT_PIXELS_HEADER,
                          res->rgb + ((size_t)y * o->width + x0) * 3, cnt) != GT_OK) {
          rc = unexpected(&c, id, m, len);
          goto out;
        }
        res->readback_bytes += (uint64_t)len;
      } else if (m[0] == GT_H_PIXELS_END && len == 1) {
        done_pix = 1;
      } else {
        rc = unexpected(&c, id, m, len);
        goto out;
      }
    }
  }
  res->line_bytes_readback = line_bytes(sim, c.n) - before_readback;
  if ((rc = status_wave(&c)))
    goto out;
  for (unsigned id = 0; id < c.n; id++) {
    node_status *s = &c.st[id];
    res->node[id][GT_NODE_SURFACES] = s->surfaces;
    res->node[id][GT_NODE_MEM] = s->arena_peak / (GT_REFERENCE ? 8u : 1u);
    res->node[id][GT_NODE_MAILBOX_PEAK] = gt_sim_mailbox_peak(sim, id);
    res->node[id][GT_NODE_SELFQ_PEAK] = s->selfq_peak / GT_MAILBOX_SCALE;
    res->stored_surfaces += s->surfaces;
    res->setup_bytes += res->node[id][GT_NODE_SETUP_BYTES];
    if (res->node[id][GT_NODE_MEM] > res->mem_peak) {
      res->mem_peak = res->node[id][GT_NODE_MEM];
      res->mem_peak_node = id;
    }
  }
  gt_sim_schedule_stats(sim, &res->delayed_packets, &res->delay_rounds);
  res->unique_surfaces = ms.nsurf;
  for (unsigned id = 0; id < c.n; id++) {
    gt_hl_stats ls;
    if (!gt_sim_line_stats(sim, id, &ls))
      break;
    res->has_lines = 1;
    res->line_bytes_out += ls.bytes_out;
    res->line_bytes_in += ls.bytes_in;
    res->line_retransmits += ls.retransmits;
    res->line_bad_frames += ls.bad_frames;
    uint64_t both = (uint64_t)ls.bytes_out + ls.bytes_in;
    if (both > res->line_busiest_bytes) {
      res->line_busiest_bytes = both;
      res->line_busiest_node = id;
    }
  }
  rc = GT_EXIT_OK;
out:
  if (rc != GT_EXIT_OK && o->progress)
    fputc('\n', stderr);
  free(c.buf);
  free(c.st);
  free(c.ram);
  gt_sim_destroy(sim);
  return rc;
}

void gt_render_result_free(gt_render_result *res) {
  free(res->rgb);
  free(res->node);
  memset(res, 0, sizeof *res);
}
