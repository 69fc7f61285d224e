#!/usr/bin/env bash
# The host tool over serial lines: `gridtrace array` serves an emulated
# array whose host lines are pseudo-terminals; `gridtrace render
# --transport serial` drives it through them (termios, raw mode). The image
# must be bit-identical to the in-process simulator's, also when the array
# corrupts and drops 1% of the bytes on those lines.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
SERVER=
cleanup() {
  [ -n "$SERVER" ] && kill "$SERVER" 2>/dev/null && wait "$SERVER" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT

# start_array NAME ARGS...: serve, wait for the pty list; PORTS=p0,p1,...
start_array() {
  local name=$1
  shift
  : >"$T/$name.ptys" # exists before the server writes it: no race with wc below
  $GT array "$@" >"$T/$name.ptys" 2>"$T/$name.err" &
  SERVER=$!
  local n
  n=$(($(echo "$2" | tr 'x' '*')))
  for _ in $(seq 100); do
    [ "$(wc -l <"$T/$name.ptys")" -ge "$n" ] && break
    sleep 0.05
  done
  PORTS=$(paste -sd, "$T/$name.ptys")
}
stop_array() {
  kill "$SERVER" 2>/dev/null
  wait "$SERVER" 2>/dev/null
  SERVER=
}

$GT render scenes/demo.nff -o "$T/sim.png" --array 2x2 --size 48x48 --quiet

serial_identical() {
  start_array clean --array 2x2 --transport pty
  if $GT render scenes/demo.nff -o "$T/ser.png" --array 2x2 --size 48x48 --quiet \
    --transport serial --port "$PORTS" --baud 115200 --stats "$T/ser.json" 2>"$T/err" &&
    out=$($DIFF "$T/sim.png" "$T/ser.png" 2>&1) &&
    grep -q '"retransmissions": 0' "$T/ser.json"; then
    pass serial_identical
  else
    fail serial_identical "$(head -c 300 "$T/err") ${out:-}"
  fi
  stop_array
}

serial_faults() {
  start_array faults --array 2x2 --transport pty --fault-rate 0.01 --seed 11
  if $GT render scenes/demo.nff -o "$T/fault.png" --array 2x2 --size 48x48 --quiet \
    --transport serial --port "$PORTS" --stats "$T/fault.json" 2>"$T/err" &&
    out=$($DIFF "$T/sim.png" "$T/fault.png" 2>&1); then
    local rt
    rt=$(grep -o '"retransmissions": [0-9]*' "$T/fault.json" | grep -o '[0-9]*$')
    # faults were injected, so the host must have had to send again
    if [ "${rt:-0}" -gt 0 ]; then
      pass "serial_faults (retransmissions $rt)"
    else
      fail serial_faults "no retransmission at 1% faults: the faults did not happen"
    fi
  else
    fail serial_faults "$(head -c 300 "$T/err") ${out:-}"
  fi
  stop_array
  grep -q "corrupted" "$T/faults.err" || fail serial_faults_report "no fault summary"
}

serial_qemu() {
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k/gridtrace-node.elf ]; then
    fail serial_qemu "needs qemu-m68k-static and build/m68k/gridtrace-node.elf (make firmware)"
    return
  fi
  start_array qemu --array 2x2 --transport pty --qemu
  if $GT render scenes/demo.nff -o "$T/q.png" --array 2x2 --size 48x48 --quiet \
    --transport serial --port "$PORTS" 2>"$T/err" &&
    out=$($DIFF "$T/sim.png" "$T/q.png" 2>&1); then
    pass serial_qemu
  else
    fail serial_qemu "$(head -c 300 "$T/err") ${out:-}"
  fi
  $GT nodes --port "$PORTS" >"$T/nodes.txt" 2>&1
  if [ "$(grep -c '68000' "$T/nodes.txt")" -eq 4 ] && grep -q -- '-x,+y' "$T/nodes.txt"; then
    pass nodes_qemu
  else
    fail nodes_qemu "$(head -c 400 "$T/nodes.txt")"
  fi
  stop_array
}

nodes_listing() {
  start_array list --array 2x2 --transport pty
  $GT nodes --port "$PORTS" >"$T/n.txt" 2>&1
  local rc=$?
  # node 0 sits at x=0,y=0: its links are +x and +y; node 3 has -x and -y
  if [ $rc -eq 0 ] && [ "$(grep -c ' host ' "$T/n.txt")" -eq 4 ] &&
    sed -n 2p "$T/n.txt" | grep -q '+x,+y' && sed -n 5p "$T/n.txt" | grep -q -- '-x,-y'; then
    pass nodes_listing
  else
    fail nodes_listing "rc=$rc $(head -c 400 "$T/n.txt")"
  fi
  stop_array
  # a served port and a silent one (a pseudo-terminal nobody answers on):
  # the served one is listed, the silent one says so, and the status is 1
  start_array one --array 1x1 --transport pty
  local p0=$PORTS
  "$PY" -c 'import os, sys, time
m, s = os.openpty()
print(os.ttyname(s), flush=True)
time.sleep(10)' >"$T/silent.pty" &
  local holder=$!
  for _ in $(seq 100); do [ -s "$T/silent.pty" ] && break; sleep 0.02; done
  local silent
  silent=$(cat "$T/silent.pty")
  $GT nodes --port "$p0,$silent" --timeout 1 >"$T/n1.txt" 2>&1
  rc=$?
  kill $holder 2>/dev/null
  wait $holder 2>/dev/null
  if [ $rc -eq 1 ] && sed -n 2p "$T/n1.txt" | grep -q ' host ' &&
    sed -n 3p "$T/n1.txt" | grep -q "$silent *no answer within 1.0 s"; then
    pass nodes_one_silent
  else
    fail nodes_one_silent "rc=$rc $(cat "$T/n1.txt")"
  fi
  stop_array
}

serial_errors() {
  local bad=""
  rm -f "$T/e.png"
  $GT render scenes/demo.nff -o "$T/e.png" --array 2x2 --transport serial --port /dev/null,/x,/y \
    --quiet 2>"$T/e1"
  [ $? -eq 2 ] && grep -q "3 ports, but the array has 4 nodes" "$T/e1" || bad="$bad count($(cat "$T/e1"))"
  # a --port that names no serial port is invalid input (2): nothing there,
  # a directory, not a terminal
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --transport serial --port /nonexistent/tty \
    --quiet 2>"$T/e2"
  [ $? -eq 2 ] && grep -q "^gridtrace: --port /nonexistent/tty: cannot open: No such file" "$T/e2" ||
    bad="$bad missing($(cat "$T/e2"))"
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --transport serial --port /dev/null \
    --quiet 2>"$T/e3"
  [ $? -eq 2 ] && grep -q "^gridtrace: --port /dev/null: not a serial port" "$T/e3" ||
    bad="$bad notatty($(cat "$T/e3"))"
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --transport serial --port "$T" \
    --quiet 2>"$T/e3d"
  [ $? -eq 2 ] && grep -q "^gridtrace: --port $T: cannot open: Is a directory" "$T/e3d" ||
    bad="$bad directory($(cat "$T/e3d"))"
  $GT nodes --port /nonexistent/tty 2>"$T/e3n"
  [ $? -eq 2 ] && grep -q "^gridtrace nodes: --port /nonexistent/tty: cannot open" "$T/e3n" ||
    bad="$bad nodes-missing($(cat "$T/e3n"))"
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --transport serial --port /dev/null \
    --baud 12345 --quiet 2>"$T/e4"
  [ $? -eq 2 ] && grep -q "baud '12345'" "$T/e4" || bad="$bad baud($(cat "$T/e4"))"
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --transport serial --quiet 2>"$T/e5"
  [ $? -eq 2 ] && grep -q "needs --port" "$T/e5" || bad="$bad noport"
  $GT render scenes/demo.nff -o "$T/e.png" --array 1x1 --port /dev/null --quiet 2>"$T/e6"
  [ $? -eq 2 ] && grep -q "port is for --transport serial" "$T/e6" || bad="$bad portsim"
  $GT array --array 2x2 2>"$T/e7"
  [ $? -eq 2 ] && grep -q "needs --transport pty" "$T/e7" || bad="$bad arraytransport"
  $GT array --array 2x2 --transport pty --fault-rate 2 2>"$T/e8"
  [ $? -eq 2 ] && grep -q "fault-rate '2'" "$T/e8" || bad="$bad faultrate"
  [ -e "$T/e.png" ] && bad="$bad partial-output"
  [ -z "$bad" ] && pass serial_errors || fail serial_errors "$bad"
}

# A port that is there but that the system will not give (here: no file
# descriptor left for it) is a failure, status 1, naming the port; the
# same for `gridtrace nodes`. 36 spellings of /dev/ptmx are 36 distinct
# ports, each opening a new pseudo-terminal, more than 32 descriptors hold.
serial_port_unavailable() {
  local bad="" ports="" i
  for i in $(seq 1 36); do ports="$ports,/dev/$(printf '%*s' "$i" '' | tr ' ' /)ptmx"; done
  ports=${ports#,}
  rm -f "$T/u.png"
  (
    ulimit -n 32
    $GT render scenes/demo.nff -o "$T/u.png" --array 6x6 --size 36x36 --transport serial \
      --port "$ports" --quiet 2>"$T/u1"
  )
  [ $? -eq 1 ] && grep -q "^gridtrace: --port /dev//*ptmx: cannot open: Too many open files" "$T/u1" ||
    bad="$bad render($(head -c 300 "$T/u1"))"
  (
    ulimit -n 32
    $GT nodes --port "$ports" >/dev/null 2>"$T/u2"
  )
  [ $? -eq 1 ] && grep -q "^gridtrace nodes: --port /dev//*ptmx: cannot open: Too many open files" \
    "$T/u2" || bad="$bad nodes($(head -c 300 "$T/u2"))"
  [ -e "$T/u.png" ] && bad="$bad partial-output"
  [ -z "$bad" ] && pass serial_port_unavailable || fail serial_port_unavailable "$bad"
}

# The array goes away in the middle of a render: the host names the line,
# exits non-zero and leaves no image.
serial_server_dies() {
  start_array dies --array 2x2 --transport pty
  rm -f "$T/d.png"
  $GT render scenes/demo.nff -o "$T/d.png" --array 2x2 --size 128x128 --quiet \
    --transport serial --port "$PORTS" --line-timeout 3 2>"$T/derr" &
  local r=$!
  sleep 0.3
  stop_array
  wait $r
  local rc=$?
  if [ $rc -ne 0 ] && [ ! -e "$T/d.png" ] && grep -Eq "/dev/pts/[0-9]+" "$T/derr"; then
    pass serial_server_dies
  else
    fail serial_server_dies "rc=$rc $(head -c 300 "$T/derr")"
  fi
}

# Ports in the wrong order, and an array started for another --max-depth:
# the host refuses with status 2 before any set-up, and writes no image.
serial_mismatch() {
  start_array mm --array 2x2 --transport pty
  # the ports in the wrong order: node 0's place needs +x,+y
  local rev
  rev=$(tr ',' '\n' <<<"$PORTS" | tac | paste -sd,)
  $GT render scenes/demo.nff -o "$T/m.png" --array 2x2 --size 32x32 --quiet \
    --transport serial --port "$rev" 2>"$T/merr"
  local rc=$?
  if [ $rc -eq 2 ] && grep -q "check the cabling" "$T/merr" && [ ! -e "$T/m.png" ]; then
    pass serial_mismatch
  else
    fail serial_mismatch "rc=$rc $(head -c 300 "$T/merr")"
  fi
  $GT render scenes/demo.nff -o "$T/m.png" --array 2x2 --size 32x32 --quiet --max-depth 3 \
    --transport serial --port "$PORTS" 2>"$T/merr2"
  rc=$?
  if [ $rc -eq 2 ] && grep -q "max-depth 5" "$T/merr2"; then
    pass serial_depth_mismatch
  else
    fail serial_depth_mismatch "rc=$rc $(head -c 300 "$T/merr2")"
  fi
  stop_array
}

# A node process that stops (SIGSTOP: alive, silent): the host names it
# after --line-timeout, exits 1 and writes no image.
native_node_silent() {
  rm -f "$T/h.png"
  $GT render scenes/demo.nff -o "$T/h.png" --array 2x2 --size 128x128 --quiet \
    --transport native --line-timeout 1 2>"$T/herr" &
  local r=$!
  local node=""
  for _ in $(seq 100); do
    node=$(pgrep -P $r -f "gridtrace-node .* 10$" | head -1)
    [ -n "$node" ] && break
    sleep 0.02
  done
  sleep 0.1
  [ -n "$node" ] && kill -STOP "$node"
  wait $r
  local rc=$?
  [ -n "$node" ] && kill -CONT "$node" 2>/dev/null
  if [ $rc -eq 1 ] && [ ! -e "$T/h.png" ] &&
    grep -q "node 0 (x=0 y=0 z=0): stopped answering on its host line" "$T/herr"; then
    pass native_node_silent
  else
    fail native_node_silent "rc=$rc node=$node $(head -c 300 "$T/herr")"
  fi
}

serial_identical
serial_faults
native_node_silent
serial_qemu
nodes_listing
serial_errors
serial_port_unavailable
serial_server_dies
serial_mismatch
