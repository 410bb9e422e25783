//! Closed-form forward kinematics and body Jacobian for the UR5e geometry.
//!
//! The pattern: six revolute joints, standard DH with
//! `α = (π/2, 0, 0, π/2, −π/2, 0)`, `a = (0, a₂, a₃, 0, 0, 0)`,
//! `d = (d₁, 0, 0, d₄, d₅, d₆)`. Joints 2–4 are parallel, so their rotations
//! add (`q₂₃ = q₂ + q₃`, `q₂₃₄ = q₂ + q₃ + q₄`) and the chain splits into
//! `T₀₁ · T₁₄ · T₄₆` with
//!
//! - `R₀₁ = Rz(q₁)Rx(π/2)`, `p₀₁ = (0, 0, d₁)`;
//! - `R₁₄ = Rz(q₂₃₄)Rx(π/2)`, `p₁₄ = (a₂c₂ + a₃c₂₃, a₂s₂ + a₃s₂₃, d₄)`;
//! - `R₄₆ = Rz(q₅)Rx(−π/2)Rz(q₆)`, `p₄₆ = (−s₅d₆, c₅d₆, d₅)`.
//!
//! In frame {4} the axes of joints 2–4 are all `ŷ₄`; the body-Jacobian
//! columns are `R₄₆ᵀ w` with `w` read off the planar geometry
//! (derivation in proofs-notes/dynamics.md). [`SerialArm`](super::SerialArm)
//! uses these automatically when its table has the pattern; the generic
//! chain is the reference they are tested against (≤ 1e−14).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::dh_link::DhLink;

/// The pattern: `α`, and which `a` and `d` are zero.
const ALPHA: [f64; 6] = {
    use core::f64::consts::FRAC_PI_2 as H;
    [H, 0.0, 0.0, H, -H, 0.0]
};
const A_ZERO: [bool; 6] = [true, false, false, true, true, true];
const D_ZERO: [bool; 6] = [false, true, true, false, false, false];

/// The six lengths that fix a UR5e-pattern arm's kinematics (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ur5eGeometry {
    /// `d₁`, base to shoulder.
    pub d1: f64,
    /// `a₂`, upper arm (negative on the UR5e).
    pub a2: f64,
    /// `a₃`, forearm (negative on the UR5e).
    pub a3: f64,
    /// `d₄`, wrist 1 offset.
    pub d4: f64,
    /// `d₅`, wrist 2 offset.
    pub d5: f64,
    /// `d₆`, wrist 3 to flange.
    pub d6: f64,
}

/// How far (rad for `α`, m for `a` and `d`) an entry of a link table may
/// lie from the UR5e pattern and still count as a near miss
/// ([`Ur5eGeometry::near_miss`]): 1e−6, far above any rounding of the
/// pattern values (`f64(π/2)` is within 1e−16 of π/2) and far below any
/// deliberate geometry (a micrometre, a microradian).
pub const NEAR_MISS_TOLERANCE: f64 = 1e-6;

/// One of a link's three Denavit–Hartenberg parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhParameter {
    /// Link length `a`.
    A,
    /// Link offset `d`.
    D,
    /// Link twist `α`.
    Alpha,
}

/// A link table that misses the UR5e pattern only by rounding, so the
/// closed-form fast path was not taken: the first entry that differs from
/// its pattern value (links in order, `α` before `a` before `d`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearMiss {
    /// 0-based link index.
    pub link: usize,
    /// Which parameter of that link.
    pub parameter: DhParameter,
    /// The table's value.
    pub value: f64,
    /// The pattern's value (`0` or `±f64(π/2)`).
    pub expected: f64,
}

/// Sines and cosines the closed forms share.
struct Trig {
    c1: f64,
    s1: f64,
    c2: f64,
    s2: f64,
    c23: f64,
    s23: f64,
    c234: f64,
    s234: f64,
    c4: f64,
    s4: f64,
    c34: f64,
    s34: f64,
    c5: f64,
    s5: f64,
    c6: f64,
    s6: f64,
}

impl Trig {
    #[inline(always)]
    fn new(cs: &[(f64, f64); 6]) -> Self {
        let [(c1, s1), (c2, s2), (c3, s3), (c4, s4), (c5, s5), (c6, s6)] = *cs;
        // Angle sums by product formulas: no extra sin/cos calls.
        let c23 = c2 * c3 - s2 * s3;
        let s23 = s2 * c3 + c2 * s3;
        let c34 = c3 * c4 - s3 * s4;
        let s34 = s3 * c4 + c3 * s4;
        let c234 = c23 * c4 - s23 * s4;
        let s234 = s23 * c4 + c23 * s4;
        Self {
            c1,
            s1,
            c2,
            s2,
            c23,
            s23,
            c234,
            s234,
            c4,
            s4,
            c34,
            s34,
            c5,
            s5,
            c6,
            s6,
        }
    }
}

impl Ur5eGeometry {
    /// The geometry if `links` has the UR5e pattern (exact `α` values
    /// `±π/2`, `0` and exact zeros elsewhere), else `None`.
    pub fn detect<const N: usize>(links: &[DhLink; N]) -> Option<Self> {
        if N != 6 {
            return None;
        }
        for k in 0..6 {
            let l = &links[k];
            if l.alpha != ALPHA[k] || (A_ZERO[k] && l.a != 0.0) || (D_ZERO[k] && l.d != 0.0) {
                return None;
            }
        }
        Some(Self {
            d1: links[0].d,
            a2: links[1].a,
            a3: links[2].a,
            d4: links[3].d,
            d5: links[4].d,
            d6: links[5].d,
        })
    }

    /// The first entry of a 6-link table that keeps [`Ur5eGeometry::detect`]
    /// from finding the pattern although every constrained entry is within
    /// [`NEAR_MISS_TOLERANCE`] of its pattern value; `None` if the table has
    /// the pattern exactly, if some entry is farther off (or NaN), or if
    /// `N ≠ 6`.
    pub fn near_miss<const N: usize>(links: &[DhLink; N]) -> Option<NearMiss> {
        if N != 6 {
            return None;
        }
        let mut first = None;
        for k in 0..6 {
            let l = &links[k];
            let row = [
                (DhParameter::Alpha, l.alpha, ALPHA[k], true),
                (DhParameter::A, l.a, 0.0, A_ZERO[k]),
                (DhParameter::D, l.d, 0.0, D_ZERO[k]),
            ];
            for (parameter, value, expected, constrained) in row {
                if !constrained || value == expected {
                    continue;
                }
                let off = (value - expected).abs();
                if off.is_nan() || off > NEAR_MISS_TOLERANCE {
                    return None;
                }
                if first.is_none() {
                    first = Some(NearMiss {
                        link: k,
                        parameter,
                        value,
                        expected,
                    });
                }
            }
        }
        first
    }

    /// Flange pose `(R₀₆, p₀₆)` at joint angles `q`.
    pub fn forward_kinematics(&self, q: &Vector6<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        self.fk_cs(&super::spatial::trig(q))
    }

    /// Flange body Jacobian at `q` (rows `[v; ω]` in the flange frame).
    pub fn body_jacobian(&self, q: &Vector6<f64>) -> Matrix6<f64> {
        self.jacobian_cs(&super::spatial::trig(q))
    }

    /// `R₁₆` and `p₁₆` (frame {1} to flange).
    #[inline(always)]
    fn r16_p16(&self, t: &Trig) -> (Matrix3<f64>, Vector3<f64>) {
        let (c, s) = (t.c234, t.s234);
        let (c5c6, c5s6) = (t.c5 * t.c6, t.c5 * t.s6);
        let r16 = Matrix3::new(
            c * c5c6 - s * t.s6,
            -c * c5s6 - s * t.c6,
            -c * t.s5,
            s * c5c6 + c * t.s6,
            -s * c5s6 + c * t.c6,
            -s * t.s5,
            t.s5 * t.c6,
            -t.s5 * t.s6,
            t.c5,
        );
        (r16, self.p16(t))
    }

    /// `p₁₆`, the flange origin in frame {1}.
    #[inline(always)]
    fn p16(&self, t: &Trig) -> Vector3<f64> {
        let (c, s) = (t.c234, t.s234);
        let s5d6 = t.s5 * self.d6;
        Vector3::new(
            self.a2 * t.c2 + self.a3 * t.c23 - c * s5d6 + s * self.d5,
            self.a2 * t.s2 + self.a3 * t.s23 - s * s5d6 - c * self.d5,
            self.d4 + t.c5 * self.d6,
        )
    }

    /// `R₀₆ = R₀₁R₁₆`, `p₀₆ = p₀₁ + R₀₁p₁₆` with `R₀₁ = [[c₁,0,s₁],[s₁,0,−c₁],[0,1,0]]`.
    #[inline(always)]
    fn compose01(
        &self,
        t: &Trig,
        r16: &Matrix3<f64>,
        p16: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let (c1, s1) = (t.c1, t.s1);
        let mut r = Matrix3::zeros();
        for j in 0..3 {
            r[(0, j)] = c1 * r16[(0, j)] + s1 * r16[(2, j)];
            r[(1, j)] = s1 * r16[(0, j)] - c1 * r16[(2, j)];
            r[(2, j)] = r16[(1, j)];
        }
        let p = Vector3::new(
            c1 * p16.x + s1 * p16.z,
            s1 * p16.x - c1 * p16.z,
            p16.y + self.d1,
        );
        (r, p)
    }

    #[inline(always)]
    pub(crate) fn fk_cs(&self, cs: &[(f64, f64); 6]) -> (Matrix3<f64>, Vector3<f64>) {
        let t = Trig::new(cs);
        let (r16, p16) = self.r16_p16(&t);
        self.compose01(&t, &r16, &p16)
    }

    /// Pose and body Jacobian sharing one set of products.
    #[inline(always)]
    pub(crate) fn kinematics_cs(
        &self,
        cs: &[(f64, f64); 6],
    ) -> (Matrix3<f64>, Vector3<f64>, Matrix6<f64>) {
        let t = Trig::new(cs);
        let (r16, p16) = self.r16_p16(&t);
        let (r, p) = self.compose01(&t, &r16, &p16);
        (r, p, self.jacobian(&t, &p16))
    }

    /// Body Jacobian alone; joint 1's angle is not read (`J_b` does not
    /// depend on it).
    #[inline(always)]
    pub(crate) fn jacobian_cs(&self, cs: &[(f64, f64); 6]) -> Matrix6<f64> {
        let t = Trig::new(cs);
        self.jacobian(&t, &self.p16(&t))
    }

    #[inline(always)]
    fn jacobian(&self, t: &Trig, p16: &Vector3<f64>) -> Matrix6<f64> {
        let (c5, s5, c6, s6) = (t.c5, t.s5, t.c6, t.s6);
        let (c5c6, c5s6, s5c6, s5s6) = (c5 * c6, c5 * s6, s5 * c6, s5 * s6);
        // R₄₆ᵀ (u₀, u₁, u₂) for a frame-{4} vector.
        let r46t = |u0: f64, u1: f64, u2: f64| {
            [
                c5c6 * u0 + s5c6 * u1 - s6 * u2,
                -c5s6 * u0 - s5s6 * u1 - c6 * u2,
                -s5 * u0 + c5 * u1,
            ]
        };
        let mut j = Matrix6::zeros();
        let mut put = |k: usize, v: [f64; 3], w: [f64; 3]| {
            j[(0, k)] = v[0];
            j[(1, k)] = v[1];
            j[(2, k)] = v[2];
            j[(3, k)] = w[0];
            j[(4, k)] = w[1];
            j[(5, k)] = w[2];
        };
        let (c, s) = (t.c234, t.s234);
        // Joint 1: axis ŷ₁ through (0, −d₁, 0); in frame {4} it is (s, 0, −c).
        let (x, z) = (p16.x, p16.z);
        put(0, r46t(c * z, -x, s * z), r46t(s, 0.0, -c));
        // Joints 2–4: axis ŷ₄; lever arms read off the planar chain.
        let w_planar = [s5c6, -s5s6, c5];
        let s5d6 = s5 * self.d6;
        let (w4x, w4z) = (self.d5, s5d6);
        let (w3x, w3z) = (w4x + self.a3 * t.s4, w4z - self.a3 * t.c4);
        let (w2x, w2z) = (w3x + self.a2 * t.s34, w3z - self.a2 * t.c34);
        put(1, r46t(w2x, 0.0, w2z), w_planar);
        put(2, r46t(w3x, 0.0, w3z), w_planar);
        put(3, r46t(w4x, 0.0, w4z), w_planar);
        // Joint 5: axis ẑ₄ through o₄; joint 6: the flange's own ẑ.
        put(4, [-c6 * self.d6, s6 * self.d6, 0.0], [-s6, -c6, 0.0]);
        put(5, [0.0; 3], [0.0, 0.0, 1.0]);
        j
    }
}
