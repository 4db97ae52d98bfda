/* What both firmware examples (firmware.c, realtime.c) share: starting the network on the
 * trace's settings, the reach set-up, and the output lines that are compared with the host
 * bit for bit:
 *   test <reach> target <t> predict <p> ambiguity <f32 bits> out <f32 bits>...
 *   stats steps <n> spikes <n> rewards <pos known> <neg known> <all neg>
 *   checksum <phase> <hex>
 * plus a `bench ...` line of measured figures that is not part of that comparison.
 * Each program includes this header once (the helpers are static inline). */
#ifndef REPORT_H
#define REPORT_H
#include <stdint.h>
#include "alsm.h"
#include "board.h"
#include "trace.h"

#ifndef FW_ARITHMETIC
#define FW_ARITHMETIC ALSM_ARITHMETIC_F32
#endif

/* One output line, built up and then written with a single semihosting call. */
static char report_line[256];
static uint32_t report_len;

static inline void put_str(const char *s) {
    while (*s && report_len < sizeof report_line - 1) {
        report_line[report_len++] = *s++;
    }
}
static inline void put_hex(uint32_t x) {
    put_str(" ");
    for (int i = 7; i >= 0; i--) {
        char c[2] = {"0123456789abcdef"[(x >> (4 * i)) & 0xF], 0};
        put_str(c);
    }
}
static inline void put_dec(uint64_t x) {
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
/* " <key> <value>", for the bench line. */
static inline void put_field(const char *key, uint64_t value) {
    put_str(" ");
    put_str(key);
    put_dec(value);
}
static inline void put_f32(float f) {
    union {
        float f;
        uint32_t u;
    } b = {f};
    put_hex(b.u);
}
static inline void end_line(void) {
    report_line[report_len++] = '\n';
    report_line[report_len] = 0;
    board_puts(report_line);
    report_len = 0;
}

/* A failed call ends the run: "error <what> <-status>", exit status 2. */
static inline void check(int32_t status, const char *what) {
    if (status != ALSM_OK) {
        put_str("error ");
        put_str(what);
        put_dec((uint64_t)(-(int64_t)status));
        end_line();
        board_exit(2);
    }
}

static inline void print_checksum(const alsm_t *net, const char *phase) {
    uint32_t sum = 0;
    check(alsm_checksum(net, &sum), "checksum");
    put_str("checksum ");
    put_str(phase);
    put_hex(sum);
    end_line();
}

/* The network on the trace's settings and the library's reservoir, in FW_ARITHMETIC. */
static inline void start_network(alsm_t *net) {
    alsm_config_t cfg;
    check(alsm_config_default(&cfg), "config");
    cfg.n_objects = TRACE_OBJECTS;
    cfg.lr_setting = TRACE_LR_SETTING;
    cfg.cl_setting = TRACE_CL_SETTING;
    cfg.seed = alsm_reservoir_seed();
    cfg.arithmetic = FW_ARITHMETIC;
    check(alsm_init(net, &cfg), "init");
    print_checksum(net, "init");
}

/* Before a reach's steps: a learning reach names its target, a test reach starts blind. */
static inline void begin_reach(alsm_t *net, const trace_reach_t *reach) {
    if (reach->learning) {
        check(alsm_set_target(net, reach->target), "target");
    } else {
        check(alsm_set_target(net, ALSM_TARGET_UNKNOWN), "target");
        check(alsm_clear_outputs(net), "clear");
    }
}

/* After a test reach's steps: the prediction and the outputs. */
static inline void report_test(alsm_t *net, uint32_t r, const trace_reach_t *reach) {
    int32_t object = -1;
    float ambiguity = 0.0f, out[TRACE_OBJECTS];
    check(alsm_predict(net, &object, &ambiguity), "predict");
    check(alsm_outputs(net, out, TRACE_OBJECTS), "outputs");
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

/* After the whole trace: the counters and the final checksum. */
static inline void report_end(const alsm_t *net) {
    alsm_stats_t st;
    check(alsm_stats(net, &st), "stats");
    put_str("stats steps");
    put_dec(st.steps);
    put_str(" spikes");
    put_dec(st.spikes);
    put_str(" rewards");
    put_dec(st.rewards_pos_known);
    put_dec(st.rewards_neg_known);
    put_dec(st.rewards_all_neg);
    end_line();
    print_checksum(net, "final");
}
#endif
