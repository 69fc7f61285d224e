#!/usr/bin/env bash
# Every C file of the project is as clang-format (.clang-format) leaves it:
# the layers, the ports, the tests' and the benchmarks' own programs (the
# Makefile's FORMAT_SRC, the files `make format` rewrites). And the check
# can fail: a copy of one file with its layout broken is refused.
set -u
. "$(dirname "$0")/../tools/testlib.sh"

if ! command -v clang-format >/dev/null; then
  fail format_clean "clang-format is not installed (make deps installs it)"
  exit 0
fi
files=$(make -s --no-print-directory format-list)
n=$(echo "$files" | wc -w)
if [ "$n" -lt 100 ]; then
  fail format_clean "the Makefile's FORMAT_SRC names only $n files"
elif out=$(clang-format --dry-run --Werror $files 2>&1); then
  pass format_clean
else
  fail format_clean "$(echo "$out" | grep -m3 'error:' | tr '\n' ' ')"
fi

# the check refuses a file whose layout is broken (a copy, in $T)
cp firmware/gt_sort.c "$T/gt_sort.c"
cp .clang-format "$T/"
sed -i 's/^  /    /' "$T/gt_sort.c"
if clang-format --dry-run --Werror "$T/gt_sort.c" >/dev/null 2>&1; then
  fail format_catches "a file indented by 4 passed"
else
  pass format_catches
fi
