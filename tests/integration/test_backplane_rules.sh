#!/usr/bin/env bash
# The backplane of node processes (sim/gt_procs.c) checks every frame a node
# sends against the mailbox rules before passing it on: a node that
# overfills a 4 KB mailbox, releases room no packet held, or sends on a link
# with no neighbour is named, and the render stops with exit 1 and no
# image. The rule breaker is tests/tools/rogue_node.py, installed as the
# node program beside a copy of the tool (which looks for its node program
# next to itself).
. "$(dirname "$0")/../tools/testlib.sh"
mkdir -p "$T/bin"
cp "$GT" "$T/bin/gridtrace"
ln -s "$PWD/tests/tools/rogue_node.py" "$T/bin/gridtrace-node"

rogue() {
  local name=$1 pat=$2
  GT_ROGUE=$name timeout 60 "$T/bin/gridtrace" render scenes/demo.nff -o "$T/$name.png" \
    --array 2x2 --size 16x16 --quiet --transport native 2>"$T/err"
  local rc=$?
  if [ $rc -eq 1 ] && grep -Eq "$pat" "$T/err" && [ ! -e "$T/$name.png" ]; then
    pass "backplane_$name"
    echo "  $(grep -m1 '^gridtrace:' "$T/err")"
  else
    fail "backplane_$name" "exit $rc, want 1 with /$pat/ and no image: $(head -c 300 "$T/err")"
  fi
}
rogue release "node [0-9]+ \(x=[0-9] y=[0-9] z=0\): released room on link [0-5] \(class 0, 20 bytes\) that no packet of node [0-9]+ held"
rogue overfill "node [0-9]+ \(x=[0-9] y=[0-9] z=0\): overfilled the 4 KB mailbox into node [0-9]+ on link [0-5]"
rogue nolink "node [0-9]+ \(x=[0-9] y=[0-9] z=0\): sent a frame on link [0-5], which has no neighbour"
