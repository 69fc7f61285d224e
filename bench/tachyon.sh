#!/usr/bin/env bash
# The nodes against Tachyon (make bench; also on its own): wall seconds of
# the whole command, scene file to image file, for
#   - the 10x10 in-process array (run once: the slow one),
#   - the same nodes as one 1x1 node (best of REPEAT, default 3),
#   - Tachyon with one thread (Debian's tachyon-bin-nox, from make
#     deps-bench; best of REPEAT),
# on the scenes of issue 13 at 256x256, depth 5, with the ratios and the
# 10x10 array's blocked tries; then the 1x1 node against Tachyon on three
# big SPD scenes at 513x513. Node memory is large enough that every octree
# is built as deep as it goes (4 MB per 10x10 node, 256 MB for one node).
# Wall times on a shared machine are noisy: compare the ratios.
# Results in bench/results/tachyon.md.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
SPD=${GT_SPD_DIR:-../shared/scenes/spd}
REPEAT=${REPEAT:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
now() { date +%s.%N; }

# wall seconds of one run of "$@" (its output to $T/out); "fail" if it fails
wall() {
  local t0
  t0=$(now)
  if "$@" >"$T/out" 2>&1; then
    awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'
  else
    echo fail
  fi
}
# the best of REPEAT runs
best() {
  local b=fail t
  for _ in $(seq 1 "$REPEAT"); do
    t=$(wall "$@")
    [ "$t" = fail ] && break
    if [ "$b" = fail ] || awk -v a="$t" -v b="$b" 'BEGIN { exit !(a < b) }'; then b=$t; fi
  done
  echo "$b"
}
ratio() {
  awk -v a="$1" -v b="$2" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.1fx", a / b; else printf "-" }'
}
# --timing none: the wall time of the array itself (--stats alone would
# turn the 68000 clock on, about twice the work: docs/timing.md)
node() { # scene size array ram [stats]
  $GT render "$1" -o "$T/g.png" --size "$2" --array "$3" --node-ram "$4" --max-depth 5 --quiet \
    --timing none ${5:+--stats "$5"}
}
tachyon_run() { # scene W H
  tachyon "$1" -numthreads 1 -raydepth 5 -res "$2" "$3" -o "$T/t.tga"
}
# Tachyon's NFF reader takes no comment lines (it stops at the first and
# renders an empty scene): it gets the scene without them
tachyon_scene() {
  sed '/^[[:space:]]*#/d' "$1" >"$T/t.nff"
  echo "$T/t.nff"
}
scene_path() {
  case $1 in
  demo) echo scenes/demo.nff ;;
  *) echo "$SPD/$1.nff" ;;
  esac
}

HAVE_TACHYON=1
if ! command -v tachyon >/dev/null; then
  HAVE_TACHYON=0
  echo "(tachyon not installed: make deps-bench installs Debian's tachyon-bin-nox)"
fi

echo "== the nodes against Tachyon (1 thread): wall s, 256x256, depth 5; 10x10 once, 1x1 and Tachyon best of $REPEAT =="
printf "%-10s %9s %9s %9s %10s %12s %16s\n" scene 10x10 1x1 Tachyon 10x10/1x1 1x1/Tachyon "blocked (10x10)"
for s in balls-3 rings-2 mount-6 teapot-6 demo; do
  f=$(scene_path $s)
  if [ ! -f "$f" ]; then
    echo "$s: $f not found (GT_SPD_DIR names the SPD scenes)"
    continue
  fi
  big=$(wall node "$f" 256x256 10x10 4194304 "$T/s.json")
  blocked=-
  [ "$big" != fail ] && blocked=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['blocked_tries'])" "$T/s.json")
  one=$(best node "$f" 256x256 1x1 268435456)
  tach=-
  [ $HAVE_TACHYON = 1 ] && tach=$(best tachyon_run "$(tachyon_scene "$f")" 256 256)
  printf "%-10s %9s %9s %9s %10s %12s %16s\n" "$s" "$big" "$one" "$tach" "$(ratio "$big" "$one")" \
    "$(ratio "$one" "$tach")" "$blocked"
done

echo "== one node against Tachyon (1 thread): wall s, 513x513, depth 5, best of $REPEAT =="
printf "%-10s %9s %9s %12s\n" scene 1x1 Tachyon 1x1/Tachyon
for s in rings-7 teapot-12 tree-11; do
  f=$(scene_path $s)
  if [ ! -f "$f" ]; then
    echo "$s: $f not found (GT_SPD_DIR names the SPD scenes)"
    continue
  fi
  one=$(best node "$f" 513x513 1x1 268435456)
  tach=-
  [ $HAVE_TACHYON = 1 ] && tach=$(best tachyon_run "$(tachyon_scene "$f")" 513 513)
  printf "%-10s %9s %9s %12s\n" "$s" "$one" "$tach" "$(ratio "$one" "$tach")"
done
