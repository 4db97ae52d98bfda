/*
 * Calls every function of the C ABI with each kind of bad input and checks that it
 * returns the documented error code and leaves the state byte-for-byte unchanged
 * (and output arguments unwritten).
 *
 * Output: one line per check, "ok <name>" or "FAIL <name> ...", then "checks <n> failed <f>".
 * Exit status: 0 when every check passed.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "alsm.h"

static alsm_t net;
static alsm_t snapshot;
static int checks, failures;

static void expect(const char *name, int32_t got, int32_t want)
{
    checks++;
    if (got != want) {
        failures++;
        printf("FAIL %s: returned %d, expected %d\n", name, (int)got, (int)want);
    } else if (memcmp(&net, &snapshot, sizeof net) != 0) {
        failures++;
        printf("FAIL %s: the state changed\n", name);
    } else {
        printf("ok %s\n", name);
    }
}

static void take_snapshot(void) { memcpy(&snapshot, &net, sizeof net); }

int main(void)
{
    alsm_config_t cfg;
    float sto[2] = {100.0f, -20.0f};
    float out[2] = {0};
    int32_t object = 0;
    float ambiguity = 0.0f;
    alsm_stats_t stats;

    /* Before init: every call that needs a state says so. */
    take_snapshot();
    expect("step before init", alsm_step(&net, sto, 2), ALSM_ERR_NOT_INITIALISED);
    expect("set_target before init", alsm_set_target(&net, 0), ALSM_ERR_NOT_INITIALISED);
    expect("reward before init", alsm_reward(&net, ALSM_REWARD_AUTO, 0), ALSM_ERR_NOT_INITIALISED);
    expect("outputs before init", alsm_outputs(&net, out, 2), ALSM_ERR_NOT_INITIALISED);
    expect("predict before init", alsm_predict(&net, &object, &ambiguity), ALSM_ERR_NOT_INITIALISED);
    expect("stats before init", alsm_stats(&net, &stats), ALSM_ERR_NOT_INITIALISED);
    expect("clear_outputs before init", alsm_clear_outputs(&net), ALSM_ERR_NOT_INITIALISED);

    /* NULL pointers. */
    expect("config_default NULL", alsm_config_default(NULL), ALSM_ERR_NULL);
    alsm_config_default(&cfg);
    expect("init NULL net", alsm_init(NULL, &cfg), ALSM_ERR_NULL);
    expect("init NULL cfg", alsm_init(&net, NULL), ALSM_ERR_NULL);

    /* A configuration out of range leaves the state untouched. */
    alsm_config_t bad = cfg;
    bad.n_objects = 0;
    expect("init 0 objects", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad.n_objects = ALSM_MAX_OBJECTS + 1;
    expect("init too many objects", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.lr_setting = 7;
    expect("init lr 7", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.cl_setting = 0xFFFFFFFFu;
    expect("init cl out of range", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.tf = 0;
    expect("init tf 0", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.eta = NAN;
    expect("init eta NaN", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.rule = 1u << 30;
    expect("init unknown rule bit", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.input_gain = INFINITY;
    expect("init input gain inf", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.seed = alsm_reservoir_seed() + 1;
    expect("init seed other than the library's", alsm_init(&net, &bad), ALSM_ERR_CONFIG);
    bad = cfg;
    bad.arithmetic = 2;
    expect("init arithmetic 2", alsm_init(&net, &bad), ALSM_ERR_CONFIG);

    /* Now a real network, with some history so that the state is not trivial. */
    cfg.n_objects = 2;
    if (alsm_init(&net, &cfg) != ALSM_OK || alsm_set_target(&net, 0) != ALSM_OK)
        return 1;
    for (int s = 0; s < 300; s++)
        alsm_step(&net, sto, 2);
    take_snapshot();

    expect("step NULL net", alsm_step(NULL, sto, 2), ALSM_ERR_NULL);
    expect("step NULL sto", alsm_step(&net, NULL, 2), ALSM_ERR_NULL);
    expect("step n = 1", alsm_step(&net, sto, 1), ALSM_ERR_LENGTH);
    expect("step n = 3", alsm_step(&net, sto, 3), ALSM_ERR_LENGTH);
    float nan_in[2] = {NAN, 0.0f};
    expect("step NaN", alsm_step(&net, nan_in, 2), ALSM_ERR_NON_FINITE);
    float inf_in[2] = {1.0f, -INFINITY};
    expect("step -inf", alsm_step(&net, inf_in, 2), ALSM_ERR_NON_FINITE);

    expect("set_target NULL", alsm_set_target(NULL, 0), ALSM_ERR_NULL);
    expect("set_target 2", alsm_set_target(&net, 2), ALSM_ERR_OBJECT_RANGE);
    expect("set_target -2", alsm_set_target(&net, -2), ALSM_ERR_OBJECT_RANGE);

    expect("reward NULL", alsm_reward(NULL, ALSM_REWARD_POS_KNOWN, 0), ALSM_ERR_NULL);
    expect("reward kind 4", alsm_reward(&net, 4, 0), ALSM_ERR_INVALID_ARG);
    expect("reward kind -1", alsm_reward(&net, -1, 0), ALSM_ERR_INVALID_ARG);
    expect("reward object 2", alsm_reward(&net, ALSM_REWARD_POS_KNOWN, 2), ALSM_ERR_OBJECT_RANGE);
    expect("reward object -1 pos", alsm_reward(&net, ALSM_REWARD_POS_KNOWN, -1), ALSM_ERR_OBJECT_RANGE);
    expect("reward auto object -1", alsm_reward(&net, ALSM_REWARD_AUTO, -1), ALSM_ERR_OBJECT_RANGE);
    expect("reward all_neg object 9", alsm_reward(&net, ALSM_REWARD_ALL_NEG, 9), ALSM_ERR_OBJECT_RANGE);

    float sentinel[3] = {42.0f, 42.0f, 42.0f};
    expect("outputs NULL net", alsm_outputs(NULL, sentinel, 2), ALSM_ERR_NULL);
    expect("outputs NULL out", alsm_outputs(&net, NULL, 2), ALSM_ERR_NULL);
    expect("outputs n = 3", alsm_outputs(&net, sentinel, 3), ALSM_ERR_LENGTH);
    expect("outputs n = 0", alsm_outputs(&net, sentinel, 0), ALSM_ERR_LENGTH);
    checks++;
    if (sentinel[0] != 42.0f || sentinel[1] != 42.0f || sentinel[2] != 42.0f) {
        failures++;
        printf("FAIL outputs: wrote its output on an error\n");
    } else {
        printf("ok outputs untouched on error\n");
    }

    int32_t obj_sentinel = 77;
    float amb_sentinel = 77.0f;
    expect("predict NULL net", alsm_predict(NULL, &obj_sentinel, &amb_sentinel), ALSM_ERR_NULL);
    expect("predict NULL object", alsm_predict(&net, NULL, &amb_sentinel), ALSM_ERR_NULL);
    expect("predict NULL ambiguity", alsm_predict(&net, &obj_sentinel, NULL), ALSM_ERR_NULL);
    checks++;
    if (obj_sentinel != 77 || amb_sentinel != 77.0f) {
        failures++;
        printf("FAIL predict: wrote an output on an error\n");
    } else {
        printf("ok predict untouched on error\n");
    }
    expect("stats NULL net", alsm_stats(NULL, &stats), ALSM_ERR_NULL);
    expect("stats NULL out", alsm_stats(&net, NULL), ALSM_ERR_NULL);
    expect("clear_outputs NULL", alsm_clear_outputs(NULL), ALSM_ERR_NULL);

    /* Arguments that point into the state: refused before anything is read or written. */
    unsigned char *inside = (unsigned char *)&net + 64;
    uint8_t blob[ALSM_SAVE_MAX_SIZE];
    size_t written = 0;
    uint32_t sum = 0;
    expect("step sto inside the state", alsm_step(&net, (const float *)inside, 2),
           ALSM_ERR_INVALID_ARG);
    expect("outputs inside the state", alsm_outputs(&net, (float *)inside, 2),
           ALSM_ERR_INVALID_ARG);
    expect("predict object inside the state",
           alsm_predict(&net, (int32_t *)inside, &amb_sentinel), ALSM_ERR_INVALID_ARG);
    expect("predict ambiguity inside the state",
           alsm_predict(&net, &obj_sentinel, (float *)inside), ALSM_ERR_INVALID_ARG);
    expect("stats inside the state", alsm_stats(&net, (alsm_stats_t *)inside),
           ALSM_ERR_INVALID_ARG);
    expect("checksum inside the state", alsm_checksum(&net, (uint32_t *)inside),
           ALSM_ERR_INVALID_ARG);
    expect("save written inside the state",
           alsm_save(&net, blob, sizeof blob, (size_t *)inside), ALSM_ERR_INVALID_ARG);
    expect("save buf inside the state", alsm_save(&net, inside, sizeof blob, &written),
           ALSM_ERR_INVALID_ARG);
    expect("load buf inside the state", alsm_load(&net, inside, 64), ALSM_ERR_INVALID_ARG);
    /* The last byte of the state is inside it; the first byte after it is not. */
    expect("checksum at the state's last byte",
           alsm_checksum(&net, (uint32_t *)((unsigned char *)&net + sizeof net - 4)),
           ALSM_ERR_INVALID_ARG);
    expect("checksum elsewhere", alsm_checksum(&net, &sum), ALSM_OK);
    checks++;
    if (obj_sentinel != 77 || amb_sentinel != 77.0f || written != 0) {
        failures++;
        printf("FAIL aliasing: wrote an output on an error\n");
    } else {
        printf("ok outputs untouched when an argument points into the state\n");
    }

    /* Every status code has a name, and a code the library does not return one fixed text. */
    checks++;
    int named = 1;
    const int32_t codes[] = {ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_INVALID_ARG,
                             ALSM_ERR_NOT_INITIALISED, ALSM_ERR_NON_FINITE, ALSM_ERR_LENGTH,
                             ALSM_ERR_OBJECT_RANGE, ALSM_ERR_CONFIG, ALSM_ERR_BUFFER_TOO_SMALL,
                             ALSM_ERR_TRUNCATED, ALSM_ERR_BAD_MAGIC, ALSM_ERR_FORMAT_VERSION,
                             ALSM_ERR_CRC, ALSM_ERR_INCOMPATIBLE, ALSM_ERR_CORRUPT,
                             ALSM_ERR_ALIGN, ALSM_ERR_NOT_BUILT};
    const char *unknown = alsm_strerror(-1000);
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
        const char *text = alsm_strerror(codes[i]);
        if (text == NULL || text[0] == '\0' || strcmp(text, unknown) == 0)
            named = 0;
        for (size_t j = 0; j < i; j++)
            if (text != NULL && strcmp(text, alsm_strerror(codes[j])) == 0)
                named = 0;
    }
    if (!named || unknown == NULL || strcmp(unknown, "unknown status") != 0 ||
        alsm_strerror(1) != unknown || alsm_strerror(INT32_MIN) != unknown ||
        strcmp(alsm_strerror(ALSM_OK), "ok") != 0) {
        failures++;
        printf("FAIL strerror\n");
    } else {
        printf("ok strerror names every code (%s: %s)\n", "ALSM_ERR_CRC",
               alsm_strerror(ALSM_ERR_CRC));
    }

    /* A good call still works after all of that. */
    checks++;
    if (alsm_step(&net, sto, 2) != ALSM_OK || alsm_version() != ALSM_VERSION) {
        failures++;
        printf("FAIL a valid call after the bad ones\n");
    } else {
        printf("ok valid call after bad ones\n");
    }

    /* Every rule option is accepted, in both arithmetics, and the default seed is the
     * library's. */
    checks++;
    alsm_config_t ruled = cfg;
    ruled.rule = ALSM_RULE_DECAY_LEAK | ALSM_RULE_RESET_CHARGE | ALSM_RULE_NORMALISED_UPDATE |
                 ALSM_RULE_CENTRED_READOUT | ALSM_RULE_REACH_AMBIGUITY | ALSM_RULE_LEAKY_OUTPUT;
    int32_t f32_init = alsm_init(&net, &ruled);
    int32_t f32_step = alsm_step(&net, sto, 2);
    ruled.arithmetic = ALSM_ARITHMETIC_FIXED;
    int32_t fixed_init = alsm_init(&net, &ruled);
    int32_t fixed_step = alsm_step(&net, sto, 2);
    if (f32_init != ALSM_OK || f32_step != ALSM_OK || fixed_init != ALSM_OK ||
        fixed_step != ALSM_OK || cfg.seed != alsm_reservoir_seed()) {
        failures++;
        printf("FAIL rule options: init %d %d, step %d %d\n", (int)f32_init, (int)fixed_init,
               (int)f32_step, (int)fixed_step);
    } else {
        printf("ok rule options accepted\n");
    }

    printf("checks %d failed %d\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
