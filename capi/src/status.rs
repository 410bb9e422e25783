//! Status codes, the caller's error buffer, and the boundary every entry
//! point goes through: [`guard`] runs the body under `catch_unwind`, turns
//! its [`Failure`] (or a panic) into a [`GicStatus`] and writes the message
//! into the caller's [`GicError`] without allocating.

use core::fmt::{self, Write};
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

use gic::control::ControlError;
use gic::lie::GeometryError;
use gic::robot::{ModelError, RobotError};
use gic::sim::SimError;

/// Size of [`GicError::message`] (bytes, NUL included): messages longer than
/// this are cut at a UTF-8 character boundary.
pub const GIC_ERROR_MESSAGE_LEN: usize = 512;

/// The joint counts the ABI supports at run time: 6 and 7. Per-joint fields
/// of the output structs have this many entries; entries `n..7` are 0.
pub const GIC_MAX_JOINTS: usize = 7;

/// What a call did. Every `gic_*` function but the `*_free` ones,
/// `gic_version` and `gic_status_name` returns one; `GIC_OK` is 0, every
/// error is positive.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GicStatus {
    /// Success.
    GIC_OK = 0,
    /// A pointer argument (or an out-pointer) is NULL, or not aligned for its type.
    GIC_ERROR_NULL_POINTER = 1,
    /// `n` is not the handle's joint count, or not 6 or 7, or two handles
    /// disagree on it.
    GIC_ERROR_WRONG_DOF = 2,
    /// An output buffer's stated length is smaller than the result.
    GIC_ERROR_BUFFER_TOO_SMALL = 3,
    /// An input entry is NaN or infinite (the message names the input, the
    /// entry and the value).
    GIC_ERROR_NON_FINITE = 4,
    /// A target rotation is not orthogonal (`‖RᵀR − I‖_F > 1e−6`), or a
    /// quaternion's norm is not 1 within 1e−6.
    GIC_ERROR_NOT_ORTHOGONAL = 5,
    /// A target pose is a reflection or its last row is not `[0 0 0 1]`.
    GIC_ERROR_INVALID_POSE = 6,
    /// Another argument is out of its domain (an unknown kind, a string that
    /// is not UTF-8, a bad mode).
    GIC_ERROR_INVALID_ARGUMENT = 7,
    /// A gain is not finite, symmetric and positive definite.
    GIC_ERROR_BAD_GAIN = 8,
    /// A limit, a period or a safety setting is out of range.
    GIC_ERROR_BAD_LIMIT = 9,
    /// The plain law refused a moving target at an ill-conditioned Jacobian
    /// (the safety layer never does).
    GIC_ERROR_ILL_CONDITIONED = 10,
    /// The arm is too light for the control period (the message names the
    /// armature per joint, or the period, that would do).
    GIC_ERROR_ARM_TOO_LIGHT = 11,
    /// Finite inputs gave a non-finite result (inputs too large).
    GIC_ERROR_NON_FINITE_RESULT = 12,
    /// An arm model rejected: armature, payload.
    GIC_ERROR_MODEL = 13,
    /// A URDF file rejected (the message names the line and the link or joint).
    GIC_ERROR_URDF = 14,
    /// The mass matrix is not positive definite.
    GIC_ERROR_SINGULAR_MASS_MATRIX = 15,
    /// The plant handle's simulation failed (diverged, bad step).
    GIC_ERROR_SIMULATION = 16,
    /// A file could not be read.
    GIC_ERROR_IO = 17,
    /// Not available in this version.
    GIC_ERROR_UNSUPPORTED = 18,
    /// A panic inside gic was caught at the boundary (a bug: please report it).
    GIC_ERROR_PANIC = 19,
}

/// The caller's error buffer: pass one (or NULL) as the last argument of any
/// call. On `GIC_OK` it is cleared (`status = GIC_OK`, empty message); on an
/// error it holds the status and a NUL-terminated UTF-8 message. Nothing is
/// allocated for it.
#[repr(C)]
pub struct GicError {
    /// The status the call returned.
    pub status: GicStatus,
    /// The message, NUL-terminated UTF-8.
    pub message: [c_char; GIC_ERROR_MESSAGE_LEN],
}

/// Why a call failed: small, typed, formatted only when a buffer asks.
#[derive(Debug)]
pub(crate) enum Failure {
    Null(&'static str),
    Misaligned(&'static str),
    /// `expected` 0: "6 or 7".
    Dof {
        name: &'static str,
        got: usize,
        expected: usize,
    },
    Buffer {
        name: &'static str,
        got: usize,
        needed: usize,
    },
    Argument(&'static str),
    Kind {
        name: &'static str,
        value: u32,
    },
    NonFiniteArg {
        name: &'static str,
        index: usize,
        value: f64,
    },
    Quaternion {
        norm: f64,
    },
    Geometry {
        what: &'static str,
        error: GeometryError,
    },
    Control(ControlError),
    Robot(RobotError),
    Model(ModelError),
    Sim(SimError),
    Io(std::io::Error),
}

impl Failure {
    pub(crate) fn status(&self) -> GicStatus {
        use GicStatus::*;
        match self {
            Self::Null(_) | Self::Misaligned(_) => GIC_ERROR_NULL_POINTER,
            Self::Dof { .. } => GIC_ERROR_WRONG_DOF,
            Self::Buffer { .. } => GIC_ERROR_BUFFER_TOO_SMALL,
            Self::Argument(_) | Self::Kind { .. } => GIC_ERROR_INVALID_ARGUMENT,
            Self::NonFiniteArg { .. } => GIC_ERROR_NON_FINITE,
            Self::Quaternion { .. } => GIC_ERROR_NOT_ORTHOGONAL,
            Self::Geometry { error, .. } => geometry_status(error),
            Self::Control(e) => control_status(e),
            Self::Robot(e) => robot_status(e),
            Self::Model(_) => GIC_ERROR_MODEL,
            Self::Sim(SimError::Robot { error, .. }) => robot_status(error),
            Self::Sim(SimError::Control { error, .. }) => control_status(error),
            Self::Sim(_) => GIC_ERROR_SIMULATION,
            Self::Io(_) => GIC_ERROR_IO,
        }
    }
}

fn geometry_status(e: &GeometryError) -> GicStatus {
    match e {
        GeometryError::NonFinite => GicStatus::GIC_ERROR_NON_FINITE,
        GeometryError::NotOrthogonal { .. } | GeometryError::RankDeficient => {
            GicStatus::GIC_ERROR_NOT_ORTHOGONAL
        }
        GeometryError::Reflection { .. } | GeometryError::BadLastRow => {
            GicStatus::GIC_ERROR_INVALID_POSE
        }
    }
}

fn control_status(e: &ControlError) -> GicStatus {
    use GicStatus::*;
    match e {
        ControlError::BadGain { .. } => GIC_ERROR_BAD_GAIN,
        ControlError::NonFiniteInput { .. } => GIC_ERROR_NON_FINITE,
        ControlError::InvalidTarget(g) => geometry_status(g),
        ControlError::BadLimit { .. } => GIC_ERROR_BAD_LIMIT,
        ControlError::IllConditionedJacobian { .. } => GIC_ERROR_ILL_CONDITIONED,
        ControlError::ArmTooLight { .. } => GIC_ERROR_ARM_TOO_LIGHT,
        ControlError::NonFiniteTorque => GIC_ERROR_NON_FINITE_RESULT,
    }
}

fn robot_status(e: &RobotError) -> GicStatus {
    use GicStatus::*;
    match e {
        RobotError::NonFinite { .. } => GIC_ERROR_NON_FINITE,
        RobotError::SingularMassMatrix => GIC_ERROR_SINGULAR_MASS_MATRIX,
        RobotError::Overflow => GIC_ERROR_NON_FINITE_RESULT,
        RobotError::Urdf(_) => GIC_ERROR_URDF,
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Null(name) => write!(f, "{name} is NULL"),
            Self::Misaligned(name) => write!(f, "{name} is not aligned for its type"),
            Self::Dof {
                name,
                got,
                expected: 0,
            } => write!(f, "{name}: {got} joints; gic's C ABI supports 6 and 7"),
            Self::Dof {
                name,
                got,
                expected,
            } => write!(f, "{name}: {got} joints, the handle has {expected}"),
            Self::Buffer { name, got, needed } => write!(
                f,
                "{name}: buffer of {got} doubles, the result needs {needed}"
            ),
            Self::Argument(message) => f.write_str(message),
            Self::Kind { name, value } => write!(f, "{name}: unknown value {value}"),
            Self::NonFiniteArg { name, index, value } => write!(
                f,
                "{name} entry {index} (0-based) is {value}: every input must be finite"
            ),
            Self::Quaternion { norm } => write!(
                f,
                "target quaternion has norm {norm:e}: a rotation needs a unit quaternion (within 1e-6)"
            ),
            Self::Geometry { what, error } => write!(f, "{what}: {error}"),
            Self::Control(e) => write!(f, "{e}"),
            Self::Robot(e) => write!(f, "{e}"),
            Self::Model(e) => write!(f, "{e}"),
            Self::Sim(e) => write!(f, "{e}"),
            Self::Io(e) => write!(f, "cannot read the file: {e}"),
        }
    }
}

impl From<ControlError> for Failure {
    fn from(e: ControlError) -> Self {
        Self::Control(e)
    }
}

impl From<RobotError> for Failure {
    fn from(e: RobotError) -> Self {
        Self::Robot(e)
    }
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        Self::Sim(e)
    }
}

/// `fmt::Write` into a fixed byte buffer: keeps what fits (one byte is left
/// for the NUL), cut at a character boundary.
struct Truncating<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl Write for Truncating<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.buf.len().saturating_sub(1 + self.len);
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.buf[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

/// The payload of a caught panic, as text (a `&str` or `String` payload).
fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.as_str()
    } else {
        "(no message)"
    }
}

/// Writes `status` and `message` into `*err` (if not NULL and aligned).
fn report(err: *mut GicError, status: GicStatus, message: fmt::Arguments<'_>) {
    if err.is_null() || !err.is_aligned() {
        return;
    }
    // SAFETY: the header's contract: `err` is NULL or points to a writable
    // GicError; checked non-NULL and aligned above. Raw-field writes (no
    // reference to the whole struct) accept an uninitialised buffer.
    unsafe {
        core::ptr::addr_of_mut!((*err).status).write(status);
        let bytes = core::ptr::addr_of_mut!((*err).message).cast::<u8>();
        let buf = core::slice::from_raw_parts_mut(bytes, GIC_ERROR_MESSAGE_LEN);
        let mut w = Truncating { buf, len: 0 };
        // Truncating never fails; a Display impl that does leaves what it wrote.
        let _ = w.write_fmt(message);
        let end = w.len;
        w.buf[end] = 0;
    }
}

/// Marks `*err` (if not NULL and aligned) as a success: status and an empty message.
fn clear(err: *mut GicError) {
    if err.is_null() || !err.is_aligned() {
        return;
    }
    // SAFETY: as in `report`: NULL or a writable GicError, checked non-NULL and aligned.
    unsafe {
        core::ptr::addr_of_mut!((*err).status).write(GicStatus::GIC_OK);
        core::ptr::addr_of_mut!((*err).message)
            .cast::<c_char>()
            .write(0);
    }
}

/// The boundary of every entry point: runs `body` under `catch_unwind`
/// (no panic crosses into C), reports into `err` and returns the status.
pub(crate) fn guard(err: *mut GicError, body: impl FnOnce() -> Result<(), Failure>) -> GicStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            clear(err);
            GicStatus::GIC_OK
        }
        Ok(Err(failure)) => {
            let status = failure.status();
            report(err, status, format_args!("{failure}"));
            status
        }
        Err(payload) => {
            let status = GicStatus::GIC_ERROR_PANIC;
            report(
                err,
                status,
                format_args!(
                    "internal panic caught at the C boundary (a bug in gic): {}",
                    panic_text(payload.as_ref())
                ),
            );
            status
        }
    }
}

/// The crate's version, NUL-terminated (the ABI's version: libgic.so.0.x.y).
///
/// Never fails; the string is static (do not free it).
#[no_mangle]
pub extern "C" fn gic_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The name of a status code (`"GIC_ERROR_NON_FINITE"`, …), static and
/// NUL-terminated; `"GIC_UNKNOWN_STATUS"` for a value that is none.
/// Real-time safe.
#[no_mangle]
pub extern "C" fn gic_status_name(status: i32) -> *const c_char {
    let name: &'static str = match status {
        0 => "GIC_OK\0",
        1 => "GIC_ERROR_NULL_POINTER\0",
        2 => "GIC_ERROR_WRONG_DOF\0",
        3 => "GIC_ERROR_BUFFER_TOO_SMALL\0",
        4 => "GIC_ERROR_NON_FINITE\0",
        5 => "GIC_ERROR_NOT_ORTHOGONAL\0",
        6 => "GIC_ERROR_INVALID_POSE\0",
        7 => "GIC_ERROR_INVALID_ARGUMENT\0",
        8 => "GIC_ERROR_BAD_GAIN\0",
        9 => "GIC_ERROR_BAD_LIMIT\0",
        10 => "GIC_ERROR_ILL_CONDITIONED\0",
        11 => "GIC_ERROR_ARM_TOO_LIGHT\0",
        12 => "GIC_ERROR_NON_FINITE_RESULT\0",
        13 => "GIC_ERROR_MODEL\0",
        14 => "GIC_ERROR_URDF\0",
        15 => "GIC_ERROR_SINGULAR_MASS_MATRIX\0",
        16 => "GIC_ERROR_SIMULATION\0",
        17 => "GIC_ERROR_IO\0",
        18 => "GIC_ERROR_UNSUPPORTED\0",
        19 => "GIC_ERROR_PANIC\0",
        _ => "GIC_UNKNOWN_STATUS\0",
    };
    name.as_ptr().cast()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(e: &GicError) -> String {
        let bytes: Vec<u8> = e
            .message
            .iter()
            .take_while(|c| **c != 0)
            .map(|c| *c as u8)
            .collect();
        String::from_utf8(bytes).expect("UTF-8")
    }

    #[test]
    fn long_messages_are_cut_at_a_character_boundary() {
        let mut e = GicError {
            status: GicStatus::GIC_OK,
            message: [1; GIC_ERROR_MESSAGE_LEN],
        };
        // 3-byte characters: 511 bytes of room is 170 whole ones.
        let long = "→".repeat(400);
        let s = guard(&mut e, || {
            Err(Failure::Argument(Box::leak(long.into_boxed_str())))
        });
        assert_eq!(s, GicStatus::GIC_ERROR_INVALID_ARGUMENT);
        assert_eq!(message(&e), "→".repeat(170));
    }

    #[test]
    fn a_panic_is_a_status() {
        let mut e = GicError {
            status: GicStatus::GIC_OK,
            message: [0; GIC_ERROR_MESSAGE_LEN],
        };
        let s = guard(&mut e, || panic!("boom"));
        assert_eq!(s, GicStatus::GIC_ERROR_PANIC);
        assert_eq!(e.status, GicStatus::GIC_ERROR_PANIC);
        assert!(message(&e).ends_with("boom"), "{}", message(&e));
        // Success clears the buffer.
        assert_eq!(guard(&mut e, || Ok(())), GicStatus::GIC_OK);
        assert_eq!(message(&e), "");
    }

    #[test]
    fn every_status_has_its_name() {
        for (code, name) in [
            (GicStatus::GIC_OK, "GIC_OK"),
            (GicStatus::GIC_ERROR_PANIC, "GIC_ERROR_PANIC"),
            (
                GicStatus::GIC_ERROR_NOT_ORTHOGONAL,
                "GIC_ERROR_NOT_ORTHOGONAL",
            ),
        ] {
            // SAFETY: gic_status_name returns a static NUL-terminated string.
            let got = unsafe { std::ffi::CStr::from_ptr(gic_status_name(code as i32)) };
            assert_eq!(got.to_str().unwrap(), name);
        }
    }
}
