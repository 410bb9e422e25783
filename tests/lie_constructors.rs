//! Checked constructors, the projection to the nearest rotation, and `log`
//! at exactly π.

use core::f64::consts::PI;

use gic::lie::GeometryError;
use gic::se3::{self, Pose};
use gic::so3;
use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3};
use proptest::prelude::*;

const EPS: f64 = f64::EPSILON;

fn rotvec() -> impl Strategy<Value = Vector3<f64>> {
    (-PI..PI, -PI..PI, -PI..PI).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn mat(r: f64) -> impl Strategy<Value = Matrix3<f64>> {
    proptest::array::uniform9(-r..r).prop_map(|a| Matrix3::from_row_slice(&a))
}

fn homogeneous(r: &Matrix3<f64>, p: &Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(p);
    m
}

/// Orthogonality defect and determinant of a result.
fn is_rotation(r: &Rotation3<f64>, tol: f64) -> bool {
    let m = r.matrix();
    (m.transpose() * m - Matrix3::identity()).norm() <= tol && m.determinant() > 0.0
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// Rotations, also perturbed by up to 1e−9 per entry (a data-file level
    /// defect), are accepted and stored unchanged.
    #[test]
    fn accepts_rotations(psi in rotvec(), noise in mat(1e-9)) {
        let r = *so3::exp(&psi).matrix();
        prop_assert_eq!(so3::rotation_from_matrix(&r).map(|x| *x.matrix()), Ok(r));
        let noisy = r + noise;
        prop_assert_eq!(so3::rotation_from_matrix(&noisy).map(|x| *x.matrix()), Ok(noisy));
    }

    /// The documented tolerance (‖MᵀM − I‖_F ≤ 1e−6) accepts rotations
    /// stored in f32 or printed with 8 significant digits, and sits between
    /// the uniform scalings 1 + 2e−7 (deviation 6.9e−7, accepted) and
    /// 1 + 1e−6 (deviation 3.5e−6, rejected).
    #[test]
    fn tolerance_accepts_f32_and_printed_rotations(psi in rotvec()) {
        let r = *so3::exp(&psi).matrix();
        let f32_stored = r.map(|x| x as f32 as f64);
        prop_assert!(so3::rotation_from_matrix(&f32_stored).is_ok());
        let printed = r.map(|x| format!("{x:.7e}").parse::<f64>().unwrap());
        prop_assert!(so3::rotation_from_matrix(&printed).is_ok());
        prop_assert!(so3::rotation_from_matrix(&(r * (1.0 + 2e-7))).is_ok());
        let rejected = matches!(
            so3::rotation_from_matrix(&(r * (1.0 + 1e-6))),
            Err(GeometryError::NotOrthogonal { .. })
        );
        prop_assert!(rejected);
    }

    /// A NaN or ±∞ in any entry is rejected as non-finite.
    #[test]
    fn rejects_non_finite(psi in rotvec(), i in 0usize..9, which in 0usize..3) {
        let mut r = *so3::exp(&psi).matrix();
        r[i] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][which];
        prop_assert_eq!(so3::rotation_from_matrix(&r), Err(GeometryError::NonFinite));
        prop_assert_eq!(so3::project_to_rotation(&r), Err(GeometryError::NonFinite));
    }

    /// Scaled or sheared rotations (defect ≥ 1e−5) are rejected as
    /// non-orthogonal, with the measured deviation.
    #[test]
    fn rejects_non_orthogonal(psi in rotvec(), s in 1e-5..1.0f64, shear in any::<bool>()) {
        let r = *so3::exp(&psi).matrix();
        let m = if shear {
            let mut k = Matrix3::identity();
            k[(0, 1)] = s;
            r * k
        } else {
            r * (1.0 + s)
        };
        match so3::rotation_from_matrix(&m) {
            Err(GeometryError::NotOrthogonal { deviation }) => {
                prop_assert!(deviation > so3::ORTHOGONALITY_TOLERANCE);
            }
            other => prop_assert!(false, "expected NotOrthogonal, got {:?}", other),
        }
    }

    /// Reflections (det −1) are rejected.
    #[test]
    fn rejects_reflections(psi in rotvec(), axis in 0usize..4) {
        let r = *so3::exp(&psi).matrix();
        let m = if axis == 3 { -r } else {
            let mut d = Matrix3::identity();
            d[(axis, axis)] = -1.0;
            r * d
        };
        match so3::rotation_from_matrix(&m) {
            Err(GeometryError::Reflection { det }) => prop_assert!(within!("lie_constructors::rejects_reflections:106", (det + 1.0).abs(), 1e-12, true)),
            other => prop_assert!(false, "expected Reflection, got {:?}", other),
        }
    }

    /// Poses: valid homogeneous matrices accepted; a perturbed last row,
    /// a transposed matrix, NaN, and a bad rotation block rejected.
    #[test]
    fn pose_from_homogeneous(psi in rotvec(), p in proptest::array::uniform3(-10.0..10.0f64),
                             j in 0usize..4, d in prop_oneof![Just(1e-12), Just(-1.0), 1e-9..1.0f64]) {
        let p = Vector3::from(p);
        let r = *so3::exp(&psi).matrix();
        let m = homogeneous(&r, &p);
        let g = Pose::from_homogeneous(&m).unwrap();
        prop_assert_eq!(g.to_homogeneous(), m);
        let mut bad = m;
        bad[(3, j)] += d;
        prop_assert_eq!(Pose::from_homogeneous(&bad), Err(GeometryError::BadLastRow));
        if p.norm() > 0.0 {
            prop_assert_eq!(Pose::from_homogeneous(&m.transpose()), Err(GeometryError::BadLastRow));
        }
        let mut nan = m;
        nan[(j % 3, 3)] = f64::NAN;
        prop_assert_eq!(Pose::from_homogeneous(&nan), Err(GeometryError::NonFinite));
        let scaled = homogeneous(&(r * 1.01), &p);
        let is_not_orthogonal = matches!(Pose::from_homogeneous(&scaled), Err(GeometryError::NotOrthogonal { .. }));
        prop_assert!(is_not_orthogonal);
        let reflected = homogeneous(&(-r), &p);
        let is_reflection = matches!(Pose::from_homogeneous(&reflected), Err(GeometryError::Reflection { .. }));
        prop_assert!(is_reflection);
    }

    /// The polar factor of R·P (P symmetric positive definite, condition
    /// ≤ 100) is R: the projection recovers the rotation to ~κ(P)·ε.
    #[test]
    fn projection_recovers_polar_factor(psi in rotvec(), q in rotvec(),
                                        s in proptest::array::uniform3(0.1..10.0f64)) {
        let r = so3::exp(&psi);
        let u = *so3::exp(&q).matrix();
        let p = u * Matrix3::from_diagonal(&Vector3::from(s)) * u.transpose();
        let got = so3::project_to_rotation(&(r.matrix() * p)).unwrap();
        prop_assert!(is_rotation(&got, 16.0 * EPS));
        let e = (got.matrix() - r.matrix()).norm();
        prop_assert!(within!("lie_constructors::projection_recovers_polar_factor:149", e, 400.0 * 100.0 * EPS, false), "error {e:e}");
    }

    /// For det < 0 the sign fix gives the nearest rotation:
    /// M = R·U diag(σ₁, σ₂, −σ₃)Uᵀ with σ₃ smallest has the SVD
    /// (R U diag(1, 1, −1))·diag(σ)·Uᵀ, and flipping the σ₃ direction back
    /// gives R.
    #[test]
    fn projection_fixes_reflections(psi in rotvec(), q in rotvec(),
                                    s1 in 2.0..10.0f64, s2 in 2.0..10.0f64, s3 in 0.1..1.0f64) {
        let r = so3::exp(&psi);
        let u = *so3::exp(&q).matrix();
        let m = r.matrix() * u * Matrix3::from_diagonal(&Vector3::new(s1, s2, -s3)) * u.transpose();
        let got = so3::project_to_rotation(&m).unwrap();
        prop_assert!(is_rotation(&got, 16.0 * EPS));
        let e = (got.matrix() - r.matrix()).norm();
        prop_assert!(within!("lie_constructors::projection_fixes_reflections:165", e, 1e-12, false), "error {e:e}");
    }

    /// The projection is no farther from M than nearby rotations are.
    #[test]
    fn projection_is_nearest(m in mat(2.0), d in rotvec()) {
        if let Ok(r) = so3::project_to_rotation(&m) {
            prop_assert!(is_rotation(&r, 16.0 * EPS));
            let best = (m - r.matrix()).norm();
            let other = r * so3::exp(&(d * 0.01));
            prop_assert!(within!("lie_constructors::projection_is_nearest:175", best, (m - other.matrix()).norm() + 1e-12, false));
        }
    }
}

/// The input of issue 26 (a CI failure): the SVD's `U Vᵀ` had
/// `‖RᵀR − I‖_F = 16.1ε`, over the claim; re-orthonormalised through its
/// quaternion it is within 4ε.
#[test]
fn projection_of_the_issue_26_input_is_orthogonal() {
    let psi = Vector3::new(
        -2.5504499847274302,
        -1.7134193345137805,
        -1.2393526001334598,
    );
    let q = Vector3::new(-1.5897042679040276, 2.130500061787134, -2.8334057659256957);
    let s = Vector3::new(6.87684591344002, 9.860964777092587, 5.353401541415815);
    let r = so3::exp(&psi);
    let u = *so3::exp(&q).matrix();
    let p = u * Matrix3::from_diagonal(&s) * u.transpose();
    let got = so3::project_to_rotation(&(r.matrix() * p)).unwrap();
    let m = got.matrix();
    let defect = (m.transpose() * m - Matrix3::identity()).norm();
    assert!(defect <= 4.0 * EPS, "defect {:.2} ε", defect / EPS);
    assert!((m - r.matrix()).norm() <= 400.0 * 100.0 * EPS);
}

#[test]
fn projection_rejects_rank_deficient() {
    assert_eq!(
        so3::project_to_rotation(&Matrix3::zeros()),
        Err(GeometryError::RankDeficient)
    );
    let u = Vector3::new(1.0, 2.0, 3.0);
    let v = Vector3::new(-1.0, 0.5, 2.0);
    assert_eq!(
        so3::project_to_rotation(&(u * v.transpose())),
        Err(GeometryError::RankDeficient)
    );
    // Rank 2 has a unique nearest rotation and is accepted.
    let rank2 = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 0.0));
    let r = so3::project_to_rotation(&rank2).unwrap();
    assert!((r.matrix() - Matrix3::identity()).norm() < 1e-15);
}

/// Rotations by exactly π (symmetric f64 matrices, so w = 0): log has norm
/// π to an ulp and lies on the axis (either sign).
#[test]
fn log_at_exactly_pi() {
    let mut cases: Vec<(Matrix3<f64>, Vector3<f64>)> = vec![
        (
            Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
            Vector3::x(),
        ),
        (
            Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0)),
            Vector3::y(),
        ),
        (
            Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0)),
            Vector3::z(),
        ),
        (
            Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0),
            Vector3::new(1.0, 1.0, 0.0).normalize(),
        ),
    ];
    for n in [
        Vector3::new(1.0, 1.0, 1.0),
        Vector3::new(0.36, 0.48, 0.8),
        Vector3::new(-2.0, 0.5, 1.0),
    ] {
        let n = n.normalize();
        cases.push((n * n.transpose() * 2.0 - Matrix3::identity(), n));
    }
    for (m, n) in cases {
        let r = so3::rotation_from_matrix(&m).unwrap();
        let psi = so3::log(&r);
        assert!(
            (psi.norm() - PI).abs() <= 2.0 * PI * EPS,
            "‖ψ‖ = {}",
            psi.norm()
        );
        assert!(
            (psi.normalize().dot(&n).abs() - 1.0).abs() <= 4.0 * EPS,
            "axis {psi:?} vs {n:?}"
        );
        // Both signs exponentiate back to the same matrix.
        assert!((so3::exp(&psi).matrix() - m).norm() <= 8.0 * EPS);
        let g = Pose::new(r, Vector3::new(1.0, -2.0, 0.5));
        let back = se3::exp(&se3::log(&g));
        assert!((back.to_homogeneous() - g.to_homogeneous()).norm() <= 32.0 * EPS);
    }
}

/// Errors display a message (and are std errors).
#[test]
fn errors_display() {
    let e: Box<dyn std::error::Error> = Box::new(GeometryError::NotOrthogonal { deviation: 0.5 });
    assert!(e.to_string().contains("not orthogonal"));
    for e in [
        GeometryError::NonFinite,
        GeometryError::Reflection { det: -1.0 },
        GeometryError::BadLastRow,
        GeometryError::RankDeficient,
    ] {
        assert!(!e.to_string().is_empty());
    }
}

/// No panic on hostile inputs to the fast paths; NaN in → NaN out.
#[test]
fn fast_paths_never_panic() {
    let bad = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e-310, 0.0];
    for &a in &bad {
        let v = Vector3::new(a, 0.5, -0.25);
        let _ = so3::exp(&v);
        let _ = so3::left_jacobian(&v);
        let _ = so3::left_jacobian_inv(&v);
        let xi = nalgebra::Vector6::new(a, 1.0, 2.0, a, 0.5, 0.1);
        let _ = se3::exp(&xi);
        let _ = se3::bernoulli(&xi);
        let _ = se3::bernoulli_series(&xi, usize::MAX);
        let m = Matrix3::from_element(a);
        let _ = so3::log(&Rotation3::from_matrix_unchecked(m));
        let _ = so3::rotation_from_matrix(&m);
        let _ = so3::project_to_rotation(&m);
        let _ = Pose::from_homogeneous(&Matrix4::from_element(a));
    }
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(so3::exp(&nan).matrix().iter().all(|x| x.is_nan()));
    assert!(
        so3::log(&Rotation3::from_matrix_unchecked(Matrix3::from_element(
            f64::NAN
        )))
        .iter()
        .all(|x| x.is_nan())
    );
    assert!(
        se3::bernoulli(&nalgebra::Vector6::new(0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0))
            .iter()
            .any(|x| x.is_nan())
    );
}
