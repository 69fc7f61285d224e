#!/usr/bin/env bash
# make bench: wall times and work counts on this machine (numbers, not
# pass/fail). Each line: what, then the measurement.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }

echo "== rendering the demo scene (fixed point, in-process simulator) =="
for a in 1x1 10x10 4x4x4; do
  ram=131072
  [ "$a" = 1x1 ] && ram=1048576
  t0=$(now)
  $GT render scenes/demo.nff -o "$T/d.png" --array "$a" --size 128x128 --quiet \
    --node-ram $ram --stats "$T/s.json"
  echo "demo 128x128 on $a: $(elapsed "$t0") s wall, T_P $(field "$T/s.json" "d['t_p']"), T_R $(field "$T/s.json" "d['t_r']"), $(field "$T/s.json" "sum(n['ray_passes']+n['return_passes'] for n in d['nodes'])") passes, $(field "$T/s.json" "d['blocked_tries']") blocked tries"
done
t0=$(now)
$GT render scenes/demo.nff -o "$T/r.png" --array 10x10 --size 128x128 --quiet --reference
echo "demo 128x128 on 10x10, double-precision reference: $(elapsed "$t0") s wall"

echo "== node processes =="
t0=$(now)
$GT render scenes/demo.nff -o "$T/n.png" --array 10x10 --size 64x64 --quiet --transport native
echo "demo 64x64 on 10x10, 100 native node processes: $(elapsed "$t0") s wall"
if command -v qemu-m68k-static >/dev/null && [ -f build/m68k/gridtrace-node.elf ]; then
  t0=$(now)
  $GT render scenes/demo.nff -o "$T/q.png" --array 2x2 --size 48x48 --quiet --transport qemu
  echo "demo 48x48 on 2x2, 4 emulated 68000s (qemu): $(elapsed "$t0") s wall"
fi

bash bench/hostline.sh

echo "== analysis (lean counting) =="
t0=$(now)
$GT analyze --topology square --scene empty --n 100 --rays 72x72 >/dev/null
echo "empty scene, 10,000 processors, R = 72x72: $(elapsed "$t0") s wall"
t0=$(now)
$GT analyze --topology cubic --scene cylinder --n 21 --rays 256x256 >/dev/null
echo "cylinder, 9,261 processors (cubic), R = 256x256: $(elapsed "$t0") s wall"

echo "== OSMesa cross-check =="
t0=$(now)
$GT crosscheck scenes/demo.nff --size 256x256 --json >"$T/c.json"
echo "demo 256x256 crosscheck: $(elapsed "$t0") s wall, agreement $(field "$T/c.json" "d['agree_fraction']")"

if [ -f bench/m68k/bench.mk ] && command -v m68k-linux-gnu-gcc >/dev/null; then
  echo "== 68000 cycle counts (make bench-68k) =="
  make -s bench-68k
fi
