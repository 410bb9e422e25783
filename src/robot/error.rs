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
    /// A URDF file was rejected by
    /// [`SerialArm::from_urdf`](super::SerialArm::from_urdf).
    Urdf(UrdfError),
}

impl fmt::Display for RobotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { input, joint } => {
                write!(f, "{input:?} entry {joint} is NaN or infinite")
            }
            Self::SingularMassMatrix => write!(f, "mass matrix is not positive definite"),
            Self::Overflow => write!(f, "result overflowed: inputs too large"),
            Self::Urdf(e) => write!(f, "{e}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RobotError {}

/// A link, joint or parser message carried by a [`UrdfError`], stored
/// inline (the error stays `Copy` and needs no allocation): up to 64 bytes,
/// longer names cut at a character boundary; and, in the same 64-byte
/// buffer after a NUL (which XML names cannot contain), the error's detail
/// ([`UrdfName::detail`]), cut to what is left (the error stays as small
/// as it was: `RobotError` is returned by every checked dynamics call).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct UrdfName {
    buf: [u8; 64],
    len: u8,
}

/// `s` cut to at most `max` bytes at a character boundary.
fn cut(s: &str, max: usize) -> &str {
    let mut len = s.len().min(max);
    // A UTF-8 character has at most 4 bytes: at most 3 steps back.
    for _ in 0..4 {
        if !s.is_char_boundary(len) {
            len -= 1;
        }
    }
    &s[..len]
}

impl UrdfName {
    /// The empty name.
    pub const EMPTY: Self = Self {
        buf: [0; 64],
        len: 0,
    };

    /// `s`, cut to at most 64 bytes at a character boundary.
    pub fn new(s: &str) -> Self {
        Self::with_detail(s, "")
    }

    /// `name` (cut to 64 bytes) and `detail` (cut to the rest of the
    /// 64 bytes; empty: none).
    pub fn with_detail(name: &str, detail: &str) -> Self {
        let name = cut(name, 64);
        let mut buf = [0; 64];
        buf[..name.len()].copy_from_slice(name.as_bytes());
        let mut len = name.len();
        if !detail.is_empty() && len + 1 < buf.len() {
            let d = cut(detail, buf.len() - len - 1);
            buf[len + 1..len + 1 + d.len()].copy_from_slice(d.as_bytes());
            len += 1 + d.len();
        }
        Self {
            buf,
            len: len as u8,
        }
    }

    fn parts(&self) -> (&str, &str) {
        let all = core::str::from_utf8(&self.buf[..usize::from(self.len)]).unwrap_or("");
        all.split_once('\0').unwrap_or((all, ""))
    }

    /// The stored name (or message).
    pub fn as_str(&self) -> &str {
        self.parts().0
    }

    /// The stored detail (empty if none).
    pub fn detail(&self) -> &str {
        self.parts().1
    }
}

impl fmt::Debug for UrdfName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

impl fmt::Display for UrdfName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a [`UrdfError`]'s name refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UrdfSubject {
    /// Nothing named (the name is empty).
    None,
    /// A `<link>`.
    Link,
    /// A `<joint>`.
    Joint,
    /// The XML parser's message.
    Parser,
    /// A file path ([`SerialArm::from_urdf_file`](super::SerialArm::from_urdf_file)),
    /// or the start of a text that looks like one.
    File,
}

/// Why a URDF file was rejected (inside [`UrdfError`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UrdfErrorKind {
    /// Not well-formed XML; the name holds the parser's message.
    Xml,
    /// The root element is not `<robot>`.
    NotRobot,
    /// A required attribute is missing (`element` / `attribute`).
    MissingAttribute {
        /// The element, e.g. `"joint"`, `"mass"`, `"inertia"`.
        element: &'static str,
        /// The attribute, e.g. `"name"`, `"value"`, `"ixx"`.
        attribute: &'static str,
    },
    /// Two `<link>`s or two `<joint>`s share the name.
    DuplicateName,
    /// No `<link>` has the name (the base or tip requested, or a joint's
    /// parent or child). [`UrdfError::detail`] lists the nearest link names
    /// (edit distance), and the line is the nearest one's `<link>` for a
    /// requested base or tip (the `<parent>`/`<child>` element for a
    /// joint's).
    MissingLink,
    /// The link is the child of more than one joint: the file is not a tree.
    MultipleParents,
    /// The tip link (named) is not below the base link.
    BrokenChain,
    /// A joint on the chain has a type the model does not support
    /// (`prismatic`, `planar` or `floating`): only revolute, continuous and
    /// fixed joints can be on the chain.
    UnsupportedJoint {
        /// The joint's type attribute.
        joint_type: &'static str,
    },
    /// A joint's type is none of URDF's six; [`UrdfError::detail`] holds
    /// the type as written.
    UnknownJointType,
    /// The chain has `found` moving joints, the arm type `expected`.
    WrongJointCount {
        /// Revolute and continuous joints found on the chain.
        found: usize,
        /// The `N` asked for.
        expected: usize,
    },
    /// A joint axis of zero length (or with a NaN entry).
    ZeroAxis,
    /// A number or number list (`xyz`, `rpy`, …) does not parse, or has the
    /// wrong count.
    Malformed {
        /// The attribute.
        attribute: &'static str,
    },
    /// A number is NaN or infinite.
    NonFinite {
        /// The attribute.
        attribute: &'static str,
    },
    /// A link's mass is negative.
    NegativeMass {
        /// The rejected mass (kg).
        mass: f64,
    },
    /// A link's inertia is not positive definite (positive semidefinite
    /// for a massless link); carries the failing principal minor.
    NotPositiveDefinite {
        /// The failing principal minor.
        minor: f64,
    },
    /// A link's principal moments violate the triangle inequality.
    TriangleInequality,
    /// A joint on the chain has a `<mimic>` element: its angle is a function
    /// of another joint's, which the serial model cannot express (loading it
    /// as an independent joint would give the wrong kinematics).
    /// [`UrdfError::detail`] holds the joint it mimics.
    MimicJoint,
    /// A revolute joint's range reaches beyond `±4π` rad: almost surely
    /// degrees written as radians (URDF limits are in radians; a joint
    /// without position limits is `type="continuous"`).
    RangeTooWide {
        /// `lower` as written (rad).
        lower: f64,
        /// `upper` as written (rad).
        upper: f64,
    },
    /// The text given as URDF is a file path, not XML (the name holds its
    /// start): read the file first, or call
    /// [`SerialArm::from_urdf_file`](super::SerialArm::from_urdf_file).
    LooksLikePath,
    /// The file could not be read ([`SerialArm::from_urdf_file`](super::SerialArm::from_urdf_file));
    /// the name holds the path, [`UrdfError::detail`] the reason.
    Unreadable,
}

/// A rejected URDF file: what is wrong, where (the 1-based line of the
/// offending element; of `<robot>` for a requested link that is missing),
/// and which link or joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrdfError {
    /// What is wrong.
    pub kind: UrdfErrorKind,
    /// 1-based line number in the file.
    pub line: u32,
    /// What [`UrdfError::name`] names.
    pub subject: UrdfSubject,
    /// The link's or joint's name (or the parser's message).
    pub name: UrdfName,
}

impl UrdfError {
    /// What the message adds (empty if nothing): the joint type as written
    /// ([`UrdfErrorKind::UnknownJointType`]), the nearest link names,
    /// comma-separated ([`UrdfErrorKind::MissingLink`]). Stored with the
    /// name ([`UrdfName::detail`]) to keep the error small.
    pub fn detail(&self) -> &str {
        self.name.detail()
    }
}

impl fmt::Display for UrdfErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Xml => write!(f, "XML syntax error"),
            Self::NotRobot => write!(f, "the root element is not <robot>"),
            Self::MissingAttribute { element, attribute } => {
                write!(f, "<{element}> lacks the attribute `{attribute}`")
            }
            Self::DuplicateName => write!(f, "the name is used twice"),
            Self::MissingLink => write!(f, "no <link> has this name"),
            Self::MultipleParents => write!(f, "the link is the child of two joints"),
            Self::BrokenChain => write!(f, "the tip link is not below the base link"),
            Self::UnsupportedJoint { joint_type } => write!(
                f,
                "{joint_type} joints are unsupported on the chain (only revolute, continuous, fixed)"
            ),
            Self::UnknownJointType => write!(
                f,
                "unknown joint type (URDF's are revolute, continuous, prismatic, fixed, floating, planar; \
                 the chain may use revolute, continuous and fixed)"
            ),
            Self::WrongJointCount { found, expected } => write!(
                f,
                "found {found} moving joints on the chain, the arm type has {expected}"
            ),
            Self::ZeroAxis => write!(f, "the joint axis has zero length or a NaN entry"),
            Self::Malformed { attribute } => write!(f, "malformed number(s) in `{attribute}`"),
            Self::NonFinite { attribute } => write!(f, "NaN or infinite number in `{attribute}`"),
            Self::NegativeMass { mass } => write!(f, "negative mass {mass}"),
            Self::NotPositiveDefinite { minor } => {
                write!(f, "inertia is not positive definite (principal minor {minor:e})")
            }
            Self::TriangleInequality => {
                write!(f, "principal moments violate the triangle inequality")
            }
            Self::MimicJoint => write!(
                f,
                "a <mimic> joint is on the chain (its angle follows another joint's; the serial model has independent joints only)"
            ),
            Self::RangeTooWide { lower, upper } => write!(
                f,
                "the range [{lower}, {upper}] rad is wider than ±4π: degrees? URDF limits are in radians (a joint without limits is type=\"continuous\")"
            ),
            Self::LooksLikePath => write!(
                f,
                "this looks like a file path, not URDF text: read the file first, or use SerialArm::from_urdf_file"
            ),
            Self::Unreadable => write!(f, "the file cannot be read"),
        }
    }
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.subject == UrdfSubject::File {
            return match self.kind {
                UrdfErrorKind::Unreadable => write!(
                    f,
                    "URDF file `{}`: cannot be read: {}",
                    self.name,
                    self.detail()
                ),
                kind => write!(f, "URDF text `{}`: {kind}", self.name),
            };
        }
        write!(f, "URDF line {}: ", self.line)?;
        match self.subject {
            UrdfSubject::None => {}
            UrdfSubject::Link => write!(f, "link `{}`: ", self.name)?,
            UrdfSubject::Joint => write!(f, "joint `{}`: ", self.name)?,
            UrdfSubject::Parser => return write!(f, "{}: {}", self.kind, self.name),
            UrdfSubject::File => {}
        }
        match self.kind {
            UrdfErrorKind::UnknownJointType => write!(
                f,
                "unknown joint type `{}` (URDF's are revolute, continuous, prismatic, fixed, floating, planar; \
                 the chain may use revolute, continuous and fixed)",
                self.detail()
            ),
            UrdfErrorKind::MissingLink if !self.detail().is_empty() => write!(
                f,
                "no <link> has this name; the nearest: {}",
                self.detail()
            ),
            UrdfErrorKind::MimicJoint => write!(
                f,
                "{} (it mimics `{}`): refused; end the chain before it, or model the coupling yourself",
                self.kind,
                self.detail()
            ),
            kind => write!(f, "{kind}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for UrdfError {}
