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

table3_square() {
  if ! $GT analyze --topology square --scene empty --n 2,3,4,6,8,10,16,20,32 --rays 128x128 \
    --csv "$T/sq.csv" --plot "$T/sq.png" >"$T/log" 2>&1; then
    fail table3_square "analyze failed: $(cat "$T/log")"
    return
  fi
  cat "$T/log" | sed 's/^/  /'
  r=$(check_table3 table3_square "$T/sq.csv" 0.05)
  [ "$r" = ok ] && [ -s "$T/sq.png" ] && pass table3_square || fail table3_square "$r"
}

table3_cubic() {
  if ! $GT analyze --topology cubic --scene empty --n 2,3,4,6,8,10 --rays 128x128 \
    --csv "$T/cu.csv" >"$T/log" 2>&1; then
    fail table3_cubic "analyze failed: $(cat "$T/log")"
    return
  fi
  cat "$T/log" | sed 's/^/  /'
  r=$(check_table3 table3_cubic "$T/cu.csv" 0.05)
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

heatmap() {
  if $GT render scenes/demo.nff -o "$T/h.png" --array 4x4 --size 32x32 --heatmap "$T/heat.png" \
    --quiet && [ -s "$T/heat.png" ]; then
    sig=$(head -c 8 "$T/heat.png" | od -An -tx1 | tr -d ' \n')
    [ "$sig" = 89504e470d0a1a0a ] && pass heatmap || fail heatmap "not a PNG ($sig)"
  else
    fail heatmap "render --heatmap failed"
  fi
}

table3_square
table3_cubic
table3_square_far_eye
lean_equals_array
scales_to_10000
bad_analyze_args
heatmap
