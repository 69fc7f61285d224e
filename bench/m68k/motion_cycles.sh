#!/usr/bin/env bash
# bench/m68k/motion_cycles.sh - the 68000 cycles of a moving surface's test
# (docs/sampling.md, "Motion blur"): the benchmark image at -Os with the
# motion functions kept, then bench/m68k/motion_cycles.py on Musashi.
set -eu
cd "$(dirname "$0")/../.."
B=${BENCH68K_BUILD:-build/bench68k-motion}
keep="-Wl,--require-defined=gt_surface_at -Wl,--require-defined=gt_motion_time"
keep="$keep -Wl,--require-defined=gt_hit_polygon"
make -s BENCH68K_BUILD="$B" BENCH68K_OPTS=Os "BENCH68K_LDFLAGS=-Wl,-T,firmware/port/m68k/m68k.ld \
-Wl,--gc-sections -Wl,--no-warn-rwx-segments -Wl,--build-id=none -Wl,--defsym=__stack_size=8192 \
-Wl,--require-defined=bench_setup -Wl,--require-defined=bench_node_setup \
-Wl,--require-defined=bench_run $keep" "$B/bench-Os.bin" "$B/bench-Os.sym"
python3 bench/m68k/motion_cycles.py "$B/bench-Os"
