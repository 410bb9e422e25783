//! The arm plant `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` under an
//! [`ArmController`], and the recorder.

use nalgebra::{SVector, Vector3, Vector6};

use super::arm_state::ArmState;
use super::controller::ArmController;
use super::driver::{Schedule, Stepper};
use super::environment::Environment;
use super::plant::{Plant, RangeStop};
use super::trajectory::Trajectory;
use super::{ControlTiming, SimConfig, SimError};
use crate::control::{psi_1, psi_so3, velocity_error, Desired};
use crate::robot::{JointTrig, SerialArm};
use crate::se3::Pose;
use crate::so3;

/// One recorded instant of a run of an `N`-joint arm (default 6).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Sample<const N: usize = 6> {
    /// Time (s).
    pub t: f64,
    /// Joint positions.
    pub q: SVector<f64, N>,
    /// Joint velocities.
    pub qd: SVector<f64, N>,
    /// Joint torque the controller commanded at this instant; under
    /// zero-order hold, the command held over the period that starts here.
    pub tau: SVector<f64, N>,
    /// Joint torque the actuators applied at this instant, after the plant's
    /// gravity compensation and torque limits ([`Plant::applied_torque`]);
    /// equal to `tau` for [`Plant::new`] (and so for [`simulate_arm`]).
    pub applied: SVector<f64, N>,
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
    /// The environment's body wrench `F_ext = [f; m]` (N, N·m) at the
    /// controlled frame at this instant ([`simulate_arm_with_environment`]); zero
    /// without an environment.
    pub external: Vector6<f64>,
    /// `∫₀ᵗ (V − wV*_d)ᵀF_ext ds` (J): the work of the environment on the
    /// velocity error, integrated as an extra state (zero without an
    /// environment). `V*_d` is the desired twist seen from the actual frame
    /// ([`desired_velocity_star`](crate::control::desired_velocity_star)),
    /// on the plant's kinematics; `w` is the law's
    /// [`ArmController::port_weight`] (1 for the plain law: `(V − V*_d)ᵀF_ext`).
    pub port_work_error: f64,
    /// `∫₀ᵗ VᵀF_ext ds` (J): the work of the environment on the arm,
    /// integrated as an extra state (zero without an environment).
    pub port_work: f64,
    /// The law's internal state at this instant
    /// ([`ArmController::initial_state`]: for [`SafeController`](crate::control::SafeController)
    /// the energy tank's content, J); `None` for a law without one.
    pub internal_state: Option<f64>,
}

/// Samples of a run of an `N`-joint arm (default 6) at
/// `t = 0, sample_period, …, duration`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Recording<const N: usize = 6> {
    /// The samples, in time order (allocated once per run).
    pub samples: Vec<Sample<N>>,
    /// Every hard stop at an end of a joint range, in time order (empty
    /// without [`Plant::joint_ranges`], and whenever no joint reached its
    /// range).
    pub range_stops: Vec<RangeStop>,
}

impl<const N: usize> Recording<N> {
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

    /// `max_t |V(t) − V(0) + ∫₀ᵗ e_VᵀK_d e_V − ∫₀ᵗ (V − V*_d)ᵀF_ext|` over
    /// the samples: the residual of the port identity, zero for an exactly
    /// passive loop under continuous control (equal to
    /// [`Recording::lyapunov_residual`] without an environment). NaN if any
    /// sample's `V` is NaN.
    pub fn port_residual(&self) -> f64 {
        let Some(first) = self.samples.first() else {
            return 0.0;
        };
        self.samples
            .iter()
            .map(|s| (s.lyapunov - first.lyapunov + s.dissipated - s.port_work_error).abs())
            .fold(0.0, |a: f64, r| {
                if a.is_nan() || r.is_nan() {
                    f64::NAN
                } else {
                    a.max(r)
                }
            })
    }
}

/// Simulate `arm` under `controller` tracking `trajectory` from `(q0, q̇0)`:
/// [`simulate_arm_on`] with `Plant::new(arm)` as the plant and `arm` as the
/// controller's model (ideal actuators, default divergence bounds
/// [`DEFAULT_MAX_JOINT_SPEED`](super::DEFAULT_MAX_JOINT_SPEED) = 50 rad/s and
/// [`DEFAULT_MAX_TORQUE`](super::DEFAULT_MAX_TORQUE) = 1e5 N·m).
///
/// Errors as [`simulate_arm_on`]; in particular a run that blows up is
/// [`SimError::Diverged`], never `Ok`.
pub fn simulate_arm<const N: usize>(
    arm: &SerialArm<N>,
    controller: &dyn ArmController<N>,
    trajectory: &dyn Trajectory,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    config: &SimConfig,
) -> Result<Recording<N>, SimError> {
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
/// `Ḋ = controller.dissipation_rate(model, …)` (free space; for an
/// environment see [`simulate_arm_with_environment`]). With
/// [`ControlTiming::Continuous`] the command `τ` is recomputed in every
/// integrator stage (with `previous = None`); with
/// [`ControlTiming::ZeroOrderHold`] once at each period start, given the
/// previous period's command as `previous`, and held (what the robot is sent
/// is held; see [`Plant::gravity_compensation`]). Allocates only the sample
/// vector, once.
///
/// **Divergence.** The joint speeds are checked against
/// `plant.max_joint_speed` at every interval boundary (so every recorded
/// sample; before the controller runs) and in every integrator stage; the
/// command against `plant.max_torque` (and for being finite) at every
/// boundary and, under continuous control, in every stage. The first
/// evaluation that sees an excess ends the run with [`SimError::Diverged`]
/// at its time. So an excess that lasts to the next boundary is reported at
/// most one interval (the hold period, or the recording period under
/// continuous control) after it began, and a blow-up inside one interval is
/// reported from the stage that first saw it, before the integrator spends
/// its step budget. A stage of a step the integrator would have rejected
/// counts too: the check is conservative.
///
/// **Joint ranges** ([`Plant::joint_ranges`]) are checked at every interval
/// boundary after the integrator: a hard stop is listed in
/// [`Recording::range_stops`], or the run fails with
/// [`SimError::JointRange`].
///
/// Errors: [`SimError::InvalidConfig`] for a bad `config` or `plant`;
/// [`SimError::Diverged`]; [`SimError::JointRange`]; [`SimError::Control`] and [`SimError::Robot`]
/// with the time of the refused evaluation; the integrator's errors.
pub fn simulate_arm_on<const N: usize>(
    plant: &Plant<N>,
    model: &SerialArm<N>,
    controller: &dyn ArmController<N>,
    trajectory: &dyn Trajectory,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    config: &SimConfig,
) -> Result<Recording<N>, SimError> {
    plant.validate()?;
    if controller.initial_state().is_some() {
        run::<N, 2>(plant, None, model, controller, trajectory, q0, qd0, config)
    } else {
        run::<N, 1>(plant, None, model, controller, trajectory, q0, qd0, config)
    }
}

/// [`simulate_arm_on`] with an environment acting on the controlled frame
/// (the interaction port; models in [`Push`](super::Push),
/// [`Wall`](super::Wall), [`CompliantContact`](super::CompliantContact)).
///
/// The ODE integrates `M_p q̈ + C_p q̇ + G_p = τ_applied + J_bᵀF_ext` with
/// `F_ext = environment.wrench(t, g, V)` at the controlled frame of
/// `plant.arm` (`g = FK(q)`, `V = J_b q̇`; flange, or TCP with a tool). The
/// external torque is added after the actuators: torque limits do not clip
/// it. Besides `(q, q̇, D)` the state carries the port integrals
/// `∫(V − wV*_d)ᵀF_ext` (`w` the law's [`ArmController::port_weight`]) and `∫VᵀF_ext` ([`Sample::port_work_error`],
/// [`Sample::port_work`]), and every sample records the wrench
/// ([`Sample::external`]). The environment is called in every integrator
/// stage and at every recorded sample.
///
/// Errors as [`simulate_arm_on`], plus [`SimError::InvalidConfig`] if the
/// environment returns a non-finite wrench.
#[allow(clippy::too_many_arguments)]
pub fn simulate_arm_with_environment<const N: usize>(
    plant: &Plant<N>,
    environment: &dyn Environment,
    model: &SerialArm<N>,
    controller: &dyn ArmController<N>,
    trajectory: &dyn Trajectory,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    config: &SimConfig,
) -> Result<Recording<N>, SimError> {
    plant.validate()?;
    let env = Some(environment);
    if controller.initial_state().is_some() {
        run::<N, 4>(plant, env, model, controller, trajectory, q0, qd0, config)
    } else {
        run::<N, 3>(plant, env, model, controller, trajectory, q0, qd0, config)
    }
}

/// The environment's wrench at a state and what it does there.
struct Port<const N: usize> {
    /// `F_ext`.
    wrench: Vector6<f64>,
    /// `J_bᵀF_ext`.
    torque: SVector<f64, N>,
    /// `(V − wV*_d)ᵀF_ext`, `w` the law's port weight.
    power_error: f64,
    /// `VᵀF_ext`.
    power: f64,
}

/// The port at `q` (its trigonometry `trig`).
fn port<const N: usize>(
    plant: &Plant<N>,
    env: &dyn Environment,
    t: f64,
    trig: &JointTrig<N>,
    qd: &SVector<f64, N>,
    desired: &Desired,
    weight: f64,
) -> Result<Port<N>, SimError> {
    let g = plant.arm.forward_kinematics_at(trig);
    let jb = plant.arm.body_jacobian_at(trig);
    let v = jb * qd;
    let wrench = env.wrench(t, &g, &v);
    if !wrench.iter().all(|x| x.is_finite()) {
        return Err(SimError::InvalidConfig(
            "the environment returned a non-finite wrench",
        ));
    }
    let e_v = velocity_error(&g, &v, &desired.pose, &desired.velocity);
    // V − wV*_d = e_V + (1 − w)V*_d, V*_d = V − e_V.
    let e_v = if weight == 1.0 {
        e_v
    } else {
        e_v + (v - e_v) * (1.0 - weight)
    };
    Ok(Port {
        torque: jb.transpose() * wrench,
        power_error: e_v.dot(&wrench),
        power: v.dot(&wrench),
        wrench,
    })
}

/// The run behind the public functions; `E` = 1 (free space) or 3 (with
/// `env`): the extra state components, one more (2, 4) for a law with an
/// internal state, which is then `extra[E − 1]`.
#[allow(clippy::too_many_arguments)]
fn run<const N: usize, const E: usize>(
    plant: &Plant<N>,
    env: Option<&dyn Environment>,
    model: &SerialArm<N>,
    controller: &dyn ArmController<N>,
    trajectory: &dyn Trajectory,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    config: &SimConfig,
) -> Result<Recording<N>, SimError> {
    const { assert!(E >= 1 && E <= 4) };
    let stateful = E == 2 || E == 4;
    let sched = Schedule::new(config)?;
    let mut stepper = Stepper::new(config.integrator);
    let mut samples = Vec::with_capacity(sched.n_samples + 1);
    let mut y = ArmState::<N, E>::zeros();
    y.q = *q0;
    y.qd = *qd0;
    if stateful {
        y.extra[E - 1] = controller.initial_state().unwrap_or(0.0);
    }
    let total = sched.n_samples * sched.per_sample;
    let held_timing = matches!(config.timing, ControlTiming::ZeroOrderHold { .. });
    let mut previous: Option<SVector<f64, N>> = None;
    let mut range_stops = Vec::new();
    for i in 0..=total {
        let t = sched.time(i);
        let (q, qd) = (y.q, y.qd);
        plant.check_speed(t, &qd)?;
        let desired = trajectory.desired(t);
        let x0 = stateful.then(|| y.extra[E - 1]);
        let commanded = controller
            .command_with_state(
                model,
                &q,
                &qd,
                &desired,
                previous.as_ref(),
                x0.unwrap_or(0.0),
            )
            .map_err(|error| SimError::Control { t, error })?;
        let tau = commanded.tau;
        plant.check_torque(t, &tau)?;
        let sent = plant.sent(model, &q, &tau);
        let x = stateful.then(|| y.extra[E - 1]);
        if i % sched.per_sample == 0 {
            let trig = JointTrig::new(&q);
            let applied = plant.actuate(&trig, &sent);
            let tau = Torques { tau, applied };
            let mut sample = record(
                plant.arm, model, controller, t, &q, &qd, &tau, &desired, y.extra[0], x,
            );
            if let Some(env) = env {
                let w = controller
                    .port_weight(model, &q, &qd, &desired)
                    .map_err(|error| SimError::Control { t, error })?;
                sample.external = port(plant, env, t, &trig, &qd, &desired, w)?.wrench;
                sample.port_work_error = y.extra[1];
                sample.port_work = y.extra[2];
            }
            samples.push(sample);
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
        // Under a hold the law's state moves once per period, by its own rule.
        let x_after = commanded.after_hold;
        let mut rhs = |s: f64, y: &ArmState<N, E>| -> Result<ArmState<N, E>, SimError> {
            let (q, qd) = (y.q, y.qd);
            plant.check_speed(s, &qd)?;
            let d = trajectory.desired(s);
            let x = y.extra[E - 1];
            let mut x_rate = 0.0;
            let sent = match held {
                Some(sent) => sent,
                None => {
                    let c = controller
                        .command_with_state(model, &q, &qd, &d, None, x)
                        .map_err(|error| SimError::Control { t: s, error })?;
                    plant.check_torque(s, &c.tau)?;
                    x_rate = c.rate;
                    plant.sent(model, &q, &c.tau)
                }
            };
            // One trigonometry of q for the plant's passes at this stage.
            let trig = JointTrig::new(&q);
            let mut applied = plant.actuate(&trig, &sent);
            let mut out = ArmState::<N, E>::zeros();
            let state = stateful.then_some(x);
            // With an environment the port's weight and the dissipation
            // come from one call (the safety layer: one evaluation).
            let mut dissipation = None;
            if let Some(env) = env {
                let wd = controller
                    .port_weight_and_dissipation(model, &q, &qd, &d, state)
                    .map_err(|error| SimError::Control { t: s, error })?;
                dissipation = Some(wd.dissipation);
                let p = port(plant, env, s, &trig, &qd, &d, wd.port_weight)?;
                applied += p.torque;
                out.extra[1] = p.power_error;
                out.extra[2] = p.power;
            }
            let qdd = plant.acceleration(s, &trig, &qd, &applied)?;
            out.q = qd;
            out.qd = qdd;
            out.extra[0] = match (dissipation, state) {
                (Some(power), _) => Ok(power),
                (None, Some(x)) => controller.dissipation_with_state(model, &q, &qd, &d, x),
                (None, None) => controller.dissipation_rate(model, &q, &qd, &d),
            }
            .map_err(|error| SimError::Control { t: s, error })?;
            if stateful {
                out.extra[E - 1] = x_rate;
            }
            Ok(out)
        };
        y = stepper.advance(&mut rhs, t, sched.time(i + 1), &y)?;
        if stateful && held_timing {
            y.extra[E - 1] = x_after;
        }
        plant.enforce_ranges(sched.time(i + 1), &mut y.q, &mut y.qd, |s| {
            range_stops.push(s)
        })?;
    }
    Ok(Recording {
        samples,
        range_stops,
    })
}

/// Commanded and applied torque at one instant.
struct Torques<const N: usize> {
    tau: SVector<f64, N>,
    applied: SVector<f64, N>,
}

#[allow(clippy::too_many_arguments)]
fn record<const N: usize>(
    arm: &SerialArm<N>,
    model: &SerialArm<N>,
    controller: &dyn ArmController<N>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    torques: &Torques<N>,
    desired: &Desired,
    dissipated: f64,
    state: Option<f64>,
) -> Sample<N> {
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
        lyapunov: match state {
            Some(x) => controller.lyapunov_with_state(model, q, qd, desired, x),
            None => controller.lyapunov(model, q, qd, desired),
        }
        .unwrap_or(f64::NAN),
        dissipated,
        external: Vector6::zeros(),
        port_work_error: 0.0,
        port_work: 0.0,
        internal_state: state,
    }
}
