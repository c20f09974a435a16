/* QEMU mps2-an386 (Cortex-M4F, AN386 FPGA image): code in ZBT SSRAM1 at 0x0,
   data in ZBT SSRAM2/3 at 0x2000_0000, 4 MiB each. build.rs copies this file to
   OUT_DIR/memory.x when the target is thumbv7em-none-eabihf. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
