#!/usr/bin/env bash
# Runs every test and ends with "N passed, N failed".
# C unit tests print "PASS name" / "FAIL name: why"; integration scripts
# print the same; pytest results are counted from its summary.
set -u
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
B=${GT_BUILD:-build}
export GT_BUILD=$B
# Under SAN=1 every sanitizer report of every process (children too, and
# tests that expect a non-zero exit) goes to a file in $sanlog: a report
# fails the run even when the test that provoked it passed.
sanlog=
if [ "${SAN:-0}" = 1 ]; then
  sanlog=$(mktemp -d)
  export ASAN_OPTIONS="log_path=$sanlog/asan:exitcode=86:detect_leaks=1:abort_on_error=0"
  export LSAN_OPTIONS="suppressions=$PWD/tests/tools/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="log_path=$sanlog/ubsan:exitcode=86:print_stacktrace=1:halt_on_error=1"
fi
# Outside the sanitizers, glibc's malloc fills every allocation with a byte
# that is not 0 (and freed memory with its complement), so code that reads
# memory it never wrote sees garbage in every test instead of the zeros a
# fresh heap often gives (AddressSanitizer fills with 0xbe itself; memcheck,
# test_memcheck.sh, sees the read whatever the bytes).
[ "${SAN:-0}" = 1 ] || export MALLOC_PERTURB_=${MALLOC_PERTURB_:-165}
pass=0
fail=0
log=$(mktemp)
count() { # count PASS/FAIL lines of a log, echo them, and note a crash
  local out=$1 rc=$2 name=$3
  cat "$out"
  local p f
  p=$(grep -c '^PASS ' "$out" || true)
  f=$(grep -c '^FAIL ' "$out" || true)
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
    echo "FAIL $name: exited with status $rc"
    f=1
  fi
  pass=$((pass + p))
  fail=$((fail + f))
}
for t in "$B"/tests/test_*; do
  [ -x "$t" ] || continue
  "$t" >"$log" 2>&1
  count "$log" $? "$(basename "$t")"
done
for t in tests/integration/*.sh; do
  [ -f "$t" ] || continue
  bash "$t" >"$log" 2>&1
  count "$log" $? "$(basename "$t")"
done
pydirs=()
for d in protocol/python tests/harness; do
  [ -d "$d" ] && ls "$d"/test_*.py >/dev/null 2>&1 && pydirs+=("$d")
done
if [ ${#pydirs[@]} -gt 0 ]; then
  "$PYTHON" -m pytest -q -rA -p no:cacheprovider "${pydirs[@]}" >"$log" 2>&1
  rc=$?
  cat "$log"
  p=$(grep -Eo '[0-9]+ passed' "$log" | tail -1 | grep -Eo '[0-9]+' || echo 0)
  f=$(grep -Eo '[0-9]+ (failed|error)' "$log" | awk '{s+=$1} END {print s+0}')
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  pass=$((pass + p))
  fail=$((fail + f))
fi
rm -f "$log"
if [ -n "$sanlog" ]; then
  reports=$(ls "$sanlog")
  if [ -n "$reports" ]; then
    for r in "$sanlog"/*; do
      echo "FAIL sanitizer: $(basename "$r")"
      head -40 "$r"
    done
    fail=$((fail + $(ls "$sanlog" | wc -l)))
  else
    echo "PASS sanitizer: no AddressSanitizer or UndefinedBehaviorSanitizer report"
    pass=$((pass + 1))
  fi
  rm -rf "$sanlog"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
