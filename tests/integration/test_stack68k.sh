#!/usr/bin/env bash
# The 68000 node's stack (M68K_STACK_SIZE, firmware/port/m68k/build.mk): its deepest
# use on the real node images, every node of the cycle-exact array run with
# its stack filled with a pattern (tests/m68k/stack_peak.py), must leave a
# quarter of it untouched: SPD tree-1 (cones: the deepest path measured,
# 2,026 bytes), fog through the lens with 4 samples and motion blur with
# 4 samples (issue 17's effects). A stack that overflowed would write into the statics below it
# without a word, so this is the design's margin, asserted.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
if ! "$PY" -c "import machine68k" 2>/dev/null; then
  fail stack68k "machine68k is not installed (make deps-bench)"
  exit 1
fi
if [ ! -f build/board/node-3.bin ]; then
  fail stack68k "build/board/node-3.bin is missing (make board-images)"
  exit 1
fi
stack=$(sed -n 's/^M68K_STACK_SIZE ?= \([0-9]*\)/\1/p' firmware/port/m68k/build.mk)
spare=$((stack / 4))
"$PY" tests/m68k/stack_peak.py tests/scenes/spd/tree-1.nff 2x2 16x16 --min-spare "$spare" \
  --name stack68k_cones --work "$T/a" 2>&1
"$PY" tests/m68k/stack_peak.py scenes/fog.nff 2x2 16x16 --min-spare "$spare" --name stack68k_effects \
  --work "$T/b" -- --samples 4 --aperture 0.25 --focal-length 200 --focus 6 2>&1
"$PY" tests/m68k/stack_peak.py scenes/motion.nff 2x2 16x16 --min-spare "$spare" --name stack68k_motion \
  --work "$T/c" -- --samples 4 2>&1
