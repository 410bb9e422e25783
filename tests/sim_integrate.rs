//! Integrators against ODEs with known solutions.

use gic::sim::integrate::{dopri5, rk4, Dopri5Options};
use gic::sim::SimError;
use nalgebra::{SVector, Vector2, Vector4};

type R<const N: usize> = Result<SVector<f64, N>, SimError>;

/// y' = −y t², y(0)=1  ⇒  y = exp(−t³/3); also y₂' = cos t·y₂ ⇒ y₂ = exp(sin t).
fn scalar_pair(t: f64, y: &Vector2<f64>) -> R<2> {
    Ok(Vector2::new(-y[0] * t * t, t.cos() * y[1]))
}

fn scalar_pair_exact(t: f64) -> Vector2<f64> {
    Vector2::new((-t * t * t / 3.0).exp(), t.sin().exp())
}

/// Kepler problem, GM = 1, state (x, y, vx, vy).
fn kepler(_t: f64, s: &Vector4<f64>) -> R<4> {
    let r3 = (s[0] * s[0] + s[1] * s[1]).powf(1.5);
    Ok(Vector4::new(s[2], s[3], -s[0] / r3, -s[1] / r3))
}

/// Start at perihelion of an orbit with semi-major axis 1 and eccentricity e:
/// the period is 2π, after which the state returns exactly.
fn kepler_start(e: f64) -> Vector4<f64> {
    Vector4::new(1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt())
}

#[test]
fn rk4_error_ratio_is_sixteen_when_halving_h() {
    let mut f = scalar_pair;
    let y0 = Vector2::new(1.0, 1.0);
    let exact = scalar_pair_exact(2.0);
    let mut prev: Option<Vector2<f64>> = None;
    for steps in [50usize, 100, 200] {
        let y = rk4(&mut f, 0.0, 2.0, &y0, steps).unwrap();
        let err = (y - exact).abs();
        if let Some(p) = prev {
            for i in 0..2 {
                let ratio = p[i] / err[i];
                assert!(
                    (14.5..17.5).contains(&ratio),
                    "component {i}, {steps} steps: ratio {ratio}"
                );
            }
        }
        prev = Some(err);
    }
}

#[test]
fn rk4_order_on_kepler() {
    let mut f = kepler;
    let y0 = kepler_start(0.3);
    let period = 2.0 * std::f64::consts::PI;
    let e1 = (rk4(&mut f, 0.0, period, &y0, 400).unwrap() - y0).norm();
    let e2 = (rk4(&mut f, 0.0, period, &y0, 800).unwrap() - y0).norm();
    let ratio = e1 / e2;
    assert!((14.0..18.0).contains(&ratio), "ratio {ratio}");
}

#[test]
fn dopri5_meets_tolerance_on_harmonic_oscillator() {
    // x'' = −ω² x over 10 periods; exact x = cos ωt.
    let w = 3.0;
    let mut f = |_t: f64, y: &Vector2<f64>| -> R<2> { Ok(Vector2::new(y[1], -w * w * y[0])) };
    let t1 = 10.0 * 2.0 * std::f64::consts::PI / w;
    for tol in [1e-6, 1e-9, 1e-12] {
        let (y, st) = dopri5(
            &mut f,
            0.0,
            t1,
            &Vector2::new(1.0, 0.0),
            &Dopri5Options::new(tol, tol),
            None,
        )
        .unwrap();
        let err = (y - Vector2::new((w * t1).cos(), -w * (w * t1).sin())).norm();
        // Global error after many steps: a modest multiple of the local tolerance.
        assert!(err < 50.0 * tol, "tol {tol}: error {err}, {st:?}");
        // FSAL: 6 new stages per attempt, + first evaluation + the hinit probe.
        assert_eq!(st.evaluations, 6 * (st.accepted + st.rejected) + 2);
    }
}

#[test]
fn dopri5_on_eccentric_kepler_orbit_converges_with_tolerance() {
    let y0 = kepler_start(0.6);
    let period = 2.0 * std::f64::consts::PI;
    let mut errs = Vec::new();
    for tol in [1e-6, 1e-9, 1e-12] {
        let mut f = kepler;
        let (y, _) = dopri5(
            &mut f,
            0.0,
            period,
            &y0,
            &Dopri5Options::new(tol, tol),
            None,
        )
        .unwrap();
        let err = (y - y0).norm();
        // Measured ≈ 440·tol, 330·tol, 190·tol: the eccentric orbit's phase
        // error grows over the period; bound it well below 10⁴·tol.
        assert!(err < 1000.0 * tol, "tol {tol}: error {err}");
        errs.push(err);
    }
    // Tolerance proportionality: each 1000× tighter tolerance gains > 100×.
    assert!(
        errs[0] / errs[1] > 100.0 && errs[1] / errs[2] > 100.0,
        "{errs:?}"
    );
}

#[test]
fn dopri5_lands_exactly_on_end_and_reuses_step_hint() {
    let mut f = scalar_pair;
    let o = Dopri5Options::new(1e-10, 1e-12);
    let (y_a, st_a) = dopri5(&mut f, 0.0, 1.0, &Vector2::new(1.0, 1.0), &o, None).unwrap();
    let (y_b, st_b) = dopri5(&mut f, 1.0, 2.0, &y_a, &o, Some(st_a.next_h)).unwrap();
    assert!(st_b.next_h > 0.0);
    // With the hint, no hinit probe evaluation.
    assert_eq!(st_b.evaluations, 6 * (st_b.accepted + st_b.rejected) + 1);
    let err = (y_b - scalar_pair_exact(2.0)).abs().max();
    assert!(err < 1e-9, "{err}");
}

#[test]
fn dopri5_reports_blow_up_instead_of_looping() {
    // y' = y², y(0) = 1 blows up at t = 1.
    let mut f = |_t: f64, y: &SVector<f64, 1>| -> R<1> { Ok(SVector::<f64, 1>::new(y[0] * y[0])) };
    let r = dopri5(
        &mut f,
        0.0,
        2.0,
        &SVector::<f64, 1>::new(1.0),
        &Dopri5Options::new(1e-8, 1e-8),
        None,
    );
    match r {
        Err(SimError::StepSizeTooSmall { t, .. }) | Err(SimError::MaxStepsExceeded { t, .. }) => {
            assert!(t > 0.99 && t < 1.0 + 1e-6, "stopped at {t}")
        }
        other => panic!("expected a step error, got {other:?}"),
    }
}

#[test]
fn dopri5_step_budget_and_bad_options_are_typed_errors() {
    let mut f = kepler;
    let mut o = Dopri5Options::new(1e-12, 1e-12);
    o.max_steps = 5;
    let r = dopri5(&mut f, 0.0, 10.0, &kepler_start(0.5), &o, None);
    assert!(
        matches!(r, Err(SimError::MaxStepsExceeded { steps: 5, .. })),
        "{r:?}"
    );
    for bad in [
        Dopri5Options::new(0.0, 1e-9),
        Dopri5Options::new(1e-9, -1.0),
        Dopri5Options::new(f64::NAN, 1e-9),
    ] {
        let r = dopri5(&mut f, 0.0, 1.0, &kepler_start(0.5), &bad, None);
        assert!(matches!(r, Err(SimError::InvalidConfig(_))), "{r:?}");
    }
    let r = dopri5(
        &mut f,
        1.0,
        1.0,
        &kepler_start(0.5),
        &Dopri5Options::new(1e-6, 1e-6),
        None,
    );
    assert!(matches!(r, Err(SimError::InvalidConfig(_))));
    assert!(matches!(
        rk4(&mut f, 0.0, 1.0, &kepler_start(0.5), 0),
        Err(SimError::InvalidConfig(_))
    ));
}

#[test]
fn nan_right_hand_side_is_an_error_not_a_nan_state() {
    let mut f = |_t: f64, _y: &Vector2<f64>| -> R<2> { Ok(Vector2::new(f64::NAN, 0.0)) };
    assert!(matches!(
        rk4(&mut f, 0.0, 1.0, &Vector2::zeros(), 4),
        Err(SimError::NonFinite { .. })
    ));
    let r = dopri5(
        &mut f,
        0.0,
        1.0,
        &Vector2::zeros(),
        &Dopri5Options::new(1e-6, 1e-6),
        Some(0.1),
    );
    assert!(matches!(r, Err(SimError::StepSizeTooSmall { .. })), "{r:?}");
}

#[test]
fn right_hand_side_errors_propagate() {
    let mut calls = 0;
    let mut f = |t: f64, y: &Vector2<f64>| -> R<2> {
        calls += 1;
        if t > 0.5 {
            Err(SimError::InvalidConfig("stop"))
        } else {
            Ok(*y)
        }
    };
    let r = dopri5(
        &mut f,
        0.0,
        1.0,
        &Vector2::new(1.0, 1.0),
        &Dopri5Options::new(1e-6, 1e-6),
        None,
    );
    assert_eq!(r, Err(SimError::InvalidConfig("stop")));
}
