//! Lie-group numerics for SO(3) and SE(3).
//!
//! - [`series`]: every cancelling coefficient, each with its own series
//!   threshold and remainder bound;
//! - [`so3`]: hat/vee, exp, log, the left Jacobian `A(ψ)` and its inverse;
//! - [`se3`]: [`se3::Pose`], exp, log, `Ad`, `ad`, and the Bernoulli matrix `𝓑_ξ`.

pub mod se3;
pub mod series;
pub mod so3;

mod error;
pub use error::GeometryError;
