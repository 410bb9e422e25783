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
//! `cargo build -p gic --no-default-features`.
//!
//! Every vector and matrix in the API is an [`nalgebra`] type; the crate
//! re-exports the nalgebra it was built with, so a dependent names
//! `gic::nalgebra::Vector6` without adding (and keeping in step) a
//! dependency of its own:
//!
//! ```
//! use gic::nalgebra::Vector6;
//! let q: Vector6<f64> = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
//! let g = gic::robot::SerialArm::ur5e().forward_kinematics(&q);
//! assert!(g.translation().norm() < 1.0);
//! ```
//!
//! Features: `std` (default) adds the simulator [`sim`] and the
//! `std::error::Error` impls; `urdf` (default) adds the URDF loader
//! [`robot::SerialArm::from_urdf`] (the `roxmltree` parser; `no_std` with
//! `alloc`). The `gic` command-line program is a separate package
//! (`gic-cli`, in `cli/` of the repository), so depending on `gic` brings
//! in nalgebra, libm and roxmltree only.
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod lie;

pub mod robot;

pub mod control;

#[cfg(feature = "std")]
pub mod sim;

pub use lie::{se3, so3};

/// The linear-algebra crate of every vector and matrix in this API
/// (`Vector6`, `Matrix6`, `Rotation3`, …), re-exported so that dependents
/// use exactly the version `gic` was built with.
pub use nalgebra;

// Compile and run the README's example as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
