//! Building an arm from a standard DH table, with masses, centres of mass
//! and inertias, and using it:
//!
//! ```text
//! cargo run --release --example dh_arm
//! ```
//!
//! `SerialArm::new` checks every link (finite values, mass > 0, inertia
//! symmetric positive definite and physically consistent) and says which
//! link and field failed; `SerialArm::from_table` is the unchecked twin for
//! tables known to be good. The arm is generic over its joint count `N`.

use gic::nalgebra::{SVector, Vector6};
use gic::robot::{DhLink, ModelError, SerialArm};

/// The UR5e's official table (REFERENCE §3): standard DH
/// `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`; mass [kg], centre of mass in DH
/// frame {i} [m], inertia about the centre of mass (Ixx, Ixy, Ixz, Iyy, Iyz,
/// Izz) [kg m²].
fn ur5e_table() -> [DhLink; 6] {
    use std::f64::consts::FRAC_PI_2;
    [
        DhLink::new(
            0.0,
            0.1625,
            FRAC_PI_2,
            3.761,
            [0.0, -0.02561, 0.00193],
            [
                0.00700210,
                0.00000073,
                -0.00001053,
                0.00648091,
                0.00049994,
                0.00657286,
            ],
        ),
        DhLink::new(
            -0.425,
            0.0,
            0.0,
            8.058,
            [0.2125, 0.0, 0.11336],
            [
                0.01505885,
                -0.00005400,
                0.00000563,
                0.33388086,
                -0.00000181,
                0.33247207,
            ],
        ),
        DhLink::new(
            -0.3922,
            0.0,
            0.0,
            2.846,
            [0.15, 0.0, 0.0265],
            [
                0.00399632,
                -0.00001365,
                0.00137272,
                0.07879254,
                -0.00000660,
                0.07848510,
            ],
        ),
        DhLink::new(
            0.0,
            0.1333,
            FRAC_PI_2,
            1.37,
            [0.0, -0.0018, 0.01634],
            [
                0.00165491,
                -0.00000282,
                -0.00000438,
                0.00135962,
                0.00010157,
                0.00126279,
            ],
        ),
        DhLink::new(
            0.0,
            0.0997,
            -FRAC_PI_2,
            1.3,
            [0.0, 0.0018, 0.01634],
            [
                0.00135617,
                -0.00000274,
                0.00000444,
                0.00127827,
                -0.00005048,
                0.00096614,
            ],
        ),
        DhLink::new(
            0.0,
            0.0996,
            0.0,
            0.365,
            [0.0, 0.0, -0.001159],
            [
                0.00018694,
                0.00000006,
                -0.00000017,
                0.00018908,
                -0.00000092,
                0.00025756,
            ],
        ),
    ]
}

fn main() -> Result<(), ModelError> {
    // A six-joint arm from the table, plus 0.1 kg m² of motor inertia
    // reflected on every joint (checked: armature must be ≥ 0).
    let arm = SerialArm::new(ur5e_table())?.try_with_armature(&Vector6::repeat(0.1))?;
    let q = Vector6::new(
        0.0,
        -std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
        0.0,
        std::f64::consts::FRAC_PI_2,
        0.0,
    );
    let g = arm.forward_kinematics(&q);
    let p = g.translation();
    println!(
        "flange at q = {:?}: p = ({:.4}, {:.4}, {:.4}) m",
        q.as_slice(),
        p.x,
        p.y,
        p.z
    );
    println!(
        "gravity torque G(q) = {:.4?} N·m",
        arm.gravity(&q).as_slice()
    );
    println!("body Jacobian J_b(q) =\n{:.4}", arm.body_jacobian(&q));
    // REFERENCE §3's check values, and the built-in preset agrees.
    assert!((p - gic::nalgebra::Vector3::new(-0.4918, -0.1333, 0.4878)).norm() < 1e-12);
    assert!((arm.gravity(&q)[1] + 19.000019428650003).abs() < 1e-9);
    let preset = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    assert!((arm.mass_matrix(&q) - preset.mass_matrix(&q)).norm() < 1e-12);

    // Any joint count: a planar two-link arm (point-like links, tiny
    // inertia) hanging straight down.
    let tiny = [1e-4, 0.0, 0.0, 1e-4, 0.0, 1e-4];
    let two = SerialArm::new([
        DhLink::new(0.5, 0.0, 0.0, 1.0, [-0.25, 0.0, 0.0], tiny),
        DhLink::new(0.4, 0.0, 0.0, 0.5, [-0.2, 0.0, 0.0], tiny),
    ])?;
    let down = SVector::<f64, 2>::new(-std::f64::consts::FRAC_PI_2, 0.0);
    println!(
        "two-link arm, hanging: G = {:.3?}",
        two.gravity(&down).as_slice()
    );
    assert!(two.gravity(&down).norm() < 1e-12);

    // A bad table is refused with the link and the field.
    let mut bad = ur5e_table();
    bad[2] = DhLink::new(
        -0.3922,
        0.0,
        0.0,
        -2.846,
        [0.15, 0.0, 0.0265],
        [0.004, 0.0, 0.0, 0.079, 0.0, 0.078],
    );
    match SerialArm::new(bad) {
        Err(e) => println!("refused as it should be: {e}"),
        Ok(_) => panic!("a negative mass was accepted"),
    }
    Ok(())
}
