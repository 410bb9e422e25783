//! What a [`SafeController`] holds (its controller, limits, period, tank),
//! and resetting it or changing its gains at run time.

use super::{layer, Limits, RobotGravity, SafeController};
use crate::control::error::ControlError;
use crate::control::law::Controller;

impl<const N: usize> SafeController<N> {
    /// # Accessors
    ///
    /// The wrapped controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Which gravity the robot adds ([`SafeController::with_robot_gravity`]).
    pub fn robot_gravity(&self) -> RobotGravity {
        self.robot_gravity
    }

    /// The limits.
    pub fn limits(&self) -> &Limits<N> {
        &self.limits
    }

    /// The control period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The saturation energy (J) of the passive fallback's potential: below
    /// it `Φ = P`.
    pub fn saturation_energy(&self) -> f64 {
        self.saturation.energy()
    }

    /// The constant stiffness scale `c`.
    pub fn stiffness_scale(&self) -> f64 {
        self.stiffness_scale
    }

    /// The tank reserve (J).
    pub fn tank_reserve(&self) -> f64 {
        self.reserve
    }

    /// The tank's content `F` (J) carried to the next step; `None` before
    /// the first (a full tank).
    pub fn tank_content(&self) -> Option<f64> {
        self.tank
    }

    /// Forget the previous torque and the tank: the next step starts afresh
    /// (rate limit from the [`InitialTorque`](super::InitialTorque), a full tank).
    pub fn reset(&mut self) {
        self.previous = None;
        self.tank = None;
        self.applied = None;
        // A full tank again: pending gains are taken whole.
        if let Some(gc) = self.gains.take() {
            if let Some(s) = self.with_law(gc.to) {
                *self = s;
            }
        }
    }

    /// Change the gains at run time (issue 23.2): from the next
    /// [`SafeController::step`], the applied stiffness and damping move
    /// from the present ones toward `controller`'s, keeping the tank and the
    /// previous torque (no restart, no bump). The energy the change injects
    /// at the current state, `c·(P_new − P_old)`, is paid from the tank; what
    /// the tank cannot pay yet is applied at the following steps as the
    /// damping refills it (module `change`, `proofs-notes/safety.md` §16):
    /// [`SafeStep::stiffness`](super::SafeStep::stiffness) and [`SafeStep::requested_stiffness`](super::SafeStep::requested_stiffness) show
    /// the progress, [`SafeStep::change_pending`](super::SafeStep::change_pending) that it is not done.
    /// Softer gains are applied at once (they release energy). The gains
    /// move on the segment `(1 − t)K_old + tK_new` (`K_d` too; both ends
    /// positive definite, so every point is); a potential of another kind
    /// is switched whole when the tank can pay it. The other settings of
    /// `controller` (singularity fallback, conditioning threshold,
    /// null-space damping) apply at once. [`SafeController::new`]'s
    /// stiffness scale `c` is kept: check a much stiffer law with `new` on
    /// the arm first. Before the first step, or after
    /// [`SafeController::reset`], the gains are taken whole. Allocates
    /// nothing.
    ///
    /// ```
    /// use gic::control::{Controller, Desired, Limits, Potential, SafeController};
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::{Matrix3, Matrix6, Vector6};
    ///
    /// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    /// let law = |k: f64| Controller::new(
    ///     Potential::lie_group(Matrix3::identity() * k, Matrix3::identity() * 10.0),
    ///     Matrix6::identity() * 40.0,
    /// );
    /// let mut safe = SafeController::new(law(100.0)?, Limits::ur5e(), 0.002, &arm)?;
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let g = arm.forward_kinematics(&q);
    /// let target = Desired::at_rest(gic::se3::Pose::new(*g.rotation(), g.translation() + gic::nalgebra::Vector3::new(0.0, 0.0, 0.01)));
    /// safe.step(&arm, &q, &Vector6::zeros(), &target)?;
    /// safe.set_controller(law(1000.0)?)?;
    /// let step = safe.step(&arm, &q, &Vector6::zeros(), &target)?;
    /// // 1 cm from the target: ½·900·0.01² = 0.045 J, paid at once.
    /// assert!((step.change_energy - 0.045).abs() < 1e-3);
    /// assert_eq!(step.stiffness, step.requested_stiffness);
    /// assert!(!step.change_pending);
    /// # Ok::<(), gic::control::ControlError>(())
    /// ```
    ///
    /// # Errors
    /// [`ControlError::BadGain`] ([`Gain::Kd`](crate::control::Gain::Kd)) if `K_d`
    /// does not factor (never for a [`Controller::new`] one); the layer is
    /// then unchanged.
    pub fn set_controller(&mut self, controller: Controller) -> Result<(), ControlError> {
        let Some(whole) = self.with_law(controller) else {
            return Err(ControlError::BadGain {
                gain: crate::control::Gain::Kd,
                defect: crate::control::GainDefect::NotPositive {
                    lambda_min: crate::control::error::lambda_min(controller.kd()),
                    semidefinite: false,
                },
            });
        };
        if self.tank.is_none() {
            *self = whole;
            self.gains = None;
        } else {
            self.gains = Some(layer::GainChange {
                from: self.controller,
                to: controller,
                t: 0.0,
            });
        }
        Ok(())
    }

    /// The gains requested by the last [`SafeController::set_controller`]
    /// (the applied ones, [`SafeController::controller`], once reached).
    pub fn requested_controller(&self) -> &Controller {
        match &self.gains {
            Some(gc) => &gc.to,
            None => &self.controller,
        }
    }
}
