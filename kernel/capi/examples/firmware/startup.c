/*
 * Reset and fault handlers of the firmware: the vector table, .data and .bss, the FPU
 * (the library is built for the hard-float ABI), the stack paint, newlib's semihosting
 * handles, main, and exit through semihosting.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "stack.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack, _sstack;
extern void initialise_monitor_handles(void);
int main(void);

void Reset_Handler(void);
void Fault_Handler(void);

__attribute__((section(".vectors"), used)) static void *const vectors[16] = {
    &_estack,      Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, 0,             0,             0,             0,             Fault_Handler,
    Fault_Handler, 0,             Fault_Handler, Fault_Handler,
};

uintptr_t stack_pointer(void) {
    uintptr_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

void stack_paint(uintptr_t below) {
    for (volatile uint32_t *p = &_sstack; (uintptr_t)(p + 1) <= below; p++) *p = STACK_PAINT;
}

size_t stack_used(void) {
    const volatile uint32_t *p = &_sstack;
    while (p < &_estack && *p == STACK_PAINT) p++;
    return (size_t)((uintptr_t)&_estack - (uintptr_t)p);
}

size_t stack_size(void) { return (size_t)((uintptr_t)&_estack - (uintptr_t)&_sstack); }

void Reset_Handler(void) {
    /* CPACR: full access to CP10 and CP11, before any floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
    uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
    for (uint32_t *dst = &_sbss; dst < &_ebss;) *dst++ = 0;
    stack_paint(stack_pointer() - STACK_MARGIN);
    initialise_monitor_handles();
    exit(main());
}

void Fault_Handler(void) {
    fputs("firmware: fault\n", stderr);
    exit(3);
}
