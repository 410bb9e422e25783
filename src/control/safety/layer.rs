//! The safety layer's type and the shares of the sampled-loop margin its
//! stages divide: a leaf below the layer's `mod.rs` (which builds and steps
//! it) and its stage files (each an `impl` block on it), so that no stage
//! imports the file that imports it.

use nalgebra::{SVector, Vector6};

use super::limits::Limits;
use super::robot_gravity::RobotGravity;
use super::{elastic, force_cap, sampled};
use crate::control::law::Controller;
use crate::control::redundant::Posture;
use crate::lie::se3::Pose;

/// Default sampled-loop margin: `period · λ_max(M⁻¹D) ≤ 1` for the applied
/// joint-space damping `D`. Half the zero-order-hold limit of 2, which is
/// also the limit with a one-sample delay, and leaves room for a plant
/// whose inertia is up to 2× lighter than the model: one or the other, not
/// both. For a loop with a known one-period delay choose 0.8 or less, and
/// below 0.5 if the plant may also be up to 2× lighter than the model
/// ([`SafeController::with_sampling_margin`]; measured under delay and lost
/// commands in `proofs-notes/safety.md` §12).
pub const DEFAULT_SAMPLING_MARGIN: f64 = 1.0;

/// Share of the sampled-loop margin that the joint-speed guard may use.
pub const SPEED_GUARD_SHARE: f64 = 0.5;

/// Share of the sampled-loop margin that the barrier's damping near the
/// ends of the joint ranges may use; `K_d` gets what the guard, the
/// barrier and the null space leave.
pub const RANGE_DAMPING_SHARE: f64 = 0.2;

/// Default elastic wrench bound of the passive fallback, as a fraction of
/// the smallest torque limit: its elastic force is at most
/// `0.75 · minᵢ τ_limit,i` newtons and its elastic moment at most as many
/// newton-metres (21 for the UR5e).
pub const DEFAULT_ELASTIC_SHARE: f64 = 0.75;

/// Share of the sampled-loop margin the null-space damping of a redundant
/// arm may use (`N > 6`): its rate `period·d·tr(M⁻¹) ≥ period·λ_max(M⁻¹·d(I
/// − J_bᵀJ̄ᵀ))` is capped at this share by lowering `d`.
pub const NULL_SPACE_SHARE: f64 = 0.25;

/// [`SafeController::new`] refuses an arm and period for which the
/// sampled-loop bound would cut `K_d` below this share of itself somewhere
/// in the workspace (a light link at a long period): the damping left
/// could not stop the arm's swing ([`ControlError::ArmTooLight`](crate::control::ControlError::ArmTooLight)).
pub const MIN_DAMPING_SCALE: f64 = 0.08;

/// The torque the robot is taken to hold before the first step, from which
/// the torque-rate limit ([`Limits::with_torque_rate`]) starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialTorque<const N: usize = 6> {
    /// `G(q)` of the model at the first step: a robot holding itself (UR's
    /// `direct_torque`, libfranka: the gravity-compensated command starts at
    /// 0). The default.
    Gravity,
    /// Zero: an interface that applies the command as sent, starting from
    /// nothing (a gravity-free plant).
    Zero,
    /// The robot's present torque (N·m, full torque, gravity included); a
    /// non-finite entry starts that joint's command sent from 0.
    Given(SVector<f64, N>),
}

/// A [`Controller`] with actuator limits, a joint-speed governor, joint-range
/// barriers, a smooth singularity blend, a sampled-loop damping bound and an
/// energy tank (see the [module docs](crate::control::safety) for the order of the stages),
/// for an `N`-joint arm (`N ≥ 6`, 6 by default; `N` comes from the
/// [`Limits`]).
///
/// Build it with [`SafeController::new`], which checks the arm and the
/// period and fixes the stiffness scale for them; keep one per robot and
/// call [`SafeController::step`] once per period.
///
/// **Redundant arms (`N > 6`).** The feed-forward uses the dynamically
/// consistent inverse `J̄`; the null-space torque `(I − J_bᵀJ̄ᵀ)τ₀` carries
/// the controller's null-space damping `−d q̇`
/// ([`Controller::with_null_space_damping`], `d` capped so that its
/// sampled-loop rate stays within [`NULL_SPACE_SHARE`] of the margin), the
/// posture task of [`SafeController::with_posture`], and the joint-range
/// barrier pushed through the null space over twice its width (so the
/// redundancy keeps a joint from its range before the task feels it),
/// weighted by the singularity blend.
///
/// **Fewer than six joints** are refused when the code is generated: a
/// constant assertion in [`SafeController::new_unchecked`] (which `new`
/// calls) fails for `N < 6`, so `cargo build` stops with "needs N >= 6
/// joints", and the compiler's note "the above error was encountered while
/// instantiating `fn SafeController::<5>::new_unchecked`" points at the
/// caller's line. `cargo check` does not see it: Rust evaluates such
/// constants only at monomorphisation, and stable Rust cannot bound a const
/// generic (`N >= 6`) in the type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeController<const N: usize = 6> {
    pub(super) controller: Controller,
    pub(super) limits: Limits<N>,
    pub(super) period: f64,
    pub(super) kd_factor: sampled::KdFactor,
    pub(super) saturation: elastic::Saturation,
    pub(super) stiffness_scale: f64,
    pub(super) margin: f64,
    /// `κ`, the potential's stiffness bound, and `λ_min(K_d)`.
    pub(super) stiffness: f64,
    pub(super) kd_min: f64,
    pub(super) blend_off: f64,
    pub(super) blend_on: f64,
    pub(super) reserve: f64,
    pub(super) initial: InitialTorque<N>,
    pub(super) robot_gravity: RobotGravity,
    pub(super) posture: Option<Posture<N>>,
    /// A bound on `λ_max(D_n)` of the posture (N·m·s/rad).
    pub(super) posture_damping: f64,
    /// The previous torque and the gravity the robot added to it (N·m).
    pub(super) previous: Option<(SVector<f64, N>, SVector<f64, N>)>,
    /// The tank's content `F` (J); `None` before the first step.
    pub(super) tank: Option<f64>,
    /// The force cap (`with_max_wrench`).
    pub(super) cap: Option<force_cap::ForceCap>,
    /// The damping bound mode by mode (`with_modal_damping`).
    pub(super) modal: bool,
    /// `E_max` (J) of the impact brake (`with_impact_energy`).
    pub(super) impact_energy: Option<f64>,
    /// The passive fallback's elastic bound (N, N·m; `with_elastic_bound`),
    /// kept to rebuild the saturation when the gains change.
    pub(super) elastic_bound: f64,
    /// A change of gains under way (`set_controller`).
    pub(super) gains: Option<GainChange>,
    /// The target applied at the previous step and its desired velocity.
    pub(super) applied: Option<(Pose, Vector6<f64>)>,
}

/// A change of gains under way (`SafeController::set_controller`, stage 0
/// in `change.rs`): the applied gains are `from` blended toward `to` at
/// `t ∈ [0, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct GainChange {
    pub from: Controller,
    pub to: Controller,
    pub t: f64,
}
