//! The simulator on an arm other than the UR5e: a 7-joint, KUKA-iiwa-like
//! DH arm (`SerialArm::<7>::new`) under a test-only joint-space PD law with
//! gravity compensation, `τ = G(q) − K(q − q_d) − D q̇`, whose energy
//! `V = ½q̇ᵀMq̇ + ½(q − q_d)ᵀK(q − q_d)` falls at exactly `q̇ᵀDq̇`.
//!
//! Checks that the generic recorder closes that identity to rounding, that
//! the struct state the simulator integrates gives the bits of the flat
//! `SVector<f64, 2N + 1>` through the same integrator, and that the plant,
//! the joint path, the port and the paper cases work for `N = 7`.

use gic::control::{ControlError, Desired};
use gic::robot::{DhLink, SerialArm};
use gic::sim::integrate::{dopri5, Dopri5Options};
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, simulate_arm_with_environment, ArmController,
    ConstantPose, ControlTiming, GravityCompensation, Integrator, JointPath, Plant, Recording,
    SimConfig, SimError, Trajectory, Wall,
};
use gic::so3;
use nalgebra::{SMatrix, SVector, Vector3};
use std::f64::consts::FRAC_PI_2;

type V7 = SVector<f64, 7>;

/// Standard DH `d = (0.34, 0, 0.4, 0, 0.4, 0, 0.126)` m, `a = 0`,
/// `α = (−π/2, π/2, π/2, −π/2, −π/2, π/2, 0)`, iiwa-like masses and
/// inertias, 0.1 kg·m² armature per joint.
fn iiwa() -> SerialArm<7> {
    let d = [0.34, 0.0, 0.4, 0.0, 0.4, 0.0, 0.126];
    let alpha = [
        -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0,
    ];
    let mass = [4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3];
    let com = [
        [0.0, -0.03, 0.12],
        [0.0, 0.04, 0.06],
        [0.0, 0.03, 0.13],
        [0.0, -0.034, 0.067],
        [0.0, -0.021, 0.114],
        [0.0, 0.0006, 0.0004],
        [0.0, 0.0, 0.02],
    ];
    let inertia = [
        [0.03, 0.0, 0.0, 0.03, 0.0, 0.01],
        [0.03, 0.0, 0.0, 0.03, 0.0, 0.01],
        [0.02, 0.0, 0.0, 0.02, 0.0, 0.006],
        [0.015, 0.0, 0.0, 0.015, 0.0, 0.005],
        [0.01, 0.0, 0.0, 0.01, 0.0, 0.004],
        [0.004, 0.0, 0.0, 0.004, 0.0, 0.003],
        [0.001, 0.0, 0.0, 0.001, 0.0, 0.001],
    ];
    let links =
        core::array::from_fn(|k| DhLink::new(0.0, d[k], alpha[k], mass[k], com[k], inertia[k]));
    SerialArm::<7>::new(links)
        .unwrap()
        .with_armature(&V7::repeat(0.1))
}

/// Joint-space PD with gravity compensation (test only).
struct JointPd {
    q_d: V7,
    k: SMatrix<f64, 7, 7>,
    d: SMatrix<f64, 7, 7>,
}

impl JointPd {
    fn new(q_d: V7) -> Self {
        Self {
            q_d,
            k: SMatrix::identity() * 100.0,
            d: SMatrix::identity() * 20.0,
        }
    }
}

impl ArmController<7> for JointPd {
    fn command(
        &self,
        arm: &SerialArm<7>,
        q: &V7,
        qd: &V7,
        _desired: &Desired,
        _previous: Option<&V7>,
    ) -> Result<V7, ControlError> {
        Ok(arm.gravity(q) - self.k * (q - self.q_d) - self.d * qd)
    }

    fn lyapunov(
        &self,
        arm: &SerialArm<7>,
        q: &V7,
        qd: &V7,
        _desired: &Desired,
    ) -> Result<f64, ControlError> {
        let e = q - self.q_d;
        Ok(0.5 * (qd.dot(&(arm.mass_matrix(q) * qd)) + e.dot(&(self.k * e))))
    }

    fn dissipation_rate(
        &self,
        _arm: &SerialArm<7>,
        _q: &V7,
        qd: &V7,
        _desired: &Desired,
    ) -> Result<f64, ControlError> {
        Ok(qd.dot(&(self.d * qd)))
    }
}

fn q_start() -> V7 {
    V7::from([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])
}

fn q_goal() -> V7 {
    q_start() + V7::from([0.3, -0.2, 0.4, 0.3, -0.3, 0.2, 0.5])
}

fn continuous(duration: f64) -> SimConfig {
    SimConfig {
        duration,
        integrator: Integrator::DormandPrince {
            rtol: paper::RTOL,
            atol: paper::ATOL,
        },
        timing: ControlTiming::Continuous,
        sample_period: 0.01,
    }
}

fn hold_still(arm: &SerialArm<7>, q: &V7) -> ConstantPose {
    ConstantPose::new(arm.forward_kinematics(q))
}

fn run(config: &SimConfig) -> Recording<7> {
    let arm = iiwa();
    let pd = JointPd::new(q_goal());
    simulate_arm(
        &arm,
        &pd,
        &hold_still(&arm, &q_goal()),
        &q_start(),
        &V7::zeros(),
        config,
    )
    .unwrap()
}

#[test]
fn seven_joint_lyapunov_identity_holds_to_rounding() {
    let rec = run(&continuous(3.0));
    assert_eq!(rec.samples.len(), 301);
    let v0 = rec.samples[0].lyapunov;
    // ½ eᵀKe at rest.
    let e = q_start() - q_goal();
    assert!((v0 - 50.0 * e.norm_squared()).abs() < 1e-12 * v0, "{v0}");
    let last = rec.samples.last().unwrap();
    // The loop really dissipates, and reaches the goal.
    assert!(last.lyapunov < 1e-2 * v0, "{} of {v0}", last.lyapunov);
    assert!((last.q - q_goal()).amax() < 2e-2, "{}", last.q - q_goal());
    assert!(last.dissipated > 0.99 * v0);
    let rel = rec.lyapunov_residual() / v0;
    println!("N = 7 Lyapunov residual: {rel:e} of V(0) = {v0} J");
    assert!(rel < 1e-8, "{rel:e}");
    // Without an environment the port residual is the same number.
    assert_eq!(rec.port_residual(), rec.lyapunov_residual());
}

#[test]
fn seven_joint_identity_fails_for_a_wrong_dissipation() {
    // The identity is a real check: a law that reports half its damping
    // leaves a residual of a quarter of V(0) or more.
    struct Half(JointPd);
    impl ArmController<7> for Half {
        fn command(
            &self,
            a: &SerialArm<7>,
            q: &V7,
            qd: &V7,
            d: &Desired,
            p: Option<&V7>,
        ) -> Result<V7, ControlError> {
            self.0.command(a, q, qd, d, p)
        }
        fn lyapunov(
            &self,
            a: &SerialArm<7>,
            q: &V7,
            qd: &V7,
            d: &Desired,
        ) -> Result<f64, ControlError> {
            self.0.lyapunov(a, q, qd, d)
        }
        fn dissipation_rate(
            &self,
            a: &SerialArm<7>,
            q: &V7,
            qd: &V7,
            d: &Desired,
        ) -> Result<f64, ControlError> {
            Ok(0.5 * self.0.dissipation_rate(a, q, qd, d)?)
        }
    }
    let arm = iiwa();
    let c = Half(JointPd::new(q_goal()));
    let rec = simulate_arm(
        &arm,
        &c,
        &hold_still(&arm, &q_goal()),
        &q_start(),
        &V7::zeros(),
        &continuous(3.0),
    )
    .unwrap();
    assert!(rec.lyapunov_residual() > 0.25 * rec.samples[0].lyapunov);
}

/// The simulator's struct state `(q, q̇, D)` against the flat
/// `SVector<f64, 15>` advanced by the same integrator with the same
/// schedule (one Dormand–Prince call per 10 ms sample, step hint carried):
/// the same bits.
#[test]
fn struct_state_gives_the_bits_of_the_flat_vector() {
    let config = continuous(0.5);
    let rec = run(&config);
    let arm = iiwa();
    let pd = JointPd::new(q_goal());
    let traj = hold_still(&arm, &q_goal());
    let mut f = |s: f64, y: &SVector<f64, 15>| -> Result<SVector<f64, 15>, SimError> {
        let q: V7 = y.fixed_rows::<7>(0).into_owned();
        let qd: V7 = y.fixed_rows::<7>(7).into_owned();
        let d = traj.desired(s);
        let tau = pd.command(&arm, &q, &qd, &d, None).unwrap();
        let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
        let mut out = SVector::<f64, 15>::zeros();
        out.fixed_rows_mut::<7>(0).copy_from(&qd);
        out.fixed_rows_mut::<7>(7).copy_from(&qdd);
        out[14] = pd.dissipation_rate(&arm, &q, &qd, &d).unwrap();
        Ok(out)
    };
    let options = Dopri5Options::new(paper::RTOL, paper::ATOL);
    let mut y = SVector::<f64, 15>::zeros();
    y.fixed_rows_mut::<7>(0).copy_from(&q_start());
    let mut hint = None;
    for (i, s) in rec.samples.iter().enumerate() {
        assert_eq!(s.q, y.fixed_rows::<7>(0).into_owned(), "q at sample {i}");
        assert_eq!(s.qd, y.fixed_rows::<7>(7).into_owned(), "q̇ at sample {i}");
        assert_eq!(s.dissipated, y[14], "D at sample {i}");
        if i + 1 < rec.samples.len() {
            let (t0, t1) = (i as f64 * 0.01, (i + 1) as f64 * 0.01);
            let (y1, stats) = dopri5(&mut f, t0, t1, &y, &options, hint).unwrap();
            y = y1;
            hint = Some(stats.next_h);
        }
    }
    // The run moved: the comparison is not of a state at rest.
    assert!((rec.samples.last().unwrap().q - q_start()).amax() > 0.1);
}

#[test]
fn seven_joint_held_torque_run_converges() {
    let rec = run(&paper::sim_config());
    assert_eq!(rec.samples.len(), 501);
    let last = rec.samples.last().unwrap();
    println!(
        "N = 7 held 1 ms, 5 s: max |q − q_d| = {:e} rad",
        (last.q - q_goal()).amax()
    );
    assert!((last.q - q_goal()).amax() < 1e-4, "{}", last.q - q_goal());
    assert!(last.qd.amax() < 1e-3);
    // Plant::new: the applied torque is the command.
    assert!(rec.samples.iter().all(|s| s.applied == s.tau));
}

#[test]
fn seven_joint_plant_clamps_and_compensates_gravity() {
    let arm = iiwa();
    let pd = JointPd::new(q_goal());
    let limits = V7::repeat(5.0);
    let plant = Plant {
        torque_limits: Some(limits),
        gravity_compensation: GravityCompensation::Declared,
        ..Plant::new(&arm)
    };
    let q = q_start();
    let tau = V7::from([40.0, -40.0, 1.0, 0.0, 2.0, -3.0, 0.5]);
    let applied = plant.applied_torque(&arm, &q, &tau);
    for j in 0..7 {
        // Same model on both sides: τ − G + G, then the clamp.
        let want = tau[j].clamp(-5.0, 5.0);
        assert!((applied[j] - want).abs() < 1e-12, "joint {j}: {applied}");
    }
    let rec = simulate_arm_on(
        &plant,
        &arm,
        &pd,
        &hold_still(&arm, &q_goal()),
        &q,
        &V7::zeros(),
        &SimConfig {
            duration: 0.5,
            ..paper::sim_config()
        },
    )
    .unwrap();
    assert!(rec
        .samples
        .iter()
        .all(|s| s.applied.iter().all(|x| x.abs() <= 5.0)));
    // The limit binds at the start (K·0.5 = 50 N·m on joint 7).
    assert!(rec.samples[0].applied.amax() == 5.0);
    // A bad limit is refused.
    let bad = Plant {
        torque_limits: Some(V7::repeat(-1.0)),
        ..Plant::new(&arm)
    };
    assert!(matches!(bad.validate(), Err(SimError::InvalidConfig(_))));
}

#[test]
fn seven_joint_port_identity_against_a_wall() {
    let arm = iiwa();
    let pd = JointPd::new(q_goal());
    let p0 = *arm.forward_kinematics(&q_start()).translation();
    let pg = *arm.forward_kinematics(&q_goal()).translation();
    // A wall 40 % of the way from the start to the goal, facing the start.
    let wall = Wall::new(p0 + (pg - p0) * 0.4, p0 - pg, 1e4, 50.0).unwrap();
    let rec = simulate_arm_with_environment(
        &Plant::new(&arm),
        &wall,
        &arm,
        &pd,
        &hold_still(&arm, &q_goal()),
        &q_start(),
        &V7::zeros(),
        &SimConfig {
            integrator: Integrator::DormandPrince {
                rtol: 1e-11,
                atol: 1e-11,
            },
            ..continuous(1.5)
        },
    )
    .unwrap();
    assert!(rec.samples.iter().any(|s| s.external.norm() > 10.0));
    let v0 = rec.samples[0].lyapunov;
    // Constant target: V*_d = 0, so the port's error work is its work.
    assert!(rec.samples.iter().all(|s| s.port_work_error == s.port_work));
    let rel = rec.port_residual() / v0;
    let peak = rec
        .samples
        .iter()
        .map(|s| s.external.norm())
        .fold(0.0, f64::max);
    println!("N = 7 port residual: {rel:e} of V(0) = {v0} J, peak force {peak} N");
    assert!(rel < 1e-8, "{rel:e}");
    // The contact is visible in the plain identity.
    assert!(rec.lyapunov_residual() > 1e3 * rec.port_residual());
}

#[test]
fn seven_joint_path_follows_the_arm_kinematics() {
    let arm = iiwa();
    let path = JointPath::new(&arm, q_start(), q_goal(), 2.0).unwrap();
    let (q, qd, _) = path.joints(1.0);
    assert!((q - (q_start() + q_goal()) * 0.5).amax() < 1e-15);
    let d = path.desired(1.0);
    assert_eq!(d.pose, arm.forward_kinematics(&q));
    assert!((d.velocity - arm.body_jacobian(&q) * qd).amax() < 1e-14);
    assert_eq!(path.desired(3.0).pose, arm.forward_kinematics(&q_goal()));
    assert!(JointPath::new(&arm, q_start(), q_goal(), 0.0).is_err());
}

#[test]
fn paper_case_on_seven_joints() {
    let arm = iiwa();
    let case = paper::Case::with_offset(&arm, q_start(), Vector3::new(0.1, 0.2, 0.1));
    let g0 = arm.forward_kinematics(&q_start());
    assert_eq!(
        case.target_position,
        g0.translation() + Vector3::new(0.1, 0.2, 0.1)
    );
    let gd = case.target(&arm);
    assert_eq!(*gd.translation(), case.target_position);
    // Left-multiplied rotation of π − ε about (1, 1, 1)/√3.
    let axis = so3::log(&(gd.rotation() * g0.rotation().inverse()));
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    let angle = std::f64::consts::PI - paper::ROTATION_EPSILON;
    assert!((axis - n * angle).norm() < 1e-12, "{axis}");
    assert_eq!(case.regulation(&arm).desired(0.7).pose, gd);
    let tr = case.tracking(&arm);
    assert_eq!(tr.duration(), paper::TRAJECTORY_DURATION);
    assert!((tr.desired(0.0).pose.translation() - g0.translation()).norm() < 1e-15);
    let end = tr.desired(paper::TRAJECTORY_DURATION);
    assert!((end.pose.translation() - gd.translation()).norm() < 1e-12);
    assert!((end.pose.rotation().inverse() * gd.rotation()).angle() < 1e-12);
}

#[test]
fn ur5e_case_is_the_paper_functions() {
    for arm in [SerialArm::ur5e_seo2024(), SerialArm::ur5e()] {
        let case = paper::ur5e_case();
        assert_eq!(case.q0, paper::q0());
        assert_eq!(case.target(&arm), paper::regulation_target(&arm));
        assert_eq!(
            case.tracking(&arm).desired(0.8),
            paper::tracking_trajectory(&arm).desired(0.8)
        );
    }
}

/// The GIC law itself on seven joints (dynamically consistent inverse,
/// default null-space damping): the paper's regulation case from
/// `q_start` to `FK(q_start).p + (0.1, 0.2, −0.1)` with GIC-1 and GIC-2*
/// under continuous control closes the law's own Lyapunov identity
/// (`Controller::lyapunov`, `Controller::dissipation_rate` through
/// `ArmController<7>`) to rounding; the published GIC-2 does not.
#[test]
fn gic_on_seven_joints_closes_its_lyapunov_identity() {
    let arm = iiwa();
    let case = paper::Case::with_offset(&arm, q_start(), Vector3::new(0.1, 0.2, -0.1));
    let config = SimConfig {
        integrator: Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-11,
        },
        ..continuous(2.0)
    };
    for (name, law) in paper::controllers().unwrap() {
        let rec = simulate_arm(
            &arm,
            &law,
            &case.regulation(&arm),
            &case.q0,
            &V7::zeros(),
            &config,
        )
        .unwrap();
        let v0 = rec.samples[0].lyapunov;
        let rel = rec.lyapunov_residual() / v0;
        println!("N = 7 GIC {name}: Lyapunov residual {rel:e} of V(0) = {v0} J");
        // The run moves toward the target.
        let last = rec.samples.last().unwrap();
        assert!(last.rotation_error_angle < 0.5 * rec.samples[0].rotation_error_angle);
        if name == "gic2" {
            assert!(rel > 1e-6, "{name}: {rel:e}");
        } else {
            // Rounding: measured 1.8e−15 (GIC-1), 1.7e−15 (GIC-2*); 1e−12 leaves a factor 30.
            assert!(rel < 1e-12, "{name}: {rel:e}");
        }
    }
}
