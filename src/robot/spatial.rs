//! Private spatial-vector helpers for the recursions: twists `[v; ω]` and
//! wrenches `[f; n]` as pairs of 3-vectors, body inertias in (m, h = m c,
//! I_O) form, and the joint transform of one standard-DH link.

use nalgebra::{Matrix3, SVector, Vector3};

/// `(cos q_k, sin q_k)` for every joint.
#[inline(always)]
pub(crate) fn trig<const N: usize>(q: &SVector<f64, N>) -> [(f64, f64); N] {
    core::array::from_fn(|k| {
        let (s, c) = libm::sincos(q[k]);
        (c, s)
    })
}

/// `Rz(θ) Rx(α)`: a DH link's rotation from `cos α`, `sin α`, `cos θ`,
/// `sin θ` (kept here, beside the placements that use it, so that
/// `spatial` depends on no other module of `robot`).
#[inline(always)]
pub(crate) fn link_rotation(ca: f64, sa: f64, c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s * ca, s * sa, s, c * ca, -c * sa, 0.0, sa, ca)
}

/// A twist (or a twist derivative) `[v; ω]` referred to a frame's origin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motion {
    pub v: Vector3<f64>,
    pub w: Vector3<f64>,
}

/// A wrench `[f; n]`, moment taken about a frame's origin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Force {
    pub f: Vector3<f64>,
    pub n: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Self = Self {
        v: Vector3::new(0.0, 0.0, 0.0),
        w: Vector3::new(0.0, 0.0, 0.0),
    };
    #[inline(always)]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            v: self.v + o.v,
            w: self.w + o.w,
        }
    }
    #[inline(always)]
    pub fn scale(&self, k: f64) -> Self {
        Self {
            v: self.v * k,
            w: self.w * k,
        }
    }
    /// `ad_V X = [ω × x_v + v × x_ω; ω × x_ω]` (the Lie bracket).
    #[inline(always)]
    pub fn ad(&self, x: &Self) -> Self {
        Self {
            v: self.w.cross(&x.v) + self.v.cross(&x.w),
            w: self.w.cross(&x.w),
        }
    }
    /// `−ad_Vᵀ F = [ω × f; v × f + ω × n]` (the dual bracket).
    #[inline(always)]
    pub fn ad_star(&self, x: &Force) -> Force {
        Force {
            f: self.w.cross(&x.f),
            n: self.v.cross(&x.f) + self.w.cross(&x.n),
        }
    }
    /// Pairing `Fᵀ V`.
    #[inline(always)]
    pub fn dot(&self, x: &Force) -> f64 {
        self.v.dot(&x.f) + self.w.dot(&x.n)
    }
}

impl Force {
    pub const ZERO: Self = Self {
        f: Vector3::new(0.0, 0.0, 0.0),
        n: Vector3::new(0.0, 0.0, 0.0),
    };
    #[inline(always)]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            f: self.f + o.f,
            n: self.n + o.n,
        }
    }
    #[inline(always)]
    pub fn scale(&self, k: f64) -> Self {
        Self {
            f: self.f * k,
            n: self.n * k,
        }
    }
}

/// A rigid body's spatial inertia about a frame origin: mass `m`, first
/// moment `h = m c` and rotational inertia `I_O` about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Inertia {
    pub m: f64,
    pub h: Vector3<f64>,
    pub i: Matrix3<f64>,
}

impl Inertia {
    pub const ZERO: Self = Self {
        m: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        i: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, COM `c` and inertia `I_c` about the COM (parallel axes).
    pub fn from_com(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Self {
        let shift = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        Self {
            m,
            h: c * m,
            i: ic + shift,
        }
    }

    /// `M V = [m v + ω × h; h × v + I_O ω]`.
    #[inline(always)]
    pub fn mul(&self, x: &Motion) -> Force {
        Force {
            f: x.v * self.m + x.w.cross(&self.h),
            n: self.h.cross(&x.v) + self.i * x.w,
        }
    }

    /// The rate of this body's inertia, seen from a fixed frame that
    /// coincides with the body frame now, when the body moves with twist
    /// `V = [v; ω]`: `ṁ = 0`, `ḣ = m v + ω × h`,
    /// `İ_O = ω̂ I_O − I_O ω̂ + 2(h·v)𝟙 − v hᵀ − h vᵀ`
    /// (the matrix `−ad_Vᵀ M − M ad_V`, in inertia parameters).
    #[inline(always)]
    pub fn rate(&self, x: &Motion) -> Self {
        let wi = crate::so3::hat(&x.w) * self.i;
        let vh = x.v * self.h.transpose();
        Self {
            m: 0.0,
            h: x.v * self.m + x.w.cross(&self.h),
            i: wi + wi.transpose() + Matrix3::identity() * (2.0 * self.h.dot(&x.v))
                - vh
                - vh.transpose(),
        }
    }

    #[inline(always)]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            m: self.m + o.m,
            h: self.h + o.h,
            i: self.i + o.i,
        }
    }
}

/// How a link's twist `Rx(α)` acts: exact signed permutations for the
/// common `α ∈ {0, ±π/2}` (no multiplications, exact zeros), else general.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Twist {
    Zero,
    PlusHalfPi,
    MinusHalfPi,
    General,
}

/// `Rx(α) x` for the twist class `tw` (`ca`, `sa` = cos α, sin α, used by
/// [`Twist::General`] only).
#[inline(always)]
fn rx(tw: Twist, ca: f64, sa: f64, x: &Vector3<f64>) -> Vector3<f64> {
    match tw {
        Twist::Zero => *x,
        Twist::PlusHalfPi => Vector3::new(x.x, -x.z, x.y),
        Twist::MinusHalfPi => Vector3::new(x.x, x.z, -x.y),
        Twist::General => Vector3::new(x.x, ca * x.y - sa * x.z, sa * x.y + ca * x.z),
    }
}

/// `Rx(α)ᵀ x`.
#[inline(always)]
fn rx_t(tw: Twist, ca: f64, sa: f64, x: &Vector3<f64>) -> Vector3<f64> {
    match tw {
        Twist::Zero => *x,
        Twist::PlusHalfPi => Vector3::new(x.x, x.z, -x.y),
        Twist::MinusHalfPi => Vector3::new(x.x, -x.z, x.y),
        Twist::General => Vector3::new(x.x, ca * x.y + sa * x.z, -sa * x.y + ca * x.z),
    }
}

/// `Rx(α) T Rx(α)ᵀ` for the symmetric `T` given by its entries
/// `(xx, xy, xz, yy, yz, zz)`: an exact signed permutation for the twists
/// `0, ±π/2`, two products (symmetrised) otherwise.
#[inline(always)]
fn rx_conj(tw: Twist, ca: f64, sa: f64, t: [f64; 6]) -> Matrix3<f64> {
    let [txx, txy, txz, tyy, tyz, zz] = t;
    let sym = |xx, xy, xz, yy, yz, zz| Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    match tw {
        Twist::Zero => sym(txx, txy, txz, tyy, tyz, zz),
        // Rows of Rx(π/2): eₓ, −e_z, e_y.
        Twist::PlusHalfPi => sym(txx, -txz, txy, zz, -tyz, tyy),
        // Rows of Rx(−π/2): eₓ, e_z, −e_y.
        Twist::MinusHalfPi => sym(txx, txz, -txy, zz, -tyz, tyy),
        Twist::General => {
            let t = sym(txx, txy, txz, tyy, tyz, zz);
            let r = |x: &Vector3<f64>| rx(tw, ca, sa, x);
            let rc = Matrix3::from_columns(&[
                r(&t.column(0).into_owned()),
                r(&t.column(1).into_owned()),
                r(&t.column(2).into_owned()),
            ]);
            let m = Matrix3::from_columns(&[
                r(&rc.row(0).transpose()),
                r(&rc.row(1).transpose()),
                r(&rc.row(2).transpose()),
            ]);
            (m + m.transpose()) * 0.5
        }
    }
}

/// `Rz(θ) I Rz(θ)ᵀ` of a symmetric `I` by double angles, as the entries
/// `(xx, xy, xz, yy, yz, zz)`.
#[inline(always)]
fn rz_conj(c: f64, s: f64, i: &Matrix3<f64>) -> [f64; 6] {
    let (xx, xy, xz, yy, yz, zz) = (
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)],
    );
    let (c2, s2) = (c * c - s * s, 2.0 * c * s);
    let (mean, half) = (0.5 * (xx + yy), 0.5 * (xx - yy));
    let (hc, hs) = (half * c2 - xy * s2, half * s2 + xy * c2);
    let (txx, tyy, txy) = (mean + hc, mean - hc, hs);
    let (txz, tyz) = (c * xz - s * yz, s * xz + c * yz);
    [txx, txy, txz, tyy, tyz, zz]
}

/// One standard-DH link `A = Rz(θ) Tz(d) Tx(a) Rx(α)` with its constant
/// geometry precomputed; `(c, s) = (cos θ, sin θ)` is supplied per call.
///
/// Frame `i` is the child; the joint axis is the parent's `ẑ`, which in the
/// child frame is `z' = (0, sin α, cos α)`; `r = (a, d sin α, d cos α)` is the
/// parent origin → child origin vector in child coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DhGeom {
    pub a: f64,
    pub d: f64,
    pub ca: f64,
    pub sa: f64,
    pub r: Vector3<f64>,
    pub twist: Twist,
}

impl DhGeom {
    pub fn new(a: f64, d: f64, alpha: f64) -> Self {
        use core::f64::consts::FRAC_PI_2;
        // α given as exactly 0 or ±π/2 (to the f64 nearest) means exactly
        // that angle: use cos = 0 rather than cos(f64(π/2)) = 6.1e−17.
        let (twist, sa, ca) = if alpha == 0.0 {
            (Twist::Zero, 0.0, 1.0)
        } else if alpha == FRAC_PI_2 {
            (Twist::PlusHalfPi, 1.0, 0.0)
        } else if alpha == -FRAC_PI_2 {
            (Twist::MinusHalfPi, -1.0, 0.0)
        } else {
            let (sa, ca) = libm::sincos(alpha);
            (Twist::General, sa, ca)
        };
        Self {
            a,
            d,
            ca,
            sa,
            r: Vector3::new(a, d * sa, d * ca),
            twist,
        }
    }

    /// `Rx(α) x`.
    #[inline(always)]
    fn rx(&self, x: &Vector3<f64>) -> Vector3<f64> {
        rx(self.twist, self.ca, self.sa, x)
    }

    /// `Rx(α)ᵀ x`.
    #[inline(always)]
    fn rx_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        rx_t(self.twist, self.ca, self.sa, x)
    }

    /// `Rx(α) Rz(θ') x`: coordinates in joint frame `J_{i+1}` → `J_i`, where
    /// `J_i` is DH frame `{i−1}` turned by `Rz(q_i)` (origin on joint i's
    /// axis, `ẑ` along it) and `(c, s)` belong to the next joint's `θ'`.
    #[inline(always)]
    pub fn jrot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        self.rx(&Vector3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z))
    }

    /// `(Rx(α) Rz(θ'))ᵀ x`: `J_i` → `J_{i+1}` coordinates.
    #[inline(always)]
    pub fn jrot_t(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let y = self.rx_t(x);
        Vector3::new(c * y.x + s * y.y, -s * y.x + c * y.y, y.z)
    }

    /// `p × x` for the joint-frame offset `p = (a, 0, d)` (`O_i` in `J_i`).
    #[inline(always)]
    pub fn p_cross(&self, x: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(-self.d * x.y, self.d * x.x - self.a * x.z, self.a * x.y)
    }

    /// A `J_i` twist re-expressed in `J_{i+1}`: `ω' = Rᵀω`, `v' = Rᵀ(v + ω × p)`.
    #[inline(always)]
    pub fn motion_next(&self, c: f64, s: f64, x: &Motion) -> Motion {
        Motion {
            v: self.jrot_t(c, s, &(x.v - self.p_cross(&x.w))),
            w: self.jrot_t(c, s, &x.w),
        }
    }

    /// A `J_{i+1}` wrench re-expressed in `J_i`: `f = R f'`, `n = R n' + p × f`.
    #[inline(always)]
    pub fn force_prev(&self, c: f64, s: f64, x: &Force) -> Force {
        let f = self.jrot(c, s, &x.f);
        Force {
            n: self.jrot(c, s, &x.n) + self.p_cross(&f),
            f,
        }
    }

    /// A `J_{i+1}` inertia re-expressed in `J_i` about its origin.
    #[inline(always)]
    pub fn inertia_prev(&self, c: f64, s: f64, x: &Inertia) -> Inertia {
        let rirt = self.rot_sym(c, s, &x.i);
        let ha = self.jrot(c, s, &x.h);
        Inertia {
            m: x.m,
            h: ha + Vector3::new(self.a, 0.0, self.d) * x.m,
            i: rirt + self.shift(&ha, x.m),
        }
    }

    /// `R I Rᵀ` for symmetric `I` and `R = Rx(α) Rz(θ')`: the `Rz` part by
    /// double angles, the `Rx` part as an exact signed permutation.
    #[inline(always)]
    fn rot_sym(&self, c: f64, s: f64, i: &Matrix3<f64>) -> Matrix3<f64> {
        rx_conj(self.twist, self.ca, self.sa, rz_conj(c, s, i))
    }

    /// Parallel-axis shift for first moment `h` (about `O_i`) and mass `m`
    /// moved to the previous origin, offset `p = (a, 0, d)`:
    /// `2(h·p)𝟙 − h pᵀ − p hᵀ + m(|p|²𝟙 − p pᵀ)`.
    #[inline(always)]
    fn shift(&self, h: &Vector3<f64>, m: f64) -> Matrix3<f64> {
        let (a, d) = (self.a, self.d);
        let hp = h.x * a + h.z * d;
        let diag = 2.0 * hp + m * (a * a + d * d);
        let xx = diag - 2.0 * h.x * a - m * a * a;
        let yy = diag;
        let zz = diag - 2.0 * h.z * d - m * d * d;
        let xy = -h.y * a;
        let xz = -(h.x * d + h.z * a) - m * a * d;
        let yz = -h.y * d;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// Body inertia of this link (COM `c` and `I_c` in DH frame `{i}`)
    /// expressed in joint frame `J_i` about `O_{i−1}`.
    pub fn body_in_joint_frame(&self, m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        let cj = Vector3::new(self.a, 0.0, self.d) + self.rx(c);
        let rc = Matrix3::from_columns(&[
            self.rx(&ic.column(0).into_owned()),
            self.rx(&ic.column(1).into_owned()),
            self.rx(&ic.column(2).into_owned()),
        ]);
        let rirt = Matrix3::from_columns(&[
            self.rx(&rc.row(0).transpose()),
            self.rx(&rc.row(1).transpose()),
            self.rx(&rc.row(2).transpose()),
        ]);
        Inertia::from_com(m, &cj, &rirt)
    }

    /// The child origin in parent coordinates, `t = (a cos θ, a sin θ, d)`.
    #[inline(always)]
    pub fn offset(&self, c: f64, s: f64) -> Vector3<f64> {
        Vector3::new(self.a * c, self.a * s, self.d)
    }
}

/// What the recursions need of one link's constant step `J_i → J_{i+1}`
/// (pre-rotation): the rotation `R_i` and offset `p_i` (the child frame's
/// origin in `J_i`), with the next joint's `Rz(θ')` appended. Implemented by
/// [`DhGeom`] (`R = Rx(α)`, `p = (a, 0, d)`, exact twists) and by
/// [`Placement`] (any rigid placement); the recursions are generic over it
/// and monomorphised, so the DH path compiles to the code it had before.
pub(crate) trait Step: Copy {
    /// `R Rz(θ') x`: `J_{i+1}` → `J_i` coordinates.
    fn jrot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64>;
    /// `(R Rz(θ'))ᵀ x`: `J_i` → `J_{i+1}` coordinates.
    fn jrot_t(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64>;
    /// A `J_i` twist re-expressed in `J_{i+1}`.
    fn motion_next(&self, c: f64, s: f64, x: &Motion) -> Motion;
    /// A `J_{i+1}` wrench re-expressed in `J_i`.
    fn force_prev(&self, c: f64, s: f64, x: &Force) -> Force;
    /// A `J_{i+1}` inertia re-expressed in `J_i` about its origin.
    fn inertia_prev(&self, c: f64, s: f64, x: &Inertia) -> Inertia;
    /// `Rz(θ) p`: the child origin in the parent (pre-rotation) frame.
    fn offset(&self, c: f64, s: f64) -> Vector3<f64>;
    /// `Rz(θ) R`: the child frame's axes in the parent (pre-rotation) frame.
    fn rotation(&self, c: f64, s: f64) -> Matrix3<f64>;
    /// `u · p` (the height gained along the step when `u` is the vertical).
    fn rise(&self, u: &Vector3<f64>) -> f64;
    /// A body (mass `m`, COM `c`, inertia `I_c` about the COM, both in the
    /// step's child frame) in `J_i` about its origin.
    fn body_in_joint_frame(&self, m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia;
}

impl Step for DhGeom {
    #[inline(always)]
    fn jrot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        DhGeom::jrot(self, c, s, x)
    }
    #[inline(always)]
    fn jrot_t(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        DhGeom::jrot_t(self, c, s, x)
    }
    #[inline(always)]
    fn motion_next(&self, c: f64, s: f64, x: &Motion) -> Motion {
        DhGeom::motion_next(self, c, s, x)
    }
    #[inline(always)]
    fn force_prev(&self, c: f64, s: f64, x: &Force) -> Force {
        DhGeom::force_prev(self, c, s, x)
    }
    #[inline(always)]
    fn inertia_prev(&self, c: f64, s: f64, x: &Inertia) -> Inertia {
        DhGeom::inertia_prev(self, c, s, x)
    }
    #[inline(always)]
    fn offset(&self, c: f64, s: f64) -> Vector3<f64> {
        DhGeom::offset(self, c, s)
    }
    #[inline(always)]
    fn rotation(&self, c: f64, s: f64) -> Matrix3<f64> {
        link_rotation(self.ca, self.sa, c, s)
    }
    #[inline(always)]
    fn rise(&self, u: &Vector3<f64>) -> f64 {
        u.x * self.a + u.z * self.d
    }
    fn body_in_joint_frame(&self, m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        DhGeom::body_in_joint_frame(self, m, c, ic)
    }
}

/// A general constant rigid placement `x ↦ R x + p` (child frame → parent
/// frame): one link's step `J_i → J_{i+1}` (pre-rotation), or the base
/// placement (base frame ← `J_1` pre-rotation). `R` is a rotation matrix
/// (orthonormal to rounding), `p` in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
}

/// `Rz(θ) x` for `(c, s) = (cos θ, sin θ)`.
#[inline(always)]
fn rz(c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z)
}

/// `Rz(θ)ᵀ x`.
#[inline(always)]
pub(crate) fn rz_t(c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(c * x.x + s * x.y, -s * x.x + c * x.y, x.z)
}

impl Placement {
    pub const IDENTITY: Self = Self {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        p: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self ∘ o`: first `o`, then `self` (`x ↦ R (R_o x + p_o) + p`).
    #[cfg_attr(not(feature = "urdf"), allow(dead_code))]
    pub fn then(&self, o: &Self) -> Self {
        Self {
            r: self.r * o.r,
            p: self.r * o.p + self.p,
        }
    }
}

/// A general step prepared for the recursions: its rotation classified
/// once. `R = Rx(α)` (what a URDF `rpy = (α, 0, 0)` gives, as in the
/// modified-DH descriptions of the Panda) takes DH's twists, exact
/// signed permutations for `α = 0, ±π/2`; any other `R` the full products.
/// A rotation within `1e−15` of `Rx(±π/2)` is taken as exactly that (the
/// f64 `cos(π/2)` is 6.1e−17), as [`DhGeom::new`] does for `α`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChainStep {
    /// `R` (snapped to the exact twist when one was recognised).
    pub r: Matrix3<f64>,
    /// `p` (m), `J_i` coordinates.
    pub p: Vector3<f64>,
    /// `Some(twist)` when `R = Rx(α)`, with `(ca, sa) = (cos α, sin α)`.
    rx: Option<Twist>,
    ca: f64,
    sa: f64,
}

impl ChainStep {
    pub fn new(pl: &Placement) -> Self {
        let r = &pl.r;
        let x_axis_fixed = r[(0, 0)] == 1.0
            && r[(0, 1)] == 0.0
            && r[(0, 2)] == 0.0
            && r[(1, 0)] == 0.0
            && r[(2, 0)] == 0.0
            && r[(1, 1)] == r[(2, 2)]
            && r[(2, 1)] == -r[(1, 2)];
        let (ca, sa) = (r[(1, 1)], r[(2, 1)]);
        let rx = if !x_axis_fixed {
            None
        } else if ca == 1.0 && sa == 0.0 {
            Some((Twist::Zero, 1.0, 0.0))
        } else if libm::fabs(ca) <= 1e-15 && sa == 1.0 {
            Some((Twist::PlusHalfPi, 0.0, 1.0))
        } else if libm::fabs(ca) <= 1e-15 && sa == -1.0 {
            Some((Twist::MinusHalfPi, 0.0, -1.0))
        } else {
            Some((Twist::General, ca, sa))
        };
        match rx {
            Some((tw, ca, sa)) => Self {
                r: Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca),
                p: pl.p,
                rx: Some(tw),
                ca,
                sa,
            },
            None => Self {
                r: pl.r,
                p: pl.p,
                rx: None,
                ca: 1.0,
                sa: 0.0,
            },
        }
    }

    /// `R x`.
    #[inline(always)]
    fn rot(&self, x: &Vector3<f64>) -> Vector3<f64> {
        match self.rx {
            Some(tw) => rx(tw, self.ca, self.sa, x),
            None => self.r * x,
        }
    }

    /// `Rᵀ x`.
    #[inline(always)]
    fn rot_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        match self.rx {
            Some(tw) => rx_t(tw, self.ca, self.sa, x),
            None => self.r.tr_mul(x),
        }
    }
}

impl Step for ChainStep {
    #[inline(always)]
    fn jrot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        self.rot(&rz(c, s, x))
    }
    #[inline(always)]
    fn jrot_t(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        rz_t(c, s, &self.rot_t(x))
    }
    #[inline(always)]
    fn motion_next(&self, c: f64, s: f64, x: &Motion) -> Motion {
        Motion {
            v: self.jrot_t(c, s, &(x.v + x.w.cross(&self.p))),
            w: self.jrot_t(c, s, &x.w),
        }
    }
    #[inline(always)]
    fn force_prev(&self, c: f64, s: f64, x: &Force) -> Force {
        let f = self.jrot(c, s, &x.f);
        Force {
            n: self.jrot(c, s, &x.n) + self.p.cross(&f),
            f,
        }
    }
    #[inline(always)]
    fn inertia_prev(&self, c: f64, s: f64, x: &Inertia) -> Inertia {
        // Rz(θ') I Rz(θ')ᵀ by double angles, then R (·) Rᵀ.
        let t = rz_conj(c, s, &x.i);
        let rirt = match self.rx {
            Some(tw) => rx_conj(tw, self.ca, self.sa, t),
            None => {
                let [xx, xy, xz, yy, yz, zz] = t;
                let t = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
                let rirt = self.r * t * self.r.transpose();
                (rirt + rirt.transpose()) * 0.5
            }
        };
        let ha = self.jrot(c, s, &x.h);
        Inertia {
            m: x.m,
            h: ha + self.p * x.m,
            i: rirt + shift(&ha, &self.p, x.m),
        }
    }
    #[inline(always)]
    fn offset(&self, c: f64, s: f64) -> Vector3<f64> {
        rz(c, s, &self.p)
    }
    #[inline(always)]
    fn rotation(&self, c: f64, s: f64) -> Matrix3<f64> {
        match self.rx {
            Some(_) => link_rotation(self.ca, self.sa, c, s),
            None => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0) * self.r,
        }
    }
    #[inline(always)]
    fn rise(&self, u: &Vector3<f64>) -> f64 {
        u.dot(&self.p)
    }
    fn body_in_joint_frame(&self, m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        let rirt = self.r * ic * self.r.transpose();
        Inertia::from_com(
            m,
            &(self.r * c + self.p),
            &((rirt + rirt.transpose()) * 0.5),
        )
    }
}

/// Parallel-axis shift of a body with first moment `h` (about the child
/// origin, parent axes) and mass `m` to the parent origin, the child
/// origin at `p`: `2(h·p)𝟙 − h pᵀ − p hᵀ + m(|p|²𝟙 − p pᵀ)`.
#[inline(always)]
fn shift(h: &Vector3<f64>, p: &Vector3<f64>, m: f64) -> Matrix3<f64> {
    let hp = h * p.transpose();
    Matrix3::identity() * (2.0 * h.dot(p) + m * p.norm_squared())
        - hp
        - hp.transpose()
        - p * p.transpose() * m
}
