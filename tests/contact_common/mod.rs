//! Contact scenes on the project's own plant, for `sim_contact`: a stiff
//! obstacle in the way of the paper's regulation case, and a tool sliding
//! along a frictional table. The loop runs under a zero-order hold at the
//! control period on a plant that compensates its own gravity, clips at
//! the UR5e's torque limits and may differ from the model (inertia scale,
//! joint damping); the environment is integrated with the arm (RK4 at
//! 1/20 of the period, 50–100 µs, several steps per period of the stiffest
//! contact: 1e6 N/m on 1 kg swings at 160 Hz).

#![allow(dead_code)]

use gic::control::{Controller, Desired, Limits, SafeController};
use gic::lie::se3::Pose;
use gic::nalgebra::{SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::sim::chatter::{chatter, Chatter};
use gic::sim::{
    paper, simulate_arm_with_environment, ArmController, ControlTiming, GravityCompensation,
    Integrator, Plant, PressAndSlide, Recording, SimConfig, Trajectory, Wall,
};

pub use crate::safety_common::TestPlant;

/// The UR5e model of the tests (official table, 0.1 kg·m² armature).
pub fn ur5e() -> SerialArm<6> {
    crate::safety_common::ur5e()
}

/// The plants: the model, inertia ×0.5 and ×2, joint damping 2 N·m·s/rad.
pub fn plants(model: &SerialArm<6>) -> [TestPlant<6>; 4] {
    [
        TestPlant::model(model),
        TestPlant::scaled("inertia x0.5", model, 0.5),
        TestPlant::scaled("inertia x2", model, 2.0),
        TestPlant::damped("joint damping 2", model, 2.0),
    ]
}

/// RK4 sub-steps of the plant per control period. The stiffest dynamics
/// of these runs are the contacts (walls up to 1e6 N/m on the tool, the
/// friction's slope `μλ/v_slip`). At `h/10` every figure of
/// `sim_contact` (peak and steady forces, impact speeds: 309 of them)
/// agreed with `h/20` within 0.44 % and every chatter share within 0.004,
/// at half the cost. `sim_contact::plant_sub_steps_resolve_the_contact`
/// checks the stiffest cases against `h/40`: 0.17 % at `h/10`; at `h/5` the
/// impact's peak moves by 1.13 % and fails it. (The difference is not
/// monotone in the step, 0.06 % at `h/3`: most of it is where the first
/// contact falls between the samples of period `h`.)
pub const PLANT_SUBSTEPS: u32 = 10;

/// One run of `law` (the plain law or the safety layer `safe` built for
/// it) against `wall` on `plant` at period `h` from `q0` at rest, the
/// plant in `substeps` RK4 steps per period ([`PLANT_SUBSTEPS`] in these
/// tests).
#[allow(clippy::too_many_arguments)]
pub fn run(
    law: &dyn ArmController<6>,
    model: &SerialArm<6>,
    plant: &TestPlant<6>,
    wall: &Wall,
    trajectory: &dyn Trajectory,
    q0: &Vector6<f64>,
    h: f64,
    duration: f64,
    substeps: u32,
) -> Recording {
    let robot = Plant {
        torque_limits: Some(*Limits::ur5e().torque()),
        gravity_compensation: GravityCompensation::Declared,
        joint_damping: SVector::repeat(plant.damping),
        max_joint_speed: 1e3,
        ..Plant::new(&plant.truth)
    };
    let config = SimConfig {
        duration,
        integrator: Integrator::Rk4 {
            dt: h / f64::from(substeps),
        },
        timing: ControlTiming::ZeroOrderHold { period: h },
        sample_period: h,
    };
    simulate_arm_with_environment(
        &robot,
        wall,
        model,
        law,
        trajectory,
        q0,
        &Vector6::zeros(),
        &config,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", plant.name))
}

/// The safety layer around `c` for the UR5e model at period `h`.
pub fn safe(c: Controller, model: &SerialArm<6>, h: f64) -> SafeController {
    SafeController::new(c, Limits::ur5e(), h, model).unwrap()
}

/// [`safe`] with the modal damping bound and the impact brake at
/// ISO/TS 15066's hand energy.
pub fn safe_for_impact(c: Controller, model: &SerialArm<6>, h: f64) -> SafeController {
    safe(c, model, h)
        .with_modal_damping(true)
        .with_impact_energy(gic::control::ISO_TS_15066_HAND_ENERGY)
        .unwrap()
}

/// [`safe_for_impact`] with the force cap of 30 N and 5 N·m.
pub fn safe_for_contact(c: Controller, model: &SerialArm<6>, h: f64) -> SafeController {
    safe(c, model, h)
        .with_max_wrench(30.0, 5.0)
        .unwrap()
        .with_modal_damping(true)
        .with_impact_energy(gic::control::ISO_TS_15066_HAND_ENERGY)
        .unwrap()
}

/// [`run`] on the slide's `target` from [`slide_q0`] for `duration` s.
pub fn run_slide(
    law: &dyn ArmController<6>,
    model: &SerialArm<6>,
    plant: &TestPlant<6>,
    wall: &Wall,
    target: &dyn Trajectory,
    h: f64,
    duration: f64,
) -> Recording {
    run(
        law,
        model,
        plant,
        wall,
        target,
        &slide_q0(),
        h,
        duration,
        PLANT_SUBSTEPS,
    )
}

/// [`run`] on the paper's regulation case from its `q0` for `duration` s.
pub fn run_regulation(
    law: &dyn ArmController<6>,
    model: &SerialArm<6>,
    plant: &TestPlant<6>,
    wall: &Wall,
    h: f64,
    duration: f64,
) -> Recording {
    let target = paper::regulation(model);
    run(
        law,
        model,
        plant,
        wall,
        &target,
        &paper::q0(),
        h,
        duration,
        PLANT_SUBSTEPS,
    )
}

/// The three laws at `k` N/m (and `k/10` N·m/rad), `K_d = 50 I`.
pub fn stiff_laws(k: f64) -> [(&'static str, Controller); 3] {
    use gic::control::Potential;
    use gic::nalgebra::{Matrix3, Matrix6};
    let (kt, kr) = (Matrix3::identity() * k, Matrix3::identity() * (0.1 * k));
    let kd = Matrix6::identity() * 50.0;
    [
        (
            "gic1",
            Controller::new(Potential::lie_group(kt, kr * 0.5), kd).unwrap(),
        ),
        (
            "gic2",
            Controller::new(Potential::lie_algebra(kt, kr), kd).unwrap(),
        ),
        (
            "gic2-exact",
            Controller::new(Potential::lie_algebra_exact(kt, kr), kd).unwrap(),
        ),
    ]
}

/// The tool's velocity `ṗ = R v` (m/s, base frame) of a sample, on the model.
pub fn tool_velocity(model: &SerialArm<6>, q: &Vector6<f64>, qd: &Vector6<f64>) -> Vector3<f64> {
    let v = model.body_jacobian(q) * qd;
    model.forward_kinematics(q).rotation() * v.fixed_rows::<3>(0).into_owned()
}

/// The normal force `λ` (N) the wall pushed with at a sample.
pub fn normal_force(wall: &Wall, s: &gic::sim::Sample) -> f64 {
    let f = s.pose.rotation() * s.external.fixed_rows::<3>(0).into_owned();
    f.dot(&wall.normal())
}

/// What a contact run did.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// Largest normal force (N).
    pub peak: f64,
    /// The tool's speed into the wall at the first sample in contact (m/s).
    pub impact_speed: f64,
    /// Time of the first contact (s); NaN if none.
    pub first_contact: f64,
    /// Normal force at the end (N).
    pub final_force: f64,
    /// Normal-force range over `[from, to]` (N).
    pub force_min: f64,
    pub force_max: f64,
    /// The commands' chatter over `[from, to]`.
    pub chatter: Chatter<6>,
    /// Largest speed of the tool at the end (m/s).
    pub final_speed: f64,
}

/// The contact figures of `rec` against `wall`, the force range and the
/// chatter taken over `[from, to]` (s).
pub fn contact(
    model: &SerialArm<6>,
    wall: &Wall,
    rec: &Recording,
    h: f64,
    from: f64,
    to: f64,
) -> Contact {
    let mut out = Contact {
        peak: 0.0,
        impact_speed: f64::NAN,
        first_contact: f64::NAN,
        final_force: f64::NAN,
        force_min: f64::INFINITY,
        force_max: f64::NEG_INFINITY,
        chatter: chatter(&[], Limits::ur5e().torque(), h),
        final_speed: f64::NAN,
    };
    let mut torques = Vec::new();
    for s in &rec.samples {
        let lambda = normal_force(wall, s);
        out.peak = out.peak.max(lambda);
        if out.first_contact.is_nan() && wall.penetration(s.pose.translation()) > 0.0 {
            out.first_contact = s.t;
            out.impact_speed = -tool_velocity(model, &s.q, &s.qd).dot(&wall.normal());
        }
        if s.t >= from - 1e-9 && s.t <= to + 1e-9 {
            out.force_min = out.force_min.min(lambda);
            out.force_max = out.force_max.max(lambda);
            torques.push(s.tau);
        }
        out.final_force = lambda;
        out.final_speed = tool_velocity(model, &s.q, &s.qd).norm();
    }
    out.chatter = chatter(&torques, Limits::ur5e().torque(), h);
    out
}

/// The obstacle: the paper's regulation case with a wall `offset` m from
/// the start toward the target, facing the start (as `gic contact`), of
/// stiffness `k` (N/m) and damping 200 N·s/m.
pub fn obstacle(model: &SerialArm<6>, k: f64, offset: f64) -> Wall {
    let p0 = *model.forward_kinematics(&paper::q0()).translation();
    let pd = *paper::regulation_target(model).translation();
    let u = (pd - p0).normalize();
    Wall::new(p0 + u * offset, -u, k, 200.0).unwrap()
}

/// Start of the slide: the UR5e with the tool pointing down, 0.5 m out.
pub fn slide_q0() -> Vector6<f64> {
    Vector6::new(
        0.0,
        -1.9,
        1.9,
        -core::f64::consts::FRAC_PI_2,
        -core::f64::consts::FRAC_PI_2,
        0.0,
    )
}

/// Gap between the tool at the start and the table (m).
pub const SLIDE_GAP: f64 = 0.01;
/// The slide's length along base x (m).
pub const SLIDE_LENGTH: f64 = 0.2;
/// The descent `[0, 1)` s, the slide `[1, 3)` s, held to the end.
pub const SLIDE_DESCENT: f64 = 1.0;
pub const SLIDE_END: f64 = 3.0;
/// Duration of a slide run (s).
pub const SLIDE_DURATION: f64 = 4.0;

/// A horizontal table `SLIDE_GAP` below the tool's start, stiffness `k`
/// (N/m), damping 200 N·s/m, Coulomb friction `mu` over 1 mm/s.
pub fn table(model: &SerialArm<6>, k: f64, mu: f64) -> Wall {
    let p0 = *model.forward_kinematics(&slide_q0()).translation();
    Wall::new(p0 - Vector3::z() * SLIDE_GAP, Vector3::z(), k, 200.0)
        .unwrap()
        .with_friction(mu, Wall::DEFAULT_SLIP_SPEED)
        .unwrap()
}

/// The slide's target: down to `depth` m below the table over
/// [`SLIDE_DESCENT`], then `length` m along x by [`SLIDE_END`] (cubic
/// blends, zero end velocities), the start's rotation throughout; a
/// feed-forward wrench pressing `press` N into the table (along base −z,
/// in the target's axes), blended in with the descent.
#[derive(Debug, Clone, Copy)]
pub struct Slide {
    pub start: Pose,
    pub depth: f64,
    pub length: f64,
    pub press: f64,
}

impl Slide {
    /// [`SLIDE_LENGTH`] along the table, `depth` m behind it, no wrench.
    pub fn new(model: &SerialArm<6>, depth: f64) -> Self {
        Self {
            start: model.forward_kinematics(&slide_q0()),
            depth,
            length: SLIDE_LENGTH,
            press: 0.0,
        }
    }

    /// Straight down onto the table and held there (no slide).
    pub fn press(model: &SerialArm<6>, depth: f64) -> Self {
        Self {
            length: 0.0,
            ..Self::new(model, depth)
        }
    }

    /// With a feed-forward wrench of `newtons` into the table.
    pub fn pressing(self, newtons: f64) -> Self {
        Self {
            press: newtons,
            ..self
        }
    }
}

/// The library's [`PressAndSlide`] with this slide's figures.
impl Trajectory for Slide {
    fn desired(&self, t: f64) -> Desired {
        PressAndSlide::new(
            self.start,
            -Vector3::z() * (SLIDE_GAP + self.depth),
            Vector3::x() * self.length,
            -Vector3::z() * self.press,
            SLIDE_DESCENT,
            SLIDE_END,
        )
        .expect("finite figures, increasing times")
        .desired(t)
    }
}
