#!/usr/bin/env bash
# Resource exhaustion is an error, never a crash or a hang
# (docs/robustness.md): a node that hangs, so that the mailboxes into it
# fill and cannot drain; a node process that stops mid-frame, so that its
# host line goes silent; a node whose arena is exhausted during set-up.
# Each ends with a non-zero exit, a message naming the node, and no image.
# (The arena of the 68000 image under QEMU: test_qemu.sh; of the whole
# array at exactly the bytes needed: test_bigscene.sh.)
. "$(dirname "$0")/../tools/testlib.sh"
STOPPED=
cleanup() {
  [ -n "$STOPPED" ] && kill -CONT $STOPPED 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT

# expect NAME RC PATTERN OUT: the last command's exit status was RC, its
# stderr ($T/err) matches PATTERN, and OUT was not written
expect() {
  local name=$1 want=$2 pat=$3 out=$4 rc=$5
  if [ "$rc" -eq "$want" ] && grep -Eq "$pat" "$T/err" && [ ! -e "$out" ]; then
    pass "$name"
    echo "  $(head -1 "$T/err")"
  else
    fail "$name" "exit $rc (want $want), image $([ -e "$out" ] && echo written || echo absent): $(head -c 300 "$T/err")"
  fi
}

# --- a hung node mid-frame: the mailboxes into it fill and never drain ---
for sched in round-robin random; do
  extra=()
  [ $sched = random ] && extra=(--schedule random --seed 9)
  timeout 120 $GT render scenes/demo.nff -o "$T/hung.png" --array 10x10 --size 64x64 --quiet \
    --freeze-node 44@400 "${extra[@]}" 2>"$T/err"
  expect "hung_node_$sched" 1 "^gridtrace: node 44 \(x=4 y=4 z=0\) does not answer on its host line and nothing else in the array can move; its mailboxes hold [0-9]+ bytes that cannot drain \(" "$T/hung.png" $?
done
# the mailboxes it names are full: a 4 KB mailbox holds at most 4096 bytes,
# and with the frame running at least one neighbour had filled its own
r=$(sed -n 's/.*(\(.*\)).*/\1/p' "$T/err" | tr ',' '\n' | awk '{ if ($1 > 4096) bad = 1; if ($1 > m) m = $1 } END { print (bad ? "over 4096: " m : (m > 3000 ? "ok" : "no full mailbox: " m)) }')
[ "$r" = ok ] && pass hung_node_full_mailboxes || fail hung_node_full_mailboxes "$r"

# hung before it ever answered: the message still names it
timeout 60 $GT render scenes/demo.nff -o "$T/hung0.png" --array 3x3 --size 16x16 --quiet \
  --freeze-node 4@0 2>"$T/err"
expect hung_node_at_start 1 "^gridtrace: node 4 \(x=1 y=1 z=0\) does not answer" "$T/hung0.png" $?

# the option's own errors
$GT render scenes/demo.nff -o "$T/u.png" --array 3x3 --freeze-node 9@0 2>"$T/err"
expect freeze_node_outside 2 "the array has no node 9" "$T/u.png" $?
$GT render scenes/demo.nff -o "$T/u.png" --freeze-node 4 2>"$T/err"
expect freeze_node_syntax 2 "expected NODE@ROUND" "$T/u.png" $?
$GT render scenes/demo.nff -o "$T/u.png" --freeze-node 1@5 --transport native 2>"$T/err"
expect freeze_node_not_sim 2 "is for --transport sim" "$T/u.png" $?

# --- a node process stops mid-frame (SIGSTOP): its host line goes silent ---
silent_process() {
  $GT render scenes/demo.nff -o "$T/stop.png" --array 4x4 --size 192x192 --quiet \
    --transport native --line-timeout 2 2>"$T/err" &
  local pid=$! node=
  for _ in $(seq 100); do
    node=$(pgrep -P $pid -f gridtrace-node | sort -n | sed -n 6p)
    [ -n "$node" ] && break
    sleep 0.05
  done
  sleep 0.5 # into the frame
  if [ -z "$node" ]; then
    wait $pid
    fail silent_process "no node processes seen"
    return
  fi
  kill -STOP "$node"
  STOPPED=$node
  wait $pid
  local rc=$?
  STOPPED=
  kill -CONT "$node" 2>/dev/null
  expect silent_process 1 "^gridtrace: node 5 \(x=1 y=1 z=0\).* stopped answering on its host line: no acknowledgement for [0-9.]+ s" "$T/stop.png" $rc
  # the render killed its node processes on the way out, the stopped one too
  sleep 0.2
  kill -0 "$node" 2>/dev/null && fail silent_process_cleanup "node process $node still alive" ||
    pass silent_process_cleanup
}
silent_process

# --- the arena exhausted during set-up, on node processes ---
"$PY" scenes/gen_hostile.py tiny "$T/tiny.nff"
$GT render "$T/tiny.nff" -o "$T/tiny.png" --array 10x10 --size 16x16 --quiet --transport native 2>"$T/err"
expect arena_native 3 "^gridtrace: node 45 \(x=5 y=4 z=0\) needs [0-9]+ bytes of memory for its share of the scene \(30[0-9][0-9] surfaces\) and image, but --node-ram is 131072 bytes" "$T/tiny.png" $?
