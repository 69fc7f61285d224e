/*
 * mulsi3.S - __mulsi3, the 32x32->32 multiply gcc calls on a plain 68000.
 *
 * Why assembly: gcc -m68000 has no 32-bit multiply instruction, so a C
 * __mulsi3 would itself be compiled into a call to __mulsi3. Debian's
 * libgcc copy is 68000-safe but comes with the rest of a 68020 libgcc, so
 * the firmware links none of it.
 *
 * Method: with a = ah:al and b = bh:bl (16-bit halves),
 *   a*b mod 2^32 = al*bl + ((ah*bl + al*bh) << 16)
 * using mulu.w (16x16->32). Only the low 16 bits of each cross product
 * survive the shift, so signed and unsigned operands give the same result.
 * A zero high half skips its cross product: mulu.w costs 38-70 cycles
 * while the test costs ~12, and most firmware operands are small positive
 * values (pixel indices, sizes) with ah == 0 or bh == 0.
 *
 * ABI (gcc m68k SVR4): arguments on the stack, a at 4(%sp), b at 8(%sp),
 * big-endian so the high half of a is the word at 4(%sp) and its low half
 * the word at 6(%sp); result in %d0; %d0-%d1/%a0-%a1 may be clobbered.
 */
	.section .text.__mulsi3,"ax",@progbits
	.globl	__mulsi3
	.type	__mulsi3,@function
	.even
__mulsi3:
	move.w	6(%sp),%d0	| al
	mulu.w	10(%sp),%d0	| d0 = al*bl, the full 32-bit low product
	move.w	4(%sp),%d1	| ah (sets Z)
	beq.s	1f
	mulu.w	10(%sp),%d1	| ah*bl
	swap	%d1
	clr.w	%d1		| (ah*bl) << 16, mod 2^32
	add.l	%d1,%d0
1:	move.w	8(%sp),%d1	| bh (sets Z)
	beq.s	2f
	mulu.w	6(%sp),%d1	| bh*al
	swap	%d1
	clr.w	%d1		| (al*bh) << 16, mod 2^32
	add.l	%d1,%d0
2:	rts
	.size	__mulsi3,.-__mulsi3

/*
 * __udivdi3, __umoddi3, __divdi3, __moddi3 for a divisor of 17 to 32
 * bits (2^16 <= |d| < 2^32), the case the kernels meet most (a 48 / 29-bit
 * division is their usual one), and for 16-bit divisors (four divu.w); a
 * divisor of 33 bits or more goes to the C form in libgcc68k.c
 * (__gt_udivmod64).
 *
 * Knuth's algorithm D (TAOCP vol. 2, 4.3.1) in base 2^16, so that each
 * quotient digit costs one divu.w and two to three mulu.w: d is shifted
 * left until its bit 31 is set, n with it (96 bits: what leaves n's top
 * is below 2^15, so below d, and starts the remainder r). Then each
 * 16-bit digit of n, from the top, is brought down next to r: the
 * quotient digit is estimated from r's top digits over d's top digit
 * (divu.w), corrected with d's low digit, which with a two-digit divisor
 * makes it exact (at most two corrections), and r * 2^16 + digit - qhat d,
 * which is below d, is computed modulo 2^32. The shifted n is kept on the
 * stack, and each quotient digit replaces the digit of n it came from.
 * In assembly with the signs and the choice of path, because the C
 * around it (__divdi3 calling udivmod64) cost a third of the time.
 * tests/integration/test_m68k_helpers.sh checks all four against the host
 * on 10^5 cases each and every pair of edge values.
 */
	.section .text.__gt_div64,"ax",@progbits
	.type	knuth64_32,@function
	.even
/* %d0:%d1 / %d2 (2^16 <= %d2): the quotient in %d0:%d1, the remainder in
 * %d4. Clobbers %d2-%d7 and %a0-%a1. */
knuth64_32:
	bsr.s	.Lknuth_norm	| r: n's top bits, shifted out
	move.l	%d1,-(%sp)	| the shifted n, whose digits become the quotient's
	move.l	%d0,-(%sp)
	move.l	%d3,%a1
	move.l	%d2,%d3
	clr.w	%d3
	swap	%d3		| d's top digit
	move.l	%sp,%a0
	moveq	#0,%d7
	move.w	(%a0),%d7
	bsr.s	.Lknuth_digit
	move.w	%d5,(%a0)+
	move.w	(%a0),%d7
	bsr.s	.Lknuth_digit
	move.w	%d5,(%a0)+
	move.w	(%a0),%d7
	bsr.s	.Lknuth_digit
	move.w	%d5,(%a0)+
	move.w	(%a0),%d7
	bsr.s	.Lknuth_digit
	move.w	%d5,(%a0)
	move.l	%a1,%d0
	lsr.l	%d0,%d4		| the remainder, shifted back
	move.l	(%sp)+,%d0	| the quotient
	move.l	(%sp)+,%d1
	rts
	| the normalisation: d (%d2 >= 2^16) shifted left until its bit 31
	| is set, by %d3 places, and n (%d0:%d1) with it, what leaves n's top
	| in %d4 (the first remainder, below 2^15); clobbers %d5 and %d6
.Lknuth_norm:
	moveq	#0,%d3
	cmp.l	#0x1000000,%d2
	bcc.s	1f
	lsl.l	#8,%d2
	addq.w	#8,%d3
1:	cmp.l	#0x10000000,%d2
	bcc.s	1f
	lsl.l	#4,%d2
	addq.w	#4,%d3
1:	cmp.l	#0x40000000,%d2
	bcc.s	1f
	lsl.l	#2,%d2
	addq.w	#2,%d3
1:	tst.l	%d2
	bmi.s	1f
	add.l	%d2,%d2
	addq.w	#1,%d3
1:	moveq	#0,%d4
	tst.w	%d3
	beq.s	2f
	moveq	#32,%d5
	sub.w	%d3,%d5
	move.l	%d0,%d4
	lsr.l	%d5,%d4
	lsl.l	%d3,%d0
	move.l	%d1,%d6
	lsr.l	%d5,%d6
	or.l	%d6,%d0
	lsl.l	%d3,%d1
2:	rts
	| one digit: r in %d4 (< d), the digit in %d7, d in %d2, its top digit
	| in %d3; returns the quotient digit in %d5, the new r in %d4;
	| clobbers %d0, %d1 and %d6
.Lknuth_digit:
	cmp.l	#0x10000,%d4
	bcc.s	4f
	move.l	%d4,%d6
	swap	%d6
	move.w	%d7,%d6		| r 2^16 + digit, in 32 bits
	cmp.l	%d2,%d6
	bcc.s	4f
	move.l	%d6,%d4		| below d: the digit is 0
	moveq	#0,%d5
	rts
4:	move.l	%d4,%d6
	clr.w	%d6
	swap	%d6
	cmp.l	%d3,%d6
	bcs.s	5f
	move.l	#0xffff,%d5	| r's top digit >= d's: qhat = 2^16 - 1
	move.l	%d3,%d6
	swap	%d6
	neg.l	%d6
	add.l	%d4,%d6
	add.l	%d3,%d6		| rhat = r - (2^16 - 1) top
	bra.s	6f
5:	move.l	%d4,%d6
	divu.w	%d3,%d6
	moveq	#0,%d5
	move.w	%d6,%d5		| qhat
	clr.w	%d6
	swap	%d6		| rhat
6:	cmp.l	#0xffff,%d6
	bhi.s	7f
	move.w	%d2,%d0
	mulu.w	%d5,%d0		| qhat * d's low digit
	move.l	%d6,%d1
	swap	%d1
	move.w	%d7,%d1		| rhat 2^16 + digit
	cmp.l	%d1,%d0
	bls.s	7f
	subq.l	#1,%d5
	add.l	%d3,%d6
	bra.s	6b
7:	swap	%d4
	move.w	%d7,%d4		| r 2^16 + digit, modulo 2^32
	move.w	%d2,%d0
	mulu.w	%d5,%d0
	sub.l	%d0,%d4
	move.w	%d3,%d0
	mulu.w	%d5,%d0
	swap	%d0
	clr.w	%d0
	sub.l	%d0,%d4
	rts
	.size	knuth64_32,.-knuth64_32

/* uint32_t gt_udiv64_32(uint64_t n, uint32_t d): floor(n / d) for a
 * quotient the caller bounds below 2^32 (n < d 2^32, d > 0;
 * firmware/gt_kernel_fx.h's k_udiv64_32): the 64 / 32-bit division a
 * 68020 does in one divu.l, here the last two digits of knuth64_32's
 * four, the first two being known to be 0. n's high long, shifted with
 * d, is then the first remainder. A 16-bit d takes two divu.w (n's high
 * long is below d, so neither overflows). d = 0 traps, as a hardware
 * divide would; a larger quotient gives a wrong one. Checked against the
 * C on 10^6 random cases by tests/integration/test_m68k_helpers.sh. */
	.globl	gt_udiv64_32
	.type	gt_udiv64_32,@function
	.even
gt_udiv64_32:
	movem.l	%d2-%d7,-(%sp)
	movem.l	28(%sp),%d0-%d2	| n high, n low, d
	cmp.l	#0x10000,%d2
	bcs.s	8f
	bsr.w	.Lknuth_norm	| what leaves n's top is 0 here
	move.l	%d0,%d4		| r: n's high long, below d
	move.l	%d1,%a0		| n's low digits
	move.l	%d2,%d3
	clr.w	%d3
	swap	%d3		| d's top digit
	move.l	%d1,%d7
	swap	%d7		| n1
	bsr.w	.Lknuth_digit
	move.l	%d5,%a1		| the quotient's high digit
	move.l	%a0,%d7		| n0
	bsr.w	.Lknuth_digit
	move.l	%a1,%d0
	swap	%d0
	move.w	%d5,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
8:	move.l	%d0,%d4		| a 16-bit d: n's high long (below d) : n1
	swap	%d4
	move.l	%d1,%d5
	swap	%d5
	move.w	%d5,%d4
	divu.w	%d2,%d4		| r : q1
	move.w	%d4,%d0
	swap	%d0
	move.w	%d1,%d4		| r : n0
	divu.w	%d2,%d4
	move.w	%d4,%d0		| q1 : q0
	movem.l	(%sp)+,%d2-%d7
	rts
	.size	gt_udiv64_32,.-gt_udiv64_32

/* __udivdi3, __umoddi3, __divdi3, __moddi3: one body, the mode on the
 * stack (bit 0: the remainder is wanted; bit 1: signed). Signed: the
 * magnitudes are divided; the quotient is negative when the signs differ,
 * the remainder takes n's sign (C truncates toward 0); -2^63 negates to
 * itself, which read as unsigned is its magnitude. A divisor of 17 to 32
 * bits takes knuth64_32, a 16-bit one four divu.w, a wider one
 * libgcc68k.c's __gt_udivmod64. */
	.globl	__udivdi3
	.type	__udivdi3,@function
	.globl	__umoddi3
	.type	__umoddi3,@function
	.globl	__divdi3
	.type	__divdi3,@function
	.globl	__moddi3
	.type	__moddi3,@function
	.even
__udivdi3:
	moveq	#0,%d0
	bra.s	1f
__umoddi3:
	moveq	#1,%d0
	bra.s	1f
__divdi3:
	moveq	#2,%d0
	bra.s	1f
__moddi3:
	moveq	#3,%d0
1:	movem.l	%d2-%d7,-(%sp)
	lea	-14(%sp),%sp	| 0: the mode (word); 2: the sign; 6: the C form's remainder
	move.w	%d0,(%sp)
	moveq	#0,%d7		| the result's sign, in bit 31
	movem.l	42(%sp),%d0-%d3	| n high, n low, d high, d low
	btst	#1,1(%sp)
	beq.s	3f
	move.l	%d0,%d7		| the remainder's sign: n's
	btst	#0,1(%sp)
	bne.s	2f
	eor.l	%d2,%d7		| the quotient's: n's and d's
2:	tst.l	%d2
	bpl.s	2f
	neg.l	%d3
	negx.l	%d2
2:	tst.l	%d0
	bpl.s	3f
	neg.l	%d1
	negx.l	%d0
3:	move.l	%d7,2(%sp)
	tst.l	%d2
	bne.s	4f		| |d| >= 2^32: in C
	cmp.l	#0x10000,%d3
	bcs.s	8f
	move.l	%d3,%d2
	bsr	knuth64_32
	moveq	#0,%d2
	move.l	%d4,%d3		| the remainder
	bra.s	5f
8:	moveq	#0,%d4		| a 16-bit divisor: long division in four
	move.l	%d0,%d5		| digits, one divu.w each (every partial
	swap	%d5		| remainder is below d, so no digit overflows;
	move.w	%d5,%d4		| d = 0 traps, as a hardware divide would)
	divu.w	%d3,%d4
	move.w	%d4,%d6		| q3
	move.w	%d0,%d4
	divu.w	%d3,%d4
	swap	%d6
	move.w	%d4,%d6		| q3 : q2
	move.l	%d1,%d5
	swap	%d5
	move.w	%d5,%d4
	divu.w	%d3,%d4
	move.w	%d4,%d7		| q1
	move.w	%d1,%d4
	divu.w	%d3,%d4
	swap	%d7
	move.w	%d4,%d7		| q1 : q0
	clr.w	%d4
	swap	%d4
	move.l	%d6,%d0
	move.l	%d7,%d1
	moveq	#0,%d2
	move.l	%d4,%d3		| the remainder
	bra.s	5f
4:	pea	6(%sp)		| |d| >= 2^32, in C
	movem.l	%d0-%d3,-(%sp)
	jsr	__gt_udivmod64
	lea	20(%sp),%sp
	movem.l	6(%sp),%d2-%d3	| the remainder
5:	btst	#0,1(%sp)
	beq.s	6f
	move.l	%d2,%d0
	move.l	%d3,%d1
6:	tst.l	2(%sp)
	bpl.s	7f
	neg.l	%d1
	negx.l	%d0
7:	lea	14(%sp),%sp
	movem.l	(%sp)+,%d2-%d7
	rts
	.size	__udivdi3,.-__udivdi3
	.size	__umoddi3,.-__umoddi3
	.size	__divdi3,.-__divdi3
	.size	__moddi3,.-__moddi3

/* uint32_t __udivsi3(uint32_t n, uint32_t d), uint32_t __umodsi3(...):
 * for a 16-bit divisor (the common case: cell boundaries, crossing times,
 * pixel homes) one divu.w when n / d fits 16 bits, else long division in
 * two 16-bit digits (the first remainder is below d, so the second digit
 * fits too); a wider divisor goes to the C forms in libgcc68k.c. A zero
 * divisor traps in divu.w, as a hardware divide would. The two are kept
 * apart, not one body with a flag as the 64-bit ones: the flag's tests
 * made the demo's cycle-exact 3x3 frame 0.6% slower for 20 bytes. */
	.section .text.__gt_div32,"ax",@progbits
	.globl	__udivsi3
	.type	__udivsi3,@function
	.even
__udivsi3:
	move.l	8(%sp),%d1
	cmp.l	#0x10000,%d1
	bcc.s	9f
	move.l	4(%sp),%d0
	swap	%d0
	cmp.w	%d1,%d0
	bcc.s	1f		| n's top half >= d: two digits
	swap	%d0
	divu.w	%d1,%d0
	and.l	#0xffff,%d0
	rts
1:	moveq	#0,%d0
	move.w	4(%sp),%d0
	divu.w	%d1,%d0		| r1 : q1
	move.l	%d0,%a0
	move.w	6(%sp),%d0	| r1 : n's low half
	divu.w	%d1,%d0		| r0 : q0
	move.l	%a0,%d1
	swap	%d1
	move.w	%d0,%d1		| q1 : q0
	move.l	%d1,%d0
	rts
9:	jmp	__gt_udivsi3_c
	.size	__udivsi3,.-__udivsi3

	.globl	__umodsi3
	.type	__umodsi3,@function
	.even
__umodsi3:
	move.l	8(%sp),%d1
	cmp.l	#0x10000,%d1
	bcc.s	9f
	move.l	4(%sp),%d0
	swap	%d0
	cmp.w	%d1,%d0
	bcc.s	1f
	swap	%d0
	divu.w	%d1,%d0
	clr.w	%d0
	swap	%d0
	rts
1:	moveq	#0,%d0
	move.w	4(%sp),%d0
	divu.w	%d1,%d0
	move.w	6(%sp),%d0
	divu.w	%d1,%d0
	clr.w	%d0
	swap	%d0
	rts
9:	jmp	__gt_umodsi3_c
	.size	__umodsi3,.-__umodsi3

/* No executable stack wanted (and ld warns without this note). */
	.section .note.GNU-stack,"",@progbits
