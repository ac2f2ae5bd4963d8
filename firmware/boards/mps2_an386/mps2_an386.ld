/* Memory map of the MPS2 FPGA image AN386 (Cortex-M4F) as QEMU emulates it (-machine mps2-an386):
 *   0x00000000  4 MiB ZBT SSRAM1: code and read-only data (it plays the part of flash; the vector table is at 0)
 *   0x20000000  4 MiB ZBT SSRAM2/3: data, bss, stack
 * The real image fits in a fraction of this; the size report shows what it uses. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M - 16
}

/* The last 16 bytes of RAM: the reset record (cmsdk_watchdog.cpp), in no section, so that QEMU's reset (which
 * reloads every ELF segment) leaves it as the watchdog's NMI wrote it. */
__reset_record = ORIGIN(RAM) + LENGTH(RAM);

/* Fixed stack reserve, painted at reset for the high-water mark. An image may override it with
 * -Wl,--defsym=__stack_size=<bytes>. */
__stack_size = DEFINED(__stack_size) ? __stack_size : 0x8000;

/* The stack lives in RAM. */
REGION_ALIAS("STACK_RAM", RAM);

INCLUDE softjoint_cortex_m_sections.ld
