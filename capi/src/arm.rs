//! `GicArm`: the arm model (`gic::robot::SerialArm`, 6 or 7 joints), its
//! constructors (UR5e, URDF string or file), armature and payload, and the
//! kinematics and dynamics for callers who build their own law: forward
//! kinematics, body Jacobian, mass matrix, gravity torque.

use std::ffi::c_char;

use gic::nalgebra::{Matrix3, SMatrix, Vector3};
use gic::robot::SerialArm;

use crate::dof::{by_dof, dispatch};
use crate::ptr::{self, finite_vector, same_dof};
use crate::status::{guard, Failure, GicError, GicStatus};

by_dof!(
    /// A `SerialArm` of a supported joint count.
    ArmN,
    SerialArm
);

/// An arm model: kinematics (the controlled frame is the flange, or the
/// URDF's tip link) and rigid-body dynamics. Opaque; made by `gic_arm_*`
/// constructors, freed by `gic_arm_free`.
pub struct GicArm {
    pub(crate) inner: ArmN,
}

/// Writes `m` row-major into `out`.
pub(crate) fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>, out: &mut [f64]) {
    for i in 0..R {
        for j in 0..C {
            out[i * C + j] = m[(i, j)];
        }
    }
}

/// The arm of `xml`, its joint count learnt from the chain.
fn from_urdf(xml: &str, base: &str, tip: &str) -> Result<ArmN, Failure> {
    let n = gic::robot::moving_joint_count(xml, base, tip)?;
    Ok(match n {
        6 => ArmN::J6(SerialArm::<6>::from_urdf(xml, base, tip)?),
        7 => ArmN::J7(SerialArm::<7>::from_urdf(xml, base, tip)?),
        got => {
            return Err(Failure::Dof {
                name: "URDF chain from base to tip",
                got,
                expected: 0,
            })
        }
    })
}

/// The UR5e with UR's published DH table and masses (the official model;
/// add armature with `gic_arm_set_armature` before a 1 kHz safety layer).
/// Allocates: not for the real-time thread.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_ur5e(out: *mut *mut GicArm, err: *mut GicError) -> GicStatus {
    guard(err, || {
        // SAFETY: `out` is NULL or writable (the header's contract).
        let out = unsafe { ptr::out_ptr(out, "out") }?;
        ptr::give(
            out,
            GicArm {
                inner: ArmN::J6(SerialArm::ur5e()),
            },
        );
        Ok(())
    })
}

/// The chain from link `base` to link `tip` of a URDF document (`xml`, a
/// NUL-terminated UTF-8 string). The joint count (6 or 7) is the chain's.
/// Errors: `GIC_ERROR_URDF` (the message names the line and the link or
/// joint), `GIC_ERROR_WRONG_DOF` for another joint count. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_from_urdf(
    xml: *const c_char,
    base: *const c_char,
    tip: *const c_char,
    out: *mut *mut GicArm,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: each pointer is NULL or as the header states (strings NUL-terminated).
        let (out, xml, base, tip) = unsafe {
            (
                ptr::out_ptr(out, "out")?,
                ptr::string(xml, "xml")?,
                ptr::string(base, "base")?,
                ptr::string(tip, "tip")?,
            )
        };
        ptr::give(
            out,
            GicArm {
                inner: from_urdf(xml, base, tip)?,
            },
        );
        Ok(())
    })
}

/// As `gic_arm_from_urdf`, reading the document from the file at `path`.
/// Errors also `GIC_ERROR_IO`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_from_urdf_file(
    path: *const c_char,
    base: *const c_char,
    tip: *const c_char,
    out: *mut *mut GicArm,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: each pointer is NULL or as the header states (strings NUL-terminated).
        let (out, path, base, tip) = unsafe {
            (
                ptr::out_ptr(out, "out")?,
                ptr::string(path, "path")?,
                ptr::string(base, "base")?,
                ptr::string(tip, "tip")?,
            )
        };
        let xml = std::fs::read_to_string(path).map_err(Failure::Io)?;
        ptr::give(
            out,
            GicArm {
                inner: from_urdf(&xml, base, tip)?,
            },
        );
        Ok(())
    })
}

/// A copy of `arm`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_clone(
    arm: *const GicArm,
    out: *mut *mut GicArm,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm, `out` NULL or writable.
        let (arm, out) = unsafe { (ptr::handle(arm, "arm")?, ptr::out_ptr(out, "out")?) };
        ptr::give(
            out,
            GicArm {
                inner: arm.inner.clone(),
            },
        );
        Ok(())
    })
}

/// Frees an arm (NULL: nothing). Handles made from it (a `GicSafe`, a
/// `GicPlant`) keep their own copy.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_free(arm: *mut GicArm) {
    // SAFETY: `arm` is NULL or a live GicArm not used afterwards (the header's contract).
    unsafe { ptr::free(arm) }
}

/// The arm's joint count (6 or 7) into `*n`. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_joint_count(
    arm: *const GicArm,
    n: *mut usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm.
        let arm = unsafe { ptr::handle(arm, "arm") }?;
        if n.is_null() || !n.is_aligned() {
            return Err(Failure::Null("n"));
        }
        // SAFETY: non-NULL, aligned, writable (the header's contract).
        unsafe { n.write(arm.inner.dof()) };
        Ok(())
    })
}

/// Sets the rotor inertia reflected to each joint (kg·m², `n` entries,
/// finite and ≥ 0; replaces any earlier armature). Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_set_armature(
    arm: *mut GicArm,
    armature: *const f64,
    n: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm used by this thread only.
        let arm = unsafe { ptr::handle_mut(arm, "arm") }?;
        same_dof("armature", n, arm.inner.dof())?;
        // SAFETY: `armature` is NULL or valid for `n` reads.
        let a = unsafe { ptr::input(armature, n, "armature") }?;
        dispatch!(&mut arm.inner, ArmN, x, N => {
            let v = finite_vector::<N>(a, "armature")?;
            *x = x.clone().try_with_armature(&v)?;
        });
        Ok(())
    })
}

/// Sets a rigid payload on the last link: `mass` (kg, ≥ 0), `com` (3
/// entries, m, in the flange / tip frame), `inertia` (9 entries, row-major,
/// kg·m², about the COM in flange axes; symmetric positive semidefinite).
/// Replaces any earlier payload. Errors: `GIC_ERROR_MODEL`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_set_payload(
    arm: *mut GicArm,
    mass: f64,
    com: *const f64,
    inertia: *const f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: as the header states: a live GicArm, 3 and 9 readable doubles.
        let (arm, com, inertia) = unsafe {
            (
                ptr::handle_mut(arm, "arm")?,
                ptr::input(com, 3, "com")?,
                ptr::input(inertia, 9, "inertia")?,
            )
        };
        let c = Vector3::new(com[0], com[1], com[2]);
        let i = Matrix3::from_row_slice(inertia);
        dispatch!(&mut arm.inner, ArmN, x, N => {
            *x = x.clone().with_payload(mass, c, i)?;
        });
        Ok(())
    })
}

/// The pose of the controlled frame at `q` (`n` joint angles, rad) as a
/// 4×4 homogeneous matrix, row-major, into `pose` (16 doubles).
/// Errors: `GIC_ERROR_NON_FINITE` for a NaN or infinite angle. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_forward_kinematics(
    arm: *const GicArm,
    q: *const f64,
    n: usize,
    pose: *mut f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm.
        let arm = unsafe { ptr::handle(arm, "arm") }?;
        same_dof("q", n, arm.inner.dof())?;
        // SAFETY: `q` valid for `n` reads, `pose` for 16 writes (the header's contract).
        let (q, pose) = unsafe { (ptr::input(q, n, "q")?, ptr::output(pose, 16, "pose")?) };
        dispatch!(&arm.inner, ArmN, a, N => {
            let q = finite_vector::<N>(q, "q")?;
            row_major(&a.forward_kinematics(&q).to_homogeneous(), pose);
        });
        Ok(())
    })
}

/// The body Jacobian `J_b(q)` (rows `[v; ω]` of the controlled frame in
/// itself; 6 × n, row-major) into `jb`, whose length `jb_len` must be at
/// least 6·n. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_body_jacobian(
    arm: *const GicArm,
    q: *const f64,
    n: usize,
    jb: *mut f64,
    jb_len: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm.
        let arm = unsafe { ptr::handle(arm, "arm") }?;
        same_dof("q", n, arm.inner.dof())?;
        // SAFETY: `q` valid for `n` reads, `jb` for `jb_len` writes.
        let (q, jb) = unsafe {
            (
                ptr::input(q, n, "q")?,
                ptr::output_sized(jb, jb_len, 6 * n, "jb")?,
            )
        };
        dispatch!(&arm.inner, ArmN, a, N => {
            let q = finite_vector::<N>(q, "q")?;
            row_major(&a.body_jacobian(&q), jb);
        });
        Ok(())
    })
}

/// The joint-space mass matrix `M(q)` (kg·m², n × n, row-major, armature
/// and payload included) into `m` (`m_len` ≥ n·n). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_mass_matrix(
    arm: *const GicArm,
    q: *const f64,
    n: usize,
    m: *mut f64,
    m_len: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm.
        let arm = unsafe { ptr::handle(arm, "arm") }?;
        same_dof("q", n, arm.inner.dof())?;
        // SAFETY: `q` valid for `n` reads, `m` for `m_len` writes.
        let (q, m) = unsafe {
            (
                ptr::input(q, n, "q")?,
                ptr::output_sized(m, m_len, n * n, "m")?,
            )
        };
        dispatch!(&arm.inner, ArmN, a, N => {
            let q = finite_vector::<N>(q, "q")?;
            row_major(&a.mass_matrix(&q), m);
        });
        Ok(())
    })
}

/// The gravity torque `G(q)` (N·m, gravity −9.81 m/s² along the base z
/// axis) into `g` (`g_len` ≥ n). Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_arm_gravity(
    arm: *const GicArm,
    q: *const f64,
    n: usize,
    g: *mut f64,
    g_len: usize,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` is NULL or a live GicArm.
        let arm = unsafe { ptr::handle(arm, "arm") }?;
        same_dof("q", n, arm.inner.dof())?;
        // SAFETY: `q` valid for `n` reads, `g` for `g_len` writes.
        let (q, g) = unsafe { (ptr::input(q, n, "q")?, ptr::output_sized(g, g_len, n, "g")?) };
        dispatch!(&arm.inner, ArmN, a, N => {
            let q = finite_vector::<N>(q, "q")?;
            g.copy_from_slice(a.gravity(&q).as_slice());
        });
        Ok(())
    })
}
