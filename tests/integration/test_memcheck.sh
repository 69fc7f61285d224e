#!/usr/bin/env bash
# The host under Valgrind's memcheck: reading the scene (NFF and OBJ, good
# files and bad ones), mapping it into array space, the in-process array,
# the statistics and the pictures, with no read of memory never written.
#
# AddressSanitizer (make test SAN=1) finds bad addresses and leaks but not
# uninitialised values, and a heap that happens to hand out zeroed memory
# hides them: the OBJ loader's default light had no shape, which read as a
# point light only while malloc returned zeroed bytes. memcheck sees the
# read itself, whatever the bytes are. Not under SAN=1: memcheck cannot run
# a sanitized program (the sanitized pass has its own checks instead).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

[ "${SAN:-0}" = 1 ] && exit 0

# memcheck NAME EXPECTED-EXIT ARGS...: gridtrace ARGS under memcheck must
# exit EXPECTED-EXIT and report no error (exit 99 is memcheck's); a
# failure is added to memcheck_bad, which each check below starts empty
memcheck() {
  local name=$1 want=$2
  shift 2
  rm -rf "$T/vg" && mkdir "$T/vg"
  # --trace-children: node processes (--transport native) are checked too,
  # each into its own log
  valgrind -q --trace-children=yes --error-exitcode=99 --leak-check=no --track-origins=yes \
    --log-file="$T/vg/%p.log" "$GT" "$@" >/dev/null 2>"$T/err"
  local rc=$?
  cat "$T"/vg/*.log >"$T/vg.log" 2>/dev/null
  if [ $rc -ne "$want" ] || [ -s "$T/vg.log" ]; then
    memcheck_bad="$memcheck_bad [$name: exit $rc, want $want: $(grep -m1 -E 'uninit|Invalid|Mismatched' "$T/vg.log" || head -c 160 "$T/err") $(grep -m1 -oE '[a-z_0-9]+\.c:[0-9]+' "$T/vg.log")]"
  fi
}

if ! command -v valgrind >/dev/null; then
  fail memcheck "valgrind is not installed (make deps installs it)"
  exit 0
fi

# render_each WANT "OPTIONS" FILE...: each file rendered at 16x16 under
# memcheck with OPTIONS, exiting WANT; counts the runs in n
render_each() {
  local want=$1 opts=$2 f
  shift 2
  for f in "$@"; do
    # shellcheck disable=SC2086
    memcheck "$f $opts" "$want" render "$f" -o "$T/r.png" --size 16x16 --quiet $opts
    n=$((n + 1))
  done
}

# OBJ: the loader's camera and light, with and without a view, and the
# bad files' error paths
memcheck_bad=
n=0
render_each 0 "--array 2x2" tests/obj_good/*.obj
render_each 0 "--array 2x2 --view 3,2.5,4:0,0,0" tests/obj_good/*.obj
render_each 2 "" tests/obj_bad/*.obj
[ -z "$memcheck_bad" ] && [ $n -ge 20 ] && pass "memcheck_obj ($n runs)" ||
  fail memcheck_obj "$memcheck_bad"

# NFF: every feature scene, and the bad files' error paths
memcheck_bad=
n=0
render_each 0 "--array 2x2 --node-ram 1000000" scenes/*.nff tests/nff_good/*.nff
render_each 2 "" tests/nff_bad/*.nff
[ -z "$memcheck_bad" ] && [ $n -ge 30 ] && pass "memcheck_nff ($n runs)" ||
  fail memcheck_nff "$memcheck_bad"

# the outputs: statistics, heatmaps and timeline, square and cubic,
# distributed sampling, a random schedule on two threads, node processes
# (the host and each gridtrace-node), the paper's counts
memcheck_bad=
memcheck stats_3x3 0 render scenes/demo.nff -o "$T/d.png" --size 16x16 --array 3x3 \
  --stats "$T/d.json" --heatmap "$T/h.png" --timeline "$T/t.png" --quiet
memcheck stats_2x2x2 0 render scenes/demo.nff -o "$T/d.png" --size 16x16 --array 2x2x2 \
  --stats "$T/d.json" --heatmap "$T/h.png" --heatmap-of busy --quiet
memcheck samples 0 render scenes/penumbra.nff -o "$T/d.png" --size 16x16 --array 2x2 \
  --samples 4 --filter mitchell --aperture 2 --quiet
memcheck random_threads 0 render scenes/demo.nff -o "$T/d.png" --size 16x16 --array 2x2 \
  --schedule random --seed 3 --threads 2 --quiet
memcheck native 0 render scenes/demo.nff -o "$T/d.png" --size 16x16 --array 2x2 \
  --transport native --stats "$T/d.json" --quiet
memcheck analyze 0 analyze --topology square --scene scenes/demo.nff --n 1,4,9 --rays 16x16
[ -z "$memcheck_bad" ] && pass memcheck_outputs || fail memcheck_outputs "$memcheck_bad"
