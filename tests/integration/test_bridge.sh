#!/usr/bin/env bash
# USB and HID bridges (docs/bridge.md): with no bridge plugged in,
# `gridtrace render --transport usb|hid --device VID:PID` must fail with
# the status gridtrace(1) gives for the reason it names (2: no such device;
# 1: libusb or hidapi cannot start), name the VID:PID on stderr, and write
# no image. (The
# framing itself is tested through a loopback in tests/unit/test_bridge.c;
# no test here pretends to be a device.)
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"

# absent TRANSPORT: the render fails and says which device it looked for
absent() {
  local tr=$1 name="absent_$1"
  rm -f "$T/out.png"
  # timeout: a tool that waited for a device instead of failing would hang the suite
  timeout 30 $GT render scenes/demo.nff -o "$T/out.png" --array 2x2 --size 32x32 --quiet \
    --transport "$tr" --device 1209:6502 >"$T/out" 2>"$T/err"
  rc=$?
  # a device that is not there is invalid input; a library that cannot
  # look is a failure
  local want=2
  grep -q "could not start\|listing USB devices failed" "$T/err" && want=1
  if [ $rc -eq 0 ]; then
    fail "$name" "exit 0 with no bridge present"
  elif [ $rc -eq 124 ]; then
    fail "$name" "still running after 30 s"
  elif [ $rc -ne $want ]; then
    fail "$name" "exit $rc, not $want, for: $(head -c 300 "$T/err")"
  elif ! grep -qi "1209:6502" "$T/err"; then
    fail "$name" "exit $rc, stderr does not name 1209:6502: $(head -c 300 "$T/err")"
  elif [ -e "$T/out.png" ]; then
    fail "$name" "exit $rc but $T/out.png was written"
  else
    echo "  $tr: exit $rc: $(head -1 "$T/err")"
    pass "$name"
  fi
}

# malformed --device values: exit 2 naming --device (as for the other bad
# arguments in test_render.sh), no image
bad_device() {
  local bad="" tr d
  for tr in usb hid; do
    for d in 1209 1209:65 1209:65021 0x1209:6502 zzzz:6502 zz:yy 1209-6502; do
      rm -f "$T/bad.png"
      timeout 30 $GT render scenes/demo.nff -o "$T/bad.png" --array 2x2 --size 32x32 --quiet \
        --transport "$tr" --device "$d" 2>"$T/err"
      rc=$?
      if [ $rc -ne 2 ] || ! grep -q -- "--device" "$T/err" || [ -e "$T/bad.png" ]; then
        bad="$bad [$tr $d: exit $rc, $(head -1 "$T/err")]"
      fi
    done
  done
  [ -z "$bad" ] && pass bad_device || fail bad_device "$bad"
}

if [ ! -x "$GT" ]; then
  fail absent_usb "$GT not built"
  fail absent_hid "$GT not built"
  exit 1
fi
absent usb
absent hid
bad_device
