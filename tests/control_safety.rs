//! The safety layer (`SafeController`, `Limits`, `sampled_stability_limit`)
//! on the UR5e. Claims checked, one test (or proptest) each:
//!
//! 1. **Total on finite input.** For GIC-1, GIC-2 and GIC-2*, periods 1 ms
//!    and 2 ms, `Limits::ur5e()` or random limits, with or without a
//!    torque-rate limit and a random `previous`, and for `q` anywhere in
//!    `[−2π, 2π]⁶` or exactly at the wrist (`q₅ = 0`), elbow (`q₃ = 0`) or
//!    shoulder singularity (built below), `q̇` from 0 to 1e6 rad/s and some
//!    entries exactly 1e300, targets 100 m away and half a turn off (angle
//!    exactly π and π − 1e−9), `|V_d|, |V̇_d|` up to 1e3 and 1e300:
//!    `evaluate` is `Ok`, `τ` finite with `|τᵢ| ≤ limitᵢ`. Always finite:
//!    `tau`, `gravity`, the weights and scales (in `[0, 1]`), `conditioning`
//!    (in `[0, 1]`), `guard_torque` (finite), `sampled_rate`, `e_v`, `f_g`,
//!    `potential`. `dissipation` is ≥ 0 and never NaN, and finite whenever
//!    `|q̇ᵢ| ≤ 1e6` and `|V_d|, |V̇_d| ≤ 1e3` (with `q̇` or `e_V` near 1e300
//!    the true power `e_VᵀK_d e_V` itself exceeds `f64::MAX`). Beyond the
//!    generated ranges, [`total_on_extreme_finite_input`] runs a grid up to
//!    `f64::MAX`.
//! 2. **Err only for bad input.** A NaN or infinity anywhere in `q`, `q̇`,
//!    `V_d`, `V̇_d` or the target pose gives `NonFiniteInput`; a target
//!    rotation `1.05·R` gives `InvalidTarget(NotOrthogonal)` and `−R`
//!    `InvalidTarget(Reflection)`, from `SafeController::evaluate` and from
//!    the plain `Controller::torque`; a rotation rounded to 8 digits is
//!    accepted by both.
//! 3. **Transparent in the interior.** Whenever `SafeStep::is_nominal()`,
//!    `tau == Controller::torque` bit for bit; on random interior states
//!    (UR5e with armature, 1 kHz, target within the saturation radius, slow
//!    and moving) at least 75 % are nominal (measured 85 %: the rest have
//!    `damping_scale < 1`, since `h·λ_max(M⁻¹J_bᵀK_dJ_b)` at 1 ms is close
//!    to the margin 1 — 0.98 at the paper's `q₀` — or a reference speed
//!    near the joint-speed limit); the paper's start is nominal in every flag.
//! 4. **Regulation is never refused and never blended**, at all three exact
//!    singularities, by the layer and by the plain controller.
//! 5. **Smooth through singularities** (bounds and measured values at
//!    [`singularity_sweeps_are_smooth`]); the authors' hard switch is not.
//!    With the UR5e's own torque limits the torque stays continuous on the
//!    same sweeps but gets steep where a wrist torque limit binds
//!    ([`singularity_sweeps_with_ur5e_limits`]); the torque-limit stage is
//!    continuous at a state where a first version jumped
//!    ([`torque_limit_stage_is_continuous`]).
//! 6. **Saturated elastic wrench**: `‖f_g‖ ≤ bound`, `elastic_scale = 1`
//!    inside the radius, and `f_g` is the exact gradient of `potential` for
//!    GIC-1 and GIC-2*, inside and outside the radius.
//! 7. **Sampled bound**: `sampled_rate ≤ margin` (in 1), it bounds the exact
//!    `period·λ_max·damping_scale`, `damping_scale ≈ h*/(2·2 ms)` at `q₀`,
//!    and `sampled_stability_limit` agrees with a bisection on ZOH
//!    simulations.
//! 8. **Speed guard**: zero up to 0.8·limit, positive beyond, nondecreasing
//!    in `|q̇ᵢ|`, passive (`dissipation = damping_scale·e_VᵀK_d e_V +
//!    Σ bᵢq̇ᵢ² ≥ 0`).
//! 9. **Validation** of `Limits` and of every `SafeController` setting, with
//!    the setting named in the error and its `Display`.

use core::f64::consts::PI;
use std::cell::Cell;

use gic::control::{
    conditioning, sampled_stability_limit, ControlError, Controller, Desired, LimitField, Limits,
    Potential, SafeController, SafeStep, DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON,
    DEFAULT_ELASTIC_SHARE, DEFAULT_SAMPLING_MARGIN, SPEED_GUARD_ONSET,
};
use gic::lie::GeometryError;
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use gic::sim::{paper, simulate_arm, ConstantPose, ControlTiming, Integrator, SimConfig};
use gic::so3;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;

// ---------------------------------------------------------------- helpers

/// The closed-loop model: the UR5e link table with 0.1 kg·m² armature.
fn arm() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

/// GIC-1, GIC-2, GIC-2* with the paper's gains.
fn controllers() -> [(&'static str, Controller); 3] {
    paper::controllers().unwrap()
}

fn with(q: &Vector6<f64>, i: usize, v: f64) -> Vector6<f64> {
    let mut q = *q;
    q[i] = v;
    q
}

fn vec6(s: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vector6<f64>> + Clone {
    proptest::array::uniform6(s).prop_map(Vector6::from)
}

fn unit3(v: &Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n < 1e-3 {
        Vector3::x()
    } else {
        v / n
    }
}

/// `(a₂, a₃, d₅)` of the UR5e table.
fn geometry() -> (f64, f64, f64) {
    let l = *SerialArm::ur5e().links();
    (l[1].a, l[2].a, l[4].d)
}

/// An exact shoulder singularity of the UR5e pattern.
///
/// How it is built. In DH frame {1} (origin on the base axis at height
/// `d₁`, `z₁` the shoulder axis, the base `z` axis along `y₁`) the wrist
/// centre `o₅` — where the wrist-2 and wrist-3 axes meet — sits at
/// `(x, a₂s₂ + a₃s₂₃ − d₅c₂₃₄, d₄)` with `x = a₂c₂ + a₃c₂₃ + d₅s₂₃₄`, and
/// `det J_b = s₃ s₅ a₂ a₃ x` (checked against the computed determinant in
/// [`shoulder_singularity_is_the_wrist_centre_over_the_base_axis`]). So the
/// shoulder singularity is `x = 0`: the wrist centre, moved along the
/// shoulder axis (by the fixed offset `d₄`), lies on the base `z` axis.
///
/// Given `q₂`, pick `s₂₃₄` in the interval where `c₂₃ = −(a₂c₂ + d₅s₂₃₄)/a₃`
/// lies in `[−1, 1]` (never empty: `|a₂| < |a₃| + d₅`) at fraction `u`,
/// then `q₂₃ = ±acos c₂₃` and `q₂₃₄ = asin s₂₃₄` or `π − asin s₂₃₄`: `x = 0`
/// to rounding (conditioning ≈ 1e−18 instead of ≈ 1e−2).
fn shoulder_singular(
    q1: f64,
    q2: f64,
    u: f64,
    b23: bool,
    b234: bool,
    q5: f64,
    q6: f64,
) -> Vector6<f64> {
    let (a2, a3, d5) = geometry();
    let c2 = q2.cos();
    let lo = ((-a2 * c2 - a3.abs()) / d5).max(-1.0);
    let hi = ((-a2 * c2 + a3.abs()) / d5).min(1.0);
    let s234 = lo + u * (hi - lo);
    let c23 = (-(a2 * c2 + d5 * s234) / a3).clamp(-1.0, 1.0);
    let q23 = if b23 { c23.acos() } else { -c23.acos() };
    let q234 = if b234 { s234.asin() } else { PI - s234.asin() };
    Vector6::new(q1, q2, q23 - q2, q234 - q23, q5, q6)
}

/// The fixed shoulder-singular configuration of the sweeps: q₃ = 1.2 and
/// q₅ = −1.2 keep the other two singularities far, and the authors'
/// `|det J_b| = 0.01` switch falls inside a ±0.5 rad sweep of q₂.
fn shoulder_q() -> Vector6<f64> {
    let (a2, a3, d5) = geometry();
    let (q2, q3) = (-2.2f64, 1.2f64);
    let x = a2 * q2.cos() + a3 * (q2 + q3).cos();
    let q234 = (-x / d5).asin();
    Vector6::new(0.2, q2, q3, q234 - q2 - q3, -1.2, 0.2)
}

/// The three exact singularities used by the deterministic tests, with the
/// joint each sweep moves: wrist (`q₀`, `q₅ = 0`), elbow (`q₀`, `q₃ = 0`),
/// shoulder ([`shoulder_q`], moving `q₂`).
fn singular_configurations() -> [(&'static str, Vector6<f64>, usize); 3] {
    [
        ("wrist", with(&paper::q0(), 4, 0.0), 4),
        ("elbow", with(&paper::q0(), 2, 0.0), 2),
        ("shoulder", shoulder_q(), 1),
    ]
}

fn cond(arm: &SerialArm<6>, q: &Vector6<f64>) -> f64 {
    let jb = arm.body_jacobian(q);
    conditioning(&jb, jb.determinant(), arm.characteristic_length())
}

/// Joint states anywhere in `[−2π, 2π]⁶`, or exactly singular.
fn joints_anywhere() -> BoxedStrategy<Vector6<f64>> {
    let a = -2.0 * PI..2.0 * PI;
    prop_oneof![
        4 => vec6(a.clone()),
        1 => vec6(a.clone()).prop_map(|q| with(&q, 4, 0.0)),
        1 => vec6(a.clone()).prop_map(|q| with(&q, 2, 0.0)),
        1 => vec6(a.clone()).prop_map(|q| with(&with(&q, 2, 0.0), 4, 0.0)),
        2 => (a.clone(), a.clone(), 0.0..=1.0f64, any::<bool>(), any::<bool>(), a.clone(), a.clone())
            .prop_map(|(q1, q2, u, b1, b2, q5, q6)| shoulder_singular(q1, q2, u, b1, b2, q5, q6)),
    ]
    .boxed()
}

/// `s·10^e` with `e ∈ [0, e_max]`: log-uniform magnitudes.
fn log_uniform(e_max: f64) -> impl Strategy<Value = f64> + Clone {
    (-1.0..1.0f64, 0.0..e_max).prop_map(|(s, e)| s * 10f64.powf(e))
}

fn sign() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![Just(1.0), Just(-1.0)]
}

/// Joint speeds: zero, ordinary, up to 1e6 rad/s, or with entries of ±1e300.
fn joint_speeds() -> BoxedStrategy<Vector6<f64>> {
    prop_oneof![
        1 => Just(Vector6::zeros()),
        3 => vec6(-3.0..3.0f64),
        3 => vec6(log_uniform(6.0)),
        1 => (vec6(-3.0..3.0f64), 0..6usize, sign()).prop_map(|(v, i, s)| with(&v, i, s * 1e300)),
        1 => vec6(sign()).prop_map(|s| s * 1e300),
    ]
    .boxed()
}

/// Desired twists: zero (regulation), ordinary, up to 1e3, or ±1e300 entries.
fn twists() -> BoxedStrategy<Vector6<f64>> {
    prop_oneof![
        3 => Just(Vector6::zeros()),
        3 => vec6(-1.0..1.0f64),
        2 => vec6(log_uniform(3.0)),
        1 => (vec6(-1.0..1.0f64), 0..6usize, sign()).prop_map(|(v, i, s)| with(&v, i, s * 1e300)),
        1 => vec6(sign()).prop_map(|s| s * 1e300),
    ]
    .boxed()
}

/// How the target's pose error is drawn.
#[derive(Debug, Clone)]
enum Rot {
    /// `exp(ψ)`, `‖ψ‖ < 3`.
    Random(Vector3<f64>),
    /// A half turn exactly: `2nnᵀ − I`.
    HalfTurn(Vector3<f64>),
    /// `exp(n (π − 1e−9))`.
    NearlyHalf(Vector3<f64>),
}

#[derive(Debug, Clone)]
struct TargetSpec {
    rot: Rot,
    /// Translation offset from the flange: ordinary, or exactly 100 m along `dir`.
    far: bool,
    offset: Vector3<f64>,
}

fn target_specs() -> impl Strategy<Value = TargetSpec> {
    let axis = proptest::array::uniform3(-1.0..1.0f64).prop_map(|a| unit3(&Vector3::from(a)));
    let rot = prop_oneof![
        2 => proptest::array::uniform3(-1.7..1.7f64).prop_map(|a| Rot::Random(Vector3::from(a))),
        1 => axis.clone().prop_map(Rot::HalfTurn),
        1 => axis.prop_map(Rot::NearlyHalf),
    ];
    (rot, any::<bool>(), proptest::array::uniform3(-1.0..1.0f64)).prop_map(|(rot, far, o)| {
        TargetSpec {
            rot,
            far,
            offset: Vector3::from(o),
        }
    })
}

fn build_target(arm: &SerialArm<6>, q: &Vector6<f64>, spec: &TargetSpec) -> Pose {
    let g = arm.forward_kinematics(q);
    let r_err = match &spec.rot {
        Rot::Random(psi) => *so3::exp(psi).matrix(),
        Rot::HalfTurn(n) => n * n.transpose() * 2.0 - Matrix3::identity(),
        Rot::NearlyHalf(n) => *so3::exp(&(n * (PI - 1e-9))).matrix(),
    };
    // g_d⁻¹g has rotation R_dᵀR = r_errᵀ.
    let r_d = Rotation3::from_matrix_unchecked(g.rotation().matrix() * r_err);
    let p_d = if spec.far {
        g.translation() + unit3(&spec.offset) * 100.0
    } else {
        g.translation() + spec.offset * 0.3
    };
    Pose::new(r_d, p_d)
}

/// Random limits: torques 1–500 N·m, speeds 0.3–10 rad/s.
fn random_limits() -> impl Strategy<Value = Limits> {
    (vec6(1.0..500.0f64), vec6(0.3..10.0f64)).prop_map(|(t, s)| Limits::new(t, s).unwrap())
}

#[derive(Debug, Clone)]
struct Layer {
    which: usize,
    period: f64,
    limits: Limits,
    rate: Option<Vector6<f64>>,
    margin: Option<f64>,
    elastic_bound: Option<f64>,
    stiffness_scale: Option<f64>,
}

impl Layer {
    fn build(&self) -> (Controller, SafeController, Limits, f64) {
        let c = controllers()[self.which].1;
        let limits = match self.rate {
            Some(r) => self.limits.with_torque_rate(r).unwrap(),
            None => self.limits,
        };
        let mut safe = SafeController::new_unchecked(c, limits, self.period).unwrap();
        if let Some(m) = self.margin {
            safe = safe.with_sampling_margin(m).unwrap();
        }
        if let Some(f) = self.elastic_bound {
            safe = safe.with_elastic_bound(f).unwrap();
        }
        if let Some(k) = self.stiffness_scale {
            safe = safe.with_stiffness_scale(k).unwrap();
        }
        (
            c,
            safe,
            limits,
            self.margin.unwrap_or(DEFAULT_SAMPLING_MARGIN),
        )
    }
}

fn layers() -> impl Strategy<Value = Layer> {
    (
        0..3usize,
        prop_oneof![Just(1e-3), Just(2e-3)],
        prop_oneof![1 => Just(Limits::ur5e()), 1 => random_limits()],
        proptest::option::of(vec6(1.0..1e5f64)),
        proptest::option::weighted(0.3, 0.05..1.95f64),
        proptest::option::weighted(0.2, log_uniform(3.0).prop_map(|x| x.abs() + 0.1)),
        proptest::option::weighted(0.2, 0.05..=1.0f64),
    )
        .prop_map(
            |(which, period, limits, rate, margin, elastic_bound, stiffness_scale)| Layer {
                which,
                period,
                limits,
                rate,
                margin,
                elastic_bound,
                stiffness_scale,
            },
        )
}

fn previous() -> impl Strategy<Value = Option<Vector6<f64>>> {
    prop_oneof![
        2 => Just(None),
        3 => vec6(-200.0..200.0f64).prop_map(Some),
        1 => vec6(log_uniform(300.0)).prop_map(Some),
    ]
}

fn in_unit(x: f64) -> bool {
    (0.0..=1.0).contains(&x)
}

/// The checks of claims 1 and 7 on one evaluated step.
#[allow(clippy::too_many_arguments)]
fn check_total(
    arm: &SerialArm<6>,
    safe: &SafeController,
    limits: &Limits,
    margin: f64,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    d: &Desired,
    prev: Option<&Vector6<f64>>,
    s: &SafeStep,
) -> Result<(), TestCaseError> {
    let lim = limits.torque();
    for i in 0..6 {
        prop_assert!(
            s.tau[i].is_finite() && s.tau[i].abs() <= lim[i],
            "tau[{i}] = {} limit {}",
            s.tau[i],
            lim[i]
        );
    }
    let finite6 = |v: &Vector6<f64>| v.iter().all(|x| x.is_finite());
    prop_assert!(finite6(&s.gravity));
    prop_assert!(
        in_unit(s.feedforward_weight),
        "w = {}",
        s.feedforward_weight
    );
    prop_assert!(in_unit(s.damping_scale), "s = {}", s.damping_scale);
    prop_assert!(in_unit(s.elastic_scale), "φ' = {}", s.elastic_scale);
    prop_assert!(
        in_unit(s.singularity_weight),
        "sw = {}",
        s.singularity_weight
    );
    prop_assert!(within!(
        "control_safety::check_total:382",
        s.feedforward_weight,
        s.singularity_weight,
        false
    ));
    prop_assert!(
        s.conditioning.is_finite() && s.conditioning >= 0.0 && s.conditioning <= 1.0 + 1e-12,
        "conditioning {}",
        s.conditioning
    );
    prop_assert!(s.guard_torque.iter().all(|t| t.is_finite()));
    // Claim 7: below the margin at every state.
    prop_assert!(
        s.sampled_rate.is_finite()
            && s.sampled_rate >= 0.0
            && s.sampled_rate <= margin * (1.0 + 1e-12),
        "sampled_rate {} margin {margin}",
        s.sampled_rate
    );
    prop_assert!(finite6(&s.e_v), "e_v {:?}", s.e_v);
    prop_assert!(finite6(&s.f_g), "f_g {:?}", s.f_g);
    prop_assert!(s.potential.is_finite() && s.potential >= 0.0);
    prop_assert!(!s.dissipation.is_nan() && s.dissipation >= 0.0);
    prop_assert!(!s.tank_rate.is_nan() && !s.storage.is_nan() && !s.storage_rate.is_nan());
    prop_assert!(
        s.tank >= 0.0 && s.tank_content <= safe.tank_reserve(),
        "tank {} content {}",
        s.tank,
        s.tank_content
    );
    prop_assert!(in_unit(s.tank_weight));
    let moderate = qd.amax() <= 1e6 && d.velocity.amax() <= 1e3 && d.acceleration.amax() <= 1e3;
    if moderate {
        prop_assert!(s.dissipation.is_finite(), "dissipation {}", s.dissipation);
    }
    if d.is_at_rest() {
        prop_assert_eq!(s.singularity_weight, 1.0);
    }
    prop_assert!(!s.clamped || s.saturated);
    prop_assert!(!s.rate_limited || s.saturated);
    match (limits.torque_rate(), prev) {
        (Some(rate), Some(p)) => {
            for i in 0..6 {
                // A previous torque within the limits is always reachable.
                if p[i].abs() <= lim[i] {
                    let step = rate[i] * safe.period();
                    prop_assert!(
                        within!(
                            "control_safety::check_total:424",
                            (s.tau[i] - p[i]).abs(),
                            step + 1e-12 * (p[i].abs() + step),
                            false
                        ),
                        "joint {i}: moved {} > {step}",
                        (s.tau[i] - p[i]).abs()
                    );
                }
            }
        }
        _ => prop_assert!(!s.rate_limited),
    }
    // Claim 7: u ≥ λ_max(M⁻¹J_bᵀK_dJ_b), so with the guard off the exact
    // period·λ_max·damping_scale is below the reported rate.
    if s.guard_torque == Vector6::zeros() {
        let h_star = sampled_stability_limit(arm, q, safe.controller().kd()).unwrap();
        let exact = safe.period() * 2.0 / h_star * s.damping_scale;
        prop_assert!(
            within!(
                "control_safety::check_total:439",
                exact,
                s.sampled_rate * (1.0 + 1e-12),
                false
            ),
            "exact {exact} > bound {}",
            s.sampled_rate
        );
    }
    Ok(())
}

// ------------------------------------------------------------ 1 and 7: total

proptest! {
    #![proptest_config(crate::common::config(4000))]

    /// Claim 1 (and the per-state parts of claim 7).
    #[test]
    fn total_on_finite_input(
        layer in layers(),
        q in joints_anywhere(),
        qd in joint_speeds(),
        spec in target_specs(),
        v in twists(),
        a in twists(),
        prev in previous(),
    ) {
        let arm = arm();
        let (_, safe, limits, margin) = layer.build();
        let d = Desired { pose: build_target(&arm, &q, &spec), velocity: v, acceleration: a, wrench: Default::default() };
        let s = safe.evaluate(&arm, &q, &qd, &d, prev.as_ref(), None);
        prop_assert!(s.is_ok(), "{:?}", s);
        let s = s.unwrap();
        check_total(&arm, &safe, &limits, margin, &q, &qd, &d, prev.as_ref(), &s)?;
        // The stateful step is the same evaluation, its rate limit starting
        // from G(q) (the default initial torque), and keeps the torque and
        // the budget.
        let mut stepper = safe;
        let first = stepper.step(&arm, &q, &qd, &d).unwrap();
        let hold = arm.gravity(&q);
        prop_assert_eq!(first, safe.evaluate(&arm, &q, &qd, &d, Some(&hold), None).unwrap());
        let second = stepper.step(&arm, &q, &qd, &d).unwrap();
        // The second step holds the target carried by V_d over one period
        // (the first's at rest): a requested target that did not move is a
        // change, paid from the tank (stage 0), then the same evaluation
        // at the applied target with the paid tank.
        if v == Vector6::zeros() {
            prop_assert_eq!(second.change_energy, 0.0);
            prop_assert_eq!(second.target, d.pose);
        }
        let applied = Desired { pose: second.target, ..d };
        let mut expected = safe.evaluate(&arm, &q, &qd, &applied, Some(&first.tau), Some(second.tank_content)).unwrap();
        expected.requested_target = d.pose;
        expected.change_energy = second.change_energy;
        expected.change_spill = second.change_spill;
        expected.change_pending = second.change_pending;
        prop_assert_eq!(second, expected);
    }
}

/// Claim 1 beyond the generated ranges: a grid of finite but absurd
/// inputs — `q` up to `±f64::MAX`, `q̇` and `V_d`, `V̇_d` up to `f64::MAX`,
/// targets up to `f64::MAX` m away, a half-turn target, a torque-rate
/// limit with `previous = 1e300` — still gives `Ok`, a finite `τ` within
/// the limits, weights and scales in `[0, 1]`, and a `dissipation` that is
/// ≥ 0 and not NaN. (`e_v` may overflow here: it is `J_b q̇ − V*_d`.)
/// This grid found two bugs in the layer, both fixed on this branch: an
/// `Ok` with `tau = [NaN; 6]` (a non-finite damping entry on a joint
/// already past its limit kept the damping scale > 0) and a NaN
/// `feedforward_weight` (an overflowed `q̇_r`).
#[test]
fn total_on_extreme_finite_input() {
    let arm = arm();
    let limits = Limits::ur5e()
        .with_torque_rate(Vector6::repeat(1000.0))
        .unwrap();
    let big = f64::MAX;
    let joints = [
        paper::q0(),
        with(&paper::q0(), 4, 0.0),
        with(&paper::q0(), 2, 0.0),
        shoulder_q(),
        Vector6::repeat(1e300),
        Vector6::repeat(big),
        Vector6::new(big, -big, big, -big, big, -big),
    ];
    let half_turn = so3::exp(&(Vector3::new(1.0, 2.0, -2.0) * (PI / 3.0)));
    let mut n = 0;
    for (name, c) in controllers() {
        let safe = SafeController::new_unchecked(c, limits, 1e-3).unwrap();
        for q in joints {
            let r0 = *arm.forward_kinematics(&paper::q0()).rotation();
            for rot in [r0, r0 * half_turn] {
                for qdm in [0.0, 1.0, 1e150, 1e300, big] {
                    for dist in [0.0, 1e3, 1e10, 1e100, 1e200, 1e300, big] {
                        for vm in [0.0, 1.0, 1e150, 1e300, big] {
                            for am in [0.0, 1e300, big] {
                                let qd = Vector6::new(1.0, -1.0, 0.5, -0.5, 1.0, 0.3) * qdm;
                                let d = Desired {
                                    pose: Pose::new(rot, Vector3::new(dist, -dist, dist)),
                                    velocity: Vector6::new(1.0, 0.5, -1.0, 0.2, 1.0, -0.7) * vm,
                                    acceleration: Vector6::new(-1.0, 0.5, 1.0, 0.2, -1.0, 0.7) * am,
                                    wrench: Default::default(),
                                };
                                let tag = format!(
                                    "{name} q {:e} q̇ {qdm:e} dist {dist:e} V {vm:e} V̇ {am:e}",
                                    q[0]
                                );
                                let s = safe
                                    .evaluate(
                                        &arm,
                                        &q,
                                        &qd,
                                        &d,
                                        Some(&Vector6::repeat(1e300)),
                                        None,
                                    )
                                    .unwrap_or_else(|e| panic!("{tag}: {e:?}"));
                                for i in 0..6 {
                                    assert!(
                                        s.tau[i].is_finite()
                                            && s.tau[i].abs() <= limits.torque()[i],
                                        "{tag}: {s:?}"
                                    );
                                }
                                for x in [
                                    s.feedforward_weight,
                                    s.damping_scale,
                                    s.elastic_scale,
                                    s.singularity_weight,
                                ] {
                                    assert!(in_unit(x), "{tag}: {s:?}");
                                }
                                assert!(s.gravity.iter().all(|x| x.is_finite()), "{tag}");
                                assert!(
                                    s.f_g.iter().all(|x| x.is_finite()) && s.potential.is_finite(),
                                    "{tag}"
                                );
                                assert!(
                                    s.conditioning.is_finite() && s.sampled_rate.is_finite(),
                                    "{tag}"
                                );
                                assert!(s.guard_torque.iter().all(|t| t.is_finite()), "{tag}");
                                assert!(
                                    !s.dissipation.is_nan() && s.dissipation >= 0.0,
                                    "{tag}: {s:?}"
                                );
                                n += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    assert_eq!(n, 3 * 7 * 2 * 5 * 7 * 5 * 3);
}

/// The generator really reaches the exact singularities: every shoulder
/// configuration it builds has conditioning at rounding level.
#[test]
fn shoulder_singularity_is_the_wrist_centre_over_the_base_axis() {
    let arm = arm();
    let (a2, a3, d5) = geometry();
    // det J_b = s₃ s₅ a₂ a₃ x, x = a₂c₂ + a₃c₂₃ + d₅s₂₃₄, at ordinary states.
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..200 {
        let q = Vector6::from_fn(|_, _| 3.0 * next());
        let x = a2 * q[1].cos() + a3 * (q[1] + q[2]).cos() + d5 * (q[1] + q[2] + q[3]).sin();
        let formula = q[2].sin() * q[4].sin() * a2 * a3 * x;
        let det = arm.body_jacobian(&q).determinant();
        assert!(
            (det - formula).abs() <= 1e-12,
            "det {det:e} formula {formula:e}"
        );
    }
    // The wrist centre o₅ = o₄ + d₅ z₄ from the generic DH chain of the first
    // four links: its horizontal part is parallel to the (horizontal)
    // shoulder axis z₁, so moving it along z₁ reaches the base z axis.
    let links = *SerialArm::ur5e().links();
    let first4 = SerialArm::<4>::new([links[0], links[1], links[2], links[3]]).unwrap();
    let first1 = SerialArm::<1>::new([links[0]]).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let q = shoulder_singular(
            3.0 * next(),
            3.0 * next(),
            0.5 * (next() + 1.0),
            next() > 0.0,
            next() > 0.0,
            3.0 * next(),
            3.0 * next(),
        );
        let c = cond(&arm, &q);
        worst = worst.max(c);
        let t4 = first4.forward_kinematics(&nalgebra::Vector4::new(q[0], q[1], q[2], q[3]));
        let o5 = t4.translation() + t4.rotation() * Vector3::z() * d5;
        let z1 = first1
            .forward_kinematics(&nalgebra::Vector1::new(q[0]))
            .rotation()
            * Vector3::z();
        assert!(z1.z.abs() < 1e-15);
        let cross = o5.x * z1.y - o5.y * z1.x;
        assert!(cross.abs() < 1e-15, "o₅ off the plane by {cross:e}");
        // Ordinary states have conditioning ~1e−2; these sit at rounding level.
        assert!(c < 1e-14, "conditioning {c:e} at {q:?}");
    }
    eprintln!("shoulder: worst conditioning of the built configurations {worst:e}");
    for (name, q, _) in singular_configurations() {
        assert!(cond(&arm, &q) < 1e-15, "{name}: {:e}", cond(&arm, &q));
    }
}

// ------------------------------------------------------ 2: Err only for bad input

fn poison() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]
}

proptest! {
    #![proptest_config(crate::common::config(600))]

    /// Claim 2: one non-finite entry anywhere → `NonFiniteInput`, from the
    /// layer (evaluate and step) and from the plain controller.
    #[test]
    fn non_finite_input_is_the_only_error(
        layer in layers(),
        q in joints_anywhere(),
        qd in vec6(-3.0..3.0f64),
        spec in target_specs(),
        v in vec6(-1.0..1.0f64),
        a in vec6(-1.0..1.0f64),
        where_ in 0..6usize,
        k in 0..16usize,
        bad in poison(),
    ) {
        let arm = arm();
        let (c, safe, _, _) = layer.build();
        let mut d = Desired { pose: build_target(&arm, &q, &spec), velocity: v, acceleration: a, wrench: Default::default() };
        let (mut q, mut qd) = (q, qd);
        match where_ {
            0 => q[k % 6] = bad,
            1 => qd[k % 6] = bad,
            2 => d.velocity[k % 6] = bad,
            3 => d.acceleration[k % 6] = bad,
            4 => {
                let mut m = *d.pose.rotation().matrix();
                m[k % 9] = bad;
                d.pose = Pose::new(Rotation3::from_matrix_unchecked(m), *d.pose.translation());
            }
            _ => {
                let mut p = *d.pose.translation();
                p[k % 3] = bad;
                d.pose = Pose::new(*d.pose.rotation(), p);
            }
        }
        let nf = |e: ControlError| matches!(e, ControlError::NonFiniteInput { value, .. } if !value.is_finite());
        prop_assert!(safe.evaluate(&arm, &q, &qd, &d, None, None).err().is_some_and(nf));
        let mut stepper = safe;
        prop_assert!(stepper.step(&arm, &q, &qd, &d).err().is_some_and(nf));
        prop_assert!(c.torque(&arm, &q, &qd, &d).err().is_some_and(nf));
        // The three name the same input and entry.
        let at = |e: Option<ControlError>| match e {
            Some(ControlError::NonFiniteInput { input, index, .. }) => Some((input, index)),
            _ => None,
        };
        prop_assert_eq!(at(safe.evaluate(&arm, &q, &qd, &d, None, None).err()), at(c.torque(&arm, &q, &qd, &d).err()));
    }

    /// Claim 2: a scaled or reflected target rotation is rejected by both
    /// the layer and the plain law; one rounded to 8 digits is accepted.
    #[test]
    fn invalid_target_rotations(
        layer in layers(),
        q in vec6(-3.0..3.0f64),
        qd in vec6(-1.0..1.0f64),
        psi in proptest::array::uniform3(-1.8..1.8f64),
        moving in any::<bool>(),
    ) {
        let arm = arm();
        let (c, safe, _, _) = layer.build();
        let r = so3::exp(&Vector3::from(psi));
        let p = arm.forward_kinematics(&q).translation() + Vector3::new(0.1, -0.05, 0.02);
        let (v, a) = if moving {
            (Vector6::repeat(0.1), Vector6::repeat(-0.05))
        } else {
            (Vector6::zeros(), Vector6::zeros())
        };
        let target = |m: Matrix3<f64>| Desired {
            pose: Pose::new(Rotation3::from_matrix_unchecked(m), p),
            velocity: v,
            acceleration: a,
            wrench: Default::default(),
        };
        // 1.05·R: ‖(1.05² − 1)I‖_F = 0.1025·√3.
        let scaled = target(r.matrix() * 1.05);
        let expect = 0.1025 * 3f64.sqrt();
        for got in [
            safe.evaluate(&arm, &q, &qd, &scaled, None, None).map(|s| s.tau),
            c.torque(&arm, &q, &qd, &scaled),
        ] {
            match got {
                Err(ControlError::InvalidTarget(GeometryError::NotOrthogonal { deviation })) => {
                    prop_assert!(within!("control_safety::invalid_target_rotations:744", (deviation - expect).abs(), 1e-9, true), "deviation {deviation}");
                }
                other => prop_assert!(false, "scaled rotation: {other:?}"),
            }
        }
        let reflected = target(-r.matrix());
        for got in [
            safe.evaluate(&arm, &q, &qd, &reflected, None, None).map(|s| s.tau),
            c.torque(&arm, &q, &qd, &reflected),
        ] {
            match got {
                Err(ControlError::InvalidTarget(GeometryError::Reflection { det })) => {
                    prop_assert!(within!("control_safety::invalid_target_rotations:756", (det + 1.0).abs(), 1e-9, true), "det {det}");
                }
                other => prop_assert!(false, "reflection: {other:?}"),
            }
        }
        // Rounded to 8 significant digits: passes so3::rotation_from_matrix,
        // and is accepted by both.
        let rounded = r.matrix().map(|x| {
            if x == 0.0 { 0.0 } else {
                let e = 10f64.powi(7 - x.abs().log10().floor() as i32);
                (x * e).round() / e
            }
        });
        prop_assert!(so3::rotation_from_matrix(&rounded).is_ok());
        let ok = target(rounded);
        prop_assert!(safe.evaluate(&arm, &q, &qd, &ok, None, None).is_ok());
        // The plain law may refuse a moving target for conditioning, never
        // for the rotation.
        match c.torque(&arm, &q, &qd, &ok) {
            Ok(_) => {}
            Err(ControlError::IllConditionedJacobian { .. }) if moving => {}
            Err(e) => prop_assert!(false, "rounded rotation: {e:?}"),
        }
    }
}

// ------------------------------------------------- 3: transparent in the interior

/// Claim 3, random part. States: `q ∈ [−π, π]⁶` with `|sin q₃|, |sin q₅| ≥ 0.3`
/// and conditioning ≥ 2·`DEFAULT_BLEND_ON` (away from all three
/// singularities), `|q̇ᵢ| ≤ 0.3`, target `FK(q)·exp(ξ)` with `|ξᵢ| ≤ 0.03`
/// (each part of the potential below its saturation energy: GIC-1's
/// rotational part at most 0.27 J of its 0.55 J, the translational parts and
/// GIC-2's at most 0.14 J of 1.1 J), `|V_dᵢ|, |V̇_dᵢ| ≤ 0.1`; 1 kHz,
/// `Limits::ur5e()`.
#[test]
fn transparent_in_the_interior() {
    let arm = arm();
    let strategy = (
        vec6(-PI..PI),
        vec6(-0.3..0.3f64),
        vec6(-0.03..0.03f64),
        vec6(-0.1..0.1f64),
        vec6(-0.1..0.1f64),
    );
    let (total, nominal) = (Cell::new(0usize), Cell::new(0usize));
    let mut runner = TestRunner::new(crate::common::config(700));
    runner
        .run(&strategy, |(q, qd, off, v, a)| {
            if q[4].sin().abs() < 0.3
                || q[2].sin().abs() < 0.3
                || cond(&arm, &q) < 2.0 * DEFAULT_BLEND_ON
            {
                return Ok(());
            }
            let d = Desired {
                pose: arm.forward_kinematics(&q) * se3::exp(&off),
                velocity: v,
                acceleration: a,
                wrench: Default::default(),
            };
            for (name, c) in controllers() {
                let safe = SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).unwrap();
                let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
                prop_assert_eq!(s.elastic_scale, 1.0, "{} inside the radius", name);
                prop_assert_eq!(s.singularity_weight, 1.0);
                total.set(total.get() + 1);
                if s.is_nominal() {
                    nominal.set(nominal.get() + 1);
                    let plain = c.torque(&arm, &q, &qd, &d).unwrap();
                    prop_assert!(s.tau == plain, "{}: {:?} vs {:?}", name, s.tau, plain);
                }
            }
            Ok(())
        })
        .unwrap();
    let frac = nominal.get() as f64 / total.get() as f64;
    eprintln!(
        "interior: {} of {} states nominal ({frac:.3})",
        nominal.get(),
        total.get()
    );
    assert!(total.get() >= 600, "only {} interior states", total.get());
    assert!(frac >= 0.75, "nominal fraction {frac}");
}

/// Claim 3, fixed part: the paper's tracking case 0.1 s in, at the start
/// pose `q₀` at rest, 1 kHz: every flag nominal, and the plain law's torque
/// and terms bit for bit.
#[test]
fn paper_start_is_nominal() {
    let arm = arm();
    let q = paper::q0();
    let qd = Vector6::zeros();
    let d = gic::sim::Trajectory::desired(&paper::tracking_trajectory(&arm), 0.1);
    assert!(!d.is_at_rest());
    for (name, c) in controllers() {
        let safe = SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).unwrap();
        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
        let plain = c.step(&arm, &q, &qd, &d).unwrap();
        assert!(s.is_nominal(), "{name}: {s:?}");
        assert_eq!(s.feedforward_weight, 1.0);
        assert_eq!(s.singularity_weight, 1.0);
        assert_eq!(s.damping_scale, 1.0);
        assert_eq!(s.elastic_scale, 1.0);
        assert!(!s.saturated && !s.clamped && !s.rate_limited);
        assert_eq!(s.guard_torque, Vector6::zeros());
        assert!(s.sampled_rate < DEFAULT_SAMPLING_MARGIN);
        assert!(s.conditioning > DEFAULT_BLEND_ON);
        assert!(s.potential < safe.saturation_energy(), "{name}");
        assert_eq!(s.tau, plain.tau, "{name}");
        assert_eq!(s.e_v, plain.e_v);
        assert!((s.f_g - plain.f_g).norm() <= 1e-12 * plain.f_g.norm());
        assert_eq!(s.gravity, arm.gravity(&q));
        assert_eq!(s.gravity_compensated(), s.tau - s.gravity);
        // The storage falls at the damping's power, and the full tank spills it.
        // (GIC-2's published wrench adds the defect (𝓑ᵀK_ξξ − K_ξξ)·e_V.)
        let kd_power = s.e_v.dot(&(c.kd() * s.e_v));
        let defect = match c.potential() {
            Potential::LieAlgebra { k_xi } => {
                let g = arm.forward_kinematics(&q);
                (gic::control::f_g2_exact(&g, &d.pose, k_xi)
                    - gic::control::f_g2(&g, &d.pose, k_xi))
                .dot(&s.e_v)
            }
            _ => 0.0,
        };
        let scale = kd_power + s.f_g.dot(&s.e_v).abs() + defect.abs();
        assert!(
            (s.storage_rate + kd_power - defect).abs() <= 1e-12 * scale,
            "{name}: V̇ {} vs {}",
            s.storage_rate,
            defect - kd_power
        );
        assert!((s.dissipation - (kd_power - defect).max(0.0)).abs() <= 1e-12 * scale);
    }
}

// ---------------------------------------------- 4: regulation never refused

proptest! {
    #![proptest_config(crate::common::config(300))]

    /// Claim 4 on random exact singularities (random other joints, speeds,
    /// targets, limits): regulation is Ok, weight 1, never blended.
    #[test]
    fn regulation_at_exact_singularities(
        layer in layers(),
        q in joints_anywhere(),
        qd in vec6(-3.0..3.0f64),
        spec in target_specs(),
    ) {
        let arm = arm();
        let (c, safe, _, _) = layer.build();
        let d = Desired::at_rest(build_target(&arm, &q, &spec));
        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
        prop_assert_eq!(s.singularity_weight, 1.0);
        if s.saturated {
            prop_assert!(within!("control_safety::regulation_at_exact_singularities:913", s.feedforward_weight, 1.0, false));
        } else {
            prop_assert_eq!(s.feedforward_weight, 1.0);
        }
        prop_assert!(c.torque(&arm, &q, &qd, &d).is_ok());
    }
}

/// Claim 4 at the three fixed exact singularities, for every controller.
#[test]
fn regulation_is_never_refused_nor_blended() {
    let arm = arm();
    for (sname, q, _) in singular_configurations() {
        assert!(cond(&arm, &q) < 1e-15);
        for qd in [
            Vector6::zeros(),
            Vector6::new(0.3, -0.2, 0.1, 0.4, -0.3, 0.2),
        ] {
            for target in [
                arm.forward_kinematics(&q),
                arm.forward_kinematics(&q)
                    * se3::exp(&Vector6::new(0.05, 0.0, -0.03, 0.1, 0.2, 0.0)),
                paper::regulation_target(&arm),
            ] {
                let d = Desired::at_rest(target);
                for (name, c) in controllers() {
                    for period in [1e-3, 2e-3] {
                        let safe =
                            SafeController::new_unchecked(c, Limits::ur5e(), period).unwrap();
                        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
                        assert_eq!(s.singularity_weight, 1.0, "{sname} {name}");
                        assert!(s.conditioning < 1e-15);
                        if !s.saturated {
                            assert_eq!(s.feedforward_weight, 1.0, "{sname} {name}");
                        }
                        let plain = c.torque(&arm, &q, &qd, &d);
                        assert!(plain.is_ok(), "{sname} {name}: {plain:?}");
                        if s.is_nominal() {
                            assert_eq!(s.tau, plain.unwrap());
                        }
                    }
                }
            }
        }
    }
}

// ------------------------------------------- 5: smooth through singularities

/// What a sweep evaluates at each point: `(τ, w, singularity weight)`.
type SweepFn<'a> = dyn Fn(&Vector6<f64>) -> (Vector6<f64>, f64, f64) + 'a;

/// `(name, q_s, swept joint, q̇, desired)`.
type SweepCase = (&'static str, Vector6<f64>, usize, Vector6<f64>, Desired);

/// Largest `‖Δτ‖/Δq`, largest `|Δw|/Δq` and largest single `‖Δτ‖` on a grid
/// of `n` points over `q_j ∈ q_s ± half`, and the weights at the ends and at
/// the singular point itself.
struct Sweep {
    torque_quotient: f64,
    weight_quotient: f64,
    largest_step: f64,
    ends: [(f64, f64); 2],
    centre: (f64, f64),
}

fn sweep(q_s: &Vector6<f64>, j: usize, half: f64, n: usize, f: &SweepFn) -> Sweep {
    assert!(n % 2 == 1);
    let dq = 2.0 * half / (n - 1) as f64;
    let mut out = Sweep {
        torque_quotient: 0.0,
        weight_quotient: 0.0,
        largest_step: 0.0,
        ends: [(0.0, 0.0); 2],
        centre: (0.0, 0.0),
    };
    let mut prev: Option<(Vector6<f64>, f64)> = None;
    for i in 0..n {
        // The centre point is q_s itself, exactly.
        let x = (i as f64 - ((n - 1) / 2) as f64) * dq;
        let q = with(q_s, j, q_s[j] + x);
        let (tau, w, sw) = f(&q);
        if i == 0 {
            out.ends[0] = (w, sw);
        }
        if i == n - 1 {
            out.ends[1] = (w, sw);
        }
        if i == (n - 1) / 2 {
            out.centre = (w, sw);
        }
        if let Some((pt, pw)) = prev {
            let step = (tau - pt).norm();
            out.torque_quotient = out.torque_quotient.max(step / dq);
            out.largest_step = out.largest_step.max(step);
            out.weight_quotient = out.weight_quotient.max((w - pw).abs() / dq);
        }
        prev = Some((tau, w));
    }
    out
}

/// The sweeps of claim 5: ±0.5 rad through each exact singularity (wrist
/// `q₅` and elbow `q₃` at the paper's `q₀`, shoulder `q₂` at
/// [`shoulder_q`]), UR5e with armature, 1 kHz, target `FK(q_s)·exp(ξ)`
/// moving with `V_d = (0.23, −0.01, −0.26, 0.04, 0.1, 0.17)`
/// (`|V_d| = 0.401`), `V̇_d` fixed, for `q̇ = 0` and
/// `q̇ = 0.3·(0.5, −0.4, 0.3, 0.6, −0.5, 0.4)` (`|q̇| = 0.34`).
fn sweep_cases() -> Vec<SweepCase> {
    let arm = arm();
    let v = Vector6::new(0.23, -0.01, -0.26, 0.04, 0.1, 0.17);
    let mut out = Vec::new();
    for (sname, q_s, j) in singular_configurations() {
        let d = Desired {
            pose: arm.forward_kinematics(&q_s)
                * se3::exp(&Vector6::new(0.02, -0.01, 0.01, 0.03, 0.02, -0.02)),
            velocity: v,
            acceleration: Vector6::new(0.1, 0.2, -0.1, 0.1, -0.2, 0.1),
            wrench: Default::default(),
        };
        for qd in [
            Vector6::zeros(),
            Vector6::new(0.5, -0.4, 0.3, 0.6, -0.5, 0.4) * 0.3,
        ] {
            out.push((sname, q_s, j, qd, d));
        }
    }
    out
}

/// Claim 5, the blend. On the sweeps of [`sweep_cases`], with the UR5e's
/// speed limits and 10× its torque limits (so that the torque-limit stage
/// never acts — asserted: no point is `saturated` — and the sweep isolates
/// the singularity blend; the UR5e's own limits are
/// [`singularity_sweeps_with_ur5e_limits`]), on grids of 20 001 points
/// (Δq = 5e−5) and 200 001 points (Δq = 5e−6), all three controllers.
/// `V_d` was chosen so that the feed-forward weight is 1 at both ends of
/// all six sweeps (out of 3000 random directions rounded to 0.01) while the
/// plain `q̇_r = J_b⁻¹V*_d` still blows up near the singular points (past
/// 10 rad/s within 0.03 rad of each; checked), so the blend really carries
/// a diverging feed-forward to zero.
///
/// Measured (max over controllers and the two `q̇`, fine grid), bound
/// asserted (each measured value is above half its bound):
///
/// | sweep    | max ‖Δτ‖/Δq (N·m/rad) | bound | max \|Δw\|/Δq (1/rad) | bound |
/// |----------|------------------------|-------|-----------------------|-------|
/// | wrist    | 277                    | 500   | 28.9                  | 50    |
/// | elbow    | 410                    | 800   | 61.3                  | 100   |
/// | shoulder | 436                    | 800   | 44.7                  | 80    |
///
/// The 10× finer grid raises no maximum by more than 10 % (measured: by
/// < 0.1 %; a jump of size `J` would raise it 10×, to `J/Δq`). The
/// weights (`feedforward_weight`, `singularity_weight`) are 1 at both ends
/// and 0 at the singular point. The authors' switch
/// (`with_singularity_fallback(0.01)`) on the same sweeps jumps: its largest
/// single step stays ≥ 0.5 N·m on the fine grid (measured 1.06–3.0 N·m) and
/// its quotient grows ≥ 5× with the grid (measured ≈ 10×).
#[test]
fn singularity_sweeps_are_smooth() {
    let arm = arm();
    let limits = Limits::new(
        Limits::ur5e().torque() * 10.0,
        *Limits::ur5e().joint_speed(),
    )
    .unwrap();
    let bound = |name: &str| match name {
        "wrist" => (500.0, 50.0),
        "elbow" => (800.0, 100.0),
        _ => (800.0, 80.0),
    };
    let mut worst: std::collections::BTreeMap<&str, (f64, f64)> = Default::default();
    for (sname, q_s, j, qd, d) in sweep_cases() {
        let (tau_bound, w_bound) = bound(sname);
        for (name, c) in controllers() {
            // The feed-forward the blend removes does diverge here.
            let blowup = [-0.03, -0.01, 0.01, 0.03]
                .iter()
                .map(|x| {
                    c.step(&arm, &with(&q_s, j, q_s[j] + x), &qd, &d)
                        .unwrap()
                        .qd_r
                        .amax()
                })
                .fold(0.0, f64::max);
            assert!(blowup > 10.0, "{sname} {name}: max |q̇_r| {blowup}");

            let safe = SafeController::new_unchecked(c, limits, 1e-3).unwrap();
            let f = |q: &Vector6<f64>| {
                let s = safe.evaluate(&arm, q, &qd, &d, None, None).unwrap();
                assert!(!s.saturated, "{sname} {name}: torque limit acted at {q:?}");
                (s.tau, s.feedforward_weight, s.singularity_weight)
            };
            let coarse = sweep(&q_s, j, 0.5, 20_001, &f);
            let fine = sweep(&q_s, j, 0.5, 200_001, &f);
            let tag = format!(
                "{sname} {name} |q̇| = {:.2}, wrist limit {}",
                qd.norm(),
                limits.torque()[3]
            );
            eprintln!(
                "{tag}: ‖Δτ‖/Δq {:.4e} → {:.4e}, |Δw|/Δq {:.4e} → {:.4e}",
                coarse.torque_quotient,
                fine.torque_quotient,
                coarse.weight_quotient,
                fine.weight_quotient
            );
            for s in [&coarse, &fine] {
                assert!(
                    s.torque_quotient <= tau_bound,
                    "{tag}: {}",
                    s.torque_quotient
                );
                assert!(s.weight_quotient <= w_bound, "{tag}: {}", s.weight_quotient);
                // 1 far from the singularity, 0 at it, for both weights.
                assert_eq!(s.ends, [(1.0, 1.0); 2], "{tag}");
                assert_eq!(s.centre, (0.0, 0.0), "{tag}");
            }
            assert!(
                fine.torque_quotient <= 1.1 * coarse.torque_quotient,
                "{tag}"
            );
            assert!(
                fine.weight_quotient <= 1.1 * coarse.weight_quotient,
                "{tag}"
            );
            let e = worst.entry(sname).or_insert((0.0, 0.0));
            *e = (e.0.max(fine.torque_quotient), e.1.max(fine.weight_quotient));

            // The authors' hard switch on the same sweep.
            let fb = c.with_singularity_fallback(paper::FALLBACK_DET);
            let g = |q: &Vector6<f64>| {
                let s = fb.step(&arm, q, &qd, &d).unwrap();
                let w = if s.fallback { 0.0 } else { 1.0 };
                (s.tau, w, w)
            };
            let coarse_fb = sweep(&q_s, j, 0.5, 20_001, &g);
            let fine_fb = sweep(&q_s, j, 0.5, 200_001, &g);
            eprintln!(
                "{tag}: fallback largest step {:.3} → {:.3} N·m, quotient {:.3e} → {:.3e}",
                coarse_fb.largest_step,
                fine_fb.largest_step,
                coarse_fb.torque_quotient,
                fine_fb.torque_quotient
            );
            assert!(fine_fb.largest_step >= 0.5, "{tag}: no jump?");
            assert!(
                fine_fb.torque_quotient >= 5.0 * coarse_fb.torque_quotient,
                "{tag}"
            );
        }
    }
    for (sname, (t, w)) in worst {
        let (tb, wb) = bound(sname);
        eprintln!("{sname}: max ‖Δτ‖/Δq {t:.4e} (bound {tb}), max |Δw|/Δq {w:.4e} (bound {wb})");
        assert!(
            t >= 0.5 * tb && w >= 0.5 * wb,
            "{sname}: the bounds should be within 2× of the measured"
        );
    }
}

/// Claim 5 with the UR5e's own limits, on the same sweeps and grids. Where
/// the torque-limit stage never acts (five of the six sweeps, checked) the
/// bounds of [`singularity_sweeps_are_smooth`] hold unchanged. On the wrist
/// sweep with `|q̇| = 0.34` the wrist-2 torque reaches its 28 N·m limit and
/// the feed-forward is scaled down: the torque stays continuous but steep,
/// because the scale `(l − a₅)/f₅` of the whole feed-forward vector is set
/// by the binding joint's own small feed-forward `f₅`. There the largest
/// single step shrinks with the grid (a jump would not), and around the
/// steepest point a local sweep at Δq = 5e−8 and 5e−9 has the same largest
/// quotient to 10 % (a Lipschitz slope, not a jump): measured
/// ≈ 3.7e4 N·m/rad for GIC-2 and GIC-2*, 2.5e3 for GIC-1.
#[test]
fn singularity_sweeps_with_ur5e_limits() {
    let arm = arm();
    let bound = |name: &str| match name {
        "wrist" => 500.0,
        "elbow" => 800.0,
        _ => 800.0,
    };
    let mut saturated_sweeps = 0;
    // The UR5e's limits, and the same with 5 N·m wrists so that the
    // torque-limit stage acts on the sweeps.
    let tight = Limits::new(
        Vector6::new(150.0, 150.0, 150.0, 5.0, 5.0, 5.0),
        *Limits::ur5e().joint_speed(),
    )
    .unwrap();
    for (limits, (sname, q_s, j, qd, d)) in [Limits::ur5e(), tight]
        .into_iter()
        .flat_map(|l| sweep_cases().into_iter().map(move |c| (l, c)))
    {
        for (name, c) in controllers() {
            let safe = SafeController::new_unchecked(c, limits, 1e-3).unwrap();
            let any_saturated = Cell::new(false);
            let f = |q: &Vector6<f64>| {
                let s = safe.evaluate(&arm, q, &qd, &d, None, None).unwrap();
                any_saturated.set(any_saturated.get() || s.saturated);
                (s.tau, s.feedforward_weight, s.singularity_weight)
            };
            let coarse = sweep(&q_s, j, 0.5, 20_001, &f);
            let fine = sweep(&q_s, j, 0.5, 200_001, &f);
            let tag = format!(
                "{sname} {name} |q̇| = {:.2}, wrist limit {}",
                qd.norm(),
                limits.torque()[3]
            );
            assert_eq!(fine.centre, (0.0, 0.0), "{tag}");
            if !any_saturated.get() {
                assert!(
                    fine.torque_quotient <= bound(sname),
                    "{tag}: {}",
                    fine.torque_quotient
                );
                assert!(
                    fine.torque_quotient <= 1.1 * coarse.torque_quotient,
                    "{tag}"
                );
                continue;
            }
            saturated_sweeps += 1;
            assert!(
                fine.largest_step <= 0.5 * coarse.largest_step,
                "{tag}: {} vs {}",
                fine.largest_step,
                coarse.largest_step
            );
            // Locate the steepest fine-grid step, then sweep ±1e−4 around it.
            let dq = 1.0 / 200_000.0;
            let (mut at, mut steepest) = (0.0, 0.0);
            let mut prev = f(&with(&q_s, j, q_s[j] - 0.5)).0;
            for i in 1..200_001 {
                let x = (i as f64 - 100_000.0) * dq;
                let t = f(&with(&q_s, j, q_s[j] + x)).0;
                if (t - prev).norm() > steepest {
                    (at, steepest) = (x, (t - prev).norm());
                }
                prev = t;
            }
            let centre = with(&q_s, j, q_s[j] + at);
            let local = sweep(&centre, j, 1e-4, 4_001, &f);
            let finer = sweep(&centre, j, 1e-4, 40_001, &f);
            eprintln!(
                "{tag}: saturated; largest step {:.3} → {:.3} N·m, local quotient {:.4e} → {:.4e} N·m/rad near Δq₅ = {at:.5}",
                coarse.largest_step, fine.largest_step, local.torque_quotient, finer.torque_quotient
            );
            assert!(
                finer.torque_quotient <= 1.1 * local.torque_quotient,
                "{tag}: jump near {at}"
            );
            assert!(finer.torque_quotient <= 1e5, "{tag}");
        }
    }
    assert!(
        saturated_sweeps >= 1,
        "the torque-limit stage was not exercised"
    );
}

/// The torque-limit stage is continuous where a first version jumped: the
/// passive torque (gravity + elastic + full damping) crosses a joint's limit
/// while the feed-forward pulls that joint back inside. That version
/// dropped the whole feed-forward just outside (5 such jumps of 1.4–5.4 N·m
/// in 90 000 saturated states of a random scan, each still there at
/// Δq = 5e−9), and a lexicographic rule (largest damping, then the largest
/// feed-forward that fits) moves the jump to where the binding joint's
/// feed-forward changes sign. Damping and feed-forward are now scaled
/// together. This state: GIC-2, UR5e limits, 1 kHz, moving target; moving
/// `q₂` by 5e−9 rad used to change τ₁ by 5.4 N·m.
#[test]
fn torque_limit_stage_is_continuous() {
    let arm = arm();
    let [_, (_, c), _] = controllers();
    let safe = SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).unwrap();
    let q = Vector6::new(
        0.8680807647738924,
        -2.562369076110498,
        -2.403840143812404,
        -2.3455556078828197,
        2.1716744168179725,
        0.3254871829217454,
    );
    let qd = Vector6::new(
        -1.009763499556668,
        0.0021977449308693275,
        0.3745976134656559,
        -1.0124849356334433,
        -0.35362656626319033,
        -0.7779457273120618,
    );
    let off = Vector6::new(
        -0.001591138289076288,
        -0.14970070166281954,
        0.27916051835236094,
        -0.02070644880943264,
        0.09854860735237804,
        -0.061592001951366555,
    );
    let d = Desired {
        pose: arm.forward_kinematics(&q) * se3::exp(&off),
        velocity: Vector6::new(
            0.3373181542426318,
            0.4644163182982831,
            -0.2683720887437727,
            0.3133266243346866,
            0.19149065486411665,
            -0.48245686302073176,
        ),
        acceleration: Vector6::new(
            0.20875134765604864,
            0.40449510471236927,
            0.4033056211428402,
            -0.07084596577333246,
            -0.37230805962259805,
            -0.11000653655544268,
        ),
        wrench: Default::default(),
    };
    let inside = with(&q, 1, -2.5622425261104977);
    let outside = with(&inside, 1, inside[1] - 5e-9);
    let a = safe.evaluate(&arm, &inside, &qd, &d, None, None).unwrap();
    let b = safe.evaluate(&arm, &outside, &qd, &d, None, None).unwrap();
    let jump = (a.tau - b.tau).norm();
    assert!(
        jump <= 1e-3,
        "Δq₂ = 5e−9 moved τ by {jump} N·m (feed-forward weight {} → {})",
        a.feedforward_weight,
        b.feedforward_weight
    );
}

// ------------------------------------------------- 6: saturated elastic wrench

proptest! {
    #![proptest_config(crate::common::config(400))]

    /// Claim 6, bound: for GIC-1 the force and the moment of the passive
    /// fallback's wrench (`passive_force`) are each `≤ 0.75·min(limit)`
    /// (default) or `≤ F` (`with_elastic_bound(F)`); `elastic_scale = 1`
    /// below the saturation energy, and whenever it is 1 the wrench is the
    /// nominal `f_G`.
    #[test]
    fn elastic_wrench_is_bounded(
        which in 0..1usize,
        limits in prop_oneof![Just(Limits::ur5e()), random_limits()],
        bound in proptest::option::of(log_uniform(3.0).prop_map(|x| x.abs() + 0.01)),
        q in joints_anywhere(),
        qd in vec6(-2.0..2.0f64),
        spec in target_specs(),
        scale in prop_oneof![Just(1e-3), Just(0.1), Just(1.0), Just(3.0)],
    ) {
        let arm = arm();
        let c = controllers()[which].1;
        let mut safe = SafeController::new_unchecked(c, limits, 1e-3).unwrap();
        let f_max = match bound {
            Some(f) => {
                safe = safe.with_elastic_bound(f).unwrap();
                f
            }
            None => DEFAULT_ELASTIC_SHARE * limits.torque().min(),
        };
        let mut spec = spec;
        spec.offset *= scale;
        if let Rot::Random(psi) = &mut spec.rot {
            *psi *= scale.min(1.0);
        }
        let d = Desired::at_rest(build_target(&arm, &q, &spec));
        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
        let f_pas = safe.passive_force(&arm.forward_kinematics(&q), &d.pose);
        // Force and moment each within the bound (the potential is saturated
        // part by part).
        let (force, moment) = (f_pas.fixed_rows::<3>(0).norm(), f_pas.fixed_rows::<3>(3).norm());
        prop_assert!(within!("control_safety::elastic_wrench_is_bounded:1384", force, f_max * (1.0 + 1e-12), false), "‖f‖ {force} > {f_max}");
        prop_assert!(within!("control_safety::elastic_wrench_is_bounded:1385", moment, f_max * (1.0 + 1e-12), false), "‖m‖ {moment} > {f_max}");
        let p = c.potential_energy(&arm.forward_kinematics(&q), &d.pose);
        if p <= safe.saturation_energy() {
            prop_assert_eq!(s.elastic_scale, 1.0);
            let f = c.elastic_force(&arm.forward_kinematics(&q), &d.pose);
            prop_assert!(within!("control_safety::elastic_wrench_is_bounded:1390", (f_pas - f).norm(), 1e-12 * f.norm() + 1e-300, false));
            let phi = safe.potential_energy(&arm.forward_kinematics(&q), &d.pose);
            prop_assert!(within!("control_safety::elastic_wrench_is_bounded:1392", (phi - p).abs(), 1e-12 * p, false));
        }
        // The scale is that of the most saturated part: in (0, 1], and 1
        // exactly when the wrench is the nominal one.
        prop_assert!(s.elastic_scale > 0.0 && s.elastic_scale <= 1.0);
        if s.elastic_scale == 1.0 {
            let f = c.elastic_force(&arm.forward_kinematics(&q), &d.pose);
            prop_assert_eq!(f_pas, f);
        }
    }

    /// Claim 6, gradient: for GIC-1 and GIC-2* (and a random stiffness
    /// scale), central differences of `potential_energy(g·exp(tê), g_d)`
    /// at `t = 0` (step 1e−6) equal `f_g·e` to 1e−7 of `‖f_g‖‖e‖`, for a
    /// target inside the radius and one outside.
    #[test]
    fn elastic_wrench_is_the_gradient(
        exact in any::<bool>(),
        q in vec6(-3.0..3.0f64),
        near in vec6(-0.02..0.02f64),
        far_p in proptest::array::uniform3(-1.5..1.5f64),
        far_r in proptest::array::uniform3(-1.7..1.7f64),
        e in vec6(-1.0..1.0f64),
        stiffness in prop_oneof![Just(1.0), 0.1..1.0f64],
        bound in proptest::option::of(1.0..50.0f64),
    ) {
        let arm = arm();
        let c = controllers()[if exact { 2 } else { 0 }].1;
        let mut safe = SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).unwrap()
            .with_stiffness_scale(stiffness).unwrap();
        if let Some(f) = bound {
            safe = safe.with_elastic_bound(f).unwrap();
        }
        let g = arm.forward_kinematics(&q);
        let far = Vector6::new(far_p[0], far_p[1], far_p[2], far_r[0], far_r[1], far_r[2]);
        for (inside, xi) in [(true, near), (false, far)] {
            let g_d = g * se3::exp(&xi);
            let s = safe.evaluate(&arm, &q, &Vector6::zeros(), &Desired::at_rest(g_d), None, None).unwrap();
            let p = c.potential_energy(&g, &g_d);
            if inside {
                prop_assume!(p <= safe.saturation_energy());
                prop_assert_eq!(s.elastic_scale, 1.0);
            } else {
                // Outside: some part beyond its own saturation energy.
                prop_assume!(s.elastic_scale < 0.9);
            }
            let t = 1e-6;
            let plus = safe.potential_energy(&(g * se3::exp(&(e * t))), &g_d);
            let minus = safe.potential_energy(&(g * se3::exp(&(e * -t))), &g_d);
            let fd = (plus - minus) / (2.0 * t);
            let f_pas = safe.passive_force(&g, &g_d);
            let an = f_pas.dot(&e);
            let scale = f_pas.norm() * e.norm();
            prop_assert!(within!("control_safety::elastic_wrench_is_the_gradient:1445", (fd - an).abs(), 1e-7 * scale + 1e-12, false),
                "inside {inside}: fd {fd:e} vs f·e {an:e} (‖f‖‖e‖ {scale:e})"
            );
            // The main path's potential is the wrapped law's cP.
            prop_assert!(within!("control_safety::elastic_wrench_is_the_gradient:1450", (s.potential - c.potential_energy(&g, &g_d) * stiffness).abs(), 1e-12 * s.potential.max(1.0), false));
        }
    }
}

// -------------------------------------------------------- 7: sampled bound

/// Claim 7 at the paper's `q₀` on the UR5e with armature, at rest:
/// `h* = sampled_stability_limit = 2.0736 ms`; at 2 ms the full `K_d` would
/// give `h·λ_max = 2·2/2.0736 = 1.929`, so `damping_scale` must be about
/// `1/1.929 = 0.5184`: measured 0.50989 (the bound `u` over-estimates
/// `λ_max` by 1.7 %), asserted in `[0.98, 1]·0.5184`. At 1 ms `h·u = 0.9806
/// < 1` and `damping_scale = 1`.
#[test]
fn damping_scale_at_the_paper_start() {
    let arm = arm();
    let q = paper::q0();
    let kd = paper::gains().kd;
    let h_star = sampled_stability_limit(&arm, &q, &kd).unwrap();
    assert!((h_star - 2.0736e-3).abs() < 1e-7, "h* = {h_star:e}");
    let d = Desired::at_rest(arm.forward_kinematics(&q));
    for (name, c) in controllers() {
        let s2 = SafeController::new_unchecked(c, Limits::ur5e(), 2e-3)
            .unwrap()
            .evaluate(&arm, &q, &Vector6::zeros(), &d, None, None)
            .unwrap();
        let predicted = 1.0 / (2.0 * 2e-3 / h_star);
        eprintln!(
            "{name}: damping_scale {} predicted {predicted}",
            s2.damping_scale
        );
        assert!(s2.damping_scale <= predicted * (1.0 + 1e-12));
        assert!(s2.damping_scale >= 0.98 * predicted);
        assert!((s2.sampled_rate - DEFAULT_SAMPLING_MARGIN).abs() < 1e-12);
        let s1 = SafeController::new_unchecked(c, Limits::ur5e(), 1e-3)
            .unwrap()
            .evaluate(&arm, &q, &Vector6::zeros(), &d, None, None)
            .unwrap();
        assert_eq!(s1.damping_scale, 1.0);
        assert!(s1.sampled_rate < 0.99 && s1.sampled_rate > 1e-3 * 2.0 / h_star);
    }
}

/// Whether the plain GIC-2 holding `FK(q₀)` (regulation, nudged by
/// `q̇₀ = 1e−4` rad/s on every joint) diverges under a zero-order hold of
/// period `h` within 2000 periods: a joint speed past 1 rad/s, or the
/// simulator failing on the blow-up. As `src/report/sensitivity.rs`
/// (`diverges`), run in chunks of 10 periods so a blow-up stops the run.
fn diverges(arm: &SerialArm<6>, h: f64) -> bool {
    let [_, (_, controller), _] = controllers();
    let q0 = paper::q0();
    let hold = ConstantPose::new(arm.forward_kinematics(&q0));
    let config = SimConfig {
        duration: 10.0 * h,
        integrator: Integrator::DormandPrince {
            rtol: 1e-10,
            atol: 1e-12,
        },
        timing: ControlTiming::ZeroOrderHold { period: h },
        sample_period: h,
    };
    let (mut q, mut qd) = (q0, Vector6::repeat(1e-4));
    for _ in 0..200 {
        let Ok(rec) = simulate_arm(arm, &controller, &hold, &q, &qd, &config) else {
            return true;
        };
        if rec
            .samples
            .iter()
            .any(|s| !s.qd.iter().all(|v| v.is_finite() && v.abs() <= 1.0))
        {
            return true;
        }
        let last = rec.samples.last().unwrap();
        (q, qd) = (last.q, last.qd);
    }
    false
}

/// Claim 7, against simulation: the ZOH loop is stable at 0.97·h* and
/// diverges at 1.03·h*, and a bisection (7 halvings in log h over
/// [0.8, 1.25]·h*, to 0.5 %) puts the measured limit within 3 % of h*
/// (measured: within 1 % on both models; h* = 2.0736 ms with armature,
/// 1.3520 ms for seo2024).
#[test]
fn sampled_stability_limit_matches_simulation() {
    for (name, arm) in [
        ("ur5e+armature", arm()),
        ("seo2024", SerialArm::ur5e_seo2024()),
    ] {
        let h_star = sampled_stability_limit(&arm, &paper::q0(), &paper::gains().kd).unwrap();
        assert!(!diverges(&arm, 0.97 * h_star), "{name}: diverges below h*");
        assert!(diverges(&arm, 1.03 * h_star), "{name}: stable above h*");
        let (mut lo, mut hi) = (0.8 * h_star, 1.25 * h_star);
        assert!(!diverges(&arm, lo) && diverges(&arm, hi));
        for _ in 0..7 {
            let mid = (lo * hi).sqrt();
            if diverges(&arm, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let measured = (lo * hi).sqrt();
        eprintln!(
            "{name}: h* = {h_star:e}, measured {measured:e} (ratio {:.4})",
            measured / h_star
        );
        assert!((measured / h_star - 1.0).abs() < 0.03, "{name}");
    }
}

// ---------------------------------------------------------- 8: speed guard

/// Claim 8, one joint at a time: with the other joints at rest, joint `i`'s
/// guard torque is exactly 0 up to 0.8·limit, opposes `q̇ᵢ` beyond, and its
/// magnitude is nondecreasing in `|q̇ᵢ|` (torque limits raised to 1e6 N·m so
/// the torque limit never scales the damping down; with `Limits::ur5e()` the
/// same holds while the step is not `saturated`); the same for ±`q̇ᵢ`.
#[test]
fn speed_guard_ramps_in_monotonically() {
    let arm = arm();
    let [(_, c), _, _] = controllers();
    let q = paper::q0();
    let d = Desired::at_rest(arm.forward_kinematics(&q));
    let big = Limits::new(Vector6::repeat(1e6), *Limits::ur5e().joint_speed()).unwrap();
    for (limits, strict) in [(big, true), (Limits::ur5e(), false)] {
        for period in [1e-3, 2e-3] {
            let safe = SafeController::new_unchecked(c, limits, period).unwrap();
            for i in 0..6 {
                let l = limits.joint_speed()[i];
                for sgn in [1.0, -1.0] {
                    let mut prev = 0.0;
                    for k in 0..=3000 {
                        let speed = 2.0 * l * k as f64 / 3000.0;
                        let qd = with(&Vector6::zeros(), i, sgn * speed);
                        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
                        let b = s.guard_torque[i].abs();
                        assert!(s.guard_torque[i] * qd[i] <= 0.0, "joint {i} at {speed}");
                        for jj in (0..6).filter(|&jj| jj != i) {
                            assert_eq!(s.guard_torque[jj], 0.0);
                        }
                        if speed <= SPEED_GUARD_ONSET * l {
                            assert_eq!(b, 0.0, "joint {i} at {speed}");
                        }
                        if strict || !s.saturated {
                            if speed > SPEED_GUARD_ONSET * l {
                                assert!(b > 0.0, "joint {i} at {speed}: {b}");
                            }
                            assert!(b >= prev, "joint {i} at {speed}: {b} < {prev}");
                            prev = b;
                        }
                        assert!(s.dissipation >= 0.0);
                    }
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// Claim 8 on random states: no guard while every `|q̇ᵢ| ≤ 0.8·limitᵢ`,
    /// guard on exactly the joints beyond (when the damping is not scaled
    /// down by a torque limit), its magnitude nondecreasing in each `|q̇ᵢ|`
    /// with the others fixed (torque limits 1e6), and passive: `dissipation =
    /// damping_scale·e_VᵀK_d e_V − Σ τ_guard,ᵢq̇ᵢ ≥ −Σ τ_guard,ᵢq̇ᵢ ≥ 0`.
    #[test]
    fn speed_guard_is_passive_and_monotone(
        which in 0..3usize,
        speeds in vec6(0.3..10.0f64),
        q in joints_anywhere(),
        frac in vec6(-2.0..2.0f64),
        i in 0..6usize,
        extra in 0.0..1.0f64,
        spec in target_specs(),
        v in vec6(-0.5..0.5f64),
        period in prop_oneof![Just(1e-3), Just(2e-3)],
    ) {
        let arm = arm();
        let c = controllers()[which].1;
        let limits = Limits::new(Vector6::repeat(1e6), speeds).unwrap();
        let safe = SafeController::new_unchecked(c, limits, period).unwrap();
        let mut spec = spec;
        spec.far = false;
        let d = Desired { pose: build_target(&arm, &q, &spec), velocity: v, acceleration: Vector6::zeros(), wrench: Default::default() };
        let qd = frac.component_mul(&speeds);
        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
        for k in 0..6 {
            if qd[k].abs() <= SPEED_GUARD_ONSET * speeds[k] {
                prop_assert_eq!(s.guard_torque[k], 0.0);
            } else if !s.saturated {
                prop_assert!(within!("control_safety::speed_guard_is_passive_and_monotone:1643", s.guard_torque[k] * qd[k], 0.0, true));
            }
        }
        let guard_power: f64 = (0..6).map(|k| -s.guard_torque[k] * qd[k]).sum();
        prop_assert!(guard_power >= 0.0);
        prop_assert!(s.dissipation >= 0.0);
        // In regulation (ė = q̇) the storage falls at the damping's and the
        // guard's power, when nothing clips.
        let r = safe.evaluate(&arm, &q, &qd, &Desired::at_rest(d.pose), None, None).unwrap();
        if !r.saturated {
            let guard_power: f64 = (0..6).map(|k| -r.guard_torque[k] * qd[k]).sum();
            let kd_power = r.damping_scale * r.e_v.dot(&(c.kd() * r.e_v));
            // GIC-2's published wrench is not the gradient of its potential:
            // its storage carries the defect (𝓑ᵀK_ξξ − K_ξξ)·e_V.
            let defect = match c.potential() {
                Potential::LieAlgebra { k_xi } => {
                    let g = arm.forward_kinematics(&q);
                    (gic::control::f_g2_exact(&g, &d.pose, k_xi) - gic::control::f_g2(&g, &d.pose, k_xi)).dot(&r.e_v)
                }
                _ => 0.0,
            };
            let scale = kd_power + guard_power + defect.abs() + r.tau.amax() * qd.amax();
            prop_assert!(within!("control_safety::speed_guard_is_passive_and_monotone:1665", (r.storage_rate + kd_power + guard_power - defect).abs(), 1e-10 * scale.max(1e-300), false),
                "V̇ {} vs −({kd_power} + {guard_power}) + {defect}", r.storage_rate
            );
        }
        // Faster on joint i, others fixed: its damping does not decrease.
        if !s.saturated {
            let faster = with(&qd, i, qd[i].signum() * (qd[i].abs() + extra * speeds[i]));
            let t = safe.evaluate(&arm, &q, &faster, &d, None, None).unwrap();
            if !t.saturated {
                prop_assert!(
                    t.guard_torque[i].abs() >= s.guard_torque[i].abs(),
                    "joint {i}: {} → {}", s.guard_torque[i], t.guard_torque[i]
                );
            }
        }
    }
}

// ------------------------------------------------------------ 9: validation

fn bad_values() -> [f64; 6] {
    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, -1.0]
}

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn expect_bad(
    r: Result<impl core::fmt::Debug, ControlError>,
    what: LimitField,
    joint: Option<usize>,
    value: f64,
) -> String {
    match r {
        Err(
            e @ ControlError::BadLimit {
                what: w,
                joint: j,
                value: v,
            },
        ) => {
            assert_eq!(w, what);
            assert_eq!(j, joint);
            assert!(same(v, value), "value {v} vs {value}");
            e.to_string()
        }
        other => panic!("expected BadLimit {what:?} {joint:?} {value}, got {other:?}"),
    }
}

/// Claim 9: every limit entry and setting is checked, the error names the
/// setting (and joint), and its `Display` says which.
#[test]
fn limits_and_settings_are_validated() {
    let ok = Vector6::repeat(10.0);
    for j in 0..6 {
        for bad in bad_values() {
            let v = with(&ok, j, bad);
            let msg = expect_bad(Limits::new(v, ok), LimitField::Torque, Some(j), bad);
            assert!(
                msg.contains("torque limit") && msg.contains(&format!("joint index {j}")),
                "{msg}"
            );
            let msg = expect_bad(Limits::new(ok, v), LimitField::JointSpeed, Some(j), bad);
            assert!(
                msg.contains("joint-speed limit") && msg.contains(&format!("joint index {j}")),
                "{msg}"
            );
            let msg = expect_bad(
                Limits::ur5e().with_torque_rate(v),
                LimitField::TorqueRate,
                Some(j),
                bad,
            );
            assert!(
                msg.contains("torque-rate limit") && msg.contains(&format!("joint index {j}")),
                "{msg}"
            );
        }
    }
    // The first bad entry is named.
    let two_bad = Vector6::new(1.0, -1.0, f64::NAN, 1.0, 1.0, 1.0);
    expect_bad(Limits::new(two_bad, ok), LimitField::Torque, Some(1), -1.0);
    assert!(Limits::new(Vector6::repeat(1e-300), Vector6::repeat(1e300)).is_ok());
    assert!(Limits::ur5e()
        .with_torque_rate(Vector6::repeat(1000.0))
        .is_ok());

    let [(_, c), _, _] = controllers();
    let make = || SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).unwrap();
    for bad in bad_values() {
        let msg = expect_bad(
            SafeController::new_unchecked(c, Limits::ur5e(), bad),
            LimitField::Period,
            None,
            bad,
        );
        assert!(msg.contains("control period"), "{msg}");
    }
    assert!(SafeController::new_unchecked(c, Limits::ur5e(), 1e-6).is_ok());

    for bad in [f64::NAN, 0.0, -0.0, -1.0, f64::NEG_INFINITY] {
        let msg = expect_bad(
            make().with_elastic_bound(bad),
            LimitField::Saturation,
            None,
            bad,
        );
        assert!(msg.contains("elastic wrench bound"), "{msg}");
    }
    // +∞ turns the saturation off.
    assert_eq!(
        make()
            .with_elastic_bound(f64::INFINITY)
            .unwrap()
            .saturation_energy(),
        f64::INFINITY
    );
    assert!(make().with_elastic_bound(1e-9).is_ok());

    for bad in [f64::NAN, 0.0, -0.5, 1.0 + 1e-15, 2.0, f64::INFINITY] {
        let msg = expect_bad(
            make().with_stiffness_scale(bad),
            LimitField::StiffnessScale,
            None,
            bad,
        );
        assert!(msg.contains("stiffness scale"), "{msg}");
    }
    assert_eq!(
        make().with_stiffness_scale(1.0).unwrap().stiffness_scale(),
        1.0
    );
    assert!(make().with_stiffness_scale(1e-9).is_ok());

    for bad in [f64::NAN, 0.0, -1.0, 2.0, 2.5, f64::INFINITY] {
        let msg = expect_bad(
            make().with_sampling_margin(bad),
            LimitField::SamplingMargin,
            None,
            bad,
        );
        assert!(msg.contains("sampled-loop margin"), "{msg}");
    }
    assert!(
        make().with_sampling_margin(1.999).is_ok() && make().with_sampling_margin(1e-6).is_ok()
    );

    for (off, on, reported) in [
        (0.0, 1e-3, 0.0),
        (-1e-4, 1e-3, -1e-4),
        (f64::NAN, 1e-3, f64::NAN),
        (1e-3, 1e-3, 1e-3),
        (2e-3, 1e-3, 1e-3),
        (1e-4, 1.5, 1.5),
        (1e-4, f64::NAN, f64::NAN),
    ] {
        let msg = expect_bad(
            make().with_blend(off, on),
            LimitField::Blend,
            None,
            reported,
        );
        assert!(msg.contains("feed-forward blend"), "{msg}");
    }
    assert!(make().with_blend(1e-4, 1.0).is_ok());
    assert!(make()
        .with_blend(DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON)
        .is_ok());
}

/// The first command respects the torque-rate limit, from the stated
/// initial torque: the Panda (URDF limits, 1000 N·m/s, 1 kHz) half a turn
/// from its target, where the unlimited first command is far from `G(q)`:
/// with `InitialTorque::Gravity` (the default: a robot holding itself) the
/// first torque is within 1 N·m of `G(q)`, with `Zero` within 1 N·m of 0,
/// with `Given(τ₀)` of `τ₀`; each later step within 1 N·m of the one
/// before; `reset` starts afresh from the initial torque.
#[test]
fn first_command_respects_the_rate_limit() {
    use gic::control::InitialTorque;
    use gic::nalgebra::SVector;
    let panda = SerialArm::<7>::from_urdf(
        include_str!("data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap()
    .with_armature(&SVector::repeat(0.1));
    let limits = Limits::from_arm(&panda)
        .unwrap()
        .with_torque_rate(SVector::repeat(1000.0))
        .unwrap();
    let q = SVector::<f64, 7>::from([0.0, -0.785, 0.0, -2.356, -0.5, 1.571, 0.785]);
    let qd = SVector::<f64, 7>::zeros();
    let target = Desired::at_rest(
        panda.forward_kinematics(&q) * se3::exp(&Vector6::new(0.1, 0.2, -0.1, 0.0, 0.0, 3.0)),
    );
    let g = panda.gravity(&q);
    let given = SVector::<f64, 7>::from([1.0, -30.0, 2.0, 20.0, 0.5, 1.0, -0.5]);
    for (name, c) in controllers() {
        let free = SafeController::new(c, Limits::from_arm(&panda).unwrap(), 1e-3, &panda)
            .unwrap()
            .evaluate(&panda, &q, &qd, &target, None, None)
            .unwrap();
        assert!(
            (free.tau - g).amax() > 5.0,
            "{name}: the unlimited command is near G"
        );
        for (initial, start) in [
            (InitialTorque::Gravity, g),
            (InitialTorque::Zero, SVector::zeros()),
            (InitialTorque::Given(given), given),
        ] {
            let mut safe = SafeController::new(c, limits, 1e-3, &panda)
                .unwrap()
                .with_initial_torque(initial);
            let mut previous = start;
            for k in 0..5 {
                let s = safe.step(&panda, &q, &qd, &target).unwrap();
                let jump = (s.tau - previous).amax();
                assert!(
                    jump <= 1.0 + 1e-12,
                    "{name} {initial:?} step {k}: {jump} N·m"
                );
                assert!(s.rate_limited, "{name} {initial:?} step {k}");
                previous = s.tau;
            }
            safe.reset();
            let s = safe.step(&panda, &q, &qd, &target).unwrap();
            assert!(
                (s.tau - start).amax() <= 1.0 + 1e-12,
                "{name} {initial:?} after reset"
            );
        }
    }
}

/// A case CI's `total_on_finite_input` found (stop 28): a joint speed of
/// 1e300 rad/s overflows `V̇` to −∞, and the spill below the tank's top band
/// was `∞ · 0 = NaN`, so the reported `dissipation` was NaN and the stepper's
/// second step no longer equalled its own evaluation. Below the band the
/// spill is 0, whatever flows in.
#[test]
fn dissipation_is_a_number_when_the_storage_rate_overflows() {
    let arm = arm();
    let q = Vector6::new(
        -4.612268816869861,
        0.0,
        4.649026004273285,
        4.495914874572202,
        -3.5227525451033177,
        -4.088394216586171,
    );
    let qd = Vector6::new(1e300, 0.0, 0.0, 0.0, 0.0, 0.0);
    let spec = TargetSpec {
        rot: Rot::NearlyHalf(Vector3::new(
            0.8595157419086477,
            -0.14635110387842087,
            0.4897081210321048,
        )),
        far: false,
        offset: Vector3::zeros(),
    };
    let v = Vector6::new(
        0.0,
        0.0,
        -0.150970663571952,
        -0.7917386834824861,
        -0.9801681483581602,
        -0.9975454131091419,
    );
    let d = Desired {
        pose: build_target(&arm, &q, &spec),
        velocity: v,
        acceleration: Vector6::zeros(),
        wrench: Default::default(),
    };
    let mut overflowed = 0;
    for which in 0..3 {
        for period in [1e-3, 2e-3] {
            let layer = Layer {
                which,
                period,
                limits: Limits::ur5e(),
                rate: None,
                margin: None,
                elastic_bound: None,
                stiffness_scale: None,
            };
            let (_, safe, _, _) = layer.build();
            let mut stepper = safe;
            let first = stepper.step(&arm, &q, &qd, &d).unwrap();
            let second = stepper.step(&arm, &q, &qd, &d).unwrap();
            for s in [&first, &second] {
                assert!(
                    s.dissipation >= 0.0,
                    "{which} {period}: dissipation {}",
                    s.dissipation
                );
                assert!(!s.tank_rate.is_nan(), "{which} {period}: tank rate NaN");
            }
            if second.storage_rate == f64::NEG_INFINITY {
                overflowed += 1;
            }
            let applied = Desired {
                pose: second.target,
                ..d
            };
            let mut expected = safe
                .evaluate(
                    &arm,
                    &q,
                    &qd,
                    &applied,
                    Some(&first.tau),
                    Some(second.tank_content),
                )
                .unwrap();
            expected.requested_target = d.pose;
            expected.change_energy = second.change_energy;
            expected.change_spill = second.change_spill;
            expected.change_pending = second.change_pending;
            assert_eq!(second, expected, "{which} {period}");
        }
    }
    // The case does reach the overflow it is about.
    assert!(overflowed >= 2, "{overflowed}");
}
