#!/usr/bin/env bash
# Every JSON the tool writes (render --stats in each of its forms,
# crosscheck --json) is read back by Python's json module, with the field
# names the tests and bench scripts use; scene paths with quotes,
# backslashes, control characters and bytes that are not UTF-8 come back
# as they were (ill-formed bytes as U+FFFD).
# Prints "PASS name" / "FAIL name: why" per case.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

# check_stats NAME FILE SCENE EXTRA: FILE parses, its keys are the stats
# file's, in order, scene is SCENE (its bytes decoded as UTF-8 with
# replacement), counts are integers, and the Python expression EXTRA over d
# holds.
check_stats() {
  "$PY" - "$2" "$3" "$4" <<'EOF'
import json, os, sys
path, scene, extra = sys.argv[1], sys.argv[2], sys.argv[3]
raw = open(path, 'rb').read()
d = json.loads(raw.decode('utf-8'))  # strict: invalid UTF-8 would raise
top = ['scene', 'build', 'array', 'image', 'node_ram', 'mailbox_bytes', 'max_depth',
       'schedule', 'accel', 'packets', 'rays', 'counts', 'ray_ends', 'returns_absorbed',
       'blocked_tries', 't_p', 't_r', 'frame_complete', 'frame_end_waves', 'setup',
       'mem_peak_bytes', 'mem_peak_node', 'pixel_readback_bytes', 'seconds', 'nodes']
if 'host_lines' in d:
    top.insert(top.index('seconds'), 'host_lines')
if 'timing' in d:  # the in-process array's clock
    top.insert(top.index('seconds'), 'timing')
if 'sampling' in d:  # --samples, --sampler, --filter (docs/sampling.md)
    top.insert(top.index('t_p'), 'sampling')
sub = {'array': ['shape', 'nodes'], 'image': ['width', 'height'],
       'accel': ['mode', 'bytes', 'cells_visited', 'nodes_without_octree'],
       'packets': ['ray_bytes', 'return_bytes'],
       'rays': ['primary', 'shadow', 'reflected', 'refracted', 'returns'],
       'counts': ['eye', 'eye_hit', 'reflect', 'refract', 'shadow'],
       'ray_ends': ['hit', 'escaped', 'lost', 'blocked', 'reached_light', 'eye_missed_scene'],
       'setup': ['unique_surfaces', 'stored_surfaces', 'bytes_handed_on'],
       'seconds': ['setup', 'frame'],
       'host_lines': ['bytes_to_nodes', 'bytes_from_nodes', 'setup_bytes', 'frame_bytes',
                      'readback_bytes', 'retransmissions', 'bad_frames', 'busiest_node',
                      'busiest_bytes', 'busiest_seconds_at_115200'],
       'timing': ['clock', 'unit', 'hz', 'baud', 'quantum', 'threads', 'windows', 'costs',
                  'setup_cycles', 'trace_cycles', 'readback_cycles', 'frame_cycles',
                  'setup_seconds', 'trace_seconds', 'readback_seconds', 'frame_seconds',
                  'busiest_node', 'busiest_busy_cycles', 'host_lines']}
node = ['id', 'x', 'y', 'z', 'ray_passes', 'return_passes', 'intersection_tests', 'surfaces',
        'mem_bytes', 'mailbox_peak_bytes', 'selfq_peak_bytes']
if 'timing' in d:
    node += ['busy_cycles', 'blocked_cycles', 'idle_cycles', 'busy_cycles_total', 'steps',
             'link_bytes', 'link_fill']
    t = d['timing']
    # the phases add up, every node's frame time is busy + blocked + idle
    span = t['trace_cycles']
    if t['setup_cycles'] + t['trace_cycles'] + t['readback_cycles'] != t['frame_cycles']:
        bad_timing = 'phases'
    elif any(abs(n['busy_cycles'] + n['blocked_cycles'] + n['idle_cycles'] - span) > span // 50 + 100000
             for n in d['nodes']):
        bad_timing = 'node time %s' % [(n['busy_cycles'], n['blocked_cycles'], n['idle_cycles'], span) for n in d['nodes']][:4]
    else:
        bad_timing = None
bad = []
if 'timing' in d and bad_timing:
    bad.append('timing: ' + bad_timing)
if list(d) != top:
    bad.append('keys %s' % list(d))
for k, names in sub.items():
    if k in d and list(d[k]) != names:
        bad.append('%s keys %s' % (k, list(d[k])))
want_scene = os.fsencode(scene).decode('utf-8', 'replace')
if d.get('scene') != want_scene:
    bad.append('scene %r, want %r' % (d.get('scene'), want_scene))
ints = [d[k] for k in ('node_ram', 't_p', 't_r', 'blocked_tries')] + list(d['rays'].values())
if not all(type(v) is int for v in ints) or type(d['frame_complete']) is not bool:
    bad.append('types')
if len(d['nodes']) != d['array']['nodes'] or any(list(n) != node for n in d['nodes']):
    bad.append('nodes')
if any(type(v) is not float for v in d['seconds'].values()):
    bad.append('seconds not numbers with a decimal point')
if not eval(extra):
    bad.append('failed: ' + extra)
print('; '.join(bad) if bad else 'ok')
EOF
}

# stats_case NAME SCENE EXTRA BIN OPTIONS...: BIN render SCENE with
# --stats on a 2x2 array (unless OPTIONS say otherwise) and check it
stats_case() {
  local name=$1 scene=$2 extra=$3 bin=$4
  shift 4
  rm -f "$T/s.json"
  if ! "$bin" render "$scene" -o "$T/img.png" --array 2x2 --size 16x16 --quiet \
    --stats "$T/s.json" "$@" 2>"$T/err"; then
    fail "$name" "render failed: $(head -c 300 "$T/err")"
    return
  fi
  local r
  r=$(check_stats "$name" "$T/s.json" "$scene" "$extra" 2>&1)
  [ "$r" = ok ] && pass "$name" || fail "$name" "$r"
}

# a scene path with a double quote, a backslash, a tab and a newline
mkdir -p "$T/dir \"quoted\""
ODD="$T/dir \"quoted\"/back\\slash"$'\t'"tab"$'\n'"newline.nff"
cp scenes/demo.nff "$ODD"

stats_case stats_path_quote_backslash_tab_newline "$ODD" \
  "'\"' in d['scene'] and '\\\\' in d['scene'] and '\\t' in d['scene'] and '\\n' in d['scene']" \
  $GT

# every control character, quote, backslash, DEL and the 128 bytes
# 0x80..0xFF, which are not UTF-8 in this order
ALL=$("$PY" -c "
import os, sys
name = bytes(range(1, 32)) + b'a\"b\\\\c\x7f' + bytes(range(0x80, 0x100)) + b'.nff'
p = os.path.join(os.fsencode(sys.argv[1]), name)
open(p, 'wb').write(open('scenes/demo.nff', 'rb').read())
sys.stdout.buffer.write(p)" "$T")
stats_case stats_path_every_byte "$ALL" \
  "d['scene'].count('\\ufffd') == 128 and '\\x01' in d['scene'] and '\\x7f' in d['scene']" \
  $GT

stats_case stats_random_schedule scenes/demo.nff \
  "d['schedule'] == {'order': 'random', 'seed': 3, 'delayed_packets': d['schedule']['delayed_packets'], 'delay_rounds': d['schedule']['delay_rounds']}" \
  $GT --schedule random --seed 3

stats_case stats_round_robin scenes/demo.nff \
  "d['schedule'] == {'order': 'round-robin'} and d['build'] == 'fixed-point' and 'host_lines' not in d" \
  $GT

stats_case stats_host_lines scenes/demo.nff \
  "'host_lines' in d and d['host_lines']['bytes_to_nodes'] > 0 and type(d['host_lines']['busiest_seconds_at_115200']) is float" \
  $GT --transport native

stats_case stats_reference scenes/demo.nff \
  "d['build'] == 'reference-double' and d['accel']['mode'] == 'octree'" \
  "$B/gridtrace-reference"

stats_case stats_cubic_no_octree scenes/demo.nff \
  "d['array'] == {'shape': '2x2x2', 'nodes': 8} and d['accel']['mode'] == 'none' and [n['z'] for n in d['nodes']] == [0]*4 + [1]*4" \
  $GT --array 2x2x2 --accel none

# the same numbers as the text summary: the writer changed nothing
stats_match_summary() {
  if ! $GT render scenes/demo.nff -o "$T/img.png" --array 3x3 --size 24x24 \
    --stats "$T/m.json" >"$T/summary" 2>"$T/err"; then
    fail stats_match_summary "render failed: $(head -c 300 "$T/err")"
    return
  fi
  local r
  r=$("$PY" - "$T/m.json" "$T/summary" <<'EOF'
import json, re, sys
d = json.load(open(sys.argv[1]))
s = open(sys.argv[2]).read()
m = re.search(r'primary (\d+), shadow (\d+), reflected (\d+), refracted (\d+); returns (\d+)', s)
t = re.search(r'T_P (\d+) .*T_R (\d+)', s)
r = d['rays']
got = [r['primary'], r['shadow'], r['reflected'], r['refracted'], r['returns'], d['t_p'], d['t_r']]
want = [int(x) for x in m.groups() + t.groups()] if m and t else None
print('ok' if got == want else 'json %s, summary %s' % (got, want))
EOF
)
  [ "$r" = ok ] && pass stats_match_summary || fail stats_match_summary "$r"
}
stats_match_summary

crosscheck_json_parses() {
  if ! $GT crosscheck "$ODD" --size 24x24 --json >"$T/c.json" 2>"$T/err"; then
    fail crosscheck_json_parses "crosscheck failed: $(head -c 300 "$T/err")"
    return
  fi
  local r
  r=$("$PY" - "$T/c.json" <<'EOF'
import json, sys
text = open(sys.argv[1], encoding='utf-8').read()
d = json.loads(text)
keys = ['pixels', 'agree_fraction', 'interior_agree_fraction', 'silhouette_pixels',
        'silhouette_agree_fraction', 'width', 'height', 'surfaces', 'trace_seconds',
        'raster_seconds']
ok = (list(d) == keys and d['pixels'] == 576 and d['width'] == 24 and type(d['surfaces']) is int
      and 0.9 <= d['agree_fraction'] <= 1 and text.count('\n') == 1)
print('ok' if ok else 'got %r' % text)
EOF
)
  [ "$r" = ok ] && pass crosscheck_json_parses || fail crosscheck_json_parses "$r"
}
crosscheck_json_parses

# the heatmap's title holds the scene's file name: odd bytes are drawn, not refused
heatmap_odd_name() {
  if $GT render "$ALL" -o "$T/img.png" --array 2x2 --size 16x16 --quiet --heatmap "$T/h.png" \
    2>"$T/err" && [ -s "$T/h.png" ]; then
    pass heatmap_odd_name
  else
    fail heatmap_odd_name "$(head -c 300 "$T/err")"
  fi
}
heatmap_odd_name
