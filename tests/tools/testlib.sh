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
# json FILE EXPR: print the Python expression EXPR over the JSON in FILE (as d)
json() { "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }
