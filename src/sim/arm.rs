//! The arm plant `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` under a GIC controller,
//! and the recorder.

use nalgebra::{SVector, Vector3, Vector6};

use super::driver::{Schedule, Stepper};
use super::trajectory::Trajectory;
use super::{ControlTiming, SimConfig, SimError};
use crate::control::{psi_1, psi_so3, Controller};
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
    /// Joint torque at this instant; under zero-order hold, the torque held
    /// over the period that starts here.
    pub tau: Vector6<f64>,
    /// Flange pose `g = FK(q)`.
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
    /// Lyapunov function `V = ½ e_Vᵀ M̃ e_V + P`; NaN where `J_b` is too
    /// ill-conditioned for the controller to evaluate it.
    pub lyapunov: f64,
    /// `∫₀ᵗ e_VᵀK_d e_V ds`, integrated as an extra state of the same ODE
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

/// Simulate `arm` under `controller` tracking `trajectory` from `(q0, q̇0)`.
///
/// The state is `(q, q̇, ∫e_VᵀK_d e_V)`; `q̈ = arm.forward_dynamics(q, q̇, τ)`.
/// With [`ControlTiming::Continuous`] the torque is recomputed in every
/// integrator stage; with [`ControlTiming::ZeroOrderHold`] at each period
/// start and held. Allocates only the sample vector, once.
///
/// Errors: [`SimError::InvalidConfig`] for a bad `config`, and the first
/// controller, model or integrator error (with its time where it has one).
pub fn simulate_arm(
    arm: &SerialArm<6>,
    controller: &Controller,
    trajectory: &dyn Trajectory,
    q0: &Vector6<f64>,
    qd0: &Vector6<f64>,
    config: &SimConfig,
) -> Result<Recording, SimError> {
    let sched = Schedule::new(config)?;
    let mut stepper = Stepper::new(config.integrator);
    let mut samples = Vec::with_capacity(sched.n_samples + 1);
    let mut y = State::zeros();
    y.fixed_rows_mut::<6>(0).copy_from(q0);
    y.fixed_rows_mut::<6>(6).copy_from(qd0);
    let total = sched.n_samples * sched.per_sample;
    for i in 0..=total {
        let t = sched.time(i);
        let (q, qd) = split(&y);
        let desired = trajectory.desired(t);
        let tau = controller.torque(arm, &q, &qd, &desired)?;
        if i % sched.per_sample == 0 {
            samples.push(record(arm, controller, t, &q, &qd, &tau, &desired, y[12]));
        }
        if i == total {
            break;
        }
        let held = match config.timing {
            ControlTiming::Continuous => None,
            ControlTiming::ZeroOrderHold { .. } => Some(tau),
        };
        let mut rhs = |s: f64, y: &State| -> Result<State, SimError> {
            let (q, qd) = split(y);
            let d = trajectory.desired(s);
            let tau = match held {
                Some(tau) => tau,
                None => controller.torque(arm, &q, &qd, &d)?,
            };
            let qdd = arm.forward_dynamics(&q, &qd, &tau)?;
            let mut out = State::zeros();
            out.fixed_rows_mut::<6>(0).copy_from(&qd);
            out.fixed_rows_mut::<6>(6).copy_from(&qdd);
            out[12] = controller.dissipation_rate(arm, &q, &qd, &d)?;
            Ok(out)
        };
        y = stepper.advance(&mut rhs, t, sched.time(i + 1), &y)?;
    }
    Ok(Recording { samples })
}

#[allow(clippy::too_many_arguments)]
fn record(
    arm: &SerialArm<6>,
    controller: &Controller,
    t: f64,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    tau: &Vector6<f64>,
    desired: &crate::control::Desired,
    dissipated: f64,
) -> Sample {
    let g = arm.forward_kinematics(q);
    let g_d = desired.pose;
    Sample {
        t,
        q: *q,
        qd: *qd,
        tau: *tau,
        pose: g,
        desired: g_d,
        psi_so3: psi_so3(g.rotation(), g_d.rotation()),
        psi_se3: psi_1(&g, &g_d),
        rotation_error_angle: so3::log(&(g_d.rotation().inverse() * g.rotation())).norm(),
        position_error: g.translation() - g_d.translation(),
        lyapunov: controller.lyapunov(arm, q, qd, desired).unwrap_or(f64::NAN),
        dissipated,
    }
}
