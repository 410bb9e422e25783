//! One row of a link table ([`DhLink`]): a leaf below the arm, which holds
//! the table, and the UR5e closed forms, which read it.

use nalgebra::{Matrix3, Vector3};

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
