//! `gic safety`'s unit tests.

use super::bench::*;
use super::records::*;
use super::setup::*;
use super::*;
use crate::args::Law;
use crate::runs;
use gic::control::ControlError;
use gic::nalgebra::{Vector3, Vector6};
use gic::robot::SerialArm;
use gic::sim::{paper, simulate_arm_on, Divergence, RangeStop, Sample, SimError, Trajectory};

#[test]
fn shifted_trajectory_and_wrist_path() {
    let setup = ur5e().unwrap();
    let path = setup.cases[2].trajectory.as_ref();
    assert_eq!(setup.cases[2].id, "wrist-crossing");
    let shifted = Shifted {
        inner: path,
        t0: 0.98,
    };
    assert_eq!(shifted.desired(0.02), path.desired(0.98 + 0.02));
    // q5 passes 0 at t = 1 s: the desired pose there is FK at the midpoint.
    let mid = (paper::q0() + wrist_end()) * 0.5;
    assert_eq!(mid[4], 0.0);
    let d = path.desired(1.0).pose;
    let fk = setup.model.forward_kinematics(&mid);
    assert!((d.translation() - fk.translation()).norm() < 1e-15);
    let durations: Vec<f64> = setup.cases.iter().map(|c| c.duration).collect();
    assert_eq!(durations, [8.0, 5.0, 3.0]);
    for c in &setup.cases {
        // Whole chunks.
        let chunks = c.duration / CHUNK;
        assert!((chunks - chunks.round()).abs() < 1e-9, "{}", c.id);
    }
}

#[test]
fn panda_cases_share_one_start_and_offset() {
    let setup = panda().unwrap();
    let ids: Vec<&str> = setup.cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "regulation-1rad",
            "regulation-2rad",
            "regulation-pi",
            "tracking"
        ]
    );
    let (q0, offset) = panda_start_and_offset();
    assert_eq!(setup.q0, q0);
    let p0 = *setup.model.forward_kinematics(&q0).translation();
    let r0 = *setup.model.forward_kinematics(&q0).rotation();
    for (c, angle) in setup
        .cases
        .iter()
        .zip([1.0, 2.0, std::f64::consts::PI - 0.01])
    {
        let g = c.trajectory.desired(0.0).pose;
        assert!((g.translation() - (p0 + offset)).norm() < 1e-12, "{}", c.id);
        // The rotation from the start's to the target's, independently: its angle.
        let rel = g.rotation().matrix() * r0.matrix().transpose();
        let cos = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
        assert!(
            (cos.acos() - angle).abs() < 1e-9,
            "{}: {}",
            c.id,
            cos.acos()
        );
    }
    // Tracking starts at the start pose and ends at the π − 0.01 target.
    let tr = setup.cases[3].trajectory.as_ref();
    assert!((tr.desired(0.0).pose.translation() - p0).norm() < 1e-12);
    let (end, target) = (
        tr.desired(3.0).pose,
        setup.cases[2].trajectory.desired(0.0).pose,
    );
    assert!((end.translation() - target.translation()).norm() < 1e-12);
    assert!((end.rotation().matrix() - target.rotation().matrix()).amax() < 1e-12);
    assert_eq!(setup.period, 0.001);
    assert_eq!(setup.limits.torque()[4], 12.0);
    assert_eq!(setup.ranges.lower, *setup.limits.joint_ranges().unwrap().0);
}

fn sample(t: f64, position: f64, rotation: f64) -> Sample<6> {
    let arm = SerialArm::ur5e();
    let q = Vector6::zeros();
    let g = arm.forward_kinematics(&q);
    Sample {
        t,
        q,
        qd: q,
        tau: q,
        applied: q,
        pose: g,
        desired: g,
        psi_so3: 0.0,
        psi_se3: 0.0,
        rotation_error_angle: rotation,
        position_error: Vector3::new(0.0, position, 0.0),
        lyapunov: 0.0,
        dissipated: 0.0,
        external: Vector6::zeros(),
        port_work_error: 0.0,
        port_work: 0.0,
        internal_state: None,
    }
}

#[test]
fn settle_time_is_the_start_of_the_final_stay_on_the_checked_samples() {
    // Every 2 ms; checked every 5th (10 ms).
    let at = |i: usize, p: f64, r: f64| sample(i as f64 * 0.002, p, r);
    let mut s: Vec<Sample<6>> = (0..35).map(|i| at(i, 1e-3, 0.01)).collect();
    assert_eq!(settle_time(&s, 5), Some(0.0));
    // Outside at a checked sample (i = 10, t = 0.02): settled from the next, t = 0.03.
    s[10] = at(10, 6e-3, 0.0);
    assert_eq!(settle_time(&s, 5), Some(0.03));
    // Outside between checks only: not seen.
    s[17] = at(17, 1.0, 1.0);
    assert_eq!(settle_time(&s, 5), Some(0.03));
    // Rotation alone outside at t = 0.05.
    s[25] = at(25, 0.0, 0.051);
    assert_eq!(settle_time(&s, 5), Some(0.06));
    // On the tolerance counts as inside.
    s[25] = at(25, SETTLE_POSITION, SETTLE_ROTATION);
    assert_eq!(settle_time(&s, 5), Some(0.03));
    // Outside at the last checked sample: never.
    s[25] = at(25, 0.0, 0.2);
    s.truncate(26);
    assert_eq!(settle_time(&s, 5), None);
    assert_eq!(settle_time::<6>(&[], 5), None);
}

#[test]
fn stop_reports_absolute_time_and_kind() {
    let e = SimError::Diverged {
        t: 0.004,
        quantity: Divergence::JointSpeed,
        joint: 5,
        value: -60.0,
        bound: 50.0,
    };
    let s = stop(1.0, &e);
    assert_eq!(s.kind, "diverged_joint_speed");
    assert!((s.t - 1.004).abs() < 1e-15);
    assert!(
        s.detail.starts_with("J6 speed -60.00 rad/s"),
        "{}",
        s.detail
    );
    let e = SimError::Control {
        t: 0.01,
        error: ControlError::NonFiniteInput {
            input: gic::control::ControlInput::Velocity,
            index: 0,
            value: f64::NAN,
        },
    };
    assert_eq!(stop(0.5, &e).kind, "controller_error");
}

#[test]
fn sig3_has_three_significant_digits() {
    assert_eq!(sig3(0.4321), "0.432");
    assert_eq!(sig3(4.321), "4.32");
    assert_eq!(sig3(43.21), "43.2");
    assert_eq!(sig3(432.1), "432");
    assert_eq!(sig3(0.0), "0");
    assert_eq!(sig3(1.234e5), "1.23e5");
    assert_eq!(sig3(0.001234), "1.23e-3");
    assert_eq!("1.23e5".parse::<f64>(), Ok(1.23e5));
}

fn row(variant: Variant, ratio: f64, stop: Option<Stop>) -> Row {
    Row {
        case: "tracking".into(),
        controller: Law::Gic2,
        variant,
        stop,
        samples: 3,
        torque: Some(Peak {
            ratio,
            joint: 3,
            t: 0.5,
        }),
        applied: None,
        speed: None,
        range_stops: 0,
        range_stop_holds: 0,
        first_range_stop: None,
        final_position_error: 0.0,
        final_rotation_error: 0.0,
        settle_time: None,
        min_tank: None,
        governed_steps: None,
        min_tank_weight: None,
        min_feedforward_weight: None,
        min_damping_scale: None,
        clamped_steps: None,
        command_step: None,
        change: None,
        inconsistent: 0,
    }
}

#[test]
fn verdict_fails_only_on_safe_runs() {
    let refused = Stop {
        kind: "ill_conditioned_jacobian",
        t: 1.0,
        detail: "too ill-conditioned".into(),
        crossing: None,
    };
    // Plain and clip runs beyond the limits or stopped are results, not failures.
    assert!(verdict(&[
        row(Variant::Plain, 5.0, None),
        row(Variant::Clip, 0.1, Some(refused.clone())),
    ])
    .is_ok());
    assert!(verdict(&[row(Variant::Safe, 1.0, None)]).is_ok());
    let e = verdict(&[
        row(Variant::Safe, 1.0 + 1e-12, None),
        row(Variant::Safe, 0.5, Some(refused)),
    ])
    .unwrap_err();
    assert!(
        e.starts_with("2 safe run(s) failed: tracking GIC-2 safe: peak torque"),
        "{e}"
    );
    assert!(e.contains("J4"), "{e}");
    assert!(
        e.contains("stopped at t = 1.0000 s (ill_conditioned_jacobian"),
        "{e}"
    );
    assert!(!e.contains('\n'));
    assert!(verdict(&[row(Variant::Safe, f64::NAN, None)]).is_err());
}

#[test]
fn chunks_carry_the_tank_and_match_one_long_call() {
    // The tracking start draws on the tank: a chunk that refilled it
    // would show here.
    let setup = ur5e().unwrap();
    let plant_opts = PlantOptions {
        inertia_scale: 1.0,
        joint_damping: 0.0,
        payload: 0.0,
        torque_rate: None,
    };
    let b = bench(&setup, &plant_opts, &setup.model, &setup.model).unwrap();
    let safe = &b.case_safe[1][index(Law::Gic2)];
    let traj = setup.cases[1].trajectory.as_ref();
    let duration = 100.0 * CHUNK;
    let chunked = b.simulate_phases(&[(0.0, safe)], traj, duration, None);
    assert!(chunked.stop.is_none());
    let cfg = runs::config(&b.settings, Some(setup.period), duration, setup.period);
    let whole = simulate_arm_on(
        &b.plant,
        &setup.model,
        safe,
        traj,
        &setup.q0,
        &Vector6::zeros(),
        &cfg,
    )
    .unwrap();
    assert_eq!(chunked.samples.len(), whole.samples.len());
    let (a, w) = (
        chunked.samples.last().unwrap(),
        whole.samples.last().unwrap(),
    );
    assert!((a.t - w.t).abs() < 1e-12);
    assert!((a.q - w.q).amax() < 1e-9, "{} vs {}", a.q, w.q);
    assert!((a.qd - w.qd).amax() < 1e-8);
    let (xa, xw) = (a.internal_state.unwrap(), w.internal_state.unwrap());
    assert!((xa - xw).abs() < 1e-9, "{xa} vs {xw}");
    // The tank was drawn on: its content is below the reserve.
    let step = safe
        .evaluate(
            &setup.model,
            &a.q,
            &a.qd,
            &traj.desired(a.t),
            None,
            Some(xa),
        )
        .unwrap();
    assert!(
        step.tank_content < safe.tank_reserve() - 0.2,
        "{}",
        step.tank_content
    );
}

#[test]
fn a_joint_held_against_its_stop_is_one_contact() {
    let at = |t: f64, joint: usize| RangeStop {
        t,
        joint,
        position: 0.0,
        bound: 0.0,
        speed: 0.0,
    };
    let h = 0.002;
    // J1 held for three holds, J2 once in between, J1 again later.
    let stops = [
        at(0.100, 0),
        at(0.102, 0),
        at(0.102, 1),
        at(0.104, 0),
        at(0.200, 0),
    ];
    assert_eq!(contacts(&stops, h), 3);
    assert_eq!(contacts(&stops[..4], h), 2);
    assert_eq!(contacts(&[], h), 0);
    // Two holds apart is a new contact.
    assert_eq!(contacts(&[at(0.1, 2), at(0.104, 2)], h), 2);
}

#[test]
fn stale_outputs_are_removed_and_nothing_else() {
    let d = std::env::temp_dir().join(format!("gic-safety-stale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("panda")).unwrap();
    for name in [
        "safety.md",
        "safety_old_speed.svg",
        "safety.json",
        "table.md",
        "safety.txt",
    ] {
        std::fs::write(d.join(name), b"x").unwrap();
    }
    std::fs::write(d.join("panda").join("safety.md"), b"x").unwrap();
    let written = vec![d.join("safety.md")];
    assert_eq!(remove_stale(&d, &written), 2);
    for (name, kept) in [
        ("safety.md", true),
        ("safety_old_speed.svg", false),
        ("safety.json", false),
        ("table.md", true),
        ("safety.txt", true),
        ("panda/safety.md", true),
    ] {
        assert_eq!(d.join(name).exists(), kept, "{name}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn command_step_is_the_largest_change_of_tau_minus_gravity() {
    let model = runs::arm(crate::args::Model::Ur5e);
    let q = paper::q0();
    let g = model.gravity(&q);
    let mut a = sample(0.0, 0.0, 0.0);
    a.q = q;
    a.tau = g + Vector6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut b = a;
    b.t = 0.002;
    b.tau = g + Vector6::new(0.5, -1.9, 0.0, 0.0, 0.0, 0.0);
    let rate = Vector6::new(1000.0, 500.0, 1000.0, 1000.0, 1000.0, 1000.0);
    // From 0: 0.5 N·m on J1 (0.25 of r·h), then 1.9 on J2 (1.9 of its r·h = 1).
    let s = command_step(&model, &[a, b], Some(&rate), 0.002).unwrap();
    assert!((s.size - 1.9).abs() < 1e-12, "{s:?}");
    assert!((s.ratio.unwrap() - 1.9).abs() < 1e-12, "{s:?}");
    let s = command_step(&model, &[a], None, 0.002).unwrap();
    assert!((s.size - 0.5).abs() < 1e-12 && s.ratio.is_none(), "{s:?}");
    assert!(command_step(&model, &[], None, 0.002).is_none());
}

#[test]
fn stateful_safe_runs_keep_the_command_step_within_the_rate() {
    let mut setup = ur5e().unwrap();
    let r = 1000.0;
    setup.limits = setup.limits.with_torque_rate(Vector6::repeat(r)).unwrap();
    let plant_opts = PlantOptions {
        inertia_scale: 1.0,
        joint_damping: 0.0,
        payload: 0.0,
        torque_rate: Some(r),
    };
    let b = bench(&setup, &plant_opts, &setup.model, &setup.model).unwrap();
    assert!(b.stateful());
    let safe = b.case_safe[0][index(Law::Gic2)];
    let traj = setup.cases[0].trajectory.as_ref();
    let run = b.simulate_stateful(safe, traj, 10.0 * CHUNK, &|_| None, None, false);
    let (trace, steps) = (run.trace, run.steps);
    assert!(run.closure.is_none());
    assert!(trace.stop.is_none());
    assert_eq!(trace.samples.len(), 101);
    assert_eq!(steps.len(), 101);
    for (s, st) in trace.samples.iter().zip(&steps) {
        assert_eq!(s.tau, st.tau);
    }
    let step = command_step(
        &setup.model,
        &trace.samples,
        setup.limits.torque_rate(),
        setup.period,
    )
    .unwrap();
    // The plain GIC-2 asks 4.9× wrist 1's limit at t = 0: the rate binds.
    let ratio = step.ratio.unwrap();
    assert!(ratio <= 1.0 + 1e-9 && ratio > 0.999, "{step:?}");
    // The same loop by hand: SafeController::step on the recorded states.
    let mut layer = safe;
    for (k, s) in trace.samples.iter().enumerate() {
        let d = traj.desired(k as f64 * setup.period);
        assert_eq!(
            layer.step(&setup.model, &s.q, &s.qd, &d).unwrap().tau,
            s.tau
        );
    }
}
