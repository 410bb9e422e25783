/* Run-time changes through the C ABI (issue 23.2, 23.3 and 23.4 as a C
 * caller sees them), on the library's plant at 1 kHz (UR5e, GIC-2, 0.1
 * kg·m² armature, the plant adding the model's gravity as UR's
 * direct_torque does):
 *
 *  1. a 10 cm / 30° target jump: the step that receives it reports a
 *     pending change, an applied target short of the requested one and a
 *     positive change energy; the applied target becomes the requested one
 *     bit for bit within 1 s; the arm is within 1 mm / 0.01 rad of it
 *     after 5 s; position_error and rotation_error are those of FK(q)
 *     against the applied target;
 *  2. a law change 100 -> 1000 N/m (gic_safe_set_law) with a 10 cm target
 *     move: requested_stiffness reports the new law's at once, the applied
 *     stiffness is short of it while the tank pays, rises monotonically
 *     and reaches it within 2 s;
 *  3. which gravity the robot adds (gic_safe_set_robot_gravity): command is
 *     tau - G_arm, tau - G or tau, exactly, and a bad kind is refused;
 *
 * with every torque within its limit and the tank never negative. Exit
 * status 0 only if all hold. Usage: runtime */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gic.h"

#define N 6
#define PERIOD 0.001

static int cases, failures;
static GicError err;

static void check_at(int line, GicStatus got, GicStatus want) {
    ++cases;
    if (got != want) {
        ++failures;
        fprintf(stderr, "runtime.c:%d: got %s, want %s: %s\n", line, gic_status_name((int32_t)got),
                gic_status_name((int32_t)want), err.message);
    }
}
#define CHECK(call, want) check_at(__LINE__, (call), (want))

static void claim_at(int line, int cond, const char *what) {
    ++cases;
    if (!cond) {
        ++failures;
        fprintf(stderr, "runtime.c:%d: claim failed: %s\n", line, what);
    }
}
#define CLAIM(cond) claim_at(__LINE__, (cond), #cond)

/* The rotation angle of R_a^T R_b (row-major 4x4 poses), by atan2 so it is
 * accurate near 0. */
static double angle_between(const double *a, const double *b) {
    double m[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            m[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) m[i][j] += a[4 * k + i] * b[4 * k + j];
        }
    double x = m[2][1] - m[1][2], y = m[0][2] - m[2][0], z = m[1][0] - m[0][1];
    return atan2(0.5 * sqrt(x * x + y * y + z * z), 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0));
}

static double distance(const double *a, const double *b) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += (a[4 * i + 3] - b[4 * i + 3]) * (a[4 * i + 3] - b[4 * i + 3]);
    return sqrt(s);
}

static int same_bits(const double *a, const double *b, int n) { return memcmp(a, b, sizeof(double) * (size_t)n) == 0; }

static double torque_limit[N];
static double min_tank = INFINITY, peak_ratio = 0.0;

/* One step of the layer and the plant; the plant adds G(q). */
static void step(GicSafe *safe, GicPlant *plant, const GicTarget *target, GicSafeStep *out) {
    double q[N], qd[N];
    CHECK(gic_plant_state(plant, q, qd, N, NULL, &err), GIC_OK);
    CHECK(gic_safe_step(safe, q, qd, N, target, out, &err), GIC_OK);
    for (int j = 0; j < N; ++j) {
        double r = fabs(out->tau[j]) / torque_limit[j];
        peak_ratio = r > peak_ratio ? r : peak_ratio;
    }
    min_tank = out->tank < min_tank ? out->tank : min_tank;
    CHECK(gic_plant_step(plant, out->command, N, PERIOD, &err), GIC_OK);
}

int main(void) {
    GicArm *arm = NULL;
    GicLaw *soft = NULL, *stiff = NULL;
    GicLimits *limits = NULL;
    GicSafe *safe = NULL;
    GicPlant *plant = NULL;
    const double armature[N] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double q0[N] = {0.2, -1.2, 1.4, -1.6, -1.4, 0.3};
    double q[N], qd[N], pose[16];
    GicSafeStep s;

    CHECK(gic_arm_ur5e(&arm, &err), GIC_OK);
    CHECK(gic_arm_set_armature(arm, armature, N, &err), GIC_OK);
    CHECK(gic_law_new_isotropic(GIC_LAW_GIC2, 100.0, 100.0, 50.0, &soft, &err), GIC_OK);
    CHECK(gic_law_new_isotropic(GIC_LAW_GIC2, 1000.0, 100.0, 50.0, &stiff, &err), GIC_OK);
    CHECK(gic_limits_ur5e(&limits, &err), GIC_OK);
    CHECK(gic_limits_torque(limits, torque_limit, N, NULL, &err), GIC_OK);
    CHECK(gic_safe_new(soft, limits, PERIOD, arm, &safe, &err), GIC_OK);
    CHECK(gic_plant_new(arm, q0, N, &plant, &err), GIC_OK);
    CHECK(gic_plant_set_gravity_compensation(plant, 1, &err), GIC_OK);
    CHECK(gic_plant_set_torque_limits(plant, limits, &err), GIC_OK);

    /* Hold the start for 0.2 s. */
    GicTarget target;
    memset(&target, 0, sizeof target);
    CHECK(gic_arm_forward_kinematics(arm, q0, N, target.pose, &err), GIC_OK);
    for (int i = 0; i < 200; ++i) step(safe, plant, &target, &s);
    CLAIM(!(s.flags & GIC_STEP_CHANGE_PENDING) && s.change_energy == 0.0);

    /* ---- 1. a 10 cm / 30° jump: R_d <- R_d Rz(30°), p_d <- p_d + 0.1 m x ---- */
    {
        const double c = cos(3.14159265358979323846 / 6.0), sn = sin(3.14159265358979323846 / 6.0);
        double r[9];
        for (int i = 0; i < 3; ++i) {
            r[3 * i + 0] = target.pose[4 * i + 0] * c + target.pose[4 * i + 1] * sn;
            r[3 * i + 1] = -target.pose[4 * i + 0] * sn + target.pose[4 * i + 1] * c;
            r[3 * i + 2] = target.pose[4 * i + 2];
        }
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) target.pose[4 * i + j] = r[3 * i + j];
        target.pose[3] += 0.1;
    }
    step(safe, plant, &target, &s);
    CLAIM(s.flags & GIC_STEP_CHANGE_PENDING);
    CLAIM(s.change_energy > 0.0);
    CLAIM(distance(s.target, target.pose) > 0.01);
    int reached = -1;
    for (int i = 1; i < 5000; ++i) {
        step(safe, plant, &target, &s);
        if (reached < 0 && !(s.flags & GIC_STEP_CHANGE_PENDING) && same_bits(s.target, target.pose, 16)) reached = i;
    }
    CHECK(gic_plant_state(plant, q, qd, N, NULL, &err), GIC_OK);
    CHECK(gic_arm_forward_kinematics(arm, q, N, pose, &err), GIC_OK);
    double d = distance(pose, target.pose), a = angle_between(pose, target.pose);
    printf("runtime: a 10 cm / 30 deg jump applied after %.3f s; after 5 s %.2e m / %.2e rad from it\n",
           reached * PERIOD, d, a);
    CLAIM(reached > 0 && reached * PERIOD <= 1.0);
    CLAIM(d < 1e-3 && a < 1e-2);
    /* The reported errors are those of the state the step was given (one
     * plant step before `pose`): compare on a fresh evaluation. */
    step(safe, plant, &target, &s);
    CHECK(gic_plant_state(plant, q, qd, N, NULL, &err), GIC_OK);
    {
        GicSafeStep t;
        CHECK(gic_safe_step(safe, q, qd, N, &target, &t, &err), GIC_OK);
        CHECK(gic_arm_forward_kinematics(arm, q, N, pose, &err), GIC_OK);
        CLAIM(fabs(t.position_error - distance(pose, t.target)) <= 1e-12);
        CLAIM(fabs(t.rotation_error - angle_between(pose, t.target)) <= 1e-9);
    }

    /* ---- 2. stiffness 100 -> 1000 N/m at run time, 10 cm from the target ---- */
    double soft_kappa = s.stiffness;
    target.pose[7] += 0.1;
    CHECK(gic_safe_set_law(safe, stiff, &err), GIC_OK);
    step(safe, plant, &target, &s);
    printf("runtime: stiffness %.1f -> requested %.1f N/m 10 cm from the target: applied %.1f N/m at once",
           soft_kappa, s.requested_stiffness, s.stiffness);
    CLAIM(fabs(s.requested_stiffness - 10.0 * soft_kappa) <= 1e-9 * s.requested_stiffness);
    CLAIM(s.stiffness < s.requested_stiffness && (s.flags & GIC_STEP_CHANGE_PENDING));
    reached = -1;
    double last_kappa = s.stiffness;
    int monotone = 1;
    for (int i = 1; i < 3000; ++i) {
        step(safe, plant, &target, &s);
        monotone &= s.stiffness >= last_kappa;
        last_kappa = s.stiffness;
        if (reached < 0 && s.stiffness == s.requested_stiffness && !(s.flags & GIC_STEP_CHANGE_PENDING)) reached = i;
    }
    printf(", all of it after %.3f s\n", reached * PERIOD);
    CLAIM(reached > 0 && reached * PERIOD <= 2.0);
    CLAIM(monotone);

    /* ---- 3. which gravity the robot adds ---- */
    {
        GicSafe *heavy = NULL;
        GicArm *loaded = NULL;
        const double com[3] = {0.0, 0.0, 0.05}, inertia[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3};
        CHECK(gic_arm_clone(arm, &loaded, &err), GIC_OK);
        CHECK(gic_arm_set_payload(loaded, 1.0, com, inertia, &err), GIC_OK);
        CHECK(gic_safe_new(soft, limits, PERIOD, loaded, &heavy, &err), GIC_OK);
        CHECK(gic_safe_set_robot_gravity(heavy, 3, &err), GIC_ERROR_INVALID_ARGUMENT);
        CHECK(gic_safe_set_robot_gravity(NULL, GIC_ROBOT_GRAVITY_ARM, &err), GIC_ERROR_NULL_POINTER);
        const uint32_t kinds[3] = {GIC_ROBOT_GRAVITY_ARM_AND_PAYLOAD, GIC_ROBOT_GRAVITY_ARM, GIC_ROBOT_GRAVITY_NONE};
        for (int k = 0; k < 3; ++k) {
            if (k > 0) CHECK(gic_safe_set_robot_gravity(heavy, kinds[k], &err), GIC_OK);
            CHECK(gic_safe_reset(heavy, &err), GIC_OK);
            CHECK(gic_safe_step(heavy, q0, qd, N, &target, &s, &err), GIC_OK);
            int payload_seen = 0;
            for (int j = 0; j < N; ++j) {
                double want = s.tau[j] - (k == 0 ? s.gravity[j] : k == 1 ? s.arm_gravity[j] : 0.0);
                CLAIM(s.command[j] == want);
                payload_seen |= fabs(s.gravity[j] - s.arm_gravity[j]) > 0.1;
            }
            CLAIM(payload_seen);
        }
        gic_safe_free(heavy);
        gic_arm_free(loaded);
    }

    printf("runtime: peak |tau|/limit %.3f, lowest tank %.3f J\n", peak_ratio, min_tank);
    CLAIM(peak_ratio <= 1.0);
    CLAIM(min_tank >= 0.0);

    gic_plant_free(plant);
    gic_safe_free(safe);
    gic_limits_free(limits);
    gic_law_free(soft);
    gic_law_free(stiff);
    gic_arm_free(arm);
    printf("runtime: %d cases, %d failures\n", cases, failures);
    return failures == 0 ? 0 : 1;
}
