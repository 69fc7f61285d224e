#!/usr/bin/env bash
# The simulator's 68000 clock against the cycle-exact array, on one small
# case (tests/m68k/clock_vs_musashi.py --test: scenes/demo.nff, 2x2, 32x32,
# every node's board image run cycle by cycle on Musashi): the picture
# bit-identical to the simulator's, the harness's time accounting exact,
# the checked-in cost table within its tolerance of the measured busy
# cycles, the images on the table's clock within 5% of the measured frame
# time and every node's busy time, and, once `gridtrace render --timing
# 68000` exists, the simulator's clock within 5% too (docs/timing.md says
# why those tolerances). Prints the script's PASS/FAIL lines.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
if ! "$PY" -c "import machine68k" 2>/dev/null; then
  fail clock_vs_musashi "machine68k is not installed (make deps-bench)"
  exit 1
fi
for f in build/board/node-0.bin build/board/node-3.bin; do
  if [ ! -f "$f" ]; then
    fail clock_vs_musashi "$f is missing (make board-images)"
    exit 1
  fi
done
"$PY" tests/m68k/clock_vs_musashi.py --test --work "$T" 2>&1
