//! What is mounted on the flange: a tool frame (the tool centre point, TCP)
//! and a rigid payload.
//!
//! # Tool frame
//! The tool is a constant pose `T = (R_T, p_T)` of the TCP frame in the
//! flange frame `{N}`. With a tool set, the controlled frame is the TCP,
//! `g_tcp(q) = g_flange(q) · T`, and every kinematics method returns the
//! TCP's pose and its body Jacobian (rows `[v; ω]` of the TCP, in the TCP
//! frame):
//!
//! `J_tcp = Ad_{T⁻¹} J_flange`, column by column
//! `v' = R_Tᵀ(v + ω × p_T)`, `ω' = R_Tᵀ ω`,
//!
//! and `J̇_tcp = Ad_{T⁻¹} J̇_flange` (`T` is constant). The bracket formula
//! `J̇_i = ad_{J_i} Σ_{j>i} J_j q̇_j` holds for the TCP columns too (`Ad` is
//! a Lie-algebra automorphism), so `J̇_tcp` is computed from `J_tcp` the same
//! way. A tool is massless: the dynamics do not change (mount its mass as a
//! [payload](super::SerialArm::with_payload)).
//!
//! # Payload
//! A rigid body of mass `m` (kg), centre of mass `c` in the **flange** frame
//! `{N}` (m) and inertia `I_c` about its own centre of mass, in the flange
//! frame's axes (kg·m²). It is fixed to the last link, so its spatial
//! inertia is added to link `N`'s (the rigid-body composition rule: spatial
//! inertias about one point add; about the link's frame origin each is
//! `I_c + m(|c|²𝟙 − c cᵀ)` by the parallel-axis theorem). The flange frame
//! is used whether or not a tool is set, so the order of
//! [`with_tool`](super::SerialArm::with_tool) and
//! [`with_payload`](super::SerialArm::with_payload) does not matter. For a
//! payload described in the tool frame, `c_flange = R_T c_tool + p_T` and
//! `I_flange = R_T I_tool R_Tᵀ`.

use nalgebra::{Matrix3, Vector3};

use super::error::{LinkField, ModelError, PayloadDefect};
pub use super::mounted::Payload;
use super::mounted::ToolFrame;
use super::spatial::Step;
use super::{Geometry, SerialArm};
use crate::se3::Pose;

/// # Tool and payload
impl<const N: usize> SerialArm<N> {
    /// The same arm controlled at the tool centre point `g_tcp = g_flange · T`
    /// (`tool` = the TCP's pose in the flange frame; see [`tool`](self)).
    /// Replaces any earlier tool; `Pose::identity()` gives the flange again
    /// bit for bit (an identity tool is stored as no tool).
    ///
    /// `forward_kinematics`, `body_jacobian`, `body_jacobian_dot`,
    /// `kinematics*`, `jacobian_and_derivative` and their `*_at` variants
    /// all refer to the TCP; the dynamics are unchanged (a tool is
    /// massless). [`SerialArm::characteristic_length`] grows by `|p_T|`.
    /// The pose is taken as given; [`SerialArm::try_with_tool`] checks it.
    pub fn with_tool(mut self, tool: Pose) -> Self {
        let bare = self.bare_length();
        if tool == Pose::identity() {
            self.tool = None;
            self.length = bare;
        } else {
            self.tool = Some(ToolFrame::new(tool));
            self.length = bare + tool.translation().norm();
        }
        self
    }

    /// [`SerialArm::with_tool`], rejecting a pose that is not a rigid
    /// transformation.
    ///
    /// # Errors
    /// [`ModelError::InvalidTool`]: a NaN or infinite entry, then
    /// `‖RᵀR − I‖_F > 1e−6` (carrying the deviation), then `det R < 0`
    /// (carrying the determinant), exactly as
    /// [`Pose::from_homogeneous`] checks.
    pub fn try_with_tool(self, tool: Pose) -> Result<Self, ModelError> {
        match Pose::from_homogeneous(&tool.to_homogeneous()) {
            Ok(_) => Ok(self.with_tool(tool)),
            Err(reason) => Err(ModelError::InvalidTool { reason }),
        }
    }

    /// The tool pose in the flange frame, or `None` when the controlled
    /// frame is the flange.
    pub fn tool(&self) -> Option<&Pose> {
        self.tool.as_ref().map(|t| &t.pose)
    }

    /// The same arm carrying a rigid payload on its last link: mass `mass`
    /// (kg), centre of mass `com` in the **flange** frame `{N}` (m, also
    /// when a tool is set), inertia `inertia` about that centre of mass in
    /// flange-frame axes (kg·m²). Its spatial inertia is added to link `N`'s
    /// (parallel-axis theorem; see [`tool`](self)), so every dynamics
    /// method and the energies include it; kinematics are unchanged.
    /// Replaces any earlier payload; [`SerialArm::links`] keeps the bare
    /// table. For `N = 0` (no link to carry it) the payload is recorded and
    /// has no effect.
    ///
    /// # Errors
    /// [`ModelError::InvalidPayload`], checked in this order: a non-finite
    /// mass, COM or inertia entry ([`PayloadDefect::NonFinite`]), a negative
    /// mass, an asymmetric inertia (beyond `1e−12·‖I‖`), a negative
    /// principal minor (not positive semidefinite), the triangle inequality
    /// violated, a zero mass with a non-zero inertia.
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::{Matrix3, Vector3, Vector6};
    /// // A 1.2 kg gripper, COM 6 cm out along the flange axis.
    /// let bare = SerialArm::ur5e();
    /// let arm = bare
    ///     .clone()
    ///     .with_payload(1.2, Vector3::new(0.0, 0.0, 0.06), Matrix3::identity() * 1e-3)
    ///     .unwrap();
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// assert!(arm.gravity(&q)[1] < bare.gravity(&q)[1]);
    /// assert!(bare.with_payload(-1.0, Vector3::zeros(), Matrix3::zeros()).is_err());
    /// ```
    pub fn with_payload(
        mut self,
        mass: f64,
        com: Vector3<f64>,
        inertia: Matrix3<f64>,
    ) -> Result<Self, ModelError> {
        validate_payload(mass, &com, &inertia)
            .map_err(|reason| ModelError::InvalidPayload { reason })?;
        let inertia = (inertia + inertia.transpose()) * 0.5;
        if let Some(last) = N.checked_sub(1) {
            let added = match &self.geom {
                Geometry::Dh(g) => g[last].body_in_joint_frame(mass, &com, &inertia),
                Geometry::General(ch) => ch.steps[last].body_in_joint_frame(mass, &com, &inertia),
            };
            self.body[last] = self.bare_body(last).add(&added);
        }
        self.payload = Some(Payload { mass, com, inertia });
        Ok(self)
    }

    /// The payload on the last link, if any.
    pub fn payload(&self) -> Option<&Payload> {
        self.payload.as_ref()
    }
}

fn validate_payload(
    mass: f64,
    com: &Vector3<f64>,
    inertia: &Matrix3<f64>,
) -> Result<(), PayloadDefect> {
    let nf = |field| PayloadDefect::NonFinite { field };
    if !mass.is_finite() {
        return Err(nf(LinkField::Mass));
    }
    if !com.iter().all(|x| x.is_finite()) {
        return Err(nf(LinkField::Com));
    }
    if !inertia.iter().all(|x| x.is_finite()) {
        return Err(nf(LinkField::Inertia));
    }
    if mass < 0.0 {
        return Err(PayloadDefect::NegativeMass { mass });
    }
    let scale = inertia.amax();
    let asym = (inertia - inertia.transpose()).amax();
    if asym > 1e-12 * scale {
        return Err(PayloadDefect::NonSymmetricInertia { asymmetry: asym });
    }
    let i = (inertia + inertia.transpose()) * 0.5;
    // Positive semidefinite: every principal minor (not only the leading
    // ones, which suffice only for definiteness) is ≥ 0 up to rounding,
    // which scales with the minor's degree.
    let eps = 1e-12;
    let (t1, t2, t3) = (
        eps * scale,
        eps * scale * scale,
        eps * scale * scale * scale,
    );
    let minor2 = |a: usize, b: usize| i[(a, a)] * i[(b, b)] - i[(a, b)] * i[(b, a)];
    let minors = [
        (i[(0, 0)], t1),
        (i[(1, 1)], t1),
        (i[(2, 2)], t1),
        (minor2(0, 1), t2),
        (minor2(0, 2), t2),
        (minor2(1, 2), t2),
        (i.determinant(), t3),
    ];
    if let Some(&(minor, _)) = minors.iter().find(|&&(m, tol)| m < -tol) {
        return Err(PayloadDefect::NotPositiveSemidefinite { minor });
    }
    if !super::satisfies_triangle_inequality(&i) {
        return Err(PayloadDefect::TriangleInequality);
    }
    if mass == 0.0 && scale != 0.0 {
        return Err(PayloadDefect::InertiaWithoutMass);
    }
    Ok(())
}
