#!/usr/bin/env bash
# SPD-style statistics under "counts" in --stats (docs/architecture.md,
# "SPD statistics"): scenes whose counts follow exactly from the SPD rules.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

counts() { "$PY" -c "import json,sys; c=json.load(open(sys.argv[1]))['counts']; print(c['eye'], c['eye_hit'], c['reflect'], c['refract'], c['shadow'])" "$1"; }

# Two parallel mirrors facing each other with the eye and the light between
# them: every eye ray hits, every hit below the depth limit spawns exactly
# one reflected ray, every hit faces the light. Ks = 0.01 makes the weight
# of a third-generation ray round to 0: SPD allows no adaptive cut-off, so
# those rays are still spawned (and their shadow rays shot).
cat >"$T/mirrors.nff" <<'EOF'
v
from 0 0 0
at 0 1 0
up 0 0 1
angle 8
hither 0.01
resolution 8 8
b 0 0 0
l 0.3 0.5 0.2
f 0.5 0.5 0.5 0.5 0.01 10 0 1
p 4
-20 2 -20
20 2 -20
20 2 20
-20 2 20
p 4
-20 -2 -20
-20 -2 20
20 -2 20
20 -2 -20
EOF
mirrors() {
  local why="" d want got
  for d in 1 3 5; do
    for a in 1x1 3x3; do
      if ! $GT render "$T/mirrors.nff" -o "$T/m.png" --array $a --size 12x10 --max-depth $d \
        --node-ram 262144 --quiet --stats "$T/m.json" >"$T/log" 2>&1; then
        why="$why; depth $d on $a failed: $(cat "$T/log")"
        continue
      fi
      # eye, eye_hit, reflect, refract, shadow
      want="120 120 $((120 * (d - 1))) 0 $((120 * d))"
      got=$(counts "$T/m.json")
      [ "$got" = "$want" ] || why="$why; depth $d on $a: counts $got, want $want"
    done
  done
  [ -z "$why" ] && pass spd_counts_mirrors || fail spd_counts_mirrors "${why#; }"
}

# A transmitting pane (Ks = 0, as in SPD gears: transmitters still spawn a
# reflected ray) in front of an opaque wall, the light between eye and pane:
# each eye ray hits the pane (1 reflected, 1 refracted, 1 shadow ray); the
# reflected ray leaves the scene, the refracted one hits the wall (1 shadow
# ray, blocked by the pane but shot). With --max-depth 1 only the pane's
# shadow rays remain. A wall facing away from the light gets no shadow ray.
cat >"$T/pane.nff" <<'EOF'
v
from 0 0 0
at 0 1 0
up 0 0 1
angle 10
hither 0.01
resolution 8 8
b 0 0 0
l 0 1 0
f 0.2 0.6 0.4 0.2 0 100000 0.8 1.1
p 4
-5 2 -5
5 2 -5
5 2 5
-5 2 5
f 0.5 0.5 0.5 1 0 100000 0 1
p 4
-20 4 -20
20 4 -20
20 4 20
-20 4 20
EOF
pane() {
  local why="" got
  $GT render "$T/pane.nff" -o "$T/p.png" --size 10x10 --array 2x2 --quiet --stats "$T/p.json" \
    >"$T/log" 2>&1 || why="render failed: $(cat "$T/log")"
  got=$(counts "$T/p.json" 2>/dev/null)
  [ "$got" = "100 100 100 100 200" ] || why="$why; counts $got, want 100 100 100 100 200"
  $GT render "$T/pane.nff" -o "$T/p1.png" --size 10x10 --array 2x2 --max-depth 1 --quiet \
    --stats "$T/p1.json" >"$T/log" 2>&1 || why="$why; depth-1 render failed: $(cat "$T/log")"
  got=$(counts "$T/p1.json" 2>/dev/null)
  [ "$got" = "100 100 0 0 100" ] || why="$why; max-depth 1: counts $got, want 100 100 0 0 100"
  [ -z "$why" ] && pass spd_counts_pane || fail spd_counts_pane "${why#; }"
}

# Eye rays that miss everything: no hit, no children, no shadow rays.
background() {
  # the eye behind the wall, looking away from everything
  sed 's/^from 0 0 0/from 0 6 0/; s/^at 0 1 0/at 0 7 0/' "$T/pane.nff" >"$T/away.nff"
  if ! $GT render "$T/away.nff" -o "$T/a.png" --size 10x10 --quiet --stats "$T/a.json" \
    >"$T/log" 2>&1; then
    fail spd_counts_background "render failed: $(cat "$T/log")"
    return
  fi
  got=$(counts "$T/a.json")
  [ "$got" = "100 0 0 0 0" ] && pass spd_counts_background ||
    fail spd_counts_background "counts $got, want 100 0 0 0 0"
}

mirrors
pane
background
