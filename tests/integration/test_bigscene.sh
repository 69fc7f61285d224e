#!/usr/bin/env bash
# The 100,000-triangle height field (scenes/gen_heightfield.py) on the
# default 10x10 array of 128 KB nodes: it does not fit, and fails only with
# the exit-3 message naming the node that needs the most and the bytes it
# needs; with exactly that much memory per node it renders, with 8 bytes
# less it fails again (the memory-limit error path on a whole array).
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
cd "$(dirname "$0")/../.."
GT=build/gridtrace
PY=${PYTHON:-python3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; }

hundred_thousand() {
  local why="" need rc n
  "$PY" scenes/gen_heightfield.py 100000 "$T/hf.nff"
  n=$(grep -c '^p 3' "$T/hf.nff")
  [ "$n" -ge 100000 ] || why="generator wrote $n triangles"
  $GT render "$T/hf.nff" -o "$T/hf.png" --size 16x16 --quiet 2>"$T/err"
  rc=$?
  if [ $rc -ne 3 ] || ! grep -q "^gridtrace: node [0-9]* (x=[0-9]* y=[0-9]* z=0) needs [0-9]* bytes of memory for its share of the scene ([0-9]* surfaces) and image, but --node-ram is 131072 bytes" "$T/err" || [ -e "$T/hf.png" ]; then
    fail hundred_thousand "$why; exit $rc: $(head -c 300 "$T/err")"
    return
  fi
  echo "  $(cat "$T/err")"
  need=$(sed -n 's/.*needs \([0-9]*\) bytes.*/\1/p' "$T/err")
  $GT render "$T/hf.nff" -o "$T/hf.png" --size 16x16 --quiet --node-ram "$need" 2>"$T/err2" ||
    why="$why; with --node-ram $need: exit $? $(head -c 300 "$T/err2")"
  [ -s "$T/hf.png" ] || why="$why; no picture with $need bytes"
  $GT render "$T/hf.nff" -o "$T/hf2.png" --size 16x16 --quiet --node-ram $((need - 8)) 2>/dev/null
  rc=$?
  [ $rc -eq 3 ] && [ ! -e "$T/hf2.png" ] || why="$why; with $((need - 8)) bytes: exit $rc"
  [ -z "$why" ] && pass hundred_thousand || fail hundred_thousand "${why#; }"
}

# the generator is deterministic
generator_deterministic() {
  "$PY" scenes/gen_heightfield.py 5000 "$T/a.nff" && "$PY" scenes/gen_heightfield.py 5000 "$T/b.nff" &&
    cmp -s "$T/a.nff" "$T/b.nff" && [ "$(grep -c '^p 3' "$T/a.nff")" = 5000 ] &&
    pass generator_deterministic || fail generator_deterministic "two runs differ or wrong count"
}

hundred_thousand
generator_deterministic
