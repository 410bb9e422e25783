//! Coefficients that cancel near θ = 0, each evaluated from its closed form
//! above a per-coefficient threshold and from a truncated Taylor series below.
//!
//! (Skeleton: thresholds and remainder bounds to be finalised; see
//! `proofs-notes/lie.md`.)

/// `sin θ / θ`.
pub fn sinc(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-4 {
        1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))
    } else {
        libm::sin(theta) / theta
    }
}

/// `(1 − cos θ) / θ²`.
pub fn one_minus_cos_over_sq(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-4 {
        0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)))
    } else {
        let s = libm::sin(0.5 * theta) / theta;
        2.0 * s * s
    }
}

/// `(θ − sin θ) / θ³`.
pub fn theta_minus_sin_over_cube(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-2 {
        (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)))) / 6.0
    } else {
        (theta - libm::sin(theta)) / (t2 * theta)
    }
}

/// `(1 − α(θ)) / θ²` with `α(y) = (y/2) cot(y/2)`.
pub fn one_minus_alpha_over_sq(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-2 {
        1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 / 1209600.0))
    } else {
        let h = 0.5 * theta;
        (1.0 - h * libm::cos(h) / libm::sin(h)) / t2
    }
}

/// `(θ² + 2 cos θ − 2) / (2θ⁴)`, second coefficient of Barfoot's `Q`.
pub fn q_coefficient_2(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-2 {
        (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0))) / 24.0
    } else {
        (t2 + 2.0 * libm::cos(theta) - 2.0) / (2.0 * t2 * t2)
    }
}

/// `(2θ − 3 sin θ + θ cos θ) / (2θ⁵)`, third coefficient of Barfoot's `Q`.
pub fn q_coefficient_3(theta: f64) -> f64 {
    let t2 = theta * theta;
    if t2 < 1e-2 {
        // Σ (−1)ᵏ (2k+2)... : 1/120 − θ²/2520·... (to be replaced by a derived series)
        1.0 / 120.0 - t2 / 2520.0 + t2 * t2 / 120960.0
    } else {
        (2.0 * theta - 3.0 * libm::sin(theta) + theta * libm::cos(theta)) / (2.0 * t2 * t2 * theta)
    }
}

/// `(−1)ⁿ Bₙ / n!` for the Bernoulli numbers with `B₁ = −1/2`, n < 32; zero beyond.
pub fn bernoulli_coefficient(n: usize) -> f64 {
    // (-1)^n B_n / n!: B0=1, B1=-1/2 → +1/2, B2=1/6 → 1/12, B4=-1/30 → -1/720, ...
    const C: [f64; 16] = [
        1.0 / 12.0,
        -1.0 / 720.0,
        1.0 / 30240.0,
        -1.0 / 1209600.0,
        1.0 / 47900160.0,
        -691.0 / 1307674368000.0,
        1.0 / 74724249600.0,
        -3617.0 / 10670622842880000.0,
        43867.0 / 5109094217170944000.0,
        -174611.0 / 802857662698291200000.0,
        77683.0 / 14101100039391805440000.0,
        -236364091.0 / 1693824136731743669452800000.0,
        657931.0 / 186134520519971831808000000.0,
        -3392780147.0 / 37893265687455865519472640000000.0,
        1723168255201.0 / 759790291646040068357842010112000000.0,
        -7709321041217.0 / 134196726836183700385281186201600000000.0,
    ];
    match n {
        0 => 1.0,
        1 => 0.5,
        n if n % 2 == 1 => 0.0,
        n if n / 2 - 1 < C.len() => C[n / 2 - 1],
        _ => 0.0,
    }
}
