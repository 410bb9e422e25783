//! `gic sensitivity`: the sampled loop's stability limit and how the
//! published-model results move with hold period and integrator tolerance.
//!
//! Under a zero-order hold a joint of inertia `m` with damping `d` (and
//! stiffness `k`) sees a constant torque for `h` seconds; integrating the
//! double integrator exactly over `h` gives a two-by-two map whose
//! eigenvalues lie in the unit disc iff `h < 2m/d` and `h < 2d/k`
//! (proofs-notes/reproduction.md). For the arm the damping acts through
//! `D = J_bᵀ K_d J_b`, and the first condition becomes
//! `h < 2 / λ_max(M⁻¹ D)`.

use crate::args::{Law, Model, SensitivityOpts, SimSettings};
use crate::failure::Failure;
use crate::format::{controller_label, sig4, CONTROLLERS};
use crate::metrics;
use crate::outdir::Staging;
use crate::runs;
use crate::runs::Ending;
use gic::nalgebra::{Matrix6, SymmetricEigen, Vector6};
use gic::robot::SerialArm;
use gic::sim::{paper, ConstantPose};
use rayon::prelude::*;
use std::fmt::Write;
use std::time::Instant;

/// `2 / λ_max(M(q)⁻¹ J_bᵀ K_d J_b)`: the hold period at which the fastest
/// damped mode's per-step factor `1 − hλ` reaches −1. `None` if `M` is not
/// positive definite.
pub fn predicted_limit(arm: &SerialArm<6>, q: &Vector6<f64>, kd: &Matrix6<f64>) -> Option<f64> {
    let m = arm.mass_matrix(q);
    let j = arm.body_jacobian(q);
    let d = j.transpose() * kd * j;
    // Symmetric form L⁻¹ D L⁻ᵀ of the pencil (D, M), M = L Lᵀ.
    let l = m.cholesky()?.l();
    let linv = l.try_inverse()?;
    let s = linv * d * linv.transpose();
    let s = (s + s.transpose()) * 0.5;
    let lmax = SymmetricEigen::new(s).eigenvalues.max();
    (lmax > 0.0).then(|| 2.0 / lmax)
}

/// Whether the sampled loop with hold period `h` is unstable at `q₀`: the
/// arm starts at rest at its own desired pose `FK(q₀)` (an equilibrium, gravity
/// being compensated) with a 1e−4 rad/s nudge on every joint, and the run
/// counts as diverging if a joint speed passes 1 rad/s within 2000 holds.
/// Staying at `q₀` keeps the test at the configuration the prediction uses.
fn diverges(model: Model, h: f64) -> bool {
    let settings = SimSettings {
        period: h,
        ..SimSettings::default()
    };
    let Ok(ctrl) = runs::controller(Law::Gic2) else {
        return true;
    };
    let arm = runs::arm(model);
    let q0 = paper::q0();
    let hold_still = ConstantPose::new(arm.forward_kinematics(&q0));
    let (_, ending) = runs::run_held_until(
        &arm,
        &ctrl,
        &hold_still,
        &q0,
        &Vector6::repeat(1e-4),
        &settings,
        2000.0 * h,
        10.0 * h,
        100.0 * h,
        1.0,
    );
    ending != Ending::Completed
}

/// Bisection (in log h) for the smallest diverging hold period in
/// `[lo, hi]`, given `lo` stable and `hi` diverging; 12 halvings.
fn measured_limit(model: Model, mut lo: f64, mut hi: f64) -> Option<f64> {
    if diverges(model, lo) || !diverges(model, hi) {
        return None;
    }
    for _ in 0..12 {
        let mid = (lo * hi).sqrt();
        if diverges(model, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some((lo * hi).sqrt())
}

struct Setting {
    label: String,
    hold: Option<f64>,
    rtol: f64,
    atol: f64,
}

/// Runs the study; returns the report.
pub fn run(opts: &SensitivityOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let out_dir = &opts.out.out;
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;
    let kd = paper::gains().kd;
    // Runs the study needs (the settings it probes for divergence are results).
    let mut failed: Vec<String> = Vec::new();
    let mut total = 0usize;
    let mut md = String::from("# Sensitivity of the reproduction\n\n");

    // 1. The official link table without armature under the paper's 1 ms hold.
    println!("gic sensitivity: 1/4 official UR5e links without armature, 1 ms hold");
    let bare_vs_armature: Vec<(String, bool)> = [Model::Ur5eBare, Model::Ur5e]
        .par_iter()
        .map(|&m| {
            let arm = runs::arm(m);
            let Ok(ctrl) = runs::controller(Law::Gic2) else {
                return ("no controller".to_string(), false);
            };
            let traj = runs::scenario("regulation", &arm);
            let (pts, ending) = runs::run_held_until(
                &arm,
                &ctrl,
                traj.as_ref(),
                &paper::q0(),
                &Vector6::zeros(),
                &SimSettings::default(),
                1.0,
                1e-3,
                // One hold per chunk: a blow-up is caught before it costs the step budget.
                1e-3,
                100.0,
            );
            let completed = ending == Ending::Completed;
            let text = match ending {
                Ending::Diverged(t) => {
                    format!("diverged: a joint speed passed 100 rad/s at t = {t:.3} s")
                }
                Ending::Failed(t, e) => {
                    format!("diverged: simulator stopped after t = {t:.2} s ({e})")
                }
                Ending::Completed => {
                    let peak = pts
                        .iter()
                        .map(|p| p.tau.iter().fold(0.0f64, |a, t| a.max(t.abs())))
                        .fold(0.0f64, f64::max);
                    let last = pts.last().map_or(f64::NAN, |p| p.rotation_error);
                    format!(
                        "bounded: rotation error {} rad at 1 s (from 3.13), peak |τ| {} N·m",
                        sig4(last),
                        sig4(peak)
                    )
                }
            };
            (text, completed)
        })
        .collect();
    // With armature the 1 ms hold is inside the stability limit: it must complete.
    total += 1;
    if !bare_vs_armature[1].1 {
        failed.push(format!(
            "sensitivity 1: GIC-2 regulation on ur5e at 1 ms did not complete: {}",
            bare_vs_armature[1].0
        ));
    }
    let _ = writeln!(
        md,
        "## 1. Official link inertias, 1 ms hold, K_d = 50 I (GIC-2 regulation, first 1 s)\n\n\
         | model | outcome |\n|---|---|\n| ur5e without armature | {} |\n| ur5e + {} kg·m² armature | {} |\n",
        bare_vs_armature[0].0,
        runs::ARMATURE,
        bare_vs_armature[1].0
    );

    // 2. Predicted against measured stability limit of the hold period.
    println!("gic sensitivity: 2/4 stability limit of the hold period (bisection)");
    let models = [Model::Ur5eBare, Model::Ur5e, Model::Ur5eSeo2024];
    let q0 = paper::q0();
    let predicted: Vec<Option<f64>> = models
        .iter()
        .map(|m| predicted_limit(&runs::arm(*m), &q0, &kd))
        .collect();
    let measured: Vec<Option<f64>> = models
        .par_iter()
        .zip(predicted.par_iter())
        .map(|(m, p)| p.and_then(|p| measured_limit(*m, 0.3 * p, 3.0 * p)))
        .collect();
    md.push_str(
        "## 2. Stability limit of the hold period h\n\n\
         Predicted: h* = 2 / λ_max(M⁻¹ J_bᵀ K_d J_b) at q₀ (and, for the two usable models, the minimum \
         along the 1 ms GIC-2 regulation run). Measured: smallest h at which the loop held at rest at \
         FK(q₀) and nudged by 1e-4 rad/s per joint reaches 1 rad/s within 2000 holds (GIC-2; bisection, \
         12 halvings in log h).\n\n\
         | model | wrist-3 bound 2 M₆₆/K_d [ms] | predicted h* at q₀ [ms] | min along run [ms] | measured [ms] |\n\
         |---|---:|---:|---:|---:|\n",
    );
    let cfg_1ms = runs::config(
        &SimSettings::default(),
        Some(1e-3),
        paper::DURATION,
        runs::SAMPLE_PERIOD,
    );
    for (i, &m) in models.iter().enumerate() {
        let arm = runs::arm(m);
        let wrist = 2.0 * arm.mass_matrix(&q0)[(5, 5)] / kd[(5, 5)];
        total += 2;
        if predicted[i].is_none() {
            failed.push(format!(
                "sensitivity 2: no predicted limit for {m} (M not positive definite)"
            ));
        } else if measured[i].is_none() {
            failed.push(format!(
                "sensitivity 2: the bisection for {m} did not bracket the limit within 0.3–3 × the prediction"
            ));
        }
        let along = if m == Model::Ur5eBare {
            None
        } else {
            total += 1;
            match runs::run_scenario("regulation", m, Law::Gic2, &cfg_1ms) {
                Ok(pts) => Some(
                    pts.iter()
                        .filter_map(|p| {
                            predicted_limit(&arm, &Vector6::from_column_slice(&p.q), &kd)
                        })
                        .fold(f64::INFINITY, f64::min),
                ),
                Err(e) => {
                    failed.push(format!(
                        "sensitivity 2: GIC-2 regulation on {m} at 1 ms failed: {e}"
                    ));
                    None
                }
            }
        };
        let ms = |x: Option<f64>| x.map_or("–".into(), |x| sig4(x * 1e3));
        let _ = writeln!(
            md,
            "| {m} | {} | {} | {} | {} |",
            sig4(wrist * 1e3),
            ms(predicted[i]),
            ms(along),
            ms(measured[i])
        );
    }
    md.push('\n');

    // 3. Published model: hold period and tolerance.
    println!("gic sensitivity: 3/4 published model against hold period and tolerance");
    let mut settings = vec![Setting {
        label: "continuous control".into(),
        hold: None,
        rtol: 1e-10,
        atol: 1e-12,
    }];
    for h in [5e-4, 1e-3, 2e-3] {
        settings.push(Setting {
            label: format!("hold {} ms", h * 1e3),
            hold: Some(h),
            rtol: 1e-10,
            atol: 1e-12,
        });
    }
    for (rtol, atol) in [(1e-3, 1e-6), (1e-6, 1e-8), (1e-8, 1e-10)] {
        settings.push(Setting {
            label: format!("hold 1 ms, rtol {rtol:e}, atol {atol:e}"),
            hold: Some(1e-3),
            rtol,
            atol,
        });
    }
    let jobs: Vec<(usize, Law)> = (0..settings.len())
        .flat_map(|i| CONTROLLERS.iter().map(move |c| (i, *c)))
        .collect();
    let results: Vec<Result<Vec<metrics::Point>, String>> = jobs
        .par_iter()
        .map(|(i, c)| {
            let s = &settings[*i];
            let sim = SimSettings {
                period: s.hold.unwrap_or(1e-3),
                rtol: s.rtol,
                atol: s.atol,
            };
            if s.hold.is_none() {
                let cfg = runs::config(&sim, None, paper::DURATION, runs::SAMPLE_PERIOD);
                return runs::run_scenario("regulation", Model::Ur5eSeo2024, *c, &cfg);
            }
            let arm = runs::arm(Model::Ur5eSeo2024);
            let ctrl = runs::controller(*c)?;
            let traj = runs::scenario("regulation", &arm);
            let (pts, ending) = runs::run_held_until(
                &arm,
                &ctrl,
                traj.as_ref(),
                &paper::q0(),
                &Vector6::zeros(),
                &sim,
                paper::DURATION,
                runs::SAMPLE_PERIOD,
                0.01,
                100.0,
            );
            match ending {
                Ending::Completed => Ok(pts),
                Ending::Diverged(t) => Err(format!("joint speed > 100 rad/s at t = {t:.2} s")),
                Ending::Failed(t, e) => Err(format!("simulator stopped after t = {t:.2} s: {e}")),
            }
        })
        .collect();
    md.push_str(
        "## 3. Published model (ur5e-seo2024), regulation: hold period and integrator tolerance\n\n\
         Default: hold 1 ms, Dormand–Prince rtol 1e-10, atol 1e-12. Δ columns: largest difference over \
         the 10 ms samples from the default run of the same controller.\n\n\
         | setting | controller | RMS(Ψ_SO(3)) | RMS(Ψ_SE(3)) | convergence time [s] | max Δ‖p‖ [m] | max Δ rotation error [rad] |\n\
         |---|---|---:|---:|---:|---:|---:|\n",
    );
    let default_setting = 2; // hold 1 ms at the default tolerance
    for ((i, c), r) in jobs.iter().zip(&results) {
        let label = &settings[*i].label;
        let reference = jobs
            .iter()
            .zip(&results)
            .find(|((j, rc), _)| *j == default_setting && rc == c)
            .and_then(|(_, r)| r.as_ref().ok());
        let cells = match r {
            Ok(pts) => {
                let m = metrics::metrics(pts);
                let (dp, dr) = reference.map_or((f64::NAN, f64::NAN), |refp| {
                    pts.iter()
                        .zip(refp)
                        .fold((0.0f64, 0.0f64), |(dp, dr), (a, b)| {
                            let d = (0..3)
                                .map(|k| (a.p[k] - b.p[k]).powi(2))
                                .sum::<f64>()
                                .sqrt();
                            (
                                dp.max(d),
                                dr.max((a.rotation_error - b.rotation_error).abs()),
                            )
                        })
                });
                format!(
                    "{} | {} | {} | {} | {}",
                    sig4(m.rms_psi_so3),
                    sig4(m.rms_psi_se3),
                    m.convergence_time
                        .map_or("never".into(), |t| format!("{t:.2}")),
                    sig4(dp),
                    sig4(dr)
                )
            }
            Err(e) => format!("diverged: {e} | | | | "),
        };
        let _ = writeln!(md, "| {label} | {} | {cells} |", controller_label(*c));
        // A hold inside the published model's predicted limit must complete
        // (the ones beyond it are probed for divergence).
        let inside = settings[*i]
            .hold
            .is_none_or(|h| predicted[2].is_some_and(|p| h < p));
        if inside {
            total += 1;
            if let Err(e) = r {
                failed.push(format!(
                    "sensitivity 3: {} regulation on ur5e-seo2024, {label}: {e}",
                    controller_label(*c)
                ));
            }
        }
    }
    md.push('\n');

    // 4. Distance of the initial error from π.
    println!("gic sensitivity: 4/4 initial rotation error π − ε");
    let eps = [1e-3, 5e-3, 9e-3, 1e-2, 1.1e-2, 2e-2, 1e-1];
    let axis = [1.0 / 3f64.sqrt(); 3];
    let jobs4: Vec<(f64, Law)> = eps
        .iter()
        .flat_map(|e| CONTROLLERS.iter().map(move |c| (*e, *c)))
        .collect();
    let cfg = runs::config(
        &SimSettings::default(),
        Some(1e-3),
        paper::DURATION,
        runs::SAMPLE_PERIOD,
    );
    let res4: Vec<Result<metrics::Metrics, String>> = jobs4
        .par_iter()
        .map(|(e, c)| {
            let arm = runs::arm(Model::Ur5eSeo2024);
            let traj = runs::regulation_to(&arm, std::f64::consts::PI - e, axis);
            runs::run(
                Model::Ur5eSeo2024,
                &runs::controller(*c)?,
                traj.as_ref(),
                &cfg,
            )
            .map(|p| metrics::metrics(&p))
        })
        .collect();
    md.push_str(
        "## 4. Published model, regulation from π − ε (paper: ε = 0.01), default settings\n\n\
         GIC-1's restoring torque near π scales with sin θ ≈ ε; GIC-2's with θ.\n\n\
         | ε [rad] | controller | RMS(Ψ_SO(3)) | convergence time [s] |\n|---|---|---:|---:|\n",
    );
    for ((e, c), r) in jobs4.iter().zip(&res4) {
        let cells = match r {
            Ok(m) => format!(
                "{} | {}",
                sig4(m.rms_psi_so3),
                m.convergence_time
                    .map_or("never".into(), |t| format!("{t:.2}"))
            ),
            Err(err) => format!("failed: {err} |"),
        };
        let _ = writeln!(md, "| {e} | {} | {cells} |", controller_label(*c));
        total += 1;
        if let Err(err) = r {
            failed.push(format!(
                "sensitivity 4: {} regulation from π − {e} failed: {err}",
                controller_label(*c)
            ));
        }
    }
    if !failed.is_empty() {
        md.push_str("\nRuns the study needs that failed:\n\n");
        for f in &failed {
            let _ = writeln!(md, "- {f}");
        }
    }
    crate::outdir::write(&mut out, "sensitivity.md", md.as_bytes())?;
    out.commit().map_err(Failure::Io)?;
    print!("\n{md}");
    println!(
        "wrote sensitivity.md to {} in {:.1} s",
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    crate::failure::check_runs(md, failed, total, out_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predicted_limit_matches_scalar_bound_on_a_decoupled_joint() {
        // Wrist 3's Jacobian column is e₆ (the flange z axis), so D₆₆ = K_d;
        // the Rayleigh quotient at e₆ bounds λ_max(M⁻¹D) ≥ K_d / M₆₆, i.e. the
        // generalized limit is at most the scalar one 2 M₆₆ / K_d.
        let kd = paper::gains().kd;
        let q = paper::q0();
        for model in [Model::Ur5eBare, Model::Ur5e, Model::Ur5eSeo2024] {
            let arm = runs::arm(model);
            let h = predicted_limit(&arm, &q, &kd).unwrap();
            let scalar = 2.0 * arm.mass_matrix(&q)[(5, 5)] / kd[(5, 5)];
            assert!(h <= scalar * (1.0 + 1e-12), "{model}: {h} vs {scalar}");
            assert!(h > 0.0);
        }
        // REFERENCE §3: bare wrist 3 has 2.6e-4 kg·m², so h* ≈ 2·2.6e-4/50 ≈ 1e-5 s.
        let bare = predicted_limit(&runs::arm(Model::Ur5eBare), &q, &kd).unwrap();
        assert!(bare < 1.1e-5 && bare > 2e-6, "{bare}");
    }
}
