//! Contact on the project's own plant (issue 24): the obstacle impact, the
//! slide along a frictional table, and the chatter of the torque command,
//! for the plain law and the safety layer, all three laws, under a
//! zero-order hold at 500 Hz and 1 kHz (`contact_common` for the scenes).
//!
//! Claims:
//! 1. The frictional table: the recorded wrench is the model's (normal
//!    force plus `−μλ tanh(‖v_t‖/v_ε)` along the slip), its power is never
//!    positive, and the port work closes against `∫VᵀF_ext`.
//! 2. The figures of today's laws (printed with `--nocapture`): the
//!    obstacle's peak force and impact speed, safe against plain, the
//!    slide's normal force, and the chatter share at 500 Hz and 1 kHz.

use crate::contact_common::*;
use gic::nalgebra::{Vector3, Vector6};
use gic::sim::{paper, ConstantPose, Wall};

#[test]
fn friction_force_is_the_smoothed_coulomb_law_and_never_adds_energy() {
    let table = Wall::new(Vector3::zeros(), Vector3::z(), 1e5, 200.0)
        .unwrap()
        .with_friction(0.4, 2e-3)
        .unwrap();
    for (depth, v) in [
        (1e-3f64, Vector3::new(0.2, 0.0, 0.0)),
        (1e-3, Vector3::new(0.1, 0.0, 0.0)),
        (2e-3, Vector3::new(-0.03, 0.04, -0.01)),
        (5e-4, Vector3::new(1e-4, -2e-4, 0.0)),
        (1e-3, Vector3::new(0.0, 0.0, 0.0)),
    ] {
        let p = Vector3::new(0.3, -0.2, -depth);
        let lambda = (1e5 * depth - 200.0 * v.z).max(0.0);
        let vt = Vector3::new(v.x, v.y, 0.0);
        let f = table.force(&p, &v);
        assert!((f.z - lambda).abs() <= 1e-9 * lambda, "{f} {lambda}");
        // Independent: magnitude μλ tanh(|v_t|/v_ε), direction −v_t.
        let mag = 0.4 * lambda * (vt.norm() / 2e-3).tanh();
        let ft = Vector3::new(f.x, f.y, 0.0);
        assert!(
            (ft.norm() - mag).abs() <= 1e-9 * lambda,
            "{} {mag}",
            ft.norm()
        );
        if vt.norm() > 0.0 {
            assert!(ft.dot(&vt) <= 0.0 && ft.cross(&vt).norm() <= 1e-9 * lambda);
        }
        assert!(table.friction_power(&p, &v) <= 0.0);
        // Off the table: nothing.
        assert_eq!(
            table.force(&Vector3::new(0.0, 0.0, 1e-3), &v),
            Vector3::zeros()
        );
    }
    assert!(Wall::new(Vector3::zeros(), Vector3::z(), 1e5, 0.0)
        .unwrap()
        .with_friction(-0.1, 1e-3)
        .is_err());
    assert!(Wall::new(Vector3::zeros(), Vector3::z(), 1e5, 0.0)
        .unwrap()
        .with_friction(0.3, 0.0)
        .is_err());
}

/// The friction's work on a slide is negative and is what the port books:
/// with `μ = 0.5` the port work ends lower than with `μ = 0` by at least
/// the friction's `μ·min λ·distance` (a lower bound).
#[test]
fn friction_work_is_booked_at_the_port() {
    let model = ur5e();
    let [(_, c1), _, _] = paper::controllers().unwrap();
    let h = 0.002;
    let slide = Slide::new(&model, 0.1);
    let plant = TestPlant::model(&model);
    let work = |mu: f64| {
        let wall = table(&model, 1e5, mu);
        let rec = run(
            &c1,
            &model,
            &plant,
            &wall,
            &slide,
            &slide_q0(),
            h,
            SLIDE_DURATION,
        );
        let c = contact(&model, &wall, &rec, h, 1.2, SLIDE_END);
        let x0 = rec
            .samples
            .iter()
            .find(|s| s.t >= 1.2)
            .unwrap()
            .pose
            .translation()
            .x;
        let x1 = rec
            .samples
            .iter()
            .find(|s| s.t >= SLIDE_END)
            .unwrap()
            .pose
            .translation()
            .x;
        (rec.samples.last().unwrap().port_work, c, x1 - x0)
    };
    let (w0, _, _) = work(0.0);
    let (w1, c, dx) = work(0.5);
    println!("port work: frictionless {w0:.4} J, mu 0.5 {w1:.4} J; slid {dx:.4} m, normal force {:.2}..{:.2} N", c.force_min, c.force_max);
    assert!(dx > 0.1, "the tool slid {dx} m");
    assert!(c.force_min > 0.0, "the tool left the table: {c:?}");
    assert!(w0 - w1 >= 0.5 * c.force_min * dx, "{w0} {w1}");
}

fn figures_obstacle(h: f64, k: f64) {
    let model = ur5e();
    let tr = paper::regulation(&model);
    let wall = obstacle(&model, k, 0.03);
    for (name, c) in paper::controllers().unwrap() {
        let s = safe(c, &model, h);
        let plant = TestPlant::model(&model);
        let p = run(&c, &model, &plant, &wall, &tr, &paper::q0(), h, 2.0);
        let q = run(&s, &model, &plant, &wall, &tr, &paper::q0(), h, 2.0);
        let (cp, cs) = (
            contact(&model, &wall, &p, h, 0.0, 2.0),
            contact(&model, &wall, &q, h, 0.0, 2.0),
        );
        println!(
            "obstacle {k:.0e} N/m at {:.0} Hz, {name}: peak plain {:.1} N safe {:.1} N (x{:.3}); impact speed plain {:.3} safe {:.3} m/s",
            1.0 / h,
            cp.peak,
            cs.peak,
            cs.peak / cp.peak,
            cp.impact_speed,
            cs.impact_speed
        );
        assert!(cp.peak > 10.0 && cs.peak > 10.0, "no impact: {cp:?} {cs:?}");
    }
}

#[test]
fn obstacle_figures_500hz() {
    figures_obstacle(0.002, 1e5);
}

#[test]
fn obstacle_figures_1khz() {
    figures_obstacle(0.001, 1e5);
}

fn figures_slide(h: f64) {
    let model = ur5e();
    let wall = table(&model, 1e5, 0.3);
    let slide = Slide::new(&model, 0.1);
    for (name, c) in paper::controllers().unwrap() {
        let s = safe(c, &model, h);
        let plant = TestPlant::model(&model);
        for (law, rec) in [
            (
                "plain",
                run(
                    &c,
                    &model,
                    &plant,
                    &wall,
                    &slide,
                    &slide_q0(),
                    h,
                    SLIDE_DURATION,
                ),
            ),
            (
                "safe",
                run(
                    &s,
                    &model,
                    &plant,
                    &wall,
                    &slide,
                    &slide_q0(),
                    h,
                    SLIDE_DURATION,
                ),
            ),
        ] {
            let m = contact(&model, &wall, &rec, h, 1.2, SLIDE_DURATION);
            let (j, share) = m.chatter.worst();
            println!(
                "slide at {:.0} Hz, {name} {law}: normal force {:.2}..{:.2} N (end {:.2}); chatter share {:.3} (joint {}, from {:.2} s), per joint {:?}",
                1.0 / h,
                m.force_min,
                m.force_max,
                m.final_force,
                share,
                j + 1,
                m.chatter.window_start[j] + 1.2,
                m.chatter.share.as_slice()
            );
            assert!(m.force_min > 0.0, "the tool left the table: {m:?}");
        }
    }
}

#[test]
fn slide_figures_500hz() {
    figures_slide(0.002);
}

#[test]
fn slide_figures_1khz() {
    figures_slide(0.001);
}

#[test]
fn slide_target_holds_still_after_the_slide() {
    // The slide's hold matches a constant pose at its end.
    let model = ur5e();
    let slide = Slide::new(&model, 0.1);
    let end = gic::sim::Trajectory::desired(&slide, SLIDE_DURATION);
    let held = gic::sim::Trajectory::desired(&ConstantPose::new(end.pose), 0.0);
    assert_eq!(end, held);
    assert_eq!(end.velocity, Vector6::zeros());
}
