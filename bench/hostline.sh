#!/usr/bin/env bash
# make bench, host lines: bytes and retransmissions on the serial host lines
# of `gridtrace array` (pseudo-terminals), with and without injected faults.
# Numbers, not pass/fail; the bit-identity of these images is tested in
# tests/integration/test_serial.sh.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
T=$(mktemp -d)
SERVER=
trap '[ -n "$SERVER" ] && kill $SERVER 2>/dev/null; rm -rf "$T"' EXIT
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }

serve() { # serve NODES ARGS...
  local n=$1
  shift
  : >"$T/ptys"
  $GT array "$@" >"$T/ptys" 2>"$T/array.err" &
  SERVER=$!
  for _ in $(seq 200); do [ "$(wc -l <"$T/ptys")" -ge "$n" ] && break; sleep 0.05; done
  PORTS=$(paste -sd, "$T/ptys")
}
unserve() { kill $SERVER; wait $SERVER 2>/dev/null; SERVER=; }

run() { # run LABEL SHAPE SIZE NODES [array args]
  local label=$1 shape=$2 size=$3 n=$4
  shift 4
  serve "$n" --array "$shape" --transport pty "$@"
  local t0
  t0=$(now)
  $GT render scenes/demo.nff -o "$T/s.png" --array "$shape" --size "$size" --quiet \
    --transport serial --port "$PORTS" --stats "$T/s.json"
  local wall
  wall=$(elapsed "$t0")
  unserve
  local h="d['host_lines']"
  echo "$label: $wall s wall; line bytes set-up $(field "$T/s.json" "$h['setup_bytes']"), frame $(field "$T/s.json" "$h['frame_bytes']"), read-back $(field "$T/s.json" "$h['readback_bytes']") (PIXELS messages $(field "$T/s.json" "d['pixel_readback_bytes']") of $(field "$T/s.json" "d['image']['width']*d['image']['height']*3") raw RGB bytes); retransmissions $(field "$T/s.json" "$h['retransmissions']"), bad frames seen by the host $(field "$T/s.json" "$h['bad_frames']"); busiest line $(field "$T/s.json" "$h['busiest_bytes']") bytes = $(field "$T/s.json" "round($h['busiest_seconds_at_115200'], 2)") s at 115200 baud"
  grep -o "stopped;.*" "$T/array.err" | sed 's/^/    array: /'
}

echo "== host lines (gridtrace array, pseudo-terminals) =="
run "demo 64x64 on 2x2, clean lines" 2x2 64x64 4
for p in 0.001 0.01 0.03; do
  run "demo 64x64 on 2x2, --fault-rate $p" 2x2 64x64 4 --fault-rate $p --seed 1
done
run "demo 256x256 on 10x10, clean lines" 10x10 256x256 100
