/* MPS2 AN386 (Cortex-M4F): code in ZBT SSRAM1 at 0x00000000 (4 MB; the board's "flash": the
   MCC loads it from the SD card, QEMU from the ELF), data in ZBT SSRAM2/3 at 0x20000000 (4 MB).
   ARM DAI 0386, memory map. The stack is a fixed region at the start of RAM (below .data, so
   an overflow faults on the bus instead of corrupting data); no heap section at all. */
ENTRY(Reset_Handler)

STACK_SIZE = 0x1000;  /* 4 KiB reserved; the budget (2 KiB) is checked on the painted stack */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_bottom = .;
    . += STACK_SIZE;
    __stack_top = .;
  } > RAM

  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  /* Kept across a reset (neither loaded nor zeroed): the fault record. */
  .noinit (NOLOAD) : {
    . = ALIGN(4);
    *(.noinit .noinit.*)
    . = ALIGN(4);
  } > RAM

  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

}
