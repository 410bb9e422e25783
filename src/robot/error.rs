use core::fmt;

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

/// Why a user link table was rejected by [`SerialArm::new`](super::SerialArm::new).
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
