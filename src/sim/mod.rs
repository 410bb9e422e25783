//! Closed-loop simulation (needs `std`): integrators, control timing,
//! desired trajectories, the arm plant ([`Plant`]: true dynamics, actuator
//! limits, gravity compensation, divergence bounds) under any
//! [`ArmController`], optionally in contact with an [`Environment`]
//! ([`simulate_arm_with_environment`]: a [`Push`], a [`Wall`], a
//! [`CompliantContact`]), and a single rigid body on SE(3).
//!
//! The arm simulator runs any `SerialArm<N>` under an `ArmController<N>`
//! (`N` defaults to 6 in the type names, and is inferred from the arm in the
//! functions); the paper's cases on any arm are [`paper::Case`].
//!
//! See `proofs-notes/sim.md` for the derivations and the tests behind each
//! claim.
//!
//! ```
//! use gic::robot::SerialArm;
//! use gic::sim::{paper, simulate_arm, ControlTiming, Integrator, SimConfig};
//! use gic::nalgebra::Vector6;
//!
//! let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
//! let [(_, gic1), _, _] = paper::controllers()?;
//! let config = SimConfig {
//!     duration: 0.1,
//!     integrator: Integrator::DormandPrince { rtol: 1e-10, atol: 1e-10 },
//!     timing: ControlTiming::Continuous,
//!     sample_period: 0.01,
//! };
//! let rec = simulate_arm(&arm, &gic1, &paper::regulation(&arm), &paper::q0(), &Vector6::zeros(), &config)?;
//! assert_eq!(rec.samples.len(), 11);
//! // Continuous control: V(t) − V(0) + ∫e_VᵀK_d e_V stays at rounding level.
//! assert!(rec.lyapunov_residual() < 1e-8 * rec.samples[0].lyapunov);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The plant need not be the controller's model, its actuators can saturate
//! and compensate gravity, and a run that blows up is an error, never `Ok`:
//!
//! ```
//! use gic::robot::SerialArm;
//! use gic::sim::{paper, simulate_arm, simulate_arm_on, Divergence, GravityCompensation, Plant, SimConfig, SimError};
//! use gic::nalgebra::Vector6;
//!
//! let model = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
//! let truth = SerialArm::ur5e_seo2024();
//! let plant = Plant {
//!     torque_limits: Some(Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0)),
//!     // Sent τ − G_model(q); applies τ − G_model + G_plant.
//!     gravity_compensation: GravityCompensation::Declared,
//!     ..Plant::new(&truth)
//! };
//! let [(_, gic1), _, _] = paper::controllers()?;
//! let config = SimConfig { duration: 0.1, ..paper::sim_config() };
//! let q0 = paper::q0();
//! let rec = simulate_arm_on(&plant, &model, &gic1, &paper::regulation(&model), &q0, &Vector6::zeros(), &config)?;
//! assert!(rec.samples.iter().all(|s| s.applied[5].abs() <= 28.0));
//!
//! // The official link table without armature cannot hold the paper's 1 ms loop.
//! let bare = SerialArm::ur5e();
//! let r = simulate_arm(&bare, &gic1, &paper::regulation(&bare), &q0, &Vector6::zeros(), &config);
//! let Err(SimError::Diverged { t, quantity: Divergence::JointSpeed, joint: 5, .. }) = r else { panic!() };
//! assert!(t < 3e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod chatter;
pub mod integrate;
pub mod paper;

mod arm;
mod arm_state;
mod controller;
mod driver;
mod environment;
mod error;
mod plant;
mod press_and_slide;
mod rigid_body;
mod settle;
mod trajectory;

pub use arm::{simulate_arm, simulate_arm_on, simulate_arm_with_environment, Recording, Sample};
pub use controller::{
    ArmController, Clipped, ControllerWithPosture, PortWeightAndDissipation, StatefulCommand,
    CLIP_BRAKE_SHARE, CLIP_K_POSITION, CLIP_SOFT_MARGIN,
};
pub use environment::{CompliantContact, Environment, Push, PushFrame, PushProfile, Wall};
pub use error::{Divergence, SimError};
pub use plant::{
    AtRange, GravityCompensation, JointRanges, Plant, PlantState, PlantStep, RangeStop,
    DEFAULT_MAX_JOINT_SPEED, DEFAULT_MAX_TORQUE, PLANT_STEP_MAX,
};
pub use press_and_slide::PressAndSlide;
pub use rigid_body::{
    simulate_rigid_body, FreeMotion, RigidBody, RigidBodyGic, RigidBodyRecording, RigidBodySample,
    WrenchLaw,
};
pub use settle::{settle_index, settle_time, PoseError, PoseTolerance};
pub use trajectory::{Circle, ConstantPose, JointPath, MinimumJerk, PaperCubic, Trajectory};

/// Which integrator advances the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with steps of at most `dt`: each control or recording
    /// interval is split into `⌈interval/dt⌉` equal steps.
    Rk4 {
        /// Largest step (s), > 0.
        dt: f64,
    },
    /// Adaptive Dormand–Prince 5(4) ([`integrate::dopri5`]) with these
    /// tolerances and the limits of [`integrate::Dopri5Options::new`].
    DormandPrince {
        /// Relative tolerance, > 0.
        rtol: f64,
        /// Absolute tolerance, > 0.
        atol: f64,
    },
}

/// When the controller is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlTiming {
    /// Inside every integrator stage: the ideal continuous-time loop.
    Continuous,
    /// Once at the start of every `period` and held constant over it
    /// (zero-order hold; the paper uses 1 ms).
    ZeroOrderHold {
        /// Sample period (s), > 0; must divide the recording period.
        period: f64,
    },
}

/// What to simulate for how long, and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Final time (s); an integer multiple of `sample_period`.
    pub duration: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// Continuous control or zero-order hold.
    pub timing: ControlTiming,
    /// Recording period (s) (e.g. 0.01): one sample at `t = k·sample_period`.
    pub sample_period: f64,
}
