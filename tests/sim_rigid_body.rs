//! The rigid-body plant on SE(3): Euler–Poincaré dynamics, conservation
//! laws, the chart integration, and the rigid-body GIC law's dissipation.

use gic::control::{Controller, Potential};
use gic::se3::{self, Pose};
use gic::sim::{
    simulate_rigid_body, ControlTiming, FreeMotion, Integrator, PaperCubic, RigidBody,
    RigidBodyGic, SimConfig, SimError, Trajectory,
};
use gic::so3;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use proptest::prelude::*;

fn body() -> RigidBody {
    let ic = Matrix3::new(0.30, 0.02, -0.01, 0.02, 0.20, 0.03, -0.01, 0.03, 0.12);
    RigidBody::from_mass_properties(2.5, Vector3::new(0.05, -0.03, 0.08), ic).unwrap()
}

fn cfg(duration: f64, integrator: Integrator) -> SimConfig {
    SimConfig {
        duration,
        integrator,
        timing: ControlTiming::Continuous,
        sample_period: 0.01,
    }
}

const TIGHT: Integrator = Integrator::DormandPrince {
    rtol: 1e-12,
    atol: 1e-12,
};

#[test]
fn mass_properties_give_the_point_mass_kinetic_energy() {
    // KE = ½ m |v + ω × c|² + ½ ωᵀ I_c ω, computed without M_b.
    let (m, c) = (2.5, Vector3::new(0.05, -0.03, 0.08));
    let ic = Matrix3::new(0.30, 0.02, -0.01, 0.02, 0.20, 0.03, -0.01, 0.03, 0.12);
    let b = RigidBody::from_mass_properties(m, c, ic).unwrap();
    let v = Vector6::new(0.3, -1.2, 0.7, 2.0, -0.4, 1.1);
    let (lin, ang) = (Vector3::new(0.3, -1.2, 0.7), Vector3::new(2.0, -0.4, 1.1));
    let vc = lin + ang.cross(&c);
    let ke = 0.5 * m * vc.norm_squared() + 0.5 * ang.dot(&(ic * ang));
    assert!((b.kinetic_energy(&v) - ke).abs() < 1e-14 * ke);
}

#[test]
fn bad_inertia_is_rejected() {
    let mut m = Matrix6::identity();
    m[(0, 0)] = -1.0;
    assert!(matches!(RigidBody::new(m), Err(SimError::InvalidConfig(_))));
    let mut m = Matrix6::identity();
    m[(0, 1)] = 0.5;
    assert!(matches!(RigidBody::new(m), Err(SimError::InvalidConfig(_))));
    let mut m = Matrix6::identity();
    m[(2, 2)] = f64::NAN;
    assert!(matches!(RigidBody::new(m), Err(SimError::InvalidConfig(_))));
}

#[test]
fn euler_equations_for_pure_rotation() {
    // Principal axes at the COM: I ω̇ = (Iω) × ω, the classical Euler equations.
    let ic = Matrix3::from_diagonal(&Vector3::new(0.3, 0.2, 0.1));
    let b = RigidBody::from_mass_properties(1.0, Vector3::zeros(), ic).unwrap();
    let w = Vector3::new(0.7, -1.3, 2.1);
    let a = b.acceleration(
        &Vector6::new(0.0, 0.0, 0.0, w.x, w.y, w.z),
        &Vector6::zeros(),
    );
    let expect = ic.try_inverse().unwrap() * (ic * w).cross(&w);
    assert!((Vector3::new(a[3], a[4], a[5]) - expect).norm() < 1e-13);
    assert!(Vector3::new(a[0], a[1], a[2]).norm() < 1e-15);
    // Translation with spin (COM at origin): m v̇ = m v × ω.
    let v = Vector3::new(0.4, 0.1, -0.2);
    let a = b.acceleration(
        &Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z),
        &Vector6::zeros(),
    );
    assert!((Vector3::new(a[0], a[1], a[2]) - v.cross(&w)).norm() < 1e-14);
}

#[test]
fn coriolis_is_skew_and_reproduces_the_euler_poincare_term() {
    let b = body();
    let v = Vector6::new(0.3, -1.2, 0.7, 2.0, -0.4, 1.1);
    let c = b.coriolis(&v);
    assert!((c + c.transpose()).abs().max() < 1e-14);
    let lhs = c * v;
    let rhs = -(se3::ad(&v).transpose() * (b.inertia() * v));
    assert!((lhs - rhs).norm() < 1e-13 * rhs.norm());
}

#[test]
fn axisymmetric_top_precesses_at_the_analytic_rate() {
    // Torque-free symmetric top I₁ = I₂: ω₃ constant and (ω₁, ω₂) rotate at
    // λ = (I₃ − I₁)/I₁ · ω₃: ω̇₁ = −λω₂, ω̇₂ = λω₁, so ω₁ + iω₂ ∝ exp(iλt).
    let (i1, i3) = (0.2, 0.5);
    let ic = Matrix3::from_diagonal(&Vector3::new(i1, i1, i3));
    let b = RigidBody::from_mass_properties(1.0, Vector3::zeros(), ic).unwrap();
    let (w0, w3) = (0.8, 3.0);
    let v0 = Vector6::new(0.0, 0.0, 0.0, w0, 0.0, w3);
    let rec = simulate_rigid_body(
        &b,
        &FreeMotion { body: b },
        &Pose::identity(),
        &v0,
        &cfg(2.0, TIGHT),
    )
    .unwrap();
    let lam = (i3 - i1) / i1 * w3;
    let mut worst: f64 = 0.0;
    for s in &rec.samples {
        let expect = Vector3::new(w0 * (lam * s.t).cos(), w0 * (lam * s.t).sin(), w3);
        let got = Vector3::new(s.velocity[3], s.velocity[4], s.velocity[5]);
        worst = worst.max((got - expect).norm());
    }
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn free_motion_conserves_energy_and_spatial_momentum() {
    let b = body();
    let g0 = Pose::new(
        so3::exp(&Vector3::new(0.4, -0.9, 1.7)),
        Vector3::new(1.0, -2.0, 0.5),
    );
    let v0 = Vector6::new(0.5, -0.2, 0.3, 1.5, -2.5, 0.9);
    let rec = simulate_rigid_body(&b, &FreeMotion { body: b }, &g0, &v0, &cfg(3.0, TIGHT)).unwrap();
    assert_eq!(rec.samples.len(), 301);
    let e0 = b.kinetic_energy(&v0);
    let h0 = b.spatial_momentum(&g0, &v0);
    let (mut de, mut dh, mut orth): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for s in &rec.samples {
        de = de.max((b.kinetic_energy(&s.velocity) - e0).abs() / e0);
        dh = dh.max((b.spatial_momentum(&s.pose, &s.velocity) - h0).norm() / h0.norm());
        let r = s.pose.rotation().matrix();
        orth = orth.max((r.transpose() * r - Matrix3::identity()).norm());
    }
    assert!(de < 1e-10 && dh < 1e-10, "energy {de:e}, momentum {dh:e}");
    // The chart update keeps g on SE(3) to rounding.
    assert!(orth < 1e-13, "{orth:e}");
    // And the momentum really moves in body coordinates (the test bites).
    let last = rec.samples.last().unwrap();
    assert!((b.inertia() * last.velocity - b.inertia() * v0).norm() > 0.1);
}

#[test]
fn rk4_chart_integration_is_fourth_order() {
    let b = body();
    let g0 = Pose::identity();
    let v0 = Vector6::new(0.5, -0.2, 0.3, 1.5, -2.5, 0.9);
    let reference = simulate_rigid_body(&b, &FreeMotion { body: b }, &g0, &v0, &cfg(1.0, TIGHT))
        .unwrap()
        .samples
        .last()
        .unwrap()
        .pose;
    let err = |dt: f64| {
        let g = simulate_rigid_body(
            &b,
            &FreeMotion { body: b },
            &g0,
            &v0,
            &SimConfig {
                sample_period: 0.1,
                ..cfg(1.0, Integrator::Rk4 { dt })
            },
        )
        .unwrap()
        .samples
        .last()
        .unwrap()
        .pose;
        se3::log(&(reference.inverse() * g)).norm()
    };
    let (e1, e2) = (err(0.02), err(0.01));
    let ratio = e1 / e2;
    assert!((13.0..19.0).contains(&ratio), "{e1:e} {e2:e} ratio {ratio}");
}

fn controllers() -> Vec<(&'static str, Controller)> {
    // Gains that are not multiples of the identity.
    let kp = Matrix3::new(40.0, 5.0, 0.0, 5.0, 30.0, -3.0, 0.0, -3.0, 25.0);
    let kr = Matrix3::new(12.0, 1.0, -2.0, 1.0, 9.0, 0.5, -2.0, 0.5, 8.0);
    let mut kd = Matrix6::from_diagonal(&Vector6::new(9.0, 8.0, 7.0, 3.0, 2.5, 2.0));
    kd[(0, 4)] = 0.5;
    kd[(4, 0)] = 0.5;
    vec![
        (
            "gic1",
            Controller::new(Potential::lie_group(kp, kr), kd).unwrap(),
        ),
        (
            "gic2",
            Controller::new(Potential::lie_algebra(kp, kr), kd).unwrap(),
        ),
        (
            "gic2-exact",
            Controller::new(Potential::lie_algebra_exact(kp, kr), kd).unwrap(),
        ),
    ]
}

fn tracking() -> PaperCubic {
    let start = Pose::new(
        so3::exp(&Vector3::new(0.2, 0.1, -0.3)),
        Vector3::new(0.1, 0.0, 0.2),
    );
    let goal = Pose::new(
        so3::exp(&Vector3::new(-1.2, 1.5, 0.8)),
        Vector3::new(-0.6, 0.4, 0.9),
    );
    PaperCubic::new(start, goal, 1.5).unwrap()
}

#[test]
fn rigid_body_gic_lyapunov_identity() {
    // V(t) − V(0) + ∫ e_VᵀK_d e_V = ∫ (Ṗ − f_Gᵀe_V): zero for GIC-1 and
    // GIC-2*, not for the published GIC-2.
    let b = body();
    let tr = tracking();
    let g0 = Pose::new(
        so3::exp(&Vector3::new(2.0, -0.5, 1.0)),
        Vector3::new(0.5, -0.3, 0.1),
    );
    let v0 = Vector6::new(0.2, 0.1, -0.4, 0.5, -1.0, 0.3);
    let mut res = Vec::new();
    for (name, c) in controllers() {
        let law = RigidBodyGic {
            body: b,
            controller: &c,
            trajectory: &tr,
        };
        let rec = simulate_rigid_body(&b, &law, &g0, &v0, &cfg(2.0, TIGHT)).unwrap();
        let v0_l = rec.samples[0].lyapunov;
        let r = rec
            .samples
            .iter()
            .map(|s| (s.lyapunov - v0_l + s.dissipated).abs())
            .fold(0.0, f64::max)
            / v0_l;
        println!("{name}: relative residual {r:e}");
        res.push(r);
    }
    assert!(res[0] < 1e-9 && res[2] < 1e-9, "{res:?}");
    assert!(res[1] > 1e-4, "{res:?}");
}

fn random_pose(psi: [f64; 3], p: [f64; 3]) -> Pose {
    Pose::new(so3::exp(&Vector3::from(psi)), Vector3::from(p))
}

/// g_d(t) left-translated by g_l.
struct Moved<'a, T: Trajectory> {
    inner: &'a T,
    g_l: Pose,
}

impl<T: Trajectory> Trajectory for Moved<'_, T> {
    fn desired(&self, t: f64) -> gic::control::Desired {
        let mut d = self.inner.desired(t);
        d.pose = self.g_l * d.pose;
        d
    }
}

/// A law that is not left-invariant: the GIC wrench plus a base-frame
/// gravity force (in body coordinates `Rᵀ m g`). The negative control.
struct WithGravity<'a>(RigidBodyGic<'a>);

impl gic::sim::WrenchLaw for WithGravity<'_> {
    fn wrench(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> Result<Vector6<f64>, SimError> {
        let f = g.rotation().inverse() * Vector3::new(0.0, 0.0, -9.81 * 2.5);
        Ok(self.0.wrench(t, g, v)? + Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0))
    }
    fn storage(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64 {
        self.0.storage(t, g, v)
    }
    fn dissipation_rate(&self, t: f64, g: &Pose, v: &Vector6<f64>) -> f64 {
        self.0.dissipation_rate(t, g, v)
    }
}

proptest! {
    #![proptest_config(crate::common::config(6))]
    /// Closed-loop equivariance: from (g_l g₀, g_l g_d(t)) the body follows
    /// g_l g(t), for all three controllers, over 2 s.
    #[test]
    fn closed_loop_is_left_equivariant(
        psi in prop::array::uniform3(-2.0f64..2.0),
        p in prop::array::uniform3(-3.0f64..3.0),
    ) {
        let g_l = random_pose(psi, p);
        let b = body();
        let tr = tracking();
        let moved = Moved { inner: &tr, g_l };
        let g0 = random_pose([1.5, -0.7, 0.4], [0.3, -0.2, 0.6]);
        let v0 = Vector6::new(0.2, 0.1, -0.4, 0.5, -1.0, 0.3);
        let config = SimConfig {
            duration: 2.0,
            integrator: Integrator::DormandPrince { rtol: 1e-11, atol: 1e-11 },
            timing: ControlTiming::Continuous,
            sample_period: 0.05,
        };
        for (name, c) in controllers() {
            let a = simulate_rigid_body(
                &b, &RigidBodyGic { body: b, controller: &c, trajectory: &tr }, &g0, &v0, &config,
            ).unwrap();
            let m = simulate_rigid_body(
                &b, &RigidBodyGic { body: b, controller: &c, trajectory: &moved }, &(g_l * g0), &v0, &config,
            ).unwrap();
            let mut worst: f64 = 0.0;
            for (sa, sm) in a.samples.iter().zip(&m.samples) {
                let expect = (g_l * sa.pose).to_homogeneous();
                worst = worst.max((sm.pose.to_homogeneous() - expect).abs().max());
            }
            // Measured ≤ 3e−12.
            prop_assert!(within!("sim_rigid_body::closed_loop_is_left_equivariant:317", worst, 1e-9, true), "{}: {:e}", name, worst);
            // The motion is not trivial: the body travels far from g₀.
            let last = a.samples.last().unwrap().pose;
            prop_assert!(se3::log(&(g0.inverse() * last)).norm() > 0.5);
        }
        // Negative control: base-frame gravity breaks the symmetry whenever
        // g_l rotates, and the same comparison sees it.
        let (_, c) = &controllers()[0];
        let angle = Vector3::from(psi).norm();
        let ga = simulate_rigid_body(
            &b, &WithGravity(RigidBodyGic { body: b, controller: c, trajectory: &tr }), &g0, &v0, &config,
        ).unwrap();
        let gm = simulate_rigid_body(
            &b, &WithGravity(RigidBodyGic { body: b, controller: c, trajectory: &moved }), &(g_l * g0), &v0, &config,
        ).unwrap();
        let worst = ga.samples.iter().zip(&gm.samples)
            .map(|(sa, sm)| (sm.pose.to_homogeneous() - (g_l * sa.pose).to_homogeneous()).abs().max())
            .fold(0.0, f64::max);
        prop_assert!(angle < 0.05 || worst > 1e-4, "gravity run: {:e} at angle {}", worst, angle);
    }
}
