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
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "gt_hostmsg.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_rle.h"
#include "gt_sample.h"
#include "gt_filter.h"
#include "gt_route.h"
#include "gt_shade.h"
#include "gt_array_open.h"
#include "gt_map.h"

#define ROUNDS_BETWEEN_WAVES 64
#define WAVE_INTERVAL_S 0.1 /* serial lines, bridges: at most ten status waves a second */
#define MSG_MAX (GT_RECORD_MAX + 64)
#define REC_MAX (MSG_MAX - GT_HM_RECORD_HEADER_BYTES)

#if GT_REFERENCE
static double clampd(double x, double lo, double hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}
#endif

/* ---------------- talking to the array ---------------- */

typedef struct {
  gt_array *arr;
  unsigned n;
  uint8_t *buf;     /* MSG_MAX bytes: the message being sent or received */
  gt_hm_status *st; /* per node, from the last STATUS */
  char *err;
  size_t errcap;
  uint32_t *ram;   /* per node, from IDENTIFY */
  uint8_t *rec;    /* REC_MAX bytes: a set-up record being packed */
  uint16_t *lacks; /* per node, from IDENTIFY: GT_IDENTIFY_FLAG_NO_* (what it was built without) */
} link_ctx;

static void node_name(const link_ctx *c, unsigned id, char *out, size_t cap) {
  uint8_t cell[3];
  gt_array_node_cell(c->arr, id, cell);
  const char *line = gt_array_line_name(c->arr, id);
  snprintf(out, cap, "node %u (x=%u y=%u z=%u%s%s)", id, cell[0], cell[1], cell[2],
           line ? ", on " : "", line ? line : "");
}

static const char *link_names[] = {"-x", "+x", "-y", "+y", "-z", "+z", "host"};

/* Handle a message a node sent outside a reply we wait for. */
static int unexpected(link_ctx *c, unsigned id, const uint8_t *m, int len) {
  char nm[160];
  gt_hm_error e;
  node_name(c, id, nm, sizeof nm);
  if (len > 0 && gt_hm_error_decode(m, (size_t)len, &e) == GT_OK)
    snprintf(c->err, c->errcap, "%s rejected host message 0x%02x (error %d%s)", nm, e.rejected,
             (int)e.code, e.code == GT_ENOTSUP ? ": a feature it was built without" : "");
  else
    snprintf(c->err, c->errcap, "%s sent an unexpected message 0x%02x (%d bytes)", nm,
             len > 0 ? gt_hm_type(m, (size_t)len) : 0, len);
  return GT_EFAIL;
}

static int send_all(link_ctx *c, const uint8_t *m, size_t len) {
  for (unsigned id = 0; id < c->n; id++)
    if (gt_array_host_send(c->arr, id, m, len) < 0) {
      snprintf(c->err, c->errcap, "out of memory queueing host messages");
      return GT_ENOMEM;
    }
  return GT_OK;
}

/* The same request (a one-byte message) to every node. */
static int request_all(link_ctx *c, unsigned type) {
  uint8_t msg[GT_HM_REQUEST_BYTES];
  int len = gt_hm_request_encode(type, msg, sizeof msg);
  if (len <= 0) {
    snprintf(c->err, c->errcap, "request 0x%02x cannot be encoded (error %d)", type, len);
    return GT_EFAIL;
  }
  return send_all(c, msg, (size_t)len);
}

/* A wave: send req to every node and wait for each one's answer. take
 * sees every message that arrives: WAVE_SKIP to pass over it (not the
 * answer), GT_OK when it is the answer, or a GT_E* code to stop. */
#define WAVE_SKIP 1 /* positive: never a GT_E* code */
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
  uint64_t total = gt_array_mailbox_into(c->arr, first, per);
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
  return GT_EFAIL;
}

static int wave(link_ctx *c, unsigned req, wave_take_fn take, const void *ctx) {
  unsigned missing = c->n;
  int rc = request_all(c, req);
  if (rc != GT_OK)
    return rc;
  char *got = calloc(c->n, 1);
  if (!got) {
    snprintf(c->err, c->errcap, "out of memory");
    return GT_ENOMEM;
  }
  while (missing && rc == GT_OK) {
    for (unsigned id = 0; id < c->n && rc == GT_OK; id++) {
      int len;
      while (!got[id] && rc == GT_OK &&
             (len = gt_array_host_recv(c->arr, id, c->buf, MSG_MAX)) > 0) {
        int r = take(c, id, c->buf, len, ctx);
        if (r == WAVE_SKIP)
          continue;
        rc = r;
        if (rc == GT_OK) {
          got[id] = 1;
          missing--;
        }
      }
    }
    if (missing && rc == GT_OK) {
      uint64_t work = gt_array_run(c->arr, 1);
      if (gt_array_failed(c->arr, c->err, c->errcap))
        rc = GT_EFAIL;
      else if (work == 0 && gt_array_stall_is_exact(c->arr))
        rc = cannot_answer(c, got);
    }
  }
  free(got);
  return rc;
}

static int take_status(link_ctx *c, unsigned id, const uint8_t *m, int len, const void *ctx) {
  (void)ctx;
  if (gt_hm_status_decode(m, (size_t)len, &c->st[id]) != GT_OK)
    return unexpected(c, id, m, len);
  return GT_OK;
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
      return GT_EFAIL;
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
      return GT_EFAIL;
    }
  return GT_OK;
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
  int lines = gt_array_line_name(c->arr, 0) != NULL;
  for (;;) {
    uint64_t work = gt_array_run(c->arr, ROUNDS_BETWEEN_WAVES);
    for (double t = now_seconds(); lines && now_seconds() - t < WAVE_INTERVAL_S;)
      work += gt_array_run(c->arr, 1);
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
      return GT_OK;
    }
    if (gt_array_failed(c->arr, c->err, c->errcap))
      return GT_EFAIL;
    if (work == 0 && e1 == e2 && c1 == c2 && p1 == p2 && gt_array_stall_is_exact(c->arr)) {
      snprintf(c->err, c->errcap,
               "the array stalled with %llu packets in flight and no node able to move "
               "(this is a bug: docs/architecture.md argues it cannot happen)",
               (unsigned long long)(e2 + extra_emitted - c2));
      return GT_EFAIL;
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
  gt_hm_identify idn;
  if (gt_hm_type(m, (size_t)len) != GT_H_IDENTIFY)
    return WAVE_SKIP;
  char nm[160];
  node_name(c, id, nm, sizeof nm);
  if (gt_hm_identify_decode(m, (size_t)len, &idn) != GT_OK) {
    snprintf(c->err, c->errcap, "%s: the answer to RESET is not a gridtrace IDENTIFY", nm);
    return GT_EFAIL;
  }
  if (idn.protocol != GT_PROTOCOL_VERSION) {
    snprintf(c->err, c->errcap, "%s speaks host protocol %u, this host %u", nm, idn.protocol,
             GT_PROTOCOL_VERSION);
    return GT_EFAIL;
  }
  uint8_t cell[3];
  gt_array_node_cell(c->arr, id, cell);
  unsigned want = gt_route_link_mask(o->dims, cell);
  if (idn.link_mask != want) {
    char have_s[32], want_s[32];
    gt_link_mask_names(idn.link_mask, have_s, sizeof have_s);
    gt_link_mask_names(want, want_s, sizeof want_s);
    snprintf(c->err, c->errcap,
             "%s answers as a board wired on links %s, but its place in a %ux%ux%u array "
             "has links %s (check the cabling and the order of --port)",
             nm, have_s, o->dims[0], o->dims[1], o->dims[2], want_s);
    return GT_EINVAL;
  }
  if (idn.max_depth != o->max_depth) {
    snprintf(c->err, c->errcap,
             "%s has its link mailboxes set up for --max-depth %u, but this render asks for %u", nm,
             idn.max_depth, o->max_depth);
    return GT_EINVAL;
  }
  uint32_t mailbox = idn.mailbox_bytes;
  if (mailbox != o->mailbox_bytes) {
    snprintf(c->err, c->errcap, "%s has %lu-byte link mailboxes, but --mailbox is %lu", nm,
             (unsigned long)mailbox, (unsigned long)o->mailbox_bytes);
    return GT_EINVAL;
  }
  c->ram[id] = idn.node_ram;
  c->lacks[id] = idn.flags & GT_IDENTIFY_FLAGS_LACKS;
  return GT_OK;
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
    uint8_t bit = cone ? GT_IDENTIFY_FLAG_NO_CONES : GT_IDENTIFY_FLAG_NO_SMOOTH, lo[3], hi[3],
            cell[3];
    gt_surface_cells(s, dims, lo, hi);
    for (cell[2] = lo[2]; cell[2] <= hi[2]; cell[2]++)
      for (cell[1] = lo[1]; cell[1] <= hi[1]; cell[1]++)
        for (cell[0] = lo[0]; cell[0] <= hi[0]; cell[0]++) {
          unsigned id = gt_array_node_id(c->arr, cell);
          if (!(c->lacks[id] & bit))
            continue;
          char nm[160];
          node_name(c, id, nm, sizeof nm);
          snprintf(c->err, c->errcap,
                   "%s was built without %s (%s=0); %s has them (surface %u reaches that node)", nm,
                   cone ? "cones" : "smooth patches", cone ? "GT_OPT_CONES" : "GT_OPT_SMOOTH",
                   scene_path, i + 1);
          return GT_EINVAL;
        }
  }
  return GT_OK;
}

/* The first node whose IDENTIFY says it lacks a feature (flag), with its
 * name in nm; -1 if every node has it. */
static int node_lacking(link_ctx *c, unsigned flag, char *nm, size_t cap) {
  for (unsigned id = 0; id < c->n; id++)
    if (c->lacks[id] & flag) {
      node_name(c, id, nm, cap);
      return (int)id;
    }
  return -1;
}

/* GT_EINVAL, with "NODE<rest>" in c->err, for the first node whose
 * IDENTIFY says it lacks a feature (flag); GT_OK if every node has it.
 * rest is the message after the node's name. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int
refuse_lacking(link_ctx *c, unsigned flag, const char *rest, ...) {
  char nm[160], tail[512];
  if (node_lacking(c, flag, nm, sizeof nm) < 0)
    return GT_OK;
  va_list ap;
  va_start(ap, rest);
  vsnprintf(tail, sizeof tail, rest, ap);
  va_end(ap);
  snprintf(c->err, c->errcap, "%s%s", nm, tail);
  return GT_EINVAL;
}

/* What of distributed shading a scene uses: 0, or a phrase for the message. */
static const char *distributed_use(const gt_mapped_scene *ms) {
#if GT_OPT_DISTRIBUTED
  for (unsigned i = 0; i < ms->nlights; i++)
    if (ms->light[i].shape != GT_LIGHT_POINT)
      return "an area light ('ls' or 'lr')";
  for (unsigned i = 0; i < ms->nmat; i++)
    if (ms->mat[i].gloss || ms->mat[i].translucency)
      return "gloss or translucency";
#else
  (void)ms;
#endif
  return 0;
}

/* The optional features the render uses (--samples, --aperture, fog, area
 * lights and lobes, motion): every node must have each (its IDENTIFY
 * says; any node may trace a sample or store a moving surface's record). */
static int check_options_used(link_ctx *c, const gt_mapped_scene *ms, const gt_render_opts *o,
                              const char *scene_path) {
  const char *dist = distributed_use(ms);
  int rc = GT_OK;
  if (o->samples_k)
    rc = refuse_lacking(c, GT_IDENTIFY_FLAG_NO_SAMPLES,
                        " was built without sampling (GT_OPT_SAMPLES=0): --samples, --sampler "
                        "and --filter need it on every node");
  if (!rc && ms->cam.lens_radius)
    rc = refuse_lacking(c, GT_IDENTIFY_FLAG_NO_DOF,
                        " was built without depth of field (GT_OPT_DOF=0): --aperture needs it "
                        "on every node");
  if (!rc && ms->has_fog)
    rc = refuse_lacking(c, GT_IDENTIFY_FLAG_NO_FOG,
                        GT_REFERENCE ? ": the reference build has no fog (%s has a 'fog' line)"
                                     : " was built without fog (GT_OPT_FOG=0); %s has a 'fog' line",
                        scene_path);
  if (!rc && dist)
    rc =
        refuse_lacking(c, GT_IDENTIFY_FLAG_NO_DISTRIBUTED,
                       GT_REFERENCE ? ": the reference build has no distributed shading (%s has %s)"
                                    : " was built without distributed shading "
                                      "(GT_OPT_DISTRIBUTED=0); %s has %s",
                       scene_path, dist);
  if (!rc && ms->nmoving)
    rc = refuse_lacking(c, GT_IDENTIFY_FLAG_NO_MOTION,
                        " was built without motion blur (GT_OPT_MOTION=0); %s has surfaces that "
                        "move (NFF 'motion')",
                        scene_path);
  return rc;
}

/* Start of a session: RESET every node and check what answers. */
static int identify_wave(link_ctx *c, const gt_render_opts *o) {
  return wave(c, GT_H_RESET, take_identify, o);
}

/* Host-line bytes so far, both ways, over all nodes (0 without lines). */
static uint64_t line_bytes(gt_array *arr, unsigned n) {
  uint64_t b = 0;
  gt_hl_stats ls;
  for (unsigned id = 0; id < n && gt_array_line_stats(arr, id, &ls); id++)
    b += (uint64_t)ls.bytes_in + ls.bytes_out;
  return b;
}

static int check_memory(link_ctx *c) {
  /* name the node that needs the most: with that much every node fits */
  unsigned worst = 0, over = 0;
  uint64_t worst_need = 0;
  for (unsigned id = 0; id < c->n; id++) {
    const gt_hm_status *s = &c->st[id];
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
    return GT_OK;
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
  return GT_ENOMEM;
}

/* A set-up record packed into c->rec (rec_len bytes, or the packer's
 * refusal) in the envelope of its host message, in c->buf. */
static int record_msg(link_ctx *c, unsigned type, int rec_len) {
  if (rec_len < 0)
    return rec_len;
  return gt_hm_record_encode(type, c->rec, (size_t)rec_len, c->buf, MSG_MAX);
}

/* ---------------- one render, step by step ---------------- */

/* The array of the render's shape on its transport (and the host-message
 * trace, if asked for). */
static int create_array(const gt_render_opts *o, gt_array **out, char *err, size_t errcap) {
  gt_array_config ac;
  memset(&ac, 0, sizeof ac);
  ac.transport = o->transport;
  ac.node_argv = o->node_argv;
  memcpy(ac.dims, o->dims, 3);
  ac.node_ram = o->node_ram;
  ac.mailbox_bytes = o->mailbox_bytes;
  ac.max_depth = o->max_depth;
  ac.lines = o->lines;
  ac.line_timeout_ms = o->line_timeout_ms;
  ac.schedule = o->schedule;
  ac.seed = o->seed;
  ac.freeze_node = o->freeze_node;
  ac.freeze_round = o->freeze_round;
  ac.threads = o->threads;
  ac.timing = o->timing;
  ac.baud = o->sim_baud;
  ac.quantum = o->quantum;
  gt_array *arr;
  int rc;
  if ((rc = gt_array_open(&ac, &arr, err, errcap)) != GT_OK)
    return rc;
  if (o->trace_dir && (rc = gt_array_trace(arr, o->trace_dir, err, errcap)) != GT_OK) {
    gt_array_destroy(arr);
    return rc;
  }
  if (o->timeline && (rc = gt_array_timeline_start(arr)) != GT_OK) {
    snprintf(err, errcap,
             rc == GT_ENOTSUP ? "--timeline: only the in-process array keeps a clock"
                              : "--timeline: out of memory");
    gt_array_destroy(arr);
    return rc == GT_ENOTSUP ? GT_EINVAL : rc;
  }
  *out = arr;
  return GT_OK;
}

/* CONFIG to every node: its place, the array's shape, the image, the
 * limits and the shading constants. */
static int send_config(link_ctx *c, const gt_mapped_scene *ms, const gt_render_opts *o) {
  gt_hm_config cfg;
  memset(&cfg, 0, sizeof cfg);
  memcpy(cfg.dims, o->dims, 3);
  cfg.width = (uint16_t)o->width;
  cfg.height = (uint16_t)o->height;
  cfg.max_depth = (uint8_t)o->max_depth;
  cfg.nlights = (uint8_t)ms->nlights;
  cfg.nmaterials = (uint16_t)ms->nmat;
#if GT_REFERENCE
  cfg.ambient = (uint16_t)(uint32_t)lround(clampd(ms->ambient * 32768.0, 0, 65535));
  for (int k = 0; k < 3; k++)
    cfg.background[k] = (uint16_t)(uint32_t)lround(clampd(ms->background[k] * 32768.0, 0, 65535));
#else
  cfg.ambient = (uint16_t)ms->ambient;
  for (int k = 0; k < 3; k++)
    cfg.background[k] = (uint16_t)ms->background[k];
#endif
  cfg.mailbox_bytes = o->mailbox_bytes;
  cfg.flags = o->accel_none ? GT_CONFIG_FLAG_NO_ACCEL : 0;
  for (unsigned id = 0; id < c->n; id++) {
    cfg.id = (uint16_t)id;
    gt_array_node_cell(c->arr, id, cfg.cell);
    int len = gt_hm_config_encode(&cfg, c->buf, MSG_MAX);
    if (len < 0) {
      snprintf(c->err, c->errcap,
               "the configuration of node %u cannot be encoded (error %d): an image of %ux%u, "
               "%u lights, %u materials, --max-depth %u, --mailbox %lu",
               id, len, o->width, o->height, ms->nlights, ms->nmat, o->max_depth,
               (unsigned long)o->mailbox_bytes);
      return GT_EINVAL;
    }
    gt_array_host_send(c->arr, id, c->buf, (size_t)len);
  }
  return GT_OK;
}

/* SAMPLING (docs/sampling.md), the same to every node: after the camera
 * (the node checks the camera against the image, then counts subpixels)
 * and before any surface (the node lays out its pixel buffer again). */
static int send_sampling(link_ctx *c, const gt_render_opts *o) {
  uint8_t msg[GT_HM_SAMPLING_HEADER_BYTES + 2 * GT_FILTER_TABLE_MAX];
  int16_t table[GT_FILTER_TABLE_MAX];
  if (!o->samples_k)
    return GT_OK;
  gt_hm_sampling sm = {(uint8_t)o->samples_k, (uint8_t)o->sampler, (uint8_t)o->filter, table};
  gt_filter_table(o->filter, o->samples_k, table);
  int len = gt_hm_sampling_encode(&sm, msg, sizeof msg);
  if (len < 0) {
    snprintf(c->err, c->errcap, "--samples %u, sampler %d, filter %d cannot be encoded (%d)",
             o->samples_k * o->samples_k, o->sampler, o->filter, len);
    return GT_EINVAL;
  }
  for (unsigned id = 0; id < c->n; id++)
    gt_array_host_send(c->arr, id, msg, (size_t)len);
  return GT_OK;
}

/* Materials, lights and the camera: the same to every node. */
static int send_shading(link_ctx *c, const gt_mapped_scene *ms, const char *scene_path) {
  int len;
  for (unsigned i = 0; i < ms->nmat; i++) {
    len = record_msg(c, GT_H_MATERIAL, gt_pack_material(i, &ms->mat[i], c->rec, REC_MAX));
    if (len < 0 || send_all(c, c->buf, (size_t)len)) {
      snprintf(c->err, c->errcap, "%s: material %u cannot be encoded", scene_path, i + 1);
      return GT_EINVAL;
    }
  }
  for (unsigned i = 0; i < ms->nlights; i++) {
    len = record_msg(c, GT_H_LIGHT, gt_pack_light(i, &ms->light[i], c->rec, REC_MAX));
    if (len < 0 || send_all(c, c->buf, (size_t)len)) {
      snprintf(c->err, c->errcap, "%s: light %u cannot be encoded", scene_path, i + 1);
      return GT_EINVAL;
    }
  }
  len = record_msg(c, GT_H_CAMERA, gt_pack_camera(&ms->cam, c->rec, REC_MAX));
  if (len < 0 || send_all(c, c->buf, (size_t)len)) {
    snprintf(c->err, c->errcap, "%s: camera cannot be encoded", scene_path);
    return GT_EINVAL;
  }
  /* the fog the camera looks through: a second CAMERA message */
  if (ms->has_fog &&
      ((len = record_msg(c, GT_H_CAMERA, gt_fog_encode(&ms->fog, c->rec, REC_MAX))) < 0 ||
       send_all(c, c->buf, (size_t)len))) {
    snprintf(c->err, c->errcap, "%s: fog cannot be encoded", scene_path);
    return GT_EINVAL;
  }
  return GT_OK;
}

/* Surfaces: each goes to the first node of its cell box and is handed on
 * from there, node to node (Cleary et al., "Picture set up"). Counts them
 * in *host_emitted: the nodes count them consumed. */
static int send_surfaces(link_ctx *c, const gt_mapped_scene *ms, const gt_render_opts *o,
                         const char *scene_path, uint64_t *host_emitted) {
  for (unsigned i = 0; i < ms->nsurf; i++) {
    uint8_t lo[3], hi[3];
    gt_surface_cells(&ms->surf[i], o->dims, lo, hi);
    int len = record_msg(c, GT_H_SURFACE, gt_pack_surface(&ms->surf[i], c->rec, REC_MAX));
    if (len < 0) {
      snprintf(c->err, c->errcap, "%s: surface %u cannot be encoded (error %d)", scene_path, i + 1,
               len);
      return GT_EINVAL;
    }
    gt_array_host_send(c->arr, gt_array_node_id(c->arr, lo), c->buf, (size_t)len);
    (*host_emitted)++;
    /* let the array drain now and then so host queues stay short */
    if ((i & 1023u) == 1023u)
      gt_array_run(c->arr, 4);
  }
  return GT_OK;
}

/* The set-up: configuration, shading and surfaces to the nodes, until the
 * array is quiet, then SETUP_END and a check that every node's share
 * fitted its memory. */
static int set_up(link_ctx *c, const gt_mapped_scene *ms, const char *scene_path,
                  const gt_render_opts *o, gt_render_result *res, uint64_t *host_emitted) {
  int rc;
  if ((rc = send_config(c, ms, o)) || (rc = send_shading(c, ms, scene_path)) ||
      (rc = send_sampling(c, o)))
    return rc;
  /* every node configured (a node just reset drops link packets until it
   * is) before any surface is handed from node to node */
  if ((rc = status_wave(c)) || (rc = send_surfaces(c, ms, o, scene_path, host_emitted)) ||
      (rc = wait_quiet(c, *host_emitted, 0, 0, &res->waves)))
    return rc;
  if ((rc = request_all(c, GT_H_SETUP_END)) || (rc = status_wave(c)))
    return rc;
  return check_memory(c);
}

/* Every node's time so far (NULL without a clock, or out of memory:
 * the statistics then go without it). */
static gt_array_node_time *node_times(link_ctx *c) {
  gt_array_clock k;
  if (!gt_array_clock_of(c->arr, &k))
    return NULL;
  gt_array_node_time *t = calloc(c->n, sizeof *t);
  for (unsigned id = 0; t && id < c->n; id++)
    gt_array_node_time_of(c->arr, id, &t[id]);
  return t;
}

/* The array's time now (0 without a clock). */
static uint64_t array_now(const gt_array *a) {
  gt_array_clock k;
  return gt_array_clock_of(a, &k) ? k.now : 0;
}

/* The frame: START, then status waves until it is over. */
static int run_frame(link_ctx *c, const gt_render_opts *o, uint64_t host_emitted,
                     gt_render_result *res) {
  int rc;
  res->line_bytes_setup = line_bytes(c->arr, c->n);
  res->clock_setup_end = array_now(c->arr);
  gt_array_node_time *at_start = node_times(c);
  double t0 = now_seconds();
  if ((rc = request_all(c, GT_H_START)))
    return rc;
  res->waves = 0;
  uint64_t rays = (uint64_t)o->width * o->height * (o->samples_k ? o->samples_k * o->samples_k : 1);
  if ((rc = wait_quiet(c, host_emitted, o->progress, rays, &res->waves))) {
    free(at_start);
    return rc;
  }
  res->frame_complete = 1;
  res->clock_frame_end = array_now(c->arr);
  res->node_time_frame = node_times(c);
  for (unsigned id = 0; at_start && res->node_time_frame && id < c->n; id++) {
    gt_array_node_time *f = &res->node_time_frame[id];
    const gt_array_node_time *s = &at_start[id];
    f->busy -= s->busy;
    f->blocked -= s->blocked;
    f->idle -= s->idle;
    f->steps -= s->steps;
    for (int l = 0; l < 6; l++) {
      f->link[l].packets -= s->link[l].packets;
      f->link[l].bytes -= s->link[l].bytes;
      f->link[l].fill_area -= s->link[l].fill_area;
    }
    f->line_to_node_bytes -= s->line_to_node_bytes;
    f->line_to_host_bytes -= s->line_to_host_bytes;
    f->line_to_node_busy -= s->line_to_node_busy;
    f->line_to_host_busy -= s->line_to_host_busy;
  }
  free(at_start);
  res->seconds_frame = now_seconds() - t0;
  res->line_bytes_frame = line_bytes(c->arr, c->n) - res->line_bytes_setup;
  return GT_OK;
}

/* A node's counters into the totals and its row of the per-node table. */
static void add_counters(gt_render_result *res, unsigned id, const gt_hm_counters *ctr) {
  for (unsigned k = 0; k < GT_CTR_COUNT; k++) {
    uint32_t v = ctr->value[k];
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
  uint64_t passes = res->node[id][GT_NODE_RAY_PASSES] + res->node[id][GT_NODE_RETURN_PASSES];
  if (passes > res->t_p)
    res->t_p = passes;
}

/* One message of node id's read-back (len as gt_array_host_recv gave it):
 * its counters, a row segment of its tile into the image, or the end of
 * the tile. Anything else ends the render. */
static int take_readback(link_ctx *c, unsigned id, const gt_render_opts *o, int len,
                         gt_render_result *res, int *done_ctr, int *done_pix) {
  const uint8_t *m = c->buf;
  int type = len > 0 ? gt_hm_type(m, (size_t)len) : GT_ESHORT;
  gt_hm_counters ctr;
  gt_hm_pixels px;
  uint32_t sum[3 * GT_HM_SUMS_PER_MSG];
  gt_hm_sums sm = {0, 0, 0, sum};
  if (type == GT_H_SUMS && res->sums && gt_hm_sums_decode(m, (size_t)len, &sm) == GT_OK &&
      sm.y < o->height + 2 * GT_SUMS_MARGIN && sm.x0 + sm.count <= o->width + 2 * GT_SUMS_MARGIN) {
    /* a tile's and its apron's sums: the neighbours' overlaps add up, and
     * what lies past the image's edges is reflected back in */
    unsigned y = gt_sample_reflect((int)sm.y - (int)GT_SUMS_MARGIN, o->height);
    for (unsigned k = 0; k < sm.count; k++) {
      unsigned x = gt_sample_reflect((int)(sm.x0 + k) - (int)GT_SUMS_MARGIN, o->width);
      uint32_t *to = res->sums + ((size_t)y * o->width + x) * 3;
      for (int ch = 0; ch < 3; ch++)
        to[ch] += sum[3 * k + (unsigned)ch];
    }
    res->sums_pixels += sm.count;
    res->readback_bytes += (uint64_t)len;
  } else if (type == GT_H_COUNTERS && gt_hm_counters_decode(m, (size_t)len, &ctr) == GT_OK) {
    add_counters(res, id, &ctr);
    *done_ctr = 1;
  } else if (type == GT_H_PIXELS && gt_hm_pixels_decode(m, (size_t)len, &px) == GT_OK &&
             px.y < o->height && px.x0 + px.count <= o->width) {
    memcpy(res->rgb + ((size_t)px.y * o->width + px.x0) * 3, px.rgb, 3u * px.count);
    res->readback_bytes += (uint64_t)len;
  } else if (type == GT_H_PIXELS_END && gt_hm_pixels_end_decode(m, (size_t)len) == GT_OK) {
    *done_pix = 1;
  } else {
    return unexpected(c, id, m, len);
  }
  return GT_OK;
}

/* Counters and pixels of every node: both requests to all, then each
 * node's answers in turn. */
static int read_back(link_ctx *c, const gt_render_opts *o, gt_render_result *res) {
  uint64_t before = res->line_bytes_setup + res->line_bytes_frame;
  request_all(c, GT_H_COUNTERS_REQ);
  request_all(c, GT_H_PIXELS_REQ);
  gt_array_run(c->arr, 2);
  for (unsigned id = 0; id < c->n; id++) {
    int done_ctr = 0, done_pix = 0, len, rc;
    while (!(done_ctr && done_pix)) {
      len = gt_array_host_recv(c->arr, id, c->buf, MSG_MAX);
      if (len == 0) {
        uint64_t work = gt_array_run(c->arr, 1);
        if (gt_array_failed(c->arr, c->err, c->errcap))
          return GT_EFAIL;
        if (work == 0 && gt_array_stall_is_exact(c->arr)) {
          char nm[160];
          node_name(c, id, nm, sizeof nm);
          snprintf(c->err, c->errcap, "%s stopped before its read-back was done (%s missing)", nm,
                   done_ctr ? "pixels" : "counters");
          return GT_EFAIL;
        }
        continue;
      }
      if ((rc = take_readback(c, id, o, len, res, &done_ctr, &done_pix)))
        return rc;
    }
  }
  /* sampled: every pixel's sum is whole now; round it once */
  for (size_t k = 0; res->sums && k < (size_t)o->width * o->height * 3; k++)
    res->rgb[k] = gt_pixel_to_u8(gt_sum_to_q12(res->sums[k]));
  res->line_bytes_readback = line_bytes(c->arr, c->n) - before;
  res->clock_readback_end = array_now(c->arr);
  return GT_OK;
}

/* The clock's account of every node, and the timeline if recorded. */
static void collect_clock(link_ctx *c, gt_render_result *res) {
  if (!gt_array_clock_of(c->arr, &res->clock))
    return;
  res->node_time = node_times(c);
  if (!res->node_time || !res->node_time_frame)
    return; /* the statistics go without it (out of memory at the end) */
  res->has_clock = 1;
  gt_array_timeline t0;
  if (!gt_array_timeline_of(c->arr, 0, &t0))
    return;
  res->timeline = calloc(c->n, sizeof *res->timeline);
  res->timeline_state = calloc((size_t)c->n * (t0.buckets ? t0.buckets : 1), sizeof(uint32_t[3]));
  if (!res->timeline || !res->timeline_state) {
    free(res->timeline);
    free(res->timeline_state);
    res->timeline = NULL;
    res->timeline_state = NULL;
    return;
  }
  for (unsigned id = 0; id < c->n; id++) {
    gt_array_timeline t;
    gt_array_timeline_of(c->arr, id, &t);
    memcpy(res->timeline_state + (size_t)id * t0.buckets, t.state, t0.buckets * sizeof t.state[0]);
    res->timeline[id] = t;
    res->timeline[id].buckets = t0.buckets;
    res->timeline[id].state = (const uint32_t(*)[3])(res->timeline_state + (size_t)id * t0.buckets);
  }
}

/* The per-node table and the totals from the last status wave, the
 * mailboxes and the lines. */
static void collect_stats(link_ctx *c, const gt_mapped_scene *ms, gt_render_result *res) {
  for (unsigned id = 0; id < c->n; id++) {
    const gt_hm_status *s = &c->st[id];
    res->node[id][GT_NODE_SURFACES] = s->surfaces;
    res->node[id][GT_NODE_MEM] = s->arena_peak / (GT_REFERENCE ? 8u : 1u);
    res->node[id][GT_NODE_MAILBOX_PEAK] = gt_array_mailbox_peak(c->arr, id);
    res->node[id][GT_NODE_SELFQ_PEAK] = s->selfq_peak / GT_MAILBOX_SCALE;
    res->stored_surfaces += s->surfaces;
    res->setup_bytes += res->node[id][GT_NODE_SETUP_BYTES];
    if (res->node[id][GT_NODE_MEM] > res->mem_peak) {
      res->mem_peak = res->node[id][GT_NODE_MEM];
      res->mem_peak_node = id;
    }
  }
  gt_array_schedule_stats(c->arr, &res->delayed_packets, &res->delay_rounds);
  res->unique_surfaces = ms->nsurf;
  collect_clock(c, res);
  for (unsigned id = 0; id < c->n; id++) {
    gt_hl_stats ls;
    if (!gt_array_line_stats(c->arr, id, &ls))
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
}

int gt_render(const gt_nff_scene *scene, const char *scene_path, const gt_render_opts *o,
              gt_render_result *res, char *err, size_t errcap) {
  gt_mapped_scene ms;
  int rc;
  memset(res, 0, sizeof *res);
  if ((rc = gt_map_scene(scene, scene_path, o->width, o->height, o->ambient, &ms, err, errcap)))
    return rc;
  if (o->aperture &&
      (rc = gt_map_lens(scene, o->aperture, o->focal_mm, o->focus, &ms, err, errcap)) != GT_OK) {
    gt_map_free(&ms);
    return rc;
  }
  rc = gt_render_mapped(&ms, scene_path, o, res, err, errcap);
  res->fog = scene->has_fog;
  res->sphere_lights = res->parallelogram_lights = res->lobe_materials = 0;
  for (int i = 0; i < scene->nlights; i++) {
    res->sphere_lights += scene->lights[i].shape == GT_NFF_SPHERE_LIGHT;
    res->parallelogram_lights += scene->lights[i].shape == GT_NFF_PARALLELOGRAM_LIGHT;
  }
  for (int i = 0; i < scene->nmaterials; i++)
    res->lobe_materials += scene->materials[i].gloss || scene->materials[i].translucency;
  res->fog_density = scene->fog_density;
  res->fog_base = scene->fog_base;
  res->fog_thickness = scene->fog_thickness;
  res->moving_surfaces = ms.nmoving;
  if (o->aperture) {
    double view[3];
    for (int a = 0; a < 3; a++)
      view[a] = scene->at[a] - scene->from[a];
    res->lens_focus =
        o->focus > 0 ? o->focus : sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]);
    res->lens_radius = (uint64_t)ms.cam.lens_radius;
  }
  gt_map_free(&ms);
  return rc;
}

int gt_render_mapped(const gt_mapped_scene *ms, const char *scene_path, const gt_render_opts *o,
                     gt_render_result *res, char *err, size_t errcap) {
  gt_array *arr = NULL;
  int rc;
  memset(res, 0, sizeof *res);
  if ((rc = create_array(o, &arr, err, errcap)))
    return rc;
  link_ctx c = {
      arr, gt_array_node_count(arr), malloc(MSG_MAX), NULL, err, errcap, NULL, malloc(REC_MAX),
      NULL};
  c.st = calloc(c.n, sizeof *c.st);
  c.ram = calloc(c.n, sizeof *c.ram);
  c.lacks = calloc(c.n, sizeof *c.lacks);
  res->node = calloc(c.n, sizeof *res->node);
  res->rgb = calloc((size_t)o->width * o->height, 3);
  if (o->samples_k && !(res->sums = calloc((size_t)o->width * o->height, 3 * sizeof *res->sums)))
    res->rgb = (free(res->rgb), NULL); /* reported below */
  res->nodes = c.n;
  res->width = o->width;
  res->height = o->height;
  uint64_t host_emitted = 0;
  double t0 = now_seconds();
  if (!c.buf || !c.rec || !c.st || !c.ram || !c.lacks || !res->node || !res->rgb) {
    snprintf(err, errcap, "out of memory");
    rc = GT_ENOMEM;
    goto out;
  }
  if ((rc = identify_wave(&c, o)) || (rc = check_features(&c, ms, o->dims, scene_path)) ||
      (rc = check_options_used(&c, ms, o, scene_path)) ||
      (rc = set_up(&c, ms, scene_path, o, res, &host_emitted)))
    goto out;
  res->seconds_setup = now_seconds() - t0;
  if ((rc = run_frame(&c, o, host_emitted, res)) || (rc = read_back(&c, o, res)) ||
      (rc = status_wave(&c)))
    goto out;
  collect_stats(&c, ms, res);
  rc = GT_OK;
out:
  if (rc != GT_OK && o->progress)
    fputc('\n', stderr);
  free(c.buf);
  free(c.rec);
  free(c.st);
  free(c.ram);
  free(c.lacks);
  gt_array_destroy(arr);
  return rc;
}

void gt_render_result_free(gt_render_result *res) {
  free(res->rgb);
  free(res->sums);
  free(res->node);
  free(res->node_time);
  free(res->node_time_frame);
  free(res->timeline);
  free(res->timeline_state);
  memset(res, 0, sizeof *res);
}
