/*
 * main.c - the gridtrace command.
 *
 *   gridtrace render SCENE.nff -o OUT.png [--array 10x10 | --array 4x4x4]
 *     [--size WxH] [--stats FILE.json] [--reference] [--node-ram BYTES]
 *     [--max-depth N] [--mailbox BYTES] [--ambient A] [--quiet]
 *
 * Exit status: 0 success, 2 invalid input (scene or argument), 3 the scene
 * does not fit the nodes' memory, 1 anything else. On failure no output
 * file is left behind.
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
#include "gt_commands.h"
#include "gt_lines.h"
#include "gt_output.h"
#include "gt_plot.h"
#include "gt_sim.h"
#include "gt_wire.h"
#include "gt_render.h"
#include "nff.h"
#include "obj.h"

static const char *usage_text =
    "usage: gridtrace render SCENE.nff|SCENE.obj -o OUT.png [options]\n"
    "       gridtrace analyze --topology square|cubic --scene empty|wall|cylinder|FILE.nff\n"
    "                 --n 2,4,10,... --rays WxH [--eye-distance D] [--csv F] [--plot F]\n"
    "       gridtrace preview SCENE.nff -o OUT.png [--size WxH] [--ambient A] [--quiet]\n"
    "       gridtrace crosscheck SCENE.nff [--size WxH] [--json] [--diff OUT.png]\n"
    "       gridtrace array --array NxN --transport pty [--qemu] [--fault-rate P --seed S]\n"
    "                 [--node-ram B] [--mailbox B] [--max-depth N]\n"
    "       gridtrace nodes --port P0,P1,... [--baud B] [--timeout SECONDS]\n"
    "render options:\n"
    "  --array NxN | NxNxN   processor array (default 10x10)\n"
    "  --size WxH            image size (default: the scene's resolution)\n"
    "  --stats FILE.json     write statistics\n"
    "  --heatmap FILE.png    picture of the array coloured by each node's load\n"
    "  --reference           render with the double-precision reference build\n"
    "  --node-ram BYTES      memory per node (default 131072)\n"
    "  --transport T         sim (nodes in this process, default), native (a process\n"
    "                        per node), qemu (a 68000 per node under qemu-m68k-static),\n"
    "                        serial (an array on serial ports: --port), usb or hid (a\n"
    "                        bridge board: --device)\n"
    "  --port P0,P1,...      serial: one port per node, in node-id order\n"
    "  --baud B              serial: line speed (default 115200)\n"
    "  --device VID:PID      usb, hid: the bridge board (hex ids)\n"
    "  --line-timeout S      a node silent this long on its host line has failed (20)\n"
    "  --trace-host DIR      write every host message to DIR/node-ID.to and .from\n"
    "  --mailbox BYTES       one-way link mailbox size (default 4096)\n"
    "  --max-depth N         ray tree depth, eye ray = 1 (default 5)\n"
    "  --ambient A           ambient light level 0..1 (default 0.1)\n"
    "  --view F:A            OBJ scenes: camera at F looking at A (each X,Y,Z)\n"
    "  --up X,Y,Z, --fov DEG OBJ scenes: camera up (default 0,1,0), field of view (45)\n"
    "  --accel octree|none   octree in each node (default), or test every surface\n"
    "  --schedule random     in-process array: random node order, turn lengths and\n"
    "                        mailbox delays (the image must not change); --seed S\n"
    "  --freeze-node N@R     fault injection, in-process array: node N hangs at round R\n"
    "  --quiet               no summary, no progress bar\n";

static int usage_error(const char *fmt, const char *arg) {
  fprintf(stderr, "gridtrace: ");
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n%s", usage_text);
  return GT_EXIT_INPUT;
}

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

/* The array, one cell per node, coloured by its load (ray + return passes). */
static int write_heatmap(const char *path, const gt_render_result *r, const gt_render_opts *o,
                         const char *scene, char *err, size_t errcap) {
  double *v = malloc(r->nodes * sizeof *v);
  gt_canvas c;
  char title[300];
  memset(&c, 0, sizeof c);
  if (!v) {
    snprintf(err, errcap, "out of memory");
    return -1;
  }
  for (unsigned i = 0; i < r->nodes; i++)
    v[i] = (double)(r->node[i][GT_NODE_RAY_PASSES] + r->node[i][GT_NODE_RETURN_PASSES]);
  const char *base = strrchr(scene, '/');
  snprintf(title, sizeof title, "load per node: %s on %ux%u%s%.0u, T_P %llu",
           base ? base + 1 : scene, o->dims[0], o->dims[1], o->cubic ? "x" : "",
           o->cubic ? o->dims[2] : 0, (unsigned long long)r->t_p);
  /* rows top to bottom, like the image: array y runs down the picture */
  int rc = gt_heatmap_oriented(&c, v, o->dims[0], o->dims[1], o->dims[2], title,
                               "ray + return passes", 1);
  if (rc == 0)
    rc = gt_canvas_write_png(&c, path, err, errcap);
  else
    snprintf(err, errcap, "%s: cannot draw the heatmap", path);
  gt_canvas_free(&c);
  free(v);
  return rc;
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

static int cmd_render(int argc, char **argv) {
  const char *scene_path = NULL, *out = NULL, *stats = NULL, *heatmap = NULL;
  unsigned long dims[3] = {10, 10, 1}, size[3] = {0, 0, 0};
  int ndims = 2, quiet = 0, reference = 0;
  const char *transport = "sim", *ports = NULL, *device = NULL;
  unsigned long baud = 115200;
  uint16_t vid = 0, pid = 0;
  gt_obj_options oo;
  memset(&oo, 0, sizeof oo);
  oo.up[1] = 1;
  oo.angle = 45;
  char node_prog[PATH_MAX];
  const char *node_argv[8] = {NULL};
  gt_render_opts o;
  memset(&o, 0, sizeof o);
  o.node_ram = GT_NODE_RAM_DEFAULT;
  o.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  o.max_depth = GT_MAX_DEPTH_DEFAULT;
  o.ambient = 0.1;
  int seed_given = 0;
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    unsigned long x;
    if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
      if (!v)
        return usage_error("%s needs a file name", a);
      out = v;
      i++;
    } else if (!strcmp(a, "--stats")) {
      if (!v)
        return usage_error("%s needs a file name", a);
      stats = v;
      i++;
    } else if (!strcmp(a, "--heatmap")) {
      if (!v)
        return usage_error("%s needs a file name", a);
      heatmap = v;
      i++;
    } else if (!strcmp(a, "--array")) {
      ndims = gt_arg_dims(v, 255, dims);
      if (ndims == 2)
        dims[2] = 1;
      if (ndims != 2 && ndims != 3)
        return usage_error("--array '%s': expected NxN or NxNxN, each 1..255", v ? v : "");
      if (ndims == 3 && !(dims[0] == dims[1] && dims[1] == dims[2]))
        return usage_error("--array '%s': a cubic array must be n x n x n", v);
      if (ndims == 2 && dims[0] != dims[1])
        return usage_error("--array '%s': a square array must be n x n", v);
      i++;
    } else if (!strcmp(a, "--size")) {
      if (gt_arg_dims(v, 4096, size) != 2)
        return usage_error("--size '%s': expected WxH, each 1..4096", v ? v : "");
      i++;
    } else if (!strcmp(a, "--node-ram")) {
      if (gt_arg_uint(v, 1, 0x7FFFFFFFul, &x) != 0)
        return usage_error("--node-ram '%s': expected a byte count", v ? v : "");
      o.node_ram = (uint32_t)x;
      i++;
    } else if (!strcmp(a, "--mailbox")) {
      if (gt_arg_uint(v, 256, 65535, &x) != 0)
        return usage_error("--mailbox '%s': expected a byte count 256..65535", v ? v : "");
      o.mailbox_bytes = (uint32_t)x;
      i++;
    } else if (!strcmp(a, "--max-depth")) {
      if (gt_arg_uint(v, 1, GT_MAX_DEPTH, &x) != 0)
        return usage_error("--max-depth '%s': expected 1..15", v ? v : "");
      o.max_depth = (unsigned)x;
      i++;
    } else if (!strcmp(a, "--schedule")) {
      if (!v || (strcmp(v, "round-robin") && strcmp(v, "random")))
        return usage_error("--schedule '%s': expected round-robin or random", v ? v : "");
      o.schedule = !strcmp(v, "random") ? GT_SCHEDULE_RANDOM : GT_SCHEDULE_ROUND_ROBIN;
      i++;
    } else if (!strcmp(a, "--seed")) {
      /* as `gridtrace array --seed` reads it */
      unsigned long seed;
      if (gt_arg_uint(v, 0, ULONG_MAX, &seed) < 0)
        return usage_error("--seed '%s': expected a non-negative integer", v ? v : "");
      o.seed = seed;
      seed_given = 1;
      i++;
    } else if (!strcmp(a, "--freeze-node")) {
      /* N@R: node N hangs at round R of the in-process array */
      unsigned long node, round;
      char nbuf[32];
      const char *rest = gt_arg_split(v, '@', nbuf, sizeof nbuf);
      if (!rest || gt_arg_uint(nbuf, 0, 65534, &node) < 0 ||
          gt_arg_uint(rest, 0, ULONG_MAX, &round) < 0)
        return usage_error("--freeze-node '%s': expected NODE@ROUND, e.g. 44@2000", v ? v : "");
      o.freeze_node = (unsigned)node + 1u;
      o.freeze_round = round;
      i++;
    } else if (!strcmp(a, "--accel")) {
      if (!v || (strcmp(v, "octree") && strcmp(v, "none")))
        return usage_error("--accel '%s': expected octree or none", v ? v : "");
      o.accel_none = !strcmp(v, "none");
      i++;
    } else if (!strcmp(a, "--ambient")) {
      char *end;
      double d = v ? strtod(v, &end) : -1;
      if (!v || *end || !(d >= 0 && d <= 1))
        return usage_error("--ambient '%s': expected a number 0..1", v ? v : "");
      o.ambient = d;
      i++;
    } else if (!strcmp(a, "--view")) {
      char buf[256];
      const char *rest = gt_arg_split(v, ':', buf, sizeof buf);
      if (!rest || parse_triple(buf, oo.from) || parse_triple(rest, oo.at))
        return usage_error("--view '%s': expected FX,FY,FZ:AX,AY,AZ", v ? v : "");
      oo.has_view = 1;
      i++;
    } else if (!strcmp(a, "--up")) {
      if (parse_triple(v, oo.up))
        return usage_error("--up '%s': expected X,Y,Z", v ? v : "");
      i++;
    } else if (!strcmp(a, "--fov")) {
      char *end;
      oo.angle = v ? strtod(v, &end) : 0;
      if (!v || *end || !(oo.angle > 0 && oo.angle < 180))
        return usage_error("--fov '%s': expected degrees, > 0 and < 180", v ? v : "");
      i++;
    } else if (!strcmp(a, "--transport")) {
      if (!v || (strcmp(v, "sim") && strcmp(v, "native") && strcmp(v, "qemu") &&
                 strcmp(v, "serial") && strcmp(v, "usb") && strcmp(v, "hid")))
        return usage_error("--transport '%s': expected sim, native, qemu, serial, usb or hid",
                           v ? v : "");
      transport = v;
      i++;
    } else if (!strcmp(a, "--port")) {
      if (!v || !*v)
        return usage_error("%s needs P0,P1,...", a);
      ports = v;
      i++;
    } else if (!strcmp(a, "--baud")) {
      if (gt_arg_uint(v, 1, 4000000, &baud) || !gt_lines_baud_ok(baud))
        return usage_error("--baud '%s': expected a serial rate such as 115200", v ? v : "");
      i++;
    } else if (!strcmp(a, "--device")) {
      if (gt_parse_vidpid(v, &vid, &pid) != GT_OK)
        return usage_error("--device '%s': expected VID:PID, four hex digits each", v ? v : "");
      device = v;
      i++;
    } else if (!strcmp(a, "--line-timeout")) {
      char *end;
      double t = v ? strtod(v, &end) : -1;
      if (!v || *end || !isfinite(t) || t <= 0 || t > 3600)
        return usage_error("--line-timeout '%s': expected seconds, 0..3600", v ? v : "");
      o.line_timeout_ms = (uint32_t)(t * 1000);
      i++;
    } else if (!strcmp(a, "--trace-host")) {
      if (!v)
        return usage_error("%s needs a directory", a);
      o.trace_dir = v;
      i++;
    } else if (!strcmp(a, "--reference")) {
      reference = 1;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (a[0] == '-') {
      return usage_error("unknown option '%s'", a);
    } else if (!scene_path) {
      scene_path = a;
    } else {
      return usage_error("unexpected argument '%s'", a);
    }
  }
  if (!scene_path)
    return usage_error("%s", "render needs a scene file");
  if (!out)
    return usage_error("%s", "render needs -o OUT.png");
  if (reference && strcmp(transport, "sim"))
    return usage_error("--reference runs with --transport sim only, not '%s'", transport);
  if (o.schedule == GT_SCHEDULE_RANDOM && strcmp(transport, "sim"))
    return usage_error("--schedule random is for --transport sim (node processes and boards "
                       "keep their own time), not '%s'",
                       transport);
  if (o.freeze_node && strcmp(transport, "sim"))
    return usage_error("--freeze-node is for --transport sim, not '%s' (stop a node process "
                       "with SIGSTOP instead)",
                       transport);
  if (o.freeze_node && o.freeze_node > dims[0] * dims[1] * dims[2]) {
    char nn[24];
    snprintf(nn, sizeof nn, "%u", o.freeze_node - 1u);
    return usage_error("--freeze-node: the array has no node %s", nn);
  }
  if (seed_given && o.schedule != GT_SCHEDULE_RANDOM)
    return usage_error("%s", "--seed is for --schedule random");
  if (reference && !GT_REFERENCE)
    return run_reference(argc, argv);
  int remote =
      !strcmp(transport, "serial") || !strcmp(transport, "usb") || !strcmp(transport, "hid");
  if (ports && strcmp(transport, "serial"))
    return usage_error("--port is for --transport serial, not '%s'", transport);
  if (device && strcmp(transport, "usb") && strcmp(transport, "hid"))
    return usage_error("--device is for --transport usb or hid, not '%s'", transport);
  if (!strcmp(transport, "serial") && !ports)
    return usage_error("%s", "--transport serial needs --port P0,P1,... (one per node)");
  if ((!strcmp(transport, "usb") || !strcmp(transport, "hid")) && !device)
    return usage_error("--transport %s needs --device VID:PID", transport);
  if (ports && gt_lines_count(ports) != dims[0] * dims[1] * dims[2]) {
    fprintf(stderr,
            "gridtrace: --port lists %u ports, but the array has %lu nodes: give one "
            "per node, in node-id order\n",
            gt_lines_count(ports), dims[0] * dims[1] * dims[2]);
    return GT_EXIT_INPUT;
  }
  if (remote) {
    o.transport = GT_TRANSPORT_LINES;
  } else if (strcmp(transport, "sim")) {
    int rc = gt_node_program(transport, node_prog, sizeof node_prog, node_argv);
    if (rc)
      return rc;
    o.transport = GT_TRANSPORT_PROCS;
    o.node_argv = node_argv;
  }

  double t0 = (double)clock();
  struct timespec ts0, ts1;
  clock_gettime(CLOCK_MONOTONIC, &ts0);
  (void)t0;
  gt_nff_scene scene;
  char err[1024];
  memset(&scene, 0, sizeof scene);
  int is_obj = gt_obj_is_obj_path(scene_path);
  if (oo.has_view && !is_obj)
    return usage_error("--view '%s': only for OBJ scenes (an NFF file has its own view)",
                       scene_path);
  oo.width = (int)size[0];
  oo.height = (int)size[1];
  if (is_obj ? gt_obj_load(scene_path, &oo, &scene, err, sizeof err)
             : gt_nff_load(scene_path, &scene, err, sizeof err)) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return GT_EXIT_INPUT;
  }
  o.dims[0] = (uint8_t)dims[0];
  o.dims[1] = (uint8_t)dims[1];
  o.dims[2] = (uint8_t)dims[2];
  o.cubic = ndims == 3;
  o.width = size[0] ? (unsigned)size[0] : (unsigned)scene.res[0];
  o.height = size[0] ? (unsigned)size[1] : (unsigned)scene.res[1];
  o.progress = !quiet && isatty(2);
  if (o.width < o.dims[0] || o.height < o.dims[1]) {
    fprintf(stderr,
            "gridtrace: --size %ux%u: the %lux%lu array needs at least one pixel per "
            "node row and column\n",
            o.width, o.height, dims[0], dims[1]);
    gt_nff_free(&scene);
    return GT_EXIT_INPUT;
  }
  if (remote) {
    /* opened last: a bad scene or option never touches the lines */
    unsigned nodes = (unsigned)(dims[0] * dims[1] * dims[2]);
    if (!strcmp(transport, "serial"))
      o.lines = gt_lines_open_serial(ports, baud, err, sizeof err);
    else if (!strcmp(transport, "usb"))
      o.lines = gt_bridge_open_usb(vid, pid, nodes, err, sizeof err);
    else
      o.lines = gt_bridge_open_hid(vid, pid, nodes, err, sizeof err);
    if (!o.lines) {
      fprintf(stderr, "gridtrace: %s\n", err);
      gt_nff_free(&scene);
      return GT_EXIT_FAIL;
    }
  }
  gt_render_result res;
  int rc = gt_render(&scene, scene_path, &o, &res, err, sizeof err);
  if (rc != GT_EXIT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
  } else if (gt_write_png(out, res.rgb, res.width, res.height, err, sizeof err) != 0) {
    fprintf(stderr, "gridtrace: %s\n", err);
    rc = GT_EXIT_FAIL;
  } else if (stats && gt_write_stats(stats, &res, &o, scene_path, err, sizeof err) != 0) {
    fprintf(stderr, "gridtrace: %s\n", err);
    unlink(out);
    rc = GT_EXIT_FAIL;
  } else if (heatmap && write_heatmap(heatmap, &res, &o, scene_path, err, sizeof err) != 0) {
    fprintf(stderr, "gridtrace: %s\n", err);
    unlink(out);
    if (stats)
      unlink(stats);
    rc = GT_EXIT_FAIL;
  }
  if (rc == GT_EXIT_OK && !quiet) {
    clock_gettime(CLOCK_MONOTONIC, &ts1);
    gt_print_summary(&res, &o,
                     (double)(ts1.tv_sec - ts0.tv_sec) + (ts1.tv_nsec - ts0.tv_nsec) * 1e-9);
  }
  gt_render_result_free(&res);
  gt_nff_free(&scene);
  return rc;
}

int main(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
    fputs(usage_text, argc < 2 ? stderr : stdout);
    return argc < 2 ? GT_EXIT_INPUT : GT_EXIT_OK;
  }
  if (!strcmp(argv[1], "render"))
    return cmd_render(argc, argv);
  if (!strcmp(argv[1], "analyze"))
    return gt_cmd_analyze(argc, argv);
  if (!strcmp(argv[1], "preview"))
    return gt_cmd_preview(argc, argv);
  if (!strcmp(argv[1], "crosscheck"))
    return gt_cmd_crosscheck(argc, argv);
  if (!strcmp(argv[1], "array"))
    return gt_cmd_array(argc, argv);
  if (!strcmp(argv[1], "nodes"))
    return gt_cmd_nodes(argc, argv);
  fprintf(stderr, "gridtrace: unknown command '%s'\n%s", argv[1], usage_text);
  return GT_EXIT_INPUT;
}
