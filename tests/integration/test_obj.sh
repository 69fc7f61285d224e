#!/usr/bin/env bash
# Wavefront OBJ scenes through `gridtrace render`.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

obj_identical_shapes() {
  local bad=""
  for a in 1x1 3x3 2x2x2; do
    $GT render tests/obj_good/cube.obj -o "$T/c_$a.png" --array "$a" --size 48x48 --quiet \
      --view 3,2.5,4:0,0,0 2>"$T/err" || bad="$bad $a($(head -c 200 "$T/err"))"
  done
  for a in 3x3 2x2x2; do
    out=$($DIFF "$T/c_1x1.png" "$T/c_$a.png" 2>&1) || bad="$bad $a:$out"
  done
  [ -z "$bad" ] && pass obj_identical_shapes || fail obj_identical_shapes "$bad"
}

obj_bad_files() {
  local n=0 bad=""
  for f in tests/obj_bad/*.obj; do
    n=$((n + 1))
    file=$(sed -n 's/^# expect-file: *//p' "$f" | head -1)
    line=$(sed -n 's/^# expect-line: *\([0-9]*\).*/\1/p' "$f" | head -1)
    where="$(dirname "$f")/$file"
    rm -f "$T/bad.png"
    $GT render "$f" -o "$T/bad.png" --size 16x16 --quiet 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || ! grep -qF "gridtrace: $where:$line: " "$T/err" || [ -e "$T/bad.png" ]; then
      bad="$bad $f(exit $rc: $(head -c 160 "$T/err"))"
    fi
  done
  [ -z "$bad" ] && [ $n -ge 15 ] && pass "obj_bad_files ($n files)" || fail obj_bad_files "$bad"
}

obj_view_args() {
  local bad=""
  for args in "--view 1,2:0,0,0" "--view 1,2,3" "--fov 0" "--fov 180" "--up 0,nan,0"; do
    # shellcheck disable=SC2086
    $GT render tests/obj_good/cube.obj -o "$T/v.png" $args --quiet 2>/dev/null
    [ $? -eq 2 ] && [ ! -e "$T/v.png" ] || bad="$bad [$args]"
    rm -f "$T/v.png"
  done
  $GT render scenes/demo.nff -o "$T/v.png" --view 1,2,3:0,0,0 --quiet 2>/dev/null
  [ $? -eq 2 ] || bad="$bad [--view with NFF accepted]"
  [ -z "$bad" ] && pass obj_view_args || fail obj_view_args "$bad"
}

obj_identical_shapes
obj_bad_files
obj_view_args
