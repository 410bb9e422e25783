//! How far the flange is from its target, and when a run has settled: the
//! pose error `(‖p − p_d‖, ‖log(R_dᵀR)‖)` and the first instant from which
//! it stays within tolerances to the end of a recording.
//!
//! ```
//! use gic::nalgebra::{Rotation3, Vector3};
//! use gic::se3::Pose;
//! use gic::sim::{settle_index, PoseError, PoseTolerance};
//!
//! let target = Pose::new(Rotation3::identity(), Vector3::new(0.4, 0.1, 0.3));
//! let flange = Pose::new(Rotation3::from_euler_angles(0.0, 0.0, 0.02), Vector3::new(0.403, 0.1, 0.3));
//! let e = PoseError::between(&flange, &target);
//! assert!((e.position - 0.003).abs() < 1e-12 && (e.rotation - 0.02).abs() < 1e-12); // m, rad
//!
//! let tolerance = PoseTolerance { position: 5e-3, rotation: 0.05 };
//! let far = PoseError { position: 0.2, rotation: 0.0 };
//! // Inside at 1, out at 2, inside from 3 to the end: settled at 3.
//! assert_eq!(settle_index([far, e, far, e, e], &tolerance), Some(3));
//! assert_eq!(settle_index([e, e, far], &tolerance), None);
//! ```

use super::arm::Sample;
use crate::se3::Pose;
use crate::so3;

/// The error of a pose `g = (R, p)` against a target `g_d = (R_d, p_d)`,
/// both in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseError {
    /// `‖p − p_d‖` (m): the distance between the two origins.
    pub position: f64,
    /// `‖log(R_dᵀR)‖` (rad, in `[0, π]`): the angle of the rotation from
    /// the target's orientation to the pose's.
    pub rotation: f64,
}

/// The largest [`PoseError`] counted as on target; a bound is inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseTolerance {
    /// Largest position error (m).
    pub position: f64,
    /// Largest rotation angle (rad).
    pub rotation: f64,
}

impl PoseError {
    /// The error of `g` against the target `g_d`.
    pub fn between(g: &Pose, g_d: &Pose) -> Self {
        Self {
            position: (g.translation() - g_d.translation()).norm(),
            rotation: so3::log(&(g_d.rotation().inverse() * g.rotation())).norm(),
        }
    }

    /// The error a simulator sample recorded: its
    /// [`position_error`](Sample::position_error)'s norm and its
    /// [`rotation_error_angle`](Sample::rotation_error_angle) (the same as
    /// [`between`](Self::between) its `pose` and `desired`).
    pub fn of_sample<const N: usize>(sample: &Sample<N>) -> Self {
        Self {
            position: sample.position_error.norm(),
            rotation: sample.rotation_error_angle,
        }
    }

    /// Both errors within `tolerance` (`≤`); a NaN error is not.
    pub fn within(&self, tolerance: &PoseTolerance) -> bool {
        self.position <= tolerance.position && self.rotation <= tolerance.rotation
    }
}

/// The index of the first error from which every error to the end is
/// within `tolerance`: `None` if the last one is not (a run that ends off
/// target never settled), or there are none. Allocates nothing.
pub fn settle_index<I>(errors: I, tolerance: &PoseTolerance) -> Option<usize>
where
    I: IntoIterator<Item = PoseError>,
{
    // The start of the current stretch within tolerance, if in one.
    let mut start = None;
    for (i, e) in errors.into_iter().enumerate() {
        if e.within(tolerance) {
            start.get_or_insert(i);
        } else {
            start = None;
        }
    }
    start
}

/// The settle time (s) of `samples` (in time order, e.g. a
/// [`Recording`](super::Recording)'s, or every k-th of them): the time of
/// the first sample from which the pose error ([`PoseError::of_sample`])
/// stays within `tolerance` to the last sample; `None` if the last one is
/// outside, or there are none.
pub fn settle_time<'a, const N: usize, I>(samples: I, tolerance: &PoseTolerance) -> Option<f64>
where
    I: IntoIterator<Item = &'a Sample<N>>,
{
    let mut start = None;
    for s in samples {
        if PoseError::of_sample(s).within(tolerance) {
            start.get_or_insert(s.t);
        } else {
            start = None;
        }
    }
    start
}
