//! Rigid-body dynamics by recursions over the body frames:
//! recursive Newton–Euler, the composite-rigid-body mass matrix, the
//! Christoffel-consistent Coriolis matrix and the Slotine–Li pass.
//!
//! Every recursion works in joint frames: `J_i` is DH frame `{i−1}` turned
//! by `Rz(q_i)`, so it moves with link `i`, its origin lies on joint `i`'s
//! axis and its `ẑ` is that axis; the joint's unit twist is `S = [0; ẑ]`.
//! Link `i`'s inertia is constant in `J_i`. `J_i → J_{i+1}` is the rotation
//! `Rx(α_i) Rz(q_{i+1})` and the offset `p_i = (a_i, 0, d_i)`. Twists are
//! `[v; ω]` of the link at `J_i`'s origin, wrenches are about that origin;
//! gravity enters as an upward base acceleration `[0, 0, 9.81; 0]`.
//!
//! On the general joint model (`super::general`) the step is any rigid
//! placement `(R_i, p_i)` and a base placement `B` precedes `J_1`; the
//! recursions are generic over `spatial::Step` and the upward base
//! acceleration in `J_1` is `9.81 · Rz(q₁)ᵀ R_Bᵀ ẑ`, so there link 1's
//! wrench is formed and `q₁`'s trigonometry read (the DH shortcuts below
//! assume `J_1`'s `ẑ` vertical; the const parameter `VB` selects them:
//! `true` for DH and for a general chain whose base placement keeps the
//! vertical, `R_Bᵀẑ = ẑ` exactly, as the Panda's does, where the upward
//! base acceleration in `J_1` is exactly `(0, 0, g)` whatever `q₁`).

use nalgebra::{SMatrix, SVector, Vector3};

use super::error::{RobotError, StateInput};
use super::kinematics::JointTrig;
use super::spatial::{Force, Inertia, Motion, Step};

use super::{check_finite, out_of_line, Geometry, SerialArm, GRAVITY};

impl<const N: usize> SerialArm<N> {
    /// Inverse dynamics, paper eq. robot_dynamics with `T_e = 0`:
    /// `T = M(q) q̈ + C(q, q̇) q̇ + G(q)`, by the recursive Newton–Euler
    /// algorithm (one O(N) outward and inward pass), armature included.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(&self.dyn_trig(q), qd, qdd, GRAVITY)
    }

    /// `τ_r = M(q) q̈_r + C(q, q̇) q̇_r + G(q)` in one O(N) recursive pass
    /// (the Slotine–Li form), with the same Christoffel-consistent `C` as
    /// [`SerialArm::coriolis_matrix`]; armature included. With
    /// `q̇_r = q̇` it equals [`SerialArm::inverse_dynamics`].
    ///
    /// This is the joint-space image of a task-space feed-forward
    /// `J_bᵀ(M̃ V̇ + C̃ V + G̃)` (paper eq. robot_dynamics_eef) when
    /// `q̇_r = J_b⁻¹ V` and `q̈_r = J_b⁻¹(V̇ − J̇_b q̇_r)`.
    pub fn inverse_dynamics_ref(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qd_ref: &SVector<f64, N>,
        qdd_ref: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.slotine_li(&self.dyn_trig(q), qd, qd_ref, qdd_ref, GRAVITY)
    }

    /// Joint-space inertia `M(q)` (composite rigid bodies, armature on the
    /// diagonal). Symmetric positive definite for a valid model.
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.crba(&self.dyn_trig(q))
    }

    /// The Christoffel-consistent Coriolis matrix `C(q, q̇)`:
    /// `C_ij = Σ_k Γ_ijk q̇_k`, `Γ_ijk = ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk)`,
    /// so that `Ṁ = C + Cᵀ` (and `Ṁ − 2C` is skew).
    ///
    /// O(N²): with composite inertia `I^C_j`, its time derivative `İ^C_j`
    /// and composite momentum `h^C_j` of links `j..N`, and joint axis `S_j`
    /// with rate `Ṡ_j`, `C_ij = S_iᵀ(I^C_j Ṡ_j + ½İ^C_j S_j + ½ S_j ×* h^C_j)`
    /// for `i ≤ j` and `C_ji = Ṡ_iᵀ I^C_j S_j + S_iᵀ(½İ^C_j S_j − ½ S_j ×* h^C_j)`
    /// (proofs-notes/dynamics.md).
    pub fn coriolis_matrix(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.coriolis(&self.dyn_trig(q), qd)
    }

    /// Gravity torque `G(q) = ∂U/∂q`.
    pub fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.gravity_pass(&self.dyn_trig(q))
    }

    /// The gravity torque of the arm alone, without the payload of
    /// [`SerialArm::with_payload`] (N·m): what a robot that compensates only
    /// its own links adds. Equal to [`SerialArm::gravity`] bit for bit when
    /// no payload is set.
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::{Matrix3, Vector3, Vector6};
    /// let bare = SerialArm::ur5e();
    /// let loaded = bare.clone().with_payload(1.0, Vector3::new(0.0, 0.0, 0.05), Matrix3::zeros()).unwrap();
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// assert!((loaded.arm_gravity(&q) - bare.gravity(&q)).norm() < 1e-12);
    /// assert_eq!(bare.arm_gravity(&q), bare.gravity(&q));
    /// ```
    pub fn arm_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.arm_gravity_at(&JointTrig::new(q))
    }

    /// Kinetic energy `T = ½ Σ V_iᵀ M_i V_i + ½ Σ I_a,i q̇_i²` from the body
    /// twists (equal to `½ q̇ᵀ M(q) q̇`).
    pub fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.kinetic(&self.dyn_trig(q), qd)
    }

    /// [`SerialArm::kinetic_energy`] on precomputed [`JointTrig`].
    pub fn kinetic_energy_at(&self, t: &JointTrig<N>, qd: &SVector<f64, N>) -> f64 {
        self.kinetic(&t.cs, qd)
    }

    /// `½ Σ V_iᵀ M_i V_i + ½ Σ I_a,i q̇_i²`; joint 1's trigonometry is not read.
    fn kinetic(&self, cs: &[(f64, f64); N], qd: &SVector<f64, N>) -> f64 {
        match &self.geom {
            Geometry::Dh(geo) => self.kinetic_in(geo, cs, qd),
            Geometry::General(ch) => out_of_line(|| self.kinetic_in(&ch.steps, cs, qd)),
        }
    }

    fn kinetic_in<G: Step>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
    ) -> f64 {
        let mut v = Motion::ZERO;
        let mut t = 0.0;
        for k in 0..N {
            if k > 0 {
                let (c, s) = cs[k];
                v = geom[k - 1].motion_next(c, s, &v);
            }
            v.w.z += qd[k];
            t += v.dot(&self.body[k].mul(&v)) + self.armature[k] * qd[k] * qd[k];
        }
        0.5 * t
    }

    /// Potential energy `U = Σ m_i g z_i` of the link centres of mass
    /// (zero at base height).
    pub fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let cs = self.dyn_trig(q);
        match &self.geom {
            // J_1 shares the base's vertical and origin.
            Geometry::Dh(geo) => self.potential_in(geo, &cs, Vector3::new(0.0, 0.0, 1.0), 0.0),
            // The vertical in J_1 from the base rotation and q₁; J_1's
            // origin is at the base placement's height.
            Geometry::General(ch) => out_of_line(|| {
                self.potential_in(&ch.steps, &cs, ch.gravity_j1(&cs, 1.0), ch.base.p.z)
            }),
        }
    }

    /// `U` from the world vertical `up` in `J_1` and `J_1`'s height `z`.
    fn potential_in<G: Step>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        mut up: Vector3<f64>,
        mut z: f64,
    ) -> f64 {
        // The world vertical `up` seen in joint frame J_k, and the height
        // `z` of J_k's origin.
        let mut u = 0.0;
        for k in 0..N {
            if k > 0 {
                let (c, s) = cs[k];
                let g = &geom[k - 1];
                z += g.rise(&up);
                up = g.jrot_t(c, s, &up);
            }
            u += self.body[k].m * z + up.dot(&self.body[k].h);
        }
        u * GRAVITY
    }

    /// Joint accelerations `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))`, paper eq.
    /// robot_dynamics solved for `q̈` (Cholesky), for the simulator.
    ///
    /// # Errors
    /// [`RobotError::NonFinite`] for a NaN or infinite entry of `q`, `q̇` or
    /// `τ`; [`RobotError::SingularMassMatrix`] if `M` fails its Cholesky
    /// factorisation (impossible for the presets and for validated tables of
    /// physical scale; a table whose inertias span hundreds of orders of
    /// magnitude, e.g. 1e300 beside 1e−308, can round `M` to indefinite);
    /// [`RobotError::Overflow`] if finite but huge inputs overflow.
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, RobotError> {
        check_finite(q, StateInput::Position)?;
        check_finite(qd, StateInput::Velocity)?;
        check_finite(tau, StateInput::Torque)?;
        self.solve_dynamics(&self.dyn_trig(q), qd, tau)
    }

    /// [`SerialArm::forward_dynamics`] on precomputed [`JointTrig`] of `q`
    /// (the same bits and errors: a non-finite `q_k` gives non-finite
    /// `(cos q_k, sin q_k)` and only then, so it is reported as
    /// [`RobotError::NonFinite`] of the position at joint `k`).
    ///
    /// # Errors
    /// As [`SerialArm::forward_dynamics`].
    pub fn forward_dynamics_at(
        &self,
        t: &JointTrig<N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, RobotError> {
        if let Some(joint) =
            t.cs.iter()
                .position(|(c, s)| !(c.is_finite() && s.is_finite()))
        {
            return Err(RobotError::NonFinite {
                input: StateInput::Position,
                joint,
            });
        }
        check_finite(qd, StateInput::Velocity)?;
        check_finite(tau, StateInput::Torque)?;
        // Joint 1's entry is read only where `dyn_trig` gives it (a base
        // placement that tilts the vertical), so the full trigonometry gives
        // the same bits.
        self.solve_dynamics(&t.cs, qd, tau)
    }

    /// `q̈` from `M q̈ = τ − (C q̇ + G)` on the given trigonometry.
    fn solve_dynamics(
        &self,
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, RobotError> {
        let m = self.crba(cs);
        let bias = self.rnea(cs, qd, &SVector::zeros(), GRAVITY);
        let chol = nalgebra::Cholesky::new(m).ok_or(RobotError::SingularMassMatrix)?;
        let qdd = chol.solve(&(tau - bias));
        if qdd.iter().all(|x| x.is_finite()) {
            Ok(qdd)
        } else {
            Err(RobotError::Overflow)
        }
    }

    /// [`SerialArm::inverse_dynamics`] on precomputed [`JointTrig`].
    pub fn inverse_dynamics_at(
        &self,
        t: &JointTrig<N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(&t.cs, qd, qdd, GRAVITY)
    }

    /// [`SerialArm::inverse_dynamics_ref`] on precomputed [`JointTrig`].
    pub fn inverse_dynamics_ref_at(
        &self,
        t: &JointTrig<N>,
        qd: &SVector<f64, N>,
        qd_ref: &SVector<f64, N>,
        qdd_ref: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.slotine_li(&t.cs, qd, qd_ref, qdd_ref, GRAVITY)
    }

    /// [`SerialArm::mass_matrix`] on precomputed [`JointTrig`].
    pub fn mass_matrix_at(&self, t: &JointTrig<N>) -> SMatrix<f64, N, N> {
        self.crba(&t.cs)
    }

    /// [`SerialArm::coriolis_matrix`] on precomputed [`JointTrig`].
    pub fn coriolis_matrix_at(&self, t: &JointTrig<N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.coriolis(&t.cs, qd)
    }

    /// [`SerialArm::gravity`] on precomputed [`JointTrig`].
    pub fn gravity_at(&self, t: &JointTrig<N>) -> SVector<f64, N> {
        self.gravity_pass(&t.cs)
    }

    /// [`SerialArm::arm_gravity`] on precomputed [`JointTrig`].
    pub fn arm_gravity_at(&self, t: &JointTrig<N>) -> SVector<f64, N> {
        if self.payload.is_none() || N == 0 {
            return self.gravity_pass(&t.cs);
        }
        let cs = &t.cs;
        match &self.geom {
            Geometry::Dh(geo) => {
                self.gravity_in_of::<_, true, true>(geo, cs, Vector3::new(0.0, 0.0, GRAVITY))
            }
            Geometry::General(ch) if ch.vertical() => out_of_line(|| {
                self.gravity_in_of::<_, true, true>(&ch.steps, cs, Vector3::new(0.0, 0.0, GRAVITY))
            }),
            Geometry::General(ch) => out_of_line(|| {
                self.gravity_in_of::<_, false, true>(&ch.steps, cs, ch.gravity_j1(cs, GRAVITY))
            }),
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
        match &self.geom {
            Geometry::Dh(geo) => {
                self.rnea_in::<_, true>(geo, cs, qd, qdd, Vector3::new(0.0, 0.0, g))
            }
            Geometry::General(ch) if ch.vertical() => out_of_line(|| {
                self.rnea_in::<_, true>(&ch.steps, cs, qd, qdd, Vector3::new(0.0, 0.0, g))
            }),
            Geometry::General(ch) => out_of_line(|| {
                self.rnea_in::<_, false>(&ch.steps, cs, qd, qdd, ch.gravity_j1(cs, g))
            }),
        }
    }

    /// RNEA with `g1` the upward base acceleration (gravity) in `J_1`.
    fn rnea_in<G: Step, const VB: bool>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        g1: Vector3<f64>,
    ) -> SVector<f64, N> {
        if N == 0 {
            return SVector::zeros();
        }
        // Link 1 (see `backward`): V₁ = q̇₁ẑ, A₁ = [g₁; q̈₁ẑ] (ad_0 S = 0).
        let mut v = Motion::ZERO;
        v.w.z = qd[0];
        let mut a = Motion {
            v: g1,
            w: Vector3::new(0.0, 0.0, qdd[0]),
        };
        let mut f = [Force::ZERO; N];
        if !VB {
            let body = &self.body[0];
            f[0] = body.mul(&a).add(&v.ad_star(&body.mul(&v)));
        }
        for k in 1..N {
            let (c, s) = cs[k];
            let geo = &geom[k - 1];
            v = geo.motion_next(c, s, &v);
            a = geo.motion_next(c, s, &a);
            // a += ad_V S q̇ with S = [0; ẑ]; ad_{V_parent} S = ad_V S.
            a = a.add(&axis_rate(&v).scale(qd[k]));
            v.w.z += qd[k];
            a.w.z += qdd[k];
            let body = &self.body[k];
            f[k] = body.mul(&a).add(&v.ad_star(&body.mul(&v)));
        }
        self.backward::<G, VB>(geom, cs, &f, qdd)
    }

    /// Backward pass: accumulate link wrenches towards the base; `τ_k` is
    /// the `ẑ` moment in `J_k` plus the armature term.
    ///
    /// Link 1's own wrench is not formed (`f[0]` is not read): it turns
    /// about the base's vertical with `V₁ = q̇₁ẑ`, `V_r,1 = q̇_r,1 ẑ` and
    /// `A₁ = [gẑ; q̈₁ẑ]`, so of its wrench only the ẑ moment reaches any
    /// torque, and every term of that moment but `I_zz q̈₁` vanishes exactly
    /// (`(h × gẑ)_z = 0`, `(q̇₁ẑ × n)_z = 0`, `ad_{ẑ}ẑ = 0`). With a general
    /// base placement that tilts the vertical (`!VB`) gravity in `J_1` is not vertical
    /// and `f[0]` is formed and added like every other link's.
    #[inline(always)]
    fn backward<G: Step, const VB: bool>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        f: &[Force; N],
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut tau = SVector::<f64, N>::zeros();
        let mut acc = Force::ZERO;
        for k in (1..N).rev() {
            acc = acc.add(&f[k]);
            tau[k] = acc.n.z + self.armature[k] * qdd[k];
            let (c, s) = cs[k];
            acc = geom[k - 1].force_prev(c, s, &acc);
        }
        tau[0] = if VB {
            (acc.n.z + self.body[0].i[(2, 2)] * qdd[0]) + self.armature[0] * qdd[0]
        } else {
            acc.add(&f[0]).n.z + self.armature[0] * qdd[0]
        };
        tau
    }

    /// Gravity only: base acceleration carried outwards, `F_k = M_k A_k`.
    pub(crate) fn gravity_pass(&self, cs: &[(f64, f64); N]) -> SVector<f64, N> {
        match &self.geom {
            Geometry::Dh(geo) => {
                self.gravity_in::<_, true>(geo, cs, Vector3::new(0.0, 0.0, GRAVITY))
            }
            Geometry::General(ch) if ch.vertical() => out_of_line(|| {
                self.gravity_in::<_, true>(&ch.steps, cs, Vector3::new(0.0, 0.0, GRAVITY))
            }),
            Geometry::General(ch) => out_of_line(|| {
                self.gravity_in::<_, false>(&ch.steps, cs, ch.gravity_j1(cs, GRAVITY))
            }),
        }
    }

    /// Gravity with `g1` the upward base acceleration in `J_1`.
    fn gravity_in<G: Step, const VB: bool>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        g1: Vector3<f64>,
    ) -> SVector<f64, N> {
        self.gravity_in_of::<G, VB, false>(geom, cs, g1)
    }

    /// [`Self::gravity_in`]; with `BARE` the last link without its payload.
    #[inline(always)]
    fn gravity_in_of<G: Step, const VB: bool, const BARE: bool>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        g1: Vector3<f64>,
    ) -> SVector<f64, N> {
        let mut a = g1;
        let mut f = [Force::ZERO; N];
        for k in 0..N {
            if k > 0 {
                let (c, s) = cs[k];
                a = geom[k - 1].jrot_t(c, s, &a);
            }
            // M [a; 0] = [m a; h × a].
            let bare;
            let body = if BARE && k + 1 == N {
                bare = self.bare_body(k);
                &bare
            } else {
                &self.body[k]
            };
            f[k] = Force {
                f: a * body.m,
                n: body.h.cross(&a),
            };
        }
        // Link 1's moment about ẑ, (h × gẑ)_z, is exactly 0, as `backward`
        // assumes; with q̈ = 0 its armature and I_zz terms vanish too.
        self.backward::<G, VB>(geom, cs, &f, &SVector::zeros())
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
        match &self.geom {
            Geometry::Dh(geo) => {
                self.slotine_li_in::<_, true>(geo, cs, qd, qdr, qddr, Vector3::new(0.0, 0.0, g))
            }
            Geometry::General(ch) if ch.vertical() => out_of_line(|| {
                self.slotine_li_in::<_, true>(
                    &ch.steps,
                    cs,
                    qd,
                    qdr,
                    qddr,
                    Vector3::new(0.0, 0.0, g),
                )
            }),
            Geometry::General(ch) => out_of_line(|| {
                self.slotine_li_in::<_, false>(&ch.steps, cs, qd, qdr, qddr, ch.gravity_j1(cs, g))
            }),
        }
    }

    /// Slotine–Li with `g1` the upward base acceleration in `J_1`.
    #[allow(clippy::too_many_arguments)]
    fn slotine_li_in<G: Step, const VB: bool>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
        qdr: &SVector<f64, N>,
        qddr: &SVector<f64, N>,
        g1: Vector3<f64>,
    ) -> SVector<f64, N> {
        if N == 0 {
            return SVector::zeros();
        }
        // Link 1 (see `backward`): V₁ = q̇₁ẑ, V_r,1 = q̇_r,1 ẑ, A_r,1 = [gẑ; q̈_r,1 ẑ].
        let mut v = Motion::ZERO;
        v.w.z = qd[0];
        let mut vr = Motion::ZERO;
        vr.w.z = qdr[0];
        let mut ar = Motion {
            v: g1,
            w: Vector3::new(0.0, 0.0, qddr[0]),
        };
        let mut f = [Force::ZERO; N];
        if !VB {
            let body = &self.body[0];
            let lin = ar.add(&v.ad(&vr).scale(0.5));
            let skew = v.ad_star(&body.mul(&vr)).add(&vr.ad_star(&body.mul(&v)));
            f[0] = body.mul(&lin).add(&skew.scale(0.5));
        }
        for k in 1..N {
            let (c, s) = cs[k];
            let geo = &geom[k - 1];
            v = geo.motion_next(c, s, &v);
            vr = geo.motion_next(c, s, &vr);
            ar = geo.motion_next(c, s, &ar);
            // q̇ ad_{V_r} S, with V_r the parent's reference twist (ad_S S = 0).
            ar = ar.add(&axis_rate(&vr).scale(qd[k]));
            v.w.z += qd[k];
            vr.w.z += qdr[k];
            ar.w.z += qddr[k];
            let body = &self.body[k];
            // M (A_r + ½ ad_V V_r) + ½(V ×* M V_r + V_r ×* M V).
            let lin = ar.add(&v.ad(&vr).scale(0.5));
            let skew = v.ad_star(&body.mul(&vr)).add(&vr.ad_star(&body.mul(&v)));
            f[k] = body.mul(&lin).add(&skew.scale(0.5));
        }
        self.backward::<G, VB>(geom, cs, &f, qddr)
    }

    /// Composite-rigid-body mass matrix. The composite of links `k..N` is
    /// carried into `J_k`, where joint `k`'s axis is `ẑ` through the origin;
    /// its unit wrench `[ẑ × h; I ẑ]` is moved down the chain, and its
    /// moment's `ẑ` component in each ancestor's joint frame is `M_jk`.
    pub(crate) fn crba(&self, cs: &[(f64, f64); N]) -> SMatrix<f64, N, N> {
        match &self.geom {
            Geometry::Dh(geo) => self.crba_in(geo, cs),
            Geometry::General(ch) => out_of_line(|| self.crba_in(&ch.steps, cs)),
        }
    }

    fn crba_in<G: Step>(&self, geom: &[G; N], cs: &[(f64, f64); N]) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        let mut comp = Inertia::ZERO;
        for k in (0..N).rev() {
            comp = comp.add(&self.body[k]);
            let mut f = Force {
                f: Vector3::new(-comp.h.y, comp.h.x, 0.0),
                n: comp.i.column(2).into_owned(),
            };
            m[(k, k)] = f.n.z + self.armature[k];
            for j in (0..k).rev() {
                let (c, s) = cs[j + 1];
                f = geom[j].force_prev(c, s, &f);
                m[(j, k)] = f.n.z;
                m[(k, j)] = f.n.z;
            }
            if k > 0 {
                let (c, s) = cs[k];
                comp = geom[k - 1].inertia_prev(c, s, &comp);
            }
        }
        m
    }

    pub(crate) fn coriolis(
        &self,
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N> {
        match &self.geom {
            Geometry::Dh(geo) => self.coriolis_in(geo, cs, qd),
            Geometry::General(ch) => out_of_line(|| self.coriolis_in(&ch.steps, cs, qd)),
        }
    }

    fn coriolis_in<G: Step>(
        &self,
        geom: &[G; N],
        cs: &[(f64, f64); N],
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N> {
        // Link twists in J_k; `sdot[k] = Ṡ_k = ad_{V_parent} [0; ẑ]`.
        let mut v = [Motion::ZERO; N];
        let mut sdot = [Motion::ZERO; N];
        let mut prev = Motion::ZERO;
        for k in 0..N {
            if k > 0 {
                let (c, s) = cs[k];
                prev = geom[k - 1].motion_next(c, s, &prev);
            }
            sdot[k] = axis_rate(&prev);
            prev.w.z += qd[k];
            v[k] = prev;
        }
        let mut cmat = SMatrix::<f64, N, N>::zeros();
        let mut comp = Inertia::ZERO;
        let mut rate = Inertia::ZERO;
        let mut mom = Force::ZERO;
        for k in (0..N).rev() {
            let body = &self.body[k];
            comp = comp.add(body);
            rate = rate.add(&body.rate(&v[k]));
            mom = mom.add(&body.mul(&v[k]));
            let sd = &sdot[k];
            // ½ İ^C S and ½ S ×* h^C for S = [0; ẑ].
            let ids = Force {
                f: Vector3::new(-rate.h.y, rate.h.x, 0.0),
                n: rate.i.column(2).into_owned(),
            }
            .scale(0.5);
            let sxh = Force {
                f: Vector3::new(-mom.f.y, mom.f.x, 0.0),
                n: Vector3::new(-mom.n.y, mom.n.x, 0.0),
            }
            .scale(0.5);
            let mut f1 = comp.mul(sd).add(&ids).add(&sxh);
            let mut f2 = Force {
                f: Vector3::new(-comp.h.y, comp.h.x, 0.0),
                n: comp.i.column(2).into_owned(),
            };
            let mut f3 = Force {
                f: ids.f - sxh.f,
                n: ids.n - sxh.n,
            };
            cmat[(k, k)] = f1.n.z;
            for a in (0..k).rev() {
                let (c, s) = cs[a + 1];
                let g = &geom[a];
                f1 = g.force_prev(c, s, &f1);
                f2 = g.force_prev(c, s, &f2);
                f3 = g.force_prev(c, s, &f3);
                cmat[(a, k)] = f1.n.z;
                cmat[(k, a)] = sdot[a].dot(&f2) + f3.n.z;
            }
            if k > 0 {
                let (c, s) = cs[k];
                let g = &geom[k - 1];
                comp = g.inertia_prev(c, s, &comp);
                rate = g.inertia_prev(c, s, &rate);
                mom = g.force_prev(c, s, &mom);
            }
        }
        cmat
    }
}

/// `ad_V [0; ẑ] = [v × ẑ; ω × ẑ] = [(v_y, −v_x, 0); (ω_y, −ω_x, 0)]`.
#[inline(always)]
fn axis_rate(v: &Motion) -> Motion {
    Motion {
        v: Vector3::new(v.v.y, -v.v.x, 0.0),
        w: Vector3::new(v.w.y, -v.w.x, 0.0),
    }
}
