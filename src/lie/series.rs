//! Every coefficient of the SO(3)/SE(3) formulas that cancels near θ = 0,
//! each evaluated from a closed form above its own threshold and from a
//! fixed-length Taylor series below it.
//!
//! # How the thresholds are placed
//!
//! Write `u = 2⁻⁵³` for the unit roundoff. A closed form `N(θ)/θᵐ` whose
//! numerator is a sum of terms `tᵢ(θ)`, each computed with relative error
//! about `2u` (libm's `sin`/`cos` are accurate to < 1 ulp), has relative error
//! about `e_c(θ) = 2u·κ(θ)`, `κ = Σ|tᵢ| / |Σ tᵢ|` (the cancellation factor).
//! The Taylor series in `t = θ²`, truncated after `n` terms, is alternating
//! with terms decreasing in magnitude from the first omitted one on, for
//! `|θ| ≤ θ*` (checked by `proofs-notes/thresholds.py`), so by Leibniz its
//! truncation error is at most the first omitted term: `e_s(θ) ≤ |a_n| θ²ⁿ / |f(θ)|`. Each threshold `θ*` is the crossing
//! `e_c(θ*) = e_s(θ*)`; for the cancelling ones `n` is the shortest length for
//! which the error at the crossing is at most `3.5u` (1.75 ulps), for the
//! others (`κ ≡ 1`) `n = 3` lets the series stand in for `sin` on small
//! angles. Below `θ*` the series is more accurate than the closed form, above
//! it the closed form is. `proofs-notes/thresholds.py` recomputes the table
//! (derivations in `proofs-notes/lie.md`):
//!
//! | coefficient | closed form | `n` | `θ*` | `κ(θ*)` |
//! |---|---|---|---|---|
//! | [`sinc`] | `sin θ / θ` | 3 | 1.02e−2 | 1 |
//! | [`one_minus_cos_over_sq`] | `2 (sin(θ/2)/θ)²` | 3 | 1.28e−2 | 1 |
//! | [`theta_minus_sin_over_cube`] | `(θ − sin θ)/θ³` | 11 | 2.52 | 1.6 |
//! | `Ψ` in [`one_minus_alpha_over_sq`] | `4 s (s − h c)/θ⁴` | 12 | 2.93 | 1.4 |
//! | `Φ` in [`bernoulli_quartic`] | `(2s² − h s c − h²)/θ⁶` | 15 | 5.26 | 1.6 |
//! | [`log_scale`] | `2 atan2(s, w)/s` | 2 | `s/w` = 1.8e−4 | 1 |
//!
//! (`h = θ/2`, `s = sin h`, `c = cos h`.) `sinc`, `one_minus_cos_over_sq`
//! and `log_scale` do not cancel in the form used here; their series only
//! replaces `0/0` at θ = 0 (and subnormal quotients), so their threshold is
//! where truncation reaches the closed form's own rounding error, `2u`.
//!
//! The coefficient functions are even in θ; all functions accept any f64,
//! never panic, and return NaN for a NaN argument. The branch tests are in `tests/lie_series.rs`.

/// Evaluates `Σ c[k] tᵏ` (fixed length, no data-dependent loop) as
/// `Σⱼ (c[2j] + c[2j+1] t)(t²)ʲ`: the pairs are independent and the Horner
/// chain in `t²` is half as long, so the latency halves while the
/// intermediate sums stay as small as in plain Horner.
#[inline(always)]
fn horner<const N: usize>(c: &[f64; N], t: f64) -> f64 {
    const { assert!(N >= 2) };
    let t2 = t * t;
    let pair = |j: usize| {
        if 2 * j + 1 < N {
            c[2 * j] + c[2 * j + 1] * t
        } else {
            c[2 * j]
        }
    };
    let mut j = (N - 1) / 2;
    let mut acc = pair(j);
    while j > 0 {
        j -= 1;
        acc = acc * t2 + pair(j);
    }
    acc
}

/// Threshold of [`sinc`]: `θ⁶/5040 = 2u`.
pub const SINC_THRESHOLD: f64 = 1.02e-2;
/// Threshold of [`one_minus_cos_over_sq`]: `2·θ⁶/8! = 2u`.
pub const ONE_MINUS_COS_THRESHOLD: f64 = 1.28e-2;
/// Threshold of [`theta_minus_sin_over_cube`]: `6·θ²²/25! = 2u·κ(θ)`.
pub const THETA_MINUS_SIN_THRESHOLD: f64 = 2.52;
/// Threshold of the `Ψ` factor of [`one_minus_alpha_over_sq`].
pub const PSI_THRESHOLD: f64 = 2.93;
/// Threshold of the `Φ` factor of [`bernoulli_quartic`].
pub const PHI_THRESHOLD: f64 = 5.26;
/// Threshold of [`log_scale`], on the ratio `r = s/w`: `r⁴/5 = 2u`.
pub const LOG_SCALE_THRESHOLD: f64 = 1.8e-4;

/// Taylor coefficients of `sin θ/θ` in `t = θ²`: `(−1)ᵏ/(2k+1)!`.
const SINC: [f64; 3] = [1.0, -0.16666666666666666, 0.008333333333333333];
/// `(−1)ᵏ/(2k+2)!`.
const ONE_MINUS_COS: [f64; 3] = [0.5, -0.041666666666666664, 0.001388888888888889];
/// `(−1)ᵏ/(2k+3)!`.
const THETA_MINUS_SIN: [f64; 11] = [
    0.16666666666666666,
    -0.008333333333333333,
    0.0001984126984126984,
    -2.7557319223985893e-06,
    2.505210838544172e-08,
    -1.6059043836821613e-10,
    7.647163731819816e-13,
    -2.8114572543455206e-15,
    8.22063524662433e-18,
    -1.9572941063391263e-20,
    3.868170170630684e-23,
];
/// `Ψ(θ) = Σ (−1)ᵏ 2(k+1) θ²ᵏ/(2k+4)!`.
const PSI: [f64; 12] = [
    0.08333333333333333,
    -0.005555555555555556,
    0.00014880952380952382,
    -2.204585537918871e-06,
    2.08767569878681e-08,
    -1.376489471727567e-10,
    6.691268265342339e-13,
    -2.499073114973796e-15,
    7.398571721961897e-18,
    -1.7793582784901146e-20,
    3.54582265641146e-23,
    -5.951031031739514e-26,
];
/// `Φ(θ) = Σ (−1)ᵏ⁺¹ (k+1) θ²ᵏ/(2·(2k+6)!)`.
const PHI: [f64; 15] = [
    -0.0006944444444444445,
    2.48015873015873e-05,
    -4.133597883597884e-07,
    4.17535139757362e-09,
    -2.867686399432431e-11,
    1.4338431997162155e-13,
    -5.46672243900518e-16,
    1.644127049324866e-18,
    -4.003556126602758e-21,
    8.058687855480592e-24,
    -1.3637779447736387e-26,
    1.9679335422419028e-29,
    -2.4504919587303386e-32,
    2.6602735283983207e-35,
    -2.540368151640871e-38,
];
/// `B₂ₖ/(2k)!` for k = 1 … 50.
const BERNOULLI_EVEN: [f64; 50] = [
    0.08333333333333333,
    -0.001388888888888889,
    3.306878306878307e-05,
    -8.267195767195768e-07,
    2.08767569878681e-08,
    -5.284190138687493e-10,
    1.3382536530684679e-11,
    -3.3896802963225827e-13,
    8.586062056277845e-15,
    -2.174868698558062e-16,
    5.5090028283602295e-18,
    -1.3954464685812522e-19,
    3.534707039629467e-21,
    -8.953517427037546e-23,
    2.267952452337683e-24,
    -5.744790668872202e-26,
    1.455172475614865e-27,
    -3.6859949406653103e-29,
    9.336734257095045e-31,
    -2.36502241570063e-32,
    5.990671762482134e-34,
    -1.5174548844682903e-35,
    3.843758125454189e-37,
    -9.736353072646691e-39,
    2.466247044200681e-40,
    -6.247076741820743e-42,
    1.5824030244644914e-43,
    -4.008273685948936e-45,
    1.0153075855569557e-46,
    -2.5718041582418717e-48,
    6.514456035233815e-50,
    -1.6501309906896525e-51,
    4.179830628539476e-53,
    -1.058763466770291e-54,
    2.6818791912607708e-56,
    -6.793279351107421e-58,
    1.7207577616681404e-59,
    -4.358730329348894e-61,
    1.1040792903684666e-62,
    -2.7966655133781345e-64,
    7.084036501679471e-66,
    -1.794407408289224e-67,
    4.545287063611096e-69,
    -1.1513346631982051e-70,
    2.9163647710923614e-72,
    -7.387238263497337e-74,
    1.8712093117637953e-75,
    -4.739828557761799e-77,
    1.2006125993354507e-78,
    -3.0411872415142924e-80,
];

/// The two branches of every coefficient, exposed for the threshold tests.
#[doc(hidden)]
pub mod branches {
    use super::*;

    /// Series branch of [`sinc`](super::sinc).
    pub fn sinc_series(theta: f64) -> f64 {
        horner(&SINC, theta * theta)
    }
    /// Closed branch of [`sinc`](super::sinc).
    pub fn sinc_closed(theta: f64) -> f64 {
        libm::sin(theta) / theta
    }
    /// Series branch of [`one_minus_cos_over_sq`](super::one_minus_cos_over_sq).
    pub fn one_minus_cos_series(theta: f64) -> f64 {
        horner(&ONE_MINUS_COS, theta * theta)
    }
    /// Closed branch of [`one_minus_cos_over_sq`](super::one_minus_cos_over_sq).
    pub fn one_minus_cos_closed(theta: f64) -> f64 {
        let s = libm::sin(0.5 * theta) / theta;
        2.0 * s * s
    }
    /// Series branch of [`theta_minus_sin_over_cube`](super::theta_minus_sin_over_cube).
    pub fn theta_minus_sin_series(theta: f64) -> f64 {
        horner(&THETA_MINUS_SIN, theta * theta)
    }
    /// Closed branch of [`theta_minus_sin_over_cube`](super::theta_minus_sin_over_cube).
    pub fn theta_minus_sin_closed(theta: f64) -> f64 {
        (theta - libm::sin(theta)) / (theta * theta * theta)
    }
    /// Series branch of `Ψ(θ) = (2(1 − cos θ) − θ sin θ)/θ⁴`.
    pub fn psi_series(theta: f64) -> f64 {
        horner(&PSI, theta * theta)
    }
    /// Closed branch of `Ψ`, from `s = sin(θ/2)`, `c = cos(θ/2)`.
    pub fn psi_closed(theta: f64, s: f64, c: f64) -> f64 {
        let t2 = theta * theta;
        4.0 * s * (s - 0.5 * theta * c) / (t2 * t2)
    }
    /// Series branch of `Φ(θ) = (1 − cos θ − (θ/4) sin θ − θ²/4)/θ⁶`.
    pub fn phi_series(theta: f64) -> f64 {
        horner(&PHI, theta * theta)
    }
    /// Closed branch of `Φ`, from `s = sin(θ/2)`, `c = cos(θ/2)`.
    pub fn phi_closed(theta: f64, s: f64, c: f64) -> f64 {
        let h = 0.5 * theta;
        let t2 = theta * theta;
        (2.0 * s * s - h * s * c - h * h) / (t2 * t2 * t2)
    }
    /// Series branch of [`log_scale`](super::log_scale) (`r = s/w`).
    pub fn log_scale_series(s: f64, w: f64) -> f64 {
        let r = s / w;
        2.0 / w * (1.0 - r * r * (1.0 / 3.0))
    }
    /// Closed branch of [`log_scale`](super::log_scale).
    pub fn log_scale_closed(s: f64, w: f64) -> f64 {
        2.0 * libm::atan2(s, w) / s
    }
}

use branches::*;

/// `sin θ / θ` (→ 1 at θ = 0).
///
/// Series `1 − θ²/6 + θ⁴/120` for `|θ| < 1.02e−2`, remainder `≤ θ⁶/5040 ≤ 2u`.
#[inline]
pub fn sinc(theta: f64) -> f64 {
    if libm::fabs(theta) < SINC_THRESHOLD {
        sinc_series(theta)
    } else {
        sinc_closed(theta)
    }
}

/// [`one_minus_cos_over_sq`] from a known `s = sin(θ/2)`.
#[inline]
pub(crate) fn one_minus_cos_over_sq_with(theta: f64, s: f64) -> f64 {
    if libm::fabs(theta) < ONE_MINUS_COS_THRESHOLD {
        one_minus_cos_series(theta)
    } else {
        let q = s / theta;
        2.0 * q * q
    }
}

/// [`theta_minus_sin_over_cube`] from a known `sin θ`.
#[inline]
pub(crate) fn theta_minus_sin_over_cube_with(theta: f64, sin_theta: f64) -> f64 {
    if libm::fabs(theta) < THETA_MINUS_SIN_THRESHOLD {
        theta_minus_sin_series(theta)
    } else {
        (theta - sin_theta) / (theta * theta * theta)
    }
}

/// `sinc` from a known `sin θ` (the closed branch without the libm call).
#[inline]
pub(crate) fn sinc_with(theta: f64, sin_theta: f64) -> f64 {
    if libm::fabs(theta) < SINC_THRESHOLD {
        sinc_series(theta)
    } else {
        sin_theta / theta
    }
}

/// `(1 − cos θ) / θ²` (→ ½ at θ = 0), evaluated as `2 (sin(θ/2)/θ)²`, which
/// does not cancel.
///
/// Series `½ − θ²/24 + θ⁴/720` for `|θ| < 1.28e−2`, remainder
/// `≤ θ⁶/40320 ≤ 2u·½`.
#[inline]
pub fn one_minus_cos_over_sq(theta: f64) -> f64 {
    if libm::fabs(theta) < ONE_MINUS_COS_THRESHOLD {
        one_minus_cos_series(theta)
    } else {
        one_minus_cos_closed(theta)
    }
}

/// `(θ − sin θ) / θ³` (→ 1/6 at θ = 0).
///
/// Series `Σₖ₌₀¹⁰ (−1)ᵏ θ²ᵏ/(2k+3)!` for `|θ| < 2.52`; remainder
/// `≤ θ²²/25!` (relative `≤ 1.6·2u` at the threshold). The closed form's
/// cancellation factor `κ = (θ + sin θ)/(θ − sin θ)` is 1.6 there.
#[inline]
pub fn theta_minus_sin_over_cube(theta: f64) -> f64 {
    if libm::fabs(theta) < THETA_MINUS_SIN_THRESHOLD {
        theta_minus_sin_series(theta)
    } else {
        theta_minus_sin_closed(theta)
    }
}

/// `(1 − α(θ)) / θ²` with `α(y) = (y/2) cot(y/2)` (→ 1/12 at θ = 0), the
/// `ψ̂²` coefficient of `A⁻¹(ψ)` (paper eq. log_mapping_SE).
///
/// Evaluated as `Ψ(θ) / sinc²(θ/2)` with
/// `Ψ(θ) = (2(1 − cos θ) − θ sin θ)/θ⁴`, because
/// `1 − α = (sin h − h cos h)/sin h` (`h = θ/2`) and all the cancellation
/// sits in `Ψ`. `Ψ` uses the series `Σₖ₌₀¹¹ (−1)ᵏ 2(k+1) θ²ᵏ/(2k+4)!` for
/// `|θ| < 2.93`, remainder `≤ 26 θ²⁴/28!` (relative `≤ 1.4·2u` at the
/// threshold). Has poles at θ = 2πk, k ≠ 0 (A is singular there).
#[inline]
pub fn one_minus_alpha_over_sq(theta: f64) -> f64 {
    let (s, c) = libm::sincos(0.5 * theta);
    one_minus_alpha_over_sq_with(theta, s, c)
}

/// [`one_minus_alpha_over_sq`] from known `s = sin(θ/2)`, `c = cos(θ/2)`.
#[inline]
pub(crate) fn one_minus_alpha_over_sq_with(theta: f64, s: f64, c: f64) -> f64 {
    psi_value(theta, s, c) * inv_sinc_sq(0.5 * theta, s)
}

/// `Ψ(θ) = (2(1 − cos θ) − θ sin θ)/θ⁴`, series or closed branch.
#[inline]
pub(crate) fn psi_value(theta: f64, s: f64, c: f64) -> f64 {
    if libm::fabs(theta) < PSI_THRESHOLD {
        psi_series(theta)
    } else {
        psi_closed(theta, s, c)
    }
}

/// `Φ(θ) = (1 − cos θ − (θ/4) sin θ − θ²/4)/θ⁶`, series or closed branch.
#[inline]
pub(crate) fn phi_value(theta: f64, s: f64, c: f64) -> f64 {
    if libm::fabs(theta) < PHI_THRESHOLD {
        phi_series(theta)
    } else {
        phi_closed(theta, s, c)
    }
}

/// `1/sinc²(h) = (h/sin h)²` from a known `s = sin h` (one division).
#[inline]
pub(crate) fn inv_sinc_sq(h: f64, s: f64) -> f64 {
    if libm::fabs(h) < SINC_THRESHOLD {
        let q = sinc_series(h);
        1.0 / (q * q)
    } else {
        let q = h / s;
        q * q
    }
}

/// `c₄(θ) = (1 − α + θα′/2)/θ⁴` (→ −1/720 at θ = 0), the coefficient of
/// `ad_ξ²(ad_ξ² + θ²I)` in the closed form of `𝓑_ξ` (see [`crate::se3::bernoulli`]).
///
/// Evaluated as `2 Φ(θ) / sinc²(θ/2)` with
/// `Φ(θ) = (1 − cos θ − (θ/4) sin θ − θ²/4)/θ⁶`, an entire function holding
/// all the cancellation. `Φ` uses the series
/// `Σₖ₌₀¹⁴ (−1)ᵏ⁺¹ (k+1) θ²ᵏ/(2·(2k+6)!)` for `|θ| < 5.26` (so on the whole
/// of `|ψ| ≤ π`), remainder `≤ 16 θ³⁰/(2·36!)` (relative `≤ 1.6·2u` at the
/// threshold). Has poles at θ = 2πk, k ≠ 0.
#[inline]
pub fn bernoulli_quartic(theta: f64) -> f64 {
    let (s, c) = libm::sincos(0.5 * theta);
    bernoulli_quartic_with(theta, s, c)
}

/// [`bernoulli_quartic`] from known `s = sin(θ/2)`, `c = cos(θ/2)`.
#[inline]
pub(crate) fn bernoulli_quartic_with(theta: f64, s: f64, c: f64) -> f64 {
    2.0 * phi_value(theta, s, c) * inv_sinc_sq(0.5 * theta, s)
}

/// `2 atan2(s, w) / s` for `s ≥ 0`, `w ≥ 0` (→ `2/w` as `s → 0`): the factor
/// that turns the vector part `v` of an (unnormalised) quaternion `(w, v)`,
/// `s = ‖v‖`, into the rotation vector `ψ = log_scale(s, w)·v`.
///
/// `atan2` does not cancel, but `atan2(s, w)/s` is `0/0` at `s = 0` and loses
/// precision for subnormal `s`; so for `s/w < 1.8e−4` it uses
/// `(2/w)(1 − r²/3)`, `r = s/w`, remainder `≤ r⁴/5 ≤ 2u`.
#[inline]
pub fn log_scale(s: f64, w: f64) -> f64 {
    if s < LOG_SCALE_THRESHOLD * w {
        log_scale_series(s, w)
    } else {
        log_scale_closed(s, w)
    }
}

/// `(−1)ⁿ Bₙ / n!` for the Bernoulli numbers with `B₁ = −1/2`, i.e. the
/// Taylor coefficients of `x/(1 − e⁻ˣ)`: 1, ½, 1/12, 0, −1/720, …
/// Tabulated (correctly rounded) for `n ≤ 100`; zero beyond (the next term
/// is below `2·(2π)⁻¹⁰² ≈ 1e−81`).
pub fn bernoulli_coefficient(n: usize) -> f64 {
    match n {
        0 => 1.0,
        1 => 0.5,
        n if n % 2 == 1 => 0.0,
        n if n / 2 <= BERNOULLI_EVEN.len() => BERNOULLI_EVEN[n / 2 - 1],
        _ => 0.0,
    }
}
