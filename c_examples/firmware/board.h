/* What the firmware examples need from the board: output, exit, SysTick, stack peak. */
#ifndef BOARD_H
#define BOARD_H
#include <stdint.h>

#define STACK_PAINT 0xA5A5A5A5u

/* Writes a NUL-terminated string to the host (semihosting SYS_WRITE0). */
void board_puts(const char *s);
/* Ends the run: QEMU exits with 0 for status 0, else 1. */
__attribute__((noreturn)) void board_exit(int status);
/* Bytes of stack used so far, from the painted region. */
uint32_t board_stack_peak(void);

/* SysTick, free running from the core clock. Under QEMU -icount shift=0 one instruction is
 * 1 ns of virtual time, so a tick is INSTRUCTIONS_PER_TICK instructions. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

/* SCB: interrupt control (ICSR) and the priorities of PendSV and SysTick (SHPR3). */
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)
#define SCB_SHPR3 (*(volatile uint32_t *)0xE000ED20u)
#define ICSR_PENDSVSET (1u << 28)
#define ICSR_PENDSTSET (1u << 26)

static inline void systick_start(void) {
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 0x5u; /* enable, core clock, no interrupt */
}
/* SysTick as a periodic interrupt: one every `counts` counts. */
static inline void systick_start_interrupt(uint32_t counts) {
    SYST_RVR = counts - 1u;
    SYST_CVR = 0;
    SYST_CSR = 0x7u; /* enable, interrupt, core clock */
}
/* The counter counts down and wraps at 2^24. */
static inline uint32_t systick_now(void) { return SYST_CVR; }
static inline uint32_t systick_elapsed(uint32_t start, uint32_t end) {
    return (start - end) & 0x00FFFFFFu;
}
#endif
