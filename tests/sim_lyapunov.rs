//! The Lyapunov identity along closed-loop arm trajectories:
//! `V(t) − V(0) + ∫₀ᵗ e_VᵀK_d e_V ds = 0` under continuous control for
//! GIC-1 and GIC-2*, and visibly nonzero for the published GIC-2.

use gic::control::Controller;
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{paper, simulate_arm, ControlTiming, Integrator, SimConfig, Trajectory};
use gic::so3;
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

/// Relative residual `max_t |V(t) − V(0) + ∫e_VᵀK_d e_V| / V(0)`.
fn residual(
    arm: &SerialArm<6>,
    c: &Controller,
    tr: &dyn Trajectory,
    q0: &Vector6<f64>,
    t: f64,
) -> f64 {
    let rec = simulate_arm(arm, c, tr, q0, &Vector6::zeros(), &tight(t)).unwrap();
    let v0 = rec.samples[0].lyapunov;
    assert!(v0 > 0.0);
    // The loop really dissipates: V falls by more than half.
    assert!(rec.samples.last().unwrap().lyapunov < 0.5 * v0);
    check_against_predicted_rate(arm, c, tr, &rec);
    rec.lyapunov_residual() / v0
}

/// The residual is what the exact rate predicts: `V̇ + e_VᵀK_d e_V =
/// Ṗ − f_Gᵀe_V` (zero except for GIC-2, where it is `ξᵀK_ξ(𝓑_ξ − I)e_V`).
/// Integrating the controller's `lyapunov_rate` over the 10 ms samples
/// (trapezoid) reproduces the simulated residual to within 2 % of its size.
fn check_against_predicted_rate(
    arm: &SerialArm<6>,
    c: &Controller,
    tr: &dyn Trajectory,
    rec: &gic::sim::Recording,
) {
    let mismatch = |s: &gic::sim::Sample| {
        let d = tr.desired(s.t);
        c.lyapunov_rate(arm, &s.q, &s.qd, &d).unwrap()
            + c.dissipation_rate(arm, &s.q, &s.qd, &d).unwrap()
    };
    let v0 = rec.samples[0].lyapunov;
    let mut predicted = 0.0;
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for w in rec.samples.windows(2) {
        predicted += 0.5 * (w[1].t - w[0].t) * (mismatch(&w[0]) + mismatch(&w[1]));
        let simulated = w[1].lyapunov - v0 + w[1].dissipated;
        worst = worst.max((simulated - predicted).abs());
        scale = scale.max(simulated.abs());
    }
    // Measured: 0.4–1.1 % of the GIC-2 residual (trapezoid error at 10 ms).
    assert!(
        worst < 0.02 * scale + 1e-6 * v0,
        "predicted vs simulated: {worst:e} (scale {scale:e})"
    );
}

/// Runs the three controllers on one paper case and checks the residuals.
/// `gic2_min`: a floor under the published GIC-2's residual, set at about
/// half the measured value (proofs-notes/sim.md lists the measurements).
fn paper_case(arm: &SerialArm<6>, tr: &dyn Trajectory, label: &str, gic2_min: f64) {
    paper_case_from(arm, tr, &paper::q0(), label, gic2_min)
}

fn paper_case_from(
    arm: &SerialArm<6>,
    tr: &dyn Trajectory,
    q0: &Vector6<f64>,
    label: &str,
    gic2_min: f64,
) {
    let [(_, c1), (_, c2), (_, c2x)] = paper::controllers().unwrap();
    let r1 = residual(arm, &c1, tr, q0, paper::DURATION);
    let r2 = residual(arm, &c2, tr, q0, paper::DURATION);
    let r2x = residual(arm, &c2x, tr, q0, paper::DURATION);
    println!("{label}: relative residual gic1 {r1:.3e}, gic2 {r2:.3e}, gic2-exact {r2x:.3e}");
    assert!(r1 < 1e-10, "{label} gic1 {r1:e}");
    assert!(r2x < 1e-10, "{label} gic2* {r2x:e}");
    // Published GIC-2 breaks the identity (by 1.8–2.5 % of V(0) on the
    // regulation case, 0.08 % on the perturbed tracking case); far above
    // what GIC-2* leaves.
    assert!(r2 > gic2_min, "{label} gic2 {r2:e}");
    assert!(r2 > 1e4 * r2x.max(1e-12), "{label}: {r2:e} vs {r2x:e}");
}

#[test]
fn paper_regulation_ur5e_with_armature() {
    let arm = ur5e();
    paper_case(&arm, &paper::regulation(&arm), "regulation ur5e", 1e-2);
}

/// The paper's tracking case starts on the trajectory at rest (`g(0) = g_d(0)`,
/// `V(0) = V_d(0) = 0`), so under continuous control `e ≡ 0` and `V ≡ 0`:
/// the identity is trivially met. Check that, then perturb the start.
fn tracking_stays_on_trajectory(arm: &SerialArm<6>) {
    let tr = paper::tracking_trajectory(arm);
    for (name, c) in paper::controllers().unwrap() {
        let rec = simulate_arm(arm, &c, &tr, &paper::q0(), &Vector6::zeros(), &tight(2.5)).unwrap();
        let worst = rec
            .samples
            .iter()
            .map(|s| s.lyapunov.abs())
            .fold(0.0, f64::max);
        let pos = rec
            .samples
            .iter()
            .map(|s| s.position_error.norm())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-12 && pos < 1e-9,
            "{name}: V {worst:e}, position {pos:e}"
        );
    }
}

/// The paper's start nudged off the trajectory, so `V(0) > 0`.
fn perturbed_q0() -> Vector6<f64> {
    paper::q0() + Vector6::new(0.15, -0.1, 0.1, -0.2, 0.15, -0.1)
}

#[test]
fn paper_tracking_ur5e_with_armature() {
    let arm = ur5e();
    tracking_stays_on_trajectory(&arm);
    paper_case_from(
        &arm,
        &paper::tracking_trajectory(&arm),
        &perturbed_q0(),
        "tracking ur5e (perturbed start)",
        4e-4,
    );
}

#[test]
fn paper_regulation_seo2024() {
    let arm = SerialArm::ur5e_seo2024();
    paper_case(&arm, &paper::regulation(&arm), "regulation seo2024", 1e-2);
}

#[test]
fn paper_tracking_seo2024() {
    let arm = SerialArm::ur5e_seo2024();
    tracking_stays_on_trajectory(&arm);
    paper_case_from(
        &arm,
        &paper::tracking_trajectory(&arm),
        &perturbed_q0(),
        "tracking seo2024 (perturbed start)",
        4e-4,
    );
}

/// A well-conditioned home for the random cases: elbow bent (q₃ far from
/// 0 and π), wrist 2 far from 0, the wrist centre away from the base axis.
fn random_home() -> Vector6<f64> {
    Vector6::new(0.3, -1.3, 1.7, -1.0, -1.4, 0.3)
}

proptest! {
    #![proptest_config(crate::common::config(8))]
    /// Random starts and reachable targets away from singularities, 1 s.
    #[test]
    fn random_regulation_and_tracking(
        q0 in prop::array::uniform6(-0.3f64..0.3),
        dq in prop::array::uniform6(-0.4f64..0.4),
        ds in prop::array::uniform6(-0.15f64..0.15),
        psi in prop::array::uniform3(-0.6f64..0.6),
        tracking in any::<bool>(),
    ) {
        let arm = ur5e();
        let q0 = random_home() + Vector6::from(q0);
        let qt = q0 + Vector6::from(dq);
        let gt = arm.forward_kinematics(&qt);
        let target = Pose::new(so3::exp(&Vector3::from(psi)) * gt.rotation(), *gt.translation());
        // The cubic starts off the arm's initial pose, so V(0) > 0.
        let start = arm.forward_kinematics(&(q0 + Vector6::from(ds)));
        let cubic;
        let constant;
        let tr: &dyn Trajectory = if tracking {
            cubic = gic::sim::PaperCubic::new(start, target, 0.8).unwrap();
            &cubic
        } else {
            constant = gic::sim::ConstantPose::new(target);
            &constant
        };
        let [(_, c1), _, (_, c2x)] = paper::controllers().unwrap();
        for c in [&c1, &c2x] {
            let rec = simulate_arm(&arm, c, tr, &q0, &Vector6::zeros(), &tight(1.0));
            prop_assert!(rec.is_ok(), "{:?}", rec.err());
            let rec = rec.unwrap();
            let v0 = rec.samples[0].lyapunov;
            prop_assert!(v0 > 1e-3, "V(0) = {}", v0);
            let r = rec.lyapunov_residual() / v0;
            prop_assert!(within!("sim_lyapunov::random_regulation_and_tracking:214", r, 1e-6, true), "residual {:e}", r);
        }
    }
}

/// A NaN `V` anywhere makes the residual NaN, wherever it sits in the run
/// (`f64::max` alone would drop it and report the finite rest).
#[test]
fn lyapunov_residual_propagates_nan() {
    use gic::sim::Recording;
    let arm = gic::robot::SerialArm::ur5e().with_armature(&nalgebra::Vector6::repeat(0.1));
    let (_, controller) = gic::sim::paper::controllers().unwrap()[0];
    let config = gic::sim::paper::sim_config();
    let q0 = gic::sim::paper::q0();
    let traj = gic::sim::paper::regulation(&arm);
    let mut rec: Recording = gic::sim::simulate_arm(
        &arm,
        &controller,
        &traj,
        &q0,
        &nalgebra::Vector6::zeros(),
        &gic::sim::SimConfig {
            duration: 0.05,
            ..config
        },
    )
    .unwrap();
    assert!(rec.lyapunov_residual().is_finite());
    rec.samples[1].lyapunov = f64::NAN;
    assert!(rec.lyapunov_residual().is_nan());
}
