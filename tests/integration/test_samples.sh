#!/usr/bin/env bash
# Stochastic sampling (docs/sampling.md): --samples, --sampler, --filter.
# A sampled frame is bit-identical over array shapes, schedules, thread
# counts and transports (the 68000 image under qemu included); --samples 1
# is the frame of before, byte for byte; bad values are refused with exit 2
# and no image; the counts in --stats are the ones asked for.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
S=scenes/demo.nff
W=40
H=32

# one render of $S; $1 the output's name, the rest options; "" on failure
render() { render_md5 "$S" "$@"; }

shapes_identical() {
  local ref got bad=
  ref=$(render s16_1x1 --samples 16 --array 1x1) || {
    fail samples16_shapes_identical "1x1: $(head -c 300 "$T/err")"
    return
  }
  for a in 2x2 10x10 2x2x2 4x4x4; do
    got=$(render "s16_$a" --samples 16 --array $a) || got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] || bad="$bad $a($got)"
  done
  # and sampling changed the picture (the edges are smoother)
  [ "$(render s1 --array 10x10)" != "$ref" ] || bad="$bad same-as-one-sample"
  [ -z "$bad" ] && pass samples16_shapes_identical || fail samples16_shapes_identical "$bad"
}

# filters wider than a pixel: the aprons of neighbouring home nodes overlap
filters_identical() {
  local ref got bad=
  for f in tent gaussian mitchell; do
    ref=$(render "f_${f}_1" --samples 9 --filter $f --array 1x1) || ref=failed
    for a in 3x3 10x10 2x2x2; do
      got=$(render "f_${f}_$a" --samples 9 --filter $f --array $a) || got=failed
      [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad $f-$a"
    done
  done
  [ -z "$bad" ] && pass samples_filters_shapes_identical ||
    fail samples_filters_shapes_identical "$bad"
}

schedules_threads_identical() {
  local ref got bad=
  ref=$(render st_rr --samples 16 --filter mitchell --threads 1) || ref=failed
  for opts in "--threads 2" "--schedule random --seed 7" "--schedule random --seed 11 --threads 2"; do
    # shellcheck disable=SC2086
    got=$(render st_x --samples 16 --filter mitchell $opts) || got=failed
    [ "$got" = "$ref" ] && [ "$ref" != failed ] || bad="$bad [$opts]"
  done
  [ -z "$bad" ] && pass samples16_schedules_threads_identical ||
    fail samples16_schedules_threads_identical "$bad"
}

native_identical() {
  local ref got
  ref=$(render n_sim --samples 16 --filter tent --array 2x2) || ref=failed
  got=$(render n_nat --samples 16 --filter tent --array 2x2 --transport native) ||
    got="failed: $(head -c 200 "$T/err")"
  [ "$got" = "$ref" ] && pass samples16_native_identical ||
    fail samples16_native_identical "sim $ref, native $got"
}

qemu_identical() {
  local ref got
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k/gridtrace-node.elf ]; then
    fail samples_qemu_identical "qemu-m68k-static or the 68000 image missing (make deps firmware)"
    return
  fi
  ref=$($GT render $S -o "$T/q_sim.png" --size 24x16 --quiet --array 2x2 --samples 4 \
    --filter mitchell 2>"$T/err" && md5 "$T/q_sim.png") || ref=failed
  got=$($GT render $S -o "$T/q_68k.png" --size 24x16 --quiet --array 2x2 --samples 4 \
    --filter mitchell --transport qemu 2>"$T/err" && md5 "$T/q_68k.png") ||
    got="failed: $(head -c 200 "$T/err")"
  [ "$got" = "$ref" ] && pass samples_qemu_identical ||
    fail samples_qemu_identical "sim $ref, 68000 $got"
}

# the minimal image has no GT_OPT_SAMPLES: refused before set-up, naming node and feature
min_image_refuses() {
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k-min/gridtrace-node-min.elf ]; then
    fail samples_min_image_refused "qemu-m68k-static or the minimal image missing"
    return
  fi
  GRIDTRACE_NODE_PROGRAM=build/m68k-min/gridtrace-node-min.elf $GT render $S -o "$T/min.png" \
    --size 24x16 --quiet --array 2x2 --samples 4 --transport qemu 2>"$T/err"
  local rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$T/min.png" ] && grep -q "node 0 .*GT_OPT_SAMPLES=0" "$T/err"; then
    pass samples_min_image_refused
  else
    fail samples_min_image_refused "exit $rc, $(head -c 300 "$T/err")"
  fi
}

# --samples 1 (and no sampler or filter) is the frame of before, stats too
one_sample_unchanged() {
  local bad=
  $GT render $S -o "$T/u0.png" --size ${W}x$H --quiet --stats "$T/u0.json" &&
    $GT render $S -o "$T/u1.png" --size ${W}x$H --quiet --samples 1 --stats "$T/u1.json" ||
    bad="render failed"
  cmp -s "$T/u0.png" "$T/u1.png" || bad="$bad png-differs"
  local k
  for k in "d['rays']" "d['counts']" "d['packets']" "d['ray_ends']" "d['pixel_readback_bytes']" \
    "'sampling' in d"; do
    [ "$(json "$T/u0.json" "$k")" = "$(json "$T/u1.json" "$k")" ] || bad="$bad $k"
  done
  [ "$(json "$T/u1.json" "'sampling' in d")" = False ] || bad="$bad sampling-reported"
  # one sample through the sampled path (subpixel packets, weights, SUMS):
  # the pixel centre with weight exactly 1.0, so the very same picture
  [ "$(render u_reg --samples 1 --sampler regular)" = "$(md5 "$T/u0.png")" ] ||
    bad="$bad sampled-path-differs"
  [ -z "$bad" ] && pass samples1_unchanged || fail samples1_unchanged "$bad"
}

# the samplers differ; jittered 16 is not the regular 4x4 grid
samplers_differ() {
  local j r u
  j=$(render sj --samples 16) && r=$(render sr --samples 16 --sampler regular) &&
    u=$(render su --samples 16 --sampler random) || {
    fail samplers_differ "render failed: $(head -c 200 "$T/err")"
    return
  }
  [ "$j" != "$r" ] && [ "$j" != "$u" ] && [ "$r" != "$u" ] && pass samplers_differ ||
    fail samplers_differ "jittered $j regular $r random $u"
}

stats_counts() {
  local out
  $GT render $S -o "$T/st.png" --size ${W}x$H --quiet --samples 16 --filter tent \
    --stats "$T/st.json" 2>"$T/err" || {
    fail samples_stats "render failed: $(head -c 200 "$T/err")"
    return
  }
  out=$("$PY" - "$T/st.json" $W $H <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
s = d['sampling']
n = int(sys.argv[2]) * int(sys.argv[3])
bad = []
if s['samples_per_pixel'] != 16: bad.append('samples_per_pixel %r' % s['samples_per_pixel'])
if s['eye_rays'] != 16 * n: bad.append('eye_rays %r' % s['eye_rays'])
if d['rays']['primary'] != 16 * n or d['counts']['eye'] != 16 * n: bad.append('primary')
if (s['sampler'], s['filter'], s['filter_radius']) != ('jittered', 'tent', 1): bad.append('what')
if d['packets'] != {'ray_bytes': 20, 'return_bytes': 10}: bad.append('packets %r' % d['packets'])
# every pixel once in a tile, and the aprons: more than the image, less than 3x
if not n < s['sums_pixels'] < 3 * n: bad.append('sums_pixels %r' % s['sums_pixels'])
if d['pixel_readback_bytes'] < 12 * s['sums_pixels']: bad.append('readback bytes')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass samples_stats || fail samples_stats "$out"
}

bad_values_refused() {
  local bad= args rc
  while IFS= read -r args; do
    [ -n "$args" ] || continue
    rm -f "$T/bad.png"
    # shellcheck disable=SC2086
    $GT render $S -o "$T/bad.png" --size ${W}x$H --quiet $args 2>"$T/err"
    rc=$?
    opt=${args%% *}
    if [ $rc -ne 2 ] || [ -e "$T/bad.png" ] || ! grep -q -- "$opt" "$T/err"; then
      bad="$bad [$args: exit $rc $(head -c 100 "$T/err")]"
    fi
  done <<'EOF'
--samples 0
--samples 2
--samples 15
--samples 1089
--samples -4
--samples x
--samples
--sampler stratified
--sampler
--filter lanczos
--filter
--sampler random --filter tent
--samples 4 --reference
EOF
  # the 12-bit subpixel fields: 300 x 16 > 4096
  rm -f "$T/bad.png"
  $GT render $S -o "$T/bad.png" --size 300x20 --quiet --samples 256 2>"$T/err"
  rc=$?
  { [ $rc -eq 2 ] && [ ! -e "$T/bad.png" ] && grep -q -- "--samples 256" "$T/err"; } ||
    bad="$bad [300 wide at 256 samples: exit $rc]"
  [ -z "$bad" ] && pass samples_bad_values_refused || fail samples_bad_values_refused "$bad"
}

# Cook's claim on his comb: 16 jittered samples are nearer a 256-sample
# reference than 16 uniformly random ones (deterministic: the random
# numbers are a function of pixel and sample)
jittered_beats_random() {
  local c=scenes/comb.nff out
  $GT render $c -o "$T/cref.png" --quiet --samples 256 --array 4x4 &&
    $GT render $c -o "$T/cj.png" --quiet --samples 16 --array 4x4 &&
    $GT render $c -o "$T/cr.png" --quiet --samples 16 --sampler random --array 4x4 || {
    fail samples_jittered_beats_random "render failed"
    return
  }
  out=$("$PY" - "$T" <<'PYEOF'
import sys
sys.path.insert(0, 'bench/sampling')
import pngs
t = sys.argv[1]
j, r = pngs.rms(t + '/cj.png', t + '/cref.png'), pngs.rms(t + '/cr.png', t + '/cref.png')
print('ok' if j < 0.8 * r else 'jittered %.3f random %.3f' % (j, r))
PYEOF
  )
  [ "$out" = ok ] && pass samples_jittered_beats_random || fail samples_jittered_beats_random "$out"
}

jittered_beats_random
shapes_identical
filters_identical
schedules_threads_identical
native_identical
qemu_identical
min_image_refuses
one_sample_unchanged
samplers_differ
stats_counts
bad_values_refused
