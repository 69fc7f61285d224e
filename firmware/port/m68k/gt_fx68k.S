/*
 * gt_fx68k.S - the fixed-point kernels' hottest arithmetic on the 68000,
 * by hand: gt_fx_mul (32 x 32 -> 64, signed) and gt_fx_dot3 (a 3-vector
 * dot product of such products), which firmware/gt_kernel_fx.c has in C
 * as the portable reference, libgcc's __muldi3 (the low 64 bits of a
 * 64 x 64 product), which gcc calls for `*` on 64-bit values, and
 * gt_isqrt64 (the exact floor of a square root), whose portable form is
 * firmware/gt_isqrt.c's bit-by-bit one, and gt_point_at (a ray's point
 * at a distance: 16 x 16 products in place of 64-bit ones), whose C is
 * in firmware/gt_geom.c.
 *
 * Why assembly: the C forms go through __muldi3, which gcc compiles from
 * C into calls of 16 x 16 helpers and 64-bit shuffling; a ray-sphere test
 * spent 60% of its cycles there (bench/results/cycles-68000.md). Here a
 * product is one to four mulu.w on the magnitudes, a product with a zero
 * 16-bit half skipped (most operands are coordinates and Q1.14
 * components: 16 or 17 bits), and the sign put back with one 64-bit
 * negate. Results are the C operators' bit for bit:
 * tests/integration/test_m68k_helpers.sh compares them on 10^6 random
 * cases each under qemu-m68k -cpu m68000.
 *
 * ABI (gcc m68k SVR4): arguments on the stack, each 64-bit value as its
 * high long then its low long; a 64-bit result in %d0 (high) : %d1 (low);
 * %d0-%d1/%a0-%a1 are the caller's to lose, the rest are saved here.
 */

/* %d0:%d1 = %d2 * %d3, unsigned 32 x 32 -> 64. Clobbers %d2-%d5.
 * With a = A1:A0 and b = B1:B0 (16-bit halves):
 *   a b = A0 B0 + (A1 B0 + A0 B1) 2^16 + A1 B1 2^32,
 * each cross product (32 bits) added as its low half shifted up into %d1
 * and its high half into %d0 with the carry. */
	.section .text.gt_fx68k,"ax",@progbits
	.type	umul32,@function
	.even
umul32:
	move.l	%d2,%d1
	mulu.w	%d3,%d1		| A0 B0
	moveq	#0,%d0
	move.l	%d3,%d5
	swap	%d5		| B1 in the low word
	move.l	%d2,%d4
	swap	%d4		| A1 in the low word
	tst.w	%d4
	beq.s	2f		| A1 == 0: no A1 B0, no A1 B1
	tst.w	%d5
	beq.s	1f
	move.w	%d4,%d0
	mulu.w	%d5,%d0		| A1 B1, into the high long
1:	mulu.w	%d3,%d4		| A1 B0 (B0 is not needed after this)
	move.l	%d4,%d3
	swap	%d3
	clr.w	%d3		| (A1 B0) << 16, low long part
	add.l	%d3,%d1
	clr.w	%d4
	swap	%d4		| (A1 B0) >> 16
	addx.l	%d4,%d0
2:	tst.w	%d5
	beq.s	3f		| B1 == 0
	mulu.w	%d2,%d5		| A0 B1 (A0 is not needed after this)
	move.l	%d5,%d2
	swap	%d2
	clr.w	%d2
	add.l	%d2,%d1
	clr.w	%d5
	swap	%d5
	addx.l	%d5,%d0
3:	rts
	.size	umul32,.-umul32

/* %d0:%d1 = %d2 * %d3, signed 32 x 32 -> 64: the magnitudes' product,
 * negated when the signs differ. -2^31 negates to itself, which read as
 * unsigned is its magnitude 2^31. Clobbers %d2-%d5. */
	.type	smul32,@function
	.even
smul32:
	move.l	%d2,%d0
	eor.l	%d3,%d0
	move.l	%d0,-(%sp)	| the product's sign, in bit 31
	tst.l	%d2
	bpl.s	1f
	neg.l	%d2
1:	tst.l	%d3
	bpl.s	2f
	neg.l	%d3
2:	bsr.s	umul32
	tst.l	(%sp)+
	bpl.s	3f
	neg.l	%d1
	negx.l	%d0
3:	rts
	.size	smul32,.-smul32

/* int64_t gt_fx_mul(int32_t a, int32_t b) */
	.weak	gt_fx_mul	| weak: a build with GT_M68K_KERNELS=0 takes the C one
	.type	gt_fx_mul,@function
	.even
gt_fx_mul:
	movem.l	%d2-%d5,-(%sp)
	movem.l	20(%sp),%d2-%d3	| a, b
	bsr.s	smul32
	movem.l	(%sp)+,%d2-%d5
	rts
	.size	gt_fx_mul,.-gt_fx_mul

/* int64_t gt_fx_dot3(const int32_t a[3], const int32_t b[3]):
 * a0 b0 + a1 b1 + a2 b2, summed in %d6:%d7 (no overflow: the firmware's
 * operands keep every sum below 2^63, docs/fixed-point.md). */
	.weak	gt_fx_dot3
	.type	gt_fx_dot3,@function
	.even
gt_fx_dot3:
	movem.l	%d2-%d7,-(%sp)
	movem.l	28(%sp),%a0-%a1	| a, b
	move.l	(%a0)+,%d2
	move.l	(%a1)+,%d3
	bsr.s	smul32
	move.l	%d0,%d6
	move.l	%d1,%d7
	move.l	(%a0)+,%d2
	move.l	(%a1)+,%d3
	bsr.s	smul32
	add.l	%d1,%d7
	addx.l	%d0,%d6
	move.l	(%a0),%d2
	move.l	(%a1),%d3
	bsr.s	smul32
	add.l	%d7,%d1
	addx.l	%d6,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
	.size	gt_fx_dot3,.-gt_fx_dot3

/* int64_t __muldi3(int64_t a, int64_t b): the low 64 bits of a b.
 * When both operands are 32-bit values sign-extended (the firmware's
 * usual case, (int64_t)x * y), that is smul32's product. Otherwise
 *   a b mod 2^64 = al bl + (ah bl + al bh) 2^32   (mod 2^64),
 * al bl by umul32 and the two cross products to 32 bits by lo32. */
	.globl	__muldi3
	.type	__muldi3,@function
	.even
__muldi3:
	movem.l	%d2-%d5,-(%sp)	| a at 20(%sp) (high), 24 (low); b at 28, 32
	move.l	24(%sp),%d2	| al
	move.l	32(%sp),%d3	| bl
	move.l	%d2,%d0
	add.l	%d0,%d0		| X = al's sign bit
	subx.l	%d0,%d0		| 0 or -1: al sign-extended
	cmp.l	20(%sp),%d0
	bne.s	1f
	move.l	%d3,%d0
	add.l	%d0,%d0
	subx.l	%d0,%d0
	cmp.l	28(%sp),%d0
	bne.s	1f
	bsr	smul32
	bra.s	2f
1:	bsr	umul32		| al bl
	move.l	20(%sp),%d2	| ah
	move.l	32(%sp),%d3	| bl
	bsr.s	lo32
	add.l	%d2,%d0
	move.l	24(%sp),%d2	| al
	move.l	28(%sp),%d3	| bh
	bsr.s	lo32
	add.l	%d2,%d0
2:	movem.l	(%sp)+,%d2-%d5
	rts
	.size	__muldi3,.-__muldi3

/* %d2 = %d2 * %d3 mod 2^32 (x0 y0 + (x1 y0 + x0 y1) 2^16: only the cross
 * products' low halves survive the shift). Clobbers %d4-%d5. */
	.type	lo32,@function
	.even
lo32:
	move.l	%d2,%d4
	swap	%d4
	mulu.w	%d3,%d4		| x1 y0
	move.l	%d3,%d5
	swap	%d5
	mulu.w	%d2,%d5		| x0 y1
	add.w	%d5,%d4
	swap	%d4
	clr.w	%d4
	mulu.w	%d3,%d2		| x0 y0
	add.l	%d4,%d2
	rts
	.size	lo32,.-lo32

/* int gt_sphere_disc(const gt_ray *r, const gt_surface *s, int32_t out[2],
 *                    int64_t *disc):
 * the ray-sphere test's set-up (firmware/gt_geom.c's gt_hit_sphere has it
 * in C): with oc = origin - centre, out[0] = bd = oc.d, out[1] = a = |d|^2,
 * cc = |oc|^2 - r^2 and *disc = bd^2 - a cc; returns 0, a miss, when the
 * origin is outside and moving away (cc > 0, bd > 0) or disc < 0 (then
 * *disc is not written). Every operand is 16 bits: |oc_a| < 2^16, d
 * Q1.14, r < 2^16, so bd and a are sums of mulu.w/muls.w products exact
 * in 32 bits (|bd| <= |oc| |d| < 2^31), |oc|^2 a 64-bit sum of mulu.w
 * squares, and bd^2 and a |cc| (< 3 2^60) umul32 products. gt_ray:
 * origin at 8, dir at 14; gt_surface: center at 10, radius at 16 (checked
 * in gt_geom.c). tests/integration/test_m68k_helpers.sh compares it with
 * the C on 10^6 random rays and spheres. */
	.globl	gt_sphere_disc
	.type	gt_sphere_disc,@function
	.even
gt_sphere_disc:
	movem.l	%d2-%d7,-(%sp)	| r at 28(%sp), s at 32, out at 36, disc at 40
	move.w	#3,-(%sp)	| the axes left (r now at 30)
	move.l	30(%sp),%a0
	addq.l	#8,%a0		| r->origin; r->dir 6 bytes on
	move.l	34(%sp),%a1
	lea	10(%a1),%a1	| s->center; s->radius 6 bytes on
	moveq	#0,%d2		| bd
	moveq	#0,%d3		| a
	moveq	#0,%d4		| |oc|^2: %d4:%d5
	moveq	#0,%d5
1:	moveq	#0,%d0
	move.w	(%a0)+,%d0
	moveq	#0,%d1
	move.w	(%a1)+,%d1
	sub.l	%d1,%d0		| oc
	move.w	4(%a0),%d1	| d
	move.w	%d1,%d6
	muls.w	%d6,%d6
	add.l	%d6,%d3		| a += d^2
	move.l	%d0,%d6
	bpl.s	2f
	neg.l	%d6		| |oc|
2:	move.w	%d6,%d7
	mulu.w	%d7,%d7
	add.l	%d7,%d5
	moveq	#0,%d7
	addx.l	%d7,%d4		| |oc|^2 += oc^2
	move.w	%d1,%d7
	bpl.s	3f
	neg.w	%d7		| |d|
3:	mulu.w	%d6,%d7		| |oc| |d|
	swap	%d0		| oc's sign into bit 15
	eor.w	%d1,%d0
	bpl.s	4f
	neg.l	%d7
4:	add.l	%d7,%d2		| bd += oc d
	subq.w	#1,(%sp)
	bne.s	1b
	addq.l	#2,%sp
	moveq	#0,%d6
	move.w	(%a1),%d6	| s->radius
	mulu.w	%d6,%d6
	sub.l	%d6,%d5
	moveq	#0,%d6
	subx.l	%d6,%d4		| cc = |oc|^2 - r^2
	move.l	36(%sp),%a0
	move.l	%d2,(%a0)+
	move.l	%d3,(%a0)
	tst.l	%d2
	ble.s	5f
	tst.l	%d4
	bmi.s	5f
	bne.w	9f		| cc > 0 and bd > 0: moving away
	tst.l	%d5
	bne.w	9f
5:	tst.l	%d4
	bmi.s	13f		| cc < 0: the origin inside, a root for sure
	move.l	%d5,%d0		| Berlin's 16 bits first: with Bh = |bd| / 2^16
	moveq	#18,%d1		| + 1, a_l = a / 2^14 and c_l = cc / 2^18 (all
	lsr.l	%d1,%d0		| floors, each below 2^16), bd^2 < Bh^2 2^32 and
	move.l	%d4,%d1		| a cc >= a_l c_l 2^32; so Bh^2 <= a_l c_l (two
	moveq	#14,%d6		| mulu.w) is a miss, without the two umul32:
	lsl.l	%d6,%d1		| most misses, all but the rays that pass
	or.l	%d1,%d0		| within a sliver of the sphere
	move.l	%d3,%d1
	lsr.l	%d6,%d1
	mulu.w	%d1,%d0		| a_l c_l
	move.l	%d2,%d1
	bpl.s	14f
	neg.l	%d1
14:	swap	%d1
	addq.w	#1,%d1
	mulu.w	%d1,%d1		| Bh^2
	cmp.l	%d0,%d1
	bls.s	9f
13:	move.l	%d3,%a0		| a
	move.l	%d4,%a1		| cc's high long
	move.l	%d5,-(%sp)	| and its low
	move.l	%d2,%d3
	bpl.s	6f
	neg.l	%d3
6:	move.l	%d3,%d2
	bsr	umul32		| bd^2
	move.l	%d0,%d6
	move.l	%d1,%d7
	move.l	%a1,%d4
	move.l	(%sp)+,%d5
	move.l	%d4,-(%sp)	| cc's sign, kept
	bpl.s	7f
	neg.l	%d5
	negx.l	%d4		| |cc|, its high long at most 2
7:	move.l	%d5,%d2
	move.l	%a0,%d3
	move.l	%d4,%a1
	bsr	umul32		| a |cc|'s low long
	move.l	%a1,%d4
	beq.s	8f
	move.l	%a0,%d2
10:	add.l	%d2,%d0		| + a 2^32 per unit of the high long
	subq.l	#1,%d4
	bne.s	10b
8:	tst.l	(%sp)+
	bmi.s	11f
	sub.l	%d1,%d7
	subx.l	%d0,%d6		| bd^2 - a cc
	bra.s	12f
11:	add.l	%d1,%d7
	addx.l	%d0,%d6		| bd^2 + a |cc|
12:	tst.l	%d6
	bmi.s	9f		| disc < 0
	move.l	40(%sp),%a0
	move.l	%d6,(%a0)+
	move.l	%d7,(%a0)
	moveq	#1,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
9:	moveq	#0,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
	.size	gt_sphere_disc,.-gt_sphere_disc

/* uint32_t gt_isqrt64(uint64_t x): floor(sqrt(x)), exactly.
 *
 * The bit-by-bit root makes 32 steps of 64-bit shifts and compares,
 * about 4,500 cycles; this is Zimmermann's "Karatsuba square root"
 * (P. Zimmermann, INRIA RR-3805, 1999), which needs only what the 68000
 * has, divu.w and mulu.w. From the root s' and the remainder r' of the
 * high half of a = a_hi beta^2 + a1 beta + a0, normalised (a_hi >=
 * beta^2 / 4):
 *     (q, u) = divmod(r' beta + a1, 2 s'),   s = s' beta + q,
 *     r = u beta + a0 - q^2,   if r < 0: r += 2 s - 1, s -= 1,
 * gives s = floor(sqrt(a)) and r = a - s^2 (one correction at most).
 * x is shifted left an even number of places, 2m, until its high long
 * is at least 2^30 (floor(sqrt(x 4^m)) >> m == floor(sqrt(x))); the root
 * of its top byte comes from a table, and three steps (beta = 2^4, 2^8,
 * 2^16) double it to 8, 16 and 32 bits: three divu.w, four mulu.w.
 * In the last step r' 2^16 + a1 needs 33 bits, so its half is divided
 * by s' (the same quotient); that quotient is at most 2^16, which
 * divu.w cannot give and is taken apart, and only the sign of r is
 * needed. tests/integration/test_m68k_helpers.sh checks it on 10^6
 * random values, squares and their neighbours.
 *
 * uint16_t gt_isqrt32(uint32_t x) is the same routine on x as the high
 * long, stopped after the second step (its root is then that long's):
 * one divu.w fewer and no 64-bit normalisation. */
	.weak	gt_isqrt64
	.type	gt_isqrt64,@function
	.weak	gt_isqrt32
	.type	gt_isqrt32,@function
	.even
gt_isqrt32:
	movem.l	%d2-%d7,-(%sp)
	move.l	28(%sp),%d0	| x as the high long of a 64-bit value
	beq	9f
	moveq	#0,%d1
	moveq	#0,%d2
	movea.w	#1,%a1		| stop after the second step
	bra.s	1f
gt_isqrt64:
	movem.l	%d2-%d7,-(%sp)
	movem.l	28(%sp),%d0-%d1	| x: high long, low long
	moveq	#0,%d2		| the root's shift right at the end
	suba.l	%a1,%a1
	tst.l	%d0
	bne.s	1f
	tst.l	%d1
	beq	9f		| x == 0
	move.l	%d1,%d0
	moveq	#0,%d1
	moveq	#16,%d2
1:	cmp.l	#0x10000,%d0	| normalise: shift x left 16, 8, 4, 2 places
	bcc.s	2f
	swap	%d0
	swap	%d1
	move.w	%d1,%d0
	clr.w	%d1
	addq.w	#8,%d2
2:	cmp.l	#0x1000000,%d0
	bcc.s	3f
	lsl.l	#8,%d0
	rol.l	#8,%d1
	move.b	%d1,%d0
	clr.b	%d1
	addq.w	#4,%d2
3:	cmp.l	#0x10000000,%d0
	bcc.s	4f
	lsl.l	#4,%d0
	rol.l	#4,%d1
	moveq	#15,%d5
	and.l	%d1,%d5
	or.l	%d5,%d0
	and.w	#0xfff0,%d1
	addq.w	#2,%d2
4:	cmp.l	#0x40000000,%d0
	bcc.s	5f
	add.l	%d1,%d1
	addx.l	%d0,%d0
	add.l	%d1,%d1
	addx.l	%d0,%d0
	addq.w	#1,%d2
5:	move.l	%d0,%d5		| hi = %d0 in [2^30, 2^32), lo = %d1
	clr.w	%d5
	swap	%d5		| hi >> 16
	move.w	%d5,%d7		| kept for the first step's digits
	lsr.w	#8,%d5		| the top byte t, 64..255
	lea	root_of_top_byte,%a0
	moveq	#0,%d3
	move.b	-64(%a0,%d5.w),%d3	| s = floor(sqrt(t))
	move.w	%d3,%d4
	mulu.w	%d4,%d4
	neg.l	%d4
	add.l	%d5,%d4		| r = t - s^2 <= 30
	| beta = 2^4: a1 = bits 23..20 of hi, a0 = bits 19..16
	lsl.w	#4,%d4
	move.w	%d7,%d5
	lsr.w	#4,%d5
	and.w	#15,%d5
	or.w	%d5,%d4		| r 2^4 + a1 < 2^9
	move.w	%d3,%d5
	add.w	%d5,%d5
	divu.w	%d5,%d4		| u : q
	move.w	%d4,%d5		| q <= 16
	lsl.w	#4,%d3
	add.w	%d5,%d3		| s = s' 2^4 + q
	clr.w	%d4
	swap	%d4
	lsl.w	#4,%d4
	and.w	#15,%d7
	or.w	%d7,%d4		| u 2^4 + a0
	mulu.w	%d5,%d5		| q^2
	cmp.w	%d5,%d4
	bcc.s	6f
	add.w	%d3,%d4		| r < 0: r += 2 s - 1, s -= 1
	add.w	%d3,%d4
	subq.w	#1,%d4
	subq.w	#1,%d3
6:	sub.w	%d5,%d4		| r <= 2 s <= 510, s < 2^8
	| beta = 2^8: a1 = bits 15..8 of hi, a0 = bits 7..0 (longs from here:
	| s' 2^8 + q reaches 2^16 before a correction)
	lsl.l	#8,%d4
	move.w	%d0,%d5
	lsr.w	#8,%d5
	or.w	%d5,%d4		| r 2^8 + a1 < 2^17
	move.w	%d3,%d5
	add.w	%d5,%d5
	divu.w	%d5,%d4		| u : q
	moveq	#0,%d5
	move.w	%d4,%d5		| q <= 256
	lsl.l	#8,%d3
	add.l	%d5,%d3		| s = s' 2^8 + q
	clr.w	%d4
	swap	%d4
	lsl.l	#8,%d4
	move.b	%d0,%d4		| u 2^8 + a0
	mulu.w	%d5,%d5
	cmp.l	%d5,%d4
	bcc.s	7f
	add.l	%d3,%d4
	add.l	%d3,%d4
	subq.l	#1,%d4
	subq.l	#1,%d3
7:	sub.l	%d5,%d4		| r <= 2 s < 2^17, s in [2^15, 2^16)
	move.l	%a1,%d6
	bne.s	14f		| gt_isqrt32: s is the high long's root
	| beta = 2^16: a1 = lo >> 16, a0 = lo & 0xffff
	move.l	%d1,%d5
	swap	%d5		| a1 in the low word, a0 in the high
	moveq	#0,%d6
	move.w	%d5,%d6
	lsr.l	#1,%d6		| a1 >> 1
	moveq	#15,%d7
	lsl.l	%d7,%d4
	or.l	%d6,%d4		| (r 2^16 + a1) >> 1, below 2^32
	move.l	%d3,%d7
	swap	%d7		| s' 2^16
	cmp.l	%d7,%d4
	bcs.s	8f
	sub.l	%d7,%d4		| the quotient is 2^16: remainder below s'
	move.l	#0x10000,%d6
	bra.s	10f
8:	divu.w	%d3,%d4
	moveq	#0,%d6
	move.w	%d4,%d6		| q
	clr.w	%d4
	swap	%d4		| the half's remainder
10:	add.l	%d4,%d4
	btst	#0,%d5
	beq.s	11f
	addq.l	#1,%d4		| u = 2 remainder + (a1 & 1)
11:	add.l	%d6,%d7		| s = s' 2^16 + q (2^32, wrapped to 0, only to be corrected)
	cmp.l	#0x10000,%d4
	bcc.s	13f		| u >= 2^16: u 2^16 + a0 >= 2^32 >= q^2, r >= 0
	cmp.l	#0x10000,%d6
	beq.s	12f		| q^2 = 2^32 > u 2^16 + a0
	swap	%d4
	swap	%d5
	move.w	%d5,%d4		| u 2^16 + a0
	mulu.w	%d6,%d6
	cmp.l	%d6,%d4
	bcc.s	13f
12:	subq.l	#1,%d7		| r < 0
13:	lsr.l	%d2,%d7
	move.l	%d7,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
14:	move.l	%d3,%d7
	bra.s	13b
9:	moveq	#0,%d0
	movem.l	(%sp)+,%d2-%d7
	rts
	.size	gt_isqrt64,.-gt_isqrt64
	.size	gt_isqrt32,.-gt_isqrt32

/* void gt_point_at(const gt_ray *r, gt_tval t, gt_pos p[3]):
 * p[a] = origin[a] + floor(t dir[a] / 2^14) (firmware/gt_geom.c's C
 * computes it in 64 bits). With t = th 2^16 + tl (th = t >> 16, signed;
 * tl its low 16 bits, unsigned) and th d 2^16 a multiple of 2^14,
 *     floor(t d / 2^14) = 4 th d + floor(tl d / 2^14),
 * one muls.w and one mulu.w per axis, exact (modulo 2^32, as the C's
 * conversion to gt_pos) for every t. floor of a negative tl d: the
 * magnitude rounded up and negated. gt_ray: origin at 8, dir at 14
 * (checked in gt_geom.c). */
	.section .text.gt_point_at,"ax",@progbits
	.weak	gt_point_at
	.type	gt_point_at,@function
	.even
gt_point_at:
	movem.l	%d2-%d4,-(%sp)	| r at 16(%sp), t at 20, p at 24
	move.l	16(%sp),%a0
	move.l	24(%sp),%a1
	move.l	20(%sp),%d2	| tl in the low word
	move.l	%d2,%d3
	swap	%d3		| th in the low word
	addq.l	#8,%a0		| r->origin; r->dir 6 bytes on
	moveq	#2,%d4
1:	move.w	6(%a0),%d0	| d
	move.w	%d3,%d1
	muls.w	%d0,%d1
	asl.l	#2,%d1		| 4 th d
	tst.w	%d0
	bpl.s	2f
	neg.w	%d0
	mulu.w	%d2,%d0		| tl |d|
	add.l	#16383,%d0
	lsr.l	#8,%d0
	lsr.l	#6,%d0
	sub.l	%d0,%d1
	bra.s	3f
2:	mulu.w	%d2,%d0		| tl d
	lsr.l	#8,%d0
	lsr.l	#6,%d0
	add.l	%d0,%d1
3:	moveq	#0,%d0
	move.w	(%a0)+,%d0	| origin[a]
	add.l	%d0,%d1
	move.l	%d1,(%a1)+
	dbra	%d4,1b
	movem.l	(%sp)+,%d2-%d4
	rts
	.size	gt_point_at,.-gt_point_at

/* int gt_fx_unit(int64_t v[3], gt_dirc out[3]): a Q1.14 unit direction
 * of v, firmware/gt_kernel_fx.c's C form bit for bit (its comments and
 * docs/fixed-point.md 6.1 give the arithmetic): the magnitudes' top bit
 * t; each magnitude rounded to w in 16 bits (floor(m / 2^(t-16)) + 1,
 * halved, at most 2^16 - 1; shifted up when t < 15); S = sum of floor(w^2
 * / 4); L = gt_isqrt32(S) rounded to nearest; each component (w 2^13 +
 * L/2) / L by one divu.w. The C spends half its time on the 64-bit
 * magnitudes; here each is a neg/negx and a shift pair. w waits in out[]
 * until the divisions overwrite it. tests/integration/test_m68k_helpers.sh
 * compares it with the C on 10^6 random vectors. */
	.section .text.gt_fx_unit,"ax",@progbits
	.globl	gt_fx_unit
	.type	gt_fx_unit,@function
	.even
gt_fx_unit:
	movem.l	%d2-%d7/%a2,-(%sp)
	move.l	32(%sp),%a0	| v
	moveq	#0,%d0		| the magnitudes ORed: high long
	moveq	#0,%d1		| and low long
	moveq	#2,%d4
1:	move.l	(%a0)+,%d2
	move.l	(%a0)+,%d3
	tst.l	%d2
	bpl.s	2f
	neg.l	%d3
	negx.l	%d2
2:	or.l	%d2,%d0
	or.l	%d3,%d1
	dbra	%d4,1b
	moveq	#63,%d5		| t: the top bit's place
	tst.l	%d0
	bne.s	3f
	moveq	#31,%d5
	move.l	%d1,%d0
	beq	9f		| v is 0
3:	cmp.l	#0x10000,%d0	| find it: 16, 8, then one bit at a time
	bcc.s	4f
	swap	%d0
	sub.w	#16,%d5
4:	cmp.l	#0x1000000,%d0
	bcc.s	5f
	lsl.l	#8,%d0
	subq.w	#8,%d5
5:	tst.l	%d0
	bmi.s	6f
	subq.w	#1,%d5
	add.l	%d0,%d0
	bra.s	5b
6:	sub.w	#15,%d5		| sh = t - 15
	move.l	32(%sp),%a0
	move.l	36(%sp),%a1	| out, holding w for now
	suba.l	%a2,%a2		| S
	moveq	#2,%d4
7:	move.l	(%a0)+,%d2
	move.l	(%a0)+,%d3
	tst.l	%d2
	bpl.s	8f
	neg.l	%d3
	negx.l	%d2
8:	move.w	%d5,%d0
	bgt.s	10f
	neg.w	%d0		| sh <= 0: w = m << -sh (m < 2^16)
	lsl.l	%d0,%d3
	bra.s	12f
10:	subq.w	#1,%d0		| k = sh - 1 in 0..47: the low long of m >> k
	cmp.w	#32,%d0
	bcs.s	11f
	sub.w	#32,%d0
	lsr.l	%d0,%d2
	move.l	%d2,%d3
	bra.s	13f
11:	lsr.l	%d0,%d3
	moveq	#32,%d1
	sub.w	%d0,%d1		| 32 - k: a shift by 32 clears the long
	lsl.l	%d1,%d2
	or.l	%d2,%d3
13:	addq.l	#1,%d3
	lsr.l	#1,%d3		| rounded, at most 2^16
	btst	#16,%d3
	beq.s	12f
	moveq	#-1,%d3		| 2^16 - 1 (the low word is what counts)
12:	move.w	%d3,(%a1)+
	mulu.w	%d3,%d3
	lsr.l	#2,%d3
	adda.l	%d3,%a2		| S += floor(w^2 / 4)
	dbra	%d4,7b
	move.l	%a2,-(%sp)
	jsr	gt_isqrt32	| keeps %d2-%d7 and %a2
	addq.l	#4,%sp
	move.l	%d0,%d5		| L (below 2^16)
	move.w	%d5,%d1
	mulu.w	%d1,%d1
	add.l	%d5,%d1
	cmp.l	%a2,%d1
	bcc.s	14f
	addq.w	#1,%d5		| L^2 + L < S: round up
14:	moveq	#0,%d6
	move.w	%d5,%d6
	lsr.w	#1,%d6		| L / 2
	move.l	32(%sp),%a0
	move.l	36(%sp),%a1
	moveq	#2,%d4
15:	moveq	#0,%d3
	move.w	(%a1),%d3
	moveq	#13,%d1
	lsl.l	%d1,%d3
	add.l	%d6,%d3
	divu.w	%d5,%d3		| (w 2^13 + L/2) / L < 2^16
	cmp.w	#16384,%d3
	bls.s	16f
	move.w	#16384,%d3
16:	tst.l	(%a0)
	bpl.s	17f
	neg.w	%d3
17:	move.w	%d3,(%a1)+
	addq.l	#8,%a0
	dbra	%d4,15b
	moveq	#1,%d0
	movem.l	(%sp)+,%d2-%d7/%a2
	rts
9:	moveq	#0,%d0
	movem.l	(%sp)+,%d2-%d7/%a2
	rts
	.size	gt_fx_unit,.-gt_fx_unit

/* uint64_t gt_udiv64_16(uint64_t n, uint32_t d): floor(n / d) for a
 * divisor of 1 to 65535 (firmware/gt_kernel_fx.h's k_udiv64_u16: the
 * crossing times, a distance times 2^14 over a direction's component):
 * long division in 16-bit digits, one divu.w each (every partial
 * remainder is below d, so no digit overflows), two when n < 2^32; where
 * __udivdi3's general entry costs as much again in its sign and size
 * tests. d = 0 traps, as a hardware divide would. Checked against the C
 * on 10^6 random cases by tests/integration/test_m68k_helpers.sh. */
	.section .text.gt_udiv64_16,"ax",@progbits
	.globl	gt_udiv64_16
	.type	gt_udiv64_16,@function
	.even
gt_udiv64_16:
	moveq	#0,%d0
	move.l	%d0,%a0		| the quotient's high long
	tst.l	4(%sp)
	beq.s	1f
	move.w	4(%sp),%d0	| 0 : n3
	divu.w	14(%sp),%d0	| r : q3
	move.w	%d0,%d1
	swap	%d1
	move.w	6(%sp),%d0	| r : n2
	divu.w	14(%sp),%d0
	move.w	%d0,%d1		| q3 : q2
	move.l	%d1,%a0
1:	move.w	8(%sp),%d0	| r : n1
	divu.w	14(%sp),%d0
	move.w	%d0,%d1
	swap	%d1
	move.w	10(%sp),%d0	| r : n0
	divu.w	14(%sp),%d0
	move.w	%d0,%d1		| q1 : q0
	move.l	%a0,%d0
	rts
	.size	gt_udiv64_16,.-gt_udiv64_16

/* int64_t gt_sphere_root(int64_t x, uint32_t a): trunc(x 2^14 / a), the
 * sphere's root in array units (firmware/gt_kernel_fx.h's k_root; the C
 * form is that expression). a = |d|^2 is 2^28 + e with |e| < 2^16 for
 * every direction gt_fx_unit makes (|d|/2^14 = 1 +- 8.34e-5), and then
 * |x| < 2^32 (docs/fixed-point.md 6.3). Then q = |x| / 2^14 less q e / 2^28 (one mulu.w) is within 3 of
 * floor(|x| 2^14 / a), and the remainder |x| 2^14 - q a, within 4a of 0,
 * is exact in 32 bits taken modulo 2^32 (lo32's three mulu.w): it brings q to
 * the quotient. Any other a (a packet's direction is not trusted to be
 * a unit one) goes to __udivdi3, as about 2,000 cycles of __divdi3 did for
 * every root. tests/integration/test_m68k_helpers.sh compares it with the
 * C on 10^6 random cases. */
	.section .text.gt_sphere_root,"ax",@progbits
	.globl	gt_sphere_root
	.type	gt_sphere_root,@function
	.even
gt_sphere_root:
	movem.l	%d2-%d6,-(%sp)
	movem.l	24(%sp),%d0-%d1	| x
	tst.l	%d0
	bpl.s	1f
	neg.l	%d1
	negx.l	%d0		| |x|
1:	move.l	32(%sp),%d3	| a
	move.l	%d3,%d4
	sub.l	#0x10000000,%d4	| e
	move.l	%d4,%d6
	bpl.s	2f
	neg.l	%d6
2:	swap	%d6
	move.l	%d0,%d2
	or.w	%d6,%d2
	bne.s	8f		| |e| >= 2^16 or |x| >= 2^32 (never for such an e)
	swap	%d6		| |e|
	moveq	#14,%d2
	move.l	%d1,%d5
	lsr.l	%d2,%d5		| q = |x| >> 14
	lsl.l	%d2,%d1		| the low long of |x| 2^14
	move.l	%d5,%d0
	lsr.l	#4,%d0
	mulu.w	%d6,%d0
	moveq	#24,%d2
	lsr.l	%d2,%d0		| q |e| / 2^28, to within 1
	tst.l	%d4
	bmi.s	3f
	neg.l	%d0
3:	add.l	%d0,%d5		| q within 3 of the quotient
	move.l	%d5,%d6
	move.l	%d5,%d2
	jsr	lo32		| q a mod 2^32
	sub.l	%d2,%d1		| the remainder
4:	tst.l	%d1
	bpl.s	5f
	subq.l	#1,%d6
	add.l	%d3,%d1
	bra.s	4b
5:	cmp.l	%d3,%d1
	blt.s	6f
	addq.l	#1,%d6
	sub.l	%d3,%d1
	bra.s	5b
6:	moveq	#0,%d0
	move.l	%d6,%d1
7:	tst.l	24(%sp)		| x's sign on the quotient of |x|
	bpl.s	9f
	neg.l	%d1
	negx.l	%d0
9:	movem.l	(%sp)+,%d2-%d6
	rts
8:	move.l	%d1,%d2		| |x| 2^14 / a by __udivdi3
	moveq	#18,%d4
	lsr.l	%d4,%d2
	moveq	#14,%d4
	lsl.l	%d4,%d0
	or.l	%d2,%d0
	lsl.l	%d4,%d1
	move.l	%d3,-(%sp)	| a as a 64-bit value
	clr.l	-(%sp)
	move.l	%d1,-(%sp)
	move.l	%d0,-(%sp)
	jsr	__udivdi3
	lea	16(%sp),%sp
	bra.s	7b
	.size	gt_sphere_root,.-gt_sphere_root

/* floor(sqrt(t)) for the normalised top byte t = 64..255 */
	.section .rodata.gt_fx68k,"a",@progbits
root_of_top_byte:
	.byte	8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8
	.byte	9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9
	.byte	10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10,10
	.byte	11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11,11
	.byte	12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12,12
	.byte	13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13,13
	.byte	14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14,14
	.byte	15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15,15
	.size	root_of_top_byte,192

/* No executable stack wanted (and ld warns without this note). */
	.section .note.GNU-stack,"",@progbits
