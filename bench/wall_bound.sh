#!/usr/bin/env bash
# How close the 10x10 in-process array can come to one 1x1 node in wall
# time on this machine (make bench; also on its own). Issue 13 asked for
# the 10x10 array within 1.5x of the same scene on 1x1 nodes, using 2
# cores. This measures what bounds that ratio from below:
#   - the 10x10 run, on one thread, under perf (sampling at 4 kHz; its
#     seconds from the best of REPEAT runs without perf): every
#     sample is put in one of four classes by the function it fell in
#     (the lists below; a function in none of them counts as bookkeeping,
#     so the bound stays a lower bound):
#       ray   the work a node does for a ray in its volume: the
#             intersection kernels, space tracing, shading, volume tests,
#             the octree build at set-up;
#       hop   the work of a ray or return crossing a volume: cell entry
#             and exit, routing, packing and unpacking a packet (the
#             copies of its bytes count as bookkeeping: memmove also
#             moves the simulator's mailbox entries);
#       host  the host tool's own work, the same for both arrays: reading
#             the scene, writing the PNG;
#       rest  the scheduling around it: the node's choice of the next
#             packet and its waiting records, mailbox accounting, the
#             port, the simulator's windows and threads;
#   - the 1x1 run's wall time (best of REPEAT, one thread: one node);
#   - beside them, the 10x10 run on 2 threads (best of REPEAT) and the
#     busiest node's share of all intersection tests: the windows run in
#     lock step, so a node that makes a large share of the work keeps the
#     second thread waiting (that is load balance, not scheduling).
# The bound: even if 'rest' cost nothing and the nodes' ray and hop work
# were split perfectly over the 2 cores, the 10x10 run would take
#   host + (ray + hop) / 2
# seconds, and its ratio to the 1x1 run's time is the smallest the array
# can reach here. 'rest per step' is what each of the array's steps may
# then cost at most for the ratio to stay within 1.5x.
# Results in bench/results/wall-bound.md. Needs perf (linux-perf, from
# make deps-bench) and perf_event_paranoid <= 2 or root.
set -u
cd "$(dirname "$0")/.."
GT=build/gridtrace
SPD=${GT_SPD_DIR:-../shared/scenes/spd}
REPEAT=${REPEAT:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

if ! command -v perf >/dev/null || ! perf stat -e task-clock true >/dev/null 2>&1; then
  echo "== the 10x10 array's wall-time bound: skipped (perf missing or not allowed here) =="
  exit 0
fi

node() { # scene array ram threads [stats]
  $GT render "$1" -o "$T/g.png" --size 256x256 --array "$2" --node-ram "$3" --max-depth 5 \
    --quiet --timing none --threads "$4" ${5:+--stats "$5"}
}
now() { date +%s.%N; }
best_run() { # scene array ram threads: the best wall seconds of REPEAT runs
  local b=
  for _ in $(seq 1 "$REPEAT"); do
    local t0
    t0=$(now)
    node "$1" "$2" "$3" "$4" >/dev/null 2>&1 || return 1
    b=$(awk -v a="$t0" -v b="$(now)" -v c="$b" 'BEGIN { t = b - a; print (c == "" || t < c) ? t : c }')
  done
  echo "$b"
}
scene_path() {
  case $1 in
  demo) echo scenes/demo.nff ;;
  *) echo "$SPD/$1.nff" ;;
  esac
}

echo "== the 10x10 array's wall-time bound: 256x256, depth 5; 10x10 on 1 thread (shares from perf), 10x10 and 1x1 best of $REPEAT =="
printf "%-10s %8s %7s %7s %7s %7s %9s %8s %12s %14s %10s %9s\n" scene "10x10 s" ray hop host rest "1x1 s" steps bound \
  "rest/step@1.5x" "2 threads" "busiest"
for s in ${SCENES:-balls-3 rings-2 mount-6 teapot-6 demo}; do
  f=$(scene_path "$s")
  if [ ! -f "$f" ]; then
    echo "$s: $f not found (GT_SPD_DIR names the SPD scenes)"
    continue
  fi
  if ! perf record -q -F 4000 -o "$T/perf.data" -- \
    "$GT" render "$f" -o "$T/g.png" --size 256x256 --array 10x10 --node-ram 4194304 \
    --max-depth 5 --quiet --timing none --threads 1 --stats "$T/s.json" >/dev/null 2>&1; then
    echo "$s: the profiled 10x10 run failed"
    continue
  fi
  # the shares come from the profile, the seconds from runs without perf
  # (its start and its writing add about a second to a run)
  big=$(best_run "$f" 10x10 4194304 1) || {
    echo "$s: the 10x10 run failed"
    continue
  }
  one=$(best_run "$f" 1x1 268435456 1) || {
    echo "$s: the 1x1 run failed"
    continue
  }
  two=$(best_run "$f" 10x10 4194304 2) || {
    echo "$s: the 10x10 run on 2 threads failed"
    continue
  }
  perf script -i "$T/perf.data" -F ip,sym,dso >"$T/samples" 2>/dev/null
  python3 - "$s" "$big" "$one" "$T/s.json" "$T/samples" "$two" <<'PY'
import json, re, sys

scene, big, one, stats, samples = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
two = float(sys.argv[6])
# by function name (exact, or a prefix ending in '*')
classes = {
    "ray": """process_ray* try_surface search_octree* walk_ray* walk_next* gt_hit_* gt_isqrt*
        gt_oct_* gt_shade* gt_fan_contains gt_tri_contains gt_fx_* gt_cell_of gt_volmap_*
        gt_smooth_normal gt_eye_ray gt_distance_to gt_point_at gt_surface_normal gt_cone*
        oct_get surf_at cone_frames gt_refract* gt_reflect* k_* build build_octree build_index
        triangle_box_overlap* gt_polygon_box_overlap gt_sphere_box* gt_box_* gt_radix* gt_sort*
        store_surface handle_surface gt_surface_cells sort_scan_order tri_* gen_* gt_unpack_surface*
        gt_setup_* gt_pack_surface* generate_primary gt_pixel_ray* end_chain commit_ray
        count_created plan_ray plan_return return_hop gt_kernel_*""",
    "hop": """gt_cell_enter gt_cell_exit gt_route_* gt_ray_encode gt_ray_decode gt_ret_encode
        gt_ret_decode gt_pack_ray gt_pack_ret gt_unpack_ray gt_unpack_ret gt_wire_*
        gt_pixel_home gt_return_encode gt_return_decode q14_vec_ok_at
        gt_coord_from_pos""",
    "host": """gt_nff_* nff_* gt_obj_* png_* deflate* inflate* adler32* crc32* *libz* gt_png_*
        write_png* gt_scene_*""",
}
pats = {}
for c, names in classes.items():
    for n in names.split():
        pats.setdefault(c, []).append(re.compile(re.escape(n).replace(r"\*", ".*") + "$"))
count = {"ray": 0, "hop": 0, "host": 0, "rest": 0}
total = 0
for line in open(samples):
    # "symbol (dso)"; a library without symbols gives only its address
    m = re.match(r"\s*[0-9a-f]*\s*(\S+)?\s*\((.*)\)\s*$", line)
    if not m:
        continue
    sym, dso = m.group(1) or "", m.group(2)
    if "libz" in dso or "libpng" in dso:
        sym = "*libz*"
    total += 1
    for c in ("ray", "hop", "host"):
        if any(p.match(sym) for p in pats[c]):
            count[c] += 1
            break
    else:
        count["rest"] += 1
if total == 0:
    print(f"{scene}: no samples")
    sys.exit(0)
sec = {c: big * count[c] / total for c in count}
nodes = json.load(open(stats))["nodes"]
steps = sum(n["steps"] for n in nodes)
# the busiest node's share of all intersection tests: windows run in lock
# step, so a second thread cannot take the work of one node off it
tests = [n["intersection_tests"] for n in nodes]
busiest = max(tests) / max(1, sum(tests))
bound = (sec["host"] + (sec["ray"] + sec["hop"]) / 2) / one
# what all the rest may cost per step, on 2 cores, for 1.5x
left = (1.5 * one - sec["host"] - (sec["ray"] + sec["hop"]) / 2) * 2 / steps * 1e9
print(f"{scene:<10} {big:8.2f} {sec['ray']:7.2f} {sec['hop']:7.2f} {sec['host']:7.2f} "
      f"{sec['rest']:7.2f} {one:9.2f} {steps:8d} {bound:11.2f}x {left:11.1f} ns {two:10.2f} {busiest:8.0%}")
PY
done
