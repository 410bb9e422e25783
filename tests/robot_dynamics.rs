//! Dynamics identities on random states (including wrist q5 ≈ 0 and elbow
//! q3 ≈ 0 singularities), each against an independent reference: finite
//! differences of `M` and `U`, the RNEA, the body-twist kinetic energy, and
//! the textbook two-link planar arm.

use gic::robot::{DhLink, SerialArm};
use nalgebra::{Matrix2, SMatrix, SVector, SymmetricEigen, Vector2, Vector6};
use proptest::prelude::*;

use crate::robot_common;
use robot_common::joints;

type M6 = SMatrix<f64, 6, 6>;

fn vec6(r: f64) -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-r..r).prop_map(Vector6::from)
}

/// Both presets, bare and with armature (0.1 on every joint and a ragged one).
fn arms() -> [SerialArm<6>; 4] {
    [
        SerialArm::ur5e(),
        SerialArm::ur5e().with_armature(&Vector6::repeat(0.1)),
        SerialArm::ur5e_seo2024(),
        SerialArm::ur5e_seo2024().with_armature(&Vector6::new(0.3, 0.2, 0.1, 0.05, 0.02, 0.01)),
    ]
}

fn rel_err(a: &Vector6<f64>, b: &Vector6<f64>, scale: f64) -> f64 {
    (a - b).amax() / scale.max(1e-300)
}

/// Christoffel symbols from central differences of M:
/// `C_ij = Σ_k ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q̇_k`.
fn christoffel_fd(arm: &SerialArm<6>, q: &Vector6<f64>, qd: &Vector6<f64>) -> M6 {
    let h = 1e-6;
    let dm: [M6; 6] = core::array::from_fn(|k| {
        let mut qp = *q;
        qp[k] += h;
        let mut qm = *q;
        qm[k] -= h;
        (arm.mass_matrix(&qp) - arm.mass_matrix(&qm)) / (2.0 * h)
    });
    M6::from_fn(|i, j| {
        (0..6)
            .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
            .sum()
    })
}

proptest! {
    #![proptest_config(crate::common::config(2000))]

    /// RNEA = M q̈ + C q̇ + G (≤ 1e−12 relative to the size of the terms).
    #[test]
    fn rnea_equals_matrix_form(q in joints(), qd in vec6(2.0), qdd in vec6(5.0)) {
        for arm in arms() {
            let m = arm.mass_matrix(&q);
            let c = arm.coriolis_matrix(&q, &qd);
            let g = arm.gravity(&q);
            let (a, b) = (m * qdd, c * qd);
            let scale = a.amax() + b.amax() + g.amax();
            let tau = arm.inverse_dynamics(&q, &qd, &qdd);
            prop_assert!(within!("robot_dynamics::rnea_equals_matrix_form:64", rel_err(&tau, &(a + b + g), scale), 1e-12, false));
        }
    }

    /// Slotine–Li pass = M q̈_r + C(q, q̇) q̇_r + G (≤ 1e−12 relative), and
    /// it reduces to the RNEA when q̇_r = q̇.
    #[test]
    fn slotine_li_matches_definition(
        q in joints(), qd in vec6(2.0), qdr in vec6(2.0), qddr in vec6(5.0)
    ) {
        for arm in arms() {
            let m = arm.mass_matrix(&q);
            let c = arm.coriolis_matrix(&q, &qd);
            let g = arm.gravity(&q);
            let (a, b) = (m * qddr, c * qdr);
            let scale = a.amax() + b.amax() + g.amax();
            let tau = arm.inverse_dynamics_ref(&q, &qd, &qdr, &qddr);
            prop_assert!(within!("robot_dynamics::slotine_li_matches_definition:81", rel_err(&tau, &(a + b + g), scale), 1e-12, false));
            let same = arm.inverse_dynamics_ref(&q, &qd, &qd, &qddr);
            let rnea = arm.inverse_dynamics(&q, &qd, &qddr);
            prop_assert!(within!("robot_dynamics::slotine_li_matches_definition:84", rel_err(&same, &rnea, rnea.amax() + scale), 1e-13, false));
        }
    }

    /// `C` is the Christoffel matrix of `M` (finite differences, h = 1e−6),
    /// hence `Ṁ = C + Cᵀ`; also checked directly along q̇. `C(q, 0) = 0`.
    #[test]
    fn coriolis_is_christoffel(q in joints(), qd in vec6(2.0)) {
        for arm in arms() {
            let c = arm.coriolis_matrix(&q, &qd);
            let scale = 1.0 + c.amax();
            let ref_c = christoffel_fd(&arm, &q, &qd);
            prop_assert!(within!("robot_dynamics::coriolis_is_christoffel:96", (c - ref_c).amax(), 1e-7 * scale, false), "C vs Γ: {:e}", (c - ref_c).amax());
            let h = 1e-6;
            let mdot = (arm.mass_matrix(&(q + qd * h)) - arm.mass_matrix(&(q - qd * h))) / (2.0 * h);
            let e = (mdot - c - c.transpose()).amax();
            prop_assert!(within!("robot_dynamics::coriolis_is_christoffel:100", e, 1e-7 * scale, false), "Ṁ − C − Cᵀ: {e:e}");
            prop_assert_eq!(arm.coriolis_matrix(&q, &Vector6::zeros()), M6::zeros());
        }
    }

    /// M is exactly symmetric and positive definite; its columns are the
    /// RNEA with unit acceleration, zero velocity, minus gravity.
    #[test]
    fn mass_matrix_spd_and_matches_rnea(q in joints()) {
        for arm in arms() {
            let m = arm.mass_matrix(&q);
            prop_assert_eq!(m, m.transpose());
            let eig = SymmetricEigen::new(m).eigenvalues;
            prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
            let g = arm.gravity(&q);
            for j in 0..6 {
                let mut e = Vector6::zeros();
                e[j] = 1.0;
                let col = arm.inverse_dynamics(&q, &Vector6::zeros(), &e) - g;
                prop_assert!(within!("robot_dynamics::mass_matrix_spd_and_matches_rnea:119", (col - m.column(j)).amax(), 1e-13 * (1.0 + g.amax()), false));
            }
        }
    }

    /// G = ∂U/∂q (central differences, h = 1e−6) and G = RNEA(q, 0, 0).
    #[test]
    fn gravity_is_gradient_of_potential(q in joints()) {
        for arm in arms() {
            let g = arm.gravity(&q);
            let h = 1e-6;
            for i in 0..6 {
                let mut qp = q;
                qp[i] += h;
                let mut qm = q;
                qm[i] -= h;
                let fd = (arm.potential_energy(&qp) - arm.potential_energy(&qm)) / (2.0 * h);
                prop_assert!(within!("robot_dynamics::gravity_is_gradient_of_potential:136", (g[i] - fd).abs(), 1e-7, false), "G[{i}] {} vs ∂U {}", g[i], fd);
            }
            let rnea = arm.inverse_dynamics(&q, &Vector6::zeros(), &Vector6::zeros());
            prop_assert!(within!("robot_dynamics::gravity_is_gradient_of_potential:139", (rnea - g).amax(), 1e-13 * (1.0 + g.amax()), false));
        }
    }

    /// Body-twist kinetic energy equals ½ q̇ᵀ M q̇.
    #[test]
    fn kinetic_energy_matches_mass_matrix(q in joints(), qd in vec6(2.0)) {
        for arm in arms() {
            let t = arm.kinetic_energy(&q, &qd);
            let tm = 0.5 * qd.dot(&(arm.mass_matrix(&q) * qd));
            prop_assert!(within!("robot_dynamics::kinetic_energy_matches_mass_matrix:149", (t - tm).abs(), 1e-13 * (1.0 + tm.abs()), false));
        }
    }

    /// Armature `A` enters every method as the diagonal term it is.
    #[test]
    fn armature_is_consistent(q in joints(), qd in vec6(2.0), qdr in vec6(2.0), qdd in vec6(5.0)) {
        let a = Vector6::new(0.3, 0.2, 0.1, 0.05, 0.02, 0.01);
        let bare = SerialArm::ur5e();
        let arm = bare.clone().with_armature(&a);
        prop_assert_eq!(arm.armature(), &a);
        let tol = 1e-13;
        prop_assert!(within!("robot_dynamics::armature_is_consistent:161", (arm.mass_matrix(&q) - bare.mass_matrix(&q) - M6::from_diagonal(&a)).amax(), tol, false));
        let d = arm.inverse_dynamics(&q, &qd, &qdd) - bare.inverse_dynamics(&q, &qd, &qdd);
        prop_assert!(within!("robot_dynamics::armature_is_consistent:163", (d - a.component_mul(&qdd)).amax(), 1e-12, false));
        let d = arm.inverse_dynamics_ref(&q, &qd, &qdr, &qdd) - bare.inverse_dynamics_ref(&q, &qd, &qdr, &qdd);
        prop_assert!(within!("robot_dynamics::armature_is_consistent:165", (d - a.component_mul(&qdd)).amax(), 1e-12, false));
        prop_assert_eq!(arm.coriolis_matrix(&q, &qd), bare.coriolis_matrix(&q, &qd));
        prop_assert_eq!(arm.gravity(&q), bare.gravity(&q));
        let dt = arm.kinetic_energy(&q, &qd) - bare.kinetic_energy(&q, &qd);
        prop_assert!(within!("robot_dynamics::armature_is_consistent:169", (dt - 0.5 * qd.dot(&a.component_mul(&qd))).abs(), tol, false));
        prop_assert_eq!(arm.potential_energy(&q), bare.potential_energy(&q));
    }

    /// Forward dynamics inverts inverse dynamics.
    #[test]
    fn forward_dynamics_inverts_rnea(q in joints(), qd in vec6(2.0), qdd in vec6(5.0)) {
        for arm in arms() {
            let tau = arm.inverse_dynamics(&q, &qd, &qdd);
            let back = arm.forward_dynamics(&q, &qd, &tau).unwrap();
            // M⁻¹ amplifies by cond(M) (≈ 1e4 bare at the wrist).
            prop_assert!(within!("robot_dynamics::forward_dynamics_inverts_rnea:180", (back - qdd).amax(), 1e-8 * (1.0 + qdd.amax()), false), "{:e}", (back - qdd).amax());
            let tau2 = arm.inverse_dynamics(&q, &qd, &back);
            prop_assert!(within!("robot_dynamics::forward_dynamics_inverts_rnea:182", (tau2 - tau).amax(), 1e-12 * (1.0 + tau.amax()), false));
        }
    }
}

/// The textbook two-link planar arm (Spong, Hutchinson & Vidyasagar §7.4):
/// horizontal plane (so G = 0), links of length `a_i`, COM at distance
/// `l_i` from joint i, inertia `I_i` about the COM's vertical axis:
/// `M₁₁ = m₁l₁² + m₂(a₁² + l₂² + 2a₁l₂c₂) + I₁ + I₂`,
/// `M₁₂ = m₂(l₂² + a₁l₂c₂) + I₂`, `M₂₂ = m₂l₂² + I₂`, and with
/// `h = −m₂a₁l₂s₂` the Christoffel `C = [[h q̇₂, h(q̇₁+q̇₂)], [−h q̇₁, 0]]`.
#[test]
fn two_link_planar_arm_matches_textbook() {
    let (a1, a2, m1, m2, l1, l2, i1, i2) = (0.7, 0.5, 2.0, 1.3, 0.3, 0.2, 0.05, 0.02);
    // COM in DH frame {i}, whose origin is at the link's far end.
    let link = |a: f64, m: f64, l: f64, izz: f64| {
        DhLink::new(
            a,
            0.0,
            0.0,
            m,
            [l - a, 0.0, 0.0],
            [0.01, 0.0, 0.0, izz, 0.0, izz],
        )
    };
    let arm = SerialArm::new([link(a1, m1, l1, i1), link(a2, m2, l2, i2)]).unwrap();
    assert!(!arm.uses_closed_form());
    for (q, qd) in [
        (Vector2::new(0.3f64, 1.1), Vector2::new(-0.7, 1.9)),
        (Vector2::new(-2.0, -0.4), Vector2::new(1.5, 0.2)),
        (Vector2::new(1.0, 0.0), Vector2::new(0.5, -0.5)),
    ] {
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = m1 * l1 * l1 + m2 * (a1 * a1 + l2 * l2 + 2.0 * a1 * l2 * c2) + i1 + i2;
        let m12 = m2 * (l2 * l2 + a1 * l2 * c2) + i2;
        let m22 = m2 * l2 * l2 + i2;
        let m_ref = Matrix2::new(m11, m12, m12, m22);
        let h = -m2 * a1 * l2 * s2;
        let c_ref = Matrix2::new(h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0);
        let m = arm.mass_matrix(&q);
        let c = arm.coriolis_matrix(&q, &qd);
        assert!((m - m_ref).amax() <= 1e-14, "M {m} vs {m_ref}");
        assert!((c - c_ref).amax() <= 1e-14, "C {c} vs {c_ref}");
        assert!(arm.gravity(&q).amax() <= 1e-15);
        let qdd = Vector2::new(0.4, -1.2);
        let tau: SVector<f64, 2> = arm.inverse_dynamics(&q, &qd, &qdd);
        assert!((tau - (m_ref * qdd + c_ref * qd)).amax() <= 1e-13);
        let pose = arm.forward_kinematics(&q);
        let tip = [
            a1 * q[0].cos() + a2 * (q[0] + q[1]).cos(),
            a1 * q[0].sin() + a2 * (q[0] + q[1]).sin(),
        ];
        assert!((pose.translation().x - tip[0]).abs() <= 1e-15);
        assert!((pose.translation().y - tip[1]).abs() <= 1e-15);
    }
}

proptest! {
    #![proptest_config(crate::common::config(200))]

    /// The `*_at` variants on a shared `JointTrig` are the same computation.
    #[test]
    fn shared_trig_variants_are_identical(q in joints(), qd in vec6(2.0), qdr in vec6(2.0), qdd in vec6(5.0)) {
        use gic::robot::JointTrig;
        let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
        let t = JointTrig::new(&q);
        let (c2, s2) = t.get(2).unwrap();
        prop_assert!((c2 - q[2].cos()).abs() <= 1e-15 && (s2 - q[2].sin()).abs() <= 1e-15);
        prop_assert_eq!(t.get(6), None);
        prop_assert_eq!(arm.kinematics_at(&t), arm.kinematics(&q));
        let (p, j, jd) = arm.kinematics_and_derivative_at(&t, &qd);
        prop_assert_eq!((p, j, jd), arm.kinematics_and_derivative(&q, &qd));
        prop_assert_eq!(jd, arm.body_jacobian_dot(&q, &qd));
        prop_assert_eq!(arm.inverse_dynamics_at(&t, &qd, &qdd), arm.inverse_dynamics(&q, &qd, &qdd));
        prop_assert_eq!(arm.inverse_dynamics_ref_at(&t, &qd, &qdr, &qdd), arm.inverse_dynamics_ref(&q, &qd, &qdr, &qdd));
        prop_assert_eq!(arm.mass_matrix_at(&t), arm.mass_matrix(&q));
        prop_assert_eq!(arm.coriolis_matrix_at(&t, &qd), arm.coriolis_matrix(&q, &qd));
        prop_assert_eq!(arm.gravity_at(&t), arm.gravity(&q));
    }
}

proptest! {
    #![proptest_config(crate::common::config(500))]

    /// The task-space feed-forward of paper eq. robot_dynamics_eef,
    /// `J_bᵀ(M̃ V̇ + C̃ V + G̃)` with `M̃ = J⁻ᵀMJ⁻¹`, `C̃ = J⁻ᵀ(C − MJ⁻¹J̇)J⁻¹`,
    /// `G̃ = J⁻ᵀG`, equals the Slotine–Li pass at `q̇_r = J⁻¹V`,
    /// `q̈_r = J⁻¹(V̇ − J̇ q̇_r)` (away from singularities).
    #[test]
    fn task_space_feedforward_matches_slotine_li(
        q in prop::array::uniform6(-3.0f64..3.0).prop_map(Vector6::from),
        qd in vec6(2.0), v in vec6(1.0), vdot in vec6(3.0)
    ) {
        let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
        let (j, jd) = arm.jacobian_and_derivative(&q, &qd);
        prop_assume!(j.determinant().abs() > 1e-2);
        let ji = j.try_inverse().unwrap();
        let m = arm.mass_matrix(&q);
        let c = arm.coriolis_matrix(&q, &qd);
        let g = arm.gravity(&q);
        let mt = ji.transpose() * m * ji;
        let ct = ji.transpose() * (c - m * ji * jd) * ji;
        let lhs = j.transpose() * (mt * vdot + ct * v + ji.transpose() * g);
        let qdr = ji * v;
        let qddr = ji * (vdot - jd * qdr);
        let rhs = arm.inverse_dynamics_ref(&q, &qd, &qdr, &qddr);
        let scale = (m * qddr).amax() + (c * qdr).amax() + g.amax();
        prop_assert!(within!("robot_dynamics::task_space_feedforward_matches_slotine_li:289", (lhs - rhs).amax(), 1e-9 * scale, false), "{:e}", (lhs - rhs).amax() / scale);
    }
}
