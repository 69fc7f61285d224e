/*
 * gt_render.h - the host's side of a frame: map an NFF scene into array
 * space, set up the picture on the (simulated) array, start the frame,
 * detect its end exactly, collect pixels and statistics.
 */
#ifndef GT_RENDER_H
#define GT_RENDER_H

#include <stddef.h>
#include <stdint.h>
#include "gt_array_open.h"
#include "gt_errors.h"
#include "nff.h"

typedef struct {
  uint8_t dims[3];        /* array shape */
  int cubic;              /* 1 for n x n x n */
  unsigned width, height; /* image */
  uint32_t node_ram;
  uint32_t mailbox_bytes;
  unsigned max_depth;
  double ambient;
  int progress;                 /* draw a progress bar on stderr */
  int transport;                /* GT_TRANSPORT_* (gt_array_open.h) */
  const char *const *node_argv; /* node program for GT_TRANSPORT_PROCS */
  gt_line_ops *lines;           /* GT_TRANSPORT_LINES: taken over by the render */
  uint32_t line_timeout_ms;     /* 0: the default */
  const char *trace_dir;        /* --trace-host: NULL for none */

  int accel_none; /* --accel none: nodes test every surface (no octree) */
  int schedule;   /* GT_SCHEDULE_* (sim/gt_sim.h), with seed */
  uint64_t seed;
  unsigned freeze_node; /* --freeze-node N@R: N + 1 (0: none), from round R */
  uint64_t freeze_round;
  unsigned threads;  /* --threads: 0 for one per core */
  int timing;        /* --timing: GT_TIMING_* (sim/gt_sim.h) */
  uint32_t sim_baud; /* --baud of the modelled host lines (0: 9600) */
  uint32_t quantum;  /* --quantum (0: the default) */
  int timeline;      /* record node states over time (--timeline) */
  /* --samples, --sampler, --filter (docs/sampling.md): samples_k samples a
   * side, 0 for the unsampled frame (one ray through each pixel centre) */
  unsigned samples_k;
  int sampler, filter; /* GT_SAMPLER_*, GT_FILTER_* (protocol/gt_sample.h) */
  /* --aperture, --focal-length, --focus (docs/sampling.md, "Depth of
   * field"): a thin lens of diameter focal_mm / 1000 / aperture scene units
   * (a scene unit is a metre), focused at focus scene units from the eye
   * along the view (0: the distance to the view's 'at'); aperture 0: a
   * pinhole camera */
  double aperture, focal_mm, focus;
} gt_render_opts;

enum {
  GT_NODE_RAY_PASSES,
  GT_NODE_RETURN_PASSES,
  GT_NODE_TESTS,
  GT_NODE_SURFACES,
  GT_NODE_MEM,
  GT_NODE_MAILBOX_PEAK,
  GT_NODE_SELFQ_PEAK,
  GT_NODE_SETUP_BYTES,
  GT_NODE_FIELDS
};

typedef struct {
  unsigned width, height;
  uint8_t *rgb; /* width*height*3 */
  unsigned nodes;
  uint64_t (*node)[GT_NODE_FIELDS];
  uint64_t totals[32]; /* sums of the node counters (GT_CTR_*) */
  uint64_t t_p, t_r;
  uint64_t mem_peak;
  unsigned mem_peak_node;
  uint64_t unique_surfaces, stored_surfaces;
  uint64_t setup_bytes;
  uint64_t waves; /* status waves of the frame-end detection */
  int frame_complete;
  uint64_t readback_bytes; /* PIXELS (or SUMS) messages, as sent */
  double lens_focus;       /* --aperture: the focus distance used, scene units */
  uint64_t lens_radius;    /* --aperture: the lens radius sent, array units */
  int fog;                 /* the scene's 'fog' line: density, and the layer's base and thickness */
  double fog_density, fog_base, fog_thickness;
  /* distributed shading (docs/sampling.md): the scene's area lights by
   * shape, and its materials with a gloss or translucency lobe */
  unsigned sphere_lights, parallelogram_lights, lobe_materials;
  unsigned moving_surfaces; /* motion blur (NFF 'motion'): the surfaces that move */
  uint32_t *sums;           /* sampled frames: width*height*3 pixel sums (gt_sample.h) */
  uint64_t sums_pixels;     /* pixels read back as SUMS (tiles and aprons) */
  /* host lines (node processes, serial ports, bridges): totals over all
   * nodes, and the busiest line (bytes both ways) */
  int has_lines;
  uint64_t line_bytes_out, line_bytes_in, line_retransmits, line_bad_frames;
  uint64_t line_busiest_bytes;
  /* both ways, all lines: set-up (to START), frame (to its end), read-back
   * of counters and pixels */
  uint64_t line_bytes_setup, line_bytes_frame, line_bytes_readback;
  uint64_t delayed_packets, delay_rounds; /* --schedule random: held in mailboxes */
  unsigned line_busiest_node;
  double seconds_setup, seconds_frame;
  /* the array's clock (in-process array), and the moments the host saw:
   * set-up done (START sent), the frame's end seen, read-back done */
  int has_clock;
  gt_array_clock clock;
  uint64_t clock_setup_end, clock_frame_end, clock_readback_end;
  gt_array_node_time *node_time;       /* per node, when has_clock: the whole render */
  gt_array_node_time *node_time_frame; /* ... from START to the frame's end */
  gt_array_timeline *timeline;         /* per node, when o->timeline */
  uint32_t (*timeline_state)[3];       /* their buckets, node after node */
} gt_render_result;

/* GT_OK; or on failure a GT_E* code (GT_EINVAL: the scene or an option
 * does not suit the array, GT_ENOMEM: a node's share of the scene does
 * not fit its memory, or the host ran out; GT_EFAIL: anything else) with
 * the message in err. */
int gt_render(const gt_nff_scene *scene, const char *scene_path, const gt_render_opts *o,
              gt_render_result *res, char *err, size_t errcap);
/* gt_render_mapped (gt_map.h) does the same on a scene already in array
 * space; the analysis mode builds the paper's scenes that way. */
void gt_render_result_free(gt_render_result *res);
/* The links in a link mask (bit l: link l) as "-x,+y", or "none". */
void gt_link_mask_names(unsigned mask, char *out, size_t cap);

#endif
