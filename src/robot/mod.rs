//! Serial revolute arms: the model, kinematics and rigid-body dynamics.
//!
//! # Model and frames
//! Standard Denavit–Hartenberg: link `i` (1-based) carries frame `{i}`,
//! `T_{i−1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i)`, no joint offsets; joint `i`
//! turns about `ẑ_{i−1}`. Each link's centre of mass and its inertia about the
//! COM are expressed in its own DH frame `{i}`. The flange is frame `{N}`.
//! Gravity is `(0, 0, −9.81)` m/s² in the base frame `{0}`.
//!
//! # General joint model and URDF
//! An arm loaded by [`SerialArm::from_urdf`] (feature `urdf`) uses the
//! general model: each link's constant step between joint frames is any
//! rigid placement `(R_i, p_i)`, a constant base placement `B` leads from
//! the base frame to joint 1, and every joint turns about its frame's `ẑ`
//! (a URDF axis `a` is folded into the placements by a constant rotation
//! `R_a`, `R_a ẑ = a`). Pose and `J_b` are then those of the tip link's URDF
//! frame in the base link's URDF frame; gravity is `(0, 0, −9.81)` m/s² in
//! the base link's frame. Such an arm has no DH table
//! ([`SerialArm::dh_links`] is `None`), never uses the closed forms, and
//! carries the file's [`JointLimit`]s. The DH path keeps its exact twists
//! and its code: both geometries run the same recursions, monomorphised
//! (proofs-notes/dynamics.md §12).
//!
//! # Tool and payload
//! [`SerialArm::with_tool`] makes the tool centre point `g_flange · T` the
//! controlled frame of every kinematics method (`J_tcp = Ad_{T⁻¹} J_b`);
//! [`SerialArm::with_payload`] adds a rigid body, given in the flange frame,
//! to the last link's inertia, so every dynamics method includes it. Without
//! them every output is bit for bit the bare arm's. See [`tool`].
//!
//! # Methods
//! Kinematics: [`SerialArm::forward_kinematics`], [`SerialArm::body_jacobian`],
//! [`SerialArm::body_jacobian_dot`] and the combined passes
//! [`SerialArm::kinematics`] (pose and `J_b`) and
//! [`SerialArm::jacobian_and_derivative`] (`J_b` and `J̇_b`) and
//! [`SerialArm::kinematics_and_derivative`] (all three).
//! A control step that evaluates several quantities at one `q` can compute
//! the joint sines and cosines once ([`JointTrig`]) and call the `*_at`
//! variants ([`SerialArm::kinematics_at`], [`SerialArm::inverse_dynamics_ref_at`], …).
//! Dynamics, `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` with the Christoffel-consistent
//! `C` (`Ṁ = C + Cᵀ`): [`SerialArm::inverse_dynamics`],
//! [`SerialArm::mass_matrix`], [`SerialArm::coriolis_matrix`],
//! [`SerialArm::gravity`], [`SerialArm::inverse_dynamics_ref`] (the
//! Slotine–Li vector `M q̈_r + C q̇_r + G` in one pass),
//! [`SerialArm::forward_dynamics`], and the energies.
//!
//! # Bad input
//! The fast methods do not inspect their input: a NaN or infinite joint value
//! makes every output entry that depends on it NaN (never a wrong finite
//! number; entries that genuinely do not depend on the bad coordinate, such
//! as `M(q)`'s independence of `q₁`, may stay finite). They never panic.
//! [`SerialArm::check_state`] and [`SerialArm::forward_dynamics`] return a
//! [`RobotError`] for non-finite input instead.
//!
//! # Example
//! ```
//! use gic::robot::{JointTrig, SerialArm};
//! use gic::nalgebra::Vector6;
//!
//! let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
//! let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
//! let qd = Vector6::new(0.1, 0.0, -0.2, 0.3, 0.0, 0.1);
//! let (pose, jb) = arm.kinematics(&q);
//! let flange_twist = jb * qd; // [v; ω] of the flange, in the flange frame
//! assert!(pose.translation().norm() < 1.0 && flange_twist.norm() < 1.0);
//!
//! // τ = M q̈ + C q̇ + G, by the recursion or from the matrices.
//! let qdd = Vector6::repeat(0.5);
//! let tau = arm.inverse_dynamics(&q, &qd, &qdd);
//! let m = arm.mass_matrix(&q);
//! let c = arm.coriolis_matrix(&q, &qd);
//! assert!((tau - (m * qdd + c * qd + arm.gravity(&q))).amax() < 1e-12);
//!
//! // A control step: trigonometry once, then the pieces it needs.
//! let t = JointTrig::new(&q);
//! let (_pose, _jb, _jb_dot) = arm.kinematics_and_derivative_at(&t, &qd);
//! let _tau_r = arm.inverse_dynamics_ref_at(&t, &qd, &qd, &qdd);
//! assert!(arm.forward_dynamics(&q, &qd, &tau).is_ok());
//! ```
//!
//! # UR5e closed forms
//! When the DH geometry has the UR5e pattern (6 joints, `α = (π/2, 0, 0, π/2,
//! −π/2, 0)`, `a₁ = a₄ = a₅ = a₆ = 0`, `d₂ = d₃ = 0`; both presets do), the
//! constructor records it and pose and Jacobian use the closed forms of
//! [`ur5e`], which agree with the generic chain to ~1e−16.

// The recursions walk several per-joint arrays in step; index loops say so.
#![allow(clippy::needless_range_loop)]

mod dynamics;
mod error;
mod general;
mod kinematics;
pub(crate) mod spatial;
pub mod tool;
pub mod ur5e;
#[cfg(feature = "urdf")]
#[cfg_attr(docsrs, doc(cfg(feature = "urdf")))]
pub mod urdf;

use nalgebra::{Matrix3, SVector, Vector3};

pub use error::{
    LinkField, ModelError, PayloadDefect, RobotError, StateInput, UrdfError, UrdfErrorKind,
    UrdfName, UrdfSubject,
};
use general::GeneralChain;
pub use general::{FrozenJoints, JointLimit};
pub use kinematics::JointTrig;
use spatial::{DhGeom, Inertia};
pub use tool::Payload;
use tool::ToolFrame;
pub use ur5e::{DhParameter, NearMiss};
#[cfg(feature = "urdf")]
pub use urdf::{chain_ends, chain_names, moving_joint_count, ChainEnds, ChainNames};

/// Gravitational acceleration, m/s², acting along `−ẑ₀`.
pub const GRAVITY: f64 = 9.81;

/// One row of a link table: standard DH parameters and the link's inertial
/// parameters, COM and inertia expressed in the link's own DH frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhLink {
    /// Link length `a_i` (m).
    pub a: f64,
    /// Link offset `d_i` (m).
    pub d: f64,
    /// Link twist `α_i` (rad).
    pub alpha: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in frame `{i}` (m).
    pub com: Vector3<f64>,
    /// Inertia about the COM, axes of frame `{i}` (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl DhLink {
    /// A link from its DH row, mass, COM and the six inertia entries
    /// `(Ixx, Ixy, Ixz, Iyy, Iyz, Izz)` about the COM.
    pub fn new(a: f64, d: f64, alpha: f64, mass: f64, com: [f64; 3], inertia: [f64; 6]) -> Self {
        let [xx, xy, xz, yy, yz, zz] = inertia;
        Self {
            a,
            d,
            alpha,
            mass,
            com: Vector3::from(com),
            inertia: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }
}

/// A serial arm of `N` revolute joints (see the [module docs](self)),
/// optionally with a tool frame and a payload ([`tool`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SerialArm<const N: usize> {
    /// The DH table; all zeros for an arm on the general model.
    links: [DhLink; N],
    pub(crate) geom: Geometry<N>,
    pub(crate) body: [Inertia; N],
    pub(crate) armature: SVector<f64, N>,
    pub(crate) closed_form: Option<ur5e::Ur5eGeometry>,
    /// `Σ √(aᵢ² + dᵢ²)` (`+ |p_T|` with a tool), see
    /// [`SerialArm::characteristic_length`].
    pub(crate) length: f64,
    /// The TCP in the flange frame; `None` (the flange) costs nothing.
    pub(crate) tool: Option<ToolFrame>,
    /// The payload already folded into `body[N − 1]`, kept for the accessor.
    payload: Option<Payload>,
    /// Joint limits from a URDF file.
    limits: Option<[JointLimit; N]>,
    /// The URDF file's moving joints hanging from the chain, frozen at 0.
    frozen: general::FrozenJoints,
}

/// The constant geometry, chosen once at construction; every public call
/// matches it once and runs recursions monomorphised for it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Geometry<const N: usize> {
    /// Standard DH: `R_i = Rx(α_i)` (exact for `α ∈ {0, ±π/2}`),
    /// `p_i = (a_i, 0, d_i)`, identity base placement.
    Dh([DhGeom; N]),
    /// Any rigid placements and a base placement (`general`); built only
    /// by the URDF loader.
    #[cfg_attr(not(feature = "urdf"), allow(dead_code))]
    General(GeneralChain<N>),
}

impl<const N: usize> SerialArm<N> {
    /// A checked arm from a user link table.
    ///
    /// The UR5e closed forms are used when the table has their pattern
    /// exactly ([`SerialArm::uses_closed_form`]); a table that misses it
    /// only by rounding (an `α` within 1e−6 of `π/2` but not equal, say)
    /// gets the generic chain, and [`SerialArm::closed_form_near_miss`]
    /// names the offending entry.
    ///
    /// # Errors
    /// [`ModelError`] for a non-finite entry, a non-positive mass, a
    /// non-symmetric inertia (beyond `1e−12·‖I‖`), a non-positive-definite
    /// inertia, or principal moments violating the triangle inequality.
    pub fn new(links: [DhLink; N]) -> Result<Self, ModelError> {
        for (k, l) in links.iter().enumerate() {
            validate_link(k, l)?;
        }
        Ok(Self::from_table(links))
    }

    /// Builds without validation (the presets are validated by tests).
    fn from_table(links: [DhLink; N]) -> Self {
        let geom = core::array::from_fn(|k| DhGeom::new(links[k].a, links[k].d, links[k].alpha));
        let body = core::array::from_fn(|k| link_body(&geom[k], &links[k]));
        let closed_form = ur5e::Ur5eGeometry::detect(&links);
        let length = chain_length(&links);
        Self {
            links,
            geom: Geometry::Dh(geom),
            body,
            armature: SVector::zeros(),
            closed_form,
            length,
            tool: None,
            payload: None,
            limits: None,
            frozen: general::FrozenJoints::NONE,
        }
    }

    /// The same arm with joint armature `arm` (rotor inertia reflected through
    /// the gears, kg·m²) added to the diagonal of `M` and, consistently, to
    /// every dynamics method. Entries are taken as given; use
    /// [`SerialArm::try_with_armature`] to validate them.
    pub fn with_armature(mut self, arm: &SVector<f64, N>) -> Self {
        self.armature = *arm;
        self
    }

    /// [`SerialArm::with_armature`], rejecting non-finite or negative entries.
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] or [`ModelError::NegativeArmature`].
    pub fn try_with_armature(self, arm: &SVector<f64, N>) -> Result<Self, ModelError> {
        for (k, &x) in arm.iter().enumerate() {
            if !x.is_finite() {
                return Err(ModelError::NonFinite {
                    link: k,
                    field: LinkField::Armature,
                });
            }
            if x < 0.0 {
                return Err(ModelError::NegativeArmature { link: k, value: x });
            }
        }
        Ok(self.with_armature(arm))
    }

    /// The same arm with every link's mass and inertia multiplied by `k`
    /// (a model whose masses are off by a factor, for plant–model mismatch
    /// studies); the armature and any payload are unchanged.
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::Vector6;
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let heavy = SerialArm::ur5e().with_inertia_scale(1.2)?;
    /// let g = SerialArm::ur5e().gravity(&q);
    /// assert!((heavy.gravity(&q) - g * 1.2).amax() < 1e-12);
    /// assert!(SerialArm::ur5e().with_inertia_scale(0.0).is_err());
    /// # Ok::<(), gic::robot::ModelError>(())
    /// ```
    ///
    /// # Errors
    /// [`ModelError::NonPositiveMass`] (link 0) unless `k` is finite and > 0.
    pub fn with_inertia_scale(mut self, k: f64) -> Result<Self, ModelError> {
        if !(k.is_finite() && k > 0.0) {
            return Err(ModelError::NonPositiveMass { link: 0, mass: k });
        }
        for l in self.links.iter_mut() {
            l.mass *= k;
            l.inertia *= k;
        }
        if let Geometry::General(ch) = &mut self.geom {
            for i in 0..N {
                let b = ch.bare[i];
                ch.bare[i] = Inertia {
                    m: b.m * k,
                    h: b.h * k,
                    i: b.i * k,
                };
            }
        }
        self.body = core::array::from_fn(|i| self.bare_body(i));
        match self.payload {
            Some(p) => self.with_payload(p.mass, p.com, p.inertia),
            None => Ok(self),
        }
    }

    /// The link table (without any payload: see [`SerialArm::payload`]).
    ///
    /// An arm on the general joint model ([`SerialArm::from_urdf`]) has no
    /// DH table: this returns a table of zeros (all `a`, `d`, `α`, masses,
    /// centres of mass and inertias 0) for it, never a made-up geometry.
    /// [`SerialArm::dh_links`] says which case holds.
    pub fn links(&self) -> &[DhLink; N] {
        &self.links
    }

    /// The DH table, or `None` for an arm on the general joint model (one
    /// loaded by [`SerialArm::from_urdf`]).
    pub fn dh_links(&self) -> Option<&[DhLink; N]> {
        match self.geom {
            Geometry::Dh(_) => Some(&self.links),
            Geometry::General(_) => None,
        }
    }

    /// `ℓ` without a tool: `Σᵢ √(aᵢ² + dᵢ²)` or `|p_B| + Σᵢ |pᵢ|`.
    pub(crate) fn bare_length(&self) -> f64 {
        match &self.geom {
            Geometry::Dh(_) => chain_length(&self.links),
            Geometry::General(ch) => ch.length(),
        }
    }

    /// Link `k`'s inertia in `J_k` without any payload.
    pub(crate) fn bare_body(&self, k: usize) -> Inertia {
        match &self.geom {
            Geometry::Dh(g) => link_body(&g[k], &self.links[k]),
            Geometry::General(ch) => ch.bare[k],
        }
    }

    /// The joint armature added to `M`'s diagonal.
    pub fn armature(&self) -> &SVector<f64, N> {
        &self.armature
    }

    /// The same arm with the closed-form path switched off, so pose and
    /// Jacobian come from the generic DH chain (for cross-checks).
    pub fn without_closed_form(mut self) -> Self {
        self.closed_form = None;
        self
    }

    /// The arm's characteristic length `ℓ = Σᵢ √(aᵢ² + dᵢ²)` (m): the
    /// length of the DH chain's common normals and offsets, an upper bound on
    /// the flange's distance from the base origin (1.312 m for the UR5e).
    /// With a tool `T = (R_T, p_T)` it is `Σᵢ √(aᵢ² + dᵢ²) + |p_T|`, an upper
    /// bound on the TCP's distance. Scales the translation rows of `J_b` to
    /// make conditioning measures dimensionless. Positive for any arm whose
    /// links are not all at the origin.
    ///
    /// For an arm on the general joint model ([`SerialArm::from_urdf`]) it
    /// is `|p_B| + Σᵢ |pᵢ|` (`+ |p_T|` with a tool), the lengths of the base
    /// placement's and every link step's offsets: again an upper bound on
    /// the tip's (TCP's) distance from the base origin.
    pub fn characteristic_length(&self) -> f64 {
        self.length
    }

    /// Whether pose and Jacobian use the UR5e closed forms of [`ur5e`].
    pub fn uses_closed_form(&self) -> bool {
        self.closed_form.is_some()
    }

    /// A table that misses the UR5e closed forms' pattern only by rounding:
    /// `Some` when the fast path is not in use although every constrained
    /// entry (the six `α`, `a₁, a₄, a₅, a₆` and `d₂, d₃`) is within
    /// [`ur5e::NEAR_MISS_TOLERANCE`] (1e−6) of its pattern value, naming the
    /// first entry that is not exact (link, parameter, value, pattern value).
    /// Snap that entry to the pattern value to get the fast path. `None`
    /// when the fast path is in use, when the table is far from the
    /// pattern, and after [`SerialArm::without_closed_form`] on an exact
    /// table (the path was switched off on purpose).
    ///
    /// ```
    /// use gic::robot::{DhParameter, SerialArm};
    /// let mut t = *SerialArm::ur5e().links();
    /// t[3].alpha = 1.5707963; // π/2 misrounded to 8 digits
    /// let arm = SerialArm::new(t).unwrap();
    /// assert!(!arm.uses_closed_form());
    /// let miss = arm.closed_form_near_miss().unwrap();
    /// assert_eq!((miss.link, miss.parameter), (3, DhParameter::Alpha));
    /// assert!(SerialArm::ur5e().closed_form_near_miss().is_none());
    /// ```
    pub fn closed_form_near_miss(&self) -> Option<NearMiss> {
        match (&self.closed_form, &self.geom) {
            (None, Geometry::Dh(_)) => ur5e::Ur5eGeometry::near_miss(&self.links),
            _ => None,
        }
    }

    /// Checks that `q` and `q̇` are finite.
    ///
    /// # Errors
    /// [`RobotError::NonFinite`] naming the first bad entry.
    pub fn check_state(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Result<(), RobotError> {
        check_finite(q, StateInput::Position)?;
        check_finite(qd, StateInput::Velocity)
    }
}

/// Runs `f` in a function of its own: the general-geometry arms of the
/// per-call dispatch go through it, so that the DH path's callers compile
/// to the code they had before the general model existed (inlined beside
/// it, the general recursions cost the DH path up to 2% in instructions).
#[inline(never)]
pub(crate) fn out_of_line<R>(f: impl FnOnce() -> R) -> R {
    f()
}

pub(crate) fn check_finite<const N: usize>(
    x: &SVector<f64, N>,
    input: StateInput,
) -> Result<(), RobotError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(joint) => Err(RobotError::NonFinite { input, joint }),
        None => Ok(()),
    }
}

/// `Σᵢ √(aᵢ² + dᵢ²)`.
pub(crate) fn chain_length<const N: usize>(links: &[DhLink; N]) -> f64 {
    links.iter().map(|l| libm::hypot(l.a, l.d)).sum()
}

/// Link `k`'s inertia in joint frame `J_k` about `O_{k−1}` (no payload).
pub(crate) fn link_body(g: &DhGeom, l: &DhLink) -> Inertia {
    // Symmetrise so the recursions see an exactly symmetric tensor.
    let ic = (l.inertia + l.inertia.transpose()) * 0.5;
    g.body_in_joint_frame(l.mass, &l.com, &ic)
}

fn validate_link(k: usize, l: &DhLink) -> Result<(), ModelError> {
    let nf = |field| ModelError::NonFinite { link: k, field };
    if !(l.a.is_finite() && l.d.is_finite() && l.alpha.is_finite()) {
        return Err(nf(LinkField::Dh));
    }
    if !l.mass.is_finite() {
        return Err(nf(LinkField::Mass));
    }
    if !l.com.iter().all(|x| x.is_finite()) {
        return Err(nf(LinkField::Com));
    }
    if !l.inertia.iter().all(|x| x.is_finite()) {
        return Err(nf(LinkField::Inertia));
    }
    if l.mass <= 0.0 {
        return Err(ModelError::NonPositiveMass {
            link: k,
            mass: l.mass,
        });
    }
    let i = &l.inertia;
    let asym = (i - i.transpose()).amax();
    if asym > 1e-12 * i.amax() {
        return Err(ModelError::NonSymmetricInertia {
            link: k,
            asymmetry: asym,
        });
    }
    // Sylvester's criterion on the leading minors.
    let m1 = i[(0, 0)];
    let m2 = m1 * i[(1, 1)] - i[(0, 1)] * i[(1, 0)];
    let m3 = i.determinant();
    for minor in [m1, m2, m3] {
        if minor <= 0.0 {
            return Err(ModelError::NotPositiveDefinite { link: k, minor });
        }
    }
    if !satisfies_triangle_inequality(i) {
        return Err(ModelError::TriangleInequality { link: k });
    }
    Ok(())
}

/// Triangle inequality on the principal moments, `λ_i + λ_j ≥ λ_k`, is
/// `tr I / 2 ≥ λ_max`, i.e. `(tr I / 2)·𝟙 − I` (the tensor Σ m x xᵀ of a
/// real mass distribution) is positive semidefinite: test all its
/// principal minors, with a relative tolerance for thin rods.
pub(crate) fn satisfies_triangle_inequality(i: &Matrix3<f64>) -> bool {
    let t = i.trace();
    let p = Matrix3::identity() * (0.5 * t) - i;
    let minor2 = |a: usize, b: usize| p[(a, a)] * p[(b, b)] - p[(a, b)] * p[(b, a)];
    // Rounding scales with the minor's degree: t, t², t³.
    let eps = 1e-12;
    let bad1 = (0..3).any(|a| p[(a, a)] < -eps * t);
    let bad2 = [(0, 1), (0, 2), (1, 2)]
        .iter()
        .any(|&(a, b)| minor2(a, b) < -eps * t * t);
    let bad3 = p.determinant() < -eps * t * t * t;
    !(bad1 || bad2 || bad3)
}

impl SerialArm<6> {
    /// The official UR5e (REFERENCE §3): Universal Robots' DH table, masses and
    /// centres of mass, CAD inertia tensors; no armature. Closed-loop runs
    /// usually add `with_armature(&Vector6::repeat(0.1))`.
    pub fn ur5e() -> Self {
        use core::f64::consts::FRAC_PI_2 as H;
        Self::from_table([
            DhLink::new(
                0.0,
                0.1625,
                H,
                3.761,
                [0.0, -0.02561, 0.00193],
                [
                    0.00700210,
                    0.00000073,
                    -0.00001053,
                    0.00648091,
                    0.00049994,
                    0.00657286,
                ],
            ),
            DhLink::new(
                -0.425,
                0.0,
                0.0,
                8.058,
                [0.2125, 0.0, 0.11336],
                [
                    0.01505885,
                    -0.00005400,
                    0.00000563,
                    0.33388086,
                    -0.00000181,
                    0.33247207,
                ],
            ),
            DhLink::new(
                -0.3922,
                0.0,
                0.0,
                2.846,
                [0.15, 0.0, 0.0265],
                [
                    0.00399632,
                    -0.00001365,
                    0.00137272,
                    0.07879254,
                    -0.00000660,
                    0.07848510,
                ],
            ),
            DhLink::new(
                0.0,
                0.1333,
                H,
                1.37,
                [0.0, -0.0018, 0.01634],
                [
                    0.00165491,
                    -0.00000282,
                    -0.00000438,
                    0.00135962,
                    0.00010157,
                    0.00126279,
                ],
            ),
            DhLink::new(
                0.0,
                0.0997,
                -H,
                1.3,
                [0.0, 0.0018, 0.01634],
                [
                    0.00135617,
                    -0.00000274,
                    0.00000444,
                    0.00127827,
                    -0.00005048,
                    0.00096614,
                ],
            ),
            DhLink::new(
                0.0,
                0.0996,
                0.0,
                0.365,
                [0.0, 0.0, -0.001159],
                [
                    0.00018694,
                    0.00000006,
                    -0.00000017,
                    0.00018908,
                    -0.00000092,
                    0.00025756,
                ],
            ),
        ])
    }

    /// The UR5e model behind the paper's published figures (REFERENCE §4),
    /// exactly as the authors printed it: diagonal inertias, no armature.
    ///
    /// **Known slip, reproduced on purpose:** link 3 carries link 1's mass
    /// (3.7 kg) and centre of mass `(0, −0.02561, 0.00193)`; the intended
    /// values were 2.33 kg and `(0.196, 0, 0.0265)`. Use this preset only to
    /// reproduce the paper's numbers; use [`SerialArm::ur5e`] otherwise.
    pub fn ur5e_seo2024() -> Self {
        use core::f64::consts::FRAC_PI_2 as H;
        let diag = |x: f64, y: f64, z: f64| [x, 0.0, 0.0, y, 0.0, z];
        Self::from_table([
            DhLink::new(
                0.0,
                0.163,
                H,
                3.7,
                [0.0, -0.02561, 0.00193],
                diag(0.010267, 0.00660, 0.010267),
            ),
            DhLink::new(
                -0.425,
                0.0,
                0.0,
                8.393,
                [0.2125, 0.0, 0.11336],
                diag(0.0151, 0.8849, 0.8849),
            ),
            DhLink::new(
                -0.39225,
                0.0,
                0.0,
                3.7,
                [0.0, -0.02561, 0.00193],
                diag(0.004095, 0.1916, 0.1916),
            ),
            DhLink::new(
                0.0,
                0.134,
                H,
                1.219,
                [0.0, -0.0018, 0.01634],
                diag(0.1112, 0.2194, 0.1112),
            ),
            DhLink::new(
                0.0,
                0.1,
                -H,
                1.219,
                [0.0, -0.0018, 0.01634],
                diag(0.1112, 0.2194, 0.1112),
            ),
            DhLink::new(
                0.0,
                0.0771,
                0.0,
                0.1889,
                [0.0, 0.0, -0.001159],
                diag(0.0171, 0.0171, 0.0338),
            ),
        ])
    }
}
