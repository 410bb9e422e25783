//! The general joint model: every link's constant step `J_i → J_{i+1}`
//! (pre-rotation) is an arbitrary rigid placement `(R_i, p_i)`, the base
//! frame reaches `J_1` (pre-rotation) through a constant base placement
//! `B = (R_B, p_B)`, and every joint still turns about its frame's `ẑ`.
//! Standard DH is the special case `R_i = Rx(α_i)`, `p_i = (a_i, 0, d_i)`,
//! `B = 𝟙`, and keeps its own exact, faster representation ([`DhGeom`]).
//!
//! Joint frames: `J_1 = B · Rz(q_1)`, `J_{i+1} = J_i · (R_i, p_i) · Rz(q_{i+1})`,
//! tip (flange) frame `= J_N · (R_N, p_N)`. Link `i`'s inertia is stored
//! in `J_i` about its origin. Gravity `(0, 0, −9.81)` acts in the base
//! frame, so in `J_1` the upward base acceleration is
//! `g Rz(q_1)ᵀ R_Bᵀ ẑ`: unlike the DH path, the dynamics read `q_1`'s
//! trigonometry and form link 1's wrench (proofs-notes/dynamics.md,
//! "General joint placement").
//!
//! [`DhGeom`]: super::spatial::DhGeom

use nalgebra::{SVector, Vector3};

use super::error::UrdfName;
use super::spatial::{rz_t, ChainStep, Inertia, Placement};
use super::{DhLink, Geometry, SerialArm};

/// One joint's limits, as a URDF `<limit>` element gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Position bounds `(lower, upper)` (rad); `None` for a continuous
    /// joint (no position limit).
    pub position: Option<(f64, f64)>,
    /// Speed bound `|q̇| ≤ velocity` (rad/s); `f64::INFINITY` when the
    /// file gives none.
    pub velocity: f64,
    /// Torque bound `|τ| ≤ effort` (N·m); `f64::INFINITY` when the file
    /// gives none.
    pub effort: f64,
}

/// The moving joints of a URDF file that are not on the loaded chain but
/// hang from it (side branches such as fingers, and joints below the tip):
/// the loader freezes each at `q = 0` and lumps what hangs from it into the
/// chain link it hangs from ([`SerialArm::frozen_joints`]). Up to
/// [`FrozenJoints::CAPACITY`] names are kept (stored inline, no allocation);
/// [`FrozenJoints::count`] is the full number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrozenJoints {
    names: [UrdfName; FrozenJoints::CAPACITY],
    stored: usize,
    count: usize,
}

impl FrozenJoints {
    /// How many names are kept.
    pub const CAPACITY: usize = 8;

    pub(crate) const NONE: Self = Self {
        names: [UrdfName::EMPTY; Self::CAPACITY],
        stored: 0,
        count: 0,
    };

    #[cfg_attr(not(feature = "urdf"), allow(dead_code))]
    pub(crate) fn push(&mut self, name: &str) {
        if self.stored < Self::CAPACITY {
            self.names[self.stored] = UrdfName::new(name);
            self.stored += 1;
        }
        self.count += 1;
    }

    /// The number of frozen joints (0 for an arm not read from a URDF file).
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether no joint was frozen.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The first [`FrozenJoints::CAPACITY`] frozen joints' names, in file order.
    pub fn names(&self) -> &[UrdfName] {
        &self.names[..self.stored]
    }
}

/// The general chain's constant geometry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GeneralChain<const N: usize> {
    /// Step `i`: `J_i → J_{i+1}` pre-rotation (the last: `J_N` → tip),
    /// its rotation classified for the recursions.
    pub steps: [ChainStep; N],
    /// Base frame ← `J_1` pre-rotation.
    pub base: Placement,
    /// `R_Bᵀ ẑ`: the world vertical in `J_1`'s pre-rotation frame.
    pub up: Vector3<f64>,
    /// Link inertias in `J_i` without any payload.
    pub bare: [Inertia; N],
}

impl<const N: usize> GeneralChain<N> {
    /// The upward base acceleration `g Rz(q_1)ᵀ R_Bᵀ ẑ` in `J_1`.
    #[inline(always)]
    pub fn gravity_j1(&self, cs: &[(f64, f64); N], g: f64) -> Vector3<f64> {
        let (c, s) = cs.first().copied().unwrap_or((1.0, 0.0));
        rz_t(c, s, &self.up) * g
    }

    /// `R_Bᵀẑ = ẑ` exactly: `J_1`'s `ẑ` is the world vertical, so gravity
    /// in `J_1` is `(0, 0, g)` for every `q₁` and the dynamics may take the
    /// DH path's link-1 shortcuts (`dynamics.rs`, `backward`).
    #[inline(always)]
    pub fn vertical(&self) -> bool {
        self.up == Vector3::z()
    }

    /// `|p_B| + Σ |p_i|`: an upper bound on the tip's distance from the
    /// base origin (rotations keep lengths; the triangle inequality).
    pub fn length(&self) -> f64 {
        self.base.p.norm() + self.steps.iter().map(|s| s.p.norm()).sum::<f64>()
    }
}

impl<const N: usize> SerialArm<N> {
    /// An arm on the general joint model from its base placement, steps
    /// and link inertias (in `J_i` about its origin), taken as validated.
    #[cfg_attr(not(feature = "urdf"), allow(dead_code))]
    pub(crate) fn from_general(
        base: Placement,
        steps: [Placement; N],
        body: [Inertia; N],
        limits: Option<[JointLimit; N]>,
        frozen: FrozenJoints,
    ) -> Self {
        let chain = GeneralChain {
            steps: steps.map(|s| ChainStep::new(&s)),
            base,
            up: base.r.tr_mul(&Vector3::z()),
            bare: body,
        };
        let length = chain.length();
        Self {
            links: [DhLink::new(0.0, 0.0, 0.0, 0.0, [0.0; 3], [0.0; 6]); N],
            geom: Geometry::General(chain),
            body,
            armature: SVector::zeros(),
            closed_form: None,
            length,
            tool: None,
            payload: None,
            limits,
            frozen,
        }
    }

    /// The joint limits read from a URDF file ([`SerialArm::from_urdf`]),
    /// or `None` for an arm built from a DH table. To feed the safety
    /// layer, use [`SerialArm::limit_arrays`].
    pub fn joint_limits(&self) -> Option<&[JointLimit; N]> {
        self.limits.as_ref()
    }

    /// The moving joints of the URDF file that hang from the chain but are
    /// not on it (a gripper's fingers, say): frozen at `q = 0`, their links
    /// lumped into the chain link they hang from. Empty for an arm built
    /// from a DH table.
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// let xml = include_str!("../../tests/data/panda.urdf");
    /// let arm = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
    /// let names: Vec<&str> = arm.frozen_joints().names().iter().map(|n| n.as_str()).collect();
    /// assert_eq!(names, ["panda_finger_joint1", "panda_finger_joint2"]);
    /// ```
    pub fn frozen_joints(&self) -> &FrozenJoints {
        &self.frozen
    }

    /// The joint limits as plain arrays `(lower, upper, velocity, effort)`
    /// (rad, rad, rad/s, N·m); a continuous joint's position bounds are
    /// `(−∞, +∞)`, a missing velocity or effort `+∞`. `None` without URDF
    /// limits. For the safety layer (6 joints), `effort` and `velocity` are
    /// `Limits::new`'s torque and joint-speed bounds:
    ///
    /// ```
    /// use gic::control::Limits;
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::Vector6;
    /// let xml = include_str!("../../tests/data/ur5e_dh.urdf");
    /// let arm = SerialArm::<6>::from_urdf(xml, "base", "flange").unwrap();
    /// let (_lower, _upper, velocity, effort) = arm.limit_arrays().unwrap();
    /// let limits = Limits::new(Vector6::from(effort), Vector6::from(velocity)).unwrap();
    /// assert_eq!(limits.torque()[3], 28.0);
    /// ```
    #[allow(clippy::type_complexity)]
    pub fn limit_arrays(&self) -> Option<([f64; N], [f64; N], [f64; N], [f64; N])> {
        let l = self.limits.as_ref()?;
        let pos = |k: usize| l[k].position.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        Some((
            core::array::from_fn(|k| pos(k).0),
            core::array::from_fn(|k| pos(k).1),
            core::array::from_fn(|k| l[k].velocity),
            core::array::from_fn(|k| l[k].effort),
        ))
    }
}
