/*
 * Learns a synthetic two-object reaching task through the C ABI and prints its
 * predictions. The hand closes on one object with a bell-shaped speed while it moves
 * slightly away from the other; the network learns from the automatic end-of-reach
 * reward, then predicts reaches it is not told the answer to.
 *
 * Output: one line per test reach, "test <i> object <k> predicted <p> ambiguity <a>",
 * then "correct <c> of <n>". Exit status 0 unless a call failed.
 */
#include <stdio.h>
#include "alsm.h"

#define REACH_STEPS 1000 /* 1 s reaches at 1 ms per step */
#define LEARN_REACHES 120
#define TEST_REACHES 20

static alsm_t net; /* the caller places the state */

/* Closing speed (px/s) at step s of a reach: a smooth bell peaking at 300 px/s. */
static float bell(int s)
{
    float x = (float)s / (float)REACH_STEPS;
    return 300.0f * 16.0f * x * x * (1.0f - x) * (1.0f - x);
}

static int check(int32_t status, const char *what)
{
    if (status != ALSM_OK) {
        printf("%s failed: %d\n", what, (int)status);
        return 1;
    }
    return 0;
}

static int reach(int object)
{
    for (int s = 0; s < REACH_STEPS; s++) {
        float sto[2];
        sto[object] = bell(s);
        sto[1 - object] = -0.3f * bell(s);
        if (check(alsm_step(&net, sto, 2), "alsm_step"))
            return 1;
    }
    return 0;
}

int main(void)
{
    alsm_config_t cfg;
    if (check(alsm_config_default(&cfg), "alsm_config_default"))
        return 1;
    cfg.n_objects = 2;
    cfg.seed = 7;
    cfg.lr_setting = 6; /* R6: LR from Omega(OUT) */
    cfg.cl_setting = 6; /* L6: CL from Omega(OUT) */
    if (check(alsm_init(&net, &cfg), "alsm_init"))
        return 1;

    for (int r = 0; r < LEARN_REACHES; r++) {
        int object = r % 2;
        if (check(alsm_set_target(&net, object), "alsm_set_target") || reach(object) ||
            check(alsm_reward(&net, ALSM_REWARD_AUTO, object), "alsm_reward"))
            return 1;
    }

    int correct = 0;
    if (check(alsm_set_target(&net, ALSM_TARGET_UNKNOWN), "alsm_set_target"))
        return 1;
    for (int r = 0; r < TEST_REACHES; r++) {
        /* Thue-Morse order: both objects, never a simple alternation to latch on to. */
        int object = "01101001100101101001"[r] - '0';
        int32_t predicted = -1;
        float ambiguity = -1.0f;
        if (check(alsm_clear_outputs(&net), "alsm_clear_outputs") || reach(object) ||
            check(alsm_predict(&net, &predicted, &ambiguity), "alsm_predict"))
            return 1;
        printf("test %d object %d predicted %d ambiguity %.2f\n", r, object, (int)predicted,
               (double)ambiguity);
        correct += predicted == object;
    }
    printf("correct %d of %d\n", correct, TEST_REACHES);
    return 0;
}
