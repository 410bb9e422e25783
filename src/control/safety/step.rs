//! [`SafeStep`]: what one safe step commanded, and why.

use nalgebra::{SVector, Vector6};

use super::RobotGravity;
use crate::lie::se3::Pose;

/// What one safe step commanded, and why. Joint-space fields have `N`
/// entries (6 by default), task-space fields six.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SafeStep<const N: usize = 6> {
    /// The full joint torque `τ` (N·m), `|τᵢ| ≤ limitᵢ`.
    pub tau: SVector<f64, N>,
    /// The model's gravity torque `G(q)` (N·m), payload included.
    pub gravity: SVector<f64, N>,
    /// The gravity torque of the arm alone, without the model's payload
    /// (N·m; [`SerialArm::arm_gravity`](crate::robot::SerialArm::arm_gravity)): `gravity` when there is none.
    pub arm_gravity: SVector<f64, N>,
    /// Weight of the feed-forward `M q̈_r + C q̇_r`: 1 nominal, 0 the passive
    /// law. Includes the singularity blend and the reference-speed fade.
    pub feedforward_weight: f64,
    /// Scale `s` of `K_d` from the sampled-loop bound: 1 means the full `K_d`.
    pub damping_scale: f64,
    /// Whether the governor or the torque limits cut a joint's torque, the
    /// tank blended toward the passive law, or the torque-rate limit acted.
    pub saturated: bool,
    /// Whether the governor or the torque limits cut a joint's torque.
    pub governed: bool,
    /// Whether a joint had to be clamped because its gravity and elastic
    /// torque alone exceeded the limit in the passive law, the elastic
    /// wrench overflowed and was dropped, or the tank was empty and the
    /// torque still drew on it (only in tracking with `w < 1`, where the
    /// moving target does work on `cΦ` that no torque refuses; the content
    /// is held at `−c(P − Φ)`). Outside the energy argument.
    pub clamped: bool,
    /// Whether the torque-rate limit acted. It bounds the change of the
    /// command sent, [`SafeStep::command`] of the controller's
    /// [`RobotGravity`] (`τ − G` by default, libfranka's `τ_d`), from one
    /// [`SafeController::step`](super::SafeController::step) to the next.
    pub rate_limited: bool,
    /// The weight `α ∈ [0, 1]` of the main torque (stages 1–3) against the
    /// passive law: 1 unless the tank is low.
    pub tank_weight: f64,
    /// The tank's level `T = F + c(P − Φ)` (J), ≥ 0: what the layer may still
    /// add beyond the passive law.
    pub tank: f64,
    /// The tank's content `F` (J) at this step, kept in `[−c(P − Φ),
    /// reserve]` (so the gap `c(P − Φ)` is `tank − tank_content`).
    pub tank_content: f64,
    /// `Ḟ = −V̇ − dissipation` (W): the rate [`SafeController::step`](super::SafeController::step)
    /// integrates over the period, so that `V + F` changes only by the spill
    /// and by the work of forces from outside (a payload, a contact). While
    /// the tank is overdrawn (flagged in [`Self::clamped`]) it is the rate
    /// of the content's floor, `−d(c(P − Φ))/dt`: the level stays at 0.
    pub tank_rate: f64,
    /// The plain law's storage at this state (J):
    /// `V = ½ėᵀMė + cP + B (+ ½(q − q_n)ᵀK_n(q − q_n))`, `ė = q̇ − w q̇_r`,
    /// `B` the range barrier.
    pub storage: f64,
    /// `V̇` (W) under the commanded torque, from the power balance
    /// `ėᵀ(τ − M q̈_r − C q̇_r − G) + ∂(cP)·e_V + q̇ᵀ∂B − ẇ ėᵀM q̇_r` (exact
    /// under continuous control; `q̇_r`, `q̈_r` weighted by `w`, `ẇ q̇_r` the
    /// weight's own move).
    pub storage_rate: f64,
    /// The smaller of `φ_t'(P_t)`, `φ_r'(P_r)` of the passive fallback's
    /// saturated potential, in `(0, 1]` (1 inside its quadratic region).
    /// 0 only where an overflowed wrench was dropped.
    pub elastic_scale: f64,
    /// The dimensionless [`conditioning`](super::conditioning) of `J_b` (0 at a singularity).
    pub conditioning: f64,
    /// The singularity part of the feed-forward weight, before the speed
    /// fade (1 in regulation).
    pub singularity_weight: f64,
    /// The speed guard's joint torque (N·m): `−ψᵢ(q̇ᵢ)`, zero while
    /// `|q̇ᵢ| ≤` [`SPEED_GUARD_ONSET`](super::SPEED_GUARD_ONSET)`·limitᵢ`, opposing `q̇ᵢ`.
    pub guard_torque: SVector<f64, N>,
    /// The barrier's joint torque near the ends of the ranges (N·m):
    /// `−∂B/∂q` and its damping; zero away from them.
    pub barrier_torque: SVector<f64, N>,
    /// The impact brake's joint torque (N·m,
    /// [`SafeController::with_impact_energy`](super::SafeController::with_impact_energy)): `J_vᵀF_b`, zero without it.
    pub brake_torque: SVector<f64, N>,
    /// `period · u`, `u ≥ λ_max(M⁻¹D)` for the applied incremental damping
    /// `D = sJ_bᵀK_dJ_b + diag(ψᵢ') + (barrier damping)`: below the margin by
    /// construction; the loop is stable below 2.
    pub sampled_rate: f64,
    /// Velocity error `e_V = V − V*_d` (body frame).
    pub e_v: Vector6<f64>,
    /// The applied elastic wrench (body frame; N, N·m): `c f_G`, blended
    /// toward the saturated one by `1 − α`.
    pub f_g: Vector6<f64>,
    /// The potential `cP` of the wrapped law at this state (J).
    pub potential: f64,
    /// Power the tank spills at its top (W), ≥ 0: under continuous control,
    /// `V + F + ∫dissipation` changes only by the external work.
    pub dissipation: f64,
    /// `s·λ_min(K_d) / (c·κ·period/2)`: the sampled loop's stiffness
    /// check (Jury's `β > α/2` for the stiffest mode with the weakest
    /// damping, `proofs-notes/safety.md` §4); [`SafeController::new`](super::SafeController::new) fixes
    /// `c` so that it stays ≥ 2.
    pub stiffness_margin: f64,
    /// What to log, one flag per stage that acted at this step (issue 23.4;
    /// [`SafeStep::governed`] and [`SafeStep::rate_limited`] are the
    /// governor's and the rate limit's):
    /// the joint-range barrier (`barrier_torque ≠ 0`).
    pub barrier_acted: bool,
    /// The joint-speed guard (`guard_torque ≠ 0`).
    pub guard_acted: bool,
    /// The singularity blend (`singularity_weight < 1`: the feed-forward
    /// faded near a singularity).
    pub singularity_blended: bool,
    /// The tank's blend toward the passive law (`tank_weight < 1`).
    pub tank_blended: bool,
    /// The position error `‖p − p_d‖` (m) of the controlled frame to the
    /// applied target ([`SafeStep::target`]).
    pub position_error: f64,
    /// The rotation error `θ ∈ [0, π]` (rad), the angle of `R_dᵀR`.
    pub rotation_error: f64,
    /// The target applied at this step, `g_d` of the law (and of the pose
    /// errors): the requested one unless [`SafeController::step`](super::SafeController::step) is still
    /// paying a change toward it ([`SafeController::set_controller`](super::SafeController::set_controller)).
    pub target: Pose,
    /// The target requested at this step (`desired.pose`).
    pub requested_target: Pose,
    /// The applied stiffness `κ` (N/m; GIC-1: `max(λ_max K_p, 2λ_max
    /// K_R)`, GIC-2: `λ_max K_ξ`; the stiffest direction).
    pub stiffness: f64,
    /// `κ` of the gains requested by [`SafeController::set_controller`](super::SafeController::set_controller).
    pub requested_stiffness: f64,
    /// The energy (J) the change of target or gains put into the storage at
    /// this step, paid from the tank (negative: released into it).
    pub change_energy: f64,
    /// What a released change could not put into the full tank (J, ≥ 0):
    /// `V + F` drops by it.
    pub change_spill: f64,
    /// Whether the applied target or gains still differ from the requested
    /// ones (the tank could not pay the whole change yet).
    pub change_pending: bool,
}

impl<const N: usize> SafeStep<N> {
    /// `τ − G(q)`: the command for a robot that compensates the gravity of
    /// its links and of the model's payload itself, such as UR's
    /// `direct_torque` interface with the payload set on the pendant, or
    /// libfranka told the load with `setLoad` (REFERENCE §7). The same as
    /// [`SafeStep::command`]`(`[`RobotGravity::ArmAndPayload`]`)`.
    pub fn gravity_compensated(&self) -> SVector<f64, N> {
        self.tau - self.gravity
    }

    /// The command for a robot that adds `robot` gravity itself (N·m):
    /// `τ − G_arm(q)` ([`RobotGravity::Arm`]), `τ − G(q)`
    /// ([`RobotGravity::ArmAndPayload`]) or `τ` ([`RobotGravity::None`]).
    pub fn command(&self, robot: RobotGravity) -> SVector<f64, N> {
        match robot {
            RobotGravity::Arm => self.tau - self.arm_gravity,
            RobotGravity::ArmAndPayload => self.tau - self.gravity,
            RobotGravity::None => self.tau,
        }
    }

    /// Whether no limit, blend, guard, barrier or damping adjustment acted:
    /// then `tau` is bit for bit [`Controller::torque`](crate::control::Controller::torque) (for `N = 6`).
    pub fn is_nominal(&self) -> bool {
        self.feedforward_weight == 1.0
            && self.damping_scale == 1.0
            && !self.saturated
            && self.tank_weight == 1.0
            && self.guard_torque == SVector::<f64, N>::zeros()
            && self.barrier_torque == SVector::<f64, N>::zeros()
            && self.brake_torque == SVector::<f64, N>::zeros()
    }
}
