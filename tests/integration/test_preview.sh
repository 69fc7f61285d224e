#!/usr/bin/env bash
# End-to-end tests of `gridtrace preview` and `gridtrace crosscheck` (OSMesa).
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
#
# The agreement requirement (issue: "at least 0.99") is asserted on
# agree_fraction, over all pixels, silhouettes included; interior pixels
# (no object edge next to them in either id map) must agree to 0.999.
# Scenes: scenes/demo.nff and the SPD scenes copied into tests/scenes/spd.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
GTREF=${GTREF:-$B/gridtrace-reference}
SPD=tests/scenes/spd

# pngsize FILE: "W H" from the IHDR chunk (no PIL here)
pngsize() {
  "$PY" -c "
import struct, sys
d = open(sys.argv[1], 'rb').read(33)
assert d[:8] == b'\x89PNG\r\n\x1a\n' and d[12:16] == b'IHDR', 'not a PNG'
print(*struct.unpack('>II', d[16:24]))" "$1" 2>/dev/null
}

# pngpixel FILE X Y: "R G B" of one pixel of an 8-bit RGB PNG
pngpixel() {
  "$PY" - "$@" <<'EOF'
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read()
x, y = int(sys.argv[2]), int(sys.argv[3])
pos, idat = 8, b''
while pos < len(d):
    n, t = struct.unpack('>I4s', d[pos:pos + 8])
    if t == b'IHDR':
        w, h, depth, ctype = struct.unpack('>IIBB', d[pos + 8:pos + 18])
        assert depth == 8 and ctype == 2
    if t == b'IDAT':
        idat += d[pos + 8:pos + 8 + n]
    pos += 12 + n
raw, stride, prev = zlib.decompress(idat), w * 3, bytearray(w * 3)
for row in range(y + 1):
    f = raw[row * (stride + 1)]
    line = bytearray(raw[row * (stride + 1) + 1:(row + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - 3] if i >= 3 else 0
        b = prev[i]
        c = prev[i - 3] if i >= 3 else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    prev = line
print(*prev[x * 3:x * 3 + 3])
EOF
}

# is the command there at all? (host/main.c dispatches it)
if $GT preview 2>&1 | grep -q "unknown command"; then
  fail preview_command "$GT has no 'preview' command (host/main.c does not dispatch it yet)"
  exit 0
fi

# --- preview writes an RGB PNG of the requested size, the right way up ---
preview_png() {
  rm -f "$T/p.png"
  $GT preview scenes/demo.nff -o "$T/p.png" --size 96x64 --quiet >"$T/log" 2>&1
  local rc=$? sz top bottom
  if [ $rc -ne 0 ]; then
    fail preview_png "exit status $rc: $(cat "$T/log")"
    return
  fi
  sz=$(pngsize "$T/p.png")
  [ "$sz" = "96 64" ] || {
    fail preview_png "size '$sz', expected '96 64'"
    return
  }
  # demo: sky (background 0.25 0.35 0.55) at the top, floor at the bottom
  top=$(pngpixel "$T/p.png" 2 1)
  bottom=$(pngpixel "$T/p.png" 48 62)
  if [ "$top" != "64 89 140" ]; then
    fail preview_png "top-left pixel '$top' is not the background '64 89 140' (image upside down?)"
  elif [ "$bottom" = "64 89 140" ]; then
    fail preview_png "bottom pixel is the background: the floor is missing"
  else
    pass preview_png
  fi
}

# --- preview defaults to the scene's resolution and prints a summary ---
preview_default_size() {
  printf 'v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 40 30\n%s\n%s\n' \
    'f 1 0 0 1 0 1 0 1' 's 0 0 0 1' >"$T/small.nff"
  $GT preview "$T/small.nff" -o "$T/small.png" >"$T/log" 2>&1
  local rc=$?
  if [ $rc -ne 0 ]; then
    fail preview_default_size "exit status $rc: $(cat "$T/log")"
  elif [ "$(pngsize "$T/small.png")" != "40 30" ]; then
    fail preview_default_size "size '$(pngsize "$T/small.png")', expected '40 30'"
  elif ! grep -q "small.png" "$T/log"; then
    fail preview_default_size "no summary on stdout: $(cat "$T/log")"
  else
    pass preview_default_size
  fi
}

# crosscheck_json NAME BIN SCENE SIZE: agree >= 0.99 and interior >= 0.999
crosscheck_json() {
  local name=$1 bin=$2 scene=$3 size=$4 out r rc
  out=$($bin crosscheck "$scene" --size "$size" --json 2>"$T/err")
  rc=$?
  if [ $rc -ne 0 ]; then
    fail "$name" "exit status $rc: $(cat "$T/err")"
    return
  fi
  r=$(echo "$out" | "$PY" -c "
import json, sys
d = json.load(sys.stdin)
need = ('pixels', 'agree_fraction', 'interior_agree_fraction', 'silhouette_pixels',
        'silhouette_agree_fraction')
missing = [k for k in need if k not in d]
w, h = map(int, sys.argv[1].split('x'))
if missing: print('missing fields %s' % missing)
elif d['pixels'] != w * h: print('pixels %d, expected %d' % (d['pixels'], w * h))
elif d['agree_fraction'] < 0.99: print('agree_fraction %.4f < 0.99' % d['agree_fraction'])
elif d['interior_agree_fraction'] < 0.999:
    print('interior_agree_fraction %.4f < 0.999' % d['interior_agree_fraction'])
else: print('ok')
" "$size" 2>&1)
  echo "  $name $size: $out"
  [ "$r" = ok ] && pass "$name" || fail "$name" "$r"
}

# --- bad arguments and bad scenes: exit 2, a message naming the problem, no file ---
# bad_case LABEL EXPECT_IN_STDERR ARGS...
bad_case() {
  local label=$1 want=$2
  shift 2
  rm -f "$T/bad.png"
  $GT "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -ne 2 ]; then
    bad_why="$bad_why; $label: exit $rc (want 2)"
  elif ! grep -qF -- "$want" "$T/err"; then
    bad_why="$bad_why; $label: stderr lacks '$want': $(head -1 "$T/err")"
  elif [ -e "$T/bad.png" ]; then
    bad_why="$bad_why; $label: left $T/bad.png behind"
  fi
}

bad_arguments() {
  bad_why=""
  local d=scenes/demo.nff
  bad_case no_scene "needs a scene" preview -o "$T/bad.png"
  bad_case no_output "-o OUT.png" preview "$d"
  bad_case o_without_name "-o needs a file name" preview "$d" -o
  bad_case size_zero "--size '0x5'" preview "$d" -o "$T/bad.png" --size 0x5
  bad_case size_one_part "--size '12'" preview "$d" -o "$T/bad.png" --size 12
  bad_case size_big "--size '5000x5'" preview "$d" -o "$T/bad.png" --size 5000x5
  bad_case size_sign "--size '+8x8'" preview "$d" -o "$T/bad.png" --size +8x8
  bad_case size_missing "--size ''" preview "$d" -o "$T/bad.png" --size
  bad_case ambient_range "--ambient '2'" preview "$d" -o "$T/bad.png" --ambient 2
  bad_case ambient_text "--ambient 'x'" preview "$d" -o "$T/bad.png" --ambient x
  bad_case unknown_option "'--bogus'" preview "$d" -o "$T/bad.png" --bogus
  bad_case extra_argument "'extra.nff'" preview "$d" extra.nff -o "$T/bad.png"
  bad_case cc_no_scene "needs a scene" crosscheck --json
  bad_case cc_output "'-o'" crosscheck "$d" -o "$T/bad.png"
  bad_case cc_size "--size 'axb'" crosscheck "$d" --size axb
  bad_case cc_json_value "'x.nff'" crosscheck "$d" --json x.nff
  bad_case cc_diff_name "--diff needs a file name" crosscheck "$d" --diff
  bad_case missing_scene "cannot open" preview "$T/none.nff" -o "$T/bad.png"
  bad_case bad_scene "bad_number.nff:" preview tests/nff_bad/bad_number.nff -o "$T/bad.png"
  bad_case cc_bad_scene "bad_number.nff:" crosscheck tests/nff_bad/bad_number.nff --json
  [ -z "$bad_why" ] && pass bad_arguments || fail bad_arguments "${bad_why#; }"
}

# --- a file that cannot be written: exit 1, nothing left behind ---
unwritable_output() {
  $GT preview scenes/demo.nff -o "$T/no/such/dir/p.png" --size 16x16 --quiet 2>"$T/err"
  local rc=$?
  if [ $rc -ne 1 ]; then
    fail unwritable_output "exit $rc, want 1 ($(cat "$T/err"))"
  elif [ -e "$T/no" ]; then
    fail unwritable_output "created $T/no"
  else
    pass unwritable_output
  fi
}

# --- the human summary and the --diff picture ---
crosscheck_summary() {
  $GT crosscheck scenes/demo.nff --size 48x40 --diff "$T/diff.png" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -ne 0 ]; then
    fail crosscheck_summary "exit status $rc: $(cat "$T/err")"
  elif ! grep -q "agree" "$T/out" || ! grep -q "silhouette" "$T/out"; then
    fail crosscheck_summary "unexpected summary: $(cat "$T/out")"
  elif [ "$(pngsize "$T/diff.png")" != "48 40" ]; then
    fail crosscheck_summary "--diff picture is '$(pngsize "$T/diff.png")', expected '48 40'"
  else
    pass crosscheck_summary
  fi
}

preview_png
preview_default_size
crosscheck_json crosscheck_demo_64 "$GT" scenes/demo.nff 64x64
crosscheck_json crosscheck_demo_128 "$GT" scenes/demo.nff 128x128
crosscheck_json crosscheck_demo_wide "$GT" scenes/demo.nff 160x90
crosscheck_json crosscheck_balls1 "$GT" $SPD/balls-1.nff 128x128
crosscheck_json crosscheck_tetra3 "$GT" $SPD/tetra-3.nff 128x128
crosscheck_json crosscheck_gears1 "$GT" $SPD/gears-1.nff 128x128
crosscheck_json crosscheck_mount1 "$GT" $SPD/mount-1.nff 128x128
# cones and cylinders ('c'): the tessellated strips against the cone kernel
crosscheck_json crosscheck_jacks1 "$GT" $SPD/jacks-1.nff 128x128
crosscheck_json crosscheck_tree1 "$GT" $SPD/tree-1.nff 128x128
crosscheck_json crosscheck_tree1_reference "$GTREF" $SPD/tree-1.nff 128x128
# small spheres: the double-precision build agrees; the fixed-point build's
# sphere test currently grows small spheres by up to a pixel (reported, not
# asserted here)
crosscheck_json crosscheck_balls3_reference "$GTREF" $SPD/balls-3.nff 128x128
crosscheck_json crosscheck_balls3 "$GT" $SPD/balls-3.nff 128x128
crosscheck_summary
bad_arguments
unwritable_output
