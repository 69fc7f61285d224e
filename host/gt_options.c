/*
 * gt_options.c - the option table of every gridtrace command (gt_cli.h):
 * what getopt_long accepts, what --help prints, and what
 * tests/integration/test_cli.sh finds in the man page. An option added
 * here without a line in docs/gridtrace.1 fails that test.
 */
#include "gt_cli.h"

#define HELP                                                                                       \
  { "help", GT_OPT_HELP, NULL, "this help, on standard output" }
#define VERSION                                                                                    \
  { "version", GT_OPT_VERSION, NULL, "the version of gridtrace and of its host protocol" }
#define END                                                                                        \
  { NULL, 0, NULL, NULL }

/* The tool itself: what may come instead of a command. */
static const gt_cli_option tool_options[] = {HELP, VERSION, END};

const gt_cli_command gt_cli_tool = {NULL, "COMMAND [options]", NULL, tool_options};

static const gt_cli_option render_options[] = {
    {"output", GT_OPT_OUTPUT, "OUT.png", "the picture to write (PNG); required"},
    {"array", GT_OPT_ARRAY, "NxN|NxNxN", "processor array, square or cubic (default 10x10)"},
    {"size", GT_OPT_SIZE, "WxH", "image size, up to 4096x4096 (default: the scene's)"},
    {"stats", GT_OPT_STATS, "FILE.json", "write statistics: rays, T_P, T_R, per-node counts"},
    {"heatmap", GT_OPT_HEATMAP, "FILE.png", "picture of the array coloured by each node's load"},
    {"heatmap-of", GT_OPT_HEATMAP_OF, "passes|busy",
     "what the heatmap shows: ray + return passes (default)\n"
     "or busy time on the clock"},
    {"timeline", GT_OPT_TIMELINE, "FILE.png",
     "picture of every node's state (busy, blocked, idle)\nagainst time (in-process array)"},
    {"reference", GT_OPT_REFERENCE, NULL,
     "render with the double-precision reference build\n(gridtrace-reference; --transport sim)"},
    {"node-ram", GT_OPT_NODE_RAM, "BYTES", "memory per node (default 131072)"},
    {"transport", GT_OPT_TRANSPORT, "T",
     "sim (nodes in this process, default), native (a\n"
     "process per node), qemu (a 68000 per node under\n"
     "qemu-m68k-static), serial (an array on serial ports:\n"
     "--port), usb or hid (a bridge board: --device)"},
    {"port", GT_OPT_PORT, "P0,P1,...", "serial: one port per node, in node-id order"},
    {"baud", GT_OPT_BAUD, "B",
     "serial: line speed (default 115200); in-process array:\n"
     "the modelled RS-232 host lines (default 9600)"},
    {"device", GT_OPT_DEVICE, "VID:PID", "usb, hid: the bridge board (hex ids)"},
    {"line-timeout", GT_OPT_LINE_TIMEOUT, "S",
     "a node silent this long on its host line has failed\n(seconds, default 20)"},
    {"trace-host", GT_OPT_TRACE_HOST, "DIR",
     "write every host message to DIR/node-ID.to and .from"},
    {"mailbox", GT_OPT_MAILBOX, "BYTES", "one-way link mailbox size, 256..65535 (default 4096)"},
    {"max-depth", GT_OPT_MAX_DEPTH, "N", "ray tree depth, eye ray = 1, 1..15 (default 5)"},
    {"ambient", GT_OPT_AMBIENT, "A", "ambient light level 0..1 (default 0.1)"},
    {"view", GT_OPT_VIEW, "F:A", "OBJ scenes: camera at F looking at A (each X,Y,Z)"},
    {"up", GT_OPT_UP, "X,Y,Z", "OBJ scenes: camera up (default 0,1,0)"},
    {"fov", GT_OPT_FOV, "DEG", "OBJ scenes: field of view (default 45)"},
    {"accel", GT_OPT_ACCEL, "octree|none", "octree in each node (default), or test every surface"},
    {"schedule", GT_OPT_SCHEDULE, "round-robin|random",
     "in-process array: random node order, turn lengths and\n"
     "mailbox delays (the image must not change)"},
    {"seed", GT_OPT_SEED, "S", "the seed of --schedule random"},
    {"freeze-node", GT_OPT_FREEZE_NODE, "N@R",
     "fault injection, in-process array: node N hangs at\nwindow R"},
    {"threads", GT_OPT_THREADS, "N",
     "in-process array: run the nodes on N threads, 1..64\n"
     "(default: one per core; the result is the same)"},
    {"timing", GT_OPT_TIMING, "none|68000",
     "in-process array: the nodes' clock, 10 MHz 68000s\n"
     "(default with --stats, --timeline) or none"},
    {"quantum", GT_OPT_QUANTUM, "T",
     "in-process array: window length, in cycles (68000) or\n"
     "steps (none); default 20000 or 8"},
    {"quiet", GT_OPT_QUIET, NULL, "no summary, no progress bar"},
    {"samples", GT_OPT_SAMPLE_COUNT, "N",
     "eye rays per pixel, a square k*k: 1, 4, 9, 16, ..., 1024 (default 1)"},
    {"sampler", GT_OPT_SAMPLER, "jittered|regular|random",
     "where in the pixel: jittered subpixels (default), subpixel centres, anywhere"},
    {"filter", GT_OPT_FILTER, "box|tent|gaussian|mitchell",
     "the pixel filter the samples are weighted by (default box)"},
    {"aperture", GT_OPT_APERTURE, "F-NUMBER",
     "depth of field: a thin lens of diameter focal length / F\n(default: a pinhole camera)"},
    {"focal-length", GT_OPT_FOCAL_LENGTH, "MM",
     "--aperture: the lens's focal length in mm, one scene\nunit being a metre (default 50)"},
    {"focus", GT_OPT_FOCUS, "DISTANCE",
     "--aperture: distance of the plane in focus, in scene\nunits (default: from the eye to the "
     "view's 'at')"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_render = {
    "render", "SCENE.nff|SCENE.obj -o OUT.png [options]",
    "Render a scene on an array of processors, simulated or real.", render_options};

static const gt_cli_option analyze_options[] = {
    {"topology", GT_OPT_TOPOLOGY, "square|cubic", "the array: n x n, or n x n x n; required"},
    {"scene", GT_OPT_SCENE, "empty|wall|cylinder|FILE.nff",
     "one of the paper's scenes, or an NFF file; required"},
    {"n", GT_OPT_N, "2,4,10,...", "the array sizes n to count, 1..255 (at most 64); required"},
    {"rays", GT_OPT_RAYS, "WxH", "the eye rays, each 1..4096; required"},
    {"eye-distance", GT_OPT_EYE_DISTANCE, "D",
     "the eye's distance from the front face, in cube widths\n(default 1)"},
    {"max-depth", GT_OPT_MAX_DEPTH, "N", "ray tree depth, 1..15 (default 5)"},
    {"csv", GT_OPT_CSV, "OUT.csv", "write the table as CSV"},
    {"plot", GT_OPT_PLOT, "OUT.png", "draw Figure 2: T_P against N over the Table III curves"},
    {"verify", GT_OPT_VERIFY, NULL,
     "also run the simulated array for each n and check that\n"
     "every node's counts equal the lean count (slow: small n)"},
    {"timing", GT_OPT_TIMING, "none|68000",
     "68000: also run the in-process array for each n (and\n"
     "1x1) on the clock of 10 MHz 68000s: frame times and\n"
     "speed-ups beside T_P's; none (default): count only"},
    {"baud", GT_OPT_BAUD, "B", "--timing: the modelled RS-232 host lines (default 9600)"},
    {"node-ram", GT_OPT_NODE_RAM, "BYTES",
     "memory per node of the in-process array (default\n"
     "131072 with --timing, 4194304 for --verify)"},
    {"threads", GT_OPT_THREADS, "N",
     "in-process array: run the nodes on N threads, 1..64\n"
     "(default: one per core; the result is the same)"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_analyze = {
    "analyze", "--topology T --scene SCENE --n LIST --rays WxH [options]",
    "Count T_P and T_R as the paper does (Table III, Figure 2), up to 10,000 processors.",
    analyze_options};

static const gt_cli_option preview_options[] = {
    {"output", GT_OPT_OUTPUT, "OUT.png", "the picture to write (PNG); required"},
    {"size", GT_OPT_SIZE, "WxH", "image size, each 1..4096 (default: the scene's)"},
    {"ambient", GT_OPT_AMBIENT, "A", "ambient light level 0..1 (default 0.1)"},
    {"quiet", GT_OPT_QUIET, NULL, "no summary"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_preview = {
    "preview", "SCENE.nff -o OUT.png [options]",
    "Rasterise the scene with OSMesa in the ray tracer's camera.", preview_options};

static const gt_cli_option crosscheck_options[] = {
    {"size", GT_OPT_SIZE, "WxH", "image size, each 1..4096 (default: the scene's)"},
    {"json", GT_OPT_JSON, NULL, "print the result as one JSON object"},
    {"diff", GT_OPT_DIFF, "OUT.png",
     "write where the ray tracer and OSMesa disagree\n(red: interior pixel, yellow: silhouette)"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_crosscheck = {
    "crosscheck", "SCENE.nff [options]",
    "Compare the ray tracer's primary visibility with OSMesa's depth buffer.", crosscheck_options};

static const gt_cli_option array_options[] = {
    {"array", GT_OPT_ARRAY, "NxN|NxNxN", "the boards, square or cubic; required"},
    {"transport", GT_OPT_TRANSPORT, "pty",
     "host lines on pseudo-terminals (the only one); required"},
    {"qemu", GT_OPT_QEMU, NULL, "68000 nodes under qemu-m68k-static (default: native nodes)"},
    {"fault-rate", GT_OPT_FAULT_RATE, "P",
     "corrupt or drop each host-line byte with probability\nP, 0..0.5 (default 0)"},
    {"seed", GT_OPT_SEED, "S", "the seed of --fault-rate (default 1)"},
    {"node-ram", GT_OPT_NODE_RAM, "BYTES", "memory per node, up to a board's 131072 (default)"},
    {"mailbox", GT_OPT_MAILBOX, "BYTES", "one-way link mailbox size, 256..4096 (default 4096)"},
    {"max-depth", GT_OPT_MAX_DEPTH, "N",
     "the ray tree depth the mailboxes are divided for,\n1..15 (default 5)"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_array = {
    "array", "--array NxN --transport pty [options]",
    "Serve an emulated array of boards whose host lines are pseudo-terminals.", array_options};

static const gt_cli_option nodes_options[] = {
    {"port", GT_OPT_PORT, "P0,P1,...", "the serial ports to ask; required"},
    {"baud", GT_OPT_BAUD, "B", "line speed (default 115200)"},
    {"timeout", GT_OPT_TIMEOUT, "S", "wait this long for the answers (seconds, default 2)"},
    HELP,
    VERSION,
    END,
};

const gt_cli_command gt_cli_nodes = {"nodes", "--port P0,P1,... [options]",
                                     "Ask each serial port which node answers there.",
                                     nodes_options};

const gt_cli_command *const gt_cli_commands[] = {
    &gt_cli_render,
    &gt_cli_analyze,
    &gt_cli_preview,
    &gt_cli_crosscheck,
    &gt_cli_array,
    &gt_cli_nodes,
    NULL,
};
