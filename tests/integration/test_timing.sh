#!/usr/bin/env bash
# The array in time (docs/timing.md): the in-process array runs in windows
# of time on any number of threads, with a 68000 clock per node. The
# picture, every count and the clock must not depend on the thread count;
# the picture and the work counts not on the schedule or on the clock.
. "$(dirname "$0")/../tools/testlib.sh"

SCENE=scenes/demo.nff

# counts FILE: what the nodes did (not when): per node passes, tests,
# surfaces; the totals of the rays
counts() {
  json "$1" "json.dumps([[n[k] for k in ('ray_passes','return_passes','intersection_tests','surfaces')] for n in d['nodes']] + [d['rays'], d['ray_ends'], d['t_p'], d['t_r']])"
}
# clock FILE: the clock's account: every node's busy, blocked and idle
# cycles and steps, the phases and the windows
clock() {
  json "$1" "json.dumps([[n[k] for k in ('busy_cycles','blocked_cycles','idle_cycles','busy_cycles_total','steps','link_bytes')] for n in d['nodes']] + [{k: v for k, v in d['timing'].items() if k != 'threads'}, d['blocked_tries']])"
}

render() { # NAME [options]: demo, 4x4, 48x48, with --stats
  local name=$1
  shift
  $GT render $SCENE -o "$T/$name.png" --array 4x4 --size 48x48 --quiet --stats "$T/$name.json" "$@" \
    >"$T/$name.log" 2>&1
}

# 1. threads: bit-identical picture, counts and clock for 1, 2 and 3 threads
if render t1 --threads 1 && render t2 --threads 2 && render t3 --threads 3; then
  if cmp -s "$T/t1.png" "$T/t2.png" && cmp -s "$T/t1.png" "$T/t3.png" &&
    [ "$(counts "$T/t1.json")" = "$(counts "$T/t2.json")" ] &&
    [ "$(counts "$T/t1.json")" = "$(counts "$T/t3.json")" ] &&
    [ "$(clock "$T/t1.json")" = "$(clock "$T/t2.json")" ] &&
    [ "$(clock "$T/t1.json")" = "$(clock "$T/t3.json")" ]; then
    pass timing_threads_identical
  else
    fail timing_threads_identical "thread counts differ: $(clock "$T/t1.json" | head -c 200) vs $(clock "$T/t2.json" | head -c 200)"
  fi
else
  fail timing_threads_identical "render failed: $(cat "$T"/t*.log)"
fi

# 2. the clock is deterministic: the same run twice, the same time
if render t1b --threads 2 && [ "$(clock "$T/t1.json")" = "$(clock "$T/t1b.json")" ]; then
  pass timing_deterministic
else
  fail timing_deterministic "two runs, two clocks"
fi

# 3. the clock adds up: the phases make the frame, every node's busy +
# blocked + idle is the traced span (to a step overshooting the last
# window), the busiest node is busy no longer than the frame ran, and the
# clock is 10 MHz cycles at 9600 baud by default
r=$(json "$T/t1.json" "'ok' if (lambda t: t['clock'] == '68000' and t['hz'] == 10000000 and t['baud'] == 9600 and t['setup_cycles'] + t['trace_cycles'] + t['readback_cycles'] == t['frame_cycles'] and t['busiest_busy_cycles'] <= t['trace_cycles'] + 2000000 and t['busiest_busy_cycles'] == max(n['busy_cycles'] for n in d['nodes']) and all(n['busy_cycles'] > 0 and abs(n['busy_cycles'] + n['blocked_cycles'] + n['idle_cycles'] - t['trace_cycles']) <= 2000000 for n in d['nodes']) and t['setup_seconds'] > 0 and t['readback_seconds'] > 0)(d['timing']) else json.dumps(d['timing'])")
[ "$r" = ok ] && pass timing_adds_up || fail timing_adds_up "$r"

# 4. schedules and the clock change when things happen, not what: random
# schedules and --timing none give the picture and the work counts of the
# round-robin 68000 clock, intersection tests node by node included
ok=1
for s in 1 2; do
  if ! render r$s --schedule random --seed $s || ! cmp -s "$T/t1.png" "$T/r$s.png" ||
    [ "$(counts "$T/t1.json")" != "$(counts "$T/r$s.json")" ]; then
    ok=0
    fail timing_schedule_counts "seed $s: $(counts "$T/r$s.json" | head -c 200)"
  fi
done
if ! render none --timing none || ! cmp -s "$T/t1.png" "$T/none.png" ||
  [ "$(counts "$T/t1.json")" != "$(counts "$T/none.json")" ]; then
  ok=0
  fail timing_schedule_counts "--timing none differs"
fi
r=$(json "$T/none.json" "'ok' if d['timing']['clock'] == 'none' and d['timing']['unit'] == 'steps' and 'frame_seconds' not in d['timing'] else json.dumps(d['timing'])")
[ "$r" = ok ] || {
  ok=0
  fail timing_schedule_counts "untimed stats: $r"
}
[ $ok = 1 ] && pass timing_schedule_counts

# 5. --baud: the host lines' time follows the rate: the read-back is mostly
# line time (twice the rate, well under two thirds the time); set-up is the
# line and the nodes' indexing, so it only gets shorter
if render b19 --baud 19200; then
  r=$(python3 -c "
import json, sys
a = json.load(open(sys.argv[1]))['timing']; b = json.load(open(sys.argv[2]))['timing']
ok = b['baud'] == 19200 and b['setup_cycles'] < a['setup_cycles'] \
  and b['readback_cycles'] < 0.66 * a['readback_cycles']
print('ok' if ok else 'setup %d -> %d, read-back %d -> %d, bytes %d -> %d' % (a['setup_cycles'], b['setup_cycles'], a['readback_cycles'], b['readback_cycles'], a['host_lines']['bytes_to_nodes'], b['host_lines']['bytes_to_nodes']))" "$T/t1.json" "$T/b19.json")
  [ "$r" = ok ] && pass timing_baud || fail timing_baud "$r"
else
  fail timing_baud "render failed: $(cat "$T/b19.log")"
fi

# 6. --timeline and --heatmap-of busy draw pictures of the clock
if $GT render $SCENE -o "$T/p.png" --array 4x4 --size 32x32 --quiet --timeline "$T/tl.png" \
  --heatmap "$T/hm.png" --heatmap-of busy >"$T/log" 2>&1 &&
  python3 -c "
import struct, sys
for f in sys.argv[1:]:
    h = open(f, 'rb').read(24)
    assert h[:8] == b'\x89PNG\r\n\x1a\n', f
    w, hh = struct.unpack('>II', h[16:24])
    assert w >= 300 and hh >= 200, (f, w, hh)
" "$T/tl.png" "$T/hm.png"; then
  pass timing_pictures
else
  fail timing_pictures "$(cat "$T/log")"
fi

# 7. the summary gives the projected time
if $GT render $SCENE -o "$T/s.png" --array 2x2 --size 16x16 --timing 68000 >"$T/sum" 2>&1 &&
  grep -q "^  68000 .* s projected at 10 MHz, 9600 baud: set-up .* s, frame .* s, read-back .* s" "$T/sum"; then
  pass timing_summary
else
  fail timing_summary "$(cat "$T/sum")"
fi

# 8. bad options: named, status 2, no picture
bad() { # NAME EXPECTED-TEXT options...
  local name=$1 want=$2
  shift 2
  rm -f "$T/bad.png"
  $GT render $SCENE -o "$T/bad.png" --array 2x2 --size 8x8 --quiet "$@" >"$T/log" 2>&1
  local rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$want" "$T/log" && [ ! -e "$T/bad.png" ]; then
    pass "timing_bad_$name"
  else
    fail "timing_bad_$name" "status $rc: $(cat "$T/log")"
  fi
}
bad threads0 "--threads '0'" --threads 0
bad threads65 "--threads '65'" --threads 65
bad timing "--timing 'fast'" --timing fast
bad quantum "--quantum '0'" --quantum 0
bad native "are for --transport sim" --transport native --threads 2
bad untimed_timeline "needs the clock" --timing none --timeline "$T/x.png"
bad heatmap_of "--heatmap-of needs --heatmap" --heatmap-of busy
bad heatmap_of_value "--heatmap-of 'load'" --heatmap "$T/h.png" --heatmap-of load
