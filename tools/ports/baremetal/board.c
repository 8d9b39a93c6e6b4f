/* board.c -- the bare-metal side of mcpm's driver (tools/ports/baremetal.sh).
 *
 * What it does: mcpm's own main() (src/main.c, unchanged) is the driver;
 * the link renames it with --wrap=main so that this file runs around it
 * and, after it returns, reports the memory the run needed.  The heap's
 * high-water mark is measured at its source: --wrap=_sbrk routes every
 * request newlib's malloc makes to the OS layer through board_sbrk, which
 * records the highest break (malloc may give memory back at the end, so
 * mallinfo() then would tell the final size, not the peak).  The stack's
 * depth is measured by painting BOARD_STACK_PAINT bytes below the current
 * frame with a pattern before main and finding the deepest overwritten
 * byte after it (rdimon's crt0 puts the stack at the top of RAM, far above
 * the heap, so the painted bytes are free memory).  argv, the
 * scene and the image all travel over semihosting (newlib's rdimon).
 * Not part of the library; newlib-specific on purpose.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

int __real_main(int argc, char **argv);
int __wrap_main(int argc, char **argv);
void *__real__sbrk(ptrdiff_t incr);
void *__wrap__sbrk(ptrdiff_t incr);

/* The first and the highest break seen: a bare-metal board is one
 * process, so this state is the board's, like its RAM. */
static char *board_heap_lo, *board_heap_hi;

void *__wrap__sbrk(ptrdiff_t incr)
{
    char *p = __real__sbrk(incr);
    if (p != (char *)-1) {
        if (!board_heap_lo)
            board_heap_lo = p;
        if (p + incr > board_heap_hi)
            board_heap_hi = p + incr;
    }
    return p;
}

#define BOARD_STACK_PAINT (256 * 1024)
#define BOARD_PAINT 0xa5

int __wrap_main(int argc, char **argv)
{
    volatile unsigned char here = 0;
    uintptr_t top = (uintptr_t)&here; /* an address, not an array bound */
    size_t i, depth = 0;
    int rc;
    for (i = 64; i < BOARD_STACK_PAINT; i++)
        *(volatile unsigned char *)(top - i) = BOARD_PAINT;
    rc = __real_main(argc, argv);
    for (i = BOARD_STACK_PAINT - 1; i >= 64 && !depth; i--)
        if (*(volatile unsigned char *)(top - i) != BOARD_PAINT)
            depth = i;
    fprintf(stderr, "baremetal: heap peak %lu bytes\n",
            (unsigned long)(board_heap_hi - board_heap_lo));
    fprintf(stderr, "baremetal: stack depth %lu bytes below main\n", (unsigned long)depth);
    return rc;
}
