//! The clip baseline `gic::sim::Clipped`: the soft limiter then the
//! torque limit, against values worked by hand and against the rule written
//! out case by case (REFERENCE §9: ros2_control's `joint_soft_limiter`).

use gic::control::{Desired, Limits};
use gic::nalgebra::{SVector, Vector6};
use gic::robot::SerialArm;
use gic::sim::{
    paper, ArmController, Clipped, CLIP_BRAKE_SHARE, CLIP_K_POSITION, CLIP_SOFT_MARGIN,
};
use std::f64::consts::PI;

#[test]
fn clip_is_the_soft_limiter_then_the_torque_limit() {
    let limits = Limits::ur5e();
    let [(_, law), _, _] = paper::controllers().unwrap();
    let clip = Clipped::new(law, &limits);
    let g = Vector6::new(0.0, 54.0, 20.0, 1.0, 0.0, 0.0);
    let q = paper::q0();
    // At rest, mid-range: only the torque limit acts (on τ, gravity included).
    let tau = Vector6::new(10.0, 200.0, -170.0, 30.0, -1.0, 0.5);
    let out = clip.clip(&q, &Vector6::zeros(), &g, &tau);
    assert_eq!(out, Vector6::new(10.0, 150.0, -150.0, 28.0, -1.0, 0.5));
    // At the speed limit forward, no forward push on u = τ − G: τ ≤ G.
    let v = PI;
    let qd = Vector6::repeat(v);
    let out = clip.clip(&q, &qd, &g, &tau);
    for i in 0..6 {
        assert!(out[i] <= g[i] + 1e-12, "{i}: {out}");
    }
    // 20 % beyond the limit: the full brake, whatever was asked.
    let qd = Vector6::repeat(1.2 * v);
    let out = clip.clip(&q, &qd, &Vector6::zeros(), &Vector6::repeat(100.0));
    assert!((out - -limits.torque()).amax() < 1e-9, "{out}");
    // Backwards below the limit: nothing changes.
    let qd = Vector6::repeat(-0.5 * v);
    let small = Vector6::repeat(5.0);
    assert_eq!(clip.clip(&q, &qd, &g, &small), small);
    // At the elbow's soft limit (π − 0.1) moving on: braked to u ≤ 0.
    let mut q = paper::q0();
    q[2] = PI - CLIP_SOFT_MARGIN;
    let mut qd = Vector6::zeros();
    qd[2] = 0.3;
    let out = clip.clip(&q, &qd, &g, &Vector6::repeat(20.0));
    let kv = 150.0 / (CLIP_BRAKE_SHARE * v);
    assert!((out[2] - (g[2] - kv * 0.3)).abs() < 1e-9, "{out}");
    assert_eq!(out[1], 20.0);
}

/// The rule for one joint, case by case: the soft speeds, which bound of
/// the brake window is active, then the actuator limit.
#[allow(clippy::too_many_arguments)]
fn by_cases(
    q: f64,
    qd: f64,
    g: f64,
    tau: f64,
    range: Option<(f64, f64)>,
    t_max: f64,
    v_max: f64,
) -> f64 {
    let soft_speed = |soft: f64| {
        let v = CLIP_K_POSITION * (soft - q);
        if v > v_max {
            v_max
        } else if v < -v_max {
            -v_max
        } else {
            v
        }
    };
    let (v_lo, v_hi) = match range {
        None => (-v_max, v_max),
        Some((lo, hi)) if hi - lo < 2.0 * CLIP_SOFT_MARGIN => {
            let mid = 0.5 * (lo + hi);
            (soft_speed(mid), soft_speed(mid))
        }
        Some((lo, hi)) => (
            soft_speed(lo + CLIP_SOFT_MARGIN),
            soft_speed(hi - CLIP_SOFT_MARGIN),
        ),
    };
    let k_v = t_max / (CLIP_BRAKE_SHARE * v_max);
    let (a, b) = (k_v * (v_lo - qd), k_v * (v_hi - qd));
    let (floor, ceiling) = if a <= b { (a, b) } else { (b, a) };
    let mut u = tau - g;
    if u < floor {
        u = floor;
    }
    if u > ceiling {
        u = ceiling;
    }
    (u + g).max(-t_max).min(t_max)
}

/// A deterministic stream in [−1, 1) (SplitMix64).
struct Stream(u64);
impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[test]
fn clip_matches_the_rule_case_by_case_and_stays_within_the_limits() {
    let [(_, law), _, _] = paper::controllers().unwrap();
    let ranged = Limits::ur5e();
    let unranged = Limits::new(*ranged.torque(), *ranged.joint_speed()).unwrap();
    let arm = SerialArm::<7>::from_urdf(
        include_str!("data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap();
    let panda = Limits::from_arm(&arm).unwrap();
    let mut s = Stream(7);
    let mut braked = 0;
    for (name, limits) in [("ranged", ranged), ("unranged", unranged)] {
        let clip = Clipped::new(law, &limits);
        for _ in 0..4000 {
            let q = Vector6::from_fn(|_, _| 7.0 * s.next());
            let qd = Vector6::from_fn(|i, _| 1.5 * limits.joint_speed()[i] * s.next());
            let g = Vector6::from_fn(|_, _| 60.0 * s.next());
            let tau = Vector6::from_fn(|_, _| 300.0 * s.next());
            let out = clip.clip(&q, &qd, &g, &tau);
            for i in 0..6 {
                let range = limits.joint_ranges().map(|(lo, hi)| (lo[i], hi[i]));
                let want = by_cases(
                    q[i],
                    qd[i],
                    g[i],
                    tau[i],
                    range,
                    limits.torque()[i],
                    limits.joint_speed()[i],
                );
                assert!(
                    (out[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{name} {i}: {} vs {want}",
                    out[i]
                );
                assert!(out[i].abs() <= limits.torque()[i]);
                braked +=
                    usize::from(out[i] != tau[i].clamp(-limits.torque()[i], limits.torque()[i]));
            }
        }
    }
    // The brake acts on a good share of these states, not on all.
    assert!(braked > 4000 && braked < 44_000, "{braked}");
    // Seven joints, ranges from the URDF.
    let clip = Clipped::new(law, &panda);
    let q: SVector<f64, 7> = SVector::from_fn(|_, _| 3.0 * s.next());
    let qd: SVector<f64, 7> = SVector::from_fn(|_, _| 2.0 * s.next());
    let tau: SVector<f64, 7> = SVector::from_fn(|_, _| 100.0 * s.next());
    let g: SVector<f64, 7> = SVector::zeros();
    let out = clip.clip(&q, &qd, &g, &tau);
    for i in 0..7 {
        let range = panda.joint_ranges().map(|(lo, hi)| (lo[i], hi[i]));
        let want = by_cases(
            q[i],
            qd[i],
            0.0,
            tau[i],
            range,
            panda.torque()[i],
            panda.joint_speed()[i],
        );
        assert!((out[i] - want).abs() <= 1e-12 * want.abs().max(1.0));
    }
}

#[test]
fn as_a_controller_it_clips_the_law_with_the_models_gravity() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let [(_, law), _, _] = paper::controllers().unwrap();
    let clip = Clipped::new(law, &Limits::ur5e());
    let desired = Desired::at_rest(paper::regulation_target(&arm));
    let q = paper::q0();
    let qd = Vector6::new(0.5, -3.5, 0.2, 0.0, 0.1, -0.3);
    let tau = law.torque(&arm, &q, &qd, &desired).unwrap();
    let out = ArmController::command(&clip, &arm, &q, &qd, &desired, None).unwrap();
    assert_eq!(out, clip.clip(&q, &qd, &arm.gravity(&q), &tau));
    // Joint 2 moves beyond its speed limit (π): braked, so it differs.
    assert_ne!(out, tau);
    assert_eq!(
        clip.lyapunov(&arm, &q, &qd, &desired).unwrap(),
        law.lyapunov(&arm, &q, &qd, &desired).unwrap()
    );
    assert_eq!(
        clip.dissipation_rate(&arm, &q, &qd, &desired).unwrap(),
        law.dissipation_rate(&arm, &q, &qd, &desired).unwrap()
    );
    assert_eq!(clip.law(), &law);
}
