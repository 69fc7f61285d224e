/* gt_output.c - see gt_output.h */
#include "gt_output.h"
#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_pack.h"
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

int gt_write_stats(const char *path, const gt_render_result *r, const gt_render_opts *o,
                   const char *scene, char *err, size_t errcap) {
  char tmp[4096];
  FILE *f = open_temp(path, tmp, sizeof tmp);
  if (!f) {
    snprintf(err, errcap, "%s: cannot create: %s", path, strerror(errno));
    return GT_EFAIL;
  }
  const uint64_t *t = r->totals;
  fprintf(f, "{\n  \"scene\": \"");
  for (const char *p = scene; *p; p++)
    fprintf(f, (*p == '"' || *p == '\\') ? "\\%c" : "%c", *p);
  fprintf(f, "\",\n  \"build\": \"%s\",\n", GT_REFERENCE ? "reference-double" : "fixed-point");
  if (o->cubic)
    fprintf(f, "  \"array\": {\"shape\": \"%ux%ux%u\", \"nodes\": %u},\n", o->dims[0], o->dims[1],
            o->dims[2], r->nodes);
  else
    fprintf(f, "  \"array\": {\"shape\": \"%ux%u\", \"nodes\": %u},\n", o->dims[0], o->dims[1],
            r->nodes);
  fprintf(f, "  \"image\": {\"width\": %u, \"height\": %u},\n", r->width, r->height);
  fprintf(f, "  \"node_ram\": %lu,\n  \"mailbox_bytes\": %lu,\n  \"max_depth\": %u,\n",
          (unsigned long)o->node_ram, (unsigned long)o->mailbox_bytes, o->max_depth);
  if (o->schedule == GT_SCHEDULE_RANDOM)
    fprintf(f,
            "  \"schedule\": {\"order\": \"random\", \"seed\": %llu, \"delayed_packets\": "
            "%llu, \"delay_rounds\": %llu},\n",
            (unsigned long long)o->seed, (unsigned long long)r->delayed_packets,
            (unsigned long long)r->delay_rounds);
  else
    fprintf(f, "  \"schedule\": {\"order\": \"round-robin\"},\n");
  fprintf(f,
          "  \"accel\": {\"mode\": \"%s\", \"bytes\": %llu, \"cells_visited\": %llu, "
          "\"nodes_without_octree\": %llu},\n",
          o->accel_none ? "none" : "octree", (unsigned long long)t[GT_CTR_OCT_BYTES],
          (unsigned long long)t[GT_CTR_OCT_CELLS], (unsigned long long)t[GT_CTR_OCT_FALLBACK]);
  fprintf(f, "  \"packets\": {\"ray_bytes\": %u, \"return_bytes\": %u},\n", GT_RAY_BYTES,
          GT_RET_BYTES);
  fprintf(f,
          "  \"rays\": {\"primary\": %llu, \"shadow\": %llu, \"reflected\": %llu, "
          "\"refracted\": %llu, \"returns\": %llu},\n",
          (unsigned long long)t[GT_CTR_PRIMARY], (unsigned long long)t[GT_CTR_SHADOW],
          (unsigned long long)t[GT_CTR_REFLECTED], (unsigned long long)t[GT_CTR_REFRACTED],
          (unsigned long long)t[GT_CTR_RETURNS]);
  /* SPD statistics (docs/architecture.md, "SPD statistics") */
  fprintf(f,
          "  \"counts\": {\"eye\": %llu, \"eye_hit\": %llu, \"reflect\": %llu, "
          "\"refract\": %llu, \"shadow\": %llu},\n",
          (unsigned long long)t[GT_CTR_PRIMARY], (unsigned long long)t[GT_CTR_EYE_HIT],
          (unsigned long long)t[GT_CTR_REFLECTED], (unsigned long long)t[GT_CTR_REFRACTED],
          (unsigned long long)t[GT_CTR_SHADOW]);
  fprintf(f,
          "  \"ray_ends\": {\"hit\": %llu, \"escaped\": %llu, \"lost\": %llu, "
          "\"blocked\": %llu, \"reached_light\": %llu, \"eye_missed_scene\": %llu},\n",
          (unsigned long long)t[GT_CTR_END_HIT], (unsigned long long)t[GT_CTR_END_ESCAPED],
          (unsigned long long)t[GT_CTR_END_LOST], (unsigned long long)t[GT_CTR_END_BLOCKED],
          (unsigned long long)t[GT_CTR_END_REACHED], (unsigned long long)t[GT_CTR_EYE_MISSED]);
  fprintf(f, "  \"returns_absorbed\": %llu,\n  \"blocked_tries\": %llu,\n",
          (unsigned long long)t[GT_CTR_ABSORBED], (unsigned long long)t[GT_CTR_BLOCKED_TRIES]);
  fprintf(f, "  \"t_p\": %llu,\n  \"t_r\": %llu,\n", (unsigned long long)r->t_p,
          (unsigned long long)r->t_r);
  fprintf(f, "  \"frame_complete\": %s,\n  \"frame_end_waves\": %llu,\n",
          r->frame_complete ? "true" : "false", (unsigned long long)r->waves);
  fprintf(f,
          "  \"setup\": {\"unique_surfaces\": %llu, \"stored_surfaces\": %llu, "
          "\"bytes_handed_on\": %llu},\n",
          (unsigned long long)r->unique_surfaces, (unsigned long long)r->stored_surfaces,
          (unsigned long long)r->setup_bytes);
  fprintf(f, "  \"mem_peak_bytes\": %llu,\n  \"mem_peak_node\": %u,\n",
          (unsigned long long)r->mem_peak, r->mem_peak_node);
  fprintf(f, "  \"pixel_readback_bytes\": %llu,\n", (unsigned long long)r->readback_bytes);
  if (r->has_lines)
    fprintf(f,
            "  \"host_lines\": {\"bytes_to_nodes\": %llu, \"bytes_from_nodes\": %llu, "
            "\"setup_bytes\": %llu, \"frame_bytes\": %llu, \"readback_bytes\": %llu, "
            "\"retransmissions\": %llu, \"bad_frames\": %llu, \"busiest_node\": %u, "
            "\"busiest_bytes\": %llu, \"busiest_seconds_at_115200\": %.2f},\n",
            (unsigned long long)r->line_bytes_out, (unsigned long long)r->line_bytes_in,
            (unsigned long long)r->line_bytes_setup, (unsigned long long)r->line_bytes_frame,
            (unsigned long long)r->line_bytes_readback, (unsigned long long)r->line_retransmits,
            (unsigned long long)r->line_bad_frames, r->line_busiest_node,
            (unsigned long long)r->line_busiest_bytes, r->line_busiest_bytes * 10.0 / 115200.0);
  fprintf(f, "  \"seconds\": {\"setup\": %.3f, \"frame\": %.3f},\n", r->seconds_setup,
          r->seconds_frame);
  fprintf(f, "  \"nodes\": [\n");
  for (unsigned i = 0; i < r->nodes; i++) {
    const uint64_t *n = r->node[i];
    unsigned x = i % o->dims[0], y = i / o->dims[0] % o->dims[1], z = i / o->dims[0] / o->dims[1];
    fprintf(f,
            "    {\"id\": %u, \"x\": %u, \"y\": %u, \"z\": %u, \"ray_passes\": %llu, "
            "\"return_passes\": %llu, \"intersection_tests\": %llu, \"surfaces\": %llu, "
            "\"mem_bytes\": %llu, \"mailbox_peak_bytes\": %llu, \"selfq_peak_bytes\": %llu}%s\n",
            i, x, y, z, (unsigned long long)n[GT_NODE_RAY_PASSES],
            (unsigned long long)n[GT_NODE_RETURN_PASSES], (unsigned long long)n[GT_NODE_TESTS],
            (unsigned long long)n[GT_NODE_SURFACES], (unsigned long long)n[GT_NODE_MEM],
            (unsigned long long)n[GT_NODE_MAILBOX_PEAK], (unsigned long long)n[GT_NODE_SELFQ_PEAK],
            i + 1 < r->nodes ? "," : "");
  }
  fprintf(f, "  ]\n}\n");
  return finish_temp(f, tmp, path, err, errcap);
}

void gt_print_summary(const gt_render_result *r, const gt_render_opts *o, double seconds) {
  const uint64_t *t = r->totals;
  char shape[32];
  if (o->cubic)
    snprintf(shape, sizeof shape, "%ux%ux%u", o->dims[0], o->dims[1], o->dims[2]);
  else
    snprintf(shape, sizeof shape, "%ux%u", o->dims[0], o->dims[1]);
  printf("gridtrace: %ux%u image on a %s array (%u nodes, %s)\n", r->width, r->height, shape,
         r->nodes, GT_REFERENCE ? "double-precision reference" : "fixed point");
  printf("  rays      primary %llu, shadow %llu, reflected %llu, refracted %llu; returns %llu\n",
         (unsigned long long)t[GT_CTR_PRIMARY], (unsigned long long)t[GT_CTR_SHADOW],
         (unsigned long long)t[GT_CTR_REFLECTED], (unsigned long long)t[GT_CTR_REFRACTED],
         (unsigned long long)t[GT_CTR_RETURNS]);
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
}
