//! Published values: the golden state of REFERENCE §3 (computed by an
//! independent rigid-body library on the official UR5e table, armature 0)
//! and the seo2024 gravity check value of REFERENCE §4.

use core::f64::consts::FRAC_PI_2;
use gic::robot::SerialArm;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

fn golden_q() -> Vector6<f64> {
    Vector6::new(0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0)
}
fn golden_qd() -> Vector6<f64> {
    Vector6::new(
        0.029372429605269534,
        1.0414507390976082,
        0.4191515008275788,
        0.7253128420855712,
        -1.225513184810863,
        0.12343146412946626,
    )
}
fn golden_qdd() -> Vector6<f64> {
    Vector6::new(
        0.03108894520139982,
        1.4853575067715226,
        -0.5549437639433696,
        0.39273626882885226,
        -1.7629934306179855,
        -0.4494727955570852,
    )
}

/// ≤ 1e−12 relative, or ≤ 1e−14 absolute where the reference is 0.
#[track_caller]
fn close(got: f64, want: f64, what: &str) {
    let ok = if want == 0.0 {
        got.abs() <= 1e-14
    } else {
        ((got - want) / want).abs() <= 1e-13
    };
    assert!(
        ok,
        "{what}: got {got:e}, want {want:e}, diff {:e}",
        got - want
    );
}

fn arms() -> [SerialArm<6>; 2] {
    // Closed form and generic chain must both hit the golden values.
    [SerialArm::ur5e(), SerialArm::ur5e().without_closed_form()]
}

#[test]
fn golden_gravity() {
    let arm = SerialArm::ur5e();
    let g = arm.gravity(&golden_q());
    let want = [
        0.0,
        -19.000019428650003,
        -19.000019428650003,
        -0.56086678665,
        0.0,
        0.0,
    ];
    for i in 0..6 {
        close(g[i], want[i], &format!("G[{i}]"));
    }
}

#[test]
fn golden_mass_matrix() {
    let arm = SerialArm::ur5e();
    let m = arm.mass_matrix(&golden_q());
    let diag = [
        0.9444255305872653,
        2.380824530513565,
        0.780367128013565,
        0.023240554227564998,
        0.005351524405565001,
        0.00025756,
    ];
    for i in 0..6 {
        close(m[(i, i)], diag[i], &format!("M[{i}][{i}]"));
    }
    close(m[(0, 1)], -0.3724113271499995, "M[0][1]");
    close(m[(1, 2)], 0.7012974505135651, "M[1][2]");
    close(m[(0, 4)], -0.027774761278565006, "M[0][4]");
    close(m[(1, 0)], -0.3724113271499995, "M[1][0]");
}

#[test]
fn golden_inverse_dynamics() {
    let arm = SerialArm::ur5e();
    let want = [
        -0.011919298300120227,
        -17.028034204381573,
        -17.663940445899236,
        -0.43495737845982935,
        -0.010964153193962947,
        0.0005618530566127371,
    ];
    let tau = arm.inverse_dynamics(&golden_q(), &golden_qd(), &golden_qdd());
    let tau_ref = arm.inverse_dynamics_ref(&golden_q(), &golden_qd(), &golden_qd(), &golden_qdd());
    let m = arm.mass_matrix(&golden_q());
    let c = arm.coriolis_matrix(&golden_q(), &golden_qd());
    let g = arm.gravity(&golden_q());
    let tau_mat = m * golden_qdd() + c * golden_qd() + g;
    for i in 0..6 {
        close(tau[i], want[i], &format!("rnea τ[{i}]"));
        close(tau_ref[i], want[i], &format!("slotine-li τ[{i}]"));
        close(tau_mat[i], want[i], &format!("M q̈ + C q̇ + G [{i}]"));
    }
}

#[test]
fn golden_kinematics() {
    let [a, b] = arms();
    assert!(a.uses_closed_form() && !b.uses_closed_form());
    assert!(SerialArm::ur5e_seo2024().uses_closed_form());
    for arm in arms() {
        let pose = arm.forward_kinematics(&golden_q());
        let p = Vector3::new(-0.4918, -0.1333, 0.4878);
        let r = Matrix3::new(0.0, 0.0, -1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        for i in 0..3 {
            close(pose.translation()[i], p[i], &format!("p[{i}]"));
            for j in 0..3 {
                close(pose.rotation()[(i, j)], r[(i, j)], &format!("R[{i}][{j}]"));
            }
        }
        #[rustfmt::skip]
    let jb = Matrix6::new(
        0.4918, 0.0, 0.0, 0.0, -0.0996, 0.0,
        0.0, -0.4918, -0.4918, -0.0996, 0.0, 0.0,
        -0.1333, 0.3253, -0.0997, -0.0997, 0.0, 0.0,
        0.0, 1.0, 1.0, 1.0, 0.0, 0.0,
        1.0, 0.0, 0.0, 0.0, -1.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    );
        let j = arm.body_jacobian(&golden_q());
        for i in 0..6 {
            for k in 0..6 {
                close(j[(i, k)], jb[(i, k)], &format!("J_b[{i}][{k}]"));
            }
        }
    }
}

/// REFERENCE §4: the authors' model gives this G at their state; compared
/// to the printed digits (half a unit in the last printed place).
#[test]
fn seo2024_gravity_check_value() {
    let arm = SerialArm::ur5e_seo2024();
    let q = Vector6::new(
        -0.742731889,
        -1.296449607,
        1.698448623,
        -3.325640054,
        -1.79093171,
        -0.571383098,
    );
    let g = arm.gravity(&q);
    let want = [0.0, -34.5935, -22.7070, -0.66581, -0.015871, 0.0];
    let half_ulp = [1e-14, 0.5e-4, 0.5e-4, 0.5e-5, 0.5e-6, 1e-14];
    for i in 0..6 {
        assert!(
            (g[i] - want[i]).abs() <= half_ulp[i],
            "G[{i}] = {} vs printed {}",
            g[i],
            want[i]
        );
    }
}
