#!/usr/bin/env bash
# bench/sampling/convergence.sh [SCENE SIZE NAME] - Cook's convergence
# measurement (docs/sampling.md): the RMS error, in 8-bit levels, of
# 1, 4, 16, 64 and 256 samples per pixel, jittered, on a regular grid and
# uniformly random (box filter), against a 1,024-sample jittered reference
# of the same scene, all rendered on the simulated 10x10 array. Writes
# bench/results/convergence-NAME.csv and docs/images/convergence-NAME.png.
# Defaults: scenes/demo.nff at 64x64 (NAME demo). Without arguments it
# does both the demo and Cook's comb (scenes/comb.nff, its own 80x64).
# The pictures are deterministic (counter-based random numbers), so the
# numbers are the same on every machine; only the time taken varies.
set -eu
cd "$(dirname "$0")/../.."
make -s all build/plot-convergence >/dev/null
GT=build/gridtrace
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

run() { # scene size name
  local scene=$1 size=$2 name=$3
  local csv=bench/results/convergence-$name.csv
  local opts=(--quiet --array 10x10 --threads 2)
  [ "$size" = - ] || opts+=(--size "$size")
  echo "convergence $name: reference, 1024 jittered samples per pixel" >&2
  $GT render "$scene" -o "$T/ref.png" "${opts[@]}" --samples 1024
  echo "sampler,samples,rms" >"$csv"
  for sampler in jittered regular random; do
    for n in 1 4 16 64 256; do
      $GT render "$scene" -o "$T/$sampler-$n.png" "${opts[@]}" --samples $n --sampler $sampler
      echo "$sampler,$n,$(python3 bench/sampling/pngs.py rms "$T/$sampler-$n.png" "$T/ref.png")" \
        >>"$csv"
    done
  done
  cat "$csv" >&2
  build/plot-convergence "$csv" "docs/images/convergence-$name.png" \
    "Convergence on the 10x10 array: $name against 1,024 jittered samples"
  # the claim docs/sampling.md makes: 16 jittered beat 16 random
  python3 - "$csv" <<'PY'
import csv, sys
r = {(row['sampler'], int(row['samples'])): float(row['rms']) for row in csv.DictReader(open(sys.argv[1]))}
print("16 jittered %.3f vs 16 random %.3f: %s" % (r['jittered', 16], r['random', 16],
      "jittered better" if r['jittered', 16] < r['random', 16] else "JITTERED NOT BETTER"), file=sys.stderr)
PY
}

if [ $# -ge 3 ]; then
  run "$1" "$2" "$3"
else
  run scenes/demo.nff 64x64 demo
  run scenes/comb.nff - comb
fi
