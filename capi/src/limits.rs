//! `GicLimits`: `gic::control::Limits` (torque, joint speed, optionally
//! torque rate and joint ranges) of 6 or 7 joints.

use gic::control::Limits;

use crate::arm::{ArmN, GicArm};
use crate::dof::{by_dof, dispatch};
use crate::ptr::{self, same_dof, vector};
use crate::status::{guard, Failure, GicError, GicStatus};

by_dof!(
    /// `Limits` of a supported joint count.
    LimitsN,
    Limits
);

/// Per-joint limits the safety layer enforces. Opaque; `gic_limits_*`.
pub struct GicLimits {
    pub(crate) inner: LimitsN,
}

/// The UR5e's published limits: torque 150, 150, 150, 28, 28, 28 N·m, π
/// rad/s on every joint, ranges ±2π (the elbow ±π); no torque-rate limit.
/// Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_ur5e(
    out: *mut *mut GicLimits,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `out` is NULL or writable.
        let out = unsafe { ptr::out_ptr(out, "out") }?;
        ptr::give(
            out,
            GicLimits {
                inner: LimitsN::J6(Limits::ur5e()),
            },
        );
        Ok(())
    })
}

/// Limits from `n` torque bounds (N·m) and `n` joint-speed bounds (rad/s),
/// each finite and > 0 (else `GIC_ERROR_BAD_LIMIT` naming the joint);
/// `n` 6 or 7. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_new(
    torque: *const f64,
    joint_speed: *const f64,
    n: usize,
    out: *mut *mut GicLimits,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        if n != 6 && n != 7 {
            return Err(Failure::Dof {
                name: "torque",
                got: n,
                expected: 0,
            });
        }
        // SAFETY: pointers as the header states (`n` doubles each; `out` writable).
        let (out, t, s) = unsafe {
            (
                ptr::out_ptr(out, "out")?,
                ptr::input(torque, n, "torque")?,
                ptr::input(joint_speed, n, "joint_speed")?,
            )
        };
        let inner = if n == 6 {
            LimitsN::J6(Limits::new(vector::<6>(t), vector::<6>(s))?)
        } else {
            LimitsN::J7(Limits::new(vector::<7>(t), vector::<7>(s))?)
        };
        ptr::give(out, GicLimits { inner });
        Ok(())
    })
}

/// The limits of a URDF arm: its joints' effort (N·m) and velocity (rad/s)
/// bounds and their position bounds (rad) as the joint ranges.
/// `GIC_ERROR_BAD_LIMIT` for an arm without URDF limits (the UR5e preset:
/// use `gic_limits_ur5e`). Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_from_arm(
    arm: *const GicArm,
    out: *mut *mut GicLimits,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` NULL or a live GicArm, `out` NULL or writable.
        let (arm, out) = unsafe { (ptr::handle(arm, "arm")?, ptr::out_ptr(out, "out")?) };
        let inner = match &arm.inner {
            ArmN::J6(a) => LimitsN::J6(Limits::from_arm(a)?),
            ArmN::J7(a) => LimitsN::J7(Limits::from_arm(a)?),
        };
        ptr::give(out, GicLimits { inner });
        Ok(())
    })
}

/// Adds a per-joint torque-rate limit (N·m/s, `n` entries, finite, > 0):
/// Franka's 1000 N·m/s. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_set_torque_rate(
    limits: *mut GicLimits,
    rate: *const f64,
    n: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `limits` NULL or a live GicLimits used by this thread only.
        let limits = unsafe { ptr::handle_mut(limits, "limits") }?;
        same_dof("rate", n, limits.inner.dof())?;
        // SAFETY: `rate` valid for `n` reads.
        let r = unsafe { ptr::input(rate, n, "rate") }?;
        dispatch!(&mut limits.inner, LimitsN, l, N => {
            *l = l.with_torque_rate(vector::<N>(r))?;
        });
        Ok(())
    })
}

/// Sets the joint position ranges (rad, `n` entries each, `lower < upper`,
/// ±INFINITY for a joint without one). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_set_joint_ranges(
    limits: *mut GicLimits,
    lower: *const f64,
    upper: *const f64,
    n: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `limits` NULL or a live GicLimits used by this thread only.
        let limits = unsafe { ptr::handle_mut(limits, "limits") }?;
        same_dof("lower", n, limits.inner.dof())?;
        // SAFETY: `lower`, `upper` valid for `n` reads.
        let (lo, hi) = unsafe {
            (
                ptr::input(lower, n, "lower")?,
                ptr::input(upper, n, "upper")?,
            )
        };
        dispatch!(&mut limits.inner, LimitsN, l, N => {
            *l = l.with_joint_ranges(vector::<N>(lo), vector::<N>(hi))?;
        });
        Ok(())
    })
}

/// The torque limits (N·m) into `torque` (`len` ≥ n) and the joint count
/// into `*n` (either may be NULL). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_torque(
    limits: *const GicLimits,
    torque: *mut f64,
    len: usize,
    n: *mut usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `limits` NULL or a live GicLimits.
        let limits = unsafe { ptr::handle(limits, "limits") }?;
        let dof = limits.inner.dof();
        if !n.is_null() {
            if !n.is_aligned() {
                return Err(Failure::Misaligned("n"));
            }
            // SAFETY: non-NULL, aligned, writable (the header's contract).
            unsafe { n.write(dof) };
        }
        if !torque.is_null() {
            // SAFETY: `torque` valid for `len` writes.
            let out = unsafe { ptr::output_sized(torque, len, dof, "torque") }?;
            dispatch!(&limits.inner, LimitsN, l, N => out.copy_from_slice(l.torque().as_slice()));
        }
        Ok(())
    })
}

/// A copy of `limits`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_clone(
    limits: *const GicLimits,
    out: *mut *mut GicLimits,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `limits` NULL or live, `out` NULL or writable.
        let (l, out) = unsafe { (ptr::handle(limits, "limits")?, ptr::out_ptr(out, "out")?) };
        ptr::give(
            out,
            GicLimits {
                inner: l.inner.clone(),
            },
        );
        Ok(())
    })
}

/// Frees limits (NULL: nothing). A `GicSafe` keeps its own copy.
#[no_mangle]
pub unsafe extern "C" fn gic_limits_free(limits: *mut GicLimits) {
    // SAFETY: `limits` is NULL or a live GicLimits not used afterwards.
    unsafe { ptr::free(limits) }
}
