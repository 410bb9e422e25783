//! Forward kinematics, the body Jacobian `J_b` of the controlled frame (the
//! flange, or the tool centre point when a tool is set) and its time
//! derivative, by the generic DH chain or the UR5e closed forms; the tool
//! transform `g · T`, `Ad_{T⁻¹} J` is applied last (`super::tool`).

use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3};

use super::mounted::ToolFrame;
use super::spatial::{trig, Motion, Placement, Step};
use super::{out_of_line, Geometry, SerialArm};
use crate::se3::Pose;

/// [`trig`] without joint 1: the dynamics recursions never read `q₁`
/// (the base rotation about gravity changes none of them), so its `sincos`
/// is skipped and a placeholder stored.
#[inline(always)]
pub(crate) fn trig_dyn<const N: usize>(q: &SVector<f64, N>) -> [(f64, f64); N] {
    core::array::from_fn(|k| {
        if k == 0 {
            (1.0, 0.0)
        } else {
            let (s, c) = libm::sincos(q[k]);
            (c, s)
        }
    })
}

/// The joint angles' cosines and sines, computed once and shared by the
/// `*_at` methods (a control step evaluates several quantities at one `q`,
/// and the six `sincos` calls are a large part of each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTrig<const N: usize> {
    pub(crate) cs: [(f64, f64); N],
}

impl<const N: usize> JointTrig<N> {
    /// `(cos q_k, sin q_k)` for every joint (NaN for a non-finite `q_k`).
    pub fn new(q: &SVector<f64, N>) -> Self {
        Self { cs: trig(q) }
    }

    /// `(cos q_k, sin q_k)` of joint `k` (0-based), or `None` past the end.
    pub fn get(&self, k: usize) -> Option<(f64, f64)> {
        self.cs.get(k).copied()
    }
}

#[inline(always)]
fn col<const N: usize>(j: &SMatrix<f64, 6, N>, k: usize) -> Motion {
    Motion {
        v: Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]),
        w: Vector3::new(j[(3, k)], j[(4, k)], j[(5, k)]),
    }
}

#[inline(always)]
fn set_col<const N: usize>(j: &mut SMatrix<f64, 6, N>, k: usize, m: &Motion) {
    j[(0, k)] = m.v.x;
    j[(1, k)] = m.v.y;
    j[(2, k)] = m.v.z;
    j[(3, k)] = m.w.x;
    j[(4, k)] = m.w.y;
    j[(5, k)] = m.w.z;
}

impl<const N: usize> SerialArm<N> {
    /// Base-to-flange pose `T_{0N}(q) = A₁(q₁) ⋯ A_N(q_N)`, as a [`Pose`];
    /// with a tool `T` ([`SerialArm::with_tool`]), the TCP's pose
    /// `T_{0N}(q) · T`.
    ///
    /// Uses the UR5e closed form when [`SerialArm::uses_closed_form`].
    /// Non-finite `q` gives a pose with NaN entries.
    pub fn forward_kinematics(&self, q: &SVector<f64, N>) -> Pose {
        if let Some(t) = &self.tool {
            return self.tcp_fk(t, &trig(q));
        }
        self.flange_fk(&trig(q))
    }

    /// [`SerialArm::forward_kinematics`] on precomputed [`JointTrig`] (the
    /// same bits).
    pub fn forward_kinematics_at(&self, t: &JointTrig<N>) -> Pose {
        if let Some(tool) = &self.tool {
            return self.tcp_fk(tool, &t.cs);
        }
        self.flange_fk(&t.cs)
    }

    /// [`SerialArm::forward_kinematics`] with a tool, out of line so that
    /// the tool-less path keeps its code.
    #[cold]
    #[inline(never)]
    fn tcp_fk(&self, t: &ToolFrame, cs: &[(f64, f64); N]) -> Pose {
        t.pose_of(&self.flange_fk(cs))
    }

    /// The flange's pose from `(cos, sin)` pairs.
    #[inline(always)]
    fn flange_fk(&self, cs: &[(f64, f64); N]) -> Pose {
        let (r, p) = match &self.closed_form {
            Some(g) => g.fk_cs(&to6(cs)),
            None => self.chain_fk(cs),
        };
        Pose::new(Rotation3::from_matrix_unchecked(r), p)
    }

    /// Body Jacobian `J_b(q)` of the flange: column `i` is joint `i`'s unit
    /// twist seen in the flange frame, rows `[v; ω]`, so that the flange's
    /// body twist is `V = J_b q̇` (`ġ = g V̂`). With a tool `T`, the TCP's:
    /// `J_tcp = Ad_{T⁻¹} J_b`, rows `[v; ω]` of the TCP in the TCP frame.
    ///
    /// `J_b` does not depend on `q₁` (turning the whole arm about the base
    /// axis changes no relative pose), so `q₁` is not read.
    pub fn body_jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        self.jacobian_at(&trig_dyn(q))
    }

    /// [`SerialArm::body_jacobian`] on precomputed [`JointTrig`] (the same
    /// bits: joint 1's entry is replaced by the placeholder `(1, 0)` that
    /// `body_jacobian` uses, since `J_b` does not depend on `q₁`).
    pub fn body_jacobian_at(&self, t: &JointTrig<N>) -> SMatrix<f64, 6, N> {
        let mut cs = t.cs;
        if let Some(first) = cs.first_mut() {
            *first = (1.0, 0.0);
        }
        self.jacobian_at(&cs)
    }

    /// `J_b` (of the TCP, with a tool) from `(cos, sin)` pairs; entry 0 may
    /// be a placeholder.
    fn jacobian_at(&self, cs: &[(f64, f64); N]) -> SMatrix<f64, 6, N> {
        // The tool is checked first and handled out of line, so the
        // tool-less arm runs the flange code unchanged (no copy, no spill).
        if let Some(t) = &self.tool {
            return self.tcp_jacobian_at(t, cs);
        }
        self.flange_jacobian_at(cs)
    }

    #[cold]
    #[inline(never)]
    fn tcp_jacobian_at(&self, t: &ToolFrame, cs: &[(f64, f64); N]) -> SMatrix<f64, 6, N> {
        let mut j = self.flange_jacobian_at(cs);
        t.apply(&mut j);
        j
    }

    /// The flange's `J_b` from `(cos, sin)` pairs.
    #[inline(always)]
    fn flange_jacobian_at(&self, cs: &[(f64, f64); N]) -> SMatrix<f64, 6, N> {
        match &self.closed_form {
            Some(g) => widen(&g.jacobian_cs(&to6(cs))),
            None => self.chain_kinematics(cs).2,
        }
    }

    /// Pose and body Jacobian together, sharing the trigonometry and the
    /// chain products (what a controller needs every step); of the TCP when
    /// a tool is set.
    pub fn kinematics(&self, q: &SVector<f64, N>) -> (Pose, SMatrix<f64, 6, N>) {
        self.kinematics_at(&JointTrig::new(q))
    }

    /// Pose, `J_b` and `J̇_b` along `q̇` in one pass (what GIC's feed-forward
    /// terms need).
    pub fn kinematics_and_derivative(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (Pose, SMatrix<f64, 6, N>, SMatrix<f64, 6, N>) {
        self.kinematics_and_derivative_at(&JointTrig::new(q), qd)
    }

    /// [`SerialArm::kinematics_and_derivative`] on precomputed [`JointTrig`].
    #[inline]
    pub fn kinematics_and_derivative_at(
        &self,
        t: &JointTrig<N>,
        qd: &SVector<f64, N>,
    ) -> (Pose, SMatrix<f64, 6, N>, SMatrix<f64, 6, N>) {
        let (pose, j) = self.kinematics_at(t);
        let jd = jacobian_dot_from(&j, qd);
        (pose, j, jd)
    }

    /// [`SerialArm::kinematics`] on precomputed [`JointTrig`].
    // Out of line, as the optimiser chose before tools existed: inlined into
    // its callers it costs 25–35 instructions more per call.
    #[inline(never)]
    pub fn kinematics_at(&self, t: &JointTrig<N>) -> (Pose, SMatrix<f64, 6, N>) {
        if let Some(tool) = &self.tool {
            return self.tcp_kinematics_at(tool, &t.cs);
        }
        self.flange_kinematics_at(&t.cs)
    }

    #[cold]
    #[inline(never)]
    fn tcp_kinematics_at(
        &self,
        tool: &ToolFrame,
        cs: &[(f64, f64); N],
    ) -> (Pose, SMatrix<f64, 6, N>) {
        let (pose, mut j) = self.flange_kinematics_at(cs);
        tool.apply(&mut j);
        (tool.pose_of(&pose), j)
    }

    /// The flange's pose and `J_b` from `(cos, sin)` pairs.
    #[inline(always)]
    fn flange_kinematics_at(&self, cs: &[(f64, f64); N]) -> (Pose, SMatrix<f64, 6, N>) {
        let (r, p, j) = match &self.closed_form {
            Some(g) => {
                let (r, p, j6) = g.kinematics_cs(&to6(cs));
                (r, p, widen(&j6))
            }
            None => self.chain_kinematics(cs),
        };
        (Pose::new(Rotation3::from_matrix_unchecked(r), p), j)
    }

    /// `J̇_b(q, q̇)`, the time derivative of [`SerialArm::body_jacobian`] along
    /// `q̇`: column `i` is `ad_{J_i} Σ_{j>i} J_j q̇_j` (see proofs-notes/dynamics.md).
    /// With a tool, of `J_tcp` (the same formula on its columns, equal to
    /// `Ad_{T⁻¹} J̇_b`).
    pub fn body_jacobian_dot(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, 6, N> {
        self.jacobian_and_derivative(q, qd).1
    }

    /// `(J_b, J̇_b)` from one Jacobian evaluation.
    pub fn jacobian_and_derivative(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, 6, N>, SMatrix<f64, 6, N>) {
        let j = self.body_jacobian(q);
        let jd = jacobian_dot_from(&j, qd);
        (j, jd)
    }

    /// The trigonometry the dynamics read: all joints but `q₁` for a DH
    /// arm (`J_1`'s `ẑ` is vertical, see [`trig_dyn`]), every joint for a
    /// general base placement (gravity in `J_1` depends on `q₁`).
    #[inline(always)]
    pub(crate) fn dyn_trig(&self, q: &SVector<f64, N>) -> [(f64, f64); N] {
        match &self.geom {
            Geometry::Dh(_) => trig_dyn(q),
            Geometry::General(_) => trig(q),
        }
    }

    /// Generic chain: world rotation and origin of the flange frame.
    #[inline(never)]
    pub(crate) fn chain_fk(&self, cs: &[(f64, f64); N]) -> (Matrix3<f64>, Vector3<f64>) {
        match &self.geom {
            Geometry::Dh(geo) => chain_fk_in(geo, cs, Matrix3::identity(), Vector3::zeros()),
            Geometry::General(ch) => {
                out_of_line(|| chain_fk_in(&ch.steps, cs, ch.base.r, ch.base.p))
            }
        }
    }

    /// Generic chain: pose and `J_b` from world axes, column
    /// `i = [R_Nᵀ(ẑ_{i−1} × (p_N − o_{i−1})); R_Nᵀ ẑ_{i−1}]`.
    #[inline(never)]
    pub(crate) fn chain_kinematics(
        &self,
        cs: &[(f64, f64); N],
    ) -> (Matrix3<f64>, Vector3<f64>, SMatrix<f64, 6, N>) {
        match &self.geom {
            Geometry::Dh(geo) => chain_kinematics_in(geo, cs, &Placement::IDENTITY),
            Geometry::General(ch) => out_of_line(|| chain_kinematics_in(&ch.steps, cs, &ch.base)),
        }
    }
}

/// The chain's tip pose, starting from the base placement `(r, p)`.
fn chain_fk_in<G: Step, const N: usize>(
    geom: &[G; N],
    cs: &[(f64, f64); N],
    mut r: Matrix3<f64>,
    mut p: Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>) {
    for (k, g) in geom.iter().enumerate() {
        let (c, s) = cs[k];
        p += r * g.offset(c, s);
        r *= g.rotation(c, s);
    }
    (r, p)
}

/// The chain's tip pose and `J_b`, starting from the base placement.
fn chain_kinematics_in<G: Step, const N: usize>(
    geom: &[G; N],
    cs: &[(f64, f64); N],
    base: &Placement,
) -> (Matrix3<f64>, Vector3<f64>, SMatrix<f64, 6, N>) {
    let mut z = [Vector3::zeros(); N];
    let mut o = [Vector3::zeros(); N];
    let mut r = base.r;
    let mut p = base.p;
    for (k, g) in geom.iter().enumerate() {
        z[k] = r.column(2).into_owned();
        o[k] = p;
        let (c, s) = cs[k];
        p += r * g.offset(c, s);
        r *= g.rotation(c, s);
    }
    let mut j = SMatrix::<f64, 6, N>::zeros();
    let rt = r.transpose();
    for k in 0..N {
        let m = Motion {
            v: rt * z[k].cross(&(p - o[k])),
            w: rt * z[k],
        };
        set_col(&mut j, k, &m);
    }
    (r, p, j)
}

/// `J̇_b` from `J_b` and `q̇`: `J̇_i = ad_{J_i} W_i`, `W_i = Σ_{j>i} J_j q̇_j`.
#[inline]
pub(crate) fn jacobian_dot_from<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    qd: &SVector<f64, N>,
) -> SMatrix<f64, 6, N> {
    let mut jd = SMatrix::<f64, 6, N>::zeros();
    let mut w = Motion::ZERO;
    for k in (0..N).rev() {
        let jk = col(j, k);
        set_col(&mut jd, k, &jk.ad(&w));
        w = w.add(&jk.scale(qd[k]));
    }
    jd
}

/// A 6×6 closed-form Jacobian as `6 × N` (only called when `N = 6`).
#[inline(always)]
fn widen<const N: usize>(j6: &nalgebra::Matrix6<f64>) -> SMatrix<f64, 6, N> {
    SMatrix::<f64, 6, N>::from_fn(|i, k| if k < 6 { j6[(i, k)] } else { 0.0 })
}

#[inline(always)]
fn to6<const N: usize>(cs: &[(f64, f64); N]) -> [(f64, f64); 6] {
    core::array::from_fn(|k| if k < N { cs[k] } else { (1.0, 0.0) })
}
