/* The stm32f405 image for QEMU's netduinoplus2 machine (an STM32F405RG), which models flash and SRAM but no CCM:
 * the same layout as stm32f405.ld with the stack and the fault record in SRAM. Only for emulator tests. */
INCLUDE stm32f405_memory.ld
REGION_ALIAS("STACK_RAM", RAM);
INCLUDE softjoint_cortex_m_sections.ld

SECTIONS
{
  .noinit (NOLOAD) : ALIGN(4) { *(.noinit .noinit.*) } > RAM
}
