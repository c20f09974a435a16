/* QEMU microbit (nRF51822, Cortex-M0): 256 KiB flash at 0x0, 16 KiB SRAM at
   0x2000_0000. build.rs copies this file to OUT_DIR/memory.x when the target is
   thumbv6m-none-eabi. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
