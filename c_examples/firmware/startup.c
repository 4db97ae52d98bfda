/* Bare-metal startup for the alsm firmware examples (Cortex-M0 and Cortex-M4F).
 *
 * The reset handler sets up what C needs and nothing more: FPU access (M4F), .data copied
 * from flash, .bss zeroed, the free stack painted (for the peak-stack measurement), then
 * main(), whose return value ends the QEMU run through semihosting SYS_EXIT. newlib's
 * rdimon startup is not used: it hangs on QEMU's mps2 boards. */
#include <stdint.h>
#include "board.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;
extern uint32_t __stack_bottom, __stack_top;

int main(void);

void Reset_Handler(void);
void Fault_Handler(void);
/* A program that uses these interrupts defines them (realtime.c); otherwise they fault. */
void PendSV_Handler(void) __attribute__((weak, alias("Fault_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Fault_Handler")));

/* Cortex-M exception vectors: the initial stack pointer, then the handlers. */
typedef struct {
    uint32_t *stack_top;
    void (*handlers[15])(void);
} vector_table_t;

__attribute__((section(".vectors"), used))
static const vector_table_t vectors = {
    &__stack_top,
    {
        Reset_Handler,
        Fault_Handler, /* NMI */
        Fault_Handler, /* HardFault */
        Fault_Handler, /* MemManage (M4) */
        Fault_Handler, /* BusFault (M4) */
        Fault_Handler, /* UsageFault (M4) */
        0, 0, 0, 0,
        Fault_Handler, /* SVCall */
        Fault_Handler, /* DebugMonitor */
        0,
        PendSV_Handler,
        SysTick_Handler,
    },
};

/* Semihosting call: r0 = operation, r1 = argument. */
int32_t semihost(uint32_t op, const void *arg) {
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

void board_puts(const char *s) { semihost(0x04 /* SYS_WRITE0 */, s); }

__attribute__((noreturn)) void board_exit(int status) {
    /* ADP_Stopped_ApplicationExit (QEMU exits 0) or ADP_Stopped_InternalError (exits 1). */
    semihost(0x18 /* SYS_EXIT */, (const void *)(status == 0 ? 0x20026u : 0x20024u));
    for (;;) {
    }
}

void Fault_Handler(void) {
    board_puts("fault\n");
    board_exit(3);
}

uint32_t board_stack_peak(void) {
    const uint32_t *p = &__stack_bottom;
    while (p < &__stack_top && *p == STACK_PAINT) {
        p++;
    }
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)p);
}

void Reset_Handler(void) {
#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11, the FPU. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
#endif
    uint32_t *src = &__data_load;
    for (uint32_t *dst = &__data_start; dst < &__data_end;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &__bss_start; dst < &__bss_end;) {
        *dst++ = 0;
    }
    /* Paint the free stack, up to 64 bytes below this function's frame. */
    uint32_t here;
    __asm__ volatile("mov %0, sp" : "=r"(here));
    for (uint32_t *p = &__stack_bottom; (uintptr_t)p < here - 64u; p++) {
        *p = STACK_PAINT;
    }
    board_exit(main());
}
