/* Hostile inputs through the C ABI, meant to run under AddressSanitizer and
 * UndefinedBehaviorSanitizer (gcc -fsanitize=address,undefined): NULL
 * pointers in every position, wrong joint counts (0 to SIZE_MAX), NaN and
 * ±inf in every entry, huge and subnormal values, non-orthogonal and
 * reflected targets, bad gains, limits, periods, kinds, strings and files,
 * and a random mix of all of them. Each case checks the returned code, that
 * the GicError agrees with it and holds a NUL-terminated message (empty on
 * success), and that a successful step is finite and within the limits.
 * Every handle is freed (LeakSanitizer checks at exit).
 *
 *   hostile PANDA_URDF
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "gic.h"

static int cases, failures;
static GicError err;

/* strnlen is POSIX, not C99. */
static size_t bounded_len(const char *s, size_t max) {
    size_t n = 0;
    while (n < max && s[n] != 0) ++n;
    return n;
}

static void check_at(int line, GicStatus got, GicStatus want) {
    ++cases;
    size_t len = bounded_len(err.message, GIC_ERROR_MESSAGE_LEN);
    int ok = got == want && err.status == got && len < GIC_ERROR_MESSAGE_LEN &&
             (got == GIC_OK ? len == 0 : len > 0);
    if (!ok) {
        ++failures;
        if (failures <= 20)
            fprintf(stderr, "line %d: got %s (err %s, \"%.200s\"), want %s\n", line,
                    gic_status_name((int32_t)got), gic_status_name((int32_t)err.status),
                    len < GIC_ERROR_MESSAGE_LEN ? err.message : "(not terminated)", gic_status_name((int32_t)want));
    }
}
#define CHECK(call, want) check_at(__LINE__, (call), (want))

static void claim_at(int line, int cond, const char *what) {
    ++cases;
    if (!cond) {
        ++failures;
        if (failures <= 20) fprintf(stderr, "line %d: %s\n", line, what);
    }
}
#define CLAIM(cond) claim_at(__LINE__, (cond), #cond)

/* A tiny deterministic generator (xorshift64*). */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t next_u64(void) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1Dull;
}

static const double torque_limit[6] = {150, 150, 150, 28, 28, 28};

static int within_limits(const GicSafeStep *s, size_t n) {
    for (size_t j = 0; j < n; ++j)
        if (!isfinite(s->tau[j]) || !isfinite(s->command[j]) || fabs(s->tau[j]) > torque_limit[j]) return 0;
    return isfinite(s->tank) && s->tank >= 0.0;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s PANDA_URDF\n", argv[0]);
        return 2;
    }
    const double hostile[] = {NAN, -NAN, INFINITY, -INFINITY};
    const double huge[] = {1e300, -1e300, DBL_MAX, -DBL_MAX, 1e-310, -1e-310, 5e-324, 1e15, -1e15};
    const size_t bad_n[] = {0, 1, 5, 8, 100, SIZE_MAX};
    const double armature[7] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double q[6] = {0.2, -0.5, 0.4, 0.6, -0.5, 0.2}, qd[6] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
    double buf[64];
    size_t n_out;

    /* ---- handles, good ones first ---- */
    GicArm *arm = NULL, *bare = NULL, *panda = NULL, *tmp_arm = (GicArm *)0;
    GicLaw *law = NULL, *tmp_law = NULL;
    GicLimits *limits = NULL, *panda_limits = NULL, *tmp_limits = NULL;
    GicSafe *safe = NULL, *tmp_safe = NULL;
    GicPlant *plant = NULL, *tmp_plant = NULL;
    CHECK(gic_arm_ur5e(&arm, &err), GIC_OK);
    CHECK(gic_arm_ur5e(&bare, &err), GIC_OK);
    CHECK(gic_arm_set_armature(arm, armature, 6, &err), GIC_OK);
    CHECK(gic_arm_from_urdf_file(argv[1], "panda_link0", "panda_link8", &panda, &err), GIC_OK);
    CHECK(gic_law_new_isotropic(GIC_LAW_GIC2, 100, 100, 50, &law, &err), GIC_OK);
    CHECK(gic_limits_ur5e(&limits, &err), GIC_OK);
    CHECK(gic_limits_from_arm(panda, &panda_limits, &err), GIC_OK);
    CHECK(gic_safe_new(law, limits, 0.002, arm, &safe, &err), GIC_OK);
    CHECK(gic_plant_new(arm, q, 6, &plant, &err), GIC_OK);

    GicTarget target, t;
    CHECK(gic_arm_forward_kinematics(arm, q, 6, buf, &err), GIC_OK);
    CHECK(gic_target_from_pose(buf, NULL, NULL, &target, &err), GIC_OK);
    GicSafeStep step;

    /* ---- NULL pointers, in every position ---- */
    CHECK(gic_arm_ur5e(NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_from_urdf(NULL, "a", "b", &tmp_arm, &err), GIC_ERROR_NULL_POINTER);
    CLAIM(tmp_arm == NULL);
    CHECK(gic_arm_from_urdf("<robot/>", NULL, "b", &tmp_arm, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_from_urdf("<robot/>", "a", NULL, &tmp_arm, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_from_urdf("<robot/>", "a", "b", NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_from_urdf_file(NULL, "a", "b", &tmp_arm, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_clone(NULL, &tmp_arm, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_clone(arm, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_joint_count(NULL, &n_out, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_joint_count(arm, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_set_armature(NULL, armature, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_set_armature(arm, NULL, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_set_payload(NULL, 1.0, buf, buf, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_set_payload(arm, 1.0, NULL, buf, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_set_payload(arm, 1.0, buf, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_forward_kinematics(NULL, q, 6, buf, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_forward_kinematics(arm, NULL, 6, buf, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_forward_kinematics(arm, q, 6, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_body_jacobian(arm, NULL, 6, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_body_jacobian(arm, q, 6, NULL, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_mass_matrix(arm, q, 6, NULL, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_gravity(arm, q, 6, NULL, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_arm_gravity(NULL, q, 6, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_target_from_pose(NULL, NULL, NULL, &t, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_target_from_pose(target.pose, NULL, NULL, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_target_from_position_quaternion(NULL, buf, NULL, NULL, &t, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_target_from_position_quaternion(buf, NULL, NULL, NULL, &t, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_new(GIC_LAW_GIC1, NULL, buf, buf, &tmp_law, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_new(GIC_LAW_GIC1, buf, NULL, buf, &tmp_law, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_new(GIC_LAW_GIC1, buf, buf, NULL, &tmp_law, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_new_isotropic(GIC_LAW_GIC1, 1, 1, 1, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_set_null_space_damping(NULL, 1.0, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_clone(NULL, &tmp_law, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(NULL, arm, q, qd, 6, &target, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(law, NULL, q, qd, 6, &target, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(law, arm, NULL, qd, 6, &target, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(law, arm, q, NULL, 6, &target, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(law, arm, q, qd, 6, NULL, buf, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_law_torque(law, arm, q, qd, 6, &target, NULL, 64, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_ur5e(NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_new(NULL, torque_limit, 6, &tmp_limits, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_new(torque_limit, NULL, 6, &tmp_limits, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_from_arm(NULL, &tmp_limits, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_set_torque_rate(NULL, buf, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_set_torque_rate(limits, NULL, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_set_joint_ranges(limits, NULL, buf, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_set_joint_ranges(limits, buf, NULL, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_torque(NULL, buf, 6, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_limits_clone(NULL, &tmp_limits, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_new(NULL, limits, 0.002, arm, &tmp_safe, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_new(law, NULL, 0.002, arm, &tmp_safe, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_new(law, limits, 0.002, NULL, &tmp_safe, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_new(law, limits, 0.002, arm, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_step(NULL, q, qd, 6, &target, &step, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_step(safe, NULL, qd, 6, &target, &step, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_step(safe, q, NULL, 6, &target, &step, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_step(safe, q, qd, 6, NULL, &step, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_step(safe, q, qd, 6, &target, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_law(NULL, law, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_law(safe, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_sampling_margin(NULL, 1.0, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_tank_reserve(NULL, 1.0, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_initial_torque(NULL, GIC_INITIAL_TORQUE_ZERO, NULL, 0, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_set_initial_torque(safe, GIC_INITIAL_TORQUE_GIVEN, NULL, 6, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_reset(NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_joint_count(NULL, &n_out, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_joint_count(safe, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_safe_stiffness_scale(safe, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_new(NULL, q, 6, &tmp_plant, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_new(arm, NULL, 6, &tmp_plant, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_new(arm, q, 6, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_step(NULL, buf, 6, 0.001, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_step(plant, NULL, 6, 0.001, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_set_torque_limits(plant, NULL, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_set_gravity_compensation(NULL, 1, &err), GIC_ERROR_NULL_POINTER);
    CHECK(gic_plant_state(NULL, buf, buf, 6, NULL, &err), GIC_ERROR_NULL_POINTER);
    /* NULL error buffers and NULL frees are fine. */
    claim_at(__LINE__, gic_safe_step(safe, q, qd, 6, &target, &step, NULL) == GIC_OK, "step with err NULL");
    claim_at(__LINE__, gic_safe_step(NULL, q, qd, 6, &target, &step, NULL) == GIC_ERROR_NULL_POINTER,
             "NULL step with err NULL");
    gic_arm_free(NULL);
    gic_law_free(NULL);
    gic_limits_free(NULL);
    gic_safe_free(NULL);
    gic_plant_free(NULL);
    CHECK(gic_safe_reset(safe, &err), GIC_OK);

    /* ---- wrong joint counts, never read past ---- */
    for (size_t k = 0; k < sizeof bad_n / sizeof bad_n[0]; ++k) {
        size_t n = bad_n[k];
        CHECK(gic_safe_step(safe, q, qd, n, &target, &step, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_forward_kinematics(arm, q, n, buf, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_body_jacobian(arm, q, n, buf, 64, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_mass_matrix(arm, q, n, buf, 64, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_gravity(arm, q, n, buf, 64, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_set_armature(arm, armature, n, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_law_torque(law, arm, q, qd, n, &target, buf, 64, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_limits_new(torque_limit, torque_limit, n, &tmp_limits, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_limits_set_torque_rate(limits, buf, n, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_limits_set_joint_ranges(limits, buf, buf, n, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_safe_set_initial_torque(safe, GIC_INITIAL_TORQUE_GIVEN, buf, n, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_plant_new(arm, q, n, &tmp_plant, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_plant_step(plant, buf, n, 0.001, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_plant_state(plant, buf, buf, n, NULL, &err), GIC_ERROR_WRONG_DOF);
    }
    /* Handles of different joint counts. */
    CHECK(gic_safe_new(law, panda_limits, 0.001, arm, &tmp_safe, &err), GIC_ERROR_WRONG_DOF);
    CHECK(gic_plant_set_torque_limits(plant, panda_limits, &err), GIC_ERROR_WRONG_DOF);
    /* Buffers too small. */
    CHECK(gic_arm_body_jacobian(arm, q, 6, buf, 35, &err), GIC_ERROR_BUFFER_TOO_SMALL);
    CHECK(gic_arm_mass_matrix(arm, q, 6, buf, 35, &err), GIC_ERROR_BUFFER_TOO_SMALL);
    CHECK(gic_arm_gravity(arm, q, 6, buf, 5, &err), GIC_ERROR_BUFFER_TOO_SMALL);
    CHECK(gic_law_torque(law, arm, q, qd, 6, &target, buf, 0, &err), GIC_ERROR_BUFFER_TOO_SMALL);
    CHECK(gic_limits_torque(limits, buf, 5, NULL, &err), GIC_ERROR_BUFFER_TOO_SMALL);

    /* ---- NaN and ±inf in every entry ---- */
    for (size_t h = 0; h < sizeof hostile / sizeof hostile[0]; ++h) {
        for (int j = 0; j < 6; ++j) {
            double qq[6], qqd[6];
            memcpy(qq, q, sizeof qq);
            memcpy(qqd, qd, sizeof qqd);
            qq[j] = hostile[h];
            qqd[j] = hostile[h];
            CHECK(gic_safe_step(safe, qq, qd, 6, &target, &step, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_law_torque(law, arm, qq, qd, 6, &target, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_arm_forward_kinematics(arm, qq, 6, buf, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_arm_body_jacobian(arm, qq, 6, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_arm_mass_matrix(arm, qq, 6, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_arm_gravity(arm, qq, 6, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_plant_new(arm, qq, 6, &tmp_plant, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_plant_step(plant, qq, 6, 0.001, &err), GIC_ERROR_SIMULATION);
            CHECK(gic_safe_step(safe, q, qqd, 6, &target, &step, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_law_torque(law, arm, q, qqd, 6, &target, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_arm_set_armature(arm, qq, 6, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_safe_set_initial_torque(safe, GIC_INITIAL_TORQUE_GIVEN, qq, 6, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_limits_new(qq, torque_limit, 6, &tmp_limits, &err), GIC_ERROR_BAD_LIMIT);
            CHECK(gic_limits_set_torque_rate(limits, qq, 6, &err), GIC_ERROR_BAD_LIMIT);
        }
        for (int j = 0; j < 16; ++j) {
            t = target;
            t.pose[j] = hostile[h];
            CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_law_torque(law, arm, q, qd, 6, &t, buf, 64, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_target_from_pose(t.pose, NULL, NULL, &t, &err), GIC_ERROR_NON_FINITE);
        }
        for (int j = 0; j < 6; ++j) {
            t = target;
            t.velocity[j] = hostile[h];
            CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_NON_FINITE);
            t = target;
            t.acceleration[j] = hostile[h];
            CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_NON_FINITE);
            CHECK(gic_law_torque(law, arm, q, qd, 6, &t, buf, 64, &err), GIC_ERROR_NON_FINITE);
        }
        for (int j = 0; j < 4; ++j) {
            double p[3] = {0.3, 0.2, 0.4}, quat[4] = {0, 0, 0, 1};
            quat[j] = hostile[h];
            CHECK(gic_target_from_position_quaternion(p, quat, NULL, NULL, &t, &err), GIC_ERROR_NON_FINITE);
            if (j < 3) {
                quat[j] = 0.0;
                p[j] = hostile[h];
                CHECK(gic_target_from_position_quaternion(p, quat, NULL, NULL, &t, &err), GIC_ERROR_NON_FINITE);
            }
        }
        CHECK(gic_law_new_isotropic(GIC_LAW_GIC1, hostile[h], 100, 50, &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        CHECK(gic_law_new_isotropic(GIC_LAW_GIC2, 100, hostile[h], 50, &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        CHECK(gic_law_new_isotropic(GIC_LAW_GIC2_EXACT, 100, 100, hostile[h], &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        CHECK(gic_safe_new(law, limits, hostile[h], arm, &tmp_safe, &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_safe_set_sampling_margin(safe, hostile[h], &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_safe_set_tank_reserve(safe, hostile[h], &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_law_set_null_space_damping(law, hostile[h], &err), GIC_ERROR_BAD_GAIN);
        CHECK(gic_plant_step(plant, q, 6, hostile[h], &err), GIC_ERROR_SIMULATION);
        double com[3] = {0, 0, 0.05}, inertia[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3};
        CHECK(gic_arm_set_payload(arm, hostile[h], com, inertia, &err), GIC_ERROR_MODEL);
    }
    /* The layer was never stepped by a refused call: a first step still starts at G. */

    /* ---- huge, tiny and subnormal values: a torque for every finite state ---- */
    for (size_t h = 0; h < sizeof huge / sizeof huge[0]; ++h) {
        for (int j = 0; j < 6; ++j) {
            double qq[6], qqd[6];
            memcpy(qq, q, sizeof qq);
            memcpy(qqd, qd, sizeof qqd);
            qq[j] = huge[h];
            CHECK(gic_safe_step(safe, qq, qd, 6, &target, &step, &err), GIC_OK);
            CLAIM(within_limits(&step, 6));
            qqd[j] = huge[h];
            CHECK(gic_safe_step(safe, q, qqd, 6, &target, &step, &err), GIC_OK);
            CLAIM(within_limits(&step, 6));
            CHECK(gic_arm_mass_matrix(arm, qq, 6, buf, 64, &err), GIC_OK);
        }
        for (int j = 0; j < 3; ++j) {
            t = target;
            t.pose[4 * j + 3] = huge[h]; /* a far target position */
            CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_OK);
            CLAIM(within_limits(&step, 6));
        }
        CHECK(gic_law_new_isotropic(GIC_LAW_GIC1, -fabs(huge[h]), 100, 50, &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        CHECK(gic_safe_new(law, limits, fabs(huge[h]) > 1 ? fabs(huge[h]) : -fabs(huge[h]), arm, &tmp_safe, &err),
              GIC_ERROR_BAD_LIMIT);
    }
    CHECK(gic_safe_reset(safe, &err), GIC_OK);

    /* ---- targets that are not rigid motions ---- */
    for (int k = 0; k < 200; ++k) {
        t = target;
        int i = (int)(next_u64() % 3), j = (int)(next_u64() % 3);
        double eps = ldexp(1.0, -(int)(next_u64() % 18)); /* 1 .. 2^-17 ≈ 7.6e-6 */
        t.pose[4 * i + j] += eps;
        CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_NOT_ORTHOGONAL);
        CHECK(gic_target_from_pose(t.pose, NULL, NULL, &t, &err), GIC_ERROR_NOT_ORTHOGONAL);
    }
    for (int j = 0; j < 3; ++j) { /* reflections */
        t = target;
        for (int i = 0; i < 3; ++i) t.pose[4 * i + j] = -t.pose[4 * i + j];
        CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_INVALID_POSE);
    }
    for (int j = 0; j < 4; ++j) { /* the last row */
        t = target;
        t.pose[12 + j] += 0.5;
        CHECK(gic_safe_step(safe, q, qd, 6, &t, &step, &err), GIC_ERROR_INVALID_POSE);
        CHECK(gic_law_torque(law, arm, q, qd, 6, &t, buf, 64, &err), GIC_ERROR_INVALID_POSE);
    }
    for (int k = 0; k < 50; ++k) { /* quaternions off the unit sphere */
        double p[3] = {0.3, 0.2, 0.4}, quat[4] = {0.5, 0.5, 0.5, 0.5};
        quat[k % 4] += (k % 2 ? 1 : -1) * ldexp(1.0, -(k % 17) - 1); /* |q| - 1 >= 3.8e-6 */
        CHECK(gic_target_from_position_quaternion(p, quat, NULL, NULL, &t, &err), GIC_ERROR_NOT_ORTHOGONAL);
    }
    {
        /* Within 1e-6 of the unit sphere: accepted (and normalised). */
        double p[3] = {0.3, 0.2, 0.4}, near[4] = {0.5 + 4e-7, 0.5, 0.5, 0.5};
        CHECK(gic_target_from_position_quaternion(p, near, NULL, NULL, &t, &err), GIC_OK);
    }
    {
        double p[3] = {0.3, 0.2, 0.4}, zero[4] = {0, 0, 0, 0};
        CHECK(gic_target_from_position_quaternion(p, zero, NULL, NULL, &t, &err), GIC_ERROR_NOT_ORTHOGONAL);
    }

    /* ---- gains, kinds, limits, periods, arms, strings, files ---- */
    {
        double k3[9] = {100, 0, 0, 0, 100, 0, 0, 0, 100}, kd[36] = {0};
        for (int i = 0; i < 6; ++i) kd[7 * i] = 50;
        CHECK(gic_law_new(GIC_LAW_GIC1, k3, k3, kd, &tmp_law, &err), GIC_OK);
        gic_law_free(tmp_law);
        tmp_law = NULL;
        k3[1] = 5; /* asymmetric */
        CHECK(gic_law_new(GIC_LAW_GIC1, k3, k3, kd, &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        k3[1] = 0;
        k3[8] = -1; /* indefinite */
        CHECK(gic_law_new(GIC_LAW_GIC2, k3, k3, kd, &tmp_law, &err), GIC_ERROR_BAD_GAIN);
        const uint32_t kinds[] = {0, 4, 77, UINT32_MAX};
        for (int i = 0; i < 4; ++i)
            CHECK(gic_law_new_isotropic(kinds[i], 100, 100, 50, &tmp_law, &err), GIC_ERROR_INVALID_ARGUMENT);
        CHECK(gic_safe_set_initial_torque(safe, 3, NULL, 0, &err), GIC_ERROR_INVALID_ARGUMENT);
        CHECK(gic_safe_set_initial_torque(safe, UINT32_MAX, NULL, 0, &err), GIC_ERROR_INVALID_ARGUMENT);
        const double bad_periods[] = {0.0, -0.001, 0.5, 1000.0};
        for (int i = 0; i < 4; ++i)
            CHECK(gic_safe_new(law, limits, bad_periods[i], arm, &tmp_safe, &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_safe_new(law, limits, 0.001, bare, &tmp_safe, &err), GIC_ERROR_ARM_TOO_LIGHT);
        CLAIM(strstr(err.message, "armature") != NULL);
        CHECK(gic_safe_set_sampling_margin(safe, 2.0, &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_safe_set_tank_reserve(safe, -1.0, &err), GIC_ERROR_BAD_LIMIT);
        double lo[6] = {1, 1, 1, 1, 1, 1}, hi[6] = {0, 0, 0, 0, 0, 0};
        CHECK(gic_limits_set_joint_ranges(limits, lo, hi, 6, &err), GIC_ERROR_BAD_LIMIT);
        CHECK(gic_limits_from_arm(arm, &tmp_limits, &err), GIC_ERROR_BAD_LIMIT);
        double neg[6] = {-1, 0.1, 0.1, 0.1, 0.1, 0.1};
        CHECK(gic_arm_set_armature(arm, neg, 6, &err), GIC_ERROR_MODEL);
        double com[3] = {0, 0, 0.05}, inertia[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3};
        CHECK(gic_arm_set_payload(arm, -1.0, com, inertia, &err), GIC_ERROR_MODEL);
        inertia[1] = 1.0; /* asymmetric */
        CHECK(gic_arm_set_payload(arm, 1.0, com, inertia, &err), GIC_ERROR_MODEL);
        CHECK(gic_plant_step(plant, q, 6, 0.0, &err), GIC_ERROR_SIMULATION);
        const double crazy[6] = {1e9, 0, 0, 0, 0, 0};
        CHECK(gic_plant_step(plant, crazy, 6, 0.001, &err), GIC_ERROR_SIMULATION);
    }
    {
        const char *bad_xml[] = {"", "not xml", "<robot>", "<robot name='r'/>", "<notrobot/>",
                                 "<robot name='r'><link name='a'/></robot>"};
        for (int i = 0; i < 6; ++i) {
            CHECK(gic_arm_from_urdf(bad_xml[i], "a", "b", &tmp_arm, &err), GIC_ERROR_URDF);
            CLAIM(tmp_arm == NULL);
        }
        const char not_utf8[] = {'<', (char)0xff, (char)0xfe, '>', 0};
        CHECK(gic_arm_from_urdf(not_utf8, "a", "b", &tmp_arm, &err), GIC_ERROR_INVALID_ARGUMENT);
        CHECK(gic_arm_from_urdf("<robot/>", not_utf8, "b", &tmp_arm, &err), GIC_ERROR_INVALID_ARGUMENT);
        CHECK(gic_arm_from_urdf_file("/nonexistent/gic.urdf", "a", "b", &tmp_arm, &err), GIC_ERROR_IO);
        CHECK(gic_arm_from_urdf_file(argv[1], "panda_link0", "panda_link9", &tmp_arm, &err), GIC_ERROR_URDF);
        CHECK(gic_arm_from_urdf_file(argv[1], "panda_link0", "panda_link5", &tmp_arm, &err), GIC_ERROR_WRONG_DOF);
        for (int32_t s = -3; s < 25; ++s) CLAIM(gic_status_name(s) != NULL && gic_status_name(s)[0] == 'G');
        CLAIM(strcmp(gic_version(), "0.1.0") == 0);
    }
    CLAIM(gic_arm_joint_count(arm, &n_out, &err) == GIC_OK && n_out == 6);
    CLAIM(gic_safe_joint_count(safe, &n_out, &err) == GIC_OK && n_out == 6);

    /* ---- a random mix: every entry from a pool of good and hostile values ---- */
    const double pool[] = {0.0,     -0.0,   0.3,      -1.2,      3.14159, 1e-310, 1e6,      -1e6,
                           1e300,   -1e300, DBL_MAX,  -DBL_MAX,  NAN,     INFINITY, -INFINITY};
    const size_t pool_n = sizeof pool / sizeof pool[0];
    int finite_ok = 0, refused = 0;
    for (int k = 0; k < 3000; ++k) {
        double qq[6], qqd[6];
        int bad = 0;
        for (int j = 0; j < 6; ++j) {
            qq[j] = (next_u64() % 3) ? q[j] : pool[next_u64() % pool_n];
            qqd[j] = (next_u64() % 3) ? qd[j] : pool[next_u64() % pool_n];
            bad |= !isfinite(qq[j]) || !isfinite(qqd[j]);
        }
        t = target;
        if (next_u64() % 4 == 0) {
            int j = (int)(next_u64() % 6);
            t.velocity[j] = pool[next_u64() % pool_n];
            bad |= !isfinite(t.velocity[j]);
        }
        GicStatus s = gic_safe_step(safe, qq, qqd, 6, &t, &step, &err);
        if (bad) {
            CHECK(s, GIC_ERROR_NON_FINITE);
            ++refused;
        } else {
            CHECK(s, GIC_OK);
            CLAIM(within_limits(&step, 6));
            ++finite_ok;
        }
        if (k % 500 == 0) CHECK(gic_safe_reset(safe, &err), GIC_OK);
    }

    /* ---- the same at 7 joints (the Panda from its URDF, 1 kHz, 1000 N·m/s) ---- */
    {
        GicSafe *safe7 = NULL;
        GicTarget t7;
        const double q7[7] = {0.0, -0.785, 0.0, -2.356, -0.5, 1.571, 0.785};
        const double qd7[7] = {0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.1};
        const double rate[7] = {1000, 1000, 1000, 1000, 1000, 1000, 1000};
        const double panda_limit[7] = {87, 87, 87, 87, 12, 12, 12};
        CHECK(gic_arm_set_armature(panda, armature, 7, &err), GIC_OK);
        CHECK(gic_limits_set_torque_rate(panda_limits, rate, 7, &err), GIC_OK);
        CHECK(gic_safe_new(law, panda_limits, 0.001, panda, &safe7, &err), GIC_OK);
        CHECK(gic_arm_forward_kinematics(panda, q7, 7, buf, &err), GIC_OK);
        CHECK(gic_target_from_pose(buf, NULL, NULL, &t7, &err), GIC_OK);
        CHECK(gic_safe_step(safe7, q7, qd7, 6, &t7, &step, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_safe_step(safe7, q7, qd7, 8, &t7, &step, &err), GIC_ERROR_WRONG_DOF);
        CHECK(gic_arm_gravity(panda, q7, 7, buf, 6, &err), GIC_ERROR_BUFFER_TOO_SMALL);
        CHECK(gic_arm_body_jacobian(panda, q7, 7, buf, 41, &err), GIC_ERROR_BUFFER_TOO_SMALL);
        CHECK(gic_arm_mass_matrix(panda, q7, 7, buf, 48, &err), GIC_ERROR_BUFFER_TOO_SMALL);
        for (size_t h = 0; h < sizeof hostile / sizeof hostile[0]; ++h)
            for (int j = 0; j < 7; ++j) {
                double qq[7], qqd[7];
                memcpy(qq, q7, sizeof qq);
                memcpy(qqd, qd7, sizeof qqd);
                qq[j] = hostile[h];
                qqd[j] = hostile[h];
                CHECK(gic_safe_step(safe7, qq, qd7, 7, &t7, &step, &err), GIC_ERROR_NON_FINITE);
                CHECK(gic_safe_step(safe7, q7, qqd, 7, &t7, &step, &err), GIC_ERROR_NON_FINITE);
                CHECK(gic_arm_mass_matrix(panda, qq, 7, buf, 64, &err), GIC_ERROR_NON_FINITE);
            }
        double prev[7] = {0};
        for (int k = 0; k < 500; ++k) {
            double qq[7], qqd[7];
            for (int j = 0; j < 7; ++j) {
                qq[j] = (next_u64() % 3) ? q7[j] : huge[next_u64() % (sizeof huge / sizeof huge[0])];
                qqd[j] = (next_u64() % 3) ? qd7[j] : huge[next_u64() % (sizeof huge / sizeof huge[0])];
            }
            CHECK(gic_safe_step(safe7, qq, qqd, 7, &t7, &step, &err), GIC_OK);
            int ok = step.n == 7 && isfinite(step.tank) && step.tank >= 0.0 && step.tau[6] == step.tau[6];
            for (int j = 0; j < 7; ++j) {
                ok &= isfinite(step.tau[j]) && fabs(step.tau[j]) <= panda_limit[j];
                /* The torque-rate limit: at most 1000 N·m/s × 1 ms per step (and
                 * rounding) on the command sent, tau - G, as libfranka checks it,
                 * unless the torque limit wins (src/control/safety/rate.rs): these
                 * states jump, so G(q) can move by more than the room the limit
                 * leaves, and then tau sits exactly at its limit. */
                if (k > 0)
                    ok &= fabs(step.command[j] - prev[j]) <= 1.0 + 1e-9 || fabs(step.tau[j]) == panda_limit[j];
                prev[j] = step.command[j];
            }
            CLAIM(ok);
        }
        gic_safe_free(safe7);
    }

    /* ---- a run-time law change, and clean up ---- */
    CHECK(gic_law_new_isotropic(GIC_LAW_GIC1, 300, 30, 40, &tmp_law, &err), GIC_OK);
    CHECK(gic_safe_set_law(safe, tmp_law, &err), GIC_OK);
    CHECK(gic_safe_step(safe, q, qd, 6, &target, &step, &err), GIC_OK);
    CLAIM(within_limits(&step, 6));
    gic_law_free(tmp_law);
    gic_plant_free(plant);
    gic_safe_free(safe);
    gic_limits_free(limits);
    gic_limits_free(panda_limits);
    gic_law_free(law);
    gic_arm_free(arm);
    gic_arm_free(bare);
    gic_arm_free(panda);

    printf("hostile: %d cases (%d random steps: %d finite, %d refused), %d failures\n", cases, finite_ok + refused,
           finite_ok, refused, failures);
    return failures == 0 ? 0 : 1;
}
