// gic.hpp: header-only C++17 wrappers over the C ABI of gic (gic.h).
//
// Each handle class owns one C handle (unique ownership, move-only) and frees
// it in its destructor. Nothing here throws: constructors of handles are
// static functions returning gic::Result<T> (a value or an Error, test with
// ok()), methods return the GicStatus of the C call and take an optional
// gic::Error* for the message. The rules of gic.h hold: one handle is used by
// one thread at a time; only the functions gic.h lists as real-time safe may
// run on the real-time thread (Safe::step, Law::torque, the Arm kinematics
// and dynamics, make_target*, Plant::step): they allocate nothing, and
// neither do these wrappers around them.
#ifndef GIC_HPP
#define GIC_HPP

#include <array>
#include <cstddef>
#include <memory>
#include <utility>

#include "gic.h"

namespace gic {

using Status = GicStatus;
using Target = GicTarget;
using SafeStep = GicSafeStep;

// The C ABI's version string (the crate version, e.g. "0.1.0").
inline const char *version() noexcept { return gic_version(); }

// The name of a status code ("GIC_ERROR_NON_FINITE", ...).
inline const char *status_name(Status s) noexcept { return gic_status_name(static_cast<int32_t>(s)); }

// A call's status and message (the C GicError; no allocation).
class Error {
  public:
    Error() noexcept : raw_{} { raw_.status = GIC_OK; }
    Status status() const noexcept { return raw_.status; }
    // NUL-terminated UTF-8; empty after a success.
    const char *message() const noexcept { return raw_.message; }
    bool ok() const noexcept { return raw_.status == GIC_OK; }
    GicError *raw() noexcept { return &raw_; }

  private:
    GicError raw_;
};

namespace detail {
inline GicError *raw(Error *e) noexcept { return e ? e->raw() : nullptr; }
template <class T, void (*Free)(T *)> struct Deleter {
    void operator()(T *p) const noexcept { Free(p); }
};
template <class T, void (*Free)(T *)> using Owned = std::unique_ptr<T, Deleter<T, Free>>;
} // namespace detail

// A value or the Error that prevented it.
template <class T> class Result {
  public:
    bool ok() const noexcept { return error_.ok(); }
    explicit operator bool() const noexcept { return ok(); }
    T &value() & noexcept { return value_; }
    T &&value() && noexcept { return std::move(value_); }
    T *operator->() noexcept { return &value_; }
    const Error &error() const noexcept { return error_; }
    Error *error_ptr() noexcept { return &error_; }

  private:
    T value_{};
    Error error_{};
};

// A target from a row-major 4x4 pose and optional twist and twist rate.
inline Status make_target(const std::array<double, 16> &pose, Target &out, Error *err = nullptr,
                          const std::array<double, 6> *velocity = nullptr,
                          const std::array<double, 6> *acceleration = nullptr) noexcept {
    return gic_target_from_pose(pose.data(), velocity ? velocity->data() : nullptr,
                                acceleration ? acceleration->data() : nullptr, &out, detail::raw(err));
}

// A target from a position (m) and a unit quaternion (x, y, z, w).
inline Status make_target(const std::array<double, 3> &position, const std::array<double, 4> &quaternion_xyzw,
                          Target &out, Error *err = nullptr, const std::array<double, 6> *velocity = nullptr,
                          const std::array<double, 6> *acceleration = nullptr) noexcept {
    return gic_target_from_position_quaternion(position.data(), quaternion_xyzw.data(),
                                               velocity ? velocity->data() : nullptr,
                                               acceleration ? acceleration->data() : nullptr, &out,
                                               detail::raw(err));
}

class Arm {
  public:
    static Result<Arm> ur5e() noexcept {
        Result<Arm> r;
        GicArm *h = nullptr;
        if (gic_arm_ur5e(&h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    // The chain from `base` to `tip` of a URDF document (NUL-terminated).
    static Result<Arm> from_urdf(const char *xml, const char *base, const char *tip) noexcept {
        Result<Arm> r;
        GicArm *h = nullptr;
        if (gic_arm_from_urdf(xml, base, tip, &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    static Result<Arm> from_urdf_file(const char *path, const char *base, const char *tip) noexcept {
        Result<Arm> r;
        GicArm *h = nullptr;
        if (gic_arm_from_urdf_file(path, base, tip, &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    Result<Arm> clone() const noexcept {
        Result<Arm> r;
        GicArm *h = nullptr;
        if (gic_arm_clone(get(), &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }

    // 6 or 7; 0 for an empty (moved-from) handle.
    std::size_t joint_count() const noexcept {
        std::size_t n = 0;
        if (gic_arm_joint_count(get(), &n, nullptr) != GIC_OK) return 0;
        return n;
    }
    Status set_armature(const double *armature, std::size_t n, Error *err = nullptr) noexcept {
        return gic_arm_set_armature(get(), armature, n, detail::raw(err));
    }
    template <std::size_t N> Status set_armature(const std::array<double, N> &a, Error *err = nullptr) noexcept {
        return set_armature(a.data(), N, err);
    }
    Status set_payload(double mass, const std::array<double, 3> &com, const std::array<double, 9> &inertia,
                       Error *err = nullptr) noexcept {
        return gic_arm_set_payload(get(), mass, com.data(), inertia.data(), detail::raw(err));
    }
    Status forward_kinematics(const double *q, std::size_t n, std::array<double, 16> &pose,
                              Error *err = nullptr) const noexcept {
        return gic_arm_forward_kinematics(get(), q, n, pose.data(), detail::raw(err));
    }
    Status body_jacobian(const double *q, std::size_t n, double *jb, std::size_t jb_len,
                         Error *err = nullptr) const noexcept {
        return gic_arm_body_jacobian(get(), q, n, jb, jb_len, detail::raw(err));
    }
    Status mass_matrix(const double *q, std::size_t n, double *m, std::size_t m_len,
                       Error *err = nullptr) const noexcept {
        return gic_arm_mass_matrix(get(), q, n, m, m_len, detail::raw(err));
    }
    Status gravity(const double *q, std::size_t n, double *g, std::size_t g_len,
                   Error *err = nullptr) const noexcept {
        return gic_arm_gravity(get(), q, n, g, g_len, detail::raw(err));
    }

    GicArm *get() const noexcept { return h_.get(); }
    explicit operator bool() const noexcept { return h_ != nullptr; }

  private:
    detail::Owned<GicArm, gic_arm_free> h_;
};

class Law {
  public:
    // kind: GIC_LAW_GIC1, GIC_LAW_GIC2, GIC_LAW_GIC2_EXACT; gains row-major.
    static Result<Law> create(uint32_t kind, const std::array<double, 9> &k_translation,
                              const std::array<double, 9> &k_rotation, const std::array<double, 36> &kd) noexcept {
        Result<Law> r;
        GicLaw *h = nullptr;
        if (gic_law_new(kind, k_translation.data(), k_rotation.data(), kd.data(), &h, r.error_ptr()->raw()) ==
            GIC_OK)
            r.value().h_.reset(h);
        return r;
    }
    // k·I gains (the paper's: 100, 100, 50).
    static Result<Law> isotropic(uint32_t kind, double k_translation, double k_rotation, double kd) noexcept {
        Result<Law> r;
        GicLaw *h = nullptr;
        if (gic_law_new_isotropic(kind, k_translation, k_rotation, kd, &h, r.error_ptr()->raw()) == GIC_OK)
            r.value().h_.reset(h);
        return r;
    }
    // The plain law's torque (no limits).
    Status torque(const Arm &arm, const double *q, const double *qd, std::size_t n, const Target &target,
                  double *tau, std::size_t tau_len, Error *err = nullptr) const noexcept {
        return gic_law_torque(get(), arm.get(), q, qd, n, &target, tau, tau_len, detail::raw(err));
    }

    GicLaw *get() const noexcept { return h_.get(); }
    explicit operator bool() const noexcept { return h_ != nullptr; }

  private:
    detail::Owned<GicLaw, gic_law_free> h_;
};

class Limits {
  public:
    static Result<Limits> ur5e() noexcept {
        Result<Limits> r;
        GicLimits *h = nullptr;
        if (gic_limits_ur5e(&h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    static Result<Limits> from_arm(const Arm &arm) noexcept {
        Result<Limits> r;
        GicLimits *h = nullptr;
        if (gic_limits_from_arm(arm.get(), &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    static Result<Limits> create(const double *torque, const double *joint_speed, std::size_t n) noexcept {
        Result<Limits> r;
        GicLimits *h = nullptr;
        if (gic_limits_new(torque, joint_speed, n, &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    Status set_torque_rate(const double *rate, std::size_t n, Error *err = nullptr) noexcept {
        return gic_limits_set_torque_rate(get(), rate, n, detail::raw(err));
    }
    Status set_joint_ranges(const double *lower, const double *upper, std::size_t n, Error *err = nullptr) noexcept {
        return gic_limits_set_joint_ranges(get(), lower, upper, n, detail::raw(err));
    }

    GicLimits *get() const noexcept { return h_.get(); }
    explicit operator bool() const noexcept { return h_ != nullptr; }

  private:
    detail::Owned<GicLimits, gic_limits_free> h_;
};

class Safe {
  public:
    // The checked constructor (SafeController::new): law, limits and arm are copied.
    static Result<Safe> create(const Law &law, const Limits &limits, double period_s, const Arm &arm) noexcept {
        Result<Safe> r;
        GicSafe *h = nullptr;
        if (gic_safe_new(law.get(), limits.get(), period_s, arm.get(), &h, r.error_ptr()->raw()) == GIC_OK)
            r.value().h_.reset(h);
        return r;
    }
    // One safe step; real-time safe.
    Status step(const double *q, const double *qd, std::size_t n, const Target &target, SafeStep &out,
                Error *err = nullptr) noexcept {
        return gic_safe_step(get(), q, qd, n, &target, &out, detail::raw(err));
    }
    template <std::size_t N>
    Status step(const std::array<double, N> &q, const std::array<double, N> &qd, const Target &target,
                SafeStep &out, Error *err = nullptr) noexcept {
        return step(q.data(), qd.data(), N, target, out, err);
    }
    Status set_sampling_margin(double margin, Error *err = nullptr) noexcept {
        return gic_safe_set_sampling_margin(get(), margin, detail::raw(err));
    }
    Status set_tank_reserve(double reserve, Error *err = nullptr) noexcept {
        return gic_safe_set_tank_reserve(get(), reserve, detail::raw(err));
    }
    Status set_initial_torque(uint32_t kind, const double *torque, std::size_t n, Error *err = nullptr) noexcept {
        return gic_safe_set_initial_torque(get(), kind, torque, n, detail::raw(err));
    }
    // Provisional (gic.h): rebuilds the layer; not for the real-time thread.
    // Which gravity the robot adds itself (GIC_ROBOT_GRAVITY_*): what
    // SafeStep::command is and what a torque-rate limit bounds.
    Status set_robot_gravity(uint32_t kind, Error *err = nullptr) noexcept {
        return gic_safe_set_robot_gravity(get(), kind, detail::raw(err));
    }
    Status set_law(const Law &law, Error *err = nullptr) noexcept {
        return gic_safe_set_law(get(), law.get(), detail::raw(err));
    }
    Status reset(Error *err = nullptr) noexcept { return gic_safe_reset(get(), detail::raw(err)); }
    std::size_t joint_count() const noexcept {
        std::size_t n = 0;
        if (gic_safe_joint_count(get(), &n, nullptr) != GIC_OK) return 0;
        return n;
    }

    GicSafe *get() const noexcept { return h_.get(); }
    explicit operator bool() const noexcept { return h_ != nullptr; }

  private:
    detail::Owned<GicSafe, gic_safe_free> h_;
};

class Plant {
  public:
    static Result<Plant> create(const Arm &arm, const double *q0, std::size_t n) noexcept {
        Result<Plant> r;
        GicPlant *h = nullptr;
        if (gic_plant_new(arm.get(), q0, n, &h, r.error_ptr()->raw()) == GIC_OK) r.value().h_.reset(h);
        return r;
    }
    Status set_gravity_compensation(bool on, Error *err = nullptr) noexcept {
        return gic_plant_set_gravity_compensation(get(), on ? 1 : 0, detail::raw(err));
    }
    Status set_torque_limits(const Limits &limits, Error *err = nullptr) noexcept {
        return gic_plant_set_torque_limits(get(), limits.get(), detail::raw(err));
    }
    Status step(const double *sent, std::size_t n, double dt, Error *err = nullptr) noexcept {
        return gic_plant_step(get(), sent, n, dt, detail::raw(err));
    }
    Status state(double *q, double *qd, std::size_t n, double *t = nullptr, Error *err = nullptr) const noexcept {
        return gic_plant_state(get(), q, qd, n, t, detail::raw(err));
    }

    GicPlant *get() const noexcept { return h_.get(); }
    explicit operator bool() const noexcept { return h_ != nullptr; }

  private:
    detail::Owned<GicPlant, gic_plant_free> h_;
};

} // namespace gic

#endif // GIC_HPP
