/* The stack paint: the words of the stack area below the live frames are set to
 * STACK_PAINT, and the lowest word that lost it marks the deepest the stack has been. */
#ifndef SSS_FIRMWARE_STACK_H
#define SSS_FIRMWARE_STACK_H

#include <stddef.h>
#include <stdint.h>

#define STACK_PAINT 0xCCCCCCCCu
/* Bytes left unpainted below the caller's stack pointer, for the paint loop's own frame. */
#define STACK_MARGIN 256u

uintptr_t stack_pointer(void);
/* Paints the stack area from its bottom up to `below`. */
void stack_paint(uintptr_t below);
/* Bytes from the top of the stack down to the lowest word that lost its paint. */
size_t stack_used(void);
size_t stack_size(void);

#endif
