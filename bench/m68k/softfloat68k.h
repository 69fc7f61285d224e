/*
 * softfloat68k.h - IEEE-754 single precision for a plain 68000, in C.
 *
 * Why our own: Debian's m68k libgcc is built for the 68020. Its float
 * comparisons (__ltsf2 ... via __cmpsf2) call with bsr.l and its
 * conversions (__floatsisf, __fixsfsi in fpgnulib.o) use bfextu and
 * extb.l, none of which a 68000 can execute; its _float.o is also PIC
 * (GOT references) and multiplies with a bit loop. The bench's soft-float
 * kernels therefore link these routines instead (-nostdlib: a routine
 * missing here is a link error, never a silent pull from libgcc).
 *
 * One source, two builds:
 *  - for the 68000 (default): the functions carry gcc's libcall names
 *    (__addsf3, __mulsf3, ..., and sqrtf), so gcc -msoft-float calls them;
 *  - with -DSF68K_HOST: the same code under sf68k_* names, compiled
 *    natively by bench/m68k/test_softfloat.c, which compares every result
 *    bit for bit with the host's hardware float.
 *
 * Semantics: round to nearest, ties to even, for every finite input
 * including subnormals; infinities and NaNs as IEEE says (a NaN result is
 * some quiet NaN). No exception flags. Float-to-int conversion truncates;
 * out of range it saturates (C leaves that undefined).
 */
#ifndef SOFTFLOAT68K_H
#define SOFTFLOAT68K_H

#include <stdint.h>

#ifdef SF68K_HOST
float sf68k_addsf3(float a, float b);
float sf68k_subsf3(float a, float b);
float sf68k_mulsf3(float a, float b);
float sf68k_divsf3(float a, float b);
float sf68k_negsf2(float a);
float sf68k_sqrtf(float a);
int sf68k_eqsf2(float a, float b);
int sf68k_nesf2(float a, float b);
int sf68k_ltsf2(float a, float b);
int sf68k_lesf2(float a, float b);
int sf68k_gtsf2(float a, float b);
int sf68k_gesf2(float a, float b);
int sf68k_unordsf2(float a, float b);
float sf68k_floatsisf(int32_t i);
float sf68k_floatunsisf(uint32_t u);
int32_t sf68k_fixsfsi(float a);
uint32_t sf68k_fixunssfsi(float a);
#else
float __addsf3(float a, float b);
float __subsf3(float a, float b);
float __mulsf3(float a, float b);
float __divsf3(float a, float b);
float __negsf2(float a);
float sqrtf(float a);
int __eqsf2(float a, float b);
int __nesf2(float a, float b);
int __ltsf2(float a, float b);
int __lesf2(float a, float b);
int __gtsf2(float a, float b);
int __gesf2(float a, float b);
int __unordsf2(float a, float b);
float __floatsisf(int32_t i);
float __floatunsisf(uint32_t u);
int32_t __fixsfsi(float a);
uint32_t __fixunssfsi(float a);
#endif

#endif
