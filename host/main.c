/*
 * main.c - the gridtrace command: the tool's own options, the choice of
 * command, and `gridtrace render`.
 *
 *   gridtrace render SCENE.nff|SCENE.obj -o OUT.png [options]
 *
 * The options of every command are in host/gt_options.c; gridtrace(1)
 * (docs/gridtrace.1) describes them. Exit status (gt_errors.h): 0
 * success, 2 invalid input (scene or argument), 3 out of memory (the
 * scene does not fit the nodes' memory, or the host's), 1 anything else.
 * On failure no output file is left behind.
 */
#include <errno.h>
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "gt_config.h"
#include "gt_analyze.h"
#include "gt_args.h"
#include "gt_bridge.h"
#include "gt_cli.h"
#include "gt_commands.h"
#include "gt_errors.h"
#include "gt_lines.h"
#include "gt_output.h"
#include "gt_plot.h"
#include "gt_sim.h"
#include "gt_wire.h"
#include "gt_render.h"
#include "gt_sample.h"
#include "nff.h"
#include "obj.h"

static int run_reference(int argc, char **argv) {
  char self[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 32);
  if (n <= 0) {
    fprintf(stderr, "gridtrace: cannot locate the reference build\n");
    return GT_EXIT_FAIL;
  }
  self[n] = 0;
  char *slash = strrchr(self, '/');
  strcpy(slash ? slash + 1 : self, "gridtrace-reference");
  argv[0] = self;
  execv(self, argv);
  fprintf(stderr, "gridtrace: cannot run %s: %s\n", self, strerror(errno));
  (void)argc;
  return GT_EXIT_FAIL;
}

/* The array, one cell per node, coloured by its load: ray + return
 * passes, or (busy) its busy time in the frame on the 68000 clock. */
static int write_heatmap(const char *path, const gt_render_result *r, const gt_render_opts *o,
                         const char *scene, int busy, char *err, size_t errcap) {
  double *v = malloc(r->nodes * sizeof *v);
  gt_canvas c;
  char title[300];
  memset(&c, 0, sizeof c);
  if (!v) {
    snprintf(err, errcap, "%s: out of memory", path);
    return GT_ENOMEM;
  }
  busy = busy && r->has_clock && r->clock.timed;
  for (unsigned i = 0; i < r->nodes; i++)
    v[i] = busy ? (double)r->node_time_frame[i].busy / r->clock.hz
                : (double)(r->node[i][GT_NODE_RAY_PASSES] + r->node[i][GT_NODE_RETURN_PASSES]);
  const char *base = strrchr(scene, '/');
  if (busy)
    snprintf(title, sizeof title, "busy time per node: %s on %ux%u%s%.0u, frame %.1f s",
             base ? base + 1 : scene, o->dims[0], o->dims[1], o->cubic ? "x" : "",
             o->cubic ? o->dims[2] : 0,
             (double)(r->clock_frame_end - r->clock_setup_end) / r->clock.hz);
  else
    snprintf(title, sizeof title, "load per node: %s on %ux%u%s%.0u, T_P %llu",
             base ? base + 1 : scene, o->dims[0], o->dims[1], o->cubic ? "x" : "",
             o->cubic ? o->dims[2] : 0, (unsigned long long)r->t_p);
  /* rows top to bottom, like the image: array y runs down the picture */
  int rc = gt_heatmap_oriented(&c, v, o->dims[0], o->dims[1], o->dims[2], title,
                               busy ? "busy s (10 MHz 68000)" : "ray + return passes", 1);
  if (rc == GT_OK) {
    rc = gt_canvas_write_png(&c, path, err, errcap);
  } else {
    snprintf(err, errcap, "%s: cannot draw the heatmap", path);
    /* the counts are the render's, not the user's: not invalid input */
    rc = rc == GT_ENOMEM ? rc : GT_EFAIL;
  }
  gt_canvas_free(&c);
  free(v);
  return rc;
}

/* Every node's state against the clock, set-up to read-back. */
static int write_timeline(const char *path, const gt_render_result *r, const gt_render_opts *o,
                          const char *scene, char *err, size_t errcap) {
  if (!r->timeline || !r->clock.timed || !r->timeline[0].buckets) {
    snprintf(err, errcap, "%s: no timeline was recorded", path);
    return GT_EFAIL;
  }
  gt_canvas c;
  char title[300];
  const char *base = strrchr(scene, '/');
  snprintf(title, sizeof title, "%s on %ux%u%s%.0u: %.1f s at 10 MHz, %u baud host lines",
           base ? base + 1 : scene, o->dims[0], o->dims[1], o->cubic ? "x" : "",
           o->cubic ? o->dims[2] : 0, (double)r->clock_readback_end / r->clock.hz, r->clock.baud);
  memset(&c, 0, sizeof c);
  int rc =
      gt_timeline(&c, r->nodes, r->timeline[0].buckets, (const uint32_t(*)[3])r->timeline_state,
                  (double)r->timeline[0].bucket_len / r->clock.hz, title);
  if (rc == GT_OK)
    rc = gt_canvas_write_png(&c, path, err, errcap);
  else
    snprintf(err, errcap, "%s: cannot draw the timeline", path);
  gt_canvas_free(&c);
  return rc == GT_EINVAL ? GT_EFAIL : rc;
}

/* "X,Y,Z" into v (finite numbers only). */
static int parse_triple(const char *s, double v[3]) {
  char *end;
  for (int k = 0; k < 3; k++) {
    if (!s || !*s)
      return -1;
    v[k] = strtod(s, &end);
    if (end == s || !isfinite(v[k]) || (k < 2 ? *end != ',' : *end != 0))
      return -1;
    s = end + 1;
  }
  return 0;
}

/* ---------------- gridtrace render: the command line */

typedef struct {
  const char *scene_path, *out, *stats, *heatmap;
  unsigned long dims[3], size[3];
  int ndims, quiet, reference, seed_given, baud_given, timing_given;
  const char *timeline;
  int heatmap_busy;
  unsigned long samples;           /* --samples N (N = k * k) */
  int sampler_given, filter_given; /* --sampler, --filter */
  int focal_given, focus_given;    /* --focal-length, --focus (they need --aperture) */
  const char *transport, *ports, *device;
  unsigned long baud;
  uint16_t vid, pid;
  gt_obj_options oo;
  gt_render_opts o;
} render_args;

static void render_defaults(render_args *a) {
  memset(a, 0, sizeof *a);
  a->dims[0] = a->dims[1] = 10;
  a->dims[2] = 1;
  a->ndims = 2;
  a->transport = "sim";
  a->baud = 115200;
  a->oo.up[1] = 1;
  a->oo.angle = 45;
  a->o.node_ram = GT_NODE_RAM_DEFAULT;
  a->o.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  a->o.max_depth = GT_MAX_DEPTH_DEFAULT;
  a->o.ambient = 0.1;
  a->samples = 1;
  a->o.sampler = GT_SAMPLER_JITTERED;
  a->o.filter = GT_FILTER_BOX;
  a->o.focal_mm = 50;
}

/* --samples, --sampler, --filter (docs/sampling.md). */
static int take_sampling_option(const gt_cli *c, int key, render_args *a) {
  static const char *const samplers[] = {"regular", "jittered", "random"};
  static const char *const filters[] = {"box", "tent", "gaussian", "mitchell"};
  const char *v = c->value ? c->value : "";
  unsigned long n, k;
  if (key == GT_OPT_SAMPLE_COUNT) {
    if (gt_arg_uint(c->value, 1, GT_SAMPLE_K_MAX * GT_SAMPLE_K_MAX, &n) < 0)
      n = 0;
    for (k = 1; k * k < n; k++)
      ;
    if (!n || k * k != n)
      return gt_cli_error(c->cmd,
                          "--samples '%s': expected a square k*k, k 1..32 (1, 4, 9, 16, 25, ..., "
                          "1024)",
                          v);
    a->samples = n;
    return 0;
  }
  int sampler = key == GT_OPT_SAMPLER;
  const char *const *names = sampler ? samplers : filters;
  for (int i = 0; i < (sampler ? GT_SAMPLERS : GT_FILTERS); i++)
    if (!strcmp(v, names[i])) {
      *(sampler ? &a->o.sampler : &a->o.filter) = i;
      *(sampler ? &a->sampler_given : &a->filter_given) = 1;
      return 0;
    }
  return sampler
             ? gt_cli_error(c->cmd, "--sampler '%s': expected jittered, regular or random", v)
             : gt_cli_error(c->cmd, "--filter '%s': expected box, tent, gaussian or mitchell", v);
}

/* A value that is a path: anything but missing. */
static int take_path(const gt_cli *c, const char *what, const char **to) {
  if (!c->value)
    return gt_cli_error(c->cmd, "%s needs %s", c->opt, what);
  *to = c->value;
  return 0;
}

/* A number in [lo, hi] (inclusive unless open): 0 or -1. */
static int real_in(const char *v, double lo, double hi, int open, double *out) {
  char *end;
  double d = v ? strtod(v, &end) : -1;
  if (!v || end == v || *end || !isfinite(d) || !(open ? d > lo && d < hi : d >= lo && d <= hi))
    return -1;
  *out = d;
  return 0;
}

/* --array NxN | NxNxN */
static int take_shape(const gt_cli *c, render_args *a) {
  const char *v = c->value ? c->value : "";
  a->ndims = gt_arg_dims(c->value, 255, a->dims);
  if (a->ndims == 2)
    a->dims[2] = 1;
  if (a->ndims != 2 && a->ndims != 3)
    return gt_cli_error(c->cmd, "--array '%s': expected NxN or NxNxN, each 1..255", v);
  if (a->ndims == 3 && !(a->dims[0] == a->dims[1] && a->dims[1] == a->dims[2]))
    return gt_cli_error(c->cmd, "--array '%s': a cubic array must be n x n x n", v);
  if (a->ndims == 2 && a->dims[0] != a->dims[1])
    return gt_cli_error(c->cmd, "--array '%s': a square array must be n x n", v);
  return 0;
}

/* The nodes' memory, mailboxes and ray depth, and the image size. */
static int take_array_option(const gt_cli *c, int key, render_args *a) {
  const char *v = c->value ? c->value : "";
  unsigned long x;
  switch (key) {
  case GT_OPT_ARRAY:
    return take_shape(c, a);
  case GT_OPT_SIZE:
    if (gt_arg_dims(c->value, 4096, a->size) != 2)
      return gt_cli_error(c->cmd, "--size '%s': expected WxH, each 1..4096", v);
    return 0;
  case GT_OPT_NODE_RAM:
    if (gt_arg_uint(c->value, 1, 0x7FFFFFFFul, &x) != 0)
      return gt_cli_error(c->cmd, "--node-ram '%s': expected a byte count", v);
    a->o.node_ram = (uint32_t)x;
    return 0;
  case GT_OPT_MAILBOX:
    if (gt_arg_uint(c->value, 256, 65535, &x) != 0)
      return gt_cli_error(c->cmd, "--mailbox '%s': expected a byte count 256..65535", v);
    a->o.mailbox_bytes = (uint32_t)x;
    return 0;
  default: /* GT_OPT_MAX_DEPTH */
    if (gt_arg_uint(c->value, 1, GT_MAX_DEPTH, &x) != 0)
      return gt_cli_error(c->cmd, "--max-depth '%s': expected 1..15", v);
    a->o.max_depth = (unsigned)x;
    return 0;
  }
}

/* Where the nodes are and how the host reaches them. */
static int take_transport_option(const gt_cli *c, int key, render_args *a) {
  const char *v = c->value ? c->value : "";
  double t;
  switch (key) {
  case GT_OPT_TRANSPORT:
    if (strcmp(v, "sim") && strcmp(v, "native") && strcmp(v, "qemu") && strcmp(v, "serial") &&
        strcmp(v, "usb") && strcmp(v, "hid"))
      return gt_cli_error(c->cmd,
                          "--transport '%s': expected sim, native, qemu, serial, usb or hid", v);
    a->transport = v;
    return 0;
  case GT_OPT_PORT:
    if (!*v)
      return gt_cli_error(c->cmd, "%s needs P0,P1,...", c->opt);
    a->ports = v;
    return 0;
  case GT_OPT_BAUD:
    if (gt_arg_uint(c->value, 1, 4000000, &a->baud) || !gt_lines_baud_ok(a->baud))
      return gt_cli_error(c->cmd, "--baud '%s': expected a serial rate such as 115200", v);
    a->baud_given = 1;
    return 0;
  case GT_OPT_DEVICE:
    if (gt_parse_vidpid(c->value, &a->vid, &a->pid) != GT_OK)
      return gt_cli_error(c->cmd, "--device '%s': expected VID:PID, four hex digits each", v);
    a->device = v;
    return 0;
  case GT_OPT_LINE_TIMEOUT:
    if (real_in(c->value, 0, 3600, 0, &t) || t <= 0)
      return gt_cli_error(c->cmd, "--line-timeout '%s': expected seconds, 0..3600", v);
    a->o.line_timeout_ms = (uint32_t)(t * 1000);
    return 0;
  default: /* GT_OPT_TRACE_HOST */
    return take_path(c, "a directory", &a->o.trace_dir);
  }
}
/* The in-process array's schedule and faults, and the nodes' octree. */
static int take_sim_option(const gt_cli *c, int key, render_args *a) {
  const char *v = c->value ? c->value : "";
  unsigned long node, round;
  char nbuf[32];
  const char *rest;
  switch (key) {
  case GT_OPT_SCHEDULE:
    if (strcmp(v, "round-robin") && strcmp(v, "random"))
      return gt_cli_error(c->cmd, "--schedule '%s': expected round-robin or random", v);
    a->o.schedule = !strcmp(v, "random") ? GT_SCHEDULE_RANDOM : GT_SCHEDULE_ROUND_ROBIN;
    return 0;
  case GT_OPT_SEED: /* as `gridtrace array --seed` reads it */
    if (gt_arg_uint(c->value, 0, ULONG_MAX, &node) < 0)
      return gt_cli_error(c->cmd, "--seed '%s': expected a non-negative integer", v);
    a->o.seed = node;
    a->seed_given = 1;
    return 0;
  case GT_OPT_THREADS:
    if (gt_arg_uint(c->value, 1, 64, &node) < 0)
      return gt_cli_error(c->cmd, "--threads '%s': expected 1..64", v);
    a->o.threads = (unsigned)node;
    return 0;
  case GT_OPT_TIMING:
    if (strcmp(v, "none") && strcmp(v, "68000"))
      return gt_cli_error(c->cmd, "--timing '%s': expected none or 68000", v);
    a->o.timing = !strcmp(v, "68000") ? GT_TIMING_68000 : GT_TIMING_NONE;
    a->timing_given = 1;
    return 0;
  case GT_OPT_QUANTUM:
    if (gt_arg_uint(c->value, 1, 100000000, &node) < 0)
      return gt_cli_error(c->cmd, "--quantum '%s': expected 1..100000000", v);
    a->o.quantum = (uint32_t)node;
    return 0;
  case GT_OPT_FREEZE_NODE: /* N@R: node N hangs at window R of the in-process array */
    rest = gt_arg_split(c->value, '@', nbuf, sizeof nbuf);
    if (!rest || gt_arg_uint(nbuf, 0, 65534, &node) < 0 ||
        gt_arg_uint(rest, 0, ULONG_MAX, &round) < 0)
      return gt_cli_error(c->cmd, "--freeze-node '%s': expected NODE@ROUND, e.g. 44@2000", v);
    a->o.freeze_node = (unsigned)node + 1u;
    a->o.freeze_round = round;
    return 0;
  default: /* GT_OPT_ACCEL */
    if (strcmp(v, "octree") && strcmp(v, "none"))
      return gt_cli_error(c->cmd, "--accel '%s': expected octree or none", v);
    a->o.accel_none = !strcmp(v, "none");
    return 0;
  }
}

/* The light, and the camera of an OBJ scene. */
static int take_camera_option(const gt_cli *c, int key, render_args *a) {
  const char *v = c->value ? c->value : "";
  char buf[256];
  const char *rest;
  switch (key) {
  case GT_OPT_AMBIENT:
    if (real_in(c->value, 0, 1, 0, &a->o.ambient))
      return gt_cli_error(c->cmd, "--ambient '%s': expected a number 0..1", v);
    return 0;
  case GT_OPT_VIEW:
    rest = gt_arg_split(c->value, ':', buf, sizeof buf);
    if (!rest || parse_triple(buf, a->oo.from) || parse_triple(rest, a->oo.at))
      return gt_cli_error(c->cmd, "--view '%s': expected FX,FY,FZ:AX,AY,AZ", v);
    a->oo.has_view = 1;
    return 0;
  case GT_OPT_UP:
    if (parse_triple(c->value, a->oo.up))
      return gt_cli_error(c->cmd, "--up '%s': expected X,Y,Z", v);
    return 0;
  case GT_OPT_APERTURE: /* f-numbers: the lens diameter is the focal length over it */
    if (real_in(c->value, 0, 1e6, 1, &a->o.aperture))
      return gt_cli_error(c->cmd, "--aperture '%s': expected an f-number, > 0 (e.g. 2.8)", v);
    return 0;
  case GT_OPT_FOCAL_LENGTH:
    a->focal_given = 1;
    if (real_in(c->value, 0, 1e6, 1, &a->o.focal_mm))
      return gt_cli_error(c->cmd, "--focal-length '%s': expected millimetres, > 0 (e.g. 50)", v);
    return 0;
  case GT_OPT_FOCUS:
    a->focus_given = 1;
    if (real_in(c->value, 0, 1e12, 1, &a->o.focus))
      return gt_cli_error(c->cmd, "--focus '%s': expected a distance in scene units, > 0", v);
    return 0;
  default: /* GT_OPT_FOV */
    if (real_in(c->value, 0, 180, 1, &a->oo.angle))
      return gt_cli_error(c->cmd, "--fov '%s': expected degrees, > 0 and < 180", v);
    return 0;
  }
}

static int take_render_option(gt_cli *c, int key, void *ctx) {
  render_args *a = ctx;
  switch (key) {
  case GT_CLI_OPERAND:
    if (a->scene_path)
      return gt_cli_error(c->cmd, "unexpected argument '%s'", c->value);
    a->scene_path = c->value;
    return 0;
  case GT_OPT_OUTPUT:
  case GT_OPT_STATS:
  case GT_OPT_HEATMAP:
    return take_path(c, "a file name",
                     key == GT_OPT_OUTPUT  ? &a->out
                     : key == GT_OPT_STATS ? &a->stats
                                           : &a->heatmap);
  case GT_OPT_REFERENCE:
    a->reference = 1;
    return 0;
  case GT_OPT_QUIET:
    a->quiet = 1;
    return 0;
  case GT_OPT_ARRAY:
  case GT_OPT_SIZE:
  case GT_OPT_NODE_RAM:
  case GT_OPT_MAILBOX:
  case GT_OPT_MAX_DEPTH:
    return take_array_option(c, key, a);
  case GT_OPT_TRANSPORT:
  case GT_OPT_PORT:
  case GT_OPT_BAUD:
  case GT_OPT_DEVICE:
  case GT_OPT_LINE_TIMEOUT:
  case GT_OPT_TRACE_HOST:
    return take_transport_option(c, key, a);
  case GT_OPT_SCHEDULE:
  case GT_OPT_SEED:
  case GT_OPT_FREEZE_NODE:
  case GT_OPT_ACCEL:
  case GT_OPT_THREADS:
  case GT_OPT_TIMING:
  case GT_OPT_QUANTUM:
    return take_sim_option(c, key, a);
  case GT_OPT_TIMELINE:
    return take_path(c, "a file name", &a->timeline);
  case GT_OPT_SAMPLE_COUNT:
  case GT_OPT_SAMPLER:
  case GT_OPT_FILTER:
    return take_sampling_option(c, key, a);
  case GT_OPT_HEATMAP_OF:
    if (!c->value || (strcmp(c->value, "passes") && strcmp(c->value, "busy")))
      return gt_cli_error(c->cmd, "--heatmap-of '%s': expected passes or busy",
                          c->value ? c->value : "");
    a->heatmap_busy = !strcmp(c->value, "busy");
    return 0;
  default:
    return take_camera_option(c, key, a);
  }
}

static int is_sim(const render_args *a) {
  return !strcmp(a->transport, "sim");
}

static unsigned long node_count(const render_args *a) {
  return a->dims[0] * a->dims[1] * a->dims[2];
}

/* What the options ask for together, before --reference hands over. */
static int check_render_args(const render_args *a) {
  const gt_cli_command *cmd = &gt_cli_render;
  if (!a->scene_path)
    return gt_cli_error(cmd, "render needs a scene file");
  if (!a->out)
    return gt_cli_error(cmd, "render needs -o OUT.png");
  if (a->reference && !is_sim(a))
    return gt_cli_error(cmd, "--reference runs with --transport sim only, not '%s'", a->transport);
  if (a->o.schedule == GT_SCHEDULE_RANDOM && !is_sim(a))
    return gt_cli_error(cmd,
                        "--schedule random is for --transport sim (node processes and boards "
                        "keep their own time), not '%s'",
                        a->transport);
  if (a->o.freeze_node && !is_sim(a))
    return gt_cli_error(cmd,
                        "--freeze-node is for --transport sim, not '%s' (stop a node process "
                        "with SIGSTOP instead)",
                        a->transport);
  if (a->o.freeze_node && a->o.freeze_node > node_count(a))
    return gt_cli_error(cmd, "--freeze-node: the array has no node %u", a->o.freeze_node - 1u);
  if (a->seed_given && a->o.schedule != GT_SCHEDULE_RANDOM)
    return gt_cli_error(cmd, "--seed is for --schedule random");
  if (!is_sim(a) && (a->o.threads || a->timing_given || a->o.quantum || a->timeline))
    return gt_cli_error(cmd,
                        "--threads, --timing, --quantum and --timeline are for --transport sim "
                        "(the in-process array), not '%s'",
                        a->transport);
  if (a->timing_given && a->o.timing == GT_TIMING_NONE && (a->timeline || a->heatmap_busy))
    return gt_cli_error(cmd, "--%s needs the clock: not with --timing none",
                        a->timeline ? "timeline" : "heatmap-of busy");
  if (a->heatmap_busy && !a->heatmap)
    return gt_cli_error(cmd, "--heatmap-of needs --heatmap FILE.png");
  /* sampled: more than one sample, or a sampler or filter asked for; one
   * sample without either is the frame of before, bit for bit */
  if ((a->samples > 1 || a->sampler_given || a->filter_given) && a->reference)
    return gt_cli_error(cmd, "--samples, --sampler and --filter are not for --reference (its "
                             "pixel sums are doubles; sampling adds exact integers)");
  if ((a->focal_given || a->focus_given) && !a->o.aperture)
    return gt_cli_error(cmd, "--%s is for the lens: it needs --aperture",
                        a->focal_given ? "focal-length" : "focus");
  if (a->o.aperture && a->reference)
    return gt_cli_error(cmd, "--aperture is not for --reference (the lens is the fixed-point "
                             "nodes' own, keyed on pixel and sample)");
  if (a->o.sampler == GT_SAMPLER_RANDOM && a->o.filter != GT_FILTER_BOX)
    return gt_cli_error(cmd, "--sampler random needs --filter box (the filter table weighs each "
                             "sample by its subpixel, and a random sample has none)");
  return 0;
}

static int is_remote(const render_args *a) {
  return !strcmp(a->transport, "serial") || !strcmp(a->transport, "usb") ||
         !strcmp(a->transport, "hid");
}

/* The options of real host lines, and the node program of the process
 * transports (into node_prog and node_argv). */
static int choose_transport(render_args *a, char *node_prog, size_t cap, const char **node_argv) {
  const gt_cli_command *cmd = &gt_cli_render;
  int usb = !strcmp(a->transport, "usb") || !strcmp(a->transport, "hid");
  if (a->ports && strcmp(a->transport, "serial"))
    return gt_cli_error(cmd, "--port is for --transport serial, not '%s'", a->transport);
  if (a->device && !usb)
    return gt_cli_error(cmd, "--device is for --transport usb or hid, not '%s'", a->transport);
  if (!strcmp(a->transport, "serial") && !a->ports)
    return gt_cli_error(cmd, "--transport serial needs --port P0,P1,... (one per node)");
  if (usb && !a->device)
    return gt_cli_error(cmd, "--transport %s needs --device VID:PID", a->transport);
  if (a->ports && gt_lines_count(a->ports) != node_count(a))
    return gt_cli_error(cmd,
                        "--port lists %u ports, but the array has %lu nodes: give one per "
                        "node, in node-id order",
                        gt_lines_count(a->ports), node_count(a));
  if (is_remote(a)) {
    a->o.transport = GT_TRANSPORT_LINES;
  } else if (!is_sim(a)) {
    char err[1024];
    int rc = gt_node_program(a->transport, node_prog, cap, node_argv, err, sizeof err);
    if (rc != GT_OK) {
      fprintf(stderr, "gridtrace: %s\n", err);
      return gt_exit_status(rc);
    }
    a->o.transport = GT_TRANSPORT_PROCS;
    a->o.node_argv = node_argv;
  }
  return 0;
}

/* The scene file (NFF, or OBJ framed by the camera options), and the
 * render options that depend on it. */
static int load_render_scene(render_args *a, gt_nff_scene *scene) {
  char err[1024];
  memset(scene, 0, sizeof *scene);
  int is_obj = gt_obj_is_obj_path(a->scene_path);
  if (a->oo.has_view && !is_obj)
    return gt_cli_error(&gt_cli_render,
                        "--view '%s': only for OBJ scenes (an NFF file has its own view)",
                        a->scene_path);
  a->oo.width = (int)a->size[0];
  a->oo.height = (int)a->size[1];
  int rc = is_obj ? gt_obj_load(a->scene_path, &a->oo, scene, err, sizeof err)
                  : gt_nff_load(a->scene_path, scene, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  gt_render_opts *o = &a->o;
  for (int k = 0; k < 3; k++)
    o->dims[k] = (uint8_t)a->dims[k];
  o->cubic = a->ndims == 3;
  o->width = a->size[0] ? (unsigned)a->size[0] : (unsigned)scene->res[0];
  o->height = a->size[0] ? (unsigned)a->size[1] : (unsigned)scene->res[1];
  o->progress = !a->quiet && isatty(2);
  if (a->samples > 1 || a->sampler_given || a->filter_given) {
    unsigned k = 1;
    while (k * k < a->samples)
      k++;
    o->samples_k = k;
    if (a->samples == 1 && !a->sampler_given)
      o->sampler = GT_SAMPLER_REGULAR; /* one sample, a filter: the pixel centre */
  }
  if (o->samples_k &&
      (o->width * o->samples_k > GT_PIXEL_MAX || o->height * o->samples_k > GT_PIXEL_MAX)) {
    gt_nff_free(scene);
    return gt_cli_error(&gt_cli_render,
                        "--samples %lu: the packets carry subpixels in 12 bits, so width and "
                        "height times %u must be at most 4096 (the image is %ux%u)",
                        a->samples, o->samples_k, o->width, o->height);
  }
  if (o->width < o->dims[0] || o->height < o->dims[1]) {
    gt_nff_free(scene);
    return gt_cli_error(&gt_cli_render,
                        "--size %ux%u: the %lux%lu array needs at least one pixel per node "
                        "row and column",
                        o->width, o->height, a->dims[0], a->dims[1]);
  }
  return 0;
}

/* Real host lines: opened last, so a bad scene or option never touches
 * them. */
static int open_host_lines(render_args *a) {
  char err[1024];
  unsigned nodes = (unsigned)node_count(a);
  int rc;
  if (!strcmp(a->transport, "serial"))
    rc = gt_lines_open_serial(a->ports, a->baud, &a->o.lines, err, sizeof err);
  else if (!strcmp(a->transport, "usb"))
    rc = gt_bridge_open_usb(a->vid, a->pid, nodes, &a->o.lines, err, sizeof err);
  else
    rc = gt_bridge_open_hid(a->vid, a->pid, nodes, &a->o.lines, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  return 0;
}

/* The picture, then --stats and --heatmap; on a failure none of them is
 * left behind. */
static int write_render_outputs(const render_args *a, const gt_render_result *res) {
  char err[1024];
  int rc = gt_write_png(a->out, res->rgb, res->width, res->height, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  if (a->stats &&
      (rc = gt_write_stats(a->stats, res, &a->o, a->scene_path, err, sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    unlink(a->out);
    return gt_exit_status(rc);
  }
  if (a->heatmap && (rc = write_heatmap(a->heatmap, res, &a->o, a->scene_path, a->heatmap_busy, err,
                                        sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    unlink(a->out);
    if (a->stats)
      unlink(a->stats);
    return gt_exit_status(rc);
  }
  if (a->timeline &&
      (rc = write_timeline(a->timeline, res, &a->o, a->scene_path, err, sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    unlink(a->out);
    if (a->stats)
      unlink(a->stats);
    if (a->heatmap)
      unlink(a->heatmap);
    return gt_exit_status(rc);
  }
  return GT_EXIT_OK;
}

static double seconds_since(const struct timespec *t0) {
  struct timespec t1;
  clock_gettime(CLOCK_MONOTONIC, &t1);
  return (double)(t1.tv_sec - t0->tv_sec) + (t1.tv_nsec - t0->tv_nsec) * 1e-9;
}

static int cmd_render(int argc, char **argv) {
  render_args a;
  render_defaults(&a);
  int rc = gt_cli_parse(&gt_cli_render, argc, argv, take_render_option, &a);
  if (rc != GT_CLI_RUN)
    return rc;
  if ((rc = check_render_args(&a)) != 0)
    return rc;
  if (a.reference && !GT_REFERENCE)
    return run_reference(argc, argv);
  if (is_sim(&a)) {
    /* the clock costs little: on whenever its numbers are asked for */
    if (!a.timing_given && (a.stats || a.timeline || a.heatmap_busy))
      a.o.timing = GT_TIMING_68000;
    if (a.baud_given)
      a.o.sim_baud = (uint32_t)a.baud;
    a.o.timeline = a.timeline != NULL;
  }
  char node_prog[PATH_MAX];
  const char *node_argv[8] = {NULL};
  if ((rc = choose_transport(&a, node_prog, sizeof node_prog, node_argv)) != 0)
    return rc;
  /* before the frame, which can take minutes: a typo in a directory is
   * found now, not after the work */
  {
    const char *paths[] = {a.out, a.stats, a.heatmap, a.timeline};
    static const char *const names[] = {"-o", "--stats", "--heatmap", "--timeline"};
    char err[1024];
    if ((rc = gt_output_probe_all(paths, names, 4, err, sizeof err)) != GT_OK) {
      fprintf(stderr, "gridtrace: %s\n", err);
      return gt_exit_status(rc);
    }
  }
  struct timespec t0;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  gt_nff_scene scene;
  if ((rc = load_render_scene(&a, &scene)) != 0)
    return rc;
  if (is_remote(&a) && (rc = open_host_lines(&a)) != 0) {
    gt_nff_free(&scene);
    return rc;
  }
  gt_render_result res;
  char err[1024];
  rc = gt_render(&scene, a.scene_path, &a.o, &res, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    rc = gt_exit_status(rc);
  } else {
    rc = write_render_outputs(&a, &res);
  }
  if (rc == GT_EXIT_OK && !a.quiet)
    gt_print_summary(&res, &a.o, seconds_since(&t0));
  gt_render_result_free(&res);
  gt_nff_free(&scene);
  return rc;
}

/* ---------------- the commands */

static const struct {
  const char *name;
  int (*run)(int argc, char **argv);
} commands[] = {
    {"render", cmd_render},      {"analyze", gt_cmd_analyze},
    {"preview", gt_cmd_preview}, {"crosscheck", gt_cmd_crosscheck},
    {"array", gt_cmd_array},     {"nodes", gt_cmd_nodes},
};

int main(int argc, char **argv) {
  if (argc < 2) {
    gt_cli_usage(&gt_cli_tool, stderr);
    return GT_EXIT_INPUT;
  }
  if (argv[1][0] == '-')
    return gt_cli_main_options(argc, argv);
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
    if (!strcmp(argv[1], commands[i].name))
      return commands[i].run(argc, argv);
  return gt_cli_error(&gt_cli_tool, "unknown command '%s'", argv[1]);
}
