/*
 * gt_cost_68000.c - 68000 cycles per unit of the node's work counters
 * (gt_timing.h). PROVISIONAL: taken by hand from the per-event table of
 * bench/results/cycles-68000.md (-Os, as the node image is built) until
 * `make bench-68k` fits and writes this file.
 */
#include "gt_timing.h"

const gt_cost_table gt_cost_68000 = {
    .source = "provisional, from bench/results/cycles-68000.md (-Os)",
    .hz = 10000000u,
    .per =
        {
            7868,   /* steps: an idle step polls the host line and seven inputs */
            2000,   /* host_msgs */
            40,     /* host_bytes */
            1500,   /* answers */
            40,     /* answer_bytes */
            4000,   /* records */
            60,     /* record_bytes */
            1500,   /* records_on */
            3000,   /* stored */
            20000,  /* indexed */
            1852,   /* rx_packets: gt_ray_decode */
            1472,   /* tx_packets: gt_ray_encode */
            400,    /* self_packets */
            21000,  /* ray_plans: A less the step and the decode */
            30000,  /* shadow_plans */
            6000,   /* forwards */
            14264,  /* tests_sphere */
            11000,  /* tests_polygon */
            1020,   /* poly_verts */
            20000,  /* tests_cone */
            3000,   /* oct_cells */
            150000, /* hits: H, the extra of a hit with shading */
            2000,   /* children */
            9000,   /* return_plans */
            2000,   /* absorbed */
            49134,  /* eye_rays */
            600,    /* plan_checks */
            200,    /* plans_blocked */
            300,    /* pixels_sent */
            150,    /* wait_checks */
        },
};
