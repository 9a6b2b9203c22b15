/* STM32F405RGT6 (Adafruit Feather STM32F405 Express) */
MEMORY
{
  FLASH  : ORIGIN = 0x08000000, LENGTH = 1024K
  /* SRAM1 (112 KiB) + SRAM2 (16 KiB), contiguous: what DMA touches (the sensor chains' buffers,
     the downlink ring) and the RAM record */
  RAM    : ORIGIN = 0x20000000, LENGTH = 128K
  /* Core-coupled RAM (the CPU only, no DMA), in two parts: the call stack at the bottom, and
     the CPU-only statics (section .ccmram: the packer and the sampler) at the top. */
  CCMRAM : ORIGIN = 0x10000000, LENGTH = 36K
  CCMDATA : ORIGIN = 0x10009000, LENGTH = 28K
}

/* The call stack in CCM, below the CCM statics: an overflow runs off the bottom of CCM into
   unmapped memory (a fault) instead of into them or into SRAM. */
_stack_start = ORIGIN(CCMRAM) + LENGTH(CCMRAM);
_stack_end = ORIGIN(CCMRAM);

/* `.ccmram*` input sections: RTIC's resources marked `#[link_section = ".ccmram.NAME"]`. They
   are `MaybeUninit` statics that RTIC writes from `init`'s return value before any task runs,
   so the section is NOLOAD and needs no start-up initialisation (cortex-m-rt zeroes only
   .bss and copies only .data, both in RAM). Anything else put here must be written before it
   is read, like `.uninit`. */
SECTIONS
{
  .ccmram (NOLOAD) : ALIGN(8)
  {
    *(.ccmram .ccmram.*);
    . = ALIGN(8);
  } > CCMDATA
} INSERT AFTER .uninit;
