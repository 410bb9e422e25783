//! # gic — verified numerics for geometric impedance control on SE(3)
//!
//! Layers look only down:
//! [`lie`] (SO(3)/SE(3) numerics) → [`robot`] (arm model, kinematics,
//! dynamics) → [`control`] (potentials, elastic forces, control law) →
//! `sim` (integrators, trajectories, plants, recorder; needs `std`).
//!
//! Conventions: 6-vectors are translation first, `V = [v; ω]`; velocities are
//! body-frame, `ġ = g V̂`; configuration error `g_de = g_d⁻¹ g`.
//!
//! The core (`lie`, `robot`, `control`) is `no_std`; build it alone with
//! `cargo build --no-default-features`.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod lie;

pub mod robot;

pub mod control;

#[cfg(feature = "std")]
pub mod sim;

pub use lie::{se3, so3};

// Compile and run the README's example as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
