//! High-precision (256-bit) reference implementations of the SO(3)/SE(3)
//! maps, independent of `gic`'s formulas: Rodrigues with exact trig, the
//! power series of `A(ψ)`, matrix inversion, Newton's polar iteration, an
//! `atan2` logarithm, and the defining Bernoulli series of `𝓑_ξ` with
//! Bernoulli numbers from their recurrence.
#![allow(dead_code)]

use astro_float::{BigFloat, Consts, RoundingMode, Sign};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Working precision in bits.
pub const P: usize = 256;
const RM: RoundingMode = RoundingMode::ToEven;

pub type B = BigFloat;
pub type V3 = [B; 3];
pub type M3 = [[B; 3]; 3];

pub fn f(x: f64) -> B {
    BigFloat::from_f64(x, P)
}

pub fn int(x: i64) -> B {
    BigFloat::from_i64(x, P)
}

pub fn add(a: &B, b: &B) -> B {
    a.add(b, P, RM)
}
pub fn sub(a: &B, b: &B) -> B {
    a.sub(b, P, RM)
}
pub fn mul(a: &B, b: &B) -> B {
    a.mul(b, P, RM)
}
pub fn div(a: &B, b: &B) -> B {
    a.div(b, P, RM)
}
pub fn sqrt(a: &B) -> B {
    a.sqrt(P, RM)
}

/// Round to the nearest f64 (ties to even), via the top mantissa word and a
/// sticky bit. Normal results only (all the quantities compared here are).
pub fn to_f64(x: &B) -> f64 {
    if x.is_zero() {
        return 0.0;
    }
    if x.is_nan() {
        return f64::NAN;
    }
    let (words, _bits, sign, exp, _) = x.as_raw_parts().expect("finite");
    let top = *words.last().unwrap();
    let sticky = words[..words.len() - 1].iter().any(|&w| w != 0);
    let m = top | u64::from(sticky);
    // value = 0.m × 2^exp = m × 2^(exp − 64); m as f64 rounds to 53 bits.
    let v = (m as f64) * pow2(exp - 64);
    if sign == Sign::Neg {
        -v
    } else {
        v
    }
}

fn pow2(e: i32) -> f64 {
    // Split to stay within the normal range for each factor.
    let half = e / 2;
    f64::powi(2.0, half) * f64::powi(2.0, e - half)
}

pub struct Hp {
    pub cc: Consts,
    pub bern: Vec<B>,
}

impl Hp {
    pub fn new() -> Self {
        let mut hp = Self {
            cc: Consts::new().expect("constants cache"),
            bern: Vec::new(),
        };
        hp.bern = bernoulli_coefficients(260);
        hp
    }
    pub fn pi(&mut self) -> B {
        self.cc.pi(P, RM)
    }
    pub fn sin(&mut self, x: &B) -> B {
        x.sin(P, RM, &mut self.cc)
    }
    pub fn cos(&mut self, x: &B) -> B {
        x.cos(P, RM, &mut self.cc)
    }
    /// `atan2(y, x)` for `y ≥ 0`.
    pub fn atan2(&mut self, y: &B, x: &B) -> B {
        if x.is_zero() {
            return div(&self.pi(), &int(2));
        }
        let a = div(y, x).atan(P, RM, &mut self.cc);
        if x.is_negative() {
            add(&a, &self.pi())
        } else {
            a
        }
    }
}

/// `cₙ = (−1)ⁿ Bₙ/n!` (Taylor coefficients of `x/(1 − e⁻ˣ)`) from
/// `Σⱼ cⱼ dₙ₋ⱼ = δₙ₀`, `dₘ = (−1)ᵐ/(m+1)!` (the coefficients of `(1 − e⁻ˣ)/x`).
pub fn bernoulli_coefficients(n: usize) -> Vec<B> {
    let mut d = Vec::with_capacity(n + 1);
    let mut fact = int(1);
    for m in 0..=n {
        fact = mul(&fact, &int(m as i64 + 1));
        let mut t = div(&int(1), &fact);
        if m % 2 == 1 {
            t = t.neg();
        }
        d.push(t);
    }
    let mut c: Vec<B> = vec![int(1)];
    for k in 1..=n {
        let mut s = int(0);
        for j in 0..k {
            s = add(&s, &mul(&c[j], &d[k - j]));
        }
        c.push(s.neg());
    }
    // Odd n ≥ 3 vanish exactly; the recurrence leaves rounding noise there.
    for k in (3..=n).step_by(2) {
        assert!(
            hp_abs_below(&c[k], 1e-70),
            "odd Bernoulli coefficient {k} not ~0"
        );
        c[k] = int(0);
    }
    c
}

fn hp_abs_below(x: &B, bound: f64) -> bool {
    to_f64(&x.abs()) < bound
}

pub fn v3(v: &Vector3<f64>) -> V3 {
    [f(v.x), f(v.y), f(v.z)]
}

pub fn m3(m: &Matrix3<f64>) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| f(m[(i, j)])))
}

pub fn m3_to_f64(m: &M3) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| to_f64(&m[i][j]))
}

pub fn v3_to_f64(v: &V3) -> Vector3<f64> {
    Vector3::new(to_f64(&v[0]), to_f64(&v[1]), to_f64(&v[2]))
}

pub fn zero3() -> M3 {
    core::array::from_fn(|_| core::array::from_fn(|_| int(0)))
}

pub fn eye3() -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| int((i == j) as i64)))
}

pub fn hat(v: &V3) -> M3 {
    let z = int(0);
    [
        [z.clone(), v[2].neg(), v[1].clone()],
        [v[2].clone(), z.clone(), v[0].neg()],
        [v[1].neg(), v[0].clone(), z],
    ]
}

pub fn mm(a: &M3, b: &M3) -> M3 {
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let mut s = mul(&a[i][0], &b[0][j]);
            s = add(&s, &mul(&a[i][1], &b[1][j]));
            add(&s, &mul(&a[i][2], &b[2][j]))
        })
    })
}

pub fn mv(a: &M3, v: &V3) -> V3 {
    core::array::from_fn(|i| {
        let mut s = mul(&a[i][0], &v[0]);
        s = add(&s, &mul(&a[i][1], &v[1]));
        add(&s, &mul(&a[i][2], &v[2]))
    })
}

pub fn madd(a: &M3, b: &M3) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| add(&a[i][j], &b[i][j])))
}

pub fn msub(a: &M3, b: &M3) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| sub(&a[i][j], &b[i][j])))
}

pub fn mscale(a: &M3, s: &B) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| mul(&a[i][j], s)))
}

pub fn transpose(a: &M3) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| a[j][i].clone()))
}

pub fn vscale(v: &V3, s: &B) -> V3 {
    core::array::from_fn(|i| mul(&v[i], s))
}

pub fn vsub(a: &V3, b: &V3) -> V3 {
    core::array::from_fn(|i| sub(&a[i], &b[i]))
}

pub fn vnorm(v: &V3) -> B {
    let mut s = int(0);
    for x in v {
        s = add(&s, &mul(x, x));
    }
    sqrt(&s)
}

pub fn fro(a: &M3) -> B {
    let mut s = int(0);
    for row in a {
        for x in row {
            s = add(&s, &mul(x, x));
        }
    }
    sqrt(&s)
}

/// Inverse by the adjugate (exact algebra, rounded only at 256 bits).
pub fn inv3(a: &M3) -> M3 {
    let c = |i: usize, j: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        sub(&mul(&a[i1][j1], &a[i2][j2]), &mul(&a[i1][j2], &a[i2][j1]))
    };
    let cof: M3 = core::array::from_fn(|i| core::array::from_fn(|j| c(i, j)));
    let mut det = int(0);
    for j in 0..3 {
        det = add(&det, &mul(&a[0][j], &cof[0][j]));
    }
    core::array::from_fn(|i| core::array::from_fn(|j| div(&cof[j][i], &det)))
}

/// Rodrigues' formula with 256-bit trig: `I + (sin θ/θ)ψ̂ + (2 sin²(θ/2)/θ²)ψ̂²`.
pub fn exp_so3(hp: &mut Hp, psi: &V3) -> M3 {
    let theta = vnorm(psi);
    if theta.is_zero() {
        return eye3();
    }
    let w = hat(psi);
    let a = div(&hp.sin(&theta), &theta);
    let sh = div(&hp.sin(&div(&theta, &int(2))), &theta);
    let b = mul(&int(2), &mul(&sh, &sh));
    madd(&madd(&eye3(), &mscale(&w, &a)), &mscale(&mm(&w, &w), &b))
}

/// `A(ψ) = Σ ψ̂ⁿ/(n+1)!` (entire; 90 terms are exact to 256 bits for θ ≤ 4).
pub fn left_jacobian(psi: &V3) -> M3 {
    let w = hat(psi);
    let mut sum = eye3();
    let mut term = eye3();
    for n in 1..90 {
        term = mscale(&mm(&term, &w), &div(&int(1), &int(n as i64 + 1)));
        sum = madd(&sum, &term);
    }
    sum
}

/// Orthogonal polar factor by Newton's iteration `X ← (X + X⁻ᵀ)/2`
/// (quadratic convergence; the inputs here are orthogonal to ~1e−15, so six
/// steps reach 256 bits with a wide margin).
pub fn polar(a: &M3) -> M3 {
    let half = div(&int(1), &int(2));
    let mut x = a.clone();
    for _ in 0..6 {
        x = mscale(&madd(&x, &transpose(&inv3(&x))), &half);
    }
    x
}

/// log of an exactly orthogonal matrix: `θ = atan2(‖s‖, (tr − 1)/2)`,
/// `ψ = θ s/‖s‖`, `s = vee(U)`. Returns `(ψ, θ)`.
pub fn log_so3(hp: &mut Hp, u: &M3) -> (V3, B) {
    let half = div(&int(1), &int(2));
    let s: V3 = [
        mul(&sub(&u[2][1], &u[1][2]), &half),
        mul(&sub(&u[0][2], &u[2][0]), &half),
        mul(&sub(&u[1][0], &u[0][1]), &half),
    ];
    let ns = vnorm(&s);
    let tr = add(&add(&u[0][0], &u[1][1]), &u[2][2]);
    let c = mul(&sub(&tr, &int(1)), &half);
    if ns.is_zero() {
        return ([int(0), int(0), int(0)], int(0));
    }
    let theta = hp.atan2(&ns, &c);
    (vscale(&s, &div(&theta, &ns)), theta)
}

/// The other logarithm of the same rotation when θ is near π:
/// `−ψ (2π − θ)/θ`.
pub fn antipodal(hp: &mut Hp, psi: &V3, theta: &B) -> V3 {
    let two_pi = mul(&int(2), &hp.pi());
    vscale(psi, &div(&sub(theta, &two_pi), theta))
}

/// `𝓑_ξ` from its defining series `Σ cₙ ad_ξⁿ`, by blocks:
/// `ad_ξⁿ = [[Wⁿ, Cₙ], [0, Wⁿ]]`, `Cₙ₊₁ = W Cₙ + B Wⁿ`. Returns the diagonal
/// and the upper-right blocks. Stops once the tail bound
/// `|cₙ|(θⁿ + nθⁿ⁻¹‖b‖)` is below 1e−45 (‖ψ‖ ≤ 4 assumed).
pub fn bernoulli(hp: &Hp, b: &V3, psi: &V3) -> (M3, M3) {
    let w = hat(psi);
    let bh = hat(b);
    let theta = to_f64(&vnorm(psi));
    let nb = to_f64(&vnorm(b));
    let mut j = eye3();
    let mut u = zero3();
    let mut wn = eye3();
    let mut cn = zero3();
    for n in 1..hp.bern.len() {
        let c_next = madd(&mm(&w, &cn), &mm(&bh, &wn));
        wn = mm(&w, &wn);
        cn = c_next;
        let c = &hp.bern[n];
        if !c.is_zero() {
            j = madd(&j, &mscale(&wn, c));
            u = madd(&u, &mscale(&cn, c));
        }
        let nf = n as f64;
        let bound = 2.0
            * (theta / (2.0 * std::f64::consts::PI)).powf(nf)
            * (1.0 + nf * nb / theta.max(1e-300));
        if n >= 4 && n % 2 == 0 && (bound < 1e-45 || theta == 0.0) {
            break;
        }
        assert!(
            n + 1 < hp.bern.len(),
            "Bernoulli reference series did not converge"
        );
    }
    (j, u)
}

/// Normwise relative error `‖x − ref‖_F / ‖ref‖_F` of an f64 matrix.
pub fn rel_m3(x: &Matrix3<f64>, r: &M3) -> f64 {
    to_f64(&div(&fro(&msub(&m3(x), r)), &fro(r)))
}

/// Normwise relative error of an f64 vector.
pub fn rel_v3(x: &Vector3<f64>, r: &V3) -> f64 {
    to_f64(&div(&vnorm(&vsub(&v3(x), r)), &vnorm(r)))
}

pub fn split6(x: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

pub fn block(m: &Matrix6<f64>, i: usize, j: usize) -> Matrix3<f64> {
    m.fixed_view::<3, 3>(i, j).into_owned()
}

/// A small deterministic generator (SplitMix64), so the sweeps are reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform direction on the sphere.
    pub fn direction(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
}
