// A controller shaped like a ros2_control plugin (controller_interface::
// ControllerInterface), on gic's C++ face. No ROS needed: the interfaces
// are plain arrays and the controller manager is main(), driving the
// library's simulated UR5e (gic::Plant) at 1 kHz.
//
// - on_configure: build the arm model, the law, the limits and the safety
//   layer (allocates: the non-real-time part).
// - on_activate: read the state, latch the current pose as the target (so
//   the arm holds still when the controller starts), reset the layer.
// - update(time, period): read the state interfaces, take the newest
//   target and the newest stiffness if any arrived, one safe step, write
//   the effort commands. No allocation, no lock, no system call.
// - Targets (a planner at 100 Hz) and stiffness changes come from another
//   thread through lock-free latest-value buffers (a triple buffer for the
//   target; an atomic pointer hand-over for a new safety layer built off the
//   real-time thread), never a blocking lock (realtime_tools' advice).
//
// Claims checked (exit status 1 otherwise): every effort within the UR5e's
// limits, every update OK, the targets and the stiffness change received,
// and the arm at the planner's last target within 2 mm after it stops.
#include <gic.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace {

constexpr std::size_t kJoints = 6;
constexpr double kPeriod = 0.001;

// Stand-ins for the ros2_control types this example does not depend on.
enum class CallbackReturn { SUCCESS, ERROR };
enum class ReturnType { OK, ERROR };
struct Time {
    double seconds;
};
struct Duration {
    double seconds;
};

// A single-producer single-consumer latest-value buffer (a triple buffer):
// write() never waits, read() never waits, and the reader always gets the
// newest complete value. Lock-free: one atomic exchange per call.
template <class T> class LatestValue {
  public:
    static_assert(std::atomic<unsigned>::is_always_lock_free, "needs a lock-free atomic");
    void write(const T &value) noexcept {
        slots_[back_] = value;
        back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
    }
    bool read(T &out) noexcept {
        if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
        front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
        out = slots_[front_];
        return true;
    }

  private:
    static constexpr unsigned kFresh = 4, kIndex = 3;
    std::array<T, 3> slots_{};
    std::atomic<unsigned> middle_{1};
    unsigned back_ = 2;  // the writer's slot
    unsigned front_ = 0; // the reader's slot
};

// A new safety layer handed to the real-time thread: the non-real-time
// side builds it (allocation, the ~2 ms arm check), the real-time side
// swaps it in with an atomic exchange and hands the old one back to be
// freed off the real-time thread.
class LayerHandOver {
  public:
    // Non-real-time: publish a new layer (frees one never taken and any retired).
    void publish(gic::Safe &&safe) noexcept {
        collect();
        auto *fresh = new (std::nothrow) gic::Safe(std::move(safe));
        delete pending_.exchange(fresh, std::memory_order_acq_rel);
    }
    // Non-real-time: free what the real-time side retired.
    void collect() noexcept { delete retired_.exchange(nullptr, std::memory_order_acq_rel); }
    // Real-time: the newest published layer, or nullptr.
    gic::Safe *take() noexcept { return pending_.exchange(nullptr, std::memory_order_acq_rel); }
    // Real-time: give back a layer; false if the slot is still full (retry later).
    bool retire(gic::Safe *old) noexcept {
        gic::Safe *expected = nullptr;
        return retired_.compare_exchange_strong(expected, old, std::memory_order_acq_rel);
    }
    ~LayerHandOver() {
        delete pending_.load();
        delete retired_.load();
    }

  private:
    std::atomic<gic::Safe *> pending_{nullptr};
    std::atomic<gic::Safe *> retired_{nullptr};
};

struct Pose {
    std::array<double, 16> m;
};

class GicImpedanceController {
  public:
    // The hardware interfaces the controller manager hands over.
    std::array<double, kJoints> state_position{}, state_velocity{}, command_effort{};

    CallbackReturn on_configure() {
        auto arm = gic::Arm::ur5e();
        if (!arm) return fail("arm", arm.error());
        gic::Error err;
        if (arm->set_armature(std::array<double, kJoints>{0.1, 0.1, 0.1, 0.1, 0.1, 0.1}, &err) != GIC_OK)
            return fail("armature", err);
        arm_ = std::move(arm.value());
        auto limits = gic::Limits::ur5e();
        if (!limits) return fail("limits", limits.error());
        limits_ = std::move(limits.value());
        auto safe = build_layer(stiffness_);
        if (!safe) return fail("safe", safe.error());
        layer_ = std::move(safe.value());
        active_ = &layer_;
        return CallbackReturn::SUCCESS;
    }

    CallbackReturn on_activate() {
        gic::Error err;
        Pose here{};
        if (arm_.forward_kinematics(state_position.data(), kJoints, here.m, &err) != GIC_OK)
            return fail("latch", err);
        if (gic::make_target(here.m, target_, &err) != GIC_OK) return fail("latch", err);
        if (active_->reset(&err) != GIC_OK) return fail("reset", err);
        return CallbackReturn::SUCCESS;
    }

    ReturnType update(const Time &, const Duration &) noexcept {
        gic::Error err;
        Pose newest;
        if (targets.read(newest)) {
            gic::Target t{};
            // A bad target is refused and the previous one kept.
            if (gic::make_target(newest.m, t, &err) == GIC_OK) {
                target_ = t;
                ++targets_taken;
            }
        }
        // One hand-over at a time: a new layer is taken once the last
        // retired one has been handed back.
        if (retiring_ == nullptr) {
            if (gic::Safe *fresh = layers.take()) {
                // The new layer's torque rate continues from the last command.
                fresh->set_initial_torque(GIC_INITIAL_TORQUE_GIVEN, last_tau_.data(), kJoints);
                retiring_ = owned_;
                owned_ = fresh;
                active_ = fresh;
                ++layers_taken;
            }
        }
        if (retiring_ != nullptr && layers.retire(retiring_)) retiring_ = nullptr;
        gic::SafeStep step;
        if (active_->step(state_position, state_velocity, target_, step, &err) != GIC_OK) {
            std::fprintf(stderr, "update: %s: %s\n", gic::status_name(err.status()), err.message());
            return ReturnType::ERROR;
        }
        // The arm compensates gravity itself (UR direct_torque): tau - G.
        for (std::size_t j = 0; j < kJoints; ++j) {
            command_effort[j] = step.command[j];
            last_tau_[j] = step.tau[j];
            peak_ratio = std::fmax(peak_ratio, std::fabs(step.tau[j]) / kTorqueLimit[j]);
        }
        return ReturnType::OK;
    }

    ~GicImpedanceController() {
        delete owned_;
        delete retiring_;
    }

    // Non-real-time: a layer of another stiffness (N/m and N·m/rad).
    gic::Result<gic::Safe> build_layer(double stiffness) const noexcept {
        auto law = gic::Law::isotropic(GIC_LAW_GIC2, stiffness, stiffness, 50.0);
        if (!law) {
            gic::Result<gic::Safe> r;
            *r.error_ptr() = law.error();
            return r;
        }
        return gic::Safe::create(law.value(), limits_, kPeriod, arm_);
    }

    LatestValue<Pose> targets;
    LayerHandOver layers;
    int targets_taken = 0, layers_taken = 0;
    double peak_ratio = 0.0;
    static constexpr double kTorqueLimit[kJoints] = {150, 150, 150, 28, 28, 28};

  private:
    static CallbackReturn fail(const char *what, const gic::Error &e) {
        std::fprintf(stderr, "%s: %s\n", what, e.message());
        return CallbackReturn::ERROR;
    }
    double stiffness_ = 300.0;
    gic::Arm arm_;
    gic::Limits limits_;
    gic::Safe layer_;             // the first layer, owned here
    gic::Safe *active_ = nullptr; // the layer in use
    gic::Safe *owned_ = nullptr;  // a handed-over layer in use (freed off the RT thread)
    gic::Safe *retiring_ = nullptr;
    gic::Target target_{};
    std::array<double, kJoints> last_tau_{};
};

} // namespace

int main() {
    const std::array<double, kJoints> q0{0.2, -1.2, 1.4, -1.6, -1.4, 0.3};
    GicImpedanceController controller;
    if (controller.on_configure() != CallbackReturn::SUCCESS) return 1;
    auto arm = gic::Arm::ur5e();
    auto limits = gic::Limits::ur5e();
    gic::Error err;
    arm->set_armature(std::array<double, kJoints>{0.1, 0.1, 0.1, 0.1, 0.1, 0.1});
    auto plant = gic::Plant::create(arm.value(), q0.data(), kJoints);
    if (!plant || plant->set_gravity_compensation(true, &err) != GIC_OK ||
        plant->set_torque_limits(limits.value(), &err) != GIC_OK)
        return std::fprintf(stderr, "plant: %s\n", err.message()), 1;

    plant->state(controller.state_position.data(), controller.state_velocity.data(), kJoints);
    if (controller.on_activate() != CallbackReturn::SUCCESS) return 1;
    std::array<double, 16> start{};
    arm->forward_kinematics(q0.data(), kJoints, start);

    // The planner: 50 targets at 100 Hz, 10 cm along the base x axis, and a
    // softer layer half-way (built here, off the real-time thread).
    std::atomic<bool> planner_done{false};
    std::array<double, 16> last_target = start;
    std::thread planner([&] {
        for (int k = 1; k <= 50; ++k) {
            Pose p{start};
            p.m[3] = start[3] + 0.1 * k / 50.0;
            controller.targets.write(p);
            last_target = p.m;
            if (k == 25) {
                auto softer = controller.build_layer(150.0);
                if (softer) controller.layers.publish(std::move(softer.value()));
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        planner_done.store(true, std::memory_order_release);
    });

    // The controller manager: update at 1 kHz until 1.5 s after the planner stops.
    auto next = std::chrono::steady_clock::now();
    int after = 0, ticks = 0;
    bool ok = true;
    while (after < 1500) {
        const Time t{ticks * kPeriod};
        plant->state(controller.state_position.data(), controller.state_velocity.data(), kJoints);
        if (controller.update(t, Duration{kPeriod}) != ReturnType::OK) {
            ok = false;
            break;
        }
        if (plant->step(controller.command_effort.data(), kJoints, kPeriod, &err) != GIC_OK) {
            std::fprintf(stderr, "plant: %s\n", err.message());
            ok = false;
            break;
        }
        ++ticks;
        if (planner_done.load(std::memory_order_acquire)) ++after;
        next += std::chrono::microseconds(1000);
        std::this_thread::sleep_until(next);
    }
    planner.join();
    controller.layers.collect();

    std::array<double, kJoints> q{};
    std::array<double, 16> g{};
    plant->state(q.data(), nullptr, kJoints);
    arm->forward_kinematics(q.data(), kJoints, g);
    double d = 0;
    for (int i = 0; i < 3; ++i) d += (g[4 * i + 3] - last_target[4 * i + 3]) * (g[4 * i + 3] - last_target[4 * i + 3]);
    d = std::sqrt(d);
    std::printf("%d updates at 1 kHz, %d targets and %d stiffness change taken, peak |tau|/limit %.3f, "
                "%.2e m from the last target\n",
                ticks, controller.targets_taken, controller.layers_taken, controller.peak_ratio, d);
    if (!ok || controller.targets_taken < 1 || controller.layers_taken != 1 || !(controller.peak_ratio <= 1.0) ||
        !(d < 2e-3)) {
        std::fprintf(stderr, "claim failed\n");
        return 1;
    }
    return 0;
}
