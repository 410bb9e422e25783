//! The plant options of `simulate_arm_on`: a true arm that differs from the
//! controller's model, UR-style gravity compensation (`applied − τ =
//! G_plant − G_model` at every sample), actuator torque limits (`applied`
//! clamped to ±limit, in that order), validation of the plant fields, the
//! `ArmController` interface (the model and the previous command it is
//! given), and `SimError`'s time and display for every variant.

use std::cell::RefCell;

use gic::control::{ControlError, Controller, Desired};
use gic::robot::{DhLink, RobotError, SerialArm, StateInput};
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, ArmController, ControlTiming, Divergence,
    GravityCompensation, Integrator, Plant, Recording, SimConfig, SimError,
    DEFAULT_MAX_JOINT_SPEED, DEFAULT_MAX_TORQUE,
};
use nalgebra::Vector6;

/// The plant's gravity compensation: the robot's own (payload declared) or none.
fn compensation(on: bool) -> GravityCompensation<'static> {
    if on {
        GravityCompensation::Declared
    } else {
        GravityCompensation::Off
    }
}

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

/// `arm` with every link's mass and inertia scaled by `k` (same armature).
fn scaled(arm: &SerialArm<6>, k: f64) -> SerialArm<6> {
    let links = arm.links().map(|l| DhLink {
        mass: l.mass * k,
        inertia: l.inertia * k,
        ..l
    });
    SerialArm::new(links).unwrap().with_armature(arm.armature())
}

fn controllers() -> [(&'static str, Controller); 3] {
    paper::controllers().unwrap()
}

fn config(duration: f64) -> SimConfig {
    SimConfig {
        duration,
        ..paper::sim_config()
    }
}

fn run(plant: &Plant, model: &SerialArm<6>, c: &dyn ArmController, duration: f64) -> Recording {
    simulate_arm_on(
        plant,
        model,
        c,
        &paper::regulation(model),
        &paper::q0(),
        &Vector6::zeros(),
        &config(duration),
    )
    .unwrap()
}

/// UR5e UR-published actuator limits (REFERENCE §7), N·m.
fn ur5e_torque_limits() -> Vector6<f64> {
    Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
}

/// A plant 1.5× heavier than the model (and, separately, the seo2024 table
/// as the plant of an official-UR5e model): with gravity compensation the
/// robot applies `τ − G_model(q) + G_plant(q)`, so `applied − τ =
/// G_plant − G_model` at every sample to rounding (measured ≤ 2.5e−14 N·m
/// against differences of up to 27 N·m (×1.5) and 8.4 N·m (seo2024)). Compensation removes the
/// steady-state sag the uncompensated mismatch leaves behind: measured final
/// position errors 2.3e−3 m (compensated; GIC-1 from π − ε is still
/// converging at 5 s, the heavier arm slower still) against 0.34 m (not).
#[test]
fn gravity_compensation_applies_the_model_difference() {
    let model = ur5e();
    let heavy = scaled(&model, 1.5);
    let seo = SerialArm::ur5e_seo2024();
    for (plant_name, plant_arm) in [("×1.5", &heavy), ("seo2024", &seo)] {
        let plant = Plant {
            gravity_compensation: GravityCompensation::Declared,
            ..Plant::new(plant_arm)
        };
        for (name, c) in controllers() {
            let rec = run(&plant, &model, &c, 1.0);
            let mut largest = 0.0f64;
            let mut worst = 0.0f64;
            for s in &rec.samples {
                let dg = plant_arm.gravity(&s.q) - model.gravity(&s.q);
                let scale = s.tau.amax() + model.gravity(&s.q).amax() + dg.amax();
                let off = (s.applied - s.tau - dg).amax();
                assert!(
                    off <= 4.0 * f64::EPSILON * scale,
                    "{plant_name} {name} t = {}: {off:e}",
                    s.t
                );
                largest = largest.max(dg.amax());
                worst = worst.max(off);
            }
            println!(
                "{plant_name} {name}: max |G_p − G_m| {largest:.3} N·m, max deviation {worst:e}"
            );
            assert!(
                largest > 5.0,
                "{plant_name}: the plants must differ ({largest})"
            );
        }
    }
    // Compensated against uncompensated, on the heavy plant.
    let [(_, gic1), _, _] = controllers();
    let final_error = |gravity_compensation: bool| {
        let plant = Plant {
            gravity_compensation: compensation(gravity_compensation),
            ..Plant::new(&heavy)
        };
        let rec = run(&plant, &model, &gic1, paper::DURATION);
        if !gravity_compensation {
            assert!(rec.samples.iter().all(|s| s.applied == s.tau));
        }
        rec.samples.last().unwrap().position_error.norm()
    };
    let (with, without) = (final_error(true), final_error(false));
    println!("final ‖p − p_d‖: compensated {with:e}, uncompensated {without:e}");
    assert!(with < 1e-2 && without > 0.1, "{with:e} {without:e}");
}

/// UR5e actuator limits on the paper's GIC-2 regulation (unsaturated peak
/// 197 N·m): every applied torque is within ±limit, it equals the command
/// where the command is within the limit and ±limit where not, and
/// saturation acts at some samples. With gravity compensation as well the
/// clamp acts on `τ − G_model + G_plant` (what the actuators deliver), not on
/// the command. The plant is 1.2× heavier than the model. Measured: 8
/// saturated joint-samples either way; final rotation error 1.6e−2 rad
/// without compensation (the gravity mismatch remains), 1.4e−4 rad with.
#[test]
fn torque_limits_clamp_the_applied_torque() {
    let model = ur5e();
    let limits = ur5e_torque_limits();
    let [_, (_, gic2), _] = controllers();
    for gravity_compensation in [false, true] {
        let plant_arm = scaled(&model, 1.2);
        let plant = Plant {
            torque_limits: Some(limits),
            gravity_compensation: compensation(gravity_compensation),
            ..Plant::new(&plant_arm)
        };
        let rec = run(&plant, &model, &gic2, paper::DURATION);
        let mut saturated = 0;
        for s in &rec.samples {
            let unclamped = if gravity_compensation {
                s.tau - model.gravity(&s.q) + plant_arm.gravity(&s.q)
            } else {
                s.tau
            };
            assert_eq!(s.applied, plant.applied_torque(&model, &s.q, &s.tau));
            for j in 0..6 {
                assert!(s.applied[j].abs() <= limits[j]);
                if unclamped[j].abs() <= limits[j] {
                    assert_eq!(s.applied[j], unclamped[j]);
                } else {
                    assert_eq!(s.applied[j], limits[j].copysign(unclamped[j]));
                    saturated += 1;
                }
            }
        }
        let end = rec.samples.last().unwrap();
        println!(
            "compensation {gravity_compensation}: {saturated} saturated joint samples, final rotation error {:e}",
            end.rotation_error_angle
        );
        assert!(saturated > 0);
    }
}

#[test]
fn bad_plant_fields_are_invalid_config() {
    let arm = ur5e();
    let [(_, c), _, _] = controllers();
    let attempt = |plant: &Plant| {
        simulate_arm_on(
            plant,
            &arm,
            &c,
            &paper::regulation(&arm),
            &paper::q0(),
            &Vector6::zeros(),
            &config(0.02),
        )
    };
    let mut bad = Vec::new();
    for x in [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut l = ur5e_torque_limits();
        l[3] = x;
        bad.push(Plant {
            torque_limits: Some(l),
            ..Plant::new(&arm)
        });
    }
    for x in [0.0, -0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        bad.push(Plant {
            max_joint_speed: x,
            ..Plant::new(&arm)
        });
        bad.push(Plant {
            max_torque: x,
            ..Plant::new(&arm)
        });
    }
    for p in &bad {
        assert!(p.validate().is_err(), "{p:?}");
        let r = attempt(p);
        assert!(matches!(r, Err(SimError::InvalidConfig(_))), "{p:?}: {r:?}");
    }
    // +∞ switches a bound off; tiny finite bounds are valid (and trip at once).
    let off = Plant {
        max_joint_speed: f64::INFINITY,
        max_torque: f64::INFINITY,
        torque_limits: Some(Vector6::repeat(1e-300)),
        ..Plant::new(&arm)
    };
    assert!(attempt(&off).is_ok());
    let tiny = Plant {
        max_torque: 1e-300,
        ..Plant::new(&arm)
    };
    assert!(matches!(
        attempt(&tiny),
        Err(SimError::Diverged {
            t: 0.0,
            quantity: Divergence::Torque,
            ..
        })
    ));
    // The defaults.
    let p = Plant::new(&arm);
    assert_eq!(
        (
            p.torque_limits,
            p.gravity_compensation,
            p.max_joint_speed,
            p.max_torque
        ),
        (None, GravityCompensation::Off, 50.0, 1e5)
    );
    assert_eq!((DEFAULT_MAX_JOINT_SPEED, DEFAULT_MAX_TORQUE), (50.0, 1e5));
}

/// One `command` call: the `previous` it was given, the command it returned,
/// and the link-1 mass of the arm it was given.
type Call = (Option<Vector6<f64>>, Vector6<f64>, f64);

/// Logs what the simulator hands the law, and optionally limits the torque
/// rate against `previous` (as Franka's example does: 1 N·m per 1 ms tick).
struct Logged<'a> {
    inner: &'a Controller,
    max_step: Option<f64>,
    calls: RefCell<Vec<Call>>,
}

impl ArmController for Logged<'_> {
    fn command(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
        previous: Option<&Vector6<f64>>,
    ) -> Result<Vector6<f64>, ControlError> {
        let mut tau = self.inner.torque(arm, q, qd, desired)?;
        if let (Some(d), Some(p)) = (self.max_step, previous) {
            tau = p + (tau - p).map(|x| x.clamp(-d, d));
        }
        // The link-1 mass tells the model from the plant.
        self.calls
            .borrow_mut()
            .push((previous.copied(), tau, arm.links()[0].mass));
        Ok(tau)
    }
    fn lyapunov(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.inner.lyapunov(arm, q, qd, desired)
    }
    fn dissipation_rate(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.inner.dissipation_rate(arm, q, qd, desired)
    }
}

/// Under a zero-order hold the law is called once per hold (plus the final
/// sample) and given the previous hold's command as `previous` (`None` at
/// the first); under continuous control always `None`. It always sees the
/// model, never the plant. A rate-limited law built on `previous` keeps
/// every hold-to-hold change within its step.
#[test]
fn arm_controller_gets_the_model_and_the_previous_command() {
    let model = ur5e();
    let plant_arm = scaled(&model, 1.5);
    let plant = Plant::new(&plant_arm);
    let [(_, gic1), _, _] = controllers();
    let logged = |max_step| Logged {
        inner: &gic1,
        max_step,
        calls: RefCell::new(Vec::new()),
    };

    let law = logged(None);
    let rec = run(&plant, &model, &law, 0.05);
    let calls = law.calls.into_inner();
    assert_eq!(calls.len(), 51);
    assert_eq!(calls[0].0, None);
    for k in 1..calls.len() {
        assert_eq!(calls[k].0, Some(calls[k - 1].1));
    }
    assert!(calls.iter().all(|c| c.2 == model.links()[0].mass));
    for (k, s) in rec.samples.iter().enumerate() {
        assert_eq!(s.tau, calls[10 * k].1);
    }

    let law = logged(None);
    let continuous = SimConfig {
        timing: ControlTiming::Continuous,
        ..config(0.05)
    };
    simulate_arm_on(
        &plant,
        &model,
        &law,
        &paper::regulation(&model),
        &paper::q0(),
        &Vector6::zeros(),
        &continuous,
    )
    .unwrap();
    let calls = law.calls.into_inner();
    assert!(calls.len() > 6 * 5);
    assert!(calls
        .iter()
        .all(|c| c.0.is_none() && c.2 == model.links()[0].mass));

    // Rate limit 1 N·m per hold: the first command is free, then each differs
    // from the previous by at most 1 N·m per joint.
    let law = logged(Some(1.0));
    let rec = run(&plant, &model, &law, 0.2);
    let calls = law.calls.into_inner();
    let largest = calls
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).amax())
        .fold(0.0, f64::max);
    assert!(largest <= 1.0 + 1e-12, "{largest}");
    assert!(largest > 0.999, "the limit should act: {largest}");
    assert!(rec
        .samples
        .windows(2)
        .all(|w| (w[1].tau - w[0].tau).amax() <= 10.0 + 1e-9));
}

/// A law that commands NaN or a huge torque is `Diverged` on the torque at
/// the time it first did so, under either timing. The law holds the arm
/// against gravity (`τ = G(q)`) while it coasts from `q̇₁ = 0.1` rad/s, and
/// goes wrong once `q₁` has moved by 1.55 mrad. The crossing time `t*` comes
/// from RK4 at 1 µs under continuous control (measured 15.4995 ms).
/// Continuous control at the paper's Dormand–Prince tolerances must see it
/// inside an integrator stage, after `t*` and within one interval (10 ms),
/// and not at a sample time: measured 18.0 ms, one Dormand–Prince step
/// after the crossing (the coasting motion is smooth, so the steps are
/// milliseconds long; the time is that of the first evaluation that saw the
/// bad command). The 1 ms hold reports the first hold start after `t*`.
#[test]
fn non_finite_or_huge_commands_are_diverged() {
    struct Bad {
        value: f64,
    }
    impl ArmController for Bad {
        fn command(
            &self,
            arm: &SerialArm<6>,
            q: &Vector6<f64>,
            _: &Vector6<f64>,
            _: &Desired,
            _: Option<&Vector6<f64>>,
        ) -> Result<Vector6<f64>, ControlError> {
            let mut tau = arm.gravity(q);
            if q[0] - 0.2 > 1.55e-3 {
                tau[2] = self.value;
            }
            Ok(tau)
        }
        fn lyapunov(
            &self,
            _: &SerialArm<6>,
            _: &Vector6<f64>,
            _: &Vector6<f64>,
            _: &Desired,
        ) -> Result<f64, ControlError> {
            Ok(0.0)
        }
        fn dissipation_rate(
            &self,
            _: &SerialArm<6>,
            _: &Vector6<f64>,
            _: &Vector6<f64>,
            _: &Desired,
        ) -> Result<f64, ControlError> {
            Ok(0.0)
        }
    }
    let arm = ur5e();
    let qd0 = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
    let diverged_at = |value: f64, integrator, timing| {
        let r = simulate_arm(
            &arm,
            &Bad { value },
            &paper::regulation(&arm),
            &paper::q0(),
            &qd0,
            &SimConfig {
                duration: 0.05,
                integrator,
                timing,
                ..paper::sim_config()
            },
        );
        let Err(SimError::Diverged {
            t,
            quantity: Divergence::Torque,
            joint: 2,
            value: v,
            bound,
        }) = r
        else {
            panic!("{value} {timing:?}: {r:?}")
        };
        assert_eq!(bound, DEFAULT_MAX_TORQUE);
        assert!(v.is_nan() == value.is_nan() && (v.is_nan() || v == value));
        t
    };
    let crossing = diverged_at(2e5, Integrator::Rk4 { dt: 1e-6 }, ControlTiming::Continuous);
    println!("crossing t* = {crossing}");
    assert!((0.015..0.02).contains(&crossing), "{crossing}");
    for value in [f64::NAN, 2e5, -f64::INFINITY] {
        let dp = paper::sim_config().integrator;
        let t = diverged_at(value, dp, ControlTiming::Continuous);
        println!("{value} continuous: t = {t}");
        assert!(t >= crossing - 1e-6 && t < crossing + 0.01, "{value}: {t}");
        assert!(
            (t / 0.01 - (t / 0.01).round()).abs() > 1e-6,
            "{value}: {t} is a sample time"
        );
        let t = diverged_at(value, dp, ControlTiming::ZeroOrderHold { period: 1e-3 });
        let next_hold = (crossing / 1e-3).ceil() * 1e-3;
        println!("{value} 1 ms hold: t = {t}");
        assert!((t - next_hold).abs() < 1e-12, "{value}: {t}");
    }
}

/// `time()` is `Some(t)` for every variant but `InvalidConfig`, the display
/// names the time, and `source()` chains to the controller's or the model's
/// error.
#[test]
fn sim_error_time_display_and_source() {
    use std::error::Error;
    let t = 0.125;
    let cases = [
        SimError::StepSizeTooSmall { t, h: 1e-13 },
        SimError::MaxStepsExceeded { t, steps: 7 },
        SimError::NonFinite { t },
        SimError::Control {
            t,
            error: ControlError::NonFiniteTorque,
        },
        SimError::Robot {
            t,
            error: RobotError::NonFinite {
                input: StateInput::Torque,
                joint: 3,
            },
        },
        SimError::Diverged {
            t,
            quantity: Divergence::JointSpeed,
            joint: 5,
            value: -60.0,
            bound: 50.0,
        },
        SimError::Diverged {
            t,
            quantity: Divergence::Torque,
            joint: 1,
            value: 4.5e7,
            bound: 1e5,
        },
    ];
    for e in &cases {
        assert_eq!(e.time(), Some(t), "{e:?}");
        assert!(e.to_string().contains("t = 0.125"), "{e}");
    }
    assert_eq!(SimError::InvalidConfig("x").time(), None);
    assert!(SimError::InvalidConfig("x").source().is_none());
    assert_eq!(
        cases[3].to_string(),
        format!("controller at t = 0.125: {}", ControlError::NonFiniteTorque)
    );
    assert!(cases[4].to_string().starts_with("arm model at t = 0.125: "));
    assert!(
        cases[5].to_string().contains("joint 5 speed -6e1 rad/s"),
        "{}",
        cases[5]
    );
    assert!(
        cases[6]
            .to_string()
            .contains("joint 1 commanded torque 4.5e7 N·m exceeds the bound 1e5"),
        "{}",
        cases[6]
    );
    let src = cases[3].source().unwrap();
    assert_eq!(src.to_string(), ControlError::NonFiniteTorque.to_string());
    assert!(cases[4].source().is_some());
    assert!(cases[0].source().is_none() && cases[5].source().is_none());

    // Times from real runs: a controller error carries its time.
    let arm = ur5e();
    let [(_, c), _, _] = controllers();
    // q₅ = 0: J_b singular. A moving target (the cubic's V̇_d(0) ≠ 0) needs
    // J_b⁻¹, so the law refuses it at once (regulation would not need it).
    let q_sing = Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2);
    let r = simulate_arm(
        &arm,
        &c,
        &paper::tracking_trajectory(&arm),
        &q_sing,
        &Vector6::zeros(),
        &SimConfig {
            integrator: Integrator::Rk4 { dt: 1e-3 },
            ..config(0.02)
        },
    );
    assert!(
        matches!(
            r,
            Err(SimError::Control {
                t: 0.0,
                error: ControlError::IllConditionedJacobian { .. }
            })
        ),
        "{r:?}"
    );
}
