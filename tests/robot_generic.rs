//! A general 4-joint arm (arbitrary DH twists, offsets, full inertias), so
//! the generic paths of every recursion are checked, not only the UR5e's
//! `α ∈ {0, ±π/2}` shortcuts: kinematics against log differences and the
//! same identities as robot_dynamics.rs.

use gic::robot::{DhLink, SerialArm};
use gic::se3;
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

type V4 = SVector<f64, 4>;
type M4 = SMatrix<f64, 4, 4>;

fn arm() -> SerialArm<4> {
    SerialArm::new([
        DhLink::new(
            0.1,
            0.3,
            0.7,
            2.0,
            [0.02, -0.05, 0.1],
            [0.03, 0.002, -0.001, 0.025, 0.003, 0.02],
        ),
        DhLink::new(
            0.4,
            -0.05,
            -1.1,
            1.5,
            [-0.2, 0.01, 0.03],
            [0.01, -0.001, 0.002, 0.04, 0.0, 0.045],
        ),
        DhLink::new(
            -0.25,
            0.12,
            0.0,
            1.0,
            [0.1, 0.0, -0.02],
            [0.005, 0.0, 0.0, 0.02, 0.001, 0.022],
        ),
        DhLink::new(
            0.0,
            0.08,
            core::f64::consts::FRAC_PI_2,
            0.4,
            [0.0, 0.01, 0.03],
            [0.001, 0.0, 0.0, 0.0012, 0.0, 0.0009],
        ),
    ])
    .unwrap()
    .with_armature(&V4::new(0.05, 0.0, 0.02, 0.01))
}

fn v4(r: f64) -> impl Strategy<Value = V4> {
    prop::array::uniform4(-r..r).prop_map(V4::from)
}

proptest! {
    #![proptest_config(crate::common::config(2000))]

    #[test]
    fn generic_arm_identities(q in v4(3.2), qd in v4(2.0), qdr in v4(2.0), qdd in v4(5.0)) {
        let arm = arm();
        prop_assert!(!arm.uses_closed_form());
        let h = 1e-6;
        let m = arm.mass_matrix(&q);
        let c = arm.coriolis_matrix(&q, &qd);
        let g = arm.gravity(&q);
        let scale = (m * qdd).amax() + (c * qdr).amax() + g.amax();
        // RNEA and Slotine–Li against the matrix form.
        let tau = arm.inverse_dynamics(&q, &qd, &qdd);
        prop_assert!(within!("robot_generic::generic_arm_identities:71", (tau - (m * qdd + c * qd + g)).amax(), 1e-12 * scale.max(1.0), false));
        let taur = arm.inverse_dynamics_ref(&q, &qd, &qdr, &qdd);
        prop_assert!(within!("robot_generic::generic_arm_identities:73", (taur - (m * qdd + c * qdr + g)).amax(), 1e-12 * scale.max(1.0), false));
        // M columns from the RNEA; SPD.
        for j in 0..4 {
            let mut e = V4::zeros();
            e[j] = 1.0;
            let col = arm.inverse_dynamics(&q, &V4::zeros(), &e) - g;
            prop_assert!(within!("robot_generic::generic_arm_identities:79", (col - m.column(j)).amax(), 1e-13 * (1.0 + g.amax()), false));
        }
        prop_assert!(m.cholesky().is_some());
        // C is the Christoffel matrix of M.
        let dm: [M4; 4] = core::array::from_fn(|k| {
            let mut qp = q;
            qp[k] += h;
            let mut qm = q;
            qm[k] -= h;
            (arm.mass_matrix(&qp) - arm.mass_matrix(&qm)) / (2.0 * h)
        });
        let gamma = M4::from_fn(|i, j| {
            (0..4).map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k]).sum()
        });
        prop_assert!(within!("robot_generic::generic_arm_identities:93", (c - gamma).amax(), 1e-7 * (1.0 + c.amax()), false), "{:e}", (c - gamma).amax());
        // G = ∂U/∂q, T = ½ q̇ᵀ M q̇.
        for i in 0..4 {
            let mut qp = q;
            qp[i] += h;
            let mut qm = q;
            qm[i] -= h;
            let fd = (arm.potential_energy(&qp) - arm.potential_energy(&qm)) / (2.0 * h);
            prop_assert!(within!("robot_generic::generic_arm_identities:101", (g[i] - fd).abs(), 1e-7, false));
        }
        let t = arm.kinetic_energy(&q, &qd);
        prop_assert!(within!("robot_generic::generic_arm_identities:104", (t - 0.5 * qd.dot(&(m * qd))).abs(), 1e-13 * (1.0 + t), false));
        // J_b against log differences; J̇_b against differences of J_b.
        let g_inv = arm.forward_kinematics(&q).inverse();
        let j = arm.body_jacobian(&q);
        for i in 0..4 {
            let mut qp = q;
            qp[i] += 1e-5;
            let mut qm = q;
            qm[i] -= 1e-5;
            let xp = se3::log(&(g_inv * arm.forward_kinematics(&qp)));
            let xm = se3::log(&(g_inv * arm.forward_kinematics(&qm)));
            prop_assert!(within!("robot_generic::generic_arm_identities:115", (j.column(i) - (xp - xm) / 2e-5).amax(), 1e-8, false));
        }
        let jd = arm.body_jacobian_dot(&q, &qd);
        let j_at = |t: f64| arm.body_jacobian(&(q + qd * t));
        let h = 1e-4;
        let fd = (j_at(-2.0 * h) - j_at(-h) * 8.0 + j_at(h) * 8.0 - j_at(2.0 * h)) / (12.0 * h);
        prop_assert!(within!("robot_generic::generic_arm_identities:121", (jd - fd).amax(), 1e-9, false));
        // Forward dynamics inverts the RNEA.
        let back = arm.forward_dynamics(&q, &qd, &tau).unwrap();
        prop_assert!(within!("robot_generic::generic_arm_identities:124", (back - qdd).amax(), 1e-9 * (1.0 + qdd.amax()), false));
    }
}
