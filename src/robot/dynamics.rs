//! Rigid-body dynamics by recursions over the body frames:
//! recursive Newton–Euler, the composite-rigid-body mass matrix, the
//! Christoffel-consistent Coriolis matrix and the Slotine–Li pass.
//!
//! Every recursion works with body twists `V_i = [v_i; ω_i]` of frame `{i}`
//! in frame `{i}` and wrenches about frame origins (see [`super::spatial`]);
//! gravity enters as an upward base acceleration `[0, 0, 9.81; 0]`.

use nalgebra::{SMatrix, SVector, Vector3};

use super::error::{RobotError, StateInput};
use super::kinematics::trig;
use super::spatial::{Force, Inertia, Motion};
use super::{check_finite, SerialArm, GRAVITY};

impl<const N: usize> SerialArm<N> {
    /// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` by the recursive
    /// Newton–Euler algorithm (one O(N) forward and backward pass),
    /// armature included.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(&trig(q), qd, qdd, GRAVITY)
    }

    /// `τ_r = M(q) q̈_r + C(q, q̇) q̇_r + G(q)` in one O(N) recursive pass
    /// (the Slotine–Li form), with the same Christoffel-consistent `C` as
    /// [`SerialArm::coriolis_matrix`]; armature included. With
    /// `q̇_r = q̇` it equals [`SerialArm::inverse_dynamics`].
    pub fn inverse_dynamics_ref(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qd_ref: &SVector<f64, N>,
        qdd_ref: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.slotine_li(&trig(q), qd, qd_ref, qdd_ref, GRAVITY)
    }

    /// Joint-space inertia `M(q)` (composite rigid bodies, armature on the
    /// diagonal). Symmetric positive definite for a valid model.
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.crba(&trig(q))
    }

    /// The Christoffel-consistent Coriolis matrix `C(q, q̇)`:
    /// `C_ij = Σ_k Γ_ijk q̇_k`, `Γ_ijk = ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk)`,
    /// so that `Ṁ = C + Cᵀ` (and `Ṁ − 2C` is skew). Column `j` is the
    /// Slotine–Li pass with `q̇_r = e_j`, no acceleration and no gravity.
    pub fn coriolis_matrix(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let cs = trig(q);
        let mut c = SMatrix::<f64, N, N>::zeros();
        let zero = SVector::<f64, N>::zeros();
        for j in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[j] = 1.0;
            c.set_column(j, &self.slotine_li(&cs, qd, &e, &zero, 0.0));
        }
        c
    }

    /// Gravity torque `G(q) = ∂U/∂q`.
    pub fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let cs = trig(q);
        let mut a = Motion {
            v: Vector3::new(0.0, 0.0, GRAVITY),
            w: Vector3::zeros(),
        };
        let mut f = [Force::ZERO; N];
        for k in 0..N {
            let (c, s) = cs[k];
            a = self.geom[k].motion_to_child(c, s, &a);
            f[k] = self.body[k].mul(&a);
        }
        let mut tau = SVector::<f64, N>::zeros();
        let mut acc = Force::ZERO;
        for k in (0..N).rev() {
            let (c, s) = cs[k];
            acc = acc.add(&f[k]);
            tau[k] = self.geom[k].axis().dot(&acc);
            acc = self.geom[k].force_to_parent(c, s, &acc);
        }
        tau
    }

    /// Kinetic energy `T = ½ Σ V_iᵀ M_i V_i + ½ Σ I_a,i q̇_i²` from the body
    /// twists (equal to `½ q̇ᵀ M(q) q̇`).
    pub fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        let cs = trig(q);
        let mut v = Motion::ZERO;
        let mut t = 0.0;
        for k in 0..N {
            let (c, s) = cs[k];
            let g = &self.geom[k];
            v = g.motion_to_child(c, s, &v).add(&g.axis().scale(qd[k]));
            t += v.dot(&self.body[k].mul(&v)) + self.armature[k] * qd[k] * qd[k];
        }
        0.5 * t
    }

    /// Potential energy `U = Σ m_i g z_i` of the link centres of mass
    /// (zero at base height).
    pub fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let cs = trig(q);
        // Only the third row of each world rotation and the height matter.
        let mut row = Vector3::new(0.0, 0.0, 1.0);
        let mut z = 0.0;
        let mut u = 0.0;
        for k in 0..N {
            let (c, s) = cs[k];
            let g = &self.geom[k];
            z += row.dot(&g.offset(c, s));
            // Third row of R_{0,k} = (R_{0,k−1}ᵀ ẑ)ᵀ mapped through Rz Rx.
            row = g.rot_t(c, s, &row);
            u += self.body[k].m * z + row.dot(&self.body[k].h);
        }
        u * GRAVITY
    }

    /// Joint accelerations `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` (Cholesky
    /// solve), for the simulator.
    ///
    /// # Errors
    /// [`RobotError::NonFinite`] for a NaN or infinite entry of `q`, `q̇` or
    /// `τ`; [`RobotError::SingularMassMatrix`] if `M` fails its Cholesky
    /// factorisation (impossible for a validated model).
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, RobotError> {
        check_finite(q, StateInput::Position)?;
        check_finite(qd, StateInput::Velocity)?;
        check_finite(tau, StateInput::Torque)?;
        let cs = trig(q);
        let m = self.crba(&cs);
        let bias = self.rnea(&cs, qd, &SVector::zeros(), GRAVITY);
        let chol = nalgebra::Cholesky::new(m).ok_or(RobotError::SingularMassMatrix)?;
        let qdd = chol.solve(&(tau - bias));
        if qdd.iter().all(|x| x.is_finite()) {
            Ok(qdd)
        } else {
            Err(RobotError::SingularMassMatrix)
        }
    }

    /// RNEA on precomputed trigonometry; `g` is the gravity magnitude.
    pub(crate) fn rnea(
        &self,
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        g: f64,
    ) -> SVector<f64, N> {
        let mut v = Motion::ZERO;
        let mut a = Motion {
            v: Vector3::new(0.0, 0.0, g),
            w: Vector3::zeros(),
        };
        let mut f = [Force::ZERO; N];
        for k in 0..N {
            let (c, s) = cs[k];
            let geo = &self.geom[k];
            let sk = geo.axis();
            v = geo.motion_to_child(c, s, &v).add(&sk.scale(qd[k]));
            a = geo
                .motion_to_child(c, s, &a)
                .add(&sk.scale(qdd[k]))
                .add(&v.ad(&sk).scale(qd[k]));
            let body = &self.body[k];
            f[k] = body.mul(&a).add(&v.ad_star(&body.mul(&v)));
        }
        let mut tau = SVector::<f64, N>::zeros();
        let mut acc = Force::ZERO;
        for k in (0..N).rev() {
            let (c, s) = cs[k];
            acc = acc.add(&f[k]);
            tau[k] = self.geom[k].axis().dot(&acc) + self.armature[k] * qdd[k];
            acc = self.geom[k].force_to_parent(c, s, &acc);
        }
        tau
    }

    /// The Slotine–Li pass (proofs-notes/dynamics.md):
    /// `V_r,i = X_i V_r,i−1 + S_i q̇_r,i`,
    /// `A_r,i = X_i A_r,i−1 + S_i q̈_r,i + q̇_i ad_{V_r,i} S_i`,
    /// `F_i = M_i A_r,i + ½(M_i ad_{V_i} V_r,i − ad_{V_i}ᵀ M_i V_r,i − ad_{V_r,i}ᵀ M_i V_i)`.
    pub(crate) fn slotine_li(
        &self,
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
        qdr: &SVector<f64, N>,
        qddr: &SVector<f64, N>,
        g: f64,
    ) -> SVector<f64, N> {
        let mut v = Motion::ZERO;
        let mut vr = Motion::ZERO;
        let mut ar = Motion {
            v: Vector3::new(0.0, 0.0, g),
            w: Vector3::zeros(),
        };
        let mut f = [Force::ZERO; N];
        for k in 0..N {
            let (c, s) = cs[k];
            let geo = &self.geom[k];
            let sk = geo.axis();
            v = geo.motion_to_child(c, s, &v).add(&sk.scale(qd[k]));
            vr = geo.motion_to_child(c, s, &vr).add(&sk.scale(qdr[k]));
            ar = geo
                .motion_to_child(c, s, &ar)
                .add(&sk.scale(qddr[k]))
                .add(&vr.ad(&sk).scale(qd[k]));
            let body = &self.body[k];
            let skew = body
                .mul(&v.ad(&vr))
                .add(&v.ad_star(&body.mul(&vr)))
                .add(&vr.ad_star(&body.mul(&v)));
            f[k] = body.mul(&ar).add(&skew.scale(0.5));
        }
        let mut tau = SVector::<f64, N>::zeros();
        let mut acc = Force::ZERO;
        for k in (0..N).rev() {
            let (c, s) = cs[k];
            acc = acc.add(&f[k]);
            tau[k] = self.geom[k].axis().dot(&acc) + self.armature[k] * qddr[k];
            acc = self.geom[k].force_to_parent(c, s, &acc);
        }
        tau
    }

    /// Composite-rigid-body mass matrix. The composite of links `k..N` is
    /// carried into frame `{k−1}`, where joint `k`'s axis is `ẑ`; its unit
    /// wrench `[ẑ × h; I ẑ]` is then moved down the chain, and its moment's
    /// `ẑ` component in each ancestor's joint frame is `M_jk`.
    pub(crate) fn crba(&self, cs: &[(f64, f64); N]) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        let mut comp = Inertia::ZERO;
        for k in (0..N).rev() {
            let (c, s) = cs[k];
            comp = self.geom[k].inertia_to_parent(c, s, &comp.add(&self.body[k]));
            let mut f = Force {
                f: Vector3::new(-comp.h.y, comp.h.x, 0.0),
                n: comp.i.column(2).into_owned(),
            };
            m[(k, k)] = f.n.z + self.armature[k];
            for j in (0..k).rev() {
                let (c, s) = cs[j];
                // From frame {j+1} (joint j+1's parent frame is {j}'s child).
                f = self.geom[j].force_to_parent(c, s, &f);
                m[(j, k)] = f.n.z;
                m[(k, j)] = f.n.z;
            }
        }
        m
    }
}
