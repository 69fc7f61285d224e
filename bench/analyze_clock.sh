#!/usr/bin/env bash
# Speed-up in time (make bench; also on its own): `gridtrace analyze
# --timing 68000` on the demo and SPD scenes at 128x128 rays, depth 5,
# square arrays n = 1, 2, 4, 10 (4 MB nodes, so every share of the scene
# fits and every octree is as deep as it goes): the lean count's T_P and
# its speed-up beside the clock's projected times of the trace and of the
# whole frame and theirs, and what the busiest node did while tracing.
#
#   bash bench/analyze_clock.sh                 print the table (markdown)
#   bash bench/analyze_clock.sh --update-docs   also put it into
#                                               docs/analysis.md, between
#                                               its analyze-clock markers
#
# The clock's numbers follow the firmware and the cost table
# (sim/gt_cost_68000.c): rerun after changing either. They are the same on
# any machine; the wall seconds printed after the table are this machine's.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
SPD=${GT_SPD_DIR:-../shared/scenes/spd}
DOC=docs/analysis.md
update=0
[ "${1:-}" = --update-docs ] && update=1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
now() { date +%s.%N; }

scenes="demo balls-3 rings-2 mount-6 teapot-6 tetra-6 gears-2"
: >"$T/walls"
for s in $scenes; do
  f=$SPD/$s.nff
  [ "$s" = demo ] && f=scenes/demo.nff
  if [ ! -f "$f" ]; then
    echo "$s: $f not found (GT_SPD_DIR names the SPD scenes)" >&2
    continue
  fi
  t0=$(now)
  if ! $GT analyze --topology square --scene "$f" --n 1,2,4,10 --rays 128x128 --max-depth 5 \
    --timing 68000 --node-ram 4194304 --csv "$T/$s.csv" >"$T/$s.out" 2>"$T/$s.err"; then
    echo "$s: analyze failed: $(head -3 "$T/$s.err")" >&2
    rm -f "$T/$s.csv"
    continue
  fi
  echo "$s $(awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }')" >>"$T/walls"
done

python3 - "$T" $scenes >"$T/table.md" <<'PY'
import csv, os, sys
d, scenes = sys.argv[1], sys.argv[2:]
print('| scene | n | T_P | T_P(1)/T_P | set-up s | trace s | T(1)/T trace | frame s '
      '| T(1)/T frame | busiest node busy / trace | its busy kcycles per T_P pass |')
print('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
for s in scenes:
    p = os.path.join(d, s + '.csv')
    if not os.path.exists(p):
        continue
    for r in csv.DictReader(open(p)):
        busy, trace = int(r['busiest_busy_cycles']), int(r['trace_cycles'])
        print('| %s | %s | %s | %.2f | %.1f | %.1f | %.2f | %.1f | %.2f | %.0f%% | %.0f |' % (
            s if r['n'] == '1' else '', r['n'], f"{int(r['t_p']):,}", float(r['t_p_speedup']),
            int(r['setup_cycles']) / 1e7, trace / 1e7, float(r['trace_speedup']),
            int(r['frame_cycles']) / 1e7, float(r['frame_speedup']), 100.0 * busy / trace,
            busy / int(r['array_t_p']) / 1000))
PY

echo "== speed-up in time: analyze --timing 68000, 128x128 rays, depth 5, 10 MHz 68000s, 9600 baud =="
cat "$T/table.md"
echo "(wall seconds of each analyze run, n = 1, 2, 4, 10 together, on this machine:" \
  "$(awk '{ printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2 }' "$T/walls"))"

if [ $update = 1 ]; then
  python3 - "$DOC" "$T/table.md" <<'PY'
import sys
doc, table = sys.argv[1], open(sys.argv[2]).read()
text = open(doc).read()
begin, end = '<!-- analyze-clock: begin (bench/analyze_clock.sh --update-docs) -->', '<!-- analyze-clock: end -->'
i, j = text.find(begin), text.find(end)
if i < 0 or j < i:
    sys.exit('%s: no analyze-clock markers' % doc)
open(doc, 'w').write(text[:i + len(begin)] + '\n' + table + text[j:])
print('%s: table updated' % doc)
PY
fi
