/* Memory map of QEMU's mps2-an386 (Cortex-M4), as spec-tests/firmware/memory.x gives it:
 * the image in ZBT SSRAM1 (4 MiB at 0x0000_0000, where -kernel loads the ELF), data in
 * ZBT SSRAM2/3 (4 MiB at 0x2000_0000). The stack is the top STACK_SIZE bytes of RAM,
 * painted at reset for the peak-stack figure; newlib's heap grows from `end` up to it. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 64K;

ENTRY(Reset_Handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .data :
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    _sbss = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  . = ALIGN(8);
  end = .;
  __end__ = .;

  _estack = ORIGIN(RAM) + LENGTH(RAM);
  _sstack = _estack - STACK_SIZE;
  ASSERT(end <= _sstack, "no room for the stack")
}
