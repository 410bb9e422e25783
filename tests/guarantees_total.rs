//! Totality of the public API: every public function and method of
//! `gic::{so3, se3, lie::series, robot, control, sim}` driven with arbitrary
//! `f64` patterns (NaN, ±Inf, subnormals, ±1e300, f64::MAX, −0.0, raw bit
//! patterns) and arbitrary matrices (non-orthogonal, det −1, singular,
//! non-symmetric). A panic anywhere fails the property (proptest catches
//! it and shrinks to the input). Besides "returns", each property asserts
//! what the docs promise: finiteness on the stated domain, NaN in → NaN
//! out on fast paths, and for checked entry points that the error kind
//! matches the input.
//!
//! Constructors with a documented acceptance rule have a valid-input and an
//! invalid-input generator each (`*_accepts_valid`, `*_rejects_invalid`).

// `&a * &b` is exercised on purpose: it is one of the two public products.
#![allow(clippy::op_ref)]

use crate::guarantees_common;

use core::f64::consts::PI;

use gic::control::{
    desired_acceleration_star, desired_velocity_star, f_g1, f_g2, f_g2_exact, p_1, p_2, psi_1,
    psi_2, psi_so3, velocity_error, ControlError, Controller, Desired, Gain, Potential,
};
use gic::lie::{series, GeometryError};
use gic::robot::{
    ur5e::Ur5eGeometry, DhLink, JointTrig, LinkField, ModelError, RobotError, SerialArm, StateInput,
};
use gic::se3::{self, Pose};
use gic::sim::integrate::{dopri5, rk4, rk4_step, Dopri5Options};
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, simulate_rigid_body, ConstantPose, ControlTiming,
    Divergence, FreeMotion, GravityCompensation, Integrator, PaperCubic, Plant, Recording,
    RigidBody, RigidBodyGic, SimConfig, SimError, Trajectory, WrenchLaw, DEFAULT_MAX_JOINT_SPEED,
    DEFAULT_MAX_TORQUE,
};
use gic::so3;
use guarantees_common::*;
use nalgebra::{Matrix3, Matrix4, Matrix6, Rotation3, SVector, Vector3, Vector6};
use proptest::prelude::*;

/// Finite with every entry at most `1e100` in magnitude: the domain on
/// which the fast paths promise finite output (squares stay below 1e200).
fn moderate<'a>(it: impl IntoIterator<Item = &'a f64>) -> bool {
    it.into_iter().all(|x| x.is_finite() && x.abs() <= 1e100)
}

fn pose_entries(g: &Pose) -> Vec<f64> {
    g.rotation()
        .matrix()
        .iter()
        .chain(g.translation().iter())
        .copied()
        .collect()
}

/// A finite value of any magnitude from 1e−300 to 1e100, either sign.
fn wide_finite() -> impl Strategy<Value = f64> + Clone {
    (-300.0..100.0f64, any::<bool>()).prop_map(|(e, neg)| {
        let x = 10f64.powf(e);
        if neg {
            -x
        } else {
            x
        }
    })
}

// ---------------------------------------------------------------- lie ----

proptest! {
    #![proptest_config(crate::common::config(3000))]

    /// so3 fast paths: hat, vee, exp, log, left_jacobian, left_jacobian_inv.
    #[test]
    fn so3_fast_paths_are_total(psi in any_vec3(), m in any_mat3(), r in any_rotation()) {
        let h = so3::hat(&psi);
        let v = so3::vee(&m);
        let e = so3::exp(&psi);
        let l = so3::log(&r);
        let a = so3::left_jacobian(&psi);
        let ai = so3::left_jacobian_inv(&psi);
        if all_finite(psi.iter()) {
            prop_assert!(all_finite(h.iter()));
        }
        if moderate(psi.iter()) {
            prop_assert_eq!(so3::vee(&h), psi);
        }
        if all_finite(m.iter()) && moderate(m.iter()) {
            prop_assert!(all_finite(v.iter()));
        }
        if moderate(psi.iter()) {
            prop_assert!(all_finite(e.matrix().iter()));
            prop_assert!(all_finite(a.iter()));
            // A⁻¹ has poles at ‖ψ‖ = 2πk, k ≥ 1.
            if psi.norm() < 6.0 {
                prop_assert!(all_finite(ai.iter()));
            }
        } else if !all_finite(psi.iter()) {
            // Non-finite in → NaN out: every entry, no half-finite result.
            prop_assert!(e.matrix().iter().all(|x| x.is_nan()));
            prop_assert!(has_nan(a.iter()));
            prop_assert!(has_nan(ai.iter()));
        }
        if moderate(r.matrix().iter()) {
            prop_assert!(all_finite(l.iter()));
            prop_assert!(within!("guarantees_total::so3_fast_paths_are_total:107", l.norm(), PI * (1.0 + 4.0 * f64::EPSILON), false));
        }
        if has_nan(r.matrix().iter()) {
            prop_assert!(l.iter().all(|x| x.is_nan()));
        }
    }

    /// se3 fast paths and Pose methods on arbitrary input.
    #[test]
    fn se3_fast_paths_are_total(
        xi in any_vec6(),
        g in any_pose(),
        h in any_pose(),
        terms in prop_oneof![0usize..130, Just(usize::MAX)],
    ) {
        let id = Pose::identity();
        prop_assert_eq!(id.to_homogeneous(), Matrix4::identity());
        let gi = g.inverse();
        let gh = &g * &h;
        let gh2 = g * h;
        prop_assert_eq!(pose_entries(&gh).iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            pose_entries(&gh2).iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        let m = g.to_homogeneous();
        prop_assert!(m.fixed_view::<3, 3>(0, 0).iter().zip(g.rotation().matrix().iter()).all(|(a, b)| a.to_bits() == b.to_bits()));
        let ex = se3::exp(&xi);
        let lg = se3::log(&g);
        let adj = se3::adjoint(&g);
        let adv = se3::ad(&xi);
        let b = se3::bernoulli(&xi);
        let bs = se3::bernoulli_series(&xi, terms);
        let psi_norm = xi.fixed_rows::<3>(3).norm();
        if moderate(xi.iter()) {
            prop_assert!(all_finite(pose_entries(&ex).iter()));
            prop_assert!(all_finite(adv.iter()));
            if psi_norm < 6.0 {
                prop_assert!(all_finite(b.iter()));
            }
            if psi_norm < 6.0 && xi.norm() < 6.0 {
                prop_assert!(all_finite(bs.iter()));
            }
        } else if !all_finite(xi.iter()) {
            prop_assert!(has_nan(pose_entries(&ex).iter()));
            prop_assert!(has_nan(b.iter()));
        }
        let ge = pose_entries(&g);
        if moderate(ge.iter()) {
            prop_assert!(all_finite(lg.iter()));
            prop_assert!(all_finite(adj.iter()));
            prop_assert!(all_finite(pose_entries(&gi).iter()));
            prop_assert!(all_finite(pose_entries(&(&g * &g)).iter()));
        }
        if has_nan(ge.iter()) {
            prop_assert!(has_nan(lg.iter()));
        }
    }

    /// The public series coefficients and their branches.
    #[test]
    fn series_are_total(t in any_f64(), s in any_f64(), w in any_f64(), n in any::<usize>()) {
        let vals = [
            series::sinc(t),
            series::one_minus_cos_over_sq(t),
            series::theta_minus_sin_over_cube(t),
            series::one_minus_alpha_over_sq(t),
            series::bernoulli_quartic(t),
        ];
        let _ = series::log_scale(s, w);
        let c = series::bernoulli_coefficient(n);
        prop_assert!(c.is_finite() && c.abs() <= 1.0);
        use series::branches::*;
        let (sh, ch) = (libm::sin(0.5 * t), libm::cos(0.5 * t));
        let br = [
            sinc_series(t), sinc_closed(t), one_minus_cos_series(t), one_minus_cos_closed(t),
            theta_minus_sin_series(t), theta_minus_sin_closed(t), psi_series(t),
            psi_closed(t, sh, ch), phi_series(t), phi_closed(t, sh, ch),
            log_scale_series(s, w), log_scale_closed(s, w),
        ];
        if t.is_nan() {
            prop_assert!(vals.iter().all(|x| x.is_nan()));
            prop_assert!(br[..10].iter().all(|x| x.is_nan()));
        } else if t.is_finite() {
            prop_assert!(vals[0].is_finite() && vals[1].is_finite() && vals[2].is_finite());
            if t.abs() < 6.0 {
                prop_assert!(vals[3].is_finite() && vals[4].is_finite());
            }
        }
        if (0.0..=1e300).contains(&s) && (1e-300..=1e300).contains(&w) {
            prop_assert!(series::log_scale(s, w).is_finite());
        }
        if s.is_nan() || w.is_nan() {
            prop_assert!(series::log_scale(s, w).is_nan());
        }
    }
}

// ------------------------------------------------- lie constructors ----

proptest! {
    #![proptest_config(crate::common::config(2000))]

    /// Arbitrary 3×3 input: the error kind matches the input and an `Ok`
    /// is a rotation to the documented tolerance, stored unchanged.
    #[test]
    fn rotation_from_matrix_on_arbitrary_input(m in prop_oneof![any_mat3(), rotation().prop_map(|r| *r.matrix())]) {
        match so3::rotation_from_matrix(&m) {
            Ok(r) => {
                prop_assert_eq!(*r.matrix(), m);
                prop_assert!(within!("guarantees_total::rotation_from_matrix_on_arbitrary_input:214", (m.transpose() * m - Matrix3::identity()).norm(), so3::ORTHOGONALITY_TOLERANCE, false));
                prop_assert!(m.determinant() >= 0.0);
            }
            Err(GeometryError::NonFinite) => prop_assert!(!all_finite(m.iter())),
            Err(GeometryError::NotOrthogonal { deviation }) => {
                prop_assert!(all_finite(m.iter()));
                prop_assert!(deviation.is_nan() || deviation > so3::ORTHOGONALITY_TOLERANCE);
            }
            Err(GeometryError::Reflection { det }) => {
                prop_assert!(all_finite(m.iter()) && det < 0.0);
            }
            Err(e) => prop_assert!(false, "undocumented error {:?}", e),
        }
    }

    /// Valid: rotations perturbed by up to 1e−8 per entry.
    #[test]
    fn rotation_from_matrix_accepts_valid(r in rotation(), noise in mat3(-1e-8..1e-8f64)) {
        let m = r.matrix() + noise;
        prop_assert_eq!(so3::rotation_from_matrix(&m).map(|r| *r.matrix()), Ok(m));
    }

    /// Invalid: one non-finite entry; a scale or shear of ≥ 1e−5; a reflection.
    #[test]
    fn rotation_from_matrix_rejects_invalid(
        r in rotation(),
        k in 0usize..9,
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        d in prop_oneof![1e-5..0.5f64, -0.5..-1e-5f64],
        (i, j) in (0usize..3, 0usize..3),
    ) {
        let mut m = *r.matrix();
        m[k] = bad;
        prop_assert_eq!(so3::rotation_from_matrix(&m), Err(GeometryError::NonFinite));
        let scaled = r.matrix() * (1.0 + d);
        prop_assert!(matches!(so3::rotation_from_matrix(&scaled),
            Err(GeometryError::NotOrthogonal { deviation }) if deviation > so3::ORTHOGONALITY_TOLERANCE), "scaled R accepted");
        let mut shear = Matrix3::identity();
        if i != j {
            shear[(i, j)] = d;
            prop_assert!(matches!(so3::rotation_from_matrix(&(r.matrix() * shear)),
                Err(GeometryError::NotOrthogonal { .. })), "sheared R accepted");
        }
        prop_assert!(matches!(so3::rotation_from_matrix(&(-r.matrix())),
            Err(GeometryError::Reflection { det }) if det < 0.0), "reflection accepted");
    }

    /// Arbitrary input to the projection: Ok is a rotation, errors match.
    #[test]
    fn project_to_rotation_on_arbitrary_input(m in any_mat3()) {
        match so3::project_to_rotation(&m) {
            Ok(r) => {
                let q = r.matrix();
                prop_assert!(all_finite(m.iter()));
                prop_assert!(within!("guarantees_total::project_to_rotation_on_arbitrary_input:268", (q.transpose() * q - Matrix3::identity()).norm(), 1e-14, false));
                prop_assert!(within!("guarantees_total::project_to_rotation_on_arbitrary_input:269", (q.determinant() - 1.0).abs(), 1e-14, false));
            }
            Err(GeometryError::NonFinite) => prop_assert!(!all_finite(m.iter())),
            Err(GeometryError::RankDeficient) => {
                prop_assert!(all_finite(m.iter()));
                // σ₂ ≤ 1e−12 σ₁ (checked loosely with an independent SVD call).
                let sv = (m / m.amax()).singular_values();
                let mut sv: Vec<f64> = sv.iter().copied().collect();
                sv.sort_by(|a, b| b.total_cmp(a));
                prop_assert!(m.amax() == 0.0 || sv[1] <= 1e-10 * sv[0], "σ = {:?}", sv);
            }
            Err(e) => prop_assert!(false, "undocumented error {:?}", e),
        }
    }

    /// Valid: full-rank matrices `Q diag(σ) P` with σ ≥ 1e−6 σ_max and any
    /// determinant sign, at any scale from 1e−100 to 1e100.
    #[test]
    fn project_to_rotation_accepts_valid(
        q in rotation(), p in rotation(),
        s in (1e-6..1.0f64, 1e-6..1.0f64), flip in any::<bool>(), e in -100.0..100.0f64,
    ) {
        let d = Vector3::new(1.0, s.0, if flip { -s.1 } else { s.1 });
        let m = q.matrix() * Matrix3::from_diagonal(&d) * p.matrix() * 10f64.powf(e);
        let r = so3::project_to_rotation(&m);
        prop_assert!(r.is_ok(), "{:?} for {}", r, m);
        let r = r.unwrap();
        prop_assert!(within!("guarantees_total::project_to_rotation_accepts_valid:296", (r.matrix().transpose() * r.matrix() - Matrix3::identity()).norm(), 1e-14, false));
        if !flip {
            // The polar factor of a positive-determinant matrix is Q P.
            prop_assert!(within!("guarantees_total::project_to_rotation_accepts_valid:299", (r.matrix() - q.matrix() * p.matrix()).norm(), 1e-8, false));
        }
    }

    /// Invalid: a NaN/Inf entry; rank ≤ 1 (`u vᵀ`, zero).
    #[test]
    fn project_to_rotation_rejects_invalid(
        u in vec3(-5.0..5.0f64), v in vec3(-5.0..5.0f64), k in 0usize..9,
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ) {
        let mut m = Matrix3::identity();
        m[k] = bad;
        prop_assert_eq!(so3::project_to_rotation(&m), Err(GeometryError::NonFinite));
        prop_assert_eq!(so3::project_to_rotation(&(u * v.transpose())), Err(GeometryError::RankDeficient));
        prop_assert_eq!(so3::project_to_rotation(&Matrix3::zeros()), Err(GeometryError::RankDeficient));
    }

    /// Arbitrary 4×4 input to `Pose::from_homogeneous`.
    #[test]
    fn pose_from_homogeneous_on_arbitrary_input(m in prop_oneof![mat4(any_f64()), mat4(mostly_ordinary())]) {
        let lr = m[(3, 0)] == 0.0 && m[(3, 1)] == 0.0 && m[(3, 2)] == 0.0 && m[(3, 3)] == 1.0;
        let r = m.fixed_view::<3, 3>(0, 0).into_owned();
        match Pose::from_homogeneous(&m) {
            Ok(g) => {
                prop_assert!(lr && so3::rotation_from_matrix(&r).is_ok());
                prop_assert_eq!(g.to_homogeneous(), m);
            }
            Err(GeometryError::NonFinite) => prop_assert!(!all_finite(m.iter())),
            Err(GeometryError::BadLastRow) => prop_assert!(all_finite(m.iter()) && !lr),
            Err(e) => prop_assert_eq!(Err(e), so3::rotation_from_matrix(&r).map(|_| ())),
        }
    }

    /// Valid: `[[R, p], [0, 1]]` with any finite p (even 1e300).
    #[test]
    fn pose_from_homogeneous_accepts_valid(r in rotation(), p in vec3(finite_f64())) {
        let g = Pose::new(r, p);
        let m = g.to_homogeneous();
        prop_assert_eq!(Pose::from_homogeneous(&m), Ok(g));
    }

    /// Invalid: a non-finite entry anywhere; a last row other than [0 0 0 1];
    /// a non-orthogonal or reflected `R`.
    #[test]
    fn pose_from_homogeneous_rejects_invalid(
        r in rotation(), p in vec3(-5.0..5.0f64), k in 0usize..16,
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        j in 0usize..4, x in prop_oneof![-2.0..2.0f64, Just(-0.0), Just(5e-324)],
    ) {
        let m0 = Pose::new(r, p).to_homogeneous();
        let mut m = m0;
        m[k] = bad;
        prop_assert_eq!(Pose::from_homogeneous(&m), Err(GeometryError::NonFinite));
        let mut m = m0;
        let want = if j == 3 { 1.0 } else { 0.0 };
        m[(3, j)] = x;
        if x != want {
            prop_assert_eq!(Pose::from_homogeneous(&m), Err(GeometryError::BadLastRow));
        } else {
            prop_assert!(Pose::from_homogeneous(&m).is_ok());
        }
        let mut m = m0;
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(r.matrix() * 1.01));
        prop_assert!(matches!(Pose::from_homogeneous(&m), Err(GeometryError::NotOrthogonal { .. })), "scaled R accepted");
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-r.matrix()));
        prop_assert!(matches!(Pose::from_homogeneous(&m), Err(GeometryError::Reflection { .. })), "reflection accepted");
    }
}

// -------------------------------------------------------------- robot ----

/// The presets, their variants, and random valid 6-link tables (generic
/// chain: random DH geometry is never the UR5e pattern).
fn arms6() -> impl Strategy<Value = SerialArm<6>> {
    prop_oneof![
        Just(SerialArm::ur5e()),
        Just(SerialArm::ur5e().with_armature(&SVector::repeat(0.1))),
        Just(SerialArm::ur5e_seo2024()),
        Just(SerialArm::ur5e().without_closed_form()),
        proptest::array::uniform6(valid_link()).prop_map(|l| SerialArm::new(l).unwrap()),
    ]
}

fn state6() -> impl Strategy<Value = SVector<f64, 6>> {
    prop_oneof![
        1 => vec6(any_f64()),
        3 => vec6(mostly_ordinary()),
        2 => vec6(-PI..PI),
        1 => vec6(wide_finite()),
    ]
}

/// Every method of `SerialArm<N>` once, with the promises that hold for
/// every `N`.
fn drive_arm<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    k: usize,
    well_scaled: bool,
) -> Result<(), TestCaseError> {
    let t = JointTrig::new(q);
    prop_assert_eq!(t.get(k).is_some(), k < N);
    let _ = (arm.links(), arm.armature(), arm.uses_closed_form());
    let fk = arm.forward_kinematics(q);
    let jb = arm.body_jacobian(q);
    let (fk2, jb2) = arm.kinematics(q);
    let (fk3, jb3, jd3) = arm.kinematics_and_derivative(q, qd);
    let (fk4, jb4, jd4) = arm.kinematics_and_derivative_at(&t, qd);
    let (fk5, jb5) = arm.kinematics_at(&t);
    let jd = arm.body_jacobian_dot(q, qd);
    let (jb6, jd6) = arm.jacobian_and_derivative(q, qd);
    let id = arm.inverse_dynamics(q, qd, qdd);
    let idr = arm.inverse_dynamics_ref(q, qd, qdd, tau);
    let m = arm.mass_matrix(q);
    let c = arm.coriolis_matrix(q, qd);
    let g = arm.gravity(q);
    let ke = arm.kinetic_energy(q, qd);
    let pe = arm.potential_energy(q);
    let id_at = arm.inverse_dynamics_at(&t, qd, qdd);
    let idr_at = arm.inverse_dynamics_ref_at(&t, qd, qdd, tau);
    let (m_at, c_at, g_at) = (
        arm.mass_matrix_at(&t),
        arm.coriolis_matrix_at(&t, qd),
        arm.gravity_at(&t),
    );
    let fd = arm.forward_dynamics(q, qd, tau);
    let cs = arm.check_state(q, qd);
    // The shared-trigonometry variants are the same functions: identical
    // bits (NaN payloads aside). Pose/J_b from the combined passes agree
    // with the single ones to rounding (different evaluation orders).
    let same = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()))
    };
    // Normwise: each entry within 1e−12 of the largest entry (plus 1e−12).
    let close = |x: &[f64], y: &[f64]| {
        let scale = 1.0
            + x.iter()
                .chain(y)
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
        x.iter()
            .zip(y)
            .all(|(a, b)| (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-12 * scale)
    };
    prop_assert!(same(id.as_slice(), id_at.as_slice()));
    prop_assert!(same(idr.as_slice(), idr_at.as_slice()));
    prop_assert!(same(m.as_slice(), m_at.as_slice()));
    prop_assert!(same(c.as_slice(), c_at.as_slice()));
    prop_assert!(same(g.as_slice(), g_at.as_slice()));
    for (p, j) in [(&fk3, &jb3), (&fk4, &jb4), (&fk5, &jb5)] {
        prop_assert!(same(&pose_entries(p), &pose_entries(&fk2)));
        prop_assert!(same(j.as_slice(), jb2.as_slice()));
    }
    prop_assert!(same(jd3.as_slice(), jd4.as_slice()));
    prop_assert!(same(jb6.as_slice(), jb.as_slice()) && same(jd6.as_slice(), jd.as_slice()));
    // On tables of absurd scale (a link length of f64::MAX, say) one
    // evaluation order may overflow where the other does not: the claim is
    // for computations that stay finite.
    let finite_passes = [&jb, &jb2, &jd, &jd3].iter().all(|m| all_finite(m.iter()))
        && all_finite(pose_entries(&fk).iter())
        && all_finite(pose_entries(&fk2).iter());
    if moderate(q.iter()) && moderate(qd.iter()) && (well_scaled || finite_passes) {
        prop_assert!(
            close(&pose_entries(&fk), &pose_entries(&fk2)),
            "FK and kinematics() differ"
        );
        prop_assert!(
            close(jb.as_slice(), jb2.as_slice()),
            "body_jacobian and kinematics() differ"
        );
        let scale = 1.0 + qd.amax();
        prop_assert!(close((jd / scale).as_slice(), (jd3 / scale).as_slice()));
    }
    let finite_q = all_finite(q.iter());
    let finite_state = finite_q && all_finite(qd.iter());
    // check_state: Err exactly for a non-finite entry, naming the first one.
    match cs {
        Ok(()) => prop_assert!(finite_state),
        Err(RobotError::NonFinite { input, joint }) => {
            let (v, want) = if finite_q {
                (qd, StateInput::Velocity)
            } else {
                (q, StateInput::Position)
            };
            prop_assert_eq!(input, want);
            prop_assert_eq!(Some(joint), v.iter().position(|x| !x.is_finite()));
        }
        Err(e) => prop_assert!(false, "check_state: undocumented {:?}", e),
    }
    // forward_dynamics: typed error for non-finite input, Ok is finite.
    let all_in = finite_state && all_finite(tau.iter());
    match fd {
        Ok(a) => prop_assert!(all_in && all_finite(a.iter())),
        Err(RobotError::NonFinite { .. }) => prop_assert!(!all_in),
        Err(RobotError::Overflow) => prop_assert!(all_in),
        // Documented only for tables whose inertias span absurd ranges.
        Err(RobotError::SingularMassMatrix) => {
            prop_assert!(!well_scaled, "well-scaled model, M not SPD")
        }
        // Only the URDF loader returns it.
        Err(RobotError::Urdf(e)) => prop_assert!(false, "forward_dynamics: {}", e),
    }
    // Finite q: pose and J_b finite. Moderate velocities (≤ 1e100): every
    // dynamics output finite. (For tables of physical scale: presets and
    // `valid_link`, masses ≤ 20 kg, lengths ≤ 1 m.)
    if finite_q && well_scaled {
        prop_assert!(all_finite(pose_entries(&fk).iter()) && all_finite(jb.iter()));
        prop_assert!(all_finite(m.iter()) && all_finite(g.iter()) && pe.is_finite());
        if moderate(qd.iter()) && moderate(qdd.iter()) && moderate(tau.iter()) {
            prop_assert!(all_finite(jd.iter()) && all_finite(c.iter()) && ke.is_finite());
            prop_assert!(all_finite(id.iter()) && all_finite(idr.iter()));
        }
    }
    // NaN in → NaN out, never an all-finite answer: FK depends on every
    // joint, τ_k on q̈_k through M_kk > 0.
    if q.iter().any(|x| !x.is_finite()) {
        prop_assert!(has_nan(pose_entries(&fk).iter()));
    }
    if let Some(j) = qdd.iter().position(|x| x.is_nan()) {
        prop_assert!(id[j].is_nan());
    }
    Ok(())
}

proptest! {
    #![proptest_config(crate::common::config(1500))]

    #[test]
    fn serial_arm_methods_are_total(
        arm in arms6(), q in state6(), qd in state6(), qdd in state6(), tau in state6(), k in 0usize..9,
    ) {
        drive_arm(&arm, &q, &qd, &qdd, &tau, k, true)?;
        // Ur5eGeometry: detect on the arm's table, closed forms on any q.
        if let Some(geo) = Ur5eGeometry::detect(arm.links()) {
            let (r, p) = geo.forward_kinematics(&q);
            let j = geo.body_jacobian(&q);
            if all_finite(q.iter()) {
                prop_assert!(all_finite(r.iter()) && all_finite(p.iter()) && all_finite(j.iter()));
            } else {
                prop_assert!(has_nan(r.iter().chain(p.iter())));
            }
        }
    }

    /// Other joint counts (the chain is generic in N).
    #[test]
    fn serial_arms_of_other_sizes_are_total(
        l1 in proptest::array::uniform1(valid_link()),
        l3 in proptest::array::uniform3(valid_link()),
        l7 in proptest::array::uniform7(valid_link()),
        x in proptest::collection::vec(mostly_ordinary(), 28),
        k in 0usize..9,
    ) {
        let v = |o: usize| x[o..].to_vec();
        let a1 = SerialArm::new(l1).unwrap();
        let s1 = |o| SVector::<f64, 1>::from_column_slice(&v(o)[..1]);
        drive_arm(&a1, &s1(0), &s1(1), &s1(2), &s1(3), k, true)?;
        let a3 = SerialArm::new(l3).unwrap();
        let s3 = |o| SVector::<f64, 3>::from_column_slice(&v(o)[..3]);
        drive_arm(&a3, &s3(0), &s3(3), &s3(6), &s3(9), k, true)?;
        let a7 = SerialArm::new(l7).unwrap();
        let s7 = |o| SVector::<f64, 7>::from_column_slice(&v(o)[..7]);
        drive_arm(&a7, &s7(0), &s7(7), &s7(14), &s7(21), k, true)?;
        prop_assert!(Ur5eGeometry::detect(&l7).is_none() && Ur5eGeometry::detect(&l1).is_none());
    }

    /// Arbitrary link tables: `SerialArm::new` either builds an arm whose
    /// methods are total, or names the documented reason.
    #[test]
    fn serial_arm_new_on_arbitrary_tables(
        raw in proptest::collection::vec(any_f64(), 13),
        good in valid_link(), which in 0usize..2, q in state6(),
    ) {
        let r = |i: usize| raw[i];
        let bad = DhLink::new(r(0), r(1), r(2), r(3), [r(4), r(5), r(6)], [r(7), r(8), r(9), r(10), r(11), r(12)]);
        let mut links = [good; 6];
        links[which * 5] = bad;
        match SerialArm::new(links) {
            Ok(arm) => drive_arm(&arm, &q, &q, &q, &q, 0, false)?,
            Err(ModelError::NonFinite { link, .. }) => prop_assert_eq!(link, which * 5),
            Err(ModelError::NonPositiveMass { link, mass }) => prop_assert!(link == which * 5 && mass <= 0.0),
            Err(e) => {
                let link = match e {
                    ModelError::NonSymmetricInertia { link, .. }
                    | ModelError::NotPositiveDefinite { link, .. }
                    | ModelError::TriangleInequality { link } => link,
                    other => return Err(TestCaseError::fail(format!("undocumented {other:?}"))),
                };
                prop_assert_eq!(link, which * 5);
            }
        }
    }

    /// Valid tables are accepted (and the armature check accepts ≥ 0, −0.0).
    #[test]
    fn serial_arm_new_accepts_valid(
        links in proptest::array::uniform6(valid_link()),
        arm in vec6(prop_oneof![0.0..10.0f64, Just(-0.0), Just(0.0), Just(5e-324)]),
    ) {
        let a = SerialArm::new(links);
        prop_assert!(a.is_ok(), "{:?}", a.err());
        let a = a.unwrap().try_with_armature(&arm);
        prop_assert!(a.is_ok());
        prop_assert_eq!(*a.unwrap().armature(), arm);
    }

    /// Invalid tables: exactly one defect in one link gives its error.
    #[test]
    fn serial_arm_new_rejects_invalid(
        links in proptest::array::uniform6(valid_link()),
        k in 0usize..6, kind in 0usize..9, q in rotation(),
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        neg in prop_oneof![Just(0.0), Just(-0.0), -5.0..-1e-300f64],
        e in 1e-9..1.0f64, j in 0usize..6,
    ) {
        let mut t = links;
        let l = &mut t[k];
        let s = l.inertia.amax();
        let want = match kind {
            0 => { l.alpha = bad; ModelError::NonFinite { link: k, field: LinkField::Dh } }
            1 => { l.mass = bad; ModelError::NonFinite { link: k, field: LinkField::Mass } }
            2 => { l.com.y = bad; ModelError::NonFinite { link: k, field: LinkField::Com } }
            3 => { l.inertia[(2, 1)] = bad; ModelError::NonFinite { link: k, field: LinkField::Inertia } }
            4 => { l.mass = neg; ModelError::NonPositiveMass { link: k, mass: neg } }
            5 => {
                l.inertia[(0, 1)] += e * s;
                let asymmetry = (l.inertia - l.inertia.transpose()).amax();
                ModelError::NonSymmetricInertia { link: k, asymmetry }
            }
            6 | 7 => {
                // One principal moment ≤ 0 (the others positive).
                l.inertia = if kind == 6 {
                    with_eigenvalues(&q, [s, s, -e * s])
                } else {
                    Matrix3::from_diagonal(&Vector3::new(s, s, 0.0))
                };
                ModelError::NotPositiveDefinite { link: k, minor: 0.0 }
            }
            _ => {
                // λ₃ > λ₁ + λ₂ by a relative 1e−9 or more.
                l.inertia = with_eigenvalues(&q, [s, s, (2.0 + 2.0 * e) * s]);
                ModelError::TriangleInequality { link: k }
            }
        };
        let got = SerialArm::new(t);
        match (got, want) {
            (Err(ModelError::NotPositiveDefinite { link, minor }), ModelError::NotPositiveDefinite { .. }) => {
                prop_assert_eq!(link, k);
                prop_assert!(within!("guarantees_total::serial_arm_new_rejects_invalid:652", minor, 0.0, false));
            }
            (Err(ModelError::NonPositiveMass { link, mass }), ModelError::NonPositiveMass { .. }) => {
                prop_assert_eq!(link, k);
                prop_assert_eq!(mass.to_bits(), neg.to_bits());
            }
            (got, want) => prop_assert_eq!(got.map(|_| ()), Err(want)),
        }
        // Armature: negative or non-finite entries are named.
        let arm = SerialArm::new(links).unwrap();
        let mut a = SVector::<f64, 6>::repeat(0.1);
        a[j] = -e;
        prop_assert_eq!(arm.clone().try_with_armature(&a).map(|_| ()), Err(ModelError::NegativeArmature { link: j, value: -e }));
        a[j] = bad;
        prop_assert_eq!(arm.try_with_armature(&a).map(|_| ()), Err(ModelError::NonFinite { link: j, field: LinkField::Armature }));
    }
}

// ------------------------------------------------------------ control ----

fn gains() -> impl Strategy<Value = (Potential, Matrix6<f64>)> {
    (spd3(), spd3(), spd6(), spd6(), 0usize..5).prop_map(|(a, b, k6, kd, which)| {
        let p = match which {
            0 => Potential::lie_group(a, b),
            1 => Potential::lie_algebra(a, b),
            2 => Potential::lie_algebra_exact(a, b),
            3 => Potential::LieAlgebra { k_xi: k6 },
            _ => Potential::LieAlgebraExact { k_xi: k6 },
        };
        (p, kd)
    })
}

/// A controller with SPD gains and any of the opt-in settings, including
/// NaN, negative and infinite thresholds.
fn controller() -> impl Strategy<Value = Controller> {
    (
        gains(),
        proptest::option::of(any_f64()),
        proptest::option::of(any_f64()),
    )
        .prop_map(|((p, kd), fb, th)| {
            let mut c = Controller::new(p, kd).unwrap();
            if let Some(d) = fb {
                c = c.with_singularity_fallback(d);
            }
            if let Some(t) = th {
                c = c.with_conditioning_threshold(t);
            }
            c
        })
}

fn desired() -> impl Strategy<Value = Desired> {
    prop_oneof![
        1 => (any_pose(), any_vec6(), any_vec6()).prop_map(|(pose, velocity, acceleration)| Desired { pose, velocity, acceleration, wrench: Default::default() }),
        2 => (pose(), vec6(-2.0..2.0f64), vec6(-2.0..2.0f64)).prop_map(|(pose, velocity, acceleration)| Desired { pose, velocity, acceleration, wrench: Default::default() }),
        1 => pose().prop_map(Desired::at_rest),
    ]
}

fn desired_finite(d: &Desired) -> bool {
    all_finite(pose_entries(&d.pose).iter())
        && all_finite(d.velocity.iter())
        && all_finite(d.acceleration.iter())
}

proptest! {
    #![proptest_config(crate::common::config(2000))]

    /// Every `Controller` method on arbitrary states and desired motions.
    #[test]
    fn controller_methods_are_total(
        c in controller(), arm in arms6(), q in state6(), qd in state6(), d in desired(), h in any_pose(),
    ) {
        let finite_in = all_finite(q.iter()) && all_finite(qd.iter()) && desired_finite(&d);
        let step = c.step(&arm, &q, &qd, &d);
        let tau = c.torque(&arm, &q, &qd, &d);
        prop_assert_eq!(format!("{:?}", step.map(|s| s.tau)), format!("{:?}", tau));
        let v = c.lyapunov(&arm, &q, &qd, &d);
        let dr = c.dissipation_rate(&arm, &q, &qd, &d);
        let lr = c.lyapunov_rate(&arm, &q, &qd, &d);
        let _ = (c.potential(), c.kd(), c.potential_energy(&h, &d.pose), c.elastic_force(&h, &d.pose));
        match step {
            Ok(s) => {
                prop_assert!(finite_in);
                // "Never returns a NaN torque": every Ok torque is finite.
                prop_assert!(all_finite(s.tau.iter()));
                // Regulation needs no J_b⁻¹ and is never refused.
                if !s.fallback && !d.is_at_rest() {
                    prop_assert!(s.conditioning > 0.0);
                }
            }
            Err(ControlError::NonFiniteInput { .. }) => prop_assert!(!finite_in),
            Err(ControlError::IllConditionedJacobian { conditioning, det, threshold }) => {
                prop_assert!(finite_in);
                prop_assert!(conditioning.is_nan() || conditioning == 0.0 || conditioning < threshold,
                    "refused at conditioning {} ≥ threshold {}", conditioning, threshold);
                prop_assert!(det.is_nan() || conditioning.is_nan() || (det == 0.0) == (conditioning == 0.0));
            }
            Err(ControlError::NonFiniteTorque) => prop_assert!(finite_in),
            Err(ControlError::InvalidTarget(_)) => {
                prop_assert!(finite_in && gic::so3::rotation_from_matrix(d.pose.rotation().matrix()).is_err());
            }
            Err(e) => prop_assert!(false, "undocumented {:?}", e),
        }
        for r in [v, dr, lr] {
            match r {
                Ok(x) => prop_assert!(finite_in && x.is_finite(), "Ok({}) for finite_in = {}", x, finite_in),
                Err(ControlError::NonFiniteInput { .. }) => prop_assert!(!finite_in),
                Err(ControlError::InvalidTarget(_)) => {
                    prop_assert!(finite_in && gic::so3::rotation_from_matrix(d.pose.rotation().matrix()).is_err());
                }
                Err(ControlError::IllConditionedJacobian { .. } | ControlError::NonFiniteTorque) => prop_assert!(finite_in),
                Err(e) => prop_assert!(false, "undocumented {:?}", e),
            }
        }
        if let (Ok(x), true) = (dr, finite_in) {
            prop_assert!(x >= 0.0, "e_VᵀK_d e_V = {} < 0 for SPD K_d", x);
        }
    }

    /// The free functions of `gic::control` on arbitrary poses and gains;
    /// finite on proper poses with moderate gains; NaN in → NaN out.
    #[test]
    fn control_free_functions_are_total(
        g in prop_oneof![any_pose(), pose()], gd in prop_oneof![any_pose(), pose()],
        kp in prop_oneof![any_mat3(), spd3()], kr in prop_oneof![any_mat3(), spd3()],
        k6 in prop_oneof![any_mat6(), spd6()],
        v in any_vec6(), vd in any_vec6(), vdd in any_vec6(),
    ) {
        let s = [
            psi_so3(g.rotation(), gd.rotation()), psi_1(&g, &gd), psi_2(&g, &gd),
            p_1(&g, &gd, &kp, &kr), p_2(&g, &gd, &k6),
        ];
        let f = [f_g1(&g, &gd, &kp, &kr), f_g2(&g, &gd, &k6), f_g2_exact(&g, &gd, &k6),
            desired_velocity_star(&g, &gd, &vd), velocity_error(&g, &v, &gd, &vd),
            desired_acceleration_star(&g, &v, &gd, &vd, &vdd)];
        for p in [Potential::lie_group(kp, kr), Potential::LieAlgebra { k_xi: k6 }, Potential::LieAlgebraExact { k_xi: k6 }] {
            let e = p.energy(&g, &gd);
            let fo = p.force(&g, &gd);
            let r = p.rate(&g, &gd, &v);
            let proper = so3::rotation_from_matrix(g.rotation().matrix()).is_ok()
                && so3::rotation_from_matrix(gd.rotation().matrix()).is_ok();
            let ok_in = proper && moderate(g.translation().iter()) && moderate(gd.translation().iter())
                && moderate(kp.iter()) && moderate(kr.iter()) && moderate(k6.iter());
            if ok_in && g.translation().amax() < 1e50 && gd.translation().amax() < 1e50 {
                prop_assert!(e.is_finite() && all_finite(fo.iter()));
                if moderate(v.iter()) && v.amax() < 1e50 {
                    prop_assert!(r.is_finite());
                }
            }
        }
        let nan_pose = has_nan(pose_entries(&g).iter()) || has_nan(pose_entries(&gd).iter());
        if nan_pose {
            prop_assert!(s[1].is_nan() && s[2].is_nan(), "Ψ₁ = {}, Ψ₂ = {} for a NaN pose", s[1], s[2]);
        }
        let _ = f;
    }

    /// Valid gains are accepted for every potential.
    #[test]
    fn controller_new_accepts_valid((p, kd) in gains(), noise in -1e-14..1e-14f64) {
        // Symmetric to 1e−14 relative (within the documented 1e−12) is fine.
        let mut kd2 = kd;
        kd2[(0, 1)] += noise * kd.amax();
        let c = Controller::new(p, kd2);
        prop_assert!(c.is_ok(), "{:?}", c.err());
        let c = c.unwrap();
        prop_assert_eq!(c.kd(), &c.kd().transpose());
    }

    /// Invalid gains: non-finite, non-symmetric beyond 1e−12, or not
    /// positive definite (an eigenvalue ≤ 0); the error names the gain.
    #[test]
    fn controller_new_rejects_invalid(
        (p, kd) in gains(), which in 0usize..4, kind in 0usize..4, q in rotation(),
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        e in 1e-9..1.0f64, (i, j) in (0usize..3, 0usize..3),
    ) {
        let spoil3 = |k: Matrix3<f64>| -> Matrix3<f64> {
            let s = k.amax();
            match kind {
                0 => { let mut k = k; k[(i, j)] = bad; k }
                1 => { let mut k = k; k[(0, 2)] += e * s; k }
                2 => with_eigenvalues(&q, [s, s, -e * s]),
                // Exactly singular (a rotated zero eigenvalue is rounded).
                _ => Matrix3::from_diagonal(&Vector3::new(s, 0.0, s)),
            }
        };
        let spoil6 = |k: Matrix6<f64>| -> Matrix6<f64> {
            let mut k = k;
            let top = spoil3(k.fixed_view::<3, 3>(0, 0).into_owned());
            k.fixed_view_mut::<3, 3>(0, 0).copy_from(&top);
            k.fixed_view_mut::<3, 3>(0, 3).fill(0.0);
            k.fixed_view_mut::<3, 3>(3, 0).fill(0.0);
            k
        };
        let (pot, kd, gain) = match (which, p) {
            (0, Potential::LieGroup { kp, kr }) => (Potential::LieGroup { kp: spoil3(kp), kr }, kd, Gain::Kp),
            (1, Potential::LieGroup { kp, kr }) => (Potential::LieGroup { kp, kr: spoil3(kr) }, kd, Gain::KR),
            (0 | 1, Potential::LieAlgebra { k_xi }) => (Potential::LieAlgebra { k_xi: spoil6(k_xi) }, kd, Gain::Kb),
            (0 | 1, Potential::LieAlgebraExact { k_xi }) => (Potential::LieAlgebraExact { k_xi: spoil6(k_xi) }, kd, Gain::Kb),
            (_, p) => (p, spoil6(kd), Gain::Kd),
        };
        prop_assert_eq!(Controller::new(pot, kd).map(|_| ()).map_err(|e| match e { ControlError::BadGain { gain, .. } => Some(gain), _ => None }), Err(Some(gain)));
    }

    /// Arbitrary gain matrices: accepted only if finite, symmetric and SPD.
    #[test]
    fn controller_new_on_arbitrary_gains(kp in any_mat3(), kr in any_mat3(), kd in any_mat6()) {
        // The documented rule, written out: finite, symmetric to 1e−12
        // relative, and the symmetrised matrix Cholesky-factorable.
        fn valid<const N: usize>(k: &nalgebra::SMatrix<f64, N, N>) -> bool {
            all_finite(k.iter())
                && (k - k.transpose()).amax() <= 1e-12 * k.amax()
                && nalgebra::Cholesky::new((k + k.transpose()) * 0.5).is_some()
        }
        let first_bad = if !valid(&kp) {
            Some(Gain::Kp)
        } else if !valid(&kr) {
            Some(Gain::KR)
        } else if !valid(&kd) {
            Some(Gain::Kd)
        } else {
            None
        };
        match Controller::new(Potential::lie_group(kp, kr), kd) {
            Ok(c) => {
                prop_assert_eq!(first_bad, None);
                prop_assert!(nalgebra::Cholesky::new(*c.kd()).is_some());
            }
            Err(ControlError::BadGain { gain, .. }) => prop_assert_eq!(Some(gain), first_bad),
            Err(e) => prop_assert!(false, "undocumented {:?}", e),
        }
    }
}

// ---------------------------------------------------------------- sim ----

fn integrator() -> impl Strategy<Value = Integrator> {
    prop_oneof![
        any_f64().prop_map(|dt| Integrator::Rk4 { dt }),
        (any_f64(), any_f64()).prop_map(|(rtol, atol)| Integrator::DormandPrince { rtol, atol }),
    ]
}

fn timing() -> impl Strategy<Value = ControlTiming> {
    prop_oneof![
        Just(ControlTiming::Continuous),
        any_f64().prop_map(|period| ControlTiming::ZeroOrderHold { period }),
    ]
}

/// The documented acceptance rule of a `SimConfig`, written out
/// independently of the simulator's own check.
fn config_is_valid(c: &SimConfig) -> bool {
    let pos = |x: f64| x.is_finite() && x > 0.0;
    let count = |num: f64, den: f64| {
        let r = num / den;
        let n = r.round();
        r.is_finite() && n >= 1.0 && (r - n).abs() <= 1e-9 * n && n <= 1e9
    };
    let int_ok = match c.integrator {
        Integrator::Rk4 { dt } => pos(dt),
        Integrator::DormandPrince { rtol, atol } => pos(rtol) && pos(atol),
    };
    let timing_ok = match c.timing {
        ControlTiming::Continuous => true,
        ControlTiming::ZeroOrderHold { period } => pos(period) && count(c.sample_period, period),
    };
    pos(c.duration)
        && pos(c.sample_period)
        && int_ok
        && count(c.duration, c.sample_period)
        && timing_ok
}

/// Valid, short configurations (at most 3 samples of at most 10 ms).
fn valid_config() -> impl Strategy<Value = SimConfig> {
    (
        1u32..4,
        1e-3..1e-2f64,
        1u32..4,
        any::<bool>(),
        2e-3..1e-2f64,
        -9.0..-4.0f64,
    )
        .prop_map(|(n, sp, m, zoh, dt, tol)| SimConfig {
            duration: n as f64 * sp,
            sample_period: sp,
            timing: if zoh {
                ControlTiming::ZeroOrderHold {
                    period: sp / m as f64,
                }
            } else {
                ControlTiming::Continuous
            },
            integrator: if dt < 5e-3 {
                Integrator::Rk4 { dt }
            } else {
                Integrator::DormandPrince {
                    rtol: 10f64.powf(tol),
                    atol: 10f64.powf(tol),
                }
            },
        })
}

/// Configurations with exactly one documented defect.
fn invalid_config() -> impl Strategy<Value = SimConfig> {
    let bad = prop_oneof![proptest::sample::select(vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        -1e-3
    ]),];
    (valid_config(), 0usize..6, bad, 0.1..0.9f64).prop_map(|(mut c, which, x, frac)| {
        match which {
            0 => c.duration = x,
            1 => c.sample_period = x,
            2 => c.integrator = Integrator::Rk4 { dt: x },
            3 => {
                c.integrator = Integrator::DormandPrince {
                    rtol: x,
                    atol: 1e-6,
                }
            }
            4 => c.timing = ControlTiming::ZeroOrderHold { period: x },
            // Not an integer number of samples / periods.
            _ => {
                if frac < 0.5 {
                    c.duration = c.sample_period * (1.0 + frac)
                } else {
                    c.timing = ControlTiming::ZeroOrderHold {
                        period: c.sample_period / (1.0 + frac),
                    }
                }
            }
        }
        c
    })
}

/// A run of `simulate_arm` from `q0` (default plant: divergence bounds
/// 50 rad/s, 1e5 N·m): `Ok` exactly for a valid configuration, with every
/// sample finite and within the bounds; every error is one the documented
/// rules allow, named, at a time inside the run.
fn check_recording(
    r: &Result<Recording, SimError>,
    cfg: &SimConfig,
    q0: &SVector<f64, 6>,
) -> Result<(), TestCaseError> {
    let in_run = |t: f64| (0.0..=cfg.duration * (1.0 + 1e-12)).contains(&t);
    match r {
        Ok(rec) => {
            prop_assert!(config_is_valid(cfg));
            prop_assert_eq!(
                rec.samples.len() as f64,
                (cfg.duration / cfg.sample_period).round() + 1.0
            );
            for s in &rec.samples {
                prop_assert!(
                    all_finite(s.tau.iter()) && all_finite(s.q.iter()) && all_finite(s.qd.iter())
                );
                prop_assert!(
                    s.qd.amax() <= DEFAULT_MAX_JOINT_SPEED && s.tau.amax() <= DEFAULT_MAX_TORQUE
                );
                prop_assert_eq!(s.applied, s.tau);
            }
            let _ = rec.lyapunov_residual();
        }
        Err(SimError::InvalidConfig(_)) => prop_assert!(!config_is_valid(cfg)),
        Err(e) => {
            prop_assert!(config_is_valid(cfg), "{:?}", e);
            prop_assert!(e.time().is_some_and(in_run), "{:?}", e);
            match *e {
                SimError::Diverged {
                    quantity,
                    joint,
                    value,
                    bound,
                    ..
                } => {
                    let want = match quantity {
                        Divergence::JointSpeed => DEFAULT_MAX_JOINT_SPEED,
                        Divergence::Torque => DEFAULT_MAX_TORQUE,
                    };
                    prop_assert_eq!(bound, want);
                    prop_assert!(
                        joint < 6 && (!value.is_finite() || value.abs() > bound),
                        "{:?}",
                        e
                    );
                }
                // q̇ is checked before the controller runs, and the integrators
                // never hand a non-finite q to the right-hand side: only a
                // non-finite q₀ reaches the controller's input check.
                SimError::Control {
                    t,
                    error: ControlError::NonFiniteInput { .. },
                } => {
                    prop_assert!(t == 0.0 && !all_finite(q0.iter()), "{:?}", e);
                }
                SimError::Control {
                    error:
                        ControlError::IllConditionedJacobian { .. } | ControlError::NonFiniteTorque,
                    ..
                } => {}
                // Finite τ within the bound on a preset arm: forward dynamics
                // can only refuse a non-finite stage state.
                SimError::Robot {
                    error: RobotError::NonFinite { .. } | RobotError::Overflow,
                    ..
                } => {}
                SimError::StepSizeTooSmall { .. } | SimError::MaxStepsExceeded { .. } => {
                    prop_assert!(
                        matches!(cfg.integrator, Integrator::DormandPrince { .. }),
                        "{:?}",
                        e
                    )
                }
                SimError::NonFinite { .. } => {
                    prop_assert!(matches!(cfg.integrator, Integrator::Rk4 { .. }), "{:?}", e)
                }
                _ => prop_assert!(false, "undocumented {:?}", e),
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(crate::common::config(300))]

    /// Arbitrary configurations and start states: `simulate_arm` refuses
    /// exactly the configurations the rule forbids, and every recorded
    /// sample of a run is finite.
    #[test]
    fn simulate_arm_on_arbitrary_config(
        duration in any_f64(), sample_period in any_f64(), integrator in integrator(), timing in timing(),
        q0 in state6(), qd0 in state6(), c in controller(),
    ) {
        let cfg = SimConfig { duration, sample_period, integrator, timing };
        // Only cheap runs are actually integrated.
        let cheap = !config_is_valid(&cfg) || (duration / sample_period <= 3.0 && sample_period <= 0.01
            && match integrator { Integrator::Rk4 { dt } => sample_period / dt <= 10.0, Integrator::DormandPrince { rtol, atol } => rtol.min(atol) >= 1e-9 }
            && match timing { ControlTiming::ZeroOrderHold { period } => sample_period / period <= 10.0, ControlTiming::Continuous => true });
        if cheap {
            let arm = SerialArm::ur5e();
            let r = simulate_arm(&arm, &c, &paper::regulation(&arm), &q0, &qd0, &cfg);
            check_recording(&r, &cfg, &q0)?;
        }
    }

    #[test]
    fn sim_config_accepts_valid(cfg in valid_config(), c in controller()) {
        prop_assert!(config_is_valid(&cfg));
        let arm = SerialArm::ur5e().with_armature(&SVector::repeat(0.1));
        let r = simulate_arm(&arm, &c, &paper::tracking_trajectory(&arm), &paper::q0(), &SVector::zeros(), &cfg);
        prop_assert!(!matches!(r, Err(SimError::InvalidConfig(_))), "{:?}", r.err());
        check_recording(&r, &cfg, &paper::q0())?;
        let body = RigidBody::new(Matrix6::identity()).unwrap();
        let rb = simulate_rigid_body(&body, &FreeMotion { body }, &Pose::identity(), &Vector6::repeat(0.1), &cfg);
        prop_assert!(rb.is_ok(), "{:?}", rb.err());
    }

    #[test]
    fn sim_config_rejects_invalid(cfg in invalid_config(), c in controller()) {
        prop_assert!(!config_is_valid(&cfg));
        let arm = SerialArm::ur5e();
        let r = simulate_arm(&arm, &c, &paper::regulation(&arm), &paper::q0(), &SVector::zeros(), &cfg);
        prop_assert!(matches!(r, Err(SimError::InvalidConfig(_))), "{:?}", r.as_ref().map(|_| ()));
        let body = RigidBody::new(Matrix6::identity()).unwrap();
        let rb = simulate_rigid_body(&body, &FreeMotion { body }, &Pose::identity(), &Vector6::zeros(), &cfg);
        prop_assert!(matches!(rb, Err(SimError::InvalidConfig(_))));
    }
}

proptest! {
    #![proptest_config(crate::common::config(300))]

    /// Arbitrary plant fields on a short held run (seo2024 table as the plant
    /// of an official-UR5e-with-armature model): `InvalidConfig` exactly when
    /// the documented rule fails (a torque limit not finite > 0, a bound NaN
    /// or ≤ 0); otherwise every sample's applied torque is
    /// `Plant::applied_torque`, within ±limit, the state and command within
    /// the bounds, and every error is a named one at a time inside the run.
    #[test]
    fn simulate_arm_on_arbitrary_plant(
        limits in proptest::option::of(prop_oneof![4 => vec6(0.5..300.0f64), 1 => vec6(any_f64())]),
        speed in prop_oneof![4 => 0.01..100.0f64, 1 => any_f64()],
        torque in prop_oneof![4 => 10.0..1e6f64, 1 => any_f64()],
        gravity_compensation in any::<bool>(),
        qd0 in vec6(-2.0..2.0f64),
        c in prop_oneof![controller(), (0usize..3).prop_map(|i| paper::controllers().unwrap()[i].1)],
    ) {
        let model = SerialArm::ur5e().with_armature(&SVector::repeat(0.1));
        let truth = SerialArm::ur5e_seo2024();
        let plant = Plant {
            arm: &truth,
            torque_limits: limits,
            gravity_compensation: if gravity_compensation {
                GravityCompensation::Declared
            } else {
                GravityCompensation::Off
            },
            max_joint_speed: speed,
            max_torque: torque,
            ..Plant::new(&truth)
        };
        let valid = limits.is_none_or(|l| l.iter().all(|x| x.is_finite() && *x > 0.0))
            && speed > 0.0
            && torque > 0.0;
        prop_assert_eq!(plant.validate().is_ok(), valid);
        let cfg = SimConfig {
            duration: 0.01,
            sample_period: 0.005,
            integrator: Integrator::DormandPrince { rtol: 1e-6, atol: 1e-8 },
            timing: ControlTiming::ZeroOrderHold { period: 1e-3 },
        };
        let r = simulate_arm_on(&plant, &model, &c, &paper::regulation(&model), &paper::q0(), &qd0, &cfg);
        match r {
            Err(SimError::InvalidConfig(_)) => prop_assert!(!valid),
            Ok(rec) => {
                prop_assert!(valid);
                prop_assert_eq!(rec.samples.len(), 3);
                for s in &rec.samples {
                    prop_assert_eq!(s.applied, plant.applied_torque(&model, &s.q, &s.tau));
                    if let Some(l) = limits {
                        prop_assert!((0..6).all(|j| s.applied[j].abs() <= l[j]));
                    }
                    prop_assert!(s.qd.amax() <= speed && s.tau.amax() <= torque);
                }
            }
            Err(e) => {
                prop_assert!(valid, "{:?}", e);
                prop_assert!(e.time().is_some_and(|t| (0.0..=cfg.duration).contains(&t)), "{:?}", e);
                match e {
                    SimError::Diverged { quantity, joint, value, bound, .. } => {
                        let want = match quantity {
                            Divergence::JointSpeed => speed,
                            Divergence::Torque => torque,
                        };
                        prop_assert_eq!(bound, want);
                        prop_assert!(joint < 6 && (!value.is_finite() || value.abs() > bound), "{:?}", e);
                    }
                    SimError::Control {
                        error: ControlError::IllConditionedJacobian { .. } | ControlError::NonFiniteTorque,
                        ..
                    }
                    | SimError::StepSizeTooSmall { .. }
                    | SimError::MaxStepsExceeded { .. } => {}
                    _ => prop_assert!(false, "undocumented {:?}", e),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(crate::common::config(1500))]

    /// Rigid body: constructors reject exactly non-finite, non-symmetric or
    /// non-SPD inertias; methods never panic; the GIC wrench law and the
    /// trajectories are total.
    #[test]
    fn rigid_body_and_trajectories_are_total(
        m in prop_oneof![any_mat6(), spd6()], mass in any_f64(), com in any_vec3(), ic in prop_oneof![any_mat3(), spd3()],
        v in any_vec6(), w in any_vec6(), g in any_pose(), t in any_f64(), dur in any_f64(),
        a in pose(), b in pose(), c in controller(),
    ) {
        match RigidBody::new(m) {
            Ok(body) => {
                prop_assert!(all_finite(m.iter()));
                prop_assert!(nalgebra::Cholesky::new(*body.inertia()).is_some());
                let _ = (body.acceleration(&v, &w), body.kinetic_energy(&v), body.spatial_momentum(&g, &v), body.coriolis(&v));
                let fm = FreeMotion { body };
                let _ = (fm.wrench(t, &g, &v), fm.storage(t, &g, &v), fm.dissipation_rate(t, &g, &v));
            }
            Err(SimError::InvalidConfig(_)) => {
                // Refused only if the documented rule fails.
                let ok = all_finite(m.iter())
                    && (m - m.transpose()).amax() <= 1e-12 * m.amax()
                    && nalgebra::Cholesky::new((m + m.transpose()) * 0.5).is_some();
                prop_assert!(!ok, "valid inertia refused: {}", m);
            }
            Err(e) => prop_assert!(false, "undocumented {:?}", e),
        }
        let _ = RigidBody::from_mass_properties(mass, com, ic);
        let cp = ConstantPose::new(g);
        let cd = cp.desired(t);
        prop_assert!(pose_entries(&cd.pose).iter().zip(pose_entries(&g).iter()).all(|(a, b)| a.to_bits() == b.to_bits()));
        prop_assert!(cd.velocity == Vector6::zeros() && cd.acceleration == Vector6::zeros());
        match PaperCubic::new(a, b, dur) {
            Ok(pc) => {
                prop_assert!(dur.is_finite() && dur > 0.0);
                let (s, sd, sdd) = pc.time_scaling(t);
                let d = pc.desired(t);
                let _ = (pc.rotation_axis_angle(), pc.duration());
                if t.is_nan() {
                    prop_assert!(s.is_nan() && sd.is_nan() && sdd.is_nan());
                } else if dur >= 1e-100 {
                    prop_assert!((0.0..=1.0).contains(&s) && sd.is_finite() && sdd.is_finite());
                    prop_assert!(desired_finite(&d));
                }
                let law = RigidBodyGic { body: RigidBody::new(Matrix6::identity()).unwrap(), controller: &c, trajectory: &pc };
                let _ = (law.wrench(t, &g, &v), law.storage(t, &g, &v), law.dissipation_rate(t, &g, &v), law.velocity_error(t, &g, &v));
            }
            Err(SimError::InvalidConfig(_)) => prop_assert!(!(dur.is_finite() && dur > 0.0)),
            Err(e) => prop_assert!(false, "undocumented {:?}", e),
        }
    }

    /// Valid mass properties are accepted, invalid ones refused.
    #[test]
    fn rigid_body_accepts_valid_rejects_invalid(
        mass in 1e-3..1e3f64, com in vec3(-1.0..1.0f64), ic in spd3(), q in rotation(),
        bad in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        e in 1e-9..1.0f64, kind in 0usize..3,
    ) {
        prop_assert!(RigidBody::from_mass_properties(mass, com, ic).is_ok());
        let m = *RigidBody::from_mass_properties(mass, com, ic).unwrap().inertia();
        let s = m.amax();
        let broken = match kind {
            0 => { let mut b = m; b[(4, 1)] = bad; b }
            1 => { let mut b = m; b[(0, 5)] += e * s; b }
            _ => {
                let mut b = Matrix6::identity() * s;
                b.fixed_view_mut::<3, 3>(3, 3).copy_from(&with_eigenvalues(&q, [s, -e * s, s]));
                b
            }
        };
        prop_assert!(matches!(RigidBody::new(broken), Err(SimError::InvalidConfig(_))));
        prop_assert!(matches!(RigidBody::from_mass_properties(-mass, com, ic), Err(SimError::InvalidConfig(_))));
    }

    /// The integrators on arbitrary intervals, options and right-hand sides
    /// (linear, NaN-producing, erroring): typed errors, finite Ok states.
    #[test]
    fn integrators_are_total(
        t0 in any_f64(), t1 in any_f64(), y0 in vec3(any_f64()), steps in 0usize..50,
        rtol in any_f64(), atol in any_f64(), h_min in any_f64(), h_max in any_f64(),
        max_steps in 0usize..2000, h_init in proptest::option::of(any_f64()), kind in 0usize..3, lam in -50.0..50.0f64,
    ) {
        let mut f = |_t: f64, y: &SVector<f64, 3>| -> Result<SVector<f64, 3>, SimError> {
            match kind {
                0 => Ok(y * lam),
                1 => Ok(y.map(|x| if x.abs() > 1.5 { f64::NAN } else { x + 1.0 })),
                _ => Err(SimError::NonFinite { t: -1.0 }),
            }
        };
        let h = t1 - t0;
        if let Ok(y) = rk4_step(&mut f, t0, &y0, h) {
            prop_assert!(all_finite(y.iter()));
        }
        let calls = std::cell::Cell::new(0usize);
        let mut counted = |t: f64, y: &SVector<f64, 3>| {
            calls.set(calls.get() + 1);
            f(t, y)
        };
        match rk4(&mut counted, t0, t1, &y0, steps) {
            // Exactly `steps` steps of four evaluations.
            Ok(y) => prop_assert!(steps >= 1 && all_finite(y.iter()) && calls.get() == 4 * steps),
            Err(SimError::InvalidConfig(_)) => prop_assert!(steps == 0 || !(t1 - t0).is_finite()),
            Err(_) => prop_assert!(calls.get() <= 4 * steps),
        }
        let mut o = Dopri5Options::new(rtol, atol);
        o.h_min = h_min;
        o.h_max = h_max;
        o.max_steps = max_steps;
        match dopri5(&mut f, t0, t1, &y0, &o, h_init) {
            Ok((y, st)) => {
                prop_assert!(all_finite(y.iter()) && t1 > t0);
                prop_assert!(st.accepted + st.rejected <= max_steps);
            }
            Err(SimError::MaxStepsExceeded { steps, .. }) => prop_assert_eq!(steps, max_steps),
            Err(_) => {}
        }
    }
}

// -------------------------------------------------- paper and errors ----

/// The paper module's constructors and every error's `Display` and
/// `std::error::Error` (compile-time: `Box<dyn Error>` from each type).
#[test]
fn paper_setup_and_error_displays() {
    let arm = SerialArm::ur5e();
    let _ = (
        paper::q0(),
        paper::regulation_target(&arm),
        paper::regulation(&arm),
        paper::gains(),
    );
    let _ = paper::tracking_trajectory(&arm).desired(0.5);
    assert!(paper::controllers().is_ok() && paper::controllers_with_fallback().is_ok());
    let cfg = paper::sim_config();
    assert!(config_is_valid(&cfg));
    let empty: Recording = Recording {
        samples: vec![],
        range_stops: vec![],
    };
    assert_eq!(empty.lyapunov_residual(), 0.0);
    let errors: Vec<Box<dyn std::error::Error>> = vec![
        Box::new(GeometryError::NonFinite),
        Box::new(GeometryError::NotOrthogonal {
            deviation: f64::NAN,
        }),
        Box::new(GeometryError::Reflection { det: -1.0 }),
        Box::new(GeometryError::BadLastRow),
        Box::new(GeometryError::RankDeficient),
        Box::new(ModelError::NonFinite {
            link: 0,
            field: LinkField::Armature,
        }),
        Box::new(ModelError::NonPositiveMass {
            link: 1,
            mass: -0.0,
        }),
        Box::new(ModelError::NonSymmetricInertia {
            link: 2,
            asymmetry: f64::INFINITY,
        }),
        Box::new(ModelError::NotPositiveDefinite {
            link: 3,
            minor: f64::NAN,
        }),
        Box::new(ModelError::TriangleInequality { link: 4 }),
        Box::new(ModelError::NegativeArmature {
            link: 5,
            value: -1e300,
        }),
        Box::new(RobotError::NonFinite {
            input: StateInput::Acceleration,
            joint: 9,
        }),
        Box::new(RobotError::SingularMassMatrix),
        Box::new(RobotError::Overflow),
        Box::new(ControlError::BadGain {
            gain: Gain::Kd,
            defect: gic::control::GainDefect::NotPositive {
                lambda_min: -1.0,
                semidefinite: false,
            },
        }),
        Box::new(ControlError::NonFiniteInput {
            input: gic::control::ControlInput::Velocity,
            index: 2,
            value: f64::NAN,
        }),
        Box::new(ControlError::IllConditionedJacobian {
            conditioning: f64::NAN,
            det: -0.0,
            threshold: 1e-8,
        }),
        Box::new(ControlError::NonFiniteTorque),
        Box::new(SimError::InvalidConfig("x")),
        Box::new(SimError::StepSizeTooSmall {
            t: f64::NAN,
            h: 5e-324,
        }),
        Box::new(SimError::MaxStepsExceeded {
            t: 1.0,
            steps: usize::MAX,
        }),
        Box::new(SimError::NonFinite { t: f64::INFINITY }),
        Box::new(SimError::Control {
            t: f64::NAN,
            error: ControlError::NonFiniteInput {
                input: gic::control::ControlInput::Position,
                index: 0,
                value: f64::INFINITY,
            },
        }),
        Box::new(SimError::Robot {
            t: -0.0,
            error: RobotError::Overflow,
        }),
        Box::new(SimError::Diverged {
            t: f64::INFINITY,
            quantity: Divergence::Torque,
            joint: usize::MAX,
            value: f64::NAN,
            bound: f64::INFINITY,
        }),
    ];
    for e in &errors {
        assert!(!e.to_string().is_empty());
    }
    assert!(errors[22].source().is_some() && errors[23].source().is_some());
    assert!(errors[24].source().is_none());
    let _ = Rotation3::<f64>::identity();
}

// ------------------------------------------ regressions of fixed bugs ----

/// Found by `project_to_rotation_on_arbitrary_input`: an entry near
/// `f64::MAX` overflowed inside the SVD and an `Ok` "rotation" came back
/// far from orthogonal. Fixed by scaling the largest entry to 1 first.
#[test]
fn regression_project_to_rotation_huge_and_tiny_entries() {
    let tiny = f64::MIN_POSITIVE;
    let m = Matrix3::new(
        0.0,
        tiny,
        -7.919042506391698,
        -7.623393554573748,
        tiny,
        tiny,
        f64::MAX,
        tiny,
        0.0,
    );
    // Relative to its largest entry this matrix has σ₂/σ₁ ≈ 4e−308: rank 1.
    assert_eq!(
        so3::project_to_rotation(&m),
        Err(GeometryError::RankDeficient)
    );
    // Full rank with entries near f64::MAX: a proper rotation.
    let big = Matrix3::new(
        0.0,
        f64::MAX,
        0.0,
        f64::MAX / 2.0,
        0.0,
        0.0,
        0.0,
        0.0,
        f64::MAX / 4.0,
    );
    let q = *so3::project_to_rotation(&big).unwrap().matrix();
    assert!((q.transpose() * q - Matrix3::identity()).norm() <= 1e-14);
    assert!((q.determinant() - 1.0).abs() <= 1e-14);
    // Scale invariance at both ends of the range.
    let base = so3::exp(&Vector3::new(0.3, -1.1, 0.7)).matrix()
        * Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0));
    let want = so3::project_to_rotation(&base).unwrap();
    for s in [1e300, 1e-300, 1e307, 1e-307] {
        let got = so3::project_to_rotation(&(base * s)).unwrap();
        assert!((got.matrix() - want.matrix()).norm() <= 1e-14, "scale {s}");
    }
}

/// Found by `controller_methods_are_total`: finite but huge `q̇` made
/// `dissipation_rate` and `lyapunov_rate` return `Ok(inf)`. They now
/// return `ControlError::NonFiniteTorque`, as `lyapunov` already did.
#[test]
fn regression_rates_overflow_is_an_error() {
    let arm = SerialArm::ur5e();
    let [(_, c), _, _] = paper::controllers().unwrap();
    let d = Desired::at_rest(paper::regulation_target(&arm));
    let qd = SVector::<f64, 6>::repeat(1e200);
    assert_eq!(
        c.dissipation_rate(&arm, &paper::q0(), &qd, &d),
        Err(ControlError::NonFiniteTorque)
    );
    assert_eq!(
        c.lyapunov_rate(&arm, &paper::q0(), &qd, &d),
        Err(ControlError::NonFiniteTorque)
    );
    assert_eq!(
        c.lyapunov(&arm, &paper::q0(), &qd, &d),
        Err(ControlError::NonFiniteTorque)
    );
    // Ordinary inputs still give finite values.
    let qd = SVector::<f64, 6>::repeat(0.1);
    assert!(c
        .dissipation_rate(&arm, &paper::q0(), &qd, &d)
        .unwrap()
        .is_finite());
}
