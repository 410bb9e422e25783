//! Near-singular Jacobians: on sweeps towards the UR5e's wrist (q₅ → 0),
//! elbow (q₃ → 0) and shoulder singularities, every control step either
//! returns a finite torque below an a-priori bound, or the documented
//! `ControlError::IllConditionedJacobian` carrying the measure that failed,
//! and once refused it stays refused closer to the singularity.
//!
//! The bound. With `c = |det J_b| / (‖J_b‖²_F / 6)³` (the controller's
//! measure) and `σ_max ≤ ‖J_b‖_F`, `|det J_b| ≤ σ_min σ_max⁵` gives
//! `‖J_b⁻¹‖₂ = 1/σ_min ≤ L = 216 / (c ‖J_b‖_F)`. The step solves
//! `q̇_r = J_b⁻¹ V*_d` and `q̈_r = J_b⁻¹(V̇*_d − J̇_b q̇_r)` and forms
//! `τ = M q̈_r + C q̇_r + G − J_bᵀ(f_G + K_d e_V)`, so
//! `‖τ‖ ≤ B(c)` with
//!
//! ```text
//! B(c) = ‖M‖_F L (‖V̇*_d‖ + ‖J̇_b‖_F L ‖V*_d‖) + ‖C‖_F L ‖V*_d‖ + ‖G‖
//!        + ‖J_b‖_F (‖f_G‖ + ‖K_d‖_F ‖e_V‖).
//! ```
//!
//! A step is only taken when `c ≥ c_min` (the threshold), so `B(c_min)`
//! bounds every torque the controller can return on the sweep; the test
//! checks both (with 1e−6 relative slack for the rounding of the solves).

use gic::control::{ControlError, Controller, Desired, Step, DEFAULT_MIN_CONDITIONING};
use gic::robot::SerialArm;
use gic::sim::paper;
use nalgebra::{Matrix6, Vector6};

fn desired(arm: &SerialArm<6>) -> Desired {
    // A moving target, so that q̇_r = J_b⁻¹V*_d is not trivially zero.
    Desired {
        pose: paper::regulation_target(arm),
        velocity: Vector6::new(0.1, -0.2, 0.05, 0.3, -0.1, 0.2),
        acceleration: Vector6::new(-0.2, 0.1, 0.3, 0.1, 0.2, -0.3),
        wrench: Default::default(),
    }
}

fn qd() -> Vector6<f64> {
    Vector6::new(0.1, -0.05, 0.2, 0.1, 0.15, -0.1)
}

/// The a-priori torque bound for a step taken at conditioning `c`.
fn torque_bound(arm: &SerialArm<6>, q: &Vector6<f64>, kd: &Matrix6<f64>, s: &Step, c: f64) -> f64 {
    let qd = qd();
    let (j, jdot) = arm.jacobian_and_derivative(q, &qd);
    let jn = j.norm();
    let l = 216.0 / (c * jn);
    let qd_r = l * s.v_star.norm();
    let qdd_r = l * (s.vdot_star.norm() + jdot.norm() * qd_r);
    let m = arm.mass_matrix(q).norm();
    let cm = arm.coriolis_matrix(q, &qd).norm();
    let g = arm.gravity(q).norm();
    (m * qdd_r + cm * qd_r + g + jn * (s.f_g.norm() + kd.norm() * s.e_v.norm())) * (1.0 + 1e-6)
}

/// Runs one sweep; returns the first parameter at which the step was refused.
fn sweep(
    name: &str,
    arm: &SerialArm<6>,
    c: &Controller,
    points: &[(f64, Vector6<f64>)],
) -> Option<f64> {
    let d = desired(arm);
    let mut refused_at = None;
    let mut max_tau: f64 = 0.0;
    for (x, q) in points {
        let r = c.step(arm, q, &qd(), &d);
        let j = arm.body_jacobian(q);
        let det = j.determinant();
        let f = j.norm_squared() / 6.0;
        let measure = det.abs() / (f * f * f);
        match r {
            Ok(s) => {
                assert!(
                    refused_at.is_none(),
                    "{name}: refused at {refused_at:?} but accepted again at {x:e}"
                );
                assert!(s.tau.iter().all(|t| t.is_finite()));
                assert!(!s.fallback);
                let here = torque_bound(arm, q, c.kd(), &s, s.conditioning);
                let worst = torque_bound(arm, q, c.kd(), &s, DEFAULT_MIN_CONDITIONING);
                let t = s.tau.norm();
                assert!(t <= here, "{name} at {x:e}: |τ| = {t:e} > bound {here:e}");
                assert!(
                    t <= worst,
                    "{name} at {x:e}: |τ| = {t:e} > threshold bound {worst:e}"
                );
                assert!(s.conditioning >= DEFAULT_MIN_CONDITIONING);
                assert!((s.conditioning - measure).abs() <= 1e-6 * measure);
                max_tau = max_tau.max(t);
            }
            Err(ControlError::IllConditionedJacobian {
                conditioning,
                det: d_err,
                threshold,
            }) => {
                assert_eq!(threshold, DEFAULT_MIN_CONDITIONING);
                assert!(
                    conditioning < threshold || conditioning == 0.0 || conditioning.is_nan(),
                    "{name} at {x:e}: refused with conditioning {conditioning:e}"
                );
                // The carried measure is the one recomputed from J_b.
                assert!(
                    (conditioning - measure).abs() <= 1e-6 * measure + 1e-300,
                    "{name} at {x:e}: carried {conditioning:e}, recomputed {measure:e}"
                );
                assert!((d_err - det).abs() <= 1e-6 * det.abs() + 1e-300);
                refused_at.get_or_insert(*x);
            }
            Err(e) => panic!("{name} at {x:e}: undocumented error {e:?}"),
        }
    }
    eprintln!("{name}: first refused at {refused_at:?}, max |τ| before = {max_tau:.3e}");
    refused_at
}

fn with(q: &Vector6<f64>, i: usize, v: f64) -> Vector6<f64> {
    let mut q = *q;
    q[i] = v;
    q
}

/// Offsets 10⁰ … 10⁻²⁰, then exactly zero.
fn offsets() -> Vec<f64> {
    (0..=20)
        .map(|k| 10f64.powi(-k))
        .chain(core::iter::once(0.0))
        .collect()
}

fn arms() -> [(&'static str, SerialArm<6>); 2] {
    [
        (
            "ur5e",
            SerialArm::ur5e().with_armature(&Vector6::repeat(0.1)),
        ),
        ("seo2024", SerialArm::ur5e_seo2024()),
    ]
}

#[test]
fn wrist_singularity_q5_to_zero() {
    for (arm_name, arm) in arms() {
        for (name, c) in paper::controllers().unwrap() {
            let pts: Vec<_> = offsets()
                .into_iter()
                .map(|x| (x, with(&paper::q0(), 4, x)))
                .collect();
            let at = sweep(&format!("{arm_name} {name} wrist"), &arm, &c, &pts);
            // Refused before q₅ reaches 1e−12, and at q₅ = 0 exactly.
            assert!(at.is_some_and(|x| x >= 1e-12), "{at:?}");
        }
    }
}

#[test]
fn elbow_singularity_q3_to_zero() {
    for (arm_name, arm) in arms() {
        for (name, c) in paper::controllers().unwrap() {
            let pts: Vec<_> = offsets()
                .into_iter()
                .map(|x| (x, with(&paper::q0(), 2, x)))
                .collect();
            let at = sweep(&format!("{arm_name} {name} elbow"), &arm, &c, &pts);
            assert!(at.is_some_and(|x| x >= 1e-12), "{at:?}");
        }
    }
}

/// The shoulder singularity (wrist centre on the base axis): `det J_b` as a
/// function of `q₂` changes sign there; bracket it on a grid, bisect to
/// adjacent floats, then approach from one side.
#[test]
fn shoulder_singularity() {
    for (arm_name, arm) in arms() {
        let det = |q2: f64| arm.body_jacobian(&with(&paper::q0(), 1, q2)).determinant();
        // q₃ = 0.4 and q₅ = −0.5 are fixed away from the other two singularities.
        let grid: Vec<f64> = (0..=720)
            .map(|i| -core::f64::consts::PI + i as f64 * core::f64::consts::PI / 360.0)
            .collect();
        let (mut lo, mut hi) = grid
            .windows(2)
            .map(|w| (w[0], w[1]))
            .find(|&(a, b)| det(a) * det(b) < 0.0)
            .expect("det J_b changes sign in q₂");
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                break;
            }
            if det(lo) * det(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let q2s = lo;
        assert!(
            det(q2s).abs() < 1e-12,
            "bisection ended at det {:e}",
            det(q2s)
        );
        for (name, c) in paper::controllers().unwrap() {
            let pts: Vec<_> = offsets()
                .into_iter()
                .map(|x| (x, with(&paper::q0(), 1, q2s - x)))
                .collect();
            let at = sweep(&format!("{arm_name} {name} shoulder"), &arm, &c, &pts);
            assert!(at.is_some_and(|x| x >= 1e-12), "{at:?}");
        }
    }
}

/// With the authors' fallback enabled the same sweep never errors: below
/// `|det J_b| < 0.01` the step is `τ = G − J_bᵀ(f_G + K_d e_V)`, bounded by
/// `‖G‖ + ‖J_b‖_F(‖f_G‖ + ‖K_d‖_F‖e_V‖)`, and is flagged.
#[test]
fn fallback_torque_is_bounded_at_singularities() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let d = desired(&arm);
    for (name, c) in paper::controllers_with_fallback().unwrap() {
        for i in [1usize, 2, 4] {
            for x in offsets() {
                let q = with(&paper::q0(), i, x);
                let s = c.step(&arm, &q, &qd(), &d).unwrap();
                let j = arm.body_jacobian(&q);
                if j.determinant().abs() < paper::FALLBACK_DET * (1.0 - 1e-9) {
                    assert!(s.fallback, "{name} joint {i} at {x:e}");
                    let want = arm.gravity(&q) - j.transpose() * (s.f_g + c.kd() * s.e_v);
                    assert!((s.tau - want).norm() <= 1e-12 * (1.0 + want.norm()));
                    let bound = arm.gravity(&q).norm()
                        + j.norm() * (s.f_g.norm() + c.kd().norm() * s.e_v.norm());
                    assert!(s.tau.norm() <= bound * (1.0 + 1e-12));
                }
            }
        }
    }
}
