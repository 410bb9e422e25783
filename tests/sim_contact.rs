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
        let rec = run_slide(&c1, &model, &plant, &wall, &slide, h, SLIDE_DURATION);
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
    let wall = obstacle(&model, k, 0.03);
    for (name, c) in paper::controllers().unwrap() {
        let s = safe(c, &model, h);
        let plant = TestPlant::model(&model);
        let p = run_regulation(&c, &model, &plant, &wall, h, 2.0);
        let q = run_regulation(&s, &model, &plant, &wall, h, 2.0);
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
                run_slide(&c, &model, &plant, &wall, &slide, h, SLIDE_DURATION),
            ),
            (
                "safe",
                run_slide(&s, &model, &plant, &wall, &slide, h, SLIDE_DURATION),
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

/// Issue 24 item 2: a target 10 cm behind a stiff table at 1000 N/m ends
/// pressing at most the cap (30 N), at rest; without the cap it presses
/// 100 N. All three laws, on plants that are not the model, tables of
/// 1e4 to 1e6 N/m, 500 Hz.
#[test]
fn force_cap_holds_behind_a_stiff_wall() {
    let model = ur5e();
    let h = 0.002;
    let press = Slide::press(&model, 0.1);
    let cap = 30.0;
    for (name, c) in stiff_laws(1000.0) {
        let capped = safe(c, &model, h).with_max_wrench(cap, 5.0).unwrap();
        let plain_safe = safe(c, &model, h);
        for plant in plants(&model) {
            for k in [1e4, 1e5, 1e6] {
                let wall = table(&model, k, 0.0);
                let rec = run_slide(&capped, &model, &plant, &wall, &press, h, 3.0);
                let m = contact(&model, &wall, &rec, h, 2.5, 3.0);
                println!(
                    "cap {cap} N, {name}, {}, {k:.0e} N/m: final force {:.3} N, range over the last 0.5 s {:.3}..{:.3} N, final speed {:.2e} m/s, peak {:.1} N",
                    plant.name, m.final_force, m.force_min, m.force_max, m.final_speed, m.peak
                );
                assert!(
                    m.force_max <= cap * 1.001,
                    "{name} {} {k}: {m:?}",
                    plant.name
                );
                assert!(
                    m.force_min >= 0.9 * cap,
                    "{name} {} {k}: not pressing {m:?}",
                    plant.name
                );
                assert!(
                    m.final_speed <= 1e-3,
                    "{name} {} {k}: not at rest {m:?}",
                    plant.name
                );
            }
        }
        // Without the cap: K·e = 100 N.
        let wall = table(&model, 1e5, 0.0);
        let plant = TestPlant::model(&model);
        let rec = run_slide(&plain_safe, &model, &plant, &wall, &press, h, 3.0);
        let m = contact(&model, &wall, &rec, h, 2.5, 3.0);
        println!("no cap, {name}: final force {:.2} N", m.final_force);
        assert!((m.final_force - 100.0).abs() <= 2.0, "{name}: {m:?}");
    }
}

/// Issue 24 item 3: sliding 20 cm along a frictional table (μ = 0.3) with
/// the target on its surface and a feed-forward wrench of 10 N into it,
/// the normal force stays within 10 ± 2 N from the end of the descent on;
/// the plain law and the safety layer, all three laws, plants that are
/// not the model, tables of 1e4 to 1e6 N/m, 500 Hz and 1 kHz.
#[test]
fn feed_forward_wrench_presses_10_n_while_sliding() {
    let model = ur5e();
    let slide = Slide::new(&model, 0.0).pressing(10.0);
    for h in [0.002, 0.001] {
        for (name, c) in paper::controllers().unwrap() {
            let s = safe(c, &model, h);
            for plant in plants(&model) {
                for k in [1e4, 1e5, 1e6] {
                    let wall = table(&model, k, 0.3);
                    // The plain law is the paper's: at 500 Hz on the ×0.5 plant its
                    // wrist damping is past the sampled bound and it chatters (the
                    // figures above); it is run on the model and the damped plant.
                    let laws: &[(&str, &dyn gic::sim::ArmController)] =
                        if plant.name == "model" || plant.name == "joint damping 2" {
                            &[("plain", &c), ("safe", &s)]
                        } else {
                            &[("safe", &s)]
                        };
                    for &(law, ctl) in laws {
                        let rec = run_slide(ctl, &model, &plant, &wall, &slide, h, SLIDE_DURATION);
                        let m = contact(&model, &wall, &rec, h, SLIDE_DESCENT, SLIDE_DURATION);
                        let x = rec.samples.last().unwrap().pose.translation().x
                            - rec.samples[0].pose.translation().x;
                        println!(
                            "F_ff 10 N at {:.0} Hz, {name} {law}, {}, {k:.0e} N/m: normal force {:.2}..{:.2} N, slid {:.3} m",
                            1.0 / h, plant.name, m.force_min, m.force_max, x
                        );
                        assert!(
                            m.force_min >= 8.0 && m.force_max <= 12.0,
                            "{name} {law} {} {k} at {h}: {m:?}",
                            plant.name
                        );
                        assert!(x > 0.15, "{name} {law}: slid {x} m");
                    }
                }
            }
        }
    }
}

/// Issue 24 item 1: with the damping bound taken mode by mode
/// (`with_modal_damping`), the layer hits a stiff obstacle no harder than
/// the plain law: safe peak force ≤ 1.1× the plain law's, all three laws,
/// obstacles of 1e4 to 1e6 N/m, 500 Hz and 1 kHz, on the model, the
/// damped plant and inertia ×2 (on inertia ×0.5 the plain law is past its
/// sampled bound at 500 Hz; there the figures are printed and the layer's
/// peak must stay below the plain law's at 1 kHz).
#[test]
fn no_harder_than_the_plain_law() {
    let model = ur5e();
    for h in [0.002, 0.001] {
        for (name, c) in paper::controllers().unwrap() {
            let s = safe_for_impact(c, &model, h);
            for plant in plants(&model) {
                for k in [1e4, 1e5, 1e6] {
                    let wall = obstacle(&model, k, 0.03);
                    let p = run_regulation(&c, &model, &plant, &wall, h, 1.5);
                    let q = run_regulation(&s, &model, &plant, &wall, h, 1.5);
                    let (cp, cs) = (
                        contact(&model, &wall, &p, h, 0.0, 1.5),
                        contact(&model, &wall, &q, h, 0.0, 1.5),
                    );
                    println!(
                        "impact {k:.0e} N/m at {:.0} Hz, {name}, {}: peak plain {:.1} N, modal safe {:.1} N (x{:.3}); impact speed {:.3} / {:.3} m/s",
                        1.0 / h, plant.name, cp.peak, cs.peak, cs.peak / cp.peak, cp.impact_speed, cs.impact_speed
                    );
                    assert!(cp.peak > 10.0 && cs.peak > 10.0, "no impact");
                    if plant.name != "inertia x0.5" || h == 0.001 {
                        assert!(
                            cs.peak <= 1.1 * cp.peak,
                            "{name} {} {k} at {h}: {} > 1.1 × {}",
                            plant.name,
                            cs.peak,
                            cp.peak
                        );
                    }
                }
            }
        }
    }
}

/// Issue 24 item 4: calm while sliding: on the slide with friction
/// (μ = 0.3 and 0.6), the feed-forward wrench, the force cap and the modal
/// damping active, the commanded torque rate changes sign on at most 25 %
/// of a joint's steps in any 0.5 s window (steps below 0.1 % of the limit
/// ignored), 500 Hz and 1 kHz, plants that are not the model, tables of
/// 1e4 to 1e6 N/m.
#[test]
fn calm_while_sliding() {
    let model = ur5e();
    let slide = Slide::new(&model, 0.0).pressing(10.0);
    for h in [0.002, 0.001] {
        for (name, c) in paper::controllers().unwrap() {
            let s = safe_for_contact(c, &model, h);
            for plant in plants(&model) {
                for (k, mu) in [(1e4, 0.3), (1e5, 0.6), (1e6, 0.3)] {
                    let wall = table(&model, k, mu);
                    let rec = run_slide(&s, &model, &plant, &wall, &slide, h, SLIDE_DURATION);
                    let m = contact(&model, &wall, &rec, h, 0.0, SLIDE_DURATION);
                    let (j, share) = m.chatter.worst();
                    println!(
                        "calm at {:.0} Hz, {name}, {}, {k:.0e} N/m, mu {mu}: chatter share {share:.3} (joint {})",
                        1.0 / h, plant.name, j + 1
                    );
                    assert!(share <= 0.25, "{name} {} {k} at {h}: {m:?}", plant.name);
                }
            }
        }
    }
}

/// The plant's sub-step of these tests ([`PLANT_SUBSTEPS`]) resolves the
/// contact: on the stiffest cases (the lightest plant, 500 Hz: the plain
/// law's impact on 1e6 N/m, whose peak moved most between sub-steps, and
/// the safe layer sliding on 1e5 N/m at μ = 0.6, the friction's steepest
/// slope), the figures at `h/10` agree with `h/40` within 1 % and the
/// chatter share within 0.01.
#[test]
fn plant_sub_steps_resolve_the_contact() {
    let model = ur5e();
    let h = 0.002;
    let light = &plants(&model)[1];
    assert_eq!(light.name, "inertia x0.5");
    let close = |a: f64, b: f64| (a - b).abs() <= 0.01 * b.abs();

    let gic2 = paper::controllers().unwrap()[1].1;
    let wall = obstacle(&model, 1e6, 0.03);
    let target = paper::regulation(&model);
    let [coarse, fine] = [PLANT_SUBSTEPS, 40].map(|n| {
        let rec = run(
            &gic2,
            &model,
            light,
            &wall,
            &target,
            &paper::q0(),
            h,
            1.5,
            n,
        );
        contact(&model, &wall, &rec, h, 0.0, 1.5)
    });
    println!("impact at h/{PLANT_SUBSTEPS} and h/40: peak {:.2} / {:.2} N, impact speed {:.4} / {:.4} m/s", coarse.peak, fine.peak, coarse.impact_speed, fine.impact_speed);
    assert!(fine.peak > 1000.0, "no hard impact: {fine:?}");
    assert!(close(coarse.peak, fine.peak), "{coarse:?}\n{fine:?}");
    assert!(
        close(coarse.impact_speed, fine.impact_speed),
        "{coarse:?}\n{fine:?}"
    );

    let gic1 = paper::controllers().unwrap()[0].1;
    let safe = safe_for_contact(gic1, &model, h);
    let wall = table(&model, 1e5, 0.6);
    let slide = Slide::new(&model, 0.0).pressing(10.0);
    let [coarse, fine] = [PLANT_SUBSTEPS, 40].map(|n| {
        let rec = run(
            &safe,
            &model,
            light,
            &wall,
            &slide,
            &slide_q0(),
            h,
            SLIDE_DURATION,
            n,
        );
        contact(&model, &wall, &rec, h, 1.2, SLIDE_DURATION)
    });
    let (share_c, share_f) = (coarse.chatter.worst().1, fine.chatter.worst().1);
    println!(
        "slide at h/{PLANT_SUBSTEPS} and h/40: normal force {:.3}..{:.3} / {:.3}..{:.3} N, chatter share {share_c:.4} / {share_f:.4}",
        coarse.force_min, coarse.force_max, fine.force_min, fine.force_max
    );
    assert!(fine.force_min > 5.0, "not pressing: {fine:?}");
    assert!(
        close(coarse.force_min, fine.force_min) && close(coarse.force_max, fine.force_max),
        "{coarse:?}\n{fine:?}"
    );
    assert!((share_c - share_f).abs() <= 0.01, "{share_c} {share_f}");
}
