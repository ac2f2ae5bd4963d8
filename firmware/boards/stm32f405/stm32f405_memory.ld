/* STM32F405xG (RM0090, DS8626): 1 MiB flash, 128 KiB SRAM (SRAM1 112 KiB + SRAM2 16 KiB, contiguous), 64 KiB CCM
 * data RAM (CPU only: no DMA, no execution). The image gets the first 896 KiB: the last sector (11, 128 KiB at
 * 0x080E0000) is the parameter store (param_flash.hpp). Shared by stm32f405.ld (the board) and stm32f405_qemu.ld. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 896K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

/* Budget: static RAM + stack <= 32 KiB. The stack's high-water mark of the same application, painted on the mps2
 * board, is 4572 B (configure at boot the deepest); 6 KiB leaves a third on top for this board's interrupt frames.
 * The stack sits at the bottom of CCM, so an overflow faults on the unmapped address below it instead of writing
 * over data. An image may override with -Wl,--defsym=__stack_size=<bytes>. */
__stack_size = DEFINED(__stack_size) ? __stack_size : 0x1800;
