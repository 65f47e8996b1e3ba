/* QEMU's mps2-an500 (Arm's AN500 FPGA image for the MPS2 board: Cortex-M7 with the
 * double-precision FPU), as QEMU 7.2's `info mtree` lists it:
 *   0x00000000-0x003fffff  ZBT SSRAM1 (4 MiB): the code memory, where `-kernel` loads the ELF;
 *                          the firmware's flash here (.vector_table, .text, .rodata, .data's
 *                          initial values)
 *   0x20000000-0x203fffff  ZBT SSRAM2&3 (4 MiB): the data memory (.data, .bss, the heap arena
 *                          in .uninit, then the stack, which grows down from its top)
 * (also 16 KiB of block RAM at 0x01000000 and 16 MiB of PSRAM at 0x60000000, unused). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
