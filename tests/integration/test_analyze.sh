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
--topology square --scene tests/scenes/spd/balls-3.nff --n 1,2,4 --rays 40x40|1:14595:7:14595:0 2:6608:15:22155:1 4:5775:17:27977:6
--topology square --scene tests/scenes/spd/gears-1.nff --n 1,4,10 --rays 32x32|1:30930:7:30930:0 4:11928:14:53378:6 10:4390:36:115336:45
EOF
  # larger, without the array (its counts are the verified counter's)
  if $GT analyze --topology square --scene tests/scenes/spd/balls-3.nff --n 1,4,10 --rays 128x128 \
    --csv "$T/oct.csv" >"$T/log" 2>&1; then
    r=$(check_rows "$T/oct.csv" "1:150077:7:150077:0 4:59882:18:287125:6 10:49228:31:566629:45")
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

table3_square
table3_cubic
table3_square_far_eye
lean_equals_array
lean_octree_counts
scales_to_10000
bad_analyze_args
heatmap
