#!/usr/bin/env bash
# Motion blur (docs/sampling.md, "Motion blur"): the NFF extension 'motion
# DX DY DZ'; a moving surface is tested where it is at its ray's instant
# (Cook's jittered magic square) and stored wherever its swept box
# reaches. A moving frame (spheres, polygons, smooth patches and cones that
# cross the nodes' volumes) is bit-identical over array shapes, schedules,
# thread counts and transports (the 68000 image under qemu included); the
# minimal image is refused by name; the reference build blurs too, near
# the fixed point; a moving sphere's picture is the smear its motion
# averages to; a scene without motion sends what it sent before and a
# moving surface travels in a MOTION record around its own; bad scenes are
# refused naming file and line; --stats reports the motion.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
W=40
H=32

# every kind of surface moving across the nodes' volumes: a box of
# polygons, a smooth patch, a cone, a sphere; a still floor; a light
cat >"$T/mixed.nff" <<'EOF'
v
from 0 -9 5
at 0 0 0.5
up 0 0 1
angle 40
hither 1
resolution 40 32
b 0.2 0.25 0.35
l 3 -5 8
f 0.7 0.7 0.7 0.8 0.1 10 0 1
p 4
-4 -4 0
4 -4 0
4 4 0
-4 4 0
f 0.9 0.3 0.2 0.7 0.3 30 0 1
motion 2.5 0.5 0
p 4
-3 -1 0.01
-2 -1 0.01
-2 -1 1
-3 -1 1
p 4
-2 -1 0.01
-2 0 0.01
-2 0 1
-2 -1 1
p 4
-3 -1 1
-2 -1 1
-2 0 1
-3 0 1
f 0.3 0.8 0.3 0.7 0.3 30 0 1
motion -1 2 0.5
pp 3
1 -2 0.5 0 -1 0.3
2.5 -2 0.5 0.3 -1 0.3
1.7 -2 2 0 -1 1
f 0.3 0.4 0.9 0.7 0.3 30 0 1
motion 0 3 0
c 2.5 -1 0 0.6 2.5 -1 1.5 0.2
f 0.9 0.9 0.5 0.3 0.6 50 0 1
motion -3 1 0.3
s 1 1 0.6 0.6
motion 0 0 0
f 0.9 0.9 0.9 0.2 0.7 80 0 1
s -1.5 2 0.9 0.9
EOF

shapes_identical() {
  local ref got bad= a s k
  for s in scenes/motion.nff "$T/mixed.nff"; do
    for k in 1 4; do
      ref=$(render_md5 $s "m_1x1_$k" --array 1x1 --samples $k --node-ram 1048576) || ref=failed
      for a in 3x3 10x10 2x2x2 4x4x4; do
        got=$(render_md5 $s "m_${a}_$k" --array $a --samples $k) ||
          got="failed: $(head -c 200 "$T/err")"
        [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-$a-samples-$k"
      done
    done
  done
  # the scene does move: its picture is not the still one's
  sed '/^motion/d' scenes/motion.nff >"$T/still.nff"
  got=$(render_md5 "$T/still.nff" still --array 3x3) || got=failed
  [ "$got" != "$(md5 "$T/m_3x3_1.png")" ] || bad="$bad the-motion-changes-nothing"
  [ -z "$bad" ] && pass motion_shapes_identical || fail motion_shapes_identical "$bad"
}

schedules_threads_identical() {
  schedules_check motion_schedules_threads_identical "$T/mixed.nff" --samples 4
}

transports_identical() {
  transports_check motion_transports_identical "scenes/motion.nff $T/mixed.nff" --samples 4
}

# the minimal image has no GT_OPT_MOTION: refused by name, before set-up
refused_without_motion() {
  local bad= rc
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k-min/gridtrace-node-min.elf ]; then
    bad="qemu-m68k-static or the minimal image missing"
  else
    GRIDTRACE_NODE_PROGRAM=build/m68k-min/gridtrace-node-min.elf $GT render scenes/motion.nff \
      -o "$T/min.png" --size 24x16 --quiet --array 2x2 --transport qemu 2>"$T/err"
    rc=$?
    { [ $rc -eq 2 ] && [ ! -e "$T/min.png" ] &&
      grep -q "node 0 .*built without motion blur (GT_OPT_MOTION=0); scenes/motion.nff has surfaces that move" "$T/err"; } ||
      bad="$bad [min: exit $rc, $(head -c 200 "$T/err")]"
  fi
  [ -z "$bad" ] && pass motion_refused_without_it || fail motion_refused_without_it "$bad"
}

# The double reference blurs the same instants: bit-identical over its
# shapes, and near the fixed point's picture (PSNR, one sample per pixel:
# a moving edge moves by the rounding of its displacement, so the odd
# pixel at an edge flips; printed for docs/sampling.md)
reference_near_fixed() {
  local bad= a got ref out p
  ref=$(render_md5 scenes/motion.nff r_1x1 --reference --array 1x1 --node-ram 16777216) || ref=failed
  for a in 3x3 10x10; do
    got=$(render_md5 scenes/motion.nff "r_$a" --reference --array $a) ||
      got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad reference-$a($got)"
  done
  render_md5 scenes/motion.nff r_fx --array 10x10 >/dev/null || bad="$bad fixed-failed"
  out=$($DIFF "$T/r_fx.png" "$T/r_10x10.png")
  p=$(echo "$out" | sed -n 's/.*psnr=\([0-9.inf]*\).*/\1/p')
  echo "  scenes/motion.nff ${W}x$H, fixed against double: $out"
  [ "$p" = inf ] || awk -v p="$p" 'BEGIN { exit !(p >= 35) }' || bad="$bad PSNR $p dB < 35 dB"
  [ -z "$bad" ] && pass motion_reference_near_fixed || fail motion_reference_near_fixed "$bad"
}

# A white sphere of radius 1 (ambient light only, on black) moving 4 units
# along x, seen from above: a point of its path's middle is covered half
# the shutter, and the picture there is half white (the box filter in time
# averages); at the path's ends the cover ramps down; the still sphere
# covers only its own disc. 64 samples per pixel.
smear_is_the_average() {
  local out
  cat >"$T/cov.nff" <<'EOF'
v
from 2 0 20
at 2 0 0
up 0 1 0
angle 20
hither 1
resolution 64 64
b 0 0 0
f 1 1 1 1 0 0 0 1
motion 4 0 0
s 0 0 0 1
EOF
  sed '/^motion/d' "$T/cov.nff" >"$T/cov_still.nff"
  $GT render "$T/cov.nff" -o "$T/cov.png" --samples 64 --ambient 1 --quiet 2>"$T/err" &&
    $GT render "$T/cov_still.nff" -o "$T/cov_still.png" --samples 64 --ambient 1 --quiet \
      2>>"$T/err" || {
    fail motion_smear_is_the_average "render failed: $(head -c 200 "$T/err")"
    return
  }
  out=$("$PY" - "$T" <<'PYEOF'
import sys
sys.path.insert(0, 'bench/sampling')
import pngs
t = sys.argv[1]
def row(name):  # the red channel of the middle row, and of the rows 2 above and below
    w, h, rows = pngs.read(t + '/' + name + '.png')
    return [[rows[y][3 * x] for x in range(w)] for y in (h // 2 - 2, h // 2, h // 2 + 2)]
m, s = row('cov'), row('cov_still')
# 64 pixels span 7.05 scene units: x = 2 + (i + 0.5 - 32) * 7.05 / 64
xs = [2 + (i + 0.5 - 32) * 7.05 / 64 for i in range(64)]
mid = [i for i in range(64) if 1.3 <= xs[i] <= 2.7]
bad = []
for r in m:
    vals = [r[i] for i in mid]
    mean = sum(vals) / len(vals)
    if not 118 <= mean <= 138 or min(vals) < 100 or max(vals) > 156:
        bad.append('the path\'s middle is not half covered: mean %.1f, %d..%d' % (mean, min(vals), max(vals)))
# the ramps: the cover rises over the start of the path and falls over its end
r = m[1]
start = [r[i] for i in range(64) if -0.8 <= xs[i] <= 0.8]
end = [r[i] for i in range(64) if 3.2 <= xs[i] <= 4.8]
if not (start[0] < start[len(start) // 2] < start[-1] and end[0] > end[len(end) // 2] > end[-1]):
    bad.append('no ramps at the ends: %r %r' % (start, end))
if max(r[i] for i in range(64) if xs[i] < -1.1 or xs[i] > 5.1) > 0:
    bad.append('light outside the swept path')
# the still sphere: its disc full white, nothing past x = 1
if min(s[1][i] for i in range(64) if abs(xs[i]) < 0.8) < 250 or max(s[1][i] for i in mid) > 0:
    bad.append('the still sphere is not where it stands')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass motion_smear_is_the_average || fail motion_smear_is_the_average "$out"
}

# A scene without motion sends what it did before: 'motion 0 0 0' lines
# change no host message (the same trace, byte for byte) and no pixel; a
# scene that moves sends each moving surface to the first node of its swept
# box in a MOTION record (0xCA: its end point, then its own record), the
# still ones as before.
still_scene_unchanged() {
  local bad= a b n
  awk 'NR == 13 { print "motion 0 0 0" } { print } /^s / { print "motion 0 0 0" }' \
    scenes/demo.nff >"$T/demo_m0.nff"
  a=$(render_md5 scenes/demo.nff d0 --array 2x2 --trace-host "$T/tr0") || a=failed
  b=$(render_md5 "$T/demo_m0.nff" d1 --array 2x2 --trace-host "$T/tr1") || b=failed
  [ "$a" = "$b" ] && [ "$a" != failed ] || bad="$bad image($a $b)"
  for f in "$T"/tr0/*; do
    cmp -s "$f" "$T/tr1/$(basename "$f")" || bad="$bad trace-$(basename "$f")"
  done
  render_md5 scenes/motion.nff d2 --array 2x2 --trace-host "$T/tr2" >/dev/null || bad="$bad motion-failed"
  out=$("$PY" - "$T/tr0" "$T/tr2" <<'PYEOF'
import glob, sys
def msgs(path):
    b, i, out = open(path, 'rb').read(), 0, []
    while i < len(b):
        n = b[i] << 8 | b[i + 1]
        out.append(b[i + 2:i + 2 + n])
        i += 2 + n
    return out
bad = []
for d, moving in ((sys.argv[1], 0), (sys.argv[2], 3)):
    surf = [x for f in glob.glob(d + '/node-*.to') for x in msgs(f) if x[0] == 0x05]
    wrapped = [x for x in surf if x[1] == 0xCA]
    if len(wrapped) != moving or any(x[8] != 0xC1 for x in wrapped):
        bad.append('%s: %d MOTION records %r' % (d, len(wrapped), [x[:9].hex() for x in wrapped]))
    # the sphere's record inside, and the end point its centre moved
    for x in wrapped:
        end = [x[2 + 2 * a] << 8 | x[3 + 2 * a] for a in range(3)]
        c = [x[14 + 2 * a] << 8 | x[15 + 2 * a] for a in range(3)]
        if end == c:
            bad.append('a MOTION record that does not move')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] || bad="$bad $out"
  [ -z "$bad" ] && pass motion_still_scene_unchanged || fail motion_still_scene_unchanged "$bad"
}

# refused with exit 2, the file and line named, no picture: a moving
# polygon of 253 vertices (its MOTION record would pass the longest record
# a node takes); one of 252 moves
bad_scenes() {
  local bad= rc
  {
    printf 'v\nfrom 0 -9 5\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n'
    printf 'f 1 1 1 1 0 1 0 1\nmotion 0.5 0 0\np 253\n'
    "$PY" -c "import math
for k in range(253): print(math.cos(2 * math.pi * k / 253), math.sin(2 * math.pi * k / 253), 0)"
  } >"$T/poly253.nff"
  rm -f "$T/poly253.png"
  $GT render "$T/poly253.nff" -o "$T/poly253.png" --size 16x16 --quiet 2>"$T/err"
  rc=$?
  { [ $rc -eq 2 ] && [ ! -e "$T/poly253.png" ] &&
    grep -q "^gridtrace: $T/poly253.nff:10: a moving polygon has at most 252 vertices, this one 253" "$T/err"; } ||
    bad="$bad [poly253: exit $rc, $(head -c 200 "$T/err")]"
  sed '$d' "$T/poly253.nff" | sed 's/^p 253$/p 252/' >"$T/poly252.nff"
  $GT render "$T/poly252.nff" -o "$T/poly252.png" --size 16x16 --quiet 2>"$T/err" ||
    bad="$bad [poly252 refused: $(head -c 200 "$T/err")]"
  $GT render "$T/poly252.nff" -o "$T/poly252r.png" --size 16x16 --quiet --reference 2>"$T/err" ||
    bad="$bad [poly252 refused by the reference: $(head -c 200 "$T/err")]"
  [ -z "$bad" ] && pass motion_bad_scenes || fail motion_bad_scenes "$bad"
}

stats_counts() {
  local out
  $GT render "$T/mixed.nff" -o "$T/st.png" --size ${W}x$H --quiet --stats "$T/st.json" \
    2>"$T/err" && $GT render scenes/demo.nff -o "$T/st0.png" --size ${W}x$H --quiet \
    --stats "$T/st0.json" 2>>"$T/err" || {
    fail motion_stats "render failed: $(head -c 200 "$T/err")"
    return
  }
  out=$("$PY" - "$T/st.json" "$T/st0.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
p = json.load(open(sys.argv[2]))
m = d.get('motion', {})
bad = []
# 3 box faces, 1 patch, 1 cone, 1 sphere move
if m != {'moving_surfaces': 6}:
    bad.append('motion %r' % m)
if d['packets'] != {'ray_bytes': 20, 'return_bytes': 10}: bad.append('packets %r' % d['packets'])
if 'motion' in p: bad.append('a still scene reports motion')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass motion_stats || fail motion_stats "$out"
}

shapes_identical
schedules_threads_identical
transports_identical
refused_without_motion
reference_near_fixed
smear_is_the_average
still_scene_unchanged
bad_scenes
stats_counts
