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

bash bench/fixed_vs_double.sh

bash bench/tachyon.sh

bash bench/wall_bound.sh

bash bench/analyze_clock.sh

echo "== space tracing inside each node (--accel none vs octree) =="
SPD=${GT_SPD_DIR:-../shared/scenes/spd}
TPR="sum(n['intersection_tests'] for n in d['nodes']) / sum(d['rays'][k] for k in ('primary','shadow','reflected','refracted'))"
for s in balls-4 gears-4; do
  f=$SPD/$s.nff
  [ -f "$f" ] || f=tests/scenes/spd/${s%-4}-$([ $s = balls-4 ] && echo 3 || echo 1).nff
  for a in 1x1 10x10; do
    ram=4194304
    [ $a = 1x1 ] && ram=33554432
    for acc in none octree; do
      t0=$(now)
      $GT render "$f" -o "$T/o.png" --array $a --size 64x64 --node-ram $ram --accel $acc --quiet \
        --stats "$T/o_$acc.json"
      echo "$(basename "$f" .nff) 64x64 on $a, --accel $acc: $(elapsed "$t0") s wall ($(field "$T/o_$acc.json" "d['seconds']['frame']") s frame), $(field "$T/o_$acc.json" "'%.1f' % ($TPR)") intersection tests per ray, $(field "$T/o_$acc.json" "d['accel']['cells_visited']") leaves visited, octree $(field "$T/o_$acc.json" "d['accel']['bytes']") bytes"
    done
    echo "  set-up: $(field "$T/o_octree.json" "d['seconds']['setup']") s with the octree build, $(field "$T/o_none.json" "d['seconds']['setup']") s without; $(field "$T/o_none.json" "d['setup']['bytes_handed_on']") bytes handed node to node; $(field "$T/o_none.json" "d['setup']['stored_surfaces']") stored for $(field "$T/o_none.json" "d['setup']['unique_surfaces']") unique"
  done
done

echo "== bytes per stored triangle (100,352-triangle height field, 10x10, 1 MB nodes) =="
python3 scenes/gen_heightfield.py 100000 "$T/hf.nff"
python3 scenes/gen_heightfield.py 2 "$T/hf2.nff"
for acc in none octree; do
  $GT render "$T/hf.nff" -o "$T/h.png" --size 16x16 --node-ram 1048576 --accel $acc --quiet \
    --stats "$T/h_$acc.json"
done
$GT render "$T/hf2.nff" -o "$T/h.png" --size 16x16 --node-ram 1048576 --accel none --quiet \
  --stats "$T/h_base.json"
python3 - "$T/h_none.json" "$T/h_octree.json" "$T/h_base.json" <<'PY'
import json, sys
n, o, b = (json.load(open(p)) for p in sys.argv[1:4])
mem = lambda d: sum(x["mem_bytes"] for x in d["nodes"])
stored = n["setup"]["stored_surfaces"]
store = (mem(n) - mem(b)) / stored
print(f"scene store (simulator, x86-64 layout): {store:.1f} bytes per stored triangle "
      f"({stored} stored, {n['setup']['unique_surfaces']} unique)")
print(f"octree: {o['accel']['bytes'] / stored:.1f} bytes per stored triangle "
      f"({o['accel']['bytes']} bytes, {o['accel']['nodes_without_octree']} nodes without)")
print("flat triangles are packed in 32-byte records (fixed build, 68000 and simulator alike:"
      " no pointers); + 2 (scan order) + 2 (z key) without an octree, or the octree")
print(f"busiest node with --accel none (records, table, scan order): "
      f"{max(x['mem_bytes'] for x in n['nodes']) + 50176} bytes incl. the 49 KB image reserve")
PY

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
bash bench/schedule.sh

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
