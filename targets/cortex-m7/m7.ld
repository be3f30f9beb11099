/* SPDX-License-Identifier: BSD-3-Clause */
/* SPDX-FileCopyrightText: 2026 The sarrt authors */
/* Linker script (flat layout, SARRT_M7_LAYOUT=flat; the default is h743.ld):
 * Cortex-M7 firmware for QEMU mps2-an500, clamped to an
 * STM32H743-class budget so that an overflow is a link error:
 *   FLASH 2 MiB  (code, constant data, the embedded mission pack)
 *   RAM   1 MiB  (.data, .bss incl. the Workspace, the stack)
 * QEMU's mps2-an500 has 4 MiB of RAM at 0x00000000 (the vector table and
 * "flash" here) and 4 MiB at 0x20000000; we claim only the lengths below.
 * The real H743 splits its SRAM into several regions (AXI 512 KiB, SRAM1-3
 * 288 KiB, SRAM4 64 KiB, DTCM 128 KiB); see targets/README.md.
 * No heap: there is no heap section, malloc & co. are link traps. */
ENTRY(Reset_Handler)

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 0x3000;  /* 12 KiB; footprint tool checks the measured depth */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 2M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 1M
}

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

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

  /* (start, end) pairs that startup.cpp zeroes (h743.ld has one per block). */
  .zero_table : ALIGN(4)
  {
    __zero_table_start = .;
    LONG(__bss_start) LONG(__bss_end)
    __zero_table_end = .;
  } > FLASH

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    /* The H743 block sections (h743.hpp), all in the one RAM here. */
    *(.dtcm_bss .dtcm_bss.*) *(.axi_bss .axi_bss.*) *(.sram123_bss .sram123_bss.*) *(.sram4_bss .sram4_bss.*)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . = . + STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  /* The node's flash journal (targets/cortex-m7/flash_journal.hpp): the last
   * 128 KiB sector of the flash; NOLOAD: no bytes in the image, so on QEMU
   * (where it is RAM) a system reset leaves it as the guest wrote it
   * (CTest hil_m7_journal_resets). */
  .journal (ORIGIN(FLASH) + LENGTH(FLASH) - 128K) (NOLOAD) :
  {
    __journal_start = .;
    . = . + 128K;
    __journal_end = .;
  } > FLASH
  ASSERT(__data_load + SIZEOF(.data) <= __journal_start, "flash: the image reaches the journal sector")

  /DISCARD/ : { *(.note.GNU-stack) *(.comment) }
}

ASSERT(__stack_top <= ORIGIN(RAM) + LENGTH(RAM), "RAM budget (1 MiB) exceeded")
