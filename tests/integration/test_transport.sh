#!/usr/bin/env bash
# Node processes: the same firmware as its own process per node, its links
# and host line framed over stdin/stdout, carried by the backplane. The image
# must be bit-identical to the in-process simulator's.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

native_identical() {
  local bad=""
  for a in 1x1 2x2 3x3 2x2x2; do
    $GT render scenes/demo.nff -o "$T/sim_$a.png" --array "$a" --size 40x40 --quiet \
      --node-ram 262144 || bad="$bad sim-$a"
    $GT render scenes/demo.nff -o "$T/nat_$a.png" --array "$a" --size 40x40 --quiet \
      --transport native --stats "$T/nat_$a.json" 2>"$T/err" ||
      bad="$bad native-$a($(head -c 200 "$T/err"))"
    out=$($DIFF "$T/sim_$a.png" "$T/nat_$a.png" 2>&1) || bad="$bad $a:$out"
  done
  [ -z "$bad" ] && pass native_identical || fail native_identical "$bad"
}

native_focus() {
  python3 scenes/gen_focus.py "$T/focus.nff"
  if $GT render "$T/focus.nff" -o "$T/f_nat.png" --array 4x4 --size 48x48 --quiet \
    --transport native --mailbox 1536 2>"$T/err" &&
    $GT render "$T/focus.nff" -o "$T/f_sim.png" --array 4x4 --size 48x48 --quiet --mailbox 1536 &&
    out=$($DIFF "$T/f_sim.png" "$T/f_nat.png"); then
    pass native_focus
  else
    fail native_focus "$(head -c 300 "$T/err") ${out:-}"
  fi
}

native_limits() {
  rm -f "$T/x.png"
  $GT render scenes/demo.nff -o "$T/x.png" --array 2x2 --size 32x32 --transport native \
    --mailbox 8192 --quiet 2>"$T/err"
  rc=$?
  if [ $rc -eq 2 ] && grep -q "mailbox" "$T/err" && [ ! -e "$T/x.png" ]; then
    pass native_limits
  else
    fail native_limits "exit $rc: $(cat "$T/err")"
  fi
}

native_identical
native_focus
native_limits
