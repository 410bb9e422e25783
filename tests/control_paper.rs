//! REFERENCE §2 on the paper's own regulation case: at the initial error the
//! published `f_G2 = K ξ₀` is not the gradient of `P₂`; the exact gradient
//! `f_G2* = 𝓑ᵀ K ξ₀` (checked here by finite differences of `P₂`) differs
//! from it by about 36 %.
//!
//! The pose is computed here from the seo2024 DH table (REFERENCE §4) by a
//! minimal standard-DH chain, independent of `gic::robot`.

use gic::control::{f_g2, f_g2_exact, p_2};
use gic::se3::{self, Pose};
use gic::so3;
use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};

fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Pose {
    // A = Rz(θ) Tz(d) Tx(a) Rx(α).
    let rz = so3::exp(&(Vector3::z() * theta));
    let rx = so3::exp(&(Vector3::x() * alpha));
    Pose::new(rz, Vector3::new(0.0, 0.0, d)) * Pose::new(rx, Vector3::new(a, 0.0, 0.0))
}

fn fk_seo2024(q: &[f64; 6]) -> Pose {
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let d = [0.163, 0.0, 0.0, 0.134, 0.1, 0.0771];
    let h = core::f64::consts::FRAC_PI_2;
    let alpha = [h, 0.0, 0.0, h, -h, 0.0];
    (0..6).fold(Pose::identity(), |g, i| g * dh(q[i], d[i], a[i], alpha[i]))
}

/// `(g(q0), g_d)` of the regulation case (REFERENCE §5).
fn paper_initial_error() -> (Pose, Pose) {
    let g0 = fk_seo2024(&[0.2, -0.5, 0.4, 0.6, -0.5, 0.2]);
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    let r_d: Rotation3<f64> = so3::exp(&(n * (core::f64::consts::PI - 0.01))) * g0.rotation();
    (g0, Pose::new(r_d, Vector3::new(-0.5, 0.3, 0.5)))
}

#[test]
fn initial_pose_matches_reference() {
    let (g0, g_d) = paper_initial_error();
    let p0 = Vector3::new(-0.629205565, -0.333309462, 0.335878602);
    assert!(
        (g0.translation() - p0).amax() < 1e-9,
        "{}",
        g0.translation()
    );
    let xi = se3::log(&(g_d.inverse() * g0));
    let angle = Vector3::new(xi[3], xi[4], xi[5]).norm();
    assert!(
        (angle - 3.13159).abs() < 5e-6,
        "initial rotation error {angle}"
    );
}

#[test]
fn published_gradient_is_off_by_about_36_percent_at_the_initial_error() {
    let (g0, g_d) = paper_initial_error();
    let k = Matrix6::identity() * 100.0;
    // ∇P₂ in body coordinates, by central differences along g exp(t ê_i).
    let h = 1e-6;
    let mut grad = Vector6::zeros();
    for i in 0..6 {
        let e = Vector6::ith(i, 1.0);
        let gp = g0 * se3::exp(&(e * h));
        let gm = g0 * se3::exp(&(e * -h));
        grad[i] = (p_2(&gp, &g_d, &k) - p_2(&gm, &g_d, &k)) / (2.0 * h);
    }
    let exact = f_g2_exact(&g0, &g_d, &k);
    let published = f_g2(&g0, &g_d, &k);
    let fd_err = (grad - exact).norm() / exact.norm();
    assert!(fd_err < 1e-8, "f_G2* vs finite differences: {fd_err:e}");
    let rel = (exact - published).norm() / published.norm();
    let rel_fd = (grad - published).norm() / published.norm();
    let top = |v: &Vector6<f64>| Vector3::new(v[0], v[1], v[2]);
    let rel_force = (top(&exact) - top(&published)).norm() / top(&published).norm();
    let cos = exact.dot(&published) / (exact.norm() * published.norm());
    println!(
        "‖f_G2* − f_G2‖/‖f_G2‖ = {rel:.6} (from finite differences {rel_fd:.6}); \
         translational part alone {rel_force:.6}; angle between them {:.3}°; \
         ‖f_G2‖ = {:.4}, ‖f_G2*‖ = {:.4}; f_G2 = {published:?}, f_G2* = {exact:?}",
        libm::acos(cos).to_degrees(),
        published.norm(),
        exact.norm()
    );
    // REFERENCE §2 says "about 36 %".
    assert!((0.355..0.365).contains(&rel), "relative difference {rel}");
}
