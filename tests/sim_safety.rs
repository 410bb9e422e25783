//! The safety layer in closed loop (`proofs-notes/safety.md` §4–§6):
//!
//! - with the layer active (saturated potential, damping scale, speed guard)
//!   the energy identity `V_sat(t) − V_sat(0) + ∫ dissipation = 0` holds to
//!   rounding under continuous control, for GIC-1 and GIC-2*;
//! - the official link table without armature at a 1 ms hold, which
//!   diverges within 5 ms under the plain law, does not diverge with the
//!   layer;
//! - at UR's 500 Hz with `Limits::ur5e()`, the paper's regulation and
//!   tracking cases keep every torque within the limits and every joint
//!   within 1.2× its speed limit;
//! - tracking a joint path through the wrist singularity completes with a
//!   bounded torque, where the plain law's run is an error;
//! - on plants whose inertias differ from the model by 0.5× and 2×, with
//!   gravity compensated by the plant and actuators that saturate, the runs
//!   stay bounded and converge.

use gic::control::{Controller, Limits, SafeController};
use gic::robot::{DhLink, SerialArm};
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, ControlTiming, GravityCompensation, Integrator,
    JointPath, Plant, Recording, SimConfig, SimError,
};
use nalgebra::Vector6;

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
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

fn safe(c: Controller, period: f64) -> SafeController {
    SafeController::new_unchecked(c, Limits::ur5e(), period).unwrap()
}

fn peak_speed_ratio(rec: &Recording) -> f64 {
    let v = Limits::ur5e().joint_speed()[0];
    rec.samples
        .iter()
        .map(|s| s.qd.amax() / v)
        .fold(0.0, f64::max)
}

fn peak_torque_ratio(rec: &Recording) -> f64 {
    let l = Limits::ur5e();
    rec.samples
        .iter()
        .map(|s| s.tau.zip_map(l.torque(), |t, l| t.abs() / l).max())
        .fold(0.0, f64::max)
}

/// The storage identity of the layer with its stages active, under
/// continuous control: `(V + F)(t) − (V + F)(0) + ∫spill` over `(V + F)(0)`,
/// `V` the plain law's storage with the range barrier and `F` the tank's
/// content integrated with the ODE from the power the layer books, on the
/// paper's regulation case for all three laws, with a declared 3 kg payload
/// (model and plant carry it), the elbow's lower range at 0.25 rad (it
/// starts at 0.4, inside the barrier's zone), joint 4 starting at 3 rad/s
/// (the speed guard engaged) and a 2 ms period (damping scale ≈ 0.5). The
/// governor or the torque limits, the barrier and the guard each act at some
/// recorded instant, and the tank's level stays ≥ 0. GIC-2's storage is its
/// potential's, whose rate the tank books exactly (the published wrench's
/// defect included). Measured: see the assertion messages.
#[test]
fn storage_identity_with_the_layer_active() {
    let arm = ur5e()
        .with_payload(
            3.0,
            gic::nalgebra::Vector3::new(0.0, 0.0, 0.05),
            gic::nalgebra::Matrix3::identity() * 2e-3,
        )
        .unwrap();
    let target = paper::regulation(&arm);
    let qd0 = Vector6::new(0.0, 0.0, 0.0, 3.0, 0.0, 0.0);
    let (mut lower, upper) = {
        let (l, u) = Limits::ur5e()
            .joint_ranges()
            .map(|(l, u)| (*l, *u))
            .unwrap();
        (l, u)
    };
    lower[2] = 0.25;
    let limits = Limits::ur5e().with_joint_ranges(lower, upper).unwrap();
    for (name, c) in paper::controllers().unwrap() {
        let layer = SafeController::new(c, limits, 0.002, &arm).unwrap();
        let first = layer
            .evaluate(
                &arm,
                &paper::q0(),
                &qd0,
                &gic::sim::Trajectory::desired(&target, 0.0),
                None,
                None,
            )
            .unwrap();
        assert!(first.damping_scale < 0.6, "{name}: {}", first.damping_scale);
        assert!(
            first.guard_torque[3] < 0.0 && first.barrier_torque[2] > 0.0,
            "{name}: {first:?}"
        );
        let rec = simulate_arm(
            &arm,
            &layer,
            &target,
            &paper::q0(),
            &qd0,
            &config(2.0, ControlTiming::Continuous),
        )
        .unwrap();
        let (mut governed, mut barrier, mut min_level) = (0, 0, f64::INFINITY);
        for smp in &rec.samples {
            let st = layer
                .evaluate(
                    &arm,
                    &smp.q,
                    &smp.qd,
                    &gic::sim::Trajectory::desired(&target, smp.t),
                    None,
                    smp.internal_state,
                )
                .unwrap();
            governed += usize::from(st.governed);
            barrier += usize::from(st.barrier_torque.amax() > 0.0);
            min_level = min_level.min(st.tank);
            assert!(st.tank_content <= layer.tank_reserve() * (1.0 + 1e-12));
        }
        let v0 = rec.samples[0].lyapunov;
        let residual = rec.lyapunov_residual() / v0;
        let spilled = rec.samples.last().unwrap().dissipated;
        println!(
            "{name}: (V + F)(0) = {v0:.6} J, spilled {spilled:.6} J, residual {residual:e}; governed at {governed}, barrier at {barrier} of {} samples; tank ≥ {min_level:.3} J",
            rec.samples.len()
        );
        assert!(
            governed > 0 && barrier > 0,
            "{name}: the stages did not act"
        );
        assert!(min_level >= 0.0, "{name}: tank {min_level}");
        assert!(spilled > 0.01 * v0, "{name}: the tank barely filled");
        assert!(residual < 1e-9, "{name}: residual {residual:e}");
    }
}

/// The storage identity in tracking, where the feed-forward weight `w`
/// moves: on the paper's tracking case the reference joint speed `q̇_r`
/// nears the limits mid-way and the speed fade takes `w` from 1 to 0 and
/// back (t ≈ 1.05–1.65 s). The storage's `½ėᵀMė`, `ė = q̇ − wq̇_r`, then also
/// changes by `−ẇ ėᵀMq̇_r`, which the tank must book: before it did, `V + F`
/// rose by 1.44 J as `w` fell and the residual was 0.30 of `(V + F)(0)`.
/// Continuous control at rtol = atol = 1e−12: `w`'s smoothstep makes the
/// tank's rate only continuous in time, where Dormand–Prince's error
/// follows the tolerance (measured 2.4e−8, 3.2e−9, 4.2e−11 of `(V + F)(0)`
/// at 1e−10, 1e−11, 1e−12 for GIC-1: an integration error, not a booking
/// one). Measured: see the messages.
#[test]
fn storage_identity_in_tracking_while_the_weight_moves() {
    let arm = ur5e();
    let tracking = paper::tracking_trajectory(&arm);
    let mut tight = config(2.0, ControlTiming::Continuous);
    tight.integrator = Integrator::DormandPrince {
        rtol: 1e-12,
        atol: 1e-12,
    };
    for (name, c) in paper::controllers().unwrap() {
        let layer = SafeController::new(c, Limits::ur5e(), paper::CONTROL_PERIOD, &arm).unwrap();
        let rec = simulate_arm(
            &arm,
            &layer,
            &tracking,
            &paper::q0(),
            &Vector6::zeros(),
            &tight,
        )
        .unwrap();
        let (mut w_min, mut flagged, mut min_level) = (f64::INFINITY, 0, f64::INFINITY);
        for smp in &rec.samples {
            let st = layer
                .evaluate(
                    &arm,
                    &smp.q,
                    &smp.qd,
                    &gic::sim::Trajectory::desired(&tracking, smp.t),
                    None,
                    smp.internal_state,
                )
                .unwrap();
            w_min = w_min.min(st.feedforward_weight);
            flagged += usize::from(st.clamped);
            min_level = min_level.min(st.tank);
        }
        let v0 = rec.samples[0].lyapunov;
        let residual = rec.lyapunov_residual() / v0;
        println!(
            "{name}: min w {w_min:.3}, (V + F)(0) = {v0:.6} J, residual {residual:e}, tank ≥ {min_level:.3} J, flagged at {flagged} samples"
        );
        assert!(w_min < 0.5, "{name}: the weight did not move ({w_min})");
        assert_eq!(flagged, 0, "{name}: outside the energy argument");
        assert!(min_level > 0.0, "{name}: tank {min_level}");
        assert!(residual <= 1e-9, "{name}: residual {residual:e}");
    }
}

/// The official link table without armature (`h*` = 10.3 µs) under the
/// paper's 1 ms hold: the plain law diverges within 5 ms; with the layer
/// (period 1 ms) the paper's regulation case runs its 5 s within the
/// simulator's divergence bounds, every torque within the limits, and
/// converges. Wrist 3 (2.6e−4 kg·m² about its axis) does exceed its speed
/// limit (measured peak 8.8× π rad/s): the largest damping stable at 1 ms is
/// `2m/h = 0.52` N·m·s/rad, so under a 21 N·m elastic pull no damping can
/// hold it to π rad/s. `with_elastic_bound(1.0)` keeps it within 1.2× (below).
#[test]
fn bare_link_table_does_not_diverge_with_the_layer() {
    let arm = SerialArm::ur5e();
    let target = paper::regulation(&arm);
    let hold = ControlTiming::ZeroOrderHold { period: 1e-3 };
    let [_, (_, gic2), _] = paper::controllers().unwrap();
    let plain = simulate_arm(
        &arm,
        &gic2,
        &target,
        &paper::q0(),
        &Vector6::zeros(),
        &config(0.01, hold),
    );
    match plain {
        Err(e @ SimError::Diverged { .. }) => assert!(e.time().unwrap() < 5e-3, "{e}"),
        other => panic!("plain law: expected divergence, got {other:?}"),
    }
    let layer = safe(gic2, 1e-3);
    let rec = simulate_arm(
        &arm,
        &layer,
        &target,
        &paper::q0(),
        &Vector6::zeros(),
        &config(5.0, hold),
    )
    .unwrap();
    let speed = peak_speed_ratio(&rec);
    let torque = peak_torque_ratio(&rec);
    let last = rec.samples.last().unwrap();
    println!("bare table with the layer: peak |q̇|/v_max {speed:.3}, peak |τ|/τ_max {torque:.3}, final rotation error {:.4} rad", last.rotation_error_angle);
    assert!(speed < 12.0 && torque <= 1.0, "{speed} {torque}");
    assert!(
        last.rotation_error_angle < 0.05,
        "{}",
        last.rotation_error_angle
    );
    let gentle = safe(gic2, 1e-3).with_elastic_bound(1.0).unwrap();
    let rec = simulate_arm(
        &arm,
        &gentle,
        &target,
        &paper::q0(),
        &Vector6::zeros(),
        &config(5.0, hold),
    )
    .unwrap();
    let speed = peak_speed_ratio(&rec);
    println!(
        "bare table, elastic bound 1: peak |q̇|/v_max {speed:.3}, final rotation error {:.4} rad",
        rec.samples.last().unwrap().rotation_error_angle
    );
    assert!(speed <= 1.2, "{speed}");
}

/// UR's rate (500 Hz) and the paper's 1 kHz, with the UR5e's limits: the
/// paper's regulation and tracking cases, all three controllers. Every
/// recorded torque within the limits, every joint below 1.2× its speed
/// limit (measured at most 0.95×, on wrist 1 in tracking).
#[test]
fn joint_speeds_stay_within_1_2x_the_limit() {
    let arm = ur5e();
    for period in [2e-3, 1e-3] {
        let hold = ControlTiming::ZeroOrderHold { period };
        for (name, c) in paper::controllers().unwrap() {
            let layer = safe(c, period);
            for (case, rec) in [
                (
                    "regulation",
                    simulate_arm(
                        &arm,
                        &layer,
                        &paper::regulation(&arm),
                        &paper::q0(),
                        &Vector6::zeros(),
                        &config(5.0, hold),
                    ),
                ),
                (
                    "tracking",
                    simulate_arm(
                        &arm,
                        &layer,
                        &paper::tracking_trajectory(&arm),
                        &paper::q0(),
                        &Vector6::zeros(),
                        &config(5.0, hold),
                    ),
                ),
            ] {
                let rec = rec.unwrap();
                let (speed, torque) = (peak_speed_ratio(&rec), peak_torque_ratio(&rec));
                println!("{period} s {name} {case}: peak |q̇|/v_max {speed:.3}, peak |τ|/τ_max {torque:.3}");
                assert!(speed <= 1.2, "{period} {name} {case}: {speed}");
                assert!(torque <= 1.0, "{period} {name} {case}: {torque}");
            }
        }
    }
}

/// Tracking a joint path through `q₅ = 0` (2 s cubic from the paper's `q0`
/// to `q₅ = +0.5`) at 500 Hz: the plain law's run is an error (the
/// conditioning refusal or the simulator's divergence bound); the layer's run
/// completes with every torque within the limits and ends at the path's end.
#[test]
fn wrist_crossing_completes_with_bounded_torque() {
    let arm = ur5e();
    let qa = paper::q0();
    let qb = Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4);
    let path = JointPath::new(&arm, qa, qb, 2.0).unwrap();
    assert_eq!(path.joints(1.0).0[4], 0.0);
    let hold = ControlTiming::ZeroOrderHold { period: 2e-3 };
    for (name, c) in paper::controllers().unwrap() {
        let plain = simulate_arm(&arm, &c, &path, &qa, &Vector6::zeros(), &config(3.0, hold));
        assert!(
            matches!(
                plain,
                Err(SimError::Control { .. } | SimError::Diverged { .. })
            ),
            "{name}: plain law {plain:?}"
        );
        let rec = simulate_arm(
            &arm,
            &safe(c, 2e-3),
            &path,
            &qa,
            &Vector6::zeros(),
            &config(3.0, hold),
        )
        .unwrap();
        let (speed, torque) = (peak_speed_ratio(&rec), peak_torque_ratio(&rec));
        let end = rec.samples.last().unwrap();
        let joint_error = (end.q - qb).amax();
        println!("{name} wrist crossing: peak |q̇|/v_max {speed:.3}, peak |τ|/τ_max {torque:.3}, final joint error {joint_error:.2e} rad, position error {:.2e} m", end.position_error.norm());
        assert!(torque <= 1.0 && speed <= 1.2, "{name}");
        assert!(end.position_error.norm() < 1e-2, "{name}");
    }
}

fn scaled_inertia(arm: &SerialArm<6>, k: f64) -> SerialArm<6> {
    let links: [DhLink; 6] = arm.links().map(|l| DhLink {
        mass: l.mass * k,
        inertia: l.inertia * k,
        ..l
    });
    SerialArm::new(links)
        .unwrap()
        .with_armature(&(arm.armature() * k))
}

/// The model is `ur5e` with armature; the plant has every mass, inertia and
/// armature scaled by 0.5 or 2, compensates gravity itself (UR
/// `direct_torque`: it is sent `τ − G_model` and adds its own `G`), and its
/// actuators saturate at the UR5e limits. At 500 Hz the tracking runs of all
/// three controllers stay within 1.2× the speed limits and end near the goal;
/// the regulation runs stay within them and lose energy (GIC-2, GIC-2*: from
/// 79 J to under 1 J in 5 s; GIC-1, whose pull near π scales with sin θ,
/// from 53 J to 41 J).
#[test]
fn mismatched_plant_with_gravity_compensation_stays_bounded() {
    let model = ur5e();
    let hold = ControlTiming::ZeroOrderHold { period: 2e-3 };
    for k in [0.5, 2.0] {
        let truth = scaled_inertia(&model, k);
        let mut plant = Plant::new(&truth);
        plant.gravity_compensation = GravityCompensation::Declared;
        plant.torque_limits = Some(*Limits::ur5e().torque());
        for (name, c) in paper::controllers().unwrap() {
            let rec = simulate_arm_on(
                &plant,
                &model,
                &safe(c, 2e-3),
                &paper::tracking_trajectory(&model),
                &paper::q0(),
                &Vector6::zeros(),
                &config(5.0, hold),
            )
            .unwrap();
            let speed = peak_speed_ratio(&rec);
            let end = rec.samples.last().unwrap();
            println!("plant ×{k} {name} tracking: peak |q̇|/v_max {speed:.3}, final position error {:.2e} m, rotation {:.2e} rad", end.position_error.norm(), end.rotation_error_angle);
            assert!(speed <= 1.2, "×{k} {name}");
            assert!(
                end.position_error.norm() < 0.05 && end.rotation_error_angle < 0.05,
                "×{k} {name}"
            );
            // Regulation from π − 0.01: bounded, and the energy goes down.
            let rec = simulate_arm_on(
                &plant,
                &model,
                &safe(c, 2e-3),
                &paper::regulation(&model),
                &paper::q0(),
                &Vector6::zeros(),
                &config(5.0, hold),
            )
            .unwrap();
            let speed = peak_speed_ratio(&rec);
            let (first, end) = (&rec.samples[0], rec.samples.last().unwrap());
            println!(
                "plant ×{k} {name} regulation: peak |q̇|/v_max {speed:.3}, V_sat {:.3} → {:.3} J, rotation {:.3} → {:.3} rad",
                first.lyapunov, end.lyapunov, first.rotation_error_angle, end.rotation_error_angle
            );
            assert!(speed <= 1.2, "×{k} {name}");
            // The energy goes down; GIC-1's rotation may not (its potential
            // is flat near π, and its translation falls first).
            assert!(end.lyapunov < first.lyapunov, "×{k} {name}");
        }
    }
}

/// No chatter at 500 Hz: on the paper's tracking case, where the speed guard
/// and the reference-speed fade act on wrist 1 (its reference reaches 1.36×
/// the speed limit), no joint's held torque alternates from one 2 ms period
/// to the next by more than 0.25 N·m (measured at most 0.06 N·m; the largest
/// one-way change, 3.4 N·m, is where the cubic's acceleration steps). A
/// guard whose incremental damping exceeded the sampled bound alternated
/// wrist 1 between −10.5 and +6.6 N·m from one period to the next.
#[test]
fn no_chatter_at_500_hz() {
    let arm = ur5e();
    let hold = ControlTiming::ZeroOrderHold { period: 2e-3 };
    let mut cfg = config(3.0, hold);
    cfg.sample_period = 2e-3;
    for (name, c) in paper::controllers().unwrap() {
        let rec = simulate_arm(
            &arm,
            &safe(c, 2e-3),
            &paper::tracking_trajectory(&arm),
            &paper::q0(),
            &Vector6::zeros(),
            &cfg,
        )
        .unwrap();
        let mut worst: f64 = 0.0;
        let mut second: f64 = 0.0;
        for w in rec.samples.windows(3) {
            let d1 = w[1].tau - w[0].tau;
            let d2 = w[2].tau - w[1].tau;
            worst = worst.max(d1.amax());
            // A sign flip of the increment on the same joint is chatter.
            for i in 0..6 {
                if d1[i] * d2[i] < 0.0 {
                    second = second.max(d1[i].abs().min(d2[i].abs()));
                }
            }
        }
        println!("{name}: largest change between periods {worst:.3} N·m, largest alternating change {second:.4} N·m");
        assert!(second < 0.25, "{name}: alternating change {second} N·m");
    }
}

/// The arm check of `SafeController::new`: the bare link table (wrist 3:
/// 2.6e−4 kg·m²) at 1 and 2 ms and the Panda URDF as shipped (no armature)
/// at 1 kHz are refused with `ArmTooLight`, which names an armature per
/// joint and a period that would do; with that armature (or at that
/// period) `new` accepts the arm, and the paper's regulation at the
/// accepted settings keeps every torque within its limit and every joint
/// within 1.2× its speed limit, where the unchecked layer on the bare table
/// reaches several times its speed limit (`bare_link_table_does_not_diverge_with_the_layer`).
#[test]
fn new_refuses_an_arm_too_light_for_the_period_and_says_what_would_do() {
    let bare = SerialArm::ur5e();
    let q0 = paper::q0();
    let target = paper::regulation(&bare);
    for h in [1e-3, 2e-3] {
        for (name, c) in paper::controllers().unwrap() {
            let Err(gic::control::ControlError::ArmTooLight {
                armature,
                period,
                joint,
                damping_scale,
            }) = SafeController::new(c, Limits::ur5e(), h, &bare)
            else {
                panic!("h = {h} {name}: the bare table was accepted")
            };
            println!("h = {h} {name}: refused (joint {joint}, s_min {damping_scale:.4}); armature {armature:.4e} kg·m² or period {period:.3e} s");
            assert_eq!(joint, 5, "wrist 3 is the light one");
            assert!(armature > 0.0 && armature < 0.1 && period > 0.0 && period < h);
            let heavier = bare
                .clone()
                .with_armature(&Vector6::repeat(armature * 1.01));
            let layer = SafeController::new(c, Limits::ur5e(), h, &heavier).unwrap();
            assert!(SafeController::new(c, Limits::ur5e(), period * 0.99, &bare).is_ok());
            // Just below the armature it names, it is refused.
            let lighter = bare.clone().with_armature(&Vector6::repeat(armature * 0.9));
            assert!(SafeController::new(c, Limits::ur5e(), h, &lighter).is_err());
            let rec = simulate_arm(
                &heavier,
                &layer,
                &target,
                &q0,
                &Vector6::zeros(),
                &config(3.0, ControlTiming::ZeroOrderHold { period: h }),
            )
            .unwrap();
            let (speed, torque) = (peak_speed_ratio(&rec), peak_torque_ratio(&rec));
            println!("  with that armature: peak |q̇|/v_max {speed:.3}, peak |τ|/τ_max {torque:.3}");
            assert!(
                speed <= 1.2 && torque <= 1.0,
                "h = {h} {name}: {speed} {torque}"
            );
        }
    }
    let panda = SerialArm::<7>::from_urdf(
        include_str!("data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap();
    let limits = Limits::from_arm(&panda).unwrap();
    let [(_, gic1), _, _] = paper::controllers().unwrap();
    let err = SafeController::new(gic1, limits, 1e-3, &panda).unwrap_err();
    println!("Panda as shipped at 1 kHz: {err}");
    let gic::control::ControlError::ArmTooLight { armature, .. } = err else {
        panic!("{err:?}")
    };
    let fixed = panda.with_armature(&gic::nalgebra::SVector::repeat(armature * 1.01));
    assert!(SafeController::new(gic1, limits, 1e-3, &fixed).is_ok());
}
