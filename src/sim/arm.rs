//! The arm plant `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` under an
//! [`ArmController`], and the recorder.

use nalgebra::{SVector, Vector3, Vector6};

use super::controller::ArmController;
use super::driver::{Schedule, Stepper};
use super::plant::Plant;
use super::trajectory::Trajectory;
use super::{ControlTiming, SimConfig, SimError};
use crate::control::{psi_1, psi_so3, Desired};
use crate::robot::SerialArm;
use crate::se3::Pose;
use crate::so3;

/// One recorded instant of an arm run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Joint positions.
    pub q: Vector6<f64>,
    /// Joint velocities.
    pub qd: Vector6<f64>,
    /// Joint torque the controller commanded at this instant; under
    /// zero-order hold, the command held over the period that starts here.
    pub tau: Vector6<f64>,
    /// Joint torque the actuators applied at this instant, after the plant's
    /// gravity compensation and torque limits ([`Plant::applied_torque`]);
    /// equal to `tau` for [`Plant::new`] (and so for [`simulate_arm`]).
    pub applied: Vector6<f64>,
    /// Flange pose `g = FK(q)` of the plant's arm.
    pub pose: Pose,
    /// Desired pose `g_d(t)`.
    pub desired: Pose,
    /// `Ψ_SO(3) = tr(I − R_dᵀR)`.
    pub psi_so3: f64,
    /// `Ψ_SE(3) = Ψ₁ = ½‖I − g_d⁻¹g‖²_F = Ψ_SO(3) + ½‖p − p_d‖²`.
    pub psi_se3: f64,
    /// Rotation error angle `‖log(R_dᵀR)‖` (rad).
    pub rotation_error_angle: f64,
    /// Position error `p − p_d` (m), base frame.
    pub position_error: Vector3<f64>,
    /// The controller's Lyapunov function ([`ArmController::lyapunov`] on
    /// its model; for GIC `V = ½ e_Vᵀ M̃ e_V + P`); NaN where the controller
    /// cannot evaluate it (for GIC, a `J_b` too ill-conditioned).
    pub lyapunov: f64,
    /// `∫₀ᵗ` [`ArmController::dissipation_rate`] `ds` (for GIC
    /// `∫₀ᵗ e_VᵀK_d e_V ds`), integrated as an extra state of the same ODE
    /// (so it is accurate to the integrator's tolerance).
    pub dissipated: f64,
}

/// Samples of an arm run at `t = 0, sample_period, …, duration`.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The samples, in time order (allocated once per run).
    pub samples: Vec<Sample>,
}

impl Recording {
    /// `max_t |V(t) − V(0) + ∫₀ᵗ e_VᵀK_d e_V|` over the samples: zero for an
    /// exactly dissipative loop under continuous control. NaN if any sample's
    /// `V` is NaN.
    pub fn lyapunov_residual(&self) -> f64 {
        let Some(first) = self.samples.first() else {
            return 0.0;
        };
        self.samples
            .iter()
            .map(|s| (s.lyapunov - first.lyapunov + s.dissipated).abs())
            // f64::max drops NaN, so carry it explicitly once seen.
            .fold(0.0, |a: f64, r| {
                if a.is_nan() || r.is_nan() {
                    f64::NAN
                } else {
                    a.max(r)
                }
            })
    }
}

type State = SVector<f64, 13>;

fn split(y: &State) -> (Vector6<f64>, Vector6<f64>) {
    (
        y.fixed_rows::<6>(0).into_owned(),
        y.fixed_rows::<6>(6).into_owned(),
    )
}

/// Simulate `arm` under `controller` tracking `trajectory` from `(q0, q̇0)`:
/// [`simulate_arm_on`] with `Plant::new(arm)` as the plant and `arm` as the
/// controller's model (ideal actuators, default divergence bounds
/// [`DEFAULT_MAX_JOINT_SPEED`](super::DEFAULT_MAX_JOINT_SPEED) = 50 rad/s and
/// [`DEFAULT_MAX_TORQUE`](super::DEFAULT_MAX_TORQUE) = 1e5 N·m).
///
/// Errors as [`simulate_arm_on`]; in particular a run that blows up is
/// [`SimError::Diverged`], never `Ok`.
pub fn simulate_arm(
    arm: &SerialArm<6>,
    controller: &dyn ArmController,
    trajectory: &dyn Trajectory,
    q0: &Vector6<f64>,
    qd0: &Vector6<f64>,
    config: &SimConfig,
) -> Result<Recording, SimError> {
    simulate_arm_on(
        &Plant::new(arm),
        arm,
        controller,
        trajectory,
        q0,
        qd0,
        config,
    )
}

/// Simulate `plant` under `controller`, which computes its torque on `model`,
/// tracking `trajectory` from `(q0, q̇0)`.
///
/// The state is `(q, q̇, D)` with
/// `q̈ = plant.arm.forward_dynamics(q, q̇, τ_applied)`,
/// `τ_applied = plant.applied_torque(model, q, τ)` and
/// `Ḋ = controller.dissipation_rate(model, …)`. With
/// [`ControlTiming::Continuous`] the command `τ` is recomputed in every
/// integrator stage (with `previous = None`); with
/// [`ControlTiming::ZeroOrderHold`] once at each period start, given the
/// previous period's command as `previous`, and held (what the robot is sent
/// is held; see [`Plant::gravity_compensation`]). Allocates only the sample
/// vector, once.
///
/// **Divergence.** The state and the command are checked against
/// `plant.max_joint_speed` and `plant.max_torque` at every interval boundary
/// (so every recorded sample), and inside the integrator at every stage it
/// evaluates (the speed always, the command under continuous control). The
/// first excess ends the run with [`SimError::Diverged`] at the time of that
/// evaluation, so the reported time is at most one control interval after
/// the first boundary or stage that showed it. A stage of a step the
/// integrator would have rejected counts too: the check is conservative.
///
/// Errors: [`SimError::InvalidConfig`] for a bad `config` or `plant`;
/// [`SimError::Diverged`]; [`SimError::Control`] and [`SimError::Robot`]
/// with the time of the refused evaluation; the integrator's errors.
pub fn simulate_arm_on(
    plant: &Plant,
    model: &SerialArm<6>,
    controller: &dyn ArmController,
    trajectory: &dyn Trajectory,
    q0: &Vector6<f64>,
    qd0: &Vector6<f64>,
    config: &SimConfig,
) -> Result<Recording, SimError> {
    plant.validate()?;
    let sched = Schedule::new(config)?;
    let mut stepper = Stepper::new(config.integrator);
    let mut samples = Vec::with_capacity(sched.n_samples + 1);
    let mut y = State::zeros();
    y.fixed_rows_mut::<6>(0).copy_from(q0);
    y.fixed_rows_mut::<6>(6).copy_from(qd0);
    let total = sched.n_samples * sched.per_sample;
    let held_timing = matches!(config.timing, ControlTiming::ZeroOrderHold { .. });
    let mut previous: Option<Vector6<f64>> = None;
    for i in 0..=total {
        let t = sched.time(i);
        let (q, qd) = split(&y);
        plant.check_speed(t, &qd)?;
        let desired = trajectory.desired(t);
        let tau = controller
            .command(model, &q, &qd, &desired, previous.as_ref())
            .map_err(|error| SimError::Control { t, error })?;
        plant.check_torque(t, &tau)?;
        let sent = plant.sent(model, &q, &tau);
        if i % sched.per_sample == 0 {
            let applied = plant.actuate(&q, &sent);
            let tau = Torques { tau, applied };
            samples.push(record(
                plant.arm, model, controller, t, &q, &qd, &tau, &desired, y[12],
            ));
        }
        if i == total {
            break;
        }
        let held = if held_timing {
            previous = Some(tau);
            Some(sent)
        } else {
            None
        };
        let mut rhs = |s: f64, y: &State| -> Result<State, SimError> {
            let (q, qd) = split(y);
            plant.check_speed(s, &qd)?;
            let d = trajectory.desired(s);
            let sent = match held {
                Some(sent) => sent,
                None => {
                    let tau = controller
                        .command(model, &q, &qd, &d, None)
                        .map_err(|error| SimError::Control { t: s, error })?;
                    plant.check_torque(s, &tau)?;
                    plant.sent(model, &q, &tau)
                }
            };
            let applied = plant.actuate(&q, &sent);
            let qdd = plant
                .arm
                .forward_dynamics(&q, &qd, &applied)
                .map_err(|error| SimError::Robot { t: s, error })?;
            let mut out = State::zeros();
            out.fixed_rows_mut::<6>(0).copy_from(&qd);
            out.fixed_rows_mut::<6>(6).copy_from(&qdd);
            out[12] = controller
                .dissipation_rate(model, &q, &qd, &d)
                .map_err(|error| SimError::Control { t: s, error })?;
            Ok(out)
        };
        y = stepper.advance(&mut rhs, t, sched.time(i + 1), &y)?;
    }
    Ok(Recording { samples })
}

/// Commanded and applied torque at one instant.
struct Torques {
    tau: Vector6<f64>,
    applied: Vector6<f64>,
}

#[allow(clippy::too_many_arguments)]
fn record(
    arm: &SerialArm<6>,
    model: &SerialArm<6>,
    controller: &dyn ArmController,
    t: f64,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    torques: &Torques,
    desired: &Desired,
    dissipated: f64,
) -> Sample {
    let g = arm.forward_kinematics(q);
    let g_d = desired.pose;
    Sample {
        t,
        q: *q,
        qd: *qd,
        tau: torques.tau,
        applied: torques.applied,
        pose: g,
        desired: g_d,
        psi_so3: psi_so3(g.rotation(), g_d.rotation()),
        psi_se3: psi_1(&g, &g_d),
        rotation_error_angle: so3::log(&(g_d.rotation().inverse() * g.rotation())).norm(),
        position_error: g.translation() - g_d.translation(),
        lyapunov: controller
            .lyapunov(model, q, qd, desired)
            .unwrap_or(f64::NAN),
        dissipated,
    }
}
