#!/usr/bin/env bash
# The 100,000-triangle height field (scenes/gen_heightfield.py) renders on
# the default 10x10 array of 128 KB nodes; with less memory per node it
# fails only with the exit-3 message naming the node that needs the most
# and the bytes it needs; with exactly that much it renders, with 8 bytes
# less it fails again (the memory-limit error path on a whole array).
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

"$PY" scenes/gen_heightfield.py 100000 "$T/hf.nff"

hundred_thousand() {
  local why="" n
  n=$(grep -c '^p 3' "$T/hf.nff")
  [ "$n" -ge 100000 ] || why="generator wrote $n triangles"
  $GT render "$T/hf.nff" -o "$T/hf.png" --size 64x64 --quiet --stats "$T/hf.json" 2>"$T/err" ||
    why="$why; exit $?: $(head -c 300 "$T/err")"
  if [ -z "$why" ]; then
    echo "  $(json "$T/hf.json" "'%d stored for %d unique on %s, octree %d bytes, %d nodes without' % (d['setup']['stored_surfaces'], d['setup']['unique_surfaces'], d['array']['shape'], d['accel']['bytes'], d['accel']['nodes_without_octree'])")"
    [ "$(json "$T/hf.json" "d['setup']['unique_surfaces'] >= 100000 and d['node_ram'] == 131072 and d['frame_complete']")" = True ] ||
      why="stats: $(json "$T/hf.json" "d['setup']")"
  fi
  [ -s "$T/hf.png" ] || why="$why; no picture"
  [ -z "$why" ] && pass hundred_thousand || fail hundred_thousand "${why#; }"
}

memory_limit_array() {
  local why="" need rc
  $GT render "$T/hf.nff" -o "$T/m.png" --size 16x16 --quiet --node-ram 98304 2>"$T/err"
  rc=$?
  if [ $rc -ne 3 ] || ! grep -q "^gridtrace: node [0-9]* (x=[0-9]* y=[0-9]* z=0) needs [0-9]* bytes of memory for its share of the scene ([0-9]* surfaces) and image, but --node-ram is 98304 bytes" "$T/err" || [ -e "$T/m.png" ]; then
    fail memory_limit_array "exit $rc: $(head -c 300 "$T/err")"
    return
  fi
  echo "  $(cat "$T/err")"
  need=$(sed -n 's/.*needs \([0-9]*\) bytes.*/\1/p' "$T/err")
  $GT render "$T/hf.nff" -o "$T/m.png" --size 16x16 --quiet --node-ram "$need" 2>"$T/err2" ||
    why="with --node-ram $need: exit $? $(head -c 300 "$T/err2")"
  [ -s "$T/m.png" ] || why="$why; no picture with $need bytes"
  $GT render "$T/hf.nff" -o "$T/m2.png" --size 16x16 --quiet --node-ram $((need - 8)) 2>/dev/null
  rc=$?
  [ $rc -eq 3 ] && [ ! -e "$T/m2.png" ] || why="$why; with $((need - 8)) bytes: exit $rc"
  [ -z "$why" ] && pass memory_limit_array || fail memory_limit_array "${why#; }"
}

# the generator is deterministic
generator_deterministic() {
  "$PY" scenes/gen_heightfield.py 5000 "$T/a.nff" && "$PY" scenes/gen_heightfield.py 5000 "$T/b.nff" &&
    cmp -s "$T/a.nff" "$T/b.nff" && [ "$(grep -c '^p 3' "$T/a.nff")" = 5000 ] &&
    pass generator_deterministic || fail generator_deterministic "two runs differ or wrong count"
}

hundred_thousand
memory_limit_array
generator_deterministic
