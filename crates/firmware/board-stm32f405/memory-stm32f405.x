/* STM32F405RG: 1 MiB flash at 0x0800_0000; SRAM1 (112 KiB) + SRAM2 (16 KiB), contiguous,
   at 0x2000_0000. The 64 KiB CCM RAM at 0x1000_0000 is not used (no DMA access).
   build.rs copies this file to OUT_DIR/memory.x; there is deliberately no memory.x in
   the package root, which the linker would find first. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 768K  /* sectors 10-11 (0x080C0000..) hold the parameter store */
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
