//! The realized stiffness in closed loop (issue 13, item 3): under a small
//! constant external body wrench `w` the arm settles where the elastic
//! wrench balances it, `f_G(ξ) = w`, so the deflection `ξ = log(g_d⁻¹g)`
//! satisfies `K_static ξ = w` to first order: the relative error
//! `‖K_static ξ − w‖/‖w‖` shrinks in proportion to `‖w‖`. Checked for
//! GIC-1, GIC-2 and GIC-2* on the UR5e with armature, continuous control,
//! several wrench directions and two magnitudes a factor 4 apart. Measured:
//! the published GIC-2 (`f = K_ξξ`, linear) and pure translations and
//! single-block wrenches of GIC-2* balance exactly (relative error ~1e−12);
//! GIC-1's pure rotation errs at second order (ratio 16); mixed wrenches
//! err at first order in `‖w‖` (ratio 4), at most 1.7e−3 per N.

use gic::robot::SerialArm;
use gic::se3;
use gic::sim::{
    paper, simulate_arm_with_environment, ConstantPose, ControlTiming, Integrator, Plant, Push,
    PushFrame, PushProfile, SimConfig,
};
use nalgebra::{Vector3, Vector6};

fn deflection_error(c: &gic::control::Controller, w: &Vector6<f64>) -> (f64, f64) {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    // A well-conditioned pose (q₅ = −π/2): at the paper's q0 (q₅ = −0.5)
    // the operational-space inertia has a heavy, lightly damped direction
    // that takes minutes to settle.
    let q0 = Vector6::new(0.0, -1.2, 1.5, -1.9, -core::f64::consts::FRAC_PI_2, 0.0);
    let goal = arm.forward_kinematics(&q0);
    let push = Push::new(
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
        PushFrame::Base,
        PushProfile::Constant,
    )
    .unwrap();
    let config = SimConfig {
        duration: 40.0,
        integrator: Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-12,
        },
        timing: ControlTiming::Continuous,
        sample_period: 1.0,
    };
    let rec = simulate_arm_with_environment(
        &Plant::new(&arm),
        &push,
        &arm,
        c,
        &ConstantPose::new(goal),
        &q0,
        &Vector6::zeros(),
        &config,
    )
    .unwrap();
    let end = rec.samples.last().unwrap();
    assert!(end.qd.amax() < 1e-6, "not settled: {}", end.qd.amax());
    let xi = se3::log(&(goal.inverse() * end.pose));
    // The push is fixed in the base frame; in the body frame at rest it is
    // [Rᵀf; Rᵀm], which the elastic wrench balances.
    let rt = end.pose.rotation().inverse();
    let f = rt * Vector3::new(w[0], w[1], w[2]);
    let m = rt * Vector3::new(w[3], w[4], w[5]);
    let w_body = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    let predicted = c.potential().static_stiffness() * xi;
    ((predicted - w_body).norm() / w_body.norm(), xi.norm())
}

#[test]
fn deflection_matches_the_static_stiffness_to_first_order() {
    let directions = [
        Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
        Vector6::new(0.3, -0.5, 0.4, 0.2, 0.6, -0.3).normalize(),
        Vector6::new(-0.7, 0.1, 0.2, -0.4, -0.1, 0.5).normalize(),
    ];
    for (name, c) in paper::controllers().unwrap() {
        for d in directions {
            let (small, xi_small) = deflection_error(&c, &(d * 0.5));
            let (large, xi_large) = deflection_error(&c, &(d * 2.0));
            println!(
                "{name} {:?}: |ξ| {xi_small:.3e} → {xi_large:.3e}, relative error {small:.3e} (0.5) → {large:.3e} (2.0), ratio {:.2}",
                d.as_slice(),
                large / small
            );
            // First order: the relative error is at most 2.5e−3 per unit of
            // ‖w‖ (measured at most 1.7e−3, GIC-2* with a mixed wrench).
            for (e, mag) in [(small, 0.5), (large, 2.0)] {
                assert!(e <= 2.5e-3 * mag + 1e-10, "{name} {d:?}: {e:e} at {mag}");
            }
            // Where the error is above rounding it grows as ‖w‖ (ratio 4) or
            // faster (ratio 16, a pure rotation of GIC-1), never slower: the
            // first-order term is exact.
            if small > 1e-9 {
                let ratio = large / small;
                assert!((3.5..16.5).contains(&ratio), "{name} {d:?}: ratio {ratio}");
            }
        }
    }
}
