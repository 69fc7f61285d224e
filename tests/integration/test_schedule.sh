#!/usr/bin/env bash
# Adversarial schedules (docs/robustness.md): --schedule random --seed S
# runs the in-process array's nodes in a random order each round, for a
# random number of steps, and keeps every packet in its mailbox for a
# random number of rounds. On three hostile scenes, with 4 KB mailboxes,
# every seed must finish, account for every ray, and give the image of the
# round-robin schedule bit for bit.
. "$(dirname "$0")/../tools/testlib.sh"

SEEDS="1 2 3"

# accounted FILE: 'ok' if the frame completed, every ray created ended,
# every return was absorbed, and no mailbox ever held more than 4096 bytes
accounted() {
  json "$1" "'ok' if d['frame_complete'] and sum(d['rays'][k] for k in ('primary','shadow','reflected','refracted')) == sum(d['ray_ends'].values()) and d['rays']['returns'] == d['returns_absorbed'] and max(n['mailbox_peak_bytes'] for n in d['nodes']) <= 4096 else 'rays %s ends %s returns absorbed %s mailbox peak %s' % (d['rays'], d['ray_ends'], d['returns_absorbed'], max(n['mailbox_peak_bytes'] for n in d['nodes']))"
}

# hostile NAME SCENE SIZE [render options]: round-robin, then each seed
hostile() {
  local name=$1 scene=$2 size=$3
  shift 3
  if ! $GT render "$scene" -o "$T/$name-rr.png" --array 10x10 --size "$size" --mailbox 4096 \
    --quiet --stats "$T/$name-rr.json" "$@" >"$T/log" 2>&1; then
    fail "schedule_$name" "round-robin render failed: $(cat "$T/log")"
    return
  fi
  local tries="" s r out
  for s in $SEEDS; do
    if ! $GT render "$scene" -o "$T/$name-$s.png" --array 10x10 --size "$size" --mailbox 4096 \
      --schedule random --seed "$s" --quiet --stats "$T/$name-$s.json" "$@" >"$T/log" 2>&1; then
      fail "schedule_$name" "seed $s: render failed: $(cat "$T/log")"
      return
    fi
    r=$(accounted "$T/$name-$s.json")
    [ "$r" = ok ] || {
      fail "schedule_$name" "seed $s: $r"
      return
    }
    out=$(cmp "$T/$name-rr.png" "$T/$name-$s.png" 2>&1) || {
      fail "schedule_$name" "seed $s changed the image: $out ($($DIFF "$T/$name-rr.png" "$T/$name-$s.png"))"
      return
    }
    r=$(json "$T/$name-$s.json" "'ok' if d['schedule']['seed'] == $s and d['schedule']['delayed_packets'] > 0 and d['schedule']['delay_rounds'] >= d['schedule']['delayed_packets'] else 'no packet was held in a mailbox: %s' % d['schedule']")
    [ "$r" = ok ] || {
      fail "schedule_$name" "seed $s: $r"
      return
    }
    tries="$tries $(json "$T/$name-$s.json" "d['blocked_tries']")"
  done
  # the seeds must really have scheduled differently: the packets a full
  # mailbox turned away differ from seed to seed
  local distinct
  distinct=$(echo $tries | tr ' ' '\n' | sort -u | wc -l)
  echo "  $name: blocked tries round-robin $(json "$T/$name-rr.json" "d['blocked_tries']"), seeds$tries; seed $s held $(json "$T/$name-$s.json" "d['schedule']['delayed_packets']") packets for $(json "$T/$name-$s.json" "d['schedule']['delay_rounds']") rounds"
  [ "$distinct" -gt 1 ] && pass "schedule_$name" ||
    fail "schedule_$name" "every seed gave the same schedule (blocked tries$tries)"
}

"$PY" scenes/gen_focus.py "$T/focus.nff"
"$PY" scenes/gen_hostile.py box "$T/box.nff"
"$PY" scenes/gen_hostile.py tiny "$T/tiny.nff"
hostile focus "$T/focus.nff" 128x128
hostile mirror_box "$T/box.nff" 48x48
# 3,000 surfaces in one node need more than a board's 128 KB
hostile tiny "$T/tiny.nff" 24x24 --node-ram 1048576

# a cubic array, the demo scene: the same picture as round-robin
cubic() {
  $GT render scenes/demo.nff -o "$T/c-rr.png" --array 4x4x4 --size 48x48 --quiet || {
    fail schedule_cubic "round-robin render failed"
    return
  }
  for s in 5 6; do
    $GT render scenes/demo.nff -o "$T/c-$s.png" --array 4x4x4 --size 48x48 --quiet \
      --schedule random --seed $s 2>"$T/log" && cmp -s "$T/c-rr.png" "$T/c-$s.png" || {
      fail schedule_cubic "seed $s: $(head -c 200 "$T/log") $($DIFF "$T/c-rr.png" "$T/c-$s.png" 2>&1)"
      return
    }
  done
  pass schedule_cubic
}
cubic

# the frame itself is the same work whatever the schedule: the same rays,
# the same ray passes at every node
r=$("$PY" - "$T" <<'PY'
import json, sys
t = sys.argv[1]
bad = []
for name in ("focus", "mirror_box", "tiny"):
    rr = json.load(open(f"{t}/{name}-rr.json"))
    for s in (1, 2, 3):
        d = json.load(open(f"{t}/{name}-{s}.json"))
        if d["rays"] != rr["rays"] or d["counts"] != rr["counts"] or \
           [n["ray_passes"] for n in d["nodes"]] != [n["ray_passes"] for n in rr["nodes"]]:
            bad.append(f"{name} seed {s}")
print("ok" if not bad else "work differs: " + ", ".join(bad))
PY
)
[ "$r" = ok ] && pass schedule_same_work || fail schedule_same_work "$r"

# the option's own errors: exit 2, a message naming the option
check_usage() {
  local name=$1 want=$2
  shift 2
  $GT render scenes/demo.nff -o "$T/u.png" --size 16x16 --quiet "$@" >"$T/log" 2>&1
  local rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$want" "$T/log" && [ ! -e "$T/u.png" ]; then
    pass "$name"
  else
    fail "$name" "exit $rc, want 2 with '$want' and no image: $(head -1 "$T/log")"
  fi
}
check_usage schedule_bad_name "--schedule 'sideways'" --schedule sideways
check_usage schedule_bad_seed "--seed '-3'" --schedule random --seed -3
check_usage schedule_seed_alone "--seed is for --schedule random" --seed 5
check_usage schedule_not_sim "--schedule random is for --transport sim" --schedule random --transport native
