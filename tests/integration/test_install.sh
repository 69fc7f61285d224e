#!/usr/bin/env bash
# `make install PREFIX=DIR`: the tool, the node programs, the 68000 image,
# libgridtrace.a with its public headers, the pkg-config file and the man
# page land where they should; a program of its own (tests/install/
# example.c) builds against the installed copy through pkg-config alone and
# computes what it should; the installed tool finds its node programs.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
SAN=${SAN:-0}
P=$T/prefix

if ! make -s install SAN="$SAN" PREFIX="$P" >"$T/install.log" 2>&1; then
  fail install "make install failed: $(tail -5 "$T/install.log")"
  exit 0
fi
pass install

missing=""
for f in bin/gridtrace bin/gridtrace-reference lib/gridtrace/gridtrace-node \
  lib/gridtrace/m68k/gridtrace-node.elf lib/gridtrace/m68k/gridtrace-node-min.elf lib/libgridtrace.a lib/pkgconfig/gridtrace.pc \
  include/gridtrace/gt_wire.h include/gridtrace/gt_hostmsg.h include/gridtrace/gt_geom.h \
  share/man/man1/gridtrace.1; do
  [ -s "$P/$f" ] || missing="$missing $f"
done
[ -z "$missing" ] && pass install_layout || fail install_layout "missing:$missing"

# every public header compiles on its own, through the installed path
bad=""
for h in "$P"/include/gridtrace/*.h; do
  printf '#include <gridtrace/%s>\nint gt_header_alone;\n' "$(basename "$h")" >"$T/h.c"
  cc -std=c99 -Wall -Wextra -Werror -I"$P/include" -fsyntax-only "$T/h.c" 2>>"$T/h.log" ||
    bad="$bad $(basename "$h")"
done
[ -z "$bad" ] && pass install_headers_alone || fail install_headers_alone "$bad: $(head -5 "$T/h.log")"

# the example program, built the way a user would: pkg-config only
export PKG_CONFIG_PATH="$P/lib/pkgconfig"
# under SAN=1 the installed library is the sanitized build: link its runtime
san_flags=
[ "$SAN" = 1 ] && san_flags="-fsanitize=address,undefined"
ver=$(pkg-config --modversion gridtrace 2>&1)
flags=$(pkg-config --cflags --libs gridtrace 2>&1)
if [ -z "$ver" ] || ! cc -std=c99 -Wall -Wextra -Werror tests/install/example.c -o "$T/example" \
  $flags $san_flags -lm >"$T/cc.log" 2>&1; then
  fail install_example_build "version '$ver', flags '$flags': $(head -5 "$T/cc.log")"
else
  case "$flags" in
  *"$P/include"*) pass install_example_build ;;
  *) fail install_example_build "pkg-config flags do not name the prefix: $flags" ;;
  esac
fi
if [ -x "$T/example" ] && "$T/example" >"$T/ex.out" 2>&1 &&
  grep -qx 'packet 20 bytes, frame 24 bytes, pixel 17,42' "$T/ex.out" &&
  grep -qx 'sphere hit at t=24576' "$T/ex.out" && grep -qx 'isqrt32(1000000)=1000' "$T/ex.out"; then
  pass install_example_runs
else
  fail install_example_runs "$(cat "$T/ex.out" 2>/dev/null)"
fi

# the installed tool, away from the build tree, finds its node program
# (PREFIX/lib/gridtrace) and renders what the build tree renders
(cd "$T" && "$P/bin/gridtrace" render "$OLDPWD/scenes/demo.nff" -o "$T/inst.png" --array 2x2 \
  --size 24x24 --transport native --quiet) >"$T/r.log" 2>&1
$GT render scenes/demo.nff -o "$T/tree.png" --array 2x2 --size 24x24 --quiet >/dev/null 2>&1
if [ -s "$T/inst.png" ] && out=$($DIFF "$T/tree.png" "$T/inst.png"); then
  pass install_tool_renders
else
  fail install_tool_renders "$(cat "$T/r.log") $out"
fi

# the man page is installed and renders without warnings
if w=$(groff -man -Tutf8 -ww -z "$P/share/man/man1/gridtrace.1" 2>&1) && [ -z "$w" ]; then
  pass install_man_page
else
  fail install_man_page "$w"
fi
