#!/usr/bin/env bash
# The 68000 node image under qemu-m68k-static -cpu m68000: one emulated
# board per node, carried by the backplane; the image must be bit-identical
# to the in-process simulator's, and fit the 128 KB board.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
ELF=build/m68k/gridtrace-node.elf

if ! command -v qemu-m68k-static >/dev/null || [ ! -f "$ELF" ]; then
  fail qemu_present "qemu-m68k-static or $ELF missing (make deps; make firmware)"
  exit 1
fi

qemu_2x2_identical() {
  $GT render scenes/demo.nff -o "$T/sim.png" --array 2x2 --size 48x48 --quiet &&
    $GT render scenes/demo.nff -o "$T/qemu.png" --array 2x2 --size 48x48 --quiet \
      --transport qemu --stats "$T/q.json" 2>"$T/err" ||
    {
      fail qemu_2x2_identical "render failed: $(head -c 300 "$T/err")"
      return
    }
  out=$($DIFF "$T/sim.png" "$T/qemu.png") && pass qemu_2x2_identical ||
    fail qemu_2x2_identical "$out"
}

qemu_cubic_identical() {
  $GT render scenes/demo.nff -o "$T/simc.png" --array 2x2x2 --size 24x24 --quiet &&
    $GT render scenes/demo.nff -o "$T/qemuc.png" --array 2x2x2 --size 24x24 --quiet \
      --transport qemu 2>"$T/err" ||
    {
      fail qemu_cubic_identical "render failed: $(head -c 300 "$T/err")"
      return
    }
  out=$($DIFF "$T/simc.png" "$T/qemuc.png") && pass qemu_cubic_identical ||
    fail qemu_cubic_identical "$out"
}

# cones and cylinders: the 68000's cone kernel (jacks-1: three cylinders)
qemu_cones_identical() {
  $GT render tests/scenes/spd/jacks-1.nff -o "$T/simk.png" --array 2x2 --size 32x32 --quiet &&
    $GT render tests/scenes/spd/jacks-1.nff -o "$T/qemuk.png" --array 2x2 --size 32x32 --quiet \
      --transport qemu 2>"$T/err" ||
    {
      fail qemu_cones_identical "render failed: $(head -c 300 "$T/err")"
      return
    }
  out=$($DIFF "$T/simk.png" "$T/qemuk.png") && pass qemu_cones_identical ||
    fail qemu_cones_identical "$out"
}

# the firmware refuses a share that does not fit, with the exit-3 message
qemu_memory_limit() {
  rm -f "$T/m.png"
  $GT render scenes/demo.nff -o "$T/m.png" --array 1x1 --size 128x128 --quiet --transport qemu \
    2>"$T/err"
  rc=$?
  if [ $rc -eq 3 ] && grep -q "node 0 (x=0 y=0 z=0) needs [0-9]* bytes" "$T/err" &&
    [ ! -e "$T/m.png" ]; then
    pass qemu_memory_limit
  else
    fail qemu_memory_limit "exit $rc: $(cat "$T/err")"
  fi
}

qemu_2x2_identical
qemu_cubic_identical
qemu_cones_identical
qemu_memory_limit
