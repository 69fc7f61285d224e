/*
 * gt_cmd_preview.c - `gridtrace preview` and `gridtrace crosscheck`
 * (gt_commands.h): rasterise the scene with OSMesa in the ray tracer's
 * camera, and compare the two methods' primary visibility.
 *
 * Exit status: 0 success, 2 invalid input (argument or scene), 3 out of
 * memory, 1 anything else (OSMesa, writing the file). On failure no
 * output file is left behind (gt_write_png writes to a temporary file and
 * renames it).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "gt_args.h"
#include "gt_cli.h"
#include "gt_commands.h"
#include "gt_errors.h"
#include "gt_json.h"
#include "gt_map.h"
#include "gt_output.h"
#include "gt_preview.h"
#include "gt_render.h"
#include "nff.h"

#define DEFAULT_AMBIENT 0.1

/* "WxH", each 1..4096 */
static int parse_size(const char *s, unsigned long out[2]) {
  char buf[64];
  if (!s || strlen(s) >= sizeof buf)
    return -1;
  strcpy(buf, s);
  char *x = strchr(buf, 'x');
  if (!x)
    return -1;
  *x = 0;
  if (gt_arg_uint(buf, 1, 4096, &out[0]) != 0 || gt_arg_uint(x + 1, 1, 4096, &out[1]) != 0)
    return -1;
  return 0;
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct {
  const char *scene, *out;
  unsigned long size[2];
  double ambient;
  int json, quiet;
} cmd_opts;

/* The options of both commands; each command's table (gt_options.c)
 * lets through only its own. */
static int take_option(gt_cli *c, int key, void *ctx) {
  cmd_opts *o = ctx;
  const char *v = c->value;
  switch (key) {
  case GT_CLI_OPERAND:
    if (o->scene)
      return gt_cli_error(c->cmd, "unexpected argument '%s'", v);
    o->scene = v;
    return 0;
  case GT_OPT_OUTPUT: /* preview */
  case GT_OPT_DIFF:   /* crosscheck */
    if (!v || !*v)
      return gt_cli_error(c->cmd, "%s needs a file name", c->opt);
    if (o->out)
      return gt_cli_error(c->cmd, "%s given twice", c->opt);
    o->out = v;
    return 0;
  case GT_OPT_SIZE:
    if (parse_size(v, o->size) != 0)
      return gt_cli_error(c->cmd, "--size '%s': expected WxH, each 1..4096", v ? v : "");
    return 0;
  case GT_OPT_AMBIENT: {
    char *end;
    double d = v && *v ? strtod(v, &end) : -1;
    if (!v || !*v || *end || !(d >= 0 && d <= 1))
      return gt_cli_error(c->cmd, "--ambient '%s': expected a number 0..1", v ? v : "");
    o->ambient = d;
    return 0;
  }
  case GT_OPT_QUIET:
    o->quiet = 1;
    return 0;
  default: /* GT_OPT_JSON */
    o->json = 1;
    return 0;
  }
}

/* GT_CLI_RUN, or the exit status to end with. */
static int parse_args(int argc, char **argv, int crosscheck, cmd_opts *o) {
  const gt_cli_command *cmd = crosscheck ? &gt_cli_crosscheck : &gt_cli_preview;
  memset(o, 0, sizeof *o);
  o->ambient = DEFAULT_AMBIENT;
  int rc = gt_cli_parse(cmd, argc, argv, take_option, o);
  if (rc != GT_CLI_RUN)
    return rc;
  if (!o->scene)
    return gt_cli_error(cmd, "%s needs a scene file", cmd->name);
  if (!crosscheck && !o->out)
    return gt_cli_error(cmd, "preview needs -o OUT.png");
  return GT_CLI_RUN;
}

/* Load and map the scene at the requested size. */
static int load_mapped(const cmd_opts *o, gt_nff_scene *sc, gt_mapped_scene *m) {
  char err[1024];
  memset(sc, 0, sizeof *sc);
  int rc = gt_nff_load(o->scene, sc, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  unsigned w = o->size[0] ? (unsigned)o->size[0] : (unsigned)sc->res[0];
  unsigned h = o->size[0] ? (unsigned)o->size[1] : (unsigned)sc->res[1];
  rc = gt_map_scene(sc, o->scene, w, h, o->ambient, m, err, sizeof err);
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    gt_nff_free(sc);
  }
  return gt_exit_status(rc);
}

/* -o (crosscheck: --diff), if given, can be written: asked before the
 * scene is read, as render and analyze ask of theirs */
static int probe_output(const cmd_opts *o) {
  char err[1024];
  int rc = o->out ? gt_output_probe(o->out, err, sizeof err) : GT_OK;
  if (rc != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  return GT_EXIT_OK;
}

int gt_cmd_preview(int argc, char **argv) {
  cmd_opts o;
  int rc = parse_args(argc, argv, 0, &o);
  if (rc != GT_CLI_RUN)
    return rc;
  if ((rc = probe_output(&o)) != GT_EXIT_OK)
    return rc;
  double t0 = now_seconds();
  gt_nff_scene sc;
  gt_mapped_scene m;
  if ((rc = load_mapped(&o, &sc, &m)) != GT_EXIT_OK)
    return rc;
  unsigned w = m.cam.width, h = m.cam.height;
  char err[1024];
  uint8_t *rgb = malloc((size_t)w * h * 3);
  if (!rgb) {
    fprintf(stderr, "gridtrace: out of memory for a %ux%u image\n", w, h);
    rc = GT_EXIT_MEMORY;
  } else if ((rc = gt_preview_render(&m, GT_PREVIEW_SHADED, rgb, NULL, err, sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    rc = gt_exit_status(rc);
  } else if (gt_write_png(o.out, rgb, w, h, err, sizeof err) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    rc = GT_EXIT_FAIL;
  } else if (!o.quiet) {
    printf("preview: %s (%ux%u, %u surfaces) in %.2f s\n", o.out, w, h, m.nsurf,
           now_seconds() - t0);
  }
  free(rgb);
  gt_map_free(&m);
  gt_nff_free(&sc);
  return rc;
}

/* Does pixel (i, j) of map a differ from one of its 4-neighbours? */
static int differs_from_neighbour(const uint32_t *a, unsigned w, unsigned h, unsigned i,
                                  unsigned j) {
  uint32_t c = a[(size_t)j * w + i];
  return (i > 0 && a[(size_t)j * w + i - 1] != c) || (i + 1 < w && a[(size_t)j * w + i + 1] != c) ||
         (j > 0 && a[(size_t)(j - 1) * w + i] != c) ||
         (j + 1 < h && a[(size_t)(j + 1) * w + i] != c);
}

/* The --diff picture: agreeing pixels in grey (darker for the background),
 * disagreeing ones red (interior) or yellow (silhouette, as gt_compare_ids
 * counts them). */
static void diff_image(const uint32_t *a, const uint32_t *b, unsigned w, unsigned h, uint8_t *rgb) {
  for (unsigned j = 0; j < h; j++)
    for (unsigned i = 0; i < w; i++) {
      size_t k = (size_t)j * w + i;
      uint8_t *p = &rgb[k * 3];
      if (a[k] == b[k]) {
        uint8_t g = (uint8_t)(a[k] ? 96 + (a[k] * 2654435761u >> 26) : 24);
        p[0] = p[1] = p[2] = g;
        continue;
      }
      int edge = differs_from_neighbour(a, w, h, i, j) || differs_from_neighbour(b, w, h, i, j);
      p[0] = 255;
      p[1] = edge ? 220 : 0;
      p[2] = 0;
    }
}

/* The ray tracer's map of surface ids into traced and OSMesa's into
 * raster, and how long each took: an exit status. */
static int id_maps(const gt_mapped_scene *m, uint32_t *traced, uint32_t *raster, double *t_trace,
                   double *t_raster) {
  char err[1024];
  int rc;
  double t0 = now_seconds();
  if ((rc = gt_trace_ids(m, traced, err, sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  double t1 = now_seconds();
  if ((rc = gt_preview_render(m, GT_PREVIEW_IDS, NULL, raster, err, sizeof err)) != GT_OK) {
    fprintf(stderr, "gridtrace: %s\n", err);
    return gt_exit_status(rc);
  }
  double t2 = now_seconds();
  *t_trace = t1 - t0;
  *t_raster = t2 - t1;
  return GT_EXIT_OK;
}

/* The result as one JSON object on stdout: an exit status. */
static int print_json(const gt_crosscheck_stats *st, unsigned w, unsigned h, unsigned nsurf,
                      double t_trace, double t_raster) {
  gt_json j;
  gt_json_init(&j, stdout);
  gt_json_object(&j, GT_JSON_INLINE);
  gt_json_ku64(&j, "pixels", st->pixels);
  gt_json_kdouble(&j, "agree_fraction", st->agree_fraction, 6);
  gt_json_kdouble(&j, "interior_agree_fraction", st->interior_agree_fraction, 6);
  gt_json_ku64(&j, "silhouette_pixels", st->silhouette);
  gt_json_kdouble(&j, "silhouette_agree_fraction", st->silhouette_agree_fraction, 6);
  gt_json_ku64(&j, "width", w);
  gt_json_ku64(&j, "height", h);
  gt_json_ku64(&j, "surfaces", nsurf);
  gt_json_kdouble(&j, "trace_seconds", t_trace, 3);
  gt_json_kdouble(&j, "raster_seconds", t_raster, 3);
  gt_json_end(&j);
  if (gt_json_finish(&j) != GT_OK) {
    fprintf(stderr, "gridtrace: crosscheck result not representable in JSON\n");
    return GT_EXIT_FAIL;
  }
  return GT_EXIT_OK;
}

/* The result in words on stdout. */
static void print_text(const char *scene, const gt_crosscheck_stats *st, unsigned w, unsigned h,
                       unsigned nsurf, double t_trace, double t_raster) {
  printf("crosscheck %s (%ux%u, %u surfaces): %.4f of %lu pixels agree\n", scene, w, h, nsurf,
         st->agree_fraction, st->pixels);
  printf("  interior:   %.4f of %lu pixels agree\n", st->interior_agree_fraction, st->interior);
  printf("  silhouette: %.4f of %lu pixels agree (an object edge in either map)\n",
         st->silhouette_agree_fraction, st->silhouette);
  printf("  ray tracer %.2f s, OSMesa %.2f s\n", t_trace, t_raster);
}

int gt_cmd_crosscheck(int argc, char **argv) {
  cmd_opts o;
  int rc = parse_args(argc, argv, 1, &o);
  if (rc != GT_CLI_RUN)
    return rc;
  if ((rc = probe_output(&o)) != GT_EXIT_OK)
    return rc;
  gt_nff_scene sc;
  gt_mapped_scene m;
  if ((rc = load_mapped(&o, &sc, &m)) != GT_EXIT_OK)
    return rc;
  unsigned w = m.cam.width, h = m.cam.height;
  size_t n = (size_t)w * h;
  char err[1024];
  uint32_t *traced = malloc(n * sizeof *traced), *raster = malloc(n * sizeof *raster);
  uint8_t *rgb = o.out ? malloc(n * 3) : NULL;
  double t_trace = 0, t_raster = 0;
  gt_crosscheck_stats st;
  if (!traced || !raster || (o.out && !rgb)) {
    fprintf(stderr, "gridtrace: out of memory for a %ux%u image\n", w, h);
    rc = GT_EXIT_MEMORY;
    goto done;
  }
  if ((rc = id_maps(&m, traced, raster, &t_trace, &t_raster)) != GT_EXIT_OK)
    goto done;
  gt_compare_ids(traced, raster, w, h, &st);
  if (o.out) {
    diff_image(traced, raster, w, h, rgb);
    if (gt_write_png(o.out, rgb, w, h, err, sizeof err) != GT_OK) {
      fprintf(stderr, "gridtrace: %s\n", err);
      rc = GT_EXIT_FAIL;
      goto done;
    }
  }
  if (o.json)
    rc = print_json(&st, w, h, m.nsurf, t_trace, t_raster);
  else
    print_text(o.scene, &st, w, h, m.nsurf, t_trace, t_raster);
done:
  free(traced);
  free(raster);
  free(rgb);
  gt_map_free(&m);
  gt_nff_free(&sc);
  return rc;
}
