//! The arm a URDF file builds: [`SerialArm`]'s constructor on the general
//! joint model ([`GeneralChain`]) and the joint limits the file gives. Apart
//! from the chain's geometry (`general.rs`) so that the geometry, which the
//! arm's type holds, imports nothing of the arm.

use nalgebra::{SVector, Vector3};

use super::general::{FrozenJoints, GeneralChain, JointLimit};
use super::spatial::{ChainStep, Inertia, Placement};
use super::{DhLink, Geometry, SerialArm};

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
