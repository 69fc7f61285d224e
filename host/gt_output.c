/* gt_output.c - see gt_output.h */
#include "gt_output.h"
#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_json.h"
#include "gt_pack.h"
#include "gt_route.h"
#include "gt_sample.h"
#include "gt_sim.h"

static FILE *open_temp(const char *path, char *tmp, size_t cap) {
  snprintf(tmp, cap, "%s.tmp%ld", path, (long)getpid());
  return fopen(tmp, "wb");
}

static int finish_temp(FILE *f, const char *tmp, const char *path, char *err, size_t errcap) {
  if (fflush(f) != 0 || ferror(f)) {
    snprintf(err, errcap, "%s: write error: %s", path, strerror(errno));
    fclose(f);
    unlink(tmp);
    return GT_EFAIL;
  }
  if (fclose(f) != 0 || rename(tmp, path) != 0) {
    snprintf(err, errcap, "%s: cannot write: %s", path, strerror(errno));
    unlink(tmp);
    return GT_EFAIL;
  }
  return GT_OK;
}

int gt_output_probe(const char *path, char *err, size_t errcap) {
  struct stat st;
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
    snprintf(err, errcap, "%s: cannot create: Is a directory", path);
    return GT_EFAIL;
  }
  char tmp[4096];
  FILE *f = open_temp(path, tmp, sizeof tmp);
  if (!f) {
    snprintf(err, errcap, "%s: cannot create: %s", path, strerror(errno));
    return GT_EFAIL;
  }
  fclose(f);
  unlink(tmp);
  return GT_OK;
}

int gt_output_probe_all(const char *const *paths, const char *const *names, unsigned n, char *err,
                        size_t errcap) {
  for (unsigned i = 0; i < n; i++) {
    if (!paths[i])
      continue;
    for (unsigned j = 0; j < i; j++)
      if (paths[j] && !strcmp(paths[i], paths[j])) {
        snprintf(err, errcap, "%s: both %s and %s would be written there", paths[i], names[j],
                 names[i]);
        return GT_EINVAL;
      }
    int rc = gt_output_probe(paths[i], err, errcap);
    if (rc != GT_OK)
      return rc;
  }
  return GT_OK;
}

int gt_write_png(const char *path, const uint8_t *rgb, unsigned w, unsigned h, char *err,
                 size_t errcap) {
  char tmp[4096];
  FILE *f = open_temp(path, tmp, sizeof tmp);
  if (!f) {
    snprintf(err, errcap, "%s: cannot create: %s", path, strerror(errno));
    return GT_EFAIL;
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    fclose(f);
    unlink(tmp);
    snprintf(err, errcap, "%s: PNG encoding failed", path);
    return GT_EFAIL;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (unsigned y = 0; y < h; y++)
    png_write_row(png, (png_const_bytep)(rgb + (size_t)y * w * 3));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return finish_temp(f, tmp, path, err, errcap);
}

/* The array's shape as --array takes it: "10x10" or "4x4x4". */
static void array_shape(const gt_render_opts *o, char *out, size_t cap) {
  if (o->cubic)
    snprintf(out, cap, "%ux%ux%u", o->dims[0], o->dims[1], o->dims[2]);
  else
    snprintf(out, cap, "%ux%u", o->dims[0], o->dims[1]);
}

/* The stats file's sections, in its order; the names are what tests and
 * bench scripts read. */

/* What was run: the scene, the build, the array, the image, the nodes'
 * memory and mailboxes, the ray tree depth and the schedule. */
static void stats_run(gt_json *j, const gt_render_result *r, const gt_render_opts *o,
                      const char *scene) {
  char shape[32];
  array_shape(o, shape, sizeof shape);
  gt_json_kstring(j, "scene", scene);
  gt_json_kstring(j, "build", GT_REFERENCE ? "reference-double" : "fixed-point");
  gt_json_kobject(j, "array", GT_JSON_INLINE);
  gt_json_kstring(j, "shape", shape);
  gt_json_ku64(j, "nodes", r->nodes);
  gt_json_end(j);
  gt_json_kobject(j, "image", GT_JSON_INLINE);
  gt_json_ku64(j, "width", r->width);
  gt_json_ku64(j, "height", r->height);
  gt_json_end(j);
  gt_json_ku64(j, "node_ram", o->node_ram);
  gt_json_ku64(j, "mailbox_bytes", o->mailbox_bytes);
  gt_json_ku64(j, "max_depth", o->max_depth);
  gt_json_kobject(j, "schedule", GT_JSON_INLINE);
  if (o->schedule == GT_SCHEDULE_RANDOM) {
    gt_json_kstring(j, "order", "random");
    gt_json_ku64(j, "seed", o->seed);
    gt_json_ku64(j, "delayed_packets", r->delayed_packets);
    gt_json_ku64(j, "delay_rounds", r->delay_rounds);
  } else {
    gt_json_kstring(j, "order", "round-robin");
  }
  gt_json_end(j);
}

/* The rays: the octree's work, the packet sizes, the rays by kind, the
 * SPD counts and how each ray ended. */
static void stats_rays(gt_json *j, const gt_render_opts *o, const uint64_t *t) {
  gt_json_kobject(j, "accel", GT_JSON_INLINE);
  gt_json_kstring(j, "mode", o->accel_none ? "none" : "octree");
  gt_json_ku64(j, "bytes", t[GT_CTR_OCT_BYTES]);
  gt_json_ku64(j, "cells_visited", t[GT_CTR_OCT_CELLS]);
  gt_json_ku64(j, "nodes_without_octree", t[GT_CTR_OCT_FALLBACK]);
  gt_json_end(j);
  gt_json_kobject(j, "packets", GT_JSON_INLINE);
  gt_json_ku64(j, "ray_bytes", GT_RAY_BYTES);
  gt_json_ku64(j, "return_bytes", GT_RET_BYTES);
  gt_json_end(j);
  gt_json_kobject(j, "rays", GT_JSON_INLINE);
  gt_json_ku64(j, "primary", t[GT_CTR_PRIMARY]);
  gt_json_ku64(j, "shadow", t[GT_CTR_SHADOW]);
  gt_json_ku64(j, "reflected", t[GT_CTR_REFLECTED]);
  gt_json_ku64(j, "refracted", t[GT_CTR_REFRACTED]);
  gt_json_ku64(j, "returns", t[GT_CTR_RETURNS]);
  gt_json_end(j);
  /* SPD statistics (docs/architecture.md, "SPD statistics") */
  gt_json_kobject(j, "counts", GT_JSON_INLINE);
  gt_json_ku64(j, "eye", t[GT_CTR_PRIMARY]);
  gt_json_ku64(j, "eye_hit", t[GT_CTR_EYE_HIT]);
  gt_json_ku64(j, "reflect", t[GT_CTR_REFLECTED]);
  gt_json_ku64(j, "refract", t[GT_CTR_REFRACTED]);
  gt_json_ku64(j, "shadow", t[GT_CTR_SHADOW]);
  gt_json_end(j);
  gt_json_kobject(j, "ray_ends", GT_JSON_INLINE);
  gt_json_ku64(j, "hit", t[GT_CTR_END_HIT]);
  gt_json_ku64(j, "escaped", t[GT_CTR_END_ESCAPED]);
  gt_json_ku64(j, "lost", t[GT_CTR_END_LOST]);
  gt_json_ku64(j, "blocked", t[GT_CTR_END_BLOCKED]);
  gt_json_ku64(j, "reached_light", t[GT_CTR_END_REACHED]);
  gt_json_ku64(j, "eye_missed_scene", t[GT_CTR_EYE_MISSED]);
  gt_json_end(j);
  gt_json_ku64(j, "returns_absorbed", t[GT_CTR_ABSORBED]);
  gt_json_ku64(j, "blocked_tries", t[GT_CTR_BLOCKED_TRIES]);
}

/* The frame: T_P and T_R, how it ended, the set-up, memory and the pixel
 * read-back. */
static void stats_frame(gt_json *j, const gt_render_result *r) {
  gt_json_ku64(j, "t_p", r->t_p);
  gt_json_ku64(j, "t_r", r->t_r);
  gt_json_kbool(j, "frame_complete", r->frame_complete);
  gt_json_ku64(j, "frame_end_waves", r->waves);
  gt_json_kobject(j, "setup", GT_JSON_INLINE);
  gt_json_ku64(j, "unique_surfaces", r->unique_surfaces);
  gt_json_ku64(j, "stored_surfaces", r->stored_surfaces);
  gt_json_ku64(j, "bytes_handed_on", r->setup_bytes);
  gt_json_end(j);
  gt_json_ku64(j, "mem_peak_bytes", r->mem_peak);
  gt_json_ku64(j, "mem_peak_node", r->mem_peak_node);
  gt_json_ku64(j, "pixel_readback_bytes", r->readback_bytes);
}

/* The traffic on real host lines (only when the array has them). */
static void stats_host_lines(gt_json *j, const gt_render_result *r) {
  gt_json_kobject(j, "host_lines", GT_JSON_INLINE);
  gt_json_ku64(j, "bytes_to_nodes", r->line_bytes_out);
  gt_json_ku64(j, "bytes_from_nodes", r->line_bytes_in);
  gt_json_ku64(j, "setup_bytes", r->line_bytes_setup);
  gt_json_ku64(j, "frame_bytes", r->line_bytes_frame);
  gt_json_ku64(j, "readback_bytes", r->line_bytes_readback);
  gt_json_ku64(j, "retransmissions", r->line_retransmits);
  gt_json_ku64(j, "bad_frames", r->line_bad_frames);
  gt_json_ku64(j, "busiest_node", r->line_busiest_node);
  gt_json_ku64(j, "busiest_bytes", r->line_busiest_bytes);
  gt_json_kdouble(j, "busiest_seconds_at_115200", r->line_busiest_bytes * 10.0 / 115200.0, 2);
  gt_json_end(j);
}

/* The array's clock: the projected time of each phase, as the host saw
 * them, in clock units and seconds (docs/timing.md). */
static void stats_timing(gt_json *j, const gt_render_result *r) {
  const gt_array_clock *k = &r->clock;
  double hz = k->hz ? (double)k->hz : 1.0;
  gt_json_kobject(j, "timing", GT_JSON_LINES);
  gt_json_kstring(j, "clock", k->timed ? "68000" : "none");
  gt_json_kstring(j, "unit", k->timed ? "cycles" : "steps");
  gt_json_ku64(j, "hz", k->hz);
  gt_json_ku64(j, "baud", k->baud);
  gt_json_ku64(j, "quantum", k->quantum);
  gt_json_ku64(j, "threads", k->threads);
  gt_json_ku64(j, "windows", k->windows);
  gt_json_kstring(j, "costs", k->source);
  gt_json_ku64(j, "setup_cycles", r->clock_setup_end);
  gt_json_ku64(j, "trace_cycles", r->clock_frame_end - r->clock_setup_end);
  gt_json_ku64(j, "readback_cycles", r->clock_readback_end - r->clock_frame_end);
  gt_json_ku64(j, "frame_cycles", r->clock_readback_end);
  if (k->timed) {
    gt_json_kdouble(j, "setup_seconds", r->clock_setup_end / hz, 3);
    gt_json_kdouble(j, "trace_seconds", (r->clock_frame_end - r->clock_setup_end) / hz, 3);
    gt_json_kdouble(j, "readback_seconds", (r->clock_readback_end - r->clock_frame_end) / hz, 3);
    gt_json_kdouble(j, "frame_seconds", r->clock_readback_end / hz, 3);
  }
  uint64_t busiest = 0, to_node = 0, to_host = 0, line_max = 0;
  unsigned busiest_node = 0, line_node = 0;
  for (unsigned i = 0; i < r->nodes; i++) {
    const gt_array_node_time *t = &r->node_time[i];
    if (r->node_time_frame[i].busy > busiest) {
      busiest = r->node_time_frame[i].busy;
      busiest_node = i;
    }
    to_node += t->line_to_node_bytes;
    to_host += t->line_to_host_bytes;
    uint64_t line =
        t->line_to_node_busy > t->line_to_host_busy ? t->line_to_node_busy : t->line_to_host_busy;
    if (line > line_max) {
      line_max = line;
      line_node = i;
    }
  }
  gt_json_ku64(j, "busiest_node", busiest_node);
  gt_json_ku64(j, "busiest_busy_cycles", busiest);
  gt_json_kobject(j, "host_lines", GT_JSON_INLINE);
  gt_json_ku64(j, "bytes_to_nodes", to_node);
  gt_json_ku64(j, "bytes_from_nodes", to_host);
  gt_json_ku64(j, "busiest_node", line_node);
  gt_json_ku64(j, "busiest_cycles", line_max);
  gt_json_end(j);
  gt_json_end(j);
}

/* One line per node: its place and its counts. */
static void stats_nodes(gt_json *j, const gt_render_result *r, const gt_render_opts *o) {
  gt_json_karray(j, "nodes", GT_JSON_LINES);
  for (unsigned i = 0; i < r->nodes; i++) {
    const uint64_t *n = r->node[i];
    uint8_t cell[3];
    gt_route_cell(o->dims, i, cell);
    gt_json_object(j, GT_JSON_INLINE);
    gt_json_ku64(j, "id", i);
    gt_json_ku64(j, "x", cell[0]);
    gt_json_ku64(j, "y", cell[1]);
    gt_json_ku64(j, "z", cell[2]);
    gt_json_ku64(j, "ray_passes", n[GT_NODE_RAY_PASSES]);
    gt_json_ku64(j, "return_passes", n[GT_NODE_RETURN_PASSES]);
    gt_json_ku64(j, "intersection_tests", n[GT_NODE_TESTS]);
    gt_json_ku64(j, "surfaces", n[GT_NODE_SURFACES]);
    gt_json_ku64(j, "mem_bytes", n[GT_NODE_MEM]);
    gt_json_ku64(j, "mailbox_peak_bytes", n[GT_NODE_MAILBOX_PEAK]);
    gt_json_ku64(j, "selfq_peak_bytes", n[GT_NODE_SELFQ_PEAK]);
    if (r->has_clock) {
      /* from START to the frame's end: what the frame took of the node */
      const gt_array_node_time *f = &r->node_time_frame[i];
      uint64_t span = r->clock_frame_end - r->clock_setup_end;
      gt_json_ku64(j, "busy_cycles", f->busy);
      gt_json_ku64(j, "blocked_cycles", f->blocked);
      gt_json_ku64(j, "idle_cycles", f->idle);
      gt_json_ku64(j, "busy_cycles_total", r->node_time[i].busy);
      gt_json_ku64(j, "steps", f->steps);
      gt_json_karray(j, "link_bytes", GT_JSON_INLINE);
      for (int l = 0; l < 6; l++)
        gt_json_u64(j, f->link[l].bytes);
      gt_json_end(j);
      /* the mailbox's mean fill over the frame, as a part of its size */
      gt_json_karray(j, "link_fill", GT_JSON_INLINE);
      for (int l = 0; l < 6; l++)
        gt_json_double(
            j, span ? (double)f->link[l].fill_area / ((double)span * o->mailbox_bytes) : 0.0, 4);
      gt_json_end(j);
    }
    gt_json_end(j);
  }
  gt_json_end(j);
}

/* A sampled frame (docs/sampling.md): what was asked, the eye rays shot
 * (samples x pixels), and the sums read back over tiles and aprons. */
static void stats_sampling(gt_json *j, const gt_render_result *r, const gt_render_opts *o) {
  static const char *const samplers[] = {"regular", "jittered", "random"};
  static const char *const filters[] = {"box", "tent", "gaussian", "mitchell"};
  gt_json_kobject(j, "sampling", GT_JSON_INLINE);
  gt_json_ku64(j, "samples_per_pixel", (uint64_t)o->samples_k * o->samples_k);
  gt_json_kstring(j, "sampler", samplers[o->sampler]);
  gt_json_kstring(j, "filter", filters[o->filter]);
  gt_json_ku64(j, "filter_radius", gt_filter_radius((unsigned)o->filter));
  gt_json_ku64(j, "eye_rays", r->totals[GT_CTR_PRIMARY]);
  gt_json_ku64(j, "sums_pixels", r->sums_pixels);
  gt_json_end(j);
}

/* Depth of field (docs/sampling.md): the lens asked for, and the eye rays
 * that left a point of it (every eye ray of the frame: one lens point per
 * sample, counted by the nodes as primaries). */
static void stats_lens(gt_json *j, const gt_render_result *r, const gt_render_opts *o) {
  gt_json_kobject(j, "dof", GT_JSON_INLINE);
  gt_json_kdouble(j, "aperture", o->aperture, 3);
  gt_json_kdouble(j, "focal_length_mm", o->focal_mm, 3);
  gt_json_kdouble(j, "focus", r->lens_focus, 6);
  gt_json_kdouble(j, "lens_diameter", o->focal_mm / 1000.0 / o->aperture, 6);
  gt_json_ku64(j, "lens_radius_array_units", r->lens_radius);
  gt_json_ku64(j, "lens_rays", r->totals[GT_CTR_PRIMARY]);
  gt_json_end(j);
}

/* Perlin's fog (docs/sampling.md, "Fog"): the scene's fog line, and the
 * segments that went through it: every traced ray that entered the cube
 * ends at a hit or at the cube's face, and the nodes fog its whole path
 * there (eye rays that entered, reflected and refracted rays). */
static void stats_fog(gt_json *j, const gt_render_result *r) {
  const uint64_t *t = r->totals;
  gt_json_kobject(j, "fog", GT_JSON_INLINE);
  gt_json_kstring(j, "kind", r->fog_thickness > 0 ? "layered" : "constant");
  gt_json_kdouble(j, "density", r->fog_density, 6);
  if (r->fog_thickness > 0) {
    gt_json_kdouble(j, "base", r->fog_base, 6);
    gt_json_kdouble(j, "thickness", r->fog_thickness, 6);
  }
  gt_json_ku64(j, "fogged_segments",
               t[GT_CTR_PRIMARY] - t[GT_CTR_EYE_MISSED] + t[GT_CTR_REFLECTED] +
                   t[GT_CTR_REFRACTED]);
  gt_json_end(j);
}

/* Distributed shading (docs/sampling.md, "Area lights", "Gloss and
 * translucency"): the scene's area lights and lobes, the shadow rays that
 * aimed at a point of an area light and the reflected and refracted rays
 * spread over a lobe (the nodes count both as they make them). */
static void stats_distributed(gt_json *j, const gt_render_result *r) {
  const uint64_t *t = r->totals;
  gt_json_kobject(j, "distributed", GT_JSON_INLINE);
  gt_json_ku64(j, "sphere_lights", r->sphere_lights);
  gt_json_ku64(j, "parallelogram_lights", r->parallelogram_lights);
  gt_json_ku64(j, "area_shadow_rays", t[GT_CTR_AREA_SHADOW]);
  gt_json_ku64(j, "lobe_materials", r->lobe_materials);
  gt_json_ku64(j, "lobe_rays", t[GT_CTR_LOBE_RAYS]);
  gt_json_end(j);
}

/* Motion blur (docs/sampling.md, "Motion blur"): the surfaces that move.
 * Each is stored on every node its swept box reaches (the per-node
 * "surfaces" count them); the tests of moving surfaces are not counted
 * apart (a counter would lengthen every node's COUNTERS answer, with or
 * without motion). */
static void stats_motion(gt_json *j, const gt_render_result *r) {
  gt_json_kobject(j, "motion", GT_JSON_INLINE);
  gt_json_ku64(j, "moving_surfaces", r->moving_surfaces);
  gt_json_end(j);
}

static void stats_body(gt_json *j, const gt_render_result *r, const gt_render_opts *o,
                       const char *scene) {
  gt_json_object(j, GT_JSON_LINES);
  stats_run(j, r, o, scene);
  stats_rays(j, o, r->totals);
  if (o->samples_k)
    stats_sampling(j, r, o);
  if (o->aperture)
    stats_lens(j, r, o);
  if (r->fog)
    stats_fog(j, r);
  if (r->sphere_lights || r->parallelogram_lights || r->lobe_materials)
    stats_distributed(j, r);
  if (r->moving_surfaces)
    stats_motion(j, r);
  stats_frame(j, r);
  if (r->has_lines)
    stats_host_lines(j, r);
  if (r->has_clock)
    stats_timing(j, r);
  gt_json_kobject(j, "seconds", GT_JSON_INLINE);
  gt_json_kdouble(j, "setup", r->seconds_setup, 3);
  gt_json_kdouble(j, "frame", r->seconds_frame, 3);
  gt_json_end(j);
  stats_nodes(j, r, o);
  gt_json_end(j);
}

int gt_write_stats(const char *path, const gt_render_result *r, const gt_render_opts *o,
                   const char *scene, char *err, size_t errcap) {
  char tmp[4096];
  FILE *f = open_temp(path, tmp, sizeof tmp);
  if (!f) {
    snprintf(err, errcap, "%s: cannot create: %s", path, strerror(errno));
    return GT_EFAIL;
  }
  gt_json j;
  gt_json_init(&j, f);
  stats_body(&j, r, o, scene);
  if (gt_json_finish(&j) != GT_OK) { /* a non-finite time, say: no file rather than a bad one */
    snprintf(err, errcap, "%s: statistics not representable in JSON", path);
    fclose(f);
    unlink(tmp);
    return GT_EFAIL;
  }
  return finish_temp(f, tmp, path, err, errcap);
}

void gt_print_summary(const gt_render_result *r, const gt_render_opts *o, double seconds) {
  const uint64_t *t = r->totals;
  char shape[32];
  array_shape(o, shape, sizeof shape);
  printf("gridtrace: %ux%u image on a %s array (%u nodes, %s)\n", r->width, r->height, shape,
         r->nodes, GT_REFERENCE ? "double-precision reference" : "fixed point");
  printf("  rays      primary %llu, shadow %llu, reflected %llu, refracted %llu; returns %llu\n",
         (unsigned long long)t[GT_CTR_PRIMARY], (unsigned long long)t[GT_CTR_SHADOW],
         (unsigned long long)t[GT_CTR_REFLECTED], (unsigned long long)t[GT_CTR_REFRACTED],
         (unsigned long long)t[GT_CTR_RETURNS]);
  if (o->samples_k) {
    static const char *const samplers[] = {"regular", "jittered", "random"};
    static const char *const filters[] = {"box", "tent", "gaussian", "mitchell"};
    printf("  samples   %u per pixel, %s, %s filter; %llu tile and apron sums read back\n",
           o->samples_k * o->samples_k, samplers[o->sampler], filters[o->filter],
           (unsigned long long)r->sums_pixels);
  }
  printf("  T_P %llu (busiest node's ray+return passes), T_R %llu (longest ray chain)\n",
         (unsigned long long)r->t_p, (unsigned long long)r->t_r);
  printf("  memory    peak %llu of %lu bytes (node %u); surfaces %llu stored for %llu unique\n",
         (unsigned long long)(r->mem_peak + GT_IMAGE_RESERVE), (unsigned long)o->node_ram,
         r->mem_peak_node, (unsigned long long)r->stored_surfaces,
         (unsigned long long)r->unique_surfaces);
  if (r->has_lines)
    printf("  lines     %llu bytes to the nodes, %llu back (busiest line %llu, node %u); "
           "%llu retransmissions, %llu bad frames\n",
           (unsigned long long)r->line_bytes_out, (unsigned long long)r->line_bytes_in,
           (unsigned long long)r->line_busiest_bytes, r->line_busiest_node,
           (unsigned long long)r->line_retransmits, (unsigned long long)r->line_bad_frames);
  printf("  time      %.2f s (set-up %.2f s, frame %.2f s)\n", seconds, r->seconds_setup,
         r->seconds_frame);
  if (r->has_clock && r->clock.timed) {
    double hz = r->clock.hz;
    printf("  68000     %.1f s projected at 10 MHz, %u baud: set-up %.1f s, frame %.1f s, "
           "read-back %.1f s\n",
           r->clock_readback_end / hz, r->clock.baud, r->clock_setup_end / hz,
           (r->clock_frame_end - r->clock_setup_end) / hz,
           (r->clock_readback_end - r->clock_frame_end) / hz);
  }
}
