/*
 * m68k.ld - the 68000 node image: one contiguous RAM image
 *   .text | (page padding) | .rodata | .data | .bss | stack
 * from __image_start to __image_end, which `make size` (build.mk) checks
 * against the node's 128 KB; then the mailbox memory (.dpram), which is
 * not part of it.
 *
 * Base address 0x00010000, why:
 *  - qemu-user maps each PT_LOAD segment at its linked address, so the
 *    image runs as linked with no relocation code;
 *  - it is 24-bit clean: a real 68000 drives only A1-A23, so an image
 *    linked at the toolchain default 0x80000000 would alias address 0
 *    (the vector table) on the board; this one means the same on both;
 *  - nothing is mapped at address 0, so a null-pointer access faults
 *    under qemu instead of reading the image (64 KB is also Linux's
 *    default mmap_min_addr).
 * A board port links its own script (vectors at 0, RAM where the board
 * has it); everything else here carries over.
 *
 * One PT_LOAD segment with RWX flags, why: the node has one RAM and no
 * MMU, and ld would align a separate data segment to the m68k ELF page
 * size (8 KB), a larger gap inside the 128 KB than the 4 KB alignment
 * below. build.mk passes --no-warn-rwx-segments for the same reason.
 */
OUTPUT_FORMAT("elf32-m68k")
OUTPUT_ARCH(m68k)
ENTRY(_start)

/* Bytes of stack inside the image; override with
 * -Wl,--defsym=__stack_size=N (build.mk: M68K_STACK_SIZE), placed before
 * -T: DEFINED() is evaluated where the script is read. Measured peak
 * of the node: 2026 bytes (build.mk says why 3 KB). */
__stack_size = DEFINED(__stack_size) ? __stack_size : 3072;
/* Alignment of the writable sections (see .data); -Wl,--defsym=__data_align=N. */
__data_align = DEFINED(__data_align) ? __data_align : 4096;

PHDRS
{
  image PT_LOAD FLAGS(7); /* R|W|X */
}

SECTIONS
{
  . = 0x00010000;
  __image_start = .;

  /* Padding between input sections is filled with NOPs (0x4e71) rather
   * than zeros, so the disassembly the 68000 check reads never starts an
   * instruction (0x0000 = ori.b #imm) inside the padding. */
  .text : {
    KEEP(*(.text._start)) /* entry first: the image starts with code */
    *(.text .text.*)
  } :image =0x4e71

  /* Writable data starts on a new page, why: qemu-user write-protects
   * every host page holding translated code and, on a store into such a
   * page, invalidates its translations. With .bss sharing the last code
   * page the helper test ran 60x slower (3m45s against 3.7s). The padding
   * (under __data_align bytes, `make size` prints it) is a qemu cost only:
   * a board link sets __data_align = 4 (build.mk: M68K_DATA_ALIGN), and
   * firmware/port/board/board.ld has none. Measured again for issue 17 on
   * the node image itself (the demo at 32x32 on 2x2 under qemu): 0.41 s
   * aligned, 4.4 s with __data_align = 4 (10x). So the padding stays, but
   * it is not the board's memory: under qemu-user the image is a Linux
   * process's, and `make size` checks the image without the padding
   * against the 128 KB (docs/architecture.md, "The 68000 image"), as it
   * keeps the mailbox memory (.dpram) outside it.
   * A statement rather than .data's alignment: ld drops an empty .data
   * together with its alignment. */
  . = ALIGN(__data_align);
  __data_start = .;

  /* Read-only data stays out of .text so that objdump -d, and the
   * 68000 check, decode only instructions; and it comes after the page
   * boundary, why: it is never written, so it may share a page with the
   * writable sections under qemu, and the last code page keeps its room
   * for code (the image's code is within a few hundred bytes of the next
   * 4 KB page, which would cost the arena a page). */
  .rodata : ALIGN(4) {
    *(.rodata .rodata.*)
  } :image

  .data : ALIGN(4) {
    *(.data .data.* .data.rel.ro .data.rel.ro.*)
  } :image

  /* crt0 clears [__bss_start, __bss_end) a long word at a time: both
   * ends 4-aligned. */
  .bss (NOLOAD) : ALIGN(4) {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } :image

  /* The stack: crt0 loads %sp with __stack_top; it grows down towards
   * __stack_bottom (the end of .bss, so an overflow corrupts statics
   * first: keep M68K_STACK_SIZE honest). */
  .stack (NOLOAD) : ALIGN(4) {
    __stack_bottom = .;
    . += __stack_size;
    . = ALIGN(4);
    __stack_top = .;
  } :image

  __image_end = .;

  /* The dual-ported mailbox memory, why outside the image: on the Calgary
   * board the incoming mailboxes are separate RAM shared with the
   * neighbours, not part of the node's 128 KB. The stream port puts its
   * copy of them in section ".dpram"
   * (GT_ARCH_DPRAM, gt_arch.h); `make size` reports it apart.
   * Under qemu it is simply more memory after the image; crt0 clears it
   * like .bss because C promises zeroed statics. */
  .dpram (NOLOAD) : ALIGN(4) {
    __dpram_start = .;
    *(.dpram .dpram.*)
    . = ALIGN(4);
    __dpram_end = .;
  } :image

  /* Start-up code is ours and there is no unwinder: unwind tables and
   * notes would only take RAM. */
  /DISCARD/ : {
    *(.eh_frame .eh_frame_hdr .gcc_except_table .note .note.* .comment)
  }
}
