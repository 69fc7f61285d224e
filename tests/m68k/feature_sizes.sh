#!/usr/bin/env bash
# feature_sizes.sh [--update FILE] - what each optional feature of
# firmware/gt_opt.h costs on the 68000: the default image is built again
# with that one feature out (firmware/port/m68k/build.mk, M68K_OPT_FLAGS),
# and the difference in code and constants (.text + .rodata) and in static
# data (.data + .bss without the scene arena) is the feature's. The last
# rows are the minimal image (every feature out) and the default one.
#
# Prints a Markdown table; --update FILE replaces the table between the
# lines "<!-- feature_sizes: begin -->" and "<!-- feature_sizes: end -->"
# in FILE (docs/architecture.md), so the table can be regenerated.
# Builds in build/m68k-features (a few minutes on a loaded machine).
# Exit 1 if a build fails.
set -u
cd "$(dirname "$0")/../.." || exit 1
SIZE=${M68K_SIZE:-m68k-linux-gnu-size}
NM=${M68K_NM:-m68k-linux-gnu-nm}
OUT=build/m68k-features
UPDATE=
if [ "${1:-}" = --update ]; then
  UPDATE=${2:?--update needs a file}
fi

# option, what it is (the options of gt_opt.h, in its order)
FEATURES="OCTREE:Kaplan's space tracing (octree)
CONES:cones and cylinders
SMOOTH:smooth triangle patches
EXACT_OVERLAP:exact set-up overlap test
WAIT_RECORDS:wait records (a blocked ray is planned again only when it fits)
SAMPLES:stochastic sampling (--samples, --sampler, --filter)
DOF:depth of field (--aperture, --focal-length, --focus)
FOG:Perlin's fog and layered mist (NFF fog)
DISTRIBUTED:area lights, gloss and translucency (NFF ls, lr, gloss, translucency)
MOTION:motion blur (NFF motion)"

# "code statics" of an image: .text + .rodata, and .data + .bss less the arena
measure() {
  local elf=$1 code data bss arena
  code=$($SIZE -A -d "$elf" | awk '$1 == ".text" || $1 == ".rodata" { s += $2 } END { print s + 0 }')
  data=$($SIZE -A -d "$elf" | awk '$1 == ".data" { s += $2 } END { print s + 0 }')
  bss=$($SIZE -A -d "$elf" | awk '$1 == ".bss" { s += $2 } END { print s + 0 }')
  arena=$($NM -S "$elf" | awk '$4 == "node_arena" { print $2 }')
  echo "$code $((data + bss - 0x${arena:-0}))"
}

build() { # dir flags [make variables]: the default image with M68K_OPT_FLAGS=flags, in dir
  make -s M68K_BUILD="$1" M68K_OPT_FLAGS="$2" "${@:3}" "$1/gridtrace-node.elf" >"$1.log" 2>&1 || {
    echo "feature_sizes: build of $1 failed:" >&2
    tail -20 "$1.log" >&2
    exit 1
  }
}

mkdir -p "$OUT"
make -s firmware >"$OUT/firmware.log" 2>&1 || {
  echo "feature_sizes: make firmware failed" >&2
  tail -20 "$OUT/firmware.log" >&2
  exit 1
}
read -r full_code full_statics < <(measure build/m68k/gridtrace-node.elf)
read -r min_code min_statics < <(measure build/m68k-min/gridtrace-node-min.elf)

table=$(
  echo "| feature | option | code + constants | statics | together |"
  echo "|---|---|---:|---:|---:|"
  sum=0
  while IFS=: read -r opt what; do
    dir=$OUT/no-$(echo "$opt" | tr 'A-Z_' 'a-z-')
    build "$dir" "-DGT_OPT_$opt=0"
    read -r code statics < <(measure "$dir/gridtrace-node.elf")
    dc=$((full_code - code))
    ds=$((full_statics - statics))
    sum=$((sum + dc + ds))
    echo "| $what | \`GT_OPT_$opt\` | $dc | $ds | $((dc + ds)) |"
  done <<<"$FEATURES"
  echo "| minimal image, every feature out (\`gt_opts_min.h\`) | | $min_code | $min_statics | $((min_code + min_statics)) |"
  echo "| default image, every feature in | | $full_code | $full_statics | $((full_code + full_statics)) |"
)
# the default image's code and constants by source file, from the link map
# of the image linked without -flto (link-time optimisation merges the
# files into one, so the map of the real image has no files left)
build "$OUT/no-lto" "" M68K_LTO=
read -r nolto_code _ < <(measure "$OUT/no-lto/gridtrace-node.elf")
by_file=$(
  echo
  echo "| source file (default image linked without -flto: $nolto_code bytes) | code + constants |"
  echo "|---|---:|"
  awk '
    function hex(x,  i, n) {
      n = 0; x = tolower(substr(x, 3))
      for (i = 1; i <= length(x); i++) n = n * 16 + index("0123456789abcdef", substr(x, i, 1)) - 1
      return n }
    function add(sz, f) { sub(/^build\/m68k-features\/no-lto\//, "", f); sub(/\.o$/, "", f); t[f] += hex(sz) }
    /^Linker script and memory map/ { on = 1; next }
    !on { next }
    /^ \.(text|rodata)/ { if (NF >= 4) add($3, $4); else pend = 1; next }
    pend && NF >= 3 && $1 ~ /^0x/ { add($2, $3); pend = 0; next }
    { pend = 0 }
    END { for (f in t) if (t[f]) printf "%d %s\n", t[f], f }' "$OUT/no-lto/gridtrace-node.elf.map" |
    sort -rn | awk '{ printf "| %s | %d |\n", $2, $1 }'
)
table="$table
$by_file"
echo "$table"
echo "features one at a time: $((full_code + full_statics - min_code - min_statics)) bytes between the images" \
  "(the sum of the rows differs by code the features share)"

if [ -n "$UPDATE" ]; then
  grep -q '^<!-- feature_sizes: begin -->$' "$UPDATE" && grep -q '^<!-- feature_sizes: end -->$' "$UPDATE" || {
    echo "feature_sizes: $UPDATE has no feature_sizes markers" >&2
    exit 1
  }
  TABLE=$table awk '
    /^<!-- feature_sizes: begin -->$/ { print; print ENVIRON["TABLE"]; skip = 1; next }
    /^<!-- feature_sizes: end -->$/ { skip = 0 }
    !skip' "$UPDATE" >"$UPDATE.tmp" && mv "$UPDATE.tmp" "$UPDATE"
  echo "feature_sizes: table updated in $UPDATE"
fi
