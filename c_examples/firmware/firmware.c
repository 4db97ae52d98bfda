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
#include "trace.h"

#ifndef FW_ARITHMETIC
#define FW_ARITHMETIC ALSM_ARITHMETIC_F32
#endif
#ifndef INSTRUCTIONS_PER_TICK_X2
#define INSTRUCTIONS_PER_TICK_X2 80 /* 2 x instructions per SysTick tick (mps2: 40) */
#endif

/* The network state: the caller places it, here in .bss. */
static alsm_t net;

static char line[160];
static uint32_t line_len;

static void put_str(const char *s) {
    while (*s && line_len < sizeof line - 1) {
        line[line_len++] = *s++;
    }
}
static void put_hex(uint32_t x) {
    put_str(" ");
    for (int i = 7; i >= 0; i--) {
        char c[2] = {"0123456789abcdef"[(x >> (4 * i)) & 0xF], 0};
        put_str(c);
    }
}
static void put_dec(uint64_t x) {
    char buf[21];
    int i = 20;
    buf[i] = 0;
    do {
        buf[--i] = (char)('0' + x % 10);
        x /= 10;
    } while (x);
    put_str(" ");
    put_str(&buf[i]);
}
static void put_f32(float f) {
    union {
        float f;
        uint32_t u;
    } b = {f};
    put_hex(b.u);
}
static void end_line(void) {
    line[line_len++] = '\n';
    line[line_len] = 0;
    board_puts(line);
    line_len = 0;
}

static int check(int32_t status, const char *what) {
    if (status != ALSM_OK) {
        put_str("error ");
        put_str(what);
        put_dec((uint64_t)(-(int64_t)status));
        end_line();
        board_exit(2);
    }
    return 0;
}

static void print_checksum(const char *phase) {
    uint32_t sum = 0;
    check(alsm_checksum(&net, &sum), "checksum");
    put_str("checksum ");
    put_str(phase);
    put_hex(sum);
    end_line();
}

int main(void) {
    alsm_config_t cfg;
    check(alsm_config_default(&cfg), "config");
    cfg.n_objects = TRACE_OBJECTS;
    cfg.lr_setting = TRACE_LR_SETTING;
    cfg.cl_setting = TRACE_CL_SETTING;
    cfg.seed = alsm_reservoir_seed();
    cfg.arithmetic = FW_ARITHMETIC;
    check(alsm_init(&net, &cfg), "init");
    print_checksum("init");

    systick_start();
    uint64_t step_ticks = 0, reward_ticks = 0, steps = 0, rewards = 0;
    for (uint32_t r = 0; r < TRACE_REACHES; r++) {
        const trace_reach_t *reach = &trace_reaches[r];
        if (reach->learning) {
            check(alsm_set_target(&net, reach->target), "target");
        } else {
            check(alsm_set_target(&net, ALSM_TARGET_UNKNOWN), "target");
            check(alsm_clear_outputs(&net), "clear");
        }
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
            int32_t object = -1;
            float ambiguity = 0.0f, out[TRACE_OBJECTS];
            check(alsm_predict(&net, &object, &ambiguity), "predict");
            check(alsm_outputs(&net, out, TRACE_OBJECTS), "outputs");
            put_str("test");
            put_dec(r);
            put_str(" target");
            put_dec((uint64_t)reach->target);
            put_str(" predict");
            put_dec((uint64_t)object);
            put_str(" ambiguity");
            put_f32(ambiguity);
            put_str(" out");
            for (uint32_t i = 0; i < TRACE_OBJECTS; i++) {
                put_f32(out[i]);
            }
            end_line();
        }
    }
    alsm_stats_t st;
    check(alsm_stats(&net, &st), "stats");
    put_str("stats steps");
    put_dec(st.steps);
    put_str(" spikes");
    put_dec(st.spikes);
    put_str(" rewards");
    put_dec(st.rewards_pos_known);
    put_dec(st.rewards_neg_known);
    put_dec(st.rewards_all_neg);
    end_line();
    print_checksum("final");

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
