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

use nalgebra::Vector3;

use super::error::UrdfName;
use super::spatial::{rz_t, ChainStep, Inertia, Placement};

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
/// chain link it hangs from ([`SerialArm::frozen_joints`](crate::robot::SerialArm::frozen_joints)). Up to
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
