#!/usr/bin/env bash
# Space tracing inside each node (--accel octree, the default) against
# testing every surface (--accel none): the same pictures bit for bit,
# fewer intersection tests, and a node whose octree does not fit its
# memory falls back to the scan with the same picture.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

TPR="sum(n['intersection_tests'] for n in d['nodes']) / sum(d['rays'][k] for k in ('primary','shadow','reflected','refracted'))"

# identical SCENE ARRAY [extra args]: octree and none give the same image
identical() {
  local scene=$1 a=$2 name
  shift 2
  name=$(basename "$scene" .nff)_$a
  for acc in none octree; do
    if ! $GT render "$scene" -o "$T/${name}_$acc.png" --array "$a" --size 48x48 --accel $acc \
      --quiet --stats "$T/${name}_$acc.json" "$@" >"$T/log" 2>&1; then
      echo "$name --accel $acc failed: $(head -c 300 "$T/log")"
      return
    fi
  done
  out=$($DIFF "$T/${name}_none.png" "$T/${name}_octree.png") || echo "$name differs: $out"
}

octree_identical() {
  local why="" r
  for scene in scenes/demo.nff tests/scenes/spd/*.nff; do
    for a in 1x1 3x3 2x2x2; do
      r=$(identical "$scene" $a --node-ram 4194304)
      [ -n "$r" ] && why="$why; $r"
    done
  done
  r=$(identical scenes/demo.nff 10x10)
  [ -n "$r" ] && why="$why; $r"
  r=$(identical tests/scenes/spd/balls-3.nff 2x2 --reference --node-ram 4194304)
  [ -n "$r" ] && why="$why; reference: $r"
  [ -z "$why" ] && pass octree_identical || fail octree_identical "${why#; }"
}

# The octree cuts the tests per ray (balls-3: 821 surfaces in one node).
octree_fewer_tests() {
  local s=$T/balls-3_1x1 none oct ok
  [ -f "${s}_none.json" ] || {
    fail octree_fewer_tests "no stats from octree_identical"
    return
  }
  none=$(json "${s}_none.json" "$TPR")
  oct=$(json "${s}_octree.json" "$TPR")
  ok=$(json "${s}_octree.json" "d['accel']['mode'] == 'octree' and d['accel']['bytes'] > 0 and d['accel']['cells_visited'] > 0 and d['accel']['nodes_without_octree'] == 0")
  echo "  balls-3 on 1x1: $none tests per ray without the octree, $oct with it"
  if [ "$ok" = True ] && awk -v a="$none" -v b="$oct" 'BEGIN { exit !(b * 10 < a) }'; then
    pass octree_fewer_tests
  else
    fail octree_fewer_tests "tests per ray $none -> $oct (want 10x fewer), accel ok: $ok"
  fi
}

# Little memory for the octree: with exactly the memory the scene needs (the
# exit-3 message's figure) the render succeeds; the octree takes only what
# is left (a shallower tree than with ample memory, or none, which the stats
# report), and the picture does not change.
octree_fallback() {
  local why="" acc need sc=tests/scenes/spd/gears-1.nff r
  $GT render $sc -o "$T/fb.png" --array 1x1 --size 32x32 --node-ram 65536 --quiet 2>"$T/err"
  need=$(sed -n 's/.*needs \([0-9]*\) bytes.*/\1/p' "$T/err")
  if [ -z "$need" ]; then
    fail octree_fallback "no exit-3 message: $(head -c 300 "$T/err")"
    return
  fi
  for acc in octree none; do
    $GT render $sc -o "$T/fb_$acc.png" --array 1x1 --size 32x32 --node-ram "$need" --accel $acc \
      --quiet --stats "$T/fb_$acc.json" >"$T/log" 2>&1 ||
      why="$why; --accel $acc with $need bytes failed: $(head -c 300 "$T/log")"
  done
  $GT render $sc -o "$T/fb_big.png" --array 1x1 --size 32x32 --node-ram 4194304 --quiet \
    --stats "$T/fb_big.json" >"$T/log" 2>&1 || why="$why; ample memory failed: $(cat "$T/log")"
  if [ -z "$why" ]; then
    r=$(json "$T/fb_octree.json" "d['accel']")
    echo "  gears-1 with exactly $need bytes: $r; with 4 MB: $(json "$T/fb_big.json" "d['accel']['bytes']") bytes"
    [ "$(json "$T/fb_octree.json" "d['accel']['nodes_without_octree'] == 1 or d['accel']['bytes'] < json.load(open('$T/fb_big.json'))['accel']['bytes']")" = True ] ||
      why="the octree did not shrink to the memory left: $r"
    out=$($DIFF "$T/fb_octree.png" "$T/fb_none.png") || why="$why; image differs: $out"
    out=$($DIFF "$T/fb_big.png" "$T/fb_none.png") || why="$why; image differs: $out"
  fi
  [ -z "$why" ] && pass octree_fallback || fail octree_fallback "${why#; }"
}

bad_accel() {
  rm -f "$T/b.png"
  $GT render scenes/demo.nff -o "$T/b.png" --accel kd --quiet 2>"$T/err"
  rc=$?
  [ $rc -eq 2 ] && grep -q -- "--accel" "$T/err" && [ ! -e "$T/b.png" ] && pass bad_accel ||
    fail bad_accel "exit $rc: $(cat "$T/err")"
}

octree_identical
octree_fewer_tests
octree_fallback
bad_accel
