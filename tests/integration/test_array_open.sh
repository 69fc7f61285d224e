#!/usr/bin/env bash
# Opening an array fails in three ways, each with its exit status
# (host/gt_errors.h, docs/architecture.md "Errors and exit statuses"):
# a configuration no backend can build is invalid input (2), a system
# call that fails (pipes, fork, exec) is a failure (1), and memory this
# machine cannot give is out of memory (3). Each names the problem on
# stderr and leaves no image behind.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

# expect NAME RC WANT PATTERN: exit status RC was WANT, stderr ($T/err)
# matches PATTERN, and $T/out.png was not written
expect() {
  local name=$1 rc=$2 want=$3 pat=$4
  if [ "$rc" -eq "$want" ] && grep -Eq "$pat" "$T/err" && [ ! -e "$T/out.png" ]; then
    pass "$name"
    echo "  $(head -1 "$T/err")"
  else
    fail "$name" "exit $rc (want $want), image $([ -e "$T/out.png" ] && echo written || echo absent): $(head -c 300 "$T/err")"
  fi
  rm -f "$T/out.png"
}

render() {
  $GT render scenes/demo.nff -o "$T/out.png" --size 16x16 --quiet "$@" 2>"$T/err"
}

# --- invalid configurations: 2 ---
render --node-ram 50000
expect open_invalid_node_ram $? 2 "^gridtrace: --node-ram 50000: must exceed the 50176-byte firmware image reserve"
render --mailbox 256 --max-depth 15
expect open_invalid_mailbox $? 2 "^gridtrace: --mailbox 256: too small for the [0-9]+ packet classes of --max-depth 15"
render --transport native --array 2x2 --node-ram 200000
expect open_invalid_native_ram $? 2 "^gridtrace: --node-ram 200000: node processes have 131072 bytes at most"

# --- system failures: 1 ---
# A node program that cannot be executed: a copy of the tool finds its
# node program next to itself (/proc/self/exe), here without execute
# permission. The backplane learns of the failed exec before the render
# starts, not from a node that stops later.
mkdir "$T/bin"
cp "$GT" "$T/bin/gridtrace"
cp "$B/gridtrace-node" "$T/bin/gridtrace-node"
chmod a-x "$T/bin/gridtrace-node"
GT="$T/bin/gridtrace" render --transport native --array 2x2
expect open_exec_fails $? 1 "^gridtrace: cannot run the node program $T/bin/gridtrace-node: Permission denied"
# the array server opens the same backplane
timeout 20 "$T/bin/gridtrace" array --array 2x2 --transport pty >"$T/ports" 2>"$T/err"
expect open_exec_fails_array $? 1 "^gridtrace array: cannot run the node program .*: Permission denied"
[ -s "$T/ports" ] && fail open_exec_fails_array_ports "served ports: $(head -1 "$T/ports")" ||
  pass open_exec_fails_array_ports

# Too few file descriptors for the pipes of 100 node processes.
(
  ulimit -n 32
  render --transport native --array 10x10
)
expect open_pipes_fail $? 1 "^gridtrace: cannot create pipes: Too many open files"

# --- out of memory: 3 ---
# 100 in-process nodes of 20 MB each in an address space of 1 GB; the
# default nodes fit in the same space, so the arenas are what did not.
# (Not under the sanitizers: AddressSanitizer needs terabytes of address
# space for its shadow memory and cannot run with a limit.)
if [ "${SAN:-0}" != 1 ]; then
  (
    ulimit -v 1000000
    render --array 10x10 --node-ram 20000000
  )
  expect open_out_of_memory $? 3 "^gridtrace: out of memory creating 100 nodes of 19949824 bytes of arena each"
  (
    ulimit -v 1000000
    render --array 10x10
  )
  rc=$?
  [ $rc -eq 0 ] && [ -e "$T/out.png" ] && pass open_memory_default_fits ||
    fail open_memory_default_fits "exit $rc: $(head -c 300 "$T/err")"
fi
