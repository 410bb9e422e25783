//! Accuracy of the SO(3)/SE(3) maps against 256-bit references evaluated
//! from the same f64 inputs (see `tests/common/hp.rs`).
//!
//! Normwise relative error: Frobenius norm for matrices, 2-norm for vectors;
//! for `se3::exp` the maximum over `R` and `p`, for `se3::log` over `b` and
//! `ψ`, for `bernoulli` over its diagonal and upper-right 3×3 blocks (each
//! is stricter than the error of the whole 4×4 / 6-vector / 6×6).
//!
//! Logs are checked on f64 matrices `R_f = round(R_ref(ψ))` against the
//! 256-bit log of the nearest rotation to that same `R_f` (its polar
//! factor). Within 1e−14 of π, where the skew part of `R_f` is at rounding
//! level and either sign of ψ is a correct logarithm, the error is measured
//! to the nearer of `ψ_ref` and its antipodal representative
//! `−ψ_ref(2π − θ)/θ` (with the `b` that matches it).
//!
//! Regenerate the table of `proofs-notes/accuracy.md` with
//! `cargo test --release --test all lie_accuracy:: -- --nocapture`.

use crate::common;

use common::hp::{self, Hp, Rng};
use gic::{se3, so3};
use nalgebra::{Rotation3, Vector3, Vector6};

const BOUND: f64 = 2e-15;

const FUNCTIONS: [&str; 7] = [
    "so3::exp",
    "so3::log",
    "left_jacobian",
    "left_jacobian_inv",
    "se3::exp",
    "se3::log",
    "bernoulli",
];

struct Regime {
    name: &'static str,
    inputs: Vec<(Vector3<f64>, Vector3<f64>)>,
}

fn axes() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(0.36, 0.48, 0.8),
        Vector3::new(1.0, 2.0, 3.0).normalize(),
        Vector3::new(1.0, 1.0, 1.0).normalize(),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(1.0, -1.0, 0.0).normalize(),
        Vector3::new(-0.6, 0.0, 0.8),
        Vector3::new(0.2, -0.9, 0.3).normalize(),
    ]
}

fn translation(i: usize, axis: &Vector3<f64>) -> Vector3<f64> {
    match i % 3 {
        0 => Vector3::new(0.3, -0.7, 1.1),
        1 => Vector3::new(-6.0, 2.5, 7.5),
        // Mostly along the axis: exercises the Jordan part of ad_ξ.
        _ => axis * 4.0 + Vector3::new(0.01, -0.02, 0.005),
    }
}

fn regimes() -> Vec<Regime> {
    let axes = axes();
    let mut small = Vec::new();
    for k in 0..=300 {
        let theta: f64 = format!("1e-{k}").parse().unwrap();
        for j in 0..2 {
            let axis = axes[(2 * k + j) % axes.len()];
            small.push((axis * theta, translation(k + j, &axis)));
        }
    }
    let mut near_pi = Vec::new();
    for k in 1..=16 {
        let theta = core::f64::consts::PI - format!("1e-{k}").parse::<f64>().unwrap();
        for (j, axis) in axes.iter().enumerate().take(4) {
            near_pi.push((axis * theta, translation(k + j, axis)));
        }
    }
    let at_pi = axes
        .iter()
        .enumerate()
        .map(|(j, a)| (a * core::f64::consts::PI, translation(j, a)))
        .collect();
    let mut rng = Rng(0x5eed_0001);
    let random = (0..500)
        .map(|_| {
            let psi = rng.direction() * rng.range(0.0, core::f64::consts::PI);
            let b = Vector3::new(
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
            );
            (psi, b)
        })
        .collect();
    let mut peer = Vec::new();
    for (i, theta) in [1.5e-4, 1e-3, 1e-6, core::f64::consts::PI - 0.01]
        .into_iter()
        .enumerate()
    {
        for (j, axis) in axes.iter().enumerate().take(4) {
            peer.push((axis * theta, translation(i + j, axis)));
        }
    }
    vec![
        Regime {
            name: "θ = 10⁻ᵏ, k = 0…300",
            inputs: small,
        },
        Regime {
            name: "θ = π − 10⁻ᵏ, k = 1…16",
            inputs: near_pi,
        },
        Regime {
            name: "θ = π (f64)",
            inputs: at_pi,
        },
        Regime {
            name: "random, ‖ψ‖ < π, bᵢ ∈ [−10, 10]",
            inputs: random,
        },
        Regime {
            name: "peer points θ = 1.5e−4, 1e−3, 1e−6, π − 0.01",
            inputs: peer,
        },
    ]
}

/// Errors of the seven functions at one input `(ψ, b)`.
fn errors(hp: &mut Hp, psi: &Vector3<f64>, b: &Vector3<f64>) -> [f64; 7] {
    let psi_h = hp::v3(psi);
    let b_h = hp::v3(b);
    let xi = Vector6::new(b.x, b.y, b.z, psi.x, psi.y, psi.z);

    let r_ref = hp::exp_so3(hp, &psi_h);
    let a_ref = hp::left_jacobian(&psi_h);
    let a_inv_ref = hp::inv3(&a_ref);
    let p_ref = hp::mv(&a_ref, &b_h);

    let e_exp = hp::rel_m3(so3::exp(psi).matrix(), &r_ref);
    let e_a = hp::rel_m3(&so3::left_jacobian(psi), &a_ref);
    let e_ainv = hp::rel_m3(&so3::left_jacobian_inv(psi), &a_inv_ref);

    let g = se3::exp(&xi);
    let e_se3_exp =
        hp::rel_m3(g.rotation().matrix(), &r_ref).max(hp::rel_v3(g.translation(), &p_ref));

    // Logs: of the rounded f64 matrix, against the log of its polar factor.
    let r_f = hp::m3_to_f64(&r_ref);
    let p_f = hp::v3_to_f64(&p_ref);
    let (psi_ref, theta_ref) = hp::log_so3(hp, &hp::polar(&hp::m3(&r_f)));
    let rot = Rotation3::from_matrix_unchecked(r_f);
    let psi_out = so3::log(&rot);
    let xi_out = se3::log(&se3::Pose::new(rot, p_f));
    let (b_out, psi_out6) = hp::split6(&xi_out);
    let p_f_h = hp::v3(&p_f);
    let se3_err = |psi_r: &hp::V3| {
        let b_r = hp::mv(&hp::inv3(&hp::left_jacobian(psi_r)), &p_f_h);
        hp::rel_v3(&b_out, &b_r).max(hp::rel_v3(&psi_out6, psi_r))
    };
    let mut e_log = hp::rel_v3(&psi_out, &psi_ref);
    let mut e_se3_log = se3_err(&psi_ref);
    let gap = hp::to_f64(&hp::sub(&hp.pi(), &theta_ref));
    if gap < 1e-14 {
        let alt = hp::antipodal(hp, &psi_ref, &theta_ref);
        e_log = e_log.min(hp::rel_v3(&psi_out, &alt));
        e_se3_log = e_se3_log.min(se3_err(&alt));
    }

    let (j_ref, u_ref) = hp::bernoulli(hp, &b_h, &psi_h);
    let bm = se3::bernoulli(&xi);
    let lower = hp::block(&bm, 3, 0);
    let e_bern = if lower == nalgebra::Matrix3::zeros() {
        hp::rel_m3(&hp::block(&bm, 0, 0), &j_ref)
            .max(hp::rel_m3(&hp::block(&bm, 3, 3), &j_ref))
            .max(hp::rel_m3(&hp::block(&bm, 0, 3), &u_ref))
    } else {
        f64::INFINITY
    };
    [e_exp, e_log, e_a, e_ainv, e_se3_exp, e_se3_log, e_bern]
}

#[test]
fn accuracy_table() {
    let mut hp = Hp::new();
    let regimes = regimes();
    let mut table = Vec::new();
    let mut failures = Vec::new();
    for regime in &regimes {
        let mut max = [0.0f64; 7];
        let mut worst = [(Vector3::zeros(), Vector3::zeros()); 7];
        for (psi, b) in &regime.inputs {
            let e = errors(&mut hp, psi, b);
            for i in 0..7 {
                // NaN must count as a failure.
                if e[i].is_nan() || e[i] > max[i] {
                    max[i] = if e[i].is_nan() { f64::INFINITY } else { e[i] };
                    worst[i] = (*psi, *b);
                }
            }
        }
        for i in 0..7 {
            if max[i].is_nan() || max[i] > BOUND {
                failures.push(format!(
                    "{} in regime '{}': {:e} at ψ = {:?}, b = {:?}",
                    FUNCTIONS[i], regime.name, max[i], worst[i].0, worst[i].1
                ));
            }
        }
        table.push((regime.name, regime.inputs.len(), max));
    }
    println!("| regime | inputs | {} |", FUNCTIONS.join(" | "));
    println!("|---|---|{}", "---|".repeat(7));
    for (name, n, max) in &table {
        let cells: Vec<String> = max.iter().map(|e| format!("{e:.1e}")).collect();
        println!("| {name} | {n} | {} |", cells.join(" | "));
    }
    let mut overall = [0.0f64; 7];
    for (_, _, max) in &table {
        for i in 0..7 {
            overall[i] = overall[i].max(max[i]);
        }
    }
    let cells: Vec<String> = overall.iter().map(|e| format!("{e:.1e}")).collect();
    println!("| **all** | | {} |", cells.join(" | "));
    assert!(
        failures.is_empty(),
        "accuracy bound {BOUND:e} exceeded:\n{}",
        failures.join("\n")
    );
}

/// The tabulated `(−1)ⁿBₙ/n!` equal the 256-bit values from the recurrence,
/// correctly rounded.
#[test]
fn bernoulli_coefficients_match_recurrence() {
    let hp = Hp::new();
    for n in 0..=100 {
        let r = hp::to_f64(&hp.bern[n]);
        assert_eq!(gic::lie::series::bernoulli_coefficient(n), r, "n = {n}");
    }
    assert_eq!(hp::to_f64(&hp.bern[4]), -1.0 / 720.0);
}

/// The 256-bit references agree with each other: `𝓑_ξ` from its series
/// inverts the series of the right Jacobian `A(−ψ)` blockwise, and the polar
/// factor of an exact rotation is itself.
#[test]
fn references_are_consistent() {
    let mut hp = Hp::new();
    let psi = Vector3::new(0.4, -1.9, 2.2);
    let psi_h = hp::v3(&psi);
    let r = hp::exp_so3(&mut hp, &psi_h);
    let (back, _) = hp::log_so3(&mut hp, &r);
    assert!(hp::rel_v3(&psi, &back) < 1e-70);
    let u = hp::polar(&r);
    assert!(hp::to_f64(&hp::fro(&hp::msub(&u, &r))) < 1e-70);
    // Diagonal block of 𝓑 is A(−ψ)⁻¹.
    let b_h = hp::v3(&Vector3::new(1.0, 2.0, -0.5));
    let (j, _) = hp::bernoulli(&hp, &b_h, &psi_h);
    let neg: hp::V3 = core::array::from_fn(|i| psi_h[i].neg());
    let prod = hp::mm(&j, &hp::left_jacobian(&neg));
    assert!(hp::to_f64(&hp::fro(&hp::msub(&prod, &hp::eye3()))) < 1e-40);
    // to_f64 rounds correctly on a few exactly known values.
    assert_eq!(hp::to_f64(&hp::f(0.1)), 0.1);
    assert_eq!(hp::to_f64(&hp::div(&hp::int(1), &hp::int(3))), 1.0 / 3.0);
    assert_eq!(hp::to_f64(&hp::f(-1e-300)), -1e-300);
}

/// The harness catches the failure mode quoted for other libraries: `𝓑_ξ`
/// from the same Lemma-4 form but with the textbook closed-form
/// coefficients `(1 − α)/θ²` and `(1 − α + θα′/2)/θ⁴` (no series) is far
/// off near θ = 0, while `se3::bernoulli` stays at ulp level.
#[test]
fn harness_detects_naive_closed_form() {
    let mut hp = Hp::new();
    let naive = |xi: &Vector6<f64>| {
        let (b, psi) = hp::split6(xi);
        let t = psi.norm();
        let h = 0.5 * t;
        let (s, c) = (libm::sin(h), libm::cos(h));
        let alpha = h * c / s;
        let dalpha = 0.5 * c / s - 0.5 * h / (s * s);
        let d = (1.0 - alpha) / (t * t);
        let c4 = (1.0 - alpha + 0.5 * t * dalpha) / (t * t * t * t);
        let (w, bh) = (so3::hat(&psi), so3::hat(&b));
        let cm = w * bh + bh * w;
        let w2 = w * w;
        let j = nalgebra::Matrix3::identity() + w * 0.5 + w2 * d;
        let upper = bh * 0.5 + cm * d + (w2 * cm + cm * w2 + cm * (t * t)) * c4;
        (j, upper)
    };
    println!("| θ | naive closed form | se3::bernoulli |");
    println!("|---|---|---|");
    for theta in [1e-6, 1.5e-4, 1e-3, 1e-2, 1.0] {
        let axis = Vector3::new(0.36, 0.48, 0.8);
        let psi = axis * theta;
        let b = Vector3::new(0.3, -0.7, 1.1);
        let xi = Vector6::new(b.x, b.y, b.z, psi.x, psi.y, psi.z);
        let (j_ref, u_ref) = hp::bernoulli(&hp, &hp::v3(&b), &hp::v3(&psi));
        let (j, u) = naive(&xi);
        let e_naive = hp::rel_m3(&j, &j_ref).max(hp::rel_m3(&u, &u_ref));
        let e_ours = errors(&mut hp, &psi, &b)[6];
        println!("| {theta:e} | {e_naive:.1e} | {e_ours:.1e} |");
        if theta <= 1.5e-4 {
            assert!(
                e_naive > 100.0 * BOUND,
                "naive closed form unexpectedly accurate: {e_naive:e}"
            );
        }
        assert!(e_ours <= BOUND);
    }
}
