//! The safety layer reaches the goal as the baseline does (issue 17):
//! on plants that are not the controller's model, with actuators that clip,
//! joint ranges that stop hard and the robot compensating gravity itself,
//! at 500 Hz on the UR5e and 1 kHz on the Panda, `SafeController` settles
//! no later than 1.5× (+0.5 s) the plain law with each torque clamped to its
//! limit and a ros2_control-style soft limiter ("clip"), wherever that
//! baseline settles within 1.2× the speed limits and without touching a
//! range; it settles within 8 s in regulation; every commanded torque is
//! within its limit, every speed within 1.2× its limit, no joint reaches
//! the end of its range, and the tank never empties.
//!
//! "Settles" = within 5 mm and 0.05 rad from then on (sampled every 10 ms).

use crate::safety_common;

use gic::control::{Controller, Limits};
use gic::nalgebra::{SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{paper, Trajectory};
use safety_common::{
    assert_always_safe, panda, panda_start, run, settle, ur5e, Law, Run, TestPlant,
};
use std::f64::consts::PI;

/// One case's three runs and the claims on them.
#[allow(clippy::too_many_arguments)]
fn check_case<const N: usize>(
    label: &str,
    controller: Controller,
    model: &SerialArm<N>,
    plant: &TestPlant<N>,
    limits: &Limits<N>,
    h: f64,
    duration: f64,
    trajectory: &dyn Trajectory,
    q0: SVector<f64, N>,
    regulation: bool,
) -> (Run, Run) {
    let clip = run(
        Law::Clip,
        controller,
        model,
        plant,
        limits,
        h,
        duration,
        trajectory,
        q0,
    );
    let safe = run(
        Law::Safe,
        controller,
        model,
        plant,
        limits,
        h,
        duration,
        trajectory,
        q0,
    );
    println!(
        "{label} on {}: clip {} (q̇ {:.2}, stops {}), safe {} (τ {:.2}, q̇ {:.2}, stops {}, tank ≥ {:.2} J, α ≥ {:.2}, governed {}, final {:.1e} m {:.1e} rad)",
        plant.name,
        settle(clip.settle),
        clip.peak_speed,
        clip.stops,
        settle(safe.settle),
        safe.peak_torque,
        safe.peak_speed,
        safe.stops,
        safe.min_tank,
        safe.min_tank_weight,
        safe.governed,
        safe.final_position,
        safe.final_rotation
    );
    let at = format!("{label} on {}", plant.name);
    assert_always_safe(&at, &safe);
    assert!(safe.peak_speed <= 1.2, "{at}: speed {}", safe.peak_speed);
    if regulation {
        assert!(safe.settle.is_some_and(|t| t <= 8.0), "{at}: never settled");
    }
    if let Some(t_clip) = clip.settle {
        if clip.peak_speed <= 1.2 && clip.stops == 0 {
            let bound = 1.5 * t_clip + 0.5;
            assert!(
                safe.settle.is_some_and(|t| t <= bound),
                "{at}: safe {} against clip {t_clip:.2} s",
                settle(safe.settle)
            );
        }
    }
    (clip, safe)
}

fn ur5e_plants(model: &SerialArm<6>) -> Vec<TestPlant<6>> {
    vec![
        TestPlant::model(model),
        TestPlant::scaled("inertia ×0.5", model, 0.5),
        TestPlant::scaled("inertia ×2", model, 2.0),
        TestPlant::damped("joint damping 0.5", model, 0.5),
        TestPlant::payload("undeclared 1 kg", model, 1.0),
    ]
}

/// The paper's regulation and tracking on the UR5e at 500 Hz, five plants,
/// three laws.
#[test]
fn ur5e_reaches_the_goal_as_the_baseline_does() {
    let model = ur5e();
    let limits = Limits::ur5e();
    for (name, c) in paper::controllers().unwrap() {
        for plant in ur5e_plants(&model) {
            let regulation = paper::regulation(&model);
            let label = format!("UR5e regulation {name}");
            // An undeclared payload sags m·g/k_t (0.1 m here): no settling to 5 mm.
            let holds = plant.name.starts_with("undeclared");
            let (_, safe) = check_case(
                &label,
                c,
                &model,
                &plant,
                &limits,
                0.002,
                8.0,
                &regulation,
                paper::q0(),
                !holds,
            );
            if holds {
                assert!(
                    safe.final_position < 1.3 * 9.81 / 100.0,
                    "{label}: sag {}",
                    safe.final_position
                );
            }
            let tracking = paper::tracking_trajectory(&model);
            let label = format!("UR5e tracking {name}");
            check_case(
                &label,
                c,
                &model,
                &plant,
                &limits,
                0.002,
                8.0,
                &tracking,
                paper::q0(),
                false,
            );
        }
    }
}

fn panda_plants(model: &SerialArm<7>) -> Vec<TestPlant<7>> {
    vec![
        TestPlant::model(model),
        TestPlant::scaled("inertia ×0.5", model, 0.5),
        TestPlant::scaled("inertia ×2", model, 2.0),
        TestPlant::damped("joint damping 0.5", model, 0.5),
    ]
}

/// The Panda at 1 kHz from [`panda_start`], the URDF's limits and ranges:
/// regulation to the README offset rotated by 1.0, 2.0 and π − 0.01 rad,
/// and tracking to the last, on four plants, three laws.
#[test]
fn panda_reaches_the_goal_as_the_baseline_does() {
    let model = panda();
    let limits = Limits::from_arm(&model).unwrap();
    let base = paper::Case::with_offset(&model, panda_start(), Vector3::new(0.1, 0.2, -0.1));
    for (name, c) in paper::controllers().unwrap() {
        for plant in panda_plants(&model) {
            for angle in [1.0, 2.0, PI - 0.01] {
                let case = base.with_rotation_angle(angle);
                let label = format!("Panda regulation {angle:.2} rad {name}");
                check_case(
                    &label,
                    c,
                    &model,
                    &plant,
                    &limits,
                    0.001,
                    8.0,
                    &case.regulation(&model),
                    panda_start(),
                    true,
                );
            }
            let label = format!("Panda tracking {name}");
            check_case(
                &label,
                c,
                &model,
                &plant,
                &limits,
                0.001,
                8.0,
                &base.tracking(&model),
                panda_start(),
                false,
            );
        }
    }
}

/// An undeclared payload of the rated mass (UR5e 5 kg, Panda 3 kg), held at
/// the start pose: the layer holds it within the limits, with a static sag
/// within 1.3× the plain law's `m·g/k_t` (`k_t = 100` N/m) wherever the
/// plain law holds it within the limits, and no joint at its range.
#[test]
fn rated_payload_is_held() {
    fn hold<const N: usize>(
        label: &str,
        model: &SerialArm<N>,
        limits: &Limits<N>,
        h: f64,
        q0: SVector<f64, N>,
        mass: f64,
    ) {
        let plant = TestPlant::payload("rated payload", model, mass);
        let target = gic::sim::ConstantPose::new(model.forward_kinematics(&q0));
        let sag = mass * 9.81 / 100.0;
        for (name, c) in paper::controllers().unwrap() {
            let plain = run(Law::Plain, c, model, &plant, limits, h, 6.0, &target, q0);
            let safe = run(Law::Safe, c, model, &plant, limits, h, 6.0, &target, q0);
            println!(
                "{label} {name}, {mass} kg: m·g/k_t = {sag:.3} m; plain sag {:.3} m (applied {:.2}, stops {}), safe sag {:.3} m (τ {:.2}, q̇ {:.2}, stops {}, tank ≥ {:.2} J)",
                plain.final_position,
                plain.peak_applied,
                plain.stops,
                safe.final_position,
                safe.peak_torque,
                safe.peak_speed,
                safe.stops,
                safe.min_tank
            );
            assert!(
                safe.peak_torque <= 1.0 && safe.peak_speed <= 1.2,
                "{label} {name}"
            );
            assert_eq!(safe.stops, 0, "{label} {name}");
            if plain.peak_applied < 1.0 && plain.stops == 0 {
                assert!(
                    safe.final_position <= 1.3 * sag,
                    "{label} {name}: sag {}",
                    safe.final_position
                );
            }
        }
    }
    hold("UR5e", &ur5e(), &Limits::ur5e(), 0.002, paper::q0(), 5.0);
    let panda = panda();
    hold(
        "Panda",
        &panda,
        &Limits::from_arm(&panda).unwrap(),
        0.001,
        panda_start(),
        3.0,
    );
}
