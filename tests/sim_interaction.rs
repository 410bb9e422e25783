//! The interaction port of the arm plant (`simulate_arm_with_environment`) and
//! passivity at the port, along closed-loop UR5e trajectories (armature
//! 0.1 kg·m², continuous control, Dormand–Prince rtol = atol = 1e−11).
//!
//! Claims (figures in proofs-notes/sim.md, derivation in
//! proofs-notes/control.md §11):
//! 1. Without an environment a run is bit-identical to `simulate_arm`, and
//!    the port states and wrench are zero.
//! 2. The wrench enters as `J_bᵀF_ext`: a constant base-frame push held by a
//!    still arm is balanced by `J_bᵀF_ext`; the recorded wrench matches each
//!    model's formula; the port power `VᵀF_ext` integrates to `port_work`.
//! 3. The environment models refuse invalid input (`SimError::InvalidConfig`).
//! 4. The port identity `V(t) − V(0) + ∫e_VᵀK_d e_V = ∫(V − V*_d)ᵀF_ext`
//!    holds with relative residual ≤ 1e−9 (relative to the largest of V(0),
//!    max|∫e_VᵀK_d e_V| and max|∫(V − V*_d)ᵀF_ext|) for GIC-1 and GIC-2*, in
//!    regulation and (perturbed) tracking, with a push, a stiff wall
//!    (1e5 N/m, actually hit) and a moving compliant hand; also with a tool
//!    (the controlled frame is then the TCP).
//! 5. For the published GIC-2 the port residual is the integral of its
//!    extra term `ξᵀK_ξ(𝓑_ξ − I)e_V` = `lyapunov_rate + dissipation_rate`.
//! 6. In regulation, `∫F_extᵀV ≥ −V(0)` along every run (proptest: random
//!    pushes and random walls with impacts), also under the safety layer with
//!    its `V_sat` (one case).

use core::f64::consts::{PI, TAU};
use gic::control::{Controller, SafeController};
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, simulate_arm_with_environment, ArmController,
    CompliantContact, ControlTiming, Environment, Integrator, Plant, Push, PushFrame, PushProfile,
    Recording, SimConfig, SimError, Trajectory, Wall,
};
use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

fn tight(duration: f64) -> SimConfig {
    SimConfig {
        duration,
        integrator: Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-11,
        },
        timing: ControlTiming::Continuous,
        sample_period: 0.01,
    }
}

fn run(
    arm: &SerialArm<6>,
    env: &dyn Environment,
    c: &dyn ArmController,
    tr: &dyn Trajectory,
    q0: &Vector6<f64>,
    config: &SimConfig,
) -> Result<Recording, SimError> {
    simulate_arm_with_environment(
        &Plant::new(arm),
        env,
        arm,
        c,
        tr,
        q0,
        &Vector6::zeros(),
        config,
    )
}

/// Residual of the port identity relative to the largest of its terms.
fn relative_port_residual(rec: &Recording) -> f64 {
    let v0 = rec.samples[0].lyapunov;
    let scale = rec
        .samples
        .iter()
        .map(|s| s.dissipated.abs().max(s.port_work_error.abs()))
        .fold(v0.abs(), f64::max);
    rec.port_residual() / scale
}

fn perturbed_q0() -> Vector6<f64> {
    paper::q0() + Vector6::new(0.15, -0.1, 0.1, -0.2, 0.15, -0.1)
}

/// A wall between the start and the regulation goal, at `fraction` of the
/// way, facing the start.
fn wall_between(arm: &SerialArm<6>, q0: &Vector6<f64>, fraction: f64, k: f64, c: f64) -> Wall {
    let p0 = *arm.forward_kinematics(q0).translation();
    let pd = *paper::regulation_target(arm).translation();
    Wall::new(p0 + (pd - p0) * fraction, p0 - pd, k, c).unwrap()
}

fn max_penetration(wall: &Wall, rec: &Recording) -> f64 {
    rec.samples
        .iter()
        .map(|s| wall.penetration(s.pose.translation()))
        .fold(f64::NEG_INFINITY, f64::max)
}

fn environments(arm: &SerialArm<6>, q0: &Vector6<f64>) -> (Push, Wall, CompliantContact) {
    let push = Push::new(
        Vector3::new(15.0, -10.0, 20.0),
        Vector3::new(0.5, 1.0, -0.5),
        PushFrame::Base,
        PushProfile::Bump {
            start: 0.2,
            width: 0.6,
        },
    )
    .unwrap();
    let wall = wall_between(arm, q0, 0.4, 1e5, 200.0);
    let p0 = *arm.forward_kinematics(q0).translation();
    let hand =
        CompliantContact::new(p0, Vector3::new(0.05, 0.03, -0.04), 1.0, 300.0, 20.0).unwrap();
    (push, wall, hand)
}

#[test]
fn no_environment_is_bit_identical() {
    let arm = ur5e();
    let [(_, c1), _, _] = paper::controllers().unwrap();
    let tr = paper::regulation(&arm);
    let config = tight(0.3);
    let a = simulate_arm(&arm, &c1, &tr, &paper::q0(), &Vector6::zeros(), &config).unwrap();
    let b = simulate_arm_on(
        &Plant::new(&arm),
        &arm,
        &c1,
        &tr,
        &paper::q0(),
        &Vector6::zeros(),
        &config,
    )
    .unwrap();
    assert_eq!(a, b);
    assert!(a
        .samples
        .iter()
        .all(|s| s.external == Vector6::zeros() && s.port_work == 0.0 && s.port_work_error == 0.0));
    assert_eq!(a.port_residual(), a.lyapunov_residual());
}

#[test]
fn invalid_environments_are_refused() {
    let bad = |r: Result<(), SimError>| assert!(matches!(r, Err(SimError::InvalidConfig(_))));
    let z = Vector3::zeros();
    let x = Vector3::x();
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    bad(Push::new(nan, z, PushFrame::Base, PushProfile::Constant).map(|_| ()));
    bad(Push::new(x, nan, PushFrame::Body, PushProfile::Constant).map(|_| ()));
    bad(Push::new(
        x,
        z,
        PushFrame::Base,
        PushProfile::Window {
            start: 1.0,
            end: 0.5,
        },
    )
    .map(|_| ()));
    bad(Push::new(
        x,
        z,
        PushFrame::Base,
        PushProfile::Bump {
            start: 0.0,
            width: 0.0,
        },
    )
    .map(|_| ()));
    bad(Push::new(
        x,
        z,
        PushFrame::Base,
        PushProfile::Sine {
            frequency: -1.0,
            phase: 0.0,
        },
    )
    .map(|_| ()));
    bad(Wall::new(z, z, 1e5, 0.0).map(|_| ()));
    bad(Wall::new(nan, x, 1e5, 0.0).map(|_| ()));
    bad(Wall::new(z, x, -1.0, 0.0).map(|_| ()));
    bad(Wall::new(z, x, f64::INFINITY, 0.0).map(|_| ()));
    bad(Wall::new(z, x, 1e8, 0.0).map(|_| ()));
    bad(Wall::new(z, x, 1e5, -1.0).map(|_| ()));
    bad(Wall::new(z, x, 1e5, f64::NAN).map(|_| ()));
    bad(CompliantContact::new(nan, z, 1.0, 1.0, 1.0).map(|_| ()));
    bad(CompliantContact::new(z, nan, 1.0, 1.0, 1.0).map(|_| ()));
    bad(CompliantContact::new(z, z, -1.0, 1.0, 1.0).map(|_| ()));
    bad(CompliantContact::new(z, z, 1.0, -1.0, 1.0).map(|_| ()));
    bad(CompliantContact::new(z, z, 1.0, 1.0, f64::NAN).map(|_| ()));
    assert!(Wall::new(z, x, 1e5, 0.0).is_ok());
    assert!(Wall::new(z, x, 0.0, 0.0).is_ok());
}

/// An environment that returns NaN: the run is refused, not `Ok`.
#[derive(Debug)]
struct Broken;
impl Environment for Broken {
    fn wrench(&self, _t: f64, _g: &gic::se3::Pose, _v: &Vector6<f64>) -> Vector6<f64> {
        Vector6::repeat(f64::NAN)
    }
}

#[test]
fn non_finite_wrench_is_an_error() {
    let arm = ur5e();
    let [(_, c1), _, _] = paper::controllers().unwrap();
    let r = run(
        &arm,
        &Broken,
        &c1,
        &paper::regulation(&arm),
        &paper::q0(),
        &tight(0.1),
    );
    assert!(matches!(r, Err(SimError::InvalidConfig(_))), "{r:?}");
}

/// The wall's and the hand's recorded wrench follow their formulas; the
/// wall's force is along its normal, never pulls, and is zero out of
/// contact; a base-frame push turns into `[Rᵀf; Rᵀm]`.
#[test]
fn models_follow_their_formulas() {
    let arm = ur5e();
    let q0 = paper::q0();
    let [(_, c1), _, _] = paper::controllers().unwrap();
    let tr = paper::regulation(&arm);
    let (push, wall, hand) = environments(&arm, &q0);
    let config = tight(1.0);
    for (name, env) in [
        ("push", &push as &dyn Environment),
        ("wall", &wall),
        ("hand", &hand),
    ] {
        let rec = run(&arm, env, &c1, &tr, &q0, &config).unwrap();
        for s in &rec.samples {
            let g = s.pose;
            let v = arm.body_jacobian(&s.q) * s.qd;
            assert_eq!(s.external, env.wrench(s.t, &g, &v), "{name}");
            let r = g.rotation();
            let f_base = r * s.external.fixed_rows::<3>(0);
            match name {
                "wall" => {
                    let lambda = f_base.norm();
                    let delta = wall.penetration(g.translation());
                    if delta <= 0.0 {
                        assert_eq!(lambda, 0.0);
                    }
                    assert!(s.external.fixed_rows::<3>(3).norm() == 0.0);
                }
                "push" => {
                    let k = PushProfile::Bump {
                        start: 0.2,
                        width: 0.6,
                    }
                    .at(s.t);
                    let want = Vector3::new(15.0, -10.0, 20.0) * k;
                    assert!((f_base - want).norm() <= 1e-12 * (1.0 + want.norm()));
                }
                _ => {
                    let (ph, phd) = hand.target(s.t);
                    let pd = r * v.fixed_rows::<3>(0);
                    let want = (ph - g.translation()) * 300.0 + (phd - pd) * 20.0;
                    assert!((f_base - want).norm() <= 1e-10 * (1.0 + want.norm()));
                }
            }
        }
    }
}

/// A still arm held against a constant push: `τ + J_bᵀF_ext = G` at rest
/// means the push is what the arm must hold. Gravity-free check: with a
/// controller that commands exactly `G(q) − J_bᵀF_ext`, the arm stays at
/// rest, so the port adds exactly `J_bᵀF_ext`.
#[test]
fn push_enters_as_jacobian_transpose() {
    #[derive(Debug)]
    struct Hold<'a> {
        arm: &'a SerialArm<6>,
        push: &'a Push,
    }
    impl ArmController for Hold<'_> {
        fn command(
            &self,
            arm: &SerialArm<6>,
            q: &Vector6<f64>,
            qd: &Vector6<f64>,
            _d: &gic::control::Desired,
            _p: Option<&Vector6<f64>>,
        ) -> Result<Vector6<f64>, gic::control::ControlError> {
            let g = arm.forward_kinematics(q);
            let jb = arm.body_jacobian(q);
            let w = self.push.wrench(0.0, &g, &(jb * qd));
            Ok(self.arm.gravity(q) - jb.transpose() * w)
        }
        fn lyapunov(
            &self,
            _: &SerialArm<6>,
            _: &Vector6<f64>,
            _: &Vector6<f64>,
            _: &gic::control::Desired,
        ) -> Result<f64, gic::control::ControlError> {
            Ok(0.0)
        }
        fn dissipation_rate(
            &self,
            _: &SerialArm<6>,
            _: &Vector6<f64>,
            _: &Vector6<f64>,
            _: &gic::control::Desired,
        ) -> Result<f64, gic::control::ControlError> {
            Ok(0.0)
        }
    }
    let arm = ur5e();
    let push = Push::new(
        Vector3::new(30.0, -20.0, 10.0),
        Vector3::new(1.0, 0.0, -2.0),
        PushFrame::Base,
        PushProfile::Constant,
    )
    .unwrap();
    let hold = Hold {
        arm: &arm,
        push: &push,
    };
    let q0 = paper::q0();
    let rec = run(
        &arm,
        &push,
        &hold,
        &paper::regulation(&arm),
        &q0,
        &tight(0.5),
    )
    .unwrap();
    for s in &rec.samples {
        assert!((s.q - q0).norm() < 1e-10 && s.qd.norm() < 1e-9, "{}", s.t);
        assert!(s.port_work.abs() < 1e-9);
    }
    // Without the port the same command drops the arm away from q0.
    let free = simulate_arm(
        &arm,
        &hold,
        &paper::regulation(&arm),
        &q0,
        &Vector6::zeros(),
        &tight(0.5),
    )
    .unwrap();
    assert!(free.samples.iter().all(|s| s.external == Vector6::zeros()));
    assert!((free.samples.last().unwrap().q - q0).norm() > 1e-3);
}

/// Claim 4 and 5 on one case: every controller and environment.
fn port_case(
    arm: &SerialArm<6>,
    tr: &dyn Trajectory,
    q0: &Vector6<f64>,
    label: &str,
    duration: f64,
) {
    let (push, wall, hand) = environments(arm, q0);
    let [(_, c1), (_, c2), (_, c2x)] = paper::controllers().unwrap();
    for (ename, env) in [
        ("push", &push as &dyn Environment),
        ("wall", &wall),
        ("hand", &hand),
    ] {
        let r1 = run(arm, env, &c1, tr, q0, &tight(duration)).unwrap();
        let r2x = run(arm, env, &c2x, tr, q0, &tight(duration)).unwrap();
        let e1 = relative_port_residual(&r1);
        let e2x = relative_port_residual(&r2x);
        // The environment really did work on the arm.
        let work = r1
            .samples
            .iter()
            .map(|s| s.port_work_error.abs())
            .fold(0.0, f64::max);
        let v0 = r1.samples[0].lyapunov;
        let pen = max_penetration(&wall, &r1);
        println!(
            "{label} {ename}: gic1 {e1:.2e}, gic2* {e2x:.2e}; max |∫e_VᵀF| {work:.3e} J, V(0) {v0:.3e} J, wall penetration {pen:.2e} m"
        );
        assert!(e1 <= 1e-9, "{label} {ename} gic1 {e1:e}");
        assert!(e2x <= 1e-9, "{label} {ename} gic2* {e2x:e}");
        assert!(work > 1e-3 * v0.max(1.0), "{label} {ename}: work {work:e}");
        if ename == "wall" {
            assert!(pen > 0.0, "{label}: the tool never hit the wall");
            assert!(r1.samples.iter().any(|s| s.external.norm() > 1.0));
        }
        gic2_extra_term(arm, env, &c2, tr, q0, duration, &format!("{label} {ename}"));
    }
}

/// The published GIC-2: the port residual `V − V(0) + ∫e_VᵀK_d e_V −
/// ∫(V − V*_d)ᵀF` equals `∫ξᵀK_ξ(𝓑_ξ − I)e_V`, the integral of
/// `lyapunov_rate + dissipation_rate` (a function of the state alone),
/// integrated by the trapezoid rule on 1 ms samples.
fn gic2_extra_term(
    arm: &SerialArm<6>,
    env: &dyn Environment,
    c: &Controller,
    tr: &dyn Trajectory,
    q0: &Vector6<f64>,
    duration: f64,
    label: &str,
) {
    let config = SimConfig {
        sample_period: 0.001,
        ..tight(duration)
    };
    let rec = run(arm, env, c, tr, q0, &config).unwrap();
    let extra = |s: &gic::sim::Sample| {
        let d = tr.desired(s.t);
        c.lyapunov_rate(arm, &s.q, &s.qd, &d).unwrap()
            + c.dissipation_rate(arm, &s.q, &s.qd, &d).unwrap()
    };
    let v0 = rec.samples[0].lyapunov;
    let mut predicted = 0.0;
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for w in rec.samples.windows(2) {
        predicted += 0.5 * (w[1].t - w[0].t) * (extra(&w[0]) + extra(&w[1]));
        let simulated = w[1].lyapunov - v0 + w[1].dissipated - w[1].port_work_error;
        worst = worst.max((simulated - predicted).abs());
        scale = scale.max(simulated.abs());
    }
    println!("{label} gic2: port residual {scale:.3e} J (V(0) {v0:.3e}), minus ∫extra: {worst:.2e} J ({:.2e} of it)", worst / scale);
    assert!(scale > 1e-4 * v0, "{label}: GIC-2 residual {scale:e}");
    assert!(worst < 1e-3 * scale, "{label}: {worst:e} of {scale:e}");
}

#[test]
fn port_identity_regulation() {
    let arm = ur5e();
    port_case(
        &arm,
        &paper::regulation(&arm),
        &paper::q0(),
        "regulation",
        1.5,
    );
}

#[test]
fn port_identity_tracking() {
    let arm = ur5e();
    port_case(
        &arm,
        &paper::tracking_trajectory(&arm),
        &perturbed_q0(),
        "tracking",
        1.5,
    );
}

/// `min_t (∫₀ᵗ F_extᵀV + V(0))`: ≥ 0 for a passive loop in regulation.
fn passivity_margin(rec: &Recording) -> f64 {
    let v0 = rec.samples[0].lyapunov;
    rec.samples
        .iter()
        .map(|s| s.port_work + v0)
        .fold(f64::INFINITY, f64::min)
}

fn unit(theta: f64, phi: f64) -> Vector3<f64> {
    Vector3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

fn profile(kind: u8, a: f64, b: f64) -> PushProfile {
    match kind {
        0 => PushProfile::Constant,
        1 => PushProfile::Window {
            start: a,
            end: a + b,
        },
        2 => PushProfile::Bump { start: a, width: b },
        _ => PushProfile::Sine {
            frequency: 5.0 * b,
            phase: 6.0 * a,
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: crate::common::cases(24), ..ProptestConfig::default() })]

    /// Claim 6: `∫F_extᵀV ≥ −V(0)` in regulation (GIC-1 and GIC-2*), under
    /// a random push together with a random wall (stiffness up to 1e5 N/m,
    /// placed between the start and the goal; only runs in which the tool
    /// hits the wall are kept).
    #[test]
    fn passive_in_regulation(
        gic2x in any::<bool>(),
        force in 0.0f64..80.0, moment in 0.0f64..8.0,
        th in 0.0..PI, ph in 0.0..TAU, th2 in 0.0..PI, ph2 in 0.0..TAU,
        body in any::<bool>(), kind in 0u8..4, a in 0.0f64..0.5, b in 0.05f64..0.6,
        fraction in 0.1f64..0.9, log_k in 3.0f64..5.0, damping in 0.0f64..500.0,
    ) {
        let arm = ur5e();
        let q0 = paper::q0();
        let [(_, c1), _, (_, c2x)] = paper::controllers().unwrap();
        let c = if gic2x { c2x } else { c1 };
        let frame = if body { PushFrame::Body } else { PushFrame::Base };
        let push = Push::new(unit(th, ph) * force, unit(th2, ph2) * moment, frame, profile(kind, a, b)).unwrap();
        let wall = wall_between(&arm, &q0, fraction, 10f64.powf(log_k), damping);
        #[derive(Debug)]
        struct Both<'a>(&'a Push, &'a Wall);
        impl Environment for Both<'_> {
            fn wrench(&self, t: f64, g: &gic::se3::Pose, v: &Vector6<f64>) -> Vector6<f64> {
                self.0.wrench(t, g, v) + self.1.wrench(t, g, v)
            }
        }
        let env = Both(&push, &wall);
        let rec = run(&arm, &env, &c, &paper::regulation(&arm), &q0, &tight(1.0)).unwrap();
        let v0 = rec.samples[0].lyapunov;
        // Only runs with an impact count (a push against the motion may keep the
        // tool off the wall; those are rejected: 15 of 215 drawn for 200 kept).
        prop_assume!(max_penetration(&wall, &rec) > 0.0);
        let margin = passivity_margin(&rec);
        prop_assert!(margin >= -1e-9 * v0, "margin {margin:e}, V(0) {v0:e}");
        // In regulation V*_d = 0, so both port integrals agree.
        let worst = rec.samples.iter().map(|s| (s.port_work - s.port_work_error).abs()).fold(0.0, f64::max);
        prop_assert!(within!("sim_interaction::wrench:532", worst, 1e-12 * v0, false));
        prop_assert!(within!("sim_interaction::wrench:533", relative_port_residual(&rec), 1e-9, false));
    }
}

/// Claim 6 with the safety layer (`SafeController` in regulation, continuous
/// control, against the 1e5 N/m wall): its `V_sat` satisfies
/// `V_sat(t) − V_sat(0) + ∫dissipation ≤ ∫F_extᵀV` up to rounding, and
/// `∫F_extᵀV ≥ −V_sat(0)`.
#[test]
fn passive_with_the_safety_layer() {
    let arm = ur5e();
    let q0 = paper::q0();
    let wall = wall_between(&arm, &q0, 0.15, 1e5, 200.0);
    for (name, c) in paper::controllers().unwrap() {
        if name == "gic2" {
            continue;
        }
        let safe =
            SafeController::new(c, gic::control::Limits::ur5e(), paper::CONTROL_PERIOD, &arm)
                .unwrap();
        let rec = run(
            &arm,
            &wall,
            &safe,
            &paper::regulation(&arm),
            &q0,
            &tight(3.0),
        )
        .unwrap();
        let v0 = rec.samples[0].lyapunov;
        let pen = max_penetration(&wall, &rec);
        let excess = rec
            .samples
            .iter()
            .map(|s| s.lyapunov - v0 + s.dissipated - s.port_work)
            .fold(f64::NEG_INFINITY, f64::max);
        let margin = passivity_margin(&rec);
        println!("safe {name}: V_sat(0) {v0:.3e} J, penetration {pen:.2e} m, max(V_sat − V_sat(0) + ∫diss − ∫FᵀV) {excess:.2e} J, min(∫FᵀV + V_sat(0)) {margin:.3e} J");
        assert!(pen > 0.0);
        assert!(excess <= 1e-9 * v0, "{name}: {excess:e}");
        assert!(margin >= 0.0, "{name}: {margin:e}");
    }
}

/// With a tool the controlled frame is the TCP: the wall acts on the TCP's
/// origin and the identity still holds (GIC-1, regulation, 1e5 N/m wall).
#[test]
fn port_identity_with_a_tool() {
    let tool = gic::se3::Pose::new(
        nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3),
        Vector3::new(0.02, -0.01, 0.15),
    );
    let arm = ur5e().with_tool(tool);
    let q0 = paper::q0();
    let wall = wall_between(&arm, &q0, 0.4, 1e5, 200.0);
    let [(_, c1), _, (_, c2x)] = paper::controllers().unwrap();
    for c in [c1, c2x] {
        let rec = run(&arm, &wall, &c, &paper::regulation(&arm), &q0, &tight(1.5)).unwrap();
        let pen = max_penetration(&wall, &rec);
        let e = relative_port_residual(&rec);
        println!("tool: penetration {pen:.2e} m, relative port residual {e:.2e}");
        assert!(pen > 0.0);
        assert!(e <= 1e-9, "{e:e}");
        assert!(passivity_margin(&rec) >= 0.0);
    }
}

/// A trajectory with a constant feed-forward wrench on top.
struct WithWrench<'a>(&'a dyn Trajectory, Vector6<f64>);

impl Trajectory for WithWrench<'_> {
    fn desired(&self, t: f64) -> gic::control::Desired {
        self.0.desired(t).with_wrench(self.1)
    }
}

/// Issue 24 item 6: the storage identity with contact closes as without
/// them with the force cap, a feed-forward wrench, the modal damping bound
/// and the impact brake all active (continuous control, the 1e5 N/m wall,
/// regulation and tracking): `(V + F)(t) − (V + F)(0) + ∫spill = ∫F_extᵀJ_bė`,
/// `J_bė = V − wV*_d` the layer's own port velocity (`w` its feed-forward
/// weight, [`ArmController::port_weight`]), to ≤ 1e−9 of the largest term,
/// and `∫F_extᵀV ≥ −(V + F)(0)`.
///
/// In regulation the whole run closes and nothing is flagged. In tracking
/// the speed fade takes `w` to 0 mid-way (the target keeps moving into the
/// wall while the arm is held) and the tank runs empty: the moving target
/// then does work `(1 − w)∇Φ·V*_d` on the passive law's storage that no
/// torque can refuse, and the layer flags it (`SafeStep::clamped`, outside
/// the energy argument). The claim checked there is the layer's: between
/// consecutive samples that are not flagged the residual does not move (the
/// sum of those increments ≤ 1e−9 of the largest term), and the run is
/// flagged somewhere (else the whole run must close). rtol = atol = 1e−12 in
/// tracking: `w`'s smoothstep ramp leaves the tank's rate only continuous
/// in time (see `sim_safety::storage_identity_in_tracking_while_the_weight_moves`).
#[test]
fn storage_identity_with_the_cap_the_wrench_and_the_brake() {
    let arm = ur5e();
    let q0 = paper::q0();
    let wall = wall_between(&arm, &q0, 0.15, 1e5, 200.0);
    let wrench = Vector6::new(2.0, -1.0, 5.0, 0.1, 0.0, -0.2);
    let regulation = paper::regulation(&arm);
    let tracking = paper::tracking_trajectory(&arm);
    let mut tighter = tight(2.0);
    tighter.integrator = Integrator::DormandPrince {
        rtol: 1e-12,
        atol: 1e-12,
    };
    for (name, c) in paper::controllers().unwrap() {
        if name == "gic2" {
            continue;
        }
        let safe =
            SafeController::new(c, gic::control::Limits::ur5e(), paper::CONTROL_PERIOD, &arm)
                .unwrap()
                .with_max_wrench(15.0, 3.0)
                .unwrap()
                .with_modal_damping(true)
                .with_impact_energy(gic::control::ISO_TS_15066_HAND_ENERGY)
                .unwrap();
        for (case, tr, config) in [
            ("regulation", &regulation as &dyn Trajectory, tight(2.0)),
            ("tracking", &tracking, tighter),
        ] {
            let tr = WithWrench(tr, wrench);
            let rec = run(&arm, &wall, &safe, &tr, &q0, &config).unwrap();
            let v0 = rec.samples[0].lyapunov;
            let pen = max_penetration(&wall, &rec);
            let margin = passivity_margin(&rec);
            let scale = rec
                .samples
                .iter()
                .map(|s| s.dissipated.abs().max(s.port_work_error.abs()))
                .fold(v0.abs(), f64::max);
            let flagged: Vec<bool> = rec
                .samples
                .iter()
                .map(|s| {
                    safe.evaluate(&arm, &s.q, &s.qd, &tr.desired(s.t), None, s.internal_state)
                        .unwrap()
                        .clamped
                })
                .collect();
            let residual =
                |s: &gic::sim::Sample| s.lyapunov - v0 + s.dissipated - s.port_work_error;
            // The residual's moves between unflagged samples, and across flagged ones.
            let (mut unflagged, mut across) = (0.0, 0.0);
            for (k, pair) in rec.samples.windows(2).enumerate() {
                let step = (residual(&pair[1]) - residual(&pair[0])).abs();
                if flagged[k] || flagged[k + 1] {
                    across += step;
                } else {
                    unflagged += step;
                }
            }
            let n_flagged = flagged.iter().filter(|f| **f).count();
            let e = relative_port_residual(&rec);
            println!("cap+wrench+brake {name} {case}: (V+F)(0) {v0:.3e} J, penetration {pen:.2e} m, relative residual {e:.2e}, unflagged moves {:.2e}, flagged at {n_flagged} samples (moves {across:.3e} J), min(∫FᵀV + (V+F)(0)) {margin:.3e} J", unflagged / scale);
            assert!(pen > 0.0, "{name} {case}: no contact");
            assert!(margin >= 0.0, "{name} {case}: {margin:e}");
            assert!(
                unflagged <= 1e-9 * scale,
                "{name} {case}: {:e}",
                unflagged / scale
            );
            match case {
                "regulation" => {
                    assert_eq!(n_flagged, 0, "{name} {case}");
                    assert!(e <= 1e-9, "{name} {case}: {e:e}");
                }
                _ => assert!(n_flagged > 0 || e <= 1e-9, "{name} {case}: {e:e} unflagged"),
            }
        }
    }
}

/// `ArmController::port_weight_and_dissipation`, which the simulator calls
/// at each integrator stage with an environment, gives bit for bit what
/// `port_weight` and `dissipation_rate` / `dissipation_with_state` give
/// apart: for the plain laws (the trait's default) and for the safety
/// layer, whose override takes both from one evaluation with the tank's
/// content (its feed-forward weight does not depend on the tank). States
/// along the tracking case, fast enough for the speed fade to move `w`,
/// tanks full, low and empty.
#[test]
fn port_weight_and_dissipation_in_one_call_is_the_two_calls() {
    let arm = ur5e();
    let tracking = paper::tracking_trajectory(&arm);
    let mut seed = 0x9e37_u64;
    let mut next = |r: f64| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        r * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
    };
    let mut weights_below_one = 0;
    let mut dissipations_that_differ_by_tank = 0;
    for (_, c) in paper::controllers().unwrap() {
        let safe = SafeController::new(c, gic::control::Limits::ur5e(), 2e-3, &arm).unwrap();
        for _ in 0..200 {
            let q = paper::q0() + Vector6::from_fn(|_, _| next(0.4));
            let qd = Vector6::from_fn(|_, _| next(3.0));
            let desired = tracking.desired(2.0 + next(2.0));
            let both =
                ArmController::port_weight_and_dissipation(&c, &arm, &q, &qd, &desired, None)
                    .unwrap();
            assert_eq!(both.port_weight.to_bits(), 1.0f64.to_bits());
            let apart = ArmController::dissipation_rate(&c, &arm, &q, &qd, &desired).unwrap();
            assert_eq!(both.dissipation.to_bits(), apart.to_bits());

            let full = safe.tank_reserve();
            let mut by_tank = Vec::new();
            for x in [None, Some(full), Some(0.05 * full), Some(0.0)] {
                let both = safe
                    .port_weight_and_dissipation(&arm, &q, &qd, &desired, x)
                    .unwrap();
                let w = safe.port_weight(&arm, &q, &qd, &desired).unwrap();
                let d = match x {
                    Some(x) => safe.dissipation_with_state(&arm, &q, &qd, &desired, x),
                    None => ArmController::dissipation_rate(&safe, &arm, &q, &qd, &desired),
                }
                .unwrap();
                assert_eq!(both.port_weight.to_bits(), w.to_bits(), "{x:?}");
                assert_eq!(both.dissipation.to_bits(), d.to_bits(), "{x:?}");
                weights_below_one += usize::from(w < 1.0);
                by_tank.push(d);
            }
            dissipations_that_differ_by_tank += usize::from(by_tank[1] != by_tank[3]);
        }
    }
    // The cases reach what the override relies on.
    assert!(weights_below_one > 0, "no state with w < 1");
    assert!(
        dissipations_that_differ_by_tank > 0,
        "no state where the tank's content changes the dissipation"
    );
    println!(
        "{weights_below_one} weights below 1, {dissipations_that_differ_by_tank} states whose dissipation depends on the tank"
    );
}
