//! A null-space posture task in the simulator (`gic::sim::ControllerWithPosture`)
//! on the Franka Panda (example-robot-data URDF, `panda_link0` to
//! `panda_link8`, 0.1 kg·m² armature per joint) in the paper's regulation
//! case from the ready pose (`paper::Case::with_offset`, offset
//! (0.1, 0.2, −0.1) m, as `gic reproduce --robot panda`), continuous
//! control, 5 s, the paper's tolerances.
//!
//! The posture is `K_n = 10 I` N·m/rad, `D_n = 2 I` N·m·s/rad,
//! `q_n = q₀`; the comparison is the plain `Controller` (default null
//! space: damping `1 I`, no stiffness). Checks that the recorder's
//! Lyapunov residual `W(t) − W(0) + ∫dissipation` of the extended
//! function (with the posture energy `½(q − q_n)ᵀK_n(q − q_n)`) is at
//! rounding for GIC-1 and GIC-2*, that the task converges, that the
//! posture task brings the arm closer to `q_n`, and how far the task-space
//! error moves from the damping-only run.

use gic::control::{dynamically_consistent_inverse, Controller, Posture};
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm, ArmController, ControlTiming, ControllerWithPosture, Integrator,
    Recording, SimConfig,
};
use nalgebra::{SMatrix, SVector, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

type V7 = SVector<f64, 7>;

const K_N: f64 = 10.0;
const D_N: f64 = 2.0;

fn panda() -> SerialArm<7> {
    SerialArm::<7>::from_urdf(
        include_str!("../tests/data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap()
    .with_armature(&V7::repeat(0.1))
}

/// The ready pose, the start of `gic reproduce --robot panda`.
fn ready() -> V7 {
    V7::from([
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ])
}

fn case(arm: &SerialArm<7>) -> paper::Case<7> {
    paper::Case::with_offset(arm, ready(), Vector3::new(0.1, 0.2, -0.1))
}

fn posture() -> Posture<7> {
    Posture::new(
        ready(),
        SMatrix::identity() * K_N,
        SMatrix::identity() * D_N,
    )
    .unwrap()
}

fn continuous() -> SimConfig {
    SimConfig {
        duration: paper::DURATION,
        integrator: Integrator::DormandPrince {
            rtol: paper::RTOL,
            atol: paper::ATOL,
        },
        timing: ControlTiming::Continuous,
        sample_period: 0.01,
    }
}

fn law(name: &str) -> Controller {
    paper::controllers()
        .unwrap()
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
}

fn run(arm: &SerialArm<7>, c: &impl ArmController<7>) -> Recording<7> {
    let case = case(arm);
    simulate_arm(
        arm,
        c,
        &case.regulation(arm),
        &case.q0,
        &V7::zeros(),
        &continuous(),
    )
    .unwrap()
}

/// `(with posture, damping only)` regulation runs of `name`.
fn runs(name: &str) -> (Recording<7>, Recording<7>) {
    let arm = panda();
    let c = law(name);
    (
        run(&arm, &ControllerWithPosture::new(c, posture())),
        run(&arm, &c),
    )
}

/// `W(t) − W(0) + ∫dissipation` of the extended function at rounding for
/// GIC-1 and GIC-2* (the published GIC-2 breaks it, so the check can
/// fail), and the posture energy is part of what it balances: it reaches
/// far more than the residual.
#[test]
fn posture_task_closes_the_extended_lyapunov_identity() {
    let arm = panda();
    let p = posture();
    for name in ["gic1", "gic2", "gic2-exact"] {
        let rec = run(&arm, &ControllerWithPosture::new(law(name), p));
        let w0 = rec.samples[0].lyapunov;
        let residual = rec.lyapunov_residual();
        let rel = residual / w0;
        let peak_posture = rec
            .samples
            .iter()
            .map(|s| p.energy(&s.q))
            .fold(0.0, f64::max);
        println!(
            "Panda {name} + posture (K_n = {K_N} I, D_n = {D_N} I): Lyapunov residual \
             {rel:e} of W(0) = {w0} J; peak posture energy {peak_posture:e} J"
        );
        // W(0) is the potential alone: at rest, at q_n.
        let c = law(name);
        let d = case(&arm).regulation(&arm);
        let v0 = c
            .lyapunov(
                &arm,
                &ready(),
                &V7::zeros(),
                &gic::sim::Trajectory::desired(&d, 0.0),
            )
            .unwrap();
        assert_eq!(w0, v0);
        if name == "gic2" {
            assert!(rel > 1e-6, "{name}: {rel:e}");
        } else {
            // Rounding: measured 5.1e−15 (GIC-1), 3.4e−14 (GIC-2*); 1e−12 leaves a factor 30.
            assert!(rel < 1e-12, "{name}: {rel:e}");
            assert!(
                peak_posture > 1e6 * residual,
                "{peak_posture:e} vs {residual:e}"
            );
        }
    }
}

/// `(I − J_bᵀJ̄ᵀ)K_n(q − q_n)` (N·m): the part of the posture force the
/// task leaves to the null space. The posture task is at rest where it is
/// zero (then `q` is a stationary point of `½(q − q_n)ᵀK_n(q − q_n)` on
/// the self-motion manifold of the task's pose); damping alone leaves it
/// wherever the transient ended.
fn null_force(arm: &SerialArm<7>, q: &V7) -> V7 {
    let jbar = dynamically_consistent_inverse(arm, q).unwrap();
    let n = SMatrix::<f64, 7, 7>::identity() - arm.body_jacobian(q).transpose() * jbar.transpose();
    n * (q - ready()) * K_N
}

/// The task converges with the posture task (within 1 mm and 0.01 rad at
/// 5 s), and the posture task does its job: the final `‖q − q_n‖` is
/// smaller than with damping only, and the null-space part of the posture
/// force has nearly vanished (a hundredth of damping only's).
#[test]
fn posture_task_converges_and_pulls_toward_q_n() {
    let arm = panda();
    for name in ["gic1", "gic2-exact"] {
        let (with, without) = runs(name);
        let (a, b) = (
            with.samples.last().unwrap(),
            without.samples.last().unwrap(),
        );
        let (ea, eb) = ((a.q - ready()).norm(), (b.q - ready()).norm());
        let (fa, fb) = (null_force(&arm, &a.q).norm(), null_force(&arm, &b.q).norm());
        println!(
            "Panda {name} at 5 s: ‖q − q_n‖ = {ea:.4} rad with the posture task, {eb:.4} \
             damping only; null-space posture force {fa:e} vs {fb:e} N·m; \
             ‖p − p_d‖ {:e} vs {:e} m, rotation error {:e} vs {:e} rad",
            a.position_error.norm(),
            b.position_error.norm(),
            a.rotation_error_angle,
            b.rotation_error_angle
        );
        assert!(
            a.position_error.norm() < 1e-3,
            "{name}: {}",
            a.position_error
        );
        assert!(
            a.rotation_error_angle < 1e-2,
            "{name}: {}",
            a.rotation_error_angle
        );
        assert!(a.qd.amax() < 1e-2, "{name}: {}", a.qd);
        assert!(ea < eb, "{name}: {ea} vs {eb}");
        assert!(fa < 1e-2 * fb, "{name}: {fa:e} vs {fb:e}");
    }
}

/// The posture torque does not reach the task's acceleration, but it moves
/// `q`, and the task dynamics depend on `q` through `Λ(q)`: the two
/// task-space error trajectories are close, not identical. Quoted: the
/// largest difference in `‖p − p_d‖` and in the rotation error.
#[test]
fn task_error_stays_close_to_the_damping_only_run() {
    for name in ["gic1", "gic2-exact"] {
        let (with, without) = runs(name);
        let e0 = without.samples[0].position_error.norm();
        let (mut dp, mut dr) = (0.0_f64, 0.0_f64);
        for (a, b) in with.samples.iter().zip(&without.samples) {
            assert_eq!(a.t, b.t);
            dp = dp.max((a.position_error.norm() - b.position_error.norm()).abs());
            dr = dr.max((a.rotation_error_angle - b.rotation_error_angle).abs());
        }
        println!(
            "Panda {name}: largest |Δ‖p − p_d‖| = {dp:e} m (of ‖p − p_d‖(0) = {e0:.4} m), \
             largest |Δ rotation error| = {dr:e} rad, posture vs damping only"
        );
        assert!(dp > 0.0, "{name}: identical trajectories");
        assert!(dp < 0.2 * e0, "{name}: {dp:e}");
        assert!(dr < 0.1, "{name}: {dr:e}");
    }
}

/// For six joints the posture is ignored: `ControllerWithPosture<6>` gives
/// the plain `Controller`'s recording bit for bit (UR5e, paper regulation,
/// 0.5 s).
#[test]
fn six_joints_ignore_the_posture_in_the_simulator() {
    let arm = SerialArm::ur5e_seo2024();
    let (_, c) = paper::controllers().unwrap()[0];
    let p = Posture::new(
        paper::q0(),
        SMatrix::identity() * K_N,
        SMatrix::identity() * D_N,
    )
    .unwrap();
    let config = SimConfig {
        duration: 0.5,
        ..paper::sim_config()
    };
    let go = |law: &dyn ArmController| {
        simulate_arm(
            &arm,
            law,
            &paper::regulation(&arm),
            &paper::q0(),
            &SVector::zeros(),
            &config,
        )
        .unwrap()
    };
    let a = go(&ControllerWithPosture::new(c, p));
    let b = go(&c);
    assert_eq!(a.samples, b.samples);
}
