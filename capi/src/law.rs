//! `GicTarget` (the desired motion: a pose, its body twist and the twist's
//! rate) and `GicLaw` (`gic::control::Controller`: GIC-1, GIC-2, GIC-2* with
//! their gains), and the plain law's torque.

use gic::control::{Controller, Desired, Potential};
use gic::lie::se3::Pose;
use gic::nalgebra::{Matrix3, Matrix4, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};

use crate::arm::{ArmN, GicArm};
use crate::dof::dispatch;
use crate::ptr::{self, same_dof, vector};
use crate::status::{guard, Failure, GicError, GicStatus};

/// GIC-1: the potential on the Lie group, `K_p` (N/m) and `K_R` (N·m).
pub const GIC_LAW_GIC1: u32 = 1;
/// GIC-2 as published: the potential on the Lie algebra, `K_ξ =
/// blkdiag(K_b, K_ψ)` (N/m, N·m/rad), force `K_ξ ξ`.
pub const GIC_LAW_GIC2: u32 = 2;
/// GIC-2*: the Lie-algebra potential with its exact gradient `𝓑_ξᵀ K_ξ ξ`.
pub const GIC_LAW_GIC2_EXACT: u32 = 3;

/// The desired motion at one instant, in the base frame: `pose` is `g_d`
/// as a 4×4 homogeneous matrix, row-major (`pose[4*i + j]` is row i,
/// column j; the last row `0 0 0 1`); `velocity` is the body twist `V_d =
/// [v; ω]` (m/s, rad/s, in the target frame) and `acceleration` its rate
/// `V̇_d`. All zero velocity and acceleration: regulation. A plain struct:
/// fill it directly or with `gic_target_from_pose` /
/// `gic_target_from_position_quaternion`; every step checks it again.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GicTarget {
    /// `g_d`, 4×4 row-major.
    pub pose: [f64; 16],
    /// `V_d = [v; ω]` (body frame).
    pub velocity: [f64; 6],
    /// `V̇_d`.
    pub acceleration: [f64; 6],
}

/// `target` as the library's `Desired`: the pose checked as
/// `Pose::from_homogeneous` does (NaN or infinite entries named, then the
/// last row, orthogonality within 1e−6 and no reflection); velocity and
/// acceleration are checked by the library's step.
pub(crate) fn desired(target: &GicTarget) -> Result<Desired, Failure> {
    if let Some(index) = target.pose.iter().position(|x| !x.is_finite()) {
        return Err(Failure::NonFiniteArg {
            name: "target pose (row-major)",
            index,
            value: target.pose[index],
        });
    }
    let pose = Pose::from_homogeneous(&Matrix4::from_row_slice(&target.pose)).map_err(|error| {
        Failure::Geometry {
            what: "target pose",
            error,
        }
    })?;
    Ok(Desired {
        pose,
        velocity: Vector6::from_column_slice(&target.velocity),
        acceleration: Vector6::from_column_slice(&target.acceleration),
        wrench: Vector6::zeros(),
    })
}

/// An optional 6-vector argument: NULL is zero.
///
/// # Safety
/// `p` is NULL or valid for 6 reads.
unsafe fn twist(p: *const f64, name: &'static str) -> Result<[f64; 6], Failure> {
    if p.is_null() {
        return Ok([0.0; 6]);
    }
    // SAFETY: non-NULL and valid for 6 reads (the caller's contract).
    let s = unsafe { ptr::input(p, 6, name) }?;
    let mut v = [0.0; 6];
    v.copy_from_slice(s);
    Ok(v)
}

/// Fills `*out` from a row-major 4×4 pose (16 doubles) and optional twist
/// and twist rate (6 doubles each; NULL means zero), checking the pose now
/// (`GIC_ERROR_NON_FINITE`, `GIC_ERROR_NOT_ORTHOGONAL`,
/// `GIC_ERROR_INVALID_POSE`). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_target_from_pose(
    pose: *const f64,
    velocity: *const f64,
    acceleration: *const f64,
    out: *mut GicTarget,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: pointers as the header states (16, 6, 6 doubles; NULL twists allowed).
        let (pose, velocity, acceleration) = unsafe {
            (
                ptr::input(pose, 16, "pose")?,
                twist(velocity, "velocity")?,
                twist(acceleration, "acceleration")?,
            )
        };
        let mut t = GicTarget {
            pose: [0.0; 16],
            velocity,
            acceleration,
        };
        t.pose.copy_from_slice(pose);
        desired(&t)?;
        write_target(out, t)
    })
}

/// Fills `*out` from a position (3 doubles, m) and a unit quaternion in
/// `x, y, z, w` order (4 doubles: the memory order of ROS messages and
/// Eigen), its norm 1 within 1e−6 (else `GIC_ERROR_NOT_ORTHOGONAL`;
/// normalised), with optional twist and twist rate (NULL: zero).
/// Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_target_from_position_quaternion(
    position: *const f64,
    quaternion_xyzw: *const f64,
    velocity: *const f64,
    acceleration: *const f64,
    out: *mut GicTarget,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: pointers as the header states (3, 4, 6, 6 doubles; NULL twists allowed).
        let (p, q, velocity, acceleration) = unsafe {
            (
                ptr::input(position, 3, "position")?,
                ptr::input(quaternion_xyzw, 4, "quaternion_xyzw")?,
                twist(velocity, "velocity")?,
                twist(acceleration, "acceleration")?,
            )
        };
        for (name, s) in [("position", p), ("quaternion_xyzw", q)] {
            if let Some(index) = s.iter().position(|x| !x.is_finite()) {
                return Err(Failure::NonFiniteArg {
                    name,
                    index,
                    value: s[index],
                });
            }
        }
        let quat = Quaternion::new(q[3], q[0], q[1], q[2]);
        let norm = quat.norm();
        // Finite entries (checked above): the norm is a number.
        if (norm - 1.0).abs() > 1e-6 {
            return Err(Failure::Quaternion { norm });
        }
        let r = UnitQuaternion::from_quaternion(quat).to_rotation_matrix();
        let pose = Pose::new(r, Vector3::new(p[0], p[1], p[2])).to_homogeneous();
        let mut t = GicTarget {
            pose: [0.0; 16],
            velocity,
            acceleration,
        };
        crate::arm::row_major(&pose, &mut t.pose);
        desired(&t)?;
        write_target(out, t)
    })
}

fn write_target(out: *mut GicTarget, t: GicTarget) -> Result<(), Failure> {
    if out.is_null() {
        return Err(Failure::Null("out"));
    }
    if !out.is_aligned() {
        return Err(Failure::Misaligned("out"));
    }
    // SAFETY: non-NULL, aligned, writable (the header's contract); a raw
    // write, so an uninitialised target is fine.
    unsafe { out.write(t) };
    Ok(())
}

/// A control law: the potential (GIC-1, GIC-2, GIC-2*) with its gains and
/// the damping `K_d`. Opaque; `gic_law_new*`, `gic_law_free`.
pub struct GicLaw {
    pub(crate) inner: Controller,
}

fn law(kind: u32, kt: Matrix3<f64>, kr: Matrix3<f64>, kd: Matrix6<f64>) -> Result<GicLaw, Failure> {
    let potential = match kind {
        GIC_LAW_GIC1 => Potential::lie_group(kt, kr),
        GIC_LAW_GIC2 => Potential::lie_algebra(kt, kr),
        GIC_LAW_GIC2_EXACT => Potential::lie_algebra_exact(kt, kr),
        value => {
            return Err(Failure::Kind {
                name: "kind",
                value,
            })
        }
    };
    Ok(GicLaw {
        inner: Controller::new(potential, kd)?,
    })
}

/// A law of `kind` (`GIC_LAW_GIC1`, `GIC_LAW_GIC2`, `GIC_LAW_GIC2_EXACT`)
/// with the translational stiffness `k_translation` (3×3 row-major: `K_p`,
/// or `K_b`; N/m), the rotational `k_rotation` (3×3: `K_R` in N·m, or `K_ψ`
/// in N·m/rad) and the damping `kd` (6×6 row-major, on `e_V = [v; ω]`:
/// N·s/m, N·m·s/rad). Every gain finite, symmetric, positive definite
/// (else `GIC_ERROR_BAD_GAIN` naming it). Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_law_new(
    kind: u32,
    k_translation: *const f64,
    k_rotation: *const f64,
    kd: *const f64,
    out: *mut *mut GicLaw,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: pointers as the header states (9, 9, 36 doubles; `out` writable).
        let (out, kt, kr, kd) = unsafe {
            (
                ptr::out_ptr(out, "out")?,
                ptr::input(k_translation, 9, "k_translation")?,
                ptr::input(k_rotation, 9, "k_rotation")?,
                ptr::input(kd, 36, "kd")?,
            )
        };
        let l = law(
            kind,
            Matrix3::from_row_slice(kt),
            Matrix3::from_row_slice(kr),
            Matrix6::from_row_slice(kd),
        )?;
        ptr::give(out, l);
        Ok(())
    })
}

/// As `gic_law_new` with isotropic gains: `k_translation·I₃`,
/// `k_rotation·I₃`, `kd·I₆` (the paper's: 100, 100, 50). Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_law_new_isotropic(
    kind: u32,
    k_translation: f64,
    k_rotation: f64,
    kd: f64,
    out: *mut *mut GicLaw,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `out` is NULL or writable.
        let out = unsafe { ptr::out_ptr(out, "out") }?;
        let l = law(
            kind,
            Matrix3::identity() * k_translation,
            Matrix3::identity() * k_rotation,
            Matrix6::identity() * kd,
        )?;
        ptr::give(out, l);
        Ok(())
    })
}

/// Sets the null-space damping of a redundant arm's plain law (N·m·s/rad,
/// finite, ≥ 0; no effect for 6 joints). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_law_set_null_space_damping(
    law: *mut GicLaw,
    damping: f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `law` is NULL or a live GicLaw used by this thread only.
        let law = unsafe { ptr::handle_mut(law, "law") }?;
        law.inner = law.inner.with_null_space_damping(damping)?;
        Ok(())
    })
}

/// A copy of `law`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_law_clone(
    law: *const GicLaw,
    out: *mut *mut GicLaw,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `law` is NULL or a live GicLaw, `out` NULL or writable.
        let (law, out) = unsafe { (ptr::handle(law, "law")?, ptr::out_ptr(out, "out")?) };
        ptr::give(out, GicLaw { inner: law.inner });
        Ok(())
    })
}

/// Frees a law (NULL: nothing). A `GicSafe` made from it keeps its own copy.
#[no_mangle]
pub unsafe extern "C" fn gic_law_free(law: *mut GicLaw) {
    // SAFETY: `law` is NULL or a live GicLaw not used afterwards.
    unsafe { ptr::free(law) }
}

/// The plain law's joint torque (paper eq. control_law; N·m, gravity
/// included) at `q`, `qd` (`n` entries, rad, rad/s) for `target`, into
/// `tau` (`tau_len` ≥ n). No limits: use `GicSafe` on a robot. Errors:
/// `GIC_ERROR_NON_FINITE`, `GIC_ERROR_NOT_ORTHOGONAL`,
/// `GIC_ERROR_INVALID_POSE`, `GIC_ERROR_ILL_CONDITIONED` (a moving target
/// at a singularity), `GIC_ERROR_NON_FINITE_RESULT`. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_law_torque(
    law: *const GicLaw,
    arm: *const GicArm,
    q: *const f64,
    qd: *const f64,
    n: usize,
    target: *const GicTarget,
    tau: *mut f64,
    tau_len: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `law`, `arm`, `target` NULL or live/readable (the header's contract).
        let (law, arm, target) = unsafe {
            (
                ptr::handle(law, "law")?,
                ptr::handle(arm, "arm")?,
                ptr::handle(target, "target")?,
            )
        };
        same_dof("q", n, arm.inner.dof())?;
        // SAFETY: `q`, `qd` valid for `n` reads, `tau` for `tau_len` writes.
        let (q, qd, tau) = unsafe {
            (
                ptr::input(q, n, "q")?,
                ptr::input(qd, n, "qd")?,
                ptr::output_sized(tau, tau_len, n, "tau")?,
            )
        };
        let d = desired(target)?;
        dispatch!(&arm.inner, ArmN, a, N => {
            let t = law.inner.torque(a, &vector::<N>(q), &vector::<N>(qd), &d)?;
            tau.copy_from_slice(t.as_slice());
        });
        Ok(())
    })
}
