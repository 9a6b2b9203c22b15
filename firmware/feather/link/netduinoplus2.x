/* QEMU's netduinoplus2 (STM32F405 without CCM): the `netduinoplus2` probe build only. The
   board's CCM parts are placed in SRAM: statics 64K, the ".ccmram" statics 28K, the stack 36K. */
MEMORY
{
  FLASH   : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM     : ORIGIN = 0x20000000, LENGTH = 64K
  CCMDATA : ORIGIN = 0x20010000, LENGTH = 28K
  CCMRAM  : ORIGIN = 0x20017000, LENGTH = 36K
}

_stack_start = ORIGIN(CCMRAM) + LENGTH(CCMRAM);
_stack_end = ORIGIN(CCMRAM);

SECTIONS
{
  .ccmram (NOLOAD) : ALIGN(8)
  {
    *(.ccmram .ccmram.*);
    . = ALIGN(8);
  } > CCMDATA
} INSERT AFTER .uninit;
