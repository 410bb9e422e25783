//! # gic — verified numerics for geometric impedance control on SE(3)
//!
//! Layers look only down:
//! [`lie`] (SO(3)/SE(3) numerics) → [`robot`] (arm model, kinematics,
//! dynamics) → [`control`] (potentials, elastic forces, control law) →
//! `sim` (integrators, trajectories, plants; needs `std`).
//!
//! Conventions: 6-vectors are translation first, `V = [v; ω]`; velocities are
//! body-frame, `ġ = g V̂`; configuration error `g_de = g_d⁻¹ g`.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod lie;

pub use lie::{se3, so3};
pub mod control;
pub mod robot;
