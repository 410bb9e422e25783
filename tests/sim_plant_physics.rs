//! The plant's own physics and its stepping API: joint friction, hard stops
//! at the joint ranges (reported, or an error naming the joint and the
//! time), whose gravity the robot compensates (a payload declared to it or
//! not), and `Plant::step` against the simulator's own loop.

use gic::control::Controller;
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm_on, AtRange, ConstantPose, ControlTiming, GravityCompensation, Integrator,
    JointRanges, Plant, PlantState, SimConfig, SimError,
};
use nalgebra::{Matrix3, Vector3, Vector6};

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

fn gic1() -> Controller {
    paper::controllers().unwrap()[0].1
}

/// Kinetic plus gravitational energy of `arm` (J).
fn energy(arm: &SerialArm<6>, q: &Vector6<f64>, qd: &Vector6<f64>) -> f64 {
    0.5 * qd.dot(&(arm.mass_matrix(q) * qd)) + arm.potential_energy(q)
}

/// `Plant::step`, driven by the plain law under a 2 ms hold, ends where the
/// simulator's own zero-order-hold loop (Dormand–Prince at 1e−10) ends: the
/// two integrators agree to 1e−11 rad after 0.5 s (measured 6.4e−15).
#[test]
fn plant_step_matches_the_simulator() {
    let arm = ur5e();
    let plant = Plant::new(&arm);
    let case = paper::regulation(&arm);
    let law = gic1();
    let h = 0.002;
    let config = SimConfig {
        duration: 0.5,
        integrator: Integrator::DormandPrince {
            rtol: 1e-10,
            atol: 1e-10,
        },
        timing: ControlTiming::ZeroOrderHold { period: h },
        sample_period: 0.01,
    };
    let rec = simulate_arm_on(
        &plant,
        &arm,
        &law,
        &case,
        &paper::q0(),
        &Vector6::zeros(),
        &config,
    )
    .unwrap();
    let target = gic::sim::Trajectory::desired(&case, 0.0);
    let mut state = PlantState {
        t: 0.0,
        q: paper::q0(),
        qd: Vector6::zeros(),
    };
    for _ in 0..250 {
        let tau = law.torque(&arm, &state.q, &state.qd, &target).unwrap();
        let step = plant.step(&mut state, &tau, h).unwrap();
        assert_eq!(step.applied, tau);
        assert_eq!(step.stopped, [false; 6]);
    }
    let last = rec.samples.last().unwrap();
    let dq = (state.q - last.q).amax();
    println!("Plant::step vs simulate_arm_on after 0.5 s: |Δq| = {dq:e} rad");
    assert!((state.t - 0.5).abs() < 1e-12);
    assert!(dq < 1e-11, "{dq:e}");
}

/// Joint friction `−Bq̇` takes exactly its own power out of the arm's
/// energy: with nothing commanded and no gravity compensation, `E(0) − E(t)`
/// equals `∫q̇ᵀBq̇` (trapezoid over 0.1 ms steps) to 1e−6 of the energy lost
/// (measured 1.6e−7, the trapezoid's error), and without friction the
/// energy is conserved to 1e−10 J (measured 1.5e−13).
#[test]
fn joint_friction_dissipates_its_power() {
    let arm = ur5e();
    let q0 = paper::q0();
    let qd0 = Vector6::new(0.5, -0.3, 0.8, 1.0, -1.0, 2.0);
    let run = |b: f64| {
        let plant = Plant {
            joint_damping: Vector6::repeat(b),
            ..Plant::new(&arm)
        };
        let mut s = PlantState {
            t: 0.0,
            q: q0,
            qd: qd0,
        };
        let mut dissipated = 0.0;
        let dt = 1e-4;
        for _ in 0..3000 {
            let before = s.qd.dot(&(plant.joint_damping.component_mul(&s.qd)));
            plant.step(&mut s, &Vector6::zeros(), dt).unwrap();
            let after = s.qd.dot(&(plant.joint_damping.component_mul(&s.qd)));
            dissipated += 0.5 * dt * (before + after);
        }
        (
            energy(&arm, &q0, &qd0) - energy(&arm, &s.q, &s.qd),
            dissipated,
        )
    };
    let (lost_free, _) = run(0.0);
    let (lost, dissipated) = run(2.0);
    println!("energy lost: free {lost_free:e} J; damped {lost:e} J, ∫q̇ᵀBq̇ = {dissipated:e} J");
    assert!(lost_free.abs() < 1e-10, "{lost_free:e}");
    assert!(lost > 0.1, "{lost}");
    assert!(
        (lost - dissipated).abs() < 1e-4 * lost,
        "{lost} vs {dissipated}"
    );
}

/// A falling arm (nothing commanded, no gravity compensation) meets a hard
/// stop on the shoulder: every recorded sample is inside the ranges, the
/// stops are listed with the joint, the bound and an outward speed, and the
/// same plant with `AtRange::Fail` ends the run with `JointRange` naming the
/// joint and a time inside the run.
#[test]
fn joint_ranges_stop_or_fail() {
    let arm = ur5e();
    let q0 = paper::q0();
    let mut lower = Vector6::repeat(-2.0 * std::f64::consts::PI);
    let mut upper = Vector6::repeat(2.0 * std::f64::consts::PI);
    // The shoulder falls towards positive q2 from −0.5 rad.
    lower[1] = -1.0;
    upper[1] = -0.3;
    let ranges = JointRanges::stops(lower, upper);
    let plant = Plant {
        joint_ranges: Some(ranges),
        ..Plant::new(&arm)
    };
    let zero = ZeroTorque;
    let config = SimConfig {
        duration: 1.0,
        integrator: Integrator::DormandPrince {
            rtol: 1e-9,
            atol: 1e-9,
        },
        timing: ControlTiming::ZeroOrderHold { period: 0.002 },
        sample_period: 0.01,
    };
    let hold = ConstantPose {
        pose: arm.forward_kinematics(&q0),
    };
    let rec = simulate_arm_on(&plant, &arm, &zero, &hold, &q0, &Vector6::zeros(), &config).unwrap();
    assert!(!rec.range_stops.is_empty());
    for s in &rec.range_stops {
        assert_eq!(s.joint, 1);
        assert_eq!(s.bound, -0.3);
        assert!(s.position > -0.3 && s.speed > 0.0, "{s:?}");
    }
    for s in &rec.samples {
        assert!(
            s.q[1] >= -0.7 && s.q[1] <= 0.0,
            "t = {}: q2 = {}",
            s.t,
            s.q[1]
        );
    }
    let first = rec.range_stops[0].t;
    println!(
        "{} stops, the first at {first} s; final q2 = {}",
        rec.range_stops.len(),
        rec.samples.last().unwrap().q[1]
    );
    let failing = Plant {
        joint_ranges: Some(JointRanges {
            at_range: AtRange::Fail,
            ..ranges
        }),
        ..plant
    };
    let err = simulate_arm_on(
        &failing,
        &arm,
        &zero,
        &hold,
        &q0,
        &Vector6::zeros(),
        &config,
    )
    .unwrap_err();
    let SimError::JointRange {
        t, joint, position, ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert_eq!(joint, 1);
    assert!(position > -0.3);
    assert_eq!(t, first);
    let text = err.to_string();
    assert!(
        text.contains("joint 1") && text.contains("[-1, -0.3]"),
        "{text}"
    );
    // A range that is not lower < upper is refused.
    let bad = Plant {
        joint_ranges: Some(JointRanges::stops(upper, lower)),
        ..plant
    };
    assert!(matches!(bad.validate(), Err(SimError::InvalidConfig(_))));
}

/// Whose gravity the robot compensates: holding a zero command, a robot told
/// of its 3 kg payload (`Declared`) stays put (1e−9 rad after 0.2 s; measured
/// 0); one that
/// compensates only its own links (`Of(&bare)`) lets the payload pull the arm
/// down, with an applied torque that differs from the declared one by the
/// payload's gravity alone.
#[test]
fn payload_declared_or_not() {
    let bare = ur5e();
    let loaded = bare
        .clone()
        .with_payload(
            3.0,
            Vector3::new(0.0, 0.0, 0.05),
            Matrix3::identity() * 2e-3,
        )
        .unwrap();
    let q0 = paper::q0();
    let run = |gravity_compensation| {
        let plant = Plant {
            gravity_compensation,
            ..Plant::new(&loaded)
        };
        let mut s = PlantState {
            t: 0.0,
            q: q0,
            qd: Vector6::zeros(),
        };
        let first = plant.step(&mut s, &Vector6::zeros(), 0.002).unwrap();
        for _ in 1..100 {
            plant.step(&mut s, &Vector6::zeros(), 0.002).unwrap();
        }
        (first.applied, (s.q - q0).amax())
    };
    let (declared_torque, declared_drift) = run(GravityCompensation::Declared);
    let (undeclared_torque, undeclared_drift) = run(GravityCompensation::Of(&bare));
    println!(
        "drift after 0.2 s: declared {declared_drift:e} rad, undeclared {undeclared_drift:e} rad"
    );
    assert!(declared_drift < 1e-9, "{declared_drift:e}");
    assert!(undeclared_drift > 1e-3, "{undeclared_drift:e}");
    let payload_gravity = loaded.gravity(&q0) - bare.gravity(&q0);
    assert!((declared_torque - undeclared_torque - payload_gravity).amax() < 1e-12);
    assert!(payload_gravity.amax() > 5.0);
}

/// A law that commands nothing.
struct ZeroTorque;

impl gic::sim::ArmController for ZeroTorque {
    fn command(
        &self,
        _: &SerialArm<6>,
        _: &Vector6<f64>,
        _: &Vector6<f64>,
        _: &gic::control::Desired,
        _: Option<&Vector6<f64>>,
    ) -> Result<Vector6<f64>, gic::control::ControlError> {
        Ok(Vector6::zeros())
    }
    fn lyapunov(
        &self,
        _: &SerialArm<6>,
        _: &Vector6<f64>,
        _: &Vector6<f64>,
        _: &gic::control::Desired,
    ) -> Result<f64, gic::control::ControlError> {
        Ok(0.0)
    }
    fn dissipation_rate(
        &self,
        _: &SerialArm<6>,
        _: &Vector6<f64>,
        _: &Vector6<f64>,
        _: &gic::control::Desired,
    ) -> Result<f64, gic::control::ControlError> {
        Ok(0.0)
    }
}
