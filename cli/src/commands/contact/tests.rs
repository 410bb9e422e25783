//! `gic contact`'s unit tests.

use super::setup::{ur5e_setup, wall, MODEL, WALL_OFFSET};
use super::wall_case::{markdown, record, Outcome};
use super::{cases, scenes};
use crate::args::Law;
use crate::format::to_json_lines;
use crate::runs;
use gic::sim::paper;

#[test]
fn wall_lies_between_start_and_target() {
    let arm = runs::arm(MODEL);
    let w = wall(&arm, &paper::ur5e_case()).unwrap();
    let p0 = *arm.forward_kinematics(&paper::q0()).translation();
    let pd = *paper::regulation_target(&arm).translation();
    assert!((w.penetration(&p0) + WALL_OFFSET).abs() < 1e-12);
    assert!(w.penetration(&pd) > 0.0);
}

#[test]
fn a_failed_run_is_a_record_not_a_crash() {
    let arm = runs::arm(MODEL);
    let w = wall(&arm, &paper::ur5e_case()).unwrap();
    let o = Outcome::<6> {
        law: Law::Gic2,
        safe: Err("diverged".into()),
        companion: Err("refused".into()),
    };
    let r = record(&w, &o);
    assert_eq!(r.controller, "gic2");
    assert_eq!(r.safe_run, "failed: diverged");
    assert_eq!(r.companion_run, "failed: refused");
    assert!(r.peak_contact_force.is_nan() && r.port_residual.is_nan());
    let md = markdown(&[r]);
    assert!(md.contains("| GIC-2 | failed: diverged |"), "{md}");
    assert!(to_json_lines(&[record(&w, &o)]).contains("\"peak_contact_force\": null"));
}

#[test]
fn slide_target_goes_down_then_along_the_table_and_presses() {
    use gic::sim::Trajectory;
    let arm = runs::arm(MODEL);
    let setup = ur5e_setup();
    let q0 = setup.slide_q0;
    let table = scenes::table(&arm, &q0).unwrap();
    let g0 = arm.forward_kinematics(&q0);
    // The table 10 mm below the start, facing up.
    assert!((table.penetration(g0.translation()) + scenes::SLIDE_GAP).abs() < 1e-12);
    let u = scenes::slide_direction(g0.translation());
    assert!(u.z == 0.0 && (u.norm() - 1.0).abs() < 1e-12);
    // Toward the base's axis: the horizontal distance shrinks.
    let end_xy = |p: gic::nalgebra::Vector3<f64>| (p.x * p.x + p.y * p.y).sqrt();
    let behind = scenes::slide(&arm, &q0, 0.1, 0.0).unwrap();
    let ff = scenes::slide(&arm, &q0, 0.0, scenes::PRESS).unwrap();
    for t in [scenes::SLIDE_END, scenes::SLIDE_DURATION] {
        let d = behind.desired(t);
        let dp = d.pose.translation() - g0.translation();
        // 20 cm along u, 11 cm down, at rest, the start's rotation.
        assert!((dp.dot(&u) - scenes::SLIDE_LENGTH).abs() < 1e-12, "{dp}");
        assert!((dp.z + scenes::SLIDE_GAP + 0.1).abs() < 1e-12, "{dp}");
        assert!(d.is_at_rest() && !d.has_wrench());
        assert!(end_xy(*d.pose.translation()) < end_xy(*g0.translation()));
        assert_eq!(d.pose.rotation(), g0.rotation());
        // F_ff: 10 N along base −z once down, the target on the surface.
        let f = ff.desired(t);
        let force = g0.rotation() * f.wrench.fixed_rows::<3>(0).into_owned();
        assert!((force - gic::nalgebra::Vector3::new(0.0, 0.0, -scenes::PRESS)).norm() < 1e-12);
        assert!(table.penetration(f.pose.translation()).abs() < 1e-12);
    }
    // Halfway down at half the descent, with its blend's speed 1.5 × mean.
    let mid = behind.desired(0.5 * scenes::SLIDE_DESCENT);
    let dz = mid.pose.translation().z - g0.translation().z;
    assert!((dz + 0.5 * (scenes::SLIDE_GAP + 0.1)).abs() < 1e-12);
    let v = g0.rotation() * mid.velocity.fixed_rows::<3>(0).into_owned();
    assert!((v.z + 1.5 * (scenes::SLIDE_GAP + 0.1) / scenes::SLIDE_DESCENT).abs() < 1e-12);
}

#[test]
fn a_case_table_states_failures_and_ratios() {
    let r = cases::CaseRecord {
        case: "obstacle",
        variant: "safe",
        controller: "gic2",
        options: cases::safe_options(),
        run: "failed: diverged".into(),
        peak_force: f64::NAN,
        peak_over_plain: f64::NAN,
        steady_mean: f64::NAN,
        steady_min: f64::NAN,
        steady_max: f64::NAN,
        chatter_share: f64::NAN,
        chatter_joint: 0,
        impact_speed: f64::NAN,
        first_contact_time: None,
        slid: f64::NAN,
    };
    let md = cases::markdown(&[r]);
    assert!(
        md.contains(
            "| obstacle | GIC-2 | safe (cap 30 N / 5 N·m, modal K_d, E_max 0.52 J): failed: diverged |"
        ),
        "{md}"
    );
    assert!(cases::safe_options().contains("E_max 0.52 J"));
}
