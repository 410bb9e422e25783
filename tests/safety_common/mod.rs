//! A user's loop against an independent plant, for the closed-loop safety
//! tests: the robot compensates gravity itself (sent `τ − G_model`, adds
//! the gravity it believes in), clips at its torque limits, stops hard at
//! its joint ranges, and may differ from the controller's model (inertia
//! scale, joint damping, a payload it was not told of). Three laws are run
//! on it: the plain law (clipped by the actuators only), the baseline a
//! user would run instead (each torque clamped to its limit and a soft
//! speed and position limiter in the style of ros2_control's
//! `joint_soft_limiter`, REFERENCE §9), and the safety layer.

#![allow(dead_code)]

use gic::control::{Controller, Desired, Limits, SafeController};
use gic::nalgebra::{Matrix3, SVector, Vector3};
use gic::robot::SerialArm;
use std::f64::consts::PI;

use gic::sim::{GravityCompensation, JointRanges, Plant, PlantState, Trajectory};

/// Which law drives the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// `Controller::torque`, clipped only by the actuators.
    Plain,
    /// `Controller::torque` clamped to the limits with a soft speed and
    /// position limiter (ros2_control style).
    Clip,
    /// `SafeController::step`.
    Safe,
}

/// The plant a loop runs on.
#[derive(Debug, Clone)]
pub struct TestPlant<const N: usize> {
    /// Name for messages.
    pub name: &'static str,
    /// The true arm, payload included.
    pub truth: SerialArm<N>,
    /// The arm whose gravity the robot adds (the truth without an
    /// undeclared payload).
    pub believed: SerialArm<N>,
    /// Viscous joint damping (N·m·s/rad).
    pub damping: f64,
}

impl<const N: usize> TestPlant<N> {
    /// The model itself.
    pub fn model(model: &SerialArm<N>) -> Self {
        Self {
            name: "model",
            truth: model.clone(),
            believed: model.clone(),
            damping: 0.0,
        }
    }

    /// Every mass, inertia and armature scaled by `k`, gravity compensated
    /// with the scaled arm (the robot knows itself).
    pub fn scaled(name: &'static str, model: &SerialArm<N>, k: f64) -> Self {
        let arm = model
            .clone()
            .with_inertia_scale(k)
            .unwrap()
            .with_armature(&(model.armature() * k));
        Self {
            name,
            truth: arm.clone(),
            believed: arm,
            damping: 0.0,
        }
    }

    /// The model with viscous joint damping `b`.
    pub fn damped(name: &'static str, model: &SerialArm<N>, b: f64) -> Self {
        Self {
            damping: b,
            name,
            ..Self::model(model)
        }
    }

    /// The model carrying `mass` kg 0.05 m out along the flange axis, which
    /// neither the controller nor the robot knows.
    pub fn payload(name: &'static str, model: &SerialArm<N>, mass: f64) -> Self {
        let truth = model
            .clone()
            .with_payload(
                mass,
                Vector3::new(0.0, 0.0, 0.05),
                Matrix3::identity() * 1e-3,
            )
            .unwrap();
        Self {
            name,
            truth,
            believed: model.clone(),
            damping: 0.0,
        }
    }
}

/// What a run did (samples every 10 ms).
#[derive(Debug, Clone, Copy)]
pub struct Run {
    /// First time after which `‖p − p_d‖ ≤ 5 mm` and the rotation error
    /// `≤ 0.05 rad` from then on; `None` if the end is outside that.
    pub settle: Option<f64>,
    /// Peak commanded `|τᵢ|/limitᵢ`.
    pub peak_torque: f64,
    /// Peak applied `|τᵢ|/limitᵢ` (after the robot's gravity and clipping).
    pub peak_applied: f64,
    /// Peak `|q̇ᵢ|/limitᵢ`.
    pub peak_speed: f64,
    /// Hard stops at the joint ranges.
    pub stops: usize,
    /// Final position error (m) and rotation error (rad).
    pub final_position: f64,
    pub final_rotation: f64,
    /// Safe runs: smallest tank level (J) and tank weight, steps the
    /// governor acted on; `f64::INFINITY`, 1, 0 otherwise.
    pub min_tank: f64,
    pub min_tank_weight: f64,
    pub governed: usize,
    /// Failed steps of the law (must be 0).
    pub failures: usize,
    /// Periods whose command was lost (the robot held its last one).
    pub lost: usize,
    /// The final joint positions.
    pub q_end: [f64; 16],
    /// Largest change of the command sent (`τ − G_model(q)`, N·m) from one
    /// period to the next on any joint, from 0 before the first (the robot
    /// holding itself).
    pub peak_command_step: f64,
}

/// What goes wrong between the loop and the robot (all off in
/// [`Faults::NONE`]).
#[derive(Debug, Clone, Copy)]
pub struct Faults {
    /// Encoder resolution (rad): the law sees `q` rounded to it.
    pub quantization: f64,
    /// Measurement noise on `q̇` (rad/s): uniform in `±velocity_noise`.
    pub velocity_noise: f64,
    /// The command computed from one period's measurement reaches the
    /// robot one period later.
    pub delay: bool,
    /// Probability per period that a burst of lost commands starts; the
    /// robot then holds its last command for 1 to `burst` periods.
    pub loss_start: f64,
    /// Longest burst of lost commands (periods).
    pub burst: usize,
    /// Seed of the fault sequence.
    pub seed: u64,
    /// Not a fault: the layer's `with_sampling_margin` chosen for them
    /// (`None`: the default).
    pub sampling_margin: Option<f64>,
}

impl Faults {
    /// No fault.
    pub const NONE: Faults = Faults {
        quantization: 0.0,
        velocity_noise: 0.0,
        delay: false,
        loss_start: 0.0,
        burst: 0,
        seed: 0,
        sampling_margin: None,
    };
}

/// SplitMix64: the fault sequence, independent of any crate's generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The baseline's limiter (ros2_control `joint_soft_limiter` style):
/// `τᵢ ≤ clamp(−k_v(q̇ᵢ − v⁺ᵢ), ±L)`, `τᵢ ≥ clamp(−k_v(q̇ᵢ − v⁻ᵢ), ±L)`, with the soft
/// speeds `v± = clamp(−k_p(q − q_soft±), ±v)` 0.1 rad inside the range,
/// `k_v = L/(0.2 v)` (full effort against 20 % overspeed), `k_p = 10 /s`,
/// then `±L`.
pub fn clip<const N: usize>(
    tau: &SVector<f64, N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    limits: &Limits<N>,
) -> SVector<f64, N> {
    let mut out = *tau;
    for i in 0..N {
        let (l, v) = (limits.torque()[i], limits.joint_speed()[i]);
        let kv = l / (0.2 * v);
        let (mut v_hi, mut v_lo) = (v, -v);
        if let Some((lo, hi)) = limits.joint_ranges() {
            if hi[i].is_finite() {
                v_hi = (-10.0 * (q[i] - (hi[i] - 0.1))).clamp(-v, v);
            }
            if lo[i].is_finite() {
                v_lo = (-10.0 * (q[i] - (lo[i] + 0.1))).clamp(-v, v);
            }
        }
        let t_hi = (-kv * (qd[i] - v_hi)).clamp(-l, l);
        let t_lo = (-kv * (qd[i] - v_lo)).clamp(-l, l);
        out[i] = tau[i].clamp(t_lo.min(t_hi), t_hi.max(t_lo));
    }
    out
}

/// One run of `law` for `duration` s at period `h` from `q0` at rest.
#[allow(clippy::too_many_arguments)]
pub fn run<const N: usize>(
    law: Law,
    controller: Controller,
    model: &SerialArm<N>,
    plant: &TestPlant<N>,
    limits: &Limits<N>,
    h: f64,
    duration: f64,
    trajectory: &dyn Trajectory,
    q0: SVector<f64, N>,
) -> Run {
    run_with(
        law,
        controller,
        model,
        plant,
        limits,
        h,
        duration,
        trajectory,
        q0,
        &Faults::NONE,
    )
}

/// [`run`] with `faults` between the loop and the robot. The errors and the
/// peaks are measured on the true state; the law sees the measured one.
#[allow(clippy::too_many_arguments)]
pub fn run_with<const N: usize>(
    law: Law,
    controller: Controller,
    model: &SerialArm<N>,
    plant: &TestPlant<N>,
    limits: &Limits<N>,
    h: f64,
    duration: f64,
    trajectory: &dyn Trajectory,
    q0: SVector<f64, N>,
    faults: &Faults,
) -> Run {
    let ranges = limits
        .joint_ranges()
        .map(|(lo, hi)| JointRanges::stops(*lo, *hi));
    let robot = Plant {
        torque_limits: Some(*limits.torque()),
        gravity_compensation: GravityCompensation::Of(&plant.believed),
        joint_damping: SVector::repeat(plant.damping),
        joint_ranges: ranges,
        max_joint_speed: 1e3,
        ..Plant::new(&plant.truth)
    };
    let mut safe = SafeController::new(controller, *limits, h, model).unwrap();
    if let Some(m) = faults.sampling_margin {
        safe = safe.with_sampling_margin(m).unwrap();
    }
    let mut s = PlantState {
        t: 0.0,
        q: q0,
        qd: SVector::zeros(),
    };
    let steps = (duration / h).round() as usize;
    let per = (0.01 / h).round() as usize;
    let mut out = Run {
        settle: None,
        peak_torque: 0.0,
        peak_applied: 0.0,
        peak_speed: 0.0,
        stops: 0,
        final_position: f64::NAN,
        final_rotation: f64::NAN,
        min_tank: f64::INFINITY,
        min_tank_weight: 1.0,
        governed: 0,
        failures: 0,
        lost: 0,
        q_end: [0.0; 16],
        peak_command_step: 0.0,
    };
    let mut last_sent = SVector::<f64, N>::zeros();
    let mut last_out = 0.0;
    let (tl, vl) = (limits.torque(), limits.joint_speed());
    let mut rng = Rng(faults.seed);
    // The robot's last received command (it compensates gravity from its
    // own joint positions) and the one in flight under a delay.
    let mut held = SVector::<f64, N>::zeros();
    let mut in_flight: Option<SVector<f64, N>> = None;
    let mut burst_left = 0usize;
    for k in 0..=steps {
        let t = k as f64 * h;
        let d: Desired = trajectory.desired(t);
        if k % per == 0 {
            let g = model.forward_kinematics(&s.q);
            let ep = (g.translation() - d.pose.translation()).norm();
            let er = gic::so3::log(&(d.pose.rotation().inverse() * g.rotation())).norm();
            if !(ep <= 5e-3 && er <= 0.05) {
                last_out = t;
            }
            out.final_position = ep;
            out.final_rotation = er;
        }
        if k == steps {
            break;
        }
        // What the law measures.
        let q_m = if faults.quantization > 0.0 {
            s.q.map(|x| (x / faults.quantization).round() * faults.quantization)
        } else {
            s.q
        };
        let qd_m = if faults.velocity_noise > 0.0 {
            s.qd.map(|x| x + faults.velocity_noise * (2.0 * rng.unit() - 1.0))
        } else {
            s.qd
        };
        let plain = || {
            controller
                .torque(model, &q_m, &qd_m, &d)
                .unwrap_or_else(|_| model.gravity(&q_m))
        };
        let tau = match law {
            Law::Plain => plain(),
            Law::Clip => clip(&plain(), &q_m, &qd_m, limits),
            Law::Safe => match safe.step(model, &q_m, &qd_m, &d) {
                Ok(st) => {
                    out.min_tank = out.min_tank.min(st.tank);
                    out.min_tank_weight = out.min_tank_weight.min(st.tank_weight);
                    out.governed += usize::from(st.governed);
                    st.tau
                }
                Err(_) => {
                    out.failures += 1;
                    model.gravity(&q_m)
                }
            },
        };
        for i in 0..N {
            out.peak_torque = out.peak_torque.max(tau[i].abs() / tl[i]);
            out.peak_speed = out.peak_speed.max(s.qd[i].abs() / vl[i]);
        }
        // Sent as τ − G_model(q_measured); a delay holds it back one period.
        let computed = tau - model.gravity(&q_m);
        out.peak_command_step = out
            .peak_command_step
            .max((computed - last_sent).abs().max());
        last_sent = computed;
        let arriving = if faults.delay {
            in_flight.replace(computed)
        } else {
            Some(computed)
        };
        if burst_left == 0 && faults.burst > 0 && rng.unit() < faults.loss_start {
            burst_left = 1 + (rng.next() % faults.burst as u64) as usize;
        }
        if burst_left > 0 {
            burst_left -= 1;
            out.lost += 1;
        } else if let Some(c) = arriving {
            held = c;
        }
        let step = robot.step(&mut s, &held, h).unwrap();
        for i in 0..N {
            out.peak_applied = out.peak_applied.max(step.applied[i].abs() / tl[i]);
        }
        out.stops += step.stopped.iter().filter(|x| **x).count();
    }
    for i in 0..N {
        out.q_end[i] = s.q[i];
    }
    out.settle = (last_out < duration - 0.5).then_some(last_out + 0.01);
    out
}

/// The Panda of `tests/data/panda.urdf` with 0.1 kg·m² armature.
pub fn panda() -> SerialArm<7> {
    SerialArm::<7>::from_urdf(
        include_str!("../data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap()
    .with_armature(&SVector::repeat(0.1))
}

/// The Panda's start: the ready pose with joint 5 at −0.5 rad, from which
/// the README offset's targets (rotations of 1.0, 2.0 and π − 0.01 rad about
/// (1, 1, 1)/√3) are reached by the plain law 0.3 rad inside every joint
/// range (a search over 54 starts near the ready pose, where the ready pose
/// itself drives joint 6 onto its lower range).
pub fn panda_start() -> SVector<f64, 7> {
    SVector::<f64, 7>::from([
        0.0,
        -PI / 4.0,
        0.0,
        -3.0 * PI / 4.0,
        -0.5,
        PI / 2.0,
        PI / 4.0,
    ])
}

/// The UR5e's official link table with 0.1 kg·m² armature.
pub fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&SVector::repeat(0.1))
}

/// The claims on every safe run: no failed step, every commanded torque
/// within its limit, no joint at the end of its range, the tank never
/// empty. `at` names the run in the messages.
pub fn assert_always_safe(at: &str, safe: &Run) {
    assert_eq!(safe.failures, 0, "{at}: failed steps");
    assert!(safe.peak_torque <= 1.0, "{at}: torque {}", safe.peak_torque);
    assert_eq!(safe.stops, 0, "{at}: a joint reached its range");
    assert!(safe.min_tank >= 0.0, "{at}: tank {}", safe.min_tank);
}

/// Settle time in words.
pub fn settle(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.2} s"))
}
