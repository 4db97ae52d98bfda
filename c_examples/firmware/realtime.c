/* alsm in real time: the trace of firmware.c (learning reaches with a reward at each end,
 * then test reaches with a prediction), one alsm_step per 1 ms SysTick tick at a stated
 * core clock, with every tick's deadline checked.
 *
 * Build with -DCORE_HZ=<the stated core clock> and -DSYSTICK_HZ=<the rate QEMU's SysTick
 * counts at on the board> (and FW_ARITHMETIC as for firmware.c).
 *
 * What a cycle is here. Under QEMU -icount shift=0 every guest instruction advances virtual
 * time by 1 ns, whatever the instruction, and the board's SysTick counts SYSTICK_HZ times per
 * second of that time: one count is 1e9 / SYSTICK_HZ instructions (40 on mps2-an386 at
 * 25 MHz, 62.5 on microbit at 16 MHz). A tick of CORE_HZ / 1000 cycles is therefore taken to
 * be CORE_HZ / 1000 instructions, which is a core running one instruction per cycle. Real
 * Cortex-M cores need more than one cycle for loads, taken branches and multi-register
 * transfers, so the figures are a lower bound on cycles. On hardware, SysTick on the core
 * clock would be loaded with CORE_HZ / 1000 - 1.
 *
 * Who runs what:
 *   SysTick (highest priority) counts ticks and releases the reach's next step;
 *   PendSV (lowest priority) runs the released steps in order. A step that runs past the
 *     next tick is interrupted by it, so that tick is counted, never lost, and the steps
 *     behind it wait (the backlog) instead of being dropped: the run stays the host's.
 *   The main loop, between reaches, does everything else: the reward (it takes longer than a
 *     tick, so no step is released while it runs: the arm is back at its start), the
 *     prediction, and the next reach's set-up.
 * A step overruns when the tick after the one that released it has come before the step
 * ends; it starts late when that tick has come before it starts. Times are read from
 * SysTick, to one count.
 *
 * Output: the lines of firmware.c (report.h), the same bits, and one line of figures:
 *   bench core_hz .. tick_instructions .. steps .. overruns .. (realtime.sh reads it) */
#include <stdint.h>
#include "alsm.h"
#include "board.h"
#include "report.h"
#include "trace.h"

#if !defined(CORE_HZ) || !defined(SYSTICK_HZ)
#error "build with -DCORE_HZ=... -DSYSTICK_HZ=... (see the Makefile)"
#endif

#define TICK_INSTRUCTIONS (CORE_HZ / 1000u) /* the 1 ms budget */
#define INSTRUCTIONS_PER_COUNT_X2 (2000000000u / SYSTICK_HZ)
#define TICK_COUNTS (TICK_INSTRUCTIONS * 2u / INSTRUCTIONS_PER_COUNT_X2)
/* The tick must be a whole number of SysTick counts (C99 has no static assert). */
typedef char tick_is_whole_counts[(2000000000u % SYSTICK_HZ == 0 &&
                                   TICK_INSTRUCTIONS * 2u % INSTRUCTIONS_PER_COUNT_X2 == 0)
                                      ? 1
                                      : -1];

static alsm_t net;

/* Shared with the handlers. Tick n arrives at n * TICK_COUNTS counts. */
static volatile uint32_t ticks;
static const trace_reach_t *volatile reach; /* the reach being stepped, or NULL */
static volatile uint32_t released;          /* its steps released by ticks so far */
static volatile uint32_t done;              /* its steps run so far */
static volatile uint32_t first_tick;        /* the tick that released its step 0 */

/* Figures, in SysTick counts. Steps: written by PendSV only; rewards: by main only. */
static uint64_t step_sum, reward_sum;
static uint32_t step_max, reward_max, latency_max, steps_run, rewards_run;
static uint32_t late_starts, overruns, backlog_max;

/* Counts since the start; call with interrupts enabled. A tick that has come but whose
 * handler has not run yet (still pending) is counted, with the counter read after it. */
static uint64_t now(void) {
    __asm__ volatile("cpsid i" ::: "memory");
    uint32_t n = ticks, c = SYST_CVR;
    if (SCB_ICSR & ICSR_PENDSTSET) {
        n++;
        c = SYST_CVR;
    }
    __asm__ volatile("cpsie i" ::: "memory");
    return (uint64_t)n * TICK_COUNTS + (TICK_COUNTS - 1u - c);
}

void SysTick_Handler(void) {
    uint32_t n = ticks + 1u;
    ticks = n;
    const trace_reach_t *r = reach;
    if (r != 0 && released < r->steps) {
        if (released == 0) {
            first_tick = n;
        }
        released++;
        uint32_t backlog = released - done;
        if (backlog > backlog_max) {
            backlog_max = backlog;
        }
        SCB_ICSR = ICSR_PENDSVSET;
    }
}

void PendSV_Handler(void) {
    const trace_reach_t *r = reach;
    while (r != 0 && done < released) {
        uint32_t k = done;
        uint64_t due = (uint64_t)(first_tick + k) * TICK_COUNTS;
        uint64_t deadline = due + TICK_COUNTS;
        uint64_t t0 = now();
        int32_t status = alsm_step(&net, trace_sto[r->first_step + k], TRACE_OBJECTS);
        uint64_t t1 = now();
        check(status, "step");
        uint32_t cost = (uint32_t)(t1 - t0), latency = (uint32_t)(t0 - due);
        step_sum += cost;
        step_max = cost > step_max ? cost : step_max;
        latency_max = latency > latency_max ? latency : latency_max;
        late_starts += t0 >= deadline;
        overruns += t1 >= deadline;
        steps_run++;
        done = k + 1u;
    }
}

/* Counts to instructions, rounded. */
static uint64_t instructions(uint64_t counts, uint32_t per) {
    return per ? (counts * INSTRUCTIONS_PER_COUNT_X2 + per) / (2u * per) : 0;
}

int main(void) {
    start_network(&net);
    /* SysTick above PendSV (0 is the highest; 0xC0 is low on any priority width). */
    SCB_SHPR3 = (SCB_SHPR3 & 0x0000FFFFu) | (0x00u << 24) | (0xC0u << 16);
    systick_start_interrupt(TICK_COUNTS);

    for (uint32_t i = 0; i < TRACE_REACHES; i++) {
        const trace_reach_t *next = &trace_reaches[i];
        begin_reach(&net, next);
        released = 0;
        done = 0;
        reach = next; /* from the next tick on, one step per tick */
        while (done < next->steps) {
            /* A real firmware would sleep here (WFI); spinning keeps every count an
             * executed instruction under -icount. */
        }
        reach = 0;
        if (next->learning) {
            uint64_t t0 = now();
            int32_t status = alsm_reward(&net, ALSM_REWARD_AUTO, next->target);
            uint32_t cost = (uint32_t)(now() - t0);
            check(status, "reward");
            reward_sum += cost;
            reward_max = cost > reward_max ? cost : reward_max;
            rewards_run++;
        } else {
            report_test(&net, i, next);
        }
    }
    SYST_CSR = 0;
    report_end(&net);

    put_str("bench");
    put_field("core_hz", CORE_HZ);
    put_field("tick_instructions", TICK_INSTRUCTIONS);
    put_field("instructions_per_count_x2", INSTRUCTIONS_PER_COUNT_X2);
    put_field("ticks", ticks);
    put_field("steps", steps_run);
    put_field("step_max", instructions(step_max, 1));
    put_field("step_mean", instructions(step_sum, steps_run));
    put_field("latency_max", instructions(latency_max, 1));
    put_field("late_starts", late_starts);
    put_field("overruns", overruns);
    put_field("backlog_max", backlog_max);
    end_line();
    put_str("bench");
    put_field("rewards", rewards_run);
    put_field("reward_max", instructions(reward_max, 1));
    put_field("reward_mean", instructions(reward_sum, rewards_run));
    put_field("stack_peak_bytes", board_stack_peak());
    end_line();
    return 0;
}
