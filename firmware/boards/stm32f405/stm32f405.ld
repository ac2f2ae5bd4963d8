/* The stm32f405 board. The stack and the fault record go to CCM: the stack is never a DMA target, and keeping it
 * out of SRAM leaves SRAM to the DMA buffers (ADC samples, CAN). */
INCLUDE stm32f405_memory.ld
REGION_ALIAS("STACK_RAM", CCM);
INCLUDE softjoint_cortex_m_sections.ld

SECTIONS
{
  /* Survives a reset (not zeroed): the fault record the next boot reports. */
  .noinit (NOLOAD) : ALIGN(4) { *(.noinit .noinit.*) } > CCM
}
