//! `GicSafe`: the safety layer (`gic::control::SafeController`, 6 or 7
//! joints) built through its checked constructor, holding its own copy of
//! the arm model; `GicSafeStep`, what one step commanded.

use gic::control::{Desired, InitialTorque, RobotGravity, SafeController, SafeStep};
use gic::nalgebra::SVector;

use crate::arm::{row_major, ArmN, GicArm};
use crate::dof::{by_dof, dispatch, pair};
use crate::law::{desired, GicLaw, GicTarget};
use crate::limits::{GicLimits, LimitsN};
use crate::ptr::{self, same_dof, vector};
use crate::status::{guard, Failure, GicError, GicStatus, GIC_MAX_JOINTS};

by_dof!(
    /// A `SafeController` of a supported joint count.
    SafeN,
    SafeController
);

/// A governor or a torque limit cut a joint's torque, the tank blended
/// toward the passive law, or the rate limit acted (`SafeStep::saturated`).
pub const GIC_STEP_SATURATED: u32 = 1;
/// The governor or the torque limits cut a joint's torque.
pub const GIC_STEP_GOVERNED: u32 = 2;
/// A joint was clamped outside the energy argument (gravity alone beyond a
/// limit, or an overflowed elastic wrench dropped).
pub const GIC_STEP_CLAMPED: u32 = 4;
/// The torque-rate limit acted.
pub const GIC_STEP_RATE_LIMITED: u32 = 8;
/// The tank blended the torque toward the passive law (`tank_weight < 1`).
pub const GIC_STEP_TANK_BLENDED: u32 = 16;
/// No limit, blend, guard, barrier or damping adjustment acted: `tau` is
/// the plain law's torque bit for bit (6 joints).
pub const GIC_STEP_NOMINAL: u32 = 32;
/// The joint-range barrier acted (`barrier_torque ≠ 0`).
pub const GIC_STEP_BARRIER: u32 = 64;
/// The joint-speed guard acted (`guard_torque ≠ 0`).
pub const GIC_STEP_SPEED_GUARD: u32 = 128;
/// The feed-forward faded near a singularity (`singularity_weight < 1`).
pub const GIC_STEP_SINGULARITY_BLENDED: u32 = 256;
/// The impact brake acted (`SafeController::with_impact_energy`).
pub const GIC_STEP_IMPACT_BRAKE: u32 = 512;
/// The applied target or gains still differ from the requested ones
/// (`gic_safe_set_law`, a target jump): the tank pays the change as it refills.
pub const GIC_STEP_CHANGE_PENDING: u32 = 1024;

/// The robot adds the gravity of its own links only (MuJoCo's `gravcomp`, a
/// robot not told of the payload): `command` is `τ − G_arm(q)`.
pub const GIC_ROBOT_GRAVITY_ARM: u32 = 0;
/// The robot adds the gravity of its links and of the payload it was told
/// of (UR `direct_torque` with the payload set on the pendant, libfranka
/// after `setLoad`): `command` is `τ − G(q)`. The default.
pub const GIC_ROBOT_GRAVITY_ARM_AND_PAYLOAD: u32 = 1;
/// The robot adds nothing: `command` is `τ`.
pub const GIC_ROBOT_GRAVITY_NONE: u32 = 2;

/// The initial torque is `G(q)` at the first step: a robot holding itself
/// (UR `direct_torque`, libfranka; the default).
pub const GIC_INITIAL_TORQUE_GRAVITY: u32 = 0;
/// The initial torque is zero (an interface applying the command as sent).
pub const GIC_INITIAL_TORQUE_ZERO: u32 = 1;
/// The initial torque is the given full command (N·m).
pub const GIC_INITIAL_TORQUE_GIVEN: u32 = 2;

/// What one safe step commanded (`gic::control::SafeStep`). Per-joint
/// arrays hold `n` entries, then zeros up to `GIC_MAX_JOINTS`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GicSafeStep {
    /// The joint count.
    pub n: usize,
    /// The full joint torque `τ` (N·m), `|τᵢ| ≤ limitᵢ`: for a robot that
    /// applies what it is sent.
    pub tau: [f64; GIC_MAX_JOINTS],
    /// The command to send (N·m): `τ` less the gravity the robot adds
    /// itself (`gic_safe_set_robot_gravity`; by default `τ − G(q)`, for UR
    /// `direct_torque` and libfranka's torque interface). A torque-rate
    /// limit bounds the change of this command.
    pub command: [f64; GIC_MAX_JOINTS],
    /// The model's gravity torque `G(q)` (N·m).
    pub gravity: [f64; GIC_MAX_JOINTS],
    /// `GIC_STEP_*` bits.
    pub flags: u32,
    /// The tank's level `T` (J, ≥ 0): what the layer may still add beyond
    /// the passive law.
    pub tank: f64,
    /// The tank's content `F` (J).
    pub tank_content: f64,
    /// The weight of the main torque against the passive law, in [0, 1].
    pub tank_weight: f64,
    /// Weight of the feed-forward (1 nominal, 0 the passive law).
    pub feedforward_weight: f64,
    /// Scale of `K_d` from the sampled-loop bound (1: the full `K_d`).
    pub damping_scale: f64,
    /// The dimensionless conditioning of `J_b` (0 at a singularity).
    pub conditioning: f64,
    /// The plain law's storage `V` (J).
    pub storage: f64,
    /// The potential `cP` of the law (J).
    pub potential: f64,
    /// Power the tank spills at its top (W, ≥ 0).
    pub dissipation: f64,
    /// `period · u` of the applied damping (below the margin; stable below 2).
    pub sampled_rate: f64,
    /// The speed guard's joint torque (N·m).
    pub guard_torque: [f64; GIC_MAX_JOINTS],
    /// The joint-range barrier's joint torque (N·m).
    pub barrier_torque: [f64; GIC_MAX_JOINTS],
    /// Velocity error `e_V = V − V*_d` (body frame; m/s, rad/s).
    pub e_v: [f64; 6],
    /// The applied elastic wrench (body frame; N, N·m).
    pub f_g: [f64; 6],
    /// The position error `‖p − p_d‖` (m) to the applied target.
    pub position_error: f64,
    /// The rotation error `θ ∈ [0, π]` (rad) to the applied target.
    pub rotation_error: f64,
    /// The target applied at this step, a row-major 4×4 pose (m): the
    /// requested one unless a change is still being paid (`GIC_STEP_CHANGE_PENDING`).
    pub target: [f64; 16],
    /// The applied stiffness `κ` (N/m, the stiffest direction of the law).
    pub stiffness: f64,
    /// `κ` of the law last set (`gic_safe_set_law`) (N/m).
    pub requested_stiffness: f64,
    /// The energy (J) a change of target or gains put into the storage at
    /// this step, paid from the tank (negative: released into it).
    pub change_energy: f64,
    /// The gravity torque of the arm's links alone, `G_arm(q)` (N·m).
    pub arm_gravity: [f64; GIC_MAX_JOINTS],
}

fn padded<const N: usize>(v: &SVector<f64, N>) -> [f64; GIC_MAX_JOINTS] {
    let mut out = [0.0; GIC_MAX_JOINTS];
    out[..N].copy_from_slice(v.as_slice());
    out
}

fn six(v: &gic::nalgebra::Vector6<f64>) -> [f64; 6] {
    let mut out = [0.0; 6];
    out.copy_from_slice(v.as_slice());
    out
}

/// The C face of a `SafeStep` (inlined: built in the caller's buffer).
#[inline(always)]
pub(crate) fn step_out<const N: usize>(s: &SafeStep<N>, robot: RobotGravity) -> GicSafeStep {
    let mut flags = 0;
    for (on, bit) in [
        (s.saturated, GIC_STEP_SATURATED),
        (s.governed, GIC_STEP_GOVERNED),
        (s.clamped, GIC_STEP_CLAMPED),
        (s.rate_limited, GIC_STEP_RATE_LIMITED),
        (s.tank_weight < 1.0, GIC_STEP_TANK_BLENDED),
        (s.is_nominal(), GIC_STEP_NOMINAL),
        (s.barrier_acted, GIC_STEP_BARRIER),
        (s.guard_acted, GIC_STEP_SPEED_GUARD),
        (s.singularity_blended, GIC_STEP_SINGULARITY_BLENDED),
        (
            s.brake_torque != SVector::<f64, N>::zeros(),
            GIC_STEP_IMPACT_BRAKE,
        ),
        (s.change_pending, GIC_STEP_CHANGE_PENDING),
    ] {
        if on {
            flags |= bit;
        }
    }
    GicSafeStep {
        n: N,
        tau: padded(&s.tau),
        command: padded(&s.command(robot)),
        gravity: padded(&s.gravity),
        flags,
        tank: s.tank,
        tank_content: s.tank_content,
        tank_weight: s.tank_weight,
        feedforward_weight: s.feedforward_weight,
        damping_scale: s.damping_scale,
        conditioning: s.conditioning,
        storage: s.storage,
        potential: s.potential,
        dissipation: s.dissipation,
        sampled_rate: s.sampled_rate,
        guard_torque: padded(&s.guard_torque),
        barrier_torque: padded(&s.barrier_torque),
        e_v: six(&s.e_v),
        f_g: six(&s.f_g),
        position_error: s.position_error,
        rotation_error: s.rotation_error,
        target: {
            let mut h = [0.0; 16];
            row_major(&s.target.to_homogeneous(), &mut h);
            h
        },
        stiffness: s.stiffness,
        requested_stiffness: s.requested_stiffness,
        change_energy: s.change_energy,
        arm_gravity: padded(&s.arm_gravity),
    }
}

/// The settings a caller changed, re-applied when `gic_safe_set_law` rebuilds.
#[derive(Clone, Copy, Default)]
struct Settings {
    margin: Option<f64>,
    reserve: Option<f64>,
    /// `(kind, torque)` of `gic_safe_set_initial_torque`.
    initial: Option<(u32, [f64; GIC_MAX_JOINTS])>,
}

/// The safety layer around a law, for one arm model and one control period.
/// Opaque; `gic_safe_new`, `gic_safe_free`. Holds its state (the previous
/// torque, the energy tank) and a copy of the arm model.
pub struct GicSafe {
    inner: SafeN,
    arm: ArmN,
    settings: Settings,
    /// The last full torque commanded, for a rebuild's initial torque.
    last_tau: Option<[f64; GIC_MAX_JOINTS]>,
    /// The last target accepted and its checked form: a step with the same
    /// bits (regulation, or a 100 Hz stream in a 1 kHz loop) skips the
    /// check, which costs about as many instructions as the rest of the ABI.
    last_target: Option<(GicTarget, Desired)>,
}

/// Whether two targets have the same bits (so `-0.0` and `0.0` differ and a
/// NaN never matches).
fn same_bits(a: &GicTarget, b: &GicTarget) -> bool {
    // No early exit: the compiler compares the bits in vector registers.
    fn eq(x: &[f64], y: &[f64]) -> bool {
        x.iter()
            .zip(y)
            .fold(true, |same, (p, q)| same & (p.to_bits() == q.to_bits()))
    }
    eq(&a.pose, &b.pose) && eq(&a.velocity, &b.velocity) && eq(&a.acceleration, &b.acceleration)
}

fn initial<const N: usize>(kind: u32, t: &[f64]) -> Result<InitialTorque<N>, Failure> {
    Ok(match kind {
        GIC_INITIAL_TORQUE_GRAVITY => InitialTorque::Gravity,
        GIC_INITIAL_TORQUE_ZERO => InitialTorque::Zero,
        GIC_INITIAL_TORQUE_GIVEN => InitialTorque::Given(ptr::finite_vector::<N>(t, "torque")?),
        value => {
            return Err(Failure::Kind {
                name: "initial torque kind",
                value,
            })
        }
    })
}

/// `SafeController::new` for `arm`, with `settings` applied and the
/// initial torque `start` (or the recorded one).
fn build(
    law: &GicLaw,
    limits: &LimitsN,
    period: f64,
    arm: &ArmN,
    settings: &Settings,
    start: Option<&[f64; GIC_MAX_JOINTS]>,
) -> Result<SafeN, Failure> {
    Ok(
        pair!(limits, LimitsN, arm, ArmN, l, a, N, "arm (against the limits)" => {
            let mut s = SafeController::new(law.inner, *l, period, a)?;
            if let Some(m) = settings.margin {
                s = s.with_sampling_margin(m)?;
            }
            if let Some(r) = settings.reserve {
                s = s.with_tank_reserve(r)?;
            }
            if let Some((kind, t)) = &settings.initial {
                s = s.with_initial_torque(initial::<N>(*kind, &t[..N])?);
            }
            if let Some(t) = start {
                s = s.with_initial_torque(InitialTorque::Given(vector::<N>(&t[..N])));
            }
            SafeN::from(s)
        }),
    )
}

/// The safety layer around `law` for the arm model `arm` in a loop of
/// period `period_s` (s; 0.002 for UR's 500 Hz, 0.001 for 1 kHz), with
/// `limits` (of the arm's joint count). Checks the arm against the period
/// (`GIC_ERROR_ARM_TOO_LIGHT`, naming the armature or period that would
/// do; about 2 ms) and fixes the stiffness scale for it. `law`, `limits`
/// and `arm` are copied: free them when you like. Allocates: not for the
/// real-time thread.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_new(
    law: *const GicLaw,
    limits: *const GicLimits,
    period_s: f64,
    arm: *const GicArm,
    out: *mut *mut GicSafe,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: handles NULL or live, `out` NULL or writable (the header's contract).
        let (law, limits, arm, out) = unsafe {
            (
                ptr::handle(law, "law")?,
                ptr::handle(limits, "limits")?,
                ptr::handle(arm, "arm")?,
                ptr::out_ptr(out, "out")?,
            )
        };
        let settings = Settings::default();
        let inner = build(law, &limits.inner, period_s, &arm.inner, &settings, None)?;
        ptr::give(
            out,
            GicSafe {
                inner,
                arm: arm.inner.clone(),
                settings,
                last_tau: None,
                last_target: None,
            },
        );
        Ok(())
    })
}

/// Frees a safety layer (NULL: nothing).
#[no_mangle]
pub unsafe extern "C" fn gic_safe_free(safe: *mut GicSafe) {
    // SAFETY: `safe` is NULL or a live GicSafe not used afterwards.
    unsafe { ptr::free(safe) }
}

/// The joint count (6 or 7) into `*n`. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_joint_count(
    safe: *const GicSafe,
    n: *mut usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live.
        let safe = unsafe { ptr::handle(safe, "safe") }?;
        if n.is_null() || !n.is_aligned() {
            return Err(Failure::Null("n"));
        }
        // SAFETY: non-NULL, aligned, writable.
        unsafe { n.write(safe.inner.dof()) };
        Ok(())
    })
}

/// The stiffness scale `c` the constructor fixed for the arm and period
/// (1: the law's stiffness as given) into `*scale`. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_stiffness_scale(
    safe: *const GicSafe,
    scale: *mut f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live; `scale` NULL or writable for one double.
        let (safe, out) = unsafe { (ptr::handle(safe, "safe")?, ptr::output(scale, 1, "scale")?) };
        out[0] = dispatch!(&safe.inner, SafeN, s, N => s.stiffness_scale());
        Ok(())
    })
}

/// Sets the sampled-loop margin (in (0, 2), default 1; 0.8 or less for a
/// loop with a one-period delay). Call before the first step.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_set_sampling_margin(
    safe: *mut GicSafe,
    margin: f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live, used by this thread only.
        let safe = unsafe { ptr::handle_mut(safe, "safe") }?;
        dispatch!(&mut safe.inner, SafeN, s, N => *s = s.with_sampling_margin(margin)?);
        safe.settings.margin = Some(margin);
        Ok(())
    })
}

/// Sets the energy tank's reserve (J, finite, > 0; default 5), its
/// starting content. Call before the first step.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_set_tank_reserve(
    safe: *mut GicSafe,
    reserve: f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live, used by this thread only.
        let safe = unsafe { ptr::handle_mut(safe, "safe") }?;
        dispatch!(&mut safe.inner, SafeN, s, N => *s = s.with_tank_reserve(reserve)?);
        safe.settings.reserve = Some(reserve);
        Ok(())
    })
}

/// Sets the torque the robot holds before the first step, from which a
/// torque-rate limit starts: `GIC_INITIAL_TORQUE_GRAVITY` (default),
/// `GIC_INITIAL_TORQUE_ZERO`, or `GIC_INITIAL_TORQUE_GIVEN` with `torque`
/// (`n` finite entries, N·m, the full torque; NULL and 0 for the others).
#[no_mangle]
pub unsafe extern "C" fn gic_safe_set_initial_torque(
    safe: *mut GicSafe,
    kind: u32,
    torque: *const f64,
    n: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live, used by this thread only.
        let safe = unsafe { ptr::handle_mut(safe, "safe") }?;
        let mut t = [0.0; GIC_MAX_JOINTS];
        if kind == GIC_INITIAL_TORQUE_GIVEN {
            same_dof("torque", n, safe.inner.dof())?;
            // SAFETY: `torque` valid for `n` reads.
            t[..n].copy_from_slice(unsafe { ptr::input(torque, n, "torque") }?);
        }
        dispatch!(&mut safe.inner, SafeN, s, N => {
            *s = s.with_initial_torque(initial::<N>(kind, &t[..N])?);
        });
        safe.settings.initial = Some((kind, t));
        Ok(())
    })
}

/// Says which gravity the robot adds itself, and so what `command` of
/// `GicSafeStep` is and what a torque-rate limit bounds:
/// `GIC_ROBOT_GRAVITY_ARM` (`τ − G_arm(q)`: the robot does not know the
/// payload, which the command then carries), `GIC_ROBOT_GRAVITY_ARM_AND_PAYLOAD`
/// (`τ − G(q)`, the default: UR `direct_torque` with the payload set on
/// the pendant, libfranka after `setLoad`), or `GIC_ROBOT_GRAVITY_NONE`
/// (`τ`). Call before the first step (a rate limit's history is in the
/// command's terms). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_set_robot_gravity(
    safe: *mut GicSafe,
    kind: u32,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live, used by this thread only.
        let safe = unsafe { ptr::handle_mut(safe, "safe") }?;
        let robot = match kind {
            GIC_ROBOT_GRAVITY_ARM => RobotGravity::Arm,
            GIC_ROBOT_GRAVITY_ARM_AND_PAYLOAD => RobotGravity::ArmAndPayload,
            GIC_ROBOT_GRAVITY_NONE => RobotGravity::None,
            value => {
                return Err(Failure::Kind {
                    name: "robot gravity kind",
                    value,
                })
            }
        };
        dispatch!(&mut safe.inner, SafeN, s, N => *s = s.with_robot_gravity(robot));
        Ok(())
    })
}

/// Forgets the previous torque and the tank's content: the next step is a
/// first step again. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_reset(safe: *mut GicSafe, err: *mut GicError) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live, used by this thread only.
        let safe = unsafe { ptr::handle_mut(safe, "safe") }?;
        dispatch!(&mut safe.inner, SafeN, s, N => s.reset());
        safe.last_tau = None;
        Ok(())
    })
}

/// Changes the law (gains) at run time, between two steps, without a bump
/// (`SafeController::set_controller`, issue 23.2): the tank and the previous
/// torque are kept; the energy the new gains put into the storage at the
/// current state is paid from the tank, and what the tank cannot pay yet is
/// applied at the next steps as the damping refills it (`stiffness`
/// against `requested_stiffness` of `GicSafeStep`, and
/// `GIC_STEP_CHANGE_PENDING`, show the progress). A law of
/// another kind (GIC-1 against GIC-2) is switched whole once the tank can
/// pay it. The arm check of `gic_safe_new` is not run again (its stiffness
/// scale is kept: check a much stiffer law with `gic_safe_new` first).
/// Real-time safe: no allocation, no lock. On an error the layer is
/// unchanged.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_set_law(
    safe: *mut GicSafe,
    law: *const GicLaw,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live and unaliased; `law` NULL or live.
        let (safe, law) = unsafe { (ptr::handle_mut(safe, "safe")?, ptr::handle(law, "law")?) };
        dispatch!(&mut safe.inner, SafeN, s, N => s.set_controller(law.inner))?;
        Ok(())
    })
}

/// One safe step at the measured `q`, `qd` (`n` entries, rad, rad/s) toward
/// `target`, into `*out`: the torque, the command for a gravity-compensating
/// robot, the flags and the tank. Total on finite input (singular, fast,
/// out-of-range states all get a torque). Errors: `GIC_ERROR_NON_FINITE`
/// (a NaN or infinite reading or target entry: command the previous
/// torque at most one more period, then stop), `GIC_ERROR_NOT_ORTHOGONAL`,
/// `GIC_ERROR_INVALID_POSE` (keep the previous target),
/// `GIC_ERROR_WRONG_DOF`, `GIC_ERROR_NULL_POINTER`. On an error `*out` and
/// the layer's state are unchanged. Real-time safe: no allocation, no lock,
/// no system call.
#[no_mangle]
pub unsafe extern "C" fn gic_safe_step(
    safe: *mut GicSafe,
    q: *const f64,
    qd: *const f64,
    n: usize,
    target: *const GicTarget,
    out: *mut GicSafeStep,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `safe` NULL or live and unaliased; `target` NULL or readable.
        let (safe, target) = unsafe {
            (
                ptr::handle_mut(safe, "safe")?,
                ptr::handle(target, "target")?,
            )
        };
        same_dof("q", n, safe.inner.dof())?;
        if out.is_null() {
            return Err(Failure::Null("out"));
        }
        if !out.is_aligned() {
            return Err(Failure::Misaligned("out"));
        }
        // SAFETY: `q`, `qd` valid for `n` reads.
        let (q, qd) = unsafe { (ptr::input(q, n, "q")?, ptr::input(qd, n, "qd")?) };
        let d = match &safe.last_target {
            Some((t, d)) if same_bits(t, target) => *d,
            _ => {
                let d = desired(target)?;
                safe.last_target = Some((*target, d));
                d
            }
        };
        let result = match (&mut safe.inner, &safe.arm) {
            (SafeN::J6(s), ArmN::J6(a)) => step_out(
                &s.step(a, &vector::<6>(q), &vector::<6>(qd), &d)?,
                s.robot_gravity(),
            ),
            (SafeN::J7(s), ArmN::J7(a)) => step_out(
                &s.step(a, &vector::<7>(q), &vector::<7>(qd), &d)?,
                s.robot_gravity(),
            ),
            _ => unreachable!("a GicSafe's arm has its joint count"),
        };
        safe.last_tau = Some(result.tau);
        // SAFETY: non-NULL, aligned, writable (checked above; the header's contract).
        unsafe { out.write(result) };
        Ok(())
    })
}
