#!/usr/bin/env bash
# run_fuzz.sh DIR SECONDS NAME... - the body of `make fuzz`: runs each
# libFuzzer binary DIR/fuzz_NAME for SECONDS from the seeds in
# tests/fuzz/corpus/NAME and the regression inputs in tests/fuzz/crashes/NAME
# (read-only: new inputs go to DIR/work/NAME, so the kept corpus stays
# clean), then prints one line per harness: executions, executions per
# second, new inputs, crashes. Exits 1 if any harness crashed; the input
# is left in DIR as crash-NAME-* with a note on how to keep it.
# FUZZ_JOBS=2 runs two harnesses at a time (default 1); FUZZ_KEEP_WORK=1
# goes on from the inputs an earlier run found instead of starting afresh
# (new-inputs then counts them too).
set -u
cd "$(dirname "$0")/../.." || exit 1
dir=$1
secs=$2
shift 2
jobs=${FUZZ_JOBS:-1}

run_one() {
  local name=$1 work="$dir/work/$1" log="$dir/$1.log"
  [ "${FUZZ_KEEP_WORK:-0}" = 1 ] || rm -rf "$work"
  mkdir -p "$work" tests/fuzz/crashes/"$name"
  rm -f "$dir"/crash-"$name"-*
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: or a runaway
  "$dir/fuzz_$name" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/crash-$name-" \
    "$work" tests/fuzz/corpus/"$name" tests/fuzz/crashes/"$name" >"$log" 2>&1
  echo $? >"$log.rc"
}

pids=()
for name in "$@"; do
  run_one "$name" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}"
    pids=("${pids[@]:1}")
  fi
done
wait

status=0
printf '%-14s %12s %10s %11s %8s\n' harness executions exec/s new-inputs crashes
for name in "$@"; do
  log="$dir/$name.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  new=$(find "$dir/work/$name" -type f | wc -l)
  crashes=$(ls "$dir"/crash-"$name"-* 2>/dev/null | wc -l)
  rc=$(cat "$log.rc")
  printf '%-14s %12s %10s %11s %8s\n' "$name" "${execs:-?}" "${rate:-?}" "$new" "$crashes"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    status=1
  fi
done
for name in "$@"; do
  rc=$(cat "$dir/$name.log.rc")
  [ "$rc" -eq 0 ] && continue
  echo
  echo "fuzz_$name failed (exit $rc); the report is in $dir/$name.log:"
  grep -m3 -E 'ERROR|SUMMARY|check failed|runtime error' "$dir/$name.log" | sed 's/^/  /'
  for f in "$dir"/crash-"$name"-*; do
    [ -f "$f" ] || continue
    echo "  input: $f"
    echo "  reproduce: $dir/fuzz_$name $f"
    echo "  once fixed, keep it as a regression test:"
    echo "    cp $f tests/fuzz/crashes/$name/<what-the-bug-was>"
  done
done
exit $status
