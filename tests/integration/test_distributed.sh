#!/usr/bin/env bash
# Distributed shading (docs/sampling.md, "Area lights", "Gloss and
# translucency"): NFF 'ls' and 'lr' area lights, 'gloss' and 'translucency'
# lobes, drawn on the nodes from the counter-based generator (and, at once
# with every other effect of issue 17, motion blur: test_motion.sh has its
# own). A frame is
# bit-identical over array shapes, schedules, thread counts and transports
# (the 68000 image under qemu included); nodes without GT_OPT_DISTRIBUTED
# and the reference build are refused by name; the effects are what they
# claim (a penumbra, a blurred reflection, a blurred view through the pane:
# an edge that a point light, a mirror and clear glass leave sharp becomes
# wide); an area light below an array unit is its point light, gloss 0 is
# a mirror; --stats counts the shadow rays to area lights and the spread
# rays.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
W=40
H=32

shapes_identical() {
  local ref got bad= a s
  for s in scenes/penumbra.nff scenes/gloss.nff; do
    ref=$(render_md5 $s s_1x1 --array 1x1 --samples 4) || ref=failed
    for a in 3x3 10x10 2x2x2 4x4x4; do
      got=$(render_md5 $s "s_$a" --array $a --samples 4) || got="failed: $(head -c 200 "$T/err")"
      [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-$a"
    done
    # one sample a pixel, and through a lens
    ref=$(render_md5 $s s1_1x1 --array 1x1) || ref=failed
    got=$(render_md5 $s s1_10 --array 10x10) || got=failed
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-unsampled"
    ref=$(render_md5 $s sl_1x1 --array 1x1 --samples 4 --aperture 0.5 --focal-length 200) || ref=failed
    got=$(render_md5 $s sl_10 --array 4x4x4 --samples 4 --aperture 0.5 --focal-length 200) || got=failed
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-lens"
  done
  [ -z "$bad" ] && pass distributed_shapes_identical || fail distributed_shapes_identical "$bad"
}

schedules_threads_identical() {
  schedules_check distributed_schedules_threads_identical "scenes/penumbra.nff scenes/gloss.nff" --samples 4
}

transports_identical() {
  transports_check distributed_transports_identical "scenes/penumbra.nff scenes/gloss.nff" --samples 4
}

# the minimal image has no GT_OPT_DISTRIBUTED, the reference build none:
# both refused by name, before set-up, with no image
refused_without_it() {
  local bad= rc s
  for s in scenes/penumbra.nff scenes/gloss.nff; do
    if ! command -v qemu-m68k-static >/dev/null ||
      [ ! -f build/m68k-min/gridtrace-node-min.elf ]; then
      bad="qemu-m68k-static or the minimal image missing"
    else
      GRIDTRACE_NODE_PROGRAM=build/m68k-min/gridtrace-node-min.elf $GT render $s \
        -o "$T/min.png" --size 24x16 --quiet --array 2x2 --transport qemu 2>"$T/err"
      rc=$?
      { [ $rc -eq 2 ] && [ ! -e "$T/min.png" ] &&
        grep -q "node 0 .*GT_OPT_DISTRIBUTED=0); $s has" "$T/err"; } ||
        bad="$bad [min $(basename $s): exit $rc, $(head -c 200 "$T/err")]"
    fi
    $GT render $s -o "$T/ref.png" --size 24x16 --quiet --array 2x2 --reference 2>"$T/err"
    rc=$?
    { [ $rc -eq 2 ] && [ ! -e "$T/ref.png" ] &&
      grep -q "reference build has no distributed shading" "$T/err"; } ||
      bad="$bad [reference $(basename $s): exit $rc, $(head -c 200 "$T/err")]"
  done
  [ -z "$bad" ] && pass distributed_refused_without_it || fail distributed_refused_without_it "$bad"
}

# Scenes seen from straight above (64x64, 16 samples), each with one
# vertical edge between dark and bright: tests/tools/edge_width.py measures
# how many pixels wide it is.
edge_scenes() {
  local head='v
from 0 0 10
at 0 0 0
up 0 1 0
angle 40
hither 1
resolution 64 64'
  local quad='p 4
%s -6 %s\n%s -6 %s\n%s 6 %s\n%s 6 %s\n'
  # a floor lit from above, its light's shadow cast by a black sheet over
  # x < 0 higher than the eye (so the eye does not see it)
  local floor occluder
  floor="f 1 1 1 0.9 0 0 0 1
$(printf "$quad" -6 0 6 0 6 0 -6 0)"
  occluder="f 0 0 0 0 0 0 0 1
p 4
-30 -30 15
0 -30 15
0 30 15
-30 30 15"
  printf '%s\nb 0 0 0\nl 0 0 20\n%s\n%s\n' "$head" "$floor" "$occluder" >"$T/e_point.nff"
  printf '%s\nb 0 0 0\nls 0 0 20 0.3\n%s\n%s\n' "$head" "$floor" "$occluder" >"$T/e_sphere.nff"
  printf '%s\nb 0 0 0\nlr -0.3 -0.3 20  0.6 0 0  0 0.6 0\n%s\n%s\n' "$head" "$floor" \
    "$occluder" >"$T/e_rect.nff"
  # a mirror floor showing the white sky beside a black ceiling over x > 0
  local mirror ceiling
  mirror="f 1 1 1 0 0.9 0 0 1
$(printf "$quad" -6 0 6 0 6 0 -6 0)"
  ceiling="f 0 0 0 0 0 0 0 1
p 4
0 -30 12
30 -30 12
30 30 12
0 30 12"
  printf '%s\nb 1 1 1\n%s\n%s\n' "$head" "$mirror" "$ceiling" >"$T/e_mirror.nff"
  printf '%s\nb 1 1 1\ngloss 60\n%s\ngloss 0\n%s\n' "$head" "$mirror" "$ceiling" >"$T/e_gloss.nff"
  # a clear pane at height 5 over a black sheet on x > 0 and the white sky
  local sheet pane
  sheet="f 0 0 0 0 0 0 0 1
$(printf "$quad" 0 0 6 0 6 0 0 0)"
  pane="f 1 1 1 0 0 0 1 1
$(printf "$quad" -6 5 6 5 6 5 -6 5)"
  printf '%s\nb 1 1 1\n%s\n%s\n' "$head" "$sheet" "$pane" >"$T/e_clear.nff"
  printf '%s\nb 1 1 1\n%s\ntranslucency 60\n%s\n' "$head" "$sheet" "$pane" >"$T/e_frosted.nff"
}

effects_widen_edges() {
  local bad= s w
  edge_scenes
  declare -A width
  for s in point sphere rect mirror gloss clear frosted; do
    if $GT render "$T/e_$s.nff" -o "$T/e_$s.png" --samples 16 --quiet 2>"$T/err"; then
      width[$s]=$("$PY" tests/tools/edge_width.py "$T/e_$s.png" 2>&1)
    else
      width[$s]="failed: $(head -c 150 "$T/err")"
    fi
  done
  # sharp: at most 2 pixels; blurred: at least 6 (measured 8.8 to 12.8)
  for s in point mirror clear; do
    "$PY" -c "import sys; sys.exit(0 if float('${width[$s]}') <= 2 else 1)" 2>/dev/null ||
      bad="$bad $s-not-sharp(${width[$s]})"
  done
  for s in sphere rect gloss frosted; do
    "$PY" -c "import sys; sys.exit(0 if float('${width[$s]}') >= 6 else 1)" 2>/dev/null ||
      bad="$bad $s-not-blurred(${width[$s]})"
  done
  [ -z "$bad" ] && pass "distributed_effects_widen_edges (point ${width[point]}, sphere ${width[sphere]}, rect ${width[rect]}; mirror ${width[mirror]}, gloss ${width[gloss]}; clear ${width[clear]}, frosted ${width[frosted]})" ||
    fail distributed_effects_widen_edges "$bad"
}

# an area light smaller than an array unit is the point light at its place;
# 'gloss 0' and 'translucency 0' are a mirror and clear glass: the same
# image, and the same set-up bytes, as without them
degenerate_cases_are_the_plain_ones() {
  local bad= a b
  sed 's/^l 5 -4 7$/ls 5 -4 7 1e-7/' scenes/demo.nff >"$T/tiny.nff"
  grep -q '^ls 5 -4 7 1e-7' "$T/tiny.nff" || bad="$bad sed-failed"
  a=$(render_md5 scenes/demo.nff plain --samples 4 --stats "$T/plain.json") || a=failed
  b=$(render_md5 "$T/tiny.nff" tiny --samples 4) || b=failed
  [ "$a" = "$b" ] && [ "$a" != failed ] || bad="$bad tiny-light($a $b)"
  { echo "gloss 0"; echo "translucency 0"; cat scenes/demo.nff; } >"$T/zero.nff"
  b=$(render_md5 "$T/zero.nff" zero --samples 4 --stats "$T/zero.json") || b=failed
  [ "$a" = "$b" ] && [ "$a" != failed ] || bad="$bad gloss0($a $b)"
  # the same records: the bytes handed on, and the host line's set-up time
  a=$(json "$T/plain.json" "(d['setup'], d['timing']['setup_cycles'])" 2>/dev/null)
  b=$(json "$T/zero.json" "(d['setup'], d['timing']['setup_cycles'])" 2>/dev/null)
  [ -n "$a" ] && [ "$a" = "$b" ] || bad="$bad setup($a $b)"
  [ -z "$bad" ] && pass distributed_degenerate_cases_are_the_plain_ones ||
    fail distributed_degenerate_cases_are_the_plain_ones "$bad"
}

# a light too large for the array's fixed point: refused naming it, no image
too_large_refused() {
  local rc
  sed 's/^l 5 -4 7$/ls 5 -4 7 9/' scenes/demo.nff >"$T/big.nff"
  rm -f "$T/big.png"
  $GT render "$T/big.nff" -o "$T/big.png" --size 16x16 --quiet 2>"$T/err"
  rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$T/big.png" ] &&
    grep -q "big.nff: light 1 is too large for the array's fixed point (radius 9 scene units" "$T/err"; then
    pass distributed_too_large_refused
  else
    fail distributed_too_large_refused "exit $rc: $(head -c 200 "$T/err")"
  fi
}

# every effect at once: area lights, gloss, translucency, motion blur (the
# red sphere moving), fog, a lens and 4 samples per pixel; the same bits on
# every shape, and on the 68000 image
every_effect_at_once() {
  local ref got bad= a
  sed -e 's/^l 5 -4 7$/ls 5 -4 7 1.5/' \
    -e 's/^l -5 -3 5 0.9 0.85 0.8$/lr -6.4 -4.2 5  2.8 0 0  0 2.4 0  0.9 0.85 0.8/' \
    -e 's/^b 0.25 0.35 0.55$/b 0.25 0.35 0.55\nfog 0.8 0.8 0.85 0.08/' \
    -e 's/^s -1.45 0.3 0.85 0.85$/motion 0.6 0.3 0.2\ns -1.45 0.3 0.85 0.85\nmotion 0 0 0/' \
    scenes/gloss.nff >"$T/all.nff"
  [ "$(grep -c '^ls \|^lr \|^fog \|^gloss \|^translucency \|^motion ' "$T/all.nff")" -ge 9 ] ||
    bad="$bad scene-not-made"
  local opts="--samples 4 --aperture 0.5 --focal-length 200 --focus 6.2"
  # shellcheck disable=SC2086
  ref=$(render_md5 "$T/all.nff" all_1x1 --array 1x1 $opts) || ref=failed
  for a in 10x10 3x3 4x4x4; do
    # shellcheck disable=SC2086
    got=$(render_md5 "$T/all.nff" "all_$a" --array $a $opts --threads 2) || got=failed
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $a"
  done
  # shellcheck disable=SC2086
  ref=$(render_md5 "$T/all.nff" all_sim --array 2x2 --size 24x16 $opts) || ref=failed
  if command -v qemu-m68k-static >/dev/null && [ -f build/m68k/gridtrace-node.elf ]; then
    # shellcheck disable=SC2086
    got=$(render_md5 "$T/all.nff" all_68k --array 2x2 --size 24x16 $opts --transport qemu) ||
      got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad qemu($got)"
  else
    bad="$bad qemu-m68k-static-or-the-68000-image-missing"
  fi
  [ -z "$bad" ] && pass distributed_every_effect_at_once || fail distributed_every_effect_at_once "$bad"
}

stats_counts() {
  local out
  if ! $GT render scenes/penumbra.nff -o "$T/p.png" --size ${W}x$H --quiet --samples 4 \
    --stats "$T/p.json" 2>"$T/err" ||
    ! $GT render scenes/gloss.nff -o "$T/g.png" --size ${W}x$H --quiet --samples 4 \
      --stats "$T/g.json" 2>>"$T/err" ||
    ! $GT render scenes/demo.nff -o "$T/d.png" --size ${W}x$H --quiet --samples 4 \
      --stats "$T/d.json" 2>>"$T/err"; then
    fail distributed_stats "render failed: $(head -c 200 "$T/err")"
    return
  fi
  out=$("$PY" - "$T/p.json" "$T/g.json" "$T/d.json" <<'PYEOF'
import json, sys
p, g, d = (json.load(open(f)) for f in sys.argv[1:4])
bad = []
dp, dg = p.get('distributed', {}), g.get('distributed', {})
# every shadow ray of the penumbra scene aims at one of its two area lights
if (dp.get('sphere_lights'), dp.get('parallelogram_lights')) != (1, 1): bad.append('lights %r' % dp)
if dp.get('area_shadow_rays') != p['rays']['shadow'] or not p['rays']['shadow'] > 0:
    bad.append('area shadow rays %r of %r' % (dp.get('area_shadow_rays'), p['rays']['shadow']))
if dp.get('lobe_rays') != 0: bad.append('penumbra lobes %r' % dp)
# the gloss scene: floor (two tile materials), mirror sphere, pane
if dg.get('lobe_materials') != 4: bad.append('lobe materials %r' % dg)
if not 0 < dg.get('lobe_rays', 0) <= g['rays']['reflected'] + g['rays']['refracted']:
    bad.append('lobe rays %r of %r' % (dg, g['rays']))
if dg.get('area_shadow_rays') != 0: bad.append('gloss area rays %r' % dg)
if 'distributed' in d: bad.append('the demo reports distributed shading')
for s in (p, g):
    if s['packets'] != {'ray_bytes': 20, 'return_bytes': 10}: bad.append('packets %r' % s['packets'])
# an area light changes where shadow rays go, not how many: the demo's tree
for k in ('primary', 'shadow', 'reflected', 'refracted'):
    if k != 'shadow' and p['rays'][k] != d['rays'][k]:
        bad.append('rays.%s %r != %r' % (k, p['rays'][k], d['rays'][k]))
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass distributed_stats || fail distributed_stats "$out"
}

shapes_identical
schedules_threads_identical
transports_identical
refused_without_it
effects_widen_edges
degenerate_cases_are_the_plain_ones
too_large_refused
every_effect_at_once
stats_counts
