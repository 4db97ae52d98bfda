/* The smallest useful application of libalsm.a, for bench/embedded.sh's flash figure: the
 * calls of a learning and predicting firmware (config, init, set_target, step, reward,
 * predict) and nothing else, linked with --gc-sections, so that what the library costs in
 * flash is what such a firmware pays. Not meant to run: no vector table or startup code.
 *
 * Build with -DMIN_ARITHMETIC=ALSM_ARITHMETIC_F32 or ALSM_ARITHMETIC_FIXED. */
#include "alsm.h"

#ifndef MIN_ARITHMETIC
#define MIN_ARITHMETIC ALSM_ARITHMETIC_F32
#endif

static alsm_t net;
volatile int32_t sink;
volatile float sto[2];

void entry(void);
void entry(void) {
    alsm_config_t cfg;
    float in[2];
    int32_t object = 0;
    float ambiguity = 0.0f;
    sink = alsm_config_default(&cfg);
    cfg.arithmetic = MIN_ARITHMETIC;
    sink = alsm_init(&net, &cfg);
    sink = alsm_set_target(&net, 0);
    for (;;) {
        in[0] = sto[0];
        in[1] = sto[1];
        sink = alsm_step(&net, in, 2);
        sink = alsm_reward(&net, ALSM_REWARD_AUTO, 0);
        sink = alsm_predict(&net, &object, &ambiguity);
        sink = object;
    }
}
