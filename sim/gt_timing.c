/*
 * gt_timing.c - the boards' clock (gt_timing.h).
 */
#include "gt_timing.h"
#include <string.h>
#include "gt_frame.h"
#include "gt_hostlink.h"

typedef char work_is_only_counters[sizeof(gt_node_work) % sizeof(uint32_t) == 0 ? 1 : -1];

static const char *const field_names[] = {
    "steps",        "host_msgs",  "host_bytes",   "answers",       "answer_bytes", "records",
    "record_bytes", "records_on", "stored",       "indexed",       "rx_packets",   "tx_packets",
    "self_packets", "ray_plans",  "shadow_plans", "forwards",      "tests_sphere", "tests_polygon",
    "poly_verts",   "tests_cone", "oct_cells",    "hits",          "children",     "return_plans",
    "absorbed",     "eye_rays",   "plan_checks",  "plans_blocked", "pixels_sent",  "escapes",
    "box_tests",    "box_polys",  "box_tris",     "selfq_moves",   "fan_tests",    "fan_verts",
    "wait_checks",  "scanned",    "wait_moves",   "wait_memo",     "wait_rescans", "wait_finds",
    "area_points",  "lobe_draws", "motion_times", "moving_tests",  "moving_verts",
};
/* a counter added to gt_node_work needs its name here */
typedef char
    every_field_named[sizeof field_names / sizeof field_names[0] == GT_WORK_FIELDS ? 1 : -1];

void gt_work_values(const gt_node_work *w, uint32_t out[GT_WORK_FIELDS]) {
  memcpy(out, w, sizeof *w);
}

const char *gt_work_field_name(unsigned i) {
  return i < GT_WORK_FIELDS ? field_names[i] : "?";
}

uint64_t gt_timing_step(const gt_cost_table *t, const gt_node_work *before,
                        const gt_node_work *after) {
  uint32_t b[GT_WORK_FIELDS], a[GT_WORK_FIELDS];
  gt_work_values(before, b);
  gt_work_values(after, a);
  uint64_t cycles = 0;
  for (unsigned i = 0; i < GT_WORK_FIELDS; i++)
    cycles += (uint64_t)(uint32_t)(a[i] - b[i]) * t->per[i];
  return cycles;
}

uint64_t gt_timing_line_bytes(size_t len) {
  uint64_t bytes = 0;
  do { /* an empty message is still one fragment */
    size_t frag = len < GT_HL_FRAG_MAX ? len : GT_HL_FRAG_MAX;
    bytes += GT_FRAME_ENCODED_MAX(frag + GT_HL_HEADER_MAX);
    len -= frag;
  } while (len > 0);
  return bytes;
}

uint64_t gt_timing_line_cycles(const gt_cost_table *t, uint32_t baud, uint64_t bytes) {
  /* rounded up: a byte has not arrived until its stop bit has */
  return (bytes * 10u * t->hz + baud - 1u) / baud;
}
