//! Geometric impedance control on SE(3): the error functions, potentials and
//! elastic forces of GIC-1 (Lie group) and GIC-2 (Lie algebra, as published
//! and with the exact gradient, GIC-2*), the velocity error and its
//! feed-forward derivative, the control law and the Lyapunov function.
//!
//! Notation follows the paper: `g_de = g_d⁻¹ g`, `g_ed = g_de⁻¹`,
//! `ξ_de = log(g_de) = [b; ψ]`, body twists `V = [v; ω]`,
//! `e_V = V − Ad_{g_ed} V_d`. Derivations and the test behind each claim are
//! in `proofs-notes/control.md`.

mod error;
mod law;
mod potential;
mod velocity;

pub use error::{ControlError, Gain};
pub use law::{Controller, Desired, Step, DEFAULT_MIN_CONDITIONING};
pub use potential::{f_g1, f_g2, f_g2_exact, p_1, p_2, psi_1, psi_2, psi_so3, Potential};
pub use velocity::{desired_acceleration_star, desired_velocity_star, velocity_error};
