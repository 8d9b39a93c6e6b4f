/* start.S -- reset entry of mcpm on a bare Cortex-A15 (qemu -M virt).
 *
 * What it does: turns the FPU on, then jumps to newlib's _start (crt0 of
 * --specs=rdimon.specs), which sets up the stacks and heap from the
 * semihosting HEAPINFO call, fetches argv over semihosting and calls main.
 * Why here and not in newlib's hardware_init_hook: crt0 clears .bss with a
 * memset that already uses NEON registers, and with the FPU off at reset
 * (CPACR and FPEXC.EN zero) that first VFP/NEON instruction is undefined.
 * tools/ports/baremetal.sh links with -e board_reset.
 */
    .syntax unified
    .arm
    .text
    .global board_reset
    .type board_reset, %function
board_reset:
    mrc p15, 0, r0, c1, c0, 2      /* CPACR: full access to cp10 and cp11 */
    orr r0, r0, #(0xf << 20)
    mcr p15, 0, r0, c1, c0, 2
    isb
    mov r0, #0x40000000            /* FPEXC.EN */
    vmsr fpexc, r0
    b _start
