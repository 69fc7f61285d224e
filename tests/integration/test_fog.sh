#!/usr/bin/env bash
# Perlin's fog (docs/sampling.md, "Fog"): the NFF extension 'fog R G B
# density [base thickness]', constant fog and layered mist integrated
# analytically along each ray segment on the nodes. A fogged frame is
# bit-identical over array shapes, schedules, thread counts and transports
# (the 68000 image under qemu included); nodes without GT_OPT_FOG and the
# reference build are refused by name; denser fog is nearer the fog's
# colour; --stats reports the fog and its segments.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
W=40
H=32

shapes_identical() {
  local ref got bad= a s
  for s in scenes/fog.nff scenes/mist.nff; do
    ref=$(render_md5 $s f_1x1 --array 1x1) || ref=failed
    for a in 3x3 10x10 2x2x2 4x4x4; do
      got=$(render_md5 $s "f_$a" --array $a) || got="failed: $(head -c 200 "$T/err")"
      [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-$a"
    done
    # with samples and a lens too: each sample's eye ray through the fog
    ref=$(render_md5 $s fs_1x1 --array 1x1 --samples 4 --aperture 0.5 --focal-length 200) || ref=failed
    got=$(render_md5 $s fs_10 --array 10x10 --samples 4 --aperture 0.5 --focal-length 200) || got=failed
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $(basename $s)-samples-lens"
  done
  [ -z "$bad" ] && pass fog_shapes_identical || fail fog_shapes_identical "$bad"
}

schedules_threads_identical() {
  schedules_check fog_schedules_threads_identical scenes/mist.nff
}

transports_identical() {
  transports_check fog_transports_identical "scenes/fog.nff scenes/mist.nff"
}

# the minimal image has no GT_OPT_FOG, the reference build no fog: both refused by name
refused_without_fog() {
  local bad= rc
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k-min/gridtrace-node-min.elf ]; then
    bad="qemu-m68k-static or the minimal image missing"
  else
    GRIDTRACE_NODE_PROGRAM=build/m68k-min/gridtrace-node-min.elf $GT render scenes/fog.nff \
      -o "$T/min.png" --size 24x16 --quiet --array 2x2 --transport qemu 2>"$T/err"
    rc=$?
    { [ $rc -eq 2 ] && [ ! -e "$T/min.png" ] && grep -q "node 0 .*GT_OPT_FOG=0" "$T/err"; } ||
      bad="$bad [min: exit $rc, $(head -c 200 "$T/err")]"
  fi
  $GT render scenes/fog.nff -o "$T/ref.png" --size 24x16 --quiet --array 2x2 --reference 2>"$T/err"
  rc=$?
  { [ $rc -eq 2 ] && [ ! -e "$T/ref.png" ] && grep -q "reference build has no fog" "$T/err"; } ||
    bad="$bad [reference: exit $rc, $(head -c 200 "$T/err")]"
  [ -z "$bad" ] && pass fog_refused_without_it || fail fog_refused_without_it "$bad"
}

# denser fog is nearer its colour: the mean distance of the pixels from the
# fog colour falls as the density rises, and fog and mist both change the
# picture; a fog too thin or too dense for the fixed point is refused
density_and_picture() {
  local bad= d out
  render_md5 scenes/demo.nff clear >/dev/null || bad="$bad clear-failed"
  for d in 0.05 0.2 0.8; do
    sed "s/^fog .*/fog 0.8 0.8 0.85 $d/" scenes/fog.nff >"$T/fog_$d.nff"
    render_md5 "$T/fog_$d.nff" "d_$d" >/dev/null || bad="$bad render-$d"
  done
  render_md5 scenes/mist.nff mist >/dev/null || bad="$bad mist-failed"
  out=$("$PY" - "$T" <<'PYEOF'
import sys
sys.path.insert(0, 'bench/sampling')
import pngs
t = sys.argv[1]
def dist(name):  # mean |pixel - fog colour| over the picture, 8-bit levels
    w, h, rows = pngs.read(t + '/' + name + '.png')
    px = b''.join(rows)
    fog = (204, 204, 217)
    return sum(abs(px[i] - fog[i % 3]) for i in range(len(px))) / len(px)
d = [dist(n) for n in ('clear', 'd_0.05', 'd_0.2', 'd_0.8')]
bad = []
if not d[0] > d[1] > d[2] > d[3]: bad.append('not nearer the fog colour: %r' % d)
if pngs.rms(t + '/mist.png', t + '/clear.png') < 1: bad.append('mist changed nothing')
if pngs.rms(t + '/mist.png', t + '/d_0.2.png') < 1: bad.append('mist is the constant fog')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] || bad="$bad $out"
  for d in 1e-9 1e9; do
    sed "s/^fog .*/fog 0.8 0.8 0.85 $d/" scenes/fog.nff >"$T/fx.nff"
    rm -f "$T/fx.png"
    $GT render "$T/fx.nff" -o "$T/fx.png" --size ${W}x$H --quiet 2>"$T/err"
    rc=$?
    { [ $rc -eq 2 ] && [ ! -e "$T/fx.png" ] && grep -q "fx.nff: fog density .* is too .* per scene unit here" "$T/err"; } ||
      bad="$bad [density $d: exit $rc $(head -c 150 "$T/err")]"
  done
  [ -z "$bad" ] && pass fog_density_and_picture || fail fog_density_and_picture "$bad"
}

stats_counts() {
  local out
  $GT render scenes/mist.nff -o "$T/st.png" --size ${W}x$H --quiet --stats "$T/st.json" \
    2>"$T/err" && $GT render scenes/demo.nff -o "$T/st0.png" --size ${W}x$H --quiet \
    --stats "$T/st0.json" 2>>"$T/err" || {
    fail fog_stats "render failed: $(head -c 200 "$T/err")"
    return
  }
  out=$("$PY" - "$T/st.json" "$T/st0.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
p = json.load(open(sys.argv[2]))
f = d.get('fog', {})
r, c = d['rays'], d['ray_ends']
bad = []
if (f.get('kind'), f.get('density'), f.get('base'), f.get('thickness')) != ('layered', 0.9, 0.2, 0.9):
    bad.append('what %r' % f)
want = r['primary'] - c['eye_missed_scene'] + r['reflected'] + r['refracted']
if f.get('fogged_segments') != want or not want > 0: bad.append('segments %r, want %r' % (f, want))
if d['packets'] != {'ray_bytes': 20, 'return_bytes': 10}: bad.append('packets %r' % d['packets'])
if 'fog' in p: bad.append('clear air reports fog')
# the fog changes light, not the rays: the same tree of rays as in clear air
for k in ('primary', 'shadow', 'reflected', 'refracted'):
    if r[k] != p['rays'][k]: bad.append('rays.%s %r != %r' % (k, r[k], p['rays'][k]))
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass fog_stats || fail fog_stats "$out"
}

shapes_identical
schedules_threads_identical
transports_identical
refused_without_fog
density_and_picture
stats_counts
