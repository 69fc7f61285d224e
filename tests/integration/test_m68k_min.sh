#!/usr/bin/env bash
# The minimal 68000 image (every optional feature of firmware/gt_opt.h out,
# build/m68k-min/gridtrace-node-min.elf) under qemu-m68k-static -cpu m68000:
# a scene that needs none of the features renders bit-identical to the
# in-process simulator (whose nodes have every feature), with the same ray
# counts and every node reported without an octree; a scene with cones or
# smooth patches is refused before set-up, naming the node and the
# feature, with exit status 2 and no image. The image is also smaller than
# the default one by at least the features' code.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
MIN=build/m68k-min/gridtrace-node-min.elf
FULL=build/m68k/gridtrace-node.elf

if ! command -v qemu-m68k-static >/dev/null || [ ! -f "$MIN" ] || [ ! -f "$FULL" ]; then
  fail m68k_min_present "qemu-m68k-static, $MIN or $FULL missing (make deps; make firmware)"
  exit 1
fi
min() { GRIDTRACE_NODE_PROGRAM=$MIN "$GT" "$@"; }

# spheres and flat polygons only: the picture and the ray counts of the
# simulator; the scan instead of the octree on every node
min_identical() { # name scene array size
  local name=$1 scene=$2 array=$3 size=$4
  "$GT" render "$scene" -o "$T/$name-sim.png" --array "$array" --size "$size" --quiet \
    --stats "$T/$name-sim.json" &&
    min render "$scene" -o "$T/$name-min.png" --array "$array" --size "$size" --quiet \
      --transport qemu --stats "$T/$name-min.json" 2>"$T/err" ||
    {
      fail "$name" "render failed: $(head -c 300 "$T/err")"
      return
    }
  out=$($DIFF "$T/$name-sim.png" "$T/$name-min.png") || {
    fail "$name" "$out"
    return
  }
  nodes=$(json "$T/$name-min.json" "d['array']['nodes']")
  same=$(json "$T/$name-min.json" "d['counts'] == json.load(open('$T/$name-sim.json'))['counts'] \
and d['accel']['nodes_without_octree'] == $nodes and d['accel']['bytes'] == 0 \
and d['accel']['cells_visited'] == 0")
  if [ "$same" = True ]; then
    pass "$name ($nodes nodes without octree)"
  else
    fail "$name" "counts or accel differ: $(json "$T/$name-min.json" "d['counts'], d['accel']")"
  fi
}

# refused before set-up: exit 2, the node and the feature named, no image
min_refuses() { # name scene feature option
  local name=$1 scene=$2 feature=$3 option=$4
  rm -f "$T/$name.png"
  min render "$scene" -o "$T/$name.png" --array 2x2 --size 32x32 --quiet --transport qemu \
    2>"$T/err"
  rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$T/$name.png" ] &&
    grep -q "^gridtrace: node [0-9]* (x=[0-9]* y=[0-9]* z=0) was built without $feature ($option=0); $scene has them" "$T/err"; then
    pass "$name"
  else
    fail "$name" "exit $rc: $(grep -v warning "$T/err" | head -c 300)"
  fi
}

# the features' code is what the minimal image leaves out
min_smaller() {
  local sz=m68k-linux-gnu-size full min
  full=$($sz -A -d "$FULL" | awk '$1 == ".text" || $1 == ".rodata" { s += $2 } END { print s }')
  min=$($sz -A -d "$MIN" | awk '$1 == ".text" || $1 == ".rodata" { s += $2 } END { print s }')
  if [ -n "$full" ] && [ -n "$min" ] && [ $((full - min)) -ge 4096 ]; then
    pass "m68k_min_smaller (text+rodata $min against $full)"
  else
    fail m68k_min_smaller "text+rodata $min against $full"
  fi
}

min_identical m68k_min_demo_identical scenes/demo.nff 2x2 48x48
min_identical m68k_min_tetra_cubic_identical tests/scenes/spd/tetra-3.nff 2x2x2 24x24
min_refuses m68k_min_refuses_cones tests/scenes/spd/jacks-1.nff cones GT_OPT_CONES
min_refuses m68k_min_refuses_patches tests/scenes/spd/teapot-1.nff "smooth patches" GT_OPT_SMOOTH
min_smaller
