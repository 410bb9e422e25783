//! What the simulator integrates: the true arm, its actuators, its joint
//! friction and ranges, and the divergence bounds that end a run that has
//! blown up; and [`Plant::step`], one period of the plant for a loop of
//! your own.

use nalgebra::SVector;

use super::arm_state::ArmState;
use super::error::{Divergence, SimError};
use super::integrate::rk4;
use crate::robot::{JointTrig, SerialArm};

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

/// Largest RK4 sub-step of [`Plant::step`] (s): a 1 ms period is four
/// steps. The plant under a held torque is not stiff (the stiff part of a
/// control loop is the controller, which the hold freezes), so the error
/// is far below what a period of the loop changes.
pub const PLANT_STEP_MAX: f64 = 2.5e-4;

/// Whose gravity the robot adds to the torque it is sent: where a payload
/// is declared to the robot or not.
///
/// A robot with a torque interface that compensates gravity itself (UR's
/// `direct_torque`, libfranka's torque control) is sent `τ − G(q)` and adds
/// the gravity of what it believes it is: its own links, plus any payload
/// it has been told about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GravityCompensation<'a, const N: usize = 6> {
    /// The robot applies what it is sent (a full-torque interface; the
    /// default).
    Off,
    /// The robot adds the gravity of the plant's own arm, payload included:
    /// a payload declared to the robot.
    Declared,
    /// The robot adds the gravity of this arm: its belief about itself. For
    /// a payload the robot was not told about, pass the arm without it.
    Of(&'a SerialArm<N>),
}

/// What the plant does when a joint reaches an end of its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AtRange {
    /// A hard, inelastic stop: the joint is put back on its bound with its
    /// outward speed removed, and the stop is reported
    /// ([`Recording::range_stops`](super::Recording::range_stops),
    /// [`PlantStep::stopped`]).
    Stop,
    /// The run ends with [`SimError::JointRange`] naming the joint and the
    /// time.
    Fail,
}

/// Joint position ranges of a plant (rad): `lower[i] ≤ q[i] ≤ upper[i]`,
/// checked at every interval boundary (each control period under a
/// zero-order hold, each recording period under continuous control, each
/// [`Plant::step`]): a joint past its range within an interval is stopped
/// or fails at the boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRanges<const N: usize = 6> {
    /// Lower bounds (rad); `−∞` for none.
    pub lower: SVector<f64, N>,
    /// Upper bounds (rad), `> lower`; `+∞` for none.
    pub upper: SVector<f64, N>,
    /// Stop or fail at a bound.
    pub at_range: AtRange,
}

impl<const N: usize> JointRanges<N> {
    /// Ranges with hard stops ([`AtRange::Stop`]).
    pub fn stops(lower: SVector<f64, N>, upper: SVector<f64, N>) -> Self {
        Self {
            lower,
            upper,
            at_range: AtRange::Stop,
        }
    }

    /// The ranges of a URDF arm ([`SerialArm::limit_arrays`]), with hard
    /// stops; `None` for an arm without URDF limits.
    pub fn of_arm(arm: &SerialArm<N>) -> Option<Self> {
        let (lower, upper, _, _) = arm.limit_arrays()?;
        Some(Self::stops(SVector::from(lower), SVector::from(upper)))
    }
}

/// A joint stopped at an end of its range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RangeStop {
    /// Time of the boundary at which it was seen (s).
    pub t: f64,
    /// The joint (0-based).
    pub joint: usize,
    /// Its position when seen, past the bound (rad).
    pub position: f64,
    /// The bound it was put back on (rad).
    pub bound: f64,
    /// Its speed when seen (rad/s); the outward part was removed.
    pub speed: f64,
}

/// The simulated robot (`N` joints, default 6): its true dynamics, its
/// actuators, its joint friction and ranges, and the bounds beyond which a
/// run counts as diverged.
///
/// The controller of [`simulate_arm_on`](super::simulate_arm_on) sees its
/// own model; the ODE integrates `plant.arm`:
/// `M_p(q) q̈ + C_p(q, q̇) q̇ + G_p(q) = τ_applied − B q̇`, `B` the joint
/// damping.
///
/// **Order of enforcement**, from the controller's command `τ` at the state
/// `q` (see [`Plant::applied_torque`]):
/// 1. with gravity compensation, the robot is sent `τ − G_model(q)` (the
///    controller's model) and adds the gravity it believes in
///    ([`GravityCompensation`]);
/// 2. with `torque_limits`, each joint of the result is clamped to
///    `±limit` (what the actuators can deliver);
/// 3. the joint friction `−B q̇` acts on top (it is the plant's, not the
///    actuators');
/// 4. at each interval boundary a joint past its range is stopped or the
///    run fails ([`JointRanges`]).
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
    /// Whether and with what the robot compensates gravity itself (default
    /// [`GravityCompensation::Off`]). Under a zero-order hold the sent value
    /// is held and the robot's own gravity follows the state (its internal
    /// loop is much faster than the command rate).
    pub gravity_compensation: GravityCompensation<'a, N>,
    /// Viscous joint friction `Bᵢ ≥ 0` (N·m·s/rad), applied as `−Bᵢq̇ᵢ`
    /// (default zero).
    pub joint_damping: SVector<f64, N>,
    /// Joint position ranges; `None` (the default): none.
    pub joint_ranges: Option<JointRanges<N>>,
    /// Divergence bound on every `|q̇ⱼ|` (rad/s); > 0, `f64::INFINITY` turns
    /// it off. Default [`DEFAULT_MAX_JOINT_SPEED`].
    pub max_joint_speed: f64,
    /// Divergence bound on every commanded `|τⱼ|` (N·m); > 0,
    /// `f64::INFINITY` turns it off (a non-finite command is still an
    /// error). Default [`DEFAULT_MAX_TORQUE`].
    pub max_torque: f64,
}

/// The state of a robot stepped by [`Plant::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlantState<const N: usize = 6> {
    /// Time (s).
    pub t: f64,
    /// Joint positions (rad).
    pub q: SVector<f64, N>,
    /// Joint velocities (rad/s).
    pub qd: SVector<f64, N>,
}

/// What one [`Plant::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantStep<const N: usize = 6> {
    /// The actuator torque at the start of the step (N·m), after the
    /// robot's gravity compensation and the torque limits.
    pub applied: SVector<f64, N>,
    /// Joints stopped at an end of their range at the end of the step.
    pub stopped: [bool; N],
}

impl<'a, const N: usize> Plant<'a, N> {
    /// `arm` with ideal actuators (no limits, no gravity compensation, no
    /// friction, no ranges) and the default divergence bounds
    /// [`DEFAULT_MAX_JOINT_SPEED`] and [`DEFAULT_MAX_TORQUE`].
    pub fn new(arm: &'a SerialArm<N>) -> Self {
        Self {
            arm,
            torque_limits: None,
            gravity_compensation: GravityCompensation::Off,
            joint_damping: SVector::zeros(),
            joint_ranges: None,
            max_joint_speed: DEFAULT_MAX_JOINT_SPEED,
            max_torque: DEFAULT_MAX_TORQUE,
        }
    }

    /// Checks the fields.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if a torque limit is not finite and > 0,
    /// a joint damping is negative or not finite, a range is NaN or not
    /// `lower < upper`, or a divergence bound is NaN or ≤ 0 (+∞ is
    /// accepted: "off").
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some(l) = &self.torque_limits {
            if !l.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(SimError::InvalidConfig(
                    "plant torque limits must be finite and > 0",
                ));
            }
        }
        if !self
            .joint_damping
            .iter()
            .all(|b| b.is_finite() && *b >= 0.0)
        {
            return Err(SimError::InvalidConfig(
                "plant joint damping must be finite and >= 0 (N·m·s/rad)",
            ));
        }
        if let Some(r) = &self.joint_ranges {
            if !r.lower.iter().zip(r.upper.iter()).all(|(lo, hi)| lo < hi) {
                return Err(SimError::InvalidConfig(
                    "plant joint ranges need lower < upper on every joint (rad; NaN refused)",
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
    /// `model`, commands `tau`: `τ − G_model(q) + G_robot(q)` with gravity
    /// compensation (else `τ`), then clamped to `±torque_limits`. Exactly `τ`
    /// for [`Plant::new`]. The joint friction is not included.
    pub fn applied_torque(
        &self,
        model: &SerialArm<N>,
        q: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.actuate(&JointTrig::new(q), &self.sent(model, q, tau))
    }

    /// What the robot receives for a command `tau` at `q`: `τ − G_model(q)`
    /// with gravity compensation, else `τ`.
    pub(crate) fn sent(
        &self,
        model: &SerialArm<N>,
        q: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        match self.gravity_compensation {
            GravityCompensation::Off => *tau,
            _ => tau - model.gravity(q),
        }
    }

    /// What the actuators deliver at `q` (its trigonometry `trig`, shared
    /// with the integrator stage's other passes) when the robot holds `sent`.
    pub(crate) fn actuate(&self, trig: &JointTrig<N>, sent: &SVector<f64, N>) -> SVector<f64, N> {
        let mut out = match self.gravity_compensation {
            GravityCompensation::Off => *sent,
            GravityCompensation::Declared => sent + self.arm.gravity_at(trig),
            GravityCompensation::Of(believed) => sent + believed.gravity_at(trig),
        };
        if let Some(l) = &self.torque_limits {
            for (x, l) in out.iter_mut().zip(l.iter()) {
                *x = x.clamp(-l, *l);
            }
        }
        out
    }

    /// The joint acceleration at `q` (its trigonometry `trig`) under the
    /// actuator torque `applied` and the joint friction.
    pub(crate) fn acceleration(
        &self,
        t: f64,
        trig: &JointTrig<N>,
        qd: &SVector<f64, N>,
        applied: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, SimError> {
        let tau = applied - self.joint_damping.component_mul(qd);
        self.arm
            .forward_dynamics_at(trig, qd, &tau)
            .map_err(|error| SimError::Robot { t, error })
    }

    /// At an interval boundary: each joint past its range is put back on
    /// the bound with its outward speed removed (reported through `stopped`)
    /// or the run fails ([`AtRange::Fail`]).
    pub(crate) fn enforce_ranges(
        &self,
        t: f64,
        q: &mut SVector<f64, N>,
        qd: &mut SVector<f64, N>,
        mut stopped: impl FnMut(RangeStop),
    ) -> Result<(), SimError> {
        let Some(r) = &self.joint_ranges else {
            return Ok(());
        };
        for j in 0..N {
            let (lo, hi) = (r.lower[j], r.upper[j]);
            let bound = if q[j] < lo {
                lo
            } else if q[j] > hi {
                hi
            } else {
                continue;
            };
            if r.at_range == AtRange::Fail {
                return Err(SimError::JointRange {
                    t,
                    joint: j,
                    position: q[j],
                    lower: lo,
                    upper: hi,
                });
            }
            stopped(RangeStop {
                t,
                joint: j,
                position: q[j],
                bound,
                speed: qd[j],
            });
            q[j] = bound;
            qd[j] = if bound == lo {
                qd[j].max(0.0)
            } else {
                qd[j].min(0.0)
            };
        }
        Ok(())
    }

    /// Advances `state` by `dt` (s) with the robot holding `sent` (N·m):
    /// what the robot receives, so the full torque with
    /// [`GravityCompensation::Off`] and the gravity-compensated command
    /// (e.g. [`SafeStep::gravity_compensated`](crate::control::SafeStep::gravity_compensated))
    /// otherwise. Classical RK4 in sub-steps of at most [`PLANT_STEP_MAX`],
    /// the robot's own gravity following the state; then the joint ranges
    /// at the end. For a control loop of your own:
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// use gic::sim::{GravityCompensation, Plant, PlantState};
    /// use gic::nalgebra::{Vector3, Vector6, Matrix3};
    ///
    /// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    /// // A 2 kg payload the robot was not told about.
    /// let loaded = arm.clone().with_payload(2.0, Vector3::new(0.0, 0.0, 0.05), Matrix3::identity() * 1e-3)?;
    /// let plant = Plant {
    ///     gravity_compensation: GravityCompensation::Of(&arm),
    ///     torque_limits: Some(Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0)),
    ///     ..Plant::new(&loaded)
    /// };
    /// let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let mut state = PlantState { t: 0.0, q: q0, qd: Vector6::zeros() };
    /// for _ in 0..100 {
    ///     // Sending zero: the robot holds its own links, not the payload.
    ///     plant.step(&mut state, &Vector6::zeros(), 0.002)?;
    /// }
    /// assert!((state.t - 0.2).abs() < 1e-12);
    /// assert!((state.q - q0).norm() > 1e-3); // the payload pulls the arm down
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a bad plant or a `dt` that is not
    /// finite and > 0; [`SimError::Diverged`] for a non-finite `sent` or one
    /// above [`Plant::max_torque`], or a speed above
    /// [`Plant::max_joint_speed`]; [`SimError::Robot`];
    /// [`SimError::JointRange`] with [`AtRange::Fail`]. On an error `state`
    /// is unchanged.
    pub fn step(
        &self,
        state: &mut PlantState<N>,
        sent: &SVector<f64, N>,
        dt: f64,
    ) -> Result<PlantStep<N>, SimError> {
        self.validate()?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidConfig(
                "Plant::step needs a period dt that is finite and > 0 (s)",
            ));
        }
        let t0 = state.t;
        self.check_torque(t0, sent)?;
        self.check_speed(t0, &state.qd)?;
        let applied = self.actuate(&JointTrig::new(&state.q), sent);
        let mut rhs = |s: f64, y: &ArmState<N, 0>| -> Result<ArmState<N, 0>, SimError> {
            self.check_speed(s, &y.qd)?;
            let trig = JointTrig::new(&y.q);
            let applied = self.actuate(&trig, sent);
            let qdd = self.acceleration(s, &trig, &y.qd, &applied)?;
            Ok(ArmState::new(y.qd, qdd))
        };
        // Slack so that a period equal to a multiple of the sub-step is that many steps.
        let steps = (dt / PLANT_STEP_MAX * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let t1 = t0 + dt;
        let y = rk4(&mut rhs, t0, t1, &ArmState::new(state.q, state.qd), steps)?;
        let (mut q, mut qd) = (y.q, y.qd);
        let mut stopped = [false; N];
        self.enforce_ranges(t1, &mut q, &mut qd, |s| stopped[s.joint] = true)?;
        *state = PlantState { t: t1, q, qd };
        Ok(PlantStep { applied, stopped })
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
