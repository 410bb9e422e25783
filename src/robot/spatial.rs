//! Private spatial-vector helpers for the recursions: twists `[v; ω]` and
//! wrenches `[f; n]` as pairs of 3-vectors, body inertias in (m, h = m c,
//! I_O) form, and the joint transform of one standard-DH link.

use nalgebra::{Matrix3, Vector3};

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

    #[inline(always)]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            m: self.m + o.m,
            h: self.h + o.h,
            i: self.i + o.i,
        }
    }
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
}

impl DhGeom {
    pub fn new(a: f64, d: f64, alpha: f64) -> Self {
        let (sa, ca) = libm::sincos(alpha);
        Self {
            a,
            d,
            ca,
            sa,
            r: Vector3::new(a, d * sa, d * ca),
        }
    }

    /// The joint's unit twist in the child frame, `S = [z' × r; z']`.
    #[inline(always)]
    pub fn axis(&self) -> Motion {
        Motion {
            v: Vector3::new(0.0, self.a * self.ca, -self.a * self.sa),
            w: Vector3::new(0.0, self.sa, self.ca),
        }
    }

    /// `R x = Rz(θ) Rx(α) x` (child coordinates → parent coordinates).
    #[inline(always)]
    pub fn rot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let y = self.ca * x.y - self.sa * x.z;
        let z = self.sa * x.y + self.ca * x.z;
        Vector3::new(c * x.x - s * y, s * x.x + c * y, z)
    }

    /// `Rᵀ x` (parent coordinates → child coordinates).
    #[inline(always)]
    pub fn rot_t(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let x0 = c * x.x + s * x.y;
        let y0 = -s * x.x + c * x.y;
        Vector3::new(
            x0,
            self.ca * y0 + self.sa * x.z,
            -self.sa * y0 + self.ca * x.z,
        )
    }

    /// The child origin in parent coordinates, `t = (a cos θ, a sin θ, d)`.
    #[inline(always)]
    pub fn offset(&self, c: f64, s: f64) -> Vector3<f64> {
        Vector3::new(self.a * c, self.a * s, self.d)
    }

    /// A parent-frame twist re-expressed in the child frame at its origin.
    #[inline(always)]
    pub fn motion_to_child(&self, c: f64, s: f64, x: &Motion) -> Motion {
        let w = self.rot_t(c, s, &x.w);
        Motion {
            v: self.rot_t(c, s, &x.v) + w.cross(&self.r),
            w,
        }
    }

    /// A child-frame wrench re-expressed in the parent frame about its origin.
    #[inline(always)]
    pub fn force_to_parent(&self, c: f64, s: f64, x: &Force) -> Force {
        Force {
            f: self.rot(c, s, &x.f),
            n: self.rot(c, s, &(x.n + self.r.cross(&x.f))),
        }
    }

    /// A child-frame inertia re-expressed in the parent frame about its origin.
    #[inline]
    pub fn inertia_to_parent(&self, c: f64, s: f64, x: &Inertia) -> Inertia {
        // R I Rᵀ column by column, then the parallel-axis shift by t.
        let ri = Matrix3::from_columns(&[
            self.rot(c, s, &x.i.column(0).into_owned()),
            self.rot(c, s, &x.i.column(1).into_owned()),
            self.rot(c, s, &x.i.column(2).into_owned()),
        ]);
        let rirt = Matrix3::from_columns(&[
            self.rot(c, s, &ri.row(0).transpose()),
            self.rot(c, s, &ri.row(1).transpose()),
            self.rot(c, s, &ri.row(2).transpose()),
        ])
        .transpose();
        let ha = self.rot(c, s, &x.h);
        let t = self.offset(c, s);
        let ht = ha * t.transpose();
        let shift = Matrix3::identity() * (2.0 * ha.dot(&t) + x.m * t.norm_squared())
            - ht
            - ht.transpose()
            - t * t.transpose() * x.m;
        Inertia {
            m: x.m,
            h: ha + t * x.m,
            i: rirt + shift,
        }
    }
}
