use core::fmt;

use crate::lie::GeometryError;

/// Which part of a link table a [`ModelError`] refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkField {
    /// A Denavit–Hartenberg parameter `a`, `d` or `α`.
    Dh,
    /// The link mass.
    Mass,
    /// The centre of mass.
    Com,
    /// The inertia tensor about the centre of mass.
    Inertia,
    /// The joint armature (reflected rotor inertia).
    Armature,
}

/// Why a user link table was rejected by [`SerialArm::new`](super::SerialArm::new)
/// (or an armature, tool or payload by the checked `try_with_armature`,
/// `try_with_tool`, `with_payload`).
///
/// `link` is the 0-based index of the offending link (joint `link + 1` in
/// the 1-based DH numbering).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModelError {
    /// An entry is NaN or infinite.
    NonFinite {
        /// 0-based link index.
        link: usize,
        /// Which field holds the bad entry.
        field: LinkField,
    },
    /// The mass is zero or negative.
    NonPositiveMass {
        /// 0-based link index.
        link: usize,
        /// The rejected mass.
        mass: f64,
    },
    /// The inertia tensor is not symmetric; carries `max |I − Iᵀ|`.
    NonSymmetricInertia {
        /// 0-based link index.
        link: usize,
        /// Largest entry of `|I − Iᵀ|`.
        asymmetry: f64,
    },
    /// The inertia tensor is not positive definite; carries its smallest
    /// eigenvalue bound (the failing leading minor).
    NotPositiveDefinite {
        /// 0-based link index.
        link: usize,
        /// The failing leading principal minor.
        minor: f64,
    },
    /// The principal moments violate the triangle inequality
    /// `I₁ + I₂ ≥ I₃` that any physical mass distribution satisfies.
    TriangleInequality {
        /// 0-based link index.
        link: usize,
    },
    /// A joint armature is negative.
    NegativeArmature {
        /// 0-based joint index.
        link: usize,
        /// The rejected value.
        value: f64,
    },
    /// The tool pose given to
    /// [`SerialArm::try_with_tool`](super::SerialArm::try_with_tool) is not
    /// a rigid transformation: a NaN or infinite entry in `R` or `p`
    /// ([`GeometryError::NonFinite`]), `‖RᵀR − I‖_F > 1e−6`
    /// ([`GeometryError::NotOrthogonal`], with the deviation) or `det R < 0`
    /// ([`GeometryError::Reflection`], with the determinant).
    InvalidTool {
        /// What is wrong with the pose.
        reason: GeometryError,
    },
    /// The payload given to
    /// [`SerialArm::with_payload`](super::SerialArm::with_payload) is not a
    /// physical rigid body.
    InvalidPayload {
        /// What is wrong with it.
        reason: PayloadDefect,
    },
}

/// Why a payload was rejected (inside [`ModelError::InvalidPayload`]).
///
/// The checks mirror [`SerialArm::new`](super::SerialArm::new)'s on links,
/// except that a payload may be massless (`m = 0`, then its inertia must be
/// zero) or a point mass or thin rod (a singular inertia): the inertia
/// need only be positive *semi*definite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PayloadDefect {
    /// A NaN or infinite entry in the mass ([`LinkField::Mass`]), the centre
    /// of mass ([`LinkField::Com`]) or the inertia ([`LinkField::Inertia`]).
    NonFinite {
        /// Which input holds the bad entry.
        field: LinkField,
    },
    /// The mass is negative (−0.0 counts as 0 and is accepted).
    NegativeMass {
        /// The rejected mass.
        mass: f64,
    },
    /// The inertia is not symmetric (beyond `1e−12·‖I‖`).
    NonSymmetricInertia {
        /// Largest entry of `|I − Iᵀ|`.
        asymmetry: f64,
    },
    /// A principal minor of the inertia is negative (beyond rounding,
    /// `1e−12·(tr I)ᵏ` for a `k × k` minor): the tensor is not positive
    /// semidefinite.
    NotPositiveSemidefinite {
        /// The failing principal minor.
        minor: f64,
    },
    /// The principal moments violate the triangle inequality
    /// `I₁ + I₂ ≥ I₃` that any physical mass distribution satisfies.
    TriangleInequality,
    /// The mass is zero but the inertia is not: no mass distribution has that.
    InertiaWithoutMass,
}

impl fmt::Display for PayloadDefect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { field } => write!(f, "non-finite entry in {field:?}"),
            Self::NegativeMass { mass } => {
                write!(f, "mass must be non-negative, got {mass}")
            }
            Self::NonSymmetricInertia { asymmetry } => {
                write!(f, "inertia is not symmetric (max |I − Iᵀ| = {asymmetry:e})")
            }
            Self::NotPositiveSemidefinite { minor } => write!(
                f,
                "inertia is not positive semidefinite (principal minor {minor:e})"
            ),
            Self::TriangleInequality => {
                write!(f, "principal moments violate the triangle inequality")
            }
            Self::InertiaWithoutMass => write!(f, "zero mass with a non-zero inertia"),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { link, field } => {
                write!(f, "link {link}: non-finite entry in {field:?}")
            }
            Self::NonPositiveMass { link, mass } => {
                write!(f, "link {link}: mass must be positive, got {mass}")
            }
            Self::NonSymmetricInertia { link, asymmetry } => {
                write!(
                    f,
                    "link {link}: inertia is not symmetric (max |I − Iᵀ| = {asymmetry:e})"
                )
            }
            Self::NotPositiveDefinite { link, minor } => {
                write!(
                    f,
                    "link {link}: inertia is not positive definite (leading minor {minor:e})"
                )
            }
            Self::TriangleInequality { link } => write!(
                f,
                "link {link}: principal moments violate the triangle inequality"
            ),
            Self::NegativeArmature { link, value } => {
                write!(
                    f,
                    "joint {link}: armature must be non-negative, got {value}"
                )
            }
            Self::InvalidTool { reason } => write!(f, "tool pose: {reason}"),
            Self::InvalidPayload { reason } => write!(f, "payload: {reason}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}

/// Which input of a checked robot method was bad.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateInput {
    /// Joint positions `q`.
    Position,
    /// Joint velocities `q̇`.
    Velocity,
    /// Joint accelerations `q̈` (or a reference acceleration).
    Acceleration,
    /// Joint torques `τ`.
    Torque,
}

/// Why a checked robot method refused its input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotError {
    /// An input entry is NaN or infinite.
    NonFinite {
        /// Which input.
        input: StateInput,
        /// 0-based joint index of the first bad entry.
        joint: usize,
    },
    /// The mass matrix failed its Cholesky factorisation (only possible for
    /// a model with negative armature, or a table whose inertias span so many
    /// orders of magnitude that `M` rounds to indefinite).
    SingularMassMatrix,
    /// Finite inputs so large that the result overflowed to a non-finite value.
    Overflow,
}

impl fmt::Display for RobotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { input, joint } => {
                write!(f, "{input:?} entry {joint} is NaN or infinite")
            }
            Self::SingularMassMatrix => write!(f, "mass matrix is not positive definite"),
            Self::Overflow => write!(f, "result overflowed: inputs too large"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RobotError {}
