//! Gains for another arm: the paper's GIC-1 gains scaled to an arm's
//! torque limits ([`scaled_paper_gains`]).
//!
//! The paper's `K_p = K_R = 100 I₃`, `K_d = 50 I₆` were tuned for the UR5e
//! (150/28 N·m). On an arm with 20–30 N·m wrists a 0.1 m, 0.5 rad error
//! asks more of the wrist than it has at the first step, and the torque
//! limits (or the safety layer's governor) cut it from there on.

use nalgebra::{Matrix3, Matrix6, SVector};

use super::error::non_finite;
use super::{ControlError, ControlInput, Controller, LimitField, Potential};
use crate::robot::SerialArm;

/// The paper's translational and rotational stiffness `k` (N/m, N·m/rad):
/// `K_p = K_R = k I₃`.
pub const PAPER_STIFFNESS: f64 = 100.0;

/// The paper's damping `d` (N·s/m and N·m·s/rad): `K_d = d I₆`.
pub const PAPER_DAMPING: f64 = 50.0;

/// The gains [`scaled_paper_gains`] chose, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledGains {
    /// The stiffness scale `c ∈ (0, 1]`.
    pub scale: f64,
    /// `K_p = K_R = c·100` (N/m, N·m/rad, times `I₃`).
    pub stiffness: f64,
    /// `K_d = √c·50` (times `I₆`).
    pub damping: f64,
    /// The joint whose limit set the scale (0-based; the worst joint when
    /// `c = 1`).
    pub joint: usize,
    /// That joint's pull at the paper's gains as a share of its torque
    /// limit (`> share` when the gains were scaled down).
    pub paper_pull: f64,
}

impl ScaledGains {
    /// The GIC-1 controller with these gains (`K_p = K_R = stiffness·I₃`,
    /// `K_d = damping·I₆`).
    ///
    /// # Errors
    /// Never for the values [`scaled_paper_gains`] returns (they are
    /// finite and positive); [`ControlError::BadGain`] otherwise.
    pub fn controller(&self) -> Result<Controller, ControlError> {
        let k = Matrix3::identity() * self.stiffness;
        Controller::new(
            Potential::lie_group(k, k),
            Matrix6::identity() * self.damping,
        )
    }
}

/// The paper's GIC-1 gains scaled so that the elastic pull of a pose error
/// of `position_error` (m, any direction) and `rotation_error` (rad, any
/// axis) at the configuration `q` needs at most `share` of every joint's
/// torque limit `torque_limits` (N·m).
///
/// **Rule.** With the body Jacobian's columns `J_i = [v_i; ω_i]` at `q`,
/// GIC-1's wrench with `K_p = K_R = k I` has force `k‖p − p_d‖` and moment
/// `2k sin θ ≤ 2kθ` (`f_G1`), so joint `i` needs at most
/// `k(‖v_i‖ e_p + 2‖ω_i‖ e_R)` from it. The stiffness is
/// `k = c·100` with `c = min(1, minᵢ share·τ_max,i / (100(‖v_i‖e_p + 2‖ω_i‖e_R)))`,
/// and the damping `K_d = √c·50`, which keeps each mode's damping ratio
/// `ζ ∝ d/√(k·m)` for the same inertia. Gravity and the feed-forward are
/// not in the budget: leave room for them in `share` (0.5 is a common
/// choice). The rule is a bound over all error directions, so the pull in
/// a given direction is often lower.
///
/// ```
/// use gic::control::scaled_paper_gains;
/// use gic::robot::SerialArm;
/// use gic::nalgebra::SVector;
/// let xml = include_str!("../../tests/data/panda.urdf");
/// let panda = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
/// let q = SVector::<f64, 7>::from([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]);
/// let tau = SVector::<f64, 7>::from(panda.limit_arrays().unwrap().3);
/// let g = scaled_paper_gains(&panda, &q, &tau, 0.1, 0.5, 0.5)?;
/// assert!(g.scale < 1.0 && g.joint >= 4); // a 12 N·m wrist joint sets it
/// let c = g.controller()?;
/// # Ok::<(), gic::control::ControlError>(())
/// ```
///
/// # Errors
/// [`ControlError::NonFiniteInput`] for a non-finite `q`;
/// [`ControlError::BadLimit`] for a torque limit that is not finite and
/// positive (`Torque`, with the joint), an error that is negative, NaN or
/// infinite, or both zero, or a share outside `(0, 1]` (`Saturation`).
pub fn scaled_paper_gains<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    torque_limits: &SVector<f64, N>,
    position_error: f64,
    rotation_error: f64,
    share: f64,
) -> Result<ScaledGains, ControlError> {
    if let Some(e) = non_finite(q, ControlInput::Position) {
        return Err(e);
    }
    if let Some(j) = torque_limits
        .iter()
        .position(|t| !(t.is_finite() && *t > 0.0))
    {
        return Err(ControlError::BadLimit {
            what: LimitField::Torque,
            joint: Some(j),
            value: torque_limits[j],
        });
    }
    let bad = |value: f64| ControlError::BadLimit {
        what: LimitField::Saturation,
        joint: None,
        value,
    };
    if !(position_error.is_finite() && position_error >= 0.0) {
        return Err(bad(position_error));
    }
    if !(rotation_error.is_finite() && rotation_error >= 0.0) {
        return Err(bad(rotation_error));
    }
    if position_error == 0.0 && rotation_error == 0.0 {
        return Err(bad(0.0));
    }
    if !(share > 0.0 && share <= 1.0) {
        return Err(bad(share));
    }
    let (_, jb) = arm.kinematics(q);
    let (mut scale, mut joint, mut paper_pull) = (1.0f64, 0, 0.0f64);
    for i in 0..N {
        let c = jb.column(i);
        let v = libm::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        let w = libm::sqrt(c[3] * c[3] + c[4] * c[4] + c[5] * c[5]);
        let pull = PAPER_STIFFNESS * (v * position_error + 2.0 * w * rotation_error);
        let used = pull / torque_limits[i];
        if used > paper_pull {
            paper_pull = used;
            joint = i;
        }
        if pull > 0.0 {
            scale = scale.min(share * torque_limits[i] / pull);
        }
    }
    Ok(ScaledGains {
        scale,
        stiffness: PAPER_STIFFNESS * scale,
        damping: PAPER_DAMPING * libm::sqrt(scale),
        joint,
        paper_pull,
    })
}
