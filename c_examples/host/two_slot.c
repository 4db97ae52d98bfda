/*
 * The two-slot, power-safe way to keep the learned state in flash, run on the host against
 * a simulated NOR flash that can lose power after any byte.
 *
 *   save:    alsm_save into RAM; erase the slot NOT holding the newest state; program the
 *            blob; verify it (read back and compare); then switch: program the slot header
 *            {sequence + 1, ~(sequence + 1)} last. Until that header is complete, boot still
 *            picks the old slot.
 *   restore: take the slots whose header is consistent, newest sequence first, and
 *            alsm_load each until one loads. alsm_load checks the magic, version, length and
 *            CRC-32, so a torn blob is refused and the other slot is used.
 *
 * The program saves state A, then saves state B once for every power-cut point (every
 * STRIDE-th byte operation of the erase + program + verify + switch, and the last ones),
 * "reboots" and restores. Each restore must give exactly A or B, never anything else, and
 * the uninterrupted save must give B. Exit status 0 when that holds.
 *
 * Build: cc -std=c99 -Wall -Wextra -Wpedantic -Werror -Iinclude two_slot.c libalsm.a
 *        -Wl,--gc-sections
 */
#include "alsm.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HEADER_SIZE 8u
#define SLOT_SIZE (HEADER_SIZE + ALSM_SAVE_MAX_SIZE)

/* ---- a simulated NOR flash: erase sets bytes to 0xFF, programming can only clear bits ---- */
static uint8_t flash[2][SLOT_SIZE];
static long power_budget = -1; /* byte operations left before the power fails; -1: never */
static long operations = 0;    /* byte operations done in this save */

static int spend(void) {
    operations++;
    if (power_budget == 0) {
        return -1; /* power lost */
    }
    if (power_budget > 0) {
        power_budget--;
    }
    return 0;
}

static int flash_erase(int slot) {
    for (size_t i = 0; i < SLOT_SIZE; i++) {
        if (spend() != 0) {
            return -1;
        }
        flash[slot][i] = 0xFF;
    }
    return 0;
}

static int flash_program(int slot, size_t offset, const uint8_t *data, size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (spend() != 0) {
            /* The byte being programmed when the power fails is torn: some bits only. */
            flash[slot][offset + i] &= (uint8_t)(data[i] | 0x5A);
            return -1;
        }
        flash[slot][offset + i] &= data[i];
    }
    return 0;
}

/* ---- the pattern ---- */
static uint32_t get_u32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_u32(uint8_t *p, uint32_t x) {
    p[0] = (uint8_t)x;
    p[1] = (uint8_t)(x >> 8);
    p[2] = (uint8_t)(x >> 16);
    p[3] = (uint8_t)(x >> 24);
}

/* A slot's header is valid when its second word is the complement of its first. */
static int slot_sequence(int slot, uint32_t *seq) {
    uint32_t s = get_u32(flash[slot]);
    uint32_t check = get_u32(flash[slot] + 4);
    if (check != (uint32_t)~s) {
        return -1;
    }
    *seq = s;
    return 0;
}

/* The slot to try first (newest valid header), or -1 if neither header is valid. */
static int newest_slot(uint32_t *seq) {
    uint32_t s0 = 0, s1 = 0;
    int v0 = slot_sequence(0, &s0) == 0;
    int v1 = slot_sequence(1, &s1) == 0;
    if (v0 && v1) {
        /* Wrap-around compare: s1 is newer if it is ahead of s0 by less than 2^31. */
        int one_newer = (int32_t)(s1 - s0) > 0;
        *seq = one_newer ? s1 : s0;
        return one_newer ? 1 : 0;
    }
    if (v0) {
        *seq = s0;
        return 0;
    }
    if (v1) {
        *seq = s1;
        return 1;
    }
    return -1;
}

static uint8_t blob[ALSM_SAVE_MAX_SIZE];

/* Saves `net` into the slot not holding the newest state. 0, or -1 if the power failed. */
static int save_state(const alsm_t *net) {
    size_t len = 0;
    if (alsm_save(net, blob, sizeof blob, &len) != ALSM_OK) {
        return -2;
    }
    uint32_t seq = 0;
    int newest = newest_slot(&seq);
    int slot = newest == 0 ? 1 : 0;
    uint32_t next = newest < 0 ? 1u : seq + 1u;
    if (flash_erase(slot) != 0 || flash_program(slot, HEADER_SIZE, blob, len) != 0) {
        return -1;
    }
    /* Verify: read the blob back; real firmware would also retry or mark the page bad. */
    for (size_t i = 0; i < len; i++) {
        if (spend() != 0) {
            return -1;
        }
        if (flash[slot][HEADER_SIZE + i] != blob[i]) {
            return -3;
        }
    }
    /* Switch: the header makes the new slot the newest. */
    uint8_t header[HEADER_SIZE];
    put_u32(header, next);
    put_u32(header + 4, ~next);
    return flash_program(slot, 0, header, HEADER_SIZE);
}

/* Restores the newest slot that loads. ALSM_OK, or the last alsm_load error. */
static int restore_state(alsm_t *net) {
    uint32_t seq = 0;
    int first = newest_slot(&seq);
    if (first < 0) {
        return ALSM_ERR_BAD_MAGIC;
    }
    int rc = alsm_load(net, flash[first] + HEADER_SIZE, ALSM_SAVE_MAX_SIZE);
    if (rc == ALSM_OK) {
        return rc;
    }
    uint32_t other_seq = 0;
    int other = 1 - first;
    if (slot_sequence(other, &other_seq) != 0) {
        return rc;
    }
    return alsm_load(net, flash[other] + HEADER_SIZE, ALSM_SAVE_MAX_SIZE);
}

/* ---- the power-loss experiment ---- */
static alsm_t net, restored;
static uint8_t blob_a[ALSM_SAVE_MAX_SIZE], blob_b[ALSM_SAVE_MAX_SIZE], check[ALSM_SAVE_MAX_SIZE];
static uint8_t flash_after_a[2][SLOT_SIZE];
static size_t len_a, len_b;

static void learn(alsm_t *n, int steps, float drive) {
    const float sto[3] = {drive, -drive / 3.0f, 40.0f};
    if (alsm_set_target(n, 0) != ALSM_OK) {
        exit(10);
    }
    for (int k = 0; k < steps; k++) {
        if (alsm_step(n, sto, 3) != ALSM_OK) {
            exit(11);
        }
    }
    if (alsm_reward(n, ALSM_REWARD_AUTO, 0) != ALSM_OK) {
        exit(12);
    }
}

int main(int argc, char **argv) {
    long stride = argc > 1 ? atol(argv[1]) : 97;
    if (stride < 1) {
        stride = 1;
    }
    alsm_config_t cfg;
    if (alsm_config_default(&cfg) != ALSM_OK) {
        return 2;
    }
    cfg.n_objects = 3;
    if (alsm_init(&net, &cfg) != ALSM_OK) {
        return 3;
    }
    memset(flash, 0xFF, sizeof flash);

    learn(&net, 400, 300.0f);
    if (save_state(&net) != 0 || alsm_save(&net, blob_a, sizeof blob_a, &len_a) != ALSM_OK) {
        return 4;
    }
    memcpy(flash_after_a, flash, sizeof flash);
    learn(&net, 400, 250.0f);
    if (alsm_save(&net, blob_b, sizeof blob_b, &len_b) != ALSM_OK) {
        return 5;
    }
    if (len_a == len_b && memcmp(blob_a, blob_b, len_a) == 0) {
        return 6; /* the two states must differ, or the test shows nothing */
    }

    /* Count the byte operations of one uninterrupted save. */
    operations = 0;
    power_budget = -1;
    if (save_state(&net) != 0) {
        return 7;
    }
    long total = operations;

    long cuts = 0, got_old = 0, got_new = 0;
    for (long budget = 0; budget <= total;) {
        memcpy(flash, flash_after_a, sizeof flash);
        operations = 0;
        power_budget = budget;
        int rc = save_state(&net);
        power_budget = -1;
        if (budget == total && rc != 0) {
            fprintf(stderr, "uninterrupted save failed: %d\n", rc);
            return 8;
        }
        /* Reboot: a fresh, zeroed state, and restore from flash. */
        memset(&restored, 0, sizeof restored);
        int lr = restore_state(&restored);
        size_t len = 0;
        if (lr != ALSM_OK || alsm_save(&restored, check, sizeof check, &len) != ALSM_OK) {
            fprintf(stderr, "cut at %ld of %ld: nothing restored (%d)\n", budget, total, lr);
            return 9;
        }
        if (len == len_a && memcmp(check, blob_a, len) == 0) {
            got_old++;
        } else if (len == len_b && memcmp(check, blob_b, len) == 0) {
            got_new++;
        } else {
            fprintf(stderr, "cut at %ld of %ld: restored a third state\n", budget, total);
            return 10;
        }
        if (budget == total && got_new == 0) {
            return 11;
        }
        cuts++;
        /* Every stride-th cut, and every one of the last 16 (the switch). */
        if (budget + stride + 16 > total) {
            budget = budget + 1 > total - 16 ? budget + 1 : total - 16;
        } else {
            budget += stride;
        }
    }
    printf("two_slot: %ld power cuts over %ld byte operations: %ld restored the old state, "
           "%ld the new one, 0 anything else\n",
           cuts, total, got_old, got_new);
    return got_old > 0 && got_new > 0 ? 0 : 12;
}
