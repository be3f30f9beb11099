/* SPDX-License-Identifier: BSD-3-Clause */
/* SPDX-FileCopyrightText: 2026 The sarrt authors */
/* h743.ld: Cortex-M7 firmware laid out like an STM32H743 (2 MiB flash, the
 * four data RAM blocks with their real sizes), placed inside the RAM of QEMU
 * mps2-an500 (docs/targets.md: 4 MiB at 0x00000000, 4 MiB at 0x20000000 with
 * a mirror at 0x20400000) so that the images run there and an overflow of
 * any one block is a link error, as it would be on the part.
 *
 *   block     H743 address   here         size      holds
 *   FLASH     0x08000000     0x00000000   1920 KiB  vectors, code, constants, the packs
 *   JOURNAL   0x081E0000     0x001E0000    128 KiB  the last flash sector: .journal (M7 node journal)
 *   DTCM      0x20000000     0x20000000    128 KiB  the stack (lowest, so an overflow leaves the block),
 *                                                   .data, .bss, .dtcm_bss
 *   AXI SRAM  0x24000000     0x20100000    512 KiB  .axi_bss
 *   SRAM1-3   0x30000000     0x20200000    288 KiB  .sram123_bss
 *   SRAM4     0x38000000     0x20300000     64 KiB  .sram4_bss
 *
 * The RAM blocks sit 1 MiB apart below QEMU's mirror, so no two blocks are
 * adjacent and nothing can run from one into the next. SRAM1, SRAM2 and
 * SRAM3 are one region: on the H743 they are contiguous (0x30000000,
 * 0x30020000, 0x30040000) on the same D2 bus matrix, so one object may span
 * them, as ST's own H743 scripts do (one 288 KiB RAM_D2). ITCM and the
 * backup SRAM are not used. Every RAM section is NOLOAD and listed in the
 * zero table, which startup.cpp clears before main (C++ zero-initialization
 * of the static pieces). No heap: malloc & co. are link traps
 * (firmware.cmake). tools/footprint reads the __block_* symbols below and
 * the sections of the linked ELF for the block table in targets/README.md. */
ENTRY(Reset_Handler)

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 0x3000;  /* 12 KiB; tools/footprint checks the measured depth */

MEMORY
{
  FLASH   (rx)  : ORIGIN = 0x00000000, LENGTH = 2M - 128K
  JOURNAL (r)   : ORIGIN = 0x001E0000, LENGTH = 128K
  DTCM    (rw)  : ORIGIN = 0x20000000, LENGTH = 128K
  AXI     (rw)  : ORIGIN = 0x20100000, LENGTH = 512K
  SRAM123 (rw)  : ORIGIN = 0x20200000, LENGTH = 288K
  SRAM4   (rw)  : ORIGIN = 0x20300000, LENGTH = 64K
}

/* Block bounds for tools/footprint (read from the ELF, not retyped). */
__block_FLASH_start = ORIGIN(FLASH);     __block_FLASH_end = ORIGIN(FLASH) + LENGTH(FLASH);
__block_JOURNAL_start = ORIGIN(JOURNAL); __block_JOURNAL_end = ORIGIN(JOURNAL) + LENGTH(JOURNAL);
__block_DTCM_start = ORIGIN(DTCM);       __block_DTCM_end = ORIGIN(DTCM) + LENGTH(DTCM);
__block_AXI_start = ORIGIN(AXI);         __block_AXI_end = ORIGIN(AXI) + LENGTH(AXI);
__block_SRAM123_start = ORIGIN(SRAM123); __block_SRAM123_end = ORIGIN(SRAM123) + LENGTH(SRAM123);
__block_SRAM4_start = ORIGIN(SRAM4);     __block_SRAM4_end = ORIGIN(SRAM4) + LENGTH(SRAM4);

/* Program headers: only flash contents and the .data image are loaded.
 * The NOLOAD sections are in no segment (:NONE), so no loader (QEMU's ELF
 * loader zero-fills a segment's memory size beyond its file size) writes
 * RAM or the journal sector: clearing RAM is startup.cpp's job alone
 * (CTest m7_zero_blocks checks it on RAM filled with garbage). */
PHDRS
{
  flash PT_LOAD;
  data PT_LOAD;
}

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH :flash

  .text :
  {
    *(.text .text.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init)) KEEP(*(.fini))
  } > FLASH

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.*)
    . = ALIGN(8);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* (start, end) word pairs that startup.cpp zeroes (CMSIS's __zero_table
   * convention). */
  .zero_table : ALIGN(4)
  {
    __zero_table_start = .;
    LONG(__bss_start)         LONG(__bss_end)
    LONG(__dtcm_bss_start)    LONG(__dtcm_bss_end)
    LONG(__axi_bss_start)     LONG(__axi_bss_end)
    LONG(__sram123_bss_start) LONG(__sram123_bss_end)
    LONG(__sram4_bss_start)   LONG(__sram4_bss_end)
    __zero_table_end = .;
  } > FLASH

  /* DTCM: the stack first (full-descending: on the part an overflow runs
   * below 0x20000000 into reserved space and faults instead of corrupting
   * data), then .data, .bss, .dtcm_bss. */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . = . + STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > DTCM :NONE

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > DTCM AT > FLASH :data
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > DTCM :NONE

  .dtcm_bss (NOLOAD) : ALIGN(8)
  {
    __dtcm_bss_start = .;
    *(.dtcm_bss .dtcm_bss.*)
    . = ALIGN(8);
    __dtcm_bss_end = .;
  } > DTCM :NONE

  .axi_bss (NOLOAD) : ALIGN(8)
  {
    __axi_bss_start = .;
    *(.axi_bss .axi_bss.*)
    . = ALIGN(8);
    __axi_bss_end = .;
  } > AXI :NONE

  .sram123_bss (NOLOAD) : ALIGN(8)
  {
    __sram123_bss_start = .;
    *(.sram123_bss .sram123_bss.*)
    . = ALIGN(8);
    __sram123_bss_end = .;
  } > SRAM123 :NONE

  .sram4_bss (NOLOAD) : ALIGN(8)
  {
    __sram4_bss_start = .;
    *(.sram4_bss .sram4_bss.*)
    . = ALIGN(8);
    __sram4_bss_end = .;
  } > SRAM4 :NONE

  /* The M7 node's journal (targets/cortex-m7/flash_journal.*): the whole
   * last 128 KiB sector of the 2 MiB flash, never loaded, never zeroed. */
  .journal (NOLOAD) : ALIGN(4)
  {
    __journal_start = .;
    KEEP(*(.journal .journal.*))
    . = __journal_start + LENGTH(JOURNAL);
    __journal_end = .;
  } > JOURNAL :NONE

  /DISCARD/ : { *(.note.GNU-stack) *(.comment) }
}

ASSERT(__stack_limit == ORIGIN(DTCM), "h743.ld: the stack must be at the start of DTCM")
ASSERT(__journal_start == 0x001E0000 && __journal_end == 0x00200000, "h743.ld: .journal must be the last 128 KiB sector of the 2 MiB flash")
