#!/usr/bin/env bash
# The host's fixed-point build against its double-precision reference
# build (`gridtrace render --reference`: the same algorithm on double,
# GT_REFERENCE=1), side by side in one run: the demo and SPD balls-3 at
# 256x256, on 1x1 and 10x10, one thread, --timing none (the ray tracing
# alone). Best of 7 (GT_BENCH_REPS), the two builds alternating. Writes
# bench/results/fixed-vs-double.md unless GT_BENCH_NO_RESULTS is set.
# Part of `make bench`.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
REF=build/gridtrace-reference
SPD=${GT_SPD_DIR:-../shared/scenes/spd}
OUT=bench/results/fixed-vs-double.md
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for b in "$GT" "$REF"; do
  [ -x "$b" ] || { echo "fixed_vs_double: $b missing (make all)" >&2; exit 1; }
done
balls=$SPD/balls-3.nff
[ -f "$balls" ] || balls=tests/scenes/spd/balls-3.nff

# Repetitions: this machine's wall times vary by 15% or more from one
# render to the next (measured: the same fixed-point render 1.38 to 1.94
# s), so each build is run REPS times, the two alternating, and the best
# of each is kept.
REPS=${GT_BENCH_REPS:-7}

# seconds of one render
once() {
  local b=$1; shift
  local t0 t1
  t0=$(date +%s.%N)
  "$b" render "$@" -o "$T/x.png" --quiet || return 1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}

# "fixed double": the best of REPS renders of each, alternating
best_pair() {
  local bf="" br="" t
  for i in $(seq "$REPS"); do
    t=$(once "$GT" "$@") || return 1
    bf=$(awk -v c="$bf" -v d="$t" 'BEGIN { if (c == "" || d < c) c = d; print c }')
    t=$(once "$REF" "$@") || return 1
    br=$(awk -v c="$br" -v d="$t" 'BEGIN { if (c == "" || d < c) c = d; print c }')
  done
  echo "$bf $br"
}

rows=""
echo "== the host's fixed point against its double-precision reference (256x256, 1 thread) =="
for s in scenes/demo.nff "$balls"; do
  for a in 1x1 10x10; do
    args=("$s" --size 256x256 --array "$a" --node-ram 16777216 --timing none --threads 1)
    fr=$(best_pair "${args[@]}") || exit 1
    f=${fr% *} r=${fr#* }
    ratio=$(awk -v f="$f" -v r="$r" 'BEGIN { printf "%.2f", f / r }')
    name=$(basename "$s" .nff)
    echo "$name 256x256 on $a: fixed $f s, double $r s, fixed / double $ratio"
    rows="$rows| $name | $a | $f | $r | $ratio |\n"
  done
done
if [ -z "${GT_BENCH_NO_RESULTS:-}" ]; then
  {
    echo "# The host's fixed point against its double-precision reference"
    echo
    echo "\`bash bench/fixed_vs_double.sh\` (part of \`make bench\`), $(date -u +%Y-%m-%d), on this"
    echo "machine ($(nproc) cores), tree $(git describe --always --dirty 2>/dev/null || echo unknown)."
    echo "256x256, depth 5, \`--timing none --threads 1\`, nodes of 16 MB; seconds of wall"
    echo "time, best of $REPS, the two builds alternating render by render. The double build is \`gridtrace-reference\`"
    echo "(GT_REFERENCE=1: the same algorithm with double in place of the fixed-point types)."
    echo
    echo "| scene | array | fixed s | double s | fixed / double |"
    echo "|---|---|---:|---:|---:|"
    printf "%b" "$rows"
  } > "$OUT"
  echo "wrote $OUT"
fi
