/*
 * A plain C peer of alsm's step, written in the style of Izhikevich's published spnet
 * code: global arrays, per-neuron parameter arrays, fan-out lists post[i][j] with their
 * weights s[i][j], and spikes pushed along them. Single precision throughout.
 *
 * It simulates the network alsm generated (read from the dump written by
 * `peer_alsm dump DIR`) on the same input stream, with alsm's step scheme:
 *   1. I = the recurrent drive of the previous step's spikes + each input channel's
 *      STO value through its synapses;
 *   2. v += 0.5 (0.04 v^2 + 5 v + 140 - u + I), twice; u += a (b v - u);
 *      v >= 30 fires: v = c, u += d;
 *   3. activation charge (eq. 1, floored at 0) and OUT += W_o column of each spike;
 *   4. the spikes are pushed along their fan-out lists into the next step's drive.
 * Unlike alsm it applies none of alsm's saturation bounds (they never bind in normal
 * dynamics), so it does slightly less work per step.
 *
 * usage: spnet_peer DIR REPS  ->  "c ns_per_step=<median> min=<min> spikes100=<n> spikes=<n>"
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAXN 1024
#define MAXF 64
#define MAXM 8
#define MAXFI 128

static int N, M, F, FI, NOBJ, NEXC;
static float rec_scale, in_scale, charge_unit, leak;
static float a[MAXN], b[MAXN], c[MAXN], d[MAXN];
static int post[MAXN][MAXF];
static float s[MAXN][MAXF];
static int in_post[MAXM][MAXFI];
static float in_q[MAXM][MAXFI];
static float v0[MAXN], u0[MAXN], wo0[MAXN][MAXM];

static float v[MAXN], u[MAXN], I[MAXN], I_next[MAXN], ach[MAXN], spiked[MAXN];
static float wo[MAXN][MAXM], out[MAXM];
static int fired[MAXN], n_fired;
static long long total_spikes;

static float *inputs;
static long steps;

static float from_bits(unsigned long x)
{
    uint32_t w = (uint32_t)x;
    float f;
    memcpy(&f, &w, sizeof f);
    return f;
}

static unsigned long rd(FILE *fp)
{
    unsigned long x;
    if (fscanf(fp, "%lu", &x) != 1) {
        fprintf(stderr, "spnet_peer: bad dump file\n");
        exit(2);
    }
    return x;
}

static long rds(FILE *fp)
{
    long x;
    if (fscanf(fp, "%ld", &x) != 1) {
        fprintf(stderr, "spnet_peer: bad dump file\n");
        exit(2);
    }
    return x;
}

static void load(const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/network.txt", dir);
    FILE *fp = fopen(path, "r");
    if (!fp) { perror(path); exit(2); }
    char magic[64];
    int version;
    if (fscanf(fp, "%63s %d", magic, &version) != 2 || strcmp(magic, "alsm-peer-dump") || version != 1) {
        fprintf(stderr, "spnet_peer: not an alsm peer dump\n");
        exit(2);
    }
    N = rds(fp); M = rds(fp); F = rds(fp); FI = rds(fp); NOBJ = rds(fp); NEXC = rds(fp);
    if (N > MAXN || M > MAXM || F > MAXF || FI > MAXFI || NOBJ > M) {
        fprintf(stderr, "spnet_peer: sizes too large\n");
        exit(2);
    }
    rec_scale = from_bits(rd(fp)); in_scale = from_bits(rd(fp));
    charge_unit = from_bits(rd(fp)); leak = from_bits(rd(fp));
    float pe[4], pi[4];
    for (int k = 0; k < 4; k++) pe[k] = from_bits(rd(fp));
    for (int k = 0; k < 4; k++) pi[k] = from_bits(rd(fp));
    for (int i = 0; i < N; i++) {
        const float *p = i < NEXC ? pe : pi;
        a[i] = p[0]; b[i] = p[1]; c[i] = p[2]; d[i] = p[3];
    }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < F; j++) {
            post[i][j] = (int)rds(fp);
            s[i][j] = from_bits(rd(fp));
        }
    for (int k = 0; k < M; k++)
        for (int j = 0; j < FI; j++) {
            in_post[k][j] = (int)rds(fp);
            in_q[k][j] = (float)rds(fp);
        }
    for (int i = 0; i < N; i++) v0[i] = from_bits(rd(fp));
    for (int i = 0; i < N; i++) u0[i] = from_bits(rd(fp));
    for (int i = 0; i < N; i++)
        for (int k = 0; k < M; k++) wo0[i][k] = from_bits(rd(fp));
    fclose(fp);

    snprintf(path, sizeof path, "%s/inputs.f32", dir);
    fp = fopen(path, "rb");
    if (!fp) { perror(path); exit(2); }
    fseek(fp, 0, SEEK_END);
    long bytes = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    steps = bytes / (long)(sizeof(float) * NOBJ);
    inputs = malloc((size_t)bytes);
    if (!inputs || fread(inputs, 1, (size_t)bytes, fp) != (size_t)bytes) {
        fprintf(stderr, "spnet_peer: cannot read inputs\n");
        exit(2);
    }
    fclose(fp);
}

static void reset(void)
{
    memcpy(v, v0, sizeof v);
    memcpy(u, u0, sizeof u);
    memcpy(wo, wo0, sizeof wo);
    memset(I_next, 0, sizeof I_next);
    memset(ach, 0, sizeof ach);
    memset(out, 0, sizeof out);
    total_spikes = 0;
}

static void step(const float *sto)
{
    int i, j, k;
    for (i = 0; i < N; i++) { I[i] = I_next[i]; I_next[i] = 0.0f; }
    for (k = 0; k < NOBJ; k++) {
        float per_level = sto[k] * in_scale;
        for (j = 0; j < FI; j++) I[in_post[k][j]] += in_q[k][j] * per_level;
    }
    for (i = 0; i < N; i++) {
        v[i] += 0.5f * ((0.04f * v[i] + 5.0f) * v[i] + 140.0f - u[i] + I[i]);
        v[i] += 0.5f * ((0.04f * v[i] + 5.0f) * v[i] + 140.0f - u[i] + I[i]);
        u[i] += a[i] * (b[i] * v[i] - u[i]);
    }
    n_fired = 0;
    for (i = 0; i < N; i++) {
        spiked[i] = 0.0f;
        if (v[i] >= 30.0f) {
            v[i] = c[i];
            u[i] += d[i];
            spiked[i] = 1.0f;
            fired[n_fired++] = i;
        }
    }
    for (i = 0; i < N; i++) {
        ach[i] = ach[i] + charge_unit * spiked[i] - leak;
        if (ach[i] < 0.0f) ach[i] = 0.0f;
    }
    for (j = 0; j < n_fired; j++) {
        i = fired[j];
        for (k = 0; k < M; k++) out[k] += wo[i][k];
        for (k = 0; k < F; k++) I_next[post[i][k]] += s[i][k];
    }
    total_spikes += n_fired;
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static int cmp_double(const void *x, const void *y)
{
    double p = *(const double *)x, q = *(const double *)y;
    return (p > q) - (p < q);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: spnet_peer DIR [REPS]\n");
        return 2;
    }
    int reps = argc > 2 ? atoi(argv[2]) : 5;
    if (reps < 1) reps = 1;
    load(argv[1]);
    double times[64];
    long long spikes100 = 0;
    if (reps > 64) reps = 64;
    for (int r = 0; r < reps; r++) {
        reset();
        for (long t = 0; t < 100 && t < steps; t++) step(inputs + t * NOBJ);
        spikes100 = total_spikes;
        double t0 = now_ns();
        for (long t = 100; t < steps; t++) step(inputs + t * NOBJ);
        times[r] = (now_ns() - t0) / (double)(steps - 100);
    }
    float checksum = 0.0f;
    for (int k = 0; k < M; k++) checksum += out[k];
    qsort(times, (size_t)reps, sizeof times[0], cmp_double);
    printf("c ns_per_step=%.1f min=%.1f spikes100=%lld spikes=%lld out=%g\n", times[reps / 2], times[0],
           spikes100, total_spikes, (double)checksum);
    return 0;
}
