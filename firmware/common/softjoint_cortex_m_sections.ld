/* Section layout shared by every Cortex-M board. The including script defines the regions FLASH and RAM, the
 * alias STACK_RAM (the region the stack goes to) and the symbol __stack_size. Symbols the startup code and the stack painter use:
 *   __data_load, __data_start, __data_end   .data image in FLASH and its place in RAM
 *   __bss_start, __bss_end                  zeroed at reset
 *   __init_array_start, __init_array_end    static constructors, run by the reset handler
 *   __stack_limit, __stack_top              the stack region (__stack_top is the initial SP)
 * There is no heap: `end` is defined only so that a deliberately bad image that calls malloc still links (and is
 * then caught by the link check in tests/firmware). */
SECTIONS
{
  .isr_vector : ALIGN(128)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables of libgcc/newlib objects; kept separate because the linker insists on ordering them. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . += __stack_size;
    . = ALIGN(8);
    __stack_top = .;
  } > STACK_RAM

  end = __bss_end;
  _end = __bss_end;

  /DISCARD/ : { *(.fini_array*) *(.fini) }
}
