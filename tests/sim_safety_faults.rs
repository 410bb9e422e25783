//! The safety layer under the faults of a real loop (issue 17, "what holds"):
//! encoder quantization (1e−4 rad), noise on the measured joint speeds
//! (±0.01 rad/s), a one-period delay between measurement and actuation, and
//! 5 % of the commands lost in bursts of up to 7 periods (the robot holds its
//! last command), all at once, on plants that are not the controller's model
//! (inertia ×0.5 and ×2, an undeclared payload), with actuators that clip and
//! joint ranges that stop hard.
//!
//! Everywhere: no step fails, every commanded torque stays within its limit,
//! no joint reaches its range, the tank never empties. On the model and the
//! ×2 plant, regulation and tracking also settle within 8 s with every speed
//! within 1.2× its limit (the clipped baseline, printed beside, never settles
//! on the model UR5e under these faults). The ×0.5 plant with the delay is
//! past the sampled loop's default margin (`DEFAULT_SAMPLING_MARGIN` is the
//! limit with a one-period delay on the model, or without delay on a plant
//! 2× lighter, not both; it needs a margin below 0.5): there only the first
//! claims hold. The wrist crossing
//! completes under the faults with `with_sampling_margin(0.8)`; at the
//! default margin the delay and the lost bursts together leave a limit cycle
//! of a few cm at its end pose, where the damping scale acts
//! (`proofs-notes/safety.md` §12).
//!
//! "Settles" = within 5 mm and 0.05 rad from then on (sampled every 10 ms).

use crate::safety_common;

use gic::control::{Controller, Desired, Limits};
use gic::nalgebra::{SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use gic::sim::{paper, JointPath, Trajectory};
use safety_common::{
    assert_always_safe, panda, run_with, settle, ur5e, Faults, Law, Run, TestPlant,
};
use std::f64::consts::PI;

/// The faults of every run here: a burst starts with probability 0.0132
/// per period and lasts 1–7 periods (4 on average), so about 5 % of the
/// commands are lost.
fn faults(seed: u64) -> Faults {
    Faults {
        quantization: 1e-4,
        velocity_noise: 0.01,
        delay: true,
        loss_start: 0.0132,
        burst: 7,
        seed,
        sampling_margin: None,
    }
}

/// The safe run (and, for the message, the clipped baseline's) of one case
/// under `f`, with the claims that hold for every case.
#[allow(clippy::too_many_arguments)]
fn check<const N: usize>(
    label: &str,
    controller: Controller,
    model: &SerialArm<N>,
    plant: &TestPlant<N>,
    limits: &Limits<N>,
    h: f64,
    duration: f64,
    trajectory: &dyn Trajectory,
    q0: SVector<f64, N>,
    f: &Faults,
) -> Run {
    let go = |law| {
        run_with(
            law, controller, model, plant, limits, h, duration, trajectory, q0, f,
        )
    };
    let (clip, safe) = (go(Law::Clip), go(Law::Safe));
    let steps = (duration / h).round();
    let lost = safe.lost as f64 / steps;
    println!(
        "{label} on {}: lost {:.1} %; clip {} (q̇ {:.2}, stops {}); safe {} (τ {:.3}, q̇ {:.2}, stops {}, tank ≥ {:.2} J, final {:.1e} m {:.1e} rad)",
        plant.name,
        100.0 * lost,
        settle(clip.settle),
        clip.peak_speed,
        clip.stops,
        settle(safe.settle),
        safe.peak_torque,
        safe.peak_speed,
        safe.stops,
        safe.min_tank,
        safe.final_position,
        safe.final_rotation
    );
    let at = format!("{label} on {}", plant.name);
    // The faults were there: 3–7 % of the commands lost.
    assert!((0.03..0.07).contains(&lost), "{at}: lost {lost}");
    assert_always_safe(&at, &safe);
    safe
}

/// The claims of the model and the ×2 plant beyond [`check`]'s: settled
/// within 8 s, every speed within 1.2× its limit.
fn settles(at: &str, plant: &str, safe: &Run) {
    if plant == "model" || plant == "inertia ×2" {
        assert!(
            safe.settle.is_some_and(|t| t <= 8.0),
            "{at} on {plant}: never settled"
        );
        assert!(
            safe.peak_speed <= 1.2,
            "{at} on {plant}: speed {}",
            safe.peak_speed
        );
    }
}

/// The plants of the UR5e runs: the model, inertia ×0.5 and ×2, an
/// undeclared 2 kg payload.
fn ur5e_plants(model: &SerialArm<6>) -> [TestPlant<6>; 4] {
    [
        TestPlant::model(model),
        TestPlant::scaled("inertia ×0.5", model, 0.5),
        TestPlant::scaled("inertia ×2", model, 2.0),
        TestPlant::payload("undeclared 2 kg", model, 2.0),
    ]
}

/// The paper's regulation and tracking at 500 Hz, three laws, four plants.
#[test]
fn ur5e_holds_its_guarantees_under_faults() {
    let model = ur5e();
    let limits = Limits::ur5e();
    let plants = ur5e_plants(&model);
    let mut seed = 1;
    for (name, c) in paper::controllers().unwrap() {
        for plant in &plants {
            seed += 1;
            let f = faults(seed);
            let regulation = paper::regulation(&model);
            let label = format!("UR5e regulation {name}");
            let safe = check(
                &label,
                c,
                &model,
                plant,
                &limits,
                0.002,
                8.0,
                &regulation,
                paper::q0(),
                &f,
            );
            settles(&label, plant.name, &safe);
            if plant.name.starts_with("undeclared") {
                // m·g/k_t = 2 · 9.81 / 100 = 0.196 m.
                assert!(
                    safe.final_position < 1.3 * 2.0 * 9.81 / 100.0,
                    "{label}: sag {}",
                    safe.final_position
                );
            }
            let tracking = paper::tracking_trajectory(&model);
            let label = format!("UR5e tracking {name}");
            let safe = check(
                &label,
                c,
                &model,
                plant,
                &limits,
                0.002,
                8.0,
                &tracking,
                paper::q0(),
                &f,
            );
            settles(&label, plant.name, &safe);
        }
    }
}

/// Tracking a joint path through `q₅ = 0` (2 s, then 1 s at its end) under
/// the faults: every run keeps [`check`]'s claims, and with
/// `with_sampling_margin(0.8)` the run on the model ends at the path's end.
#[test]
fn ur5e_wrist_crossing_completes_under_faults() {
    let model = ur5e();
    let limits = Limits::ur5e();
    let qa = paper::q0();
    let qb = Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4);
    let path = JointPath::new(&model, qa, qb, 2.0).unwrap();
    for (i, (name, c)) in paper::controllers().unwrap().into_iter().enumerate() {
        let f = faults(100 + i as u64);
        let label = format!("UR5e wrist crossing {name}");
        for plant in [
            TestPlant::model(&model),
            TestPlant::scaled("inertia ×0.5", &model, 0.5),
            TestPlant::scaled("inertia ×2", &model, 2.0),
        ] {
            check(
                &label, c, &model, &plant, &limits, 0.002, 3.0, &path, qa, &f,
            );
        }
        let margin = Faults {
            sampling_margin: Some(0.8),
            ..f
        };
        let label = format!("UR5e wrist crossing {name}, sampling margin 0.8");
        let plant = TestPlant::model(&model);
        let safe = check(
            &label, c, &model, &plant, &limits, 0.002, 3.0, &path, qa, &margin,
        );
        assert!(
            safe.settle.is_some() && safe.peak_speed <= 1.2,
            "{label}: ends {} m off, speed {}",
            safe.final_position,
            safe.peak_speed
        );
    }
}

/// The Panda at 1 kHz from the ready pose with joint 5 at −0.5 rad,
/// regulation to the README offset rotated by π − 0.01 rad: three laws,
/// three plants.
#[test]
fn panda_holds_its_guarantees_under_faults() {
    let model = panda();
    let limits = Limits::from_arm(&model).unwrap();
    let q0 = SVector::<f64, 7>::from([
        0.0,
        -PI / 4.0,
        0.0,
        -3.0 * PI / 4.0,
        -0.5,
        PI / 2.0,
        PI / 4.0,
    ]);
    let case = paper::Case::with_offset(&model, q0, Vector3::new(0.1, 0.2, -0.1))
        .with_rotation_angle(PI - 0.01);
    let mut seed = 200;
    for (name, c) in paper::controllers().unwrap() {
        for plant in [
            TestPlant::model(&model),
            TestPlant::scaled("inertia ×0.5", &model, 0.5),
            TestPlant::scaled("inertia ×2", &model, 2.0),
        ] {
            seed += 1;
            let label = format!("Panda regulation π − 0.01 {name}");
            let safe = check(
                &label,
                c,
                &model,
                &plant,
                &limits,
                0.001,
                8.0,
                &case.regulation(&model),
                q0,
                &faults(seed),
            );
            settles(&label, plant.name, &safe);
        }
    }
}

/// A run-time target change as the stack sends it: `start` until `at`,
/// then `start · exp(jump)` (a planner's new goal, zero velocity).
struct TargetJump {
    start: Pose,
    jumped: Pose,
    at: f64,
}

impl Trajectory for TargetJump {
    fn desired(&self, t: f64) -> Desired {
        Desired::at_rest(if t < self.at { self.start } else { self.jumped })
    }
}

/// A 10 Hz zero-order-held target stream: `start` moved along `dir` by
/// `length` over `duration`, each sample held for 0.1 s, no `V_d`.
struct HeldStream {
    start: Pose,
    step: Vector3<f64>,
    samples: usize,
}

impl Trajectory for HeldStream {
    fn desired(&self, t: f64) -> Desired {
        let k = ((t / 0.1).floor() as usize).min(self.samples);
        let p = self.start.translation() + self.step * k as f64;
        Desired::at_rest(Pose::new(*self.start.rotation(), p))
    }
}

/// Issue 23.2 under the faults: a 10 cm / 30° target jump (paid from the
/// tank over several steps: 16.6 J against the 5 J reserve) and a 10 Hz
/// held stream along 20 cm, GIC-1 and GIC-2, at 500 Hz, on the model, the
/// ×0.5 and ×2 plants and an undeclared 2 kg payload: every claim of
/// [`check`] (no failed step, every torque within its limit, no range
/// stop, the tank never empty), and on the model and the ×2 plant settled
/// within 12 s of the start with every speed within 1.2× its limit (the ×2
/// plant is slow even without faults: the jump settles 8.6 s after the
/// start, 10.9–11.0 s under them; the model 6.3 s).
///
/// With `with_sampling_margin(0.8)`, the margin for a loop with a
/// one-period delay (as for the wrist crossing above): at the default
/// margin the jump's end pose (near `q₀`) keeps a limit cycle under the
/// delay and the lost bursts together, as the wrist crossing's does
/// (measured on the model, GIC-1: never settled, 25 mm / 2.6e−3 rad off
/// after 8 s, peak speed 1.25× its limit; with the delay alone, or the
/// losses alone, it settles in 4.67 / 4.71 s; at 0.8 with every fault,
/// 6.31 s at 0.80×; the clipped baseline never settles, 1.52×).
#[test]
fn ur5e_run_time_changes_hold_under_faults() {
    let model = ur5e();
    let limits = Limits::ur5e();
    let plants = ur5e_plants(&model);
    let q0 = paper::q0();
    let start = model.forward_kinematics(&q0);
    let jump = TargetJump {
        start,
        jumped: start * se3::exp(&Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, PI / 6.0)),
        at: 0.5,
    };
    let stream = HeldStream {
        start,
        step: Vector3::new(0.0, 0.01, 0.0),
        samples: 20,
    };
    let mut seed = 100;
    for (name, c) in paper::controllers().unwrap().into_iter().take(2) {
        for plant in &plants {
            for (case, trajectory) in [
                ("jump", &jump as &dyn Trajectory),
                ("10 Hz stream", &stream as &dyn Trajectory),
            ] {
                seed += 1;
                let label = format!("UR5e {case} {name}");
                let safe = check(
                    &label,
                    c,
                    &model,
                    plant,
                    &limits,
                    0.002,
                    12.0,
                    trajectory,
                    q0,
                    &Faults {
                        sampling_margin: Some(0.8),
                        ..faults(seed)
                    },
                );
                if plant.name == "model" || plant.name == "inertia ×2" {
                    assert!(
                        safe.settle.is_some_and(|t| t <= 12.0),
                        "{label} on {}: never settled",
                        plant.name
                    );
                    assert!(
                        safe.peak_speed <= 1.2,
                        "{label} on {}: speed {}",
                        plant.name,
                        safe.peak_speed
                    );
                }
                if plant.name.starts_with("undeclared") {
                    // The sag m·g/k_t = 0.196 m (measured 0.200 m).
                    assert!(
                        safe.final_position < 1.3 * 2.0 * 9.81 / 100.0,
                        "{label}: sag {}",
                        safe.final_position
                    );
                }
            }
        }
    }
}
