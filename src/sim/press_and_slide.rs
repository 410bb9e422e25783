//! A contact task's target (issue 24): down onto a surface, then along it,
//! pressing with a feed-forward force.

use nalgebra::{Vector3, Vector6};

use super::trajectory::{cubic_time_scaling, Trajectory};
use super::SimError;
use crate::control::Desired;
use crate::se3::Pose;

/// Down onto a surface and along it: the target position
/// `p_d(t) = p₀ + s_d(t)·down + s_a(t)·along` (base frame, m) at the
/// start's rotation, with `s_d` the cubic `3τ² − 2τ³` over
/// `[0, descent_end)` and `s_a` the same over `[descent_end, slide_end)`
/// (zero velocity at each end; held from `slide_end` on). The feed-forward
/// force `F_ff = s_d(t)·press` (base frame, N) is blended in with the
/// descent and given in the body frame, `Rᵀ·press`, as
/// [`Desired::wrench`]'s force.
///
/// `V_d = [Rᵀṗ_d; 0]` and `V̇_d = [Rᵀp̈_d; 0]` (the rotation is constant,
/// so the cross term `−ω × Rᵀṗ` is 0); `V̇_d` jumps at the blends' ends
/// (right-continuous: `6/T²` of a blend from its first instant, as
/// [`PaperCubic`](super::PaperCubic)).
///
/// ```
/// use gic::nalgebra::Vector3;
/// use gic::sim::{PressAndSlide, Trajectory};
/// use gic::se3::Pose;
/// // 1 cm down onto a table in 1 s, 20 cm along x by 3 s, pressing 10 N.
/// let slide = PressAndSlide::new(
///     Pose::identity(),
///     -Vector3::z() * 0.01,
///     Vector3::x() * 0.2,
///     -Vector3::z() * 10.0,
///     1.0,
///     3.0,
/// )?;
/// let end = slide.desired(3.5);
/// assert!((end.pose.translation() - Vector3::new(0.2, 0.0, -0.01)).norm() < 1e-15);
/// assert_eq!(end.wrench[2], -10.0);
/// # Ok::<(), gic::sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressAndSlide {
    start: Pose,
    down: Vector3<f64>,
    along: Vector3<f64>,
    press: Vector3<f64>,
    descent_end: f64,
    slide_end: f64,
}

impl PressAndSlide {
    /// From `start`: the descent `down` (m) over `[0, descent_end)` s, the
    /// slide `along` (m) over `[descent_end, slide_end)` s, and the
    /// feed-forward force `press` (N), all in the base frame.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] unless the vectors are finite and
    /// `0 < descent_end < slide_end < ∞`.
    pub fn new(
        start: Pose,
        down: Vector3<f64>,
        along: Vector3<f64>,
        press: Vector3<f64>,
        descent_end: f64,
        slide_end: f64,
    ) -> Result<Self, SimError> {
        if !(down.iter().chain(&along).chain(&press)).all(|x| x.is_finite()) {
            return Err(SimError::InvalidConfig(
                "press-and-slide: descent, slide and force must be finite",
            ));
        }
        if !(descent_end > 0.0 && slide_end > descent_end && slide_end.is_finite()) {
            return Err(SimError::InvalidConfig(
                "press-and-slide: times must satisfy 0 < descent_end < slide_end < inf",
            ));
        }
        Ok(Self {
            start,
            down,
            along,
            press,
            descent_end,
            slide_end,
        })
    }
}

impl Trajectory for PressAndSlide {
    fn desired(&self, t: f64) -> Desired {
        let (sd, vd, ad) = cubic_time_scaling(t, self.descent_end);
        let (sa, va, aa) =
            cubic_time_scaling(t - self.descent_end, self.slide_end - self.descent_end);
        let p = self.start.translation() + self.down * sd + self.along * sa;
        let rt = self.start.rotation().inverse();
        let v = rt * (self.down * vd + self.along * va);
        let a = rt * (self.down * ad + self.along * aa);
        let pose = Pose::new(*self.start.rotation(), p);
        let mut wrench = Vector6::zeros();
        wrench
            .fixed_rows_mut::<3>(0)
            .copy_from(&(rt * (self.press * sd)));
        if v == Vector3::zeros() && a == Vector3::zeros() {
            return Desired::at_rest(pose).with_wrench(wrench);
        }
        let mut vel = Vector6::zeros();
        vel.fixed_rows_mut::<3>(0).copy_from(&v);
        let mut acc = Vector6::zeros();
        acc.fixed_rows_mut::<3>(0).copy_from(&a);
        Desired::moving(pose, vel, acc).with_wrench(wrench)
    }
}
