/*
 * board.ld - the node image of the board port (gt_board.h): the layout of
 * firmware/port/m68k/m68k.ld (text | rodata | data | bss | stack, then the
 * dual-ported memory .dpram outside the 128 KB), linked where the board's
 * RAM is: __image_base (-Wl,--defsym=__image_base=ADDR, before -T).
 *
 * Why a base per image: the cycle-exact array (bench/m68k/musashi_array.py)
 * runs all nodes in one Musashi address space, each node's image in its own
 * 256 KB window, as a backplane of boards would map them. No page padding
 * (there is no qemu here): the writable sections follow at 4-byte
 * alignment, as on a board.
 */
OUTPUT_FORMAT("elf32-m68k")
OUTPUT_ARCH(m68k)
ENTRY(_start)

__image_base = DEFINED(__image_base) ? __image_base : 0x00010000;
__stack_size = DEFINED(__stack_size) ? __stack_size : 4096;

PHDRS
{
  image PT_LOAD FLAGS(7); /* R|W|X: one RAM, no MMU */
}

SECTIONS
{
  . = __image_base;
  __image_start = .;
  .text : {
    KEEP(*(.text._start))
    *(.text .text.*)
  } :image =0x4e71
  .rodata : ALIGN(4) {
    *(.rodata .rodata.*)
  } :image
  . = ALIGN(4);
  __data_start = .;
  .data : ALIGN(4) {
    *(.data .data.* .data.rel.ro .data.rel.ro.*)
  } :image
  .bss (NOLOAD) : ALIGN(4) {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } :image
  .stack (NOLOAD) : ALIGN(4) {
    __stack_bottom = .;
    . += __stack_size;
    . = ALIGN(4);
    __stack_top = .;
  } :image
  __image_end = .;
  .dpram (NOLOAD) : ALIGN(4) {
    __dpram_start = .;
    *(.dpram .dpram.*)
    . = ALIGN(4);
    __dpram_end = .;
  } :image
  /DISCARD/ : {
    *(.eh_frame .eh_frame_hdr .gcc_except_table .note .note.* .comment)
  }
}
