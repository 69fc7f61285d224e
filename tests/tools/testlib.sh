# tests/tools/testlib.sh - what every integration script starts with.
# Source it first thing: `. "$(dirname "$0")/../tools/testlib.sh"`.
#
# It moves to the top of the tree, names the tools, makes a scratch
# directory $T that is removed on exit (a script that needs more cleanup
# sets its own EXIT trap and removes $T there), and defines the reporting
# that tests/run.sh counts: one "PASS name" or "FAIL name: why" line per
# check.
cd "$(dirname "${BASH_SOURCE[0]}")/../.." || exit 1
# GT_BUILD: the build tree under test (build/san for make test SAN=1)
B=${GT_BUILD:-build}
GT=${GT:-$B/gridtrace}
DIFF=$B/pngdiff
PY=${PYTHON:-python3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; }
# md5 FILE: the file's MD5, in hex
md5() { md5sum <"$1" | cut -d' ' -f1; }
# render_md5 SCENE NAME [OPTIONS...]: render SCENE at the script's ${W}x$H
# into $T/NAME.png (its messages in $T/err) and print the picture's MD5;
# nothing, and a failing status, if the render fails
render_md5() {
  local s=$1 out=$T/$2.png
  shift 2
  $GT render "$s" -o "$out" --size "${W}x$H" --quiet "$@" 2>"$T/err" && md5 "$out"
}
# transports_check NAME "SCENES" [OPTIONS...]: each scene rendered at 2x2
# 24x16 with OPTIONS in-process, by native node processes and by the 68000
# image under qemu must give one picture; pass NAME, or fail it naming
# each transport and scene that differed (a missing qemu or image fails)
transports_check() {
  local name=$1 scenes=$2 s ref got bad=
  shift 2
  for s in $scenes; do
    ref=$(render_md5 "$s" t_sim --array 2x2 --size 24x16 "$@") || ref=failed
    got=$(render_md5 "$s" t_nat --array 2x2 --size 24x16 "$@" --transport native) ||
      got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad native-$(basename "$s")($got)"
    if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k/gridtrace-node.elf ]; then
      bad="$bad qemu-m68k-static-or-the-68000-image-missing"
      continue
    fi
    got=$(render_md5 "$s" t_68k --array 2x2 --size 24x16 "$@" --transport qemu) ||
      got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] || bad="$bad qemu-$(basename "$s")($got)"
  done
  [ -z "$bad" ] && pass "$name" || fail "$name" "$bad"
}
# schedules_check NAME "SCENES" [OPTIONS...]: each scene with OPTIONS on one
# thread in rounds must give the picture of two threads, of a random
# schedule and of both; pass NAME, or fail it naming what differed
schedules_check() {
  local name=$1 scenes=$2 s ref got bad= opts
  shift 2
  for s in $scenes; do
    ref=$(render_md5 "$s" st_rr --threads 1 "$@") || ref=failed
    for opts in "--threads 2" "--schedule random --seed 3" "--schedule random --seed 8 --threads 2"; do
      # shellcheck disable=SC2086
      got=$(render_md5 "$s" st_x "$@" $opts) || got=failed
      [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename "$s")[$opts]"
    done
  done
  [ -z "$bad" ] && pass "$name" || fail "$name" "$bad"
}
# json FILE EXPR: print the Python expression EXPR over the JSON in FILE (as d)
json() { "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }
