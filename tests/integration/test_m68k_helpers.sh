#!/usr/bin/env bash
# The 68000 arithmetic helpers (firmware/port/m68k/libgcc68k.c, mulsi3.S)
# and the port's hand-written kernels (gt_fx68k.S: gt_fx_mul, gt_fx_dot3,
# __muldi3, gt_isqrt64, gt_isqrt32, gt_point_at, gt_sphere_disc,
# gt_fx_unit, gt_sphere_root, gt_udiv64_16, gt_fx_m68k.h's k_divu32_u16,
# mulsi3.S's gt_udiv64_32, and gt_kernel_fx.c's gt_fx_udiv_sat compiled
# for the 68000) against the host's C (for gt_fx_unit the firmware's own C
# form, compiled into the generator): a host
# program generates >= 10^5 cases per helper and >= 10^6 per kernel (edge
# values, then random operands of random magnitude) with the host's
# results; the 68000 program (tests/m68k/test_helpers.c) runs
# them under qemu-m68k-static -cpu m68000 and reports each mismatch. The
# memory functions are checked on the 68000 against byte loops.
# Prints "PASS name" / "FAIL name: why" per helper (counted by tests/run.sh).
# GT_M68K_SEED=N picks another random stream; GT_M68K_CASES=N the count,
# GT_M68K_KERNEL_CASES=N the kernels' count.
set -u
. "$(dirname "$0")/../tools/testlib.sh"
SRC=tests/m68k/test_helpers.c
ELF=build/m68k/tests/test_helpers.elf
QEMU=${QEMU_M68K:-qemu-m68k-static}
HOSTCC=${CC:-cc}
SEED=${GT_M68K_SEED:-1983}
CASES=${GT_M68K_CASES:-100000}
KERNEL_CASES=${GT_M68K_KERNEL_CASES:-1000000}

HELPERS="__mulsi3 __divsi3 __udivsi3 __modsi3 __umodsi3 __muldi3 __divdi3 __udivdi3 __moddi3
  __umoddi3 __ashldi3 __lshrdi3 __ashrdi3 gt_fx_mul gt_fx_dot3 gt_isqrt64 gt_point_at
  gt_isqrt32 gt_sphere_disc gt_fx_unit gt_sphere_root gt_udiv64_16 k_divu32_u16 gt_udiv64_32 gt_fx_udiv_sat memcpy memmove memset memcmp"
KERNELS=" __muldi3 gt_fx_mul gt_fx_dot3 gt_isqrt64 gt_point_at gt_isqrt32 gt_sphere_disc gt_fx_unit gt_sphere_root gt_udiv64_16 k_divu32_u16 gt_udiv64_32 gt_fx_udiv_sat "

missing=""
for t in m68k-linux-gnu-gcc "$QEMU" "$HOSTCC"; do
  command -v "$t" >/dev/null || missing="$missing $t"
done
if [ -n "$missing" ]; then
  fail m68k_helpers "missing:$missing (make deps: gcc-m68k-linux-gnu qemu-user-static)"
  exit 1
fi

# The main Makefile includes firmware/port/m68k/build.mk; until it does,
# use the fragment on its own. Same flags as the node image either way.
if grep -q 'firmware/port/m68k/build.mk' Makefile 2>/dev/null; then
  build() { make -s "$@"; }
else
  build() { make -s -f firmware/port/m68k/build.mk "$@"; }
fi
if ! build "$ELF" >"$T/build" 2>&1; then
  fail m68k_helpers "68000 build failed: $(tail -5 "$T/build")"
  exit 1
fi
# the generator's results for gt_fx_unit are the firmware's own C form
if ! "$HOSTCC" -O2 -std=c99 -Wall -Wextra -Werror -DGT_HELPERS_GEN -Ifirmware -Iprotocol -o "$T/gen" \
  "$SRC" firmware/gt_kernel_fx.c firmware/gt_isqrt.c -lm 2>"$T/err"; then
  fail m68k_helpers "host generator: $(head -5 "$T/err")"
  exit 1
fi
if ! "$T/gen" "$CASES" "$SEED" "$KERNEL_CASES" >"$T/cases"; then
  fail m68k_helpers "host generator failed"
  exit 1
fi
"$QEMU" -cpu m68000 "$ELF" <"$T/cases" >"$T/out" 2>"$T/err"
rc=$?

# one line per helper: "HELPER name cases=N bad=M"; mismatches "BAD name ..."
for h in $HELPERS; do
  line=$(grep "^HELPER $h " "$T/out")
  cases=$(echo "$line" | sed -n 's/.* cases=\([0-9]*\) .*/\1/p')
  bad=$(echo "$line" | sed -n 's/.* bad=\([0-9]*\)$/\1/p')
  if [ -z "$line" ]; then
    fail "m68k_helper_$h" "no result (exit $rc): $(head -c 300 "$T/err") $(grep -v '^HELPER' "$T/out" | head -3)"
  elif [ "$bad" != 0 ]; then
    fail "m68k_helper_$h" "$bad of $cases cases wrong (seed $SEED): $(grep "^BAD $h[ (]" "$T/out" | head -3 | tr '\n' ';')"
  elif [ "$cases" -lt "$CASES" ] || { [ "${KERNELS#* $h }" != "$KERNELS" ] && [ "$cases" -lt "$KERNEL_CASES" ]; }; then
    fail "m68k_helper_$h" "only $cases cases ran"
  else
    pass "m68k_helper_$h ($cases cases)"
  fi
done

# the 68000 side read the whole stream (it checks the record count) and
# exited 0 only if everything matched
summary=$(grep '^SUMMARY' "$T/out")
if [ $rc -eq 0 ] && [ -n "$summary" ]; then
  pass "m68k_helpers_run ($summary)"
else
  fail m68k_helpers_run "exit $rc, $(grep -v -e '^HELPER' -e '^BAD' "$T/out" | head -3) $(head -c 200 "$T/err")"
fi
