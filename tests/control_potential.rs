//! Error functions, potentials, elastic forces and the velocity error:
//! literal definitions, left-invariance, `Ṗ = f_Gᵀ e_V` by central
//! differences, the SO(2) example, and `V̇*_d` against finite differences.

use crate::control_common;

use control_common::*;
use gic::control::*;
use gic::se3::{self, Pose};
use gic::so3;
use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3, Vector6};
use proptest::prelude::*;

fn rd(g: &Pose) -> Matrix3<f64> {
    *g.rotation().matrix()
}

/// `|a − b| ≤ tol·(1 + |scale|)`.
fn close(a: f64, b: f64, tol: f64, scale: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + scale.abs())
}

fn close6(a: &Vector6<f64>, b: &Vector6<f64>, tol: f64, scale: f64) -> bool {
    (a - b).amax() <= tol * (1.0 + scale.abs())
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// Each function against its paper definition written out literally.
    #[test]
    fn error_functions_and_forces_match_literal_definitions(
        g in pose(2.0), g_d in pose(2.0),
        kp in spd::<3>(), kr in spd::<3>(), kb in spd::<3>(), kpsi in spd::<3>(),
    ) {
        let (r, p, r_d, p_d) = (rd(&g), *g.translation(), rd(&g_d), *g_d.translation());
        let dp = p - p_d;
        // Ψ_SO(3) = tr(I − R_dᵀR); Ψ₁ = ½‖I − g_d⁻¹g‖²_F from 4×4 matrices.
        let psi = (Matrix3::identity() - r_d.transpose() * r).trace();
        prop_assert!(close(psi_so3(g.rotation(), g_d.rotation()), psi, 1e-13, 6.0));
        let x = Matrix4::identity() - g_d.to_homogeneous().try_inverse().unwrap() * g.to_homogeneous();
        prop_assert!(close(psi_1(&g, &g_d), 0.5 * x.norm_squared(), 1e-12, psi_1(&g, &g_d)));
        prop_assert!(close(psi_1(&g, &g_d), psi + 0.5 * dp.norm_squared(), 1e-12, psi_1(&g, &g_d)));
        // Ψ₂ = ½‖ψ‖² + ½‖b‖², b = A⁻¹(ψ) R_dᵀ(p − p_d), ψ = log(R_dᵀR).
        let w = so3::log(&(g_d.rotation().inverse() * g.rotation()));
        let b = so3::left_jacobian_inv(&w) * r_d.transpose() * dp;
        let xi = join(&b, &w);
        prop_assert!(close(psi_2(&g, &g_d), 0.5 * (w.norm_squared() + b.norm_squared()), 1e-10, psi_2(&g, &g_d)));
        // P₁ = tr(K_R(I − R_dᵀR)) + ½(p − p_d)ᵀ R_d K_p R_dᵀ (p − p_d).
        let p1 = (kr * (Matrix3::identity() - r_d.transpose() * r)).trace()
            + 0.5 * dp.dot(&(r_d * kp * r_d.transpose() * dp));
        prop_assert!(close(p_1(&g, &g_d, &kp, &kr), p1, 1e-12, p1));
        // P₂ with blkdiag gains = the separated form (paper eq. potential_lie_algebra_separated).
        let k_xi = blkdiag(&kb, &kpsi);
        let p2 = 0.5 * w.dot(&(kpsi * w)) + 0.5 * b.dot(&(kb * b));
        prop_assert!(close(p_2(&g, &g_d, &k_xi), p2, 1e-10, p2));
        // f_G1 literally.
        let f_p = r.transpose() * r_d * kp * r_d.transpose() * dp;
        let m = kr * r_d.transpose() * r - r.transpose() * r_d * kr;
        let f_r = Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
        let f1 = f_g1(&g, &g_d, &kp, &kr);
        prop_assert!(close6(&f1, &join(&f_p, &f_r), 1e-12, f1.amax()));
        // f_G2 = [K_b A⁻¹(ψ) R_dᵀ(p − p_d); K_ψ log(R_dᵀR)] (paper, §V).
        let f2 = f_g2(&g, &g_d, &k_xi);
        prop_assert!(close6(&f2, &join(&(kb * b), &(kpsi * w)), 1e-10, f2.amax()));
        // f_G2* = 𝓑ᵀKξ with 𝓑 from its defining series (independent of the
        // closed form), where the series converges fast.
        if w.norm() < 2.0 {
            let fx = se3::bernoulli_series(&xi, 80).transpose() * k_xi * xi;
            let f2x = f_g2_exact(&g, &g_d, &k_xi);
            prop_assert!(close6(&f2x, &fx, 1e-9, fx.amax()));
        }
        // The enum dispatches to the same functions.
        prop_assert_eq!(Potential::lie_group(kp, kr).force(&g, &g_d), f1);
        prop_assert_eq!(Potential::lie_algebra(kb, kpsi).force(&g, &g_d), f2);
        prop_assert_eq!(Potential::lie_algebra(kb, kpsi).energy(&g, &g_d), p_2(&g, &g_d, &k_xi));
    }

    /// `P_i(g_l g, g_l g_d) = P_i(g, g_d)`, and `f_Gi`, `e_V`, `V*_d`, `V̇*_d`
    /// unchanged; gains are random SPD (not multiples of I).
    #[test]
    fn left_invariance(
        g_l in pose(3.0), g in pose(1.0), g_d in pose(1.0),
        v in vec_n::<6>(2.0), v_d in vec_n::<6>(2.0), a_d in vec_n::<6>(2.0),
        kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(),
    ) {
        let (lg, lgd) = (g_l * g, g_l * g_d);
        let tol = 1e-11;
        let p1 = p_1(&g, &g_d, &kp, &kr);
        prop_assert!(close(p_1(&lg, &lgd, &kp, &kr), p1, tol, p1));
        let p2 = p_2(&g, &g_d, &k_xi);
        prop_assert!(close(p_2(&lg, &lgd, &k_xi), p2, tol, p2));
        for (a, b) in [
            (psi_so3(lg.rotation(), lgd.rotation()), psi_so3(g.rotation(), g_d.rotation())),
            (psi_1(&lg, &lgd), psi_1(&g, &g_d)),
            (psi_2(&lg, &lgd), psi_2(&g, &g_d)),
        ] {
            prop_assert!(close(a, b, tol, b));
        }
        for (a, b) in [
            (f_g1(&lg, &lgd, &kp, &kr), f_g1(&g, &g_d, &kp, &kr)),
            (f_g2(&lg, &lgd, &k_xi), f_g2(&g, &g_d, &k_xi)),
            (f_g2_exact(&lg, &lgd, &k_xi), f_g2_exact(&g, &g_d, &k_xi)),
            (velocity_error(&lg, &v, &lgd, &v_d), velocity_error(&g, &v, &g_d, &v_d)),
            (desired_velocity_star(&lg, &lgd, &v_d), desired_velocity_star(&g, &g_d, &v_d)),
            (
                desired_acceleration_star(&lg, &v, &lgd, &v_d, &a_d),
                desired_acceleration_star(&g, &v, &g_d, &v_d, &a_d),
            ),
        ] {
            prop_assert!(close6(&a, &b, tol, b.amax()), "{a} vs {b}");
        }
    }

    /// `Ṗ₁ = f_G1ᵀ e_V` and `Ṗ₂ = f_G2*ᵀ e_V` by central differences along
    /// `g_de exp(t ê_V)`; for the published `f_G2` the mismatch
    /// `Ṗ₂ − f_G2ᵀ e_V` equals `ξᵀK_ξ(𝓑_ξ − I)e_V`.
    #[test]
    fn potential_rates_along_g_de_exp_t_e_v(
        g_d in pose(1.0), xi in twist(1.0, 3.0), e in vec_n::<6>(1.0),
        kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(),
    ) {
        let g = flow(&g_d, &xi, 1.0);
        let h = 1e-5;
        let (gp, gm) = (flow(&g, &e, h), flow(&g, &e, -h));
        let tol = 1e-7;

        let d1 = (p_1(&gp, &g_d, &kp, &kr) - p_1(&gm, &g_d, &kp, &kr)) / (2.0 * h);
        let f1 = f_g1(&g, &g_d, &kp, &kr);
        prop_assert!(close(d1, f1.dot(&e), tol, f1.norm() * e.norm()), "Ṗ₁ {d1} vs {}", f1.dot(&e));

        let d2 = (p_2(&gp, &g_d, &k_xi) - p_2(&gm, &g_d, &k_xi)) / (2.0 * h);
        let f2x = f_g2_exact(&g, &g_d, &k_xi);
        let scale = f2x.norm() * e.norm();
        prop_assert!(close(d2, f2x.dot(&e), tol, scale), "Ṗ₂ {d2} vs {}", f2x.dot(&e));

        let f2 = f_g2(&g, &g_d, &k_xi);
        let xi_de = se3::log(&(g_d.inverse() * g));
        let predicted = xi_de.dot(&(k_xi * (se3::bernoulli(&xi_de) - Matrix6::identity()) * e));
        let measured = d2 - f2.dot(&e);
        prop_assert!(close(measured, predicted, tol, scale), "mismatch {measured} vs {predicted}");
        // The controller API reports the exact rate for either P₂ force.
        let pot = Potential::LieAlgebra { k_xi };
        prop_assert!(close(pot.rate(&g, &g_d, &e), d2, tol, scale));
    }

    /// `ġ_de = g_de ê_V` with `e_V = V − Ad_{g_ed} V_d` (paper eq.
    /// velocity_error), by central differences of `g_de(t)`.
    #[test]
    fn velocity_error_is_body_twist_of_g_de(
        g in pose(1.0), g_d in pose(1.0), v in vec_n::<6>(1.0), v_d in vec_n::<6>(1.0),
    ) {
        let h = 1e-5;
        let g_de = |t: f64| flow(&g_d, &v_d, t).inverse() * flow(&g, &v, t);
        let base = g_de(0.0).inverse();
        let fd = (se3::log(&(base * g_de(h))) - se3::log(&(base * g_de(-h)))) / (2.0 * h);
        let e = velocity_error(&g, &v, &g_d, &v_d);
        prop_assert!(close6(&fd, &e, 1e-8, e.amax()), "{fd} vs {e}");
    }

    /// `V̇*_d = Ad_{g_ed} V̇_d − ad_{e_V} V*_d` against central differences of
    /// `V*_d(t)` along motions `g(t) = g₀ e^{tX₁} e^{tX₂}`,
    /// `g_d(t) = g_d0 e^{tY₁} e^{tY₂}` (time-varying body twists).
    #[test]
    fn desired_acceleration_star_matches_finite_differences(
        g0 in pose(1.0), gd0 in pose(1.0),
        x1 in vec_n::<6>(1.0), x2 in vec_n::<6>(1.0), y1 in vec_n::<6>(1.0), y2 in vec_n::<6>(1.0),
        t in -1.0..1.0f64,
    ) {
        let traj = |p: &Pose, a: &Vector6<f64>, b: &Vector6<f64>, t: f64| flow(&flow(p, a, t), b, t);
        // Body twist of p e^{ta} e^{tb}: Ad_{e^{−tb}} a + b; its derivative −ad_b Ad_{e^{−tb}} a.
        let twist_of = |a: &Vector6<f64>, b: &Vector6<f64>, t: f64| se3::adjoint(&se3::exp(&(b * -t))) * a + b;
        let accel_of = |a: &Vector6<f64>, b: &Vector6<f64>, t: f64| -(se3::ad(b) * se3::adjoint(&se3::exp(&(b * -t))) * a);
        let h = 1e-4;
        // The harness's own twists against differences of the poses.
        let gt = traj(&g0, &x1, &x2, t);
        let fd_v = (se3::log(&(gt.inverse() * traj(&g0, &x1, &x2, t + h)))
            - se3::log(&(gt.inverse() * traj(&g0, &x1, &x2, t - h)))) / (2.0 * h);
        prop_assert!(close6(&fd_v, &twist_of(&x1, &x2, t), 1e-6, 3.0));

        let v_star = |t: f64| desired_velocity_star(&traj(&g0, &x1, &x2, t), &traj(&gd0, &y1, &y2, t), &twist_of(&y1, &y2, t));
        let fd = (v_star(t + h) - v_star(t - h)) / (2.0 * h);
        let gd = traj(&gd0, &y1, &y2, t);
        let formula = desired_acceleration_star(&gt, &twist_of(&x1, &x2, t), &gd, &twist_of(&y1, &y2, t), &accel_of(&y1, &y2, t));
        let scale = fd.amax();
        prop_assert!(close6(&fd, &formula, 1e-6, scale), "{fd} vs {formula}");
        // Dropping the −ad_{e_V} V*_d term would fail whenever it is visible.
        let e = velocity_error(&gt, &twist_of(&x1, &x2, t), &gd, &twist_of(&y1, &y2, t));
        let ad_term = se3::ad(&e) * v_star(t);
        if ad_term.amax() > 1e-3 * (1.0 + scale) {
            let naive = formula + ad_term;
            prop_assert!(!close6(&fd, &naive, 1e-6, scale));
        }
    }
}

/// The paper's SO(2) example (Fig. comparison_SO2): rotation by θ about one
/// axis, unit gains, no translation error: `f_G1 = 2 sin θ`, `f_G2 = θ`
/// (and `f_G2* = θ`: `𝓑_ξᵀξ = ξ` when `b = 0`), `P₁ = 2(1 − cos θ)`, `P₂ = θ²/2`.
#[test]
fn so2_example() {
    let i3 = Matrix3::identity();
    let axes = [
        Vector3::z(),
        Vector3::x(),
        Vector3::new(1.0, -2.0, 0.5).normalize(),
    ];
    let g_ds = [
        Pose::identity(),
        Pose::new(
            so3::exp(&Vector3::new(0.3, -1.2, 2.0)),
            Vector3::new(0.4, -0.1, 0.9),
        ),
    ];
    let mut n = 0;
    for axis in axes {
        for g_d in &g_ds {
            for k in -31..=31 {
                let theta = 0.1 * k as f64;
                let g = g_d * &Pose::new(so3::exp(&(axis * theta)), Vector3::zeros());
                let f1 = f_g1(&g, g_d, &i3, &i3);
                let f2 = f_g2(&g, g_d, &Matrix6::identity());
                let f2x = f_g2_exact(&g, g_d, &Matrix6::identity());
                let zero = Vector3::zeros();
                assert!(
                    (f1 - join(&zero, &(axis * (2.0 * libm::sin(theta))))).amax() < 1e-14,
                    "{theta}: {f1}"
                );
                assert!(
                    (f2 - join(&zero, &(axis * theta))).amax() < 1e-13,
                    "{theta}: {f2}"
                );
                assert!(
                    (f2x - join(&zero, &(axis * theta))).amax() < 1e-13,
                    "{theta}: {f2x}"
                );
                assert!((p_1(&g, g_d, &i3, &i3) - 2.0 * (1.0 - libm::cos(theta))).abs() < 1e-14);
                assert!((p_2(&g, g_d, &Matrix6::identity()) - 0.5 * theta * theta).abs() < 1e-13);
                n += 1;
            }
        }
    }
    assert_eq!(n, 3 * 2 * 63);
}

/// Near the target the evaluation forms keep relative accuracy where the
/// textbook forms `3 − tr(R_dᵀR)` and `K_R R_de − R_deᵀ K_R` cancel:
/// against the exact values for a tiny rotation θ about z.
#[test]
fn small_errors_keep_relative_accuracy() {
    let r_d = so3::exp(&Vector3::new(0.7, -0.2, 1.1));
    let g_d = Pose::new(r_d, Vector3::new(0.1, 0.2, 0.3));
    for &theta in &[1e-4, 1e-6, 1e-8] {
        let g = g_d * Pose::new(so3::exp(&(Vector3::z() * theta)), Vector3::zeros());
        // Ψ_SO(3) = 2(1 − cos θ) = 4 sin²(θ/2).
        let exact = 4.0 * libm::sin(theta / 2.0).powi(2);
        let got = psi_so3(g.rotation(), g_d.rotation());
        assert!(
            ((got - exact) / exact).abs() < 1e-8,
            "θ={theta}: {got} vs {exact}"
        );
        let p = p_1(&g, &g_d, &Matrix3::identity(), &Matrix3::identity());
        assert!(
            ((p - exact) / exact).abs() < 1e-8,
            "θ={theta}: P₁ {p} vs {exact}"
        );
        let f = f_g1(&g, &g_d, &Matrix3::identity(), &Matrix3::identity());
        let exact_f = 2.0 * libm::sin(theta);
        assert!(
            ((f[5] - exact_f) / exact_f).abs() < 1e-8,
            "θ={theta}: {} vs {exact_f}",
            f[5]
        );
    }
}
