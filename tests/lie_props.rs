//! Property tests of the SO(3)/SE(3) identities. Angles are drawn on
//! purpose within 1e−9 of 0 and of π, besides uniformly.

use core::f64::consts::PI;

use gic::se3::{self, Pose};
use gic::so3;
use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3, Vector6};
use proptest::prelude::*;

const EPS: f64 = f64::EPSILON;

/// θ ∈ [0, π]: uniform, within 1e−9 of 0 (uniform and log-uniform down to
/// 1e−300), within 1e−9 of π (uniform and log-uniform gap down to 1e−17).
fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => 0.0..PI,
        1 => 0.0..1e-9,
        1 => (-300.0..-9.0f64).prop_map(|e| 10f64.powf(e)),
        1 => (0.0..1e-9f64).prop_map(|d| PI - d),
        1 => (-17.0..-9.0f64).prop_map(|e| PI - 10f64.powf(e)),
        1 => Just(PI),
    ]
}

fn direction() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not too short", |(x, y, z)| x * x + y * y + z * z > 0.01)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
}

fn rotvec() -> impl Strategy<Value = Vector3<f64>> {
    (direction(), angle()).prop_map(|(n, t)| n * t)
}

fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn twist_with(psi: impl Strategy<Value = Vector3<f64>>) -> impl Strategy<Value = Vector6<f64>> {
    (vec3(10.0), psi).prop_map(|(b, p)| join(&b, &p))
}

fn join(b: &Vector3<f64>, p: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(b.x, b.y, b.z, p.x, p.y, p.z)
}

fn pose() -> impl Strategy<Value = Pose> {
    twist_with(rotvec()).prop_map(|xi| se3::exp(&xi))
}

/// `V̂` as a 4×4 matrix.
fn hat6(v: &Vector6<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&so3::hat(&Vector3::new(v[3], v[4], v[5])));
    m[(0, 3)] = v[0];
    m[(1, 3)] = v[1];
    m[(2, 3)] = v[2];
    m
}

fn vee6(m: &Matrix4<f64>) -> Vector6<f64> {
    let w = so3::vee(&m.fixed_view::<3, 3>(0, 0).into_owned());
    Vector6::new(m[(0, 3)], m[(1, 3)], m[(2, 3)], w.x, w.y, w.z)
}

/// The other logarithm `−ψ(2π − θ)/θ` of a rotation by θ ≈ π.
fn antipode(psi: &Vector3<f64>) -> Vector3<f64> {
    let t = psi.norm();
    psi * ((t - 2.0 * PI) / t)
}

/// `RᵀR − I` with each entry accumulated exactly (TwoProduct by `mul_add`,
/// TwoSum) and rounded once.
fn exact_gram_defect(m: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| {
        let mut hi = if i == j { -1.0 } else { 0.0 };
        let mut lo = 0.0f64;
        for k in 0..3 {
            let (a, b) = (m[(k, i)], m[(k, j)]);
            let p = a * b;
            let e = a.mul_add(b, -p);
            let s = hi + p;
            let bb = s - hi;
            lo += ((hi - (s - bb)) + (p - bb)) + e;
            hi = s;
        }
        hi + lo
    })
}

proptest! {
    #![proptest_config(crate::common::config(2000))]

    /// exp(log R) = R. Bound: each exp rounds by `‖ΔR‖_F ≤ 6ε` (first-order
    /// analysis of the quaternion form, `proofs-notes/property-margins.md`),
    /// log is accurate to 3.6e−16 relative (`lie_accuracy`), ≤ 5.1ε at
    /// ‖ψ‖ ≤ π, and exp is √2-Lipschitz in Frobenius: 6 + 6 + 7.2 ≤ 20ε
    /// (measured worst 8.8ε over 2·10⁵ inputs; it was 16ε, a 1.8× margin).
    #[test]
    fn exp_log_so3(psi in rotvec()) {
        let r = so3::exp(&psi);
        let back = so3::exp(&so3::log(&r));
        let e = (back.matrix() - r.matrix()).norm();
        prop_assert!(within!("lie_props::exp_log_so3:104", e, 20.0 * EPS, false), "error {e:e}");
    }

    /// exp(log g) = g on SE(3) (|p| up to ~30): error relative to 1 + |p|.
    #[test]
    fn exp_log_se3(g in pose()) {
        let back = se3::exp(&se3::log(&g));
        let e = (back.to_homogeneous() - g.to_homogeneous()).norm();
        prop_assert!(within!("lie_props::exp_log_se3:112", e, 32.0 * EPS * (1.0 + g.translation().norm()), false), "error {e:e}");
    }

    /// log(exp ψ) = ψ for ‖ψ‖ < π. Within 1e−13 of π the skew part of
    /// exp(ψ) is at rounding level and the antipodal logarithm is accepted.
    #[test]
    fn log_exp_so3(psi in rotvec().prop_filter("|ψ| < π", |p| p.norm() < PI)) {
        let back = so3::log(&so3::exp(&psi));
        let mut e = (back - psi).norm();
        if PI - psi.norm() < 1e-13 {
            e = e.min((back - antipode(&psi)).norm());
        }
        prop_assert!(within!("lie_props::log_exp_so3:124", e, 16.0 * EPS * psi.norm(), false), "error {e:e} at θ = {}", psi.norm());
        // ‖ψ‖ ≤ π up to the rounding of the norm.
        prop_assert!(within!("lie_props::log_exp_so3:126", back.norm(), PI * (1.0 + 4.0 * EPS), false));
    }

    /// log(exp ξ) = ξ on SE(3) for ‖ψ‖ < π − 1e−13.
    #[test]
    fn log_exp_se3(xi in twist_with(rotvec().prop_filter("|ψ| < π", |p| p.norm() < PI - 1e-13))) {
        let back = se3::log(&se3::exp(&xi));
        let e = (back - xi).norm();
        // b = A⁻¹(ψ) p: its error is ‖∂b/∂ψ‖·δψ ≲ ‖p‖·δψ plus rounding.
        prop_assert!(within!("lie_props::log_exp_se3:135", e, 64.0 * EPS * xi.norm(), false), "error {e:e}");
    }

    /// A(ψ) A⁻¹(ψ) = I; ‖A‖‖A⁻¹‖ ≤ π/2 + 1 on ‖ψ‖ ≤ π.
    #[test]
    fn jacobian_times_inverse(psi in rotvec()) {
        let p = so3::left_jacobian(&psi) * so3::left_jacobian_inv(&psi);
        let e = (p - Matrix3::identity()).norm();
        prop_assert!(within!("lie_props::jacobian_times_inverse:143", e, 16.0 * EPS, false), "error {e:e}");
    }

    /// The closed form equals the defining series (101 terms) for ‖ψ‖ ≤ 3.
    /// The series converges like n(‖ψ‖/2π)ⁿ‖b‖ (the Jordan part of ad_ξ),
    /// so its truncation after n = 100 is below 100·0.48¹⁰⁰·30 ≈ 3e−29; what
    /// remains is the rounding of the power sum, ≈ ε per term weighted by
    /// Σ|cₙ|‖|ad_ξ|ⁿ‖, a few ε·‖𝓑‖ for ‖ψ‖ ≤ 3.
    #[test]
    fn bernoulli_equals_series(xi in twist_with(rotvec().prop_filter("|ψ| ≤ 3", |p| p.norm() <= 3.0))) {
        let closed = se3::bernoulli(&xi);
        let series = se3::bernoulli_series(&xi, 101);
        let e = (closed - series).norm() / series.norm();
        prop_assert!(within!("lie_props::bernoulli_equals_series:156", e, 4e-15, false), "relative error {e:e}");
    }

    /// 𝓑_ξ ξ = ξ (ad_ξ ξ = 0).
    #[test]
    fn bernoulli_fixes_xi(xi in twist_with(rotvec())) {
        let b = se3::bernoulli(&xi);
        let e = (b * xi - xi).norm();
        prop_assert!(within!("lie_props::bernoulli_fixes_xi:164", e, 2.0 * EPS * b.norm() * xi.norm(), false), "error {e:e}");
    }

    /// d/dt log(g exp(tV̂)) at t = 0 equals 𝓑_ξ V, ξ = log g, by a central
    /// difference with h = 1e−5 (‖V‖ ≤ √3, ‖ψ‖ ≤ 3 so the path stays away
    /// from the cut locus at π). Its error is at most the rounding of the
    /// two logs, ≈ 4ε‖ξ‖/(2h) ≈ 4.4e−11‖ξ‖, plus the truncation
    /// (h²/6)‖f‴‖ ≈ 1.7e−11‖f‴‖, with ‖f‴‖ ≲ 50(1 + ‖ξ‖) on ‖ψ‖ ≤ 3: together
    /// below 1e−9(1 + ‖ξ‖) (measured ≲ 1e−10(1 + ‖ξ‖)). A wrong term costs
    /// far more (a sign error in ½ad_ξ costs ‖ad_ξ V‖, order 1).
    #[test]
    fn bernoulli_is_derivative_of_log(
        xi in twist_with(rotvec().prop_filter("|ψ| ≤ 3", |p| p.norm() <= 3.0)),
        v in vec3(1.0),
        w in vec3(1.0),
    ) {
        let g = se3::exp(&xi);
        let xi = se3::log(&g);
        let vv = join(&v, &w);
        let h = 1e-5;
        let f = |t: f64| se3::log(&(g * se3::exp(&(vv * t))));
        let fd = (f(h) - f(-h)) / (2.0 * h);
        let exact = se3::bernoulli(&xi) * vv;
        let e = (fd - exact).norm();
        prop_assert!(within!("lie_props::bernoulli_is_derivative_of_log:188", e, 1e-9 * (1.0 + xi.norm()), false), "error {e:e}");
    }

    /// Ad_{gh} = Ad_g Ad_h.
    #[test]
    fn adjoint_is_homomorphism(g in pose(), h in pose()) {
        let lhs = se3::adjoint(&(g * h));
        let rhs = se3::adjoint(&g) * se3::adjoint(&h);
        let e = (lhs - rhs).norm();
        prop_assert!(within!("lie_props::adjoint_is_homomorphism:197", e, 4.0 * EPS * se3::adjoint(&g).norm() * se3::adjoint(&h).norm(), false), "error {e:e}");
    }

    /// (g V̂ g⁻¹)^∨ = Ad_g V.
    #[test]
    fn adjoint_conjugates_twists(g in pose(), v in vec3(5.0), w in vec3(5.0)) {
        let vv = join(&v, &w);
        let m = g.to_homogeneous() * hat6(&vv) * g.inverse().to_homogeneous();
        let e = (vee6(&m) - se3::adjoint(&g) * vv).norm();
        prop_assert!(within!("lie_props::adjoint_conjugates_twists:206", e, 4.0 * EPS * se3::adjoint(&g).norm() * vv.norm(), false), "error {e:e}");
    }

    /// Ad_g ad_V Ad_g⁻¹ = ad_{Ad_g V}.
    #[test]
    fn adjoint_intertwines_ad(g in pose(), v in vec3(5.0), w in vec3(5.0)) {
        let vv = join(&v, &w);
        let ag = se3::adjoint(&g);
        let lhs = ag * se3::ad(&vv) * se3::adjoint(&g.inverse());
        let rhs = se3::ad(&(ag * vv));
        let e = (lhs - rhs).norm();
        prop_assert!(within!("lie_props::adjoint_intertwines_ad:217", e, 2.0 * EPS * ag.norm() * ag.norm() * vv.norm(), false), "error {e:e}");
    }

    /// exp outputs are orthogonal to 12ε: the spectral norm of RᵀR − I,
    /// with RᵀR − I formed without rounding (double-double), so the bound
    /// is on R itself, not on the test's arithmetic. 12ε is the first-order
    /// rounding bound of the quaternion form (`‖ΔR‖₂ ≤ 6ε`, defect
    /// `≤ 2‖ΔR‖₂`; `proofs-notes/property-margins.md`); measured worst 2.9ε
    /// over 2·10⁵ inputs (the 4ε claim this test held had a 1.4× margin).
    #[test]
    fn exp_is_orthogonal(psi in rotvec(), scale in prop_oneof![Just(1.0), 1.0..100.0f64]) {
        let r = so3::exp(&(psi * scale));
        let e = exact_gram_defect(r.matrix()).symmetric_eigenvalues().amax();
        prop_assert!(within!("lie_props::exp_is_orthogonal:227", e, 12.0 * EPS, false), "‖RᵀR − I‖₂ = {e:e}");
        prop_assert!(r.matrix().determinant() > 0.0);
    }

    /// ad_V V = 0 and ad is linear (a check of the block layout).
    #[test]
    fn ad_annihilates_itself(v in vec3(5.0), w in vec3(5.0)) {
        let vv = join(&v, &w);
        prop_assert!(within!("lie_props::ad_annihilates_itself:235", (se3::ad(&vv) * vv).norm(), 8.0 * EPS * vv.norm_squared(), false));
        let m: Matrix6<f64> = se3::ad(&vv);
        prop_assert_eq!(m.fixed_view::<3, 3>(3, 0).into_owned(), Matrix3::zeros());
    }
}

/// Inputs that failed earlier versions (Rodrigues with unnormalised
/// coefficients gave ‖RᵀR − I‖₂ = 4.02ε here; ‖log‖ exceeded π by an ulp).
#[test]
fn regressions() {
    let psi = Vector3::new(0.0, -2.678782493823901, 1.6412582831084086);
    let r = so3::exp(&psi);
    let e = exact_gram_defect(r.matrix()).symmetric_eigenvalues().amax();
    assert!(e <= 4.0 * EPS, "‖RᵀR − I‖₂ = {e:e}");
    let psi = Vector3::new(-2.4035740634194824, -1.7249580355798901, 1.0568613429560572);
    let back = so3::log(&so3::exp(&psi));
    assert!((back - psi).norm() <= 16.0 * EPS * psi.norm());
    assert!(back.norm() <= PI * (1.0 + 4.0 * EPS));
}
