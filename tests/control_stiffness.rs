//! The realized stiffness at the goal: `static_stiffness` against a
//! finite-difference Hessian of the potential and against the Jacobian of the
//! elastic wrench, the paper's equal gains, and gain matching.

use crate::control_common;

use control_common::*;
use gic::control::*;
use gic::se3::{self, Pose};
use nalgebra::{Matrix3, Matrix6, Vector6};
use proptest::prelude::*;

fn e(i: usize) -> Vector6<f64> {
    let mut v = Vector6::zeros();
    v[i] = 1.0;
    v
}

/// `P(g_d exp(ε̂), g_d)`.
fn energy_at(pot: &Potential, g_d: &Pose, eps: &Vector6<f64>) -> f64 {
    pot.energy(&(g_d * &se3::exp(eps)), g_d)
}

/// Central second differences of `ε ↦ P(g_d exp(ε̂))` at 0:
/// `H_ij ≈ [P(h(eᵢ+eⱼ)) − P(h(eᵢ−eⱼ)) − P(h(−eᵢ+eⱼ)) + P(−h(eᵢ+eⱼ))]/(4h²)`.
fn fd_hessian(pot: &Potential, g_d: &Pose, h: f64) -> Matrix6<f64> {
    let mut hess = Matrix6::zeros();
    for i in 0..6 {
        for j in 0..6 {
            let (a, b) = (e(i) * h, e(j) * h);
            hess[(i, j)] = (energy_at(pot, g_d, &(a + b))
                - energy_at(pot, g_d, &(a - b))
                - energy_at(pot, g_d, &(b - a))
                + energy_at(pot, g_d, &(-a - b)))
                / (4.0 * h * h);
        }
    }
    hess
}

/// Richardson's extrapolation `(4 D(h) − D(2h))/3` of a central difference
/// `D`: the `h²` truncation term cancels, leaving `O(h⁴)` and rounding.
fn richardson(d: impl Fn(f64) -> Matrix6<f64>, h: f64) -> Matrix6<f64> {
    (d(h) * 4.0 - d(2.0 * h)) / 3.0
}

/// Central first differences of `ε ↦ f_G(g_d exp(ε̂))` at 0, column by column.
fn fd_force_jacobian(pot: &Potential, g_d: &Pose, h: f64) -> Matrix6<f64> {
    let mut jac = Matrix6::zeros();
    for i in 0..6 {
        let col = (pot.force(&(g_d * &se3::exp(&(e(i) * h))), g_d)
            - pot.force(&(g_d * &se3::exp(&(e(i) * -h))), g_d))
            / (2.0 * h);
        jac.set_column(i, &col);
    }
    jac
}

fn rel(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

fn potentials(kp: Matrix3<f64>, kr: Matrix3<f64>, k_xi: Matrix6<f64>) -> [Potential; 3] {
    [
        Potential::lie_group(kp, kr),
        Potential::LieAlgebra { k_xi },
        Potential::LieAlgebraExact { k_xi },
    ]
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// `static_stiffness` equals the central-difference Hessian of
    /// `ε ↦ P(g_d exp(ε̂), g_d)`, `h = 1e−4`, random SPD gains (not multiples
    /// of `I`) and random goals; and the closed forms hold literally.
    #[test]
    fn static_stiffness_is_the_finite_difference_hessian(
        g_d in pose(2.0), kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(),
    ) {
        for pot in potentials(kp, kr, k_xi) {
            let k = pot.static_stiffness();
            let r = rel(&richardson(|h| fd_hessian(&pot, &g_d, h), 1e-4), &k);
            // The plain difference's truncation h²/3·|K| = 3.3e−9 (GIC-1's
            // (1 − cos t)·k along an axis) sat at 1.5× under its 5e−9 bound;
            // extrapolated, truncation is O(h⁴) and rounding is left:
            // |δP| ≈ 2ε·|K|·h (positions of size 2) over h², ≈ 4e−12·|K|.
            // GIC-2: P₂ is exactly quadratic here, rounding only.
            let tol = 1e-10;
            prop_assert!(within!("control_stiffness::static_stiffness_is_the_finite_difference_hessian:82", r, tol, false), "{pot:?}: relative residual {r:e}");
        }
        let k1 = Potential::lie_group(kp, kr).static_stiffness();
        prop_assert_eq!(k1, blkdiag(&kp, &(Matrix3::identity() * kr.trace() - kr)));
        prop_assert_eq!(Potential::LieAlgebra { k_xi }.static_stiffness(), k_xi);
        prop_assert_eq!(Potential::LieAlgebraExact { k_xi }.static_stiffness(), k_xi);
        // The Controller forwards to its (symmetrised) potential.
        let c = Controller::new(Potential::lie_group(kp, kr), Matrix6::identity()).unwrap();
        prop_assert_eq!(c.static_stiffness(), c.potential().static_stiffness());
    }

    /// The elastic wrench's Jacobian at the goal (central differences of
    /// `Potential::force` at `g_d exp(±h eᵢ)`) equals `K_static` for GIC-1,
    /// GIC-2 (`K_ξξ` with `ξ = ε`) and GIC-2*.
    #[test]
    fn elastic_wrench_jacobian_at_the_goal_is_the_static_stiffness(
        g_d in pose(2.0), kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(),
    ) {
        for pot in potentials(kp, kr, k_xi) {
            let k = pot.static_stiffness();
            let r = rel(&richardson(|h| fd_force_jacobian(&pot, &g_d, h), 1e-3), &k);
            // Extrapolated: truncation O(h⁴) (the plain difference's
            // truncation h²/6·|f'''| = 1.7e−11 at h = 1e−5 sat at 1.9× under
            // 5e−11); rounding ~ 2ε·|K|/h ≈ 4.4e−13·|K| at h = 1e−3.
            prop_assert!(within!("control_stiffness::elastic_wrench_jacobian_at_the_goal_is_the_static_stiffness:105", r, 5e-12, false), "{pot:?}: relative residual {r:e}");
            // On the goal the wrench is zero.
            prop_assert!(pot.force(&g_d, &g_d).amax() == 0.0);
        }
    }

    /// The remainder is third order: `P(g_d exp(sε̂)) − ½s²εᵀKε` shrinks like
    /// `s³` (GIC-1; zero to rounding for GIC-2, whose `P₂` is exactly
    /// quadratic along `g_d exp(ε̂)` for `‖δψ‖ < π`).
    #[test]
    fn remainder_is_third_order(
        g_d in pose(2.0), kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(),
        eps in vec_n::<6>(1.0),
    ) {
        let [p1, p2, p2x] = potentials(kp, kr, k_xi);
        let k1 = p1.static_stiffness();
        let scale = k1.amax() * eps.norm().powi(3);
        for s in [1e-1, 1e-2, 1e-3] {
            let d = eps * s;
            let rem = energy_at(&p1, &g_d, &d) - 0.5 * d.dot(&(k1 * d));
            prop_assert!(within!("control_stiffness::remainder_is_third_order:125", rem.abs(), 10.0 * scale * s * s * s, false), "s = {s}: {rem:e}");
        }
        for pot in [p2, p2x] {
            let q = 0.5 * eps.dot(&(k_xi * eps));
            prop_assert!(within!("control_stiffness::remainder_is_third_order:129", (energy_at(&pot, &g_d, &eps) - q).abs(), 1e-10 * q, false));
        }
    }
}

/// The paper's equal gains (`K_p = K_R = K_b = K_ψ = 100 I`): GIC-1's
/// rotational stiffness at the goal is 200, twice GIC-2's 100; translation
/// 100 for both.
#[test]
fn paper_equal_gains_make_gic1_twice_as_stiff_in_rotation() {
    let k = Matrix3::identity() * 100.0;
    let g1 = Potential::lie_group(k, k).static_stiffness();
    let g2 = Potential::lie_algebra(k, k).static_stiffness();
    let g2x = Potential::lie_algebra_exact(k, k).static_stiffness();
    assert_eq!(g1, blkdiag(&k, &(Matrix3::identity() * 200.0)));
    assert_eq!(g2, Matrix6::identity() * 100.0);
    assert_eq!(g2x, g2);
    // And by finite differences at the paper-like goal (an arbitrary pose).
    let g_d = Pose::new(
        gic::so3::exp(&nalgebra::Vector3::new(0.3, -1.2, 2.0)),
        nalgebra::Vector3::new(-0.5, 0.3, 0.5),
    );
    let h1 = fd_hessian(&Potential::lie_group(k, k), &g_d, 1e-4);
    let h2 = fd_hessian(&Potential::lie_algebra(k, k), &g_d, 1e-4);
    assert!(rel(&h1, &g1) < 1e-6 && rel(&h2, &g2) < 1e-6);
    assert!((h1[(3, 3)] / h2[(3, 3)] - 2.0).abs() < 1e-6);
}

/// A random realizable `K*`: SPD translation block, rotational block
/// `tr(K_R)I − K_R` of a random SPD `K_R`, no coupling.
fn realizable(kp: &Matrix3<f64>, kr: &Matrix3<f64>) -> Matrix6<f64> {
    blkdiag(kp, &(Matrix3::identity() * kr.trace() - kr))
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// Matched gains: `static_stiffness` of each returned potential equals
    /// `K*` to 1e−12 relative (GIC-1 on block-diagonal realizable `K*`,
    /// GIC-2/GIC-2* on any SPD `K*`), the GIC-1 gains recover the `K_R`
    /// they came from, and every matched potential passes `Controller::new`.
    #[test]
    fn matched_gains_realize_the_desired_stiffness(
        kp in spd::<3>(), kr in spd::<3>(), k_any in spd::<6>(),
    ) {
        let k_star = realizable(&kp, &kr);
        let m = match_stiffness(&k_star).unwrap();
        for pot in [m.gic1, m.gic2, m.gic2_exact] {
            let r = rel(&pot.static_stiffness(), &k_star);
            prop_assert!(within!("control_stiffness::matched_gains_realize_the_desired_stiffness:178", r, 1e-12, false), "{pot:?}: {r:e}");
            prop_assert!(Controller::new(pot, Matrix6::identity()).is_ok());
        }
        let (kp2, kr2) = match_lie_group(&k_star).unwrap();
        prop_assert!((kp2 - kp).amax() == 0.0 && (kr2 - kr).amax() <= 1e-12 * kr.amax());
        let k_xi = match_lie_algebra(&k_any).unwrap();
        prop_assert_eq!(k_xi, k_any);
        prop_assert_eq!(Potential::LieAlgebraExact { k_xi }.static_stiffness(), k_any);
        // A generic SPD 6×6 K* couples translation and rotation: GIC-1 refuses.
        let coupled = matches!(match_lie_group(&k_any), Err(StiffnessError::Coupled { .. }))
            && matches!(match_stiffness(&k_any), Err(StiffnessError::Coupled { .. }));
        prop_assert!(coupled);
    }
}

/// Each invalid or unrealizable `K*` gives the error naming why.
#[test]
fn unrealizable_stiffness_is_rejected_with_the_reason() {
    let i3 = Matrix3::identity();
    let ok = blkdiag(&(i3 * 500.0), &(i3 * 30.0));
    assert!(match_stiffness(&ok).is_ok());
    // Non-finite.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut k = ok;
        k[(2, 4)] = bad;
        assert_eq!(match_lie_algebra(&k), Err(StiffnessError::NonFinite));
        assert_eq!(match_lie_group(&k), Err(StiffnessError::NonFinite));
    }
    // Asymmetric beyond 1e−12 relative; within it, symmetrised.
    let mut k = ok;
    k[(0, 1)] = 1e-6;
    match match_stiffness(&k) {
        Err(StiffnessError::Asymmetric { asymmetry }) => assert!((asymmetry - 2e-9).abs() < 1e-15),
        other => panic!("{other:?}"),
    }
    let mut k = ok;
    k[(0, 1)] = 1e-13;
    assert!(match_lie_algebra(&k).unwrap() == match_lie_algebra(&k).unwrap().transpose());
    // Not positive definite: zero, indefinite, negative definite, semidefinite.
    let mut indef = ok;
    indef[(5, 5)] = -1.0;
    let mut semi = ok;
    semi[(1, 1)] = 0.0;
    for k in [Matrix6::zeros(), indef, -ok, semi] {
        assert_eq!(
            match_lie_algebra(&k),
            Err(StiffnessError::NotPositiveDefinite)
        );
        assert_eq!(
            match_stiffness(&k),
            Err(StiffnessError::NotPositiveDefinite)
        );
    }
    // Coupled: fine for GIC-2, refused by GIC-1, naming the coupling ratio.
    let mut coupled = ok;
    coupled[(0, 3)] = 5.0;
    coupled[(3, 0)] = 5.0;
    assert!(match_lie_algebra(&coupled).is_ok());
    assert_eq!(
        match_lie_group(&coupled),
        Err(StiffnessError::Coupled { coupling: 0.01 })
    );
    // Rotation: each eigenvalue of K*_rr must be below half its trace.
    // diag(1, 1, 3): 3 > 2.5; diag(1, 1, 2): 2 = 2 (boundary, K_R singular);
    // a rotated diag(1, 2, 4): 4 > 3.5; diag(1, 1, 1.9): realizable.
    let r = gic::so3::exp(&nalgebra::Vector3::new(0.4, -0.7, 1.1));
    let rot = |d: Matrix3<f64>| *r.matrix() * d * r.matrix().transpose();
    for (d, lmax, half) in [
        (
            Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 3.0)),
            3.0,
            2.5,
        ),
        (
            Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 2.0)),
            2.0,
            2.0,
        ),
        (
            rot(Matrix3::from_diagonal(&nalgebra::Vector3::new(
                1.0, 2.0, 4.0,
            ))),
            4.0,
            3.5,
        ),
    ] {
        let k = blkdiag(&(i3 * 500.0), &(sym3(&d) * 10.0));
        assert!(match_lie_algebra(&k).is_ok());
        match match_lie_group(&k) {
            Err(StiffnessError::RotationUnrealizable {
                largest_eigenvalue,
                half_trace,
            }) => {
                assert!(
                    (largest_eigenvalue - 10.0 * lmax).abs() < 1e-9,
                    "{largest_eigenvalue}"
                );
                assert!((half_trace - 10.0 * half).abs() < 1e-9, "{half_trace}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            match_stiffness(&k),
            Err(StiffnessError::RotationUnrealizable { .. })
        ));
    }
    let k = blkdiag(
        &i3,
        &Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 1.9)),
    );
    let (_, kr) = match_lie_group(&k).unwrap();
    let want = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.95, 0.95, 0.05));
    assert!((kr - want).amax() <= 1e-15, "{kr}");
    // Isotropic rotational stiffness k needs K_R = k/2 · I.
    let (_, kr) = match_lie_group(&ok).unwrap();
    assert_eq!(kr, i3 * 15.0);
    // Display names the reason.
    let msg = match_lie_group(&coupled).unwrap_err().to_string();
    assert!(msg.contains("couples translation and rotation"), "{msg}");
    let msg = StiffnessError::RotationUnrealizable {
        largest_eigenvalue: 3.0,
        half_trace: 2.5,
    }
    .to_string();
    assert!(msg.contains("half its trace"), "{msg}");
}

fn sym3(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// A special entry: huge, tiny, zero or non-finite.
fn special() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1e-300),
        Just(1e300),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

proptest! {
    #![proptest_config(crate::common::config(3000))]

    /// Gain matching is total: on arbitrary matrices (symmetrised or not,
    /// made SPD by `AAᵀ + cI` or not) it never panics; every `Ok` realizes
    /// `K*` to 1e−12 relative and passes `Controller::new`; every error is
    /// the one its checks name.
    #[test]
    fn gain_matching_is_total(
        x in prop::collection::vec(-2.0..2.0f64, 36), make_spd in any::<bool>(),
        block in any::<bool>(), c in 0.0..3.0f64,
        scale in prop_oneof![Just(1.0), Just(1e-150), Just(1e150)],
        poke in prop::option::weighted(0.2, (0..6usize, 0..6usize, special())),
    ) {
        let a = Matrix6::from_column_slice(&x);
        let mut k = if make_spd { a * a.transpose() + Matrix6::identity() * c } else { a };
        if block {
            k.fixed_view_mut::<3, 3>(0, 3).fill(0.0);
            k.fixed_view_mut::<3, 3>(3, 0).fill(0.0);
        }
        k *= scale;
        if let Some((i, j, v)) = poke {
            k[(i, j)] = v;
        }
        let finite = k.iter().all(|v| v.is_finite());
        match match_lie_algebra(&k) {
            Ok(k_xi) => {
                prop_assert!(finite);
                let pot = Potential::LieAlgebra { k_xi };
                prop_assert!(within!("control_stiffness::gain_matching_is_total:352", rel(&pot.static_stiffness(), &k), 1e-12, false));
                prop_assert!(Controller::new(pot, Matrix6::identity()).is_ok());
            }
            Err(StiffnessError::NonFinite) => prop_assert!(!finite),
            Err(StiffnessError::Asymmetric { asymmetry }) => prop_assert!(finite && asymmetry > 1e-12),
            Err(StiffnessError::NotPositiveDefinite) => prop_assert!(finite),
            Err(other) => prop_assert!(false, "GIC-2 matching returned {:?}", other),
        }
        match match_stiffness(&k) {
            Ok(m) => {
                for pot in [m.gic1, m.gic2, m.gic2_exact] {
                    prop_assert!(within!("control_stiffness::gain_matching_is_total:363", rel(&pot.static_stiffness(), &k), 1e-12, false));
                    prop_assert!(Controller::new(pot, Matrix6::identity()).is_ok());
                }
            }
            Err(e) => {
                let gic2 = match_lie_algebra(&k);
                if gic2.is_ok() {
                    let gic1_only = matches!(
                        e,
                        StiffnessError::Coupled { .. } | StiffnessError::RotationUnrealizable { .. }
                    );
                    prop_assert!(gic1_only, "{:?}", e);
                } else {
                    prop_assert_eq!(Err(e), gic2.map(|_| ()));
                }
            }
        }
    }
}
