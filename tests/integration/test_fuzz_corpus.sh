#!/usr/bin/env bash
# Replays every seed (tests/fuzz/corpus/NAME) and every crash input kept
# as a regression test (tests/fuzz/crashes/NAME) through its fuzz harness,
# built with the normal compiler and tests/fuzz/replay_main.c instead of
# libFuzzer (make all builds build/tests/fuzz/replay_NAME), so a bug the
# fuzzers found stays fixed without clang. Fuzzing itself is `make fuzz`.
. "$(dirname "$0")/../tools/testlib.sh"

for src in tests/fuzz/fuzz_*.c; do
  name=$(basename "$src" .c)
  name=${name#fuzz_}
  bin=$B/tests/fuzz/replay_$name
  if [ ! -x "$bin" ]; then
    fail "fuzz_${name}_corpus" "$bin is not built (make all)"
    continue
  fi
  dirs=()
  for d in tests/fuzz/corpus/$name tests/fuzz/crashes/$name; do
    [ -d "$d" ] && dirs+=("$d")
  done
  if [ ${#dirs[@]} -eq 0 ]; then
    fail "fuzz_${name}_corpus" "no tests/fuzz/corpus/$name"
    continue
  fi
  "$bin" "${dirs[@]}" >"$T/out" 2>"$T/err"
  rc=$?
  if [ $rc -eq 0 ] && grep -q "^PASS fuzz_${name}_corpus" "$T/out"; then
    cat "$T/out"
  elif grep -q '^FAIL ' "$T/out"; then
    grep '^FAIL ' "$T/out"
    sed 's/^/  /' "$T/err" | tail -n 20
  else
    # a sanitizer build reports on stderr and exits without the handler
    fail "fuzz_${name}_corpus" "exited with status $rc: $(grep -m1 -E 'ERROR|runtime error|check failed' "$T/err")"
    sed 's/^/  /' "$T/err" | tail -n 20
  fi
done
