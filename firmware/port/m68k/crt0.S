/*
 * crt0.S - start-up code of the 68000 node image.
 *
 * Why our own: Debian's crt1.o is built for the 68020 (its _start uses a
 * 68020 addressing mode) and drags in glibc; the node is freestanding.
 *
 * Entered by the Linux (qemu-user) loader with
 *   (%sp) = argc, 4(%sp) = argv[0] ... NULL, then envp ... NULL.
 * We
 *  1. take argc and argv from the loader's stack,
 *  2. clear .bss and .dpram ourselves: qemu-user already zero-fills them,
 *     but a board loader that only copies the file image would not, and
 *     the C code relies on zeroed statics,
 *  3. switch to the image's own stack (__stack_top, m68k.ld), so the stack
 *     is part of the 128 KB budget that `make size` checks instead of
 *     living in memory the real node does not have,
 *  4. call main(argc, argv) and pass its result to exit_group.
 *
 * Registers: %d2/%a2 are callee-saved in the m68k ABI, so they survive
 * the .bss loop without spilling to a stack we are about to abandon.
 */
	.section .text._start,"ax",@progbits
	.globl	_start
	.type	_start,@function
	.even
_start:
	move.l	(%sp),%d2		| argc
	lea	4(%sp),%a2		| argv
	lea	__bss_start,%a0
	lea	__bss_end,%a1		| both 4-aligned by m68k.ld
	bsr.s	zero
	lea	__dpram_start,%a0	| the mailbox memory (m68k.ld): statics too
	lea	__dpram_end,%a1
	bsr.s	zero
	lea	__stack_top,%sp		| 4-aligned, grows down to __stack_bottom
	suba.l	%a6,%a6			| no caller frame: ends debugger backtraces
	move.l	%a2,-(%sp)		| main(argc, argv)
	move.l	%d2,-(%sp)
	jsr	main
	move.l	%d0,%d1			| exit status
	move.l	#247,%d0		| __NR_exit_group on m68k (not 252)
	trap	#0
3:	bra.s	3b			| not reached

| Clear the long words from %a0 up to %a1 (both 4-aligned). The stack in
| use is the loader's, which lies outside the image.
zero:	bra.s	2f
1:	clr.l	(%a0)+
2:	cmp.l	%a1,%a0
	bcs.s	1b
	rts
	.size	_start,.-_start

/* No executable stack wanted (and ld warns without this note). */
	.section .note.GNU-stack,"",@progbits
