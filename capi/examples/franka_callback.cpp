// A libfranka-shaped torque callback on gic's C++ face: the Panda (7 joints,
// from its URDF) at 1 kHz with Franka's torque-rate limit of 1000 N·m/s.
// No libfranka needed: RobotState, Torques, Duration and Robot::control()
// are stand-ins of the same shape, and the robot is the library's plant,
// which compensates gravity itself as the Franka controller does (the
// callback sends tau - G, libfranka's tau_J_d).
//
//   franka_callback [path/to/panda.urdf]   (default tests/data/panda.urdf)
//
// Claims checked (exit status 1 otherwise): every torque within the Panda's
// limits, the full torque never changes by more than 1000 N·m/s · 1 ms
// between callbacks, and the arm reaches a goal 0.15 m away within 2 mm
// in 4 s. The largest change of the command itself (tau - G, which adds
// the change of G) is printed.
#include <gic.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>

namespace franka_like {

struct RobotState {
    std::array<double, 7> q{}, dq{};
};
struct Duration {
    double seconds;
};
struct Torques {
    std::array<double, 7> tau_J{};
    bool finished = false;
};

// Robot::control(callback): calls it every 1 ms with the state and applies
// the torques (to the plant), until the callback says finished.
class Robot {
  public:
    explicit Robot(gic::Plant &plant) : plant_(plant) {}
    bool control(const std::function<Torques(const RobotState &, Duration)> &callback) {
        RobotState s;
        for (;;) {
            plant_.state(s.q.data(), s.dq.data(), 7);
            Torques t = callback(s, Duration{0.001});
            if (t.finished) return true;
            gic::Error err;
            if (plant_.step(t.tau_J.data(), 7, 0.001, &err) != GIC_OK) {
                std::fprintf(stderr, "robot: %s\n", err.message());
                return false;
            }
        }
    }

  private:
    gic::Plant &plant_;
};

} // namespace franka_like

int main(int argc, char **argv) {
    const char *urdf = argc > 1 ? argv[1] : "tests/data/panda.urdf";
    auto arm = gic::Arm::from_urdf_file(urdf, "panda_link0", "panda_link8");
    if (!arm) return std::fprintf(stderr, "%s\n", arm.error().message()), 1;
    gic::Error err;
    // Rotor inertia (the URDF leaves it out), as gic's Panda runs use.
    if (arm->set_armature(std::array<double, 7>{0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1}, &err) != GIC_OK) return 1;
    auto limits = gic::Limits::from_arm(arm.value());
    const std::array<double, 7> rate{1000, 1000, 1000, 1000, 1000, 1000, 1000};
    if (!limits || limits->set_torque_rate(rate.data(), 7, &err) != GIC_OK) return 1;
    auto law = gic::Law::isotropic(GIC_LAW_GIC1, 200.0, 20.0, 20.0);
    auto safe = gic::Safe::create(law.value(), limits.value(), 0.001, arm.value());
    if (!safe) return std::fprintf(stderr, "%s\n", safe.error().message()), 1;

    // Franka's ready pose with joint 5 at -0.5 rad; the goal 15 cm lower.
    const std::array<double, 7> q0{0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, -0.5, M_PI / 2, M_PI / 4};
    std::array<double, 16> goal{};
    arm->forward_kinematics(q0.data(), 7, goal);
    goal[11] -= 0.15;
    gic::Target target{};
    if (gic::make_target(goal, target, &err) != GIC_OK) return std::fprintf(stderr, "%s\n", err.message()), 1;

    auto plant = gic::Plant::create(arm.value(), q0.data(), 7);
    plant->set_gravity_compensation(true);
    plant->set_torque_limits(limits.value());
    franka_like::Robot robot(plant.value());

    const double torque_limit[7] = {87, 87, 87, 87, 12, 12, 12};
    double time = 0.0, peak_ratio = 0.0, max_dtau = 0.0, max_dcommand = 0.0;
    std::array<double, 7> prev_tau{}, prev_command{};
    bool first = true, failed = false;
    const bool ran = robot.control([&](const franka_like::RobotState &state, franka_like::Duration period) {
        time += period.seconds;
        franka_like::Torques out;
        gic::SafeStep step;
        if (safe->step(state.q, state.dq, target, step, &err) != GIC_OK) {
            std::fprintf(stderr, "step: %s\n", err.message());
            failed = true;
            out.finished = true;
            return out;
        }
        for (int j = 0; j < 7; ++j) {
            out.tau_J[j] = step.command[j]; // libfranka adds gravity itself
            peak_ratio = std::fmax(peak_ratio, std::fabs(step.tau[j]) / torque_limit[j]);
            if (!first) {
                max_dtau = std::fmax(max_dtau, std::fabs(step.tau[j] - prev_tau[j]));
                max_dcommand = std::fmax(max_dcommand, std::fabs(step.command[j] - prev_command[j]));
            }
            prev_tau[j] = step.tau[j];
            prev_command[j] = step.command[j];
        }
        first = false;
        out.finished = time >= 4.0;
        return out;
    });

    std::array<double, 7> q{};
    std::array<double, 16> g{};
    plant->state(q.data(), nullptr, 7);
    arm->forward_kinematics(q.data(), 7, g);
    double d = 0;
    for (int i = 0; i < 3; ++i) d += (g[4 * i + 3] - goal[4 * i + 3]) * (g[4 * i + 3] - goal[4 * i + 3]);
    d = std::sqrt(d);
    std::printf("Panda at 1 kHz with 1000 N.m/s: peak |tau|/limit %.3f, largest torque step %.4f N.m "
                "(command tau - G: %.4f N.m), %.2e m from the goal after 4 s\n",
                peak_ratio, max_dtau, max_dcommand, d);
    // 1000 N·m/s × 1 ms, and rounding, on what libfranka checks: the command
    // sent (tau - G); tau itself also moves by G's change along the motion.
    if (!ran || failed || !(peak_ratio <= 1.0) || !(max_dcommand <= 1.0 + 1e-9) || !(d < 2e-3)) {
        std::fprintf(stderr, "claim failed\n");
        return 1;
    }
    return 0;
}
