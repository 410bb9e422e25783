//! The 7-joint safety layer (`SafeController<7>`) in closed loop on the
//! Franka Panda (example-robot-data URDF, `panda_link0` to `panda_link8`,
//! 0.1 kg·m² armature per joint), with the limits read from the URDF
//! (effort 87/12 N·m, velocity 2.175/2.61 rad/s), the paper's gains and the
//! paper's regulation and tracking cases from the ready pose
//! (`paper::Case::with_offset`, offset (0.1, 0.2, −0.1) m, as
//! `gic reproduce --robot panda`).
//!
//! Plants: the model itself, and plants whose masses, inertias and armature
//! are 0.5× and 2× the model's (the URDF's `<mass>` and `<inertia>` values
//! scaled) or that carry a 1.5 kg payload 0.1 m out along the flange axis
//! the controller does not know of; every plant compensates gravity itself
//! (UR-style `direct_torque`: sent `τ − G_model`, applies `τ − G_model +
//! G_plant`) and saturates at the URDF efforts. Timing: zero-order hold at
//! 500 Hz (2 ms) and 1 kHz; 5 s simulated per run.

use gic::control::{Controller, Limits, SafeController};
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm_on, ArmController, ControlTiming, GravityCompensation, Integrator, Plant,
    Recording, SimConfig, Trajectory,
};
use nalgebra::{Matrix3, SVector, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

type V7 = SVector<f64, 7>;

const URDF: &str = include_str!("../tests/data/panda.urdf");

/// The Panda's URDF with every `<mass>` and `<inertia>` value scaled by `k`.
fn scaled_urdf(k: f64) -> String {
    let mut out = String::with_capacity(URDF.len());
    for line in URDF.lines() {
        let t = line.trim_start();
        if t.starts_with("<mass ") || t.starts_with("<inertia ") {
            // Every attribute of these tags is a number to scale.
            let mut rest = line;
            while let Some(i) = rest.find("=\"") {
                out.push_str(&rest[..i + 2]);
                rest = &rest[i + 2..];
                let j = rest.find('"').unwrap();
                let x: f64 = rest[..j].parse().unwrap();
                out.push_str(&format!("{:e}", x * k));
                rest = &rest[j..];
            }
            out.push_str(rest);
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// The Panda with masses, inertias and armature (0.1 kg·m²) scaled by `k`.
fn panda_scaled(k: f64) -> SerialArm<7> {
    let xml = if k == 1.0 {
        URDF.to_string()
    } else {
        scaled_urdf(k)
    };
    SerialArm::<7>::from_urdf(&xml, "panda_link0", "panda_link8")
        .unwrap()
        .with_armature(&V7::repeat(0.1 * k))
}

fn panda() -> SerialArm<7> {
    panda_scaled(1.0)
}

/// The ready pose, the start of `gic reproduce --robot panda`.
fn ready() -> V7 {
    V7::from([
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ])
}

fn case(arm: &SerialArm<7>) -> paper::Case<7> {
    paper::Case::with_offset(arm, ready(), Vector3::new(0.1, 0.2, -0.1))
}

/// The URDF's effort and velocity limits.
fn limits(arm: &SerialArm<7>) -> Limits<7> {
    let (_, _, velocity, effort) = arm.limit_arrays().unwrap();
    Limits::new(V7::from(effort), V7::from(velocity)).unwrap()
}

fn config(duration: f64, timing: ControlTiming) -> SimConfig {
    SimConfig {
        duration,
        integrator: Integrator::DormandPrince {
            rtol: 1e-10,
            atol: 1e-10,
        },
        timing,
        sample_period: 0.01,
    }
}

/// The plants: name and true arm.
fn plants() -> Vec<(&'static str, SerialArm<7>)> {
    vec![
        ("model", panda()),
        ("inertia ×0.5", panda_scaled(0.5)),
        ("inertia ×2", panda_scaled(2.0)),
        (
            "payload 1.5 kg",
            panda()
                .with_payload(1.5, Vector3::new(0.0, 0.0, 0.1), Matrix3::identity() * 1e-3)
                .unwrap(),
        ),
    ]
}

/// Peak over the run of `maxᵢ |q̇ᵢ|/v_maxᵢ`.
fn peak_speed_ratio(rec: &Recording<7>, l: &Limits<7>) -> f64 {
    rec.samples
        .iter()
        .map(|s| s.qd.zip_map(l.joint_speed(), |v, m| v.abs() / m).max())
        .fold(0.0, f64::max)
}

fn peak_ratio(rec: &Recording<7>, l: &Limits<7>, f: impl Fn(&gic::sim::Sample<7>) -> V7) -> f64 {
    rec.samples
        .iter()
        .map(|s| f(s).zip_map(l.torque(), |t, m| t.abs() / m).max())
        .fold(0.0, f64::max)
}

/// Figures of one run.
struct Figures {
    /// Peak commanded |τᵢ|/τ_maxᵢ.
    commanded: f64,
    /// Peak applied |τᵢ|/τ_maxᵢ (after the plant's gravity compensation and clamp).
    applied: f64,
    /// Peak of what the plant would apply without its clamp, over τ_max.
    unclamped: f64,
    speed: f64,
    position: f64,
    rotation: f64,
    /// Peak position error over the run (m).
    peak_position: f64,
    v_start: f64,
    v_end: f64,
}

fn figures(rec: &Recording<7>, plant: &SerialArm<7>, model: &SerialArm<7>) -> Figures {
    let l = limits(model);
    let (first, end) = (&rec.samples[0], rec.samples.last().unwrap());
    Figures {
        commanded: peak_ratio(rec, &l, |s| s.tau),
        applied: peak_ratio(rec, &l, |s| s.applied),
        unclamped: peak_ratio(rec, &l, |s| {
            s.tau - model.gravity(&s.q) + plant.gravity(&s.q)
        }),
        speed: peak_speed_ratio(rec, &l),
        position: end.position_error.norm(),
        peak_position: rec
            .samples
            .iter()
            .map(|s| s.position_error.norm())
            .fold(0.0, f64::max),
        rotation: end.rotation_error_angle,
        v_start: first.lyapunov,
        v_end: end.lyapunov,
    }
}

fn run(
    truth: &SerialArm<7>,
    model: &SerialArm<7>,
    c: &dyn ArmController<7>,
    target: &dyn Trajectory,
    period: f64,
    duration: f64,
) -> Recording<7> {
    let mut plant = Plant::new(truth);
    plant.gravity_compensation = GravityCompensation::Declared;
    plant.torque_limits = Some(*limits(model).torque());
    simulate_arm_on(
        &plant,
        model,
        c,
        target,
        &ready(),
        &V7::zeros(),
        &config(duration, ControlTiming::ZeroOrderHold { period }),
    )
    .unwrap_or_else(|e| panic!("run failed: {e}"))
}

fn law(c: Controller, period: f64, model: &SerialArm<7>) -> SafeController<7> {
    SafeController::new_unchecked(c, limits(model), period).unwrap()
}

/// The URDF's limits reach the layer unchanged: 87 N·m and 2.175 rad/s on
/// joints 1–4, 12 N·m and 2.61 rad/s on joints 5–7.
#[test]
fn limits_come_from_the_urdf() {
    let l = limits(&panda());
    assert_eq!(
        *l.torque(),
        V7::from([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
    );
    assert_eq!(
        *l.joint_speed(),
        V7::from([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
    );
    // The scaled URDF keeps its limits and scales the inertias.
    let half = panda_scaled(0.5);
    assert_eq!(limits(&half), l);
    let m = panda().mass_matrix(&ready());
    let mh = half.mass_matrix(&ready());
    assert!(
        (mh - m * 0.5).amax() < 1e-12 * m.amax(),
        "{}",
        (mh - m * 0.5).amax()
    );
}

/// All three controllers (paper gains), 500 Hz and 1 kHz, the paper's
/// regulation and tracking cases, on the model and on the three mismatched
/// plants (gravity compensated by the plant, actuators saturating at the
/// URDF efforts): 48 runs of 5 s. Asserted for every run: `Ok` (no
/// `Diverged`), every commanded and every applied torque sample within its
/// limit, every joint within 1.2× its speed limit (measured at most 1.120×,
/// on the ×2 plant in tracking at 500 Hz; at most 0.894× elsewhere);
/// regulation's `V_sat` falls from start to end (19.6 → 17.8 J GIC-1,
/// 30.6 → 17.5–21.6 J GIC-2/GIC-2*: the saturated pull from π − 0.01 is
/// slow, the rotation error is still 2–3.1 rad at 5 s); tracking ends within
/// 0.05 m and 0.05 rad on the model, the ×0.5 plant and the payload plant
/// (measured at most 7.1e−3 m, 7.1e−4 rad).
///
/// Not asserted, because it does not hold: tracking on the ×2 plant. Its
/// shoulder (joint 2) needs about 0.9 of its 87 N·m for gravity alone along
/// the path; what the plant would apply reaches 1.44–1.50× the limit, its
/// actuator clamps, the arm falls behind (peak 0.56–0.60 m) and at 5 s is
/// 0.17–0.21 m (500 Hz) and 0.54 m (1 kHz) from the goal, closing slowly
/// under the saturated pull (elastic bound 0.75 × 12 N·m, set by the
/// wrists). Asserted for it instead: the plant's clamp engaged
/// (unclamped > 1) and the final error is below the run's peak.
#[test]
fn panda_layer_stays_within_the_limits_on_mismatched_plants() {
    let model = panda();
    let c = case(&model);
    let (reg, trk) = (c.regulation(&model), c.tracking(&model));
    for period in [2e-3, 1e-3] {
        for (pname, truth) in plants() {
            for (name, ctl) in paper::controllers().unwrap() {
                let layer = law(ctl, period, &model);
                for (cname, target) in [
                    ("regulation", &reg as &dyn Trajectory),
                    ("tracking", &trk as &dyn Trajectory),
                ] {
                    let rec = run(&truth, &model, &layer, target, period, 5.0);
                    let f = figures(&rec, &truth, &model);
                    println!(
                        "{} Hz, {pname}, {name}, {cname}: peak |τ|/τ_max commanded {:.3}, applied {:.3} (unclamped {:.3}); peak |q̇|/v_max {:.3}; final {:.2e} m (peak {:.3} m), {:.2e} rad; V_sat {:.3} → {:.3e} J",
                        1.0 / period,
                        f.commanded, f.applied, f.unclamped, f.speed, f.position, f.peak_position, f.rotation, f.v_start, f.v_end
                    );
                    let tag = format!("{period} {pname} {name} {cname}");
                    assert!(f.commanded <= 1.0 && f.applied <= 1.0, "{tag}");
                    assert!(f.speed <= 1.2, "{tag}: {}", f.speed);
                    match (cname, pname) {
                        // The heavy plant's shoulder saturates (see the doc):
                        // the run is bounded and recovering, not converged.
                        ("tracking", "inertia ×2") => {
                            assert!(f.unclamped > 1.0, "{tag}: {}", f.unclamped);
                            assert!(f.position < f.peak_position, "{tag}");
                        }
                        ("tracking", _) => {
                            assert!(f.position < 0.05 && f.rotation < 0.05, "{tag}");
                        }
                        _ => assert!(f.v_end < f.v_start, "{tag}"),
                    }
                }
            }
        }
    }
}

/// The plain `Controller` at 500 Hz on the same three mismatched plants
/// (18 runs), for comparison; only `Ok` (no divergence) is asserted, which
/// holds for every run. Measured, printed: the commanded torque reaches
/// 15.5× the limit (GIC-2/GIC-2* regulation, unsaturated `V(0)` = 497 J;
/// GIC-1 403 J) and the plant clamps it; every run exceeds 1.2× a speed
/// limit at some time (1.20× to 3.45×); the runs still end near the goal
/// (at most 0.27 m, GIC-1 regulation on the ×0.5 plant; ×2 tracking within
/// 0.012 m, where the layer's does not converge in 5 s).
#[test]
fn plain_law_on_mismatched_plants_for_comparison() {
    let model = panda();
    let c = case(&model);
    let (reg, trk) = (c.regulation(&model), c.tracking(&model));
    let period = 2e-3;
    for (pname, truth) in plants().into_iter().skip(1) {
        for (name, ctl) in paper::controllers().unwrap() {
            for (cname, target) in [
                ("regulation", &reg as &dyn Trajectory),
                ("tracking", &trk as &dyn Trajectory),
            ] {
                let mut plant = Plant::new(&truth);
                plant.gravity_compensation = GravityCompensation::Declared;
                plant.torque_limits = Some(*limits(&model).torque());
                let res = simulate_arm_on(
                    &plant,
                    &model,
                    &ctl,
                    target,
                    &ready(),
                    &V7::zeros(),
                    &config(5.0, ControlTiming::ZeroOrderHold { period }),
                );
                match res {
                    Ok(rec) => {
                        let f = figures(&rec, &truth, &model);
                        if pname == "model" && cname == "tracking" {
                            let l = limits(&model);
                            let g = peak_ratio(&rec, &l, |s| truth.gravity(&s.q) * 2.0);
                            let ge = truth
                                .gravity(&rec.samples.last().unwrap().q)
                                .zip_map(l.torque(), |t, m| t.abs() / m);
                            println!("PROBE 2G peak {g:.3}, at end {ge:?}");
                        }
                        println!(
                            "plain, {pname}, {name}, {cname}: peak |τ|/τ_max commanded {:.3}, applied {:.3}; peak |q̇|/v_max {:.3}; final {:.2e} m, {:.2e} rad; V {:.3} → {:.3e} J",
                            f.commanded, f.applied, f.speed, f.position, f.rotation, f.v_start, f.v_end
                        );
                    }
                    Err(e) => panic!("plain, {pname}, {name}, {cname}: error {e}"),
                }
            }
        }
    }
}
