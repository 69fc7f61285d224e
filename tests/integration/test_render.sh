#!/usr/bin/env bash
# End-to-end tests of `gridtrace render` on the simulated array.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

# json FILE EXPR: evaluate a Python expression over the stats object d

# --- the demo scene renders bit-identical pixels on every array shape ---
identical_shapes() {
  local ok=1 why=""
  for a in 1x1 3x3 7x7 10x10 4x4x4; do
    if ! $GT render scenes/demo.nff -o "$T/shape_$a.png" --array "$a" --size 64x64 --quiet \
      --stats "$T/shape_$a.json" >"$T/log" 2>&1; then
      ok=0
      why="render on $a failed: $(cat "$T/log")"
      break
    fi
  done
  if [ $ok = 1 ]; then
    for a in 1x1 3x3 7x7 4x4x4; do
      if ! out=$($DIFF "$T/shape_10x10.png" "$T/shape_$a.png"); then
        ok=0
        why="$a differs from 10x10: $out"
      fi
    done
  fi
  [ $ok = 1 ] && pass identical_shapes || fail identical_shapes "$why"
}

# --- the fixed-point image is within 40 dB PSNR of the double reference ---
psnr_reference() {
  $GT render scenes/demo.nff -o "$T/fx.png" --array 4x4 --size 128x128 --quiet &&
    $GT render scenes/demo.nff -o "$T/ref.png" --array 4x4 --size 128x128 --quiet --reference ||
    {
      fail psnr_reference "render failed"
      return
    }
  out=$($DIFF "$T/fx.png" "$T/ref.png")
  psnr=$(echo "$out" | sed -n 's/.*psnr=\([0-9.inf]*\).*/\1/p')
  echo "  fixed vs reference: $out"
  if [ "$psnr" = inf ] || awk -v p="$psnr" 'BEGIN { exit !(p >= 40) }'; then
    pass psnr_reference
  else
    fail psnr_reference "PSNR $psnr dB < 40 dB ($out)"
  fi
}

# --- the reference build is itself independent of the array shape ---
reference_shapes() {
  $GT render scenes/demo.nff -o "$T/ref1.png" --array 1x1 --size 48x48 --quiet --reference &&
    $GT render scenes/demo.nff -o "$T/ref7.png" --array 7x7 --size 48x48 --quiet --reference ||
    {
      fail reference_shapes "render failed"
      return
    }
  out=$($DIFF "$T/ref1.png" "$T/ref7.png") && pass reference_shapes ||
    fail reference_shapes "1x1 vs 7x7 reference: $out"
}

# --- cones and cylinders ('c'): identical pixels on 1x1, 3x3 and 2x2x2, and
# within 40 dB PSNR of the reference (jacks-1: cylinders; tree-1: tapering
# cones). jacks-1 is symmetric: its diagonal eye rays run exactly through
# cell corners, which once sent a reference ray back and forth forever. ---
cone_scenes() {
  local why="" scene name out psnr
  for scene in tests/scenes/spd/jacks-1.nff tests/scenes/spd/tree-1.nff; do
    name=$(basename "$scene" .nff)
    for a in 1x1 3x3 2x2x2; do
      if ! $GT render "$scene" -o "$T/${name}_$a.png" --array "$a" --size 64x64 --quiet \
        --node-ram 1048576 >"$T/log" 2>&1; then
        why="$why; $name on $a failed: $(cat "$T/log")"
        continue 2
      fi
    done
    for a in 3x3 2x2x2; do
      out=$($DIFF "$T/${name}_1x1.png" "$T/${name}_$a.png") || why="$why; $name $a differs from 1x1: $out"
    done
    if ! timeout 120 $GT render "$scene" -o "$T/${name}_ref.png" --array 10x10 --size 64x64 --quiet \
      --reference >"$T/log" 2>&1 ||
      ! timeout 120 $GT render "$scene" -o "$T/${name}_ref1.png" --array 1x1 --size 64x64 --quiet \
        --reference --node-ram 1048576 >>"$T/log" 2>&1; then
      why="$why; $name reference failed (status $?): $(cat "$T/log")"
      continue
    fi
    out=$($DIFF "$T/${name}_ref1.png" "$T/${name}_ref.png") ||
      why="$why; $name reference 10x10 differs from 1x1: $out"
    out=$($DIFF "$T/${name}_1x1.png" "$T/${name}_ref.png")
    psnr=$(echo "$out" | sed -n 's/.*psnr=\([0-9.inf]*\).*/\1/p')
    echo "  $name fixed vs reference: $out"
    if [ "$psnr" != inf ] && ! awk -v p="$psnr" 'BEGIN { exit !(p >= 40) }'; then
      why="$why; $name PSNR $psnr dB < 40 dB"
    fi
  done
  [ -z "$why" ] && pass cone_scenes || fail cone_scenes "${why#; }"
}

# --- every ray created is accounted for when frame_complete is reported ---
accounted() {
  local s=$T/shape_10x10.json
  [ -f "$s" ] || $GT render scenes/demo.nff -o "$T/acc.png" --size 64x64 --quiet --stats "$s"
  r=$(json "$s" "'ok' if d['frame_complete'] and sum(d['rays'][k] for k in ('primary','shadow','reflected','refracted')) == sum(d['ray_ends'].values()) and d['rays']['returns'] == d['returns_absorbed'] and d['rays']['primary'] == d['image']['width']*d['image']['height'] else 'rays %s ends %s absorbed %s' % (d['rays'], d['ray_ends'], d['returns_absorbed'])")
  [ "$r" = ok ] && pass accounted || fail accounted "$r"
}

# --- the stats file has the documented fields and the packet budgets ---
stats_fields() {
  local s=$T/shape_10x10.json
  r=$(json "$s" "'ok' if d['array'] == {'shape': '10x10', 'nodes': 100} and d['image'] == {'width': 64, 'height': 64} and d['packets'] == {'ray_bytes': 20, 'return_bytes': 10} and len(d['nodes']) == 100 and all(set(('id','ray_passes','return_passes','intersection_tests','surfaces','mem_bytes','mailbox_peak_bytes')) <= set(n) for n in d['nodes']) and d['t_p'] == max(n['ray_passes'] + n['return_passes'] for n in d['nodes']) and d['t_r'] > 0 and max(n['mailbox_peak_bytes'] for n in d['nodes']) <= 4096 else 'bad stats: ' + json.dumps({k: d[k] for k in ('array','image','packets','t_p','t_r')})")
  [ "$r" = ok ] && pass stats_fields || fail stats_fields "$r"
}

# --- a concave mirror focusing the view into one node completes with 4 KB mailboxes ---
focus_scene() {
  "$PY" scenes/gen_focus.py "$T/focus.nff"
  if ! $GT render "$T/focus.nff" -o "$T/focus.png" --array 10x10 --size 128x128 --mailbox 4096 \
    --quiet --stats "$T/focus.json" >"$T/log" 2>&1; then
    fail focus_scene "render failed: $(cat "$T/log")"
    return
  fi
  r=$(json "$T/focus.json" "'ok' if d['frame_complete'] and sum(d['rays'][k] for k in ('primary','shadow','reflected','refracted')) == sum(d['ray_ends'].values()) and max(n['mailbox_peak_bytes'] for n in d['nodes']) <= 4096 and d['blocked_tries'] > 0 else 'not complete/accounted or no back-pressure seen: blocked_tries=%d peak=%d' % (d['blocked_tries'], max(n['mailbox_peak_bytes'] for n in d['nodes']))")
  echo "  focus: busiest node $(json "$T/focus.json" "max(n['ray_passes'] for n in d['nodes'])") ray passes, mailbox peak $(json "$T/focus.json" "max(n['mailbox_peak_bytes'] for n in d['nodes'])") bytes, $(json "$T/focus.json" "d['blocked_tries']") blocked tries"
  [ "$r" = ok ] || {
    fail focus_scene "$r"
    return
  }
  # the smallest mailbox the classes allow, and the same picture as 1x1
  $GT render "$T/focus.nff" -o "$T/focus_small.png" --array 10x10 --size 64x64 --mailbox 1536 --quiet &&
    $GT render "$T/focus.nff" -o "$T/focus_1.png" --array 1x1 --size 64x64 --node-ram 262144 --quiet ||
    {
      fail focus_scene "small-mailbox or 1x1 render failed"
      return
    }
  out=$($DIFF "$T/focus_small.png" "$T/focus_1.png") && pass focus_scene ||
    fail focus_scene "1.5 KB mailboxes changed the image: $out"
}

# --- malformed scenes: exit 2, file:line message, no output file ---
bad_scenes() {
  local n=0 bad=""
  for f in tests/nff_bad/*.nff; do
    n=$((n + 1))
    line=$(sed -n 's/^# expect-line: *\([0-9]*\).*/\1/p' "$f" | head -1)
    rm -f "$T/bad.png"
    $GT render "$f" -o "$T/bad.png" --size 16x16 --quiet 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ]; then
      bad="$bad $f(exit $rc)"
    elif ! grep -q "^gridtrace: $f:$line: " "$T/err"; then
      bad="$bad $f(message: $(head -c 200 "$T/err"))"
    elif [ -e "$T/bad.png" ]; then
      bad="$bad $f(left an output file)"
    fi
  done
  [ -z "$bad" ] && [ $n -ge 20 ] && pass "bad_scenes ($n files)" || fail bad_scenes "$bad (checked $n)"
}

# --- bad command-line values: exit 2, the argument named, no output ---
bad_args() {
  local bad=""
  while IFS='|' read -r args want; do
    rm -f "$T/arg.png"
    # shellcheck disable=SC2086
    $GT render scenes/demo.nff -o "$T/arg.png" $args --quiet 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || ! grep -q -- "$want" "$T/err" || [ -e "$T/arg.png" ]; then
      bad="$bad [$args: exit $rc, $(head -1 "$T/err")]"
    fi
  done <<'EOF'
--array 0x0|--array
--array 3x4|--array
--array 2x2x3|--array
--array 300x300|--array
--array x3|--array
--size 0x10|--size
--size 5000x10|--size
--size 64|--size
--node-ram abc|--node-ram
--node-ram 1000|--node-ram
--max-depth 0|--max-depth
--max-depth 16|--max-depth
--mailbox 100|--mailbox
--ambient 2|--ambient
--bogus|unknown
EOF
  [ -z "$bad" ] && pass bad_args || fail bad_args "$bad"
}

# --- a scene that does not fit: exit 3 naming the node and the bytes ---
memory_limit() {
  rm -f "$T/mem.png"
  $GT render scenes/demo.nff -o "$T/mem.png" --array 1x1 --size 256x256 --quiet 2>"$T/err"
  rc=$?
  if [ $rc -eq 3 ] && grep -q "node 0 (x=0 y=0 z=0) needs [0-9]* bytes" "$T/err" && [ ! -e "$T/mem.png" ]; then
    need=$(sed -n 's/.*needs \([0-9]*\) bytes.*/\1/p' "$T/err")
    # with exactly that much memory the same render must succeed
    if $GT render scenes/demo.nff -o "$T/mem.png" --array 1x1 --size 256x256 --quiet \
      --node-ram "$need" 2>"$T/err2" && $GT render scenes/demo.nff -o "$T/mem2.png" --array 1x1 \
      --size 256x256 --quiet --node-ram $((need - 8)) 2>/dev/null; [ $? -eq 3 ]; then
      pass memory_limit
    else
      fail memory_limit "the reported $need bytes is not the exact need: $(cat "$T/err2")"
    fi
  else
    fail memory_limit "exit $rc: $(cat "$T/err")"
  fi
}

identical_shapes
psnr_reference
cone_scenes
reference_shapes
accounted
stats_fields
focus_scene
bad_scenes
bad_args
memory_limit
