#!/usr/bin/env bash
# `gridtrace analyze` against Cleary et al.'s Table III, the lean counter
# against the simulated array, and `render --heatmap`.
# Prints "PASS name" / "FAIL name: why" per case.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

# check_table3 NAME CSV TOL: every row with at least 16 rays per processor
# has T_P within TOL (relative) of Table III, and T_R within [lo - 1, hi]
# (the bounds are continuous; a ray passes whole processors).
check_table3() {
  "$PY" - "$2" "$3" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
tol = float(sys.argv[2])
bad = []
for r in rows:
    n_procs, rays = float(r['N']), float(r['rays'])
    tp, tp3 = float(r['t_p']), float(r['t_p_table3'])
    tr, lo, hi = float(r['t_r']), float(r['t_r_table3_lo']), float(r['t_r_table3_hi'])
    if n_procs > 1 and rays / n_procs >= 16 and abs(tp / tp3 - 1) > tol:
        bad.append('N=%g T_P %g vs %.1f (%.1f%%)' % (n_procs, tp, tp3, 100 * (tp / tp3 - 1)))
    if n_procs > 1 and not (lo - 1 <= tr <= hi):
        bad.append('N=%g T_R %g outside [%.1f, %.1f]' % (n_procs, tr, lo - 1, hi))
print('; '.join(bad) if bad else 'ok')
EOF
}

# check_figure PNG: Figure 2 as analyze --plot draws it: 800 x 600, white
# margins, a black frame, both Table III curves and the points in their
# colours, anti-aliased text, and a legend box edged in grey holding
# samples of the curves.
check_figure() {
  "$PY" - "$1" <<'EOF'
import sys
sys.path.insert(0, 'tests/tools')
from gtpng import read_rgb
w, h, px = read_rgb(sys.argv[1])
bad = []
if (w, h) != (800, 600):
    bad.append('size %dx%d' % (w, h))
else:
    if any(px[y][x] != (255, 255, 255) for x, y in ((0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1))):
        bad.append('corners not white')
    count = {}
    for row in px:
        for p in row:
            count[p] = count.get(p, 0) + 1
    blue, red, edge = (0x1f, 0x77, 0xb4), (0xd6, 0x27, 0x28), (0xb0, 0xb0, 0xb0)
    if count.get(blue, 0) < 400 or count.get(red, 0) < 400:
        bad.append('curves/points: %d blue, %d red px' % (count.get(blue, 0), count.get(red, 0)))
    greys = {p[0] for p in count if p[0] == p[1] == p[2] and 20 < p[0] < 235}
    if len(greys) < 30:
        bad.append('%d grey levels: text not anti-aliased' % len(greys))
    # the frame: a column and a row of black pixels most of the way
    cols = [x for x in range(w) if sum(px[y][x] == (0, 0, 0) for y in range(h)) > h * 0.7]
    rows = [y for y in range(h) if sum(p == (0, 0, 0) for p in px[y]) > w * 0.7]
    if len(cols) < 2 or len(rows) < 2:
        bad.append('no frame (%d columns, %d rows)' % (len(cols), len(rows)))
    # the legend: the box of its grey edge (rows and columns holding long
    # runs of it), inside the frame, with samples of the curves
    def longest(line):
        best = run = 0
        for p in line:
            run = run + 1 if p == edge else 0
            best = max(best, run)
        return best
    erows = [y for y in range(h) if longest(px[y]) >= 100]
    ecols = [x for x in range(w) if longest([px[y][x] for y in range(h)]) >= 30]
    if len(erows) != 2 or len(ecols) != 2:
        bad.append('legend edges: rows %s, columns %s' % (erows, ecols))
    else:
        (y0, y1), (x0, x1) = erows, ecols
        inside = [px[y][x] for y in range(y0 + 1, y1) for x in range(x0 + 1, x1)]
        if cols and rows and not (cols[0] < x0 and x1 < cols[-1] and rows[0] < y0 and y1 < rows[-1]):
            bad.append('legend outside the frame')
        elif inside.count(blue) < 30 or inside.count(red) < 30:
            bad.append('legend samples: %d blue, %d red' % (inside.count(blue), inside.count(red)))
print('; '.join(bad) if bad else 'ok')
EOF
}

table3_square() {
  if ! $GT analyze --topology square --scene empty --n 2,3,4,6,8,10,16,20,32 --rays 128x128 \
    --csv "$T/sq.csv" --plot "$T/sq.png" >"$T/log" 2>&1; then
    fail table3_square "analyze failed: $(cat "$T/log")"
    return
  fi
  cat "$T/log" | sed 's/^/  /'
  r=$(check_table3 table3_square "$T/sq.csv" 0.05)
  [ "$r" = ok ] && r=$(check_figure "$T/sq.png" 2>&1)
  [ "$r" = ok ] && pass table3_square || fail table3_square "$r"
}

table3_cubic() {
  if ! $GT analyze --topology cubic --scene empty --n 2,3,4,6,8,10 --rays 128x128 \
    --csv "$T/cu.csv" --plot "$T/cu.png" >"$T/log" 2>&1; then
    fail table3_cubic "analyze failed: $(cat "$T/log")"
    return
  fi
  cat "$T/log" | sed 's/^/  /'
  r=$(check_table3 table3_cubic "$T/cu.csv" 0.05)
  [ "$r" = ok ] && r=$(check_figure "$T/cu.png" 2>&1)
  [ "$r" = ok ] && pass table3_cubic || fail table3_cubic "$r"
}

# the paper's general-d result for the square array, at d = 3
table3_square_far_eye() {
  $GT analyze --topology square --scene empty --n 2,4,8,10,16 --rays 128x128 --eye-distance 3 \
    --csv "$T/far.csv" >/dev/null 2>&1 || {
    fail table3_square_far_eye "analyze failed"
    return
  }
  r=$("$PY" -c "
import csv,sys
bad=[r for r in csv.DictReader(open('$T/far.csv')) if abs(float(r['t_p'])/float(r['t_p_table3'])-1) > 0.05]
print('ok' if not bad else 'off: ' + str([(r['N'], r['t_p'], r['t_p_table3']) for r in bad]))")
  [ "$r" = ok ] && pass table3_square_far_eye || fail table3_square_far_eye "$r"
}

# the lean counter equals the simulated array node by node
lean_equals_array() {
  local bad=""
  for args in "--topology square --scene empty --n 1,2,3,5" \
    "--topology square --scene wall --n 2,3,4" \
    "--topology square --scene cylinder --n 2,3,5" \
    "--topology cubic --scene empty --n 2,3" \
    "--topology cubic --scene cylinder --n 2,3" \
    "--topology square --scene scenes/demo.nff --n 1,3" \
    "--topology square --scene tests/scenes/spd/jacks-1.nff --n 1,3" \
    "--topology cubic --scene tests/scenes/spd/tree-1.nff --n 2"; do
    # shellcheck disable=SC2086
    if ! $GT analyze $args --rays 24x24 --verify >"$T/log" 2>&1 ||
      ! grep -q "verify.*identical" "$T/log" || grep -q MISMATCH "$T/log"; then
      bad="$bad [$args: $(grep -i 'verify\|gridtrace' "$T/log" | head -3 | tr '\n' ' ')]"
    fi
  done
  [ -z "$bad" ] && pass lean_equals_array || fail lean_equals_array "$bad"
}

# check_rows CSV WANT: the CSV's n, t_p, t_r, total_passes and busiest_node,
# one "n:t_p:t_r:total:busiest" per row, space-separated, equal WANT.
check_rows() {
  "$PY" -c "
import csv, sys
got = ' '.join(':'.join(r[k] for k in ('n', 't_p', 't_r', 'total_passes', 'busiest_node'))
               for r in csv.DictReader(open(sys.argv[1])))
print('ok' if got == sys.argv[2] else 'rows %s, expected %s' % (got, sys.argv[2]))" "$1" "$2"
}

# The lean counter on scenes with many surfaces per node, where it walks
# each node's octree and tries an unblocked shadow ray on the stored
# surfaces reaching out of the volume: node by node equal to the simulated
# array, with T_P, T_R, the total and the busiest node as pinned here.
# balls-3 (820 spheres) on 2x2 and 4x4 at 40x40 also has a sphere exactly
# the storage margin from a volume's upper face, which set-up does not hand
# to that node; gears-1 (concave 144-gons) has shadow rays stopped by hits
# outside the volume. The counter that tested every surface of the scene
# on every pass took 1.0 s (balls-3) and 2.6 s (gears-1) of CPU for these
# counts and 11.7 s for balls-3 at 128x128; now 0.07, 0.2 and 0.6 s.
# (Pinned again when the unit vectors went to 16 bits, issue 14: each
# count moved by at most 0.45% from the 30-bit normalisation's.)
lean_octree_counts() {
  local bad="" r
  while IFS='|' read -r args want; do
    # shellcheck disable=SC2086
    if ! $GT analyze $args --verify --csv "$T/oct.csv" >"$T/log" 2>&1 ||
      grep -q MISMATCH "$T/log" ||
      [ "$(grep -c 'verify.*identical' "$T/log")" -ne "$(echo "$want" | wc -w)" ]; then
      bad="$bad [$args: $(grep -i 'verify\|gridtrace' "$T/log" | head -3 | tr '\n' ' ')]"
      continue
    fi
    r=$(check_rows "$T/oct.csv" "$want")
    [ "$r" = ok ] || bad="$bad [$args: $r]"
  done <<'EOF'
--topology square --scene tests/scenes/spd/balls-3.nff --n 1,2,4 --rays 40x40|1:14559:7:14559:0 2:6580:15:22104:1 4:5749:17:27923:6
--topology square --scene tests/scenes/spd/gears-1.nff --n 1,4,10 --rays 32x32|1:30928:7:30928:0 4:11931:14:53368:6 10:4390:36:115305:45
EOF
  # larger, without the array (its counts are the verified counter's)
  if $GT analyze --topology square --scene tests/scenes/spd/balls-3.nff --n 1,4,10 --rays 128x128 \
    --csv "$T/oct.csv" >"$T/log" 2>&1; then
    r=$(check_rows "$T/oct.csv" "1:150024:7:150024:0 4:59845:18:287055:6 10:49182:31:566404:45")
    [ "$r" = ok ] || bad="$bad [balls-3 128x128: $r]"
  else
    bad="$bad [balls-3 128x128: $(head -3 "$T/log" | tr '\n' ' ')]"
  fi
  [ -z "$bad" ] && pass lean_octree_counts || fail lean_octree_counts "$bad"
}

# the lean mode reaches the paper's range: 10,000 processors, R = 72x72
scales_to_10000() {
  if $GT analyze --topology square --scene cylinder --n 100 --rays 72x72 --csv "$T/big.csv" \
    >/dev/null 2>"$T/err" &&
    $GT analyze --topology cubic --scene wall --n 21 --rays 72x72 --csv "$T/bigc.csv" \
      >/dev/null 2>>"$T/err"; then
    r=$("$PY" -c "
import csv
a=list(csv.DictReader(open('$T/big.csv')))[0]; b=list(csv.DictReader(open('$T/bigc.csv')))[0]
print('ok' if a['N']=='10000' and b['N']=='9261' and int(a['t_p'])>0 and int(b['t_p'])>0 else 'bad rows')")
    [ "$r" = ok ] && pass scales_to_10000 || fail scales_to_10000 "$r"
  else
    fail scales_to_10000 "$(cat "$T/err")"
  fi
}

bad_analyze_args() {
  local bad=""
  while IFS='|' read -r args want; do
    rm -f "$T/x.csv"
    # shellcheck disable=SC2086
    $GT analyze $args --csv "$T/x.csv" >/dev/null 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || ! grep -q -- "$want" "$T/err" || [ -e "$T/x.csv" ]; then
      bad="$bad [$args: exit $rc, $(head -1 "$T/err")]"
    fi
  done <<'EOF'
--topology hex --scene empty --n 2 --rays 8x8|--topology
--topology square --scene empty --n 0 --rays 8x8|--n
--topology square --scene empty --n 2,,3 --rays 8x8|--n
--topology square --scene empty --n 2 --rays 8|--rays
--topology square --scene empty --n 2 --rays 8x8 --eye-distance -1|--eye-distance
--topology cubic --scene empty --n 41 --rays 8x8|cubic
--topology square --scene nosuch.nff --n 2 --rays 8x8|nosuch.nff
--topology square --n 2 --rays 8x8|required
--topology square --scene empty --n 2 --rays 8x8 --timing 68020|--timing
--topology square --scene empty --n 2 --rays 8x8 --timing 68000 --baud 1234|--baud
--topology square --scene empty --n 2 --rays 8x8 --baud 9600|--baud is for --timing
--topology square --scene empty --n 2 --rays 8x8 --timing 68000 --node-ram 4096|--node-ram
--topology square --scene empty --n 2 --rays 8x8 --node-ram 1048576|--node-ram is for
--topology square --scene empty --n 2 --rays 8x8 --timing 68000 --threads 0|--threads
--topology square --scene empty --n 2 --rays 8x8 --threads 2|--threads is for
--topology square --scene empty --n 2,10 --rays 8x8 --timing 68000|--rays 8x8
EOF
  [ -z "$bad" ] && pass bad_analyze_args || fail bad_analyze_args "$bad"
}

# The heatmap of a render against its --stats: every node's load has its
# colour (the colour map of (load - min) / (max - min)) on a cell-sized
# block, the busiest node the top colour, and a colour bar runs the whole
# ramp from top to bottom with its scale beside it.
heatmap() {
  if ! $GT render scenes/demo.nff -o "$T/h.png" --array 4x4 --size 32x32 --heatmap "$T/heat.png" \
    --stats "$T/heat.json" --quiet 2>"$T/err"; then
    fail heatmap "render --heatmap failed: $(head -c 300 "$T/err")"
    return
  fi
  local r
  r=$("$PY" - "$T/heat.png" "$T/heat.json" 2>&1 <<'EOF'
import json, math, sys
sys.path.insert(0, 'tests/tools')
from gtpng import read_rgb
CTL = [(0, 68, 0, 86), (64, 66, 64, 132), (128, 36, 128, 140), (191, 86, 191, 100),
       (255, 245, 255, 40)]
def colormap(t):  # gt_colormap in host/gt_plot.c
    k = 255 if t >= 1 else int(math.floor(t * 255 + 0.5)) if t > 0 else 0
    j = 0
    while j < 3 and k > CTL[j + 1][0]:
        j += 1
    num, den = k - CTL[j][0], CTL[j + 1][0] - CTL[j][0]
    def lerp(a, b):
        q = (2 * abs(b - a) * num + den) // (2 * den)
        return a + q if b >= a else a - q
    return tuple(lerp(CTL[j][i], CTL[j + 1][i]) for i in (1, 2, 3))
w, h, px = read_rgb(sys.argv[1])
d = json.load(open(sys.argv[2]))
loads = [n['ray_passes'] + n['return_passes'] for n in d['nodes']]
lo, hi = min(loads), max(loads)
bad = []
if w < 400 or h < 300:
    bad.append('size %dx%d' % (w, h))
ramp = [colormap(k / 255) for k in range(256)]
level = {c: k for k, c in enumerate(ramp)}
# the colour bar: the column with the longest run of ramp colours from top
# to bottom, never getting brighter
best, bar = 0, None
for x in range(w):
    run = 0
    for y in range(h):
        p = px[y][x]
        if p in level and (run == 0 or level[p] <= level[px[y - 1][x]]):
            run += 1
            if run > best:
                best, bar = run, (x, y - run + 1, y)
        else:
            run = 0
if best < 100 or px[bar[1]][bar[0]] != ramp[255] or px[bar[2]][bar[0]] != ramp[0]:
    bad.append('no colour bar (longest ramp run %d)' % best)
    bar = (w, 0, 0)
elif len({px[y][bar[0]] for y in range(bar[1], bar[2] + 1)}) < 100:
    bad.append('colour bar has few levels')
count = {}
for y in range(h):
    for x in range(max(0, bar[0] - 40)):
        count[px[y][x]] = count.get(px[y][x], 0) + 1
for i, v in enumerate(loads):
    c = colormap((v - lo) / (hi - lo))
    if count.get(c, 0) < 256:
        bad.append('node %d (load %d): colour %s on %d px' % (i, v, c, count.get(c, 0)))
if count.get(ramp[255], 0) < 256:
    bad.append('busiest node not the top colour')
# the scale and the label beside the bar, anti-aliased
greys = {p[0] for row in px for p in row[bar[0]:] if p[0] == p[1] == p[2] and 20 < p[0] < 235}
if len(greys) < 20:
    bad.append('%d grey levels right of the bar' % len(greys))
print('; '.join(bad) if bad else 'ok')
EOF
)
  [ "$r" = ok ] && pass heatmap || fail heatmap "$r"
}

# --timing 68000: the in-process array on the clock for each n, beside the
# lean count. Its columns come after the old ones, which are the CSV
# without --timing; they are consistent (the 1x1 row's speed-ups are 1, the
# phases add up, seconds are cycles at hz, each speed-up is the 1x1 value
# over the row's); the same for 1 and 2 threads and on a second run; the
# plot gets the clock's points (green triangles).
ANALYZE_TIMED="--scene scenes/demo.nff --rays 32x32 --timing 68000 --node-ram 1048576"
timing_columns() {
  local bad="" r run
  $GT analyze --topology square --scene scenes/demo.nff --rays 32x32 --n 1,2,4 --csv "$T/lean.csv" \
    >"$T/lean.out" 2>"$T/err" || bad="$bad [lean: $(head -1 "$T/err")]"
  $GT analyze --topology square --scene scenes/demo.nff --rays 32x32 --n 1,2,4 --timing none \
    --csv "$T/none.csv" >"$T/none.out" 2>"$T/err" || bad="$bad [--timing none: $(head -1 "$T/err")]"
  for run in 1 2 2b; do
    # shellcheck disable=SC2086
    $GT analyze --topology square $ANALYZE_TIMED --n 1,2,4 --threads "${run%b}" --csv "$T/t$run.csv" \
      --plot "$T/t.png" >"$T/t$run.out" 2>"$T/err" || bad="$bad [run $run: $(head -1 "$T/err")]"
  done
  cmp -s "$T/t1.csv" "$T/t2.csv" && cmp -s "$T/t1.out" "$T/t2.out" ||
    bad="$bad [--threads 1 and 2 differ]"
  cmp -s "$T/t2.csv" "$T/t2b.csv" && cmp -s "$T/t2.out" "$T/t2b.out" || bad="$bad [two runs differ]"
  r=$("$PY" - "$T/lean.csv" "$T/t1.csv" "$T/lean.out" "$T/t1.out" <<'PY'
import csv, sys
lean, timed = open(sys.argv[1]).read().splitlines(), open(sys.argv[2]).read().splitlines()
bad = []
if len(lean) != len(timed):
    bad.append('%d lines, lean %d' % (len(timed), len(lean)))
for a, b in zip(lean, timed):
    if not b.startswith(a + ','):
        bad.append('line %r does not start with the lean %r' % (b, a))
new = ('t_p_speedup,array_t_p,setup_cycles,trace_cycles,readback_cycles,frame_cycles,'
       'busiest_busy_cycles,trace_seconds,frame_seconds,trace_speedup,frame_speedup').split(',')
rows = list(csv.DictReader(open(sys.argv[2])))
if not rows or list(rows[0].keys())[-len(new):] != new:
    bad.append('columns %s' % (list(rows[0].keys()) if rows else None))
else:
    one = rows[0]
    if one['n'] != '1' or any(one[k] != '1.000' for k in ('t_p_speedup', 'trace_speedup', 'frame_speedup')):
        bad.append('1x1 row %s' % one)
    for r in rows:
        c = {k: int(r[k]) for k in ('setup_cycles', 'trace_cycles', 'readback_cycles', 'frame_cycles',
                                    'busiest_busy_cycles', 'array_t_p')}
        if c['setup_cycles'] + c['trace_cycles'] + c['readback_cycles'] != c['frame_cycles']:
            bad.append('n=%s: phases do not add up' % r['n'])
        if not 0 < c['busiest_busy_cycles'] <= c['trace_cycles'] or c['array_t_p'] <= 0:
            bad.append('n=%s: busiest busy %d, trace %d' % (r['n'], c['busiest_busy_cycles'], c['trace_cycles']))
        for k in ('trace', 'frame'):
            if r[k + '_seconds'] != '%.3f' % (c[k + '_cycles'] / 1e7):
                bad.append('n=%s: %s_seconds %s' % (r['n'], k, r[k + '_seconds']))
            if r[k + '_speedup'] != '%.3f' % (int(one[k + '_cycles']) / c[k + '_cycles']):
                bad.append('n=%s: %s_speedup %s' % (r['n'], k, r[k + '_speedup']))
        if r['t_p_speedup'] != '%.3f' % (int(one['t_p']) / int(r['t_p'])):
            bad.append('n=%s: t_p_speedup %s' % (r['n'], r['t_p_speedup']))
    if len({r['trace_cycles'] for r in rows}) != len(rows):
        bad.append('equal trace times for different n')
# stdout: the lean table's lines, each followed by the five timing columns
lo, to = open(sys.argv[3]).read().splitlines(), open(sys.argv[4]).read().splitlines()
if len(lo) != len(to):
    bad.append('stdout: %d lines, lean %d' % (len(to), len(lo)))
# (from the exact integers: the CSV's three decimals rounded again to two
# could differ from the ratio rounded once)
for a, b, r in zip(lo[1:], to[1:], rows):
    if not b.startswith(a) or b[len(a):].split() != [
            '%.2f' % (int(rows[0]['t_p']) / int(r['t_p'])),
            '%.1f' % (int(r['trace_cycles']) / 1e7),
            '%.2f' % (int(rows[0]['trace_cycles']) / int(r['trace_cycles'])),
            '%.1f' % (int(r['frame_cycles']) / 1e7),
            '%.2f' % (int(rows[0]['frame_cycles']) / int(r['frame_cycles']))]:
        bad.append('stdout row %r' % b)
if not to or not to[0].startswith(lo[0]) or to[0][len(lo[0]):].split() != [
        'T_P(1)/T_P', 'T', 'trace', 's', 'T(1)/T', 'T', 'frame', 's', 'T(1)/T']:
    bad.append('stdout header %r' % (to[0] if to else None))
print('; '.join(bad) if bad else 'ok')
PY
)
  [ "$r" = ok ] || bad="$bad [$r]"
  # --timing none is the lean count, byte for byte
  cmp -s "$T/none.csv" "$T/lean.csv" && cmp -s "$T/none.out" "$T/lean.out" ||
    bad="$bad [--timing none differs from the lean count]"
  r=$(check_figure "$T/t.png" 2>&1)
  [ "$r" = ok ] || bad="$bad [plot: $r]"
  r=$("$PY" -c "
import sys
sys.path.insert(0, 'tests/tools')
from gtpng import read_rgb
w, h, px = read_rgb('$T/t.png')
g = sum(p == (0x2c, 0xa0, 0x2c) for row in px for p in row)
print('ok' if g >= 100 else 'the clock\'s points: %d green px' % g)")
  [ "$r" = ok ] || bad="$bad [$r]"
  [ -z "$bad" ] && pass timing_columns || fail timing_columns "$bad"
}

# The clock's numbers in analyze's CSV are those of `gridtrace render
# SCENE --size WxH --array ... --timing 68000 --stats` for the same scene,
# rays, node memory and host-line speed: square and cubic, and the 1x1 run
# analyze makes for the speed-ups when 1 is not in --n (its speed-ups then
# equal those of a run that lists 1).
timing_equals_render() {
  local bad="" r topo arr
  for topo in square cubic; do
    # shellcheck disable=SC2086
    if ! $GT analyze --topology $topo $ANALYZE_TIMED --n 2,3 --baud 19200 --csv "$T/$topo.csv" \
      >"$T/$topo.out" 2>"$T/err"; then
      bad="$bad [$topo: $(head -1 "$T/err")]"
      continue
    fi
    grep -q "^1x1 (for the speed-ups): T_P [0-9]" "$T/$topo.out" ||
      bad="$bad [$topo: no 1x1 line: $(head -1 "$T/$topo.out")]"
    # shellcheck disable=SC2086
    $GT analyze --topology $topo $ANALYZE_TIMED --n 1,3,2 --baud 19200 --csv "$T/${topo}1.csv" \
      >/dev/null 2>"$T/err" || bad="$bad [$topo with 1: $(head -1 "$T/err")]"
    for arr in 1 2 3; do
      local shape=${arr}x${arr}
      [ $topo = cubic ] && shape=$shape"x$arr"
      $GT render scenes/demo.nff -o "$T/r.png" --size 32x32 --array "$shape" --node-ram 1048576 \
        --baud 19200 --timing 68000 --stats "$T/r$arr.json" --quiet 2>"$T/err" ||
        bad="$bad [render $shape: $(head -1 "$T/err")]"
    done
    r=$("$PY" - "$T/$topo.csv" "$T/${topo}1.csv" "$T/r1.json" "$T/r2.json" "$T/r3.json" <<'PY'
import csv, json, sys
rows = {r['n']: r for r in csv.DictReader(open(sys.argv[1]))}
with1 = {r['n']: r for r in csv.DictReader(open(sys.argv[2]))}
bad = []
if sorted(rows) != ['2', '3'] or sorted(with1) != ['1', '2', '3']:
    bad.append('rows %s and %s' % (sorted(rows), sorted(with1)))
for n in ('2', '3'):
    if rows.get(n) != with1.get(n):
        bad.append('n=%s: without 1 %s, with 1 %s' % (n, rows.get(n), with1.get(n)))
for n, path in (('1', sys.argv[3]), ('2', sys.argv[4]), ('3', sys.argv[5])):
    d = json.load(open(path))
    t, r = d['timing'], with1.get(n, {})
    want = {'setup_cycles': t['setup_cycles'], 'trace_cycles': t['trace_cycles'],
            'readback_cycles': t['readback_cycles'], 'frame_cycles': t['frame_cycles'],
            'busiest_busy_cycles': t['busiest_busy_cycles'], 'array_t_p': d['t_p'],
            'trace_seconds': '%.3f' % t['trace_seconds'], 'frame_seconds': '%.3f' % t['frame_seconds']}
    got = {k: (r.get(k) if k.endswith('seconds') else int(r.get(k, -1))) for k in want}
    if got != want or t['baud'] != 19200:
        bad.append('n=%s: analyze %s, render %s (baud %s)' % (n, got, want, t['baud']))
print('; '.join(bad) if bad else 'ok')
PY
)
    [ "$r" = ok ] || bad="$bad [$topo: $r]"
  done
  [ -z "$bad" ] && pass timing_equals_render || fail timing_equals_render "$bad"
}

table3_square
table3_cubic
table3_square_far_eye
lean_equals_array
timing_columns
timing_equals_render
lean_octree_counts
scales_to_10000
bad_analyze_args
heatmap
