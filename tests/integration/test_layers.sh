#!/usr/bin/env bash
# The layers (docs/architecture.md, "Layers"): protocol/ sees only itself;
# firmware/ sees protocol/; its ports see firmware/; sim/ sees firmware/ and
# protocol/; host/ sees everything. tests/tools/check_layers.py checks every
# quoted #include; the compiler is then asked the same question with each
# layer's include path alone, so the two cannot drift apart.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

if out=$("$PY" tests/tools/check_layers.py .); then
  pass layers_includes
else
  fail layers_includes "$(echo "$out" | head -5 | tr '\n' ' ')"
fi

# the checker itself catches a violation (a copy of the tree with one)
mkdir -p "$T/tree"
cp -r protocol firmware sim host "$T/tree/"
printf '#include "gt_node.h"\n' >>"$T/tree/protocol/gt_frame.c"
printf '#include "../host/gt_render.h"\n' >>"$T/tree/firmware/gt_sort.c"
if out=$("$PY" tests/tools/check_layers.py "$T/tree"); then
  fail layers_checker_catches "no violation reported for a protocol file including gt_node.h"
elif echo "$out" | grep -q '^protocol/gt_frame.c:[0-9]*: #include "gt_node.h" is in firmware/' &&
  echo "$out" | grep -q '^firmware/gt_sort.c:[0-9]*: #include "../host/gt_render.h" climbs out'; then
  pass layers_checker_catches
else
  fail layers_checker_catches "unexpected report: $out"
fi

# each layer compiles with nothing but its own include path
bad=""
syntax() { # dir flags...
  local d=$1
  shift
  for f in "$d"/*.c; do
    [ -f "$f" ] || continue
    cc -std=c99 -D_POSIX_C_SOURCE=200809L -fsyntax-only "$@" "$f" 2>>"$T/cc.log" || bad="$bad $f"
  done
}
syntax protocol -Iprotocol
syntax firmware -Iprotocol -Ifirmware
syntax firmware/port/stream -Iprotocol -Ifirmware -Ifirmware/port -Ifirmware/port/posix
syntax firmware/port/posix -D_POSIX_C_SOURCE=200809L -Iprotocol -Ifirmware -Ifirmware/port
syntax sim -Iprotocol -Ifirmware -Isim
[ -z "$bad" ] && pass layers_compile_alone || fail layers_compile_alone "$bad: $(head -3 "$T/cc.log")"
