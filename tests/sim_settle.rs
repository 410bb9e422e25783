//! The pose error and the settle detector (`gic::sim::settle`): the errors
//! against independent computations (an angle built in, a quaternion's
//! `2·atan2(|v|, |w|)`, the components), and the settle index and time
//! against the definition checked by brute force on every pattern.

use gic::nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{
    paper, settle_index, settle_time, simulate_arm, PoseError, PoseTolerance, SimConfig,
};
use std::f64::consts::PI;

/// Rotation vectors: zero, tiny, mid-range, near π.
fn rotation_vectors() -> Vec<Vector3<f64>> {
    let mut out = vec![Vector3::zeros(), Vector3::new(1e-9, -2e-9, 3e-10)];
    for (k, angle) in [0.3, 1.0, 2.0, 3.0, PI - 1e-6, PI].into_iter().enumerate() {
        let k = k as f64;
        let axis = Vector3::new(1.0 + k, -0.5 * k, 0.7 - 0.2 * k).normalize();
        out.push(axis * angle);
    }
    out
}

#[test]
fn rotation_error_is_the_angle_between_the_orientations() {
    // R = R_d · Rot(u, θ): the angle is θ by construction, whatever R_d.
    for base in rotation_vectors() {
        let r_d = Rotation3::new(base);
        for (k, theta) in [0.0, 1e-8, 0.4, 1.5, 2.9, PI - 1e-7]
            .into_iter()
            .enumerate()
        {
            let u = Unit::new_normalize(Vector3::new(0.2, 1.0 - 0.3 * k as f64, 0.5));
            let r = r_d * Rotation3::from_axis_angle(&u, theta);
            let e = PoseError::between(
                &Pose::new(r, Vector3::zeros()),
                &Pose::new(r_d, Vector3::zeros()),
            );
            assert!(
                (e.rotation - theta).abs() <= 1e-9 * theta.max(1e-3),
                "{base} {theta}: {}",
                e.rotation
            );
            assert_eq!(e.position, 0.0);
        }
    }
}

#[test]
fn pose_error_matches_a_quaternion_angle_and_the_components() {
    let translations = [
        Vector3::zeros(),
        Vector3::new(0.3, -0.2, 0.9),
        Vector3::new(-1e-4, 2e-4, 0.0),
    ];
    for (i, a) in rotation_vectors().iter().enumerate() {
        for b in rotation_vectors().iter().skip(i) {
            for (pa, pb) in translations.iter().zip(translations.iter().rev()) {
                let (ra, rb) = (Rotation3::new(*a), Rotation3::new(*b));
                let e = PoseError::between(&Pose::new(ra, *pa), &Pose::new(rb, *pb));
                let q = UnitQuaternion::from_rotation_matrix(&(rb.inverse() * ra));
                let angle = 2.0 * q.vector().norm().atan2(q.scalar().abs());
                assert!(
                    (e.rotation - angle).abs() < 1e-7,
                    "{a} {b}: {} vs {angle}",
                    e.rotation
                );
                let d = [pa.x - pb.x, pa.y - pb.y, pa.z - pb.z];
                let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                assert!((e.position - dist).abs() <= 1e-15 * dist.max(1.0));
            }
        }
    }
}

/// A pose error of a kind: inside the tolerance, on its bound, just
/// outside in position or rotation, or NaN.
fn error_of(kind: u8, tol: &PoseTolerance) -> (PoseError, bool) {
    let e = |position, rotation| PoseError { position, rotation };
    match kind {
        0 => (e(0.5 * tol.position, 0.1 * tol.rotation), true),
        1 => (e(tol.position, tol.rotation), true),
        2 => (e(tol.position * (1.0 + 1e-15), 0.0), false),
        3 => (e(0.0, tol.rotation * (1.0 + 1e-15)), false),
        _ => (e(f64::NAN, 0.0), false),
    }
}

#[test]
fn settle_index_is_the_start_of_the_final_stay_on_every_pattern() {
    let tol = PoseTolerance {
        position: 1e-3,
        rotation: 1e-2,
    };
    let mut checked = 0;
    for n in 0..=7u32 {
        for code in 0..5u32.pow(n) {
            let (errors, inside): (Vec<PoseError>, Vec<bool>) = (0..n)
                .map(|k| error_of(((code / 5u32.pow(k)) % 5) as u8, &tol))
                .unzip();
            // The definition: the least i < n with every j ≥ i inside.
            let expected = (0..n as usize).find(|&i| inside[i..].iter().all(|&x| x));
            assert_eq!(
                settle_index(errors.iter().copied(), &tol),
                expected,
                "{inside:?}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, (5u32.pow(8) - 1) / 4);
}

#[test]
fn settle_time_of_a_run_is_the_first_sample_of_the_final_stay() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let [(_, gic1), _, _] = paper::controllers().unwrap();
    let config = SimConfig {
        duration: 5.0,
        ..paper::sim_config()
    };
    let trajectory = paper::regulation(&arm);
    let rec = simulate_arm(
        &arm,
        &gic1,
        &trajectory,
        &paper::q0(),
        &Vector6::zeros(),
        &config,
    )
    .unwrap();
    let tol = PoseTolerance {
        position: 1e-3,
        rotation: 1e-2,
    };
    // Independently: the flange pose from the joint angles.
    let inside: Vec<bool> = rec
        .samples
        .iter()
        .map(|s| {
            let g = arm.forward_kinematics(&s.q);
            let p = (g.translation() - s.desired.translation()).norm();
            let r = (s.desired.rotation().inverse() * g.rotation()).angle();
            p <= tol.position && r <= tol.rotation
        })
        .collect();
    for every in [1, 7] {
        let picked: Vec<usize> = (0..rec.samples.len()).step_by(every).collect();
        let first = picked
            .iter()
            .position(|&i| picked.iter().filter(|&&j| j >= i).all(|&j| inside[j]))
            .map(|k| rec.samples[picked[k]].t);
        let got = settle_time(rec.samples.iter().step_by(every), &tol);
        assert_eq!(got, first, "every {every}");
        let t = got.expect("GIC-1 settles in 5 s (4.24 s in docs/results)");
        assert!(t > 3.0 && t < 5.0, "{t}");
    }
    for s in &rec.samples {
        assert_eq!(
            PoseError::of_sample(s),
            PoseError::between(&s.pose, &s.desired)
        );
    }
    // A tolerance no run meets: never settled; no samples: never.
    let strict = PoseTolerance {
        position: 0.0,
        rotation: 0.0,
    };
    assert_eq!(settle_time(&rec.samples, &strict), None);
    assert_eq!(settle_time::<6, _>(&[], &tol), None);
}
