//! The cancelling coefficients of `gic::lie::series`: both branches agree at
//! each threshold, and every coefficient matches its defining closed form
//! evaluated in high precision (enough bits to absorb the cancellation:
//! 256 + 8·log₂(1/θ)).

use astro_float::{BigFloat, Consts, RoundingMode};
use gic::lie::series::{self, branches};

const RM: RoundingMode = RoundingMode::ToEven;
const EPS: f64 = f64::EPSILON;

/// High-precision values of the coefficients at `theta`, from their
/// definitions (no rewriting): `[sinc, (1−cos)/θ², (θ−sin)/θ³, Ψ, Φ,
/// (1−α)/θ², (1−α+θα′/2)/θ⁴]`.
fn reference(theta: f64, cc: &mut Consts) -> [f64; 7] {
    let extra = if theta < 1.0 {
        8 * (-theta.log2()).ceil() as usize
    } else {
        0
    };
    let p = 256 + extra;
    let n = |x: f64| BigFloat::from_f64(x, p);
    let t = n(theta);
    let one = n(1.0);
    let (add, sub, mul, div) = (
        |a: &BigFloat, b: &BigFloat| a.add(b, p, RM),
        |a: &BigFloat, b: &BigFloat| a.sub(b, p, RM),
        |a: &BigFloat, b: &BigFloat| a.mul(b, p, RM),
        |a: &BigFloat, b: &BigFloat| a.div(b, p, RM),
    );
    let s = t.sin(p, RM, cc);
    let c = t.cos(p, RM, cc);
    let t2 = mul(&t, &t);
    let t3 = mul(&t2, &t);
    let t4 = mul(&t2, &t2);
    let t6 = mul(&t4, &t2);
    let omc = sub(&one, &c);
    let sinc = div(&s, &t);
    let b = div(&omc, &t2);
    let c3 = div(&sub(&t, &s), &t3);
    let psi = div(&sub(&mul(&n(2.0), &omc), &mul(&t, &s)), &t4);
    let quarter = n(0.25);
    let phi = div(
        &sub(
            &sub(&omc, &mul(&mul(&t, &s), &quarter)),
            &mul(&t2, &quarter),
        ),
        &t6,
    );
    // α(θ) = h cot h and α′(θ) = ½ cot h − (h/2) csc² h, h = θ/2.
    let h = mul(&t, &n(0.5));
    let sh = h.sin(p, RM, cc);
    let ch = h.cos(p, RM, cc);
    let cot = div(&ch, &sh);
    let alpha = mul(&h, &cot);
    let dalpha = sub(&mul(&cot, &n(0.5)), &div(&mul(&h, &n(0.5)), &mul(&sh, &sh)));
    let one_minus_alpha = sub(&one, &alpha);
    let d = div(&one_minus_alpha, &t2);
    let c4 = div(
        &add(&one_minus_alpha, &mul(&mul(&t, &dalpha), &n(0.5))),
        &t4,
    );
    [sinc, b, c3, psi, phi, d, c4].map(|x| to_f64(&x))
}

/// Rounds through the decimal representation (ample for error measurement).
fn to_f64(x: &BigFloat) -> f64 {
    let mut cc = Consts::new().unwrap();
    let s = x.format(astro_float::Radix::Dec, RM, &mut cc).unwrap();
    s.parse().unwrap()
}

fn ulps(x: f64, r: f64) -> f64 {
    ((x - r) / r).abs() / EPS
}

/// Points just below and just above a threshold: `T(1 ± 2⁻ʲ)`, j = 6…40,
/// and the threshold itself with its f64 neighbours.
fn around(t: f64) -> Vec<f64> {
    let mut v = vec![
        t,
        f64::from_bits(t.to_bits() - 1),
        f64::from_bits(t.to_bits() + 1),
    ];
    for j in 6..=40 {
        let d = (-(j as f64)).exp2();
        v.push(t * (1.0 - d));
        v.push(t * (1.0 + d));
    }
    v
}

const AGREE_ULPS: f64 = 4.0;

/// Name, threshold, series branch, closed branch.
type Case = (&'static str, f64, fn(f64) -> f64, fn(f64) -> f64);

#[test]
fn branches_agree_at_thresholds() {
    let mut worst = Vec::new();
    let cases: [Case; 5] = [
        (
            "sinc",
            series::SINC_THRESHOLD,
            branches::sinc_series,
            branches::sinc_closed,
        ),
        (
            "one_minus_cos",
            series::ONE_MINUS_COS_THRESHOLD,
            branches::one_minus_cos_series,
            branches::one_minus_cos_closed,
        ),
        (
            "theta_minus_sin",
            series::THETA_MINUS_SIN_THRESHOLD,
            branches::theta_minus_sin_series,
            branches::theta_minus_sin_closed,
        ),
        ("psi", series::PSI_THRESHOLD, branches::psi_series, |t| {
            let (s, c) = libm::sincos(0.5 * t);
            branches::psi_closed(t, s, c)
        }),
        ("phi", series::PHI_THRESHOLD, branches::phi_series, |t| {
            let (s, c) = libm::sincos(0.5 * t);
            branches::phi_closed(t, s, c)
        }),
    ];
    for (name, t, ser, clo) in cases {
        let mut m: f64 = 0.0;
        for x in around(t) {
            let (a, b) = (ser(x), clo(x));
            m = m.max(ulps(a, b));
        }
        worst.push((name, m));
        assert!(
            m <= AGREE_ULPS,
            "{name}: branches differ by {m} ulps at θ* = {t}"
        );
    }
    // log_scale: threshold on r = s/w.
    let mut m: f64 = 0.0;
    for w in [1.0, 0.5, 4.0, 3.9999] {
        for r in around(series::LOG_SCALE_THRESHOLD) {
            let s = r * w;
            m = m.max(ulps(
                branches::log_scale_series(s, w),
                branches::log_scale_closed(s, w),
            ));
        }
    }
    assert!(m <= AGREE_ULPS, "log_scale: branches differ by {m} ulps");
    worst.push(("log_scale", m));
    println!("branch disagreement at thresholds (ulps): {worst:?}");
}

/// Each public coefficient against its 256+-bit definition, on θ = 10⁻ᵏᐟ⁴
/// (k = 0…1200) and a fine grid on (0, π] (to 6 for `Φ`'s closed
/// branch; `d`, `c₄` up to 6).
#[test]
fn coefficients_match_high_precision() {
    let mut cc = Consts::new().unwrap();
    let mut thetas: Vec<f64> = (0..=1200).map(|k| 10f64.powf(-(k as f64) / 4.0)).collect();
    thetas.extend((1..=600).map(|i| i as f64 * 0.01));
    for t in [
        series::SINC_THRESHOLD,
        series::ONE_MINUS_COS_THRESHOLD,
        series::THETA_MINUS_SIN_THRESHOLD,
        series::PSI_THRESHOLD,
        series::PHI_THRESHOLD,
    ] {
        thetas.extend(around(t));
    }
    let mut max = [0.0f64; 5];
    let names = [
        "sinc",
        "one_minus_cos_over_sq",
        "theta_minus_sin_over_cube",
        "one_minus_alpha_over_sq",
        "bernoulli_quartic",
    ];
    for &t in &thetas {
        let r = reference(t, &mut cc);
        let got = [
            series::sinc(t),
            series::one_minus_cos_over_sq(t),
            series::theta_minus_sin_over_cube(t),
            series::one_minus_alpha_over_sq(t),
            series::bernoulli_quartic(t),
        ];
        let refs = [r[0], r[1], r[2], r[5], r[6]];
        for i in 0..5 {
            // sinc vanishes at π; measure there relative to 1 (its scale).
            let e = if i == 0 {
                (got[i] - refs[i]).abs() / EPS
            } else {
                ulps(got[i], refs[i])
            };
            assert!(
                e <= 6.0,
                "{} at θ = {t:e}: {} vs {} ({e} ulps)",
                names[i],
                got[i],
                refs[i]
            );
            max[i] = max[i].max(e);
        }
        // Both branches of Ψ and Φ where they are used.
        let (s, c) = libm::sincos(0.5 * t);
        let psi = if t < series::PSI_THRESHOLD {
            branches::psi_series(t)
        } else {
            branches::psi_closed(t, s, c)
        };
        let phi = if t < series::PHI_THRESHOLD {
            branches::phi_series(t)
        } else {
            branches::phi_closed(t, s, c)
        };
        assert!(ulps(psi, r[3]) <= 6.0, "Ψ at {t:e}");
        assert!(ulps(phi, r[4]) <= 6.0, "Φ at {t:e}");
    }
    println!(
        "max error (ulps): {:?}",
        names.iter().zip(max).collect::<Vec<_>>()
    );
}

/// `log_scale(s, w) = 2 atan2(s, w)/s` on both sides of its threshold and
/// for subnormal `s`.
#[test]
fn log_scale_matches_high_precision() {
    let mut cc = Consts::new().unwrap();
    for w in [1.0, 0.25, 3.0, 1e-3] {
        for k in 0..=320 {
            let s = w * 10f64.powf(-(k as f64) / 10.0);
            if s == 0.0 {
                continue;
            }
            let p = 256;
            let sb = BigFloat::from_f64(s, p);
            let wb = BigFloat::from_f64(w, p);
            let a = sb.div(&wb, p, RM).atan(p, RM, &mut cc);
            let r = a.mul(&BigFloat::from_f64(2.0, p), p, RM).div(&sb, p, RM);
            let e = ulps(series::log_scale(s, w), to_f64(&r));
            assert!(e <= 4.0, "log_scale({s:e}, {w}) off by {e} ulps");
        }
    }
}

/// The fast paths return NaN for NaN and never panic on extreme inputs.
#[test]
fn extreme_arguments() {
    for f in [
        series::sinc,
        series::one_minus_cos_over_sq,
        series::theta_minus_sin_over_cube,
        series::one_minus_alpha_over_sq,
        series::bernoulli_quartic,
    ] {
        assert!(f(f64::NAN).is_nan());
        for x in [0.0, -0.0, 5e-324, 1e-300, 1e300, f64::INFINITY, -1.0] {
            let _ = f(x);
        }
        assert_eq!(f(-0.7), f(0.7), "even function");
    }
    assert!(series::log_scale(f64::NAN, 1.0).is_nan());
}
