//! A payload on the last link, checked against computations that never
//! touch the library's inertia code:
//!
//! - kinetic energy: `½q̇ᵀM(q)q̇` with the payload minus without it equals the
//!   payload's own `½m|v_c|² + ½ωᵀI_cω`, from the flange twist
//!   `[v; ω] = J_b q̇` (`v_c = v + ω × c`);
//! - gravity: `G` with minus without equals the gradient (central
//!   differences in `q`) of the payload's potential `m g z_c(q)`, `z_c` the
//!   height of `FK_flange(q)·c`;
//! - the rigid-body composition rule done by hand (composite mass, centre of
//!   mass and inertia about it, parallel-axis theorem) in a plain link table;
//! - `τ = M q̈ + C q̇ + G`, `C` Christoffel, and `forward_dynamics` inverting
//!   the RNEA, with a payload, on the UR5e and a general 4-joint arm;
//! - `with_payload`'s errors name the bad input.

use gic::robot::{DhLink, LinkField, ModelError, PayloadDefect, SerialArm, GRAVITY};
use gic::se3::Pose;
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3, Vector6};
use proptest::prelude::*;

use crate::robot_common;
use robot_common::joints;

type V4 = SVector<f64, 4>;

fn velocities() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from)
}

/// A physical payload: mass 0.05–8 kg, COM within 0.25 m of the flange,
/// inertia `R diag(λ) Rᵀ` with principal moments obeying the triangle
/// inequality (built from a box's `m(b² + c²)/12`, …).
fn payloads() -> impl Strategy<Value = (f64, Vector3<f64>, Matrix3<f64>)> {
    (
        0.05f64..8.0,
        prop::array::uniform3(-0.25f64..0.25),
        prop::array::uniform3(0.0f64..0.3),
        prop::array::uniform3(-3.2f64..3.2),
    )
        .prop_map(|(m, c, [x, y, z], [r, p, w])| {
            let d = Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) * (m / 12.0);
            let rot = Rotation3::from_euler_angles(r, p, w);
            let i = rot * Matrix3::from_diagonal(&d) * rot.transpose();
            (m, Vector3::from(c), (i + i.transpose()) * 0.5)
        })
}

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

/// The general 4-joint arm of robot_generic.rs (arbitrary twists).
fn arm4() -> SerialArm<4> {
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
            0.4,
            0.4,
            [0.0, 0.01, 0.03],
            [0.001, 0.0, 0.0, 0.0012, 0.0, 0.0009],
        ),
    ])
    .unwrap()
    .with_armature(&V4::new(0.05, 0.0, 0.02, 0.01))
}

/// Checks the identities of the matrix form on an arm with a payload.
fn check_identities<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
) -> Result<(), TestCaseError> {
    let m = arm.mass_matrix(q);
    let c = arm.coriolis_matrix(q, qd);
    let g = arm.gravity(q);
    let scale = (m * qdd).amax() + (c * qd).amax() + g.amax();
    let tau = arm.inverse_dynamics(q, qd, qdd);
    let err = (tau - (m * qdd + c * qd + g)).amax();
    prop_assert!(
        within!(
            "robot_payload::check_identities:105",
            err,
            1e-12 * scale.max(1.0),
            false
        ),
        "RNEA vs M q̈ + C q̇ + G: {err:e}"
    );
    let taur = arm.inverse_dynamics_ref(q, qd, qdd, qd);
    let err = (taur - (m * qd + c * qdd + g)).amax();
    prop_assert!(
        within!(
            "robot_payload::check_identities:111",
            err,
            1e-12 * scale.max(1.0),
            false
        ),
        "Slotine–Li: {err:e}"
    );
    prop_assert!(m.cholesky().is_some());
    // C is the Christoffel matrix of M.
    let h = 1e-6;
    let dm: [SMatrix<f64, N, N>; N] = core::array::from_fn(|k| {
        let mut qp = *q;
        qp[k] += h;
        let mut qm = *q;
        qm[k] -= h;
        (arm.mass_matrix(&qp) - arm.mass_matrix(&qm)) / (2.0 * h)
    });
    let gamma = SMatrix::<f64, N, N>::from_fn(|i, j| {
        (0..N)
            .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
            .sum()
    });
    let err = (c - gamma).amax();
    prop_assert!(
        within!(
            "robot_payload::check_identities:128",
            err,
            1e-7 * (1.0 + c.amax()),
            false
        ),
        "C vs Christoffel: {err:e}"
    );
    let t = arm.kinetic_energy(q, qd);
    prop_assert!(within!(
        "robot_payload::check_identities:130",
        (t - 0.5 * qd.dot(&(m * qd))).abs(),
        1e-13 * (1.0 + t),
        false
    ));
    let back = arm.forward_dynamics(q, qd, &tau).unwrap();
    prop_assert!(within!(
        "robot_payload::check_identities:132",
        (back - qdd).amax(),
        1e-9 * (1.0 + qdd.amax()),
        false
    ));
    Ok(())
}

/// The payload's own kinetic energy from the flange twist `[v; ω] = J_b q̇`
/// (flange frame): `½m|v + ω × c|² + ½ωᵀI_cω`.
fn payload_kinetic<const N: usize>(
    bare: &SerialArm<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    (m, c, i): &(f64, Vector3<f64>, Matrix3<f64>),
) -> f64 {
    let tw = bare.body_jacobian(q) * qd;
    let v = Vector3::new(tw[0], tw[1], tw[2]);
    let w = Vector3::new(tw[3], tw[4], tw[5]);
    let vc = v + w.cross(c);
    0.5 * m * vc.norm_squared() + 0.5 * w.dot(&(i * w))
}

/// The payload's potential `m g z_c(q)`, `z_c` the base-frame height of its
/// centre of mass `FK_flange(q) · c`.
fn payload_potential<const N: usize>(
    bare: &SerialArm<N>,
    q: &SVector<f64, N>,
    (m, c, _): &(f64, Vector3<f64>, Matrix3<f64>),
) -> f64 {
    let g = bare.forward_kinematics(q);
    m * GRAVITY * (g.rotation() * c + g.translation()).z
}

fn tool() -> Pose {
    Pose::new(
        Rotation3::from_euler_angles(0.3, -1.1, 2.0),
        Vector3::new(0.1, 0.05, 0.2),
    )
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// `½q̇ᵀM_p q̇ − ½q̇ᵀM q̇` is the payload's own kinetic energy, to 1e−13
    /// of the arm's (also with a tool set: `com` stays in the flange frame).
    #[test]
    fn payload_kinetic_energy_is_the_bodys_own(q in joints(), qd in velocities(), p in payloads()) {
        let bare = ur5e();
        for with in [
            bare.clone().with_payload(p.0, p.1, p.2).unwrap(),
            bare.clone().with_tool(tool()).with_payload(p.0, p.1, p.2).unwrap(),
        ] {
            let ke = |a: &SerialArm<6>| 0.5 * qd.dot(&(a.mass_matrix(&q) * qd));
            let (with_ke, bare_ke) = (ke(&with), ke(&bare));
            let want = payload_kinetic(&bare, &q, &qd, &p);
            let err = ((with_ke - bare_ke) - want).abs();
            prop_assert!(within!("robot_payload::payload_kinetic_energy_is_the_bodys_own:185", err, 1e-13 * (1.0 + with_ke), false), "ΔT {:e} vs {want:e}: {err:e}", with_ke - bare_ke);
            // The body-twist energy agrees too.
            let err = (with.kinetic_energy(&q, &qd) - bare.kinetic_energy(&q, &qd) - want).abs();
            prop_assert!(within!("robot_payload::payload_kinetic_energy_is_the_bodys_own:188", err, 1e-13 * (1.0 + with_ke), false), "{err:e}");
        }
    }

    /// `G_p − G = ∂(m g z_c)/∂q` (central differences, h = 1e−6, error
    /// O(h²)), and `U_p − U = m g z_c` directly.
    #[test]
    fn payload_gravity_is_gradient_of_its_potential(q in joints(), p in payloads()) {
        let bare = ur5e();
        let with = bare.clone().with_payload(p.0, p.1, p.2).unwrap();
        let dg = with.gravity(&q) - bare.gravity(&q);
        let h = 1e-6;
        for i in 0..6 {
            let mut qp = q;
            qp[i] += h;
            let mut qm = q;
            qm[i] -= h;
            let fd = (payload_potential(&bare, &qp, &p) - payload_potential(&bare, &qm, &p)) / (2.0 * h);
            prop_assert!(within!("robot_payload::payload_gravity_is_gradient_of_its_potential:206", (dg[i] - fd).abs(), 1e-7 * (1.0 + p.0), false), "joint {i}: {:e} vs {fd:e}", dg[i]);
        }
        let du = with.potential_energy(&q) - bare.potential_energy(&q);
        let want = payload_potential(&bare, &q, &p);
        prop_assert!(within!("robot_payload::payload_gravity_is_gradient_of_its_potential:210", (du - want).abs(), 1e-12 * (1.0 + want.abs()), false), "{du:e} vs {want:e}");
    }

    /// The matrix-form identities still hold with a payload (UR5e through
    /// the closed form, and the general 4-joint arm).
    #[test]
    fn payload_rnea_equals_matrix_form(
        q in joints(), qd in velocities(), qdd in velocities(), p in payloads(),
    ) {
        let arm = ur5e().with_payload(p.0, p.1, p.2).unwrap();
        check_identities(&arm, &q, &qd, &(qdd * 2.0))?;
        let q4 = V4::new(q[0], q[1], q[2], q[3]);
        let v4 = V4::new(qd[0], qd[1], qd[2], qd[3]);
        let a4 = V4::new(qdd[2], qdd[3], qdd[4], qdd[5]);
        let bare4 = arm4();
        let arm4 = bare4.clone().with_payload(p.0, p.1, p.2).unwrap();
        check_identities(&arm4, &q4, &v4, &a4)?;
        let want = payload_kinetic(&bare4, &q4, &v4, &p);
        let dt = arm4.kinetic_energy(&q4, &v4) - bare4.kinetic_energy(&q4, &v4);
        prop_assert!(within!("robot_payload::payload_rnea_equals_matrix_form:229", (dt - want).abs(), 1e-13 * (1.0 + dt.abs()), false));
    }

    /// The composition rule by hand: the last link with the payload merged
    /// into one link (mass `m₀ + m`, COM `(m₀c₀ + m c)/(m₀ + m)`, inertia
    /// `Σ I_k + m_k(|d_k|²𝟙 − d_k d_kᵀ)` about it, `d_k = c_k − c`) gives the
    /// same `M`, `C q̇` and `G` to 1e−13 relative.
    #[test]
    fn payload_equals_hand_composed_link(q in joints(), qd in velocities(), p in payloads()) {
        let bare = SerialArm::ur5e();
        let (m, c, i) = p;
        let mut t = *bare.links();
        let l = t[5];
        let mt = l.mass + m;
        let ct = (l.com * l.mass + c * m) / mt;
        let shift = |mk: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mk;
        let it = l.inertia + shift(l.mass, l.com - ct) + i + shift(m, c - ct);
        t[5].mass = mt;
        t[5].com = ct;
        t[5].inertia = (it + it.transpose()) * 0.5;
        let merged = SerialArm::new(t).unwrap();
        let with = bare.with_payload(m, c, i).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / (1.0 + b.abs());
        let mm = (with.mass_matrix(&q) - merged.mass_matrix(&q)).amax();
        prop_assert!(within!("robot_payload::payload_equals_hand_composed_link:253", mm, 1e-13 * (1.0 + merged.mass_matrix(&q).amax()), false), "M: {mm:e}");
        let cq = (with.coriolis_matrix(&q, &qd) * qd - merged.coriolis_matrix(&q, &qd) * qd).amax();
        prop_assert!(within!("robot_payload::payload_equals_hand_composed_link:255", cq, 1e-13 * (1.0 + (merged.coriolis_matrix(&q, &qd) * qd).amax()), false), "C q̇: {cq:e}");
        let g = (with.gravity(&q) - merged.gravity(&q)).amax();
        prop_assert!(within!("robot_payload::payload_equals_hand_composed_link:257", g, 1e-13 * (1.0 + merged.gravity(&q).amax()), false), "G: {g:e}");
        prop_assert!(within!("robot_payload::payload_equals_hand_composed_link:258", rel(with.kinetic_energy(&q, &qd), merged.kinetic_energy(&q, &qd)), 1e-13, false));
    }
}

/// The payload is recorded, replaces an earlier one, commutes with the tool
/// (its COM is in the flange frame either way), leaves kinematics and
/// `links()` alone, and a massless point payload changes nothing.
#[test]
fn payload_bookkeeping() {
    let bare = ur5e();
    let (m, c, i) = (
        1.2,
        Vector3::new(0.0, 0.01, 0.06),
        Matrix3::identity() * 1e-3,
    );
    let a = bare.clone().with_payload(m, c, i).unwrap();
    let p = a.payload().unwrap();
    assert_eq!((p.mass, p.com, p.inertia), (m, c, i));
    assert_eq!(bare.payload(), None);
    assert_eq!(a.links(), bare.links());
    let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    assert_eq!(a.kinematics(&q), bare.kinematics(&q));
    let b = bare
        .clone()
        .with_payload(5.0, Vector3::zeros(), Matrix3::zeros())
        .unwrap()
        .with_payload(m, c, i)
        .unwrap();
    assert_eq!(b, a);
    let tool_first = bare
        .clone()
        .with_tool(tool())
        .with_payload(m, c, i)
        .unwrap();
    assert_eq!(tool_first, a.clone().with_tool(tool()));
    let none = bare.clone().with_payload(0.0, c, Matrix3::zeros()).unwrap();
    assert_eq!(none.mass_matrix(&q), bare.mass_matrix(&q));
    assert_eq!(none.gravity(&q), bare.gravity(&q));
    // Heavier payload, larger gravity load on the shoulder.
    assert!(a.gravity(&q)[1].abs() > bare.gravity(&q)[1].abs());
}

/// Each defect is rejected with the error that names it; point masses and
/// thin rods (singular inertia) are accepted.
#[test]
fn payload_validation_names_the_bad_input() {
    let arm = SerialArm::ur5e();
    let c = Vector3::new(0.0, 0.0, 0.05);
    let i = Matrix3::from_diagonal(&Vector3::new(2e-3, 3e-3, 4e-3));
    let err = |m: f64, c: Vector3<f64>, i: Matrix3<f64>| match arm.clone().with_payload(m, c, i) {
        Err(ModelError::InvalidPayload { reason }) => Some(reason),
        Err(other) => panic!("{other:?}"),
        Ok(_) => None,
    };
    let nf = |field| Some(PayloadDefect::NonFinite { field });
    assert_eq!(err(f64::NAN, c, i), nf(LinkField::Mass));
    assert_eq!(err(f64::INFINITY, c, i), nf(LinkField::Mass));
    assert_eq!(
        err(1.0, Vector3::new(0.0, f64::NAN, 0.0), i),
        nf(LinkField::Com)
    );
    let mut bad = i;
    bad[(1, 2)] = f64::NEG_INFINITY;
    assert_eq!(err(1.0, c, bad), nf(LinkField::Inertia));
    assert_eq!(
        err(-0.5, c, i),
        Some(PayloadDefect::NegativeMass { mass: -0.5 })
    );
    let mut asym = i;
    asym[(0, 1)] = 1e-4;
    assert_eq!(
        err(1.0, c, asym),
        Some(PayloadDefect::NonSymmetricInertia { asymmetry: 1e-4 })
    );
    // Indefinite: a negative moment, and a negative 2×2 minor behind
    // non-negative diagonals (eigenvalues 3e−3, −1e−3, 1e−3).
    assert!(matches!(
        err(1.0, c, Matrix3::from_diagonal(&Vector3::new(1e-3, -1e-3, 1e-3))),
        Some(PayloadDefect::NotPositiveSemidefinite { minor }) if minor == -1e-3
    ));
    assert!(matches!(
        err(1.0, c, Matrix3::new(1e-3, 2e-3, 0.0, 2e-3, 1e-3, 0.0, 0.0, 0.0, 1e-3)),
        Some(PayloadDefect::NotPositiveSemidefinite { minor }) if minor < 0.0
    ));
    assert_eq!(
        err(
            1.0,
            c,
            Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 3e-3))
        ),
        Some(PayloadDefect::TriangleInequality)
    );
    assert_eq!(err(0.0, c, i), Some(PayloadDefect::InertiaWithoutMass));
    // Accepted: −0.0 and zero mass with zero inertia, a point mass, a thin
    // rod along a turned axis, the flat-plate boundary I₁ + I₂ = I₃.
    assert_eq!(err(-0.0, c, Matrix3::zeros()), None);
    assert_eq!(err(2.0, c, Matrix3::zeros()), None);
    let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let rod = r * Matrix3::from_diagonal(&Vector3::new(0.0, 0.02, 0.02)) * r.transpose();
    assert_eq!(err(2.0, c, (rod + rod.transpose()) * 0.5), None);
    let plate = r * Matrix3::from_diagonal(&Vector3::new(0.1, 0.3, 0.2)) * r.transpose();
    assert_eq!(err(2.0, c, (plate + plate.transpose()) * 0.5), None);
    let e = ModelError::InvalidPayload {
        reason: PayloadDefect::NegativeMass { mass: -0.5 },
    };
    assert!(e.to_string().contains("payload") && e.to_string().contains("-0.5"));
    // A generic arm of another size takes a payload too, and N = 0 records it.
    assert!(arm4().with_payload(1.0, c, i).is_ok());
    let empty = SerialArm::<0>::new([]).unwrap();
    assert!(empty.with_payload(1.0, c, i).unwrap().payload().is_some());
}
