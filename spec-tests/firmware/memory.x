/* Memory map of QEMU's mps2-an386 (ARM MPS2 with the AN386 FPGA image, Cortex-M4):
 * ZBT SSRAM1, 4 MiB at 0x0000_0000, holds the image (QEMU's -kernel loads the ELF there;
 * on the board it is the code memory the image is loaded into), and ZBT SSRAM2/3, 4 MiB at
 * 0x2000_0000, is the data RAM. Read off `info mtree` in QEMU 7.2 (mps.ssram1 and
 * mps.ssram23). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
