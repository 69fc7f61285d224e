#!/usr/bin/env bash
# Depth of field (docs/sampling.md, "Depth of field"): --aperture,
# --focal-length, --focus. The lens points come from the counter-based
# generator keyed on pixel and sample, so a frame through the lens is
# bit-identical over array shapes, schedules, thread counts and transports
# (the 68000 image under qemu included); a pinhole frame is the frame of
# before; the nodes without GT_OPT_DOF are refused by name; bad values are
# refused with exit 2 and no image; --stats counts the lens rays.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
S=scenes/demo.nff
W=40
H=32
LENS="--aperture 0.25 --focal-length 200 --focus 6"

# one render of $S; $1 the output's name, the rest options; "" on failure
render() { render_md5 "$S" "$@"; }

shapes_identical() {
  local ref got bad= a
  # shellcheck disable=SC2086
  ref=$(render l_1x1 $LENS --samples 4 --array 1x1) || {
    fail dof_shapes_identical "1x1: $(head -c 300 "$T/err")"
    return
  }
  for a in 3x3 10x10 2x2x2 4x4x4; do
    # shellcheck disable=SC2086
    got=$(render "l_$a" $LENS --samples 4 --array $a) || got="failed: $(head -c 200 "$T/err")"
    [ "$got" = "$ref" ] || bad="$bad $a($got)"
  done
  # one lens point per pixel (no --samples): the unsampled path through the lens
  # shellcheck disable=SC2086
  ref=$(render l1_1x1 $LENS --array 1x1) || ref=failed
  # shellcheck disable=SC2086
  [ "$(render l1_10 $LENS --array 10x10)" = "$ref" ] && [ "$ref" != failed ] || bad="$bad one-sample"
  [ -z "$bad" ] && pass dof_shapes_identical || fail dof_shapes_identical "$bad"
}

schedules_threads_identical() {
  # shellcheck disable=SC2086
  schedules_check dof_schedules_threads_identical "$S" $LENS --samples 4 --filter tent
}

transports_identical() {
  # shellcheck disable=SC2086
  transports_check dof_transports_identical "$S" $LENS --samples 4
}

# the minimal image has no GT_OPT_DOF: refused before set-up, naming node and feature
min_image_refuses() {
  if ! command -v qemu-m68k-static >/dev/null || [ ! -f build/m68k-min/gridtrace-node-min.elf ]; then
    fail dof_min_image_refused "qemu-m68k-static or the minimal image missing"
    return
  fi
  # shellcheck disable=SC2086
  GRIDTRACE_NODE_PROGRAM=build/m68k-min/gridtrace-node-min.elf $GT render $S -o "$T/min.png" \
    --size 24x16 --quiet --array 2x2 $LENS --transport qemu 2>"$T/err"
  local rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$T/min.png" ] && grep -q "node 0 .*GT_OPT_DOF=0" "$T/err"; then
    pass dof_min_image_refused
  else
    fail dof_min_image_refused "exit $rc, $(head -c 300 "$T/err")"
  fi
}

# the lens blurs what lies off the plane in focus: focused on the scene the
# picture is nearer the pinhole's than focused far behind it, and both
# differ from it; an OBJ scene takes the same options
lens_changes_picture() {
  local bad= pin near far
  pin=$(render p_pin --samples 4) && near=$(render p_near --samples 4 $LENS) &&
    far=$(render p_far --samples 4 --aperture 0.25 --focal-length 200 --focus 100) || {
    fail dof_changes_picture "render failed: $(head -c 200 "$T/err")"
    return
  }
  [ "$pin" != "$near" ] && [ "$pin" != "$far" ] && [ "$near" != "$far" ] || bad="$bad same"
  out=$("$PY" - "$T" <<'PYEOF'
import sys
sys.path.insert(0, 'bench/sampling')
import pngs
t = sys.argv[1]
n, f = pngs.rms(t + '/p_near.png', t + '/p_pin.png'), pngs.rms(t + '/p_far.png', t + '/p_pin.png')
print('ok' if n < f else 'near %.3f far %.3f' % (n, f))
PYEOF
  )
  [ "$out" = ok ] || bad="$bad $out"
  local o=tests/obj_good/cube.obj v="--view 3,2,4:0,0,0"
  # shellcheck disable=SC2086
  $GT render $o -o "$T/o_pin.png" --size 32x32 --quiet $v &&
    $GT render $o -o "$T/o_l1.png" --size 32x32 --quiet $v --aperture 0.05 --focal-length 100 \
      --focus 2 --array 1x1 &&
    $GT render $o -o "$T/o_l10.png" --size 32x32 --quiet $v --aperture 0.05 --focal-length 100 \
      --focus 2 --array 10x10 2>"$T/err" || bad="$bad obj-render-failed($(head -c 200 "$T/err"))"
  cmp -s "$T/o_l1.png" "$T/o_l10.png" || bad="$bad obj-shapes-differ"
  cmp -s "$T/o_pin.png" "$T/o_l1.png" && bad="$bad obj-lens-no-effect"
  [ -z "$bad" ] && pass dof_changes_picture || fail dof_changes_picture "$bad"
}

stats_counts() {
  local out
  # shellcheck disable=SC2086
  $GT render $S -o "$T/st.png" --size ${W}x$H --quiet --samples 4 $LENS \
    --stats "$T/st.json" 2>"$T/err" || {
    fail dof_stats "render failed: $(head -c 200 "$T/err")"
    return
  }
  # shellcheck disable=SC2086
  $GT render $S -o "$T/st0.png" --size ${W}x$H --quiet --stats "$T/st0.json" 2>"$T/err" || {
    fail dof_stats "pinhole render failed: $(head -c 200 "$T/err")"
    return
  }
  out=$("$PY" - "$T/st.json" "$T/st0.json" $W $H <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
p = json.load(open(sys.argv[2]))
n = int(sys.argv[3]) * int(sys.argv[4])
bad = []
l = d.get('dof', {})
if l.get('lens_rays') != 4 * n or d['rays']['primary'] != 4 * n: bad.append('lens_rays %r' % l)
if (l.get('aperture'), l.get('focal_length_mm'), l.get('focus')) != (0.25, 200, 6): bad.append('what %r' % l)
if abs(l.get('lens_diameter', 0) - 0.8) > 1e-9: bad.append('diameter %r' % l)
if not l.get('lens_radius_array_units', 0) > 0: bad.append('radius')
if d['packets'] != {'ray_bytes': 20, 'return_bytes': 10}: bad.append('packets %r' % d['packets'])
if 'dof' in p: bad.append('pinhole reports dof')
print(' '.join(bad) or 'ok')
PYEOF
  )
  [ "$out" = ok ] && pass dof_stats || fail dof_stats "$out"
}

bad_values_refused() {
  local bad= args rc opt
  while IFS= read -r args; do
    [ -n "$args" ] || continue
    rm -f "$T/bad.png"
    opt=${args%%|*}
    args=${args#*|}
    # shellcheck disable=SC2086
    $GT render $S -o "$T/bad.png" --size ${W}x$H --quiet $args 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || [ -e "$T/bad.png" ] || ! grep -q -- "$opt" "$T/err"; then
      bad="$bad [$args: exit $rc $(head -c 100 "$T/err")]"
    fi
  done <<'EOF'
--aperture|--aperture 0
--aperture|--aperture -2
--aperture|--aperture f2
--aperture|--aperture
--aperture|--aperture inf
--focal-length|--aperture 2 --focal-length 0
--focal-length|--aperture 2 --focal-length 35mm
--focus|--aperture 2 --focus -1
--focus|--aperture 2 --focus nan
--focal-length|--focal-length 50
--focus|--focus 3
--aperture|--aperture 2 --reference
--focus|--aperture 2 --focal-length 50 --focus 0.04
--aperture|--aperture 100000
EOF
  [ -z "$bad" ] && pass dof_bad_values_refused || fail dof_bad_values_refused "$bad"
}

shapes_identical
schedules_threads_identical
transports_identical
min_image_refuses
lens_changes_picture
stats_counts
bad_values_refused
