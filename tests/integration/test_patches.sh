#!/usr/bin/env bash
# NFF 'pp' polygonal patches: smooth shading with interpolated vertex
# normals (docs/fixed-point.md, "Smooth shading"), zero-area patches
# skipped with a warning, every SPD scene in tests/scenes/spd loads.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

psnr() { sed -n 's/.*psnr=\([0-9.inf]*\).*/\1/p'; }

# A tessellated sphere shaded smooth is closer to the true sphere than the
# same triangles shaded flat (the silhouette is the same polygon in both, so
# the difference is the shading), and differs from the flat picture.
smooth_vs_flat() {
  local k why=""
  for k in pp p s; do
    "$PY" scenes/gen_patch_sphere.py $k 3 "$T/$k.nff"
    $GT render "$T/$k.nff" -o "$T/$k.png" --size 96x96 --array 2x2 --node-ram 1048576 --quiet \
      >"$T/log" 2>&1 || why="$why; $k render failed: $(cat "$T/log")"
  done
  if [ -z "$why" ]; then
    local smooth flat
    smooth=$($DIFF "$T/pp.png" "$T/s.png" | psnr)
    flat=$($DIFF "$T/p.png" "$T/s.png" | psnr)
    echo "  vs the true sphere: smooth $smooth dB, flat $flat dB"
    awk -v a="$smooth" -v b="$flat" 'BEGIN { exit !(a >= b + 2) }' ||
      why="smooth $smooth dB is not 2 dB closer to the sphere than flat $flat dB"
    $DIFF "$T/pp.png" "$T/p.png" >/dev/null && why="$why; smooth and flat images are identical"
  fi
  [ -z "$why" ] && pass smooth_vs_flat || fail smooth_vs_flat "${why#; }"
}

# Smooth shading is the same, bit for bit, on every array shape, and within
# 40 dB of the double-precision reference.
smooth_shapes() {
  local a why="" out p
  [ -f "$T/pp.nff" ] || "$PY" scenes/gen_patch_sphere.py pp 3 "$T/pp.nff"
  for a in 1x1 3x3 2x2x2; do
    $GT render "$T/pp.nff" -o "$T/pp_$a.png" --size 64x64 --array $a --node-ram 1048576 --quiet \
      >"$T/log" 2>&1 || why="$why; $a failed: $(cat "$T/log")"
  done
  for a in 3x3 2x2x2; do
    out=$($DIFF "$T/pp_1x1.png" "$T/pp_$a.png") || why="$why; $a differs from 1x1: $out"
  done
  if $GT render "$T/pp.nff" -o "$T/pp_ref.png" --size 64x64 --array 3x3 --node-ram 1048576 \
    --quiet --reference >"$T/log" 2>&1; then
    out=$($DIFF "$T/pp_1x1.png" "$T/pp_ref.png")
    p=$(echo "$out" | psnr)
    echo "  smooth fixed vs reference: $out"
    [ "$p" = inf ] || awk -v p="$p" 'BEGIN { exit !(p >= 40) }' || why="$why; PSNR $p dB < 40"
  else
    why="$why; reference failed: $(cat "$T/log")"
  fi
  [ -z "$why" ] && pass smooth_shapes || fail smooth_shapes "${why#; }"
}

# Zero-area patches are skipped: the render succeeds and warns, naming the
# file and the patch's line.
degenerate_patches() {
  local why="" f
  f=tests/nff_good/degenerate_patch.nff
  $GT render $f -o "$T/d.png" --size 16x16 --quiet 2>"$T/err" || why="$f: exit $?"
  grep -q "^gridtrace: warning: $f:11: degenerate polygon patch: zero area, skipped" "$T/err" ||
    why="$why; $f: no warning for line 11: $(head -c 300 "$T/err")"
  f=tests/scenes/spd/teapot-1.nff
  $GT render $f -o "$T/t.png" --size 32x32 --quiet 2>"$T/err" || why="$why; $f: exit $?"
  [ "$(grep -c "^gridtrace: warning: $f:\(163\|167\|171\|175\): degenerate" "$T/err")" = 4 ] ||
    why="$why; $f: want 4 warnings (lines 163-175), got: $(head -c 300 "$T/err")"
  [ -z "$why" ] && pass degenerate_patches || fail degenerate_patches "${why#; }"
}

# Every SPD scene kept in the repository loads and renders.
spd_scenes_load() {
  local why="" f n=0
  for f in tests/scenes/spd/*.nff; do
    n=$((n + 1))
    $GT render "$f" -o "$T/spd.png" --size 8x8 --array 1x1 --node-ram 4194304 --quiet \
      >"$T/log" 2>&1 || why="$why; $f: exit $? $(head -c 200 "$T/log")"
  done
  [ -z "$why" ] && [ $n -ge 8 ] && pass "spd_scenes_load ($n files)" ||
    fail spd_scenes_load "${why#; } ($n files)"
}

# The 68000 firmware (under QEMU) draws smooth patches and walks its octree
# exactly as the simulated nodes do.
patches_qemu() {
  local why="" f n
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k/gridtrace-node.elf ]; then
    echo "FAIL patches_qemu: qemu-m68k-static or build/m68k/gridtrace-node.elf missing"
    return
  fi
  for f in tests/scenes/spd/teapot-1.nff tests/scenes/spd/gears-1.nff; do
    n=$(basename $f .nff)
    $GT render $f -o "$T/q_$n.png" --array 2x2 --size 24x24 --quiet --transport qemu 2>"$T/log" &&
      $GT render $f -o "$T/s_$n.png" --array 2x2 --size 24x24 --quiet 2>>"$T/log" ||
      why="$why; $n failed: $(grep -v warning "$T/log" | head -c 200)"
    [ -z "$why" ] && { out=$($DIFF "$T/q_$n.png" "$T/s_$n.png") || why="$why; $n qemu differs: $out"; }
  done
  [ -z "$why" ] && pass patches_qemu || fail patches_qemu "${why#; }"
}

smooth_vs_flat
smooth_shapes
patches_qemu
degenerate_patches
spd_scenes_load
