#!/usr/bin/env bash
# Runs every test and ends with "N passed, N failed".
# C unit tests print "PASS name" / "FAIL name: why"; integration scripts
# print the same; pytest results are counted from its summary.
set -u
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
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
for t in build/tests/test_*; do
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
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
