/* rp2040_sram.ld - the display-board image runs from SRAM (no flash, no boot2).
 * The RP2040 bootrom loads a UF2 whose blocks target SRAM and enters it through
 * the vector table at the image's lowest address, 0x20000000; the rp2040js
 * runner does the same (firmware/emu/serve.mjs). The loader places .text,
 * .rodata and .data; the reset handler zeroes .bss. SRAM0-3 (striped, 256 KiB)
 * hold the image; the stack grows down from the top of SCRATCH_Y. */
MEMORY
{
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
    SCRATCH (rw) : ORIGIN = 0x20040000, LENGTH = 8K
}

ENTRY(plb_reset_handler)

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        KEEP(*(.board_desc))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > RAM
    .data : {
        *(.data .data.*)
        . = ALIGN(4);
    } > RAM
    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM
    __stack_top = ORIGIN(SCRATCH) + LENGTH(SCRATCH);
    /DISCARD/ : { *(.ARM.exidx*) *(.comment) }
}
