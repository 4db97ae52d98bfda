/*
 * Links every entry point (step, reward, save and load among them) of libalsm.a (thumbv7em-none-eabihf) into a
 * bare image, so that ffi/tests/no_panic.rs can check that no panic machinery is linked.
 * Not meant to run: the image has no vector table or startup code.
 *
 * Build: arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2
 *        -ffreestanding -nostdlib -Wl,--gc-sections -Wl,-e,entry -Iinclude no_panic.c libalsm.a
 */
#include "alsm.h"

static alsm_t net;
static uint8_t blob[ALSM_SAVE_MAX_SIZE];
volatile int32_t sink;

void entry(void);
void entry(void) {
    alsm_config_t cfg;
    size_t written = 0;
    float sto[2] = {300.0f, -100.0f};
    sink = alsm_config_default(&cfg);
    sink = alsm_init(&net, &cfg);
    sink = alsm_set_target(&net, 0);
    sink = alsm_step(&net, sto, 2);
    sink = alsm_reward(&net, ALSM_REWARD_AUTO, 0);
    sink = alsm_save(&net, blob, sizeof blob, &written);
    sink = alsm_load(&net, blob, written);
    {
        float out[2];
        int32_t object = 0;
        float ambiguity = 0.0f;
        alsm_stats_t stats;
        sink = alsm_outputs(&net, out, 2);
        sink = alsm_predict(&net, &object, &ambiguity);
        sink = alsm_stats(&net, &stats);
        sink = alsm_clear_outputs(&net);
        sink = alsm_verify(&net);
        sink = (int32_t)alsm_version();
    }
    for (;;) {
    }
}
