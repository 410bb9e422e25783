//! Desired trajectories `t ↦ (g_d, V_d, V̇_d)` with analytic body-frame
//! velocity and acceleration.

use nalgebra::{Rotation3, SVector, Vector3, Vector6};

use super::SimError;
use crate::control::Desired;
use crate::robot::SerialArm;
use crate::{se3::Pose, so3};

/// A desired motion: pose `g_d(t)`, body velocity `V_d(t)` (with
/// `ġ_d = g_d V̂_d`) and its time derivative `V̇_d(t)`.
pub trait Trajectory {
    /// `(g_d, V_d, V̇_d)` at time `t` (s).
    fn desired(&self, t: f64) -> Desired;
}

/// Regulation: `g_d` fixed, `V_d = V̇_d = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantPose {
    /// The target `g_d`.
    pub pose: Pose,
}

impl ConstantPose {
    /// Hold `pose`.
    pub fn new(pose: Pose) -> Self {
        Self { pose }
    }
}

impl Trajectory for ConstantPose {
    fn desired(&self, _t: f64) -> Desired {
        Desired::at_rest(self.pose)
    }
}

/// The paper's tracking trajectory (REFERENCE §5): over `[0, T]`
/// `p_d(t) = p₀ + s(t)(p_f − p₀)` and `R_d(t) = R₀ exp(s(t) ŵ_f)` with
/// `w_f = log(R₀ᵀR_f)`, `s = 3τ² − 2τ³`, `τ = t/T`; the start is held for
/// `t < 0` and the goal for `t ≥ T`.
///
/// Body velocity `V_d = [R_dᵀ ṗ_d; ṡ w_f]` (`exp(sŵ_f)` commutes with `ŵ_f`,
/// so `R_dᵀṘ_d = ṡ ŵ_f`), and
/// `V̇_d = [R_dᵀ p̈_d − ω_d × R_dᵀ ṗ_d; s̈ w_f]`, the cross term from
/// `d/dt R_dᵀ = −ω̂_d R_dᵀ`. `V̇_d` jumps at `t = 0` and `t = T`
/// (`s̈ = ±6/T²` there); the value for `t ≥ T` is 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCubic {
    p0: Vector3<f64>,
    pf: Vector3<f64>,
    r0: Rotation3<f64>,
    w_f: Vector3<f64>,
    duration: f64,
}

impl PaperCubic {
    /// From `start` to `goal` over `duration` seconds (finite, > 0). The
    /// rotation follows the shortest geodesic `log(R₀ᵀR_f)`; at exactly π
    /// its direction is the one `so3::log` picks.
    pub fn new(start: Pose, goal: Pose, duration: f64) -> Result<Self, SimError> {
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(SimError::InvalidConfig(
                "trajectory duration must be finite and > 0",
            ));
        }
        Ok(Self::new_unchecked(start, goal, duration))
    }

    pub(crate) fn new_unchecked(start: Pose, goal: Pose, duration: f64) -> Self {
        let r0 = *start.rotation();
        Self {
            p0: *start.translation(),
            pf: *goal.translation(),
            r0,
            w_f: so3::log(&(r0.inverse() * goal.rotation())),
            duration,
        }
    }

    /// `w_f = log(R₀ᵀR_f)`.
    pub fn rotation_axis_angle(&self) -> Vector3<f64> {
        self.w_f
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// `(s, ṡ, s̈)` of the cubic time scaling at `t` (clamped outside `[0, T)`).
    pub fn time_scaling(&self, t: f64) -> (f64, f64, f64) {
        cubic_time_scaling(t, self.duration)
    }
}

/// `(s, ṡ, s̈)` of `s = 3τ² − 2τ³`, `τ = t/T`, at `t` (0 before `t = 0`, 1
/// from `t = T` on, NaN for a NaN `t`): [`PaperCubic`]'s time scaling,
/// shared with the other blended targets.
pub(crate) fn cubic_time_scaling(t: f64, big_t: f64) -> (f64, f64, f64) {
    if t.is_nan() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    if t < 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if t >= big_t {
        return (1.0, 0.0, 0.0);
    }
    let tau = t / big_t;
    (
        tau * tau * (3.0 - 2.0 * tau),
        6.0 * tau * (1.0 - tau) / big_t,
        (6.0 - 12.0 * tau) / (big_t * big_t),
    )
}

impl Trajectory for PaperCubic {
    fn desired(&self, t: f64) -> Desired {
        let dp = self.pf - self.p0;
        geodesic(&self.p0, &dp, &self.r0, &self.w_f, self.time_scaling(t))
    }
}

/// A joint-space path `q(t) = q_a + s(t)(q_b − q_a)` with the paper's cubic
/// `s(t) = 3τ² − 2τ³`, `τ = t/T` (held at the ends), seen through the arm's
/// kinematics: `g_d = FK(q(t))`, `V_d = J_b(q) q̇`, `V̇_d = J_b q̈ + J̇_b q̇`
/// (body frame), for an arm of any number `N` of joints (default 6). Used
/// to drive a target through a singularity.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath<const N: usize = 6> {
    arm: SerialArm<N>,
    start: SVector<f64, N>,
    end: SVector<f64, N>,
    duration: f64,
}

impl<const N: usize> JointPath<N> {
    /// The path from `start` to `end` (rad) over `duration` (s) on `arm`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-finite joint value or a duration
    /// that is not finite and > 0.
    pub fn new(
        arm: &SerialArm<N>,
        start: SVector<f64, N>,
        end: SVector<f64, N>,
        duration: f64,
    ) -> Result<Self, SimError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SimError::InvalidConfig(
                "joint path duration must be finite and > 0",
            ));
        }
        if !start.iter().chain(end.iter()).all(|x| x.is_finite()) {
            return Err(SimError::InvalidConfig(
                "joint path end points must be finite",
            ));
        }
        Ok(Self {
            arm: arm.clone(),
            start,
            end,
            duration,
        })
    }

    /// `(q, q̇, q̈)` of the path at time `t` (s).
    pub fn joints(&self, t: f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
        let big_t = self.duration;
        let (s, sd, sdd) = if t.is_nan() {
            (f64::NAN, f64::NAN, f64::NAN)
        } else if t <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if t >= big_t {
            (1.0, 0.0, 0.0)
        } else {
            let u = t / big_t;
            (
                u * u * (3.0 - 2.0 * u),
                6.0 * u * (1.0 - u) / big_t,
                (6.0 - 12.0 * u) / (big_t * big_t),
            )
        };
        let d = self.end - self.start;
        (self.start + d * s, d * sd, d * sdd)
    }
}

impl<const N: usize> Trajectory for JointPath<N> {
    fn desired(&self, t: f64) -> Desired {
        let (q, qd, qdd) = self.joints(t);
        let (g, j) = self.arm.kinematics(&q);
        let jdot = self.arm.body_jacobian_dot(&q, &qd);
        Desired {
            pose: g,
            velocity: j * qd,
            acceleration: j * qdd + jdot * qd,
            wrench: Default::default(),
        }
    }
}

/// `(g_d, V_d, V̇_d)` of `p = p₀ + s·Δp`, `R = R₀ exp(s ŵ_f)` for a time
/// scaling `(s, ṡ, s̈)`: `V_d = [Rᵀṗ; ṡ w_f]`,
/// `V̇_d = [Rᵀp̈ − ω × Rᵀṗ; s̈ w_f]` (see [`PaperCubic`]).
fn geodesic(
    p0: &Vector3<f64>,
    dp: &Vector3<f64>,
    r0: &Rotation3<f64>,
    w_f: &Vector3<f64>,
    (s, sd, sdd): (f64, f64, f64),
) -> Desired {
    let r = r0 * so3::exp(&(w_f * s));
    let rt = r.inverse();
    let v = rt * (dp * sd);
    let w = w_f * sd;
    let vd = rt * (dp * sdd) - w.cross(&v);
    let wd = w_f * sdd;
    Desired {
        pose: Pose::new(r, p0 + dp * s),
        velocity: Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z),
        acceleration: Vector6::new(vd.x, vd.y, vd.z, wd.x, wd.y, wd.z),
        wrench: Default::default(),
    }
}

/// A minimum-jerk move from one pose to another: over `[0, T]`
/// `p_d = p₀ + s(τ)(p_f − p₀)`, `R_d = R₀ exp(s(τ) ŵ_f)`, `w_f = log(R₀ᵀR_f)`,
/// with the quintic `s = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T`, whose velocity and
/// acceleration are zero at both ends (Flash and Hogan's minimum-jerk
/// profile along the geodesic). `V_d`, `V̇_d` are exact and body-frame, as
/// for [`PaperCubic`]; unlike the cubic, `V̇_d` is continuous (zero at
/// `t = 0` and `t = T`), so the feed-forward torque does not jump. The start
/// is held for `t < 0`, the goal for `t ≥ T`.
///
/// ```
/// use gic::sim::{MinimumJerk, Trajectory};
/// use gic::se3::Pose;
/// use gic::nalgebra::{Rotation3, Vector3};
/// let a = Pose::new(Rotation3::identity(), Vector3::new(0.4, 0.0, 0.3));
/// let b = Pose::new(Rotation3::from_euler_angles(0.0, 0.0, 1.0), Vector3::new(0.4, 0.2, 0.3));
/// let mj = MinimumJerk::new(a, b, 2.0)?;
/// let mid = mj.desired(1.0);
/// assert!((mid.pose.translation().y - 0.1).abs() < 1e-15); // s(½) = ½
/// assert!(mj.desired(0.0).acceleration.norm() == 0.0);
/// # Ok::<(), gic::sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumJerk {
    p0: Vector3<f64>,
    pf: Vector3<f64>,
    r0: Rotation3<f64>,
    w_f: Vector3<f64>,
    duration: f64,
}

impl MinimumJerk {
    /// From `start` to `goal` over `duration` seconds (finite, > 0), along
    /// the shortest rotation `log(R₀ᵀR_f)` (at exactly π, the direction
    /// `so3::log` picks).
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a duration that is not finite and > 0.
    pub fn new(start: Pose, goal: Pose, duration: f64) -> Result<Self, SimError> {
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(SimError::InvalidConfig(
                "trajectory duration must be finite and > 0",
            ));
        }
        let r0 = *start.rotation();
        Ok(Self {
            p0: *start.translation(),
            pf: *goal.translation(),
            r0,
            w_f: so3::log(&(r0.inverse() * goal.rotation())),
            duration,
        })
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// `(s, ṡ, s̈)` of the quintic at `t` (held outside `[0, T)`):
    /// `s = τ³(10 − 15τ + 6τ²)`, `ṡ = 30τ²(1 − τ)²/T`,
    /// `s̈ = 60τ(1 − τ)(1 − 2τ)/T²`.
    pub fn time_scaling(&self, t: f64) -> (f64, f64, f64) {
        let big_t = self.duration;
        if t.is_nan() {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        if t < 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= big_t {
            return (1.0, 0.0, 0.0);
        }
        let tau = t / big_t;
        let u = 1.0 - tau;
        (
            tau * tau * tau * (10.0 + tau * (6.0 * tau - 15.0)),
            30.0 * tau * tau * u * u / big_t,
            60.0 * tau * u * (1.0 - 2.0 * tau) / (big_t * big_t),
        )
    }
}

impl Trajectory for MinimumJerk {
    fn desired(&self, t: f64) -> Desired {
        let dp = self.pf - self.p0;
        geodesic(&self.p0, &dp, &self.r0, &self.w_f, self.time_scaling(t))
    }
}

/// A circle at constant speed with the orientation held: the position
/// turns about the axis through `center` along the unit `axis` (right-hand
/// rule) at `Ω = 2π/period` rad/s, `p_d(t) = c + Rot(a, Ωt)(p₀ − c)`, from
/// the start pose's position `p₀`; `R_d = R₀` throughout (all in the base
/// frame, m and s). With `r = p_d − c`:
/// `V_d = [R₀ᵀ(Ω a × r); 0]`, `V̇_d = [R₀ᵀ(Ω² a × (a × r)); 0]` (a constant
/// rotation adds no cross term). The motion starts at full speed: `V_d`
/// jumps at `t = 0` from rest, so start the arm moving or blend in (a
/// [`MinimumJerk`] onto the circle's start is the common lead-in). For
/// `p₀ − c` not orthogonal to `a` the path is the circle of the cone about
/// `a`, still exact.
///
/// ```
/// use gic::sim::{Circle, Trajectory};
/// use gic::se3::Pose;
/// use gic::nalgebra::{Rotation3, Vector3};
/// let start = Pose::new(Rotation3::identity(), Vector3::new(0.5, 0.0, 0.3));
/// let c = Circle::new(start, Vector3::new(0.4, 0.0, 0.3), Vector3::z(), 4.0)?;
/// let quarter = c.desired(1.0).pose; // a quarter turn about +z
/// assert!((quarter.translation() - Vector3::new(0.4, 0.1, 0.3)).norm() < 1e-15);
/// assert!((c.desired(0.3).velocity.norm() - 0.1 * c.angular_rate()).abs() < 1e-15);
/// # Ok::<(), gic::sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    r0: Rotation3<f64>,
    center: Vector3<f64>,
    radius0: Vector3<f64>,
    axis: Vector3<f64>,
    rate: f64,
}

impl Circle {
    /// The circle through `start`'s position about the line through
    /// `center` along `axis` (normalised; m), one turn per `period` seconds
    /// (a negative period turns the other way).
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-finite centre or axis, a zero
    /// axis, or a period that is not finite and non-zero.
    pub fn new(
        start: Pose,
        center: Vector3<f64>,
        axis: Vector3<f64>,
        period: f64,
    ) -> Result<Self, SimError> {
        if !(period.is_finite() && period != 0.0) {
            return Err(SimError::InvalidConfig(
                "circle period must be finite and non-zero",
            ));
        }
        let n = axis.norm();
        if !(center.iter().all(|x| x.is_finite()) && n.is_finite() && n > 0.0) {
            return Err(SimError::InvalidConfig(
                "circle centre and axis must be finite, the axis non-zero",
            ));
        }
        Ok(Self {
            r0: *start.rotation(),
            center,
            radius0: start.translation() - center,
            axis: axis / n,
            rate: 2.0 * core::f64::consts::PI / period,
        })
    }

    /// `Ω` (rad/s), signed.
    pub fn angular_rate(&self) -> f64 {
        self.rate
    }
}

impl Trajectory for Circle {
    fn desired(&self, t: f64) -> Desired {
        let r = so3::exp(&(self.axis * (self.rate * t))) * self.radius0;
        let rt = self.r0.inverse();
        let pd = self.axis.cross(&r) * self.rate;
        let pdd = self.axis.cross(&pd) * self.rate;
        let v = rt * pd;
        let a = rt * pdd;
        Desired {
            pose: Pose::new(self.r0, self.center + r),
            velocity: Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0),
            acceleration: Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
            wrench: Default::default(),
        }
    }
}
