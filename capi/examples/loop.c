/* A 1 kHz loop through the C ABI: the safety layer (GIC-2, UR5e limits,
 * 0.1 kg·m² armature) drives the library's simulated UR5e (GicPlant, which
 * compensates gravity itself, as UR's direct_torque does, and clamps to the
 * actuator limits) to a pose 0.28 m and 0.59 rad away, and checks its own
 * claims: every torque within the limits, the tank never negative, the
 * arm at the goal within 1 mm and 0.01 rad after 4 s, a NaN reading
 * refused with GIC_ERROR_NON_FINITE. Exit status 0 only if all hold.
 *
 *   cc -std=c99 loop.c $(pkg-config --cflags --libs gic) -lm
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gic.h"

#define N 6
#define PERIOD 0.001
#define STEPS 4000

static int failed(const char *what, GicStatus s, const GicError *err) {
    fprintf(stderr, "%s: %s: %s\n", what, gic_status_name((int32_t)s), err->message);
    return 1;
}

/* The rotation angle of R_a^T R_b (row-major 4x4 poses). */
static double angle_between(const double *a, const double *b) {
    double tr = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) tr += a[4 * k + i] * b[4 * k + i];
    double c = 0.5 * (tr - 1.0);
    c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
    return acos(c);
}

static double distance(const double *a, const double *b) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += (a[4 * i + 3] - b[4 * i + 3]) * (a[4 * i + 3] - b[4 * i + 3]);
    return sqrt(s);
}

int main(void) {
    GicError err;
    GicStatus s;
    GicArm *arm = NULL;
    GicLaw *law = NULL;
    GicLimits *limits = NULL;
    GicSafe *safe = NULL;
    GicPlant *plant = NULL;
    const double armature[N] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double q0[N] = {0.2, -1.2, 1.4, -1.6, -1.4, 0.3};
    const double q_goal[N] = {0.6, -1.0, 1.0, -1.3, -1.2, 1.2};
    double torque_limit[N];
    int rc = 1;

    if ((s = gic_arm_ur5e(&arm, &err)) != GIC_OK) return failed("arm", s, &err);
    if ((s = gic_arm_set_armature(arm, armature, N, &err)) != GIC_OK) return failed("armature", s, &err);
    if ((s = gic_law_new_isotropic(GIC_LAW_GIC2, 100.0, 100.0, 50.0, &law, &err)) != GIC_OK)
        return failed("law", s, &err);
    if ((s = gic_limits_ur5e(&limits, &err)) != GIC_OK) return failed("limits", s, &err);
    if ((s = gic_limits_torque(limits, torque_limit, N, NULL, &err)) != GIC_OK) return failed("torque", s, &err);
    if ((s = gic_safe_new(law, limits, PERIOD, arm, &safe, &err)) != GIC_OK) return failed("safe", s, &err);
    if ((s = gic_plant_new(arm, q0, N, &plant, &err)) != GIC_OK) return failed("plant", s, &err);
    if ((s = gic_plant_set_gravity_compensation(plant, 1, &err)) != GIC_OK) return failed("plant", s, &err);
    if ((s = gic_plant_set_torque_limits(plant, limits, &err)) != GIC_OK) return failed("plant", s, &err);

    GicTarget target;
    memset(&target, 0, sizeof target);
    if ((s = gic_arm_forward_kinematics(arm, q_goal, N, target.pose, &err)) != GIC_OK)
        return failed("goal", s, &err);

    double q[N], qd[N], pose[16];
    double peak_ratio = 0.0, min_tank = INFINITY;
    int saturated = 0;
    double start_distance = -1.0, start_angle = -1.0;
    for (int i = 0; i < STEPS; ++i) {
        GicSafeStep step;
        if ((s = gic_plant_state(plant, q, qd, N, NULL, &err)) != GIC_OK) goto fail;
        if (i == 0) {
            if ((s = gic_arm_forward_kinematics(arm, q, N, pose, &err)) != GIC_OK) goto fail;
            start_distance = distance(pose, target.pose);
            start_angle = angle_between(pose, target.pose);
        }
        if ((s = gic_safe_step(safe, q, qd, N, &target, &step, &err)) != GIC_OK) goto fail;
        for (int j = 0; j < N; ++j) {
            double r = fabs(step.tau[j]) / torque_limit[j];
            peak_ratio = r > peak_ratio ? r : peak_ratio;
        }
        min_tank = step.tank < min_tank ? step.tank : min_tank;
        saturated += (step.flags & GIC_STEP_SATURATED) != 0;
        /* The robot compensates gravity itself: send tau - G. */
        if ((s = gic_plant_step(plant, step.command, N, PERIOD, &err)) != GIC_OK) goto fail;
    }
    if ((s = gic_plant_state(plant, q, qd, N, NULL, &err)) != GIC_OK) goto fail;
    if ((s = gic_arm_forward_kinematics(arm, q, N, pose, &err)) != GIC_OK) goto fail;
    double d = distance(pose, target.pose), a = angle_between(pose, target.pose);
    printf("1 kHz, %d steps through the C ABI: start %.3f m / %.3f rad from the goal, end %.2e m / %.2e rad;\n"
           "peak |tau|/limit %.3f, %d saturated steps, lowest tank %.3f J\n",
           STEPS, start_distance, start_angle, d, a, peak_ratio, saturated, min_tank);

    /* A NaN reading is refused, named, and leaves the layer as it was. */
    {
        GicSafeStep step;
        q[4] = NAN;
        s = gic_safe_step(safe, q, qd, N, &target, &step, &err);
        printf("a NaN reading: %s: %s\n", gic_status_name((int32_t)s), err.message);
        if (s != GIC_ERROR_NON_FINITE || strstr(err.message, "entry 4") == NULL) {
            fprintf(stderr, "claim failed: the NaN reading was not refused as GIC_ERROR_NON_FINITE\n");
            goto done;
        }
    }
    if (!(peak_ratio <= 1.0)) fprintf(stderr, "claim failed: a torque beyond its limit (%.3f)\n", peak_ratio);
    else if (!(min_tank >= 0.0)) fprintf(stderr, "claim failed: the tank went negative (%.3e J)\n", min_tank);
    else if (!(start_distance > 0.2 && start_angle > 0.5)) fprintf(stderr, "claim failed: the goal was too near\n");
    else if (!(d < 1e-3 && a < 1e-2)) fprintf(stderr, "claim failed: not at the goal after 4 s\n");
    else rc = 0;
    goto done;
fail:
    failed("loop", s, &err);
done:
    gic_plant_free(plant);
    gic_safe_free(safe);
    gic_limits_free(limits);
    gic_law_free(law);
    gic_arm_free(arm);
    return rc;
}
