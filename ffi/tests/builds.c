/* A program for a libalsm.a built with fewer features (ffi/tests/builds.rs, and
 * scripts/test-packaging.sh for a CMake package of one arithmetic): it includes the
 * header written beside that library, picks its arithmetic with #if, and checks that what
 * the build left out is refused with ALSM_ERR_NOT_BUILT and leaves the state as it was.
 *
 * Usage: builds [blob-file...]   each file holds a blob that this build cannot load (an
 * arithmetic, rule options or an inhibitory ratio it left out). Prints one line per check;
 * exit 0 when all hold. */
#include <stdio.h>
#include <string.h>
#include "alsm.h"

#if (ALSM_FEATURES & ALSM_FEATURE_F32)
#define BUILT_ARITHMETIC ALSM_ARITHMETIC_F32
#define LEFT_OUT_ARITHMETIC ALSM_ARITHMETIC_FIXED
#else
#define BUILT_ARITHMETIC ALSM_ARITHMETIC_FIXED
#define LEFT_OUT_ARITHMETIC ALSM_ARITHMETIC_F32
#endif

static alsm_t net, before;
static uint8_t blob[ALSM_SAVE_MAX_SIZE];
static int failures;

static void expect(int ok, const char *what) {
    printf("%s %s\n", ok ? "ok" : "FAIL", what);
    failures += !ok;
}

static int unchanged(void) { return memcmp(&net, &before, sizeof net) == 0; }

int main(int argc, char **argv) {
    alsm_config_t cfg;
    float sto[2] = {300.0f, -60.0f};
    int32_t object = -1;
    float ambiguity = 0.0f;
    size_t written = 0;
    int i;

    printf("features %u\n", (unsigned)alsm_features());
    expect(alsm_features() == ALSM_FEATURES, "the header describes the linked library");
    expect((ALSM_FEATURES & (ALSM_FEATURE_F32 | ALSM_FEATURE_FIXED)) !=
               (ALSM_FEATURE_F32 | ALSM_FEATURE_FIXED),
           "one arithmetic only");
    expect(alsm_config_default(&cfg) == ALSM_OK, "config");

    /* The built arithmetic learns. */
    cfg.arithmetic = BUILT_ARITHMETIC;
    expect(alsm_init(&net, &cfg) == ALSM_OK, "init with the built arithmetic");
    expect(alsm_set_target(&net, 0) == ALSM_OK, "set_target");
    for (i = 0; i < 200; i++) {
        if (alsm_step(&net, sto, 2) != ALSM_OK) {
            break;
        }
    }
    expect(i == 200, "200 steps");
    expect(alsm_reward(&net, ALSM_REWARD_AUTO, 0) == ALSM_OK, "reward");
    expect(alsm_predict(&net, &object, &ambiguity) == ALSM_OK && object >= 0 && object < 2,
           "predict");
    memcpy(&before, &net, sizeof net);

    /* The left-out arithmetic is refused, the state untouched. */
    cfg.arithmetic = LEFT_OUT_ARITHMETIC;
    expect(alsm_init(&net, &cfg) == ALSM_ERR_NOT_BUILT && unchanged(),
           "init with the left-out arithmetic: ALSM_ERR_NOT_BUILT, state unchanged");
    /* An unknown arithmetic is still a configuration error. */
    cfg.arithmetic = 7;
    expect(alsm_init(&net, &cfg) == ALSM_ERR_CONFIG && unchanged(), "unknown arithmetic");
    cfg.arithmetic = BUILT_ARITHMETIC;

#if !(ALSM_FEATURES & ALSM_FEATURE_RULES)
    cfg.rule = ALSM_RULE_LEAKY_OUTPUT;
    expect(alsm_init(&net, &cfg) == ALSM_ERR_NOT_BUILT && unchanged(),
           "init with a rule option: ALSM_ERR_NOT_BUILT, state unchanged");
    cfg.rule = ALSM_RULE_BACKGROUND_CURRENT;
    expect(alsm_init(&net, &cfg) == ALSM_ERR_NOT_BUILT && unchanged(),
           "init with the background current: ALSM_ERR_NOT_BUILT, state unchanged");
    cfg.rule = 1u << 20;
    expect(alsm_init(&net, &cfg) == ALSM_ERR_CONFIG && unchanged(), "unknown rule bit");
    cfg.rule = 0;
#endif

#if !(ALSM_FEATURES & ALSM_FEATURE_INHIBITORY_RATIOS)
    {
        static alsm_t spare;
        /* 1.5 gives 60 excitatory neurons of 150, not the default's 94. */
        cfg.inhibitory_ratio = 1.5f;
        expect(alsm_init(&net, &cfg) == ALSM_ERR_NOT_BUILT && unchanged(),
               "init with another excitatory count: ALSM_ERR_NOT_BUILT, state unchanged");
        cfg.inhibitory_ratio = 1e9f;
        expect(alsm_init(&net, &cfg) == ALSM_ERR_CONFIG && unchanged(), "ratio out of range");
        /* The paper's 0.6, and 0.602, which also gives 94, are taken (in another state,
         * so that the learned one is kept for the checks below). */
        cfg.inhibitory_ratio = 0.6f;
        expect(alsm_init(&spare, &cfg) == ALSM_OK, "init with the paper's ratio");
        cfg.inhibitory_ratio = 0.602f;
        expect(alsm_init(&spare, &cfg) == ALSM_OK, "init with a ratio of the default count");
        cfg.inhibitory_ratio = 0.6f;
    }
#endif

#if ALSM_FEATURES & ALSM_FEATURE_PERSIST
    expect(alsm_save(&net, blob, sizeof blob, &written) == ALSM_OK && written > 0, "save");
    expect(alsm_load(&net, blob, written) == ALSM_OK && unchanged(), "load of its own blob");
    for (i = 1; i < argc; i++) {
        FILE *f = fopen(argv[i], "rb");
        size_t len = f ? fread(blob, 1, sizeof blob, f) : 0;
        if (f) {
            fclose(f);
        }
        expect(len > ALSM_SAVE_PREFIX_SIZE, "read the foreign blob");
        expect(alsm_load(&net, blob, len) == ALSM_ERR_NOT_BUILT && unchanged(),
               "load of a blob this build cannot hold: ALSM_ERR_NOT_BUILT, state unchanged");
    }
#else
    (void)argc;
    (void)argv;
    expect(alsm_save(&net, blob, sizeof blob, &written) == ALSM_ERR_NOT_BUILT && written == 0,
           "save without persist: ALSM_ERR_NOT_BUILT");
    expect(alsm_load(&net, blob, sizeof blob) == ALSM_ERR_NOT_BUILT && unchanged(),
           "load without persist: ALSM_ERR_NOT_BUILT, state unchanged");
#endif
#if ALSM_FEATURES & ALSM_FEATURE_INTEGRITY
    expect(alsm_verify(&net) == ALSM_OK, "the state still verifies");
#else
    expect(alsm_verify(&net) == ALSM_ERR_NOT_BUILT && unchanged(),
           "verify without integrity: ALSM_ERR_NOT_BUILT, state unchanged");
    expect(alsm_reward(&net, ALSM_REWARD_AUTO, 0) == ALSM_OK, "reward without integrity");
#endif
    return failures != 0;
}
