//! `gic contact`'s unit tests.

use super::*;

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
