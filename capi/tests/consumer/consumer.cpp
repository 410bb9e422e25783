// A user's program (built outside the repository by CI, through pkg-config
// and through find_package): one safe step on the UR5e, and an error read.
// The README's "From C and C++" example is this program's core.
#include <gic.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

int main() {
    auto arm = gic::Arm::ur5e();
    if (!arm) return std::printf("arm: %s\n", arm.error().message()), 1;
    arm->set_armature(std::array<double, 6>{0.1, 0.1, 0.1, 0.1, 0.1, 0.1});
    auto law = gic::Law::isotropic(GIC_LAW_GIC2, 100.0, 100.0, 50.0);
    auto limits = gic::Limits::ur5e();
    auto safe = gic::Safe::create(law.value(), limits.value(), 0.002, arm.value());
    if (!safe) return std::printf("safe: %s\n", safe.error().message()), 1;

    std::array<double, 6> q{0.2, -0.5, 0.4, 0.6, -0.5, 0.2}, qd{};
    gic::Target target{};
    const std::array<double, 3> p{0.3, 0.2, 0.4};
    const std::array<double, 4> quat{1.0, 0.0, 0.0, 0.0}; // x, y, z, w: half a turn about x
    gic::Error err;
    if (gic::make_target(p, quat, target, &err) != GIC_OK) return std::printf("%s\n", err.message()), 1;
    gic::SafeStep step{};
    if (safe->step(q, qd, target, step, &err) != GIC_OK) return std::printf("step: %s\n", err.message()), 1;
    std::printf("command (tau - G) for UR direct_torque: %.3f %.3f %.3f ... N.m, tank %.2f J\n",
                step.command[0], step.command[1], step.command[2], step.tank);

    q[3] = NAN; // a bad reading: refused with its own code and a message
    const gic::Status s = safe->step(q, qd, target, step, &err);
    std::printf("%s: %s\n", gic::status_name(s), err.message());

    // The claims: a finite torque within the limits, then the NaN named.
    const double limit[6] = {150, 150, 150, 28, 28, 28};
    for (int i = 0; i < 6; ++i)
        if (!(std::fabs(step.tau[i]) <= limit[i])) return 1;
    if (s != GIC_ERROR_NON_FINITE || std::strstr(err.message(), "entry 3") == nullptr) return 1;
    std::printf("gic %s: ok\n", gic::version());
    return 0;
}
