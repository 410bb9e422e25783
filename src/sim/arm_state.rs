//! The ODE state of a simulated arm, shared by the closed-loop run
//! ([`super::arm`]) and the plant's own step ([`super::plant`]): below both,
//! so neither imports the other for it.

use nalgebra::SVector;

use super::integrate::OdeState;

/// The ODE state of an `N`-joint arm: `(q, q̇, D)` without an environment
/// (`E = 1`), `(q, q̇, D, W_e, W)` with one (`E = 3`), in that component
/// order; a law with an internal state `x` adds it last (`E = 2`, `E = 4`). Two sizes so that a free-space run is bit-identical to one before
/// the port existed (the adaptive error norm is an RMS over the state). A
/// struct rather than one `SVector<f64, 2N + E>`, which stable Rust cannot
/// write for a generic `N`; the integrators see the same components in the
/// same order ([`OdeState`]), so for `N = 6` the bits are those of the
/// former `SVector<f64, 13>` / `SVector<f64, 15>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArmState<const N: usize, const E: usize> {
    pub(crate) q: SVector<f64, N>,
    pub(crate) qd: SVector<f64, N>,
    /// `D`, then `W_e, W` with an environment.
    pub(crate) extra: SVector<f64, E>,
}

impl<const N: usize, const E: usize> ArmState<N, E> {
    pub(crate) fn new(q: SVector<f64, N>, qd: SVector<f64, N>) -> Self {
        Self {
            q,
            qd,
            extra: SVector::zeros(),
        }
    }

    pub(crate) fn zeros() -> Self {
        Self {
            q: SVector::zeros(),
            qd: SVector::zeros(),
            extra: SVector::zeros(),
        }
    }
}

impl<const N: usize, const E: usize> OdeState for ArmState<N, E> {
    fn combine<const K: usize>(parts: [&Self; K], f: impl Fn([f64; K]) -> f64) -> Self {
        Self {
            q: SVector::from_fn(|i, _| f(parts.map(|p| p.q[i]))),
            qd: SVector::from_fn(|i, _| f(parts.map(|p| p.qd[i]))),
            extra: SVector::from_fn(|i, _| f(parts.map(|p| p.extra[i]))),
        }
    }

    fn fold<const K: usize, A>(
        parts: [&Self; K],
        init: A,
        mut f: impl FnMut(A, [f64; K]) -> A,
    ) -> A {
        let mut acc = init;
        for i in 0..N {
            acc = f(acc, parts.map(|p| p.q[i]));
        }
        for i in 0..N {
            acc = f(acc, parts.map(|p| p.qd[i]));
        }
        for i in 0..E {
            acc = f(acc, parts.map(|p| p.extra[i]));
        }
        acc
    }
}
