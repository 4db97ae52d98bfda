/* alsm on a microcontroller: replay an STO trace (learning with rewards, then testing),
 * print the predictions, outputs and a state checksum, and exit with a status.
 *
 * Build with -DFW_ARITHMETIC=ALSM_ARITHMETIC_F32 (Cortex-M4F) or ALSM_ARITHMETIC_FIXED
 * (any core, no FPU needed). Output lines, one per event, all numbers exact:
 *   test <reach> target <t> predict <p> ambiguity <f32 bits> out <f32 bits>...
 *   checksum <phase> <hex>
 *   bench ...      (instruction counts and sizes; not part of the bit-exact comparison) */
#include <stdint.h>
#include "alsm.h"
#include "board.h"
#include "report.h"
#include "trace.h"

#ifndef INSTRUCTIONS_PER_TICK_X2
#define INSTRUCTIONS_PER_TICK_X2 80 /* 2 x instructions per SysTick tick (mps2: 40) */
#endif

/* The network state: the caller places it, here in .bss. */
static alsm_t net;

int main(void) {
    start_network(&net);

    systick_start();
    uint64_t step_ticks = 0, reward_ticks = 0, steps = 0, rewards = 0;
    for (uint32_t r = 0; r < TRACE_REACHES; r++) {
        const trace_reach_t *reach = &trace_reaches[r];
        begin_reach(&net, reach);
        for (uint32_t k = 0; k < reach->steps; k++) {
            const float *sto = trace_sto[reach->first_step + k];
            uint32_t t0 = systick_now();
            int32_t status = alsm_step(&net, sto, TRACE_OBJECTS);
            step_ticks += systick_elapsed(t0, systick_now());
            steps++;
            check(status, "step");
        }
        if (reach->learning) {
            uint32_t t0 = systick_now();
            int32_t status = alsm_reward(&net, ALSM_REWARD_AUTO, reach->target);
            reward_ticks += systick_elapsed(t0, systick_now());
            rewards++;
            check(status, "reward");
        } else {
            report_test(&net, r, reach);
        }
    }
    report_end(&net);

    /* Mean instructions per call, from SysTick ticks (rounded). */
    put_str("bench instructions_per_step");
    put_dec((step_ticks * INSTRUCTIONS_PER_TICK_X2 / 2 + steps / 2) / steps);
    put_str(" instructions_per_reward");
    put_dec(rewards ? (reward_ticks * INSTRUCTIONS_PER_TICK_X2 / 2 + rewards / 2) / rewards : 0);
    put_str(" state_bytes");
    put_dec(sizeof(alsm_t));
    put_str(" stack_peak_bytes");
    put_dec(board_stack_peak());
    end_line();
    return 0;
}
