//! The paper's simulation setup (REFERENCE §5, recovered from the authors'
//! scripts): start, regulation target, tracking trajectory, gains, the three
//! controllers and the timing.
//!
//! The two cases on any arm ([`Case`]): from a start `q₀` (at rest) to the
//! target `g_d = (Rot(n, π − ε) R₀, p_d)` with `R₀ = FK(q₀).R`,
//! `n = (1, 1, 1)/√3`, `ε = 0.01` and a given position `p_d`; regulation
//! holds `g_d`, tracking follows the 2 s [`PaperCubic`] from `FK(q₀)` to
//! `g_d`. The UR5e's case is REFERENCE §5's [`q0`] and `p_d = (−0.5, 0.3,
//! 0.5)` ([`ur5e_case`]); the free functions [`regulation_target`],
//! [`regulation`] and [`tracking_trajectory`] are that case.
//!
//! ```
//! use gic::robot::SerialArm;
//! use gic::sim::paper;
//!
//! let arm = SerialArm::ur5e_seo2024();
//! assert_eq!(paper::ur5e_case().target(&arm), paper::regulation_target(&arm));
//! ```

use nalgebra::{Matrix3, Matrix6, SVector, Vector3, Vector6};

use super::trajectory::{ConstantPose, PaperCubic};
use super::{ControlTiming, Integrator, SimConfig};
use crate::control::{ControlError, Controller, Potential};
use crate::robot::SerialArm;
use crate::se3::Pose;
use crate::so3;

/// Run length (s).
pub const DURATION: f64 = 5.0;
/// Duration `T` of the tracking cubic (s); the goal is held afterwards.
pub const TRAJECTORY_DURATION: f64 = 2.0;
/// Torque update period of the authors' zero-order hold (s).
pub const CONTROL_PERIOD: f64 = 1e-3;
/// Metric sampling period (s).
pub const SAMPLE_PERIOD: f64 = 0.01;
/// The regulation target's rotation is `Rot(n, π − ε) R₀` with this `ε`.
pub const ROTATION_EPSILON: f64 = 0.01;
/// The authors' singularity fallback threshold on `|det J_b|`.
pub const FALLBACK_DET: f64 = 0.01;

/// `q₀ = [0.2, −0.5, 0.4, 0.6, −0.5, 0.2]` rad (`q̇₀ = 0`).
pub fn q0() -> Vector6<f64> {
    Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2)
}

/// The paper's target position on the UR5e, `p_d = (−0.5, 0.3, 0.5)` m.
pub fn target_position() -> Vector3<f64> {
    Vector3::new(-0.5, 0.3, 0.5)
}

/// The paper's regulation and tracking cases on an `N`-joint arm: start
/// `q0` (at rest) and target position `target_position`; the target
/// rotation is `Rot(n, θ) R₀`, the paper's `θ = π − ε` unless
/// [`Case::with_rotation_angle`] says otherwise (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case<const N: usize> {
    /// Start configuration (rad), at rest.
    pub q0: SVector<f64, N>,
    /// Target position `p_d` (m, base frame).
    pub target_position: Vector3<f64>,
    /// Angle `θ` of the target rotation about `n = (1, 1, 1)/√3` (rad); the
    /// paper's `π − ε` by default.
    pub rotation_angle: f64,
}

impl<const N: usize> Case<N> {
    /// The case from `q0` to `target_position`.
    pub fn new(q0: SVector<f64, N>, target_position: Vector3<f64>) -> Self {
        Self {
            q0,
            target_position,
            rotation_angle: core::f64::consts::PI - ROTATION_EPSILON,
        }
    }

    /// The same case with the target rotated by `angle` (rad) about `n`
    /// instead of `π − ε`.
    pub fn with_rotation_angle(self, angle: f64) -> Self {
        Self {
            rotation_angle: angle,
            ..self
        }
    }

    /// The case from `q0` to the start position moved by `offset` (m, base
    /// frame): `p_d = FK(q₀).p + offset` on `arm`.
    pub fn with_offset(arm: &SerialArm<N>, q0: SVector<f64, N>, offset: Vector3<f64>) -> Self {
        let p0 = *arm.forward_kinematics(&q0).translation();
        Self::new(q0, p0 + offset)
    }

    /// `g_d = (Rot(n, θ) · R₀, p_d)` with `n = (1, 1, 1)/√3`, `θ` the
    /// [`Case::rotation_angle`] (`π − ε`, `ε = ` [`ROTATION_EPSILON`], by
    /// default), `R₀ = FK(q₀).R` on `arm` (a base-frame axis,
    /// left-multiplied).
    pub fn target(&self, arm: &SerialArm<N>) -> Pose {
        let r0 = *arm.forward_kinematics(&self.q0).rotation();
        let n = Vector3::new(1.0, 1.0, 1.0) / libm::sqrt(3.0);
        let r = so3::exp(&(n * self.rotation_angle));
        Pose::new(r * r0, self.target_position)
    }

    /// The regulation case: hold [`Case::target`].
    pub fn regulation(&self, arm: &SerialArm<N>) -> ConstantPose {
        ConstantPose::new(self.target(arm))
    }

    /// The tracking case: [`PaperCubic`] from `FK(q₀)` to [`Case::target`]
    /// over [`TRAJECTORY_DURATION`].
    pub fn tracking(&self, arm: &SerialArm<N>) -> PaperCubic {
        let start = arm.forward_kinematics(&self.q0);
        // TRAJECTORY_DURATION is a positive constant: nothing to check.
        PaperCubic::new_unchecked(start, self.target(arm), TRAJECTORY_DURATION)
    }
}

/// The UR5e's case (REFERENCE §5): [`q0`] to [`target_position`].
pub fn ur5e_case() -> Case<6> {
    Case::new(q0(), target_position())
}

/// `p_d = (−0.5, 0.3, 0.5)`, `R_d = Rot(n, π − ε) · R₀` with
/// `n = (1, 1, 1)/√3`, `ε = 0.01`, `R₀ = FK(q₀).R` (a base-frame axis,
/// left-multiplied): [`ur5e_case`]`().target(arm)`.
pub fn regulation_target(arm: &SerialArm<6>) -> Pose {
    ur5e_case().target(arm)
}

/// The regulation case as a trajectory.
pub fn regulation(arm: &SerialArm<6>) -> ConstantPose {
    ur5e_case().regulation(arm)
}

/// The tracking case: [`PaperCubic`] from `FK(q₀)` to
/// [`regulation_target`] over [`TRAJECTORY_DURATION`].
pub fn tracking_trajectory(arm: &SerialArm<6>) -> PaperCubic {
    ur5e_case().tracking(arm)
}

/// The paper's gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// `K_p` (GIC-1 position).
    pub kp: Matrix3<f64>,
    /// `K_R` (GIC-1 rotation).
    pub kr: Matrix3<f64>,
    /// `K_b` (GIC-2 translation part of `K_ξ`).
    pub kb: Matrix3<f64>,
    /// `K_ψ` (GIC-2 rotation part of `K_ξ`).
    pub kpsi: Matrix3<f64>,
    /// `K_d`.
    pub kd: Matrix6<f64>,
}

/// `K_p = K_R = K_b = K_ψ = 100 I₃`, `K_d = 50 I₆`.
pub fn gains() -> Gains {
    let k = Matrix3::identity() * 100.0;
    Gains {
        kp: k,
        kr: k,
        kb: k,
        kpsi: k,
        kd: Matrix6::identity() * 50.0,
    }
}

/// The three controllers with the paper's gains, in the order
/// GIC-1 (Lie group), GIC-2 (Lie algebra as published), GIC-2* (exact
/// gradient), without the singularity fallback.
pub fn controllers() -> Result<[(&'static str, Controller); 3], ControlError> {
    let g = gains();
    Ok([
        (
            "gic1",
            Controller::new(Potential::lie_group(g.kp, g.kr), g.kd)?,
        ),
        (
            "gic2",
            Controller::new(Potential::lie_algebra(g.kb, g.kpsi), g.kd)?,
        ),
        (
            "gic2-exact",
            Controller::new(Potential::lie_algebra_exact(g.kb, g.kpsi), g.kd)?,
        ),
    ])
}

/// [`controllers`] with the authors' fallback at `|det J_b| <` [`FALLBACK_DET`].
pub fn controllers_with_fallback() -> Result<[(&'static str, Controller); 3], ControlError> {
    let [a, b, c] = controllers()?;
    Ok([
        (a.0, a.1.with_singularity_fallback(FALLBACK_DET)),
        (b.0, b.1.with_singularity_fallback(FALLBACK_DET)),
        (c.0, c.1.with_singularity_fallback(FALLBACK_DET)),
    ])
}

/// Relative tolerance of the reproduction's Dormand–Prince integration
/// (tighter than the authors' solver defaults; `gic reproduce` uses it too).
pub const RTOL: f64 = 1e-10;

/// Absolute tolerance of the reproduction's Dormand–Prince integration.
pub const ATOL: f64 = 1e-12;

/// The authors' timing: 5 s, torque held over 1 ms, samples every 10 ms,
/// each period integrated adaptively (here Dormand–Prince at [`RTOL`],
/// [`ATOL`]).
pub fn sim_config() -> SimConfig {
    SimConfig {
        duration: DURATION,
        integrator: Integrator::DormandPrince {
            rtol: RTOL,
            atol: ATOL,
        },
        timing: ControlTiming::ZeroOrderHold {
            period: CONTROL_PERIOD,
        },
        sample_period: SAMPLE_PERIOD,
    }
}
