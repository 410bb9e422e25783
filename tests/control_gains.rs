//! `scaled_paper_gains`: the rule (every joint's elastic pull at the stated
//! error within `share` of its limit, for every error direction) holds on
//! the Panda and the UR5e, is tight (the worst direction reaches it), gives
//! the paper's gains back when the limits allow them, and refuses bad input.

use gic::control::{scaled_paper_gains, ControlError, LimitField, PAPER_DAMPING, PAPER_STIFFNESS};
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::so3;
use nalgebra::{SVector, Vector3, Vector6};

const PANDA: &str = include_str!("data/panda.urdf");

/// The largest `|τ_i| / τ_max,i` over error directions: the translation
/// along `R v_i` and the rotation about `±R ω_i` (the directions the rule's
/// bound is attained in, to `sin θ/θ`), and 200 other directions.
fn worst_pull<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    ep: f64,
    er: f64,
    k: f64,
) -> (f64, usize) {
    let (g, jb) = arm.kinematics(q);
    let kk = nalgebra::Matrix3::identity() * k;
    let pot = gic::control::Potential::lie_group(kk, kk);
    let r = *g.rotation();
    let mut dirs: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    for i in 0..N {
        let c = jb.column(i);
        let v = Vector3::new(c[0], c[1], c[2]);
        let w = Vector3::new(c[3], c[4], c[5]);
        for s in [1.0, -1.0] {
            for t in [1.0, -1.0] {
                dirs.push((v.normalize() * s, w.normalize() * t));
            }
        }
    }
    let mut x = 0.3f64;
    for _ in 0..200 {
        let mut next = || {
            x = (x * 3.7 + 0.123).fract();
            2.0 * x - 1.0
        };
        dirs.push((
            Vector3::new(next(), next(), next()).normalize(),
            Vector3::new(next(), next(), next()).normalize(),
        ));
    }
    let mut worst = (0.0f64, 0);
    for (u, n) in dirs {
        // p − p_d = e_p R u, R_dᵀR = exp(e_R n̂).
        let p_d = g.translation() - r * u * ep;
        let r_d = r * so3::exp(&(n * -er));
        let f: Vector6<f64> = pot.force(&g, &Pose::new(r_d, p_d));
        let t = jb.transpose() * f;
        for i in 0..N {
            let share = t[i].abs() / tau[i];
            if share > worst.0 {
                worst = (share, i);
            }
        }
    }
    worst
}

#[test]
fn the_pull_stays_within_the_share_and_reaches_it() {
    let panda = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link8").unwrap();
    let tau7 = SVector::<f64, 7>::from(panda.limit_arrays().unwrap().3);
    let ur5e = SerialArm::ur5e();
    let tau6 = Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0);
    let mut scaled = 0;
    for (ep, er, share) in [
        (0.1, 0.5, 0.5),
        (0.3, 0.0, 0.8),
        (0.0, 1.0, 0.3),
        (0.05, 0.2, 1.0),
    ] {
        for q in [
            SVector::<f64, 7>::from([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]),
            SVector::<f64, 7>::from([0.5, 0.2, -0.4, -1.5, 0.6, 1.2, -0.3]),
        ] {
            let g = scaled_paper_gains(&panda, &q, &tau7, ep, er, share).unwrap();
            assert_eq!(g.stiffness, PAPER_STIFFNESS * g.scale);
            assert_eq!(g.damping, PAPER_DAMPING * g.scale.sqrt());
            let (worst, _) = worst_pull(&panda, &q, &tau7, ep, er, g.stiffness);
            assert!(worst <= share * (1.0 + 1e-12), "{worst} > {share}");
            if g.scale < 1.0 {
                scaled += 1;
                // Tight: the worst direction needs the whole share, to the
                // factor sin θ/θ of the rotation (0.84 at 1 rad).
                assert!(worst >= 0.84 * share, "{worst} vs {share} ({ep}, {er})");
                assert!(g.paper_pull > share);
            }
        }
        let q6 = Vector6::new(0.2, -1.2, 1.4, -1.7, -1.5, 0.3);
        let g = scaled_paper_gains(&ur5e, &q6, &tau6, ep, er, share).unwrap();
        let (worst, _) = worst_pull(&ur5e, &q6, &tau6, ep, er, g.stiffness);
        assert!(worst <= share * (1.0 + 1e-12));
    }
    assert!(
        scaled >= 4,
        "the Panda's 12 N·m wrist should need scaling: {scaled}"
    );
    // Limits that allow the paper's gains give them back exactly.
    let q = SVector::<f64, 7>::from([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]);
    let g = scaled_paper_gains(&panda, &q, &SVector::repeat(1e6), 0.1, 0.5, 0.5).unwrap();
    assert_eq!((g.scale, g.stiffness, g.damping), (1.0, 100.0, 50.0));
    assert!(g.controller().is_ok());
}

#[test]
fn bad_inputs_are_refused() {
    let arm = SerialArm::ur5e();
    let q = Vector6::new(0.2, -1.2, 1.4, -1.7, -1.5, 0.3);
    let tau = Vector6::repeat(28.0);
    let mut nan_q = q;
    nan_q[2] = f64::NAN;
    assert!(matches!(
        scaled_paper_gains(&arm, &nan_q, &tau, 0.1, 0.1, 0.5),
        Err(ControlError::NonFiniteInput { index: 2, .. })
    ));
    let mut zero = tau;
    zero[4] = 0.0;
    assert_eq!(
        scaled_paper_gains(&arm, &q, &zero, 0.1, 0.1, 0.5).unwrap_err(),
        ControlError::BadLimit {
            what: LimitField::Torque,
            joint: Some(4),
            value: 0.0
        }
    );
    for (ep, er, share) in [
        (-0.1, 0.1, 0.5),
        (0.1, f64::NAN, 0.5),
        (0.0, 0.0, 0.5),
        (0.1, 0.1, 0.0),
        (0.1, 0.1, 1.5),
        (f64::INFINITY, 0.1, 0.5),
    ] {
        assert!(
            matches!(
                scaled_paper_gains(&arm, &q, &tau, ep, er, share),
                Err(ControlError::BadLimit {
                    what: LimitField::Saturation,
                    ..
                })
            ),
            "{ep} {er} {share}"
        );
    }
}
