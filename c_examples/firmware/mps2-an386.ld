/* QEMU mps2-an386 (Cortex-M4F): 4 MiB flash at 0, 4 MiB RAM at 0x20000000. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld
