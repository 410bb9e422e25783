/* Bit equality of the C ABI with the Rust library: recomputes, through
 * gic.h, every record of tests/data/rust_fixture.txt (written by
 * `cargo run --release -p gic-capi --example capi_fixture`, the library's
 * numbers without the ABI) and compares the IEEE-754 bits: FK, J_b, M, G,
 * the three plain laws' torques and four safe steps of each law (torque,
 * command, tank), on the UR5e (6 joints) and the Panda URDF (7 joints).
 *
 *   fixture FIXTURE PANDA_URDF
 */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "gic.h"

static FILE *fixture;
static int records, mismatches;

/* Reads the next record, which must be `name` with `n` values, and compares bits. */
static void expect(const char *name, const double *got, size_t n) {
    char have[32];
    size_t count;
    if (fscanf(fixture, "%31s %zu", have, &count) != 2 || strcmp(have, name) != 0 || count != n) {
        fprintf(stderr, "record %d: expected %s with %zu values, found %s\n", records, name, n, have);
        ++mismatches;
        return;
    }
    for (size_t i = 0; i < n; ++i) {
        uint64_t want, bits;
        if (fscanf(fixture, "%" SCNx64, &want) != 1) {
            fprintf(stderr, "record %d (%s): truncated\n", records, name);
            ++mismatches;
            return;
        }
        memcpy(&bits, &got[i], sizeof bits);
        if (bits != want) {
            double w;
            memcpy(&w, &want, sizeof w);
            fprintf(stderr, "record %d (%s) entry %zu: C ABI %.17g, Rust %.17g\n", records, name, i, got[i], w);
            ++mismatches;
        }
    }
    ++records;
}

#define CHECK(call)                                                                                          \
    do {                                                                                                     \
        GicStatus s_ = (call);                                                                               \
        if (s_ != GIC_OK) {                                                                                  \
            fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, gic_status_name((int32_t)s_), err.message); \
            return 1;                                                                                        \
        }                                                                                                    \
    } while (0)

/* The records of one arm, in capi_fixture.rs's order. */
static int arm_records(GicArm *arm, GicLimits *limits, double period, size_t n, const double *q, const double *qd,
                       const double *q_target) {
    GicError err;
    GicTarget target;
    const double velocity[6] = {0.01, 0.02, -0.01, 0.05, -0.02, 0.03};
    const double acceleration[6] = {0.1, 0.0, 0.0, 0.0, 0.1, 0.0};
    double pose[16];
    CHECK(gic_arm_forward_kinematics(arm, q_target, n, pose, &err));
    CHECK(gic_target_from_pose(pose, velocity, acceleration, &target, &err));
    expect("target", target.pose, 16);
    for (int k = 0; k < 2; ++k) {
        double jb[42], m[49], g[7];
        CHECK(gic_arm_forward_kinematics(arm, q + k * n, n, pose, &err));
        expect("fk", pose, 16);
        CHECK(gic_arm_body_jacobian(arm, q + k * n, n, jb, 42, &err));
        expect("jb", jb, 6 * n);
        CHECK(gic_arm_mass_matrix(arm, q + k * n, n, m, 49, &err));
        expect("m", m, n * n);
        CHECK(gic_arm_gravity(arm, q + k * n, n, g, 7, &err));
        expect("g", g, n);
    }
    for (uint32_t kind = 1; kind <= 3; ++kind) {
        GicLaw *law = NULL;
        CHECK(gic_law_new_isotropic(kind, 100.0, 100.0, 50.0, &law, &err));
        for (int k = 0; k < 2; ++k) {
            double tau[7];
            CHECK(gic_law_torque(law, arm, q + k * n, qd + k * n, n, &target, tau, 7, &err));
            expect("law", tau, n);
        }
        gic_law_free(law);
    }
    for (uint32_t kind = 1; kind <= 3; ++kind) {
        GicLaw *law = NULL;
        GicSafe *safe = NULL;
        CHECK(gic_law_new_isotropic(kind, 100.0, 100.0, 50.0, &law, &err));
        CHECK(gic_safe_new(law, limits, period, arm, &safe, &err));
        gic_law_free(law);
        for (int i = 0; i < 4; ++i) {
            GicSafeStep step;
            CHECK(gic_safe_step(safe, q + (i % 2) * n, qd + (i % 2) * n, n, &target, &step, &err));
            expect("tau", step.tau, n);
            expect("command", step.command, n);
            expect("tank", &step.tank, 1);
        }
        gic_safe_free(safe);
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s FIXTURE PANDA_URDF\n", argv[0]);
        return 2;
    }
    fixture = fopen(argv[1], "r");
    if (!fixture) {
        perror(argv[1]);
        return 2;
    }
    GicError err;
    GicArm *ur5e = NULL, *panda = NULL;
    GicLimits *ur5e_limits = NULL, *panda_limits = NULL;
    const double armature[7] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double rate[7] = {1000, 1000, 1000, 1000, 1000, 1000, 1000};

    const double q6[12] = {0.2, -0.5, 0.4, 0.6, -0.5, 0.2, 0.1, -1.2, 1.4, -1.6, -1.4, 0.3};
    const double qd6[12] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0, 0, 0, 0, 0, 0};
    const double t6[6] = {0.3, -0.6, 0.5, 0.5, -0.6, 0.1};
    CHECK(gic_arm_ur5e(&ur5e, &err));
    CHECK(gic_arm_set_armature(ur5e, armature, 6, &err));
    CHECK(gic_limits_ur5e(&ur5e_limits, &err));
    if (arm_records(ur5e, ur5e_limits, 0.002, 6, q6, qd6, t6)) return 1;

    const double q7[14] = {0.0, -0.785, 0.0, -2.356, -0.5, 1.571, 0.785, 0.2, -0.5, 0.1, -2.0, -0.4, 1.8, 0.5};
    const double qd7[14] = {0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.1, 0, 0, 0, 0, 0, 0, 0};
    const double t7[7] = {0.1, -0.685, 0.1, -2.256, -0.4, 1.671, 0.885};
    CHECK(gic_arm_from_urdf_file(argv[2], "panda_link0", "panda_link8", &panda, &err));
    CHECK(gic_arm_set_armature(panda, armature, 7, &err));
    CHECK(gic_limits_from_arm(panda, &panda_limits, &err));
    CHECK(gic_limits_set_torque_rate(panda_limits, rate, 7, &err));
    if (arm_records(panda, panda_limits, 0.001, 7, q7, qd7, t7)) return 1;

    char extra[32];
    if (fscanf(fixture, "%31s", extra) == 1) {
        fprintf(stderr, "the fixture has records the test does not compute (%s ...)\n", extra);
        ++mismatches;
    }
    fclose(fixture);
    gic_arm_free(ur5e);
    gic_arm_free(panda);
    gic_limits_free(ur5e_limits);
    gic_limits_free(panda_limits);
    printf("fixture: %d records through the C ABI, %d mismatched bits\n", records, mismatches);
    return mismatches == 0 && records == 102 ? 0 : 1;
}
