//! A single rigid body on SE(3): body-frame Euler–Poincaré dynamics
//! `M_b V̇ − ad_Vᵀ M_b V = F`, `ġ = g V̂`, and the GIC law written for it.
//!
//! Integration is in local exponential coordinates re-based at the start of
//! every interval: `g(t) = g_n exp(ξ̂(t))`, `ξ(t_n) = 0`,
//! `ξ̇ = 𝓑_ξ V` (𝓑_ξ the inverse right Jacobian, [`se3::bernoulli`]). The
//! chart state `(ξ, V)` is a plain vector, so RK4 or Dormand–Prince applies
//! unchanged, and `g` stays exactly on SE(3) (up to `exp`'s rounding).

use nalgebra::{Cholesky, Matrix3, Matrix6, SVector, Vector3, Vector6};

use super::driver::{Schedule, Stepper};
use super::trajectory::Trajectory;
use super::{ControlTiming, SimConfig, SimError};
use crate::control::{desired_acceleration_star, desired_velocity_star, Controller};
use crate::se3::{self, Pose};
use crate::so3;

/// A rigid body's spatial inertia `M_b` about its body-frame origin, in
/// body axes, translation first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    inertia: Matrix6<f64>,
    inertia_inv: Matrix6<f64>,
}

impl RigidBody {
    /// From a symmetric positive definite `M_b` (checked: finite, symmetric to
    /// 1e−12 relative, Cholesky succeeds).
    pub fn new(inertia: Matrix6<f64>) -> Result<Self, SimError> {
        let scale = inertia.abs().max();
        let bad = || {
            SimError::InvalidConfig(
                "rigid-body inertia must be finite, symmetric and positive definite",
            )
        };
        if !inertia.iter().all(|x| x.is_finite())
            || (inertia - inertia.transpose()).abs().max() > 1e-12 * scale
        {
            return Err(bad());
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        let chol = Cholesky::new(sym).ok_or_else(bad)?;
        Ok(Self {
            inertia: sym,
            inertia_inv: chol.inverse(),
        })
    }

    /// From mass `m`, centre of mass `c` (body frame) and the rotational
    /// inertia `I_c` about the centre of mass:
    /// `M_b = [[m I, −m ĉ], [m ĉ, I_c − m ĉ ĉ]]`.
    pub fn from_mass_properties(
        mass: f64,
        com: Vector3<f64>,
        inertia_com: Matrix3<f64>,
    ) -> Result<Self, SimError> {
        let c = so3::hat(&com) * mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(inertia_com - c * so3::hat(&com)));
        Self::new(m)
    }

    /// `M_b`.
    pub fn inertia(&self) -> &Matrix6<f64> {
        &self.inertia
    }

    /// `V̇ = M_b⁻¹ (F + ad_Vᵀ M_b V)`: the body-frame Euler–Poincaré equation
    /// `M_b V̇ − ad_Vᵀ M_b V = F` solved for `V̇`.
    pub fn acceleration(&self, v: &Vector6<f64>, wrench: &Vector6<f64>) -> Vector6<f64> {
        self.inertia_inv * (wrench + se3::ad(v).transpose() * (self.inertia * v))
    }

    /// `½ Vᵀ M_b V`.
    pub fn kinetic_energy(&self, v: &Vector6<f64>) -> f64 {
        0.5 * v.dot(&(self.inertia * v))
    }

    /// The spatial momentum `Ad_{g⁻¹}ᵀ M_b V`, constant when `F = 0`
    /// (`d/dt Ad_{g⁻¹}ᵀ = −Ad_{g⁻¹}ᵀ ad_Vᵀ` cancels the Euler–Poincaré term).
    pub fn spatial_momentum(&self, g: &Pose, v: &Vector6<f64>) -> Vector6<f64> {
        se3::adjoint(&g.inverse()).transpose() * (self.inertia * v)
    }

    /// The skew-symmetric Coriolis matrix
    /// `C(V) = ½(M_b ad_V − ad_Vᵀ M_b − ād_{M_b V})` with `ād_h V = ad_Vᵀ h`,
    /// so `C(V) V = −ad_Vᵀ M_b V` and `M_b V̇ + C(V) V = F` is the same
    /// equation. Skew-symmetry (`Ṁ_b = 0 = C + Cᵀ`) is what makes the
    /// rigid-body GIC law dissipative.
    pub fn coriolis(&self, v: &Vector6<f64>) -> Matrix6<f64> {
        let ad_v = se3::ad(v);
        let h = self.inertia * v;
        let (f, n) = (
            Vector3::new(h[0], h[1], h[2]),
            Vector3::new(h[3], h[4], h[5]),
        );
        let mut bar = Matrix6::zeros();
        // ad_Vᵀ h = [f × ω; f × v + n × ω] = [[0, f̂], [f̂, n̂]] [v; ω].
        bar.fixed_view_mut::<3, 3>(0, 3).copy_from(&so3::hat(&f));
        bar.fixed_view_mut::<3, 3>(3, 0).copy_from(&so3::hat(&f));
        bar.fixed_view_mut::<3, 3>(3, 3).copy_from(&so3::hat(&n));
        (self.inertia * ad_v - ad_v.transpose() * self.inertia - bar) * 0.5
    }
}

/// A wrench law for the rigid body: the applied body wrench `F(t, g, V)`
/// and, for bookkeeping, a storage function and its predicted dissipation.
pub trait WrenchLaw {
    /// Body wrench `F`.
    fn wrench(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Result<Vector6<f64>, SimError>;
    /// Storage (Lyapunov or energy) function recorded as `lyapunov`.
    fn storage(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64;
    /// Predicted `−d/dt storage` under continuous control, integrated into
    /// `dissipated`.
    fn dissipation_rate(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64;
}

/// No wrench; storage is the kinetic energy, dissipation zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeMotion {
    /// The body.
    pub body: RigidBody,
}

impl WrenchLaw for FreeMotion {
    fn wrench(&self, _t: f64, _g: &Pose, _v: &Vector6<f64>) -> Result<Vector6<f64>, SimError> {
        Ok(Vector6::zeros())
    }
    fn storage(&self, _t: f64, _g: &Pose, v: &Vector6<f64>) -> f64 {
        self.body.kinetic_energy(v)
    }
    fn dissipation_rate(&self, _t: f64, _g: &Pose, _v: &Vector6<f64>) -> f64 {
        0.0
    }
}

/// The GIC law for a free rigid body (no gravity), the analogue of paper
/// eq. control_law with `M̃ = M_b`, `C̃ = C(V)` ([`RigidBody::coriolis`]),
/// `G̃ = 0` and the wrench applied directly:
/// `F = M_b V̇*_d + C(V) V*_d − f_G − K_d e_V`.
///
/// Closed loop: `M_b ė_V + C(V) e_V + f_G + K_d e_V = 0`; with
/// `V = ½ e_Vᵀ M_b e_V + P` and `C` skew, `V̇ = −e_VᵀK_d e_V + (Ṗ − f_Gᵀe_V)`,
/// exactly dissipative for GIC-1 and GIC-2*. Every term depends on `g`, `g_d`
/// only through `g_de`, so the loop is left-equivariant.
pub struct RigidBodyGic<'a> {
    /// The plant's inertia (used by the law as its model).
    pub body: RigidBody,
    /// Potential and `K_d`.
    pub controller: &'a Controller,
    /// `g_d(t)`, `V_d`, `V̇_d`.
    pub trajectory: &'a dyn Trajectory,
}

impl RigidBodyGic<'_> {
    /// `e_V` at `(t, g, V)`.
    pub fn velocity_error(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Vector6<f64> {
        let d = self.trajectory.desired(t);
        v - desired_velocity_star(g, &d.pose, &d.velocity)
    }
}

impl WrenchLaw for RigidBodyGic<'_> {
    fn wrench(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Result<Vector6<f64>, SimError> {
        let d = self.trajectory.desired(t);
        let v_star = desired_velocity_star(g, &d.pose, &d.velocity);
        let vdot_star = desired_acceleration_star(g, v, &d.pose, &d.velocity, &d.acceleration);
        let e_v = v - v_star;
        let f_g = self.controller.elastic_force(g, &d.pose);
        Ok(
            self.body.inertia() * vdot_star + self.body.coriolis(v) * v_star
                - f_g
                - self.controller.kd() * e_v,
        )
    }
    fn storage(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64 {
        let d = self.trajectory.desired(t);
        let e_v = v - desired_velocity_star(g, &d.pose, &d.velocity);
        self.body.kinetic_energy(&e_v) + self.controller.potential_energy(g, &d.pose)
    }
    fn dissipation_rate(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64 {
        let e_v = self.velocity_error(t, g, v);
        e_v.dot(&(self.controller.kd() * e_v))
    }
}

/// One recorded instant of a rigid-body run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodySample {
    /// Time (s).
    pub t: f64,
    /// `g`.
    pub pose: Pose,
    /// Body twist `V`.
    pub velocity: Vector6<f64>,
    /// Applied wrench at this instant (held over the period under zero-order hold).
    pub wrench: Vector6<f64>,
    /// The law's storage function.
    pub lyapunov: f64,
    /// `∫₀ᵗ` of the law's dissipation rate, integrated with the state.
    pub dissipated: f64,
}

/// Samples of a rigid-body run at `t = 0, sample_period, …, duration`.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBodyRecording {
    /// The samples, in time order.
    pub samples: Vec<RigidBodySample>,
}

type State = SVector<f64, 13>;

fn split(y: &State) -> (Vector6<f64>, Vector6<f64>) {
    (
        y.fixed_rows::<6>(0).into_owned(),
        y.fixed_rows::<6>(6).into_owned(),
    )
}

/// Simulate `body` under `law` from `(g0, V0)`; see the module docs for the
/// chart. Under [`ControlTiming::ZeroOrderHold`] the wrench is evaluated at
/// each period start and held.
pub fn simulate_rigid_body<W: WrenchLaw + ?Sized>(
    body: &RigidBody,
    law: &W,
    g0: &Pose,
    v0: &Vector6<f64>,
    config: &SimConfig,
) -> Result<RigidBodyRecording, SimError> {
    let sched = Schedule::new(config)?;
    let mut stepper = Stepper::new(config.integrator);
    let mut samples = Vec::with_capacity(sched.n_samples + 1);
    let (mut g, mut v, mut dissipated) = (*g0, *v0, 0.0);
    let total = sched.n_samples * sched.per_sample;
    for i in 0..=total {
        let t = sched.time(i);
        let wrench = law.wrench(t, &g, &v)?;
        if i % sched.per_sample == 0 {
            samples.push(RigidBodySample {
                t,
                pose: g,
                velocity: v,
                wrench,
                lyapunov: law.storage(t, &g, &v),
                dissipated,
            });
        }
        if i == total {
            break;
        }
        let base = g;
        let held = match config.timing {
            ControlTiming::Continuous => None,
            ControlTiming::ZeroOrderHold { .. } => Some(wrench),
        };
        let mut rhs = |s: f64, y: &State| -> Result<State, SimError> {
            let (xi, vel) = split(y);
            let gs = base * se3::exp(&xi);
            let f = match held {
                Some(f) => f,
                None => law.wrench(s, &gs, &vel)?,
            };
            let xi_dot = se3::bernoulli(&xi) * vel;
            let v_dot = body.acceleration(&vel, &f);
            let mut out = State::zeros();
            out.fixed_rows_mut::<6>(0).copy_from(&xi_dot);
            out.fixed_rows_mut::<6>(6).copy_from(&v_dot);
            out[12] = law.dissipation_rate(s, &gs, &vel);
            Ok(out)
        };
        let mut y = State::zeros();
        y.fixed_rows_mut::<6>(6).copy_from(&v);
        y[12] = dissipated;
        let y1 = stepper.advance(&mut rhs, t, sched.time(i + 1), &y)?;
        let (xi, vel) = split(&y1);
        g = base * se3::exp(&xi);
        v = vel;
        dissipated = y1[12];
    }
    Ok(RigidBodyRecording { samples })
}
