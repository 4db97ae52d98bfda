/*
 * replay_trace.c: replays a trace exported by `alsm-sim trace` through the C ABI of
 * libalsm.a and compares every checkpoint with what the Rust path produced, bit for bit.
 *
 * Build (the trace directory holds trace.h):
 *   cc -std=c99 -Wall -Wextra -Wpedantic -Werror -Iinclude -ITRACE_DIR \
 *      c_examples/host/replay_trace.c libalsm.a -Wl,--gc-sections -lm -o replay_trace
 *
 * Output: one line per checkpoint,
 *   check <i> steps <n> spikes <n> pred <object> amb <bits> out <bits>... | <hex floats>...
 * with floats as their IEEE-754 bit patterns (8 hex digits) and then as C99 %a, and a last
 * line "replayed <rows> steps, <checks> checks, <m> mismatches". Exit status 0 when every
 * checkpoint matches, 1 on a mismatch, 2 when the library refuses a call.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "alsm.h"
#include "trace.h"

/* The state lives in static storage, as on a microcontroller. */
static alsm_t net;

static uint32_t bits_of(float x)
{
    uint32_t b;
    memcpy(&b, &x, sizeof b); /* the bit pattern, without aliasing games */
    return b;
}

static int fail(const char *what, size_t op, int32_t rc)
{
    fprintf(stderr, "replay_trace: %s refused at operation %lu: %ld\n", what, (unsigned long)op, (long)rc);
    return 2;
}

int main(void)
{
    alsm_config_t cfg;
    int32_t rc = alsm_config_default(&cfg);
    if (rc != ALSM_OK) {
        return fail("alsm_config_default", 0, rc);
    }
    /* Every field as the Rust run had it, not the library's defaults. */
    TRACE_APPLY_CONFIG(cfg);
    rc = alsm_init(&net, &cfg);
    if (rc != ALSM_OK) {
        return fail("alsm_init", 0, rc);
    }

    size_t row = 0;
    unsigned long mismatches = 0;
    for (size_t i = 0; i < TRACE_N_OPS; i++) {
        const trace_op_t *op = &trace_ops[i];
        switch (op->op) {
        case TRACE_OP_STEPS:
            for (int32_t k = 0; k < op->a; k++) {
                if (row >= TRACE_N_ROWS) {
                    return fail("the trace (too few rows)", i, -1);
                }
                rc = alsm_step(&net, &trace_sto[row * TRACE_N_OBJECTS], TRACE_N_OBJECTS);
                if (rc != ALSM_OK) {
                    return fail("alsm_step", i, rc);
                }
                row++;
            }
            break;
        case TRACE_OP_TARGET:
            rc = alsm_set_target(&net, op->a);
            if (rc != ALSM_OK) {
                return fail("alsm_set_target", i, rc);
            }
            break;
        case TRACE_OP_REWARD:
            rc = alsm_reward(&net, op->a, op->b);
            if (rc != ALSM_OK) {
                return fail("alsm_reward", i, rc);
            }
            break;
        case TRACE_OP_CLEAR:
            rc = alsm_clear_outputs(&net);
            if (rc != ALSM_OK) {
                return fail("alsm_clear_outputs", i, rc);
            }
            break;
        case TRACE_OP_CHECK: {
            const size_t c = (size_t)op->a;
            float out[TRACE_N_OBJECTS];
            int32_t pred = -1;
            float amb = 0.0f;
            alsm_stats_t st;
            if (c >= TRACE_N_CHECKS) {
                return fail("the trace (bad checkpoint)", i, -1);
            }
            rc = alsm_outputs(&net, out, TRACE_N_OBJECTS);
            if (rc != ALSM_OK) {
                return fail("alsm_outputs", i, rc);
            }
            rc = alsm_predict(&net, &pred, &amb);
            if (rc != ALSM_OK) {
                return fail("alsm_predict", i, rc);
            }
            rc = alsm_stats(&net, &st);
            if (rc != ALSM_OK) {
                return fail("alsm_stats", i, rc);
            }
            int same = pred == trace_check_pred[c] && bits_of(amb) == bits_of(trace_check_amb[c]) &&
                       st.steps == trace_check_steps[c] && st.spikes == trace_check_spikes[c] &&
                       st.rewards_pos_known == trace_check_rewards[3 * c] &&
                       st.rewards_neg_known == trace_check_rewards[3 * c + 1] &&
                       st.rewards_all_neg == trace_check_rewards[3 * c + 2];
            printf("check %lu steps %llu spikes %llu pred %ld amb %08lx out", (unsigned long)c,
                   (unsigned long long)st.steps, (unsigned long long)st.spikes, (long)pred,
                   (unsigned long)bits_of(amb));
            for (size_t j = 0; j < TRACE_N_OBJECTS; j++) {
                printf(" %08lx", (unsigned long)bits_of(out[j]));
                same = same && bits_of(out[j]) == bits_of(trace_check_out[c * TRACE_N_OBJECTS + j]);
            }
            printf(" |");
            for (size_t j = 0; j < TRACE_N_OBJECTS; j++) {
                printf(" %a", (double)out[j]);
            }
            printf("\n");
            if (!same) {
                mismatches++;
                fprintf(stderr, "replay_trace: checkpoint %lu differs from the Rust path\n", (unsigned long)c);
            }
            break;
        }
        default:
            return fail("the trace (unknown operation)", i, op->op);
        }
    }
    printf("replayed %lu steps, %lu checks, %lu mismatches\n", (unsigned long)row,
           (unsigned long)TRACE_N_CHECKS, mismatches);
    return mismatches == 0 ? 0 : 1;
}
