//! The interaction port: what the environment pushes on the controlled frame
//! with, and three models of it ([`Push`], [`Wall`], [`CompliantContact`]).
//!
//! A wrench `F_ext = [f; m]` (N, N·m) is a **body** wrench at the controlled
//! frame (the flange, or the TCP with a tool): `f` is the force at the
//! frame's origin and `m` the moment about it, both in the frame's axes,
//! translation first, as the body twist `V = [v; ω]`. It enters the joint
//! dynamics as `τ_ext = J_bᵀ F_ext` (`M q̈ + C q̇ + G = τ + J_bᵀ F_ext`),
//! and its power is `VᵀF_ext`. See
//! [`simulate_arm_with_environment`](super::simulate_arm_with_environment).

use core::f64::consts::TAU;
use core::fmt::Debug;

use nalgebra::{Vector3, Vector6};

use super::error::SimError;
use crate::se3::Pose;

/// An environment acting on the controlled frame, for
/// [`simulate_arm_with_environment`](super::simulate_arm_with_environment).
///
/// ```
/// use gic::robot::SerialArm;
/// use gic::sim::{paper, simulate_arm_with_environment, ControlTiming, Integrator, Plant, SimConfig, Wall};
/// use gic::nalgebra::Vector6;
///
/// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
/// let [(_, gic1), _, _] = paper::controllers()?;
/// let p0 = *arm.forward_kinematics(&paper::q0()).translation();
/// let pd = *paper::regulation_target(&arm).translation();
/// // A 1e5 N/m wall 40 % of the way to the goal, facing the start.
/// let wall = Wall::new(p0 + (pd - p0) * 0.4, p0 - pd, 1e5, 200.0)?;
/// let config = SimConfig {
///     duration: 1.0,
///     integrator: Integrator::DormandPrince { rtol: 1e-11, atol: 1e-11 },
///     timing: ControlTiming::Continuous,
///     sample_period: 0.01,
/// };
/// let rec = simulate_arm_with_environment(&Plant::new(&arm), &wall, &arm, &gic1, &paper::regulation(&arm), &paper::q0(), &Vector6::zeros(), &config)?;
/// assert!(rec.samples.iter().any(|s| s.external.norm() > 100.0)); // it hits the wall
/// // V(t) − V(0) + ∫e_VᵀK_d e_V = ∫(V − V*_d)ᵀF_ext, to rounding.
/// assert!(rec.port_residual() < 1e-9 * rec.samples[0].lyapunov);
/// // Passive: the wall extracts at most V(0).
/// assert!(rec.samples.iter().all(|s| s.port_work >= -rec.samples[0].lyapunov));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Environment: Debug {
    /// The body wrench `F_ext = [f; m]` (N, N·m) at time `t` when the
    /// controlled frame is at `g` with body twist `v` (`[v; ω]`). Must be
    /// finite for finite inputs; a non-finite value ends the run with
    /// [`SimError::InvalidConfig`].
    fn wrench(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Vector6<f64>;
}

fn finite3(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn finite_nonneg(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

/// The frame a [`Push`]'s force and moment are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PushFrame {
    /// Base-frame axes (a force fixed in space, e.g. a weight): converted to
    /// the body wrench `[Rᵀf; Rᵀm]`.
    Base,
    /// The controlled frame's own axes (a force that turns with the tool).
    Body,
}

/// How a [`Push`] varies in time: the wrench is `profile(t) · [f; m]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushProfile {
    /// `1` at all times.
    Constant,
    /// `1` on `start ≤ t < end`, else `0` (a step on and a step off).
    Window {
        /// Switch-on time (s), finite.
        start: f64,
        /// Switch-off time (s), finite, ≥ `start`.
        end: f64,
    },
    /// A smooth bump on `[start, start + width]`:
    /// `sin²(π (t − start)/width)`, `0` outside.
    Bump {
        /// Start (s), finite.
        start: f64,
        /// Width (s), finite and > 0.
        width: f64,
    },
    /// `sin(2π·frequency·t + phase)`.
    Sine {
        /// Frequency (Hz), finite and ≥ 0.
        frequency: f64,
        /// Phase (rad), finite.
        phase: f64,
    },
}

impl PushProfile {
    fn validate(&self) -> Result<(), SimError> {
        let ok = match *self {
            PushProfile::Constant => true,
            PushProfile::Window { start, end } => {
                start.is_finite() && end.is_finite() && end >= start
            }
            PushProfile::Bump { start, width } => {
                start.is_finite() && width.is_finite() && width > 0.0
            }
            PushProfile::Sine { frequency, phase } => finite_nonneg(frequency) && phase.is_finite(),
        };
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidConfig(
                "push profile: times and phase finite, end ≥ start, width > 0, frequency ≥ 0",
            ))
        }
    }

    /// The factor at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            PushProfile::Constant => 1.0,
            PushProfile::Window { start, end } => {
                if t >= start && t < end {
                    1.0
                } else {
                    0.0
                }
            }
            PushProfile::Bump { start, width } => {
                let s = (t - start) / width;
                if (0.0..=1.0).contains(&s) {
                    let x = (core::f64::consts::PI * s).sin();
                    x * x
                } else {
                    0.0
                }
            }
            PushProfile::Sine { frequency, phase } => (TAU * frequency * t + phase).sin(),
        }
    }
}

/// A prescribed push: force `f` (N) at the controlled frame's origin and
/// moment `m` (N·m) about it, in the base or body axes, scaled by a time
/// profile. Independent of the motion, so it does no work on a still arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    force: Vector3<f64>,
    moment: Vector3<f64>,
    frame: PushFrame,
    profile: PushProfile,
}

impl Push {
    /// A push of `force` and `moment` in `frame`'s axes, scaled by `profile`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if a component is not finite or the
    /// profile is invalid (see [`PushProfile`]).
    pub fn new(
        force: Vector3<f64>,
        moment: Vector3<f64>,
        frame: PushFrame,
        profile: PushProfile,
    ) -> Result<Self, SimError> {
        if !finite3(&force) || !finite3(&moment) {
            return Err(SimError::InvalidConfig(
                "push force and moment must be finite",
            ));
        }
        profile.validate()?;
        Ok(Self {
            force,
            moment,
            frame,
            profile,
        })
    }
}

impl Environment for Push {
    fn wrench(&self, t: f64, g: &Pose, _v: &Vector6<f64>) -> Vector6<f64> {
        let s = self.profile.at(t);
        let (f, m) = match self.frame {
            PushFrame::Body => (self.force, self.moment),
            PushFrame::Base => {
                let rt = g.rotation().inverse();
                (rt * self.force, rt * self.moment)
            }
        };
        let mut w = Vector6::zeros();
        w.fixed_rows_mut::<3>(0).copy_from(&(f * s));
        w.fixed_rows_mut::<3>(3).copy_from(&(m * s));
        w
    }
}

/// A stiff wall: the half-space behind a plane (base frame) that pushes the
/// controlled frame's origin back out with a unilateral spring-damper.
///
/// With `n` the unit normal pointing into free space, `p₀` a point of the
/// plane and `p` the frame's origin, the penetration is
/// `δ = (p₀ − p)·n` and its rate `δ̇ = −n·ṗ` (`ṗ = R v`). The normal force is
/// `λ = max(0, kδ + cδ̇)` while `δ > 0` and `0` otherwise: the damper acts
/// only in contact and never pulls. The base-frame force `λn` acts at the
/// origin, so the body wrench is `[λ Rᵀn; 0]`.
///
/// **Friction** ([`Wall::with_friction`], none by default): Coulomb's law
/// with a smooth regularisation, the tangential force
/// `f_t = −μλ tanh(‖v_t‖/v_ε) v_t/‖v_t‖` (`v_t = ṗ − (n·ṗ)n`, base frame),
/// so the body wrench is `[Rᵀ(λn + f_t); 0]`. Its power
/// `f_t·ṗ = −μλ‖v_t‖ tanh(‖v_t‖/v_ε) ≤ 0` ([`Wall::friction_power`]) is part
/// of the port power `VᵀF_ext` that the simulator integrates
/// ([`Sample::port_work`](super::Sample::port_work)): the surface only
/// takes energy out through it. Near `v_t = 0` it is the viscous
/// `−(μλ/v_ε) v_t`, which keeps the force smooth (no stick–slip switch for
/// the integrator) at the price of a creep speed `v_ε` under a tangential
/// load below `μλ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    point: Vector3<f64>,
    normal: Vector3<f64>,
    stiffness: f64,
    damping: f64,
    /// Coulomb coefficient `μ ≥ 0` (0: frictionless).
    friction: f64,
    /// Regularisation speed `v_ε > 0` (m/s).
    slip_speed: f64,
}

impl Wall {
    /// Largest accepted stiffness (N/m).
    pub const MAX_STIFFNESS: f64 = 1e7;

    /// A wall through `point` with free space on the side of `normal`
    /// (normalized here), stiffness `stiffness` (N/m) and damping `damping`
    /// (N·s/m).
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if `point` or `normal` is not finite,
    /// `‖normal‖` is not in `[1e−6, 1e6]`, or the stiffness is not in
    /// `[0, MAX_STIFFNESS]` or the damping not finite and ≥ 0.
    pub fn new(
        point: Vector3<f64>,
        normal: Vector3<f64>,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, SimError> {
        let n = normal.norm();
        if !finite3(&point) || !finite3(&normal) || !(1e-6..=1e6).contains(&n) {
            return Err(SimError::InvalidConfig(
                "wall point and normal must be finite, the normal of length in [1e-6, 1e6]",
            ));
        }
        if !finite_nonneg(stiffness) || stiffness > Self::MAX_STIFFNESS || !finite_nonneg(damping) {
            return Err(SimError::InvalidConfig(
                "wall stiffness must be in [0, 1e7] N/m and damping finite and >= 0",
            ));
        }
        Ok(Self {
            point,
            normal: normal / n,
            stiffness,
            damping,
            friction: 0.0,
            slip_speed: Self::DEFAULT_SLIP_SPEED,
        })
    }

    /// Default regularisation speed `v_ε` of the friction (m/s): 1 mm/s.
    pub const DEFAULT_SLIP_SPEED: f64 = 1e-3;

    /// The wall with Coulomb friction `friction` (`μ`, dimensionless) smoothed
    /// over `slip_speed` (`v_ε`, m/s; see the type's docs).
    ///
    /// ```
    /// use gic::sim::Wall;
    /// use gic::nalgebra::Vector3;
    ///
    /// let table = Wall::new(Vector3::zeros(), Vector3::z(), 1e5, 200.0)?.with_friction(0.3, 1e-3)?;
    /// // 1 mm deep, sliding at 0.1 m/s along x: 100 N normal, ≈ 30 N against the motion.
    /// let (p, v) = (Vector3::new(0.0, 0.0, -1e-3), Vector3::new(0.1, 0.0, 0.0));
    /// let f = table.force(&p, &v);
    /// assert!((f.z - 100.0).abs() < 1e-9 && (f.x + 30.0).abs() < 1e-9 && f.y == 0.0);
    /// assert!((table.friction_power(&p, &v) - f.x * 0.1).abs() < 1e-12);
    /// # Ok::<(), gic::sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] unless `friction` is finite and in
    /// `[0, 10]` and `slip_speed` finite and > 0.
    pub fn with_friction(mut self, friction: f64, slip_speed: f64) -> Result<Self, SimError> {
        let friction_ok = friction.is_finite() && (0.0..=10.0).contains(&friction);
        let slip_ok = slip_speed.is_finite() && slip_speed > 0.0;
        if !(friction_ok && slip_ok) {
            return Err(SimError::InvalidConfig(
                "wall friction must be in [0, 10] and its slip speed finite and > 0 m/s",
            ));
        }
        self.friction = friction;
        self.slip_speed = slip_speed;
        Ok(self)
    }

    /// The unit normal `n` (base frame), pointing into free space.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// The Coulomb coefficient `μ` (0 without friction).
    pub fn friction(&self) -> f64 {
        self.friction
    }

    /// The friction force `f_t` (N, base frame) at position `p` moving at
    /// `p_dot`: zero off the wall or without friction.
    pub fn friction_force(&self, p: &Vector3<f64>, p_dot: &Vector3<f64>) -> Vector3<f64> {
        let lambda = self.normal_force(p, p_dot);
        self.tangential(lambda, p_dot)
    }

    fn tangential(&self, lambda: f64, p_dot: &Vector3<f64>) -> Vector3<f64> {
        if self.friction == 0.0 || lambda == 0.0 {
            return Vector3::zeros();
        }
        let vt = p_dot - self.normal * self.normal.dot(p_dot);
        let speed = vt.norm();
        let x = speed / self.slip_speed;
        // tanh(x)/x → 1 as x → 0: the viscous limit, without 0/0.
        let ratio = if x < 1e-8 { 1.0 } else { x.tanh() / x };
        vt * (-self.friction * lambda * ratio / self.slip_speed)
    }

    /// The power of the friction force (W): `f_t·ṗ ≤ 0`.
    pub fn friction_power(&self, p: &Vector3<f64>, p_dot: &Vector3<f64>) -> f64 {
        self.friction_force(p, p_dot).dot(p_dot)
    }

    /// The whole contact force `λn + f_t` (N, base frame).
    pub fn force(&self, p: &Vector3<f64>, p_dot: &Vector3<f64>) -> Vector3<f64> {
        let lambda = self.normal_force(p, p_dot);
        self.normal * lambda + self.tangential(lambda, p_dot)
    }

    /// The penetration `δ = (p₀ − p)·n` of a point `p` (m); > 0 in contact.
    pub fn penetration(&self, p: &Vector3<f64>) -> f64 {
        (self.point - p).dot(&self.normal)
    }

    /// The normal force `λ ≥ 0` (N) at position `p` moving at `p_dot`
    /// (base frame).
    pub fn normal_force(&self, p: &Vector3<f64>, p_dot: &Vector3<f64>) -> f64 {
        let delta = self.penetration(p);
        if delta > 0.0 {
            (self.stiffness * delta - self.damping * self.normal.dot(p_dot)).max(0.0)
        } else {
            0.0
        }
    }
}

impl Environment for Wall {
    fn wrench(&self, _t: f64, g: &Pose, v: &Vector6<f64>) -> Vector6<f64> {
        let r = g.rotation();
        let p_dot = r * v.fixed_rows::<3>(0).into_owned();
        let lambda = self.normal_force(g.translation(), &p_dot);
        let mut w = Vector6::zeros();
        if lambda > 0.0 {
            let f = self.normal * lambda + self.tangential(lambda, &p_dot);
            w.fixed_rows_mut::<3>(0).copy_from(&(r.inverse() * f));
        }
        w
    }
}

/// A human-like compliant contact: a spring-damper (base frame) pulling the
/// controlled frame's origin toward a moving point
/// `p_h(t) = centre + amplitude ⊙ sin(2π·frequency·t)` (componentwise).
///
/// Force `f = k (p_h − p) + c (ṗ_h − ṗ)` at the origin (bilateral: a hand
/// that holds the tool), body wrench `[Rᵀf; 0]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompliantContact {
    centre: Vector3<f64>,
    amplitude: Vector3<f64>,
    frequency: f64,
    stiffness: f64,
    damping: f64,
}

impl CompliantContact {
    /// A hand at `centre` (m, base frame) moving with `amplitude` (m) at
    /// `frequency` (Hz), stiffness `stiffness` (N/m), damping `damping`
    /// (N·s/m).
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if a vector is not finite or a scalar is
    /// not finite and ≥ 0.
    pub fn new(
        centre: Vector3<f64>,
        amplitude: Vector3<f64>,
        frequency: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, SimError> {
        if !finite3(&centre)
            || !finite3(&amplitude)
            || !finite_nonneg(frequency)
            || !finite_nonneg(stiffness)
            || !finite_nonneg(damping)
        {
            return Err(SimError::InvalidConfig(
                "compliant contact: centre and amplitude finite; frequency, stiffness, damping finite and >= 0",
            ));
        }
        Ok(Self {
            centre,
            amplitude,
            frequency,
            stiffness,
            damping,
        })
    }

    /// `(p_h(t), ṗ_h(t))`, base frame.
    pub fn target(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let w = TAU * self.frequency;
        (
            self.centre + self.amplitude * (w * t).sin(),
            self.amplitude * (w * (w * t).cos()),
        )
    }
}

impl Environment for CompliantContact {
    fn wrench(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Vector6<f64> {
        let r = g.rotation();
        let p_dot = r * v.fixed_rows::<3>(0).into_owned();
        let (ph, ph_dot) = self.target(t);
        let f = (ph - g.translation()) * self.stiffness + (ph_dot - p_dot) * self.damping;
        let mut w = Vector6::zeros();
        w.fixed_rows_mut::<3>(0).copy_from(&(r.inverse() * f));
        w
    }
}
