#!/usr/bin/env bash
# check_68000.sh FILE... - fail if any code section of FILE (ELF executable
# or object) holds an instruction a plain MC68000 cannot execute.
#
# Why a check: QEMU's -cpu m68000 is not strict (it runs extb.l, a 68020
# instruction), so a 68020 instruction that slipped in (a 68020 libgcc or
# crt1 object, a -m68020 build, an inline-asm .word) would pass every test
# under QEMU and fault on the board.
#
# How: objdump -d (all-CPU decoder) gives the instruction boundaries and a
# readable line. Each instruction is then
#  1. matched against the forbidden 68010/68020/FPU mnemonics and operand
#     forms (clear messages for the usual suspects);
#  2. re-decoded by the 68000 opcode map below, with the addressing modes
#     each instruction allows on a 68000, and its length compared with
#     objdump's: this catches what a mnemonic list misses (tst.l %a0,
#     cmpi to PC-relative, 32-bit base displacements with scale 1, move
#     from ccr, odd branch displacements, ...) and any loss of sync;
#  3. and the file is disassembled again as a 68000 (-m m68k:68000): any
#     word that decoder cannot decode is rejected too.
# Words objdump cannot decode at all (.short) are rejected. An indexed
# PC-relative jmp/jsr is rejected: it dispatches through a jump table
# stored inside .text, which the disassembly reads as instructions (build
# with -fno-jump-tables; build.mk does).
#
# Prints every offending instruction with the reason and exits 1, or one
# summary line with the instruction count and exits 0. Exit 2: usage or
# tool error.
set -u
OBJDUMP=${M68K_OBJDUMP:-m68k-linux-gnu-objdump}
PY=${PYTHON:-python3}
if [ $# -eq 0 ]; then
  echo "usage: $0 FILE..." >&2
  exit 2
fi
command -v "$OBJDUMP" >/dev/null || {
  echo "check_68000: $OBJDUMP not found (apt-get install binutils-m68k-linux-gnu)" >&2
  exit 2
}
exec "$PY" - "$OBJDUMP" "$@" <<'PYEOF'
import re
import subprocess
import sys

objdump, files = sys.argv[1], sys.argv[2:]

# ---------------------------------------------------------------- objdump
LINE = re.compile(r"^\s*([0-9a-f]+):\t((?:[0-9a-f]{4} ?)+)\s*(?:\t(.*))?$")
FUNC = re.compile(r"^([0-9a-f]+) <(.*)>:$")


def disassemble(path, arch):
    """[(addr, [words], text, function)] for every code section."""
    cmd = [objdump, "-d", "-z"] + (["-m", arch] if arch else []) + [path]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        sys.exit(2)
    out, func = [], "?"
    for line in p.stdout.splitlines():
        m = FUNC.match(line)
        if m:
            func = m.group(2)
            continue
        m = LINE.match(line)
        if not m:
            continue
        words = [int(w, 16) for w in m.group(2).split()]
        if m.group(3) is None and out:  # continuation line: more words
            out[-1][1].extend(words)
        else:
            out.append((int(m.group(1), 16), words, (m.group(3) or "").strip(), func))
    return out


# ---------------------------------------------- forbidden mnemonics/forms
CC = r"(?:t|f|hi|ls|cc|cs|ne|eq|vc|vs|pl|mi|ge|lt|gt|le|hs|lo)"
BAD_MNEMONIC = [
    (r"f\w*", "FPU instruction"),
    (r"(?:muls|mulu)l", "32-bit multiply (68020)"),
    (r"(?:divs|divu)l+", "32-bit divide (68020)"),
    (r"extbl", "extb.l (68020)"),
    (r"b(?:ra|sr|" + CC[3:-1] + r")l", "32-bit branch displacement (68020)"),
    (r"bf\w+", "bit-field instruction (68020)"),
    (r"cas2?[bwl]?", "cas/cas2 (68020)"),
    (r"(?:chk2|cmp2)[bwl]?", "chk2/cmp2 (68020)"),
    (r"chkl", "chk.l (68020)"),
    (r"pack|unpk", "pack/unpk (68020)"),
    (r"rtd", "rtd (68010)"),
    (r"linkl", "link.l (68020)"),
    (r"trap" + CC + r"[wl]?", "trapcc (68020)"),
    (r"movec", "movec (68010)"),
    (r"moves[bwl]?", "moves (68010)"),
    (r"bkpt", "bkpt (68010)"),
    (r"callm|rtm", "callm/rtm (68020)"),
]
BAD_MNEMONIC = [(re.compile(r"^(?:" + p + r")$"), why) for p, why in BAD_MNEMONIC]
BAD_OPERAND = [
    (re.compile(r":[wl]:[248]\b"), "scaled index *2/*4/*8 (68020)"),
    (re.compile(r"\)@\("), "memory indirect addressing (68020)"),
    (re.compile(r"%z(?:a|d|pc)"), "suppressed base/index register (68020)"),
]


def text_reasons(text):
    mnem, _, ops = text.partition(" ")
    why = [w for r, w in BAD_MNEMONIC if r.match(mnem)]
    why += [w for r, w in BAD_OPERAND if r.search(ops)]
    if re.match(r"^cmpi[bwl]$", mnem) and "%pc@" in ops:
        why.append("cmpi to a PC-relative operand (68020)")
    if re.match(r"^tst[bwl]$", mnem) and re.match(r"^(?:(?:%a\d|%sp|%fp)$|#|%pc@)", ops):
        why.append("tst of an address register, immediate or PC-relative operand (68020)")
    if re.match(r"^j(?:mp|sr)$", mnem) and re.match(r"^%pc@\([^)]*,%[ad]\d", ops):
        why.append("indexed PC-relative jump: a jump table inside .text (use -fno-jump-tables)")
    if mnem in (".short", ".word", ".byte", ".long") or mnem == "":
        why.append("word that objdump cannot decode")
    return why


# ------------------------------------------------------- 68000 opcode map
class Bad(Exception):
    pass


DN, AN, IND, POST, PRE, D16, IDX, ABSW, ABSL, PCD, PCX, IMM = range(12)
ALL = set(range(12))
DATA = ALL - {AN}
CTRL = {IND, D16, IDX, ABSW, ABSL, PCD, PCX}
ALT = {DN, AN, IND, POST, PRE, D16, IDX, ABSW, ABSL}
DALT = ALT - {AN}
MALT = DALT - {DN}
CALT = CTRL & ALT
MODE_NAME = ["Dn", "An", "(An)", "(An)+", "-(An)", "d16(An)", "d8(An,Xn)", "abs.w",
             "abs.l", "d16(PC)", "d8(PC,Xn)", "#imm"]


class Insn:
    def __init__(self, words):
        self.w, self.pos = words, 1

    def take(self, n=1):
        if self.pos + n > len(self.w):
            raise Bad("68000 decoding needs more words than objdump's instruction")
        self.pos += n
        return self.w[self.pos - n:self.pos]

    def ea(self, mode, reg, size, allowed):
        key = mode if mode < 7 else (ABSW, ABSL, PCD, PCX, IMM, -1, -1, -1)[reg]
        if key < 0:
            raise Bad("undefined addressing mode 7/%d" % reg)
        if key not in allowed or (key == AN and size == "b"):
            raise Bad("addressing mode %s not allowed here on a 68000" % MODE_NAME[key])
        if key in (D16, ABSW, PCD):
            self.take()
        elif key == ABSL:
            self.take(2)
        elif key in (IDX, PCX):
            ext = self.take()[0]
            if ext & 0x0100:
                raise Bad("full-format extension word: 32-bit/suppressed base or memory indirect (68020)")
            if ext & 0x0600:
                raise Bad("scaled index *2/*4/*8 (68020)")
        elif key == IMM:
            self.take(2 if size == "l" else 1)

    def ea_lo(self, size, allowed):
        op = self.w[0]
        self.ea((op >> 3) & 7, op & 7, size, allowed)


def branch_even(disp, bits):
    if disp & 1:
        raise Bad("odd %d-bit branch displacement: address error on a 68000" % bits)


def decode(words):
    """Length in words of the 68000 instruction starting words; raises Bad."""
    i = Insn(words)
    op = words[0]
    line = op >> 12
    sz = "bwl?"[(op >> 6) & 3]
    mode = (op >> 3) & 7
    if line == 0:
        if op in (0x003C, 0x023C, 0x0A3C, 0x007C, 0x027C, 0x0A7C):  # ori/andi/eori ccr/sr
            i.take()
        elif op & 0x0100:
            if mode == 1:  # movep
                i.take()
            else:  # btst/bchg/bclr/bset Dn,<ea>
                i.ea_lo("b", DATA if (op >> 6) & 3 == 0 else DALT)
        else:
            sel = (op >> 9) & 7
            if sel == 4:  # btst/bchg/bclr/bset #n,<ea>
                i.take()
                i.ea_lo("b", DATA - {IMM} if (op >> 6) & 3 == 0 else DALT)
            elif sel == 7:
                raise Bad("cas (68020)" if sz == "?" else "moves (68010)")
            elif sz == "?":
                raise Bad("cmp2/chk2/cas/cas2/callm/rtm (68020)")
            else:  # ori/andi/subi/addi/eori/cmpi #imm,<ea>
                i.take(2 if sz == "l" else 1)
                i.ea_lo(sz, DALT)
    elif line in (1, 2, 3):  # move
        msz = {1: "b", 3: "w", 2: "l"}[line]
        i.ea_lo(msz, ALL)
        dmode, dreg = (op >> 6) & 7, (op >> 9) & 7
        if dmode == 1:
            if msz == "b":
                raise Bad("movea.b does not exist")
        else:
            i.ea(dmode, dreg, msz, DALT)
    elif line == 4:
        if op == 0x4AFC or op in (0x4E70, 0x4E71, 0x4E73, 0x4E75, 0x4E76, 0x4E77):
            pass  # illegal reset nop rte rts trapv rtr
        elif op == 0x4E72:  # stop
            i.take()
        elif op == 0x4E74:
            raise Bad("rtd (68010)")
        elif op in (0x4E7A, 0x4E7B):
            raise Bad("movec (68010)")
        elif op & 0xFFF0 == 0x4E40 or op & 0xFFF8 == 0x4E58 or op & 0xFFF0 == 0x4E60:
            pass  # trap, unlk, move usp
        elif op & 0xFFF8 == 0x4E50:  # link.w
            i.take()
        elif op & 0xFF80 == 0x4E80:  # jsr, jmp
            i.ea_lo("l", CTRL)
        elif op & 0xFFF8 == 0x4840 or op & 0xFFB8 == 0x4880:
            pass  # swap, ext.w, ext.l
        elif op & 0xFFF8 == 0x4848:
            raise Bad("bkpt (68010)")
        elif op & 0xFFF8 == 0x49C0:
            raise Bad("extb.l (68020)")
        elif op & 0xFFF8 == 0x4808:
            raise Bad("link.l (68020)")
        elif op & 0xFFC0 == 0x4840:  # pea
            i.ea_lo("l", CTRL)
        elif op & 0xFFC0 == 0x4800:  # nbcd
            i.ea_lo("b", DALT)
        elif op & 0xFB80 == 0x4880:  # movem
            i.take()
            msz = "l" if op & 0x40 else "w"
            i.ea_lo(msz, (CTRL | {POST}) if op & 0x0400 else (CALT | {PRE}))
        elif op & 0xFF80 == 0x4C00:
            raise Bad("32-bit multiply/divide (68020)")
        elif op & 0xFFC0 == 0x40C0:  # move from sr (unprivileged on a 68000)
            i.ea_lo("w", DALT)
        elif op & 0xFFC0 == 0x42C0:
            raise Bad("move from ccr (68010)")
        elif op & 0xFFC0 in (0x44C0, 0x46C0):  # move to ccr/sr
            i.ea_lo("w", DATA)
        elif op & 0xF900 == 0x4000 and sz != "?":  # negx clr neg not
            i.ea_lo(sz, DALT)
        elif op & 0xFFC0 == 0x4AC0:  # tas
            i.ea_lo("b", DALT)
        elif op & 0xFF00 == 0x4A00:  # tst
            i.ea_lo(sz, DALT)
        elif op & 0xF1C0 == 0x4180:  # chk.w
            i.ea_lo("w", DATA)
        elif op & 0xF1C0 == 0x4100:
            raise Bad("chk.l (68020)")
        elif op & 0xF1C0 == 0x41C0:  # lea
            i.ea_lo("l", CTRL)
        else:
            raise Bad("not a 68000 opcode")
    elif line == 5:
        if sz == "?":
            if mode == 1:  # dbcc
                branch_even(i.take()[0], 16)
            elif mode == 7 and (op & 7) in (2, 3, 4):
                raise Bad("trapcc (68020)")
            else:  # scc
                i.ea_lo("b", DALT)
        else:  # addq, subq
            i.ea_lo(sz, ALT)
    elif line == 6:
        d8 = op & 0xFF
        if d8 == 0:
            branch_even(i.take()[0], 16)
        elif d8 == 0xFF:
            raise Bad("32-bit branch displacement (68020)")
        else:
            branch_even(d8, 8)
    elif line == 7:
        if op & 0x0100:
            raise Bad("not a 68000 opcode")
    elif line in (8, 0xC):
        if op & 0x1C0 in (0x0C0, 0x1C0):  # divu.w divs.w / mulu.w muls.w
            i.ea_lo("w", DATA)
        elif op & 0x1F0 == 0x100:  # sbcd / abcd
            pass
        elif line == 0xC and op & 0x1F8 in (0x140, 0x148, 0x188):  # exg
            pass
        elif op & 0x100:  # or/and Dn,<ea> (also rejects pack/unpk)
            i.ea_lo(sz, MALT)
        else:  # or/and <ea>,Dn
            i.ea_lo(sz, DATA)
    elif line in (9, 0xD):
        if sz == "?":  # suba / adda
            i.ea_lo("l" if op & 0x100 else "w", ALL)
        elif op & 0x130 == 0x100:  # subx / addx
            pass
        elif op & 0x100:
            i.ea_lo(sz, MALT)
        else:
            i.ea_lo(sz, ALL)
    elif line == 0xB:
        if sz == "?":  # cmpa
            i.ea_lo("l" if op & 0x100 else "w", ALL)
        elif op & 0x100:
            if mode == 1:  # cmpm
                pass
            else:  # eor
                i.ea_lo(sz, DALT)
        else:  # cmp
            i.ea_lo(sz, ALL)
    elif line == 0xE:
        if sz == "?":
            if op & 0x0800:
                raise Bad("bit-field instruction (68020)")
            i.ea_lo("w", MALT)  # memory shift/rotate by 1
    else:
        raise Bad("line-%X opcode (FPU/coprocessor or emulator trap)" % line)
    return i.pos


# ----------------------------------------------------------------- check
def check(path):
    insns = disassemble(path, None)
    bad = []
    for addr, words, text, func in insns:
        why = text_reasons(text)
        try:
            n = decode(words)
            if n != len(words):
                why.append("68000 decoder reads %d words, objdump %d: lost sync" % (n, len(words)))
        except Bad as e:
            why.append(str(e))
        if why:
            bad.append((addr, words, text, func, list(dict.fromkeys(why))))
    # Independent cross-check with objdump's own 68000 decoder. After an
    # instruction already rejected it may be out of sync; skip those bytes.
    flagged = [(b[0], b[0] + 2 * len(b[1])) for b in bad]
    for addr, words, text, func in disassemble(path, "m68k:68000"):
        if text.startswith(".short") and not any(lo <= addr < hi for lo, hi in flagged):
            bad.append((addr, words, text, func, ["objdump -m m68k:68000 cannot decode it"]))
    bad.sort()
    for addr, words, text, func, why in bad:
        hexw = " ".join("%04x" % w for w in words)
        print("%s: %08x <%s>: %-20s %-32s %s" % (path, addr, func, hexw, text, "; ".join(why)))
    funcs = len({f for _, _, _, f in insns})
    if bad:
        print("check_68000: %s: FAIL, %d of %d instructions are not plain 68000"
              % (path, len(bad), len(insns)))
        return False
    if not insns:
        print("check_68000: %s: FAIL, no instructions found" % path)
        return False
    print("check_68000: %s: OK, %d instructions in %d functions, all plain 68000"
          % (path, len(insns), funcs))
    return True


ok = True
for f in files:
    ok = check(f) and ok
sys.exit(0 if ok else 1)
PYEOF
