/* The real-time calls allocate nothing: this program replaces malloc and
 * friends with counting wrappers around glibc's own (__libc_malloc, ...),
 * links libgic.a statically (so the Rust code's allocator, which calls
 * malloc / posix_memalign, resolves to these), and counts the allocations
 * made by 6- and 7-joint safe steps, plain-law torques, kinematics and
 * dynamics, targets, plant steps and refused calls (whose messages go into
 * the caller's buffer). It checks the counter works: the constructors
 * allocate.
 *
 *   malloc_count PANDA_URDF
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "gic.h"

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
extern void __libc_free(void *);

static volatile long allocations;

void *malloc(size_t n) {
    ++allocations;
    return __libc_malloc(n);
}
void *calloc(size_t k, size_t n) {
    ++allocations;
    return __libc_calloc(k, n);
}
void *realloc(void *p, size_t n) {
    ++allocations;
    return __libc_realloc(p, n);
}
void free(void *p) { __libc_free(p); }
int posix_memalign(void **out, size_t align, size_t n) {
    ++allocations;
    void *p = __libc_memalign(align, n);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}
void *aligned_alloc(size_t align, size_t n) {
    ++allocations;
    return __libc_memalign(align, n);
}
void *memalign(size_t align, size_t n) {
    ++allocations;
    return __libc_memalign(align, n);
}

#define OK(call)                                                                                   \
    do {                                                                                           \
        if ((call) != GIC_OK) {                                                                    \
            fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, err.message);                      \
            return 1;                                                                              \
        }                                                                                          \
    } while (0)

int main(int argc, char **argv) {
    if (argc != 2) return 2;
    GicError err;
    GicArm *arm = NULL, *panda = NULL;
    GicLaw *law = NULL, *soft = NULL;
    GicLimits *limits = NULL, *panda_limits = NULL;
    GicSafe *safe = NULL, *safe7 = NULL;
    GicPlant *plant = NULL;
    const double armature[7] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    const double rate[7] = {1000, 1000, 1000, 1000, 1000, 1000, 1000};
    double q[7] = {0.2, -0.5, 0.4, 0.6, -0.5, 0.2, 0.3}, qd[7] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.2};
    double q7[7] = {0.0, -0.785, 0.0, -2.356, -0.5, 1.571, 0.785};
    double buf[64], pose[16];

    long before = allocations;
    OK(gic_arm_ur5e(&arm, &err));
    OK(gic_arm_set_armature(arm, armature, 6, &err));
    OK(gic_arm_from_urdf_file(argv[1], "panda_link0", "panda_link8", &panda, &err));
    OK(gic_arm_set_armature(panda, armature, 7, &err));
    OK(gic_law_new_isotropic(GIC_LAW_GIC1, 100, 100, 50, &law, &err));
    OK(gic_law_new_isotropic(GIC_LAW_GIC1, 50, 50, 35, &soft, &err));
    OK(gic_limits_ur5e(&limits, &err));
    OK(gic_limits_from_arm(panda, &panda_limits, &err));
    OK(gic_limits_set_torque_rate(panda_limits, rate, 7, &err));
    OK(gic_safe_new(law, limits, 0.002, arm, &safe, &err));
    OK(gic_safe_new(law, panda_limits, 0.001, panda, &safe7, &err));
    OK(gic_plant_new(arm, q, 6, &plant, &err));
    OK(gic_plant_set_gravity_compensation(plant, 1, &err));
    long setup = allocations - before;

    GicTarget target, target7;
    OK(gic_arm_forward_kinematics(arm, q, 6, pose, &err));
    const double v[6] = {0.01, 0.02, -0.01, 0.05, -0.02, 0.03};
    OK(gic_target_from_pose(pose, v, NULL, &target, &err));
    OK(gic_arm_forward_kinematics(panda, q7, 7, pose, &err));
    OK(gic_target_from_pose(pose, v, NULL, &target7, &err));

    before = allocations;
    int steps = 0, refused = 0;
    for (int i = 0; i < 2000; ++i) {
        GicSafeStep s, s7;
        /* The 6-joint layer drives the plant, the 7-joint one a drifting state. */
        OK(gic_plant_state(plant, q, qd, 6, NULL, &err));
        OK(gic_safe_step(safe, q, qd, 6, &target, &s, &err));
        q7[i % 7] += 1e-4;
        OK(gic_safe_step(safe7, q7, qd, 7, &target7, &s7, &err));
        OK(gic_law_torque(law, arm, q, qd, 6, &target, buf, 64, &err));
        OK(gic_arm_forward_kinematics(arm, q, 6, pose, &err));
        OK(gic_arm_body_jacobian(panda, q7, 7, buf, 64, &err));
        OK(gic_arm_mass_matrix(arm, q, 6, buf, 64, &err));
        OK(gic_arm_gravity(panda, q7, 7, buf, 64, &err));
        OK(gic_target_from_position_quaternion(buf, (const double[]){0, 0, 0, 1}, NULL, NULL, &target7, &err));
        OK(gic_arm_forward_kinematics(panda, q7, 7, pose, &err));
        OK(gic_target_from_pose(pose, v, NULL, &target7, &err));
        OK(gic_plant_step(plant, s.command, 6, 0.001, &err));
        /* Run-time gain changes (set_controller) belong to the real-time path too. */
        if (i % 500 == 250) {
            OK(gic_safe_set_law(safe, (i / 500) % 2 ? law : soft, &err));
            OK(gic_safe_set_robot_gravity(safe7, (uint32_t)(i / 500) % 3, &err));
        }
        steps += 2;
        /* Refused calls write their message into err, allocating nothing. */
        double bad = q[2];
        q[2] = NAN;
        refused += gic_safe_step(safe, q, qd, 6, &target, &s, &err) == GIC_ERROR_NON_FINITE;
        q[2] = bad;
        refused += gic_safe_step(safe, q, qd, 5, &target, &s, &err) == GIC_ERROR_WRONG_DOF;
        refused += gic_safe_step(NULL, q, qd, 6, &target, &s, &err) == GIC_ERROR_NULL_POINTER;
    }
    long in_loop = allocations - before;

    gic_plant_free(plant);
    gic_safe_free(safe);
    gic_safe_free(safe7);
    gic_limits_free(limits);
    gic_limits_free(panda_limits);
    gic_law_free(law);
    gic_law_free(soft);
    gic_arm_free(arm);
    gic_arm_free(panda);
    printf("malloc_count: set-up %ld allocations; %d safe steps (6 and 7 joints) with the other real-time calls "
           "and %d refused calls: %ld allocations\n",
           setup, steps, refused, in_loop);
    return setup > 0 && in_loop == 0 && refused == 6000 ? 0 : 1;
}
