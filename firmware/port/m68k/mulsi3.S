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

/* No executable stack wanted (and ld warns without this note). */
	.section .note.GNU-stack,"",@progbits
