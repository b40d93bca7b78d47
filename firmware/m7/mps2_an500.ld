/* Linker script for QEMU's mps2-an500 (Cortex-M7): memory map of hw/arm/mps2.c (AN385/AN500):
   ZBT SSRAM1 4 MB at 0x00000000 (code; stands in for flash, the vector table is at 0),
   ZBT SSRAM2&3 4 MB at 0x20000000 (data). The stack is its own region, so .data + .bss is the
   static RAM and the stack is reported separately (docs/firmware.md). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 16K;  /* generous for measuring; the goal is < 4 KiB (scripts/stack_usage.py) */

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text .text.*) *(.glue_7) *(.glue_7t) } > FLASH
  .rodata : { . = ALIGN(8); *(.rodata .rodata.*) . = ALIGN(8); } > FLASH
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*) } > FLASH
  /* Reset_Handler runs no constructors: there must be none (the generated code has none). */
  .init_array : { KEEP(*(.preinit_array*)) KEEP(*(.init_array*)) } > FLASH
  ASSERT(SIZEOF(.init_array) == 0, "static constructors found: startup.S does not run them")

  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(4); _sdata = .; *(.data .data.*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(4); _sbss = .; *(.bss .bss.*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
  .stack (NOLOAD) : { . = ALIGN(8); _sstack = .; . += STACK_SIZE; _estack = .; } > RAM

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
