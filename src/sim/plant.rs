//! What the simulator integrates: the true arm, its actuators and the
//! divergence bounds that end a run that has blown up.

use nalgebra::SVector;

use super::error::{Divergence, SimError};
use crate::robot::SerialArm;

/// Default [`Plant::max_joint_speed`] (rad/s). 16 × the UR5e's rated joint
/// speed of π rad/s (REFERENCE §7) and 5.5 × the largest speed of the paper's
/// runs on the two usable models (9.0 rad/s, GIC-2 regulation, 1 ms hold),
/// yet far below what a diverging loop reaches: a sampled loop past its
/// stability limit grows by `|1 − hλ|` per hold (≈ 200 for the official
/// UR5e table without armature at 1 ms), so it crosses 50 rad/s within a
/// hold or two of leaving the physical range. No real arm joint runs this
/// fast; a simulated one that does is no longer following a command.
pub const DEFAULT_MAX_JOINT_SPEED: f64 = 50.0;

/// Default [`Plant::max_torque`] (N·m). 670 × the UR5e's largest rated joint
/// torque (150 N·m) and 480 × the largest command of the paper's runs
/// (208 N·m). A command beyond it is finite but no actuator can deliver it;
/// near a singularity the unguarded law commands 4.5e7 N·m
/// (`sim_arm::wrist_singularity_run_is_an_error_not_ok`).
pub const DEFAULT_MAX_TORQUE: f64 = 1e5;

/// The simulated robot (`N` joints, default 6): its true dynamics, its
/// actuators and the bounds beyond which a run counts as diverged.
///
/// The controller of [`simulate_arm_on`](super::simulate_arm_on) sees its
/// own model; the ODE integrates `plant.arm`:
/// `M_p(q) q̈ + C_p(q, q̇) q̇ + G_p(q) = τ_applied`.
///
/// **Order of enforcement**, from the controller's command `τ` at the state
/// `q` (see [`Plant::applied_torque`]):
/// 1. with `gravity_compensation`, the robot is sent `τ − G_model(q)` (the
///    controller's model) and adds its own `G_p(q)`;
/// 2. with `torque_limits`, each joint of the result is clamped to
///    `±limit` (what the actuators can deliver).
///
/// The divergence bounds act on the state and the command, not on the applied
/// torque: see [`SimError::Diverged`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant<'a, const N: usize = 6> {
    /// The true dynamics (may differ from the controller's model: other
    /// masses, a payload, armature).
    pub arm: &'a SerialArm<N>,
    /// Per-joint actuator limits (N·m), each finite and > 0; `None` (the
    /// default): no saturation.
    pub torque_limits: Option<SVector<f64, N>>,
    /// The robot compensates gravity itself with `arm`'s `G(q)`, as UR's
    /// `direct_torque` does (default `false`). It is sent `τ − G_model(q)`
    /// and applies `τ − G_model(q) + G_plant(q)`. Under a zero-order hold the
    /// sent value is held and the robot's own `G_plant(q(t))` follows the
    /// state (its internal loop is much faster than the command rate).
    pub gravity_compensation: bool,
    /// Divergence bound on every `|q̇ⱼ|` (rad/s); > 0, `f64::INFINITY` turns
    /// it off. Default [`DEFAULT_MAX_JOINT_SPEED`].
    pub max_joint_speed: f64,
    /// Divergence bound on every commanded `|τⱼ|` (N·m); > 0,
    /// `f64::INFINITY` turns it off (a non-finite command is still an
    /// error). Default [`DEFAULT_MAX_TORQUE`].
    pub max_torque: f64,
}

impl<'a, const N: usize> Plant<'a, N> {
    /// `arm` with ideal actuators (no limits, no gravity compensation) and
    /// the default divergence bounds [`DEFAULT_MAX_JOINT_SPEED`] and
    /// [`DEFAULT_MAX_TORQUE`].
    pub fn new(arm: &'a SerialArm<N>) -> Self {
        Self {
            arm,
            torque_limits: None,
            gravity_compensation: false,
            max_joint_speed: DEFAULT_MAX_JOINT_SPEED,
            max_torque: DEFAULT_MAX_TORQUE,
        }
    }

    /// Checks the fields.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if a torque limit is not finite and > 0,
    /// or a divergence bound is NaN or ≤ 0 (+∞ is accepted: "off").
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some(l) = &self.torque_limits {
            if !l.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(SimError::InvalidConfig(
                    "plant torque limits must be finite and > 0",
                ));
            }
        }
        // NaN and ≤ 0 are refused; +∞ passes.
        let positive = |x: f64| x > 0.0;
        if !positive(self.max_joint_speed) || !positive(self.max_torque) {
            return Err(SimError::InvalidConfig(
                "plant max_joint_speed and max_torque must be > 0 (+inf for no bound)",
            ));
        }
        Ok(())
    }

    /// The torque the actuators apply at `q` when the controller, using
    /// `model`, commands `tau`: `τ − G_model(q) + G_plant(q)` with gravity
    /// compensation (else `τ`), then clamped to `±torque_limits`. Exactly `τ`
    /// for [`Plant::new`].
    pub fn applied_torque(
        &self,
        model: &SerialArm<N>,
        q: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.actuate(q, &self.sent(model, q, tau))
    }

    /// What the robot receives for a command `tau` at `q`.
    pub(crate) fn sent(
        &self,
        model: &SerialArm<N>,
        q: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        if self.gravity_compensation {
            tau - model.gravity(q)
        } else {
            *tau
        }
    }

    /// What the actuators deliver at `q` when the robot holds `sent`.
    pub(crate) fn actuate(&self, q: &SVector<f64, N>, sent: &SVector<f64, N>) -> SVector<f64, N> {
        let mut out = if self.gravity_compensation {
            sent + self.arm.gravity(q)
        } else {
            *sent
        };
        if let Some(l) = &self.torque_limits {
            for (x, l) in out.iter_mut().zip(l.iter()) {
                *x = x.clamp(-l, *l);
            }
        }
        out
    }

    /// `Err(Diverged { JointSpeed })` if some `|q̇ⱼ| > max_joint_speed` or is
    /// non-finite.
    pub(crate) fn check_speed(&self, t: f64, qd: &SVector<f64, N>) -> Result<(), SimError> {
        check_bound(t, Divergence::JointSpeed, qd, self.max_joint_speed)
    }

    /// `Err(Diverged { Torque })` if some `|τⱼ| > max_torque` or is non-finite.
    pub(crate) fn check_torque(&self, t: f64, tau: &SVector<f64, N>) -> Result<(), SimError> {
        check_bound(t, Divergence::Torque, tau, self.max_torque)
    }
}

/// The first non-finite entry, else the largest `|vⱼ|` if it exceeds `bound`.
fn check_bound<const N: usize>(
    t: f64,
    quantity: Divergence,
    v: &SVector<f64, N>,
    bound: f64,
) -> Result<(), SimError> {
    let worst = match v.iter().position(|x| !x.is_finite()) {
        Some(j) => Some(j),
        None => {
            let j = v.iamax();
            (v[j].abs() > bound).then_some(j)
        }
    };
    match worst {
        None => Ok(()),
        Some(joint) => Err(SimError::Diverged {
            t,
            quantity,
            joint,
            value: v[joint],
            bound,
        }),
    }
}
