/* The safe step through the C ABI, timed (a benchmark program, not a test):
 * the UR5e with 0.1 kg·m² armature, GIC-2 (100, 100, 50), UR's limits,
 * 500 Hz, a moving target, 64 states cycled; the median over 9 rounds of
 * 20000 steps (or ROUNDS and STEPS from the command line; under
 * valgrind --tool=callgrind the difference of two STEPS gives the
 * instructions per step). Its Rust twin is `cargo run --release -p gic-capi --example
 * rust_step_bench` (the same loop on the library directly).
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gic.h"

#define STATES 64
#define MAX_ROUNDS 64

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    /* step_bench [ROUNDS [STEPS]]: 9 rounds of 20000 steps by default. */
    const int ROUNDS = argc > 1 ? atoi(argv[1]) : 9, STEPS = argc > 2 ? atoi(argv[2]) : 20000;
    if (ROUNDS < 1 || ROUNDS > MAX_ROUNDS || STEPS < 1) return 2;
    GicError err;
    GicArm *arm = NULL;
    GicLaw *law = NULL;
    GicLimits *limits = NULL;
    GicSafe *safe = NULL;
    const double armature[6] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double qt[6] = {0.3, -0.6, 0.5, 0.5, -0.6, 0.1};
    const double v[6] = {0.01, 0.02, -0.01, 0.05, -0.02, 0.03}, a[6] = {0.1, 0, 0, 0, 0.1, 0};
    if (gic_arm_ur5e(&arm, &err) || gic_arm_set_armature(arm, armature, 6, &err) ||
        gic_law_new_isotropic(GIC_LAW_GIC2, 100, 100, 50, &law, &err) || gic_limits_ur5e(&limits, &err) ||
        gic_safe_new(law, limits, 0.002, arm, &safe, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    double pose[16];
    GicTarget target;
    gic_arm_forward_kinematics(arm, qt, 6, pose, &err);
    gic_target_from_pose(pose, v, a, &target, &err);
    double q[STATES][6], qd[STATES][6];
    for (int k = 0; k < STATES; ++k)
        for (int j = 0; j < 6; ++j) {
            q[k][j] = 0.2 * (j + 1) - 0.6 + 0.01 * k;
            qd[k][j] = 0.05 * ((k + j) % 5) - 0.1;
        }
    double rounds[MAX_ROUNDS], sink = 0.0;
    for (int r = 0; r < ROUNDS; ++r) {
        double t0 = now();
        for (int i = 0; i < STEPS; ++i) {
            GicSafeStep s;
            if (gic_safe_step(safe, q[i % STATES], qd[i % STATES], 6, &target, &s, &err) != GIC_OK) return 1;
            sink += s.tau[0];
        }
        rounds[r] = (now() - t0) / STEPS * 1e9;
    }
    qsort(rounds, ROUNDS, sizeof rounds[0], cmp);
    printf("safe step through the C ABI: median %.0f ns (min %.0f, max %.0f) over %d rounds of %d steps [%g]\n",
           rounds[ROUNDS / 2], rounds[0], rounds[ROUNDS - 1], ROUNDS, STEPS, sink > 0 ? 1.0 : 0.0);
    gic_safe_free(safe);
    gic_limits_free(limits);
    gic_law_free(law);
    gic_arm_free(arm);
    return 0;
}
