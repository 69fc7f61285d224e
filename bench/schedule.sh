#!/usr/bin/env bash
# The random schedule over many seeds (make bench; SEEDS=N to change the
# count): for each hostile scene, the wall time and blocked tries of
# round-robin and of every seed, and how many seeds gave the round-robin
# image bit for bit (all of them, or something is wrong). Results in
# bench/results/schedule.md.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
N=${SEEDS:-20}
python3 scenes/gen_focus.py "$T/focus.nff"
python3 scenes/gen_hostile.py box "$T/box.nff"
python3 scenes/gen_hostile.py tiny "$T/tiny.nff"
echo "== random schedules: $N seeds per scene, 10x10, 4 KB mailboxes =="
sweep() {
  local name=$1 scene=$2 size=$3
  shift 3
  $GT render "$scene" -o "$T/rr.png" --array 10x10 --size "$size" --quiet --stats "$T/rr.json" "$@"
  local same=0 failed=0
  : >"$T/runs"
  for s in $(seq 1 "$N"); do
    if $GT render "$scene" -o "$T/s.png" --array 10x10 --size "$size" --quiet \
      --schedule random --seed "$s" --stats "$T/s.json" "$@" 2>"$T/err"; then
      cmp -s "$T/rr.png" "$T/s.png" && same=$((same + 1))
      python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['seconds']['frame'], d['blocked_tries'], max(n['mailbox_peak_bytes'] for n in d['nodes']))" "$T/s.json" >>"$T/runs"
    else
      failed=$((failed + 1))
      echo "  seed $s failed: $(head -1 "$T/err")"
    fi
  done
  python3 - "$name $size" "$T/rr.json" "$T/runs" "$same" "$failed" "$N" <<'PY'
import json, sys
name, rr, runs, same, failed, n = sys.argv[1], json.load(open(sys.argv[2])), sys.argv[3], *map(int, sys.argv[4:7])
rows = [tuple(map(float, l.split())) for l in open(runs)]
t = sorted(r[0] for r in rows); b = sorted(r[1] for r in rows); p = max(r[2] for r in rows) if rows else 0
print(f"{name}: round-robin frame {rr['seconds']['frame']:.2f} s, {rr['blocked_tries']} blocked tries; "
      f"random: frame {t[0]:.2f}..{t[-1]:.2f} s (median {t[len(t)//2]:.2f}), blocked tries "
      f"{int(b[0])}..{int(b[-1])}, mailbox peak {int(p)} bytes; {same} of {n} seeds bit-identical, "
      f"{failed} failed")
PY
}
sweep focus "$T/focus.nff" 128x128
sweep mirror-box "$T/box.nff" 48x48
sweep tiny-surfaces "$T/tiny.nff" 24x24 --node-ram 1048576
