#!/usr/bin/env bash
# The 68000 node image holds only MC68000 instructions (QEMU's -cpu m68000
# would run some 68020 ones, so this is checked on the disassembly by
# tests/m68k/check_68000.sh), the check itself rejects 68020 code and
# accepts every 68000 form, and the image fits the node's 128 KB.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"
CHECK=tests/m68k/check_68000.sh
ELF=build/m68k/gridtrace-node.elf
MIN_ELF=build/m68k-min/gridtrace-node-min.elf
HELPERS_ELF=build/m68k/tests/test_helpers.elf
M68K_CC=${M68K_CC:-m68k-linux-gnu-gcc}
M68K_AS=${M68K_AS:-m68k-linux-gnu-as}

if ! command -v "$M68K_CC" >/dev/null || ! command -v "$M68K_AS" >/dev/null; then
  fail m68k_isa_68000_only "$M68K_CC / $M68K_AS missing (make deps: gcc-m68k-linux-gnu)"
  exit 1
fi

# The main Makefile includes firmware/port/m68k/build.mk; until it does,
# use the fragment on its own.
m68k_make() {
  if grep -q 'firmware/port/m68k/build.mk' Makefile 2>/dev/null; then
    make -s "$@"
  else
    make -s -f firmware/port/m68k/build.mk "$@"
  fi
}

# --- the node image (and the helper test program) are plain 68000 code ---
isa_68000_only() {
  if ! m68k_make firmware "$HELPERS_ELF" >"$T/build" 2>&1; then
    fail m68k_isa_68000_only "build failed: $(tail -5 "$T/build")"
    return
  fi
  if bash "$CHECK" "$ELF" "$MIN_ELF" "$HELPERS_ELF" >"$T/check" 2>&1; then
    sed 's/^/  /' "$T/check"
    pass m68k_isa_68000_only
  else
    fail m68k_isa_68000_only "$(grep -v ': OK,' "$T/check" | head -20)"
  fi
}

# --- negative control: C compiled for the 68020 must be rejected ---
rejects_68020() {
  cat >"$T/bad.c" <<'EOF'
int mul(int a, int b) { return a * b; }         /* muls.l on a 68020 */
int sext(signed char c) { return c; }           /* extb.l on a 68020 */
long long wide(int a, int b) { return (long long)a * b; } /* muls.l 64-bit */
EOF
  if ! "$M68K_CC" -m68020 -O2 -c "$T/bad.c" -o "$T/bad.o" 2>"$T/err"; then
    fail m68k_isa_rejects_68020 "cannot compile the control: $(head -3 "$T/err")"
    return
  fi
  bash "$CHECK" "$T/bad.o" >"$T/out" 2>&1
  rc=$?
  if [ $rc -eq 1 ] && grep -q 'mulsl' "$T/out" && grep -q 'extbl' "$T/out"; then
    pass m68k_isa_rejects_68020
  else
    fail m68k_isa_rejects_68020 "exit $rc, muls.l/extb.l not both reported: $(head -5 "$T/out")"
  fi
}

# --- the real-world case: Debian's crt1.o hides a 68020 addressing mode
# (full-format extension word) behind an innocent-looking lea ---
rejects_debian_crt1() {
  crt1=$("$M68K_CC" -print-file-name=crt1.o)
  [ -f "$crt1" ] || return # no m68k libc installed: nothing to compare with
  bash "$CHECK" "$crt1" >"$T/out" 2>&1
  rc=$?
  if [ $rc -eq 1 ] && grep -q 'full-format extension word' "$T/out"; then
    pass m68k_isa_rejects_debian_crt1
  else
    fail m68k_isa_rejects_debian_crt1 "exit $rc: $(tail -2 "$T/out")"
  fi
}

# --- every forbidden form, one by one: each instruction must be flagged ---
rejects_each_form() {
  cat >"$T/forms.s" <<'EOF'
	muls.l %d1,%d0
	mulu.l %d1,%d2:%d3
	divs.l %d1,%d0
	divu.l %d1,%d0
	divsl.l %d1,%d2:%d0
	divul.l %d1,%d2:%d0
	extb.l %d0
	bra.l 1f
	bsr.l 1f
	beq.l 1f
1:	move.l (4,%a0,%d0.l*4),%d1
	move.l (2,%a0,%d0.w*2),%d1
	move.l ([8,%a0],%d0.l,12),%d1
	move.l ([8,%a0,%d0.l],12),%d1
	move.l (0x12345,%a0,%d0.l),%d1
	move.l (0x12345,%a0),%d1
	bfextu %d0{#2:#5},%d1
	bfset (%a0){#1:#3}
	cas.l %d0,%d1,(%a0)
	cas2.l %d0:%d1,%d2:%d3,(%a0):(%a1)
	chk2.l (%a0),%d0
	cmp2.l (%a0),%d0
	chk.l %d0,%d1
	pack %d0,%d1,#0
	unpk %d0,%d1,#0
	rtd #4
	link.l %a6,#-100000
	trapeq
	trapne.w #1
	movec %vbr,%d0
	moves.l (%a0),%d0
	move.w %ccr,%d0
	bkpt #1
	cmpi.l #1,(2,%pc)
	cmpi.w #1,(2,%pc,%d0.w)
	tst.l %a0
	tst.w %a1
	tst.l #5
	tst.w (2,%pc)
	tst.b (2,%pc,%d0.w)
	jmp (2,%pc,%d0.w)
	fmove.x %fp0,%fp1
	fadd.x %fp1,%fp0
	.word 0xa000
	.word 0xffff
EOF
  if ! "$M68K_AS" -m68040 -m68881 "$T/forms.s" -o "$T/forms.o" 2>"$T/err"; then
    fail m68k_isa_rejects_each_form "cannot assemble the forms: $(head -3 "$T/err")"
    return
  fi
  bash "$CHECK" "$T/forms.o" >"$T/out" 2>&1
  rc=$?
  # objdump may decode the two raw words as one (ColdFire) instruction, so
  # compare with the instructions it found rather than with the lines
  n=$(sed -n 's/.*FAIL, \([0-9]*\) of \1 instructions.*/\1/p' "$T/out")
  if [ $rc -eq 1 ] && [ -n "$n" ] && [ "$n" -ge 44 ]; then
    pass "m68k_isa_rejects_each_form ($n forms)"
  else
    fail m68k_isa_rejects_each_form "exit $rc, not every form flagged: $(tail -1 "$T/out")"
  fi
}

# --- positive control: every 68000 instruction and addressing mode that
# gas -m68000 accepts must pass (the check must not be stricter than the
# 68000) ---
accepts_68000_forms() {
  "$PY" - >"$T/all.s" <<'EOF'
EA = ["%d1", "%a1", "(%a1)", "(%a1)+", "-(%a1)", "(100,%a1)", "(-4,%a1,%d2.w)", "(10,%a1,%a2.l)",
      "(0x1234).w", "(0x123456).l", "(lbl,%pc)", "(lbl,%pc,%d1.l)", "#5", "#0x12345678"]
CC = "hi ls cc cs ne eq vc vs pl mi ge lt gt le".split()
L = []
for s in "bwl":
    for m in "ori andi subi addi eori cmpi".split():
        L += ["%s.%s #1,%s" % (m, s, e) for e in EA]
    for m in "negx clr neg not tst".split():
        L += ["%s.%s %s" % (m, s, e) for e in EA]
    L += ["move.%s %s,%s" % (s, a, b) for a in EA for b in EA]
    L += ["movea.%s %s,%%a2" % (s, e) for e in EA]
    for e in EA:
        # gas -m68000 accepts addq.b/subq.b to an address register, which
        # the 68000 manual does not allow (the check rejects it): skip
        if not (s == "b" and e == "%a1"):
            L += ["addq.%s #3,%s" % (s, e), "subq.%s #8,%s" % (s, e)]
        L += ["%s.%s %s,%%d1" % (m, s, e) for m in "or and sub add cmp".split()]
        L += ["%s.%s %%d1,%s" % (m, s, e) for m in "or and sub add eor".split()]
    L += ["%s.%s %s,%%d1" % (m, s, o) for m in "asl asr lsl lsr roxl roxr rol ror".split()
          for o in ("#3", "%d2", "#8")]
    L += ["subx.%s %%d1,%%d2" % s, "addx.%s -(%%a1),-(%%a2)" % s, "cmpm.%s (%%a1)+,(%%a2)+" % s]
for m in ["ori", "andi", "eori"]:
    L += [m + ".b #1,%ccr", m + ".w #0x2700,%sr"]
for e in EA:
    L += ["%s #3,%s" % (m, e) for m in "btst bchg bclr bset".split()]
    L += ["%s %%d1,%s" % (m, e) for m in "btst bchg bclr bset".split()]
    L += ["%s %s" % (m, e) for m in ["nbcd", "tas", "pea", "jmp", "jsr", "st", "sf"] +
          ["s" + c for c in CC]]
    L += ["lea %s,%%a3" % e, "chk.w %s,%%d1" % e, "move.w %s,%%sr" % e, "move.w %s,%%ccr" % e,
          "move.w %%sr,%s" % e, "divu.w %s,%%d1" % e, "divs.w %s,%%d1" % e,
          "mulu.w %s,%%d1" % e, "muls.w %s,%%d1" % e]
    L += ["movem.%s %%d1-%%d3/%%a1,%s" % (s, e) for s in "wl"]
    L += ["movem.%s %s,%%d1-%%d3/%%a1" % (s, e) for s in "wl"]
    L += ["%s.%s %s,%%a1" % (m, s, e) for m in ("suba", "adda", "cmpa") for s in "wl"]
    L += ["%s.w %s" % (m, e) for m in "asl asr lsl lsr roxl roxr rol ror".split()]
L += ["movep.w (8,%a1),%d1", "movep.l %d1,(-8,%a1)", "ext.w %d1", "ext.l %d1", "swap %d1",
      "move.l %usp,%a1", "move.l %a1,%usp", "link.w %a6,#-8", "unlk %a6", "trap #3", "nop", "rts",
      "rte", "rtr", "trapv", "reset", "stop #0x2700", "illegal", "moveq #-5,%d1", "sbcd %d1,%d2",
      "abcd -(%a1),-(%a2)", "exg %d1,%d2", "exg %a1,%a2", "exg %d1,%a2"]
L += ["b%s.%s lbl" % (c, w) for c in ["ra", "sr"] + CC for w in "sw"]
L += ["db%s %%d1,lbl" % c for c in ["t", "f", "ra"] + CC]
print("lbl:\n" + "\n".join("\t" + l for l in L))
EOF
  # drop what gas rejects for a 68000 (e.g. an immediate destination),
  # then assemble what is left
  "$M68K_AS" -m68000 "$T/all.s" -o /dev/null 2>"$T/err"
  grep -o 'all\.s:[0-9]*' "$T/err" | cut -d: -f2 | sort -un >"$T/rejected"
  awk 'NR == FNR { r[$1] = 1; next } !(FNR in r)' "$T/rejected" "$T/all.s" >"$T/ok.s"
  if ! "$M68K_AS" -m68000 "$T/ok.s" -o "$T/ok.o" 2>"$T/err"; then
    fail m68k_isa_accepts_68000_forms "gas: $(head -3 "$T/err")"
    return
  fi
  n=$(grep -c '^	' "$T/ok.s")
  if bash "$CHECK" "$T/ok.o" >"$T/out" 2>&1 && [ "$n" -gt 1500 ]; then
    pass "m68k_isa_accepts_68000_forms ($n forms)"
  else
    fail m68k_isa_accepts_68000_forms "$n forms: $(head -5 "$T/out")"
  fi
}

# --- both images (default and minimal) fit the node's 128 KB (make size) ---
fits_128k() {
  if m68k_make size >"$T/size" 2>&1 && [ "$(grep -c '^PASS size' "$T/size")" -eq 2 ] &&
    grep -q "^m68k image $MIN_ELF" "$T/size"; then
    pass "m68k_image_fits_128k ($(grep '^PASS size' "$T/size" | sed 's/^PASS size: //' |
      paste -sd ';'))"
  else
    fail m68k_image_fits_128k "$(grep -E '^ |^FAIL' "$T/size" | tr -s ' ' | tr '\n' ';')"
  fi
}

isa_68000_only
rejects_68020
rejects_debian_crt1
rejects_each_form
accepts_68000_forms
fits_128k
